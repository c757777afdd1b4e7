//! The lane kernel of the batch paths (`eval_many`, `kinematics_many`, `for_each_kinematics`
//! evaluate four times at once) against the per-point path (`kinematics`, one lane).
//!
//! The bound is zero ulps: every lane operation rounds as the scalar one (no fused multiply-add),
//! the lane `sin_cos` is the scalar one lane by lane, and the zero rows that pad a lane with a
//! shorter active window are exact identity factors. So the tests compare bit for bit (`==`, which
//! also equates `0.0` and `-0.0`), over random curves of every cumulative kind, orders 0–3, both
//! forms, times on span boundaries, batch lengths that are not multiples of four, unsorted times
//! and times outside the domain under every extrapolation that accepts them.

mod common;
use common::*;
use common::Rng;
use proptest::prelude::*;
use quatcurve::{
    ActiveSpan, BSpline, Bezier, CumulativeBasis, CumulativeCurve, Curve, CurveOptions, Extrapolate, Form, HermiteSpline,
    Kinematics, Quat, UniformBSpline,
};

/// Every batch form at `ts` equals `kinematics(t, order)` (and `eval(t)`) at each time.
fn check_batches(c: &dyn Curve, ts: &[f64], what: &str) {
    let mut qs = vec![Quat::new(9.0, 9.0, 9.0, 9.0); ts.len()];
    c.eval_many(ts, &mut qs).unwrap();
    for (i, &t) in ts.iter().enumerate() {
        assert_eq!(qs[i], c.eval(t).unwrap(), "{what}: eval_many at t[{i}] = {t}");
    }
    for order in 0..=3 {
        let mut ks = vec![Kinematics::default(); ts.len()];
        c.kinematics_many(ts, order, &mut ks).unwrap();
        let mut seen = vec![0; ts.len()];
        c.for_each_kinematics(ts, order, &mut |i, k| {
            assert_eq!(*k, ks[i], "{what}: for_each_kinematics order {order} at t[{i}]");
            seen[i] += 1;
        })
        .unwrap();
        assert!(seen.iter().all(|&n| n == 1), "{what}: every index once");
        for (i, &t) in ts.iter().enumerate() {
            assert_eq!(ks[i], c.kinematics(t, order).unwrap(), "{what}: kinematics_many order {order} at t[{i}] = {t}");
        }
    }
}

/// A random curve of kind `kind` (uniform / non-uniform B-spline of order `k`, Bézier of degree
/// `k − 1`, Hermite spline, piecewise slerp), with its break points.
fn random_curve(kind: usize, k: usize, form: Form, extrapolate: Extrapolate, rng: &mut Rng) -> (Box<dyn Curve>, Vec<f64>, String) {
    let opts = CurveOptions { form, extrapolate, ..Default::default() };
    let n = k + rng.below(8);
    let rots = rng.chain(n + 1, 1.3);
    let c: Box<dyn Curve> = match kind {
        0 => Box::new(UniformBSpline::with_times(k, &rots, rng.range(-2.0, 2.0), rng.range(0.1, 2.0), opts).unwrap()),
        1 => {
            let kvs = knot_vectors(k, n, rng);
            Box::new(BSpline::new(k, &kvs[rng.below(kvs.len())].1, &rots, opts).unwrap())
        }
        2 => Box::new(Bezier::new(&rots[..k], (rng.range(-1.0, 0.0), rng.range(0.5, 3.0)), opts).unwrap()),
        3 => {
            let times = increasing_times(n + 1, rng);
            Box::new(HermiteSpline::new(&times, &rots, None, opts).unwrap())
        }
        _ => {
            let times = increasing_times(n + 1, rng);
            Box::new(BSpline::piecewise_slerp(&times, &rots, opts).unwrap())
        }
    };
    let breaks = c.breakpoints();
    (c, breaks, format!("kind {kind} k {k} {form:?} {extrapolate:?}"))
}

/// `m` strictly increasing times with gaps in [0.2, 1.5).
fn increasing_times(m: usize, rng: &mut Rng) -> Vec<f64> {
    let mut t = rng.range(-1.0, 1.0);
    (0..m)
        .map(|_| {
            t += rng.range(0.2, 1.5);
            t
        })
        .collect()
}

/// Random times over (and, `outside`, beyond) the domain mixed with break points, of length `m`.
fn random_times(c: &dyn Curve, breaks: &[f64], m: usize, outside: bool, rng: &mut Rng) -> Vec<f64> {
    let (a, b) = c.domain();
    let pad = if outside { 0.3 * (b - a) } else { 0.0 };
    (0..m)
        .map(|_| match rng.below(3) {
            0 => breaks[rng.below(breaks.len())],
            _ => rng.range(a - pad, b + pad),
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Sorted, unsorted and outside-the-domain batches of any length equal the per-point path.
    #[test]
    fn lane_batches_equal_the_one_lane_path(
        seed in any::<u64>(),
        kind in 0usize..5,
        k in 2usize..9,
        m in 1usize..23,
        global in any::<bool>(),
        extrapolate in 0usize..4,
    ) {
        let mut rng = Rng::new(seed);
        let form = if global { Form::Global } else { Form::Local };
        let ex = [Extrapolate::Error, Extrapolate::Clamp, Extrapolate::Extend, Extrapolate::Wrap][extrapolate];
        let k = if kind >= 3 { 4 } else { k };
        let (c, breaks, what) = random_curve(kind, k, form, ex, &mut rng);
        let mut ts = random_times(&*c, &breaks, m, ex != Extrapolate::Error, &mut rng);
        check_batches(&*c, &ts, &format!("{what} unsorted"));
        ts.sort_by(|x, y| x.partial_cmp(y).unwrap());
        check_batches(&*c, &ts, &format!("{what} sorted"));
    }
}

/// Every break point and its neighbouring doubles, in one sorted batch (lanes straddle the span
/// boundaries), for each kind and order.
#[test]
fn lanes_across_span_boundaries() {
    let mut rng = Rng::new(2020);
    for kind in 0..5 {
        for k in 2..=8 {
            if kind >= 3 && k != 4 {
                continue;
            }
            for form in FORMS {
                let (c, breaks, what) = random_curve(kind, k, form, Extrapolate::Error, &mut rng);
                let (a, b) = c.domain();
                let mut ts: Vec<f64> = breaks
                    .iter()
                    .flat_map(|&x| [x.next_down(), x, x.next_up()])
                    .filter(|&t| t >= a && t <= b)
                    .collect();
                ts.sort_by(|x, y| x.partial_cmp(y).unwrap());
                for len in [ts.len(), ts.len() - 1, ts.len() - 2, 1, 2, 3, 5] {
                    check_batches(&*c, &ts[..len.min(ts.len())], &what);
                }
            }
        }
    }
}

/// High-degree Bézier curves: the active window narrows near the ends (underflowing weights), so
/// lanes of one group have different window lengths and the shorter ones are padded.
#[test]
fn lanes_with_different_window_lengths() {
    let mut rng = Rng::new(77);
    for deg in [40, 1500] {
        let rots = rng.chain(deg + 1, 0.2);
        let c = Bezier::new(&rots, (0.0, 1.0), Default::default()).unwrap();
        let ts = [0.0, 1e-300, 1e-30, 0.5, 1e-9, 0.999999, 1.0, 0.25, 1e-200];
        check_batches(&c, &ts, &format!("bezier degree {deg}"));
    }
    // a user basis (the default, lane-by-lane `eval_lanes`) whose window length changes per span
    let c = CumulativeCurve::from_rotations(Ragged { spans: 7 }, &rng.chain(3 * 7 + 1, 1.0), Default::default()).unwrap();
    let ts: Vec<f64> = (0..=70).map(|i| i as f64 * 0.1).collect();
    check_batches(&c, &ts, "ragged windows");
}

/// On span `s` (`t = s + u`), `1 + s mod 3` active factors `3s + 1 + j` with `B̃ = u^{j+1}`: not
/// a partition of unity, just rows of changing length for the engine.
struct Ragged {
    spans: usize,
}

impl CumulativeBasis for Ragged {
    fn num_controls(&self) -> usize {
        3 * self.spans + 1
    }
    fn domain(&self) -> (f64, f64) {
        (0.0, self.spans as f64)
    }
    fn max_active(&self) -> usize {
        3
    }
    fn locate(&self, t: f64, _hint: usize) -> usize {
        (t.max(0.0) as usize).min(self.spans - 1)
    }
    fn eval(&self, span: usize, t: f64, _order: usize, out: &mut [[f64; 4]]) -> ActiveSpan {
        let u = t - span as f64;
        let count = 1 + span % 3;
        for (j, o) in out.iter_mut().take(count).enumerate() {
            let p = (j + 1) as i32;
            let f = |d: i32| if d > p { 0.0 } else { (p - d + 1..=p).product::<i32>() as f64 * u.powi(p - d) };
            *o = [f(0), f(1), f(2), f(3)];
        }
        ActiveSpan { first: 3 * span + 1, count }
    }
}

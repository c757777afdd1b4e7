//! BSpline::interpolate: keyframes hit, continuity, end conditions, single-axis reference, errors.

mod common;
use common::Rng;
use quatcurve::{
    BSpline, Curve, CurveOptions, EndCondition, Error, Form, InterpolateOptions, Quat, Vec3,
};

fn rv(x: f64, y: f64, z: f64) -> Quat {
    Quat::from_rotation_vector(Vec3::new(x, y, z))
}

/// Keyframes at non-uniform times with steps of about `step` radians between neighbours.
fn keyframes(n: usize, step: f64) -> (Vec<f64>, Vec<Quat>) {
    let mut t = 0.0;
    let mut q = Quat::IDENTITY;
    let mut ts = Vec::new();
    let mut qs = Vec::new();
    for i in 0..n {
        let f = i as f64;
        ts.push(t);
        qs.push(q);
        t += 0.5 + 0.4 * (1.7 * f).sin().abs();
        let axis = Vec3::new((0.9 * f).sin(), (1.3 * f).cos(), 0.6).normalized_or_zero();
        q = q * Quat::from_rotation_vector(axis * step);
    }
    (ts, qs)
}

fn angle_between(a: Quat, b: Quat) -> f64 {
    (a.conj() * b).to_rotation_vector().norm()
}

#[test]
fn keyframes_hit_for_every_order_and_end_condition() {
    let (ts, qs) = keyframes(9, 0.8);
    let conds = [EndCondition::Natural, EndCondition::Clamped(Vec3::new(0.3, -0.2, 1.0))];
    for k in 3..=6 {
        for s in conds {
            for e in conds {
                let c = BSpline::interpolate(&ts, &qs, k, s, e, Default::default()).unwrap();
                assert_eq!(c.domain(), (ts[0], ts[8]));
                for (t, q) in ts.iter().zip(&qs) {
                    let err = angle_between(c.eval(*t).unwrap(), *q);
                    assert!(err <= 1e-12, "order {k}: keyframe error {err}");
                }
            }
        }
    }
}

#[test]
fn natural_and_clamped_end_conditions_hold() {
    let (ts, qs) = keyframes(7, 1.1);
    let tm = *ts.last().unwrap();
    for k in [4, 6, 3, 5] {
        let c = BSpline::interpolate(&ts, &qs, k, EndCondition::Natural, EndCondition::Natural, Default::default())
            .unwrap();
        for t in [ts[0], tm] {
            let kin = c.kinematics(t, 3).unwrap();
            assert!(kin.alpha.norm() <= 1e-9, "order {k} natural: |alpha| = {}", kin.alpha.norm());
            assert!(kin.omega.norm() > 1e-3); // not trivially at rest
            if k >= 5 {
                assert!(kin.jerk.norm() <= 1e-8, "order {k}: jerk {}", kin.jerk.norm());
            }
        }
        let (wa, wb) = (Vec3::new(1.0, 0.5, -2.0), Vec3::new(-0.3, 0.0, 0.7));
        let c = BSpline::interpolate(&ts, &qs, k, EndCondition::Clamped(wa), EndCondition::Clamped(wb), Default::default())
            .unwrap();
        let (k0, k1) = (c.kinematics(ts[0], 2).unwrap(), c.kinematics(tm, 2).unwrap());
        assert!((k0.omega - wa).norm() <= 1e-9, "order {k}: {:?}", k0.omega);
        assert!((k1.omega - wb).norm() <= 1e-9, "order {k}: {:?}", k1.omega);
        if k >= 5 {
            assert!(k0.alpha.norm() <= 1e-8 && k1.alpha.norm() <= 1e-8);
        }
    }
}

#[test]
fn cubic_is_c2_at_keyframes_measured_on_the_curve() {
    let (ts, qs) = keyframes(8, 0.9);
    let c = BSpline::interpolate(&ts, &qs, 4, EndCondition::Natural, EndCondition::Natural, Default::default()).unwrap();
    let eps = 1e-7;
    for &t in &ts[1..7] {
        let (l, r) = (c.kinematics(t - eps, 3).unwrap(), c.kinematics(t + eps, 3).unwrap());
        let jerk = l.jerk.norm().max(r.jerk.norm());
        assert!((l.omega - r.omega).norm() < 1e-5);
        // Ω̇ continuous: the difference is only what the (bounded) jerk makes of 2ε.
        assert!((l.alpha - r.alpha).norm() <= 2.5 * eps * jerk + 1e-7, "alpha jump {:?} vs {:?}", l.alpha, r.alpha);
        // ...while the jerk itself jumps (a cubic is only C2), so the test could see a jump.
    }
    let jumps: f64 = ts[1..7]
        .iter()
        .map(|&t| (c.kinematics(t - eps, 3).unwrap().jerk - c.kinematics(t + eps, 3).unwrap().jerk).norm())
        .sum();
    assert!(jumps > 1e-3);
}

#[test]
fn periodic_curves_are_continuous_across_the_seam() {
    let (mut ts, mut qs) = keyframes(8, 0.9);
    ts.push(ts[7] + 0.8);
    qs.push(-qs[0]); // the same rotation, opposite sign
    for k in [4, 6] {
        let c = BSpline::interpolate(&ts, &qs, k, EndCondition::Periodic, EndCondition::Periodic, Default::default())
            .unwrap();
        for (t, q) in ts.iter().zip(&qs) {
            assert!(angle_between(c.eval(*t).unwrap(), *q) <= 1e-12);
        }
        let (a, b) = (c.kinematics(ts[0], 3).unwrap(), c.kinematics(ts[8], 3).unwrap());
        assert!(angle_between(a.q, b.q) < 1e-12);
        assert!((a.omega - b.omega).norm() < 1e-9, "{:?} {:?}", a.omega, b.omega);
        assert!((a.alpha - b.alpha).norm() < 1e-8, "{:?} {:?}", a.alpha, b.alpha);
        if k == 6 {
            assert!((a.jerk - b.jerk).norm() < 1e-7);
        }
        assert!(a.alpha.norm() > 1e-3); // not a trivially natural end
    }
}

/// Natural / clamped scalar cubic spline through (x_j, y_j) by a dense solve for the second
/// derivatives M_j; returns (value, slope) at t.
fn scalar_spline(x: &[f64], y: &[f64], clamp: Option<(f64, f64)>, t: f64) -> (f64, f64) {
    let n = x.len();
    let mut a = vec![vec![0.0; n + 1]; n];
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    for i in 1..n - 1 {
        a[i][i - 1] = h[i - 1] / 6.0;
        a[i][i] = (h[i - 1] + h[i]) / 3.0;
        a[i][i + 1] = h[i] / 6.0;
        a[i][n] = (y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1];
    }
    match clamp {
        None => {
            a[0][0] = 1.0;
            a[n - 1][n - 1] = 1.0;
        }
        Some((d0, d1)) => {
            a[0][0] = h[0] / 3.0;
            a[0][1] = h[0] / 6.0;
            a[0][n] = (y[1] - y[0]) / h[0] - d0;
            a[n - 1][n - 2] = h[n - 2] / 6.0;
            a[n - 1][n - 1] = h[n - 2] / 3.0;
            a[n - 1][n] = d1 - (y[n - 1] - y[n - 2]) / h[n - 2];
        }
    }
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().partial_cmp(&a[j][c].abs()).unwrap()).unwrap();
        a.swap(c, p);
        for r in 0..n {
            if r != c {
                let f = a[r][c] / a[c][c];
                for k in c..=n {
                    a[r][k] -= f * a[c][k];
                }
            }
        }
    }
    let m: Vec<f64> = (0..n).map(|i| a[i][n] / a[i][i]).collect();
    let i = (0..n - 1).find(|&i| t <= x[i + 1]).unwrap_or(n - 2);
    let (hh, u, v) = (h[i], x[i + 1] - t, t - x[i]);
    let val = m[i] * u.powi(3) / (6.0 * hh) + m[i + 1] * v.powi(3) / (6.0 * hh)
        + (y[i] / hh - m[i] * hh / 6.0) * u
        + (y[i + 1] / hh - m[i + 1] * hh / 6.0) * v;
    let der = -m[i] * u * u / (2.0 * hh) + m[i + 1] * v * v / (2.0 * hh) - (y[i] / hh - m[i] * hh / 6.0)
        + (y[i + 1] / hh - m[i + 1] * hh / 6.0);
    (val, der)
}

#[test]
fn single_axis_keyframes_give_the_scalar_cubic_spline() {
    let ts = [0.0, 0.4, 1.5, 2.0, 3.3, 4.0, 4.2];
    // angles with steps up to 170 degrees
    let ang = [0.0, 1.0, 3.9, 4.5, 2.0, 1.0, 3.5];
    let axis = Vec3::new(0.36, 0.48, 0.8);
    let qs: Vec<Quat> = ang.iter().map(|a| Quat::from_rotation_vector(axis * *a)).collect();
    for clamp in [None, Some((2.0, -1.0))] {
        let (s, e) = match clamp {
            None => (EndCondition::Natural, EndCondition::Natural),
            Some((a, b)) => (EndCondition::Clamped(axis * a), EndCondition::Clamped(axis * b)),
        };
        let c = BSpline::interpolate(&ts, &qs, 4, s, e, Default::default()).unwrap();
        for i in 0..=200 {
            let t = 4.2 * i as f64 / 200.0;
            let (y, dy) = scalar_spline(&ts, &ang, clamp, t);
            let k = c.kinematics(t, 1).unwrap();
            let want = Quat::from_rotation_vector(axis * y);
            assert!(angle_between(k.q, want) < 1e-10, "t={t}: {:?} vs angle {y}", k.q);
            assert!((k.omega - axis * dy).norm() < 1e-9, "t={t}: {:?} vs {dy}", k.omega);
        }
    }
}

#[test]
fn converges_for_170_degree_steps_and_signs() {
    let (ts, mut qs) = keyframes(30, 170f64.to_radians());
    for (i, q) in qs.iter_mut().enumerate() {
        if i % 3 == 1 {
            *q = -*q; // signs do not matter by default
        }
    }
    for k in [4, 3, 6] {
        let (c, rep) = BSpline::interpolate_with(&ts, &qs, k, EndCondition::Natural, EndCondition::Natural,
            &InterpolateOptions::default()).unwrap();
        assert!(rep.max_keyframe_error <= 1e-12);
        for (t, q) in ts.iter().zip(&qs) {
            assert!(angle_between(c.eval(*t).unwrap(), *q) <= 1e-12);
        }
        // the short way: no step between neighbours turns more than it must
        let w = c.kinematics(0.5 * (ts[3] + ts[4]), 1).unwrap().omega.norm();
        assert!(w < 3.0 * 170f64.to_radians() / (ts[4] - ts[3]));
    }
}

#[test]
fn global_frame_and_keep_signs() {
    let (ts, qs) = keyframes(6, 0.7);
    let w0 = Vec3::new(0.2, 0.1, -0.4);
    let opts = CurveOptions { form: Form::Global, ..Default::default() };
    let c = BSpline::interpolate(&ts, &qs, 4, EndCondition::Clamped(w0), EndCondition::Natural, opts).unwrap();
    for (t, q) in ts.iter().zip(&qs) {
        assert!(angle_between(c.eval(*t).unwrap(), *q) <= 1e-12);
    }
    assert!((c.kinematics(ts[0], 1).unwrap().omega - w0).norm() < 1e-9);
    assert!(c.kinematics(ts[5], 2).unwrap().alpha.norm() < 1e-9);
    // keep_signs: a sign flip asks for the long way round (a 2π − step turn).
    let qs2 = vec![Quat::IDENTITY, -rv(0.0, 0.0, 0.5)];
    let keep = CurveOptions { keep_signs: true, ..Default::default() };
    let long = BSpline::interpolate(&[0.0, 1.0], &qs2, 4, EndCondition::Natural, EndCondition::Natural, keep).unwrap();
    let short = BSpline::interpolate(&[0.0, 1.0], &qs2, 4, EndCondition::Natural, EndCondition::Natural,
        Default::default()).unwrap();
    let wl = long.kinematics(0.5, 1).unwrap().omega;
    let ws = short.kinematics(0.5, 1).unwrap().omega;
    assert!((ws - Vec3::new(0.0, 0.0, 0.5)).norm() < 1e-9, "{ws:?}");
    assert!((wl - Vec3::new(0.0, 0.0, 0.5 - 2.0 * std::f64::consts::PI)).norm() < 1e-9, "{wl:?}");
}

#[test]
fn bad_input_and_non_convergence_are_errors() {
    let (ts, qs) = keyframes(5, 0.5);
    let n = EndCondition::Natural;
    let d = CurveOptions::default();
    assert!(matches!(BSpline::interpolate(&ts[..1], &qs[..1], 4, n, n, d), Err(Error::TooFew { arg: "times", .. })));
    assert!(matches!(BSpline::interpolate(&ts, &qs[..4], 4, n, n, d), Err(Error::WrongCount { arg: "rotations", .. })));
    let mut rep = ts.clone();
    rep[2] = rep[1];
    assert_eq!(
        BSpline::interpolate(&rep, &qs, 4, n, n, d).unwrap_err(),
        Error::NotIncreasing { arg: "times", index: 2, strict: true }
    );
    let mut bad = qs.clone();
    bad[3].x = f64::NAN;
    assert_eq!(BSpline::interpolate(&ts, &bad, 4, n, n, d).unwrap_err(), Error::NonFinite { arg: "rotations", index: 3 });
    let mut badt = ts.clone();
    badt[4] = f64::INFINITY;
    assert_eq!(BSpline::interpolate(&badt, &qs, 4, n, n, d).unwrap_err(), Error::NonFinite { arg: "times", index: 4 });
    let nanw = EndCondition::Clamped(Vec3::new(f64::NAN, 0.0, 0.0));
    assert_eq!(BSpline::interpolate(&ts, &qs, 4, nanw, n, d).unwrap_err(), Error::NonFinite { arg: "start", index: 0 });
    assert!(matches!(BSpline::interpolate(&ts, &qs, 7, n, n, d), Err(Error::OrderOutOfRange { arg: "order", .. })));
    assert!(matches!(BSpline::interpolate(&ts, &qs, 2, n, n, d), Err(Error::OrderOutOfRange { arg: "order", .. })));
    let p = EndCondition::Periodic;
    assert!(matches!(BSpline::interpolate(&ts, &qs, 4, p, n, d), Err(Error::InvalidValue { .. })));
    assert!(matches!(
        BSpline::interpolate(&ts, &qs, 4, p, p, d),
        Err(Error::InvalidValue { arg: "rotations", index: Some(4), .. })
    ));
    // Non-convergence: 170° steps with a single Newton iteration allowed.
    let (ts, qs) = keyframes(20, 170f64.to_radians());
    let o = InterpolateOptions { max_iterations: 1, ..Default::default() };
    match BSpline::interpolate_with(&ts, &qs, 4, n, n, &o) {
        Err(Error::NoConvergence { what, iterations, residual }) => {
            assert_eq!(what, "B-spline interpolation");
            assert!(iterations >= 1 && residual > 1e-13);
            let msg = Error::NoConvergence { what, iterations, residual }.to_string();
            assert!(msg.contains("did not converge"));
        }
        other => panic!("expected NoConvergence, got {other:?}"),
    }
}

/// Large systems use a second thread for the element-wise solver passes (when the machine has a
/// second core); the curve must be bit-for-bit the one solved on one thread. Covers an open
/// cubic, a clamped quintic and a closed (sign-flipped seam) cubic.
#[test]
fn two_threads_give_the_same_curve_bit_for_bit() {
    let n = 24_000; // above the two-thread threshold (20,000 rows)
    let (ts, qs) = keyframes(n, 0.7);
    let (mut tp, mut qp) = (ts.clone(), qs.clone());
    tp.push(ts[n - 1] + 0.6);
    qp.push(-qs[0]);
    let w = Vec3::new(0.3, -0.2, 0.5);
    let cases = [
        (&ts, &qs, 4, EndCondition::Natural, EndCondition::Natural),
        (&ts, &qs, 5, EndCondition::Clamped(w), EndCondition::Natural),
        (&tp, &qp, 4, EndCondition::Periodic, EndCondition::Periodic),
    ];
    for (t, q, k, s, e) in cases {
        let solve = |two_threads| {
            let o = InterpolateOptions { two_threads, ..Default::default() };
            BSpline::interpolate_with(t, q, k, s, e, &o).unwrap()
        };
        let ((a, ra), (b, rb)) = (solve(true), solve(false));
        assert_eq!(ra, rb, "order {k}");
        assert_eq!(a.control_rotations(), b.control_rotations(), "order {k}");
        for &ti in t.iter().step_by(997) {
            let (ka, kb) = (a.kinematics(ti + 0.1, 2).unwrap(), b.kinematics(ti + 0.1, 2).unwrap());
            assert_eq!((ka.q, ka.omega, ka.alpha), (kb.q, kb.omega, kb.alpha));
        }
        assert!(ra.max_keyframe_error <= 1e-12);
    }
}

/// Keyframes of a random walk: `n` steps with components uniform in `±amp` rad, each at most
/// 170° (redrawn above), at times `0.3 ..= 0.7` apart.
fn random_walk(seed: u64, amp: f64, n: usize) -> (Vec<f64>, Vec<Quat>) {
    let mut rng = Rng::new(seed);
    let (mut t, mut q) = (0.0, Quat::IDENTITY);
    let (mut ts, mut qs) = (Vec::new(), Vec::new());
    for _ in 0..n {
        ts.push(t);
        qs.push(q);
        t += rng.range(0.3, 0.7);
        let mut step = Vec3::new(f64::INFINITY, 0.0, 0.0);
        while step.norm() > 170f64.to_radians() {
            step = Vec3::new(rng.range(-amp, amp), rng.range(-amp, amp), rng.range(-amp, amp));
        }
        q = q * Quat::from_rotation_vector(step);
    }
    (ts, qs)
}

/// [`random_walk`] closed: one more keyframe, the first again, 0.5 after the last.
fn closed_walk(seed: u64, amp: f64, n: usize) -> (Vec<f64>, Vec<Quat>) {
    let (mut ts, mut qs) = random_walk(seed, amp, n);
    ts.push(ts[n - 1] + 0.5);
    qs.push(qs[0]);
    (ts, qs)
}

fn assert_hits_keyframes(c: &BSpline, ts: &[f64], qs: &[Quat]) {
    for (t, q) in ts.iter().zip(qs) {
        assert!(angle_between(c.eval(*t).unwrap(), *q) <= 1e-12, "t = {t}");
    }
}

/// Keyframes hit and natural ends.
fn assert_interpolates(c: &BSpline, ts: &[f64], qs: &[Quat]) {
    assert_hits_keyframes(c, ts, qs);
    assert!(c.kinematics(ts[0], 2).unwrap().alpha.norm() < 1e-9);
    assert!(c.kinematics(ts[ts.len() - 1], 2).unwrap().alpha.norm() < 1e-9);
}

/// 20,000 steps of up to about 50° (components uniform in ±0.5 rad, as in the benchmark): after
/// three whole-curve steps a handful of keyframes are still a little above 1e-12 rad; those are
/// corrected locally instead of by a fourth whole-curve step. The reported error is the one
/// measured on the curve (every row evaluated again where a control moved).
#[test]
fn the_last_few_rows_are_polished_locally() {
    let (ts, qs) = random_walk(7, 0.5, 20_000);
    let (c, rep) = BSpline::interpolate_with(&ts, &qs, 4, EndCondition::Natural, EndCondition::Natural, &Default::default())
        .unwrap();
    assert!(rep.iterations <= 3, "{rep:?}");
    assert_interpolates(&c, &ts, &qs);
    let measured = ts.iter().zip(&qs).map(|(t, q)| angle_between(c.eval(*t).unwrap(), *q)).fold(0.0, f64::max);
    assert!((measured - rep.max_keyframe_error).abs() <= 1e-14, "{measured:e} vs {rep:?}");
}

/// 10,000 random-axis steps of up to about 150° (components uniform in ±1.5 rad): after two
/// Newton steps a few dozen keyframes are still far off, in a few regions; those are solved on
/// their own (local repair), so the whole solve takes a handful of iterations. (Without the
/// repair: 34 iterations, through the continuation.)
#[test]
fn hard_random_steps_are_repaired_locally() {
    let (ts, qs) = random_walk(1, 1.5, 10_000);
    let largest = qs.windows(2).map(|w| angle_between(w[0], w[1])).fold(0.0, f64::max);
    assert!(largest > 130f64.to_radians(), "largest step {largest}");
    let (c, rep) = BSpline::interpolate_with(&ts, &qs, 4, EndCondition::Natural, EndCondition::Natural, &Default::default())
        .unwrap();
    assert!(rep.max_keyframe_error <= 1e-12 && rep.iterations <= 6, "{rep:?}");
    assert_interpolates(&c, &ts, &qs);
}

/// Steps of up to 170° nearly everywhere (components uniform in ±2.2 rad, 3,000 keyframes): the
/// direct iteration stalls even with local repairs and the adaptive continuation (stages halved
/// where they fail) takes over. (Before the local repair this did not converge at all.)
#[test]
fn very_hard_random_steps_converge_through_the_continuation() {
    let (ts, qs) = random_walk(1, 2.2, 3000);
    let (c, rep) = BSpline::interpolate_with(&ts, &qs, 4, EndCondition::Natural, EndCondition::Natural, &Default::default())
        .unwrap();
    // more iterations than a direct solve takes: the continuation ran
    assert!(rep.max_keyframe_error <= 1e-12 && rep.iterations > 10, "{rep:?}");
    assert_interpolates(&c, &ts, &qs);
}

/// Orders 5 and 6 with large random steps (components uniform in ±1.2 rad): local repairs and,
/// for the sextic, the continuation bring both to the keyframes. (Before the local repair and
/// the round-off-floor test: 40 iterations for the quintic; no convergence for the sextic.)
#[test]
fn higher_orders_converge_for_large_random_steps() {
    for (k, seed, n, most) in [(5, 1, 2000, 10), (6, 3, 1000, 100)] {
        let (ts, qs) = random_walk(seed, 1.2, n);
        let (c, rep) = BSpline::interpolate_with(&ts, &qs, k, EndCondition::Natural, EndCondition::Natural, &Default::default())
            .unwrap();
        assert!(rep.max_keyframe_error <= 1e-12 && rep.iterations <= most, "order {k}: {rep:?}");
        assert_interpolates(&c, &ts, &qs);
        for t in [ts[0], ts[n - 1]] {
            assert!(c.kinematics(t, 3).unwrap().jerk.norm() < 1e-9, "order {k}: jerk at {t}");
        }
    }
}

/// A closed curve through 2,000 keyframes with large random steps (components uniform in ±1 rad):
/// the regions left far off after the first steps are repaired locally, across the seam too, and
/// the curve is C2 there. (Before local repairs covered closed curves: no convergence.)
#[test]
fn closed_curves_with_large_steps_are_repaired_locally() {
    let n = 2000;
    let (ts, qs) = closed_walk(3, 1.0, n);
    let (c, rep) = BSpline::interpolate_with(&ts, &qs, 4, EndCondition::Periodic, EndCondition::Periodic, &Default::default())
        .unwrap();
    assert!(rep.max_keyframe_error <= 1e-12 && rep.iterations <= 6, "{rep:?}");
    assert_hits_keyframes(&c, &ts, &qs);
    let (a, b) = (c.kinematics(ts[0], 2).unwrap(), c.kinematics(ts[n], 2).unwrap());
    assert!((a.omega - b.omega).norm() < 1e-9 && (a.alpha - b.alpha).norm() < 1e-8, "{a:?} {b:?}");
}

/// The rotation a curve turns through between two times (∫|Ω| dt, midpoint rule).
fn arc(c: &BSpline, a: f64, b: f64) -> f64 {
    let n = 64;
    (0..n).map(|i| c.kinematics(a + (b - a) * (i as f64 + 0.5) / n as f64, 1).unwrap().omega.norm()).sum::<f64>() * (b - a)
        / n as f64
}

/// Closed curves whose steps add up to a long unwrapped rotation vector: the start must put the
/// first controls, which belong to their keyframes' previous period, one period back. (Before:
/// the first three converged with 4–12 rad more turning than the keyframe step in a span at the
/// seam, and the last did not converge.)
#[test]
fn closed_curves_take_no_extra_turn_at_the_seam() {
    for (n, seed, amp) in [(1000, 1, 0.6), (1000, 5, 0.8), (3000, 6, 0.8), (6000, 1, 0.6)] {
        let (ts, qs) = closed_walk(seed, amp, n);
        let (c, rep) = BSpline::interpolate_with(&ts, &qs, 4, EndCondition::Periodic, EndCondition::Periodic, &Default::default())
            .unwrap();
        assert!(rep.max_keyframe_error <= 1e-12, "{rep:?}");
        let worst = (0..n)
            .map(|j| (arc(&c, ts[j], ts[j + 1]) - angle_between(qs[j], qs[j + 1]), j))
            .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
        assert!(worst.0 < 1.5, "seed {seed}: span {} turns {:.2} rad more than its keyframe step", worst.1, worst.0);
    }
}


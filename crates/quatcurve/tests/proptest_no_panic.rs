//! No input a user can pass makes the crate panic: random garbage (NaN, ±∞, ±0, subnormals,
//! magnitudes from 5e-324 to 1.8e308 of both signs, arbitrary bit patterns) into every
//! constructor and every evaluator. Every call returns `Err` or `Ok` with finite unit
//! quaternions (issue 16: no silent NaN) at every time the curve accepts inside its domain, or
//! anywhere under `Clamp` and `Wrap` (`Extend` far outside the domain continues polynomials
//! that may overflow: only "no panic" is asserted there).

use proptest::prelude::*;
use quatcurve::{
    BSpline, Bezier, Curve, CurveOptions, Extrapolate, Form, Kinematics, Quat, UniformBSpline, Vec3,
};

fn garbage() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::MAX),
        1 => Just(f64::MIN),
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(f64::from_bits(1)),
        1 => Just(1e300),
        1 => Just(-1e-300),
        1 => Just(f64::EPSILON),
        4 => -10.0..10.0f64,
        2 => any::<f64>(),
        // every magnitude from subnormal to 1e308, either sign
        3 => (-323i32..=308, any::<bool>(), 1.0..10.0f64).prop_map(|(e, neg, m)| {
            let x = (m * 10f64.powi(e)).min(f64::MAX);
            if neg { -x } else { x }
        }),
    ]
}

fn gquat() -> impl Strategy<Value = Quat> {
    (garbage(), garbage(), garbage(), garbage()).prop_map(|(w, x, y, z)| Quat::new(w, x, y, z))
}

fn gvec() -> impl Strategy<Value = Vec3> {
    (garbage(), garbage(), garbage()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn gopts() -> impl Strategy<Value = CurveOptions> {
    (any::<bool>(), 0usize..4, any::<bool>()).prop_map(|(g, e, k)| CurveOptions {
        form: if g { Form::Global } else { Form::Local },
        extrapolate: [Extrapolate::Error, Extrapolate::Clamp, Extrapolate::Extend, Extrapolate::Wrap][e],
        keep_signs: k,
    })
}

/// Mostly-garbage times, sometimes sorted (to reach the sorted batch paths).
fn gtimes() -> impl Strategy<Value = Vec<f64>> {
    (prop::collection::vec(garbage(), 0..8), any::<bool>()).prop_map(|(mut v, sort)| {
        if sort {
            v.sort_by(f64::total_cmp);
        }
        v
    })
}

/// Whether a quaternion the curve returned at `t` must be a finite unit quaternion: inside the
/// domain, or anywhere unless the curve extends its end pieces.
fn must_be_unit(c: &dyn Curve, t: f64) -> bool {
    let (a, b) = c.domain();
    (t >= a && t <= b) || c.extrapolate() != Extrapolate::Extend
}

/// Calls every evaluator with garbage; nothing may panic, and what is returned is a finite
/// unit quaternion where [`must_be_unit`].
fn hammer(c: &dyn Curve, ts: &[f64], order: usize, out_len_delta: usize) {
    let (a, b) = c.domain();
    assert!(a.is_finite() && b.is_finite() && a < b, "domain {a} {b}");
    let mut probe: Vec<f64> = ts.to_vec();
    probe.extend([a, b, a + (b - a) * 0.5, a + (b - a) * 0.999]);
    for &t in &probe {
        if let Ok(q) = c.eval(t) {
            assert!(!must_be_unit(c, t) || unit(q), "eval({t}) = {q:?} on [{a}, {b}]");
        }
        for o in [0, 1, 2, 3, order] {
            if let Ok(k) = c.kinematics(t, o) {
                assert!(!must_be_unit(c, t) || unit(k.q), "kinematics({t}, {o}).q = {:?} on [{a}, {b}]", k.q);
                let _ = k.to_world();
                for m in 0..6 {
                    let _ = k.quat_derivative(m);
                }
                let _ = Kinematics::from_world(k.q, k.omega, k.alpha, k.jerk);
            }
        }
    }
    let mut out = vec![Quat::IDENTITY; probe.len() + out_len_delta];
    let _ = c.eval_many(&probe, &mut out);
    if c.eval_many(&probe, &mut out[..probe.len()]).is_ok() {
        for (&t, q) in probe.iter().zip(&out) {
            assert!(!must_be_unit(c, t) || unit(*q), "eval_many at {t}: {q:?}");
        }
    }
    let mut ks = vec![Kinematics::default(); probe.len() + out_len_delta];
    let _ = c.kinematics_many(&probe, order, &mut ks);
    let _ = c.kinematics_many(&probe, order.min(3), &mut ks[..probe.len()]);
    let _ = c.for_each_kinematics(&probe, order, &mut |_, _| {});
}

/// True when the quaternion is finite and has unit norm.
fn unit(q: Quat) -> bool {
    q.is_finite() && (q.norm() - 1.0).abs() < 1e-9
}

fn moderate(x: f64) -> bool {
    x.is_finite() && x.abs() < 1e6 && (x == 0.0 || x.abs() > 1e-6)
}

proptest! {
    // 128 cases unless PROPTEST_CASES says otherwise (`make fuzz`)
    #![proptest_config(ProptestConfig { cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(128), ..ProptestConfig::default() })]

    #[test]
    fn bezier_never_panics(rots in prop::collection::vec(gquat(), 0..9), t0 in garbage(), t1 in garbage(),
                           o in gopts(), ts in gtimes(), order in 0usize..8, d in 0usize..2) {
        if let Ok(c) = Bezier::new(&rots, (t0, t1), o) {
            hammer(&c, &ts, order, d);
            let ok_inputs = rots.iter().all(|q| [q.w, q.x, q.y, q.z].iter().all(|&x| moderate(x)))
                && moderate(t0) && moderate(t1);
            if ok_inputs {
                prop_assert!(unit(c.eval(t0).unwrap()) && unit(c.eval(t1).unwrap()));
            }
        }
    }

    #[test]
    fn hermite_never_panics(qa in gquat(), qb in gquat(), wa in gvec(), wb in gvec(), t0 in garbage(), t1 in garbage(),
                            rev in any::<i32>(), o in gopts(), ts in gtimes(), order in 0usize..8) {
        if let Ok(c) = Bezier::hermite(qa, qb, wa, wb, (t0, t1), rev, o) {
            hammer(&c, &ts, order, 1);
        }
    }

    #[test]
    fn bspline_never_panics(order in 0usize..20, knots in gtimes(), extra in prop::collection::vec(garbage(), 0..20),
                            rots in prop::collection::vec(gquat(), 0..14), o in gopts(), ts in gtimes(), d in 0usize..8) {
        let mut kn = knots;
        kn.extend(extra);
        let _ = BSpline::new(order, &kn, &rots, o);
        // also with the right count of sorted knots, to get past the count check
        let mut kn2: Vec<f64> = kn.iter().cloned().cycle().take(rots.len() + order).collect();
        kn2.sort_by(f64::total_cmp);
        if let Ok(c) = BSpline::new(order, &kn2, &rots, o) {
            hammer(&c, &ts, d, 0);
        }
    }

    #[test]
    fn bspline_with_valid_structure_never_panics(order in 2usize..8, gaps in prop::collection::vec(prop_oneof![Just(0.0), garbage()], 20),
                                                 rots in prop::collection::vec(gquat(), 8..14), o in gopts(), ts in gtimes()) {
        let mut kn = vec![0.0];
        for g in gaps.iter().take(rots.len() + order - 1) {
            let g = if g.is_finite() { g.abs() } else { 1.0 };
            kn.push(kn.last().unwrap() + g);
        }
        if let Ok(c) = BSpline::new(order, &kn, &rots, o) {
            hammer(&c, &ts, 3, 0);
        }
    }

    #[test]
    fn uniform_never_panics(order in 0usize..20, rots in prop::collection::vec(gquat(), 0..12), t0 in garbage(), dt in garbage(),
                            o in gopts(), ts in gtimes(), d in 0usize..6) {
        let _ = UniformBSpline::new(order, &rots, o);
        if let Ok(c) = UniformBSpline::with_times(order, &rots, t0, dt, o) {
            hammer(&c, &ts, d, 1);
        }
    }

    #[test]
    fn slerp_never_panics(times in gtimes(), rots in prop::collection::vec(gquat(), 0..8), o in gopts(), ts in gtimes()) {
        let n = times.len().min(rots.len());
        let _ = BSpline::piecewise_slerp(&times, &rots, o);
        if let Ok(c) = BSpline::piecewise_slerp(&times[..n], &rots[..n], o) {
            hammer(&c, &ts, 3, 0);
        }
    }

    #[test]
    fn hermite_spline_and_interpolation_never_panic(gaps in prop::collection::vec(garbage(), 2..7), rots in prop::collection::vec(gquat(), 7),
                                                    w in prop::collection::vec(gvec(), 7), ws in gvec(), o in gopts(), ts in gtimes()) {
        // times: cumulative |gaps| (so some are sorted with garbage spans), the rest as given
        let mut times = vec![0.0];
        for g in &gaps {
            times.push(times.last().unwrap() + g.abs());
        }
        let n = times.len();
        if let Ok(c) = quatcurve::HermiteSpline::new(&times, &rots[..n], Some(&w[..n]), o) {
            hammer(&c, &ts, 3, 0);
        }
        if let Ok(c) = quatcurve::HermiteSpline::new(&times, &rots[..n], None, o) {
            hammer(&c, &ts, 2, 0);
        }
        let end = quatcurve::EndCondition::Clamped(ws);
        if let Ok(c) = BSpline::interpolate(&times, &rots[..n], 4, end, quatcurve::EndCondition::Natural, o) {
            hammer(&c, &ts, 3, 0);
        }
    }

    #[test]
    fn fit_never_panics(ts0 in prop::collection::vec(garbage(), 4..12), rots in prop::collection::vec(gquat(), 12), nc in prop_oneof![0usize..20, Just(usize::MAX), Just(1usize << 40)],
                        smoothing in garbage(), gyro in prop::collection::vec(gvec(), 12), use_gyro in any::<bool>(), ts in gtimes()) {
        let mut times = ts0;
        times.sort_by(f64::total_cmp);
        let m = times.len();
        let opts = quatcurve::FitOptions {
            smoothing,
            angular_velocities: if use_gyro { Some(&gyro[..m]) } else { None },
            max_iterations: 5,
            ..Default::default()
        };
        if let Ok((c, _)) = BSpline::fit(&times, &rots[..m], quatcurve::FitKnots::NumControl(nc), &opts) {
            hammer(&c, &ts, 3, 0);
        }
    }

    #[test]
    fn quaternion_functions_never_panic(a in gquat(), b in gquat(), v in gvec(), t in garbage()) {
        let _ = a.try_normalize();
        let _ = a.log();
        let _ = Quat::exp(v);
        let _ = a.slerp(b, t);
        let _ = a.powf(t);
        let _ = a.inverse();
        let _ = a.rotate(v);
        let _ = a.rotate_inv(v);
        let _ = a.to_rotation_vector();
        let _ = Quat::from_rotation_vector(v);
        let _ = Quat::from_rotation_matrix(a.to_rotation_matrix());
        let _ = Quat::from_rotation_matrix([[v.x, v.y, v.z], [t, a.w, a.x], [a.y, a.z, b.w]]);
        let _ = v.normalized_or_zero();
        if let Some(u) = a.try_normalize() {
            prop_assert!(unit(u), "try_normalize({:?}) = {:?}", a, u);
        }
    }
}

/// `Curve::kinematics_in_domain` / `eval_in_domain` are public and take a raw time and span hint.
/// Their contract is "t inside the domain", but a stray hint or a time just outside the domain
/// must not panic (the checked API never passes those).
#[test]
fn in_domain_entry_points_with_odd_hints_and_times_near_the_domain() {
    let rots: Vec<Quat> = (0..9).map(|i| Quat::from_rotation_vector(Vec3::new(0.2 * i as f64, 0.1, 0.0))).collect();
    let knots: Vec<f64> = (0..13).map(|i| i as f64).collect();
    let c = BSpline::new(4, &knots, &rots, Default::default()).unwrap();
    let (a, b) = c.domain();
    for hint in [0, 1, 2, 3, 7, 8, 9, 12, 100, usize::MAX] {
        for t in [a, b, a - 1.0, b + 1.0, (a + b) / 2.0, f64::MIN, f64::MAX] {
            let mut h = hint;
            let k = c.kinematics_in_domain(t, 3, &mut h);
            let _ = c.eval_in_domain(t, &mut h);
            if t >= a && t <= b {
                assert_eq!(k, c.kinematics(t, 3).unwrap(), "hint {hint} t={t}");
            }
        }
    }
}

/// Regression (found by this suite, fixed in basis/bspline.rs): `KnotBasis::locate(NaN)` returned
/// a span below the first and the engine panicked on `controls[first − 1]` — reachable through
/// the public `Curve::kinematics_in_domain` / `eval_in_domain`.
#[test]
fn in_domain_entry_points_with_nan_do_not_panic() {
    let rots: Vec<Quat> = (0..9).map(|i| Quat::from_rotation_vector(Vec3::new(0.2 * i as f64, 0.1, 0.0))).collect();
    let knots: Vec<f64> = (0..13).map(|i| i as f64).collect();
    let c = BSpline::new(4, &knots, &rots, Default::default()).unwrap();
    for hint in [0, 3, 8, usize::MAX] {
        let r = std::panic::catch_unwind(|| (c.eval_in_domain(f64::NAN, &mut hint.clone()), c.kinematics_in_domain(f64::NAN, 3, &mut hint.clone())));
        assert!(r.is_ok(), "in-domain evaluation at NaN panicked (hint {hint})");
    }
    // every cumulative basis, not just the knot basis
    let u = UniformBSpline::new(4, &rots, Default::default()).unwrap();
    let z = Bezier::new(&rots, (0.0, 1.0), Default::default()).unwrap();
    let r = std::panic::catch_unwind(|| (u.eval_in_domain(f64::NAN, &mut 0), z.kinematics_in_domain(f64::NAN, 3, &mut 0)));
    assert!(r.is_ok());
}

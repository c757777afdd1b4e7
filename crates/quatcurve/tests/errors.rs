//! Each bad input returns its named error, with the argument name and the first bad index, and
//! the message says so.

use quatcurve::{BSpline, Bezier, Curve, CurveOptions, Error, Form, Quat, UniformBSpline, Vec3};

fn q(a: f64) -> Quat {
    Quat::from_rotation_vector(Vec3::new(0.0, a, 0.1))
}

fn rots(n: usize) -> Vec<Quat> {
    (0..n).map(|i| q(0.3 * i as f64)).collect()
}

fn knots(count: usize) -> Vec<f64> {
    (0..count).map(|i| i as f64 * 0.5).collect()
}

/// Every constructor that takes control rotations, with the given rotations.
fn all_constructors(r: &[Quat], form: Form) -> Vec<(&'static str, Result<(), Error>)> {
    let o = CurveOptions { form, ..Default::default() };
    let n = r.len();
    vec![
        ("bezier", Bezier::new(r, (0.0, 1.0), o).map(|_| ())),
        ("bspline", BSpline::new(3, &knots(n + 3), r, o).map(|_| ())),
        ("uniform", UniformBSpline::new(4, r, o).map(|_| ())),
        ("uniform5", UniformBSpline::with_times(5, r, 0.0, 0.5, o).map(|_| ())),
        ("slerp", BSpline::piecewise_slerp(&knots(n), r, o).map(|_| ())),
    ]
}

#[test]
fn non_finite_quaternions_are_named_with_their_index() {
    for form in [Form::Local, Form::Global] {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for (pos, comp) in [(0, 0), (2, 1), (4, 3)] {
                let mut r = rots(5);
                let mut a = [r[pos].w, r[pos].x, r[pos].y, r[pos].z];
                a[comp] = bad;
                r[pos] = Quat::new(a[0], a[1], a[2], a[3]);
                for (name, res) in all_constructors(&r, form) {
                    assert_eq!(res, Err(Error::NonFinite { arg: "rotations", index: pos }), "{name} {bad} at {pos}");
                }
            }
        }
    }
    // the first bad index is reported
    let mut r = rots(6);
    r[3] = Quat::new(f64::NAN, 0.0, 0.0, 0.0);
    r[1] = Quat::new(0.0, f64::INFINITY, 0.0, 0.0);
    let e = Bezier::new(&r, (0.0, 1.0), Default::default()).unwrap_err();
    assert_eq!(e, Error::NonFinite { arg: "rotations", index: 1 });
    assert!(e.to_string().contains("rotations[1]"), "{e}");
}

#[test]
fn zero_quaternions_are_named_with_their_index() {
    for form in [Form::Local, Form::Global] {
        for pos in [0, 1, 4] {
            let mut r = rots(5);
            r[pos] = Quat::new(0.0, 0.0, 0.0, 0.0);
            for (name, res) in all_constructors(&r, form) {
                assert_eq!(res, Err(Error::ZeroQuaternion { arg: "rotations", index: pos }), "{name} at {pos}");
            }
            r[pos] = Quat::new(-0.0, 0.0, -0.0, 0.0);
            assert_eq!(Bezier::new(&r, (0.0, 1.0), Default::default()).unwrap_err(), Error::ZeroQuaternion { arg: "rotations", index: pos });
        }
    }
    let e = Bezier::new(&[Quat::IDENTITY, Quat::new(0.0, 0.0, 0.0, 0.0)], (0.0, 1.0), Default::default()).unwrap_err();
    assert!(e.to_string().contains("rotations[1]") && e.to_string().contains("zero"), "{e}");
}

/// Non-unit (but non-zero, finite) quaternions are normalised, whatever their scale.
#[test]
fn non_unit_quaternions_are_normalised() {
    let base = rots(4);
    let want = Bezier::new(&base, (0.0, 1.0), Default::default()).unwrap();
    for scale in [1e-300, 1e-150, 1e-20, 0.5, 3.0, 1e20, 1e150, 1e300] {
        let scaled: Vec<Quat> = base.iter().map(|&x| x * scale).collect();
        let c = Bezier::new(&scaled, (0.0, 1.0), Default::default()).unwrap();
        for t in [0.0, 0.3, 1.0] {
            let (a, b) = (c.eval(t).unwrap(), want.eval(t).unwrap());
            assert!((a - b).norm() < 1e-14, "scale {scale} t={t}: {a:?} vs {b:?}");
        }
    }
}

/// Subnormal quaternions are tiny but not zero: they must normalise to a unit quaternion (or be
/// rejected as zero), never produce NaN.
#[test]
fn subnormal_quaternions_normalise_or_are_rejected() {
    let tiny = f64::from_bits(1); // 4.9e-324
    for qd in [Quat::new(tiny, 0.0, 0.0, 0.0), Quat::new(tiny, tiny, 0.0, 0.0), Quat::new(3e-320, -1e-321, 0.0, 2e-322)] {
        // non-zero, so it must normalise
        let u = qd.try_normalize().expect("a subnormal quaternion is not zero");
        assert!((u.norm() - 1.0).abs() < 1e-15 && u.is_finite(), "{qd:?} -> {u:?}");
        let r = [Quat::IDENTITY, qd, q(0.5)];
        match Bezier::new(&r, (0.0, 1.0), Default::default()) {
            Ok(c) => {
                let x = c.eval(0.5).unwrap();
                assert!(x.is_finite() && (x.norm() - 1.0).abs() < 1e-14, "{qd:?}: curve value {x:?}");
            }
            Err(e) => assert_eq!(e, Error::ZeroQuaternion { arg: "rotations", index: 1 }),
        }
    }
}

#[test]
fn too_few_control_rotations() {
    let o = CurveOptions::default();
    for n in 0..2 {
        let r = rots(n);
        assert_eq!(Bezier::new(&r, (0.0, 1.0), o).unwrap_err(), Error::TooFew { arg: "rotations", got: n, need: 2 });
        assert_eq!(UniformBSpline::new(4, &r, o).unwrap_err(), Error::TooFew { arg: "rotations", got: n, need: 2 });
        assert_eq!(BSpline::piecewise_slerp(&knots(n), &r, o).unwrap_err(), Error::TooFew { arg: "times", got: n, need: 2 });
    }
    for k in 2..=6 {
        let r = rots(k - 1);
        assert_eq!(BSpline::new(k, &knots(2 * k - 1), &r, o).unwrap_err(), Error::TooFew { arg: "rotations", got: k - 1, need: k });
        assert!(BSpline::new(k, &knots(2 * k), &rots(k), o).is_ok());
    }
    let e = Bezier::new(&rots(1), (0.0, 1.0), o).unwrap_err();
    assert!(e.to_string().contains("rotations") && e.to_string().contains('2'), "{e}");
}

#[test]
fn knots_too_few_too_many_decreasing_non_finite_or_repeated() {
    let o = CurveOptions::default();
    for k in 2..=6 {
        // enough controls for a k-fold knot strictly inside the domain
        let r = rots(2 * k + 2);
        let expected = r.len() + k;
        for count in [0, 1, expected - 1, expected + 1, expected + 5] {
            assert_eq!(
                BSpline::new(k, &knots(count), &r, o).unwrap_err(),
                Error::WrongCount { arg: "knots", got: count, expected },
                "k={k} count={count}"
            );
        }
        let mut dec = knots(expected);
        dec[4] = dec[3] - 0.1;
        assert_eq!(BSpline::new(k, &dec, &r, o).unwrap_err(), Error::NotIncreasing { arg: "knots", index: 4, strict: false });
        let mut nan = knots(expected);
        nan[expected - 1] = f64::NAN;
        assert_eq!(BSpline::new(k, &nan, &r, o).unwrap_err(), Error::NonFinite { arg: "knots", index: expected - 1 });
        let mut inf = knots(expected);
        inf[0] = f64::NEG_INFINITY;
        assert_eq!(BSpline::new(k, &inf, &r, o).unwrap_err(), Error::NonFinite { arg: "knots", index: 0 });
        // an interior knot repeated k times breaks the curve
        let mut rep = knots(expected);
        let at = k;
        for j in 0..k {
            rep[at + j] = rep[at];
        }
        for j in at + k..expected {
            rep[j] = rep[at] + (j + 1 - at - k) as f64;
        }
        assert!(matches!(BSpline::new(k, &rep, &r, o), Err(Error::InvalidValue { arg: "knots", .. })), "k={k}: {rep:?}");
        // k − 1 times is fine
        let mut ok = knots(expected);
        for j in 0..k - 1 {
            ok[at + j] = ok[at];
        }
        for j in at + k - 1..expected {
            ok[j] = ok[at] + (j + 2 - at - k) as f64;
        }
        assert!(BSpline::new(k, &ok, &r, o).is_ok(), "k={k}: {ok:?}");
        // an empty domain
        let flat = vec![1.0; expected];
        assert!(matches!(BSpline::new(k, &flat, &r, o), Err(Error::InvalidValue { arg: "knots", .. })));
    }
    let r = rots(6);
    let e = BSpline::new(3, &knots(4), &r, o).unwrap_err();
    assert!(e.to_string().contains("knots") && e.to_string().contains("9"), "{e}");
    let mut dec = knots(9);
    dec[5] = 0.0;
    let e = BSpline::new(3, &dec, &r, o).unwrap_err();
    assert!(e.to_string().contains("knots[5]"), "{e}");
}

#[test]
fn orders_out_of_range() {
    let o = CurveOptions::default();
    let r = rots(20);
    for k in [0, 1, 17, 100, usize::MAX] {
        let kn = knots(r.len() + k.min(40));
        assert!(matches!(BSpline::new(k, &kn, &r, o), Err(Error::OrderOutOfRange { arg: "order", got, .. }) if got == k), "k={k}");
        assert!(matches!(UniformBSpline::new(k, &r, o), Err(Error::OrderOutOfRange { arg: "order", got, .. }) if got == k), "k={k}");
    }
    for k in 2..=16 {
        assert!(UniformBSpline::new(k, &r, o).is_ok(), "k={k}");
    }
    let e = UniformBSpline::new(1, &r, o).unwrap_err();
    assert!(e.to_string().contains("order") && e.to_string().contains('1'), "{e}");
    // derivative order
    let c = Bezier::new(&rots(3), (0.0, 1.0), o).unwrap();
    assert_eq!(c.kinematics(0.5, 4).unwrap_err(), Error::OrderOutOfRange { arg: "order", got: 4, min: 0, max: 3 });
}

#[test]
fn bad_time_intervals() {
    let o = CurveOptions::default();
    let r = rots(4);
    assert_eq!(Bezier::new(&r, (1.0, 1.0), o).unwrap_err(), Error::NotIncreasing { arg: "times", index: 1, strict: true });
    assert_eq!(Bezier::new(&r, (2.0, 1.0), o).unwrap_err(), Error::NotIncreasing { arg: "times", index: 1, strict: true });
    assert_eq!(Bezier::new(&r, (f64::NAN, 1.0), o).unwrap_err(), Error::NonFinite { arg: "times", index: 0 });
    assert_eq!(Bezier::new(&r, (0.0, f64::INFINITY), o).unwrap_err(), Error::NonFinite { arg: "times", index: 1 });
    let (a, b) = (r[0], r[3]);
    let w = Vec3::new(1.0, 0.0, 0.0);
    assert_eq!(Bezier::hermite(a, b, w, w, (0.0, 0.0), 0, o).unwrap_err(), Error::NotIncreasing { arg: "times", index: 1, strict: true });
    // piecewise slerp: strictly increasing keyframe times, one per rotation
    assert_eq!(
        BSpline::piecewise_slerp(&[0.0, 1.0, 1.0, 2.0], &r, o).unwrap_err(),
        Error::NotIncreasing { arg: "times", index: 2, strict: true }
    );
    assert_eq!(
        BSpline::piecewise_slerp(&[0.0, 1.0, 0.5, 2.0], &r, o).unwrap_err(),
        Error::NotIncreasing { arg: "times", index: 2, strict: true }
    );
    assert_eq!(
        BSpline::piecewise_slerp(&[0.0, 1.0, f64::NAN, 2.0], &r, o).unwrap_err(),
        Error::NonFinite { arg: "times", index: 2 }
    );
    assert_eq!(
        BSpline::piecewise_slerp(&[0.0, 1.0, 2.0], &r, o).unwrap_err(),
        Error::WrongCount { arg: "rotations", got: 4, expected: 3 }
    );
    // uniform spacing
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(UniformBSpline::with_times(4, &r, 0.0, dt, o), Err(Error::InvalidValue { .. })), "dt={dt}");
    }
    assert!(UniformBSpline::with_times(4, &r, f64::NAN, 1.0, o).is_err());
}

#[test]
fn hermite_bad_inputs_are_named() {
    let o = CurveOptions::default();
    let (a, b) = (q(0.1), q(0.9));
    let w = Vec3::new(0.0, 1.0, 0.0);
    let nan = Vec3::new(0.0, f64::NAN, 0.0);
    let inf = Vec3::new(f64::INFINITY, 0.0, 0.0);
    let zero = Quat::new(0.0, 0.0, 0.0, 0.0);
    let bad_q = Quat::new(f64::NAN, 0.0, 0.0, 1.0);
    for form in [Form::Local, Form::Global] {
        let o = CurveOptions { form, ..o };
        assert_eq!(Bezier::hermite(bad_q, b, w, w, (0.0, 1.0), 0, o).unwrap_err(), Error::NonFinite { arg: "q_a", index: 0 });
        assert_eq!(Bezier::hermite(a, bad_q, w, w, (0.0, 1.0), 0, o).unwrap_err(), Error::NonFinite { arg: "q_b", index: 0 });
        assert_eq!(Bezier::hermite(zero, b, w, w, (0.0, 1.0), 0, o).unwrap_err(), Error::ZeroQuaternion { arg: "q_a", index: 0 });
        assert_eq!(Bezier::hermite(a, zero, w, w, (0.0, 1.0), 0, o).unwrap_err(), Error::ZeroQuaternion { arg: "q_b", index: 0 });
        assert_eq!(Bezier::hermite(a, b, nan, w, (0.0, 1.0), 0, o).unwrap_err(), Error::NonFinite { arg: "omega_a", index: 0 });
        assert_eq!(Bezier::hermite(a, b, w, inf, (0.0, 1.0), 0, o).unwrap_err(), Error::NonFinite { arg: "omega_b", index: 0 });
    }
}

/// t outside the domain names its index (batches: the first bad one).
#[test]
fn time_outside_the_domain_names_its_index() {
    let o = CurveOptions::default();
    let c = UniformBSpline::new(4, &rots(5), o).unwrap(); // domain [0, 4]
    assert_eq!(c.eval(-0.5).unwrap_err(), Error::OutOfDomain { arg: "t", index: 0, t: -0.5, start: 0.0, end: 4.0 });
    let mut out = vec![Quat::IDENTITY; 4];
    let e = c.eval_many(&[0.0, 4.0, 4.5, -1.0], &mut out).unwrap_err();
    assert_eq!(e, Error::OutOfDomain { arg: "t", index: 2, t: 4.5, start: 0.0, end: 4.0 });
    let msg = e.to_string();
    assert!(msg.contains("t[2]") && msg.contains("4.5") && msg.contains("[0, 4]"), "{msg}");
}

/// Large inputs are read on two threads: the error still names the first bad index, whichever
/// half it is in, and signs are still aligned across the halves.
#[test]
fn large_inputs_name_the_first_bad_index_and_align_signs() {
    let n = 30_000;
    let good: Vec<Quat> = (0..n).map(|i| q(0.001 * i as f64) * if i % 3 == 0 { -1.0 } else { 1.0 }).collect();
    let c = UniformBSpline::new(4, &good, CurveOptions::default()).unwrap();
    let ctrl = c.control_rotations();
    assert!(ctrl.windows(2).all(|w| w[0].dot(w[1]) > 0.0));
    for (bad, first) in [(vec![25_000, 26_000], 25_000), (vec![7, 29_000], 7), (vec![14_999, 15_000], 14_999)] {
        let mut r = good.clone();
        r[bad[0]] = Quat::new(f64::NAN, 0.0, 0.0, 0.0);
        r[bad[1]] = Quat::new(0.0, 0.0, 0.0, 0.0);
        match UniformBSpline::new(4, &r, CurveOptions::default()) {
            Err(Error::NonFinite { index, .. }) => assert_eq!(index, first),
            other => panic!("{other:?}"),
        }
        r[bad[0]] = Quat::new(0.0, 0.0, 0.0, 0.0);
        r[bad[1]] = Quat::new(f64::NAN, 0.0, 0.0, 0.0);
        match UniformBSpline::new(4, &r, CurveOptions::default()) {
            Err(Error::ZeroQuaternion { index, .. }) => assert_eq!(index, first),
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn derivative_orders_are_checked_in_the_core_naming_the_argument() {
    use quatcurve::check_derivative_order;
    assert_eq!(check_derivative_order(0, 1, 3), Err(Error::OrderOutOfRange { arg: "order", got: 0, min: 1, max: 3 }));
    assert_eq!(check_derivative_order(4, 0, 3), Err(Error::OrderOutOfRange { arg: "order", got: 4, min: 0, max: 3 }));
    assert!(check_derivative_order(3, 1, 3).is_ok() && check_derivative_order(0, 0, 3).is_ok());
    let q = [Quat::IDENTITY, Quat::IDENTITY];
    let c = Bezier::new(&q, (0.0, 1.0), Default::default()).unwrap();
    assert_eq!(c.kinematics(0.5, 4).unwrap_err(), Error::OrderOutOfRange { arg: "order", got: 4, min: 0, max: 3 });
    let g = Bezier::new(&q, (0.0, 1.0), CurveOptions { form: Form::Global, ..Default::default() }).unwrap();
    assert_eq!(g.jacobian(0.5, 3).unwrap_err(), Error::OrderOutOfRange { arg: "order", got: 3, min: 0, max: 2 });
}

/// Issue 16: spans and knot differences that cannot be represented are named errors, not NaN.
#[test]
fn unrepresentable_spans_and_knot_differences_are_named() {
    let o = CurveOptions::default();
    let span = |r: Result<(), Error>, want: &str| match r {
        Err(Error::InvalidValue { arg, index: Some(_), reason }) => {
            assert_eq!(arg, want);
            assert!(reason.contains("not representable"), "{reason}");
        }
        other => panic!("{want}: {other:?}"),
    };
    span(BSpline::piecewise_slerp(&[0.0, 1e-310], &rots(2), o).map(|_| ()), "times");
    span(Bezier::new(&rots(3), (0.0, 1e-300), o).map(|_| ()), "times");
    span(Bezier::new(&rots(3), (-1e308, 1e308), o).map(|_| ()), "times");
    span(BSpline::new(2, &[-1e308, -1e308, -1e307, 1e307, 1e308, 1e308], &rots(4), o).map(|_| ()), "knots");
    span(UniformBSpline::with_times(4, &rots(5), 0.0, 1e-300, o).map(|_| ()), "dt");
    // t0 = inf blames t0, not dt
    assert_eq!(UniformBSpline::with_times(4, &rots(5), f64::INFINITY, 1.0, o).unwrap_err(), Error::NonFinite { arg: "t0", index: 0 });
    // representable neighbours still build and give unit quaternions
    let c = Bezier::new(&rots(3), (0.0, 1e-90), o).unwrap();
    assert!((c.eval(5e-91).unwrap().norm() - 1.0).abs() < 1e-14);
}

/// Issue 16: rates whose turn over the span is not representable name the rate argument.
#[test]
fn huge_rates_name_their_argument() {
    let o = CurveOptions::default();
    let big = Vec3::new(1e160, 0.0, 0.0);
    let e = Bezier::hermite(q(0.0), q(1.0), big, Vec3::ZERO, (0.0, 1.0), 0, o).unwrap_err();
    assert!(matches!(e, Error::InvalidValue { arg: "omega_a", .. }), "{e:?}");
    assert!(e.to_string().starts_with("omega_a[0]:"), "{e}");
    let e = Bezier::hermite(q(0.0), q(1.0), Vec3::ZERO, big, (0.0, 1.0), 0, o).unwrap_err();
    assert!(matches!(e, Error::InvalidValue { arg: "omega_b", .. }), "{e:?}");
    let mut w = vec![Vec3::ZERO; 5];
    w[2] = big;
    let ts = [0.0, 1.0, 2.0, 3.0, 4.0];
    let e = quatcurve::HermiteSpline::new(&ts, &rots(5), Some(&w), o).unwrap_err();
    assert!(matches!(e, Error::InvalidValue { arg: "angular_velocities", index: Some(2), .. }), "{e:?}");
    // a clamped end rate of 1e300 names the start condition, not "did not converge"
    let e = BSpline::interpolate(&ts, &rots(5), 4, quatcurve::EndCondition::Clamped(Vec3::new(1e300, 0.0, 0.0)), quatcurve::EndCondition::Natural, o).unwrap_err();
    assert!(matches!(e, Error::InvalidValue { arg: "start", .. }), "{e:?}");
    // moderate rates (many turns) still build
    assert!(Bezier::hermite(q(0.0), q(1.0), Vec3::new(1e6, 0.0, 0.0), Vec3::ZERO, (0.0, 1.0), 0, o).is_ok());
}

/// Issue 16: fit checks its sizes before allocating, and blames a huge gyro sample.
#[test]
fn fit_sizes_are_checked_first_and_gyro_samples_are_named() {
    use quatcurve::{FitKnots, FitOptions};
    let ts: Vec<f64> = (0..50).map(|i| i as f64 * 0.02).collect();
    let ys: Vec<Quat> = ts.iter().map(|&t| q(t)).collect();
    let plain = FitOptions::default();
    for n in [1usize << 62, 1_000_000_000_000, usize::MAX] {
        let e = BSpline::fit(&ts, &ys, FitKnots::NumControl(n), &plain).unwrap_err();
        assert!(matches!(e, Error::TooFew { arg: "times", got: 50, .. }), "{e:?}");
    }
    let smooth = FitOptions { smoothing: 1.0, ..Default::default() };
    let e = BSpline::fit(&ts, &ys, FitKnots::NumControl(10_000_000), &smooth).unwrap_err();
    assert!(matches!(e, Error::InvalidValue { arg: "num_control", .. }), "{e:?}");
    // at the bound it is accepted: 4 per sample + order
    assert!(BSpline::fit(&ts, &ys, FitKnots::NumControl(60), &smooth).is_ok());
    let mut w = vec![Vec3::ZERO; 50];
    let gy = FitOptions { angular_velocities: Some(&w), ..Default::default() };
    assert!(matches!(BSpline::fit(&ts, &ys, FitKnots::NumControl(101), &gy), Err(Error::InvalidValue { arg: "num_control", .. })));
    w[7] = Vec3::new(1e300, 0.0, 0.0);
    let gy = FitOptions { angular_velocities: Some(&w), ..Default::default() };
    let e = BSpline::fit(&ts, &ys, FitKnots::NumControl(10), &gy).unwrap_err();
    assert!(matches!(e, Error::InvalidValue { arg: "angular_velocities", index: Some(7), .. }), "{e:?}");
}

/// Issue 16: the fallible allocation helper names its argument instead of aborting.
#[test]
fn oversize_allocations_are_out_of_memory_errors() {
    let e = quatcurve::error::try_vec("t", usize::MAX / 2, 0.0f64).unwrap_err();
    assert_eq!(e, Error::OutOfMemory { arg: "t", bytes: usize::MAX });
    let e = quatcurve::error::try_vec("t", 1usize << 50, 0u8).unwrap_err();
    assert!(matches!(e, Error::OutOfMemory { arg: "t", .. }), "{e:?}");
    assert!(e.to_string().starts_with("t: cannot allocate"), "{e}");
    assert_eq!(quatcurve::error::try_vec("t", 3, 1.5).unwrap(), vec![1.5; 3]);
    let b = quatcurve::BernsteinBasis::new(5, 0.0, 1.0).unwrap();
    let ts = vec![0.5; 4];
    assert!(quatcurve::dense_cumulative_values(&b, "t", &ts).is_ok());
}

/// Issue 16: a quadrature tolerance that double precision cannot meet is refused up front
/// (it halved every piece to the maximum depth: 18 s for rel_tol = 1e-310).
#[test]
fn unmeetable_quadrature_tolerances_are_named() {
    use quatcurve::dynamics::{acceleration_energy, QuadratureOptions};
    let c = UniformBSpline::new(4, &rots(6), CurveOptions::default()).unwrap();
    for (rel, abs, arg) in [(1e-310, 0.0, "rel_tol"), (f64::NAN, 0.0, "rel_tol"), (1e-11, f64::INFINITY, "abs_tol"), (1e-11, -1.0, "abs_tol")] {
        let e = acceleration_energy(&c, &QuadratureOptions { rel_tol: rel, abs_tol: abs, ..Default::default() }).unwrap_err();
        assert!(matches!(e, Error::InvalidValue { arg: a, .. } if a == arg), "{e:?}");
    }
    assert!(acceleration_energy(&c, &QuadratureOptions { rel_tol: 1e-15, ..Default::default() }).is_ok());
}

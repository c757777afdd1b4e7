//! Outside the domain: `Extrapolate::Extend` continues the end spans (checked against each end
//! span's own formula written independently, against finite differences there, and for
//! continuity across the domain end at every derivative order), and `Extrapolate::Wrap` is the
//! periodic time map, for every curve type, the baselines, the batch forms and the Jacobians.

mod common;

use common::*;
use quatcurve::baselines::{SchlagBSpline, ShoemakeSpline, SlerpBezier, Squad};
use quatcurve::{BSpline, Curve, CurveOptions, Extrapolate, HermiteSpline, Kinematics, Quat, Vec3};

const EXTEND: CurveOptions = CurveOptions { form: quatcurve::Form::Local, extrapolate: Extrapolate::Extend, keep_signs: false };

/// Times outside `[a, b]` at a fraction of the end pieces' lengths, with a point inside each end
/// piece (where the piece's formula is read).
fn outside_times(breaks: &[f64]) -> Vec<(f64, f64)> {
    let (a, b) = (breaks[0], *breaks.last().unwrap());
    let (first, last) = (breaks[1] - a, b - breaks[breaks.len() - 2]);
    let (in_a, in_b) = (a + 0.5 * first, b - 0.5 * last);
    vec![(a - 0.3 * first, in_a), (a - 1e-3 * first, in_a), (b + 1e-3 * last, in_b), (b + 0.4 * last, in_b)]
}

fn close(x: Vec3, y: Vec3, tol: f64) -> bool {
    (x - y).norm() <= tol * (1.0 + y.norm())
}

#[test]
fn extend_is_the_end_spans_own_formula() {
    let cases = all_cases_with(Extrapolate::Extend);
    assert!(cases.len() > 40);
    for case in &cases {
        for (t, inside) in outside_times(&case.breaks) {
            let k = case.curve.kinematics(t, 3).unwrap();
            let n = case.naive.kin_piece(t, inside);
            let name = &case.name;
            assert!(rdist(k.q, n.d[0]) < 1e-11, "{name} t={t}: q {:?} vs {:?}", k.q, n.d[0]);
            assert!(close(k.omega, n.omega, 1e-10), "{name} t={t}: omega {:?} vs {:?}", k.omega, n.omega);
            assert!(close(k.alpha, n.alpha, 1e-9), "{name} t={t}: alpha {:?} vs {:?}", k.alpha, n.alpha);
            assert!(close(k.jerk, n.jerk, 1e-8), "{name} t={t}: jerk {:?} vs {:?}", k.jerk, n.jerk);
        }
    }
}

/// Each order at `t` against a central difference of the order below (world frame, where
/// `d/dt Ω_w = Ω̇_w` and `d/dt Ω̇_w = R(Ω̈ + Ω × Ω̇)`), with step `h`.
fn check_fd(c: &dyn Curve, t: f64, h: f64, name: &str) {
    let w = |t: f64| c.kinematics(t, 3).unwrap().to_world();
    let k = w(t);
    let dq = fd(|s| qa(w(s).q), t, h);
    let omega = (aq(dq) * k.q.conj()).vec() * 2.0;
    let alpha = av(fd(|s| va(w(s).omega), t, h));
    let jerk = av(fd(|s| va(w(s).alpha), t, h));
    assert!(close(omega, k.omega, 1e-7), "{name} t={t}: omega fd {omega:?} vs {:?}", k.omega);
    assert!(close(alpha, k.alpha, 1e-6), "{name} t={t}: alpha fd {alpha:?} vs {:?}", k.alpha);
    assert!(close(jerk, k.jerk, 1e-5), "{name} t={t}: jerk fd {jerk:?} vs {:?}", k.jerk);
}

/// Kinematics at the domain end from inside and just outside agree at every order.
fn check_continuous_at_ends(c: &dyn Curve, name: &str) {
    let (a, b) = c.domain();
    let eps = 1e-9 * (b - a);
    let rate = max_rate(c);
    for (end, out) in [(a, a - eps), (b, b + eps)] {
        let (k, o) = (c.kinematics(end, 3).unwrap(), c.kinematics(out, 3).unwrap());
        assert!(rdist(k.q, o.q) < 2.0 * eps * (1.0 + rate), "{name} at {end}: q");
        for (x, y, what) in [(k.omega, o.omega, "omega"), (k.alpha, o.alpha, "alpha"), (k.jerk, o.jerk, "jerk")] {
            assert!(close(y, x, 1e-6), "{name} at {end}: {what} {x:?} vs {y:?}");
        }
    }
}

#[test]
fn extend_matches_finite_differences_and_is_continuous_at_the_ends() {
    for case in all_cases_with(Extrapolate::Extend) {
        let piece = min_piece(&case.breaks);
        let h = 1e-3 * piece.min(1.0 / (1.0 + max_rate(case.curve.as_ref())));
        for (t, _) in outside_times(&case.breaks) {
            if (t - case.breaks[0]).abs() > 2.0 * h && (t - case.breaks.last().unwrap()).abs() > 2.0 * h {
                check_fd(case.curve.as_ref(), t, h, &case.name);
            }
        }
        check_continuous_at_ends(case.curve.as_ref(), &case.name);
    }
}

fn keys(n: usize) -> (Vec<f64>, Vec<Quat>) {
    let mut rng = Rng::new(11);
    let times: Vec<f64> = (0..n).map(|i| i as f64 * 0.7 + if i % 2 == 1 { 0.15 } else { 0.0 }).collect();
    (times, rng.chain(n, 0.8))
}

#[test]
fn extend_for_the_hermite_spline_and_the_baselines() {
    let (times, q) = keys(6);
    let uniform: Vec<f64> = (0..6).map(|i| i as f64 * 0.5).collect();
    let curves: Vec<(&str, Box<dyn Curve>)> = vec![
        ("hermite spline", Box::new(HermiteSpline::new(&times, &q, None, EXTEND).unwrap())),
        ("slerp bezier", Box::new(SlerpBezier::new(&q[..4], (0.5, 1.5), EXTEND).unwrap())),
        ("shoemake", Box::new(ShoemakeSpline::new(&uniform, &q, EXTEND).unwrap())),
        ("squad", Box::new(Squad::new(&uniform, &q, EXTEND).unwrap())),
        ("schlag", Box::new(SchlagBSpline::new(&q, 0.0, 0.5, EXTEND).unwrap())),
    ];
    for (name, c) in &curves {
        let (a, b) = c.domain();
        for t in [a - 0.2, a - 0.05, b + 0.05, b + 0.2] {
            check_fd(c.as_ref(), t, 1e-4, name);
        }
        check_continuous_at_ends(c.as_ref(), name);
    }
    // Squad's end segment written out with slerp at u > 1 (its own formula continued).
    let c = Squad::new(&uniform, &q, EXTEND).unwrap();
    let s = c.inner_rotations();
    let qs = c.eval(2.5).unwrap(); // the last keyframe, sign-aligned as the curve holds it
    let last = if qs.dot(q[5]) < 0.0 { -q[5] } else { q[5] };
    let prev = c.eval(2.0).unwrap();
    for t in [2.6, 3.1] {
        let u = (t - 2.0) / 0.5;
        let want = prev.slerp(last, u).slerp(s[4].slerp(s[5], u), 2.0 * u * (1.0 - u));
        assert!(rdist(c.eval(t).unwrap(), want) < 1e-12, "squad t={t}");
    }
}

#[test]
fn wrap_is_the_curve_at_the_wrapped_time() {
    let wrap_opts = CurveOptions { extrapolate: Extrapolate::Wrap, ..Default::default() };
    let (times, q) = keys(6);
    let c = BSpline::piecewise_slerp(&times, &q, wrap_opts).unwrap();
    let h = HermiteSpline::new(&times, &q, None, wrap_opts).unwrap();
    let s = Squad::new(&times, &q, wrap_opts).unwrap();
    for cases in [all_cases_with(Extrapolate::Wrap)] {
        let mut curves: Vec<(String, &dyn Curve)> = cases.iter().map(|c| (c.name.clone(), c.curve.as_ref() as &dyn Curve)).collect();
        curves.extend([("slerp".to_string(), &c as &dyn Curve), ("hermite spline".into(), &h), ("squad".into(), &s)]);
        for (name, c) in curves {
            let (a, b) = c.domain();
            let len = b - a;
            // (fractions that wrap away from knots, where the higher derivatives jump)
            for t in [a - 2.3173 * len, a - 0.2137 * len, b + 0.0917 * len, b + 3.6231 * len, b + len] {
                // the wrapped time, written independently: t − L⌊(t − a)/L⌋
                let tw = t - len * ((t - a) / len).floor();
                let (k, kw) = (c.kinematics(t, 3).unwrap(), c.kinematics(tw.clamp(a, b), 3).unwrap());
                assert!(rdist(k.q, kw.q) < 1e-9, "{name} t={t}");
                for (x, y) in [(k.omega, kw.omega), (k.alpha, kw.alpha), (k.jerk, kw.jerk)] {
                    assert!(close(x, y, 1e-7), "{name} t={t}: {x:?} vs {y:?}");
                }
            }
        }
    }
}

#[test]
fn batch_forms_and_jacobians_follow_the_extrapolation() {
    let (times, q) = keys(6);
    for e in [Extrapolate::Extend, Extrapolate::Wrap, Extrapolate::Clamp] {
        let c = BSpline::piecewise_slerp(&times, &q, CurveOptions { extrapolate: e, ..Default::default() }).unwrap();
        let (a, b) = c.domain();
        let ts = [a - 0.7, a, 0.5 * (a + b), b, b + 0.3, b + 2.0 * (b - a) + 0.1];
        let mut out = vec![Quat::IDENTITY; ts.len()];
        c.eval_many(&ts, &mut out).unwrap();
        let mut ks = vec![Kinematics::default(); ts.len()];
        c.kinematics_many(&ts, 3, &mut ks).unwrap();
        for (i, &t) in ts.iter().enumerate() {
            let k = c.kinematics(t, 3).unwrap();
            assert_eq!(out[i], c.eval(t).unwrap(), "{e:?} t={t}");
            assert_eq!(ks[i], k, "{e:?} t={t}");
            let j = c.jacobian(t, 2).unwrap();
            assert!(!j.blocks.is_empty());
            if e == Extrapolate::Extend && !(t >= a && t <= b) {
                // the rates keep moving outside: a rate block is not zero
                assert!(j.blocks.iter().any(|blk| blk[1].iter().flatten().any(|v| v.abs() > 1e-9)), "t={t}");
            }
        }
    }
    let c = BSpline::piecewise_slerp(&times, &q, Default::default()).unwrap();
    assert!(matches!(c.eval(-1.0), Err(quatcurve::Error::OutOfDomain { arg: "t", index: 0, .. })));
}

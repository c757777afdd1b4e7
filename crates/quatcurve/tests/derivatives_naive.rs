//! Every curve type against the plain product-rule implementation in `common` (the full product
//! `q0 · Π exp(ω_i B̃_i)` differentiated term by term with quaternion arithmetic, basis values by
//! direct Bernstein sums / Cox–de Boor): orientation, body and world Ω, Ω̇, Ω̈, and the quaternion
//! derivatives `d^m q/dt^m`, inside every piece and exactly at every knot and both ends.

mod common;
use common::*;
use quatcurve::Curve;

fn rel(a: quatcurve::Vec3, b: quatcurve::Vec3, scale: f64) -> f64 {
    vdist(a, b) / scale
}

fn errors(k: &quatcurve::Kinematics, nk: &NaiveKin, tscale: f64) -> [(&'static str, f64); 11] {
    let s1 = (1.0 / tscale).max(nk.omega.norm());
    let s2 = (s1 / tscale).max(nk.alpha.norm());
    let s3 = (s2 / tscale).max(nk.jerk.norm());
    let w = k.to_world();
    [
        ("q", qdist(k.q, nk.d[0])),
        ("omega", rel(k.omega, nk.omega, s1)),
        ("alpha", rel(k.alpha, nk.alpha, s2)),
        ("jerk", rel(k.jerk, nk.jerk, s3)),
        ("omega_w", rel(w.omega, nk.omega_w, s1)),
        ("alpha_w", rel(w.alpha, nk.alpha_w, s2)),
        ("jerk_w", rel(w.jerk, nk.jerk_w, s3)),
        ("dq1", qdist(k.quat_derivative(1), nk.d[1]) / s1),
        ("dq2", qdist(k.quat_derivative(2), nk.d[2]) / s2),
        ("dq3", qdist(k.quat_derivative(3), nk.d[3]) / s3),
        ("norm", (k.q.norm() - 1.0).abs()),
    ]
}

#[test]
fn every_curve_matches_the_plain_product_rule() {
    let mut failures = Vec::new();
    for case in all_cases() {
        let c: &dyn Curve = &*case.curve;
        let (_, b) = c.domain();
        let mut ts = interior_samples(&case.breaks, &[0.0, 0.1, 0.37, 0.5, 0.81]);
        ts.push(b);
        let tscale = min_piece(&case.breaks).min(1.0 / (1.0 + max_rate(c)));
        let mut worst = (0.0f64, "", 0.0);
        for &t in &ts {
            let k = c.kinematics(t, 3).unwrap();
            // At a knot the engine uses the span to the right, except at the domain end. The
            // uniform default finds its span from (t − t0)/dt, so at a knot t0 + j·dt computed in
            // floating point it may land on either side: accept either one-sided limit there.
            let sides: &[bool] = if t == b {
                &[true]
            } else if case.name.starts_with("uniform") && case.breaks.contains(&t) {
                &[false, true]
            } else {
                &[false]
            };
            let mut best = (f64::INFINITY, "", t);
            for &left in sides {
                let e = errors(&k, &case.naive.kin(t, left), tscale);
                for (name, e) in e {
                    assert!(e.is_finite(), "{} {name} t={t}", case.name);
                }
                let m = e.iter().cloned().fold(("", 0.0f64), |acc, x| if x.1 > acc.1 { x } else { acc });
                if m.1 < best.0 {
                    best = (m.1, m.0, t);
                }
            }
            if best.0 > worst.0 {
                worst = best;
            }
        }
        println!("{:40} worst {:8} {:.2e} at t={:.4}", case.name, worst.1, worst.0, worst.2);
        if worst.0 > 1e-13 {
            failures.push(format!("{}: {} rel err {:.3e} at t={}", case.name, worst.1, worst.0, worst.2));
        }
    }
    assert!(failures.is_empty(), "product-rule mismatches:\n{}", failures.join("\n"));
}

/// The naive reference itself must be right: its q' is the FD of its q, and so on (a check of
/// the checker, so that agreement above means something).
#[test]
fn the_plain_reference_is_consistent_with_its_own_finite_differences() {
    for case in all_cases().into_iter().step_by(3) {
        let tscale = min_piece(&case.breaks).min(1.0 / (1.0 + max_rate(&*case.curve)));
        let h = 2e-3 * tscale;
        for t in interior_samples(&case.breaks, &[0.3, 0.6]) {
            let d = case.naive.derivs(t, false);
            for m in 1..4 {
                let f = fd(|s| qa(case.naive.derivs(s, false)[m - 1]), t, h);
                let scale = tscale.powi(-(m as i32)).max(d[m].norm());
                assert!(qdist(aq(f), d[m]) <= 1e-9 * scale, "{} m={m} t={t}", case.name);
            }
        }
    }
}

/// `keep_signs`: the signs are used as given, so a negative dot product makes the curve go the
/// long way (|ω_i| > π/2); the product rule with unaligned increments agrees.
#[test]
fn keep_signs_uses_the_given_signs() {
    use quatcurve::{BSpline, Bezier, CurveOptions};
    let mut rng = Rng::new(71);
    for form in FORMS {
        let o = CurveOptions { form, keep_signs: true, ..Default::default() };
        let mut rots = rng.chain(6, 1.0);
        rots[2] = -rots[2]; // force at least one long step
        let bez = Bezier::new(&rots, (0.0, 1.0), o).unwrap();
        let knots: Vec<f64> = (0..10).map(|i| 0.5 * i as f64).collect();
        let bsp = BSpline::new(4, &knots, &rots, o).unwrap();
        let times: Vec<f64> = (0..6).map(|i| i as f64 * 0.3).collect();
        let sl = BSpline::piecewise_slerp(&times, &rots, o).unwrap();
        assert!(bez.increments().iter().any(|w| w.norm() > std::f64::consts::FRAC_PI_2), "no long step");
        let mut kn_s = vec![0.0];
        kn_s.extend_from_slice(&times);
        kn_s.push(1.5);
        let cases: Vec<(&str, &dyn Curve, NaiveBasis)> = vec![
            ("bezier", &bez, NaiveBasis::Bernstein { n: 5, t0: 0.0, t1: 1.0 }),
            ("bspline", &bsp, NaiveBasis::Knots { k: 4, knots: knots.clone() }),
            ("slerp", &sl, NaiveBasis::Knots { k: 2, knots: kn_s }),
        ];
        for (name, c, basis) in cases {
            let naive = Naive::from_rotations_keep_signs(form, &rots, basis);
            let aligned = Naive::from_rotations(form, &rots, naive.basis.clone());
            let (a, b) = c.domain();
            let mut differs = false;
            for i in 0..=30 {
                let t = if i == 30 { b } else { a + (b - a) * (i as f64 + 0.5) / 31.0 };
                let k = c.kinematics(t, 3).unwrap();
                let nk = naive.kin(t, t == b);
                let e = errors(&k, &nk, 0.1);
                for (what, err) in e {
                    assert!(err < 1e-12, "{form:?} {name} t={t}: {what} err {err:e}");
                }
                differs |= rdist(k.q, aligned.kin(t, t == b).d[0]) > 1e-3;
            }
            assert!(differs, "{form:?} {name}: keep_signs made no difference");
        }
    }
}

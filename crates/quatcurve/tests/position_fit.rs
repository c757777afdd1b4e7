//! Position curves for poses: the periodic interpolating B-spline in R³ (closed seam, the
//! periodic orientation interpolation's knots) and the least-squares fit with the physical
//! smoothing `λ ∫|p''|² dt`, alone and as the two halves of a rigid motion.

use quatcurve::{
    BSpline, EndCondition, Error, FitKnots, FitOptions, KeyframeEnd, PositionBSpline, PositionPath, Quat,
    RigidMotion, Vec3,
};

mod common;
use common::Xorshift as Rng;

/// Keyframe times with uneven steps and a closed loop of positions (last = first).
fn closed_loop(m: usize) -> (Vec<f64>, Vec<Vec3>) {
    let mut rng = Rng(11);
    let mut t = vec![0.0];
    for _ in 0..m {
        t.push(t.last().unwrap() + 0.4 + 0.8 * rng.uniform());
    }
    let mut p: Vec<Vec3> = (0..m).map(|_| rng.normal_vec3(2.0)).collect();
    p.push(p[0]);
    (t, p)
}

#[test]
fn periodic_position_spline_passes_through_keys_and_closes_its_seam() {
    for k in [2, 4, 6] {
        for m in [2, 3, 7, 20] {
            let (t, p) = closed_loop(m);
            let c = PositionBSpline::interpolate_periodic(&t, &p, k).unwrap();
            for (j, &tj) in t.iter().enumerate() {
                assert!((c.position(tj).unwrap() - p[j]).norm() < 1e-10, "k={k} m={m} j={j}");
            }
            let (a, b) = (c.position_kinematics(t[0], 3).unwrap(), c.position_kinematics(t[m], 3).unwrap());
            let scale = 1.0 + a.velocity.norm() + a.acceleration.norm();
            assert!((a.position - b.position).norm() < 1e-9 * scale, "k={k} m={m}");
            if k >= 4 {
                assert!((a.velocity - b.velocity).norm() < 1e-9 * scale, "k={k} m={m}");
                assert!((a.acceleration - b.acceleration).norm() < 1e-9 * scale, "k={k} m={m}");
            }
            if k >= 6 {
                assert!((a.jerk - b.jerk).norm() < 1e-8 * (1.0 + a.jerk.norm()), "k={k} m={m}");
            }
        }
    }
}

#[test]
fn periodic_position_spline_converges_to_a_periodic_curve() {
    // a circle sampled at m uneven times: the error falls like h⁴ for the cubic
    let f = |t: f64| Vec3::new(t.cos(), t.sin(), (2.0 * t).sin());
    let mut errs = Vec::new();
    for m in [16, 32] {
        let t: Vec<f64> = (0..=m).map(|j| core::f64::consts::TAU * (j as f64 + 0.3 * (j % 2) as f64 * (j < m) as u8 as f64) / m as f64).collect();
        let mut p: Vec<Vec3> = t.iter().map(|&x| f(x)).collect();
        p[m] = p[0];
        let c = PositionBSpline::interpolate_periodic(&t, &p, 4).unwrap();
        let e = (0..=400).map(|s| core::f64::consts::TAU * s as f64 / 400.0).map(|x| (c.position(x).unwrap() - f(x)).norm()).fold(0.0, f64::max);
        errs.push(e);
    }
    assert!(errs[0] < 1e-2 && errs[1] < errs[0] / 10.0, "{errs:?}");
}

#[test]
fn periodic_errors_name_the_argument() {
    let (t, mut p) = closed_loop(5);
    assert!(matches!(PositionBSpline::interpolate_periodic(&t, &p, 3), Err(Error::InvalidValue { arg: "order", .. })));
    assert!(matches!(PositionBSpline::interpolate_periodic(&t[..2], &p[..2], 4), Err(Error::TooFew { arg: "times", .. })));
    let per = EndCondition::Periodic;
    assert!(matches!(PositionBSpline::interpolate_ends(&t, &p, 4, per, EndCondition::Natural), Err(Error::InvalidValue { arg: "start", .. })));
    assert!(PositionBSpline::interpolate_ends(&t, &p, 4, per, per).is_ok());
    p[5].x += 1e-3;
    assert!(matches!(PositionBSpline::interpolate_periodic(&t, &p, 4), Err(Error::InvalidValue { arg: "positions", index: Some(5), .. })));
    p[2].y = f64::NAN;
    assert!(matches!(PositionBSpline::interpolate_periodic(&t, &p, 4), Err(Error::NonFinite { arg: "positions", index: 2 })));
}

#[test]
fn periodic_motion_closes_both_halves() {
    let (t, p) = closed_loop(6);
    let mut rng = Rng(5);
    let mut q: Vec<Quat> = (0..6).map(|_| Quat::from_rotation_vector(rng.normal_vec3(1.0))).collect();
    q.push(q[0]);
    let per = KeyframeEnd { position: EndCondition::Periodic, orientation: EndCondition::Periodic };
    for k in [4, 6] {
        let m = RigidMotion::interpolate_with(&t, &p, &q, k, per, per, &Default::default()).unwrap().0;
        for j in 0..t.len() {
            let pose = m.pose(t[j]).unwrap();
            assert!((pose.position - p[j]).norm() < 1e-10 && pose.rotation.dot(q[j]).abs() > 1.0 - 1e-12, "k={k} j={j}");
        }
        let (a, b) = (m.kinematics(t[0], 2).unwrap(), m.kinematics(t[6], 2).unwrap());
        assert!((a.linear.velocity - b.linear.velocity).norm() < 1e-9 * (1.0 + a.linear.velocity.norm()));
        assert!((a.linear.acceleration - b.linear.acceleration).norm() < 1e-9 * (1.0 + a.linear.acceleration.norm()));
        assert!((a.angular.omega - b.angular.omega).norm() < 1e-9 * (1.0 + a.angular.omega.norm()));
        assert!((a.angular.alpha - b.angular.alpha).norm() < 1e-9 * (1.0 + a.angular.alpha.norm()));
    }
}

/// `∫|p''|² dt` by a fine midpoint rule (independent of the fit's Gauss–Legendre nodes).
fn bending(c: &PositionBSpline) -> f64 {
    let (a, b) = c.domain();
    let n = 20_000;
    let h = (b - a) / n as f64;
    (0..n).map(|i| c.position_kinematics(a + (i as f64 + 0.5) * h, 2).unwrap().acceleration.norm_squared() * h).sum()
}

fn clamped_knots(k: usize, n: usize, a: f64, b: f64) -> Vec<f64> {
    let inner = n - k;
    let mut kn = vec![a; k];
    kn.extend((1..=inner).map(|j| a + (b - a) * j as f64 / (inner + 1) as f64));
    kn.extend(std::iter::repeat(b).take(k));
    kn
}

#[test]
fn least_squares_fit_reproduces_its_own_space_and_smoothing_trades_residual_for_bending() {
    let ts: Vec<f64> = (0..300).map(|i| i as f64 * 0.01).collect();
    let kn = clamped_knots(4, 12, 0.0, 2.99);
    // a cubic lies in the spline space: reproduced to round-off, whatever the weights
    let cubic = |t: f64| Vec3::new(t * t * t - t, 2.0 * t * t, 1.0 - t);
    let ys: Vec<Vec3> = ts.iter().map(|&t| cubic(t)).collect();
    let w: Vec<f64> = (0..ts.len()).map(|i| 0.5 + (i % 3) as f64).collect();
    let (c, rms) = PositionBSpline::fit(4, &kn, &ts, &ys, Some(&w), 0.0).unwrap();
    assert!(rms < 1e-12, "{rms}");
    assert!((c.position(1.234).unwrap() - cubic(1.234)).norm() < 1e-12);
    // noisy samples: the residual grows and the bending energy falls with λ
    let mut rng = Rng(3);
    let noisy: Vec<Vec3> = ts.iter().map(|&t| Vec3::new(t.sin(), (2.0 * t).cos(), t) + rng.normal_vec3(0.05)).collect();
    let mut last = (0.0, f64::INFINITY);
    for lam in [0.0, 1e-4, 1e-2, 1.0] {
        let (c, rms) = PositionBSpline::fit(4, &kn, &ts, &noisy, None, lam).unwrap();
        let e = bending(&c);
        assert!(rms >= last.0 - 1e-15 && e < last.1, "λ={lam}: rms {rms} vs {}, energy {e} vs {}", last.0, last.1);
        last = (rms, e);
    }
    // with smoothing, more controls than samples are fine
    let many = clamped_knots(4, 40, 0.0, 2.99);
    assert!(PositionBSpline::fit(4, &many, &ts[..20], &noisy[..20], None, 0.0).is_err());
    let (c, _) = PositionBSpline::fit(4, &many, &ts[..20], &noisy[..20], None, 1e-3).unwrap();
    assert!(c.position(2.5).unwrap().is_finite());
}

#[test]
fn fit_errors_name_the_argument_and_index() {
    let ts: Vec<f64> = (0..30).map(|i| i as f64 * 0.1).collect();
    let ys: Vec<Vec3> = ts.iter().map(|&t| Vec3::new(t, 0.0, 0.0)).collect();
    let kn = clamped_knots(4, 6, 0.0, ts[29]);
    let fit = |ts: &[f64], ys: &[Vec3], w: Option<&[f64]>, lam: f64| PositionBSpline::fit(4, &kn, ts, ys, w, lam).map(|_| ());
    let mut bad = ys.clone();
    bad[7].z = f64::INFINITY;
    assert_eq!(fit(&ts, &bad, None, 0.0), Err(Error::NonFinite { arg: "positions", index: 7 }));
    let mut bt = ts.clone();
    bt[4] = -1.0;
    assert!(matches!(fit(&bt, &ys, None, 0.0), Err(Error::NotIncreasing { arg: "times", index: 4, .. })));
    let mut out = ts.clone();
    out[29] = 5.0;
    assert!(matches!(fit(&out, &ys, None, 0.0), Err(Error::OutOfDomain { arg: "times", index: 29, .. })));
    let mut w = vec![1.0; 30];
    w[3] = -1.0;
    let r = fit(&ts, &ys, Some(&w), 0.0);
    assert!(matches!(r, Err(Error::InvalidValue { arg: "weights", index: Some(3), .. })), "{r:?}");
    w[3] = f64::NAN;
    assert!(matches!(fit(&ts, &ys, Some(&w), 0.0), Err(Error::NonFinite { arg: "weights", index: 3 })));
    assert!(matches!(fit(&ts, &ys, Some(&[0.0; 30]), 0.0), Err(Error::InvalidValue { arg: "weights", .. })));
    assert!(matches!(fit(&ts, &ys, Some(&w[..5]), 0.0), Err(Error::WrongCount { arg: "weights", .. })));
    assert!(matches!(fit(&ts, &ys[..29], None, 0.0), Err(Error::WrongCount { arg: "positions", .. })));
    assert!(matches!(fit(&ts, &ys, None, -1.0), Err(Error::InvalidValue { arg: "smoothing", .. })));
    assert!(matches!(fit(&ts, &ys, None, f64::NAN), Err(Error::InvalidValue { arg: "smoothing", .. })));
    // all samples in the first half: the last controls are not determined without smoothing
    let early: Vec<f64> = (0..30).map(|i| i as f64 * 0.02).collect();
    assert!(matches!(fit(&early, &ys, None, 0.0), Err(Error::InvalidValue { arg: "times", .. })));
    assert!(fit(&early, &ys, None, 1e-3).is_ok());
}

#[test]
fn both_halves_of_a_fitted_motion_share_the_knots() {
    let ts: Vec<f64> = (0..200).map(|i| i as f64 * 0.02).collect();
    let qs: Vec<Quat> = ts.iter().map(|&t| Quat::from_rotation_vector(Vec3::new(t.sin(), 0.3 * t, 0.0))).collect();
    let ps: Vec<Vec3> = ts.iter().map(|&t| Vec3::new(t, t.cos(), 0.0)).collect();
    let (q, _) = BSpline::fit(&ts, &qs, FitKnots::NumControl(10), &FitOptions::default()).unwrap();
    let (p, rms) = PositionBSpline::fit(4, q.basis().knots(), &ts, &ps, None, 0.0).unwrap();
    assert!(rms < 1e-3);
    assert_eq!(p.basis().knots(), q.basis().knots());
    let m = RigidMotion::new(p, q).unwrap();
    assert_eq!(m.domain(), (0.0, ts[199]));
    assert!(m.orientation_curve().breakpoints().len() == 8);
}

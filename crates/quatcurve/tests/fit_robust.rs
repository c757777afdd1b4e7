//! BSpline::fit: non-convergence is an error carrying the report; robust losses against a noise
//! burst; gyro samples at their own times with a constant bias estimated.

use quatcurve::{BSpline, Curve, CurveOptions, Error, FitKnots, FitOptions, Form, Loss, Quat, Vec3};

mod common;
use common::{fit_truth, Xorshift as Rng};

fn truth(n: usize) -> BSpline {
    fit_truth(n, Form::Local)
}

fn angle(a: Quat, b: Quat) -> f64 {
    (a.conj() * b).to_rotation_vector().norm()
}

fn samples(c0: &BSpline, n: usize, sigma: f64, seed: u64) -> (Vec<f64>, Vec<Quat>) {
    let mut rng = Rng(seed);
    let ts: Vec<f64> = (0..n).map(|i| 10.0 * i as f64 / (n - 1) as f64).collect();
    let ys = ts.iter().map(|&t| c0.eval(t).unwrap() * Quat::from_rotation_vector(rng.normal_vec3(sigma))).collect();
    (ts, ys)
}

#[test]
fn a_fit_out_of_iterations_is_an_error_with_its_report_unless_allowed() {
    let c0 = truth(15);
    let (ts, ys) = samples(&c0, 3000, 0.01, 99);
    let o = FitOptions { max_iterations: 1, ..Default::default() };
    let e = BSpline::fit(&ts, &ys, FitKnots::NumControl(15), &o).unwrap_err();
    let Error::FitNoConvergence(rep) = &e else { panic!("{e:?}") };
    assert!(!rep.converged && rep.iterations == 1 && rep.cost > 0.0, "{rep:?}");
    assert!(e.to_string().contains("did not converge after 1 iterations"), "{e}");
    let o = FitOptions { max_iterations: 1, allow_unconverged: true, ..Default::default() };
    let (_, r2) = BSpline::fit(&ts, &ys, FitKnots::NumControl(15), &o).unwrap();
    assert_eq!(r2, **rep);
    // with enough iterations the same problem converges, to a much lower cost
    let (_, r3) = BSpline::fit(&ts, &ys, FitKnots::NumControl(15), &FitOptions::default()).unwrap();
    assert!(r3.converged && r3.iterations > 1 && r3.cost < rep.cost, "{r3:?} vs {rep:?}");
}

/// The loss functions against their definitions (scipy.optimize.least_squares'), with ρ' by
/// central differences.
#[test]
fn losses_are_scipys() {
    for z in [0.0, 0.3, 1.0, 2.5, 40.0] {
        assert_eq!(Loss::Linear.rho(z).0, z);
        let h = if z <= 1.0 { z } else { 2.0 * z.sqrt() - 1.0 };
        assert!((Loss::Huber.rho(z).0 - h).abs() < 1e-15);
        assert!((Loss::Cauchy.rho(z).0 - (1.0 + z).ln()).abs() < 1e-15);
        for l in [Loss::Linear, Loss::Huber, Loss::Cauchy] {
            if z > 0.0 && z != 1.0 {
                let d = 1e-6 * z;
                let fd = (l.rho(z + d).0 - l.rho(z - d).0) / (2.0 * d);
                assert!((l.rho(z).1 - fd).abs() < 1e-7 * (1.0 + fd.abs()), "{l:?} z={z}");
            }
        }
    }
}

/// A burst of 40 wild samples (rotations of up to ~1.7 rad off) among 2,000 with 0.01 rad noise,
/// a control every 0.1 s: the linear loss bends the curve toward them; with a scale of 0.03 rad
/// Huber (bounded influence) cuts the damage to a quarter or less, Cauchy (redescending) keeps
/// the curve within 0.03 rad and its rates within a tenth of the linear fit's error.
#[test]
fn robust_losses_ignore_a_noise_burst() {
    let c0 = truth(15);
    let (ts, mut ys) = samples(&c0, 2000, 0.01, 5);
    let mut rng = Rng(77);
    for y in ys.iter_mut().skip(1000).take(40) {
        *y = *y * Quat::from_rotation_vector(rng.normal_vec3(1.0));
    }
    let burst = |c: &BSpline| {
        let (mut qe, mut we) = (0.0f64, 0.0f64);
        for i in 0..=100 {
            let t = 4.9 + 0.3 * i as f64 / 100.0;
            let (k, k0) = (c.kinematics(t, 1).unwrap(), c0.kinematics(t, 1).unwrap());
            qe = qe.max(angle(k.q, k0.q));
            we = we.max((k.omega - k0.omega).norm());
        }
        (qe, we)
    };
    let fit = |loss| {
        let o = FitOptions { loss, loss_scale: 0.03, ..Default::default() };
        let (c, rep) = BSpline::fit(&ts, &ys, FitKnots::NumControl(100), &o).unwrap();
        assert!(rep.converged, "{loss:?} {rep:?}");
        burst(&c)
    };
    let (lin_q, lin_w) = fit(Loss::Linear);
    assert!(lin_q > 0.1 && lin_w > 1.0, "the burst should spoil the linear fit: {lin_q} rad, {lin_w} rad/s");
    for (loss, qmax, wmax) in [(Loss::Huber, 0.25 * lin_q, 0.25 * lin_w), (Loss::Cauchy, 0.03, 0.1 * lin_w)] {
        let (q, w) = fit(loss);
        println!("{loss:?}: curve error {q:.4} rad, rate error {w:.3} rad/s (linear {lin_q:.3}, {lin_w:.2})");
        assert!(q < qmax && w < wmax, "{loss:?}: {q} rad, {w} rad/s vs linear {lin_q}, {lin_w}");
    }
}

/// An IMU at 173 Hz (its own times, starting 3 ms after the orientation source at 50 Hz) with a
/// constant bias: estimated to within 2e-3 rad/s per axis; the fitted rates then match the truth,
/// and the estimate satisfies its own normal equation (mean of ω_j − Ω(u_j) is b).
#[test]
fn gyro_at_its_own_rate_with_a_bias() {
    let c0 = truth(12);
    let (ts, ys) = samples(&c0, 501, 0.01, 11);
    let mut rng = Rng(21);
    let gt: Vec<f64> = (0..1700).map(|j| 0.003 + j as f64 / 173.0).collect();
    let b = Vec3::new(0.05, -0.03, 0.02);
    let ws: Vec<Vec3> = gt.iter().map(|&t| c0.kinematics(t, 1).unwrap().omega + b + rng.normal_vec3(0.02)).collect();
    let base = FitOptions { angular_velocities: Some(&ws), gyro_times: Some(&gt), gyro_weight: 0.5, ..Default::default() };
    let rate_err = |c: &BSpline| {
        gt.iter().step_by(7).map(|&t| (c.kinematics(t, 1).unwrap().omega - c0.kinematics(t, 1).unwrap().omega).norm()).fold(0.0, f64::max)
    };
    let (c_nb, r_nb) = BSpline::fit(&ts, &ys, FitKnots::NumControl(40), &base).unwrap();
    assert_eq!(r_nb.gyro_bias, Vec3::ZERO);
    let o = FitOptions { estimate_gyro_bias: true, ..base };
    let (c, rep) = BSpline::fit(&ts, &ys, FitKnots::NumControl(40), &o).unwrap();
    assert!(rep.converged, "{rep:?}");
    let e = rep.gyro_bias - b;
    println!("bias {:?} (true {b:?}), error {:.2e}; rate error {:.4} vs {:.4} without", rep.gyro_bias, e.norm(), rate_err(&c), rate_err(&c_nb));
    assert!(e.x.abs() < 2e-3 && e.y.abs() < 2e-3 && e.z.abs() < 2e-3, "{:?}", rep.gyro_bias);
    assert!(rate_err(&c) < 0.5 * rate_err(&c_nb), "{} vs {}", rate_err(&c), rate_err(&c_nb));
    assert!(rep.rms_angular_velocity < r_nb.rms_angular_velocity);
    let mean = gt.iter().zip(&ws).fold(Vec3::ZERO, |m, (&t, w)| m + (*w - c.kinematics(t, 1).unwrap().omega)) * (1.0 / gt.len() as f64);
    assert!((mean - rep.gyro_bias).norm() < 1e-7, "{mean:?} vs {:?}", rep.gyro_bias);
}

#[test]
fn gyro_and_loss_options_are_checked() {
    let ts: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
    let ys = vec![Quat::IDENTITY; 50];
    let g = vec![Vec3::ZERO; 20];
    let gt: Vec<f64> = (0..20).map(|i| i as f64 * 0.2).collect();
    let nc = FitKnots::NumControl(6);
    let o = FitOptions { gyro_times: Some(&gt), ..Default::default() };
    assert!(matches!(BSpline::fit(&ts, &ys, nc, &o), Err(Error::InvalidValue { arg: "gyro_times", .. })));
    let o = FitOptions { estimate_gyro_bias: true, ..Default::default() };
    assert!(matches!(BSpline::fit(&ts, &ys, nc, &o), Err(Error::InvalidValue { arg: "estimate_gyro_bias", .. })));
    let o = FitOptions { angular_velocities: Some(&g), ..Default::default() };
    assert!(matches!(BSpline::fit(&ts, &ys, nc, &o), Err(Error::WrongCount { arg: "angular_velocities", .. })));
    let mut late = gt.clone();
    late[19] = 5.0;
    let o = FitOptions { angular_velocities: Some(&g), gyro_times: Some(&late), ..Default::default() };
    assert!(matches!(BSpline::fit(&ts, &ys, nc, &o), Err(Error::OutOfDomain { arg: "gyro_times", index: 19, .. })));
    let mut back = gt.clone();
    back[3] = 0.0;
    let o = FitOptions { angular_velocities: Some(&g), gyro_times: Some(&back), ..Default::default() };
    assert_eq!(BSpline::fit(&ts, &ys, nc, &o).unwrap_err(), Error::NotIncreasing { arg: "gyro_times", index: 3, strict: false });
    let o = FitOptions { angular_velocities: Some(&g), gyro_times: Some(&gt), estimate_gyro_bias: true, curve: CurveOptions { form: Form::Global, ..Default::default() }, ..Default::default() };
    assert!(matches!(BSpline::fit(&ts, &ys, nc, &o), Err(Error::InvalidValue { arg: "estimate_gyro_bias", .. })));
    for s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let o = FitOptions { loss: Loss::Huber, loss_scale: s, ..Default::default() };
        assert!(matches!(BSpline::fit(&ts, &ys, nc, &o), Err(Error::InvalidValue { arg: "loss_scale", .. })), "{s}");
    }
    // gyro at its own times without a bias: fine
    let o = FitOptions { angular_velocities: Some(&g), gyro_times: Some(&gt), ..Default::default() };
    assert!(BSpline::fit(&ts, &ys, nc, &o).is_ok());
}

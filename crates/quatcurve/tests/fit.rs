//! BSpline::fit: recovers a known spline from noisy orientation (and gyro) samples; errors.

use quatcurve::{BSpline, Curve, CurveOptions, Error, FitKnots, FitOptions, Form, Quat, Vec3};

mod common;
use common::{fit_truth as truth, Xorshift as Rng};


fn angle(a: Quat, b: Quat) -> f64 {
    (a.conj() * b).to_rotation_vector().norm()
}

#[test]
fn recovers_a_known_spline_within_the_noise() {
    let sigma = 0.01;
    let c0 = truth(15, Form::Local);
    let mut rng = Rng(99);
    let ts: Vec<f64> = (0..3000).map(|i| 10.0 * i as f64 / 2999.0).collect();
    let ys: Vec<Quat> = ts.iter().map(|&t| c0.eval(t).unwrap() * Quat::from_rotation_vector(rng.normal_vec3(sigma))).collect();
    let (c, rep) = BSpline::fit(&ts, &ys, FitKnots::NumControl(15), &FitOptions::default()).unwrap();
    assert!(rep.converged, "{rep:?}");
    // residual RMS is the noise level (|n| has RMS σ√3), the curve error far below it
    let expect = sigma * 3f64.sqrt();
    assert!((rep.rms_orientation / expect - 1.0).abs() < 0.1, "{rep:?}");
    let worst = (0..=500).map(|i| 0.02 * i as f64).map(|t| angle(c.eval(t).unwrap(), c0.eval(t).unwrap())).fold(0.0, f64::max);
    assert!(worst < 0.3 * sigma, "max curve error {worst}");
    // a plain starting guess is much worse: the optimisation did something
    assert!(rep.iterations >= 2);
}

#[test]
fn gyro_samples_are_fitted_too() {
    let (sigma, sg) = (0.02, 0.05);
    for form in [Form::Local, Form::Global] {
        let c0 = truth(12, form);
        let mut rng = Rng(7);
        let ts: Vec<f64> = (0..1500).map(|i| 10.0 * i as f64 / 1499.0).collect();
        let ks: Vec<_> = ts.iter().map(|&t| c0.kinematics(t, 1).unwrap()).collect();
        let ys: Vec<Quat> = ks.iter().map(|k| k.q * Quat::from_rotation_vector(rng.normal_vec3(sigma))).collect();
        let ws: Vec<Vec3> = ks.iter().map(|k| k.omega + rng.normal_vec3(sg)).collect();
        let o = FitOptions {
            angular_velocities: Some(&ws),
            gyro_weight: sigma / sg,
            curve: CurveOptions { form, ..Default::default() },
            ..Default::default()
        };
        let (c, rep) = BSpline::fit(&ts, &ys, FitKnots::NumControl(12), &o).unwrap();
        assert!(rep.converged);
        assert!((rep.rms_angular_velocity / (sg * 3f64.sqrt()) - 1.0).abs() < 0.1, "{form:?} {rep:?}");
        let worst = ts.iter().step_by(10).map(|&t| angle(c.eval(t).unwrap(), c0.eval(t).unwrap())).fold(0.0, f64::max);
        assert!(worst < 0.3 * sigma, "{form:?} max curve error {worst}");
        let werr = ts.iter().step_by(10)
            .map(|&t| (c.kinematics(t, 1).unwrap().omega - c0.kinematics(t, 1).unwrap().omega).norm())
            .fold(0.0, f64::max);
        assert!(werr < 0.5 * sg, "{form:?} rate error {werr}");
    }
}

/// The smoothing term is `λ ∫|Ω̇|² dt`: a large λ halves the fitted curve's angular-acceleration
/// energy (at the price of a larger residual), and zero weights drop samples.
#[test]
fn smoothing_lowers_the_acceleration_energy_and_weights_matter() {
    let c0 = truth(10, Form::Local);
    let mut rng = Rng(3);
    let ts: Vec<f64> = (0..400).map(|i| 10.0 * i as f64 / 399.0).collect();
    let ys: Vec<Quat> = ts.iter().map(|&t| c0.eval(t).unwrap() * Quat::from_rotation_vector(rng.normal_vec3(0.05))).collect();
    let energy = |c: &BSpline| quatcurve::energy::quadrature_energy(c, &quatcurve::Energy::Acceleration, 4).unwrap();
    let (plain, r0) = BSpline::fit(&ts, &ys, FitKnots::NumControl(30), &FitOptions::default()).unwrap();
    let o = FitOptions { smoothing: 10.0, ..Default::default() };
    let (smooth, r1) = BSpline::fit(&ts, &ys, FitKnots::NumControl(30), &o).unwrap();
    assert!(energy(&smooth) < 0.5 * energy(&plain), "{} vs {}", energy(&smooth), energy(&plain));
    assert!(r1.rms_orientation > r0.rms_orientation);
    // zero weight on the second half: only the first half is fitted
    let w: Vec<f64> = ts.iter().map(|&t| if t < 5.0 { 1.0 } else { 0.0 }).collect();
    let o = FitOptions { weights: Some(&w), smoothing: 1e-3, ..Default::default() };
    let (_, rw) = BSpline::fit(&ts, &ys, FitKnots::NumControl(10), &o).unwrap();
    assert!(rw.converged && rw.rms_orientation > 0.0);
}

#[test]
fn bad_input_is_an_error() {
    let ts: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
    let ys = vec![Quat::IDENTITY; 50];
    let d = FitOptions::default();
    assert!(matches!(BSpline::fit(&ts, &ys, FitKnots::NumControl(3), &d), Err(Error::TooFew { arg: "num_control", .. })));
    assert!(matches!(BSpline::fit(&ts, &ys, FitKnots::NumControl(60), &d), Err(Error::TooFew { arg: "times", .. })));
    assert!(matches!(BSpline::fit(&ts, &ys[..10], FitKnots::NumControl(5), &d), Err(Error::WrongCount { arg: "rotations", .. })));
    let mut bt = ts.clone();
    bt[7] = 0.0;
    assert_eq!(BSpline::fit(&bt, &ys, FitKnots::NumControl(5), &d).unwrap_err(), Error::NotIncreasing { arg: "times", index: 7, strict: false });
    let mut by = ys.clone();
    by[4].w = f64::NAN;
    assert_eq!(BSpline::fit(&ts, &by, FitKnots::NumControl(5), &d).unwrap_err(), Error::NonFinite { arg: "rotations", index: 4 });
    let w = vec![-1.0; 50];
    let o = FitOptions { weights: Some(&w), ..Default::default() };
    assert!(matches!(BSpline::fit(&ts, &ys, FitKnots::NumControl(5), &o), Err(Error::InvalidValue { arg: "weights", index: Some(0), .. })));
    let g = vec![Vec3::ZERO; 3];
    let o = FitOptions { angular_velocities: Some(&g), ..Default::default() };
    assert!(matches!(BSpline::fit(&ts, &ys, FitKnots::NumControl(5), &o), Err(Error::WrongCount { arg: "angular_velocities", .. })));
    let o = FitOptions { smoothing: -1.0, ..Default::default() };
    assert!(matches!(BSpline::fit(&ts, &ys, FitKnots::NumControl(5), &o), Err(Error::InvalidValue { arg: "smoothing", .. })));
    let kn = [1.0, 1.0, 1.0, 1.0, 2.0, 3.0, 3.0, 3.0, 3.0];
    assert!(matches!(BSpline::fit(&ts, &ys, FitKnots::Knots(&kn), &d), Err(Error::OutOfDomain { arg: "times", index: 0, .. })));
}

#[test]
fn exact_data_converges_in_a_few_iterations() {
    // Samples taken from a curve of the fitted space: the cost falls by large factors toward 0,
    // so the relative-decrease rule alone would never stop; the round-off step rule does.
    let knots: Vec<f64> = [0.0, 0.0, 0.0, 0.0, 0.5, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0].to_vec();
    let ctrl: Vec<Quat> = (0..7).map(|i| Quat::from_rotation_vector(Vec3::new((i as f64).sin(), 0.3 * i as f64, 0.1))).collect();
    let truth = BSpline::new(4, &knots, &ctrl, Default::default()).unwrap();
    let ts: Vec<f64> = (0..200).map(|i| 2.0 * i as f64 / 199.0).collect();
    let ys: Vec<Quat> = ts.iter().map(|&t| truth.eval(t).unwrap()).collect();
    let (_, rep) = BSpline::fit(&ts, &ys, FitKnots::Knots(&knots), &FitOptions::default()).unwrap();
    assert!(rep.converged && rep.iterations <= 25, "{rep:?}");
    assert!(rep.rms_orientation < 1e-13, "{rep:?}");
}

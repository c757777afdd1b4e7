//! BSpline::fit with the physical smoothing term `λ ∫|Ω̇|² dt` (or `λ ∫|τ|² dt`): a gap bridged
//! without overshoot, the trade-off between energy and residual as λ grows, the torque term, and
//! its errors.

use quatcurve::dynamics::{acceleration_energy, Inertia, QuadratureOptions};
use quatcurve::energy::{quadrature_energy, Energy};
use quatcurve::{BSpline, Curve, CurveOptions, Error, FitKnots, FitOptions, Form, Quat, Vec3};

mod common;
use common::Xorshift as Rng;

/// Samples every `dt` on `[0, t_end]` except strictly inside `gap`, of `truth(t)` with noise
/// `sigma` (rad).
fn samples(truth: &dyn Fn(f64) -> Quat, dt: f64, t_end: f64, gap: (f64, f64), sigma: f64, seed: u64) -> (Vec<f64>, Vec<Quat>) {
    let mut rng = Rng(seed);
    let n = (t_end / dt).round() as usize;
    let ts: Vec<f64> = (0..=n).map(|i| i as f64 * dt).filter(|&t| t <= gap.0 + 1e-9 || t >= gap.1 - 1e-9).collect();
    let ys = ts.iter().map(|&t| truth(t) * Quat::from_rotation_vector(rng.normal_vec3(sigma))).collect();
    (ts, ys)
}

fn rate(c: &BSpline, t: f64) -> f64 {
    c.kinematics(t, 1).unwrap().omega.norm()
}

#[test]
fn a_gap_of_100_sample_spacings_is_bridged_without_overshoot() {
    // a steady turn at 1.2 rad/s about a tilted axis, sampled at 100 Hz with 0.01 rad noise, no
    // samples on (1.5, 2.5) s: 100 sample spacings
    let axis = Vec3::new(0.3, -0.5, 0.8).normalized_or_zero();
    let truth = |t: f64| Quat::from_rotation_vector(Vec3::new(0.2, 0.1, 0.0)) * Quat::from_rotation_vector(axis * (1.2 * t));
    let (dt, gap) = (0.01, (1.5, 2.5));
    let (ts, ys) = samples(&truth, dt, 4.0, gap, 0.01, 7);
    assert_eq!(ts.iter().filter(|&&t| t > gap.0 + 1e-9 && t < gap.1 - 1e-9).count(), 0);
    // a control every 0.04 s
    let knots = FitKnots::NumControl(103);
    // λ = 1e-3 s³: a smoothing time of about (λ/Δt)^(1/4) ≈ 0.6 s, so that the rates at the gap's
    // ends are estimated from enough samples
    let smooth = FitOptions { smoothing: 1e-3, ..Default::default() };
    let (c, rep) = BSpline::fit(&ts, &ys, knots, &smooth).unwrap();
    assert!(rep.converged, "{rep:?}");
    let ends = rate(&c, gap.0).max(rate(&c, gap.1));
    let inside = (1..100).map(|i| rate(&c, gap.0 + i as f64 * dt)).fold(0.0, f64::max);
    assert!(inside <= ends * (1.0 + 1e-2), "rates in the gap up to {inside}, at its ends {ends}");
    // and the bridge follows the steady turn (its orientation within a few noise levels)
    let worst = (0..=100).map(|i| gap.0 + i as f64 * dt).map(|t| (c.eval(t).unwrap().conj() * truth(t)).to_rotation_vector().norm()).fold(0.0, f64::max);
    assert!(worst < 0.03, "bridge off the turn by {worst} rad");
    // without smoothing nothing holds the gap's controls: they spin (the overshoot the term removes)
    let (c0, _) = BSpline::fit(&ts, &ys, knots, &FitOptions::default()).unwrap();
    let inside0 = (1..100).map(|i| rate(&c0, gap.0 + i as f64 * dt)).fold(0.0, f64::max);
    assert!(inside0 > 2.0 * ends, "unsmoothed gap rates {inside0} vs {ends}");
}

#[test]
fn larger_smoothing_gives_lower_energy_and_larger_residual() {
    let truth = |t: f64| Quat::from_rotation_vector(Vec3::new((1.3 * t).sin(), 0.5 * (0.7 * t).cos(), 0.4 * t));
    let (ts, ys) = samples(&truth, 0.02, 6.0, (10.0, 10.0), 0.02, 11);
    let knots = FitKnots::NumControl(80);
    let mut last: Option<(f64, f64)> = None;
    for lam in [1e-7, 1e-5, 1e-3, 1e-1] {
        let o = FitOptions { smoothing: lam, ..Default::default() };
        let (c, rep) = BSpline::fit(&ts, &ys, knots, &o).unwrap();
        assert!(rep.converged, "λ = {lam}: {rep:?}");
        let e = quadrature_energy(&c, &Energy::Acceleration, 4).unwrap();
        // the quadrature the fit minimises is the energy (checked against the adaptive integral)
        let exact = acceleration_energy(&c, &QuadratureOptions::default()).unwrap().value;
        assert!((e - exact).abs() < 1e-4 * exact, "λ = {lam}: {e} vs {exact}");
        if let Some((e0, r0)) = last {
            assert!(e < e0, "λ = {lam}: energy {e} not below {e0}");
            assert!(rep.rms_orientation > r0, "λ = {lam}: residual {} not above {r0}", rep.rms_orientation);
        }
        last = Some((e, rep.rms_orientation));
    }
}

#[test]
fn torque_smoothing_lowers_the_torque_energy() {
    let truth = |t: f64| Quat::from_rotation_vector(Vec3::new((1.3 * t).sin(), 0.5 * (0.7 * t).cos(), 0.4 * t));
    let (ts, ys) = samples(&truth, 0.02, 6.0, (10.0, 10.0), 0.02, 13);
    let inertia = Inertia::diagonal(3.0, 1.0, 0.2).unwrap();
    let torque = Energy::Torque(inertia);
    let knots = FitKnots::NumControl(80);
    let (plain, _) = BSpline::fit(&ts, &ys, knots, &FitOptions { smoothing: 1e-7, energy: torque, ..Default::default() }).unwrap();
    let (smooth, rep) = BSpline::fit(&ts, &ys, knots, &FitOptions { smoothing: 1e-3, energy: torque, ..Default::default() }).unwrap();
    assert!(rep.converged);
    let (e0, e1) = (quadrature_energy(&plain, &torque, 6).unwrap(), quadrature_energy(&smooth, &torque, 6).unwrap());
    assert!(e1 < 0.5 * e0, "{e1} vs {e0}");
}

#[test]
fn smoothing_errors() {
    let ts: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
    let ys = vec![Quat::IDENTITY; 50];
    let k = FitKnots::NumControl(8);
    for lam in [-1.0, f64::NAN, f64::INFINITY] {
        let o = FitOptions { smoothing: lam, ..Default::default() };
        assert!(matches!(BSpline::fit(&ts, &ys, k, &o), Err(Error::InvalidValue { arg: "smoothing", .. })), "{lam}");
    }
    let bad = Energy::Torque(Inertia::diagonal(1.0, -1.0, 1.0).unwrap());
    let o = FitOptions { smoothing: 1.0, energy: bad, ..Default::default() };
    assert!(matches!(BSpline::fit(&ts, &ys, k, &o), Err(Error::InvalidValue { arg: "inertia", .. })));
    let global = CurveOptions { form: Form::Global, ..Default::default() };
    let o = FitOptions { smoothing: 1.0, energy: Energy::Torque(Inertia::default()), curve: global, ..Default::default() };
    assert!(matches!(BSpline::fit(&ts, &ys, k, &o), Err(Error::InvalidValue { arg: "inertia", .. })));
    // the acceleration term is the same in either form
    let o = FitOptions { smoothing: 1.0, curve: global, ..Default::default() };
    assert!(BSpline::fit(&ts, &ys, k, &o).is_ok());
}

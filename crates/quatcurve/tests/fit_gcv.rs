//! BSpline::fit with `auto_smoothing`: λ by generalised cross-validation. The chosen λ against a
//! brute-force GCV curve of fixed-λ fits, its scaling with the time unit (λ in s³), the truth
//! recovered better than with no or huge smoothing, the report of a fixed λ, and the errors.

use quatcurve::{BSpline, Curve, Error, FitKnots, FitOptions, Quat, Vec3};

mod common;
use common::Xorshift as Rng;

fn truth(t: f64) -> Quat {
    Quat::from_rotation_vector(Vec3::new((1.1 * t).sin(), 0.6 * (0.7 * t).cos(), 0.3 * t))
}

/// `count` noisy samples (noise `sigma` rad) of [`truth`] at jittered, strictly increasing times
/// on `[0, 6]` s, every time multiplied by `scale`.
fn samples(count: usize, sigma: f64, scale: f64, seed: u64) -> (Vec<f64>, Vec<Quat>) {
    let mut rng = Rng(seed);
    let dt = 6.0 / (count - 1) as f64;
    let ts: Vec<f64> = (0..count).map(|i| i as f64 * dt + if i > 0 && i + 1 < count { rng.range(-0.3, 0.3) * dt } else { 0.0 }).collect();
    let ys = ts.iter().map(|&t| truth(t) * Quat::from_rotation_vector(rng.normal_vec3(sigma))).collect();
    (ts.iter().map(|t| t * scale).collect(), ys)
}

fn auto() -> FitOptions<'static> {
    FitOptions { auto_smoothing: true, ..Default::default() }
}

fn fixed(lambda: f64) -> FitOptions<'static> {
    FitOptions { smoothing: lambda, ..Default::default() }
}

/// RMS angle (rad) between a fitted curve and the truth on a fine grid (times divided by `scale`
/// for the truth).
fn error_to_truth(c: &BSpline, scale: f64) -> f64 {
    let (a, b) = c.domain();
    let n = 600;
    let s: f64 = (0..=n)
        .map(|i| {
            let t = a + (b - a) * i as f64 / n as f64;
            (c.eval(t).unwrap().conj() * truth(t / scale)).to_rotation_vector().norm_squared()
        })
        .sum();
    (s / (n + 1) as f64).sqrt()
}

#[test]
fn chosen_lambda_minimises_the_gcv_curve_of_fixed_lambda_fits() {
    let (ts, ys) = samples(300, 0.03, 1.0, 5);
    let knots = FitKnots::NumControl(60);
    let (_, ra) = BSpline::fit(&ts, &ys, knots, &auto()).unwrap();
    assert!(ra.converged && ra.smoothing > 0.0, "{ra:?}");
    // the brute-force curve: fits at fixed λ on a grid of 0.1 decade (whole decades ± 1.5 about
    // the chosen λ, so the grid does not contain it)
    let x0 = ra.smoothing.log10();
    let grid: Vec<f64> = (-15..=15).map(|i| x0.round() + 0.1 * i as f64).collect();
    let scores: Vec<(f64, f64, f64)> = grid
        .iter()
        .map(|&x| {
            let (_, r) = BSpline::fit(&ts, &ys, knots, &fixed(10f64.powf(x))).unwrap();
            assert!(r.converged && (r.smoothing - 10f64.powf(x)).abs() <= 1e-12 * r.smoothing);
            (x, r.gcv, r.effective_dof)
        })
        .collect();
    let best = scores.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert!(best.0 > grid[0] && best.0 < grid[grid.len() - 1], "the grid must bracket the minimum: {scores:?}");
    assert!((best.0 - x0).abs() <= 0.1 + 1e-9, "auto λ 10^{x0:.3}, brute force 10^{:.3}", best.0);
    // its own score is no worse than the grid's best (up to the grid's resolution) and the dof
    // fall as λ grows
    assert!(ra.gcv <= best.1 * (1.0 + 1e-3), "auto GCV {} vs grid {}", ra.gcv, best.1);
    assert!(scores.windows(2).all(|w| w[1].2 < w[0].2), "dof must fall with λ: {scores:?}");
    assert!(ra.effective_dof > 6.0 && ra.effective_dof < 3.0 * 60.0, "{}", ra.effective_dof);
}

#[test]
fn lambda_scales_as_time_cubed() {
    let (ts, ys) = samples(200, 0.03, 1.0, 9);
    let (ts10, _) = samples(200, 0.03, 10.0, 9);
    let knots = FitKnots::NumControl(40);
    let (_, r1) = BSpline::fit(&ts, &ys, knots, &auto()).unwrap();
    let (c10, r10) = BSpline::fit(&ts10, &ys, knots, &auto()).unwrap();
    let ratio = r10.smoothing / r1.smoothing;
    assert!((ratio / 1000.0 - 1.0).abs() < 1e-6, "λ ratio {ratio} (10³ expected): {} vs {}", r10.smoothing, r1.smoothing);
    assert!((r10.effective_dof - r1.effective_dof).abs() < 1e-6 * r1.effective_dof);
    assert!(error_to_truth(&c10, 10.0) < 0.03);
}

#[test]
fn auto_recovers_the_truth_better_than_no_or_huge_smoothing() {
    let (ts, ys) = samples(400, 0.05, 1.0, 13);
    // a control per 5 samples: enough freedom to follow the noise without smoothing
    let knots = FitKnots::NumControl(80);
    let (ca, ra) = BSpline::fit(&ts, &ys, knots, &auto()).unwrap();
    let (c0, _) = BSpline::fit(&ts, &ys, knots, &FitOptions { allow_unconverged: true, ..Default::default() }).unwrap();
    let (ch, _) = BSpline::fit(&ts, &ys, knots, &fixed(1e4 * ra.smoothing)).unwrap();
    let (ea, e0, eh) = (error_to_truth(&ca, 1.0), error_to_truth(&c0, 1.0), error_to_truth(&ch, 1.0));
    assert!(ea < 0.7 * e0 && ea < 0.7 * eh, "truth error: auto {ea}, λ = 0 {e0}, λ huge {eh}");
    assert!(ea < 0.05, "auto is off the truth by {ea} rad (noise 0.05 rad per sample)");
}

#[test]
fn a_fixed_lambda_reports_itself_its_dof_and_score() {
    let (ts, ys) = samples(120, 0.02, 1.0, 21);
    let knots = FitKnots::NumControl(20);
    let (_, r0) = BSpline::fit(&ts, &ys, knots, &FitOptions::default()).unwrap();
    assert_eq!((r0.smoothing, r0.effective_dof), (0.0, 60.0));
    let m = 360.0;
    let rss = r0.rms_orientation.powi(2) * 120.0;
    assert!((r0.gcv - m * rss / (m - 60.0f64).powi(2)).abs() < 1e-9 * r0.gcv, "{r0:?}");
    let (_, r1) = BSpline::fit(&ts, &ys, knots, &fixed(1e-3)).unwrap();
    let (_, r2) = BSpline::fit(&ts, &ys, knots, &fixed(1e1)).unwrap();
    assert_eq!(r1.smoothing, 1e-3);
    assert!(60.0 > r1.effective_dof && r1.effective_dof > r2.effective_dof && r2.effective_dof > 6.0 - 1e-6, "{r1:?} {r2:?}");
    let rss1 = r1.rms_orientation.powi(2) * 120.0;
    assert!((r1.gcv - m * rss1 / (m - r1.effective_dof).powi(2)).abs() < 1e-9 * r1.gcv);
}

#[test]
fn auto_errors() {
    let (ts, ys) = samples(40, 0.02, 1.0, 3);
    let knots = FitKnots::NumControl(4);
    assert_eq!(BSpline::fit(&ts[..4], &ys[..4], knots, &auto()).unwrap_err(), Error::TooFew { arg: "times", got: 4, need: 5 });
    let both = FitOptions { smoothing: 1.0, ..auto() };
    assert!(matches!(BSpline::fit(&ts, &ys, knots, &both), Err(Error::InvalidValue { arg: "smoothing", .. })));
    let slerp = FitOptions { order: 2, ..auto() };
    assert!(matches!(BSpline::fit(&ts, &ys, FitKnots::NumControl(10), &slerp), Err(Error::InvalidValue { arg: "smoothing", .. })));
    // five samples are enough
    let (_, r) = BSpline::fit(&ts[..5], &ys[..5], knots, &auto()).unwrap();
    assert!(r.smoothing > 0.0 && r.effective_dof.is_finite());
}

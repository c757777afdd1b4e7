//! Times `BSpline::fit` of 20,000 noisy orientation samples (300 Hz with ±0.2-sample jitter, a
//! 12 s gap, 0.01 rad noise, a control every 0.02 s): the fixed `smoothing = 0` and `1e-6 s³` fits
//! beside `auto_smoothing` (λ by generalised cross-validation), medians of 5 runs:
//! `cargo run --release --example fit_auto_20000`.

use quatcurve::{BSpline, FitKnots, FitOptions, Quat, Vec3};
use std::time::Instant;

fn main() {
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = 20_000;
    let hz = 300.0;
    let normal = move |u: &mut dyn FnMut() -> f64| {
        let (a, b) = (u().max(1e-300), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    };
    let (mut ts, mut ys) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for i in 0..n {
        let t = i as f64 / hz + if i >= n / 2 { 12.0 } else { 0.0 } + 0.4 * (uniform() - 0.5) / hz;
        let truth = Quat::from_rotation_vector(Vec3::new((0.7 * t).sin(), 0.5 * (0.3 * t).cos(), 0.2 * t));
        let noise = Vec3::new(normal(&mut uniform), normal(&mut uniform), normal(&mut uniform)) * 0.01;
        ts.push(t);
        ys.push(truth * Quat::from_rotation_vector(noise));
    }
    let controls = ((ts[n - 1] - ts[0]) / 0.02) as usize;
    let median = |f: &mut dyn FnMut() -> f64| {
        let mut v: Vec<f64> = (0..5).map(|_| f()).collect();
        v.sort_by(f64::total_cmp);
        v[2]
    };
    let run = |o: &FitOptions| {
        let t0 = Instant::now();
        let (_, rep) = BSpline::fit(&ts, &ys, FitKnots::NumControl(controls), o).unwrap();
        (t0.elapsed().as_secs_f64(), rep)
    };
    for (label, o) in [
        ("smoothing = 0", FitOptions { allow_unconverged: true, ..Default::default() }),
        ("smoothing = 1e-6", FitOptions { smoothing: 1e-6, ..Default::default() }),
        ("auto_smoothing", FitOptions { auto_smoothing: true, ..Default::default() }),
    ] {
        let rep = run(&o).1;
        let t = median(&mut || run(&o).0);
        println!(
            "{label:>18}: {:8.1} ms  ({} controls, {} iterations, converged {}, λ = {:.3e} s³, dof {:.1}, GCV {:.4e})",
            1e3 * t, controls, rep.iterations, rep.converged, rep.smoothing, rep.effective_dof, rep.gcv
        );
    }
}

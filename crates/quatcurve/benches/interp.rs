//! Interpolation, fitting and Jacobian benchmarks (issue 4). Run `cargo bench -p quatcurve --bench interp`.
//! Targets: interpolate 100,000 keyframes (cubic) ≤ 100 ms; fit 10,000 samples with 1,000 control
//! rotations < 1 s; one Jacobian evaluation (value, Ω, Ω̇ blocks of a cubic) ≤ 300 ns.
//! The hard inputs of `benchmarks/bench_interp.py` (issue 20 item 4) are here too, drawn by the
//! same laws (not the same numbers): "small steps" (100,000 keyframes, steps about random axes by
//! a truncated exponential angle, ≤ 50°, median 8°) and "motion capture" (20,000 poses at 300 Hz,
//! a 12 s gap, smooth rates of a few rad/s with 50 rad/s spikes, 0.005 rad noise), so that the
//! solver can be timed and profiled without Python.

use criterion::{criterion_group, criterion_main, Criterion};
use quatcurve::{BSpline, Curve, EndCondition, FitKnots, FitOptions, Jacobian, Quat, UniformBSpline, Vec3};
use std::hint::black_box;

fn walk(n: usize, step: f64, seed: u64) -> (Vec<f64>, Vec<Quat>) {
    let mut s = seed;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let (mut t, mut q) = (0.0, Quat::IDENTITY);
    let mut ts = Vec::with_capacity(n);
    let mut qs = Vec::with_capacity(n);
    for _ in 0..n {
        ts.push(t);
        qs.push(q);
        t += 0.5 + 0.4 * next();
        q = q * Quat::from_rotation_vector(Vec3::new(next(), next(), next()) * step);
    }
    (ts, qs)
}

/// xorshift64 uniform in [0, 1) and a standard normal (Box–Muller) from it.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (1.0 - self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
    fn axis(&mut self) -> Vec3 {
        Vec3::new(self.normal(), self.normal(), self.normal()).normalized_or_zero()
    }
}

/// "small steps": `n` keyframes at times with spacings in [0.3, 0.7], each step about a random
/// axis by an angle exponential of scale `s` truncated to [0, 50°], `s` such that the median is 8°.
fn small_steps(n: usize, seed: u64) -> (Vec<f64>, Vec<Quat>) {
    let mut rng = Rng(seed);
    let (top, med) = (50f64.to_radians(), 8f64.to_radians());
    let mut s = med / std::f64::consts::LN_2;
    for _ in 0..50 {
        // the truncated law's median: s ln(2 / (1 + e^(−top/s))) = med
        s = med / (2.0 / (1.0 + (-top / s).exp())).ln();
    }
    let (mut t, mut q) = (0.0, Quat::IDENTITY);
    let (mut ts, mut qs) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        ts.push(t);
        qs.push(q);
        t += 0.5 + 0.4 * (rng.uniform() - 0.5);
        let angle = -s * (-rng.uniform() * (1.0 - (-top / s).exp())).ln_1p();
        q = q * Quat::from_rotation_vector(rng.axis() * angle);
    }
    (ts, qs)
}

/// "motion capture": 20,000 poses at 300 Hz with a 12 s gap in the middle; the body rate three
/// sinusoids per axis (about 3 rad/s) plus 50 rad/s spikes (10 ms wide, one every 2 s, random
/// axes), held over each step; 0.005 rad measurement noise on every pose.
fn motion_capture(seed: u64) -> (Vec<f64>, Vec<Quat>) {
    let mut rng = Rng(seed);
    let (rate, poses, gap) = (300.0, 20_000usize, 12.0);
    let dt = 1.0 / rate;
    let total = poses + (gap * rate) as usize;
    let phases: Vec<f64> = (0..9).map(|_| rng.uniform() * std::f64::consts::TAU).collect();
    let spikes: Vec<(f64, Vec3)> = (0..).map(|i| 1.0 + 2.0 * i as f64).take_while(|&c| c < total as f64 * dt).map(|c| (c, rng.axis())).collect();
    let omega = |t: f64| {
        let mut w = [0.0; 3];
        for (k, wk) in w.iter_mut().enumerate() {
            for (p, (f, a)) in [(0.13, 2.0), (0.41, 1.0), (1.3, 0.5)].into_iter().enumerate() {
                *wk += a * (std::f64::consts::TAU * f * (1.0 + 0.2 * k as f64) * t + phases[3 * k + p]).sin();
            }
        }
        let mut w = Vec3::new(w[0], w[1], w[2]);
        for &(c, axis) in &spikes {
            w += axis * (50.0 * (-0.5 * ((t - c) / 0.005).powi(2)).exp());
        }
        w
    };
    let (mid, mut q) = (total / 2, Quat::IDENTITY);
    let (mut ts, mut qs) = (Vec::with_capacity(poses), Vec::with_capacity(poses));
    for i in 0..total {
        let t = i as f64 * dt;
        if t < mid as f64 * dt - gap / 2.0 || t >= mid as f64 * dt + gap / 2.0 {
            let noise = Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.005;
            ts.push(t);
            qs.push(q * Quat::from_rotation_vector(noise));
        }
        q = q * Quat::from_rotation_vector(omega(t) * dt);
    }
    (ts, qs)
}

fn bench_interpolate(c: &mut Criterion) {
    let (ts, qs) = walk(100_000, 1.0, 0x9E3779B97F4A7C15);
    let mut g = c.benchmark_group("interpolate");
    g.sample_size(10);
    g.bench_function("cubic_natural_100k_keyframes", |b| {
        b.iter(|| {
            BSpline::interpolate(black_box(&ts), &qs, 4, EndCondition::Natural, EndCondition::Natural, Default::default())
                .unwrap()
        })
    });
    // Hard: step components uniform in ±1.5 rad (up to about 150°); the direct Newton iteration
    // stalls somewhere and the adaptive continuation finishes.
    let (ts, qs) = walk(100_000, 3.0, 0x9E3779B97F4A7C15);
    g.bench_function("cubic_natural_100k_keyframes_steps_to_150deg", |b| {
        b.iter(|| {
            BSpline::interpolate(black_box(&ts), &qs, 4, EndCondition::Natural, EndCondition::Natural, Default::default())
                .unwrap()
        })
    });
    for (name, (ts, qs)) in [("small_steps_100k", small_steps(100_000, 1)), ("motion_capture_20k", motion_capture(2))] {
        g.bench_function(format!("cubic_natural_{name}"), |b| {
            b.iter(|| {
                BSpline::interpolate(black_box(&ts), &qs, 4, EndCondition::Natural, EndCondition::Natural, Default::default())
                    .unwrap()
            })
        });
    }
    g.finish();
}

fn bench_fit(c: &mut Criterion) {
    // 10,000 noisy samples of a 1,000-control cubic, fitted with 1,000 control rotations.
    let (_, qs) = walk(1000, 0.3, 11);
    let mut kn = vec![0.0; 4];
    kn.extend((1..=996).map(|j| 100.0 * j as f64 / 997.0));
    kn.extend([100.0; 4]);
    let truth = BSpline::new(4, &kn, &qs, Default::default()).unwrap();
    let (_, noise) = walk(10_000, 0.02, 5);
    let ts: Vec<f64> = (0..10_000).map(|i| 100.0 * i as f64 / 9_999.0).collect();
    let ys: Vec<Quat> = ts
        .iter()
        .zip(&noise)
        .map(|(&t, n)| truth.eval(t).unwrap() * Quat::from_rotation_vector(n.to_rotation_vector() * 0.01))
        .collect();
    let mut g = c.benchmark_group("fit");
    g.sample_size(10);
    g.bench_function("cubic_10k_samples_1000_controls", |b| {
        b.iter(|| BSpline::fit(black_box(&ts), &ys, FitKnots::Knots(&kn), &FitOptions::default()).unwrap())
    });
    g.finish();
}

fn bench_jacobian(c: &mut Criterion) {
    let (ts, qs) = walk(1000, 1.0, 7);
    let curve = BSpline::interpolate(&ts, &qs, 4, EndCondition::Natural, EndCondition::Natural, Default::default()).unwrap();
    let mut out = Jacobian::default();
    let mut hint = 0;
    let t = 0.5 * (ts[500] + ts[501]);
    curve.jacobian_into(t, 2, &mut hint, &mut out).unwrap();
    c.bench_function("jacobian/knot_cubic_value_omega_alpha", |b| {
        b.iter(|| curve.jacobian_into(black_box(t), 2, &mut hint, &mut out).unwrap())
    });
    let uni = UniformBSpline::new(4, &qs, Default::default()).unwrap();
    let tu = 500.5;
    uni.jacobian_into(tu, 2, &mut hint, &mut out).unwrap();
    c.bench_function("jacobian/uniform_cubic_value_omega_alpha", |b| {
        b.iter(|| uni.jacobian_into(black_box(tu), 2, &mut hint, &mut out).unwrap())
    });
    c.bench_function("jacobian/reference_knot_cubic_kinematics_order2", |b| {
        b.iter(|| curve.kinematics(black_box(t), 2).unwrap())
    });
}

criterion_group!(benches_group, bench_interpolate, bench_fit, bench_jacobian);
criterion_main!(benches_group);

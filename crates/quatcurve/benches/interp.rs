//! Interpolation, fitting and Jacobian benchmarks (issue 4). Run `cargo bench -p quatcurve --bench interp`.
//! Targets: interpolate 100,000 keyframes (cubic) ≤ 100 ms; fit 10,000 samples with 1,000 control
//! rotations < 1 s; one Jacobian evaluation (value, Ω, Ω̇ blocks of a cubic) ≤ 300 ns.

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

//! Interpolation, fitting and Jacobian benchmarks (issue 4). Run `cargo bench -p quatcurve --bench interp`.
//! Targets: interpolate 100,000 keyframes (cubic) ≤ 100 ms; fit 10,000 samples with 1,000 control
//! rotations < 1 s; one Jacobian evaluation (value, Ω, Ω̇ blocks of a cubic) ≤ 300 ns.

use criterion::{criterion_group, criterion_main, Criterion};
use quatcurve::{BSpline, EndCondition, Jacobian, Quat, Vec3};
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
    g.finish();
}

fn bench_jacobian(c: &mut Criterion) {
    let (ts, qs) = walk(1000, 1.0, 7);
    let curve = BSpline::interpolate(&ts, &qs, 4, EndCondition::Natural, EndCondition::Natural, Default::default()).unwrap();
    let mut out = Jacobian::default();
    let mut hint = 0;
    let t = 0.5 * (ts[500] + ts[501]);
    curve.jacobian_into(t, 2, &mut hint, &mut out).unwrap();
    c.bench_function("jacobian/cubic_value_omega_alpha", |b| {
        b.iter(|| curve.jacobian_into(black_box(t), 2, &mut hint, &mut out).unwrap())
    });
}

criterion_group!(benches_group, bench_interpolate, bench_jacobian);
criterion_main!(benches_group);

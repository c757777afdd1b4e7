//! Batch evaluation benchmarks (issue 2): 1,000 control rotations, 1,000,000 sorted times.
//! Run `cargo bench -p quatcurve`; per-point time = reported time / 1e6.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use quatcurve::{Bezier, Curve, Kinematics, Quat, UniformBSpline, Vec3};
use std::hint::black_box;

const POINTS: usize = 1_000_000;

fn rotations(n: usize) -> Vec<Quat> {
    // deterministic pseudo-random walk with ~0.3 rad steps
    let mut s = 0x9E3779B97F4A7C15u64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut q = Quat::IDENTITY;
    (0..n)
        .map(|_| {
            q = q * Quat::from_rotation_vector(Vec3::new(next(), next(), next()) * 0.6);
            q
        })
        .collect()
}

fn times(a: f64, b: f64) -> Vec<f64> {
    (0..POINTS).map(|i| a + (b - a) * i as f64 / (POINTS - 1) as f64).collect()
}

fn bench_curve<C: Curve>(c: &mut Criterion, name: &str, curve: &C) {
    let (a, b) = curve.domain();
    let ts = times(a, b);
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(POINTS as u64));
    g.sample_size(10);
    let mut qs = vec![Quat::IDENTITY; POINTS];
    g.bench_function("orientation", |bch| bch.iter(|| curve.eval_many(black_box(&ts), &mut qs).unwrap()));
    let mut ks = vec![Kinematics::default(); POINTS];
    for (order, label) in [(2, "orientation+omega+alpha"), (3, "orientation+omega+alpha+jerk")] {
        g.bench_function(label, |bch| {
            bch.iter_batched_ref(
                || (),
                |_| curve.kinematics_many(black_box(&ts), order, &mut ks).unwrap(),
                BatchSize::PerIteration,
            )
        });
    }
    g.finish();
}

fn benches(c: &mut Criterion) {
    let q = rotations(1000);
    let uniform = UniformBSpline::new(4, &q, Default::default()).unwrap();
    bench_curve(c, "uniform_cubic_bspline_1000", &uniform);
    let bez = Bezier::new(&q[..4], (0.0, 1.0), Default::default()).unwrap();
    bench_curve(c, "bezier_cubic", &bez);
    let her = Bezier::hermite(q[0], q[1], Vec3::new(1.0, 2.0, 3.0), Vec3::new(-2.0, 0.5, 1.0), (0.0, 1.0), 1, Default::default()).unwrap();
    bench_curve(c, "hermite", &her);
}

criterion_group!(benches_group, benches);
criterion_main!(benches_group);

//! Minimum-energy curves through 1,000 keyframes, `knots_per_interval = 4` (issue 17 item 6:
//! target < 1 s), acceleration and torque (diag(1, 2, 3) and a non-diagonal inertia), on the
//! inputs of `examples/minimum_energy_1000.rs`: a random walk (steps `50° u^2.64`, median 8°),
//! uneven keyframe spacings (0.2×–5× of their mean) and a 170° step with a sign flip; with
//! `BSpline::interpolate` through the same keyframes as the reference.
//! Run `cargo bench -p quatcurve --bench minimum_energy`.

use criterion::{criterion_group, criterion_main, Criterion};
use quatcurve::dynamics::Inertia;
use quatcurve::energy::Energy;
use quatcurve::{BSpline, EndCondition, MinimumEnergyOptions, Quat, Vec3};
use std::hint::black_box;

/// The keyframes of `case` (`walk`, `uneven`, `turn`), as in `examples/minimum_energy_1000.rs`.
fn keyframes(case: &str, n: usize) -> (Vec<f64>, Vec<Quat>) {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut ts, mut qs) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut t, mut q) = (0.0, Quat::IDENTITY);
    for j in 0..n {
        ts.push(t);
        qs.push(if case == "turn" && j >= 700 { -q } else { q });
        let (a, b) = (uniform(), uniform());
        t += if case == "uneven" { 0.2 * 25f64.powf(a.powf(1.9)) } else { 0.5 + a };
        let z = 2.0 * uniform() - 1.0;
        let phi = 2.0 * std::f64::consts::PI * uniform();
        let axis = Vec3::new((1.0 - z * z).sqrt() * phi.cos(), (1.0 - z * z).sqrt() * phi.sin(), z);
        let step = if case == "turn" && j == 499 { 170f64.to_radians() } else { 50f64.to_radians() * b.powf(2.64) };
        q = q * Quat::from_rotation_vector(axis * step);
    }
    (ts, qs)
}

fn bench_minimum_energy(c: &mut Criterion) {
    let nat = EndCondition::Natural;
    let energies = [
        ("acceleration", Energy::Acceleration),
        ("torque_diag123", Energy::Torque(Inertia::diagonal(1.0, 2.0, 3.0).unwrap())),
        ("torque_full", Energy::Torque(Inertia::new([[2.0, 0.3, -0.1], [0.3, 1.0, 0.2], [-0.1, 0.2, 0.5]]).unwrap())),
    ];
    let mut g = c.benchmark_group("minimum_energy_1000_keyframes_k4");
    g.sample_size(10);
    for case in ["walk", "uneven", "turn"] {
        let (ts, qs) = keyframes(case, 1000);
        g.bench_function(format!("{case}/interpolate"), |b| {
            b.iter(|| BSpline::interpolate(black_box(&ts), &qs, 4, nat, nat, Default::default()).unwrap())
        });
        for (name, energy) in energies {
            let o = MinimumEnergyOptions { energy, knots_per_interval: 4, ..Default::default() };
            // (a case the solver does not converge on is reported, not timed)
            if let Err(e) = BSpline::minimum_energy(&ts, &qs, nat, nat, &o) {
                eprintln!("{case}/{name}: {e}");
                continue;
            }
            g.bench_function(format!("{case}/{name}"), |b| {
                b.iter(|| BSpline::minimum_energy(black_box(&ts), &qs, nat, nat, &o).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_minimum_energy);
criterion_main!(benches);

//! Minimum-energy curves through 1,000 keyframes, `knots_per_interval = 4` (issue 17 item 6:
//! target < 1 s), acceleration and torque (diag(1, 2, 3) and a non-diagonal inertia), on the
//! inputs of `examples/minimum_energy_1000.rs`: a random walk (steps `50° u^2.64`, median 8°),
//! uneven keyframe spacings (0.2×–5× of their mean) and a 170° step with a sign flip; with
//! `BSpline::interpolate` through the same keyframes as the reference.
//! Run `cargo bench -p quatcurve --bench minimum_energy`.

use criterion::{criterion_group, criterion_main, Criterion};
use quatcurve::dynamics::Inertia;
use quatcurve::energy::Energy;
use quatcurve::{BSpline, EndCondition, MinimumEnergyOptions};
use std::hint::black_box;

#[path = "../examples/inputs/minimum_energy.rs"]
mod inputs;
use inputs::keyframes;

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

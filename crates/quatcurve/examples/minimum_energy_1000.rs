//! Times `BSpline::minimum_energy` through 1,000 keyframes with `knots_per_interval = 4`
//! (acceleration, a diagonal and a non-diagonal anisotropic torque) on three inputs, median of 3
//! runs, beside `BSpline::interpolate` through the same keyframes:
//! `cargo run --release --example minimum_energy_1000 [case] [energy] [runs]`
//! (case: `walk`, `uneven`, `turn` or `all`; energy: `acceleration`, `diag`, `full` or `all`).
//!
//! The inputs (the same as `benches/minimum_energy.rs` and `benchmarks/bench_minimum_energy.py`):
//! * `walk`: a random walk, steps of `50° u^2.64` (`u` uniform: median 8°, at most 50°) about
//!   uniform axes, keyframes every 0.5–1.5 s;
//! * `uneven`: the same walk with keyframe spacings `0.2 · 25^(u^1.9)` s: from 0.2× to 5× their
//!   mean (≈ 1 s);
//! * `turn`: the walk with one 170° step at keyframe 500 and every keyframe from 700 on negated
//!   (the same rotations, the other sign).

use quatcurve::dynamics::Inertia;
use quatcurve::energy::{quadrature_energy, Energy};
use quatcurve::{BSpline, EndCondition, MinimumEnergyOptions};
use std::time::Instant;

#[path = "inputs/minimum_energy.rs"]
mod inputs;
use inputs::keyframes;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = args.get(1).map_or("all", String::as_str);
    let which = args.get(2).map_or("all", String::as_str);
    let runs: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(3);
    let nat = EndCondition::Natural;
    let median = |f: &mut dyn FnMut() -> f64| {
        let mut v: Vec<f64> = (0..runs).map(|_| f()).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let energies = [
        ("acceleration", Energy::Acceleration),
        ("diag", Energy::Torque(Inertia::diagonal(1.0, 2.0, 3.0).unwrap())),
        ("full", Energy::Torque(Inertia::new([[2.0, 0.3, -0.1], [0.3, 1.0, 0.2], [-0.1, 0.2, 0.5]]).unwrap())),
    ];
    for c in ["walk", "uneven", "turn"] {
        if case != "all" && case != c {
            continue;
        }
        let (ts, qs) = keyframes(c, 1000);
        let interp_s = median(&mut || {
            let t0 = Instant::now();
            let c = BSpline::interpolate(&ts, &qs, 4, nat, nat, Default::default()).unwrap();
            std::hint::black_box(c);
            t0.elapsed().as_secs_f64()
        });
        println!("{c}: interpolate {:.1} ms", 1e3 * interp_s);
        for (name, energy) in energies {
            if which != "all" && which != name {
                continue;
            }
            let o = MinimumEnergyOptions { energy, knots_per_interval: 4, ..Default::default() };
            let mut last = None;
            let s = median(&mut || {
                let t0 = Instant::now();
                let r = BSpline::minimum_energy(&ts, &qs, nat, nat, &o);
                let dt = t0.elapsed().as_secs_f64();
                last = Some(r);
                dt
            });
            match last.unwrap() {
                Ok((c, rep)) => println!(
                    "  {name}: median {:.1} ms, {} iterations, key error {:.1e} rad, energy {:.15e} (start {} chosen; interpolation's start {:.6e}; 12-point rule {:.9e})",
                    1e3 * s,
                    rep.iterations,
                    rep.max_keyframe_error,
                    rep.energy,
                    rep.chosen_start,
                    rep.start_energy,
                    quadrature_energy(&c, &energy, 12).unwrap()
                ),
                Err(e) => println!("  {name}: {:.1} ms, error {e}", 1e3 * s),
            }
        }
    }
}

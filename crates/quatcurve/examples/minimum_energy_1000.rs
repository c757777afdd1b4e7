//! Times `BSpline::minimum_energy` through 1,000 random keyframes with `knots_per_interval = 4`
//! (acceleration and an anisotropic torque), median of 3 runs, beside `BSpline::interpolate`
//! through the same keyframes: `cargo run --release --example minimum_energy_1000`.

use quatcurve::dynamics::{acceleration_energy, Inertia, QuadratureOptions};
use quatcurve::energy::Energy;
use quatcurve::{BSpline, EndCondition, MinimumEnergyOptions, Quat, Vec3};
use std::time::Instant;

fn main() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = 1000;
    let (mut ts, mut qs) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut t, mut q) = (0.0, Quat::IDENTITY);
    for _ in 0..n {
        ts.push(t);
        qs.push(q);
        t += 0.5 + uniform();
        q = q * Quat::from_rotation_vector(Vec3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5) * 1.2);
    }
    let nat = EndCondition::Natural;
    let median = |f: &mut dyn FnMut() -> f64| {
        let mut v: Vec<f64> = (0..3).map(|_| f()).collect();
        v.sort_by(f64::total_cmp);
        v[1]
    };
    let interp_s = median(&mut || {
        let t0 = Instant::now();
        let c = BSpline::interpolate(&ts, &qs, 4, nat, nat, Default::default()).unwrap();
        std::hint::black_box(c);
        t0.elapsed().as_secs_f64()
    });
    let interp = BSpline::interpolate(&ts, &qs, 4, nat, nat, Default::default()).unwrap();
    let e_interp = acceleration_energy(&interp, &QuadratureOptions::default()).unwrap().value;
    println!("interpolate: {:.1} ms, ∫|Ω̇|² = {e_interp:.6e}", 1e3 * interp_s);
    let inertia = Inertia::diagonal(3.0, 1.0, 0.2).unwrap();
    for (name, energy) in [("acceleration", Energy::Acceleration), ("torque diag(3, 1, 0.2)", Energy::Torque(inertia))] {
        // (the torque converges linearly: Gauss–Newton with the gyroscopic curvature only)
        let o = MinimumEnergyOptions { energy, knots_per_interval: 4, max_iterations: 1000, ..Default::default() };
        let mut last = None;
        let s = median(&mut || {
            let t0 = Instant::now();
            let r = BSpline::minimum_energy(&ts, &qs, nat, nat, &o).unwrap();
            let dt = t0.elapsed().as_secs_f64();
            last = Some(r);
            dt
        });
        let (c, rep) = last.unwrap();
        let e = acceleration_energy(&c, &QuadratureOptions::default()).unwrap().value;
        println!(
            "minimum_energy ({name}), K = 4: median {:.1} ms, {} iterations, key error {:.1e} rad, energy {:.6e} (start {:.6e}), ∫|Ω̇|² = {e:.6e} ({:.4} × interpolate's)",
            1e3 * s, rep.iterations, rep.max_keyframe_error, rep.energy, rep.start_energy, e / e_interp
        );
    }
}

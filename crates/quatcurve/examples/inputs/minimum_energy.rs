//! The 1,000-keyframe inputs shared by `examples/minimum_energy_1000.rs` and
//! `benches/minimum_energy.rs` (one definition).

use quatcurve::{Quat, Vec3};

/// The keyframes of `case` (`walk`, `uneven`, `turn`; see `minimum_energy_1000.rs`'s docs).
pub fn keyframes(case: &str, n: usize) -> (Vec<f64>, Vec<Quat>) {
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

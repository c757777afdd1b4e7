use quatcurve::{BSpline, EndCondition, Quat, Vec3, InterpolateOptions};
use std::time::Instant;
fn walk(n: usize, step: f64, seed: u64) -> (Vec<f64>, Vec<Quat>) {
    let mut s = seed;
    let mut next = move || { s ^= s << 13; s ^= s >> 7; s ^= s << 17; (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5 };
    let (mut t, mut q) = (0.0, Quat::IDENTITY);
    let mut ts = Vec::with_capacity(n); let mut qs = Vec::with_capacity(n);
    for _ in 0..n { ts.push(t); qs.push(q); t += 0.5 + 0.4 * next(); q = q * Quat::from_rotation_vector(Vec3::new(next(), next(), next()) * step); }
    (ts, qs)
}
fn main() {
    let step: f64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let (ts, qs) = walk(100_000, step, 0x9E3779B97F4A7C15);
    let mut v = vec![];
    for _ in 0..9 {
        let t0 = Instant::now();
        let (_, rep) = BSpline::interpolate_with(&ts, &qs, 4, EndCondition::Natural, EndCondition::Natural, &InterpolateOptions::default()).unwrap();
        v.push(t0.elapsed().as_secs_f64() * 1e3);
        if v.len() == 1 { println!("iterations {} err {:.1e}", rep.iterations, rep.max_keyframe_error); }
    }
    v.sort_by(f64::total_cmp);
    println!("median {:.1} ms  min {:.1}", v[4], v[0]);
}

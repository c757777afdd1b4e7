use quatcurve::{Curve, Kinematics, Quat, UniformBSpline, Vec3};
use std::time::Instant;
fn main() {
    let mut s = 0x9E3779B97F4A7C15u64;
    let mut next = || { s ^= s << 13; s ^= s >> 7; s ^= s << 17; (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5 };
    let mut q = Quat::IDENTITY;
    let qs: Vec<Quat> = (0..1000).map(|_| { q = q * Quat::from_rotation_vector(Vec3::new(next(), next(), next()) * 0.6); q }).collect();
    let c = UniformBSpline::new(4, &qs, Default::default()).unwrap();
    let n = 200_000;
    let ts: Vec<f64> = (0..n).map(|i| 999.0 * i as f64 / (n - 1) as f64).collect();
    let mut out = vec![Quat::IDENTITY; n];
    let mut ks = vec![Kinematics::default(); n];
    {
        let mut best = f64::MAX;
        for _ in 0..80 {
            let t0 = Instant::now();
            for (o, &t) in out.iter_mut().zip(&ts) { *o = Quat::new(t, t * 0.5, t * 0.25, 1.0); }
            std::hint::black_box(&out);
            best = best.min(t0.elapsed().as_secs_f64());
        }
        println!("memory only: min {:.1} ns/pt", best * 1e9 / n as f64);
    }
    let only0 = std::env::args().nth(1).is_some();
    for order in [None, Some(2), Some(3)] {
        if only0 && order.is_some() { continue; }
        let mut best = f64::MAX;
        for _ in 0..80 {
            let t0 = Instant::now();
            match order { None => c.eval_many(&ts, &mut out).unwrap(), Some(o) => c.kinematics_many(&ts, o, &mut ks).unwrap() }
            best = best.min(t0.elapsed().as_secs_f64());
        }
        println!("{:?}: min {:.1} ns/pt", order, best * 1e9 / n as f64);
    }
}
#[allow(dead_code)]
fn mem() {}

use quatcurve::{BSpline, EndCondition, Jacobian, Quat, Vec3, UniformBSpline, Curve};
use std::hint::black_box;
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
    let (ts, qs) = walk(1000, 1.0, 7);
    let curve = BSpline::interpolate(&ts, &qs, 4, EndCondition::Natural, EndCondition::Natural, Default::default()).unwrap();
    let uni = UniformBSpline::new(4, &qs, Default::default()).unwrap();
    let mut out = Jacobian::default();
    let mut hint = 0;
    let t = 0.5 * (ts[500] + ts[501]);
    let n = 1_000_000;
    for _ in 0..3 {
        let mut v = vec![];
        for _ in 0..7 {
            let t0 = Instant::now();
            for _ in 0..n / 7 { curve.jacobian_into(black_box(t), 2, &mut hint, &mut out).unwrap(); }
            v.push(t0.elapsed().as_secs_f64() * 1e9 / (n / 7) as f64);
        }
        let mut u = vec![];
        for _ in 0..7 {
            let t0 = Instant::now();
            for _ in 0..n / 7 { uni.jacobian_into(black_box(500.5), 2, &mut hint, &mut out).unwrap(); }
            u.push(t0.elapsed().as_secs_f64() * 1e9 / (n / 7) as f64);
        }
        let mut k = vec![];
        for _ in 0..7 {
            let t0 = Instant::now();
            for _ in 0..n / 7 { black_box(curve.kinematics(black_box(t), 2).unwrap()); }
            k.push(t0.elapsed().as_secs_f64() * 1e9 / (n / 7) as f64);
        }
        v.sort_by(f64::total_cmp); u.sort_by(f64::total_cmp); k.sort_by(f64::total_cmp);
        println!("knot cubic jac order2: median {:.1} ns; uniform {:.1} ns; kinematics order 2 {:.1} ns", v[3], u[3], k[3]);
    }
}

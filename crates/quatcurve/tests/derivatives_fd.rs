//! Every derivative order of every curve type against Richardson-extrapolated central finite
//! differences of the order below: Ω from q, Ω̇ from Ω, Ω̈ from Ω̇ (body frame), the world-frame
//! rates of `to_world` likewise, and `Kinematics::quat_derivative` order m from order m − 1.

mod common;
use common::*;
use quatcurve::{Curve, Kinematics};

const FRACTIONS: [f64; 5] = [0.05, 0.3, 0.5, 0.7, 0.95];

/// Worst error over the case, relative to the natural scale of each order.
struct Worst {
    name: &'static str,
    ratio: f64,
    at: f64,
}

fn check(worst: &mut Worst, name: &'static str, got: &[f64], fd: &[f64], scale: f64, t: f64) {
    let err = got.iter().zip(fd).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
    let r = err / scale;
    assert!(r.is_finite(), "{name} at t={t}: got {got:?}, fd {fd:?}");
    if r > worst.ratio {
        *worst = Worst { name, ratio: r, at: t };
    }
}

#[test]
fn every_order_of_every_curve_matches_finite_differences() {
    let tol = 1e-10;
    let mut failures = Vec::new();
    for case in all_cases() {
        let c: &dyn Curve = &*case.curve;
        let tscale = min_piece(&case.breaks).min(1.0 / (1.0 + max_rate(c)));
        let h = 2e-3 * tscale;
        let ts = interior_samples(&case.breaks, &FRACTIONS);
        let ks: Vec<Kinematics> = ts.iter().map(|&t| kin(c, t)).collect();
        let smax = |f: &dyn Fn(&Kinematics) -> f64| ks.iter().map(f).fold(0.0, f64::max);
        let s1 = smax(&|k| k.omega.norm()).max(1.0 / tscale);
        let s2 = smax(&|k| k.alpha.norm()).max(s1 / tscale);
        let s3 = smax(&|k| k.jerk.norm()).max(s2 / tscale);
        let q1 = smax(&|k| k.quat_derivative(1).norm()).max(1.0 / tscale);
        let q2 = smax(&|k| k.quat_derivative(2).norm()).max(q1 / tscale);
        let q3 = smax(&|k| k.quat_derivative(3).norm()).max(q2 / tscale);
        let mut worst = Worst { name: "-", ratio: 0.0, at: 0.0 };
        for (&t, k) in ts.iter().zip(&ks) {
            // Ω_b = 2 q⁻¹ q' with q' by finite differences of the orientation
            let dq = aq(fd(|s| qa(c.eval(s).unwrap()), t, h));
            check(&mut worst, "omega", &va(k.omega), &va((k.q.conj() * dq).vec() * 2.0), s1, t);
            check(&mut worst, "alpha", &va(k.alpha), &fd(|s| va(kin(c, s).omega), t, h), s2, t);
            check(&mut worst, "jerk", &va(k.jerk), &fd(|s| va(kin(c, s).alpha), t, h), s3, t);
            // world frame
            let w = k.to_world();
            check(&mut worst, "omega_w", &va(w.omega), &va((dq * k.q.conj()).vec() * 2.0), s1, t);
            check(&mut worst, "alpha_w", &va(w.alpha), &fd(|s| va(kin(c, s).to_world().omega), t, h), s2, t);
            check(&mut worst, "jerk_w", &va(w.jerk), &fd(|s| va(kin(c, s).to_world().alpha), t, h), s3, t);
            // quaternion derivatives
            check(&mut worst, "dq1", &qa(k.quat_derivative(1)), &qa(dq), q1, t);
            for (m, sc) in [(2, q2), (3, q3)] {
                let f = fd(|s| qa(kin(c, s).quat_derivative(m - 1)), t, h);
                check(&mut worst, if m == 2 { "dq2" } else { "dq3" }, &qa(k.quat_derivative(m)), &f, sc, t);
            }
        }
        println!("{:40} worst {:8} {:.2e} at t={:.4}", case.name, worst.name, worst.ratio, worst.at);
        if worst.ratio > tol {
            failures.push(format!("{}: {} rel err {:.3e} at t={}", case.name, worst.name, worst.ratio, worst.at));
        }
    }
    assert!(failures.is_empty(), "FD mismatches:\n{}", failures.join("\n"));
}

#[test]
fn lower_orders_agree_across_requested_orders() {
    for case in all_cases() {
        let c: &dyn Curve = &*case.curve;
        let (a, b) = c.domain();
        for i in 0..=20 {
            let t = a + (b - a) * i as f64 / 20.0;
            let full = c.kinematics(t, 3).unwrap();
            let q = c.eval(t).unwrap();
            assert!(qdist(q, full.q) <= 1e-15, "{} t={t}: eval vs kinematics", case.name);
            for order in 0..=2 {
                let k = c.kinematics(t, order).unwrap();
                let s = 1e-13 * (1.0 + full.omega.norm() + full.alpha.norm());
                assert!(qdist(k.q, full.q) <= 1e-15, "{} order {order}", case.name);
                if order >= 1 {
                    assert!(vdist(k.omega, full.omega) <= s, "{} order {order} omega", case.name);
                }
                if order >= 2 {
                    assert!(vdist(k.alpha, full.alpha) <= s, "{} order {order} alpha", case.name);
                }
            }
        }
    }
}

/// `kinematics(t, order)` leaves the fields above `order` zero ("higher fields are zero").
///
/// Bug (curve.rs `fold`, since the unrolled first-factor shortcut): the first active factor sets
/// `(ω, ω′, ω″) = w·(β′, β″, β‴)` whatever ORDER is, so a basis that fills all derivative slots
/// (the closed-form cubic Bernstein: cubic Bézier and Hermite) leaks Ω̇ into order-1 and Ω̈ into
/// order-≤2 results. Reproduction: `Bezier::new(&[q0, q1, q2, q3], (0, 1), default)
/// .kinematics(0.5, 1).alpha` is non-zero (= the order-3 Ω̇ in the local frame).
#[test]
fn unrequested_fields_are_zero() {
    let mut failures = Vec::new();
    for case in all_cases() {
        let c: &dyn Curve = &*case.curve;
        let (a, b) = c.domain();
        for i in 0..=20 {
            let t = a + (b - a) * i as f64 / 20.0;
            for order in 0..=2 {
                let k = c.kinematics(t, order).unwrap();
                let zero = quatcurve::Vec3::ZERO;
                let ok = (order >= 1 || k.omega == zero) && (order >= 2 || k.alpha == zero) && k.jerk == zero;
                if !ok {
                    failures.push(format!("{} order {order} t={t}: {k:?}", case.name));
                }
            }
        }
    }
    let names: std::collections::BTreeSet<&str> = failures.iter().map(|f| f.split(" order").next().unwrap()).collect();
    assert!(failures.is_empty(), "{} failures in {names:?}; first: {}", failures.len(), failures[0]);
}

/// Regression (found by this suite, fixed in curve.rs): `Kinematics::from_world` added `−Ω × Ω̇`
/// to the jerk of a global-frame curve even when the jerk was not asked for.
#[test]
fn global_frame_order_two_leaves_jerk_zero() {
    let mut rng = Rng::new(3);
    let rots = rng.chain(4, 1.0);
    let opts = quatcurve::CurveOptions { form: quatcurve::Form::Global, ..Default::default() };
    let c = quatcurve::Bezier::new(&rots, (0.0, 1.0), opts).unwrap();
    let k = c.kinematics(0.5, 2).unwrap();
    assert!(k.omega.cross(k.alpha).norm() > 1e-3, "the reproduction needs Ω × Ω̇ ≠ 0");
    assert_eq!(k.jerk, quatcurve::Vec3::ZERO);
}

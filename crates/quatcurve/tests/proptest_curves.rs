//! Property tests over random rotations, knots and times: unit norm, agreement with the plain
//! product rule and with finite differences, invariance under the signs of the input
//! quaternions (including consecutive steps near π, where the short way is decided by a dot
//! product near zero), short-way increments, and Hermite curves with rates up to 50 rad/s.

mod common;
use common::*;
use proptest::prelude::*;
use quatcurve::{BSpline, Bezier, Curve, CurveOptions, Form, Kinematics, Quat, UniformBSpline, Vec3};
use std::f64::consts::PI;

fn any_quat() -> impl Strategy<Value = Quat> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, 0.1..10.0f64)
        .prop_filter("non-degenerate", |(w, x, y, z, _)| w * w + x * x + y * y + z * z > 1e-2)
        .prop_map(|(w, x, y, z, s)| Quat::new(w, x, y, z) * s)
}

fn any_vec3(r: f64) -> impl Strategy<Value = Vec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn form() -> impl Strategy<Value = Form> {
    prop_oneof![Just(Form::Local), Just(Form::Global)]
}

/// Rotations whose consecutive steps are physical rotations by π ± 0.1 (S³ angle π/2 ± 0.05),
/// each quaternion given with a random sign.
fn near_pi_chain(len: std::ops::Range<usize>) -> impl Strategy<Value = Vec<Quat>> {
    (any_quat(), prop::collection::vec((any_vec3(1.0), -0.05..0.05f64, any::<bool>()), len)).prop_filter_map(
        "axes must be non-zero",
        |(q0, steps)| {
            let mut q = qnormalize(q0);
            let mut out = vec![q];
            for (axis, d, flip) in steps {
                let n = axis.norm();
                if n < 0.1 || d.abs() < 1e-6 {
                    return None;
                }
                q = q * qexp(axis * ((PI / 2.0 + d) / n));
                out.push(if flip { -q } else { q });
            }
            Some(out)
        },
    )
}

/// A random knot vector for order `k` and `n + 1` controls: gaps 0 or in [0.05, 1.5], no knot
/// repeated more than k − 1 times (k at clamped ends), non-empty domain.
fn knots_for(k: usize, n: usize) -> impl Strategy<Value = Vec<f64>> {
    (prop::collection::vec(prop_oneof![3 => 0.05..1.5f64, 1 => Just(0.0)], n + k), any::<bool>(), -5.0..5.0f64).prop_map(
        move |(mut gaps, clamped, start)| {
            gaps[k - 1] = gaps[k - 1].max(0.2);
            gaps[n] = gaps[n].max(0.2);
            let mut knots = vec![start];
            let mut run = 1;
            for g in gaps {
                let g = if g == 0.0 && run + 1 > k - 1 { 0.3 } else { g };
                run = if g == 0.0 { run + 1 } else { 1 };
                knots.push(knots.last().unwrap() + g);
            }
            if clamped {
                let (a, b) = (knots[k - 1], knots[n + 1]);
                knots[..k].iter_mut().for_each(|x| *x = a);
                knots[n + 1..].iter_mut().for_each(|x| *x = b);
            }
            knots
        },
    )
}

/// (k, knots, rotations)
fn bspline_input() -> impl Strategy<Value = (usize, Vec<f64>, Vec<Quat>)> {
    (2usize..=6, 0usize..=5).prop_flat_map(|(k, extra)| {
        let n = k - 1 + extra;
        (Just(k), knots_for(k, n), prop::collection::vec(any_quat(), n + 1))
    })
}

fn check_naive(c: &dyn Curve, naive: &Naive, t: f64, tag: &str) -> Result<(), TestCaseError> {
    let (_, b) = c.domain();
    let k = c.kinematics(t, 3).unwrap();
    let nk = naive.kin(t, t == b);
    let s = 1e-11 * (1.0 + nk.omega.norm() + nk.alpha.norm() + nk.jerk.norm());
    prop_assert!((k.q.norm() - 1.0).abs() < 1e-14, "{}: |q| = {}", tag, k.q.norm());
    prop_assert!(qdist(k.q, nk.d[0]) < 1e-12, "{} t={}: q {:?} vs {:?}", tag, t, k.q, nk.d[0]);
    prop_assert!(vdist(k.omega, nk.omega) < s, "{} t={}: Ω {:?} vs {:?}", tag, t, k.omega, nk.omega);
    prop_assert!(vdist(k.alpha, nk.alpha) < s, "{} t={}: Ω̇ {:?} vs {:?}", tag, t, k.alpha, nk.alpha);
    prop_assert!(vdist(k.jerk, nk.jerk) < s, "{} t={}: Ω̈ {:?} vs {:?}", tag, t, k.jerk, nk.jerk);
    Ok(())
}

/// FD check at `t` strictly inside a smooth piece of length `piece`.
fn check_fd(c: &dyn Curve, t: f64, piece: f64, tag: &str) -> Result<(), TestCaseError> {
    let k0 = c.kinematics(t, 3).unwrap();
    let tscale = piece.min(1.0 / (1.0 + k0.omega.norm() + k0.alpha.norm().sqrt() + k0.jerk.norm().cbrt()));
    let h = 1e-3 * tscale;
    let kin = |s: f64| -> Kinematics { c.kinematics(s, 3).unwrap() };
    let dq = aq(fd(|s| qa(kin(s).q), t, h));
    let w = (k0.q.conj() * dq).vec() * 2.0;
    let a = av(fd(|s| va(kin(s).omega), t, h));
    let j = av(fd(|s| va(kin(s).alpha), t, h));
    let s1 = (1.0 / tscale).max(k0.omega.norm());
    let s2 = (s1 / tscale).max(k0.alpha.norm());
    let s3 = (s2 / tscale).max(k0.jerk.norm());
    prop_assert!(vdist(w, k0.omega) < 1e-8 * s1, "{} t={}: Ω {:?} vs FD {:?}", tag, t, k0.omega, w);
    prop_assert!(vdist(a, k0.alpha) < 1e-8 * s2, "{} t={}: Ω̇ {:?} vs FD {:?}", tag, t, k0.alpha, a);
    prop_assert!(vdist(j, k0.jerk) < 1e-8 * s3, "{} t={}: Ω̈ {:?} vs FD {:?}", tag, t, k0.jerk, j);
    Ok(())
}

/// Random times in the domain plus a random interior point of a random piece.
fn piece_point(breaks: &[f64], pick: f64, frac: f64) -> (f64, f64) {
    let pieces: Vec<(f64, f64)> = breaks.windows(2).filter(|w| w[1] > w[0]).map(|w| (w[0], w[1])).collect();
    let (a, b) = pieces[((pick * pieces.len() as f64) as usize).min(pieces.len() - 1)];
    (a + (0.2 + 0.6 * frac) * (b - a), b - a)
}

proptest! {
    // 128 cases unless PROPTEST_CASES says otherwise (`make fuzz`)
    #![proptest_config(ProptestConfig { cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(128), ..ProptestConfig::default() })]

    #[test]
    fn bspline_on_random_knots((k, knots, rots) in bspline_input(), fr in form(),
                                times in prop::collection::vec(0.0..=1.0f64, 1..4), pick in 0.0..1.0f64, frac in 0.0..1.0f64) {
        let c = BSpline::new(k, &knots, &rots, CurveOptions { form: fr, ..Default::default() }).unwrap();
        let basis = NaiveBasis::Knots { k, knots: knots.clone() };
        let naive = Naive::from_rotations(fr, &rots, basis.clone());
        let (a, b) = c.domain();
        prop_assert_eq!((a, b), basis.domain());
        for f in times {
            let t = if f == 1.0 { b } else { (a + f * (b - a)).min(b) };
            check_naive(&c, &naive, t, &format!("k={k} {fr:?}"))?;
        }
        let (t, piece) = piece_point(&basis.breaks(), pick, frac);
        check_fd(&c, t, piece, &format!("k={k} {fr:?}"))?;
    }

    #[test]
    fn bezier_with_arbitrary_steps(rots in prop::collection::vec(any_quat(), 2..8), fr in form(),
                                   t0 in -3.0..3.0f64, len in 0.05..5.0f64, f in 0.0..=1.0f64, g in 0.05..0.95f64) {
        let t1 = t0 + len;
        let c = Bezier::new(&rots, (t0, t1), CurveOptions { form: fr, ..Default::default() }).unwrap();
        let naive = Naive::from_rotations(fr, &rots, NaiveBasis::Bernstein { n: rots.len() - 1, t0, t1 });
        let t = if f == 1.0 { t1 } else { (t0 + f * len).min(t1) };
        check_naive(&c, &naive, t, "bezier")?;
        check_fd(&c, t0 + g * len, len, "bezier")?;
        let al = align(&rots);
        prop_assert!(qdist(c.eval(t0).unwrap(), al[0]) < 1e-14);
        prop_assert!(qdist(c.eval(t1).unwrap(), *al.last().unwrap()) < 1e-12);
    }

    /// Steps of π ± 0.1 with random input signs: the curve does not depend on the signs of q_1..q_n,
    /// every increment is the short way (|ω_i| ≤ π/2), and derivatives stay right.
    #[test]
    fn steps_near_pi_are_sign_aligned(rots in near_pi_chain(1..6), flips in prop::collection::vec(any::<bool>(), 6),
                                      fr in form(), f in 0.05..0.95f64) {
        let o = CurveOptions { form: fr, ..Default::default() };
        let flipped: Vec<Quat> = rots.iter().enumerate().map(|(i, &q)| if i > 0 && flips[i] { -q } else { q }).collect();
        let n = rots.len() - 1;
        let c = Bezier::new(&rots, (0.0, 1.0), o).unwrap();
        let c2 = Bezier::new(&flipped, (0.0, 1.0), o).unwrap();
        for w in c.increments() {
            prop_assert!(w.norm() <= PI / 2.0 + 1e-12, "increment {:?} is not the short way", w);
        }
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            prop_assert_eq!(c.kinematics(t, 3).unwrap(), c2.kinematics(t, 3).unwrap());
        }
        let naive = Naive::from_rotations(fr, &rots, NaiveBasis::Bernstein { n, t0: 0.0, t1: 1.0 });
        check_naive(&c, &naive, f, "near-pi bezier")?;
        check_fd(&c, f, 1.0, "near-pi bezier")?;
        // the same for B-splines (order up to 4 fits the control count) and the uniform default
        if n >= 1 {
            let k = (n + 1).min(4);
            let knots: Vec<f64> = (0..n + k + 1).map(|i| i as f64 * 0.7).collect();
            let b1 = BSpline::new(k, &knots, &rots, o).unwrap();
            let b2 = BSpline::new(k, &knots, &flipped, o).unwrap();
            let u1 = UniformBSpline::new(4, &rots, o).unwrap();
            let u2 = UniformBSpline::new(4, &flipped, o).unwrap();
            let (a, b) = b1.domain();
            for i in 0..=10 {
                let t = a + (b - a) * i as f64 / 10.0;
                prop_assert_eq!(b1.kinematics(t.min(b), 3).unwrap(), b2.kinematics(t.min(b), 3).unwrap());
                let tu = n as f64 * i as f64 / 10.0;
                prop_assert_eq!(u1.kinematics(tu, 3).unwrap(), u2.kinematics(tu, 3).unwrap());
                prop_assert!((u1.eval(tu).unwrap().norm() - 1.0).abs() < 1e-14);
            }
            let al = align(&rots);
            prop_assert!(qdist(u1.eval(0.0).unwrap(), al[0]) < 1e-12);
            prop_assert!(qdist(u1.eval(n as f64).unwrap(), al[n]) < 1e-12);
            let naive = Naive::from_rotations(fr, &rots, NaiveBasis::Knots { k, knots });
            check_naive(&b1, &naive, a + f * (b - a), "near-pi bspline")?;
        }
    }

    #[test]
    fn hermite_with_large_rates(qa_ in any_quat(), qb_ in any_quat(), wa in any_vec3(50.0), wb in any_vec3(50.0),
                                rev in 0i32..=3, fr in form(), t0 in -2.0..2.0f64, len in 0.1..3.0f64, u in 0.02..0.98f64) {
        let t1 = t0 + len;
        let c = Bezier::hermite(qa_, qb_, wa, wb, (t0, t1), rev, CurveOptions { form: fr, ..Default::default() }).unwrap();
        let k0 = c.kinematics(t0, 1).unwrap();
        let k1 = c.kinematics(t1, 1).unwrap();
        let tol = 1e-11 * (1.0 + wa.norm() + wb.norm());
        prop_assert!(qdist(k0.q, qnormalize(qa_)) < 1e-14);
        prop_assert!(rdist(k1.q, qnormalize(qb_)) < 1e-11, "end {:?} vs {:?}", k1.q, qnormalize(qb_));
        prop_assert!(vdist(k0.omega, wa) < tol, "Ω(t0) {:?} vs {:?}", k0.omega, wa);
        prop_assert!(vdist(k1.omega, wb) < tol, "Ω(t1) {:?} vs {:?}", k1.omega, wb);
        let naive = hermite_naive(qa_, qb_, wa, wb, (t0, t1), rev, fr);
        let t = t0 + u * len;
        check_naive(&c, &naive, t, "hermite")?;
        check_fd(&c, t, len * u.min(1.0 - u), "hermite")?;
    }

    #[test]
    fn uniform_default_random(k in 2usize..=8, rots in prop::collection::vec(any_quat(), 2..9), fr in form(),
                              t0 in -2.0..2.0f64, dt in 0.05..2.0f64, f in 0.0..=1.0f64) {
        let c = UniformBSpline::with_times(k, &rots, t0, dt, CurveOptions { form: fr, ..Default::default() }).unwrap();
        let n = rots.len() - 1;
        let al = align(&rots);
        let (a, b) = c.domain();
        prop_assert!(qdist(c.eval(a).unwrap(), al[0]) < 1e-11, "start");
        prop_assert!(qdist(c.eval(b).unwrap(), al[n]) < 1e-11, "end");
        let t = (a + f * (b - a)).min(b);
        let ext = c.control_rotations();
        let naive = Naive::from_rotations(fr, &ext, NaiveBasis::Knots { k, knots: uniform_knots(k, ext.len(), t0, dt) });
        // off the knots (where either side is right for the uniform span search)
        let s = (t - t0) / dt + if k % 2 == 1 { 0.5 } else { 0.0 };
        if (s - s.round()).abs() > 1e-9 {
            check_naive(&c, &naive, t, &format!("uniform k={k}"))?;
        }
    }
}

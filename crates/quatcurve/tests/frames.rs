//! Global/local identity: the global curve of {q_i} is the inverse of the local curve of
//! {q_i⁻¹}, for every curve type built from control rotations. With p the local curve of the
//! inverses and q = p⁻¹ (derived here): Ω_q = −R(p) Ω_p, Ω̇_q = −R(p) Ω̇_p,
//! Ω̈_q = −R(p)(Ω̈_p + Ω_p × Ω̇_p).

mod common;
use common::*;
use quatcurve::{BSpline, Bezier, Curve, CurveOptions, Form, Quat, UniformBSpline};

fn build(kind: usize, rots: &[Quat], form: Form) -> (String, Box<dyn Curve>) {
    let o = CurveOptions { form, ..Default::default() };
    match kind {
        0..=5 => (format!("bezier{}", kind + 1), Box::new(Bezier::new(&rots[..kind + 2], (0.0, 1.5), o).unwrap())),
        6..=10 => {
            let k = kind - 4; // 2..=6
            let n = rots.len() - 1;
            let knots: Vec<f64> = (0..n + k + 1).map(|i| (i as f64).powf(1.3) * 0.4).collect();
            (format!("bspline k={k}"), Box::new(BSpline::new(k, &knots, rots, o).unwrap()))
        }
        11..=17 => {
            let k = kind - 9; // 2..=8
            (format!("uniform k={k}"), Box::new(UniformBSpline::with_times(k, rots, -0.5, 0.3, o).unwrap()))
        }
        _ => {
            let times: Vec<f64> = (0..rots.len()).map(|i| (i as f64).sqrt()).collect();
            ("slerp".into(), Box::new(BSpline::piecewise_slerp(&times, rots, o).unwrap()))
        }
    }
}

#[test]
fn global_curve_is_the_inverse_of_the_local_curve_of_the_inverses() {
    let mut rng = Rng::new(51);
    for kind in 0..=18 {
        for _ in 0..3 {
            let rots = rng.chain(9, 1.1);
            let inv: Vec<Quat> = rots.iter().map(|q| q.conj()).collect();
            let (name, g) = build(kind, &rots, Form::Global);
            let (_, l) = build(kind, &inv, Form::Local);
            assert_eq!(g.domain(), l.domain());
            let (a, b) = g.domain();
            for i in 0..=60 {
                let t = if i == 60 { b } else { a + (b - a) * (i as f64 + 0.01) / 60.0 };
                let kq = g.kinematics(t, 3).unwrap();
                let kp = l.kinematics(t, 3).unwrap();
                let p = kp.q;
                assert!(qdist(kq.q, p.conj()) < 1e-14, "{name} t={t}: q_global {:?} vs p⁻¹ {:?}", kq.q, p.conj());
                let s = 1e-13 * (1.0 + kp.omega.norm() + kp.alpha.norm() + kp.jerk.norm());
                let want_w = -sandwich(p, kp.omega);
                let want_a = -sandwich(p, kp.alpha);
                let want_j = -sandwich(p, kp.jerk + kp.omega.cross(kp.alpha));
                assert!(vdist(kq.omega, want_w) < s, "{name} t={t}: Ω {:?} vs {want_w:?}", kq.omega);
                assert!(vdist(kq.alpha, want_a) < s, "{name} t={t}: Ω̇");
                assert!(vdist(kq.jerk, want_j) < s, "{name} t={t}: Ω̈");
                // and eval agrees with kinematics in both
                assert!(qdist(g.eval(t).unwrap(), kq.q) < 1e-15);
            }
        }
    }
}

/// Local and global frames give different curves in general (so the identity above is not
/// trivially `q_global = q_local`), but the same end points where the curve interpolates.
#[test]
fn local_and_global_differ_but_share_interpolated_ends() {
    let mut rng = Rng::new(52);
    let rots = rng.chain(5, 1.0);
    let al = align(&rots);
    let (_, g) = build(3, &rots, Form::Global); // bezier4
    let (_, l) = build(3, &rots, Form::Local);
    let mid_g = g.eval(0.75).unwrap();
    let mid_l = l.eval(0.75).unwrap();
    assert!(rdist(mid_g, mid_l) > 1e-3, "the frames should give different curves");
    for t in [0.0, 1.5] {
        let want = if t == 0.0 { al[0] } else { al[4] };
        assert!(qdist(g.eval(t).unwrap(), want) < 1e-14 && qdist(l.eval(t).unwrap(), want) < 1e-14);
    }
}

/// Kinematics::to_world / from_world are inverse to each other and match R(q)·Ω etc.
#[test]
fn world_and_body_conversions_round_trip() {
    let mut rng = Rng::new(53);
    for _ in 0..50 {
        let q = rng.unit_quat();
        let k = quatcurve::Kinematics { q, omega: rng.vec3(5.0), alpha: rng.vec3(5.0), jerk: rng.vec3(5.0) };
        let w = k.to_world();
        assert!(vdist(w.omega, sandwich(q, k.omega)) < 1e-14);
        assert!(vdist(w.alpha, sandwich(q, k.alpha)) < 1e-14);
        assert!(vdist(w.jerk, sandwich(q, k.jerk + k.omega.cross(k.alpha))) < 1e-13);
        let back = quatcurve::Kinematics::from_world(q, w.omega, w.alpha, w.jerk);
        assert!(vdist(back.omega, k.omega) < 1e-14 && vdist(back.alpha, k.alpha) < 1e-14);
        assert!(vdist(back.jerk, k.jerk) < 1e-13);
    }
}

//! Unit norm everywhere; Bézier and Hermite end rotations; Hermite end angular velocities equal
//! the inputs in both frames for revolutions 0, 1, 3 and speeds up to 50 rad/s.

mod common;
use common::*;
use quatcurve::{Bezier, Curve, CurveOptions, Form, Quat, Vec3};

#[test]
fn unit_norm_everywhere() {
    for case in all_cases() {
        let (a, b) = case.curve.domain();
        let mut ts: Vec<f64> = (0..=400).map(|i| a + (b - a) * i as f64 / 400.0).collect();
        ts.extend_from_slice(&case.breaks);
        for t in ts {
            let q = case.curve.eval(t).unwrap();
            assert!((q.norm() - 1.0).abs() < 2e-15, "{} t={t}: |q| = {}", case.name, q.norm());
            let k = case.curve.kinematics(t, 3).unwrap();
            assert!((k.q.norm() - 1.0).abs() < 2e-15, "{} t={t}", case.name);
        }
    }
}

#[test]
fn bezier_starts_at_q0_and_ends_at_qn() {
    let mut rng = Rng::new(11);
    for form in FORMS {
        for deg in 1..=8 {
            for _ in 0..5 {
                let rots = rng.chain(deg + 1, 1.5);
                let al = align(&rots);
                let times = (rng.range(-2.0, 1.0), rng.range(1.5, 4.0));
                let c = Bezier::new(&rots, times, CurveOptions { form, ..Default::default() }).unwrap();
                let (q0, q1) = (c.eval(times.0).unwrap(), c.eval(times.1).unwrap());
                assert!(qdist(q0, al[0]) < 1e-15, "deg {deg} {form:?}: start {q0:?} vs {:?}", al[0]);
                assert!(qdist(q1, al[deg]) < 1e-14, "deg {deg} {form:?}: end {q1:?} vs {:?}", al[deg]);
                // the first control rotation keeps its sign; later ones are aligned to it
                assert!(qdist(al[0], qnormalize(rots[0])) < 1e-15);
            }
        }
    }
}

fn hermite(q_a: Quat, q_b: Quat, w_a: Vec3, w_b: Vec3, times: (f64, f64), rev: i32, form: Form) -> Bezier {
    Bezier::hermite(q_a, q_b, w_a, w_b, times, rev, CurveOptions { form, ..Default::default() }).unwrap()
}

#[test]
fn hermite_end_rotations_and_end_angular_velocities() {
    let mut rng = Rng::new(12);
    let mut checked = 0;
    for form in FORMS {
        for rev in [0, 1, 3] {
            for speed in [0.0, 0.5, 5.0, 20.0, 50.0] {
                for times in [(0.0, 1.0), (-0.3, 0.05), (2.0, 5.5)] {
                    let (q_a, q_b) = (rng.unit_quat(), rng.unit_quat());
                    let w_a = rng.unit_vec3() * speed;
                    let w_b = rng.unit_vec3() * (speed * rng.range(0.2, 1.0));
                    let c = hermite(q_a, q_b, w_a, w_b, times, rev, form);
                    let k0 = c.kinematics(times.0, 1).unwrap();
                    let k1 = c.kinematics(times.1, 1).unwrap();
                    let tag = format!("{form:?} rev={rev} speed={speed} times={times:?}");
                    // end rotations (q_b up to sign: odd revolutions end at −q_b)
                    assert!(qdist(k0.q, q_a) < 1e-15, "{tag}: start");
                    assert!(rdist(k1.q, q_b) < 1e-12 * (1.0 + speed), "{tag}: end {:?} vs {q_b:?}", k1.q);
                    // end angular velocities, body frame, physical rad/s
                    let tol = 1e-12 * (1.0 + speed);
                    assert!(vdist(k0.omega, w_a) < tol, "{tag}: Ω(t0) = {:?}, want {w_a:?}", k0.omega);
                    assert!(vdist(k1.omega, w_b) < tol, "{tag}: Ω(t1) = {:?}, want {w_b:?}", k1.omega);
                    // and the world-frame rates are R(q) Ω
                    assert!(vdist(k0.to_world().omega, sandwich(q_a, w_a)) < tol, "{tag}: world Ω(t0)");
                    assert!(vdist(k1.to_world().omega, sandwich(k1.q, w_b)) < tol, "{tag}: world Ω(t1)");
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 90);
}

/// Odd revolutions end at −q_b, even ones at +q_b (when the short-way middle step needs no flip).
#[test]
fn hermite_revolutions_flip_the_end_sign_by_parity() {
    let q_a = Quat::from_rotation_vector(Vec3::new(0.1, 0.2, -0.1));
    let q_b = Quat::from_rotation_vector(Vec3::new(0.3, 0.0, 0.2));
    let (w_a, w_b) = (Vec3::new(0.2, 0.0, 0.1), Vec3::new(0.0, -0.1, 0.2));
    for form in FORMS {
        for rev in 0..=4 {
            let c = hermite(q_a, q_b, w_a, w_b, (0.0, 1.0), rev, form);
            let want = if rev % 2 == 0 { q_b } else { -q_b };
            let got = c.eval(1.0).unwrap();
            assert!(qdist(got, want) < 1e-13, "{form:?} rev={rev}: {got:?} vs {want:?}");
        }
    }
}

/// Whole extra turns: integrate |Ω| along a single-axis Hermite and compare with the turn count.
#[test]
fn hermite_revolutions_add_whole_physical_turns() {
    use std::f64::consts::PI;
    let axis = Vec3::new(0.0, 0.6, 0.8);
    for form in FORMS {
        for rev in [0, 1, 3] {
            for (ang, w_a, w_b) in [(0.0, 0.3, 0.0), (0.7, 1.0, 2.0), (-1.2, 4.0, 0.5), (2.5, -3.0, 1.0)] {
                let q_a = Quat::from_rotation_vector(axis * 0.3);
                let q_b = Quat::from_rotation_vector(axis * (0.3 + ang));
                let c = hermite(q_a, q_b, axis * w_a, axis * w_b, (0.0, 2.0), rev, form);
                // Simpson's rule on Ω·axis (the motion stays about `axis`)
                let m = 2000;
                let h = 2.0 / m as f64;
                let mut total = 0.0;
                for i in 0..=m {
                    let k = c.kinematics(i as f64 * h, 1).unwrap();
                    assert!(k.omega.cross(axis).norm() < 1e-12, "{form:?} rev={rev}: off axis");
                    let wgt = if i == 0 || i == m { 1.0 } else if i % 2 == 1 { 4.0 } else { 2.0 };
                    total += wgt * k.omega.dot(axis);
                }
                total *= h / 3.0;
                // Expected: S³ increments w1 = Ω_a h/6, w3 = Ω_b h/6 and the middle one taken the
                // short way in SO(3) (reduced into (−π/2, π/2]), plus π per revolution along it.
                let (w1, w3) = (w_a * 2.0 / 6.0, w_b * 2.0 / 6.0);
                let mut mid = ang / 2.0 - w1 - w3;
                while mid > PI / 2.0 {
                    mid -= PI;
                }
                while mid <= -PI / 2.0 {
                    mid += PI;
                }
                let dir = if mid > 0.0 { 1.0 } else { -1.0 };
                let expect = 2.0 * (w1 + w3 + mid) + dir * 2.0 * PI * rev as f64;
                assert!((total - expect).abs() < 1e-9, "{form:?} rev={rev} ang={ang}: travelled {total}, want {expect}");
            }
        }
    }
}

/// ω_2 = 0 with revolutions: the turns go about ω_1 + ω_3, or about x when that is zero too.
#[test]
fn hermite_revolutions_without_a_middle_step() {
    use std::f64::consts::PI;
    let z = Vec3::new(0.0, 0.0, 1.0);
    for form in FORMS {
        for (w, axis) in [(Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0)), (z * 0.6, z)] {
            // q_b chosen so that the middle increment vanishes: q_b = q_a exp(ω_1) exp(ω_3)
            let q_a = Quat::IDENTITY;
            let q_b = qexp(w / 3.0) * qexp(w / 3.0);
            let c = hermite(q_a, q_b, w, w, (0.0, 1.0), 2, form);
            let m = 2000;
            let h = 1.0 / m as f64;
            let mut total = 0.0;
            for i in 0..=m {
                let k = c.kinematics(i as f64 * h, 1).unwrap();
                assert!(k.omega.cross(axis).norm() < 1e-9, "{form:?}: Ω {:?} not about {axis:?}", k.omega);
                let wgt = if i == 0 || i == m { 1.0 } else if i % 2 == 1 { 4.0 } else { 2.0 };
                total += wgt * k.omega.dot(axis);
            }
            total *= h / 3.0;
            let expect = 2.0 * (2.0 * w.norm() / 3.0) + 4.0 * PI;
            assert!((total - expect).abs() < 1e-9, "{form:?}: travelled {total}, want {expect}");
        }
    }
}

/// High degrees and orders (scratch beyond the 16 stack slots for Bézier degree > 16, the
/// largest B-spline order 16): ends, unit norm and Ω against finite differences.
#[test]
fn high_degree_and_order_curves() {
    use quatcurve::{BSpline, UniformBSpline};
    let mut rng = Rng::new(13);
    let mut curves: Vec<(String, Box<dyn Curve>, Option<(Quat, Quat)>)> = Vec::new();
    for deg in [16, 17, 33] {
        let rots = rng.chain(deg + 1, 0.4);
        let al = align(&rots);
        let c = Bezier::new(&rots, (0.0, 1.0), Default::default()).unwrap();
        curves.push((format!("bezier{deg}"), Box::new(c), Some((al[0], al[deg]))));
    }
    for k in [12, 16] {
        let rots = rng.chain(k + 3, 0.4);
        let al = align(&rots);
        let u = UniformBSpline::new(k, &rots, Default::default()).unwrap();
        curves.push((format!("uniform k={k}"), Box::new(u), Some((al[0], al[k + 2]))));
        let knots: Vec<f64> = (0..rots.len() + k).map(|i| (i as f64).powf(1.2)).collect();
        let b = BSpline::new(k, &knots, &rots, Default::default()).unwrap();
        curves.push((format!("bspline k={k}"), Box::new(b), None));
    }
    for (name, c, ends) in &curves {
        let (a, b) = c.domain();
        if let Some((qa_, qb_)) = ends {
            assert!(qdist(c.eval(a).unwrap(), *qa_) < 1e-12, "{name}: start");
            assert!(qdist(c.eval(b).unwrap(), *qb_) < 1e-12, "{name}: end");
        }
        for i in 1..40 {
            let t = a + (b - a) * (i as f64 + 0.5) / 41.0;
            let k = c.kinematics(t, 3).unwrap();
            assert!((k.q.norm() - 1.0).abs() < 1e-14, "{name}: norm");
            // one step is within a knot span only for smooth pieces; use a tiny step and a loose
            // tolerance (the B-spline with k = 16 is C^14, so spans do not matter for Ω here)
            let h = 1e-4 * (b - a);
            let dq = aq(fd(|s| qa(c.eval(s).unwrap()), t, h));
            let w = (k.q.conj() * dq).vec() * 2.0;
            assert!(vdist(w, k.omega) < 1e-7 * (1.0 + k.omega.norm()), "{name} t={t}: Ω {:?} vs FD {w:?}", k.omega);
            let al = av(fd(|s| va(c.kinematics(s, 1).unwrap().omega), t, h));
            assert!(vdist(al, k.alpha) < 1e-6 * (1.0 + k.alpha.norm()), "{name} t={t}: Ω̇");
        }
    }
}

//! B-spline continuity and local control.
//!
//! Left and right limits at a knot come from the engine itself, run over a basis wrapper that
//! pins the span (the polynomial piece of span `l` evaluated at any `t`): the piece ending at the
//! knot gives the left limit, the piece starting there the right one. C^{k−2} at every simple
//! knot for k = 2..6 (jump ≤ 1e-9 relative) while the (k−1)-th derivative jumps (for k = 5, 6 by
//! finite differences of Ω̈ on each piece), C^{k−1−m} at a knot of multiplicity m, and moving
//! `q_l` leaves the curve bit-identical outside `[t_l, t_{l+k}]`.

mod common;
use common::*;
use quatcurve::{
    ActiveSpan, BSpline, CumulativeBasis, CumulativeCurve, Curve, CurveOptions, Form, KnotBasis, Kinematics, Quat, Vec3,
};

/// A knot basis whose `locate` always returns one span.
struct Pinned {
    basis: KnotBasis,
    span: usize,
}

impl CumulativeBasis for Pinned {
    fn num_controls(&self) -> usize {
        self.basis.num_controls()
    }
    fn domain(&self) -> (f64, f64) {
        // wide enough for finite differences across the ends of the piece
        (f64::MIN, f64::MAX)
    }
    fn max_active(&self) -> usize {
        self.basis.max_active()
    }
    fn locate(&self, _t: f64, _hint: usize) -> usize {
        self.span
    }
    fn eval(&self, span: usize, t: f64, order: usize, out: &mut [[f64; 4]]) -> ActiveSpan {
        self.basis.eval(span, t, order, out)
    }
}

fn piece(k: usize, knots: &[f64], rots: &[Quat], form: Form, span: usize) -> CumulativeCurve<Pinned> {
    let basis = KnotBasis::new(k, knots, rots.len()).unwrap();
    CumulativeCurve::from_rotations(Pinned { basis, span }, rots, CurveOptions { form, ..Default::default() }).unwrap()
}

/// The non-empty spans `l` (`t_l < t_{l+1}`) inside the domain.
fn spans(k: usize, knots: &[f64]) -> Vec<usize> {
    let n = knots.len() - k - 1;
    (k - 1..=n).filter(|&l| knots[l] < knots[l + 1]).collect()
}

/// Order-`m` quantity of a kinematics record (0 = q as a 4-vector, 1..3 = Ω, Ω̇, Ω̈).
fn part(k: &Kinematics, m: usize) -> Vec<f64> {
    match m {
        0 => qa(k.q).to_vec(),
        1 => va(k.omega).to_vec(),
        2 => va(k.alpha).to_vec(),
        _ => va(k.jerk).to_vec(),
    }
}

fn vjump(a: &[f64], b: &[f64]) -> f64 {
    let d = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    let n = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    d / 1.0f64.max(n(a)).max(n(b))
}

#[test]
fn ck_minus_2_at_every_simple_knot_and_the_next_derivative_jumps() {
    let mut rng = Rng::new(31);
    let mut knots_checked = 0;
    for form in FORMS {
        for k in 2..=6 {
            for rep in 0..2 {
                let n = k + 5;
                // non-uniform simple knots; clamped ends on the second run
                let mut knots: Vec<f64> = Vec::new();
                let mut t = 0.0;
                for _ in 0..n + k + 1 {
                    knots.push(t);
                    t += rng.range(0.3, 1.5);
                }
                if rep == 1 {
                    let (a, b) = (knots[k - 1], knots[n + 1]);
                    knots[..k].iter_mut().for_each(|x| *x = a);
                    knots[n + 1..].iter_mut().for_each(|x| *x = b);
                }
                let rots = rng.chain(n + 1, 1.0);
                let plain = BSpline::new(k, &knots, &rots, CurveOptions { form, ..Default::default() }).unwrap();
                let sp = spans(k, &knots);
                for w in sp.windows(2) {
                    let (l_left, l_right) = (w[0], w[1]);
                    let tk = knots[l_right];
                    let left = piece(k, &knots, &rots, form, l_left);
                    let right = piece(k, &knots, &rots, form, l_right);
                    let kl = left.kinematics(tk, 3).unwrap();
                    let kr = right.kinematics(tk, 3).unwrap();
                    // the ordinary curve at the knot is the right piece, bit for bit
                    assert_eq!(plain.kinematics(tk, 3).unwrap(), kr, "k={k} at knot {tk}");
                    let tag = format!("{form:?} k={k} rep={rep} knot {tk}");
                    // q ∈ C^{k−2}: derivatives of q up to k−2 ⇔ Ω-derivatives up to k−3
                    for m in 0..=(k - 2).min(3) {
                        let j = vjump(&part(&kl, m), &part(&kr, m));
                        assert!(j <= 1e-9, "{tag}: order {m} jumps by {j:e}");
                    }
                    // the (k−1)-th derivative of q jumps
                    let big = match k {
                        2..=4 => vjump(&part(&kl, k - 1), &part(&kr, k - 1)),
                        5 => {
                            let h = 1e-3;
                            let dl = fd(|s| va(left.kinematics(s, 3).unwrap().jerk), tk, h);
                            let dr = fd(|s| va(right.kinematics(s, 3).unwrap().jerk), tk, h);
                            vjump(&dl, &dr)
                        }
                        _ => {
                            let h = 1e-2;
                            let dl = fd2(|s| va(left.kinematics(s, 3).unwrap().jerk), tk, h);
                            let dr = fd2(|s| va(right.kinematics(s, 3).unwrap().jerk), tk, h);
                            vjump(&dl, &dr)
                        }
                    };
                    assert!(big > 1e-4, "{tag}: order {} does not jump ({big:e})", k - 1);
                    knots_checked += 1;
                }
            }
        }
    }
    assert!(knots_checked > 100);
}

/// The same check with the finite-difference limit approach and no wrapper: values just left of
/// the knot extrapolate (linearly in the offset) to the value at the knot.
#[test]
fn left_limits_by_tiny_offsets_agree() {
    let mut rng = Rng::new(32);
    for k in 3..=6 {
        let n = k + 3;
        let knots: Vec<f64> = {
            let mut t = 0.0;
            (0..n + k + 1).map(|_| {
                t += rng.range(0.4, 1.2);
                t
            }).collect()
        };
        let rots = rng.chain(n + 1, 1.0);
        let c = BSpline::new(k, &knots, &rots, Default::default()).unwrap();
        for &tk in &knots[k..=n] {
            let (d1, d2) = (1e-7, 2e-7);
            let at = c.kinematics(tk, 3).unwrap();
            let a1 = c.kinematics(tk - d1, 3).unwrap();
            let a2 = c.kinematics(tk - d2, 3).unwrap();
            for m in 0..=(k - 2).min(3) {
                let (p1, p2, p0) = (part(&a1, m), part(&a2, m), part(&at, m));
                let lim: Vec<f64> = p1.iter().zip(&p2).map(|(x, y)| 2.0 * x - y).collect();
                let j = vjump(&lim, &p0);
                assert!(j <= 1e-9, "k={k} knot {tk} order {m}: extrapolated left limit differs by {j:e}");
            }
        }
    }
}

/// At a knot of multiplicity m the curve is C^{k−1−m}: order k−1−m continuous, k−m jumps.
#[test]
fn repeated_knots_lower_the_continuity() {
    let mut rng = Rng::new(33);
    for k in 3..=6 {
        for m in 2..k {
            let n = 2 * k + 2;
            let mut knots: Vec<f64> = Vec::new();
            let mut t = 0.0;
            for _ in 0..n + k + 1 {
                knots.push(t);
                t += rng.range(0.5, 1.5);
            }
            let at = k + 1;
            for j in 1..m {
                knots[at + j] = knots[at];
            }
            // keep the vector non-decreasing after the run
            for j in at + m..knots.len() {
                if knots[j] <= knots[j - 1] {
                    knots[j] = knots[j - 1] + 0.5;
                }
            }
            let rots = rng.chain(n + 1, 1.0);
            let sp = spans(k, &knots);
            let tk = knots[at];
            let l_right = *sp.iter().find(|&&l| knots[l] == tk).unwrap();
            let l_left = *sp.iter().rev().find(|&&l| knots[l + 1] == tk).unwrap();
            let kl = piece(k, &knots, &rots, Form::Local, l_left).kinematics(tk, 3).unwrap();
            let kr = piece(k, &knots, &rots, Form::Local, l_right).kinematics(tk, 3).unwrap();
            let cont = k - 1 - m; // C^cont
            for o in 0..=cont.min(3) {
                let j = vjump(&part(&kl, o), &part(&kr, o));
                assert!(j <= 1e-9, "k={k} m={m}: order {o} jumps by {j:e}");
            }
            if cont < 3 {
                let j = vjump(&part(&kl, cont + 1), &part(&kr, cont + 1));
                assert!(j > 1e-4, "k={k} m={m}: order {} should jump", cont + 1);
            }
        }
    }
}

#[test]
fn moving_one_control_rotation_changes_nothing_outside_its_support() {
    let mut rng = Rng::new(34);
    let mut compared = 0usize;
    for form in FORMS {
        for k in 2..=6 {
            let n = k + 4;
            for (kind, knots) in knot_vectors(k, n, &mut rng) {
                let rots = align(&rng.chain(n + 1, 0.8));
                let opts = CurveOptions { form, ..Default::default() };
                let c = BSpline::new(k, &knots, &rots, opts).unwrap();
                let (a, b) = c.domain();
                let mut ts: Vec<f64> = (0..300).map(|i| a + (b - a) * i as f64 / 300.0).collect();
                ts.push(b);
                ts.extend(knots.iter().filter(|&&x| x >= a && x <= b));
                for l in 0..=n {
                    let mut moved = rots.clone();
                    // a small move keeps every sign alignment as it was
                    moved[l] = moved[l] * qexp(rng.vec3(0.2) + Vec3::new(0.01, 0.0, 0.0));
                    let c2 = BSpline::new(k, &knots, &moved, opts).unwrap();
                    let (lo, hi) = (knots[l], knots[l + k]);
                    let mut changed_inside = false;
                    for &t in &ts {
                        let (k1, k2) = (c.kinematics(t, 3).unwrap(), c2.kinematics(t, 3).unwrap());
                        if t < lo || t > hi {
                            assert_eq!(k1, k2, "{form:?} k={k} {kind}: moving q_{l} changed t={t} outside [{lo}, {hi}]");
                            assert_eq!(c.eval(t).unwrap(), c2.eval(t).unwrap());
                            compared += 1;
                        } else if k1 != k2 {
                            changed_inside = true;
                        }
                    }
                    assert!(changed_inside || hi < a || lo > b, "{form:?} k={k} {kind}: q_{l} had no effect at all");
                }
            }
        }
    }
    assert!(compared > 10_000);
}

//! The commutative case: control rotations all about one axis give exactly `exp` of the scalar
//! spline of the angles (Bézier, B-spline orders 2..6 on non-uniform knots, Hermite as the scalar
//! cubic Hermite), with Ω, Ω̇, Ω̈ the scalar spline's derivatives along the axis; and the closed
//! form of piecewise slerp. The scalar splines are evaluated here by formulas different from the
//! cumulative ones (plain Bernstein sums with forward differences, B-spline control-point
//! differencing, Hermite basis polynomials).

mod common;
use common::*;
use quatcurve::{BSpline, Bezier, Curve, CurveOptions, Form, Quat, Vec3};

fn opts(form: Form) -> CurveOptions {
    CurveOptions { form, ..Default::default() }
}

/// `exp(axis θ/2)` (θ physical radians).
fn about(axis: Vec3, theta: f64) -> Quat {
    let (s, c) = (theta / 2.0).sin_cos();
    Quat::new(c, axis.x * s, axis.y * s, axis.z * s)
}

/// Angles θ_0..θ_n with steps in (−π, π) so the short-way alignment keeps them as given.
fn angles(rng: &mut Rng, n: usize) -> Vec<f64> {
    let mut th = vec![rng.range(-3.0, 3.0)];
    for _ in 0..n {
        let last = *th.last().unwrap();
        th.push(last + rng.range(-2.8, 2.8));
    }
    th
}

/// Compares the curve with `exp(axis θ(t)/2)` and Ω = θ' axis, Ω̇ = θ'' axis, Ω̈ = θ''' axis.
fn check(c: &dyn Curve, axis: Vec3, t: f64, theta: [f64; 4], tag: &str) {
    let k = c.kinematics(t, 3).unwrap();
    let want = about(axis, theta[0]);
    assert!(qdist(k.q, want) < 1e-14, "{tag} t={t}: q {:?} vs {want:?}", k.q);
    let s = 1e-13 * (1.0 + theta[1].abs() + theta[2].abs() + theta[3].abs());
    assert!(vdist(k.omega, axis * theta[1]) < s, "{tag} t={t}: Ω {:?} vs {}", k.omega, theta[1]);
    assert!(vdist(k.alpha, axis * theta[2]) < s, "{tag} t={t}: Ω̇ {:?} vs {}", k.alpha, theta[2]);
    assert!(vdist(k.jerk, axis * theta[3]) < s, "{tag} t={t}: Ω̈ {:?} vs {}", k.jerk, theta[3]);
}

#[test]
fn single_axis_bezier_is_exp_of_the_scalar_bezier() {
    let mut rng = Rng::new(21);
    for form in FORMS {
        for n in 1..=6 {
            let axis = rng.unit_vec3();
            let th = angles(&mut rng, n);
            let rots: Vec<Quat> = th.iter().map(|&a| about(axis, a)).collect();
            let (t0, t1) = (0.3, 1.9);
            let h = t1 - t0;
            let c = Bezier::new(&rots, (t0, t1), opts(form)).unwrap();
            for i in 0..=10 {
                let t = if i == 10 { t1 } else { t0 + h * i as f64 / 10.0 };
                let u = (t - t0) / h;
                // θ^(d)(u) = n!/(n−d)! Σ_i Δ^d θ_i b_{i,n−d}(u), divided by h^d
                let mut diff = th.clone();
                let mut theta = [0.0; 4];
                for (d, td) in theta.iter_mut().enumerate() {
                    if d > n {
                        break;
                    }
                    let m = n - d;
                    let bern: f64 = (0..=m).map(|j| diff[j] * binom(m, j) * (1.0 - u).powi((m - j) as i32) * u.powi(j as i32)).sum();
                    let falling: f64 = (0..d).map(|r| (n - r) as f64).product();
                    *td = falling * bern / h.powi(d as i32);
                    diff = diff.windows(2).map(|w| w[1] - w[0]).collect();
                }
                check(&c, axis, t, theta, &format!("bezier{n} {form:?}"));
            }
        }
    }
}

/// θ^(d)(t) of the scalar B-spline Σ c_i B_{i,k}(t) by control-point differencing:
/// c^(d)_i = (k−d)(c^(d−1)_i − c^(d−1)_{i−1})/(t_{i+k−d} − t_i), basis of order k − d.
fn scalar_bspline(knots: &[f64], k: usize, c: &[f64], t: f64, left: bool) -> [f64; 4] {
    let n = c.len() - 1;
    let mut coef: Vec<f64> = c.to_vec(); // coef[i] for i = d..=n (lower entries unused)
    let mut out = [0.0; 4];
    for (d, od) in out.iter_mut().enumerate() {
        if d >= k {
            break;
        }
        if d > 0 {
            let mut next = vec![0.0; n + 1];
            for i in d..=n {
                let den = knots[i + k - d] - knots[i];
                next[i] = if den > 0.0 { (k - d) as f64 * (coef[i] - coef[i - 1]) / den } else { 0.0 };
            }
            coef = next;
        }
        *od = (d..=n).map(|i| coef[i] * bspl(knots, i, k - d, t, 0, left)).sum();
    }
    out
}

#[test]
fn single_axis_bspline_is_exp_of_the_scalar_bspline() {
    let mut rng = Rng::new(22);
    for form in FORMS {
        for k in 2..=6 {
            let n = k + 4;
            for (kind, knots) in knot_vectors(k, n, &mut rng) {
                let axis = rng.unit_vec3();
                let th = angles(&mut rng, n);
                let rots: Vec<Quat> = th.iter().map(|&a| about(axis, a)).collect();
                let c = BSpline::new(k, &knots, &rots, opts(form)).unwrap();
                let (_, b) = c.domain();
                let basis = NaiveBasis::Knots { k, knots: knots.clone() };
                let mut ts = interior_samples(&basis.breaks(), &[0.0, 0.2, 0.5, 0.9]);
                ts.push(b);
                for t in ts {
                    let theta = scalar_bspline(&knots, k, &th, t, t == b);
                    check(&c, axis, t, theta, &format!("k={k} {kind} {form:?}"));
                }
            }
        }
    }
}

#[test]
fn single_axis_hermite_is_exp_of_the_scalar_cubic_hermite() {
    use std::f64::consts::PI;
    let mut rng = Rng::new(23);
    for form in FORMS {
        for rev in [0, 1, 3] {
            for _ in 0..4 {
                let axis = rng.unit_vec3();
                let (t0, t1) = (rng.range(-1.0, 0.0), rng.range(0.5, 2.0));
                let h = t1 - t0;
                let th_a = rng.range(-3.0, 3.0);
                // small rates and a forward step, so that the middle increment needs no
                // short-way reduction and the revolutions go the positive way
                let step = rng.range(0.4, 2.0);
                let (wa, wb) = (rng.range(-0.2, 0.5), rng.range(-0.2, 0.5));
                let c = Bezier::hermite(about(axis, th_a), about(axis, th_a + step), axis * wa, axis * wb, (t0, t1), rev, opts(form))
                    .unwrap();
                let th_b = th_a + step + 2.0 * PI * rev as f64;
                for i in 0..=12 {
                    let t = if i == 12 { t1 } else { t0 + h * i as f64 / 12.0 };
                    let u = (t - t0) / h;
                    // standard cubic Hermite basis and its u-derivatives
                    let h00 = [2.0 * u.powi(3) - 3.0 * u * u + 1.0, 6.0 * u * u - 6.0 * u, 12.0 * u - 6.0, 12.0];
                    let h10 = [u.powi(3) - 2.0 * u * u + u, 3.0 * u * u - 4.0 * u + 1.0, 6.0 * u - 4.0, 6.0];
                    let h01 = [-2.0 * u.powi(3) + 3.0 * u * u, -6.0 * u * u + 6.0 * u, -12.0 * u + 6.0, -12.0];
                    let h11 = [u.powi(3) - u * u, 3.0 * u * u - 2.0 * u, 6.0 * u - 2.0, 6.0];
                    let mut theta = [0.0; 4];
                    for d in 0..4 {
                        theta[d] = (h00[d] * th_a + h10[d] * h * wa + h01[d] * th_b + h11[d] * h * wb) / h.powi(d as i32);
                    }
                    check(&c, axis, t, theta, &format!("hermite rev={rev} {form:?}"));
                }
            }
        }
    }
}

#[test]
fn piecewise_slerp_closed_form() {
    let mut rng = Rng::new(24);
    for form in FORMS {
        let times = [-1.0, -0.2, 0.0, 1.3, 4.0, 4.1];
        let rots = rng.chain(times.len(), 1.4);
        let al = align(&rots);
        let c = BSpline::piecewise_slerp(&times, &rots, opts(form)).unwrap();
        for i in 1..times.len() {
            let (ta, tb) = (times[i - 1], times[i]);
            for f in [0.0, 0.25, 0.5, 0.999, 1.0] {
                let t = ta + f * (tb - ta);
                if f == 1.0 && i + 1 < times.len() {
                    continue; // belongs to the next piece
                }
                let s = (t - ta) / (tb - ta);
                let k = c.kinematics(t, 3).unwrap();
                // local: q_{i−1} exp(s log(q_{i−1}⁻¹ q_i)); global: exp(s log(q_i q_{i−1}⁻¹)) q_{i−1};
                // both are the same geodesic with the same constant body rate
                let w = qlog(al[i - 1].conj() * al[i]);
                let want = al[i - 1] * qexp(w * s);
                let want_g = qexp(qlog(al[i] * al[i - 1].conj()) * s) * al[i - 1];
                assert!(qdist(want, want_g) < 1e-14);
                assert!(qdist(k.q, want) < 1e-14, "{form:?} piece {i} s={s}");
                let omega = w * (2.0 / (tb - ta));
                assert!(vdist(k.omega, omega) < 1e-13 * (1.0 + omega.norm()), "{form:?} piece {i} s={s}");
                assert!(k.alpha.norm() < 1e-12 && k.jerk.norm() < 1e-12, "{form:?} piece {i} s={s}");
            }
        }
        // keyframes are interpolated
        for (t, q) in times.iter().zip(&al) {
            assert!(qdist(c.eval(*t).unwrap(), *q) < 1e-14);
        }
    }
}

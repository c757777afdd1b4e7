//! The uniform default B-spline: equals the general B-spline with knots t_i = i − 2 and the
//! appendix's explicit phantoms (order 4), equals the appendix's pseudo-code implemented naively,
//! interpolates q_0 and q_n for orders 2..8, and for every order is the general B-spline on the
//! documented knots with phantoms on the documented geodesic continuation.

mod common;
use common::*;
use quatcurve::{BSpline, Curve, CurveOptions, Form, Kinematics, Quat, UniformBSpline};

fn opts(form: Form) -> CurveOptions {
    CurveOptions { form, ..Default::default() }
}

fn assert_same(a: &Kinematics, b: &Kinematics, tag: &str) {
    assert_same_up_to(a, b, 3, tag)
}

/// Compares q and the first `order` derivatives.
fn assert_same_up_to(a: &Kinematics, b: &Kinematics, order: usize, tag: &str) {
    let s = 1.0 + b.omega.norm() + b.alpha.norm() + b.jerk.norm();
    assert!(qdist(a.q, b.q) < 1e-14, "{tag}: q {:?} vs {:?}", a.q, b.q);
    assert!(vdist(a.omega, b.omega) < 1e-13 * s, "{tag}: Ω");
    assert!(vdist(a.alpha, b.alpha) < 1e-13 * s, "{tag}: Ω̇");
    if order >= 3 {
        assert!(vdist(a.jerk, b.jerk) < 1e-13 * s, "{tag}: Ω̈");
    }
}

/// Times over `[t0, t0 + n dt]`: a grid, the knots, and points just beside them.
fn times(t0: f64, dt: f64, n: usize) -> Vec<f64> {
    let end = t0 + dt * n as f64;
    let mut ts: Vec<f64> = (0..200).map(|i| t0 + (end - t0) * i as f64 / 200.0).collect();
    for i in 0..=n {
        let t = t0 + dt * i as f64;
        ts.extend([t, t - 1e-9, t + 1e-9]);
    }
    ts.push(end);
    ts.retain(|&t| t >= t0 && t <= end);
    ts
}

#[test]
fn cubic_uniform_default_is_the_general_bspline_with_appendix_phantoms() {
    let mut rng = Rng::new(41);
    for form in FORMS {
        for n in [1, 2, 3, 7] {
            for (t0, dt) in [(0.0, 1.0), (-2.5, 0.3)] {
                let rots = rng.chain(n + 1, 1.1);
                let u = if (t0, dt) == (0.0, 1.0) {
                    UniformBSpline::new(4, &rots, opts(form)).unwrap()
                } else {
                    UniformBSpline::with_times(4, &rots, t0, dt, opts(form)).unwrap()
                };
                // controls q_{−1}, q_0..q_n, q_{n+1}; knot of q_i's basis function at t_i = i − 2,
                // i.e. knots (t0 + dt·(m − 3)) for m = 0..n+6 in 0-based control numbering
                let ext = with_cubic_phantoms(&rots);
                let knots: Vec<f64> = (0..ext.len() + 4).map(|m| t0 + dt * (m as f64 - 3.0)).collect();
                let g = BSpline::new(4, &knots, &ext, opts(form)).unwrap();
                let end = t0 + dt * n as f64;
                assert_eq!(u.domain(), (t0, end));
                let gd = g.domain();
                assert!((gd.0 - t0).abs() < 1e-15 && (gd.1 - end).abs() < 1e-13, "{gd:?}");
                for t in times(t0, dt, n) {
                    let tg = t.clamp(gd.0, gd.1);
                    // Ω̈ of the cubic jumps at the knots, where either span is right (the uniform
                    // basis finds its span from (t − t0)/dt, which may round to either side)
                    let at_knot = knots.iter().any(|&x| (x - t).abs() < 1e-12);
                    let order = if at_knot { 2 } else { 3 };
                    let (ku, kg) = (u.kinematics(t, 3).unwrap(), g.kinematics(tg, 3).unwrap());
                    assert_same_up_to(&ku, &kg, order, &format!("{form:?} n={n} t={t}"));
                }
            }
        }
    }
}

/// The uniform cubic B-spline basis function of the appendix (knots i−2 .. i+2, centred at i).
fn cardinal_cubic(x: f64) -> f64 {
    if !(0.0..4.0).contains(&x) {
        0.0
    } else if x < 1.0 {
        x.powi(3) / 6.0
    } else if x < 2.0 {
        (-3.0 * x.powi(3) + 12.0 * x * x - 12.0 * x + 4.0) / 6.0
    } else if x < 3.0 {
        (3.0 * x.powi(3) - 24.0 * x * x + 60.0 * x - 44.0) / 6.0
    } else {
        (4.0 - x).powi(3) / 6.0
    }
}

/// The paper's appendix "uniform-B-spline", line by line.
fn appendix_uniform(q: &[Quat], t: f64) -> Quat {
    let n = q.len() as i64 - 1;
    let ext = with_cubic_phantoms(q); // ext[i + 1] = q_i, i = −1..=n+1
    let get = |i: i64| ext[(i + 1) as usize];
    let b = |i: i64| cardinal_cubic(t - (i - 2) as f64); // B_{i,4}(t), t_i = i − 2
    let bt = |i: i64| (i..=i + 4).map(b).sum::<f64>(); // B̃_{i,k}(t) = Σ_{j=i}^{i+k} B_{j,k}(t)
    let l = (t - 1.0).floor() as i64;
    let mut r = get(l);
    let mut i = l + 1;
    while (i as f64) < t + 2.0 {
        assert!(i <= n + 1);
        r = r * qexp(qlog(get(i - 1).conj() * get(i)) * bt(i));
        i += 1;
    }
    r
}

#[test]
fn uniform_default_matches_the_appendix_pseudo_code() {
    let mut rng = Rng::new(42);
    for n in [1, 2, 4, 9] {
        let rots = rng.chain(n + 1, 1.2);
        let u = UniformBSpline::new(4, &rots, Default::default()).unwrap();
        for t in times(0.0, 1.0, n) {
            let want = appendix_uniform(&rots, t);
            let got = u.eval(t).unwrap();
            assert!(qdist(got, want) < 1e-14, "n={n} t={t}: {got:?} vs {want:?}");
        }
        // the appendix's comments: uniform-B-spline(0) = q_0, uniform-B-spline(n) = q_n
        let al = align(&rots);
        assert!(qdist(appendix_uniform(&rots, 0.0), al[0]) < 1e-14);
        assert!(qdist(appendix_uniform(&rots, n as f64), al[n]) < 1e-14);
    }
}

#[test]
fn uniform_default_interpolates_the_end_rotations_for_orders_2_to_8() {
    let mut rng = Rng::new(43);
    for form in FORMS {
        for k in 2..=8 {
            for n in [1, 2, 3, 6, 11] {
                for step in [0.3, 1.2] {
                    let rots = rng.chain(n + 1, step);
                    let al = align(&rots);
                    let (t0, dt) = (rng.range(-1.0, 1.0), rng.range(0.1, 2.0));
                    let c = UniformBSpline::with_times(k, &rots, t0, dt, opts(form)).unwrap();
                    let (a, b) = c.domain();
                    assert_eq!(a, t0);
                    assert!((b - (t0 + dt * n as f64)).abs() < 1e-15 * (1.0 + b.abs()));
                    let tag = format!("{form:?} k={k} n={n} step={step}");
                    let (qa_, qb_) = (c.eval(a).unwrap(), c.eval(b).unwrap());
                    assert!(qdist(qa_, al[0]) < 1e-12, "{tag}: start {qa_:?} vs {:?}", al[0]);
                    assert!(qdist(qb_, al[n]) < 1e-12, "{tag}: end {qb_:?} vs {:?}", al[n]);
                    let c0 = UniformBSpline::new(k, &rots, opts(form)).unwrap();
                    assert!(qdist(c0.eval(0.0).unwrap(), al[0]) < 1e-12, "{tag}: new() start");
                    assert!(qdist(c0.eval(n as f64).unwrap(), al[n]) < 1e-12, "{tag}: new() end");
                }
            }
        }
    }
}

/// Every order: the curve is the general B-spline on the documented knots
/// τ_j = t0 + dt (j − (k−1) − e/2) with the reported control rotations, the real ones are the
/// input (aligned), and the ⌊(k−1)/2⌋ phantoms at each end continue one geodesic
/// (q_{−r} = q_0 exp(−r v), q_{n+r} = q_n exp(r v')).
#[test]
fn every_order_is_the_general_bspline_with_geodesic_phantoms() {
    let mut rng = Rng::new(44);
    for form in FORMS {
        for k in 2..=8 {
            let n = 6;
            let rots = rng.chain(n + 1, 1.0);
            let al = align(&rots);
            let (t0, dt) = (0.25, 0.5);
            let c = UniformBSpline::with_times(k, &rots, t0, dt, opts(form)).unwrap();
            let ext = c.control_rotations();
            let m = (k - 1) / 2;
            assert_eq!(ext.len(), n + 1 + 2 * m, "k={k}");
            for i in 0..=n {
                assert!(qdist(ext[m + i], al[i]) < 1e-15, "k={k}: real control {i}");
            }
            // geodesic continuation in the curve's form
            let step = |a: Quat, b: Quat| match form {
                Form::Local => qlog(a.conj() * b),
                Form::Global => qlog(b * a.conj()),
            };
            for r in 1..m {
                let v1 = step(ext[r - 1], ext[r]);
                let v2 = step(ext[r], ext[r + 1]);
                assert!(vdist(v1, v2) < 1e-12, "{form:?} k={k}: left phantoms not on one geodesic");
                let w1 = step(ext[n + m + r - 1], ext[n + m + r]);
                let w2 = step(ext[n + m + r], ext[n + m + r + 1]);
                assert!(vdist(w1, w2) < 1e-12, "{form:?} k={k}: right phantoms not on one geodesic");
            }
            let knots = uniform_knots(k, ext.len(), t0, dt);
            let g = BSpline::new(k, &knots, &ext, opts(form)).unwrap();
            let (a, b) = c.domain();
            for t in times(t0, dt, n) {
                // skip the knots themselves: either side is a valid span there
                if knots.iter().any(|&x| (x - t).abs() < 1e-12) {
                    continue;
                }
                assert!(t >= a && t <= b);
                assert_same(&c.kinematics(t, 3).unwrap(), &g.kinematics(t, 3).unwrap(), &format!("{form:?} k={k} t={t}"));
            }
        }
    }
}

#[test]
fn uniform_order_two_is_piecewise_slerp_through_the_controls() {
    let mut rng = Rng::new(45);
    for form in FORMS {
        let n = 5;
        let rots = rng.chain(n + 1, 1.3);
        let (t0, dt) = (1.0, 0.4);
        let u = UniformBSpline::with_times(2, &rots, t0, dt, opts(form)).unwrap();
        let ts: Vec<f64> = (0..=n).map(|i| t0 + dt * i as f64).collect();
        let s = BSpline::piecewise_slerp(&ts, &rots, opts(form)).unwrap();
        for i in 0..n {
            for f in [0.0, 0.3, 0.5, 0.9] {
                let t = t0 + dt * (i as f64 + f);
                if f == 0.0 {
                    assert!(qdist(u.eval(t).unwrap(), s.eval(t).unwrap()) < 1e-14);
                    continue;
                }
                assert_same(&u.kinematics(t, 3).unwrap(), &s.kinematics(t, 3).unwrap(), &format!("{form:?} t={t}"));
            }
        }
    }
}

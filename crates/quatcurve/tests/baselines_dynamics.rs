//! Baselines against naive implementations written here, continuity verdicts, and the dynamics
//! (energies, peaks, quadrature) against closed forms.

use quatcurve::baselines::{SchlagBSpline, ShoemakeSpline, SlerpBezier, Squad};
use quatcurve::dynamics::{self, Inertia, QuadratureOptions};
use quatcurve::{BSpline, Bezier, Curve, Kinematics, Quat, UniformBSpline, Vec3};

// ---------- naive quaternion algebra on [w, x, y, z] arrays (independent of the crate) ----------
type Q = [f64; 4];

fn qmul(a: Q, b: Q) -> Q {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}
fn qconj(a: Q) -> Q {
    [a[0], -a[1], -a[2], -a[3]]
}
fn qdot(a: Q, b: Q) -> f64 {
    a.iter().zip(&b).map(|(x, y)| x * y).sum()
}
fn qscale(a: Q, s: f64) -> Q {
    [a[0] * s, a[1] * s, a[2] * s, a[3] * s]
}
fn qadd(a: Q, b: Q) -> Q {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}
fn qnormalize(a: Q) -> Q {
    qscale(a, 1.0 / qdot(a, a).sqrt())
}
/// Classic slerp formula sin((1−u)θ)/sinθ a + sin(uθ)/sinθ b (no exp/log involved).
fn nslerp(a: Q, b: Q, u: f64) -> Q {
    let c = qdot(a, b).clamp(-1.0, 1.0);
    let th = c.acos();
    if th < 1e-9 {
        return qnormalize(qadd(qscale(a, 1.0 - u), qscale(b, u)));
    }
    let s = th.sin();
    qadd(qscale(a, ((1.0 - u) * th).sin() / s), qscale(b, (u * th).sin() / s))
}
/// exp of a pure quaternion (S³ units) and log, naive.
fn nexp(v: [f64; 3]) -> Q {
    let th = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if th == 0.0 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let s = th.sin() / th;
    [th.cos(), v[0] * s, v[1] * s, v[2] * s]
}
fn nlog(q: Q) -> [f64; 3] {
    let s = (q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if s == 0.0 {
        return [0.0; 3];
    }
    let th = s.atan2(q[0]);
    [q[1] * th / s, q[2] * th / s, q[3] * th / s]
}
fn to_q(q: Quat) -> Q {
    [q.w, q.x, q.y, q.z]
}
fn from_q(q: Q) -> Quat {
    Quat::new(q[0], q[1], q[2], q[3])
}

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn vec(&mut self, s: f64) -> Vec3 {
        Vec3::new(self.next() * s, self.next() * s, self.next() * s)
    }
}

/// A random walk of rotations with physical steps of about `step` rad, sign-aligned.
fn walk(seed: u64, n: usize, step: f64) -> Vec<Quat> {
    let mut r = Lcg(seed);
    let mut q = vec![Quat::from_rotation_vector(r.vec(1.0))];
    for _ in 1..n {
        let p = *q.last().unwrap();
        let mut nq = p * Quat::from_rotation_vector(r.vec(step));
        if nq.dot(p) < 0.0 {
            nq = -nq;
        }
        q.push(nq);
    }
    q
}

// ---------- naive baselines ----------
fn naive_de_casteljau(ctrl: &[Q], u: f64) -> Q {
    let mut p = ctrl.to_vec();
    for level in 1..p.len() {
        for i in 0..p.len() - level {
            p[i] = nslerp(p[i], p[i + 1], u);
        }
    }
    p[0]
}
fn ndouble(p: Q, q: Q) -> Q {
    qadd(qscale(q, 2.0 * qdot(p, q)), qscale(p, -1.0))
}
fn nbisect(p: Q, q: Q) -> Q {
    qnormalize(qadd(p, q))
}
fn naive_shoemake(keys: &[Q], t: f64, s: f64) -> Q {
    let n = keys.len() - 1;
    let i = (t.floor() as usize).min(n - 1);
    let u = t - i as f64;
    let prev = |j: usize| if j == 0 { ndouble(keys[1], keys[0]) } else { keys[j - 1] };
    let next = |j: usize| if j == n { ndouble(keys[n - 1], keys[n]) } else { keys[j + 1] };
    let a = |j: usize| nslerp(keys[j], nbisect(ndouble(prev(j), keys[j]), next(j)), s);
    let b = |j: usize| qnormalize(ndouble(a(j), keys[j]));
    naive_de_casteljau(&[keys[i], a(i), b(i + 1), keys[i + 1]], u)
}
fn naive_squad(keys: &[Q], t: f64) -> Q {
    let n = keys.len() - 1;
    let i = (t.floor() as usize).min(n - 1);
    let u = t - i as f64;
    let prev = |j: usize| if j == 0 { qmul(qmul(keys[0], qconj(keys[1])), keys[0]) } else { keys[j - 1] };
    let next = |j: usize| if j == n { qmul(qmul(keys[n], qconj(keys[n - 1])), keys[n]) } else { keys[j + 1] };
    let s = |j: usize| {
        let a = nlog(qmul(qconj(keys[j]), next(j)));
        let b = nlog(qmul(qconj(keys[j]), prev(j)));
        qmul(keys[j], nexp([-(a[0] + b[0]) / 4.0, -(a[1] + b[1]) / 4.0, -(a[2] + b[2]) / 4.0]))
    };
    nslerp(nslerp(keys[i], keys[i + 1], u), nslerp(s(i), s(i + 1), u), 2.0 * u * (1.0 - u))
}
fn naive_schlag(p: &[Q], t: f64) -> Q {
    let n = p.len() - 1;
    let mut e = vec![qmul(qmul(p[0], qconj(p[1])), p[0])];
    e.extend_from_slice(p);
    e.push(qmul(qmul(p[n], qconj(p[n - 1])), p[n]));
    let i = (t.floor() as usize).min(n - 1);
    let u = t - i as f64;
    let a0 = nslerp(e[i], e[i + 1], (u + 2.0) / 3.0);
    let a1 = nslerp(e[i + 1], e[i + 2], (u + 1.0) / 3.0);
    let a2 = nslerp(e[i + 2], e[i + 3], u / 3.0);
    let b0 = nslerp(a0, a1, (u + 1.0) / 2.0);
    let b1 = nslerp(a1, a2, u / 2.0);
    nslerp(b0, b1, u)
}

/// Body angular velocity of a naive curve by a 4th-order central difference: Ω = 2 q⁻¹ q'.
fn fd_omega(f: &dyn Fn(f64) -> Q, t: f64, h: f64) -> Vec3 {
    let d: Vec<f64> = (0..4)
        .map(|k| (8.0 * (f(t + h)[k] - f(t - h)[k]) - (f(t + 2.0 * h)[k] - f(t - 2.0 * h)[k])) / (12.0 * h))
        .collect();
    let w = qmul(qconj(f(t)), [d[0], d[1], d[2], d[3]]);
    Vec3::new(2.0 * w[1], 2.0 * w[2], 2.0 * w[3])
}
fn fd_alpha(f: &dyn Fn(f64) -> Q, t: f64, h: f64) -> Vec3 {
    let w = |s: f64| fd_omega(f, s, h / 4.0);
    (w(t + h) - w(t - h)) * (8.0 / (12.0 * h)) - (w(t + 2.0 * h) - w(t - 2.0 * h)) * (1.0 / (12.0 * h))
}

/// Checks a baseline against its naive form: value to 1e-12, Ω to 1e-7 and Ω̇ to 1e-5 relative,
/// at interior points of segments (the finite-difference stencil must not cross a joint).
fn check_against_naive(c: &dyn Curve, naive: &dyn Fn(f64) -> Q, ts: &[f64]) {
    for &t in ts {
        let k = c.kinematics(t, 2).unwrap();
        let nq = naive(t);
        assert!((k.q.dot(from_q(nq)).abs() - 1.0).abs() < 1e-12 && (to_q(k.q)[0] - nq[0]).abs() < 1e-12, "value at {t}");
        let w = fd_omega(naive, t, 1e-3);
        assert!((k.omega - w).norm() <= 1e-7 * (1.0 + w.norm()), "omega at {t}: {:?} vs {:?}", k.omega, w);
        let a = fd_alpha(naive, t, 2e-3);
        assert!((k.alpha - a).norm() <= 1e-5 * (1.0 + a.norm()), "alpha at {t}: {:?} vs {:?}", k.alpha, a);
    }
}

fn interior_times(n_seg: usize) -> Vec<f64> {
    (0..n_seg).flat_map(|i| [0.13, 0.5, 0.87].map(|u| i as f64 + u)).collect()
}

#[test]
fn slerp_bezier_matches_naive_de_casteljau() {
    for (seed, step) in [(1, 0.3), (2, 1.5), (3, 2.5)] {
        let q = walk(seed, 4, step);
        let nq: Vec<Q> = q.iter().map(|&q| to_q(q)).collect();
        let c = SlerpBezier::new(&q, (0.0, 1.0), Default::default()).unwrap();
        check_against_naive(&c, &|t| naive_de_casteljau(&nq, t), &[0.01, 0.2, 0.5, 0.77, 0.99]);
        assert!(c.eval(1.0).unwrap().dot(q[3]) > 1.0 - 1e-14);
        // degree 5 and a time interval other than [0, 1]: u = (t − 2)/3
        let q = walk(seed + 10, 6, step);
        let nq: Vec<Q> = q.iter().map(|&q| to_q(q)).collect();
        let c = SlerpBezier::new(&q, (2.0, 5.0), Default::default()).unwrap();
        check_against_naive(&c, &|t| naive_de_casteljau(&nq, (t - 2.0) / 3.0), &[2.1, 3.3, 4.9]);
    }
}

#[test]
fn shoemake_spline_matches_naive_with_each_shortening() {
    for (seed, step) in [(4, 0.4), (5, 1.2)] {
        let q = walk(seed, 6, step);
        let nq: Vec<Q> = q.iter().map(|&q| to_q(q)).collect();
        let times: Vec<f64> = (0..6).map(|i| i as f64).collect();
        for s in [1.0 / 3.0, 1.0, 0.5] {
            let c = ShoemakeSpline::with_shortening(&times, &q, s, Default::default()).unwrap();
            check_against_naive(&c, &|t| naive_shoemake(&nq, t, s), &interior_times(5));
            for (i, &k) in q.iter().enumerate() {
                assert!(c.eval(i as f64).unwrap().dot(k) > 1.0 - 1e-13, "keyframe {i}");
            }
        }
        let d = ShoemakeSpline::new(&times, &q, Default::default()).unwrap();
        assert_eq!(d.shortening(), 1.0 / 3.0);
    }
}

#[test]
fn squad_matches_naive() {
    for (seed, step) in [(6, 0.4), (7, 1.4)] {
        let q = walk(seed, 6, step);
        let nq: Vec<Q> = q.iter().map(|&q| to_q(q)).collect();
        let times: Vec<f64> = (0..6).map(|i| i as f64).collect();
        let c = Squad::new(&times, &q, Default::default()).unwrap();
        check_against_naive(&c, &|t| naive_squad(&nq, t), &interior_times(5));
    }
}

#[test]
fn schlag_matches_naive_and_interpolates() {
    for (seed, step) in [(8, 0.4), (9, 1.4)] {
        let q = walk(seed, 6, step);
        let nq: Vec<Q> = q.iter().map(|&q| to_q(q)).collect();
        let c = SchlagBSpline::new(&q, 0.0, 1.0, Default::default()).unwrap();
        check_against_naive(&c, &|t| naive_schlag(&nq, t), &interior_times(5));
        assert!(c.eval(0.0).unwrap().dot(q[0]) > 1.0 - 1e-14);
        assert!(c.eval(5.0).unwrap().dot(q[5]) > 1.0 - 1e-14);
        let ip = SchlagBSpline::interpolate(&q, 0.0, 1.0, 1e-13, 500, Default::default()).unwrap();
        for (i, &k) in q.iter().enumerate() {
            let d = ip.eval(i as f64).unwrap().dot(k).abs();
            assert!(d > 1.0 - 1e-13, "keyframe {i}: {d}");
        }
    }
}

#[test]
fn jerk_matches_finite_differences_of_acceleration() {
    let q = walk(11, 5, 1.0);
    let times = [0.0, 1.0, 2.0, 3.0, 4.0];
    let curves: Vec<Box<dyn Curve>> = vec![
        Box::new(ShoemakeSpline::new(&times, &q, Default::default()).unwrap()),
        Box::new(Squad::new(&times, &q, Default::default()).unwrap()),
        Box::new(SchlagBSpline::new(&q, 0.0, 1.0, Default::default()).unwrap()),
    ];
    for c in &curves {
        for t in [0.3, 1.6, 3.4] {
            let h = 1e-4;
            let j = c.kinematics(t, 3).unwrap().jerk;
            let a = |s: f64| c.kinematics(s, 2).unwrap().alpha;
            let fd = (a(t + h) - a(t - h)) / (2.0 * h);
            assert!((j - fd).norm() < 1e-5 * (1.0 + j.norm()), "{j:?} vs {fd:?}");
        }
    }
}

#[test]
fn bad_input_names_the_argument() {
    let q = walk(12, 4, 0.5);
    let e = ShoemakeSpline::new(&[0.0, 1.0, 1.0, 2.0], &q, Default::default()).unwrap_err();
    assert!(e.to_string().contains("times[2]"), "{e}");
    let mut bad = q.clone();
    bad[2] = Quat::new(0.0, 0.0, 0.0, 0.0);
    let e = Squad::new(&[0.0, 1.0, 2.0, 3.0], &bad, Default::default()).unwrap_err();
    assert!(e.to_string().contains("rotations[2]"), "{e}");
    let e = ShoemakeSpline::with_shortening(&[0.0, 1.0, 2.0, 3.0], &q, 0.0, Default::default()).unwrap_err();
    assert!(e.to_string().contains("shortening"), "{e}");
    let e = SchlagBSpline::new(&q[..1], 0.0, 1.0, Default::default()).unwrap_err();
    assert!(e.to_string().contains("rotations"), "{e}");
    let e = SchlagBSpline::new(&q, 0.0, -1.0, Default::default()).unwrap_err();
    assert!(e.to_string().contains("dt"), "{e}");
    let c = Squad::new(&[0.0, 1.0, 2.0, 3.0], &q, Default::default()).unwrap();
    assert!(c.eval(3.5).unwrap_err().to_string().contains("outside the domain"));
    let e = Inertia::new([[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).unwrap_err();
    assert!(e.to_string().contains("inertia[3]"), "{e}");
}

// ---------- continuity ----------

fn max_rel_jumps(c: &dyn Curve) -> (f64, f64) {
    let j = dynamics::joint_jumps(c);
    assert!(!j.is_empty());
    j.iter().fold((0.0f64, 0.0f64), |(w, a), j| {
        (w.max(j.omega / (1.0 + j.omega_scale)), a.max(j.alpha / (1.0 + j.alpha_scale)))
    })
}

#[test]
fn continuity_verdicts() {
    let q = walk(13, 7, 1.0);
    let times: Vec<f64> = (0..7).map(|i| i as f64).collect();
    let ours = UniformBSpline::new(4, &q, Default::default()).unwrap();
    let (w, a) = max_rel_jumps(&ours);
    assert!(w < 1e-9 && a < 1e-7, "ours must be C2: {w:e} {a:e}");
    for (name, c) in [
        ("shoemake", Box::new(ShoemakeSpline::new(&times, &q, Default::default()).unwrap()) as Box<dyn Curve>),
        ("squad", Box::new(Squad::new(&times, &q, Default::default()).unwrap())),
    ] {
        let (w, a) = max_rel_jumps(c.as_ref());
        assert!(w < 1e-8, "{name} is C1 at uniform keyframes: {w:e}");
        assert!(a > 1e-3, "{name} jumps in acceleration: {a:e}");
    }
    // the same numbers at explicitly given joints
    let sq = Squad::new(&times, &q, Default::default()).unwrap();
    assert_eq!(dynamics::joint_jumps_at(&sq, &times[1..6]).unwrap(), dynamics::joint_jumps(&sq));
    assert!(dynamics::joint_jumps_at(&sq, &[0.0]).unwrap_err().to_string().contains("at[0]"));
    // piecewise slerp jumps in velocity already
    let ps = BSpline::piecewise_slerp(&times, &q, Default::default()).unwrap();
    assert!(max_rel_jumps(&ps).0 > 1e-2);
}

// ---------- dynamics ----------

#[test]
fn constant_rate_rotation_has_zero_energy() {
    let o = QuadratureOptions::default();
    let q = [Quat::IDENTITY, Quat::from_rotation_vector(Vec3::new(0.3, -0.2, 0.9))];
    let c = BSpline::piecewise_slerp(&[0.0, 2.0], &q, Default::default()).unwrap();
    assert!(dynamics::acceleration_energy(&c, &o).unwrap().value < 1e-25);
    // nine whole turns about z at 18π rad/s: a Hermite with 3 extra revolutions whose three
    // increments are equal (ω_1 = ω_3 = 18π/6 = 3π in S³, ω_2 = 0 + 3π), i.e. a constant rate
    let w = Vec3::new(0.0, 0.0, 18.0 * core::f64::consts::PI);
    let h = Bezier::hermite(Quat::IDENTITY, Quat::IDENTITY, w, w, (0.0, 1.0), 3, Default::default()).unwrap();
    let e = dynamics::acceleration_energy(&h, &o).unwrap().value;
    assert!(e < 1e-20, "{e}");
    // ... while a torque-free spin about a principal axis needs no torque either
    let i = Inertia::diagonal(1.0, 2.0, 3.0).unwrap();
    assert!(dynamics::torque_energy(&h, &i, &o).unwrap().value < 1e-18);
    assert!(dynamics::peak_torque(&h, &i).unwrap().value < 1e-9);
}

/// Polynomials as coefficient vectors (ascending powers).
fn pmul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut r = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            r[i + j] += x * y;
        }
    }
    r
}
fn pint01(a: &[f64]) -> f64 {
    a.iter().enumerate().map(|(i, c)| c / (i + 1) as f64).sum()
}
fn pder(a: &[f64]) -> Vec<f64> {
    a.iter().enumerate().skip(1).map(|(i, c)| c * i as f64).collect()
}
fn binom(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

#[test]
fn polynomial_rotation_about_one_axis_matches_closed_form() {
    // Bézier of degree n about axis e with physical control angles a_i over [0, T]:
    // θ(u) = Σ a_i C(n,i)(1−u)^{n−i}u^i, Ω = θ_u/T e, Ω̇ = θ_uu/T² e.
    let e = Vec3::new(1.0, 2.0, -2.0) / 3.0;
    let big_t = 2.5;
    for (n, angles) in [(3usize, vec![0.0, 0.7, -0.4, 2.0]), (5, vec![0.1, 1.0, 3.0, 2.0, 4.5, 9.0])] {
        let q: Vec<Quat> = angles.iter().map(|&a| Quat::from_rotation_vector(e * a)).collect();
        let c = Bezier::new(&q, (1.0, 1.0 + big_t), quatcurve::CurveOptions { keep_signs: true, ..Default::default() }).unwrap();
        let mut theta = vec![0.0; n + 1];
        for (i, &a) in angles.iter().enumerate() {
            // C(n,i) (1−u)^{n−i} u^i expanded
            let mut p = vec![binom(n, i) * a];
            for _ in 0..n - i {
                p = pmul(&p, &[1.0, -1.0]);
            }
            for _ in 0..i {
                p = pmul(&p, &[0.0, 1.0]);
            }
            for (k, v) in p.iter().enumerate() {
                theta[k] += v;
            }
        }
        let d1 = pder(&theta);
        let d2 = pder(&d1);
        let exact_alpha = pint01(&pmul(&d2, &d2)) / big_t.powi(3);
        let o = QuadratureOptions::default();
        let got = dynamics::acceleration_energy(&c, &o).unwrap().value;
        assert!((got - exact_alpha).abs() <= 1e-10 * exact_alpha, "n={n}: {got} vs {exact_alpha}");
        // torque with a full symmetric tensor: τ = θ'' I e + θ'² e × I e, the two parts orthogonal
        let m = [[2.0, 0.3, -0.2], [0.3, 1.5, 0.4], [-0.2, 0.4, 1.0]];
        let inertia = Inertia::new(m).unwrap();
        let ie = inertia.apply(e);
        let d1sq = pmul(&d1, &d1);
        let exact_tau = ie.norm_squared() * exact_alpha + e.cross(ie).norm_squared() * pint01(&pmul(&d1sq, &d1sq)) / big_t.powi(3);
        let got = dynamics::torque_energy(&c, &inertia, &o).unwrap().value;
        assert!((got - exact_tau).abs() <= 1e-10 * exact_tau, "n={n}: {got} vs {exact_tau}");
        // peak |Ω̇| = max |θ_uu|/T² over [0, 1] (θ_uu sampled finely in the test)
        let peak_exact = (0..=100_000)
            .map(|i| {
                let u = i as f64 / 100_000.0;
                d2.iter().rev().fold(0.0, |acc, c| acc * u + c).abs()
            })
            .fold(0.0, f64::max)
            / big_t.powi(2);
        let p = dynamics::peak_acceleration(&c).unwrap();
        assert!((p.value - peak_exact).abs() <= 1e-9 * peak_exact, "{} vs {peak_exact}", p.value);
    }
}

#[test]
fn adaptive_quadrature_agrees_with_a_fine_composite_rule() {
    // A 3-D curve over many spans; reference: composite 5-point Gauss on 4000 pieces.
    let q = walk(14, 9, 1.3);
    let c = UniformBSpline::with_times(4, &q, 0.0, 0.5, Default::default()).unwrap();
    assert_eq!(c.breakpoints().len(), 9);
    let x = [0.0, -0.538469310105683, 0.538469310105683, -0.906179845938664, 0.906179845938664];
    let w = [0.568888888888889, 0.478628670499366, 0.478628670499366, 0.236926885056189, 0.236926885056189];
    let (a, b) = c.domain();
    let m = 4000;
    let f = |k: &Kinematics| k.alpha.norm_squared();
    let mut reference = 0.0;
    for i in 0..m {
        let (lo, hi) = (a + (b - a) * i as f64 / m as f64, a + (b - a) * (i + 1) as f64 / m as f64);
        for j in 0..5 {
            let t = 0.5 * (lo + hi) + 0.5 * (hi - lo) * x[j];
            reference += 0.5 * (hi - lo) * w[j] * f(&c.kinematics(t, 2).unwrap());
        }
    }
    let got = dynamics::integrate(&c, 2, &f, &QuadratureOptions::default()).unwrap();
    assert!((got.value - reference).abs() <= 1e-9 * reference, "{} vs {reference}", got.value);
    // and for a baseline with kinks in acceleration at its joints
    let times: Vec<f64> = (0..9).map(|i| i as f64).collect();
    let s = Squad::new(&times, &q, Default::default()).unwrap();
    let fine = dynamics::integrate(&s, 2, &f, &QuadratureOptions { rel_tol: 1e-13, ..Default::default() }).unwrap();
    let coarse = dynamics::acceleration_energy(&s, &QuadratureOptions::default()).unwrap();
    assert!((fine.value - coarse.value).abs() <= 1e-9 * fine.value);
}

#[test]
fn breakpoints_of_each_curve() {
    let q = walk(15, 6, 0.5);
    let u = UniformBSpline::new(4, &q, Default::default()).unwrap();
    assert_eq!(u.breakpoints(), vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
    let b = Bezier::new(&q[..4], (1.0, 2.0), Default::default()).unwrap();
    assert_eq!(b.breakpoints(), vec![1.0, 2.0]);
    let s = SchlagBSpline::new(&q, 1.0, 0.5, Default::default()).unwrap();
    assert_eq!(s.breakpoints(), vec![1.0, 1.5, 2.0, 2.5, 3.0, 3.5]);
    // domain [t_3, t_6]; the repeated interior knot appears once
    let knots = [0.0, 0.0, 0.0, 0.0, 0.7, 0.7, 2.5, 2.5, 2.5, 2.5];
    let k = quatcurve::BSpline::new(4, &knots, &q, Default::default()).unwrap();
    assert_eq!(k.breakpoints(), vec![0.0, 0.7, 2.5]);
    let h = quatcurve::HermiteSpline::new(&[0.0, 1.0, 2.5], &q[..3], None, Default::default()).unwrap();
    assert_eq!(h.breakpoints(), vec![0.0, 1.0, 2.5]);
}

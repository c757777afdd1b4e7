//! Shared helpers for the integration tests: a deterministic RNG, an independent quaternion
//! exp/log, independent basis functions (direct Bernstein sums, Cox–de Boor recursion with the
//! standard derivative formula), a plain product-rule implementation of the cumulative curve and
//! its derivatives, Richardson finite differences, and one list with every curve type.
//!
//! Nothing here calls the crate's basis or engine code: the crate is only used for `Quat`/`Vec3`
//! arithmetic (Hamilton product, conjugate, sums) and for building the curves under test.
#![allow(dead_code)]

use quatcurve::{
    BSpline, Bezier, Curve, CurveOptions, Extrapolate, Form, Kinematics, Quat, UniformBSpline, Vec3,
};

// ---------------------------------------------------------------------------------------------
// The fit tests' known curve.

/// The cubic B-spline the fit tests recover: `n` controls a random walk of 0.4 rad normal steps
/// (seed 12345), clamped uniform knots on `[0, 10]`, construction form `form`.
pub fn fit_truth(n: usize, form: Form) -> BSpline {
    let mut rng = Xorshift(12345);
    let mut q = Quat::IDENTITY;
    let qs: Vec<Quat> = (0..n)
        .map(|_| {
            q = q * Quat::from_rotation_vector(rng.normal_vec3(0.4));
            q
        })
        .collect();
    let k = 4;
    let mut kn = vec![0.0; k];
    kn.extend((1..n - k + 1).map(|j| 10.0 * j as f64 / (n - k + 1) as f64));
    kn.extend(vec![10.0; k]);
    BSpline::new(k, &kn, &qs, CurveOptions { form, ..Default::default() }).unwrap()
}

// ---------------------------------------------------------------------------------------------
// Deterministic random numbers (xorshift64, the fit and minimum-energy tests' noise: their
// tolerances were set on these streams).

/// xorshift64 from the seed in `.0` (non-zero).
pub struct Xorshift(pub u64);

impl Xorshift {
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
    /// Three standard normals, times `s`.
    pub fn normal_vec3(&mut self, s: f64) -> Vec3 {
        Vec3::new(self.normal(), self.normal(), self.normal()) * s
    }
    /// Uniform in the cube [−s, s)³.
    pub fn cube_vec3(&mut self, s: f64) -> Vec3 {
        Vec3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0)) * s
    }
}

// ---------------------------------------------------------------------------------------------
// Deterministic random numbers (splitmix64).

pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// A random unit vector.
    pub fn unit_vec3(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }
    /// A random vector with norm in [0, r].
    pub fn vec3(&mut self, r: f64) -> Vec3 {
        self.unit_vec3() * (r * self.uniform())
    }
    /// A random unit quaternion (uniform on S³ by rejection).
    pub fn unit_quat(&mut self) -> Quat {
        loop {
            let q = Quat::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            let n = q.norm();
            if n > 0.1 && n <= 1.0 {
                return q * (1.0 / n);
            }
        }
    }
    /// `n` rotations in a chain with S³ steps of norm ≤ `max_step`, each given with a random
    /// sign and a random non-unit norm (the constructors must normalise and sign-align).
    pub fn chain(&mut self, n: usize, max_step: f64) -> Vec<Quat> {
        let mut q = self.unit_quat();
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            if i > 0 {
                q = q * qexp(self.vec3(max_step));
            }
            let sign = if self.uniform() < 0.3 { -1.0 } else { 1.0 };
            out.push(q * (sign * self.range(0.5, 2.0)));
        }
        out
    }
}

// ---------------------------------------------------------------------------------------------
// Independent quaternion helpers (S³ units: qexp(v) = (cos|v|, v̂ sin|v|)).

pub fn qexp(v: Vec3) -> Quat {
    let th = (v.x * v.x + v.y * v.y + v.z * v.z).sqrt();
    if th < 1e-6 {
        let k = 1.0 - th * th / 6.0;
        Quat::new(1.0 - th * th / 2.0, v.x * k, v.y * k, v.z * k)
    } else {
        let k = th.sin() / th;
        Quat::new(th.cos(), v.x * k, v.y * k, v.z * k)
    }
}

/// Logarithm of a unit quaternion, norm ≤ π.
pub fn qlog(q: Quat) -> Vec3 {
    let s = (q.x * q.x + q.y * q.y + q.z * q.z).sqrt();
    if s == 0.0 {
        return Vec3::ZERO;
    }
    let th = s.atan2(q.w);
    Vec3::new(q.x, q.y, q.z) * (th / s)
}

pub fn qnormalize(q: Quat) -> Quat {
    let n = (q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z).sqrt();
    Quat::new(q.w / n, q.x / n, q.y / n, q.z / n)
}

pub fn qdot(a: Quat, b: Quat) -> f64 {
    a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z
}

pub fn qdist(a: Quat, b: Quat) -> f64 {
    (a - b).norm()
}

/// Distance between rotations (ignores the sign of the quaternion).
pub fn rdist(a: Quat, b: Quat) -> f64 {
    (a - b).norm().min((a + b).norm())
}

pub fn vdist(a: Vec3, b: Vec3) -> f64 {
    (a - b).norm()
}

/// Normalise and sign-align (`q_i · q_{i−1} ≥ 0`), as DESIGN.md §3 specifies.
pub fn align(qs: &[Quat]) -> Vec<Quat> {
    let mut out: Vec<Quat> = Vec::with_capacity(qs.len());
    for &q in qs {
        let mut u = qnormalize(q);
        if let Some(&p) = out.last() {
            if qdot(u, p) < 0.0 {
                u = -u;
            }
        }
        out.push(u);
    }
    out
}

/// Rotate `v` by the unit quaternion `q` as the sandwich product `q v q*`.
pub fn sandwich(q: Quat, v: Vec3) -> Vec3 {
    (q * Quat::pure(v) * q.conj()).vec()
}

pub fn binom(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    (0..k).fold(1.0, |acc, j| acc * (n - j) as f64 / (j + 1) as f64)
}

// ---------------------------------------------------------------------------------------------
// Independent bases.

/// The basis of a naive curve: `B̃_i` for factors `i = 1..=n` and its first three time
/// derivatives.
#[derive(Clone, Debug)]
pub enum NaiveBasis {
    /// Bernstein of degree `n` over `[t0, t1]` (paper eq. 9), by power-basis expansion of the
    /// direct sum `Σ_{j≥i} C(n,j)(1−u)^{n−j}u^j`.
    Bernstein { n: usize, t0: f64, t1: f64 },
    /// B-spline of order `k` on `knots` (Cox–de Boor).
    Knots { k: usize, knots: Vec<f64> },
}

/// `d^d/dt^d B_{i,k}(t)` by Cox–de Boor with the standard derivative formula
/// `B'_{i,k} = (k−1)[B_{i,k−1}/(t_{i+k−1}−t_i) − B_{i+1,k−1}/(t_{i+k}−t_{i+1})]` (0/0 = 0).
/// `left`: the order-1 functions are left-continuous (`t_i < t ≤ t_{i+1}`), giving left limits.
pub fn bspl(kn: &[f64], i: usize, k: usize, t: f64, d: usize, left: bool) -> f64 {
    if k == 1 {
        if d > 0 {
            return 0.0;
        }
        let inside = if left { kn[i] < t && t <= kn[i + 1] } else { kn[i] <= t && t < kn[i + 1] };
        return if inside { 1.0 } else { 0.0 };
    }
    let d1 = kn[i + k - 1] - kn[i];
    let d2 = kn[i + k] - kn[i + 1];
    if d == 0 {
        let mut v = 0.0;
        if d1 > 0.0 {
            v += (t - kn[i]) / d1 * bspl(kn, i, k - 1, t, 0, left);
        }
        if d2 > 0.0 {
            v += (kn[i + k] - t) / d2 * bspl(kn, i + 1, k - 1, t, 0, left);
        }
        v
    } else {
        let mut v = 0.0;
        if d1 > 0.0 {
            v += bspl(kn, i, k - 1, t, d - 1, left) / d1;
        }
        if d2 > 0.0 {
            v -= bspl(kn, i + 1, k - 1, t, d - 1, left) / d2;
        }
        (k - 1) as f64 * v
    }
}

/// `d^d/dt^d` of the polynomial piece of `B_{i,k}` on the knot span `piece`
/// (`kn[piece] < kn[piece + 1]`), at any `t`: Cox–de Boor with the order-1 functions replaced
/// by the span's indicator (1 for `i = piece`, whatever `t`). Inside the span it is [`bspl`];
/// outside it continues the span's polynomials.
pub fn bspl_piece(kn: &[f64], i: usize, k: usize, t: f64, d: usize, piece: usize) -> f64 {
    if k == 1 {
        return if d == 0 && i == piece { 1.0 } else { 0.0 };
    }
    let d1 = kn[i + k - 1] - kn[i];
    let d2 = kn[i + k] - kn[i + 1];
    let mut v = 0.0;
    if d == 0 {
        if d1 > 0.0 {
            v += (t - kn[i]) / d1 * bspl_piece(kn, i, k - 1, t, 0, piece);
        }
        if d2 > 0.0 {
            v += (kn[i + k] - t) / d2 * bspl_piece(kn, i + 1, k - 1, t, 0, piece);
        }
        v
    } else {
        if d1 > 0.0 {
            v += bspl_piece(kn, i, k - 1, t, d - 1, piece) / d1;
        }
        if d2 > 0.0 {
            v -= bspl_piece(kn, i + 1, k - 1, t, d - 1, piece) / d2;
        }
        (k - 1) as f64 * v
    }
}

impl NaiveBasis {
    pub fn num_factors(&self) -> usize {
        match self {
            NaiveBasis::Bernstein { n, .. } => *n,
            NaiveBasis::Knots { k, knots } => knots.len() - k - 1,
        }
    }

    pub fn domain(&self) -> (f64, f64) {
        match self {
            NaiveBasis::Bernstein { t0, t1, .. } => (*t0, *t1),
            NaiveBasis::Knots { k, knots } => (knots[k - 1], knots[knots.len() - k]),
        }
    }

    /// Distinct break points inside the domain (the ends included).
    pub fn breaks(&self) -> Vec<f64> {
        let (a, b) = self.domain();
        self.breaks_in(a, b)
    }

    /// Distinct break points inside `[a, b]` (the ends included).
    pub fn breaks_in(&self, a: f64, b: f64) -> Vec<f64> {
        let mut v = vec![a];
        if let NaiveBasis::Knots { knots, .. } = self {
            for &x in knots {
                if x > a && x < b && x > *v.last().unwrap() {
                    v.push(x);
                }
            }
        }
        v.push(b);
        v
    }

    /// `out[i] = [B̃_i, B̃_i', B̃_i'', B̃_i''']` for `i = 0..=n` (`B̃_0 = 1`).
    pub fn cumulative(&self, t: f64, left: bool) -> Vec<[f64; 4]> {
        self.cumulative_piece(t, left, None)
    }

    /// The knot span (index `l`, `kn[l] ≤ at < kn[l + 1]`) whose piece holds the time `at`.
    pub fn piece_at(&self, at: f64) -> Option<usize> {
        match self {
            NaiveBasis::Bernstein { .. } => None,
            NaiveBasis::Knots { knots, .. } => Some(knots.iter().rposition(|&x| x <= at).unwrap()),
        }
    }

    /// As [`NaiveBasis::cumulative`], but with the polynomial pieces of knot span `piece` at any
    /// `t` (the Bernstein polynomials are one piece already).
    pub fn cumulative_piece(&self, t: f64, left: bool, piece: Option<usize>) -> Vec<[f64; 4]> {
        let n = self.num_factors();
        let mut out = vec![[0.0; 4]; n + 1];
        match self {
            NaiveBasis::Bernstein { n, t0, t1 } => {
                let n = *n;
                let h = t1 - t0;
                let u = (t - t0) / h;
                for (i, o) in out.iter_mut().enumerate() {
                    // power-basis coefficients of Σ_{j≥i} C(n,j)(1−u)^{n−j}u^j
                    let mut c = vec![0.0; n + 1];
                    for j in i..=n {
                        for m in 0..=(n - j) {
                            let sgn = if m % 2 == 0 { 1.0 } else { -1.0 };
                            c[j + m] += binom(n, j) * binom(n - j, m) * sgn;
                        }
                    }
                    for d in 0..4 {
                        let mut s = 0.0;
                        for (e, &ce) in c.iter().enumerate() {
                            if e >= d {
                                let falling: f64 = (0..d).map(|r| (e - r) as f64).product();
                                s += ce * falling * u.powi((e - d) as i32);
                            }
                        }
                        o[d] = s / h.powi(d as i32);
                    }
                }
            }
            NaiveBasis::Knots { k, knots } => {
                let mut single = vec![[0.0; 4]; n + 1];
                for (j, s) in single.iter_mut().enumerate() {
                    for d in 0..4 {
                        s[d] = match piece {
                            Some(l) => bspl_piece(knots, j, *k, t, d, l),
                            None => bspl(knots, j, *k, t, d, left),
                        };
                    }
                }
                let mut acc = [0.0; 4];
                for i in (0..=n).rev() {
                    for d in 0..4 {
                        acc[d] += single[i][d];
                    }
                    out[i] = acc;
                }
            }
        }
        out
    }
}

// ---------------------------------------------------------------------------------------------
// The plain product-rule curve.

/// `q = q0 · Π_{i=1..n} exp(ω_i B̃_i)` (local) or `Π_{i=n..1} exp(ω_i B̃_i) · q0` (global), the
/// full product (no folded prefix), differentiated term by term.
#[derive(Clone, Debug)]
pub struct Naive {
    pub form: Form,
    pub q0: Quat,
    /// ω_1..ω_n (S³ units), `omegas[i-1] = ω_i`.
    pub omegas: Vec<Vec3>,
    pub basis: NaiveBasis,
}

/// Physical body-frame kinematics plus the quaternion derivatives.
#[derive(Clone, Copy, Debug)]
pub struct NaiveKin {
    pub d: [Quat; 4],
    pub omega: Vec3,
    pub alpha: Vec3,
    pub jerk: Vec3,
    pub omega_w: Vec3,
    pub alpha_w: Vec3,
    pub jerk_w: Vec3,
}

impl Naive {
    /// From control rotations (normalised and sign-aligned here): `ω_i = log(q_{i−1}⁻¹ q_i)`
    /// (local) or `log(q_i q_{i−1}⁻¹)` (global).
    pub fn from_rotations(form: Form, rots: &[Quat], basis: NaiveBasis) -> Naive {
        Naive::from_rotations_keep_signs(form, &align(rots), basis)
    }

    /// As [`Naive::from_rotations`] but with the signs as given (only normalised): `keep_signs`.
    pub fn from_rotations_keep_signs(form: Form, rots: &[Quat], basis: NaiveBasis) -> Naive {
        let q: Vec<Quat> = rots.iter().map(|&x| qnormalize(x)).collect();
        assert_eq!(q.len(), basis.num_factors() + 1);
        let omegas = (1..q.len())
            .map(|i| match form {
                Form::Local => qlog(q[i - 1].conj() * q[i]),
                Form::Global => qlog(q[i] * q[i - 1].conj()),
            })
            .collect();
        Naive { form, q0: q[0], omegas, basis }
    }

    /// `[q, q', q'', q''']` by the general Leibniz rule over the factors.
    pub fn derivs(&self, t: f64, left: bool) -> [Quat; 4] {
        self.derivs_from(self.basis.cumulative(t, left))
    }

    /// The same from basis rows `b` (as [`NaiveBasis::cumulative`] gives them).
    pub fn derivs_from(&self, b: Vec<[f64; 4]>) -> [Quat; 4] {
        let zero = Quat::new(0.0, 0.0, 0.0, 0.0);
        let konst = |q: Quat| [q, zero, zero, zero];
        let expf = |w: Vec3, bi: [f64; 4]| {
            let wq = Quat::pure(w);
            let w2 = wq * wq;
            let w3 = w2 * wq;
            let e = qexp(w * bi[0]);
            [
                e,
                wq * bi[1] * e,
                (wq * bi[2] + w2 * (bi[1] * bi[1])) * e,
                (wq * bi[3] + w2 * (3.0 * bi[1] * bi[2]) + w3 * (bi[1] * bi[1] * bi[1])) * e,
            ]
        };
        let mut factors: Vec<[Quat; 4]> = Vec::new();
        match self.form {
            Form::Local => {
                factors.push(konst(self.q0));
                for (i, w) in self.omegas.iter().enumerate() {
                    factors.push(expf(*w, b[i + 1]));
                }
            }
            Form::Global => {
                for (i, w) in self.omegas.iter().enumerate().rev() {
                    factors.push(expf(*w, b[i + 1]));
                }
                factors.push(konst(self.q0));
            }
        }
        let mut acc = konst(Quat::IDENTITY);
        for f in &factors {
            let mut next = [zero; 4];
            for (m, nm) in next.iter_mut().enumerate() {
                for j in 0..=m {
                    *nm = *nm + acc[j] * f[m - j] * binom(m, j);
                }
            }
            acc = next;
        }
        acc
    }

    pub fn kin(&self, t: f64, left: bool) -> NaiveKin {
        Self::kin_from(self.derivs(t, left))
    }

    /// The kinematics at any `t` of the polynomial piece that holds the time `at` (the end span's
    /// own formula continued, for [`Extrapolate::Extend`]).
    pub fn kin_piece(&self, t: f64, at: f64) -> NaiveKin {
        let piece = self.basis.piece_at(at);
        Self::kin_from(self.derivs_from(self.basis.cumulative_piece(t, false, piece)))
    }

    fn kin_from(d: [Quat; 4]) -> NaiveKin {
        let c: Vec<Quat> = d.iter().map(|q| q.conj()).collect();
        // Ω_b = 2 q̄ q',  Ω̇_b = 2(q̄' q' + q̄ q''),  Ω̈_b = 2(q̄'' q' + 2 q̄' q'' + q̄ q''')
        let omega = (c[0] * d[1]).vec() * 2.0;
        let alpha = (c[1] * d[1] + c[0] * d[2]).vec() * 2.0;
        let jerk = (c[2] * d[1] + c[1] * d[2] * 2.0 + c[0] * d[3]).vec() * 2.0;
        // Ω_w = 2 q' q̄ and its derivatives
        let omega_w = (d[1] * c[0]).vec() * 2.0;
        let alpha_w = (d[2] * c[0] + d[1] * c[1]).vec() * 2.0;
        let jerk_w = (d[3] * c[0] + d[2] * c[1] * 2.0 + d[1] * c[2]).vec() * 2.0;
        NaiveKin { d, omega, alpha, jerk, omega_w, alpha_w, jerk_w }
    }
}

/// Hermite increments written from DESIGN.md §4 / the paper's §5.2 with the errata fixed.
pub fn hermite_naive(q_a: Quat, q_b: Quat, w_a: Vec3, w_b: Vec3, times: (f64, f64), rev: i32, form: Form) -> Naive {
    let q_a = qnormalize(q_a);
    let q_b = qnormalize(q_b);
    let h = times.1 - times.0;
    let (wa, wb) = match form {
        Form::Local => (w_a, w_b),
        Form::Global => (sandwich(q_a, w_a), sandwich(q_b, w_b)),
    };
    let w1 = wa * (h / 6.0);
    let w3 = wb * (h / 6.0);
    let mut mid = match form {
        Form::Local => qexp(-w1) * q_a.conj() * q_b * qexp(-w3),
        Form::Global => qexp(-w3) * q_b * q_a.conj() * qexp(-w1),
    };
    if mid.w < 0.0 {
        mid = -mid;
    }
    let mut w2 = qlog(mid);
    if rev != 0 {
        let th = w2.norm();
        let axis = if th > 0.0 {
            w2 / th
        } else if (w1 + w3).norm() > 0.0 {
            (w1 + w3) / (w1 + w3).norm()
        } else {
            Vec3::new(1.0, 0.0, 0.0)
        };
        w2 += axis * (rev as f64 * std::f64::consts::PI);
    }
    Naive { form, q0: q_a, omegas: vec![w1, w2, w3], basis: NaiveBasis::Bernstein { n: 3, t0: times.0, t1: times.1 } }
}

/// The uniform default's knots as documented: `τ_j = t0 + dt (j − (k−1) − e/2)`, `e = k mod 2`,
/// for `count` extended control rotations.
pub fn uniform_knots(k: usize, count: usize, t0: f64, dt: f64) -> Vec<f64> {
    let e = (k % 2) as f64;
    (0..count + k).map(|j| t0 + dt * (j as f64 - (k - 1) as f64 - e / 2.0)).collect()
}

/// The appendix's phantoms (order 4): `q_{−1} = q_0 q_1⁻¹ q_0`, `q_{n+1} = q_n q_{n−1}⁻¹ q_n`.
pub fn with_cubic_phantoms(q: &[Quat]) -> Vec<Quat> {
    let q = align(q);
    let n = q.len() - 1;
    let mut ext = vec![q[0] * q[1].conj() * q[0]];
    ext.extend_from_slice(&q);
    ext.push(q[n] * q[n - 1].conj() * q[n]);
    ext
}

// ---------------------------------------------------------------------------------------------
// Finite differences.

/// Central difference with one Richardson step: `(4 D(h/2) − D(h))/3`, error O(h⁴).
pub fn fd<const N: usize>(f: impl Fn(f64) -> [f64; N], t: f64, h: f64) -> [f64; N] {
    let d = |h: f64| {
        let (a, b) = (f(t + h), f(t - h));
        let mut o = [0.0; N];
        for i in 0..N {
            o[i] = (a[i] - b[i]) / (2.0 * h);
        }
        o
    };
    let (d1, d2) = (d(h), d(h / 2.0));
    let mut o = [0.0; N];
    for i in 0..N {
        o[i] = (4.0 * d2[i] - d1[i]) / 3.0;
    }
    o
}

/// Second central difference with one Richardson step, error O(h⁴).
pub fn fd2<const N: usize>(f: impl Fn(f64) -> [f64; N], t: f64, h: f64) -> [f64; N] {
    let f0 = f(t);
    let d = |h: f64| {
        let (a, b) = (f(t + h), f(t - h));
        let mut o = [0.0; N];
        for i in 0..N {
            o[i] = (a[i] - 2.0 * f0[i] + b[i]) / (h * h);
        }
        o
    };
    let (d1, d2) = (d(h), d(h / 2.0));
    let mut o = [0.0; N];
    for i in 0..N {
        o[i] = (4.0 * d2[i] - d1[i]) / 3.0;
    }
    o
}

pub fn qa(q: Quat) -> [f64; 4] {
    [q.w, q.x, q.y, q.z]
}
pub fn aq(a: [f64; 4]) -> Quat {
    Quat::new(a[0], a[1], a[2], a[3])
}
pub fn va(v: Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}
pub fn av(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

// ---------------------------------------------------------------------------------------------
// Every curve type.

pub struct Case {
    pub name: String,
    pub curve: Box<dyn Curve + Send + Sync>,
    pub naive: Naive,
    /// Points where derivatives may jump (knots inside the domain), ends included.
    pub breaks: Vec<f64>,
}

fn opts(form: Form) -> CurveOptions {
    CurveOptions { form, ..Default::default() }
}

/// Every curve type in both frames (see [`all_cases_with`]).
pub fn all_cases() -> Vec<Case> {
    all_cases_with(Extrapolate::Error)
}

pub const FORMS: [Form; 2] = [Form::Local, Form::Global];

/// Non-uniform knot vectors for order `k` and `n + 1` controls: clamped, with a repeated interior
/// knot (multiplicity `k − 1`, only for k ≥ 3), and unclamped.
pub fn knot_vectors(k: usize, n: usize, rng: &mut Rng) -> Vec<(String, Vec<f64>)> {
    let m = n + k + 1;
    let mut out = Vec::new();
    // clamped: k equal knots at each end, random interior gaps
    let inner = m - 2 * k;
    let mut kn = vec![0.0; k];
    let mut t = 0.0;
    for _ in 0..inner {
        t += rng.range(0.3, 1.4);
        kn.push(t);
    }
    t += rng.range(0.3, 1.4);
    kn.extend(std::iter::repeat(t).take(k));
    out.push(("clamped".to_string(), kn.clone()));
    // repeated interior knot (multiplicity k−1) in a clamped vector
    if k >= 3 && inner >= k - 1 {
        let mut kr = kn.clone();
        let at = k + inner / 2 - (k - 1) / 2;
        for j in 1..(k - 1) {
            kr[at + j] = kr[at];
        }
        out.push((format!("repeated{}", k - 1), kr));
    }
    // unclamped non-uniform
    let mut ku = Vec::with_capacity(m);
    let mut t = -1.0;
    for _ in 0..m {
        ku.push(t);
        t += rng.range(0.25, 1.5);
    }
    out.push(("nonuniform".to_string(), ku));
    out
}

/// Every curve type in both frames (Bézier 1..6, Hermite, B-spline orders 2..6 on clamped /
/// repeated / non-uniform knots, uniform default orders 2..6, piecewise slerp), built with
/// `extrapolate`.
pub fn all_cases_with(extrapolate: Extrapolate) -> Vec<Case> {
    let opts = |form: Form| CurveOptions { form, extrapolate, ..Default::default() };
    let mut rng = Rng::new(7);
    let mut cases = Vec::new();
    for form in FORMS {
        for deg in 1..=6 {
            let rots = rng.chain(deg + 1, 1.2);
            let times = (0.5, 2.0);
            let curve = Bezier::new(&rots, times, opts(form)).unwrap();
            let basis = NaiveBasis::Bernstein { n: deg, t0: times.0, t1: times.1 };
            let naive = Naive::from_rotations(form, &rots, basis);
            cases.push(Case { name: format!("bezier{deg}/{form:?}"), curve: Box::new(curve), naive, breaks: vec![times.0, times.1] });
        }
        for (rev, speed, times) in [(0, 2.0, (0.0, 1.0)), (1, 10.0, (-1.0, 0.5)), (3, 50.0, (0.2, 1.1)), (0, 50.0, (0.0, 0.3))] {
            let (qa_, qb_) = (rng.unit_quat(), rng.unit_quat());
            let (wa, wb) = (rng.unit_vec3() * speed, rng.unit_vec3() * (0.5 * speed));
            let curve = Bezier::hermite(qa_, qb_, wa, wb, times, rev, opts(form)).unwrap();
            let naive = hermite_naive(qa_, qb_, wa, wb, times, rev, form);
            cases.push(Case {
                name: format!("hermite rev={rev} speed={speed}/{form:?}"),
                curve: Box::new(curve),
                naive,
                breaks: vec![times.0, times.1],
            });
        }
        for k in 2..=6 {
            let n = k + 4;
            for (kind, knots) in knot_vectors(k, n, &mut rng) {
                let rots = rng.chain(n + 1, 1.0);
                let curve = BSpline::new(k, &knots, &rots, opts(form)).unwrap();
                let basis = NaiveBasis::Knots { k, knots };
                let breaks = basis.breaks();
                let naive = Naive::from_rotations(form, &rots, basis);
                cases.push(Case { name: format!("bspline k={k} {kind}/{form:?}"), curve: Box::new(curve), naive, breaks });
            }
        }
        for k in 2..=6 {
            let n = 5;
            let rots = rng.chain(n + 1, 0.9);
            let (t0, dt) = (-0.4, 0.7);
            let curve = UniformBSpline::with_times(k, &rots, t0, dt, opts(form)).unwrap();
            // Order 4: the appendix's phantoms, written here. Other orders: the phantoms the
            // curve reports (their interpolation property is tested separately).
            let ext = if k == 4 { with_cubic_phantoms(&rots) } else { curve.control_rotations() };
            let knots = uniform_knots(k, ext.len(), t0, dt);
            let basis = NaiveBasis::Knots { k, knots };
            // for odd k the domain [t0, t0 + n dt] starts and ends mid-span
            let breaks = basis.breaks_in(t0, t0 + dt * n as f64);
            let naive = Naive::from_rotations(form, &ext, basis);
            cases.push(Case { name: format!("uniform k={k}/{form:?}"), curve: Box::new(curve), naive, breaks });
        }
        {
            let times = [0.0, 0.4, 1.5, 1.7, 3.0];
            let rots = rng.chain(times.len(), 1.3);
            let curve = BSpline::piecewise_slerp(&times, &rots, opts(form)).unwrap();
            let mut knots = vec![times[0]];
            knots.extend_from_slice(&times);
            knots.push(times[4]);
            let naive = Naive::from_rotations(form, &rots, NaiveBasis::Knots { k: 2, knots });
            cases.push(Case { name: format!("slerp/{form:?}"), curve: Box::new(curve), naive, breaks: times.to_vec() });
        }
    }
    cases
}

/// Sample times strictly inside every smooth piece, with an FD step that keeps `t ± h` inside it.
pub fn interior_samples(breaks: &[f64], per_piece: &[f64]) -> Vec<f64> {
    let mut ts = Vec::new();
    for w in breaks.windows(2) {
        if w[1] > w[0] {
            for &f in per_piece {
                ts.push(w[0] + f * (w[1] - w[0]));
            }
        }
    }
    ts
}

/// The shortest smooth piece.
pub fn min_piece(breaks: &[f64]) -> f64 {
    breaks.windows(2).map(|w| w[1] - w[0]).filter(|&d| d > 0.0).fold(f64::INFINITY, f64::min)
}

/// max |Ω| over a grid (a time scale for FD steps).
pub fn max_rate(c: &dyn Curve) -> f64 {
    let (a, b) = c.domain();
    (0..=64).map(|i| c.kinematics(a + (b - a) * i as f64 / 64.0, 1).unwrap().omega.norm()).fold(0.0, f64::max)
}

/// The engine's kinematics up to order 3 at `t` (inside the domain).
pub fn kin(c: &dyn Curve, t: f64) -> Kinematics {
    c.kinematics(t, 3).unwrap()
}

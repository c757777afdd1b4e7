//! Truncated Taylor series ("jets") for exact derivatives of the slerp-based baselines.
//!
//! A [`Jet`] holds the Taylor coefficients `c_0..c_3` of a function of time about a point,
//! `f(t_0 + h) = Σ c_k h^k + O(h⁴)`, so `f^{(k)}(t_0) = k!·c_k`. Sums, products, quotients,
//! `sqrt`, `sin`/`cos` and `atan2` propagate the coefficients by the usual recurrences
//! (forward-mode automatic differentiation of order 3). Quaternions of jets ([`QJet`]) give
//! `exp`, `log` and `slerp` with all three derivatives exact to rounding, which is how the
//! recursive-slerp baselines obtain their angular velocity, acceleration and jerk: no finite
//! differences anywhere.
//!
//! `exp` and `log` are written through the *even* functions `cos√x`, `sin√x/√x` and
//! `atan(√x)/√x` of the squared vector norm `x`, with power series below `x = 1e−4`, so jets stay
//! smooth through the zero rotation.

use crate::quat::{Quat, Vec3};
use core::ops::{Add, Mul, Neg, Sub};

/// Taylor coefficients `[c_0, c_1, c_2, c_3]` of a scalar function of time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Jet(pub [f64; 4]);

impl Jet {
    /// The constant `v`.
    pub const fn cst(v: f64) -> Jet {
        Jet([v, 0.0, 0.0, 0.0])
    }

    /// The affine function `v + slope·h`.
    pub const fn affine(v: f64, slope: f64) -> Jet {
        Jet([v, slope, 0.0, 0.0])
    }

    pub fn value(self) -> f64 {
        self.0[0]
    }

    pub fn scale(self, s: f64) -> Jet {
        let a = self.0;
        Jet([a[0] * s, a[1] * s, a[2] * s, a[3] * s])
    }

    /// The time derivative as a jet (its last coefficient is unknown and set to 0).
    pub fn deriv(self) -> Jet {
        let a = self.0;
        Jet([a[1], 2.0 * a[2], 3.0 * a[3], 0.0])
    }

    /// `1/f`: `r_0 = 1/a_0`, `r_k = −(Σ_{j=1..k} a_j r_{k−j}) / a_0`.
    pub fn recip(self) -> Jet {
        let a = self.0;
        let mut r = [0.0; 4];
        r[0] = 1.0 / a[0];
        for k in 1..4 {
            let s: f64 = (1..=k).map(|j| a[j] * r[k - j]).sum();
            r[k] = -s * r[0];
        }
        Jet(r)
    }

    /// `√f`: `s_0 = √a_0`, `s_k = (a_k − Σ_{j=1..k−1} s_j s_{k−j}) / (2 s_0)`.
    pub fn sqrt(self) -> Jet {
        let a = self.0;
        let mut s = [0.0; 4];
        s[0] = a[0].sqrt();
        for k in 1..4 {
            let c: f64 = (1..k).map(|j| s[j] * s[k - j]).sum();
            s[k] = (a[k] - c) / (2.0 * s[0]);
        }
        Jet(s)
    }

    /// `(sin f, cos f)`: `k s_k = Σ_{j=1..k} j a_j c_{k−j}`, `k c_k = −Σ_{j=1..k} j a_j s_{k−j}`.
    pub fn sin_cos(self) -> (Jet, Jet) {
        let a = self.0;
        let (mut s, mut c) = ([0.0; 4], [0.0; 4]);
        (s[0], c[0]) = a[0].sin_cos();
        for k in 1..4 {
            let (mut ss, mut cc) = (0.0, 0.0);
            for j in 1..=k {
                ss += j as f64 * a[j] * c[k - j];
                cc -= j as f64 * a[j] * s[k - j];
            }
            s[k] = ss / k as f64;
            c[k] = cc / k as f64;
        }
        (Jet(s), Jet(c))
    }

    /// `atan2(y, x)`, from `θ' = (x y' − y x') / (x² + y²)` integrated term by term.
    pub fn atan2(y: Jet, x: Jet) -> Jet {
        let d = (x * y.deriv() - y * x.deriv()) * (x * x + y * y).recip();
        let mut t = [0.0; 4];
        t[0] = y.0[0].atan2(x.0[0]);
        for k in 1..4 {
            t[k] = d.0[k - 1] / k as f64;
        }
        Jet(t)
    }

    /// `Σ_k coef[k] f^k` by Horner's rule.
    fn series(self, coef: &[f64]) -> Jet {
        let mut r = Jet::cst(*coef.last().unwrap());
        for &c in coef.iter().rev().skip(1) {
            r = r * self + Jet::cst(c);
        }
        r
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        let (a, b) = (self.0, o.0);
        Jet([a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]])
    }
}

impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        self + (-o)
    }
}

impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        self.scale(-1.0)
    }
}

impl Mul for Jet {
    type Output = Jet;
    /// Cauchy product truncated after `c_3`.
    fn mul(self, o: Jet) -> Jet {
        let (a, b) = (self.0, o.0);
        Jet([
            a[0] * b[0],
            a[0] * b[1] + a[1] * b[0],
            a[0] * b[2] + a[1] * b[1] + a[2] * b[0],
            a[0] * b[3] + a[1] * b[2] + a[2] * b[1] + a[3] * b[0],
        ])
    }
}

/// Below this squared norm, `exp` and `log` use power series.
const SERIES_BELOW: f64 = 1e-4;

/// A quaternion whose components are jets (Hamilton product).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct QJet {
    pub w: Jet,
    pub v: [Jet; 3],
}

impl QJet {
    /// The constant quaternion `q`.
    pub fn cst(q: Quat) -> QJet {
        QJet { w: Jet::cst(q.w), v: [Jet::cst(q.x), Jet::cst(q.y), Jet::cst(q.z)] }
    }

    pub fn conj(self) -> QJet {
        QJet { w: self.w, v: [-self.v[0], -self.v[1], -self.v[2]] }
    }

    fn vnorm2(&self) -> Jet {
        self.v[0] * self.v[0] + self.v[1] * self.v[1] + self.v[2] * self.v[2]
    }

    /// `exp(v) = (cos|v|, v·sin|v|/|v|)` for a pure-quaternion jet `v` (S³ units).
    pub fn exp(v: [Jet; 3]) -> QJet {
        let x = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        let (c, f) = if x.value() < SERIES_BELOW {
            // cos√x = Σ (−x)^k/(2k)!, sin√x/√x = Σ (−x)^k/(2k+1)!
            (
                x.series(&[1.0, -1.0 / 2.0, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0, -1.0 / 3628800.0]),
                x.series(&[1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0, -1.0 / 39916800.0]),
            )
        } else {
            let th = x.sqrt();
            let (s, c) = th.sin_cos();
            (c, s * th.recip())
        };
        QJet { w: c, v: [v[0] * f, v[1] * f, v[2] * f] }
    }

    /// `log(q) = v̂·atan2(|v|, w)` (S³ units, norm ≤ π) of a non-zero quaternion jet.
    pub fn log(self) -> [Jet; 3] {
        let s2 = self.vnorm2();
        let f = if self.w.value() > 0.0 && s2.value() < SERIES_BELOW * self.w.value() * self.w.value() {
            // atan2(s, w)/s = atan(r)/(r w), r = s/w: Σ (−r²)^k/(2k+1), divided by w.
            let wi = self.w.recip();
            let r2 = s2 * wi * wi;
            r2.series(&[1.0, -1.0 / 3.0, 1.0 / 5.0, -1.0 / 7.0, 1.0 / 9.0, -1.0 / 11.0]) * wi
        } else {
            let s = s2.sqrt();
            Jet::atan2(s, self.w) * s.recip()
        };
        [self.v[0] * f, self.v[1] * f, self.v[2] * f]
    }

    /// `slerp(a, b, u) = a·exp(u·log(a⁻¹ b))` (the plain S³ geodesic; `a` unit).
    pub fn slerp(a: QJet, b: QJet, u: Jet) -> QJet {
        let l = (a.conj() * b).log();
        a * QJet::exp([l[0] * u, l[1] * u, l[2] * u])
    }

    /// Orientation and physical body derivatives: `ω = q⁻¹ q'` as a jet, `Ω = 2ω_0`,
    /// `Ω̇ = 2ω_1`, `Ω̈ = 4ω_2` (Taylor coefficients), and `q` normalised.
    pub fn kinematics(self) -> crate::curve::Kinematics {
        let n2 = self.w * self.w + self.vnorm2();
        let ni = n2.recip();
        let c = self.conj();
        let inv = QJet { w: c.w * ni, v: [c.v[0] * ni, c.v[1] * ni, c.v[2] * ni] };
        let qd = QJet { w: self.w.deriv(), v: [self.v[0].deriv(), self.v[1].deriv(), self.v[2].deriv()] };
        let om = inv * qd;
        let comp = |k: usize, s: f64| Vec3::new(om.v[0].0[k] * s, om.v[1].0[k] * s, om.v[2].0[k] * s);
        let q = Quat::new(self.w.value(), self.v[0].value(), self.v[1].value(), self.v[2].value());
        let q = q.try_normalize().unwrap_or(q);
        crate::curve::Kinematics { q, omega: comp(0, 2.0), alpha: comp(1, 2.0), jerk: comp(2, 4.0) }
    }
}

impl Mul for QJet {
    type Output = QJet;
    fn mul(self, o: QJet) -> QJet {
        let (a, b) = (self, o);
        let [ax, ay, az] = a.v;
        let [bx, by, bz] = b.v;
        QJet {
            w: a.w * b.w - ax * bx - ay * by - az * bz,
            v: [
                a.w * bx + ax * b.w + ay * bz - az * by,
                a.w * by - ax * bz + ay * b.w + az * bx,
                a.w * bz + ax * by - ay * bx + az * b.w,
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Taylor coefficients of f at t by central differences of high order (test reference).
    fn fd_coeffs(f: impl Fn(f64) -> f64, t: f64) -> [f64; 4] {
        let h = 1e-3;
        let d1 = (f(t + h) - f(t - h)) / (2.0 * h);
        let d2 = (f(t + h) - 2.0 * f(t) + f(t - h)) / (h * h);
        let d3 = (f(t + 2.0 * h) - 2.0 * f(t + h) + 2.0 * f(t - h) - f(t - 2.0 * h)) / (2.0 * h * h * h);
        [f(t), d1, d2 / 2.0, d3 / 6.0]
    }

    #[test]
    fn scalar_rules_match_finite_differences() {
        let t = 0.37;
        let x = Jet::affine(t, 1.0);
        let g = |v: f64| (v * v + 0.5).sqrt().atan2(1.0 + v.cos()) / (2.0 + v.sin());
        let (s, c) = x.sin_cos();
        let jet = Jet::atan2((x * x + Jet::cst(0.5)).sqrt(), Jet::cst(1.0) + c) * (Jet::cst(2.0) + s).recip();
        let fd = fd_coeffs(g, t);
        for k in 0..4 {
            assert!((jet.0[k] - fd[k]).abs() < 1e-5, "k={k}: {} vs {}", jet.0[k], fd[k]);
        }
    }

    #[test]
    fn exp_log_jets_are_smooth_through_zero_and_match_quat() {
        // v(t) = (t, 2t², −t) passes through 0 at t = 0: both branches must agree nearby.
        for &t in &[0.0, 1e-5, 3e-3, 0.2, 0.9] {
            let x = Jet::affine(t, 1.0);
            let v = [x, (x * x).scale(2.0), -x];
            let e = QJet::exp(v);
            let q = Quat::exp(Vec3::new(t, 2.0 * t * t, -t));
            assert!((e.w.value() - q.w).abs() < 1e-15 && (e.v[1].value() - q.y).abs() < 1e-15);
            let l = e.log();
            for k in 0..4 {
                // log(exp(v)) = v coefficient by coefficient (|v| < π)
                assert!((l[0].0[k] - v[0].0[k]).abs() < 1e-12, "t={t} k={k}");
                assert!((l[1].0[k] - v[1].0[k]).abs() < 1e-12, "t={t} k={k}");
            }
            let fd = fd_coeffs(|s| Quat::exp(Vec3::new(s, 2.0 * s * s, -s)).y, t);
            for k in 0..4 {
                assert!((e.v[1].0[k] - fd[k]).abs() < 1e-4 * (1.0 + fd[k].abs()), "t={t} k={k}: {} vs {}", e.v[1].0[k], fd[k]);
            }
        }
    }
}

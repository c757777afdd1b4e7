//! Phantom end controls: extra control points before the first and after the last one that
//! continue the end steps, on S³ (rotations) and in R³ (points) alike.
//!
//! With the step `v = step(p_0, p_1)` (`log(q_0⁻¹ q_1)` on S³, `p_1 − p_0` in R³) the phantoms
//! `p_{−r} = p_0 · exp(−r v)` (`p_0 − r v`), and likewise `p_{n+r} = p_n · exp(r v')` at the
//! other end. One phantom with the end step itself is the reflection
//! `q_{−1} = q_0 q_1⁻¹ q_0`, `p_{−1} = 2p_0 − p_1` ([`reflected_ends`]: the uniform cubic's
//! appendix phantoms, Schlag's, squad's and Shoemake's); [`uniform_phantoms`] chooses `v`, `v'`
//! for a uniform B-spline of any order so that the curve starts at `p_0` and ends at `p_n`.

use super::{with_scratch, ActiveSpan, CumulativeBasis, UniformBasis};
use crate::error::{Error, Result};
use crate::quat::{Quat, Vec3};

/// A point type with steps between points: S³ ([`Quat`], steps `log(a⁻¹b)` in S³ units, moves
/// `a·exp(v)`) or R³ ([`Vec3`], steps `b − a`, moves `a + v`).
pub(crate) trait EndPoint: Copy {
    /// The neutral point (identity rotation, origin).
    const ORIGIN: Self;
    /// What the points are called in errors.
    const WHAT: &'static str;
    /// The argument that holds the points (named in errors).
    const ARG: &'static str;
    /// The step from `a` to `b`.
    fn step(a: Self, b: Self) -> Vec3;
    /// `self` moved by the step `v`.
    fn advance(self, v: Vec3) -> Self;
}

impl EndPoint for Quat {
    const ORIGIN: Self = Quat::IDENTITY;
    const WHAT: &'static str = "phantom end rotations";
    const ARG: &'static str = "rotations";
    #[inline]
    fn step(a: Self, b: Self) -> Vec3 {
        (a.conj() * b).log()
    }
    #[inline]
    fn advance(self, v: Vec3) -> Self {
        self * Quat::exp(v)
    }
}

impl EndPoint for Vec3 {
    const ORIGIN: Self = Vec3::ZERO;
    const WHAT: &'static str = "phantom end points";
    const ARG: &'static str = "positions";
    #[inline]
    fn step(a: Self, b: Self) -> Vec3 {
        b - a
    }
    #[inline]
    fn advance(self, v: Vec3) -> Self {
        self + v
    }
}

/// `m` phantoms at each end of `points` (`p_0 .. p_n`, `n ≥ 1`) continuing the steps `v` (left)
/// and `vr` (right): `p_{−m} .. p_{−1}, p_0 .. p_n, p_{n+1} .. p_{n+m}` with
/// `p_{−r} = p_0 · exp(−r v)`, `p_{n+r} = p_n · exp(r vr)`.
pub(crate) fn extend_ends<P: EndPoint>(points: &[P], m: usize, v: Vec3, vr: Vec3) -> Vec<P> {
    let n = points.len() - 1;
    let mut ext = Vec::with_capacity(n + 1 + 2 * m);
    ext.extend((0..m).map(|j| points[0].advance(v * -((m - j) as f64))));
    ext.extend_from_slice(points);
    ext.extend((1..=m).map(|r| points[n].advance(vr * r as f64)));
    ext
}

/// One reflected phantom at each end: `p_{−1} = p_0 (p_0⁻¹ p_1)⁻¹ = p_0 p_1⁻¹ p_0` and
/// `p_{n+1} = p_n p_{n−1}⁻¹ p_n` (`2p_0 − p_1`, `2p_n − p_{n−1}` in R³); `points.len() ≥ 2`.
pub(crate) fn reflected_ends<P: EndPoint>(points: &[P]) -> Vec<P> {
    let n = points.len() - 1;
    extend_ends(points, 1, P::step(points[0], points[1]), P::step(points[n - 1], points[n]))
}

/// `points` extended by the `m = ⌊(k−1)/2⌋` phantoms at each end that make the uniform B-spline
/// over `basis` start exactly at `p_0` and end exactly at `p_n` (the curve's control points).
///
/// The phantoms continue one step each way ([`extend_ends`]); `v` solves
/// `exp((P − S) v) = R` at the domain start (`R` the product of the real active factors there,
/// `S` the sum of the phantom factors' `B̃`, `P` the phantom steps folded into the prefix), `v'`
/// likewise at the end, by fixed-point iteration (in R³ the first pass is exact unless the ends
/// share factors). For `k = 4`, `v = step(p_0, p_1)`: the [`reflected_ends`]; for `k = 2` there
/// are none. [`Error::NoConvergence`] if the iteration does not settle in 100 passes.
pub(crate) fn uniform_phantoms<P: EndPoint>(basis: &UniformBasis, points: &[P]) -> Result<Vec<P>> {
    let m = basis.phantoms();
    let n = points.len() - 1;
    let (mut v, mut vr) = (P::step(points[0], points[1]), P::step(points[n - 1], points[n]));
    if m == 0 {
        return Ok(points.to_vec());
    }
    // An end step that overflows (positions near ±1e308) cannot be represented.
    for (v, i) in [(v, 1), (vr, n)] {
        if !v.is_finite() {
            return Err(Error::InvalidValue { arg: P::ARG, index: Some(i), reason: "difference to the previous point overflows (not representable)" });
        }
    }
    let (a, b) = basis.domain();
    let mut change = f64::NAN;
    with_scratch(basis.max_active(), |buf| {
        for iter in 0..100 {
            let ext = extend_ends(points, m, v, vr);
            let omega = |j: usize| P::step(ext[j - 1], ext[j]);
            // Left end: factors j ≤ m are phantoms (ω_j = v).
            let ActiveSpan { first, count } = basis.eval(basis.locate(a, 0), a, 0, buf);
            let (mut s, mut r) = (0.0, P::ORIGIN);
            for (jj, bv) in buf[..count].iter().enumerate() {
                let j = first + jj;
                if j <= m {
                    s += bv[0];
                } else {
                    r = r.advance(omega(j) * bv[0]);
                }
            }
            let p = (m + 1 - first) as f64;
            let v_new = P::step(P::ORIGIN, r) / (p - s);
            // Right end: factors j > m + n are phantoms (ω_j = v').
            let ActiveSpan { first, count } = basis.eval(basis.locate(b, 0), b, 0, buf);
            let (mut s, mut pr) = (0.0, ext[first - 1]);
            for (jj, bv) in buf[..count].iter().enumerate() {
                let j = first + jj;
                if j > m + n {
                    s += bv[0];
                } else {
                    pr = pr.advance(omega(j) * bv[0]);
                }
            }
            let vr_new = P::step(pr, points[n]) / s;
            change = (v_new - v).norm() + (vr_new - vr).norm();
            v = v_new;
            vr = vr_new;
            if change <= 1e-14 * (1.0 + v.norm() + vr.norm()) && iter > 0 {
                return Ok(extend_ends(points, m, v, vr));
            }
            if !v.is_finite() || !vr.is_finite() {
                // The end steps are too large for phantoms of this order to exist.
                return Err(Error::InvalidValue {
                    arg: P::ARG,
                    index: None,
                    reason: "no phantom ends make the uniform B-spline start at the first and end at the last of these (end steps too large for this order)",
                });
            }
        }
        Err(Error::NoConvergence { what: P::WHAT, iterations: 100, residual: change })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reflection in both spaces, and the uniform phantoms of order 4 are the reflection.
    #[test]
    fn reflection_and_the_cubic_phantoms() {
        let q: Vec<Quat> = (0..5).map(|i| Quat::from_rotation_vector(Vec3::new(0.3 * i as f64, 0.2, -0.1 * (i * i) as f64))).collect();
        let p: Vec<Vec3> = (0..5).map(|i| Vec3::new(i as f64, (i * i) as f64, 0.5)).collect();
        let (eq, ep) = (reflected_ends(&q), reflected_ends(&p));
        assert!((eq[0] - q[0] * q[1].conj() * q[0]).norm() < 1e-15 && (eq[6] - q[4] * q[3].conj() * q[4]).norm() < 1e-15);
        assert!((ep[0] - (p[0] * 2.0 - p[1])).norm() < 1e-15 && (ep[6] - (p[4] * 2.0 - p[3])).norm() < 1e-15);
        let basis = UniformBasis::new(4, 5, 0.0, 1.0).unwrap();
        for (x, y) in uniform_phantoms(&basis, &q).unwrap().iter().zip(&eq) {
            assert!((*x - *y).norm() < 1e-14);
        }
        for (x, y) in uniform_phantoms(&basis, &p).unwrap().iter().zip(&ep) {
            assert!((*x - *y).norm() < 1e-13);
        }
    }
}

//! Hermite quaternion curves (paper §5.2, with the pseudo-code's errata fixed).

use crate::basis::BernsteinBasis;
use crate::bezier::Bezier;
use crate::curve::{normalize_rotations, CumulativeCurve, CurveOptions, Frame};
use crate::error::{Error, Result};
use crate::quat::{Quat, Vec3};
use core::f64::consts::PI;

/// A Hermite curve is a cubic [`Bezier`] whose control rotations come from end rates.
pub type Hermite = Bezier;

impl CumulativeCurve<BernsteinBasis> {
    /// The cubic Hermite quaternion curve from `q_a` at `t0` to `q_b` at `t1` with physical body
    /// angular velocities `omega_a`, `omega_b` (rad/s) at the ends and `revolutions` extra whole
    /// physical turns.
    ///
    /// With `h = t1 − t0` and S³ rates per unit parameter `w_a = Ω_a h/2`, `w_b = Ω_b h/2`:
    /// `ω_1 = w_a/3`, `ω_3 = w_b/3`, `ω_2 = log(exp(ω_1)⁻¹ q_a⁻¹ q_b exp(ω_3)⁻¹)` (taken the short
    /// way unless `opts.keep_signs`), then `ω_2 ← ω_2 + ω̂_2 · nπ` for `n = revolutions` (odd `n`
    /// ends at `−q_b`, the same rotation). If `ω_2 = 0` and `n ≠ 0` the turns are about
    /// `ω_1 + ω_3`, or about x if that is zero too. In [`Frame::Global`] the same body rates are
    /// honoured (they are turned into world rates `R(q)Ω` first).
    ///
    /// ```
    /// use quatcurve::{Hermite, Curve, Quat, Vec3};
    /// let qa = Quat::IDENTITY;
    /// let qb = Quat::from_rotation_vector(Vec3::new(0.0, 1.0, 0.0));
    /// let wa = Vec3::new(0.0, 0.0, 20.0);
    /// let wb = Vec3::new(5.0, 0.0, 0.0);
    /// let c = Hermite::hermite(qa, qb, wa, wb, (0.0, 1.0), 2, Default::default()).unwrap();
    /// let k0 = c.kinematics(0.0, 1).unwrap();
    /// let k1 = c.kinematics(1.0, 1).unwrap();
    /// assert!((k0.omega - wa).norm() < 1e-12 && (k1.omega - wb).norm() < 1e-12);
    /// assert!(k1.q.dot(qb).abs() > 1.0 - 1e-12);
    /// ```
    pub fn hermite(
        q_a: Quat,
        q_b: Quat,
        omega_a: Vec3,
        omega_b: Vec3,
        times: (f64, f64),
        revolutions: i32,
        opts: CurveOptions,
    ) -> Result<Self> {
        let basis = BernsteinBasis::new(3, times.0, times.1)?;
        let q_a = normalize_rotations("q_a", &[q_a], true)?[0];
        let q_b = normalize_rotations("q_b", &[q_b], true)?[0];
        if !omega_a.is_finite() {
            return Err(Error::NonFinite { arg: "omega_a", index: 0 });
        }
        if !omega_b.is_finite() {
            return Err(Error::NonFinite { arg: "omega_b", index: 0 });
        }
        let h = times.1 - times.0;
        let (wa, wb) = match opts.frame {
            Frame::Local => (omega_a, omega_b),
            Frame::Global => (q_a.rotate(omega_a), q_b.rotate(omega_b)),
        };
        let w1 = wa * (h / 6.0);
        let w3 = wb * (h / 6.0);
        let (e1i, e3i) = (Quat::exp(-w1), Quat::exp(-w3));
        let mut mid = match opts.frame {
            Frame::Local => e1i * q_a.conj() * q_b * e3i,
            Frame::Global => e3i * q_b * q_a.conj() * e1i,
        };
        if !opts.keep_signs && mid.w < 0.0 {
            mid = -mid;
        }
        let mut w2 = mid.log();
        if revolutions != 0 {
            let th = w2.norm();
            let axis = if th > 0.0 {
                w2 / th
            } else {
                let s = w1 + w3;
                if s.norm() > 0.0 { s.normalized_or_zero() } else { Vec3::new(1.0, 0.0, 0.0) }
            };
            w2 += axis * (revolutions as f64 * PI);
        }
        CumulativeCurve::from_increments(basis, q_a, &[w1, w2, w3], opts)
    }
}

//! Bézier quaternion curves of any degree (paper eq. 10).

use crate::basis::BernsteinBasis;
use crate::curve::{CumulativeCurve, CurveOptions};
use crate::error::{Error, Result};
use crate::quat::Quat;

/// `q(t) = q_0 Π_{i=1..n} exp(ω_i β̃_{i,n}(u))`, `u = (t − t0)/(t1 − t0)`, `ω_i = log(q_{i−1}⁻¹ q_i)`.
pub type Bezier = CumulativeCurve<BernsteinBasis>;

impl CumulativeCurve<BernsteinBasis> {
    /// The Bézier quaternion curve of degree `n = rotations.len() − 1 ≥ 1` over `times = (t0, t1)`.
    /// Starts at `q_0` and ends at `q_n`.
    ///
    /// ```
    /// use quatcurve::{Bezier, Curve, Quat, Vec3};
    /// let q: Vec<Quat> = [0.0, 0.4, 0.9, 1.2]
    ///     .iter().map(|&a| Quat::from_rotation_vector(Vec3::new(0.0, 0.0, a))).collect();
    /// let c = Bezier::new(&q, (0.0, 2.0), Default::default()).unwrap();
    /// assert!((c.eval(2.0).unwrap().dot(q[3]) - 1.0).abs() < 1e-14);
    /// // About one axis the curve is exp of the scalar Bézier: the angle at t=1 is
    /// // (0 + 3·0.4 + 3·0.9 + 1.2)/8 = 0.6375 rad.
    /// let r = c.eval(1.0).unwrap().to_rotation_vector();
    /// assert!((r.z - 0.6375).abs() < 1e-14);
    /// ```
    pub fn new(rotations: &[Quat], times: (f64, f64), opts: CurveOptions) -> Result<Self> {
        if rotations.len() < 2 {
            return Err(Error::TooFew { arg: "rotations", got: rotations.len(), need: 2 });
        }
        let basis = BernsteinBasis::new(rotations.len() - 1, times.0, times.1)?;
        CumulativeCurve::from_rotations(basis, rotations, opts)
    }
}

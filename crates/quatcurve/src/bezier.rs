//! Bézier quaternion curves of any degree (paper eq. 10), and the cubic Hermite segment (paper
//! §5.2, errata fixed), which is a cubic cumulative Bézier whose control rotations come from end
//! rotations and end angular velocities: [`Bezier::hermite`] returns a [`Bezier`].

use crate::basis::BernsteinBasis;
use crate::curve::{normalize_rotations, to_stored_form, CumulativeCurve, CurveOptions, Form};
use crate::error::{check_rate, Error, Result};
use crate::quat::{Quat, Vec3};
use core::f64::consts::PI;

/// `q(t) = q_0 Π_{i=1..n} exp(ω_i β̃_{i,n}(u))`, `u = (t − t0)/(t1 − t0)`, `ω_i = log(q_{i−1}⁻¹ q_i)`.
/// Built from control rotations ([`Bezier::new`]) or, for the cubic Hermite segment, from end
/// rotations and end rates ([`Bezier::hermite`]).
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

    /// The cubic Hermite quaternion curve from `q_a` at `t0` to `q_b` at `t1` with physical body
    /// angular velocities `omega_a`, `omega_b` (rad/s) at the ends and `revolutions` extra whole
    /// physical turns.
    ///
    /// With `h = t1 − t0` and S³ rates per unit parameter `w_a = Ω_a h/2`, `w_b = Ω_b h/2`:
    /// `ω_1 = w_a/3`, `ω_3 = w_b/3`, `ω_2 = log(exp(ω_1)⁻¹ q_a⁻¹ q_b exp(ω_3)⁻¹)` (taken the short
    /// way unless `opts.keep_signs`), then `ω_2 ← ω_2 + ω̂_2 · nπ` for `n = revolutions` (odd `n`
    /// ends at `−q_b`, the same rotation). If `ω_2 = 0` and `n ≠ 0` the turns are about
    /// `ω_1 + ω_3`, or about x if that is zero too. In [`Form::Global`] the same body rates are
    /// honoured: the curve is the inverse of the local one through `q⁻¹` with body rates `−R(q)Ω`.
    ///
    /// ```
    /// use quatcurve::{Bezier, Curve, Quat, Vec3};
    /// let qa = Quat::IDENTITY;
    /// let qb = Quat::from_rotation_vector(Vec3::new(0.0, 1.0, 0.0));
    /// let wa = Vec3::new(0.0, 0.0, 20.0);
    /// let wb = Vec3::new(5.0, 0.0, 0.0);
    /// let c = Bezier::hermite(qa, qb, wa, wb, (0.0, 1.0), 2, Default::default()).unwrap();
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
        // Finite, and the turn |Ω|·h/2 representable (error::check_rate).
        check_rate("omega_a", 0, omega_a, times.1 - times.0)?;
        check_rate("omega_b", 0, omega_b, times.1 - times.0)?;
        // Global: the curve is the inverse of the local curve through q⁻¹ with body rates −R(q)Ω,
        // whose local form is what is stored.
        let (mut keys, mut rates) = ([q_a, q_b], [omega_a, omega_b]);
        to_stored_form(opts.form, &mut keys, &mut rates);
        let ([qa, qb], [wa, wb]) = (keys, rates);
        let [w1, mut w2, w3] = hermite_increments(qa, qb, wa, wb, times.1 - times.0, opts.keep_signs);
        if revolutions != 0 {
            let th = w2.norm();
            let axis = if th > 0.0 {
                w2 / th
            } else {
                let s = w1 + w3;
                // x, in the stored (for the global frame: inverse) curve's sense
                let x = if opts.form == Form::Global { -1.0 } else { 1.0 };
                if s.norm() > 0.0 { s.normalized_or_zero() } else { Vec3::new(x, 0.0, 0.0) }
            };
            w2 += axis * (revolutions as f64 * PI);
        }
        let [c1, c2, c3] = hermite_controls(qa, [w1, w2, w3]);
        let controls = vec![qa, c1, c2, c3];
        Ok(CumulativeCurve::from_local_form(basis, controls, [w1, w2, w3].into_iter(), opts.form, opts.extrapolate))
    }
}


/// The increments (S³ units) of the local-frame cubic Hermite segment from `q_a` to `q_b` over a
/// span of length `h` (s) with physical body angular velocities `w_a`, `w_b` (rad/s) at its ends:
/// `ω_1 = w_a h/6`, `ω_3 = w_b h/6`, `ω_2 = log(exp(−ω_1) q_a⁻¹ q_b exp(−ω_3))`, taken the short
/// way unless `keep_signs`.
pub(crate) fn hermite_increments(q_a: Quat, q_b: Quat, w_a: Vec3, w_b: Vec3, h: f64, keep_signs: bool) -> [Vec3; 3] {
    let (w1, w3) = (w_a * (h / 6.0), w_b * (h / 6.0));
    let mut mid = Quat::exp(-w1) * q_a.conj() * q_b * Quat::exp(-w3);
    if !keep_signs && mid.w < 0.0 {
        mid = -mid;
    }
    [w1, mid.log(), w3]
}

/// The control rotations after `q_a` of a segment with increments `ws` (local form):
/// `c_1 = q_a exp(ω_1)`, `c_2 = c_1 exp(ω_2)`, `c_3 = c_2 exp(ω_3)`.
pub(crate) fn hermite_controls(q_a: Quat, ws: [Vec3; 3]) -> [Quat; 3] {
    let c1 = q_a * Quat::exp(ws[0]);
    let c2 = c1 * Quat::exp(ws[1]);
    [c1, c2, c2 * Quat::exp(ws[2])]
}

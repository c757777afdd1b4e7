//! Piecewise cubic Hermite quaternion splines through keyframes (C¹).

use crate::basis::PiecewiseHermiteBasis;
use crate::curve::{normalize_rotations, to_stored_form, CumulativeCurve, CurveOptions};
use crate::error::{check_rate, Error, Result};
use crate::bezier::{hermite_controls, hermite_increments};
use crate::position::three_point_rates;
use crate::quat::{Quat, Vec3};

/// A C¹ quaternion curve through keyframes with given (or estimated) body angular velocities:
/// on each keyframe interval the cumulative cubic Hermite curve of paper §5.2 (see
/// [`crate::Bezier::hermite`]), all over one [`PiecewiseHermiteBasis`] and the one engine.
pub type HermiteSpline = CumulativeCurve<PiecewiseHermiteBasis>;

/// Catmull-Rom-like estimate of the body angular velocity at every keyframe (physical, rad/s):
/// with chord rates `v_i = Log(q_{i−1}⁻¹ q_i)/h_{i−1}` (`h_{i−1} = t_i − t_{i−1}`, `Log` the
/// physical rotation vector, short way), interior keyframes get the three-point weighted average
/// `Ω_i = (h_i v_i + h_{i−1} v_{i+1}) / (h_{i−1} + h_i)` (exact for a quadratic angle about a fixed
/// axis), the ends their chord rate `Ω_0 = v_1`, `Ω_m = v_m`. Two keyframes thus give the slerp;
/// fewer than two give zeros.
pub fn catmull_rom_velocities(times: &[f64], rotations: &[Quat]) -> Vec<Vec3> {
    three_point_rates(times, rotations, |a, b| (a.conj() * *b).log() * 2.0)
}

impl CumulativeCurve<PiecewiseHermiteBasis> {
    /// The Hermite spline through `rotations[i]` at `times[i]` (strictly increasing, at least 2)
    /// with body angular velocity `angular_velocities[i]` (physical, rad/s) at every keyframe, or
    /// the [`catmull_rom_velocities`] estimate when `None`.
    ///
    /// On `[t_i, t_{i+1}]`, `h = t_{i+1} − t_i`: `ω_1 = Ω_i h/6`, `ω_3 = Ω_{i+1} h/6`,
    /// `ω_2 = log(exp(ω_1)⁻¹ q_i⁻¹ q_{i+1} exp(ω_3)⁻¹)` (S³ units, short way unless
    /// `opts.keep_signs`). The curve passes through every keyframe with the given body rate on
    /// both sides (C¹). With [`Form::Global`](crate::Form::Global) the product is mirrored (built as the inverse of the
    /// local spline of the inverse keyframes); rates are body rates either way.
    ///
    /// ```
    /// use quatcurve::{Curve, HermiteSpline, Quat, Vec3};
    /// let times = [0.0, 1.0, 2.5];
    /// let keys = [Quat::IDENTITY, Quat::from_rotation_vector(Vec3::new(0.0, 0.0, 1.0)),
    ///     Quat::from_rotation_vector(Vec3::new(1.0, 0.0, 1.0))];
    /// let w = [Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.5, 0.0, 0.5), Vec3::ZERO];
    /// let c = HermiteSpline::new(&times, &keys, Some(&w), Default::default()).unwrap();
    /// let k = c.kinematics(1.0, 1).unwrap();
    /// assert!(k.q.dot(keys[1]).abs() > 1.0 - 1e-14 && (k.omega - w[1]).norm() < 1e-12);
    /// ```
    pub fn new(
        times: &[f64],
        rotations: &[Quat],
        angular_velocities: Option<&[Vec3]>,
        opts: CurveOptions,
    ) -> Result<Self> {
        let basis = PiecewiseHermiteBasis::new(times)?;
        if rotations.len() != times.len() {
            return Err(Error::WrongCount { arg: "rotations", got: rotations.len(), expected: times.len() });
        }
        let mut keys = normalize_rotations("rotations", rotations, opts.keep_signs)?;
        let mut rates = match angular_velocities {
            Some(w) => {
                if w.len() != times.len() {
                    return Err(Error::WrongCount { arg: "angular_velocities", got: w.len(), expected: times.len() });
                }
                w.to_vec()
            }
            None => Vec::new(),
        };
        to_stored_form(opts.form, &mut keys, &mut rates);
        if angular_velocities.is_none() {
            rates = catmull_rom_velocities(times, &keys);
        }
        // Finite, and each rate's turn over its longer neighbouring span representable (the
        // estimated ones too: a short span beside a huge one gives a rate that is not).
        let arg = if angular_velocities.is_some() { "angular_velocities" } else { "times" };
        let h = |j: usize| times.get(j + 1).zip(times.get(j)).map_or(0.0, |(b, a)| b - a);
        for (i, v) in rates.iter().enumerate() {
            check_rate(arg, i, *v, h(i).max(if i > 0 { h(i - 1) } else { 0.0 }))?;
        }
        let m = times.len() - 1;
        let mut controls = Vec::with_capacity(3 * m + 1);
        let mut omegas = Vec::with_capacity(3 * m);
        controls.push(keys[0]);
        for i in 0..m {
            let qb = keys[i + 1];
            let h = times[i + 1] - times[i];
            let ws = hermite_increments(keys[i], qb, rates[i], rates[i + 1], h, opts.keep_signs);
            // Controls exact at keyframes (sign carried along so the product stays continuous).
            let [c1, c2, end] = hermite_controls(controls[3 * i], ws);
            let c3 = if end.dot(qb) < 0.0 { -qb } else { qb };
            controls.extend([c1, c2, c3]);
            omegas.extend(ws);
        }
        // (for the global frame: the local form of the inverse curve, which is how it is stored)
        Ok(CumulativeCurve::from_local_form(basis, controls, omegas.into_iter(), opts.form, opts.extrapolate))
    }
}

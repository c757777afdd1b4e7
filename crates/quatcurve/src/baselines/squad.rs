//! Shoemake's squad through keyframes (baseline).

use super::jet::QJet;
use super::{check_end_step, check_keyframes, to_kinematics, EndRates, Segments};
use crate::basis::phantoms::reflected_ends;
use crate::curve::{normalize_rotations, Curve, CurveOptions, Extrapolate, Kinematics};
use crate::error::Result;
use crate::quat::Quat;

/// Squad (Shoemake 1987) through keyframes `q_0..q_n` at `t_0 < … < t_n`: on `[t_i, t_{i+1}]`,
///
/// `q(u) = slerp(slerp(q_i, q_{i+1}, u), slerp(s_i, s_{i+1}, u), 2u(1−u))`,
/// `s_i = q_i exp(−(log(q_i⁻¹q_{i+1}) + log(q_i⁻¹q_{i−1}))/4)` (S³ log/exp),
///
/// with reflected phantoms `q_{−1} = q_0 q_1⁻¹ q_0`, `q_{n+1} = q_n q_{n−1}⁻¹ q_n` (so `s_0 = q_0`,
/// `s_n = q_n`). A **baseline**: C¹ at uniform keyframe times, angular acceleration jumps at keyframes.
///
/// End rates ([`Squad::with_end_rates`]): at `u = 0` the blend `2u(1−u)` has slope 2, so the S³
/// rate per unit `u` is `q_0⁻¹ q'(0) = L_0 + 2 log(q_0⁻¹ s_0)`, `L_0 = log(q_0⁻¹ q_1)`; asking for
/// the physical body rate `Ω_0` (`q' = ½ q Ω`, segment length `h_0`) gives
/// `s_0 = q_0 exp(h_0 Ω_0/4 − L_0/2)`; at `u = 1` the slope is −2, so
/// `s_n = q_n exp(L_{n−1}/2 − h_{n−1} Ω_n/4)`, `L_{n−1} = log(q_{n−1}⁻¹ q_n)`.
///
/// ```
/// use quatcurve::baselines::Squad;
/// use quatcurve::{Curve, Quat, Vec3};
/// let q: Vec<Quat> = (0..4).map(|i| Quat::from_rotation_vector(Vec3::new(0.3 * i as f64, 0.1, 0.0))).collect();
/// let c = Squad::new(&[0.0, 1.0, 2.0, 3.0], &q, Default::default()).unwrap();
/// assert!(c.eval(1.0).unwrap().dot(q[1]) > 1.0 - 1e-14);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Squad {
    seg: Segments,
    keys: Vec<Quat>,
    inner: Vec<Quat>,
}

impl Squad {
    /// Squad through `rotations[i]` at `times[i]` (strictly increasing, at least two).
    pub fn new(times: &[f64], rotations: &[Quat], opts: CurveOptions) -> Result<Self> {
        Self::with_end_rates(times, rotations, EndRates::default(), opts)
    }

    /// Squad with the body rates `rates` (rad/s) at the ends where given: the end inner points
    /// `s_0`, `s_n` are set from them (formula in the type's docs); the others as in [`Squad::new`].
    /// An end rate that is not finite, or so fast that `|h Ω/4 − L/2| ≥ π`, is an error.
    pub fn with_end_rates(times: &[f64], rotations: &[Quat], rates: EndRates, opts: CurveOptions) -> Result<Self> {
        check_keyframes(times, rotations.len())?;
        let q = normalize_rotations("rotations", rotations, opts.keep_signs)?;
        let ext = reflected_ends(&q); // ext[i + 1] = q_i, i = −1..=n+1
        let mut inner: Vec<Quat> = (0..q.len())
            .map(|i| {
                let qi = q[i].conj();
                q[i] * Quat::exp(((qi * ext[i + 2]).log() + (qi * ext[i]).log()) * -0.25)
            })
            .collect();
        let n = q.len() - 1;
        if let Some(w) = rates.start {
            let v = w * (0.25 * (times[1] - times[0])) - (q[0].conj() * q[1]).log() * 0.5;
            check_end_step("start_rate", w, v)?;
            inner[0] = q[0] * Quat::exp(v);
        }
        if let Some(w) = rates.end {
            let v = (q[n - 1].conj() * q[n]).log() * 0.5 - w * (0.25 * (times[n] - times[n - 1]));
            check_end_step("end_rate", w, v)?;
            inner[n] = q[n] * Quat::exp(v);
        }
        Ok(Squad { seg: Segments { times: times.to_vec(), extrapolate: opts.extrapolate }, keys: q, inner })
    }

    /// The inner control rotations `s_0..s_n`.
    pub fn inner_rotations(&self) -> &[Quat] {
        &self.inner
    }

    /// Sets what happens outside the domain.
    pub fn with_extrapolate(mut self, e: Extrapolate) -> Self {
        self.seg.extrapolate = e;
        self
    }
}

impl Curve for Squad {
    segments_curve_methods!();
    fn kinematics_in_domain(&self, t: f64, order: usize, hint: &mut usize) -> Kinematics {
        let (i, u) = self.seg.locate(t, hint);
        let c = |q: Quat| QJet::cst(q);
        let p = QJet::slerp(c(self.keys[i]), c(self.keys[i + 1]), u);
        let s = QJet::slerp(c(self.inner[i]), c(self.inner[i + 1]), u);
        let blend = (u * (super::jet::Jet::cst(1.0) - u)).scale(2.0);
        to_kinematics(QJet::slerp(p, s, blend), order)
    }
}

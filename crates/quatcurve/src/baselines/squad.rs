//! Shoemake's squad through keyframes (baseline).

use super::jet::QJet;
use super::{check_keyframes, to_kinematics, Segments};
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
        check_keyframes(times, rotations.len())?;
        let q = normalize_rotations("rotations", rotations, opts.keep_signs)?;
        let ext = reflected_ends(&q); // ext[i + 1] = q_i, i = −1..=n+1
        let inner = (0..q.len())
            .map(|i| {
                let qi = q[i].conj();
                q[i] * Quat::exp(((qi * ext[i + 2]).log() + (qi * ext[i]).log()) * -0.25)
            })
            .collect();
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

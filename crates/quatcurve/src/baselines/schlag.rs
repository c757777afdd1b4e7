//! Schlag's slerp de Boor uniform cubic B-spline (baseline).

use super::jet::{Jet, QJet};
use super::to_kinematics;
use crate::basis::phantoms::reflected_ends;
use crate::curve::{normalize_rotations, Curve, CurveOptions, Extrapolate, Kinematics};
use crate::error::{Error, Result};
use crate::quat::Quat;

/// Schlag's (1992) uniform cubic quaternion B-spline: de Boor's algorithm with slerp. On span `i`
/// (`t = t0 + (i + u)·dt`, control rotations `p_{i−1}..p_{i+2}`):
///
/// ```text
/// a_0 = slerp(p_{i−1}, p_i, (u+2)/3)  a_1 = slerp(p_i, p_{i+1}, (u+1)/3)  a_2 = slerp(p_{i+1}, p_{i+2}, u/3)
/// b_0 = slerp(a_0, a_1, (u+1)/2)      b_1 = slerp(a_1, a_2, u/2)          q = slerp(b_0, b_1, u)
/// ```
///
/// Control rotations `p_0..p_n` sit at `t0 + i·dt` with reflected phantoms `p_{−1} = p_0 p_1⁻¹ p_0`,
/// `p_{n+1} = p_n p_{n−1}⁻¹ p_n` (as our uniform default), so the curve starts at `p_0` and ends at
/// `p_n`; domain `[t0, t0 + n·dt]`. [`SchlagBSpline::interpolate`] finds control rotations that
/// make it pass through keyframes. A **baseline**: C¹ only (the acceleration jumps at knots for
/// non-commuting controls).
///
/// ```
/// use quatcurve::baselines::SchlagBSpline;
/// use quatcurve::{Curve, Quat, Vec3};
/// let q: Vec<Quat> = (0..5).map(|i| Quat::from_rotation_vector(Vec3::new(0.3 * i as f64, 0.1, 0.0))).collect();
/// let c = SchlagBSpline::new(&q, 0.0, 1.0, Default::default()).unwrap();
/// assert_eq!(c.domain(), (0.0, 4.0));
/// assert!(c.eval(4.0).unwrap().dot(q[4]) > 1.0 - 1e-14);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct SchlagBSpline {
    /// `p_{−1}, p_0, …, p_n, p_{n+1}`.
    ext: Vec<Quat>,
    t0: f64,
    dt: f64,
    extrapolate: Extrapolate,
}

fn check_spacing(t0: f64, dt: f64) -> Result<()> {
    if !t0.is_finite() {
        return Err(Error::NonFinite { arg: "t0", index: 0 });
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::InvalidValue { arg: "dt", index: None, reason: "must be finite and positive" });
    }
    Ok(())
}

impl SchlagBSpline {
    /// Control rotations `p_0..p_n` (`n ≥ 1`; normalised, sign-aligned unless `opts.keep_signs`)
    /// at times `t0 + i·dt`, `dt > 0`.
    pub fn new(rotations: &[Quat], t0: f64, dt: f64, opts: CurveOptions) -> Result<Self> {
        if rotations.len() < 2 {
            return Err(Error::TooFew { arg: "rotations", got: rotations.len(), need: 2 });
        }
        check_spacing(t0, dt)?;
        let p = normalize_rotations("rotations", rotations, opts.keep_signs)?;
        Ok(SchlagBSpline { ext: reflected_ends(&p), t0, dt, extrapolate: opts.extrapolate })
    }

    /// The spline through keyframes `k_i` at `t0 + i·dt`: control rotations found by the damped
    /// fixed-point iteration `p_i ← p_i · exp(λ log d_i)`, `d_i = q(t_i)⁻¹ k_i` taken with
    /// `w ≥ 0` (phantoms re-reflected each sweep; signs of the `p_i` kept as iterated so control
    /// steps may exceed 180°), with `λ = 1`, then 0.6, then 0.35 if the previous did not
    /// converge, until every keyframe is hit to `tol` rad (physical angle). After `max_iter`
    /// sweeps for each λ: [`Error::NoConvergence`].
    pub fn interpolate(keyframes: &[Quat], t0: f64, dt: f64, tol: f64, max_iter: usize, opts: CurveOptions) -> Result<Self> {
        let start = Self::new(keyframes, t0, dt, opts)?;
        if !(tol > 0.0) {
            return Err(Error::InvalidValue { arg: "tol", index: None, reason: "must be positive" });
        }
        let k = normalize_rotations("rotations", keyframes, opts.keep_signs)?;
        let n = k.len() - 1;
        let mut residual = f64::INFINITY;
        for lambda in [1.0, 0.6, 0.35] {
            let mut c = start.clone();
            for _ in 0..max_iter {
                residual = 0.0;
                let mut p: Vec<Quat> = c.ext[1..=n + 1].to_vec();
                for i in 0..=n {
                    let q = c.eval_in_domain(t0 + i as f64 * dt, &mut 0);
                    let mut d = q.conj() * k[i];
                    if d.w < 0.0 {
                        d = -d;
                    }
                    let l = d.log();
                    residual = f64::max(residual, 2.0 * l.norm());
                    p[i] = (p[i] * Quat::exp(l * lambda)).try_normalize().unwrap_or(p[i]);
                }
                if !residual.is_finite() {
                    break;
                }
                if residual <= tol {
                    return Ok(c);
                }
                c.ext = reflected_ends(&p);
            }
        }
        Err(Error::NoConvergence { what: "Schlag B-spline interpolation", iterations: max_iter, residual })
    }

    /// The control rotations `p_0..p_n` (without phantoms).
    pub fn control_rotations(&self) -> &[Quat] {
        &self.ext[1..self.ext.len() - 1]
    }

    /// Sets what happens outside the domain.
    pub fn with_extrapolate(mut self, e: Extrapolate) -> Self {
        self.extrapolate = e;
        self
    }

    fn spans(&self) -> usize {
        self.ext.len() - 3
    }
}

impl Curve for SchlagBSpline {
    fn domain(&self) -> (f64, f64) {
        (self.t0, self.t0 + self.dt * self.spans() as f64)
    }
    fn extrapolate(&self) -> Extrapolate {
        self.extrapolate
    }
    fn breakpoints(&self) -> Vec<f64> {
        (0..=self.spans()).map(|i| self.t0 + self.dt * i as f64).collect()
    }
    fn kinematics_in_domain(&self, t: f64, order: usize, _hint: &mut usize) -> Kinematics {
        let s = (t - self.t0) / self.dt;
        let i = (s.floor().max(0.0) as usize).min(self.spans() - 1);
        let u = Jet::affine(s - i as f64, 1.0 / self.dt);
        let p = |j: usize| QJet::cst(self.ext[j]); // ext[i] = p_{i-1}
        let c = |x: f64| Jet::cst(x);
        let a0 = QJet::slerp(p(i), p(i + 1), (u + c(2.0)).scale(1.0 / 3.0));
        let a1 = QJet::slerp(p(i + 1), p(i + 2), (u + c(1.0)).scale(1.0 / 3.0));
        let a2 = QJet::slerp(p(i + 2), p(i + 3), u.scale(1.0 / 3.0));
        let b0 = QJet::slerp(a0, a1, (u + c(1.0)).scale(0.5));
        let b1 = QJet::slerp(a1, a2, u.scale(0.5));
        to_kinematics(QJet::slerp(b0, b1, u), order)
    }
}

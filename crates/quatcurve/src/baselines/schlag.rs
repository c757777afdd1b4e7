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
/// **Non-uniform times** ([`SchlagBSpline::with_times`], [`SchlagBSpline::interpolate_times`]):
/// Schlag's construction with de Boor's non-uniform weights, knots `τ_i` at the control times
/// (`τ_{−1} = 2τ_0 − τ_1`, `τ_{−2} = 2τ_0 − τ_2` and likewise at the end, reflected so the curve
/// still starts at `p_0` and ends at `p_n`). On span `[τ_i, τ_{i+1}]`, with
/// `w(a, b) = (t − τ_a)/(τ_b − τ_a)`:
///
/// ```text
/// a_0 = slerp(p_{i−1}, p_i, w(i−2, i+1))  a_1 = slerp(p_i, p_{i+1}, w(i−1, i+2))  a_2 = slerp(p_{i+1}, p_{i+2}, w(i, i+3))
/// b_0 = slerp(a_0, a_1, w(i−1, i+1))      b_1 = slerp(a_1, a_2, w(i, i+2))        q = slerp(b_0, b_1, w(i, i+1))
/// ```
///
/// which is the uniform formula above when `τ_i = t0 + i·dt` (times uniform to 1e−12 of the
/// domain take the uniform path, so they give that curve exactly).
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
    /// Non-uniform times: `τ_{−2}, …, τ_{n+2}` (`knots[j] = τ_{j−2}`); `None`: `τ_i = t0 + i·dt`.
    knots: Option<Vec<f64>>,
    extrapolate: Extrapolate,
}

/// `Some((t0, dt))` when `times` are uniform to 1e−12 of their range (`dt = (t_n − t_0)/n`).
fn uniform_spacing(times: &[f64]) -> Option<(f64, f64)> {
    let n = times.len() - 1;
    let (t0, span) = (times[0], times[n] - times[0]);
    let dt = span / n as f64;
    times.iter().enumerate().all(|(i, &t)| (t - (t0 + i as f64 * dt)).abs() <= 1e-12 * span).then_some((t0, dt))
}

/// The reflected knots `τ_{−2}..τ_{n+2}` of strictly increasing, finite `times` (n ≥ 2), or an
/// error naming `times[i]` when a spacing or a reflected knot is beyond float range.
fn reflected_knots(times: &[f64]) -> Result<Vec<f64>> {
    let n = times.len() - 1;
    let mut k = Vec::with_capacity(n + 5);
    k.extend([2.0 * times[0] - times[2], 2.0 * times[0] - times[1]]);
    k.extend_from_slice(times);
    k.extend([2.0 * times[n] - times[n - 1], 2.0 * times[n] - times[n - 2]]);
    let reason = "gives a knot spacing beyond float range (too large, or too small to divide by)";
    if let Some(j) = k.iter().position(|x| !x.is_finite()) {
        return Err(Error::InvalidValue { arg: "times", index: Some(if j < 2 { 0 } else { n }), reason });
    }
    // every weight divides by a difference of knots at most 3 apart, the smallest being a spacing
    if let Some(i) = times.windows(2).position(|w| !(1.0 / (w[1] - w[0])).is_finite() || !(w[1] - w[0]).is_finite()) {
        return Err(Error::InvalidValue { arg: "times", index: Some(i + 1), reason });
    }
    if !(k[n + 4] - k[0]).is_finite() {
        return Err(Error::InvalidValue { arg: "times", index: Some(n), reason });
    }
    Ok(k)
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
        Ok(SchlagBSpline { ext: reflected_ends(&p), t0, dt, knots: None, extrapolate: opts.extrapolate })
    }

    /// Control rotations `p_0..p_n` at strictly increasing `times` (one per rotation; see the
    /// type's docs for the non-uniform construction). Errors name `times[i]`.
    pub fn with_times(rotations: &[Quat], times: &[f64], opts: CurveOptions) -> Result<Self> {
        if rotations.len() < 2 {
            return Err(Error::TooFew { arg: "rotations", got: rotations.len(), need: 2 });
        }
        if times.len() != rotations.len() {
            return Err(Error::WrongCount { arg: "times", got: times.len(), expected: rotations.len() });
        }
        crate::error::check_times("times", times, true)?;
        if let Some((t0, dt)) = uniform_spacing(times) {
            return Self::new(rotations, t0, dt, opts);
        }
        let knots = reflected_knots(times)?;
        let p = normalize_rotations("rotations", rotations, opts.keep_signs)?;
        Ok(SchlagBSpline { ext: reflected_ends(&p), t0: times[0], dt: f64::NAN, knots: Some(knots), extrapolate: opts.extrapolate })
    }

    /// The spline through keyframes `k_i` at strictly increasing `times` (as
    /// [`SchlagBSpline::interpolate`], on the non-uniform construction of
    /// [`SchlagBSpline::with_times`]).
    pub fn interpolate_times(keyframes: &[Quat], times: &[f64], tol: f64, max_iter: usize, opts: CurveOptions) -> Result<Self> {
        let start = Self::with_times(keyframes, times, opts)?;
        start.fit_controls(keyframes, tol, max_iter, opts)
    }

    /// The time of control rotation `i` (`p_i`, `0 ≤ i ≤ n`).
    fn control_time(&self, i: usize) -> f64 {
        match &self.knots {
            Some(k) => k[i + 2],
            None => self.t0 + i as f64 * self.dt,
        }
    }

    /// The spline through keyframes `k_i` at `t0 + i·dt`: control rotations found by the damped
    /// fixed-point iteration `p_i ← p_i · exp(λ log d_i)`, `d_i = q(t_i)⁻¹ k_i` taken with
    /// `w ≥ 0` (phantoms re-reflected each sweep; signs of the `p_i` kept as iterated so control
    /// steps may exceed 180°), with `λ = 1`, then 0.6, then 0.35 if the previous did not
    /// converge, until every keyframe is hit to `tol` rad (physical angle). After `max_iter`
    /// sweeps for each λ: [`Error::NoConvergence`].
    pub fn interpolate(keyframes: &[Quat], t0: f64, dt: f64, tol: f64, max_iter: usize, opts: CurveOptions) -> Result<Self> {
        Self::new(keyframes, t0, dt, opts)?.fit_controls(keyframes, tol, max_iter, opts)
    }

    /// The iteration of [`SchlagBSpline::interpolate`] from `start` (control rotations = keyframes).
    fn fit_controls(self, keyframes: &[Quat], tol: f64, max_iter: usize, opts: CurveOptions) -> Result<Self> {
        let start = self;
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
                    let q = c.eval_in_domain(c.control_time(i), &mut 0);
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
        (self.t0, self.control_time(self.spans()))
    }
    fn extrapolate(&self) -> Extrapolate {
        self.extrapolate
    }
    fn breakpoints(&self) -> Vec<f64> {
        (0..=self.spans()).map(|i| self.control_time(i)).collect()
    }
    fn kinematics_in_domain(&self, t: f64, order: usize, _hint: &mut usize) -> Kinematics {
        if let Some(k) = &self.knots {
            return self.kinematics_non_uniform(k, t, order);
        }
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

impl SchlagBSpline {
    /// The non-uniform de Boor recursion (see the type's docs) on the span of `t` (the end spans
    /// continue outside the domain).
    fn kinematics_non_uniform(&self, k: &[f64], t: f64, order: usize) -> Kinematics {
        let n = self.spans();
        let tau = |m: usize| k[m]; // tau(m) = τ_{m−2}
        // span i: τ_i ≤ t < τ_{i+1}, i.e. the last m = i + 2 in 2..2+n with k[m] ≤ t
        let i = k[2..2 + n].partition_point(|&x| x <= t).saturating_sub(1);
        let m = i + 2; // k index of τ_i
        let s = Jet::affine(t - tau(m), 1.0);
        // w(a, b) = (t − τ_a)/(τ_b − τ_a) for k indices a, b
        let w = |a: usize, b: usize| (s + Jet::cst(tau(m) - tau(a))).scale(1.0 / (tau(b) - tau(a)));
        let p = |j: usize| QJet::cst(self.ext[j]); // ext[j] = p_{j−1}
        let a0 = QJet::slerp(p(i), p(i + 1), w(m - 2, m + 1));
        let a1 = QJet::slerp(p(i + 1), p(i + 2), w(m - 1, m + 2));
        let a2 = QJet::slerp(p(i + 2), p(i + 3), w(m, m + 3));
        let b0 = QJet::slerp(a0, a1, w(m - 1, m + 1));
        let b1 = QJet::slerp(a1, a2, w(m, m + 2));
        to_kinematics(QJet::slerp(b0, b1, w(m, m + 1)), order)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quat::Vec3;

    fn keys(n: usize) -> Vec<Quat> {
        (0..n).map(|i| Quat::from_rotation_vector(Vec3::new(0.4 * i as f64, 0.3 * (i as f64).sin(), 0.2 * i as f64 * i as f64 / n as f64))).collect()
    }

    #[test]
    fn non_uniform_interpolation_hits_every_keyframe_at_its_time() {
        let k = keys(7);
        let times = [0.0, 0.3, 1.5, 1.7, 3.0, 3.2, 5.0];
        let c = SchlagBSpline::interpolate_times(&k, &times, 1e-13, 500, Default::default()).unwrap();
        assert_eq!(c.domain(), (0.0, 5.0));
        assert_eq!(c.breakpoints(), times.to_vec());
        for (q, &t) in k.iter().zip(&times) {
            let e = 2.0 * (c.eval(t).unwrap().conj() * *q).vec().norm();
            assert!(e <= 1e-12, "t={t}: {e}");
        }
        // C¹ across the knots, as the uniform spline
        for &t in &times[1..6] {
            let (l, r) = (c.kinematics(t - 1e-9, 1).unwrap(), c.kinematics(t + 1e-9, 1).unwrap());
            assert!((l.omega - r.omega).norm() < 1e-6 * (1.0 + l.omega.norm()), "t={t}");
        }
    }

    #[test]
    fn uniform_times_give_the_uniform_curve_exactly() {
        let k = keys(6);
        let times: Vec<f64> = (0..6).map(|i| 1.0 + 0.5 * i as f64).collect();
        let a = SchlagBSpline::interpolate_times(&k, &times, 1e-12, 500, Default::default()).unwrap();
        let b = SchlagBSpline::interpolate(&k, 1.0, 0.5, 1e-12, 500, Default::default()).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn non_uniform_with_nearly_uniform_times_is_the_uniform_curve_to_rounding() {
        // The non-uniform weights reduce to Schlag's (u + 2)/3, ... for uniform knots.
        let k = keys(5);
        let u = SchlagBSpline::new(&k, 0.0, 1.0, Default::default()).unwrap();
        let knots = reflected_knots(&[0.0, 1.0, 2.0, 3.0, 4.0]).unwrap();
        let nu = SchlagBSpline { knots: Some(knots), dt: f64::NAN, ..u.clone() };
        for j in 0..=40 {
            let t = j as f64 * 0.1;
            let (a, b) = (u.kinematics(t, 3).unwrap(), nu.kinematics(t, 3).unwrap());
            assert!((a.q - b.q).norm() < 1e-14 && (a.omega - b.omega).norm() < 1e-12 && (a.alpha - b.alpha).norm() < 1e-11, "t={t}");
            assert!((a.jerk - b.jerk).norm() < 1e-10, "t={t}");
        }
    }

    #[test]
    fn bad_times_are_named() {
        let k = keys(4);
        let e = SchlagBSpline::with_times(&k, &[0.0, 1.0, 1.0, 2.0], Default::default()).unwrap_err();
        assert_eq!(e, Error::NotIncreasing { arg: "times", index: 2, strict: true });
        let e = SchlagBSpline::with_times(&k, &[0.0, 1.0, f64::NAN, 2.0], Default::default()).unwrap_err();
        assert_eq!(e, Error::NonFinite { arg: "times", index: 2 });
        let e = SchlagBSpline::with_times(&k, &[0.0, 1.0, 2.0], Default::default()).unwrap_err();
        assert!(matches!(e, Error::WrongCount { arg: "times", got: 3, expected: 4 }));
        let e = SchlagBSpline::with_times(&k, &[0.0, 1.0, 2.0, 1.7e308], Default::default()).unwrap_err();
        assert!(matches!(e, Error::InvalidValue { arg: "times", index: Some(3), .. }), "{e:?}");
        let e = SchlagBSpline::with_times(&k, &[0.0, 5e-324, 2.0, 3.0], Default::default()).unwrap_err();
        assert!(matches!(e, Error::InvalidValue { arg: "times", index: Some(1), .. }), "{e:?}");
    }
}

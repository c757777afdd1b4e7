//! Least-squares B-spline quaternion curves through noisy orientation (and gyro) samples.
//!
//! [`BSpline::fit`] minimises, over the control rotations `c_i` of an order-`k` B-spline,
//!
//! ```text
//! E = Σ_s w_s |Log(q(t_s)⁻¹ y_s)|²  +  g² Σ_s |Ω(t_s) − ω_s|²  +  λ Σ_i |φ_{i+1} − φ_i|²
//! ```
//!
//! (`Log` the physical rotation vector, radians; `Ω` the body angular velocity, rad/s; `ω_s` the
//! optional gyro samples at the same times; `g` the gyro weight in seconds; `φ_i = Log(c_{i−1}⁻¹ c_i)`
//! the control increments, so `λ` penalises a bending control polygon — a discrete second
//! difference, as in P-splines). The problem's residual blocks (one per sample, one gyro block per
//! sample, one bending block per interior control) are handed to the crate's solver
//! (Levenberg–Marquardt on the local perturbations `c_i ← c_i Exp(δ_i)` with the analytic
//! [`crate::Jacobian`] blocks; block-banded normal equations of bandwidth `k − 1`, solved by
//! block LU in O(n) per iteration).

use crate::solve::band::{self as m3, Mat3};
use crate::solve::iterate::{least_squares, LeastSquares, NormalEquations};
use crate::solve::start::greville_start;
use crate::basis::{CumulativeBasis, KnotBasis};
use crate::bspline::BSpline;
use crate::curve::{normalize_rotations, to_stored_form, CumulativeCurve, Curve, CurveOptions, Form};
use crate::error::{check_times, Error, Result};
use crate::jacobian::{jr_inv, Jacobian};
use crate::quat::{Quat, Vec3};

/// The knots of a fitted B-spline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FitKnots<'a> {
    /// Explicit knots (`num_controls + order` values, see [`KnotBasis::new`]); the domain must
    /// contain every sample time.
    Knots(&'a [f64]),
    /// This many control rotations on clamped uniform knots over `[t_first, t_last]`
    /// (`order`-fold end knots, uniformly spaced interior knots).
    NumControl(usize),
}

/// Settings of [`BSpline::fit`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitOptions<'a> {
    /// B-spline order `k` (2..=16, default 4: the cubic).
    pub order: usize,
    /// Weights `w_s ≥ 0` of the orientation residuals (default all 1).
    pub weights: Option<&'a [f64]>,
    /// Smoothing `λ ≥ 0` on the control increments (default 0), rad⁻² units of the cost.
    pub smoothing: f64,
    /// Body angular-velocity samples `ω_s` (rad/s) at the sample times, e.g. from a gyroscope.
    pub angular_velocities: Option<&'a [Vec3]>,
    /// Gyro weight `g` (seconds; default 1): a rate error of `1/g` rad/s costs like 1 rad.
    pub gyro_weight: f64,
    /// Levenberg–Marquardt iterations at most (default 50).
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction (default 1e-12).
    pub tolerance: f64,
    /// Form and extrapolation of the result (signs of the samples never matter).
    pub curve: CurveOptions,
}

impl Default for FitOptions<'_> {
    fn default() -> Self {
        FitOptions {
            order: 4,
            weights: None,
            smoothing: 0.0,
            angular_velocities: None,
            gyro_weight: 1.0,
            max_iterations: 50,
            tolerance: 1e-12,
            curve: CurveOptions::default(),
        }
    }
}

/// What [`BSpline::fit`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FitReport {
    /// Levenberg–Marquardt iterations (accepted or rejected steps).
    pub iterations: usize,
    /// Whether the relative cost decrease fell below the tolerance.
    pub converged: bool,
    /// Final cost `E`.
    pub cost: f64,
    /// RMS orientation residual `sqrt(Σ w_s |Log(q(t_s)⁻¹ y_s)|² / Σ w_s)`, radians.
    pub rms_orientation: f64,
    /// RMS angular-velocity residual `sqrt(mean |Ω(t_s) − ω_s|²)`, rad/s (0 without gyro samples).
    pub rms_angular_velocity: f64,
}

/// The checks [`BSpline::fit`] makes before it allocates anything (issue 16): the number of
/// control rotations against what the data can determine, and the gyro samples against what
/// the angle math can represent.
///
/// Rule: `n ≤ m` for `m` samples (3 orientation equations each, 3 unknowns per control); with
/// gyro samples `n ≤ 2m` (3 more equations each); with `smoothing > 0` the bending penalty
/// determines the controls between samples, and `n ≤ 4m + k` keeps the problem's size
/// proportional to the input (more controls per sample cannot change the fit measurably).
/// A gyro sample `Ω_s` must be finite with `|Ω_s|·(t_last − t_first)/2 ≤ 1e12` rad.
fn check_fit_sizes(times: &[f64], knots: FitKnots<'_>, opts: &FitOptions<'_>) -> Result<()> {
    let (k, m) = (opts.order, times.len());
    let (arg, n) = match knots {
        FitKnots::Knots(kn) => ("knots", kn.len().saturating_sub(k)),
        FitKnots::NumControl(n) => ("num_control", n),
    };
    if opts.smoothing > 0.0 {
        if n > m.saturating_mul(4).saturating_add(k) {
            let reason = "more than 4 control rotations per sample (+ order): the data and the smoothing cannot determine them";
            return Err(Error::InvalidValue { arg, index: None, reason });
        }
    } else if opts.angular_velocities.is_some() {
        if n > m.saturating_mul(2) {
            let reason = "more than 2 control rotations per sample: orientation and gyro samples cannot determine them";
            return Err(Error::InvalidValue { arg, index: None, reason });
        }
    } else if n > m {
        return Err(Error::TooFew { arg: "times", got: m, need: n });
    }
    if let Some(g) = opts.angular_velocities {
        let span = times[m - 1] - times[0];
        for (i, w) in g.iter().enumerate() {
            crate::error::check_rate("angular_velocities", i, *w, span)?;
        }
    }
    if !(opts.gyro_weight * opts.gyro_weight).is_finite() {
        return Err(Error::InvalidValue { arg: "gyro_weight", index: None, reason: "must be finite with a finite square" });
    }
    Ok(())
}

struct Problem<'a> {
    times: &'a [f64],
    ys: Vec<Quat>,
    w: Vec<f64>,
    gyro: Option<&'a [Vec3]>,
    g2: f64,
    lambda: f64,
}

impl CumulativeCurve<KnotBasis> {
    /// The least-squares B-spline through orientation samples `rotations[s]` at `times[s]`
    /// (finite, non-decreasing, inside the knots' domain); see the [module docs](crate::fit).
    ///
    /// ```
    /// use quatcurve::{BSpline, Curve, FitKnots, FitOptions, Quat, Vec3};
    /// let ts: Vec<f64> = (0..200).map(|i| i as f64 * 0.01).collect();
    /// let ys: Vec<Quat> = ts.iter().map(|t| Quat::from_rotation_vector(Vec3::new(t.sin(), 0.5 * t, 0.0))).collect();
    /// let (c, rep) = BSpline::fit(&ts, &ys, FitKnots::NumControl(8), &FitOptions::default()).unwrap();
    /// assert!(rep.rms_orientation < 1e-3);
    /// assert_eq!(c.domain(), (0.0, 1.99));
    /// ```
    pub fn fit(
        times: &[f64],
        rotations: &[Quat],
        knots: FitKnots<'_>,
        opts: &FitOptions<'_>,
    ) -> Result<(Self, FitReport)> {
        let k = opts.order;
        if !(2..=16).contains(&k) {
            return Err(Error::OrderOutOfRange { arg: "order", got: k, min: 2, max: 16 });
        }
        if times.len() < 2 {
            return Err(Error::TooFew { arg: "times", got: times.len(), need: 2 });
        }
        if rotations.len() != times.len() {
            return Err(Error::WrongCount { arg: "rotations", got: rotations.len(), expected: times.len() });
        }
        check_times("times", times, false)?;
        let (t0, t1) = (times[0], times[times.len() - 1]);
        if !(t1 > t0) {
            return Err(Error::NotIncreasing { arg: "times", index: times.len() - 1, strict: true });
        }
        check_fit_sizes(times, knots, opts)?;
        let basis = match knots {
            FitKnots::Knots(kn) => {
                if kn.len() <= k {
                    return Err(Error::TooFew { arg: "knots", got: kn.len(), need: 2 * k });
                }
                let b = KnotBasis::new(k, kn, kn.len() - k)?;
                let (a, e) = b.domain();
                if let Some(i) = times.iter().position(|&t| t < a || t > e) {
                    return Err(Error::OutOfDomain { arg: "times", index: i, t: times[i], start: a, end: e });
                }
                b
            }
            FitKnots::NumControl(n) => {
                if n < k {
                    return Err(Error::TooFew { arg: "num_control", got: n, need: k });
                }
                let mut kn = vec![t0; k];
                let inner = n - k;
                kn.extend((1..=inner).map(|j| t0 + (t1 - t0) * j as f64 / (inner + 1) as f64));
                kn.extend(std::iter::repeat(t1).take(k));
                KnotBasis::new(k, &kn, n)?
            }
        };
        let n = basis.num_controls();
        if times.len() < n && opts.smoothing == 0.0 && opts.angular_velocities.is_none() {
            return Err(Error::TooFew { arg: "times", got: times.len(), need: n });
        }
        let mut ys = normalize_rotations("rotations", rotations, false)?;
        let w = match opts.weights {
            Some(w) => {
                if w.len() != times.len() {
                    return Err(Error::WrongCount { arg: "weights", got: w.len(), expected: times.len() });
                }
                if let Some(i) = w.iter().position(|v| !v.is_finite()) {
                    return Err(Error::NonFinite { arg: "weights", index: i });
                }
                if let Some(i) = w.iter().position(|&v| v < 0.0) {
                    return Err(Error::InvalidValue { arg: "weights", index: Some(i), reason: "must be >= 0" });
                }
                w.to_vec()
            }
            None => vec![1.0; times.len()],
        };
        if !(opts.smoothing >= 0.0) || !opts.smoothing.is_finite() {
            return Err(Error::InvalidValue { arg: "smoothing", index: None, reason: "must be finite and >= 0" });
        }
        if !(opts.gyro_weight >= 0.0) || !opts.gyro_weight.is_finite() {
            return Err(Error::InvalidValue { arg: "gyro_weight", index: None, reason: "must be finite and >= 0" });
        }
        let mut gyro = opts.angular_velocities;
        if let Some(g) = gyro {
            if g.len() != times.len() {
                return Err(Error::WrongCount { arg: "angular_velocities", got: g.len(), expected: times.len() });
            }
            if let Some(i) = g.iter().position(|v| !v.is_finite()) {
                return Err(Error::NonFinite { arg: "angular_velocities", index: i });
            }
        }
        let global = opts.curve.form == Form::Global;
        // Fit the curve in its stored form (curve::to_stored_form): for the global form the local
        // curve of the inverse samples, whose body rates are −R(q)Ω.
        let mut gyro_stored: Vec<Vec3> = if global { gyro.map_or(Vec::new(), <[Vec3]>::to_vec) } else { Vec::new() };
        to_stored_form(opts.curve.form, &mut ys, &mut gyro_stored);
        if global && gyro.is_some() {
            gyro = Some(&gyro_stored);
        }
        let pb = Problem { times, ys, w, gyro, g2: opts.gyro_weight * opts.gyro_weight, lambda: opts.smoothing };
        let start = greville_start(&basis, times, &pb.ys);
        let plain = CurveOptions { keep_signs: true, ..Default::default() };
        let state = (start.clone(), CumulativeCurve::from_rotations(basis.clone(), &start, plain)?);
        let fit = Fit { basis: &basis, pb: &pb };
        let ((controls, _), done) = least_squares(&fit, state, opts.max_iterations, opts.tolerance)?;
        let (e, eo, eg) = done.cost;
        let wsum: f64 = pb.w.iter().sum();
        let report = FitReport {
            iterations: done.iterations,
            converged: done.converged,
            cost: e,
            rms_orientation: if wsum > 0.0 { (eo / wsum).sqrt() } else { 0.0 },
            rms_angular_velocity: if pb.gyro.is_some() { (eg / pb.times.len() as f64).sqrt() } else { 0.0 },
        };
        let out = CurveOptions { keep_signs: true, ..opts.curve };
        let curve = if global {
            let inv: Vec<Quat> = controls.iter().map(|q| q.conj()).collect();
            CumulativeCurve::from_rotations(basis, &inv, out)?
        } else {
            CumulativeCurve::from_rotations(basis, &controls, CurveOptions { form: Form::Local, ..out })?
        };
        Ok((curve, report))
    }
}

/// Cost and its parts: (E, Σ w|r|², Σ|Ω − ω|²).
fn cost(c: &BSpline, pb: &Problem) -> (f64, f64, f64) {
    let (mut eo, mut eg) = (0.0, 0.0);
    let mut hint = 0;
    for (s, &t) in pb.times.iter().enumerate() {
        if let Some(g) = pb.gyro {
            let k = c.kinematics_in_domain(t, 1, &mut hint);
            eo += pb.w[s] * (k.q.conj() * pb.ys[s]).to_rotation_vector().norm_squared();
            eg += (k.omega - g[s]).norm_squared();
        } else {
            let q = c.eval_in_domain(t, &mut hint);
            eo += pb.w[s] * (q.conj() * pb.ys[s]).to_rotation_vector().norm_squared();
        }
    }
    let phis = c.increments();
    let mut es = 0.0;
    for i in 1..phis.len() {
        es += ((phis[i] - phis[i - 1]) * 2.0).norm_squared();
    }
    (eo + pb.g2 * eg + pb.lambda * es, eo, eg)
}

/// The fit as a least-squares problem for the solver: the state is the control rotations with
/// their curve.
struct Fit<'a, 'p> {
    basis: &'a KnotBasis,
    pb: &'a Problem<'p>,
}

impl LeastSquares for Fit<'_, '_> {
    type State = (Vec<Quat>, BSpline);

    fn unknowns(&self) -> usize {
        self.basis.num_controls()
    }

    fn bandwidth(&self) -> usize {
        self.basis.order() - 1
    }

    fn cost(&self, st: &Self::State) -> (f64, f64, f64) {
        cost(&st.1, self.pb)
    }

    fn retract(&self, st: &Self::State, delta: &[Vec3]) -> Result<Self::State> {
        let un: Vec<Quat> = st.0.iter().zip(delta).map(|(q, d)| *q * Quat::from_rotation_vector(*d)).collect();
        let plain = CurveOptions { keep_signs: true, ..Default::default() };
        let cn = CumulativeCurve::from_rotations(self.basis.clone(), &un, plain)?;
        Ok((un, cn))
    }

    /// The residual blocks: per sample `√w_s Log(q(t_s)⁻¹ y_s)` with `dr = −J_l⁻¹(r) dθ` and, with
    /// gyro samples, `g (ω_s − Ω(t_s))`; per interior control the bending `√λ (φ_{i+1} − φ_i)`.
    fn normal_equations(&self, st: &Self::State, ne: &mut NormalEquations) {
        let (pb, curve, n) = (self.pb, &st.1, self.unknowns());
        let mut jac = Jacobian::default();
        let mut a = [m3::ZERO; 16];
        let mut hint = 0;
        for (s, &t) in pb.times.iter().enumerate() {
            let order = if pb.gyro.is_some() { 1 } else { 0 };
            let q = if order == 1 { curve.jacobian_in::<1>(t, &mut hint, &mut jac) } else { curve.jacobian_in::<0>(t, &mut hint, &mut jac) };
            let r = (q.conj() * pb.ys[s]).to_rotation_vector();
            // dr = −J_l⁻¹(r) dθ ; J_l⁻¹ = J_r⁻¹ᵀ
            let th = 0.5 * r.norm();
            let jl = m3::transpose(&jr_inv(r.normalized_or_zero(), th));
            let cnt = jac.blocks.len();
            for (ai, b) in jac.blocks.iter().enumerate() {
                a[ai] = m3::mul(&jl, &b[0]);
            }
            if pb.w[s] > 0.0 {
                ne.add(jac.first, &a[..cnt], r, pb.w[s]);
            }
            if let Some(g) = pb.gyro {
                let kin = curve.kinematics_in_domain(t, 1, &mut hint.clone());
                for (ai, b) in jac.blocks.iter().enumerate() {
                    a[ai] = b[1];
                }
                ne.add(jac.first, &a[..cnt], g[s] - kin.omega, pb.g2);
            }
        }
        if pb.lambda > 0.0 {
            // e_i = φ_{i+1} − φ_i, dφ_i = J_r⁻¹(φ_i) δ_i − J_r⁻¹(φ_i)ᵀ δ_{i−1}
            let (_, axes, angles) = curve.raw_parts();
            let jri: Vec<Mat3> = (0..n).map(|i| if i == 0 { m3::ZERO } else { jr_inv(axes[i], angles[i]) }).collect();
            let phi = |i: usize| axes[i] * (2.0 * angles[i]);
            for i in 1..n - 1 {
                let e0 = phi(i + 1) - phi(i);
                // e(δ) = e0 + B δ with B over controls i−1, i, i+1; residual model e0 − Aδ, A = −B
                let bl = [jri[i], m3::sub(&m3::scale(&jri[i], -1.0), &m3::transpose(&jri[i + 1])), jri[i + 1]];
                let bl = [m3::transpose(&bl[0]), bl[1], bl[2]];
                let am = [m3::scale(&bl[0], -1.0), m3::scale(&bl[1], -1.0), m3::scale(&bl[2], -1.0)];
                ne.add(i - 1, &am, e0, pb.lambda);
            }
        }
    }
}

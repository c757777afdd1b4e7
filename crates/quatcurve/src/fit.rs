//! Least-squares B-spline quaternion curves through noisy orientation (and gyro) samples.
//!
//! [`BSpline::fit`] minimises, over the control rotations `c_i` of an order-`k` B-spline (and
//! optionally a constant gyro bias `b`),
//!
//! ```text
//! E = Σ_s C² ρ(w_s |Log(q(t_s)⁻¹ y_s)|² / C²)  +  g² Σ_j |Ω(u_j) + b − ω_j|²  +  λ ∫ |Ω̇|² dt
//! ```
//!
//! (`Log` the physical rotation vector, radians; `ρ` the robust [`Loss`] with scale `C`
//! (radians), `ρ(z) = z` by default; `Ω` the body angular velocity, rad/s; `ω_j` the
//! optional gyro samples at their times `u_j` (the sample times unless given); `b = 0` unless
//! estimated; `g` the gyro weight in seconds; `Ω̇` the body angular
//! acceleration, the integral over the whole domain). **Units of λ**: with the weights `w_s`
//! dimensionless every term is in rad², so `λ` is in s³ — `λ = 1 s³` makes an energy of
//! `1 rad²/s³` cost like one sample off by 1 rad (as scipy's `make_smoothing_spline`, whose
//! `lam ∫ f''²` has the same units). With [`FitOptions::energy`] = [`Energy::Torque`] the term is
//! `λ ∫ |τ|² dt`, `τ = IΩ̇ + Ω × IΩ` (N·m), and `λ` is in rad²/(N²·m²·s). Across samples the
//! term is the minimum-energy bridge: where there are none (a gap) the curve is the one of least
//! energy between the fitted ends. The integral is the Gauss–Legendre sum of [`crate::energy`]
//! on every knot span. The problem's residual blocks (one per sample, one gyro block per sample,
//! one energy block per quadrature node) are handed to the crate's solver
//! (Levenberg–Marquardt on the local perturbations `c_i ← c_i Exp(δ_i)` with the analytic
//! [`crate::Jacobian`] blocks; block-banded normal equations of bandwidth `k − 1`, solved by
//! block LU in O(n) per iteration).
//!
//! **Choosing λ** ([`FitOptions::auto_smoothing`]) by generalised cross-validation, as scipy's
//! `make_smoothing_spline(lam=None)`: the minimiser over `log λ` of
//! `GCV(λ) = m · RSS(λ) / (m − tr H(λ))²`, `m` the scalar data residuals (3 per orientation
//! sample of non-zero weight, 3 per gyro sample), `RSS` their weighted squares and
//! `tr H = tr((JᵀWJ + λP)⁻¹ JᵀWJ)` the effective degrees of freedom of the problem linearised at
//! the fit (`J` the data Jacobian, `P` the energy term's Gauss–Newton matrix; with a robust loss
//! `W` holds the IRLS weights `w_s ρ'` there, and `RSS` is `Σ w_s ρ' |r_s|²`), from the band of the
//! inverse only (the solver's `solve::gcv` module). The search runs on the linearised problem, inside
//! Gauss–Newton rounds: each round linearises at the current point (one assembly), minimises the
//! linear model's score (a band factorisation, selected inverse and solve per trial λ: a few
//! milliseconds for thousands of controls, against one assembly over all samples per nonlinear
//! iteration) and takes that model's step at its λ; when λ has settled (0.01 decades) the
//! Levenberg–Marquardt solve at that λ polishes. So the choice costs about as many assemblies as
//! one fit, where a search over nonlinear fits would cost one fit per trial λ; and at the end λ
//! minimises the score linearised at its own solution. The search range is `[10⁻⁸ s, s n⁴]`,
//! `s = tr(JᵀWJ)/tr(P)` at the start and `n` the controls, so the choice scales with the data
//! (time ×c: λ ×c³).
//! The report gives the λ used, `tr H` and the score for a given λ too (one more assembly).

use crate::solve::band as m3;
use crate::solve::gcv::LinearModel;
use crate::solve::iterate::{least_squares, LeastSquares, NormalEquations};
use crate::solve::start::greville_start;
use crate::basis::{CumulativeBasis, KnotBasis};
use crate::energy::{energy_sum, for_each_residual, span_nodes, Energy, NodeRows};
use crate::bspline::BSpline;
use crate::curve::{normalize_rotations, to_stored_form, CumulativeCurve, Curve, CurveOptions, Form};
use crate::error::{check_times, Error, Result};
use crate::jacobian::{jr_inv, Jacobian};
use crate::origin::relative;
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
    /// Smoothing `λ ≥ 0` (default 0) on `∫|Ω̇|² dt`, in s³ (see the [module docs](crate::fit)
    /// for the units; with [`FitOptions::energy`] torque, on `∫|τ|² dt`); or chosen by
    /// [`FitOptions::auto_smoothing`].
    pub smoothing: f64,
    /// Choose `λ` by generalised cross-validation (as scipy's `make_smoothing_spline` with
    /// `lam=None`; see the [module docs](crate::fit)); [`FitOptions::smoothing`] must then be 0. Needs at least
    /// 5 orientation samples and an order ≥ 3 (an order-2 curve has `Ω̇ = 0`).
    pub auto_smoothing: bool,
    /// What the smoothing term integrates (default [`Energy::Acceleration`]); the torque needs the
    /// local form.
    pub energy: Energy,
    /// Body angular-velocity samples `ω_s` (rad/s), e.g. from a gyroscope: at the sample times,
    /// or at [`FitOptions::gyro_times`].
    pub angular_velocities: Option<&'a [Vec3]>,
    /// Times of the gyro samples when they are not the orientation samples' (an IMU at its own
    /// rate; finite, non-decreasing, inside the knots' domain, one per angular velocity).
    pub gyro_times: Option<&'a [f64]>,
    /// Estimate a constant gyro bias `b` (rad/s): the gyro residuals become `ω_s − b − Ω(t_s)`;
    /// `b` is reported in [`FitReport::gyro_bias`] (needs angular velocities).
    pub estimate_gyro_bias: bool,
    /// Robust loss on each orientation sample's residual (default [`Loss::Linear`]).
    pub loss: Loss,
    /// The loss's scale `C` (radians, > 0; default 1): residuals of norm below `C` count as
    /// squares, larger ones less.
    pub loss_scale: f64,
    /// Return the curve (with `converged = false`) when the iteration stops before the
    /// tolerance; by default that is [`Error::FitNoConvergence`] carrying the report.
    pub allow_unconverged: bool,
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
            auto_smoothing: false,
            energy: Energy::Acceleration,
            angular_velocities: None,
            gyro_times: None,
            estimate_gyro_bias: false,
            loss: Loss::Linear,
            loss_scale: 1.0,
            allow_unconverged: false,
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
    /// Whether the relative cost decrease fell below the tolerance (or a step moved no control
    /// by more than 1e-14 rad: exact data).
    pub converged: bool,
    /// Final cost `E`.
    pub cost: f64,
    /// RMS orientation residual `sqrt(Σ w_s |Log(q(t_s)⁻¹ y_s)|² / Σ w_s)`, radians.
    pub rms_orientation: f64,
    /// RMS angular-velocity residual `sqrt(mean |Ω(t_s) + b − ω_s|²)`, rad/s (0 without gyro
    /// samples).
    pub rms_angular_velocity: f64,
    /// The estimated constant gyro bias `b` (rad/s, body frame; zero unless
    /// [`FitOptions::estimate_gyro_bias`]).
    pub gyro_bias: Vec3,
    /// The smoothing weight `λ` used (s³ for the acceleration): the given one, or the one chosen
    /// by [`FitOptions::auto_smoothing`].
    pub smoothing: f64,
    /// The effective degrees of freedom `tr H` of the fit (the hat matrix of the problem
    /// linearised at the result: see the [module docs](crate::fit)); at `λ = 0` the number of scalar
    /// unknowns `N` (taken, not computed).
    pub effective_dof: f64,
    /// The generalised cross-validation score `m · RSS / (m − tr H)²` at the result (`m` the
    /// scalar data residuals, `RSS` their weighted squares; `+∞` when `m ≤ tr H`).
    pub gcv: f64,
}

/// A robust loss `ρ` on a sample's squared residual, as `scipy.optimize.least_squares` defines
/// it: the sample costs `C² ρ(w|r|²/C²)` (`r` its 3-vector orientation residual, `C` the
/// [`FitOptions::loss_scale`]) in place of `w|r|²`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Loss {
    /// `ρ(z) = z`: least squares.
    #[default]
    Linear,
    /// `ρ(z) = z` for `z ≤ 1`, `2√z − 1` beyond.
    Huber,
    /// `ρ(z) = ln(1 + z)`.
    Cauchy,
}

impl Loss {
    /// `(ρ(z), ρ'(z))`.
    pub fn rho(self, z: f64) -> (f64, f64) {
        match self {
            Loss::Linear => (z, 1.0),
            Loss::Huber if z <= 1.0 => (z, 1.0),
            Loss::Huber => {
                let r = z.sqrt();
                (2.0 * r - 1.0, 1.0 / r)
            }
            Loss::Cauchy => (z.ln_1p(), 1.0 / (1.0 + z)),
        }
    }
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
    if opts.smoothing > 0.0 || opts.auto_smoothing {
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
    loss: Loss,
    /// the loss scale squared, C²
    c2: f64,
    gyro: Option<&'a [Vec3]>,
    gyro_times: &'a [f64],
    bias: bool,
    g2: f64,
    energy: Energy,
    /// the smoothing term's quadrature nodes with the basis rows there (none without smoothing)
    nodes: NodeRows,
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
    ///
    /// Far-off absolute times (Unix seconds) are fitted relative to the first one and the curve's
    /// knots measured from it ([`KnotBasis::with_origin`]): the result is the fit of the relative
    /// times, exactly.
    pub fn fit(
        times: &[f64],
        rotations: &[Quat],
        knots: FitKnots<'_>,
        opts: &FitOptions<'_>,
    ) -> Result<(Self, FitReport)> {
        let given = match knots {
            FitKnots::Knots(kn) => kn,
            FitKnots::NumControl(_) => &[],
        };
        crate::origin::solve_relative(times, &[given, opts.gyro_times.unwrap_or(&[])], |ts, t0| {
            if t0 == 0.0 {
                return Self::fit_relative(ts, rotations, knots, opts);
            }
            let (kn, gt) = (relative(given, t0), opts.gyro_times.map(|g| relative(g, t0)));
            let knots = if let FitKnots::Knots(_) = knots { FitKnots::Knots(&kn) } else { knots };
            Self::fit_relative(ts, rotations, knots, &FitOptions { gyro_times: gt.as_deref(), ..*opts })
        })
    }

    /// [`fit`](Self::fit) on the times as given.
    fn fit_relative(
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
        let smoothed = opts.smoothing > 0.0 || opts.auto_smoothing;
        if times.len() < n && !smoothed && opts.angular_velocities.is_none() {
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
        if opts.auto_smoothing {
            if opts.smoothing != 0.0 {
                return Err(Error::InvalidValue { arg: "smoothing", index: None, reason: "give a value or auto_smoothing, not both" });
            }
            if times.len() < GCV_MIN_SAMPLES {
                return Err(Error::TooFew { arg: "times", got: times.len(), need: GCV_MIN_SAMPLES });
            }
            if k < 3 {
                return Err(Error::InvalidValue { arg: "smoothing", index: None, reason: "auto needs order >= 3 (an order-2 curve has no angular acceleration to smooth)" });
            }
        }
        if !(opts.gyro_weight >= 0.0) || !opts.gyro_weight.is_finite() {
            return Err(Error::InvalidValue { arg: "gyro_weight", index: None, reason: "must be finite and >= 0" });
        }
        let mut gyro = opts.angular_velocities;
        if let Some(g) = gyro {
            if g.len() != opts.gyro_times.unwrap_or(times).len() {
                return Err(Error::WrongCount { arg: "angular_velocities", got: g.len(), expected: opts.gyro_times.unwrap_or(times).len() });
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
        let nodes = smoothing_nodes(&basis, opts)?;
        let gyro_times = check_gyro_and_loss(&basis, times, opts)?;
        let pb = Problem {
            times,
            ys,
            w,
            loss: opts.loss,
            c2: opts.loss_scale * opts.loss_scale,
            gyro,
            gyro_times,
            bias: opts.estimate_gyro_bias,
            g2: opts.gyro_weight * opts.gyro_weight,
            energy: opts.energy,
            nodes,
        };
        let start = greville_start(&basis, times, &pb.ys);
        let plain = CurveOptions { keep_signs: true, ..Default::default() };
        let state = (start.clone(), CumulativeCurve::from_rotations(basis.clone(), &start, plain)?, Vec3::ZERO);
        let (state, lambda, rounds) = if opts.auto_smoothing {
            choose_smoothing(&basis, &pb, state, opts)?
        } else {
            (state, opts.smoothing, 0)
        };
        let fit = Fit { basis: &basis, pb: &pb, lambda };
        let (state, done) = least_squares(&fit, state, opts.max_iterations, opts.tolerance)?;
        let (effective_dof, gcv) = fit.hat(&state);
        let (controls, _, bias) = state;
        let (e, eo, eg) = done.cost;
        let wsum: f64 = pb.w.iter().sum();
        let report = FitReport {
            iterations: rounds + done.iterations,
            converged: done.converged,
            cost: e,
            rms_orientation: if wsum > 0.0 { (eo / wsum).sqrt() } else { 0.0 },
            rms_angular_velocity: if pb.gyro.is_some() { (eg / pb.gyro_times.len().max(1) as f64).sqrt() } else { 0.0 },
            gyro_bias: bias,
            smoothing: lambda,
            effective_dof,
            gcv,
        };
        if !report.converged && !opts.allow_unconverged {
            return Err(Error::FitNoConvergence(Box::new(report)));
        }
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

/// The smoothing term's quadrature nodes on every knot span of `basis` (none without smoothing),
/// after checking the energy: a positive-definite inertia, and the local form for the torque
/// (the fit runs on the stored form, whose body frame the global form's is not).
fn smoothing_nodes(basis: &KnotBasis, opts: &FitOptions<'_>) -> Result<NodeRows> {
    opts.energy.check()?;
    if matches!(opts.energy, Energy::Torque(_)) && opts.curve.form == Form::Global {
        return Err(Error::InvalidValue { arg: "inertia", index: None, reason: "torque smoothing needs the local form" });
    }
    let points = opts.energy.points_per_span(basis.order());
    let nodes = if opts.smoothing > 0.0 || opts.auto_smoothing { span_nodes(&basis.breakpoints(), points) } else { Vec::new() };
    Ok(NodeRows::new(basis, nodes))
}

/// The gyro sample times (the orientation samples' unless [`FitOptions::gyro_times`]), after
/// checking them, the bias option and the loss scale.
fn check_gyro_and_loss<'a>(basis: &KnotBasis, times: &'a [f64], opts: &FitOptions<'a>) -> Result<&'a [f64]> {
    if !(opts.loss_scale > 0.0) || !opts.loss_scale.is_finite() {
        return Err(Error::InvalidValue { arg: "loss_scale", index: None, reason: "must be finite and > 0" });
    }
    if opts.angular_velocities.is_none() {
        if opts.gyro_times.is_some() {
            return Err(Error::InvalidValue { arg: "gyro_times", index: None, reason: "needs angular_velocities" });
        }
        if opts.estimate_gyro_bias {
            return Err(Error::InvalidValue { arg: "estimate_gyro_bias", index: None, reason: "needs angular_velocities" });
        }
    }
    if opts.estimate_gyro_bias && opts.curve.form == Form::Global {
        // the stored form's rates are −R(q)Ω: a constant body bias would not be constant there
        return Err(Error::InvalidValue { arg: "estimate_gyro_bias", index: None, reason: "needs the local form" });
    }
    let Some(gt) = opts.gyro_times else { return Ok(times) };
    check_times("gyro_times", gt, false)?;
    let (a, e) = basis.domain();
    if let Some(i) = gt.iter().position(|&t| t < a || t > e) {
        return Err(Error::OutOfDomain { arg: "gyro_times", index: i, t: gt[i], start: a, end: e });
    }
    Ok(gt)
}

/// Cost and its parts: (E, Σ w|r|², Σ|Ω + b − ω|²), `E = Σ C²ρ(w|r|²/C²) + g² Σ|Ω + b − ω|² +
/// λ·energy`.
fn cost(c: &BSpline, bias: Vec3, pb: &Problem, lambda: f64) -> (f64, f64, f64) {
    let es = if lambda > 0.0 { energy_sum(c, &pb.energy, &pb.nodes.nodes) } else { 0.0 };
    let (erob, eo, eg) = data_cost(c, bias, pb);
    (erob + pb.g2 * eg + lambda * es, eo, eg)
}

/// The data part of [`cost`]: (Σ C²ρ(w|r|²/C²), Σ w|r|², Σ|Ω + b − ω|²).
fn data_cost(c: &BSpline, bias: Vec3, pb: &Problem) -> (f64, f64, f64) {
    let (mut eo, mut erob, mut eg) = (0.0, 0.0, 0.0);
    let mut hint = 0;
    for (s, &t) in pb.times.iter().enumerate() {
        let q = c.eval_in_domain(t, &mut hint);
        let z = pb.w[s] * (q.conj() * pb.ys[s]).to_rotation_vector().norm_squared();
        eo += z;
        erob += if pb.loss == Loss::Linear { z } else { pb.c2 * pb.loss.rho(z / pb.c2).0 };
    }
    if let Some(g) = pb.gyro {
        let mut hint = 0;
        for (s, &t) in pb.gyro_times.iter().enumerate() {
            eg += (c.kinematics_in_domain(t, 1, &mut hint).omega + bias - g[s]).norm_squared();
        }
    }
    (erob, eo, eg)
}

/// The fit as a least-squares problem for the solver: the state is the control rotations with
/// their curve.
struct Fit<'a, 'p> {
    basis: &'a KnotBasis,
    pb: &'a Problem<'p>,
    /// the smoothing weight λ
    lambda: f64,
}

/// The fit's point: the control rotations, their curve and the gyro bias.
type FitState = (Vec<Quat>, BSpline, Vec3);

impl LeastSquares for Fit<'_, '_> {
    type State = FitState;

    fn unknowns(&self) -> usize {
        self.basis.num_controls()
    }

    fn bandwidth(&self) -> usize {
        self.basis.order() - 1
    }

    fn has_border(&self) -> bool {
        self.pb.bias
    }

    fn cost(&self, st: &Self::State) -> (f64, f64, f64) {
        cost(&st.1, st.2, self.pb, self.lambda)
    }

    fn retract(&self, st: &Self::State, delta: &[Vec3]) -> Result<Self::State> {
        let un: Vec<Quat> = st.0.iter().zip(delta).map(|(q, d)| *q * Quat::from_rotation_vector(*d)).collect();
        let plain = CurveOptions { keep_signs: true, ..Default::default() };
        let cn = CumulativeCurve::from_rotations(self.basis.clone(), &un, plain)?;
        let bias = if self.pb.bias { st.2 + delta[un.len()] } else { st.2 };
        Ok((un, cn, bias))
    }

    /// The residual blocks: per sample `√w_s Log(q(t_s)⁻¹ y_s)` with `dr = −J_l⁻¹(r) dθ`, its
    /// weight `w_s ρ'(w_s|r|²/C²)` (iteratively reweighted least squares: the gradient of the
    /// robust cost exactly, its Hessian without the `ρ''` term, as Ceres does for `ρ'' < 0`); per
    /// gyro sample `g (ω_s − b − Ω(t_s))` (the bias `b` the border unknown); per quadrature node
    /// `√(λ W_q) r(t_q)` (`r = Ω̇` or `τ`, [`crate::energy`]).
    /// (The data blocks into `ne`, the energy blocks into their own matrix, then added.)
    fn normal_equations(&self, st: &Self::State, ne: &mut NormalEquations) {
        self.add_data(st, ne);
        if self.lambda > 0.0 {
            ne.absorb(&self.energy_part(st, self.lambda));
        }
    }
}

impl Fit<'_, '_> {
    /// The data blocks of [`LeastSquares::normal_equations`]: orientation and gyro samples.
    fn add_data(&self, st: &FitState, ne: &mut NormalEquations) {
        let (pb, curve) = (self.pb, &st.1);
        let mut jac = Jacobian::default();
        let mut a = [m3::ZERO; 16];
        let mut hint = 0;
        for (s, &t) in pb.times.iter().enumerate() {
            if pb.w[s] == 0.0 {
                continue;
            }
            let q = curve.jacobian_in::<0>(t, &mut hint, &mut jac);
            let r = (q.conj() * pb.ys[s]).to_rotation_vector();
            // dr = −J_l⁻¹(r) dθ ; J_l⁻¹ = J_r⁻¹ᵀ
            let th = 0.5 * r.norm();
            let jl = m3::transpose(&jr_inv(r.normalized_or_zero(), th));
            let cnt = jac.blocks.len();
            for (ai, b) in jac.blocks.iter().enumerate() {
                a[ai] = m3::mul(&jl, &b[0]);
            }
            let irls = if pb.loss == Loss::Linear { 1.0 } else { pb.loss.rho(pb.w[s] * r.norm_squared() / pb.c2).1 };
            ne.add(jac.first, &a[..cnt], r, pb.w[s] * irls);
        }
        if let Some(g) = pb.gyro {
            let (mut hint, mut hint_k) = (0, 0);
            for (s, &t) in pb.gyro_times.iter().enumerate() {
                curve.jacobian_in::<1>(t, &mut hint, &mut jac);
                let omega = curve.kinematics_in_domain(t, 1, &mut hint_k).omega;
                for (ai, b) in jac.blocks.iter().enumerate() {
                    a[ai] = b[1];
                }
                ne.add_bordered(jac.first, &a[..jac.blocks.len()], &m3::diag(1.0), g[s] - st.2 - omega, pb.g2);
            }
        }
    }

    /// The energy blocks of [`LeastSquares::normal_equations`] at weight `lambda` (none at 0).
    fn add_energy(&self, st: &FitState, ne: &mut NormalEquations, lambda: f64) {
        if lambda > 0.0 {
            let mut a = [m3::ZERO; 16];
            // residual r + B δ: the model e − A δ with A = −B
            for_each_residual(&st.1, &self.pb.energy, &self.pb.nodes, |first, b, r, w, _| {
                for (ai, bi) in b.iter().enumerate() {
                    a[ai] = m3::scale(bi, -1.0);
                }
                ne.add(first, &a[..b.len()], r, lambda * w);
            });
        }
    }

    /// The energy blocks at weight `lambda` in normal equations of their own.
    fn energy_part(&self, st: &FitState, lambda: f64) -> NormalEquations {
        let mut energy = NormalEquations::new(self.unknowns(), self.bandwidth(), false);
        self.add_energy(st, &mut energy, lambda);
        energy
    }

    /// The problem linearised at `st`: its data and (unit-weight) energy normal equations.
    fn linearised(&self, st: &FitState) -> (NormalEquations, NormalEquations) {
        let mut data = NormalEquations::new(self.unknowns(), self.bandwidth(), self.pb.bias);
        self.add_data(st, &mut data);
        (data, self.energy_part(st, 1.0))
    }

    /// `N`, the scalar unknowns, and `m`, the scalar data residuals (3 per orientation sample
    /// of non-zero weight, 3 per gyro sample with a non-zero gyro weight).
    fn counts(&self) -> (usize, usize) {
        let n = 3 * self.unknowns() + if self.pb.bias { 3 } else { 0 };
        let gyro = if self.pb.gyro.is_some() && self.pb.g2 > 0.0 { self.pb.gyro_times.len() } else { 0 };
        (n, 3 * (self.pb.w.iter().filter(|&&w| w > 0.0).count() + gyro))
    }

    /// `(tr H, GCV)` at `st`, a solution for `self.lambda` (see [`crate::solve::gcv`]; with a
    /// robust loss the data blocks carry their IRLS weights there). At `λ = 0`, `tr H = N`
    /// (the data determine every unknown) and only the residual sum is computed.
    fn hat(&self, st: &FitState) -> (f64, f64) {
        let (n, m) = self.counts();
        let (dof, rss) = if self.lambda > 0.0 {
            let (data, energy) = self.linearised(st);
            let model = LinearModel { data: &data, energy: &energy, unknowns: n, residuals: m };
            let p = model.at(self.lambda);
            (p.dof, data.weighted_squares())
        } else {
            let mut data = NormalEquations::new(self.unknowns(), self.bandwidth(), self.pb.bias);
            self.add_data(st, &mut data);
            (n as f64, data.weighted_squares())
        };
        let gcv = if (m as f64) > dof { m as f64 * rss / ((m as f64 - dof) * (m as f64 - dof)) } else { f64::INFINITY };
        (dof, gcv)
    }
}

/// Orientation samples that [`FitOptions::auto_smoothing`] needs at least (as scipy's
/// `make_smoothing_spline`).
const GCV_MIN_SAMPLES: usize = 5;
/// Gauss–Newton rounds of [`choose_smoothing`] at most.
const GCV_ROUNDS: usize = 8;
/// Decades below `s = tr A / tr P` (at the start) where the search starts: `λ/s` is about
/// `(b/h)⁴` for a smoothing length `b` on knots `h` apart (equivalent-kernel scaling), so `10⁻⁸ s`
/// smooths over 1% of a knot span, where no smoothing is left to choose (and below which the
/// trace of the near-singular `M⁻¹` loses its digits). The top is `s n⁴` (`n` controls): `b` the
/// whole domain, where only the energy's null space (constant rates) is left.
const GCV_BELOW: f64 = 8.0;

/// `λ` by generalised cross-validation, and the point it was chosen at: Gauss–Newton rounds, each
/// linearising the problem at the current point, choosing `λ` as the minimiser of the linear
/// model's GCV score ([`LinearModel`]: one band factorisation, selected inverse and solve per
/// trial `λ`) and taking that model's step at that `λ` (halved up to 4 times until the cost at
/// `λ` does not grow; if none does, Levenberg–Marquardt at `λ` moves the point instead), until
/// `λ` moves by less than 0.01 decades and the step lowers the cost by less than `10⁻⁶`
/// (relative), or [`GCV_ROUNDS`] rounds. At its end `λ` is the minimiser of the score linearised
/// at (nearly) its own solution, which [`BSpline::fit`] then polishes. The range is relative to
/// the data, so that `λ` scales with them: time scaled by `c` scales it by `c³` (acceleration). Returns the point, `λ` and the rounds
/// (counted as iterations). The search covers `[10⁻⁸ s, s n⁴]`, `s = tr A / tr P` at the start
/// ([`GCV_BELOW`]).
fn choose_smoothing(
    basis: &KnotBasis,
    pb: &Problem<'_>,
    mut st: FitState,
    opts: &FitOptions<'_>,
) -> Result<(FitState, f64, usize)> {
    let probe = Fit { basis, pb, lambda: 0.0 };
    let (n, m) = probe.counts();
    let mut range: Option<(f64, f64)> = None;
    let mut prev: Option<f64> = None;
    let mut lambda = 0.0;
    let mut rounds = 0;
    while rounds < GCV_ROUNDS {
        rounds += 1;
        let (data, energy) = probe.linearised(&st);
        let model = LinearModel { data: &data, energy: &energy, unknowns: n, residuals: m };
        let (lo, hi) = match range {
            Some(r) => r,
            None => {
                let s = model.scale();
                if !s.is_finite() {
                    return Err(Error::InvalidValue { arg: "smoothing", index: None, reason: "auto: the data or the energy term is zero at the start" });
                }
                let r = (s.log10() - GCV_BELOW, s.log10() + 4.0 * (probe.unknowns().max(10) as f64).log10());
                range = Some(r);
                r
            }
        };
        let pt = match prev {
            None => model.minimise(lo, hi),
            Some(x) => model.minimise_near(x, lo, hi),
        };
        let Some(pt) = pt else {
            return Err(Error::NoConvergence { what: "smoothing='auto' (no finite GCV score)", iterations: rounds, residual: f64::NAN });
        };
        lambda = pt.lambda;
        let fit = Fit { basis, pb, lambda };
        // the cost at `st`: from the assembled sums for least squares (Σ w|e|² of the data, of
        // the energy at unit weight), evaluated for a robust loss
        let c0 = if pb.loss == Loss::Linear { data.weighted_squares() + lambda * energy.weighted_squares() } else { fit.cost(&st).0 };
        let mut moved = None;
        let mut t = 1.0;
        for _ in 0..5 {
            let step: Vec<Vec3> = pt.delta.iter().map(|d| *d * t).collect();
            let next = fit.retract(&st, &step)?;
            let c = fit.cost(&next).0;
            if c.is_finite() && c <= c0 {
                moved = Some((next, c));
                break;
            }
            t *= 0.5;
        }
        let (next, c) = match moved {
            Some(x) => x,
            None => {
                let (next, rep) = least_squares(&fit, st.clone(), opts.max_iterations, 1e-6)?;
                rounds += rep.iterations;
                (next, rep.cost.0)
            }
        };
        let x = lambda.log10();
        let settled = prev.is_some_and(|p| (p - x).abs() < 0.01) && (c0 - c) <= 1e-6 * c0;
        st = next;
        prev = Some(x);
        if settled {
            break;
        }
    }
    Ok((st, lambda, rounds))
}

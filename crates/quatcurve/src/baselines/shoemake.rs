//! Shoemake's slerp de Casteljau Bézier curve and his spline through keyframes (baselines).

use super::jet::{Jet, QJet};
use super::{check_end_step, check_keyframes, segment_parameter, to_kinematics, EndRates, Segments};
use crate::basis::phantoms::reflected_ends;
use crate::curve::{normalize_rotations, Curve, CurveOptions, Extrapolate, Kinematics};
use crate::error::{Error, Result};
use crate::quat::Quat;

/// The default shortening of the spline's inner control points: `a_n ← slerp(q_n, a_n, 1/3)`.
/// Sources differ (Shoemake 1985 prints the unshortened `a_n`; most implementations use 1/3).
pub const DEFAULT_SHORTENING: f64 = 1.0 / 3.0;

/// `Double(p, q) = 2(p·q)q − p`: the reflection of `p` through `q` on S³.
pub fn double(p: Quat, q: Quat) -> Quat {
    q * (2.0 * p.dot(q)) - p
}

/// `Bisect(p, q) = (p + q)/|p + q|`: the S³ midpoint (`p` if `p = −q`).
pub fn bisect(p: Quat, q: Quat) -> Quat {
    (p + q).try_normalize().unwrap_or(p)
}

/// de Casteljau with slerp over constant control rotations, at parameter jet `u`.
fn de_casteljau(ctrl: &[Quat], u: Jet) -> QJet {
    let mut pts: [QJet; 16] = [QJet::default(); 16];
    let m = ctrl.len();
    let mut heap;
    let pts: &mut [QJet] = if m <= 16 {
        &mut pts[..m]
    } else {
        heap = vec![QJet::default(); m];
        &mut heap
    };
    for (p, q) in pts.iter_mut().zip(ctrl) {
        *p = QJet::cst(*q);
    }
    for level in 1..m {
        for i in 0..m - level {
            pts[i] = QJet::slerp(pts[i], pts[i + 1], u);
        }
    }
    pts[0]
}

/// Shoemake's (1985) Bézier quaternion curve: de Casteljau's algorithm with slerp,
/// `b_i^r(u) = slerp(b_i^{r−1}, b_{i+1}^{r−1}, u)`, `q(t) = b_0^n(u)`, `u = (t − t0)/(t1 − t0)`.
///
/// A **baseline** (not cumulative). Any number ≥ 2 of control rotations; derivatives exact (see
/// the [module docs](super)). Unlike the cumulative Bézier it is symmetric under time reversal.
///
/// ```
/// use quatcurve::baselines::SlerpBezier;
/// use quatcurve::{Curve, Quat, Vec3};
/// let q: Vec<Quat> = [0.0, 0.4, 0.9, 1.2].iter()
///     .map(|&a| Quat::from_rotation_vector(Vec3::new(0.0, 0.0, a))).collect();
/// let c = SlerpBezier::new(&q, (0.0, 1.0), Default::default()).unwrap();
/// // about one axis it is exp of the scalar Bézier, like ours: angle (0 + 1.2 + 2.7 + 1.2)/8
/// assert!((c.eval(0.5).unwrap().to_rotation_vector().z - 0.6375).abs() < 1e-14);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct SlerpBezier {
    controls: Vec<Quat>,
    times: [f64; 2],
    extrapolate: Extrapolate,
}

impl SlerpBezier {
    /// Control rotations `b_0..b_n` (normalised; sign-aligned unless `opts.keep_signs`) over
    /// `times = (t0, t1)`, `t0 < t1`. `opts.form` has no effect (slerp is frame-free).
    pub fn new(rotations: &[Quat], times: (f64, f64), opts: CurveOptions) -> Result<Self> {
        if rotations.len() < 2 {
            return Err(Error::TooFew { arg: "rotations", got: rotations.len(), need: 2 });
        }
        super::check_keyframes(&[times.0, times.1], 2)?;
        let controls = normalize_rotations("rotations", rotations, opts.keep_signs)?;
        Ok(SlerpBezier { controls, times: [times.0, times.1], extrapolate: opts.extrapolate })
    }

    /// The control rotations as used.
    pub fn control_rotations(&self) -> &[Quat] {
        &self.controls
    }

    /// Sets what happens outside the domain.
    pub fn with_extrapolate(mut self, e: Extrapolate) -> Self {
        self.extrapolate = e;
        self
    }
}

impl Curve for SlerpBezier {
    fn domain(&self) -> (f64, f64) {
        (self.times[0], self.times[1])
    }
    /// de Casteljau's triangle of slerps: `n(n+1)/2` of them per point.
    fn work_per_point(&self) -> usize {
        let n = self.controls.len();
        n.saturating_mul(n + 1) / 2
    }
    fn extrapolate(&self) -> Extrapolate {
        self.extrapolate
    }
    fn kinematics_in_domain(&self, t: f64, order: usize, _hint: &mut usize) -> Kinematics {
        let u = segment_parameter(self.times[0], self.times[1], t);
        to_kinematics(de_casteljau(&self.controls, u), order)
    }
}

/// Shoemake's (1985) spline through keyframes `q_0..q_n` at `t_0 < … < t_n`: on `[t_i, t_{i+1}]`
/// the cubic [`SlerpBezier`] `(q_i, a_i, b_{i+1}, q_{i+1})` with
///
/// `a_i = slerp(q_i, Bisect(Double(q_{i−1}, q_i), q_{i+1}), s)`, `b_i = Double(a_i, q_i)`,
///
/// `s` the shortening (default [`DEFAULT_SHORTENING`] = 1/3; `s = 1` is the unshortened form).
/// Ends use reflected phantoms `q_{−1} = Double(q_1, q_0)`, `q_{n+1} = Double(q_{n−1}, q_n)`, so
/// `a_0 = slerp(q_0, q_1, s)`. C¹ at uniform keyframe times; the angular acceleration jumps at
/// the keyframes. Tangents are not rescaled for non-uniform times (as in the original).
///
/// End rates ([`ShoemakeSpline::with_end_rates`]): the slerp Bézier of degree 3 leaves `b_0` with
/// S³ rate `3 log(b_0⁻¹ b_1)` per unit `u` (each of the three de Casteljau levels contributes one
/// `log(b_0⁻¹ b_1)`), so the physical body rate `Ω_0` (`q' = ½ q Ω`, segment length `h_0`) asks
/// for `a_0 = q_0 exp(h_0 Ω_0/6)`, and `Ω_n` at the end for `b_n = q_n exp(−h_{n−1} Ω_n/6)`
/// (S³ exp; in rotation vectors, `h Ω/3`).
///
/// ```
/// use quatcurve::baselines::ShoemakeSpline;
/// use quatcurve::{Curve, Quat, Vec3};
/// let q: Vec<Quat> = (0..4).map(|i| Quat::from_rotation_vector(Vec3::new(0.3 * i as f64, 0.1, 0.0))).collect();
/// let c = ShoemakeSpline::new(&[0.0, 1.0, 2.0, 3.0], &q, Default::default()).unwrap();
/// assert!(c.eval(2.0).unwrap().dot(q[2]) > 1.0 - 1e-14);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ShoemakeSpline {
    seg: Segments,
    segments: Vec<[Quat; 4]>,
    shortening: f64,
}

impl ShoemakeSpline {
    /// The spline with the default shortening 1/3.
    pub fn new(times: &[f64], rotations: &[Quat], opts: CurveOptions) -> Result<Self> {
        Self::with_shortening(times, rotations, DEFAULT_SHORTENING, opts)
    }

    /// The spline with shortening `s ∈ (0, 1]`.
    pub fn with_shortening(times: &[f64], rotations: &[Quat], shortening: f64, opts: CurveOptions) -> Result<Self> {
        Self::with_end_rates(times, rotations, shortening, EndRates::default(), opts)
    }

    /// The spline with shortening `s` and the body rates `rates` (rad/s) at the ends where given:
    /// the end segments' inner controls `a_0`, `b_n` are set from them (formula in the type's
    /// docs); the others as in [`ShoemakeSpline::with_shortening`]. An end rate that is not
    /// finite, or so fast that `|h Ω|/6 ≥ π`, is an error.
    pub fn with_end_rates(times: &[f64], rotations: &[Quat], shortening: f64, rates: EndRates, opts: CurveOptions) -> Result<Self> {
        check_keyframes(times, rotations.len())?;
        if !(shortening > 0.0 && shortening <= 1.0) {
            return Err(Error::InvalidValue { arg: "shortening", index: None, reason: "must be in (0, 1]" });
        }
        let q = normalize_rotations("rotations", rotations, opts.keep_signs)?;
        let n = q.len() - 1;
        // reflected phantoms q_{−1} = q_0 q_1⁻¹ q_0 (= Double(q_1, q_0)), likewise at the end
        let ext = reflected_ends(&q); // ext[i + 1] = q_i
        let prev = |i: usize| ext[i];
        let next = |i: usize| ext[i + 2];
        let mut a: Vec<Quat> = (0..=n)
            .map(|i| {
                let full = bisect(double(prev(i), q[i]), next(i));
                q[i].slerp(full, shortening).try_normalize().unwrap_or(q[i])
            })
            .collect();
        let mut b: Vec<Quat> = (0..=n).map(|i| double(a[i], q[i]).try_normalize().unwrap_or(q[i])).collect();
        if let Some(w) = rates.start {
            let v = w * ((times[1] - times[0]) / 6.0);
            check_end_step("start_rate", w, v)?;
            a[0] = q[0] * Quat::exp(v);
        }
        if let Some(w) = rates.end {
            let v = w * (-(times[n] - times[n - 1]) / 6.0);
            check_end_step("end_rate", w, v)?;
            b[n] = q[n] * Quat::exp(v);
        }
        let segments = (0..n).map(|i| [q[i], a[i], b[i + 1], q[i + 1]]).collect();
        Ok(ShoemakeSpline { seg: Segments { times: times.to_vec(), extrapolate: opts.extrapolate }, segments, shortening })
    }

    /// The control rotations `(q_i, a_i, b_{i+1}, q_{i+1})` of each segment.
    pub fn segments(&self) -> &[[Quat; 4]] {
        &self.segments
    }

    /// The shortening `s` used.
    pub fn shortening(&self) -> f64 {
        self.shortening
    }

    /// Sets what happens outside the domain.
    pub fn with_extrapolate(mut self, e: Extrapolate) -> Self {
        self.seg.extrapolate = e;
        self
    }
}

impl Curve for ShoemakeSpline {
    segments_curve_methods!();
    fn kinematics_in_domain(&self, t: f64, order: usize, hint: &mut usize) -> Kinematics {
        let (i, u) = self.seg.locate(t, hint);
        to_kinematics(de_casteljau(&self.segments[i], u), order)
    }
}

//! The one cumulative-form engine: value and derivatives of every cumulative curve.
//!
//! `q(t) = q_0 · Π_{i=1..n} exp(ω_i B̃_i(t))` with `ω_i = log(q_{i−1}⁻¹ q_i)` (local frame).
//! Factors before the active window are folded into the stored control rotation `q_{first−1}`;
//! the active ones are multiplied in, and the body angular velocity and its derivatives are
//! carried along by the recursion (S³ units, `w_j = ω_j`, `E_j = exp(β_j w_j)`,
//! `u = E_j⁻¹ ω_{j−1} E_j`, `a = E_j⁻¹ ω'_{j−1} E_j`):
//!
//! ```text
//! ω_j   = u + β'_j w_j
//! ω'_j  = a + 2β'_j (u × w_j) + β''_j w_j
//! ω''_j = E_j⁻¹ ω''_{j−1} E_j + 4β'_j (a × w_j) + 2β''_j (u × w_j) + 4β'_j² ((u × w_j) × w_j) + β'''_j w_j
//! ```
//!
//! (one step of it is `rate_step`, which the Jacobians reuse in the frame at `t`).
//! Public results are physical: `Ω = 2ω` (rad/s), `Ω̇ = 2ω'` (rad/s²), `Ω̈ = 2ω''` (rad/s³),
//! in the body frame. O(k) per point for `k` active factors, no allocation for `k ≤ 16`.
//! A [`Form::Global`] curve is stored as the local curve of its inverse (`to_stored_form` for
//! the constructors' inputs, `inverse_kinematics` for its results). Outside the domain the
//! [`Extrapolate`] setting applies (`resolve_time`).

use crate::basis::{ActiveSpan, CumulativeBasis, LaneSpans};
use crate::error::{Error, Result};
use crate::lanes::{Lanes, Quats, Vec3s};
use crate::quat::{Quat, Vec3};
use crate::trig::{sin_cos_lanes, sin_cos_lanes_small_first};

/// Which way the product of exponentials is written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Form {
    /// `q_0 · Π exp(ω_i B̃_i)`, `ω_i = log(q_{i−1}⁻¹ q_i)` (increments in the body frame).
    #[default]
    Local,
    /// `Π_{reversed} exp(ω_i B̃_i) · q_0`, `ω_i = log(q_i q_{i−1}⁻¹)` (increments in the world frame).
    Global,
}

/// What happens at a time `t` outside the domain `[a, b]` (for every curve and every evaluator:
/// `eval`, `kinematics`, the batch forms and the Jacobians).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Extrapolate {
    /// Return [`Error::OutOfDomain`] naming the argument `t` and the index of the first such time.
    #[default]
    Error,
    /// Hold the end orientation: `q` at the nearer end, all derivatives (and the Jacobians' rate
    /// blocks) zero.
    Clamp,
    /// Continue the end pieces: evaluate the formula of the end span (its basis polynomials, or
    /// for the baselines its slerp construction) at `t` itself, as scipy's `RotationSpline` does.
    /// Derivatives are exact there too, and the curve is as smooth across the domain end as
    /// inside its end span. Far out, the continued polynomials grow: this is for small overshoots.
    Extend,
    /// Periodic time: `t ↦ a + (t − a) mod (b − a)`, so `q(t)` and its derivatives are those at
    /// the wrapped time. That is only the time map: the curve is continuous across the period
    /// only if it is periodic (its ends and their derivatives agree, e.g. an interpolating
    /// spline with periodic end conditions).
    Wrap,
}

/// How rotations are read when a curve is built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CurveOptions {
    /// Local (default) or global form of the product.
    pub form: Form,
    /// What happens outside the domain: [`Extrapolate::Error`] (default), [`Extrapolate::Clamp`]
    /// (hold the end), [`Extrapolate::Extend`] (continue the end spans' polynomials) or
    /// [`Extrapolate::Wrap`] (periodic time).
    pub extrapolate: Extrapolate,
    /// Keep quaternion signs as given. By default each control rotation is flipped, if needed, so
    /// that `q_i · q_{i−1} ≥ 0` (the shorter way in SO(3)).
    pub keep_signs: bool,
}

/// Orientation and its physical body-frame derivatives at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematics {
    /// Unit quaternion `q(t)`.
    pub q: Quat,
    /// Body angular velocity `Ω = 2 q⁻¹ q'` (rad/s).
    pub omega: Vec3,
    /// Body angular acceleration `Ω̇` (rad/s²).
    pub alpha: Vec3,
    /// Body angular jerk `Ω̈` (rad/s³).
    pub jerk: Vec3,
}

impl Kinematics {
    /// The same motion in the world frame: `Ω_w = R Ω`, `Ω̇_w = R Ω̇`, `Ω̈_w = R(Ω̈ + Ω × Ω̇)`.
    pub fn to_world(&self) -> Kinematics {
        let r = |v| self.q.rotate(v);
        Kinematics {
            q: self.q,
            omega: r(self.omega),
            alpha: r(self.alpha),
            jerk: r(self.jerk + self.omega.cross(self.alpha)),
        }
    }

    /// From world-frame derivatives: `Ω = Rᵀ Ω_w`, `Ω̇ = Rᵀ Ω̇_w`, `Ω̈ = Rᵀ Ω̈_w − Ω × Ω̇`.
    pub fn from_world(q: Quat, omega_w: Vec3, alpha_w: Vec3, jerk_w: Vec3) -> Kinematics {
        let omega = q.rotate_inv(omega_w);
        let alpha = q.rotate_inv(alpha_w);
        Kinematics { q, omega, alpha, jerk: q.rotate_inv(jerk_w) - omega.cross(alpha) }
    }

    /// `d^k q / dt^k` of the unit quaternion for `k = 0..=3`, from `q' = q ω`, `ω = Ω/2`:
    /// `q'' = q(ω² + ω')`, `q''' = q(ω³ + 2ωω' + ω'ω + ω'')` (quaternion products).
    pub fn quat_derivative(&self, order: usize) -> Quat {
        let w = Quat::pure(self.omega * 0.5);
        let wd = Quat::pure(self.alpha * 0.5);
        let wdd = Quat::pure(self.jerk * 0.5);
        match order {
            0 => self.q,
            1 => self.q * w,
            2 => self.q * (w * w + wd),
            _ => self.q * (w * w * w + w * wd * 2.0 + wd * w + wdd),
        }
    }
}

/// A time-parametrised orientation curve. Every curve in the crate implements it: the cumulative
/// curves through [`CumulativeCurve`], and the comparison baselines.
pub trait Curve {
    /// The domain `(t_start, t_end)`.
    fn domain(&self) -> (f64, f64);

    /// What happens outside the domain.
    fn extrapolate(&self) -> Extrapolate;

    /// Kinematics up to `order` (0..=3; higher fields are zero) at `t` inside the domain, or
    /// outside it under [`Extrapolate::Extend`] (the end piece's formula continued: every curve of
    /// the crate supports it). `hint` carries span-search state between calls (start with 0).
    fn kinematics_in_domain(&self, t: f64, order: usize, hint: &mut usize) -> Kinematics;

    /// The times where the curve's pieces join, sorted, first and last the domain ends (default:
    /// just the ends). The curve is analytic between consecutive break points, which is what
    /// per-span quadrature and joint-continuity checks ([`crate::dynamics`]) rely on.
    fn breakpoints(&self) -> Vec<f64> {
        let (a, b) = self.domain();
        vec![a, b]
    }

    /// The highest derivative order the curve gives (default 3, as every curve of the crate; an
    /// adaptor over an outside function may give fewer). Measures that would ask for more adapt:
    /// [`crate::dynamics::joint_jumps`] takes one-sided differences instead.
    fn max_order(&self) -> usize {
        3
    }

    /// Rough work of one evaluation, in active factors (default 1; a cumulative curve: its
    /// basis' [`CumulativeBasis::max_active`]). Batch callers size their chunks by it, e.g. to
    /// check for interrupts every so much work rather than every so many points.
    fn work_per_point(&self) -> usize {
        1
    }

    /// Orientation at `t` inside the domain, or outside it under [`Extrapolate::Extend`] (may be
    /// faster than order-0 kinematics).
    fn eval_in_domain(&self, t: f64, hint: &mut usize) -> Quat {
        self.kinematics_in_domain(t, 0, hint).q
    }

    /// Checks `t` (index `index` of argument `t`) against the domain; returns the time to
    /// evaluate at and whether it was clamped (see [`Extrapolate`]).
    fn resolve_time(&self, t: f64, index: usize) -> Result<(f64, bool)> {
        resolve_time(self.domain(), self.extrapolate(), t, index)
    }

    /// Orientation `q(t)`.
    fn eval(&self, t: f64) -> Result<Quat> {
        let (t, _) = self.resolve_time(t, 0)?;
        Ok(self.eval_in_domain(t, &mut 0))
    }

    /// Orientation and physical body derivatives up to `order` (0..=3).
    fn kinematics(&self, t: f64, order: usize) -> Result<Kinematics> {
        check_order(order)?;
        let (t, clamped) = self.resolve_time(t, 0)?;
        let k = self.kinematics_in_domain(t, order, &mut 0);
        Ok(if clamped { Kinematics { q: k.q, ..Default::default() } } else { k })
    }

    /// Orientations at many times into `out` (same length). Sorted times cost amortised O(1)
    /// span search each; unsorted ones a binary search. Times are all checked before anything is
    /// written.
    fn eval_many(&self, ts: &[f64], out: &mut [Quat]) -> Result<()> {
        check_batch(self, ts, out.len())?;
        with_cpu_features(#[inline(always)] || eval_loop(self, ts, out));
        Ok(())
    }

    /// Kinematics up to `order` at many times into `out` (same length); see [`Curve::eval_many`].
    fn kinematics_many(&self, ts: &[f64], order: usize, out: &mut [Kinematics]) -> Result<()> {
        if ts.len() != out.len() {
            return Err(Error::WrongCount { arg: "out", got: out.len(), expected: ts.len() });
        }
        self.for_each_kinematics(ts, order, &mut |i, k| out[i] = *k)
    }

    /// Calls `f(i, kinematics(ts[i]))` for every time; the batch form bindings use to write
    /// straight into their own buffers. Times are all checked first.
    fn for_each_kinematics(&self, ts: &[f64], order: usize, f: &mut dyn FnMut(usize, &Kinematics)) -> Result<()> {
        check_order(order)?;
        check_batch(self, ts, ts.len())?;
        with_cpu_features(#[inline(always)] || kinematics_loop(self, ts, order, f));
        Ok(())
    }
}

// The default batch loops (curves other than the cumulative ones, which have their own lane
// kernel), run through `with_cpu_features`. Times are already checked.

#[inline(always)]
fn eval_loop<C: Curve + ?Sized>(c: &C, ts: &[f64], out: &mut [Quat]) {
    let (a, b) = c.domain();
    let mut hint = 0;
    for (o, &t) in out.iter_mut().zip(ts) {
        let tc = t.clamp(a, b);
        let t = if tc == t { t } else { outside(c, t).0 };
        *o = c.eval_in_domain(t, &mut hint);
    }
}

#[inline(always)]
fn kinematics_loop<C: Curve + ?Sized>(c: &C, ts: &[f64], order: usize, f: &mut dyn FnMut(usize, &Kinematics)) {
    let (a, b) = c.domain();
    let mut hint = 0;
    for (i, &t) in ts.iter().enumerate() {
        let tc = t.clamp(a, b);
        let (t, clamped) = if tc == t { (t, false) } else { outside(c, t) };
        let k = c.kinematics_in_domain(t, order, &mut hint);
        // Clamped times hold the end orientation with zero derivatives.
        f(i, &if clamped { Kinematics { q: k.q, ..Default::default() } } else { k });
    }
}

/// The batch loops' time outside the domain (already checked): resolved as [`resolve_time`] does.
#[cold]
#[inline(never)]
fn outside<C: Curve + ?Sized>(c: &C, t: f64) -> (f64, bool) {
    let (a, b) = c.domain();
    resolve_time((a, b), c.extrapolate(), t, 0).unwrap_or((t.clamp(a, b), true))
}

/// Runs `f` compiled for AVX2 + FMA when the CPU has them (checked at run time), for the
/// baseline target otherwise: the one place where the batch paths choose an instruction set.
/// `f` must be an `#[inline(always)]` closure and everything it calls `#[inline(always)]`, so the
/// whole batch loop is compiled into the AVX2 copy (a closure left to the inliner's judgement is
/// compiled once, for the baseline target, and only called from here). Results are
/// bit-identical either way: Rust never contracts `a*b + c` into an FMA, so only the instruction
/// encoding and vector width change.
#[inline(always)]
pub(crate) fn with_cpu_features<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        #[target_feature(enable = "avx2,fma")]
        fn avx2_fma<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        // SAFETY: the CPU has AVX2 and FMA (detected just above).
        return unsafe { avx2_fma(f) };
    }
    f()
}

/// Times per lane group of the batch kernel: four `f64` fill one AVX2 register (two SSE2 ones).
const LANES: usize = 4;

/// Checks `t` (index `index` of argument `t`) against `domain = (a, b)` under `extrapolate`:
/// inside, `Ok((t, false))`; outside, [`Extrapolate::Clamp`] gives `Ok((t.clamp(a, b), true))`,
/// [`Extrapolate::Extend`] `Ok((t, false))` (evaluate there), [`Extrapolate::Wrap`]
/// `Ok((wrap_time(t, a, b), false))`, and [`Extrapolate::Error`] the error. Shared by orientation
/// curves and position paths.
pub(crate) fn resolve_time(domain: (f64, f64), extrapolate: Extrapolate, t: f64, index: usize) -> Result<(f64, bool)> {
    if !t.is_finite() {
        return Err(Error::NonFinite { arg: "t", index });
    }
    let (a, b) = domain;
    if t >= a && t <= b {
        return Ok((t, false));
    }
    match extrapolate {
        Extrapolate::Clamp => Ok((t.clamp(a, b), true)),
        Extrapolate::Extend => Ok((t, false)),
        Extrapolate::Wrap => Ok((wrap_time(t, a, b), false)),
        Extrapolate::Error => Err(Error::OutOfDomain { arg: "t", index, t, start: a, end: b }),
    }
}

/// `a + (t − a) mod (b − a)` in `[a, b]` (the remainder taken non-negative; rounding kept inside).
/// Where `t − a` overflows (t and a far apart near the float range), the remainders of `t` and `a`
/// are taken first: both are exact, so their difference is `(t − a) mod (b − a)` up to one rounding.
pub(crate) fn wrap_time(t: f64, a: f64, b: f64) -> f64 {
    let len = b - a;
    if !(len > 0.0) {
        return a;
    }
    let mut d = t - a;
    if !d.is_finite() {
        d = t.rem_euclid(len) - a.rem_euclid(len);
    }
    (a + d.rem_euclid(len)).clamp(a, b)
}

/// Derivative orders are 0..=3 (argument `order`).
pub(crate) fn check_order(order: usize) -> Result<()> {
    check_derivative_order(order, 0, 3)
}

/// The check every evaluator makes of a derivative order: `order` (argument `"order"`) in
/// `min..=max`, else [`Error::OrderOutOfRange`]. Public for callers that validate once before a
/// batch (bindings: a rate alone is order 1..=3, kinematics 0..=3, global Jacobians 0..=2).
pub fn check_derivative_order(order: usize, min: usize, max: usize) -> Result<()> {
    if order < min || order > max {
        return Err(Error::OrderOutOfRange { arg: "order", got: order, min, max });
    }
    Ok(())
}

fn check_batch<C: Curve + ?Sized>(c: &C, ts: &[f64], out_len: usize) -> Result<()> {
    if ts.len() != out_len {
        return Err(Error::WrongCount { arg: "out", got: out_len, expected: ts.len() });
    }
    // Fast path: every time inside the domain (NaN fails the comparison). Only when that fails
    // is each time resolved, to name the first bad one or accept clamped ones.
    let (a, b) = c.domain();
    if ts.iter().fold(true, |ok, &t| ok & (t >= a) & (t <= b)) {
        return Ok(());
    }
    for (i, &t) in ts.iter().enumerate() {
        c.resolve_time(t, i)?;
    }
    Ok(())
}

/// Evaluates a curve over many times on all threads (feature `rayon`); same results as
/// [`Curve::eval_many`].
#[cfg(feature = "rayon")]
pub fn par_eval_many<C: Curve + Sync + ?Sized>(c: &C, ts: &[f64], out: &mut [Quat]) -> Result<()> {
    use rayon::prelude::*;
    check_batch(c, ts, out.len())?;
    const CHUNK: usize = 4096;
    out.par_chunks_mut(CHUNK).zip(ts.par_chunks(CHUNK)).for_each(|(o, t)| {
        let mut hint = 0;
        for (o, &t) in o.iter_mut().zip(t) {
            let (t, _) = c.resolve_time(t, 0).unwrap_or((t, false));
            *o = c.eval_in_domain(t, &mut hint);
        }
    });
    Ok(())
}

/// Kinematics over many times on all threads (feature `rayon`).
#[cfg(feature = "rayon")]
pub fn par_kinematics_many<C: Curve + Sync + ?Sized>(
    c: &C,
    ts: &[f64],
    order: usize,
    out: &mut [Kinematics],
) -> Result<()> {
    use rayon::prelude::*;
    check_order(order)?;
    check_batch(c, ts, out.len())?;
    const CHUNK: usize = 4096;
    out.par_chunks_mut(CHUNK).zip(ts.par_chunks(CHUNK)).for_each(|(o, t)| {
        let mut hint = 0;
        for (o, &t) in o.iter_mut().zip(t) {
            let (t, clamped) = c.resolve_time(t, 0).unwrap_or((t, false));
            let k = c.kinematics_in_domain(t, order, &mut hint);
            *o = if clamped { Kinematics { q: k.q, ..Default::default() } } else { k };
        }
    });
    Ok(())
}

/// One step of the rate recursion (S³ units, the [module docs](self)' formulas), lane by lane:
/// the rates `(ω_j, ω'_j, ω''_j)` after factor `j` with increment `w = ω_j` (stored, fixed) and
/// `b = [B̃_j, B̃'_j, B̃''_j, B̃'''_j]`, from the previous rates `u`, `a`, `e` *already expressed in
/// the frame they are added in* (the engine rotates them by `E_j⁻¹`; the Jacobians work in the
/// frame at `t`, where no rotation is needed):
/// `ω = u + β'w`, `ω' = a + 2β'(u × w) + β''w`,
/// `ω'' = e + 4β'(a × w) + 2β''(u × w) + 4β'²((u × w) × w) + β'''w`.
/// Orders above `ORDER` are passed through unchanged.
#[inline(always)]
fn rate_step_lanes<const ORDER: usize, const L: usize>(
    u: Vec3s<L>,
    a: Vec3s<L>,
    e: Vec3s<L>,
    w: Vec3s<L>,
    b: [Lanes<L>; 4],
) -> (Vec3s<L>, Vec3s<L>, Vec3s<L>) {
    let (b1, b2, b3) = (b[1], b[2], b[3]);
    let (mut wd, mut wdd) = (a, e);
    if ORDER >= 2 {
        let uxw = u.cross(w);
        if ORDER >= 3 {
            wdd = e + a.cross(w) * (4.0 * b1) + uxw * (2.0 * b2) + uxw.cross(w) * (4.0 * b1 * b1) + w * b3;
        }
        wd = a + uxw * (2.0 * b1) + w * b2;
    }
    (u + w * b1, wd, wdd)
}

/// [`rate_step_lanes`] at one point (the Jacobians' form).
#[inline(always)]
pub(crate) fn rate_step<const ORDER: usize>(u: Vec3, a: Vec3, e: Vec3, w: Vec3, b: [f64; 4]) -> (Vec3, Vec3, Vec3) {
    let one = |v: Vec3| Vec3s::<1>::from_fn(|_| v);
    let (w, wd, wdd) = rate_step_lanes::<ORDER, 1>(one(u), one(a), one(e), one(w), b.map(|x| Lanes([x])));
    (w.lane(0), wd.lane(0), wdd.lane(0))
}

/// [`rate_step_lanes`] from rest (`u = a = e = 0`): `(β'w, β''w, β'''w)` up to `ORDER`, zero above.
#[inline(always)]
fn rate_start<const ORDER: usize, const L: usize>(w: Vec3s<L>, b: [Lanes<L>; 4]) -> (Vec3s<L>, Vec3s<L>, Vec3s<L>) {
    let z = Vec3s::ZERO;
    (w * b[1], if ORDER >= 2 { w * b[2] } else { z }, if ORDER >= 3 { w * b[3] } else { z })
}

/// The local-form product and its body rates in S³ units (`q`, `ω`, `ω'`, `ω''`), lane by lane.
pub(crate) type LaneProduct<const L: usize> = (Quats<L>, Vec3s<L>, Vec3s<L>, Vec3s<L>);

/// A quaternion curve in cumulative form over any [`CumulativeBasis`].
///
/// Stores the control rotations `q_i` (sign-aligned; for [`Form::Global`] their inverses) and
/// each `ω_i` as a unit axis and an angle, computed once at construction: O(n) numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct CumulativeCurve<B> {
    basis: B,
    controls: Vec<Quat>,
    axes: Vec<Vec3>,
    angles: Vec<f64>,
    form: Form,
    extrapolate: Extrapolate,
}

/// Reads `rotations` as unit quaternions: normalised, non-zero, finite, sign-aligned unless asked
/// (each the short way from the one before). Errors name the first bad index. Large inputs are
/// normalised on two threads (see `threads`); the result is the same.
pub fn normalize_rotations(arg: &'static str, rotations: &[Quat], keep_signs: bool) -> Result<Vec<Quat>> {
    let mut out = vec![Quat::IDENTITY; rotations.len()];
    let (a, b) = crate::threads::for_halves(crate::threads::two_threads(rotations.len()), &mut out, |from, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            let (i, q) = (from + k, rotations[from + k]);
            if !q.is_finite() {
                return Err(Error::NonFinite { arg, index: i });
            }
            *o = q.try_normalize().ok_or(Error::ZeroQuaternion { arg, index: i })?;
        }
        Ok(())
    });
    a?;
    b?;
    if !keep_signs {
        for i in 1..out.len() {
            if out[i].dot(out[i - 1]) < 0.0 {
                out[i] = -out[i];
            }
        }
    }
    Ok(out)
}

impl<B: CumulativeBasis> CumulativeCurve<B> {
    /// The curve with control rotations `rotations` (`basis.num_controls()` of them, any
    /// non-zero norm: they are normalised) and `ω_i = log(q_{i−1}⁻¹ q_i)`.
    pub fn from_rotations(basis: B, rotations: &[Quat], opts: CurveOptions) -> Result<Self> {
        let need = basis.num_controls().max(1);
        if rotations.len() != need {
            return Err(if rotations.len() < need {
                Error::TooFew { arg: "rotations", got: rotations.len(), need }
            } else {
                Error::WrongCount { arg: "rotations", got: rotations.len(), expected: need }
            });
        }
        let qs = normalize_rotations("rotations", rotations, opts.keep_signs)?;
        let omegas: Vec<Vec3> = (1..qs.len())
            .map(|i| match opts.form {
                Form::Local => (qs[i - 1].conj() * qs[i]).log(),
                Form::Global => (qs[i] * qs[i - 1].conj()).log(),
            })
            .collect();
        Ok(Self::from_increments_unchecked(basis, &omegas, qs, opts))
    }

    /// The curve `q_0 · Π exp(ω_i B̃_i)` from its start rotation and increments `ω_i` (S³ units,
    /// any length: several turns are fine). With [`Form::Global`] the product is reversed.
    pub fn from_increments(basis: B, q0: Quat, omegas: &[Vec3], opts: CurveOptions) -> Result<Self> {
        let need = basis.num_controls().max(1);
        if omegas.len() + 1 != need {
            return Err(Error::WrongCount { arg: "omegas", got: omegas.len(), expected: need - 1 });
        }
        let q0 = normalize_rotations("q0", &[q0], true)?[0];
        if let Some(i) = omegas.iter().position(|w| !w.is_finite()) {
            return Err(Error::NonFinite { arg: "omegas", index: i });
        }
        let mut qs = Vec::with_capacity(need);
        qs.push(q0);
        for w in omegas {
            let p = *qs.last().unwrap();
            qs.push(match opts.form {
                Form::Local => p * Quat::exp(*w),
                Form::Global => Quat::exp(*w) * p,
            });
        }
        Ok(Self::from_increments_unchecked(basis, omegas, qs, opts))
    }

    pub(crate) fn from_increments_unchecked(basis: B, omegas: &[Vec3], qs: Vec<Quat>, opts: CurveOptions) -> Self {
        // Global: the curve of {q_i} is the inverse of the local curve of {q_i⁻¹}, whose
        // increments are log(q_{i-1} q_i⁻¹) = −ω_i^global.
        match opts.form {
            Form::Local => Self::from_local_form(basis, qs, omegas.iter().copied(), Form::Local, opts.extrapolate),
            Form::Global => {
                let inv = qs.iter().map(|q| q.conj()).collect();
                Self::from_local_form(basis, inv, omegas.iter().map(|w| -*w), Form::Global, opts.extrapolate)
            }
        }
    }

    /// Constructor internals: the curve that stores `controls` (`q_0 .. q_n`) and increments
    /// `omegas` (`ω_1 .. ω_n`, S³ units, kept as unit axis and angle) in local form, unchecked:
    /// for [`Form::Global`] they are the local form of the curve's inverse (solvers that work on
    /// the inverted keyframes hand theirs over directly).
    pub(crate) fn from_local_form(
        basis: B,
        controls: Vec<Quat>,
        omegas: impl Iterator<Item = Vec3>,
        form: Form,
        extrapolate: Extrapolate,
    ) -> Self {
        let n = controls.len();
        let (mut axes, mut angles) = (Vec::with_capacity(n), Vec::with_capacity(n));
        axes.push(Vec3::ZERO);
        angles.push(0.0);
        for w in omegas {
            let th = w.norm();
            axes.push(if th > 0.0 { w / th } else { Vec3::ZERO });
            angles.push(th);
        }
        CumulativeCurve { basis, controls, axes, angles, form, extrapolate }
    }

    /// Solver internals: a local-frame curve (default extrapolation) of stored data as
    /// [`CumulativeCurve::raw_parts`] returns it (one axis and angle per control, the first
    /// unused). The caller keeps it consistent, as for [`CumulativeCurve::raw_parts_mut`].
    pub(crate) fn solver_state(basis: B, controls: Vec<Quat>, axes: Vec<Vec3>, angles: Vec<f64>) -> Self {
        debug_assert!(axes.len() == controls.len() && angles.len() == controls.len());
        CumulativeCurve { basis, controls, axes, angles, form: Form::Local, extrapolate: Extrapolate::default() }
    }

    /// Engine internals for the Jacobians: stored controls (local form), unit axes and S³ angles.
    pub(crate) fn raw_parts(&self) -> (&[Quat], &[Vec3], &[f64]) {
        (&self.controls, &self.axes, &self.angles)
    }

    /// Solver internals: the stored local-form data to update in place. The caller keeps it
    /// consistent (unit axes; `q_{i−1} Exp(angle_i · axis_i) = q_i` as rotations).
    pub(crate) fn raw_parts_mut(&mut self) -> (&mut [Quat], &mut [Vec3], &mut [f64]) {
        (&mut self.controls, &mut self.axes, &mut self.angles)
    }

    /// The same stored data over another basis with the same controls and domain (a solver's
    /// tabulated basis swapped for the real one), in `form` (the data is the local form of the
    /// curve's inverse for [`Form::Global`]) with `extrapolate`.
    pub(crate) fn with_basis<C: CumulativeBasis>(self, basis: C, form: Form, extrapolate: Extrapolate) -> CumulativeCurve<C> {
        debug_assert_eq!(basis.num_controls(), self.basis.num_controls());
        CumulativeCurve { basis, controls: self.controls, axes: self.axes, angles: self.angles, form, extrapolate }
    }

    /// The basis.
    pub fn basis(&self) -> &B {
        &self.basis
    }

    /// The form the product is written in (local or global).
    pub fn form(&self) -> Form {
        self.form
    }

    /// Sets what happens outside the domain.
    pub fn with_extrapolate(mut self, e: Extrapolate) -> Self {
        self.extrapolate = e;
        self
    }

    /// The control rotations `q_0 .. q_n` as used (normalised, sign-aligned).
    pub fn control_rotations(&self) -> Vec<Quat> {
        match self.form {
            Form::Local => self.controls.clone(),
            Form::Global => self.controls.iter().map(|q| q.conj()).collect(),
        }
    }

    /// The increments `ω_1 .. ω_n` (S³ units) in the curve's frame.
    pub fn increments(&self) -> Vec<Vec3> {
        let sign = if self.form == Form::Global { -1.0 } else { 1.0 };
        (1..self.axes.len()).map(|i| self.axes[i] * (self.angles[i] * sign)).collect()
    }

    /// The orientation and body kinematics up to `ORDER` at one time, with a scratch row per
    /// active factor (the tiers of `basis::with_scratch`).
    #[inline(always)]
    fn kinematics_const<const ORDER: usize>(&self, t: f64, hint: &mut usize) -> Kinematics {
        crate::basis::scratch_tiers!(self.basis.max_active(), |rows| {
            let span = self.basis.locate(t, *hint);
            *hint = span;
            self.point::<ORDER>(span, t, rows)
        })
    }

    /// The kinematics at `t` in span `span`: the basis' scalar rows ([`CumulativeBasis::eval`]
    /// into `rows`, at least `max_active()` of them) folded by the lane kernel with one lane.
    #[inline(always)]
    fn point<const ORDER: usize>(&self, span: usize, t: f64, rows: &mut [[f64; 4]]) -> Kinematics {
        let ActiveSpan { first, count } = self.basis.eval(span, t, ORDER, rows);
        let p = self.fold_any::<1, ORDER>([first], count, |j| rows[j].map(|x| Lanes([x])));
        self.lane_kinematics::<1, ORDER>(&p, 0)
    }

    /// The batch kernel: `sink(i, kinematics(ts[i]))` for every time (already checked), [`LANES`]
    /// times at a time. Each time locates its span, the hint carried from time to time (sorted
    /// times cost amortised O(1) search, unsorted ones a binary search). A group of times in one
    /// span — nearly every group of sorted times — goes through the lane kernel
    /// ([`CumulativeCurve::product`]) with that span as one value, so each control, axis and angle
    /// is one load and a broadcast; a group across spans goes time by time through the one-lane
    /// path ([`CumulativeCurve::point`]), as does a last group shorter than [`LANES`]. Clamped
    /// times hold the end orientation with zero derivatives. No allocation for
    /// `max_active ≤ 16`.
    #[inline(always)]
    fn batch<const ORDER: usize>(&self, ts: &[f64], sink: &mut impl FnMut(usize, &Kinematics)) {
        const L: usize = LANES;
        let (a, b) = self.basis.domain();
        let m = self.basis.max_active();
        // One scratch for every basis (a runtime-sized slice, not one copy of the loop per size).
        let (mut scalar_stack, mut rows_stack) = ([[0.0f64; 4]; 16], [[Lanes::<L>::ZERO; 4]; 16]);
        let (mut scalar_heap, mut rows_heap) = (Vec::new(), Vec::new());
        let (scalar, rows): (&mut [[f64; 4]], &mut [[Lanes<L>; 4]]) = if m <= 16 {
            (&mut scalar_stack, &mut rows_stack)
        } else {
            scalar_heap.resize(m, [0.0; 4]);
            rows_heap.resize(m, [Lanes::ZERO; 4]);
            (&mut scalar_heap, &mut rows_heap)
        };
        let mut hint = 0;
        for (g, group) in ts.chunks(L).enumerate() {
            let (mut t, mut clamped, mut spans) = ([0.0; L], [false; L], [0; L]);
            for (l, &tl) in group.iter().enumerate() {
                (t[l], clamped[l]) = if tl >= a && tl <= b { (tl, false) } else { outside(self, tl) };
                hint = self.basis.locate(t[l], hint);
                spans[l] = hint;
            }
            // Clamped times hold the end orientation with zero derivatives.
            let held = |k: Kinematics, l: usize| if clamped[l] { Kinematics { q: k.q, ..Default::default() } } else { k };
            if group.len() == L && spans.iter().all(|&s| s == hint) {
                let p = self.product::<ORDER>(hint, Lanes(t), scalar, rows);
                for l in 0..L {
                    sink(g * L + l, &held(self.lane_kinematics::<L, ORDER>(&p, l), l));
                }
            } else {
                for l in 0..group.len() {
                    sink(g * L + l, &held(self.point::<ORDER>(spans[l], t[l], scalar), l));
                }
            }
        }
    }

    /// [`CumulativeCurve::batch`] with the order as a constant, compiled for the CPU's
    /// instruction set ([`with_cpu_features`]).
    fn batch_any(&self, ts: &[f64], order: usize, sink: &mut impl FnMut(usize, &Kinematics)) {
        match order {
            0 => with_cpu_features(#[inline(always)] || self.batch::<0>(ts, sink)),
            1 => with_cpu_features(#[inline(always)] || self.batch::<1>(ts, sink)),
            2 => with_cpu_features(#[inline(always)] || self.batch::<2>(ts, sink)),
            _ => with_cpu_features(#[inline(always)] || self.batch::<3>(ts, sink)),
        }
    }

    /// The product at [`LANES`] times `t` in one span `span`: the basis rows, then the fold.
    #[inline(always)]
    fn product<const ORDER: usize>(
        &self,
        span: usize,
        t: Lanes<LANES>,
        scalar: &mut [[f64; 4]],
        rows: &mut [[Lanes<LANES>; 4]],
    ) -> LaneProduct<LANES> {
        let LaneSpans { first, count } = self.basis.eval_lanes([span; LANES], t, ORDER, scalar, rows);
        self.fold_any::<LANES, ORDER>(first, count, |j| rows[j])
    }

    /// [`CumulativeCurve::fold`], with the window length a constant for the cubic bases' three
    /// factors (the factor loop unrolls) in optimised builds.
    #[inline(always)]
    pub(crate) fn fold_any<const L: usize, const ORDER: usize>(
        &self,
        first: [usize; L],
        count: usize,
        row: impl Fn(usize) -> [Lanes<L>; 4],
    ) -> LaneProduct<L> {
        // Unoptimised builds keep one copy: the unrolled copy's temporaries, each in its own
        // stack slot there, overflow a test thread's stack.
        if !cfg!(debug_assertions) && count == 3 {
            return self.fold::<L, ORDER>(first, 3, row);
        }
        self.fold::<L, ORDER>(first, count, row)
    }

    /// Multiplies the active factors `first[l] + j` (`row(j)`, `j < count`) onto `q_{first[l]−1}`,
    /// lane by lane, carrying the body velocity recursion (S³ units). Each lane gathers its own
    /// controls, axes and angles; a row past a lane's window is zero (a factor `exp(0) = 1`; its
    /// index is kept in range).
    #[inline(always)]
    fn fold<const L: usize, const ORDER: usize>(
        &self,
        first: [usize; L],
        count: usize,
        row: impl Fn(usize) -> [Lanes<L>; 4],
    ) -> LaneProduct<L> {
        let last = self.axes.len() - 1;
        let mut q = Quats::from_fn(|l| self.controls[first[l] - 1]);
        let (mut w, mut wd, mut wdd) = (Vec3s::ZERO, Vec3s::ZERO, Vec3s::ZERO);
        for j in 0..count {
            let b = &row(j);
            let i: [usize; L] = core::array::from_fn(|l| (first[l] + j).min(last));
            let ax = Vec3s::from_fn(|l| self.axes[i[l]]);
            let th = Lanes::from_fn(|l| self.angles[i[l]]);
            let (s, c) = if ORDER == 0 { sin_cos_lanes_small_first(th * b[0]) } else { sin_cos_lanes(th * b[0]) };
            q = q.mul_axis_angle(c, ax, s);
            if ORDER >= 1 && j == 0 {
                // The running velocity is still zero.
                (w, wd, wdd) = rate_start::<ORDER, L>(ax * th, *b);
            } else if ORDER >= 1 {
                // Rotation by E⁻¹ = rotation about `ax` by −2φ: with cos 2φ = 1 − 2s², sin 2φ = 2sc,
                // v ↦ v − 2sc (ax × v) + 2s² (ax × (ax × v)).
                let (sc2, ss2) = (2.0 * s * c, 2.0 * s * s);
                let rot = |v: Vec3s<L>| {
                    let x = ax.cross(v);
                    v - x * sc2 + ax.cross(x) * ss2
                };
                let a = if ORDER >= 2 { rot(wd) } else { wd };
                let e = if ORDER >= 3 { rot(wdd) } else { wdd };
                (w, wd, wdd) = rate_step_lanes::<ORDER, L>(rot(w), a, e, ax * th, *b);
            }
        }
        (q, w, wd, wdd)
    }

    /// Lane `l` of a product as the curve's kinematics (physical units; a [`Form::Global`] curve
    /// reads those of the inverse).
    #[inline(always)]
    fn lane_kinematics<const L: usize, const ORDER: usize>(&self, p: &LaneProduct<L>, l: usize) -> Kinematics {
        let k = Kinematics { q: p.0.lane(l), omega: p.1.lane(l) * 2.0, alpha: p.2.lane(l) * 2.0, jerk: p.3.lane(l) * 2.0 };
        match self.form {
            Form::Local => k,
            Form::Global => inverse_kinematics::<ORDER>(&k),
        }
    }
}

/// The body kinematics of `q = p⁻¹` from those of `p` (physical units): how a [`Form::Global`]
/// curve, stored as the local curve `p` of its inverse, reads its own. The world rates of `q`
/// are minus the body rates of `p`, so `Ω_q = −R(p)Ω_p`, `Ω̇_q = −R(p)Ω̇_p`,
/// `Ω̈_q = −R(p)Ω̈_p − Ω_q × Ω̇_q` ([`Kinematics::from_world`]). Fields above `ORDER` are zero.
#[inline(always)]
pub(crate) fn inverse_kinematics<const ORDER: usize>(p: &Kinematics) -> Kinematics {
    let q = p.q.conj();
    if ORDER == 0 {
        return Kinematics { q, ..Default::default() };
    }
    let k = Kinematics::from_world(q, -p.omega, -p.alpha, -p.jerk);
    // from_world mixes Ω × Ω̇ into the jerk: keep it zero below order 3
    if ORDER < 3 {
        return Kinematics { jerk: Vec3::ZERO, ..k };
    }
    k
}

/// Constructor inputs in the stored form: nothing changes for [`Form::Local`]; for
/// [`Form::Global`] the curve is stored as the local curve of the inverse keys, so each key
/// `q_i ← q_i⁻¹` and its body rate `Ω_i ← −R(q_i) Ω_i` (the inverse's body rate; `rates[i]` belongs
/// to `keys[i]`, `rates` may be shorter or empty). Every constructor that takes keys (and rates)
/// in the user's form calls this once.
pub(crate) fn to_stored_form(form: Form, keys: &mut [Quat], rates: &mut [Vec3]) {
    if form == Form::Global {
        for (q, w) in keys.iter().zip(rates.iter_mut()) {
            *w = -q.rotate(*w);
        }
        keys.iter_mut().for_each(|q| *q = q.conj());
    }
}

impl<B: CumulativeBasis> Curve for CumulativeCurve<B> {
    fn domain(&self) -> (f64, f64) {
        self.basis.domain()
    }

    fn extrapolate(&self) -> Extrapolate {
        self.extrapolate
    }

    fn breakpoints(&self) -> Vec<f64> {
        self.basis.breakpoints()
    }

    fn work_per_point(&self) -> usize {
        self.basis.max_active().max(1)
    }

    // `inline(always)`: the batch loops inline the engine into their AVX2 + FMA copies.
    #[inline(always)]
    fn eval_in_domain(&self, t: f64, hint: &mut usize) -> Quat {
        self.kinematics_const::<0>(t, hint).q
    }

    #[inline(always)]
    fn kinematics_in_domain(&self, t: f64, order: usize, hint: &mut usize) -> Kinematics {
        match order {
            0 => self.kinematics_const::<0>(t, hint),
            1 => self.kinematics_const::<1>(t, hint),
            2 => self.kinematics_const::<2>(t, hint),
            _ => self.kinematics_const::<3>(t, hint),
        }
    }

    // The batch forms: the lane kernel (`batch`), bit for bit the per-point results.

    fn eval_many(&self, ts: &[f64], out: &mut [Quat]) -> Result<()> {
        check_batch(self, ts, out.len())?;
        self.batch_any(ts, 0, &mut |i, k| out[i] = k.q);
        Ok(())
    }

    fn kinematics_many(&self, ts: &[f64], order: usize, out: &mut [Kinematics]) -> Result<()> {
        check_order(order)?;
        check_batch(self, ts, out.len())?;
        self.batch_any(ts, order, &mut |i, k| out[i] = *k);
        Ok(())
    }

    fn for_each_kinematics(&self, ts: &[f64], order: usize, f: &mut dyn FnMut(usize, &Kinematics)) -> Result<()> {
        check_order(order)?;
        check_batch(self, ts, ts.len())?;
        self.batch_any(ts, order, &mut |i, k| f(i, k));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Bezier, UniformBSpline};

    #[test]
    fn wrap_time_survives_an_overflowing_difference() {
        // t − a = 3.2e308 overflows; (t − a) mod 1e308 = 0.2e308, so the wrapped time is −1.3e308.
        let (a, b, t) = (-1.5e308, -0.5e308, 1.7e308);
        let w = wrap_time(t, a, b);
        assert!(w.is_finite() && w >= a && w <= b, "{w}");
        assert!((w - -1.3e308).abs() <= 1e-14 * 1.3e308, "{w}");
        // the proptest's case: the widest domain there is, evaluated at the largest time
        let w = wrap_time(f64::MAX, -f64::MAX, -1e-300);
        assert!(w.is_finite() && w >= -f64::MAX && w <= -1e-300, "{w}");
        // and the ordinary path is unchanged
        assert_eq!(wrap_time(7.5, 1.0, 3.0), 1.5);
    }

    fn rots() -> Vec<Quat> {
        (0..7)
            .map(|i| {
                let f = i as f64;
                Quat::from_rotation_vector(Vec3::new((1.3 * f).sin(), 0.4 * f, (0.7 * f).cos()))
            })
            .collect()
    }

    /// Each derivative order against a central difference of the order below (world frame,
    /// where d/dt of Ω_w is Ω̇_w, and d/dt Ω̇_w = R(Ω̈ + Ω × Ω̇)).
    fn check_fd<C: Curve>(c: &C, t: f64) {
        let h = 1e-5;
        let k = c.kinematics(t, 3).unwrap().to_world();
        let (kp, km) = (c.kinematics(t + h, 3).unwrap().to_world(), c.kinematics(t - h, 3).unwrap().to_world());
        let dq = (kp.q - km.q) * (1.0 / (2.0 * h));
        let omega_w = (dq * k.q.conj()).vec() * 2.0;
        assert!((omega_w - k.omega).norm() < 1e-7 * (1.0 + k.omega.norm()), "{omega_w:?} vs {:?}", k.omega);
        let alpha = (kp.omega - km.omega) / (2.0 * h);
        assert!((alpha - k.alpha).norm() < 1e-6 * (1.0 + k.alpha.norm()), "{alpha:?} vs {:?}", k.alpha);
        let jerk = (kp.alpha - km.alpha) / (2.0 * h);
        assert!((jerk - k.jerk).norm() < 1e-5 * (1.0 + k.jerk.norm()), "{jerk:?} vs {:?}", k.jerk);
    }

    #[test]
    fn derivatives_match_finite_differences_both_frames() {
        for form in [Form::Local, Form::Global] {
            let opts = CurveOptions { form, ..Default::default() };
            let b = UniformBSpline::new(4, &rots(), opts).unwrap();
            let z = Bezier::new(&rots()[..5], (0.0, 2.0), opts).unwrap();
            for &t in &[0.3, 1.7, 2.5, 4.9] {
                check_fd(&b, t);
            }
            for &t in &[0.1, 0.9, 1.6] {
                check_fd(&z, t);
            }
        }
    }
}

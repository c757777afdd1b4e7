//! Rigid-body dynamics along an orientation curve: torque, energies, peaks, joint continuity.
//!
//! Everything here takes any [`Curve`] — the cumulative curves and the
//! [baselines](crate::baselines) alike — and uses only its kinematics (physical, body frame):
//!
//! * torque of a rigid body with inertia tensor `I` (body frame, kg·m²):
//!   `τ = I Ω̇ + Ω × (I Ω)` (N·m, body frame; [`torque_world`] gives `R τ`);
//! * energies `∫ |Ω̇|² dt` (rad²/s³) and `∫ |τ|² dt` over the domain, by adaptive Gauss–Legendre
//!   quadrature on each piece between the curve's [`Curve::breakpoints`] (the integrand is
//!   analytic there): a piece is accepted when the 10-point rule on it and on its two halves
//!   agree to `rel_tol` of the piece's value (or `abs_tol` per unit time), else it is halved
//!   (down to `max_depth` levels; a piece is also accepted below `abs_tol` per unit time, so
//!   integrands that vanish up to rounding terminate). The default `rel_tol = 1e−11` keeps the total within 1e−8
//!   relative with a wide margin (checked against closed forms in the tests). Since `|Ω̇|` and
//!   `|τ|` are the same in body and world frames, so are the energies;
//! * peaks `max |Ω̇|`, `max |τ|` by dense sampling of each piece (both ends included, one-sided)
//!   and golden-section refinement around the best sample;
//! * joint continuity: the jump of `Ω` and `Ω̇` across each interior break point, from one-sided
//!   values a small step `δ` inside each piece corrected to first order by the next derivative
//!   (`Ω(t_k^±) ≈ Ω(t_k ± δ) ∓ δ Ω̇(t_k ± δ)`, error `O(δ²)`); for a curve without `Ω̈`
//!   ([`Curve::max_order`] 2, e.g. scipy's `RotationSpline` through the Python adaptor) `Ω̇`
//!   is extrapolated linearly from `δ` and `2δ` inside instead (`2 Ω̇(t_k ± δ) − Ω̇(t_k ± 2δ)`,
//!   also `O(δ²)`). A jump `ΔΩ` is an impulsive torque: the body's angular momentum `I Ω`
//!   changes by `I ΔΩ` (N·m·s) in an instant, which no energy `∫|Ω̇|²` or `∫|τ|²` of the pieces
//!   sees (piecewise slerp has `∫|Ω̇|² = 0`); [`summarize`] reports the jumps beside the energies.

use crate::curve::{check_order, Curve, Kinematics};
use crate::error::{Error, Result};
use crate::quat::Vec3;

/// A rigid body's inertia tensor in the body frame (symmetric 3×3, kg·m²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    m: [[f64; 3]; 3],
}

impl Default for Inertia {
    /// The unit tensor `I = 1` (then `τ = Ω̇`).
    fn default() -> Self {
        Inertia { m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] }
    }
}

impl Inertia {
    /// A symmetric tensor with finite entries (`m[i][j] = m[j][i]` to 1e−12 relative);
    /// `index` in errors is the row-major position of the first bad entry.
    pub fn new(m: [[f64; 3]; 3]) -> Result<Self> {
        let scale = m.iter().flatten().fold(0.0f64, |a, &v| a.max(v.abs()));
        for i in 0..3 {
            for j in 0..3 {
                if !m[i][j].is_finite() {
                    return Err(Error::NonFinite { arg: "inertia", index: 3 * i + j });
                }
            }
        }
        for i in 0..3 {
            for j in 0..i {
                if (m[i][j] - m[j][i]).abs() > 1e-12 * scale {
                    return Err(Error::InvalidValue { arg: "inertia", index: Some(3 * i + j), reason: "must be symmetric" });
                }
            }
        }
        Ok(Inertia { m })
    }

    /// The principal-axes tensor `diag(a, b, c)`.
    pub fn diagonal(a: f64, b: f64, c: f64) -> Result<Self> {
        Self::new([[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]])
    }

    /// The matrix.
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        self.m
    }

    /// `I v`.
    pub fn apply(&self, v: Vec3) -> Vec3 {
        let r = |i: usize| self.m[i][0] * v.x + self.m[i][1] * v.y + self.m[i][2] * v.z;
        Vec3::new(r(0), r(1), r(2))
    }
}

/// Body-frame torque `τ = I Ω̇ + Ω × (I Ω)` (Euler's equations; N·m for I in kg·m²).
pub fn torque(k: &Kinematics, inertia: &Inertia) -> Vec3 {
    inertia.apply(k.alpha) + k.omega.cross(inertia.apply(k.omega))
}

/// World-frame torque `R(q) τ`.
pub fn torque_world(k: &Kinematics, inertia: &Inertia) -> Vec3 {
    k.q.rotate(torque(k, inertia))
}

/// Tolerances of [`integrate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadratureOptions {
    /// Accept a piece when its two estimates agree to this fraction of its value.
    pub rel_tol: f64,
    /// ... or to this much per unit time: the floor for integrands that vanish up to rounding
    /// (default 1e−24; an energy below that is zero to rounding for angular rates up to ~10⁴ rad/s).
    pub abs_tol: f64,
    /// Maximum halvings of a piece.
    pub max_depth: usize,
}

impl Default for QuadratureOptions {
    fn default() -> Self {
        QuadratureOptions { rel_tol: 1e-11, abs_tol: 1e-24, max_depth: 30 }
    }
}

/// The result of a quadrature.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Integral {
    /// The integral.
    pub value: f64,
    /// Sum over accepted pieces of |fine − coarse| (a pessimistic bound on the error of `value`,
    /// which is the fine estimate).
    pub error_estimate: f64,
    /// Number of kinematics evaluations.
    pub evaluations: usize,
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n, accurate to rounding).
pub(crate) fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut x, mut w) = (vec![0.0; n], vec![0.0; n]);
    for i in 0..n.div_ceil(2) {
        let mut z = (core::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
        w[n - 1 - i] = w[i];
    }
    (x, w)
}

const GL_POINTS: usize = 10;

/// At most this many times go to the curve in one batch.
const BATCH: usize = 1 << 16;

/// `f(kinematics(t))` at each in-domain time of `ts`, through the curve's batch path
/// ([`Curve::kinematics_many`], in chunks of [`BATCH`]): a curve backed by a vectorised function
/// (a Python callable such as scipy's `RotationSpline`) evaluates a whole round at once.
fn values<C: Curve + ?Sized>(c: &C, ts: &[f64], order: usize, f: &dyn Fn(&Kinematics) -> f64) -> Result<Vec<f64>> {
    let mut out = Vec::with_capacity(ts.len());
    let mut ks = vec![Kinematics::default(); ts.len().min(BATCH)];
    for chunk in ts.chunks(BATCH) {
        let ks = &mut ks[..chunk.len()];
        c.kinematics_many(chunk, order, ks)?;
        out.extend(ks.iter().map(f));
    }
    Ok(out)
}

/// The Gauss–Legendre rule on each interval `(a, b)`: `h Σ w_j f(c + h x_j)`, `c, h` the
/// interval's midpoint and half-length, all intervals' nodes evaluated in one batch.
fn rule_on<C: Curve + ?Sized>(
    c: &C,
    (x, w): (&[f64], &[f64]),
    intervals: &[(f64, f64)],
    order: usize,
    f: &dyn Fn(&Kinematics) -> f64,
) -> Result<Vec<f64>> {
    let ts: Vec<f64> = intervals
        .iter()
        .flat_map(|&(a, b)| {
            let (m, h) = ((a + b) / 2.0, (b - a) / 2.0);
            x.iter().map(move |x| m + h * x)
        })
        .collect();
    let v = values(c, &ts, order, f)?;
    Ok(intervals
        .iter()
        .zip(v.chunks(x.len()))
        .map(|(&(a, b), v)| (b - a) / 2.0 * w.iter().zip(v).map(|(w, v)| w * v).sum::<f64>())
        .collect())
}

/// `∫ f(kinematics(t)) dt` over the domain, with kinematics up to `order`, by adaptive
/// Gauss–Legendre quadrature per piece between break points (see the [module docs](self)).
///
/// The pieces are refined breadth first: every round evaluates all nodes of all pieces still
/// open in one batch. The accepted pieces are summed from left to right, as a depth-first
/// recursion would, so the value does not depend on how the rounds were batched.
pub fn integrate<C: Curve + ?Sized>(
    c: &C,
    order: usize,
    f: &dyn Fn(&Kinematics) -> f64,
    opts: &QuadratureOptions,
) -> Result<Integral> {
    check_order(order)?;
    // A relative tolerance below a few ulps cannot be met in doubles: the pieces would be halved
    // to max_depth everywhere (seconds to hours of work) for nothing.
    if !(opts.rel_tol >= 1e-15) || !opts.rel_tol.is_finite() {
        return Err(Error::InvalidValue { arg: "rel_tol", index: None, reason: "must be finite and >= 1e-15 (tighter cannot be met in double precision)" });
    }
    if !(opts.abs_tol >= 0.0) || !opts.abs_tol.is_finite() {
        return Err(Error::InvalidValue { arg: "abs_tol", index: None, reason: "must be finite and >= 0" });
    }
    let (x, w) = gauss_legendre(GL_POINTS);
    let rule = (&x[..], &w[..]);
    let pieces: Vec<(f64, f64)> = c.breakpoints().windows(2).map(|p| (p[0], p[1])).collect();
    let mut acc = Integral { evaluations: GL_POINTS * pieces.len(), ..Default::default() };
    // open pieces: (a, b, the rule's value on the piece, depth)
    let wholes = rule_on(c, rule, &pieces, order, f)?;
    let mut open: Vec<(f64, f64, f64, usize)> = pieces.iter().zip(wholes).map(|(&(a, b), v)| (a, b, v, 0)).collect();
    let mut accepted: Vec<(f64, f64, f64)> = Vec::new(); // (a, value, |fine − coarse|)
    while !open.is_empty() {
        let halves: Vec<(f64, f64)> =
            open.iter().flat_map(|&(a, b, _, _)| [(a, (a + b) / 2.0), ((a + b) / 2.0, b)]).collect();
        let v = rule_on(c, rule, &halves, order, f)?;
        acc.evaluations += 2 * GL_POINTS * open.len();
        let mut next = Vec::new();
        for (&(a, b, whole, depth), lr) in open.iter().zip(v.chunks(2)) {
            let (m, fine) = ((a + b) / 2.0, lr[0] + lr[1]);
            let diff = (fine - whole).abs();
            if diff <= (opts.rel_tol * fine.abs()).max(opts.abs_tol * (b - a)) || depth >= opts.max_depth || !diff.is_finite() {
                accepted.push((a, fine, diff));
            } else {
                next.push((a, m, lr[0], depth + 1));
                next.push((m, b, lr[1], depth + 1));
            }
        }
        open = next;
    }
    accepted.sort_by(|p, q| p.0.total_cmp(&q.0));
    for (_, fine, diff) in accepted {
        acc.value += fine;
        acc.error_estimate += diff;
    }
    Ok(acc)
}

/// `∫ |Ω̇|² dt` (rad²/s³): the covariant-acceleration energy.
pub fn acceleration_energy<C: Curve + ?Sized>(c: &C, opts: &QuadratureOptions) -> Result<Integral> {
    integrate(c, 2, &|k| k.alpha.norm_squared(), opts)
}

/// `∫ |τ|² dt` with `τ = I Ω̇ + Ω × (I Ω)` ((N·m)²·s).
pub fn torque_energy<C: Curve + ?Sized>(c: &C, inertia: &Inertia, opts: &QuadratureOptions) -> Result<Integral> {
    integrate(c, 2, &|k| torque(k, inertia).norm_squared(), opts)
}

/// A maximum over a curve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Peak {
    /// The largest value found.
    pub value: f64,
    /// Where it was found.
    pub t: f64,
}

/// `max_t f(kinematics(t))`: `2 ≤ samples ≤ MAX_PEAK_SAMPLES` points per piece between break points (ends
/// included, evaluated one-sided just inside the piece), then golden-section refinement on the
/// two sample intervals around the best sample.
pub fn peak<C: Curve + ?Sized>(c: &C, order: usize, f: &dyn Fn(&Kinematics) -> f64, samples: usize) -> Result<Peak> {
    check_order(order)?;
    if samples < 2 {
        return Err(Error::TooFew { arg: "samples", got: samples, need: 2 });
    }
    if samples > MAX_PEAK_SAMPLES {
        return Err(Error::InvalidValue { arg: "samples", index: None, reason: "at most 1,000,000 per piece" });
    }
    let pieces: Vec<(f64, f64)> = c.breakpoints().windows(2).map(|p| (p[0], p[1])).collect();
    let mut best = Peak { value: f64::NEG_INFINITY, t: c.domain().0 };
    // a group of pieces at a time, so that one batch holds about BATCH samples
    for group in pieces.chunks((BATCH / samples).max(1)) {
        let grid: Vec<f64> = group
            .iter()
            .flat_map(|&(a, b)| {
                let inset = 1e-12 * (b - a);
                (0..samples).map(move |i| (a + (b - a) * i as f64 / (samples - 1) as f64).clamp(a + inset, b - inset))
            })
            .collect();
        let vals = values(c, &grid, order, f)?;
        let mut searches: Vec<Golden> = group
            .iter()
            .zip(grid.chunks(samples).zip(vals.chunks(samples)))
            .map(|(&piece, (ts, vals))| Golden::around_best(piece, ts, vals))
            .collect();
        let starts: Vec<f64> = searches.iter().flat_map(|g| [g.x1, g.x2]).collect();
        for (g, f12) in searches.iter_mut().zip(values(c, &starts, order, f)?.chunks(2)) {
            (g.f1, g.f2) = (f12[0], f12[1]);
        }
        // the golden-section steps of all pieces in lock step, one batch per step
        for _ in 0..80 {
            let probes: Vec<(usize, f64)> =
                searches.iter_mut().enumerate().filter_map(|(i, g)| g.next_probe().map(|t| (i, t))).collect();
            if probes.is_empty() {
                break;
            }
            let ts: Vec<f64> = probes.iter().map(|p| p.1).collect();
            for (&(i, _), v) in probes.iter().zip(values(c, &ts, order, f)?) {
                searches[i].take(v);
            }
        }
        for g in &searches {
            let p = g.best();
            if p.value > best.value {
                best = p;
            }
        }
    }
    Ok(best)
}

/// A golden-section search for a maximum of one piece, advanced one probe at a time.
struct Golden {
    /// The piece's length.
    len: f64,
    lo: f64,
    hi: f64,
    x1: f64,
    x2: f64,
    f1: f64,
    f2: f64,
    /// Which probe the next value is for (`true`: `x1`).
    left: bool,
    /// The best sample and its time.
    pv: f64,
    pt: f64,
}

/// `(√5 − 1)/2`.
const GOLDEN: f64 = 0.618_033_988_749_894_9;

impl Golden {
    /// The search on the two sample intervals around the best sample of `ts`, `vals`.
    fn around_best((a, b): (f64, f64), ts: &[f64], vals: &[f64]) -> Golden {
        let n = ts.len();
        let j = (0..n).fold(0, |m, i| if vals[i] > vals[m] { i } else { m });
        let (lo, hi) = (ts[j.saturating_sub(1)], ts[(j + 1).min(n - 1)]);
        let (x1, x2) = (hi - GOLDEN * (hi - lo), lo + GOLDEN * (hi - lo));
        Golden { len: b - a, lo, hi, x1, x2, f1: f64::NAN, f2: f64::NAN, left: false, pv: vals[j], pt: ts[j] }
    }

    /// Narrows the bracket and returns the next time to evaluate, or `None` when it is short
    /// enough (`1e−13` of the piece).
    fn next_probe(&mut self) -> Option<f64> {
        if self.hi - self.lo <= 1e-13 * self.len {
            return None;
        }
        if self.f1 > self.f2 {
            self.hi = self.x2;
            (self.x2, self.f2) = (self.x1, self.f1);
            self.x1 = self.hi - GOLDEN * (self.hi - self.lo);
            self.left = true;
            Some(self.x1)
        } else {
            self.lo = self.x1;
            (self.x1, self.f1) = (self.x2, self.f2);
            self.x2 = self.lo + GOLDEN * (self.hi - self.lo);
            self.left = false;
            Some(self.x2)
        }
    }

    /// The value at the probe [`Golden::next_probe`] returned.
    fn take(&mut self, v: f64) {
        if self.left {
            self.f1 = v;
        } else {
            self.f2 = v;
        }
    }

    /// The largest of the best sample and the two probes.
    fn best(&self) -> Peak {
        let mut p = Peak { value: self.pv, t: self.pt };
        for (v, t) in [(self.f1, self.x1), (self.f2, self.x2)] {
            if v > p.value {
                p = Peak { value: v, t };
            }
        }
        p
    }
}

/// Upper limit of `samples` in [`peak`].
pub const MAX_PEAK_SAMPLES: usize = 1_000_000;

/// Default samples per piece for the peak functions.
pub const PEAK_SAMPLES: usize = 64;

/// `max |Ω̇|` (rad/s²) with [`PEAK_SAMPLES`] samples per piece.
pub fn peak_acceleration<C: Curve + ?Sized>(c: &C) -> Result<Peak> {
    peak(c, 2, &|k| k.alpha.norm(), PEAK_SAMPLES)
}

/// `max |τ|` (N·m) with [`PEAK_SAMPLES`] samples per piece.
pub fn peak_torque<C: Curve + ?Sized>(c: &C, inertia: &Inertia) -> Result<Peak> {
    peak(c, 2, &|k| torque(k, inertia).norm(), PEAK_SAMPLES)
}

/// Energies, peaks, joint jumps and end-rate misses of one curve.
///
/// The energies and peaks see only the pieces between break points; the jumps say what happens
/// at the joints between them: a jump `ΔΩ_j` is an impulsive torque (the angular momentum `I Ω`
/// changes by `I ΔΩ_j` at once), a jump of `Ω̇` a step in the torque.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Summary {
    /// `∫ |Ω̇|² dt` (rad²/s³).
    pub acceleration_energy: f64,
    /// `∫ |τ|² dt` ((N·m)²·s).
    pub torque_energy: f64,
    /// `max |Ω̇|` (rad/s²).
    pub peak_acceleration: f64,
    /// `max |τ|` (N·m).
    pub peak_torque: f64,
    /// `max_j |ΔΩ_j|` over the interior break points (rad/s; 0 without joints).
    pub max_omega_jump: f64,
    /// `max_j |ΔΩ̇_j|` (rad/s²).
    pub max_alpha_jump: f64,
    /// `Σ_j |I ΔΩ_j|`: the total impulsive torque at the joints (N·m·s).
    pub joint_impulse: f64,
    /// `|Ω(t_start) − ω_a|` for a requested start body rate `ω_a` (rad/s).
    pub start_rate_miss: Option<f64>,
    /// `|Ω(t_end) − ω_b|` for a requested end body rate `ω_b` (rad/s).
    pub end_rate_miss: Option<f64>,
}

/// Every measure of [`Summary`] with default settings, no end rates requested.
pub fn summarize<C: Curve + ?Sized>(c: &C, inertia: &Inertia) -> Result<Summary> {
    summarize_with_ends(c, inertia, None, None)
}

/// [`summarize`], plus how far the curve's body rate at each end is from a requested one
/// (`start_rate`, `end_rate`: physical body rates, rad/s; `None`: not requested, the miss is
/// `None`). The end rates are the one-sided rates at the domain ends.
pub fn summarize_with_ends<C: Curve + ?Sized>(
    c: &C,
    inertia: &Inertia,
    start_rate: Option<Vec3>,
    end_rate: Option<Vec3>,
) -> Result<Summary> {
    for (arg, r) in [("start_rate", start_rate), ("end_rate", end_rate)] {
        if let Some(r) = r {
            if let Some(i) = [r.x, r.y, r.z].iter().position(|v| !v.is_finite()) {
                return Err(Error::NonFinite { arg, index: i });
            }
        }
    }
    let o = QuadratureOptions::default();
    let jumps = joint_jumps(c);
    let (a, b) = c.domain();
    let miss = |t: f64, r: Option<Vec3>| -> Result<Option<f64>> {
        r.map(|r| Ok((c.kinematics_in_domain(t, 1, &mut 0).omega - r).norm())).transpose()
    };
    Ok(Summary {
        acceleration_energy: acceleration_energy(c, &o)?.value,
        torque_energy: torque_energy(c, inertia, &o)?.value,
        peak_acceleration: peak_acceleration(c)?.value,
        peak_torque: peak_torque(c, inertia)?.value,
        max_omega_jump: jumps.iter().fold(0.0, |m, j| m.max(j.omega)),
        max_alpha_jump: jumps.iter().fold(0.0, |m, j| m.max(j.alpha)),
        joint_impulse: jumps.iter().map(|j| inertia.apply(j.delta_omega).norm()).sum(),
        start_rate_miss: miss(a, start_rate)?,
        end_rate_miss: miss(b, end_rate)?,
    })
}

/// The jumps of `Ω` and `Ω̇` across one interior break point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Jump {
    /// The break point.
    pub t: f64,
    /// `|Ω(t⁺) − Ω(t⁻)|` (rad/s).
    pub omega: f64,
    /// `|Ω̇(t⁺) − Ω̇(t⁻)|` (rad/s²).
    pub alpha: f64,
    /// `max(|Ω(t⁻)|, |Ω(t⁺)|)`, for scale.
    pub omega_scale: f64,
    /// `max(|Ω̇(t⁻)|, |Ω̇(t⁺)|)`, for scale.
    pub alpha_scale: f64,
    /// `Ω(t⁺) − Ω(t⁻)` (rad/s, body frame): `I` times it is the impulsive torque (N·m·s).
    pub delta_omega: Vec3,
}

/// One-sided limits of `Ω`, `Ω̇` at every interior break point (see the [module docs](self);
/// `δ = 1e−6` of the shorter neighbouring piece).
pub fn joint_jumps<C: Curve + ?Sized>(c: &C) -> Vec<Jump> {
    let bp = c.breakpoints();
    jumps_between(c, &bp)
}

/// The jumps at the given times `at` (sorted, strictly inside the domain; e.g. keyframe times),
/// each measured as in [`joint_jumps`] with the neighbouring times (or domain ends) as pieces.
pub fn joint_jumps_at<C: Curve + ?Sized>(c: &C, at: &[f64]) -> Result<Vec<Jump>> {
    crate::error::check_times("at", at, true)?;
    let (a, b) = c.domain();
    if let Some(i) = at.iter().position(|&t| !(t > a && t < b)) {
        return Err(Error::OutOfDomain { arg: "at", index: i, t: at[i], start: a, end: b });
    }
    let mut pts = Vec::with_capacity(at.len() + 2);
    pts.push(a);
    pts.extend_from_slice(at);
    pts.push(b);
    Ok(jumps_between(c, &pts))
}

fn jumps_between<C: Curve + ?Sized>(c: &C, bp: &[f64]) -> Vec<Jump> {
    let mut out = Vec::new();
    let mut hint = 0;
    let with_jerk = c.max_order() >= 3;
    // the one-sided (Ω, Ω̇) at t, from inside the piece on the side of `s` (±1)
    let mut one_sided = |t: f64, d: f64, s: f64| {
        let k = c.kinematics_in_domain(t + s * d, if with_jerk { 3 } else { 2 }, &mut hint);
        let alpha = if with_jerk {
            k.alpha - k.jerk * (s * d)
        } else {
            k.alpha * 2.0 - c.kinematics_in_domain(t + 2.0 * s * d, 2, &mut hint).alpha
        };
        (k.omega - k.alpha * (s * d), alpha)
    };
    for i in 1..bp.len().saturating_sub(1) {
        let t = bp[i];
        let d = 1e-6 * (t - bp[i - 1]).min(bp[i + 1] - t);
        let (wl, al) = one_sided(t, d, -1.0);
        let (wr, ar) = one_sided(t, d, 1.0);
        out.push(Jump {
            t,
            omega: (wr - wl).norm(),
            alpha: (ar - al).norm(),
            omega_scale: wl.norm().max(wr.norm()),
            alpha_scale: al.norm().max(ar.norm()),
            delta_omega: wr - wl,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        let (x, w) = gauss_legendre(GL_POINTS);
        for p in 0..2 * GL_POINTS {
            let got: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(p as i32)).sum();
            let exact = if p % 2 == 1 { 0.0 } else { 2.0 / (p as f64 + 1.0) };
            assert!((got - exact).abs() < 1e-14, "degree {p}: {got} vs {exact}");
        }
    }

    use crate::{BSpline, Extrapolate, Quat};

    fn keys() -> (Vec<f64>, Vec<Quat>) {
        let t = vec![0.0, 0.7, 1.5, 2.0, 3.1];
        let q = (0..5).map(|i| Quat::from_rotation_vector(Vec3::new(0.5 * i as f64, 0.3 * (i as f64).cos(), 0.2 * (i * i) as f64 / 5.0))).collect();
        (t, q)
    }

    /// A curve that hides its jerk (as scipy's `RotationSpline` through the Python adaptor).
    struct NoJerk<C>(C);

    impl<C: Curve> Curve for NoJerk<C> {
        fn domain(&self) -> (f64, f64) {
            self.0.domain()
        }
        fn extrapolate(&self) -> Extrapolate {
            self.0.extrapolate()
        }
        fn breakpoints(&self) -> Vec<f64> {
            self.0.breakpoints()
        }
        fn max_order(&self) -> usize {
            2
        }
        fn kinematics_in_domain(&self, t: f64, order: usize, hint: &mut usize) -> Kinematics {
            assert!(order <= 2, "asked for order {order}");
            self.0.kinematics_in_domain(t, order, hint)
        }
    }

    #[test]
    fn piecewise_slerp_has_no_energy_but_impulses_at_every_joint() {
        let (t, q) = keys();
        let c = BSpline::piecewise_slerp(&t, &q, Default::default()).unwrap();
        let inertia = Inertia::diagonal(1.0, 2.0, 3.0).unwrap();
        let s = summarize(&c, &inertia).unwrap();
        assert!(s.acceleration_energy < 1e-20 && s.peak_acceleration < 1e-9, "{s:?}");
        // the exact jumps: Ω on piece k is the constant 2·log(q_k⁻¹ q_{k+1})/h_k, and at joint k it
        // changes in the frame at q_k
        let rate = |k: usize| (q[k].conj() * q[k + 1]).log() * (2.0 / (t[k + 1] - t[k]));
        let (mut max_jump, mut impulse) = (0.0f64, 0.0);
        for k in 1..4 {
            let d = rate(k) - rate(k - 1);
            max_jump = max_jump.max(d.norm());
            impulse += inertia.apply(d).norm();
        }
        assert!(max_jump > 0.5, "a real jump: {max_jump}");
        assert!((s.max_omega_jump - max_jump).abs() < 1e-9 * max_jump, "{} vs {max_jump}", s.max_omega_jump);
        assert!((s.joint_impulse - impulse).abs() < 1e-9 * impulse, "{} vs {impulse}", s.joint_impulse);
        assert!(s.max_alpha_jump < 1e-6);
        assert_eq!((s.start_rate_miss, s.end_rate_miss), (None, None));
    }

    #[test]
    fn a_c2_spline_has_no_jumps_and_its_end_rate_misses_are_measured() {
        let (t, q) = keys();
        let w = Vec3::new(0.3, -0.2, 0.1);
        let c = BSpline::interpolate(&t, &q, 4, crate::EndCondition::Clamped(w), crate::EndCondition::Natural, Default::default()).unwrap();
        let s = summarize_with_ends(&c, &Inertia::default(), Some(w), Some(Vec3::ZERO)).unwrap();
        assert!(s.max_omega_jump < 1e-7 && s.max_alpha_jump < 1e-5 && s.joint_impulse < 1e-6, "{s:?}");
        assert!(s.start_rate_miss.unwrap() < 1e-9, "clamped start: {s:?}");
        let end = c.kinematics(3.1, 1).unwrap().omega.norm();
        assert!(end > 0.1 && (s.end_rate_miss.unwrap() - end).abs() < 1e-12, "natural end, asked for rest: {s:?}");
        let e = summarize_with_ends(&c, &Inertia::default(), Some(Vec3::new(0.0, f64::NAN, 0.0)), None).unwrap_err();
        assert_eq!(e, Error::NonFinite { arg: "start_rate", index: 1 });
    }

    #[test]
    fn jumps_without_jerk_match_the_jerk_corrected_ones() {
        // Schlag's spline is C¹: Ω̇ jumps at its knots; measured without Ω̈ the same to O(δ²)
        let v = [[0.0, 0.0, 0.0], [1.2, 0.0, 0.0], [1.2, 1.2, 0.0], [0.0, 1.2, 1.2], [0.5, 0.0, 1.5]];
        let q: Vec<Quat> = v.iter().map(|r| Quat::from_rotation_vector(Vec3::new(r[0], r[1], r[2]))).collect();
        let c = crate::baselines::SchlagBSpline::new(&q, 0.0, 1.0, Default::default()).unwrap();
        let (full, no_jerk) = (joint_jumps(&c), joint_jumps(&NoJerk(c.clone())));
        assert_eq!(full.len(), 3);
        for (a, b) in full.iter().zip(&no_jerk) {
            assert!(a.alpha > 1e-3, "a real jump in Ω̇ at {}: {a:?}", a.t);
            assert!((a.alpha - b.alpha).abs() < 1e-6 * (1.0 + a.alpha_scale), "{a:?} {b:?}");
            assert!((a.omega - b.omega).abs() < 1e-8 * (1.0 + a.omega_scale), "{a:?} {b:?}");
        }
        let (s, r) = (summarize(&c, &Inertia::default()).unwrap(), summarize(&NoJerk(c), &Inertia::default()).unwrap());
        assert!((s.max_alpha_jump - r.max_alpha_jump).abs() < 1e-6 * (1.0 + s.max_alpha_jump));
    }
}

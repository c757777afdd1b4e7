//! Curves in R³ on the same cumulative bases as the quaternion curves.
//!
//! A basis form `p(t) = Σ_{i=0..n} p_i B_i(t)` is rewritten with the cumulative basis
//! `B̃_i = Σ_{j≥i} B_j` (and `B̃_0 = 1`) as
//!
//! `p(t) = p_0 + Σ_{i=1..n} Δp_i B̃_i(t)`,  `Δp_i = p_i − p_{i−1}`,
//!
//! the additive twin of the quaternion product `q_0 Π exp(ω_i B̃_i)`. So a [`PositionCurve`] runs
//! on any [`CumulativeBasis`] — Bernstein (Bézier, Hermite), knot B-splines of any order and
//! knots (de Boor), the uniform B-spline with phantom ends — with the very same span search and
//! basis values the orientation engine uses, and its derivatives are simply
//! `p^{(k)}(t) = Σ Δp_i B̃_i^{(k)}(t)`. A position curve and an orientation curve on one basis make
//! a [`RigidMotion`](crate::RigidMotion).
//!
//! Units: positions in the user's length unit, velocity per time unit, and so on.

use crate::basis::{ActiveSpan, BernsteinBasis, CumulativeBasis, KnotBasis, PiecewiseHermiteBasis, UniformBasis};
use crate::curve::{check_order, resolve_time, Extrapolate};
use crate::error::{check_time_spans, check_times, Error, Result};
use crate::energy::span_nodes;
use crate::origin::{relative, TimeOrigin};
use crate::interpolate::{end_conditions, interpolation_knot_vector, periodic_knot_vector, EndCondition};
use crate::quat::Vec3;
use crate::solve::band::BlockBand;
use crate::solve::rows::plain_weights;

/// Position and its first three time derivatives at one time (world frame).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PositionKinematics {
    /// `p(t)`.
    pub position: Vec3,
    /// `p'(t)` (length/time).
    pub velocity: Vec3,
    /// `p''(t)` (length/time²).
    pub acceleration: Vec3,
    /// `p'''(t)` (length/time³).
    pub jerk: Vec3,
}

/// A time-parametrised curve in R³ (the position half of a rigid motion).
pub trait PositionPath {
    /// The domain `(t_start, t_end)`.
    fn domain(&self) -> (f64, f64);

    /// What happens outside the domain.
    fn extrapolate(&self) -> Extrapolate;

    /// Position and derivatives up to `order` (0..=3, higher fields zero) at `t` inside the
    /// domain. `hint` carries span-search state between calls (start with 0).
    fn kinematics_in_domain(&self, t: f64, order: usize, hint: &mut usize) -> PositionKinematics;

    /// Rough work of one evaluation, in active factors (see [`crate::Curve::work_per_point`]).
    fn work_per_point(&self) -> usize {
        1
    }

    /// Checks `t` (index `index` of argument `t`): the time to evaluate at and whether it was
    /// clamped.
    fn resolve_time(&self, t: f64, index: usize) -> Result<(f64, bool)> {
        resolve_time(self.domain(), self.extrapolate(), t, index)
    }

    /// The position `p(t)`.
    fn position(&self, t: f64) -> Result<Vec3> {
        let (t, _) = self.resolve_time(t, 0)?;
        Ok(self.kinematics_in_domain(t, 0, &mut 0).position)
    }

    /// Position and derivatives up to `order` (0..=3). A clamped time holds the end position
    /// with zero derivatives.
    fn position_kinematics(&self, t: f64, order: usize) -> Result<PositionKinematics> {
        check_order(order)?;
        let (tc, clamped) = self.resolve_time(t, 0)?;
        let k = self.kinematics_in_domain(tc, order, &mut 0);
        Ok(if clamped { PositionKinematics { position: k.position, ..Default::default() } } else { k })
    }

    /// Calls `f(i, kinematics(ts[i]))` for every time (all times are checked first). Sorted times
    /// cost amortised O(1) span search each.
    fn for_each_position(
        &self,
        ts: &[f64],
        order: usize,
        f: &mut dyn FnMut(usize, &PositionKinematics),
    ) -> Result<()> {
        check_order(order)?;
        for (i, &t) in ts.iter().enumerate() {
            self.resolve_time(t, i)?;
        }
        let mut hint = 0;
        for (i, &t) in ts.iter().enumerate() {
            // (the time to evaluate at: clamped, extended or wrapped as `extrapolate` says)
            let (tc, clamped) = self.resolve_time(t, i)?;
            let k = self.kinematics_in_domain(tc, order, &mut hint);
            f(i, &if clamped { PositionKinematics { position: k.position, ..Default::default() } } else { k });
        }
        Ok(())
    }
}

impl<P: PositionPath + ?Sized> PositionPath for Box<P> {
    fn domain(&self) -> (f64, f64) {
        (**self).domain()
    }
    fn extrapolate(&self) -> Extrapolate {
        (**self).extrapolate()
    }
    fn kinematics_in_domain(&self, t: f64, order: usize, hint: &mut usize) -> PositionKinematics {
        (**self).kinematics_in_domain(t, order, hint)
    }
    fn work_per_point(&self) -> usize {
        (**self).work_per_point()
    }
}

impl<P: PositionPath + ?Sized> PositionPath for std::sync::Arc<P> {
    fn domain(&self) -> (f64, f64) {
        (**self).domain()
    }
    fn extrapolate(&self) -> Extrapolate {
        (**self).extrapolate()
    }
    fn kinematics_in_domain(&self, t: f64, order: usize, hint: &mut usize) -> PositionKinematics {
        (**self).kinematics_in_domain(t, order, hint)
    }
    fn work_per_point(&self) -> usize {
        (**self).work_per_point()
    }
}

/// `p(t) = p_0 + Σ_{i=1..n} Δp_i B̃_i(t)` over a cumulative basis `B` (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct PositionCurve<B> {
    basis: B,
    points: Vec<Vec3>,
    deltas: Vec<Vec3>,
    extrapolate: Extrapolate,
}

/// Bézier curve in R³ of any degree (Bernstein basis over a time interval).
pub type PositionBezier = PositionCurve<BernsteinBasis>;
/// B-spline in R³ of any order on any knots (de Boor).
pub type PositionBSpline = PositionCurve<KnotBasis>;
/// Uniform B-spline in R³ with reflected phantom ends (the quaternion uniform default's twin).
pub type UniformPositionBSpline = PositionCurve<UniformBasis>;
/// Piecewise cubic Hermite curve in R³ (the twin of [`HermiteSpline`](crate::HermiteSpline)).
pub type PositionHermiteSpline = PositionCurve<PiecewiseHermiteBasis>;

impl TimeOrigin for PositionBSpline {
    fn with_time_origin(mut self, origin: f64) -> Result<Self> {
        self.basis = self.basis.with_origin(origin)?;
        Ok(self)
    }
}

/// Checks that every point is finite.
pub(crate) fn check_points(arg: &'static str, points: &[Vec3]) -> Result<()> {
    match points.iter().position(|p| !p.is_finite()) {
        Some(i) => Err(Error::NonFinite { arg, index: i }),
        None => Ok(()),
    }
}

impl<B: CumulativeBasis> PositionCurve<B> {
    /// The curve with control points `points` (`basis.num_controls()` of them, finite).
    pub fn from_points(basis: B, points: &[Vec3]) -> Result<Self> {
        let need = basis.num_controls();
        if points.len() != need {
            return Err(if points.len() < need {
                Error::TooFew { arg: "positions", got: points.len(), need }
            } else {
                Error::WrongCount { arg: "positions", got: points.len(), expected: need }
            });
        }
        check_points("positions", points)?;
        let mut deltas = Vec::with_capacity(points.len());
        deltas.push(Vec3::ZERO);
        deltas.extend(points.windows(2).map(|w| w[1] - w[0]));
        Ok(PositionCurve { basis, points: points.to_vec(), deltas, extrapolate: Extrapolate::Error })
    }

    /// Sets what happens outside the domain.
    pub fn with_extrapolate(mut self, e: Extrapolate) -> Self {
        self.extrapolate = e;
        self
    }

    /// The basis.
    pub fn basis(&self) -> &B {
        &self.basis
    }

    /// The control points `p_0 .. p_n` (including phantoms for the uniform B-spline).
    pub fn control_points(&self) -> &[Vec3] {
        &self.points
    }

    #[inline(always)]
    fn eval_with(&self, t: f64, order: usize, hint: &mut usize, buf: &mut [[f64; 4]]) -> PositionKinematics {
        let span = self.basis.locate(t, *hint);
        *hint = span;
        let ActiveSpan { first, count } = self.basis.eval(span, t, order, buf);
        let mut k = PositionKinematics { position: self.points[first - 1], ..Default::default() };
        for (j, b) in buf[..count].iter().enumerate() {
            let d = self.deltas[first + j];
            k.position += d * b[0];
            if order >= 1 {
                k.velocity += d * b[1];
            }
            if order >= 2 {
                k.acceleration += d * b[2];
            }
            if order >= 3 {
                k.jerk += d * b[3];
            }
        }
        k
    }
}

impl<B: CumulativeBasis> PositionPath for PositionCurve<B> {
    fn domain(&self) -> (f64, f64) {
        self.basis.domain()
    }

    fn extrapolate(&self) -> Extrapolate {
        self.extrapolate
    }

    fn kinematics_in_domain(&self, t: f64, order: usize, hint: &mut usize) -> PositionKinematics {
        crate::basis::with_scratch(self.basis.max_active(), |buf| self.eval_with(t, order, hint, buf))
    }

    fn work_per_point(&self) -> usize {
        self.basis.max_active().max(1)
    }
}

impl PositionCurve<BernsteinBasis> {
    /// The Bézier curve of degree `n = points.len() − 1 ≥ 1` over `times = (t0, t1)`:
    /// `p(t) = Σ p_i C(n,i)(1−u)^{n−i}u^i`, `u = (t − t0)/(t1 − t0)`.
    pub fn bezier(points: &[Vec3], times: (f64, f64)) -> Result<Self> {
        if points.len() < 2 {
            return Err(Error::TooFew { arg: "positions", got: points.len(), need: 2 });
        }
        Self::from_points(BernsteinBasis::new(points.len() - 1, times.0, times.1)?, points)
    }

    /// The cubic Hermite curve from `p_a` at `t0` to `p_b` at `t1` with velocities `v_a`, `v_b`
    /// (length/time): the cubic Bézier with controls `p_a, p_a + v_a h/3, p_b − v_b h/3, p_b`,
    /// `h = t1 − t0`.
    ///
    /// ```
    /// use quatcurve::{PositionBezier, PositionPath, Vec3};
    /// let c = PositionBezier::hermite(Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0),
    ///     Vec3::new(0.0, 2.0, 0.0), Vec3::ZERO, (0.0, 2.0)).unwrap();
    /// let k = c.position_kinematics(0.0, 1).unwrap();
    /// assert!((k.velocity - Vec3::new(0.0, 2.0, 0.0)).norm() < 1e-14);
    /// assert!((c.position(2.0).unwrap() - Vec3::new(1.0, 0.0, 0.0)).norm() < 1e-14);
    /// ```
    pub fn hermite(p_a: Vec3, p_b: Vec3, v_a: Vec3, v_b: Vec3, times: (f64, f64)) -> Result<Self> {
        check_points("p_a", &[p_a])?;
        check_points("p_b", &[p_b])?;
        check_points("v_a", &[v_a])?;
        check_points("v_b", &[v_b])?;
        let basis = BernsteinBasis::new(3, times.0, times.1)?;
        let h = times.1 - times.0;
        Self::from_points(basis, &[p_a, p_a + v_a * (h / 3.0), p_b - v_b * (h / 3.0), p_b])
    }
}

impl PositionCurve<KnotBasis> {
    /// The B-spline `p(t) = Σ p_i B_{i,k}(t)` of order `k` (degree `k − 1`) on knots
    /// `t_0 ≤ … ≤ t_{n+k}`; domain `[t_{k−1}, t_{n+1}]` (scipy's `BSpline(knots, points, k−1)`).
    pub fn new(order: usize, knots: &[f64], points: &[Vec3]) -> Result<Self> {
        let basis = KnotBasis::new(order, knots, points.len())?;
        Self::from_points(basis, points)
    }

    /// The interpolating B-spline of order `k` through `points[i]` at `times[i]` (strictly
    /// increasing, at least `k` of them) on the not-a-knot knots of [`not_a_knot_knots`]: the
    /// same curve as scipy's `make_interp_spline(times, points, k − 1)`. The collocation system
    /// `Σ_j c_j B_j(t_i) = p_i` is banded and solved by banded Gaussian elimination, O(n k²).
    /// Far-off absolute times (Unix seconds) are solved relative to the first one, so the midpoint
    /// knots of odd orders do not round ([`KnotBasis::with_origin`]).
    pub fn interpolate(order: usize, times: &[f64], points: &[Vec3]) -> Result<Self> {
        if times.len() != points.len() {
            return Err(Error::WrongCount { arg: "positions", got: points.len(), expected: times.len() });
        }
        crate::origin::solve_relative(times, &[], |ts, _| {
            let knots = not_a_knot_knots(order, ts)?;
            Self::interpolate_with_knots(order, &knots, ts, points)
        })
    }

    /// The B-spline of order `k` on `knots` through `points[i]` at `times[i]` (as many times as
    /// control points; they must satisfy Schoenberg–Whitney: `t_j < τ_j < t_{j+k}` for the j-th
    /// sorted time τ_j, else an error names the offending time).
    pub fn interpolate_with_knots(order: usize, knots: &[f64], times: &[f64], points: &[Vec3]) -> Result<Self> {
        check_times("times", times, true)?;
        check_points("positions", points)?;
        if times.len() != points.len() {
            return Err(Error::WrongCount { arg: "positions", got: points.len(), expected: times.len() });
        }
        let basis = KnotBasis::new(order, knots, times.len())?;
        let (a, b) = basis.domain();
        for (i, &t) in times.iter().enumerate() {
            if t < a || t > b {
                return Err(Error::OutOfDomain { arg: "times", index: i, t, start: a, end: b });
            }
        }
        let ctrl = solve_collocation(&basis, times, points)?;
        Self::from_points(basis, &ctrl)
    }
}

impl PositionCurve<PiecewiseHermiteBasis> {
    /// The piecewise cubic Hermite curve through `points[i]` at `times[i]` (strictly increasing,
    /// ≥ 2) with velocities `velocities[i]` (scipy's `CubicHermiteSpline`), C¹, on the basis of
    /// [`HermiteSpline`](crate::HermiteSpline): per interval the cubic Bézier with controls
    /// `p_i, p_i + v_i h_i/3, p_{i+1} − v_{i+1} h_i/3, p_{i+1}`, `h_i = t_{i+1} − t_i`.
    /// `velocities = None`: the three-point estimate of [`three_point_velocities`].
    pub fn new(times: &[f64], points: &[Vec3], velocities: Option<&[Vec3]>) -> Result<Self> {
        let basis = PiecewiseHermiteBasis::new(times)?;
        if points.len() != times.len() {
            return Err(Error::WrongCount { arg: "positions", got: points.len(), expected: times.len() });
        }
        check_points("positions", points)?;
        let est;
        let v = match velocities {
            Some(v) => {
                if v.len() != times.len() {
                    return Err(Error::WrongCount { arg: "velocities", got: v.len(), expected: times.len() });
                }
                check_points("velocities", v)?;
                v
            }
            None => {
                est = three_point_velocities(times, points);
                &est[..]
            }
        };
        let n = times.len() - 1;
        let mut ctrl = Vec::with_capacity(3 * n + 1);
        ctrl.push(points[0]);
        for i in 0..n {
            let h = times[i + 1] - times[i];
            ctrl.push(points[i] + v[i] * (h / 3.0));
            ctrl.push(points[i + 1] - v[i + 1] * (h / 3.0));
            ctrl.push(points[i + 1]);
        }
        Self::from_points(basis, &ctrl)
    }
}

/// Velocity estimates at keyframes (the R³ twin of
/// [`catmull_rom_velocities`](crate::catmull_rom_velocities)): chord slopes
/// `s_i = (p_i − p_{i−1})/h_{i−1}`, interior `v_i = (h_i s_i + h_{i−1} s_{i+1})/(h_{i−1} + h_i)`
/// (exact for quadratics), ends `v_0 = s_1`, `v_m = s_m`. Needs ≥ 2 strictly increasing times.
pub fn three_point_velocities(times: &[f64], points: &[Vec3]) -> Vec<Vec3> {
    three_point_rates(times, points, |a, b| *b - *a)
}

/// The three-point estimate shared by [`three_point_velocities`] and
/// [`catmull_rom_velocities`](crate::catmull_rom_velocities): chord rates
/// `s_i = chord(k_{i−1}, k_i)/h_{i−1}`, interior `(h_i s_i + h_{i−1} s_{i+1})/(h_{i−1} + h_i)`, ends
/// `s_1`, `s_m`. Fewer than two keyframes give zeros (one per key).
pub(crate) fn three_point_rates<K>(times: &[f64], keys: &[K], chord: impl Fn(&K, &K) -> Vec3) -> Vec<Vec3> {
    let m = times.len().min(keys.len()).saturating_sub(1);
    if m == 0 {
        return vec![Vec3::ZERO; keys.len()];
    }
    let s: Vec<Vec3> = (1..=m).map(|i| chord(&keys[i - 1], &keys[i]) / (times[i] - times[i - 1])).collect();
    (0..=m)
        .map(|i| {
            if i == 0 {
                s[0]
            } else if i == m {
                s[m - 1]
            } else {
                let (hl, hr) = (times[i] - times[i - 1], times[i + 1] - times[i]);
                (s[i - 1] * hr + s[i] * hl) / (hl + hr)
            }
        })
        .collect()
}

/// Not-a-knot knots for interpolation with order `k` at `times` (`N ≥ k` strictly increasing):
/// `k` copies of each end time and, inside, `times[k/2 .. N − k/2]` for even `k` (odd degree) or
/// the midpoints `(times[i] + times[i+1])/2`, `i = (k−1)/2 .. N − 1 − (k−1)/2`, for odd `k` —
/// scipy's `make_interp_spline` choice for degrees 1, 2, 3, 5, ….
pub fn not_a_knot_knots(order: usize, times: &[f64]) -> Result<Vec<f64>> {
    if !(2..=16).contains(&order) {
        return Err(Error::OrderOutOfRange { arg: "order", got: order, min: 2, max: 16 });
    }
    check_times("times", times, true)?;
    check_time_spans("times", times, 2.0 * (order - 1) as f64)?;
    let n = times.len();
    if n < order {
        return Err(Error::TooFew { arg: "times", got: n, need: order });
    }
    Ok(interpolation_knot_vector(order, times, (order - 1) / 2))
}

/// One linear condition on a B-spline: `p^{(deriv)}(t) = value`; `source` names the keyframe
/// index reported if the system is singular there.
#[derive(Clone, Copy, Debug)]
struct Condition {
    t: f64,
    deriv: usize,
    value: Vec3,
    source: usize,
}

/// Solves the square banded system of `conds` (condition `r` the diagonal of control `r`) for the
/// control points: each row `Σ_i p_i B_i^{(d)}(t) = value` (plain basis values from the cumulative
/// ones, [`plain_weights`]) scaled to a largest entry of 1, then block LU of the crate's band
/// module on scalar entries with three right-hand sides, O(n k²). No pivoting: collocation
/// matrices are totally positive (de Boor), and the end rows sit where the orientation solver puts
/// them; a pivot below 1e-12 (relative) names the condition's time as failing Schoenberg–Whitney.
fn solve_conditions<B: CumulativeBasis>(basis: &B, conds: &[Condition]) -> Result<Vec<Vec3>> {
    let n = conds.len();
    solve_mapped(basis, conds, n, |i| (i < n).then_some(i), |r| r)
}

/// [`solve_conditions`] on an `n × n` matrix with maps: control `i` of the basis is matrix column
/// `col(i)` (`None`: none), condition `r` is matrix row `diag(r)`. Returns the solution by column.
fn solve_mapped<B: CumulativeBasis>(
    basis: &B,
    conds: &[Condition],
    n: usize,
    col: impl Fn(usize) -> Option<usize>,
    diag: impl Fn(usize) -> usize,
) -> Result<Vec<Vec3>> {
    let mut buf = vec![[0.0f64; 4]; basis.max_active().max(1)];
    let mut hint = 0;
    let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    let mut rhs: Vec<Vec3> = vec![Vec3::ZERO; n];
    let mut source = vec![0; n];
    for (r, c) in conds.iter().enumerate() {
        hint = basis.locate(c.t, hint);
        let ActiveSpan { first, count } = basis.eval(hint, c.t, c.deriv, &mut buf);
        let row: Vec<(usize, f64)> =
            plain_weights(first, count, c.deriv, |a| buf[a][c.deriv]).filter_map(|(i, v)| col(i).map(|u| (u, v))).collect();
        let scale = row.iter().fold(0.0f64, |m, (_, v)| m.max(v.abs()));
        if !(scale > 0.0) || !scale.is_finite() {
            return Err(singular(c.source));
        }
        let d = diag(r);
        rows[d] = row.into_iter().map(|(i, v)| (i, v / scale)).collect();
        rhs[d] = c.value / scale;
        source[d] = c.source;
    }
    let profile: Vec<(usize, usize)> =
        rows.iter().enumerate().map(|(r, row)| row.iter().fold((r, r), |(lo, hi), &(i, _)| (lo.min(i), hi.max(i)))).collect();
    let mut a: BlockBand<f64> = BlockBand::new(&profile);
    for (r, row) in rows.iter().enumerate() {
        for &(i, v) in row {
            a.add(r, i, &v);
        }
    }
    for r in 0..n {
        // (the stored pivot is its inverse)
        if a.factor_row(r, "B-spline interpolation (collocation matrix)").is_err() || !(a.diag_block(r).abs() < 1e12) {
            return Err(singular(source[r]));
        }
    }
    a.solve(&mut rhs);
    if let Some(i) = rhs.iter().position(|v| !v.is_finite()) {
        return Err(singular(source[i]));
    }
    Ok(rhs)
}

fn singular(index: usize) -> Error {
    Error::InvalidValue {
        arg: "times",
        index: Some(index),
        reason: "times do not fit the knots (Schoenberg-Whitney condition fails)",
    }
}

/// Solves the collocation system `Σ_j c_j B_j(t_i) = p_i`.
fn solve_collocation<B: CumulativeBasis>(basis: &B, times: &[f64], points: &[Vec3]) -> Result<Vec<Vec3>> {
    let conds: Vec<Condition> = times
        .iter()
        .zip(points)
        .enumerate()
        .map(|(i, (&t, &p))| Condition { t, deriv: 0, value: p, source: i })
        .collect();
    solve_conditions(basis, &conds)
}

/// Knots for interpolation with end conditions, as the quaternion `BSpline::interpolate` uses:
/// `k`-fold end knots at `times[0]`, `times[m]`; inside, the keyframe times `times[1..m]` for even
/// `k` or the midpoints `(times[j] + times[j+1])/2` for odd `k`. `m + 1 + 2⌊(k−1)/2⌋` controls.
pub fn interpolation_knots(order: usize, times: &[f64]) -> Result<Vec<f64>> {
    if !(2..=16).contains(&order) {
        return Err(Error::OrderOutOfRange { arg: "order", got: order, min: 2, max: 16 });
    }
    if times.len() < 2 {
        return Err(Error::TooFew { arg: "times", got: times.len(), need: 2 });
    }
    check_times("times", times, true)?;
    check_time_spans("times", times, 2.0 * (order - 1) as f64)?;
    Ok(interpolation_knot_vector(order, times, 0))
}

impl PositionCurve<KnotBasis> {
    /// The order-`k` (2..=6) B-spline through `points[j]` at `times[j]` (strictly increasing, ≥ 2) on
    /// [`interpolation_knots`] with `e = ⌊(k−1)/2⌋` end conditions per end ([`EndCondition`]:
    /// natural or clamped to a velocity; periodic for both: [`PositionCurve::interpolate_periodic`]) —
    /// the R³ twin of the quaternion `BSpline::interpolate`. For `k = 4` and natural ends this is
    /// the natural cubic spline (scipy's `make_interp_spline(times, points, 3, bc_type="natural")`).
    /// C^{k−2}. Solved as one banded linear system.
    ///
    /// ```
    /// use quatcurve::{EndCondition, PositionBSpline, PositionPath, Vec3};
    /// let t = [0.0, 1.0, 2.5, 3.0];
    /// let p: Vec<Vec3> = t.iter().map(|&x| Vec3::new(x, x * x, 1.0)).collect();
    /// let c = PositionBSpline::interpolate_ends(&t, &p, 4, EndCondition::Natural, EndCondition::Natural).unwrap();
    /// assert!((c.position(2.5).unwrap() - p[2]).norm() < 1e-12);
    /// assert!(c.position_kinematics(0.0, 2).unwrap().acceleration.norm() < 1e-10);
    /// ```
    pub fn interpolate_ends(
        times: &[f64],
        points: &[Vec3],
        order: usize,
        start: EndCondition,
        end: EndCondition,
    ) -> Result<Self> {
        // (far-off absolute times: solved relative to the first, as `fit`)
        crate::origin::solve_relative(times, &[], |ts, _| Self::interpolate_ends_relative(ts, points, order, start, end))
    }

    fn interpolate_ends_relative(
        times: &[f64],
        points: &[Vec3],
        order: usize,
        start: EndCondition,
        end: EndCondition,
    ) -> Result<Self> {
        if !(2..=6).contains(&order) {
            // e = ⌊(k−1)/2⌋ end conditions need derivatives up to e + 1 ≤ 3.
            return Err(Error::OrderOutOfRange { arg: "order", got: order, min: 2, max: 6 });
        }
        let knots = interpolation_knots(order, times)?;
        if points.len() != times.len() {
            return Err(Error::WrongCount { arg: "positions", got: points.len(), expected: times.len() });
        }
        check_points("positions", points)?;
        for (arg, c, other) in [("start", start, end), ("end", end, start)] {
            match c {
                EndCondition::Clamped(v) => check_points(arg, &[v])?,
                EndCondition::Periodic if other == EndCondition::Periodic => {
                    return Self::interpolate_periodic(times, points, order);
                }
                EndCondition::Periodic => {
                    return Err(Error::InvalidValue { arg, index: None, reason: "periodic must be given for both start and end" });
                }
                EndCondition::Natural => {}
            }
        }
        let e = (order - 1) / 2;
        let m = times.len() - 1;
        let ends = |c: EndCondition, t: f64, source: usize| end_conditions(c, e).map(move |(deriv, value)| Condition { t, deriv, value, source });
        let mut conds = Vec::with_capacity(m + 1 + 2 * e);
        conds.push(Condition { t: times[0], deriv: 0, value: points[0], source: 0 });
        conds.extend(ends(start, times[0], 0));
        conds.extend((1..m).map(|j| Condition { t: times[j], deriv: 0, value: points[j], source: j }));
        // (in the order of the orientation solver's rows: the first end condition last)
        conds.extend(ends(end, times[m], m).collect::<Vec<_>>().into_iter().rev());
        conds.push(Condition { t: times[m], deriv: 0, value: points[m], source: m });
        let basis = KnotBasis::new(order, &knots, conds.len())?;
        let ctrl = solve_conditions(&basis, &conds)?;
        Self::from_points(basis, &ctrl)
    }
}

impl PositionCurve<KnotBasis> {
    /// The closed B-spline of even order `k` (2, 4 or 6) through `points[j]` at `times[j]`
    /// (strictly increasing, ≥ 3), `j = 0..m`, with `points[m]` the same as `points[0]` (to 1e-9
    /// of the points' spread; the curve passes through `points[0]` at both ends): C^{k−2} across
    /// the seam, `p^{(d)}(t_0) = p^{(d)}(t_m)` for `d ≤ k − 2`. The knots are those of the periodic
    /// orientation interpolation (the times continued by the period `T = t_m − t_0`, `m + k − 1`
    /// controls, the last `k − 1` repeating the first); the cyclic collocation system is
    /// interleaved (`0, m−1, 1, m−2, …`) into a band and solved in O(m k²). The curve of scipy's
    /// `make_interp_spline(times, points, k − 1, bc_type="periodic")`.
    ///
    /// ```
    /// use quatcurve::{PositionBSpline, PositionPath, Vec3};
    /// let t = [0.0, 1.0, 2.5, 3.0, 4.0];
    /// let p = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.5], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]].map(Vec3::from_array);
    /// let c = PositionBSpline::interpolate_periodic(&t, &p, 4).unwrap();
    /// let (a, b) = (c.position_kinematics(0.0, 2).unwrap(), c.position_kinematics(4.0, 2).unwrap());
    /// assert!((a.velocity - b.velocity).norm() < 1e-9 && (a.acceleration - b.acceleration).norm() < 1e-9);
    /// ```
    pub fn interpolate_periodic(times: &[f64], points: &[Vec3], order: usize) -> Result<Self> {
        crate::origin::solve_relative(times, &[], |ts, _| Self::interpolate_periodic_relative(ts, points, order))
    }

    fn interpolate_periodic_relative(times: &[f64], points: &[Vec3], order: usize) -> Result<Self> {
        if !(2..=6).contains(&order) {
            return Err(Error::OrderOutOfRange { arg: "order", got: order, min: 2, max: 6 });
        }
        if order % 2 == 1 {
            return Err(Error::InvalidValue { arg: "order", index: None, reason: "periodic interpolation needs an even order (2, 4 or 6)" });
        }
        if times.len() < 3 {
            return Err(Error::TooFew { arg: "times", got: times.len(), need: 3 });
        }
        check_times("times", times, true)?;
        check_time_spans("times", times, 2.0 * (order - 1) as f64)?;
        if points.len() != times.len() {
            return Err(Error::WrongCount { arg: "positions", got: points.len(), expected: times.len() });
        }
        check_points("positions", points)?;
        let m = times.len() - 1;
        let spread = points.iter().fold(0.0f64, |s, p| s.max((*p - points[0]).norm()));
        if (points[m] - points[0]).norm() > 1e-9 * spread {
            return Err(Error::InvalidValue {
                arg: "positions",
                index: Some(m),
                reason: "periodic: the last position must be the same as the first",
            });
        }
        let n = m + order - 1;
        let basis = KnotBasis::new(order, &periodic_knot_vector(order, times), n)?;
        // unknown u (control u, u + m, ...) at matrix position pos(u): the cyclic band as a band
        let pos = |u: usize| if 2 * u < m { 2 * u } else { 2 * (m - 1 - u) + 1 };
        let half = order / 2 - 1;
        let conds: Vec<Condition> =
            (0..m).map(|j| Condition { t: times[j], deriv: 0, value: points[j], source: j }).collect();
        let x = solve_mapped(&basis, &conds, m, |i| Some(pos(i % m)), |r| pos((r + half) % m))?;
        let ctrl: Vec<Vec3> = (0..n).map(|i| x[pos(i % m)]).collect();
        Self::from_points(basis, &ctrl)
    }

    /// The least-squares B-spline of order `k` on `knots` (`n + k` values, `n` control points)
    /// through samples `points[s]` at `times[s]` (finite, non-decreasing, inside the knots'
    /// domain): the control points minimising
    ///
    /// `Σ_s w_s |p(t_s) − y_s|² + λ ∫ |p''(t)|² dt`
    ///
    /// (weights `w_s ≥ 0`, default 1, not all zero; `λ = smoothing ≥ 0`; the integral over the whole
    /// domain, exact: Gauss–Legendre with `max(k − 2, 1)` nodes per knot span, where `|p''|²` is a
    /// polynomial of degree `2k − 6`). The problem is linear: the normal equations
    /// `(Bᵀ W B + λ G) c = Bᵀ W y` (`G` the Gram matrix of the second derivatives) are symmetric,
    /// positive definite when the samples and the smoothing determine every control, and banded
    /// (bandwidth `k − 1`): banded LU without pivoting, O(n k²). `λ` is in time³ with
    /// dimensionless weights, the units of [`BSpline::fit`](crate::BSpline::fit)'s smoothing, so a
    /// motion can smooth both halves with one `λ`. With `λ = 0` it is scipy's
    /// `make_lsq_spline(times, points, knots, k − 1, w=√w)`. Returns the curve and the weighted RMS
    /// residual `sqrt(Σ w_s |p(t_s) − y_s|² / Σ w_s)` (length).
    ///
    /// ```
    /// use quatcurve::{PositionBSpline, PositionPath, Vec3};
    /// let ts: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
    /// let ys: Vec<Vec3> = ts.iter().map(|&t| Vec3::new(t, t * t, 1.0)).collect();
    /// let knots = [0.0, 0.0, 0.0, 0.0, 2.0, 4.9, 4.9, 4.9, 4.9];
    /// let (c, rms) = PositionBSpline::fit(4, &knots, &ts, &ys, None, 0.0).unwrap();
    /// assert!(rms < 1e-12 && (c.position(1.0).unwrap() - Vec3::new(1.0, 1.0, 1.0)).norm() < 1e-12);
    /// ```
    ///
    /// Far-off absolute times (Unix seconds) are fitted relative to the first one, the knots then
    /// measured from it ([`KnotBasis::with_origin`]).
    pub fn fit(order: usize, knots: &[f64], times: &[f64], points: &[Vec3], weights: Option<&[f64]>, smoothing: f64) -> Result<(Self, f64)> {
        crate::origin::solve_relative(times, &[knots], |ts, t0| Self::fit_relative(order, &relative(knots, t0), ts, points, weights, smoothing))
    }

    /// [`fit`](Self::fit) on `knots` measured from `origin` (an orientation curve's
    /// [`KnotBasis::origin`], so that both halves of a motion share one basis), at absolute `times`.
    pub fn fit_from(origin: f64, order: usize, knots: &[f64], times: &[f64], points: &[Vec3], weights: Option<&[f64]>, smoothing: f64) -> Result<(Self, f64)> {
        crate::origin::solve_from(origin, times, |ts| Self::fit_relative(order, knots, ts, points, weights, smoothing))
    }

    fn fit_relative(order: usize, knots: &[f64], times: &[f64], points: &[Vec3], weights: Option<&[f64]>, smoothing: f64) -> Result<(Self, f64)> {
        if !(2..=16).contains(&order) {
            return Err(Error::OrderOutOfRange { arg: "order", got: order, min: 2, max: 16 });
        }
        if knots.len() <= order {
            return Err(Error::TooFew { arg: "knots", got: knots.len(), need: 2 * order });
        }
        let n = knots.len() - order;
        let basis = KnotBasis::new(order, knots, n)?;
        check_times("times", times, false)?;
        if points.len() != times.len() {
            return Err(Error::WrongCount { arg: "positions", got: points.len(), expected: times.len() });
        }
        check_points("positions", points)?;
        let (a, b) = basis.domain();
        if let Some(i) = times.iter().position(|&t| t < a || t > b) {
            return Err(Error::OutOfDomain { arg: "times", index: i, t: times[i], start: a, end: b });
        }
        let w = match weights {
            Some(w) if w.len() != times.len() => return Err(Error::WrongCount { arg: "weights", got: w.len(), expected: times.len() }),
            Some(w) => {
                if let Some(i) = w.iter().position(|v| !v.is_finite()) {
                    return Err(Error::NonFinite { arg: "weights", index: i });
                }
                if let Some(i) = w.iter().position(|&v| v < 0.0) {
                    return Err(Error::InvalidValue { arg: "weights", index: Some(i), reason: "must be >= 0" });
                }
                w
            }
            None => &[][..],
        };
        let weight = |s: usize| if w.is_empty() { 1.0 } else { w[s] };
        let wsum: f64 = (0..times.len()).map(weight).sum();
        if !(wsum > 0.0) || !wsum.is_finite() {
            return Err(Error::InvalidValue { arg: "weights", index: None, reason: "must not be all zero (and their sum finite)" });
        }
        if !(smoothing >= 0.0) || !smoothing.is_finite() {
            return Err(Error::InvalidValue { arg: "smoothing", index: None, reason: "must be finite and >= 0" });
        }
        let bw = order - 1;
        let profile: Vec<(usize, usize)> = (0..n).map(|r| (r.saturating_sub(bw), (r + bw).min(n - 1))).collect();
        let mut ata: BlockBand<f64> = BlockBand::new(&profile);
        let mut rhs = vec![Vec3::ZERO; n];
        let mut buf = vec![[0.0f64; 4]; basis.max_active().max(1)];
        let mut row: Vec<(usize, f64)> = Vec::with_capacity(order);
        let mut hint = 0;
        // adds `weight · r rᵀ` (and `weight · r y` to the right-hand side) for the basis row of
        // derivative `d` at `t`
        let mut add_row = |t: f64, d: usize, weight: f64, y: Vec3, ata: &mut BlockBand<f64>, rhs: &mut [Vec3]| {
            hint = basis.locate(t, hint);
            let ActiveSpan { first, count } = basis.eval(hint, t, d, &mut buf);
            row.clear();
            row.extend(plain_weights(first, count, d, |a| buf[a][d]).filter(|&(i, _)| i < n));
            for &(i, bi) in &row {
                rhs[i] += y * (weight * bi);
                for &(j, bj) in &row {
                    ata.add(i, j, &(weight * bi * bj));
                }
            }
        };
        for (s, (&t, &y)) in times.iter().zip(points).enumerate() {
            if weight(s) > 0.0 {
                add_row(t, 0, weight(s), y, &mut ata, &mut rhs);
            }
        }
        if smoothing > 0.0 && order > 2 {
            for (t, wq) in span_nodes(&basis.breakpoints(), (order - 2).max(1)) {
                add_row(t, 2, smoothing * wq, Vec3::ZERO, &mut ata, &mut rhs);
            }
        }
        for r in 0..n {
            let d = *ata.diag_block(r);
            // (the stored pivot is its inverse) a pivot below 1e-12 of its diagonal entry is
            // round-off: the data and the smoothing do not determine this control
            let ok = ata.factor_row(r, "position fit").is_ok() && {
                let inv = *ata.diag_block(r);
                d > 0.0 && inv > 0.0 && inv * d < 1e12
            };
            if !ok {
                return Err(Error::InvalidValue {
                    arg: "times",
                    index: None,
                    reason: "the samples do not determine every control point (a knot span without enough weighted \
                             samples); give smoothing > 0 or fewer control points",
                });
            }
        }
        ata.solve(&mut rhs);
        if rhs.iter().any(|v| !v.is_finite()) {
            return Err(Error::InvalidValue { arg: "positions", index: None, reason: "too large: the fitted control points overflow" });
        }
        let c = Self::from_points(basis, &rhs)?;
        let mut hint = 0;
        let sq: f64 = times.iter().zip(points).enumerate()
            .map(|(s, (&t, &y))| weight(s) * (c.kinematics_in_domain(t, 0, &mut hint).position - y).norm_squared())
            .sum();
        Ok((c, (sq / wsum).sqrt()))
    }
}

impl PositionCurve<UniformBasis> {
    /// The uniform B-spline of order `k` through `p_0` at `t = 0` and `p_n` at `t = n`; see
    /// [`UniformPositionBSpline::with_times`].
    pub fn uniform(order: usize, points: &[Vec3]) -> Result<Self> {
        Self::with_times(order, points, 0.0, 1.0)
    }

    /// The uniform B-spline of order `k` over `[t0, t0 + n·dt]` with `p_i` placed at `t0 + i·dt`
    /// and `m = ⌊(k−1)/2⌋` phantom points at each end continuing the end steps linearly,
    /// `p_{−r} = p_0 − r v`, `p_{n+r} = p_n + r v'`, with `v`, `v'` chosen so that the curve starts
    /// at `p_0` and ends at `p_n` — the R³ twin of [`UniformBSpline::with_times`](crate::UniformBSpline::with_times).
    /// For `k = 4`, `v = p_1 − p_0` and `v' = p_n − p_{n−1}`: the reflected phantoms
    /// `p_{−1} = 2p_0 − p_1`, `p_{n+1} = 2p_n − p_{n−1}`.
    ///
    /// ```
    /// use quatcurve::{UniformPositionBSpline, PositionPath, Vec3};
    /// let p: Vec<Vec3> = (0..5).map(|i| Vec3::new(i as f64, (i * i) as f64, 0.0)).collect();
    /// let c = UniformPositionBSpline::uniform(4, &p).unwrap();
    /// assert!((c.control_points()[0] - (p[0] * 2.0 - p[1])).norm() < 1e-12);
    /// assert!((c.position(4.0).unwrap() - p[4]).norm() < 1e-12);
    /// ```
    pub fn with_times(order: usize, points: &[Vec3], t0: f64, dt: f64) -> Result<Self> {
        let basis = UniformBasis::new(order, points.len(), t0, dt)?;
        check_points("positions", points)?;
        let ext = crate::basis::phantoms::uniform_phantoms(&basis, points)?;
        Self::from_points(basis, &ext)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Curve, Quat, UniformBSpline};

    /// Plain de Boor's algorithm (triangular scheme on the control points), written apart from
    /// the basis code.
    fn de_boor(k: usize, knots: &[f64], ctrl: &[Vec3], t: f64) -> Vec3 {
        let n = ctrl.len() - 1;
        let mut l = k - 1;
        while l < n && knots[l + 1] <= t {
            l += 1;
        }
        let mut d: Vec<Vec3> = (0..k).map(|j| ctrl[j + l + 1 - k]).collect();
        for r in 1..k {
            for j in (r..k).rev() {
                let i = j + l + 1 - k;
                let den = knots[i + k - r] - knots[i];
                let alpha = if den > 0.0 { (t - knots[i]) / den } else { 0.0 };
                d[j] = d[j - 1] * (1.0 - alpha) + d[j] * alpha;
            }
        }
        d[k - 1]
    }

    fn pts(n: usize) -> Vec<Vec3> {
        (0..n).map(|i| {
            let x = i as f64;
            Vec3::new(x.sin() * 2.0, (0.7 * x).cos() + 0.1 * x * x, 0.3 * x)
        }).collect()
    }

    #[test]
    fn knot_bspline_matches_naive_de_boor_and_differences() {
        let knots = [0.0, 0.0, 0.0, 0.0, 0.5, 1.1, 1.7, 1.7, 3.2, 4.0, 4.5, 4.5, 4.5, 4.5];
        for k in 2..=5 {
            let kn: Vec<f64> = if k == 4 { knots.to_vec() } else { (0..12 + k).map(|i| 0.4 * i as f64 + 0.01 * (i * i) as f64).collect() };
            let n = kn.len() - k;
            let p = pts(n);
            let c = PositionBSpline::new(k, &kn, &p).unwrap();
            let (a, b) = c.domain();
            for s in 0..=60 {
                let t = a + (b - a) * s as f64 / 60.0;
                let got = c.position(t).unwrap();
                let want = de_boor(k, &kn, &p, t.min(b - 1e-15 * b.abs().max(1.0)).max(a));
                assert!((got - want).norm() < 1e-12, "k={k} t={t}: {got:?} vs {want:?}");
                let h = 1e-5;
                if t - 2.0 * h > a && t + 2.0 * h < b && !kn.iter().any(|&x| (x - t).abs() < 3.0 * h) {
                    let kin = c.position_kinematics(t, 3).unwrap();
                    let f = |t| c.position(t).unwrap();
                    let d1 = (f(t + h) - f(t - h)) / (2.0 * h);
                    assert!((kin.velocity - d1).norm() < 1e-6 * (1.0 + d1.norm()));
                    if k >= 3 {
                        let d2 = (f(t + h) - f(t) * 2.0 + f(t - h)) / (h * h);
                        assert!((kin.acceleration - d2).norm() < 1e-3 * (1.0 + d2.norm()));
                    }
                    if k >= 4 {
                        let g = |t| c.position_kinematics(t, 2).unwrap().acceleration;
                        let d3 = (g(t + h) - g(t - h)) / (2.0 * h);
                        assert!((kin.jerk - d3).norm() < 1e-5 * (1.0 + d3.norm()));
                    }
                }
            }
        }
    }

    #[test]
    fn bezier_matches_de_casteljau() {
        let p = pts(6);
        let c = PositionBezier::bezier(&p, (1.0, 3.0)).unwrap();
        for s in 0..=20 {
            let u = s as f64 / 20.0;
            let mut d = p.clone();
            for r in 1..d.len() {
                for j in 0..d.len() - r {
                    d[j] = d[j] * (1.0 - u) + d[j + 1] * u;
                }
            }
            assert!((c.position(1.0 + 2.0 * u).unwrap() - d[0]).norm() < 1e-12);
        }
    }

    #[test]
    fn cubic_hermite_hits_points_and_velocities() {
        let t = [0.0, 0.5, 1.7, 2.0];
        let p = pts(4);
        let v: Vec<Vec3> = pts(5)[1..].iter().map(|x| *x * 0.5).collect();
        let c = PositionHermiteSpline::new(&t, &p, Some(&v)).unwrap();
        for i in 0..4 {
            let k = c.position_kinematics(t[i], 1).unwrap();
            assert!((k.position - p[i]).norm() < 1e-12);
            // at interior knots the right-hand segment is used; C¹ so the velocity is the same
            assert!((k.velocity - v[i]).norm() < 1e-11, "i={i}");
        }
        // estimated velocities: exact for a quadratic
        let q: Vec<Vec3> = t.iter().map(|&x| Vec3::new(x * x, 1.0 - x, 2.0 * x * x + x)).collect();
        let c = PositionHermiteSpline::new(&t, &q, None).unwrap();
        let v = c.position_kinematics(0.5, 1).unwrap().velocity;
        assert!((v - Vec3::new(1.0, -1.0, 3.0)).norm() < 1e-12);
    }

    #[test]
    fn interpolation_hits_points_for_several_orders() {
        let times = [0.0, 0.3, 1.0, 1.2, 2.5, 3.0, 3.1, 4.0, 5.5];
        let p = pts(times.len());
        for k in 2..=6 {
            let c = PositionBSpline::interpolate(k, &times, &p).unwrap();
            for (i, &t) in times.iter().enumerate() {
                assert!((c.position(t).unwrap() - p[i]).norm() < 1e-10, "k={k} i={i}");
            }
        }
        assert!(matches!(PositionBSpline::interpolate(4, &times[..3], &p[..3]), Err(Error::TooFew { arg: "times", .. })));
        let mut bad = p.clone();
        bad[4].y = f64::NAN;
        assert!(matches!(PositionBSpline::interpolate(4, &times, &bad), Err(Error::NonFinite { arg: "positions", index: 4 })));
    }

    /// Classic natural cubic spline (second-derivative form, tridiagonal Thomas solve) on one
    /// coordinate, written independently of the B-spline code.
    fn natural_cubic(t: &[f64], y: &[f64], x: f64) -> f64 {
        let n = t.len() - 1;
        let h: Vec<f64> = (0..n).map(|i| t[i + 1] - t[i]).collect();
        let mut m = vec![0.0; n + 1];
        if n > 1 {
            let (mut diag, mut rhs) = (vec![0.0; n + 1], vec![0.0; n + 1]);
            let mut sub = vec![0.0; n + 1];
            for i in 1..n {
                sub[i] = h[i - 1];
                diag[i] = 2.0 * (h[i - 1] + h[i]);
                rhs[i] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
            }
            for i in 2..n {
                let f = sub[i] / diag[i - 1];
                diag[i] -= f * h[i - 1];
                rhs[i] -= f * rhs[i - 1];
            }
            for i in (1..n).rev() {
                let up = if i + 1 < n { h[i] * m[i + 1] } else { 0.0 };
                m[i] = (rhs[i] - up) / diag[i];
            }
        }
        let i = (0..n).rev().find(|&i| t[i] <= x).unwrap_or(0);
        let (a, b) = (t[i + 1] - x, x - t[i]);
        m[i] * a.powi(3) / (6.0 * h[i]) + m[i + 1] * b.powi(3) / (6.0 * h[i])
            + (y[i] / h[i] - m[i] * h[i] / 6.0) * a + (y[i + 1] / h[i] - m[i + 1] * h[i] / 6.0) * b
    }

    #[test]
    fn interpolation_with_end_conditions() {
        let times = [0.0, 0.4, 1.0, 1.9, 2.2, 3.5, 4.0];
        let p = pts(times.len());
        let c = PositionBSpline::interpolate_ends(&times, &p, 4, EndCondition::Natural, EndCondition::Natural).unwrap();
        let ys: Vec<f64> = p.iter().map(|v| v.y).collect();
        for s in 0..=80 {
            let x = 4.0 * s as f64 / 80.0;
            assert!((c.position(x).unwrap().y - natural_cubic(&times, &ys, x)).abs() < 1e-11, "x={x}");
        }
        let (va, vb) = (Vec3::new(1.0, -2.0, 0.5), Vec3::new(0.0, 3.0, -1.0));
        for k in 3..=6 {
            for (s, e) in [(EndCondition::Natural, EndCondition::Natural), (EndCondition::Clamped(va), EndCondition::Clamped(vb))] {
                let c = PositionBSpline::interpolate_ends(&times, &p, k, s, e).unwrap();
                for (i, &t) in times.iter().enumerate() {
                    assert!((c.position(t).unwrap() - p[i]).norm() < 1e-10, "k={k} i={i}");
                }
                let (ka, kb) = (c.position_kinematics(0.0, 3).unwrap(), c.position_kinematics(4.0, 3).unwrap());
                match s {
                    EndCondition::Natural => {
                        assert!(ka.acceleration.norm() < 1e-9 && kb.acceleration.norm() < 1e-9, "k={k}");
                        if k >= 5 {
                            assert!(ka.jerk.norm() < 1e-8 && kb.jerk.norm() < 1e-8, "k={k}");
                        }
                    }
                    EndCondition::Clamped(_) => {
                        assert!((ka.velocity - va).norm() < 1e-10 && (kb.velocity - vb).norm() < 1e-10, "k={k}");
                        if k >= 5 {
                            assert!(ka.acceleration.norm() < 1e-8 && kb.acceleration.norm() < 1e-8, "k={k}");
                        }
                    }
                    EndCondition::Periodic => unreachable!("not among the cases"),
                }
            }
        }
        assert!(matches!(PositionBSpline::interpolate_ends(&times, &p, 7, EndCondition::Natural, EndCondition::Natural), Err(Error::OrderOutOfRange { .. })));
        // two keyframes work; NaN velocity is reported
        assert!(PositionBSpline::interpolate_ends(&times[..2], &p[..2], 4, EndCondition::Natural, EndCondition::Natural).is_ok());
        let bad = EndCondition::Clamped(Vec3::new(f64::NAN, 0.0, 0.0));
        assert!(matches!(PositionBSpline::interpolate_ends(&times, &p, 4, bad, EndCondition::Natural), Err(Error::NonFinite { arg: "start", .. })));
    }

    #[test]
    fn uniform_phantoms_interpolate_ends_and_match_quaternion_default_on_one_axis() {
        // About a fixed axis the quaternion uniform B-spline is exp of the scalar one (angles in
        // S³ units), so its rotation angle must equal the x coordinate of the position spline
        // with the same phantom rule — for every order.
        let angles = [0.0, 0.4, 0.5, 1.1, 0.9, 1.6, 2.0];
        let p: Vec<Vec3> = angles.iter().map(|&a| Vec3::new(a, 0.0, 0.0)).collect();
        let q: Vec<Quat> = angles.iter().map(|&a| Quat::exp(Vec3::new(0.0, 0.0, a))).collect();
        for k in 2..=7 {
            let c = UniformPositionBSpline::with_times(k, &p, 1.0, 0.5).unwrap();
            let qc = UniformBSpline::with_times(k, &q, 1.0, 0.5, Default::default()).unwrap();
            let (a, b) = c.domain();
            assert!((c.position(a).unwrap() - p[0]).norm() < 1e-12, "k={k}");
            assert!((c.position(b).unwrap() - p[6]).norm() < 1e-12, "k={k}");
            for s in 0..=30 {
                let t = a + (b - a) * s as f64 / 30.0;
                let lq = qc.eval(t).unwrap().log();
                assert!((c.position(t).unwrap().x - lq.z).abs() < 1e-9, "k={k} t={t}");
            }
        }
        let c = UniformPositionBSpline::uniform(4, &p).unwrap();
        let cp = c.control_points();
        assert!((cp[0] - (p[0] * 2.0 - p[1])).norm() < 1e-12);
        assert!((cp[cp.len() - 1] - (p[6] * 2.0 - p[5])).norm() < 1e-12);
    }

    #[test]
    fn batches_wrap_and_extend_like_single_calls() {
        // (batches used to clamp every outside time, whatever `extrapolate` said)
        let c = PositionBezier::bezier(&pts(4), (0.0, 2.0)).unwrap();
        for e in [Extrapolate::Wrap, Extrapolate::Extend, Extrapolate::Clamp] {
            let c = c.clone().with_extrapolate(e);
            let ts = [-0.7, 0.5, 2.6, 5.1];
            let mut got = Vec::new();
            c.for_each_position(&ts, 2, &mut |_, k| got.push(*k)).unwrap();
            for (t, k) in ts.iter().zip(&got) {
                assert_eq!(*k, c.position_kinematics(*t, 2).unwrap(), "{e:?} t={t}");
            }
        }
        let w = c.clone().with_extrapolate(Extrapolate::Wrap);
        assert!((w.position(2.6).unwrap() - c.position(0.6).unwrap()).norm() < 1e-14);
    }

    #[test]
    fn domain_errors_and_clamp() {
        let c = PositionBezier::bezier(&pts(3), (0.0, 1.0)).unwrap();
        assert!(matches!(c.position(1.5), Err(Error::OutOfDomain { .. })));
        assert!(matches!(c.position(f64::NAN), Err(Error::NonFinite { arg: "t", .. })));
        let c = c.with_extrapolate(Extrapolate::Clamp);
        let k = c.position_kinematics(2.0, 2).unwrap();
        assert_eq!(k.velocity, Vec3::ZERO);
        assert!((k.position - pts(3)[2]).norm() < 1e-14);
        assert!(PositionBezier::bezier(&pts(1), (0.0, 1.0)).is_err());
        assert!(PositionHermiteSpline::new(&[0.0, 0.0], &pts(2), Some(&pts(2))).is_err());
    }
}

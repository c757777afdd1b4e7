//! B-spline quaternion curves through timed keyframes (`BSpline::interpolate`).
//!
//! For keyframes `(t_j, r_j)`, `j = 0..m`, and order `k ∈ 3..=6` the curve is the cumulative
//! B-spline `q(t) = c_0 Π exp(ω_i B̃_{i,k}(t))` (a [`BSpline`](crate::BSpline)) with `q(t_j) = r_j` (as rotations)
//! and `e = ⌊(k−1)/2⌋` end conditions at each end. It is C^{k−2}.
//!
//! **Knots** (the standard choice for interpolation, cf. de Boor): `k`-fold end knots at `t_0` and
//! `t_m`; interior knots at the keyframe times `t_1 .. t_{m−1}` for even `k` and at the midpoints
//! `(t_j + t_{j+1})/2` for odd `k` (so keyframes sit mid-span). That gives `m + 1 + 2e` control
//! rotations. Periodic curves (even `k` only) use the keyframe times continued by the period
//! `T = t_m − t_0` on both sides and `m + k − 1` controls, the last `k − 1` repeating the first.
//!
//! **End conditions** ([`EndCondition`]; rates are physical, body frame): `Natural` — zero angular
//! acceleration `Ω̇` (and, for `k = 5, 6`, zero jerk `Ω̈`); `Clamped(Ω)` — the body angular velocity
//! `Ω` (and, for `k = 5, 6`, zero `Ω̇`); `Periodic` — both ends, first and last keyframe the same
//! rotation, the curve C^{k−2} across the seam.
//!
//! **Solver.** This module states the problem — the knots, one row per unknown control (keyframe
//! rows `Log(q(t_j)⁻¹ r_j) = 0`, end-condition rows on `Ω`, `Ω̇`, `Ω̈`) and, for closed curves, the
//! map from the B-spline's controls to the unknowns — as a system of constraint rows, and
//! hands it to the crate's solver (`solve/`): the commutative start (the linear scalar spline
//! problem on the unwrapped rotation vectors `v_j = Σ Log(r_{i−1}⁻¹ r_i)`), Newton on the control
//! perturbations `c_i ← c_i Exp(δ_i)` with the analytic [`crate::Jacobian`] blocks on a
//! block-banded matrix (cyclic ones interleaved into a band), local repair of stubborn regions,
//! and a continuation from nearly commutative keyframes where that stalls. How it is made fast
//! (100,000 cubic keyframes in about 60 ms; `cargo bench --bench interp`) is told there: the
//! tabulated row basis, chord steps, the single-precision Newton matrix factored from both ends at
//! once (two threads for ≥ 20,000 rows, [`InterpolateOptions::two_threads`], bit-for-bit the same
//! result), continued increments and the local polish of the last few rows.
//!
//! Keyframes `q` and `−q` are the same rotation: neighbours are sign-aligned (the short way) unless
//! `keep_signs`, in which case the S³ path the signs describe is followed.

use crate::solve::iterate::{solve, Settings};
use crate::solve::{Kind, Row, System};
use crate::basis::KnotBasis;
use crate::curve::{normalize_rotations, to_stored_form, CumulativeCurve, CurveOptions};
use crate::error::{check_rate, check_time_spans, check_times, Error, Result};
use crate::quat::{Quat, Vec3};
use crate::threads::two_threads;

/// A condition at one end of an interpolating B-spline (see the [module docs](self)), of the
/// orientation ([`BSpline::interpolate`](crate::BSpline::interpolate); rates are body angular
/// velocities, rad/s) or of a position curve
/// ([`PositionBSpline::interpolate_ends`](crate::PositionBSpline::interpolate_ends); rates are
/// velocities, length/time, and for `Clamped` the acceleration; `Periodic` closes it on the same
/// periodic knots, [`PositionBSpline::interpolate_periodic`](crate::PositionBSpline::interpolate_periodic)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum EndCondition {
    /// Zero body angular acceleration `Ω̇` at the end (orders 5, 6: and zero angular jerk); for
    /// positions zero acceleration (and jerk): the natural spline.
    #[default]
    Natural,
    /// The given physical body angular velocity (rad/s) at the end (orders 5, 6: and `Ω̇ = 0`); for
    /// positions the given velocity (and zero acceleration).
    Clamped(Vec3),
    /// A closed curve: must be given for both ends; first and last keyframes the same rotation.
    Periodic,
}

/// Solver settings for [`BSpline::interpolate_with`](crate::BSpline::interpolate_with).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterpolateOptions {
    /// Form, extrapolation and sign handling of the keyframes and the result.
    pub curve: CurveOptions,
    /// Newton iterations before [`Error::NoConvergence`] (default 50).
    pub max_iterations: usize,
    /// Largest keyframe error accepted, radians (default 1e-12); also the largest rate error
    /// (end-condition rows, weighted by `h^d`, `h` the mean keyframe spacing), up to 1e3 × this at
    /// the round-off floor.
    pub tolerance: f64,
    /// Whether large systems (20,000 rows or more) may use a second thread for the solver's
    /// passes when the machine has a second core (default `true`): rayon's pool with the `rayon`
    /// feature, a scoped thread per pass without it. The result is bit-for-bit the same either way.
    pub two_threads: bool,
}

impl Default for InterpolateOptions {
    fn default() -> Self {
        InterpolateOptions { curve: CurveOptions::default(), max_iterations: 50, tolerance: 1e-12, two_threads: true }
    }
}

/// What the solver did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// Newton iterations on the whole curve after the initial linear solve (continuation stages
    /// included; not the local repairs' iterations on a few rows each, see the module docs).
    pub iterations: usize,
    /// Largest keyframe error `|Log(q(t_j)⁻¹ r_j)|` at the end, radians.
    pub max_keyframe_error: f64,
}


impl CumulativeCurve<KnotBasis> {
    /// The order-`k` B-spline quaternion curve through `rotations[j]` at `times[j]` (strictly
    /// increasing, at least 2; 3 for periodic curves) with end conditions `start`, `end`; see the
    /// [module docs](crate::interpolate) for knots, conditions and solver.
    ///
    /// ```
    /// use quatcurve::{BSpline, Curve, EndCondition, Quat, Vec3};
    /// let times = [0.0, 0.5, 1.7, 2.0, 3.1];
    /// let keys: Vec<Quat> = (0..5).map(|i| Quat::from_rotation_vector(
    ///     Vec3::new(0.4 * i as f64, (i as f64).sin(), 0.2))).collect();
    /// let c = BSpline::interpolate(&times, &keys, 4, EndCondition::Natural, EndCondition::Natural,
    ///     Default::default()).unwrap();
    /// for (t, k) in times.iter().zip(&keys) {
    ///     assert!(c.eval(*t).unwrap().dot(*k).abs() > 1.0 - 1e-15);
    /// }
    /// assert!(c.kinematics(0.0, 2).unwrap().alpha.norm() < 1e-9);
    /// ```
    pub fn interpolate(
        times: &[f64],
        rotations: &[Quat],
        order: usize,
        start: EndCondition,
        end: EndCondition,
        opts: CurveOptions,
    ) -> Result<Self> {
        let o = InterpolateOptions { curve: opts, ..Default::default() };
        Self::interpolate_with(times, rotations, order, start, end, &o).map(|(c, _)| c)
    }

    /// [`BSpline::interpolate`](crate::BSpline::interpolate) with solver settings; also returns a [`SolveReport`].
    ///
    /// Far-off absolute times (Unix seconds) are solved relative to the first one and the knots
    /// measured from it ([`KnotBasis::with_origin`]): the curve through the relative times, exactly.
    pub fn interpolate_with(
        times: &[f64],
        rotations: &[Quat],
        order: usize,
        start: EndCondition,
        end: EndCondition,
        opts: &InterpolateOptions,
    ) -> Result<(Self, SolveReport)> {
        crate::origin::solve_relative(times, &[], |ts, _| Self::interpolate_relative(ts, rotations, order, start, end, opts))
    }

    /// [`interpolate_with`](Self::interpolate_with) on the times as given.
    fn interpolate_relative(
        times: &[f64],
        rotations: &[Quat],
        order: usize,
        start: EndCondition,
        end: EndCondition,
        opts: &InterpolateOptions,
    ) -> Result<(Self, SolveReport)> {
        check_keyframe_problem(times, rotations, order, [start, end], opts.tolerance, 1)?;
        let periodic = start == EndCondition::Periodic || end == EndCondition::Periodic;
        let mut keys = normalize_rotations("rotations", rotations, opts.curve.keep_signs)?;
        let mut conds = [start, end];
        for (c, arg) in conds.iter_mut().zip(["start", "end"]) {
            match *c {
                EndCondition::Periodic if !(start == end) => {
                    return Err(Error::InvalidValue {
                        arg,
                        index: None,
                        reason: "periodic must be given for both start and end",
                    });
                }
                // Finite, and its turn over the whole domain representable (error::check_rate).
                EndCondition::Clamped(w) => check_rate(arg, 0, w, times[times.len() - 1] - times[0])?,
                _ => {}
            }
        }
        // The stored form (curve::to_stored_form): for the global form, the local curve of the
        // inverse keys, with the end rates as the inverse's body rates.
        let ends = [keys[0], keys[keys.len() - 1]];
        for (c, key) in conds.iter_mut().zip(ends) {
            if let EndCondition::Clamped(w) = c {
                to_stored_form(opts.curve.form, &mut [key], core::slice::from_mut(w));
            }
        }
        to_stored_form(opts.curve.form, &mut keys, &mut []);
        let sys = if periodic {
            if order % 2 == 1 {
                return Err(Error::InvalidValue {
                    arg: "order",
                    index: None,
                    reason: "periodic interpolation needs an even order (4 or 6)",
                });
            }
            let m = keys.len() - 1;
            if keys[0].dot(keys[m]).abs() < 1.0 - 1e-9 {
                return Err(Error::InvalidValue {
                    arg: "rotations",
                    index: Some(m),
                    reason: "periodic: the last keyframe must be the same rotation as the first",
                });
            }
            periodic_system(times, &keys, order)?
        } else {
            open_system(times, order, conds[0], conds[1])?
        };
        let sys = System { par: opts.two_threads && two_threads(sys.rows.len()), ..sys };
        let settings = Settings { max_iterations: opts.max_iterations, tolerance: opts.tolerance, form: opts.curve.form, extrapolate: opts.curve.extrapolate };
        let (curve, conv) = solve(&sys, &keys, &settings)?;
        Ok((curve, SolveReport { iterations: conv.iterations, max_keyframe_error: conv.max_keyframe_error }))
    }
}

/// The derivative conditions at one end, `e = ⌊(k−1)/2⌋` of them, as `(order d, target)`: natural
/// ends `d = 2, 3` with target 0, clamped ends `d = 1` with the given rate, then `d = 2` with 0
/// (periodic ends have none). Shared by the orientation and the position interpolation.
pub(crate) fn end_conditions(c: EndCondition, e: usize) -> impl Iterator<Item = (usize, Vec3)> {
    let list = match c {
        EndCondition::Clamped(w) => [(1, w), (2, Vec3::ZERO)],
        EndCondition::Natural => [(2, Vec3::ZERO), (3, Vec3::ZERO)],
        EndCondition::Periodic => [(0, Vec3::ZERO); 2],
    };
    let e = if c == EndCondition::Periodic { 0 } else { e };
    list.into_iter().take(e)
}

/// The knots of interpolation with order `k` through `times` (strictly increasing, `m + 1` of
/// them): `k`-fold end knots at `t_0`, `t_m`; inside, the times `t_{1+r} .. t_{m−1−r}` for even `k`
/// or the midpoints `(t_j + t_{j+1})/2`, `j = r .. m−1−r`, for odd `k`. `r = 0` with end
/// conditions (`m + 1 + 2⌊(k−1)/2⌋` controls); `r = ⌊(k−1)/2⌋` drops the knots of the not-a-knot
/// choice (`m + 1` controls).
pub(crate) fn interpolation_knot_vector(k: usize, times: &[f64], r: usize) -> Vec<f64> {
    let m = times.len() - 1;
    let mut knots = Vec::with_capacity(m + 2 * k);
    knots.extend(std::iter::repeat(times[0]).take(k));
    if k % 2 == 0 {
        knots.extend_from_slice(&times[1 + r..m - r]);
    } else {
        knots.extend((r..m - r).map(|j| 0.5 * (times[j] + times[j + 1])));
    }
    knots.extend(std::iter::repeat(times[m]).take(k));
    knots
}

pub(crate) fn open_system(times: &[f64], k: usize, start: EndCondition, end: EndCondition) -> Result<System> {
    let m = times.len() - 1;
    let e = (k - 1) / 2;
    let n = m + 1 + 2 * e;
    let (t0, tm) = (times[0], times[m]);
    let basis = KnotBasis::new(k, &interpolation_knot_vector(k, times, 0), n)?;
    let mut rows = Vec::with_capacity(n);
    let mut targets = Vec::new();
    let key = |t: f64, j: usize, diag: usize| Row { t, diag: diag as u32, kind: Kind::Key(j as u32) };
    rows.push(key(t0, 0, 0));
    let mut rate = |(d, w): (usize, Vec3)| {
        targets.push(w);
        Kind::Rate(d as u8, (targets.len() - 1) as u8)
    };
    for (c, cond) in end_conditions(start, e).enumerate() {
        rows.push(Row { t: t0, kind: rate(cond), diag: (1 + c) as u32 });
    }
    for j in 1..m {
        rows.push(key(times[j], j, j + e));
    }
    for (c, cond) in end_conditions(end, e).enumerate() {
        rows.push(Row { t: tm, kind: rate(cond), diag: (n - 2 - c) as u32 });
    }
    rows.push(key(tm, m, n - 1));
    Ok(System {
        basis,
        periodic: false,
        rows,
        targets,
        wrap_sign: 1.0,
        par: false,
        n_unknowns: n,
    })
}

/// The knots of periodic interpolation with order `k` through `times` (`m + 1 ≥ 2` of them,
/// strictly increasing): `m + 2k − 1` knots, knot `kk` at `τ(kk − (k−1))` with
/// `τ(i) = t_{i mod m} + T·⌊i/m⌋`, `T = t_m − t_0` (the keyframe times continued periodically), for
/// `m + k − 1` controls of which the last `k − 1` repeat the first. Shared by the orientation and
/// the position interpolation.
pub(crate) fn periodic_knot_vector(k: usize, times: &[f64]) -> Vec<f64> {
    let m = times.len() - 1;
    let period = times[m] - times[0];
    (0..m + 2 * k - 1)
        .map(|kk| {
            let i = kk as isize - (k as isize - 1);
            let (w, r) = (i.div_euclid(m as isize), i.rem_euclid(m as isize) as usize);
            times[r] + period * w as f64
        })
        .collect()
}

fn periodic_system(times: &[f64], keys: &[Quat], k: usize) -> Result<System> {
    let m = times.len() - 1;
    let n = m + k - 1;
    let basis = KnotBasis::new(k, &periodic_knot_vector(k, times), n)?;
    let s: f64 = if keys[0].dot(keys[m]) < 0.0 { -1.0 } else { 1.0 };
    let half = k / 2 - 1;
    let rows = (0..m).map(|j| Row { t: times[j], diag: ((j + half) % m) as u32, kind: Kind::Key(j as u32) }).collect();
    Ok(System { basis, periodic: true, rows, targets: Vec::new(), n_unknowns: m, wrap_sign: s, par: false })
}

/// The checks every keyframe problem (interpolation, minimum energy) makes before it starts:
/// `order` in 3..=6; at least 2 keyframes (3 when an end is periodic); one rotation per time;
/// times finite and increasing, with spans representable when each keyframe interval holds
/// `spans_per_interval` knot spans (midpoint knots of odd orders halve them again); `tolerance`
/// positive and finite.
pub(crate) fn check_keyframe_problem(
    times: &[f64],
    rotations: &[Quat],
    order: usize,
    ends: [EndCondition; 2],
    tolerance: f64,
    spans_per_interval: usize,
) -> Result<()> {
    if !(3..=6).contains(&order) {
        return Err(Error::OrderOutOfRange { arg: "order", got: order, min: 3, max: 6 });
    }
    let need = if ends.contains(&EndCondition::Periodic) { 3 } else { 2 };
    if times.len() < need {
        return Err(Error::TooFew { arg: "times", got: times.len(), need });
    }
    if rotations.len() != times.len() {
        return Err(Error::WrongCount { arg: "rotations", got: rotations.len(), expected: times.len() });
    }
    check_times("times", times, true)?;
    check_time_spans("times", times, (2 * (order - 1) * spans_per_interval.max(1)) as f64)?;
    if !(tolerance > 0.0) || !tolerance.is_finite() {
        return Err(Error::InvalidValue { arg: "tolerance", index: None, reason: "must be positive and finite" });
    }
    Ok(())
}

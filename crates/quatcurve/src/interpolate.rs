//! B-spline quaternion curves through timed keyframes (`BSpline::interpolate`).
//!
//! For keyframes `(t_j, r_j)`, `j = 0..m`, and order `k ∈ 3..=6` the curve is the cumulative
//! B-spline `q(t) = c_0 Π exp(ω_i B̃_{i,k}(t))` (a [`BSpline`]) with `q(t_j) = r_j` (as rotations)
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
//! **Solver.** In the commutative (single-axis) case the conditions are the linear scalar spline
//! interpolation problem; that solve on the unwrapped rotation vectors `v_j = Σ Log(r_{i−1}⁻¹ r_i)`
//! gives the start. Then Newton's method on the residuals `Log(q(t_j)⁻¹ r_j)` (and the rate
//! residuals) with respect to local perturbations `c_i ← c_i Exp(δ_i)` of the controls, using the
//! analytic [`crate::Jacobian`] blocks: a block-banded system (cyclic ones are interleaved into a
//! band) solved by block LU in O(n) per iteration, with a backtracking line search. Control
//! quaternion signs are carried continuously, so a control step may exceed 180°. With large steps
//! a few regions may stay far off while the rest converges; those are solved on their own
//! (Newton on a window of a few dozen rows and controls, the others held, continued from the
//! curve's own orientations to the keyframes where it stalls; on closed curves windows may wrap
//! around the seam), which costs little, and the whole-curve iteration then only couples them
//! back. Where even that fails on an open curve, a continuation from nearly commutative keyframes
//! (every step scaled by `s → 1`) takes over. At the other end, when a step has brought every row
//! within 1e-9 and only a few are still above the tolerance, those few are corrected the same way,
//! locally, instead of by one more whole-curve step (the rows around them are evaluated again, so
//! the reported error is every row's).
//!
//! How it is made fast (100,000 cubic keyframes in about 60 ms; `cargo bench --bench interp`):
//! the solver's state is its curve (no copies between representations); the basis is tabulated
//! once at the rows' times, keeping only the numbers each row needs; near the solution the
//! factorisation is reused (chord steps); the Newton matrix is stored and factored in single
//! precision — a perturbed step only, since every residual is evaluated in `f64`, so the keyframe
//! error reaches the tolerance (or ~1e-15 rad) all the same; the matrices are factored from both
//! ends at once (a "twisted" factorisation, meeting in a small corner system), so that assembly,
//! factorisation and every solve split in two halves; large systems (≥ 20,000 rows, when a second
//! core exists, [`InterpolateOptions::two_threads`]) run those halves, and the residual, update and
//! start passes and the tabulation, on two threads (one persistent helper), with bit-for-bit the
//! same result; after a step, each control increment is continued from its previous angle
//! (no `atan2`); and the last few rows above the tolerance are polished locally.
//!
//! Keyframes `q` and `−q` are the same rotation: neighbours are sign-aligned (the short way) unless
//! `keep_signs`, in which case the S³ path the signs describe is followed.

use crate::solve::band::{self as m3, TwistedBand};
use crate::basis::{ActiveSpan, CumulativeBasis, KnotBasis};
use crate::bspline::BSpline;
use crate::curve::{normalize_rotations, CumulativeCurve, Curve, CurveOptions, Form};
use crate::error::{check_times, Error, Result};
use crate::jacobian::Jacobian;
use crate::quat::{Quat, Vec3};
use crate::threads::{collect_halves, for_halves, join, two_threads};

/// A condition at one end of an interpolating B-spline (see the [module docs](self)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum EndCondition {
    /// Zero body angular acceleration `Ω̇` at the end (orders 5, 6: and zero angular jerk).
    #[default]
    Natural,
    /// The given physical body angular velocity (rad/s) at the end (orders 5, 6: and `Ω̇ = 0`).
    Clamped(Vec3),
    /// A closed curve: must be given for both ends; first and last keyframes the same rotation.
    Periodic,
}

/// Solver settings for [`BSpline::interpolate_with`].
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
    /// element-wise passes when the machine has a second core (default `true`). The result is
    /// bit-for-bit the same either way.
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

/// What a row imposes (kept small: the solver streams through the rows on every pass).
#[derive(Clone, Copy, Debug)]
enum Kind {
    /// `q(t) = r_j`
    Key(u32),
    /// derivative order `d` equals the target [`System::targets`]`[i]`: `Rate(d, i)`
    Rate(u8, u8),
}

#[derive(Clone, Copy, Debug)]
struct Row {
    t: f64,
    /// The unknown this row is the diagonal of.
    diag: u32,
    kind: Kind,
}

impl Row {
    fn diag(&self) -> usize {
        self.diag as usize
    }
    /// The derivative order the row constrains.
    fn order(&self) -> usize {
        match self.kind {
            Kind::Key(_) => 0,
            Kind::Rate(d, _) => d as usize,
        }
    }
}

/// The B-spline basis tabulated at the rows' times: the solver evaluates the curve only there, and
/// the basis values do not change between Newton iterations. Stored compactly (the solver streams
/// through it on every pass): per time only the `order + 1` numbers per active factor that the
/// rows there need (`B̃` alone at keyframes, `[B̃, dB̃/dt, d²B̃/dt², d³B̃/dt³]` where a rate is
/// imposed), and without trailing factors whose `B̃` is exactly 0 at a value-only time (identity
/// factors, as at a knot).
struct RowBasis {
    num_controls: usize,
    max_active: usize,
    domain: (f64, f64),
    times: Vec<f64>,
    spans: Vec<RowSpan>,
    vals: Vec<f64>,
}

#[derive(Clone, Copy, Debug)]
struct RowSpan {
    /// first active factor
    first: u32,
    /// start of this time's numbers in `vals`
    off: u32,
    /// number of active factors
    count: u8,
    /// highest derivative stored
    order: u8,
}

impl RowBasis {
    fn new(basis: &KnotBasis, rows: &[Row], par: bool) -> Self {
        let mut times: Vec<f64> = rows.iter().map(|r| r.t).collect();
        times.sort_by(f64::total_cmp);
        times.dedup();
        let rate_times: Vec<f64> = rows.iter().filter(|r| r.order() > 0).map(|r| r.t).collect();
        // room for all (the first half's vectors receive the second's): `B̃` of at most
        // `max_active` factors per time, four numbers each where a rate is imposed
        let ma = basis.max_active();
        let room = |times: &[f64]| times.len() * ma + rate_times.len() * 3 * ma;
        let tabulate = |times: &[f64], all: &[f64]| {
            let mut spans = Vec::with_capacity(all.len());
            let mut vals = Vec::with_capacity(room(all));
            let mut hint = 0;
            let mut buf = [[0.0f64; 4]; 16];
            for &t in times {
                hint = basis.locate(t, hint);
                // derivatives only where a rate condition needs them (keyframe rows use values only)
                let order = if rate_times.contains(&t) { 3 } else { 0 };
                buf[..ma].fill([0.0; 4]);
                let sp = basis.eval(hint, t, order, &mut buf);
                let mut count = sp.count;
                while order == 0 && count > 1 && buf[count - 1][0] == 0.0 {
                    count -= 1;
                }
                spans.push(RowSpan { first: sp.first as u32, off: vals.len() as u32, count: count as u8, order: order as u8 });
                for b in &buf[..count] {
                    vals.extend_from_slice(&b[..=order]);
                }
            }
            (spans, vals)
        };
        // the two halves of the times (on two threads for large systems), then joined
        let mid = if par { times.len() / 2 } else { times.len() };
        let (a, b) = (&times[..mid], &times[mid..]);
        let ((mut spans, mut vals), (spans_b, vals_b)) = join(par, || tabulate(a, &times), || tabulate(b, b));
        let base = vals.len() as u32;
        spans.extend(spans_b.into_iter().map(|s| RowSpan { off: s.off + base, ..s }));
        vals.extend_from_slice(&vals_b);
        RowBasis { num_controls: basis.num_controls(), max_active: basis.max_active(), domain: basis.domain(), times, spans, vals }
    }

    /// `d^d B̃/dt^d` of active factor `a` at time index `span`.
    #[inline]
    fn value(&self, span: usize, a: usize, d: usize) -> f64 {
        let sp = self.spans[span];
        let o = sp.order as usize;
        if d > o { 0.0 } else { self.vals[sp.off as usize + a * (o + 1) + d] }
    }
}

impl RowBasis {
    /// The collocation row of the commutative problem at time index `span`: the scalar B-spline
    /// weights `d^d B_i/dt^d` (differences of the cumulative values) as `(control i, weight)`, for
    /// the controls whose weight is not zero (at a knot the last one vanishes).
    fn weights(&self, span: usize, d: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let sp = self.spans[span];
        let count = sp.count as usize;
        let cum = move |a: usize| match a {
            0 if d == 0 => 1.0,
            0 => 0.0,
            _ if a <= count => self.value(span, a - 1, d),
            _ => 0.0,
        };
        (0..=count).map(move |a| (sp.first as usize - 1 + a, cum(a) - cum(a + 1))).filter(|&(_, w)| w != 0.0)
    }
}

impl CumulativeBasis for RowBasis {
    fn num_controls(&self) -> usize {
        self.num_controls
    }
    fn domain(&self) -> (f64, f64) {
        self.domain
    }
    fn max_active(&self) -> usize {
        self.max_active
    }
    #[inline]
    fn locate(&self, t: f64, hint: usize) -> usize {
        for h in [hint, hint + 1] {
            if self.times.get(h) == Some(&t) {
                return h;
            }
        }
        self.times.partition_point(|&x| x < t).min(self.times.len() - 1)
    }
    #[inline]
    fn eval(&self, span: usize, _t: f64, order: usize, out: &mut [[f64; 4]]) -> ActiveSpan {
        let sp = self.spans[span];
        let (count, off, w) = (sp.count as usize, sp.off as usize, sp.order as usize + 1);
        debug_assert!(order < w, "only derivatives up to {} are tabulated at this time", w - 1);
        if w == 1 {
            for (o, &v) in out[..count].iter_mut().zip(&self.vals[off..off + count]) {
                o[0] = v;
            }
        } else {
            // the layout of [`RowBasis::value`]: `order + 1` numbers per active factor
            for (a, o) in out[..count].iter_mut().enumerate() {
                o[..w].copy_from_slice(&self.vals[off + w * a..off + w * (a + 1)]);
            }
        }
        ActiveSpan { first: sp.first as usize, count }
    }
}

type Work<'a> = CumulativeCurve<&'a RowBasis>;

/// A square nonlinear system: rows (conditions) and the map from the B-spline's controls to the
/// unknown control rotations (periodic curves repeat unknowns).
struct System {
    basis: KnotBasis,
    periodic: bool,
    rows: Vec<Row>,
    /// the rate rows' targets (physical, body frame)
    targets: Vec<Vec3>,
    n_unknowns: usize,
    /// periodic: the sign relating the last keyframe quaternion to the first (±1)
    wrap_sign: f64,
    /// whether the solver's element-wise passes run on two threads (see
    /// `threads::two_threads`; set after construction)
    par: bool,
}

impl System {
    /// The unknown that control `i` of the B-spline is (periodic curves repeat them: `i mod m`).
    #[inline]
    fn unknown_of(&self, i: usize) -> usize {
        if self.periodic { i % self.n_unknowns } else { i }
    }

    /// The sign of control `i` relative to its unknown (periodic: `wrap_sign^⌊i/m⌋`).
    #[inline]
    fn sign_of(&self, i: usize) -> f64 {
        if self.periodic && self.wrap_sign < 0.0 && (i / self.n_unknowns) % 2 == 1 { -1.0 } else { 1.0 }
    }

    /// Matrix position of unknown `s`: periodic systems interleave `0, m−1, 1, m−2, …` so that
    /// the cyclic band becomes a band.
    #[inline]
    fn pos(&self, s: usize) -> usize {
        let m = self.n_unknowns;
        if !self.periodic || 2 * s < m { if self.periodic { 2 * s } else { s } } else { 2 * (m - 1 - s) + 1 }
    }

    /// The unknown at matrix position `r` (the inverse of [`System::pos`]).
    #[inline]
    fn unknown_at(&self, r: usize) -> usize {
        match (self.periodic, r % 2) {
            (false, _) => r,
            (true, 0) => r / 2,
            (true, _) => self.n_unknowns - 1 - (r - 1) / 2,
        }
    }

    /// The keyframe each unknown control belongs to (the one of its diagonal row; the end
    /// keyframe for end-condition rows).
    fn key_of(&self, m: usize) -> Vec<usize> {
        let t0 = crate::basis::CumulativeBasis::domain(&self.basis).0;
        let mut key_of = vec![0; self.n_unknowns];
        for row in &self.rows {
            key_of[row.diag()] = match row.kind {
                Kind::Key(j) => j as usize,
                Kind::Rate(..) => if row.t == t0 { 0 } else { m },
            };
        }
        key_of
    }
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

    /// [`BSpline::interpolate`] with solver settings; also returns a [`SolveReport`].
    pub fn interpolate_with(
        times: &[f64],
        rotations: &[Quat],
        order: usize,
        start: EndCondition,
        end: EndCondition,
        opts: &InterpolateOptions,
    ) -> Result<(Self, SolveReport)> {
        if !(3..=6).contains(&order) {
            return Err(Error::OrderOutOfRange { arg: "order", got: order, min: 3, max: 6 });
        }
        let periodic = start == EndCondition::Periodic || end == EndCondition::Periodic;
        let need = if periodic { 3 } else { 2 };
        if times.len() < need {
            return Err(Error::TooFew { arg: "times", got: times.len(), need });
        }
        if rotations.len() != times.len() {
            return Err(Error::WrongCount { arg: "rotations", got: rotations.len(), expected: times.len() });
        }
        check_times("times", times, true)?;
        if !(opts.tolerance > 0.0) || !opts.tolerance.is_finite() {
            return Err(Error::InvalidValue { arg: "tolerance", index: None, reason: "must be positive and finite" });
        }
        let mut keys = normalize_rotations("rotations", rotations, opts.curve.keep_signs)?;
        let global = opts.curve.form == Form::Global;
        if global {
            // The global curve of {r_j} is the inverse of the local curve of {r_j⁻¹}.
            keys.iter_mut().for_each(|q| *q = q.conj());
        }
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
                EndCondition::Clamped(w) => {
                    if !w.is_finite() {
                        return Err(Error::NonFinite { arg, index: 0 });
                    }
                    if global {
                        // Body rate of the inverse curve: −(world rate) = −R(r) Ω.
                        let r = if arg == "start" { keys[0] } else { keys[keys.len() - 1] };
                        *c = EndCondition::Clamped(-(r.conj().rotate(w)));
                    }
                }
                _ => {}
            }
        }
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
        solve(&sys, &keys, opts)
    }
}

/// Derivative orders imposed at one end, `e` conditions: their rows' kinds (targets appended to
/// `targets`).
fn end_rows(c: EndCondition, e: usize, targets: &mut Vec<Vec3>) -> Vec<Kind> {
    let list = match c {
        EndCondition::Clamped(w) => [(1, w), (2, Vec3::ZERO)],
        _ => [(2, Vec3::ZERO), (3, Vec3::ZERO)],
    };
    list[..e]
        .iter()
        .map(|&(d, w)| {
            targets.push(w);
            Kind::Rate(d, (targets.len() - 1) as u8)
        })
        .collect()
}

fn open_system(times: &[f64], k: usize, start: EndCondition, end: EndCondition) -> Result<System> {
    let m = times.len() - 1;
    let e = (k - 1) / 2;
    let n = m + 1 + 2 * e;
    let (t0, tm) = (times[0], times[m]);
    let mut knots = Vec::with_capacity(n + k);
    knots.extend(std::iter::repeat(t0).take(k));
    if k % 2 == 0 {
        knots.extend_from_slice(&times[1..m]);
    } else {
        knots.extend(times.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    }
    knots.extend(std::iter::repeat(tm).take(k));
    let basis = KnotBasis::new(k, &knots, n)?;
    let mut rows = Vec::with_capacity(n);
    let mut targets = Vec::new();
    let key = |t: f64, j: usize, diag: usize| Row { t, diag: diag as u32, kind: Kind::Key(j as u32) };
    rows.push(key(t0, 0, 0));
    for (c, kind) in end_rows(start, e, &mut targets).into_iter().enumerate() {
        rows.push(Row { t: t0, kind, diag: (1 + c) as u32 });
    }
    for j in 1..m {
        rows.push(key(times[j], j, j + e));
    }
    for (c, kind) in end_rows(end, e, &mut targets).into_iter().enumerate() {
        rows.push(Row { t: tm, kind, diag: (n - 2 - c) as u32 });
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

fn periodic_system(times: &[f64], keys: &[Quat], k: usize) -> Result<System> {
    let m = times.len() - 1;
    let n = m + k - 1;
    let period = times[m] - times[0];
    // knot kk is τ(kk − (k−1)) with τ(i) = t_{i mod m} + T·⌊i/m⌋ (the times continued periodically)
    let knots: Vec<f64> = (0..n + k)
        .map(|kk| {
            let i = kk as isize - (k as isize - 1);
            let (w, r) = (i.div_euclid(m as isize), i.rem_euclid(m as isize) as usize);
            times[r] + period * w as f64
        })
        .collect();
    let basis = KnotBasis::new(k, &knots, n)?;
    let s: f64 = if keys[0].dot(keys[m]) < 0.0 { -1.0 } else { 1.0 };
    let half = k / 2 - 1;
    let rows = (0..m).map(|j| Row { t: times[j], diag: ((j + half) % m) as u32, kind: Kind::Key(j as u32) }).collect();
    Ok(System { basis, periodic: true, rows, targets: Vec::new(), n_unknowns: m, wrap_sign: s, par: false })
}

/// The Jacobian blocks of `row` (up to its derivative order, returned with the orientation).
#[inline]
fn jac_for(curve: &Work<'_>, row: &Row, hint: &mut usize, jac: &mut Jacobian) -> (usize, Quat) {
    let d = row.order();
    let q = match d {
        0 => curve.jacobian_in::<0>(row.t, hint, jac),
        1 => curve.jacobian_in::<1>(row.t, hint, jac),
        2 => curve.jacobian_in::<2>(row.t, hint, jac),
        _ => curve.jacobian_in::<3>(row.t, hint, jac),
    };
    (d, q)
}

/// Number of distinct increments plus one (index 0 unused): a periodic curve's closing increment
/// `u_{m−1} → ±u_0` is one more than the unknowns' own.
fn psi_len(sys: &System) -> usize {
    if sys.periodic { sys.n_unknowns + 1 } else { sys.n_unknowns }
}

/// Completes a solver state whose unknown controls (`controls[..n_unknowns]`) are set: the
/// repeated controls of a periodic curve, then every distinct increment `ω_s` (S³ units, as
/// `(axis, angle)`) from `controls[s−1]` to `controls[s]` as `increment(s, controls[s−1],
/// controls[s], stored ω_s)` (one of [`increment_near`], [`increment_after`]), then the repeated
/// increments. A state is the solver's curve itself (control quaternions and increments both
/// stored, so increments may exceed 2π and signs are carried continuously).
fn complete(sys: &System, c: &mut Work<'_>, increment: impl Fn(usize, Quat, Quat, Vec3) -> (Vec3, f64) + Sync) {
    let (controls, axes, angles) = c.raw_parts_mut();
    let nu = sys.n_unknowns;
    for i in nu..controls.len() {
        controls[i] = controls[sys.unknown_of(i)] * sys.sign_of(i);
    }
    let np = psi_len(sys);
    let controls = &*controls;
    let mid = if sys.par { np / 2 } else { np };
    let (ax_a, ax_b) = axes[..np].split_at_mut(mid);
    let (an_a, an_b) = angles[..np].split_at_mut(mid);
    let increments = |from: usize, ax: &mut [Vec3], an: &mut [f64]| {
        for (k, (a, t)) in ax.iter_mut().zip(an.iter_mut()).enumerate() {
            let s = from + k;
            if s > 0 {
                (*a, *t) = increment(s, controls[s - 1], controls[s], *a * *t);
            }
        }
    };
    join(sys.par, || increments(0, ax_a, an_a), || increments(mid, ax_b, an_b));
    for i in np..axes.len() {
        let j = (i - 1) % nu + 1;
        (axes[i], angles[i]) = (axes[j], angles[j]);
    }
}

/// The increment `(axis, angle)` (S³ units, `angle ≥ 0`) with `Exp(angle·axis) = a⁻¹ b` as
/// quaternions on the branch nearest `w`. (`Log` written out: `a⁻¹b = (c, v)`, angle
/// `atan2(|v|, c)` — scale-free, so no normalisation — about `v/|v|`, shifted by whole turns
/// towards `w`.)
#[inline]
fn increment_near(a: Quat, b: Quat, w: Vec3) -> (Vec3, f64) {
    increment_of(a.conj() * b, w)
}

/// [`increment_near`] of the quaternion `q = a⁻¹ b` itself.
#[inline]
fn increment_of(q: Quat, w: Vec3) -> (Vec3, f64) {
    let v = q.vec();
    let s = v.norm();
    let th = s.atan2(q.w);
    let axis = if s > 1e-300 {
        v / s
    } else if q.w < 0.0 {
        Vec3::new(1.0, 0.0, 0.0) // exactly −1: any axis (as `Quat::log`)
    } else {
        w.normalized_or_zero()
    };
    let gap = w.dot(axis) - th;
    // whole turns towards `w` (almost always none)
    let turns = if gap.abs() < core::f64::consts::PI { 0.0 } else { (gap / core::f64::consts::TAU).round() };
    let angle = th + core::f64::consts::TAU * turns;
    if angle < 0.0 { (-axis, -angle) } else { (axis, angle) }
}

/// [`increment_near`] of `a⁻¹ b` for controls moved a little from `(a0, b0)`, whose increment
/// was `(axis, angle)`: the angle is continued from the old one by the small difference
/// `atan2(sin(θ − θ₀), cos(θ − θ₀))` of the two (from `cos θ₀ = w₀`, `sin θ₀ = v₀·axis` of
/// `a0⁻¹ b0 = (w₀, v₀)`), as a series, so that no `atan2` is needed on the branch it continues;
/// larger moves (of the angle by 0.01 rad or more, of the axis by 0.01 rad or more) take
/// [`increment_near`].
#[inline]
fn increment_after(a: Quat, b: Quat, (a0, b0): (Quat, Quat), axis: Vec3, angle: f64) -> (Vec3, f64) {
    let (q, q0) = (a.conj() * b, a0.conj() * b0);
    let v = q.vec();
    let s2 = v.norm_squared();
    let along = v.dot(axis);
    // sin θ carries the sign of the side of the old axis the new vector lies on
    let s = s2.sqrt().copysign(along);
    let (c0, s0) = (q0.w, q0.vec().dot(axis));
    // sin, cos of θ − θ₀
    let (y, x) = (s * c0 - q.w * s0, q.w * c0 + s * s0);
    // (only where the axis has hardly turned, within 0.01 rad, so that the branch is the one
    // `increment_near` takes)
    if along * along > 0.9999 * s2 && x > 0.0 && y.abs() < 1e-2 * x {
        let z = y / x;
        let z2 = z * z;
        // atan z (error below z¹¹/11 < 1e-23)
        let d = z * (1.0 - z2 * (1.0 / 3.0 - z2 * (1.0 / 5.0 - z2 * (1.0 / 7.0 - z2 / 9.0))));
        let (axis, angle) = (v / s, angle + d);
        return if angle < 0.0 { (-axis, -angle) } else { (axis, angle) };
    }
    increment_of(q, axis * angle)
}

/// Keyframes part-way along the homotopy `s ∈ (0, 1]`: every step `Log(r_{j−1}⁻¹ r_j)` scaled by
/// `s` (exactly the keyframes at `s = 1`).
fn scaled_keys(keys: &[Quat], s: f64) -> Vec<Quat> {
    let mut out = Vec::with_capacity(keys.len());
    out.push(keys[0]);
    for j in 1..keys.len() {
        let d = (keys[j - 1].conj() * keys[j]).log();
        let p = out[j - 1];
        out.push(p * Quat::exp(d * s));
    }
    out
}

/// Moves a solution for keyframes `from` towards keyframes `to`: each control is carried by the
/// rotation `to_j from_j⁻¹` of the keyframe it belongs to (the curve near a keyframe moves with it).
fn transport(sys: &System, st: &mut Work<'_>, from: &[Quat], to: &[Quat]) {
    let key_of = sys.key_of(from.len() - 1);
    for (q, &j) in st.raw_parts_mut().0.iter_mut().zip(&key_of) {
        *q = to[j] * from[j].conj() * *q;
    }
    complete(sys, st, |_, a, b, w| increment_near(a, b, w));
}

/// Per-control trust region of a Newton step: no control turns by more than this (radians).
const CLIP: f64 = 0.5;

/// Each control's step shortened to at most [`CLIP`].
fn clip(delta: &mut [Vec3]) {
    for d in delta.iter_mut() {
        let n = d.norm();
        if n > CLIP {
            *d = *d * (CLIP / n);
        }
    }
}

/// [`Solver::repair`]: rows with a keyframe error above this (radians) are stubborn ...
const REPAIR_BAD: f64 = 1e-2;
/// ... and repaired in windows this many rows wider on each side (the coupling between controls
/// decays by about 0.27 per knot for the cubic, to about 1e-7 at 12) ...
const REPAIR_MARGIN: usize = 12;
/// ... by at most this many local Newton iterations each ...
const REPAIR_ITERATIONS: usize = 100;
/// ... in windows of at most this many rows (or a sixteenth of the curve) ...
const REPAIR_LONGEST: usize = 4096;
/// ... when at most this fraction of the rows are stubborn (more is not a local problem).
const REPAIR_MOST: usize = 4;
/// After a step from a point this far off (keyframe error, radians) repairs are likely, so the
/// Jacobian is not evaluated with the step's residuals: the repairs would move the point.
const REPAIR_LIKELY: f64 = 0.5;
/// A repair window counts as solved when its residuals are below this (rad, or weighted rate
/// units); the whole-curve iteration takes it on from there.
const REPAIR_DONE: f64 = 1e-8;
/// [`Solver::polish`]: after a whole-curve step that brought every row within this (rad, or
/// weighted rate units) ...
const POLISH_FROM: f64 = 1e-9;
/// ... the rows still above the tolerance, when at most this many (and at most a 64th of all), are
/// corrected locally instead of by another whole-curve step.
const POLISH_MOST: usize = 64;

struct Solver<'a> {
    sys: &'a System,
    rb: &'a RowBasis,
    /// the Newton matrix, factored (single precision: see [`m3::Mat3f`])
    band: TwistedBand<m3::Mat3f>,
    /// the commutative collocation matrix (scalar entries, three right-hand sides), factored
    scalar: TwistedBand<f64>,
    /// row indices in matrix order (rows are assembled and factored in that order)
    row_order: Vec<usize>,
    /// each row's time index in the tabulated basis (its span: no search)
    row_span: Vec<u32>,
    /// the matrix's half bandwidth: row `r` depends only on the columns within `r ± bandwidth`
    bandwidth: usize,
    h: f64,
}

/// The profile `(lo, hi)` of the matrix row at position `p`, row `ri` of the system (tabulated at
/// `span`): `p` and the columns `column(u)` of the unknowns `u` whose basis function is not zero
/// there (at a knot the last one vanishes: its blocks are zero and not stored; `None`: dropped).
fn row_profile(
    sys: &System,
    rb: &RowBasis,
    ri: usize,
    span: usize,
    p: usize,
    column: impl Fn(usize) -> Option<usize>,
) -> (usize, usize) {
    rb.weights(span, sys.rows[ri].order())
        .filter_map(|(i, _)| column(sys.unknown_of(i)))
        .fold((p, p), |(lo, hi), c| (lo.min(c), hi.max(c)))
}

/// A run of unknowns `first, first + 1, …`, `len` of them, taken cyclically among `nu` (periodic
/// systems may wrap around the seam).
#[derive(Clone, Copy)]
struct Run {
    first: usize,
    len: usize,
    nu: usize,
}

impl Run {
    /// Unknown `k` of the run.
    #[inline]
    fn unknown(self, k: usize) -> usize {
        (self.first + k) % self.nu
    }

    /// The position of unknown `u` in the run, if inside.
    #[inline]
    fn column(self, u: usize) -> Option<usize> {
        let c = (u + self.nu - self.first) % self.nu;
        (c < self.len).then_some(c)
    }
}

/// A [`Run`] of unknowns and their rows, for [`Solver::repair`], with the window's matrix profile.
struct LocalWindow {
    run: Run,
    /// the matrix positions of the window's rows (one per unknown), in window order
    rows: Vec<usize>,
    /// in window positions, blocks outside the window dropped
    prof: Vec<(usize, usize)>,
    /// the repeated controls of the window's unknowns (periodic systems): `(control, unknown, sign)`
    repeats: Vec<(usize, usize, f64)>,
    /// the distinct increments that depend on the window's controls, and the repeated increments
    /// that copy them: `(increment, source)`
    incs: Vec<usize>,
    inc_repeats: Vec<(usize, usize)>,
}

/// A window's controls and the increments `ω_s` that depend on them (S³ units).
struct WindowState {
    controls: Vec<Quat>,
    increments: Vec<Vec3>,
}

impl LocalWindow {
    fn new(sv: &Solver<'_>, run: Run) -> Self {
        let sys = sv.sys;
        let (nu, np, n) = (sys.n_unknowns, psi_len(sys), sys.basis.num_controls());
        let rows: Vec<usize> = (0..run.len).map(|k| sys.pos(run.unknown(k))).collect();
        let prof = rows
            .iter()
            .enumerate()
            .map(|(p, &r)| {
                let ri = sv.row_order[r];
                row_profile(sys, sv.rb, ri, sv.row_span[ri] as usize, p, |u| run.column(u))
            })
            .collect();
        let repeats: Vec<(usize, usize, f64)> = (nu..n)
            .map(|i| (i, sys.unknown_of(i), sys.sign_of(i)))
            .filter(|&(_, u, _)| run.column(u).is_some())
            .collect();
        // increments s of the controls s − 1, s that move: the window's own and their repeats
        let mut incs: Vec<usize> = (0..run.len)
            .map(|k| run.unknown(k))
            .chain(repeats.iter().map(|r| r.0))
            .flat_map(|c| [c, c + 1])
            .filter(|&s| (1..np).contains(&s))
            .collect();
        incs.sort_unstable();
        incs.dedup();
        let inc_repeats = (np..n).map(|i| (i, (i - 1) % nu + 1)).filter(|(_, j)| incs.contains(j)).collect();
        LocalWindow { run, rows, prof, repeats, incs, inc_repeats }
    }

    fn save(&self, curve: &Work<'_>) -> WindowState {
        let (controls, axes, angles) = curve.raw_parts();
        WindowState {
            controls: (0..self.run.len).map(|k| controls[self.run.unknown(k)]).collect(),
            increments: self.incs.iter().map(|&s| axes[s] * angles[s]).collect(),
        }
    }

    fn restore(&self, curve: &mut Work<'_>, st: &WindowState) {
        self.step_from(curve, st, &[], 0.0);
    }

    /// The window's controls `c_s Exp(λ δ_s)` from `st` (`δ` empty: `st` itself) with their
    /// repeats, and their increments on the branch nearest the saved ones.
    fn step_from(&self, curve: &mut Work<'_>, st: &WindowState, delta: &[Vec3], lambda: f64) {
        let (controls, axes, angles) = curve.raw_parts_mut();
        for (k, &c0) in st.controls.iter().enumerate() {
            controls[self.run.unknown(k)] = if delta.is_empty() { c0 } else { c0 * Quat::from_rotation_vector(delta[k] * lambda) };
        }
        for &(i, u, sign) in &self.repeats {
            controls[i] = controls[u] * sign;
        }
        for (k, &s) in self.incs.iter().enumerate() {
            (axes[s], angles[s]) = increment_near(controls[s - 1], controls[s], st.increments[k]);
        }
        for &(i, j) in &self.inc_repeats {
            (axes[i], angles[i]) = (axes[j], angles[j]);
        }
    }
}

fn solve(sys: &System, keys: &[Quat], opts: &InterpolateOptions) -> Result<(BSpline, SolveReport)> {
    let m = keys.len() - 1;
    let h = (sys.rows.iter().map(|r| r.t).fold(f64::NEG_INFINITY, f64::max)
        - sys.rows.iter().map(|r| r.t).fold(f64::INFINITY, f64::min))
        / m as f64;
    // Profile of the matrix (in matrix positions).
    let rb = RowBasis::new(&sys.basis, &sys.rows, sys.par);
    let mut hint = 0;
    let row_span: Vec<u32> = sys
        .rows
        .iter()
        .map(|r| {
            hint = rb.locate(r.t, hint);
            hint as u32
        })
        .collect();
    let mut row_order: Vec<usize> = (0..sys.rows.len()).collect();
    row_order.sort_by_key(|&i| sys.pos(sys.rows[i].diag()));
    let prof = collect_halves(sys.par, sys.n_unknowns, |p| {
        let ri = row_order[p];
        row_profile(sys, &rb, ri, row_span[ri] as usize, p, |u| Some(sys.pos(u)))
    });
    let bandwidth = prof.iter().enumerate().map(|(r, &(lo, hi))| (r - lo).max(hi - r)).max().unwrap_or(0);
    let band = TwistedBand::new(&prof, sys.par);
    let scalar = band.zeros_like();
    let mut sv = Solver { sys, rb: &rb, band, scalar, row_order, row_span, bandwidth, h };
    // the commutative collocation matrix, factored once (the start of every Newton run uses it)
    let mut none = vec![(); sys.n_unknowns];
    sv.scalar.assemble_and_factor("B-spline interpolation (collocation matrix)", &mut none, |r, _: &mut (), out| {
        let ri = sv.row_order[r];
        let row = &sys.rows[ri];
        for (i, w) in rb.weights(sv.row_span[ri] as usize, row.order()) {
            out.add(sys.pos(sys.unknown_of(i)), &w);
        }
    })?;
    // The state is the local curve of the (for the global frame: inverted) keyframes, which is
    // also the stored form of the global curve of the keyframes.
    let finish = |st: Work<'_>, it: usize, key_max: f64| {
        let c = st.with_basis(sys.basis.clone(), opts.curve.form, opts.curve.extrapolate);
        Ok((c, SolveReport { iterations: it, max_keyframe_error: key_max }))
    };
    let start = sv.initial(keys, 1.0)?;
    let (direct_it, direct_res) = match sv.newton(keys, 1.0, start, opts.max_iterations, opts.tolerance, !sys.periodic)? {
        Ok((st, it, km)) => return finish(st, it, km),
        Err(fail) => fail,
    };
    // Fallback for large steps: continuation from (nearly) commutative keyframes to the real ones,
    // every step `Log(r_{j−1}⁻¹ r_j)` scaled by `s`, with adaptive stages: a stage that does not
    // converge is halved and retried from the last converged state.
    if !sys.periodic {
        let mut total = direct_it;
        let (mut done, mut ds) = (0.0f64, 0.125f64);
        let mut last_ok: Option<(Work<'_>, Vec<Quat>)> = None;
        while ds >= 1.0 / 512.0 && total <= 20 * opts.max_iterations {
            let s = (done + ds).min(1.0);
            let last = s == 1.0;
            let ks = if last { keys.to_vec() } else { scaled_keys(keys, s) };
            let st = match &last_ok {
                None => sv.initial(&ks, s)?,
                Some((prev, prev_keys)) => {
                    let mut st = prev.clone();
                    transport(sys, &mut st, prev_keys, &ks);
                    st
                }
            };
            let tol = if last { opts.tolerance } else { 1e-6 };
            match sv.newton(&ks, s, st, opts.max_iterations, tol, false)? {
                Ok((next, it, km)) => {
                    total += it;
                    if last {
                        return finish(next, total, km);
                    }
                    last_ok = Some((next, ks));
                    done = s;
                    ds = (ds * 1.5).min(0.25);
                }
                Err((it, _)) => {
                    total += it;
                    ds *= 0.5;
                }
            }
        }
    }
    Err(Error::NoConvergence { what: "B-spline interpolation", iterations: direct_it, residual: direct_res })
}

impl<'a> Solver<'a> {
    /// The residual of the row at matrix position `r` (keyframe error as a rotation vector, or
    /// rate error target − value weighted by `h^d`, `h` the mean keyframe spacing); `q` the
    /// orientation there when already known.
    #[inline]
    fn residual(&self, curve: &Work<'_>, r: usize, q: Option<Quat>, keys: &[Quat], rs: f64) -> Vec3 {
        let (sys, ri) = (self.sys, self.row_order[r]);
        let (row, mut hint) = (&sys.rows[ri], self.row_span[ri] as usize);
        match row.kind {
            Kind::Key(j) => {
                let q = q.unwrap_or_else(|| curve.eval_in_domain(row.t, &mut hint));
                (q.conj() * keys[j as usize]).unit_to_rotation_vector()
            }
            Kind::Rate(d, i) => {
                let (d, target) = (d as usize, sys.targets[i as usize]);
                let k = curve.kinematics_in_domain(row.t, d, &mut hint);
                let v = [k.omega, k.omega, k.alpha, k.jerk][d];
                (target * rs - v) * self.h.powi(d as i32)
            }
        }
    }

    /// The merit `Σ |F|²` of residuals `f` (matrix order), the largest keyframe error and the
    /// largest weighted rate error.
    fn measure(&self, f: &mut [Vec3]) -> (f64, f64, f64) {
        let part = |from: usize, f: &mut [Vec3]| {
            let (mut merit, mut key_max, mut rate_max) = (0.0, 0.0f64, 0.0f64);
            for (k, r) in f.iter().enumerate() {
                let n2 = r.norm_squared();
                merit += n2;
                match self.sys.rows[self.row_order[from + k]].kind {
                    Kind::Key(_) => key_max = key_max.max(n2),
                    Kind::Rate(..) => rate_max = rate_max.max(n2),
                }
            }
            (merit, key_max, rate_max)
        };
        let (a, b) = for_halves(self.sys.par, f, part);
        (a.0 + b.0, a.1.max(b.1).sqrt(), a.2.max(b.2).sqrt())
    }

    /// Residuals of `curve` in matrix order into `f`, with [`Solver::measure`].
    fn residuals(&self, curve: &Work<'_>, keys: &[Quat], rs: f64, f: &mut [Vec3]) -> (f64, f64, f64) {
        for_halves(self.sys.par, f, |from, out| {
            for (k, o) in out.iter_mut().enumerate() {
                *o = self.residual(curve, from + k, None, keys, rs);
            }
        });
        self.measure(f)
    }

    /// Row `r` (matrix position) of the Newton matrix at `curve`, its block for unknown `u` in
    /// column `column(u)` (none: dropped), and its residual.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn newton_row(
        &self,
        curve: &Work<'_>,
        keys: &[Quat],
        rs: f64,
        r: usize,
        jac: &mut Jacobian,
        out: &mut m3::BandRow<'_, m3::Mat3f>,
        column: impl Fn(usize) -> Option<usize>,
    ) -> Vec3 {
        let sys = self.sys;
        let ri = self.row_order[r];
        let (row, mut hint) = (&sys.rows[ri], self.row_span[ri] as usize);
        let (d, q) = jac_for(curve, row, &mut hint, jac);
        let hd = self.h.powi(d as i32);
        for (a, i) in jac.indices().enumerate() {
            if let Some(c) = column(sys.unknown_of(i)) {
                let b = &jac.blocks[a][d];
                // outside the profile only controls with a vanishing basis function (zero blocks)
                out.add(c, &m3::narrow(&if d == 0 { *b } else { m3::scale(b, hd) }));
            }
        }
        self.residual(curve, r, Some(q), keys, rs)
    }

    /// The Newton matrix at `curve`, assembled and factored, and in the same pass the residuals
    /// (the orientations come with the Jacobians), as [`Solver::residuals`]. `Err` when the matrix
    /// is singular (`f` is then incomplete).
    fn jacobian_and_residuals(&mut self, curve: &Work<'_>, keys: &[Quat], rs: f64, f: &mut [Vec3]) -> Result<(f64, f64, f64)> {
        let sys = self.sys;
        let mut band = core::mem::replace(&mut self.band, TwistedBand::new(&[], false));
        let this = &*self;
        let fill = |r, jac: &mut Jacobian, out: &mut m3::BandRow<'_, m3::Mat3f>| {
            this.newton_row(curve, keys, rs, r, jac, out, |u| Some(sys.pos(u)))
        };
        let done = band.assemble_and_factor("B-spline interpolation (Newton step)", f, fill);
        self.band = band;
        done?;
        Ok(self.measure(f))
    }

    /// Local repair of a few stubborn regions (see [`Solver::newton`]): the unknown of each row
    /// with error above [`REPAIR_BAD`], widened by [`REPAIR_MARGIN`] unknowns on both sides
    /// (cyclically for closed curves; windows reaching a bad unknown extended), is solved on its
    /// own: Newton on the window's rows and controls with every other control held
    /// ([`Solver::local_newton`]), at the cost of a few dozen rows per iteration instead of the
    /// whole curve. A window where that stalls (a local minimum of its merit) is continued from
    /// its state before to the keyframes: the window's keyframe targets `u_j Exp(s Log(u_j⁻¹ r_j))`,
    /// `u_j` the curve's orientation there before, for `s` stepping to 1 (steps halved when a
    /// stage fails, doubled when it succeeds). Windows longer than [`REPAIR_LONGEST`] rows (or a
    /// sixteenth of the curve) are not local and left to the whole-curve iteration. Returns
    /// whether any control moved and how many windows that continuation did not bring to their
    /// keyframes; `None` when more than a [`REPAIR_MOST`]th of the rows are stubborn (nothing is
    /// done then).
    fn repair(&self, curve: &mut Work<'_>, keys: &[Quat], rs: f64, f: &[Vec3]) -> Option<(bool, usize)> {
        let sys = self.sys;
        let nu = sys.n_unknowns;
        let bad = self.unknowns_above(f, REPAIR_BAD);
        if bad.len() > nu / REPAIR_MOST {
            return None;
        }
        let (mut moved, mut stuck) = (false, 0);
        let mut targets: Option<Vec<Quat>> = None;
        for run in self.windows(bad) {
            if run.len > REPAIR_LONGEST.max(nu / 16) {
                continue; // not a local region: left to the whole-curve iteration
            }
            let win = LocalWindow::new(self, run);
            let before = win.save(curve);
            if self.local_newton(curve, keys, rs, &win, REPAIR_DONE) {
                moved = true;
                continue;
            }
            // continuation from the window as it was (a solution of its own targets)
            win.restore(curve, &before);
            let targets = targets.get_or_insert_with(|| keys.to_vec());
            let rows: Vec<(usize, Quat)> = win
                .rows
                .iter()
                .filter_map(|&r| {
                    let ri = self.row_order[r];
                    let Kind::Key(j) = sys.rows[ri].kind else { return None };
                    let mut hint = self.row_span[ri] as usize;
                    Some((j as usize, curve.eval_in_domain(sys.rows[ri].t, &mut hint)))
                })
                .collect();
            let (mut done, mut ds) = (0.0f64, 0.25f64);
            while done < 1.0 && ds >= 1.0 / 64.0 {
                let s = (done + ds).min(1.0);
                for &(j, u) in &rows {
                    targets[j] = u * Quat::exp((u.conj() * keys[j]).log() * s);
                }
                let stage = win.save(curve);
                if self.local_newton(curve, targets, rs, &win, REPAIR_DONE) {
                    (done, ds) = (s, (ds * 2.0).min(0.5));
                } else {
                    win.restore(curve, &stage);
                    ds *= 0.5;
                }
            }
            for &(j, _) in &rows {
                targets[j] = keys[j];
            }
            moved |= done > 0.0;
            stuck += usize::from(done < 1.0);
        }
        Some((moved, stuck))
    }

    /// The unknowns of the rows whose residual (in `f`, matrix order) is larger than `above`.
    fn unknowns_above(&self, f: &[Vec3], above: f64) -> Vec<usize> {
        (0..f.len()).filter(|&r| f[r].norm_squared() > above * above).map(|r| self.sys.unknown_at(r)).collect()
    }

    /// Runs of unknowns around the unknowns `bad`, each widened by [`REPAIR_MARGIN`] on both
    /// sides, merged where they meet (open systems: clipped to the unknowns; periodic ones:
    /// cyclic, the last may reach around to the first).
    fn windows(&self, mut bad: Vec<usize>) -> Vec<Run> {
        let sys = self.sys;
        let nu = sys.n_unknowns;
        bad.sort_unstable();
        // runs `start ..= end`: a bad one within a run extends it
        let (m, n) = (REPAIR_MARGIN as isize, nu as isize);
        let mut runs: Vec<(isize, isize)> = Vec::new();
        for &u in &bad {
            let u = u as isize;
            match runs.last_mut() {
                Some(last) if u <= last.1 => last.1 = u + m,
                _ => runs.push((u - m, u + m)),
            }
        }
        if !sys.periodic {
            runs.iter_mut().for_each(|r| *r = (r.0.max(0), r.1.min(n - 1)));
        } else if runs.len() > 1 && runs[runs.len() - 1].1 >= runs[0].0 + n + m {
            let last = runs.pop().unwrap_or_default();
            runs[0].0 = last.0 - n;
        }
        runs.into_iter().map(|(a, b)| Run { first: a.rem_euclid(n) as usize, len: ((b - a + 1) as usize).min(nu), nu }).collect()
    }

    /// The last few rows to `tol`, locally (see [`Solver::newton`]): after a whole-curve step that
    /// left every row within [`POLISH_FROM`] and at most [`POLISH_MOST`] rows (and a 64th of all)
    /// above `tol`, those rows are solved to `tol` on windows as in [`Solver::repair`]; then
    /// every row within the bandwidth of a window is evaluated again into `f`, so `f` is exact for
    /// every row (no other row depends on a control that moved). `false` when not applicable
    /// (nothing was done).
    fn polish(&self, curve: &mut Work<'_>, keys: &[Quat], rs: f64, f: &mut [Vec3], tol: f64) -> bool {
        let sys = self.sys;
        let nu = sys.n_unknowns;
        let bad = self.unknowns_above(f, tol);
        if bad.is_empty() || bad.len() > POLISH_MOST.min(nu / 64) {
            return false;
        }
        let mut rows = Vec::new();
        for run in self.windows(bad) {
            let win = LocalWindow::new(self, run);
            // (a window that does not converge is left at its best point for the whole curve)
            self.local_newton(curve, keys, rs, &win, tol);
            for &c in &win.rows {
                rows.extend(c.saturating_sub(self.bandwidth)..(c + self.bandwidth + 1).min(nu));
            }
        }
        rows.sort_unstable();
        rows.dedup();
        for r in rows {
            f[r] = self.residual(curve, r, None, keys, rs);
        }
        true
    }

    /// Newton on a [`LocalWindow`]'s rows and controls (the others held), with monotone
    /// backtracking on the window's merit; `true` when its residuals reach `tol` (rad, or weighted
    /// rate units), `false` when it stalls (the state is then the best point reached).
    fn local_newton(&self, curve: &mut Work<'_>, keys: &[Quat], rs: f64, win: &LocalWindow, tol: f64) -> bool {
        let done = |f: &[Vec3]| f.iter().all(|v| v.norm_squared() <= tol * tol);
        let mut band = TwistedBand::<m3::Mat3f>::new(&win.prof, false);
        let (mut step, mut trial) = (vec![Vec3::ZERO; win.run.len], vec![Vec3::ZERO; win.run.len]);
        let merit = |f: &[Vec3]| f.iter().map(|v| v.norm_squared()).sum::<f64>();
        for _ in 0..REPAIR_ITERATIONS {
            let here: &Work<'_> = curve;
            let fill = |p: usize, jac: &mut Jacobian, out: &mut m3::BandRow<'_, m3::Mat3f>| {
                self.newton_row(here, keys, rs, win.rows[p], jac, out, |u| win.run.column(u))
            };
            if band.assemble_and_factor("B-spline interpolation (local repair)", &mut step, fill).is_err() {
                return false;
            }
            if done(&step) {
                return true;
            }
            let m0 = merit(&step);
            band.solve(&mut step);
            clip(&mut step);
            let from = win.save(curve);
            let mut lambda = 1.0;
            loop {
                win.step_from(curve, &from, &step, lambda);
                for (p, t) in trial.iter_mut().enumerate() {
                    *t = self.residual(curve, win.rows[p], None, keys, rs);
                }
                if merit(&trial) < m0 {
                    if done(&trial) {
                        return true;
                    }
                    break;
                }
                lambda *= 0.5;
                if lambda < 1e-3 {
                    win.restore(curve, &from);
                    return false;
                }
            }
        }
        false
    }

    /// The commutative start: scalar collocation solve on the unwrapped rotation vectors.
    fn initial(&mut self, keys: &[Quat], rs: f64) -> Result<Work<'a>> {
        let sys = self.sys;
        let (nu, m) = (sys.n_unknowns, keys.len() - 1);
        // v_j = Σ_{i ≤ j} Log(r_{i−1}⁻¹ r_i): the steps (in parallel), then their running sum
        let mut v = collect_halves(sys.par, keys.len(), |j| {
            if j > 0 {
                let (axis, angle) = increment_near(keys[j - 1], keys[j], Vec3::ZERO);
                axis * (2.0 * angle)
            } else {
                Vec3::ZERO
            }
        });
        for j in 1..v.len() {
            v[j] = v[j - 1] + v[j];
        }
        let wrap = v[m];
        // right-hand sides in matrix order (periodic: the controls past the seam are the first
        // ones continued by whole turns `wrap`)
        let mut rhs = collect_halves(sys.par, nu, |r| {
            let ri = self.row_order[r];
            let row = &sys.rows[ri];
            let mut b = match row.kind {
                Kind::Key(j) => v[j as usize],
                Kind::Rate(_, i) => sys.targets[i as usize] * rs,
            };
            if sys.periodic {
                for (i, w) in self.rb.weights(self.row_span[ri] as usize, row.order()).filter(|&(i, _)| i >= nu) {
                    b -= wrap * (w * (i / nu) as f64);
                }
            }
            b
        });
        self.scalar.solve(&mut rhs);
        let p = |s: usize| rhs[sys.pos(s)];
        // Each control relative to its own keyframe (c_s = r_j Exp(P_s − v_j) in the commutative
        // picture), so approximation errors stay local instead of accumulating along the curve;
        // increments on the branch the linear solve suggests, ω_s ≈ (P_s − P_{s−1})/2 (they may
        // exceed 2π). A periodic control whose row's column wrapped around the seam (s < j)
        // belongs to its keyframe one period earlier: `v_j − wrap`, and `r_j` times the wrap sign.
        let key_of = sys.key_of(m);
        let n = sys.basis.num_controls();
        // (the repeated controls of a periodic curve are set by `complete`)
        let controls = collect_halves(sys.par, n, |s| {
            if s >= nu {
                return Quat::IDENTITY;
            }
            let j = key_of[s];
            if sys.periodic && s < j {
                keys[j] * Quat::from_rotation_vector(p(s) - (v[j] - wrap)) * sys.wrap_sign
            } else {
                keys[j] * Quat::from_rotation_vector(p(s) - v[j])
            }
        });
        let (axes, angles) = (collect_halves(sys.par, n, |_| Vec3::ZERO), collect_halves(sys.par, n, |_| 0.0));
        let mut c = CumulativeCurve::solver_state(self.rb, controls, axes, angles);
        complete(sys, &mut c, |s, a, b, _| {
            increment_near(a, b, if s < nu { (p(s) - p(s - 1)) * 0.5 } else { (p(0) + wrap - p(nu - 1)) * 0.5 })
        });
        Ok(c)
    }

    /// Newton on the controls (increments follow on their continuous branch) with backtracking.
    /// `Ok(Ok((state, iterations, key error)))` on convergence, `Ok(Err((iterations, key error)))`
    /// when stuck or out of iterations.
    ///
    /// The Jacobian is refreshed while the keyframe error is above 1e-6 (near the solution the
    /// factorisation is reused: chord steps). Where the next point is expected to want a fresh one
    /// (the error now ≥ 3e-3, but at most [`REPAIR_LIKELY`]), the full step's residuals are
    /// evaluated together with its Jacobian, in one pass. From the second iteration on, when at
    /// most a [`REPAIR_MOST`]th of the rows are off by more than [`REPAIR_BAD`], those regions are
    /// first solved locally ([`Solver::repair`]); when some of them stall twice and
    /// `give_up_when_stuck` (the direct attempt on an open curve), this gives up for the
    /// continuation. After a step that leaves every row within [`POLISH_FROM`], the few rows still
    /// above `tol` are corrected locally ([`Solver::polish`]).
    #[allow(clippy::type_complexity)]
    fn newton<'c>(
        &mut self,
        keys: &[Quat],
        rs: f64,
        mut curve: Work<'c>,
        max_iterations: usize,
        tol: f64,
        give_up_when_stuck: bool,
    ) -> Result<core::result::Result<(Work<'c>, usize, f64), (usize, f64)>> {
        let sys = self.sys;
        let nu = sys.n_unknowns;
        let mut cn = curve.clone();
        let mut f = collect_halves(sys.par, nu, |_| Vec3::ZERO);
        let mut fnew = collect_halves(sys.par, nu, |_| Vec3::ZERO);
        // `fresh`: the factorisation is the Jacobian at `curve`; `factored`: at some earlier point
        let (mut merit, mut key_max, mut rate_max) = match self.jacobian_and_residuals(&curve, keys, rs, &mut f) {
            Ok(m) => m,
            Err(_) => return Ok(Err((1, self.residuals(&curve, keys, rs, &mut f).1))),
        };
        let (mut fresh, mut factored) = (true, true);
        let mut nonmono = 0;
        let mut key_max_earlier = key_max;
        let mut stuck_before = false;
        for it in 0..=max_iterations {
            if key_max <= tol && rate_max <= tol {
                return Ok(Ok((curve, it, key_max)));
            }
            if it == max_iterations || !merit.is_finite() {
                return Ok(Err((it, key_max)));
            }
            // A few stubborn regions left (the rest converging): solved locally, for little.
            // Where even that stalls twice, the continuation (see `solve`) does better.
            if it > 0 && key_max > REPAIR_BAD {
                if let Some((moved, stuck)) = self.repair(&mut curve, keys, rs, &f) {
                    if moved {
                        (fresh, factored) = (false, false);
                    }
                    if give_up_when_stuck && stuck > 0 && stuck_before {
                        return Ok(Err((it, key_max)));
                    }
                    stuck_before = stuck > 0;
                }
            }
            if !fresh && !(factored && key_max < 1e-6 && rate_max < 1e-6) {
                match self.jacobian_and_residuals(&curve, keys, rs, &mut f) {
                    Ok(m) => (merit, key_max, rate_max) = m,
                    Err(_) => return Ok(Err((it + 1, key_max))),
                }
                factored = true;
            }
            // the step, in place of the residual (which is not needed again)
            let delta = &mut f;
            self.band.solve(delta);
            for_halves(sys.par, delta, |_, d| clip(d));
            let want_jacobian = (key_max >= 3e-3 || rate_max >= 3e-3) && key_max <= REPAIR_LIKELY;
            let mut lambda = 1.0;
            let (mut accepted, mut stagnant) = (false, false);
            for _ in 0..12 {
                {
                    let (old, delta) = (curve.raw_parts().0, &*delta);
                    for_halves(sys.par, &mut cn.raw_parts_mut().0[..nu], |from, new| {
                        for (k, q) in new.iter_mut().enumerate() {
                            let s = from + k;
                            *q = old[s] * Quat::from_rotation_vector(delta[sys.pos(s)] * lambda);
                        }
                    });
                }
                let (old, axes, angles) = curve.raw_parts();
                complete(sys, &mut cn, |s, a, b, _| increment_after(a, b, (old[s - 1], old[s]), axes[s], angles[s]));
                // the full step with its Jacobian (overwriting the factorisation, no longer needed)
                let fused = want_jacobian && lambda == 1.0;
                fresh = false;
                let (mn, kn, rn) = if fused {
                    factored = false;
                    match self.jacobian_and_residuals(&cn, keys, rs, &mut fnew) {
                        Ok(m) => {
                            (fresh, factored) = (true, true);
                            m
                        }
                        Err(_) => self.residuals(&cn, keys, rs, &mut fnew),
                    }
                } else {
                    self.residuals(&cn, keys, rs, &mut fnew)
                };
                // Non-monotone acceptance of the full step (a global merit would let one hard
                // region stall the whole curve); backtrack only when it grows a lot.
                let allow = if lambda == 1.0 { 4.0 } else { 1.0 };
                if mn.is_finite() && mn < merit * allow && (nonmono < 5 || mn < merit) {
                    if mn >= merit {
                        nonmono += 1;
                    }
                    core::mem::swap(&mut curve, &mut cn);
                    core::mem::swap(&mut f, &mut fnew);
                    stagnant = mn > 0.5 * merit;
                    merit = mn;
                    key_max = kn;
                    rate_max = rn;
                    accepted = true;
                    break;
                }
                fresh = false; // a rejected point's Jacobian is of no use
                lambda *= 0.5;
            }
            // The few rows the step left above the tolerance, corrected locally (for little, in
            // place of another whole-curve step).
            if accepted
                && (key_max > tol || rate_max > tol)
                && key_max.max(rate_max) <= POLISH_FROM
                && self.polish(&mut curve, keys, rs, &mut f, tol)
            {
                (merit, key_max, rate_max) = self.measure(&mut f);
                fresh = false;
            }
            if accepted && it % 20 == 19 {
                // Stalled: not even halving the keyframe error in twenty iterations (the
                // continuation does better from here).
                if key_max > 0.5 * key_max_earlier {
                    return Ok(Err((it + 1, key_max)));
                }
                key_max_earlier = key_max;
            }
            // At the round-off floor (no decrease possible, or the step not even halving the merit)
            // with the keyframes hit: the rate rows' floor grows with the rates' size, so they get
            // 1e3 × tol.
            if (!accepted || stagnant) && key_max <= tol && rate_max <= 1e3 * tol {
                return Ok(Ok((curve, it + 1, key_max)));
            }
            if !accepted {
                return Ok(Err((it + 1, key_max)));
            }
        }
        Ok(Err((max_iterations, key_max)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `increment_after` continues the old increment's branch and agrees with `increment_near`
    /// (hinted by the old increment) for small and large moves, old angles in `[0, π]`, in
    /// `(π, 2π)` (the vector part then points against the axis) and a whole turn further, and an
    /// angle that passes through zero (the axis flips).
    #[test]
    fn increment_after_agrees_with_increment_near() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut fast = 0;
        for case in 0..4000 {
            let rv = |s: f64, next: &mut dyn FnMut() -> f64| Vec3::new(next(), next(), next()) * s;
            let a0 = Quat::from_rotation_vector(rv(6.0, &mut next));
            // the old increment (S³ units): its own branch in [0, π], an angle in (π, 2π), or a
            // whole turn (2π) further
            let d0 = rv([1e-3, 0.3, 5.0][(case / 15) % 3], &mut next);
            let (axis, angle) = match case % 3 {
                0 => (d0.normalized_or_zero(), 0.5 * d0.norm()),
                1 => (d0.normalized_or_zero(), core::f64::consts::PI + 0.5 * d0.norm().min(3.0)),
                _ => (d0.normalized_or_zero(), core::f64::consts::TAU + 0.5 * d0.norm()),
            };
            let b0 = a0 * Quat::exp(axis * angle);
            let (ax0, th0) = increment_near(a0, b0, axis * angle);
            // (the branch increment_near takes; near angle π the axis is found only to ~1e-16/sin)
            assert!((ax0 * th0 - axis * angle).norm() < 1e-9, "case {case}: the old increment");
            let size = [1e-9, 1e-6, 1e-4, 3e-3, 0.3][case % 5];
            let a = a0 * Quat::from_rotation_vector(rv(size, &mut next));
            let b = b0 * Quat::from_rotation_vector(rv(size, &mut next));
            let (ax1, th1) = increment_after(a, b, (a0, b0), axis, angle);
            let (ax2, th2) = increment_near(a, b, axis * angle);
            let err = (ax1 * th1 - ax2 * th2).norm();
            assert!(err < 1e-14 * th2.max(1.0), "case {case}: {ax1:?} {th1} vs {ax2:?} {th2} ({err:e})");
            assert!(th1 >= 0.0 && (ax1.norm() - 1.0).abs() < 1e-14, "case {case}");
            assert!(Quat::exp(ax1 * th1).dot(a.conj() * b) > 1.0 - 1e-14, "case {case}: not a⁻¹b");
            fast += usize::from(size < 1e-3 && th0 > 1e-2);
        }
        assert!(fast > 1000);
        // through zero: the angle shrinks past 0, the axis flips
        let (a0, axis) = (Quat::IDENTITY, Vec3::new(0.0, 0.6, 0.8));
        let b0 = Quat::exp(axis * 1e-4);
        let b = Quat::exp(axis * -1e-4);
        let (ax1, th1) = increment_after(a0, b, (a0, b0), axis, 1e-4);
        assert!((ax1 + axis).norm() < 1e-12 && (th1 - 1e-4).abs() < 1e-16, "{ax1:?} {th1}");
    }
}

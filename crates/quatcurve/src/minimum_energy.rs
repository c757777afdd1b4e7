//! Minimum-energy B-spline quaternion curves through timed keyframes
//! (`BSpline::minimum_energy`): the paper's open problem, orientation curves of least torque.
//!
//! For keyframes `(t_j, r_j)`, `j = 0..m`, the curve is the order-`k` cumulative B-spline that
//! passes through every keyframe (`Log(q(t_j)⁻¹ r_j) = 0`, to the tolerance) and minimises
//!
//! ```text
//! ∫ |Ω̇|² dt      or      ∫ |τ|² dt,   τ = I Ω̇ + Ω × I Ω      ([`Energy`])
//! ```
//!
//! over the space of B-splines with `K = knots_per_interval` equal spans between consecutive
//! keyframes: `k`-fold end knots at `t_0`, `t_m`, simple interior knots at every keyframe time and
//! at `t_j + (t_{j+1} − t_j) i/K`, `i = 1..K−1` (`mK + k − 1` controls); periodic curves continue
//! those knots by the period on both sides (`mK` distinct controls). The energy is the
//! Gauss–Legendre sum of [`crate::energy`] on every span.
//!
//! **Ends** ([`EndCondition`]): `Natural` imposes nothing — the variational problem's natural
//! boundary conditions (about one axis `Ω̇ = 0`) come out of the minimisation; `Clamped(Ω)` the
//! body angular velocity (rad/s) at that end; `Periodic` (both ends, first and last keyframe the
//! same rotation) a closed curve, C^{k−2} across the seam.
//!
//! About one axis the acceleration optimum over cubics (`k = 4`) is the natural (or clamped)
//! cubic spline of the angles, for every `K` (it lies in every one of these spaces), which is
//! what [`BSpline::interpolate`](crate::BSpline::interpolate) gives with `K = 1`. Off one axis the
//! optimum approaches the Riemannian cubic (Noakes, Heinzinger & Paden 1989) as `K` grows. With an
//! isotropic inertia `aI` the torque is `a Ω̇`, so the torque optimum is the acceleration optimum.
//!
//! **Solver.** Equality-constrained Gauss–Newton (SQP, `solve/constrained.rs`) on the control
//! perturbations `q_i ← q_i Exp(δ_i)`: the energy's quadrature residuals and the keyframe and
//! end-rate constraints with their exact Jacobian blocks ([`crate::jacobian`]) form a banded KKT
//! system, factored in O(n) per iteration, its steps Anderson-mixed (the residuals are not small
//! at the optimum, so plain Gauss–Newton converges only linearly). It starts from
//! [`BSpline::interpolate`](crate::BSpline::interpolate)'s curve through the same keyframes with
//! the same ends (its own controls when the spaces coincide, `K = 1` and even `k`; otherwise that
//! curve sampled at the Greville abscissae of the finer knots); where interpolation does not
//! converge, from the piecewise slerp through the keyframes sampled the same way. A start that
//! misses the constraints (a sampled one) is first made to meet them (restoration: the same KKT
//! system without the energy's gradient), and the SQP returns its feasible iterate of least
//! energy, so the result never has more energy than the feasible start. For the torque on open
//! curves it also starts from the cumulative Hermite spline with the same ends (sampled the same
//! way; a local method from interpolation's curve alone can stop in a poor basin when the end
//! rates are fast) and returns the lower of the two; the second stops early once within
//! 3e−3 rad (every control) of the first's optimum, on its way there.

use crate::basis::{CumulativeBasis, KnotBasis};
use crate::bspline::BSpline;
use crate::curve::{normalize_rotations, CumulativeCurve, Curve, CurveOptions, Extrapolate, Form};
use crate::solve::state::increment_of;
use crate::energy::{energy_sum, for_each_residual, span_nodes, Energy, NodeRows};
use crate::error::{Error, Result};
use crate::hermite_spline::{catmull_rom_velocities, HermiteSpline};
use crate::interpolate::{check_keyframe_problem, EndCondition, InterpolateOptions};
use crate::jacobian::{jr_inv, Jacobian};
use crate::quat::{Quat, Vec3};
use crate::solve::band::{self as m3, Mat3};
use crate::solve::constrained::{constrained_least_squares, Constrained, ConstrainedSettings};

/// Settings of [`BSpline::minimum_energy`](crate::BSpline::minimum_energy).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MinimumEnergyOptions {
    /// What is minimised (default [`Energy::Acceleration`]).
    pub energy: Energy,
    /// B-spline order `k`, 3..=6 (default 4: the cubic); periodic curves need an even order.
    pub order: usize,
    /// Knot spans between consecutive keyframes, `K ≥ 1` (default 4).
    pub knots_per_interval: usize,
    /// SQP iterations at most (default 100).
    pub max_iterations: usize,
    /// Largest keyframe error accepted, radians (default 1e−12; also the clamped ends' rate
    /// error times the mean keyframe spacing).
    pub tolerance: f64,
    /// Form and extrapolation of the result; keyframe signs never matter (rotations).
    pub curve: CurveOptions,
}

impl Default for MinimumEnergyOptions {
    fn default() -> Self {
        MinimumEnergyOptions {
            energy: Energy::Acceleration,
            order: 4,
            knots_per_interval: 4,
            max_iterations: 100,
            tolerance: 1e-12,
            curve: CurveOptions::default(),
        }
    }
}

/// What [`BSpline::minimum_energy`](crate::BSpline::minimum_energy) did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MinimumEnergyReport {
    /// The energy reached (the quadrature sum minimised: rad²/s³, or (N·m)²·s for the torque).
    pub energy: f64,
    /// The energy of the start: interpolation's curve (in the finer space when it differs),
    /// first made to meet the keyframes and end rates (the least change in the energy's Gauss–Newton
    /// metric); the returned energy is never above it.
    pub start_energy: f64,
    /// SQP iterations.
    pub iterations: usize,
    /// Largest keyframe error `|Log(q(t_j)⁻¹ r_j)|`, radians.
    pub max_keyframe_error: f64,
    /// Largest clamped-end rate error `|Ω(t) − Ω_end|`, rad/s (0 without clamped ends).
    pub max_rate_error: f64,
    /// Starts solved from: 1, or 2 for the torque on open curves (interpolation's curve, then
    /// the cumulative Hermite spline with the same ends, [`HermiteSpline`]).
    pub starts: usize,
    /// The start whose result is returned (the least energy): 0 interpolation's, 1 Hermite's.
    pub chosen_start: usize,
    /// Starts stopped early because they came within 3·10⁻³ rad of an earlier start's optimum
    /// in every control (that optimum is then their result).
    pub merged_starts: usize,
}

impl CumulativeCurve<KnotBasis> {
    /// The order-`k` B-spline through `rotations[j]` at `times[j]` (strictly increasing, at
    /// least 2; 3 for periodic curves) of least energy, with end conditions `start`, `end`; see
    /// the [module docs](crate::minimum_energy). When no start reaches the tolerance within
    /// `max_iterations`: [`Error::MinimumEnergyNoConvergence`] with the report of the attempt
    /// that ended with the least energy (its `iterations` those of all starts).
    ///
    /// ```
    /// use quatcurve::{BSpline, Curve, EndCondition, MinimumEnergyOptions, Quat, Vec3};
    /// use quatcurve::dynamics::{acceleration_energy, QuadratureOptions};
    /// let times = [0.0, 1.0, 2.5, 3.0];
    /// let keys: Vec<Quat> = (0..4).map(|i| Quat::from_rotation_vector(
    ///     Vec3::new(0.5 * i as f64, (i as f64).sin(), 0.2))).collect();
    /// let nat = EndCondition::Natural;
    /// let (c, rep) = BSpline::minimum_energy(&times, &keys, nat, nat, &MinimumEnergyOptions::default()).unwrap();
    /// assert!(rep.max_keyframe_error <= 1e-10);
    /// assert!(c.eval(2.5).unwrap().dot(keys[2]).abs() > 1.0 - 1e-15);
    /// // no more energy than interpolation's curve through the same keyframes
    /// let i = BSpline::interpolate(&times, &keys, 4, nat, nat, Default::default()).unwrap();
    /// let q = QuadratureOptions::default();
    /// assert!(acceleration_energy(&c, &q).unwrap().value <= acceleration_energy(&i, &q).unwrap().value);
    /// ```
    ///
    /// Far-off absolute times (Unix seconds) are solved relative to the first one and the knots
    /// measured from it ([`KnotBasis::with_origin`]): the curve through the relative times, exactly.
    pub fn minimum_energy(
        times: &[f64],
        rotations: &[Quat],
        start: EndCondition,
        end: EndCondition,
        opts: &MinimumEnergyOptions,
    ) -> Result<(Self, MinimumEnergyReport)> {
        crate::origin::solve_relative(times, &[], |ts, _| {
            Self::minimum_energy_relative(ts, rotations, start, end, opts, MERGE_ANGLE)
        })
    }

    /// [`minimum_energy`](Self::minimum_energy) on the times as given, a later start stopping
    /// within `merge_angle` of an earlier start's optimum ([`MERGE_ANGLE`]; 0: never).
    fn minimum_energy_relative(
        times: &[f64],
        rotations: &[Quat],
        start: EndCondition,
        end: EndCondition,
        opts: &MinimumEnergyOptions,
        merge_angle: f64,
    ) -> Result<(Self, MinimumEnergyReport)> {
        let k = opts.order;
        if opts.knots_per_interval == 0 || opts.knots_per_interval > 1000 {
            return Err(Error::OrderOutOfRange { arg: "knots_per_interval", got: opts.knots_per_interval, min: 1, max: 1000 });
        }
        check_keyframe_problem(times, rotations, k, [start, end], opts.tolerance, opts.knots_per_interval)?;
        let periodic = start == EndCondition::Periodic || end == EndCondition::Periodic;
        opts.energy.check()?;
        let keys = normalize_rotations("rotations", rotations, false)?;
        // the start: interpolation through the same keyframes with the same ends (which also
        // checks the end conditions and a periodic curve's keyframes and order)
        // (the start need not hit the keyframes exactly: 1e-9 rad; where interpolation fails, the
        // piecewise slerp through the keyframes is the start)
        check_ends(start, end)?;
        let form_only = CurveOptions { extrapolate: Extrapolate::Error, keep_signs: false, ..opts.curve };
        let io = InterpolateOptions { curve: form_only, tolerance: 1e-9, ..Default::default() };
        let interp = match BSpline::interpolate_with(times, &keys, k, start, end, &io) {
            Ok((c, _)) => c,
            Err(Error::NoConvergence { .. }) => BSpline::piecewise_slerp(times, &keys, form_only)?,
            Err(e) => return Err(e),
        };
        let mut pb = Problem::new(times, keys, k, opts, start, end, periodic)?;
        pb.merge_angle = merge_angle;
        let u0 = pb.start_controls(&interp);
        let same = interp.basis().knots() == pb.basis.knots();
        let mut starts = vec![pb.state(u0, if same { Some(&interp) } else { None })?];
        // the second start (torque, open curves): the cumulative Hermite spline with the same
        // ends, whose path the classic slews follow (skipped where its rates are not representable)
        if opts.energy != Energy::Acceleration && !periodic {
            if let Some(u) = hermite_start(times, &pb.keys, start, end, form_only).map(|h| pb.greville_samples(&h)) {
                starts.extend(pb.state(u, None).ok());
            }
        }
        let settings = ConstrainedSettings {
            max_iterations: opts.max_iterations,
            constraint_tol: opts.tolerance,
            rel_tol: 1e-10,
            restore_only: false,
        };
        let restore = ConstrainedSettings { restore_only: true, ..settings };
        let tried = starts.len();
        // the converged result of least energy, and (for the error when none converges) the
        // unconverged attempt of least energy or the first error met
        let (mut best, mut unconverged, mut first_error): (Option<(BSpline, MinimumEnergyReport)>, Option<MinimumEnergyReport>, Option<Error>) =
            (None, None, None);
        let (mut start_energy, mut iterations, mut merged) = (f64::NAN, 0, 0);
        for (i, st) in starts.into_iter().enumerate() {
            // made feasible first (the least change in the energy's metric), so that the start's
            // energy is one of a curve meeting the constraints and the result never exceeds it
            let (st, r0) = constrained_least_squares(&pb, st.clone(), &restore).unwrap_or((st, restore_failed()));
            iterations += r0.iterations;
            if i == 0 {
                start_energy = pb.cost(&st);
            }
            let ((u, curve), rep) = match constrained_least_squares(&pb, st, &settings) {
                Ok(x) => x,
                Err(e) => {
                    first_error.get_or_insert(e);
                    continue;
                }
            };
            iterations += rep.iterations;
            if rep.merged {
                // (on its way to an earlier start's optimum: that one is the result)
                merged += 1;
                continue;
            }
            let (key_err, rate_err) = pb.errors(&curve);
            let report = MinimumEnergyReport {
                energy: rep.cost,
                start_energy,
                iterations: 0,
                max_keyframe_error: key_err,
                max_rate_error: rate_err,
                starts: tried,
                chosen_start: i,
                merged_starts: 0,
            };
            if !rep.converged || !(key_err <= opts.tolerance) {
                if unconverged.map_or(true, |u: MinimumEnergyReport| !(u.energy <= report.energy)) {
                    unconverged = Some(report);
                }
                continue;
            }
            pb.optima.push(u);
            if best.as_ref().map_or(true, |(_, r)| rep.cost < r.energy) {
                best = Some((curve, report));
            }
        }
        match (best, unconverged, first_error) {
            (Some((curve, report)), _, _) => {
                let report = MinimumEnergyReport { iterations, start_energy, merged_starts: merged, ..report };
                Ok((curve.with_extrapolate(opts.curve.extrapolate), report))
            }
            (None, Some(report), _) => {
                Err(Error::MinimumEnergyNoConvergence(Box::new(MinimumEnergyReport { iterations, start_energy, merged_starts: merged, ..report })))
            }
            (None, None, e) => Err(e.unwrap_or(Error::NoConvergence { what: "minimum-energy curve", iterations, residual: f64::NAN })),
        }
    }
}

/// A restoration that did not run (an error building a step): the start is used as it is.
fn restore_failed() -> crate::solve::constrained::ConstrainedReport {
    crate::solve::constrained::ConstrainedReport { iterations: 0, converged: false, cost: f64::NAN, constraint_max: f64::NAN, merged: false }
}

/// The cumulative Hermite spline through the keyframes (paper §5.2) with the clamped end rates
/// and Catmull-Rom rates elsewhere ([`catmull_rom_velocities`]), or `None` where those rates are
/// not representable on their spans.
fn hermite_start(times: &[f64], keys: &[Quat], start: EndCondition, end: EndCondition, form: CurveOptions) -> Option<HermiteSpline> {
    let mut rates = catmull_rom_velocities(times, keys);
    let m = rates.len() - 1;
    for (c, i) in [(start, 0), (end, m)] {
        if let EndCondition::Clamped(w) = c {
            rates[i] = w;
        }
    }
    HermiteSpline::new(times, keys, Some(&rates), form).ok()
}

/// The end conditions' own checks (interpolation makes the same ones, but its failure to converge
/// must not hide them): periodic at both ends or neither, finite clamped rates.
fn check_ends(start: EndCondition, end: EndCondition) -> Result<()> {
    for (c, arg) in [(start, "start"), (end, "end")] {
        match c {
            EndCondition::Periodic if start != end => {
                return Err(Error::InvalidValue { arg, index: None, reason: "periodic must be given for both start and end" });
            }
            EndCondition::Clamped(w) if !w.is_finite() => return Err(Error::NonFinite { arg, index: 0 }),
            _ => {}
        }
    }
    Ok(())
}

/// The problem: the finer B-spline space, the energy's nodes, the keyframe and end-rate rows.
struct Problem<'a> {
    basis: KnotBasis,
    energy: Energy,
    /// the energy's quadrature nodes with the basis rows there
    nodes: NodeRows,
    times: &'a [f64],
    keys: Vec<Quat>,
    /// keyframe rows: `0..=m` (periodic: `0..m`, the last keyframe is the first)
    n_keys: usize,
    /// clamped ends: (time, body rate)
    rates: Vec<(f64, Vec3)>,
    /// the rate rows' weight: the mean keyframe spacing
    h: f64,
    /// distinct controls (periodic: `mK`, the last `k − 1` repeat the first)
    nu: usize,
    periodic: bool,
    /// periodic: control `i` is `wrap_sign^⌊i/nu⌋ u_{i mod nu}` (signs carried continuously)
    wrap_sign: f64,
    curve: CurveOptions,
    /// the unknown controls of the optima found from earlier starts
    optima: Vec<Vec<Quat>>,
    /// a later start stops within this angle of one of them (radians, [`MERGE_ANGLE`])
    merge_angle: f64,
}

/// A start's iterate within this angle (radians) of an earlier start's optimum in every control
/// stops ([`Problem::near_known_optimum`]): it is on its way there. (Measured before the SQP's
/// second-order correction, on the 1,000-keyframe inputs, `benches/minimum_energy.rs`: the second
/// torque start comes within this of the first's
/// optimum after about half its iterations, and ends within 5e−5 rad of it: 28 → 22 iterations for
/// a non-diagonal torque on `walk`, 38 → 31 on `turn`, 20 → 16 and 19 → 15 for a diagonal one;
/// where the second start's own end was the lower, the first's is above it by 2.4e−11 (`walk`,
/// non-diagonal) and 1.4e−14 (`turn`, diagonal) relative: below the stopping test's 1e−10.)
const MERGE_ANGLE: f64 = 3e-3;

impl<'a> Problem<'a> {
    #[allow(clippy::too_many_arguments)]
    fn new(
        times: &'a [f64],
        keys: Vec<Quat>,
        k: usize,
        opts: &MinimumEnergyOptions,
        start: EndCondition,
        end: EndCondition,
        periodic: bool,
    ) -> Result<Self> {
        let m = times.len() - 1;
        let kk = opts.knots_per_interval;
        let mut fine = Vec::with_capacity(m * kk + 1);
        for j in 0..m {
            fine.extend((0..kk).map(|i| times[j] + (times[j + 1] - times[j]) * i as f64 / kk as f64));
        }
        fine.push(times[m]);
        let spans = m * kk;
        let (basis, nu) = if periodic {
            let period = times[m] - times[0];
            let n = spans + k - 1;
            let knots: Vec<f64> = (0..n + k)
                .map(|kn| {
                    let i = kn as isize - (k as isize - 1);
                    let (w, r) = (i.div_euclid(spans as isize), i.rem_euclid(spans as isize) as usize);
                    fine[r] + period * w as f64
                })
                .collect();
            (KnotBasis::new(k, &knots, n)?, spans)
        } else {
            let mut knots = vec![times[0]; k];
            knots.extend_from_slice(&fine[1..spans]);
            knots.extend(std::iter::repeat(times[m]).take(k));
            let n = spans + k - 1;
            (KnotBasis::new(k, &knots, n)?, n)
        };
        let nodes = NodeRows::new(&basis, span_nodes(&basis.breakpoints(), opts.energy.points_per_span(k)));
        let mut rates = Vec::new();
        for (c, t) in [(start, times[0]), (end, times[m])] {
            if let EndCondition::Clamped(w) = c {
                rates.push((t, w));
            }
        }
        let n_keys = if periodic { m } else { m + 1 };
        let h = (times[m] - times[0]) / m as f64;
        // keep_signs: the controls' signs are carried continuously from the start (so that
        // increments past a quarter turn in S³ stay on their branch)
        let curve = CurveOptions { extrapolate: Extrapolate::Error, keep_signs: true, ..opts.curve };
        Ok(Problem { basis, energy: opts.energy, nodes, times, keys, n_keys, rates, h, nu, periodic, wrap_sign: 1.0, curve, optima: Vec::new(), merge_angle: MERGE_ANGLE })
    }

    /// The unknown that control `i` is.
    fn unknown_of(&self, i: usize) -> usize {
        if self.periodic { i % self.nu } else { i }
    }

    /// The curve of the unknown controls `u`, each increment (S³) on the branch nearest the one
    /// of `near` (a curve on the same knots: the previous state, or interpolation's), so that
    /// increments past half a turn stay on their branch.
    fn state(&self, u: Vec<Quat>, near: Option<&BSpline>) -> Result<(Vec<Quat>, BSpline)> {
        let sign = |i: usize| if self.periodic && (i / self.nu) % 2 == 1 { self.wrap_sign } else { 1.0 };
        let controls: Vec<Quat> = (0..self.basis.num_controls()).map(|i| u[self.unknown_of(i)] * sign(i)).collect();
        let hints = near.map(|c| c.increments());
        let omegas: Vec<Vec3> = (1..controls.len())
            .map(|i| {
                let w = hints.as_ref().map_or(Vec3::ZERO, |h| h[i - 1]);
                let (a, b) = (controls[i - 1], controls[i]);
                let (axis, angle) = match self.curve.form {
                    Form::Local => increment_of(a.conj() * b, w),
                    Form::Global => increment_of(b * a.conj(), w),
                };
                axis * angle
            })
            .collect();
        if let Some(i) = omegas.iter().position(|w| !w.is_finite()) {
            return Err(Error::NonFinite { arg: "rotations", index: i });
        }
        Ok((u, CumulativeCurve::from_increments_unchecked(self.basis.clone(), &omegas, controls, self.curve)))
    }

    /// The start's unknown controls from interpolation's curve (and the periodic wrap sign):
    /// its own controls where the spaces coincide, else the curve at the Greville abscissae of
    /// this basis.
    fn start_controls(&mut self, interp: &BSpline) -> Vec<Quat> {
        let same = interp.basis().knots() == self.basis.knots();
        let u: Vec<Quat> = if same {
            let c = interp.control_rotations();
            if self.periodic {
                self.wrap_sign = if c[self.nu].dot(c[0]) < 0.0 { -1.0 } else { 1.0 };
            }
            c[..self.nu].to_vec()
        } else {
            let u = self.greville_samples(interp);
            if self.periodic {
                self.wrap_sign = if u[0].dot(u[self.nu - 1]) < 0.0 { -1.0 } else { 1.0 };
            }
            u
        };
        u
    }

    /// The curve `c` (same domain) at the Greville abscissae of this basis, one per unknown.
    fn greville_samples<B: CumulativeBasis>(&self, c: &CumulativeCurve<B>) -> Vec<Quat> {
        let (kn, k) = (self.basis.knots(), self.basis.order());
        let (t0, t1) = self.basis.domain();
        (0..self.nu)
            .map(|i| {
                let g = kn[i + 1..i + k].iter().sum::<f64>() / (k - 1) as f64;
                let g = if self.periodic { t0 + (g - t0).rem_euclid(t1 - t0) } else { g };
                // (the curve's own quaternion: its sign is continuous along the curve, so the
                // increments between samples stay on their branch)
                c.eval_in_domain(g.clamp(t0, t1), &mut 0)
            })
            .collect()
    }

    /// The largest keyframe error (rad) and clamped-rate error (rad/s) of `c`.
    fn errors(&self, c: &BSpline) -> (f64, f64) {
        let key = (0..self.n_keys)
            .map(|j| (c.eval_in_domain(self.times[j], &mut 0).conj() * self.keys[j]).to_rotation_vector().norm())
            .fold(0.0, f64::max);
        let rate = self.rates.iter().map(|&(t, w)| (c.kinematics_in_domain(t, 1, &mut 0).omega - w).norm()).fold(0.0, f64::max);
        (key, rate)
    }

    /// Every constraint row at `c`: `f(j, first control, blocks, g)` (blocks only when `with_blocks`).
    fn rows(&self, c: &BSpline, with_blocks: bool, f: &mut dyn FnMut(usize, usize, &[Mat3], Vec3)) {
        let mut jac = Jacobian::default();
        let mut blocks = Vec::new();
        for j in 0..self.n_keys {
            let t = self.times[j];
            let q = c.jacobian_in::<0>(t, &mut 0, &mut jac);
            let g = (q.conj() * self.keys[j]).to_rotation_vector();
            if with_blocks {
                // dg = −J_l⁻¹(g) dθ, J_l⁻¹ = J_r⁻¹ᵀ
                let jl = m3::transpose(&jr_inv(g.normalized_or_zero(), 0.5 * g.norm()));
                blocks.clear();
                blocks.extend(jac.blocks.iter().map(|b| m3::scale(&m3::mul(&jl, &b[0]), -1.0)));
            }
            f(j, jac.first, &blocks, g);
        }
        for (r, &(t, w)) in self.rates.iter().enumerate() {
            c.jacobian_in::<1>(t, &mut 0, &mut jac);
            let omega = c.kinematics_in_domain(t, 1, &mut 0).omega;
            if with_blocks {
                blocks.clear();
                blocks.extend(jac.blocks.iter().map(|b| m3::scale(&b[1], self.h)));
            }
            f(self.n_keys + r, jac.first, &blocks, (omega - w) * self.h);
        }
    }
}

impl Constrained for Problem<'_> {
    type State = (Vec<Quat>, BSpline);

    fn unknowns(&self) -> usize {
        self.nu
    }

    fn constraints(&self) -> usize {
        self.n_keys + self.rates.len()
    }

    fn rank(&self) -> Vec<usize> {
        let m = self.nu;
        (0..m).map(|s| if !self.periodic { s } else if 2 * s < m { 2 * s } else { 2 * (m - 1 - s) + 1 }).collect()
    }

    fn cost(&self, st: &Self::State) -> f64 {
        energy_sum(&st.1, &self.energy, &self.nodes.nodes)
    }

    fn residuals(&self, st: &Self::State, f: &mut dyn FnMut(&[usize], &[Mat3], Vec3, f64, Option<(&[Mat3], &Mat3)>)) {
        let (mut idx, mut rate_blocks) = (Vec::new(), Vec::new());
        for_each_residual(&st.1, &self.energy, &self.nodes, |first: usize, blocks: &[Mat3], r: Vec3, w: f64, jac: &Jacobian| {
            idx.clear();
            idx.extend((first..first + blocks.len()).map(|i| self.unknown_of(i)));
            match self.energy.gyroscopic_curvature(r) {
                Some(s) => {
                    rate_blocks.clear();
                    rate_blocks.extend(jac.blocks.iter().map(|b| b[1]));
                    f(&idx, blocks, r, w, Some((&rate_blocks, &s)));
                }
                None => f(&idx, blocks, r, w, None),
            }
        });
    }

    fn constraint_rows(&self, st: &Self::State, f: &mut dyn FnMut(usize, &[usize], &[Mat3], Vec3)) {
        let mut idx = Vec::new();
        self.rows(&st.1, true, &mut |j, first, blocks, g| {
            idx.clear();
            idx.extend((first..first + blocks.len()).map(|i| self.unknown_of(i)));
            f(j, &idx, blocks, g);
        });
    }

    fn constraint_values(&self, st: &Self::State) -> Vec<Vec3> {
        let mut out = Vec::with_capacity(self.constraints());
        self.rows(&st.1, false, &mut |_, _, _, g| out.push(g));
        out
    }

    /// Within `merge_angle` ([`MERGE_ANGLE`]) of an earlier start's optimum in every control:
    /// `|a·b| ≥ cos(θ/2)` for the unit quaternions (either sign); never for a zero angle.
    fn near_known_optimum(&self, st: &Self::State) -> bool {
        if self.merge_angle <= 0.0 {
            return false;
        }
        let c = (0.5 * self.merge_angle).cos();
        self.optima.iter().any(|o| o.iter().zip(&st.0).all(|(a, b)| a.dot(*b).abs() >= c))
    }

    fn retract(&self, st: &Self::State, delta: &[Vec3]) -> Result<Self::State> {
        let u = st.0.iter().zip(delta).map(|(q, d)| *q * Quat::from_rotation_vector(*d)).collect();
        self.state(u, Some(&st.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Inertia;

    /// The merge rule ([`MERGE_ANGLE`]): a torque's second start (Hermite's) that stops next to
    /// the first start's optimum costs iterations, not energy: the result is the one the unmerged
    /// solve returns to the solver's own tolerance (1e−10 relative), and the merge is counted.
    #[test]
    fn merged_start_returns_the_unmerged_optimum() {
        let n = 60;
        let mut uniform = crate::test_rng::uniform(0x2545_f491_4f6c_dd1du64);
        let (mut ts, mut qs) = (Vec::new(), Vec::new());
        let (mut t, mut q) = (0.0, Quat::IDENTITY);
        for _ in 0..n {
            ts.push(t);
            qs.push(q);
            t += 0.5 + uniform();
            let axis = Vec3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5).normalized_or_zero();
            q = q * Quat::from_rotation_vector(axis * (0.9 * uniform().powi(2)));
        }
        let nat = EndCondition::Natural;
        for inertia in [Inertia::diagonal(1.0, 2.0, 3.0).unwrap(), Inertia::new([[2.0, 0.3, -0.1], [0.3, 1.0, 0.2], [-0.1, 0.2, 0.5]]).unwrap()] {
            let o = MinimumEnergyOptions { energy: Energy::Torque(inertia), ..Default::default() };
            let (cm, rm) = BSpline::minimum_energy_relative(&ts, &qs, nat, nat, &o, MERGE_ANGLE).unwrap();
            let (cu, ru) = BSpline::minimum_energy_relative(&ts, &qs, nat, nat, &o, 0.0).unwrap();
            assert_eq!((rm.merged_starts, ru.merged_starts), (1, 0), "{inertia:?}");
            assert_eq!((rm.starts, rm.chosen_start), (2, 0));
            assert!(rm.iterations < ru.iterations, "{} vs {}", rm.iterations, ru.iterations);
            assert!((rm.energy - ru.energy).abs() <= 1e-10 * ru.energy, "{inertia:?}: {} vs {}", rm.energy, ru.energy);
            // the two curves are the same optimum
            let far = (0..=200).map(|i| {
                let t = ts[n - 1] * i as f64 / 200.0;
                (cm.eval(t).unwrap().conj() * cu.eval(t).unwrap()).to_rotation_vector().norm()
            }).fold(0.0, f64::max);
            assert!(far < MERGE_ANGLE, "{inertia:?}: {far}");
        }
    }
}

//! The iteration: Newton on square systems of constraint rows (interpolation) and
//! Levenberg–Marquardt on least-squares residual blocks (fitting), both on banded matrices.

use super::band::{self as m3, BlockBand, Mat3, TwistedBand};
use super::repair::{POLISH_FROM, REPAIR_BAD};
use super::rows::{RowBasis, RowSpan};
use super::start::{scaled_keys, transport};
use super::state::{clip, complete, increment_after};
use super::{Kind, Row, System, Work};
use crate::basis::{CumulativeBasis, KnotBasis};
use crate::curve::{with_cpu_features, CumulativeCurve, Curve, Extrapolate, Form};
use crate::lanes::Lanes;
use crate::error::{Error, Result};
use crate::jacobian::Jacobian;
use crate::quat::{Quat, Vec3};
use crate::threads::{collect_halves, for_halves};

/// Keyframe rows evaluated at once in a residual pass ([`Rows::residuals_part`]): four `f64`
/// fill one AVX2 register.
const RESIDUAL_LANES: usize = 4;

/// After a step from a point this far off (keyframe error, radians) repairs are likely, so the
/// Jacobian is not evaluated with the step's residuals: the repairs would move the point.
pub(crate) const REPAIR_LIKELY: f64 = 0.5;

/// The Newton solver of a square [`System`]: its rows as laid out in the matrix, and the two
/// factored matrices.
pub(crate) struct Solver<'a> {
    pub(crate) rows: Rows<'a>,
    /// the Newton matrix, factored (single precision: see [`m3::Mat3f`])
    pub(crate) band: TwistedBand<m3::Mat3f>,
    /// the commutative collocation matrix (scalar entries, three right-hand sides), factored
    pub(crate) scalar: TwistedBand<f64>,
}

impl<'a> core::ops::Deref for Solver<'a> {
    type Target = Rows<'a>;
    fn deref(&self) -> &Rows<'a> {
        &self.rows
    }
}

/// A [`System`]'s rows in matrix order with their tabulated basis: residuals and Newton rows.
pub(crate) struct Rows<'a> {
    pub(crate) sys: &'a System,
    pub(crate) rb: &'a RowBasis,
    /// row indices in matrix order (rows are assembled and factored in that order)
    pub(crate) row_order: Vec<usize>,
    /// each row's time index in the tabulated basis (its span: no search)
    pub(crate) row_span: Vec<u32>,
    /// the matrix's half bandwidth: row `r` depends only on the columns within `r ± bandwidth`
    pub(crate) bandwidth: usize,
    pub(crate) h: f64,
}

/// The profile `(lo, hi)` of the matrix row at position `p`, row `ri` of the system (tabulated at
/// `span`): `p` and the columns `column(u)` of the unknowns `u` whose basis function is not zero
/// there (at a knot the last one vanishes: its blocks are zero and not stored; `None`: dropped).
pub(crate) fn row_profile(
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


/// The Jacobian blocks of `row` (up to its derivative order, returned with the orientation).
#[inline]
pub(crate) fn jac_for(curve: &Work<'_>, row: &Row, hint: &mut usize, jac: &mut Jacobian) -> (usize, Quat) {
    let d = row.order();
    let q = match d {
        0 => curve.jacobian_in::<0>(row.t, hint, jac),
        1 => curve.jacobian_in::<1>(row.t, hint, jac),
        2 => curve.jacobian_in::<2>(row.t, hint, jac),
        _ => curve.jacobian_in::<3>(row.t, hint, jac),
    };
    (d, q)
}

/// Settings of a square solve ([`solve`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Settings {
    /// Newton iterations per run (direct, and each continuation stage) at most.
    pub(crate) max_iterations: usize,
    /// Largest keyframe error accepted (rad) and weighted rate error (see [`Solver::newton`]).
    pub(crate) tolerance: f64,
    /// Form and extrapolation given to the solution.
    pub(crate) form: Form,
    pub(crate) extrapolate: Extrapolate,
}

/// What a square solve did: whole-curve Newton iterations (continuation stages included) and the
/// largest keyframe error at the end (rad).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Convergence {
    pub(crate) iterations: usize,
    pub(crate) max_keyframe_error: f64,
}

/// Solves the square system `sys` (constraint rows only) for the keyframes `keys`: the
/// commutative start, Newton with local repair and polish, and where that stalls on an open curve
/// the continuation from nearly commutative keyframes (see [`Solver::newton`]).
pub(crate) fn solve(sys: &System, keys: &[Quat], opts: &Settings) -> Result<(CumulativeCurve<KnotBasis>, Convergence)> {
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
    let mut sv = Solver { rows: Rows { sys, rb: &rb, row_order, row_span, bandwidth, h }, band, scalar };
    // the commutative collocation matrix, factored once (the start of every Newton run uses it)
    let mut none = vec![(); sys.n_unknowns];
    sv.scalar.assemble_and_factor("B-spline interpolation (collocation matrix)", &mut none, |r, _: &mut (), out| {
        let ri = sv.rows.row_order[r];
        let row = &sys.rows[ri];
        for (i, w) in rb.weights(sv.rows.row_span[ri] as usize, row.order()) {
            out.add(sys.pos(sys.unknown_of(i)), &w);
        }
    })?;
    // The state is the local curve of the (for the global frame: inverted) keyframes, which is
    // also the stored form of the global curve of the keyframes.
    let finish = |st: Work<'_>, it: usize, key_max: f64| {
        let c = st.with_basis(sys.basis.clone(), opts.form, opts.extrapolate);
        Ok((c, Convergence { iterations: it, max_keyframe_error: key_max }))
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

impl Rows<'_> {
    /// The residual of the row at matrix position `r` (keyframe error as a rotation vector, or
    /// rate error target − value weighted by `h^d`, `h` the mean keyframe spacing); `q` the
    /// orientation there when already known.
    #[inline]
    pub(crate) fn residual(&self, curve: &Work<'_>, r: usize, q: Option<Quat>, keys: &[Quat], rs: f64) -> Vec3 {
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
    pub(crate) fn measure(&self, f: &mut [Vec3]) -> (f64, f64, f64) {
        let (a, b) = for_halves(self.sys.par, f, |from, f| self.measure_part(from, f));
        (a.0 + b.0, a.1.max(b.1).sqrt(), a.2.max(b.2).sqrt())
    }

    /// [`Rows::measure`] of the residuals `f` of the rows from position `from` on: the merit and
    /// the largest squared keyframe and rate errors.
    fn measure_part(&self, from: usize, f: &[Vec3]) -> (f64, f64, f64) {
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
    }

    /// Residuals of `curve` in matrix order into `f`, with [`Rows::measure`] (in the same pass:
    /// each half measured where it was evaluated). The keyframe rows go [`RESIDUAL_LANES`] at a
    /// time ([`Rows::residuals_part`]), compiled for the CPU's instruction set.
    pub(crate) fn residuals(&self, curve: &Work<'_>, keys: &[Quat], rs: f64, f: &mut [Vec3]) -> (f64, f64, f64) {
        let (a, b) = for_halves(self.sys.par, f, |from, out| {
            with_cpu_features(#[inline(always)] || self.residuals_part(curve, keys, rs, from, out));
            self.measure_part(from, out)
        });
        (a.0 + b.0, a.1.max(b.1).sqrt(), a.2.max(b.2).sqrt())
    }

    /// [`Rows::residual`] of the rows at positions `from ..` into `out`, bit for bit: each run of
    /// [`RESIDUAL_LANES`] keyframe rows with the same number of active factors is evaluated at
    /// once, by the engine's product `q = c_{first−1} Π exp(θ_j B̃_j a_j)` in lanes (one lane per
    /// row, [`CumulativeCurve::fold_any`], rounding as the one-lane path), then `Log(q⁻¹ r_j)` row
    /// by row; other rows one at a time.
    #[inline(always)]
    fn residuals_part(&self, curve: &Work<'_>, keys: &[Quat], rs: f64, from: usize, out: &mut [Vec3]) {
        const L: usize = RESIDUAL_LANES;
        let (sys, rb) = (self.sys, self.rb);
        let mut k = 0;
        while k < out.len() {
            if k + L <= out.len() {
                let ri: [usize; L] = core::array::from_fn(|l| self.row_order[from + k + l]);
                let sp: [RowSpan; L] = core::array::from_fn(|l| rb.spans[self.row_span[ri[l]] as usize]);
                let key: [Option<u32>; L] = core::array::from_fn(|l| match sys.rows[ri[l]].kind {
                    Kind::Key(j) => Some(j),
                    Kind::Rate(..) => None,
                });
                let count = sp[0].count;
                if key.iter().all(Option::is_some) && sp.iter().all(|s| s.count == count) {
                    let first = sp.map(|s| s.first as usize);
                    // B̃ of factor j (the layout of `RowBasis::value`); no rates at order 0
                    let row = |j: usize| {
                        let b = Lanes::<L>::from_fn(|l| rb.vals[sp[l].off as usize + j * (sp[l].order as usize + 1)]);
                        [b, Lanes::ZERO, Lanes::ZERO, Lanes::ZERO]
                    };
                    let q = curve.fold_any::<L, 0>(first, count as usize, row).0;
                    for (l, j) in key.into_iter().enumerate() {
                        out[k + l] = (q.lane(l).conj() * keys[j.unwrap_or(0) as usize]).unit_to_rotation_vector();
                    }
                    k += L;
                    continue;
                }
            }
            out[k] = self.residual(curve, from + k, None, keys, rs);
            k += 1;
        }
    }

    /// Row `r` (matrix position) of the Newton matrix at `curve`, its block for unknown `u` in
    /// column `column(u)` (none: dropped), and its residual.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn newton_row(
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
}

impl<'a> Solver<'a> {
    /// The Newton matrix at `curve`, assembled and factored, and in the same pass the residuals
    /// (the orientations come with the Jacobians), as [`Rows::residuals`]. `Err` when the matrix
    /// is singular (`f` is then incomplete).
    pub(crate) fn jacobian_and_residuals(&mut self, curve: &Work<'_>, keys: &[Quat], rs: f64, f: &mut [Vec3]) -> Result<(f64, f64, f64)> {
        let rows = &self.rows;
        let fill = |r, jac: &mut Jacobian, out: &mut m3::BandRow<'_, m3::Mat3f>| {
            rows.newton_row(curve, keys, rs, r, jac, out, |u| Some(rows.sys.pos(u)))
        };
        self.band.assemble_and_factor("B-spline interpolation (Newton step)", f, fill)?;
        Ok(self.measure(f))
    }
    /// [`Solver::jacobian_and_residuals`] at a trial point, or only its residuals when the matrix is
    /// singular there; with whether the factorisation is that point's Jacobian.
    fn fused(&mut self, cn: &Work<'_>, keys: &[Quat], rs: f64, f: &mut [Vec3]) -> ((f64, f64, f64), bool) {
        match self.jacobian_and_residuals(cn, keys, rs, f) {
            Ok(m) => (m, true),
            Err(_) => (self.residuals(cn, keys, rs, f), false),
        }
    }

    /// Newton on the controls (increments follow on their continuous branch) with backtracking.
    /// `Ok(Ok((state, iterations, key error)))` on convergence, `Ok(Err((iterations, key error)))`
    /// when stuck or out of iterations.
    ///
    /// The Jacobian is refreshed while the keyframe error is above 1e-6 (near the solution the
    /// factorisation is reused: chord steps). Where the next point is expected to want a fresh one
    /// (the error now ≥ 3e-3, but at most [`REPAIR_LIKELY`]), the full step's residuals are
    /// evaluated together with its Jacobian, in one pass. From the second iteration on, when at
    /// most a [`REPAIR_MOST`](super::repair::REPAIR_MOST)th of the rows are off by more than
    /// [`REPAIR_BAD`], those regions are first solved locally ([`Solver::repair`]); when some of
    /// them stall twice and `give_up_when_stuck` (the direct attempt on an open curve), this gives
    /// up for the continuation. After a step that leaves every row within [`POLISH_FROM`], the few rows still
    /// above `tol` are corrected locally ([`Solver::polish`]).
    #[allow(clippy::type_complexity)]
    pub(crate) fn newton<'c>(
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
                step_into(sys, &curve, delta, lambda, &mut cn);
                // the full step with its Jacobian (overwriting the factorisation, no longer needed)
                let fused = want_jacobian && lambda == 1.0;
                let (mn, kn, rn) = if fused {
                    // (`fresh`, `factored`: the factorisation is now the Jacobian at `cn`, or none)
                    let (m, ok) = self.fused(&cn, keys, rs, &mut fnew);
                    (fresh, factored) = (ok, ok);
                    m
                } else {
                    fresh = false;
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

/// The banded normal equations `H δ = g` of a least-squares problem's residual blocks
/// (`H = Σ w AᵀA`, `g = Σ w Aᵀ e` for a block with residual `e` and linear model `e − A δ`),
/// optionally with a **border**: one dense 3-vector unknown `β` after the banded ones (a constant
/// gyro bias), coupled to every banded unknown, `[[H, B], [Bᵀ, D]] [δ; δβ] = [g; g_β]`.
/// It also sums `Σ w |e|²`, the blocks' weighted squares at the point of assembly.
pub(crate) struct NormalEquations {
    pub(super) h: BlockBand,
    pub(super) g: Vec<Vec3>,
    pub(super) border: Option<Border>,
    /// `Σ w |e|²` of the blocks added
    pub(super) e2: f64,
}

/// The border of [`NormalEquations`]: `B` (one 3×3 block per banded unknown), `D`, `g_β`.
#[derive(Clone)]
pub(super) struct Border {
    pub(super) b: Vec<Mat3>,
    pub(super) d: Mat3,
    pub(super) g: Vec3,
}

impl NormalEquations {
    /// Zero normal equations for `n` banded unknowns of half bandwidth `bw` (with a border when
    /// `border`).
    pub(crate) fn new(n: usize, bw: usize, border: bool) -> Self {
        let rows: Vec<(usize, usize)> = (0..n).map(|r| (r.saturating_sub(bw), (r + bw).min(n - 1))).collect();
        let border = border.then(|| Border { b: vec![m3::ZERO; n], d: m3::ZERO, g: Vec3::ZERO });
        NormalEquations { h: BlockBand::new(&rows), g: vec![Vec3::ZERO; n], border, e2: 0.0 }
    }

    /// `Σ w |e|²` of the blocks added since the last [`NormalEquations::clear`].
    pub(crate) fn weighted_squares(&self) -> f64 {
        self.e2
    }

    /// Adds `other` (of the same profile, without a border) to these normal equations.
    pub(crate) fn absorb(&mut self, other: &NormalEquations) {
        self.h.add_all(&other.h);
        self.g.iter_mut().zip(&other.g).for_each(|(a, b)| *a += *b);
        self.e2 += other.e2;
    }

    /// Sets everything to zero (keeps the profile).
    pub(crate) fn clear(&mut self) {
        self.h.clear();
        self.g.iter_mut().for_each(|g| *g = Vec3::ZERO);
        if let Some(bd) = self.border.as_mut() {
            bd.b.iter_mut().for_each(|b| *b = m3::ZERO);
            (bd.d, bd.g) = (m3::ZERO, Vec3::ZERO);
        }
        self.e2 = 0.0;
    }

    /// Adds the residual block `e` with weight `w` whose model `e − Σ_p a_p δ_{first+p}` involves
    /// the unknowns `first, first + 1, …` (within the bandwidth of each other).
    pub(crate) fn add(&mut self, first: usize, a: &[Mat3], e: Vec3, w: f64) {
        self.e2 += w * e.norm_squared();
        for (p, ap) in a.iter().enumerate() {
            self.g[first + p] += m3::mat_t_vec(ap, e) * w;
            for (q, aq) in a.iter().enumerate().skip(p) {
                let blk = m3::scale(&m3::mul_tn(ap, aq), w);
                self.h.add(first + p, first + q, &blk);
                if q != p {
                    self.h.add(first + q, first + p, &m3::transpose(&blk));
                }
            }
        }
    }

    /// [`NormalEquations::add`] for a block whose model `e − Σ_p a_p δ_{first+p} − a_β δβ` also
    /// involves the border unknown (ignored, as `a_β = 0`, when the problem has no border).
    pub(crate) fn add_bordered(&mut self, first: usize, a: &[Mat3], a_beta: &Mat3, e: Vec3, w: f64) {
        self.add(first, a, e, w);
        if let Some(bd) = self.border.as_mut() {
            bd.g += m3::mat_t_vec(a_beta, e) * w;
            bd.d = m3::add(&bd.d, &m3::scale(&m3::mul_tn(a_beta, a_beta), w));
            for (p, ap) in a.iter().enumerate() {
                bd.b[first + p] = m3::add(&bd.b[first + p], &m3::scale(&m3::mul_tn(ap, a_beta), w));
            }
        }
    }
}

/// Solves the bordered system `[[H, B], [Bᵀ, D]] [δ; δβ] = [g; g_β]` with `H` factored (`hf`) by
/// the Schur complement: `y = H⁻¹g`, `X = H⁻¹B` (three more band solves), `(D − BᵀX) δβ =
/// g_β − Bᵀy`, `δ = y − X δβ` — O(n). Returns `δ` with `δβ` appended, or `None` when the
/// complement is singular.
pub(super) fn solve_bordered(hf: &BlockBand, g: &[Vec3], bd: &Border) -> Option<Vec<Vec3>> {
    let (x, s_inv) = bordered_parts(hf, bd)?;
    let mut y = g.to_vec();
    hf.solve(&mut y);
    let mut rhs = bd.g;
    for (i, bi) in bd.b.iter().enumerate() {
        rhs -= m3::mat_t_vec(bi, y[i]);
    }
    let db = m3::mat_vec(&s_inv, rhs);
    for (i, yi) in y.iter_mut().enumerate() {
        *yi -= x[0][i] * db.x + x[1][i] * db.y + x[2][i] * db.z;
    }
    y.push(db);
    Some(y)
}

/// The parts of the bordered system's inverse that [`solve_bordered`] and the hat matrix's trace
/// ([`super::gcv`]) use: `X = H⁻¹B` (its three columns, `H` factored in `hf`) and the inverse of
/// the Schur complement `S = D − BᵀX`; `None` when `S` is singular.
pub(super) fn bordered_parts(hf: &BlockBand, bd: &Border) -> Option<([Vec<Vec3>; 3], Mat3)> {
    let mut x: [Vec<Vec3>; 3] = core::array::from_fn(|j| bd.b.iter().map(|m| Vec3::new(m[0][j], m[1][j], m[2][j])).collect());
    for xj in x.iter_mut() {
        hf.solve(xj);
    }
    let mut s = bd.d;
    for (i, bi) in bd.b.iter().enumerate() {
        let xi = m3::transpose(&[[x[0][i].x, x[0][i].y, x[0][i].z], [x[1][i].x, x[1][i].y, x[1][i].z], [x[2][i].x, x[2][i].y, x[2][i].z]]);
        s = m3::sub(&s, &m3::mul_tn(bi, &xi));
    }
    Some((x, m3::inverse(&s)?))
}

/// A least-squares problem of residual blocks on banded unknowns (see the [module docs](super)).
pub(crate) trait LeastSquares {
    /// The point being improved (a curve and what it is made of).
    type State;
    /// Number of banded unknown 3-vectors.
    fn unknowns(&self) -> usize;
    /// Whether one dense 3-vector unknown follows the banded ones (see [`NormalEquations`]);
    /// its step is then the last element of the `delta` handed to [`LeastSquares::retract`].
    fn has_border(&self) -> bool {
        false
    }
    /// Half bandwidth of the normal matrix (blocks `(r, c)` with `|r − c|` above it are zero).
    fn bandwidth(&self) -> usize;
    /// The cost `E` and two parts the problem reports (orientation, rate).
    fn cost(&self, st: &Self::State) -> (f64, f64, f64);
    /// Adds every residual block at `st` to `ne` (zeroed).
    fn normal_equations(&self, st: &Self::State, ne: &mut NormalEquations);
    /// The state moved by `δ`: `c_s Exp(δ_s)` (and the border unknown by `δ[n]`).
    fn retract(&self, st: &Self::State, delta: &[Vec3]) -> Result<Self::State>;
}

/// What [`least_squares`] did: iterations (accepted or rejected steps), whether the relative cost
/// decrease fell below the tolerance, and the final cost with its parts.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LeastSquaresReport {
    pub(crate) iterations: usize,
    pub(crate) converged: bool,
    pub(crate) cost: (f64, f64, f64),
}

/// Levenberg–Marquardt: `(H + μ diag(H) + 10⁻¹² μ I) δ = g` on the banded normal equations
/// (bordered ones by [`solve_bordered`], the border damped alike),
/// the step accepted when the cost does not grow (`μ ← max(μ/3, 10⁻¹⁵)`, the normal equations
/// rebuilt), otherwise `μ ← 4μ`; `μ` starts at `10⁻⁶` × the mean diagonal of `H`. Stops when an
/// accepted step lowers the cost by less than `tolerance` (relative), when no step lowers it
/// (`μ > 10²⁰`: a minimum up to round-off) or after `max_iterations` steps.
/// An accepted least-squares step no larger than this (rad per control, and the unknowns' own
/// units for bordered ones) ends the iteration as converged.
const STEP_AT_ROUND_OFF: f64 = 1e-14;

pub(crate) fn least_squares<P: LeastSquares>(
    p: &P,
    mut st: P::State,
    max_iterations: usize,
    tolerance: f64,
) -> Result<(P::State, LeastSquaresReport)> {
    let (n, bw) = (p.unknowns(), p.bandwidth());
    let mut cost = p.cost(&st);
    let mut ne = NormalEquations::new(n, bw, p.has_border());
    let mut mu = 0.0;
    let (mut iterations, mut converged, mut need_normal) = (0, false, true);
    let mut diag: Vec<Mat3> = vec![m3::ZERO; n];
    while iterations < max_iterations {
        if need_normal {
            ne.clear();
            p.normal_equations(&st, &mut ne);
            for (r, d) in diag.iter_mut().enumerate() {
                *d = *ne.h.diag_block(r);
            }
            if mu == 0.0 {
                let tr: f64 = diag.iter().map(|d| d[0][0] + d[1][1] + d[2][2]).sum::<f64>() / (3 * n) as f64;
                mu = 1e-6 * tr.max(1e-300);
            }
            need_normal = false;
        }
        iterations += 1;
        // (H + μ diag(H) + μ·ε I) δ = g, on a copy of H
        let mut hm = ne.h.clone();
        let floor = 1e-12 * mu.max(1e-300);
        for (r, d) in diag.iter().enumerate() {
            let damp = [[mu * d[0][0] + floor, 0.0, 0.0], [0.0, mu * d[1][1] + floor, 0.0], [0.0, 0.0, mu * d[2][2] + floor]];
            hm.add(r, r, &damp);
        }
        let step = if hm.factor("B-spline fit (normal equations)").is_err() {
            None
        } else if let Some(bd) = &ne.border {
            let mut bd = bd.clone();
            let dd = bd.d;
            for j in 0..3 {
                bd.d[j][j] += mu * dd[j][j] + floor;
            }
            solve_bordered(&hm, &ne.g, &bd)
        } else {
            let mut delta = ne.g.clone();
            hm.solve(&mut delta);
            Some(delta)
        };
        if let Some(delta) = step {
            let next = p.retract(&st, &delta)?;
            let c = p.cost(&next);
            if c.0.is_finite() && c.0 <= cost.0 {
                let rel = (cost.0 - c.0) / cost.0.max(1e-300);
                // A step that moves no unknown by more than round-off: converged, even when the cost
                // still falls by large factors (exact data, whose cost tends to 0).
                let round_off = delta.iter().all(|d| d.norm() <= STEP_AT_ROUND_OFF);
                (st, cost) = (next, c);
                mu = (mu / 3.0).max(1e-15);
                need_normal = true;
                if rel < tolerance || cost.0 == 0.0 || round_off {
                    converged = true;
                    break;
                }
                continue;
            }
        }
        mu *= 4.0;
        if mu > 1e20 {
            converged = true; // no direction lowers the cost: at a minimum up to round-off
            break;
        }
    }
    Ok((st, LeastSquaresReport { iterations, converged, cost }))
}

/// The trial point `cn` of a Newton step: the unknown controls `c_s Exp(λ δ_{pos(s)})` of
/// `curve`, their repeats, and every increment continued from `curve`'s ([`increment_after`]).
fn step_into(sys: &System, curve: &Work<'_>, delta: &[Vec3], lambda: f64, cn: &mut Work<'_>) {
    let nu = sys.n_unknowns;
    let old = curve.raw_parts().0;
    for_halves(sys.par, &mut cn.raw_parts_mut().0[..nu], |from, new| {
        for (k, q) in new.iter_mut().enumerate() {
            let s = from + k;
            *q = old[s] * Quat::from_rotation_vector(delta[sys.pos(s)] * lambda);
        }
    });
    let (old, axes, angles) = curve.raw_parts();
    complete(sys, cn, |s, a, b, _| increment_after(a, b, (old[s - 1], old[s]), axes[s], angles[s]));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The residual pass ([`Rows::residuals`], keyframe rows in lanes) gives every row's
    /// [`Rows::residual`] bit for bit: cubic and quintic curves (keyframes at knots and mid-span),
    /// lane groups broken by the end-condition rows, and a row count not a multiple of the lanes.
    #[test]
    fn residual_pass_in_lanes_is_the_row_by_row_residual() {
        use crate::interpolate::{open_system, EndCondition};
        use super::super::state::{complete, increment_near};
        let mut rnd = crate::test_rng::centered(0x2545_f491_4f6c_dd1du64);
        for (order, n) in [(4, 23usize), (4, 40), (5, 31), (6, 26)] {
            let mut t = 0.0;
            let times: Vec<f64> = (0..n).map(|_| { t += 0.6 + 0.5 * rnd(); t }).collect();
            let mut q = Quat::IDENTITY;
            let keys: Vec<Quat> = (0..n).map(|_| { q = q * Quat::from_rotation_vector(Vec3::new(rnd(), rnd(), rnd()) * 2.0); q }).collect();
            let end = EndCondition::Clamped(Vec3::new(0.3, -0.2, 0.1));
            let sys = open_system(&times, order, EndCondition::Natural, end).unwrap();
            let rb = RowBasis::new(&sys.basis, &sys.rows, false);
            let mut hint = 0;
            let row_span: Vec<u32> = sys.rows.iter().map(|r| { hint = rb.locate(r.t, hint); hint as u32 }).collect();
            let mut row_order: Vec<usize> = (0..sys.rows.len()).collect();
            row_order.sort_by_key(|&i| sys.pos(sys.rows[i].diag()));
            let rows = Rows { sys: &sys, rb: &rb, row_order, row_span, bandwidth: order, h: 0.7 };
            // a state off the solution: controls near the keyframes, increments from them
            let nc = sys.basis.num_controls();
            let controls: Vec<Quat> = (0..nc).map(|s| keys[s.min(n - 1)] * Quat::from_rotation_vector(Vec3::new(rnd(), rnd(), rnd()))).collect();
            let mut c = CumulativeCurve::solver_state(&rb, controls, vec![Vec3::ZERO; nc], vec![0.0; nc]);
            complete(&sys, &mut c, |_, a, b, w| increment_near(a, b, w));
            let mut f = vec![Vec3::ZERO; sys.n_unknowns];
            rows.residuals(&c, &keys, 1.0, &mut f);
            for (r, got) in f.iter().enumerate() {
                let want = rows.residual(&c, r, None, &keys, 1.0);
                let bits = |v: &Vec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
                assert_eq!(bits(got), bits(&want), "order {order}, n {n}, row {r}: {got:?} vs {want:?}");
                assert!(want.norm() > 1e-3, "order {order}, row {r}: not a test of anything");
            }
        }
    }

    /// The bordered solve leaves no residual in the whole system `[[H, B], [Bᵀ, D]] x = [g; g_β]`
    /// (products from the assembled matrix, not the Schur complement), on a random symmetric
    /// positive-definite banded `H` (bandwidth 2) with a dense border.
    #[test]
    fn bordered_solve_solves_the_whole_system() {
        let (n, bw) = (7usize, 2usize);
        let mut rnd = crate::test_rng::centered(0x9e3779b97f4a7c15u64);
        let mut ne = NormalEquations::new(n, bw, true);
        // residual blocks over 3 consecutive unknowns, some touching the border
        for first in 0..n - 2 {
            let a: Vec<Mat3> = (0..3).map(|_| core::array::from_fn(|_| core::array::from_fn(|_| rnd()))).collect();
            let ab: Mat3 = core::array::from_fn(|_| core::array::from_fn(|_| rnd()));
            let e = Vec3::new(rnd(), rnd(), rnd());
            ne.add_bordered(first, &a, &ab, e, 1.0 + rnd());
            // two blocks without the border (45 rows on 24 unknowns: a regular system)
            for _ in 0..2 {
                let a2: Vec<Mat3> = (0..3).map(|_| core::array::from_fn(|_| core::array::from_fn(|_| rnd()))).collect();
                ne.add(first, &a2, Vec3::new(rnd(), rnd(), rnd()), 1.0);
            }
        }
        let bd = ne.border.as_ref().unwrap();
        let mut hf = ne.h.clone();
        hf.factor("test").unwrap();
        let got = solve_bordered(&hf, &ne.g, bd).unwrap();
        assert_eq!(got.len(), n + 1);
        // the full system's residual at the bordered solution
        let db = got[n];
        let hx = ne.h.mul_vec(&got[..n]);
        let mut worst = 0.0f64;
        let mut rb = m3::mat_vec(&bd.d, db) - bd.g;
        for i in 0..n {
            worst = worst.max((hx[i] + m3::mat_vec(&bd.b[i], db) - ne.g[i]).norm());
            rb += m3::mat_t_vec(&bd.b[i], got[i]);
        }
        worst = worst.max(rb.norm());
        let scale = ne.g.iter().map(|v| v.norm()).fold(bd.g.norm(), f64::max);
        assert!(worst < 1e-12 * scale && db.norm() > 1e-3 * scale, "residual {worst}, bias step {db:?}");
    }
}

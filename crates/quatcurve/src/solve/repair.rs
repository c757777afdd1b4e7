//! Local repair: a few stubborn regions, and the last few rows above the tolerance, solved on
//! their own windows of rows and controls while the rest of the curve is held.

use super::band::{self as m3, TwistedBand};
use super::iterate::{row_profile, Solver};
use super::state::{clip, increment_near, psi_len};
use super::{Kind, Work};
use crate::basis::CumulativeBasis;
use crate::curve::Curve;
use crate::jacobian::Jacobian;
use crate::quat::{Quat, Vec3};

/// [`Solver::repair`]: rows with a keyframe error above this (radians) are stubborn ...
pub(crate) const REPAIR_BAD: f64 = 1e-2;
/// ... and repaired in windows this many rows wider on each side (the coupling between controls
/// decays by about 0.27 per knot for the cubic, to about 1e-7 at 12) ...
pub(crate) const REPAIR_MARGIN: usize = 12;
/// ... by at most this many local Newton iterations each ...
pub(crate) const REPAIR_ITERATIONS: usize = 100;
/// ... in windows of at most this many rows (or a sixteenth of the curve) ...
pub(crate) const REPAIR_LONGEST: usize = 4096;
/// ... when at most this fraction of the rows are stubborn (more is not a local problem).
pub(crate) const REPAIR_MOST: usize = 4;
/// After a step from a point this far off (keyframe error, radians) repairs are likely, so the
/// A repair window counts as solved when its residuals are below this (rad, or weighted rate
/// units); the whole-curve iteration takes it on from there.
pub(crate) const REPAIR_DONE: f64 = 1e-8;
/// [`Solver::polish`]: after a whole-curve step that brought every row within this (rad, or
/// weighted rate units) ...
pub(crate) const POLISH_FROM: f64 = 1e-9;
/// ... the rows still above the tolerance, when at most this many (and at most a 64th of all), are
/// corrected locally instead of by another whole-curve step.
pub(crate) const POLISH_MOST: usize = 64;


/// A run of unknowns `first, first + 1, …`, `len` of them, taken cyclically among `nu` (periodic
/// systems may wrap around the seam).
#[derive(Clone, Copy)]
pub(crate) struct Run {
    pub(crate) first: usize,
    pub(crate) len: usize,
    pub(crate) nu: usize,
}

impl Run {
    /// Unknown `k` of the run.
    #[inline]
    pub(crate) fn unknown(self, k: usize) -> usize {
        (self.first + k) % self.nu
    }

    /// The position of unknown `u` in the run, if inside.
    #[inline]
    pub(crate) fn column(self, u: usize) -> Option<usize> {
        let c = (u + self.nu - self.first) % self.nu;
        (c < self.len).then_some(c)
    }
}

/// A [`Run`] of unknowns and their rows, for [`Solver::repair`], with the window's matrix profile.
pub(crate) struct LocalWindow {
    pub(crate) run: Run,
    /// the matrix positions of the window's rows (one per unknown), in window order
    pub(crate) rows: Vec<usize>,
    /// in window positions, blocks outside the window dropped
    pub(crate) prof: Vec<(usize, usize)>,
    /// the repeated controls of the window's unknowns (periodic systems): `(control, unknown, sign)`
    pub(crate) repeats: Vec<(usize, usize, f64)>,
    /// the distinct increments that depend on the window's controls, and the repeated increments
    /// that copy them: `(increment, source)`
    pub(crate) incs: Vec<usize>,
    pub(crate) inc_repeats: Vec<(usize, usize)>,
}

/// A window's controls and the increments `ω_s` that depend on them (S³ units).
pub(crate) struct WindowState {
    pub(crate) controls: Vec<Quat>,
    pub(crate) increments: Vec<Vec3>,
}

impl LocalWindow {
    pub(crate) fn new(sv: &Solver<'_>, run: Run) -> Self {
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

    pub(crate) fn save(&self, curve: &Work<'_>) -> WindowState {
        let (controls, axes, angles) = curve.raw_parts();
        WindowState {
            controls: (0..self.run.len).map(|k| controls[self.run.unknown(k)]).collect(),
            increments: self.incs.iter().map(|&s| axes[s] * angles[s]).collect(),
        }
    }

    pub(crate) fn restore(&self, curve: &mut Work<'_>, st: &WindowState) {
        self.step_from(curve, st, &[], 0.0);
    }

    /// The window's controls `c_s Exp(λ δ_s)` from `st` (`δ` empty: `st` itself) with their
    /// repeats, and their increments on the branch nearest the saved ones.
    pub(crate) fn step_from(&self, curve: &mut Work<'_>, st: &WindowState, delta: &[Vec3], lambda: f64) {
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

impl Solver<'_> {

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
    pub(crate) fn repair(&self, curve: &mut Work<'_>, keys: &[Quat], rs: f64, f: &[Vec3]) -> Option<(bool, usize)> {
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
    pub(crate) fn unknowns_above(&self, f: &[Vec3], above: f64) -> Vec<usize> {
        (0..f.len()).filter(|&r| f[r].norm_squared() > above * above).map(|r| self.sys.unknown_at(r)).collect()
    }

    /// Runs of unknowns around the unknowns `bad`, each widened by [`REPAIR_MARGIN`] on both
    /// sides, merged where they meet (open systems: clipped to the unknowns; periodic ones:
    /// cyclic, the last may reach around to the first).
    pub(crate) fn windows(&self, mut bad: Vec<usize>) -> Vec<Run> {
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
    pub(crate) fn polish(&self, curve: &mut Work<'_>, keys: &[Quat], rs: f64, f: &mut [Vec3], tol: f64) -> bool {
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
    pub(crate) fn local_newton(&self, curve: &mut Work<'_>, keys: &[Quat], rs: f64, win: &LocalWindow, tol: f64) -> bool {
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
}

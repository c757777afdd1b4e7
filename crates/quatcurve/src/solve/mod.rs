//! The one nonlinear solver of the crate: banded Gauss–Newton / Levenberg–Marquardt on the
//! control rotations of a cumulative B-spline.
//!
//! **The unknowns** are local perturbations `c_s ← c_s Exp(δ_s)` of the control rotations, one
//! 3-vector per control; the state is the curve itself, control quaternions and increments both
//! stored (so increments may exceed 2π and signs are carried continuously, [`state`]).
//!
//! **A problem** declares rows on that curve, each a function of the orientation or a rate at one
//! time with analytic Jacobian blocks ([`crate::Jacobian`]) on the `k` controls active there, so
//! every matrix is banded:
//! - *constraint rows* (must vanish): `Log(q(t_j)⁻¹ r_j) = 0` ([`Kind::Key`]) or
//!   `h^d (ω_target − d^{d−1}Ω/dt^{d−1}(t)) = 0` ([`Kind::Rate`]), described by a [`System`]
//!   (which also maps controls to unknowns: closed curves repeat them);
//! - *residual blocks* (least squares): `√w_s e_s(c)` with `e_s` such rows or any other function
//!   of a few neighbouring controls (the energy quadrature of [`crate::energy`]), assembled by the problem into
//!   the banded normal equations through [`iterate::NormalEquations::add`]
//!   ([`iterate::LeastSquares`]).
//!
//! **The iteration** ([`iterate`]): constraints only (a square system, interpolation) — Newton
//! with a per-control trust region ([`state::CLIP`]) and backtracking, the Newton matrix in single
//! precision factored from both ends at once ([`band::TwistedBand`]), chord steps near the
//! solution; residuals only (fitting) — Levenberg–Marquardt on the normal equations
//! `(JᵀWJ + μ diag) δ = JᵀW e` ([`band::BlockBand`]), `μ` adapted by the accepted steps. **The
//! start** ([`start`]): the commutative (single-axis) solution of the same band, or the samples
//! nearest each control. **The repair** ([`repair`]): a few stubborn regions solved on their own
//! windows, and the last few rows polished locally.
//!
//! **Equality constraints with residuals** (minimum-energy curves: minimise `∫|Ω̇|²` at quadrature
//! rows, residual blocks, subject to the keyframe rows, constraints): the third entry point,
//! [`constrained::constrained_least_squares`] over a [`constrained::Constrained`] problem, beside
//! [`iterate::solve`] and [`iterate::least_squares`] (neither changed). Gauss–Newton SQP: the
//! KKT matrix `[[H, Cᵀ], [C, 0]]` of the residual blocks' `H = Σ w BᵀB` and the constraint rows
//! `C` is banded when each constraint's multiplier (3 unknowns) is placed right after the last of
//! its unknowns; its constraint rows are scaled to `H`'s size and it is factored by the band
//! module's LU without pivoting, regularised to a quasi-definite matrix (`+μI`, `−εI`, which
//! factors in any symmetric order) and refined against the exact one. The step is the same
//! retraction `c_s Exp(δ_s)`, clipped per control and backtracked on an exact-penalty merit.
//!
//! **Choosing a smoothing weight** ([`gcv`]): generalised cross-validation on a least-squares
//! problem linearised at a point (its data and energy normal equations kept apart), the hat
//! matrix's trace from the band of the inverse only ([`selected_inverse`], Takahashi's
//! recurrence on [`band::BlockBand`]'s factor), O(n) per trial weight; [`crate::fit`] runs it.
//!
//! Parallel passes (two halves, bit-for-bit the same result) go through [`crate::threads`].
//!
//! **Square systems in detail** (interpolation). In the commutative (single-axis) case the
//! conditions are the linear scalar spline interpolation problem; that solve on the unwrapped
//! rotation vectors `v_j = Σ Log(r_{i−1}⁻¹ r_i)` gives the start. Then Newton's method on the
//! residuals `Log(q(t_j)⁻¹ r_j)` (and the rate residuals) with respect to local perturbations `c_i
//! ← c_i Exp(δ_i)` of the controls, using the analytic [`crate::Jacobian`] blocks: a block-banded
//! system (cyclic ones are interleaved into a band) solved by block LU in O(n) per iteration, with
//! a backtracking line search. Control quaternion signs are carried continuously, so a control step
//! may exceed 180°. With large steps a few regions may stay far off while the rest converges; those
//! are solved on their own (Newton on a window of a few dozen rows and controls, the others held,
//! continued from the curve's own orientations to the keyframes where it stalls; on closed curves
//! windows may wrap around the seam), which costs little, and the whole-curve iteration then only
//! couples them back. Where even that fails on an open curve, a continuation from nearly
//! commutative keyframes (every step scaled by `s → 1`) takes over. At the other end, when a step
//! has brought every row within 1e-9 and only a few are still above the tolerance, those few are
//! corrected the same way, locally, instead of by one more whole-curve step (the rows around them
//! are evaluated again, so the reported error is every row's).
//!
//! How it is made fast (100,000 cubic keyframes in about 60 ms; `cargo bench --bench interp`):
//! the solver's state is its curve (no copies between representations); the basis is tabulated
//! once at the rows' times, keeping only the numbers each row needs; near the solution the
//! factorisation is reused (chord steps); the Newton matrix is stored and factored in single
//! precision — a perturbed step only, since every residual is evaluated in `f64`, so the keyframe
//! error reaches the tolerance (or ~1e-15 rad) all the same; the matrices are factored from both
//! ends at once (a "twisted" factorisation, meeting in a small corner system), so that assembly,
//! factorisation and every solve split in two halves; large systems (≥ 20,000 rows, when a second
//! core exists, [`crate::InterpolateOptions::two_threads`]) run those halves, and the residual,
//! update and start passes and the tabulation, on two threads ([`crate::threads`]), with bit-for-bit the
//! same result; after a step, each control increment is continued from its previous angle
//! (no `atan2`); and the last few rows above the tolerance are polished locally.
//!

pub(crate) mod band;
pub(crate) mod constrained;
pub(crate) mod gcv;
pub(crate) mod iterate;
pub(crate) mod repair;
pub(crate) mod rows;
pub(crate) mod selected_inverse;
pub(crate) mod start;
pub(crate) mod state;

use crate::basis::KnotBasis;
use crate::curve::CumulativeCurve;
use crate::quat::Vec3;
use rows::RowBasis;

/// What a row imposes (kept small: the solver streams through the rows on every pass).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Kind {
    /// `q(t) = r_j`
    Key(u32),
    /// derivative order `d` equals the target [`System::targets`]`[i]`: `Rate(d, i)`
    Rate(u8, u8),
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Row {
    pub(crate) t: f64,
    /// The unknown this row is the diagonal of.
    pub(crate) diag: u32,
    pub(crate) kind: Kind,
}

impl Row {
    pub(crate) fn diag(&self) -> usize {
        self.diag as usize
    }
    /// The derivative order the row constrains.
    pub(crate) fn order(&self) -> usize {
        match self.kind {
            Kind::Key(_) => 0,
            Kind::Rate(d, _) => d as usize,
        }
    }
}

pub(crate) type Work<'a> = CumulativeCurve<&'a RowBasis>;


/// A square nonlinear system: rows (conditions) and the map from the B-spline's controls to the
/// unknown control rotations (periodic curves repeat unknowns).
pub(crate) struct System {
    pub(crate) basis: KnotBasis,
    pub(crate) periodic: bool,
    pub(crate) rows: Vec<Row>,
    /// the rate rows' targets (physical, body frame)
    pub(crate) targets: Vec<Vec3>,
    pub(crate) n_unknowns: usize,
    /// periodic: the sign relating the last keyframe quaternion to the first (±1)
    pub(crate) wrap_sign: f64,
    /// whether the solver's element-wise passes run on two threads (see
    /// `threads::two_threads`; set after construction)
    pub(crate) par: bool,
}

impl System {
    /// The unknown that control `i` of the B-spline is (periodic curves repeat them: `i mod m`).
    #[inline]
    pub(crate) fn unknown_of(&self, i: usize) -> usize {
        if self.periodic { i % self.n_unknowns } else { i }
    }

    /// The sign of control `i` relative to its unknown (periodic: `wrap_sign^⌊i/m⌋`).
    #[inline]
    pub(crate) fn sign_of(&self, i: usize) -> f64 {
        if self.periodic && self.wrap_sign < 0.0 && (i / self.n_unknowns) % 2 == 1 { -1.0 } else { 1.0 }
    }

    /// Matrix position of unknown `s`: periodic systems interleave `0, m−1, 1, m−2, …` so that
    /// the cyclic band becomes a band.
    #[inline]
    pub(crate) fn pos(&self, s: usize) -> usize {
        let m = self.n_unknowns;
        if !self.periodic || 2 * s < m { if self.periodic { 2 * s } else { s } } else { 2 * (m - 1 - s) + 1 }
    }

    /// The unknown at matrix position `r` (the inverse of [`System::pos`]).
    #[inline]
    pub(crate) fn unknown_at(&self, r: usize) -> usize {
        match (self.periodic, r % 2) {
            (false, _) => r,
            (true, 0) => r / 2,
            (true, _) => self.n_unknowns - 1 - (r - 1) / 2,
        }
    }

    /// The keyframe each unknown control belongs to (the one of its diagonal row; the end
    /// keyframe for end-condition rows).
    pub(crate) fn key_of(&self, m: usize) -> Vec<usize> {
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

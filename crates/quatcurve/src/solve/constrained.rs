//! Equality-constrained Gauss–Newton (SQP) on banded KKT systems: least-squares residual blocks
//! subject to constraint rows (minimum-energy curves: the energy's quadrature residuals, the
//! keyframes and end rates).
//!
//! **The problem** ([`Constrained`]): minimise `f = ½ Σ_b w_b |r_b|²` over the local perturbations
//! `c_s ← c_s Exp(δ_s)` of the unknown controls subject to `g_j = 0` (3-vectors), each residual
//! and constraint a function of a few neighbouring unknowns with Jacobian blocks `B_b = ∂r_b/∂δ`,
//! `C_j = ∂g_j/∂δ`.
//!
//! **The step** (Gauss–Newton SQP): the KKT system of the linearised problem,
//!
//! ```text
//! [ H   Cᵀ ] [ δ ]   [ −Σ w Bᵀ r ]
//! [ C   0  ] [ ν ] = [ −g        ],     H = Σ w BᵀB,
//! ```
//!
//! with the constraint rows scaled by `s = √(mean diag H)` (so both halves have entries of one
//! size). Each multiplier `ν_j` is placed right after the last of its unknowns in the matrix
//! order, so the matrix is banded (O(n) storage and work) and eliminating `ν_j` is a proper Schur
//! complement. It is factored regularised, `H + μI` and `−εI` on the diagonal (`μ = ε = 10⁻¹²`
//! × mean diag `H`): a symmetric quasi-definite matrix, which has an LU factorisation without
//! pivoting in every symmetric order (Vanderbei 1995), so the band module's block LU applies;
//! then up to three steps of iterative refinement against the exact (unregularised) matrix
//! remove the regularisation's bias wherever the exact system is regular.
//!
//! **Acceleration**: the energy's residuals are not small at the optimum, so Gauss–Newton,
//! which leaves out `Σ r ∇²r` (and the constraints' `Σ ν ∇²g`), converges only linearly; before
//! the plain step, the Anderson mixing of it with the last five (`Anderson`) is tried and kept
//! when it passes the same Armijo test (measured on 1,000 keyframes, before the second-order
//! correction below: 52 → 28 iterations for a non-diagonal torque, 35 → 19 for the acceleration
//! with uneven spacings).
//!
//! **Globalisation**: each control's step is clipped to [`STEP_CLIP`] radians and
//! backtracked (halved, up to 30 times, from the full step) on the exact-penalty merit
//! `φ = f + ρ Σ_j |s g_j|` with `ρ = max(ρ, 2 max_j |ν_j|)`, Armijo's condition on its
//! directional derivative `Σ w rᵀBδ − ρ Σ_j |s g_j|`. Every trial point (mixed steps too) gets
//! the **second-order correction**: from `x + d`, the least change `d_c` (in the KKT metric, the
//! same factor: one more back-substitution) with `C d_c = −g(x + d)`, and `x + d + d_c` is tested —
//! the keyframe constraints curve, so a tangent step leaves them quadratically and the merit's
//! `ρ|g|` rejects it however much `f` falls (the Maratos effect). On 1,000 uneven keyframes,
//! where after feasibility the iterates cross dozens of iterations of negative curvature (the
//! Lagrangian's curvature measured along the steps ≈ −0.06 of the Gauss–Newton model's), this
//! takes a diagonal torque from 134 to 96 iterations and a non-diagonal one from 119 to 62.
//!
//! **Stops** when every constraint is within the tolerance and the step changed `f` by at most `rel_tol · f` (after a mixed step, the plain step's predicted
//! change too) (or moved no control by more than 1e−14 rad), or
//! when no step lowers the merit with the constraints within the tolerance (the round-off floor).
//! Or stops, `merged`, where the problem says that the iterate is next to an optimum it knows
//! (found from another start: [`Constrained::near_known_optimum`]).
//! **Returns** the feasible iterate of least `f` met (the start included), so the result never
//! costs more than a feasible start; an infeasible start is first made feasible by the
//! restoration mode (`restore_only`: the same KKT system without the gradient of `f`).

use super::band::{self as m3, BlockBand, Mat3};
use crate::error::Result;
use crate::quat::Vec3;

/// A constrained least-squares problem on banded unknowns (see the [module docs](self)).
pub(crate) trait Constrained {
    /// The point being improved.
    type State;
    /// Number of unknown 3-vectors.
    fn unknowns(&self) -> usize;
    /// Number of constraint 3-vectors.
    fn constraints(&self) -> usize;
    /// The order of the unknowns in the matrix: `rank[s]` (a permutation; cyclic problems
    /// interleave their ends so that the band stays narrow).
    fn rank(&self) -> Vec<usize>;
    /// `f·2 = Σ w |r|²`.
    fn cost(&self, st: &Self::State) -> f64;
    /// Calls `f(unknowns, blocks ∂r/∂δ, r, w, curvature)` for every residual block at `st` (an
    /// unknown may appear twice in one block's list: the blocks add); `curvature = (G, S)` adds
    /// `w GᵀSG` to the Hessian (a known part of `Σ r ∇²r`, [`Energy::gyroscopic_curvature`](crate::energy::Energy)).
    fn residuals(&self, st: &Self::State, f: &mut dyn FnMut(&[usize], &[Mat3], Vec3, f64, Option<(&[Mat3], &Mat3)>));
    /// Calls `f(j, unknowns, blocks ∂g_j/∂δ, g_j)` for every constraint at `st`.
    fn constraint_rows(&self, st: &Self::State, f: &mut dyn FnMut(usize, &[usize], &[Mat3], Vec3));
    /// The constraints' values at `st` (in order).
    fn constraint_values(&self, st: &Self::State) -> Vec<Vec3>;
    /// The state moved by `δ` (indexed by unknown): `c_s Exp(δ_s)`.
    fn retract(&self, st: &Self::State, delta: &[Vec3]) -> Result<Self::State>;
    /// Whether `st` is already next to an optimum found before (from another start), so that
    /// the solve can stop there ([`ConstrainedReport::merged`]); never, by default.
    fn near_known_optimum(&self, _st: &Self::State) -> bool {
        false
    }
}

/// Settings of [`constrained_least_squares`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct ConstrainedSettings {
    pub(crate) max_iterations: usize,
    /// Largest constraint value accepted (the problem's units).
    pub(crate) constraint_tol: f64,
    /// Relative change of the cost below which a feasible point is a minimum.
    pub(crate) rel_tol: f64,
    /// Feasibility restoration only: the step solves the same KKT system without the cost's
    /// gradient (the least `δᵀHδ` change meeting the linearised constraints), the merit is
    /// `Σ_j s|g_j|`, and it stops as soon as every constraint is within the tolerance.
    pub(crate) restore_only: bool,
}

/// What [`constrained_least_squares`] did.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ConstrainedReport {
    /// SQP iterations (each one KKT factorisation).
    pub(crate) iterations: usize,
    pub(crate) converged: bool,
    /// `Σ w |r|²` at the end.
    pub(crate) cost: f64,
    /// Largest constraint value `max_j |g_j|` at the end.
    pub(crate) constraint_max: f64,
    /// Stopped next to an optimum found before ([`Constrained::near_known_optimum`]), not
    /// converged: the run adds nothing to that optimum.
    pub(crate) merged: bool,
}

/// Per-control trust region of an SQP step (radians): no control turns by more than this in one
/// step. Wider than the unconstrained solvers' [`CLIP`](super::state::CLIP): a step shortened
/// control by control no longer solves the linearised constraints, and where the optimum lies
/// far from the start (uneven keyframe spacings) a tight clip turns every step into a partial one.
pub(crate) const STEP_CLIP: f64 = 2.0;

/// Each control's step shortened to at most [`STEP_CLIP`]; whether any was.
fn clip(delta: &mut [Vec3]) -> bool {
    let mut clipped = false;
    for d in delta.iter_mut() {
        let n = d.norm();
        if n > STEP_CLIP {
            *d = *d * (STEP_CLIP / n);
            clipped = true;
        }
    }
    clipped
}

/// Anderson acceleration (type II, memory [`ANDERSON_MEMORY`]) of the SQP as a fixed-point
/// iteration `x ← x + F(x)`, `F(x)` the full Gauss–Newton step: from the last differences
/// `ΔF_i = F_{i+1} − F_i` and steps taken `ΔX_i`, the step `F_k − Σ γ_i (ΔX_i + ΔF_i)` with
/// `γ = argmin |F_k − Σ γ_i ΔF_i|` (Walker & Ni 2011). A linear iteration `F = −M⁻¹∇L` with the
/// Gauss–Newton `M` converges at the rate of `I − M⁻¹∇²L`'s largest eigenvalue, which the missing
/// `Σ r ∇²r + Σ ν ∇²g` keep near 1 where the residuals are large; the mixing is a Krylov
/// (GMRES-like) acceleration of it that needs no second derivatives and no more than one merit
/// evaluation per step. The vectors are taken as they are in each iterate's own perturbation
/// coordinates (their transport to the current iterate is a second-order change, small once
/// the steps are).
#[derive(Default)]
struct Anderson {
    /// The previous full step `F_{k−1}` and the step taken from that iterate.
    prev: Option<(Vec<Vec3>, Vec<Vec3>)>,
    /// `(ΔF_i, ΔX_i)`, oldest first.
    hist: Vec<(Vec<Vec3>, Vec<Vec3>)>,
}

/// Past steps the mixing of [`Anderson`] uses.
const ANDERSON_MEMORY: usize = 5;

/// The plain iteration's contraction `|F_k| / |F_{k−1}|` below which no mixed step is tried:
/// where Gauss–Newton already converges fast (small residual curvature), the mixed step, which
/// meets the linearised constraints only to first order, would cost a step more.
const ANDERSON_FAST: f64 = 0.25;

fn dot(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a.dot(*b)).sum()
}

impl Anderson {
    fn reset(&mut self) {
        self.prev = None;
        self.hist.clear();
    }

    /// Records `f`, the full step at the current iterate, and returns the mixed step (`None`
    /// without history or when the least-squares problem is singular).
    fn step(&mut self, f: &[Vec3]) -> Option<Vec<Vec3>> {
        let mut fast = false;
        if let Some((fp, xp)) = self.prev.take() {
            fast = dot(f, f) < ANDERSON_FAST * ANDERSON_FAST * dot(&fp, &fp);
            let df: Vec<Vec3> = f.iter().zip(&fp).map(|(a, b)| *a - *b).collect();
            if self.hist.len() == ANDERSON_MEMORY {
                self.hist.remove(0);
            }
            self.hist.push((df, xp));
        }
        self.prev = Some((f.to_vec(), Vec::new()));
        let m = self.hist.len();
        if m == 0 || fast {
            return None;
        }
        // normal equations of min |f − ΔF γ| (m ≤ 5), lightly regularised
        let mut a = vec![0.0; m * m];
        let mut b = vec![0.0; m];
        for i in 0..m {
            b[i] = dot(&self.hist[i].0, f);
            for j in 0..=i {
                let v = dot(&self.hist[i].0, &self.hist[j].0);
                a[i * m + j] = v;
                a[j * m + i] = v;
            }
        }
        let tr: f64 = (0..m).map(|i| a[i * m + i]).sum();
        if !(tr > 0.0 && tr.is_finite()) {
            return None;
        }
        for i in 0..m {
            a[i * m + i] += 1e-12 * tr;
        }
        let g = cholesky_solve(&mut a, &mut b, m)?;
        let mut out = f.to_vec();
        for (gi, (df, dx)) in g.iter().zip(&self.hist) {
            for (o, (a, b)) in out.iter_mut().zip(df.iter().zip(dx)) {
                *o -= (*a + *b) * *gi;
            }
        }
        out.iter().all(|v| v.is_finite()).then_some(out)
    }

    /// After a rejected mixed step: the history restarts from its newest pair (so that it grows
    /// again rather than retrying one that failed).
    fn rejected(&mut self) {
        let keep = self.hist.len().saturating_sub(1);
        self.hist.drain(..keep);
    }

    /// The step taken from the current iterate (after [`Anderson::step`]).
    fn taken(&mut self, step: &[Vec3]) {
        if let Some((_, x)) = self.prev.as_mut() {
            *x = step.to_vec();
        }
    }
}

/// Solves the symmetric positive-definite `a x = b` (`m × m`, row-major) in place; `None` if a
/// pivot is not positive.
fn cholesky_solve(a: &mut [f64], b: &mut [f64], m: usize) -> Option<Vec<f64>> {
    for j in 0..m {
        let mut d = a[j * m + j];
        for k in 0..j {
            d -= a[j * m + k] * a[j * m + k];
        }
        if !(d > 0.0) {
            return None;
        }
        let d = d.sqrt();
        a[j * m + j] = d;
        for i in j + 1..m {
            let mut v = a[i * m + j];
            for k in 0..j {
                v -= a[i * m + k] * a[j * m + k];
            }
            a[i * m + j] = v / d;
        }
    }
    for i in 0..m {
        let mut v = b[i];
        for k in 0..i {
            v -= a[i * m + k] * b[k];
        }
        b[i] = v / a[i * m + i];
    }
    for i in (0..m).rev() {
        let mut v = b[i];
        for k in i + 1..m {
            v -= a[k * m + i] * b[k];
        }
        b[i] = v / a[i * m + i];
    }
    Some(b.to_vec())
}

/// The matrix layout: each unknown's and each multiplier's position, and the profile.
struct Layout {
    pos_x: Vec<usize>,
    pos_c: Vec<usize>,
    rows: Vec<(usize, usize)>,
}

fn layout<P: Constrained>(p: &P, st: &P::State) -> Layout {
    let (n, nc) = (p.unknowns(), p.constraints());
    let rank = p.rank();
    // every multiplier after the highest-ranked of its unknowns
    let mut after = vec![0usize; nc];
    let mut links: Vec<(usize, Vec<usize>)> = Vec::with_capacity(nc);
    p.constraint_rows(st, &mut |j, idx, _, _| {
        after[j] = idx.iter().map(|&u| rank[u]).max().unwrap_or(0);
        links.push((j, idx.to_vec()));
    });
    // sort keys: (rank of the unknown, 0 for the unknown itself, 1 + j for its multipliers)
    let mut keys: Vec<(usize, usize, bool, usize)> = (0..n).map(|s| (rank[s], 0, false, s)).collect();
    keys.extend((0..nc).map(|j| (after[j], 1 + j, true, j)));
    keys.sort_unstable();
    let (mut pos_x, mut pos_c) = (vec![0; n], vec![0; nc]);
    for (p_, &(_, _, is_c, i)) in keys.iter().enumerate() {
        if is_c { pos_c[i] = p_ } else { pos_x[i] = p_ }
    }
    let total = n + nc;
    let mut rows: Vec<(usize, usize)> = (0..total).map(|r| (r, r)).collect();
    let mut link = |a: usize, b: usize| {
        rows[a] = (rows[a].0.min(b), rows[a].1.max(b));
        rows[b] = (rows[b].0.min(a), rows[b].1.max(a));
    };
    p.residuals(st, &mut |idx, _, _, _, _| {
        for &a in idx {
            for &b in idx {
                link(pos_x[a], pos_x[b]);
            }
        }
    });
    for (j, idx) in &links {
        for &a in idx {
            link(pos_c[*j], pos_x[a]);
        }
    }
    Layout { pos_x, pos_c, rows }
}

/// The Gauss–Newton (and curvature) blocks of consecutive residuals on the same unknowns:
/// `local[x·m + y]`, `y ≥ x`, for the unknowns `idx` (`m` of them).
#[derive(Default)]
struct SpanSum {
    idx: Vec<usize>,
    local: Vec<Mat3>,
}

impl SpanSum {
    /// Flushes the sum when `idx` differs from the unknowns being summed, then sums on `idx`.
    fn start(&mut self, idx: &[usize], a: &mut BlockBand, pos: &[usize]) {
        if self.idx.as_slice() != idx {
            self.flush(a, pos);
            self.idx.extend_from_slice(idx);
            self.local.resize(idx.len() * idx.len(), m3::ZERO);
        }
    }

    /// Adds the sum (and the transposes of its off-diagonal blocks) into `a`; empties it.
    fn flush(&mut self, a: &mut BlockBand, pos: &[usize]) {
        let m = self.idx.len();
        for x in 0..m {
            for y in x..m {
                let blk = &self.local[x * m + y];
                a.add(pos[self.idx[x]], pos[self.idx[y]], blk);
                if y > x {
                    a.add(pos[self.idx[y]], pos[self.idx[x]], &m3::transpose(blk));
                }
            }
        }
        self.idx.clear();
        self.local.clear();
    }
}

/// The merit `wf·f + ρ Σ_j s|g_j|` (`wf = ½`, or 0 when restoring feasibility), the cost and
/// the largest `|g_j|`.
fn merit<P: Constrained>(p: &P, st: &P::State, s: f64, rho: f64, wf: f64) -> (f64, f64, f64) {
    let cost = p.cost(st);
    let g = p.constraint_values(st);
    let l1: f64 = g.iter().map(|v| v.norm()).sum();
    let gmax = g.iter().map(|v| v.norm()).fold(0.0, f64::max);
    (wf * cost + rho * s * l1, cost, gmax)
}

/// Gauss–Newton SQP from `st` (see the [module docs](self)). Returns the feasible iterate
/// (every constraint within the tolerance) of least cost met on the way — the start included
/// when it is feasible — wherever one was met, else the last iterate: the merit's descent bounds
/// `f + 2ρ Σ s|g|`, not `f`, and `ρ` grows, so a later iterate can cost a little more.
pub(crate) fn constrained_least_squares<P: Constrained>(
    p: &P,
    mut st: P::State,
    settings: &ConstrainedSettings,
) -> Result<(P::State, ConstrainedReport)>
where
    P::State: Clone,
{
    let restore = settings.restore_only;
    let wf = if restore { 0.0 } else { 0.5 };
    let (n, nc) = (p.unknowns(), p.constraints());
    let lay = layout(p, &st);
    let total = n + nc;
    let template: BlockBand = BlockBand::new(&lay.rows);
    let (mut scale, mut reg) = (0.0f64, 0.0f64);
    let mut rho = 0.0f64;
    let mut report = ConstrainedReport { iterations: 0, converged: false, cost: p.cost(&st), constraint_max: f64::INFINITY, merged: false };
    let g0 = p.constraint_values(&st).iter().map(|v| v.norm()).fold(0.0, f64::max);
    // the feasible iterate of least cost so far: (state, cost, largest |g|)
    let mut best: Option<(P::State, f64, f64)> =
        if g0 <= settings.constraint_tol && report.cost.is_finite() { Some((st.clone(), report.cost, g0)) } else { None };
    if restore && best.is_some() {
        report.constraint_max = g0;
        report.converged = true;
        return Ok((st, report));
    }
    // with the problem's known curvature terms, until a step with them fails (then Gauss–Newton)
    let mut second_order = !restore;
    let mut anderson = Anderson::default();
    let use_anderson = !restore;
    while report.iterations < settings.max_iterations {
        report.iterations += 1;
        // assemble H and g, the unscaled constraint blocks, then scale
        let mut a = template.clone();
        let mut b = vec![Vec3::ZERO; total];
        // consecutive residual blocks on the same unknowns (the nodes of one span) add into one
        // local matrix (its upper block triangle: the matrix is symmetric), flushed to the band
        // when the unknowns change
        let mut acc = SpanSum::default();
        p.residuals(&st, &mut |idx, blocks, r, w, curvature| {
            acc.start(idx, &mut a, &lay.pos_x);
            let m = idx.len();
            for (x, (ia, ba)) in idx.iter().zip(blocks).enumerate() {
                let wa = m3::scale(ba, w);
                if !restore {
                    b[lay.pos_x[*ia]] -= m3::mat_t_vec(&wa, r);
                }
                for (y, bb) in blocks.iter().enumerate().skip(x) {
                    acc.local[x * m + y] = m3::add(&acc.local[x * m + y], &m3::mul_tn(&wa, bb));
                }
            }
            if let (true, Some((g, s))) = (second_order, curvature) {
                for (x, ga) in g.iter().enumerate() {
                    let sg = m3::scale(&m3::mul_tn(ga, s), w);
                    for (y, gb) in g.iter().enumerate().skip(x) {
                        acc.local[x * m + y] = m3::add(&acc.local[x * m + y], &m3::mul(&sg, gb));
                    }
                }
            }
        });
        acc.flush(&mut a, &lay.pos_x);
        if scale == 0.0 {
            let tr: f64 = (0..n).map(|s| {
                let d = a.diag_block(lay.pos_x[s]);
                d[0][0] + d[1][1] + d[2][2]
            }).sum::<f64>() / (3 * n) as f64;
            let tr = if tr > 0.0 && tr.is_finite() { tr } else { 1.0 };
            (scale, reg) = (tr.sqrt(), 1e-12 * tr);
        }
        let mut gmax = 0.0f64;
        let mut l1 = 0.0;
        p.constraint_rows(&st, &mut |j, idx, blocks, g| {
            let pc = lay.pos_c[j];
            b[pc] = -(g * scale);
            gmax = gmax.max(g.norm());
            l1 += g.norm() * scale;
            for (ia, ba) in idx.iter().zip(blocks) {
                let sb = m3::scale(ba, scale);
                a.add(pc, lay.pos_x[*ia], &sb);
                a.add(lay.pos_x[*ia], pc, &m3::transpose(&sb));
            }
        });
        let exact = a.clone();
        for s in 0..n {
            a.add(lay.pos_x[s], lay.pos_x[s], &m3::diag(reg));
        }
        for j in 0..nc {
            a.add(lay.pos_c[j], lay.pos_c[j], &m3::diag(-reg));
        }
        if let Err(e) = a.factor("minimum-energy curve (KKT system)") {
            if second_order {
                (second_order, report.iterations) = (false, report.iterations - 1);
                anderson.reset();
                continue;
            }
            return Err(e);
        }
        let mut x = b.clone();
        a.solve(&mut x);
        // iterative refinement against the exact matrix, while it helps
        let norm = |v: &[Vec3]| v.iter().map(|v| v.norm_squared()).sum::<f64>().sqrt();
        let mut res: Vec<Vec3> = exact.mul_vec(&x).iter().zip(&b).map(|(ax, b)| *b - *ax).collect();
        let mut rn = norm(&res);
        for _ in 0..3 {
            if !(rn > 1e-15 * norm(&b)) {
                break;
            }
            let mut dx = res.clone();
            a.solve(&mut dx);
            let xn: Vec<Vec3> = x.iter().zip(&dx).map(|(x, d)| *x + *d).collect();
            let rnew: Vec<Vec3> = exact.mul_vec(&xn).iter().zip(&b).map(|(ax, b)| *b - *ax).collect();
            let rnn = norm(&rnew);
            if !(rnn < rn) {
                break;
            }
            (x, res, rn) = (xn, rnew, rnn);
        }
        let mut delta: Vec<Vec3> = (0..n).map(|s| x[lay.pos_x[s]]).collect();
        if !delta.iter().all(|d| d.is_finite()) {
            break;
        }
        let full = delta.clone();
        let clipped = clip(&mut delta);
        let numax = (0..nc).map(|j| x[lay.pos_c[j]].norm()).fold(0.0, f64::max);
        rho = if restore { 1.0 } else { rho.max(2.0 * numax) };
        // the merit's directional derivative: ∇f·δ − ρ Σ s|g_j| (∇f = −b on the unknowns)
        let pred: f64 = (0..n).map(|s| b[lay.pos_x[s]].dot(delta[s])).sum::<f64>();
        let slope: f64 = -pred - rho * l1;
        let phi0 = wf * report.cost + rho * l1;
        if second_order && !(slope < 0.0) && gmax <= settings.constraint_tol {
            // (not a descent direction with the curvature terms: retry without them)
            (second_order, report.iterations) = (false, report.iterations - 1);
            anderson.reset();
            continue;
        }
        report.constraint_max = gmax;
        let step_max = delta.iter().map(|d| d.norm()).fold(0.0, f64::max);
        // the trial point of a step `d`: `x + d`, then (not when restoring) its second-order
        // correction `d_c` with `C d_c = −g(x + d)`, the least change in the KKT metric
        let trial = |d: &[Vec3]| -> Result<P::State> {
            let next = p.retract(&st, d)?;
            if restore {
                return Ok(next);
            }
            let mut r = vec![Vec3::ZERO; total];
            for (j, g) in p.constraint_values(&next).into_iter().enumerate() {
                r[lay.pos_c[j]] = -(g * scale);
            }
            a.solve(&mut r);
            let corrected: Vec<Vec3> = (0..n).map(|i| d[i] + r[lay.pos_x[i]]).collect();
            if corrected.iter().all(|v| v.is_finite()) { p.retract(&st, &corrected) } else { Ok(next) }
        };
        let try_step = |alpha: f64| -> Result<(P::State, (f64, f64, f64))> {
            let scaled: Vec<Vec3> = delta.iter().map(|d| *d * alpha).collect();
            let next = trial(&scaled)?;
            let m = merit(p, &next, scale, rho, wf);
            Ok((next, m))
        };
        let mut alpha = 1.0;
        let mut accepted = None;
        let mut mixed_step = None;
        // the mixed step first, kept when it decreases the merit as much as Armijo asks of the
        // plain step (else the history restarts from its newest pair and the plain step is
        // line-searched)
        let mixed = if use_anderson && !clipped && slope < 0.0 { anderson.step(&full) } else { None };
        if clipped || !use_anderson {
            anderson.reset();
        }
        if let Some(d) = mixed {
            if d.iter().all(|v| v.norm() <= STEP_CLIP) {
                let next = trial(&d)?;
                let (phi, cost, gm) = merit(p, &next, scale, rho, wf);
                if phi.is_finite() && phi <= phi0 + 1e-4 * slope {
                    accepted = Some((next, cost, gm));
                    mixed_step = Some(d);
                }
            }
            if mixed_step.is_none() {
                anderson.rejected();
            }
        }
        if let Some(d) = &mixed_step {
            anderson.taken(d);
        } else {
            for _ in 0..30 {
                let (mut next, (phi, mut cost, mut gm)) = try_step(alpha)?;
                if phi.is_finite() && phi <= phi0 + 1e-4 * alpha * slope.min(0.0) {
                    // A full step that gains less than half of what the slope promises overshoots
                    // (the Gauss–Newton model misses the residuals' curvature): the minimiser of
                    // the quadratic through φ(0), φ'(0), φ(1) is tried too, and the lower kept.
                    if alpha == 1.0 && slope < 0.0 && phi0 - phi < -0.5 * slope {
                        let curv = phi - phi0 - slope;
                        let a = (-slope / (2.0 * curv)).clamp(0.1, 0.9);
                        let (n2, (p2, c2, g2)) = try_step(a)?;
                        if p2.is_finite() && p2 < phi {
                            (next, cost, gm, alpha) = (n2, c2, g2, a);
                        }
                    }
                    accepted = Some((next, cost, gm));
                    break;
                }
                alpha *= 0.5;
            }
            if accepted.is_some() {
                let taken: Vec<Vec3> = delta.iter().map(|d| *d * alpha).collect();
                anderson.taken(&taken);
            }
        }
        let step_max = mixed_step.as_ref().map_or(step_max, |d| d.iter().map(|d| d.norm()).fold(0.0, f64::max));
        match accepted {
            Some((next, cost, gm)) => {
                let change = (report.cost - cost).abs();
                st = next;
                report.cost = cost;
                report.constraint_max = gm;
                if gm <= settings.constraint_tol && best.as_ref().map_or(true, |b| cost < b.1) {
                    best = Some((st.clone(), cost, gm));
                }
                // (a mixed step's small change says nothing about the plain step's: that one's
                // predicted decrease must be small too)
                let small = change <= settings.rel_tol * cost && (mixed_step.is_none() || pred.abs() <= settings.rel_tol * cost);
                if !restore && p.near_known_optimum(&st) {
                    report.merged = true;
                    break;
                }
                if gm <= settings.constraint_tol && (restore || small || step_max * alpha < 1e-14) {
                    report.converged = true;
                    break;
                }
            }
            None if second_order => {
                (second_order, report.iterations) = (false, report.iterations - 1);
                anderson.reset();
            }
            None => {
                // no step lowers the merit: a minimum up to round-off, if feasible
                report.converged = gmax <= settings.constraint_tol;
                break;
            }
        }
    }
    if let Some((b, cost, gm)) = best {
        if !(report.constraint_max <= settings.constraint_tol) || cost < report.cost {
            (st, report.cost, report.constraint_max) = (b, cost, gm);
        }
    }
    Ok((st, report))
}

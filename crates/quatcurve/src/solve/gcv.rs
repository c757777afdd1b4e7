//! Generalised cross-validation (Craven & Wahba 1979) for a smoothing least-squares problem
//! linearised at a point: the score of each smoothing weight `λ`, and its minimiser over `log λ`.
//!
//! **The linear model.** At the point, the data residual blocks (orientation and gyro samples)
//! give `A = JᵀWJ`, `g_A = JᵀW e` and `c_A = Σ w|e|²` ([`NormalEquations`]), the energy blocks at
//! unit weight `P` and `g_P`. For a weight `λ` the step is `δ = M⁻¹ (g_A + λ g_P)`,
//! `M = A + λP`, the data residual after it `e − Jδ` with
//!
//! ```text
//! RSS(λ) = c_A − 2 δᵀ g_A + δᵀ A δ,     tr H(λ) = tr(M⁻¹ A) = N − λ tr(M⁻¹ P),
//! GCV(λ) = m · RSS(λ) / (m − tr H(λ))²
//! ```
//!
//! (`H = J M⁻¹ JᵀW` the hat matrix of the linearised smoother, `tr H` its effective degrees of
//! freedom, `N` the number of scalar unknowns, `m` of scalar data residuals). `tr(M⁻¹ P)` is
//! taken from the band of `M⁻¹` only ([`SelectedInverse`], O(n b²)), since `P` has `M`'s band
//! profile; with a border (a gyro bias `β`, which only data blocks touch) the band of the
//! inverse is `H⁻¹ + X S⁻¹ Xᵀ` (`X = H⁻¹B`, `S` the Schur complement), which adds
//! `tr(S⁻¹ XᵀPX)`. At a solution for `λ`, `δ = 0` and `RSS = c_A`.
//!
//! **The search** ([`LinearModel::minimise`]) is over `x = log₁₀ λ`: a grid of whole decades over
//! the given range (GCV curves can have more than one local minimum), then Brent's method
//! (golden section with parabolic steps) inside the best grid point's two neighbours, to
//! `0.005` decades; or, from a previous choice `x₀` ([`LinearModel::minimise_near`]), a bracket
//! grown from `x₀ ± 0.5` in half decades before the same refinement. Each score is one band
//! factorisation, one selected inverse and one solve: O(n b²).

use super::band::{self as m3, BlockBand, Mat3};
use super::iterate::{bordered_parts, solve_bordered, NormalEquations};
use super::selected_inverse::SelectedInverse;
use crate::quat::Vec3;

/// A least-squares problem linearised at a point: its data part, its energy part (at `λ = 1`),
/// and the two counts of the score.
pub(crate) struct LinearModel<'a> {
    pub(crate) data: &'a NormalEquations,
    pub(crate) energy: &'a NormalEquations,
    /// `N`: scalar unknowns (3 per banded unknown, 3 more with a border)
    pub(crate) unknowns: usize,
    /// `m`: scalar data residuals (3 per orientation sample of non-zero weight, 3 per gyro sample)
    pub(crate) residuals: usize,
}

/// The linear model's step and score at one `λ`.
#[derive(Clone, Debug)]
pub(crate) struct GcvPoint {
    pub(crate) lambda: f64,
    /// `GCV(λ)`, `+∞` where `m ≤ tr H` or the step cannot be solved
    pub(crate) score: f64,
    /// `tr H(λ)`, the effective degrees of freedom
    pub(crate) dof: f64,
    /// the data residual sum after the step, `RSS(λ)`
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) rss: f64,
    /// the step `δ` (the border's appended)
    pub(crate) delta: Vec<Vec3>,
}

/// Decades on either side of the previous choice that [`LinearModel::minimise_near`] starts from.
const NEAR: f64 = 0.5;
/// The resolution of the search, decades.
const X_TOL: f64 = 0.005;

impl LinearModel<'_> {
    /// `tr A / tr P` (both traces of the assembled matrices): the weight at which the energy
    /// term is as strong as the data, the natural unit of `λ` (`NaN` if `P` has no trace).
    pub(crate) fn scale(&self) -> f64 {
        let tr = |h: &BlockBand| (0..h.len()).map(|r| (0..3).map(|i| h.get(r, r)[i][i]).sum::<f64>()).sum::<f64>();
        let (a, p) = (tr(&self.data.h), tr(&self.energy.h));
        if p > 0.0 && a > 0.0 { a / p } else { f64::NAN }
    }

    /// The step and score at `λ` (see the [module docs](self)).
    pub(crate) fn at(&self, lambda: f64) -> GcvPoint {
        let fail = |lambda| GcvPoint { lambda, score: f64::INFINITY, dof: f64::NAN, rss: f64::NAN, delta: Vec::new() };
        let (a, p) = (self.data, self.energy);
        let mut m = a.h.plus_scaled(&p.h, lambda);
        if m.factor("GCV (normal equations)").is_err() {
            return fail(lambda);
        }
        let rhs: Vec<Vec3> = a.g.iter().zip(&p.g).map(|(ga, gp)| *ga + *gp * lambda).collect();
        let z = SelectedInverse::new(&m);
        let mut tr_mp = z.trace_product(&p.h);
        let delta = match &a.border {
            None => {
                let mut d = rhs;
                m.solve(&mut d);
                d
            }
            Some(bd) => {
                let Some((x, s_inv)) = bordered_parts(&m, bd) else { return fail(lambda) };
                // tr(S⁻¹ XᵀPX)
                let px: Vec<Vec<Vec3>> = x.iter().map(|xj| p.h.mul_vec(xj)).collect();
                let xpx: Mat3 = core::array::from_fn(|i| core::array::from_fn(|j| x[i].iter().zip(&px[j]).map(|(u, v)| u.dot(*v)).sum()));
                tr_mp += (0..3).map(|i| m3::mul(&s_inv, &xpx)[i][i]).sum::<f64>();
                let Some(d) = solve_bordered(&m, &rhs, bd) else { return fail(lambda) };
                d
            }
        };
        let n = a.g.len();
        // A δ (the border's rows and columns too), then RSS = c_A − 2δᵀg_A + δᵀAδ
        let mut ad = a.h.mul_vec(&delta[..n]);
        let mut quad = 0.0;
        let mut lin: f64 = a.g.iter().zip(&delta).map(|(g, d)| g.dot(*d)).sum();
        if let Some(bd) = &a.border {
            let db = delta[n];
            let mut row = m3::mat_vec(&bd.d, db);
            for (i, bi) in bd.b.iter().enumerate() {
                ad[i] += m3::mat_vec(bi, db);
                row += m3::mat_t_vec(bi, delta[i]);
            }
            quad += db.dot(row);
            lin += bd.g.dot(db);
        }
        quad += ad.iter().zip(&delta).map(|(u, d)| u.dot(*d)).sum::<f64>();
        let rss = (a.e2 - 2.0 * lin + quad).max(0.0);
        let dof = self.unknowns as f64 - lambda * tr_mp;
        let r = self.residuals as f64;
        let score = if dof.is_finite() && r > dof && rss.is_finite() { r * rss / ((r - dof) * (r - dof)) } else { f64::INFINITY };
        GcvPoint { lambda, score, dof, rss, delta }
    }

    /// The minimiser of `GCV` over `log₁₀ λ ∈ [lo, hi]` (see the [module docs](self)); `None`
    /// when no `λ` there has a finite score.
    pub(crate) fn minimise(&self, lo: f64, hi: f64) -> Option<GcvPoint> {
        let steps = (hi - lo).ceil().max(1.0) as usize;
        let grid: Vec<f64> = (0..=steps).map(|i| (lo + i as f64).min(hi)).collect();
        let pts: Vec<GcvPoint> = grid.iter().map(|&x| self.at(10f64.powf(x))).collect();
        let best = (0..pts.len()).min_by(|&i, &j| pts[i].score.total_cmp(&pts[j].score))?;
        if !pts[best].score.is_finite() {
            return None;
        }
        let (a, b) = (grid[best.saturating_sub(1)], grid[(best + 1).min(steps)]);
        let start = pts.into_iter().nth(best)?;
        Some(self.refine(a, b, start))
    }

    /// The minimiser of `GCV` near `x0 = log₁₀ λ₀` within `[lo, hi]`: a bracket grown from
    /// `x0 ± 0.5` decades, then refined (see the [module docs](self)); `None` as
    /// [`LinearModel::minimise`].
    pub(crate) fn minimise_near(&self, x0: f64, lo: f64, hi: f64) -> Option<GcvPoint> {
        let x0 = x0.clamp(lo, hi);
        let mid = self.at(10f64.powf(x0));
        let (mut a, mut b) = ((x0 - NEAR).max(lo), (x0 + NEAR).min(hi));
        let (mut fa, mut fb) = (self.at(10f64.powf(a)).score, self.at(10f64.powf(b)).score);
        let mut best = mid;
        // move the bracket downhill until its middle is lowest (or the range ends)
        while fa < best.score && a > lo {
            (b, fb) = (best.lambda.log10(), best.score);
            best = self.at(10f64.powf(a));
            a = (a - NEAR).max(lo);
            fa = self.at(10f64.powf(a)).score;
        }
        while fb < best.score && b < hi {
            (a, fa) = (best.lambda.log10(), best.score);
            best = self.at(10f64.powf(b));
            b = (b + NEAR).min(hi);
            fb = self.at(10f64.powf(b)).score;
        }
        let _ = (fa, fb);
        if !best.score.is_finite() {
            return self.minimise(lo, hi);
        }
        Some(self.refine(a, b, best))
    }

    /// Brent's minimisation of the score over `log₁₀ λ ∈ [a, b]` from its best point so far
    /// (Brent 1973, ch. 5: parabolic steps where they fall inside and shrink the interval,
    /// golden-section ones otherwise), to [`X_TOL`].
    fn refine(&self, mut a: f64, mut b: f64, start: GcvPoint) -> GcvPoint {
        const GOLD: f64 = 0.381_966_011_250_105_1;
        let f = |x: f64| self.at(10f64.powf(x));
        let mut best = start;
        let mut x = best.lambda.log10();
        let (mut w, mut v) = (x, x);
        let (mut fw, mut fv) = (best.score, best.score);
        let (mut d, mut e) = (0.0f64, 0.0f64);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            let tol = X_TOL;
            if (x - m).abs() <= 2.0 * tol - 0.5 * (b - a) {
                break;
            }
            let fx = best.score;
            let mut golden = true;
            if e.abs() > tol && fx.is_finite() && fw.is_finite() && fv.is_finite() {
                let r = (x - w) * (fx - fv);
                let q0 = (x - v) * (fx - fw);
                let mut p = (x - v) * q0 - (x - w) * r;
                let mut q = 2.0 * (q0 - r);
                if q > 0.0 {
                    p = -p;
                }
                q = q.abs();
                if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                    e = d;
                    d = p / q;
                    golden = false;
                    let u = x + d;
                    if u - a < 2.0 * tol || b - u < 2.0 * tol {
                        d = if m >= x { tol } else { -tol };
                    }
                }
            }
            if golden {
                e = if x >= m { a - x } else { b - x };
                d = GOLD * e;
            }
            let u = if d.abs() >= tol { x + d } else { x + tol.copysign(d) };
            let pu = f(u);
            let fu = pu.score;
            if fu <= fx {
                if u >= x { a = x } else { b = x }
                (v, fv) = (w, fw);
                (w, fw) = (x, fx);
                x = u;
                best = pu;
            } else {
                if u < x { a = u } else { b = u }
                if fu <= fw || w == x {
                    (v, fv) = (w, fw);
                    (w, fw) = (u, fu);
                } else if fu <= fv || v == x || v == w {
                    (v, fv) = (u, fu);
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scalar smoothing problem on a chain: unknowns `x_i` (3-vectors, independent
    /// components), data `x_i ≈ y_i` (identity blocks, unit weights) and the energy blocks
    /// `x_{i+1} − x_i`: the score and trace from the band against dense linear algebra
    /// (`tr H = tr((I + λDᵀD)⁻¹)`, `RSS = |y − Hy|²`), and the search against a fine grid.
    #[test]
    fn score_and_search_match_a_dense_computation() {
        let n = 30;
        let mut rnd = crate::test_rng::centered(0x9e37_79b9_7f4a_7c15u64);
        let y: Vec<Vec3> = (0..n).map(|i| Vec3::new((0.2 * i as f64).sin() + rnd(), 0.05 * i as f64 + rnd(), rnd())).collect();
        let mut data = NormalEquations::new(n, 1, false);
        let mut energy = NormalEquations::new(n, 1, false);
        for (i, yi) in y.iter().enumerate() {
            data.add(i, &[m3::IDENTITY], *yi, 1.0); // residual y − x, model e − I δ at x = 0
        }
        for i in 0..n - 1 {
            // residual x_{i+1} − x_i = 0 at x = 0: model e − A δ with A = [I, −I]
            energy.add(i, &[m3::IDENTITY, m3::scale(&m3::IDENTITY, -1.0)], Vec3::ZERO, 1.0);
        }
        let model = LinearModel { data: &data, energy: &energy, unknowns: 3 * n, residuals: 3 * n };
        // dense, per component: H = (I + λ DᵀD)⁻¹
        let dense = |lam: f64| -> (f64, f64) {
            let mut m = vec![vec![0.0; n]; n];
            for i in 0..n {
                m[i][i] += 1.0;
            }
            for i in 0..n - 1 {
                m[i][i] += lam;
                m[i + 1][i + 1] += lam;
                m[i][i + 1] -= lam;
                m[i + 1][i] -= lam;
            }
            // invert by Gauss–Jordan
            let mut aug: Vec<Vec<f64>> = m.iter().enumerate().map(|(i, r)| r.iter().copied().chain((0..n).map(|j| if i == j { 1.0 } else { 0.0 })).collect()).collect();
            for c in 0..n {
                let v = aug[c][c];
                aug[c].iter_mut().for_each(|x| *x /= v);
                for r in 0..n {
                    if r != c {
                        let f = aug[r][c];
                        let rc = aug[c].clone();
                        aug[r].iter_mut().zip(&rc).for_each(|(x, y)| *x -= f * y);
                    }
                }
            }
            let h: Vec<Vec<f64>> = aug.into_iter().map(|r| r[n..].to_vec()).collect();
            let tr = 3.0 * (0..n).map(|i| h[i][i]).sum::<f64>();
            let mut rss = 0.0;
            for comp in 0..3 {
                let yc: Vec<f64> = y.iter().map(|v| [v.x, v.y, v.z][comp]).collect();
                for i in 0..n {
                    let fit: f64 = (0..n).map(|j| h[i][j] * yc[j]).sum();
                    rss += (yc[i] - fit).powi(2);
                }
            }
            (tr, rss)
        };
        for lam in [1e-3, 0.1, 1.0, 30.0] {
            let p = model.at(lam);
            let (tr, rss) = dense(lam);
            assert!((p.dof - tr).abs() < 1e-10 * tr, "λ {lam}: dof {} vs {tr}", p.dof);
            // (RSS = c_A − 2δᵀg + δᵀAδ cancels: accurate to round-off of c_A)
            assert!((p.rss - rss).abs() < 1e-10 * rss + 1e-13 * data.e2, "λ {lam}: rss {} vs {rss}", p.rss);
            let r = 3.0 * n as f64;
            assert!((p.score - r * rss / (r - tr).powi(2)).abs() < 1e-6 * p.score);
        }
        // the search finds the minimum of a fine grid of the dense score (within its spacing)
        let best = model.minimise(-4.0, 3.0).unwrap();
        let grid: Vec<f64> = (0..=700).map(|i| -4.0 + 0.01 * i as f64).collect();
        let gx = grid
            .iter()
            .map(|&x| {
                let (tr, rss) = dense(10f64.powf(x));
                (x, 3.0 * n as f64 * rss / (3.0 * n as f64 - tr).powi(2))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap()
            .0;
        assert!((best.lambda.log10() - gx).abs() <= 0.02, "search {} vs grid {gx}", best.lambda.log10());
        assert!(gx > -3.9 && gx < 2.9, "the minimum must be inside the range: {gx}");
        let near = model.minimise_near(gx + 0.8, -4.0, 3.0).unwrap();
        assert!((near.lambda.log10() - gx).abs() <= 0.02, "near search {} vs grid {gx}", near.lambda.log10());
    }
}

//! The band of the inverse of a symmetric positive-definite block-banded matrix, from its
//! factorisation (Takahashi, Fagan & Chen 1973; Hutchinson & de Hoog 1985): `Z = M⁻¹` only on
//! the blocks `(i, j)` inside `M`'s stored profile, in O(n b²) for `n` block rows of half
//! bandwidth `b` — what the trace `tr(M⁻¹ P) = Σ_ij Z_ij · P_ji` of any matrix `P` of the same
//! profile needs (the effective degrees of freedom of a smoothing fit, [`super::gcv`]).
//!
//! **The recurrence.** [`BlockBand::factor`] leaves `M = L Ũ`, `L` unit lower with `L_rp` below
//! the diagonal, `Ũ` upper with the pivots `D_r` on it (stored as `D_r⁻¹`) and `U_rc` above; for
//! a symmetric `M`, `Ũ = D Lᵀ`, so `L_kiᵀ = D_i⁻¹ U_ik`. From `Z = L⁻ᵀ D⁻¹ L⁻¹`, `Lᵀ Z = D⁻¹ L⁻¹`,
//! whose right side is `D_i⁻¹` on the diagonal and zero above it, so for `j ≥ i`
//!
//! ```text
//! Z_ij = δ_ij D_i⁻¹ − D_i⁻¹ Σ_{k = i+1 ..= hi_i} U_ik Z_kj      (Z_kj = Z_jkᵀ for k > j)
//! ```
//!
//! taken for `i = n−1, …, 0` and `j = hi_i, …, i`: every `Z_kj` it needs has `k, j ∈ (i, hi_i]`,
//! inside the band of rows already done (the profile's last columns do not decrease).

use super::band::{self as m3, BlockBand, Mat3};

/// The upper band of `M⁻¹`: for block row `i` the blocks `Z_ij`, `j = i ..= hi_i` (`hi_i` the
/// last stored column of `M`'s row `i`); the lower band is their transpose.
pub(crate) struct SelectedInverse {
    /// row `i` at `off[i] .. off[i + 1]`, column `j` at `off[i] + j − i`
    off: Vec<usize>,
    z: Vec<Mat3>,
}

impl SelectedInverse {
    /// From `m`, the [`BlockBand::factor`]ed form of a symmetric positive-definite matrix (its
    /// upper rows and inverse pivots are used; symmetry is the caller's to ensure).
    pub(crate) fn new(m: &BlockBand<Mat3>) -> Self {
        let n = m.len();
        let mut off = Vec::with_capacity(n + 1);
        off.push(0);
        for i in 0..n {
            off.push(off[i] + m.hi(i) - i + 1);
        }
        let mut z = vec![m3::ZERO; off[n]];
        for i in (0..n).rev() {
            let row = m.upper_row(i); // D_i⁻¹, U_i,i+1, …, U_i,hi
            let dinv = row[0];
            let hi = i + row.len() - 1;
            // Z_kj for i < k, j ≤ hi (rows below i are final)
            let zkj = |z: &[Mat3], k: usize, j: usize| if k <= j { z[off[k] + j - k] } else { m3::transpose(&z[off[j] + k - j]) };
            for j in (i + 1..=hi).rev() {
                let mut s = m3::ZERO;
                for k in i + 1..=hi {
                    s = m3::add(&s, &m3::mul(&row[k - i], &zkj(&z, k, j)));
                }
                z[off[i] + j - i] = m3::scale(&m3::mul(&dinv, &s), -1.0);
            }
            let mut s = m3::IDENTITY;
            for k in i + 1..=hi {
                s = m3::sub(&s, &m3::mul(&row[k - i], &m3::transpose(&z[off[i] + k - i])));
            }
            let d = m3::mul(&dinv, &s);
            // (symmetric up to round-off: keep it exactly so)
            z[off[i]] = m3::scale(&m3::add(&d, &m3::transpose(&d)), 0.5);
        }
        SelectedInverse { off, z }
    }

    /// Block `(i, j)` of `M⁻¹` (`|i − j|` within the band of the lower-numbered row).
    #[cfg(test)]
    pub(crate) fn get(&self, i: usize, j: usize) -> Mat3 {
        if i <= j { self.z[self.off[i] + j - i] } else { m3::transpose(&self.z[self.off[j] + i - j]) }
    }

    /// `tr(M⁻¹ P) = Σ_ij tr(Z_ij P_ji)` for a symmetric `P` (unfactored) stored on `M`'s profile.
    pub(crate) fn trace_product(&self, p: &BlockBand<Mat3>) -> f64 {
        let n = self.off.len() - 1;
        let mut t = 0.0;
        for i in 0..n {
            for (d, zij) in self.z[self.off[i]..self.off[i + 1]].iter().enumerate() {
                let pji = p.get(i + d, i);
                // tr(Z P) = Σ_ab Z[a][b] P[b][a]; the off-diagonal blocks count twice (Z_ji P_ij too)
                let tr: f64 = (0..3).map(|a| (0..3).map(|b| zij[a][b] * pji[b][a]).sum::<f64>()).sum();
                t += if d == 0 { tr } else { 2.0 * tr };
            }
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dense inverse by Gauss–Jordan with partial pivoting.
    fn dense_inverse(a: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let n = a.len();
        let mut m: Vec<Vec<f64>> = a.iter().enumerate().map(|(i, r)| r.iter().copied().chain((0..n).map(|j| if i == j { 1.0 } else { 0.0 })).collect()).collect();
        for c in 0..n {
            let p = (c..n).max_by(|&x, &y| m[x][c].abs().total_cmp(&m[y][c].abs())).unwrap();
            m.swap(c, p);
            let v = m[c][c];
            m[c].iter_mut().for_each(|x| *x /= v);
            for r in 0..n {
                if r != c {
                    let f = m[r][c];
                    let rc = m[c].clone();
                    m[r].iter_mut().zip(&rc).for_each(|(x, y)| *x -= f * y);
                }
            }
        }
        m.into_iter().map(|r| r[n..].to_vec()).collect()
    }

    /// The selected inverse of a random SPD block band (sums of `AᵀA` over `w` consecutive
    /// unknowns, bandwidth `w − 1`) equals the dense inverse on every block inside the band, and
    /// its trace product equals the dense `tr(M⁻¹ P)`.
    #[test]
    fn selected_inverse_matches_the_dense_inverse_in_the_band() {
        let mut rnd = crate::test_rng::centered(0x2545_f491_4f6c_dd1du64);
        for (n, w) in [(1usize, 1usize), (6, 2), (13, 4), (20, 3)] {
            let bw = w - 1;
            let rows: Vec<(usize, usize)> = (0..n).map(|r| (r.saturating_sub(bw), (r + bw).min(n - 1))).collect();
            let mut bands: [BlockBand; 2] = [BlockBand::new(&rows), BlockBand::new(&rows)];
            let mut dense = vec![vec![vec![0.0; 3 * n]; 3 * n]; 2];
            for (which, band) in bands.iter_mut().enumerate() {
                for first in 0..n + 1 - w.min(n) {
                    for _ in 0..2 {
                        let a: Vec<Mat3> = (0..w.min(n)).map(|_| core::array::from_fn(|_| core::array::from_fn(|_| rnd()))).collect();
                        for (p, ap) in a.iter().enumerate() {
                            for (q, aq) in a.iter().enumerate() {
                                let blk = m3::mul_tn(ap, aq);
                                band.add(first + p, first + q, &blk);
                                for (r, row) in blk.iter().enumerate() {
                                    for (c, v) in row.iter().enumerate() {
                                        dense[which][3 * (first + p) + r][3 * (first + q) + c] += v;
                                    }
                                }
                            }
                        }
                    }
                }
                if which == 0 {
                    for i in 0..n {
                        band.add(i, i, &m3::diag(0.1));
                        (0..3).for_each(|r| dense[0][3 * i + r][3 * i + r] += 0.1);
                    }
                }
            }
            let [mut m, p] = bands;
            let inv = dense_inverse(&dense[0]);
            m.factor("test").unwrap();
            let z = SelectedInverse::new(&m);
            let scale = inv.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
            let mut checked = 0;
            for i in 0..n {
                for j in i.saturating_sub(bw)..=(i + bw).min(n - 1) {
                    let b = z.get(i, j);
                    for r in 0..3 {
                        for c in 0..3 {
                            let d = inv[3 * i + r][3 * j + c];
                            assert!((b[r][c] - d).abs() < 1e-10 * scale, "n {n} w {w}: Z[{i},{j}][{r}][{c}] = {} vs {d}", b[r][c]);
                            checked += 1;
                        }
                    }
                }
            }
            assert!(checked >= 9 * n);
            let dense_tr: f64 = (0..3 * n).map(|a| (0..3 * n).map(|b| inv[a][b] * dense[1][b][a]).sum::<f64>()).sum();
            let tr = z.trace_product(&p);
            assert!((tr - dense_tr).abs() < 1e-10 * dense_tr.abs().max(1.0), "n {n} w {w}: {tr} vs {dense_tr}");
        }
    }
}

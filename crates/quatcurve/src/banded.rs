//! Small dependency-free linear algebra for the solvers: 3×3 matrices and a block-profile LU.
//!
//! [`Mat3`] is row-major. [`BlockBand`] stores a square matrix of 3×3 blocks whose block row `r`
//! is non-zero only on columns `lo_r ..= hi_r` (a *profile*; `lo_r ≤ r ≤ hi_r`), factors it by
//! block Gaussian elimination without pivoting between block rows (each 3×3 pivot block is
//! inverted whole) and solves in O(Σ profile²): O(n) for banded systems such as B-spline
//! interpolation and the normal equations of a least-squares B-spline fit.

use crate::error::{Error, Result};
use crate::threads::join;
use crate::quat::Vec3;

/// A 3×3 matrix, row-major.
pub type Mat3 = [[f64; 3]; 3];

pub(crate) const ZERO: Mat3 = [[0.0; 3]; 3];
#[cfg(test)]
pub(crate) const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

#[inline(always)]
pub(crate) fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = ZERO;
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}

/// `aᵀ b`.
#[inline(always)]
pub(crate) fn mul_tn(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = ZERO;
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = a[0][i] * b[0][j] + a[1][i] * b[1][j] + a[2][i] * b[2][j];
        }
    }
    c
}

#[inline(always)]
pub(crate) fn add(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = *a;
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] += b[i][j];
        }
    }
    c
}

#[inline(always)]
pub(crate) fn sub(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = *a;
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] -= b[i][j];
        }
    }
    c
}

#[inline(always)]
pub(crate) fn scale(a: &Mat3, s: f64) -> Mat3 {
    let mut c = *a;
    for row in c.iter_mut() {
        for v in row.iter_mut() {
            *v *= s;
        }
    }
    c
}

#[inline(always)]
pub(crate) fn transpose(a: &Mat3) -> Mat3 {
    [[a[0][0], a[1][0], a[2][0]], [a[0][1], a[1][1], a[2][1]], [a[0][2], a[1][2], a[2][2]]]
}

#[inline(always)]
pub(crate) fn diag(s: f64) -> Mat3 {
    [[s, 0.0, 0.0], [0.0, s, 0.0], [0.0, 0.0, s]]
}

/// `[v]×`, the matrix with `[v]× x = v × x`.
#[inline(always)]
pub(crate) fn skew(v: Vec3) -> Mat3 {
    [[0.0, -v.z, v.y], [v.z, 0.0, -v.x], [-v.y, v.x, 0.0]]
}

/// `[v]× m` (cross product of `v` with every column of `m`).
#[inline(always)]
pub(crate) fn cross_m(v: Vec3, m: &Mat3) -> Mat3 {
    let mut c = ZERO;
    for j in 0..3 {
        let x = Vec3::new(m[0][j], m[1][j], m[2][j]);
        let y = v.cross(x);
        c[0][j] = y.x;
        c[1][j] = y.y;
        c[2][j] = y.z;
    }
    c
}

#[inline(always)]
pub(crate) fn mat_vec(a: &Mat3, v: Vec3) -> Vec3 {
    Vec3::new(
        a[0][0] * v.x + a[0][1] * v.y + a[0][2] * v.z,
        a[1][0] * v.x + a[1][1] * v.y + a[1][2] * v.z,
        a[2][0] * v.x + a[2][1] * v.y + a[2][2] * v.z,
    )
}

/// `aᵀ v`.
#[inline(always)]
pub(crate) fn mat_t_vec(a: &Mat3, v: Vec3) -> Vec3 {
    Vec3::new(
        a[0][0] * v.x + a[1][0] * v.y + a[2][0] * v.z,
        a[0][1] * v.x + a[1][1] * v.y + a[2][1] * v.z,
        a[0][2] * v.x + a[1][2] * v.y + a[2][2] * v.z,
    )
}

/// Inverse of a 3×3 matrix by the adjugate; `None` when it is (numerically) singular relative to
/// its size.
pub(crate) fn inverse(a: &Mat3) -> Option<Mat3> {
    let c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
    let c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
    let c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
    let det = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02;
    let scale = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    if !det.is_finite() || scale == 0.0 || det.abs() <= 1e-300f64.max(1e-15 * scale * scale * scale) {
        return None;
    }
    let d = 1.0 / det;
    Some([
        [c00 * d, (a[0][2] * a[2][1] - a[0][1] * a[2][2]) * d, (a[0][1] * a[1][2] - a[0][2] * a[1][1]) * d],
        [c01 * d, (a[0][0] * a[2][2] - a[0][2] * a[2][0]) * d, (a[0][2] * a[1][0] - a[0][0] * a[1][2]) * d],
        [c02 * d, (a[0][1] * a[2][0] - a[0][0] * a[2][1]) * d, (a[0][0] * a[1][1] - a[0][1] * a[1][0]) * d],
    ])
}

/// A 3×3 matrix stored in single precision, row-major: half the memory of [`Mat3`]. As a
/// [`Block`] its arithmetic is done in `f64` and each stored result rounded once, so a factored
/// [`BlockBand<Mat3f>`] is the exact factorisation of a matrix within about `1e-7` (relative) of
/// the one assembled. Meant for Newton iteration matrices, where that perturbs the step, not the
/// `f64` residual it is driven by, so the limiting accuracy is unchanged.
pub(crate) type Mat3f = [[f32; 3]; 3];

#[inline(always)]
fn widen(a: &Mat3f) -> Mat3 {
    a.map(|r| r.map(f64::from))
}

/// `a` rounded to single precision.
#[inline(always)]
pub(crate) fn narrow(a: &Mat3) -> Mat3f {
    a.map(|r| r.map(|v| v as f32))
}

/// An entry type of [`BlockBand`]: a 3×3 block (in double or single precision), or a scalar
/// standing for `s·I` (a scalar system with three right-hand sides, 9× cheaper).
pub(crate) trait Block: Copy {
    const ZERO: Self;
    fn mul(&self, o: &Self) -> Self;
    fn sub(&self, o: &Self) -> Self;
    fn add(&self, o: &Self) -> Self;
    fn inv(&self) -> Option<Self>;
    fn apply(&self, v: Vec3) -> Vec3;
    /// `self − a·b` (the elimination update; one rounding for single-precision blocks).
    #[inline(always)]
    fn sub_mul(&self, a: &Self, b: &Self) -> Self {
        self.sub(&a.mul(b))
    }
}

impl Block for Mat3 {
    const ZERO: Self = ZERO;
    #[inline(always)]
    fn mul(&self, o: &Self) -> Self {
        mul(self, o)
    }
    #[inline(always)]
    fn sub(&self, o: &Self) -> Self {
        sub(self, o)
    }
    #[inline(always)]
    fn add(&self, o: &Self) -> Self {
        add(self, o)
    }
    fn inv(&self) -> Option<Self> {
        inverse(self)
    }
    #[inline(always)]
    fn apply(&self, v: Vec3) -> Vec3 {
        mat_vec(self, v)
    }
}

impl Block for Mat3f {
    const ZERO: Self = [[0.0; 3]; 3];
    #[inline(always)]
    fn mul(&self, o: &Self) -> Self {
        narrow(&mul(&widen(self), &widen(o)))
    }
    #[inline(always)]
    fn sub(&self, o: &Self) -> Self {
        narrow(&sub(&widen(self), &widen(o)))
    }
    #[inline(always)]
    fn add(&self, o: &Self) -> Self {
        narrow(&add(&widen(self), &widen(o)))
    }
    fn inv(&self) -> Option<Self> {
        inverse(&widen(self)).map(|i| narrow(&i)).filter(|i| i.iter().flatten().all(|v| v.is_finite()))
    }
    #[inline(always)]
    fn apply(&self, v: Vec3) -> Vec3 {
        mat_vec(&widen(self), v)
    }
    #[inline(always)]
    fn sub_mul(&self, a: &Self, b: &Self) -> Self {
        narrow(&sub(&widen(self), &mul(&widen(a), &widen(b))))
    }
}

impl Block for f64 {
    const ZERO: Self = 0.0;
    #[inline(always)]
    fn mul(&self, o: &Self) -> Self {
        self * o
    }
    #[inline(always)]
    fn sub(&self, o: &Self) -> Self {
        self - o
    }
    #[inline(always)]
    fn add(&self, o: &Self) -> Self {
        self + o
    }
    fn inv(&self) -> Option<Self> {
        if self.is_finite() && self.abs() > 1e-300 { Some(1.0 / self) } else { None }
    }
    #[inline(always)]
    fn apply(&self, v: Vec3) -> Vec3 {
        v * *self
    }
}

/// A square matrix of `n × n` 3×3 blocks with a row profile, factored in place (see the module
/// docs). Fill-in is accounted for at construction: row `r` is stored on
/// `lo_r ..= max(hi_r, hi_p for p in lo_r..r)`.
#[derive(Clone, Debug)]
pub(crate) struct BlockBand<T: Block = Mat3> {
    lo: Vec<usize>,
    /// row `r` is stored at `off[r] .. off[r + 1]` (columns `lo_r ..= hi_r`)
    off: Vec<usize>,
    /// the blocks; after factoring, `L` below the diagonal, `U` above it and the inverse pivot
    /// blocks on it (the pivots themselves are not needed again)
    data: Vec<T>,
}

impl<T: Block> BlockBand<T> {
    /// The zero matrix with structural profile `rows[r] = (lo_r, hi_r)`, `lo_r ≤ r ≤ hi_r < n`.
    pub(crate) fn new(rows: &[(usize, usize)]) -> Self {
        let n = rows.len();
        let mut lo = Vec::with_capacity(n);
        let mut hi: Vec<usize> = Vec::with_capacity(n);
        let mut off = Vec::with_capacity(n + 1);
        let mut total = 0;
        for (r, &(l, h)) in rows.iter().enumerate() {
            debug_assert!(l <= r && r <= h && h < n);
            let mut he = h;
            for p in l..r {
                he = he.max(hi[p]);
            }
            lo.push(l);
            hi.push(he);
            off.push(total);
            total += he - l + 1;
        }
        off.push(total);
        BlockBand { lo, off, data: vec![T::ZERO; total] }
    }

    /// Last stored column of row `r`.
    #[inline(always)]
    fn hi(&self, r: usize) -> usize {
        self.lo[r] + (self.off[r + 1] - self.off[r]) - 1
    }

    /// Number of block rows.
    pub(crate) fn len(&self) -> usize {
        self.lo.len()
    }

    /// Sets every entry to zero (keeps the profile).
    pub(crate) fn clear(&mut self) {
        self.data.iter_mut().for_each(|b| *b = T::ZERO);
    }

    /// Whether block `(r, c)` is inside the stored profile.
    #[inline]
    pub(crate) fn contains(&self, r: usize, c: usize) -> bool {
        c >= self.lo[r] && c <= self.hi(r)
    }

    /// Adds `m` to block `(r, c)`, which must be inside the profile.
    #[inline]
    pub(crate) fn add(&mut self, r: usize, c: usize, m: &T) {
        debug_assert!(self.contains(r, c));
        let b = &mut self.data[self.off[r] + c - self.lo[r]];
        *b = b.add(m);
    }

    /// Diagonal block `(r, r)` (before [`BlockBand::factor`]; afterwards its inverse pivot).
    #[inline]
    pub(crate) fn diag_block(&self, r: usize) -> &T {
        &self.data[self.off[r] + r - self.lo[r]]
    }

    /// LU factorisation in place (no pivoting between block rows). `Err` names `what` if a pivot
    /// block is singular.
    pub(crate) fn factor(&mut self, what: &'static str) -> Result<()> {
        for r in 0..self.len() {
            self.factor_row(r, what)?;
        }
        Ok(())
    }

    /// Step `r` of [`BlockBand::factor`]: eliminates row `r` against the rows above it, which must
    /// have been factored already. Lets a solver assemble and factor row by row while the row is
    /// in cache.
    #[inline]
    pub(crate) fn factor_row(&mut self, r: usize, what: &'static str) -> Result<()> {
        factor_row_in(&self.lo, &self.off, &mut self.data, r, what)
    }

    /// Assembles every row (`fill(r, scratch, row)` adds row `r`'s blocks to the zeroed `row`
    /// and returns `results[r]`, whatever else the caller computes on the way) and factors the
    /// matrix. With `par`, the rows of the second half are assembled on a second thread while
    /// the first half is assembled and factored, then factored in turn: the same operations in
    /// the same order per row, so the same factors bit for bit. `S` is per-thread scratch.
    pub(crate) fn assemble_and_factor<S: Default, R: Send>(
        &mut self,
        par: bool,
        what: &'static str,
        results: &mut [R],
        fill: impl Fn(usize, &mut S, &mut BandRow<'_, T>) -> R + Sync,
    ) -> Result<()>
    where
        T: Send + Sync,
    {
        let n = self.len();
        debug_assert_eq!(results.len(), n);
        let mid = if par { n / 2 } else { n };
        let (lo, off) = (&self.lo, &self.off);
        let (head, tail) = self.data.split_at_mut(off[mid]);
        let (res_head, res_tail) = results.split_at_mut(mid);
        let assemble = |r: usize, s: &mut S, data: &mut [T], base: usize| {
            let row = &mut data[off[r] - base..off[r + 1] - base];
            row.iter_mut().for_each(|b| *b = T::ZERO);
            fill(r, s, &mut BandRow { lo: lo[r], blocks: row })
        };
        let first = || -> Result<()> {
            let mut s = S::default();
            for (r, res) in res_head.iter_mut().enumerate() {
                *res = assemble(r, &mut s, head, 0);
                factor_row_in(lo, off, head, r, what)?;
            }
            Ok(())
        };
        let second = || {
            let mut s = S::default();
            for (k, res) in res_tail.iter_mut().enumerate() {
                *res = assemble(mid + k, &mut s, tail, off[mid]);
            }
        };
        join(par, first, second).0?;
        for r in mid..n {
            self.factor_row(r, what)?;
        }
        Ok(())
    }

    /// Solves `A x = b` in place after [`BlockBand::factor`].
    pub(crate) fn solve(&self, b: &mut [Vec3]) {
        let n = self.len();
        for r in 0..n {
            let (lo_r, off_r) = (self.lo[r], self.off[r]);
            let mut y = b[r];
            for p in lo_r..r {
                y -= self.data[off_r + p - lo_r].apply(b[p]);
            }
            b[r] = y;
        }
        for r in (0..n).rev() {
            let (lo_r, hi_r, off_r) = (self.lo[r], self.hi(r), self.off[r]);
            let mut y = b[r];
            for c in r + 1..=hi_r {
                y -= self.data[off_r + c - lo_r].apply(b[c]);
            }
            b[r] = self.data[off_r + r - lo_r].apply(y);
        }
    }
}

/// One block row of a [`BlockBand`] being assembled.
pub(crate) struct BandRow<'a, T> {
    lo: usize,
    blocks: &'a mut [T],
}

impl<T: Block> BandRow<'_, T> {
    /// Adds `m` to the block in column `c` if it is inside the row's profile (outside it only
    /// zero blocks belong); returns whether it was.
    #[inline]
    pub(crate) fn add(&mut self, c: usize, m: &T) -> bool {
        match c.checked_sub(self.lo).and_then(|i| self.blocks.get_mut(i)) {
            Some(b) => {
                *b = b.add(m);
                true
            }
            None => false,
        }
    }
}

/// Step `r` of the factorisation on the raw storage (see [`BlockBand::factor_row`]).
#[inline]
fn factor_row_in<T: Block>(lo: &[usize], off: &[usize], data: &mut [T], r: usize, what: &'static str) -> Result<()> {
    let hi = |p: usize| lo[p] + (off[p + 1] - off[p]) - 1;
    let (lo_r, off_r) = (lo[r], off[r]);
    for p in lo_r..r {
        let (lo_p, hi_p, off_p) = (lo[p], hi(p), off[p]);
        let lrp = data[off_r + p - lo_r].mul(&data[off_p + p - lo_p]);
        data[off_r + p - lo_r] = lrp;
        for c in p + 1..=hi_p {
            let upc = data[off_p + c - lo_p];
            let d = &mut data[off_r + c - lo_r];
            *d = d.sub_mul(&lrp, &upc);
        }
    }
    let piv = &mut data[off_r + r - lo_r];
    *piv = piv.inv().ok_or(Error::NoConvergence { what, iterations: 0, residual: f64::NAN })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense_mul(rows: &[(usize, usize)], blocks: &dyn Fn(usize, usize) -> Mat3, x: &[Vec3]) -> Vec<Vec3> {
        let n = rows.len();
        (0..n)
            .map(|r| {
                let mut s = Vec3::ZERO;
                for c in rows[r].0..=rows[r].1 {
                    s += mat_vec(&blocks(r, c), x[c]);
                }
                s
            })
            .collect()
    }

    #[test]
    fn block_band_solves_a_random_banded_system() {
        let n: usize = 40;
        let rows: Vec<(usize, usize)> =
            (0..n).map(|r| (r.saturating_sub(2 + r % 2), (r + 1 + r % 3).min(n - 1))).collect();
        let blocks = |r: usize, c: usize| -> Mat3 {
            let mut m = ZERO;
            for i in 0..3 {
                for j in 0..3 {
                    m[i][j] = ((r * 7 + c * 13 + i * 5 + j * 3) as f64 * 0.37).sin();
                }
            }
            if r == c {
                m = add(&m, &diag(8.0));
            }
            m
        };
        let mut a: BlockBand = BlockBand::new(&rows);
        for r in 0..n {
            for c in rows[r].0..=rows[r].1 {
                a.add(r, c, &blocks(r, c));
            }
        }
        let x: Vec<Vec3> = (0..n).map(|i| Vec3::new(i as f64, (i as f64).cos(), 1.0 - 0.1 * i as f64)).collect();
        let mut b = dense_mul(&rows, &blocks, &x);
        a.factor("test").unwrap();
        a.solve(&mut b);
        for (u, v) in b.iter().zip(&x) {
            assert!((*u - *v).norm() < 1e-10, "{u:?} vs {v:?}");
        }
    }

    #[test]
    fn singular_pivot_is_an_error() {
        let mut a: BlockBand = BlockBand::new(&[(0, 0)]);
        a.add(0, 0, &[[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]);
        assert!(a.factor("x").is_err());
    }

    #[test]
    fn inverse_and_products_agree() {
        let a: Mat3 = [[2.0, 1.0, 0.5], [0.1, 3.0, -1.0], [0.0, 0.4, 1.5]];
        let i = inverse(&a).unwrap();
        let p = mul(&a, &i);
        for r in 0..3 {
            for c in 0..3 {
                assert!((p[r][c] - IDENTITY[r][c]).abs() < 1e-14);
            }
        }
        let t = mul_tn(&a, &a);
        let u = mul(&transpose(&a), &a);
        assert_eq!(t, u);
        let v = Vec3::new(0.3, -0.2, 0.9);
        let x = Vec3::new(3.0, -1.0, 0.5);
        assert!((mat_vec(&skew(v), x) - v.cross(x)).norm() < 1e-15);
        let c = cross_m(v, &a);
        assert_eq!(c, mul(&skew(v), &a));
        assert_eq!(mat_t_vec(&a, v), mat_vec(&transpose(&a), v));
        assert_eq!(scale(&a, 2.0), add(&a, &a));
        assert_eq!(sub(&a, &a), ZERO);
    }
}

//! The band factorisation of the solver: 3×3 block arithmetic and a block-profile LU serving
//! scalar and 3×3-block systems alike.
//!
//! [`Mat3`] is row-major. [`BlockBand`] stores a square matrix of 3×3 blocks whose block row `r`
//! is non-zero only on columns `lo_r ..= hi_r` (a *profile*; `lo_r ≤ r ≤ hi_r`), factors it by
//! block Gaussian elimination without pivoting between block rows (each 3×3 pivot block is
//! inverted whole) and solves in O(Σ profile²): O(n) for banded systems such as B-spline
//! interpolation and the normal equations of a least-squares B-spline fit.
//! [`TwistedBand`] factors a banded matrix from both ends at once, in two independent halves (two
//! threads for the interpolation solver).

use crate::error::{Error, Result};
use crate::threads::join;
use crate::quat::Vec3;
use std::sync::Arc;

pub use crate::Mat3;

pub(crate) const ZERO: Mat3 = [[0.0; 3]; 3];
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
/// its size, `|det| ≤ 1e-15 ‖A‖_F³`, or not finite.
#[inline(always)]
pub(crate) fn inverse(a: &Mat3) -> Option<Mat3> {
    let c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
    let c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
    let c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
    let det = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02;
    // (the Frobenius norm, not the largest entry: no branches in the solvers' loops)
    let f = a.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    // (false for NaN too)
    let regular = det.abs() > 1e-15 * f * f * f && det.abs() > 1e-300 && det.is_finite();
    if !regular {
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
/// [`Block`] its products and sums are single-precision arithmetic, and the pivot inverses are
/// computed in `f64` (so that singular pivots are detected as for [`Mat3`]) and rounded once; a
/// factored [`BlockBand<Mat3f>`] is then the exact factorisation of a matrix within about `1e-6`
/// (relative) of the one assembled. Meant for Newton iteration matrices, where that perturbs the
/// step, not the `f64` residual it is driven by, so the limiting accuracy is unchanged.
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
    /// `self − a·b` (the elimination update).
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
        core::array::from_fn(|r| core::array::from_fn(|c| self[r][0] * o[0][c] + self[r][1] * o[1][c] + self[r][2] * o[2][c]))
    }
    #[inline(always)]
    fn sub(&self, o: &Self) -> Self {
        core::array::from_fn(|r| core::array::from_fn(|c| self[r][c] - o[r][c]))
    }
    #[inline(always)]
    fn add(&self, o: &Self) -> Self {
        core::array::from_fn(|r| core::array::from_fn(|c| self[r][c] + o[r][c]))
    }
    #[inline(always)]
    fn inv(&self) -> Option<Self> {
        // (the entries' sum is finite only if every entry is: the rounded inverse must fit)
        inverse(&widen(self)).map(|i| narrow(&i)).filter(|i| i.iter().flatten().sum::<f32>().is_finite())
    }
    #[inline(always)]
    fn apply(&self, v: Vec3) -> Vec3 {
        mat_vec(&widen(self), v)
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
    /// (shared by matrices of the same profile: see [`BlockBand::zeros_like`])
    lo: Arc<Vec<usize>>,
    /// row `r` is stored at `off[r] .. off[r + 1]` (columns `lo_r ..= hi_r`)
    off: Arc<Vec<usize>>,
    /// the blocks; after factoring, `L` below the diagonal, `U` above it and the inverse pivot
    /// blocks on it (the pivots themselves are not needed again)
    data: Vec<T>,
}

impl<T: Block> BlockBand<T> {
    /// The zero matrix with structural profile `rows[r] = (lo_r, hi_r)`, `lo_r ≤ r ≤ hi_r < n`.
    pub(crate) fn new(rows: &[(usize, usize)]) -> Self {
        Self::from_profile(rows.len(), |r| rows[r])
    }

    /// [`BlockBand::new`] with the profile of `n` rows given row by row.
    fn from_profile(n: usize, rows: impl Fn(usize) -> (usize, usize)) -> Self {
        let mut lo = Vec::with_capacity(n);
        let mut off = Vec::with_capacity(n + 1);
        off.push(0);
        for r in 0..n {
            let (l, h) = rows(r);
            debug_assert!(l <= r && r <= h && h < n);
            // fill-in: the stored extent of the rows it is eliminated against
            let he = (l..r).map(|p: usize| lo[p] + off[p + 1] - off[p] - 1).fold(h, usize::max);
            lo.push(l);
            off.push(off[r] + he - l + 1);
        }
        let total = off[n];
        BlockBand { lo: Arc::new(lo), off: Arc::new(off), data: vec![T::ZERO; total] }
    }

    /// The zero matrix of this one's profile (shared, not copied) with entries of type `U`.
    fn zeros_like<U: Block>(&self) -> BlockBand<U> {
        BlockBand { lo: self.lo.clone(), off: self.off.clone(), data: vec![U::ZERO; self.data.len()] }
    }

    /// Last stored column of row `r`.
    #[inline(always)]
    pub(crate) fn hi(&self, r: usize) -> usize {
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

    /// Row `r`'s stored blocks from its diagonal on (columns `r ..= hi_r`): after
    /// [`BlockBand::factor`], the inverse pivot `D_r⁻¹` and then `U_rc`.
    #[inline]
    pub(crate) fn upper_row(&self, r: usize) -> &[T] {
        &self.data[self.off[r] + r - self.lo[r]..self.off[r + 1]]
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

    /// The product `A x` (before [`BlockBand::factor`]), `x` and the result in matrix order.
    pub(crate) fn mul_vec(&self, x: &[Vec3]) -> Vec<Vec3> {
        debug_assert_eq!(x.len(), self.len());
        (0..self.len())
            .map(|r| {
                let row = &self.data[self.off[r]..self.off[r + 1]];
                row.iter().zip(&x[self.lo[r]..=self.hi(r)]).fold(Vec3::ZERO, |y, (a, v)| y + a.apply(*v))
            })
            .collect()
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
    /// have been factored already, and inverts its pivot.
    #[inline]
    pub(crate) fn factor_row(&mut self, r: usize, what: &'static str) -> Result<()> {
        eliminate_row_in(&self.lo, &self.off, &mut self.data, r, r);
        let piv = &mut self.data[self.off[r] + r - self.lo[r]];
        *piv = piv.inv().ok_or(Error::NoConvergence { what, iterations: 0, residual: f64::NAN })?;
        Ok(())
    }

    /// Row `r`'s stored blocks, zeroed, with its first column.
    fn zeroed_row(&mut self, r: usize) -> (usize, &mut [T]) {
        let row = &mut self.data[self.off[r]..self.off[r + 1]];
        row.iter_mut().for_each(|b| *b = T::ZERO);
        (self.lo[r], row)
    }

    /// Block `(r, c)`, zero outside the stored profile.
    pub(crate) fn get(&self, r: usize, c: usize) -> T {
        if self.contains(r, c) { self.data[self.off[r] + c - self.lo[r]] } else { T::ZERO }
    }

    /// Solves `A x = b` in place after [`BlockBand::factor`].
    pub(crate) fn solve(&self, b: &mut [Vec3]) {
        debug_assert_eq!(b.len(), self.len());
        self.forward::<false>(b, 0);
        self.backward::<false>(b, |_| unreachable!("no corner"));
    }

    /// Forward substitution `x ← L⁻¹ x` over the first `x.len()` rows (factored), and for the
    /// `w` rows after them (eliminated only against those: a [`TwistedBand`] corner) the sums
    /// `Σ_p L_rp x_p` they would subtract. `REV`: row `r`'s entry is `x[x.len() − 1 − r]`.
    fn forward<const REV: bool>(&self, x: &mut [Vec3], w: usize) -> Vec<Vec3> {
        let nt = x.len();
        let at = |r: usize| if REV { nt - 1 - r } else { r };
        let l_times = |r: usize, x: &[Vec3]| {
            let (lo_r, off_r) = (self.lo[r], self.off[r]);
            let mut y = Vec3::ZERO;
            for p in lo_r..r.min(nt) {
                y += self.data[off_r + p - lo_r].apply(x[at(p)]);
            }
            y
        };
        for r in 0..nt {
            let y = l_times(r, x);
            x[at(r)] -= y;
        }
        (nt..nt + w).map(|r| l_times(r, x)).collect()
    }

    /// Back substitution `x ← U⁻¹ x` over the first `x.len()` rows; `corner(k)` is the solution
    /// at column `x.len() + k` (a [`TwistedBand`] corner). `REV` as for [`BlockBand::forward`].
    fn backward<const REV: bool>(&self, x: &mut [Vec3], corner: impl Fn(usize) -> Vec3) {
        let nt = x.len();
        let at = |r: usize| if REV { nt - 1 - r } else { r };
        for r in (0..nt).rev() {
            let (lo_r, hi_r, off_r) = (self.lo[r], self.hi(r), self.off[r]);
            let mut y = x[at(r)];
            for c in r + 1..=hi_r {
                let v = if c < nt { x[at(c)] } else { corner(c - nt) };
                y -= self.data[off_r + c - lo_r].apply(v);
            }
            x[at(r)] = self.data[off_r + r - lo_r].apply(y);
        }
    }
}

impl BlockBand<Mat3> {
    /// `self += other` for a matrix of the same profile (before either is factored).
    pub(crate) fn add_all(&mut self, other: &BlockBand<Mat3>) {
        debug_assert!(self.lo == other.lo && self.off == other.off);
        for (a, b) in self.data.iter_mut().zip(&other.data) {
            *a = add(a, b);
        }
    }

    /// `self + s·other` for a matrix of the same profile (before either is factored).
    pub(crate) fn plus_scaled(&self, other: &BlockBand<Mat3>, s: f64) -> BlockBand<Mat3> {
        debug_assert!(self.lo == other.lo && self.off == other.off);
        let mut out = self.clone();
        for (a, b) in out.data.iter_mut().zip(&other.data) {
            *a = add(a, &scale(b, s));
        }
        out
    }
}

/// A block-banded matrix factored from both ends at once ("twisted"), so that assembly,
/// factorisation and every solve split into two independent halves, run on two threads for large
/// systems.
///
/// Rows split into `T = 0..mid`, a corner `C = mid..mid+w` and `B = mid+w..n`, with `w` the
/// smallest width such that no row of `T` has a column in `B` nor any row of `B` one in `T`. `T`
/// is eliminated downwards (as [`BlockBand::factor`]), `B` upwards (the same on the band
/// reversed), and both leave their Schur complements on the `C × C` corner,
/// `S = A_CC − A_CT A_TT⁻¹ A_TC − A_CB A_BB⁻¹ A_BC`, which is factored last. A solve is both
/// halves' forward substitutions, the corner, both halves' back substitutions. The arithmetic is
/// the same on one thread or two, so the results are bit for bit the same. Systems too small or
/// not banded enough are factored from the top only (`mid = n`, `w = 0`).
#[derive(Clone, Debug)]
pub(crate) struct TwistedBand<T: Block> {
    /// rows and columns `0 .. mid + w`, in order
    top: BlockBand<T>,
    /// rows and columns `mid .. n`, reversed (local index `n − 1 − global`)
    bottom: BlockBand<T>,
    /// the `w × w` corner, dense
    corner: BlockBand<T>,
    mid: usize,
    w: usize,
    par: bool,
}

impl<T: Block + Send + Sync> TwistedBand<T> {
    /// The zero matrix with profile `rows[r] = (lo_r, hi_r)`, `lo_r ≤ r ≤ hi_r < n`, as
    /// [`BlockBand::new`]; its halves on two threads when `par`.
    pub(crate) fn new(rows: &[(usize, usize)], par: bool) -> Self {
        let n = rows.len();
        let (mid, w) = twist_point(rows);
        let (nb, last) = (n - mid, n.saturating_sub(1));
        let corner_row = |r: usize| r >= mid && r < mid + w;
        let (top, bottom) = join(
            par,
            || BlockBand::from_profile(mid + w, |r| if corner_row(r) { (rows[r].0, mid + w - 1) } else { rows[r] }),
            || {
                BlockBand::from_profile(nb, |l| {
                    let (lo, hi) = rows[last - l];
                    (last - hi, if corner_row(last - l) { nb - 1 } else { last - lo })
                })
            },
        );
        let corner = BlockBand::from_profile(w, |_| (0, w - 1));
        TwistedBand { top, bottom, corner, mid, w, par }
    }

    /// The zero matrix of this one's profile (shared, not copied) with entries of type `U`.
    pub(crate) fn zeros_like<U: Block + Send + Sync>(&self) -> TwistedBand<U> {
        let (top, bottom, corner) = (self.top.zeros_like(), self.bottom.zeros_like(), self.corner.zeros_like());
        TwistedBand { top, bottom, corner, mid: self.mid, w: self.w, par: self.par }
    }

    /// Number of block rows.
    pub(crate) fn len(&self) -> usize {
        self.mid + self.bottom.len()
    }

    /// Assembles every row (`fill(r, scratch, row)` adds row `r`'s blocks to the zeroed `row`
    /// and returns `results[r]`, whatever else the caller computes on the way) and factors the
    /// matrix, each row right after it is assembled (while it is in cache). `S` is per-thread
    /// scratch. `Err` names `what` if a pivot block is singular.
    pub(crate) fn assemble_and_factor<S: Default, R: Send>(
        &mut self,
        what: &'static str,
        results: &mut [R],
        fill: impl Fn(usize, &mut S, &mut BandRow<'_, T>) -> R + Sync,
    ) -> Result<()> {
        let (mid, w, n) = (self.mid, self.w, self.len());
        debug_assert_eq!(results.len(), n);
        let last = n.saturating_sub(1);
        let (res_t, rest) = results.split_at_mut(mid);
        let (res_c, res_b) = rest.split_at_mut(w);
        let (top, bottom) = (&mut self.top, &mut self.bottom);
        // The corner rows first: their columns in `T` go to the top, those in `B` to the bottom
        // (whose copy of the corner columns starts at zero).
        let mut s = S::default();
        for (i, res) in res_c.iter_mut().enumerate() {
            let r = mid + i;
            let (lo, a) = top.zeroed_row(r);
            let (lo_l, b) = bottom.zeroed_row(last - r);
            let hi_b = last - lo_l;
            let below = Seg { lo: mid + w, hi: hi_b, at: hi_b, rev: true, blocks: b };
            let mut row = BandRow { segs: [Seg::ahead(lo, a), below] };
            *res = fill(r, &mut s, &mut row);
        }
        let fill = &fill;
        let upper = move || -> Result<()> {
            let mut s = S::default();
            for (r, res) in res_t.iter_mut().enumerate() {
                let (lo, a) = top.zeroed_row(r);
                *res = fill(r, &mut s, &mut BandRow { segs: [Seg::ahead(lo, a), Seg::none()] });
                top.factor_row(r, what)?;
            }
            (mid..mid + w).for_each(|r| eliminate_row_in(&top.lo, &top.off, &mut top.data, r, mid));
            Ok(())
        };
        let lower = move || -> Result<()> {
            let mut s = S::default();
            let nbt = res_b.len();
            for (l, res) in res_b.iter_mut().rev().enumerate() {
                let (lo_l, b) = bottom.zeroed_row(l);
                let hi_g = last - lo_l;
                let seg = Seg { lo: last + 1 - lo_l - b.len(), hi: hi_g, at: hi_g, rev: true, blocks: b };
                *res = fill(last - l, &mut s, &mut BandRow { segs: [seg, Seg::none()] });
                bottom.factor_row(l, what)?;
            }
            (nbt..nbt + w).for_each(|l| eliminate_row_in(&bottom.lo, &bottom.off, &mut bottom.data, l, nbt));
            Ok(())
        };
        let (a, b) = join(self.par, upper, lower);
        a?;
        b?;
        for i in 0..w {
            let (lo, row) = self.corner.zeroed_row(i);
            for (j, blk) in row.iter_mut().enumerate() {
                let (r, c) = (mid + i, mid + lo + j);
                *blk = self.top.get(r, c).add(&self.bottom.get(last - r, last - c));
            }
        }
        self.corner.factor(what)
    }

    /// Solves `A x = b` in place after [`TwistedBand::assemble_and_factor`].
    pub(crate) fn solve(&self, b: &mut [Vec3]) {
        let (mid, w) = (self.mid, self.w);
        debug_assert_eq!(b.len(), self.len());
        let (bt, rest) = b.split_at_mut(mid);
        let (bc, bb) = rest.split_at_mut(w);
        let (from_top, from_bottom) = join(
            self.par,
            || self.top.forward::<false>(bt, w),
            || self.bottom.forward::<true>(bb, w),
        );
        for (i, x) in bc.iter_mut().enumerate() {
            *x -= from_top[i] + from_bottom[w - 1 - i];
        }
        self.corner.solve(bc);
        let bc = &*bc;
        join(
            self.par,
            || self.top.backward::<false>(bt, |k| bc[k]),
            || self.bottom.backward::<true>(bb, |k| bc[w - 1 - k]),
        );
    }
}

/// Where [`TwistedBand`] splits a profile of `n` rows: `(mid, w)`, or `(n, 0)` (no split) for
/// small systems and wide profiles.
fn twist_point(rows: &[(usize, usize)]) -> (usize, usize) {
    let n = rows.len();
    let mid = n / 2;
    if n < 64 {
        return (n, 0);
    }
    // rows above `mid` reach at most column `mid + w − 1`; rows from `mid + w` on start at `mid`
    let w_top = rows[..mid].iter().map(|&(_, hi)| (hi + 1).saturating_sub(mid)).max().unwrap_or(0);
    let w_bottom = rows[mid..].iter().enumerate().filter(|(_, &(lo, _))| lo < mid).map(|(k, _)| k + 1).max().unwrap_or(0);
    let w = w_top.max(w_bottom);
    if w > n / 8 { (n, 0) } else { (mid, w) }
}

/// One block row of a [`TwistedBand`] being assembled: one or two runs of stored blocks.
pub(crate) struct BandRow<'a, T> {
    segs: [Seg<'a, T>; 2],
}

/// Stored blocks of the global columns `lo ..= hi`, column `c` at index `c − at` (or `at − c`
/// when `rev`: a row of the reversed bottom half).
struct Seg<'a, T> {
    lo: usize,
    hi: usize,
    at: usize,
    rev: bool,
    blocks: &'a mut [T],
}

impl<'a, T> Seg<'a, T> {
    /// No columns.
    fn none() -> Self {
        Seg { lo: 1, hi: 0, at: 0, rev: false, blocks: Default::default() }
    }

    /// Blocks of the columns from `lo` on, in order.
    fn ahead(lo: usize, blocks: &'a mut [T]) -> Self {
        Seg { lo, hi: lo + blocks.len() - 1, at: lo, rev: false, blocks }
    }
}

impl<T: Block> BandRow<'_, T> {
    /// Adds `m` to the block in column `c` if it is inside the row's profile (outside it only
    /// zero blocks belong); returns whether it was.
    #[inline]
    pub(crate) fn add(&mut self, c: usize, m: &T) -> bool {
        for s in &mut self.segs {
            if c >= s.lo && c <= s.hi {
                let b = &mut s.blocks[if s.rev { s.at - c } else { c - s.at }];
                *b = b.add(m);
                return true;
            }
        }
        false
    }
}

/// Eliminates row `r` of the raw storage against the rows `p < below` (and `p < r`) of its
/// profile, which must have been factored already: `L_rp = A_rp D_p⁻¹` in place of `A_rp`, and
/// `A_rc −= L_rp U_pc` along the row.
#[inline]
fn eliminate_row_in<T: Block>(lo: &[usize], off: &[usize], data: &mut [T], r: usize, below: usize) {
    let hi = |p: usize| lo[p] + (off[p + 1] - off[p]) - 1;
    let (lo_r, off_r) = (lo[r], off[r]);
    for p in lo_r..r.min(below) {
        let (lo_p, hi_p, off_p) = (lo[p], hi(p), off[p]);
        let lrp = data[off_r + p - lo_r].mul(&data[off_p + p - lo_p]);
        data[off_r + p - lo_r] = lrp;
        for c in p + 1..=hi_p {
            let upc = data[off_p + c - lo_p];
            let d = &mut data[off_r + c - lo_r];
            *d = d.sub_mul(&lrp, &upc);
        }
    }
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

    /// A ragged banded profile (bandwidths varying row by row) and diagonally dominant blocks.
    fn ragged(n: usize) -> Vec<(usize, usize)> {
        (0..n).map(|r| (r.saturating_sub(2 + r % 2), (r + 1 + r % 3).min(n - 1))).collect()
    }

    fn test_block(r: usize, c: usize) -> Mat3 {
        let mut m = ZERO;
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] = ((r * 7 + c * 13 + i * 5 + j * 3) as f64 * 0.37).sin();
            }
        }
        if r == c { add(&m, &diag(8.0)) } else { m }
    }

    fn test_solution(n: usize) -> Vec<Vec3> {
        (0..n).map(|i| Vec3::new(i as f64, (i as f64).cos(), 1.0 - 0.1 * i as f64)).collect()
    }

    #[test]
    fn block_band_solves_a_random_banded_system() {
        let n: usize = 40;
        let rows = ragged(n);
        let mut a: BlockBand = BlockBand::new(&rows);
        for r in 0..n {
            for c in rows[r].0..=rows[r].1 {
                a.add(r, c, &test_block(r, c));
            }
        }
        let x = test_solution(n);
        let mut b = dense_mul(&rows, &test_block, &x);
        a.factor("test").unwrap();
        a.solve(&mut b);
        for (u, v) in b.iter().zip(&x) {
            assert!((*u - *v).norm() < 1e-10, "{u:?} vs {v:?}");
        }
    }

    /// Assembles `blocks` on `rows` into a twisted band (through [`BandRow::add`], which must
    /// accept every block of the profile), factors it and solves for the right-hand side of `x`.
    type Blocks<'a> = &'a (dyn Fn(usize, usize) -> Mat3 + Sync);
    fn twisted_solve(rows: &[(usize, usize)], blocks: Blocks<'_>, par: bool) -> Result<(Vec<Vec3>, Vec<usize>)> {
        let n = rows.len();
        let mut a: TwistedBand<Mat3> = TwistedBand::new(rows, par);
        assert_eq!(a.len(), n);
        let mut seen = vec![usize::MAX; n];
        a.assemble_and_factor("test", &mut seen, |r, _: &mut (), row| {
            for c in rows[r].0..=rows[r].1 {
                assert!(row.add(c, &blocks(r, c)), "block ({r}, {c}) outside the row");
            }
            assert!(!row.add(n + 3, &ZERO));
            r
        })?;
        let mut b = dense_mul(rows, blocks, &test_solution(n));
        a.solve(&mut b);
        Ok((b, seen))
    }

    #[test]
    fn twisted_band_solves_banded_systems_on_one_thread_or_two_alike() {
        let tridiagonal = |n: usize| (0..n).map(|r| (r.saturating_sub(1), (r + 1).min(n - 1))).collect::<Vec<_>>();
        // with a corner row that reaches no further than itself (row `n/2` of the lower band)
        let lower = |n: usize| (0..n).map(|r| (r.saturating_sub(3), r)).collect::<Vec<_>>();
        for rows in [ragged(40), ragged(301), ragged(1000), tridiagonal(64), tridiagonal(999), lower(500)] {
            let n = rows.len();
            let (mid, w) = twist_point(&rows);
            assert!(n < 64 || (mid == n / 2 && w > 0 && w <= 4), "n = {n}: split ({mid}, {w})");
            let (one, seen) = twisted_solve(&rows, &test_block, false).unwrap();
            assert!(seen.iter().enumerate().all(|(r, &s)| s == r), "every row's result in its place");
            for (u, v) in one.iter().zip(&test_solution(n)) {
                assert!((*u - *v).norm() < 1e-9 * (1.0 + v.norm()), "n = {n}: {u:?} vs {v:?}");
            }
            let (two, _) = twisted_solve(&rows, &test_block, true).unwrap();
            let bits = |v: &Vec3| [v.x, v.y, v.z].map(f64::to_bits);
            assert!(one.iter().zip(&two).all(|(u, v)| bits(u) == bits(v)), "n = {n}: two threads differ");
        }
    }

    #[test]
    fn twisted_band_reports_a_singular_pivot_in_either_half_and_in_the_corner() {
        let n = 200;
        let rows = ragged(n);
        let (mid, _) = twist_point(&rows);
        for bad in [10, n - 10, mid] {
            let blocks = |r: usize, c: usize| if r == bad || c == bad { ZERO } else { test_block(r, c) };
            assert!(twisted_solve(&rows, &blocks, false).is_err(), "zero row and column {bad}");
        }
    }

    #[test]
    fn singular_pivot_is_an_error() {
        let mut a: BlockBand = BlockBand::new(&[(0, 0)]);
        a.add(0, 0, &[[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]);
        assert!(a.factor("x").is_err());
    }

    #[test]
    fn inverse_rejects_blocks_singular_relative_to_their_size() {
        let rank2: Mat3 = [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]];
        let near = |e: f64| [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, e]];
        for (a, ok) in [
            (rank2, false),
            (near(1e-16), false),
            (near(1e-13), true),
            (scale(&IDENTITY, 1e-50), true), // small but well conditioned
            (scale(&near(1e-16), 1e10), false),
            (scale(&IDENTITY, f64::NAN), false),
            (scale(&IDENTITY, 1e200), false), // its size overflows
        ] {
            assert_eq!(inverse(&a).is_some(), ok, "{a:?}");
        }
        // single precision: the inverse of a well-conditioned block must also fit
        let tiny: Mat3f = narrow(&scale(&IDENTITY, 1e-39));
        assert!(inverse(&widen(&tiny)).is_some() && tiny.inv().is_none());
        assert!(narrow(&near(1e-3)).inv().is_some());
    }

    #[test]
    fn single_precision_blocks_multiply_and_invert_as_double_to_its_precision() {
        let a: Mat3 = [[2.0, 1.0, 0.5], [0.1, 3.0, -1.0], [0.0, 0.4, 1.5]];
        let b: Mat3 = [[0.3, -1.2, 0.7], [1.1, 0.2, -0.4], [-0.6, 0.9, 2.0]];
        let (af, bf) = (narrow(&a), narrow(&b));
        let close = |x: &Mat3f, y: &Mat3, tol: f64| x.iter().flatten().zip(y.iter().flatten()).all(|(u, v)| (*u as f64 - v).abs() < tol);
        let (wa, wb) = (widen(&af), widen(&bf));
        assert!(close(&af.mul(&bf), &mul(&wa, &wb), 1e-6));
        assert!(close(&af.sub_mul(&af, &bf), &sub(&wa, &mul(&wa, &wb)), 1e-6));
        assert!(close(&af.add(&bf), &add(&wa, &wb), 1e-6));
        assert!(close(&af.inv().unwrap(), &inverse(&wa).unwrap(), 1e-6));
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


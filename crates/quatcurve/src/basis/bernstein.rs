//! Cumulative Bernstein basis (paper eq. 9).

use super::{ActiveSpan, CumulativeBasis, LaneSpans};
use crate::lanes::Lanes;
use crate::error::{check_span, Error, Result};

/// Cumulative Bernstein basis of degree `n` over the time interval `[t0, t1]`:
/// with `u = (t − t0)/(t1 − t0)`,
/// `β̃_{i,n}(u) = Σ_{j=i..n} C(n,j) (1−u)^{n−j} u^j` and `dβ̃_{i,n}/du = n·β_{i−1,n−1}(u)`
/// (time derivatives divide by `(t1 − t0)^k`).
///
/// Evaluation is O(n) per point at most and numerically sound at any degree: the Bernstein
/// weights `β_{j,d}(u)` (`d = n, n−1, n−2, n−3`) are the binomial(d, u) probabilities, computed
/// by the ratio recurrence `β_{j+1}/β_j = (d−j)u / ((j+1)(1−u))` outward from the mode
/// `⌊(d+1)u⌋` (started at 1 there and normalised by their sum at the end, so nothing
/// underflows before it is negligible), and the cumulative values are accumulated from the
/// small end: `β̃_i = Σ_{j≥i} β_j` above the mode, `1 − Σ_{j<i} β_j` at and below it. Weights
/// that underflow to 0 are dropped: by Hoeffding's bound `β_{j,d} ≤ exp(−2(j − du)²/d)`, only
/// `|j − du| ≤ √(372.5·d)` can be non-zero, so at most `2√(372.5 n) + 16` factors are active at
/// a time ([`CumulativeBasis::max_active`]); factors below them have `β̃ = 1` (folded into the
/// prefix), factors above them `β̃ = 0`. Outside `[0, 1]` ([`crate::Extrapolate::Extend`]) the
/// same weights of `p = |u|/(|u| + |1−u|)` are scaled by `(|u| + |1−u|)^d` with the signs of
/// `u^j (1−u)^{d−j}`: the polynomials continue (and grow fast with the degree).
#[derive(Clone, Debug, PartialEq)]
pub struct BernsteinBasis {
    degree: usize,
    t0: f64,
    t1: f64,
    /// Upper bound on the non-zero weights of one Bernstein row (see the type's docs).
    window: usize,
}

impl BernsteinBasis {
    /// Degree `n ≥ 1` over `[t0, t1]`, `t0 < t1`, both finite, with a span `t1 − t0` whose
    /// derivative scale `n/(t1 − t0)` is representable up to its cube (`error::check_span`).
    pub fn new(degree: usize, t0: f64, t1: f64) -> Result<Self> {
        if degree < 1 {
            return Err(Error::OrderOutOfRange { arg: "degree", got: degree, min: 1, max: usize::MAX });
        }
        for (i, v) in [t0, t1].into_iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::NonFinite { arg: "times", index: i });
            }
        }
        if !(t1 > t0) {
            return Err(Error::NotIncreasing { arg: "times", index: 1, strict: true });
        }
        check_span("times", 1, t1 - t0, degree as f64)?;
        let window = (2.0 * (372.5 * degree as f64).sqrt()) as usize + 8;
        Ok(BernsteinBasis { degree, t0, t1, window: window.min(degree + 1) })
    }

    /// The degree `n`.
    pub fn degree(&self) -> usize {
        self.degree
    }
}

/// The non-zero weights `β_{j,d}` of one Bernstein row: `j = lo .. lo + len`.
#[derive(Clone, Copy)]
struct Row {
    lo: usize,
    len: usize,
}

/// Binomial weights `C(d,j) a^j b^{d−j} / (a + b)^d` (`a, b ≥ 0`, `a + b > 0`) into `w`, the
/// ones that do not underflow (at most `w.len()`), by the ratio recurrence outward from the mode
/// and one normalisation (see [`BernsteinBasis`]); returns where they sit and the mode.
fn binomial_row(d: usize, a: f64, b: f64, w: &mut [f64]) -> (Row, usize) {
    let cap = w.len();
    let mode = (((d + 1) as f64 * (a / (a + b))) as usize).min(d);
    w[0] = 1.0;
    // Down from the mode, stored from w[1] on, then reversed.
    let (mut down, mut x, mut j) = (0, 1.0, mode);
    while j > 0 && down + 1 < cap {
        x *= (j as f64 * b) / ((d - j + 1) as f64 * a);
        if !(x > 0.0) {
            break;
        }
        down += 1;
        w[down] = x;
        j -= 1;
    }
    w[..=down].reverse();
    let lo = mode - down;
    let (mut len, mut x, mut j) = (down + 1, 1.0, mode);
    while j < d && len < cap {
        x *= ((d - j) as f64 * a) / ((j + 1) as f64 * b);
        if !(x > 0.0) {
            break;
        }
        w[len] = x;
        len += 1;
        j += 1;
    }
    // Sum from both ends toward the mode (small terms first), then normalise.
    let m = mode - lo;
    let mut s: f64 = w[..m].iter().sum();
    s += w[m..len].iter().rev().sum::<f64>();
    for v in &mut w[..len] {
        *v /= s;
    }
    (Row { lo, len }, mode)
}

impl CumulativeBasis for BernsteinBasis {
    fn num_controls(&self) -> usize {
        self.degree + 1
    }

    fn domain(&self) -> (f64, f64) {
        (self.t0, self.t1)
    }

    fn max_active(&self) -> usize {
        (self.window + 8).min(self.degree)
    }

    fn locate(&self, _t: f64, _hint: usize) -> usize {
        0
    }

    /// The cubic evaluates all lanes together; other degrees lane by lane.
    #[inline(always)]
    fn eval_lanes<const L: usize>(
        &self,
        spans: [usize; L],
        t: Lanes<L>,
        order: usize,
        scalar: &mut [[f64; 4]],
        out: &mut [[Lanes<L>; 4]],
    ) -> LaneSpans<L> {
        if self.degree != 3 {
            return super::eval_lane_by_lane(self, spans, t, order, scalar, out);
        }
        let h = self.t1 - self.t0;
        cubic_rows((t - self.t0) / h, Lanes::splat(h), |r, d, v| out[r][d] = v);
        LaneSpans { first: [1; L], count: 3 }
    }

    fn eval(&self, _span: usize, t: f64, order: usize, out: &mut [[f64; 4]]) -> ActiveSpan {
        let n = self.degree;
        let h = self.t1 - self.t0;
        // No clamp: inside the domain u ∈ [0, 1] already (rounding is monotonic); outside it
        // (Extrapolate::Extend) the polynomials continue.
        let u = (t - self.t0) / h;
        if n == 3 {
            cubic_rows(Lanes([u]), Lanes([h]), |r, d, v| out[r][d] = v.0[0]);
            return ActiveSpan { first: 1, count: 3 };
        }
        let cap = self.window;
        let orders = order.min(3).min(n);
        with_rows(cap, |w| {
            let v = 1.0 - u;
            let inside = (0.0..=1.0).contains(&u);
            let (a, b) = (u.abs(), v.abs());
            // The weights of degree n − k in w[k·cap ..], k = 0..=orders (signed and scaled
            // outside the domain).
            let mut rows = [Row { lo: 0, len: 0 }; 4];
            let mut mode0 = 0;
            for k in 0..=orders {
                let d = n - k;
                let wk = &mut w[k * cap..(k + 1) * cap];
                let (r, mode) = binomial_row(d, a, b, wk);
                rows[k] = r;
                if k == 0 {
                    mode0 = mode;
                }
                if !inside {
                    let s = (a + b).powi(d as i32);
                    for (off, x) in wk[..r.len].iter_mut().enumerate() {
                        let j = r.lo + off;
                        let neg = (u < 0.0 && j % 2 == 1) ^ (v < 0.0 && (d - j) % 2 == 1);
                        *x *= if neg { -s } else { s };
                    }
                }
            }
            let at = |k: usize, j: usize| -> f64 {
                let r = rows[k];
                if j < r.lo || j >= r.lo + r.len { 0.0 } else { w[k * cap + j - r.lo] }
            };
            // Active factors: those whose value is not exactly 1 or 0, widened by 4 each way
            // for the derivative rows (factor i reads row n − k at i − k ..= i − 1) — the same
            // window for every order, so that the orientation is bit-identical whatever order is
            // asked for (a factor with value 1 folded or multiplied in differs by rounding).
            // Derivative weights beyond it are below ~1e-300 relative.
            let r0 = rows[0];
            let first = r0.lo.saturating_sub(3).max(1);
            let last = (r0.lo + r0.len + 3).min(n).min(first + self.max_active() - 1);
            let count = (last + 1).saturating_sub(first);
            // Values: tail sums above the mode, 1 − head sums at and below it.
            let mut tail = 0.0;
            for i in (first.max(mode0 + 1)..=last).rev() {
                tail += at(0, i);
                out[i - first][0] = tail;
            }
            let mut head: f64 = (rows[0].lo..first).map(|j| at(0, j)).sum();
            for i in first..=last.min(mode0) {
                out[i - first][0] = 1.0 - head;
                head += at(0, i);
            }
            let mut scale = 1.0;
            for k in 1..=order.min(3) {
                if k > n {
                    for o in out.iter_mut().take(count) {
                        o[k] = 0.0;
                    }
                    continue;
                }
                scale *= (n + 1 - k) as f64 / h;
                // d^k/du^k β̃_{i,n} = n(n−1)…(n−k+1) Δ^{k−1} applied to β_{·,n−k} at index i−1:
                // k=1: β_{i−1};  k=2: β_{i−2} − β_{i−1};  k=3: β_{i−3} − 2β_{i−2} + β_{i−1}.
                let at = |j: usize, back: usize| if j >= back { at(k, j - back) } else { 0.0 };
                for i in first..=last {
                    let v = match k {
                        1 => at(i, 1),
                        2 => at(i, 2) - at(i, 1),
                        _ => at(i, 3) - 2.0 * at(i, 2) + at(i, 1),
                    };
                    out[i - first][k] = scale * v;
                }
            }
            ActiveSpan { first, count }
        })
    }
}

/// Runs `f` with a zeroed scratch of four Bernstein rows of `cap` weights each; small degrees
/// stay on the stack.
#[inline]
fn with_rows<R>(cap: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    if cap <= 32 {
        f(&mut [0.0; 128][..4 * cap])
    } else {
        f(&mut vec![0.0; 4 * cap])
    }
}

/// The cubic (Bézier and Hermite) cumulative Bernstein rows in closed form at `u ∈ [0, 1]` of a
/// span of length `h` (lane by lane), handed to `put(j, d, value)`:
/// `[B̃_j, dB̃_j/dt, d²B̃_j/dt², d³B̃_j/dt³]` for `j = 1, 2, 3` (rows 0, 1, 2).
#[inline(always)]
pub(super) fn cubic_rows<const L: usize>(u: Lanes<L>, h: Lanes<L>, mut put: impl FnMut(usize, usize, Lanes<L>)) {
    let v = 1.0 - u;
    let s = 1.0 / h;
    let rows = [
        [1.0 - v * v * v, 3.0 * v * v * s, -6.0 * v * s * s, 6.0 * s * s * s],
        [u * u * (3.0 - 2.0 * u), 6.0 * u * v * s, (6.0 - 12.0 * u) * s * s, -12.0 * s * s * s],
        [u * u * u, 3.0 * u * u * s, 6.0 * u * s * s, 6.0 * s * s * s],
    ];
    for (j, row) in rows.into_iter().enumerate() {
        for (d, x) in row.into_iter().enumerate() {
            put(j, d, x);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binom(n: usize, k: usize) -> f64 {
        (0..k).fold(1.0, |acc, j| acc * (n - j) as f64 / (j + 1) as f64)
    }

    /// All `n` factor rows at `t` (the window expanded: 1 before it, 0 after it).
    fn full_rows(b: &BernsteinBasis, t: f64) -> Vec<[f64; 4]> {
        let mut w = vec![[0.0; 4]; b.max_active()];
        let a = b.eval(0, t, 3, &mut w);
        (1..=b.degree())
            .map(|i| {
                if i < a.first {
                    [1.0, 0.0, 0.0, 0.0]
                } else if i >= a.first + a.count {
                    [0.0; 4]
                } else {
                    w[i - a.first]
                }
            })
            .collect()
    }

    /// Direct sum of eq. 9.
    fn cumulative_direct(n: usize, i: usize, u: f64) -> f64 {
        (i..=n).map(|j| binom(n, j) * (1.0 - u).powi((n - j) as i32) * u.powi(j as i32)).sum()
    }

    #[test]
    fn values_and_derivatives_match_direct_sums() {
        for n in 1..=7 {
            let b = BernsteinBasis::new(n, 1.0, 3.0).unwrap();
            for &t in &[1.0, 1.3, 2.0, 2.71, 3.0] {
                let out = full_rows(&b, t);
                let u = (t - 1.0) / 2.0;
                for i in 1..=n {
                    let f = |u: f64| cumulative_direct(n, i, u);
                    assert!((out[i - 1][0] - f(u)).abs() < 1e-14);
                    // central differences in t (h = 2 → du/dt = 1/2)
                    let e = 1e-4;
                    let g = |t: f64| f((t - 1.0) / 2.0);
                    let d1 = (g(t + e) - g(t - e)) / (2.0 * e);
                    let d2 = (g(t + e) - 2.0 * g(t) + g(t - e)) / (e * e);
                    assert!((out[i - 1][1] - d1).abs() < 1e-7, "n={n} i={i} t={t}");
                    assert!((out[i - 1][2] - d2).abs() < 1e-5, "n={n} i={i} t={t}");
                }
            }
        }
    }

    #[test]
    fn third_derivative_by_differences() {
        for n in [2, 3, 4, 6] {
            let b = BernsteinBasis::new(n, 0.0, 1.0).unwrap();
            let (t, e) = (0.37, 1e-5);
            let (o, lo, hi) = (full_rows(&b, t), full_rows(&b, t - e), full_rows(&b, t + e));
            for i in 0..n {
                let d3 = (hi[i][2] - lo[i][2]) / (2.0 * e);
                assert!((o[i][3] - d3).abs() < 1e-6, "n={n} i={i}: {} vs {d3}", o[i][3]);
            }
        }
    }

    /// The previous evaluation (de Casteljau's triangle, O(n²) per point): rows
    /// `[β̃, dβ̃/dt, d²β̃/dt², d³β̃/dt³]` of factors 1..=n, the reference at moderate degree.
    fn de_casteljau_rows(n: usize, t0: f64, t1: f64, t: f64) -> Vec<[f64; 4]> {
        fn row(d: usize, u: f64) -> Vec<f64> {
            let (v, mut r) = (1.0 - u, vec![0.0; d + 1]);
            r[0] = 1.0;
            for m in 1..=d {
                let mut prev = 0.0;
                for j in 0..m {
                    let cur = r[j];
                    r[j] = v * cur + u * prev;
                    prev = cur;
                }
                r[m] = u * prev;
            }
            r
        }
        let (h, u) = (t1 - t0, (t - t0) / (t1 - t0));
        let mut out = vec![[0.0; 4]; n];
        let r = row(n, u);
        let mut acc = 0.0;
        for i in (1..=n).rev() {
            acc += r[i];
            out[i - 1][0] = acc;
        }
        let mut scale = 1.0;
        for k in 1..=3.min(n) {
            scale *= (n + 1 - k) as f64 / h;
            let r = row(n - k, u);
            let at = |j: isize| if j >= 0 && (j as usize) <= n - k { r[j as usize] } else { 0.0 };
            for i in 1..=n as isize {
                let v = match k {
                    1 => at(i - 1),
                    2 => at(i - 2) - at(i - 1),
                    _ => at(i - 3) - 2.0 * at(i - 2) + at(i - 1),
                };
                out[i as usize - 1][k] = scale * v;
            }
        }
        out
    }

    /// The window form against the de Casteljau rows for degrees 1..=80 at times across the
    /// domain (ends, near the ends, interior) and slightly outside it: values agree to 4e-15
    /// absolute (they lie in [0, 1]), the k-th derivatives to 4e-15 · (n/h)^k · max(1, n^(k/2)/…)
    /// — stated as 1e-13 relative to the row's largest k-th derivative.
    #[test]
    fn window_rows_match_de_casteljau_at_moderate_degree() {
        let mut worst = [0.0f64; 4];
        for n in (1..=80).filter(|&n| n != 3) {
            let b = BernsteinBasis::new(n, -1.0, 2.0).unwrap();
            for &t in &[-1.0, -1.0 + 1e-9, -0.7, 0.0, 0.5, 1.234, 2.0 - 1e-12, 2.0, -1.05, 2.05] {
                let r = de_casteljau_rows(n, -1.0, 2.0, t);
                let mine_rows = full_rows(&b, t);
                for k in 0..4 {
                    let big = r.iter().map(|x| x[k].abs()).fold(1e-300, f64::max);
                    for i in 1..=n {
                        let mine = mine_rows[i - 1][k];
                        let err = (mine - r[i - 1][k]).abs() / if k == 0 { 1.0 } else { big };
                        worst[k] = worst[k].max(err);
                        assert!(err < 1e-13, "n={n} t={t} i={i} k={k}: {mine} vs {}", r[i - 1][k]);
                    }
                }
            }
        }
        eprintln!("worst differences (value abs, derivatives rel. to row max): {worst:?}");
    }

    /// Degree 30,000: finite rows, values non-increasing in [0, 1], a window far narrower than
    /// the degree, and the first derivatives summing to the derivative of Σβ̃ = Σ_j j β_j = n·u
    /// (d/dt Σ_i β̃_i = n/h).
    #[test]
    fn degree_30000_rows_are_finite_and_consistent() {
        let n = 30_000;
        let b = BernsteinBasis::new(n, 0.0, 1.0).unwrap();
        assert!(b.max_active() < 7000);
        let mut out = vec![[0.0; 4]; b.max_active()];
        for &u in &[0.0, 1e-300, 1e-6, 0.3, 0.5, 0.999, 1.0] {
            let a = b.eval(0, u, 3, &mut out);
            let rows = &out[..a.count];
            assert!(rows.iter().all(|r| r.iter().all(|x| x.is_finite())), "u={u}");
            assert!(rows.iter().all(|r| (0.0..=1.0).contains(&r[0])));
            assert!(rows.windows(2).all(|w| w[1][0] <= w[0][0] + 1e-15), "u={u}");
            // Σ_i β̃_i = n·u: the folded ones count 1 each.
            let total = (a.first - 1) as f64 + rows.iter().map(|r| r[0]).sum::<f64>();
            assert!((total - n as f64 * u).abs() < 1e-9 * n as f64, "u={u}: {total}");
            let d1: f64 = rows.iter().map(|r| r[1]).sum();
            assert!((d1 - n as f64).abs() < 1e-9 * n as f64, "u={u}: {d1}");
        }
    }

    #[test]
    fn rejects_bad_arguments() {
        assert!(matches!(BernsteinBasis::new(0, 0.0, 1.0), Err(Error::OrderOutOfRange { .. })));
        assert!(matches!(BernsteinBasis::new(3, 1.0, 1.0), Err(Error::NotIncreasing { .. })));
        assert!(matches!(BernsteinBasis::new(3, f64::NAN, 1.0), Err(Error::NonFinite { index: 0, .. })));
        // spans whose reciprocal (cubed) overflows, or whose length overflows
        assert!(matches!(BernsteinBasis::new(2, 0.0, 1e-300), Err(Error::InvalidValue { arg: "times", index: Some(1), .. })));
        assert!(matches!(BernsteinBasis::new(2, -1e308, 1e308), Err(Error::InvalidValue { arg: "times", index: Some(1), .. })));
        assert!(BernsteinBasis::new(2, 0.0, 1e-100).is_ok());
    }
}

//! Cumulative Bernstein basis (paper eq. 9).

use super::{ActiveSpan, CumulativeBasis};
use crate::error::{Error, Result};

/// Cumulative Bernstein basis of degree `n` over the time interval `[t0, t1]`:
/// with `u = (t − t0)/(t1 − t0)`,
/// `β̃_{i,n}(u) = Σ_{j=i..n} C(n,j) (1−u)^{n−j} u^j` and `dβ̃_{i,n}/du = n·β_{i−1,n−1}(u)`
/// (time derivatives divide by `(t1 − t0)^k`). All `n` factors are active on the whole interval.
#[derive(Clone, Debug, PartialEq)]
pub struct BernsteinBasis {
    degree: usize,
    t0: f64,
    t1: f64,
}

impl BernsteinBasis {
    /// Degree `n ≥ 1` over `[t0, t1]`, `t0 < t1`, both finite.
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
        Ok(BernsteinBasis { degree, t0, t1 })
    }

    /// The degree `n`.
    pub fn degree(&self) -> usize {
        self.degree
    }
}

/// Bernstein polynomials `β_{j,d}(u)` for `j = 0..=d`, written into `row[..=d]`.
#[inline]
fn bernstein_row(d: usize, u: f64, row: &mut [f64]) {
    // de Casteljau's triangle: β_{j,d} = (1−u) β_{j,d−1} + u β_{j−1,d−1}.
    let v = 1.0 - u;
    row[0] = 1.0;
    for m in 1..=d {
        let mut prev = 0.0;
        for j in 0..m {
            let cur = row[j];
            row[j] = v * cur + u * prev;
            prev = cur;
        }
        row[m] = u * prev;
    }
}

impl CumulativeBasis for BernsteinBasis {
    fn num_controls(&self) -> usize {
        self.degree + 1
    }

    fn domain(&self) -> (f64, f64) {
        (self.t0, self.t1)
    }

    fn max_active(&self) -> usize {
        self.degree
    }

    fn locate(&self, _t: f64, _hint: usize) -> usize {
        0
    }

    fn eval(&self, _span: usize, t: f64, order: usize, out: &mut [[f64; 4]]) -> ActiveSpan {
        let n = self.degree;
        let h = self.t1 - self.t0;
        // No clamp: inside the domain u ∈ [0, 1] already (rounding is monotonic); outside it
        // (Extrapolate::Extend) the polynomials continue.
        let u = (t - self.t0) / h;
        if n == 3 {
            cubic_rows(u, h, out);
            return ActiveSpan { first: 1, count: 3 };
        }
        // Cumulative values: suffix sums of β_{j,n}.
        let mut row = vec_or_stack(n + 1);
        bernstein_row(n, u, &mut row);
        let mut acc = 0.0;
        for i in (1..=n).rev() {
            acc += row[i];
            out[i - 1][0] = acc;
        }
        // k-th derivative of β̃_{i,n} = n!/(n−k)! Σ_m (−1)^m C(k−1, m) β_{i−1−(k−1)+m... } written as
        // finite differences of lower-degree Bernstein rows.
        let mut scale = 1.0;
        for k in 1..=order.min(3) {
            if k > n {
                for o in out.iter_mut().take(n) {
                    o[k] = 0.0;
                }
                continue;
            }
            scale *= (n + 1 - k) as f64 / h;
            let d = n - k;
            bernstein_row(d, u, &mut row);
            // d^k/du^k β̃_{i,n} = n(n−1)…(n−k+1) Δ^{k−1} applied to β_{·,n−k} at index i−1:
            // k=1: β_{i−1};  k=2: β_{i−2} − β_{i−1};  k=3: β_{i−3} − 2β_{i−2} + β_{i−1}.
            let at = |j: isize| if j >= 0 && (j as usize) <= d { row[j as usize] } else { 0.0 };
            for i in 1..=n {
                let i = i as isize;
                let v = match k {
                    1 => at(i - 1),
                    2 => at(i - 2) - at(i - 1),
                    _ => at(i - 3) - 2.0 * at(i - 2) + at(i - 1),
                };
                out[i as usize - 1][k] = scale * v;
            }
        }
        ActiveSpan { first: 1, count: n }
    }
}

/// Scratch row for Bernstein values; degree ≤ 31 stays on the stack.
#[inline]
fn vec_or_stack(len: usize) -> Scratch {
    if len <= 32 {
        Scratch::Stack([0.0; 32])
    } else {
        Scratch::Heap(vec![0.0; len])
    }
}

enum Scratch {
    Stack([f64; 32]),
    Heap(Vec<f64>),
}

impl core::ops::Deref for Scratch {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        match self {
            Scratch::Stack(a) => a,
            Scratch::Heap(v) => v,
        }
    }
}
impl core::ops::DerefMut for Scratch {
    fn deref_mut(&mut self) -> &mut [f64] {
        match self {
            Scratch::Stack(a) => a,
            Scratch::Heap(v) => v,
        }
    }
}

/// The cubic (Bézier and Hermite) cumulative Bernstein rows in closed form at `u ∈ [0, 1]` of a
/// span of length `h`: `[B̃_j, dB̃_j/dt, d²B̃_j/dt², d³B̃_j/dt³]` for `j = 1, 2, 3`.
#[inline]
pub(super) fn cubic_rows(u: f64, h: f64, out: &mut [[f64; 4]]) {
    let v = 1.0 - u;
    let s = 1.0 / h;
    out[0] = [1.0 - v * v * v, 3.0 * v * v * s, -6.0 * v * s * s, 6.0 * s * s * s];
    out[1] = [u * u * (3.0 - 2.0 * u), 6.0 * u * v * s, (6.0 - 12.0 * u) * s * s, -12.0 * s * s * s];
    out[2] = [u * u * u, 3.0 * u * u * s, 6.0 * u * s * s, 6.0 * s * s * s];
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binom(n: usize, k: usize) -> f64 {
        (0..k).fold(1.0, |acc, j| acc * (n - j) as f64 / (j + 1) as f64)
    }

    /// Direct sum of eq. 9.
    fn cumulative_direct(n: usize, i: usize, u: f64) -> f64 {
        (i..=n).map(|j| binom(n, j) * (1.0 - u).powi((n - j) as i32) * u.powi(j as i32)).sum()
    }

    #[test]
    fn values_and_derivatives_match_direct_sums() {
        for n in 1..=7 {
            let b = BernsteinBasis::new(n, 1.0, 3.0).unwrap();
            let mut out = vec![[0.0; 4]; n];
            for &t in &[1.0, 1.3, 2.0, 2.71, 3.0] {
                b.eval(0, t, 3, &mut out);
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
            let mut o = vec![[0.0; 4]; n];
            let mut lo = vec![[0.0; 4]; n];
            let mut hi = vec![[0.0; 4]; n];
            let (t, e) = (0.37, 1e-5);
            b.eval(0, t, 3, &mut o);
            b.eval(0, t - e, 3, &mut lo);
            b.eval(0, t + e, 3, &mut hi);
            for i in 0..n {
                let d3 = (hi[i][2] - lo[i][2]) / (2.0 * e);
                assert!((o[i][3] - d3).abs() < 1e-6, "n={n} i={i}: {} vs {d3}", o[i][3]);
            }
        }
    }

    #[test]
    fn rejects_bad_arguments() {
        assert!(matches!(BernsteinBasis::new(0, 0.0, 1.0), Err(Error::OrderOutOfRange { .. })));
        assert!(matches!(BernsteinBasis::new(3, 1.0, 1.0), Err(Error::NotIncreasing { .. })));
        assert!(matches!(BernsteinBasis::new(3, f64::NAN, 1.0), Err(Error::NonFinite { index: 0, .. })));
    }
}

//! Piecewise cubic Bernstein basis on keyframe intervals (the basis of [`crate::HermiteSpline`]).

use super::{ActiveSpan, CumulativeBasis, LaneSpans};
use crate::lanes::Lanes;
use crate::error::{check_range, check_span, check_times, Error, Result};

/// Cumulative cubic Bernstein basis on each interval `[t_i, t_{i+1}]` of the keyframe times
/// `t_0 < … < t_m`, three factors per interval: `3m + 1` control rotations (control `3i` sits at
/// `t_i`). On interval `i` with `u = (t − t_i)/h_i`, factors `3i+1, 3i+2, 3i+3` have
/// `β̃_1 = 1 − (1−u)³`, `β̃_2 = 3u² − 2u³`, `β̃_3 = u³` (time derivatives divide by `h_i^k`);
/// earlier factors are 1, later ones 0.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseHermiteBasis {
    times: Vec<f64>,
}

impl PiecewiseHermiteBasis {
    /// At least two finite, strictly increasing times.
    pub fn new(times: &[f64]) -> Result<Self> {
        if times.len() < 2 {
            return Err(Error::TooFew { arg: "times", got: times.len(), need: 2 });
        }
        check_times("times", times, true)?;
        check_range("times", times.len() - 1, times[times.len() - 1] - times[0])?;
        for i in 1..times.len() {
            check_span("times", i, times[i] - times[i - 1], 3.0)?;
        }
        Ok(PiecewiseHermiteBasis { times: times.to_vec() })
    }

    /// The keyframe times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
}

impl PiecewiseHermiteBasis {
    /// The rows at `t` lane by lane (each lane on its own interval `spans[l]`), handed to
    /// `put(row, d, value)`.
    #[inline(always)]
    fn eval_lanes_with<const L: usize>(
        &self,
        spans: [usize; L],
        t: Lanes<L>,
        _order: usize,
        put: impl FnMut(usize, usize, Lanes<L>),
    ) -> LaneSpans<L> {
        let t0 = Lanes::from_fn(|l| self.times[spans[l]]);
        let h = Lanes::from_fn(|l| self.times[spans[l] + 1]) - t0;
        // No clamp: u ∈ [0, 1] on the span (monotonic rounding); beyond the end spans
        // (Extrapolate::Extend) the cubic continues.
        super::bernstein::cubic_rows((t - t0) / h, h, put);
        LaneSpans { first: spans.map(|s| 3 * s + 1), count: 3 }
    }
}

impl CumulativeBasis for PiecewiseHermiteBasis {
    fn breakpoints(&self) -> Vec<f64> {
        self.times.clone()
    }

    fn num_controls(&self) -> usize {
        3 * (self.times.len() - 1) + 1
    }

    fn domain(&self) -> (f64, f64) {
        (self.times[0], self.times[self.times.len() - 1])
    }

    fn max_active(&self) -> usize {
        3
    }

    fn locate(&self, t: f64, hint: usize) -> usize {
        super::locate_segment(&self.times, t, hint)
    }

    fn eval(&self, span: usize, t: f64, order: usize, out: &mut [[f64; 4]]) -> ActiveSpan {
        let w = self.eval_lanes_with([span], Lanes([t]), order, |r, d, v| out[r][d] = v.0[0]);
        ActiveSpan { first: w.first[0], count: w.count }
    }

    #[inline(always)]
    fn eval_lanes<const L: usize>(
        &self,
        spans: [usize; L],
        t: Lanes<L>,
        order: usize,
        _scalar: &mut [[f64; 4]],
        out: &mut [[Lanes<L>; 4]],
    ) -> LaneSpans<L> {
        self.eval_lanes_with(spans, t, order, |r, d, v| out[r][d] = v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_and_values() {
        let b = PiecewiseHermiteBasis::new(&[0.0, 1.0, 3.0, 3.5]).unwrap();
        assert_eq!(b.num_controls(), 10);
        assert_eq!(b.domain(), (0.0, 3.5));
        for (t, want) in [(0.0, 0), (0.99, 0), (1.0, 1), (2.9, 1), (3.0, 2), (3.5, 2)] {
            assert_eq!(b.locate(t, 0), want, "t={t}");
            assert_eq!(b.locate(t, 2), want, "t={t}");
        }
        let mut out = [[0.0; 4]; 3];
        let sp = b.eval(1, 2.0, 3, &mut out);
        assert_eq!(sp, ActiveSpan { first: 4, count: 3 });
        // u = 0.5, h = 2: β̃ = [7/8, 1/2, 1/8], dβ̃/dt = [3/4·1/2, 3/2·1/2, 3/4·1/2]
        let want = [[0.875, 0.375], [0.5, 0.75], [0.125, 0.375]];
        for (o, w) in out.iter().zip(want) {
            assert!((o[0] - w[0]).abs() < 1e-15 && (o[1] - w[1]).abs() < 1e-15);
        }
        // finite-difference check of the derivatives
        let mut p = [[0.0; 4]; 3];
        let mut m = [[0.0; 4]; 3];
        b.eval(1, 2.0 + 1e-6, 3, &mut p);
        b.eval(1, 2.0 - 1e-6, 3, &mut m);
        for j in 0..3 {
            for d in 0..3 {
                let fd = (p[j][d] - m[j][d]) / 2e-6;
                assert!((fd - out[j][d + 1]).abs() < 1e-6, "j={j} d={d}");
            }
        }
        assert!(PiecewiseHermiteBasis::new(&[0.0]).is_err());
        assert!(PiecewiseHermiteBasis::new(&[0.0, 0.0]).is_err());
    }
}

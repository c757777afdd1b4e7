//! Cumulative bases `B̃_i(t) = Σ_{j≥i} B_j(t)` (Kim, Kim & Shin 1995, §4.2).
//!
//! A [`CumulativeBasis`] tells the engine, for a time `t`, which factors of the product
//! `q_0 · Π_{i=1..n} exp(ω_i B̃_i(t))` are *active* (`0 < B̃_i(t) < 1` somewhere on the span) and
//! their values with the first three time derivatives. Factors before the active window have
//! `B̃_i = 1` and fold into the stored control rotation `q_{first−1}`; factors after it are 0.
//!
//! Implementing the trait for a basis of your own is all it takes to get a quaternion curve with
//! exact angular velocity, acceleration and jerk. Here is the uniform Catmull-Rom basis, which
//! gives a C¹ curve through every control rotation `q_1 .. q_{n−1}` at `t = 0, 1, …` (the first and
//! last control rotations only shape the ends):
//!
//! ```
//! use quatcurve::{CumulativeBasis, CumulativeCurve, Curve, Quat, Vec3, ActiveSpan};
//!
//! /// Uniform Catmull-Rom: on span `s` (t = s + u), control points s..s+3 with weights
//! /// B = ½[−u+2u²−u³, 2−5u²+3u³, u+4u²−3u³, −u²+u³].
//! struct CatmullRom { n: usize } // n + 1 control rotations, domain [0, n − 2]
//!
//! impl CumulativeBasis for CatmullRom {
//!     fn num_controls(&self) -> usize { self.n + 1 }
//!     fn domain(&self) -> (f64, f64) { (0.0, (self.n - 2) as f64) }
//!     fn max_active(&self) -> usize { 3 }
//!     fn locate(&self, t: f64, _hint: usize) -> usize {
//!         (t.floor().max(0.0) as usize).min(self.n - 3)
//!     }
//!     fn eval(&self, span: usize, t: f64, _order: usize, out: &mut [[f64; 4]]) -> ActiveSpan {
//!         let u = t - span as f64;
//!         // Cumulative sums of the weights of control points 3, 2..3, 1..3 (polynomials in u).
//!         let b3 = [0.0, 0.0, -0.5, 0.5];           // −u²/2 + u³/2
//!         let b2 = [0.0, 0.5, 1.5, -1.0];           // b3 + (u + 4u² − 3u³)/2
//!         let b1 = [1.0, 0.5, -1.0, 0.5];           // b2 + (2 − 5u² + 3u³)/2
//!         for (o, c) in out.iter_mut().zip([b1, b2, b3]) {
//!             *o = [
//!                 c[0] + u * (c[1] + u * (c[2] + u * c[3])),
//!                 c[1] + u * (2.0 * c[2] + 3.0 * u * c[3]),
//!                 2.0 * c[2] + 6.0 * u * c[3],
//!                 6.0 * c[3],
//!             ];
//!         }
//!         ActiveSpan { first: span + 1, count: 3 }
//!     }
//! }
//!
//! let rots: Vec<Quat> = (0..6)
//!     .map(|i| Quat::from_rotation_vector(Vec3::new(0.3 * i as f64, 0.1 * (i * i) as f64, 0.0)))
//!     .collect();
//! let curve = CumulativeCurve::from_rotations(CatmullRom { n: 5 }, &rots, Default::default()).unwrap();
//! // Interpolates q_1 at t = 0 and q_2 at t = 1 (up to the sign chosen for the short way).
//! assert!(curve.eval(0.0).unwrap().dot(rots[1]).abs() > 1.0 - 1e-12);
//! assert!(curve.eval(1.0).unwrap().dot(rots[2]).abs() > 1.0 - 1e-12);
//! let k = curve.kinematics(0.5, 2).unwrap();
//! assert!(k.omega.norm() > 0.0);
//! ```

mod bernstein;
mod bspline;
pub(crate) mod phantoms;
mod piecewise_hermite;

pub use bernstein::BernsteinBasis;
pub use bspline::{KnotBasis, UniformBasis};
pub use piecewise_hermite::PiecewiseHermiteBasis;

use crate::lanes::Lanes;

/// The scratch tiers, written out at the call site: `scratch_tiers!(m, |rows| body)` evaluates
/// `body` with `rows` a zeroed scratch of at least `m` basis rows `[B̃, dB̃/dt, d²B̃/dt², d³B̃/dt³]`
/// — on the stack, sized to the basis (4 or 16 rows: the zeroing shows up in profiles otherwise),
/// on the heap only beyond 16; `scratch_tiers!(m, fill, |rows, extra| body)` adds a second
/// scratch of as many copies of `fill` (per-factor state such as the Jacobians'). The one home
/// of these tiers. A macro rather than a closure: through a closure the engine's batch loops
/// ran ~30% more instructions per point (the closure body was not inlined).
macro_rules! scratch_tiers {
    ($m:expr, |$rows:ident| $body:expr) => {{
        let m: usize = $m;
        if m <= 4 {
            let $rows: &mut [[f64; 4]] = &mut [[0.0f64; 4]; 4];
            $body
        } else if m <= 16 {
            let $rows: &mut [[f64; 4]] = &mut [[0.0f64; 4]; 16];
            $body
        } else {
            let $rows: &mut [[f64; 4]] = &mut vec![[0.0f64; 4]; m];
            $body
        }
    }};
    ($m:expr, $fill:expr, |$rows:ident, $extra:ident| $body:expr) => {{
        let m: usize = $m;
        let fill = $fill;
        if m <= 4 {
            let ($rows, $extra): (&mut [[f64; 4]], &mut [_]) = (&mut [[0.0f64; 4]; 4], &mut [fill; 4]);
            $body
        } else if m <= 16 {
            let ($rows, $extra): (&mut [[f64; 4]], &mut [_]) = (&mut [[0.0f64; 4]; 16], &mut [fill; 16]);
            $body
        } else {
            let ($rows, $extra): (&mut [[f64; 4]], &mut [_]) = (&mut vec![[0.0f64; 4]; m], &mut vec![fill; m]);
            $body
        }
    }};
}
pub(crate) use scratch_tiers;

/// Runs `f` with a zeroed scratch of at least `m` basis rows (the tiers of [`scratch_tiers`]).
#[inline(always)]
pub(crate) fn with_scratch<R>(m: usize, f: impl FnOnce(&mut [[f64; 4]]) -> R) -> R {
    scratch_tiers!(m, |rows| f(rows))
}

/// The dense cumulative rows `[B̃_0(t), …, B̃_n(t)]` of `basis` at every time of `ts` (argument
/// `arg`), row-major, `ts.len() × num_controls` numbers: `B̃_j = 1` for the controls before the
/// active ones (`B̃_0 = 1` always), the basis values on the active ones, 0 after them. A time
/// outside the domain is [`crate::Error::OutOfDomain`] naming its index.
pub fn dense_cumulative_values<B: CumulativeBasis + ?Sized>(basis: &B, arg: &'static str, ts: &[f64]) -> crate::Result<Vec<f64>> {
    let n = basis.num_controls();
    let (start, end) = basis.domain();
    let len = ts.len().checked_mul(n).ok_or(crate::Error::OutOfMemory { arg: "t", bytes: usize::MAX })?;
    let mut out = crate::error::try_vec(arg, len, 0.0)?;
    let mut buf = vec![[0.0f64; 4]; basis.max_active().max(1)];
    let mut hint = 0;
    for (i, (&t, row)) in ts.iter().zip(out.chunks_mut(n.max(1))).enumerate() {
        if !(t >= start && t <= end) {
            return Err(crate::Error::OutOfDomain { arg, index: i, t, start, end });
        }
        hint = basis.locate(t, hint);
        let a = basis.eval(hint, t, 0, &mut buf);
        row[..a.first].fill(1.0);
        for (r, b) in row[a.first..a.first + a.count].iter_mut().zip(&buf) {
            *r = b[0];
        }
    }
    Ok(out)
}

/// The window of active factors returned by [`CumulativeBasis::eval`]: factors
/// `first .. first + count` (1-based factor indices, `first ≥ 1`). Factors `i < first` have
/// `B̃_i(t) = 1`; factors `i ≥ first + count` have `B̃_i(t) = 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ActiveSpan {
    /// Index of the first active factor (`≥ 1`); `q_{first−1}` is the stored prefix.
    pub first: usize,
    /// Number of active factors.
    pub count: usize,
}

/// The active windows of `L` times at once, from [`CumulativeBasis::eval_lanes`]: lane `l`'s
/// factors are `first[l] .. first[l] + count`. A lane whose own window is shorter has zero rows
/// after it (factors `exp(0) = 1` that change nothing, exactly).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LaneSpans<const L: usize> {
    /// Index of each lane's first active factor (`≥ 1`).
    pub first: [usize; L],
    /// Number of rows, the same for every lane.
    pub count: usize,
}

/// [`CumulativeBasis::eval_lanes`] one lane at a time through [`CumulativeBasis::eval`] (into
/// `scalar`, at least `max_active()` rows), transposed into `out`: the default, for bases that
/// have no lane form of their own.
#[inline(always)]
pub fn eval_lane_by_lane<B: CumulativeBasis + ?Sized, const L: usize>(
    basis: &B,
    spans: [usize; L],
    t: Lanes<L>,
    order: usize,
    scalar: &mut [[f64; 4]],
    out: &mut [[Lanes<L>; 4]],
) -> LaneSpans<L> {
    let rows = basis.max_active().min(out.len());
    let mut spans_out = LaneSpans { first: [1; L], count: 0 };
    for l in 0..L {
        let a = basis.eval(spans[l], t.0[l], order, scalar);
        spans_out.first[l] = a.first;
        spans_out.count = spans_out.count.max(a.count);
        for (j, row) in out[..rows].iter_mut().enumerate() {
            for d in 0..4 {
                row[d].0[l] = if j < a.count { scalar[j][d] } else { 0.0 };
            }
        }
    }
    spans_out
}

/// A cumulative basis over a time domain. See the [module docs](self) for a user-defined example.
pub trait CumulativeBasis {
    /// Number of control rotations `n + 1` (the curve has factors `ω_1 .. ω_n`).
    fn num_controls(&self) -> usize;

    /// The time domain `(t_start, t_end)` in the user's time units.
    fn domain(&self) -> (f64, f64);

    /// Upper bound on `count` of any [`ActiveSpan`] this basis returns.
    fn max_active(&self) -> usize;

    /// The span containing `t` (`t` within the domain). `hint` is a span returned before; a
    /// basis with many spans starts its search there, so sorted batches cost amortised O(1).
    /// Under [`crate::Extrapolate::Extend`] `t` may lie outside the domain: return the nearer
    /// end span (every basis of the crate does).
    fn locate(&self, t: f64, hint: usize) -> usize;

    /// For `t` in span `span`, writes `out[j] = [B̃, dB̃/dt, d²B̃/dt², d³B̃/dt³]` of factor
    /// `first + j` for `j < count`, and returns the window. Derivatives above `order` may be left
    /// unset. Derivatives are with respect to the user's time (units 1/time^k).
    /// `out.len() ≥ max_active()`. Under [`crate::Extrapolate::Extend`] `t` may lie outside the
    /// span (beyond an end span): evaluate the span's polynomials there, unclamped.
    fn eval(&self, span: usize, t: f64, order: usize, out: &mut [[f64; 4]]) -> ActiveSpan;

    /// [`CumulativeBasis::eval`] at `L` times at once (the batch paths' form): lane `l` at time
    /// `t.0[l]` in span `spans[l]` (lanes may lie in different spans), `out[j][d]` holding lane
    /// by lane derivative `d` of factor `first[l] + j` (`out.len() ≥ max_active()`); rows past a
    /// lane's own window are zero. The default goes lane by lane through `eval`
    /// ([`eval_lane_by_lane`], `scalar` its scratch of `max_active()` rows); the crate's bases
    /// evaluate all lanes together, with the same rounding as `eval` in every lane.
    #[inline(always)]
    fn eval_lanes<const L: usize>(
        &self,
        spans: [usize; L],
        t: Lanes<L>,
        order: usize,
        scalar: &mut [[f64; 4]],
        out: &mut [[Lanes<L>; 4]],
    ) -> LaneSpans<L> {
        eval_lane_by_lane(self, spans, t, order, scalar, out)
    }

    /// The times where the basis' polynomial pieces join, sorted and distinct, from the domain
    /// start to the domain end (default: just the ends; B-spline bases list their distinct knots
    /// inside the domain).
    fn breakpoints(&self) -> Vec<f64> {
        let (a, b) = self.domain();
        vec![a, b]
    }
}

/// The segment index `i` with `times[i] ≤ t < times[i+1]` (the last segment for `t` at the end),
/// starting the search at `hint`.
pub(crate) fn locate_segment(times: &[f64], t: f64, hint: usize) -> usize {
    let last = times.len() - 2;
    let h = hint.min(last);
    if times[h] <= t && (t < times[h + 1] || h == last) {
        return h;
    }
    if h < last && times[h + 1] <= t && (t < times[h + 2] || h + 1 == last) {
        return h + 1;
    }
    // partition_point: first index with times[i] > t
    let p = times.partition_point(|&x| x <= t);
    p.saturating_sub(1).min(last)
}

/// The distinct values of sorted `knots` within `[a, b]`, with `a` and `b` included.
pub(crate) fn knots_in_domain(knots: &[f64], a: f64, b: f64) -> Vec<f64> {
    let mut out = vec![a];
    for &t in knots {
        if t > *out.last().unwrap() && t < b {
            out.push(t);
        }
    }
    out.push(b);
    out
}

impl<B: CumulativeBasis + ?Sized> CumulativeBasis for &B {
    #[inline]
    fn num_controls(&self) -> usize {
        (**self).num_controls()
    }
    #[inline]
    fn domain(&self) -> (f64, f64) {
        (**self).domain()
    }
    #[inline]
    fn max_active(&self) -> usize {
        (**self).max_active()
    }
    #[inline]
    fn locate(&self, t: f64, hint: usize) -> usize {
        (**self).locate(t, hint)
    }
    #[inline]
    fn eval(&self, span: usize, t: f64, order: usize, out: &mut [[f64; 4]]) -> ActiveSpan {
        (**self).eval(span, t, order, out)
    }
    #[inline(always)]
    fn eval_lanes<const L: usize>(
        &self,
        spans: [usize; L],
        t: Lanes<L>,
        order: usize,
        scalar: &mut [[f64; 4]],
        out: &mut [[Lanes<L>; 4]],
    ) -> LaneSpans<L> {
        (**self).eval_lanes(spans, t, order, scalar, out)
    }
    fn breakpoints(&self) -> Vec<f64> {
        (**self).breakpoints()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dense rows against the basis itself: B̃_0 = 1, non-increasing along the row, the plain
    /// B-spline values B̃_j − B̃_{j+1} summing to 1, and a time outside the domain named.
    #[test]
    fn dense_cumulative_rows_are_the_basis_values() {
        let knots = [0.0, 0.0, 0.0, 0.0, 0.7, 1.1, 2.0, 2.0, 2.0, 2.0];
        let b = KnotBasis::new(4, &knots, 6).unwrap();
        let ts = [0.0, 0.3, 0.7, 1.5, 2.0];
        let v = dense_cumulative_values(&b, "t", &ts).unwrap();
        let mut buf = [[0.0; 4]; 4];
        for (i, row) in v.chunks(6).enumerate() {
            assert_eq!(row[0], 1.0);
            assert!(row.windows(2).all(|w| w[0] >= w[1] - 1e-15));
            let plain: f64 = (0..6).map(|j| row[j] - row.get(j + 1).copied().unwrap_or(0.0)).sum();
            assert!((plain - 1.0).abs() < 1e-15);
            let a = b.eval(b.locate(ts[i], 0), ts[i], 0, &mut buf);
            for j in 0..a.count {
                assert_eq!(row[a.first + j], buf[j][0]);
            }
        }
        assert_eq!(
            dense_cumulative_values(&b, "t", &[0.5, 2.5]),
            Err(crate::Error::OutOfDomain { arg: "t", index: 1, t: 2.5, start: 0.0, end: 2.0 })
        );
    }
}

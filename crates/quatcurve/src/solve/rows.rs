//! The B-spline basis tabulated at the rows' times, and plain basis values from cumulative ones.

use super::Row;
use crate::basis::{ActiveSpan, CumulativeBasis, KnotBasis};
use crate::threads::join;

/// The B-spline basis tabulated at the rows' times: the solver evaluates the curve only there, and
/// the basis values do not change between Newton iterations. Stored compactly (the solver streams
/// through it on every pass): per time only the `order + 1` numbers per active factor that the
/// rows there need (`B̃` alone at keyframes, `[B̃, dB̃/dt, d²B̃/dt², d³B̃/dt³]` where a rate is
/// imposed), and without trailing factors whose `B̃` is exactly 0 at a value-only time (identity
/// factors, as at a knot).
pub(crate) struct RowBasis {
    pub(crate) num_controls: usize,
    pub(crate) max_active: usize,
    pub(crate) domain: (f64, f64),
    pub(crate) times: Vec<f64>,
    pub(crate) spans: Vec<RowSpan>,
    pub(crate) vals: Vec<f64>,
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct RowSpan {
    /// first active factor
    pub(crate) first: u32,
    /// start of this time's numbers in `vals`
    pub(crate) off: u32,
    /// number of active factors
    pub(crate) count: u8,
    /// highest derivative stored
    pub(crate) order: u8,
}

impl RowBasis {
    pub(crate) fn new(basis: &KnotBasis, rows: &[Row], par: bool) -> Self {
        let mut times: Vec<f64> = rows.iter().map(|r| r.t).collect();
        times.sort_by(f64::total_cmp);
        times.dedup();
        let rate_times: Vec<f64> = rows.iter().filter(|r| r.order() > 0).map(|r| r.t).collect();
        // room for all (the first half's vectors receive the second's): `B̃` of at most
        // `max_active` factors per time, four numbers each where a rate is imposed
        let ma = basis.max_active();
        let room = |times: &[f64]| times.len() * ma + rate_times.len() * 3 * ma;
        let tabulate = |times: &[f64], all: &[f64]| {
            let mut spans = Vec::with_capacity(all.len());
            let mut vals = Vec::with_capacity(room(all));
            let mut hint = 0;
            let mut buf = [[0.0f64; 4]; 16];
            for &t in times {
                hint = basis.locate(t, hint);
                // derivatives only where a rate condition needs them (keyframe rows use values only)
                let order = if rate_times.contains(&t) { 3 } else { 0 };
                buf[..ma].fill([0.0; 4]);
                let sp = basis.eval(hint, t, order, &mut buf);
                let mut count = sp.count;
                while order == 0 && count > 1 && buf[count - 1][0] == 0.0 {
                    count -= 1;
                }
                spans.push(RowSpan { first: sp.first as u32, off: vals.len() as u32, count: count as u8, order: order as u8 });
                for b in &buf[..count] {
                    vals.extend_from_slice(&b[..=order]);
                }
            }
            (spans, vals)
        };
        // the two halves of the times (on two threads for large systems), then joined
        let mid = if par { times.len() / 2 } else { times.len() };
        let (a, b) = (&times[..mid], &times[mid..]);
        let ((mut spans, mut vals), (spans_b, vals_b)) = join(par, || tabulate(a, &times), || tabulate(b, b));
        let base = vals.len() as u32;
        spans.extend(spans_b.into_iter().map(|s| RowSpan { off: s.off + base, ..s }));
        vals.extend_from_slice(&vals_b);
        RowBasis { num_controls: basis.num_controls(), max_active: basis.max_active(), domain: basis.domain(), times, spans, vals }
    }

    /// `d^d B̃/dt^d` of active factor `a` at time index `span`.
    #[inline]
    pub(crate) fn value(&self, span: usize, a: usize, d: usize) -> f64 {
        let sp = self.spans[span];
        let o = sp.order as usize;
        if d > o { 0.0 } else { self.vals[sp.off as usize + a * (o + 1) + d] }
    }
}

impl RowBasis {
    /// The collocation row of the commutative problem at time index `span`: the scalar B-spline
    /// weights `d^d B_i/dt^d` ([`plain_weights`]) as `(control i, weight)`, for the controls whose
    /// weight is not zero (at a knot the last one vanishes).
    pub(crate) fn weights(&self, span: usize, d: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let sp = self.spans[span];
        plain_weights(sp.first as usize, sp.count as usize, d, move |a| self.value(span, a, d))
    }
}

/// Plain basis values from cumulative ones: with `c_a = d^d B̃_{first+a}/dt^d` for the `count`
/// active factors (`cum(a)`), `c_{−1} = 1` for `d = 0` (0 for `d ≥ 1`) and `c_count = 0`, the
/// basis functions are `d^d B_{first−1+a}/dt^d = c_{a−1} − c_a`, `a = 0 ..= count`. Yields
/// `(i, d^d B_i/dt^d)` for those that are not zero.
pub(crate) fn plain_weights(first: usize, count: usize, d: usize, cum: impl Fn(usize) -> f64) -> impl Iterator<Item = (usize, f64)> {
    let c = move |a: usize| match a {
        0 if d == 0 => 1.0,
        0 => 0.0,
        _ if a <= count => cum(a - 1),
        _ => 0.0,
    };
    (0..=count).map(move |a| (first - 1 + a, c(a) - c(a + 1))).filter(|&(_, w)| w != 0.0)
}

impl CumulativeBasis for RowBasis {
    fn num_controls(&self) -> usize {
        self.num_controls
    }
    fn domain(&self) -> (f64, f64) {
        self.domain
    }
    fn max_active(&self) -> usize {
        self.max_active
    }
    #[inline]
    fn locate(&self, t: f64, hint: usize) -> usize {
        for h in [hint, hint + 1] {
            if self.times.get(h) == Some(&t) {
                return h;
            }
        }
        self.times.partition_point(|&x| x < t).min(self.times.len() - 1)
    }
    #[inline]
    fn eval(&self, span: usize, _t: f64, order: usize, out: &mut [[f64; 4]]) -> ActiveSpan {
        let sp = self.spans[span];
        let (count, off, w) = (sp.count as usize, sp.off as usize, sp.order as usize + 1);
        debug_assert!(order < w, "only derivatives up to {} are tabulated at this time", w - 1);
        if w == 1 {
            for (o, &v) in out[..count].iter_mut().zip(&self.vals[off..off + count]) {
                o[0] = v;
            }
        } else {
            // the layout of [`RowBasis::value`]: `order + 1` numbers per active factor
            for (a, o) in out[..count].iter_mut().enumerate() {
                o[..w].copy_from_slice(&self.vals[off + w * a..off + w * (a + 1)]);
            }
        }
        ActiveSpan { first: sp.first as usize, count }
    }
}
//! Cumulative B-spline bases (paper §5.3): any order `k ≥ 2`, any non-decreasing knots, and the
//! uniform fast path.

use super::{ActiveSpan, CumulativeBasis, LaneSpans};
use crate::error::{check_range, check_span, check_times, Error, Result};
use crate::lanes::Lanes;

/// Largest supported order `k` (degree `k − 1`).
pub const MAX_ORDER: usize = 16;

/// Cumulative B-spline basis of order `k` (degree `k − 1`) on knots `t_0 ≤ … ≤ t_{n+k}` for
/// control rotations `q_0 .. q_n`; domain `[t_{k−1}, t_{n+1}]`.
///
/// `B̃_{i,k}(t) = Σ_{j≥i} B_{j,k}(t)`, so on span `t_l ≤ t < t_{l+1}` the factors
/// `l−k+2 ..= l` are active and `q_{l−k+1}` is the stored prefix. Basis values and derivatives
/// come from de Boor's triangular table (Piegl & Tiller, *The NURBS Book*, A2.2) and the telescoped
/// derivative `B̃'_{i,k} = (k−1) B_{i,k−1}/(t_{i+k−1} − t_i)`; derivatives are per
/// unit of the knots' time.
#[derive(Clone, Debug, PartialEq)]
pub struct KnotBasis {
    order: usize,
    knots: Vec<f64>,
    origin: f64,
    first_span: usize,
    last_span: usize,
}

impl KnotBasis {
    /// Order `k` in `2..=16`, `num_controls = n + 1 ≥ k`, knots `n + k + 1` finite non-decreasing
    /// values with `t_{k−1} < t_{n+1}`; no knot may repeat more than `k` times, and none strictly
    /// inside the domain `k` or more times (that would break the curve).
    pub fn new(order: usize, knots: &[f64], num_controls: usize) -> Result<Self> {
        if !(2..=MAX_ORDER).contains(&order) {
            return Err(Error::OrderOutOfRange { arg: "order", got: order, min: 2, max: MAX_ORDER });
        }
        if num_controls < order {
            return Err(Error::TooFew { arg: "rotations", got: num_controls, need: order });
        }
        let expected = num_controls + order;
        if knots.len() != expected {
            return Err(Error::WrongCount { arg: "knots", got: knots.len(), expected });
        }
        check_times("knots", knots, false)?;
        // Knot differences (the spans, and t_{i+k−1} − t_i in the derivatives) must be
        // representable: none overflows, none is so small that (k−1)/Δ cubed overflows.
        check_range("knots", knots.len() - 1, knots[knots.len() - 1] - knots[0])?;
        for i in 1..knots.len() {
            check_span("knots", i, knots[i] - knots[i - 1], (order - 1) as f64)?;
        }
        let n = num_controls - 1;
        let (a, b) = (knots[order - 1], knots[n + 1]);
        if !(b > a) {
            return Err(Error::InvalidValue {
                arg: "knots",
                index: Some(n + 1),
                reason: "the domain [t_{k-1}, t_{n+1}] is empty",
            });
        }
        let mut run = 1;
        for i in 1..knots.len() {
            run = if knots[i] == knots[i - 1] { run + 1 } else { 1 };
            let interior = knots[i] > a && knots[i] < b;
            if run > order || (interior && run >= order) {
                return Err(Error::InvalidValue {
                    arg: "knots",
                    index: Some(i),
                    reason: "knot repeated too often for the order (at most k at the ends, k-1 inside)",
                });
            }
        }
        let first_span = (order - 1..=n).find(|&l| knots[l] < knots[l + 1]).unwrap_or(order - 1);
        let last_span = (order - 1..=n).rev().find(|&l| knots[l] < knots[l + 1]).unwrap_or(n);
        Ok(KnotBasis { order, knots: knots.to_vec(), origin: 0.0, first_span, last_span })
    }

    /// The same basis with its knots measured from the time `origin`: at time `t` it is the basis
    /// of [`knots`](Self::knots) at `t − origin`, so its domain is `origin +` the knots' one.
    ///
    /// Far from zero (Unix times, about 1.4·10⁹ s, where doubles are 0.24 µs apart), knots held
    /// relative to an origin keep their spacing exact, and `t − origin` is exact for `t` within a
    /// factor of two of `origin`: the curve is the one built on relative times, evaluated at the
    /// same instants. The solvers that place knots between given times (`BSpline::fit`,
    /// `interpolate`, `minimum_energy`) build on times relative to the first one this way.
    ///
    /// ```
    /// use quatcurve::{CumulativeBasis, KnotBasis};
    /// let b = KnotBasis::new(2, &[0.0, 0.0, 0.1, 0.1], 2).unwrap().with_origin(1.4e9).unwrap();
    /// assert_eq!(b.domain(), (1.4e9, 1.4e9 + 0.1));
    /// assert_eq!(b.knots()[2], 0.1); // (1.4e9 + 0.1 itself is not a double)
    /// ```
    pub fn with_origin(mut self, origin: f64) -> Result<Self> {
        let last = self.knots[self.knots.len() - 1];
        if !origin.is_finite() || !(origin + self.knots[0]).is_finite() || !(origin + last).is_finite() {
            return Err(Error::NonFinite { arg: "t0", index: 0 });
        }
        self.origin = origin;
        Ok(self)
    }

    /// The time the knots are measured from ([`with_origin`](Self::with_origin); 0 by default).
    pub fn origin(&self) -> f64 {
        self.origin
    }

    /// The order `k`.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The knots `t_0 ..= t_{n+k}`, measured from [`origin`](Self::origin).
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The active rows at `t`, lane by lane (each lane in its own span `spans[l]`, its knots
    /// gathered), handed to `put(row, d, value)`; scratch sized `K`.
    ///
    /// Values: the triangular table of de Boor's recurrence (Piegl & Tiller A2.2/A2.3) gives
    /// every degree-`q` B-spline `N_{q}[s]` non-zero on span `l` (`s = 0..=q`, index `l−q+s`),
    /// and `B̃` are suffix sums of the degree-`p` ones (`p = k − 1`). Derivatives: the sum
    /// telescopes, `B̃'_{i,k} = p N_{i,k−1} / (t_{i+p} − t_i)`, and higher ones follow from the
    /// B-spline derivative `N^{(m)}_q[s] = q (N^{(m−1)}_{q−1}[s−1]/Δ_{q,s−1} − N^{(m−1)}_{q−1}[s]/Δ_{q,s})`
    /// (`Δ` the knot difference of the support, terms with `Δ = 0` or `s` out of range dropped).
    #[inline(always)]
    fn eval_sized<const K: usize, const L: usize>(
        &self,
        spans: [usize; L],
        t: Lanes<L>,
        order: usize,
        mut put: impl FnMut(usize, usize, Lanes<L>),
    ) -> LaneSpans<L> {
        let p = if K == MAX_ORDER { self.order - 1 } else { K - 1 };
        debug_assert!(p < K && p + 1 == self.order);
        // knot l + i of each lane's span l
        let knot = |i: isize| Lanes::from_fn(|lane| self.knots[(spans[lane] as isize + i) as usize]);
        // ndu[s][q] (s ≤ q): N_q[s]; ndu[q][s] (s < q): the knot difference Δ_{q,s}; inv: 1/Δ or 0.
        let mut ndu = [[Lanes::<L>::ZERO; K]; K];
        let mut inv = [[Lanes::<L>::ZERO; K]; K];
        let mut left = [Lanes::<L>::ZERO; K];
        let mut right = [Lanes::<L>::ZERO; K];
        ndu[0][0] = Lanes::splat(1.0);
        for j in 1..=p {
            left[j] = t - knot(1 - j as isize);
            right[j] = knot(j as isize) - t;
            let mut saved = Lanes::ZERO;
            for r in 0..j {
                ndu[j][r] = right[r + 1] + left[j - r];
                inv[j][r] = Lanes::select(ndu[j][r].test(|x| x != 0.0), 1.0 / ndu[j][r], Lanes::ZERO);
                let temp = ndu[r][j - 1] * inv[j][r];
                ndu[r][j] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            ndu[j][j] = saved;
        }
        // B̃ of factor l−p+r is Σ_{j=r}^{p} N_p[j]; suffix sums for r = p down to 1.
        let mut acc = Lanes::ZERO;
        for r in (1..=p).rev() {
            acc = acc + ndu[r][p];
            put(r - 1, 0, acc);
        }
        let nd = order.min(p).min(3);
        for d in 1..=nd {
            // g = (d−1)-th derivatives of the degree-(p−1) B-splines, built up from degree p−d.
            let q0 = p - d;
            let mut g = [Lanes::<L>::ZERO; K];
            for (s, gs) in g.iter_mut().enumerate().take(q0 + 1) {
                *gs = ndu[s][q0];
            }
            for q in q0 + 1..p {
                let mut ng = [Lanes::<L>::ZERO; K];
                for s in 0..=q {
                    let a = if s >= 1 { g[s - 1] * inv[q][s - 1] } else { Lanes::ZERO };
                    let b = if s < q { g[s] * inv[q][s] } else { Lanes::ZERO };
                    ng[s] = q as f64 * (a - b);
                }
                g = ng;
            }
            for r in 1..=p {
                put(r - 1, d, p as f64 * inv[p][r - 1] * g[r - 1]);
            }
        }
        // derivatives above the degree vanish
        for d in nd + 1..=order.min(3) {
            for r in 1..=p {
                put(r - 1, d, Lanes::ZERO);
            }
        }
        LaneSpans { first: spans.map(|l| l + 1 - p), count: p }
    }

    /// [`KnotBasis::eval_sized`] with scratch sized `K`: the order itself for the specialised
    /// orders (loops unroll, nothing large to zero) or [`MAX_ORDER`] for the general path.
    #[inline(always)]
    fn eval_any<const L: usize>(
        &self,
        spans: [usize; L],
        t: Lanes<L>,
        order: usize,
        put: impl FnMut(usize, usize, Lanes<L>),
    ) -> LaneSpans<L> {
        match self.order {
            2 => self.eval_sized::<2, L>(spans, t, order, put),
            3 => self.eval_sized::<3, L>(spans, t, order, put),
            4 => self.eval_sized::<4, L>(spans, t, order, put),
            5 => self.eval_sized::<5, L>(spans, t, order, put),
            6 => self.eval_sized::<6, L>(spans, t, order, put),
            _ => self.eval_sized::<MAX_ORDER, L>(spans, t, order, put),
        }
    }
}

impl CumulativeBasis for KnotBasis {
    fn breakpoints(&self) -> Vec<f64> {
        let (a, b) = (self.knots[self.order - 1], self.knots[self.num_controls()]);
        let mut bp = super::knots_in_domain(&self.knots, a, b);
        if self.origin != 0.0 {
            bp.iter_mut().for_each(|t| *t += self.origin);
        }
        bp
    }

    fn num_controls(&self) -> usize {
        self.knots.len() - self.order
    }

    fn domain(&self) -> (f64, f64) {
        (self.origin + self.knots[self.order - 1], self.origin + self.knots[self.num_controls()])
    }

    fn max_active(&self) -> usize {
        self.order - 1
    }

    fn locate(&self, t: f64, hint: usize) -> usize {
        let t = t - self.origin;
        let kn = &self.knots;
        let (lo, hi) = (self.first_span, self.last_span);
        if hint >= lo && hint <= hi {
            if kn[hint] <= t && t < kn[hint + 1] {
                return hint;
            }
            if hint < hi && kn[hint + 1] <= t && t < kn[hint + 2] {
                return hint + 1;
            }
        }
        if t >= kn[hi + 1] || t >= kn[hi] {
            return hi;
        }
        if t < kn[lo + 1] {
            return lo;
        }
        // largest l in [lo, hi] with kn[l] <= t; it is a non-empty span because kn[l+1] > t.
        // (`max` keeps a NaN `t` on a valid span: no input panics.)
        (lo + kn[lo..=hi].partition_point(|&x| x <= t)).saturating_sub(1).max(lo)
    }

    #[inline]
    fn eval(&self, span: usize, t: f64, order: usize, out: &mut [[f64; 4]]) -> ActiveSpan {
        let t = t - self.origin;
        let w = self.eval_any([span], Lanes([t]), order, |r, d, v| out[r][d] = v.0[0]);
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
        self.eval_any(spans, t - Lanes::splat(self.origin), order, |r, d, v| out[r][d] = v)
    }
}

/// Uniform cumulative B-spline basis of order `k` with `m = ⌊(k−1)/2⌋` phantom control rotations
/// at each end, over `[t0, t0 + n·dt]` for `n + 1` real control rotations.
///
/// Knots are `τ_j = t0 + dt·(j − (k−1) − e/2)`, `e = k mod 2`, for the extended controls
/// `c_0 .. c_{n+2m}` (`c_{m+i} = q_i`), so that for even `k` real control `q_i` sits at a knot
/// (`t = t0 + i·dt`) and for odd `k` at a span midpoint. On each span the `k − 1` active factors
/// are polynomials in `u ∈ [0, 1)` with coefficients from the cardinal B-spline
/// `N(x) = 1/(k−1)! Σ_s (−1)^s C(k, s) (x − s)_+^{k−1}`; for the cubic
/// `B̃ = (1/6)[[5,3,−3,1],[1,3,3,−2],[0,0,0,1]]·[1,u,u²,u³]` as in the paper's appendix.
#[derive(Clone, Debug, PartialEq)]
pub struct UniformBasis {
    order: usize,
    n: usize,
    phantoms: usize,
    t0: f64,
    dt: f64,
    inv_dt: f64,
    shift: f64,
    /// `coef[r][d][e]`: coefficient of `u^e` in the `d`-th `u`-derivative of active factor `r`.
    coef: Vec<[[f64; MAX_ORDER]; 4]>,
}

impl UniformBasis {
    /// Order `k` in `2..=16`, `n + 1 ≥ 2` real control rotations, time origin `t0` and knot
    /// spacing `dt > 0`.
    pub fn new(order: usize, num_real_controls: usize, t0: f64, dt: f64) -> Result<Self> {
        if !(2..=MAX_ORDER).contains(&order) {
            return Err(Error::OrderOutOfRange { arg: "order", got: order, min: 2, max: MAX_ORDER });
        }
        if num_real_controls < 2 {
            return Err(Error::TooFew { arg: "rotations", got: num_real_controls, need: 2 });
        }
        if !t0.is_finite() {
            return Err(Error::NonFinite { arg: "t0", index: 0 });
        }
        if !dt.is_finite() || !(dt > 0.0) {
            return Err(Error::InvalidValue { arg: "dt", index: None, reason: "must be finite and positive" });
        }
        // The domain end t0 + n·dt and the derivative scale (k−1)/dt must be representable.
        if !(t0 + (num_real_controls - 1) as f64 * dt).is_finite() {
            return Err(Error::InvalidValue { arg: "dt", index: None, reason: "t0 + n*dt overflows (not representable)" });
        }
        check_span("dt", 0, dt, (order - 1) as f64)?;
        // Knots t0 + i·dt must be distinct doubles: dt below the spacing of doubles at t0 is not
        // representable (the domain would collapse to a point).
        if !(t0 + dt > t0) || !(t0 + (num_real_controls - 1) as f64 * dt > t0 + (num_real_controls - 2) as f64 * dt) {
            return Err(Error::InvalidValue { arg: "dt", index: None, reason: "below the spacing of doubles at t0 (not representable)" });
        }
        let k = order;
        let binom = |n: usize, r: usize| (0..r).fold(1.0, |acc: f64, j| acc * (n - j) as f64 / (j + 1) as f64);
        let fact: f64 = (1..k).map(|j| j as f64).product();
        // m_{j,d}: coefficient of u^d of the basis function of relative control j on a span.
        let mut m = vec![[0.0f64; MAX_ORDER]; k];
        for (j, row) in m.iter_mut().enumerate() {
            for (d, c) in row.iter_mut().enumerate().take(k) {
                let mut s = 0.0;
                for sgn in 0..k - j {
                    let a = (k - 1 - j - sgn) as f64;
                    let term = binom(k, sgn) * a.powi((k - 1 - d) as i32);
                    s += if sgn % 2 == 0 { term } else { -term };
                }
                *c = binom(k - 1, d) / fact * s;
            }
        }
        let mut coef = vec![[[0.0f64; MAX_ORDER]; 4]; k - 1];
        let mut acc = [0.0f64; MAX_ORDER];
        for r in (1..k).rev() {
            for e in 0..k {
                acc[e] += m[r][e];
            }
            coef[r - 1][0] = acc;
            for d in 1..4 {
                for e in 0..k - 1 {
                    coef[r - 1][d][e] = coef[r - 1][d - 1][e + 1] * (e + 1) as f64;
                }
            }
        }
        let phantoms = (k - 1) / 2;
        let shift = (k - 1) as f64 + if k % 2 == 1 { 0.5 } else { 0.0 };
        Ok(UniformBasis { order, n: num_real_controls - 1, phantoms, t0, dt, inv_dt: 1.0 / dt, shift, coef })
    }

    /// The order `k`.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Phantom control rotations at each end (`⌊(k−1)/2⌋`).
    pub fn phantoms(&self) -> usize {
        self.phantoms
    }

    /// The equivalent knot vector `τ_0 ..= τ_{N+k}` for the extended controls.
    pub fn knots(&self) -> Vec<f64> {
        let total = self.num_controls() + self.order;
        (0..total).map(|j| self.t0 + self.dt * (j as f64 - self.shift)).collect()
    }

    /// The active rows on the spans `spans` at `t` (lane by lane), handed to `put(row, d, value)`:
    /// Horner's scheme on the stored coefficients (Estrin's for four of them), `K` the order for
    /// the specialised orders (loops unroll) or [`MAX_ORDER`] for any other.
    #[inline(always)]
    fn eval_with<const K: usize, const L: usize>(
        &self,
        spans: [usize; L],
        t: Lanes<L>,
        order: usize,
        mut put: impl FnMut(usize, usize, Lanes<L>),
    ) -> LaneSpans<L> {
        let k = if K == MAX_ORDER { self.order } else { K };
        let span = Lanes::from_fn(|l| spans[l] as f64);
        let u = (t - self.t0) * self.inv_dt + self.shift - span;
        let inv = self.inv_dt;
        let scale = [1.0, inv, inv * inv, inv * inv * inv];
        for (r, c) in self.coef[..k - 1].iter().enumerate() {
            for d in 0..4 {
                if d > order || d >= k {
                    break;
                }
                let c = &c[d];
                let acc = if k - d == 4 {
                    // Estrin for the cubic: shorter dependency chain than Horner.
                    (c[0] + u * c[1]) + (u * u) * (c[2] + u * c[3])
                } else {
                    let mut acc = Lanes::ZERO;
                    for e in (0..k - d).rev() {
                        acc = acc * u + c[e];
                    }
                    acc
                };
                put(r, d, acc * scale[d]);
            }
        }
        LaneSpans { first: spans.map(|s| s + 2 - k), count: k - 1 }
    }

    /// [`UniformBasis::eval_with`] with the order as a constant for the common orders.
    #[inline(always)]
    fn eval_any<const L: usize>(
        &self,
        spans: [usize; L],
        t: Lanes<L>,
        order: usize,
        put: impl FnMut(usize, usize, Lanes<L>),
    ) -> LaneSpans<L> {
        match self.order {
            2 => self.eval_with::<2, L>(spans, t, order, put),
            3 => self.eval_with::<3, L>(spans, t, order, put),
            4 => self.eval_with::<4, L>(spans, t, order, put),
            5 => self.eval_with::<5, L>(spans, t, order, put),
            6 => self.eval_with::<6, L>(spans, t, order, put),
            _ => self.eval_with::<MAX_ORDER, L>(spans, t, order, put),
        }
    }

    fn last_span(&self) -> usize {
        self.num_controls() - 1
    }
}

impl CumulativeBasis for UniformBasis {
    fn breakpoints(&self) -> Vec<f64> {
        let (a, b) = self.domain();
        super::knots_in_domain(&self.knots(), a, b)
    }

    fn num_controls(&self) -> usize {
        self.n + 1 + 2 * self.phantoms
    }

    fn domain(&self) -> (f64, f64) {
        (self.t0, self.t0 + self.dt * self.n as f64)
    }

    fn max_active(&self) -> usize {
        self.order - 1
    }

    #[inline(always)]
    fn locate(&self, t: f64, _hint: usize) -> usize {
        let s = (t - self.t0) * self.inv_dt + self.shift;
        // `as i64` is one instruction on x86-64 (`as usize` is not); it saturates, and the clamp
        // keeps the span valid.
        (s as i64).clamp((self.order - 1) as i64, self.last_span() as i64) as usize
    }

    #[inline(always)]
    fn eval(&self, span: usize, t: f64, order: usize, out: &mut [[f64; 4]]) -> ActiveSpan {
        let w = self.eval_any([span], Lanes([t]), order, |r, d, v| out[r][d] = v.0[0]);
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
        self.eval_any(spans, t, order, |r, d, v| out[r][d] = v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cox–de Boor recursion written plainly (the paper's §5.3 definition), right-continuous.
    fn cox_de_boor(kn: &[f64], i: usize, k: usize, t: f64) -> f64 {
        if k == 1 {
            return if kn[i] <= t && t < kn[i + 1] { 1.0 } else { 0.0 };
        }
        let mut v = 0.0;
        if kn[i + k - 1] > kn[i] {
            v += (t - kn[i]) / (kn[i + k - 1] - kn[i]) * cox_de_boor(kn, i, k - 1, t);
        }
        if kn[i + k] > kn[i + 1] {
            v += (kn[i + k] - t) / (kn[i + k] - kn[i + 1]) * cox_de_boor(kn, i + 1, k - 1, t);
        }
        v
    }

    fn cumulative_plain(kn: &[f64], n: usize, i: usize, k: usize, t: f64) -> f64 {
        (i..=n).map(|j| cox_de_boor(kn, j, k, t)).sum()
    }

    #[test]
    fn knot_basis_matches_cox_de_boor_and_differences() {
        let clamped = [0.0, 0.0, 0.0, 0.5, 1.1, 1.7, 2.0, 3.2, 3.2, 4.0, 4.5, 4.5, 4.5];
        let simple = [0.0, 0.0, 0.5, 1.1, 1.7, 2.0, 3.2, 4.0, 4.5, 4.5];
        for k in 2..=6 {
            let knots: &[f64] = if k == 2 { &simple } else { &clamped };
            let n = knots.len() - k - 1;
            let b = KnotBasis::new(k, knots, n + 1).unwrap();
            let (a, e) = b.domain();
            let mut out = vec![[0.0; 4]; k];
            for s in 0..40 {
                let t = a + (e - a) * (s as f64 + 0.37) / 40.0;
                let l = b.locate(t, 0);
                assert!(knots[l] <= t && t < knots[l + 1]);
                let w = b.eval(l, t, 3, &mut out);
                for i in 1..=n {
                    let plain = cumulative_plain(knots, n, i, k, t);
                    let got = if i < w.first {
                        1.0
                    } else if i >= w.first + w.count {
                        0.0
                    } else {
                        out[i - w.first][0]
                    };
                    assert!((got - plain).abs() < 1e-13, "k={k} i={i} t={t}: {got} vs {plain}");
                }
                // derivatives by central differences of the plain sum within the span
                let h = 1e-5;
                if t - h > knots[l] && t + h < knots[l + 1] {
                    for j in 0..w.count {
                        let i = w.first + j;
                        let f = |t| cumulative_plain(knots, n, i, k, t);
                        let d1 = (f(t + h) - f(t - h)) / (2.0 * h);
                        assert!((out[j][1] - d1).abs() < 1e-6 * (1.0 + d1.abs()), "k={k} i={i} t={t}");
                        let d2 = (f(t + h) - 2.0 * f(t) + f(t - h)) / (h * h);
                        assert!((out[j][2] - d2).abs() < 2e-3 * (1.0 + d2.abs()), "k={k} i={i} t={t}");
                    }
                }
            }
        }
    }

    #[test]
    fn knot_basis_third_derivative() {
        let knots = [0.0, 0.3, 0.9, 1.0, 1.8, 2.5, 2.6, 3.9, 4.4, 5.0];
        for k in 3..=5 {
            let n = knots.len() - k - 1;
            let b = KnotBasis::new(k, &knots, n + 1).unwrap();
            let (a, e) = b.domain();
            let t = a + 0.43 * (e - a);
            let l = b.locate(t, 0);
            let (mut o, mut lo, mut hi) = (vec![[0.0; 4]; k], vec![[0.0; 4]; k], vec![[0.0; 4]; k]);
            let h = 1e-6;
            b.eval(l, t, 3, &mut o);
            b.eval(l, t - h, 3, &mut lo);
            let w = b.eval(l, t + h, 3, &mut hi);
            for j in 0..w.count {
                let fd = (hi[j][2] - lo[j][2]) / (2.0 * h);
                assert!((o[j][3] - fd).abs() < 1e-5 * (1.0 + fd.abs()), "k={k} j={j}");
            }
        }
    }

    #[test]
    fn uniform_matches_knot_basis() {
        for k in 2..=7 {
            let nreal = 6;
            let u = UniformBasis::new(k, nreal, 0.5, 0.25).unwrap();
            let kb = KnotBasis::new(k, &u.knots(), u.num_controls()).unwrap();
            let (a, e) = u.domain();
            let (mut o1, mut o2) = (vec![[0.0; 4]; k], vec![[0.0; 4]; k]);
            for s in 0..=50 {
                let t = a + (e - a) * s as f64 / 50.0;
                let w1 = u.eval(u.locate(t, 0), t, 3, &mut o1);
                let w2 = kb.eval(kb.locate(t, 0), t, 3, &mut o2);
                // windows can differ only at a knot (left/right span); compare B̃ as functions
                let get = |w: ActiveSpan, o: &[[f64; 4]], i: usize, d: usize| {
                    if i < w.first {
                        if d == 0 { 1.0 } else { 0.0 }
                    } else if i >= w.first + w.count {
                        0.0
                    } else {
                        o[i - w.first][d]
                    }
                };
                for i in 1..u.num_controls() {
                    for d in 0..=(k - 2).min(3) {
                        let (x, y) = (get(w1, &o1, i, d), get(w2, &o2, i, d));
                        assert!((x - y).abs() < 1e-9 * (1.0 + y.abs()), "k={k} t={t} i={i} d={d}: {x} vs {y}");
                    }
                }
            }
        }
    }

    #[test]
    fn rejects_bad_knots() {
        let good = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        assert!(KnotBasis::new(4, &good, 4).is_ok());
        assert!(matches!(KnotBasis::new(4, &good[..7], 4), Err(Error::WrongCount { arg: "knots", .. })));
        assert!(matches!(KnotBasis::new(1, &good, 7), Err(Error::OrderOutOfRange { .. })));
        assert!(matches!(KnotBasis::new(17, &good, 4), Err(Error::OrderOutOfRange { .. })));
        assert!(matches!(KnotBasis::new(4, &good, 3), Err(Error::TooFew { .. })));
        let mut dec = good;
        dec[5] = 2.5;
        assert!(matches!(KnotBasis::new(4, &dec, 4), Err(Error::NotIncreasing { arg: "knots", index: 5, .. })));
        let mut nan = good;
        nan[2] = f64::NAN;
        assert!(matches!(KnotBasis::new(4, &nan, 4), Err(Error::NonFinite { arg: "knots", index: 2 })));
        let rep = [0.0, 1.0, 2.0, 3.0, 3.0, 3.0, 3.0, 3.0, 4.0];
        assert!(matches!(KnotBasis::new(4, &rep, 5), Err(Error::InvalidValue { arg: "knots", .. })));
        assert!(UniformBasis::new(4, 1, 0.0, 1.0).is_err());
        assert!(UniformBasis::new(4, 5, 0.0, 0.0).is_err());
    }
}

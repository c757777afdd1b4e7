//! B-spline quaternion curves (paper §5.3 and appendix): any order, any knots, and the uniform
//! default with phantom end rotations.

use crate::basis::phantoms::uniform_phantoms;
use crate::basis::{KnotBasis, UniformBasis};
use crate::curve::{normalize_rotations, to_stored_form, CumulativeCurve, CurveOptions};
use crate::error::{check_time_spans, check_times, Error, Result};
use crate::quat::Quat;

/// `q(t) = q_0 Π_{i=1..n} exp(ω_i B̃_{i,k}(t))` on arbitrary non-decreasing knots.
pub type BSpline = CumulativeCurve<KnotBasis>;

/// The uniform B-spline with phantom end rotations (the paper's appendix for `k = 4`).
pub type UniformBSpline = CumulativeCurve<UniformBasis>;

impl CumulativeCurve<KnotBasis> {
    /// The B-spline quaternion curve of order `k` (degree `k − 1`) with control rotations
    /// `q_0 .. q_n` and knots `t_0 ≤ … ≤ t_{n+k}`; domain `[t_{k−1}, t_{n+1}]`. C^{k−2} wherever
    /// knots are simple; moving `q_l` changes the curve only on `[t_l, t_{l+k}]`.
    ///
    /// ```
    /// use quatcurve::{BSpline, Curve, Quat, Vec3};
    /// let q: Vec<Quat> = (0..5).map(|i| Quat::from_rotation_vector(Vec3::new(0.2 * i as f64, 0.0, 0.1))).collect();
    /// // clamped cubic: the curve starts at q_0 and ends at q_4
    /// let knots = [0.0, 0.0, 0.0, 0.0, 0.7, 2.0, 2.0, 2.0, 2.0];
    /// let c = BSpline::new(4, &knots, &q, Default::default()).unwrap();
    /// assert_eq!(c.domain(), (0.0, 2.0));
    /// assert!(c.eval(2.0).unwrap().dot(q[4]) > 1.0 - 1e-14);
    /// ```
    pub fn new(order: usize, knots: &[f64], rotations: &[Quat], opts: CurveOptions) -> Result<Self> {
        let basis = KnotBasis::new(order, knots, rotations.len())?;
        CumulativeCurve::from_rotations(basis, rotations, opts)
    }

    /// Piecewise slerp through `rotations[i]` at `times[i]` (strictly increasing, at least two):
    /// on `[t_{i−1}, t_i]`, `q(t) = q_{i−1} exp(ω_i (t − t_{i−1})/(t_i − t_{i−1}))`. This *is* the
    /// order-2 B-spline (paper §4.1, α_i fixed) on the knots `t_0, t_0, …, t_n, t_n`, so it returns
    /// a [`BSpline`] (no separate type: every method of the B-spline applies).
    ///
    /// ```
    /// use quatcurve::{BSpline, Curve, Quat, Vec3};
    /// let q = [Quat::IDENTITY, Quat::from_rotation_vector(Vec3::new(1.0, 0.0, 0.0))];
    /// let c = BSpline::piecewise_slerp(&[0.0, 2.0], &q, Default::default()).unwrap();
    /// let k = c.kinematics(0.5, 1).unwrap();
    /// assert!((k.omega - Vec3::new(0.5, 0.0, 0.0)).norm() < 1e-14);
    /// ```
    pub fn piecewise_slerp(times: &[f64], rotations: &[Quat], opts: CurveOptions) -> Result<Self> {
        if times.len() < 2 {
            return Err(Error::TooFew { arg: "times", got: times.len(), need: 2 });
        }
        if times.len() != rotations.len() {
            return Err(Error::WrongCount { arg: "rotations", got: rotations.len(), expected: times.len() });
        }
        check_times("times", times, true)?;
        check_time_spans("times", times, 1.0)?;
        let mut knots = Vec::with_capacity(times.len() + 2);
        knots.push(times[0]);
        knots.extend_from_slice(times);
        knots.push(times[times.len() - 1]);
        Self::new(2, &knots, rotations, opts)
    }
}

impl CumulativeCurve<UniformBasis> {
    /// The uniform B-spline of order `k` through `q_0` at `t = 0` and `q_n` at `t = n`, domain
    /// `[0, n]`. See [`UniformBSpline::with_times`].
    ///
    /// ```
    /// use quatcurve::{UniformBSpline, Curve, Quat, Vec3};
    /// let q: Vec<Quat> = (0..6).map(|i| Quat::from_rotation_vector(Vec3::new(0.0, 0.3 * i as f64, 0.0))).collect();
    /// let c = UniformBSpline::new(4, &q, Default::default()).unwrap();
    /// assert_eq!(c.domain(), (0.0, 5.0));
    /// assert!(c.eval(0.0).unwrap().dot(q[0]) > 1.0 - 1e-14);
    /// assert!(c.eval(5.0).unwrap().dot(q[5]) > 1.0 - 1e-14);
    /// ```
    pub fn new(order: usize, rotations: &[Quat], opts: CurveOptions) -> Result<Self> {
        Self::with_times(order, rotations, 0.0, 1.0, opts)
    }

    /// The uniform B-spline of order `k` over `[t0, t0 + n·dt]` with control rotation `q_i`
    /// placed at `t0 + i·dt`, and `m = ⌊(k−1)/2⌋` phantom rotations at each end chosen so that the
    /// curve starts exactly at `q_0` and ends exactly at `q_n`.
    ///
    /// The phantoms continue the geodesic: `q_{−r} = q_0 exp(−r v)`, `q_{n+r} = q_n exp(r v')`,
    /// with `v` solving `exp((P − S) v) = R` at `t0` (`R` the product of the real active factors
    /// there, `S` the sum of the phantom factors' `B̃`, `P` the phantom steps folded into the
    /// prefix), and `v'` likewise at the end. For `k = 4` this gives `v = ω_1`, i.e. the appendix's
    /// `q_{−1} = q_0 q_1⁻¹ q_0` and `q_{n+1} = q_n q_{n−1}⁻¹ q_n`; for `k = 2` there are none.
    pub fn with_times(order: usize, rotations: &[Quat], t0: f64, dt: f64, opts: CurveOptions) -> Result<Self> {
        let basis = UniformBasis::new(order, rotations.len(), t0, dt)?;
        let mut qs = normalize_rotations("rotations", rotations, opts.keep_signs)?;
        // Phantoms of the stored (for the global form: the inverse) curve.
        to_stored_form(opts.form, &mut qs, &mut []);
        let ext = uniform_phantoms(&basis, &qs)?;
        let omegas = (1..ext.len()).map(|i| (ext[i - 1].conj() * ext[i]).log()).collect::<Vec<_>>();
        Ok(CumulativeCurve::from_local_form(basis, ext, omegas.into_iter(), opts.form, opts.extrapolate))
    }
}

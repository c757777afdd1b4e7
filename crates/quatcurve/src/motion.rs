//! Rigid motions: a position curve in R³ and an orientation curve in SO(3) over one domain
//! (paper §1, §6.2), built from the same kind of basis.
//!
//! A pose `(p, q)` maps a body point `x` to the world point `p + R(q) x`. Along a motion
//! `(p(t), q(t))` the world velocity of a body point is `v(t) + Ω_w × R x` and its acceleration
//! `a(t) + Ω̇_w × R x + Ω_w × (Ω_w × R x)`, with `v = p'`, `a = p''` (world frame, length/time^k)
//! and `Ω_w = R Ω` the world angular velocity (rad/s). Angular quantities follow the crate's
//! convention: physical, body frame in [`Kinematics`], [`Kinematics::to_world`] for world.
//!
//! ```
//! use quatcurve::{CurveOptions, Quat, RigidMotion, Vec3};
//! let t = [0.0, 1.0, 2.5, 3.0];
//! let p: Vec<Vec3> = t.iter().map(|&x| Vec3::new(x, x.sin(), 0.0)).collect();
//! let q: Vec<Quat> = t.iter().map(|&x| Quat::from_rotation_vector(Vec3::new(0.0, 0.0, x))).collect();
//! let m = RigidMotion::interpolate(&t, &p, &q, CurveOptions::default()).unwrap();
//! let pose = m.pose(2.5).unwrap();
//! assert!((pose.position - p[2]).norm() < 1e-12 && pose.rotation.dot(q[2]).abs() > 1.0 - 1e-12);
//! let k = m.kinematics(1.2, 2).unwrap();         // linear + angular, up to acceleration
//! let x = Vec3::new(1.0, 0.0, 0.0);                // a body point
//! let v = k.point_velocity(x);                      // its world velocity v + Ω_w × R x
//! assert!(v.is_finite());
//! ```

use crate::basis::{BernsteinBasis, CumulativeBasis, KnotBasis};
use crate::hermite_spline::HermiteSpline;
use crate::interpolate::{EndCondition, InterpolateOptions, SolveReport};
use crate::curve::{CumulativeCurve, Curve, CurveOptions, Kinematics};
use crate::error::{Error, Result};
use crate::position::{
    check_points, PositionCurve, PositionHermiteSpline, PositionKinematics, PositionPath,
};
use crate::quat::{Quat, Vec3};

/// A rigid pose: body point `x` ↦ world point `position + R(rotation) x`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Translation (world frame).
    pub position: Vec3,
    /// Unit quaternion of the body-to-world rotation.
    pub rotation: Quat,
}

impl Default for Pose {
    fn default() -> Self {
        Pose { position: Vec3::ZERO, rotation: Quat::IDENTITY }
    }
}

impl Pose {
    /// World point of body point `x`: `p + R x`.
    pub fn transform_point(&self, x: Vec3) -> Vec3 {
        self.position + self.rotation.rotate(x)
    }

    /// The pose of a frame given relative to this body: `(p + R p_f, q q_f)`.
    pub fn compose(&self, frame: &Pose) -> Pose {
        Pose { position: self.transform_point(frame.position), rotation: self.rotation * frame.rotation }
    }

    /// The inverse pose `(−R⁻¹ p, q⁻¹)`.
    pub fn inverse(&self) -> Pose {
        let r = self.rotation.conj();
        Pose { position: -r.rotate(self.position), rotation: r }
    }
}

/// Pose and derivatives of a rigid motion at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MotionKinematics {
    /// Position and its derivatives (world frame).
    pub linear: PositionKinematics,
    /// Orientation with body angular velocity, acceleration and jerk (rad/s, rad/s², rad/s³).
    pub angular: Kinematics,
}

impl MotionKinematics {
    /// The pose `(p, q)`.
    pub fn pose(&self) -> Pose {
        Pose { position: self.linear.position, rotation: self.angular.q }
    }

    /// World velocity of body point `x`: `v + Ω_w × R x` (needs order ≥ 1).
    pub fn point_velocity(&self, x: Vec3) -> Vec3 {
        let r = self.angular.q.rotate(x);
        self.linear.velocity + self.angular.q.rotate(self.angular.omega).cross(r)
    }

    /// World acceleration of body point `x`: `a + Ω̇_w × R x + Ω_w × (Ω_w × R x)` (order ≥ 2).
    pub fn point_acceleration(&self, x: Vec3) -> Vec3 {
        let q = self.angular.q;
        let r = q.rotate(x);
        let (w, wd) = (q.rotate(self.angular.omega), q.rotate(self.angular.alpha));
        self.linear.acceleration + wd.cross(r) + w.cross(w.cross(r))
    }

    /// Linear velocity in the body frame, `R⁻¹ v`.
    pub fn body_velocity(&self) -> Vec3 {
        self.angular.q.rotate_inv(self.linear.velocity)
    }
}

/// One end of a Hermite motion: pose and rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MotionEnd {
    /// Position (world).
    pub position: Vec3,
    /// Orientation.
    pub rotation: Quat,
    /// Linear velocity (world, length/time).
    pub velocity: Vec3,
    /// Body angular velocity (rad/s).
    pub omega: Vec3,
}

/// End conditions of a keyframe-interpolating motion ([`RigidMotion::interpolate_with`]): one
/// for the position half, one for the orientation half. Default: both natural.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KeyframeEnd {
    /// Position end condition (natural or a given velocity).
    pub position: EndCondition,
    /// Orientation end condition (natural or a given body angular velocity).
    pub orientation: EndCondition,
}

/// A rigid motion: position curve and orientation curve over one domain.
pub struct RigidMotion {
    position: Box<dyn PositionPath + Send + Sync>,
    orientation: Box<dyn Curve + Send + Sync>,
}

impl core::fmt::Debug for RigidMotion {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("RigidMotion").field("domain", &self.domain()).finish()
    }
}

fn same_domain(a: (f64, f64), b: (f64, f64)) -> bool {
    let tol = |x: f64, y: f64| (x - y).abs() <= 1e-12 * (1.0 + x.abs().max(y.abs()));
    tol(a.0, b.0) && tol(a.1, b.1)
}

impl RigidMotion {
    /// A motion from any position path and any orientation curve with the same domain (to
    /// 1e-12 relative); otherwise `InvalidValue { arg: "orientation" }`.
    pub fn new<P, C>(position: P, orientation: C) -> Result<Self>
    where
        P: PositionPath + Send + Sync + 'static,
        C: Curve + Send + Sync + 'static,
    {
        if !same_domain(position.domain(), orientation.domain()) {
            return Err(Error::InvalidValue {
                arg: "orientation",
                index: None,
                reason: "the orientation curve's domain differs from the position curve's",
            });
        }
        Ok(RigidMotion { position: Box::new(position), orientation: Box::new(orientation) })
    }

    /// Position and orientation on one cumulative basis: `p = p_0 + Σ Δp_i B̃_i`,
    /// `q = q_0 Π exp(ω_i B̃_i)`.
    pub fn from_basis<B>(basis: B, positions: &[Vec3], rotations: &[Quat], opts: CurveOptions) -> Result<Self>
    where
        B: CumulativeBasis + Clone + Send + Sync + 'static,
    {
        let p = PositionCurve::from_points(basis.clone(), positions)?.with_extrapolate(opts.extrapolate);
        let q = CumulativeCurve::from_rotations(basis, rotations, opts)?;
        Self::new(p, q)
    }

    /// Bézier motion of degree `n` (n + 1 control poses) over `times`.
    pub fn bezier(positions: &[Vec3], rotations: &[Quat], times: (f64, f64), opts: CurveOptions) -> Result<Self> {
        if positions.len() < 2 {
            return Err(Error::TooFew { arg: "positions", got: positions.len(), need: 2 });
        }
        if rotations.len() != positions.len() {
            return Err(Error::WrongCount { arg: "rotations", got: rotations.len(), expected: positions.len() });
        }
        Self::from_basis(BernsteinBasis::new(positions.len() - 1, times.0, times.1)?, positions, rotations, opts)
    }

    /// B-spline motion of order `k` on `knots` with control poses `(positions[i], rotations[i])`.
    pub fn bspline(order: usize, knots: &[f64], positions: &[Vec3], rotations: &[Quat], opts: CurveOptions) -> Result<Self> {
        if rotations.len() != positions.len() {
            return Err(Error::WrongCount { arg: "rotations", got: rotations.len(), expected: positions.len() });
        }
        Self::from_basis(KnotBasis::new(order, knots, positions.len())?, positions, rotations, opts)
    }

    /// Uniform B-spline motion of order `k` with control pose `i` at `t0 + i·dt`; both halves
    /// use reflected phantom ends (the motion starts at pose 0 and ends at pose n). For `k = 4`:
    /// `p_{−1} = 2p_0 − p_1`, `q_{−1} = q_0 q_1⁻¹ q_0` and likewise at the end.
    pub fn uniform_bspline(order: usize, positions: &[Vec3], rotations: &[Quat], t0: f64, dt: f64, opts: CurveOptions) -> Result<Self> {
        if rotations.len() != positions.len() {
            return Err(Error::WrongCount { arg: "rotations", got: rotations.len(), expected: positions.len() });
        }
        let p = PositionCurve::with_times(order, positions, t0, dt)?.with_extrapolate(opts.extrapolate);
        let q = CumulativeCurve::with_times(order, rotations, t0, dt, opts)?;
        Self::new(p, q)
    }

    /// The Hermite motion from `a` at `times.0` to `b` at `times.1`: cubic Hermite position
    /// (end velocities) and the paper's Hermite quaternion curve (end body angular velocities,
    /// `revolutions` extra whole turns, §5.2).
    pub fn hermite(a: &MotionEnd, b: &MotionEnd, times: (f64, f64), revolutions: i32, opts: CurveOptions) -> Result<Self> {
        let p = PositionCurve::hermite(a.position, b.position, a.velocity, b.velocity, times)?
            .with_extrapolate(opts.extrapolate);
        let q = CumulativeCurve::hermite(a.rotation, b.rotation, a.omega, b.omega, times, revolutions, opts)?;
        Self::new(p, q)
    }

    /// Piecewise cubic Hermite motion through keyframe poses, C¹, both halves on one
    /// [`PiecewiseHermiteBasis`](crate::PiecewiseHermiteBasis): position [`PositionHermiteSpline`] with `velocities` (world),
    /// orientation [`HermiteSpline`] with body angular velocities `omegas` (rad/s). `None` for
    /// either: the three-point estimates ([`three_point_velocities`](crate::position::three_point_velocities),
    /// [`catmull_rom_velocities`](crate::catmull_rom_velocities)).
    pub fn hermite_spline(
        times: &[f64],
        positions: &[Vec3],
        velocities: Option<&[Vec3]>,
        rotations: &[Quat],
        omegas: Option<&[Vec3]>,
        opts: CurveOptions,
    ) -> Result<Self> {
        let p = PositionHermiteSpline::new(times, positions, velocities)?.with_extrapolate(opts.extrapolate);
        let q = HermiteSpline::new(times, rotations, omegas, opts)?;
        Self::new(p, q)
    }

    /// The motion through keyframe poses `(positions[i], rotations[i])` at `times[i]` (strictly
    /// increasing, ≥ 2): the cubic case of [`RigidMotion::interpolate_with`] with natural ends
    /// (zero linear and zero angular acceleration at both ends), C².
    pub fn interpolate(times: &[f64], positions: &[Vec3], rotations: &[Quat], opts: CurveOptions) -> Result<Self> {
        let natural = KeyframeEnd::default();
        let o = InterpolateOptions { curve: opts, ..Default::default() };
        Self::interpolate_with(times, positions, rotations, 4, natural, natural, &o).map(|(m, _)| m)
    }

    /// The order-`k` (3..=6) B-spline motion through keyframe poses: position
    /// [`PositionCurve::interpolate_ends`] in R³ and orientation `BSpline::interpolate` in
    /// SO(3) (paper Fig. 10), both on the same knots
    /// ([`interpolation_knots`](crate::position::interpolation_knots): `k`-fold ends,
    /// interior knots at the keyframe times for even `k`, at the midpoints for odd `k`), C^{k−2},
    /// with the end conditions `start`, `end` for each half. A half that is periodic (both ends
    /// [`EndCondition::Periodic`]; even orders, last keyframe pose the same as the first) is
    /// closed on the periodic knots instead (the times continued by the period:
    /// [`PositionCurve::interpolate_periodic`] and the periodic `BSpline::interpolate`), C^{k−2}
    /// across the seam. `opts` holds the orientation solver's settings (the position half is a
    /// linear solve); the [`SolveReport`] is the orientation half's.
    pub fn interpolate_with(
        times: &[f64],
        positions: &[Vec3],
        rotations: &[Quat],
        order: usize,
        start: KeyframeEnd,
        end: KeyframeEnd,
        opts: &InterpolateOptions,
    ) -> Result<(Self, SolveReport)> {
        if !(3..=6).contains(&order) {
            return Err(Error::OrderOutOfRange { arg: "order", got: order, min: 3, max: 6 });
        }
        if rotations.len() != times.len() {
            return Err(Error::WrongCount { arg: "rotations", got: rotations.len(), expected: times.len() });
        }
        let p = PositionCurve::interpolate_ends(times, positions, order, start.position, end.position)?
            .with_extrapolate(opts.curve.extrapolate);
        let (q, report) = CumulativeCurve::interpolate_with(times, rotations, order, start.orientation, end.orientation, opts)?;
        Ok((Self::new(p, q)?, report))
    }

    /// Rough work of one evaluation (position and orientation; see [`Curve::work_per_point`]).
    pub fn work_per_point(&self) -> usize {
        self.position.work_per_point() + self.orientation.work_per_point()
    }

    /// The domain `(t_start, t_end)`.
    pub fn domain(&self) -> (f64, f64) {
        self.position.domain()
    }

    /// The position curve.
    pub fn position_curve(&self) -> &(dyn PositionPath + Send + Sync) {
        self.position.as_ref()
    }

    /// The orientation curve.
    pub fn orientation_curve(&self) -> &(dyn Curve + Send + Sync) {
        self.orientation.as_ref()
    }

    /// The pose at `t`.
    pub fn pose(&self, t: f64) -> Result<Pose> {
        Ok(Pose { position: self.position.position(t)?, rotation: self.orientation.eval(t)? })
    }

    /// Pose with linear and angular derivatives up to `order` (0..=3) at `t`.
    pub fn kinematics(&self, t: f64, order: usize) -> Result<MotionKinematics> {
        Ok(MotionKinematics {
            linear: self.position.position_kinematics(t, order)?,
            angular: self.orientation.kinematics(t, order)?,
        })
    }

    /// Calls `f(i, kinematics(ts[i]))` for every time (all checked first; sorted times reuse the
    /// span search). Allocates one buffer of `ts.len()` position kinematics.
    pub fn for_each_kinematics(&self, ts: &[f64], order: usize, f: &mut dyn FnMut(usize, &MotionKinematics)) -> Result<()> {
        let mut lin = vec![PositionKinematics::default(); ts.len()];
        self.position.for_each_position(ts, order, &mut |i, k| lin[i] = *k)?;
        self.orientation.for_each_kinematics(ts, order, &mut |i, k| f(i, &MotionKinematics { linear: lin[i], angular: *k }))
    }

    /// Poses at many times into `out` (same length).
    pub fn poses(&self, ts: &[f64], out: &mut [Pose]) -> Result<()> {
        if out.len() != ts.len() {
            return Err(Error::WrongCount { arg: "out", got: out.len(), expected: ts.len() });
        }
        self.for_each_kinematics(ts, 0, &mut |i, k| out[i] = k.pose())
    }

    /// World positions `p(t) + R(t) x` of body points `points` at time `t`, into `out`.
    pub fn transform_points(&self, t: f64, points: &[Vec3], out: &mut [Vec3]) -> Result<()> {
        if out.len() != points.len() {
            return Err(Error::WrongCount { arg: "out", got: out.len(), expected: points.len() });
        }
        check_points("points", points)?;
        let pose = self.pose(t)?;
        for (o, &x) in out.iter_mut().zip(points) {
            *o = pose.transform_point(x);
        }
        Ok(())
    }

    /// The world pose at `t` of a frame fixed in the body (`frame` relative to the body).
    pub fn transform_frame(&self, t: f64, frame: &Pose) -> Result<Pose> {
        Ok(self.pose(t)?.compose(frame))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rot(v: [f64; 3]) -> Quat {
        Quat::from_rotation_vector(Vec3::from_array(v))
    }

    fn same_rot(a: Quat, b: Quat) -> bool {
        a.dot(b).abs() > 1.0 - 1e-12
    }

    fn keyframes() -> (Vec<f64>, Vec<Vec3>, Vec<Quat>) {
        let t = vec![0.0, 0.7, 1.5, 2.0, 3.2, 4.0];
        let p = t.iter().map(|&x: &f64| Vec3::new(x, x.sin(), 0.2 * x * x)).collect();
        let q = t.iter().map(|&x: &f64| rot([0.3 * x, (1.3 * x).sin(), 0.5 * x.cos()])).collect();
        (t, p, q)
    }

    #[test]
    fn interpolate_passes_through_keyframes_and_is_c2() {
        let (t, p, q) = keyframes();
        let m = RigidMotion::interpolate(&t, &p, &q, Default::default()).unwrap();
        for i in 0..t.len() {
            let pose = m.pose(t[i]).unwrap();
            assert!((pose.position - p[i]).norm() < 1e-10);
            assert!(same_rot(pose.rotation, q[i]), "i={i}");
        }
        for &tk in &t[1..t.len() - 1] {
            let (a, b) = (m.kinematics(tk - 1e-9, 2).unwrap(), m.kinematics(tk + 1e-9, 2).unwrap());
            assert!((a.angular.omega - b.angular.omega).norm() < 1e-6);
            assert!((a.linear.velocity - b.linear.velocity).norm() < 1e-6);
            // C²: accelerations agree across the knots too
            assert!((a.angular.alpha - b.angular.alpha).norm() < 1e-5);
            assert!((a.linear.acceleration - b.linear.acceleration).norm() < 1e-5);
        }
        // natural ends: zero linear and angular acceleration
        let (ka, kb) = (m.kinematics(t[0], 2).unwrap(), m.kinematics(t[t.len() - 1], 2).unwrap());
        assert!(ka.angular.alpha.norm() < 1e-8 && kb.angular.alpha.norm() < 1e-8);
        assert!(ka.linear.acceleration.norm() < 1e-8 && kb.linear.acceleration.norm() < 1e-8);
        // the orientation half is the core's interpolating B-spline
        let c = crate::BSpline::interpolate(&t, &q, 4, EndCondition::Natural, EndCondition::Natural, Default::default()).unwrap();
        for s in 0..20 {
            let x = 4.0 * s as f64 / 19.0;
            assert!(same_rot(m.pose(x).unwrap().rotation, c.eval(x).unwrap()));
        }
        // clamped ends and other orders
        let w = Vec3::new(0.3, -0.2, 1.0);
        let v = Vec3::new(1.0, 2.0, 0.0);
        let e = KeyframeEnd { position: EndCondition::Clamped(v), orientation: EndCondition::Clamped(w) };
        for k in 3..=6 {
            let m = RigidMotion::interpolate_with(&t, &p, &q, k, e, e, &Default::default()).unwrap().0;
            let ka = m.kinematics(0.0, 1).unwrap();
            assert!((ka.linear.velocity - v).norm() < 1e-9 && (ka.angular.omega - w).norm() < 1e-9, "k={k}");
        }
        // periodic needs a closed keyframe sequence and both ends
        let per = KeyframeEnd { position: EndCondition::Periodic, orientation: EndCondition::Periodic };
        assert!(matches!(RigidMotion::interpolate_with(&t, &p, &q, 4, per, per, &Default::default()), Err(Error::InvalidValue { arg: "positions", index: Some(5), .. })));
        assert!(matches!(RigidMotion::interpolate_with(&t, &p, &q, 4, per, e, &Default::default()), Err(Error::InvalidValue { arg: "start", .. })));
        // 2 and 3 keyframes work too
        for n in [2, 3] {
            let m = RigidMotion::interpolate(&t[..n], &p[..n], &q[..n], Default::default()).unwrap();
            assert!((m.pose(t[n - 1]).unwrap().position - p[n - 1]).norm() < 1e-12);
        }
    }

    #[test]
    fn hermite_spline_motion_rates_at_keyframes() {
        let (t, p, q) = keyframes();
        let v: Vec<Vec3> = (0..t.len()).map(|i| Vec3::new(1.0, i as f64, -0.5)).collect();
        let w: Vec<Vec3> = (0..t.len()).map(|i| Vec3::new(0.2 * i as f64, 0.5, 0.0)).collect();
        let m = RigidMotion::hermite_spline(&t, &p, Some(&v), &q, Some(&w), Default::default()).unwrap();
        for i in 0..t.len() {
            let k = m.kinematics(t[i], 1).unwrap();
            assert!((k.linear.position - p[i]).norm() < 1e-12 && same_rot(k.angular.q, q[i]));
            assert!((k.linear.velocity - v[i]).norm() < 1e-10 && (k.angular.omega - w[i]).norm() < 1e-9, "i={i}");
        }
    }

    #[test]
    fn point_velocity_matches_finite_differences() {
        let (t, p, q) = keyframes();
        let m = RigidMotion::interpolate(&t, &p, &q, Default::default()).unwrap();
        let x = Vec3::new(0.3, -1.0, 0.5);
        let (tc, h) = (1.1, 1e-5);
        let k = m.kinematics(tc, 2).unwrap();
        let w = |t| m.pose(t).unwrap().transform_point(x);
        let fd = (w(tc + h) - w(tc - h)) / (2.0 * h);
        assert!((k.point_velocity(x) - fd).norm() < 1e-6 * (1.0 + fd.norm()));
        let fd2 = (w(tc + h) - w(tc) * 2.0 + w(tc - h)) / (h * h);
        assert!((k.point_acceleration(x) - fd2).norm() < 1e-3 * (1.0 + fd2.norm()));
        let mut out = [Vec3::ZERO; 1];
        m.transform_points(tc, &[x], &mut out).unwrap();
        assert!((out[0] - w(tc)).norm() < 1e-14);
        let f = Pose { position: x, rotation: rot([0.1, 0.2, 0.3]) };
        let g = m.transform_frame(tc, &f).unwrap();
        assert!((g.position - w(tc)).norm() < 1e-14);
        let back = m.pose(tc).unwrap().inverse().compose(&g);
        assert!((back.position - x).norm() < 1e-12 && same_rot(back.rotation, f.rotation));
    }

    #[test]
    fn bad_input_never_panics() {
        let (t, p, q) = keyframes();
        let nan = Vec3::new(f64::NAN, 0.0, 0.0);
        let times_sets: Vec<Vec<f64>> = vec![vec![], vec![0.0], vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0, f64::INFINITY], t.clone()];
        for ts in &times_sets {
            for n in [0usize, 1, 2, ts.len()] {
                let (pp, qq) = (&p[..n.min(p.len())], &q[..n.min(q.len())]);
                let _ = RigidMotion::interpolate(ts, pp, qq, Default::default());
                let _ = RigidMotion::hermite_spline(ts, pp, Some(pp), qq, Some(pp), Default::default());
                let _ = RigidMotion::hermite_spline(ts, pp, None, qq, None, Default::default());
                for k in [0usize, 1, 2, 3, 4, 7, 16, 17, 100] {
                    let _ = PositionCurve::interpolate(k, ts, pp);
                    let _ = PositionCurve::interpolate_ends(ts, pp, k, EndCondition::Natural, EndCondition::Clamped(nan));
                    let _ = RigidMotion::bspline(k, ts, pp, qq, Default::default());
                    let _ = RigidMotion::uniform_bspline(k, pp, qq, 0.0, 1.0, Default::default());
                }
            }
        }
        let m = RigidMotion::interpolate(&t, &p, &q, Default::default()).unwrap();
        for x in [f64::NAN, f64::INFINITY, -1.0, 1e300] {
            assert!(m.pose(x).is_err());
            assert!(m.kinematics(x, 2).is_err());
        }
        assert!(m.kinematics(1.0, 4).is_err());
        let mut out = [Vec3::ZERO; 1];
        assert!(m.transform_points(1.0, &[nan], &mut out).is_err());
        assert!(m.transform_points(1.0, &[Vec3::ZERO, Vec3::ZERO], &mut out).is_err());
    }

    #[test]
    fn hermite_motion_end_rates() {
        let a = MotionEnd { position: Vec3::ZERO, rotation: Quat::IDENTITY, velocity: Vec3::new(3.0, 4.0, 0.0), omega: Vec3::new(0.0, 0.0, 40.0) };
        let b = MotionEnd { position: Vec3::new(2.0, 0.0, 0.0), rotation: rot([0.0, 0.5, 0.0]), velocity: Vec3::new(-3.0, 4.0, 0.0), omega: Vec3::new(0.0, 0.0, 40.0) };
        let m = RigidMotion::hermite(&a, &b, (0.0, 2.0), 6, Default::default()).unwrap();
        let (ka, kb) = (m.kinematics(0.0, 1).unwrap(), m.kinematics(2.0, 1).unwrap());
        assert!((ka.linear.velocity - a.velocity).norm() < 1e-12 && (kb.linear.velocity - b.velocity).norm() < 1e-12);
        assert!((ka.angular.omega - a.omega).norm() < 1e-10 && (kb.angular.omega - b.omega).norm() < 1e-10);
        assert!(same_rot(kb.angular.q, b.rotation));
    }

    #[test]
    fn bspline_motion_shares_the_basis_and_checks_domains() {
        let (_, p, q) = keyframes();
        let knots = [0.0, 0.0, 0.0, 0.0, 1.0, 2.5, 4.0, 4.0, 4.0, 4.0];
        let m = RigidMotion::bspline(4, &knots, &p, &q, Default::default()).unwrap();
        assert_eq!(m.domain(), (0.0, 4.0));
        assert!((m.pose(4.0).unwrap().position - p[5]).norm() < 1e-12);
        let u = RigidMotion::uniform_bspline(4, &p, &q, 0.0, 1.0, Default::default()).unwrap();
        assert!(same_rot(u.pose(5.0).unwrap().rotation, q[5]));
        let short = PositionCurve::bezier(&p[..2], (0.0, 1.0)).unwrap();
        let other = crate::Bezier::new(&q[..2], (0.0, 2.0), Default::default()).unwrap();
        assert!(matches!(RigidMotion::new(short, other), Err(Error::InvalidValue { arg: "orientation", .. })));
        assert!(matches!(RigidMotion::bspline(4, &knots, &p, &q[..5], Default::default()), Err(Error::WrongCount { arg: "rotations", .. })));
        assert!(matches!(m.pose(5.0), Err(Error::OutOfDomain { .. })));
    }
}

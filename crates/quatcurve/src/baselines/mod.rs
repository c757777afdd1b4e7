//! **Baselines**: the comparison curves of the paper, *not* in cumulative form.
//!
//! These are the recursive-slerp constructions the paper measures itself against (DESIGN.md §5):
//!
//! * [`SlerpBezier`] — Shoemake (1985): a Bézier curve by de Casteljau's algorithm with slerp
//!   in place of linear interpolation (any number of control rotations; the cubic is the usual one).
//! * [`ShoemakeSpline`] — Shoemake's spline through keyframes: cubic [`SlerpBezier`] segments
//!   `(q_n, a_n, b_{n+1}, q_{n+1})` with `a_n = Bisect(Double(q_{n−1}, q_n), q_{n+1})` shortened to
//!   `slerp(q_n, a_n, s)` (the shortening `s` is a parameter, default 1/3) and
//!   `b_n = Double(a_n, q_n)`.
//! * [`Squad`] — Shoemake's squad through keyframes with inner points
//!   `s_i = q_i exp(−(log(q_i⁻¹q_{i+1}) + log(q_i⁻¹q_{i−1}))/4)`.
//! * [`SchlagBSpline`] — Schlag (1992): the uniform cubic B-spline by de Boor's algorithm with slerp.
//!
//! Piecewise slerp needs no baseline of its own: it *is* a cumulative curve
//! ([`crate::BSpline::piecewise_slerp`], the order-2 B-spline).
//!
//! All four implement [`Curve`](crate::Curve), so they are evaluated, differentiated and measured
//! ([`crate::dynamics`]) exactly like the cumulative curves.
//!
//! **Derivatives** are exact, not numerical: each construction is evaluated once in truncated
//! Taylor arithmetic of order 3 (forward-mode automatic differentiation, module `jet`), giving
//! `q, q', q'', q'''` to rounding error; then `ω = q⁻¹q'` is formed in the same arithmetic and
//! `Ω = 2ω`, `Ω̇ = 2ω'`, `Ω̈ = 2ω''` (physical, body frame). Accuracy is that of `f64` arithmetic
//! through the recursion (relative ~1e−14 in the tests against finite differences of independent
//! naive implementations), except at a slerp between antipodal quaternions, where slerp itself is
//! undefined.
//!
//! Conventions: slerps are plain S³ geodesics `a·exp(u·log(a⁻¹b))`; keyframes/control rotations
//! are sign-aligned (`q_i·q_{i−1} ≥ 0`) unless `keep_signs`; times are the user's, each segment
//! `[t_i, t_{i+1}]` mapped to `u ∈ [0, 1]`. At a joint the segment to the right is used
//! (the last segment at the domain end).

/// The [`Curve`](crate::Curve) methods a keyframe baseline (a `seg: Segments` field) takes from
/// its segments: domain, extrapolation and break points (the keyframe times).
macro_rules! segments_curve_methods {
    () => {
        fn domain(&self) -> (f64, f64) {
            self.seg.domain()
        }
        fn extrapolate(&self) -> Extrapolate {
            self.seg.extrapolate
        }
        fn breakpoints(&self) -> Vec<f64> {
            self.seg.times.clone()
        }
    };
}

mod jet;
mod schlag;
mod shoemake;
mod squad;

pub use schlag::SchlagBSpline;
pub use shoemake::{bisect, double, ShoemakeSpline, SlerpBezier, DEFAULT_SHORTENING};
pub use squad::Squad;

use crate::curve::Kinematics;
use crate::error::{check_times, Error, Result};
use crate::quat::Vec3;
use jet::{Jet, QJet};

/// Body angular velocities Ω (physical, rad/s) imposed at the first and last keyframe of a
/// [`ShoemakeSpline`] or [`Squad`] (`None`: the reflected-phantom default). The inner control
/// rotation of the end segment is then set from the rate: the spacecraft slew, two attitudes
/// with given end rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EndRates {
    /// Ω at the first keyframe (rad/s, body frame).
    pub start: Option<Vec3>,
    /// Ω at the last keyframe (rad/s, body frame).
    pub end: Option<Vec3>,
}

/// Checks an end rate's S³ step `v` (argument `arg`): the rate finite, and `|v| < π` so that
/// `log(exp(v)) = v` and the curve built from `exp(v)` has the rate asked for.
fn check_end_step(arg: &'static str, omega: Vec3, v: Vec3) -> Result<()> {
    if let Some(i) = [omega.x, omega.y, omega.z].iter().position(|c| !c.is_finite()) {
        return Err(Error::NonFinite { arg, index: i });
    }
    if !(v.norm() < core::f64::consts::PI) {
        return Err(Error::InvalidValue {
            arg,
            index: None,
            reason: "too fast for the end segment: its inner control rotation would be half a turn of S³ or more away",
        });
    }
    Ok(())
}

/// Keyframe times of a piecewise baseline and its extrapolation setting: the domain, the break
/// points and the segment search shared by [`ShoemakeSpline`] and [`Squad`].
#[derive(Clone, Debug, PartialEq)]
struct Segments {
    times: Vec<f64>,
    extrapolate: crate::curve::Extrapolate,
}

impl Segments {
    fn domain(&self) -> (f64, f64) {
        (self.times[0], *self.times.last().unwrap())
    }

    /// The segment `i` containing `t` (stored in `hint`) and its local parameter jet.
    fn locate(&self, t: f64, hint: &mut usize) -> (usize, Jet) {
        let i = crate::basis::locate_segment(&self.times, t, *hint);
        *hint = i;
        (i, segment_parameter(self.times[i], self.times[i + 1], t))
    }
}

/// The local parameter `u = (t − a)/(b − a)` of a segment as an affine jet in `t`.
fn segment_parameter(a: f64, b: f64, t: f64) -> Jet {
    let h = b - a;
    Jet::affine((t - a) / h, 1.0 / h)
}

/// Kinematics of a quaternion jet, zeroing fields above `order`.
fn to_kinematics(q: QJet, order: usize) -> Kinematics {
    let mut k = q.kinematics();
    if order < 3 {
        k.jerk = crate::quat::Vec3::ZERO;
    }
    if order < 2 {
        k.alpha = crate::quat::Vec3::ZERO;
    }
    if order < 1 {
        k.omega = crate::quat::Vec3::ZERO;
    }
    k
}

/// Checks keyframe times: at least two, strictly increasing, finite, and as many as rotations.
fn check_keyframes(times: &[f64], n_rot: usize) -> Result<()> {
    if times.len() < 2 {
        return Err(Error::TooFew { arg: "times", got: times.len(), need: 2 });
    }
    if times.len() != n_rot {
        return Err(Error::WrongCount { arg: "rotations", got: n_rot, expected: times.len() });
    }
    check_times("times", times, true)
}

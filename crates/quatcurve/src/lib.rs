//! # quatcurve
//!
//! Smooth unit-quaternion curves with exact derivatives, in the *cumulative form* of
//! Kim, Kim & Shin, "A General Construction Scheme for Unit Quaternion Curves with Simple High
//! Order Derivatives" (SIGGRAPH 1995):
//!
//! `q(t) = q_0 · Π_{i=1..n} exp(ω_i B̃_i(t))`, `ω_i = log(q_{i−1}⁻¹ q_i)`, `B̃_i = Σ_{j≥i} B_j`,
//!
//! which turns any weighted-sum basis (Bézier, Hermite, B-spline, your own) into an orientation
//! curve that keeps the basis' continuity and locality. One engine ([`CumulativeCurve`])
//! evaluates orientation, body angular velocity, acceleration and jerk for every basis.
//!
//! Conventions: Hamilton quaternions, `q v q⁻¹` rotates `v`; every public angular
//! velocity/acceleration/jerk is *physical* and in the *body* frame (rad/s, rad/s², rad/s³):
//! `Ω = 2 q⁻¹ q'`. [`Kinematics::to_world`] gives world-frame values.
//!
//! ## Bézier
//! ```
//! use quatcurve::{Bezier, Curve, Quat, Vec3};
//! let q: Vec<Quat> = [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.5, 0.5, 0.0], [0.0, 1.0, 0.5]]
//!     .iter().map(|r| Quat::from_rotation_vector(Vec3::from_array(*r))).collect();
//! let c = Bezier::new(&q, (0.0, 1.0), Default::default()).unwrap();
//! let k = c.kinematics(0.25, 2).unwrap(); // q, Ω (rad/s), Ω̇ (rad/s²), body frame
//! assert!((k.q.norm() - 1.0).abs() < 1e-15);
//! ```
//!
//! ## Hermite segment (end rotations, end angular velocities, extra turns): a cubic Bézier
//! ```
//! use quatcurve::{Bezier, Curve, Quat, Vec3};
//! let c = Bezier::hermite(Quat::IDENTITY, Quat::IDENTITY, Vec3::new(0.0, 0.0, 30.0),
//!     Vec3::new(0.0, 0.0, 30.0), (0.0, 1.0), 4, Default::default()).unwrap();
//! assert!((c.kinematics(1.0, 1).unwrap().omega.z - 30.0).abs() < 1e-10);
//! ```
//!
//! ## B-spline (any order, any knots) and the uniform default
//! ```
//! use quatcurve::{BSpline, UniformBSpline, Curve, Quat, Vec3};
//! let q: Vec<Quat> = (0..8).map(|i| Quat::from_rotation_vector(
//!     Vec3::new((i as f64).sin(), 0.3 * i as f64, 0.0))).collect();
//! let uniform = UniformBSpline::new(4, &q, Default::default()).unwrap(); // domain [0, 7]
//! let mut out = vec![Quat::IDENTITY; 100];
//! let ts: Vec<f64> = (0..100).map(|i| 7.0 * i as f64 / 99.0).collect();
//! uniform.eval_many(&ts, &mut out).unwrap();
//! let knots = [0.0, 0.0, 0.0, 1.0, 1.5, 3.0, 3.5, 4.0, 6.0, 6.0, 6.0];
//! let general = BSpline::new(3, &knots, &q, Default::default()).unwrap();
//! assert_eq!(general.domain(), (0.0, 6.0));
//! ```
//!
//! ## Piecewise slerp: the order-2 B-spline
//! ```
//! use quatcurve::{BSpline, Curve, Quat, Vec3};
//! let q = [Quat::IDENTITY, Quat::from_rotation_vector(Vec3::new(0.0, 0.0, 1.0)), Quat::IDENTITY];
//! let c = BSpline::piecewise_slerp(&[0.0, 1.0, 3.0], &q, Default::default()).unwrap();
//! assert!((c.kinematics(2.0, 1).unwrap().omega.z + 0.5).abs() < 1e-14);
//! ```
//!
//! ## Outside the domain
//! [`CurveOptions::extrapolate`] says what a time outside the domain does: an error (the
//! default), [`Extrapolate::Clamp`] (hold the end), [`Extrapolate::Extend`] (continue the end
//! spans' polynomials, as scipy's `RotationSpline`) or [`Extrapolate::Wrap`] (periodic time).
//! ```
//! use quatcurve::{BSpline, Curve, CurveOptions, Extrapolate, Quat, Vec3};
//! let q = [Quat::IDENTITY, Quat::from_rotation_vector(Vec3::new(0.0, 0.0, 1.0))];
//! let opts = CurveOptions { extrapolate: Extrapolate::Extend, ..Default::default() };
//! let c = BSpline::piecewise_slerp(&[0.0, 1.0], &q, opts).unwrap();
//! // the slerp goes on turning at 1 rad/s about z
//! assert!((c.eval(1.5).unwrap().to_rotation_vector().z - 1.5).abs() < 1e-14);
//! ```
//!
//! Your own basis: implement [`CumulativeBasis`] (see the Catmull-Rom example in [`basis`]).
//!
//! ## Baselines and dynamics
//! [`baselines`] holds the paper's *comparison* curves — Shoemake's slerp Bézier and spline,
//! squad, Schlag's slerp B-spline — which are not cumulative but implement the same [`Curve`]
//! trait (exact derivatives). [`dynamics`] measures any curve: torque `τ = IΩ̇ + Ω × IΩ`,
//! `∫|Ω̇|²dt`, `∫|τ|²dt`, peaks, and the jumps of `Ω`, `Ω̇` at its [`Curve::breakpoints`].
//!
//! ## Architecture (each layer uses only the ones below it)
//! ```text
//! motion, sweep                 rigid motions (position + orientation), swept meshes
//! interpolate, fit,             the problems: keyframe rows and end conditions; residual blocks;
//!   minimum_energy              energy quadrature blocks under keyframe constraints
//! solve/                        one banded Newton / Levenberg–Marquardt solver (private):
//!                               band (block LU, twisted), iterate, start, repair, state, rows,
//!                               constrained (SQP on the banded KKT system)
//! bezier, bspline,              thin constructors over the engine; position: the same bases in R³
//!   hermite_spline, position
//! jacobian, dynamics, baselines d/d(controls); torque and energies of any Curve; comparison curves;
//!   energy                      the energies as residual blocks (Gauss–Legendre per span)
//! curve                         the one engine: CumulativeCurve, the rate recursion, Curve trait
//! basis/                        cumulative bases: Bernstein, knot and uniform B-splines,
//!                               piecewise Hermite; phantom ends
//! quat, trig, error, threads    Quat/Vec3 exp/log/slerp; sin/cos; errors; two-way parallel passes
//! ```
//! With the `rayon` feature the solver's large passes run in two halves on rayon's pool
//! (`quatcurve = { features = ["rayon"] }`); without it they use scoped threads.

#![warn(missing_docs)]

pub mod baselines;
pub mod basis;
pub mod bezier;
pub mod bspline;
pub mod clip;
pub mod curve;
pub mod dynamics;
pub mod energy;
pub mod error;
pub mod fit;
pub mod hermite_spline;
pub mod interpolate;
pub mod jacobian;
pub mod lanes;
pub mod minimum_energy;
pub mod motion;
mod origin;
pub mod position;
pub mod quat;
mod solve;
pub mod sweep;
mod threads;
mod trig;

/// Reproducible pseudo-random numbers for unit tests (xorshift64, 53-bit mantissas).
#[cfg(test)]
pub(crate) mod test_rng {
    /// Uniform numbers in `[0, 1)` from `seed` (non-zero).
    pub(crate) fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Uniform numbers in `[−½, ½)`: [`uniform`]`− ½`.
    pub(crate) fn centered(seed: u64) -> impl FnMut() -> f64 {
        let mut u = uniform(seed);
        move || u() - 0.5
    }
}

/// A 3×3 matrix, row-major (`m[row][column]`): the blocks of a [`Jacobian`].
pub type Mat3 = [[f64; 3]; 3];

// (the band module's former path, for the files that still import it from there)

pub use basis::{dense_cumulative_values, ActiveSpan, BernsteinBasis, CumulativeBasis, KnotBasis, PiecewiseHermiteBasis, UniformBasis};
pub use bezier::Bezier;
pub use bspline::{BSpline, UniformBSpline};
pub use curve::{check_derivative_order, normalize_rotations, CumulativeCurve, Curve, CurveOptions, Extrapolate, Form, Kinematics};
#[cfg(feature = "rayon")]
pub use curve::{par_eval_many, par_kinematics_many};
pub use energy::Energy;
pub use error::{Error, Result};
pub use fit::{FitKnots, FitOptions, FitReport, Loss};
pub use hermite_spline::{catmull_rom_velocities, HermiteSpline};
pub use interpolate::{EndCondition, InterpolateOptions, SolveReport};
pub use jacobian::{CurveJacobian, Jacobian};
pub use minimum_energy::{MinimumEnergyOptions, MinimumEnergyReport};
pub use origin::TimeOrigin;
pub use motion::{KeyframeEnd, MotionEnd, MotionKinematics, Pose, RigidMotion};
pub use position::{PositionHermiteSpline, PositionBSpline, PositionBezier, PositionCurve, PositionKinematics, PositionPath, UniformPositionBSpline};
pub use quat::{Quat, Vec3};
pub use sweep::{sweep, Mesh, SweepOptions};

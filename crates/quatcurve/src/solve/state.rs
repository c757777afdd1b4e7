//! The solver's state: the curve's controls with their increments continued from step to step,
//! and the step's per-control trust region.

use super::{System, Work};
use crate::quat::{Quat, Vec3};
use crate::threads::join;

/// Number of distinct increments plus one (index 0 unused): a periodic curve's closing increment
/// `u_{m−1} → ±u_0` is one more than the unknowns' own.
pub(crate) fn psi_len(sys: &System) -> usize {
    if sys.periodic { sys.n_unknowns + 1 } else { sys.n_unknowns }
}

/// Completes a solver state whose unknown controls (`controls[..n_unknowns]`) are set: the
/// repeated controls of a periodic curve, then every distinct increment `ω_s` (S³ units, as
/// `(axis, angle)`) from `controls[s−1]` to `controls[s]` as `increment(s, controls[s−1],
/// controls[s], stored ω_s)` (one of [`increment_near`], [`increment_after`]), then the repeated
/// increments. A state is the solver's curve itself (control quaternions and increments both
/// stored, so increments may exceed 2π and signs are carried continuously).
pub(crate) fn complete(sys: &System, c: &mut Work<'_>, increment: impl Fn(usize, Quat, Quat, Vec3) -> (Vec3, f64) + Sync) {
    let (controls, axes, angles) = c.raw_parts_mut();
    let nu = sys.n_unknowns;
    for i in nu..controls.len() {
        controls[i] = controls[sys.unknown_of(i)] * sys.sign_of(i);
    }
    let np = psi_len(sys);
    let controls = &*controls;
    let mid = if sys.par { np / 2 } else { np };
    let (ax_a, ax_b) = axes[..np].split_at_mut(mid);
    let (an_a, an_b) = angles[..np].split_at_mut(mid);
    let increments = |from: usize, ax: &mut [Vec3], an: &mut [f64]| {
        for (k, (a, t)) in ax.iter_mut().zip(an.iter_mut()).enumerate() {
            let s = from + k;
            if s > 0 {
                (*a, *t) = increment(s, controls[s - 1], controls[s], *a * *t);
            }
        }
    };
    join(sys.par, || increments(0, ax_a, an_a), || increments(mid, ax_b, an_b));
    for i in np..axes.len() {
        let j = (i - 1) % nu + 1;
        (axes[i], angles[i]) = (axes[j], angles[j]);
    }
}

/// The increment `(axis, angle)` (S³ units, `angle ≥ 0`) with `Exp(angle·axis) = a⁻¹ b` as
/// quaternions on the branch nearest `w`. (`Log` written out: `a⁻¹b = (c, v)`, angle
/// `atan2(|v|, c)` — scale-free, so no normalisation — about `v/|v|`, shifted by whole turns
/// towards `w`.)
#[inline]
pub(crate) fn increment_near(a: Quat, b: Quat, w: Vec3) -> (Vec3, f64) {
    increment_of(a.conj() * b, w)
}

/// [`increment_near`] of the quaternion `q = a⁻¹ b` itself.
#[inline]
pub(crate) fn increment_of(q: Quat, w: Vec3) -> (Vec3, f64) {
    let v = q.vec();
    let s = v.norm();
    let th = s.atan2(q.w);
    let axis = if s > 1e-300 {
        v / s
    } else if q.w < 0.0 {
        Vec3::new(1.0, 0.0, 0.0) // exactly −1: any axis (as `Quat::log`)
    } else {
        w.normalized_or_zero()
    };
    let gap = w.dot(axis) - th;
    // whole turns towards `w` (almost always none)
    let turns = if gap.abs() < core::f64::consts::PI { 0.0 } else { (gap / core::f64::consts::TAU).round() };
    let angle = th + core::f64::consts::TAU * turns;
    if angle < 0.0 { (-axis, -angle) } else { (axis, angle) }
}

/// [`increment_near`] of `a⁻¹ b` for controls moved a little from `(a0, b0)`, whose increment
/// was `(axis, angle)`: the angle is continued from the old one by the small difference
/// `atan2(sin(θ − θ₀), cos(θ − θ₀))` of the two (from `cos θ₀ = w₀`, `sin θ₀ = v₀·axis` of
/// `a0⁻¹ b0 = (w₀, v₀)`), as a series, so that no `atan2` is needed on the branch it continues;
/// larger moves (of the angle by 0.01 rad or more, of the axis by 0.01 rad or more) take
/// [`increment_near`].
#[inline]
pub(crate) fn increment_after(a: Quat, b: Quat, (a0, b0): (Quat, Quat), axis: Vec3, angle: f64) -> (Vec3, f64) {
    let (q, q0) = (a.conj() * b, a0.conj() * b0);
    let v = q.vec();
    let s2 = v.norm_squared();
    let along = v.dot(axis);
    // sin θ carries the sign of the side of the old axis the new vector lies on
    let s = s2.sqrt().copysign(along);
    let (c0, s0) = (q0.w, q0.vec().dot(axis));
    // sin, cos of θ − θ₀
    let (y, x) = (s * c0 - q.w * s0, q.w * c0 + s * s0);
    // (only where the axis has hardly turned, within 0.01 rad, so that the branch is the one
    // `increment_near` takes)
    if along * along > 0.9999 * s2 && x > 0.0 && y.abs() < 1e-2 * x {
        let z = y / x;
        let z2 = z * z;
        // atan z (error below z¹¹/11 < 1e-23)
        let d = z * (1.0 - z2 * (1.0 / 3.0 - z2 * (1.0 / 5.0 - z2 * (1.0 / 7.0 - z2 / 9.0))));
        let (axis, angle) = (v / s, angle + d);
        return if angle < 0.0 { (-axis, -angle) } else { (axis, angle) };
    }
    increment_of(q, axis * angle)
}


/// Per-control trust region of a Newton step: no control turns by more than this (radians).
pub(crate) const CLIP: f64 = 0.5;

/// Each control's step shortened to at most [`CLIP`].
pub(crate) fn clip(delta: &mut [Vec3]) {
    for d in delta.iter_mut() {
        let n = d.norm();
        if n > CLIP {
            *d = *d * (CLIP / n);
        }
    }
}


#[cfg(test)]
mod tests {
    use super::*;

    /// `increment_after` continues the old increment's branch and agrees with `increment_near`
    /// (hinted by the old increment) for small and large moves, old angles in `[0, π]`, in
    /// `(π, 2π)` (the vector part then points against the axis) and a whole turn further, and an
    /// angle that passes through zero (the axis flips).
    #[test]
    fn increment_after_agrees_with_increment_near() {
        let mut next = crate::test_rng::centered(0x9e37_79b9_7f4a_7c15u64);
        let mut fast = 0;
        for case in 0..4000 {
            let rv = |s: f64, next: &mut dyn FnMut() -> f64| Vec3::new(next(), next(), next()) * s;
            let a0 = Quat::from_rotation_vector(rv(6.0, &mut next));
            // the old increment (S³ units): its own branch in [0, π], an angle in (π, 2π), or a
            // whole turn (2π) further
            let d0 = rv([1e-3, 0.3, 5.0][(case / 15) % 3], &mut next);
            let (axis, angle) = match case % 3 {
                0 => (d0.normalized_or_zero(), 0.5 * d0.norm()),
                1 => (d0.normalized_or_zero(), core::f64::consts::PI + 0.5 * d0.norm().min(3.0)),
                _ => (d0.normalized_or_zero(), core::f64::consts::TAU + 0.5 * d0.norm()),
            };
            let b0 = a0 * Quat::exp(axis * angle);
            let (ax0, th0) = increment_near(a0, b0, axis * angle);
            // (the branch increment_near takes; near angle π the axis is found only to ~1e-16/sin)
            assert!((ax0 * th0 - axis * angle).norm() < 1e-9, "case {case}: the old increment");
            let size = [1e-9, 1e-6, 1e-4, 3e-3, 0.3][case % 5];
            let a = a0 * Quat::from_rotation_vector(rv(size, &mut next));
            let b = b0 * Quat::from_rotation_vector(rv(size, &mut next));
            let (ax1, th1) = increment_after(a, b, (a0, b0), axis, angle);
            let (ax2, th2) = increment_near(a, b, axis * angle);
            let err = (ax1 * th1 - ax2 * th2).norm();
            assert!(err < 1e-14 * th2.max(1.0), "case {case}: {ax1:?} {th1} vs {ax2:?} {th2} ({err:e})");
            assert!(th1 >= 0.0 && (ax1.norm() - 1.0).abs() < 1e-14, "case {case}");
            assert!(Quat::exp(ax1 * th1).dot(a.conj() * b) > 1.0 - 1e-14, "case {case}: not a⁻¹b");
            fast += usize::from(size < 1e-3 && th0 > 1e-2);
        }
        assert!(fast > 1000);
        // through zero: the angle shrinks past 0, the axis flips
        let (a0, axis) = (Quat::IDENTITY, Vec3::new(0.0, 0.6, 0.8));
        let b0 = Quat::exp(axis * 1e-4);
        let b = Quat::exp(axis * -1e-4);
        let (ax1, th1) = increment_after(a0, b, (a0, b0), axis, 1e-4);
        assert!((ax1 + axis).norm() < 1e-12 && (th1 - 1e-4).abs() < 1e-16, "{ax1:?} {th1}");
    }
}
//! Hamilton quaternions and 3-vectors in `f64`.
//!
//! Conventions (fixed across the crate):
//! - `Quat { w, x, y, z }` is `w + xi + yj + zk`; products are Hamilton products.
//! - A unit quaternion `q` rotates a vector `v` as `q v q⁻¹` (active rotation).
//! - [`Quat::exp`] and [`Quat::log`] work in S³ units: `exp(v) = (cos|v|, v̂ sin|v|)` is the
//!   rotation by the *physical* angle `2|v|` about `v̂`. [`Quat::from_rotation_vector`] and
//!   [`Quat::to_rotation_vector`] use the physical angle (radians) like scipy's `as_rotvec`.

use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// A vector in R³ (also used for pure quaternions `(0, x, y, z)`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3 {
    /// First component.
    pub x: f64,
    /// Second component.
    pub y: f64,
    /// Third component.
    pub z: f64,
}

impl Vec3 {
    /// The zero vector.
    pub const ZERO: Vec3 = Vec3 { x: 0.0, y: 0.0, z: 0.0 };

    /// Builds a vector from its components.
    #[inline]
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Vec3 { x, y, z }
    }

    /// Builds a vector from an array `[x, y, z]`.
    #[inline]
    pub const fn from_array(a: [f64; 3]) -> Self {
        Vec3 { x: a[0], y: a[1], z: a[2] }
    }

    /// The components as `[x, y, z]`.
    #[inline]
    pub const fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }

    /// Dot product `a·b`.
    #[inline]
    pub fn dot(self, o: Vec3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Cross product `a × b`.
    #[inline]
    pub fn cross(self, o: Vec3) -> Vec3 {
        Vec3::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }

    /// Squared Euclidean norm `|v|²`.
    #[inline]
    pub fn norm_squared(self) -> f64 {
        self.dot(self)
    }

    /// Euclidean norm `|v|`.
    #[inline]
    pub fn norm(self) -> f64 {
        self.norm_squared().sqrt()
    }

    /// `v / |v|`, or zero for the zero vector.
    #[inline]
    pub fn normalized_or_zero(self) -> Vec3 {
        let n = self.norm();
        if n > 0.0 {
            self * (1.0 / n)
        } else {
            Vec3::ZERO
        }
    }

    /// True when every component is finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

impl Add for Vec3 {
    type Output = Vec3;
    #[inline]
    fn add(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl AddAssign for Vec3 {
    #[inline]
    fn add_assign(&mut self, o: Vec3) {
        *self = *self + o;
    }
}
impl Sub for Vec3 {
    type Output = Vec3;
    #[inline]
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl SubAssign for Vec3 {
    #[inline]
    fn sub_assign(&mut self, o: Vec3) {
        *self = *self - o;
    }
}
impl Neg for Vec3 {
    type Output = Vec3;
    #[inline]
    fn neg(self) -> Vec3 {
        Vec3::new(-self.x, -self.y, -self.z)
    }
}
impl Mul<f64> for Vec3 {
    type Output = Vec3;
    #[inline]
    fn mul(self, s: f64) -> Vec3 {
        Vec3::new(self.x * s, self.y * s, self.z * s)
    }
}
impl Mul<Vec3> for f64 {
    type Output = Vec3;
    #[inline]
    fn mul(self, v: Vec3) -> Vec3 {
        v * self
    }
}
impl Div<f64> for Vec3 {
    type Output = Vec3;
    #[inline]
    fn div(self, s: f64) -> Vec3 {
        Vec3::new(self.x / s, self.y / s, self.z / s)
    }
}

/// A Hamilton quaternion `w + xi + yj + zk`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quat {
    /// Scalar part.
    pub w: f64,
    /// Coefficient of `i`.
    pub x: f64,
    /// Coefficient of `j`.
    pub y: f64,
    /// Coefficient of `k`.
    pub z: f64,
}

impl Default for Quat {
    fn default() -> Self {
        Quat::IDENTITY
    }
}

impl Quat {
    /// The identity rotation `1`.
    pub const IDENTITY: Quat = Quat { w: 1.0, x: 0.0, y: 0.0, z: 0.0 };

    /// Builds `w + xi + yj + zk`.
    #[inline]
    pub const fn new(w: f64, x: f64, y: f64, z: f64) -> Self {
        Quat { w, x, y, z }
    }

    /// The pure quaternion `(0, v)`.
    #[inline]
    pub const fn pure(v: Vec3) -> Self {
        Quat { w: 0.0, x: v.x, y: v.y, z: v.z }
    }

    /// The scalar-last array `[x, y, z, w]` (scipy's order).
    #[inline]
    pub const fn to_xyzw(self) -> [f64; 4] {
        [self.x, self.y, self.z, self.w]
    }

    /// From a scalar-last array `[x, y, z, w]` (scipy's order); not normalised.
    #[inline]
    pub const fn from_xyzw(a: [f64; 4]) -> Self {
        Quat { w: a[3], x: a[0], y: a[1], z: a[2] }
    }

    /// The vector part `(x, y, z)`.
    #[inline]
    pub const fn vec(self) -> Vec3 {
        Vec3 { x: self.x, y: self.y, z: self.z }
    }

    /// Four-dimensional dot product `p·q` (cosine of the S³ angle between unit quaternions).
    #[inline]
    pub fn dot(self, o: Quat) -> f64 {
        self.w * o.w + self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Euclidean norm `|q|`.
    #[inline]
    pub fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }

    /// True when every component is finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.w.is_finite() && self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }

    /// `q / |q|`; `None` for a zero or non-finite quaternion.
    pub fn try_normalize(self) -> Option<Quat> {
        if !self.is_finite() {
            return None;
        }
        // Scale first so that huge or tiny inputs do not overflow the squared norm. Divide (not
        // multiply by 1/m): 1/m overflows to infinity for subnormal m.
        let m = self.w.abs().max(self.x.abs()).max(self.y.abs()).max(self.z.abs());
        if m == 0.0 || !m.is_finite() {
            return None;
        }
        let s = Quat::new(self.w / m, self.x / m, self.y / m, self.z / m);
        Some(s * (1.0 / s.norm()))
    }

    /// Conjugate `q* = (w, −x, −y, −z)`; the inverse of a unit quaternion.
    #[inline]
    pub fn conj(self) -> Quat {
        Quat::new(self.w, -self.x, -self.y, -self.z)
    }

    /// Inverse `q⁻¹ = q* / |q|²`.
    #[inline]
    pub fn inverse(self) -> Quat {
        self.conj() * (1.0 / self.dot(self))
    }

    /// Exponential of the pure quaternion `v` (S³ units): `(cos|v|, v̂ sin|v|)`,
    /// the rotation by the physical angle `2|v|` radians about `v̂`. Below `|v| = 1e-4` by a
    /// series (no square root, no `sin_cos`: the common case of small corrections).
    #[inline]
    pub fn exp(v: Vec3) -> Quat {
        let t2 = v.norm_squared();
        let (c, k) = if t2 < 1e-8 {
            // cos θ = 1 − θ²/2 + θ⁴/24, sin θ / θ = 1 − θ²/6 + θ⁴/120 (next terms < 1e-27)
            (1.0 - t2 * (0.5 - t2 / 24.0), 1.0 - t2 * (1.0 / 6.0 - t2 / 120.0))
        } else {
            let th = t2.sqrt();
            let (s, c) = crate::trig::sin_cos(th);
            (c, s / th)
        };
        Quat::new(c, v.x * k, v.y * k, v.z * k)
    }

    /// `exp(θ·axis)` for a unit `axis` and angle `θ` (S³ units): `(cos θ, axis·sin θ)`.
    #[inline]
    pub fn from_axis_angle_s3(axis: Vec3, theta: f64) -> Quat {
        let (s, c) = theta.sin_cos();
        Quat::new(c, axis.x * s, axis.y * s, axis.z * s)
    }

    /// Logarithm of a unit quaternion (S³ units): the `v` with `|v| ≤ π` and `exp(v) = q`.
    /// Uses `atan2`, so it is accurate near angle 0 and near π; below an angle of 1e-2 (`w > 0`)
    /// a series instead (no `atan2`: the common case of small errors). The input is normalised
    /// first.
    #[inline]
    pub fn log(self) -> Vec3 {
        (self * (1.0 / self.norm())).log_unit()
    }

    /// [`Quat::log`] of a quaternion already of unit norm (to round-off): not normalised again.
    #[inline]
    pub(crate) fn log_unit(self) -> Vec3 {
        let (w, v) = (self.w, self.vec());
        let s2 = v.norm_squared();
        if w > 0.0 && s2 < 1e-4 {
            // θ / sin θ with θ = asin s: 1 + s²/6 + 3s⁴/40 + 5s⁶/112 + 35s⁸/1152 (error < s¹⁰ ≈ 1e-20)
            return v * (1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0 + s2 * 35.0 / 1152.0))));
        }
        let s = s2.sqrt();
        if s == 0.0 {
            // exactly −1: any axis; choose x.
            return Vec3::new(core::f64::consts::PI, 0.0, 0.0);
        }
        v * (s.atan2(w) / s)
    }

    /// Power `q^α = exp(α log q)` of a unit quaternion.
    #[inline]
    pub fn powf(self, alpha: f64) -> Quat {
        Quat::exp(self.log() * alpha)
    }

    /// Spherical linear interpolation `slerp(a, b, t) = a·exp(t·log(a⁻¹ b))` (the geodesic of S³;
    /// no sign flip: it follows the S³ arc from `a` to `b` as given).
    #[inline]
    pub fn slerp(self, b: Quat, t: f64) -> Quat {
        self * Quat::exp((self.conj() * b).log() * t)
    }

    /// Rotates `v` by the unit quaternion: `q v q⁻¹`.
    #[inline]
    pub fn rotate(self, v: Vec3) -> Vec3 {
        // v + 2w (u × v) + 2 u × (u × v), u = vector part
        let u = self.vec();
        let t = u.cross(v) * 2.0;
        v + t * self.w + u.cross(t)
    }

    /// Rotates `v` by the inverse: `q⁻¹ v q`.
    #[inline]
    pub fn rotate_inv(self, v: Vec3) -> Vec3 {
        self.conj().rotate(v)
    }

    /// The rotation matrix `R(q)` (row-major) with `R v = q v q⁻¹`.
    pub fn to_rotation_matrix(self) -> [[f64; 3]; 3] {
        let Quat { w, x, y, z } = self;
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
        ]
    }

    /// The unit quaternion (with `w ≥ 0`) of a rotation matrix (row-major), by Shepperd's method,
    /// stable for every angle. The matrix is assumed orthonormal; small errors are absorbed by the
    /// final normalisation. `None` if an entry is not finite.
    pub fn from_rotation_matrix(m: [[f64; 3]; 3]) -> Option<Quat> {
        let tr = m[0][0] + m[1][1] + m[2][2];
        let q = if tr >= m[0][0].max(m[1][1]).max(m[2][2]) {
            let s = (1.0 + tr).max(0.0).sqrt() * 2.0;
            Quat::new(0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s)
        } else if m[0][0] >= m[1][1] && m[0][0] >= m[2][2] {
            let s = (1.0 + m[0][0] - m[1][1] - m[2][2]).max(0.0).sqrt() * 2.0;
            Quat::new((m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s)
        } else if m[1][1] >= m[2][2] {
            let s = (1.0 + m[1][1] - m[0][0] - m[2][2]).max(0.0).sqrt() * 2.0;
            Quat::new((m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s)
        } else {
            let s = (1.0 + m[2][2] - m[0][0] - m[1][1]).max(0.0).sqrt() * 2.0;
            Quat::new((m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s)
        };
        let q = q.try_normalize()?;
        Some(if q.w < 0.0 { -q } else { q })
    }

    /// From a physical rotation vector `r` (axis × angle in radians): `exp(r/2)`.
    #[inline]
    pub fn from_rotation_vector(r: Vec3) -> Quat {
        Quat::exp(r * 0.5)
    }

    /// The physical rotation vector (axis × angle in radians, angle in `[0, π]`) of the rotation.
    /// `q` and `−q` give the same vector.
    #[inline]
    pub fn to_rotation_vector(self) -> Vec3 {
        let q = if self.w < 0.0 { -self } else { self };
        q.log() * 2.0
    }

    /// [`Quat::to_rotation_vector`] of a quaternion already of unit norm (to round-off).
    #[inline]
    pub(crate) fn unit_to_rotation_vector(self) -> Vec3 {
        let q = if self.w < 0.0 { -self } else { self };
        q.log_unit() * 2.0
    }
}

impl Mul for Quat {
    type Output = Quat;
    /// Hamilton product.
    #[inline]
    fn mul(self, b: Quat) -> Quat {
        let a = self;
        Quat::new(
            a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
        )
    }
}
impl Mul<f64> for Quat {
    type Output = Quat;
    #[inline]
    fn mul(self, s: f64) -> Quat {
        Quat::new(self.w * s, self.x * s, self.y * s, self.z * s)
    }
}
impl Add for Quat {
    type Output = Quat;
    #[inline]
    fn add(self, o: Quat) -> Quat {
        Quat::new(self.w + o.w, self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl Sub for Quat {
    type Output = Quat;
    #[inline]
    fn sub(self, o: Quat) -> Quat {
        Quat::new(self.w - o.w, self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl Neg for Quat {
    type Output = Quat;
    #[inline]
    fn neg(self) -> Quat {
        Quat::new(-self.w, -self.x, -self.y, -self.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_and_log_match_the_plain_formulas_at_every_size() {
        // series below |v| = 1e-4 (exp) and 1e-2 (log), fdlibm kernels above: against std
        for e in -12..=1 {
            for dir in [Vec3::new(0.3, -0.8, 0.5), Vec3::new(-1.0, 0.1, 0.02)] {
                let r = dir.normalized_or_zero() * 3f64.powi(e);
                let th = r.norm() / 2.0;
                let plain = Quat::new(th.cos(), r.x / 2.0 * th.sin() / th, r.y / 2.0 * th.sin() / th, r.z / 2.0 * th.sin() / th);
                let q = Quat::from_rotation_vector(r);
                assert!((q - plain).norm() < 2e-16, "|r| = {:e}: {q:?} vs {plain:?}", r.norm());
                let s = plain.vec().norm();
                let v0 = plain.vec() * (2.0 * s.atan2(plain.w) / s);
                for v in [plain.to_rotation_vector(), plain.unit_to_rotation_vector()] {
                    assert!((v - r).norm() < 4e-16 * (1.0 + r.norm()), "|r| = {:e}: {v:?}", r.norm());
                    assert!((v - v0).norm() < 4e-16 * (1.0 + r.norm()), "|r| = {:e}: {v:?} vs {v0:?}", r.norm());
                }
            }
        }
        assert_eq!(Quat::exp(Vec3::ZERO), Quat::IDENTITY);
        assert_eq!(Quat::IDENTITY.log(), Vec3::ZERO);
        assert_eq!((-Quat::IDENTITY).log(), Vec3::new(core::f64::consts::PI, 0.0, 0.0));
        assert!(Quat::new(0.0, 0.0, 0.0, 0.0).log().x.is_nan());
    }
    use core::f64::consts::PI;

    fn close(a: Vec3, b: Vec3, tol: f64) -> bool {
        (a - b).norm() <= tol
    }

    #[test]
    fn log_exp_roundtrip_small_and_large() {
        for &s in &[0.0, 1e-12, 1e-9, 1e-6, 1e-3, 0.5, 1.0, 2.0, 3.0, PI - 1e-6, PI - 1e-9] {
            let v = Vec3::new(0.3, -0.8, 0.52).normalized_or_zero() * s;
            let r = Quat::exp(v).log();
            assert!(close(r, v, 1e-14 * (1.0 + s)), "s={s}: {r:?} vs {v:?}");
        }
    }

    #[test]
    fn exp_matches_series_near_zero() {
        // exp(v) = Σ v^k / k!  in quaternion arithmetic
        let v = Vec3::new(1e-5, -2e-5, 3e-6);
        let mut term = Quat::IDENTITY;
        let mut sum = Quat::IDENTITY;
        for k in 1..10 {
            term = term * Quat::pure(v) * (1.0 / k as f64);
            sum = sum + term;
        }
        let e = Quat::exp(v);
        assert!((e - sum).norm() < 1e-17);
    }

    #[test]
    fn rotate_matches_matrix_and_sandwich() {
        let q = Quat::new(0.3, -0.5, 0.7, 0.2).try_normalize().unwrap();
        let v = Vec3::new(1.0, 2.0, -0.5);
        let m = q.to_rotation_matrix();
        let mv = Vec3::new(
            m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
        );
        let s = (q * Quat::pure(v) * q.conj()).vec();
        assert!(close(q.rotate(v), mv, 1e-14));
        assert!(close(q.rotate(v), s, 1e-14));
        assert!(close(q.rotate_inv(q.rotate(v)), v, 1e-14));
    }

    #[test]
    fn matrix_roundtrip_including_near_pi() {
        for q in [
            Quat::new(0.3, -0.5, 0.7, 0.2),
            Quat::new(1e-9, 1.0, 0.0, 0.0),
            Quat::new(1e-9, 0.0, 0.6, 0.8),
            Quat::new(1e-9, 0.0, 0.0, -1.0),
            Quat::IDENTITY,
        ] {
            let q = q.try_normalize().unwrap();
            let q = if q.w < 0.0 { -q } else { q };
            let r = Quat::from_rotation_matrix(q.to_rotation_matrix()).unwrap();
            assert!((r - q).norm() < 1e-12 || (r + q).norm() < 1e-12, "{q:?} -> {r:?}");
        }
    }

    #[test]
    fn rotation_vector_is_physical() {
        let r = Vec3::new(0.0, 0.0, PI / 2.0);
        let q = Quat::from_rotation_vector(r);
        let x = q.rotate(Vec3::new(1.0, 0.0, 0.0));
        assert!(close(x, Vec3::new(0.0, 1.0, 0.0), 1e-15));
        assert!(close(q.to_rotation_vector(), r, 1e-15));
        assert!(close((-q).to_rotation_vector(), r, 1e-15));
    }

    #[test]
    fn slerp_endpoints_and_pow() {
        let a = Quat::new(0.3, -0.5, 0.7, 0.2).try_normalize().unwrap();
        let b = Quat::new(-0.1, 0.4, 0.2, 0.9).try_normalize().unwrap();
        assert!((a.slerp(b, 0.0) - a).norm() < 1e-15);
        assert!((a.slerp(b, 1.0) - b).norm() < 1e-14);
        let h = a.slerp(b, 0.5);
        assert!((h.dot(a) - h.dot(b)).abs() < 1e-14);
        let p = b.powf(0.5);
        assert!((p * p - b).norm() < 1e-14);
    }

    #[test]
    fn normalize_rejects_zero_and_nan() {
        assert!(Quat::new(0.0, 0.0, 0.0, 0.0).try_normalize().is_none());
        assert!(Quat::new(f64::NAN, 0.0, 0.0, 1.0).try_normalize().is_none());
        assert!(Quat::new(f64::INFINITY, 0.0, 0.0, 1.0).try_normalize().is_none());
        let big = Quat::new(1e300, 1e300, 0.0, 0.0).try_normalize().unwrap();
        assert!((big.norm() - 1.0).abs() < 1e-15);
        // subnormal but non-zero: 1/m would overflow
        let tiny = Quat::new(f64::from_bits(1), 0.0, 0.0, 0.0).try_normalize().unwrap();
        assert_eq!(tiny, Quat::IDENTITY);
    }
}

//! Lanes: `L` independent `f64` values that every operation acts on element by element — the
//! number type the evaluation kernel is written in (structure of arrays: one `Lanes` per component
//! of a vector or quaternion, one lane per time).
//!
//! One lane is the scalar path; four lanes evaluate four times at once, and the compiler turns the
//! element loops into vector instructions (two SSE2 registers, or one AVX2 register when the batch
//! paths run in their `avx2,fma` copy, see `curve::with_cpu_features`). Every operation rounds
//! exactly as the `f64` operation it stands for (no fused multiply-add), so each lane's result is
//! bit for bit the one-lane result.

use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::quat::{Quat, Vec3};

/// `L` values in lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes<const L: usize>(pub [f64; L]);

impl<const L: usize> Lanes<L> {
    /// Every lane `0`.
    pub const ZERO: Self = Lanes([0.0; L]);

    /// Every lane `x`.
    #[inline(always)]
    pub fn splat(x: f64) -> Self {
        Lanes([x; L])
    }

    /// Lane `l` is `f(l)` (gathers per-lane data).
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Lanes(core::array::from_fn(f))
    }

    /// `f` applied to each lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut r = self.0;
        for x in &mut r {
            *x = f(*x);
        }
        Lanes(r)
    }

    /// Lane by lane `if mask { a } else { b }`.
    #[inline(always)]
    pub fn select(mask: [bool; L], a: Self, b: Self) -> Self {
        Lanes(core::array::from_fn(|l| if mask[l] { a.0[l] } else { b.0[l] }))
    }

    /// Lane by lane `|x|`.
    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(f64::abs)
    }

    /// The lanes' bit patterns ([`f64::to_bits`]).
    #[inline(always)]
    pub fn to_bits(self) -> [u64; L] {
        self.0.map(f64::to_bits)
    }

    /// Lane by lane the bits of `x` exclusive-or `bits` (with `bits = 1 << 63`, exactly `−x`).
    #[inline(always)]
    pub fn xor_bits(self, bits: [u64; L]) -> Self {
        Lanes::from_fn(|l| f64::from_bits(self.0[l].to_bits() ^ bits[l]))
    }

    /// Lane by lane `f(x)`: a mask.
    #[inline(always)]
    pub fn test(self, f: impl Fn(f64) -> bool) -> [bool; L] {
        core::array::from_fn(|l| f(self.0[l]))
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt, $assign:tt) => {
        impl<const L: usize> $tr for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut r = self.0;
                for (x, y) in r.iter_mut().zip(o.0) {
                    *x $assign y;
                }
                Lanes(r)
            }
        }
        impl<const L: usize> $tr<f64> for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: f64) -> Self {
                let mut r = self.0;
                for x in &mut r {
                    *x $assign o;
                }
                Lanes(r)
            }
        }
        impl<const L: usize> $tr<Lanes<L>> for f64 {
            type Output = Lanes<L>;
            #[inline(always)]
            #[allow(clippy::assign_op_pattern)] // `self op x`, the scalar on the left (for − and /)
            fn $f(self, o: Lanes<L>) -> Lanes<L> {
                let mut r = o.0;
                for x in &mut r {
                    *x = self $op *x;
                }
                Lanes(r)
            }
        }
    };
}
lane_op!(Add, add, +, +=);
lane_op!(Sub, sub, -, -=);
lane_op!(Mul, mul, *, *=);
lane_op!(Div, div, /, /=);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|x| -x)
    }
}

/// A 3-vector in lanes (`L` vectors).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vec3s<const L: usize> {
    /// First components.
    pub x: Lanes<L>,
    /// Second components.
    pub y: Lanes<L>,
    /// Third components.
    pub z: Lanes<L>,
}

impl<const L: usize> Vec3s<L> {
    /// The zero vector in every lane.
    pub const ZERO: Self = Vec3s { x: Lanes::ZERO, y: Lanes::ZERO, z: Lanes::ZERO };

    /// Lane `l` is `f(l)`.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> Vec3) -> Self {
        let v: [Vec3; L] = core::array::from_fn(&mut f);
        Vec3s { x: Lanes::from_fn(|l| v[l].x), y: Lanes::from_fn(|l| v[l].y), z: Lanes::from_fn(|l| v[l].z) }
    }

    /// Lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Vec3 {
        Vec3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }

    /// Cross product, as [`Vec3::cross`].
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        Vec3s {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }
}

impl<const L: usize> Add for Vec3s<L> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Vec3s { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl<const L: usize> Sub for Vec3s<L> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Vec3s { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

impl<const L: usize> Mul<Lanes<L>> for Vec3s<L> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: Lanes<L>) -> Self {
        Vec3s { x: self.x * s, y: self.y * s, z: self.z * s }
    }
}

/// A quaternion in lanes (`L` quaternions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quats<const L: usize> {
    /// Scalar parts.
    pub w: Lanes<L>,
    /// Vector parts.
    pub v: Vec3s<L>,
}

impl<const L: usize> Quats<L> {
    /// Lane `l` is `f(l)`.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> Quat) -> Self {
        let q: [Quat; L] = core::array::from_fn(&mut f);
        Quats { w: Lanes::from_fn(|l| q[l].w), v: Vec3s::from_fn(|l| q[l].vec()) }
    }

    /// Lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Quat {
        Quat::new(self.w.0[l], self.v.x.0[l], self.v.y.0[l], self.v.z.0[l])
    }

    /// `self · (c + s·axis)`, the Hamilton product as [`Quat`]'s `*` rounds it.
    #[inline(always)]
    pub fn mul_axis_angle(self, c: Lanes<L>, axis: Vec3s<L>, s: Lanes<L>) -> Self {
        let (a, bw, bx, by, bz) = (self, c, axis.x * s, axis.y * s, axis.z * s);
        Quats {
            w: a.w * bw - a.v.x * bx - a.v.y * by - a.v.z * bz,
            v: Vec3s {
                x: a.w * bx + a.v.x * bw + a.v.y * bz - a.v.z * by,
                y: a.w * by - a.v.x * bz + a.v.y * bw + a.v.z * bx,
                z: a.w * bz + a.v.x * by - a.v.y * bx + a.v.z * bw,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_round_as_scalars() {
        let (a, b) = (Quat::new(0.3, -0.1, 0.7, 0.2), Quat::new(0.9, 0.05, -0.3, 0.1));
        let (c, s, ax) = (b.w, (b.vec().norm()), b.vec() * (1.0 / b.vec().norm()));
        let q = Quats::<2>::from_fn(|_| a).mul_axis_angle(Lanes::splat(c), Vec3s::from_fn(|_| ax), Lanes::splat(s));
        let want = a * Quat::new(c, ax.x * s, ax.y * s, ax.z * s);
        assert_eq!(q.lane(0), want);
        assert_eq!(q.lane(1), want);
        let (u, v) = (Vec3::new(1.0, 2.0, 3.5), Vec3::new(-0.2, 0.4, 9.0));
        assert_eq!(Vec3s::<3>::from_fn(|_| u).cross(Vec3s::from_fn(|_| v)).lane(2), u.cross(v));
        let x = Lanes([1.0, -2.0, 3.0]);
        assert_eq!((x * 2.0 - 1.0 / x).0, [1.0, -3.5, 6.0 - 1.0 / 3.0]);
        assert_eq!(Lanes::select(x.test(|v| v > 0.0), x, -x).0, [1.0, 2.0, 3.0]);
    }
}

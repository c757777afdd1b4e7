//! `sin_cos` for the engine's hot loop, over lanes (the scalar form is the one-lane case):
//! Cody–Waite reduction by π/2 and the fdlibm minimax kernels on `[−π/4, π/4]` (error below 1
//! ulp there). Falls back to `f64::sin_cos` for `|x| ≥ 2^19·π/2`, where the two-part reduction
//! would lose accuracy.

#![allow(clippy::excessive_precision)] // fdlibm's constants, digit for digit

const PIO2_HI: f64 = 1.570_796_326_734_125_614_17; // π/2 to 33 bits: n·PIO2_HI is exact for |n| < 2^20
const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11; // π/2 − PIO2_HI
const TWO_OVER_PI: f64 = core::f64::consts::FRAC_2_PI;
/// Below `2^19·π/2` the two-part reduction keeps the kernels' accuracy.
const REDUCTION_LIMIT: f64 = 823_550.0;

use crate::lanes::Lanes;

/// The fdlibm kernels on `|r| ≤ π/4` (lane by lane).
#[inline(always)]
fn kernel<const L: usize>(r: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
    const S1: f64 = -1.666_666_666_666_663_243_48e-01;
    const S2: f64 = 8.333_333_333_322_489_461_24e-03;
    const S3: f64 = -1.984_126_982_985_794_931_34e-04;
    const S4: f64 = 2.755_731_370_707_006_767_89e-06;
    const S5: f64 = -2.505_076_025_340_686_341_95e-08;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    const C1: f64 = 4.166_666_666_666_660_190_37e-02;
    const C2: f64 = -1.388_888_888_887_410_957_49e-03;
    const C3: f64 = 2.480_158_728_947_672_941_78e-05;
    const C4: f64 = -2.755_731_435_139_066_330_35e-07;
    const C5: f64 = 2.087_572_321_298_174_827_90e-09;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    // Estrin's scheme: the same polynomials with a shorter dependency chain than Horner's.
    let z = r * r;
    let z2 = z * z;
    let z4 = z2 * z2;
    let ps = (S1 + z * S2) + z2 * (S3 + z * S4) + z4 * (S5 + z * S6);
    let pc = (C1 + z * C2) + z2 * (C3 + z * C4) + z4 * (C5 + z * C6);
    let s = r + r * z * ps;
    let p = z2 * pc;
    let hz = z * 0.5;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + p);
    (s, c)
}

/// `(sin x, cos x)`.
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    let (s, c) = sin_cos_lanes(Lanes([x]));
    (s.0[0], c.0[0])
}

/// `(sin x, cos x)` lane by lane, branch-free for `|x| < 2^19·π/2` (NaN, infinities and larger
/// arguments are handed to `f64::sin_cos` lane by lane). The quadrant `n = round(2x/π)` comes
/// from adding `1.5·2^52`, which rounds `2x/π` to an integer (ties to even) into the low bits of
/// the sum: no float-to-integer conversion, which four-wide AVX2 does not have. For
/// `|x| ≤ π/4`, `n = 0` and the reduction is exact (`r = x`).
#[inline(always)]
pub(crate) fn sin_cos_lanes<const L: usize>(x: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
    const ROUND: f64 = 6_755_399_441_055_744.0; // 1.5·2^52
    // One lane (the per-point path): a small angle skips the reduction, which is exact there
    // (`r = x`), so the result is the same; lanes stay branch-free.
    if L == 1 && x.0[0].abs() <= core::f64::consts::FRAC_PI_4 {
        return kernel(x);
    }
    let shifted = x * TWO_OVER_PI + ROUND;
    let n = shifted - ROUND;
    let r = (x - n * PIO2_HI) - n * PIO2_LO;
    let (s, c) = kernel(r);
    // quadrant n mod 4 (the low bits of `shifted`): odd swaps sin and cos; sin negates in
    // quadrants 2, 3, cos in 1, 2 — by flipping the sign bit (exactly negation), as integer lane
    // operations rather than per-lane branches
    let quadrant = shifted.to_bits();
    let odd: [bool; L] = core::array::from_fn(|l| quadrant[l] & 1 != 0);
    let (a, b) = (Lanes::select(odd, c, s), Lanes::select(odd, s, c));
    let mut sin = a.xor_bits(quadrant.map(|q| (q & 2) << 62));
    let mut cos = b.xor_bits(quadrant.map(|q| (q.wrapping_add(1) & 2) << 62));
    let reduced = x.abs().test(|v| v < REDUCTION_LIMIT);
    if !reduced.iter().all(|&ok| ok) {
        for (l, _) in reduced.iter().enumerate().filter(|(_, &ok)| !ok) {
            (sin.0[l], cos.0[l]) = x.0[l].sin_cos();
        }
    }
    (sin, cos)
}

/// [`sin_cos_lanes`], bit for bit, skipping the reduction when every lane is within `±π/4`
/// (exact there: `n = 0`, `r = x`). The orientation-only batch takes it: on steps under 45° (the
/// eval bench) that made it 19% faster, while in the batch with rates the branch measured 5–8%
/// slower, so those stay branch-free.
#[inline(always)]
pub(crate) fn sin_cos_lanes_small_first<const L: usize>(x: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
    if x.abs().test(|v| v <= core::f64::consts::FRAC_PI_4).iter().all(|&small| small) {
        return kernel(x);
    }
    sin_cos_lanes(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Largest |error| against `f64::sin_cos` of both results.
    fn err(x: f64, (s, c): (f64, f64)) -> f64 {
        let (s0, c0) = x.sin_cos();
        (s - s0).abs().max((c - c0).abs())
    }

    #[test]
    fn matches_std_to_a_few_ulp() {
        let mut worst: f64 = 0.0;
        let mut x = -2000.0f64;
        while x < 2000.0 {
            for y in [x, x * 1e-3, x * 1e-6, x * 300.0] {
                worst = worst.max(err(y, sin_cos(y)));
            }
            x += 0.0137;
        }
        assert!(worst < 4e-16, "worst {worst}");
        assert!(sin_cos(f64::NAN).0.is_nan());
        let (s, c) = sin_cos(1e9);
        assert_eq!((s, c), 1e9f64.sin_cos());
    }

    /// Four lanes of mixed magnitudes and signs (the scalar test's grid, one lane per scale)
    /// meet the same bound, and each lane is bit for bit the one-lane result; special values
    /// (zeros, NaN, infinities, huge, subnormal, the reduction limit, quadrant edges) sit in
    /// lanes next to ordinary ones.
    #[test]
    fn lanes_match_std_and_the_one_lane_path() {
        let check = |xs: [f64; 4], worst: &mut f64| {
            let (s, c) = sin_cos_lanes(Lanes(xs));
            let (s1, c1) = sin_cos_lanes_small_first(Lanes(xs));
            assert_eq!((s.0.map(f64::to_bits), c.0.map(f64::to_bits)), (s1.0.map(f64::to_bits), c1.0.map(f64::to_bits)), "{xs:?}");
            for l in 0..4 {
                let one = sin_cos(xs[l]);
                assert_eq!(s.0[l].to_bits(), one.0.to_bits(), "sin lane {l} of {xs:?}");
                assert_eq!(c.0[l].to_bits(), one.1.to_bits(), "cos lane {l} of {xs:?}");
                if xs[l].is_finite() {
                    *worst = worst.max(err(xs[l], (s.0[l], c.0[l])));
                } else {
                    assert!(s.0[l].is_nan() && c.0[l].is_nan());
                }
            }
        };
        let mut worst: f64 = 0.0;
        let mut x = -2000.0f64;
        while x < 2000.0 {
            check([x, x * 1e-3, -x * 1e-6, x * 300.0], &mut worst);
            x += 0.0137;
        }
        let q = core::f64::consts::FRAC_PI_4;
        let specials = [
            [0.0, -0.0, f64::NAN, 1.0],
            [f64::INFINITY, -2.5, f64::NEG_INFINITY, 1e9],
            [-1e300, 5e-324, f64::MAX, -f64::MIN_POSITIVE],
            [REDUCTION_LIMIT, -REDUCTION_LIMIT, 823_549.9, -823_549.9],
            [q, -q, 3.0 * q, 5.0 * q],
            [q, -q, 0.3, -1e-300], // every lane small: sin_cos_lanes_small_first skips the reduction
            [q, -q, 0.3, f64::from_bits(q.to_bits() + 1)],
            [core::f64::consts::PI, -core::f64::consts::FRAC_PI_2, 2.0 * core::f64::consts::PI, 1e-300],
        ];
        for xs in specials {
            check(xs, &mut worst);
        }
        assert!(worst < 4e-16, "worst {worst}");
        // zeros: sin(±0) = +0 (the kernel's r + r·z·ps rounds −0 + +0 to +0, as the scalar kernel
        // always did), cos(±0) = 1
        let (s0, c0) = sin_cos_lanes(Lanes([-0.0, 0.0]));
        assert_eq!((s0.0.map(f64::to_bits), c0.0), ([0, 0], [1.0, 1.0]));
    }
}

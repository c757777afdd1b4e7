//! `sin_cos` for the engine's hot loop: Cody–Waite reduction by π/2 and the fdlibm minimax
//! kernels on `[−π/4, π/4]` (error below 1 ulp there). Falls back to `f64::sin_cos` for
//! `|x| ≥ 2^19·π/2`, where the two-part reduction would lose accuracy.

#![allow(clippy::excessive_precision)] // fdlibm's constants, digit for digit

const PIO2_HI: f64 = 1.570_796_326_734_125_614_17; // π/2 to 33 bits: n·PIO2_HI is exact for |n| < 2^20
const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11; // π/2 − PIO2_HI
const TWO_OVER_PI: f64 = core::f64::consts::FRAC_2_PI;

#[inline(always)]
fn kernel(r: f64) -> (f64, f64) {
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
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + p);
    (s, c)
}

/// `(sin x, cos x)`.
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= core::f64::consts::FRAC_PI_4 {
        return kernel(x);
    }
    if !(x.abs() < 823_550.0) {
        return x.sin_cos();
    }
    let n = (x * TWO_OVER_PI).round();
    let r = (x - n * PIO2_HI) - n * PIO2_LO;
    let (s, c) = kernel(r);
    match (n as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_std_to_a_few_ulp() {
        let mut worst: f64 = 0.0;
        let mut x = -2000.0f64;
        while x < 2000.0 {
            for y in [x, x * 1e-3, x * 1e-6, x * 300.0] {
                let (s, c) = sin_cos(y);
                let (s0, c0) = y.sin_cos();
                worst = worst.max((s - s0).abs()).max((c - c0).abs());
            }
            x += 0.0137;
        }
        assert!(worst < 4e-16 * 1.0f64.max(1.0), "worst {worst}");
        assert!(sin_cos(f64::NAN).0.is_nan());
        let (s, c) = sin_cos(1e9);
        assert_eq!((s, c), 1e9f64.sin_cos());
    }
}

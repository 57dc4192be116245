//! `sin_cos` for joint angles, about 3× faster than libm's.
//!
//! FK calls `sin_cos` once per revolute joint and IK calls FK hundreds of millions of times, so
//! the ~8 ns libm spends per call was a third of the Panda's FK budget (measured in
//! `benches/kinematics.rs`). Joint angles are small, so a two-part Cody–Waite reduction by π/2
//! followed by fdlibm's minimax kernels on [−π/4, π/4] is exact to an ulp or two; anything large
//! or non-finite falls back to `f64::sin_cos`.
//!
//! The constants are fdlibm's, digit for digit.
#![allow(clippy::excessive_precision)]

const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
/// First 33 bits of π/2, so `n * PIO2_HI` is exact for |n| < 2^20.
const PIO2_HI: f64 = 1.570_796_326_734_125_614_17;
/// π/2 − PIO2_HI.
const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11;

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// sin of `x + tail` for |x| ≤ π/4 (fdlibm's `__kernel_sin`).
#[inline(always)]
fn kernel_sin(x: f64, tail: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * tail - v * r) - tail) - v * S1)
}

/// cos of `x + tail` for |x| ≤ π/4 (fdlibm's `__kernel_cos`).
#[inline(always)]
fn kernel_cos(x: f64, tail: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus_hz = 1.0 - hz;
    one_minus_hz + (((1.0 - one_minus_hz) - hz) + (z * r - x * tail))
}

/// `(sin x, cos x)`, fast for |x| < 10⁵ and exactly `f64::sin_cos` elsewhere.
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() >= 1.0e5 || x.is_nan() {
        return x.sin_cos();
    }
    // Round to nearest with the 1.5·2⁵² trick: `f64::round` is a libm call without SSE4.1.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let n = (x * INV_PIO2 + SHIFTER) - SHIFTER;
    let r = x - n * PIO2_HI;
    let w = n * PIO2_LO;
    let y0 = r - w;
    let y1 = (r - y0) - w;
    let s = kernel_sin(y0, y1);
    let c = kernel_cos(y0, y1);
    // Quadrant fix-up without branches: with random joint angles a jump on the quadrant
    // mispredicts about half the time, which cost more than the polynomials (benched).
    let quadrant = (n as i64 as u64) & 3;
    let swap = 0u64.wrapping_sub(quadrant & 1);
    let (s_bits, c_bits) = (s.to_bits(), c.to_bits());
    let sin_bits = (s_bits & !swap) | (c_bits & swap);
    let cos_bits = (c_bits & !swap) | (s_bits & swap);
    const SIGN: u64 = 1 << 63;
    let sin_sign = (quadrant >> 1) << 63;
    let cos_sign = (((quadrant + 1) >> 1) & 1) << 63;
    debug_assert!(sin_sign & !SIGN == 0);
    (
        f64::from_bits(sin_bits ^ sin_sign),
        f64::from_bits(cos_bits ^ cos_sign),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_libm_to_a_few_ulp_over_joint_ranges() {
        let mut worst = 0.0f64;
        let mut x = -12.0;
        while x < 12.0 {
            let (s, c) = sin_cos(x);
            let (s_ref, c_ref) = x.sin_cos();
            worst = worst.max((s - s_ref).abs()).max((c - c_ref).abs());
            x += 1.0e-4 * std::f64::consts::E;
        }
        assert!(worst < 4.0 * f64::EPSILON, "worst abs error {worst:e}");
        for x in [
            0.0,
            -0.0,
            std::f64::consts::FRAC_PI_2,
            -std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
            1.0e-300,
        ] {
            let (s, c) = sin_cos(x);
            assert!(
                (s - x.sin()).abs() < 2.0 * f64::EPSILON
                    && (c - x.cos()).abs() < 2.0 * f64::EPSILON
            );
        }
        assert!(sin_cos(f64::NAN).0.is_nan());
        assert_eq!(sin_cos(1.0e6), 1.0e6f64.sin_cos());
    }
}

//! `sin_cos` for generated code: both values from one argument reduction, inlinable, within
//! about one ulp of the correctly rounded result for |x| < 1e6 (the joint-angle range by a wide
//! margin). Beyond that, and for NaN or infinities, it defers to the standard library.
//!
//! Method: x = k pi/2 + r with pi/2 split in three parts (Cody and Waite), r kept as a
//! double-double, then the classic minimax kernels for sin and cos on [-pi/4, pi/4].

// The coefficients are written with all the digits they were published with; each still
// rounds to the intended f64.
#![allow(clippy::excessive_precision)]

use std::f64::consts::FRAC_2_PI;

// pi/2 = PIO2_1 + PIO2_2 + PIO2_2T; PIO2_1 and PIO2_2 have 33 significant bits, so k * PIO2_x
// is exact for |k| < 2^20.
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
const PIO2_2: f64 = 6.077_100_506_303_965_976_6e-11;
const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;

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

/// Largest |x| handled here; beyond it the reduction above would lose accuracy.
const LIMIT: f64 = 1e6;

/// sin(x + y) for |x + y| <= pi/4, y a small correction of x.
#[inline(always)]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// cos(x + y) for |x + y| <= pi/4.
#[inline(always)]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus_hz = 1.0 - hz;
    one_minus_hz + (((1.0 - one_minus_hz) - hz) + (z * r - x * y))
}

/// (sin x, cos x).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !x.is_finite() || x.abs() >= LIMIT {
        return x.sin_cos();
    }
    let k = (x * FRAC_2_PI).round();
    // r = x - k pi/2 as the double-double (hi, lo).
    let t = x - k * PIO2_1;
    let w = k * PIO2_2;
    let r = t - w;
    let w = k * PIO2_2T - ((t - r) - w);
    let hi = r - w;
    let lo = (r - hi) - w;
    let (s, c) = (kernel_sin(hi, lo), kernel_cos(hi, lo));
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::sin_cos;

    /// Distance in units in the last place of the larger magnitude.
    fn ulps(a: f64, b: f64) -> f64 {
        let scale = a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
        (a - b).abs() / (scale * f64::EPSILON)
    }

    #[test]
    fn agrees_with_std_to_about_one_ulp() {
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let unit = (x >> 11) as f64 / (1u64 << 53) as f64;
            let range = [4.0, 40.0, 1e3, 9.9e5][i % 4];
            let v = (unit * 2.0 - 1.0) * range;
            let (s, c) = sin_cos(v);
            // Compare in absolute terms near zeros of sin/cos, where relative ulps explode.
            let (es, ec) = v.sin_cos();
            worst = worst.max(ulps(s, es).min((s - es).abs() / f64::EPSILON));
            worst = worst.max(ulps(c, ec).min((c - ec).abs() / f64::EPSILON));
        }
        assert!(worst <= 1.5, "worst error {worst} ulp");
    }

    #[test]
    fn exact_points_and_edges() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(-0.0).1, 1.0);
        let (s, c) = sin_cos(std::f64::consts::FRAC_PI_2);
        assert!((s - 1.0).abs() <= f64::EPSILON && c.abs() < 1e-16);
        let (s, c) = sin_cos(std::f64::consts::PI);
        assert!(s.abs() < 1e-15 && (c + 1.0).abs() <= f64::EPSILON);
        assert!(sin_cos(f64::NAN).0.is_nan());
        assert!(sin_cos(f64::INFINITY).1.is_nan());
        let big = 1e9;
        assert_eq!(sin_cos(big), big.sin_cos());
    }
}

//! Angles that remember when they are an exact multiple of 90 degrees, so that sin and cos
//! are exactly 0 and +-1 (not 6e-17) and multiplications by them fold away.

use std::f64::consts::FRAC_PI_2;

/// How close (in rad) an angle given in radians must be to a multiple of pi/2 to be taken as
/// exactly that multiple. A file that writes 1.5707963267948966 means pi/2.
pub const QUARTER_TURN_TOLERANCE_RAD: f64 = 1e-12;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Angle {
    radians: f64,
    /// `Some(k)` when the angle is exactly k * 90 degrees, with k in 0..4.
    quarter_turns: Option<u8>,
}

impl Angle {
    pub const ZERO: Angle = Angle {
        radians: 0.0,
        quarter_turns: Some(0),
    };

    /// Exact quarter turns only for values that are exact multiples of 90 (as written in a
    /// file in degrees: 90, -90, 180, 270 ...).
    pub fn from_degrees(degrees: f64) -> Angle {
        let quarter_turns = (degrees.is_finite() && degrees % 90.0 == 0.0)
            .then(|| (degrees / 90.0).rem_euclid(4.0) as u8);
        match quarter_turns {
            Some(k) => Angle::quarter(k),
            None => Angle {
                radians: degrees.to_radians(),
                quarter_turns: None,
            },
        }
    }

    pub fn from_radians(radians: f64) -> Angle {
        Angle::from_radians_within(radians, QUARTER_TURN_TOLERANCE_RAD)
    }

    /// As [`Angle::from_radians`], taking angles within `tolerance` rad of a multiple of pi/2
    /// as that multiple (URDFs write pi/2 as `1.57079632679`).
    pub fn from_radians_within(radians: f64, tolerance: f64) -> Angle {
        let k = (radians / FRAC_PI_2).round();
        if radians.is_finite() && (radians - k * FRAC_PI_2).abs() <= tolerance {
            Angle::quarter(k.rem_euclid(4.0) as u8)
        } else {
            Angle {
                radians,
                quarter_turns: None,
            }
        }
    }

    fn quarter(k: u8) -> Angle {
        Angle {
            radians: f64::from(k) * FRAC_PI_2,
            quarter_turns: Some(k % 4),
        }
    }

    pub fn radians(self) -> f64 {
        self.radians
    }

    pub fn quarter_turns(self) -> Option<u8> {
        self.quarter_turns
    }

    /// (sin, cos), exact for multiples of 90 degrees.
    pub fn sin_cos(self) -> (f64, f64) {
        match self.quarter_turns {
            Some(0) => (0.0, 1.0),
            Some(1) => (1.0, 0.0),
            Some(2) => (0.0, -1.0),
            Some(3) => (-1.0, 0.0),
            _ => self.radians.sin_cos(),
        }
    }
}

#[cfg(test)]
// The literals are the point: files write pi/2 as 1.5707963267948966.
#[allow(clippy::approx_constant)]
mod tests {
    use super::*;

    #[test]
    fn degrees_multiples_of_90_are_exact() {
        assert_eq!(Angle::from_degrees(90.0).sin_cos(), (1.0, 0.0));
        assert_eq!(Angle::from_degrees(-90.0).sin_cos(), (-1.0, 0.0));
        assert_eq!(Angle::from_degrees(180.0).sin_cos(), (0.0, -1.0));
        assert_eq!(Angle::from_degrees(450.0).sin_cos(), (1.0, 0.0));
        assert_eq!(Angle::from_degrees(0.0).sin_cos(), (0.0, 1.0));
        assert_eq!(Angle::from_degrees(45.0).quarter_turns(), None);
    }

    #[test]
    fn radians_near_multiples_of_half_pi_are_exact() {
        assert_eq!(
            Angle::from_radians(1.5707963267948966).sin_cos(),
            (1.0, 0.0)
        );
        assert_eq!(Angle::from_radians(-1.5707963267949).sin_cos(), (-1.0, 0.0));
        assert_eq!(
            Angle::from_radians(std::f64::consts::PI).sin_cos(),
            (0.0, -1.0)
        );
        assert_eq!(Angle::from_radians(1.5707963).quarter_turns(), None);
        let (s, c) = Angle::from_radians(0.3).sin_cos();
        assert_eq!((s, c), (0.3f64.sin(), 0.3f64.cos()));
    }
}

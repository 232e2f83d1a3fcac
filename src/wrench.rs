use nalgebra::Vector3;
use std::ops::{Add, Mul, Neg, Sub};

/// A force (N) and a moment (N*m) in one frame, the moment about that frame's origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    pub force: Vector3<f64>,
    pub torque: Vector3<f64>,
}

impl Wrench {
    pub const ZERO: Wrench = Wrench::from_arrays([0.0; 3], [0.0; 3]);

    pub const fn new(force: Vector3<f64>, torque: Vector3<f64>) -> Wrench {
        Wrench { force, torque }
    }

    pub const fn from_arrays(force: [f64; 3], torque: [f64; 3]) -> Wrench {
        Wrench {
            force: Vector3::new(force[0], force[1], force[2]),
            torque: Vector3::new(torque[0], torque[1], torque[2]),
        }
    }

    /// `[fx, fy, fz, tx, ty, tz]`.
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.force.x,
            self.force.y,
            self.force.z,
            self.torque.x,
            self.torque.y,
            self.torque.z,
        ]
    }

    pub fn from_array(values: [f64; 6]) -> Wrench {
        Wrench::from_arrays(
            [values[0], values[1], values[2]],
            [values[3], values[4], values[5]],
        )
    }

    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }
}

impl Add for Wrench {
    type Output = Wrench;
    fn add(self, other: Wrench) -> Wrench {
        Wrench::new(self.force + other.force, self.torque + other.torque)
    }
}

impl Sub for Wrench {
    type Output = Wrench;
    /// `raw - base_wrench(..)` is the compensated reading.
    fn sub(self, other: Wrench) -> Wrench {
        Wrench::new(self.force - other.force, self.torque - other.torque)
    }
}

impl Neg for Wrench {
    type Output = Wrench;
    fn neg(self) -> Wrench {
        Wrench::new(-self.force, -self.torque)
    }
}

impl Mul<f64> for Wrench {
    type Output = Wrench;
    /// Scales force and moment alike (a time step turns a wrench into an impulse).
    fn mul(self, factor: f64) -> Wrench {
        Wrench::new(self.force * factor, self.torque * factor)
    }
}

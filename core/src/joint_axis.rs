//! A joint's axis in the sensor frame: what a force at a point does to that joint, for a
//! contact fit that explains the drives' torques as well as the base wrench.

use nalgebra::Vector3;

/// A joint's axis in {S} at some joint positions (the generated `joint_axes(q)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointAxis {
    /// A point of the axis.
    pub point: Vector3<f64>,
    /// Unit vector along the axis, in the joint's positive sense.
    pub direction: Vector3<f64>,
    /// A revolute joint takes a force's moment about the axis, a prismatic one the force along
    /// it.
    pub revolute: bool,
}

impl JointAxis {
    #[inline]
    pub const fn new(point: [f64; 3], direction: [f64; 3], revolute: bool) -> JointAxis {
        JointAxis {
            point: Vector3::new(point[0], point[1], point[2]),
            direction: Vector3::new(direction[0], direction[1], direction[2]),
            revolute,
        }
    }

    /// The joint's torque (force, if prismatic) per unit of a force at `p` on a link it moves:
    /// `tau = lever(p) . F`, the Jacobian's column of this joint at `p`.
    #[inline]
    pub fn lever(&self, p: &Vector3<f64>) -> Vector3<f64> {
        if self.revolute {
            self.direction.cross(&(p - self.point))
        } else {
            self.direction
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lever_is_the_moment_about_the_axis_per_unit_force() {
        // Axis z through (1, 0, 0); a 10 N push along +y at (3, 0, 5): 2 m lever, +20 N*m.
        let axis = JointAxis::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], true);
        let p = Vector3::new(3.0, 0.0, 5.0);
        assert_eq!(axis.lever(&p).dot(&Vector3::new(0.0, 10.0, 0.0)), 20.0);
        // Along the axis or through it: nothing.
        assert_eq!(axis.lever(&p).dot(&Vector3::new(0.0, 0.0, 10.0)), 0.0);
        assert_eq!(axis.lever(&p).dot(&Vector3::new(-10.0, 0.0, 0.0)), 0.0);
        // Prismatic: the force along the axis.
        let slide = JointAxis::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], false);
        assert_eq!(slide.lever(&p).dot(&Vector3::new(3.0, 4.0, -7.0)), -7.0);
    }
}

//! How the value types print: `Display` with units (the formatter's precision applies to every
//! number, `{:.1}` for one decimal), and `Debug` with plain arrays where nalgebra's own would
//! nest brackets (`[[1.0, 2.0, 3.0]]`).

use crate::{Capsule, JointAxis, Payload, Pose, Wrench};
use core::fmt;
use nalgebra::Vector3;

/// A number with the formatter's precision, if any.
fn write_number(f: &mut fmt::Formatter<'_>, v: f64) -> fmt::Result {
    match f.precision() {
        Some(digits) => write!(f, "{v:.digits$}"),
        None => write!(f, "{v}"),
    }
}

/// `[x, y, z]` with the formatter's precision, if any.
fn write_numbers(f: &mut fmt::Formatter<'_>, values: &[f64]) -> fmt::Result {
    f.write_str("[")?;
    for (k, &v) in values.iter().enumerate() {
        if k > 0 {
            f.write_str(", ")?;
        }
        write_number(f, v)?;
    }
    f.write_str("]")
}

fn write_vector(f: &mut fmt::Formatter<'_>, v: &Vector3<f64>) -> fmt::Result {
    write_numbers(f, v.as_slice())
}

/// A vector as `Debug` shows it: a plain array of three.
struct Plain<'a>(&'a [f64]);

impl fmt::Debug for Plain<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.0).finish()
    }
}

/// `force [fx, fy, fz] N, moment [mx, my, mz] N*m`.
impl fmt::Display for Wrench {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("force ")?;
        write_vector(f, &self.force)?;
        f.write_str(" N, moment ")?;
        write_vector(f, &self.moment)?;
        f.write_str(" N*m")
    }
}

impl fmt::Debug for Wrench {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Wrench")
            .field("force", &Plain(self.force.as_slice()))
            .field("moment", &Plain(self.moment.as_slice()))
            .finish()
    }
}

/// `800 kg, centre of mass [x, y, z] m in {N}, inertia [xx, yy, zz, xy, xz, yz] kg*m^2 about
/// it`: the three values `Payload::new` takes.
impl fmt::Display for Payload {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_number(f, self.mass())?;
        f.write_str(" kg, centre of mass ")?;
        write_vector(f, &self.com())?;
        f.write_str(" m in {N}, inertia ")?;
        write_numbers(f, &self.inertia())?;
        f.write_str(" kg*m^2 about it")
    }
}

impl fmt::Debug for Payload {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Payload")
            .field("mass", &self.mass())
            .field("com", &Plain(self.com().as_slice()))
            .field("inertia", &Plain(&self.inertia()))
            .finish()
    }
}

/// `capsule [x, y, z] m to [x, y, z] m, radius r m`.
impl fmt::Display for Capsule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("capsule ")?;
        write_vector(f, &self.from)?;
        f.write_str(" m to ")?;
        write_vector(f, &self.to)?;
        f.write_str(" m, radius ")?;
        write_number(f, self.radius)?;
        f.write_str(" m")
    }
}

/// `revolute axis [dx, dy, dz] through [x, y, z] m` (or `prismatic`).
impl fmt::Display for JointAxis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(if self.revolute {
            "revolute"
        } else {
            "prismatic"
        })?;
        f.write_str(" axis ")?;
        write_vector(f, &self.direction)?;
        f.write_str(" through ")?;
        write_vector(f, &self.point)?;
        f.write_str(" m")
    }
}

/// `rotation [[r11, r12, r13], [r21, r22, r23], [r31, r32, r33]], origin [x, y, z] m`: the
/// rotation row by row (dimensionless), the origin in metres.
impl fmt::Display for Pose {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("rotation [")?;
        for (r, row) in self.rotation_rows().iter().enumerate() {
            if r > 0 {
                f.write_str(", ")?;
            }
            write_numbers(f, row)?;
        }
        f.write_str("], origin ")?;
        write_vector(f, &self.origin)?;
        f.write_str(" m")
    }
}

impl fmt::Debug for Pose {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let rows = self.rotation_rows();
        f.debug_struct("Pose")
            .field("rotation", &rows.each_ref().map(|row| Plain(row)))
            .field("origin", &Plain(self.origin.as_slice()))
            .finish()
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::format;

    #[test]
    fn wrench_prints_with_units_and_precision() {
        let w = Wrench::from_arrays([1.0, -2.5, 3.0], [0.25, 0.0, -4.0]);
        assert_eq!(
            format!("{w}"),
            "force [1, -2.5, 3] N, moment [0.25, 0, -4] N*m"
        );
        assert_eq!(
            format!("{w:.1}"),
            "force [1.0, -2.5, 3.0] N, moment [0.2, 0.0, -4.0] N*m"
        );
        assert_eq!(
            format!("{w:?}"),
            "Wrench { force: [1.0, -2.5, 3.0], moment: [0.25, 0.0, -4.0] }"
        );
    }

    #[test]
    fn payload_prints_what_new_takes() {
        let p = Payload::new(800.0, [0.1, 0.0, 0.3], [95.0, 80.0, 60.0, 1.0, 0.0, 0.0]).unwrap();
        assert_eq!(
            format!("{p}"),
            "800 kg, centre of mass [0.1, 0, 0.3] m in {N}, inertia [95, 80, 60, 1, 0, 0] kg*m^2 about it"
        );
        assert_eq!(
            format!("{p:?}"),
            "Payload { mass: 800.0, com: [0.1, 0.0, 0.3], inertia: [95.0, 80.0, 60.0, 1.0, 0.0, 0.0] }"
        );
    }

    #[test]
    fn capsule_and_axis_print_with_units() {
        let c = Capsule::new([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.2);
        assert_eq!(
            format!("{c}"),
            "capsule [0, 0, 0] m to [1, 0, 0] m, radius 0.2 m"
        );
        let a = JointAxis::new([0.0, 0.0, 0.5], [0.0, 0.0, 1.0], true);
        assert_eq!(
            format!("{a}"),
            "revolute axis [0, 0, 1] through [0, 0, 0.5] m"
        );
    }

    #[test]
    fn pose_prints_rows_and_metres() {
        let p = Pose::from_arrays(
            [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            [0.5, 0.0, 1.25],
        );
        assert_eq!(
            format!("{p}"),
            "rotation [[0, -1, 0], [1, 0, 0], [0, 0, 1]], origin [0.5, 0, 1.25] m"
        );
        assert_eq!(
            format!("{p:.1}"),
            "rotation [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], origin [0.5, 0.0, 1.2] m"
        );
        assert_eq!(
            format!("{p:?}"),
            "Pose { rotation: [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], origin: [0.5, 0.0, 1.25] }"
        );
    }
}

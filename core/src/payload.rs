//! What the robot carries: a rigid body fixed to the last link, given as the robot file gives
//! a link (mass, centre of mass in {N}, inertia about the centre of mass with the axes of {N}).

use crate::inertia::{
    check_inertia, from_inertial_parameters, inertial_parameters, parallel_axis, InertiaProblem,
    PARAMETERS,
};
use core::fmt;
use nalgebra::{Matrix3, Vector3};

/// A payload on the last link.
#[derive(Clone, Copy, PartialEq)]
pub struct Payload {
    mass: f64,
    com: Vector3<f64>,
    /// `[xx, yy, zz, xy, xz, yz]` about the centre of mass, axes of {N}, kg*m^2.
    inertia: [f64; 6],
    /// The ten parameters about {N}, made once: generated code reads them on every call.
    parameters: [f64; PARAMETERS],
}

/// Why a payload was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PayloadError {
    /// A value is NaN or infinite: which (`mass`, `com`, `inertia`).
    NonFinite(&'static str),
    NegativeMass(f64),
    /// Mass zero with an inertia that is not.
    MasslessWithInertia,
    Inertia(InertiaProblem),
    /// A finite value beyond its plausibility limit ([`PAYLOAD_LIMITS`]): which, the value
    /// and the limit.
    Implausible(&'static str, f64, f64),
}

/// The largest payload any robot carries, by a wide margin, in magnitude: the mass, kg; each
/// component of the centre of mass, m; each entry of the inertia, kg*m^2. Within them the ten
/// parameters and what the dynamics make of them stay finite (a centre of mass at 1e200 m made
/// the parameters infinite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PayloadLimits {
    pub mass: f64,
    pub com: f64,
    pub inertia: f64,
}

/// See [`PayloadLimits`].
pub const PAYLOAD_LIMITS: PayloadLimits = PayloadLimits {
    mass: 1e6,
    com: 1e3,
    inertia: 1e9,
};

impl fmt::Display for PayloadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PayloadError::NonFinite(what) => write!(f, "payload {what} is not finite"),
            PayloadError::NegativeMass(m) => write!(f, "payload mass must be >= 0 kg, found {m}"),
            PayloadError::MasslessWithInertia => {
                f.write_str("a massless payload (mass 0) must have zero inertia")
            }
            PayloadError::Inertia(problem) => write!(f, "payload inertia: {problem}"),
            PayloadError::Implausible(what, value, limit) => write!(
                f,
                "payload {what} {value:e} is beyond the plausibility limit {limit:e}"
            ),
        }
    }
}

impl core::error::Error for PayloadError {}

impl Payload {
    /// Nothing carried.
    pub const NONE: Payload = Payload {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: [0.0; 6],
        parameters: [0.0; PARAMETERS],
    };

    /// `mass` in kg; `com` in m in the frame of the last joint {N} (the frame link N's `com`
    /// uses in the robot file); `inertia` = `[xx, yy, zz, xy, xz, yz]` in kg*m^2, the tensor's
    /// entries as in the robot file, about the payload's centre of mass, axes of {N}. Refuses
    /// non-finite values, a negative mass and an inertia that is not physically possible (the
    /// robot file's rule, without rounding allowance).
    pub fn new(mass: f64, com: [f64; 3], inertia: [f64; 6]) -> Result<Payload, PayloadError> {
        if !mass.is_finite() {
            return Err(PayloadError::NonFinite("mass"));
        }
        if !com.iter().all(|v| v.is_finite()) {
            return Err(PayloadError::NonFinite("com"));
        }
        if !inertia.iter().all(|v| v.is_finite()) {
            return Err(PayloadError::NonFinite("inertia"));
        }
        if mass < 0.0 {
            return Err(PayloadError::NegativeMass(mass));
        }
        let limits = PAYLOAD_LIMITS;
        let beyond = |values: &[f64], limit: f64| values.iter().copied().find(|v| v.abs() > limit);
        for (what, values, limit) in [
            ("mass", &[mass][..], limits.mass),
            ("com", &com[..], limits.com),
            ("inertia", &inertia[..], limits.inertia),
        ] {
            if let Some(value) = beyond(values, limit) {
                return Err(PayloadError::Implausible(what, value, limit));
            }
        }
        if mass == 0.0 && inertia.iter().any(|&v| v != 0.0) {
            return Err(PayloadError::MasslessWithInertia);
        }
        let mut payload = Payload {
            mass,
            com: Vector3::new(com[0], com[1], com[2]),
            inertia,
            parameters: [0.0; PARAMETERS],
        };
        check_inertia(&payload.inertia_about_com(), 0.0).map_err(PayloadError::Inertia)?;
        let c = payload.com;
        let j = payload.inertia_about_com() + parallel_axis(&c, mass);
        payload.parameters = inertial_parameters(mass, &(c * mass), &j);
        Ok(payload)
    }

    /// The payload whose ten parameters about {N} are `p` (the layout of [`Payload::parameters`]),
    /// with the same checks as [`Payload::new`]: what an estimate becomes when it is used.
    pub fn from_parameters(p: &[f64; PARAMETERS]) -> Result<Payload, PayloadError> {
        if !p.iter().all(|v| v.is_finite()) {
            return Err(PayloadError::NonFinite("parameters"));
        }
        let (m, h, j) = from_inertial_parameters(p);
        if m < 0.0 {
            return Err(PayloadError::NegativeMass(m));
        }
        if m == 0.0 {
            return match h.iter().chain(j.iter()).all(|&v| v == 0.0) {
                true => Ok(Payload::NONE),
                false => Err(PayloadError::MasslessWithInertia),
            };
        }
        let c = h / m;
        let i = j - parallel_axis(&c, m);
        let inertia = [
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 2)],
        ];
        Payload::new(m, [c.x, c.y, c.z], inertia)
    }

    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Centre of mass in {N}, m.
    pub fn com(&self) -> Vector3<f64> {
        self.com
    }

    /// `[xx, yy, zz, xy, xz, yz]` about the centre of mass, axes of {N}, kg*m^2: the entries
    /// `Payload::new` took.
    pub fn inertia(&self) -> [f64; 6] {
        self.inertia
    }

    /// The tensor about the centre of mass, axes of {N}.
    pub fn inertia_about_com(&self) -> Matrix3<f64> {
        let [xx, yy, zz, xy, xz, yz] = self.inertia;
        Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
    }

    /// The ten inertial parameters about the origin of {N}, in which the base wrench is linear:
    /// `[m, m cx, m cy, m cz, Jxx, Jxy, Jxz, Jyy, Jyz, Jzz]` (see
    /// [`inertial_parameters`]) with J = I_c + m (|c|^2 E - c c^T).
    #[inline]
    pub fn parameters(&self) -> [f64; PARAMETERS] {
        self.parameters
    }
}

impl Default for Payload {
    fn default() -> Self {
        Payload::NONE
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::string::ToString;

    #[test]
    fn a_box_on_the_flange() {
        // 1000 kg, 300 mm off the flange along z, a 1 m x 1 m x 0.6 m box.
        let (m, a, b, h) = (1000.0, 1.0, 1.0, 0.6);
        let (ixx, izz) = (m * (b * b + h * h) / 12.0, m * (a * a + b * b) / 12.0);
        let p = Payload::new(m, [0.0, 0.0, 0.3], [ixx, ixx, izz, 0.0, 0.0, 0.0]).unwrap();
        let k = p.parameters();
        assert_eq!(&k[..4], &[1000.0, 0.0, 0.0, 300.0]);
        // About the flange: Jxx = Ixx + m z^2, Jzz = Izz, no products.
        assert!((k[4] - (ixx + m * 0.09)).abs() < 1e-9);
        assert!((k[7] - (ixx + m * 0.09)).abs() < 1e-9);
        assert!((k[9] - izz).abs() < 1e-12);
        assert_eq!([k[5], k[6], k[8]], [0.0; 3]);
        assert_eq!(Payload::NONE.parameters(), [0.0; 10]);
        // Back from the parameters: the same payload, to rounding.
        let back = Payload::from_parameters(&k).unwrap();
        assert!((back.com() - p.com()).norm() < 1e-15);
        assert!((back.inertia_about_com() - p.inertia_about_com()).norm() < 1e-9);
        assert_eq!(Payload::from_parameters(&[0.0; 10]), Ok(Payload::NONE));
        let mut massless = [0.0; 10];
        massless[4] = 1.0;
        assert_eq!(
            Payload::from_parameters(&massless),
            Err(PayloadError::MasslessWithInertia)
        );
        assert_eq!(Payload::default(), Payload::NONE);
    }

    #[test]
    fn impossible_payloads_are_refused() {
        assert_eq!(
            Payload::new(f64::NAN, [0.0; 3], [0.0; 6]),
            Err(PayloadError::NonFinite("mass"))
        );
        assert_eq!(
            Payload::new(1.0, [0.0, f64::INFINITY, 0.0], [0.0; 6]),
            Err(PayloadError::NonFinite("com"))
        );
        assert_eq!(
            Payload::new(-1.0, [0.0; 3], [0.0; 6]),
            Err(PayloadError::NegativeMass(-1.0))
        );
        assert_eq!(
            Payload::new(0.0, [0.0; 3], [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]),
            Err(PayloadError::MasslessWithInertia)
        );
        let triangle = Payload::new(1.0, [0.0; 3], [0.1, 0.1, 0.5, 0.0, 0.0, 0.0]);
        assert!(matches!(
            triangle,
            Err(PayloadError::Inertia(InertiaProblem::Triangle { .. }))
        ));
        // Products can make a diagonal-looking tensor impossible.
        let products = Payload::new(1.0, [0.0; 3], [1.0, 1.0, 1.0, 1.5, 0.0, 0.0]);
        assert!(matches!(
            products,
            Err(PayloadError::Inertia(InertiaProblem::NegativeMoment { .. }))
        ));
        // Finite values that would overflow the parameters, or no robot carries.
        assert_eq!(
            Payload::new(1.0, [1e200, 0.0, 0.0], [0.0; 6]),
            Err(PayloadError::Implausible("com", 1e200, 1e3))
        );
        assert_eq!(
            Payload::new(2e6, [0.0; 3], [0.0; 6]),
            Err(PayloadError::Implausible("mass", 2e6, 1e6))
        );
        assert_eq!(
            Payload::new(1.0, [0.0; 3], [1e10, 1e10, 1e10, 0.0, 0.0, 0.0])
                .map_err(|e| e.to_string()),
            Err("payload inertia 1e10 is beyond the plausibility limit 1e9".into())
        );
        // A point mass and a thin rod are possible.
        assert!(Payload::new(5.0, [0.1, 0.0, 0.0], [0.0; 6]).is_ok());
        assert!(Payload::new(5.0, [0.0; 3], [0.0, 1.0, 1.0, 0.0, 0.0, 0.0]).is_ok());
    }
}

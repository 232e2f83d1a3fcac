//! A robot prepared for the recursion: both D-H conventions become modified steps between
//! joint frames, each link's inertia becomes mass, first moment and inertia about its frame's
//! origin, and (for generated code) the parameters are regrouped exactly.

use crate::angle::Angle;
use crate::frames::{rot_x_of, rot_z_of, SensorFrame};
use crate::model::{Convention, JointKind, Link, Robot};
use nalgebra::{Matrix3, Vector3};

/// Inertia of a body about the origin of the frame it is expressed in.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyInertia {
    pub mass: f64,
    /// m * c, kg*m.
    pub first_moment: Vector3<f64>,
    /// J = I_c + m (|c|^2 E - c c^T), kg*m^2.
    pub inertia_at_origin: Matrix3<f64>,
}

impl BodyInertia {
    pub fn zero() -> BodyInertia {
        BodyInertia {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            inertia_at_origin: Matrix3::zeros(),
        }
    }

    /// From COM, inertia about the COM, and the rigid transform `rotation`, `offset` that maps
    /// coordinates of the link's frame into the frame the recursion uses.
    pub fn of_link(link: &Link, rotation: &Matrix3<f64>, offset: &Vector3<f64>) -> BodyInertia {
        let c = offset + rotation * link.com;
        let i_c = rotation * link.inertia.matrix() * rotation.transpose();
        let m = link.mass;
        BodyInertia {
            mass: m,
            first_moment: c * m,
            inertia_at_origin: i_c + parallel_axis(&c, m),
        }
    }

    /// Adds `other`, given in a frame whose origin is at `offset` and whose axes are
    /// `rotation` in this body's frame (the parameters are linear, so bodies just add).
    pub fn absorb(&mut self, other: &BodyInertia, rotation: &Matrix3<f64>, offset: &Vector3<f64>) {
        let m = other.mass;
        let h = rotation * other.first_moment;
        let p = offset;
        let identity = Matrix3::identity();
        self.inertia_at_origin += rotation * other.inertia_at_origin * rotation.transpose()
            + parallel_axis(p, m)
            + identity * (2.0 * p.dot(&h))
            - p * h.transpose()
            - h * p.transpose();
        self.first_moment += p * m + h;
        self.mass += m;
    }

    /// The centre of mass and the inertia about it (`None` for a massless body).
    pub fn about_com(&self) -> Option<(Vector3<f64>, Matrix3<f64>)> {
        if self.mass.is_nan() || self.mass <= 0.0 {
            return None;
        }
        let c = self.first_moment / self.mass;
        Some((c, self.inertia_at_origin - parallel_axis(&c, self.mass)))
    }
}

pub use dh_core::inertia::parallel_axis;

/// One joint of the chain in modified form: `RotX(alpha) TransX(a) RotZ(theta) TransZ(d)` from
/// the previous joint frame, with the joint moving about (or along) the new z axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    pub kind: JointKind,
    pub alpha: Angle,
    pub a: f64,
    pub d: f64,
    pub theta: Angle,
    pub body: BodyInertia,
}

/// A robot prepared for the recursion: both conventions become modified steps between joint
/// frames (for standard D-H, the frame just after joint i's motion, before TransX(a_i)
/// RotX(alpha_i); link i's inertia is carried into it).
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    pub steps: Vec<Step>,
    pub base: Option<BodyInertia>,
    pub gravity: Vector3<f64>,
    pub sensor: SensorFrame,
}

/// The rotation and offset that carry link i's frame (the file's) into the joint frame the
/// recursion keeps its body in: identity for modified D-H; for standard D-H, link i's frame
/// is `TransX(a_i) RotX(alpha_i)` after the joint frame (the two commute).
pub fn link_to_step_frame(robot: &Robot, i: usize) -> (Matrix3<f64>, Vector3<f64>) {
    match robot.convention {
        Convention::Modified => (Matrix3::identity(), Vector3::zeros()),
        Convention::Standard => {
            let joint = &robot.joints[i];
            (rot_x_of(joint.alpha), Vector3::new(joint.a, 0.0, 0.0))
        }
    }
}

/// Regroups inertial parameters (as in Khalil and Bennis' base parameters) without changing
/// any output: the part of a revolute link's parameters that is invariant under rotation about
/// its joint axis (mass m, first moment MZ along z, inertia diag(J_yy, J_yy, 0)) moves exactly
/// as if it were fixed to the previous link, and exerts no moment about its own axis, so it
/// is moved there, from the flange to the base. Every joint torque and the base wrench are
/// unchanged; the link keeps only what its own rotation sees, and its terms in m*vd vanish.
fn regroup(steps: &mut [Step], base: &mut BodyInertia) {
    for j in (0..steps.len()).rev() {
        if steps[j].kind != JointKind::Revolute {
            continue;
        }
        let body = &mut steps[j].body;
        let a = body.inertia_at_origin[(1, 1)];
        let moved = BodyInertia {
            mass: body.mass,
            first_moment: Vector3::new(0.0, 0.0, body.first_moment.z),
            inertia_at_origin: Matrix3::from_diagonal(&Vector3::new(a, a, 0.0)),
        };
        body.mass = 0.0;
        body.first_moment.z = 0.0;
        body.inertia_at_origin[(0, 0)] -= a;
        body.inertia_at_origin[(1, 1)] = 0.0;
        // Frame j in frame j-1 at q_j = 0; the moved part is symmetric about z_j, so the
        // joint angle does not matter.
        let step = &steps[j];
        let rotation = rot_x_of(step.alpha) * rot_z_of(step.theta);
        let offset = rot_x_of(step.alpha) * Vector3::new(step.a, 0.0, 0.0)
            + rotation * Vector3::new(0.0, 0.0, step.d);
        match j {
            0 => base.absorb(&moved, &rotation, &offset),
            _ => steps[j - 1].body.absorb(&moved, &rotation, &offset),
        }
    }
}

impl Chain {
    /// The chain the generated code is made from: inertial parameters regrouped.
    pub fn new(robot: &Robot) -> Chain {
        let mut chain = Chain::without_regrouping(robot);
        let base = chain.base.get_or_insert_with(BodyInertia::zero);
        regroup(&mut chain.steps, base);
        chain
    }

    /// Each link with its own inertial parameters, as in the file (for comparisons and
    /// identification).
    pub fn without_regrouping(robot: &Robot) -> Chain {
        let joints = &robot.joints;
        let steps = joints
            .iter()
            .enumerate()
            .map(|(i, joint)| {
                // Standard D-H: the step into joint frame i is the previous link's
                // TransX(a) RotX(alpha), then this joint's RotZ(theta) TransZ(d).
                let (alpha, a) = match (robot.convention, i) {
                    (Convention::Modified, _) => (joint.alpha, joint.a),
                    (Convention::Standard, 0) => (Angle::ZERO, 0.0),
                    (Convention::Standard, _) => (joints[i - 1].alpha, joints[i - 1].a),
                };
                let (rotation, offset) = link_to_step_frame(robot, i);
                Step {
                    kind: joint.kind,
                    alpha,
                    a,
                    d: joint.d,
                    theta: joint.theta,
                    body: BodyInertia::of_link(&joint.link, &rotation, &offset),
                }
            })
            .collect::<Vec<_>>();
        Chain {
            steps,
            base: robot
                .base
                .as_ref()
                .map(|b| BodyInertia::of_link(b, &Matrix3::identity(), &Vector3::zeros())),
            gravity: robot.gravity,
            sensor: SensorFrame::of(&robot.sensor),
        }
    }

    pub fn dof(&self) -> usize {
        self.steps.len()
    }
}

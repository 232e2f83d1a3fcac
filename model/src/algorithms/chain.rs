//! A robot prepared for the recursion: both D-H conventions become modified steps between
//! joint frames, each link's inertia becomes mass, first moment and inertia about its frame's
//! origin, and (for generated code) the parameters are regrouped exactly.

use crate::angle::Angle;
use crate::frames::{angle_sin_cos, joint_sin_cos, rot_x_of, rot_z_of, SensorFrame, StepRotation};
use crate::robot::{Convention, JointKind, Link, Robot};
use crate::scalar::{c, constant_matrix, mat_mul, mat_vec, Scalar};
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
        let (m, h, j) = moved_parameters(
            &other.mass,
            &other.first_moment,
            &other.inertia_at_origin,
            rotation,
            offset,
        );
        self.inertia_at_origin += j;
        self.first_moment += h;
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

/// A body's mass, first moment and inertia about the origin, given in a frame whose origin is
/// at `offset` and whose axes are `rotation` in another frame: the same body's parameters in
/// that other frame, over any [`Scalar`] (the payload's are run-time inputs, and so is a
/// prismatic joint's offset in the mass matrix's composite bodies). With h = R h':
/// J = R J' R^T + m (|p|^2 E - p p^T) + 2 (p . h) E - p h^T - h p^T, built symmetric.
pub fn moved_parameters<S: Scalar>(
    mass: &S,
    first_moment: &Vector3<S>,
    inertia: &Matrix3<S>,
    rotation: &Matrix3<f64>,
    offset: &Vector3<S>,
) -> (S, Vector3<S>, Matrix3<S>) {
    let r = constant_matrix::<S>(rotation);
    let r_t = constant_matrix::<S>(&rotation.transpose());
    let p = offset;
    let m = mass.clone();
    let h = mat_vec(&r, first_moment);
    let turned = mat_mul(&mat_mul(&r, inertia), &r_t);
    // m (|p|^2 E - p p^T) + 2 (p . h) E - p h^T - h p^T, entry by entry and through the moved
    // first moment h' = p m + h, so that the terms of a zero offset component vanish instead of
    // cancelling and each product of an offset with a parameter is made once: on the diagonal
    // sum over k != r of p_k (h'_k + h_k), off it -(p_r h'_k + p_k h_r).
    let moved_h = p.clone() * m.clone() + h.clone();
    let entry = |r: usize, k: usize| {
        let moved = if r == k {
            (0..3).filter(|&i| i != r).fold(S::zero(), |sum, i| {
                sum + p[i].clone() * (moved_h[i].clone() + h[i].clone())
            })
        } else {
            -(p[r].clone() * moved_h[k].clone() + p[k].clone() * h[r].clone())
        };
        turned[(r, k)].clone() + moved
    };
    let upper = [
        [entry(0, 0), entry(0, 1), entry(0, 2)],
        [S::zero(), entry(1, 1), entry(1, 2)],
        [S::zero(), S::zero(), entry(2, 2)],
    ];
    let j = Matrix3::from_fn(|r, k| upper[r.min(k)][r.max(k)].clone());
    (m, moved_h, j)
}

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

impl Step {
    /// The rotation into this step's joint frame from its parent and the frame's origin in the
    /// parent, at joint position `q` (the sines and cosines named after `link` in generated
    /// code; a prismatic joint's offset `d{link}`).
    pub fn frame<S: Scalar>(&self, q: &S, link: usize) -> (StepRotation<S>, Vector3<S>) {
        let (sin_alpha, cos_alpha) = angle_sin_cos::<S>(self.alpha);
        let (sin_theta, cos_theta, d) = match self.kind {
            JointKind::Revolute => {
                let (s, co) = joint_sin_cos(q, self.theta, link);
                (s, co, c::<S>(self.d))
            }
            JointKind::Prismatic => {
                let (s, co) = angle_sin_cos::<S>(self.theta);
                let d = (q.clone() + c(self.d)).named(|| format!("d{link}"));
                (s, co, d)
            }
        };
        let rotation = StepRotation {
            sin_alpha,
            cos_alpha,
            sin_theta,
            cos_theta,
        };
        let origin = rotation.child_origin(self.a, d);
        (rotation, origin)
    }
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
    /// Carries coordinates of the file's last link frame {N}, where a payload is given, into
    /// the chain's last joint frame: rotation and offset (identity for modified D-H).
    pub flange: (Matrix3<f64>, Vector3<f64>),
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

/// A body's mass, first moment and inertia about its frame's origin, over any [`Scalar`].
pub type Parameters<S> = (S, Vector3<S>, Matrix3<S>);

/// Splits a revolute link's parameters into what its own rotation sees (kept: MX, MY,
/// XX - YY, the products and ZZ) and what is invariant under rotation about its axis (moved:
/// m, MZ and diag(YY, YY, 0)), for regrouping.
pub fn split_invariant<S: Scalar>(body: &Parameters<S>) -> (Parameters<S>, Parameters<S>) {
    let (m, h, j) = body;
    let a = j[(1, 1)].clone();
    let moved = (
        m.clone(),
        Vector3::new(S::zero(), S::zero(), h.z.clone()),
        Matrix3::from_diagonal(&Vector3::new(a.clone(), a.clone(), S::zero())),
    );
    let mut kept_j = j.clone();
    kept_j[(0, 0)] = j[(0, 0)].clone() - a;
    kept_j[(1, 1)] = S::zero();
    let kept = (
        S::zero(),
        Vector3::new(h.x.clone(), h.y.clone(), S::zero()),
        kept_j,
    );
    (kept, moved)
}

/// Frame j in frame j-1 at q_j = 0 (rotation, origin). A part symmetric about z_j moves as if
/// fixed to link j-1 whatever the joint angle.
pub fn step_placement(step: &Step) -> (Matrix3<f64>, Vector3<f64>) {
    let rotation = rot_x_of(step.alpha) * rot_z_of(step.theta);
    let offset = rot_x_of(step.alpha) * Vector3::new(step.a, 0.0, 0.0)
        + rotation * Vector3::new(0.0, 0.0, step.d);
    (rotation, offset)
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
        let body = &steps[j].body;
        let (kept, moved) =
            split_invariant(&(body.mass, body.first_moment, body.inertia_at_origin));
        let (mass, first_moment, inertia_at_origin) = kept;
        steps[j].body = BodyInertia {
            mass,
            first_moment,
            inertia_at_origin,
        };
        let moved = BodyInertia {
            mass: moved.0,
            first_moment: moved.1,
            inertia_at_origin: moved.2,
        };
        let (rotation, offset) = step_placement(&steps[j]);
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
            flange: link_to_step_frame(robot, joints.len().saturating_sub(1)),
        }
    }

    pub fn dof(&self) -> usize {
        self.steps.len()
    }
}

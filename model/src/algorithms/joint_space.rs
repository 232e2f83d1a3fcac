//! Joint-space dynamics over any [`Scalar`], so that the generator records straight-line code
//! from these functions too: the mass matrix (by composite bodies, or as the recursion's
//! torques of a unit acceleration of each joint), the bias and gravity torques (the
//! recursion's torques at zero acceleration), and forward dynamics by a straight-line LDL^T
//! factorisation of the symmetric positive definite mass matrix.

use crate::angle::Angle;
use crate::chain::{moved_parameters, Chain, Parameters};
use crate::frames::{rot_x_of, StepRotation};
use crate::newton_euler::{
    inverse_dynamics, inverse_dynamics_with_payload, link_parameters, Dynamics,
};
use crate::robot::{Drive, JointKind};
use crate::scalar::{c, cross, Scalar};
use dh_core::inertia::PARAMETERS;
use dh_core::ldl::{factor_ldl, solve_factored};
use nalgebra::{Matrix3, Vector3};

/// A payload fixed to the last link: its ten parameters about {N} and the depth it is
/// regrouped to (see [`inverse_dynamics_with_payload`]).
#[derive(Debug)]
pub struct Carried<'a, S> {
    pub parameters: &'a [S; PARAMETERS],
    pub depth: usize,
}

// By hand: `S` itself need not be `Copy` (the symbolic scalar is not) for the reference to be.
impl<S> Clone for Carried<'_, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S> Copy for Carried<'_, S> {}

/// One pass of the recursion, carrying the payload if there is one.
pub(crate) fn dynamics<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    payload: Option<Carried<S>>,
) -> Dynamics<S> {
    match payload {
        Some(Carried { parameters, depth }) => {
            inverse_dynamics_with_payload(chain, q, qd, qdd, parameters, depth)
        }
        None => inverse_dynamics(chain, q, qd, qdd),
    }
}

fn torques<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    payload: Option<Carried<S>>,
) -> Vec<S> {
    dynamics(chain, q, qd, qdd, payload).joint_torques
}

/// M(q), row by row, by the composite-rigid-body algorithm: each joint's composite body (its
/// link and everything beyond, payload included) is gathered once from the flange in, and
/// M's column j is the force a unit acceleration of joint j gives that body, carried from
/// frame j towards the base and read on each joint axis (Featherstone's CRBA, in the
/// recursion's frames and parameters: mass, first moment, inertia about the joint frame's
/// origin). The entries above the diagonal are computed and mirrored, so M is exactly
/// symmetric. The regrouped parameters of generated code give the same M: they give the
/// same torques for every motion.
pub fn mass_matrix<S: Scalar>(chain: &Chain, q: &[S], payload: Option<Carried<S>>) -> Vec<Vec<S>> {
    mass_matrix_by(MassMatrixMethod::CompositeBodies, chain, q, payload)
}

/// Two ways to the same M(q): the generator records both and keeps the one with fewer
/// operations for the robot at hand. Composite bodies (CRBA) share each joint's outer links
/// across its column and usually win, by far on full inertia tensors; unit accelerations
/// can win where regrouping has left the links' parameters very sparse.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MassMatrixMethod {
    /// [`mass_matrix`]: the composite-rigid-body algorithm.
    #[default]
    CompositeBodies,
    /// Column j: the recursion's joint torques for a unit acceleration of joint j, at rest
    /// and without gravity (the definition of M, straight from inverse dynamics).
    UnitAccelerations,
}

impl MassMatrixMethod {
    pub const ALL: [MassMatrixMethod; 2] = [
        MassMatrixMethod::CompositeBodies,
        MassMatrixMethod::UnitAccelerations,
    ];
}

/// M(q) by `method`.
pub fn mass_matrix_by<S: Scalar>(
    method: MassMatrixMethod,
    chain: &Chain,
    q: &[S],
    payload: Option<Carried<S>>,
) -> Vec<Vec<S>> {
    match method {
        MassMatrixMethod::CompositeBodies => composite_bodies(chain, q, payload),
        MassMatrixMethod::UnitAccelerations => unit_accelerations(chain, q, payload),
    }
}

/// Of each column only the entries on and below the diagonal are taken (they need only the
/// links from joint j out) and mirrored, so M is exactly symmetric.
fn unit_accelerations<S: Scalar>(
    chain: &Chain,
    q: &[S],
    payload: Option<Carried<S>>,
) -> Vec<Vec<S>> {
    let n = chain.dof();
    let mut still = chain.clone();
    still.gravity = Vector3::zeros();
    let zeros = vec![S::zero(); n];
    let mut m = vec![vec![S::zero(); n]; n];
    for j in 0..n {
        let mut unit = zeros.clone();
        unit[j] = S::one();
        let column = torques(&still, q, &zeros, &unit, payload);
        for (i, value) in column.into_iter().enumerate().skip(j) {
            m[i][j] = value.clone();
            m[j][i] = value;
        }
    }
    m
}

fn composite_bodies<S: Scalar>(chain: &Chain, q: &[S], payload: Option<Carried<S>>) -> Vec<Vec<S>> {
    let n = chain.dof();
    assert!(q.len() == n, "joint state of the wrong length");
    // Step i's frame (joint frame i + 1 in joint frame i) for i >= 1: nothing is carried
    // into the base.
    let frames: Vec<_> = (1..n).map(|i| chain.steps[i].frame(&q[i], i + 1)).collect();
    let step_frame = |i: usize| &frames[i - 1];
    let mut composites = link_parameters(chain, payload);
    for i in (1..n).rev() {
        let (rotation, origin) = step_frame(i);
        let outer = in_parent_frame(&composites[i], chain.steps[i].alpha, rotation, origin);
        let own = &mut composites[i - 1];
        own.0 += outer.0;
        own.1 += outer.1;
        own.2 += outer.2;
    }
    let along_axis =
        |i: usize, (force, moment): &(Vector3<S>, Vector3<S>)| match chain.steps[i].kind {
            JointKind::Revolute => moment.z.clone(),
            JointKind::Prismatic => force.z.clone(),
        };
    let mut m = vec![vec![S::zero(); n]; n];
    for j in 0..n {
        let (mass, h, inertia) = &composites[j];
        // Rate of change of the composite body's momentum (linear, and angular about the
        // frame's origin) for a unit acceleration along or about z at rest.
        let mut wrench = match chain.steps[j].kind {
            JointKind::Revolute => (
                Vector3::new(-h.y.clone(), h.x.clone(), S::zero()),
                inertia.column(2).into_owned(),
            ),
            JointKind::Prismatic => (
                Vector3::new(S::zero(), S::zero(), mass.clone()),
                Vector3::new(h.y.clone(), -h.x.clone(), S::zero()),
            ),
        };
        m[j][j] = along_axis(j, &wrench);
        for i in (0..j).rev() {
            let (rotation, origin) = step_frame(i + 1);
            let force = rotation.to_parent(&wrench.0);
            let moment = rotation.to_parent(&wrench.1) + cross(origin, &force);
            wrench = (force, moment);
            let value = along_axis(i, &wrench);
            m[i][j] = value.clone();
            m[j][i] = value;
        }
    }
    m
}

/// A body's parameters in its joint frame, in the parent joint frame: turned about z by the
/// joint angle (XX + YY does not change, so YY costs no product), then the constant twist
/// about x and the shift to the frame's origin.
fn in_parent_frame<S: Scalar>(
    (mass, h, inertia): &Parameters<S>,
    alpha: Angle,
    rotation: &StepRotation<S>,
    origin: &Vector3<S>,
) -> Parameters<S> {
    let (s, co) = (&rotation.sin_theta, &rotation.cos_theta);
    let (cc, ss, sc) = (
        co.clone() * co.clone(),
        s.clone() * s.clone(),
        s.clone() * co.clone(),
    );
    let (xx, yy, xy) = (&inertia[(0, 0)], &inertia[(1, 1)], &inertia[(0, 1)]);
    let turned_xx =
        xx.clone() * cc.clone() + yy.clone() * ss.clone() - xy.clone() * (sc.clone() + sc.clone());
    // XX + YY does not change.
    let turned_yy = (xx.clone() + yy.clone()) - turned_xx.clone();
    let turned_xy = (xx.clone() - yy.clone()) * sc + xy.clone() * (cc - ss);
    let (xz, yz) = (&inertia[(0, 2)], &inertia[(1, 2)]);
    let turned_xz = co.clone() * xz.clone() - s.clone() * yz.clone();
    let turned_yz = s.clone() * xz.clone() + co.clone() * yz.clone();
    let turned = Matrix3::new(
        turned_xx.clone(),
        turned_xy.clone(),
        turned_xz.clone(),
        turned_xy,
        turned_yy,
        turned_yz.clone(),
        turned_xz,
        turned_yz,
        inertia[(2, 2)].clone(),
    );
    let turned_h = Vector3::new(
        co.clone() * h.x.clone() - s.clone() * h.y.clone(),
        s.clone() * h.x.clone() + co.clone() * h.y.clone(),
        h.z.clone(),
    );
    moved_parameters(mass, &turned_h, &turned, &rot_x_of(alpha), origin)
}

/// Coriolis, centrifugal and gravity torques: the joint torques at zero acceleration.
pub fn bias_torques<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    payload: Option<Carried<S>>,
) -> Vec<S> {
    torques(chain, q, qd, &vec![S::zero(); chain.dof()], payload)
}

/// The torques that hold the robot still against gravity.
pub fn gravity_torques<S: Scalar>(chain: &Chain, q: &[S], payload: Option<Carried<S>>) -> Vec<S> {
    let zeros = vec![S::zero(); chain.dof()];
    torques(chain, q, &zeros, &zeros, payload)
}

/// The accelerations that torques `tau` give: M(q) qdd = tau - bias(q, qd), solved by an LDL^T
/// factorisation written out entry by entry (no pivoting: M is symmetric positive definite
/// for any physically possible robot with a moving mass on every joint).
pub fn forward_dynamics<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    tau: &[S],
    payload: Option<Carried<S>>,
) -> Vec<S> {
    forward_dynamics_by(
        MassMatrixMethod::CompositeBodies,
        chain,
        q,
        qd,
        tau,
        payload,
    )
}

/// [`forward_dynamics`] with M(q) by `method`.
pub fn forward_dynamics_by<S: Scalar>(
    method: MassMatrixMethod,
    chain: &Chain,
    q: &[S],
    qd: &[S],
    tau: &[S],
    payload: Option<Carried<S>>,
) -> Vec<S> {
    forward_dynamics_with_drives_by(method, chain, None, q, qd, tau, payload)
}

/// The accelerations that torques `tau` give, `drives` (one per joint) adding each joint's
/// armature to M's diagonal and taking its friction from the torques; `None`: no drives.
pub fn forward_dynamics_with_drives_by<S: Scalar>(
    method: MassMatrixMethod,
    chain: &Chain,
    drives: Option<&[Drive]>,
    q: &[S],
    qd: &[S],
    tau: &[S],
    payload: Option<Carried<S>>,
) -> Vec<S> {
    let n = chain.dof();
    let mut m = mass_matrix_by(method, chain, q, payload);
    let bias = bias_torques(chain, q, qd, payload);
    let mut x: Vec<S> = tau
        .iter()
        .zip(&bias)
        .map(|(t, b)| t.clone() - b.clone())
        .collect();
    for (i, drive) in drives.into_iter().flatten().enumerate() {
        if drive.armature != 0.0 {
            m[i][i] += c(drive.armature);
        }
        x[i] -= crate::drive::friction_torque(&drive.friction, &qd[i]);
    }
    let (mut l, mut ld) = (vec![S::zero(); n * n], vec![S::zero(); n * n]);
    let mut d = vec![S::zero(); n];
    factor_ldl(n, |i, j| m[i][j].clone(), &mut l, &mut ld, &mut d);
    solve_factored(n, &l, &d, &mut x);
    x
}

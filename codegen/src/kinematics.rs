//! Forward kinematics in the file's own convention, written once over [`Scalar`]: the poses of
//! the link frames {i} and, from them, each link's capsule in the sensor frame {S}, which the
//! generated `capsules` function returns for contact localisation.

use crate::model::{Convention, JointKind, Robot};
use crate::newton_euler::{
    angle_sin_cos as constant_sin_cos, c, constant_matrix, constant_vector, mat_vec,
};
use crate::scalar::Scalar;
use nalgebra::{Matrix3, Vector3};

fn rot_x<S: Scalar>(s: S, co: S) -> Matrix3<S> {
    Matrix3::new(
        c(1.0),
        c(0.0),
        c(0.0),
        c(0.0),
        co.clone(),
        -s.clone(),
        c(0.0),
        s,
        co,
    )
}

fn rot_z<S: Scalar>(s: S, co: S) -> Matrix3<S> {
    Matrix3::new(
        co.clone(),
        -s.clone(),
        c(0.0),
        s,
        co,
        c(0.0),
        c(0.0),
        c(0.0),
        c(1.0),
    )
}

fn mat_mul<S: Scalar>(a: &Matrix3<S>, b: &Matrix3<S>) -> Matrix3<S> {
    Matrix3::from_fn(|r, k| {
        a[(r, 0)].clone() * b[(0, k)].clone()
            + a[(r, 1)].clone() * b[(1, k)].clone()
            + a[(r, 2)].clone() * b[(2, k)].clone()
    })
}

/// Rotation and origin of every link frame {i} in {0} at joint positions `q`.
pub fn link_frames<S: Scalar>(robot: &Robot, q: &[S]) -> Vec<(Matrix3<S>, Vector3<S>)> {
    let mut rotation: Matrix3<S> = Matrix3::identity();
    let mut origin: Vector3<S> = Vector3::zeros();
    let mut frames = Vec::with_capacity(robot.dof());
    for (i, joint) in robot.joints.iter().enumerate() {
        let (st, ct) = match joint.kind {
            JointKind::Revolute => match joint.theta.quarter_turns() {
                Some(_) => {
                    let (s, co) = q[i].sin_cos();
                    let (so, coo) = constant_sin_cos::<S>(joint.theta);
                    // sin(q + k 90 deg), cos(q + k 90 deg) fold to signed sin q, cos q.
                    (
                        s.clone() * coo.clone() + co.clone() * so.clone(),
                        co * coo - s * so,
                    )
                }
                None => (q[i].clone() + c(joint.theta.radians())).sin_cos(),
            },
            JointKind::Prismatic => constant_sin_cos(joint.theta),
        };
        let d: S = match joint.kind {
            JointKind::Revolute => c(joint.d),
            JointKind::Prismatic => q[i].clone() + c(joint.d),
        };
        let (sa, ca) = constant_sin_cos::<S>(joint.alpha);
        let (rx, rz) = (rot_x(sa, ca), rot_z(st, ct));
        match robot.convention {
            Convention::Modified => {
                // RotX(alpha) TransX(a) RotZ(theta) TransZ(d)
                let before = mat_mul(&rotation, &rx);
                origin += before.column(0).into_owned() * c::<S>(joint.a);
                rotation = mat_mul(&before, &rz);
                origin += rotation.column(2).into_owned() * d;
            }
            Convention::Standard => {
                // RotZ(theta) TransZ(d) TransX(a) RotX(alpha)
                origin += rotation.column(2).into_owned() * d;
                let turned = mat_mul(&rotation, &rz);
                origin += turned.column(0).into_owned() * c::<S>(joint.a);
                rotation = mat_mul(&turned, &rx);
            }
        }
        frames.push((rotation.clone(), origin.clone()));
    }
    frames
}

/// End points of each link's capsule in {S} (`None` for links without one), flattened as
/// [from x, y, z, to x, y, z].
pub fn capsule_points<S: Scalar>(robot: &Robot, q: &[S]) -> Vec<Option<[S; 6]>> {
    let frames = link_frames(robot, q);
    let r_t = robot.sensor.rotation().transpose();
    let to_sensor = |p: Vector3<S>| -> Vector3<S> {
        mat_vec(
            &constant_matrix(&r_t),
            &(p - constant_vector(&robot.sensor.origin)),
        )
    };
    robot
        .joints
        .iter()
        .zip(&frames)
        .map(|(joint, (rotation, origin))| {
            joint.link.capsule.as_ref().map(|capsule| {
                let point = |p: &Vector3<f64>| {
                    to_sensor(origin.clone() + mat_vec(rotation, &constant_vector(p)))
                };
                let (a, b) = (point(&capsule.from), point(&capsule.to));
                [
                    a.x.clone(),
                    a.y.clone(),
                    a.z.clone(),
                    b.x.clone(),
                    b.y.clone(),
                    b.z.clone(),
                ]
            })
        })
        .collect()
}

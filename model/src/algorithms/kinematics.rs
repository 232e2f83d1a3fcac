//! Forward kinematics in the file's own convention, written once over [`Scalar`]: the poses of
//! the link frames {i} and, from them, each link's capsule and each joint's axis in the sensor
//! frame {S} (for contact localisation), the frames and the flange in {S}, and the flange's
//! Jacobian and acceleration bias.

use crate::chain::Chain;
use crate::frames::{angle_sin_cos, joint_sin_cos, rot_x, rot_z, SensorFrame};
use crate::newton_euler::last_link_acceleration;
use crate::robot::{Convention, JointKind, Robot};
use crate::scalar::{c, constant_matrix, constant_vector, cross, mat_mul, mat_vec, named, Scalar};
use nalgebra::{Matrix3, Vector3};

/// Rotation and origin of every link frame {i} in {0} at joint positions `q`.
pub fn link_frames<S: Scalar>(robot: &Robot, q: &[S]) -> Vec<(Matrix3<S>, Vector3<S>)> {
    let mut rotation: Matrix3<S> = Matrix3::identity();
    let mut origin: Vector3<S> = Vector3::zeros();
    let mut frames = Vec::with_capacity(robot.dof());
    for (i, joint) in robot.joints.iter().enumerate() {
        let link = i + 1;
        let ((st, ct), d) = match joint.kind {
            JointKind::Revolute => (joint_sin_cos(&q[i], joint.theta, link), c(joint.d)),
            JointKind::Prismatic => (
                angle_sin_cos(joint.theta),
                (q[i].clone() + c(joint.d)).named(|| format!("d{link}")),
            ),
        };
        let (sa, ca) = angle_sin_cos::<S>(joint.alpha);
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
        // Named for the generated code: `r<i>_<row><column>` and `o<i>_<axis>`.
        rotation = Matrix3::from_fn(|r, k| {
            rotation[(r, k)]
                .clone()
                .named(|| format!("r{link}_{}{}", r + 1, k + 1))
        });
        origin = named(origin, || format!("o{link}"));
        frames.push((rotation.clone(), origin.clone()));
    }
    frames
}

/// End points of each link's capsule in {S} (`None` for links without one), flattened as
/// [from x, y, z, to x, y, z].
pub fn capsule_points<S: Scalar>(robot: &Robot, q: &[S]) -> Vec<Option<[S; 6]>> {
    let frames = link_frames(robot, q);
    let sensor = SensorFrame::of(&robot.sensor);
    robot
        .joints
        .iter()
        .zip(&frames)
        .map(|(joint, (rotation, origin))| {
            joint.link.capsule.as_ref().map(|capsule| {
                let point = |p: &Vector3<f64>| {
                    sensor.point(&(origin.clone() + mat_vec(rotation, &constant_vector(p))))
                };
                six(&point(&capsule.from), &point(&capsule.to))
            })
        })
        .collect()
}

/// Each joint's axis in {S} (the Jacobian's columns): a point of it and its unit direction,
/// flattened as [point x, y, z, direction x, y, z]. Joint i turns or slides along z of frame
/// {i} in the modified convention and of frame {i-1} in the standard one.
pub fn joint_axis_values<S: Scalar>(robot: &Robot, q: &[S]) -> Vec<[S; 6]> {
    let frames = link_frames(robot, q);
    let sensor = SensorFrame::of(&robot.sensor);
    let base = (Matrix3::<S>::identity(), Vector3::<S>::zeros());
    (0..robot.dof())
        .map(|i| {
            let (rotation, origin) = match robot.convention {
                Convention::Modified => &frames[i],
                Convention::Standard if i == 0 => &base,
                Convention::Standard => &frames[i - 1],
            };
            six(
                &sensor.point(origin),
                &sensor.vector(&rotation.column(2).into_owned()),
            )
        })
        .collect()
}

/// A frame's rotation and origin.
pub type Frame<S> = (Matrix3<S>, Vector3<S>);

/// Every link frame {i} in {S} at joint positions `q`.
pub fn link_frames_in_sensor_frame<S: Scalar>(robot: &Robot, q: &[S]) -> Vec<Frame<S>> {
    let sensor = SensorFrame::of(&robot.sensor);
    (link_frames(robot, q).iter())
        .map(|(rotation, origin)| (sensor.rotation(rotation), sensor.point(origin)))
        .collect()
}

/// The flange in {0}: the last link frame {N} composed with the robot's tool pose.
fn flange_in_base_frame<S: Scalar>(robot: &Robot, q: &[S]) -> Frame<S> {
    let frames = link_frames(robot, q);
    let (rotation, origin) = frames.last().cloned().unwrap_or_else(|| {
        // A robot has at least one joint; without any, {N} is {0}.
        (Matrix3::identity(), Vector3::zeros())
    });
    let tool = &robot.tool;
    (
        mat_mul(&rotation, &constant_matrix(&tool.rotation())),
        origin.clone() + mat_vec(&rotation, &constant_vector(&tool.origin)),
    )
}

/// The flange in {S} at joint positions `q`.
pub fn flange_in_sensor_frame<S: Scalar>(robot: &Robot, q: &[S]) -> Frame<S> {
    let sensor = SensorFrame::of(&robot.sensor);
    let (rotation, origin) = flange_in_base_frame(robot, q);
    (sensor.rotation(&rotation), sensor.point(&origin))
}

/// What joint `axis` ([point, direction] in {S}, from [`joint_axis_values`]) gives a point
/// `at` (in {S}) that it moves, per unit of its velocity: the linear velocity (`direction x
/// (at - point)` for a revolute joint, `direction` for a prismatic one) and the angular
/// velocity (`direction`, or zero). `dh_core::JointAxis::lever` is the linear part over f64.
fn jacobian_column<S: Scalar>(
    axis: &[S; 6],
    revolute: bool,
    at: &Vector3<S>,
) -> (Vector3<S>, Vector3<S>) {
    let point = Vector3::new(axis[0].clone(), axis[1].clone(), axis[2].clone());
    let direction = Vector3::new(axis[3].clone(), axis[4].clone(), axis[5].clone());
    match revolute {
        true => (cross(&direction, &(at.clone() - point)), direction),
        false => (direction, Vector3::zeros()),
    }
}

/// The flange's geometric Jacobian at joint positions `q`: six rows (linear velocity of the
/// flange's origin, then angular velocity, in {S}) of one entry per joint.
pub fn flange_jacobian_rows<S: Scalar>(robot: &Robot, q: &[S]) -> Vec<Vec<S>> {
    let (_, at) = flange_in_sensor_frame(robot, q);
    let axes = joint_axis_values(robot, q);
    let mut rows: Vec<Vec<S>> = (0..6).map(|_| Vec::with_capacity(robot.dof())).collect();
    for (joint, axis) in robot.joints.iter().zip(&axes) {
        let revolute = joint.kind == JointKind::Revolute;
        let (linear, angular) = jacobian_column(axis, revolute, &at);
        for k in 0..3 {
            rows[k].push(linear[k].clone());
            rows[3 + k].push(angular[k].clone());
        }
    }
    rows
}

/// The flange's acceleration bias `dJ/dt qd` at joint positions `q` and velocities `qd`: the
/// classical acceleration of the flange's origin, then the angular acceleration, in {S}, with
/// `qdd = 0`. It is the recursion's forward pass (the links' accelerations, as the dynamics
/// computes them) without gravity, at the flange's origin, turned from the chain's last joint
/// frame into {S}; {S} is fixed, so turning adds no terms.
pub fn flange_acceleration_bias<S: Scalar>(
    robot: &Robot,
    chain: &Chain,
    q: &[S],
    qd: &[S],
) -> [Vector3<S>; 2] {
    // The tool's origin in the chain's last joint frame (which is {N} for modified D-H).
    let (flange_rotation, flange_offset) = &chain.flange;
    let point = flange_offset + flange_rotation * robot.tool.origin;
    let at_rest = vec![S::zero(); q.len()];
    let (linear, angular) = last_link_acceleration(chain, q, qd, &at_rest, &point);
    // The last joint frame's axes in {0}: {N}'s, less the constant turn from it to {N}.
    let frames = link_frames(robot, q);
    let to_base = match frames.last() {
        Some((rotation, _)) => mat_mul(rotation, &constant_matrix(&flange_rotation.transpose())),
        None => Matrix3::identity(),
    };
    let sensor = SensorFrame::of(&robot.sensor);
    [linear, angular].map(|v| sensor.vector(&mat_vec(&to_base, &v)))
}

/// Two vectors' coordinates one after the other.
fn six<S: Scalar>(a: &Vector3<S>, b: &Vector3<S>) -> [S; 6] {
    let [x, y, z] = [0, 1, 2].map(|k| a[k].clone());
    let [u, v, w] = [0, 1, 2].map(|k| b[k].clone());
    [x, y, z, u, v, w]
}

/// A point given in link i's frame (`link` counts from 1), in {S}, at joint positions `q`.
pub fn point_in_sensor_frame(
    robot: &Robot,
    q: &[f64],
    link: usize,
    p: &Vector3<f64>,
) -> Vector3<f64> {
    let (rotation, origin) = &link_frames::<f64>(robot, q)[link - 1];
    SensorFrame::of(&robot.sensor).point(&(origin + rotation * p))
}

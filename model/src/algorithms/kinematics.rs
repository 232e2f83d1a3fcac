//! Forward kinematics in the file's own convention, written once over [`Scalar`]: the poses of
//! the link frames {i} and, from them, each link's capsule in the sensor frame {S}, which the
//! generated `capsules` function returns for contact localisation.

use crate::frames::{angle_sin_cos, joint_sin_cos, rot_x, rot_z, SensorFrame};
use crate::robot::{Convention, JointKind, Robot};
use crate::scalar::{c, constant_vector, mat_mul, mat_vec, named, Scalar};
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

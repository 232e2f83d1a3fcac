//! The regressors: what the robot exerts on the sensor, and what each joint must apply, per
//! unit of each body's ten inertial parameters, from the same forward pass as the recursion
//! (the wrench and the joint torques are linear in them).

use super::{forward_pass, FrameMotion};
use crate::chain::{moved_parameters, Chain};
use crate::robot::JointKind;
use crate::scalar::{c, constant_matrix, constant_vector, cross, mat_vec, Scalar};
use dh_core::inertia::{from_inertial_parameters, inertial_parameters, PARAMETERS};
use nalgebra::{Matrix3, Vector3};

/// Pose in {S} of {0} and of every joint frame (rotation from the frame to {S}, origin in
/// {S}), composed once from the forward pass's steps.
fn poses_in_sensor<S: Scalar>(
    chain: &Chain,
    frames: &[FrameMotion<S>],
) -> Vec<(Matrix3<S>, Vector3<S>)> {
    let sensor = &chain.sensor;
    let mut rotation: Matrix3<S> = constant_matrix(&sensor.rotation.transpose());
    let mut origin: Vector3<S> = -mat_vec(&rotation, &constant_vector(&sensor.origin));
    let mut poses = vec![(rotation.clone(), origin.clone())];
    for frame in frames {
        origin += mat_vec(&rotation, &frame.offset);
        // Rows of the rotation turn with each step.
        let rows: Vec<Vector3<S>> = (0..3)
            .map(|r| frame.rotation.to_child(&rotation.row(r).transpose()))
            .collect();
        rotation = Matrix3::from_fn(|r, k| rows[r][k].clone());
        poses.push((rotation.clone(), origin.clone()));
    }
    poses
}

/// A frame's motion as the forward pass leaves it: `w`, `wd`, `vd` (gravity included) and
/// `u` = skew(wd) + skew(w)^2.
type Motion<'a, S> = (
    &'a Vector3<S>,
    &'a Vector3<S>,
    &'a Vector3<S>,
    &'a Matrix3<S>,
);

/// What a body fixed to a frame makes the robot exert on the sensor per unit of each of its
/// ten parameters about the frame's origin (force, moment in {S}): the frame's motion and its
/// pose in {S}.
fn body_columns<S: Scalar>(
    motion: Motion<S>,
    pose: &(Matrix3<S>, Vector3<S>),
) -> [(Vector3<S>, Vector3<S>); PARAMETERS] {
    // The robot pushes on the sensor with the opposite of what its bodies need.
    body_wrenches(motion, pose, true)
}

/// The force and moment (about {S}'s origin, in {S}) that move a body fixed to a frame, per
/// unit of each of its ten parameters about the frame's origin.
fn body_needs<S: Scalar>(
    motion: Motion<S>,
    pose: &(Matrix3<S>, Vector3<S>),
) -> [(Vector3<S>, Vector3<S>); PARAMETERS] {
    body_wrenches(motion, pose, false)
}

/// [`body_needs`], each negated where `on_sensor`. Negated as each is formed: the order in which
/// the recorded graph's nodes are made decides the generated code's names.
fn body_wrenches<S: Scalar>(
    (w, wd, vd, u): Motion<S>,
    (rotation, origin): &(Matrix3<S>, Vector3<S>),
    on_sensor: bool,
) -> [(Vector3<S>, Vector3<S>); PARAMETERS] {
    let unit = |k: usize| Vector3::from_fn(|r, _| c::<S>(if r == k { 1.0 } else { 0.0 }));
    // Each parameter's force and moment at the frame's origin, in the frame.
    let mut columns: Vec<(Vector3<S>, Vector3<S>)> = vec![(vd.clone(), Vector3::zeros())];
    for k in 0..3 {
        columns.push((u.column(k).into_owned(), cross(&unit(k), vd)));
    }
    for (a, b) in [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)] {
        let e = Matrix3::from_fn(|r, k| {
            c::<S>(if (r, k) == (a, b) || (r, k) == (b, a) {
                1.0
            } else {
                0.0
            })
        });
        columns.push((
            Vector3::zeros(),
            mat_vec(&e, wd) + cross(w, &mat_vec(&e, w)),
        ));
    }
    std::array::from_fn(|k| {
        let (f, n) = &columns[k];
        let force = mat_vec(rotation, f);
        let moment = mat_vec(rotation, n) + cross(origin, &force);
        if on_sensor {
            (-force, -moment)
        } else {
            (force, moment)
        }
    })
}

/// The columns as six rows of ten.
fn as_rows<S: Scalar>(columns: &[(Vector3<S>, Vector3<S>); PARAMETERS]) -> [[S; PARAMETERS]; 6] {
    std::array::from_fn(|row| {
        std::array::from_fn(|k| {
            if row < 3 {
                columns[k].0[row].clone()
            } else {
                columns[k].1[row - 3].clone()
            }
        })
    })
}

/// The base wrench per unit of each body's ten parameters (the full regressor, in blocks of
/// six rows by ten): the base body (at rest in {0}: only its weight shows), then each link
/// about its joint frame's origin, as `Chain::without_regrouping` keeps the parameters.
pub fn link_regressors<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    qdd: &[S],
) -> Vec<[[S; PARAMETERS]; 6]> {
    let frames = forward_pass(chain, q, qd, qdd, |_, _| {});
    let poses = poses_in_sensor(chain, &frames);
    let at_rest = (
        Vector3::zeros(),
        Vector3::zeros(),
        constant_vector::<S>(&-chain.gravity),
        Matrix3::zeros(),
    );
    let mut blocks = vec![as_rows(&body_columns(
        (&at_rest.0, &at_rest.1, &at_rest.2, &at_rest.3),
        &poses[0],
    ))];
    for (frame, pose) in frames.iter().zip(&poses[1..]) {
        blocks.push(as_rows(&body_columns(
            (&frame.w, &frame.wd, &frame.vd, &frame.u),
            pose,
        )));
    }
    blocks
}

/// The joint torques per unit of each body's ten parameters: `rows[i][b][k]` is what joint i
/// (N*m, or N for a prismatic joint) must apply per unit of body b's parameter k, bodies and
/// parameters as in [`link_regressors`] (the base body first, never moved by a joint: zero).
/// Joint i carries every body from its own link out: the axis's share of the wrench each
/// needs, `d . (M - p x F)` for a revolute joint turning about direction d through p (in {S},
/// M about {S}'s origin), `d . F` for a prismatic one.
pub fn joint_torque_regressors<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    qdd: &[S],
) -> Vec<Vec<[S; PARAMETERS]>> {
    let frames = forward_pass(chain, q, qd, qdd, |_, _| {});
    let poses = poses_in_sensor(chain, &frames);
    let needs: Vec<[(Vector3<S>, Vector3<S>); PARAMETERS]> = frames
        .iter()
        .zip(&poses[1..])
        .map(|(frame, pose)| body_needs((&frame.w, &frame.wd, &frame.vd, &frame.u), pose))
        .collect();
    let bodies = frames.len() + 1;
    let zero = || std::array::from_fn(|_| S::zero());
    chain
        .steps
        .iter()
        .enumerate()
        .map(|(i, step)| {
            // Joint i moves along z of the frame it leads into, through that frame's origin.
            let (rotation, point) = &poses[i + 1];
            let axis: Vector3<S> = rotation.column(2).into_owned();
            let mut row: Vec<[S; PARAMETERS]> = (0..bodies).map(|_| zero()).collect();
            for (j, body) in needs.iter().enumerate().skip(i) {
                row[j + 1] = std::array::from_fn(|k| {
                    let (force, moment) = &body[k];
                    match step.kind {
                        JointKind::Revolute => dot(&axis, &(moment - cross(point, force))),
                        JointKind::Prismatic => dot(&axis, force),
                    }
                });
            }
            row
        })
        .collect()
}

fn dot<S: Scalar>(a: &Vector3<S>, b: &Vector3<S>) -> S {
    a.x.clone() * b.x.clone() + a.y.clone() * b.y.clone() + a.z.clone() * b.z.clone()
}

/// What a payload adds to the base wrench per unit of each of its ten parameters: six rows
/// (force, then moment, in {S}) of ten (the layout of `Payload::parameters`, about {N}): the
/// last frame's body columns, mapped from {N} to the chain's last frame.
pub fn payload_regressor<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    qdd: &[S],
) -> [[S; PARAMETERS]; 6] {
    let frames = forward_pass(chain, q, qd, qdd, |_, _| {});
    let poses = poses_in_sensor(chain, &frames);
    let last = frames.last().expect("a chain has at least one joint");
    let in_sensor = body_columns(
        (&last.w, &last.wd, &last.vd, &last.u),
        poses.last().expect("one pose per frame"),
    );
    let moved = flange_map(chain);
    std::array::from_fn(|row| {
        let last_body: [S; PARAMETERS] = std::array::from_fn(|j| {
            if row < 3 {
                in_sensor[j].0[row].clone()
            } else {
                in_sensor[j].1[row - 3].clone()
            }
        });
        about_flange(&last_body, &moved)
    })
}

/// What a payload adds to each joint's torque (N*m, or N for a prismatic joint) per unit of
/// each of its ten parameters: N rows (joint order) of ten (the layout of
/// `Payload::parameters`, about {N}): the last body's columns of [`joint_torque_regressors`],
/// mapped from {N} to the chain's last frame as in [`payload_regressor`].
pub fn payload_torque_regressor<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    qdd: &[S],
) -> Vec<[S; PARAMETERS]> {
    let moved = flange_map(chain);
    joint_torque_regressors(chain, q, qd, qdd)
        .into_iter()
        .map(|row| about_flange(row.last().expect("a chain has at least one joint"), &moved))
        .collect()
}

/// The parameters are given about {N}; the chain's last frame may differ (standard D-H): they
/// map linearly, so a payload's parameter k is the combination `moved[k]` of the last frame's.
fn flange_map(chain: &Chain) -> Vec<[f64; PARAMETERS]> {
    let (turn, offset) = &chain.flange;
    (0..PARAMETERS)
        .map(|k| {
            let mut p = [0.0; PARAMETERS];
            p[k] = 1.0;
            let (m, h, j) = payload_in_frame_parameters(&p, turn, offset);
            inertial_parameters(m, &h, &j)
        })
        .collect()
}

/// A row of the last body's columns (per unit of its parameters in the chain's last frame) as
/// the payload's (per unit of its parameters about {N}).
fn about_flange<S: Scalar>(
    last_body: &[S; PARAMETERS],
    moved: &[[f64; PARAMETERS]],
) -> [S; PARAMETERS] {
    std::array::from_fn(|k| {
        (0..PARAMETERS).fold(S::zero(), |sum, j| {
            sum + last_body[j].clone() * c::<S>(moved[k][j])
        })
    })
}

/// One set of f64 parameters about {N} moved into the chain's last frame.
fn payload_in_frame_parameters(
    p: &[f64; PARAMETERS],
    rotation: &Matrix3<f64>,
    offset: &Vector3<f64>,
) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let (m, h, j) = from_inertial_parameters(p);
    moved_parameters(&m, &h, &j, rotation, offset)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::newton_euler::{reference, reference_with_payload};
    use crate::random::SplitMix;
    use crate::robot_file::read::parse_robot;

    /// The joint torques with a payload are those without it plus the payload's regressor
    /// times its parameters: on a modified D-H arm and on a standard D-H one (whose last frame
    /// is not {N}).
    #[test]
    fn the_payload_torque_regressor_is_what_the_payload_adds_to_the_torques() {
        let payload = [3.0, 0.3, -0.15, 0.6, 0.4, 0.01, -0.02, 0.35, 0.03, 0.2];
        for file in ["franka_panda.yaml", "stanford_arm.yaml"] {
            let path = format!("{}/../robots/{file}", env!("CARGO_MANIFEST_DIR"));
            let robot = parse_robot(file, &std::fs::read_to_string(path).unwrap()).unwrap();
            let chain = Chain::new(&robot);
            let n = robot.dof();
            let mut random = SplitMix(17);
            for _ in 0..20 {
                let [q, qd, qdd] = [3.0, 2.0, 5.0]
                    .map(|r| -> Vec<f64> { (0..n).map(|_| random.uniform(-r, r)).collect() });
                let without = reference(&chain, &q, &qd, &qdd).joint_torques;
                let with = reference_with_payload(&chain, &q, &qd, &qdd, &payload).joint_torques;
                let rows = payload_torque_regressor(&chain, &q, &qd, &qdd);
                assert_eq!(rows.len(), n);
                for i in 0..n {
                    let added: f64 = rows[i].iter().zip(&payload).map(|(y, p)| y * p).sum();
                    let scale = with[i].abs().max(1.0);
                    assert!(
                        (without[i] + added - with[i]).abs() <= 1e-12 * scale,
                        "{file} joint {i}: {} vs {}",
                        without[i] + added,
                        with[i]
                    );
                }
            }
        }
    }
}

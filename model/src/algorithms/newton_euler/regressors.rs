//! The regressors: what the robot exerts on the sensor per unit of each body's ten inertial
//! parameters, from the same forward pass as the recursion (the wrench is linear in them).

use super::{forward_pass, FrameMotion};
use crate::chain::{moved_parameters, Chain};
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

/// What a body fixed to a frame makes the robot exert on the sensor per unit of each of its
/// ten parameters about the frame's origin (force, moment in {S}): the frame's motion (`w`,
/// `wd`, `vd` with gravity, `u` = skew(wd) + skew(w)^2) and its pose in {S}.
fn body_columns<S: Scalar>(
    (w, wd, vd, u): (&Vector3<S>, &Vector3<S>, &Vector3<S>, &Matrix3<S>),
    (rotation, origin): &(Matrix3<S>, Vector3<S>),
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
    // In {S}, negated: the robot pushes on the sensor with the opposite of what it needs.
    std::array::from_fn(|k| {
        let (f, n) = &columns[k];
        let force = mat_vec(rotation, f);
        let moment = mat_vec(rotation, n) + cross(origin, &force);
        (-force, -moment)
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
    // The parameters are given about {N}; the chain's last frame may differ (standard D-H):
    // the parameters map linearly, so each column is a constant combination of these.
    let (turn, offset) = &chain.flange;
    let moved: Vec<[f64; PARAMETERS]> = (0..PARAMETERS)
        .map(|k| {
            let mut p = [0.0; PARAMETERS];
            p[k] = 1.0;
            let (m, h, j) = payload_in_frame_parameters(&p, turn, offset);
            inertial_parameters(m, &h, &j)
        })
        .collect();
    std::array::from_fn(|row| {
        std::array::from_fn(|k| {
            (0..PARAMETERS).fold(S::zero(), |sum, j| {
                let part = if row < 3 {
                    &in_sensor[j].0[row]
                } else {
                    &in_sensor[j].1[row - 3]
                };
                sum + part.clone() * c::<S>(moved[k][j])
            })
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

//! A serial chain of URDF bodies as an exact modified D-H model (Craig's convention).
//!
//! In the zero configuration every joint is a line: a point and a unit direction in the root
//! frame. D-H frame {i} has its z axis along joint i's line (in the URDF axis's direction, so
//! q keeps its sign) and its x axis along the common normal to the next line; {0} sits on
//! joint 1's line as close to the root frame as it can be, and {N} on the last joint's line as
//! close to the tip link's frame. What no D-H frame can hold goes where the format has room
//! for it: the root frame's pose becomes the sensor pose, each body's inertia is re-expressed
//! in its D-H frame, and the zero positions become `theta` (revolute) and `d` (prismatic)
//! offsets.

use super::pose::Pose;
use super::tree::{Body, SerialChain};
use super::LENGTH_TOLERANCE_M;
use crate::angle::Angle;
use crate::chain::BodyInertia;
use crate::frames::{rot_x_of, rot_z_of};
use crate::robot::{Capsule, FixedPose, Inertia, Joint, Link, SensorPose};
use nalgebra::{Matrix3, Vector3};

/// Sines of angles below this are taken as parallel lines.
const PARALLEL: f64 = 1e-12;

/// A D-H frame at the zero configuration, in the root frame.
#[derive(Clone, Copy, Debug)]
struct Frame {
    origin: Vector3<f64>,
    x: Vector3<f64>,
    z: Vector3<f64>,
}

impl Frame {
    fn pose(&self) -> Pose {
        let y = self.z.cross(&self.x);
        Pose {
            rotation: Matrix3::from_columns(&[self.x, y, self.z]),
            origin: self.origin,
        }
    }
}

/// What the conversion makes of the chain, in the robot file's terms.
pub struct Converted {
    pub sensor: SensorPose,
    pub gravity: Vector3<f64>,
    pub base: Option<Link>,
    pub joints: Vec<Joint>,
    /// The tip link's frame in {N}, as the robot file's `tool` (roll, pitch, yaw).
    pub tool: FixedPose,
    /// The tip link's frame in {N}.
    pub tip_in_flange: Pose,
}

/// The D-H model of `chain`; `gravity` is in the root frame. `Err` only if the frames found
/// fail their own check (a bug, reported rather than compiled wrong).
pub fn to_dh(
    chain: &SerialChain,
    gravity: &Vector3<f64>,
    sensor_in_root: &Pose,
) -> Result<Converted, String> {
    let n = chain.joints.len();
    let zero = ZeroConfiguration::of(chain);
    let frames = dh_frames(&zero.lines, &zero.tip);
    let mut joints = Vec::with_capacity(n);
    for (i, joint) in chain.joints.iter().enumerate() {
        let row = dh_row(&frames[i], &frames[i + 1])
            .ok_or_else(|| format!(
                "joint `{}`: the D-H row found does not rebuild its frame (a bug in the URDF conversion)",
                joint.name
            ))?;
        let target = frames[i + 1].pose();
        let body_in_frame = target.inverse().then(&zero.body_poses[i + 1]);
        joints.push(Joint {
            name: joint.name.clone(),
            kind: joint.kind,
            alpha: row.alpha,
            a: row.a,
            d: row.d,
            theta: row.theta,
            link: moving_link(&chain.bodies[i + 1], &body_in_frame),
            limits: joint.limits,
            drive: joint.drive,
        });
    }
    let base_frame = frames[0].pose();
    let root_in_base = base_frame.inverse();
    let base = link_in(&chain.bodies[0], &root_in_base);
    let sensor_in_base = root_in_base.then(sensor_in_root);
    let sensor = fixed_pose(&sensor_in_base);
    if (sensor.rotation() - sensor_in_base.rotation).amax() > 1e-12 {
        return Err(
            "the sensor pose found does not rebuild the root frame (a bug in the URDF conversion)"
                .into(),
        );
    }
    let tip_in_flange = frames[n].pose().inverse().then(&zero.tip);
    let tool = fixed_pose(&tip_in_flange);
    if (tool.rotation() - tip_in_flange.rotation).amax() > 1e-12 {
        return Err(
            "the tool pose found does not rebuild the tip link's frame (a bug in the URDF conversion)"
                .into(),
        );
    }
    Ok(Converted {
        sensor,
        gravity: root_in_base.rotation * gravity,
        base: (base.mass > 0.0).then_some(base),
        joints,
        tool,
        tip_in_flange,
    })
}

/// The chain at q = 0, in the root frame.
struct ZeroConfiguration {
    /// Each body's frame, the root body's first.
    body_poses: Vec<Pose>,
    /// Each joint's line: a point and the unit direction.
    lines: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// The tip link's frame.
    tip: Pose,
}

impl ZeroConfiguration {
    fn of(chain: &SerialChain) -> Self {
        let n = chain.joints.len();
        let mut body_poses = vec![Pose::identity()];
        let mut lines = Vec::with_capacity(n);
        for joint in &chain.joints {
            let parent = body_poses[body_poses.len() - 1];
            let frame = parent.then(&joint.frame);
            lines.push((frame.origin, frame.rotation * joint.axis));
            body_poses.push(frame);
        }
        let tip = chain
            .bodies
            .last()
            .and_then(|b| b.pose_of(&chain.tip))
            .map(|p| body_poses[n].then(p))
            .unwrap_or(body_poses[n]);
        ZeroConfiguration {
            body_poses,
            lines,
            tip,
        }
    }
}

/// D-H frames {0} to {N} on the joint lines: {0} nearest the root frame, each next one on
/// the common normal, {N} nearest the tip's frame.
fn dh_frames(lines: &[(Vector3<f64>, Vector3<f64>)], tip: &Pose) -> Vec<Frame> {
    let mut frames = Vec::with_capacity(lines.len() + 1);
    let (p1, u1) = lines[0];
    let root = Pose::identity();
    frames.push(Frame {
        origin: foot(&root.origin, &p1, &u1),
        x: perpendicular_axis(&root.rotation, &u1, &Vector3::x()),
        z: u1,
    });
    // `reached`: where the previous frame's x axis meets this joint's line.
    let mut reached = frames[0].origin;
    for (i, (p, u)) in lines.iter().enumerate() {
        let previous = frames[frames.len() - 1];
        let frame = match lines.get(i + 1) {
            Some((p_next, u_next)) => {
                let (frame, a) = common_normal(&reached, u, p_next, u_next, &previous.x);
                reached = frame.origin + frame.x * a;
                frame
            }
            None => Frame {
                origin: foot(&tip.origin, p, u),
                x: perpendicular_axis(&tip.rotation, u, &previous.x),
                z: *u,
            },
        };
        frames.push(frame);
    }
    frames
}

/// One row of the D-H table.
struct DhRow {
    alpha: Angle,
    a: f64,
    d: f64,
    theta: Angle,
}

/// The row from frame `from` to frame `to`, if it rebuilds `to`.
fn dh_row(from: &Frame, to: &Frame) -> Option<DhRow> {
    let alpha = Angle::from_radians(f64::atan2(
        from.z.cross(&to.z).dot(&from.x),
        from.z.dot(&to.z),
    ));
    let theta = Angle::from_radians(f64::atan2(
        from.x.cross(&to.x).dot(&to.z),
        from.x.dot(&to.x),
    ));
    let step = to.origin - from.origin;
    let a = snap_length(step.dot(&from.x));
    let d = snap_length(step.dot(&to.z));
    // The row must rebuild the frame found.
    let rebuilt = from.pose().then(&Pose {
        rotation: rot_x_of(alpha) * rot_z_of(theta),
        origin: Vector3::new(a, 0.0, 0.0) + rot_x_of(alpha) * Vector3::new(0.0, 0.0, d),
    });
    let target = to.pose();
    let scale = 1.0 + target.origin.norm();
    if (rebuilt.rotation - target.rotation).amax() > 1e-9
        || (rebuilt.origin - target.origin).amax() > 1e-9 * scale
    {
        return None;
    }
    Some(DhRow { alpha, a, d, theta })
}

/// A moving body as the link of its D-H frame (`body_in_frame`: the body's frame there),
/// capsule included.
fn moving_link(body: &Body, body_in_frame: &Pose) -> Link {
    let mut link = link_in(body, body_in_frame);
    link.capsule = body.capsule.as_ref().map(|c| Capsule {
        from: body_in_frame.point(&c.from),
        to: body_in_frame.point(&c.to),
        radius: c.radius,
    });
    link
}

/// The point of the line (p, u) nearest to `point`.
fn foot(point: &Vector3<f64>, p: &Vector3<f64>, u: &Vector3<f64>) -> Vector3<f64> {
    let along = snap_length((point - p).dot(u));
    p + u * along
}

/// The first of `frame`'s x and y axes that is not along `u`, made perpendicular to `u`;
/// `fallback` (already perpendicular) when both are.
fn perpendicular_axis(
    frame: &Matrix3<f64>,
    u: &Vector3<f64>,
    fallback: &Vector3<f64>,
) -> Vector3<f64> {
    for column in 0..2 {
        let axis = frame.column(column).into_owned();
        let across = axis - u * axis.dot(u);
        if across.norm() > 1e-6 {
            return across.normalize();
        }
    }
    let across = fallback - u * fallback.dot(u);
    across.normalize()
}

/// Frame {i} on line i (through `reached`, direction `u`) with x along the common normal
/// to line i+1, and the normal's length (`a_i`). Parallel lines: the normal through `reached` (d = 0); intersecting lines:
/// x = +-(u x u_next), the sign nearer `previous_x`; coincident lines: `previous_x`.
fn common_normal(
    reached: &Vector3<f64>,
    u: &Vector3<f64>,
    p_next: &Vector3<f64>,
    u_next: &Vector3<f64>,
    previous_x: &Vector3<f64>,
) -> (Frame, f64) {
    let w = u.cross(u_next);
    let frame = |origin, x| Frame { origin, x, z: *u };
    let r = p_next - reached;
    if w.norm() < PARALLEL {
        let across = r - u * r.dot(u);
        let a = snap_length(across.norm());
        if a == 0.0 {
            return (frame(*reached, perpendicular_to(previous_x, u)), 0.0);
        }
        return (frame(*reached, across / across.norm()), a);
    }
    let w2 = w.norm_squared();
    let s = snap_length(r.cross(u_next).dot(&w) / w2);
    let t = r.cross(u).dot(&w) / w2;
    let on_this = reached + u * s;
    let gap = (p_next + u_next * t) - on_this;
    let a = snap_length(gap.norm());
    if a == 0.0 {
        let x = w / w2.sqrt();
        let x = if x.dot(previous_x) < 0.0 { -x } else { x };
        return (frame(on_this, x), 0.0);
    }
    (frame(on_this, gap / gap.norm()), a)
}

fn perpendicular_to(x: &Vector3<f64>, u: &Vector3<f64>) -> Vector3<f64> {
    (x - u * x.dot(u)).normalize()
}

/// Lengths below [`LENGTH_TOLERANCE_M`] are rounding of zero.
fn snap_length(v: f64) -> f64 {
    if v.abs() <= LENGTH_TOLERANCE_M {
        0.0
    } else {
        v
    }
}

/// A body's inertia as a link of the frame `body_in_frame` is given in.
fn link_in(body: &Body, body_in_frame: &Pose) -> Link {
    let (mass, com, inertia) = match body.parts.as_slice() {
        [(frame, mass, inertia)] => {
            let frame = body_in_frame.then(frame);
            let r = frame.rotation;
            (*mass, frame.origin, r * inertia.matrix() * r.transpose())
        }
        _ => {
            let mut moved = BodyInertia::zero();
            moved.absorb(
                &body.inertia,
                &body_in_frame.rotation,
                &body_in_frame.origin,
            );
            let (com, inertia) = moved
                .about_com()
                .unwrap_or((Vector3::zeros(), Matrix3::zeros()));
            (moved.mass, com, inertia)
        }
    };
    Link {
        mass,
        com,
        inertia: Inertia::from_matrix(&inertia),
        capsule: None,
    }
}

/// A pose as a robot file writes one (the sensor's in {0}, the tool's in {N}): origin and
/// R = Rz(yaw) Ry(pitch) Rx(roll).
fn fixed_pose(root: &Pose) -> FixedPose {
    let r = &root.rotation;
    let pitch = f64::atan2(-r[(2, 0)], (r[(0, 0)].powi(2) + r[(1, 0)].powi(2)).sqrt());
    let (roll, yaw) = if r[(0, 0)].abs() < 1e-12 && r[(1, 0)].abs() < 1e-12 {
        // Pitch +-90 degrees: only roll -+ yaw is defined; put it all in yaw.
        (0.0, f64::atan2(-r[(0, 1)], r[(1, 1)]))
    } else {
        (
            f64::atan2(r[(2, 1)], r[(2, 2)]),
            f64::atan2(r[(1, 0)], r[(0, 0)]),
        )
    };
    FixedPose {
        origin: root.origin.map(snap_length),
        rpy: [roll, pitch, yaw].map(Angle::from_radians),
    }
}

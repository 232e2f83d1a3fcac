//! Textbook rigid-body quantities of a robot, computed straight from the D-H matrices of the
//! file's own convention, sharing no code with the Newton-Euler recursion: link poses, centres
//! of mass, velocities from the geometric Jacobian, potential energy, momentum.
#![allow(dead_code)]

use dh_model::{Convention, JointKind, Link, Robot};
use nalgebra::{Matrix3, Matrix4, Vector3};

fn rot_x(a: f64) -> Matrix4<f64> {
    let (s, c) = a.sin_cos();
    Matrix4::new(
        1.0, 0.0, 0.0, 0.0, 0.0, c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0,
    )
}

fn rot_z(a: f64) -> Matrix4<f64> {
    let (s, c) = a.sin_cos();
    Matrix4::new(
        c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    )
}

fn trans(x: f64, y: f64, z: f64) -> Matrix4<f64> {
    Matrix4::new_translation(&Vector3::new(x, y, z))
}

fn rotation(t: &Matrix4<f64>) -> Matrix3<f64> {
    t.fixed_view::<3, 3>(0, 0).into_owned()
}

fn origin(t: &Matrix4<f64>) -> Vector3<f64> {
    t.fixed_view::<3, 1>(0, 3).into_owned()
}

/// One moving body in {0} at a joint state.
pub struct BodyState<'a> {
    pub link: &'a Link,
    /// Link frame {i} in {0}.
    pub pose: Matrix4<f64>,
    pub com: Vector3<f64>,
    /// Joint axis (unit) and a point on it, in {0}, of the joint that moves this link.
    pub axis: Vector3<f64>,
    pub axis_point: Vector3<f64>,
}

/// Poses of all links at `q`, following the convention's matrices literally.
pub fn bodies<'a>(robot: &'a Robot, q: &[f64]) -> Vec<BodyState<'a>> {
    let mut t = Matrix4::identity();
    let mut out = Vec::new();
    for (i, joint) in robot.joints.iter().enumerate() {
        let (theta, d) = match joint.kind {
            JointKind::Revolute => (q[i] + joint.theta.radians(), joint.d),
            JointKind::Prismatic => (joint.theta.radians(), q[i] + joint.d),
        };
        let (axis_frame, next) = match robot.convention {
            Convention::Modified => {
                let before = t * rot_x(joint.alpha.radians()) * trans(joint.a, 0.0, 0.0);
                (before, before * rot_z(theta) * trans(0.0, 0.0, d))
            }
            // Joint i moves about z_{i-1}.
            Convention::Standard => (
                t,
                t * rot_z(theta)
                    * trans(0.0, 0.0, d)
                    * trans(joint.a, 0.0, 0.0)
                    * rot_x(joint.alpha.radians()),
            ),
        };
        t = next;
        let com = origin(&t) + rotation(&t) * joint.link.com;
        out.push(BodyState {
            link: &joint.link,
            pose: t,
            com,
            axis: rotation(&axis_frame).column(2).into_owned(),
            axis_point: origin(&axis_frame),
        });
    }
    out
}

/// Linear and angular velocity of every link (COM velocity, angular velocity), in {0}.
pub fn velocities(robot: &Robot, q: &[f64], qd: &[f64]) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    let bodies = bodies(robot, q);
    (0..bodies.len())
        .map(|i| {
            let mut v = Vector3::zeros();
            let mut w = Vector3::zeros();
            for j in 0..=i {
                let joint = &robot.joints[j];
                let axis = bodies[j].axis;
                match joint.kind {
                    JointKind::Revolute => {
                        w += axis * qd[j];
                        v += axis.cross(&(bodies[i].com - bodies[j].axis_point)) * qd[j];
                    }
                    JointKind::Prismatic => v += axis * qd[j],
                }
            }
            (v, w)
        })
        .collect()
}

/// Potential energy -sum m g.r (base link included), J.
pub fn potential_energy(robot: &Robot, q: &[f64]) -> f64 {
    let base = robot
        .base
        .as_ref()
        .map_or(0.0, |b| -b.mass * robot.gravity.dot(&b.com));
    base + bodies(robot, q)
        .iter()
        .map(|b| -b.link.mass * robot.gravity.dot(&b.com))
        .sum::<f64>()
}

/// Total linear momentum and angular momentum about `point`, in {0}.
pub fn momentum(
    robot: &Robot,
    q: &[f64],
    qd: &[f64],
    point: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let bodies = bodies(robot, q);
    let mut p = Vector3::zeros();
    let mut l = Vector3::zeros();
    for (b, (v, w)) in bodies.iter().zip(velocities(robot, q, qd)) {
        let r = rotation(&b.pose);
        let inertia = r * b.link.inertia.matrix() * r.transpose();
        p += v * b.link.mass;
        l += (b.com - point).cross(&(v * b.link.mass)) + inertia * w;
    }
    (p, l)
}

/// The momentum of a body fixed to the last link (mass, centre of mass in the last link's
/// frame {N}, inertia about it with the axes of {N}): linear, and angular about `point`, in
/// {0}.
pub fn carried_momentum(
    robot: &Robot,
    q: &[f64],
    qd: &[f64],
    point: &Vector3<f64>,
    (mass, com, inertia): (f64, &Vector3<f64>, &Matrix3<f64>),
) -> (Vector3<f64>, Vector3<f64>) {
    let bodies = bodies(robot, q);
    let (last, (v, w)) = (
        bodies.last().expect("a joint"),
        velocities(robot, q, qd).pop().expect("a joint"),
    );
    let r = rotation(&last.pose);
    let at = origin(&last.pose) + r * com;
    // The body turns with the last link: its centre moves as that link's points do.
    let velocity = v + w.cross(&(at - last.com));
    let linear = velocity * mass;
    (
        linear,
        (at - point).cross(&linear) + r * inertia * r.transpose() * w,
    )
}

/// The static load on the sensor, in {S}: total weight and sum r x m g about the origin of {S}.
pub fn static_wrench(robot: &Robot, q: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
    let o = robot.sensor.origin;
    let g = robot.gravity;
    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();
    let mut add = |mass: f64, com: Vector3<f64>| {
        force += g * mass;
        moment += (com - o).cross(&(g * mass));
    };
    if let Some(b) = &robot.base {
        add(b.mass, b.com);
    }
    for b in bodies(robot, q) {
        add(b.link.mass, b.com);
    }
    let rt = robot.sensor.rotation().transpose();
    (rt * force, rt * moment)
}

/// Five-point central difference of f at t.
pub fn derivative<T>(f: impl Fn(f64) -> T, t: f64, h: f64) -> T
where
    T: std::ops::Sub<Output = T> + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
{
    (f(t - 2.0 * h) - f(t + 2.0 * h) + (f(t + h) - f(t - h)) * 8.0) * (1.0 / (12.0 * h))
}

/// Gradient of the potential energy: the static joint torques.
pub fn gravity_torques(robot: &Robot, q: &[f64]) -> Vec<f64> {
    (0..q.len())
        .map(|i| {
            derivative(
                |x| {
                    let mut qq = q.to_vec();
                    qq[i] = x;
                    potential_energy(robot, &qq)
                },
                q[i],
                1e-3,
            )
        })
        .collect()
}

/// What the robot exerts on the sensor along a trajectory, from Newton and Euler applied to
/// the whole robot: F = M g - dP/dt, M_o = sum (r - o) x m g - dL_o/dt, in {S}.
pub fn wrench_from_momentum(
    robot: &Robot,
    trajectory: &dyn Fn(f64) -> (Vec<f64>, Vec<f64>),
    t: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let o = robot.sensor.origin;
    let (q, _) = trajectory(t);
    let (static_force, static_moment) = static_wrench(robot, &q);
    // Small enough that the stencil's h^4 error stays far below the tolerance.
    let h = 2e-4;
    let dp = derivative(
        |s| {
            let (q, qd) = trajectory(s);
            momentum(robot, &q, &qd, &o).0
        },
        t,
        h,
    );
    let dl = derivative(
        |s| {
            let (q, qd) = trajectory(s);
            momentum(robot, &q, &qd, &o).1
        },
        t,
        h,
    );
    let rt = robot.sensor.rotation().transpose();
    (static_force - rt * dp, static_moment - rt * dl)
}

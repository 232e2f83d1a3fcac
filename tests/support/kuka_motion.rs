//! The KUKA driven by its own forward dynamics (the runtime model) for the base momentum
//! monitor's tests: a computed-torque controller's torque held over each 1 ms step, RK4 at
//! 0.25 ms, the base sensor's mean over each step integrated with the motion, and a push at a
//! point of a link.

use dh_dynamics::model::kinematics::point_in_sensor_frame;
use dh_dynamics::nalgebra::Vector3;
use dh_dynamics::{Payload, RobotDynamics, RuntimeRobot, Wrench};

pub const DT: f64 = 1e-3;
const SUBSTEPS: usize = 4;

pub fn kuka() -> dh_dynamics::Robot {
    dh_dynamics::Robot::from_path(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/kuka_kr1000.yaml"
    ))
    .unwrap()
}

/// A force fixed in {S}, at a point fixed on a link, between two times (on the integration's
/// steps, multiples of 0.25 ms).
#[derive(Clone, Copy)]
pub struct Push {
    /// 1-based.
    pub link: usize,
    pub point: Vector3<f64>,
    pub force: Vector3<f64>,
    pub from: f64,
    pub until: f64,
}

/// One sample as a controller has it: time, exact state, the sensor's mean over the step that
/// ends here and its reading at the instant (just after the sample's torque is applied), and
/// for the test the reading just before that switch and the external wrench's mean over the
/// step.
pub struct Sampled {
    pub t: f64,
    pub q: [f64; 6],
    pub qd: [f64; 6],
    pub sensor_mean: Wrench,
    pub sensor_instant: Wrench,
    pub sensor_before_switch: Wrench,
    pub external_mean: Wrench,
}

/// The reference motion every joint follows: sums of sines through the workspace.
pub fn reference(t: f64) -> ([f64; 6], [f64; 6], [f64; 6]) {
    let mut r = ([0.0; 6], [0.0; 6], [0.0; 6]);
    for i in 0..6 {
        let (a, w) = (0.5 - 0.05 * i as f64, 1.1 + 0.37 * i as f64);
        let (s, c) = (w * t + 0.4 * i as f64).sin_cos();
        r.0[i] = 0.2 * i as f64 - 0.3 + a * s;
        r.1[i] = a * w * c;
        r.2[i] = -a * w * w * s;
    }
    r
}

/// The KUKA (carrying `payload`) under a computed-torque controller (its own exact model, 10 Hz
/// position loops) with `push` acting on it, for `seconds` at 1 kHz.
pub fn simulate(seconds: f64, payload: &Payload, push: Option<Push>) -> Vec<Sampled> {
    let robot = kuka();
    let model = RuntimeRobot::<6>::new(robot.clone()).unwrap();
    let (kp, kd) = (400.0, 40.0);
    // Whether the push acts over the integration step that starts at `t0`: on or off for a
    // whole step, so that within each the motion is smooth and RK4 keeps its order.
    let acting = |t0: f64| push.filter(|p| t0 > p.from - 1e-9 && t0 < p.until - 1e-9);
    // The external wrench about the origin of {S} and its joint torques J^T F.
    let external = |push: Option<Push>, q: &[f64; 6]| -> (Wrench, [f64; 6]) {
        let Some(p) = push else {
            return (Wrench::ZERO, [0.0; 6]);
        };
        let at = point_in_sensor_frame(&robot, q, p.link, &p.point);
        let axes = model.joint_axes(q);
        let tau = std::array::from_fn(|i| match i < p.link {
            true => axes[i].lever(&at).dot(&p.force),
            false => 0.0,
        });
        (Wrench::new(p.force, at.cross(&p.force)), tau)
    };
    // d/dt of (q, qd, the sensor's integral, the external wrench's integral).
    let rates = |push: Option<Push>, q: &[f64; 6], qd: &[f64; 6], tau: &[f64; 6]| {
        let (w, tau_ext) = external(push, q);
        let total: [f64; 6] = std::array::from_fn(|i| tau[i] + tau_ext[i]);
        let qdd = model.forward_dynamics_with_payload(q, qd, &total, payload);
        // What the robot exerts on the sensor: what its motion needs of the base, and the push
        // passed on.
        let sensor = model.base_wrench_with_payload(q, qd, &qdd, payload) + w;
        (*qd, qdd, sensor, w)
    };
    let (mut q, mut qd) = (reference(0.0).0, reference(0.0).1);
    let mut samples = Vec::new();
    let (mut sensor_sum, mut external_sum) = (Wrench::ZERO, Wrench::ZERO);
    let mut held = None;
    let steps = (seconds / DT).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * DT;
        let (qr, qdr, qddr) = reference(t);
        let m = model.mass_matrix_with_payload(&q, payload);
        let bias = model.bias_torques_with_payload(&q, &qd, payload);
        let a: [f64; 6] =
            std::array::from_fn(|i| qddr[i] + kp * (qr[i] - q[i]) + kd * (qdr[i] - qd[i]));
        let tau: [f64; 6] =
            std::array::from_fn(|i| bias[i] + (0..6).map(|j| m[i][j] * a[j]).sum::<f64>());
        let h = DT / SUBSTEPS as f64;
        let instant = rates(acting(t), &q, &qd, &tau).2;
        samples.push(Sampled {
            t,
            q,
            qd,
            sensor_mean: sensor_sum / DT,
            sensor_instant: instant,
            sensor_before_switch: held.map_or(instant, |old| rates(acting(t - h), &q, &qd, &old).2),
            external_mean: external_sum / DT,
        });
        held = Some(tau);
        (sensor_sum, external_sum) = (Wrench::ZERO, Wrench::ZERO);
        for s in 0..SUBSTEPS {
            let t0 = t + s as f64 * h;
            let add = |x: &[f64; 6], d: &[f64; 6], f: f64| -> [f64; 6] {
                std::array::from_fn(|i| x[i] + f * d[i])
            };
            let on = acting(t0);
            let k1 = rates(on, &q, &qd, &tau);
            let k2 = rates(
                on,
                &add(&q, &k1.0, h / 2.0),
                &add(&qd, &k1.1, h / 2.0),
                &tau,
            );
            let k3 = rates(
                on,
                &add(&q, &k2.0, h / 2.0),
                &add(&qd, &k2.1, h / 2.0),
                &tau,
            );
            let k4 = rates(on, &add(&q, &k3.0, h), &add(&qd, &k3.1, h), &tau);
            let mean6 = |a: &[f64; 6], b: &[f64; 6], c: &[f64; 6], d: &[f64; 6]| -> [f64; 6] {
                std::array::from_fn(|i| (a[i] + 2.0 * b[i] + 2.0 * c[i] + d[i]) / 6.0)
            };
            q = add(&q, &mean6(&k1.0, &k2.0, &k3.0, &k4.0), h);
            qd = add(&qd, &mean6(&k1.1, &k2.1, &k3.1, &k4.1), h);
            sensor_sum += (k1.2 + k2.2 * 2.0 + k3.2 * 2.0 + k4.2) * (h / 6.0);
            external_sum += (k1.3 + k2.3 * 2.0 + k3.3 * 2.0 + k4.3) * (h / 6.0);
        }
    }
    samples
}

/// What the trapezoidal rule on the gravity wrench may leave per step, on average over it:
/// dt^2/12 times the largest second time derivative of the gravity wrench along the motion
/// (by second differences of the samples), per axis.
pub fn trapezoid_bound(samples: &[Sampled], payload: &Payload) -> [f64; 6] {
    let model = RuntimeRobot::<6>::new(kuka()).unwrap();
    let g: Vec<[f64; 6]> = (samples.iter())
        .map(|s| model.gravity_wrench_with_payload(&s.q, payload).to_array())
        .collect();
    let mut bound = [0.0f64; 6];
    for w in g.windows(3) {
        for k in 0..6 {
            let second = (w[2][k] - 2.0 * w[1][k] + w[0][k]) / (DT * DT);
            bound[k] = bound[k].max(DT * DT / 12.0 * second.abs());
        }
    }
    bound
}

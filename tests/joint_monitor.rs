//! The joint monitor (generalised-momentum observer) and friction identification on motions
//! integrated by hand (a turntable: M = I_zz + m r^2, no gravity or velocity terms) and on the
//! KUKA driven by its own forward dynamics with an external joint torque. The MuJoCo contacts
//! are in the case study (`collision_fused` in summary.json).

use dh_dynamics::collision::Input;
use dh_dynamics::{
    identify_friction, DriveSample, ImpulseHistory, JointFriction, JointMonitor,
    JointMonitorConfig, MonitorError, Payload, RobotDynamics, RuntimeRobot,
};

const TURNTABLE: &str = "name: turntable\nconvention: modified\nunits: {length: m, angle: rad, inertia: kg*m^2}\njoints:\n  - type: revolute\n    alpha: 0\n    a: 0\n    d: 0\n    theta: 0\n    link:\n      mass: 2.0\n      com: [0.5, 0, 0]\n      inertia: {xx: 0.1, yy: 0.2, zz: 0.3}\n";
const INERTIA: f64 = 0.3 + 2.0 * 0.25;

fn turntable() -> RuntimeRobot<1> {
    RuntimeRobot::new(TURNTABLE.parse::<dh_dynamics::Robot>().unwrap()).unwrap()
}

/// (t, q, qd, tau) at 1 kHz of the turntable under the drive torque `drive(t)`, friction and
/// the external torque `external(t)`: I qdd = tau + ext - fv qd - fc tanh(qd / 0.01), by RK4
/// at 0.1 ms with each torque held over its 1 ms sample step.
fn simulate_turntable(
    inertia: f64,
    seconds: f64,
    friction: (f64, f64),
    drive: impl Fn(f64) -> f64,
    external: impl Fn(f64) -> f64,
) -> Vec<(f64, f64, f64, f64)> {
    let (fv, fc) = friction;
    let (mut q, mut qd) = (0.0f64, 0.0f64);
    let mut rows = Vec::new();
    let steps = (seconds * 1000.0).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * 1e-3;
        let (tau, ext) = (drive(t), external(t));
        rows.push((t, q, qd, tau));
        let accel = |v: f64| (tau + ext - fv * v - fc * (v / 0.01).tanh()) / inertia;
        for _ in 0..10 {
            let h = 1e-4;
            let (k1q, k1v) = (qd, accel(qd));
            let (k2q, k2v) = (qd + 0.5 * h * k1v, accel(qd + 0.5 * h * k1v));
            let (k3q, k3v) = (qd + 0.5 * h * k2v, accel(qd + 0.5 * h * k2v));
            let (k4q, k4v) = (qd + h * k3v, accel(qd + h * k3v));
            q += h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
            qd += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
    }
    rows
}

fn drive(t: f64) -> f64 {
    // Back and forth at several speeds, through rest.
    2.0 * (3.0 * t).sin() + 0.8 * (7.3 * t).cos()
}

#[test]
fn the_residual_follows_an_external_torque_with_the_observer_time_constant() {
    let friction = (0.5, 0.2);
    let onset = 1.0;
    let rows = simulate_turntable(INERTIA, 1.2, friction, drive, |t| {
        if t >= onset {
            0.4
        } else {
            0.0
        }
    });
    let config = JointMonitorConfig {
        gain: 50.0,
        threshold: [0.2],
        torque_fraction: 0.0,
        debounce_samples: 1,
        ..JointMonitorConfig::default()
    };
    let model = JointFriction::new([friction.0], [friction.1], 0.01).unwrap();
    let mut monitor = JointMonitor::new(turntable(), config, model).unwrap();
    let mut raised = None;
    let mut history = ImpulseHistory::<1, 256>::new();
    for &(t, q, qd, tau) in &rows {
        let status = monitor.update(t, &[q], &[qd], &[tau]).unwrap();
        history.push(t, &status);
        if (t - (onset - 0.01)).abs() < 1e-9 {
            // Over 0.2 s before the contact: nothing but the trapezoidal rule's error.
            let before = history.between(onset - 0.21, onset - 0.01).unwrap();
            assert!(before[0].abs() < 1e-4, "{before:?}");
        }
        if t < onset {
            // Exact model: nothing unexplained but the trapezoidal rule's error where the
            // Coulomb part reverses steeply (over 0.01 rad/s): 0.5 % of the contact's torque.
            assert!(
                status.residual[0].abs() < 2e-3,
                "{t}: {:?}",
                status.residual
            );
        }
        if let Some(e) = status.event {
            raised.get_or_insert(e);
        }
        if (t - (onset + 0.1)).abs() < 1e-9 {
            // r' = K (ext - r): 0.4 (1 - exp(-5)) after 0.1 s, within the discretisation.
            let expected = 0.4 * (1.0 - (-5.0f64).exp());
            assert!((status.residual[0] - expected).abs() < 0.01 * expected);
        }
    }
    // Half the torque is reached after ln 2 / K = 13.9 ms (the torque enters the step after
    // the sample at the onset).
    let e = raised.expect("the contact is raised");
    assert!((e.time - onset - 0.0149).abs() <= 0.0021, "{}", e.time);
    // The running impulse is the torque's, unfiltered: 0.4 N*m over the 151 steps that end
    // from 1.05 s to 1.2 s.
    let impulse = history.between(onset + 0.05, 1.2).unwrap();
    assert!((impulse[0] - 0.4 * 0.151).abs() < 1e-4, "{impulse:?}");
    assert_eq!((e.joint, monitor.isolated_link()), (0, Some(0)));
}

#[test]
fn friction_is_recovered_from_contact_free_motion() {
    let truth = (0.5, 0.2);
    let rows = simulate_turntable(INERTIA, 20.0, truth, drive, |_| 0.0);
    let samples = rows.iter().map(|(t, q, qd, tau)| DriveSample {
        t: *t,
        q: std::slice::from_ref(q).try_into().unwrap(),
        qd: std::slice::from_ref(qd).try_into().unwrap(),
        tau: std::slice::from_ref(tau).try_into().unwrap(),
    });
    let f = identify_friction(&turntable(), &Payload::NONE, samples, 0.01, 50, 0.002).unwrap();
    assert!((f.viscous[0] - truth.0).abs() < 1e-3 * truth.0, "{f:?}");
    assert!((f.coulomb[0] - truth.1).abs() < 1e-3 * truth.1, "{f:?}");
}

/// A payload's inertia enters the momentum: 1.5 kg at 0.4 m on the turntable adds 0.24 kg*m^2,
/// which the monitor explains once told of it and takes for a contact otherwise.
#[test]
fn the_payload_enters_the_momentum() {
    let payload = Payload::new(1.5, [0.4, 0.0, 0.0], [0.0; 6]).unwrap();
    let rows = simulate_turntable(INERTIA + 1.5 * 0.16, 2.0, (0.0, 0.0), drive, |_| 0.0);
    let largest = |with_payload: bool| {
        let mut m = JointMonitor::new(
            turntable(),
            JointMonitorConfig::default(),
            JointFriction::NONE,
        )
        .unwrap();
        if with_payload {
            m.set_payload(payload);
        }
        rows.iter()
            .map(|&(t, q, qd, tau)| m.update(t, &[q], &[qd], &[tau]).unwrap().residual[0].abs())
            .fold(0.0, f64::max)
    };
    assert!(largest(true) < 1e-6, "{}", largest(true));
    // Unexplained: the payload's share of the drive torque, 0.24 / 1.04 of it at most.
    assert!(largest(false) > 0.3, "{}", largest(false));
}

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");

/// The KUKA under its own forward dynamics (RK4 at 1 ms, torques held over each step): a
/// contact on link 3 gives joint torques on joints 1 to 3 only, and the monitor names link 3.
#[test]
fn a_contact_on_link_3_is_isolated_to_link_3() {
    let robot = KukaKr1000Titan;
    let dt = 1e-3;
    let (mut q, mut qd) = ([0.1, -0.4, 0.6, 0.2, 0.5, 0.0], [0.0; 6]);
    let external = [350.0, -420.0, 260.0, 0.0, 0.0, 0.0];
    let mut monitor = JointMonitor::new(
        robot,
        JointMonitorConfig {
            threshold: [100.0; 6],
            torque_fraction: 0.0,
            ..JointMonitorConfig::default()
        },
        JointFriction::NONE,
    )
    .unwrap();
    let mut raised = None;
    for k in 0..400 {
        let t = k as f64 * dt;
        // Gravity compensation plus a slow swing of joint 1.
        let mut tau = robot.gravity_torques(&q);
        tau[0] += 2000.0 * (2.0 * t).sin();
        let status = monitor.update(t, &q, &qd, &tau).unwrap();
        if t < 0.2 {
            assert!(status.residual.iter().all(|r| r.abs() < 1.0), "{t}");
        }
        raised = raised.or(status.event);
        let ext = if t >= 0.2 { external } else { [0.0; 6] };
        let f = |q: &[f64; 6], qd: &[f64; 6]| {
            robot.forward_dynamics(q, qd, &std::array::from_fn(|i| tau[i] + ext[i]))
        };
        // RK4 with the torque held.
        let add = |a: &[f64; 6], b: &[f64; 6], s: f64| -> [f64; 6] {
            std::array::from_fn(|i| a[i] + s * b[i])
        };
        let k1 = (qd, f(&q, &qd));
        let k2 = (
            add(&qd, &k1.1, dt / 2.0),
            f(&add(&q, &k1.0, dt / 2.0), &add(&qd, &k1.1, dt / 2.0)),
        );
        let k3 = (
            add(&qd, &k2.1, dt / 2.0),
            f(&add(&q, &k2.0, dt / 2.0), &add(&qd, &k2.1, dt / 2.0)),
        );
        let k4 = (
            add(&qd, &k3.1, dt),
            f(&add(&q, &k3.0, dt), &add(&qd, &k3.1, dt)),
        );
        for i in 0..6 {
            q[i] += dt / 6.0 * (k1.0[i] + 2.0 * k2.0[i] + 2.0 * k3.0[i] + k4.0[i]);
            qd[i] += dt / 6.0 * (k1.1[i] + 2.0 * k2.1[i] + 2.0 * k3.1[i] + k4.1[i]);
        }
    }
    let e = raised.expect("raised");
    assert!(e.time > 0.2 && e.time < 0.215, "{}", e.time);
    assert_eq!(monitor.isolated_link(), Some(2));
    // After 0.2 s (ten time constants) the residual is the external torque.
    let r = monitor.residual();
    for i in 0..6 {
        assert!((r[i] - external[i]).abs() < 0.01 * 420.0, "{r:?}");
    }
}

#[test]
fn bad_samples_are_refused_and_change_nothing() {
    let mut monitor = JointMonitor::new(
        turntable(),
        JointMonitorConfig::default(),
        JointFriction::NONE,
    )
    .unwrap();
    monitor.update(0.0, &[0.0], &[1.0], &[0.5]).unwrap();
    let before = monitor.clone();
    assert_eq!(
        monitor.update(0.001, &[0.0], &[1.0], &[f64::NAN]),
        Err(MonitorError::NonFinite(Input::Torque))
    );
    assert_eq!(
        monitor.update(0.0, &[0.0], &[1.0], &[0.5]),
        Err(MonitorError::NotNewer {
            last: 0.0,
            now: 0.0
        })
    );
    assert!(matches!(
        monitor.update(0.001, &[0.0], &[1e9], &[0.5]),
        Err(MonitorError::Implausible {
            input: Input::Velocity,
            ..
        })
    ));
    assert_eq!(format!("{:?}", monitor), format!("{:?}", before));
    assert!(matches!(
        monitor.update(1.0, &[0.0], &[1.0], &[0.5]),
        Err(MonitorError::Gap { .. })
    ));
    assert!(JointMonitor::new(
        turntable(),
        JointMonitorConfig {
            gain: 0.0,
            ..JointMonitorConfig::default()
        },
        JointFriction::NONE
    )
    .is_err());
}

/// Both monitors on one contact, the KUKA held still by its drives: a 20 ms, 100 N half-sine
/// push down on top of link 4. The base reads the contact's wrench, the drives the torque that holds the
/// robot against it (`tau = g - J^T F`). The joints' impulse over the samples the base
/// impulse integrated, its lead-in included, is `J^T` of the base impulse's force, and the
/// fit of both finds the point.
#[test]
fn the_joints_impulse_over_the_base_impulses_samples_is_its_jacobian_transpose() {
    use dh_dynamics::{fit_contact_with_joints, CollisionMonitor, JointImpulse, MonitorConfig};
    let robot = KukaKr1000Titan;
    let q = [0.1, -0.4, 0.6, 0.2, 0.5, 0.0];
    let still = [0.0; 6];
    let capsule = KukaKr1000Titan::capsules(&q)[3].unwrap();
    // On top of the forearm's capsule, 70 % along it, pushed straight down.
    let inward = -nalgebra::Vector3::z();
    let point = capsule.to * 0.7 + capsule.from * 0.3 - inward * capsule.radius;
    let axes = KukaKr1000Titan::joint_axes(&q);
    let mut base = CollisionMonitor::new(robot, MonitorConfig::default()).unwrap();
    base.tare([(&robot.gravity_wrench(&q), &q)]).unwrap();
    let mut joint =
        JointMonitor::new(robot, JointMonitorConfig::default(), JointFriction::NONE).unwrap();
    let mut history = ImpulseHistory::<6, 512>::new();
    let onset = 0.1;
    let push = |t: f64| {
        let s = (t - onset) / 0.02;
        inward
            * if (0.0..1.0).contains(&s) {
                100.0 * (std::f64::consts::PI * s).sin()
            } else {
                0.0
            }
    };
    let gravity = robot.gravity_torques(&q);
    for k in 0..500 {
        let t = k as f64 * 1e-3;
        let force = push(t);
        let raw = robot.gravity_wrench(&q) + dh_dynamics::Wrench::new(force, point.cross(&force));
        base.update(t, &raw, &q, &still, &still).unwrap();
        let tau: [f64; 6] = std::array::from_fn(|i| gravity[i] - axes[i].lever(&point).dot(&force));
        let status = joint.update(t, &q, &still, &tau).unwrap();
        history.push(t, &status);
    }
    let contact = base.contact_impulse().expect("the push is raised");
    assert!(contact.cleared && contact.integrated_from < contact.start);
    // 100 N * 20 ms * 2 / pi.
    let expected = inward * (100.0 * 0.02 * 2.0 / std::f64::consts::PI);
    assert!((contact.impulse.force - expected).norm() < 0.02 * expected.norm());
    let impulse = history
        .between(contact.integrated_from, contact.end)
        .expect("the history reaches back");
    // To 1e-3 of the largest (the lead-in alone is 1 %; the filter's lag at the end, less).
    let from_base = axes.map(|a| a.lever(&point).dot(&contact.impulse.force));
    let scale = from_base.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (i, from_base) in from_base.into_iter().enumerate() {
        assert!(
            (impulse[i] - from_base).abs() < 1e-3 * scale,
            "joint {}: {} against {from_base}",
            i + 1,
            impulse[i]
        );
    }
    let joints = JointImpulse {
        axes,
        impulse,
        weight: [1.0; 6],
    };
    let capsules = KukaKr1000Titan::capsules(&q);
    let fit = fit_contact_with_joints(&contact.impulse, &joints, &capsules, &[true; 6], 0.0)
        .expect("a fit");
    assert_eq!(fit.link, 3);
    assert!(
        (fit.point - point).norm() < 0.01,
        "{:?} against {point:?}",
        fit.point
    );
}

/// A stale or a future-stamped sample in the middle of a contact is refused and changes
/// nothing: the contact and the running impulse go on, and the contact is not raised again.
#[test]
fn a_lone_stale_or_future_sample_changes_nothing() {
    let mut monitor = JointMonitor::new(
        turntable(),
        JointMonitorConfig::default(),
        JointFriction::NONE,
    )
    .unwrap();
    // At rest with 50 N*m the dynamics do not explain: a contact.
    let mut raised = 0;
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        let status = monitor.update(t, &[0.0], &[0.0], &[50.0]).unwrap();
        raised += usize::from(status.event.is_some());
        if k == 150 {
            assert!(monitor.in_contact());
            let before = format!("{:?}", status);
            for outlier in [t - 0.020, t + 1.0] {
                assert!(matches!(
                    monitor.update(outlier, &[0.0], &[0.0], &[50.0]),
                    Err(MonitorError::Gap { .. })
                ));
                assert!(monitor.in_contact());
            }
            // The next sample in line goes on from where the contact was.
            let next = monitor.update(t + 1e-3, &[0.0], &[0.0], &[50.0]).unwrap();
            assert!(
                next.in_contact && next.event.is_none(),
                "{before} -> {next:?}"
            );
            assert!(
                next.impulse[0].abs() > status.impulse[0].abs(),
                "the impulse goes on"
            );
            raised += usize::from(next.event.is_some());
            break;
        }
    }
    assert_eq!(raised, 1, "the contact was raised once");
}

/// The turntable's robot file with a drive (format 1.2): the monitor takes the armature into the
/// momentum and the friction (offset included) from the file, with no friction of its own, and
/// follows an external torque as with a separately identified friction.
#[test]
fn the_file_drive_model_explains_the_drives_torque() {
    const ARMATURE: f64 = 0.05;
    const OFFSET: f64 = 0.03;
    let text = format!(
        "{TURNTABLE}    drive: {{armature: {ARMATURE}, friction: {{viscous: 0.5, coulomb: 0.2, offset: {OFFSET}, smoothing: 0.01}}}}\n"
    );
    let robot = RuntimeRobot::<1>::new(text.parse::<dh_dynamics::Robot>().unwrap()).unwrap();
    let onset = 1.0;
    // The simulation's drive torque less the offset is what turns the table.
    let rows = simulate_turntable(
        INERTIA + ARMATURE,
        1.2,
        (0.5, 0.2),
        |t| drive(t) - OFFSET,
        |t| if t >= onset { 0.4 } else { 0.0 },
    );
    let config = JointMonitorConfig {
        gain: 50.0,
        threshold: [0.2],
        torque_fraction: 0.0,
        debounce_samples: 1,
        ..JointMonitorConfig::default()
    };
    let mut monitor = JointMonitor::with_drives(robot.clone(), config).unwrap();
    assert!((monitor.armature().unwrap()[0] - ARMATURE).abs() < 1e-12);
    // Without the drive model, the same log leaves the friction and armature unexplained.
    let mut blind = JointMonitor::new(robot, config, JointFriction::NONE).unwrap();
    let (mut worst, mut worst_blind) = (0.0f64, 0.0f64);
    for &(t, q, qd, tau) in &rows {
        let logged = [tau + OFFSET];
        let status = monitor.update(t, &[q], &[qd], &logged).unwrap();
        let unexplained = blind.update(t, &[q], &[qd], &logged).unwrap();
        if t < onset {
            worst = worst.max(status.residual[0].abs());
            worst_blind = worst_blind.max(unexplained.residual[0].abs());
        }
        if (t - (onset + 0.1)).abs() < 1e-9 {
            let expected = 0.4 * (1.0 - (-5.0f64).exp());
            assert!((status.residual[0] - expected).abs() < 0.01 * expected);
        }
    }
    assert!(worst < 2e-3, "{worst}");
    assert!(worst_blind > 0.2, "{worst_blind}");
}

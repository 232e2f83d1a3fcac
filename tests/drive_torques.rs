//! The drive model (format 1.2) in generated code: `drive_torques` is `joint_torques` plus each
//! joint's armature * qdd + viscous * qd + coulomb * tanh(qd / smoothing) + offset, the law
//! written out here from the numbers of `tests/drives/franka_panda_with_drives.yaml`, with and
//! without a payload, in the runtime model, the f32 and batch variants, and zero for a file
//! without drives; and against Pinocchio (`validation/make_drive_fixtures.py`: its `rnea` with
//! `model.armature`, plus the law, and its `aba` with the armature).

mod support;

use dh_dynamics::{Lanes, Payload, RobotDynamics, RuntimeRobot};

dh_dynamics::dh_robot!("tests/drives/franka_panda_with_drives.yaml", f32, batch);
dh_dynamics::dh_robot!("robots/franka_panda.yaml");

/// The file's drives, per joint: armature, viscous, coulomb, offset; smoothing 0.05 rad/s.
const DRIVES: [[f64; 4]; 7] = [
    [0.30, 0.0665, 0.54615, -0.0391],
    [0.30, 0.1987, 0.87224, 0.0229],
    [0.25, 0.0399, 0.64068, -0.0134],
    [0.25, 0.2257, 1.2794, 0.0432],
    [0.12, 0.1023, 0.83904, -0.0257],
    [0.10, 0.0132, 0.30301, 0.0185],
    [0.08, 0.0638, 0.56489, -0.0071],
];

fn by_hand(qd: &[f64; 7], qdd: &[f64; 7]) -> [f64; 7] {
    core::array::from_fn(|i| {
        let [armature, viscous, coulomb, offset] = DRIVES[i];
        armature * qdd[i] + viscous * qd[i] + coulomb * (qd[i] / 0.05).tanh() + offset
    })
}

/// Deterministic states, speeds from well inside the Coulomb turn (|qd| < smoothing) to 3 rad/s.
fn states() -> Vec<[[f64; 7]; 3]> {
    (0..60)
        .map(|k| {
            let t = k as f64 * 0.37;
            let scale = if k % 3 == 0 { 0.02 } else { 3.0 };
            [
                core::array::from_fn(|j| (t * (1.0 + 0.3 * j as f64)).sin() * 2.5),
                core::array::from_fn(|j| (t * (0.7 + 0.2 * j as f64)).cos() * scale),
                core::array::from_fn(|j| (t * (1.3 + 0.1 * j as f64)).sin() * 6.0),
            ]
        })
        .collect()
}

fn close(a: &[f64; 7], b: &[f64; 7], what: &str) {
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for j in 0..7 {
        assert!(
            (a[j] - b[j]).abs() <= 1e-12 * scale,
            "{what}, joint {j}: {} vs {}",
            a[j],
            b[j]
        );
    }
}

/// The same file as a runtime model.
fn runtime() -> RuntimeRobot<7> {
    let file = dh_dynamics::Robot::from_path("tests/drives/franka_panda_with_drives.yaml").unwrap();
    RuntimeRobot::new(file).unwrap()
}

/// 1.5 kg on the flange, off its axis, with its own inertia.
fn payload() -> Payload {
    Payload::new(1.5, [0.0, 0.02, 0.08], [0.004, 0.004, 0.002, 0.0, 0.0, 0.0]).unwrap()
}

#[test]
fn drive_torques_are_the_links_torques_plus_the_drives_law() {
    let robot = FrankaPandaWithDrives;
    let (runtime, payload) = (runtime(), payload());
    for [q, qd, qdd] in states() {
        let links = robot.joint_torques(&q, &qd, &qdd);
        let drives = by_hand(&qd, &qdd);
        let expected: [f64; 7] = core::array::from_fn(|j| links[j] + drives[j]);
        close(&robot.drive_torques(&q, &qd, &qdd), &expected, "generated");
        close(&runtime.drive_torques(&q, &qd, &qdd), &expected, "runtime");
        let carrying = robot.joint_torques_with_payload(&q, &qd, &qdd, &payload);
        let expected: [f64; 7] = core::array::from_fn(|j| carrying[j] + drives[j]);
        close(
            &robot.drive_torques_with_payload(&q, &qd, &qdd, &payload),
            &expected,
            "with payload",
        );
        // The same links without drives: the two files differ only there.
        close(&links, &FrankaPanda.joint_torques(&q, &qd, &qdd), "links");
        close(
            &FrankaPanda.drive_torques(&q, &qd, &qdd),
            &FrankaPanda.joint_torques(&q, &qd, &qdd),
            "a file without drives",
        );
    }
}

#[test]
fn the_f32_and_batch_variants_agree() {
    let robot = FrankaPandaWithDrives;
    let states = states();
    for four in states.chunks_exact(4) {
        let lanes = |part: usize| -> [Lanes<4>; 7] {
            core::array::from_fn(|j| Lanes(core::array::from_fn(|k| four[k][part][j])))
        };
        let batch = FrankaPandaWithDrives::drive_torques_batch(&lanes(0), &lanes(1), &lanes(2));
        for (k, [q, qd, qdd]) in four.iter().enumerate() {
            let single = robot.drive_torques(q, qd, qdd);
            close(&batch.map(|l| l.0[k]), &single, "batch");
        }
    }
    for [q, qd, qdd] in &states {
        let single = robot.drive_torques(q, qd, qdd);
        let f32s = FrankaPandaWithDrives::drive_torques_f32(
            &q.map(|v| v as f32),
            &qd.map(|v| v as f32),
            &qdd.map(|v| v as f32),
        );
        let scale = single.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for j in 0..7 {
            assert!(
                (f64::from(f32s[j]) - single[j]).abs() <= 2e-4 * scale,
                "f32, joint {j}"
            );
        }
    }
}

/// Forward dynamics from drive torques inverts `drive_torques` (armature on M's diagonal,
/// friction moved to the right side), generated, in the runtime model and as the trait's
/// default (from `drive_torques` alone), with and without a payload.
#[test]
fn drive_forward_dynamics_inverts_drive_torques() {
    let robot = FrankaPandaWithDrives;
    let (runtime, payload) = (runtime(), payload());
    for [q, qd, qdd] in states() {
        let tau = robot.drive_torques(&q, &qd, &qdd);
        close(
            &robot.drive_forward_dynamics(&q, &qd, &tau),
            &qdd,
            "generated",
        );
        close(
            &runtime.drive_forward_dynamics(&q, &qd, &tau),
            &qdd,
            "runtime",
        );
        close(
            &dh_core::api::defaults::drive_forward_dynamics(&robot, None, &q, &qd, &tau),
            &qdd,
            "the trait's default",
        );
        let tau = robot.drive_torques_with_payload(&q, &qd, &qdd, &payload);
        close(
            &robot.drive_forward_dynamics_with_payload(&q, &qd, &tau, &payload),
            &qdd,
            "with payload",
        );
        // The links' own forward dynamics does not invert the drives' torques.
        let links = robot.forward_dynamics(&q, &qd, &robot.drive_torques(&q, &qd, &qdd));
        assert!(links.iter().zip(&qdd).any(|(a, b)| (a - b).abs() > 1e-3));
    }
}

/// Pinocchio's drive torques (its `rnea` with `model.armature`, plus the friction law written in
/// Python from the file) and its forward dynamics with the armature; and MuJoCo's, with its
/// joints' `armature` and `damping` (the viscous term) and the rest of the law added.
#[test]
fn drive_torques_and_their_inverse_agree_with_pinocchio_and_mujoco() {
    let fixture = support::Fixture::load("drives/franka_panda_with_drives");
    let robot = FrankaPandaWithDrives;
    let joints = |prefix: &'static str| (1..=7).map(move |i| format!("{prefix}{i}"));
    let array = |v: Vec<f64>| -> [f64; 7] { v.try_into().unwrap() };
    assert!(fixture.rows.len() >= 100);
    // Torques, accelerations: Pinocchio's, then MuJoCo's.
    let mut worst = [0.0f64; 4];
    for row in &fixture.rows {
        let [q, qd, qdd, tau, aba, mj_tau, mj_aba] =
            ["q", "qd", "qdd", "tau", "aba", "mj_tau", "mj_aba"]
                .map(|p| array(fixture.columns(row, joints(p))));
        let scale = tau.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let qdd_scale = qdd.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let ours = robot.drive_torques(&q, &qd, &qdd);
        let back = robot.drive_forward_dynamics(&q, &qd, &tau);
        for j in 0..7 {
            worst[0] = worst[0].max((ours[j] - tau[j]).abs() / scale);
            worst[1] = worst[1].max((back[j] - aba[j]).abs() / qdd_scale);
            worst[2] = worst[2].max((ours[j] - mj_tau[j]).abs() / scale);
            worst[3] = worst[3].max((back[j] - mj_aba[j]).abs() / qdd_scale);
        }
    }
    println!(
        "drive torques and accelerations against Pinocchio: {:.1e} {:.1e}; MuJoCo: {:.1e} {:.1e}",
        worst[0], worst[1], worst[2], worst[3]
    );
    assert!(worst.iter().all(|w| *w <= 1e-9), "{worst:?}");
}

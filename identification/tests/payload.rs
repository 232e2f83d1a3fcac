//! A payload from the joint torques: the Panda and the KUKA carrying a known payload, their
//! drive torques simulated by the runtime model (`RuntimeRobot::drive_torques_with_payload`,
//! the recursion with the payload, independent of the regressor the fit uses) with noise; the
//! file's links and drives are the robot's, so what they leave is the payload. And a planar arm,
//! whose joints cannot see what acts out of its plane: reported as not identifiable.

use dh_core::{Payload, RobotDynamics};
use dh_identification::{
    identify_payload, PayloadIdentified, PayloadOptions, PayloadSample, PayloadSource,
    PAYLOAD_NAMES,
};
use dh_model::{parse_robot, Drive, Friction, Robot, RuntimeRobot};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use support::{excitation, robot};

mod support;

/// Drives on every joint, known to the file (a Panda's size times `scale`).
fn with_drives(mut robot: Robot, scale: f64) -> Robot {
    for (i, joint) in robot.joints.iter_mut().enumerate() {
        joint.drive = Drive {
            armature: scale * (0.1 + 0.02 * i as f64),
            friction: Friction {
                viscous: scale * 0.1,
                coulomb: scale * (0.5 + 0.1 * i as f64),
                offset: scale * 0.02,
                smoothing: 0.05,
            },
        };
    }
    robot
}

/// The drive torques of `robot` carrying `payload` along `states`, with `noise` N*m.
fn torques<const N: usize>(
    robot: &Robot,
    payload: &Payload,
    states: &[[Vec<f64>; 3]],
    noise: f64,
) -> Vec<Vec<f64>> {
    let runtime = RuntimeRobot::<N>::new(robot.clone()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let normal = Normal::new(0.0, noise).unwrap();
    states
        .iter()
        .map(|[q, qd, qdd]| {
            let array = |v: &Vec<f64>| -> [f64; N] { core::array::from_fn(|i| v[i]) };
            runtime
                .drive_torques_with_payload(&array(q), &array(qd), &array(qdd), payload)
                .iter()
                .map(|t| t + normal.sample(&mut rng))
                .collect()
        })
        .collect()
}

fn from_torques(robot: &Robot, states: &[[Vec<f64>; 3]], tau: &[Vec<f64>]) -> PayloadIdentified {
    let samples = states.iter().zip(tau).map(|(s, tau)| PayloadSample {
        q: &s[0],
        qd: &s[1],
        qdd: &s[2],
        wrench: None,
        tau: Some(tau),
    });
    let options = PayloadOptions {
        source: PayloadSource::Torques,
        max_mass: 1000.0,
        max_offset: 0.5,
    };
    identify_payload(robot, samples, &options).unwrap()
}

/// Every parameter identified within four standard deviations of the truth; the mass within
/// `mass_tolerance` kg and the centre of mass within `com_tolerance` m.
fn check(found: &PayloadIdentified, truth: &Payload, mass_tolerance: f64, com_tolerance: f64) {
    let p = found.payload.parameters();
    let t = truth.parameters();
    let report = format!(
        "found {p:.5?}\n truth {t:.5?}\n deviation {:?}\n com {:.5?} +- {:?}\n noise {:?}",
        found.standard_deviation,
        found.payload.com(),
        found.com_standard_deviation,
        found
            .channels
            .iter()
            .map(|c| format!("{} {:.4}", c.name, c.noise))
            .collect::<Vec<_>>()
    );
    println!("{report}");
    assert!(found.unseen.is_empty(), "{report}");
    for k in 0..10 {
        let sd =
            found.standard_deviation[k].unwrap_or_else(|| panic!("{}: {report}", PAYLOAD_NAMES[k]));
        assert!(
            (p[k] - t[k]).abs() <= 4.0 * sd,
            "{}: {report}",
            PAYLOAD_NAMES[k]
        );
    }
    assert!(
        (found.payload.mass() - truth.mass()).abs() <= mass_tolerance,
        "{report}"
    );
    let (c, ct) = (found.payload.com(), truth.com());
    for k in 0..3 {
        assert!((c[k] - ct[k]).abs() <= com_tolerance, "{report}");
        let sd = found.com_standard_deviation[k].unwrap();
        assert!((c[k] - ct[k]).abs() <= 4.0 * sd + 1e-9, "{report}");
    }
    // What the model leaves with the payload is the noise.
    for channel in &found.channels {
        assert!(channel.rms_after <= 1.05 * channel.noise, "{report}");
        assert!(channel.rms_before > channel.rms_after, "{report}");
    }
}

#[test]
fn a_panda_payload_from_the_joint_torques() {
    let rate = if cfg!(debug_assertions) {
        250.0
    } else {
        1000.0
    };
    let file = with_drives(robot("franka_panda.yaml"), 1.0);
    let motion = excitation(&file, 5);
    let states: Vec<[Vec<f64>; 3]> = (0..(10.0 * rate) as usize)
        .map(|k| motion.state(k as f64 / rate))
        .collect();
    let payload = Payload::new(
        2.5,
        [0.02, -0.03, 0.09],
        [0.012, 0.01, 0.008, 0.001, -0.0005, 0.0008],
    )
    .unwrap();
    let tau = torques::<7>(&file, &payload, &states, 0.05);
    let found = from_torques(&file, &states, &tau);
    check(&found, &payload, 0.01, 0.002);
}

#[test]
fn a_kuka_payload_from_the_joint_torques() {
    let rate = if cfg!(debug_assertions) { 100.0 } else { 500.0 };
    let file = with_drives(robot("kuka_kr1000.yaml"), 100.0);
    let motion = excitation(&file, 5);
    let states: Vec<[Vec<f64>; 3]> = (0..(20.0 * rate) as usize)
        .map(|k| motion.state(k as f64 / rate))
        .collect();
    let payload = Payload::new(400.0, [0.0, 0.05, 0.2], [20.0, 20.0, 10.0, 0.0, 0.0, 0.0]).unwrap();
    let tau = torques::<6>(&file, &payload, &states, 2.0);
    let found = from_torques(&file, &states, &tau);
    check(&found, &payload, 0.5, 0.002);
}

/// Three parallel horizontal axes, gravity in the plane they turn in: the joints feel only
/// forces in that plane and moments about the axes. So the payload's mass, its first moments
/// in the plane and its inertia about the axis show; its first moment along the axis and every
/// other inertia component never do, whatever the motion.
#[test]
fn a_planar_arm_cannot_see_what_acts_out_of_its_plane() {
    let text = "name: planar\nconvention: modified\ngravity: [0, -9.81, 0]\njoints:\n  \
        - {type: revolute, alpha: 0, a: 0, d: 0, theta: 0, link: {mass: 4, com: [0.2, 0, 0], inertia: {xx: 0.01, yy: 0.05, zz: 0.05}}}\n  \
        - {type: revolute, alpha: 0, a: 0.5, d: 0, theta: 0, link: {mass: 3, com: [0.2, 0, 0], inertia: {xx: 0.01, yy: 0.04, zz: 0.04}}}\n  \
        - {type: revolute, alpha: 0, a: 0.4, d: 0, theta: 0, link: {mass: 1, com: [0.05, 0, 0], inertia: {xx: 0.002, yy: 0.003, zz: 0.003}}}\n";
    let file = with_drives(parse_robot("planar.yaml", text).unwrap(), 1.0);
    let states: Vec<[Vec<f64>; 3]> = (0..3000)
        .map(|k| {
            let t = k as f64 * 0.004;
            let (w1, w2, w3) = (0.9, 1.7, 2.3);
            [
                vec![
                    1.2 * (w1 * t).sin(),
                    0.8 * (w2 * t).cos(),
                    1.0 * (w3 * t).sin(),
                ],
                vec![
                    1.2 * w1 * (w1 * t).cos(),
                    -0.8 * w2 * (w2 * t).sin(),
                    w3 * (w3 * t).cos(),
                ],
                vec![
                    -1.2 * w1 * w1 * (w1 * t).sin(),
                    -0.8 * w2 * w2 * (w2 * t).cos(),
                    -w3 * w3 * (w3 * t).sin(),
                ],
            ]
        })
        .collect();
    let payload =
        Payload::new(1.5, [0.05, 0.02, 0.1], [0.004, 0.005, 0.003, 0.0, 0.0, 0.0]).unwrap();
    let tau = torques::<3>(&file, &payload, &states, 0.01);
    let found = from_torques(&file, &states, &tau);
    let p = found.payload.parameters();
    let t = payload.parameters();
    println!(
        "unseen {:?}\n found {p:.5?}\n truth {t:.5?}\n deviation {:?}",
        found.unseen, found.standard_deviation
    );
    assert_eq!(found.unseen, ["m cz", "Jxx", "Jxy", "Jxz", "Jyy", "Jyz"]);
    for k in [0, 1, 2, 9] {
        let sd = found.standard_deviation[k].unwrap();
        assert!((p[k] - t[k]).abs() <= 4.0 * sd, "{}", PAYLOAD_NAMES[k]);
    }
    for k in [3, 4, 5, 6, 7, 8] {
        assert_eq!(found.standard_deviation[k], None, "{}", PAYLOAD_NAMES[k]);
    }
    // The centre of mass across the plane is seen, along the axis it is not.
    assert!(found.com_standard_deviation[0].is_some() && found.com_standard_deviation[2].is_none());
}

//! One fit of the base sensor's readings and the joint torques together: a Panda off its file
//! (masses +-5 %, centres of mass +-20 mm, inertias +-20 %) with drives of a real Panda's size,
//! both channels simulated by the runtime model (`RuntimeRobot`: the regrouped recursion, as the
//! generated code computes it, independent of the regressors the fit uses) with noise on each
//! and a sensor offset; trained on 15 s of one excitation, judged on 6 s of another motion
//! against the noise-free truth. The one parameter vector predicts both channels at the noise,
//! and fixes what the torques alone see only in a sum: the first joint's armature apart from its
//! link's ZZ about the same vertical axis (the base feels the link's inertia, never the rotor's).

use dh_core::{RobotDynamics, Wrench};
use dh_identification::{
    identify_combined, identify_torques, prediction_rms, torque_prediction_rms, CombinedOptions,
    CombinedSample, Sample, Seen, TorqueOptions, TorqueSample,
};
use dh_model::{Robot, RuntimeRobot};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use support::{excitation, perturbed_with_drives, robot};

mod support;

/// The noise of the torques (N*m) and of the sensor (N, N*m), and the sensor's offset.
const TORQUE_NOISE: f64 = 0.05;
const SENSOR_NOISE: [f64; 6] = [0.5, 0.5, 0.5, 0.05, 0.05, 0.05];
const OFFSET: [f64; 6] = [3.0, -2.0, 40.0, 1.0, 0.5, -0.7];

/// What `truth` puts on the sensor (with the offset) and what its drives apply, at each state:
/// exact, and read with noise.
struct Readings {
    exact: Vec<([f64; 6], Vec<f64>)>,
    noisy: Vec<([f64; 6], Vec<f64>)>,
}

fn read(truth: &RuntimeRobot<7>, states: &[[Vec<f64>; 3]], rng: &mut ChaCha8Rng) -> Readings {
    let unit = Normal::new(0.0, 1.0).unwrap();
    let exact: Vec<([f64; 6], Vec<f64>)> = states
        .iter()
        .map(|[q, qd, qdd]| {
            let array = |v: &Vec<f64>| -> [f64; 7] { core::array::from_fn(|i| v[i]) };
            let (q, qd, qdd) = (array(q), array(qd), array(qdd));
            let w = (truth.base_wrench(&q, &qd, &qdd) + Wrench::from_array(OFFSET)).to_array();
            (w, truth.drive_torques(&q, &qd, &qdd).to_vec())
        })
        .collect();
    let noisy = exact
        .iter()
        .map(|(w, tau)| {
            let w = core::array::from_fn(|a| w[a] + SENSOR_NOISE[a] * unit.sample(rng));
            let tau = tau
                .iter()
                .map(|t| t + TORQUE_NOISE * unit.sample(rng))
                .collect();
            (w, tau)
        })
        .collect();
    Readings { exact, noisy }
}

fn combined<'a>(
    states: &'a [[Vec<f64>; 3]],
    readings: &'a [([f64; 6], Vec<f64>)],
) -> impl Iterator<Item = CombinedSample<'a>> + 'a {
    states
        .iter()
        .zip(readings)
        .map(|(s, (w, tau))| CombinedSample {
            q: &s[0],
            qd: &s[1],
            qdd: &s[2],
            wrench: Wrench::from_array(*w),
            tau,
        })
}

fn base<'a>(
    states: &'a [[Vec<f64>; 3]],
    readings: &'a [([f64; 6], Vec<f64>)],
) -> impl Iterator<Item = Sample<'a>> + 'a {
    combined(states, readings).map(|s| Sample {
        q: s.q,
        qd: s.qd,
        qdd: s.qdd,
        wrench: s.wrench,
    })
}

fn joints<'a>(
    states: &'a [[Vec<f64>; 3]],
    readings: &'a [([f64; 6], Vec<f64>)],
) -> impl Iterator<Item = TorqueSample<'a>> + 'a {
    combined(states, readings).map(|s| TorqueSample {
        q: s.q,
        qd: s.qd,
        qdd: s.qdd,
        tau: s.tau,
    })
}

#[test]
fn a_panda_from_its_sensor_and_its_joint_torques_at_once() {
    // 1 kHz in release; fewer rows in a debug build, which is slow at the regressors.
    let rate = if cfg!(debug_assertions) {
        250.0
    } else {
        1000.0
    };
    let file = robot("franka_panda.yaml");
    let mut truth: Robot = perturbed_with_drives(&file, 7, 0.05);
    // Link 1 turns about the vertical with more inertia than its file says (a part mounted on
    // it, say): to the first joint's torque alone that looks just like more armature.
    truth.joints[0].link.inertia.zz += 0.02;
    let runtime = RuntimeRobot::<7>::new(truth.clone()).unwrap();
    let (train, test) = (excitation(&file, 3), excitation(&file, 103));
    let rows = |seconds: f64| (seconds * rate) as usize;
    let training: Vec<[Vec<f64>; 3]> = (0..rows(15.0))
        .map(|k| train.state(k as f64 / rate))
        .collect();
    let held_out: Vec<[Vec<f64>; 3]> = (0..rows(6.0))
        .map(|k| test.state(k as f64 / rate))
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let trained = read(&runtime, &training, &mut rng);
    let judged = read(&runtime, &held_out, &mut rng);
    let found = identify_combined(
        &file,
        combined(&training, &trained.noisy),
        &CombinedOptions::default(),
    )
    .unwrap();
    // The identified file is a robot file with drives, and reads back as written.
    let yaml = dh_model::robot_file::to_yaml(&found.robot, "identified", "test");
    assert!(yaml.contains("drive:"), "{yaml}");
    let back = Robot::from_str(&yaml).unwrap();
    assert_eq!(back.joints.len(), 7);
    // Held out, against the truth and against the readings, per axis and per joint.
    let fits = [&found.file, &found.identified, &found.least_squares];
    let sensor = |r: &[([f64; 6], Vec<f64>)]| {
        prediction_rms(&file, base(&held_out, r), &fits.map(|f| &f.sensor)).unwrap()
    };
    let torques = |r: &[([f64; 6], Vec<f64>)]| {
        torque_prediction_rms(&file, joints(&held_out, r), &fits.map(|f| &f.torques)).unwrap()
    };
    let (axes_error, axes_read) = (sensor(&judged.exact), sensor(&judged.noisy));
    let (joints_error, joints_read) = (torques(&judged.exact), torques(&judged.noisy));
    let report = format!(
        "held-out RMS per axis against the truth\n file {:.4?}\n identified {:.4?}\n least \
         squares {:.4?}\n of the readings, identified {:.4?}\n\
         held-out RMS per joint against the truth\n file {:.4?}\n identified {:.4?}\n least \
         squares {:.4?}\n of the readings, identified {:.4?}\n\
         noise found {:.4?} {:.4?}\n only with both {:?}\n confounded {:?}\n constrained {:?}",
        axes_error[0],
        axes_error[1],
        axes_error[2],
        axes_read[1],
        joints_error[0],
        joints_error[1],
        joints_error[2],
        joints_read[1],
        found.sensor_noise,
        found.torque_noise,
        found
            .only_with_both()
            .iter()
            .map(|p| &p.formula)
            .collect::<Vec<_>>(),
        found.confounded(),
        found.constrained,
    );
    println!("{report}");
    for a in 0..6 {
        assert!(
            axes_error[1][a] <= 0.5 * SENSOR_NOISE[a],
            "axis {a}: {report}"
        );
        assert!(
            axes_read[1][a] <= 1.15 * SENSOR_NOISE[a],
            "axis {a}: {report}"
        );
        assert!(
            (found.sensor_noise[a] / SENSOR_NOISE[a] - 1.0).abs() < 0.1,
            "{report}"
        );
    }
    for i in 0..7 {
        assert!(
            joints_error[1][i] <= 0.5 * TORQUE_NOISE,
            "joint {}: {report}",
            i + 1
        );
        assert!(
            joints_read[1][i] <= 1.15 * TORQUE_NOISE,
            "joint {}: {report}",
            i + 1
        );
        assert!(
            (found.torque_noise[i] / TORQUE_NOISE - 1.0).abs() < 0.1,
            "{report}"
        );
    }
    // The file's model misses the friction (and the offset) by far more than the noise.
    assert!(
        joints_error[0].iter().all(|&e| e > 4.0 * TORQUE_NOISE),
        "{report}"
    );

    // The torques alone see the first joint's armature only with its link's ZZ (and what
    // regroups into it): `armature1 + ZZ1 + ...`. Together the base's Mz separates them.
    let alone = identify_torques(
        &file,
        joints(&training, &trained.noisy),
        &TorqueOptions::default(),
    )
    .unwrap();
    let sum = alone
        .parameters
        .iter()
        .find(|p| p.formula.starts_with("armature1"))
        .unwrap();
    assert!(sum.formula.contains("ZZ1"), "{}", sum.formula);
    assert!(
        alone.parameters.iter().all(|p| p.formula != "armature1"),
        "the torques alone fix armature1"
    );
    let armature = found
        .parameters
        .iter()
        .find(|p| p.formula == "armature1")
        .unwrap_or_else(|| panic!("no armature1 of its own: {report}"));
    let Seen::Identified { standard_deviation } = armature.seen else {
        panic!("armature1 is not identified: {armature:?}");
    };
    let true_armature = truth.joints[0].drive.armature;
    let alone_armature = alone.robot.joints[0].drive.armature;
    println!(
        "armature1: truth {true_armature:.5}, combined {:.5} (least squares {:.5} +- {:.1e}), \
         torques alone {alone_armature:.5}",
        found.robot.joints[0].drive.armature, armature.least_squares, standard_deviation
    );
    assert!(
        (armature.least_squares - true_armature).abs() <= 4.0 * standard_deviation,
        "{armature:?}, truth {true_armature}"
    );
    assert!(
        (found.robot.joints[0].drive.armature - true_armature).abs() <= 4.0 * standard_deviation,
        "{armature:?}, truth {true_armature}"
    );
    // What an offset still hides: the weight, which the file's total mass keeps unless the
    // robot was weighed. Declared, the total mass is the truth's and the Fz offset the real one.
    let weighed = identify_combined(
        &file,
        combined(&training, &trained.noisy),
        &CombinedOptions {
            total_mass: Some(truth.total_mass()),
            ..CombinedOptions::default()
        },
    )
    .unwrap();
    assert!((weighed.robot.total_mass() - truth.total_mass()).abs() < 1e-9);
    assert!((found.robot.total_mass() - file.total_mass()).abs() < 1e-9);
    assert!(
        (weighed.sensor_offset.force.z - OFFSET[2]).abs() < 0.05,
        "{:?}",
        weighed.sensor_offset
    );
    // Alone, the torques put link 1's extra inertia into the armature; together, no.
    assert!(
        (alone_armature - true_armature).abs() > 0.01,
        "{alone_armature}"
    );
    assert!(
        found
            .only_with_both()
            .iter()
            .any(|p| p.formula == "armature1"),
        "{report}"
    );
}

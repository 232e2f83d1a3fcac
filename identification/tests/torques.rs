//! Identification from joint torques: a Panda off its file (masses +-5 %, centres of mass
//! +-20 mm, inertias +-20 %) with drives of a real Panda's size, torques simulated by the
//! reference recursion plus the drive law and read with noise; trained on 15 s of one
//! excitation, judged on 6 s of another motion against the noise-free truth (drives turning
//! over a smoothing on the search's grid and between two of its points). And a two-link arm
//! with one joint held still: what the log cannot show of its drive keeps the file's.

use dh_identification::{
    identify_torques, torque_prediction_rms, Seen, TorqueOptions, TorqueSample,
};
use dh_model::drive::drive_torque;
use dh_model::{parse_robot, reference, Chain, Drive, Friction, Robot};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use support::{excitation, perturbed_with_drives, robot};

mod support;

/// The torque noise, N*m.
const NOISE: f64 = 0.05;

/// What the truth's drives apply at a state.
fn torques(truth: &Robot, chain: &Chain, state: &[Vec<f64>; 3]) -> Vec<f64> {
    let links = reference(chain, &state[0], &state[1], &state[2]).joint_torques;
    links
        .iter()
        .zip(&truth.joints)
        .enumerate()
        .map(|(i, (tau, joint))| tau + drive_torque(&joint.drive, &state[1][i], &state[2][i]))
        .collect()
}

fn samples<'a>(
    states: &'a [[Vec<f64>; 3]],
    tau: &'a [Vec<f64>],
) -> impl Iterator<Item = TorqueSample<'a>> + 'a {
    states.iter().zip(tau).map(|(s, tau)| TorqueSample {
        q: &s[0],
        qd: &s[1],
        qdd: &s[2],
        tau,
    })
}

#[test]
fn a_panda_and_its_drives_from_joint_torques() {
    identifies_a_panda(0.05);
}

/// Drives whose friction turns over a speed between two of the grid's (0.025, 0.032).
#[test]
fn a_smoothing_off_the_grid() {
    identifies_a_panda(0.03);
}

fn identifies_a_panda(smoothing: f64) {
    // 1 kHz in release; fewer rows in a debug build, which is slow at the regressor.
    let rate = if cfg!(debug_assertions) {
        250.0
    } else {
        1000.0
    };
    let file = robot("franka_panda.yaml");
    let truth = perturbed_with_drives(&file, 7, smoothing);
    let chain = Chain::new(&truth);
    let (train, test) = (excitation(&file, 3), excitation(&file, 103));
    let rows = |seconds: f64| (seconds * rate) as usize;
    let training: Vec<[Vec<f64>; 3]> = (0..rows(15.0))
        .map(|k| train.state(k as f64 / rate))
        .collect();
    let held_out: Vec<[Vec<f64>; 3]> = (0..rows(6.0))
        .map(|k| test.state(k as f64 / rate))
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let normal = Normal::new(0.0, NOISE).unwrap();
    let mut read = |states: &[[Vec<f64>; 3]]| -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let exact: Vec<Vec<f64>> = states.iter().map(|s| torques(&truth, &chain, s)).collect();
        let noisy = exact
            .iter()
            .map(|t| t.iter().map(|v| v + normal.sample(&mut rng)).collect())
            .collect();
        (exact, noisy)
    };
    let (_, training_tau) = read(&training);
    let (exact, noisy) = read(&held_out);
    let found = identify_torques(
        &file,
        samples(&training, &training_tau),
        &TorqueOptions::default(),
    )
    .unwrap();
    // The identified file is a robot file with drives, and reads back as written.
    let yaml = dh_model::robot_file::to_yaml(&found.robot, "identified", "test");
    assert!(yaml.contains("drive:"), "{yaml}");
    let back = Robot::from_str(&yaml).unwrap();
    for (a, b) in back.joints.iter().zip(&found.robot.joints) {
        assert!((a.drive.friction.coulomb - b.drive.friction.coulomb).abs() < 1e-9);
    }
    let fits = [&found.file, &found.identified, &found.least_squares];
    let errors = torque_prediction_rms(&file, samples(&held_out, &exact), &fits).unwrap();
    let readings = torque_prediction_rms(&file, samples(&held_out, &noisy), &fits).unwrap();
    let report = format!(
        "held-out RMS against the truth per joint\n file {:.4?}\n identified {:.4?}\n \
         least squares {:.4?}\n of the readings, identified {:.4?}\n noise found {:.4?}\n \
         smoothing {:?}\n parameters {}, not excited {:?}",
        errors[0],
        errors[1],
        errors[2],
        readings[1],
        found.noise,
        found.identified.smoothing,
        found.parameters.len(),
        found
            .parameters
            .iter()
            .filter(|p| p.standard_deviation().is_none())
            .map(|p| p.formula.clone())
            .collect::<Vec<_>>()
    );
    println!("{report}");
    for i in 0..file.dof() {
        assert!(errors[1][i] <= 0.5 * NOISE, "joint {}: {report}", i + 1);
        assert!(
            errors[1][i] <= 1.5 * errors[2][i].max(0.1 * NOISE),
            "joint {}: {report}",
            i + 1
        );
        assert!(readings[1][i] <= 1.15 * NOISE, "joint {}: {report}", i + 1);
        // The noise is found.
        assert!((found.noise[i] / NOISE - 1.0).abs() < 0.1, "{report}");
        // The drive terms are non-negative where the law needs them so.
        let d = &found.robot.joints[i].drive;
        assert!(d.armature >= 0.0 && d.friction.viscous >= 0.0 && d.friction.coulomb >= 0.0);
    }
    // The file's model, without drives, misses the friction by far more than the noise.
    assert!(errors[0].iter().all(|&e| e > 4.0 * NOISE), "{report}");
}

fn two_link() -> Robot {
    let text = "name: arm\nconvention: modified\njoints:\n  - {type: revolute, alpha: 0, a: 0, d: 0, theta: 0, \
         link: {mass: 12, com: [0.3, 0.02, 0.1], inertia: {xx: 0.5, yy: 0.6, zz: 0.4, xy: 0.01}}}\n  \
         - {type: revolute, alpha: 90, a: 0.6, d: 0.1, theta: 0, \
         link: {mass: 8, com: [0.25, 0, 0.05], inertia: {xx: 0.1, yy: 0.3, zz: 0.3}}}\n";
    parse_robot("arm.yaml", text).unwrap()
}

/// Joint 2 held still: its armature and friction are not excited and keep the file's
/// (none), however the barrier runs. Joint 1's true viscous friction is negative (no real drive's): the fit
/// keeps it at zero, non-negative, and finds the rest of joint 1's drive.
#[test]
fn unexcited_drives_keep_the_file_and_friction_stays_non_negative() {
    let file = two_link();
    let mut truth = file.clone();
    truth.joints[0].drive = Drive {
        armature: 0.2,
        friction: Friction {
            viscous: -0.3,
            coulomb: 1.5,
            offset: 0.1,
            smoothing: 0.02,
        },
    };
    let chain = Chain::new(&truth);
    let states: Vec<[Vec<f64>; 3]> = (0..800)
        .map(|k| {
            let t = k as f64 * 0.01;
            [
                vec![1.3 * (0.7 * t).sin(), 0.4],
                vec![0.91 * (0.7 * t).cos(), 0.0],
                vec![-0.637 * (0.7 * t).sin(), 0.0],
            ]
        })
        .collect();
    // 0.01 N*m of noise (a uniform pseudo-random sequence of that RMS).
    let mut random = dh_model::random::SplitMix(5);
    let mut noise = || random.uniform(-1.0, 1.0) * 0.01 * 3f64.sqrt();
    let tau: Vec<Vec<f64>> = states
        .iter()
        .map(|[q, qd, qdd]| {
            let links = reference(&chain, q, qd, qdd).joint_torques;
            (0..2)
                .map(|i| {
                    let drive = drive_torque(&truth.joints[i].drive, &qd[i], &qdd[i]);
                    links[i] + drive + noise()
                })
                .collect()
        })
        .collect();
    let samples = states.iter().zip(&tau).map(|(s, tau)| TorqueSample {
        q: &s[0],
        qd: &s[1],
        qdd: &s[2],
        tau,
    });
    let found = identify_torques(&file, samples, &TorqueOptions::default()).unwrap();
    // Joint 2's speed-dependent terms are held (its offset is seen: a constant torque).
    let still = &found.robot.joints[1].drive;
    for term in [
        still.armature,
        still.friction.viscous,
        still.friction.coulomb,
    ] {
        assert!(term.abs() < 1e-12, "{still:?}");
    }
    assert_eq!(
        still.friction.smoothing,
        file.joints[1].drive.friction.smoothing
    );
    let d = &found.robot.joints[0].drive;
    assert!(
        d.friction.viscous >= 0.0 && d.friction.viscous < 1e-6,
        "{d:?}"
    );
    assert!(found.constrained.is_some());
    assert!((found.least_squares.coulomb[0] - 1.5).abs() < 1e-3);
    assert!((d.friction.coulomb - 1.5).abs() < 0.3, "{d:?}");
    assert_eq!(found.identified.smoothing[0], 0.02);
    let not_excited: Vec<&str> = found
        .parameters
        .iter()
        .filter(|p| p.seen == Seen::NotExcited)
        .map(|p| p.formula.as_str())
        .collect();
    for held in ["armature2", "viscous2", "coulomb2"] {
        assert!(not_excited.contains(&held), "{not_excited:?}");
    }
    // A sample of the wrong length is an error, not a panic.
    let short = [0.0];
    let bad = TorqueSample {
        q: &short,
        qd: &short,
        qdd: &short,
        tau: &short,
    };
    let error = identify_torques(&file, [bad], &TorqueOptions::default()).unwrap_err();
    assert!(error.contains("sample 0"), "{error}");
}

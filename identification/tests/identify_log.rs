//! Identification of a robot that differs from its file by more than the case study's errors
//! (masses +-5 %, centres of mass +-20 mm, inertias +-20 %, a sensor offset), from a 60 s
//! excitation log with 5 N / 5 N*m noise: on the held-out end of the log the residual falls to
//! the noise.

use dh_identification::excitation::{design, ExcitationConfig};
use dh_identification::log::{read_log, DerivativeFilter};
use dh_identification::{identify_log, LogIdentificationConfig};
use dh_model::{reference, Chain, Robot};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

fn kuka() -> Robot {
    Robot::from_path(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/kuka_kr1000.yaml"
    ))
    .unwrap()
}

/// The file's robot with every link's mass, centre of mass and inertia off by random amounts.
fn perturbed(robot: &Robot, seed: u64) -> Robot {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut truth = robot.clone();
    for joint in &mut truth.joints {
        let link = &mut joint.link;
        link.mass *= 1.0 + rng.random_range(-0.05..0.05);
        for k in 0..3 {
            link.com[k] += rng.random_range(-0.02..0.02);
        }
        let f = 1.0 + rng.random_range(-0.2..0.2);
        for v in [
            &mut link.inertia.xx,
            &mut link.inertia.yy,
            &mut link.inertia.zz,
        ] {
            *v *= f;
        }
    }
    truth
}

#[test]
fn held_out_residual_falls_to_the_noise() {
    let robot = kuka();
    let truth = perturbed(&robot, 5);
    let config = ExcitationConfig {
        candidates: 20,
        states: 80,
        ..ExcitationConfig::default()
    };
    let excitation = design(&robot, &config, |_| {}).unwrap().excitation;
    let chain = Chain::new(&truth);
    let offset = [12.0, -7.0, 35.0, 4.0, -2.5, 1.5];
    let noise = Normal::new(0.0, 5.0).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    // 60 s at 100 Hz, q, qd, qdd logged.
    let mut text = String::from("t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6,fx,fy,fz,mx,my,mz\n");
    for k in 0..6000 {
        let t = k as f64 * 0.01;
        let [q, qd, qdd] = excitation.state(t);
        let w = reference(&chain, &q, &qd, &qdd);
        let reading: Vec<f64> = w
            .force
            .iter()
            .chain(w.moment.iter())
            .zip(offset)
            .map(|(v, o)| v + o + noise.sample(&mut rng))
            .collect();
        let values: Vec<String> = [t]
            .iter()
            .chain(&q)
            .chain(&qd)
            .chain(&qdd)
            .chain(&reading)
            .map(|v| v.to_string())
            .collect();
        text += &values.join(",");
        text += "\n";
    }
    let log = read_log("excitation.csv", &text, 6, &DerivativeFilter::default()).unwrap();
    let config = LogIdentificationConfig {
        held_out: 0.25,
        ..LogIdentificationConfig::default()
    };
    let result = identify_log(&robot, &log, &config).unwrap();
    println!(
        "before {:?}\nafter {:?}\ncondition {:.1}, constrained {:?}",
        result.held_out_before,
        result.held_out_after,
        result.identified.condition_number,
        result.identified.constrained
    );
    assert!(
        result.held_out_before.iter().any(|&r| r > 20.0),
        "{:?}",
        result.held_out_before
    );
    for (axis, rms) in result.held_out_after.iter().enumerate() {
        assert!(*rms <= 1.2 * 5.0, "axis {axis}: {rms} (noise 5)");
    }
    // The identified file is a valid robot file: written and read back, the same dynamics.
    let yaml = dh_model::robot_file::to_yaml(&result.identified.robot, "identified", "test");
    let again = Robot::from_str(&yaml).unwrap();
    let (a, b) = (Chain::new(&again), Chain::new(&result.identified.robot));
    let state = [0.3, -0.4, 0.5, 0.1, 0.2, -0.3];
    let (x, y) = (
        reference(&a, &state, &state, &state),
        reference(&b, &state, &state, &state),
    );
    assert!((x.force - y.force).norm() < 1e-6 * x.force.norm());
}

/// A log of the joint torques alone reads, but identification fits the base sensor's
/// readings: an error that names the columns, not a panic.
#[test]
fn a_log_without_the_sensor_is_an_error_naming_its_columns() {
    let robot = kuka();
    let mut text = String::from("t,q1,q2,q3,q4,q5,q6,tau1,tau2,tau3,tau4,tau5,tau6\n");
    for k in 0..200 {
        let t = k as f64 * 0.01;
        let q = (0..6).map(|j| format!("{}", (t + j as f64).sin()));
        let tau = (0..6).map(|j| format!("{}", 100.0 * (t - j as f64).cos()));
        let row: Vec<String> = std::iter::once(t.to_string()).chain(q).chain(tau).collect();
        text += &(row.join(",") + "\n");
    }
    let log = read_log("torques.csv", &text, 6, &DerivativeFilter::default()).unwrap();
    assert_eq!(log.tau.as_ref().map(Vec::len), Some(200));
    let e = identify_log(&robot, &log, &LogIdentificationConfig::default()).unwrap_err();
    assert!(e.starts_with("the log has no fx..mz columns"), "{e}");
    let offset = dh_core::Wrench::from_array([0.0; 6]);
    let e = dh_identification::residuals(&robot, &offset, &log, 0..10).unwrap_err();
    assert!(e.contains("fx, fy, fz, mx, my, mz"), "{e}");
}

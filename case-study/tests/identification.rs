//! The identification study on one simulated robot (seed 1, the one whose controller leaves the
//! largest residual); the binary runs all three seeds and the detection figures.

use kuka_case_study::data::{kuka_model, load_collision, with_links, Sensor};
use kuka_case_study::measurement::Measurement;
use kuka_case_study::studies::identification::{fit_seed, LoggedState, IDENTIFICATION};

#[test]
fn identified_from_the_controllers_logs_predicts_held_out_cycles_as_the_true_parameters_do() {
    let file = kuka_model().unwrap();
    let data = load_collision(&format!("{IDENTIFICATION}/seed1"), Sensor::Ideal).unwrap();
    let fits = fit_seed(1, &data, &file).unwrap();
    let noise = Measurement::SIGMA;
    let h = &fits.held_out;
    let state = LoggedState::Controller;
    let (before, after, true_parameters) = (
        h.file.get(state),
        h.identified_from_controller.get(state),
        h.true_parameters.get(state),
    );
    for a in 0..6 {
        // The file's model is far off on the moments; the identified one leaves what the true
        // parameters leave (noise, and the controller's acceleration not being the robot's),
        // within 0.6 N or N*m (the most, 0.5, about y on this seed).
        assert!(
            after[a] <= true_parameters[a] + 0.6,
            "axis {a}: {after:?} against {true_parameters:?}"
        );
        assert!(
            after[a] >= 0.98 * noise[a],
            "axis {a}: below the noise? {after:?}"
        );
    }
    assert!(
        before[3..].iter().all(|&m| m > 5.0 * noise[3]),
        "{before:?}"
    );
    // Forces at the noise, the moments within 1.35 x of it on this seed (1.2 x over all three).
    assert!(after[..3].iter().all(|&f| f < 1.1 * noise[0]), "{after:?}");
    assert!(after[3..].iter().all(|&m| m < 1.35 * noise[3]), "{after:?}");
    // The training fit is at the noise: nothing left for more parameters to explain.
    assert!(
        fits.fit.training_after.iter().all(|&r| r < 1.03 * noise[0]),
        "{:?}",
        fits.fit.training_after
    );
}

#[test]
fn from_positions_alone_the_state_estimate_is_the_bound_not_the_parameters() {
    let file = kuka_model().unwrap();
    let data = load_collision(&format!("{IDENTIFICATION}/seed1"), Sensor::Ideal).unwrap();
    let fits = fit_seed(1, &data, &file).unwrap();
    let h = &fits.held_out;
    let noise = Measurement::SIGMA;
    let state = LoggedState::Encoders;
    let (after, true_parameters) = (
        h.identified_from_encoders.get(state),
        h.true_parameters.get(state),
    );
    // Even the true parameters leave tens of N and N*m (some 66 N*m about z): the state
    // estimated from positions is not the one the sensor's readings belong to (they are taken
    // as the drive torque steps, positions give each step's mean acceleration; the filter
    // rounds off the point-to-point moves' jerk). The identified model is
    // within 25 % of what the true parameters leave.
    assert!(
        true_parameters[5] > 10.0 * noise[5] && true_parameters[0] > 4.0 * noise[0],
        "{true_parameters:?}"
    );
    for a in 0..6 {
        assert!(
            after[a] <= 1.25 * true_parameters[a],
            "axis {a}: {after:?} against {true_parameters:?}"
        );
    }
}

#[test]
fn the_true_parameters_reproduce_the_clean_simulation() {
    // Independent of the fits: on the clean (noise-free) wrench of the slow seam-following
    // cycle, with the controller's state, the simulated robot's parameters leave about a
    // newton (the controller's acceleration is not quite the robot's) where the file's leave
    // its weight error (hundreds of N in fz). A wrong frame or inertia convention in
    // `with_links` would not.
    use dh_identification::log::{Derivatives, Log, LogReport};
    use dh_identification::residual_rms;
    let file = kuka_model().unwrap();
    let data = load_collision(&format!("{IDENTIFICATION}/seed1"), Sensor::Ideal).unwrap();
    let truth = with_links(&file, data.simulated_links.as_deref().unwrap()).unwrap();
    let seam = data.free.last().unwrap();
    let log = Log {
        t: seam.iter().map(|r| r.t).collect(),
        q: seam.iter().map(|r| r.q.to_vec()).collect(),
        qd: seam.iter().map(|r| r.qd.to_vec()).collect(),
        qdd: seam.iter().map(|r| r.qdd.to_vec()).collect(),
        wrench: Some(seam.iter().map(|r| r.wrench.to_array()).collect()),
        tau: None,
        lines: (0..seam.len()).collect(),
        estimated: Derivatives::Logged,
        report: LogReport::default(),
    };
    let zero = dh_dynamics::Wrench::from_array([0.0; 6]);
    let with_truth = residual_rms(&truth, &zero, &log, 0..seam.len()).unwrap();
    let with_file = residual_rms(&file, &zero, &log, 0..seam.len()).unwrap();
    assert!(with_truth.iter().all(|&r| r < 2.0), "{with_truth:?}");
    assert!(with_file[2] > 100.0, "{with_file:?}");
    // And a dataset that names the wrong number of links is an error, not a shorter robot.
    let links = data.simulated_links.as_deref().unwrap();
    assert!(with_links(&file, &links[..5]).is_err());
}

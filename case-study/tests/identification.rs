//! Issue 11's evaluation on one simulated robot (seed 1, the one whose controller leaves the
//! largest residual); the binary runs all three seeds and the detection figures.

use kuka_case_study::data::{kuka_model, load_collision, with_links};
use kuka_case_study::identification::{fit_seed, LoggedState, IDENTIFICATION};
use kuka_case_study::measurement::Measurement;

#[test]
fn identified_from_the_controllers_logs_predicts_held_out_cycles_as_the_true_parameters_do() {
    let file = kuka_model().unwrap();
    let data = load_collision(&format!("{IDENTIFICATION}/seed1")).unwrap();
    let fits = fit_seed(1, &data, &file).unwrap();
    let noise = Measurement::SIGMA;
    let h = &fits.held_out;
    let state = LoggedState::Controller;
    let (before, after, floor) = (
        h.file.get(state),
        h.identified_from_controller.get(state),
        h.true_parameters.get(state),
    );
    for a in 0..6 {
        // The file's model is far off on the moments; the identified one is at the floor the
        // true parameters leave (noise, and the controller's acceleration not being the
        // robot's), within 0.6 N or N*m (the most, 0.5, about y on this seed).
        assert!(
            after[a] <= floor[a] + 0.6,
            "axis {a}: {after:?} against {floor:?}"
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
    let data = load_collision(&format!("{IDENTIFICATION}/seed1")).unwrap();
    let fits = fit_seed(1, &data, &file).unwrap();
    let h = &fits.held_out;
    let state = LoggedState::Encoders;
    let (after, floor) = (
        h.identified_from_encoders.get(state),
        h.true_parameters.get(state),
    );
    // Even the true parameters leave tens of N and over a hundred N*m about z: the simulated
    // sensor reads the wrench at the instant the drive torque steps, positions give the
    // step's mean acceleration. The identified model is within 15 % of that floor.
    assert!(floor[5] > 100.0 && floor[0] > 40.0, "{floor:?}");
    for a in 0..6 {
        assert!(
            after[a] <= 1.15 * floor[a],
            "axis {a}: {after:?} against {floor:?}"
        );
    }
    // The true parameters through the same reader agree with the simulated robot's file.
    let truth = with_links(&file, data.simulated_links.as_deref().unwrap());
    assert_eq!(truth.joints[1].link.mass, fits.truth.joints[1].link.mass);
    assert_ne!(truth.joints[1].link.mass, file.joints[1].link.mass);
}

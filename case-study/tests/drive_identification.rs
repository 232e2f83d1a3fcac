//! Identification from joint torques on the simulated controllers' logs
//! (`validation/drive_identification/`): every wart found, the Panda within the goal on every
//! joint, the KUKA within it on joints 2-6, and where it is not (joint 1) the identified file
//! as good as the simulated robot's own parameters: the state the log hands over is the bound.
//! The figures are the case study's (`identification_torques` in `summary.json`).

use kuka_case_study::studies::drive_identification::{
    DriveIdentificationStudy, CUTOFFS, GOAL_OVER_NOISE,
};

#[test]
fn joint_torque_logs_identify_to_the_noise() {
    let study = DriveIdentificationStudy::run().unwrap();
    for case in &study.cases {
        let what = format!("{} at {} Hz", case.name, case.cutoff_hz);
        // The reader finds every repeated row the simulation made, and the velocity's lag
        // (the robot's first-order filter of 1 ms, 0.95 ms on the simulation's 0.1 ms steps).
        assert_eq!(case.repeated_rows_found, case.repeated_rows_made, "{what}");
        let notes = case.training_notes.join("\n");
        assert!(
            notes.contains("the logged qd lags the derivative of q by 0.95 ms"),
            "{notes}"
        );
        let identified = case.over_noise(&case.held_out.identified);
        let least_squares = case.over_noise(&case.held_out.least_squares);
        let truth = case.over_noise(&case.true_parameters);
        let file = case.over_noise(&case.held_out.file);
        for j in 0..case.noise.len() {
            // The noise is found, the file's model (no drives) misses by far more.
            let found = case.fit.identified.noise[j] / case.noise[j];
            assert!((found - 1.0).abs() < 0.1, "{what} joint {}: {found}", j + 1);
            assert!(file[j] > 10.0, "{what} joint {}: {file:?}", j + 1);
            // Within 2 % of least squares, and of the simulated robot's own parameters at the
            // logged state within 6 % (5 % seen, on the Panda's joints 2 and 6).
            assert!(
                identified[j] < 1.02 * least_squares[j],
                "{what}: {identified:?}"
            );
            assert!(
                identified[j] < 1.06 * truth[j],
                "{what}: {identified:?} {truth:?}"
            );
            let goal = !(case.name == "kuka" && j == 0);
            if goal {
                assert!(identified[j] <= GOAL_OVER_NOISE, "{what}: {identified:?}");
            }
        }
    }
    // The KUKA's first joint: 4.7 t swung by a drive whose torque steps every 1 ms cycle,
    // beyond what a qdd estimated from the filtered qd follows: its own parameters miss by
    // 2.5 x the noise at 20 Hz and 1.6 x at 50 Hz, and so does the identified file.
    let kuka = |cutoff| study.case("kuka", cutoff).unwrap();
    let ratio = |cutoff| kuka(cutoff).over_noise(&kuka(cutoff).true_parameters)[0];
    assert!(
        ratio(CUTOFFS[0]) > 2.0 && ratio(CUTOFFS[1]) < 1.8,
        "{} {}",
        ratio(20.0),
        ratio(50.0)
    );
    // Against the noise-free torques the Panda's identified file is within half the noise.
    let panda = study.case("panda", CUTOFFS[0]).unwrap();
    for (e, s) in panda.against_truth.identified.iter().zip(&panda.noise) {
        assert!(e < &(0.5 * s), "{:?}", panda.against_truth.identified);
    }
}

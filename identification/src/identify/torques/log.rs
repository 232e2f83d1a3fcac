//! Identification from a log's joint torques, as `dh identify` runs it on a log without the
//! sensor's columns: the first part trains, the last part (never seen by the fit) tells how
//! well each model predicts the torques.

use super::super::workflow::{line_of, training_rows};
use super::{
    identify_torques, torque_prediction_rms, TorqueIdentified, TorqueOptions, TorqueSample,
};
use crate::log::Log;
use dh_model::Robot;

/// The identification of a log's torques and its residuals (RMS per joint).
#[derive(Clone, Debug)]
pub struct TorqueLogIdentification {
    pub identified: TorqueIdentified,
    pub training_rows: usize,
    pub held_out_rows: usize,
    /// On the held-out rows: the file's model, the identified robot, least squares (empty
    /// when nothing is held out).
    pub held_out_before: Vec<f64>,
    pub held_out_after: Vec<f64>,
    pub held_out_least_squares: Vec<f64>,
}

/// Identifies `robot`'s links and drives from the training part of `log`'s torques (the
/// fraction `held_out`, 0 to 0.9, at its end is held out) and reports both parts.
pub fn identify_torque_log(
    robot: &Robot,
    log: &Log,
    held_out: f64,
    options: &TorqueOptions,
) -> Result<TorqueLogIdentification, String> {
    let rows = log.t.len();
    let training = training_rows(rows, held_out)?;
    let tau = log
        .tau
        .as_ref()
        .ok_or("the log has no joint torques (tau1..tauN columns)")?;
    let sample = |k: usize| TorqueSample {
        q: &log.q[k],
        qd: &log.qd[k],
        qdd: &log.qdd[k],
        tau: &tau[k],
    };
    let identified =
        identify_torques(robot, (0..training).map(sample), options).map_err(|e| line_of(e, log))?;
    let (held_out_before, held_out_after, held_out_least_squares) = if training < rows {
        let fits = [
            &identified.file,
            &identified.identified,
            &identified.least_squares,
        ];
        let mut rms = torque_prediction_rms(robot, (training..rows).map(sample), &fits)?;
        let least_squares = rms.pop().unwrap_or_default();
        let after = rms.pop().unwrap_or_default();
        let before = rms.pop().unwrap_or_default();
        (before, after, least_squares)
    } else {
        (Vec::new(), Vec::new(), Vec::new())
    };
    Ok(TorqueLogIdentification {
        identified,
        training_rows: training,
        held_out_rows: rows - training,
        held_out_before,
        held_out_after,
        held_out_least_squares,
    })
}

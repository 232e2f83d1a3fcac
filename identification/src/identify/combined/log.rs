//! The combined identification of a log with both the sensor's readings and the joint torques,
//! as `dh identify` runs it: the first part trains, the last part (never seen by the fit) tells
//! how well each model predicts both, per axis and per joint.

use super::super::workflow::{line_of, training_rows};
use super::super::{prediction_rms, torque_prediction_rms, Sample, TorqueSample};
use super::{identify_combined, CombinedIdentified, CombinedOptions, CombinedSample};
use crate::log::Log;
use dh_core::Wrench;
use dh_model::Robot;

/// The combined identification of a log and its held-out residuals (RMS per axis
/// `[fx, fy, fz, mx, my, mz]` and per joint): the file's model, the identified robot, least
/// squares (the torques' empty and the axes' zero when nothing is held out).
#[derive(Clone, Debug)]
pub struct CombinedLogIdentification {
    pub identified: CombinedIdentified,
    pub training_rows: usize,
    pub held_out_rows: usize,
    pub held_out_sensor: [[f64; 6]; 3],
    pub held_out_torques: [Vec<f64>; 3],
}

/// Identifies `robot`'s links, drives and sensor offset from the training part of `log`'s
/// readings and torques together (the fraction `held_out`, 0 to 0.9, at its end is held out)
/// and reports both parts.
pub fn identify_combined_log(
    robot: &Robot,
    log: &Log,
    held_out: f64,
    options: &CombinedOptions,
) -> Result<CombinedLogIdentification, String> {
    let rows = log.t.len();
    let training = training_rows(rows, held_out)?;
    let readings = log.wrench_readings()?;
    let tau = log
        .tau
        .as_ref()
        .ok_or("the log has no joint torques (tau1..tauN columns)")?;
    let sample = |k: usize| CombinedSample {
        q: &log.q[k],
        qd: &log.qd[k],
        qdd: &log.qdd[k],
        wrench: Wrench::from_array(readings[k]),
        tau: &tau[k],
    };
    let identified = identify_combined(robot, (0..training).map(sample), options)
        .map_err(|e| line_of(e, log))?;
    let (held_out_sensor, held_out_torques) = if training < rows {
        let id = &identified;
        let fits = [&id.file, &id.identified, &id.least_squares];
        let sensor = prediction_rms(
            robot,
            (training..rows).map(|k| {
                let s = sample(k);
                Sample {
                    q: s.q,
                    qd: s.qd,
                    qdd: s.qdd,
                    wrench: s.wrench,
                }
            }),
            &fits.map(|f| &f.sensor),
        )?;
        let torques = torque_prediction_rms(
            robot,
            (training..rows).map(|k| TorqueSample {
                q: &log.q[k],
                qd: &log.qd[k],
                qdd: &log.qdd[k],
                tau: &tau[k],
            }),
            &fits.map(|f| &f.torques),
        )?;
        let [a, b, c]: [Vec<f64>; 3] = torques
            .try_into()
            .map_err(|_| "three fits give three residuals")?;
        ([sensor[0], sensor[1], sensor[2]], [a, b, c])
    } else {
        ([[0.0; 6]; 3], [Vec::new(), Vec::new(), Vec::new()])
    };
    Ok(CombinedLogIdentification {
        identified,
        training_rows: training,
        held_out_rows: rows - training,
        held_out_sensor,
        held_out_torques,
    })
}

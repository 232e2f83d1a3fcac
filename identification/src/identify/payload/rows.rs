//! What each channel reads of a payload: the payload's regressor rows (with the sensor
//! offset's columns on the base rows), what the file's model reads without it, which of the
//! ten the channels can see at all, and each sample checked.

use super::super::identifiability::{confounded_columns, Confounded};
use super::super::torques::data::checked;
use super::super::TorqueSample;
use super::{PayloadSample, PayloadSource, PAYLOAD_NAMES};
use dh_core::inertia::PARAMETERS;
use dh_core::SAMPLE_LIMITS;
use dh_model::base_parameters::{combinations_of, BaseParameters};
use dh_model::drive::drive_torque;
use dh_model::random::SplitMix;
use dh_model::{payload_regressor, payload_torque_regressor, reference, Chain, Robot};
use nalgebra::DMatrix;

/// Random states of the structural analysis, and their seed.
const STATES: usize = 40;
const SEED: u64 = 0x9a71_0ad5;

/// The payload's columns over the sources' rows at one state, the offsets' after them where
/// the sensor is used: the base's six rows, then the joints' N.
pub(super) fn regressor_rows(
    chain: &Chain,
    source: PayloadSource,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> DMatrix<f64> {
    let n = chain.steps.len();
    let offsets = if source.sensor() { 6 } else { 0 };
    let base_rows = if source.sensor() { 6 } else { 0 };
    let joint_rows = if source.torques() { n } else { 0 };
    let mut rows = DMatrix::zeros(base_rows + joint_rows, PARAMETERS + offsets);
    if source.sensor() {
        let y = payload_regressor(chain, q, qd, qdd);
        for a in 0..6 {
            for k in 0..PARAMETERS {
                rows[(a, k)] = y[a][k];
            }
            rows[(a, PARAMETERS + a)] = 1.0;
        }
    }
    if source.torques() {
        for (i, row) in payload_torque_regressor(chain, q, qd, qdd)
            .iter()
            .enumerate()
        {
            for k in 0..PARAMETERS {
                rows[(base_rows + i, k)] = row[k];
            }
        }
    }
    rows
}

/// `m + 0.5 Jzz`: what a combination of the ten is.
pub(super) fn payload_formula(terms: &[(usize, f64)]) -> String {
    terms
        .iter()
        .enumerate()
        .map(|(i, &(k, a))| {
            let name = PAYLOAD_NAMES[k];
            let magnitude = if (a.abs() - 1.0).abs() < 1e-12 {
                String::new()
            } else {
                format!("{} ", a.abs())
            };
            match (i, a < 0.0) {
                (0, false) => format!("{magnitude}{name}"),
                (0, true) => format!("-{magnitude}{name}"),
                (_, false) => format!(" + {magnitude}{name}"),
                (_, true) => format!(" - {magnitude}{name}"),
            }
        })
        .collect()
}

/// What the channels see of the payload: its combinations, and those a sensor offset hides.
pub(super) fn structure(chain: &Chain, source: PayloadSource) -> (BaseParameters, Vec<Confounded>) {
    let n = chain.steps.len();
    let mut random = SplitMix(SEED);
    let per_state = regressor_rows(chain, source, &vec![0.0; n], &vec![0.0; n], &vec![0.0; n]);
    let (height, width) = per_state.shape();
    let mut stacked = DMatrix::zeros(height * STATES, width);
    for s in 0..STATES {
        let mut draw =
            |scale: f64| -> Vec<f64> { (0..n).map(|_| random.uniform(-scale, scale)).collect() };
        let (q, qd, qdd) = (draw(3.1), draw(2.0), draw(5.0));
        stacked
            .view_mut((height * s, 0), (height, width))
            .copy_from(&regressor_rows(chain, source, &q, &qd, &qdd));
    }
    let payload = stacked.columns(0, PARAMETERS).clone_owned();
    let analysis = combinations_of(&payload, 1, 0..PARAMETERS);
    if !source.sensor() {
        return (analysis, Vec::new());
    }
    let kept = analysis.kept();
    let with_offsets = DMatrix::from_fn(stacked.nrows(), 6 + kept.len(), |r, c| {
        if c < 6 {
            stacked[(r, PARAMETERS + c)]
        } else {
            stacked[(r, kept[c - 6])]
        }
    });
    (analysis, confounded_columns(&with_offsets))
}

/// What the file's model reads at a state without the payload: the base wrench, and each
/// joint's torque with its drive.
pub(super) fn file_readings(
    robot: &Robot,
    chain: &Chain,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> ([f64; 6], Vec<f64>) {
    let d = reference(chain, q, qd, qdd);
    let wrench = core::array::from_fn(|a| if a < 3 { d.force[a] } else { d.moment[a - 3] });
    let tau = d
        .joint_torques
        .iter()
        .zip(&robot.joints)
        .enumerate()
        .map(|(i, (t, joint))| t + drive_torque(&joint.drive, &qd[i], &qdd[i]))
        .collect();
    (wrench, tau)
}

/// The sample's wrench and torques as the source needs them (empty where it does not), every
/// value checked against the plausibility limits; an error names sample `index`.
pub(super) fn checked_sample(
    index: usize,
    s: &PayloadSample,
    source: PayloadSource,
    n: usize,
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let mut wrench = Vec::new();
    let mut tau = Vec::new();
    if source.sensor() {
        let reading = s
            .wrench
            .ok_or_else(|| format!("sample {index}: no sensor reading"))?
            .to_array();
        if s.q.len() != n || s.qd.len() != n || s.qdd.len() != n {
            return Err(format!("sample {index} has not {n} joint values"));
        }
        SAMPLE_LIMITS
            .check(s.q, s.qd, s.qdd, &reading)
            .map_err(|why| format!("sample {index}: {why}"))?;
        wrench = reading.to_vec();
    }
    if source.torques() {
        let torques = s
            .tau
            .ok_or_else(|| format!("sample {index}: no joint torques"))?;
        let sample = TorqueSample {
            q: s.q,
            qd: s.qd,
            qdd: s.qdd,
            tau: torques,
        };
        checked(index, &sample, n)?;
        tau = torques.to_vec();
    }
    Ok((wrench, tau))
}

//! A payload's ten parameters (about {N}'s origin, axes of {N}: the layout of
//! `Payload::parameters`) from a log of the robot moving with it, from the joint torques, from
//! the base sensor's readings, or from both: what the file's model (its links, and on the
//! joints its drives) leaves of each reading is the payload's regressor times its parameters,
//! plus the sensor's offset on the base rows. The identification's steps with the payload as
//! the one body:
//!
//! - What the channels can see: their payload regressors stacked over seeded random states
//!   (with the offsets' columns where the sensor is used). A joint's torque is the wrench the
//!   payload puts on the flange projected on that joint's axis (its screw), so a payload is as
//!   visible to the joints as their screws span the six directions of a wrench: six joints or
//!   more away from singular poses see all ten parameters; fewer do not (a planar arm sees m,
//!   m cx, m cy and Jzz, never what acts out of its plane). What no channel sees is named.
//! - The data in each channel's square-root information; the noise of each channel estimated
//!   from what the fit leaves, and iterated; least squares of what this log excites, with
//!   standard deviations.
//! - The payload physically possible (the identification's barrier), with a weak prior towards
//!   nothing carried (spread: the largest mass and offset expected) for what the log leaves
//!   open.

mod rows;

use super::identifiability::{condition_number, identifiable_columns, Confounded, AXES};
use super::least_squares::{noise_of, subset_fit};
use super::square_root::{triangular_factor, AxisFactor};
use super::workflow::line_of;
use super::{constrained, physical, IdentifiedBase, Seen, NOISE_ROUNDS};
use crate::log::Log;
use dh_core::inertia::PARAMETERS;
use dh_core::pseudo_inertia::{project, Vector};
use dh_core::{Payload, Wrench};
use dh_model::base_parameters::BaseParameters;
use dh_model::{Chain, Robot};
use nalgebra::{DMatrix, DVector};
use rows::{checked_sample, file_readings, payload_formula, regressor_rows, structure};

/// The ten parameters as `dh payload` names them, and their units.
pub const PAYLOAD_NAMES: [&str; PARAMETERS] = [
    "m", "m cx", "m cy", "m cz", "Jxx", "Jxy", "Jxz", "Jyy", "Jyz", "Jzz",
];
pub const PAYLOAD_UNITS: [&str; PARAMETERS] = [
    "kg", "kg m", "kg m", "kg m", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "kg m^2", "kg m^2",
];

/// What a payload is fitted from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PayloadSource {
    /// The base sensor's readings fx..mz (with its offset).
    Sensor,
    /// The joint torques tau1..tauN.
    Torques,
    /// Both together.
    Both,
}

impl PayloadSource {
    fn sensor(self) -> bool {
        self != PayloadSource::Torques
    }

    fn torques(self) -> bool {
        self != PayloadSource::Sensor
    }
}

/// One contact-free sample of the robot carrying the payload: the joint state, and the raw
/// sensor reading in {S} and the joint (drive) torques, as the source needs them.
#[derive(Clone, Copy, Debug)]
pub struct PayloadSample<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    pub wrench: Option<Wrench>,
    pub tau: Option<&'a [f64]>,
}

/// How the payload fit runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PayloadOptions {
    pub source: PayloadSource,
    /// The largest payload expected, kg, and its centre of mass's largest offset from {N}, m:
    /// the prior's spread (mass within about `max_mass` of none, first moments within
    /// `max_mass * max_offset`, inertias within `max_mass * max_offset^2`), which matters only
    /// for what the log does not show.
    pub max_mass: f64,
    pub max_offset: f64,
}

impl PayloadOptions {
    pub fn validate(&self) -> Result<(), String> {
        for (name, value) in [("max_mass", self.max_mass), ("max_offset", self.max_offset)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!("`{name}` must be finite and > 0, found {value}"));
            }
        }
        Ok(())
    }
}

/// A channel's figures: its name (`fx`, `tau3`), its noise, and the RMS of what the file's
/// model leaves without the payload (the sensor's offset fitted alone) and with it.
#[derive(Clone, Debug, PartialEq)]
pub struct PayloadChannel {
    pub name: String,
    pub noise: f64,
    pub rms_before: f64,
    pub rms_after: f64,
}

/// The payload found.
#[derive(Clone, Debug)]
pub struct PayloadIdentified {
    /// Physically possible.
    pub payload: Payload,
    /// The combinations of the ten the channels see (each parameter alone on an arm of six
    /// joints or more), with the physical fit (`identified`), least squares and what the data
    /// say of each; `file` is zero (nothing carried).
    pub parameters: Vec<IdentifiedBase>,
    /// Parameters no channel sees at any state: the prior keeps them near none.
    pub unseen: Vec<&'static str>,
    /// One standard deviation of each of the ten where the data fix it alone; `None` where no
    /// channel sees it, where it is seen only in a combination, or where this log does not
    /// excite it.
    pub standard_deviation: [Option<f64>; PARAMETERS],
    /// One standard deviation of the centre of mass, m, each axis of {N} (first order), where
    /// the mass and that first moment are identified.
    pub com_standard_deviation: [Option<f64>; 3],
    /// The sensor's offset found with it, where the sensor is used.
    pub sensor_offset: Option<Wrench>,
    pub channels: Vec<PayloadChannel>,
    pub samples: usize,
    pub condition_number: f64,
    /// Newton steps under the constraint when least squares with the prior was not a
    /// possible body; `None` when it was.
    pub constrained: Option<usize>,
}

/// Identifies the payload `robot` carries on its last link from contact-free samples of it
/// moving (the more joints move, with accelerations, the more of the ten show).
pub fn identify_payload<'a>(
    robot: &Robot,
    samples: impl IntoIterator<Item = PayloadSample<'a>>,
    options: &PayloadOptions,
) -> Result<PayloadIdentified, String> {
    options.validate()?;
    let source = options.source;
    let n = robot.dof();
    let chain = Chain::new(robot);
    let (analysis, confounded) = structure(&chain, source);
    let is_confounded = |j: usize| confounded.iter().any(|c| c.parameter == j);
    let kept = analysis.kept();
    let p = kept.len();
    let offsets = if source.sensor() { 6 } else { 0 };
    let mut names: Vec<String> = Vec::new();
    if source.sensor() {
        names.extend(AXES.iter().map(|a| a.to_lowercase()));
    }
    if source.torques() {
        names.extend((1..=n).map(|i| format!("tau{i}")));
    }
    // Each channel's rows: the offsets' columns, the kept combinations', the target.
    let width = offsets + p + 1;
    let mut channels: Vec<AxisFactor> = names.iter().map(|_| AxisFactor::new(width)).collect();
    let mut count = 0usize;
    for (index, s) in samples.into_iter().enumerate() {
        let (wrench, tau) = checked_sample(index, &s, source, n)?;
        let rows = regressor_rows(&chain, source, s.q, s.qd, s.qdd);
        let (file_wrench, file_tau) = file_readings(robot, &chain, s.q, s.qd, s.qdd);
        let targets = wrench
            .iter()
            .zip(&file_wrench)
            .map(|(r, f)| r - f)
            .chain(tau.iter().zip(&file_tau).map(|(r, f)| r - f));
        for (c, (channel, target)) in channels.iter_mut().zip(targets).enumerate() {
            let offset_columns = (0..offsets).map(|a| rows[(c, PARAMETERS + a)]);
            let payload_columns = kept.iter().map(|&k| rows[(c, k)]);
            channel.push(
                offset_columns
                    .chain(payload_columns)
                    .chain(std::iter::once(target)),
            );
        }
        count += 1;
    }
    if count == 0 {
        return Err("no samples".into());
    }
    for channel in &mut channels {
        channel.flush();
    }
    let channel_count = channels.len();
    let squares =
        |x: &[f64]| -> Vec<f64> { channels.iter().map(|c| c.residual_square(x)).collect() };
    // Without the payload: the sensor's offset fitted alone on each axis.
    let alone: Vec<(f64, f64)> = channels
        .iter()
        .enumerate()
        .map(|(c, channel)| match c < offsets {
            true => channel.offset_alone(),
            false => (0.0, channel.residual_square(&vec![0.0; width - 1])),
        })
        .collect();
    let before: Vec<f64> = alone.iter().map(|a| a.1).collect();
    let rms = |squares: &[f64]| -> Vec<f64> {
        squares.iter().map(|s| (s / count as f64).sqrt()).collect()
    };
    let rms_before = rms(&before);
    let floor = (1e-9 * rms_before.iter().fold(0.0f64, |m, v| m.max(*v))).max(1e-12);
    let weighted = |sigma: &[f64]| -> DMatrix<f64> {
        let k = width;
        let mut stacked = DMatrix::zeros(channel_count * k, width);
        for (c, channel) in channels.iter().enumerate() {
            stacked
                .view_mut((c * k, 0), (k, width))
                .copy_from(&(&channel.r / sigma[c]));
        }
        triangular_factor(&stacked)
    };
    let order: Vec<usize> = (0..offsets)
        .chain((0..p).filter(|&j| !is_confounded(j)).map(|j| offsets + j))
        .collect();
    let fit_with = |sigma: &[f64]| {
        let factor = weighted(sigma);
        let (columns, _) = identifiable_columns(&factor, order.iter().copied());
        let fit = subset_fit(&factor, &columns);
        (factor, columns, fit)
    };
    let mut sigma = noise_of(&before, count, offsets, channel_count, floor);
    for _ in 0..NOISE_ROUNDS {
        let (_, columns, fit) = fit_with(&sigma);
        let next = noise_of(
            &squares(&fit.solution),
            count,
            columns.len(),
            channel_count,
            floor,
        );
        let change = next
            .iter()
            .zip(&sigma)
            .fold(0.0f64, |m, (a, b)| m.max((a / b - 1.0).abs()));
        sigma = next;
        if change < 1e-4 {
            break;
        }
    }
    let (factor, columns, fit) = fit_with(&sigma);

    let (payload, solution) = physical_payload(&factor, &analysis, &confounded, offsets, options)?;
    let found: [f64; PARAMETERS] = payload.parameters();
    let beta: Vec<f64> = analysis.values(&found);
    let sensor_offset: [f64; 6] = core::array::from_fn(|a| {
        if source.sensor() {
            solution.delta[PARAMETERS + a]
        } else {
            0.0
        }
    });
    let x_after: Vec<f64> = sensor_offset[..offsets]
        .iter()
        .copied()
        .chain(beta.iter().copied())
        .collect();
    let rms_after = rms(&squares(&x_after));
    let seen = |j: usize| {
        if let Some(c) = confounded.iter().find(|c| c.parameter == j) {
            return Seen::Confounded {
                offsets: c.axes.clone(),
            };
        }
        match columns.contains(&(offsets + j)) {
            true => Seen::Identified {
                standard_deviation: fit.deviation[offsets + j],
            },
            false => Seen::NotExcited,
        }
    };
    let identified_parameters: Vec<IdentifiedBase> = analysis
        .combinations
        .iter()
        .enumerate()
        .map(|(j, terms)| IdentifiedBase {
            formula: payload_formula(terms),
            file: 0.0,
            identified: beta[j],
            least_squares: fit.solution[offsets + j],
            seen: seen(j),
        })
        .collect();
    // A parameter's own deviation, where it is a combination by itself.
    let alone_column = |k: usize| -> Option<usize> {
        analysis
            .combinations
            .iter()
            .position(|terms| terms.len() == 1 && terms[0].0 == k)
            .filter(|&j| columns.contains(&(offsets + j)))
            .map(|j| offsets + j)
    };
    let standard_deviation = core::array::from_fn(|k| alone_column(k).map(|c| fit.deviation[c]));
    let mass = payload.mass();
    let com = payload.com();
    let com_standard_deviation = core::array::from_fn(|k| {
        let (cm, ch) = (alone_column(0)?, alone_column(k + 1)?);
        if mass <= 0.0 {
            return None;
        }
        let (gm, gh) = (-com[k] / mass, 1.0 / mass);
        let variance = gm * gm * fit.covariance(cm, cm)?
            + 2.0 * gm * gh * fit.covariance(cm, ch)?
            + gh * gh * fit.covariance(ch, ch)?;
        Some(variance.max(0.0).sqrt())
    });
    Ok(PayloadIdentified {
        payload,
        parameters: identified_parameters,
        unseen: analysis.unseen.iter().map(|&k| PAYLOAD_NAMES[k]).collect(),
        standard_deviation,
        com_standard_deviation,
        sensor_offset: source.sensor().then(|| Wrench::from_array(sensor_offset)),
        channels: names
            .into_iter()
            .enumerate()
            .map(|(c, name)| PayloadChannel {
                name,
                noise: sigma[c],
                rms_before: rms_before[c],
                rms_after: rms_after[c],
            })
            .collect(),
        samples: count,
        condition_number: condition_number(&factor, &columns),
        constrained: solution.barrier_steps,
    })
}

/// The payload physically possible, and the offsets, from the weighted factor over the
/// offsets' and the combinations' columns: the ten parameters start from a speck of a body
/// (the barrier needs a strictly possible start), under the weak prior towards none, the
/// confounded combinations held at none.
fn physical_payload(
    factor: &DMatrix<f64>,
    analysis: &BaseParameters,
    confounded: &[Confounded],
    offsets: usize,
    options: &PayloadOptions,
) -> Result<(Payload, constrained::Solution), String> {
    let p = analysis.len();
    let speck_mass = 1e-9 * options.max_mass;
    let speck_radius = 1e-3 * options.max_offset;
    let moment = 0.4 * speck_mass * speck_radius * speck_radius;
    let speck = Vector::from([
        speck_mass, 0.0, 0.0, 0.0, moment, 0.0, 0.0, moment, 0.0, moment,
    ]);
    let unknowns = PARAMETERS + offsets;
    let k_matrix = physical::combination_matrix(analysis, PARAMETERS);
    let mut data = DMatrix::zeros(factor.nrows(), unknowns);
    data.columns_mut(0, PARAMETERS)
        .copy_from(&(factor.columns(offsets, p) * &k_matrix));
    data.columns_mut(PARAMETERS, offsets)
        .copy_from(&factor.columns(0, offsets));
    // The target is what the file leaves; the unknowns are changes from the speck.
    let target = factor.column(factor.ncols() - 1) - data.columns(0, PARAMETERS) * speck;
    let (m, l) = (options.max_mass, options.max_offset);
    let spread = [
        m,
        m * l,
        m * l,
        m * l,
        m * l * l,
        m * l * l,
        m * l * l,
        m * l * l,
        m * l * l,
        m * l * l,
    ];
    let prior = DVector::from_fn(
        unknowns,
        |k, _| if k < PARAMETERS { 1.0 / spread[k] } else { 0.0 },
    );
    let held: Vec<DVector<f64>> = confounded
        .iter()
        .map(|c| physical::combination_row(&k_matrix, c.parameter, unknowns))
        .collect();
    let equalities = DMatrix::from_fn(held.len(), unknowns, |r, c| held[r][c]);
    // Held at none: the speck's share of them.
    let equal_to = DVector::from_iterator(
        held.len(),
        confounded
            .iter()
            .map(|c| -(k_matrix.row(c.parameter) * speck)[0]),
    );
    let solution = constrained::solve(&constrained::Problem {
        data: &data,
        target: &target,
        prior: &prior,
        equalities: &equalities,
        equal_to: &equal_to,
        nominal: &[speck],
        free: &[true],
        nonnegative: &[],
        start: None,
    })?;
    let mut parameters = speck + solution.delta.fixed_rows::<PARAMETERS>(0);
    if !dh_core::pseudo_inertia::physically_possible(&parameters) {
        parameters = project(&parameters);
    }
    let payload = Payload::from_parameters(&parameters.into())
        .map_err(|e| format!("the identified payload is not one: {e}"))?;
    Ok((payload, solution))
}

/// The payload `robot` carries through `log`, from `source` (which the log must have).
pub fn identify_payload_log(
    robot: &Robot,
    log: &Log,
    options: &PayloadOptions,
) -> Result<PayloadIdentified, String> {
    let readings = match options.source.sensor() {
        true => Some(log.wrench_readings()?),
        false => None,
    };
    let tau = match options.source.torques() {
        true => Some(
            log.tau
                .as_ref()
                .ok_or("the log has no joint torques (tau1..tauN columns)")?,
        ),
        false => None,
    };
    let samples = (0..log.t.len()).map(|k| PayloadSample {
        q: &log.q[k],
        qd: &log.qd[k],
        qdd: &log.qdd[k],
        wrench: readings.map(|r| Wrench::from_array(r[k])),
        tau: tau.map(|t| t[k].as_slice()),
    });
    identify_payload(robot, samples, options).map_err(|e| line_of(e, log))
}

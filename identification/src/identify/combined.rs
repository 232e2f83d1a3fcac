//! One parameter vector explaining the base sensor's readings and the joint torques together.
//!
//! The unknowns are theta (every body's ten parameters, then each joint's armature, viscous
//! friction and offset), each joint's Coulomb friction, and the sensor's six offsets. The base
//! rows see the links and the offsets; the joint rows the links and the drives. So the base
//! sees what no joint does (the base link, the first link's parameters but its ZZ, the weight
//! of links whose origin no joint's axis leaves), and the joints what the base never does (the
//! drives, and the split between a link's ZZ and its joint's armature that the joint alone
//! cannot make). The fit follows the single-source fits' steps over both sets of channels,
//! each with its own noise (N and N*m for the axes, N*m or N for the joints):
//!
//! 1. Each sample streamed into both sources' square-root information (`SquareRootData`,
//!    `TorqueData`) over the combinations both see (`structure.rs`).
//! 2. What both cannot see: what a sensor offset still hides (held at the file's, or fixed by
//!    a declared total mass); what this log does not excite apart (held in least squares; in
//!    the robot file left to the prior, or for a drive term held at the file's).
//! 3. Each joint's smoothing searched on its own rows; the noise of each axis and each joint
//!    estimated from what the fit leaves, and iterated; least squares of the identifiable
//!    subset with standard deviations.
//! 4. The robot file: bodies physically possible, drive terms non-negative, the same barrier.

mod fitting;
mod log;
mod structure;

pub use log::{identify_combined_log, CombinedLogIdentification};
pub use structure::SeenAlone;

use super::bodies::{bodies, identified_robot};
use super::identifiability::condition_number;
use super::least_squares::noise_of;
use super::physical::{self, combination_matrix};
use super::square_root::Accumulator;
use super::torques::data::{file_theta, TorqueAccumulator};
use super::torques::{
    coulomb_of, drive_bounds, formula, set_drives, smoothing_candidates, theta_name,
};
use super::{
    confounded_in_words, weakly_identified, BaseFit, IdentifiedBase, IdentifyOptions, Prior,
    Sample, Seen, TorqueFit, TorqueOptions, TorqueSample, PER_LINK,
};
use dh_core::Wrench;
use dh_model::base_parameters::base_parameters;
use dh_model::chain::Chain;
use dh_model::Robot;
use fitting::{held_rows, Fitting, Views};
use structure::structure;

/// One contact-free sample: the joint state, the raw sensor reading in {S} (offset and all)
/// and the joint (drive) torques read at the same instant.
#[derive(Clone, Copy, Debug)]
pub struct CombinedSample<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    pub wrench: Wrench,
    pub tau: &'a [f64],
}

/// How the combined fit runs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CombinedOptions {
    pub prior: Prior,
    /// The sensor's noise per axis (N, N*m); `None`: estimated from what the fit leaves.
    pub sensor_noise: Option<[f64; 6]>,
    /// The torque noise per joint (N*m, N); `None`: estimated from what the fit leaves.
    pub torque_noise: Option<Vec<f64>>,
    /// The robot's total mass, kg, where it is known (weighed): what a sensor offset still
    /// hides of the weight is then fixed by it.
    pub total_mass: Option<f64>,
}

impl CombinedOptions {
    pub fn validate(&self, joints: usize) -> Result<(), String> {
        IdentifyOptions {
            prior: self.prior,
            noise: self.sensor_noise,
            total_mass: self.total_mass,
        }
        .validate()?;
        TorqueOptions {
            prior: self.prior,
            noise: self.torque_noise.clone(),
        }
        .validate(joints)
    }
}

/// A fit as each source sees it: the base parameters and offsets of the sensor's fit, the
/// combinations and Coulomb frictions of the torques' (so `prediction_rms` and
/// `torque_prediction_rms` predict with it).
#[derive(Clone, Debug, PartialEq)]
pub struct CombinedFit {
    pub sensor: BaseFit,
    pub torques: TorqueFit,
}

/// The result: the robot with identified links and drives, and the sensor offset found with
/// them.
#[derive(Clone, Debug)]
pub struct CombinedIdentified {
    pub robot: Robot,
    pub sensor_offset: Wrench,
    /// The offset fitted alone with the file's model (the mean residual).
    pub file_offset: Wrench,
    /// RMS per axis of `raw - offset - base_wrench` over the samples: the file's model (the
    /// offset fitted alone), the identified robot, plain least squares.
    pub sensor_rms_before: [f64; 6],
    pub sensor_rms_after: [f64; 6],
    pub sensor_rms_least_squares: [f64; 6],
    /// RMS per joint of `tau - predicted`: the same three.
    pub torque_rms_before: Vec<f64>,
    pub torque_rms_after: Vec<f64>,
    pub torque_rms_least_squares: Vec<f64>,
    /// The file's model (its offset fitted alone), the identified robot, and unconstrained least
    /// squares of the identifiable subset (the rest at the file's values).
    pub file: CombinedFit,
    pub identified: CombinedFit,
    pub least_squares: CombinedFit,
    /// The noise that weighs the rows: per axis, per joint (estimated, or as given).
    pub sensor_noise: [f64; 6],
    pub torque_noise: Vec<f64>,
    pub samples: usize,
    /// Joints whose link is massless in the file and stays so.
    pub massless: Vec<String>,
    /// What both see: each combination of link parameters and linear drive terms, then each
    /// joint's Coulomb friction (`coulomb3`).
    pub parameters: Vec<IdentifiedBase>,
    /// Per combination (not the Coulomb frictions, which only the joints see): whether either
    /// source alone would fix it.
    pub alone: Vec<SeenAlone>,
    /// Full parameters neither source sees: they keep the file's values.
    pub unseen: Vec<String>,
    /// Condition number of the identifiable subset's weighted regressor (with the offsets),
    /// columns scaled to unit norm.
    pub condition_number: f64,
    /// Newton steps under the constraints, when the least-squares solution with the prior
    /// broke one; `None` when it broke none.
    pub constrained: Option<usize>,
}

impl CombinedIdentified {
    /// Confounded combinations in plain words.
    pub fn confounded(&self) -> Vec<String> {
        confounded_in_words(&self.parameters, self.robot.dof() + 1)
    }

    /// Identified combinations that neither source alone could fix: what the two together add.
    pub fn only_with_both(&self) -> Vec<&IdentifiedBase> {
        self.parameters
            .iter()
            .zip(&self.alone)
            .filter(|(p, a)| p.standard_deviation().is_some() && !a.sensor && !a.torques)
            .map(|(p, _)| p)
            .collect()
    }

    /// Identified parameters the data fix to worse than 10 %.
    pub fn weakly_identified(&self) -> Vec<&IdentifiedBase> {
        weakly_identified(&self.parameters)
    }
}

/// Identifies every body's inertial parameters, every joint's drive and the sensor's offset
/// from contact-free samples of both the sensor and the joint torques: one parameter vector
/// that explains both.
pub fn identify_combined<'a>(
    robot: &Robot,
    samples: impl IntoIterator<Item = CombinedSample<'a>>,
    options: &CombinedOptions,
) -> Result<CombinedIdentified, String> {
    let n = robot.dof();
    options.validate(n)?;
    let chain = Chain::without_regrouping(robot);
    let structure = structure(&chain);
    let analysis = &structure.analysis;
    let bodies_count = n + 1;
    let theta_file = file_theta(robot, &chain);
    let theta_count = theta_file.len();
    let beta_file = analysis.values(&theta_file);
    let kept = analysis.kept();
    let p = kept.len();
    let coulomb_file = coulomb_of(robot);
    let candidates = smoothing_candidates(robot);
    let smoothing_file: Vec<f64> = candidates.iter().map(|c| c[0]).collect();
    let mut base_rows = Accumulator::new(&chain, &kept, &beta_file);
    let mut joint_rows = TorqueAccumulator::new(&chain, &kept, &beta_file, candidates);
    for (index, s) in samples.into_iter().enumerate() {
        let (q, qd, qdd) = (s.q, s.qd, s.qdd);
        base_rows.push(
            index,
            &Sample {
                q,
                qd,
                qdd,
                wrench: s.wrench,
            },
        )?;
        joint_rows.push(
            index,
            &TorqueSample {
                q,
                qd,
                qdd,
                tau: s.tau,
            },
        )?;
    }
    let (sensor_data, torque_data) = (base_rows.finish()?, joint_rows.finish()?);
    let count = sensor_data.count;
    let rms = |squares: &[f64]| -> Vec<f64> {
        squares.iter().map(|s| (s / count as f64).sqrt()).collect()
    };
    // The file's model: the offset fitted alone; its Coulomb friction at its own smoothing.
    let alone: Vec<(f64, f64)> = sensor_data.axes.iter().map(|a| a.offset_alone()).collect();
    let file_offset: [f64; 6] = core::array::from_fn(|a| alone[a].0);
    let axes_before: [f64; 6] = core::array::from_fn(|a| alone[a].1);
    let zero = vec![0.0; p];
    let joints_before: Vec<f64> = (0..n)
        .map(|i| torque_data.residual_square(i, &zero, coulomb_file[i], 0))
        .collect();
    let sensor_rms_before: [f64; 6] = core::array::from_fn(|a| rms(&axes_before)[a]);
    let torque_rms_before = rms(&joints_before);
    let floor = |before: &[f64]| (1e-9 * before.iter().fold(0.0f64, |m, v| m.max(*v))).max(1e-12);
    let floors = (floor(&sensor_rms_before), floor(&torque_rms_before));
    let mut held = vec![false; p];
    for c in &structure.confounded {
        held[c.parameter] = true;
    }
    let drive_first: Vec<usize> = (0..p)
        .filter(|&j| kept[j] >= PER_LINK * bodies_count)
        .collect();
    let choice = torque_data.search_smoothing();
    let fitting = Fitting {
        sensor: &sensor_data,
        torques: &torque_data,
        coulomb_file: &coulomb_file,
        held: &held,
        drive_first: &drive_first,
        choice: &choice,
    };
    let channels = 6 + n;
    let mut sigma = (
        options.sensor_noise.unwrap_or_else(|| {
            let noise = noise_of(&axes_before, count, 6 + n, channels, floors.0);
            core::array::from_fn(|a| noise[a])
        }),
        options
            .torque_noise
            .clone()
            .unwrap_or_else(|| noise_of(&joints_before, count, 6 + n, channels, floors.1)),
    );
    let estimate = (
        options.sensor_noise.is_none(),
        options.torque_noise.is_none(),
    );
    if estimate.0 || estimate.1 {
        fitting.iterate_noise(&mut sigma, floors, estimate);
    }
    let (factor, columns, fit) = fitting.identifiable((&sigma.0, &sigma.1));
    let smoothing: Vec<f64> = (0..n)
        .map(|i| torque_data.candidates[i][choice[i]])
        .collect();
    let views = Views {
        analysis,
        k_matrix: combination_matrix(analysis, theta_count),
        theta_file: &theta_file,
        sensor: base_parameters(robot),
        torques: super::torques::data::torque_parameters(&chain),
    };
    let ls_offset: [f64; 6] = core::array::from_fn(|a| fit.solution[a]);
    let ls_coulomb: Vec<f64> = (0..n)
        .map(|i| coulomb_file[i] + fit.solution[6 + p + i])
        .collect();
    let least_squares =
        views.of_change(&fit.solution[6..6 + p], ls_offset, &ls_coulomb, &smoothing)?;
    let (ls_axes, ls_joints) = fitting.squares(&fit.solution);

    // The robot file. Drive terms and Coulomb frictions the log does not excite have no
    // prior to decide them: held at the file's.
    let bodies = bodies(&chain);
    let fixed: Vec<bool> = bodies.iter().map(|b| b.mass == 0.0).collect();
    let mut held_drives: Vec<usize> = drive_first
        .iter()
        .filter(|&&j| !columns.contains(&(6 + j)))
        .map(|&j| kept[j])
        .collect();
    held_drives.extend(
        (0..n)
            .filter(|i| !columns.contains(&(6 + p + i)))
            .map(|i| theta_count + i),
    );
    let unknowns = theta_count + n + 6;
    let held_rows = held_rows(
        analysis,
        &structure.confounded,
        &held_drives,
        options.total_mass,
        &bodies,
        unknowns,
        theta_count,
    );
    let direct: Vec<usize> = (6 + p..6 + p + n).chain(0..6).collect();
    let solution = physical::solve(&physical::Inputs {
        factor: &factor,
        analysis,
        combinations_at: 6,
        direct: &direct,
        theta_file: &theta_file,
        bodies: &bodies,
        fixed: &fixed,
        prior: &options.prior,
        held: &held_rows,
        nonnegative: &drive_bounds(&theta_file, &coulomb_file, bodies_count),
        links_scaled: physical::links_scaled(options.total_mass, &bodies),
    })?;
    let theta: Vec<f64> = (0..theta_count)
        .map(|k| theta_file[k] + solution.delta[k])
        .collect();
    let coulomb: Vec<f64> = (0..n)
        .map(|i| (coulomb_file[i] + solution.delta[theta_count + i]).max(0.0))
        .collect();
    let sensor_offset: [f64; 6] = core::array::from_fn(|a| solution.delta[theta_count + n + a]);
    let (mut identified_robot, massless) =
        identified_robot(robot, &theta[..PER_LINK * bodies_count], &fixed)?;
    set_drives(&mut identified_robot, &theta, &coulomb, &smoothing);
    // The identified robot's own theta (the drive terms as written, clamped).
    let theta_written = file_theta(
        &identified_robot,
        &Chain::without_regrouping(&identified_robot),
    );
    let beta_identified = analysis.values(&theta_written);
    let delta_identified: Vec<f64> = beta_identified
        .iter()
        .zip(&beta_file)
        .map(|(b, f)| b - f)
        .collect();
    let joints_after: Vec<f64> = (0..n)
        .map(|i| torque_data.residual_square(i, &delta_identified, coulomb[i], choice[i]))
        .collect();
    let seen = |column: usize, j: Option<usize>| {
        if let Some(c) = j.and_then(|j| structure.confounded.iter().find(|c| c.parameter == j)) {
            return Seen::Confounded {
                offsets: c.axes.clone(),
            };
        }
        match columns.contains(&column) {
            true => Seen::Identified {
                standard_deviation: fit.deviation[column],
            },
            false => Seen::NotExcited,
        }
    };
    let least_squares_beta: Vec<f64> = (0..p).map(|j| beta_file[j] + fit.solution[6 + j]).collect();
    let mut parameters: Vec<IdentifiedBase> = analysis
        .combinations
        .iter()
        .enumerate()
        .map(|(j, terms)| IdentifiedBase {
            formula: formula(terms, bodies_count),
            file: beta_file[j],
            identified: beta_identified[j],
            least_squares: least_squares_beta[j],
            seen: seen(6 + j, Some(j)),
        })
        .collect();
    parameters.extend((0..n).map(|i| IdentifiedBase {
        formula: format!("coulomb{}", i + 1),
        file: coulomb_file[i],
        identified: coulomb[i],
        least_squares: ls_coulomb[i],
        seen: seen(6 + p + i, None),
    }));
    let file = views.of_theta(&theta_file, file_offset, &coulomb_file, &smoothing_file);
    Ok(CombinedIdentified {
        sensor_offset: Wrench::from_array(sensor_offset),
        file_offset: Wrench::from_array(file_offset),
        sensor_rms_before,
        sensor_rms_after: sensor_data.rms(&sensor_offset, &delta_identified),
        sensor_rms_least_squares: core::array::from_fn(|a| rms(&ls_axes)[a]),
        torque_rms_before,
        torque_rms_after: rms(&joints_after),
        torque_rms_least_squares: rms(&ls_joints),
        identified: views.of_theta(&theta_written, sensor_offset, &coulomb, &smoothing),
        file,
        least_squares,
        robot: identified_robot,
        sensor_noise: sigma.0,
        torque_noise: sigma.1,
        samples: count,
        massless,
        parameters,
        alone: structure.alone.clone(),
        unseen: analysis
            .unseen
            .iter()
            .map(|&k| theta_name(k, bodies_count))
            .collect(),
        condition_number: condition_number(&factor, &columns),
        constrained: solution.barrier_steps,
    })
}

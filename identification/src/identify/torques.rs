//! Inertial parameters and drive terms identified from the joint (drive) torques.
//!
//! Each joint's torque is its links' dynamics plus its drive's armature and friction:
//! `tau = Y(q, qd, qdd) pi + armature qdd + viscous qd + coulomb tanh(qd / smoothing) + offset`,
//! linear in everything but the smoothing (`data.rs`). The fit follows the sensor path's steps
//! with the joints as the channels:
//!
//! 1. The data, streamed into each joint's square-root information, what the file's model
//!    leaves of the torque as the target; each joint's Coulomb column for every smoothing
//!    candidate, so that the search needs no second pass.
//! 2. Each joint's smoothing by a one-dimensional search over the candidates: the lowest
//!    residual of least squares over that joint's rows.
//! 3. Each joint weighed by its noise, estimated from what the fit leaves and iterated; what
//!    the log does not excite apart is held in least squares, and in the robot file left to
//!    the prior (links) or held at the file's value (drive terms, which have no prior).
//! 4. The robot file: bodies under the prior and the pseudo-inertia constraint, armature,
//!    viscous and Coulomb friction non-negative (the same barrier, scalar terms), no prior on
//!    the drive terms (the file's are often absent, and the torques see them well).

pub(super) mod data;
mod log;

pub use data::{TorqueSample, SMOOTHING_GRID};
pub use log::{identify_torque_log, TorqueLogIdentification};

use super::bodies::{bodies, identified_robot};
use super::least_squares::{noise_of, subset_fit, SubsetFit};
use super::physical::{self, unit_row};
use super::{IdentifiedBase, Prior, Seen, NOISE_ROUNDS, PER_LINK};
use data::{drive_index, file_theta, torque_parameters, TorqueData, LINEAR_DRIVE_TERMS};
use dh_model::base_parameters::full_name;
use dh_model::chain::Chain;
use dh_model::{Friction, Robot};
use nalgebra::DMatrix;

/// How the torque fit runs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TorqueOptions {
    pub prior: Prior,
    /// The torque noise per joint (N*m, N); `None`: estimated from what the fit leaves.
    pub noise: Option<Vec<f64>>,
}

impl TorqueOptions {
    pub fn validate(&self, joints: usize) -> Result<(), String> {
        self.prior.validate()?;
        if let Some(noise) = &self.noise {
            if noise.len() != joints {
                return Err(format!(
                    "the torque noise needs one value per joint ({joints}), found {}",
                    noise.len()
                ));
            }
            if let Some(v) = noise.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(format!(
                    "the torque noise must be finite and > 0, found {v}"
                ));
            }
        }
        Ok(())
    }
}

/// A fit as the joints see it: the combinations of theta (links and linear drive terms), and
/// each joint's Coulomb friction with its smoothing.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueFit {
    pub beta: Vec<f64>,
    pub coulomb: Vec<f64>,
    pub smoothing: Vec<f64>,
}

/// The result: the robot with identified links and drives.
#[derive(Clone, Debug)]
pub struct TorqueIdentified {
    pub robot: Robot,
    /// RMS per joint of `tau - predicted` over the samples: the file's model, the identified
    /// robot, and plain least squares.
    pub rms_before: Vec<f64>,
    pub rms_after: Vec<f64>,
    pub rms_least_squares: Vec<f64>,
    pub file: TorqueFit,
    pub identified: TorqueFit,
    /// Unconstrained least squares of the identifiable subset, the rest at the file's values.
    pub least_squares: TorqueFit,
    /// The noise per joint that weighs the rows (estimated, or as given).
    pub noise: Vec<f64>,
    pub samples: usize,
    /// Joints whose link is massless in the file and stays so.
    pub massless: Vec<String>,
    /// What the torques see: each combination of link parameters and linear drive terms, then
    /// each joint's Coulomb friction (`coulomb3`).
    pub parameters: Vec<IdentifiedBase>,
    /// Full parameters the joints do not see at all (the base link's, some of the first
    /// link's): they keep the file's values.
    pub unseen: Vec<String>,
    /// Condition number of the identifiable subset's weighted regressor, columns scaled to unit
    /// norm.
    pub condition_number: f64,
    /// Newton steps under the constraints, when the least-squares solution with the prior
    /// broke one; `None` when it broke none.
    pub constrained: Option<usize>,
}

/// `M3`, `armature2`: a column of theta.
pub(super) fn theta_name(index: usize, bodies: usize) -> String {
    let drives = PER_LINK * bodies;
    if index < drives {
        full_name(index)
    } else {
        let k = index - drives;
        let joint = k / LINEAR_DRIVE_TERMS.len() + 1;
        format!(
            "{}{joint}",
            LINEAR_DRIVE_TERMS[k % LINEAR_DRIVE_TERMS.len()]
        )
    }
}

/// `armature1 + ZZ1`: what a combination of theta is.
pub(super) fn formula(terms: &[(usize, f64)], bodies: usize) -> String {
    let mut text = String::new();
    for (i, &(k, a)) in terms.iter().enumerate() {
        let name = theta_name(k, bodies);
        let (sign, magnitude) = if a < 0.0 { ("-", -a) } else { ("+", a) };
        let factor = if magnitude == 1.0 {
            String::new()
        } else {
            format!("{} ", round_for_names(magnitude))
        };
        if i == 0 {
            text = format!("{}{factor}{name}", if a < 0.0 { "-" } else { "" });
        } else {
            text += &format!(" {sign} {factor}{name}");
        }
    }
    text
}

fn round_for_names(v: f64) -> String {
    let text = format!("{v:.6}");
    text.trim_end_matches('0').trim_end_matches('.').to_owned()
}

/// What the fit works with at each step.
struct Fitting<'a> {
    data: &'a TorqueData,
    coulomb_file: &'a [f64],
}

impl Fitting<'_> {
    /// The weighted factor, the identifiable columns (Coulomb and drive terms offered first)
    /// and their least-squares fit.
    fn identifiable(
        &self,
        sigma: &[f64],
        choice: &[usize],
        drive_first: &[usize],
    ) -> (DMatrix<f64>, Vec<usize>, SubsetFit) {
        let factor = self.data.weighted(sigma, choice, self.coulomb_file);
        let (p, n) = (self.data.base, self.coulomb_file.len());
        let order = (p..p + n)
            .chain(drive_first.iter().copied())
            .chain((0..p).filter(|j| !drive_first.contains(j)));
        let (columns, _) = super::identifiability::identifiable_columns(&factor, order);
        let fit = subset_fit(&factor, &columns);
        (factor, columns, fit)
    }

    /// Residual squares per joint of a least-squares solution over the factor's columns.
    fn squares(&self, solution: &[f64], choice: &[usize]) -> Vec<f64> {
        let p = self.data.base;
        (0..self.coulomb_file.len())
            .map(|i| {
                let coulomb = self.coulomb_file[i] + solution[p + i];
                self.data
                    .residual_square(i, &solution[..p], coulomb, choice[i])
            })
            .collect()
    }

    /// Noise re-estimated from the identifiable fit until it settles.
    fn iterate_noise(
        &self,
        sigma: &mut Vec<f64>,
        choice: &[usize],
        drive_first: &[usize],
        floor: f64,
    ) {
        for _ in 0..NOISE_ROUNDS {
            let (_, columns, fit) = self.identifiable(sigma, choice, drive_first);
            let squares = self.squares(&fit.solution, choice);
            let next = noise_of(
                &squares,
                self.data.count,
                columns.len(),
                squares.len(),
                floor,
            );
            let change = next
                .iter()
                .zip(sigma.iter())
                .fold(0.0f64, |m, (a, b)| m.max((a / b - 1.0).abs()));
            *sigma = next;
            if change < 1e-4 {
                break;
            }
        }
    }
}

/// Each joint's Coulomb friction in `robot`.
pub(super) fn coulomb_of(robot: &Robot) -> Vec<f64> {
    robot
        .joints
        .iter()
        .map(|j| j.drive.friction.coulomb)
        .collect()
}

/// Each joint's smoothing candidates: the file's (a robot built in code may lack a usable one,
/// a file's is always > 0), then [`SMOOTHING_GRID`].
pub(super) fn smoothing_candidates(robot: &Robot) -> Vec<Vec<f64>> {
    let usable = |s: f64| {
        if s.is_finite() && s > 0.0 {
            s
        } else {
            Friction::SMOOTHING
        }
    };
    robot
        .joints
        .iter()
        .map(|j| {
            std::iter::once(usable(j.drive.friction.smoothing))
                .chain(SMOOTHING_GRID)
                .collect()
        })
        .collect()
}

/// Writes the identified drives into `robot`: each joint's linear terms from theta (armature
/// and viscous friction clamped to the law's >= 0, the barrier's hair below it), its Coulomb
/// friction and smoothing.
pub(super) fn set_drives(robot: &mut Robot, theta: &[f64], coulomb: &[f64], smoothing: &[f64]) {
    let bodies = robot.dof() + 1;
    for (i, joint) in robot.joints.iter_mut().enumerate() {
        let linear = |term: usize| theta[drive_index(bodies, i, term)];
        joint.drive.armature = linear(0).max(0.0);
        joint.drive.friction.viscous = linear(1).max(0.0);
        joint.drive.friction.offset = linear(2);
        joint.drive.friction.coulomb = coulomb[i];
        joint.drive.friction.smoothing = smoothing[i];
    }
}

/// The drive terms that must stay >= 0, with their file values: each joint's armature and
/// viscous friction in theta, and its Coulomb friction (the unknowns after theta).
pub(super) fn drive_bounds(
    theta_file: &[f64],
    coulomb_file: &[f64],
    bodies: usize,
) -> Vec<(usize, f64)> {
    let mut bounds = Vec::new();
    for (i, &coulomb) in coulomb_file.iter().enumerate() {
        for term in [0, 1] {
            let k = drive_index(bodies, i, term);
            bounds.push((k, theta_file[k]));
        }
        bounds.push((theta_file.len() + i, coulomb));
    }
    bounds
}

/// Identifies every body's inertial parameters and every joint's drive (armature, viscous and
/// Coulomb friction with its smoothing, offset) from contact-free joint torques.
pub fn identify_torques<'a>(
    robot: &Robot,
    samples: impl IntoIterator<Item = TorqueSample<'a>>,
    options: &TorqueOptions,
) -> Result<TorqueIdentified, String> {
    let n = robot.dof();
    options.validate(n)?;
    let chain = Chain::without_regrouping(robot);
    let analysis = torque_parameters(&chain);
    let bodies_count = n + 1;
    let theta_file = file_theta(robot, &chain);
    let beta_file = analysis.values(&theta_file);
    let kept = analysis.kept();
    let p = kept.len();
    let coulomb_file = coulomb_of(robot);
    let data = TorqueData::accumulate(
        &chain,
        &kept,
        &beta_file,
        smoothing_candidates(robot),
        samples,
    )?;
    let count = data.count;
    let fitting = Fitting {
        data: &data,
        coulomb_file: &coulomb_file,
    };
    // The file's model: no change, its Coulomb friction at its own smoothing.
    let zero = vec![0.0; p];
    let before: Vec<f64> = (0..n)
        .map(|i| data.residual_square(i, &zero, coulomb_file[i], 0))
        .collect();
    let rms = |squares: &[f64]| -> Vec<f64> {
        squares.iter().map(|s| (s / count as f64).sqrt()).collect()
    };
    let rms_before = rms(&before);
    let floor = (1e-9 * rms_before.iter().fold(0.0f64, |m, v| m.max(*v))).max(1e-12);
    // Linear drive terms among the combinations: offered before the links' parameters.
    let drive_first: Vec<usize> = (0..p)
        .filter(|&j| kept[j] >= PER_LINK * bodies_count)
        .collect();
    let mut sigma = options
        .noise
        .clone()
        .unwrap_or_else(|| noise_of(&before, count, n, n, floor));
    let choice = data.search_smoothing();
    if options.noise.is_none() {
        fitting.iterate_noise(&mut sigma, &choice, &drive_first, floor);
    }
    let (factor, columns, fit) = fitting.identifiable(&sigma, &choice, &drive_first);
    let smoothing: Vec<f64> = (0..n).map(|i| data.candidates[i][choice[i]]).collect();
    let least_squares = TorqueFit {
        beta: (0..p).map(|j| beta_file[j] + fit.solution[j]).collect(),
        coulomb: (0..n)
            .map(|i| coulomb_file[i] + fit.solution[p + i])
            .collect(),
        smoothing: smoothing.clone(),
    };
    let rms_least_squares = rms(&fitting.squares(&fit.solution, &choice));

    let bodies = bodies(&chain);
    let fixed: Vec<bool> = bodies.iter().map(|b| b.mass == 0.0).collect();
    // Drive terms the log does not excite have no prior to decide them: held at the file's.
    let theta_count = theta_file.len();
    let mut held_drives: Vec<usize> = (0..p)
        .filter(|j| drive_first.contains(j) && !columns.contains(j))
        .map(|j| kept[j])
        .collect();
    held_drives.extend(
        (0..n)
            .filter(|i| !columns.contains(&(p + i)))
            .map(|i| theta_count + i),
    );
    let unknowns = theta_count + n;
    let held: Vec<_> = held_drives
        .iter()
        .map(|&k| (unit_row(unknowns, k), 0.0))
        .collect();
    let direct: Vec<usize> = (p..p + n).collect();
    let solution = physical::solve(&physical::Inputs {
        factor: &factor,
        analysis: &analysis,
        combinations_at: 0,
        direct: &direct,
        theta_file: &theta_file,
        bodies: &bodies,
        fixed: &fixed,
        prior: &options.prior,
        held: &held,
        nonnegative: &drive_bounds(&theta_file, &coulomb_file, bodies_count),
        links_scaled: None,
    })?;
    let theta: Vec<f64> = (0..theta_count)
        .map(|k| theta_file[k] + solution.delta[k])
        .collect();
    let coulomb: Vec<f64> = (0..n)
        .map(|i| (coulomb_file[i] + solution.delta[theta_count + i]).max(0.0))
        .collect();
    let links = &theta[..PER_LINK * bodies_count];
    let (mut identified_robot, massless) = identified_robot(robot, links, &fixed)?;
    set_drives(&mut identified_robot, &theta, &coulomb, &smoothing);
    // The identified robot's own theta (the drive terms as written, clamped).
    let theta_written = file_theta(
        &identified_robot,
        &Chain::without_regrouping(&identified_robot),
    );
    let beta_identified = analysis.values(&theta_written);
    let identified = TorqueFit {
        beta: beta_identified.clone(),
        coulomb: coulomb.clone(),
        smoothing: smoothing.clone(),
    };
    let delta_identified: Vec<f64> = beta_identified
        .iter()
        .zip(&beta_file)
        .map(|(b, f)| b - f)
        .collect();
    let after: Vec<f64> = (0..n)
        .map(|i| data.residual_square(i, &delta_identified, coulomb[i], choice[i]))
        .collect();
    let seen = |column: usize| match columns.contains(&column) {
        true => Seen::Identified {
            standard_deviation: fit.deviation[column],
        },
        false => Seen::NotExcited,
    };
    let mut parameters: Vec<IdentifiedBase> = analysis
        .combinations
        .iter()
        .enumerate()
        .map(|(j, terms)| IdentifiedBase {
            formula: formula(terms, bodies_count),
            file: beta_file[j],
            identified: beta_identified[j],
            least_squares: least_squares.beta[j],
            seen: seen(j),
        })
        .collect();
    parameters.extend((0..n).map(|i| IdentifiedBase {
        formula: format!("coulomb{}", i + 1),
        file: coulomb_file[i],
        identified: coulomb[i],
        least_squares: least_squares.coulomb[i],
        seen: seen(p + i),
    }));
    Ok(TorqueIdentified {
        robot: identified_robot,
        rms_before,
        rms_after: rms(&after),
        rms_least_squares,
        file: TorqueFit {
            beta: beta_file,
            coulomb: coulomb_file,
            smoothing: data.candidates.iter().map(|c| c[0]).collect(),
        },
        identified,
        least_squares,
        noise: sigma,
        samples: count,
        massless,
        parameters,
        unseen: analysis
            .unseen
            .iter()
            .map(|&k| theta_name(k, bodies_count))
            .collect(),
        condition_number: super::identifiability::condition_number(&factor, &columns),
        constrained: solution.barrier_steps,
    })
}

/// RMS per joint of each fit's residual, `tau - predicted`, over `samples` (one pass): how
/// well each predicts torques it was not fitted to.
pub fn torque_prediction_rms<'a>(
    robot: &Robot,
    samples: impl IntoIterator<Item = TorqueSample<'a>>,
    fits: &[&TorqueFit],
) -> Result<Vec<Vec<f64>>, String> {
    let n = robot.dof();
    let chain = Chain::without_regrouping(robot);
    let analysis = torque_parameters(&chain);
    let kept = analysis.kept();
    for fit in fits {
        if fit.beta.len() != kept.len() || fit.coulomb.len() != n || fit.smoothing.len() != n {
            return Err(format!(
                "a fit of {} combinations and {} joints for a robot with {} and {n}",
                fit.beta.len(),
                fit.coulomb.len(),
                kept.len()
            ));
        }
    }
    let mut squares = vec![vec![0.0; n]; fits.len()];
    let mut count = 0usize;
    for (index, sample) in samples.into_iter().enumerate() {
        data::checked(index, &sample, n)?;
        let e = data::extended_regressor(&chain, sample.q, sample.qd, sample.qdd);
        for (fit, sums) in fits.iter().zip(&mut squares) {
            for (i, sum) in sums.iter_mut().enumerate() {
                let linear: f64 = kept
                    .iter()
                    .zip(&fit.beta)
                    .map(|(&c, b)| e[(i, c)] * b)
                    .sum();
                let turn = fit.coulomb[i] * (sample.qd[i] / fit.smoothing[i]).tanh();
                let residual = sample.tau[i] - linear - turn;
                *sum += residual * residual;
            }
        }
        count += 1;
    }
    if count == 0 {
        return Err("no samples".into());
    }
    Ok(squares
        .into_iter()
        .map(|s| s.into_iter().map(|v| (v / count as f64).sqrt()).collect())
        .collect())
}

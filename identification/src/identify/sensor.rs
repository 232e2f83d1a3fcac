//! Inertial parameters identified from contact-free readings of the base sensor.
//!
//! The base wrench is linear in every body's mass m, first moment MS = m c and inertia J about
//! its frame's origin (the form the recursion uses): W(q, qd, qdd) pi = W_B beta, with beta the
//! base parameters (`base_parameters`), the combinations the sensor sees. The readings add a
//! constant offset. The fit runs in the four steps of the module's root, with the six axes as
//! the channels.

use super::bodies::{bodies, identified_robot};
use super::identifiability::{self, confounded_with_offset};
use super::least_squares::{noise_of, subset_fit, SubsetFit};
use super::physical::{self, combination_matrix, combination_row};
use super::square_root::SquareRootData;
use super::{
    confounded_in_words, is_total_mass, weakly_identified, IdentifiedBase, Prior, Seen,
    NOISE_ROUNDS,
};
use dh_core::Wrench;
use dh_model::base_parameters::{base_parameters, full_name, full_parameters};
use dh_model::chain::Chain;
use dh_model::Robot;
use nalgebra::DMatrix;

/// One contact-free sample: the joint state and the raw sensor reading in {S} (offset and all).
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    pub wrench: Wrench,
}

/// How the fit runs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IdentifyOptions {
    pub prior: Prior,
    /// The sensor's noise per axis (N, N*m); `None`: estimated from what the fit leaves.
    pub noise: Option<[f64; 6]>,
    /// The robot's total mass, kg, where it is known (weighed): the base sensor cannot tell
    /// it from an Fz offset, so without it the file's is kept.
    pub total_mass: Option<f64>,
}

impl IdentifyOptions {
    pub fn validate(&self) -> Result<(), String> {
        self.prior.validate()?;
        if let Some(noise) = self.noise {
            if let Some(v) = noise.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(format!(
                    "the sensor noise must be finite and > 0, found {v}"
                ));
            }
        }
        if let Some(m) = self.total_mass {
            if !(m.is_finite() && m > 0.0 && m < 1e7) {
                return Err(format!(
                    "the total mass must be within 0 and 1e7 kg, found {m}"
                ));
            }
        }
        Ok(())
    }
}

/// A fit as the base sees it: the base parameters and the sensor offset.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseFit {
    pub beta: Vec<f64>,
    pub offset: [f64; 6],
}

/// The result: the robot with identified links, and the sensor offset found with them.
#[derive(Clone, Debug)]
pub struct Identified {
    pub robot: Robot,
    /// Constant offset of the sensor.
    pub sensor_offset: Wrench,
    /// The offset fitted alone with the file's model (the mean residual; `rms_before` uses it).
    pub file_offset: Wrench,
    /// RMS per axis (`[fx, fy, fz, mx, my, mz]`) of `raw - offset - base_wrench` over the
    /// samples: the file's model (the offset fitted alone), the identified robot, and the
    /// plain least-squares fit.
    pub rms_before: [f64; 6],
    pub rms_after: [f64; 6],
    pub rms_least_squares: [f64; 6],
    /// Unconstrained least squares of the identifiable subset on the same rows, the rest at
    /// the file's values: what the data allow, with no prior and bodies that may be impossible.
    pub least_squares: BaseFit,
    /// The noise per axis that weighs the rows (estimated, or as given).
    pub noise: [f64; 6],
    pub samples: usize,
    /// Joints whose link is massless in the file and stays so (the base cannot weigh what is
    /// not there).
    pub massless: Vec<String>,
    /// The base parameters: the combinations the sensor sees, file and identified values.
    pub base: Vec<IdentifiedBase>,
    /// Full parameters the sensor does not see at all: they keep the file's values.
    pub unseen: Vec<String>,
    /// Condition number of the identifiable subset's weighted regressor (with the offsets),
    /// columns scaled to unit norm (1 is ideal).
    pub condition_number: f64,
    /// Newton steps under the constraint, when the least-squares solution with the prior had
    /// a physically impossible body; `None` when it had none.
    pub constrained: Option<usize>,
}

impl Identified {
    /// Identified base parameters the data fix to worse than 10 % (one standard deviation):
    /// weakly excited; the prior has a say in them.
    pub fn weakly_identified(&self) -> Vec<&IdentifiedBase> {
        weakly_identified(&self.base)
    }

    /// Base parameters the data do not fix (confounded, or not excited by this log).
    pub fn held(&self) -> impl Iterator<Item = &IdentifiedBase> {
        self.base
            .iter()
            .filter(|b| b.standard_deviation().is_none())
    }

    /// Confounded combinations in plain words: "total mass and the Fz offset: only their sum
    /// is seen; the file's total mass is kept".
    pub fn confounded(&self) -> Vec<String> {
        confounded_in_words(&self.base, self.robot.dof() + 1)
    }

    /// The identified robot as the base sees it.
    pub fn fit(&self) -> BaseFit {
        BaseFit {
            beta: self.base.iter().map(|b| b.identified).collect(),
            offset: self.sensor_offset.to_array(),
        }
    }

    /// The file's model with the offset fitted alone.
    pub fn file_fit(&self) -> BaseFit {
        BaseFit {
            beta: self.base.iter().map(|b| b.file).collect(),
            offset: self.file_offset.to_array(),
        }
    }
}

/// The identifiable subset of the weighted data and its least-squares fit.
fn identifiable_fit(
    data: &SquareRootData,
    sigma: &[f64; 6],
    held: &[bool],
) -> (DMatrix<f64>, Vec<usize>, SubsetFit) {
    let factor = data.weighted(sigma);
    let order = (0..6).chain((0..data.base).filter(|&j| !held[j]).map(|j| 6 + j));
    let (columns, _) = identifiability::identifiable_columns(&factor, order);
    let fit = subset_fit(&factor, &columns);
    (factor, columns, fit)
}

/// The noise per axis that what a fit leaves implies.
fn axis_noise(squares: &[f64; 6], count: usize, parameters: usize, floor: f64) -> [f64; 6] {
    let noise = noise_of(squares, count, parameters, 6, floor);
    core::array::from_fn(|a| noise[a])
}

/// The equalities over the unknowns (the full parameters, then the offsets) that hold each
/// held base parameter at the file's value, the total mass at the declared one.
fn held_rows(
    analysis: &dh_model::base_parameters::BaseParameters,
    held: &[bool],
    total_mass: Option<f64>,
    bodies: &[dh_model::chain::BodyInertia],
    full: usize,
) -> Vec<(nalgebra::DVector<f64>, f64)> {
    let k_matrix = combination_matrix(analysis, full);
    let file_total: f64 = bodies.iter().map(|b| b.mass).sum();
    let formulas = analysis.formulas();
    (0..held.len())
        .filter(|&j| held[j])
        .map(|j| {
            let declared = total_mass.filter(|_| is_total_mass(&formulas[j], bodies.len()));
            let value = declared.map_or(0.0, |m| m - file_total);
            (combination_row(&k_matrix, j, full + 6), value)
        })
        .collect()
}

/// Identifies every body's inertial parameters and the sensor's offset from contact-free
/// samples (they should move every joint, with accelerations, over much of its range).
pub fn identify<'a>(
    robot: &Robot,
    samples: impl IntoIterator<Item = Sample<'a>>,
    options: &IdentifyOptions,
) -> Result<Identified, String> {
    options.validate()?;
    let chain = Chain::without_regrouping(robot);
    let analysis = base_parameters(robot);
    let nominal = full_parameters(&chain);
    let beta_file = analysis.values(&nominal);
    let p = analysis.len();
    let data = SquareRootData::accumulate(&chain, &analysis.kept(), &beta_file, samples)?;
    let count = data.count;
    // The file's model, the offset fitted alone.
    let alone: Vec<(f64, f64)> = data.axes.iter().map(|a| a.offset_alone()).collect();
    let file_offset: [f64; 6] = core::array::from_fn(|a| alone[a].0);
    let before: [f64; 6] = core::array::from_fn(|a| alone[a].1);
    let rms_before = before.map(|s| (s / count as f64).sqrt());
    // What the offset hides, then what this log leaves open, with the noise iterated.
    let confounded = confounded_with_offset(&chain, &analysis);
    let mut held = vec![false; p];
    for c in &confounded {
        held[c.parameter] = true;
    }
    // Noise-free (simulated) readings leave rounding: a floor keeps the weights finite.
    let floor = (1e-9 * rms_before.iter().fold(0.0f64, |m, v| m.max(*v))).max(1e-12);
    let mut sigma = options
        .noise
        .unwrap_or_else(|| axis_noise(&before, count, 6, floor));
    let (mut factor, mut columns, mut fit) = identifiable_fit(&data, &sigma, &held);
    if options.noise.is_none() {
        for _ in 0..NOISE_ROUNDS {
            let offset: [f64; 6] = core::array::from_fn(|a| fit.solution[a]);
            let squares = data.residual_squares(&offset, &fit.solution[6..]);
            let next = axis_noise(&squares, count, columns.len(), floor);
            let change = (0..6).fold(0.0f64, |m, a| m.max((next[a] / sigma[a] - 1.0).abs()));
            sigma = next;
            (factor, columns, fit) = identifiable_fit(&data, &sigma, &held);
            if change < 1e-4 {
                break;
            }
        }
    }
    let ls_offset: [f64; 6] = core::array::from_fn(|a| fit.solution[a]);
    let ls_delta = &fit.solution[6..];
    let least_squares = BaseFit {
        beta: beta_file.iter().zip(ls_delta).map(|(b, d)| b + d).collect(),
        offset: ls_offset,
    };
    let identified_columns: Vec<usize> = columns
        .iter()
        .filter(|&&c| c >= 6)
        .map(|&c| c - 6)
        .collect();
    // The robot file: bodies under the prior and the constraint, the confounded ones held
    // (the offset takes what they would explain). Those this log does not excite are left to
    // the prior: holding them too would ask the identified ones to absorb the file's errors
    // in them, which a physically possible body often cannot.
    let bodies = bodies(&chain);
    let fixed: Vec<bool> = bodies.iter().map(|b| b.mass == 0.0).collect();
    let held_rows = held_rows(&analysis, &held, options.total_mass, &bodies, nominal.len());
    let solution = physical::solve(&physical::Inputs {
        factor: &factor,
        analysis: &analysis,
        combinations_at: 6,
        direct: &[0, 1, 2, 3, 4, 5],
        theta_file: &nominal,
        bodies: &bodies,
        fixed: &fixed,
        prior: &options.prior,
        held: &held_rows,
        nonnegative: &[],
        links_scaled: physical::links_scaled(options.total_mass, &bodies),
    })?;
    let full = nominal.len();
    let identified_full: Vec<f64> = (0..full).map(|k| nominal[k] + solution.delta[k]).collect();
    let sensor_offset: [f64; 6] = core::array::from_fn(|a| solution.delta[full + a]);
    let beta_identified = analysis.values(&identified_full);
    let delta_identified: Vec<f64> = beta_identified
        .iter()
        .zip(&beta_file)
        .map(|(b, f)| b - f)
        .collect();
    let (identified, massless) = identified_robot(robot, &identified_full, &fixed)?;
    let base = analysis
        .formulas()
        .into_iter()
        .enumerate()
        .map(|(j, formula)| IdentifiedBase {
            formula,
            file: beta_file[j],
            identified: beta_identified[j],
            least_squares: least_squares.beta[j],
            seen: match confounded.iter().find(|c| c.parameter == j) {
                Some(c) => Seen::Confounded {
                    offsets: c.axes.clone(),
                },
                None if !identified_columns.contains(&j) => Seen::NotExcited,
                None => Seen::Identified {
                    standard_deviation: fit.deviation[6 + j],
                },
            },
        })
        .collect();
    Ok(Identified {
        robot: identified,
        sensor_offset: Wrench::from_array(sensor_offset),
        file_offset: Wrench::from_array(file_offset),
        rms_before,
        rms_after: data.rms(&sensor_offset, &delta_identified),
        rms_least_squares: data.rms(&ls_offset, ls_delta),
        least_squares,
        noise: sigma,
        samples: count,
        massless,
        base,
        unseen: analysis.unseen.iter().map(|&k| full_name(k)).collect(),
        condition_number: identifiability::condition_number(&factor, &columns),
        constrained: solution.barrier_steps,
    })
}

/// RMS per axis of each fit's residual, `raw - offset - W_B beta`, over `samples` (one pass):
/// how well each predicts readings it was not fitted to. With noise-free readings of the
/// truth, it is each fit's error.
pub fn prediction_rms<'a>(
    robot: &Robot,
    samples: impl IntoIterator<Item = Sample<'a>>,
    fits: &[&BaseFit],
) -> Result<Vec<[f64; 6]>, String> {
    let chain = Chain::without_regrouping(robot);
    let analysis = base_parameters(robot);
    let beta_file = analysis.values(&full_parameters(&chain));
    let data = SquareRootData::accumulate(&chain, &analysis.kept(), &beta_file, samples)?;
    fits.iter()
        .map(|fit| {
            if fit.beta.len() != beta_file.len() {
                return Err(format!(
                    "a fit of {} base parameters for a robot with {}",
                    fit.beta.len(),
                    beta_file.len()
                ));
            }
            let delta: Vec<f64> = fit
                .beta
                .iter()
                .zip(&beta_file)
                .map(|(b, f)| b - f)
                .collect();
            Ok(data.rms(&fit.offset, &delta))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use dh_model::newton_euler::reference;
    use dh_model::parse_robot;

    fn two_link(text_mass: f64, com_x: f64) -> Robot {
        let text = format!(
            "name: arm\nconvention: modified\njoints:\n  - {{type: revolute, alpha: 0, a: 0, d: 0, theta: 0, \
             link: {{mass: 12, com: [0.3, 0.02, 0.1], inertia: {{xx: 0.5, yy: 0.6, zz: 0.4, xy: 0.01}}}}}}\n  \
             - {{type: revolute, alpha: 1.5707963267948966, a: 0.6, d: 0.1, theta: 0, \
             link: {{mass: {text_mass}, com: [{com_x}, 0, 0.05], inertia: {{xx: 0.1, yy: 0.3, zz: 0.3}}}}}}\n"
        );
        parse_robot("arm.yaml", &text).unwrap()
    }

    #[test]
    fn finds_what_the_base_sees_of_a_wrong_mass_and_com() {
        let truth = two_link(8.3, 0.26);
        let model = two_link(8.0, 0.25);
        let offset = [3.0, -2.0, 40.0, 1.0, 0.5, -0.7];
        let truth_chain = Chain::without_regrouping(&truth);
        let states: Vec<[Vec<f64>; 3]> = (0..400)
            .map(|k| {
                let t = k as f64 * 0.01;
                [
                    vec![1.3 * (0.7 * t).sin(), 0.9 * (1.1 * t).cos()],
                    vec![0.91 * (0.7 * t).cos(), -0.99 * (1.1 * t).sin()],
                    vec![-0.637 * (0.7 * t).sin(), -1.089 * (1.1 * t).cos()],
                ]
            })
            .collect();
        let samples: Vec<Sample> = states
            .iter()
            .map(|[q, qd, qdd]| {
                let w = reference(&truth_chain, q, qd, qdd);
                Sample {
                    q,
                    qd,
                    qdd,
                    wrench: Wrench::from_array(offset) + Wrench::new(w.force, w.moment),
                }
            })
            .collect();
        let found = identify(&model, samples.iter().copied(), &IdentifyOptions::default()).unwrap();
        // The readings are explained: residual down from newtons to almost nothing.
        assert!(
            found.rms_before.iter().any(|&r| r > 0.5),
            "{:?}",
            found.rms_before
        );
        assert!(
            found.rms_after.iter().all(|&r| r < 1e-3),
            "{:?}",
            found.rms_after
        );
        // And so are states it has not seen, by the identified model and offset. (A constant
        // weight error and the sensor's Fz offset look alike at the base: only their sum is
        // found, and only the sum matters.)
        let identified_chain = Chain::without_regrouping(&found.robot);
        for (q, qd, qdd) in [
            ([0.4, -0.7], [0.3, 0.8], [2.0, -1.0]),
            ([-1.1, 0.3], [-1.0, 0.0], [0.0, 3.0]),
        ] {
            let a = reference(&truth_chain, &q, &qd, &qdd);
            let b = reference(&identified_chain, &q, &qd, &qdd);
            for k in 0..3 {
                let force = a.force[k] + offset[k] - b.force[k] - found.sensor_offset[k];
                let moment = a.moment[k] + offset[3 + k] - b.moment[k] - found.sensor_offset[3 + k];
                assert!(
                    force.abs() < 1e-2 && moment.abs() < 1e-2,
                    "{force} {moment}"
                );
            }
        }
    }

    #[test]
    fn a_massless_link_stays_massless_and_bad_settings_are_named() {
        // A two-link arm whose second link is massless (allowed by the format).
        let text = "name: arm\nconvention: modified\njoints:\n  - {type: revolute, alpha: 0, a: 0, d: 0, theta: 0, \
             link: {mass: 12, com: [0.3, 0.02, 0.1], inertia: {xx: 0.5, yy: 0.6, zz: 0.4}}}\n  \
             - {type: revolute, alpha: 90, a: 0.6, d: 0.1, theta: 0, \
             link: {mass: 0, com: [0, 0, 0], inertia: {xx: 0, yy: 0, zz: 0}}}\n";
        let robot = parse_robot("arm.yaml", text).unwrap();
        let chain = Chain::without_regrouping(&robot);
        let states: Vec<[Vec<f64>; 3]> = (0..200)
            .map(|k| {
                let t = k as f64 * 0.01;
                [
                    vec![t.sin(), t.cos()],
                    vec![t.cos(), -t.sin()],
                    vec![-t.sin(), -t.cos()],
                ]
            })
            .collect();
        let samples: Vec<Sample> = states
            .iter()
            .map(|[q, qd, qdd]| {
                let w = reference(&chain, q, qd, qdd);
                Sample {
                    q,
                    qd,
                    qdd,
                    wrench: Wrench::new(w.force, w.moment),
                }
            })
            .collect();
        let found = identify(&robot, samples.iter().copied(), &IdentifyOptions::default()).unwrap();
        assert_eq!(found.massless, vec!["joint2".to_owned()]);
        assert_eq!(found.robot.joints[1].link, robot.joints[1].link);
        assert!(
            found.rms_after.iter().all(|&r| r < 1e-6),
            "{:?}",
            found.rms_after
        );
        // A setting out of range is named.
        let zero_mass = IdentifyOptions {
            prior: Prior {
                mass_fraction: 0.0,
                ..Prior::default()
            },
            ..IdentifyOptions::default()
        };
        let error = identify(&robot, samples.iter().copied(), &zero_mass).unwrap_err();
        assert!(error.contains("`mass_fraction`"), "{error}");
        // An absurd reading is refused before solving, with its sample's index.
        let mut absurd = samples.clone();
        absurd[7].wrench.force.x = 1e308;
        let error =
            identify(&robot, absurd.iter().copied(), &IdentifyOptions::default()).unwrap_err();
        assert!(
            error.starts_with("sample 7: fx = 1e308 is beyond the plausibility limit 1e10"),
            "{error}"
        );
    }

    #[test]
    fn bad_samples_are_refused() {
        let model = two_link(8.0, 0.25);
        let nan = [f64::NAN, 0.0];
        let ok = [0.0, 0.0];
        let sample = Sample {
            q: &nan,
            qd: &ok,
            qdd: &ok,
            wrench: Wrench::ZERO,
        };
        assert!(identify(&model, [sample], &IdentifyOptions::default()).is_err());
        assert!(identify(&model, std::iter::empty(), &IdentifyOptions::default()).is_err());
        let short = [0.0];
        let sample = Sample {
            q: &short,
            ..sample
        };
        assert!(identify(&model, [sample], &IdentifyOptions::default()).is_err());
    }
}

//! Inertial parameters identified from contact-free readings of the base sensor.
//!
//! The base wrench is linear in every body's mass m, first moment MS = m c and inertia J about
//! its frame's origin (the form the recursion uses): W(q, qd, qdd) pi, with W the full
//! regressor (`base_parameters::full_regressor`, evaluated in batches by `full_regressors`). Contact-free samples of the sensor and the
//! joint state give a linear least-squares problem in pi and the sensor's offset. Only the
//! base parameters show at the base (`base_parameters`), and a short trajectory excites some
//! weakly: a prior keeps each parameter near the file's value unless the data say otherwise,
//! so what the base cannot see stays as the file has it. Every identified body is physically
//! possible by construction: when the least-squares solution is not, the problem is solved
//! again under the constraint (each body's pseudo-inertia positive semi-definite,
//! `constrained.rs`), not projected afterwards.

mod constrained;
mod normal_equations;
pub mod workflow;

pub use workflow::{
    identify_log, residual_rms, residuals, LogIdentification, LogIdentificationConfig,
};

use dh_core::inertia::{from_inertial_parameters, PARAMETERS};
use dh_core::pseudo_inertia::Vector;
use dh_core::Wrench;
use dh_model::base_parameters::{base_parameters, full_name, full_parameters};
use dh_model::chain::{link_to_step_frame, BodyInertia, Chain};
use dh_model::{Inertia, Link, Robot};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use normal_equations::DataSums;

/// Parameters per link: m, MSx, MSy, MSz, Jxx, Jxy, Jxz, Jyy, Jyz, Jzz.
const PER_LINK: usize = PARAMETERS;

/// One contact-free sample: the joint state and the raw sensor reading in {S} (offset and all).
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    pub wrench: Wrench,
}

/// How far the parameters may plausibly be from the file's (one standard deviation each).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prior {
    /// Of each link's mass.
    pub mass_fraction: f64,
    /// Of each centre of mass, m.
    pub com_offset: f64,
    /// Of each link's inertia tensor, relative to its largest principal moment.
    pub inertia_fraction: f64,
    /// The sensor's noise per sample and axis (N and N*m): weighs the data against the prior.
    pub sensor_sigma: f64,
}

impl Prior {
    /// Every setting finite and positive, or which one is not.
    pub fn validate(&self) -> Result<(), String> {
        for (name, value) in [
            ("mass_fraction", self.mass_fraction),
            ("com_offset", self.com_offset),
            ("inertia_fraction", self.inertia_fraction),
            ("sensor_sigma", self.sensor_sigma),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!(
                    "prior setting `{name}` must be finite and > 0, found {value}"
                ));
            }
        }
        Ok(())
    }
}

impl Default for Prior {
    fn default() -> Self {
        Prior {
            mass_fraction: 0.05,
            com_offset: 0.02,
            inertia_fraction: 0.1,
            sensor_sigma: 5.0,
        }
    }
}

/// A base parameter as identified: what it combines, its value, and how well the data fix
/// it (one standard deviation from the data alone, the prior left out).
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifiedBase {
    pub formula: String,
    pub file: f64,
    pub identified: f64,
    pub standard_deviation: f64,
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
    /// samples, with the file's model (the offset fitted alone) and with the identified one.
    pub rms_before: [f64; 6],
    pub rms_after: [f64; 6],
    pub samples: usize,
    /// Joints whose link is massless in the file and stays so (the prior keeps its mass at
    /// zero; the base cannot weigh what is not there).
    pub massless: Vec<String>,
    /// The base parameters: the combinations the sensor sees, file and identified values.
    pub base: Vec<IdentifiedBase>,
    /// Full parameters the sensor does not see at all: they keep the file's values.
    pub unseen: Vec<String>,
    /// Condition number of the stacked base regressor, columns scaled to unit norm (1 is
    /// ideal; what excitation design minimises).
    pub condition_number: f64,
    /// Whether the least-squares solution had a physically impossible body, so that the
    /// constrained problem was solved (and in how many steps).
    pub constrained: Option<usize>,
}

impl Identified {
    /// Base parameters the data fix to worse than 10 % (one standard deviation): weakly
    /// excited; they lean on the prior.
    pub fn weakly_identified(&self) -> Vec<&IdentifiedBase> {
        self.base
            .iter()
            .filter(|b| b.standard_deviation > 0.1 * b.identified.abs().max(b.file.abs()))
            .collect()
    }
}

fn body(p: &[f64]) -> BodyInertia {
    let mut ten = [0.0; PER_LINK];
    ten.copy_from_slice(&p[..PER_LINK]);
    let (mass, first_moment, inertia_at_origin) = from_inertial_parameters(&ten);
    BodyInertia {
        mass,
        first_moment,
        inertia_at_origin,
    }
}

/// The link, in its own frame, of a body whose parameters about the recursion's frame are
/// `p` (`frame`: the link frame's rotation and origin there; identity for the base link).
fn link_of(
    p: &[f64],
    frame: (Matrix3<f64>, Vector3<f64>),
    capsule: Option<dh_model::Capsule>,
) -> Result<Link, String> {
    let b = body(p);
    let (c, about_com) = b
        .about_com()
        .ok_or_else(|| format!("identified mass {} kg is not positive", b.mass))?;
    let (rotation, offset) = frame;
    let com = rotation.transpose() * (c - offset);
    let inertia = rotation.transpose() * about_com * rotation;
    Ok(Link {
        mass: b.mass,
        com,
        inertia: Inertia::from_matrix(&inertia),
        capsule,
    })
}

/// The prior's standard deviation for each of a body's ten parameters.
fn prior_scales(b: &BodyInertia, prior: &Prior) -> [f64; PER_LINK] {
    let m = b.mass.max(1e-9);
    let largest = b.inertia_at_origin.symmetric_eigenvalues().max().max(1e-12);
    let mut scales = [prior.inertia_fraction * largest; PER_LINK];
    scales[0] = prior.mass_fraction * m;
    for scale in &mut scales[1..4] {
        *scale = prior.com_offset * m;
    }
    scales
}

/// Identifies every body's inertial parameters and the sensor's offset from contact-free
/// samples (they should move every joint, with accelerations, over much of its range).
pub fn identify<'a>(
    robot: &Robot,
    samples: impl IntoIterator<Item = Sample<'a>>,
    prior: &Prior,
) -> Result<Identified, String> {
    prior.validate()?;
    let chain = Chain::without_regrouping(robot);
    let nominal = full_parameters(&chain);
    let sums = DataSums::accumulate(&chain, samples)?;
    let file_offset = sums.offset_alone(&nominal);
    let rms_before = sums.rms(&unknowns_of(&nominal, &file_offset));
    let problem = regularised_problem(&chain, &sums, prior, &nominal);
    let (solution, constrained) = physically_possible_solution(&problem)?;
    let rms_after = sums.rms(&solution);
    let (identified, massless) = identified_robot(robot, &solution, &problem.fixed)?;
    let full = sums.full;
    let statistics = base_statistics(robot, &problem.data_normal, &nominal, &solution, full);
    Ok(Identified {
        robot: identified,
        sensor_offset: Wrench::from_array(core::array::from_fn(|a| solution[full + a])),
        file_offset: Wrench::from_array(file_offset),
        rms_before,
        rms_after,
        samples: sums.count,
        massless,
        base: statistics.base,
        unseen: statistics.unseen,
        condition_number: statistics.condition_number,
        constrained,
    })
}

/// The unknowns' vector: the full parameters, then the sensor offset.
fn unknowns_of(full_parameters: &[f64], offset: &[f64; 6]) -> DVector<f64> {
    let full = full_parameters.len();
    let mut x = DVector::zeros(full + 6);
    x.rows_mut(0, full)
        .copy_from(&DVector::from_column_slice(full_parameters));
    for a in 0..6 {
        x[full + a] = offset[a];
    }
    x
}

/// The least-squares problem with the prior: minimise x^T H x - 2 x^T g over the unknowns.
struct RegularisedProblem {
    /// The data's part of H (their information about the unknowns), weighed by the sensor's
    /// variance.
    data_normal: DMatrix<f64>,
    hessian: DMatrix<f64>,
    gradient: DVector<f64>,
    /// Per body (the base first): massless in the file, so held there.
    fixed: Vec<bool>,
}

/// The data weighed by the sensor's variance, and the prior towards the file.
fn regularised_problem(
    chain: &Chain,
    sums: &DataSums,
    prior: &Prior,
    nominal: &[f64],
) -> RegularisedProblem {
    let (normal, rhs) = sums.total();
    let sigma2 = prior.sensor_sigma * prior.sensor_sigma;
    let data_normal = &normal / sigma2;
    let mut hessian = data_normal.clone();
    let mut gradient = &rhs / sigma2;
    let base_body = chain.base.clone().unwrap_or_else(BodyInertia::zero);
    let mut fixed = vec![false; chain.steps.len() + 1];
    for (b, held) in fixed.iter_mut().enumerate() {
        let body_inertia = if b == 0 {
            &base_body
        } else {
            &chain.steps[b - 1].body
        };
        *held = body_inertia.mass == 0.0;
        for (k, scale) in prior_scales(body_inertia, prior).iter().enumerate() {
            let i = PER_LINK * b + k;
            let weight = 1.0 / (scale * scale);
            hessian[(i, i)] += weight;
            gradient[i] += weight * nominal[i];
        }
    }
    RegularisedProblem {
        data_normal,
        hessian,
        gradient,
        fixed,
    }
}

/// The problem's minimiser, solved again under the constraint when it has a physically
/// impossible body (with the constrained solve's steps).
fn physically_possible_solution(
    problem: &RegularisedProblem,
) -> Result<(DVector<f64>, Option<usize>), String> {
    let solution = problem
        .hessian
        .clone()
        .cholesky()
        .ok_or("the identification's normal equations are singular")?
        .solve(&problem.gradient);
    let fixed = &problem.fixed;
    let possible = |b: usize| {
        fixed[b]
            || dh_core::pseudo_inertia::physically_possible(&Vector::from_iterator(
                solution.rows(PER_LINK * b, PER_LINK).iter().copied(),
            ))
    };
    if (0..fixed.len()).all(possible) {
        return Ok((solution, None));
    }
    let (x, steps) =
        constrained::constrained_solution(&problem.hessian, &solution, fixed.len(), fixed);
    Ok((x, Some(steps)))
}

/// The robot with each identified body back in its link frame, and the joints whose link
/// stays massless.
fn identified_robot(
    robot: &Robot,
    solution: &DVector<f64>,
    fixed: &[bool],
) -> Result<(Robot, Vec<String>), String> {
    let mut identified = robot.clone();
    let mut massless = Vec::new();
    if !fixed[0] {
        let base = link_of(
            solution.as_slice(),
            (Matrix3::identity(), Vector3::zeros()),
            None,
        )
        .map_err(|e| format!("base link: {e}"))?;
        identified.base = Some(base);
    }
    for i in 0..fixed.len() - 1 {
        if fixed[i + 1] {
            massless.push(robot.joints[i].name.clone());
            continue;
        }
        let p = &solution.as_slice()[PER_LINK * (i + 1)..PER_LINK * (i + 2)];
        identified.joints[i].link = link_of(
            p,
            link_to_step_frame(robot, i),
            robot.joints[i].link.capsule,
        )
        .map_err(|e| format!("{}: {e}", robot.joints[i].name))?;
    }
    Ok((identified, massless))
}

/// What the data fix: the base parameters with their spread, those the sensor does not see,
/// and the excitation's condition.
struct BaseStatistics {
    base: Vec<IdentifiedBase>,
    unseen: Vec<String>,
    condition_number: f64,
}

fn base_statistics(
    robot: &Robot,
    data_normal: &DMatrix<f64>,
    nominal: &[f64],
    solution: &DVector<f64>,
    full: usize,
) -> BaseStatistics {
    let analysis = base_parameters(robot);
    let kept = analysis.kept();
    let information = DMatrix::from_fn(kept.len(), kept.len(), |r, k| {
        data_normal[(kept[r], kept[k])]
    });
    let deviation = standard_deviations(&information);
    let identified_full: Vec<f64> = solution.iter().take(full).copied().collect();
    let (file_beta, found_beta) = (analysis.values(nominal), analysis.values(&identified_full));
    let base = analysis
        .formulas()
        .into_iter()
        .enumerate()
        .map(|(k, formula)| IdentifiedBase {
            formula,
            file: file_beta[k],
            identified: found_beta[k],
            standard_deviation: deviation[k],
        })
        .collect();
    BaseStatistics {
        base,
        unseen: analysis.unseen.iter().map(|&k| full_name(k)).collect(),
        condition_number: condition_number(&information),
    }
}

/// The condition number of an information matrix, its columns scaled to unit norm.
fn condition_number(information: &DMatrix<f64>) -> f64 {
    let size = information.nrows();
    let scale: Vec<f64> = (0..size)
        .map(|k| information[(k, k)].sqrt().max(1e-300))
        .collect();
    let scaled = DMatrix::from_fn(size, size, |r, k| {
        information[(r, k)] / (scale[r] * scale[k])
    });
    let eigen = scaled.symmetric_eigenvalues();
    (eigen.max() / eigen.min().max(0.0)).sqrt()
}

/// One standard deviation of each parameter from the information alone (infinite when it
/// is singular).
fn standard_deviations(information: &DMatrix<f64>) -> Vec<f64> {
    let size = information.nrows();
    information
        .clone()
        .try_inverse()
        .map(|inverse| {
            (0..size)
                .map(|k| inverse[(k, k)].max(0.0).sqrt())
                .collect::<Vec<_>>()
        })
        .unwrap_or_else(|| vec![f64::INFINITY; size])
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
        let prior = Prior {
            sensor_sigma: 0.01,
            ..Prior::default()
        };
        let found = identify(&model, samples.iter().copied(), &prior).unwrap();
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
        let found = identify(&robot, samples.iter().copied(), &Prior::default()).unwrap();
        assert_eq!(found.massless, vec!["joint2".to_owned()]);
        assert_eq!(found.robot.joints[1].link, robot.joints[1].link);
        assert!(
            found.rms_after.iter().all(|&r| r < 1e-6),
            "{:?}",
            found.rms_after
        );
        // A setting out of range is named.
        let zero_sigma = Prior {
            sensor_sigma: 0.0,
            ..Prior::default()
        };
        let error = identify(&robot, samples.iter().copied(), &zero_sigma).unwrap_err();
        assert!(error.contains("`sensor_sigma`"), "{error}");
        // An absurd reading is refused before solving, with its sample's index.
        let mut absurd = samples.clone();
        absurd[7].wrench.force.x = 1e308;
        let error = identify(&robot, absurd.iter().copied(), &Prior::default()).unwrap_err();
        assert!(error.starts_with("sample 7: wrench holds 1e308"), "{error}");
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
        assert!(identify(&model, [sample], &Prior::default()).is_err());
        assert!(identify(&model, std::iter::empty(), &Prior::default()).is_err());
        let short = [0.0];
        let sample = Sample {
            q: &short,
            ..sample
        };
        assert!(identify(&model, [sample], &Prior::default()).is_err());
    }
}

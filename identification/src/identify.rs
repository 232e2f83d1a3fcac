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
pub mod workflow;

pub use workflow::{
    identify_log, residual_rms, residuals, LogIdentification, LogIdentificationConfig,
};

use dh_core::inertia::{from_inertial_parameters, PARAMETERS};
use dh_core::pseudo_inertia::Vector;
use dh_core::Wrench;
use dh_model::base_parameters::{
    base_parameters, full_name, full_parameters, full_regressors, BATCH,
};
use dh_model::chain::{link_to_step_frame, BodyInertia, Chain};
use dh_model::model::{Inertia, Link, Robot};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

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

/// Beyond these magnitudes a sample is no robot's: |q| rad (m), |qd| rad/s, |qdd| rad/s^2,
/// each wrench component N (N*m). Refused before solving, so that an absurd sample cannot
/// turn the solution into NaN.
const SAMPLE_LIMITS: [f64; 4] = [1e4, 1e4, 1e6, 1e10];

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
    capsule: Option<dh_model::model::Capsule>,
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
    let n = chain.steps.len();
    let bodies = n + 1;
    let full = PER_LINK * bodies;
    let unknowns = full + 6;
    let nominal = full_parameters(&chain);
    // Normal equations of the data, accumulated sample by sample, and the sums the residual
    // RMS needs: (W x - y)^2 = x^T (W^T W) x - 2 x^T W^T y + y^T y, per axis.
    let mut normal = DMatrix::<f64>::zeros(unknowns, unknowns);
    let mut rhs = DVector::<f64>::zeros(unknowns);
    let mut per_axis: Vec<(DMatrix<f64>, DVector<f64>, f64)> = (0..6)
        .map(|_| {
            (
                DMatrix::zeros(unknowns, unknowns),
                DVector::zeros(unknowns),
                0.0,
            )
        })
        .collect();
    let mut count = 0usize;
    let mut column = DVector::<f64>::zeros(unknowns);
    let mut row = DMatrix::<f64>::zeros(6, unknowns);
    for a in 0..6 {
        row[(a, full + a)] = 1.0;
    }
    // The regressors of BATCH samples at a time (one pass of the recursion on lanes), then
    // each sample's rank-one updates of the sums in place.
    let mut pending: Vec<([Vec<f64>; 3], [f64; 6])> = Vec::with_capacity(BATCH);
    let mut accumulate = |pending: &mut Vec<([Vec<f64>; 3], [f64; 6])>| {
        let regressors = full_regressors(&chain, pending.len(), |k| pending[k].0.clone());
        for (w, (_, wrench)) in regressors.iter().zip(pending.iter()) {
            row.view_mut((0, 0), (6, full)).copy_from(w);
            for (a, (axis_normal, axis_rhs, axis_square)) in per_axis.iter_mut().enumerate() {
                column.copy_from(&row.row(a).transpose());
                axis_normal.ger(1.0, &column, &column, 1.0);
                axis_rhs.axpy(wrench[a], &column, 1.0);
                *axis_square += wrench[a] * wrench[a];
            }
        }
        count += pending.len();
        pending.clear();
    };
    for (index, sample) in samples.into_iter().enumerate() {
        if sample.q.len() != n || sample.qd.len() != n || sample.qdd.len() != n {
            return Err(format!("sample {index} has not {n} joint values"));
        }
        let wrench = sample.wrench.to_array();
        let parts: [(&str, &[f64], f64); 4] = [
            ("q", sample.q, SAMPLE_LIMITS[0]),
            ("qd", sample.qd, SAMPLE_LIMITS[1]),
            ("qdd", sample.qdd, SAMPLE_LIMITS[2]),
            ("wrench", &wrench, SAMPLE_LIMITS[3]),
        ];
        for (what, values, limit) in parts {
            if let Some(v) = values.iter().find(|v| !v.is_finite() || v.abs() > limit) {
                return Err(format!(
                    "sample {index}: {what} holds {v:e}, which is not finite or beyond {limit:e}"
                ));
            }
        }
        pending.push((
            [sample.q.to_vec(), sample.qd.to_vec(), sample.qdd.to_vec()],
            wrench,
        ));
        if pending.len() == BATCH {
            accumulate(&mut pending);
        }
    }
    accumulate(&mut pending);
    if count == 0 {
        return Err("no samples".into());
    }
    for (axis_normal, axis_rhs, _) in &per_axis {
        normal += axis_normal;
        rhs += axis_rhs;
    }
    let rms = |x: &DVector<f64>| -> [f64; 6] {
        core::array::from_fn(|a| {
            let (m, r, y2) = &per_axis[a];
            let square = (x.transpose() * m * x)[0] - 2.0 * x.dot(r) + y2;
            (square.max(0.0) / count as f64).sqrt()
        })
    };
    // Before: the file's model with the offset alone fitted (the mean residual).
    let mut before = DVector::zeros(unknowns);
    before
        .rows_mut(0, full)
        .copy_from(&DVector::from_column_slice(&nominal));
    let mut offset_alone = [0.0; 6];
    for (a, (m, r, _)) in per_axis.iter().enumerate() {
        let predicted: f64 = (0..full).map(|k| m[(full + a, k)] * nominal[k]).sum();
        offset_alone[a] = (r[full + a] - predicted) / count as f64;
    }
    for a in 0..6 {
        before[full + a] = offset_alone[a];
    }
    let rms_before = rms(&before);
    // The data weighed by the sensor's variance, and the prior towards the file.
    let sigma2 = prior.sensor_sigma * prior.sensor_sigma;
    let data_normal = &normal / sigma2;
    let mut hessian = data_normal.clone();
    let mut gradient = &rhs / sigma2;
    let base_body = chain.base.clone().unwrap_or_else(BodyInertia::zero);
    let mut fixed = vec![false; bodies];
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
    let mut solution = hessian
        .clone()
        .cholesky()
        .ok_or("the identification's normal equations are singular")?
        .solve(&gradient);
    let possible = |x: &DVector<f64>, b: usize| {
        fixed[b]
            || dh_core::pseudo_inertia::physically_possible(&Vector::from_iterator(
                x.rows(PER_LINK * b, PER_LINK).iter().copied(),
            ))
    };
    let mut constrained_steps = None;
    if (0..bodies).any(|b| !possible(&solution, b)) {
        let (x, steps) = constrained::constrained_solution(&hessian, &solution, bodies, &fixed);
        solution = x;
        constrained_steps = Some(steps);
    }
    let rms_after = rms(&solution);
    // The identified robot: each body back in its link frame.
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
    for i in 0..n {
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
    // What the data fix: the base parameters, their spread, and the excitation's condition.
    let analysis = base_parameters(robot);
    let kept = analysis.kept();
    let information = DMatrix::from_fn(kept.len(), kept.len(), |r, k| {
        data_normal[(kept[r], kept[k])]
    });
    let scale: Vec<f64> = (0..kept.len())
        .map(|k| information[(k, k)].sqrt().max(1e-300))
        .collect();
    let scaled = DMatrix::from_fn(kept.len(), kept.len(), |r, k| {
        information[(r, k)] / (scale[r] * scale[k])
    });
    let eigen = scaled.symmetric_eigenvalues();
    let condition_number = (eigen.max() / eigen.min().max(0.0)).sqrt();
    let deviation = information
        .clone()
        .try_inverse()
        .map(|inverse| {
            (0..kept.len())
                .map(|k| inverse[(k, k)].max(0.0).sqrt())
                .collect::<Vec<_>>()
        })
        .unwrap_or_else(|| vec![f64::INFINITY; kept.len()]);
    let identified_full: Vec<f64> = solution.iter().take(full).copied().collect();
    let (file_beta, found_beta) = (analysis.values(&nominal), analysis.values(&identified_full));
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
    Ok(Identified {
        robot: identified,
        sensor_offset: Wrench::from_array(core::array::from_fn(|a| solution[full + a])),
        file_offset: Wrench::from_array(offset_alone),
        rms_before,
        rms_after,
        samples: count,
        massless,
        base,
        unseen: analysis.unseen.iter().map(|&k| full_name(k)).collect(),
        condition_number,
        constrained: constrained_steps,
    })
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

//! Inertial parameters identified from contact-free readings of the base sensor.
//!
//! The base wrench is linear in every link's mass m, first moment MS = m c and inertia J about
//! its frame's origin (the form the recursion uses), so contact-free samples of the sensor and
//! the joint state give a linear least-squares problem in the parameters' errors and the
//! sensor's offset. Not every parameter shows at the base (some only in combinations), and a
//! short trajectory excites some weakly: a prior keeps each parameter near the file's value
//! unless the data say otherwise (ridge regression towards the model), so what the data
//! cannot see stays as the file has it.

use crate::chain::{link_to_step_frame, BodyInertia, Chain};
use crate::model::{Inertia, Link, Robot};
use crate::newton_euler::reference;
use dh_core::inertia::{from_inertial_parameters, inertial_parameters, PARAMETERS};
use dh_core::Wrench;
use nalgebra::{DMatrix, DVector, Matrix3};

/// Parameters per link: m, MSx, MSy, MSz, Jxx, Jxy, Jxz, Jyy, Jyz, Jzz.
const PER_LINK: usize = PARAMETERS;

/// What a model leaves of one sample's residual, given its regressor row.
type Fit<'a> = dyn Fn(&DMatrix<f64>, &[f64; 6]) -> [f64; 6] + 'a;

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

/// The result: the robot with identified links, and the sensor offset found with them.
#[derive(Clone, Debug)]
pub struct Identified {
    pub robot: Robot,
    /// Constant offset of the sensor.
    pub sensor_offset: Wrench,
    /// RMS per axis (`[fx, fy, fz, mx, my, mz]`) of `raw - offset - base_wrench` over the samples, with the file's model
    /// (the offset fitted alone) and with the identified one.
    pub rms_before: [f64; 6],
    pub rms_after: [f64; 6],
    pub samples: usize,
    /// Joints whose link's identified inertia was moved to the nearest physically possible one.
    pub projected: Vec<String>,
    /// Joints whose link is massless in the file and stays so (the prior keeps its mass at
    /// zero; the base cannot weigh what is not there).
    pub massless: Vec<String>,
}

fn parameters(body: &BodyInertia) -> [f64; PER_LINK] {
    inertial_parameters(body.mass, &body.first_moment, &body.inertia_at_origin)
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

/// The link (in its own frame) whose body in the recursion's frame has parameters `p`, made
/// physically possible, and whether that took a change; or why there is none.
fn link_of(robot: &Robot, i: usize, p: &[f64]) -> Result<(Link, bool), String> {
    let b = body(p);
    let name = &robot.joints[i].name;
    let (c, about_com) = b
        .about_com()
        .ok_or_else(|| format!("{name}: identified mass {} kg is not positive", b.mass))?;
    let (rotation, offset) = link_to_step_frame(robot, i);
    let com = rotation.transpose() * (c - offset);
    let (inertia, projected) = physically_possible(rotation.transpose() * about_com * rotation);
    Ok((
        Link {
            mass: b.mass,
            com,
            inertia: Inertia {
                xx: inertia[(0, 0)],
                yy: inertia[(1, 1)],
                zz: inertia[(2, 2)],
                xy: inertia[(0, 1)],
                xz: inertia[(0, 2)],
                yz: inertia[(1, 2)],
            },
            capsule: robot.joints[i].link.capsule,
        },
        projected,
    ))
}

/// The nearest inertia tensor whose principal moments are non-negative and meet the triangle
/// inequality (what the robot-file checker asks), and whether it had to move: noise can push
/// a weakly observed link's tensor just past the limit, as for a thin disc at the flange.
fn physically_possible(inertia: Matrix3<f64>) -> (Matrix3<f64>, bool) {
    let eigen = inertia.symmetric_eigen();
    let mut l = eigen.eigenvalues;
    let before = l;
    for _ in 0..3 {
        for k in 0..3 {
            l[k] = l[k].max(0.0);
        }
        // Project onto l_k = l_i + l_j (normal (1, 1, -1)) if the largest breaks it.
        let (k, _) = l.argmax();
        let excess = l[k] - (l.sum() - l[k]);
        if excess > 0.0 {
            for j in 0..3 {
                l[j] += if j == k { -excess / 3.0 } else { excess / 3.0 };
            }
        }
    }
    if l == before {
        return (inertia, false);
    }
    let v = eigen.eigenvectors;
    (v * Matrix3::from_diagonal(&l) * v.transpose(), true)
}

/// The base wrench's derivative with respect to each link's 10 parameters at one state: the
/// recursion run with one parameter at 1 and every other at 0 (it is linear in them).
fn regressor(chain: &Chain, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
    let n = chain.steps.len();
    let mut unit = chain.clone();
    unit.base = None;
    for step in &mut unit.steps {
        step.body = body(&[0.0; PER_LINK]);
    }
    let mut y = DMatrix::zeros(6, PER_LINK * n);
    for i in 0..n {
        for k in 0..PER_LINK {
            let mut p = [0.0; PER_LINK];
            p[k] = 1.0;
            unit.steps[i].body = body(&p);
            let w = reference(&unit, q, qd, qdd);
            for a in 0..3 {
                y[(a, PER_LINK * i + k)] = w.force[a];
                y[(3 + a, PER_LINK * i + k)] = w.moment[a];
            }
        }
        unit.steps[i].body = body(&[0.0; PER_LINK]);
    }
    y
}

/// Identifies every link's inertial parameters and the sensor's offset from contact-free
/// samples (they should move every joint, with accelerations, over much of its range).
pub fn identify<'a>(
    robot: &Robot,
    samples: impl IntoIterator<Item = Sample<'a>>,
    prior: &Prior,
) -> Result<Identified, String> {
    let chain = Chain::without_regrouping(robot);
    let n = chain.steps.len();
    let unknowns = PER_LINK * n + 6;
    let nominal: Vec<f64> = chain
        .steps
        .iter()
        .flat_map(|s| parameters(&s.body))
        .collect();
    // Normal equations of the weighted problem, accumulated sample by sample.
    let mut normal = DMatrix::<f64>::zeros(unknowns, unknowns);
    let mut rhs = DVector::<f64>::zeros(unknowns);
    prior.validate()?;
    let mut kept: Vec<(DMatrix<f64>, [f64; 6])> = Vec::new();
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
        let predicted = reference(&chain, sample.q, sample.qd, sample.qdd);
        let residual = (sample.wrench - Wrench::new(predicted.force, predicted.moment)).to_array();
        let mut row = DMatrix::<f64>::zeros(6, unknowns);
        row.view_mut((0, 0), (6, PER_LINK * n))
            .copy_from(&regressor(&chain, sample.q, sample.qd, sample.qdd));
        for a in 0..6 {
            row[(a, PER_LINK * n + a)] = 1.0;
        }
        normal += row.transpose() * &row;
        rhs += row.transpose() * DVector::from_column_slice(&residual);
        kept.push((row, residual));
    }
    if kept.is_empty() {
        return Err("no samples".into());
    }
    // The prior, in the units of the data (divided by the sensor's variance).
    let sigma2 = prior.sensor_sigma * prior.sensor_sigma;
    for (i, step) in chain.steps.iter().enumerate() {
        let m = step.body.mass.max(1e-9);
        let largest = step
            .body
            .inertia_at_origin
            .symmetric_eigenvalues()
            .max()
            .max(1e-12);
        let scales = [
            prior.mass_fraction * m,
            prior.com_offset * m,
            prior.com_offset * m,
            prior.com_offset * m,
        ];
        for (k, &scale) in scales.iter().enumerate() {
            normal[(PER_LINK * i + k, PER_LINK * i + k)] += sigma2 / (scale * scale);
        }
        for k in 4..PER_LINK {
            let scale = prior.inertia_fraction * largest;
            normal[(PER_LINK * i + k, PER_LINK * i + k)] += sigma2 / (scale * scale);
        }
    }
    let solution = normal
        .clone()
        .cholesky()
        .ok_or("the identification's normal equations are singular")?
        .solve(&rhs);
    let rms = |fit: &Fit| {
        let mut sum = [0.0; 6];
        for (row, residual) in &kept {
            for (s, e) in sum.iter_mut().zip(fit(row, residual)) {
                *s += e * e;
            }
        }
        sum.map(|s| (s / kept.len() as f64).sqrt())
    };
    // Before: the file's model with the offset alone fitted (the mean residual).
    let mut mean = [0.0; 6];
    for (_, residual) in &kept {
        for (m, r) in mean.iter_mut().zip(residual) {
            *m += r / kept.len() as f64;
        }
    }
    let rms_before = rms(&|_, r| core::array::from_fn(|a| r[a] - mean[a]));
    let rms_after = rms(&|row, r| {
        let fitted = row * &solution;
        core::array::from_fn(|a| r[a] - fitted[a])
    });
    let mut identified = robot.clone();
    let mut projected = Vec::new();
    let mut massless = Vec::new();
    for i in 0..n {
        if robot.joints[i].link.mass == 0.0 {
            // Its prior holds the mass at zero to within rounding: it stays massless.
            massless.push(robot.joints[i].name.clone());
            continue;
        }
        let p: Vec<f64> = (0..PER_LINK)
            .map(|k| nominal[PER_LINK * i + k] + solution[PER_LINK * i + k])
            .collect();
        let (link, moved) = link_of(robot, i, &p)?;
        identified.joints[i].link = link;
        if moved {
            projected.push(robot.joints[i].name.clone());
        }
    }
    Ok(Identified {
        robot: identified,
        sensor_offset: Wrench::from_array(core::array::from_fn(|a| solution[PER_LINK * n + a])),
        rms_before,
        rms_after,
        samples: kept.len(),
        projected,
        massless,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::parse_robot;
    use nalgebra::Vector3;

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
    fn an_impossible_tensor_moves_to_the_nearest_possible_one() {
        let thin = Matrix3::from_diagonal(&Vector3::new(0.30, 0.31, 0.65));
        let (fixed, moved) = physically_possible(thin);
        assert!(moved);
        let l = fixed.symmetric_eigenvalues();
        let (max, sum) = (l.max(), l.sum());
        assert!((max - (sum - max)).abs() < 1e-12, "{l:?}");
        // The Euclidean projection onto the limit l3 = l1 + l2: each moment moves by a third of
        // the excess (0.04), along (1, 1, -1).
        let mut sorted: Vec<f64> = l.iter().copied().collect();
        sorted.sort_by(f64::total_cmp);
        for (got, want) in
            sorted
                .iter()
                .zip([0.30 + 0.04 / 3.0, 0.31 + 0.04 / 3.0, 0.65 - 0.04 / 3.0])
        {
            assert!((got - want).abs() < 1e-12, "{sorted:?}");
        }
        let fine = Matrix3::from_diagonal(&Vector3::new(0.3, 0.4, 0.5));
        assert_eq!(physically_possible(fine), (fine, false));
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

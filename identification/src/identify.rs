//! Inertial parameters identified from contact-free readings of the base sensor (and, in
//! `torques`, from the joint torques, with each joint's drive, on the same modules).
//!
//! The base wrench is linear in every body's mass m, first moment MS = m c and inertia J about
//! its frame's origin (the form the recursion uses): W(q, qd, qdd) pi = W_B beta, with beta the
//! base parameters (`base_parameters`), the combinations the sensor sees. The readings add a
//! constant offset. The fit runs in four steps:
//!
//! 1. The data, streamed into each axis's square-root information (`square_root.rs`), what the
//!    file's model leaves of the readings as the target: bounded memory, orthogonal rounding.
//! 2. What can be known (`identifiability.rs`): base parameters the offset hides at every
//!    state (the total weight as an Fz offset), held at the file's values (or a declared total
//!    mass); and those this log does not excite apart, which the least-squares fit holds at
//!    the file's values and the robot file leaves to the prior. The rest is identified.
//! 3. Each axis weighed by its noise, estimated from what the fit leaves and iterated: plain
//!    least squares of the identifiable subset, with each parameter's standard deviation.
//! 4. The robot file: every body's ten parameters, the data and a prior towards the file
//!    (which decides only what the data leave open: how beta splits into the bodies, and
//!    weakly excited directions), each body physically possible (`constrained.rs`).

mod constrained;
mod identifiability;
mod square_root;
pub mod torques;
pub mod workflow;

pub use identifiability::AXES;
pub use torques::{
    identify_torque_log, identify_torques, torque_prediction_rms, TorqueFit, TorqueIdentified,
    TorqueLogIdentification, TorqueOptions, TorqueSample, SMOOTHING_GRID,
};
pub use workflow::{
    identify_log, residual_rms, residuals, LogIdentification, LogIdentificationConfig,
};

use dh_core::inertia::{from_inertial_parameters, PARAMETERS};
use dh_core::pseudo_inertia::Vector;
use dh_core::Wrench;
use dh_model::base_parameters::{base_parameters, full_name, full_parameters, BaseParameters};
use dh_model::chain::{link_to_step_frame, BodyInertia, Chain};
use dh_model::{Inertia, Link, Robot};
use identifiability::confounded_with_offset;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use square_root::{triangular_factor, SquareRootData};

/// Parameters per link: m, MSx, MSy, MSz, Jxx, Jxy, Jxz, Jyy, Jyz, Jzz.
const PER_LINK: usize = PARAMETERS;

/// Rounds of noise estimation at most (they converge in three or four).
const NOISE_ROUNDS: usize = 8;

/// One contact-free sample: the joint state and the raw sensor reading in {S} (offset and all).
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    pub wrench: Wrench,
}

/// How far the parameters may plausibly be from the file's (one standard deviation each): what
/// decides the directions the data leave open.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prior {
    /// Of each link's mass.
    pub mass_fraction: f64,
    /// Of each centre of mass, m.
    pub com_offset: f64,
    /// Of each link's inertia tensor, relative to its largest principal moment.
    pub inertia_fraction: f64,
}

impl Prior {
    /// Every setting finite and positive, or which one is not.
    pub fn validate(&self) -> Result<(), String> {
        for (name, value) in [
            ("mass_fraction", self.mass_fraction),
            ("com_offset", self.com_offset),
            ("inertia_fraction", self.inertia_fraction),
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
        }
    }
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

/// What the data say of a base parameter.
#[derive(Clone, Debug, PartialEq)]
pub enum Seen {
    /// Identified, with one standard deviation from the data alone (the prior left out).
    Identified { standard_deviation: f64 },
    /// The sensor offset along these axes reads the same at every state: only their sum is
    /// seen, in any log. Kept at the file's value (or the declared total mass).
    Confounded { offsets: Vec<usize> },
    /// This log does not excite it apart from the others: the least-squares fit keeps the
    /// file's value, the robot file the prior's (near the file's, where the constraint
    /// allows). Another log, moving more joints, could fix it.
    NotExcited,
}

/// A base parameter as identified: what it combines, its value in the file, in the identified
/// robot and in the plain least-squares fit, and what the data say of it.
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifiedBase {
    pub formula: String,
    pub file: f64,
    pub identified: f64,
    pub least_squares: f64,
    pub seen: Seen,
}

impl IdentifiedBase {
    /// One standard deviation from the data, or `None` where they do not fix it.
    pub fn standard_deviation(&self) -> Option<f64> {
        match self.seen {
            Seen::Identified { standard_deviation } => Some(standard_deviation),
            _ => None,
        }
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
        self.base
            .iter()
            .filter(|b| {
                b.standard_deviation()
                    .is_some_and(|sd| sd > 0.1 * b.identified.abs().max(b.file.abs()))
            })
            .collect()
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
        self.base
            .iter()
            .filter_map(|b| match &b.seen {
                Seen::Confounded { offsets } => Some(format!(
                    "{} and {}: only their sum is seen; {} is kept",
                    describe(&b.formula),
                    identifiability::offsets_in_words(offsets),
                    if is_total_mass(&b.formula) {
                        "the file's (or the declared) total mass"
                    } else {
                        "the file's value"
                    }
                )),
                _ => None,
            })
            .collect()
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

/// Whether a base parameter's formula is every body's mass and nothing else.
fn is_total_mass(formula: &str) -> bool {
    formula.split(" + ").all(|term| {
        term.strip_prefix('M')
            .is_some_and(|n| n.parse::<usize>().is_ok())
    })
}

fn describe(formula: &str) -> String {
    if is_total_mass(formula) {
        format!("the total mass ({formula})")
    } else {
        format!("`{formula}`")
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

/// Every body of the chain, the base link (zero where there is none) first.
fn bodies(chain: &Chain) -> Vec<BodyInertia> {
    std::iter::once(chain.base.clone().unwrap_or_else(BodyInertia::zero))
        .chain(chain.steps.iter().map(|s| s.body.clone()))
        .collect()
}

/// The plain least-squares fit of the `columns` of the weighted factor (the rest held at the
/// file), with one standard deviation of each.
struct SubsetFit {
    /// Per column of the factor (zero where held).
    solution: Vec<f64>,
    deviation: Vec<f64>,
}

fn subset_fit(factor: &DMatrix<f64>, columns: &[usize]) -> SubsetFit {
    let total = factor.ncols();
    let target = total - 1;
    let picked = DMatrix::from_fn(factor.nrows(), columns.len() + 1, |r, k| {
        factor[(r, *columns.get(k).unwrap_or(&target))]
    });
    let r = triangular_factor(&picked);
    let size = columns.len();
    let upper = r.view((0, 0), (size, size)).clone_owned();
    let right = r.view((0, size), (size, 1)).clone_owned();
    let mut solution = vec![0.0; total - 1];
    let mut deviation = vec![f64::INFINITY; total - 1];
    if let (Some(x), Some(inverse)) = (
        upper.solve_upper_triangular(&right),
        upper.clone().try_inverse(),
    ) {
        for (k, &c) in columns.iter().enumerate() {
            solution[c] = x[k];
            deviation[c] = inverse.row(k).norm();
        }
    }
    SubsetFit {
        solution,
        deviation,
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

/// The noise per axis that what a fit leaves implies (its residual over the rows less the
/// parameters it spent), floored far below any sensor's.
fn noise_of(residual_squares: &[f64; 6], count: usize, parameters: usize, floor: f64) -> [f64; 6] {
    let freedom = (count as f64 - parameters as f64 / 6.0).max(1.0);
    residual_squares.map(|s| (s / freedom).sqrt().max(floor))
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
        .unwrap_or_else(|| noise_of(&before, count, 6, floor));
    let (mut factor, mut columns, mut fit) = identifiable_fit(&data, &sigma, &held);
    if options.noise.is_none() {
        for _ in 0..NOISE_ROUNDS {
            let offset: [f64; 6] = core::array::from_fn(|a| fit.solution[a]);
            let squares = data.residual_squares(&offset, &fit.solution[6..]);
            let next = noise_of(&squares, count, columns.len(), floor);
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
    let solution = physical_solution(&PhysicalInputs {
        factor: &factor,
        analysis: &analysis,
        bodies: &bodies,
        fixed: &fixed,
        held: &held,
        nominal: &nominal,
        prior: &options.prior,
        total_mass: options.total_mass,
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

/// What the physically consistent fit needs.
struct PhysicalInputs<'a> {
    factor: &'a DMatrix<f64>,
    analysis: &'a BaseParameters,
    bodies: &'a [BodyInertia],
    /// Per body: massless in the file, so held there.
    fixed: &'a [bool],
    /// Per base parameter: held at the file's value (the confounded ones; the total mass at
    /// the declared one, where there is one).
    held: &'a [bool],
    nominal: &'a [f64],
    prior: &'a Prior,
    total_mass: Option<f64>,
}

/// Every body's change from the file and the offset: the weighted data over the full
/// parameters (beta = K pi), the prior, the held base parameters and massless bodies as
/// equalities, and each free body physically possible.
fn physical_solution(inputs: &PhysicalInputs) -> Result<constrained::Solution, String> {
    let factor = inputs.factor;
    let full = inputs.nominal.len();
    let unknowns = full + 6;
    let p = inputs.analysis.len();
    // D: the offsets' columns as they are; the full parameters' through K.
    let mut k_matrix = DMatrix::zeros(p, full);
    for (j, terms) in inputs.analysis.combinations.iter().enumerate() {
        for &(index, a) in terms {
            k_matrix[(j, index)] = a;
        }
    }
    let beta_columns = factor.columns(6, p) * &k_matrix;
    let mut data = DMatrix::zeros(factor.nrows(), unknowns);
    data.columns_mut(0, full).copy_from(&beta_columns);
    data.columns_mut(full, 6).copy_from(&factor.columns(0, 6));
    let target = factor.column(factor.ncols() - 1).clone_owned();
    let mut prior = DVector::zeros(unknowns);
    for (b, body) in inputs.bodies.iter().enumerate() {
        if inputs.fixed[b] {
            continue;
        }
        for (k, scale) in prior_scales(body, inputs.prior).iter().enumerate() {
            prior[PER_LINK * b + k] = 1.0 / scale;
        }
    }
    let mut rows: Vec<(DVector<f64>, f64)> = Vec::new();
    for (b, &fixed) in inputs.fixed.iter().enumerate() {
        if fixed {
            for k in 0..PER_LINK {
                let mut row = DVector::zeros(unknowns);
                row[PER_LINK * b + k] = 1.0;
                rows.push((row, 0.0));
            }
        }
    }
    let file_total: f64 = inputs.bodies.iter().map(|b| b.mass).sum();
    let formulas = inputs.analysis.formulas();
    for (j, &held) in inputs.held.iter().enumerate() {
        if !held {
            continue;
        }
        let mut row = DVector::zeros(unknowns);
        let declared = inputs.total_mass.filter(|_| is_total_mass(&formulas[j]));
        let value = match declared {
            Some(m) => m - file_total,
            None => 0.0,
        };
        row.rows_mut(0, full)
            .copy_from(&k_matrix.row(j).transpose());
        rows.push((row, value));
    }
    let equalities = DMatrix::from_fn(rows.len(), unknowns, |r, c| rows[r].0[c]);
    let equal_to = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
    let nominal: Vec<Vector> = (0..inputs.bodies.len())
        .map(|b| Vector::from_column_slice(&inputs.nominal[PER_LINK * b..PER_LINK * (b + 1)]))
        .collect();
    let free: Vec<bool> = inputs.fixed.iter().map(|f| !f).collect();
    let mut solution = constrained::solve(&constrained::Problem {
        data: &data,
        target: &target,
        prior: &prior,
        equalities: &equalities,
        equal_to: &equal_to,
        nominal: &nominal,
        free: &free,
        nonnegative: &[],
    })?;
    onto_possible(&nominal, &free, &mut solution.delta);
    Ok(solution)
}

/// The barrier keeps each body within a hair (1e-10 of its size) of the cone: onto it.
fn onto_possible(nominal: &[Vector], free: &[bool], delta: &mut DVector<f64>) {
    for (b, body) in nominal.iter().enumerate() {
        if free[b] {
            let p = body + delta.fixed_rows::<PER_LINK>(PER_LINK * b);
            if !dh_core::pseudo_inertia::physically_possible(&p) {
                let onto = dh_core::pseudo_inertia::project(&p) - body;
                delta
                    .fixed_rows_mut::<PER_LINK>(PER_LINK * b)
                    .copy_from(&onto);
            }
        }
    }
}

/// The robot with each identified body back in its link frame, and the joints whose link
/// stays massless.
fn identified_robot(
    robot: &Robot,
    solution: &[f64],
    fixed: &[bool],
) -> Result<(Robot, Vec<String>), String> {
    let mut identified = robot.clone();
    let mut massless = Vec::new();
    if !fixed[0] {
        let base = link_of(solution, (Matrix3::identity(), Vector3::zeros()), None)
            .map_err(|e| format!("base link: {e}"))?;
        identified.base = Some(base);
    }
    for i in 0..fixed.len() - 1 {
        if fixed[i + 1] {
            massless.push(robot.joints[i].name.clone());
            continue;
        }
        let p = &solution[PER_LINK * (i + 1)..PER_LINK * (i + 2)];
        identified.joints[i].link = link_of(
            p,
            link_to_step_frame(robot, i),
            robot.joints[i].link.capsule,
        )
        .map_err(|e| format!("{}: {e}", robot.joints[i].name))?;
    }
    Ok((identified, massless))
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

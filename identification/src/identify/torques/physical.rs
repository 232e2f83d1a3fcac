//! The torque fit's robot file: every body's and drive term's change from the file under the
//! prior (bodies only), the held terms, and the constraints (bodies physically possible,
//! armature, viscous and Coulomb friction non-negative).

use super::super::{constrained, onto_possible, prior_scales, Prior, PER_LINK};
use super::data::drive_index;
use dh_core::pseudo_inertia::Vector;
use dh_model::base_parameters::BaseParameters;
use dh_model::chain::BodyInertia;
use nalgebra::{DMatrix, DVector};

/// What the physically consistent fit needs.
pub struct PhysicalInputs<'a> {
    pub factor: &'a DMatrix<f64>,
    pub analysis: &'a BaseParameters,
    pub bodies: &'a [BodyInertia],
    pub fixed: &'a [bool],
    /// Unknowns held at the file's values: drive terms this log does not excite.
    pub held_drives: &'a [usize],
    pub theta_file: &'a [f64],
    pub coulomb_file: &'a [f64],
    pub prior: &'a Prior,
}

/// Every body's and drive term's change from the file (theta's, then each joint's Coulomb
/// friction's): the weighted data through beta = K theta, the prior on the bodies, massless
/// bodies and unexcited drive terms held, each free body physically possible and armature,
/// viscous and Coulomb friction non-negative.
pub fn physical_solution(inputs: &PhysicalInputs) -> Result<constrained::Solution, String> {
    let factor = inputs.factor;
    let theta_count = inputs.theta_file.len();
    let n = inputs.coulomb_file.len();
    let unknowns = theta_count + n;
    let p = inputs.analysis.len();
    let mut k_matrix = DMatrix::zeros(p, theta_count);
    for (j, terms) in inputs.analysis.combinations.iter().enumerate() {
        for &(index, a) in terms {
            k_matrix[(j, index)] = a;
        }
    }
    let mut data = DMatrix::zeros(factor.nrows(), unknowns);
    data.columns_mut(0, theta_count)
        .copy_from(&(factor.columns(0, p) * &k_matrix));
    data.columns_mut(theta_count, n)
        .copy_from(&factor.columns(p, n));
    let target = factor.column(factor.ncols() - 1).clone_owned();
    let mut prior = DVector::zeros(unknowns);
    let mut rows: Vec<usize> = Vec::new();
    for (b, body) in inputs.bodies.iter().enumerate() {
        if inputs.fixed[b] {
            rows.extend(PER_LINK * b..PER_LINK * (b + 1));
            continue;
        }
        for (k, scale) in prior_scales(body, inputs.prior).iter().enumerate() {
            prior[PER_LINK * b + k] = 1.0 / scale;
        }
    }
    rows.extend(inputs.held_drives.iter().copied());
    let equalities = DMatrix::from_fn(rows.len(), unknowns, |r, c| {
        f64::from(u8::from(rows[r] == c))
    });
    let equal_to = DVector::zeros(rows.len());
    let bodies = inputs.bodies.len();
    let nominal: Vec<Vector> = (0..bodies)
        .map(|b| Vector::from_column_slice(&inputs.theta_file[PER_LINK * b..PER_LINK * (b + 1)]))
        .collect();
    let free: Vec<bool> = inputs.fixed.iter().map(|f| !f).collect();
    let mut nonnegative = Vec::new();
    for i in 0..n {
        for term in [0, 1] {
            let k = drive_index(bodies, i, term);
            nonnegative.push((k, inputs.theta_file[k]));
        }
        nonnegative.push((theta_count + i, inputs.coulomb_file[i]));
    }
    let mut solution = constrained::solve(&constrained::Problem {
        data: &data,
        target: &target,
        prior: &prior,
        equalities: &equalities,
        equal_to: &equal_to,
        nominal: &nominal,
        free: &free,
        nonnegative: &nonnegative,
    })?;
    onto_possible(&nominal, &free, &mut solution.delta);
    Ok(solution)
}

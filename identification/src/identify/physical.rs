//! The identified robot file's fit, the same for every source: every body's (and drive
//! term's) change from the file, and the nuisance unknowns beside them (sensor offsets, Coulomb
//! frictions), from the weighted data through beta = K theta, under the prior towards the file
//! on the bodies, with what is held as equalities (massless bodies, and whatever the caller
//! holds), every free body physically possible and some unknowns non-negative.

use super::bodies::{onto_possible, prior_scales};
use super::{constrained, Prior, PER_LINK};
use dh_core::pseudo_inertia::Vector;
use dh_model::base_parameters::BaseParameters;
use dh_model::chain::BodyInertia;
use nalgebra::{DMatrix, DVector};

/// What the physically consistent fit needs. The unknowns are theta's changes from the file
/// (every body's ten parameters, then any drive terms), then one per entry of `direct`.
pub(super) struct Inputs<'a> {
    /// The weighted triangular factor, its target last.
    pub factor: &'a DMatrix<f64>,
    /// What the factor's combination columns combine (beta = K theta)...
    pub analysis: &'a BaseParameters,
    /// ...and the first of those columns (they are consecutive).
    pub combinations_at: usize,
    /// The factor column of each unknown after theta, taken as it is (offsets, Coulomb).
    pub direct: &'a [usize],
    /// theta of the file.
    pub theta_file: &'a [f64],
    pub bodies: &'a [BodyInertia],
    /// Per body: massless in the file, so held there.
    pub fixed: &'a [bool],
    pub prior: &'a Prior,
    /// Equalities beyond the massless bodies: a row over the unknowns and its value.
    pub held: &'a [(DVector<f64>, f64)],
    /// Unknowns that must stay >= 0, each with its value in the file.
    pub nonnegative: &'a [(usize, f64)],
    /// With a declared total mass: the factor that scales every link (not the base link) to
    /// it, a possible start wherever the file's links are possible.
    pub links_scaled: Option<f64>,
}

impl Inputs<'_> {
    pub fn unknowns(&self) -> usize {
        self.theta_file.len() + self.direct.len()
    }
}

/// K: row j is base parameter j's combination of theta's `count` entries.
pub(super) fn combination_matrix(analysis: &BaseParameters, count: usize) -> DMatrix<f64> {
    let mut k = DMatrix::zeros(analysis.len(), count);
    for (j, terms) in analysis.combinations.iter().enumerate() {
        for &(index, a) in terms {
            k[(j, index)] = a;
        }
    }
    k
}

/// The equality that holds unknown `k` of `unknowns` at its file value.
pub(super) fn unit_row(unknowns: usize, k: usize) -> DVector<f64> {
    let mut row = DVector::zeros(unknowns);
    row[k] = 1.0;
    row
}

/// The equality over `unknowns` that holds combination `j` of `k_matrix` (at `value`, its
/// change from the file).
pub(super) fn combination_row(k_matrix: &DMatrix<f64>, j: usize, unknowns: usize) -> DVector<f64> {
    let mut row = DVector::zeros(unknowns);
    row.rows_mut(0, k_matrix.ncols())
        .copy_from(&k_matrix.row(j).transpose());
    row
}

/// The changes from the file of every unknown.
pub(super) fn solve(inputs: &Inputs) -> Result<constrained::Solution, String> {
    let factor = inputs.factor;
    let theta_count = inputs.theta_file.len();
    let unknowns = inputs.unknowns();
    let k_matrix = combination_matrix(inputs.analysis, theta_count);
    let mut data = DMatrix::zeros(factor.nrows(), unknowns);
    data.columns_mut(0, theta_count)
        .copy_from(&(factor.columns(inputs.combinations_at, inputs.analysis.len()) * &k_matrix));
    for (k, &column) in inputs.direct.iter().enumerate() {
        data.column_mut(theta_count + k)
            .copy_from(&factor.column(column));
    }
    let target = factor.column(factor.ncols() - 1).clone_owned();
    let mut prior = DVector::zeros(unknowns);
    let mut rows: Vec<(DVector<f64>, f64)> = Vec::new();
    for (b, body) in inputs.bodies.iter().enumerate() {
        if inputs.fixed[b] {
            rows.extend((PER_LINK * b..PER_LINK * (b + 1)).map(|k| (unit_row(unknowns, k), 0.0)));
            continue;
        }
        for (k, scale) in prior_scales(body, inputs.prior).iter().enumerate() {
            prior[PER_LINK * b + k] = 1.0 / scale;
        }
    }
    rows.extend(inputs.held.iter().cloned());
    let equalities = DMatrix::from_fn(rows.len(), unknowns, |r, c| rows[r].0[c]);
    let equal_to = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
    let nominal: Vec<Vector> = (0..inputs.bodies.len())
        .map(|b| Vector::from_column_slice(&inputs.theta_file[PER_LINK * b..PER_LINK * (b + 1)]))
        .collect();
    let free: Vec<bool> = inputs.fixed.iter().map(|f| !f).collect();
    let start = inputs.links_scaled.map(|factor| {
        let mut d = DVector::zeros(unknowns);
        let links = PER_LINK..PER_LINK * inputs.bodies.len();
        for k in links {
            d[k] = (factor - 1.0) * inputs.theta_file[k];
        }
        d
    });
    let mut solution = constrained::solve(&constrained::Problem {
        data: &data,
        target: &target,
        prior: &prior,
        equalities: &equalities,
        equal_to: &equal_to,
        nominal: &nominal,
        free: &free,
        nonnegative: inputs.nonnegative,
        start: start.as_ref(),
    })?;
    onto_possible(&nominal, &free, &mut solution.delta);
    Ok(solution)
}

/// The factor that scales every link (not the base link) of `bodies` to the total mass
/// `declared`, where there is one and the links have mass.
pub(super) fn links_scaled(declared: Option<f64>, bodies: &[BodyInertia]) -> Option<f64> {
    let links: f64 = bodies.iter().skip(1).map(|b| b.mass).sum();
    declared
        .filter(|_| links > 0.0)
        .map(|m| (m - bodies[0].mass) / links)
}

//! The combined fit's steps: both sources' weighted rows in one factor, the identifiable
//! subset and its noise iterated, the fit as each source sees it, and what the robot file holds.

use super::super::identifiability::{identifiable_columns, Confounded};
use super::super::least_squares::{noise_of, subset_fit, SubsetFit};
use super::super::physical::{combination_matrix, combination_row, unit_row};
use super::super::square_root::{triangular_factor, SquareRootData};
use super::super::torques::data::TorqueData;
use super::super::{BaseFit, TorqueFit, NOISE_ROUNDS, PER_LINK};
use super::CombinedFit;
use dh_model::base_parameters::BaseParameters;
use dh_model::chain::BodyInertia;
use nalgebra::{DMatrix, DVector};

/// The weighted rows of both sources in one triangular factor over: the six offsets, the P
/// combinations, the N Coulomb frictions' changes from the file, the target.
pub(super) fn weighted(
    sensor: &SquareRootData,
    torques: &TorqueData,
    sigma: (&[f64; 6], &[f64]),
    choice: &[usize],
    coulomb_file: &[f64],
) -> DMatrix<f64> {
    let (p, n) = (sensor.base, coulomb_file.len());
    let columns = 6 + p + n + 1;
    // Each source's own factor, its columns moved to their places in the joint one.
    let base = sensor.weighted(sigma.0);
    let joints = torques.weighted(sigma.1, choice, coulomb_file);
    let mut stacked = DMatrix::zeros(base.nrows() + joints.nrows(), columns);
    stacked
        .view_mut((0, 0), (base.nrows(), 6 + p))
        .copy_from(&base.columns(0, 6 + p));
    stacked
        .column_mut(columns - 1)
        .rows_mut(0, base.nrows())
        .copy_from(&base.column(base.ncols() - 1));
    let below = base.nrows();
    stacked
        .view_mut((below, 6), (joints.nrows(), p + n))
        .copy_from(&joints.columns(0, p + n));
    stacked
        .column_mut(columns - 1)
        .rows_mut(below, joints.nrows())
        .copy_from(&joints.column(joints.ncols() - 1));
    triangular_factor(&stacked)
}

/// What the fit works with at each step.
pub(super) struct Fitting<'a> {
    pub sensor: &'a SquareRootData,
    pub torques: &'a TorqueData,
    pub coulomb_file: &'a [f64],
    /// Per combination: confounded with an offset, so held.
    pub held: &'a [bool],
    /// Combinations that are linear drive terms: offered before the links'.
    pub drive_first: &'a [usize],
    pub choice: &'a [usize],
}

impl Fitting<'_> {
    /// The weighted factor, the identifiable columns (offsets, Coulomb frictions and drive
    /// terms offered first) and their least-squares fit.
    pub fn identifiable(
        &self,
        sigma: (&[f64; 6], &[f64]),
    ) -> (DMatrix<f64>, Vec<usize>, SubsetFit) {
        let factor = weighted(
            self.sensor,
            self.torques,
            sigma,
            self.choice,
            self.coulomb_file,
        );
        let (p, n) = (self.sensor.base, self.coulomb_file.len());
        let free = |j: &usize| !self.held[*j];
        let order = (0..6)
            .chain(6 + p..6 + p + n)
            .chain(self.drive_first.iter().copied().filter(free).map(|j| 6 + j))
            .chain(
                (0..p)
                    .filter(|j| !self.drive_first.contains(j))
                    .filter(free)
                    .map(|j| 6 + j),
            );
        let (columns, _) = identifiable_columns(&factor, order);
        let fit = subset_fit(&factor, &columns);
        (factor, columns, fit)
    }

    /// Residual squares per axis and per joint of a solution over the factor's columns.
    pub fn squares(&self, solution: &[f64]) -> ([f64; 6], Vec<f64>) {
        let p = self.sensor.base;
        let offset: [f64; 6] = core::array::from_fn(|a| solution[a]);
        let delta = &solution[6..6 + p];
        let joints = (0..self.coulomb_file.len())
            .map(|i| {
                let coulomb = self.coulomb_file[i] + solution[6 + p + i];
                self.torques
                    .residual_square(i, delta, coulomb, self.choice[i])
            })
            .collect();
        (self.sensor.residual_squares(&offset, delta), joints)
    }

    /// Each channel's noise re-estimated from the identifiable fit until it settles; `floors`
    /// per source, and whether each source's is estimated (or given, and kept).
    pub fn iterate_noise(
        &self,
        sigma: &mut ([f64; 6], Vec<f64>),
        floors: (f64, f64),
        estimate: (bool, bool),
    ) {
        let channels = 6 + self.coulomb_file.len();
        let count = self.sensor.count;
        for _ in 0..NOISE_ROUNDS {
            let (_, columns, fit) = self.identifiable((&sigma.0, &sigma.1));
            let (axes, joints) = self.squares(&fit.solution);
            let axes = match estimate.0 {
                true => noise_of(&axes, count, columns.len(), channels, floors.0),
                false => sigma.0.to_vec(),
            };
            let joints = match estimate.1 {
                true => noise_of(&joints, count, columns.len(), channels, floors.1),
                false => sigma.1.clone(),
            };
            let change = axes
                .iter()
                .zip(&sigma.0)
                .chain(joints.iter().zip(&sigma.1))
                .fold(0.0f64, |m, (a, b)| m.max((a / b - 1.0).abs()));
            if estimate.0 {
                sigma.0 = core::array::from_fn(|a| axes[a]);
            }
            if estimate.1 {
                sigma.1 = joints;
            }
            if change < 1e-4 {
                break;
            }
        }
    }
}

/// The fit as each source sees it, from a change of the combinations (`delta`, any theta
/// whose combinations change so: each source's own combinations are combinations of the
/// joint ones), offsets and Coulomb frictions.
pub(super) struct Views<'a> {
    pub analysis: &'a BaseParameters,
    pub k_matrix: DMatrix<f64>,
    pub theta_file: &'a [f64],
    pub sensor: BaseParameters,
    pub torques: BaseParameters,
}

impl Views<'_> {
    pub fn of_theta(
        &self,
        theta: &[f64],
        offset: [f64; 6],
        coulomb: &[f64],
        smoothing: &[f64],
    ) -> CombinedFit {
        let links = &theta[..self.sensor.bodies * PER_LINK];
        CombinedFit {
            sensor: BaseFit {
                beta: self.sensor.values(links),
                offset,
            },
            torques: TorqueFit {
                beta: self.torques.values(theta),
                coulomb: coulomb.to_vec(),
                smoothing: smoothing.to_vec(),
            },
        }
    }

    pub fn of_change(
        &self,
        delta: &[f64],
        offset: [f64; 6],
        coulomb: &[f64],
        smoothing: &[f64],
    ) -> Result<CombinedFit, String> {
        let change = self
            .k_matrix
            .clone()
            .svd(true, true)
            .solve(&DVector::from_column_slice(delta), 1e-10)?;
        let theta: Vec<f64> = self
            .theta_file
            .iter()
            .zip(change.iter())
            .map(|(f, d)| f + d)
            .collect();
        debug_assert!(self
            .analysis
            .values(&theta)
            .iter()
            .zip(self.analysis.values(self.theta_file))
            .zip(delta)
            .all(|((a, b), d)| (a - b - d).abs() <= 1e-6 * (1.0 + d.abs())));
        Ok(self.of_theta(&theta, offset, coulomb, smoothing))
    }
}

/// The equalities beyond the massless bodies: drive terms and Coulomb frictions this log does
/// not excite (they have no prior) held at the file's; each confounded combination at the
/// file's, the one the weight hides (with the Fz offset) instead at the declared total mass.
pub(super) fn held_rows(
    analysis: &BaseParameters,
    structure_confounded: &[Confounded],
    held_drives: &[usize],
    total_mass: Option<f64>,
    bodies: &[BodyInertia],
    unknowns: usize,
    theta_count: usize,
) -> Vec<(DVector<f64>, f64)> {
    let mut rows: Vec<(DVector<f64>, f64)> = held_drives
        .iter()
        .map(|&k| (unit_row(unknowns, k), 0.0))
        .collect();
    let k_matrix = combination_matrix(analysis, theta_count);
    let mut declared = total_mass;
    for c in structure_confounded {
        match declared.filter(|_| c.axes.contains(&2)) {
            Some(m) => {
                let mut row = DVector::zeros(unknowns);
                for b in 0..bodies.len() {
                    row[PER_LINK * b] = 1.0;
                }
                let file_total: f64 = bodies.iter().map(|b| b.mass).sum();
                rows.push((row, m - file_total));
                declared = None;
            }
            None => rows.push((combination_row(&k_matrix, c.parameter, unknowns), 0.0)),
        }
    }
    rows
}

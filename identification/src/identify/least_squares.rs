//! Plain least squares of some of a weighted factor's columns (the rest held at the file's
//! values), with each one's standard deviation and their covariance: what the data alone say.

use super::square_root::triangular_factor;
use nalgebra::DMatrix;

/// The plain least-squares fit of some columns of the weighted factor (the rest held at the
/// file), with one standard deviation of each.
pub(super) struct SubsetFit {
    /// Per column of the factor (zero where held).
    pub solution: Vec<f64>,
    /// Per column (infinite where held).
    pub deviation: Vec<f64>,
    /// The fitted columns, and the inverse of their triangular factor (R^-1, so that the
    /// covariance is R^-1 R^-T); empty where the columns are dependent.
    columns: Vec<usize>,
    inverse: DMatrix<f64>,
}

impl SubsetFit {
    /// The covariance of columns `a` and `b`: zero where either is held, `None` where the
    /// fitted columns are dependent.
    pub fn covariance(&self, a: usize, b: usize) -> Option<f64> {
        if self.inverse.is_empty() {
            return None;
        }
        let at = |c: usize| self.columns.iter().position(|&k| k == c);
        Some(match (at(a), at(b)) {
            (Some(i), Some(j)) => self.inverse.row(i).dot(&self.inverse.row(j)),
            _ => 0.0,
        })
    }
}

/// Least squares of the factor's `columns` (its last column is the target).
pub(super) fn subset_fit(factor: &DMatrix<f64>, columns: &[usize]) -> SubsetFit {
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
    let mut kept_inverse = DMatrix::zeros(0, 0);
    if let (Some(x), Some(inverse)) = (
        upper.solve_upper_triangular(&right),
        upper.clone().try_inverse(),
    ) {
        for (k, &c) in columns.iter().enumerate() {
            solution[c] = x[k];
            deviation[c] = inverse.row(k).norm();
        }
        kept_inverse = inverse;
    }
    SubsetFit {
        solution,
        deviation,
        columns: columns.to_vec(),
        inverse: kept_inverse,
    }
}

/// The noise per channel that what a fit leaves implies: each channel's residual square over
/// its `count` rows less its share of the `parameters` the fit spent (spread evenly over its
/// `channels`), floored far below any sensor's.
pub(super) fn noise_of(
    squares: &[f64],
    count: usize,
    parameters: usize,
    channels: usize,
    floor: f64,
) -> Vec<f64> {
    let freedom = (count as f64 - parameters as f64 / channels as f64).max(1.0);
    squares
        .iter()
        .map(|s| (s / freedom).sqrt().max(floor))
        .collect()
}

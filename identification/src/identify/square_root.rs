//! The identification's data as square-root information. Per sensor axis, the upper-triangular
//! R of the QR factorisation of that axis's rows `[1, W_B, y - W_B beta_file]`: the offset's
//! unit column, the base regressor's row, and what the file's model leaves of the reading.
//! Batches of rows are folded into R by Householder reflections that keep it triangular.
//!
//! Why this form: it is orthogonal, so rounding stays at the data's own level however long the
//! log (normal equations square the condition number, and summing raw readings of tonnes
//! drowns grams); it is bounded, (P + 2)^2 numbers per axis whatever the length; and the
//! residual of any fit follows from R alone, |A x - t|^2 = |R [x; -1]|^2, so the noise can be
//! re-estimated and the rows re-weighted without a second pass over the data.

use super::Sample;
use dh_model::base_parameters::{full_regressors, BATCH};
use dh_model::chain::Chain;
use nalgebra::{DMatrix, DVector};

/// Rows gathered per axis before they are folded into its R.
const FOLD_ROWS: usize = 256;

/// Folds `rows` (any number, `r.ncols()` columns) into the upper-triangular `r`: afterwards
/// r^T r gains rows^T rows. `rows` is left zero. Each reflection touches only R's row j and
/// the new rows, so a fold costs about 2 b k^2 for b rows of k columns.
///
/// Each reflection is computed on its column scaled by a power of two near the column's
/// largest entry: exact (the same bits) where nothing under- or overflows, and a column of
/// tiny entries (what earlier reflections leave of a column that repeats another, 1e-160)
/// no longer squares to a subnormal whose reciprocal is infinite.
pub(super) fn fold(r: &mut DMatrix<f64>, rows: &mut DMatrix<f64>) {
    let k = r.ncols();
    let b = rows.nrows();
    for j in 0..k {
        let largest = rows.column(j).amax();
        if largest == 0.0 {
            continue;
        }
        let top = r[(j, j)];
        let exponent = largest.max(top.abs()).log2().floor().clamp(-1000.0, 1000.0);
        let scale = 2f64.powi(-(exponent as i32));
        rows.column_mut(j).scale_mut(scale);
        // The reflection's vector v = [v0, rows(.., j)], scaled; tau = 2 / |v|^2.
        let below: f64 = rows.column(j).norm_squared();
        let norm = ((top * scale).powi(2) + below).sqrt();
        let diagonal = if top >= 0.0 { -norm } else { norm };
        let v0 = top * scale - diagonal;
        let tau = 2.0 / (v0 * v0 + below);
        r[(j, j)] = diagonal / scale;
        for c in j + 1..k {
            let mut dot = v0 * r[(j, c)];
            for i in 0..b {
                dot += rows[(i, j)] * rows[(i, c)];
            }
            let f = tau * dot;
            r[(j, c)] -= f * v0;
            for i in 0..b {
                let v = rows[(i, j)];
                rows[(i, c)] -= f * v;
            }
        }
        rows.column_mut(j).fill(0.0);
    }
}

/// The upper-triangular R of the QR factorisation of `a`.
pub(super) fn triangular_factor(a: &DMatrix<f64>) -> DMatrix<f64> {
    let mut r = DMatrix::zeros(a.ncols(), a.ncols());
    let mut rows = a.clone();
    fold(&mut r, &mut rows);
    r
}

/// One channel's R over its columns, the target last: a sensor axis's (offset, beta_1..beta_P,
/// target) or a joint's (its torque regressor's columns, target).
pub(super) struct AxisFactor {
    pub r: DMatrix<f64>,
    pending: DMatrix<f64>,
    filled: usize,
}

impl AxisFactor {
    pub fn new(columns: usize) -> AxisFactor {
        AxisFactor {
            r: DMatrix::zeros(columns, columns),
            pending: DMatrix::zeros(FOLD_ROWS, columns),
            filled: 0,
        }
    }

    pub fn push(&mut self, row: impl Iterator<Item = f64>) {
        for (c, v) in row.enumerate() {
            self.pending[(self.filled, c)] = v;
        }
        self.filled += 1;
        if self.filled == FOLD_ROWS {
            self.flush();
        }
    }

    pub fn flush(&mut self) {
        if self.filled > 0 {
            let mut rows = self.pending.rows(0, self.filled).clone_owned();
            fold(&mut self.r, &mut rows);
            self.filled = 0;
        }
    }

    /// |A x - t|^2 over this axis's rows, x = [offset, delta beta].
    pub fn residual_square(&self, x: &[f64]) -> f64 {
        let k = self.r.ncols();
        let mut v = DVector::zeros(k);
        v.rows_mut(0, k - 1).copy_from_slice(x);
        v[k - 1] = -1.0;
        (&self.r * v).norm_squared()
    }

    /// The offset that fits this axis's target alone (the mean), and the residual square it
    /// leaves.
    pub fn offset_alone(&self) -> (f64, f64) {
        let k = self.r.ncols();
        let (n, t) = (self.r[(0, 0)], self.r[(0, k - 1)]);
        let total = self.r.column(k - 1).norm_squared();
        if n == 0.0 {
            (0.0, total)
        } else {
            (t / n, (total - t * t).max(0.0))
        }
    }
}

/// The square-root information of every axis, `[fx, fy, fz, mx, my, mz]`.
pub(super) struct SquareRootData {
    pub axes: Vec<AxisFactor>,
    pub count: usize,
    /// P, the base parameters.
    pub base: usize,
}

/// A sample's joint state and reading, waiting for its batch's regressors.
type Pending = ([Vec<f64>; 3], [f64; 6]);

/// The factors as samples arrive one at a time (a fit of several sources streams each sample
/// into each source's data).
pub(super) struct Accumulator<'c> {
    chain: &'c Chain,
    kept: &'c [usize],
    beta_file: &'c [f64],
    data: SquareRootData,
    pending: Vec<Pending>,
}

impl<'c> Accumulator<'c> {
    pub fn new(chain: &'c Chain, kept: &'c [usize], beta_file: &'c [f64]) -> Self {
        let base = kept.len();
        Accumulator {
            chain,
            kept,
            beta_file,
            data: SquareRootData {
                axes: (0..6).map(|_| AxisFactor::new(base + 2)).collect(),
                count: 0,
                base,
            },
            pending: Vec::with_capacity(BATCH),
        }
    }

    /// Sample `index`, checked first.
    pub fn push(&mut self, index: usize, sample: &Sample) -> Result<(), String> {
        let wrench = checked_reading(index, sample, self.chain.steps.len())?;
        self.pending.push((
            [sample.q.to_vec(), sample.qd.to_vec(), sample.qdd.to_vec()],
            wrench,
        ));
        if self.pending.len() == BATCH {
            self.add_batch();
        }
        Ok(())
    }

    pub fn finish(mut self) -> Result<SquareRootData, String> {
        self.add_batch();
        for axis in &mut self.data.axes {
            axis.flush();
        }
        if self.data.count == 0 {
            return Err("no samples".into());
        }
        Ok(self.data)
    }

    fn add_batch(&mut self) {
        let pending = &mut self.pending;
        let regressors = full_regressors(self.chain, pending.len(), |k| pending[k].0.clone());
        for (w, (_, wrench)) in regressors.iter().zip(pending.iter()) {
            for (a, axis) in self.data.axes.iter_mut().enumerate() {
                let row: Vec<f64> = self
                    .kept
                    .iter()
                    .map(|&c| if c < w.ncols() { w[(a, c)] } else { 0.0 })
                    .collect();
                let predicted: f64 = row.iter().zip(self.beta_file).map(|(w, b)| w * b).sum();
                let target = wrench[a] - predicted;
                axis.push(
                    std::iter::once(1.0)
                        .chain(row.iter().copied())
                        .chain(std::iter::once(target)),
                );
            }
        }
        self.data.count += pending.len();
        pending.clear();
    }
}

impl SquareRootData {
    /// The factors over `samples`, each checked first (an error names the first bad one);
    /// `kept` are the base parameters' columns of the full regressor (an index past its
    /// columns is a term the base never sees, a drive's: zero) and `beta_file` their values in
    /// the file.
    pub fn accumulate<'a>(
        chain: &Chain,
        kept: &[usize],
        beta_file: &[f64],
        samples: impl IntoIterator<Item = Sample<'a>>,
    ) -> Result<SquareRootData, String> {
        let mut accumulator = Accumulator::new(chain, kept, beta_file);
        for (index, sample) in samples.into_iter().enumerate() {
            accumulator.push(index, &sample)?;
        }
        accumulator.finish()
    }

    /// Columns of the weighted factor: the six offsets, then the P base parameters, then the
    /// target.
    pub fn columns(&self) -> usize {
        self.base + 7
    }

    /// The rows of every axis, weighted by 1 / sigma of that axis, in one factor over
    /// [`SquareRootData::columns`].
    pub fn weighted(&self, sigma: &[f64; 6]) -> DMatrix<f64> {
        let p = self.base;
        let columns = self.columns();
        let k = p + 2;
        let mut stacked = DMatrix::zeros(6 * k, columns);
        for (a, axis) in self.axes.iter().enumerate() {
            let scale = 1.0 / sigma[a];
            for r in 0..k {
                stacked[(a * k + r, a)] = scale * axis.r[(r, 0)];
                for j in 0..p {
                    stacked[(a * k + r, 6 + j)] = scale * axis.r[(r, 1 + j)];
                }
                stacked[(a * k + r, columns - 1)] = scale * axis.r[(r, k - 1)];
            }
        }
        triangular_factor(&stacked)
    }

    /// |residual|^2 per axis of a fit: `offset` and `delta_beta` (from the file's beta).
    pub fn residual_squares(&self, offset: &[f64; 6], delta_beta: &[f64]) -> [f64; 6] {
        core::array::from_fn(|a| {
            let x: Vec<f64> = std::iter::once(offset[a])
                .chain(delta_beta.iter().copied())
                .collect();
            self.axes[a].residual_square(&x)
        })
    }

    /// RMS per axis of a fit's residual.
    pub fn rms(&self, offset: &[f64; 6], delta_beta: &[f64]) -> [f64; 6] {
        self.residual_squares(offset, delta_beta)
            .map(|s| (s / self.count as f64).sqrt())
    }
}

/// The sample's wrench as an array, if its joint state has `n` values and every value is
/// finite and within the plausibility limits (`dh_core::SAMPLE_LIMITS`): refused before
/// solving, so that an absurd sample cannot turn the solution into NaN.
fn checked_reading(index: usize, sample: &Sample, n: usize) -> Result<[f64; 6], String> {
    if sample.q.len() != n || sample.qd.len() != n || sample.qdd.len() != n {
        return Err(format!("sample {index} has not {n} joint values"));
    }
    let wrench = sample.wrench.to_array();
    dh_core::SAMPLE_LIMITS
        .check(sample.q, sample.qd, sample.qdd, &wrench)
        .map_err(|why| format!("sample {index}: {why}"))?;
    Ok(wrench)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A column of entries so small that their squares underflow (1e-160) folds into a
    /// finite factor, the same as that column scaled up and R's row scaled back.
    #[test]
    fn columns_of_rounding_sized_entries_stay_finite() {
        let mut random = dh_model::random::SplitMix(5);
        let a = DMatrix::from_fn(40, 4, |_, c| {
            random.uniform(-1.0, 1.0) * if c == 2 { 1e-160 } else { 1.0 }
        });
        let r = triangular_factor(&a);
        assert!(r.iter().all(|v| v.is_finite()), "{r}");
        let mut scaled = a.clone();
        scaled.column_mut(2).scale_mut(1e160);
        let reference = triangular_factor(&scaled);
        for i in 0..4 {
            for j in 0..4 {
                let unscale = if j == 2 { 1e-160 } else { 1.0 };
                let expected = reference[(i, j)] * unscale;
                assert!(
                    (r[(i, j)] - expected).abs() <= 1e-12 * expected.abs().max(unscale),
                    "{i} {j}: {} vs {expected}",
                    r[(i, j)]
                );
            }
        }
    }

    /// R from folds in uneven batches is nalgebra's R up to the rows' signs: R^T R is A^T A.
    #[test]
    fn folding_in_batches_gives_the_factor_of_the_whole() {
        let mut random = dh_model::random::SplitMix(3);
        let a = DMatrix::from_fn(700, 9, |_, c| random.uniform(-1.0, 1.0) * (c + 1) as f64);
        let mut r = DMatrix::zeros(9, 9);
        for (start, len) in [(0, 1), (1, 300), (301, 17), (318, 382)] {
            let mut rows = a.rows(start, len).clone_owned();
            fold(&mut r, &mut rows);
        }
        let expected = a.transpose() * &a;
        let found = r.transpose() * &r;
        assert!((found - &expected).norm() <= 1e-12 * expected.norm());
        for i in 0..9 {
            for j in 0..i {
                assert_eq!(r[(i, j)], 0.0);
            }
        }
        let reference = a.qr().r();
        for i in 0..9 {
            assert!(
                (r[(i, i)].abs() - reference[(i, i)].abs()).abs() < 1e-10 * reference[(i, i)].abs()
            );
        }
    }

    #[test]
    fn a_column_of_tiny_entries_folds_without_underflow() {
        let a = DMatrix::from_row_slice(
            3,
            3,
            &[1.0, 1e-160, 2.0, 2.0, 2e-160, -1.0, 3.0, -1e-160, 0.5],
        );
        let r = triangular_factor(&a);
        assert!(r.iter().all(|v| v.is_finite()), "{r}");
        let expected = a.transpose() * &a;
        let found = r.transpose() * &r;
        for i in 0..3 {
            for j in 0..3 {
                let scale = (expected[(i, i)] * expected[(j, j)]).sqrt();
                assert!(
                    (found[(i, j)] - expected[(i, j)]).abs() <= 1e-12 * scale,
                    "{i} {j}: {found} {expected}"
                );
            }
        }
        // Ordinary columns: the same bits as the plain reflection (scaling by a power of two
        // is exact).
        let mut random = dh_model::random::SplitMix(5);
        let b = DMatrix::from_fn(40, 5, |_, c| {
            random.uniform(-1.0, 1.0) * 10f64.powi(c as i32)
        });
        let plain = plain_factor(&b);
        assert_eq!(triangular_factor(&b), plain);
    }

    /// The reflection without scaling, as `fold` computed it before.
    fn plain_factor(a: &DMatrix<f64>) -> DMatrix<f64> {
        let k = a.ncols();
        let mut r = DMatrix::zeros(k, k);
        let mut rows = a.clone();
        let b = rows.nrows();
        for j in 0..k {
            let below: f64 = rows.column(j).norm_squared();
            if below == 0.0 {
                continue;
            }
            let top: f64 = r[(j, j)];
            let norm = (top * top + below).sqrt();
            let diagonal = if top >= 0.0 { -norm } else { norm };
            let v0 = top - diagonal;
            let tau = 2.0 / (v0 * v0 + below);
            r[(j, j)] = diagonal;
            for c in j + 1..k {
                let mut dot = v0 * r[(j, c)];
                for i in 0..b {
                    dot += rows[(i, j)] * rows[(i, c)];
                }
                let f = tau * dot;
                r[(j, c)] -= f * v0;
                for i in 0..b {
                    let v = rows[(i, j)];
                    rows[(i, c)] -= f * v;
                }
            }
            rows.column_mut(j).fill(0.0);
        }
        r
    }
}

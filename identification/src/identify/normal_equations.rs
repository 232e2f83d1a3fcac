//! The identification's data as normal equations: each sample's regressor row per axis (the
//! full parameters, then the sensor offset's unit column) summed into W^T W, W^T y and y^T y,
//! one set per axis, so that the residual RMS of any solution follows from the sums alone:
//! (W x - y)^2 = x^T (W^T W) x - 2 x^T W^T y + y^T y.

use super::{Sample, PER_LINK};
use dh_model::base_parameters::{full_regressors, BATCH};
use dh_model::chain::Chain;
use nalgebra::{DMatrix, DVector};

/// Beyond these magnitudes a sample is no robot's: |q| rad (m), |qd| rad/s, |qdd| rad/s^2,
/// each wrench component N (N*m). Refused before solving, so that an absurd sample cannot
/// turn the solution into NaN.
const SAMPLE_LIMITS: [f64; 4] = [1e4, 1e4, 1e6, 1e10];

/// One axis's sums over the samples.
pub(super) struct AxisSums {
    /// W^T W.
    pub normal: DMatrix<f64>,
    /// W^T y.
    pub rhs: DVector<f64>,
    /// y^T y.
    pub square: f64,
}

/// The sums of every axis, `[fx, fy, fz, mx, my, mz]`, over `count` samples.
pub(super) struct DataSums {
    pub per_axis: Vec<AxisSums>,
    pub count: usize,
    /// How many full parameters come before the offset's six unknowns.
    pub full: usize,
}

/// A sample's joint state and reading, waiting for its batch's regressors.
type Pending = ([Vec<f64>; 3], [f64; 6]);

impl DataSums {
    /// The sums over `samples`, each checked first; an error names the first bad sample.
    pub fn accumulate<'a>(
        chain: &Chain,
        samples: impl IntoIterator<Item = Sample<'a>>,
    ) -> Result<DataSums, String> {
        let n = chain.steps.len();
        let full = PER_LINK * (n + 1);
        let unknowns = full + 6;
        let mut sums = DataSums {
            per_axis: (0..6)
                .map(|_| AxisSums {
                    normal: DMatrix::zeros(unknowns, unknowns),
                    rhs: DVector::zeros(unknowns),
                    square: 0.0,
                })
                .collect(),
            count: 0,
            full,
        };
        // The regressors of BATCH samples at a time (one pass of the recursion on lanes), then
        // each sample's rank-one updates of the sums in place.
        let mut pending: Vec<Pending> = Vec::with_capacity(BATCH);
        for (index, sample) in samples.into_iter().enumerate() {
            let wrench = checked_reading(index, &sample, n)?;
            pending.push((
                [sample.q.to_vec(), sample.qd.to_vec(), sample.qdd.to_vec()],
                wrench,
            ));
            if pending.len() == BATCH {
                sums.add_batch(chain, &mut pending);
            }
        }
        sums.add_batch(chain, &mut pending);
        if sums.count == 0 {
            return Err("no samples".into());
        }
        Ok(sums)
    }

    /// Adds the pending samples' rank-one updates, and empties `pending`.
    fn add_batch(&mut self, chain: &Chain, pending: &mut Vec<Pending>) {
        let full = self.full;
        let unknowns = full + 6;
        let mut column = DVector::<f64>::zeros(unknowns);
        let mut row = DMatrix::<f64>::zeros(6, unknowns);
        for a in 0..6 {
            row[(a, full + a)] = 1.0;
        }
        let regressors = full_regressors(chain, pending.len(), |k| pending[k].0.clone());
        for (w, (_, wrench)) in regressors.iter().zip(pending.iter()) {
            row.view_mut((0, 0), (6, full)).copy_from(w);
            for (a, axis) in self.per_axis.iter_mut().enumerate() {
                column.copy_from(&row.row(a).transpose());
                axis.normal.ger(1.0, &column, &column, 1.0);
                axis.rhs.axpy(wrench[a], &column, 1.0);
                axis.square += wrench[a] * wrench[a];
            }
        }
        self.count += pending.len();
        pending.clear();
    }

    /// W^T W and W^T y of all axes together.
    pub fn total(&self) -> (DMatrix<f64>, DVector<f64>) {
        let unknowns = self.full + 6;
        let mut normal = DMatrix::<f64>::zeros(unknowns, unknowns);
        let mut rhs = DVector::<f64>::zeros(unknowns);
        for axis in &self.per_axis {
            normal += &axis.normal;
            rhs += &axis.rhs;
        }
        (normal, rhs)
    }

    /// RMS per axis of the residual `W x - y` over the samples.
    pub fn rms(&self, x: &DVector<f64>) -> [f64; 6] {
        core::array::from_fn(|a| {
            let AxisSums {
                normal,
                rhs,
                square,
            } = &self.per_axis[a];
            let residual_square = (x.transpose() * normal * x)[0] - 2.0 * x.dot(rhs) + square;
            (residual_square.max(0.0) / self.count as f64).sqrt()
        })
    }

    /// The offset that, with the full parameters `nominal`, fits the data best: the mean
    /// residual of each axis.
    pub fn offset_alone(&self, nominal: &[f64]) -> [f64; 6] {
        let full = self.full;
        let mut offset = [0.0; 6];
        for (a, axis) in self.per_axis.iter().enumerate() {
            let predicted: f64 = (0..full)
                .map(|k| axis.normal[(full + a, k)] * nominal[k])
                .sum();
            offset[a] = (axis.rhs[full + a] - predicted) / self.count as f64;
        }
        offset
    }
}

/// The sample's wrench as an array, if its joint state has `n` values and every value is
/// finite and within [`SAMPLE_LIMITS`].
fn checked_reading(index: usize, sample: &Sample, n: usize) -> Result<[f64; 6], String> {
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
    Ok(wrench)
}

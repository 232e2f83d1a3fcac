//! The statistics the studies report, each written once: percentiles (medians, 95th),
//! detections and other fractions, maxima, root mean squares.

/// The `p`-th percentile of `values` (`p` in 0..=100): the sorted value nearest to that rank.
/// `None` for no values.
pub fn percentile(values: &[f64], p: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let k = ((p / 100.0) * (sorted.len() - 1) as f64).round() as usize;
    Some(sorted[k])
}

/// The median of `values` ([`percentile`] 50).
pub fn median(values: &[f64]) -> Option<f64> {
    percentile(values, 50.0)
}

/// The 95th percentile of `values`.
pub fn p95(values: &[f64]) -> Option<f64> {
    percentile(values, 95.0)
}

/// `count` of `total` as a fraction; 0 when there is nothing to count.
pub fn fraction(count: usize, total: usize) -> f64 {
    count as f64 / total.max(1) as f64
}

/// The largest of `values`; `None` for no values.
pub fn max(values: &[f64]) -> Option<f64> {
    values.iter().copied().reduce(f64::max)
}

/// Of a number of contact trials, how many were detected.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Detections {
    pub detected: usize,
    pub trials: usize,
}

impl Detections {
    /// Counts one trial.
    pub fn add(&mut self, detected: bool) {
        self.trials += 1;
        self.detected += usize::from(detected);
    }

    /// Both counts together.
    pub fn and(self, other: Detections) -> Detections {
        Detections {
            detected: self.detected + other.detected,
            trials: self.trials + other.trials,
        }
    }

    /// The fraction detected.
    pub fn rate(&self) -> f64 {
        fraction(self.detected, self.trials)
    }
}

/// The root mean square of `K` components over values that each count `weight` times: over
/// samples (weight 1), or pooled from the RMS of several parts (each weighted by its samples).
#[derive(Clone, Copy, Debug)]
pub struct RootMeanSquare<const K: usize> {
    sums: [f64; K],
    weight: f64,
}

impl<const K: usize> Default for RootMeanSquare<K> {
    fn default() -> Self {
        RootMeanSquare {
            sums: [0.0; K],
            weight: 0.0,
        }
    }
}

impl<const K: usize> RootMeanSquare<K> {
    pub fn add(&mut self, values: &[f64; K], weight: f64) {
        for (sum, v) in self.sums.iter_mut().zip(values) {
            *sum += v * v * weight;
        }
        self.weight += weight;
    }

    /// The RMS per component; zero with nothing added.
    pub fn value(&self) -> [f64; K] {
        self.sums.map(|s| (s / self.weight.max(1.0)).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_take_the_nearest_rank() {
        let values = [5.0, 1.0, 4.0, 2.0, 3.0];
        assert_eq!(median(&values), Some(3.0));
        assert_eq!(p95(&values), Some(5.0));
        assert_eq!(percentile(&values, 0.0), Some(1.0));
        assert_eq!(median(&[]), None);
        assert_eq!(max(&values), Some(5.0));
        assert_eq!(max(&[]), None);
    }

    #[test]
    fn pooled_rms_is_the_rms_of_all_samples() {
        let mut parts = RootMeanSquare::<1>::default();
        parts.add(&[(5.0f64 / 2.0).sqrt()], 2.0); // samples 1 and 2
        parts.add(&[3.0], 1.0);
        let mut samples = RootMeanSquare::<1>::default();
        for v in [1.0, 2.0, 3.0] {
            samples.add(&[v], 1.0);
        }
        assert!((parts.value()[0] - samples.value()[0]).abs() < 1e-12);
        assert_eq!(RootMeanSquare::<2>::default().value(), [0.0; 2]);
        assert_eq!(fraction(0, 0), 0.0);
        let mut d = Detections::default();
        d.add(true);
        d.add(false);
        assert_eq!((d.rate(), d.and(d).trials), (0.5, 4));
    }
}

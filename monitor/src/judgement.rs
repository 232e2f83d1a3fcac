//! A base monitor's six axes against their thresholds, judged alike by the collision monitor
//! (its filtered compensated wrench) and the base momentum monitor (its residual).

use dh_core::math::sqrt;

/// The filtered wrench against the thresholds.
pub(crate) struct Judgement {
    /// The axis furthest above its threshold, and |value| / threshold there.
    pub(crate) axis: usize,
    pub(crate) ratio: f64,
    /// Above threshold: on one axis, or on all together (`combined_threshold`).
    pub(crate) above: bool,
    /// Below the release level on every axis.
    pub(crate) quiet: bool,
}

impl Judgement {
    /// `filtered` is judged; `sample` (this sample's own unfiltered wrench) must be loud too,
    /// at least at the release level (`release_ratio` times the threshold) on some axis, for
    /// the sample to count as above: the filter spreads one outlier over the samples after it
    /// (140 N made 47, 31 and 21 N with the collision monitor's defaults, three samples above
    /// 20 N), but those samples' own readings are quiet. `combined_threshold` (0: off) raises
    /// the six axes together: sqrt(sum over the axes of (value / threshold)^2) above it.
    pub(crate) fn of(
        (release_ratio, combined_threshold): (f64, f64),
        filtered: &[f64; 6],
        sample: &[f64; 6],
        threshold: &[f64; 6],
    ) -> Judgement {
        let release = release_ratio;
        let loud = (0..6).any(|k| sample[k].abs() >= release * threshold[k]);
        let (axis, ratio) = (0..6)
            .map(|k| (k, filtered[k].abs() / threshold[k]))
            .fold((0, 0.0), |best, x| if x.1 > best.1 { x } else { best });
        let combined = sqrt(
            (0..6)
                .map(|k| (filtered[k] / threshold[k]) * (filtered[k] / threshold[k]))
                .sum::<f64>(),
        );
        let limit = combined_threshold;
        Judgement {
            axis,
            ratio,
            above: loud && (ratio > 1.0 || (limit > 0.0 && combined > limit)),
            quiet: (0..6).all(|k| filtered[k].abs() < release * threshold[k]),
        }
    }
}

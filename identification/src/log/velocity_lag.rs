//! The lag of a logged velocity behind the logged positions.
//!
//! A controller's qd is its own estimate, low-passed as it runs (causally), so it trails the
//! motion by the filter's delay: about the time constant of a first-order filter at the
//! frequencies robots move at. The torques belong to the row's time, so a lagging qd puts the
//! friction's turn, and through the qdd estimated from it the inertial torque, a lag behind
//! them: on the KR 1000's first axis, 1 ms of lag behind point-to-point moves costs 130 N*m
//! RMS (`validation/drive_identification/`). The positions, read from the encoders at the
//! row's time, have no such lag, so it shows between qd and the derivative of q, both
//! low-passed by the derivative filter (zero phase, so it adds none):
//! `qd(t) = q'(t - lag)`, to first order `qd - q' = -lag qdd`. Each moving joint's lag is
//! fitted by least squares over the samples away from the ends, and the joints' lags pooled
//! by their inverse variances.

use super::{cubic_at, differentiate_joint, zero_phase_low_pass, Grid, Log};

/// A lag of the logged qd behind the derivative of q, s, and its standard deviation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelocityLag {
    pub seconds: f64,
    pub deviation: f64,
}

impl VelocityLag {
    /// Whether the lag is worth taking out: beyond four standard deviations and a twentieth
    /// of the sample step.
    pub(super) fn significant(&self, step: f64) -> bool {
        self.seconds.abs() > (4.0 * self.deviation).max(0.05 * step)
    }
}

/// The lag of `log.qd` behind the derivative of `log.q`, on `grid` if the stamps are uneven
/// (else on the rows, `step` apart), both filtered at `cutoff`; `None` if no joint moves.
pub(super) fn velocity_lag(
    log: &Log,
    grid: Option<&Grid>,
    step: f64,
    cutoff: f64,
) -> Option<VelocityLag> {
    let dof = log.q.first()?.len();
    // Within three periods of the cut-off of an end, the filter sees its extension as much as
    // the log.
    let margin = (3.0 / (cutoff * step)).ceil() as usize;
    let (mut weighted, mut weights) = (0.0, 0.0);
    for j in 0..dof {
        let series = |signal: &[Vec<f64>]| -> Vec<f64> {
            match grid {
                Some(grid) => (grid.times.iter())
                    .map(|&s| cubic_at(&log.t, |i| signal[i][j], s))
                    .collect(),
                None => signal.iter().map(|row| row[j]).collect(),
            }
        };
        let (q, qd) = (series(&log.q), series(&log.qd));
        if q.len() < 2 * margin + 10 {
            return None;
        }
        let (position_rate, _) = differentiate_joint(&q, step, cutoff, false);
        let velocity = zero_phase_low_pass(&qd, step, cutoff);
        let (acceleration, _) = differentiate_joint(&qd, step, cutoff, false);
        let kept = margin..q.len() - margin;
        let (mut cross, mut square) = (0.0, 0.0);
        for k in kept.clone() {
            cross += (velocity[k] - position_rate[k]) * acceleration[k];
            square += acceleration[k] * acceleration[k];
        }
        if square <= 0.0 || square.is_nan() {
            continue;
        }
        let lag = -cross / square;
        let mut residual = 0.0;
        let mut speed = 0.0;
        for k in kept.clone() {
            residual += (velocity[k] - position_rate[k] + lag * acceleration[k]).powi(2);
            speed += velocity[k] * velocity[k];
        }
        // A floor at the rounding of the velocity, for exact data.
        let count = kept.len() as f64;
        let noise = (residual / (count - 1.0)).max(1e-30 * speed / count);
        // The lag's variance as if the samples were independent; the pooled figure corrects
        // for their correlation once.
        let variance = noise / square;
        weighted += lag / variance;
        weights += 1.0 / variance;
    }
    if weights <= 0.0 || weights.is_nan() {
        return None;
    }
    // Neighbouring samples share the filter's noise: about one in 1 / (2 cutoff step) is
    // independent.
    let correlated = (1.0 / (2.0 * cutoff * step)).max(1.0);
    Some(VelocityLag {
        seconds: weighted / weights,
        deviation: (correlated / weights).sqrt(),
    })
}

/// The logged qd moved back by `lag`: each row's the cubic through the logged values at its
/// time plus the lag.
pub(super) fn remove_lag(log: &mut Log, lag: f64) {
    let dof = log.qd.first().map_or(0, Vec::len);
    let shifted: Vec<Vec<f64>> = (log.t.iter())
        .map(|&t| {
            (0..dof)
                .map(|j| cubic_at(&log.t, |i| log.qd[i][j], t + lag))
                .collect()
        })
        .collect();
    log.qd = shifted;
}

#[cfg(test)]
mod tests {
    use crate::log::{read_log, DerivativeFilter};

    /// Two joints' sines (0.4 and 0.9 Hz), the logged qd the velocity through a first-order
    /// low-pass of time constant `lag` (steady state: attenuated by 1 / sqrt(1 + (w lag)^2),
    /// delayed by atan(w lag) / w), 10 s at 1 kHz, stamps jittering when `jitter`, q with six
    /// significant digits; tau_j is 100 times joint j's true qdd.
    fn log(lag: f64, jitter: bool) -> String {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut text = String::from("t,q1,q2,qd1,qd2,tau1,tau2\n");
        let joints = [(0.7, 0.4, 0.3), (0.5, 0.9, 1.1)];
        let mut t = 0.0;
        while t < 10.0 {
            let mut q = Vec::new();
            let mut qd = Vec::new();
            let mut tau = Vec::new();
            for &(a, hz, phase) in &joints {
                let w = std::f64::consts::TAU * hz;
                let angle = w * t + phase;
                q.push(format!("{:.5e}", 0.3 + a * angle.sin()));
                let delay = (w * lag).atan();
                let gain = 1.0 / (1.0 + (w * lag).powi(2)).sqrt();
                qd.push((gain * a * w * (angle - delay).cos()).to_string());
                tau.push((-100.0 * a * w * w * angle.sin()).to_string());
            }
            text += &format!("{t},{},{},{}\n", q.join(","), qd.join(","), tau.join(","));
            t += match jitter {
                true => rng.random_range(0.7e-3..1.3e-3),
                false => 1e-3,
            };
        }
        text
    }

    /// The qdd estimated from the logged qd against the motion's, RMS over the rows 0.2 s or
    /// more from the ends, as a fraction of the amplitude (the worse joint).
    fn qdd_error(text: &str) -> (f64, Option<super::VelocityLag>, Vec<String>) {
        let log = read_log("lag.csv", text, 2, &DerivativeFilter::default()).unwrap();
        let tau = log.tau.as_ref().unwrap();
        let rows: Vec<usize> = (0..log.t.len())
            .filter(|&k| log.t[k] > 0.2 && log.t[k] < 9.8)
            .collect();
        let worst = (0..2)
            .map(|j| {
                let amplitude = [
                    0.7 * (0.8f64 * std::f64::consts::PI).powi(2),
                    0.5 * (1.8f64 * std::f64::consts::PI).powi(2),
                ][j];
                let sum: f64 = rows
                    .iter()
                    .map(|&k| (log.qdd[k][j] - tau[k][j] / 100.0).powi(2))
                    .sum();
                (sum / rows.len() as f64).sqrt() / amplitude
            })
            .fold(0.0, f64::max);
        (worst, log.report.velocity_lag, log.notes())
    }

    /// A qd lagging 1 ms: the lag is found (0.99999 ms, +- 4e-5 ms) and taken out, and qdd
    /// misses the motion's by 1.8e-5 of its amplitude RMS (without the lag 6.6e-6; the rest is
    /// the filter's attenuation, (w lag)^2 / 2); left in, the lag would cost w lag, 5.7e-3 at
    /// 0.9 Hz. A qd without lag is left as logged. Even and jittering stamps alike.
    #[test]
    fn a_lagging_velocity_is_found_and_moved_back() {
        for jitter in [false, true] {
            let (without, none, _) = qdd_error(&log(0.0, jitter));
            assert!(none.is_none(), "{none:?}");
            let (with, found, notes) = qdd_error(&log(1e-3, jitter));
            let found = found.expect("a lag");
            assert!((found.seconds - 1e-3).abs() < 1e-6, "{found:?}");
            assert!(found.deviation < 1e-6, "{found:?}");
            assert!(without < 1e-5 && with < 3e-5, "{with} {without}");
            let notes = notes.join("\n");
            assert!(
                notes.contains("the logged qd lags the derivative of q by 1.00"),
                "{notes}"
            );
        }
    }
}

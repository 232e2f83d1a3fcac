//! Grasps and releases: the payload the monitor compensates with, and how it changes.
//!
//! The controller announces a change ([`CollisionMonitor::begin_payload_change`](super::CollisionMonitor::begin_payload_change)) when
//! the gripper closes or opens. For [`PayloadChangeConfig::settle_time`] the monitor then
//! watches nothing: the part leaves the table (or the fixture takes it) and the base sees
//! forces that are neither payload nor collision. Then it estimates the new payload from the
//! contact-free samples of the following motion, compensating with the running estimate and
//! detecting with thresholds [`PayloadChangeConfig::threshold_factor`] times the usual ones, so
//! that a contact during the change is still raised (and its samples are kept out of the
//! estimate). After [`PayloadChangeConfig::estimation_time`] it adopts the estimate and detects
//! as before. A payload step nobody announced is a wrench like any contact's: it raises one.

use super::{Compensation, Status};
use crate::{EstimatorConfig, Payload, PayloadEstimate, PayloadEstimator, RobotDynamics, Wrench};

/// How the monitor handles an announced payload change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PayloadChangeConfig {
    /// How long after the announcement nothing is watched, s: the grasp or release itself.
    pub settle_time: f64,
    /// Contact-free time over which the new payload is estimated before it is adopted, s.
    pub estimation_time: f64,
    /// While the payload is estimated, thresholds are this many times the usual ones (the
    /// running estimate is not yet exact).
    pub threshold_factor: f64,
    /// Samples between updates of the running estimate that compensates during the change.
    pub reestimate_samples: u32,
    /// While the payload is estimated, each axis's threshold also grows by this many standard
    /// deviations of what the running estimate predicts there (its uncertainty along the
    /// current motion): what the motion has not yet shown of the payload raises no alarm.
    pub uncertainty_gate: f64,
    /// Noise and range of the estimator.
    pub estimator: EstimatorConfig,
}

impl Default for PayloadChangeConfig {
    fn default() -> Self {
        PayloadChangeConfig {
            settle_time: 0.5,
            estimation_time: 2.0,
            threshold_factor: 3.0,
            reestimate_samples: 100,
            uncertainty_gate: 6.0,
            estimator: EstimatorConfig::KR1000,
        }
    }
}

/// Where an announced change is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PayloadPhase {
    /// Announced; the next sample starts the settling time.
    Announced,
    /// Nothing is watched until this time, s.
    Settling { until: f64 },
    /// Estimating since this time, s, from this many contact-free samples.
    Estimating { since: f64, samples: u32 },
}

/// A change in progress.
#[derive(Clone, Debug)]
pub(super) struct PayloadChange {
    pub(super) prior: Payload,
    pub(super) phase: PayloadPhase,
    pub(super) estimator: PayloadEstimator,
    /// What compensates while the change lasts: the prior, then the running estimate.
    pub(super) running: Payload,
    /// The running estimate with its covariance, once there is one.
    pub(super) estimate: Option<PayloadEstimate>,
}

/// How a sample during a change is watched.
// Made and taken apart once per sample, never stored: its size does not matter.
#[allow(clippy::large_enum_variant)]
pub(super) enum Watch {
    /// Not at all: the change is settling, or its first samples only feed the estimator.
    Nothing(PayloadPhase),
    /// Contacts are detected, with this compensation.
    With(Compensation),
}

/// A sample's joint positions, velocities and accelerations.
type JointState<'a, const N: usize> = (&'a [f64; N], &'a [f64; N], &'a [f64; N]);

impl PayloadChange {
    /// Moves the change on to the sample at `t` (`unbiased`: the raw wrench less the bias) and
    /// says how that sample is watched.
    pub(super) fn watch<R: RobotDynamics<N>, const N: usize>(
        &mut self,
        robot: &R,
        settings: &PayloadChangeConfig,
        t: f64,
        unbiased: &Wrench,
        (q, qd, qdd): JointState<N>,
    ) -> Watch {
        if self.phase == PayloadPhase::Announced {
            self.phase = PayloadPhase::Settling {
                until: t + settings.settle_time,
            };
        }
        match self.phase {
            // Nothing is watched: the time moves on, the filter and any contact start afresh
            // when the estimation begins.
            PayloadPhase::Settling { until } if t < until => return Watch::Nothing(self.phase),
            PayloadPhase::Settling { .. } => {
                self.phase = PayloadPhase::Estimating {
                    since: t,
                    samples: 0,
                };
                self.estimator.reset(&self.prior);
                self.running = self.prior;
                self.estimate = None;
            }
            _ => {}
        }
        // Until the first running estimate the prior may be far off (a release, a part of
        // unknown mass): the samples only feed the estimator.
        if let PayloadPhase::Estimating { since, samples } = self.phase {
            if samples < settings.reestimate_samples {
                let mut samples = samples;
                if self.estimator.observe(robot, q, qd, qdd, unbiased).is_ok() {
                    samples += 1;
                }
                if samples == settings.reestimate_samples {
                    if let Ok(estimate) = self.estimator.estimate() {
                        self.running = estimate.payload;
                        self.estimate = Some(estimate);
                    }
                }
                self.phase = PayloadPhase::Estimating { since, samples };
                return Watch::Nothing(self.phase);
            }
        }
        // What the running estimate cannot yet tell along this motion widens the thresholds.
        let extra = self.estimate.as_ref().map_or([0.0; 6], |estimate| {
            let y = robot.payload_regressor(q, qd, qdd);
            estimate
                .prediction_deviation(&y)
                .map(|d| settings.uncertainty_gate * d)
        });
        Watch::With(Compensation {
            payload: self.running,
            threshold_scale: settings.threshold_factor,
            extra_threshold: extra,
            track_bias: false,
        })
    }

    /// Feeds an accepted sample's contact-free reading to the estimator; the estimate to
    /// adopt once the estimation time is over.
    pub(super) fn observe<R: RobotDynamics<N>, const N: usize>(
        &mut self,
        robot: &R,
        settings: &PayloadChangeConfig,
        status: &Status,
        t: f64,
        unbiased: &Wrench,
        (q, qd, qdd): JointState<N>,
    ) -> Option<PayloadEstimate> {
        let PayloadPhase::Estimating { since, samples } = self.phase else {
            return None;
        };
        // A contact's samples (and those rising towards one) stay out of the estimate.
        let quiet = !status.in_contact && status.compensated.is_finite();
        let above = (0..6).any(|k| status.compensated[k].abs() > status.threshold[k]);
        let mut samples = samples;
        if quiet && !above && self.estimator.observe(robot, q, qd, qdd, unbiased).is_ok() {
            samples += 1;
            if samples % settings.reestimate_samples.max(1) == 0 {
                if let Ok(estimate) = self.estimator.estimate() {
                    self.running = estimate.payload;
                }
            }
        }
        self.phase = PayloadPhase::Estimating { since, samples };
        if t - since >= settings.estimation_time && samples > 0 {
            return self.estimator.estimate().ok();
        }
        None
    }
}

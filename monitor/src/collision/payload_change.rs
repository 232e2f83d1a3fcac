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

use crate::{EstimatorConfig, Payload, PayloadEstimate, PayloadEstimator};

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

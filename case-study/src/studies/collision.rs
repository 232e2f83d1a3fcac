//! Collision detection by the base sensor on the simulated contacts with the exact model
//! (`validation/collision/`), printed beside the mismatched robot's ([`super::mismatch`]), and
//! how many of the 100 N contacts no detector could catch within 10 ms.

use super::mismatch::MismatchStudy;
use crate::data::{load_collision, Sensor, COLLISION};
use crate::detection::{evaluate, write_table, DetectionResults, ORACLE_SNR_NEEDED};
use crate::settings::{exact_model_config, settings_json, HOUR, NOISE_REPEATS};
use crate::Robot;
use dh_dynamics::MonitorConfig;

/// The exact model's detection.
pub struct CollisionStudy {
    /// The exact model's settings ([`exact_model_config`]).
    pub config: MonitorConfig,
    pub exact_model: DetectionResults,
}

impl CollisionStudy {
    /// Every trial of [`COLLISION`] replayed [`NOISE_REPEATS`] times and the contact-free
    /// cycles for [`HOUR`], against `robot` (the robot file's model) as the truth, read by
    /// `sensor`.
    pub fn run(robot: &dh_dynamics::Robot, sensor: Sensor) -> Result<Self, String> {
        let config = exact_model_config();
        let data = load_collision(COLLISION, sensor)?;
        let exact_model = evaluate(&Robot, &data, robot, config, 2026, NOISE_REPEATS, HOUR);
        Ok(CollisionStudy {
            config,
            exact_model,
        })
    }

    /// The detection table with the mismatched robot's column beside (same settings), and the
    /// share of contacts beyond any detector's 10 ms.
    pub fn report(&self, mismatch: &MismatchStudy, out: &mut String) {
        write_table(
            out,
            &self.config,
            &[
                ("exact model", &self.exact_model),
                ("model mismatch", &mismatch.exact_thresholds),
            ],
        );
        outln!(
            out,
            "  exact model: {:.1} % of the 100 N contacts show too little at the base in their first 10 ms for any \
             detector to catch them by then (an ideal matched filter's SNR below {})",
            100.0 * self.exact_model.beyond_10ms_for_any_detector_100n,
            ORACLE_SNR_NEEDED
        );
    }

    /// `summary.json`'s `collision`: the exact model's figures and settings (the mismatched
    /// robot's are added under it by [`MismatchStudy::summary`]).
    pub fn summary(&self) -> serde_json::Value {
        let mut collision = self.exact_model.summary();
        collision["monitor"] = settings_json(&self.config);
        collision["delays_are_for"] =
            "100 N contacts, ramps and impacts, from onset to the event".into();
        collision["fraction_100n_no_detector_catches_within_10ms"] =
            self.exact_model.beyond_10ms_for_any_detector_100n.into();
        serde_json::json!({ "collision": collision })
    }
}

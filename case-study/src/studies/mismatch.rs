//! Collision detection on the simulated contacts of a robot that differs from its file (2 %
//! mass, 10 mm centres of mass; `validation/collision/mismatch/`): with the exact model's
//! settings, with thresholds raised until it stops raising false alarms (what mismatch costs),
//! and with the model identified from its contact-free excitation (what identification buys
//! back).

use crate::data::{load_collision, Dataset, Row, Sensor, COLLISION_MISMATCH};
use crate::detection::{evaluate, write_table, DetectionResults};
use crate::measurement::Measurement;
use crate::settings::{exact_model_config, identified_model_config, HOUR, NOISE_REPEATS};
use crate::{Robot, N};
use dh_dynamics::{MonitorConfig, RuntimeRobot, Wrench};
use dh_identification::Identified;

/// The mismatched robot's detection three ways.
pub struct MismatchStudy {
    /// The exact model's settings ([`exact_model_config`]) and what they give.
    pub config: MonitorConfig,
    pub exact_thresholds: DetectionResults,
    /// The raised thresholds and what they give.
    pub raised: MonitorConfig,
    pub raised_thresholds: DetectionResults,
    /// The model identified from the mismatched robot's contact-free excitation.
    pub identified: Identified,
    /// Its settings ([`identified_model_config`]) and what it gives.
    pub identified_config: MonitorConfig,
    pub identified_model: DetectionResults,
}

/// Identifies the model from the dataset's contact-free excitation (every `every`-th sample),
/// measured as every other run is (noise, offset, quantisation, encoders). The accelerations
/// stay the controller's (its file model's forward dynamics of its feed-forward): recomputing
/// them with the identified model made the residual far worse (up to 530 N*m), since the base
/// wrench pins down what the base sees of each link, not the joint-space inertia that forward
/// dynamics needs.
pub fn identify(
    data: &Dataset,
    model: &dh_dynamics::Robot,
    seed: u64,
    every: usize,
) -> Result<Identified, String> {
    use dh_identification::{identify, IdentifyOptions, Sample};
    let rows = data
        .identification
        .as_ref()
        .ok_or("the dataset has no identification run")?;
    let mut sensor = Measurement::new(seed);
    /// A row as measured: encoder positions and the sensor's reading.
    struct Measured<'a> {
        q: [f64; N],
        row: &'a Row,
        wrench: Wrench,
    }
    let measured: Vec<Measured> = rows
        .iter()
        .map(|row| Measured {
            q: Measurement::encoder(&row.q),
            row,
            wrench: sensor.sensor(&row.wrench, row.t),
        })
        .collect();
    let samples = measured.iter().step_by(every.max(1)).map(|m| Sample {
        q: &m.q,
        qd: &m.row.qd,
        qdd: &m.row.qdd,
        wrench: m.wrench,
    });
    identify(model, samples, &IdentifyOptions::default())
}

impl MismatchStudy {
    /// Every evaluation on [`COLLISION_MISMATCH`], each trial replayed [`NOISE_REPEATS`] times
    /// and the contact-free cycles for [`HOUR`], against `robot` (the robot file's model).
    pub fn run(robot: &dh_dynamics::Robot, sensor: Sensor) -> Result<Self, String> {
        let data = load_collision(COLLISION_MISMATCH, sensor)?;
        let config = exact_model_config();
        let exact_thresholds = evaluate(&Robot, &data, robot, config, 2027, NOISE_REPEATS, HOUR);
        // What mismatch costs: thresholds raised until it stops raising false alarms.
        let raised = MonitorConfig {
            force_threshold: 250.0,
            moment_threshold: 800.0,
            dynamic_fraction: 0.03,
            combined_threshold: 0.0,
            ..config
        };
        let raised_thresholds = evaluate(&Robot, &data, robot, raised, 2028, NOISE_REPEATS, HOUR);
        // What identification buys back: the model identified from 20 s of contact-free
        // excitation of the mismatched robot, then the exact model's settings.
        let identified = identify(&data, robot, 2029, 1)?;
        let identified_config = identified_model_config();
        let model = RuntimeRobot::<N>::new(identified.robot.clone()).map_err(|e| e.to_string())?;
        let identified_model = evaluate(
            &model,
            &data,
            robot,
            identified_config,
            2030,
            NOISE_REPEATS,
            HOUR,
        );
        Ok(MismatchStudy {
            config,
            exact_thresholds,
            raised,
            raised_thresholds,
            identified,
            identified_config,
            identified_model,
        })
    }

    /// The raised thresholds' table, the identification, the identified model's table (the
    /// exact settings' column is printed beside the exact model's, by
    /// [`super::collision::CollisionStudy::report`]).
    pub fn report(&self, out: &mut String) {
        write_table(
            out,
            &self.raised,
            &[("model mismatch, raised thresholds", &self.raised_thresholds)],
        );
        outln!(
            out,
            "\nIdentified from {} contact-free samples of the mismatched robot: residual RMS per axis {} -> {} (N, N*m)",
            self.identified.samples,
            fmt_axes(&self.identified.rms_before),
            fmt_axes(&self.identified.rms_after),
        );
        write_table(
            out,
            &self.identified_config,
            &[("model mismatch, identified", &self.identified_model)],
        );
    }

    /// Its part of `summary.json`'s `collision`: `model_mismatch`,
    /// `model_mismatch_raised_thresholds` and `model_mismatch_identified`.
    pub fn summary(&self) -> serde_json::Value {
        let mut identified = self
            .identified_model
            .summary_with_settings(&self.identified_config);
        identified["identification"] = serde_json::json!({
            "samples": self.identified.samples,
            "residual_rms_before": self.identified.rms_before.to_vec(),
            "residual_rms_after": self.identified.rms_after.to_vec(),
        });
        serde_json::json!({ "collision": {
            "model_mismatch": self.exact_thresholds.summary(),
            "model_mismatch_raised_thresholds":
                self.raised_thresholds.summary_with_settings(&self.raised),
            "model_mismatch_identified": identified,
        }})
    }

    /// The identified robot as a robot file.
    pub fn identified_yaml(&self) -> String {
        dh_dynamics::model::robot_file::to_yaml(
            &self.identified.robot,
            "kuka_kr1000_titan_identified",
            "robots/kuka_kr1000.yaml with inertial parameters identified from the simulated mismatched robot's contact-free excitation",
        )
    }
}

fn fmt_axes(values: &[f64; 6]) -> String {
    format!(
        "[{}]",
        values
            .iter()
            .map(|v| format!("{v:.1}"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

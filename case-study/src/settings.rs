//! The base monitor's settings that several studies share, how long they replay, and how
//! `summary.json` records a monitor's settings.

use dh_dynamics::MonitorConfig;

/// How often the collision studies replay each contact trial with fresh noise.
pub const NOISE_REPEATS: usize = 8;
/// The collision-free runs last a simulated hour.
pub const HOUR: f64 = 3600.0;

/// The monitor's settings for the exact model, from the sensor's noise (sigma = 5 N and
/// 5 N*m per sample; about 2.3 after the 2 ms filter): per-axis thresholds of 15 N and 18 N*m
/// (6.5 and 8 sigma), the six axes together at 0.85 of that (the contact shows on several
/// axes, noise does not), 0.1 % of the dynamic wrench for the model's rounding and the
/// servo's small corrections, 2 samples of debounce: no false alarm in three simulated hours
/// at four noise seeds, where every lower setting tried raised some.
pub fn exact_model_config() -> MonitorConfig {
    MonitorConfig {
        force_threshold: 15.0,
        moment_threshold: 18.0,
        dynamic_fraction: 0.001,
        filter_time_constant: 0.002,
        debounce_samples: 2,
        combined_threshold: 0.85,
        impulse_window: 0.15,
        ..MonitorConfig::default()
    }
}

/// The settings for the mismatched robot's identified model: the residual left is the
/// controller's own (its feed-forward still uses the file's model, and the servo's correction
/// of that moves the robot off the acceleration it hands over: up to 12 N and 28 N*m on the
/// production cycles), so thresholds of 32 N / 55 N*m and 0.5 % of the dynamic wrench; no
/// false alarm in three simulated hours at three noise seeds.
pub fn identified_model_config() -> MonitorConfig {
    MonitorConfig {
        force_threshold: 32.0,
        moment_threshold: 55.0,
        dynamic_fraction: 0.005,
        ..exact_model_config()
    }
}

/// `config` as `summary.json` records it.
pub fn settings_json(config: &MonitorConfig) -> serde_json::Value {
    serde_json::json!({
        "force_threshold_n": config.force_threshold,
        "moment_threshold_nm": config.moment_threshold,
        "dynamic_fraction": config.dynamic_fraction,
        "filter_time_constant_s": config.filter_time_constant,
        "debounce_samples": config.debounce_samples,
        "combined_threshold": config.combined_threshold,
        "impulse_window_s": config.impulse_window,
        "bias_time_constant_s": config.bias_time_constant,
    })
}

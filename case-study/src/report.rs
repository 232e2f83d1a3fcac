//! What the case study prints and writes besides the figures: the article's Table 2 and the
//! collision tables on standard output, `summary.json` and the identified robot file.

use crate::carrying::{carrying_config, CarryingResults};
use crate::evaluation::{self, CollisionStudy, Compensation, Results};
use crate::{Robot, AXES};
use dh_dynamics::MonitorConfig;
use std::fmt::Write as _;
use std::path::Path;

/// The article's Table 2 gives maximum errors between these values over the six axes.
pub const ARTICLE_RANGE_PCT: (f64, f64) = (2.478, 4.967);

/// Writes `text` to `name` in `out`.
pub fn write(out: &Path, name: &str, text: &str) -> Result<(), String> {
    std::fs::write(out.join(name), text)
        .map_err(|e| format!("cannot write {}: {e}", out.join(name).display()))
}

fn print_table(title: &str, errors: &[f64; 6]) {
    println!("\n{title}");
    println!("  axis       ours [%]    article [%]");
    for (axis, e) in AXES.iter().zip(errors) {
        println!(
            "  {axis:<4} {e:>14.3e}    {:.3} to {:.3}",
            ARTICLE_RANGE_PCT.0, ARTICLE_RANGE_PCT.1
        );
    }
}

/// Table 2 for the exact and the estimated state, and the compensated reading's maxima.
pub fn print_compensation(c: &Compensation) {
    let (residual, residual_estimated) = (&c.residual, &c.residual_estimated);
    println!(
        "KUKA KR 1000 titan case study: {} logged steps over {:.1} s, MuJoCo simulation as the reference",
        c.samples.len(),
        c.samples.last().map_or(0.0, |s| s.t)
    );
    print_table(
        "Table 2, simulator's exact joint state (max error per axis):",
        &c.exact_errors,
    );
    print_table(
        "Table 2, velocities and accelerations estimated from 1 kHz encoder positions:",
        &c.estimated_errors,
    );
    println!("\nCompensated reading raw - compensation, max |.| per axis:");
    println!("  exact state:     force [N] {:>10.3e} {:>10.3e} {:>10.3e}   moment [N*m] {:>10.3e} {:>10.3e} {:>10.3e}",
        residual[0], residual[1], residual[2], residual[3], residual[4], residual[5]);
    println!("  estimated state: force [N] {:>10.3e} {:>10.3e} {:>10.3e}   moment [N*m] {:>10.3e} {:>10.3e} {:>10.3e}",
        residual_estimated[0], residual_estimated[1], residual_estimated[2], residual_estimated[3], residual_estimated[4], residual_estimated[5]);
}

/// The collision tables, in the order the evaluations build on each other.
pub fn print_collision_study(s: &CollisionStudy) {
    print_collision(
        &s.config,
        &[
            ("exact model", &s.exact_model),
            ("model mismatch", &s.mismatch),
        ],
    );
    println!(
        "  exact model: {:.1} % of the 100 N contacts show too little at the base in their first 10 ms for any \
         detector to catch them by then (an ideal matched filter's SNR below {})",
        100.0 * s.exact_model.beyond_10ms_for_any_detector_100n,
        evaluation::ORACLE_SNR_NEEDED
    );
    print_collision(
        &s.raised,
        &[("model mismatch, raised thresholds", &s.mismatch_raised)],
    );
    println!(
        "\nIdentified from {} contact-free samples of the mismatched robot: residual RMS per axis {} -> {} (N, N*m)",
        s.identified.samples,
        fmt_axes(&s.identified.rms_before),
        fmt_axes(&s.identified.rms_after),
    );
    print_collision(
        &s.identified_config,
        &[("model mismatch, identified", &s.mismatch_identified)],
    );
}

/// The identified robot as a robot file.
pub fn identified_yaml(s: &CollisionStudy) -> String {
    dh_dynamics::model::robot_file::to_yaml(
        &s.identified.robot,
        "kuka_kr1000_titan_identified",
        "robots/kuka_kr1000.yaml with inertial parameters identified from the simulated mismatched robot's contact-free excitation",
    )
}

fn json_array(values: &[f64]) -> serde_json::Value {
    serde_json::Value::from(values.to_vec())
}

/// `summary.json`: every figure the README quotes.
pub fn summary(
    c: &Compensation,
    s: &CollisionStudy,
    carrying: &CarryingResults,
) -> serde_json::Value {
    let mut collision_summary = collision_json(
        &s.config,
        &s.exact_model,
        &s.mismatch,
        &s.raised,
        &s.mismatch_raised,
    );
    let mut with_identified = collision_results_json(&s.mismatch_identified);
    with_identified["monitor"] = monitor_json(&s.identified_config);
    with_identified["identification"] = serde_json::json!({
        "samples": s.identified.samples,
        "residual_rms_before": json_array(&s.identified.rms_before),
        "residual_rms_after": json_array(&s.identified.rms_after),
    });
    collision_summary["model_mismatch_identified"] = with_identified;
    serde_json::json!({
        "robot": Robot::NAME,
        "samples": c.samples.len(),
        "table2": {
            "force_error_pct": json_array(&c.exact_errors[..3]),
            "moment_error_pct": json_array(&c.exact_errors[3..]),
        },
        "table2_estimated_state": {
            "force_error_pct": json_array(&c.estimated_errors[..3]),
            "moment_error_pct": json_array(&c.estimated_errors[3..]),
            "estimator": "second-order backward differences of 1 kHz joint positions",
        },
        "residual_max": {
            "force_n": json_array(&c.residual[..3]),
            "moment_nm": json_array(&c.residual[3..]),
        },
        "residual_max_estimated_state": {
            "force_n": json_array(&c.residual_estimated[..3]),
            "moment_nm": json_array(&c.residual_estimated[3..]),
        },
        "article_table2_range_pct": [ARTICLE_RANGE_PCT.0, ARTICLE_RANGE_PCT.1],
        "collision": collision_summary,
        "payload": payload_json(carrying),
        "collision_carrying": collision_carrying_json(carrying),
    })
}

fn payload_json(r: &CarryingResults) -> serde_json::Value {
    let max = |v: &[f64]| {
        v.iter()
            .copied()
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))
    };
    serde_json::json!({
        "grasps": r.mass_error_pct.len(),
        "grasps_not_adopted": r.grasps_not_adopted,
        "mass_error_pct_p95": CarryingResults::p95(&r.mass_error_pct),
        "mass_error_pct_max": max(&r.mass_error_pct),
        "com_error_mm_p95": CarryingResults::p95(&r.com_error_mm),
        "com_error_mm_max": max(&r.com_error_mm),
        "seconds_to_estimate": max(&r.seconds_to_estimate),
        "nominal_mass_error_pct_p95": CarryingResults::p95(&r.nominal_mass_error_pct),
        "nominal_com_error_mm_p95": CarryingResults::p95(&r.nominal_com_error_mm),
        "release_mass_kg_p95": CarryingResults::p95(&r.release_mass_kg),
        "monitor": monitor_json(&carrying_config()),
    })
}

fn collision_carrying_json(r: &CarryingResults) -> serde_json::Value {
    serde_json::json!({
        "detection_rate_200n": r.detection_rate(200.0),
        "detection_rate_200n_carrying_900kg_and_more": r.heavy_200n.0 as f64 / r.heavy_200n.1.max(1) as f64,
        "trials_200n_carrying_900kg_and_more": r.heavy_200n.1,
        "delay_ms_p95_200n": CarryingResults::p95(&r.delays_ms_200n),
        "false_positives": r.false_positives,
        "collision_free_seconds": r.collision_free_seconds,
        "false_alarms_before_onset_in_trials": r.false_alarms_before_onset_in_trials,
        "detection_rate_by_force": r.by_force.iter().map(|&(force, detected, trials)| serde_json::json!({
            "force_n": force,
            "rate": detected as f64 / trials.max(1) as f64,
            "trials": trials,
        })).collect::<Vec<_>>(),
    })
}

/// Prints the carrying evaluation.
pub fn print_carrying(r: &CarryingResults) {
    let fmt = |v: Option<f64>| v.map_or("-".to_owned(), |v| format!("{v:.3}"));
    println!("\nCarrying loads of 100 to 1000 kg (payload announced at each grasp and release, estimated, adopted):");
    println!(
        "  grasps: {} adopted, {} not; mass error p95 {} % (entered load {} %), COM error p95 {} mm (entered {} mm), {} s from grasp to adoption",
        r.mass_error_pct.len(),
        r.grasps_not_adopted,
        fmt(CarryingResults::p95(&r.mass_error_pct)),
        fmt(CarryingResults::p95(&r.nominal_mass_error_pct)),
        fmt(CarryingResults::p95(&r.com_error_mm)),
        fmt(CarryingResults::p95(&r.nominal_com_error_mm)),
        fmt(r.seconds_to_estimate.iter().copied().reduce(f64::max)),
    );
    for &(force, detected, trials) in &r.by_force {
        println!("  {force} N contacts while carrying: {detected} of {trials} raised");
    }
    println!(
        "  200 N contacts while carrying 900 kg or more: {} of {} raised",
        r.heavy_200n.0, r.heavy_200n.1
    );
    println!(
        "  contact-free: {} false alarms in {:.0} s; {} alarms before onset in the trials",
        r.false_positives, r.collision_free_seconds, r.false_alarms_before_onset_in_trials
    );
}

/// [`summary`] as pretty-printed JSON with a final newline.
pub fn summary_text(
    c: &Compensation,
    s: &CollisionStudy,
    carrying: &CarryingResults,
    identification: &crate::identification::IdentificationStudy,
    fused: &crate::fused::FusedStudy,
) -> Result<String, String> {
    let mut value = summary(c, s, carrying);
    if let Some(map) = value.as_object_mut() {
        map.insert("identification".into(), identification.summary());
        map.insert("collision_fused".into(), fused.summary());
    }
    let mut text = serde_json::to_string_pretty(&value).map_err(|e| e.to_string())?;
    let _ = writeln!(text);
    Ok(text)
}

fn collision_results_json(r: &Results) -> serde_json::Value {
    serde_json::json!({
        "detection_rate_100n": r.detection_rate(100.0),
        "delay_ms_p95": r.delay_ms_p95_100n,
        "delay_ms_p95_impacts": r.delay_ms_p95_of(true),
        "delay_ms_p95_ramps": r.delay_ms_p95_of(false),
        "delay_ms_median": r.delay_ms_median_100n,
        "false_positives": r.false_positives,
        "collision_free_seconds": r.collision_free_seconds,
        "false_alarms_before_onset_in_trials": r.trial_false_alarms,
        "localisation_error_mm_median": r.localisation_error_mm_median,
        "localisation_error_mm_p90": r.localisation_error_mm_p90,
        "localisation_error_mm_median_100n_and_up": r.localisation_error_mm_median_100n_up,
        "localisation_error_mm_median_ramps_100n_and_up": r.localisation_error_mm_median_ramps,
        "localisation_error_mm_median_impacts_100n_and_up": r.localisation_error_mm_median_impacts,
        "localised_on_the_right_link": r.on_link_fraction,
        "localised_contacts": r.localised_contacts,
        "localisation_error_mm_median_line_of_action": r.localisation_error_mm_median_line,
        "localisation_error_mm_median_by_force": r.by_force.iter().map(|f| serde_json::json!({
            "force_n": f.force_n,
            "ramp": f.localisation_median(false),
            "impact": f.localisation_median(true),
        })).collect::<Vec<_>>(),
        "unreachable_contacts_left_out": r.unreachable_contacts,
        "detection_rate_by_force": r.by_force.iter().map(|f| serde_json::json!({
            "force_n": f.force_n,
            "ramp": f.ramp.0 as f64 / f.ramp.1.max(1) as f64,
            "impact": f.impact.0 as f64 / f.impact.1.max(1) as f64,
            "all": r.detection_rate(f.force_n),
            "trials": f.ramp.1 + f.impact.1,
        })).collect::<Vec<_>>(),
    })
}

fn monitor_json(config: &MonitorConfig) -> serde_json::Value {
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

fn collision_json(
    config: &MonitorConfig,
    exact: &Results,
    mismatch: &Results,
    raised: &MonitorConfig,
    mismatch_raised: &Results,
) -> serde_json::Value {
    let mut value = collision_results_json(exact);
    value["model_mismatch"] = collision_results_json(mismatch);
    let mut with_raised = collision_results_json(mismatch_raised);
    with_raised["monitor"] = monitor_json(raised);
    value["model_mismatch_raised_thresholds"] = with_raised;
    value["monitor"] = monitor_json(config);
    value["delays_are_for"] = "100 N contacts, ramps and impacts, from onset to the event".into();
    value["fraction_100n_no_detector_catches_within_10ms"] =
        exact.beyond_10ms_for_any_detector_100n.into();
    value
}

fn print_collision(config: &MonitorConfig, columns: &[(&str, &Results)]) {
    println!(
        "\nCollision detection (thresholds {} N / {} N*m + {} of the dynamic wrench, axes together {}, {} ms filter, {} samples debounce):",
        config.force_threshold, config.moment_threshold, config.dynamic_fraction, config.combined_threshold, config.filter_time_constant * 1e3, config.debounce_samples
    );
    let first = columns[0].1;
    println!(
        "  peak force   ramps detected   impacts detected   {}",
        columns
            .iter()
            .map(|c| format!("{:<16}", c.0))
            .collect::<String>()
    );
    for (k, f) in first.by_force.iter().enumerate() {
        let rates: String = columns
            .iter()
            .map(|(_, r)| {
                format!(
                    "{:<16}",
                    format!(
                        "{:.1} %",
                        100.0 * r.detection_rate(r.by_force[k].force_n).unwrap_or(0.0)
                    )
                )
            })
            .collect();
        println!(
            "  {:>7.0} N   {:>4}/{:<4}        {:>4}/{:<4}          {rates}",
            f.force_n, f.ramp.0, f.ramp.1, f.impact.0, f.impact.1
        );
    }
    let mm = |v: Option<f64>| v.map_or("n/a".to_owned(), |v| format!("{v:.0} mm"));
    for (label, r) in columns {
        println!(
            "  {label}, median localisation error (contact impulse fitted to the capsules): {}",
            r.by_force
                .iter()
                .map(|f| format!(
                    "{:.0} N ramps {} impacts {}",
                    f.force_n,
                    mm(f.localisation_median(false)),
                    mm(f.localisation_median(true))
                ))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    for (label, r) in columns {
        let ms = |v: Option<f64>| v.map_or("n/a".to_owned(), |v| format!("{v:.1} ms"));
        println!(
            "  {label}: 100 N detected {:.1} %, delay median {} p95 {} (impacts {}, ramps {}); {} false positives in {:.0} s without contact; \
             localisation error median {} (>= 100 N: {}; ramps {}, impacts {}; p90 {}), right link {:.0} % ({} contacts; {} unreachable ones left out); {} alarms before onset",
            100.0 * r.detection_rate(100.0).unwrap_or(0.0),
            ms(r.delay_ms_median_100n),
            ms(r.delay_ms_p95_100n),
            ms(r.delay_ms_p95_of(true)),
            ms(r.delay_ms_p95_of(false)),
            r.false_positives,
            r.collision_free_seconds,
            mm(r.localisation_error_mm_median),
            mm(r.localisation_error_mm_median_100n_up),
            mm(r.localisation_error_mm_median_ramps),
            mm(r.localisation_error_mm_median_impacts),
            mm(r.localisation_error_mm_p90),
            100.0 * r.on_link_fraction,
            r.localised_contacts,
            r.unreachable_contacts,
            r.trial_false_alarms
        );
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

//! The source article's case study on the KUKA KR 1000 titan, against a MuJoCo simulation in
//! the role of ADAMS (`validation/case_study.py` made the data; see its header for the
//! trajectory, controller and integrator).
//!
//! `cargo run --release --example kuka_case_study [-- --out DIR]`
//!
//! Prints the article's Table 2 (maximum error per axis, in percent, of the theoretical
//! compensation against the simulated sensor: 100 max_t |theory - simulation| divided by
//! max_t |simulation|) for the simulator's exact joint state and for a state estimated from the
//! encoder positions alone, plus the compensated reading (raw - compensation). Writes plots and
//! `summary.json` to DIR (default `target/kuka_case_study`).

mod collision;
mod svg;

use dh_dynamics::{MonitorConfig, RuntimeRobot, Wrench};
use std::fmt::Write as _;
use std::path::PathBuf;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");

use KukaKr1000Titan as Robot;
const N: usize = Robot::DOF;
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/validation/case_study");
const AXES: [&str; 6] = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"];
/// The collision-free run lasts a simulated hour.
const HOUR: f64 = 3600.0;
/// The article's Table 2 gives maximum errors between these values over the six axes.
const ARTICLE_RANGE_PCT: (f64, f64) = (2.478, 4.967);

/// One logged instant of the simulation.
struct Sample {
    t: f64,
    q: [f64; N],
    qd: [f64; N],
    qdd: [f64; N],
    sensor: Wrench,
}

fn read_csv(name: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let path = format!("{DATA}/{name}");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {path}: {e}"))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or(format!("{path}: empty"))?
        .split(',')
        .map(str::to_owned)
        .collect();
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let row: Result<Vec<f64>, _> = line.split(',').map(str::parse).collect();
        let row = row.map_err(|e| format!("{path}:{}: {e}", i + 2))?;
        if row.len() != header.len() {
            return Err(format!(
                "{path}:{}: {} values for {} columns",
                i + 2,
                row.len(),
                header.len()
            ));
        }
        rows.push(row);
    }
    Ok((header, rows))
}

fn load_simulation() -> Result<Vec<Sample>, String> {
    let (header, rows) = read_csv("kuka_simulation.csv")?;
    if header.len() != 1 + 3 * N + 6 {
        return Err(format!(
            "kuka_simulation.csv: expected {} columns, found {}",
            1 + 3 * N + 6,
            header.len()
        ));
    }
    let take = |row: &[f64], at: usize| -> [f64; N] { std::array::from_fn(|i| row[at + i]) };
    Ok(rows
        .iter()
        .map(|r| Sample {
            t: r[0],
            q: take(r, 1),
            qd: take(r, 1 + N),
            qdd: take(r, 1 + 2 * N),
            sensor: Wrench::from_array(std::array::from_fn(|i| r[1 + 3 * N + i])),
        })
        .collect())
}

/// Joint positions sampled at 1 kHz, as encoders give them.
fn load_encoder() -> Result<(f64, Vec<[f64; N]>), String> {
    let (_, rows) = read_csv("kuka_encoder_1khz.csv")?;
    if rows.len() < 4 {
        return Err("kuka_encoder_1khz.csv: too few samples".into());
    }
    let dt = rows[1][0] - rows[0][0];
    Ok((
        dt,
        rows.iter()
            .map(|r| std::array::from_fn(|i| r[1 + i]))
            .collect(),
    ))
}

/// Velocity and acceleration at sample k from positions up to k only (causal, as a controller
/// has them): second-order backward differences, errors of order dt^2.
fn estimate(positions: &[[f64; N]], k: usize, dt: f64) -> Option<([f64; N], [f64; N])> {
    if k < 3 || k >= positions.len() {
        return None;
    }
    let p = |j: usize, i: usize| positions[k - j][i];
    let qd = std::array::from_fn(|i| (3.0 * p(0, i) - 4.0 * p(1, i) + p(2, i)) / (2.0 * dt));
    let qdd = std::array::from_fn(|i| {
        (2.0 * p(0, i) - 5.0 * p(1, i) + 4.0 * p(2, i) - p(3, i)) / (dt * dt)
    });
    Some((qd, qdd))
}

/// max_t |theory - simulation| / max_t |simulation| * 100, per axis.
fn table2(theory: &[Wrench], simulation: &[Wrench]) -> [f64; 6] {
    std::array::from_fn(|axis| {
        let worst = theory
            .iter()
            .zip(simulation)
            .map(|(a, b)| (a.to_array()[axis] - b.to_array()[axis]).abs())
            .fold(0.0, f64::max);
        let peak = simulation
            .iter()
            .map(|b| b.to_array()[axis].abs())
            .fold(0.0, f64::max);
        100.0 * worst / peak.max(f64::MIN_POSITIVE)
    })
}

fn residual_max(theory: &[Wrench], simulation: &[Wrench]) -> [f64; 6] {
    std::array::from_fn(|axis| {
        theory
            .iter()
            .zip(simulation)
            .map(|(a, b)| (b.to_array()[axis] - a.to_array()[axis]).abs())
            .fold(0.0, f64::max)
    })
}

fn out_dir() -> Result<PathBuf, String> {
    let mut args = std::env::args().skip(1);
    let mut out = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/target/kuka_case_study"
    ));
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a folder")?),
            other => {
                return Err(format!(
                    "unknown argument `{other}`; usage: kuka_case_study [--out DIR]"
                ))
            }
        }
    }
    Ok(out)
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

fn json_array(values: &[f64]) -> serde_json::Value {
    serde_json::Value::from(values.to_vec())
}

fn run() -> Result<(), String> {
    let out = out_dir()?;
    let samples = load_simulation()?;
    let (dt, positions) = load_encoder()?;
    let simulation: Vec<Wrench> = samples.iter().map(|s| s.sensor).collect();
    let exact: Vec<Wrench> = samples
        .iter()
        .map(|s| Robot::base_wrench(&s.q, &s.qd, &s.qdd))
        .collect();
    let estimated: Vec<Wrench> = samples
        .iter()
        .map(|s| {
            let k = (s.t / dt).round() as usize;
            let (qd, qdd) =
                estimate(&positions, k, dt).ok_or(format!("no encoder history at t = {}", s.t))?;
            Ok(Robot::base_wrench(&positions[k], &qd, &qdd))
        })
        .collect::<Result<_, String>>()?;

    let exact_errors = table2(&exact, &simulation);
    let estimated_errors = table2(&estimated, &simulation);
    let residual = residual_max(&exact, &simulation);
    let residual_estimated = residual_max(&estimated, &simulation);

    println!(
        "KUKA KR 1000 titan case study: {} logged steps over {:.1} s, MuJoCo simulation as the reference",
        samples.len(),
        samples.last().map_or(0.0, |s| s.t)
    );
    print_table(
        "Table 2, simulator's exact joint state (max error per axis):",
        &exact_errors,
    );
    print_table(
        "Table 2, velocities and accelerations estimated from 1 kHz encoder positions:",
        &estimated_errors,
    );
    println!("\nCompensated reading raw - compensation, max |.| per axis:");
    println!("  exact state:     force [N] {:>10.3e} {:>10.3e} {:>10.3e}   moment [N*m] {:>10.3e} {:>10.3e} {:>10.3e}",
        residual[0], residual[1], residual[2], residual[3], residual[4], residual[5]);
    println!("  estimated state: force [N] {:>10.3e} {:>10.3e} {:>10.3e}   moment [N*m] {:>10.3e} {:>10.3e} {:>10.3e}",
        residual_estimated[0], residual_estimated[1], residual_estimated[2], residual_estimated[3], residual_estimated[4], residual_estimated[5]);

    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let series =
        |name: &str, colour: &'static str, dashed: bool, values: &[Wrench], axis: usize| {
            svg::Series {
                name: name.into(),
                colour,
                dashed,
                points: samples
                    .iter()
                    .zip(values)
                    .map(|(s, w)| (s.t, w.to_array()[axis]))
                    .collect(),
            }
        };
    let unit = |axis: usize| if axis < 3 { "N" } else { "N*m" };
    let panels: Vec<svg::Panel> = (0..6)
        .map(|axis| svg::Panel {
            title: format!("{} on the sensor", AXES[axis]),
            x_label: "time [s]".into(),
            y_label: format!("{} [{}]", AXES[axis], unit(axis)),
            series: vec![
                series(
                    "simulation (MuJoCo sensor)",
                    "#1f5fbf",
                    false,
                    &simulation,
                    axis,
                ),
                series(
                    "theory (generated Newton-Euler)",
                    "#e8730c",
                    true,
                    &exact,
                    axis,
                ),
            ],
        })
        .collect();
    let residual_panels: Vec<svg::Panel> = (0..6)
        .map(|axis| {
            let diff = |theory: &[Wrench]| -> Vec<Wrench> {
                simulation
                    .iter()
                    .zip(theory)
                    .map(|(s, t)| *s - *t)
                    .collect()
            };
            svg::Panel {
                title: format!("{}: raw - compensation", AXES[axis]),
                x_label: "time [s]".into(),
                y_label: format!("{} [{}]", AXES[axis], unit(axis)),
                series: vec![
                    series(
                        "estimated state (1 kHz encoders)",
                        "#b0302c",
                        false,
                        &diff(&estimated),
                        axis,
                    ),
                    series("exact state", "#1f5fbf", false, &diff(&exact), axis),
                ],
            }
        })
        .collect();
    let write = |name: &str, text: String| -> Result<(), String> {
        std::fs::write(out.join(name), text)
            .map_err(|e| format!("cannot write {}: {e}", out.join(name).display()))
    };
    write(
        "theory_vs_simulation.svg",
        svg::figure(
            "KUKA KR 1000 titan: base wrench, theory vs simulation",
            &panels,
            3,
            (620.0, 380.0),
        ),
    )?;
    write(
        "compensated_residual.svg",
        svg::figure(
            "Compensated sensor reading (should stay at zero)",
            &residual_panels,
            3,
            (620.0, 380.0),
        ),
    )?;

    // Collision detection on simulated contacts, with the exact model and with mismatch.
    let model = kuka_model()?;
    let config = collision::exact_model_config();
    let exact_model = collision::evaluate(
        &Robot,
        &collision::load(&format!("{DATA}/../collision"))?,
        &model,
        config,
        2026,
        collision::NOISE_REPEATS,
        HOUR,
    );
    let mismatch_data = collision::load(&format!("{DATA}/../collision/mismatch"))?;
    let mismatch = collision::evaluate(
        &Robot,
        &mismatch_data,
        &model,
        config,
        2027,
        collision::NOISE_REPEATS,
        HOUR,
    );
    print_collision(
        &config,
        &[("exact model", &exact_model), ("model mismatch", &mismatch)],
    );
    println!(
        "  exact model: {:.1} % of the 100 N contacts show too little at the base in their first 10 ms for any \
         detector to catch them by then (an ideal matched filter's SNR below {})",
        100.0 * exact_model.beyond_10ms_for_any_detector_100n,
        collision::ORACLE_SNR_NEEDED
    );
    // What mismatch costs: thresholds raised until it stops raising false alarms.
    let raised = MonitorConfig {
        force_threshold: 250.0,
        moment_threshold: 800.0,
        dynamic_fraction: 0.03,
        combined_threshold: 0.0,
        ..config
    };
    let mismatch_raised = collision::evaluate(
        &Robot,
        &mismatch_data,
        &model,
        raised,
        2028,
        collision::NOISE_REPEATS,
        HOUR,
    );
    print_collision(
        &raised,
        &[("model mismatch, raised thresholds", &mismatch_raised)],
    );
    // What identification buys back: the model identified from 20 s of contact-free
    // excitation of the mismatched robot, then the exact model's settings.
    let identified = collision::identify(&mismatch_data, &model, 2029, 1)?;
    println!(
        "\nIdentified from {} contact-free samples of the mismatched robot: residual RMS per axis {} -> {} (N, N*m)",
        identified.samples,
        fmt_axes(&identified.rms_before),
        fmt_axes(&identified.rms_after),
    );
    write(
        "kuka_kr1000_identified.yaml",
        dh_dynamics::model::robot_file::to_yaml(
            &identified.robot,
            "kuka_kr1000_titan_identified",
            "robots/kuka_kr1000.yaml with inertial parameters identified from the simulated mismatched robot's contact-free excitation",
        ),
    )?;
    let identified_config = collision::identified_model_config();
    let identified_kuka =
        RuntimeRobot::<N>::new(identified.robot.clone()).map_err(|e| e.to_string())?;
    let mismatch_identified = collision::evaluate(
        &identified_kuka,
        &mismatch_data,
        &model,
        identified_config,
        2030,
        collision::NOISE_REPEATS,
        HOUR,
    );
    print_collision(
        &identified_config,
        &[("model mismatch, identified", &mismatch_identified)],
    );
    let rate_series = |name: &str, colour: &'static str, r: &collision::Results| svg::Series {
        name: name.into(),
        colour,
        dashed: false,
        points: r
            .by_force
            .iter()
            .map(|f| {
                (
                    f.force_n,
                    100.0 * r.detection_rate(f.force_n).unwrap_or(0.0),
                )
            })
            .collect(),
    };
    write(
        "detection_rate.svg",
        svg::figure(
            "Collision detection rate against contact force (ramps and impacts)",
            &[svg::Panel {
                title: "detected contacts".into(),
                x_label: "peak contact force [N]".into(),
                y_label: "detected [%]".into(),
                series: vec![
                    rate_series("exact model", "#1f5fbf", &exact_model),
                    rate_series("model mismatch (2 % mass, 10 mm COM)", "#b0302c", &mismatch),
                    rate_series(
                        "mismatch, thresholds 250 N / 800 N*m",
                        "#2e8b3c",
                        &mismatch_raised,
                    ),
                    rate_series(
                        "mismatch, identified model, 32 N / 55 N*m",
                        "#8a4fb0",
                        &mismatch_identified,
                    ),
                ],
            }],
            1,
            (900.0, 480.0),
        ),
    )?;

    let mut collision_summary =
        collision_json(&config, &exact_model, &mismatch, &raised, &mismatch_raised);
    let mut with_identified = collision_results_json(&mismatch_identified);
    with_identified["monitor"] = monitor_json(&identified_config);
    with_identified["identification"] = serde_json::json!({
        "samples": identified.samples,
        "residual_rms_before": json_array(&identified.rms_before),
        "residual_rms_after": json_array(&identified.rms_after),
    });
    collision_summary["model_mismatch_identified"] = with_identified;
    let summary = serde_json::json!({
        "robot": Robot::NAME,
        "samples": samples.len(),
        "table2": {
            "force_error_pct": json_array(&exact_errors[..3]),
            "moment_error_pct": json_array(&exact_errors[3..]),
        },
        "table2_estimated_state": {
            "force_error_pct": json_array(&estimated_errors[..3]),
            "moment_error_pct": json_array(&estimated_errors[3..]),
            "estimator": "second-order backward differences of 1 kHz joint positions",
        },
        "residual_max": {
            "force_n": json_array(&residual[..3]),
            "moment_nm": json_array(&residual[3..]),
        },
        "residual_max_estimated_state": {
            "force_n": json_array(&residual_estimated[..3]),
            "moment_nm": json_array(&residual_estimated[3..]),
        },
        "article_table2_range_pct": [ARTICLE_RANGE_PCT.0, ARTICLE_RANGE_PCT.1],
        "collision": collision_summary,
    });
    let mut text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    let _ = writeln!(text);
    write("summary.json", text)?;
    println!("\nPlots and summary.json written to {}", out.display());
    Ok(())
}

fn collision_results_json(r: &collision::Results) -> serde_json::Value {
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
    exact: &collision::Results,
    mismatch: &collision::Results,
    raised: &MonitorConfig,
    mismatch_raised: &collision::Results,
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

fn print_collision(config: &MonitorConfig, columns: &[(&str, &collision::Results)]) {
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

/// The robot file's model, for the evaluation's ground truth and the identification's prior.
fn kuka_model() -> Result<dh_dynamics::Robot, String> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/kuka_kr1000.yaml");
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    dh_dynamics::Robot::parse("robots/kuka_kr1000.yaml", &text).map_err(|e| e.to_string())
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

fn main() {
    if let Err(error) = run() {
        eprintln!("error: {error}");
        std::process::exit(1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_state_beats_the_goal_on_every_axis() {
        let samples = load_simulation().unwrap();
        assert_eq!(samples.len(), 500);
        let simulation: Vec<Wrench> = samples.iter().map(|s| s.sensor).collect();
        let exact: Vec<Wrench> = samples
            .iter()
            .map(|s| Robot::base_wrench(&s.q, &s.qd, &s.qdd))
            .collect();
        for (axis, e) in AXES.iter().zip(table2(&exact, &simulation)) {
            assert!(e < 1e-6, "{axis}: {e} %"); // the goal is 0.01 %
        }
        // Something moves: the simulated force varies by kilonewtons.
        assert!(
            simulation
                .iter()
                .map(|w| w.force[0].abs())
                .fold(0.0, f64::max)
                > 1000.0
        );
    }

    #[test]
    fn collision_detection_with_the_exact_model() {
        let model = kuka_model().unwrap();
        let data = collision::load(&format!("{DATA}/../collision")).unwrap();
        // Each trial with two noise draws and a minute of contact-free replay here; the
        // example runs eight draws and the hour.
        let r = collision::evaluate(
            &Robot,
            &data,
            &model,
            collision::exact_model_config(),
            2026,
            2,
            60.0,
        );
        // The goals met: detection, no false alarms, impacts detected within 10 ms.
        assert!(
            r.detection_rate(100.0).unwrap() >= 0.99,
            "{:?}",
            r.detection_rate(100.0)
        );
        assert_eq!((r.false_positives, r.trial_false_alarms), (0, 0));
        assert!(r.delay_ms_p95_of(true).unwrap() <= 10.0);
        // Pushes, and contacts of 100 N and more, localise within the 20 mm goal.
        assert!(r.localisation_error_mm_median_ramps.unwrap() <= 20.0);
        assert!(r.localisation_error_mm_median_100n_up.unwrap() <= 20.0);
        // Where the goals are missed (README: what limits it), do not get worse than now.
        assert!(r.delay_ms_p95_100n.unwrap() <= 15.0);
        assert!(r.localisation_error_mm_median.unwrap() <= 35.0);
        // The fit to the capsules does better than following the line of action.
        assert!(
            r.localisation_error_mm_median.unwrap() < r.localisation_error_mm_median_line.unwrap()
        );
        // The README's claim: some 100 N contacts show too little in their first 10 ms for any
        // detector, so the 10 ms goal for the 95th percentile is out of reach.
        assert!(r.beyond_10ms_for_any_detector_100n > 0.05);
        // Localisation gets better with force, as it must with fixed sensor noise.
        let impacts: Vec<f64> = r
            .by_force
            .iter()
            .map(|f| f.localisation_median(true).unwrap())
            .collect();
        assert!(impacts.windows(2).all(|w| w[1] < w[0]), "{impacts:?}");
    }

    #[test]
    fn identification_brings_the_mismatched_robot_back() {
        let model = kuka_model().unwrap();
        let data = collision::load(&format!("{DATA}/../collision/mismatch")).unwrap();
        // Every 10th sample of the excitation here; the example takes all of them.
        let identified = collision::identify(&data, &model, 2029, 10).unwrap();
        // From hundreds of N*m down to the sensor's noise (5 N, 5 N*m) and a little.
        assert!(
            identified.rms_before[4] > 100.0,
            "{:?}",
            identified.rms_before
        );
        assert!(
            identified.rms_after.iter().all(|&r| r < 7.0),
            "{:?}",
            identified.rms_after
        );
        // The identified robot is a valid robot file.
        let text = dh_dynamics::model::robot_file::to_yaml(&identified.robot, "identified", "test");
        assert!(dh_dynamics::Robot::parse("identified.yaml", &text).is_ok());
        let identified_kuka = RuntimeRobot::<N>::new(identified.robot.clone()).unwrap();
        let r = collision::evaluate(
            &identified_kuka,
            &data,
            &model,
            collision::identified_model_config(),
            2030,
            1,
            60.0,
        );
        assert!(r.detection_rate(100.0).unwrap() >= 0.99);
        assert_eq!((r.false_positives, r.trial_false_alarms), (0, 0));
        assert!(r.localisation_error_mm_median_100n_up.unwrap() <= 30.0);
    }

    #[test]
    fn estimator_is_exact_on_polynomials_it_should_be() {
        // Second-order backward differences are exact for quadratics.
        let dt = 1e-3;
        let positions: Vec<[f64; N]> = (0..10)
            .map(|k| {
                let t = k as f64 * dt;
                [1.0 + 2.0 * t + 3.0 * t * t; N]
            })
            .collect();
        let (qd, qdd) = estimate(&positions, 6, dt).unwrap();
        let t = 6.0 * dt;
        assert!((qd[0] - (2.0 + 6.0 * t)).abs() < 1e-9, "{}", qd[0]);
        assert!((qdd[0] - 6.0).abs() < 1e-6, "{}", qdd[0]);
        assert!(estimate(&positions, 2, dt).is_none());
    }
}

//! The closing screen: each study's headline figure beside its goal and one line of what it
//! means, read from the merged `summary.json` (so the screen and the file cannot disagree).
//! A study whose keys are absent is left out; a figure that misses its goal says so.

use serde_json::Value;

/// One study's line on the closing screen.
#[derive(Debug, Clone, PartialEq)]
pub struct Headline {
    pub study: &'static str,
    pub figure: String,
    pub goal: &'static str,
    /// Whether the figure meets the goal, where the goal is a test of it.
    pub met: Option<bool>,
    pub meaning: &'static str,
}

/// The number at `path` (`a.b.c`), if there is one.
fn number(summary: &Value, at: &str) -> Option<f64> {
    path(summary, at)?.as_f64()
}

/// The largest of the numbers in the arrays at `paths`.
fn worst(summary: &Value, paths: &[&str]) -> Option<f64> {
    let mut values = paths.iter().filter_map(|path| {
        path.split('.')
            .try_fold(summary, |v, key| v.get(key))?
            .as_array()
    });
    let first = values.next()?;
    let all = std::iter::once(first).chain(values).flatten();
    all.filter_map(Value::as_f64).reduce(f64::max)
}

fn compensation(s: &Value) -> Option<Headline> {
    let exact = worst(s, &["table2.force_error_pct", "table2.moment_error_pct"])?;
    let estimated = worst(
        s,
        &[
            "table2_estimated_state.force_error_pct",
            "table2_estimated_state.moment_error_pct",
        ],
    );
    let estimated = estimated.map_or(String::new(), |e| {
        format!("; from 1 kHz encoders alone {e:.2} %")
    });
    Some(Headline {
        study: "compensation (the article's Table 2)",
        figure: format!("worst axis {exact:.1e} % with the simulator's state{estimated}"),
        goal: "<= 0.01 % per axis (the article's model against ADAMS: 2.5-5.0 % on Fz)",
        met: Some(exact <= 0.01),
        meaning: "the generated base wrench is the simulator's to rounding; encoders alone \
                  see each step's mean acceleration",
    })
}

fn collision(s: &Value) -> Option<Headline> {
    let rate = number(s, "collision.detection_rate_100n")?;
    let p95 = number(s, "collision.delay_ms_p95")?;
    let false_alarms = number(s, "collision.false_positives")?;
    let hours = number(s, "collision.collision_free_seconds")? / 3600.0;
    let mm = number(s, "collision.localisation_error_mm_median_100n_and_up")?;
    Some(Headline {
        study: "collision, exact model",
        figure: format!(
            "100 N: {:.1} % detected, p95 delay {p95:.0} ms; {false_alarms:.0} false alarms in \
             {hours:.0} h; localisation median {mm:.0} mm (100 N and up)",
            100.0 * rate
        ),
        goal: ">= 99 %, <= 10 ms, none in 1 h, <= 20 mm",
        met: Some(rate >= 0.99 && p95 <= 10.0 && false_alarms == 0.0 && mm <= 20.0),
        meaning: "the base sensor alone; a 100 N ramp is 20 N after 10 ms against 5 N of \
                  noise, which bounds the delay (docs/case-study.md)",
    })
}

fn mismatch(s: &Value) -> Option<Headline> {
    let file = number(s, "collision.model_mismatch.false_positives")?;
    let rate = number(s, "collision.model_mismatch_identified.detection_rate_100n")?;
    let identified = number(s, "collision.model_mismatch_identified.false_positives")?;
    Some(Headline {
        study: "model mismatch, then identified",
        figure: format!(
            "file model (masses 2 % off): {file:.0} false alarms in 1 h; identified from 20 s: \
             100 N {:.1} % detected, {identified:.0} false alarms",
            100.0 * rate
        ),
        goal: "identified: >= 99 % detected, no false alarm",
        met: Some(rate >= 0.99 && identified == 0.0),
        meaning: "a few percent of model error swamps the sensor's noise; identification \
                  brings the residual back to it",
    })
}

fn identification(s: &Value) -> Option<Headline> {
    let over_noise = worst(s, &["identification.after_over_noise"])?;
    let goal = number(s, "identification.goal_after_over_noise")?;
    let heldout = worst(s, &["identification.heldout_rms"]);
    let least_squares = worst(s, &["identification.heldout_rms_least_squares"]);
    let versus = match (heldout, least_squares) {
        (Some(h), Some(l)) if l > 0.0 => format!("; held-out error {:.2}x least squares'", h / l),
        _ => String::new(),
    };
    Some(Headline {
        study: "identification from the sensor",
        figure: format!("residual after {over_noise:.2}x the sensor's noise, worst axis{versus}"),
        goal: "<= 1.2x the noise",
        met: Some(over_noise <= goal),
        meaning: "three KUKAs 5 % / 20 mm / 20 % off their file, identified from 60 s; what a \
                  base sensor cannot see is named, not guessed",
    })
}

fn clean_logs(s: &Value) -> Option<Headline> {
    let ratio = worst(
        s,
        &["identification.clean_logs.heldout_rms_worst_over_least_squares"],
    )?;
    let goal = number(s, "identification.clean_logs.goal_over_least_squares")?;
    Some(Headline {
        study: "identification on clean logs",
        figure: format!("held-out error {ratio:.2}x plain least squares', worst case"),
        goal: "<= 1.5x least squares",
        met: Some(ratio <= goal),
        meaning: "on logs where least squares is the best possible, the physically \
                  consistent fit gives nothing away",
    })
}

fn torques(s: &Value) -> Option<Headline> {
    let panda = worst(
        s,
        &["identification_torques.panda.heldout_rms_over_noise.identified"],
    )?;
    let kuka = worst(
        s,
        &["identification_torques.kuka.heldout_rms_over_noise.identified"],
    )?;
    let kuka_own = worst(
        s,
        &["identification_torques.kuka.heldout_rms_over_noise.true_parameters"],
    );
    let own = kuka_own.map_or(String::new(), |o| format!(" (its own parameters: {o:.2}x)"));
    let goal = number(s, "identification_torques.goal_over_noise")?;
    Some(Headline {
        study: "identification from joint torques",
        figure: format!(
            "held-out error, worst joint: Panda {panda:.2}x the torque noise, KUKA {kuka:.2}x{own}"
        ),
        goal: "<= 1.15x the noise on every joint",
        met: Some(panda <= goal && kuka <= goal),
        meaning: "controller logs with their warts, drives the file lacks; where the simulated \
                  robot's own parameters miss too, the limit is the log's state estimate",
    })
}

fn carrying(s: &Value) -> Option<Headline> {
    let mass = number(s, "payload.mass_error_pct_p95")?;
    let com = number(s, "payload.com_error_mm_p95")?;
    let rate = number(s, "collision_carrying.detection_rate_200n")?;
    let false_alarms = number(s, "collision_carrying.false_positives")?;
    Some(Headline {
        study: "carrying 100-1000 kg",
        figure: format!(
            "payload p95 error {mass:.2} % of mass, {com:.1} mm; 200 N: {:.1} % detected, \
             {false_alarms:.0} false alarms",
            100.0 * rate
        ),
        goal: "< 0.5 %, < 5 mm, >= 99 %, none",
        met: Some(mass < 0.5 && com < 5.0 && rate >= 0.99 && false_alarms == 0.0),
        meaning: "the monitor learns each load 2.5 s after the grasp and keeps watching \
                  meanwhile",
    })
}

fn fused(s: &Value) -> Option<Headline> {
    let rate = number(s, "collision_fused.detection_rate_100n")?;
    let p95 = number(s, "collision_fused.delay_ms_p95")?;
    let link = number(s, "collision_fused.right_link_100n")?;
    let mm = number(s, "collision_fused.localisation_error_mm_median_100n")?;
    Some(Headline {
        study: "fused: base sensor and drives",
        figure: format!(
            "100 N: {:.1} % detected, p95 {p95:.0} ms, right link {:.0} %, localisation median \
             {mm:.0} mm",
            100.0 * rate,
            100.0 * link
        ),
        goal: ">= 99 %, <= 15 ms, >= 95 %, <= 25 mm",
        met: Some(rate >= 0.99 && p95 <= 15.0 && link >= 0.95 && mm <= 25.0),
        meaning: "the joints' torques tell which link was touched; the base tells where",
    })
}

fn real_sensor(s: &Value) -> Option<Headline> {
    let rate = number(s, "collision.real_sensor.detection_rate_100n")?;
    let p95 = number(s, "collision.real_sensor.delay_ms_p95")?;
    let false_alarms = number(s, "collision.real_sensor.false_positives")?;
    let fused = number(s, "collision_fused.real_sensor.detection_rate_100n");
    let fused = fused.map_or(String::new(), |f| format!("; fused {:.1} %", 100.0 * f));
    Some(Headline {
        study: "collision, exact model, real sensor",
        figure: format!(
            "100 N: {:.1} % detected, p95 delay {p95:.0} ms, {false_alarms:.0} false alarms in 1 h{fused}",
            100.0 * rate
        ),
        goal: "none: the ideal sensor's figures above, with what reality costs them",
        met: None,
        meaning: "a sensor that averages over its period, 1 ms late, against the acceleration \
                  the controller hands over: each study has both (summary.json's real_sensor)",
    })
}

fn measured(s: &Value) -> Option<Headline> {
    let rate = number(s, "collision_measured.detection_rate_100n")?;
    let p95 = number(s, "collision_measured.delay_ms_p95")?;
    let false_alarms = number(s, "collision_measured.false_positives")?;
    let link = number(s, "collision_measured.right_link_100n")?;
    let mm = number(s, "collision_measured.localisation_error_mm_median_100n")?;
    let suffice = path(s, "collision_measured.exact_model_thresholds_suffice")?.as_bool()?;
    Some(Headline {
        study: "measured signals only, identified",
        figure: format!(
            "100 N: {:.1} % detected, p95 {p95:.0} ms, {false_alarms:.0} false alarms in 1 h, \
             right link {:.0} %, median {mm:.0} mm; exact-model thresholds {}",
            100.0 * rate,
            100.0 * link,
            if suffice { "suffice" } else { "do not suffice" }
        ),
        goal: ">= 99 %, <= 15 ms, none, >= 95 %, <= 25 mm, thresholds suffice",
        met: Some(
            rate >= 0.99
                && p95 <= 15.0
                && false_alarms == 0.0
                && link >= 0.95
                && mm <= 25.0
                && suffice,
        ),
        meaning: "real sensor, motor encoders and drive torques, no accelerations: the base \
                  momentum observer and the joints' on one identified file",
    })
}

/// The value at `path` (`a.b.c`), if there is one.
fn path<'a>(summary: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(summary, |v, key| v.get(key))
}

/// Every study's headline that `summary` has, in the run's order.
pub fn headlines(summary: &Value) -> Vec<Headline> {
    [
        compensation,
        collision,
        mismatch,
        identification,
        clean_logs,
        torques,
        carrying,
        fused,
        real_sensor,
        measured,
    ]
    .iter()
    .filter_map(|headline| headline(summary))
    .collect()
}

/// The closing screen: a line per study with its figure, goal and verdict, and what it means.
pub fn screen(headlines: &[Headline]) -> String {
    let mut text = String::new();
    for h in headlines {
        let verdict = match h.met {
            Some(true) => " [meets]",
            Some(false) => " [MISSES]",
            None => "",
        };
        outln!(text, "{:<38} {}", h.study, h.figure);
        outln!(text, "{:<38} goal {}{verdict}", "", h.goal);
        outln!(text, "{:<38} {}", "", h.meaning);
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_study_with_its_keys_gets_a_line_and_a_verdict() {
        let summary = serde_json::json!({
            "table2": { "force_error_pct": [1e-13, 2e-13, 3e-13], "moment_error_pct": [6.0, 0.0, 0.0] },
            "payload": { "mass_error_pct_p95": 0.1, "com_error_mm_p95": 1.0 },
        });
        let lines = headlines(&summary);
        // The carrying study lacks its collision keys: left out, not shown as zero.
        assert_eq!(lines.len(), 1);
        assert_eq!(
            lines[0].met,
            Some(false),
            "6 % is beyond the goal of 0.01 %"
        );
        assert!(
            lines[0].figure.starts_with("worst axis 6.0e0 %"),
            "{}",
            lines[0].figure
        );
        assert!(screen(&lines).contains("[MISSES]"));
    }
}

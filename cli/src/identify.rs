//! `dh identify`: the robot's inertial parameters and the sensor's offset from a log, a report
//! of the residuals before and after on the training part and on the held-out end, and the
//! identified robot file.

use dh_identification::log::{read_log, DerivativeFilter, Log};
use dh_identification::{identify_log, LogIdentification, LogIdentificationConfig, Prior};
use dh_model::robot_file::to_yaml;
use dh_model::Loaded;
use indicatif::ProgressBar;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

pub fn read(loaded: &Loaded, path: &Path, cutoff: f64) -> Result<Log, String> {
    let shown = path.to_string_lossy();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{shown}: {e}"))?;
    read_log(
        &shown,
        &text,
        loaded.robot.dof(),
        &DerivativeFilter { cutoff_hz: cutoff },
    )
    .map_err(|e| e.to_string())
}

fn axes(values: &[f64; 6]) -> String {
    values.map(|v| format!("{v:9.3}")).join(" ")
}

pub fn run(
    loaded: &Loaded,
    log_path: &Path,
    out: &Path,
    held_out: f64,
    sigma: f64,
    cutoff: f64,
    plots: Option<&Path>,
) -> Result<String, String> {
    let inputs: Vec<&Path> = std::iter::once(log_path)
        .chain(loaded.files.iter().map(PathBuf::as_path))
        .collect();
    crate::output::refuse_inputs(out, &inputs)?;
    let spinner = ProgressBar::new_spinner();
    spinner.set_message(format!("reading {}", log_path.display()));
    let log = read(loaded, log_path, cutoff)?;
    spinner.set_message(format!("identifying from {} rows", log.t.len()));
    let config = LogIdentificationConfig {
        held_out,
        prior: Prior {
            sensor_sigma: sigma,
            ..Prior::default()
        },
    };
    let result = identify_log(&loaded.robot, &log, &config)?;
    spinner.finish_and_clear();
    let robot = &result.identified.robot;
    let description = format!(
        "identified by `dh identify` from {} ({} rows trained, {} held out)",
        log_path.display(),
        result.training_rows,
        result.held_out_rows
    );
    let name = format!("{}_identified", loaded.robot.name);
    let text = to_yaml(robot, &name, &description);
    crate::output::write_atomically(out, |file| {
        (file.write_all(text.as_bytes())).map_err(|e| format!("{}: {e}", out.display()))
    })?;
    let mut text = report(&result, &log, out);
    if let Some(dir) = plots {
        let written = crate::identify_plots::write_figures(dir, &loaded.robot, &result, &log)?;
        let _ = writeln!(text, "Figures: {}", written.join(", "));
    }
    Ok(text)
}

fn report(result: &LogIdentification, log: &Log, out: &Path) -> String {
    let id = &result.identified;
    let mut text = String::new();
    let _ = writeln!(text, "Identified robot file: {}", out.display());
    let _ = writeln!(
        text,
        "Rows: {} for training, {} held out (the log's end); qd, qdd {:?}",
        result.training_rows, result.held_out_rows, log.estimated
    );
    let _ = writeln!(
        text,
        "Residual RMS per axis (N, N*m)      fx        fy        fz        mx        my        mz"
    );
    let _ = writeln!(
        text,
        "  training, file model    {}",
        axes(&result.training_before)
    );
    let _ = writeln!(
        text,
        "  training, identified    {}",
        axes(&result.training_after)
    );
    let _ = writeln!(
        text,
        "  held out, file model    {}",
        axes(&result.held_out_before)
    );
    let _ = writeln!(
        text,
        "  held out, identified    {}",
        axes(&result.held_out_after)
    );
    let _ = writeln!(
        text,
        "Sensor offset: {}",
        axes(&id.sensor_offset.to_array())
    );
    let _ = writeln!(
        text,
        "Condition number of the stacked base regressor (columns scaled): {:.1}",
        id.condition_number
    );
    match id.constrained {
        Some(steps) => {
            let _ = writeln!(text, "Physical consistency: the least-squares solution had an impossible body; the constrained problem was solved ({steps} steps)");
        }
        None => {
            let _ = writeln!(
                text,
                "Physical consistency: every body of the least-squares solution is possible"
            );
        }
    }
    let _ = writeln!(
        text,
        "Base parameters ({}): file, identified, standard deviation from the data",
        id.base.len()
    );
    for (k, b) in id.base.iter().enumerate() {
        let _ = writeln!(
            text,
            "  beta[{k}] = {:<60} {:>12.5} {:>12.5} {:>10.2e}",
            b.formula, b.file, b.identified, b.standard_deviation
        );
    }
    let weak: Vec<String> = id
        .weakly_identified()
        .iter()
        .map(|b| b.formula.clone())
        .collect();
    let _ = writeln!(
        text,
        "Weakly excited (standard deviation over 10 %, held near the file by the prior): {}",
        if weak.is_empty() {
            "none".to_owned()
        } else {
            weak.join("; ")
        }
    );
    let _ = writeln!(
        text,
        "Not identifiable (the base never sees them; they keep the file's values): {}",
        id.unseen.join(", ")
    );
    let _ = writeln!(
        text,
        "Seen only in the combinations above (each split as the file splits it): every parameter after the first in a base parameter's formula"
    );
    if !id.massless.is_empty() {
        let _ = writeln!(
            text,
            "Massless links kept massless: {}",
            id.massless.join(", ")
        );
    }
    text
}

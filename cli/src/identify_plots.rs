//! `dh identify --plots DIR`: the held-out residuals over time, per axis, with the file's
//! model and with the identified one, and the RMS per axis on both parts, as SVG and PNG.

use dh_identification::log::{Log, WRENCH};
use dh_identification::{residuals, LogIdentification};
use dh_model::Robot;
use dh_plots::{write, Figure, Panel, Series, BLUE, GREEN, ORANGE, RED};
use std::path::Path;

/// At most this many points per curve: a long log is thinned evenly (every k-th row).
const MAX_POINTS: usize = 4000;

fn unit(axis: usize) -> &'static str {
    if axis < 3 {
        "N"
    } else {
        "N*m"
    }
}

/// Writes the figures into `dir` (created if needed); returns the files written.
pub fn write_figures(
    dir: &Path,
    file_robot: &Robot,
    result: &LogIdentification,
    log: &Log,
) -> Result<Vec<String>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut written = Vec::new();
    write(
        dir,
        "identification_residuals",
        &residual_figure(file_robot, result, log),
    )?;
    written.push(
        dir.join("identification_residuals.svg")
            .display()
            .to_string(),
    );
    write(dir, "identification_rms", &rms_figure(result))?;
    written.push(dir.join("identification_rms.svg").display().to_string());
    Ok(written)
}

/// The held-out residuals over time, one panel per axis, with the file's model and with the
/// identified one.
fn residual_figure(file_robot: &Robot, result: &LogIdentification, log: &Log) -> Figure {
    let id = &result.identified;
    let held_out = result.training_rows..log.t.len();
    let before = residuals(file_robot, &id.file_offset, log, held_out.clone());
    let after = residuals(&id.robot, &id.sensor_offset, log, held_out.clone());
    let every = held_out.len().div_ceil(MAX_POINTS).max(1);
    let curve = |name: &str, colour, rows: &[[f64; 6]], axis: usize| Series {
        name: name.into(),
        colour,
        dashed: false,
        markers: false,
        points: held_out
            .clone()
            .zip(rows)
            .step_by(every)
            .map(|(k, r)| (log.t[k], r[axis]))
            .collect(),
    };
    let panels = (0..6)
        .map(|axis| Panel {
            title: format!("{} residual, held out", WRENCH[axis]),
            x_label: "time [s]".into(),
            y_label: format!("{} [{}]", WRENCH[axis], unit(axis)),
            series: vec![
                curve("file model", RED, &before, axis),
                curve("identified model", BLUE, &after, axis),
            ],
        })
        .collect();
    Figure {
        title: format!(
            "{}: raw - offset - predicted base wrench on the held-out rows",
            file_robot.name
        ),
        panels,
        columns: 2,
        cell: (620, 300),
    }
}

/// The RMS per axis on both parts, before and after: forces and moments.
fn rms_figure(result: &LogIdentification) -> Figure {
    let bars = |name: &str, colour, dashed, values: &[f64; 6], first: usize| Series {
        name: name.into(),
        colour,
        dashed,
        markers: true,
        points: (first..first + 3)
            .map(|axis| ((axis + 1) as f64, values[axis]))
            .collect(),
    };
    let rms_panel = |title: &str, first: usize| Panel {
        title: title.into(),
        x_label: format!(
            "axis ({} = {})",
            WRENCH[first..first + 3].join(", "),
            ["1, 2, 3", "4, 5, 6"][first / 3]
        ),
        y_label: format!("RMS [{}]", unit(first)),
        series: vec![
            bars(
                "training, file model",
                ORANGE,
                true,
                &result.training_before,
                first,
            ),
            bars(
                "training, identified",
                GREEN,
                true,
                &result.training_after,
                first,
            ),
            bars(
                "held out, file model",
                RED,
                false,
                &result.held_out_before,
                first,
            ),
            bars(
                "held out, identified",
                BLUE,
                false,
                &result.held_out_after,
                first,
            ),
        ],
    };
    Figure {
        title: "Residual RMS per axis, before and after identification".into(),
        panels: vec![rms_panel("forces", 0), rms_panel("moments", 3)],
        columns: 2,
        cell: (620, 340),
    }
}

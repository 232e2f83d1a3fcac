//! `dh identify --plots DIR`: the held-out residuals over time, per axis, with the file's
//! model and with the identified one; the RMS per axis on both parts, with least squares
//! beside; and each base parameter's change with its standard deviation; as SVG and PNG.

use dh_identification::log::{Log, WRENCH};
use dh_identification::{residuals, LogIdentification};
use dh_model::Robot;
use dh_plots::{write, Figure, Panel, RGBColor, Series, BLUE, GREEN, GREY, ORANGE, PURPLE, RED};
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
        &residual_figure(file_robot, result, log)?,
    )?;
    written.push(
        dir.join("identification_residuals.svg")
            .display()
            .to_string(),
    );
    write(dir, "identification_rms", &rms_figure(result))?;
    written.push(dir.join("identification_rms.svg").display().to_string());
    write(
        dir,
        "identification_base_parameters",
        &base_parameter_figure(result),
    )?;
    written.push(
        dir.join("identification_base_parameters.svg")
            .display()
            .to_string(),
    );
    Ok(written)
}

/// The held-out residuals over time, one panel per axis, with the file's model and with the
/// identified one.
fn residual_figure(
    file_robot: &Robot,
    result: &LogIdentification,
    log: &Log,
) -> Result<Figure, String> {
    let id = &result.identified;
    let held_out = result.training_rows..log.t.len();
    let before = residuals(file_robot, &id.file_offset, log, held_out.clone())?;
    let after = residuals(&id.robot, &id.sensor_offset, log, held_out.clone())?;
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
        error_bars: Vec::new(),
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
            categories: Vec::new(),
        })
        .collect();
    Ok(Figure {
        title: format!(
            "{}: raw - offset - predicted base wrench on the held-out rows",
            file_robot.name
        ),
        panels,
        columns: 2,
        cell: (620, 300),
    })
}

/// The RMS per axis on both parts, before and after, for the identified file and least
/// squares: forces and moments, the axes as categories; each series a little apart from the
/// next, so that none hides another where they agree.
fn rms_figure(result: &LogIdentification) -> Figure {
    let id = &result.identified;
    let mut parts: Vec<(&str, RGBColor, &[f64; 6])> = vec![
        ("training, file model", ORANGE, &result.training_before),
        ("training, identified", GREEN, &result.training_after),
        ("training, least squares", PURPLE, &id.rms_least_squares),
    ];
    if result.held_out_rows > 0 {
        parts.extend([
            ("held out, file model", RED, &result.held_out_before),
            ("held out, identified", BLUE, &result.held_out_after),
            (
                "held out, least squares",
                GREY,
                &result.held_out_least_squares,
            ),
        ]);
    }
    let count = parts.len() as f64;
    let rms_panel = |title: &str, first: usize| Panel {
        title: title.into(),
        x_label: "axis".into(),
        y_label: format!("RMS [{}]", unit(first)),
        series: parts
            .iter()
            .enumerate()
            .map(|(i, &(name, colour, values))| Series {
                name: name.into(),
                colour,
                dashed: false,
                markers: true,
                points: (0..3)
                    .map(|k| {
                        let dodge = 0.09 * (i as f64 - 0.5 * (count - 1.0));
                        (k as f64 + dodge, values[first + k])
                    })
                    .collect(),
                error_bars: Vec::new(),
            })
            .collect(),
        categories: WRENCH[first..first + 3]
            .iter()
            .map(|s| s.to_string())
            .collect(),
    };
    Figure {
        title: "Residual RMS per axis, before and after identification".into(),
        panels: vec![rms_panel("forces", 0), rms_panel("moments", 3)],
        columns: 2,
        cell: (620, 340),
    }
}

/// Each base parameter's change from the file, relative to its size, with one standard
/// deviation from the data as an error bar: the identified file's and least squares'. Those
/// the data do not fix are drawn apart, without a bar.
fn base_parameter_figure(result: &LogIdentification) -> Figure {
    let id = &result.identified;
    let scale = |b: &dh_identification::IdentifiedBase| {
        b.file
            .abs()
            .max(b.identified.abs())
            .max(b.standard_deviation().unwrap_or(0.0))
            .max(f64::MIN_POSITIVE)
    };
    let series = |name: &str,
                  colour,
                  held: bool,
                  value: fn(&dh_identification::IdentifiedBase) -> f64,
                  dodge: f64| {
        let chosen: Vec<(usize, &dh_identification::IdentifiedBase)> = id
            .base
            .iter()
            .enumerate()
            .filter(|(_, b)| b.standard_deviation().is_none() == held)
            .collect();
        Series {
            name: name.into(),
            colour,
            dashed: false,
            markers: true,
            points: chosen
                .iter()
                .map(|&(k, b)| (k as f64 + dodge, 100.0 * (value(b) - b.file) / scale(b)))
                .collect(),
            error_bars: chosen
                .iter()
                .map(|&(_, b)| 100.0 * b.standard_deviation().unwrap_or(0.0) / scale(b))
                .collect(),
        }
    };
    Figure {
        title: "Base parameters: change from the file, with one standard deviation from the data"
            .into(),
        panels: vec![Panel {
            title: "change relative to the parameter's size".into(),
            x_label: "base parameter (beta[k] as dh identify lists them)".into(),
            y_label: "change [%]".into(),
            series: vec![
                series("identified file", BLUE, false, |b| b.identified, -0.15),
                series("least squares", PURPLE, false, |b| b.least_squares, 0.15),
                series(
                    "held (confounded or not excited)",
                    RED,
                    true,
                    |b| b.identified,
                    0.0,
                ),
            ],
            categories: (0..id.base.len()).map(|k| k.to_string()).collect(),
        }],
        columns: 1,
        cell: (1400, 460),
    }
}

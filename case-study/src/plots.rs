//! The case study's figures (the drawing itself is `dh-plots`, shared with the `dh` command).

use crate::detection::DetectionResults;
use crate::studies::collision::CollisionStudy;
use crate::studies::compensation::CompensationStudy;
use crate::studies::mismatch::MismatchStudy;
use crate::AXES;
use dh_dynamics::Wrench;
use dh_plots::{write, Figure, Panel, RGBColor, Series, BLUE, GREEN, ORANGE, PURPLE, RED};
use std::path::Path;

/// Every figure of the case study, into `out`: `theory_vs_simulation`,
/// `compensated_residual` and `detection_rate`, each as SVG and PNG.
pub fn write_all(
    out: &Path,
    compensation: &CompensationStudy,
    collision: &CollisionStudy,
    mismatch: &MismatchStudy,
) -> Result<(), String> {
    write(
        out,
        "theory_vs_simulation",
        &theory_vs_simulation(compensation),
    )?;
    write(
        out,
        "compensated_residual",
        &compensated_residual(compensation),
    )?;
    write(
        out,
        "detection_rate",
        &detection_rate(&[
            Curve::new("exact model", BLUE, &collision.exact_model),
            Curve::new(
                "model mismatch (2 % mass, 10 mm COM)",
                RED,
                &mismatch.exact_thresholds,
            ),
            Curve::new(
                "mismatch, thresholds 250 N / 800 N*m",
                GREEN,
                &mismatch.raised_thresholds,
            ),
            Curve::new(
                "mismatch, identified model, 32 N / 55 N*m",
                PURPLE,
                &mismatch.identified_model,
            ),
        ]),
    )
}

fn unit(axis: usize) -> &'static str {
    if axis < 3 {
        "N"
    } else {
        "N*m"
    }
}

/// One axis of `values` over the recording's time.
fn over_time(
    c: &CompensationStudy,
    name: &str,
    colour: RGBColor,
    dashed: bool,
    values: &[Wrench],
    axis: usize,
) -> Series {
    Series {
        name: name.into(),
        colour,
        dashed,
        markers: false,
        points: (c.samples.iter().zip(values))
            .map(|(s, w)| (s.t, w.to_array()[axis]))
            .collect(),
        error_bars: Vec::new(),
    }
}

/// A figure of six panels over time, one per wrench axis: `panel` titles each axis's,
/// `series` draws it.
fn six_axes(
    title: &str,
    panel: impl Fn(&str) -> String,
    series: impl Fn(usize) -> Vec<Series>,
) -> Figure {
    Figure {
        title: title.into(),
        panels: (0..6)
            .map(|axis| Panel {
                title: panel(AXES[axis]),
                x_label: "time [s]".into(),
                y_label: format!("{} [{}]", AXES[axis], unit(axis)),
                series: series(axis),
                categories: Vec::new(),
            })
            .collect(),
        columns: 3,
        cell: (620, 380),
    }
}

/// The simulated sensor and the compensation from the exact state.
fn theory_vs_simulation(c: &CompensationStudy) -> Figure {
    six_axes(
        "KUKA KR 1000 titan: base wrench, theory vs simulation",
        |axis| format!("{axis} on the sensor"),
        |axis| {
            vec![
                over_time(
                    c,
                    "simulation (MuJoCo sensor)",
                    BLUE,
                    false,
                    &c.simulation,
                    axis,
                ),
                over_time(
                    c,
                    "theory (generated Newton-Euler)",
                    ORANGE,
                    true,
                    &c.exact,
                    axis,
                ),
            ]
        },
    )
}

/// The compensated reading, raw - compensation, for the estimated and the exact state.
fn compensated_residual(c: &CompensationStudy) -> Figure {
    let diff = |theory: &[Wrench]| -> Vec<Wrench> {
        (c.simulation.iter().zip(theory))
            .map(|(s, t)| *s - *t)
            .collect()
    };
    let (diff_estimated, diff_exact) = (diff(&c.estimated), diff(&c.exact));
    six_axes(
        "Compensated sensor reading (should stay at zero)",
        |axis| format!("{axis}: raw - compensation"),
        |axis| {
            vec![
                over_time(
                    c,
                    "estimated state (1 kHz encoders)",
                    RED,
                    false,
                    &diff_estimated,
                    axis,
                ),
                over_time(c, "exact state", BLUE, false, &diff_exact, axis),
            ]
        },
    )
}

/// One curve of the detection rate.
struct Curve<'a> {
    name: &'a str,
    colour: RGBColor,
    results: &'a DetectionResults,
}

impl<'a> Curve<'a> {
    fn new(name: &'a str, colour: RGBColor, results: &'a DetectionResults) -> Self {
        Curve {
            name,
            colour,
            results,
        }
    }
}

/// The detection rate against the peak force, one series per curve.
fn detection_rate(curves: &[Curve]) -> Figure {
    let rate = |curve: &Curve| Series {
        name: curve.name.into(),
        colour: curve.colour,
        dashed: false,
        markers: true,
        points: (curve.results.by_force.iter())
            .map(|f| {
                let rate = curve.results.detection_rate(f.force_n).unwrap_or(0.0);
                (f.force_n, 100.0 * rate)
            })
            .collect(),
        error_bars: Vec::new(),
    };
    Figure {
        title: "Collision detection rate against contact force (ramps and impacts)".into(),
        panels: vec![Panel {
            title: "detected contacts".into(),
            x_label: "peak contact force [N]".into(),
            y_label: "detected [%]".into(),
            series: curves.iter().map(rate).collect(),
            categories: Vec::new(),
        }],
        columns: 1,
        cell: (900, 480),
    }
}

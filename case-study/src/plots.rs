//! The case study's figures (the drawing itself is `dh-plots`, shared with the `dh` command).

use crate::evaluation::{CollisionStudy, Compensation, Results};
use crate::AXES;
use dh_dynamics::Wrench;
use dh_plots::{write, Figure, Panel, RGBColor, Series, BLUE, GREEN, ORANGE, PURPLE, RED};
use std::path::Path;

fn unit(axis: usize) -> &'static str {
    if axis < 3 {
        "N"
    } else {
        "N*m"
    }
}

/// Every figure of the case study, into `out`: `theory_vs_simulation`,
/// `compensated_residual` and `detection_rate`, each as SVG and PNG.
pub fn write_all(out: &Path, c: &Compensation, s: &CollisionStudy) -> Result<(), String> {
    let series =
        |name: &str, colour: RGBColor, dashed: bool, values: &[Wrench], axis: usize| Series {
            name: name.into(),
            colour,
            dashed,
            markers: false,
            points: c
                .samples
                .iter()
                .zip(values)
                .map(|(s, w)| (s.t, w.to_array()[axis]))
                .collect(),
        };
    let panels: Vec<Panel> = (0..6)
        .map(|axis| Panel {
            title: format!("{} on the sensor", AXES[axis]),
            x_label: "time [s]".into(),
            y_label: format!("{} [{}]", AXES[axis], unit(axis)),
            series: vec![
                series(
                    "simulation (MuJoCo sensor)",
                    BLUE,
                    false,
                    &c.simulation,
                    axis,
                ),
                series(
                    "theory (generated Newton-Euler)",
                    ORANGE,
                    true,
                    &c.exact,
                    axis,
                ),
            ],
        })
        .collect();
    write(
        out,
        "theory_vs_simulation",
        &Figure {
            title: "KUKA KR 1000 titan: base wrench, theory vs simulation".into(),
            panels,
            columns: 3,
            cell: (620, 380),
        },
    )?;
    let diff = |theory: &[Wrench]| -> Vec<Wrench> {
        c.simulation
            .iter()
            .zip(theory)
            .map(|(s, t)| *s - *t)
            .collect()
    };
    let (diff_estimated, diff_exact) = (diff(&c.estimated), diff(&c.exact));
    let residual_panels: Vec<Panel> = (0..6)
        .map(|axis| Panel {
            title: format!("{}: raw - compensation", AXES[axis]),
            x_label: "time [s]".into(),
            y_label: format!("{} [{}]", AXES[axis], unit(axis)),
            series: vec![
                series(
                    "estimated state (1 kHz encoders)",
                    RED,
                    false,
                    &diff_estimated,
                    axis,
                ),
                series("exact state", BLUE, false, &diff_exact, axis),
            ],
        })
        .collect();
    write(
        out,
        "compensated_residual",
        &Figure {
            title: "Compensated sensor reading (should stay at zero)".into(),
            panels: residual_panels,
            columns: 3,
            cell: (620, 380),
        },
    )?;
    let rate_series = |name: &str, colour: RGBColor, r: &Results| Series {
        name: name.into(),
        colour,
        dashed: false,
        markers: true,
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
        out,
        "detection_rate",
        &Figure {
            title: "Collision detection rate against contact force (ramps and impacts)".into(),
            panels: vec![Panel {
                title: "detected contacts".into(),
                x_label: "peak contact force [N]".into(),
                y_label: "detected [%]".into(),
                series: vec![
                    rate_series("exact model", BLUE, &s.exact_model),
                    rate_series("model mismatch (2 % mass, 10 mm COM)", RED, &s.mismatch),
                    rate_series(
                        "mismatch, thresholds 250 N / 800 N*m",
                        GREEN,
                        &s.mismatch_raised,
                    ),
                    rate_series(
                        "mismatch, identified model, 32 N / 55 N*m",
                        PURPLE,
                        &s.mismatch_identified,
                    ),
                ],
            }],
            columns: 1,
            cell: (900, 480),
        },
    )
}

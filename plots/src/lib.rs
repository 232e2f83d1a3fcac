//! Figures for the case study and the `dh` command: panels of curves on a grid under a title
//! and a shared legend, drawn with `plotters` and written as SVG and PNG side by side. Text
//! uses DejaVu Sans embedded from the `dejavu` crate (registered with plotters' `ab_glyph`
//! font support), so that no system font is needed.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
pub use plotters::style::RGBColor;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::OnceLock;

const FONT: &str = "sans-serif";
pub const BLUE: RGBColor = RGBColor(0x1f, 0x5f, 0xbf);
pub const ORANGE: RGBColor = RGBColor(0xe8, 0x73, 0x0c);
pub const RED: RGBColor = RGBColor(0xb0, 0x30, 0x2c);
pub const GREEN: RGBColor = RGBColor(0x2e, 0x8b, 0x3c);
pub const PURPLE: RGBColor = RGBColor(0x8a, 0x4f, 0xb0);
pub const GREY: RGBColor = RGBColor(0x55, 0x55, 0x55);

/// One curve.
pub struct Series {
    pub name: String,
    pub colour: RGBColor,
    pub dashed: bool,
    /// Whether to mark each point (for curves through few points).
    pub markers: bool,
    pub points: Vec<(f64, f64)>,
    /// Half-widths of error bars, one per point (none when empty).
    pub error_bars: Vec<f64>,
}

/// One chart.
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Names of x = 0, 1, 2, ...: the x-axis is categories, not numbers, and each series is
    /// drawn as markers only (a line between categories would mean nothing). Empty: numbers.
    pub categories: Vec<String>,
}

/// Panels on a grid of `columns`, each `cell` pixels, under a title and a legend of the
/// first panel's series (the panels share their series' names and colours).
pub struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
    pub columns: usize,
    pub cell: (u32, u32),
}

fn register_fonts() -> Result<(), String> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err("cannot register the embedded DejaVu Sans font".into())
    }
}

/// A tick label: short, in scientific notation only for very large or small values.
fn label(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e5 || v.abs() < 1e-3 {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    }
}

const TITLE_HEIGHT: u32 = 46;
const LEGEND_ROW: u32 = 26;
const LEGEND_SWATCH: i32 = 40;
const LEGEND_MARGIN: i32 = 30;

/// Legend entries placed left to right, wrapping onto a new row before the right edge: each
/// entry's row and x.
fn legend_layout<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: &[Series],
    width: u32,
) -> Result<Vec<(u32, i32)>, String> {
    let font = TextStyle::from((FONT, 17).into_font());
    let (mut row, mut x) = (0u32, LEGEND_MARGIN);
    let mut placed = Vec::new();
    for s in series {
        let (text_width, _) = root
            .estimate_text_size(&s.name, &font)
            .map_err(|e| e.to_string())?;
        let entry = LEGEND_SWATCH + 8 + text_width as i32;
        if x > LEGEND_MARGIN && x + entry > width as i32 - LEGEND_MARGIN {
            row += 1;
            x = LEGEND_MARGIN;
        }
        placed.push((row, x));
        x += entry + LEGEND_MARGIN;
    }
    Ok(placed)
}

fn style(s: &Series) -> ShapeStyle {
    s.colour.stroke_width(2)
}

/// The figure: its title and legend at the top, then the panels on their grid.
fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, figure: &Figure) -> Result<(), String> {
    let (width, _) = root.dim_in_pixel();
    root.fill(&WHITE).map_err(message::<DB>)?;
    let legend: &[Series] = figure.panels.first().map_or(&[], |p| &p.series);
    let placed = legend_layout(&root, legend, width)?;
    let legend_rows = placed.last().map_or(0, |p| p.0 + 1);
    let header = TITLE_HEIGHT + legend_rows * LEGEND_ROW + 8;
    let (top, body) = root.split_vertically(header);
    draw_title(&top, &figure.title, width)?;
    draw_legend(&top, legend, &placed)?;
    let rows = figure.panels.len().div_ceil(figure.columns);
    let cells = body.split_evenly((rows, figure.columns));
    for (cell, panel) in cells.iter().zip(&figure.panels) {
        draw_panel(cell, panel)?;
    }
    root.present().map_err(message::<DB>)
}

/// A drawing error as text.
fn message<DB: DrawingBackend>(e: DrawingAreaErrorKind<DB::ErrorType>) -> String {
    e.to_string()
}

/// The figure's title, centred at the top.
fn draw_title<DB: DrawingBackend>(
    top: &DrawingArea<DB, Shift>,
    title: &str,
    width: u32,
) -> Result<(), String> {
    top.draw(&Text::new(
        title.to_owned(),
        (width as i32 / 2, 10),
        (FONT, 22)
            .into_font()
            .style(FontStyle::Bold)
            .into_text_style(top)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            )),
    ))
    .map_err(message::<DB>)
}

/// Each series' swatch and name, where `legend_layout` placed it.
fn draw_legend<DB: DrawingBackend>(
    top: &DrawingArea<DB, Shift>,
    legend: &[Series],
    placed: &[(u32, i32)],
) -> Result<(), String> {
    let e = message::<DB>;
    for (s, &(row, x)) in legend.iter().zip(placed) {
        let y = TITLE_HEIGHT as i32 + (row * LEGEND_ROW) as i32 + LEGEND_ROW as i32 / 2;
        let swatch = [(x, y), (x + LEGEND_SWATCH, y)];
        if s.dashed {
            top.draw(&DashedPathElement::new(
                swatch,
                8,
                5,
                s.colour.stroke_width(3),
            ))
            .map_err(e)?;
        } else {
            top.draw(&PathElement::new(swatch, s.colour.stroke_width(3)))
                .map_err(e)?;
        }
        top.draw(&Text::new(
            s.name.clone(),
            (x + LEGEND_SWATCH + 8, y),
            (FONT, 17).into_font().into_text_style(top).pos(
                plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Left,
                    plotters::style::text_anchor::VPos::Center,
                ),
            ),
        ))
        .map_err(e)?;
    }
    Ok(())
}

/// The smallest and largest x and y of the panel's points, `None` if it has none.
fn data_range(panel: &Panel) -> Option<(f64, f64, f64, f64)> {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for s in &panel.series {
        for (k, &(x, y)) in s.points.iter().enumerate() {
            let bar = s.error_bars.get(k).copied().unwrap_or(0.0).abs();
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y - bar);
            y1 = y1.max(y + bar);
        }
    }
    if x0 > x1 {
        None
    } else if panel.categories.is_empty() {
        Some((x0, x1, y0, y1))
    } else {
        Some((-0.5, panel.categories.len() as f64 - 0.5, y0, y1))
    }
}

/// The category at x, if x is one's position.
fn category(categories: &[String], x: f64) -> String {
    let k = x.round();
    if (x - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < categories.len() {
        categories[k as usize].clone()
    } else {
        String::new()
    }
}

/// One chart in its cell: axes over the data (y padded), the curves, and a frame; nothing
/// for a panel without points.
fn draw_panel<DB: DrawingBackend>(
    cell: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), String> {
    let e = message::<DB>;
    let Some((x0, x1, y0, y1)) = data_range(panel) else {
        return Ok(());
    };
    let pad = ((y1 - y0) * 0.08).max(1e-12 * y1.abs().max(1.0));
    let (y0, y1) = (y0 - pad, y1 + pad);
    let mut chart = ChartBuilder::on(cell)
        .caption(&panel.title, (FONT, 18).into_font().style(FontStyle::Bold))
        .margin_top(6)
        .margin_left(10)
        .margin_right(24)
        .margin_bottom(6)
        .x_label_area_size(48)
        .y_label_area_size(86)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    let categorical = !panel.categories.is_empty();
    let x_label = |v: &f64| {
        if categorical {
            category(&panel.categories, *v)
        } else {
            label(*v)
        }
    };
    chart
        .configure_mesh()
        .x_labels(if categorical {
            panel.categories.len() + 1
        } else {
            6
        })
        .y_labels(6)
        .x_label_formatter(&x_label)
        .y_label_formatter(&|v| label(*v))
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .bold_line_style(RGBColor(0xdd, 0xdd, 0xdd))
        .light_line_style(TRANSPARENT)
        .draw()
        .map_err(e)?;
    draw_curves(&mut chart, &panel.series, categorical)?;
    draw_frame(&mut chart)
}

/// A panel's chart: f64 on both axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Each series as a line, solid or dashed, with its points marked if it asks for it (over
/// categories: markers only), and its error bars.
fn draw_curves<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    series: &[Series],
    categorical: bool,
) -> Result<(), String> {
    let e = message::<DB>;
    for s in series {
        for (&(x, y), &bar) in s.points.iter().zip(&s.error_bars) {
            let cap = 0.08;
            let lines = [
                vec![(x, y - bar), (x, y + bar)],
                vec![(x - cap, y - bar), (x + cap, y - bar)],
                vec![(x - cap, y + bar), (x + cap, y + bar)],
            ];
            chart
                .draw_series(
                    lines
                        .into_iter()
                        .map(|l| PathElement::new(l, s.colour.stroke_width(1))),
                )
                .map_err(e)?;
        }
        if categorical {
            chart
                .draw_series(
                    s.points
                        .iter()
                        .map(|&p| Circle::new(p, 4, s.colour.filled())),
                )
                .map_err(e)?;
            continue;
        }
        if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(
                    s.points.iter().copied(),
                    8,
                    5,
                    style(s),
                ))
                .map_err(e)?;
        } else {
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), style(s)))
                .map_err(e)?;
        }
        if s.markers {
            chart
                .draw_series(
                    s.points
                        .iter()
                        .map(|&p| Circle::new(p, 4, s.colour.filled())),
                )
                .map_err(e)?;
        }
    }
    Ok(())
}

/// The plotting area's frame.
fn draw_frame<DB: DrawingBackend>(chart: &mut Chart<DB>) -> Result<(), String> {
    let (xr, yr) = (chart.x_range(), chart.y_range());
    chart
        .draw_series(std::iter::once(PathElement::new(
            [
                (xr.start, yr.start),
                (xr.end, yr.start),
                (xr.end, yr.end),
                (xr.start, yr.end),
                (xr.start, yr.start),
            ],
            BLACK.stroke_width(1),
        )))
        .map_err(message::<DB>)?;
    Ok(())
}

/// Writes `figure` as `{name}.svg` and `{name}.png` in `out`.
pub fn write(out: &Path, name: &str, figure: &Figure) -> Result<(), String> {
    register_fonts()?;
    let rows = figure.panels.len().div_ceil(figure.columns) as u32;
    let probe_rows = {
        // The legend's height depends on its text: measure on a throwaway backend.
        let mut sink = String::new();
        let probe =
            SVGBackend::with_string(&mut sink, (figure.cell.0 * figure.columns as u32, 100))
                .into_drawing_area();
        let legend: &[Series] = figure.panels.first().map_or(&[], |p| &p.series);
        let placed = legend_layout(&probe, legend, figure.cell.0 * figure.columns as u32)?;
        placed.last().map_or(0, |p| p.0 + 1)
    };
    let size = (
        figure.cell.0 * figure.columns as u32,
        figure.cell.1 * rows + TITLE_HEIGHT + probe_rows * LEGEND_ROW + 8,
    );
    let svg = out.join(format!("{name}.svg"));
    draw(SVGBackend::new(&svg, size).into_drawing_area(), figure)
        .map_err(|e| format!("{}: {e}", svg.display()))?;
    let png = out.join(format!("{name}.png"));
    draw(BitMapBackend::new(&png, size).into_drawing_area(), figure)
        .map_err(|e| format!("{}: {e}", png.display()))
}

//! A few line charts as SVG: enough for theory-vs-simulation panels, with no dependency.

use std::fmt::Write;

pub struct Series {
    pub name: String,
    pub colour: &'static str,
    pub dashed: bool,
    pub points: Vec<(f64, f64)>,
}

pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// Tick positions covering [lo, hi] at a 1-2-5 step.
fn ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    let span = (hi - lo).max(1e-300);
    let raw = span / count as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(raw);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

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

/// Panels on a grid of `columns`, each `cell` pixels, with a title and a legend at the top.
pub fn figure(title: &str, panels: &[Panel], columns: usize, cell: (f64, f64)) -> String {
    let rows = panels.len().div_ceil(columns);
    let (width, height) = (cell.0 * columns as f64, cell.1 * rows as f64 + 70.0);
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="DejaVu Sans, Arial, sans-serif">
<rect width="100%" height="100%" fill="white"/>
<text x="{}" y="30" font-size="22" text-anchor="middle" font-weight="bold">{title}</text>"#,
        width / 2.0
    );
    if let Some(first) = panels.first() {
        let mut x = 40.0;
        for s in &first.series {
            let dash = if s.dashed {
                r#" stroke-dasharray="8 5""#
            } else {
                ""
            };
            let _ = writeln!(
                out,
                r#"<line x1="{x}" y1="52" x2="{}" y2="52" stroke="{}" stroke-width="3"{dash}/><text x="{}" y="58" font-size="17">{}</text>"#,
                x + 40.0,
                s.colour,
                x + 48.0,
                s.name
            );
            x += 60.0 + 10.0 * s.name.len() as f64;
        }
    }
    for (k, panel) in panels.iter().enumerate() {
        let ox = (k % columns) as f64 * cell.0;
        let oy = 70.0 + (k / columns) as f64 * cell.1;
        let (left, right, top, bottom) =
            (ox + 95.0, ox + cell.0 - 20.0, oy + 35.0, oy + cell.1 - 55.0);
        let points = panel.series.iter().flat_map(|s| s.points.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in points {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if x0 > x1 {
            continue;
        }
        let pad = ((y1 - y0) * 0.08).max(1e-12 * y1.abs().max(1.0));
        let (y0, y1) = (y0 - pad, y1 + pad);
        let sx = |x: f64| left + (x - x0) / (x1 - x0).max(1e-300) * (right - left);
        let sy = |y: f64| bottom - (y - y0) / (y1 - y0).max(1e-300) * (bottom - top);
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" font-size="18" text-anchor="middle" font-weight="bold">{}</text>
<rect x="{left}" y="{top}" width="{}" height="{}" fill="none" stroke="black"/>"#,
            (left + right) / 2.0,
            oy + 24.0,
            panel.title,
            right - left,
            bottom - top
        );
        for t in ticks(y0, y1, 5) {
            let y = sy(t);
            let _ = writeln!(
                out,
                r##"<line x1="{left}" y1="{y}" x2="{right}" y2="{y}" stroke="#ddd"/><text x="{}" y="{}" font-size="14" text-anchor="end">{}</text>"##,
                left - 6.0,
                y + 5.0,
                label(t)
            );
        }
        for t in ticks(x0, x1, 5) {
            let x = sx(t);
            let _ = writeln!(
                out,
                r##"<line x1="{x}" y1="{top}" x2="{x}" y2="{bottom}" stroke="#eee"/><text x="{x}" y="{}" font-size="14" text-anchor="middle">{}</text>"##,
                bottom + 20.0,
                label(t)
            );
        }
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" font-size="15" text-anchor="middle">{}</text>
<text x="{}" y="{}" font-size="15" text-anchor="middle" transform="rotate(-90 {} {})">{}</text>"#,
            (left + right) / 2.0,
            bottom + 42.0,
            panel.x_label,
            ox + 22.0,
            (top + bottom) / 2.0,
            ox + 22.0,
            (top + bottom) / 2.0,
            panel.y_label
        );
        for s in &panel.series {
            let path: Vec<String> = s
                .points
                .iter()
                .map(|&(x, y)| format!("{:.1},{:.1}", sx(x), sy(y)))
                .collect();
            let dash = if s.dashed {
                r#" stroke-dasharray="8 5""#
            } else {
                ""
            };
            let _ = writeln!(
                out,
                r#"<polyline fill="none" stroke="{}" stroke-width="2.2"{dash} points="{}"/>"#,
                s.colour,
                path.join(" ")
            );
        }
    }
    out.push_str("</svg>\n");
    out
}

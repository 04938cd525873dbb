//! Charts as SVG (text and all), and SVG to PNG with resvg and the
//! system's fonts (a machine with no fonts gets PNGs without text; the SVGs
//! always have it).

use crate::error::{Error, Result};
use crate::html::escape as esc;
use std::fmt::Write;
use std::path::Path;

/// Colours of the series, in order.
pub const PALETTE: [&str; 10] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// The opening of a chart: the svg element, a white background, the title centred at `title_x`.
fn open_svg(w: f64, h: f64, title_x: f64, title: &str) -> String {
    format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="DejaVu Sans, Arial, sans-serif" font-size="12"><rect width="100%" height="100%" fill="#ffffff"/><text x="{title_x}" y="24" font-size="16" text-anchor="middle">{}</text>"##,
        esc(title)
    )
}

/// A line chart of series over a shared x axis (0..n-1), y in 0..1.
pub fn line_chart(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<f64>)],
) -> String {
    let (w, h, left, right, top, bottom) = (900.0, 420.0, 60.0, 190.0, 40.0, 50.0);
    let (pw, ph) = (w - left - right, h - top - bottom);
    let n = series.iter().map(|s| s.1.len()).max().unwrap_or(0).max(2);
    let mut s = open_svg(w, h, left + pw / 2.0, title);
    for k in 0..=5 {
        let v = k as f64 / 5.0;
        let y = top + ph * (1.0 - v);
        let _ = write!(
            s,
            r##"<line x1="{left}" y1="{y}" x2="{}" y2="{y}" stroke="#dddddd"/><text x="{}" y="{}" text-anchor="end">{v:.1}</text>"##,
            left + pw,
            left - 6.0,
            y + 4.0
        );
    }
    let ticks = 10.min(n - 1);
    for k in 0..=ticks {
        let i = k * (n - 1) / ticks.max(1);
        let x = left + pw * i as f64 / (n - 1) as f64;
        let _ = write!(
            s,
            r#"<text x="{x}" y="{}" text-anchor="middle">{}</text>"#,
            top + ph + 18.0,
            i + 1
        );
    }
    let _ = write!(
        s,
        r##"<rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="#333333"/>"##
    );
    let _ = write!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        left + pw / 2.0,
        h - 12.0,
        esc(x_label)
    );
    let _ = write!(
        s,
        r#"<text x="16" y="{}" text-anchor="middle" transform="rotate(-90 16 {})">{}</text>"#,
        top + ph / 2.0,
        top + ph / 2.0,
        esc(y_label)
    );
    for (k, (name, ys)) in series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let points: Vec<String> = ys
            .iter()
            .enumerate()
            .map(|(i, v)| {
                format!(
                    "{:.1},{:.1}",
                    left + pw * i as f64 / (n - 1) as f64,
                    top + ph * (1.0 - v.clamp(0.0, 1.0))
                )
            })
            .collect();
        let _ = write!(
            s,
            r#"<polyline fill="none" stroke="{colour}" stroke-width="1.6" points="{}"/>"#,
            points.join(" ")
        );
        let ly = top + 14.0 + 18.0 * k as f64;
        let _ = write!(
            s,
            r#"<line x1="{}" y1="{ly}" x2="{}" y2="{ly}" stroke="{colour}" stroke-width="3"/><text x="{}" y="{}">{}</text>"#,
            w - right + 12.0,
            w - right + 34.0,
            w - right + 40.0,
            ly + 4.0,
            esc(name)
        );
    }
    s.push_str("</svg>");
    s
}

/// Horizontal stacked bars of fractions (each row sums to 1 or less).
pub fn stacked_bars(title: &str, parts: &[&str], rows: &[(String, Vec<f64>)]) -> String {
    let colours = ["#2ca02c", "#bbbbbb", "#d62728"];
    let (left, bar, gap) = (150.0, 22.0, 10.0);
    let pw = 600.0;
    let h = 70.0 + rows.len() as f64 * (bar + gap) + 30.0;
    let w = left + pw + 40.0;
    let mut s = open_svg(w, h, left + pw / 2.0, title);
    for (k, p) in parts.iter().enumerate() {
        let x = left + 150.0 * k as f64;
        let _ = write!(
            s,
            r#"<rect x="{x}" y="36" width="14" height="14" fill="{}"/><text x="{}" y="47">{}</text>"#,
            colours[k % 3],
            x + 20.0,
            esc(p)
        );
    }
    for (r, (name, fr)) in rows.iter().enumerate() {
        let y = 64.0 + r as f64 * (bar + gap);
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" text-anchor="end">{}</text>"#,
            left - 8.0,
            y + bar * 0.7,
            esc(name)
        );
        let mut x = left;
        for (k, f) in fr.iter().enumerate() {
            let bw = pw * f.clamp(0.0, 1.0);
            let _ = write!(
                s,
                r#"<rect x="{x:.1}" y="{y}" width="{bw:.1}" height="{bar}" fill="{}"/>"#,
                colours[k % 3]
            );
            if bw > 30.0 {
                let _ = write!(
                    s,
                    r#"<text x="{:.1}" y="{}" text-anchor="middle" fill="white">{:.0} %</text>"#,
                    x + bw / 2.0,
                    y + bar * 0.7,
                    100.0 * f
                );
            }
            x += bw;
        }
    }
    s.push_str("</svg>");
    s
}

/// Writes an SVG and its PNG rendering beside it.
pub fn write_svg_and_png(svg: &str, svg_path: &Path, png_path: &Path) -> Result<()> {
    crate::files::write_text(svg_path, svg)?;
    let mut opt = resvg::usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    let err = |reason: String| Error::Image {
        path: png_path.to_path_buf(),
        reason,
    };
    let tree = resvg::usvg::Tree::from_str(svg, &opt).map_err(|e| err(e.to_string()))?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| err("empty picture".into()))?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    let png = pixmap.encode_png().map_err(|e| err(e.to_string()))?;
    crate::files::write_atomic(png_path, &png)
}

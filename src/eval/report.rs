//! Writing an evaluation: metrics.json, frames.csv, plots (SVG and PNG),
//! overlays (input, label and each method side by side, with the chosen and
//! the true way as arrows) and index.html, which opens with no server.

use super::svg::{line_chart, stacked_bars, write_svg_and_png};
use super::Evaluation;
use crate::error::Result;
use crate::files::{make_dir, write_text as write};
use crate::frame::{overlay, save_rgb};
use crate::html::{csv_field, escape, url_path};
use crate::nav::Decision;
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;

/// metrics.json as a value; `timing` false leaves out the machine-dependent
/// fields (ms, backend), for comparing runs.
pub fn metrics_json(ev: &Evaluation, timing: bool) -> serde_json::Value {
    let methods: serde_json::Map<String, serde_json::Value> = ev
        .methods
        .iter()
        .map(|m| (m.method.to_string(), m.to_json(timing)))
        .collect();
    json!({
        "dataset": ev.dataset,
        "frames": ev.frames,
        "labelled_pixels": ev.labelled_pixels,
        "backend": if timing { json!(ev.backend.split(':').next().unwrap_or("").trim()) } else { serde_json::Value::Null },
        "adapter": if timing { json!(ev.backend) } else { serde_json::Value::Null },
        "labelled_frames": ev.labelled_frames,
        "skipped_frames": ev.skipped.len(),
        "note": if ev.labelled_frames > 0 { serde_json::Value::Null } else { json!("no labels: accuracy needs labels; timing and decisions only") },
        "warnings": ev.warnings,
        "methods": methods,
    })
}

fn frames_csv(ev: &Evaluation, columns: u32) -> String {
    let mut s = String::from("sequence,frame,method,error,decision,truth,outcome,ms\n");
    for r in &ev.records {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{:.3}",
            csv_field(&r.sequence),
            csv_field(&r.frame),
            r.method,
            r.error().map_or(String::new(), |e| format!("{e:.6}")),
            r.decision.name(columns),
            r.truth.map_or(String::new(), |t| t.name(columns)),
            r.outcome.map_or(String::new(), |o| o.to_string()),
            r.ms
        );
    }
    s
}

/// Draws a thick line on an RGB image.
fn line(
    img: &mut image::RgbImage,
    (x0, y0): (f64, f64),
    (x1, y1): (f64, f64),
    colour: [u8; 3],
    r: f64,
) {
    let steps = ((x1 - x0).hypot(y1 - y0) * 2.0).max(1.0) as usize;
    for k in 0..=steps {
        let t = k as f64 / steps as f64;
        let (cx, cy) = (x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
        let ri = r.ceil() as i64;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                let (x, y) = (cx as i64 + dx, cy as i64 + dy);
                if (dx * dx + dy * dy) as f64 <= r * r
                    && x >= 0
                    && y >= 0
                    && (x as u32) < img.width()
                    && (y as u32) < img.height()
                {
                    img.put_pixel(x as u32, y as u32, image::Rgb(colour));
                }
            }
        }
    }
}

/// Draws a decision: an arrow from the bottom centre to its column, or a bar for stop.
pub fn draw_decision(img: &mut image::RgbImage, d: Decision, columns: u32, colour: [u8; 3]) {
    let (w, h) = (img.width() as f64, img.height() as f64);
    let r = (w / 160.0).max(1.5);
    let from = (w / 2.0, h - 2.0 * r);
    match d {
        Decision::Stop => {
            line(
                img,
                (w * 0.35, h * 0.8),
                (w * 0.65, h * 0.8),
                colour,
                r * 1.5,
            );
        }
        Decision::Column(k) => {
            let to = ((k as f64 + 0.5) * w / columns as f64, h * 0.45);
            line(img, from, to, colour, r);
            let (dx, dy) = (to.0 - from.0, to.1 - from.1);
            let len = dx.hypot(dy);
            let (ux, uy) = (dx / len, dy / len);
            let head = h * 0.08;
            for s in [-1.0, 1.0] {
                let (hx, hy) = (
                    -ux * head + s * -uy * head * 0.6,
                    -uy * head + s * ux * head * 0.6,
                );
                line(img, to, (to.0 + hx, to.1 + hy), colour, r);
            }
        }
    }
}

/// Colour of the chosen way's arrow (yellow) and of the true way's (cyan).
const CHOSEN: [u8; 3] = [255, 230, 0];
const TRUE_WAY: [u8; 3] = [0, 220, 255];

fn overlay_strip(s: &super::Sample, columns: u32) -> image::RgbImage {
    let (w, h) = (s.front.width, s.front.height);
    let mut panels = vec![s.front.to_rgb()];
    if let Some(l) = &s.label {
        let mut p = overlay(&s.front, l);
        if let Some(t) = s.truth {
            draw_decision(&mut p, t, columns, TRUE_WAY);
        }
        panels.push(p);
    }
    for (_, mask, d) in &s.masks {
        let mut p = overlay(&s.front, mask);
        if let Some(t) = s.truth {
            draw_decision(&mut p, t, columns, TRUE_WAY);
        }
        draw_decision(&mut p, *d, columns, CHOSEN);
        panels.push(p);
    }
    let gap = 4;
    let mut strip = image::RgbImage::from_pixel(
        panels.len() as u32 * (w + gap) - gap,
        h,
        image::Rgb([255, 255, 255]),
    );
    for (k, p) in panels.iter().enumerate() {
        image::imageops::replace(&mut strip, p, (k as u32 * (w + gap)) as i64, 0);
    }
    strip
}

/// Writes the whole report into `out`.
pub fn write_report(ev: &Evaluation, out: &Path, columns: u32) -> Result<()> {
    for d in ["plots", "overlays"] {
        make_dir(&out.join(d))?;
    }
    let metrics = serde_json::to_string_pretty(&metrics_json(ev, true)).expect("json");
    write(&out.join("metrics.json"), &metrics)?;
    write(&out.join("frames.csv"), &frames_csv(ev, columns))?;

    let series: Vec<(String, Vec<f64>)> = ev
        .methods
        .iter()
        .map(|m| {
            (
                m.method.to_string(),
                ev.records
                    .iter()
                    .filter(|r| r.method == m.method)
                    .filter_map(|r| r.error())
                    .collect(),
            )
        })
        .collect();
    let labelled = series.iter().any(|s| !s.1.is_empty());
    if labelled {
        let chart = line_chart("Normalised error per frame", "frame", "error", &series);
        write_svg_and_png(
            &chart,
            &out.join("plots/error.svg"),
            &out.join("plots/error.png"),
        )?;
        let rows: Vec<(String, Vec<f64>)> = ev
            .methods
            .iter()
            .map(|m| (m.method.to_string(), m.navigation().to_vec()))
            .collect();
        let bars = stacked_bars(
            "Navigation decisions against the label's",
            &["ideal", "neutral", "wrong"],
            &rows,
        );
        write_svg_and_png(
            &bars,
            &out.join("plots/navigation.svg"),
            &out.join("plots/navigation.png"),
        )?;
    }
    let mut pictures = Vec::new();
    for (k, s) in ev.samples.iter().enumerate() {
        // Numbered: sequence `a-b`, frame `c` and sequence `a`, frame `b-c`
        // must not share a file.
        let name = format!("{k:02}-{}-{}.png", s.sequence, s.frame);
        save_rgb(
            &out.join("overlays").join(&name),
            &overlay_strip(s, columns),
        )?;
        pictures.push((name, s));
    }
    write(
        &out.join("index.html"),
        &index_html(ev, labelled, &pictures, columns),
    )
}

fn cell(v: &serde_json::Value) -> String {
    v.as_f64().map_or("–".into(), |f| format!("{f:.3}"))
}

fn index_html(
    ev: &Evaluation,
    labelled: bool,
    pictures: &[(String, &super::Sample)],
    columns: u32,
) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>groundseg evaluation</title><style>body{{font-family:sans-serif;margin:2em;max-width:1400px}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:4px 8px;text-align:right}}th{{background:#f0f0f0}}td:first-child{{text-align:left}}img{{max-width:100%}}</style></head><body>"
    );
    let _ = write!(h, "<h1>groundseg evaluation</h1><p>Dataset <code>{}</code>: {} frames, {} labelled pixels. Backend: {}.</p>", escape(&ev.dataset), ev.frames, ev.labelled_pixels, escape(&ev.backend));
    if ev.labelled_frames == 0 {
        h.push_str("<p><b>This dataset has no labels: accuracy needs labels.</b> Timing and decisions only.</p>");
    }
    if !ev.warnings.is_empty() {
        h.push_str("<h2>Warnings</h2><ul>");
        for w in &ev.warnings {
            let _ = write!(h, "<li><b>{}</b></li>", escape(w));
        }
        h.push_str("</ul>");
    }
    h.push_str("<h2>Pixels and navigation</h2><table><tr><th>method</th><th>pixel accuracy</th><th>balanced accuracy</th><th>floor IoU</th><th>floor TP</th><th>floor FP</th><th>obstacle TP</th><th>obstacle FP</th><th>error mean</th><th>error var</th><th>ideal</th><th>neutral</th><th>wrong</th><th>free way: ideal</th><th>free way: wrong</th><th>stop truth: ahead</th><th>stop truth: stop</th><th>ms/frame</th></tr>");
    for m in &ev.methods {
        let j = m.to_json(true);
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} of {}</td><td>{} of {}</td><td>{:.1}</td></tr>",
            m.method,
            cell(&j["pixel_accuracy"]),
            cell(&j["balanced_accuracy"]),
            cell(&j["floor_iou"]),
            cell(&j["floor"]["tp_rate"]),
            cell(&j["floor"]["fp_rate"]),
            cell(&j["obstacle"]["tp_rate"]),
            cell(&j["obstacle"]["fp_rate"]),
            cell(&j["error_mean"]),
            cell(&j["error_variance"]),
            cell(&j["navigation"]["ideal"]),
            cell(&j["navigation"]["neutral"]),
            cell(&j["navigation"]["wrong"]),
            cell(&j["free_way"]["ideal"]),
            cell(&j["free_way"]["wrong"]),
            m.stop_truth.ahead,
            m.stop_truth.frames,
            m.stop_truth.stop,
            m.stop_truth.frames,
            m.ms_per_frame()
        );
    }
    h.push_str("</table><p>Balanced accuracy (the mean of the floor and obstacle true-positive rates) and floor IoU are the headline figures: pixel accuracy rewards calling everything obstacle when the floor is a small part of the image.</p>");
    if labelled {
        h.push_str("<h2>Per-frame error</h2><img src=\"plots/error.svg\" alt=\"normalised error per frame\"><h2>Navigation</h2><img src=\"plots/navigation.svg\" alt=\"navigation outcomes\">");
    }
    let _ = write!(
        h,
        "<h2>Examples</h2><p>Left to right: the input, the label when there is one, then each method named above the picture. Floor green, obstacle red; yellow arrow the chosen way, cyan the label's ({} columns; a bar is stop).</p>",
        columns
    );
    for (file, s) in pictures {
        let names: Vec<String> = s.masks.iter().map(|(m, _, _)| m.to_string()).collect();
        let what = escape(&format!("{}/{}", s.sequence, s.frame));
        let _ = write!(
            h,
            "<p>{what}: input{}, {}</p><img src=\"{}\" alt=\"{what}\">",
            if s.label.is_some() { ", label" } else { "" },
            escape(&names.join(", ")),
            escape(&url_path(&["overlays", file])),
        );
    }
    if !ev.skipped.is_empty() {
        h.push_str("<h2>Skipped frames</h2><ul>");
        for s in &ev.skipped {
            let _ = write!(h, "<li>{}: {}</li>", escape(&s.what), escape(&s.reason));
        }
        h.push_str("</ul>");
    }
    h.push_str("</body></html>\n");
    h
}

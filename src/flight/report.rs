//! Writing a flight: its report folder staged (`stage_report`),
//! trajectory.svg/png (top-down over the room's map), summary.json,
//! commands.csv, overlay frames and index.html.

use super::log::FlightLog;
use crate::error::{Error, Result};
use crate::eval::svg::write_svg_and_png;
use crate::html::escape as esc;
use crate::scene::room::{ObstacleKind, Room};
use std::fmt::Write as _;
use std::path::Path;

pub use crate::files::make_dir;
use crate::files::write_text as write;
use crate::files::{OutputDir, OutputKind};
use crate::frame::save_rgb;

/// Stages a flight report folder (`--out`, `files::OutputDir`), checked
/// before the flight against the run's `inputs` and, with a recording
/// (`--record`), that the recording may be written and lies outside the
/// folder (which is replaced whole).
pub fn stage_report(
    out: &Path,
    force: bool,
    inputs: &[&Path],
    record: Option<&Path>,
) -> Result<OutputDir> {
    if let Some(rec) = record {
        crate::station::record::check_output(rec, inputs)?;
        if crate::files::resolve(rec).starts_with(crate::files::resolve(out)) {
            let why = format!(
                "{} is inside the report folder, which is replaced",
                rec.display()
            );
            return Err(Error::param("record", why));
        }
    }
    OutputDir::stage("out", out, OutputKind::Flight, force, inputs)
}

/// Writes the overlay frames a flight kept (seconds, picture) as
/// `out/frames/<seconds, 0000.00>.png`; their names, in order.
pub fn write_frames(out: &Path, frames: &[(f64, image::RgbImage)]) -> Result<Vec<String>> {
    make_dir(&out.join("frames"))?;
    let mut names = Vec::new();
    for (t, img) in frames {
        let name = format!("{:07.2}.png", t);
        save_rgb(&out.join("frames").join(&name), img)?;
        names.push(name);
    }
    Ok(names)
}

fn hex(c: [f64; 3]) -> String {
    let b = |v: f64| (v.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}", b(c[0]), b(c[1]), b(c[2]))
}

/// The room's map seen from above with the flight's trajectory, the start
/// and every collision.
pub fn trajectory_svg(log: &FlightLog, title: &str) -> String {
    let room: &Room = &log.room;
    let [w, d, _] = room.size;
    let scale = (560.0 / d).min(420.0 / w);
    let (left, top) = (40.0, 50.0);
    let (pw, ph) = (w * scale, d * scale);
    // North (y = depth) at the top.
    let px = |x: f64| left + x * scale;
    let py = |y: f64| top + (d - y) * scale;
    let mut s = format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" font-family="DejaVu Sans, Arial, sans-serif" font-size="12"><rect width="100%" height="100%" fill="#ffffff"/><text x="{}" y="24" font-size="15" text-anchor="middle">{}</text>"##,
        pw + left + 200.0,
        ph + top + 40.0,
        left + pw / 2.0,
        esc(title)
    );
    let _ = write!(
        s,
        r##"<rect x="{left}" y="{top}" width="{pw:.1}" height="{ph:.1}" fill="{}" stroke="#333" stroke-width="3"/>"##,
        hex(room.floor.colour)
    );
    for door in &room.walls.doors {
        let half = door.width / 2.0;
        let (a, b) = match door.wall.as_str() {
            "north" => ((door.at - half, d), (door.at + half, d)),
            "south" => ((door.at - half, 0.0), (door.at + half, 0.0)),
            "east" => ((w, door.at - half), (w, door.at + half)),
            _ => ((0.0, door.at - half), (0.0, door.at + half)),
        };
        let _ = write!(
            s,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="6"/>"##,
            px(a.0),
            py(a.1),
            px(b.0),
            py(b.1),
            hex(door.colour)
        );
    }
    for (i, o) in room.obstacles.iter().enumerate() {
        let fill = hex(o.colour);
        match o.kind {
            ObstacleKind::Cylinder | ObstacleKind::Plant => {
                let _ = write!(
                    s,
                    r##"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="{fill}" stroke="#000"/>"##,
                    px(o.at[0]),
                    py(o.at[1]),
                    o.size[0] / 2.0 * scale
                );
            }
            _ => {
                let _ = write!(
                    s,
                    r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{fill}" stroke="#000" fill-opacity="{}"/>"##,
                    px(o.at[0] - o.size[0] / 2.0),
                    py(o.at[1] + o.size[1] / 2.0),
                    o.size[0] * scale,
                    o.size[1] * scale,
                    if o.kind == ObstacleKind::Table {
                        0.5
                    } else {
                        1.0
                    }
                );
            }
        }
        let _ = write!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="10" text-anchor="middle" fill="#000" stroke="#fff" stroke-width="2" paint-order="stroke">{} {i}</text>"##,
            px(o.at[0]),
            py(o.at[1]) + 3.0,
            format!("{:?}", o.kind).to_lowercase()
        );
    }
    let points: Vec<String> = log
        .samples
        .iter()
        .step_by(2)
        .map(|p| format!("{:.1},{:.1}", px(p.position[0]), py(p.position[1])))
        .collect();
    let _ = write!(
        s,
        r##"<polyline fill="none" stroke="#1f77b4" stroke-width="2" points="{}"/>"##,
        points.join(" ")
    );
    let _ = write!(
        s,
        r##"<circle cx="{:.1}" cy="{:.1}" r="6" fill="#2ca02c" stroke="#000"/>"##,
        px(log.start.x),
        py(log.start.y)
    );
    if let Some(end) = log.samples.last() {
        let _ = write!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="10" height="10" fill="#000"/>"##,
            px(end.position[0]) - 5.0,
            py(end.position[1]) - 5.0
        );
    }
    for c in &log.collisions {
        let (x, y) = (px(c.at[0]), py(c.at[1]));
        let _ = write!(
            s,
            r##"<path d="M{:.1},{:.1} l10,10 m0,-10 l-10,10" stroke="#d62728" stroke-width="3"/>"##,
            x - 5.0,
            y - 5.0
        );
    }
    let lx = left + pw + 20.0;
    let legend = [
        ("#2ca02c", "start"),
        ("#000000", "end"),
        ("#1f77b4", "trajectory"),
        ("#d62728", "collision"),
    ];
    for (k, (colour, name)) in legend.iter().enumerate() {
        let y = top + 10.0 + 20.0 * k as f64;
        let _ = write!(
            s,
            r##"<rect x="{lx}" y="{}" width="12" height="12" fill="{colour}"/><text x="{}" y="{}">{name}</text>"##,
            y - 10.0,
            lx + 18.0,
            y
        );
    }
    let sm = &log.summary;
    let lines = [
        format!("{:.1} s in the air", sm.flight_time),
        format!("{:.1} m flown", sm.distance),
        format!("{} collisions", sm.collisions),
        format!("{} refreshes", sm.refreshes),
        format!("north up; {w:.1} x {d:.1} m"),
    ];
    for (k, t) in lines.iter().enumerate() {
        let _ = write!(
            s,
            r##"<text x="{lx}" y="{}">{}</text>"##,
            top + 110.0 + 18.0 * k as f64,
            esc(t)
        );
    }
    s.push_str("</svg>");
    s
}

/// commands.csv: one row a tick.
pub fn commands_csv(log: &FlightLog, columns: u32) -> String {
    let mut s = String::from("time_s,phase,decision,roll,pitch,gaz,yaw,frame_age_ms,reason\n");
    for c in &log.commands {
        let d = c.decision.map_or(String::new(), |d| d.name(columns));
        let (r, p, g, y) = c
            .stick
            .map_or((0.0, 0.0, 0.0, 0.0), |s| (s.roll, s.pitch, s.gaz, s.yaw));
        let _ = writeln!(
            s,
            "{:.3},{},{d},{r:.3},{p:.3},{g:.3},{y:.3},{},{}",
            c.time,
            c.phase,
            c.frame_age
                .map_or(String::new(), |a| format!("{:.1}", a * 1e3)),
            c.reason.unwrap_or("")
        );
    }
    s
}

/// The title of `demo`'s report.
pub const DEMO_TITLE: &str = "groundseg demo: a closed-loop flight";

/// Writes a live flight's report into `out`: the overlay frames it kept
/// (`write_frames`), then `write_flight`'s files under `DEMO_TITLE`.
pub fn write_demo(
    log: &FlightLog,
    out: &Path,
    columns: u32,
    frames: &[(f64, image::RgbImage)],
) -> Result<()> {
    let names = write_frames(out, frames)?;
    write_flight(log, out, DEMO_TITLE, columns, &names)
}

/// Writes trajectory.svg/png, summary.json, commands.csv into `out`; `frames`
/// are the overlay PNGs already written under out/frames (names), shown in index.html.
pub fn write_flight(
    log: &FlightLog,
    out: &Path,
    title: &str,
    columns: u32,
    frames: &[String],
) -> Result<()> {
    make_dir(out)?;
    write_svg_and_png(
        &trajectory_svg(log, title),
        &out.join("trajectory.svg"),
        &out.join("trajectory.png"),
    )?;
    let json = serde_json::json!({
        "summary": log.summary,
        "collisions": log.collisions,
    });
    write(
        &out.join("summary.json"),
        &serde_json::to_string_pretty(&json).map_err(|e| Error::param("summary", e.to_string()))?,
    )?;
    write(&out.join("commands.csv"), &commands_csv(log, columns))?;
    write(&out.join("index.html"), &index_html(log, title, frames))
}

fn index_html(log: &FlightLog, title: &str, frames: &[String]) -> String {
    let sm = &log.summary;
    let ms = |v: Option<f64>| v.map_or("–".into(), |v| format!("{:.0} ms", v * 1e3));
    let mut h = format!(
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>{t}</title><style>body{{font-family:sans-serif;margin:2em;max-width:1300px}}td,th{{border:1px solid #ccc;padding:3px 8px;text-align:left}}table{{border-collapse:collapse}}img{{max-width:100%}}.frames img{{width:320px;margin:2px}}</style></head><body><h1>{t}</h1>",
        t = esc(title)
    );
    let rows = [
        ("seconds in the air", format!("{:.1}", sm.flight_time)),
        ("distance flown", format!("{:.2} m", sm.distance)),
        ("mean speed", format!("{:.2} m/s", sm.mean_speed)),
        ("collisions", sm.collisions.to_string()),
        (
            "first collision",
            sm.first_collision
                .map_or("none".into(), |t| format!("{t:.1} s")),
        ),
        ("bottom refreshes", sm.refreshes.to_string()),
        (
            "front frames segmented / dropped",
            format!("{} / {}", sm.processed, sm.dropped),
        ),
        ("segmented frames per second", format!("{:.1}", sm.fps)),
        (
            "frame-to-command latency p50 / p99",
            format!("{} / {}", ms(sm.latency_p50), ms(sm.latency_p99)),
        ),
        (
            "forward commands from stale frames",
            sm.stale_forward.to_string(),
        ),
    ];
    h.push_str("<table>");
    for (k, v) in rows {
        let _ = write!(h, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(&v));
    }
    h.push_str("</table><h2>Trajectory</h2><p><img src=\"trajectory.svg\" alt=\"trajectory\"></p>");
    if !log.collisions.is_empty() {
        h.push_str("<h2>Collisions</h2><table><tr><th>time</th><th>what</th><th>where</th><th>speed</th></tr>");
        for c in &log.collisions {
            let _ = write!(
                h,
                "<tr><td>{:.1} s</td><td>{}</td><td>({:.2}, {:.2}) m</td><td>{:.2} m/s</td></tr>",
                c.time,
                esc(&c.what),
                c.at[0],
                c.at[1],
                c.speed
            );
        }
        h.push_str("</table>");
    }
    if !frames.is_empty() {
        h.push_str("<h2>Front frames with the floor found (green) and the way chosen</h2><div class=\"frames\">");
        for f in frames {
            let _ = write!(
                h,
                "<a href=\"frames/{0}\"><img src=\"frames/{0}\" alt=\"{0}\"></a>",
                esc(f)
            );
        }
        h.push_str("</div>");
    }
    h.push_str(
        "<p>commands.csv holds every 30 ms tick; summary.json the figures above.</p></body></html>",
    );
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("groundseg-report-{}-{name}", std::process::id()))
    }

    #[test]
    fn frames_are_named_by_their_seconds() {
        let out = temp("frames");
        let img = image::RgbImage::new(4, 2);
        let names = write_frames(&out, &[(1.0, img.clone()), (12.5, img)]).unwrap();
        assert_eq!(names, ["0001.00.png", "0012.50.png"]);
        assert!(out.join("frames/0012.50.png").is_file());
        std::fs::remove_dir_all(&out).unwrap();
    }

    #[test]
    fn a_recording_inside_the_report_folder_is_refused() {
        let out = temp("staged");
        let inside = out.join("flight.rec");
        let e = stage_report(&out, false, &[], Some(&inside)).expect_err("refused");
        assert!(e.to_string().contains("inside the report folder"), "{e}");
        let beside = temp("beside.rec");
        let staged = stage_report(&out, false, &[], Some(&beside)).unwrap();
        let done = staged.commit().unwrap();
        assert!(done.is_dir());
        std::fs::remove_dir_all(&out).unwrap();
    }
}

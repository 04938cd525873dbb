//! A flight as MCAP (mcap.dev, format version 0) with Foxglove's JSON
//! schemas, so Foxglove Studio opens it: `/camera` (the overlay frame,
//! `foxglove.CompressedImage`), `/scan` (`foxglove.LaserScan`), `/map`
//! (the map picture, `foxglove.CompressedImage`, once a second) and
//! `/pose` (the dead-reckoned pose, `foxglove.PoseInFrame`). Unchunked
//! and without a summary section (the format allows both: readers scan
//! the data section). Written beside the target and renamed onto it at
//! the end, like the flight recording (docs/PROTOCOL.md, "MCAP").

use crate::error::{Error, Result};
use crate::station::net::Observer;
use crate::station::vision::Seen;
use crate::station::{Pilot, TickRecord};
use serde_json::json;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The file's first and last eight bytes.
pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

const OP_HEADER: u8 = 0x01;
const OP_FOOTER: u8 = 0x02;
const OP_SCHEMA: u8 = 0x03;
const OP_CHANNEL: u8 = 0x04;
const OP_MESSAGE: u8 = 0x05;
const OP_DATA_END: u8 = 0x0F;

/// The channels: (id, topic, schema name).
pub const CHANNELS: [(u16, &str, &str); 4] = [
    (1, "/camera", "foxglove.CompressedImage"),
    (2, "/scan", "foxglove.LaserScan"),
    (3, "/map", "foxglove.CompressedImage"),
    (4, "/pose", "foxglove.PoseInFrame"),
];

/// Standard base64 with padding (RFC 4648), as JSON carries bytes.
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn string(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as u32).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

fn record(out: &mut impl Write, op: u8, body: &[u8]) -> std::io::Result<()> {
    out.write_all(&[op])?;
    out.write_all(&(body.len() as u64).to_le_bytes())?;
    out.write_all(body)
}

/// A timestamp of station seconds, as Foxglove's `{sec, nsec}`.
fn stamp(t: f64) -> serde_json::Value {
    let ns = (t.max(0.0) * 1e9).round() as u64;
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

fn png(img: &image::RgbImage) -> Vec<u8> {
    let mut bytes = Vec::new();
    let _ = img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    );
    bytes
}

/// Checks, before a flight, that an MCAP file (`--mcap`) may be written at
/// `path`: not one of the run's `inputs`, and absent or an earlier MCAP file.
pub fn check_output(path: &Path, inputs: &[&Path]) -> Result<()> {
    crate::files::check_not_input("mcap", path, inputs)?;
    if !path.exists() {
        return Ok(());
    }
    if crate::files::begins_with(path, MAGIC) {
        Ok(())
    } else {
        Err(Error::param(
            "mcap",
            format!(
                "{} exists and is not an MCAP file: choose another name",
                path.display()
            ),
        ))
    }
}

/// Writes an MCAP file as the flight goes (an `Observer`).
pub struct McapRecorder {
    path: PathBuf,
    partial: PathBuf,
    out: BufWriter<std::fs::File>,
    error: Option<std::io::Error>,
    sequence: u32,
    last_map: f64,
    last_scan: Option<f64>,
    frame: Option<image::RgbImage>,
}

impl McapRecorder {
    /// Starts an MCAP file at `path` (written beside it until `finish`).
    pub fn create(path: &Path) -> Result<McapRecorder> {
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        crate::files::make_parent(path)?;
        let partial = crate::files::sibling(path, "partial");
        let file = std::fs::File::create(&partial).map_err(io)?;
        let mut r = McapRecorder {
            path: path.to_path_buf(),
            partial,
            out: BufWriter::new(file),
            error: None,
            sequence: 0,
            last_map: f64::NEG_INFINITY,
            last_scan: None,
            frame: None,
        };
        r.write_head().map_err(io)?;
        Ok(r)
    }

    fn write_head(&mut self) -> std::io::Result<()> {
        self.out.write_all(MAGIC)?;
        let mut h = Vec::new();
        string(&mut h, "");
        string(&mut h, concat!("groundseg ", env!("CARGO_PKG_VERSION")));
        record(&mut self.out, OP_HEADER, &h)?;
        for (id, topic, schema) in CHANNELS {
            let mut s = Vec::new();
            s.extend_from_slice(&id.to_le_bytes());
            string(&mut s, schema);
            string(&mut s, "jsonschema");
            let data = json!({ "title": schema, "type": "object" }).to_string();
            s.extend_from_slice(&(data.len() as u32).to_le_bytes());
            s.extend_from_slice(data.as_bytes());
            record(&mut self.out, OP_SCHEMA, &s)?;
            let mut c = Vec::new();
            c.extend_from_slice(&id.to_le_bytes());
            c.extend_from_slice(&id.to_le_bytes()); // schema id = channel id
            string(&mut c, topic);
            string(&mut c, "json");
            c.extend_from_slice(&0u32.to_le_bytes()); // no metadata
            record(&mut self.out, OP_CHANNEL, &c)?;
        }
        Ok(())
    }

    fn message(&mut self, channel: u16, time: f64, value: serde_json::Value) {
        if self.error.is_some() {
            return;
        }
        let ns = (time.max(0.0) * 1e9).round() as u64;
        let mut m = Vec::new();
        m.extend_from_slice(&channel.to_le_bytes());
        m.extend_from_slice(&self.sequence.to_le_bytes());
        m.extend_from_slice(&ns.to_le_bytes());
        m.extend_from_slice(&ns.to_le_bytes());
        m.extend_from_slice(value.to_string().as_bytes());
        self.sequence = self.sequence.wrapping_add(1);
        if let Err(e) = record(&mut self.out, OP_MESSAGE, &m) {
            self.error = Some(e);
        }
    }

    fn image(&mut self, channel: u16, time: f64, frame_id: &str, img: &image::RgbImage) {
        let data = base64(&png(img));
        let v = json!({ "timestamp": stamp(time), "frame_id": frame_id, "data": data, "format": "png" });
        self.message(channel, time, v);
    }

    /// Ends the file (data end, footer, magic) and renames it onto its
    /// path; the first write error, naming the file.
    pub fn finish(mut self) -> Result<()> {
        let ended = self.error.take().map_or(Ok(()), Err).and_then(|()| {
            record(&mut self.out, OP_DATA_END, &0u32.to_le_bytes())?;
            let mut f = Vec::new();
            f.extend_from_slice(&0u64.to_le_bytes()); // no summary section
            f.extend_from_slice(&0u64.to_le_bytes());
            f.extend_from_slice(&0u32.to_le_bytes());
            record(&mut self.out, OP_FOOTER, &f)?;
            self.out.write_all(MAGIC)?;
            self.out.flush()
        });
        ended
            .and_then(|()| std::fs::rename(&self.partial, &self.path))
            .map_err(|source| {
                let _ = std::fs::remove_file(&self.partial);
                Error::Io {
                    path: self.path,
                    source,
                }
            })
    }
}

impl Observer for McapRecorder {
    fn command(&mut self, c: &TickRecord, pilot: &Pilot) {
        if let Some(img) = self.frame.take() {
            self.image(1, c.time, "front", &img);
        }
        let Some(a) = pilot.avoidance() else {
            return;
        };
        let Some(pose) = a.pose() else {
            return;
        };
        // Foxglove's frames: x east, y north, yaw counter-clockwise from x.
        let yaw = (90.0 - pose.heading_deg).to_radians();
        let orientation =
            json!({ "x": 0.0, "y": 0.0, "z": (yaw / 2.0).sin(), "w": (yaw / 2.0).cos() });
        let position = json!({ "x": pose.position[0], "y": pose.position[1], "z": pose.altitude });
        let body = json!({ "position": position, "orientation": orientation });
        self.message(
            4,
            c.time,
            json!({ "timestamp": stamp(c.time), "frame_id": "odom", "pose": body }),
        );
        if let Some((scan, captured)) = a.scan_at() {
            if self.last_scan != Some(captured) && !scan.rays.is_empty() {
                self.last_scan = Some(captured);
                // Evenly spaced angles, counter-clockwise (left positive):
                // each takes the nearest ray's range.
                let n = scan.rays.len();
                let (start, end) = (-scan.rays[n - 1].bearing, -scan.rays[0].bearing);
                let ranges: Vec<f64> = (0..n)
                    .map(|k| {
                        let angle = start + (end - start) * k as f64 / (n - 1).max(1) as f64;
                        scan.rays
                            .iter()
                            .min_by(|a, b| {
                                (-a.bearing - angle)
                                    .abs()
                                    .total_cmp(&(-b.bearing - angle).abs())
                            })
                            .map_or(0.0, |r| r.range)
                    })
                    .collect();
                let origin = json!({
                    "position": { "x": 0.0, "y": 0.0, "z": 0.0 },
                    "orientation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 }
                });
                let v = json!({
                    "timestamp": stamp(captured), "frame_id": "body", "pose": origin,
                    "start_angle": start, "end_angle": end, "ranges": ranges, "intensities": []
                });
                self.message(2, c.time, v);
            }
        }
        if c.time - self.last_map >= 1.0 {
            self.last_map = c.time;
            if let Some(map) = a.picture(240) {
                self.image(3, c.time, "body", &map);
            }
        }
    }

    fn seen(&mut self, seen: &Seen) {
        let mut img = crate::frame::overlay(&seen.frame, &seen.mask);
        if img.width() > 640 {
            img = image::imageops::thumbnail(&img, 640, 640 * img.height() / img.width());
        }
        self.frame = Some(img);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_follows_rfc_4648() {
        for (raw, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(raw.as_bytes()), coded);
        }
        assert_eq!(base64(&[0xff, 0xfe, 0x00]), "//4A");
    }
}

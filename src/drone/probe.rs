//! What a recording holds, in words: a PaVE video stream (every frame's
//! fields, then what the decoder made of it) or navdata packets (header,
//! state bits, options and the decoded demo fields). `groundseg probe`
//! prints it and can write the decoded pictures.

use super::navdata::{self, Navdata};
use super::pave::{self, MIN_HEADER};
use super::video::{Picture, VideoDecoder};
use std::fmt::Write;

/// What a probe found.
pub struct Probe {
    /// The report, one item a line.
    pub text: String,
    /// The decoded pictures (video only).
    pub pictures: Vec<Picture>,
    /// Whether anything in the file was refused or failed.
    pub problems: usize,
}

/// Describes a recording's bytes.
pub fn probe(bytes: &[u8]) -> Probe {
    if bytes.len() >= 4
        && u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) == navdata::MAGIC
    {
        probe_navdata(bytes)
    } else {
        probe_video(bytes)
    }
}

fn probe_video(bytes: &[u8]) -> Probe {
    let mut text = String::new();
    let (frames, errors, stats) = pave::parse_all(bytes);
    let long = frames
        .iter()
        .filter(|f| f.header.header_size as usize > MIN_HEADER)
        .count();
    let _ = writeln!(
        text,
        "PaVE video: {} frames ({} with headers over 64 bytes), {} bytes skipped, {} headers refused",
        frames.len(),
        long,
        stats.skipped,
        errors.len()
    );
    for e in &errors {
        let _ = writeln!(text, "  refused: {e}");
    }
    let mut problems = errors.len();
    let mut pictures = Vec::new();
    let mut decoder = VideoDecoder::new().ok();
    for f in &frames {
        let h = &f.header;
        let _ = writeln!(
            text,
            "  frame {:>10}  {:<8} {:>7} B  display {}x{} coded {}x{}  t {} ms  header {} B at byte {}",
            h.frame_number,
            format!("{:?}", h.frame_type),
            h.payload_size,
            h.display_width,
            h.display_height,
            h.encoded_width,
            h.encoded_height,
            h.timestamp,
            h.header_size,
            f.offset
        );
        if let Some(d) = decoder.as_mut() {
            match d.push(f) {
                Ok(Some(p)) => pictures.push(p),
                Ok(None) => {}
                Err(e) => {
                    problems += 1;
                    let _ = writeln!(text, "    {e}");
                }
            }
        }
    }
    if let Some(d) = decoder {
        let s = d.stats();
        let size = pictures
            .first()
            .map(|p| format!(" of {}x{}", p.yuv.width, p.yuv.height))
            .unwrap_or_default();
        let _ = writeln!(
            text,
            "decoded {} pictures{size}; {} frames dropped waiting for an IDR, {} gaps in the frame numbers, {} frames failed",
            s.pictures, s.dropped, s.gaps, s.errors
        );
    }
    Probe {
        text,
        pictures,
        problems,
    }
}

fn describe_packet(text: &mut String, n: &Navdata) {
    let _ = writeln!(
        text,
        "  sequence {}  state {:#010x} [{}]  vision flag {}  {} options",
        n.sequence,
        n.state.0,
        n.state.names().join(", "),
        n.vision_flag,
        n.options.len()
    );
    let tags: Vec<String> = n
        .options
        .iter()
        .map(|o| format!("{}:{}B", o.tag, o.data.len()))
        .collect();
    let _ = writeln!(text, "  options (tag:bytes) {}", tags.join(" "));
    match n.demo() {
        Some(Ok(d)) => {
            let _ = writeln!(
                text,
                "  demo: control state {} (fly state {}), battery {} %, pitch {:.3}° roll {:.3}° yaw {:.3}°, altitude {} mm, velocity {:.1} {:.1} {:.1} mm/s",
                d.control_state(),
                d.fly_state(),
                d.battery,
                d.theta / 1000.0,
                d.phi / 1000.0,
                d.psi / 1000.0,
                d.altitude,
                d.velocity[0],
                d.velocity[1],
                d.velocity[2]
            );
        }
        Some(Err(e)) => {
            let _ = writeln!(text, "  demo: {e}");
        }
        None => {}
    }
    if let Some(Ok(t)) = n.time() {
        let _ = writeln!(text, "  time: {}.{:06} s", t.seconds(), t.micros());
    }
    if let Some(Ok(r)) = n.raw_measures() {
        let _ = writeln!(
            text,
            "  raw measures: battery {} mV, accelerometers {:?}, gyroscopes {:?}",
            r.battery_mv, r.accelerometers, r.gyroscopes
        );
    }
    if let Some(Ok(p)) = n.phys_measures() {
        let _ = writeln!(
            text,
            "  phys measures: accelerations {:?} mg, rates {:?} °/s",
            p.accelerometers, p.gyroscopes
        );
    }
    if let Some(Ok(v)) = n.vision_detect() {
        let _ = writeln!(text, "  vision detect: {} tags", v.detected);
    }
}

fn probe_navdata(bytes: &[u8]) -> Probe {
    let mut text = String::new();
    let (packets, error) = navdata::parse_concatenated(bytes);
    let _ = writeln!(text, "navdata: {} packet(s)", packets.len());
    for n in &packets {
        describe_packet(&mut text, n);
    }
    if let Some((at, e)) = &error {
        let _ = writeln!(text, "  at byte {at}: {e}");
    }
    Probe {
        text,
        pictures: Vec::new(),
        problems: usize::from(error.is_some()),
    }
}

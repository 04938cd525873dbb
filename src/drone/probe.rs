//! What a recording holds, in words: a PaVE video stream (every frame's
//! fields, then what the decoder made of it) or navdata packets (every
//! packet's checksum verdict, header, state bits, options and the decoded
//! demo fields). `groundseg probe` prints it and can write the decoded
//! pictures; `recording_kind` tells which of the two a file is.

use super::navdata::{self, Navdata, ScannedPacket};
use super::pave::{PaveParser, MIN_HEADER};
use super::video::{Picture, VideoDecoder};
use std::fmt::Write;
use std::io::Read;

/// Which kind of recording a file is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecordingKind {
    /// A PaVE video stream: at least one whole PaVE frame.
    Video,
    /// Navdata packets: the file starts with the navdata magic number.
    Navdata,
    /// Neither.
    Unknown,
}

/// What a probe found.
pub struct Probe {
    /// Which kind of recording it is.
    pub kind: RecordingKind,
    /// The report, one item a line.
    pub text: String,
    /// Pictures decoded (video only); each was handed on and dropped.
    pub pictures: u64,
    /// How many things in the file were refused or failed: refused PaVE
    /// headers and frames that fail to decode, or navdata packets with a
    /// wrong checksum and stretches that are no packet.
    pub problems: usize,
}

/// Whether bytes start with the navdata magic number.
fn starts_with_navdata(bytes: &[u8]) -> bool {
    bytes.len() >= 4
        && u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) == navdata::MAGIC
}

/// Which kind of recording bytes are: navdata when they start with its
/// magic number, else video when they hold a whole PaVE frame, else
/// unknown. Reads the PaVE stream only to its first frame, holding at most
/// one frame at a time.
pub fn recording_kind(bytes: &[u8]) -> RecordingKind {
    if starts_with_navdata(bytes) {
        return RecordingKind::Navdata;
    }
    let mut parser = PaveParser::new();
    for chunk in bytes.chunks(1 << 16) {
        parser.feed(chunk);
        loop {
            match parser.next() {
                Ok(Some(_)) => return RecordingKind::Video,
                Ok(None) => break,
                Err(_) => {}
            }
        }
    }
    RecordingKind::Unknown
}

/// Describes a recording's bytes (held in memory; `probe_stream` reads a file).
pub fn probe(bytes: &[u8]) -> Probe {
    let mut text = Vec::new();
    let found = probe_stream(bytes, &mut text, |_| Ok(())).expect("a slice reads and a Vec writes");
    Probe {
        kind: found.kind,
        text: String::from_utf8_lossy(&text).into_owned(),
        pictures: found.pictures,
        problems: found.problems,
    }
}

/// What `probe_stream` found (its report went to the writer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Found {
    /// Which kind of recording it is.
    pub kind: RecordingKind,
    /// Pictures decoded.
    pub pictures: u64,
    /// Things refused or failed (as in [`Probe::problems`]).
    pub problems: usize,
}

/// Bytes a streaming probe reads at a time.
const CHUNK: usize = 1 << 16;

/// Describes a recording read from `input`, writing the report to `out`
/// line by line and handing each decoded picture to `on_picture`, which
/// may keep or write it; memory does not grow with the recording's
/// length (a video stream holds one PaVE frame and the decoder's
/// pictures; a navdata capture is read whole, as its packets are scanned
/// across stretches of garbage).
pub fn probe_stream(
    mut input: impl Read,
    out: &mut impl std::io::Write,
    on_picture: impl FnMut(&Picture) -> std::io::Result<()>,
) -> std::io::Result<Found> {
    let mut head = Vec::with_capacity(CHUNK);
    (&mut input).take(CHUNK as u64).read_to_end(&mut head)?;
    if starts_with_navdata(&head) {
        input.read_to_end(&mut head)?;
        let (text, problems) = probe_navdata(&head);
        out.write_all(text.as_bytes())?;
        return Ok(Found {
            kind: RecordingKind::Navdata,
            pictures: 0,
            problems,
        });
    }
    probe_video(head, input, out, on_picture)
}

fn probe_video(
    head: Vec<u8>,
    mut input: impl Read,
    out: &mut impl std::io::Write,
    mut on_picture: impl FnMut(&Picture) -> std::io::Result<()>,
) -> std::io::Result<Found> {
    let mut parser = PaveParser::new();
    let mut decoder = VideoDecoder::new().ok();
    let (mut frames, mut long, mut refused, mut problems, mut pictures) = (0u64, 0u64, 0, 0, 0u64);
    let mut size = None;
    let mut chunk = head;
    loop {
        if chunk.is_empty() {
            break;
        }
        parser.feed(&chunk);
        loop {
            let f = match parser.next() {
                Ok(Some(f)) => f,
                Ok(None) => break,
                Err(e) => {
                    refused += 1;
                    problems += 1;
                    writeln!(out, "  refused: {e}")?;
                    continue;
                }
            };
            frames += 1;
            let h = &f.header;
            long += (h.header_size as usize > MIN_HEADER) as u64;
            writeln!(
                out,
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
            )?;
            if let Some(d) = decoder.as_mut() {
                let damaged_before = d.stats().errors;
                let pushed = d.push(&f);
                if pushed.is_ok() && d.stats().errors > damaged_before {
                    // Damage openh264 concealed: a problem of the recording.
                    problems += 1;
                    writeln!(
                        out,
                        "    H.264 frame {}: damaged, concealed",
                        h.frame_number
                    )?;
                }
                match pushed {
                    Ok(Some(p)) => {
                        pictures += 1;
                        size.get_or_insert((p.yuv.width, p.yuv.height));
                        on_picture(&p)?;
                    }
                    Ok(None) => {}
                    Err(e) => {
                        problems += 1;
                        writeln!(out, "    {e}")?;
                    }
                }
            }
        }
        chunk.clear();
        (&mut input).take(CHUNK as u64).read_to_end(&mut chunk)?;
    }
    let stats = parser.stats();
    let left = parser.buffered();
    if parser.holds_partial_frame() {
        // The stream ended inside a frame: a problem, named.
        problems += 1;
        writeln!(
            out,
            "  the last {left} bytes are a frame cut short by the end of the recording"
        )?;
    }
    writeln!(
        out,
        "PaVE video: {frames} frames ({long} with headers over 64 bytes), {} bytes skipped, {refused} headers refused",
        stats.skipped
    )?;
    if let Some(d) = decoder {
        let s = d.stats();
        let size = size
            .map(|(w, h)| format!(" of {w}x{h}"))
            .unwrap_or_default();
        writeln!(
            out,
            "decoded {} pictures{size} ({} concealed after a loss or damage, {} of them the last picture repeated); {} frames dropped before the first IDR, {} gaps in the frame numbers, {} frames damaged",
            s.pictures, s.concealed, s.repeated, s.dropped, s.gaps, s.errors
        )?;
    }
    Ok(Found {
        kind: if frames == 0 {
            RecordingKind::Unknown
        } else {
            RecordingKind::Video
        },
        pictures,
        problems,
    })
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
                d.control_state().code(),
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

/// One scanned packet's lines: its checksum verdict and fields, or why
/// its bytes are no packet (`total`: the recording's length).
fn describe_scanned(text: &mut String, s: &ScannedPacket, total: usize) {
    match &s.outcome {
        Ok((n, v)) => {
            if v.ok() {
                let _ = writeln!(
                    text,
                    "  packet at byte {}: checksum ok ({:#010x})",
                    s.offset, v.found
                );
            } else {
                let _ = writeln!(
                    text,
                    "  packet at byte {}: checksum bad: found {:#010x}, expected {:#010x}",
                    s.offset, v.found, v.expected
                );
            }
            describe_packet(text, n);
        }
        Err(e) => {
            let to = if s.offset + s.length < total {
                "the next magic number"
            } else {
                "the end"
            };
            let _ = writeln!(
                text,
                "  at byte {}: {e}; {} bytes skipped to {to}",
                s.offset, s.length
            );
        }
    }
}

fn probe_navdata(bytes: &[u8]) -> (String, usize) {
    let mut text = String::new();
    let scanned = navdata::scan_concatenated(bytes);
    let read = scanned.iter().filter(|s| s.outcome.is_ok()).count();
    let bad_sums = scanned
        .iter()
        .filter(|s| s.outcome.is_ok() && s.failed())
        .count();
    let unreadable = scanned.len() - read;
    let _ = writeln!(
        text,
        "navdata: {read} packet(s), {bad_sums} with a bad checksum, {unreadable} stretch(es) that are no packet"
    );
    for s in &scanned {
        describe_scanned(&mut text, s, bytes.len());
    }
    (text, bad_sums + unreadable)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drone::navdata::{Demo, DroneState, NavOption};
    use crate::drone::pave::PaveHeader;

    fn packet(sequence: u32) -> Vec<u8> {
        Navdata {
            state: DroneState(1 << 10),
            sequence,
            vision_flag: 0,
            options: vec![
                Demo {
                    ctrl_state: 4 << 16,
                    battery: 60 + sequence,
                    ..Demo::default()
                }
                .to_option(),
                NavOption {
                    tag: 99,
                    data: vec![sequence as u8],
                },
            ],
        }
        .encode()
    }

    fn pave_frame(n: u32) -> Vec<u8> {
        let h = PaveHeader {
            frame_number: n,
            ..PaveHeader::default()
        };
        crate::drone::pave::encode(&h, b"not h264")
    }

    #[test]
    fn a_capture_with_a_bad_checksum_in_the_middle_is_described_to_its_end() {
        let mut packets: Vec<Vec<u8>> = (1..=3).map(packet).collect();
        let n = packets[1].len();
        let expected = navdata::checksum(&packets[1][..n - 8]);
        packets[1][n - 4..].copy_from_slice(&expected.wrapping_add(1).to_le_bytes());
        let bytes = packets.concat();
        let p = probe(&bytes);
        assert_eq!(p.kind, RecordingKind::Navdata);
        assert_eq!(p.problems, 1, "{}", p.text);
        let t = &p.text;
        assert!(
            t.starts_with(
                "navdata: 3 packet(s), 1 with a bad checksum, 0 stretch(es) that are no packet\n"
            ),
            "{t}"
        );
        let ok0 = navdata::checksum(&packets[0][..n - 8]);
        let ok2 = navdata::checksum(&packets[2][..n - 8]);
        for line in [
            format!("  packet at byte 0: checksum ok ({ok0:#010x})"),
            format!(
                "  packet at byte {n}: checksum bad: found {:#010x}, expected {expected:#010x}",
                expected.wrapping_add(1)
            ),
            format!("  packet at byte {}: checksum ok ({ok2:#010x})", 2 * n),
        ] {
            assert!(t.lines().any(|l| l == line), "{line}\n{t}");
        }
        // Every packet, the bad one too, described in order.
        let sequences: Vec<&str> = t.lines().filter(|l| l.starts_with("  sequence ")).collect();
        assert_eq!(sequences.len(), 3, "{t}");
        for (k, l) in sequences.iter().enumerate() {
            assert!(l.starts_with(&format!("  sequence {} ", k + 1)), "{l}");
        }
        assert!(t.contains("battery 63 %"), "{t}");
    }

    #[test]
    fn a_capture_with_garbage_goes_on_at_the_next_magic_and_counts_it() {
        let bytes = [packet(1), b"garbage".to_vec(), packet(2), vec![1, 2, 3]].concat();
        let p = probe(&bytes);
        let t = &p.text;
        assert_eq!((p.kind, p.problems), (RecordingKind::Navdata, 2), "{t}");
        assert!(
            t.starts_with(
                "navdata: 2 packet(s), 0 with a bad checksum, 2 stretch(es) that are no packet\n"
            ),
            "{t}"
        );
        let at = packet(1).len();
        assert!(
            t.contains(&format!(
                "  at byte {at}: navdata: header 0x62726167 at byte 0, expected 0x55667788; 7 bytes skipped to the next magic number"
            )),
            "{t}"
        );
        assert!(t.contains("bytes skipped to the end"), "{t}");
        assert!(t.contains("  sequence 2 "), "{t}");
        let clean = probe(&[packet(1), packet(2)].concat());
        assert_eq!(clean.problems, 0, "{}", clean.text);
    }

    #[test]
    fn a_last_frame_cut_short_is_a_problem_named() {
        let mut stream = pave_frame(1);
        let whole = probe(&stream);
        assert!(!whole.text.contains("cut short"), "{}", whole.text);
        let second = pave_frame(2);
        stream.extend_from_slice(&second[..second.len() - 3]);
        let cut = probe(&stream);
        assert_eq!(cut.problems, whole.problems + 1, "{}", cut.text);
        assert!(
            cut.text.contains(&format!(
                "the last {} bytes are a frame cut short",
                second.len() - 3
            )),
            "{}",
            cut.text
        );
    }

    #[test]
    fn the_kind_is_told_by_the_library_and_agrees_with_the_probe() {
        let video = [b"junk".to_vec(), pave_frame(1), pave_frame(2)].concat();
        let mut refused = pave_frame(1);
        refused[6..8].copy_from_slice(&10u16.to_le_bytes());
        let cases: [(&[u8], RecordingKind); 7] = [
            (&video, RecordingKind::Video),
            (&packet(1), RecordingKind::Navdata),
            (&packet(1)[..4], RecordingKind::Navdata),
            (b"no drone here, only words", RecordingKind::Unknown),
            (b"", RecordingKind::Unknown),
            (&refused, RecordingKind::Unknown),
            (&pave_frame(1)[..70], RecordingKind::Unknown),
        ];
        for (bytes, kind) in cases {
            assert_eq!(recording_kind(bytes), kind, "{bytes:?}");
            let p = probe(bytes);
            assert_eq!(p.kind, kind, "{}", p.text);
            // The CLI's old test of the text, for the record.
            assert_eq!(
                p.text.contains("PaVE video: 0 frames"),
                kind == RecordingKind::Unknown
            );
        }
        // A frame past the first chunk the kind reads.
        let late = [vec![0u8; 100_000], pave_frame(5)].concat();
        assert_eq!(recording_kind(&late), RecordingKind::Video);
    }
}

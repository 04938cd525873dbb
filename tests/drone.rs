//! The AR.Drone 2 protocol on real recordings (node-ar-drone 0.3.3's test
//! fixtures: pave.bin, pave-68.bin, navdata.bin) and against real peers:
//! PyAV's decoded planes (committed as fixtures/drone/pyav-planes.txt by
//! scripts/pyav-planes.py) and node-ar-drone's own parser, command creator
//! and PaVE parser (tests/peers/*.js, run with node). Round trips as
//! property tests.
//!
//! The recordings come from the npm package: `.ci/run` installs it into
//! `.cache/ar-drone`; elsewhere run
//! `npm install --prefix .cache/ar-drone ar-drone@0.3.3` or set
//! GROUNDSEG_AR_DRONE to the package's folder. Without them these tests
//! fail under CI=true and say SKIPPED otherwise.

use groundseg::drone::at::{self, AtCommand, AtSender};
use groundseg::drone::navdata::{self, Navdata, SequenceFilter, Verdict};
use groundseg::drone::pave::{self, FrameType, PaveFrame, PaveHeader, PaveParser};
use groundseg::drone::video::{VideoDecoder, VideoEncoder};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::process::Command;

const HOW: &str = "npm install --prefix .cache/ar-drone ar-drone@0.3.3 (or set GROUNDSEG_AR_DRONE to the package folder)";

/// The ar-drone package folder, or None (after saying so) when it is not
/// installed; under CI=true its absence fails the test.
pub fn package() -> Option<PathBuf> {
    let dir = std::env::var("GROUNDSEG_AR_DRONE")
        .map(PathBuf::from)
        .unwrap_or_else(|_| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join(".cache/ar-drone/node_modules/ar-drone")
        });
    if dir.join("test/fixtures/pave.bin").exists() {
        return Some(dir);
    }
    let msg = format!(
        "the AR.Drone 2 recordings are not at {}: {HOW}",
        dir.display()
    );
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!("{msg}");
    }
    println!("SKIPPED: {msg}");
    eprintln!("SKIPPED: {msg}");
    None
}

pub fn recording(name: &str) -> Option<Vec<u8>> {
    Some(std::fs::read(package()?.join("test/fixtures").join(name)).unwrap())
}

/// Runs a peer script with node and returns its stdout.
pub fn node(script: &str, args: &[&str]) -> Option<String> {
    let pkg = package()?;
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/peers")
        .join(script);
    let out = Command::new("node")
        .arg(&path)
        .arg(&pkg)
        .args(args)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "node {}: {e} (Node.js is needed for the peer tests)",
                path.display()
            )
        });
    assert!(
        out.status.success(),
        "node {script}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(String::from_utf8(out.stdout).unwrap())
}

fn frames(bytes: &[u8]) -> Vec<PaveFrame> {
    let (f, errors, stats) = pave::parse_all(bytes);
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(stats.skipped, 0);
    f
}

#[test]
fn pave_recordings_parse() {
    let (Some(a), Some(b)) = (recording("pave.bin"), recording("pave-68.bin")) else {
        return;
    };
    let fa = frames(&a);
    assert_eq!(fa.len(), 20);
    let h = &fa[0].header;
    assert_eq!(
        (h.version, h.codec, h.header_size, h.payload_size),
        (2, 4, 64, 2632)
    );
    assert_eq!(
        (
            h.encoded_width,
            h.encoded_height,
            h.display_width,
            h.display_height
        ),
        (640, 368, 640, 360)
    );
    assert_eq!(
        (h.frame_number, h.timestamp, h.frame_type),
        (17368, 1792570814, FrameType::P)
    );
    assert_eq!(
        (h.stream_id, h.advertised_size, h.stream_position_low),
        (5, 2632, 72366960)
    );
    let numbers: Vec<u32> = fa.iter().map(|f| f.header.frame_number).collect();
    assert_eq!(
        numbers[..3],
        [17368, 17563, 17564],
        "a gap before the first IDR"
    );
    assert!(numbers[1..].windows(2).all(|w| w[1] == w[0] + 1));
    let idrs = fa
        .iter()
        .filter(|f| f.header.frame_type == FrameType::Idr)
        .count();
    assert_eq!(idrs, 2, "two IDRs in pave.bin");
    let fb = frames(&b);
    assert_eq!(fb.len(), 5);
    assert!(fb
        .iter()
        .all(|f| f.header.header_size == 68 && f.header.extra.len() == 4));
    assert_eq!(
        (fb[0].header.frame_type, fb[0].header.frame_number),
        (FrameType::Idr, 245401)
    );
    assert_eq!(fb[0].header.payload_size, 10180);
    // The IDR carries an SPS that signals no full range: limited, the default.
    assert_eq!(
        groundseg::drone::video::sps_full_range(&fb[0].payload),
        Some(false)
    );
    let sps = groundseg::drone::video::nal_units(&fb[0].payload);
    assert_eq!(
        sps.iter().map(|n| n[0] & 0x1f).take(3).collect::<Vec<_>>(),
        [7, 8, 5],
        "SPS, PPS, IDR slice"
    );
    // Re-encoding gives the same bytes (the extra header bytes are kept).
    let again: Vec<u8> = fb
        .iter()
        .flat_map(|f| pave::encode(&f.header, &f.payload))
        .collect();
    assert!(again == b, "re-encoded pave-68.bin differs");
    let again: Vec<u8> = fa
        .iter()
        .flat_map(|f| pave::encode(&f.header, &f.payload))
        .collect();
    assert!(again == a, "re-encoded pave.bin differs");
}

/// FNV-1a, 64 bits: the digest scripts/pyav-planes.py writes for each plane.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Every picture of a recording from its first IDR on, as
/// "frame_number y u v" digest lines.
fn decoded_digests(bytes: &[u8]) -> Vec<String> {
    let mut dec = VideoDecoder::new().unwrap();
    let mut lines = Vec::new();
    for f in frames(bytes) {
        if let Some(p) = dec.push(&f).unwrap() {
            assert_eq!((p.yuv.width, p.yuv.height), (640, 360));
            let img = p.to_frame();
            assert_eq!((img.width, img.height), (640, 360));
            lines.push(format!(
                "{} {:016x} {:016x} {:016x}",
                p.frame_number,
                fnv1a(&p.yuv.y),
                fnv1a(&p.yuv.u),
                fnv1a(&p.yuv.v)
            ));
        }
    }
    lines
}

#[test]
fn decoded_planes_equal_pyav() {
    let (Some(a), Some(b)) = (recording("pave.bin"), recording("pave-68.bin")) else {
        return;
    };
    let expected = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/drone/pyav-planes.txt"),
    )
    .unwrap();
    let mut ours = vec!["# pave.bin".to_string()];
    ours.extend(decoded_digests(&a));
    ours.push("# pave-68.bin".to_string());
    ours.extend(decoded_digests(&b));
    let theirs: Vec<&str> = expected
        .lines()
        .filter(|l| !l.starts_with("##") && !l.trim().is_empty())
        .collect();
    assert_eq!(
        ours.len(),
        theirs.len(),
        "pictures: ours\n{}\nPyAV\n{}",
        ours.join("\n"),
        theirs.join("\n")
    );
    for (o, t) in ours.iter().zip(&theirs) {
        assert_eq!(o, t, "a plane differs from PyAV's (frame_number y u v)");
    }
}

#[test]
fn frames_before_the_first_idr_are_dropped_and_after_a_loss_concealed() {
    let Some(a) = recording("pave.bin") else {
        return;
    };
    let fa = frames(&a);
    let first_idr = fa
        .iter()
        .position(|f| f.header.frame_type == FrameType::Idr)
        .unwrap();
    let second_idr = first_idr
        + 1
        + fa[first_idr + 1..]
            .iter()
            .position(|f| f.header.frame_type == FrameType::Idr)
            .unwrap();
    let mut dec = VideoDecoder::new().unwrap();
    let mut got = Vec::new();
    for (k, f) in fa.iter().enumerate() {
        if k == first_idr + 2 {
            continue; // lost in the air
        }
        if let Some(p) = dec.push(f).unwrap() {
            got.push((k, p.concealed));
        }
    }
    // Nothing before the first IDR; every frame after it but the lost one
    // gives a picture, marked from the loss to the next IDR.
    let expected: Vec<(usize, bool)> = (first_idr..fa.len())
        .filter(|&k| k != first_idr + 2)
        .map(|k| (k, k > first_idr + 2 && k < second_idr))
        .collect();
    assert_eq!(got, expected);
    let s = dec.stats();
    assert_eq!(s.gaps, 1);
    assert_eq!(s.dropped as usize, first_idr);
    assert_eq!(s.concealed as usize, second_idr - first_idr - 3);
    // A frame overwritten past its first bytes gives the last picture
    // again, marked, and decoding goes on, marked, until the next IDR.
    let mut dec = VideoDecoder::new().unwrap();
    let clean = dec.push(&fa[first_idr]).unwrap().unwrap();
    assert!(!clean.concealed);
    let mut bad = fa[first_idr + 1].clone();
    for b in bad.payload.iter_mut().skip(5) {
        *b = 0xff;
    }
    let p = dec.push(&bad).unwrap().unwrap();
    assert!(p.concealed && dec.stats().repeated == 1);
    assert_eq!(p.frame_number, fa[first_idr + 1].header.frame_number);
    assert!(p.yuv.y == clean.yuv.y, "the last picture, repeated");
    assert!(dec.synced() && dec.concealing());
    for f in &fa[first_idr + 2..second_idr] {
        assert!(dec.push(f).unwrap().unwrap().concealed);
    }
    assert!(!dec.push(&fa[second_idr]).unwrap().unwrap().concealed);
    assert!(!dec.concealing());
}

#[test]
fn navdata_recording_equals_node_ar_drone() {
    let Some(bytes) = recording("navdata.bin") else {
        return;
    };
    let nav = navdata::parse(&bytes).unwrap();
    assert_eq!(nav.options.len(), 28, "29 options with the checksum");
    assert!(nav.encode() == bytes, "re-encodes to the same bytes");
    let Some(json) = node("navdata.js", &[]) else {
        return;
    };
    let peer: serde_json::Value = serde_json::from_str(&json).unwrap();
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    // JSON carries node's doubles; a float32 field read back as f32 is
    // exact, a derived double (degrees = mdeg / 1000) within 1e-12.
    let f32_of = |v: &serde_json::Value| v.as_f64().unwrap() as f32;
    let close = |a: f64, b: f64| assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
    assert_eq!(f(&peer["sequenceNumber"]) as u32, nav.sequence);
    assert_eq!(f(&peer["visionFlag"]) as u32, nav.vision_flag);
    assert_eq!(f(&peer["state"]) as u32, nav.state.0);
    let tags: Vec<u16> = peer["tags"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| f(t) as u16)
        .collect();
    assert_eq!(tags, nav.options.iter().map(|o| o.tag).collect::<Vec<_>>());
    let d = nav.demo().unwrap().unwrap();
    let pd = &peer["demo"];
    assert_eq!(f(&pd["controlState"]) as u16, d.control_state().code());
    assert_eq!(f(&pd["flyState"]) as u16, d.fly_state());
    assert_eq!(f(&pd["batteryPercentage"]) as u32, d.battery);
    // node-ar-drone divides by 1000 (degrees, metres); ours are raw units.
    close(f(&pd["frontBackDegrees"]), d.theta as f64 / 1000.0);
    close(f(&pd["leftRightDegrees"]), d.phi as f64 / 1000.0);
    close(f(&pd["clockwiseDegrees"]), d.psi as f64 / 1000.0);
    close(f(&pd["altitude"]), d.altitude as f64 / 1000.0);
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        assert_eq!(f32_of(&pd["velocity"][axis]), d.velocity[k]);
    }
    assert_eq!(f(&pd["frameIndex"]) as u32, d.frame_index);
    close(f(&peer["time"]), nav.time().unwrap().unwrap().millis());
    let r = nav.raw_measures().unwrap().unwrap();
    let pr = &peer["rawMeasures"];
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        assert_eq!(f(&pr["accelerometers"][axis]) as u16, r.accelerometers[k]);
        assert_eq!(f(&pr["gyroscopes"][axis]) as i16, r.gyroscopes[k]);
    }
    assert_eq!(f(&pr["batteryMilliVolt"]) as u32, r.battery_mv);
    assert_eq!(f(&pr["altTemp"]) as i32, r.alt_temp);
    assert_eq!(f(&pr["echo"]["sum"]) as u32, r.echo_sum);
    assert_eq!(f(&pr["us"]["echo"]["association"]) as u16, r.us_echo[2]);
    let p = nav.phys_measures().unwrap().unwrap();
    let pp = &peer["physMeasures"];
    assert_eq!(
        f32_of(&pp["temperature"]["accelerometer"]),
        p.accelerometer_temperature
    );
    assert_eq!(
        f(&pp["temperature"]["gyroscope"]) as u16,
        p.gyroscope_temperature
    );
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        assert_eq!(f32_of(&pp["accelerometers"][axis]), p.accelerometers[k]);
        assert_eq!(f32_of(&pp["gyroscopes"][axis]), p.gyroscopes[k]);
    }
    let v = nav.vision_detect().unwrap().unwrap();
    let pv = &peer["visionDetect"];
    assert_eq!(f(&pv["nbDetected"]) as u32, v.detected);
    for k in 0..4 {
        assert_eq!(f(&pv["xc"][k]) as u32, v.xc[k]);
        assert_eq!(f(&pv["dist"][k]) as u32, v.dist[k]);
        assert_eq!(f(&pv["cameraSource"][k]) as u32, v.camera_source[k]);
    }
    let names: Vec<&str> = peer["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert_eq!(
        names.len(),
        nav.state.names().len(),
        "{names:?} vs {:?}",
        nav.state.names()
    );
    // A wrong checksum rejects the packet, as node-ar-drone does.
    let mut bad = bytes.clone();
    bad[20] ^= 1;
    assert!(matches!(
        navdata::parse(&bad),
        Err(navdata::NavdataError::Checksum { .. })
    ));
}

/// The commands the peer script builds, in its order (tests/peers/at.js).
fn peer_commands() -> Vec<AtCommand> {
    let pcmd = |roll: f32, pitch: f32, gaz: f32, yaw: f32| AtCommand::Pcmd {
        flags: 1,
        roll,
        pitch,
        gaz,
        yaw,
    };
    let mut v = vec![
        AtCommand::Ref {
            takeoff: true,
            emergency: false,
        },
        AtCommand::Ref {
            takeoff: false,
            emergency: false,
        },
        AtCommand::Ref {
            takeoff: false,
            emergency: true,
        },
    ];
    for &x in &[
        0.0f32, 0.1, -0.1, 0.25, -0.5, 0.8, -0.8, 1.0, -1.0, 0.333, 1e-7, -0.999,
    ] {
        v.push(pcmd(x, 0.0, 0.0, 0.0));
        v.push(pcmd(0.0, x, 0.0, 0.0));
        v.push(pcmd(0.0, 0.0, x, 0.0));
        v.push(pcmd(0.0, 0.0, 0.0, x));
    }
    v.push(AtCommand::Config {
        key: "general:navdata_demo".into(),
        value: "TRUE".into(),
    });
    v.push(AtCommand::Config {
        key: "video:video_channel".into(),
        value: "1".into(),
    });
    v.push(AtCommand::Ctrl { mode: 5, other: 0 });
    v.push(AtCommand::Ftrim);
    v
}

#[test]
fn at_commands_equal_node_ar_drone() {
    let Some(text) = node("at.js", &[]) else {
        return;
    };
    let theirs: Vec<&str> = text.split_inclusive('\r').collect();
    let ours: Vec<String> = peer_commands()
        .iter()
        .enumerate()
        .map(|(k, c)| c.encode(k as u32 + 1).unwrap())
        .collect();
    assert_eq!(ours.len(), theirs.len());
    for (o, t) in ours.iter().zip(&theirs) {
        if let Some(arg) = o.strip_prefix("AT*REF=") {
            // node-ar-drone leaves out AT*REF's fixed bits 0x11540000.
            let (seq, v) = arg.trim_end_matches('\r').split_once(',').unwrap();
            let v: u32 = v.parse().unwrap();
            assert_eq!(format!("AT*REF={seq},{}\r", v - at::REF_BASE), *t);
        } else {
            assert_eq!(o, t);
        }
    }
}

#[test]
fn node_ar_drone_reads_our_pave_stream() {
    if package().is_none() {
        return;
    }
    // Frames we encode from the renderer's pictures, one 68-byte header.
    let scene = groundseg::scene::render_default(1, (160, 96), (160, 96)).unwrap();
    let mut enc = VideoEncoder::new(15).unwrap();
    let mut stream = Vec::new();
    let mut ours = Vec::new();
    for k in 0..4u32 {
        let mut f = enc.encode(&scene.front, 33 * k).unwrap();
        if k == 2 {
            f.header.extra = vec![1, 2, 3, 4];
        }
        stream.extend(pave::encode(&f.header, &f.payload));
        ours.push(f);
    }
    let path = std::env::temp_dir().join(format!("groundseg-pave-{}.bin", std::process::id()));
    std::fs::write(&path, &stream).unwrap();
    let Some(json) = node("pave.js", &[path.to_str().unwrap()]) else {
        return;
    };
    let peer: Vec<serde_json::Value> = serde_json::from_str(&json).unwrap();
    assert_eq!(peer.len(), ours.len());
    for (p, o) in peer.iter().zip(&ours) {
        let n = |k: &str| p[k].as_u64().unwrap();
        let h = &o.header;
        assert_eq!(n("frame_number"), h.frame_number as u64);
        assert_eq!(n("timestamp"), h.timestamp as u64);
        assert_eq!(n("payload_size"), o.payload.len() as u64);
        assert_eq!(n("header_size"), 64 + h.extra.len() as u64);
        assert_eq!(n("frame_type"), h.frame_type.to_byte() as u64);
        assert_eq!(n("display_width"), 160);
        assert_eq!(
            p["payload_fnv"].as_str().unwrap(),
            format!("{:016x}", fnv1a(&o.payload))
        );
    }
    // And our decoder reads it back.
    let mut dec = VideoDecoder::new().unwrap();
    let pics = frames(&stream)
        .iter()
        .filter_map(|f| dec.push(f).unwrap())
        .count();
    assert_eq!(pics, 4);
}

#[test]
fn navdata_sequence_numbers_on_a_reordered_stream() {
    let mut f = SequenceFilter::new();
    let order = [1u32, 2, 4, 3, 4, 5, 9, 7, 10, 2];
    let verdicts: Vec<Verdict> = order.iter().map(|&s| f.judge(s)).collect();
    use Verdict::*;
    assert_eq!(
        verdicts,
        [Fresh, Fresh, Fresh, Stale, Repeated, Fresh, Fresh, Stale, Fresh, Stale]
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn pave_round_trip(payloads in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..300), 1..5),
                       numbers in any::<u32>(), extra in 0usize..8, garbage in prop::collection::vec(any::<u8>(), 0..20),
                       chunk in 1usize..97) {
        let mut stream = garbage.clone();
        let mut headers = Vec::new();
        for (k, p) in payloads.iter().enumerate() {
            let h = PaveHeader {
                frame_number: numbers.wrapping_add(k as u32),
                timestamp: numbers ^ 0x5555,
                frame_type: FrameType::from_byte((k % 5) as u8),
                extra: vec![9; extra],
                payload_size: p.len() as u32,
                ..PaveHeader::default()
            };
            let mut h = h;
            h.header_size = (64 + extra) as u16;
            stream.extend(pave::encode(&h, p));
            headers.push(h);
        }
        let mut parser = PaveParser::new();
        let mut got = Vec::new();
        for c in stream.chunks(chunk) {
            parser.feed(c);
            while let Ok(Some(f)) = parser.next() {
                got.push(f);
            }
        }
        // Garbage could hold a false "PaVE"; random bytes almost never do,
        // and when they do the frames still come after it.
        prop_assume!(!garbage.windows(4).any(|w| w == b"PaVE"));
        prop_assert_eq!(got.len(), payloads.len());
        for ((f, h), p) in got.iter().zip(&headers).zip(&payloads) {
            prop_assert_eq!(&f.header, h);
            prop_assert_eq!(&f.payload, p);
        }
    }

    #[test]
    fn navdata_round_trip(state in any::<u32>(), seq in any::<u32>(), vision in any::<u32>(),
                          options in prop::collection::vec((0u16..0xFFFE, prop::collection::vec(any::<u8>(), 0..200)), 0..8)) {
        let nav = Navdata {
            state: navdata::DroneState(state),
            sequence: seq,
            vision_flag: vision,
            options: options.into_iter().map(|(tag, data)| navdata::NavOption { tag, data }).collect(),
        };
        let bytes = nav.encode();
        prop_assert_eq!(navdata::parse(&bytes).unwrap(), nav);
    }

    #[test]
    fn at_round_trip(values in prop::collection::vec((-1.0f32..=1.0, -1.0f32..=1.0, -1.0f32..=1.0, -1.0f32..=1.0), 1..60),
                     key in "[a-z_:]{1,30}", value in "[ -!#-~]{0,40}") {
        let mut cmds: Vec<AtCommand> = values.iter().map(|&(roll, pitch, gaz, yaw)| AtCommand::Pcmd { flags: 1, roll, pitch, gaz, yaw }).collect();
        cmds.push(AtCommand::Config { key: key.clone(), value: value.clone() });
        cmds.push(AtCommand::PcmdMag { flags: 5, roll: 0.5, pitch: -0.5, gaz: 0.0, yaw: 0.25, psi: -1.0, psi_accuracy: 0.125 });
        cmds.push(AtCommand::ConfigIds { session: "ab12".into(), user: "cd34".into(), application: "ef56".into() });
        cmds.push(AtCommand::Comwdg);
        let mut s = AtSender::new();
        let mut back = Vec::new();
        for g in s.datagrams(&cmds).unwrap() {
            prop_assert!(g.len() <= at::MAX_COMMAND);
            let d = at::decode(&g);
            prop_assert!(d.errors.is_empty());
            back.extend(d.commands.into_iter().map(|(_, c)| c));
        }
        prop_assert_eq!(back, cmds);
    }
}

#[test]
fn probe_describes_a_recording_and_writes_its_pictures() {
    // A stream we encode (no recording needed), then garbage.
    let scene = groundseg::scene::render_default(2, (96, 64), (96, 64)).unwrap();
    let mut enc = VideoEncoder::new(15).unwrap();
    let mut stream = Vec::new();
    for k in 0..3 {
        let f = enc.encode(&scene.front, 33 * k).unwrap();
        stream.extend(pave::encode(&f.header, &f.payload));
    }
    let dir = std::env::temp_dir().join(format!("groundseg-probe-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("video.bin");
    std::fs::write(&file, &stream).unwrap();
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_groundseg"))
            .arg("probe")
            .args(args)
            .output()
            .unwrap()
    };
    let frames_dir = dir.join("frames");
    let o = run(&[
        file.to_str().unwrap(),
        "--frames",
        frames_dir.to_str().unwrap(),
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        out.contains("PaVE video: 3 frames") && out.contains("decoded 3 pictures of 96x64"),
        "{out}"
    );
    assert_eq!(std::fs::read_dir(&frames_dir).unwrap().count(), 3);
    let png = groundseg::Frame::load(&frames_dir.join("0000000001.png")).unwrap();
    assert_eq!((png.width, png.height), (96, 64));
    std::fs::write(&file, b"no drone here, only words").unwrap();
    let o = run(&[file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("neither PaVE video nor navdata")
            && !err.contains("panicked"),
        "{err}"
    );
}

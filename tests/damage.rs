//! Damaged real streams (docs/PROTOCOL.md, "Damaged frames"): node-ar-drone's
//! AR.Drone 2 recordings with the damage of fixtures/drone/damage.txt (bit
//! flips, cut slices, zeroed bursts, lost frames), decoded by openh264 with
//! concealment and compared with what FFmpeg (PyAV) made of the same
//! damaged streams (fixtures/drone/pyav-damage.txt, by
//! scripts/pyav-damage.py).

use super::drone::{fnv1a, recording};
use groundseg::drone::h264;
use groundseg::drone::pave::{self, PaveFrame};
use groundseg::drone::video::VideoDecoder;
use std::collections::BTreeMap;
use std::path::Path;

fn fixture(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fixtures/drone")
            .join(name),
    )
    .unwrap()
}

/// One line of damage.txt.
struct Case {
    name: String,
    recording: String,
    operations: Vec<Vec<String>>,
}

fn cases() -> Vec<Case> {
    fixture("damage.txt")
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let mut words = l.split_whitespace();
            let name = words.next().unwrap().to_string();
            let recording = words.next().unwrap().to_string();
            let rest = l[l.find(&recording).unwrap() + recording.len()..].trim();
            let operations = rest
                .split(';')
                .map(|op| op.split_whitespace().map(String::from).collect())
                .collect();
            Case {
                name,
                recording,
                operations,
            }
        })
        .collect()
}

/// FFmpeg's side: per case, the digest of the damaged frames and each
/// picture's PSNR against the undamaged stream (None: equal).
fn ffmpeg() -> BTreeMap<String, (u64, BTreeMap<u32, Option<f64>>)> {
    let mut out = BTreeMap::new();
    let mut current = None;
    for line in fixture("pyav-damage.txt").lines() {
        if line.starts_with("##") || line.trim().is_empty() {
            continue;
        }
        if let Some(rest) = line.strip_prefix("# ") {
            let (name, digest) = rest.split_once(' ').unwrap();
            let digest = u64::from_str_radix(digest, 16).unwrap();
            out.insert(name.to_string(), (digest, BTreeMap::new()));
            current = Some(name.to_string());
            continue;
        }
        let (n, p) = line.split_once(' ').unwrap();
        let psnr = (p != "inf").then(|| p.parse::<f64>().unwrap());
        let entry = out.get_mut(current.as_ref().unwrap()).unwrap();
        entry.1.insert(n.parse().unwrap(), psnr);
    }
    out
}

/// A picture this close to the clean stream's (dB) may be unmarked: the
/// damage parsed as valid data.
const UNSEEN_DB: f64 = 60.0;

/// The frames of `case` with its damage applied, and the frame numbers it damaged.
fn damaged(frames: &[PaveFrame], case: &Case) -> (Vec<PaveFrame>, Vec<u32>) {
    let mut frames = frames.to_vec();
    let mut lost = Vec::new();
    let mut hit = Vec::new();
    for op in &case.operations {
        let args: Vec<usize> = op[1..].iter().map(|w| w.parse().unwrap()).collect();
        let number = args[0] as u32;
        hit.push(number);
        let f = frames
            .iter_mut()
            .find(|f| f.header.frame_number == number)
            .unwrap_or_else(|| panic!("{}: no frame {number}", case.name));
        let p = &mut f.payload;
        match op[0].as_str() {
            "flip" => p[args[1]] ^= 1 << args[2],
            "cut" => p.truncate(args[1]),
            "zero" => {
                let end = (args[1] + args[2]).min(p.len());
                p[args[1]..end].fill(0);
            }
            "lose" => lost.push(number),
            other => panic!("{}: unknown operation {other}", case.name),
        }
        f.header.payload_size = p.len() as u32;
    }
    frames.retain(|f| !lost.contains(&f.header.frame_number));
    (frames, hit)
}

/// FNV-1a 64 over each frame's number (4 bytes, little-endian) and payload.
fn digest(frames: &[PaveFrame]) -> u64 {
    let bytes: Vec<u8> = frames
        .iter()
        .flat_map(|f| {
            let number = f.header.frame_number.to_le_bytes();
            number.into_iter().chain(f.payload.iter().copied())
        })
        .collect();
    fnv1a(&bytes)
}

/// Each picture's Y, U and V samples, and whether it was marked concealed.
fn decode(frames: &[PaveFrame], mode: i32) -> BTreeMap<u32, (Vec<u8>, bool)> {
    let mut dec = VideoDecoder::with_concealment(mode).unwrap();
    let mut out = BTreeMap::new();
    for f in frames {
        if let Ok(Some(p)) = dec.push(f) {
            let mut samples = p.yuv.y.clone();
            samples.extend_from_slice(&p.yuv.u);
            samples.extend_from_slice(&p.yuv.v);
            out.insert(p.frame_number, (samples, p.concealed));
        }
    }
    out
}

/// PSNR in dB of `a` against `b` (None: equal).
fn psnr(a: &[u8], b: &[u8]) -> Option<f64> {
    assert_eq!(a.len(), b.len());
    let sse: u64 = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| (x as i64 - y as i64).pow(2) as u64)
        .sum();
    (sse > 0).then(|| 10.0 * (255.0f64.powi(2) * a.len() as f64 / sse as f64).log10())
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// What openh264 made of every case: (pictures FFmpeg gave, of those ours
/// gave too, PSNR of each of our pictures that differs from the clean
/// stream's), with the per-case checks of the decoder's marking.
fn measure(mode: i32, check: bool) -> Option<(usize, usize, Vec<f64>, String)> {
    let theirs = ffmpeg();
    let mut recordings = BTreeMap::new();
    let (mut total, mut kept, mut ours_db) = (0, 0, Vec::new());
    let mut table = String::from(
        "| case | damaged frames | FFmpeg pictures | ours | ours concealed | FFmpeg mean PSNR (dB) | ours mean PSNR (dB) |\n|---|---|---|---|---|---|---|\n",
    );
    for case in cases() {
        if !recordings.contains_key(&case.recording) {
            let bytes = recording(&case.recording)?;
            let (frames, errors, _) = pave::parse_all(&bytes);
            assert!(errors.is_empty());
            let clean = decode(&frames, mode);
            recordings.insert(case.recording.clone(), (frames, clean));
        }
        let (frames, clean) = &recordings[&case.recording];
        let (bad, hit) = damaged(frames, &case);
        let (digest_ffmpeg, ffmpeg_pictures) = &theirs[&case.name];
        assert_eq!(
            digest(&bad),
            *digest_ffmpeg,
            "{}: the damage differs from the one FFmpeg decoded",
            case.name
        );
        let ours = decode(&bad, mode);
        let first_hit = *hit.iter().min().unwrap();
        let mut case_db = Vec::new();
        for (n, (samples, concealed)) in &ours {
            let db = psnr(samples, &clean[n].0);
            if let Some(db) = db {
                case_db.push(db);
            }
            if check {
                // A flipped bit that still parses (a residual coefficient
                // changed) is damage no decoder can see: FFmpeg shows the same
                // picture. Any larger difference is marked.
                assert!(
                    db.is_none_or(|db| db >= UNSEEN_DB) || *concealed,
                    "{}: picture {n} differs from the clean stream's ({db:?} dB) but is not marked",
                    case.name
                );
                if *n < first_hit {
                    assert!(
                        !concealed,
                        "{}: picture {n} before the damage is marked",
                        case.name
                    );
                }
            }
        }
        let missing: Vec<u32> = ffmpeg_pictures
            .keys()
            .filter(|n| !ours.contains_key(n))
            .copied()
            .collect();
        if check {
            assert!(
                missing.len() <= hit.len(),
                "{}: {} damaged frames cost {} pictures FFmpeg decodes ({missing:?})",
                case.name,
                hit.len(),
                missing.len()
            );
            // An intact IDR after the last damage ends the marking.
            let last_hit = *hit.iter().max().unwrap();
            if let Some(idr) = bad.iter().find(|f| {
                f.header.frame_number > last_hit && f.header.frame_type == pave::FrameType::Idr
            }) {
                let n = idr.header.frame_number;
                assert_eq!(
                    ours.get(&n).map(|p| p.1),
                    Some(false),
                    "{}: the intact IDR {n} is not a clean picture",
                    case.name
                );
            }
        }
        let theirs_db: Vec<f64> = ffmpeg_pictures.values().flatten().copied().collect();
        table += &format!(
            "| {} | {} | {} | {} | {} | {:.1} | {:.1} |\n",
            case.name,
            hit.len(),
            ffmpeg_pictures.len(),
            ours.len(),
            ours.values().filter(|p| p.1).count(),
            mean(&theirs_db),
            mean(&case_db)
        );
        total += ffmpeg_pictures.len();
        kept += ffmpeg_pictures.len() - missing.len();
        ours_db.extend(case_db);
    }
    Some((total, kept, ours_db, table))
}

#[test]
fn damaged_recordings_lose_no_more_than_their_damaged_frames() {
    let Some((total, kept, db, table)) = measure(h264::CONCEALMENT, true) else {
        return;
    };
    println!("{table}");
    println!(
        "of {total} pictures FFmpeg decodes, openh264 with concealment decodes {kept} ({:.1} %); mean PSNR of the differing ones {:.1} dB",
        100.0 * kept as f64 / total as f64,
        mean(&db)
    );
    assert!(
        kept as f64 >= 0.95 * total as f64,
        "{kept} of {total} pictures"
    );
}

#[test]
fn the_concealment_chosen_is_the_best_measured() {
    // openh264's modes 0 (off) to 7 against the one chosen: none keeps
    // more of FFmpeg's pictures, or as many closer to the clean stream.
    let Some((_, kept, db, _)) = measure(h264::CONCEALMENT, false) else {
        return;
    };
    let chosen = (kept, mean(&db));
    for mode in 0..=7 {
        let (_, k, d, _) = measure(mode, false).unwrap();
        println!(
            "concealment mode {mode}: {k} pictures kept, mean PSNR of the differing ones {:.5} dB",
            mean(&d)
        );
        assert!(
            k < chosen.0 || (k == chosen.0 && mean(&d) <= chosen.1 + 1e-9),
            "mode {mode} keeps {k} pictures at {:.2} dB against the chosen mode's {} at {:.2} dB",
            mean(&d),
            chosen.0,
            chosen.1
        );
    }
}

#[test]
fn concealment_is_on() {
    // The raw decoder gives the state openh264 reports: a flipped bit in a
    // P frame is reported, and the picture comes with it.
    let Some(bytes) = recording("pave.bin") else {
        return;
    };
    let (frames, _, _) = pave::parse_all(&bytes);
    let idr = frames
        .iter()
        .position(|f| f.header.frame_type == pave::FrameType::Idr)
        .unwrap();
    let mut d = h264::open().unwrap();
    let first = h264::decode(&mut d, &frames[idr].payload).unwrap();
    assert!(!first.damaged() && first.planes.is_some());
    let mut p = frames[idr + 1].payload.clone();
    let at = p.len() / 2;
    p[at] ^= 0x10;
    let second = h264::decode(&mut d, &p).unwrap();
    assert!(second.damaged(), "state {:#x}", second.state);
    // The frames after it refer to a concealed picture: openh264 says so,
    // and gives their pictures.
    let third = h264::decode(&mut d, &frames[idr + 2].payload).unwrap();
    assert!(third.damaged(), "state {:#x}", third.state);
    assert!(third.planes.is_some(), "the concealed picture is returned");
}

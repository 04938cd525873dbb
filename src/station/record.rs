//! Flight recordings and their replay
//! (docs/PROTOCOL.md, "Flight recordings").
//!
//! A recording is one file: the magic `GSREC01\n`, then records of
//! `kind` (u8), `time` (f64, station seconds, little-endian), `length`
//! (u32 LE) and `length` bytes. The first record is the `Header` (JSON:
//! the groundseg version, the method, the engine's and the pilot's
//! parameters). Then, in the order
//! the station's main loop saw them: navdata datagrams and video bytes as
//! received, video (re)connections, the engine's results (JSON: the
//! frame's arrival and the decision), bottom frames added, landing
//! requests, the AT datagrams each tick sent, and each tick's record (the
//! `TickRecord` as JSON).
//!
//! Replay runs a fresh station on the recorded navdata and video at the
//! recorded times, segments exactly the front frames the live engine
//! segmented (the engine is bit-exact, so on any backend it gives the same
//! masks), delivers each result where the live loop did, ticks at the
//! recorded ticks, and compares every AT datagram and tick record with
//! the recording. `ReplaySetup` says how a replay flies: the recorded
//! method and parameters unless others are asked for.

use super::net::Observer;
use super::vision::{Seen, Vision};
use super::{Job, Pilot, PilotParams, Station, TickRecord};
use crate::error::{Error, Result};
use serde::Serialize;
use std::collections::HashMap;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

pub mod mcap;
mod setup;
pub use setup::{Header, ReplaySetup};

/// The file's first bytes.
pub const MAGIC: &[u8; 8] = b"GSREC01\n";
/// The longest record (a navdata datagram, a TCP read, a JSON line).
pub const MAX_RECORD: usize = 16 << 20;

/// What a record holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// The header (JSON).
    Header,
    /// A navdata datagram received.
    Navdata,
    /// Video bytes received.
    Video,
    /// An AT datagram sent.
    At,
    /// A new video connection.
    VideoConnected,
    /// An engine result (JSON: arrival, decision).
    Seen,
    /// A bottom frame joined the reference.
    BottomUsed,
    /// A landing was asked for.
    Land,
    /// A tick's record (JSON).
    Command,
}

const KINDS: [Kind; 9] = [
    Kind::Header,
    Kind::Navdata,
    Kind::Video,
    Kind::At,
    Kind::VideoConnected,
    Kind::Seen,
    Kind::BottomUsed,
    Kind::Land,
    Kind::Command,
];

impl Kind {
    fn byte(self) -> u8 {
        KINDS.iter().position(|&k| k == self).expect("listed") as u8
    }

    /// The kind of a traffic name (`Observer::traffic`).
    fn of_traffic(name: &str) -> Option<Kind> {
        Some(match name {
            "navdata" => Kind::Navdata,
            "video" => Kind::Video,
            "at" => Kind::At,
            "video-connected" => Kind::VideoConnected,
            "bottom-used" => Kind::BottomUsed,
            "land" => Kind::Land,
            _ => return None,
        })
    }
}

/// One record.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// Its kind.
    pub kind: Kind,
    /// Station seconds.
    pub time: f64,
    /// Its bytes.
    pub bytes: Vec<u8>,
}

/// Checks that a recording may be written at `path`: absent, or an
/// earlier recording (never another file).
pub fn check_target(path: &Path) -> Result<()> {
    if !path.exists() {
        return Ok(());
    }
    if crate::files::begins_with(path, MAGIC) {
        Ok(())
    } else {
        Err(Error::param(
            "record",
            format!(
                "{} exists and is not a groundseg recording: choose another name",
                path.display()
            ),
        ))
    }
}

/// Checks, before a flight, that a recording (`--record`) may be written
/// at `path`: not one of the run's `inputs`, and absent or an earlier
/// recording.
pub fn check_output(path: &Path, inputs: &[&Path]) -> Result<()> {
    crate::files::check_not_input("record", path, inputs)?;
    check_target(path)
}

/// Writes a recording as the flight goes (an `Observer`).
pub struct Recorder {
    path: PathBuf,
    partial: PathBuf,
    out: BufWriter<std::fs::File>,
    error: Option<std::io::Error>,
}

impl Recorder {
    /// Starts a recording of `path` with its header. It is written beside
    /// `path` and renamed onto it by `finish`, so an earlier recording
    /// stays whole until the new one is; an existing file that is not a
    /// recording is refused.
    pub fn create(path: &Path, header: &Header) -> Result<Recorder> {
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        let header = header.to_json()?;
        check_target(path)?;
        crate::files::make_parent(path)?;
        let partial = crate::files::sibling(path, "partial");
        let file = std::fs::File::create(&partial).map_err(io)?;
        let mut r = Recorder {
            path: path.to_path_buf(),
            partial,
            out: BufWriter::new(file),
            error: None,
        };
        r.out.write_all(MAGIC).map_err(io)?;
        r.put(Kind::Header, 0.0, header.as_bytes());
        Ok(r)
    }

    fn put(&mut self, kind: Kind, time: f64, bytes: &[u8]) {
        if self.error.is_some() {
            return;
        }
        let mut head = [0u8; 13];
        head[0] = kind.byte();
        head[1..9].copy_from_slice(&time.to_le_bytes());
        head[9..13].copy_from_slice(&(bytes.len().min(MAX_RECORD) as u32).to_le_bytes());
        let r = self
            .out
            .write_all(&head)
            .and_then(|_| self.out.write_all(&bytes[..bytes.len().min(MAX_RECORD)]));
        if let Err(e) = r {
            self.error = Some(e);
        }
    }

    /// Flushes the file; the first write error, naming the file.
    pub fn finish(mut self) -> Result<()> {
        let flushed = self.out.flush();
        let written = self
            .error
            .take()
            .map_or(flushed, Err)
            .and_then(|()| std::fs::rename(&self.partial, &self.path));
        written.map_err(|source| {
            let _ = std::fs::remove_file(&self.partial);
            Error::Io {
                path: self.path,
                source,
            }
        })
    }
}

#[derive(Serialize, serde::Deserialize)]
struct SeenRecord {
    arrival: f64,
    frame: u32,
    decision: String,
}

impl Observer for Recorder {
    fn command(&mut self, command: &TickRecord, _pilot: &Pilot) {
        let json = serde_json::to_string(command).unwrap_or_default();
        self.put(Kind::Command, command.time, json.as_bytes());
    }

    fn seen(&mut self, seen: &Seen) {
        let rec = SeenRecord {
            arrival: seen.result.arrival,
            frame: seen.result.frame,
            decision: format!("{:?}", seen.result.decision),
        };
        let json = serde_json::to_string(&rec).unwrap_or_default();
        self.put(Kind::Seen, seen.result.arrival, json.as_bytes());
    }

    fn traffic(&mut self, kind: &'static str, time: f64, bytes: &[u8]) {
        if let Some(k) = Kind::of_traffic(kind) {
            self.put(k, time, bytes);
        }
    }
}

/// Reads a recording whole: its header and records, or an
/// `Error::Recording` naming the file and the offset of the first bad
/// record (and, for the header, the field). For tests and small files;
/// `replay_file` streams.
pub fn read(path: &Path) -> Result<(Header, Vec<Record>)> {
    const MAX_RECORDING: u64 = 2 << 30;
    let len = crate::files::regular_file(path)?;
    if len > MAX_RECORDING {
        return Err(Error::Recording {
            path: path.to_path_buf(),
            reason: format!("{len} bytes: over the 2 GiB a recording read whole may hold"),
        });
    }
    let (header, reader) = RecordReader::open(path)?;
    Ok((header, reader.collect::<Result<Vec<_>>>()?))
}

/// A recording's records read one at a time (memory independent of the
/// file's length), each checked as `read` checks it.
pub struct RecordReader {
    path: PathBuf,
    input: std::io::BufReader<std::fs::File>,
    at: u64,
    pending: Option<Record>,
    failed: bool,
}

impl RecordReader {
    /// Opens a recording: its header, and a reader of every record from the
    /// header's on.
    pub fn open(path: &Path) -> Result<(Header, RecordReader)> {
        crate::files::regular_file(path)?;
        let file = std::fs::File::open(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut reader = RecordReader {
            path: path.to_path_buf(),
            input: std::io::BufReader::new(file),
            at: 0,
            pending: None,
            failed: false,
        };
        let mut magic = [0u8; 8];
        if reader.fill(&mut magic)? < magic.len() || magic != *MAGIC {
            return Err(reader.bad(
                0,
                "not a groundseg flight recording (no GSREC01 magic)".into(),
            ));
        }
        let first = reader.next().transpose()?;
        let header = match &first {
            Some(r) if r.kind == Kind::Header => {
                Header::parse(&r.bytes).map_err(|e| reader.bad(MAGIC.len() as u64, e))?
            }
            _ => {
                return Err(reader.bad(
                    MAGIC.len() as u64,
                    "the first record is not the header".into(),
                ))
            }
        };
        reader.pending = first;
        Ok((header, reader))
    }

    fn bad(&self, at: u64, reason: String) -> Error {
        Error::Recording {
            path: self.path.clone(),
            reason: format!("byte {at}: {reason}"),
        }
    }

    /// Reads as much of `buf` as the file holds; returns the bytes read.
    fn fill(&mut self, buf: &mut [u8]) -> Result<usize> {
        let mut n = 0;
        while n < buf.len() {
            match std::io::Read::read(&mut self.input, &mut buf[n..]) {
                Ok(0) => break,
                Ok(k) => n += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(source) => {
                    return Err(Error::Io {
                        path: self.path.clone(),
                        source,
                    })
                }
            }
        }
        self.at += n as u64;
        Ok(n)
    }

    fn record(&mut self) -> Result<Option<Record>> {
        let start = self.at;
        let mut head = [0u8; 13];
        match self.fill(&mut head)? {
            0 => return Ok(None),
            13 => {}
            _ => return Err(self.bad(start, "a record's head is cut short".into())),
        }
        let kind = *KINDS
            .get(head[0] as usize)
            .ok_or_else(|| self.bad(start, format!("unknown record kind {}", head[0])))?;
        let time = f64::from_le_bytes(head[1..9].try_into().expect("8 bytes"));
        let len = u32::from_le_bytes(head[9..13].try_into().expect("4 bytes")) as usize;
        if !time.is_finite() || len > MAX_RECORD {
            return Err(self.bad(start, format!("time {time} or length {len} out of range")));
        }
        let mut bytes = vec![0u8; len];
        if self.fill(&mut bytes)? < len {
            return Err(self.bad(start, format!("a record of {len} bytes is cut short")));
        }
        Ok(Some(Record { kind, time, bytes }))
    }
}

impl Iterator for RecordReader {
    type Item = Result<Record>;

    fn next(&mut self) -> Option<Result<Record>> {
        if let Some(r) = self.pending.take() {
            return Some(Ok(r));
        }
        if self.failed {
            return None;
        }
        let r = self.record().transpose();
        self.failed = matches!(r, Some(Err(_)));
        r
    }
}

/// How a replay compared with the recording.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ReplayReport {
    /// Ticks replayed.
    pub ticks: u64,
    /// Ticks whose record equals the recorded one.
    pub ticks_equal: u64,
    /// AT datagrams recorded.
    pub at_datagrams: u64,
    /// AT datagrams the replay sent byte for byte alike.
    pub at_equal: u64,
    /// Engine results replayed.
    pub results: u64,
    /// Results with the recorded decision.
    pub results_equal: u64,
    /// The first difference, in words.
    pub first_difference: Option<String>,
}

impl ReplayReport {
    /// Whether the replay equals the recording.
    pub fn identical(&self) -> bool {
        self.ticks == self.ticks_equal
            && self.at_datagrams == self.at_equal
            && self.results == self.results_equal
    }

    fn differ(&mut self, what: String) {
        self.first_difference.get_or_insert(what);
    }

    /// The counts, in one line.
    pub fn counts(&self) -> String {
        format!(
            "replayed {} ticks: {} records equal; {} AT datagrams: {} equal; {} results: {} with the recorded decision",
            self.ticks, self.ticks_equal, self.at_datagrams, self.at_equal, self.results, self.results_equal
        )
    }

    /// Whether it equals the recording, or where it first differs, in one line.
    pub fn outcome(&self) -> String {
        match &self.first_difference {
            None => "the replay equals the recording".to_string(),
            Some(d) => format!("first difference: {d}"),
        }
    }

    /// A replay of no tick compared nothing: an error naming the recording.
    pub fn check_ticks(&self, path: &Path) -> Result<()> {
        if self.ticks == 0 {
            return Err(Error::Recording {
                path: path.to_path_buf(),
                reason: "the recording holds no tick: there is nothing to compare".into(),
            });
        }
        Ok(())
    }
}

/// Replays records held in memory through a fresh station flying with
/// `params` and `vision`.
pub fn replay(records: &[Record], params: PilotParams, vision: Vision) -> Result<ReplayReport> {
    replay_stream(|| Ok(records.iter().cloned().map(Ok)), params, vision)
}

/// Replays a recording file, reading it twice (once for the results it
/// holds, once to replay) one record at a time: memory does not grow with
/// the file's length.
pub fn replay_file(path: &Path, params: PilotParams, vision: Vision) -> Result<ReplayReport> {
    replay_stream(|| Ok(RecordReader::open(path)?.1), params, vision)
}

/// Replays the records `open` yields (it is called twice: the results
/// first, then everything in order) through a fresh station.
pub fn replay_stream<I: Iterator<Item = Result<Record>>>(
    open: impl Fn() -> Result<I>,
    params: PilotParams,
    mut vision: Vision,
) -> Result<ReplayReport> {
    let pilot = Pilot::new(params, vision.columns(), vision.needs_bottom());
    let mut station = Station::new(pilot).map_err(|e| Error::param("station", e.to_string()))?;
    // Front frames are known by PaVE number and arrival (a reconnection
    // restarts the numbers; one read can hold two frames).
    let key = |number: u32, arrival: f64| (number, arrival.to_bits());
    let mut wanted: HashMap<(u32, u64), ()> = HashMap::new();
    for r in open()? {
        let r = r?;
        if r.kind != Kind::Seen {
            continue;
        }
        // The record's time is the arrival, exactly (JSON numbers need not
        // parse back to the same bits).
        if let Ok(s) = serde_json::from_slice::<SeenRecord>(&r.bytes) {
            wanted.insert(key(s.frame, r.time), ());
        }
    }
    // The engine's work happens where the live engine reported it: a front
    // frame is segmented at its result's record, a bottom frame joins the
    // reference at its record, so the reference evolves in the same order.
    let mut fronts: HashMap<(u32, u64), (crate::frame::Frame, super::Stamp)> = HashMap::new();
    let mut bottoms: std::collections::VecDeque<crate::frame::Frame> = Default::default();
    let mut sent: Vec<Vec<u8>> = Vec::new();
    let mut report = ReplayReport::default();
    for r in open()? {
        let r = r?;
        match r.kind {
            Kind::Header => {}
            Kind::Navdata => station.on_navdata(&r.bytes, r.time),
            Kind::Video => {
                for job in station.on_video(&r.bytes, r.time) {
                    match job {
                        Job::Front { frame, stamp } => {
                            let k = key(stamp.number, stamp.arrival);
                            if wanted.contains_key(&k) {
                                fronts.insert(k, (frame, stamp));
                            }
                        }
                        Job::Bottom(b) => bottoms.push_back(b),
                    }
                }
            }
            Kind::VideoConnected => station
                .video_restarted()
                .map_err(|e| Error::param("video", e.to_string()))?,
            Kind::Seen => {
                report.results += 1;
                let rec: SeenRecord = serde_json::from_slice(&r.bytes)
                    .map_err(|e| Error::param("recording", format!("result record: {e}")))?;
                let seen = match fronts.remove(&key(rec.frame, r.time)) {
                    Some((frame, stamp)) => vision.run(Job::Front { frame, stamp })?,
                    None => None,
                };
                match seen {
                    Some(seen) => {
                        let decision = format!("{:?}", seen.result.decision);
                        if decision == rec.decision {
                            report.results_equal += 1;
                        } else {
                            report.differ(format!(
                                "the frame of {:.3} s: {decision}, recorded {}",
                                rec.arrival, rec.decision
                            ));
                        }
                        station.pilot_mut().on_result(seen.result);
                    }
                    None => report.differ(format!(
                        "the frame of {:.3} s was not segmented",
                        rec.arrival
                    )),
                }
            }
            Kind::BottomUsed => {
                if let Some(b) = bottoms.pop_front() {
                    vision.run(Job::Bottom(b))?;
                }
                station.pilot_mut().on_bottom_used();
            }
            Kind::Land => station.pilot_mut().land(),
            Kind::At => {
                report.at_datagrams += 1;
                sent.push(r.bytes);
            }
            Kind::Command => {
                report.ticks += 1;
                let (datagrams, command) = station
                    .tick(r.time)
                    .map_err(|e| Error::param("AT", e.to_string()))?;
                for (k, d) in sent.iter().enumerate() {
                    if datagrams.get(k).is_some_and(|x| x == d) {
                        report.at_equal += 1;
                    } else {
                        report.differ(format!(
                            "the tick of {:.3} s sent {:?}, recorded {:?}",
                            r.time,
                            datagrams
                                .get(k)
                                .map(|x| String::from_utf8_lossy(x).into_owned()),
                            String::from_utf8_lossy(d)
                        ));
                    }
                }
                sent.clear();
                let json = serde_json::to_string(&command).unwrap_or_default();
                if json.as_bytes() == r.bytes.as_slice() {
                    report.ticks_equal += 1;
                } else {
                    report.differ(format!(
                        "the tick of {:.3} s: {json}, recorded {}",
                        r.time,
                        String::from_utf8_lossy(&r.bytes)
                    ));
                }
            }
        }
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::Method;
    use crate::params::Params;

    fn header() -> Header {
        let method = Method::parse("hsv-outlier").unwrap();
        Header::new(method, Params::default(), PilotParams::default())
    }

    fn temp(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("groundseg-record-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join("flight.rec")
    }

    #[test]
    fn a_recording_reads_back_its_header_and_a_bad_header_is_named() {
        let path = temp("header");
        let rec = Recorder::create(&path, &header()).unwrap();
        rec.finish().unwrap();
        let (h, records) = read(&path).unwrap();
        assert_eq!((h, records.len()), (header(), 1));
        let mut bytes = MAGIC.to_vec();
        let text = br#"{"groundseg":"0","params":{},"pilot":{}}"#;
        bytes.push(0);
        bytes.extend(0f64.to_le_bytes());
        bytes.extend((text.len() as u32).to_le_bytes());
        bytes.extend(text);
        std::fs::write(&path, &bytes).unwrap();
        match read(&path) {
            Err(Error::Recording { path: p, reason }) => {
                assert_eq!(p, path);
                assert!(
                    reason.contains("header") && reason.contains("`method`"),
                    "{reason}"
                );
            }
            other => panic!("{other:?}"),
        }
        std::fs::write(&path, &bytes[..bytes.len() - 1]).unwrap();
        let e = read(&path).unwrap_err();
        assert!(
            matches!(e, Error::Recording { .. }) && e.to_string().contains("cut short"),
            "{e}"
        );
        std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
    }

    #[test]
    fn a_recording_may_replace_only_an_earlier_recording_and_no_input() {
        let path = temp("output");
        assert!(check_output(&path, &[]).is_ok());
        let e = check_output(&path, &[path.as_path()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("record"), "{e}");
        std::fs::write(&path, "not a recording").unwrap();
        let e = check_output(&path, &[]).unwrap_err().to_string();
        assert!(e.contains("is not a groundseg recording"), "{e}");
        assert!(Recorder::create(&path, &header()).is_err());
        std::fs::write(&path, MAGIC).unwrap();
        assert!(check_output(&path, &[]).is_ok());
        std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
    }
}

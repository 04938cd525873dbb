//! The ground station: the protocol glue (`Station`: navdata and PaVE in,
//! AT datagrams out, free of I/O and of the clock), the pilot's logic
//! (`pilot`, `steer`), the engine's side (`vision`: a session that turns
//! front frames into decisions), and the network runner (`net`) that
//! drives them all against a drone or the emulator, and the live view
//! (`view`: a web page of the newest frame and command).

pub mod avoidance;
pub mod net;
pub mod pilot;
pub mod record;
pub mod steer;
pub mod view;
pub mod vision;

use crate::drone::at::{AtError, AtSender};
use crate::drone::navdata::{self, SequenceFilter, Verdict};
use crate::drone::pave::{FrameType, PaveParser};
use crate::drone::video::{VideoDecoder, VideoError};
use crate::frame::Frame;
pub use pilot::{
    FlightPhase, FrameUse, FrontResult, LandingCause, Pilot, PilotParams, PilotStats, PlannerKind,
    TickRecord,
};
use serde::Serialize;

/// A decoded frame for the engine.
#[derive(Clone, Debug)]
pub enum Job {
    /// A front frame and where it came from.
    Front {
        /// The frame.
        frame: Frame,
        /// Its times, number and state.
        stamp: Stamp,
    },
    /// A bottom frame for the reference.
    Bottom(Frame),
}

/// Where a front frame came from: its arrival and capture times (station
/// seconds), its PaVE frame number, and whether the decoder concealed
/// part of it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stamp {
    /// Station seconds when it arrived.
    pub arrival: f64,
    /// Station seconds when it was captured, as the capture clock
    /// estimates it from the PaVE timestamp.
    pub captured: f64,
    /// Its PaVE frame number.
    pub number: u32,
    /// Decoded after a lost or damaged frame, before the next intact IDR
    /// (`VideoDecoder`): parts of it may be guesses.
    pub concealed: bool,
}

/// Counts of the links' traffic.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct LinkStats {
    /// Navdata packets used.
    pub navdata: u64,
    /// Navdata packets dropped: bad, stale or repeated.
    pub navdata_dropped: u64,
    /// Video frames decoded.
    pub pictures: u64,
    /// Video frames that failed or were damaged in the stream.
    pub video_errors: u64,
    /// Pictures decoded with concealed areas (`Stamp::concealed`).
    #[serde(default)]
    pub concealed: u64,
    /// AT datagrams sent.
    pub at_datagrams: u64,
}

/// The station's protocol side.
pub struct Station {
    pilot: Pilot,
    filter: SequenceFilter,
    parser: PaveParser,
    decoder: VideoDecoder,
    sender: AtSender,
    stats: LinkStats,
    clock: CaptureClock,
}

/// The drone's capture times on the station's clock. The PaVE timestamp
/// (milliseconds on the drone's clock) differs from the arrival by the
/// clock offset plus the frame's latency; the smallest difference seen is
/// the offset plus the link's shortest latency, so a frame's capture is
/// estimated as its timestamp plus that smallest difference. The estimate
/// ages a frame by its latency beyond the fastest frame's: a slow frame
/// is seen to be old however late its last byte arrives. It never makes
/// a frame older than it is.
#[derive(Clone, Copy, Debug, Default)]
pub struct CaptureClock {
    offset: Option<f64>,
}

impl CaptureClock {
    /// The estimated capture time of a frame with PaVE timestamp
    /// `timestamp_ms` that arrived at `arrival` (station seconds).
    pub fn captured(&mut self, timestamp_ms: u32, arrival: f64) -> f64 {
        let stamp = timestamp_ms as f64 / 1e3;
        let offset = self
            .offset
            .map_or(arrival - stamp, |o| o.min(arrival - stamp));
        self.offset = Some(offset);
        (stamp + offset).min(arrival)
    }
}

impl Station {
    /// A station flying with `pilot`.
    pub fn new(pilot: Pilot) -> Result<Station, VideoError> {
        Ok(Station {
            pilot,
            filter: SequenceFilter::new(),
            parser: PaveParser::new(),
            decoder: VideoDecoder::new()?,
            sender: AtSender::new(),
            stats: LinkStats::default(),
            clock: CaptureClock::default(),
        })
    }

    /// The pilot.
    pub fn pilot(&self) -> &Pilot {
        &self.pilot
    }

    /// The pilot, to ask for a landing or pass results.
    pub fn pilot_mut(&mut self) -> &mut Pilot {
        &mut self.pilot
    }

    /// Traffic counts.
    pub fn stats(&self) -> LinkStats {
        self.stats
    }

    /// Takes one navdata datagram that arrived at `now`.
    pub fn on_navdata(&mut self, datagram: &[u8], now: f64) {
        // A packet that fails to parse, or whose demo option holds a value
        // the drone cannot report (a NaN, an angle past 180 degrees), is
        // dropped whole: the pilot keeps the last good state, and a run of
        // bad packets is silence, which lands the drone after `link_timeout`.
        let Some(packet) = navdata::parse(datagram)
            .ok()
            .filter(|p| !matches!(p.demo(), Some(Err(_))))
        else {
            self.stats.navdata_dropped += 1;
            return;
        };
        match self.filter.judge(packet.sequence) {
            Verdict::Fresh | Verdict::Reset => {
                self.stats.navdata += 1;
                self.pilot.on_navdata(&packet, now);
            }
            Verdict::Stale | Verdict::Repeated => self.stats.navdata_dropped += 1,
        }
    }

    /// A new navdata session (after a handshake): sequence numbers start over.
    pub fn navdata_restarted(&mut self) {
        self.filter.reset();
    }

    /// A new video connection: the stream starts over at an IDR.
    pub fn video_restarted(&mut self) -> Result<(), VideoError> {
        self.parser = PaveParser::new();
        self.decoder = VideoDecoder::new()?;
        self.clock = CaptureClock::default();
        Ok(())
    }

    /// Takes video bytes that arrived at `now`; returns the frames for the engine.
    pub fn on_video(&mut self, bytes: &[u8], now: f64) -> Vec<Job> {
        self.parser.feed(bytes);
        let mut jobs = Vec::new();
        loop {
            let frame = match self.parser.next() {
                Ok(Some(f)) => f,
                Ok(None) => break,
                Err(_) => {
                    self.stats.video_errors += 1;
                    continue;
                }
            };
            let idr = frame.header.frame_type == FrameType::Idr;
            let captured = self.clock.captured(frame.header.timestamp, now);
            let picture = match self.decoder.push(&frame) {
                Ok(Some(p)) => p,
                Ok(None) => continue,
                Err(_) => {
                    self.stats.video_errors += 1;
                    continue;
                }
            };
            self.stats.pictures += 1;
            self.stats.concealed += picture.concealed as u64;
            match self.pilot.classify(idr, now) {
                FrameUse::Front => jobs.push(Job::Front {
                    // The attitude navdata gave last: the camera is fixed
                    // to the body (for the below-horizon floor region).
                    frame: picture.to_frame().taken_at(self.pilot.attitude()),
                    stamp: Stamp {
                        arrival: now,
                        captured,
                        number: picture.frame_number,
                        concealed: picture.concealed,
                    },
                }),
                FrameUse::Bottom => jobs.push(Job::Bottom(picture.to_frame())),
                FrameUse::Discard => {}
            }
        }
        jobs
    }

    /// The AT datagrams of the tick at `now`, and what it decided.
    pub fn tick(&mut self, now: f64) -> Result<(Vec<Vec<u8>>, TickRecord), AtError> {
        let (commands, record) = self.pilot.tick(now);
        let datagrams = self.sender.datagrams(&commands)?;
        self.stats.at_datagrams += datagrams.len() as u64;
        Ok((datagrams, record))
    }
}

#[cfg(test)]
mod tests {
    use super::CaptureClock;

    #[test]
    fn the_capture_clock_ages_a_late_frame_by_its_extra_latency() {
        // The drone's clock reads 500 s more than the station's; frames
        // every 60 ms arrive 50 ms after capture, then one 250 ms after.
        let drone_ms = |station_s: f64| ((station_s + 500.0) * 1e3).round() as u32;
        let mut clock = CaptureClock::default();
        for k in 0..10 {
            let captured = 20.0 + k as f64 * 0.06;
            let got = clock.captured(drone_ms(captured), captured + 0.05);
            assert!(got <= captured + 0.05 + 1e-9, "never after its arrival");
            assert!(
                (got - (captured + 0.05)).abs() < 1e-6,
                "the fastest latency is the reference"
            );
        }
        let captured = 20.6;
        let arrival = captured + 0.25;
        let got = clock.captured(drone_ms(captured), arrival);
        // 200 ms older on arrival than the fastest frames were.
        assert!((arrival - got - 0.2).abs() < 1e-6, "age {}", arrival - got);
        // A new clock (a new video connection) takes its first frame as the reference.
        let mut fresh = CaptureClock::default();
        assert_eq!(fresh.captured(5, 3.0), 3.0);
    }
}

//! A closed-loop flight in real time: the emulator's server and the
//! station in one process, over loopback sockets (`groundseg demo`, the
//! main job), with faults when asked.

use super::log::{FlightLog, Sample};
use crate::drone::Ports;
use crate::emulator::net::{Faults, Server};
use crate::emulator::EmulatorConfig;
use crate::error::{Error, Result};
use crate::eval::report::draw_decision;
use crate::frame::overlay;
use crate::scene::path::Pose;
use crate::scene::room::Room;
use crate::scene::room_source::RoomSource;
use crate::station::net::{fly, LinkConfig, LiveReport, Observer};
use crate::station::vision::{decision_name, Seen, Vision};
use crate::station::{Pilot, PilotParams, TickRecord};
use std::net::{IpAddr, Ipv4Addr};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// What to fly.
#[derive(Clone, Debug)]
pub struct DemoSpec {
    /// The room.
    pub room: Room,
    /// Seed of its textures and the sensor noise.
    pub seed: u64,
    /// Where it starts.
    pub start: Pose,
    /// Seconds of flight before the station lands.
    pub seconds: f64,
    /// Stream size.
    pub size: (u32, u32),
    /// The pilot.
    pub pilot: PilotParams,
    /// Faults on the wire.
    pub faults: Faults,
    /// Ports on 127.0.0.1 (0: free ones).
    pub ports: Ports,
}

impl DemoSpec {
    /// A flight of `seconds` in `source`'s room from its clear start
    /// (`lockstep::clear_start`), at stream size `size`, with the default
    /// pilot, no faults, on free ports.
    pub fn from_source(source: &RoomSource, seconds: f64, size: (u32, u32)) -> Result<DemoSpec> {
        let (room, seed) = source.load()?;
        let start = super::lockstep::clear_start(&room)?;
        Ok(DemoSpec {
            room,
            seed,
            start,
            seconds,
            size,
            pilot: PilotParams::default(),
            faults: Faults::default(),
            ports: Ports::from_base(0),
        })
    }
}

/// Prints the steering once a second and keeps an overlay frame a second.
pub struct Printer {
    /// Print lines to stdout.
    pub print: bool,
    columns: u32,
    last_print: f64,
    last_frame: f64,
    /// Overlay frames kept: (seconds, picture).
    pub frames: Vec<(f64, image::RgbImage)>,
    pending: Option<Seen>,
}

impl Printer {
    /// A printer for masks split into `columns`.
    pub fn new(print: bool, columns: u32) -> Printer {
        Printer {
            print,
            columns,
            last_print: f64::NEG_INFINITY,
            last_frame: f64::NEG_INFINITY,
            frames: Vec::new(),
            pending: None,
        }
    }

    /// Takes a tick's command (and the result that arrived before it),
    /// with the pilot after it.
    pub fn on_command(&mut self, c: &TickRecord, pilot: &Pilot) {
        let (battery, altitude) = (pilot.battery(), pilot.motion().altitude);
        if let Some(seen) = self.pending.take() {
            if c.time - self.last_frame >= 1.0 {
                self.last_frame = c.time;
                let mut img = overlay(&seen.frame, &seen.mask);
                let decision = c.decision.unwrap_or(seen.result.decision);
                draw_decision(&mut img, decision, self.columns, [255, 230, 0]);
                if let Some(a) = pilot.avoidance() {
                    img = a.beside(&img);
                }
                self.frames.push((c.time, img));
            }
        }
        if self.print && c.time - self.last_print >= 1.0 {
            self.last_print = c.time;
            let stick = c.stick.map_or("hover".to_string(), |s| {
                format!("pitch {:+.2} yaw {:+.2}", s.pitch, s.yaw)
            });
            println!(
                "{:6.1} s  {:<10} {:<6} {:<22} frame age {:>6}  battery {:>3}  altitude {:.2} m{}",
                c.time,
                c.phase,
                decision_name(c.decision, self.columns),
                stick,
                c.frame_age
                    .map_or("-".into(), |a| format!("{:.0} ms", a * 1e3)),
                battery.map_or("-".into(), |b| format!("{b}%")),
                altitude,
                c.reason.map_or(String::new(), |r| format!("  ({r})"))
            );
        }
    }

    /// Takes a front result.
    pub fn on_seen(&mut self, seen: &Seen) {
        self.pending = Some(seen.clone());
    }
}

impl Observer for Printer {
    fn command(&mut self, command: &TickRecord, pilot: &Pilot) {
        self.on_command(command, pilot);
    }
    fn seen(&mut self, seen: &Seen) {
        self.on_seen(seen);
    }
}

/// Flies `spec` in real time with `vision`; `observer` is told of every
/// tick (a `Printer` prints and keeps frames). Ctrl-C sets `stop` (the
/// station lands).
pub fn demo(
    spec: &DemoSpec,
    vision: Vision,
    stop: Arc<AtomicBool>,
    observer: &mut dyn Observer,
) -> Result<(FlightLog, LiveReport)> {
    let mut config = EmulatorConfig::new(spec.room.clone(), spec.seed, spec.start);
    config.size = spec.size;
    let localhost = IpAddr::V4(Ipv4Addr::LOCALHOST);
    let server = Server::start(config, localhost, spec.ports, spec.faults.clone())
        .map_err(|e| Error::param("emulator", format!("cannot start on 127.0.0.1: {e}")))?;
    let link = LinkConfig::new(localhost, server.ports);
    let flown = fly(
        &link,
        spec.pilot.clone(),
        vision,
        Some(spec.seconds),
        stop,
        observer,
    );
    let finished = server
        .stop()
        .map_err(|e| Error::param("emulator", e.to_string()))?;
    let report = flown?;
    let mut log = FlightLog::new(spec.room.clone(), spec.start);
    log.samples = finished
        .samples
        .iter()
        .map(|&(time, position, yaw_deg)| Sample {
            time,
            position,
            yaw_deg,
        })
        .collect();
    log.commands = report.commands.clone();
    log.processed = report.processed;
    log.dropped = report.dropped;
    let wall = log.samples.last().map_or(0.0, |s| s.time);
    log.finish(
        &finished.emulator,
        report.pilot,
        report.link,
        spec.pilot.fresh,
        wall,
    );
    Ok((log, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_demo_spec_flies_the_source_room_from_its_clear_start() {
        let spec = DemoSpec::from_source(&RoomSource::Seed(3), 5.0, (320, 180)).unwrap();
        let room = Room::from_seed(3);
        assert_eq!(spec.start, crate::flight::clear_start(&room).unwrap());
        assert_eq!((spec.room, spec.seed, spec.seconds), (room, 3, 5.0));
        assert_eq!(
            (spec.ports, spec.pilot),
            (Ports::from_base(0), PilotParams::default())
        );
        let missing = RoomSource::File("no-such-room.toml".into());
        let e = DemoSpec::from_source(&missing, 5.0, (320, 180)).unwrap_err();
        assert!(e.to_string().contains("no-such-room.toml"), "{e}");
    }
}

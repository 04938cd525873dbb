//! A closed-loop flight in lock-step virtual time: the emulator and the
//! station in one thread, exchanging the protocol's bytes (AT datagrams,
//! navdata datagrams, PaVE frames) tick by tick. The emulator advances only
//! after the station's commands for the tick, so a flight is a function of
//! its spec: the same seed gives the same trajectory on any machine, at
//! whatever speed the machine allows.
//!
//! The engine's latency is modelled, not measured: a front frame's result
//! reaches the pilot `engine_latency` seconds after the frame arrived, and
//! frames that arrive while the engine is busy are dropped, as the live
//! station drops them.

use super::log::{FlightLog, Sample};
use crate::drone::pave;
use crate::emulator::{Emulator, EmulatorConfig, Phase};
use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::methods::Method;
use crate::scene::geometry::Body;
use crate::scene::path::Pose;
use crate::scene::room::Room;
use crate::station::vision::{Seen, Vision};
use crate::station::{Job, Pilot, PilotParams, Station, TickRecord};

/// What to fly.
#[derive(Clone, Debug)]
pub struct FlightSpec {
    /// The room.
    pub room: Room,
    /// Seed of the textures and the sensor noise.
    pub seed: u64,
    /// Where it starts.
    pub start: Pose,
    /// Seconds of flight before the station lands.
    pub seconds: f64,
    /// Stream size.
    pub size: (u32, u32),
    /// Seconds from a front frame's arrival to its result.
    pub engine_latency: f64,
    /// The pilot.
    pub pilot: PilotParams,
}

/// A start pose in a room: near the south wall, looking north, where the
/// body has half a metre of room around it (None if nowhere along the wall).
pub fn start_pose(room: &Room) -> Option<Pose> {
    let world = crate::scene::geometry::World::new(room);
    let [w, d, _] = room.size;
    let mut xs: Vec<f64> = (0..=20).map(|i| w * i as f64 / 20.0).collect();
    xs.sort_by(|a, b| (a - w / 2.0).abs().total_cmp(&(b - w / 2.0).abs()));
    for y in [1.0, 1.5, 0.8, 2.0] {
        for &x in &xs {
            let clear = Body {
                centre: [x, y, 0.8],
                yaw_deg: 0.0,
                half_side: 0.76,
                half_height: 0.7,
            };
            if y < d && world.contact(&clear).is_none() {
                return Some(Pose {
                    x,
                    y,
                    height: 0.8,
                    yaw_deg: 0.0,
                });
            }
        }
    }
    None
}

/// The start pose of a room (`start_pose`), or an error saying there is none.
pub fn clear_start(room: &Room) -> Result<Pose> {
    start_pose(room).ok_or_else(|| Error::param("room", "no clear start near the south wall"))
}

/// Flies a spec with `method` on `engine`; `seen` gets each front result
/// and the command of the tick it arrived in (for overlay frames).
pub fn fly(
    spec: &FlightSpec,
    engine: Engine,
    method: Method,
    mut seen: impl FnMut(&Seen, &TickRecord),
) -> Result<FlightLog> {
    let wall = std::time::Instant::now();
    let mut config = EmulatorConfig::new(spec.room.clone(), spec.seed, spec.start);
    config.size = spec.size;
    let tick = config.tick;
    let mut emulator =
        Emulator::new(config).map_err(|e| Error::param("emulator", e.to_string()))?;
    let mut vision = Vision::new(engine, method);
    let pilot = Pilot::new(spec.pilot.clone(), vision.columns(), vision.needs_bottom());
    let mut station = Station::new(pilot).map_err(|e| Error::param("station", e.to_string()))?;
    let mut log = FlightLog::new(spec.room.clone(), spec.start);
    let mut busy_until = f64::NEG_INFINITY;
    let mut pending: Vec<(f64, Seen)> = Vec::new();
    let mut last_seen: Option<Seen> = None;
    let mut landing_since: Option<f64> = None;
    let mut k: u64 = 0;
    loop {
        let now = k as f64 * tick;
        // Results due now reach the pilot before this tick's commands.
        pending.sort_by(|a, b| a.0.total_cmp(&b.0));
        while pending.first().is_some_and(|(due, _)| *due <= now + 1e-9) {
            let (_, s) = pending.remove(0);
            station.pilot_mut().on_result(s.result);
            last_seen = Some(s);
        }
        if now >= spec.seconds && landing_since.is_none() {
            station.pilot_mut().land();
            landing_since = Some(now);
        }
        let (datagrams, command) = station
            .tick(now)
            .map_err(|e| Error::param("AT", e.to_string()))?;
        if let Some(s) = last_seen.take() {
            seen(&s, &command);
        }
        for d in &datagrams {
            emulator.receive(d);
        }
        log.command(command);
        let out = emulator
            .tick()
            .map_err(|e| Error::param("emulator", e.to_string()))?;
        k += 1;
        let arrival = k as f64 * tick;
        if let Some(n) = out.navdata {
            station.on_navdata(&n, arrival);
        }
        if let Some(v) = out.video {
            let bytes = pave::encode(&v.pave.header, &v.pave.payload);
            for job in station.on_video(&bytes, arrival) {
                match job {
                    Job::Bottom(_) => {
                        vision.run(job)?;
                        station.pilot_mut().on_bottom_used();
                    }
                    Job::Front { .. } if arrival < busy_until => log.dropped += 1,
                    Job::Front { .. } => {
                        if let Some(s) = vision.run(job)? {
                            busy_until = arrival + spec.engine_latency;
                            log.processed += 1;
                            pending.push((busy_until, s));
                        }
                    }
                }
            }
        }
        let q = emulator.quad();
        log.sample(Sample {
            time: emulator.time(),
            position: q.position,
            yaw_deg: q.yaw_deg,
        });
        let landed = q.phase == Phase::Landed && landing_since.is_some();
        if landed || landing_since.is_some_and(|t| now - t > 8.0) {
            break;
        }
    }
    log.finish(
        &emulator,
        station.pilot().stats(),
        station.stats(),
        spec.pilot.fresh,
        wall.elapsed().as_secs_f64(),
    );
    Ok(log)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_room_too_small_for_the_body_has_no_clear_start() {
        let room = Room::from_seed(3);
        let start = clear_start(&room).unwrap();
        assert_eq!(Some(start), start_pose(&room));
        let mut cell = room;
        cell.obstacles.clear();
        cell.size = [1.0, 1.0, 2.8];
        let e = clear_start(&cell).unwrap_err().to_string();
        assert!(e.contains("room") && e.contains("no clear start"), "{e}");
    }
}

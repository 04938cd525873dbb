//! A closed-loop flight in lock-step virtual time: the emulator and the
//! station in one thread, exchanging the protocol's bytes (AT datagrams,
//! navdata datagrams, PaVE frames) tick by tick. The emulator advances only
//! after the station's commands for the tick, so a flight is a function of
//! its spec: the same seed gives the same trajectory on any machine, at
//! whatever speed the machine allows.
//!
//! Between them sits the link model (`emulator::link`): video frames
//! arrive 50 to 300 ms after capture, in order, some lost in bursts;
//! navdata carries sensor noise, bias and drift. A front frame's result
//! reaches the pilot the engine's latency after the frame arrived (a
//! constant or the engine's measured times, `latency`), and frames that
//! arrive while the engine is busy are dropped, as the live station drops
//! them. With `Eyes::Truth` the pilot flies on the renderer's own label of
//! each frame (the oracle), carried beside the frame, so that a suite
//! tells what perception misses from what the pilot does wrong.

use super::cause::{classify, Glimpse, LOOK_BACK};
use super::latency::EngineLatency;
use super::log::{FlightLog, Sample};
use crate::drone::pave;
use crate::emulator::link::{SensorNoise, VideoLink};
use crate::emulator::{Camera, Emulator, EmulatorConfig, Phase, SentFrame};
use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::methods::Method;
use crate::params::NavParams;
use crate::scene::geometry::Body;
use crate::scene::path::Pose;
use crate::scene::room::Room;
use crate::station::vision::{seen as seen_of, Seen, Vision};
use crate::station::{FlightPhase, Job, Pilot, PilotParams, Station, TickRecord};
use std::collections::{HashMap, VecDeque};

/// Clearance under which the drone passed close to something, metres.
pub const NEAR_MISS: f64 = 0.25;

/// What the station sees with.
#[allow(clippy::large_enum_variant)] // one a flight: its size does not matter
pub enum Eyes {
    /// A method on an engine.
    Engine(Engine, Method),
    /// The renderer's label of each frame, judged by this navigation rule.
    Truth(NavParams),
}

/// The link between the emulated drone and the station.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct LinkModel {
    /// The video link (None: every frame arrives as it is captured).
    pub video: Option<VideoLink>,
    /// The navdata sensors (None: exact).
    pub sensors: Option<SensorNoise>,
}

impl LinkModel {
    /// The link as Wi-Fi gives it, with the drone's sensors (the defaults of docs/SPEC.md).
    pub fn wifi() -> LinkModel {
        LinkModel {
            video: Some(VideoLink::default()),
            sensors: Some(SensorNoise::default()),
        }
    }
}

/// What to fly.
#[derive(Clone, Debug)]
pub struct FlightSpec {
    /// The room.
    pub room: Room,
    /// Seed of the textures, the sensor noise and the link.
    pub seed: u64,
    /// Where it starts.
    pub start: Pose,
    /// Seconds of flight before the station lands.
    pub seconds: f64,
    /// Stream size.
    pub size: (u32, u32),
    /// The engine's time per front frame.
    pub engine_latency: EngineLatency,
    /// The link.
    pub link: LinkModel,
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
                    attitude: Default::default(),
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

/// Flies a spec with `eyes`; `seen` gets each front result and the
/// command of the tick it arrived in (for overlay frames).
pub fn fly(
    spec: &FlightSpec,
    eyes: Eyes,
    mut seen: impl FnMut(&Seen, &TickRecord),
) -> Result<FlightLog> {
    let wall = std::time::Instant::now();
    let mut config = EmulatorConfig::new(spec.room.clone(), spec.seed, spec.start);
    config.size = spec.size;
    config.link = spec.link.video.clone();
    config.sensors = spec.link.sensors.clone();
    config.labels = matches!(eyes, Eyes::Truth(_));
    let tick = config.tick;
    let half_side = config.model.half_side;
    let mut emulator =
        Emulator::new(config).map_err(|e| Error::param("emulator", e.to_string()))?;
    let (mut vision, columns, needs_bottom) = match eyes {
        Eyes::Engine(engine, method) => {
            let v = Vision::new(engine, method);
            let (c, b) = (v.columns(), v.needs_bottom());
            (Ok(v), c, b)
        }
        Eyes::Truth(nav) => {
            let c = nav.columns;
            (Err(nav), c, false)
        }
    };
    let pilot = Pilot::new(spec.pilot.clone(), columns, needs_bottom);
    let mut station = Station::new(pilot).map_err(|e| Error::param("station", e.to_string()))?;
    let mut log = FlightLog::new(spec.room.clone(), spec.start);
    let mut busy_until = f64::NEG_INFINITY;
    let mut pending: Vec<(f64, Seen, Glimpse)> = Vec::new();
    let mut in_flight: VecDeque<SentFrame> = VecDeque::new();
    // Each front frame's capture pose and label, by PaVE number, until used.
    let mut sent: HashMap<u32, (Pose, Option<Vec<u8>>)> = HashMap::new();
    let mut glimpses: VecDeque<Glimpse> = VecDeque::new();
    let mut last_seen: Option<Seen> = None;
    let mut landing_since: Option<f64> = None;
    let mut last_refresh: Option<f64> = None;
    let mut near = NearMisses::default();
    let mut k: u64 = 0;
    loop {
        let now = k as f64 * tick;
        // Results due now reach the pilot before this tick's commands.
        pending.sort_by(|a, b| a.0.total_cmp(&b.0));
        while pending
            .first()
            .is_some_and(|(due, _, _)| *due <= now + 1e-9)
        {
            let (_, s, g) = pending.remove(0);
            log.capture_latencies.push(now - g.captured);
            station.pilot_mut().on_result(s.result);
            glimpses.push_back(g);
            last_seen = Some(s);
        }
        while glimpses
            .front()
            .is_some_and(|g| now - g.captured > LOOK_BACK + 1.0)
        {
            glimpses.pop_front();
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
        if !matches!(
            station.pilot().phase(),
            FlightPhase::Flying | FlightPhase::Landing | FlightPhase::Landed
        ) && emulator.quad().phase == Phase::Flying
        {
            last_refresh = Some(now);
        }
        for d in &datagrams {
            emulator.receive(d);
        }
        log.command(command);
        let collisions_before = emulator.quad().collisions.len();
        let out = emulator
            .tick()
            .map_err(|e| Error::param("emulator", e.to_string()))?;
        k += 1;
        let t = k as f64 * tick;
        for c in &emulator.quad().collisions[collisions_before..] {
            let g = glimpses.make_contiguous();
            let cause = classify(c, emulator.world(), half_side, g, last_refresh);
            log.causes.push(cause);
        }
        near.observe(&emulator, t);
        if let Some(n) = out.navdata {
            station.on_navdata(&n, t);
        }
        if let Some(v) = out.video {
            if v.camera == Camera::Front {
                let pose = emulator.quad().pose();
                sent.insert(v.pave.header.frame_number, (pose, v.label.clone()));
            }
            in_flight.push_back(v);
        }
        // Frames whose last byte is in by now reach the station, in order.
        while in_flight.front().is_some_and(|v| v.arrival <= t + 1e-9) {
            let v = in_flight.pop_front().expect("a frame in flight");
            let arrival = v.arrival;
            let bytes = pave::encode(&v.pave.header, &v.pave.payload);
            for job in station.on_video(&bytes, arrival) {
                match job {
                    Job::Bottom(_) => {
                        if let Ok(vision) = vision.as_mut() {
                            vision.run(job)?;
                        }
                        station.pilot_mut().on_bottom_used();
                    }
                    Job::Front { stamp, .. } if arrival < busy_until => {
                        sent.remove(&stamp.number);
                        log.dropped += 1;
                    }
                    Job::Front { frame, stamp } => {
                        let number = stamp.number;
                        let Some((pose, label)) = sent.remove(&number) else {
                            continue;
                        };
                        let result = match vision.as_mut() {
                            Ok(vision) => vision.run(Job::Front { frame, stamp })?,
                            Err(nav) => label.map(|mask| seen_of(frame, mask, stamp, 0.0, nav)),
                        };
                        if let Some(s) = result {
                            busy_until = arrival + spec.engine_latency.of(spec.seed, number);
                            log.processed += 1;
                            let g = Glimpse {
                                captured: v.time,
                                pose,
                                mask: s.mask.clone(),
                                size: spec.size,
                            };
                            pending.push((busy_until, s, g));
                        }
                    }
                }
            }
        }
        // Frames that never reached the engine (damaged, or not front) are forgotten.
        if let Some(newest) = sent.keys().max().copied() {
            sent.retain(|n, _| newest - n < 64);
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
    log.near_misses = near.count;
    log.frames_lost = emulator.frames_lost();
    log.finish(
        &emulator,
        station.pilot().stats(),
        station.stats(),
        spec.pilot.fresh,
        wall.elapsed().as_secs_f64(),
    );
    Ok(log)
}

/// Passes closer than `NEAR_MISS` to anything that did not end in a
/// collision, one a pass: a pass starts when the clearance falls under
/// the bound and ends a second after it rises above it again.
#[derive(Default)]
struct NearMisses {
    count: u64,
    close_since: Option<f64>,
    clear_since: Option<f64>,
    collided: bool,
    collisions: usize,
}

impl NearMisses {
    fn observe(&mut self, emulator: &Emulator, t: f64) {
        let q = emulator.quad();
        if q.collisions.len() > self.collisions {
            self.collisions = q.collisions.len();
            self.collided = true;
        }
        if q.phase != Phase::Flying {
            return;
        }
        let mut body = q.body_at(q.position);
        body.half_side += NEAR_MISS;
        let close = emulator.world().contact(&body).is_some();
        match (close, self.close_since) {
            (true, None) => {
                self.close_since = Some(t);
                self.clear_since = None;
                self.collided = false;
            }
            (true, Some(_)) => self.clear_since = None,
            (false, Some(_)) => {
                let since = *self.clear_since.get_or_insert(t);
                if t - since >= 1.0 {
                    if !self.collided {
                        self.count += 1;
                    }
                    self.close_since = None;
                    self.clear_since = None;
                }
            }
            (false, None) => {}
        }
    }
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

//! What a flight leaves: the trajectory, the commands, the frames and the
//! summary (docs/SPEC.md, "The closed-loop measure"); the summary as the
//! flying commands print it, and the check that a flight measured anything.

use super::cause::Cause;
use crate::emulator::{Collision, Emulator};
use crate::error::{Error, Result};
use crate::scene::geometry::Contact;
use crate::scene::path::Pose;
use crate::scene::room::Room;
use crate::station::{LinkStats, PilotStats, TickRecord};
use serde::Serialize;

/// Where the drone was after a tick.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Sample {
    /// Emulator seconds.
    pub time: f64,
    /// x, y, height, metres.
    pub position: [f64; 3],
    /// Heading, degrees.
    pub yaw_deg: f64,
}

/// A collision for the report.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct CollisionRecord {
    /// Seconds.
    pub time: f64,
    /// What was hit: `wall N`, `E wall` or the obstacle's kind and index.
    pub what: String,
    /// x, y, metres.
    pub at: [f64; 2],
    /// Horizontal speed, m/s.
    pub speed: f64,
    /// The kind of what was hit: `wall` or the obstacle's kind.
    pub kind: String,
    /// Why it happened (lock-step flights only: docs/SPEC.md, "Collision causes").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cause: Option<Cause>,
}

/// The figures of one flight.
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Summary {
    /// Seconds in the air.
    pub flight_time: f64,
    /// Metres flown.
    pub distance: f64,
    /// Mean speed in the air, m/s.
    pub mean_speed: f64,
    /// Collisions.
    pub collisions: usize,
    /// Seconds from the start to the first collision.
    pub first_collision: Option<f64>,
    /// Bottom reference refreshes.
    pub refreshes: u32,
    /// Times the station found the drone blocked and backed off.
    pub escapes: u32,
    /// Front frames the emulator sent.
    pub front_frames: u64,
    /// Bottom frames the emulator sent.
    pub bottom_frames: u64,
    /// Front frames the engine segmented.
    pub processed: u64,
    /// Front frames dropped because the engine was busy.
    pub dropped: u64,
    /// Segmented frames per second of flight.
    pub fps: f64,
    /// Frame arrival to the first command it steered, seconds: median.
    pub latency_p50: Option<f64>,
    /// ... 99th percentile.
    pub latency_p99: Option<f64>,
    /// Ticks (30 ms) steered by a decision.
    pub steered_ticks: u64,
    /// Ticks that hovered because the newest result was stale.
    pub stale_ticks: u64,
    /// Forward commands sent from a frame older than the freshness bound (must be 0).
    pub stale_forward: u64,
    /// Decisions steered by: left/ahead/right (for 3 columns) and stop, as tick counts.
    pub decisions: Vec<(String, u64)>,
    /// Forward commands the emulator received and obeyed.
    pub forward_commands: u64,
    /// Seconds of wall clock the flight took.
    pub wall_seconds: f64,
    /// Link counters.
    pub link: LinkStats,
    /// Passes closer than 0.25 m to something that did not end in a collision.
    pub near_misses: u64,
    /// Share of the time in the air spent stopped (under 0.05 m/s, not turning).
    pub stopped_share: f64,
    /// Share of the time in the air spent turning in place (under 0.05 m/s, over 10 degrees/s).
    pub turning_share: f64,
    /// Video frames the link lost.
    pub frames_lost: u64,
    /// Capture of a frame to the first tick its result steered, seconds: median (lock-step flights).
    pub capture_to_command_p50: Option<f64>,
    /// ... 99th percentile.
    pub capture_to_command_p99: Option<f64>,
}

/// A flight's record.
#[derive(Clone, Debug, Serialize)]
pub struct FlightLog {
    /// The room.
    #[serde(skip)]
    pub room: Room,
    /// The start.
    #[serde(skip)]
    pub start: Pose,
    /// The trajectory, one sample a tick.
    pub samples: Vec<Sample>,
    /// Every tick's command record.
    pub commands: Vec<TickRecord>,
    /// Every collision.
    pub collisions: Vec<CollisionRecord>,
    /// Front frames segmented.
    pub processed: u64,
    /// Front frames dropped (engine busy).
    pub dropped: u64,
    /// Each collision's cause, in order (lock-step flights).
    pub causes: Vec<Cause>,
    /// Near misses (lock-step flights).
    pub near_misses: u64,
    /// Video frames the link lost.
    pub frames_lost: u64,
    /// Capture to the tick a result reached the pilot, seconds, per result (lock-step flights).
    pub capture_latencies: Vec<f64>,
    /// The summary, after `finish`.
    pub summary: Summary,
}

fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    Some(sorted[i])
}

/// The kind of what a contact touched: `wall` or the obstacle's kind.
pub fn contact_kind(room: &Room, contact: Contact) -> String {
    match contact {
        Contact::Wall(_) => "wall".into(),
        Contact::Obstacle(i) => room.obstacles.get(i).map_or("obstacle".into(), |o| {
            format!("{:?}", o.kind).to_lowercase()
        }),
    }
}

/// Names a contact for the report.
pub fn contact_name(room: &Room, contact: Contact) -> String {
    match contact {
        Contact::Wall(k) => format!("{} wall", ["north", "east", "south", "west"][k.min(3)]),
        Contact::Obstacle(i) => match room.obstacles.get(i) {
            Some(o) => format!("{:?} {i}", o.kind).to_lowercase(),
            None => format!("obstacle {i}"),
        },
    }
}

impl FlightLog {
    /// An empty log.
    pub fn new(room: Room, start: Pose) -> FlightLog {
        FlightLog {
            room,
            start,
            samples: Vec::new(),
            commands: Vec::new(),
            collisions: Vec::new(),
            processed: 0,
            dropped: 0,
            causes: Vec::new(),
            near_misses: 0,
            frames_lost: 0,
            capture_latencies: Vec::new(),
            summary: Summary::default(),
        }
    }

    /// Records a tick's command.
    pub fn command(&mut self, c: TickRecord) {
        self.commands.push(c);
    }

    /// Records where the drone is.
    pub fn sample(&mut self, s: Sample) {
        self.samples.push(s);
    }

    /// Computes the summary from the log, the emulator's truth and the station's counters.
    pub fn finish(
        &mut self,
        emulator: &Emulator,
        pilot: PilotStats,
        link: LinkStats,
        fresh: f64,
        wall: f64,
    ) {
        let q = emulator.quad();
        self.collisions = q
            .collisions
            .iter()
            .enumerate()
            .map(|(i, c): (usize, &Collision)| {
                // Walkers are obstacles after the room's own, where they were then.
                let scene = self.room.at(c.time);
                CollisionRecord {
                    time: c.time,
                    what: contact_name(&scene, c.contact),
                    at: c.at,
                    speed: c.speed,
                    kind: contact_kind(&scene, c.contact),
                    cause: self.causes.get(i).copied(),
                }
            })
            .collect();
        let tick = emulator.config().tick;
        let airborne = self.samples.iter().filter(|s| s.position[2] > 0.01).count() as f64 * tick;
        let mut latencies = Vec::new();
        let mut last_arrival = None;
        let mut decisions: Vec<(String, u64)> = Vec::new();
        for c in &self.commands {
            if let (Some(d), Some(age)) = (c.decision, c.frame_age) {
                let arrival = ((c.time - age) * 1e6).round() as i64;
                if last_arrival != Some(arrival) {
                    latencies.push(age);
                    last_arrival = Some(arrival);
                }
                let name = d.name(3);
                match decisions.iter_mut().find(|(n, _)| *n == name) {
                    Some((_, k)) => *k += 1,
                    None => decisions.push((name, 1)),
                }
            }
        }
        latencies.sort_by(f64::total_cmp);
        let mut from_capture = self.capture_latencies.clone();
        from_capture.sort_by(f64::total_cmp);
        let (stopped, turning) = self.still_shares(tick);
        let forward_commands = emulator.counts().forward_obeyed;
        self.summary = Summary {
            flight_time: airborne,
            distance: q.distance,
            mean_speed: if airborne > 0.0 {
                q.distance / airborne
            } else {
                0.0
            },
            collisions: self.collisions.len(),
            first_collision: self.collisions.first().map(|c| c.time),
            refreshes: pilot.refreshes,
            escapes: pilot.escapes,
            front_frames: emulator.frames_by_camera()[0],
            bottom_frames: emulator.frames_by_camera()[1],
            processed: self.processed,
            dropped: self.dropped,
            fps: if airborne > 0.0 {
                self.processed as f64 / airborne
            } else {
                0.0
            },
            latency_p50: percentile(&latencies, 0.5),
            latency_p99: percentile(&latencies, 0.99),
            steered_ticks: pilot.steered_ticks,
            stale_ticks: pilot.stale_ticks,
            stale_forward: self.stale_forward(fresh),
            decisions,
            forward_commands,
            wall_seconds: wall,
            link,
            near_misses: self.near_misses,
            stopped_share: stopped,
            turning_share: turning,
            frames_lost: self.frames_lost,
            capture_to_command_p50: percentile(&from_capture, 0.5),
            capture_to_command_p99: percentile(&from_capture, 0.99),
        };
    }

    /// The shares of the airborne samples spent stopped and turning in place.
    fn still_shares(&self, tick: f64) -> (f64, f64) {
        let (mut air, mut stopped, mut turning) = (0u64, 0u64, 0u64);
        for w in self.samples.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            if b.position[2] <= 0.01 {
                continue;
            }
            air += 1;
            let dt = (b.time - a.time).max(tick * 1e-3);
            let speed = (b.position[0] - a.position[0]).hypot(b.position[1] - a.position[1]) / dt;
            let turn = ((b.yaw_deg - a.yaw_deg + 540.0).rem_euclid(360.0) - 180.0).abs() / dt;
            if speed < 0.05 {
                if turn > 10.0 {
                    turning += 1;
                } else {
                    stopped += 1;
                }
            }
        }
        let share = |n: u64| if air > 0 { n as f64 / air as f64 } else { 0.0 };
        (share(stopped), share(turning))
    }

    /// Forward commands from a frame older than `fresh` seconds.
    pub fn stale_forward(&self, fresh: f64) -> u64 {
        self.commands
            .iter()
            .filter(|c| c.forward() && c.frame_age.is_none_or(|a| a > fresh + 1e-9))
            .count() as u64
    }
}

/// A flight's summary as `demo` prints it: a `summary:` line, then one
/// line a figure (and one a collision), each ending in a newline.
pub fn summary_text(log: &FlightLog) -> String {
    use std::fmt::Write as _;
    let s = &log.summary;
    let ms = |v: Option<f64>| v.map_or("-".into(), |v| format!("{:.0} ms", v * 1e3));
    let mut t = String::from("summary:\n");
    let _ = writeln!(t, "  in the air        {:.1} s", s.flight_time);
    let _ = writeln!(
        t,
        "  distance flown    {:.2} m (mean {:.2} m/s)",
        s.distance, s.mean_speed
    );
    let _ = writeln!(
        t,
        "  collisions        {}{}",
        s.collisions,
        s.first_collision
            .map_or(String::new(), |t| format!(" (first at {t:.1} s)"))
    );
    for c in &log.collisions {
        let _ = writeln!(
            t,
            "    {:6.1} s  {} at ({:.2}, {:.2}) m, {:.2} m/s",
            c.time, c.what, c.at[0], c.at[1], c.speed
        );
    }
    let _ = writeln!(
        t,
        "  frames            {} segmented, {} dropped, {:.1} per second",
        s.processed, s.dropped, s.fps
    );
    let _ = writeln!(
        t,
        "  frame to command  p50 {}, p99 {}",
        ms(s.latency_p50),
        ms(s.latency_p99)
    );
    let _ = writeln!(t, "  bottom refreshes  {}", s.refreshes);
    let _ = writeln!(
        t,
        "  stale forward     {} (forward commands from a frame older than the bound)",
        s.stale_forward
    );
    t
}

/// A flight (or set of flights, `what`) that segmented no front frame
/// measured nothing of the vision: `Error::NothingMeasured`, saying so.
pub fn check_segmented(processed: u64, what: &str) -> Result<()> {
    if processed == 0 {
        return Err(Error::NothingMeasured(format!(
            "{what} segmented no front frame (too short, or no bottom reference was taken): it measured nothing of the vision"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log() -> FlightLog {
        let room = Room::from_seed(1);
        let start = Pose {
            x: 1.0,
            y: 1.0,
            height: 0.8,
            yaw_deg: 0.0,
            attitude: Default::default(),
        };
        let mut log = FlightLog::new(room, start);
        log.summary = Summary {
            flight_time: 12.34,
            distance: 3.456,
            mean_speed: 0.28,
            collisions: 1,
            first_collision: Some(7.31),
            processed: 90,
            dropped: 4,
            fps: 7.29,
            latency_p50: Some(0.0904),
            latency_p99: None,
            refreshes: 2,
            ..Summary::default()
        };
        log.collisions.push(CollisionRecord {
            time: 7.31,
            what: "table 0".into(),
            at: [1.5, 2.25],
            speed: 0.4,
            kind: "table".into(),
            cause: None,
        });
        log
    }

    #[test]
    fn the_summary_reads_line_by_line() {
        let text = summary_text(&log());
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines,
            [
                "summary:",
                "  in the air        12.3 s",
                "  distance flown    3.46 m (mean 0.28 m/s)",
                "  collisions        1 (first at 7.3 s)",
                "       7.3 s  table 0 at (1.50, 2.25) m, 0.40 m/s",
                "  frames            90 segmented, 4 dropped, 7.3 per second",
                "  frame to command  p50 90 ms, p99 -",
                "  bottom refreshes  2",
                "  stale forward     0 (forward commands from a frame older than the bound)",
            ]
        );
        assert!(text.ends_with('\n'));
        let mut calm = log();
        calm.collisions.clear();
        calm.summary.collisions = 0;
        calm.summary.first_collision = None;
        assert!(summary_text(&calm).contains("  collisions        0\n  frames"));
    }

    #[test]
    fn a_flight_that_segmented_nothing_measured_nothing() {
        assert!(check_segmented(1, "the flight").is_ok());
        match check_segmented(0, "the flight") {
            Err(Error::NothingMeasured(m)) => {
                assert!(m.starts_with("the flight segmented no front frame"), "{m}")
            }
            other => panic!("{other:?}"),
        }
    }
}

//! A set of lock-step flights in generated rooms (`groundseg sim`): one
//! flight a room, rooms from consecutive seeds, each room's report in
//! `room-NNN/` as it is flown, then the table (`sim.md`) and the figures
//! (`sim.json`) of them all with their total.

use super::lockstep::{fly, start_pose, FlightSpec};
use super::log::{check_segmented, CollisionRecord, Summary};
use super::report::write_flight;
use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::files::write_text;
use crate::methods::Method;
use crate::scene::room::Room;
use crate::station::PilotParams;
use serde::Serialize;
use std::fmt;
use std::path::Path;

/// The most rooms a set flies.
pub const MAX_ROOMS: u32 = 1000;
/// The longest modelled engine latency, milliseconds.
pub const MAX_ENGINE_MS: f64 = 2000.0;

/// What to fly.
#[derive(Clone, Debug)]
pub struct SuiteSpec {
    /// Rooms (1 to `MAX_ROOMS`), generated from seeds `first_seed`, `first_seed + 1`, ...
    pub rooms: u32,
    /// Seed of the first room.
    pub first_seed: u64,
    /// Seconds of flight per room.
    pub seconds: f64,
    /// The engine's modelled latency per front frame, milliseconds (0 to `MAX_ENGINE_MS`).
    pub engine_ms: f64,
    /// Stream size.
    pub size: (u32, u32),
    /// The pilot.
    pub pilot: PilotParams,
    /// The segmentation method.
    pub method: Method,
}

impl SuiteSpec {
    /// Checks the room count, the seeds and the latency, naming the field.
    pub fn check(&self) -> Result<()> {
        if !(1..=MAX_ROOMS).contains(&self.rooms) {
            let why = format!("{}: 1..{MAX_ROOMS}", self.rooms);
            return Err(Error::param("rooms", why));
        }
        if self.first_seed.checked_add(self.rooms as u64 - 1).is_none() {
            let why = format!("{}: seed + rooms - 1 must fit in 64 bits", self.first_seed);
            return Err(Error::param("seed", why));
        }
        if !(0.0..=MAX_ENGINE_MS).contains(&self.engine_ms) {
            let why = format!("{}: 0..{MAX_ENGINE_MS}", self.engine_ms);
            return Err(Error::param("engine_ms", why));
        }
        Ok(())
    }
}

/// One room's flight.
#[derive(Clone, Debug, Serialize)]
pub struct RoomRow {
    /// The room's index in the set, from 0.
    pub room: u32,
    /// The room's seed.
    pub seed: u64,
    /// Its floor's kind, in lower case.
    pub floor: String,
    /// Its obstacles.
    pub obstacles: usize,
    /// The flight's figures.
    pub summary: Summary,
    /// The flight's collisions.
    pub collisions: Vec<CollisionRecord>,
}

/// The figures of every flight together.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SuiteTotal {
    /// Seconds in the air.
    pub flight_time: f64,
    /// Metres flown.
    pub distance: f64,
    /// Collisions.
    pub collisions: usize,
}

/// A set of flights: `sim.json`'s content.
#[derive(Clone, Debug, Serialize)]
pub struct SuiteResult {
    /// The method's name.
    pub method: String,
    /// Seconds of flight per room.
    pub seconds: f64,
    /// The engine's modelled latency, milliseconds.
    pub engine_ms: f64,
    /// Stream size, [width, height].
    pub size: [u32; 2],
    /// The rooms flown (those with no clear start are left out).
    pub rooms: Vec<RoomRow>,
    /// Their total.
    pub total: SuiteTotal,
}

/// What `run_suite` tells as it goes.
#[derive(Clone, Copy, Debug)]
pub enum RoomEvent<'a> {
    /// A room was flown and its report written.
    Flown(&'a RoomRow),
    /// A room had no clear start and was left out.
    Skipped {
        /// Its index in the set.
        room: u32,
        /// Its seed.
        seed: u64,
    },
}

/// The heading of the console table that `RoomEvent::Flown` lines fill.
pub fn console_head() -> String {
    format!(
        "{:>4} {:>8} {:>10} {:>6} {:>8} {:>6} {:>10} {:>8}",
        "room", "seed", "floor", "air s", "dist m", "coll", "first s", "refresh"
    )
}

impl fmt::Display for RoomEvent<'_> {
    /// A flown room as a line of the console table; a skipped one in words.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RoomEvent::Flown(r) => {
                let s = &r.summary;
                write!(
                    f,
                    "{:>4} {:>8} {:>10} {:>6.1} {:>8.2} {:>6} {:>10} {:>8}",
                    r.room,
                    r.seed,
                    r.floor,
                    s.flight_time,
                    s.distance,
                    s.collisions,
                    s.first_collision.map_or("-".into(), |t| format!("{t:.1}")),
                    s.refreshes
                )
            }
            RoomEvent::Skipped { room, seed } => {
                write!(f, "room {room} (seed {seed}): no clear start, skipped")
            }
        }
    }
}

/// Flies every room of `spec`, each on an engine `open_engine` opens,
/// writing each room's report into `out/room-NNN/` as it goes and telling
/// `progress` of each room.
pub fn run_suite<E: From<Error>>(
    spec: &SuiteSpec,
    out: &Path,
    mut open_engine: impl FnMut() -> std::result::Result<Engine, E>,
    mut progress: impl FnMut(&RoomEvent<'_>),
) -> std::result::Result<SuiteResult, E> {
    spec.check()?;
    let mut rows = Vec::new();
    let mut total = SuiteTotal::default();
    for k in 0..spec.rooms {
        let seed = spec.first_seed.wrapping_add(k as u64);
        let room = Room::from_seed(seed);
        let Some(start) = start_pose(&room) else {
            progress(&RoomEvent::Skipped { room: k, seed });
            continue;
        };
        let flight = FlightSpec {
            room: room.clone(),
            seed,
            start,
            seconds: spec.seconds,
            size: spec.size,
            engine_latency: spec.engine_ms / 1e3,
            pilot: spec.pilot.clone(),
        };
        let log = fly(&flight, open_engine()?, spec.method, |_, _| {})?;
        let row = RoomRow {
            room: k,
            seed,
            floor: format!("{:?}", room.floor.kind).to_lowercase(),
            obstacles: room.obstacles.len(),
            summary: log.summary.clone(),
            collisions: log.collisions.clone(),
        };
        progress(&RoomEvent::Flown(&row));
        total.flight_time += row.summary.flight_time;
        total.distance += row.summary.distance;
        total.collisions += row.summary.collisions;
        let dir = out.join(format!("room-{k:03}"));
        write_flight(&log, &dir, &format!("sim room {k} (seed {seed})"), 3, &[])?;
        rows.push(row);
    }
    Ok(SuiteResult {
        method: spec.method.name().to_string(),
        seconds: spec.seconds,
        engine_ms: spec.engine_ms,
        size: [spec.size.0, spec.size.1],
        rooms: rows,
        total,
    })
}

impl SuiteResult {
    /// The total in one line, with the collisions per minute in the air.
    pub fn total_line(&self) -> String {
        let SuiteTotal {
            flight_time: air,
            distance: dist,
            collisions: coll,
        } = self.total;
        format!(
            "total: {air:.1} s in the air, {dist:.2} m flown, {coll} collisions ({:.2} per minute)",
            coll as f64 / (air / 60.0).max(1e-9)
        )
    }

    /// Front frames segmented in all the flights.
    pub fn processed(&self) -> u64 {
        self.rooms.iter().map(|r| r.summary.processed).sum()
    }

    /// A set whose flights segmented no front frame measured nothing:
    /// `Error::NothingMeasured`.
    pub fn check_measured(&self) -> Result<()> {
        check_segmented(self.processed(), "no flight of the set")
    }

    /// `sim.md`: a row a room and the total.
    pub fn markdown(&self) -> String {
        let mut table = String::from(
            "| room | seed | floor | obstacles | in the air (s) | distance (m) | collisions | first collision (s) | mean speed (m/s) | refreshes | frames | latency p50 (ms) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for r in &self.rooms {
            let s = &r.summary;
            table += &format!(
                "| {} | {} | {} | {} | {:.1} | {:.2} | {} | {} | {:.2} | {} | {} | {} |\n",
                r.room,
                r.seed,
                r.floor,
                r.obstacles,
                s.flight_time,
                s.distance,
                s.collisions,
                s.first_collision.map_or("–".into(), |t| format!("{t:.1}")),
                s.mean_speed,
                s.refreshes,
                s.processed,
                s.latency_p50
                    .map_or("–".into(), |v| format!("{:.0}", v * 1e3)),
            );
        }
        let t = &self.total;
        table += &format!(
            "| total | | | | {:.1} | {:.2} | {} | | | | | |\n",
            t.flight_time, t.distance, t.collisions
        );
        table
    }

    /// `sim.json`: pretty-printed, the keys of each object in sorted order.
    pub fn json(&self) -> Result<String> {
        serde_json::to_value(self)
            .and_then(|v| serde_json::to_string_pretty(&v))
            .map_err(|e| Error::param("sim", e.to_string()))
    }
}

/// Writes `sim.json` and `sim.md` into `out`.
pub fn write_suite(result: &SuiteResult, out: &Path) -> Result<()> {
    write_text(&out.join("sim.json"), &result.json()?)?;
    write_text(&out.join("sim.md"), &result.markdown())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::BackendChoice;
    use crate::params::Params;

    fn spec(rooms: u32, seconds: f64) -> SuiteSpec {
        SuiteSpec {
            rooms,
            first_seed: 101,
            seconds,
            engine_ms: 66.0,
            size: (160, 90),
            pilot: PilotParams::default(),
            method: Method::parse("hsv-outlier").unwrap(),
        }
    }

    fn row(room: u32, processed: u64, first_collision: Option<f64>) -> RoomRow {
        RoomRow {
            room,
            seed: 7 + room as u64,
            floor: "wood".into(),
            obstacles: 3,
            summary: Summary {
                flight_time: 10.0,
                distance: 2.5,
                mean_speed: 0.25,
                collisions: first_collision.iter().count(),
                first_collision,
                processed,
                latency_p50: (processed > 0).then_some(0.09),
                refreshes: 1,
                ..Summary::default()
            },
            collisions: Vec::new(),
        }
    }

    fn result(rows: Vec<RoomRow>) -> SuiteResult {
        let total = SuiteTotal {
            flight_time: rows.iter().map(|r| r.summary.flight_time).sum(),
            distance: rows.iter().map(|r| r.summary.distance).sum(),
            collisions: rows.iter().map(|r| r.summary.collisions).sum(),
        };
        SuiteResult {
            method: "hsv-outlier".into(),
            seconds: 10.0,
            engine_ms: 66.0,
            size: [320, 180],
            rooms: rows,
            total,
        }
    }

    #[test]
    fn a_spec_out_of_range_is_refused_naming_the_field() {
        assert!(spec(2, 1.0).check().is_ok());
        let field = |s: SuiteSpec| match s.check() {
            Err(Error::Param { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        assert_eq!(field(spec(0, 1.0)), "rooms");
        assert_eq!(field(spec(MAX_ROOMS + 1, 1.0)), "rooms");
        let last = SuiteSpec {
            first_seed: u64::MAX,
            ..spec(1, 1.0)
        };
        assert!(last.check().is_ok());
        assert_eq!(field(SuiteSpec { rooms: 2, ..last }), "seed");
        assert_eq!(
            field(SuiteSpec {
                engine_ms: -1.0,
                ..spec(1, 1.0)
            }),
            "engine_ms"
        );
        assert_eq!(
            field(SuiteSpec {
                engine_ms: f64::NAN,
                ..spec(1, 1.0)
            }),
            "engine_ms"
        );
    }

    #[test]
    fn the_table_the_lines_and_the_json_show_every_room_and_the_total() {
        let r = result(vec![row(0, 40, Some(3.04)), row(1, 0, None)]);
        let md = r.markdown();
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines.len(), 5);
        assert_eq!(
            lines[2],
            "| 0 | 7 | wood | 3 | 10.0 | 2.50 | 1 | 3.0 | 0.25 | 1 | 40 | 90 |"
        );
        assert_eq!(
            lines[3],
            "| 1 | 8 | wood | 3 | 10.0 | 2.50 | 0 | – | 0.25 | 1 | 0 | – |"
        );
        assert_eq!(lines[4], "| total | | | | 20.0 | 5.00 | 1 | | | | | |");
        assert_eq!(
            r.total_line(),
            "total: 20.0 s in the air, 5.00 m flown, 1 collisions (3.00 per minute)"
        );
        assert_eq!(
            RoomEvent::Flown(&r.rooms[0]).to_string(),
            "   0        7       wood   10.0     2.50      1        3.0        1"
        );
        assert_eq!(
            console_head().len(),
            RoomEvent::Flown(&r.rooms[1]).to_string().len()
        );
        let skipped = RoomEvent::Skipped { room: 4, seed: 9 }.to_string();
        assert_eq!(skipped, "room 4 (seed 9): no clear start, skipped");
        let json: serde_json::Value = serde_json::from_str(&r.json().unwrap()).unwrap();
        assert_eq!(json["rooms"][1]["seed"], 8);
        assert_eq!(json["total"]["collisions"], 1);
        let keys: Vec<&String> = json.as_object().unwrap().keys().collect();
        assert_eq!(
            keys,
            ["engine_ms", "method", "rooms", "seconds", "size", "total"]
        );
        assert_eq!(r.processed(), 40);
        assert!(r.check_measured().is_ok());
        let none = result(vec![row(0, 0, None)]);
        assert!(matches!(
            none.check_measured(),
            Err(Error::NothingMeasured(_))
        ));
    }

    #[test]
    fn a_set_flies_each_room_once_and_writes_its_reports() {
        let out = std::env::temp_dir().join(format!("groundseg-suite-{}", std::process::id()));
        let mut opened = 0;
        let mut told = Vec::new();
        let open = || -> Result<Engine> {
            opened += 1;
            Engine::open(&BackendChoice::Fast, Params::default())
        };
        let r = run_suite(&spec(2, 1.0), &out, open, |e| told.push(e.to_string())).unwrap();
        assert_eq!((opened, r.rooms.len(), told.len()), (2, 2, 2));
        assert_eq!((r.rooms[1].room, r.rooms[1].seed), (1, 102));
        assert_eq!(told[1], RoomEvent::Flown(&r.rooms[1]).to_string());
        let air: f64 = r.rooms.iter().map(|r| r.summary.flight_time).sum();
        assert_eq!(r.total.flight_time, air);
        assert!(out.join("room-001/summary.json").is_file());
        write_suite(&r, &out).unwrap();
        let md = std::fs::read_to_string(out.join("sim.md")).unwrap();
        assert_eq!(md, r.markdown());
        assert!(out.join("sim.json").is_file());
        std::fs::remove_dir_all(&out).unwrap();
        let refused = run_suite(&spec(0, 1.0), &out, open_never, |_| {});
        assert!(matches!(refused, Err(Error::Param { .. })));
    }

    fn open_never() -> Result<Engine> {
        panic!("a refused spec opens no engine")
    }
}

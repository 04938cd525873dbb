//! A set of lock-step flights in generated rooms (`groundseg sim`): one
//! flight a room, rooms from consecutive seeds (or a named suite), flown
//! in parallel on as many workers as asked (each flight is a function of
//! its spec, so the figures equal a serial run's), each room's report in
//! `room-NNN/` as it is flown, then the table (`sim.md`) and the figures
//! (`sim.json`) of them all with their total. A shard (`--shard I/N`)
//! flies rooms I, I+N, I+2N, ...; `merge` joins shards into the report
//! one run would have written.

use super::latency::EngineLatency;
use super::lockstep::{fly, start_pose, Eyes, FlightSpec, LinkModel};
use super::log::{check_segmented, CollisionRecord, Summary};
use super::report::write_flight;
use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::files::write_text;
use crate::methods::Method;
use crate::params::NavParams;
use crate::scene::room::Room;
use crate::scene::rooms::Layout;
use crate::scene::walkers::Walker;
use crate::station::PilotParams;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Mutex;

/// The most rooms a set flies.
pub const MAX_ROOMS: u32 = 1000;
/// The longest modelled engine latency, milliseconds.
pub const MAX_ENGINE_MS: f64 = 2000.0;

/// What the station sees with in a suite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SuiteEyes {
    /// A method of the engine.
    Method(Method),
    /// The renderer's label (the oracle).
    Truth,
}

impl SuiteEyes {
    /// Parses `truth` or a method's name.
    pub fn parse(s: &str) -> Result<SuiteEyes> {
        if s == "truth" {
            return Ok(SuiteEyes::Truth);
        }
        Method::parse(s).map(SuiteEyes::Method)
    }

    /// The name.
    pub fn name(&self) -> &'static str {
        match self {
            SuiteEyes::Method(m) => m.name(),
            SuiteEyes::Truth => "truth",
        }
    }
}

/// A fixed, documented set of rooms and seconds (docs/SPEC.md, "Suites").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NamedSuite {
    /// Its name.
    pub name: &'static str,
    /// Seed of its first room.
    pub first_seed: u64,
    /// Rooms.
    pub rooms: u32,
    /// Seconds a room.
    pub seconds: u32,
    /// The layouts its rooms take in turn (room k: `layouts[k % len]`).
    pub layouts: &'static [Layout],
    /// Whether its open rooms get a person walking across them.
    pub walkers: bool,
    /// What it is for.
    pub about: &'static str,
}

/// Every layout in turn.
pub const MIXED: [Layout; 4] = [
    Layout::Classic,
    Layout::Room,
    Layout::Suite,
    Layout::Corridor,
];

/// The suites `sim --suite` knows. Seeds below 1000 are for tuning;
/// avoidance is also measured on seeds that are not told.
pub const SUITES: [NamedSuite; 3] = [
    NamedSuite {
        name: "quick",
        first_seed: 1,
        rooms: 6,
        seconds: 60,
        layouts: &MIXED,
        walkers: false,
        about: "development: six rooms of every layout, a minute each",
    },
    NamedSuite {
        name: "standard",
        first_seed: 1,
        rooms: 50,
        seconds: 300,
        layouts: &MIXED,
        walkers: true,
        about: "the benchmark: fifty rooms of every layout, five minutes each, people walking in the open ones",
    },
    NamedSuite {
        name: "hard",
        first_seed: 500,
        rooms: 20,
        seconds: 300,
        layouts: &[Layout::Corridor, Layout::Suite],
        walkers: true,
        about: "corridors and furnished suites, twenty from seed 500, five minutes each",
    },
];

impl NamedSuite {
    /// The suite of this name, or an error listing them.
    pub fn find(name: &str) -> Result<NamedSuite> {
        SUITES
            .iter()
            .copied()
            .find(|s| s.name == name)
            .ok_or_else(|| {
                let names: Vec<&str> = SUITES.iter().map(|s| s.name).collect();
                Error::param("suite", format!("`{name}`: one of {}", names.join(", ")))
            })
    }
}

/// This run's share of a set: rooms whose index is `index` modulo `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// From 0.
    pub index: u32,
    /// Shards in all (1: the whole set).
    pub count: u32,
}

impl Shard {
    /// The whole set.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N` (0 <= I < N <= 1000).
    pub fn parse(s: &str) -> Result<Shard> {
        let bad = || {
            Error::param(
                "shard",
                format!("`{s}`: I/N with 0 <= I < N <= {MAX_ROOMS}"),
            )
        };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (u32, u32) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count || count > MAX_ROOMS {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether room `k` is this shard's.
    pub fn holds(&self, k: u32) -> bool {
        k % self.count == self.index
    }
}

/// What to fly.
#[derive(Clone, Debug)]
pub struct SuiteSpec {
    /// The suite's name, when it is a named one.
    pub suite: Option<String>,
    /// Rooms (1 to `MAX_ROOMS`), generated from seeds `first_seed`, `first_seed + 1`, ...
    pub rooms: u32,
    /// Seed of the first room.
    pub first_seed: u64,
    /// Seconds of flight per room.
    pub seconds: f64,
    /// The engine's latency per front frame.
    pub engine_latency: EngineLatency,
    /// Stream size.
    pub size: (u32, u32),
    /// The pilot.
    pub pilot: PilotParams,
    /// What the station sees with.
    pub eyes: SuiteEyes,
    /// The link.
    pub link: LinkModel,
    /// This run's share of the rooms.
    pub shard: Shard,
    /// Rooms flown at once (1: one after the other).
    pub workers: usize,
    /// The layouts the rooms take in turn.
    pub layouts: Vec<Layout>,
    /// Whether open rooms get a person walking across them.
    pub walkers: bool,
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
        let bad_latency = match &self.engine_latency {
            EngineLatency::Fixed(s) => !(0.0..=MAX_ENGINE_MS / 1e3).contains(s),
            EngineLatency::Drawn(t) => t.iter().any(|s| !(0.0..=MAX_ENGINE_MS / 1e3).contains(s)),
        };
        if bad_latency {
            let why = format!("{:?}: 0..{MAX_ENGINE_MS} ms", self.engine_latency);
            return Err(Error::param("engine_ms", why));
        }
        if self.layouts.is_empty() {
            return Err(Error::param("layout", "no layout".to_string()));
        }
        if self.shard.count == 0 || self.shard.index >= self.shard.count {
            return Err(Error::param("shard", format!("{:?}", self.shard)));
        }
        Ok(())
    }
}

/// One room's flight.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoomRow {
    /// The room's index in the set, from 0.
    pub room: u32,
    /// The room's seed.
    pub seed: u64,
    /// Its layout.
    pub layout: String,
    /// Its floor's kind, in lower case.
    pub floor: String,
    /// Its obstacles.
    pub obstacles: usize,
    /// The flight's figures.
    pub summary: Summary,
    /// The flight's collisions.
    pub collisions: Vec<CollisionRecord>,
}

/// The figures of every flight together (docs/SPEC.md, "Suites").
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SuiteTotal {
    /// Rooms flown.
    pub rooms: usize,
    /// Seconds in the air.
    pub flight_time: f64,
    /// Metres flown.
    pub distance: f64,
    /// Collisions.
    pub collisions: usize,
    /// Metres flown per collision (None: none).
    pub distance_per_collision: Option<f64>,
    /// Metres flown per second in the air.
    pub mean_speed: f64,
    /// Rooms flown without a collision.
    pub collision_free_rooms: usize,
    /// The median room's metres flown.
    pub median_room_distance: f64,
    /// Share of the time in the air stopped, over all rooms.
    pub stopped_share: f64,
    /// Share of the time in the air turning in place.
    pub turning_share: f64,
    /// Near misses (clearance under 0.25 m, no collision).
    pub near_misses: u64,
    /// Collisions by the kind of what was hit.
    pub hit_kinds: BTreeMap<String, usize>,
    /// Collisions by cause.
    pub causes: BTreeMap<String, usize>,
    /// The median of the rooms' median capture-to-command latencies, seconds.
    pub capture_to_command_p50: Option<f64>,
    /// The largest of the rooms' 99th percentiles, seconds.
    pub capture_to_command_p99: Option<f64>,
}

impl SuiteTotal {
    /// The total of rows in room order.
    pub fn of(rows: &[RoomRow]) -> SuiteTotal {
        let mut t = SuiteTotal {
            rooms: rows.len(),
            ..SuiteTotal::default()
        };
        let (mut stopped, mut turning) = (0.0, 0.0);
        let mut distances = Vec::new();
        let mut p50s = Vec::new();
        for r in rows {
            let s = &r.summary;
            t.flight_time += s.flight_time;
            t.distance += s.distance;
            t.collisions += s.collisions;
            t.near_misses += s.near_misses;
            stopped += s.stopped_share * s.flight_time;
            turning += s.turning_share * s.flight_time;
            t.collision_free_rooms += usize::from(s.collisions == 0);
            distances.push(s.distance);
            p50s.extend(s.capture_to_command_p50);
            if let Some(p) = s.capture_to_command_p99 {
                t.capture_to_command_p99 = Some(t.capture_to_command_p99.map_or(p, |q| q.max(p)));
            }
            for c in &r.collisions {
                *t.hit_kinds.entry(c.kind.clone()).or_default() += 1;
                let cause = c.cause.map_or("unknown", |c| c.name());
                *t.causes.entry(cause.to_string()).or_default() += 1;
            }
        }
        t.distance_per_collision = (t.collisions > 0).then(|| t.distance / t.collisions as f64);
        if t.flight_time > 0.0 {
            t.mean_speed = t.distance / t.flight_time;
            t.stopped_share = stopped / t.flight_time;
            t.turning_share = turning / t.flight_time;
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            (!v.is_empty()).then(|| v[v.len() / 2])
        };
        t.median_room_distance = median(&mut distances).unwrap_or(0.0);
        t.capture_to_command_p50 = median(&mut p50s);
        t
    }
}

/// A set of flights: `sim.json`'s content.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SuiteResult {
    /// The named suite, if it was one.
    pub suite: Option<String>,
    /// The method's name, or `truth`.
    pub method: String,
    /// The pilot's planner (`vfh` or `columns`; results from before the
    /// choice flew `columns`).
    #[serde(default = "columns")]
    pub planner: String,
    /// Rooms in the whole set.
    pub set_rooms: u32,
    /// Seed of the set's first room.
    pub first_seed: u64,
    /// The layouts the rooms take in turn.
    pub layouts: Vec<String>,
    /// Whether open rooms had a person walking across them.
    pub walkers: bool,
    /// Seconds of flight per room.
    pub seconds: f64,
    /// The engine's latency model.
    pub engine_latency: EngineLatency,
    /// Whether the Wi-Fi link model and the sensor noise were on.
    pub wifi: bool,
    /// Stream size, [width, height].
    pub size: [u32; 2],
    /// The share of the set this run flew.
    pub shard: Shard,
    /// The rooms flown, in room order.
    pub rooms: Vec<RoomRow>,
    /// The rooms left out: no clear start.
    pub skipped: Vec<u32>,
    /// Their total.
    pub total: SuiteTotal,
    /// Seconds of wall clock the run took (a wall-clock field).
    pub wall_seconds: f64,
}

fn columns() -> String {
    "columns".into()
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

/// Room `k` of a set: its seed's room of the k-th layout in turn; with
/// `walkers`, an open room (classic or room layout) of odd index gets a
/// person walking to and fro across it, 1 m/s, halfway along its depth.
pub fn room_of(seed: u64, k: u32, layouts: &[Layout], walkers: bool) -> (Layout, Room) {
    let layout = layouts[k as usize % layouts.len().max(1)];
    let mut room = Room::generate(seed, layout);
    if walkers && k % 2 == 1 && matches!(layout, Layout::Classic | Layout::Room) {
        let [w, d, _] = room.size;
        room.walkers.push(Walker {
            from: [0.6, d * 0.55],
            to: [w - 0.6, d * 0.55],
            speed: 1.0,
            height: 1.7,
            colour: [0.25, 0.3, 0.5],
        });
    }
    (layout, room)
}

#[allow(clippy::large_enum_variant)] // one a room: its size does not matter
enum Flown {
    Row(RoomRow),
    Skipped(u32),
}

/// Flies room `k` of `spec`, writing its report into `out/room-NNN/`.
fn fly_room(
    spec: &SuiteSpec,
    k: u32,
    out: &Path,
    open_engine: &(dyn Fn() -> Result<Engine> + Sync),
) -> Result<Flown> {
    let seed = spec.first_seed.wrapping_add(k as u64);
    let (layout, room) = room_of(seed, k, &spec.layouts, spec.walkers);
    let Some(start) = start_pose(&room) else {
        return Ok(Flown::Skipped(k));
    };
    let flight = FlightSpec {
        room: room.clone(),
        seed,
        start,
        seconds: spec.seconds,
        size: spec.size,
        engine_latency: spec.engine_latency.clone(),
        link: spec.link.clone(),
        pilot: spec.pilot.clone(),
    };
    let eyes = match spec.eyes {
        SuiteEyes::Method(m) => Eyes::Engine(open_engine()?, m),
        SuiteEyes::Truth => Eyes::Truth(NavParams::default()),
    };
    let log = fly(&flight, eyes, |_, _| {})?;
    let row = RoomRow {
        room: k,
        seed,
        layout: layout.name().to_string(),
        floor: format!("{:?}", room.floor.kind).to_lowercase(),
        obstacles: room.obstacles.len(),
        summary: log.summary.clone(),
        collisions: log.collisions.clone(),
    };
    let dir = out.join(format!("room-{k:03}"));
    write_flight(&log, &dir, &format!("sim room {k} (seed {seed})"), 3, &[])?;
    Ok(Flown::Row(row))
}

/// Flies this shard's rooms of `spec` on `spec.workers` workers, each
/// flight on an engine `open_engine` opens, writing each room's report
/// into `out/room-NNN/` as it goes and telling `progress` of each room
/// (in the order they finish).
pub fn run_suite(
    spec: &SuiteSpec,
    out: &Path,
    open_engine: &(dyn Fn() -> Result<Engine> + Sync),
    progress: &(dyn Fn(&RoomEvent<'_>) + Sync),
) -> Result<SuiteResult> {
    spec.check()?;
    let wall = std::time::Instant::now();
    let mine: Vec<u32> = (0..spec.rooms).filter(|&k| spec.shard.holds(k)).collect();
    let next = AtomicU32::new(0);
    let flown: Mutex<Vec<Flown>> = Mutex::new(Vec::new());
    let failed: Mutex<Option<Error>> = Mutex::new(None);
    let worker = || loop {
        if failed.lock().map_or(true, |f| f.is_some()) {
            return;
        }
        let i = next.fetch_add(1, Ordering::SeqCst) as usize;
        let Some(&k) = mine.get(i) else { return };
        match fly_room(spec, k, out, open_engine) {
            Ok(f) => {
                match &f {
                    Flown::Row(r) => progress(&RoomEvent::Flown(r)),
                    Flown::Skipped(k) => progress(&RoomEvent::Skipped {
                        room: *k,
                        seed: spec.first_seed.wrapping_add(*k as u64),
                    }),
                }
                if let Ok(mut v) = flown.lock() {
                    v.push(f);
                }
            }
            Err(e) => {
                if let Ok(mut f) = failed.lock() {
                    f.get_or_insert(e);
                }
            }
        }
    };
    let workers = spec.workers.clamp(1, mine.len().max(1));
    std::thread::scope(|s| {
        for _ in 1..workers {
            s.spawn(worker);
        }
        worker();
    });
    if let Some(e) = failed.into_inner().ok().flatten() {
        return Err(e);
    }
    let (mut rows, mut skipped) = (Vec::new(), Vec::new());
    for f in flown.into_inner().unwrap_or_default() {
        match f {
            Flown::Row(r) => rows.push(r),
            Flown::Skipped(k) => skipped.push(k),
        }
    }
    rows.sort_by_key(|r| r.room);
    skipped.sort_unstable();
    Ok(SuiteResult {
        suite: spec.suite.clone(),
        method: spec.eyes.name().to_string(),
        planner: spec.pilot.planner.name().to_string(),
        set_rooms: spec.rooms,
        first_seed: spec.first_seed,
        layouts: spec.layouts.iter().map(|l| l.name().to_string()).collect(),
        walkers: spec.walkers,
        seconds: spec.seconds,
        engine_latency: spec.engine_latency.clone(),
        wifi: spec.link != LinkModel::default(),
        size: [spec.size.0, spec.size.1],
        shard: spec.shard,
        total: SuiteTotal::of(&rows),
        rooms: rows,
        skipped,
        wall_seconds: wall.elapsed().as_secs_f64(),
    })
}

impl SuiteResult {
    /// The total in one line: the distance per collision with the mean speed.
    pub fn total_line(&self) -> String {
        let t = &self.total;
        let per = t
            .distance_per_collision
            .map_or(format!("no collision in {:.1} m", t.distance), |d| {
                format!("{d:.1} m per collision")
            });
        format!(
            "total: {:.1} s in the air, {:.2} m flown at {:.2} m/s, {} collisions ({per}), {} of {} rooms without one, {} near misses",
            t.flight_time, t.distance, t.mean_speed, t.collisions, t.collision_free_rooms, t.rooms, t.near_misses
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

    /// `sim.md`: the total, then a row and a picture a room.
    pub fn markdown(&self) -> String {
        use std::fmt::Write as _;
        let t = &self.total;
        let pct = |v: f64| format!("{:.0} %", v * 100.0);
        let ms = |v: Option<f64>| v.map_or("–".into(), |v| format!("{:.0}", v * 1e3));
        let counts = |m: &BTreeMap<String, usize>| {
            if m.is_empty() {
                "none".to_string()
            } else {
                m.iter()
                    .map(|(k, v)| format!("{k} {v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        };
        let mut md = format!(
            "# sim: {} with the {} planner{}\n\n{} rooms of {} from seed {}, {} s each, {}x{}, engine latency median {:.0} ms, Wi-Fi link model {}{}.\n\n",
            self.method,
            self.planner,
            self.suite.as_ref().map_or(String::new(), |s| format!(" on the {s} suite")),
            t.rooms,
            self.set_rooms,
            self.first_seed,
            self.seconds,
            self.size[0],
            self.size[1],
            self.engine_latency.median() * 1e3,
            if self.wifi { "on" } else { "off" },
            if self.shard.count > 1 {
                format!(", shard {}/{}", self.shard.index, self.shard.count)
            } else {
                String::new()
            },
        );
        let _ = writeln!(md, "| figure | value |\n|---|---|");
        let _ = writeln!(
            md,
            "| distance per collision | {} |",
            t.distance_per_collision
                .map_or(format!("no collision in {:.1} m", t.distance), |d| format!(
                    "{d:.2} m"
                ))
        );
        let _ = writeln!(md, "| mean speed | {:.2} m/s |", t.mean_speed);
        let _ = writeln!(
            md,
            "| distance / time in the air | {:.1} m / {:.0} s |",
            t.distance, t.flight_time
        );
        let _ = writeln!(md, "| collisions | {} |", t.collisions);
        let _ = writeln!(
            md,
            "| rooms without a collision | {} of {} |",
            t.collision_free_rooms, t.rooms
        );
        let _ = writeln!(
            md,
            "| median distance a room | {:.2} m |",
            t.median_room_distance
        );
        let _ = writeln!(
            md,
            "| time stopped / turning in place | {} / {} |",
            pct(t.stopped_share),
            pct(t.turning_share)
        );
        let _ = writeln!(md, "| near misses (under 0.25 m) | {} |", t.near_misses);
        let _ = writeln!(md, "| what was hit | {} |", counts(&t.hit_kinds));
        let _ = writeln!(
            md,
            "| why (docs/SPEC.md, \"Collision causes\") | {} |",
            counts(&t.causes)
        );
        let _ = writeln!(
            md,
            "| capture to command p50 / worst p99 (ms) | {} / {} |\n",
            ms(t.capture_to_command_p50),
            ms(t.capture_to_command_p99)
        );
        md += "| room | seed | layout | floor | obstacles | in the air (s) | distance (m) | mean speed (m/s) | collisions | first collision (s) | near misses | stopped | refreshes | frames | lost | capture to command p50 (ms) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for r in &self.rooms {
            let s = &r.summary;
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {:.1} | {:.2} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.room,
                r.seed,
                r.layout,
                r.floor,
                r.obstacles,
                s.flight_time,
                s.distance,
                s.mean_speed,
                s.collisions,
                s.first_collision.map_or("–".into(), |t| format!("{t:.1}")),
                s.near_misses,
                pct(s.stopped_share),
                s.refreshes,
                s.processed,
                s.frames_lost,
                ms(s.capture_to_command_p50),
            );
        }
        if !self.skipped.is_empty() {
            let list: Vec<String> = self.skipped.iter().map(|k| k.to_string()).collect();
            let _ = writeln!(
                md,
                "\nLeft out (no clear start): rooms {}.",
                list.join(", ")
            );
        }
        md += "\n";
        for r in &self.rooms {
            let _ = writeln!(
                md,
                "[![room {0}](room-{0:03}/trajectory.png)](room-{0:03}/index.html)",
                r.room
            );
        }
        md
    }

    /// `sim.json`: pretty-printed, the keys of each object in sorted order.
    pub fn json(&self) -> Result<String> {
        serde_json::to_value(self)
            .and_then(|v| serde_json::to_string_pretty(&v))
            .map_err(|e| Error::param("sim", e.to_string()))
    }

    /// Reads a `sim.json`.
    pub fn load(path: &Path) -> Result<SuiteResult> {
        let text = crate::files::read_text(path)?;
        serde_json::from_str(&text)
            .map_err(|e| Error::param("sim.json", format!("{}: {e}", path.display())))
    }

    /// The same result with its wall-clock fields zeroed (`wall_seconds`,
    /// here and in each room's summary), for comparing runs.
    pub fn without_wall_clock(&self) -> SuiteResult {
        let mut r = self.clone();
        r.wall_seconds = 0.0;
        for row in &mut r.rooms {
            row.summary.wall_seconds = 0.0;
        }
        r
    }
}

/// Joins shards of one set into the result one run of the whole set
/// would have given (its wall clock: the longest shard's). The shards
/// must be of the same set and flight, and together hold every room
/// once; anything else is an error naming the shard.
pub fn merge(parts: &[(String, SuiteResult)]) -> Result<SuiteResult> {
    let Some((_, first)) = parts.first() else {
        return Err(Error::param("shards", "no shard to merge".to_string()));
    };
    // Everything but the rooms, their total, the shard and the wall clock.
    let set_of = |r: &SuiteResult| SuiteResult {
        shard: Shard::WHOLE,
        rooms: Vec::new(),
        skipped: Vec::new(),
        total: SuiteTotal::default(),
        wall_seconds: 0.0,
        ..r.clone()
    };
    let same = |r: &SuiteResult| set_of(r) == set_of(first);
    let mut rows = Vec::new();
    let mut skipped = Vec::new();
    let mut wall: f64 = 0.0;
    let mut held = vec![false; first.set_rooms as usize];
    for (name, r) in parts {
        if !same(r) {
            return Err(Error::param(
                "shards",
                format!("{name} is of another set or flight than {}", parts[0].0),
            ));
        }
        for k in r
            .rooms
            .iter()
            .map(|row| row.room)
            .chain(r.skipped.iter().copied())
        {
            match held.get_mut(k as usize) {
                Some(h) if !*h => *h = true,
                Some(_) => {
                    return Err(Error::param(
                        "shards",
                        format!("{name}: room {k} is in two shards"),
                    ))
                }
                None => {
                    return Err(Error::param(
                        "shards",
                        format!("{name}: room {k} is not in the set"),
                    ))
                }
            }
        }
        rows.extend(r.rooms.iter().cloned());
        skipped.extend(r.skipped.iter().copied());
        wall = wall.max(r.wall_seconds);
    }
    if let Some(k) = held.iter().position(|h| !h) {
        return Err(Error::param("shards", format!("room {k} is in no shard")));
    }
    rows.sort_by_key(|r| r.room);
    skipped.sort_unstable();
    Ok(SuiteResult {
        shard: Shard::WHOLE,
        total: SuiteTotal::of(&rows),
        rooms: rows,
        skipped,
        wall_seconds: wall,
        ..first.clone()
    })
}

/// Writes `sim.json` and `sim.md` into `out`.
pub fn write_suite(result: &SuiteResult, out: &Path) -> Result<()> {
    write_text(&out.join("sim.json"), &result.json()?)?;
    write_text(&out.join("sim.md"), &result.markdown())
}

#[cfg(test)]
mod tests;

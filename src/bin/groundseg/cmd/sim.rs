//! `groundseg sim`: lock-step flights in generated rooms, per room and in total.

use super::flying::{nothing_segmented, stage_report};
use crate::args::{seconds, EngineArgs, ForceArg, PilotArgs, Size};
use groundseg::flight::report::write_flight;
use groundseg::flight::{fly as fly_lockstep, start_pose, FlightSpec};
use groundseg::scene::room::Room;
use groundseg::Error;
use std::path::PathBuf;

/// Closed-loop flights in generated rooms.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rooms (seeds SEED, SEED+1, ...).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1000))]
    rooms: u32,
    /// Seconds of flight per room.
    #[arg(long, default_value = "180", value_parser = seconds)]
    seconds: f64,
    /// Seed of the first room.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The engine's modelled latency per front frame, milliseconds (0 to 2000).
    #[arg(long, default_value_t = 66.0, value_parser = engine_ms)]
    engine_ms: f64,
    /// Stream size, WIDTHxHEIGHT (even sides).
    #[arg(long, default_value = "320x180")]
    size: Size,
    #[command(flatten)]
    pilot: PilotArgs,
    #[command(flatten)]
    engine: EngineArgs,
    /// Report folder.
    #[arg(long, default_value = "out/sim")]
    out: PathBuf,
    #[command(flatten)]
    force: ForceArg,
}

fn engine_ms(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if (0.0..=2000.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{s}: 0..2000"))
    }
}

/// Runs `sim`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let (rooms, seconds, seed, engine_ms) = (a.rooms, a.seconds, a.seed, a.engine_ms);
    if seed.checked_add(rooms as u64 - 1).is_none() {
        let why = format!("{seed}: seed + rooms - 1 must fit in 64 bits");
        return Err(Error::param("seed", why).into());
    }
    let size = a.size.pair();
    let params = a.pilot.params()?;
    let method = a.pilot.method;
    let mut inputs: Vec<&std::path::Path> = a.pilot.pilot.iter().map(|p| p.as_path()).collect();
    inputs.extend(a.engine.inputs());
    let report = stage_report(&a.out, a.force.force, &inputs, None)?;
    let out = report.path();
    let mut rows = Vec::new();
    let mut table = String::from(
        "| room | seed | floor | obstacles | in the air (s) | distance (m) | collisions | first collision (s) | mean speed (m/s) | refreshes | frames | latency p50 (ms) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    println!(
        "{:>4} {:>8} {:>10} {:>6} {:>8} {:>6} {:>10} {:>8}",
        "room", "seed", "floor", "air s", "dist m", "coll", "first s", "refresh"
    );
    let (mut air, mut dist, mut coll) = (0.0, 0.0, 0usize);
    for k in 0..rooms {
        let room_seed = seed.wrapping_add(k as u64);
        let room = Room::from_seed(room_seed);
        let Some(start) = start_pose(&room) else {
            eprintln!("room {k} (seed {room_seed}): no clear start, skipped");
            continue;
        };
        let spec = FlightSpec {
            room: room.clone(),
            seed: room_seed,
            start,
            seconds,
            size,
            engine_latency: engine_ms / 1e3,
            pilot: params.clone(),
        };
        let e = a.engine.open()?;
        let log = fly_lockstep(&spec, e, method, |_, _| {})?;
        let s = &log.summary;
        let floor = format!("{:?}", room.floor.kind).to_lowercase();
        println!(
            "{k:>4} {room_seed:>8} {floor:>10} {:>6.1} {:>8.2} {:>6} {:>10} {:>8}",
            s.flight_time,
            s.distance,
            s.collisions,
            s.first_collision.map_or("-".into(), |t| format!("{t:.1}")),
            s.refreshes
        );
        table += &format!(
            "| {k} | {room_seed} | {floor} | {} | {:.1} | {:.2} | {} | {} | {:.2} | {} | {} | {} |\n",
            room.obstacles.len(),
            s.flight_time,
            s.distance,
            s.collisions,
            s.first_collision.map_or("–".into(), |t| format!("{t:.1}")),
            s.mean_speed,
            s.refreshes,
            s.processed,
            s.latency_p50.map_or("–".into(), |v| format!("{:.0}", v * 1e3)),
        );
        air += s.flight_time;
        dist += s.distance;
        coll += s.collisions;
        let dir = out.join(format!("room-{k:03}"));
        write_flight(&log, &dir, &format!("sim room {k} (seed {room_seed})"), 3, &[])?;
        rows.push(serde_json::json!({
            "room": k, "seed": room_seed, "floor": floor,
            "obstacles": room.obstacles.len(),
            "summary": s, "collisions": log.collisions,
        }));
    }
    table += &format!("| total | | | | {air:.1} | {dist:.2} | {coll} | | | | | |\n");
    println!(
        "total: {air:.1} s in the air, {dist:.2} m flown, {coll} collisions ({:.2} per minute)",
        coll as f64 / (air / 60.0).max(1e-9)
    );
    let processed: u64 = rows
        .iter()
        .map(|r| r["summary"]["processed"].as_u64().unwrap_or(0))
        .sum();
    let json = serde_json::json!({
        "method": method.name(),
        "seconds": seconds,
        "engine_ms": engine_ms,
        "size": [size.0, size.1],
        "rooms": rows,
        "total": {"flight_time": air, "distance": dist, "collisions": coll},
    });
    let write = |name: &str, text: String| groundseg::files::write_text(&out.join(name), &text);
    write(
        "sim.json",
        serde_json::to_string_pretty(&json).map_err(|e| Error::param("sim", e.to_string()))?,
    )?;
    write("sim.md", table)?;
    let out = report.commit()?;
    println!(
        "report: {} and {}",
        out.join("sim.md").display(),
        out.join("room-NNN/index.html").display()
    );
    nothing_segmented(processed, "no flight of the set")
}

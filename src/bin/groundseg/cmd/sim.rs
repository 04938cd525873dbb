//! `groundseg sim`: lock-step flights in generated rooms, per room and in total.

use crate::args::{seconds, EngineArgs, ForceArg, PilotArgs, Size};
use groundseg::flight::report::stage_report;
use groundseg::flight::suite::{console_head, run_suite, write_suite, RoomEvent, SuiteSpec};
use groundseg::flight::suite::{MAX_ENGINE_MS, MAX_ROOMS};
use std::path::{Path, PathBuf};

/// Closed-loop flights in generated rooms.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Rooms (seeds SEED, SEED+1, ...).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=MAX_ROOMS as i64))]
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
    if (0.0..=MAX_ENGINE_MS).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{s}: 0..{MAX_ENGINE_MS}"))
    }
}

/// Runs `sim`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let mut spec = SuiteSpec {
        rooms: a.rooms,
        first_seed: a.seed,
        seconds: a.seconds,
        engine_ms: a.engine_ms,
        size: a.size.pair(),
        pilot: Default::default(),
        method: a.pilot.method,
    };
    spec.check()?;
    spec.pilot = a.pilot.params()?;
    let mut inputs: Vec<&Path> = a.pilot.pilot.iter().map(|p| p.as_path()).collect();
    inputs.extend(a.engine.inputs());
    let report = stage_report(&a.out, a.force.force, &inputs, None)?;
    println!("{}", console_head());
    let result = run_suite(
        &spec,
        report.path(),
        || a.engine.open(),
        |event| match event {
            RoomEvent::Flown(_) => println!("{event}"),
            RoomEvent::Skipped { .. } => eprintln!("{event}"),
        },
    )?;
    println!("{}", result.total_line());
    write_suite(&result, report.path())?;
    let out = report.commit()?;
    println!(
        "report: {} and {}",
        out.join("sim.md").display(),
        out.join("room-NNN/index.html").display()
    );
    Ok(result.check_measured()?)
}

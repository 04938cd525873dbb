//! `groundseg sim`: lock-step flights in generated rooms, per room and in
//! total, a named suite or a shard of one; `sim-merge` joins shards.

use crate::args::{seconds, EngineArgs, ForceArg, PilotFileArgs, Size};
use groundseg::flight::latency::{measure, EngineLatency};
use groundseg::flight::report::stage_report;
use groundseg::flight::suite::MIXED;
use groundseg::flight::suite::{console_head, merge, run_suite, write_suite, RoomEvent};
use groundseg::flight::suite::{NamedSuite, Shard, SuiteEyes, SuiteResult, SuiteSpec};
use groundseg::flight::suite::{MAX_ENGINE_MS, MAX_ROOMS};
use groundseg::flight::LinkModel;
use groundseg::scene::rooms::Layout;
use groundseg::station::PilotParams;
use std::path::{Path, PathBuf};

/// Closed-loop flights in generated rooms.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A named suite (quick, standard, hard: docs/SPEC.md, "Suites"); it
    /// sets the rooms, the first seed and the seconds.
    #[arg(long, value_parser = suite, conflicts_with_all = ["rooms", "seed", "seconds", "layout", "walkers"])]
    suite: Option<NamedSuite>,
    /// Rooms (seeds SEED, SEED+1, ...).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=MAX_ROOMS as i64))]
    rooms: u32,
    /// Seconds of flight per room.
    #[arg(long, default_value = "180", value_parser = seconds)]
    seconds: f64,
    /// Seed of the first room.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The rooms' layout: classic (generator version 1, the rooms of
    /// earlier figures), room, suite, corridor, or mixed (each in turn).
    #[arg(long, default_value = "classic", value_parser = layouts)]
    layout: Layouts,
    /// A person walks across every other open room (classic or room layout).
    #[arg(long)]
    walkers: bool,
    /// What the station sees with: a method, or `truth` (the renderer's own label: the oracle).
    #[arg(long, default_value = "hsv-outlier", value_parser = eyes)]
    method: SuiteEyes,
    #[command(flatten)]
    pilot: PilotFileArgs,
    /// The engine's latency per front frame, milliseconds (0 to 2000);
    /// without it, the engine's own times, measured on this machine before
    /// the flights and drawn per frame. Give it to shards that are to be merged.
    #[arg(long, value_parser = engine_ms)]
    engine_ms: Option<f64>,
    /// No Wi-Fi link model and no sensor noise: frames arrive as captured, navdata is exact.
    #[arg(long)]
    ideal_link: bool,
    /// Stream size, WIDTHxHEIGHT (even sides).
    #[arg(long, default_value = "320x180")]
    size: Size,
    /// Fly only rooms I, I+N, I+2N, ... of the set (merge the shards with `sim-merge`).
    #[arg(long, value_parser = shard)]
    shard: Option<Shard>,
    /// Rooms flown at once (default: the cores available).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=256))]
    jobs: Option<u32>,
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

/// The layouts rooms take in turn.
#[derive(Clone, Debug)]
struct Layouts(Vec<Layout>);

fn layouts(s: &str) -> Result<Layouts, String> {
    if s == "mixed" {
        return Ok(Layouts(MIXED.to_vec()));
    }
    Layout::parse(s)
        .map(|l| Layouts(vec![l]))
        .map_err(|e| format!("{e}, or mixed"))
}

fn suite(s: &str) -> Result<NamedSuite, String> {
    NamedSuite::find(s).map_err(|e| e.to_string())
}

fn eyes(s: &str) -> Result<SuiteEyes, String> {
    SuiteEyes::parse(s.trim()).map_err(|e| format!("{e}, or truth (the renderer's labels)"))
}

fn shard(s: &str) -> Result<Shard, String> {
    Shard::parse(s).map_err(|e| e.to_string())
}

/// Runs `sim`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let (rooms, first_seed, secs, layouts, walkers) = match a.suite {
        Some(s) => (
            s.rooms,
            s.first_seed,
            s.seconds as f64,
            s.layouts.to_vec(),
            s.walkers,
        ),
        None => (a.rooms, a.seed, a.seconds, a.layout.0.clone(), a.walkers),
    };
    let workers = a.jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |j| j as usize,
    );
    let mut spec = SuiteSpec {
        suite: a.suite.map(|s| s.name.to_string()),
        rooms,
        first_seed,
        seconds: secs,
        engine_latency: EngineLatency::Fixed(a.engine_ms.unwrap_or(0.0) / 1e3),
        size: a.size.pair(),
        pilot: PilotParams::default(),
        eyes: a.method,
        link: if a.ideal_link {
            LinkModel::default()
        } else {
            LinkModel::wifi()
        },
        shard: a.shard.unwrap_or(Shard::WHOLE),
        workers,
        layouts,
        walkers,
    };
    spec.check()?;
    spec.pilot = a.pilot.params()?;
    if let SuiteEyes::Method(m) = a.method {
        // Opened once before any flight: a bad backend or model fails here.
        let engine = a.engine.open()?;
        if a.engine_ms.is_none() {
            spec.engine_latency = measure(engine, m, spec.size)?;
            println!(
                "engine latency: {} measured, median {:.1} ms",
                m.name(),
                spec.engine_latency.median() * 1e3
            );
        }
    }
    let mut inputs: Vec<&Path> = a.pilot.pilot.iter().map(|p| p.as_path()).collect();
    inputs.extend(a.engine.inputs());
    let report = stage_report(&a.out, a.force.force, &inputs, None)?;
    println!("{}", console_head());
    let open = || {
        a.engine
            .open_telling(false)
            .map_err(|e| groundseg::Error::param("engine", format!("{e:#}")))
    };
    let result = run_suite(&spec, report.path(), &open, &|event| match event {
        RoomEvent::Flown(_) => println!("{event}"),
        RoomEvent::Skipped { .. } => eprintln!("{event}"),
    })?;
    println!("{}", result.total_line());
    let flown = result.total.flight_time;
    println!(
        "wall clock: {:.1} s for {:.0} s of flight ({:.1}x real time, {} workers)",
        result.wall_seconds,
        flown,
        flown / result.wall_seconds.max(1e-9),
        spec.workers.min(result.rooms.len().max(1))
    );
    write_suite(&result, report.path())?;
    let out = report.commit()?;
    println!(
        "report: {} and {}",
        out.join("sim.md").display(),
        out.join("room-NNN/index.html").display()
    );
    Ok(result.check_measured()?)
}

/// Joins `sim --shard` reports into the report one run would have written.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The shards' report folders (each with its sim.json and room-NNN/).
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// Report folder for the whole set.
    #[arg(long, default_value = "out/sim")]
    out: PathBuf,
    #[command(flatten)]
    force: ForceArg,
}

/// Runs `sim-merge`.
pub fn run_merge(a: MergeArgs) -> anyhow::Result<()> {
    let mut parts = Vec::new();
    for dir in &a.shards {
        let r = SuiteResult::load(&dir.join("sim.json"))?;
        parts.push((dir.display().to_string(), r));
    }
    let merged = merge(&parts)?;
    // The shards are inputs: the merged folder may not be one of them.
    let inputs: Vec<&Path> = a.shards.iter().map(|p| p.as_path()).collect();
    let report = stage_report(&a.out, a.force.force, &inputs, None)?;
    for (dir, r) in a.shards.iter().zip(&parts) {
        for row in &r.1.rooms {
            let name = format!("room-{:03}", row.room);
            copy_dir(&dir.join(&name), &report.path().join(&name))?;
        }
    }
    write_suite(&merged, report.path())?;
    let out = report.commit()?;
    println!("{}", merged.total_line());
    println!("report: {}", out.join("sim.md").display());
    Ok(())
}

fn copy_dir(from: &Path, to: &Path) -> anyhow::Result<()> {
    use anyhow::Context as _;
    std::fs::create_dir_all(to).with_context(|| format!("creating {}", to.display()))?;
    for e in std::fs::read_dir(from).with_context(|| format!("reading {}", from.display()))? {
        let e = e.with_context(|| format!("reading {}", from.display()))?;
        let target = to.join(e.file_name());
        if e.file_type()?.is_dir() {
            copy_dir(&e.path(), &target)?;
        } else {
            std::fs::copy(e.path(), &target).with_context(|| {
                format!("copying {} to {}", e.path().display(), target.display())
            })?;
        }
    }
    Ok(())
}

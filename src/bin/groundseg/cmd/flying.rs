//! What the flying subcommands (demo, sim, emulate, fly, replay) share:
//! rooms, report folders, the station's vision, Ctrl-C, the live view,
//! the recording header and the printed summary.

use crate::args::{EngineArgs, LiveArgs, RoomArgs};
use groundseg::files::{check_not_input, make_dir, OutputDir, OutputKind};
use groundseg::flight::live::Printer;
use groundseg::flight::FlightLog;
use groundseg::frame::save_rgb;
use groundseg::scene::room::Room;
use groundseg::station::net::{Both, Observer, Quiet};
use groundseg::station::record::Recorder;
use groundseg::station::view::LiveView;
use groundseg::station::vision::Vision;
use groundseg::station::PilotParams;
use groundseg::{Error, Method};
use std::net::SocketAddr;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The built-in room of `demo` (compiled in).
const DEMO_ROOM: &str = include_str!("../../../../fixtures/flight/demo-room.toml");
/// The seed of the built-in room's textures.
const DEMO_SEED: u64 = 2016;

/// The room and its texture seed: the file's, the seed's, or the built-in one.
pub fn load_room(args: &RoomArgs) -> anyhow::Result<(Room, u64)> {
    Ok(match (&args.room, args.seed) {
        (Some(p), _) => (Room::load(p)?, DEMO_SEED),
        (None, Some(s)) => (Room::from_seed(s), s),
        (None, None) => {
            let room: Room =
                toml::from_str(DEMO_ROOM).map_err(|e| Error::param("room", e.to_string()))?;
            (room, DEMO_SEED)
        }
    })
}

/// Stages a flight report folder (`files::OutputDir`), checked against
/// the run's input files before the flight starts.
pub fn stage_report(
    out: &Path,
    force: bool,
    inputs: &[&Path],
    record: Option<&Path>,
) -> anyhow::Result<OutputDir> {
    if let Some(rec) = record {
        check_record(rec, inputs)?;
        let r = groundseg::files::resolve(rec);
        if r.starts_with(groundseg::files::resolve(out)) {
            let why = format!("{} is inside the report folder, which is replaced", rec.display());
            return Err(Error::param("record", why).into());
        }
    }
    Ok(OutputDir::stage("out", out, OutputKind::Flight, force, inputs)?)
}

/// Checks a recording's file before the flight: not an input, writable.
pub fn check_record(rec: &Path, inputs: &[&Path]) -> anyhow::Result<()> {
    check_not_input("record", rec, inputs)?;
    groundseg::station::record::check_target(rec)?;
    Ok(())
}

/// The station's vision on the engine the arguments open.
pub fn vision(engine: &EngineArgs, method: Method) -> anyhow::Result<Vision> {
    let engine = engine.open()?;
    eprintln!("backend: {}, method: {method}", engine.backend_name());
    Ok(Vision::new(engine, method))
}

/// A flag set by Ctrl-C (the station lands); a second Ctrl-C ends the process at once.
pub fn ctrl_c() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let _ = ctrlc::set_handler(move || {
        if s.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("Ctrl-C: landing (again to quit now)");
    });
    stop
}

/// Starts the live view when asked, and prints its address.
fn live_view(addr: Option<SocketAddr>) -> anyhow::Result<Option<LiveView>> {
    let Some(addr) = addr else { return Ok(None) };
    let view = LiveView::start(addr)
        .map_err(|e| Error::param("view", format!("cannot serve on {addr}: {e}")))?;
    println!("live view: {}", view.url());
    Ok(Some(view))
}

/// The recording's header: what `replay` needs to fly the same way.
pub fn record_header(
    method: Method,
    engine: &EngineArgs,
    pilot: &PilotParams,
) -> anyhow::Result<serde_json::Value> {
    Ok(serde_json::json!({
        "groundseg": env!("CARGO_PKG_VERSION"),
        "method": method.name(),
        "params": engine.params()?,
        "pilot": pilot,
    }))
}

/// Runs `f` with the printer, the live view's observer and the recorder, each when asked for.
pub fn observed<T>(
    printer: &mut Printer,
    live: &LiveArgs,
    header: serde_json::Value,
    columns: u32,
    f: impl FnOnce(&mut dyn Observer) -> groundseg::error::Result<T>,
) -> anyhow::Result<T> {
    let view = live_view(live.view)?;
    let mut recorder = match &live.record {
        Some(p) => Some(Recorder::create(p, &header)?),
        None => None,
    };
    let mut view_observer = view.as_ref().map(|v| v.observer().columns(columns));
    let result = {
        let (mut quiet, mut quiet2) = (Quiet, Quiet);
        let v: &mut dyn Observer = match view_observer.as_mut() {
            Some(o) => o,
            None => &mut quiet,
        };
        let r: &mut dyn Observer = match recorder.as_mut() {
            Some(o) => o,
            None => &mut quiet2,
        };
        let mut rest = Both(v, r);
        f(&mut Both(printer, &mut rest))
    };
    if let Some(r) = recorder {
        r.finish()?;
        if let Some(p) = &live.record {
            println!("recording: {} (groundseg replay {})", p.display(), p.display());
        }
    }
    Ok(result?)
}

/// Prints a flight's summary.
pub fn print_summary(log: &FlightLog) {
    let s = &log.summary;
    let ms = |v: Option<f64>| v.map_or("-".into(), |v| format!("{:.0} ms", v * 1e3));
    println!("summary:");
    println!("  in the air        {:.1} s", s.flight_time);
    println!("  distance flown    {:.2} m (mean {:.2} m/s)", s.distance, s.mean_speed);
    println!(
        "  collisions        {}{}",
        s.collisions,
        s.first_collision.map_or(String::new(), |t| format!(" (first at {t:.1} s)"))
    );
    for c in &log.collisions {
        println!(
            "    {:6.1} s  {} at ({:.2}, {:.2}) m, {:.2} m/s",
            c.time, c.what, c.at[0], c.at[1], c.speed
        );
    }
    println!(
        "  frames            {} segmented, {} dropped, {:.1} per second",
        s.processed, s.dropped, s.fps
    );
    println!("  frame to command  p50 {}, p99 {}", ms(s.latency_p50), ms(s.latency_p99));
    println!("  bottom refreshes  {}", s.refreshes);
    println!(
        "  stale forward     {} (forward commands from a frame older than the bound)",
        s.stale_forward
    );
}

/// Writes the overlay frames a flight kept, as `frames/<seconds>.png`.
pub fn write_frames(out: &Path, frames: &[(f64, image::RgbImage)]) -> anyhow::Result<Vec<String>> {
    make_dir(&out.join("frames"))?;
    let mut names = Vec::new();
    for (t, img) in frames {
        let name = format!("{:07.2}.png", t);
        save_rgb(&out.join("frames").join(&name), img)?;
        names.push(name);
    }
    Ok(names)
}

/// A flight that segmented no front frame measured nothing of the vision:
/// said so, and the run exits non-zero (after its report is written).
pub fn nothing_segmented(processed: u64, what: &str) -> anyhow::Result<()> {
    if processed == 0 {
        return Err(Error::NothingMeasured(format!(
            "{what} segmented no front frame (too short, or no bottom reference was taken): it measured nothing of the vision"
        ))
        .into());
    }
    Ok(())
}

//! The flying subcommands: demo (the main job), sim, emulate and fly.
//! Parsing and printing only.

use super::{open_engine, EngineArgs};
use groundseg::drone::Ports;
use groundseg::emulator::net::{Faults, Server};
use groundseg::emulator::EmulatorConfig;
use groundseg::files::{check_not_input, make_dir, OutputDir, OutputKind};
use groundseg::flight::live::{demo, DemoSpec, Printer};
use groundseg::flight::report::write_flight;
use groundseg::flight::{fly as fly_lockstep, start_pose, FlightLog, FlightSpec};
use groundseg::frame::save_rgb;
use groundseg::scene::room::Room;
use groundseg::station::net::{fly, Both, LinkConfig, Observer, Quiet};
use groundseg::station::record::{read, replay, Recorder};
use groundseg::station::view::LiveView;
use groundseg::station::vision::Vision;
use groundseg::station::PilotParams;
use groundseg::{Error, Method};
use serde::Deserialize;
use std::net::{IpAddr, SocketAddr};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Where the room comes from.
#[derive(clap::Args, Clone)]
pub struct RoomArgs {
    /// Room description (TOML).
    #[arg(long, conflicts_with = "seed")]
    pub room: Option<PathBuf>,
    /// Generate the room from this seed (also seeds textures and noise).
    #[arg(long)]
    pub seed: Option<u64>,
}

/// How the station flies.
#[derive(clap::Args, Clone)]
pub struct PilotArgs {
    /// The segmentation method.
    #[arg(long, default_value = "hsv-outlier")]
    pub method: String,
    /// Pilot parameter file (TOML: fresh, link_timeout, [steer], [refresh]).
    #[arg(long)]
    pub pilot: Option<PathBuf>,
}

/// The built-in room of `demo` (compiled in).
const DEMO_ROOM: &str = include_str!("../../../fixtures/flight/demo-room.toml");
/// The seed of the built-in room's textures.
const DEMO_SEED: u64 = 2016;

fn load_room(args: &RoomArgs) -> Result<(Room, u64), Error> {
    match (&args.room, args.seed) {
        (Some(p), _) => Ok((Room::load(p)?, DEMO_SEED)),
        (None, Some(s)) => Ok((Room::from_seed(s), s)),
        (None, None) => {
            let room: Room =
                toml::from_str(DEMO_ROOM).map_err(|e| Error::param("room", e.to_string()))?;
            Ok((room, DEMO_SEED))
        }
    }
}

fn load_pilot(path: &Option<PathBuf>) -> Result<PilotParams, Error> {
    let Some(p) = path else {
        return Ok(PilotParams::default());
    };
    let text = groundseg::files::read_text(p)?;
    let params =
        PilotParams::deserialize(toml::Deserializer::new(&text)).map_err(|e| Error::Dataset {
            path: p.clone(),
            reason: e.to_string().trim().replace('\n', " "),
        })?;
    params.validate().map_err(|reason| Error::Dataset {
        path: p.clone(),
        reason,
    })?;
    Ok(params)
}

/// Checks an optional `--seconds`: finite, more than 0, at most a day.
fn check_seconds(seconds: Option<f64>) -> Result<(), Error> {
    match seconds {
        Some(s) if !(s > 0.0 && s <= 86400.0) => Err(Error::param(
            "seconds",
            format!("{s}: more than 0, at most 86400"),
        )),
        _ => Ok(()),
    }
}

/// Checks a navdata port: video and AT take the next two, so at most 65533
/// (0: free ports, for the emulator).
fn check_port(port: u16) -> Result<(), Error> {
    if port > u16::MAX - 2 {
        return Err(Error::param(
            "port",
            format!("{port}: video and AT take the next two ports, so at most 65533"),
        ));
    }
    Ok(())
}

/// Stages a flight report folder (`files::OutputDir`), checked against
/// the run's input files before the flight starts.
fn stage_report(
    out: &Path,
    force: bool,
    inputs: [&Option<PathBuf>; 3],
    record: Option<&Path>,
) -> Result<OutputDir, Error> {
    let inputs: Vec<&Path> = inputs.into_iter().filter_map(|p| p.as_deref()).collect();
    if let Some(rec) = record {
        check_not_input("record", rec, &inputs)?;
        groundseg::station::record::check_target(rec)?;
        let r = groundseg::files::resolve(rec);
        if r.starts_with(groundseg::files::resolve(out)) {
            return Err(Error::param(
                "record",
                format!(
                    "{} is inside the report folder, which is replaced",
                    rec.display()
                ),
            ));
        }
    }
    OutputDir::stage("out", out, OutputKind::Flight, force, &inputs)
}

fn vision(engine: &EngineArgs, method: &str) -> Result<Vision, Error> {
    let method = Method::parse(method)?;
    let engine = open_engine(engine)?;
    eprintln!("backend: {}, method: {method}", engine.backend_name());
    Ok(Vision::new(engine, method))
}

fn ctrl_c() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    // A second Ctrl-C ends the process at once.
    let _ = ctrlc::set_handler(move || {
        if s.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("Ctrl-C: landing (again to quit now)");
    });
    stop
}

/// Starts the live view when asked, and prints its address.
fn live_view(addr: Option<SocketAddr>) -> Result<Option<LiveView>, Error> {
    let Some(addr) = addr else { return Ok(None) };
    let view = LiveView::start(addr)
        .map_err(|e| Error::param("view", format!("cannot serve on {addr}: {e}")))?;
    println!("live view: {}", view.url());
    Ok(Some(view))
}

/// What a live flight writes beside its printing.
#[derive(clap::Args, Clone)]
pub struct LiveArgs {
    /// Serve the live view (a web page of the newest frame and command) on ADDR, e.g. 127.0.0.1:8080.
    #[arg(long)]
    pub view: Option<SocketAddr>,
    /// Record the flight (navdata, video, AT sent, results, ticks) into FILE, for `groundseg replay`.
    #[arg(long)]
    pub record: Option<PathBuf>,
}

/// The recording's header: what `replay` needs to fly the same way.
fn record_header(
    method: &str,
    engine: &EngineArgs,
    pilot: &PilotParams,
) -> Result<serde_json::Value, Error> {
    Ok(serde_json::json!({
        "groundseg": env!("CARGO_PKG_VERSION"),
        "method": method,
        "params": super::load_params(&engine.params)?,
        "pilot": pilot,
    }))
}

/// Runs `f` with the printer, the live view's observer and the recorder, each when asked for.
fn observed<T>(
    printer: &mut Printer,
    live: &LiveArgs,
    header: serde_json::Value,
    columns: u32,
    f: impl FnOnce(&mut dyn Observer) -> Result<T, Error>,
) -> Result<T, Error> {
    let view = live_view(live.view)?;
    let mut recorder = match &live.record {
        Some(p) => Some(Recorder::create(p, &header)?),
        None => None,
    };
    let mut view_observer = view.as_ref().map(|v| v.observer().columns(columns));
    let result = {
        let mut quiet = Quiet;
        let mut quiet2 = Quiet;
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
            println!(
                "recording: {} (groundseg replay {})",
                p.display(),
                p.display()
            );
        }
    }
    result
}

fn print_summary(log: &FlightLog) {
    let s = &log.summary;
    let ms = |v: Option<f64>| v.map_or("-".into(), |v| format!("{:.0} ms", v * 1e3));
    println!("summary:");
    println!("  in the air        {:.1} s", s.flight_time);
    println!(
        "  distance flown    {:.2} m (mean {:.2} m/s)",
        s.distance, s.mean_speed
    );
    println!(
        "  collisions        {}{}",
        s.collisions,
        s.first_collision
            .map_or(String::new(), |t| format!(" (first at {t:.1} s)"))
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
    println!(
        "  frame to command  p50 {}, p99 {}",
        ms(s.latency_p50),
        ms(s.latency_p99)
    );
    println!("  bottom refreshes  {}", s.refreshes);
    println!(
        "  stale forward     {} (forward commands from a frame older than the bound)",
        s.stale_forward
    );
}

fn write_frames(out: &Path, frames: &[(f64, image::RgbImage)]) -> Result<Vec<String>, Error> {
    make_dir(&out.join("frames"))?;
    let mut names = Vec::new();
    for (t, img) in frames {
        let name = format!("{:07.2}.png", t);
        save_rgb(&out.join("frames").join(&name), img)?;
        names.push(name);
    }
    Ok(names)
}

/// `groundseg demo` and the bare `cargo run`: a real-time flight over loopback.
#[allow(clippy::too_many_arguments)]
pub fn run_demo(
    seconds: f64,
    size: &str,
    room: &RoomArgs,
    pilot: &PilotArgs,
    engine: &EngineArgs,
    (out, force): (&Path, bool),
    quiet: bool,
    faults: Faults,
    live: &LiveArgs,
) -> Result<(), Error> {
    if !(1.0..=3600.0).contains(&seconds) {
        return Err(Error::param("seconds", format!("{seconds}: 1..3600")));
    }
    let report = stage_report(
        out,
        force,
        [&room.room, &pilot.pilot, &engine.params],
        live.record.as_deref(),
    )?;
    let (room_spec, seed) = load_room(room)?;
    let start = start_pose(&room_spec)
        .ok_or_else(|| Error::param("room", "no clear start near the south wall"))?;
    let spec = DemoSpec {
        room: room_spec,
        seed,
        start,
        seconds,
        size: super::parse_size(size)?,
        pilot: load_pilot(&pilot.pilot)?,
        faults,
        ports: Ports::from_base(0),
    };
    let vision = vision(engine, &pilot.method)?;
    let columns = vision.columns();
    println!(
        "demo: the emulated AR.Drone 2 flies {seconds:.0} s in a {:.1} x {:.1} m room, steered by the station over loopback",
        spec.room.size[0], spec.room.size[1]
    );
    let header = record_header(&pilot.method, engine, &spec.pilot)?;
    let mut printer = Printer::new(!quiet, columns);
    let stop = ctrl_c();
    let (log, _) = observed(&mut printer, live, header, columns, |o| {
        demo(&spec, vision, stop, o)
    })?;
    print_summary(&log);
    let frames = write_frames(report.path(), &printer.frames)?;
    write_flight(
        &log,
        report.path(),
        "groundseg demo: a closed-loop flight",
        columns,
        &frames,
    )?;
    let out = report.commit()?;
    println!("report: {}", out.join("index.html").display());
    nothing_segmented(log.summary.processed, "the flight")
}

/// A flight that segmented no front frame measured nothing of the vision:
/// said so, and the run exits non-zero (after its report is written).
fn nothing_segmented(processed: u64, what: &str) -> Result<(), Error> {
    if processed == 0 {
        return Err(Error::param(
            "seconds",
            format!("{what} segmented no front frame (too short, or no bottom reference was taken): it measured nothing of the vision"),
        ));
    }
    Ok(())
}

/// `groundseg sim`: lock-step flights in generated rooms.
pub fn run_sim(
    size: &str,
    rooms: u32,
    seconds: f64,
    seed: u64,
    engine_ms: f64,
    pilot: &PilotArgs,
    engine: &EngineArgs,
    (out, force): (&Path, bool),
) -> Result<(), Error> {
    if !(1..=1000).contains(&rooms) {
        return Err(Error::param("rooms", format!("{rooms}: 1..1000")));
    }
    if !(1.0..=3600.0).contains(&seconds) {
        return Err(Error::param("seconds", format!("{seconds}: 1..3600")));
    }
    if !(0.0..=2000.0).contains(&engine_ms) {
        return Err(Error::param("engine-ms", format!("{engine_ms}: 0..2000")));
    }
    if seed.checked_add(rooms as u64 - 1).is_none() {
        return Err(Error::param(
            "seed",
            format!("{seed}: seed + rooms - 1 must fit in 64 bits"),
        ));
    }
    let size = super::parse_size(size)?;
    let params = load_pilot(&pilot.pilot)?;
    let method = Method::parse(&pilot.method)?;
    let report = stage_report(out, force, [&None, &pilot.pilot, &engine.params], None)?;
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
        let e = open_engine(engine)?;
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
        write_flight(
            &log,
            &dir,
            &format!("sim room {k} (seed {room_seed})"),
            3,
            &[],
        )?;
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

/// `groundseg emulate`: the fake drone on the network until Ctrl-C.
pub fn run_emulate(
    bind: IpAddr,
    port: u16,
    room: &RoomArgs,
    size: &str,
    seconds: Option<f64>,
) -> Result<(), Error> {
    check_seconds(seconds)?;
    check_port(port)?;
    let (room_spec, seed) = load_room(room)?;
    let start = start_pose(&room_spec)
        .ok_or_else(|| Error::param("room", "no clear start near the south wall"))?;
    let mut config = EmulatorConfig::new(room_spec, seed, start);
    config.size = super::parse_size(size)?;
    let server = Server::start(config, bind, Ports::from_base(port), Faults::default())
        .map_err(|e| Error::param("emulate", format!("cannot start on {bind}:{port}..: {e}")))?;
    let p = server.ports;
    println!(
        "emulating an AR.Drone 2 on {bind}: navdata UDP {}, video TCP {}, AT UDP {}",
        p.navdata, p.video, p.at
    );
    let stop = ctrl_c();
    let t0 = std::time::Instant::now();
    while !stop.load(Ordering::SeqCst) && seconds.is_none_or(|s| t0.elapsed().as_secs_f64() < s) {
        std::thread::sleep(std::time::Duration::from_secs(1));
        if server.ended() {
            break;
        }
        let snap = server.snapshot();
        if let Some(q) = snap.quad {
            println!(
                "{:6.1} s  {:?}  at ({:.2}, {:.2}) m, height {:.2} m, heading {:.0} deg, {} collisions",
                q.time, q.phase, q.position[0], q.position[1], q.position[2], q.yaw_deg, q.collisions.len()
            );
        }
    }
    let finished = server
        .stop()
        .map_err(|e| Error::param("emulate", e.to_string()))?;
    println!("{} commands received", finished.emulator.log().len());
    Ok(())
}

/// `groundseg fly`: the station against a drone (or an emulator) on the network.
pub fn run_fly(
    drone: IpAddr,
    port: u16,
    seconds: Option<f64>,
    pilot: &PilotArgs,
    engine: &EngineArgs,
    live: &LiveArgs,
) -> Result<(), Error> {
    check_seconds(seconds)?;
    check_port(port)?;
    if let Some(rec) = &live.record {
        let inputs: Vec<&Path> = [&pilot.pilot, &engine.params]
            .into_iter()
            .filter_map(|p| p.as_deref())
            .collect();
        check_not_input("record", rec, &inputs)?;
        groundseg::station::record::check_target(rec)?;
    }
    let params = load_pilot(&pilot.pilot)?;
    let vision = vision(engine, &pilot.method)?;
    let columns = vision.columns();
    let link = LinkConfig::new(drone, Ports::from_base(port));
    println!("flying the drone at {drone} (Ctrl-C lands)");
    let header = record_header(&pilot.method, engine, &params)?;
    let mut printer = Printer::new(true, columns);
    let stop = ctrl_c();
    let report = observed(&mut printer, live, header, columns, |o| {
        fly(&link, params, vision, seconds, stop, o)
    })?;
    println!(
        "landed: {} frames segmented, {} dropped, {} refreshes, {} video connections",
        report.processed, report.dropped, report.pilot.refreshes, report.video_connections
    );
    Ok(())
}

/// `groundseg replay`: a recorded flight run back through the station.
pub fn run_replay(
    file: &Path,
    method: Option<&str>,
    pilot: Option<&PathBuf>,
    engine: &EngineArgs,
) -> Result<(), Error> {
    let (header, records) = read(file)?;
    let bad = |reason: String| Error::Dataset {
        path: file.to_path_buf(),
        reason,
    };
    let recorded_method = header["method"]
        .as_str()
        .ok_or_else(|| bad("header: no method".into()))?
        .to_string();
    let params = match pilot {
        Some(_) => load_pilot(&pilot.cloned())?,
        None => serde_json::from_value::<PilotParams>(header["pilot"].clone())
            .map_err(|e| bad(format!("header: pilot: {e}")))?,
    };
    let engine_params = if engine.params.is_none() {
        Some(
            serde_json::from_value::<groundseg::Params>(header["params"].clone())
                .map_err(|e| bad(format!("header: params: {e}")))?,
        )
    } else {
        None
    };
    let method_name = method.unwrap_or(&recorded_method);
    let m = Method::parse(method_name)?;
    let mut e = open_engine(engine)?;
    if let Some(p) = engine_params {
        e = e.with_params(p)?;
    }
    eprintln!("backend: {}, method: {m}", e.backend_name());
    let report = replay(&records, params, Vision::new(e, m))?;
    println!(
        "replayed {} ticks: {} records equal; {} AT datagrams: {} equal; {} results: {} with the recorded decision",
        report.ticks, report.ticks_equal, report.at_datagrams, report.at_equal, report.results, report.results_equal
    );
    if report.ticks == 0 {
        return Err(Error::Dataset {
            path: file.to_path_buf(),
            reason: "the recording holds no tick: there is nothing to compare".into(),
        });
    }
    match &report.first_difference {
        None => println!("the replay equals the recording"),
        Some(d) => println!("first difference: {d}"),
    }
    let same_setup = method.is_none() && pilot.is_none();
    if same_setup && !report.identical() {
        return Err(Error::param(
            "replay",
            format!(
                "{} differs from its replay with the recorded method and parameters",
                file.display()
            ),
        ));
    }
    Ok(())
}

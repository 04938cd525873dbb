//! `groundseg demo` (and the bare `cargo run`): a real-time closed-loop
//! flight of the emulated drone over loopback, with its report.

use super::flying::{ctrl_c, observed, record_header, room_source, vision};
use crate::args::{seconds, EngineArgs, ForceArg, LiveArgs, PilotArgs, RoomArgs, Size};
use groundseg::flight::live::{demo, DemoSpec, Printer};
use groundseg::flight::log::{check_segmented, summary_text};
use groundseg::flight::report::{stage_report, write_demo};
use std::path::PathBuf;

/// The main job's flight.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Seconds of flight before the station lands.
    #[arg(long, default_value = "30", value_parser = seconds)]
    seconds: f64,
    /// Stream size, WIDTHxHEIGHT (even sides). Half the AR.Drone 2's
    /// 640x360, so that a 2-core machine renders, encodes, decodes and
    /// segments in real time.
    #[arg(long, default_value = "320x180")]
    size: Size,
    #[command(flatten)]
    room: RoomArgs,
    #[command(flatten)]
    pilot: PilotArgs,
    #[command(flatten)]
    engine: EngineArgs,
    /// Report folder.
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
    #[command(flatten)]
    force: ForceArg,
    /// Print only the summary.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    live: LiveArgs,
}

impl Args {
    /// The arguments with every flag at its declared default (`cargo run`).
    pub fn defaults() -> Args {
        #[derive(clap::Parser)]
        struct Only {
            #[command(flatten)]
            args: Args,
        }
        <Only as clap::Parser>::parse_from(["demo"]).args
    }
}

/// Runs `demo`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let mut inputs: Vec<&std::path::Path> = a.room.room.iter().map(|p| p.as_path()).collect();
    inputs.extend(a.pilot.pilot.pilot.as_deref());
    inputs.extend(a.engine.inputs());
    if let Some(m) = &a.live.mcap {
        groundseg::station::record::mcap::check_output(m, &inputs)?;
    }
    let report = stage_report(&a.out, a.force.force, &inputs, a.live.record.as_deref())?;
    let mut spec = DemoSpec::from_source(&room_source(&a.room), a.seconds, a.size.pair())?;
    spec.pilot = a.pilot.params()?;
    let vision = vision(&a.engine, a.pilot.method)?;
    let columns = vision.columns();
    println!(
        "demo: the emulated AR.Drone 2 flies {:.0} s in a {:.1} x {:.1} m room, steered by the station over loopback",
        a.seconds, spec.room.size[0], spec.room.size[1]
    );
    let header = record_header(a.pilot.method, &a.engine, &spec.pilot)?;
    let mut printer = Printer::new(!a.quiet, columns);
    let stop = ctrl_c();
    let (log, _) = observed(&mut printer, &a.live, header, columns, |o| {
        demo(&spec, vision, stop, o)
    })?;
    print!("{}", summary_text(&log));
    write_demo(&log, report.path(), columns, &printer.frames)?;
    let out = report.commit()?;
    println!("report: {}", out.join("index.html").display());
    Ok(check_segmented(log.summary.processed, "the flight")?)
}

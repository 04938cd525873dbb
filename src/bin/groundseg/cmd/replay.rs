//! `groundseg replay`: a recorded flight run back through the station.

use crate::args::{method, EngineArgs};
use groundseg::station::record::{replay_file, RecordReader, ReplaySetup};
use groundseg::station::vision::Vision;
use groundseg::station::PilotParams;
use groundseg::Method;
use std::path::PathBuf;

/// Runs a recorded flight back through the station offline.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The recording.
    file: PathBuf,
    /// Another method than the recorded one.
    #[arg(long, value_parser = method)]
    method: Option<Method>,
    /// Another pilot file than the recorded parameters.
    #[arg(long)]
    pilot: Option<PathBuf>,
    #[command(flatten)]
    engine: EngineArgs,
}

/// Runs `replay`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let file = a.file.as_path();
    let (header, _) = RecordReader::open(file)?;
    let pilot = a.pilot.as_deref().map(PilotParams::load).transpose()?;
    let own_params = a.engine.params.is_some();
    let setup = ReplaySetup::from_header(&header, a.method, pilot, own_params)?;
    let mut e = a.engine.open()?;
    if let Some(p) = setup.params.clone() {
        e = e.with_params(p)?;
    }
    eprintln!("backend: {}, method: {}", e.backend_name(), setup.method);
    // Read one record at a time: memory does not grow with the recording.
    let report = replay_file(file, setup.pilot.clone(), Vision::new(e, setup.method))?;
    println!("{}", report.counts());
    report.check_ticks(file)?;
    println!("{}", report.outcome());
    Ok(setup.verdict(&report, file)?)
}

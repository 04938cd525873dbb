//! `groundseg replay`: a recorded flight run back through the station.

use crate::args::{method, EngineArgs};
use groundseg::station::record::{read, replay};
use groundseg::station::vision::Vision;
use groundseg::station::PilotParams;
use groundseg::{Error, Method};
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
    let (header, records) = read(file)?;
    let bad = |reason: String| Error::Recording {
        path: file.to_path_buf(),
        reason,
    };
    let recorded_method = header["method"]
        .as_str()
        .ok_or_else(|| bad("header: no method".into()))?
        .to_string();
    let params = match &a.pilot {
        Some(p) => PilotParams::load(p)?,
        None => serde_json::from_value::<PilotParams>(header["pilot"].clone())
            .map_err(|e| bad(format!("header: pilot: {e}")))?,
    };
    let engine_params = if a.engine.params.is_none() {
        Some(
            serde_json::from_value::<groundseg::Params>(header["params"].clone())
                .map_err(|e| bad(format!("header: params: {e}")))?,
        )
    } else {
        None
    };
    let m = match a.method {
        Some(m) => m,
        None => Method::parse(&recorded_method)?,
    };
    let mut e = a.engine.open()?;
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
        return Err(bad("the recording holds no tick: there is nothing to compare".into()).into());
    }
    match &report.first_difference {
        None => println!("the replay equals the recording"),
        Some(d) => println!("first difference: {d}"),
    }
    let same_setup = a.method.is_none() && a.pilot.is_none();
    if same_setup && !report.identical() {
        let why = format!(
            "{} differs from its replay with the recorded method and parameters",
            file.display()
        );
        return Err(Error::param("replay", why).into());
    }
    Ok(())
}

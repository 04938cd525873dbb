//! `groundseg fly`: the station against a drone (or an emulator) on the network.

use super::flying::{ctrl_c, observed, record_header, vision};
use crate::args::{port, seconds, EngineArgs, LiveArgs, PilotArgs};
use groundseg::drone::Ports;
use groundseg::flight::live::Printer;
use groundseg::station::net::{fly, verdict, LinkConfig};
use std::net::IpAddr;

/// The ground station flying a drone.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The drone's address.
    #[arg(long, default_value = "192.168.1.1")]
    drone: IpAddr,
    /// Its navdata port; video and AT are the next two.
    #[arg(long, default_value = "5554", value_parser = port)]
    port: u16,
    /// Land after this many seconds.
    #[arg(long, value_parser = seconds)]
    seconds: Option<f64>,
    #[command(flatten)]
    pilot: PilotArgs,
    #[command(flatten)]
    engine: EngineArgs,
    #[command(flatten)]
    live: LiveArgs,
}

/// Runs `fly`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let mut inputs: Vec<&std::path::Path> =
        a.pilot.pilot.pilot.iter().map(|p| p.as_path()).collect();
    inputs.extend(a.engine.inputs());
    if let Some(rec) = &a.live.record {
        groundseg::station::record::check_output(rec, &inputs)?;
    }
    if let Some(m) = &a.live.mcap {
        groundseg::station::record::mcap::check_output(m, &inputs)?;
    }
    let params = a.pilot.params()?;
    let link_timeout = params.link_timeout;
    let vision = vision(&a.engine, a.pilot.method)?;
    let columns = vision.columns();
    let link = LinkConfig::new(a.drone, Ports::from_base(a.port));
    println!("flying the drone at {} (Ctrl-C lands)", a.drone);
    let header = record_header(a.pilot.method, &a.engine, &params)?;
    let mut printer = Printer::new(true, columns);
    let stop = ctrl_c();
    let report = observed(&mut printer, &a.live, header, columns, |o| {
        fly(&link, params, vision, a.seconds, stop, o)
    })?;
    println!(
        "landed: {} frames segmented, {} dropped, {} refreshes, {} video connections",
        report.processed, report.dropped, report.pilot.refreshes, report.video_connections
    );
    // Non-zero when it came down for link loss or an emergency, or flew
    // without segmenting a frame: the summary above, then why.
    verdict(&report, link_timeout)?;
    Ok(())
}

//! What the flying subcommands (demo, sim, emulate, fly, replay) share:
//! rooms, the station's vision, Ctrl-C, the recording header and the
//! observers of a live flight, with their printing.

use crate::args::{EngineArgs, LiveArgs, RoomArgs};
use groundseg::flight::live::Printer;
use groundseg::flight::observers::Observers;
use groundseg::scene::room_source::RoomSource;
use groundseg::station::record::Header;
use groundseg::station::vision::Vision;
use groundseg::station::PilotParams;
use groundseg::Method;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Where `--room` and `--seed` say the room comes from: the file's room,
/// the seed's, or the built-in one.
pub fn room_source(args: &RoomArgs) -> RoomSource {
    RoomSource::new(args.room.as_deref(), args.seed)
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

/// The recording's header: what `replay` needs to fly the same way.
pub fn record_header(
    method: Method,
    engine: &EngineArgs,
    pilot: &PilotParams,
) -> anyhow::Result<Header> {
    Ok(Header::new(method, engine.params()?, pilot.clone()))
}

/// Runs `f` with the printer, the live view and the recorder, each when
/// asked for, printing the view's address and the recording's name.
pub fn observed<T>(
    printer: &mut Printer,
    live: &LiveArgs,
    header: Header,
    columns: u32,
    f: impl FnOnce(&mut dyn groundseg::station::net::Observer) -> groundseg::error::Result<T>,
) -> anyhow::Result<T> {
    let mut observers = Observers::serve(live.view, columns)?;
    if let Some(url) = observers.view_url() {
        println!("live view: {url}");
    }
    observers.record(live.record.as_deref(), &header)?;
    observers.record_mcap(live.mcap.as_deref())?;
    let flown = observers.run(printer, f);
    if let Some(p) = observers.finish()? {
        println!(
            "recording: {} (groundseg replay {})",
            p.display(),
            p.display()
        );
    }
    Ok(flown?)
}

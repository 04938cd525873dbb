//! `groundseg emulate`: the fake AR.Drone 2 on the network until Ctrl-C.

use super::flying::{ctrl_c, room_source};
use crate::args::{port, seconds, RoomArgs, Size};
use groundseg::drone::Ports;
use groundseg::emulator::net::{Faults, Server};
use groundseg::emulator::EmulatorConfig;
use groundseg::flight::clear_start;
use groundseg::Error;
use std::net::IpAddr;
use std::sync::atomic::Ordering;

/// A fake AR.Drone 2 on the network.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Address to bind.
    #[arg(long, default_value = "127.0.0.1")]
    bind: IpAddr,
    /// Navdata port; video and AT are the next two (0: free ports).
    #[arg(long, default_value = "5554", value_parser = port)]
    port: u16,
    #[command(flatten)]
    room: RoomArgs,
    /// Stream size.
    #[arg(long, default_value = "640x360")]
    size: Size,
    /// Stop after this many seconds.
    #[arg(long, value_parser = seconds)]
    seconds: Option<f64>,
}

/// Runs `emulate`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let (room, seed) = room_source(&a.room).load()?;
    let start = clear_start(&room)?;
    let mut config = EmulatorConfig::new(room, seed, start);
    config.size = a.size.pair();
    let (bind, base) = (a.bind, a.port);
    let server = Server::start(config, bind, Ports::from_base(base), Faults::default())
        .map_err(|e| Error::param("emulate", format!("cannot start on {bind}:{base}..: {e}")))?;
    let p = server.ports;
    println!(
        "emulating an AR.Drone 2 on {bind}: navdata UDP {}, video TCP {}, AT UDP {}",
        p.navdata, p.video, p.at
    );
    let stop = ctrl_c();
    let t0 = std::time::Instant::now();
    while !stop.load(Ordering::SeqCst) && a.seconds.is_none_or(|s| t0.elapsed().as_secs_f64() < s) {
        std::thread::sleep(std::time::Duration::from_secs(1));
        if server.ended() {
            break;
        }
        if let Some(q) = server.snapshot().quad {
            println!(
                "{:6.1} s  {:?}  at ({:.2}, {:.2}) m, height {:.2} m, heading {:.0} deg, {} collisions",
                q.time, q.phase, q.position[0], q.position[1], q.position[2], q.yaw_deg, q.collisions.len()
            );
        }
    }
    let finished = server
        .stop()
        .map_err(|e| Error::param("emulate", e.to_string()))?;
    let counts = finished.emulator.counts();
    println!(
        "{} commands received, {} obeyed",
        counts.received, counts.obeyed
    );
    Ok(())
}

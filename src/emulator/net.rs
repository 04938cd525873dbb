//! The emulator on the network, in real time: navdata on UDP (the client
//! sends any datagram to start the stream; packets go to the newest
//! client), AT commands on UDP, PaVE video on TCP (the newest connection
//! gets the stream), one tick every `tick` seconds of wall clock. Faults
//! can be injected on what crosses the wire (docs/PROTOCOL.md, "Faults").

use super::drone::{Emulator, EmulatorConfig, Received};
use super::model::Quadrotor;
use crate::drone::pave;
pub use crate::drone::Ports;
use crate::scene::room::Rng;
use std::io::{ErrorKind, Write};
use std::net::{IpAddr, SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Faults injected on the wire.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Faults {
    /// Share of UDP datagrams (navdata out, AT in) dropped.
    pub drop: f64,
    /// Share of navdata datagrams sent twice.
    pub duplicate: f64,
    /// Share of navdata datagrams held back and sent after the next one.
    pub reorder: f64,
    /// No video frames in this window of emulator seconds (start, length).
    pub stall: Option<(f64, f64)>,
    /// The video connection is cut in the middle of the first frame at or after these seconds.
    pub cut_video_at: Option<f64>,
    /// The payload of this frame (counted from 1) is garbled after its first bytes.
    pub corrupt_frame: Option<u64>,
    /// Seed of the fault draws.
    pub seed: u64,
}

/// What the server saw, shared while it runs.
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    /// The flight state.
    pub quad: Option<Quadrotor>,
    /// Video connections accepted.
    pub video_connections: u32,
    /// Navdata clients seen.
    pub navdata_clients: u32,
}

/// What the server gives back when it stops.
pub struct Finished {
    /// The emulator, with its log and its flight.
    pub emulator: Emulator,
    /// Trajectory: emulator seconds, x, y, height, yaw.
    pub samples: Vec<(f64, [f64; 3], f64)>,
    /// Video connections accepted.
    pub video_connections: u32,
    /// Datagrams and frames the faults dropped, duplicated, held back, stalled.
    pub faulted: [u64; 4],
}

/// A running server.
pub struct Server {
    /// The ports bound.
    pub ports: Ports,
    stop: Arc<AtomicBool>,
    snapshot: Arc<Mutex<Snapshot>>,
    thread: Option<JoinHandle<std::io::Result<Finished>>>,
}

impl Server {
    /// Binds the three ports on `ip` and starts the emulator's clock.
    pub fn start(
        config: EmulatorConfig,
        ip: IpAddr,
        ports: Ports,
        faults: Faults,
    ) -> std::io::Result<Server> {
        let emulator = Emulator::new(config).map_err(|e| std::io::Error::other(e.to_string()))?;
        let navdata = UdpSocket::bind(SocketAddr::new(ip, ports.navdata))?;
        let at = UdpSocket::bind(SocketAddr::new(ip, ports.at))?;
        let video = TcpListener::bind(SocketAddr::new(ip, ports.video))?;
        navdata.set_nonblocking(true)?;
        at.set_nonblocking(true)?;
        video.set_nonblocking(true)?;
        let bound = Ports {
            navdata: navdata.local_addr()?.port(),
            video: video.local_addr()?.port(),
            at: at.local_addr()?.port(),
        };
        let stop = Arc::new(AtomicBool::new(false));
        let snapshot = Arc::new(Mutex::new(Snapshot::default()));
        let (s, snap) = (stop.clone(), snapshot.clone());
        let thread = std::thread::Builder::new()
            .name("emulator".into())
            .spawn(move || {
                Loop {
                    emulator,
                    navdata,
                    at,
                    video,
                    faults,
                    stop: s,
                    snapshot: snap,
                }
                .run()
            })?;
        Ok(Server {
            ports: bound,
            stop,
            snapshot,
            thread: Some(thread),
        })
    }

    /// The state now.
    pub fn snapshot(&self) -> Snapshot {
        self.snapshot.lock().map(|s| s.clone()).unwrap_or_default()
    }

    /// Whether the server thread has ended (an I/O error).
    pub fn ended(&self) -> bool {
        self.thread.as_ref().is_none_or(|t| t.is_finished())
    }

    /// Stops the clock and gives back the emulator.
    pub fn stop(mut self) -> std::io::Result<Finished> {
        self.stop.store(true, Ordering::SeqCst);
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(std::io::Error::other("the emulator thread panicked")),
            None => Err(std::io::Error::other("the emulator was stopped before")),
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[derive(Default)]
struct Progress {
    samples: Vec<(f64, [f64; 3], f64)>,
    video_connections: u32,
    faulted: [u64; 4],
}

struct Loop {
    emulator: Emulator,
    navdata: UdpSocket,
    at: UdpSocket,
    video: TcpListener,
    faults: Faults,
    stop: Arc<AtomicBool>,
    snapshot: Arc<Mutex<Snapshot>>,
}

impl Loop {
    fn run(mut self) -> std::io::Result<Finished> {
        let tick = Duration::from_secs_f64(self.emulator.config().tick);
        let mut rng = Rng::new(self.faults.seed);
        let mut draw = move || rng.range(0.0, 1.0);
        let mut client: Option<SocketAddr> = None;
        let mut stream: Option<TcpStream> = None;
        let mut held: Option<Vec<u8>> = None;
        let mut cut_done = false;
        let mut frames_sent: u64 = 0;
        let mut finished = Progress::default();
        let mut navdata_clients = 0;
        let mut buf = vec![0u8; 65536];
        let mut deadline = Instant::now();
        while !self.stop.load(Ordering::SeqCst) {
            // Navdata clients: any datagram (the handshake) starts the stream.
            while let Ok((_, from)) = self.navdata.recv_from(&mut buf) {
                if client != Some(from) {
                    navdata_clients += 1;
                }
                client = Some(from);
            }
            // AT commands.
            loop {
                match self.at.recv_from(&mut buf) {
                    Ok((n, _)) => {
                        if draw() < self.faults.drop {
                            finished.faulted[0] += 1;
                            continue;
                        }
                        self.emulator.receive(&buf[..n]);
                    }
                    Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                    Err(e) if e.kind() == ErrorKind::ConnectionReset => continue,
                    Err(e) => return Err(e),
                }
            }
            // The newest video connection gets the stream.
            while let Ok((s, _)) = self.video.accept() {
                s.set_nodelay(true)?;
                s.set_write_timeout(Some(Duration::from_millis(200)))?;
                stream = Some(s);
                finished.video_connections += 1;
            }
            let out = self
                .emulator
                .tick()
                .map_err(|e| std::io::Error::other(e.to_string()))?;
            if let (Some(packet), Some(to)) = (out.navdata, client) {
                let send = |p: &[u8]| {
                    let _ = self.navdata.send_to(p, to);
                };
                if draw() < self.faults.drop {
                    finished.faulted[0] += 1;
                } else if draw() < self.faults.reorder && held.is_none() {
                    held = Some(packet);
                    finished.faulted[2] += 1;
                } else {
                    send(&packet);
                    if let Some(h) = held.take() {
                        send(&h);
                    }
                    if draw() < self.faults.duplicate {
                        send(&packet);
                        finished.faulted[1] += 1;
                    }
                }
            }
            if let Some(frame) = out.video {
                let time = frame.time;
                let stalled = self
                    .faults
                    .stall
                    .is_some_and(|(s, len)| time >= s && time < s + len);
                if stalled {
                    finished.faulted[3] += 1;
                } else if let Some(s) = stream.as_mut() {
                    frames_sent += 1;
                    let mut payload = frame.pave.payload.clone();
                    if self.faults.corrupt_frame == Some(frames_sent) {
                        for (i, b) in payload.iter_mut().enumerate().skip(8) {
                            *b ^= (i as u8).wrapping_mul(37) | 1;
                        }
                    }
                    let bytes = pave::encode(&frame.pave.header, &payload);
                    let cut = !cut_done && self.faults.cut_video_at.is_some_and(|t| time >= t);
                    let result = if cut {
                        cut_done = true;
                        let _ = s.write_all(&bytes[..bytes.len() / 2]);
                        let _ = s.shutdown(std::net::Shutdown::Both);
                        Err(std::io::Error::other("cut"))
                    } else {
                        s.write_all(&bytes)
                    };
                    if result.is_err() {
                        stream = None;
                    }
                }
            }
            let q = self.emulator.quad();
            finished
                .samples
                .push((self.emulator.time(), q.position, q.yaw_deg));
            if let Ok(mut snap) = self.snapshot.lock() {
                snap.quad = Some(q.clone());
                snap.video_connections = finished.video_connections;
                snap.navdata_clients = navdata_clients;
            }
            deadline += tick;
            let now = Instant::now();
            if deadline > now {
                std::thread::sleep(deadline - now);
            } else if now - deadline > tick * 10 {
                deadline = now; // far behind (a slow machine): do not race to catch up
            }
        }
        Ok(Finished {
            emulator: self.emulator,
            samples: finished.samples,
            video_connections: finished.video_connections,
            faulted: finished.faulted,
        })
    }
}

/// The commands of a log received in a window of emulator seconds.
pub fn received_between(log: &[Received], from: f64, to: f64) -> impl Iterator<Item = &Received> {
    log.iter().filter(move |r| r.time >= from && r.time < to)
}

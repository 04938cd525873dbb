//! The station on the network, in real time (`groundseg fly`, `demo`).
//!
//! Threads: navdata (UDP, connected to the drone's address so only its
//! packets are read; the handshake is sent again after `navdata_timeout`
//! of silence), video (TCP, reconnecting after `video_retry` when the
//! connection drops), the engine (always the newest front frame: a frame
//! that waits is replaced by a newer one and counted as dropped; bottom
//! frames are queued), and the main loop, which owns the `Station`, ticks
//! every 30 ms and sends the AT datagrams.

use super::vision::{Seen, Vision};
use super::{Job, LinkStats, Pilot, PilotParams, PilotStats, Station, TickRecord};
use crate::drone::navdata::HANDSHAKE;
use crate::drone::Ports;
use crate::error::{Error, Result};
use crate::frame::Frame;
use std::collections::VecDeque;
use std::io::{ErrorKind, Read};
use std::net::{IpAddr, SocketAddr, TcpStream, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// Where the drone is and how patient to be with it.
#[derive(Clone, Debug)]
pub struct LinkConfig {
    /// The drone's address (192.168.1.1 on its own Wi-Fi).
    pub drone: IpAddr,
    /// Its ports.
    pub ports: Ports,
    /// Seconds of navdata silence before the handshake is sent again.
    pub navdata_timeout: f64,
    /// Seconds between video reconnection attempts.
    pub video_retry: f64,
    /// Seconds to wait for the first navdata before giving up.
    pub connect_timeout: f64,
    /// Seconds between ticks (30 ms).
    pub tick: f64,
}

impl LinkConfig {
    /// Defaults for a drone at `drone`.
    pub fn new(drone: IpAddr, ports: Ports) -> LinkConfig {
        LinkConfig {
            drone,
            ports,
            navdata_timeout: 0.5,
            video_retry: 0.3,
            connect_timeout: 10.0,
            tick: 0.03,
        }
    }
}

/// What the main loop hears.
enum Event {
    Navdata(Vec<u8>, Instant),
    Video(Vec<u8>, Instant),
    VideoConnected,
    VideoLost,
    Seen(Box<Seen>),
    BottomUsed,
    EngineError(String),
}

/// Told of every tick and every result, to print, draw or record them.
pub trait Observer {
    /// A tick's command and the pilot after it.
    fn command(&mut self, _command: &TickRecord, _pilot: &Pilot) {}
    /// A front frame's result.
    fn seen(&mut self, _seen: &Seen) {}
    /// Traffic and events for a recording: `kind` is `navdata`, `video`
    /// (bytes received), `at` (a datagram sent), `video-connected`,
    /// `bottom-used` or `land` (no bytes).
    fn traffic(&mut self, _kind: &'static str, _time: f64, _bytes: &[u8]) {}
}

/// An observer that does nothing.
pub struct Quiet;
impl Observer for Quiet {}

/// Two observers told of everything, the first first (print and feed the live view).
pub struct Both<'a>(pub &'a mut dyn Observer, pub &'a mut dyn Observer);

impl Observer for Both<'_> {
    fn command(&mut self, command: &TickRecord, pilot: &Pilot) {
        self.0.command(command, pilot);
        self.1.command(command, pilot);
    }
    fn seen(&mut self, seen: &Seen) {
        self.0.seen(seen);
        self.1.seen(seen);
    }
    fn traffic(&mut self, kind: &'static str, time: f64, bytes: &[u8]) {
        self.0.traffic(kind, time, bytes);
        self.1.traffic(kind, time, bytes);
    }
}

/// What a live flight leaves.
#[derive(Clone, Debug)]
pub struct LiveReport {
    /// Every tick's record.
    pub commands: Vec<TickRecord>,
    /// The pilot's counters.
    pub pilot: PilotStats,
    /// The links' counters.
    pub link: LinkStats,
    /// Front frames segmented.
    pub processed: u64,
    /// Front frames dropped while the engine worked.
    pub dropped: u64,
    /// Video connections made.
    pub video_connections: u32,
    /// Engine milliseconds per segmented frame.
    pub engine_ms: Vec<f64>,
}

#[derive(Default)]
struct Slot {
    front: Option<Job>,
    bottoms: VecDeque<Frame>,
    dropped: u64,
    closed: bool,
}

type Shared = Arc<(Mutex<Slot>, Condvar)>;

fn engine_thread(mut vision: Vision, slot: Shared, events: Sender<Event>) {
    let (lock, wake) = &*slot;
    loop {
        let job = {
            let Ok(mut s) = lock.lock() else { return };
            while !s.closed && s.bottoms.is_empty() && s.front.is_none() {
                s = match wake.wait(s) {
                    Ok(s) => s,
                    Err(_) => return,
                };
            }
            if s.closed {
                return;
            }
            match s.bottoms.pop_front() {
                Some(b) => Job::Bottom(b),
                None => s.front.take().expect("waited for one"),
            }
        };
        let bottom = matches!(job, Job::Bottom(_));
        let event = match vision.run(job) {
            Ok(Some(seen)) => Event::Seen(Box::new(seen)),
            Ok(None) if bottom => Event::BottomUsed,
            Ok(None) => continue,
            Err(e) => Event::EngineError(e.to_string()),
        };
        if events.send(event).is_err() {
            return;
        }
    }
}

fn navdata_thread(
    link: LinkConfig,
    stop: Arc<AtomicBool>,
    events: Sender<Event>,
) -> std::io::Result<()> {
    let any: IpAddr = if link.drone.is_ipv4() {
        [0, 0, 0, 0].into()
    } else {
        std::net::Ipv6Addr::UNSPECIFIED.into()
    };
    let socket = UdpSocket::bind(SocketAddr::new(any, 0))?;
    socket.connect(SocketAddr::new(link.drone, link.ports.navdata))?;
    socket.set_read_timeout(Some(Duration::from_millis(50)))?;
    let mut last = Instant::now() - Duration::from_secs(3600);
    let mut asked = last;
    let mut buf = vec![0u8; 65536];
    while !stop.load(Ordering::SeqCst) {
        let quiet = last.elapsed().as_secs_f64() > link.navdata_timeout;
        if quiet && asked.elapsed().as_secs_f64() > link.navdata_timeout {
            let _ = socket.send(&HANDSHAKE);
            asked = Instant::now();
        }
        match socket.recv(&mut buf) {
            Ok(n) => {
                last = Instant::now();
                if events
                    .send(Event::Navdata(buf[..n].to_vec(), last))
                    .is_err()
                {
                    break;
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::ConnectionRefused
                ) => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

fn video_thread(link: LinkConfig, stop: Arc<AtomicBool>, events: Sender<Event>) {
    let addr = SocketAddr::new(link.drone, link.ports.video);
    let mut buf = vec![0u8; 1 << 16];
    while !stop.load(Ordering::SeqCst) {
        let Ok(mut s) = TcpStream::connect_timeout(&addr, Duration::from_secs(1)) else {
            std::thread::sleep(Duration::from_secs_f64(link.video_retry));
            continue;
        };
        let _ = s.set_read_timeout(Some(Duration::from_millis(100)));
        if events.send(Event::VideoConnected).is_err() {
            return;
        }
        loop {
            if stop.load(Ordering::SeqCst) {
                return;
            }
            match s.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => {
                    if events
                        .send(Event::Video(buf[..n].to_vec(), Instant::now()))
                        .is_err()
                    {
                        return;
                    }
                }
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
                Err(_) => break,
            }
        }
        if events.send(Event::VideoLost).is_err() {
            return;
        }
        std::thread::sleep(Duration::from_secs_f64(link.video_retry));
    }
}

/// Flies the drone at `link` with `vision` until `seconds` have passed (then
/// lands) or `stop` is set (lands: Ctrl-C); returns when it has landed, or
/// when the link is lost.
pub fn fly(
    link: &LinkConfig,
    params: PilotParams,
    vision: Vision,
    seconds: Option<f64>,
    stop: Arc<AtomicBool>,
    observer: &mut dyn Observer,
) -> Result<LiveReport> {
    let io = |e: std::io::Error| Error::param("link", format!("{}: {e}", link.drone));
    params.validate().map_err(|e| Error::param("pilot", e))?;
    let pilot = Pilot::new(params, vision.columns(), vision.needs_bottom());
    let mut station = Station::new(pilot).map_err(|e| Error::param("station", e.to_string()))?;
    let at = UdpSocket::bind(SocketAddr::new(
        if link.drone.is_ipv4() {
            [0, 0, 0, 0].into()
        } else {
            std::net::Ipv6Addr::UNSPECIFIED.into()
        },
        0,
    ))
    .map_err(io)?;
    at.connect(SocketAddr::new(link.drone, link.ports.at))
        .map_err(io)?;

    let threads_stop = Arc::new(AtomicBool::new(false));
    let (tx, rx): (Sender<Event>, Receiver<Event>) = channel();
    let slot: Shared = Arc::new((Mutex::new(Slot::default()), Condvar::new()));
    let mut handles = Vec::new();
    {
        let (l, s, t) = (link.clone(), threads_stop.clone(), tx.clone());
        handles.push(std::thread::spawn(move || {
            let _ = navdata_thread(l, s, t);
        }));
        let (l, s, t) = (link.clone(), threads_stop.clone(), tx.clone());
        handles.push(std::thread::spawn(move || video_thread(l, s, t)));
        let (sl, t) = (slot.clone(), tx.clone());
        handles.push(std::thread::spawn(move || engine_thread(vision, sl, t)));
    }
    drop(tx);

    let t0 = Instant::now();
    let secs = |i: Instant| i.saturating_duration_since(t0).as_secs_f64();
    let tick = Duration::from_secs_f64(link.tick);
    let mut next_tick = t0;
    let mut report = LiveReport {
        commands: Vec::new(),
        pilot: PilotStats::default(),
        link: LinkStats::default(),
        processed: 0,
        dropped: 0,
        video_connections: 0,
        engine_ms: Vec::new(),
    };
    let mut land_asked: Option<f64> = None;
    let mut heard = false;
    let mut last_navdata = t0;
    let mut failure: Option<Error> = None;
    loop {
        // Events until the next tick.
        loop {
            let wait = next_tick.saturating_duration_since(Instant::now());
            let event = match rx.recv_timeout(wait) {
                Ok(e) => e,
                Err(RecvTimeoutError::Timeout) => break,
                Err(RecvTimeoutError::Disconnected) => break,
            };
            match event {
                Event::Navdata(bytes, at_time) => {
                    observer.traffic("navdata", secs(at_time), &bytes);
                    let good = station.stats().navdata;
                    station.on_navdata(&bytes, secs(at_time));
                    // Only a packet the station used is heard: garbage on
                    // the port is silence.
                    if station.stats().navdata > good {
                        heard = true;
                        last_navdata = at_time;
                    }
                }
                Event::Video(bytes, at_time) => {
                    observer.traffic("video", secs(at_time), &bytes);
                    for job in station.on_video(&bytes, secs(at_time)) {
                        let (lock, wake) = &*slot;
                        if let Ok(mut s) = lock.lock() {
                            match job {
                                front @ Job::Front { .. } => {
                                    if s.front.replace(front).is_some() {
                                        s.dropped += 1;
                                    }
                                }
                                Job::Bottom(b) => s.bottoms.push_back(b),
                            }
                        }
                        wake.notify_one();
                    }
                }
                Event::VideoConnected => {
                    report.video_connections += 1;
                    observer.traffic("video-connected", secs(Instant::now()), &[]);
                    if let Err(e) = station.video_restarted() {
                        // No decoder: land, and report it (never leave a flying drone).
                        observer.traffic("land", secs(Instant::now()), &[]);
                        station.pilot_mut().land();
                        failure.get_or_insert(Error::param("video", e.to_string()));
                    }
                }
                Event::VideoLost => {}
                Event::Seen(seen) => {
                    report.processed += 1;
                    report.engine_ms.push(seen.ms);
                    station.pilot_mut().on_result(seen.result);
                    observer.seen(&seen);
                }
                Event::BottomUsed => {
                    observer.traffic("bottom-used", secs(Instant::now()), &[]);
                    station.pilot_mut().on_bottom_used();
                }
                Event::EngineError(e) => {
                    // The engine failed: land, and report it.
                    observer.traffic("land", secs(Instant::now()), &[]);
                    station.pilot_mut().land();
                    failure.get_or_insert(Error::param("engine", e));
                }
            }
        }
        let now = secs(Instant::now());
        if land_asked.is_none()
            && (stop.load(Ordering::SeqCst) || seconds.is_some_and(|s| now >= s))
        {
            observer.traffic("land", now, &[]);
            station.pilot_mut().land();
            land_asked = Some(now);
        }
        if !heard && now > link.connect_timeout {
            failure = Some(Error::param(
                "link",
                format!(
                    "no navdata from {}:{} in {} s",
                    link.drone, link.ports.navdata, link.connect_timeout
                ),
            ));
            break;
        }
        if heard && last_navdata.elapsed().as_secs_f64() > 5.0 {
            failure = Some(Error::param(
                "link",
                format!(
                    "lost: no navdata from {} for 5 s (landing was commanded)",
                    link.drone
                ),
            ));
            break;
        }
        let (datagrams, command) = match station.tick(now) {
            Ok(t) => t,
            Err(e) => {
                // The pilot never asks for what the encoder refuses
                // (`Stick::sendable`); if it did, land and report it: a
                // landing's commands carry no floats.
                observer.traffic("land", now, &[]);
                station.pilot_mut().land();
                failure.get_or_insert(Error::param("AT", e.to_string()));
                next_tick += tick;
                continue;
            }
        };
        for d in &datagrams {
            observer.traffic("at", now, d);
            let _ = at.send(d);
        }
        observer.command(&command, station.pilot());
        report.commands.push(command);
        let phase = station.pilot().phase();
        let landed = phase == super::FlightPhase::Landed;
        if landed || land_asked.is_some_and(|t| now - t > 10.0) {
            break;
        }
        next_tick += tick;
        if Instant::now() > next_tick + tick * 10 {
            next_tick = Instant::now();
        }
    }
    threads_stop.store(true, Ordering::SeqCst);
    {
        let (lock, wake) = &*slot;
        if let Ok(mut s) = lock.lock() {
            s.closed = true;
            report.dropped = s.dropped;
        }
        wake.notify_all();
    }
    for h in handles {
        let _ = h.join();
    }
    report.pilot = station.pilot().stats();
    report.link = station.stats();
    match failure {
        Some(e) => Err(e),
        None => Ok(report),
    }
}

/// Whether a flight that came back ended as it should: landed as asked,
/// with front frames segmented. A landing for link loss or an emergency,
/// or a flight that never segmented a frame, is an error naming why.
pub fn verdict(report: &LiveReport, link_timeout: f64) -> Result<()> {
    if let Some(cause) = report.pilot.landing.filter(|c| !c.planned()) {
        return Err(Error::param("flight", cause.describe(link_timeout)));
    }
    if report.processed == 0 {
        return Err(Error::param(
            "video",
            format!(
                "no front frame was segmented ({} pictures decoded, {} video errors, {} connections)",
                report.link.pictures, report.link.video_errors, report.video_connections
            ),
        ));
    }
    Ok(())
}

//! The live view: a web page of the newest front frame (with its mask
//! overlaid and the decision marked) and of the newest command, served
//! while the station flies (`groundseg demo --view ADDR`, `fly --view`).
//!
//! A tiny HTTP/1.1 server on one thread, no crates beyond std: `/` the
//! page (no external resources; it polls the other two every 200 ms),
//! `/state.json` the newest state, `/frame.png` the newest overlay frame
//! (404 before the first), anything else 404. One response per connection.
//! The observer only stores the overlay; the PNG is encoded lazily, in the
//! server's thread, once per frame.

use super::net::Observer;
use super::vision::{decision_name, Seen};
use super::{Pilot, TickRecord};
use crate::frame::overlay;
use crate::html::escape as esc;
use crate::nav::Decision;
use image::RgbImage;
use serde::Serialize;
use std::collections::VecDeque;
use std::io::{BufRead, BufReader, ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// What `/state.json` says.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ViewState {
    /// Station seconds of the newest tick.
    pub time: f64,
    /// The flight's phase.
    pub phase: String,
    /// The newest segmented frame's decision (left / ahead / right / stop).
    pub decision: Option<String>,
    /// The command sent: `pitch +0.10 yaw -0.20`, or `hover (reason)`.
    pub command: String,
    /// Battery percent.
    pub battery: Option<u32>,
    /// Altitude, metres.
    pub altitude: f64,
    /// Age of the newest result's frame at the newest tick, milliseconds.
    pub frame_age_ms: Option<f64>,
    /// Front frames segmented so far.
    pub segmented: u64,
    /// Front frames segmented in the last second.
    pub segmented_per_s: f64,
    /// Frames dropped during camera switches so far.
    pub discarded: u32,
    /// Bottom reference refreshes so far.
    pub refreshes: u32,
    /// Engine milliseconds of the newest frame.
    pub engine_ms: Option<f64>,
    /// The number of the frame `/frame.png` shows (0: none yet).
    pub frame: u64,
}

#[derive(Default)]
struct Latest {
    state: ViewState,
    image: Option<Arc<RgbImage>>,
    /// The PNG of frame `.0`.
    png: Option<(u64, Arc<Vec<u8>>)>,
}

type Shared = Arc<Mutex<Latest>>;

/// The server; it stops when dropped.
pub struct LiveView {
    addr: SocketAddr,
    shared: Shared,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

/// Feeds a `LiveView` from the station's loop.
pub struct ViewObserver {
    shared: Shared,
    columns: u32,
    recent: VecDeque<Instant>,
    fresh: Option<RgbImage>,
    with_map: bool,
}

impl LiveView {
    /// Serves on `addr` (port 0: a free one).
    pub fn start(addr: SocketAddr) -> std::io::Result<LiveView> {
        let listener = TcpListener::bind(addr)?;
        listener.set_nonblocking(true)?;
        let addr = listener.local_addr()?;
        let shared: Shared = Arc::default();
        let stop = Arc::new(AtomicBool::new(false));
        let (s, st) = (shared.clone(), stop.clone());
        let thread = std::thread::Builder::new()
            .name("live-view".into())
            .spawn(move || serve(listener, s, st))?;
        Ok(LiveView {
            addr,
            shared,
            stop,
            thread: Some(thread),
        })
    }

    /// Where it serves.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's address.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// An observer for the station's loop, naming decisions for 3 columns
    /// (`ViewObserver::columns` for others).
    pub fn observer(&self) -> ViewObserver {
        ViewObserver {
            shared: self.shared.clone(),
            columns: 3,
            recent: VecDeque::new(),
            fresh: None,
            with_map: false,
        }
    }

    /// The newest state.
    pub fn state(&self) -> ViewState {
        self.shared
            .lock()
            .map(|l| l.state.clone())
            .unwrap_or_default()
    }
}

impl Drop for LiveView {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl ViewObserver {
    /// Forgets the segmented frames more than a second before `now`.
    fn forget(&mut self, now: Instant) {
        while self
            .recent
            .front()
            .is_some_and(|&t| now.duration_since(t) > Duration::from_secs(1))
        {
            self.recent.pop_front();
        }
    }

    /// Names decisions for masks split into `columns`.
    pub fn columns(mut self, columns: u32) -> ViewObserver {
        self.columns = columns.max(1);
        self
    }
}

impl Observer for ViewObserver {
    fn command(&mut self, c: &TickRecord, pilot: &Pilot) {
        let command = match (c.stick, c.reason) {
            (Some(s), _) => format!("pitch {:+.2} yaw {:+.2}", s.pitch, s.yaw),
            (None, Some(r)) => format!("hover ({r})"),
            (None, None) => "hover".into(),
        };
        let stats = pilot.stats();
        self.forget(Instant::now());
        // The newest overlay gets the planner's map beside it.
        self.with_map = pilot.avoidance().is_some();
        let composed = self
            .fresh
            .take()
            .zip(pilot.avoidance())
            .map(|(img, a)| Arc::new(a.beside(&img)));
        let Ok(mut l) = self.shared.lock() else {
            return;
        };
        if let Some(img) = composed {
            l.image = Some(img);
        }
        let s = &mut l.state;
        s.time = c.time;
        s.phase = c.phase.to_string();
        s.command = command;
        s.battery = pilot.battery();
        s.altitude = pilot.motion().altitude;
        s.frame_age_ms = c.frame_age.map(|a| a * 1e3);
        s.discarded = stats.discarded;
        s.refreshes = stats.refreshes;
        s.segmented_per_s = self.recent.len() as f64;
    }

    fn seen(&mut self, seen: &Seen) {
        let now = Instant::now();
        self.recent.push_back(now);
        self.forget(now);
        let mut img = overlay(&seen.frame, &seen.mask);
        mark(&mut img, seen.result.decision, self.columns);
        let name = decision_name(Some(seen.result.decision), self.columns);
        let Ok(mut l) = self.shared.lock() else {
            return;
        };
        if self.with_map {
            // Shown with the map by the next tick's command.
            self.fresh = Some(img);
        } else {
            l.image = Some(Arc::new(img));
        }
        let s = &mut l.state;
        s.decision = Some(name);
        s.segmented += 1;
        s.segmented_per_s = self.recent.len() as f64;
        s.engine_ms = Some(seen.ms);
        s.frame = s.segmented;
    }
}

/// Marks the decision on an overlay: a yellow bar over the chosen column
/// along the top, or a red border for stop.
fn mark(img: &mut RgbImage, d: Decision, columns: u32) {
    let (w, h) = img.dimensions();
    let t = (h / 15).max(2);
    match d {
        Decision::Column(k) => {
            let x0 = w * k.min(columns - 1) / columns;
            let x1 = w * (k.min(columns - 1) + 1) / columns;
            for y in 0..t.min(h) {
                for x in x0..x1 {
                    img.put_pixel(x, y, image::Rgb([255, 230, 0]));
                }
            }
        }
        Decision::Stop => {
            for y in 0..h {
                for x in 0..w {
                    if x < t || y < t || x + t >= w || y + t >= h {
                        img.put_pixel(x, y, image::Rgb([255, 0, 0]));
                    }
                }
            }
        }
    }
}

/// Connections answered at once; one more is closed unanswered.
const MAX_CONNECTIONS: usize = 8;
/// The whole of a request must arrive within this (a client sending a
/// byte every 0.3 s once held the single-threaded view for as long as it
/// went on).
const REQUEST_DEADLINE: Duration = Duration::from_secs(2);

fn serve(listener: TcpListener, shared: Shared, stop: Arc<AtomicBool>) {
    let open = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    while !stop.load(Ordering::SeqCst) {
        match listener.accept() {
            Ok((stream, _)) => {
                // Each connection on its own thread, under its own deadline:
                // a slow client blocks no other.
                if open.fetch_add(1, Ordering::SeqCst) >= MAX_CONNECTIONS {
                    open.fetch_sub(1, Ordering::SeqCst);
                    continue;
                }
                let (shared, open) = (shared.clone(), open.clone());
                std::thread::spawn(move || {
                    let _ = answer(stream, &shared);
                    open.fetch_sub(1, Ordering::SeqCst);
                });
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(10))
            }
            Err(_) => std::thread::sleep(Duration::from_millis(10)),
        }
    }
}

/// The HTML page.
const PAGE: &str = r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>TITLE</title>
<style>
body{font-family:sans-serif;background:#1d2127;color:#e8e8e8;margin:16px}
h1{font-size:18px;margin:0 0 12px}
.row{display:flex;gap:20px;align-items:flex-start}
#frame{width:480px;image-rendering:pixelated;background:#000;border:1px solid #555}
table{border-collapse:collapse;font-size:15px}
td{padding:3px 10px;border-bottom:1px solid #3a3f47}
td:first-child{color:#9aa3ad}
#decision{font-size:22px;font-weight:bold;color:#ffe600}
</style></head>
<body data-frame="0">
<h1>TITLE</h1>
<div class="row">
<img id="frame" alt="front camera, floor green, obstacles red">
<table>
<tr><td>decision</td><td id="decision">-</td></tr>
<tr><td>command</td><td id="command">-</td></tr>
<tr><td>phase</td><td id="phase">-</td></tr>
<tr><td>battery</td><td id="battery">-</td></tr>
<tr><td>altitude</td><td id="altitude">-</td></tr>
<tr><td>frame age</td><td id="frame_age">-</td></tr>
<tr><td>segmented</td><td id="segmented">-</td></tr>
<tr><td>per second</td><td id="rate">-</td></tr>
<tr><td>engine</td><td id="engine">-</td></tr>
<tr><td>discarded</td><td id="discarded">-</td></tr>
<tr><td>refreshes</td><td id="refreshes">-</td></tr>
<tr><td>time</td><td id="time">-</td></tr>
</table>
</div>
<script>
"use strict";
const img = document.getElementById("frame");
const set = (id, v) => { document.getElementById(id).textContent = v; };
const or = (v, f) => (v === null || v === undefined) ? "-" : f(v);
let shown = -1;
function frame() { img.src = "/frame.png?t=" + Date.now(); }
img.onload = () => { document.body.dataset.frame = img.naturalWidth; setTimeout(frame, 200); };
img.onerror = () => { setTimeout(frame, 200); };
function state() {
  fetch("/state.json?t=" + Date.now()).then(r => r.json()).then(s => {
    set("decision", or(s.decision, d => d));
    set("command", s.command || "-");
    set("phase", s.phase || "-");
    set("battery", or(s.battery, b => b + " %"));
    set("altitude", s.altitude.toFixed(2) + " m");
    set("frame_age", or(s.frame_age_ms, a => a.toFixed(0) + " ms"));
    set("segmented", s.segmented);
    set("rate", s.segmented_per_s.toFixed(0) + " frames/s");
    set("engine", or(s.engine_ms, m => m.toFixed(1) + " ms"));
    set("discarded", s.discarded);
    set("refreshes", s.refreshes);
    set("time", s.time.toFixed(1) + " s");
  }).catch(() => {}).finally(() => setTimeout(state, 200));
}
frame();
state();
</script>
</body></html>
"#;

/// A stream whose reads all end by one deadline (each read's timeout is
/// the time left).
struct Deadline {
    stream: TcpStream,
    until: Instant,
}

impl Read for Deadline {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let left = self.until.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(std::io::Error::new(
                ErrorKind::TimedOut,
                "the request's deadline passed",
            ));
        }
        self.stream.set_read_timeout(Some(left))?;
        self.stream.read(buf)
    }
}

/// A response: its head, then its body unless the request was a HEAD.
struct Reply<'a> {
    stream: &'a mut TcpStream,
    head_only: bool,
}

impl Reply<'_> {
    fn send(&mut self, status: &str, kind: &str, body: &[u8]) -> std::io::Result<()> {
        write!(
            self.stream,
            "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
            body.len()
        )?;
        if !self.head_only {
            self.stream.write_all(body)?;
        }
        self.stream.flush()
    }
}

fn answer(mut stream: TcpStream, shared: &Shared) -> std::io::Result<()> {
    stream.set_nonblocking(false)?;
    stream.set_write_timeout(Some(Duration::from_secs(2)))?;
    let mut reader = BufReader::new(Deadline {
        stream: stream.try_clone()?,
        until: Instant::now() + REQUEST_DEADLINE,
    });
    let mut line = String::new();
    reader.by_ref().take(4096).read_line(&mut line)?;
    // The headers are not used, only read past (closing on unread bytes
    // would reset the connection before the client reads the answer).
    let mut header = String::new();
    for _ in 0..100 {
        header.clear();
        match reader.by_ref().take(8192).read_line(&mut header) {
            Ok(0) | Err(_) => break,
            Ok(_) if header.trim().is_empty() => break,
            Ok(_) => {}
        }
    }
    let mut parts = line.split_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
    let path = target.split('?').next().unwrap_or("");
    let mut reply = Reply {
        stream: &mut stream,
        head_only: method == "HEAD",
    };
    if method != "GET" && method != "HEAD" {
        reply.send("405 Method Not Allowed", "text/plain", b"GET only\n")?;
    } else {
        match path {
            "/" | "/index.html" => {
                let page = PAGE.replace("TITLE", &esc("groundseg: live view"));
                reply.send("200 OK", "text/html; charset=utf-8", page.as_bytes())?;
            }
            "/state.json" => {
                let state = shared.lock().map(|l| l.state.clone()).unwrap_or_default();
                let body = serde_json::to_vec(&state).unwrap_or_default();
                reply.send("200 OK", "application/json", &body)?;
            }
            "/frame.png" => match png(shared) {
                Some(p) => reply.send("200 OK", "image/png", &p)?,
                None => reply.send("404 Not Found", "text/plain", b"no frame yet\n")?,
            },
            _ => reply.send("404 Not Found", "text/plain", b"not found\n")?,
        }
    }
    let _ = stream.shutdown(std::net::Shutdown::Write);
    Ok(())
}

/// The newest frame's PNG, encoded once per frame (outside the lock).
fn png(shared: &Shared) -> Option<Arc<Vec<u8>>> {
    let (number, image) = {
        let l = shared.lock().ok()?;
        let number = l.state.frame;
        if let Some((n, p)) = &l.png {
            if *n == number {
                return Some(p.clone());
            }
        }
        (number, l.image.clone()?)
    };
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .ok()?;
    let bytes = Arc::new(bytes);
    if let Ok(mut l) = shared.lock() {
        l.png = Some((number, bytes.clone()));
    }
    Some(bytes)
}

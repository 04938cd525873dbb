//! The live view: a loopback flight feeds it, its JSON is read over a
//! plain socket, and Debian's headless chromium loads the page (DOM and a
//! screenshot). Without chromium it skips, except under CI=true.

use groundseg::emulator::net::Faults;
use groundseg::flight::live::demo;
use groundseg::station::view::LiveView;
use groundseg::station::vision::Vision;
use groundseg::{BackendChoice, Engine, Method, Params};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// GET `path`: (status line, body).
fn get(addr: SocketAddr, path: &str) -> (String, Vec<u8>) {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    write!(s, "GET {path} HTTP/1.1\r\nHost: {addr}\r\n\r\n").unwrap();
    let mut all = Vec::new();
    s.read_to_end(&mut all).unwrap();
    let end = all
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("headers end");
    let head = String::from_utf8_lossy(&all[..end]).to_string();
    (
        head.lines().next().unwrap_or("").to_string(),
        all[end + 4..].to_vec(),
    )
}

/// The first chromium binary that answers `--version`.
fn chromium() -> Option<&'static str> {
    ["chromium", "chromium-browser"].into_iter().find(|b| {
        Command::new(b)
            .arg("--version")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    })
}

/// Runs headless chromium with `args` (60 s at most); its stdout.
fn headless(bin: &str, args: &[&str]) -> String {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("view-chromium");
    let _ = std::fs::create_dir_all(&dir);
    let mut child = Command::new(bin)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--virtual-time-budget=3000",
        ])
        .arg(format!("--user-data-dir={}", dir.join("profile").display()))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut out = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{bin} ran over 60 s: {args:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    reader.join().unwrap()
}

/// The text of the element with `id`, from a dumped DOM.
fn text_of<'a>(dom: &'a str, id: &str) -> &'a str {
    let open = format!("id=\"{id}\">");
    let at = dom
        .find(&open)
        .unwrap_or_else(|| panic!("no #{id} in the DOM"));
    let rest = &dom[at + open.len()..];
    &rest[..rest.find('<').unwrap_or(0)]
}

#[test]
fn the_live_view_shows_the_flight_in_headless_chromium() {
    let bin = match chromium() {
        Some(b) => b,
        None if std::env::var("CI").is_ok_and(|v| v == "true") => {
            panic!("chromium is not installed (tried chromium, chromium-browser); .ci/run installs Debian's chromium")
        }
        None => {
            println!("SKIPPED: the live view test needs chromium (apt-get install chromium)");
            return;
        }
    };
    let view = LiveView::start("127.0.0.1:0".parse().unwrap()).unwrap();
    let addr = view.addr();
    assert!(
        get(addr, "/frame.png").0.contains("404"),
        "no frame before the flight"
    );
    let mut observer = view.observer();
    let flight = std::thread::spawn(move || {
        let spec = crate::flight::demo_spec(Faults::default(), 8.0);
        let engine = Engine::open(&BackendChoice::Reference, Params::default()).unwrap();
        let vision = Vision::new(engine, Method::parse("ulrich").unwrap());
        demo(
            &spec,
            vision,
            Arc::new(AtomicBool::new(false)),
            &mut observer,
        )
        .unwrap()
    });
    std::thread::sleep(Duration::from_secs(4));

    // The JSON over a plain socket.
    let (status, body) = get(addr, "/state.json");
    assert!(status.contains("200"), "{status}");
    let state: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert!(state["segmented"].as_u64().unwrap() > 0, "{state}");
    assert!(
        state["phase"].as_str().is_some_and(|p| !p.is_empty()),
        "{state}"
    );
    assert!(get(addr, "/nothing-here").0.contains("404"));
    let (status, png) = get(addr, "/frame.png");
    assert!(status.contains("200"), "{status}");
    // The 160x90 overlay with the planner's 90x90 map beside it.
    assert_eq!(image::load_from_memory(&png).unwrap().width(), 250);

    // The page in chromium.
    let url = format!("http://{addr}/");
    let dom = headless(bin, &["--dump-dom", &url]);
    let decision = text_of(&dom, "decision");
    assert!(
        ["left", "ahead", "right", "stop"].contains(&decision),
        "decision {decision:?} in\n{dom}"
    );
    assert!(dom.contains("data-frame=\"250\""), "no frame shown:\n{dom}");
    assert!(!text_of(&dom, "phase").is_empty() && text_of(&dom, "phase") != "-");
    assert!(
        text_of(&dom, "command").starts_with("pitch")
            || text_of(&dom, "command").starts_with("hover")
    );

    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("live-view.png");
    let _ = std::fs::remove_file(&shot);
    headless(
        bin,
        &[
            &format!("--screenshot={}", shot.display()),
            "--window-size=800,600",
            &url,
        ],
    );
    let img = image::open(&shot)
        .unwrap_or_else(|e| panic!("{}: {e}", shot.display()))
        .to_rgb8();
    assert_eq!(img.dimensions(), (800, 600));
    let first = img.get_pixel(0, 0);
    assert!(
        img.pixels().any(|p| p != first),
        "the screenshot is one flat colour"
    );
    println!("screenshot: {}", shot.display());

    let (log, report) = flight.join().unwrap();
    assert!(report.processed > 0);
    assert_eq!(log.samples.last().unwrap().position[2], 0.0, "landed");
    drop(view);
    assert!(
        TcpStream::connect_timeout(&addr, Duration::from_millis(300)).is_err(),
        "stopped when dropped"
    );
}

#[test]
fn a_slow_client_blocks_no_other_and_head_has_no_body() {
    let view = LiveView::start("127.0.0.1:0".parse().unwrap()).unwrap();
    let addr = view.addr();
    // A client that drips a request a byte every 0.3 s.
    let mut slow = TcpStream::connect(addr).unwrap();
    let dripping = std::thread::spawn(move || {
        for b in b"GET /state.json HTTP/1.1\r\n" {
            if slow.write_all(&[*b]).is_err() {
                break;
            }
            std::thread::sleep(Duration::from_millis(300));
        }
    });
    std::thread::sleep(Duration::from_millis(100));
    let (status, body) = get(addr, "/state.json");
    assert!(status.contains("200"), "{status}");
    assert!(!body.is_empty());
    // Answered while the slow client is still dripping (its request
    // takes 8 s to send): not queued behind it.
    assert!(
        !dripping.is_finished(),
        "the other client waited for the slow one"
    );
    // HEAD: the GET's headers, no body.
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    write!(s, "HEAD / HTTP/1.1\r\nHost: {addr}\r\n\r\n").unwrap();
    let mut all = Vec::new();
    s.read_to_end(&mut all).unwrap();
    let text = String::from_utf8_lossy(&all);
    assert!(text.starts_with("HTTP/1.1 200"), "{text}");
    assert!(text.ends_with("\r\n\r\n"), "HEAD sent a body: {text}");
    assert!(!text.contains("Content-Length: 0\r\n"), "{text}");
    dripping.join().unwrap();
}

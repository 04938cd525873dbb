//! The time of one front frame on the fast path, from `Engine::segment` to
//! its mask, over many frames of one built-in scene: the minimum, first
//! quartile and median. On a noisy shared machine the minimum of runs
//! made alternately is the steadiest A/B figure (docs/BENCHMARKS.md).
//!
//!     cargo run --release --example frame_time -- [METHOD] [WIDTH] [FRAMES]
//!
//! METHOD defaults to hsv-outlier, WIDTH to 640 (height 9/16 of it),
//! FRAMES to 200; RAYON_NUM_THREADS sets the threads.

use groundseg::{Engine, Family, Method, Output, Params, Reference};
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map_or("hsv-outlier", String::as_str);
    let number = |i: usize, what: &str, default: usize| -> Result<usize, String> {
        args.get(i)
            .map_or(Ok(default), |s| s.parse())
            .map_err(|e| format!("{what} `{}`: {e}", args[i]))
    };
    let width = number(1, "WIDTH", 640)? as u32;
    let frames = number(2, "FRAMES", 200)?;
    if frames == 0 || width < 16 {
        return Err("FRAMES must be at least 1 and WIDTH at least 16".into());
    }
    let height = width * 9 / 16;
    let scene = groundseg::scene::render_default(2, (width, height), (640, 360))?;
    let params = Params::default();
    let mut fast = Engine::fast(params.clone())?;
    let mut reference = Reference::new(params.bottom_history as usize);
    fast.observe_bottom(&mut reference, &scene.bottom, &Family::BOTTOM)?;
    let method = Method::parse(name)?;
    if method.needs_trapezoid() {
        // Ulrich's methods: the frame's own trapezoid is the reference.
        fast.observe_front(&mut reference, &scene.front)?;
    }
    let mut ms = Vec::with_capacity(frames);
    for _ in 0..frames {
        let start = Instant::now();
        let out = fast.segment(&scene.front, &reference, method, Output::MASK)?;
        std::hint::black_box(out);
        ms.push(start.elapsed().as_secs_f64() * 1e3);
    }
    ms.sort_by(f64::total_cmp);
    println!(
        "{name} {width}x{height}: min {:.2} p25 {:.2} p50 {:.2} ms",
        ms[0],
        ms[frames / 4],
        ms[frames / 2]
    );
    Ok(())
}

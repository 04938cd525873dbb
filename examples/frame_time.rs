//! The time of one front frame on the fast path, from `Engine::segment` to
//! its mask, over many frames of one built-in scene: the minimum, first
//! quartile and median. On a noisy shared machine the minimum of runs
//! made alternately is the steadiest A/B figure (docs/BENCHMARKS.md).
//!
//!     cargo run --release --example frame_time -- [METHOD] [WIDTH] [FRAMES]
//!
//! METHOD defaults to hsv-outlier, WIDTH to 640 (height 9/16 of it),
//! FRAMES to 200; RAYON_NUM_THREADS sets the threads.

mod support;

use groundseg::{Engine, Family, FloorModel, Method, Output, Params};
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    support::exit(run)
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = support::Args::parse("FRAMES", 200)?;
    let (width, height) = args.size();
    let scene = groundseg::scene::render_default(2, (width, height), (640, 360))?;
    let params = Params::default();
    let mut fast = Engine::fast(params.clone())?;
    let mut reference = FloorModel::new(params.bottom_history as usize);
    fast.observe_bottom(&mut reference, &scene.bottom, &Family::BOTTOM)?;
    let method = Method::parse(&args.method)?;
    if method.needs_trapezoid() {
        // Ulrich's methods: the frame's own trapezoid is the reference.
        fast.observe_front(&mut reference, &scene.front)?;
    }
    let mut ms = Vec::with_capacity(args.count);
    for _ in 0..args.count {
        let start = Instant::now();
        let out = fast.segment(&scene.front, &reference, method, Output::MASK)?;
        std::hint::black_box(out);
        ms.push(start.elapsed().as_secs_f64() * 1e3);
    }
    let what = format!("{} {width}x{height}", args.method);
    println!("{}", support::summary(&what, ms));
    Ok(())
}

//! The station's bottom refresh on the fast path, split in its two parts:
//! one new bottom frame's distributions into a full history
//! (`Engine::observe_bottom`; for Ulrich's methods one frame's trapezoid,
//! `Engine::observe_front`) and the method's fences from the history
//! (`Method::refdata`); the minimum, first quartile and median of each.
//!
//!     cargo run --release --example refresh_time -- [METHOD] [WIDTH] [ROUNDS]
//!
//! METHOD defaults to hsv-outlier, WIDTH to 640 (height 9/16 of it; the
//! bottom frames are the same size, as in `groundseg bench`), ROUNDS to
//! 50; RAYON_NUM_THREADS sets the threads.

mod support;

use groundseg::methods::{ref_layout, Role};
use groundseg::{Engine, FloorModel, Method, Params};
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    support::exit(run)
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = support::Args::parse("ROUNDS", 50)?;
    let size = args.size();
    let method = Method::parse(&args.method)?;
    let params = Params::default();
    let history = params.bottom_history as usize;
    let bottoms = (0..history as u32 + 1)
        .map(|seed| Ok(groundseg::scene::render_default(seed, size, size)?.bottom))
        .collect::<groundseg::Result<Vec<_>>>()?;
    let mut fast = Engine::fast(params.clone())?;
    let mut reference = FloorModel::new(history);
    for b in &bottoms[..history] {
        fast.observe_bottom(&mut reference, b, method.families())?;
    }
    if method.needs_trapezoid() {
        // Ulrich's methods: a front frame's trapezoid is their reference
        // (timed below in place of the bottom frame, which they ignore).
        let front = groundseg::scene::render_default(0, size, size)?.front;
        fast.observe_front(&mut reference, &front)?;
    }
    let layout = ref_layout(Role::Front(method), &params);
    let (mut frames, mut fences) = (Vec::new(), Vec::new());
    for i in 0..args.count {
        let start = Instant::now();
        let frame = &bottoms[i % bottoms.len()];
        if method.needs_trapezoid() {
            fast.observe_front(&mut reference, frame)?;
        } else {
            fast.observe_bottom(&mut reference, frame, method.families())?;
        }
        let mid = Instant::now();
        std::hint::black_box(method.refdata(&reference, &params, &layout)?);
        frames.push((mid - start).as_secs_f64() * 1e3);
        fences.push(mid.elapsed().as_secs_f64() * 1e3);
    }
    println!("{} {}x{}:", args.method, size.0, size.1);
    let what = if method.needs_trapezoid() {
        "new front frame's trapezoid"
    } else {
        "new bottom frame"
    };
    println!("  {}", support::summary(what, frames));
    println!("  {}", support::summary("fences", fences));
    Ok(())
}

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

use groundseg::methods::{ref_layout, Role};
use groundseg::{Engine, Method, Params, Reference};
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

fn summary(what: &str, mut ms: Vec<f64>) -> String {
    ms.sort_by(f64::total_cmp);
    let n = ms.len();
    format!(
        "{what}: min {:.2} p25 {:.2} p50 {:.2} ms",
        ms[0],
        ms[n / 4],
        ms[n / 2]
    )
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
    let rounds = number(2, "ROUNDS", 50)?;
    if rounds == 0 || width < 16 {
        return Err("ROUNDS must be at least 1 and WIDTH at least 16".into());
    }
    let size = (width, width * 9 / 16);
    let method = Method::parse(name)?;
    let params = Params::default();
    let history = params.bottom_history as usize;
    let bottoms = (0..history as u32 + 1)
        .map(|seed| Ok(groundseg::scene::render_default(seed, size, size)?.bottom))
        .collect::<groundseg::Result<Vec<_>>>()?;
    let mut fast = Engine::fast(params.clone())?;
    let mut reference = Reference::new(history);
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
    for i in 0..rounds {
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
    println!("{name} {}x{}:", size.0, size.1);
    let what = if method.needs_trapezoid() {
        "new front frame's trapezoid"
    } else {
        "new bottom frame"
    };
    println!("  {}", summary(what, frames));
    println!("  {}", summary("fences", fences));
    Ok(())
}

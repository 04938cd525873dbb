//! `groundseg bench` and `groundseg adapters`: every backend measured side
//! by side, and the adapters there are to measure.

use crate::args::{load_params, seconds, Methods, Size};
use groundseg::bench::BenchSpec;
use groundseg::files::check_not_input;
use groundseg::Error;
use std::path::{Path, PathBuf};

/// Measures every backend side by side.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Front frame sizes, WIDTHxHEIGHT, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "640x360,1280x720")]
    size: Vec<Size>,
    /// Methods, comma-separated, or `all`.
    #[arg(long, default_value = "hsv-outlier")]
    method: Methods,
    /// Backends, comma-separated: fast (the fast CPU path; also `cpu`),
    /// reference, gpu (every adapter), gpu:N (adapter N of `adapters`), or all.
    #[arg(long, default_value = "all")]
    backends: String,
    /// Frames to time per case (fewer when --seconds runs out; at least 3).
    #[arg(long, default_value_t = 100)]
    frames: u32,
    /// Time budget per case, seconds.
    #[arg(long, default_value = "3", value_parser = seconds)]
    seconds: f64,
    /// Frames a run segments together: on a GPU, one submission of N
    /// frames; p50 and p99 are then a batch's time.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=256))]
    batch: u32,
    /// Stream the frames with as many runs in flight as the backend
    /// holds (a GPU: 2, frame N+1 uploaded and queued while frame N
    /// computes); p50 and p99 are then the time between masks.
    #[arg(long, conflicts_with = "batch")]
    stream: bool,
    /// Also write the rows as JSON to this file (`-` for stdout).
    #[arg(long)]
    json: Option<PathBuf>,
    /// Also time every step of each method's plan, per backend (the
    /// fast path shows the reference's steps: it runs them fused; a
    /// GPU also its count-and-mask list, what a mask-only run takes).
    #[arg(long)]
    steps: bool,
    /// Parameter file (TOML); absent fields keep their defaults.
    #[arg(long)]
    params: Option<PathBuf>,
}

/// Checks the JSON file's folder before the runs, not after them.
fn check_json(json: &Path, params: Option<&Path>) -> anyhow::Result<()> {
    if json == Path::new("-") {
        return Ok(());
    }
    if let Some(dir) = json.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            return Err(Error::param("json", format!("{}: no such folder", dir.display())).into());
        }
    }
    let inputs: Vec<&Path> = params.into_iter().collect();
    check_not_input("json", json, &inputs)?;
    Ok(())
}

/// Runs `bench`.
pub fn run(a: Args) -> anyhow::Result<()> {
    if let Some(json) = &a.json {
        check_json(json, a.params.as_deref())?;
    }
    let adapters = groundseg::gpu::list_adapters().len();
    let spec = BenchSpec {
        sizes: a.size.iter().map(|s| s.pair()).collect(),
        methods: a.method.0,
        backends: groundseg::bench::parse_backends(&a.backends, adapters)?,
        frames: a.frames,
        batch: a.batch,
        stream: a.stream,
        budget: std::time::Duration::from_secs_f64(a.seconds),
        params: load_params(a.params.as_deref())?,
    };
    eprintln!("{}", groundseg::bench::machine());
    let rows = groundseg::bench::run(&spec, |r| {
        eprintln!(
            "{} {}x{} on {}: {:.1} frames/s, p50 {:.2} ms, p99 {:.2} ms, refresh {:.1} ms, new bottom {:.1} ms",
            r.method, r.width, r.height, r.backend, r.fps, r.p50_ms, r.p99_ms, r.refresh_ms, r.new_bottom_ms
        )
    })?;
    print!("{}", groundseg::bench::table(&rows));
    if a.steps {
        groundseg::bench::profile_steps(&spec, |p| {
            println!(
                "\n{} {}x{}, the plan's steps on {}:",
                p.method, p.size.0, p.size.1, p.backend
            );
            for (label, ms) in &p.steps {
                println!("  {ms:>8.2} ms  {label}");
            }
        })?;
    }
    if let Some(path) = &a.json {
        let text = serde_json::to_string_pretty(&rows).expect("rows serialise");
        if path == Path::new("-") {
            println!("{text}");
        } else {
            groundseg::files::write_text(path, &(text + "\n"))?;
        }
    }
    Ok(())
}

/// Runs `adapters`: every compute adapter, best first.
pub fn adapters() -> anyhow::Result<()> {
    let list = groundseg::gpu::list_adapters();
    if list.is_empty() {
        println!("no compute-capable adapter found");
    }
    for a in list {
        println!("{a}");
    }
    Ok(())
}

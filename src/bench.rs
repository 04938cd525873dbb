//! Throughput benchmarks, every backend side by side (`groundseg bench`):
//! per method, frame size and backend, frames per second, the time of a
//! frame from submission to mask (p50, p99), the ratio to the scalar
//! reference, the bottom refresh (features of `bottom_history` bottom
//! frames and the fences made from them), the station's refresh (one new
//! bottom frame into the full history, and the fences), the threads used and the peak
//! memory the case added. Frames are the built-in scenes' renders; the
//! front frame cycles through four of them so that no cache sees one frame.

use crate::engine::{BackendChoice, Engine, Output};
use crate::error::{Error, Result};
use crate::floor::FloorModel;
use crate::frame::Frame;
use crate::methods::{Method, Role};
use crate::params::Params;
use serde::Serialize;
use std::time::{Duration, Instant};

/// What to measure.
#[derive(Clone, Debug)]
pub struct BenchSpec {
    /// Frame sizes.
    pub sizes: Vec<(u32, u32)>,
    /// Methods.
    pub methods: Vec<Method>,
    /// Backends, in the order they run (`Auto` is not measured: name
    /// the backend; a GPU by number, `BackendChoice::GpuNumber`).
    pub backends: Vec<BackendChoice>,
    /// Frames to time per case (at least 3, fewer when `budget` runs out first).
    pub frames: u32,
    /// Frames segmented together in one run (`Engine::segment_batch`); 1
    /// for one frame a run.
    pub batch: u32,
    /// Stream the frames with up to the backend's depth of runs in flight
    /// (`Engine::submit_next`); p50 and p99 are then the time between masks.
    pub stream: bool,
    /// Time budget per case.
    pub budget: Duration,
    /// The engine's parameters.
    pub params: Params,
}

/// One measured case.
#[derive(Clone, Debug, Serialize)]
pub struct BenchRow {
    /// Method.
    pub method: String,
    /// Frame width.
    pub width: u32,
    /// Frame height.
    pub height: u32,
    /// The backend's own description.
    pub backend: String,
    /// Frames timed.
    pub frames: u32,
    /// Frames a run segments together; p50 and p99 are a run's time.
    pub batch: u32,
    /// Runs in flight at once (more than 1 when streamed on a GPU).
    pub in_flight: u32,
    /// Frames per second (frames / their total time).
    pub fps: f64,
    /// Median frame time, submission to mask, ms.
    pub p50_ms: f64,
    /// 99th-percentile frame time (the slowest when fewer than 100), ms.
    pub p99_ms: f64,
    /// Frames per second over the reference's for the same case, when measured.
    pub vs_reference: Option<f64>,
    /// Bottom refresh: features of `bottom_history` frames and the fences, ms.
    pub refresh_ms: f64,
    /// The station's refresh: one new bottom frame into a full history
    /// (the others' distributions are kept) and the fences, ms (median of 5).
    pub new_bottom_ms: f64,
    /// Worker threads the backend's CPU side uses.
    pub threads: usize,
    /// Peak resident memory the case added over what the process held
    /// before it, MB (Linux; None elsewhere).
    pub peak_mb: Option<f64>,
}

/// Resident and peak resident memory of this process, bytes (Linux).
fn rss() -> Option<(u64, u64)> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| -> Option<u64> {
        let line = s.lines().find(|l| l.starts_with(name))?;
        let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kb * 1024)
    };
    Some((field("VmRSS:")?, field("VmHWM:")?))
}

/// Resets the peak resident memory to the present (Linux; ignored elsewhere).
fn reset_peak() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// The frames of a case: four front renders and `history` bottom renders.
fn frames(size: (u32, u32), history: u32) -> Result<(Vec<Frame>, Vec<Frame>)> {
    let mut fronts = Vec::new();
    let mut bottoms = Vec::new();
    for seed in 0..4.max(history) {
        let s = crate::scene::render_default(seed, size, size)?;
        if fronts.len() < 4 {
            fronts.push(s.front);
        }
        if bottoms.len() < history as usize {
            bottoms.push(s.bottom);
        }
    }
    Ok((fronts, bottoms))
}

/// `held` with the bottom frames added, and the time it took with the
/// method's fences (its reference data).
fn refresh(
    engine: &mut Engine,
    method: Method,
    held: &FloorModel,
    bottoms: &[Frame],
    front: &Frame,
) -> Result<(FloorModel, f64)> {
    let layout = crate::methods::ref_layout(Role::Front(method), engine.params());
    let start = Instant::now();
    let mut reference = held.clone();
    for b in bottoms {
        engine.observe_bottom(&mut reference, b, method.families())?;
    }
    if method.needs_trapezoid() {
        engine.observe_front(&mut reference, front)?;
    }
    method.refdata(&reference, engine.params(), &layout)?;
    Ok((reference, start.elapsed().as_secs_f64() * 1e3))
}

/// The backends a `--backends` list names: `fast` (or `cpu`), `reference`,
/// `gpu` (every adapter: an error if there is none), `gpu:N` (adapter N of
/// `gpu::list_adapters`) and `all` (fast, every adapter, reference), given
/// the number of compute adapters; each backend once, in the order named.
pub fn parse_backends(list: &str, adapters: usize) -> Result<Vec<BackendChoice>> {
    let gpus = || (0..adapters).map(BackendChoice::GpuNumber);
    let mut out = Vec::new();
    for item in list.split(',').map(str::trim) {
        match item {
            "all" => {
                out.push(BackendChoice::Fast);
                out.extend(gpus());
                out.push(BackendChoice::Reference);
            }
            "fast" | "cpu" => out.push(BackendChoice::Fast),
            "reference" => out.push(BackendChoice::Reference),
            "gpu" if adapters == 0 => {
                return Err(Error::NoAdapter(
                    "no compute adapter for `--backends gpu`".into(),
                ))
            }
            "gpu" => out.extend(gpus()),
            g if g.starts_with("gpu:") => {
                let n = g[4..].parse().map_err(|_| {
                    Error::param("backends", format!("`{g}`: gpu:N takes an adapter number"))
                })?;
                out.push(BackendChoice::GpuNumber(n));
            }
            other => {
                return Err(Error::param(
                    "backends",
                    format!("`{other}` is none of fast, reference, gpu, gpu:N, all"),
                ))
            }
        }
    }
    let mut unique: Vec<BackendChoice> = Vec::new();
    for b in out {
        if !unique.contains(&b) {
            unique.push(b);
        }
    }
    Ok(unique)
}

/// One plan's steps timed on one backend (`bench --steps`).
#[derive(Clone, Debug)]
pub struct StepProfile {
    /// The method.
    pub method: Method,
    /// Frame size.
    pub size: (u32, u32),
    /// The backend's own description.
    pub backend: String,
    /// Each step's label and milliseconds, in order (`Engine::profile`:
    /// the fast path shows the reference's steps, as it fuses them; a GPU
    /// also its count-and-mask list).
    pub steps: Vec<(String, f64)>,
}

/// Times every step of each method's plan at each size on each backend
/// of `spec`, on the built-in room's first render; `progress` hears each
/// profile as it is made.
pub fn profile_steps(
    spec: &BenchSpec,
    mut progress: impl FnMut(&StepProfile),
) -> Result<Vec<StepProfile>> {
    let mut out = Vec::new();
    for backend in &spec.backends {
        let mut engine = Engine::open(backend, spec.params.clone())?;
        for &(w, h) in &spec.sizes {
            let s = crate::scene::render_default(0, (w, h), (w, h))?;
            for &method in &spec.methods {
                let mut reference = FloorModel::new(spec.params.bottom_history as usize);
                engine.observe_bottom(&mut reference, &s.bottom, method.families())?;
                let steps = engine.profile(&s.front, &reference, method)?;
                let p = StepProfile {
                    method,
                    size: (w, h),
                    backend: engine.backend_name(),
                    steps,
                };
                progress(&p);
                out.push(p);
            }
        }
    }
    Ok(out)
}

/// Measures every case; `progress` hears each row as it is made.
pub fn run(spec: &BenchSpec, mut progress: impl FnMut(&BenchRow)) -> Result<Vec<BenchRow>> {
    let mut rows: Vec<BenchRow> = Vec::new();
    let history = spec.params.bottom_history;
    let cases: Vec<((u32, u32), (Vec<Frame>, Vec<Frame>))> = spec
        .sizes
        .iter()
        .map(|&s| Ok((s, frames(s, history)?)))
        .collect::<Result<_>>()?;
    for backend in &spec.backends {
        let mut engine = Engine::open(backend, spec.params.clone())?;
        let threads = match backend {
            BackendChoice::Reference => 1,
            _ => rayon::current_num_threads(),
        };
        for (size, (fronts, bottoms)) in &cases {
            for &method in &spec.methods {
                let before = rss().map(|r| r.0);
                reset_peak();
                // Warm-up: plans, buffers, pipelines and the reference data.
                let empty = FloorModel::new(history as usize);
                refresh(&mut engine, method, &empty, bottoms, &fronts[0])?;
                let (reference, refresh_ms) =
                    refresh(&mut engine, method, &empty, bottoms, &fronts[0])?;
                let mut news = (0..5)
                    .map(|_| {
                        Ok(refresh(&mut engine, method, &reference, &bottoms[..1], &fronts[0])?.1)
                    })
                    .collect::<Result<Vec<f64>>>()?;
                news.sort_by(f64::total_cmp);
                engine.segment(&fronts[0], &reference, method, Output::MASK)?;
                let batch = spec.batch.max(1) as usize;
                let runs = (spec.frames.max(3) as usize).div_ceil(batch).max(3);
                let mut times = Vec::new();
                let start = Instant::now();
                let in_flight = if spec.stream { engine.depth() } else { 1 };
                if spec.stream {
                    stream(
                        &mut engine,
                        fronts,
                        &reference,
                        method,
                        runs,
                        spec.budget,
                        &mut times,
                    )?;
                }
                while !spec.stream
                    && times.len() < runs
                    && (times.len() < 3 || start.elapsed() < spec.budget)
                {
                    let t = Instant::now();
                    if batch == 1 {
                        let f = &fronts[times.len() % fronts.len()];
                        engine.segment(f, &reference, method, Output::MASK)?;
                    } else {
                        let group: Vec<&Frame> = (0..batch)
                            .map(|i| &fronts[(times.len() * batch + i) % fronts.len()])
                            .collect();
                        engine.segment_batch(&group, &reference, method, Output::MASK)?;
                    }
                    times.push(t.elapsed().as_secs_f64() * 1e3);
                }
                let total: f64 = times.iter().sum();
                let mut sorted = times.clone();
                sorted.sort_by(f64::total_cmp);
                let peak_mb = match (before, rss()) {
                    (Some(b), Some((_, peak))) => Some(peak.saturating_sub(b) as f64 / 1e6),
                    _ => None,
                };
                let mut row = BenchRow {
                    method: method.name().to_string(),
                    width: size.0,
                    height: size.1,
                    backend: engine.backend_name(),
                    frames: (times.len() * batch) as u32,
                    batch: batch as u32,
                    in_flight: in_flight as u32,
                    fps: 1e3 * (times.len() * batch) as f64 / total,
                    p50_ms: percentile(&sorted, 0.5),
                    p99_ms: percentile(&sorted, 0.99),
                    vs_reference: None,
                    refresh_ms,
                    new_bottom_ms: news[2],
                    threads,
                    peak_mb,
                };
                if *backend == BackendChoice::Reference {
                    row.vs_reference = Some(1.0);
                }
                progress(&row);
                rows.push(row);
            }
        }
    }
    // Ratios to the reference, where it was measured.
    let reference: Vec<BenchRow> = rows
        .iter()
        .filter(|r| r.vs_reference == Some(1.0))
        .cloned()
        .collect();
    for r in &mut rows {
        if let Some(base) = reference.iter().find(|b| {
            (b.method.as_str(), b.width, b.height) == (r.method.as_str(), r.width, r.height)
        }) {
            r.vs_reference = Some(r.fps / base.fps);
        }
    }
    Ok(rows)
}

/// Streams up to `runs` frames (within `budget`, at least 3) with up to the
/// engine's depth of runs in flight, pushing the time between successive
/// masks (the first from its submission), ms.
fn stream(
    engine: &mut Engine,
    fronts: &[Frame],
    reference: &FloorModel,
    method: Method,
    runs: usize,
    budget: std::time::Duration,
    times: &mut Vec<f64>,
) -> Result<()> {
    let start = Instant::now();
    let mut queued = std::collections::VecDeque::new();
    let mut last = Instant::now();
    let mut sent = 0;
    loop {
        let more = sent < runs && (sent < 3 || start.elapsed() < budget);
        if more && (queued.is_empty() || engine.can_submit_next()) {
            let f = &fronts[sent % fronts.len()];
            queued.push_back(engine.submit_next(f, reference, method, Output::MASK)?);
            sent += 1;
            continue;
        }
        let Some(s) = queued.pop_front() else {
            return Ok(());
        };
        engine.collect(s)?;
        times.push(last.elapsed().as_secs_f64() * 1e3);
        last = Instant::now();
    }
}

/// The rows as a Markdown table.
pub fn table(rows: &[BenchRow]) -> String {
    let mut s = String::from(
        "| method | size | backend | batch | in flight | frames/s | p50 ms | p99 ms | × reference | refresh ms | new bottom ms | threads | peak MB |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let ratio = r.vs_reference.map_or("–".into(), |x| format!("{x:.1}"));
        let peak = r.peak_mb.map_or("–".into(), |x| format!("{x:.0}"));
        s += &format!(
            "| {} | {}x{} | {} | {} | {} | {:.1} | {:.2} | {:.2} | {} | {:.1} | {:.1} | {} | {} |\n",
            r.method,
            r.width,
            r.height,
            r.backend,
            r.batch,
            r.in_flight,
            r.fps,
            r.p50_ms,
            r.p99_ms,
            ratio,
            r.refresh_ms,
            r.new_bottom_ms,
            r.threads,
            peak
        );
    }
    s
}

/// One line naming the machine: CPU model, cores, and the build.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let build = if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    };
    format!("machine: {cpu}, {cores} cores available, {build} build")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backend_lists_name_each_backend_once_in_order() {
        use BackendChoice::{Fast, GpuNumber};
        let oracle = BackendChoice::Reference;
        let all = parse_backends("all", 2).unwrap();
        assert_eq!(all, [Fast, GpuNumber(0), GpuNumber(1), oracle.clone()]);
        assert_eq!(parse_backends("all", 0).unwrap(), [Fast, oracle.clone()]);
        let named = parse_backends("reference,cpu,fast, gpu:1", 0).unwrap();
        assert_eq!(named, [oracle, Fast, GpuNumber(1)]);
        assert_eq!(parse_backends("gpu,gpu:0", 1).unwrap(), [GpuNumber(0)]);
        assert!(matches!(parse_backends("gpu", 0), Err(Error::NoAdapter(_))));
        for bad in ["gpu:x", "cuda", ""] {
            let e = parse_backends(bad, 1).unwrap_err().to_string();
            assert!(e.contains("backends"), "{e}");
        }
    }

    #[test]
    fn every_step_of_a_plan_is_profiled() {
        let spec = BenchSpec {
            sizes: vec![(64, 36)],
            methods: vec![Method::parse("hsv-outlier").unwrap()],
            backends: vec![BackendChoice::Reference],
            frames: 3,
            batch: 1,
            stream: false,
            budget: Duration::from_millis(10),
            params: Params::default(),
        };
        let mut heard = 0;
        let p = profile_steps(&spec, |_| heard += 1).unwrap();
        assert_eq!((p.len(), heard), (1, 1));
        assert_eq!(p[0].size, (64, 36));
        assert!(p[0].steps.len() > 3, "{:?}", p[0].steps);
        assert!(p[0]
            .steps
            .iter()
            .all(|(label, ms)| !label.is_empty() && *ms >= 0.0));
    }
}

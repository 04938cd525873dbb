//! The groundseg command line. Parsing and printing only: every piece of
//! work is a library call.

use clap::{Parser, Subcommand, ValueEnum};
use groundseg::bench::{BenchBackend, BenchSpec};
use groundseg::dataset::Dataset;
use groundseg::engine::BackendChoice;
use groundseg::frame::{overlay, save_mask, save_rgb};
use groundseg::learn::cnn::Cnn;
use groundseg::learn::model::Model;
use groundseg::methods::cnn::CNN;
use groundseg::methods::learned::Learned;
use groundseg::{Engine, Error, Frame, FrontOutcome, Method, Output, Params, Session};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

mod flying;
use flying::{LiveArgs, PilotArgs, RoomArgs};

#[derive(Parser)]
#[command(
    name = "groundseg",
    version,
    about = "Floor recognition for AR.Drone 2 obstacle avoidance (bottom camera as the floor reference)"
)]
struct Cli {
    /// Without a subcommand: `demo` with its defaults.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum BackendArg {
    /// A hardware GPU if there is one, else the fast CPU path (a software
    /// adapter such as lavapipe only when asked for: --backend gpu or --adapter).
    Auto,
    /// A GPU adapter; an error if there is none.
    Gpu,
    /// The fast CPU path (fused passes; the reference's kernels where a
    /// method has none).
    Cpu,
    /// The scalar CPU reference, the oracle of every other backend.
    Reference,
}

#[derive(clap::Args, Clone)]
struct EngineArgs {
    /// Backend to run on.
    #[arg(long, value_enum, default_value = "auto")]
    backend: BackendArg,
    /// GPU adapter: part of its name, a backend (vulkan, metal, dx12) or
    /// software / hardware / discrete / integrated (also GROUNDSEG_ADAPTER).
    #[arg(long)]
    adapter: Option<String>,
    /// Parameter file (TOML); absent fields keep their defaults.
    #[arg(long)]
    params: Option<PathBuf>,
    /// Model file of the `learned` method (`groundseg train`) or network
    /// file of the `cnn` method (tools/train_cnn.py), told apart by their
    /// `format`; without it, the built-in ones (docs/MODEL.md).
    #[arg(long)]
    model: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Segments one front image against one or more bottom images.
    Segment {
        /// Front camera image.
        #[arg(long)]
        front: PathBuf,
        /// Bottom camera image(s), oldest first; the last `bottom_history` are used.
        #[arg(long, required = true)]
        bottom: Vec<PathBuf>,
        /// Method: hsv-outlier, rgb-outlier, edges-outlier, laws-outlier,
        /// hsv-distance, rgb-distance, edges-distance, laws-distance, ulrich,
        /// ulrich-window (the Ulrich methods take their reference from the
        /// front image's own trapezoid; --bottom is then ignored), learned
        /// (a trained classifier: the built-in model, or --model FILE).
        #[arg(long, default_value = "hsv-outlier")]
        method: String,
        #[command(flatten)]
        engine: EngineArgs,
        /// Mask PNG to write (255 floor, 0 obstacle).
        #[arg(long)]
        out: PathBuf,
        /// Overlay PNG to write (floor green, obstacles red).
        #[arg(long)]
        overlay: Option<PathBuf>,
        /// Folder to write every feature plane into, as 16-bit PNGs (values clamped to 65535).
        #[arg(long)]
        features: Option<PathBuf>,
    },
    /// The main job: the emulated AR.Drone 2 and the station in one process
    /// over loopback sockets, a real-time flight through the built-in room,
    /// the steering printed as it goes, a summary and a report (trajectory,
    /// overlay frames, index.html).
    Demo {
        /// Seconds of flight before the station lands.
        #[arg(long, default_value_t = 30.0)]
        seconds: f64,
        /// Stream size, WIDTHxHEIGHT (even sides). Half the AR.Drone 2's
        /// 640x360, so that a 2-core machine renders, encodes, decodes and
        /// segments in real time.
        #[arg(long, default_value = "320x180")]
        size: String,
        #[command(flatten)]
        room: RoomArgs,
        #[command(flatten)]
        pilot: PilotArgs,
        #[command(flatten)]
        engine: EngineArgs,
        /// Report folder.
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
        /// Replace the output folder even when it holds files that are
        /// not an earlier output of this command.
        #[arg(long)]
        force: bool,
        /// Print only the summary.
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        live: LiveArgs,
    },
    /// Closed-loop flights in generated rooms, in lock-step virtual time
    /// (deterministic: the same seed gives the same flights): per room and
    /// in total, as a table, JSON and trajectory plots.
    Sim {
        /// Rooms (seeds SEED, SEED+1, ...).
        #[arg(long, default_value_t = 10)]
        rooms: u32,
        /// Seconds of flight per room.
        #[arg(long, default_value_t = 180.0)]
        seconds: f64,
        /// Seed of the first room.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The engine's modelled latency per front frame, milliseconds.
        #[arg(long, default_value_t = 66.0)]
        engine_ms: f64,
        /// Stream size, WIDTHxHEIGHT (even sides).
        #[arg(long, default_value = "320x180")]
        size: String,
        #[command(flatten)]
        pilot: PilotArgs,
        #[command(flatten)]
        engine: EngineArgs,
        /// Report folder.
        #[arg(long, default_value = "out/sim")]
        out: PathBuf,
        /// Replace the output folder even when it holds files that are
        /// not an earlier output of this command.
        #[arg(long)]
        force: bool,
    },
    /// A fake AR.Drone 2 on the network (navdata, video, AT), flying in a
    /// room, until Ctrl-C or --seconds.
    Emulate {
        /// Address to bind.
        #[arg(long, default_value = "127.0.0.1")]
        bind: std::net::IpAddr,
        /// Navdata port; video and AT are the next two (0: free ports).
        #[arg(long, default_value_t = 5554)]
        port: u16,
        #[command(flatten)]
        room: RoomArgs,
        /// Stream size.
        #[arg(long, default_value = "640x360")]
        size: String,
        /// Stop after this many seconds.
        #[arg(long)]
        seconds: Option<f64>,
    },
    /// The ground station: flies an AR.Drone 2 (or `emulate`) on the masks;
    /// Ctrl-C lands.
    Fly {
        /// The drone's address.
        #[arg(long, default_value = "192.168.1.1")]
        drone: std::net::IpAddr,
        /// Its navdata port; video and AT are the next two.
        #[arg(long, default_value_t = 5554)]
        port: u16,
        /// Land after this many seconds.
        #[arg(long)]
        seconds: Option<f64>,
        #[command(flatten)]
        pilot: PilotArgs,
        #[command(flatten)]
        engine: EngineArgs,
        #[command(flatten)]
        live: LiveArgs,
    },
    /// Runs a recorded flight (`demo --record`, `fly --record`) back through
    /// the station offline and compares every AT datagram and tick with the
    /// recording; with another method or pilot file, shows where it differs.
    Replay {
        /// The recording.
        file: PathBuf,
        /// Another method than the recorded one.
        #[arg(long)]
        method: Option<String>,
        /// Another pilot file than the recorded parameters.
        #[arg(long)]
        pilot: Option<PathBuf>,
        #[command(flatten)]
        engine: EngineArgs,
    },
    /// The evaluation demo: every method on every fixture scene, masks and
    /// overlays written, accuracy against the labels printed.
    EvalDemo {
        /// Folder with the fixture scenes.
        #[arg(long, default_value = "fixtures")]
        fixtures: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "out/eval-demo")]
        out: PathBuf,
        /// Replace the output folder even when it holds files that are
        /// not an earlier output of this command.
        #[arg(long)]
        force: bool,
        #[command(flatten)]
        engine: EngineArgs,
    },
    /// Renders a room as the AR.Drone 2's front and bottom cameras see it,
    /// along a path, into a dataset (front/, bottom/, label/, frames.csv).
    Scene {
        /// Room description (TOML).
        #[arg(long, conflicts_with = "seed")]
        room: Option<PathBuf>,
        /// Generate the room from this seed (also seeds textures and noise).
        #[arg(long)]
        seed: Option<u64>,
        /// With --seed: draw the room's lights, cameras (exposure, white
        /// balance, noise, blur), floor tint and clutter over wider ranges
        /// (training data that varies as real buildings do).
        #[arg(long, requires = "seed")]
        wide: bool,
        /// Frames to render (1..=100000).
        #[arg(long, default_value_t = 20)]
        frames: u32,
        /// Flight height, metres.
        #[arg(long, default_value_t = 0.5)]
        height: f64,
        /// Path: walk, circle or spin.
        #[arg(long, default_value = "walk")]
        path: String,
        /// Front frame size.
        #[arg(long, default_value = "640x360")]
        front_size: String,
        /// Bottom frame size (the 320x240 sensor is resized to it).
        #[arg(long, default_value = "640x360")]
        bottom_size: String,
        /// Output dataset folder.
        #[arg(long)]
        out: PathBuf,
        /// Replace the output folder even when it holds files that are
        /// not an earlier output of this command.
        #[arg(long)]
        force: bool,
    },
    /// Regenerates the fixtures (deterministic): the engine's scene pairs
    /// and the rendered default sequences of fixtures/rooms/*.toml.
    Fixtures {
        /// Output folder.
        #[arg(long, default_value = "fixtures")]
        out: PathBuf,
    },
    /// Evaluates methods on a labelled dataset: metrics.json, frames.csv,
    /// plots, overlays and index.html in the report folder.
    Eval {
        /// Dataset folder (the dataset layout).
        #[arg(long)]
        dataset: PathBuf,
        /// Methods, comma-separated, or `all`.
        #[arg(long, default_value = "hsv-outlier,ulrich")]
        method: String,
        #[command(flatten)]
        engine: EngineArgs,
        /// Bottom frames in the reference (overrides the parameter file).
        #[arg(long)]
        bottom_history: Option<u32>,
        /// Report folder.
        #[arg(long)]
        out: PathBuf,
        /// Replace the output folder even when it holds files that are
        /// not an earlier output of this command.
        #[arg(long)]
        force: bool,
    },
    /// Trains a learned floor classifier on labelled datasets and writes
    /// its model file (use it with `--model FILE --method learned`).
    Train {
        /// Labelled datasets to train on, comma-separated.
        #[arg(long)]
        dataset: String,
        /// The trainer: boosted (histogram gradient boosting) or rep-tree
        /// (the thesis's REP tree, Weka's defaults).
        #[arg(long, default_value = "boosted")]
        model: String,
        /// Model file to write (.json).
        #[arg(long)]
        out: PathBuf,
        /// Labelled datasets to report held-out accuracy on, comma-separated.
        #[arg(long)]
        test: Option<String>,
        /// Pixels sampled per labelled frame, half floor, half obstacle.
        #[arg(long, default_value_t = 2000)]
        samples: usize,
        /// Seed of the sampling (and of the REP tree's folds).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// REP tree: seed of the folds alone (default: --seed), to see how
        /// the tree varies with the fold it prunes on, on the same samples.
        #[arg(long)]
        fold_seed: Option<u64>,
        /// Boosted: trees.
        #[arg(long, default_value_t = 60)]
        trees: usize,
        /// Boosted: leaves per tree.
        #[arg(long, default_value_t = 15)]
        leaves: usize,
        /// Also write the sampled pixels as CSV (train.csv, test.csv) into
        /// this folder, for the peers (tools/peers.py).
        #[arg(long)]
        export: Option<PathBuf>,
        /// Backend that computes the features.
        #[arg(long, value_enum, default_value = "cpu")]
        backend: BackendArg,
        /// Parameter file (TOML); the model records the parameters that
        /// shape its features.
        #[arg(long)]
        params: Option<PathBuf>,
    },
    /// Writes the `cnn` method's training data: per labelled frame of
    /// each dataset, the input grid the engine computes and the label, into
    /// OUT/<dataset name>/ (for tools/train_cnn.py).
    CnnData {
        /// Labelled datasets, comma-separated.
        #[arg(long)]
        dataset: String,
        /// Folder to write into (one subfolder a dataset).
        #[arg(long)]
        out: PathBuf,
        /// Parameter file (TOML).
        #[arg(long)]
        params: Option<PathBuf>,
        /// Replace an OUT/<dataset> folder even when it holds files that
        /// are not an earlier output of this command.
        #[arg(long)]
        force: bool,
    },
    /// Searches a method's thresholds to maximise a metric on a labelled
    /// dataset and writes them as a parameter file; with --test, shows how
    /// they do on another dataset.
    Calibrate {
        /// Labelled dataset to calibrate on.
        #[arg(long)]
        dataset: PathBuf,
        /// The method.
        #[arg(long)]
        method: String,
        /// balanced (default), iou or pixel.
        #[arg(long, default_value = "balanced")]
        metric: String,
        /// A second labelled dataset to test the thresholds on.
        #[arg(long)]
        test: Option<PathBuf>,
        #[command(flatten)]
        engine: EngineArgs,
        /// Parameter file to write (.toml; the report goes beside it as .md).
        #[arg(long)]
        out: PathBuf,
    },
    /// Describes an AR.Drone 2 recording: the PaVE frames of a video
    /// capture (TCP 5555) with their fields and what they decode to, or the
    /// navdata packets (UDP 5554) of a navdata capture with their options.
    Probe {
        /// The recording (raw bytes as the socket gave them).
        file: PathBuf,
        /// Folder to write the decoded pictures into, as PNG (<frame_number>.png).
        #[arg(long)]
        frames: Option<PathBuf>,
    },
    /// Lists the GPU adapters wgpu can run compute on, best first.
    Adapters,
    /// Measures every backend side by side: frames/s, p50 and p99 frame
    /// time, the ratio to the scalar reference, the bottom refresh, threads
    /// and peak memory, per method and frame size.
    Bench {
        /// Front frame sizes, WIDTHxHEIGHT, comma-separated.
        #[arg(long, default_value = "640x360,1280x720")]
        size: String,
        /// Methods, comma-separated, or `all`.
        #[arg(long, default_value = "hsv-outlier")]
        method: String,
        /// Backends, comma-separated: cpu (the fast path), reference, gpu
        /// (every adapter), gpu:N (adapter N of `adapters`), or all.
        #[arg(long, default_value = "all")]
        backends: String,
        /// Frames to time per case (fewer when --seconds runs out; at least 3).
        #[arg(long, default_value_t = 100)]
        frames: u32,
        /// Time budget per case, seconds.
        #[arg(long, default_value_t = 3.0)]
        seconds: f64,
        /// Frames a run segments together (1..=256): on a GPU, one
        /// submission of N frames; p50 and p99 are then a batch's time.
        #[arg(long, default_value_t = 1)]
        batch: u32,
        /// Stream the frames with as many runs in flight as the backend
        /// holds (a GPU: 2, frame N+1 uploaded and queued while frame N
        /// computes); p50 and p99 are then the time between masks.
        #[arg(long)]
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
    },
}

fn load_params(path: &Option<PathBuf>) -> Result<Params, Error> {
    match path {
        Some(p) => Params::load(p),
        None => Ok(Params::default()),
    }
}

fn open_engine(args: &EngineArgs) -> Result<Engine, Error> {
    let params = load_params(&args.params)?;
    if let Some(path) = &args.model {
        let text = groundseg::files::read_text(path)?;
        let format = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| v.get("format").and_then(|f| f.as_str()).map(str::to_owned));
        if format.as_deref() == Some(groundseg::learn::cnn::FORMAT) {
            let network = Cnn::parse(&text, path)?;
            eprintln!(
                "cnn: network {} ({} layers, {} weights)",
                path.display(),
                network.file.layers.len(),
                network.parameters()
            );
            CNN.use_network(network)?;
        } else {
            let model = Model::parse(&text, path)?;
            eprintln!(
                "learned: model {} ({}, {} trees)",
                path.display(),
                model.file.kind,
                model.trees()
            );
            Learned::use_model(model)?;
        }
    }
    let choice = match args.backend {
        BackendArg::Cpu => BackendChoice::Fast,
        BackendArg::Reference => BackendChoice::Reference,
        BackendArg::Gpu => BackendChoice::Gpu(args.adapter.clone()),
        BackendArg::Auto if args.adapter.is_some() => BackendChoice::Gpu(args.adapter.clone()),
        BackendArg::Auto => BackendChoice::Auto,
    };
    let (engine, why) = Engine::open_explained(&choice, params)?;
    if choice == BackendChoice::Auto {
        eprintln!("{why}");
    }
    Ok(engine)
}

use groundseg::files::{check_not_input, check_png_name, make_dir, OutputDir, OutputKind};

fn segment(
    front: &Path,
    bottoms: &[PathBuf],
    method: &str,
    engine_args: &EngineArgs,
    out: &Path,
    overlay_path: Option<&Path>,
    features: Option<&Path>,
) -> Result<(), Error> {
    let method = Method::parse(method)?;
    // Every output is checked before any work: a PNG name, not an input.
    let mut inputs: Vec<&Path> = vec![front];
    inputs.extend(bottoms.iter().map(PathBuf::as_path));
    inputs.extend(engine_args.params.as_deref());
    check_png_name(out)?;
    check_not_input("out", out, &inputs)?;
    if let Some(o) = overlay_path {
        check_png_name(o)?;
        check_not_input("overlay", o, &inputs)?;
        if groundseg::files::resolve(o) == groundseg::files::resolve(out) {
            return Err(Error::param("overlay", "is the same file as --out"));
        }
    }
    let features_dir = match features {
        Some(dir) => {
            for (field, file) in [("out", Some(out)), ("overlay", overlay_path)] {
                if let Some(f) = file {
                    check_not_input(field, f, &[dir])?;
                }
            }
            // Staged and swapped whole: no plane of an earlier method stays.
            Some(OutputDir::stage(
                "features",
                dir,
                OutputKind::Features,
                false,
                &inputs,
            )?)
        }
        None => None,
    };
    for file in [Some(out), overlay_path].into_iter().flatten() {
        groundseg::files::check_writable(file)?;
    }
    let front_frame = Frame::load(front)?;
    let engine = open_engine(engine_args)?;
    let mut session = Session::new(engine, &[method]);
    // Only the bottom frames the reference keeps are read: the last
    // `bottom_history`, and none for the Ulrich methods.
    let keep = if session.families().is_empty() {
        0
    } else {
        session.engine().params().bottom_history as usize
    };
    for b in &bottoms[bottoms.len().saturating_sub(keep)..] {
        session.observe_bottom(&Frame::load(b)?)?;
    }
    eprintln!("backend: {}", session.engine().backend_name());
    let output = if features.is_some() {
        Output::ALL
    } else {
        Output::MASK
    };
    let seg = match session.front(&front_frame, output)? {
        FrontOutcome::Segmented(mut r) => r.remove(0).segmentation,
        FrontOutcome::Skipped(why) => {
            return Err(Error::param(
                "bottom",
                format!("{method} cannot run: {why}"),
            ))
        }
    };
    save_mask(out, seg.width, seg.height, &seg.mask)?;
    if let Some(o) = overlay_path {
        save_rgb(o, &overlay(&front_frame, &seg.mask))?;
    }
    if let Some(staged) = features_dir {
        let dir = staged.path();
        for (name, plane) in &seg.features {
            let data: Vec<u16> = plane.iter().map(|&v| v.min(65535) as u16).collect();
            let img =
                image::ImageBuffer::<image::Luma<u16>, _>::from_raw(seg.width, seg.height, data)
                    .expect("plane size");
            let path = dir.join(format!("{}.png", name.replace([' ', '+'], "_")));
            groundseg::files::write_png(&path, &img)?;
        }
        staged.commit()?;
    }
    let floor = seg.mask.iter().filter(|&&m| m == 255).count();
    println!(
        "{method}: {} of {} pixels floor ({:.1} %), mask {}",
        floor,
        seg.mask.len(),
        100.0 * floor as f64 / seg.mask.len() as f64,
        out.display()
    );
    Ok(())
}

/// The evaluation demo: every method on the built-in scenes, as a report.
fn eval_demo(
    fixtures: &Path,
    out: &Path,
    engine_args: &EngineArgs,
    force: bool,
) -> Result<(), Error> {
    eval(
        &fixtures.join("scenes"),
        "all",
        engine_args,
        None,
        out,
        force,
    )
}

fn parse_methods(list: &str) -> Result<Vec<Method>, Error> {
    if list == "all" {
        return Ok(Method::all());
    }
    let methods: Vec<Method> = list
        .split(',')
        .map(|m| Method::parse(m.trim()))
        .collect::<Result<_, _>>()?;
    for (k, m) in methods.iter().enumerate() {
        if methods[..k].contains(m) {
            return Err(Error::param("method", format!("{m} is listed twice")));
        }
    }
    Ok(methods)
}

fn eval(
    dataset: &Path,
    methods: &str,
    engine_args: &EngineArgs,
    history: Option<u32>,
    out: &Path,
    force: bool,
) -> Result<(), Error> {
    let methods = parse_methods(methods)?;
    let data = Dataset::open(dataset)?;
    let mut inputs = vec![dataset];
    inputs.extend(engine_args.params.as_deref());
    // The report is built beside --out and swapped in whole at the end.
    let report = OutputDir::stage("out", out, OutputKind::Report, force, &inputs)?;
    let mut engine = open_engine(engine_args)?;
    if let Some(k) = history {
        let mut params = engine.params().clone();
        params.bottom_history = k;
        engine = engine.with_params(params)?;
    }
    eprintln!("backend: {}", engine.backend_name());
    let mut session = Session::new(engine, &methods);
    let bar = indicatif::ProgressBar::new(data.frame_count() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} frames  {elapsed} ({eta} left)",
        )
        .expect("template"),
    );
    let ev =
        groundseg::eval::evaluate(&mut session, &data, |done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    groundseg::eval::report::write_report(
        &ev,
        report.path(),
        session.engine().params().navigation.columns,
    )?;
    let out = report.commit()?;
    println!(
        "{:<15} {:>8} {:>8} {:>8} {:>7} {:>7} {:>7} {:>8}",
        "method", "pixel", "balanced", "floorIoU", "ideal", "wrong", "error", "ms/frame"
    );
    for m in &ev.methods {
        // A figure over nothing is shown as a dash, never as a number.
        let j = m.to_json(true);
        let cell = |v: &serde_json::Value, width: usize, digits: usize| {
            v.as_f64().map_or(format!("{:>width$}", "–"), |f| {
                format!("{f:>width$.digits$}")
            })
        };
        println!(
            "{:<15} {} {} {} {} {} {} {:>8.1}",
            m.method.to_string(),
            cell(&j["pixel_accuracy"], 8, 3),
            cell(&j["balanced_accuracy"], 8, 3),
            cell(&j["floor_iou"], 8, 3),
            cell(&j["navigation"]["ideal"], 7, 2),
            cell(&j["navigation"]["wrong"], 7, 2),
            cell(&j["error_mean"], 7, 3),
            m.ms_per_frame()
        );
    }
    if ev.labelled_frames == 0 {
        println!(
            "no labels in {}: accuracy needs labels (timing and decisions only)",
            dataset.display()
        );
    }
    println!("report: {}", out.join("index.html").display());
    for s in ev.skipped.iter().filter(|s| s.failed) {
        eprintln!("skipped {}: {}", s.what, s.reason);
    }
    for w in &ev.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(why) = ev.scored_nothing() {
        return Err(Error::Dataset {
            path: dataset.to_path_buf(),
            reason: why,
        });
    }
    let failed = ev.skipped.iter().filter(|s| s.failed).count();
    if failed > 0 {
        return Err(Error::Dataset {
            path: dataset.to_path_buf(),
            reason: format!("{failed} frame(s) could not be used and were skipped"),
        });
    }
    Ok(())
}

fn cnn_data(list: &str, out: &Path, params: &Option<PathBuf>, force: bool) -> Result<(), Error> {
    let sets: Vec<(PathBuf, Dataset)> = list
        .split(',')
        .map(|d| {
            let p = PathBuf::from(d.trim());
            Dataset::open(&p).map(|ds| (p, ds))
        })
        .collect::<Result<_, _>>()?;
    let mut inputs: Vec<&Path> = sets.iter().map(|(p, _)| p.as_path()).collect();
    inputs.extend(params.as_deref());
    check_not_input("out", out, &inputs)?;
    let engine = Engine::open(&BackendChoice::Fast, load_params(params)?)?;
    let method = Method::parse("cnn")?;
    let mut session = Session::new(engine, &[method]);
    let names: Vec<String> = sets
        .iter()
        .map(|(p, _)| {
            p.file_name()
                .map_or("dataset".into(), |n| n.to_string_lossy().into_owned())
        })
        .collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(Error::param(
                "dataset",
                format!("two datasets are named `{n}`: each is written to OUT/<its folder name>"),
            ));
        }
    }
    for ((_, ds), name) in sets.iter().zip(&names) {
        let staged = groundseg::files::OutputDir::stage(
            "out",
            &out.join(name),
            groundseg::files::OutputKind::CnnData,
            force,
            &inputs,
        )?;
        let bar = indicatif::ProgressBar::new(ds.frame_count() as u64);
        let (written, left_out) =
            groundseg::eval::cnn_data::export(&mut session, ds, name, staged.path(), |d, _| {
                bar.set_position(d as u64)
            })?;
        bar.finish_and_clear();
        let dir = staged.commit()?;
        println!(
            "{}: {written} labelled frames{}",
            dir.display(),
            if left_out > 0 {
                format!(", {left_out} left out (no bottom frame yet)")
            } else {
                String::new()
            }
        );
    }
    Ok(())
}

struct TrainArgs<'a> {
    dataset: &'a str,
    kind: &'a str,
    out: &'a Path,
    test: Option<&'a str>,
    samples: usize,
    seed: u64,
    fold_seed: u64,
    trees: usize,
    leaves: usize,
    export: Option<&'a Path>,
    engine: EngineArgs,
}

fn train(a: &TrainArgs) -> Result<(), Error> {
    use groundseg::eval::train::{
        feature_method, sample_accuracy, sample_dataset, write_csv, Trainer,
    };
    use groundseg::learn::samples::Samples;
    let trainer = match a.kind {
        "boosted" => {
            if !(1..=1024).contains(&a.trees) {
                return Err(Error::param("trees", format!("{} (1 to 1024)", a.trees)));
            }
            if !(2..=256).contains(&a.leaves) {
                return Err(Error::param("leaves", format!("{} (2 to 256)", a.leaves)));
            }
            Trainer::Boosted(groundseg::learn::boost::Settings {
                trees: a.trees,
                leaves: a.leaves,
                ..Default::default()
            })
        }
        "rep-tree" => Trainer::RepTree(groundseg::learn::rep_tree::Settings {
            seed: a.fold_seed,
            ..Default::default()
        }),
        other => {
            return Err(Error::param(
                "model",
                format!("`{other}`: the trainer, boosted or rep-tree (the model file is --out)"),
            ))
        }
    };
    if !(2..=1_000_000).contains(&a.samples) {
        return Err(Error::param(
            "samples",
            format!("{} (2 to 1000000 a frame)", a.samples),
        ));
    }
    if a.out.extension().is_none_or(|e| e != "json") {
        return Err(Error::param(
            "out",
            format!("{}: the model file must end in .json", a.out.display()),
        ));
    }
    let split = |list: &str| -> Result<Vec<(PathBuf, Dataset)>, Error> {
        list.split(',')
            .map(|d| {
                let p = PathBuf::from(d.trim());
                Dataset::open(&p).map(|ds| (p, ds))
            })
            .collect()
    };
    let train_sets = split(a.dataset)?;
    let test_sets = a.test.map(split).transpose()?.unwrap_or_default();
    let mut inputs: Vec<&Path> = train_sets
        .iter()
        .chain(&test_sets)
        .map(|(p, _)| p.as_path())
        .collect();
    inputs.extend(a.engine.params.as_deref());
    check_not_input("out", a.out, &inputs)?;
    groundseg::files::check_writable(a.out)?;
    let engine = open_engine(&a.engine)?;
    let params = engine.params().clone();
    eprintln!("backend: {}", engine.backend_name());
    let mut session = Session::new(engine, &[feature_method(&params)?]);
    let mut sample = |sets: &[(PathBuf, Dataset)], what: &str| -> Result<Samples, Error> {
        let mut all = Samples::default();
        for (path, ds) in sets {
            let bar = indicatif::ProgressBar::new(ds.frame_count() as u64);
            bar.set_message(format!("{what}: {}", path.display()));
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} frames {msg} {elapsed}",
                )
                .expect("template"),
            );
            let name = path
                .file_name()
                .map_or("dataset".into(), |n| n.to_string_lossy().into_owned());
            let s = sample_dataset(&mut session, ds, &name, a.samples, a.seed, |d, _| {
                bar.set_position(d as u64)
            })?;
            bar.finish_and_clear();
            eprintln!(
                "{what}: {} — {} frames, {} floor and {} obstacle pixels",
                path.display(),
                s.frames.len(),
                s.classes()[0],
                s.classes()[1]
            );
            all.extend(s);
        }
        Ok(all)
    };
    let train_samples = sample(&train_sets, "train")?;
    let test_samples = sample(&test_sets, "test")?;
    if let Some(dir) = a.export {
        make_dir(dir)?;
        write_csv(&train_samples, &params, &dir.join("train.csv"))?;
        if !test_samples.is_empty() {
            write_csv(&test_samples, &params, &dir.join("test.csv"))?;
        }
        eprintln!("samples: {}", dir.display());
    }
    let provenance = groundseg::learn::model::Provenance {
        datasets: train_sets
            .iter()
            .map(|(p, _)| p.display().to_string())
            .collect(),
        seed: a.seed,
        ..Default::default()
    };
    let started = Instant::now();
    let bar = indicatif::ProgressBar::new(match &trainer {
        Trainer::Boosted(s) => s.trees as u64,
        Trainer::RepTree(_) => 1,
    });
    let model =
        groundseg::eval::train::train(a.out, &train_samples, &params, &trainer, provenance, |t| {
            bar.set_position(t as u64)
        })?;
    bar.finish_and_clear();
    groundseg::files::write_text(a.out, &model.to_json())?;
    let (acc, bal) = sample_accuracy(&model, &train_samples);
    println!(
        "{}: {} trees, {} nodes, trained in {:.1} s on {} samples of {} frames",
        a.out.display(),
        model.trees(),
        model.nodes(),
        started.elapsed().as_secs_f64(),
        train_samples.len(),
        train_samples.frames.len()
    );
    println!("training samples: accuracy {acc:.3}, balanced {bal:.3} (seen in training)");
    if !test_samples.is_empty() {
        let (acc, bal) = sample_accuracy(&model, &test_samples);
        println!("held-out samples: accuracy {acc:.3}, balanced {bal:.3}");
    }
    Ok(())
}

fn calibrate(
    dataset: &Path,
    method: &str,
    metric: &str,
    test: Option<&Path>,
    engine_args: &EngineArgs,
    out: &Path,
) -> Result<(), Error> {
    use groundseg::eval::calibrate::{calibrate, Metric};
    let method = Method::parse(method)?;
    let metric = Metric::parse(metric)?;
    // The parameter file and its report are checked before any work: a
    // .toml name (the report takes .md beside it), neither an input.
    if !out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
    {
        return Err(Error::param(
            "out",
            format!(
                "{}: the parameter file is TOML; give it a .toml name (its report goes beside it as .md)",
                out.display()
            ),
        ));
    }
    let md = out.with_extension("md");
    let mut inputs = vec![dataset];
    inputs.extend(test);
    inputs.extend(engine_args.params.as_deref());
    check_not_input("out", out, &inputs)?;
    check_not_input("out", &md, &inputs)?;
    groundseg::files::check_writable(out)?;
    groundseg::files::check_writable(&md)?;
    let data = Dataset::open(dataset)?;
    let test_data = test.map(Dataset::open).transpose()?;
    // The test set must be able to show something too.
    if let Some(td) = &test_data {
        groundseg::eval::calibrate::survey(td)?;
    }
    let base = load_params(&engine_args.params)?;
    let engine = open_engine(engine_args)?;
    eprintln!(
        "backend: {}; calibrating {method} on {}",
        engine.backend_name(),
        dataset.display()
    );
    let (engine, best) = calibrate(engine, &base, &data, method, metric)?;
    for s in &best.skipped {
        eprintln!("skipped {s}");
    }
    let text = toml::to_string(&best.params).map_err(|e| Error::param("params", e.to_string()))?;
    groundseg::files::write_text(
        out,
        &format!(
            "# groundseg calibrate --dataset {} --method {method}: {}\n{text}",
            dataset.display().to_string().replace('\n', " "),
            best.summary
        ),
    )?;
    println!("{method}: {}", best.summary);
    println!("wrote {}", out.display());
    // The report: given and calibrated thresholds on the calibration set and,
    // with --test, on a set the calibration did not see; printed and
    // written beside the parameter file as Markdown.
    let mut report = format!("# Calibration of {method}\n\nChosen on `{}` for {}: {}.\n\n| dataset | thresholds | pixel | balanced | floor IoU |\n|---|---|---|---|---|\n", dataset.display(), metric.name(), best.summary);
    let mut row = |set: &str, which: &str, s: &groundseg::score::Score| {
        println!(
            "  {set:<40} {which:<28} pixel {:.3}  balanced {:.3}  floor IoU {:.3}",
            s.pixel_accuracy(),
            s.balanced_accuracy(),
            s.floor_iou()
        );
        report += &format!(
            "| {set} | {which} | {:.3} | {:.3} | {:.3} |\n",
            s.pixel_accuracy(),
            s.balanced_accuracy(),
            s.floor_iou()
        );
    };
    let run = |engine: Engine, params: &Params, d: &Dataset| {
        groundseg::eval::calibrate::engine_score(engine, params.clone(), d, method)
    };
    let (engine, s) = run(engine, &base, &data)?;
    let cal_name = format!("{} (calibration set)", dataset.display());
    row(&cal_name, "given", &s);
    row(&cal_name, "calibrated", &best.score);
    if let (Some(t), Some(td)) = (test, &test_data) {
        let (e, s0) = run(engine, &base, td)?;
        let (_, s1) = run(e, &best.params, td)?;
        let test_name = format!("{} (test set, unseen)", t.display());
        row(&test_name, "given", &s0);
        row(&test_name, "calibrated on the other set", &s1);
    }
    if !best.skipped.is_empty() {
        report += &format!(
            "\n{} frame(s) of the calibration set could not be used:\n\n",
            best.skipped.len()
        );
        for s in &best.skipped {
            report += &format!("- {s}\n");
        }
    }
    groundseg::files::write_text(&md, &report)?;
    println!("report: {}", md.display());
    Ok(())
}

fn write_fixtures(out: &Path) -> Result<(), Error> {
    use groundseg::scene::{write_sequence, SceneSpec, DEFAULT_SCENES};
    // Every scene is rendered before any replaces its folder: a failure
    // leaves the fixtures as they were.
    let mut staged = Vec::new();
    for (name, height) in DEFAULT_SCENES {
        let spec = SceneSpec::default_scene(&out.join("rooms"), name, height)?;
        let dir = out.join("scenes").join(name);
        let rooms = out.join("rooms");
        let s = OutputDir::stage("out", &dir, OutputKind::Scene, false, &[&rooms])?;
        write_sequence(&spec, s.path(), |_| {})?;
        staged.push(s);
    }
    for s in staged {
        println!("wrote {}", s.commit()?.display());
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn scene(
    room: Option<&Path>,
    (seed, wide): (Option<u64>, bool),
    frames: u32,
    height: f64,
    path: &str,
    front: &str,
    bottom: &str,
    out: &Path,
    force: bool,
) -> Result<(), Error> {
    use groundseg::scene::{path::PathKind, room::Room, write_sequence, SceneSpec, MAX_FRAMES};
    if !(1..=MAX_FRAMES).contains(&frames) {
        return Err(Error::param(
            "frames",
            format!("{frames}: 1..={MAX_FRAMES} frames"),
        ));
    }
    let room_spec = match (room, seed) {
        (Some(r), _) => Room::load(r)?,
        (None, Some(s)) if wide => Room::from_seed(s).widen(s),
        (None, Some(s)) => Room::from_seed(s),
        (None, None) => return Err(Error::param("room", "give --room ROOM.toml or --seed N")),
    };
    let spec = SceneSpec {
        room: room_spec,
        seed: seed.unwrap_or(1),
        frames,
        height,
        path: PathKind::parse(path)?,
        front_size: parse_size(front)?,
        bottom_size: parse_size(bottom)?,
    };
    let inputs: Vec<&Path> = room.into_iter().collect();
    // Rendered beside --out and swapped in whole: no frame of an earlier,
    // longer render survives.
    let staged = OutputDir::stage("out", out, OutputKind::Scene, force, &inputs)?;
    let start = Instant::now();
    write_sequence(&spec, staged.path(), |k| eprint!("\rrendered {k}/{frames}"))?;
    eprintln!();
    staged.commit()?;
    let ms = start.elapsed().as_secs_f64() * 1e3 / frames.max(1) as f64;
    println!(
        "wrote {} ({frames} frames, {ms:.1} ms per frame pair including PNG encoding)",
        out.display()
    );
    Ok(())
}

/// Parses WIDTHxHEIGHT and checks it against the engine's bounds
/// (`check_size`) before anything is made at that size.
fn parse_size(s: &str) -> Result<(u32, u32), Error> {
    let bad = || Error::param("size", format!("`{s}` is not WIDTHxHEIGHT"));
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let (w, h) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    groundseg::plan::check_size(w, h).map_err(|e| Error::param("size", e.to_string()))?;
    Ok((w, h))
}

fn bench_backends(list: &str) -> Result<Vec<BenchBackend>, Error> {
    let gpus = || (0..groundseg::gpu::list_adapters().len()).map(BenchBackend::Gpu);
    let mut out = Vec::new();
    for item in list.split(',').map(str::trim) {
        match item {
            "all" => {
                out.push(BenchBackend::Fast);
                out.extend(gpus());
                out.push(BenchBackend::Reference);
            }
            "cpu" => out.push(BenchBackend::Fast),
            "reference" => out.push(BenchBackend::Reference),
            "gpu" => {
                let all: Vec<_> = gpus().collect();
                if all.is_empty() {
                    return Err(Error::NoAdapter(
                        "no compute adapter for `--backends gpu`".into(),
                    ));
                }
                out.extend(all);
            }
            g if g.starts_with("gpu:") => {
                let n = g[4..].parse().map_err(|_| {
                    Error::param("backends", format!("`{g}`: gpu:N takes an adapter number"))
                })?;
                out.push(BenchBackend::Gpu(n));
            }
            other => {
                return Err(Error::param(
                    "backends",
                    format!("`{other}` is none of cpu, reference, gpu, gpu:N, all"),
                ))
            }
        }
    }
    out.dedup();
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn bench(
    sizes: &str,
    methods: &str,
    backends: &str,
    frames: u32,
    seconds: f64,
    batch: u32,
    stream: bool,
    json: Option<&Path>,
    steps: bool,
    params: &Option<PathBuf>,
) -> Result<(), Error> {
    let sizes = sizes
        .split(',')
        .map(|s| parse_size(s.trim()))
        .collect::<Result<Vec<_>, Error>>()?;
    let methods = if methods == "all" {
        Method::all()
    } else {
        methods
            .split(',')
            .map(|m| Method::parse(m.trim()))
            .collect::<Result<_, _>>()?
    };
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= 3600.0) {
        return Err(Error::param(
            "seconds",
            format!("{seconds} is not in (0, 3600]"),
        ));
    }
    if !(1..=256).contains(&batch) {
        return Err(Error::param("batch", format!("{batch} is not in 1..=256")));
    }
    if stream && batch > 1 {
        return Err(Error::param(
            "stream",
            "streams frames one run at a time: not with --batch".to_string(),
        ));
    }
    // The JSON's folder is checked before the runs, not after them.
    if let Some(file) = json.filter(|p| *p != Path::new("-")) {
        if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                return Err(Error::param(
                    "json",
                    format!("{}: no such folder", dir.display()),
                ));
            }
        }
        let inputs: Vec<&Path> = params.as_deref().into_iter().collect();
        check_not_input("json", file, &inputs)?;
    }
    let spec = BenchSpec {
        sizes,
        methods,
        backends: bench_backends(backends)?,
        frames,
        batch,
        stream,
        budget: std::time::Duration::from_secs_f64(seconds),
        params: load_params(params)?,
    };
    eprintln!("{}", groundseg::bench::machine());
    let rows = groundseg::bench::run(&spec, |r| {
        eprintln!(
            "{} {}x{} on {}: {:.1} frames/s, p50 {:.2} ms, p99 {:.2} ms, refresh {:.1} ms, new bottom {:.1} ms",
            r.method,
            r.width,
            r.height,
            r.backend,
            r.fps,
            r.p50_ms,
            r.p99_ms,
            r.refresh_ms,
            r.new_bottom_ms
        )
    })?;
    print!("{}", groundseg::bench::table(&rows));
    if steps {
        for backend in &spec.backends {
            let mut engine = backend.open(&spec.params)?;
            for &(w, h) in &spec.sizes {
                let s = groundseg::scene::render_default(0, (w, h), (w, h))?;
                for &method in &spec.methods {
                    let mut session = Session::new(engine, &[method]);
                    session.observe_bottom(&s.bottom)?;
                    let reference = session.reference().clone();
                    engine = session.into_engine();
                    // The fast path profiles the reference's steps (it fuses them).
                    println!(
                        "\n{method} {w}x{h}, the plan's steps on {}:",
                        engine.backend_name()
                    );
                    for (label, ms) in engine.profile(&s.front, &reference, method)? {
                        println!("  {ms:>8.2} ms  {label}");
                    }
                }
            }
        }
    }
    if let Some(path) = json {
        let text = serde_json::to_string_pretty(&rows).expect("rows serialise");
        if path == Path::new("-") {
            println!("{text}");
        } else {
            groundseg::files::write_text(path, &(text + "\n"))?;
        }
    }
    Ok(())
}

fn probe(file: &Path, frames: Option<&Path>) -> Result<(), Error> {
    const MAX_RECORDING: u64 = 1 << 30;
    let io = |source| Error::Io {
        path: file.to_path_buf(),
        source,
    };
    let size = groundseg::files::regular_file(file)?;
    if size > MAX_RECORDING {
        return Err(Error::Dataset {
            path: file.to_path_buf(),
            reason: format!("{size} bytes, over the 1 GiB a probe reads"),
        });
    }
    if let Some(dir) = frames {
        check_not_input("frames", dir, &[file])?;
    }
    let bytes = std::fs::read(file).map_err(io)?;
    let p = groundseg::drone::probe::probe(&bytes);
    print!("{}", p.text);
    if let Some(dir) = frames {
        make_dir(dir)?;
        for pic in &p.pictures {
            let path = dir.join(format!("{:010}.png", pic.frame_number));
            save_rgb(&path, &pic.to_frame().to_rgb())?;
        }
        println!("wrote {} pictures to {}", p.pictures.len(), dir.display());
    }
    if p.problems > 0 {
        return Err(Error::Dataset {
            path: file.to_path_buf(),
            reason: format!("{} problem(s) in the recording (listed above)", p.problems),
        });
    }
    if p.text.starts_with("PaVE video: 0 frames") {
        return Err(Error::Dataset {
            path: file.to_path_buf(),
            reason: "neither PaVE video nor navdata".into(),
        });
    }
    Ok(())
}

fn main() -> ExitCode {
    groundseg::gpu::quiet_loader_environment();
    let cli = Cli::parse();
    let default = Command::Demo {
        seconds: 30.0,
        room: RoomArgs {
            room: None,
            seed: None,
        },
        size: "320x180".into(),
        pilot: PilotArgs {
            method: "hsv-outlier".into(),
            pilot: None,
        },
        engine: EngineArgs {
            backend: BackendArg::Auto,
            adapter: None,
            params: None,
            model: None,
        },
        out: PathBuf::from("out/demo"),
        force: false,
        quiet: false,
        live: LiveArgs {
            view: None,
            record: None,
        },
    };
    let result = match cli.command.as_ref().unwrap_or(&default) {
        Command::Segment {
            front,
            bottom,
            method,
            engine,
            out,
            overlay,
            features,
        } => segment(
            front,
            bottom,
            method,
            engine,
            out,
            overlay.as_deref(),
            features.as_deref(),
        ),
        Command::EvalDemo {
            fixtures,
            out,
            engine,
            force,
        } => eval_demo(fixtures, out, engine, *force),
        Command::Demo {
            seconds,
            size,
            room,
            pilot,
            engine,
            out,
            force,
            quiet,
            live,
        } => flying::run_demo(
            *seconds,
            size,
            room,
            pilot,
            engine,
            (out, *force),
            *quiet,
            Default::default(),
            live,
        ),
        Command::Sim {
            rooms,
            seconds,
            seed,
            engine_ms,
            size,
            pilot,
            engine,
            out,
            force,
        } => flying::run_sim(
            size,
            *rooms,
            *seconds,
            *seed,
            *engine_ms,
            pilot,
            engine,
            (out, *force),
        ),
        Command::Emulate {
            bind,
            port,
            room,
            size,
            seconds,
        } => flying::run_emulate(*bind, *port, room, size, *seconds),
        Command::Fly {
            drone,
            port,
            seconds,
            pilot,
            engine,
            live,
        } => flying::run_fly(*drone, *port, *seconds, pilot, engine, live),
        Command::Replay {
            file,
            method,
            pilot,
            engine,
        } => flying::run_replay(file, method.as_deref(), pilot.as_ref(), engine),
        Command::Fixtures { out } => write_fixtures(out),
        Command::Eval {
            dataset,
            method,
            engine,
            bottom_history,
            out,
            force,
        } => eval(dataset, method, engine, *bottom_history, out, *force),
        Command::Train {
            dataset,
            model,
            out,
            test,
            samples,
            seed,
            fold_seed,
            trees,
            leaves,
            export,
            backend,
            params,
        } => train(&TrainArgs {
            dataset,
            kind: model,
            out,
            test: test.as_deref(),
            samples: *samples,
            seed: *seed,
            fold_seed: fold_seed.unwrap_or(*seed),
            trees: *trees,
            leaves: *leaves,
            export: export.as_deref(),
            engine: EngineArgs {
                backend: *backend,
                adapter: None,
                params: params.clone(),
                model: None,
            },
        }),
        Command::CnnData {
            dataset,
            out,
            params,
            force,
        } => cnn_data(dataset, out, params, *force),
        Command::Calibrate {
            dataset,
            method,
            metric,
            test,
            engine,
            out,
        } => calibrate(dataset, method, metric, test.as_deref(), engine, out),
        Command::Scene {
            room,
            seed,
            wide,
            frames,
            height,
            path,
            front_size,
            bottom_size,
            out,
            force,
        } => scene(
            room.as_deref(),
            (*seed, *wide),
            *frames,
            *height,
            path,
            front_size,
            bottom_size,
            out,
            *force,
        ),
        Command::Probe { file, frames } => probe(file, frames.as_deref()),
        Command::Adapters => {
            let list = groundseg::gpu::list_adapters();
            if list.is_empty() {
                println!("no compute-capable adapter found");
            }
            for a in list {
                println!("{a}");
            }
            Ok(())
        }
        Command::Bench {
            size,
            method,
            backends,
            frames,
            seconds,
            batch,
            stream,
            json,
            steps,
            params,
        } => bench(
            size,
            method,
            backends,
            *frames,
            *seconds,
            *batch,
            *stream,
            json.as_deref(),
            *steps,
            params,
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

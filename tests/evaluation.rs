//! Evaluation: metrics and navigation outcomes on tiny datasets whose right
//! answers are worked out by hand; identical metrics from GPU and CPU on the
//! built-in scenes; bad input.

use crate::support::{oracle, per_backend, BackendKind};
use groundseg::dataset::Dataset;
use groundseg::eval::{evaluate, report};
use groundseg::frame::{save_mask, save_rgb, Frame};
use groundseg::params::MaxOutliers;
use groundseg::{Engine, Method, Params};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("groundseg-eval-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn flat(w: u32, h: u32, f: impl Fn(u32, u32) -> u32) -> Frame {
    Frame::new(
        w,
        h,
        (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect(),
    )
}

/// Writes one frame of a dataset sequence.
fn put(dir: &Path, name: &str, front: &Frame, bottom: &Frame, label: Option<&[u8]>) {
    for sub in ["front", "bottom", "label"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    save_rgb(&dir.join(format!("front/{name}.png")), &front.to_rgb()).unwrap();
    save_rgb(&dir.join(format!("bottom/{name}.png")), &bottom.to_rgb()).unwrap();
    if let Some(l) = label {
        save_mask(
            &dir.join(format!("label/{name}.png")),
            front.width,
            front.height,
            l,
        )
        .unwrap();
    }
}

const GREY: u32 = 128 | (128 << 8) | (128 << 16);
const BLUE: u32 = 255 << 16;

/// Evaluates `methods` on `data` with a session over `engine`.
fn run_eval(engine: Engine, data: &Dataset, methods: &[Method]) -> groundseg::eval::Evaluation {
    let mut session = groundseg::Session::new(engine, methods);
    evaluate(&mut session, data, |_, _| {}).unwrap()
}

fn params() -> Params {
    Params {
        max_outliers: MaxOutliers {
            hsv: 0,
            ..MaxOutliers::default()
        },
        ..Params::default()
    }
}

#[test]
fn metrics_worked_out_by_hand() {
    // 15x8 frames (three columns of 5 pixels); label: bottom half floor.
    // Frame 1: the front is the bottom's grey everywhere: every pixel floor.
    // Frame 2: the front is blue: every pixel an obstacle.
    let (w, h) = (15, 8);
    let dir = temp("by-hand");
    let label: Vec<u8> = (0..w * h)
        .map(|p| if p / w >= h / 2 { 255 } else { 0 })
        .collect();
    let bottom = flat(w, h, |_, _| GREY);
    put(
        &dir,
        "000001",
        &flat(w, h, |_, _| GREY),
        &bottom,
        Some(&label),
    );
    put(
        &dir,
        "000002",
        &flat(w, h, |_, _| BLUE),
        &bottom,
        Some(&label),
    );
    let ev = run_eval(
        Engine::reference(params()).unwrap(),
        &Dataset::open(&dir).unwrap(),
        &[Method::parse("hsv-outlier").unwrap()],
    );
    let j = &report::metrics_json(&ev, false)["methods"]["hsv-outlier"];
    // Of 240 labelled pixels: frame 1 gets the 60 floor right and the 60
    // obstacles wrong, frame 2 the reverse.
    assert_eq!(ev.frames, 2);
    assert_eq!(ev.labelled_pixels, 240);
    assert_eq!(j["pixel_accuracy"], 0.5);
    assert_eq!(j["floor"]["tp_rate"], 0.5);
    assert_eq!(j["floor"]["fp_rate"], 0.5);
    assert_eq!(j["obstacle"]["tp_rate"], 0.5);
    assert_eq!(j["obstacle"]["fp_rate"], 0.5);
    assert_eq!(j["balanced_accuracy"], 0.5);
    // IoU: 60 / (60 + 60 missed + 60 false floor).
    assert!((j["floor_iou"].as_f64().unwrap() - 1.0 / 3.0).abs() < 1e-12);
    assert_eq!(j["error_mean"], 0.5);
    assert_eq!(j["error_variance"], 0.0);
    // Navigation: frame 1 all floor, 5 region pixels a column per row: a tie,
    // ahead, as the label's: ideal. Frame 2 no floor: stop while the label
    // shows a way: neutral.
    assert_eq!(j["navigation"]["ideal"], 0.5);
    assert_eq!(j["navigation"]["neutral"], 0.5);
    assert_eq!(j["navigation"]["wrong"], 0.0);
    let csv = std::fs::read_to_string({
        let out = dir.join("report");
        std::fs::create_dir_all(&out).unwrap();
        report::write_report(&ev, &out, 3).unwrap();
        out.join("frames.csv")
    })
    .unwrap();
    assert!(
        csv.contains("000001,hsv-outlier,0.500000,ahead,ahead,ideal"),
        "{csv}"
    );
    assert!(
        csv.contains("000002,hsv-outlier,0.500000,stop,ahead,neutral"),
        "{csv}"
    );
}

#[test]
fn a_way_into_a_blocked_column_is_wrong() {
    // Floor colour only in the left third of the front; the label's floor
    // only in the right third: the method goes left, the label says right.
    let (w, h) = (15, 8);
    let dir = temp("wrong");
    let label: Vec<u8> = (0..w * h)
        .map(|p| if p % w >= 10 { 255 } else { 0 })
        .collect();
    let front = flat(w, h, |x, _| if x < 5 { GREY } else { BLUE });
    put(
        &dir,
        "000001",
        &front,
        &flat(w, h, |_, _| GREY),
        Some(&label),
    );
    let p = Params {
        window: 3,
        ..params()
    };
    let ev = run_eval(
        Engine::reference(p).unwrap(),
        &Dataset::open(&dir).unwrap(),
        &[Method::parse("hsv-outlier").unwrap()],
    );
    let r = &ev.records[0];
    assert_eq!(r.decision.name(3), "left");
    assert_eq!(r.truth.unwrap().name(3), "right");
    assert_eq!(r.outcome.unwrap().to_string(), "wrong");
}

/// The built-in scenes (3 sequences of 8 frames at 320x180), each cut to
/// its first `frames` frames.
fn built_in_scenes(frames: usize) -> Dataset {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/scenes");
    let mut data = Dataset::open(&root).unwrap();
    assert_eq!(data.frame_count(), 24);
    for sequence in &mut data.sequences {
        sequence.frames.truncate(frames);
    }
    data
}

/// The oracle's evaluation of every method on the first `frames` frames
/// of each built-in scene, made once per test process: the per-backend
/// tests of one run share it (the second waits for the first to make it).
fn oracle_evaluation(frames: usize) -> groundseg::eval::Evaluation {
    static MADE: Mutex<Vec<(usize, groundseg::eval::Evaluation)>> = Mutex::new(Vec::new());
    let mut made = MADE.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((_, evaluation)) = made.iter().find(|(n, _)| *n == frames) {
        return evaluation.clone();
    }
    let data = built_in_scenes(frames);
    let evaluation = run_eval(oracle(&Params::default()), &data, &Method::all());
    made.push((frames, evaluation.clone()));
    evaluation
}

/// Every method on `frames` frames of each built-in scene on backend
/// `kind` gives the oracle's metrics and per-frame records.
fn the_oracles_metrics(kind: BackendKind, frames: usize) {
    let data = built_in_scenes(frames);
    let methods = Method::all();
    let a = oracle_evaluation(frames);
    assert_eq!(a.frames, 3 * frames);
    let Some(other) = crate::support::engine(kind, &Params::default()) else {
        return;
    };
    let name = format!("{} ({})", kind.name(), other.backend_name());
    let b = run_eval(other, &data, &methods);
    assert_eq!(
        report::metrics_json(&a, false),
        report::metrics_json(&b, false),
        "{name}"
    );
    for (x, y) in a.records.iter().zip(&b.records) {
        assert_eq!(
            (x.score, x.decision, x.outcome),
            (y.score, y.decision, y.outcome),
            "{name}: {}/{} {}",
            x.sequence,
            x.frame,
            x.method
        );
    }
}

per_backend! { candidates
    /// The first 3 frames of each scene: every method from a sequence's
    /// start until its bottom history (3) is full, every sequence, every
    /// backend; the whole 24 frames are the heavy tier's.
    fn every_backend_gives_the_oracles_metrics_on_the_built_in_scenes(kind) {
        the_oracles_metrics(kind, 3);
    }
}

per_backend! { candidates
    #[ignore = "heavy: every frame of the built-in scenes (minutes on lavapipe); tier 1 runs 3 frames a scene"]
    fn every_backend_gives_the_oracles_metrics_on_every_frame_of_the_built_in_scenes(kind) {
        the_oracles_metrics(kind, 8);
    }
}

#[test]
fn unlabelled_and_broken_datasets() {
    let (w, h) = (15, 8);
    let dir = temp("unlabelled");
    put(
        &dir,
        "000001",
        &flat(w, h, |_, _| GREY),
        &flat(w, h, |_, _| GREY),
        None,
    );
    put(
        &dir,
        "000002",
        &flat(w, h, |_, _| GREY),
        &flat(w, h, |_, _| GREY),
        None,
    );
    // Beside the dataset: an output inside an input folder is refused.
    let out = dir.with_extension("report");
    // `eval` on the CPU backend of this dataset into `out`.
    let eval = |methods: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_groundseg"))
            .args([
                "eval",
                "--dataset",
                dir.to_str().unwrap(),
                "--method",
                methods,
                "--backend",
                "cpu",
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap()
    };
    let o = eval("hsv-outlier");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("accuracy needs labels"));
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert!(metrics["methods"]["hsv-outlier"]["balanced_accuracy"].is_null());
    assert!(
        metrics["methods"]["hsv-outlier"]["ms_per_frame"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    // A front frame that does not decode: reported, skipped, non-zero exit.
    std::fs::write(dir.join("front/000002.png"), b"junk").unwrap();
    let o = eval("hsv-outlier");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("000002.png")
            && err.contains("1 frame(s) could not be used"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    // An unknown method lists the known ones.
    let o = eval("hsv-outlier,magic");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("magic") && err.contains("ulrich-window"),
        "{err}"
    );
}

#[test]
fn bottom_connected_keeps_only_the_floor_that_reaches_the_bottom_row() {
    // Grey floor at the bottom, a blue band across, grey again above it
    // (a floor-coloured wall): `all` calls the top floor, `bottom-connected` does not.
    let (w, h) = (15, 12);
    let front = flat(w, h, |_, y| if (4..7).contains(&y) { BLUE } else { GREY });
    let bottom = flat(w, h, |_, _| GREY);
    let method = Method::parse("hsv-outlier").unwrap();
    let run = |region| {
        let p = Params {
            window: 3,
            floor_region: region,
            ..params()
        };
        let mut engine = Engine::reference(p.clone()).unwrap();
        let mut reference = groundseg::FloorModel::new(3);
        engine
            .observe_bottom(&mut reference, &bottom, method.families())
            .unwrap();
        engine
            .segment(&front, &reference, method, groundseg::Output::MASK)
            .unwrap()
            .mask
    };
    let all = run(groundseg::params::FloorRegion::All);
    let connected = run(groundseg::params::FloorRegion::BottomConnected);
    assert_eq!(all[0], 255, "the top grey rows match the floor");
    assert_eq!(connected[0], 0, "but do not reach the bottom row");
    assert_eq!(all[((h - 1) * w) as usize], 255);
    assert_eq!(
        &all[(9 * w) as usize..],
        &connected[(9 * w) as usize..],
        "the bottom rows are kept"
    );
}

#[test]
fn calibration_finds_the_count_threshold_that_separates_floor_from_obstacle() {
    // Left half the bottom's grey (floor), right half blue (obstacle),
    // window 3. Every blue pixel has 9 or more outlier features, every grey
    // pixel but the boundary column none: a count threshold below 9 is right.
    let (w, h) = (16, 8);
    let dir = temp("calibrate");
    let label: Vec<u8> = (0..w * h)
        .map(|p| if p % w < 8 { 255 } else { 0 })
        .collect();
    let front = flat(w, h, |x, _| if x < 8 { GREY } else { BLUE });
    put(
        &dir,
        "000001",
        &front,
        &flat(w, h, |_, _| GREY),
        Some(&label),
    );
    let base = Params {
        window: 3,
        max_outliers: MaxOutliers {
            hsv: 39,
            ..MaxOutliers::default()
        },
        ..Params::default()
    };
    let engine = Engine::reference(base.clone()).unwrap();
    let data = Dataset::open(&dir).unwrap();
    let method = Method::parse("hsv-outlier").unwrap();
    let (_, best) = groundseg::eval::calibrate::calibrate(
        engine,
        &base,
        &data,
        method,
        groundseg::eval::calibrate::Metric::Balanced,
    )
    .unwrap();
    assert!(best.params.max_outliers.hsv < 9, "{}", best.summary);
    assert!(best.score.balanced_accuracy() > 0.9, "{:?}", best.score);
    // The written thresholds give the same score through the engine.
    let ev = run_eval(
        Engine::reference(best.params.clone()).unwrap(),
        &data,
        &[method],
    );
    assert_eq!(ev.methods[0].score, best.score);
}

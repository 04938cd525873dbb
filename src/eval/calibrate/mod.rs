//! Calibration: the thresholds of one method that maximise a metric
//! (balanced accuracy unless told otherwise) on a labelled dataset.
//!
//! Count thresholds (`max_outliers`) and the colour-distance thresholds are
//! swept exactly on the host from the engine's own per-pixel outputs (the
//! outlier counts; the integer distances D), which is what the mask kernel
//! would decide for each candidate; the IQR factor and the edges, Laws and
//! Ulrich thresholds are swept by running the engine once per candidate.
//! Frames that cannot be used are left out and named. `report` scores the
//! given and the calibrated thresholds side by side and writes them out.

pub mod report;

use crate::dataset::Dataset;
use crate::engine::{Engine, Output};
use crate::error::{Error, Result};
use crate::methods::{Method, Tunables};
use crate::params::{to_q16, FloorRegion, Params};
use crate::score::Score;
use crate::session::walk::{walk, BadFrame, OnBadFrame};
use crate::session::{FrontOutcome, Session};

/// What calibration maximises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    /// Mean of the floor and obstacle true-positive rates.
    Balanced,
    /// Floor intersection over union.
    Iou,
    /// Pixel accuracy.
    Pixel,
}

impl Metric {
    /// Parses balanced, iou or pixel.
    pub fn parse(s: &str) -> Result<Metric> {
        match s {
            "balanced" => Ok(Metric::Balanced),
            "iou" => Ok(Metric::Iou),
            "pixel" => Ok(Metric::Pixel),
            _ => Err(Error::param(
                "metric",
                format!("`{s}`: balanced, iou or pixel"),
            )),
        }
    }

    /// The metric's name.
    pub fn name(self) -> &'static str {
        match self {
            Metric::Balanced => "balanced accuracy",
            Metric::Iou => "floor IoU",
            Metric::Pixel => "pixel accuracy",
        }
    }

    /// The metric of a score.
    pub fn of(self, s: &Score) -> f64 {
        match self {
            Metric::Balanced => s.balanced_accuracy(),
            Metric::Iou => s.floor_iou(),
            Metric::Pixel => s.pixel_accuracy(),
        }
    }
}

/// The calibrated parameters and the score they reach on the calibration set.
#[derive(Clone, Debug)]
pub struct Calibrated {
    /// The parameters.
    pub params: Params,
    /// Their score on the calibration set.
    pub score: Score,
    /// What was chosen, in words.
    pub summary: String,
    /// Frames of the calibration set that could not be used and were
    /// left out, as `sequence/frame: reason`.
    pub skipped: Vec<String>,
}

/// One frame's per-pixel engine outputs, for host-side sweeps.
struct FrameData {
    label: Vec<u8>,
    planes: Vec<Vec<u32>>,
    width: usize,
    height: usize,
    attitude: Option<crate::camera::Attitude>,
}

/// Runs the method over the dataset and keeps, per labelled frame, the
/// outlier counts (`planes` empty: [counts]) or the named feature planes;
/// with the frames that could not be used, named (`sequence/frame: reason`).
fn collect(
    session: &mut Session,
    data: &Dataset,
    planes: &[String],
) -> Result<(Vec<FrameData>, Vec<String>)> {
    let output = if planes.is_empty() {
        Output::COUNTS
    } else {
        Output::ALL
    };
    let mut out = Vec::new();
    let bad = walk(
        session,
        data,
        OnBadFrame::Skip,
        |_, _| {},
        |session, step| {
            let f = step.frame;
            let FrontOutcome::Segmented(mut results) = session.front(&f.front, output)? else {
                return Ok(());
            };
            let Some(label) = f.label else {
                return Ok(());
            };
            let seg = results.remove(0).segmentation;
            let planes = if planes.is_empty() {
                vec![seg.outliers]
            } else {
                planes
                    .iter()
                    .map(|name| {
                        seg.features
                            .iter()
                            .find(|(n, _)| n == name)
                            .map(|(_, p)| p.clone())
                            .expect("plane exists")
                    })
                    .collect()
            };
            out.push(FrameData {
                label,
                planes,
                width: f.front.width as usize,
                height: f.front.height as usize,
                attitude: f.front.attitude,
            });
            Ok(())
        },
    )?;
    if out.is_empty() {
        return Err(Error::Dataset {
            path: data.root.clone(),
            reason: "calibration needs labelled frames".into(),
        });
    }
    Ok((out, bad.iter().map(BadFrame::to_string).collect()))
}

fn score_of(
    frames: &[FrameData],
    region: FloorRegion,
    floor: impl Fn(&FrameData, usize) -> bool + Sync,
) -> Score {
    use rayon::prelude::*;
    let scores: Vec<Score> = frames
        .par_iter()
        .map(|f| {
            let raw: Vec<u8> = (0..f.label.len())
                .map(|p| if floor(f, p) { 255 } else { 0 })
                .collect();
            let mask = crate::nav::floor_region(raw, f.width, f.height, region, f.attitude);
            Score::of(&mask, &f.label)
        })
        .collect();
    let mut s = Score::default();
    for x in &scores {
        s.add(x);
    }
    s
}

/// Scores the whole dataset with the method under `params` (the engine's
/// backend, new plans).
pub fn engine_score(
    engine: Engine,
    params: Params,
    data: &Dataset,
    method: Method,
) -> Result<(Engine, Score)> {
    let (engine, score, _) = scored(engine, params, data, method)?;
    Ok((engine, score))
}

/// `engine_score` with the frames that could not be used, named
/// (`sequence/frame: reason`).
fn scored(
    engine: Engine,
    params: Params,
    data: &Dataset,
    method: Method,
) -> Result<(Engine, Score, Vec<String>)> {
    let mut session = Session::new(engine.with_params(params)?, &[method]);
    let ev = super::evaluate(&mut session, data, |_, _| {})?;
    let bad = ev.skipped.iter().filter(|s| s.failed);
    let bad = bad.map(|s| format!("{}: {}", s.what, s.reason)).collect();
    Ok((session.into_engine(), ev.methods[0].score, bad))
}

/// Every combination of the axes' values, the first axis outermost.
fn combinations(axes: &[Vec<f64>]) -> Vec<Vec<f64>> {
    axes.iter().fold(vec![Vec::new()], |acc, axis| {
        acc.iter()
            .flat_map(|prefix| {
                axis.iter().map(move |&v| {
                    let mut c = prefix.clone();
                    c.push(v);
                    c
                })
            })
            .collect()
    })
}

/// What a dataset offers calibration: labelled floor and obstacle pixels,
/// and the frames that cannot be used (named, with the reason).
#[derive(Clone, Debug, Default)]
pub struct Survey {
    /// Label pixels that are floor (255).
    pub floor: u64,
    /// Label pixels that are obstacle (0).
    pub obstacle: u64,
    /// `sequence/frame: reason` of every frame that failed to load.
    pub skipped: Vec<String>,
}

/// Loads every frame once: counts the labels' classes and names the
/// frames that cannot be used. A dataset whose labels lack either class
/// is an error: thresholds chosen on it would be chosen on nothing.
pub fn survey(data: &Dataset) -> Result<Survey> {
    let mut s = Survey::default();
    for seq in &data.sequences {
        for i in 0..seq.frames.len() {
            match seq.load(i) {
                Ok(f) => {
                    for &v in f.label.iter().flatten() {
                        s.floor += (v == 255) as u64;
                        s.obstacle += (v == 0) as u64;
                    }
                }
                Err(e) => s
                    .skipped
                    .push(format!("{}/{}: {e}", seq.name, seq.frames[i].name)),
            }
        }
    }
    if s.floor == 0 || s.obstacle == 0 {
        return Err(Error::Dataset {
            path: data.root.clone(),
            reason: format!(
                "calibration needs labelled floor (255) and obstacle (0) pixels; the usable labels hold {} floor and {} obstacle pixels{}",
                s.floor,
                s.obstacle,
                if s.skipped.is_empty() { String::new() } else { format!(" ({} frame(s) unusable, first: {})", s.skipped.len(), s.skipped[0]) }
            ),
        });
    }
    Ok(s)
}

/// Calibrates `method` on `data`, starting from `base` (`survey` first:
/// it refuses labels that cannot choose anything).
pub fn calibrate(
    engine: Engine,
    base: &Params,
    data: &Dataset,
    method: Method,
    metric: Metric,
) -> Result<(Engine, Calibrated)> {
    survey(data)?;
    let mut engine = engine.with_params(base.clone())?;
    let mut best: Option<Calibrated> = None;
    // The frames the first run left out (every run leaves out the same).
    let mut skipped: Option<Vec<String>> = None;
    let mut consider = |params: Params, score: Score, summary: String| {
        if best
            .as_ref()
            .is_none_or(|b| metric.of(&score) > metric.of(&b.score))
        {
            best = Some(Calibrated {
                params,
                score,
                summary,
                skipped: Vec::new(),
            });
        }
    };
    match method.recipe().tunables(base) {
        Tunables::Grid {
            axes,
            set,
            describe,
        } => {
            for values in combinations(&axes) {
                let mut p = base.clone();
                set(&mut p, &values);
                let (e, s, bad) = scored(engine, p.clone(), data, method)?;
                engine = e;
                skipped.get_or_insert(bad);
                consider(p, s, describe(&values));
            }
        }
        Tunables::Counts { family, most } => {
            for iqr in [1.0, 1.5, 2.0, 3.0] {
                let mut p = base.clone();
                p.iqr_factor = iqr;
                let mut session = Session::new(engine.with_params(p.clone())?, &[method]);
                let frames = collect(&mut session, data, &[]);
                engine = session.into_engine();
                let (frames, bad) = frames?;
                skipped.get_or_insert(bad);
                for m in 0..=most {
                    let s = score_of(&frames, base.floor_region, |f, q| f.planes[0][q] <= m);
                    let mut pm = p.clone();
                    pm.max_outliers.set(family, m);
                    consider(pm, s, format!("iqr_factor = {iqr}, max_outliers = {m}"));
                }
            }
        }
        Tunables::Distances {
            planes,
            start,
            any,
            set,
        } => {
            // Coordinate ascent over the per-plane thresholds, exact on the
            // integer distances: a test passes iff D <= round(65536 t) * A.
            let mut session = Session::new(engine, &[method]);
            let frames = collect(&mut session, data, &planes);
            engine = session.into_engine();
            let (frames, bad) = frames?;
            skipped.get_or_insert(bad);
            let area = (base.window * base.window) as u64;
            let grid: Vec<f64> = (1..=40).map(|k| k as f64 * 0.05).collect();
            let mut t = start;
            let floor_at = |t: &[f64], f: &FrameData, q: usize| -> bool {
                let pass = |c: usize| (f.planes[c][q] as u64) <= to_q16(t[c]) * area;
                if any {
                    (0..t.len()).any(pass)
                } else {
                    (0..t.len()).all(pass)
                }
            };
            for _round in 0..2 {
                for c in 0..t.len() {
                    let mut best_t = t[c];
                    let mut best_s = metric.of(&score_of(&frames, base.floor_region, |f, q| {
                        floor_at(&t, f, q)
                    }));
                    for &g in &grid {
                        let mut tt = t.clone();
                        tt[c] = g;
                        let s = metric.of(&score_of(&frames, base.floor_region, |f, q| {
                            floor_at(&tt, f, q)
                        }));
                        if s > best_s {
                            (best_s, best_t) = (s, g);
                        }
                    }
                    t[c] = best_t;
                }
            }
            let s = score_of(&frames, base.floor_region, |f, q| floor_at(&t, f, q));
            let mut p = base.clone();
            set(&mut p, &t);
            let shown: Vec<String> = t.iter().map(|v| format!("{v:.2}")).collect();
            consider(p, s, format!("thresholds [{}]", shown.join(", ")));
        }
    }
    let mut best = best.expect("at least one candidate");
    best.skipped = skipped.unwrap_or_default();
    Ok((engine, best))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn png(path: &Path, shade: impl Fn(u32, u32) -> [u8; 3]) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        image::RgbImage::from_fn(64, 48, |x, y| image::Rgb(shade(x, y)))
            .save(path)
            .unwrap();
    }

    #[test]
    fn a_frame_that_cannot_be_used_is_left_out_and_named() {
        let root = std::env::temp_dir().join(format!("groundseg-calibrate-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        // A grey floor, a red block on the right; frame b's label is the wrong size.
        let front = |x: u32, y: u32| {
            if x > 40 {
                [200, 20, 20]
            } else {
                [90 + (x * y % 7) as u8, 90, 90]
            }
        };
        for f in ["a", "b", "c"] {
            png(&root.join(format!("front/{f}.png")), front);
            png(&root.join(format!("bottom/{f}.png")), |x, y| {
                [90 + ((x + y) % 5) as u8, 90, 90]
            });
            let (w, h) = if f == "b" { (32, 24) } else { (64, 48) };
            std::fs::create_dir_all(root.join("label")).unwrap();
            image::GrayImage::from_fn(w, h, |x, _| image::Luma([if x > 40 { 0 } else { 255 }]))
                .save(root.join(format!("label/{f}.png")))
                .unwrap();
        }
        let data = Dataset::open(&root).unwrap();
        let base = Params::default();
        let engine = Engine::reference(base.clone()).unwrap();
        let method = Method::parse("hsv-outlier").unwrap();
        let (_, best) = calibrate(engine, &base, &data, method, Metric::Balanced).unwrap();
        assert_eq!(best.skipped.len(), 1, "{:?}", best.skipped);
        let name = &data.sequences[0].name;
        assert!(
            best.skipped[0].starts_with(&format!("{name}/b: ")),
            "{}",
            best.skipped[0]
        );
        assert!(
            best.skipped[0].contains("label is 32x24"),
            "{}",
            best.skipped[0]
        );
        assert!(best.score.total() > 0);
        std::fs::remove_dir_all(root).unwrap();
    }
}

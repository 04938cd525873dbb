//! Calibration: the thresholds of one method that maximise a metric
//! (balanced accuracy unless told otherwise) on a labelled dataset.
//!
//! Count thresholds (`max_outliers`) and the colour-distance thresholds are
//! swept exactly on the host from the engine's own per-pixel outputs (the
//! outlier counts; the integer distances D), which is what the mask kernel
//! would decide for each candidate; the IQR factor and the edges, Laws and
//! Ulrich thresholds are swept by running the engine once per candidate.

use crate::dataset::Dataset;
use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::method::{Family, Method, Test};
use crate::params::{to_q16, FloorRegion, Params};
use crate::score::Score;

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
}

/// One frame's per-pixel engine outputs, for host-side sweeps.
struct FrameData {
    label: Vec<u8>,
    planes: Vec<Vec<u32>>,
    width: usize,
    height: usize,
}

/// Runs the method over the dataset and keeps, per labelled frame, the
/// outlier counts (`planes` = [counts]) or the named feature planes.
fn collect(
    engine: &mut Engine,
    data: &Dataset,
    method: Method,
    planes: &[&str],
) -> Result<Vec<FrameData>> {
    let families: Vec<Family> = if method.family == Family::Ulrich {
        vec![]
    } else {
        vec![method.family]
    };
    let mut out = Vec::new();
    for seq in &data.sequences {
        let mut reference =
            crate::reference::Reference::new(engine.params().bottom_history as usize);
        for i in 0..seq.frames.len() {
            let f = seq.load(i)?;
            if let Some(b) = &f.bottom {
                engine.observe_bottom(&mut reference, b, &families)?;
            }
            if method.family == Family::Ulrich && reference.front_len() == 0 {
                engine.observe_front(&mut reference, &f.front)?;
            }
            if families.iter().any(|&fam| reference.len(fam) == 0) {
                continue;
            }
            let seg = engine.segment(&f.front, &reference, method, !planes.is_empty(), None)?;
            if method.family == Family::Ulrich {
                engine.observe_front(&mut reference, &f.front)?;
            }
            let Some(label) = f.label else { continue };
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
            });
        }
    }
    if out.is_empty() {
        return Err(Error::Dataset {
            path: data.root.clone(),
            reason: "calibration needs labelled frames".into(),
        });
    }
    Ok(out)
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
            let mask = crate::nav::floor_region(raw, f.width, f.height, region);
            Score::of(&mask, &f.label)
        })
        .collect();
    let mut s = Score::default();
    for x in &scores {
        s.add(x);
    }
    s
}

/// Scores the whole dataset with the engine under `params`.
fn engine_score(
    engine: Engine,
    params: Params,
    data: &Dataset,
    method: Method,
) -> Result<(Engine, Score)> {
    let mut e = Engine::new_like(engine, params)?;
    let ev = super::evaluate(&mut e, data, &[method], |_, _| {})?;
    let s = ev.methods[0].score;
    Ok((e, s))
}

/// Calibrates `method` on `data`, starting from `base`.
pub fn calibrate(
    engine: Engine,
    base: &Params,
    data: &Dataset,
    method: Method,
    metric: Metric,
) -> Result<(Engine, Calibrated)> {
    let mut engine = Engine::new_like(engine, base.clone())?;
    let mut best: Option<Calibrated> = None;
    let mut consider = |params: Params, score: Score, summary: String| {
        if best
            .as_ref()
            .is_none_or(|b| metric.of(&score) > metric.of(&b.score))
        {
            best = Some(Calibrated {
                params,
                score,
                summary,
            });
        }
    };
    match (method.family, method.test) {
        (Family::Ulrich, Test::Outlier) => {
            let grid = [0.002, 0.005, 0.01, 0.02, 0.04, 0.08];
            for &hue in &grid {
                for &int in &grid {
                    let mut p = base.clone();
                    p.ulrich.hue_threshold = hue;
                    p.ulrich.intensity_threshold = int;
                    let (e, s) = engine_score(engine, p.clone(), data, method)?;
                    engine = e;
                    consider(
                        p,
                        s,
                        format!("ulrich.hue_threshold = {hue}, ulrich.intensity_threshold = {int}"),
                    );
                }
            }
        }
        (family, Test::Outlier) => {
            let most = match family {
                Family::Hsv | Family::Rgb => 3 * (base.bins + 3),
                Family::Edges => 1,
                _ => 9,
            };
            for iqr in [1.0, 1.5, 2.0, 3.0] {
                let mut p = base.clone();
                p.iqr_factor = iqr;
                engine = Engine::new_like(engine, p.clone())?;
                let frames = collect(&mut engine, data, method, &[])?;
                for m in 0..=most {
                    let s = score_of(&frames, base.floor_region, |f, q| f.planes[0][q] <= m);
                    let mut pm = p.clone();
                    match family {
                        Family::Hsv => pm.max_outliers.hsv = m,
                        Family::Rgb => pm.max_outliers.rgb = m,
                        Family::Edges => pm.max_outliers.edges = m,
                        _ => pm.max_outliers.laws = m,
                    }
                    consider(pm, s, format!("iqr_factor = {iqr}, max_outliers = {m}"));
                }
            }
        }
        (Family::Hsv | Family::Rgb | Family::Ulrich, Test::Distance) => {
            // Coordinate ascent over the per-channel thresholds, exact on the
            // integer distances: floor iff D_c <= round(65536 t_c) * A for every c.
            let names: Vec<String> = match method.family {
                Family::Ulrich => vec!["H distance".into(), "I distance".into()],
                f => f
                    .channels()
                    .iter()
                    .map(|c| format!("{} distance", c.2))
                    .collect(),
            };
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            let frames = collect(&mut engine, data, method, &refs)?;
            let area = (base.window * base.window) as u64;
            let grid: Vec<f64> = (1..=40).map(|k| k as f64 * 0.05).collect();
            let mut t: Vec<f64> = match method.family {
                Family::Hsv => base.distance.hsv.to_vec(),
                Family::Rgb => base.distance.rgb.to_vec(),
                _ => base.ulrich.window_threshold.to_vec(),
            };
            let both = method.family == Family::Ulrich; // ulrich-window: obstacle only when both fail
            let floor_at = |t: &[f64], f: &FrameData, q: usize| -> bool {
                let pass = |c: usize| (f.planes[c][q] as u64) <= to_q16(t[c]) * area;
                if both {
                    pass(0) || pass(1)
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
            match method.family {
                Family::Hsv => p.distance.hsv = [t[0], t[1], t[2]],
                Family::Rgb => p.distance.rgb = [t[0], t[1], t[2]],
                _ => p.ulrich.window_threshold = [t[0], t[1]],
            }
            let shown: Vec<String> = t.iter().map(|v| format!("{v:.2}")).collect();
            consider(p, s, format!("thresholds [{}]", shown.join(", ")));
        }
        (Family::Edges | Family::Laws, Test::Distance) => {
            let grid: Vec<f64> = if method.family == Family::Edges {
                (1..=12).map(|k| k as f64 * 0.05).collect()
            } else {
                vec![0.1, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0, 1.5, 2.0, 3.0]
            };
            for &g in &grid {
                let mut p = base.clone();
                if method.family == Family::Edges {
                    p.distance.edges = g;
                } else {
                    p.distance.laws = g;
                }
                let (e, s) = engine_score(engine, p.clone(), data, method)?;
                engine = e;
                consider(p, s, format!("threshold {g:.2}"));
            }
        }
    }
    let best = best.expect("at least one candidate");
    Ok((engine, best))
}

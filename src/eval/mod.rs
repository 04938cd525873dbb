//! Evaluation: every chosen method over a dataset, as the thesis measured
//! it and further. Per frame: the mask from the engine, its score against
//! the label (labelled pixels only), the navigation decision against the
//! label's, the time. Per method: pixel accuracy, TP and FP rates per
//! class, balanced accuracy, floor IoU, the mean and variance of the
//! per-frame normalised error, navigation ideal / neutral / wrong, ms per
//! frame. `report` writes it out, `summary` tabulates it and judges the
//! run; `calibrate` searches thresholds.

pub mod calibrate;
pub mod metrics;
pub mod report;
pub mod summary;
pub mod svg;

use crate::dataset::Dataset;
use crate::engine::Output;
use crate::error::Result;
use crate::frame::Frame;
use crate::methods::Method;
use crate::nav::{navigate, navigate_label, outcome, Decision, Outcome};
use crate::params::FloorRegion;
use crate::score::Score;
use crate::session::walk::{walk, BadFrame, OnBadFrame, Step};
use crate::session::{FrontOutcome, Session};
use metrics::MethodMetrics;

/// One frame's result for one method.
#[derive(Clone, Debug)]
pub struct FrameRecord {
    /// Sequence name.
    pub sequence: String,
    /// Frame name.
    pub frame: String,
    /// The method.
    pub method: Method,
    /// Pixel counts against the label (None without a label).
    pub score: Option<Score>,
    /// The way the mask says.
    pub decision: Decision,
    /// The way the label says.
    pub truth: Option<Decision>,
    /// How the two compare.
    pub outcome: Option<Outcome>,
    /// Milliseconds of the segmentation.
    pub ms: f64,
}

impl FrameRecord {
    /// The thesis's normalised error: wrongly classified labelled pixels over labelled pixels.
    pub fn error(&self) -> Option<f64> {
        self.score
            .filter(|s| s.total() > 0)
            .map(|s| 1.0 - s.pixel_accuracy())
    }
}

/// A frame kept for the overlay pictures.
#[derive(Clone, Debug)]
pub struct Sample {
    /// Sequence name.
    pub sequence: String,
    /// Frame name.
    pub frame: String,
    /// The front frame.
    pub front: Frame,
    /// Its label.
    pub label: Option<Vec<u8>>,
    /// The label's way.
    pub truth: Option<Decision>,
    /// Per method: mask and decision.
    pub masks: Vec<(Method, Vec<u8>, Decision)>,
}

/// A frame that could not be evaluated.
#[derive(Clone, Debug)]
pub struct Skipped {
    /// Sequence and frame.
    pub what: String,
    /// Why.
    pub reason: String,
    /// True when the frame failed to load (the run then exits non-zero).
    pub failed: bool,
}

/// A whole evaluation.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// The dataset's root.
    pub dataset: String,
    /// Frames evaluated.
    pub frames: usize,
    /// Labelled pixels over those frames.
    pub labelled_pixels: u64,
    /// Of which floor (255).
    pub floor_pixels: u64,
    /// The backend's description.
    pub backend: String,
    /// Per method, in the order asked.
    pub methods: Vec<MethodMetrics>,
    /// Every frame and method.
    pub records: Vec<FrameRecord>,
    /// Frames kept for pictures.
    pub samples: Vec<Sample>,
    /// Frames not evaluated.
    pub skipped: Vec<Skipped>,
    /// Frames of the dataset that have a label file.
    pub labelled_frames: usize,
    /// What makes the figures weaker than they look, in words (also in
    /// the report): frames left out, methods that ran on nothing, labels
    /// of one class only.
    pub warnings: Vec<String>,
}

impl Evaluation {
    /// Why the run scored nothing worth a number, if so: no frame
    /// segmented, a method that segmented none, or labels in the dataset
    /// of which none was scored. The command then exits non-zero.
    pub fn scored_nothing(&self) -> Option<String> {
        if self.frames == 0 {
            return Some(format!(
                "no frame was segmented ({} skipped)",
                self.skipped.len()
            ));
        }
        if let Some(m) = self.methods.iter().find(|m| m.frames == 0) {
            return Some(format!(
                "{} segmented no frame: it had no reference in any sequence",
                m.method
            ));
        }
        if self.labelled_frames > 0 && self.labelled_pixels == 0 {
            return Some(format!(
                "{} frame(s) have labels, but no labelled frame was segmented",
                self.labelled_frames
            ));
        }
        None
    }

    fn collect_warnings(&mut self) {
        let mut w = Vec::new();
        let failed = self.skipped.iter().filter(|s| s.failed).count();
        if failed > 0 {
            w.push(format!(
                "{failed} frame(s) could not be used and were skipped (each is named)"
            ));
        }
        let waiting = self.skipped.len() - failed;
        if waiting > 0 {
            w.push(format!(
                "{waiting} frame(s) came before any bottom frame of their sequence and were not segmented"
            ));
        }
        for m in &self.methods {
            if m.unready > 0 && m.frames > 0 {
                w.push(format!(
                    "{}: {} frame(s) without its reference were not segmented",
                    m.method, m.unready
                ));
            }
        }
        if let Some(why) = self.scored_nothing() {
            w.push(why);
        }
        let (floor, all) = (self.floor_pixels, self.labelled_pixels);
        if all > 0 && (floor == 0 || floor == all) {
            w.push(format!(
                "every labelled pixel scored is {}: balanced accuracy and floor IoU mean little",
                if floor == 0 {
                    "obstacle (0)"
                } else {
                    "floor (255)"
                }
            ));
        }
        self.warnings = w;
    }
}

/// How many frames the report pictures.
pub const SAMPLES: usize = 6;

/// Evaluates the session's methods over every frame of `dataset`, by the
/// session's per-sequence policy (the bottom and trapezoid histories run
/// within each sequence). `progress` is called after each frame with
/// (done, total).
pub fn evaluate(
    session: &mut Session,
    dataset: &Dataset,
    progress: impl FnMut(usize, usize),
) -> Result<Evaluation> {
    let every = (dataset.frame_count() / SAMPLES).max(1);
    let nav = session.engine().params().navigation.clone();
    let methods = session.methods().to_vec();
    let mut ev = Evaluation {
        dataset: dataset.root.display().to_string(),
        frames: 0,
        labelled_pixels: 0,
        floor_pixels: 0,
        backend: session.engine().backend_name(),
        methods: methods.iter().map(|&m| MethodMetrics::new(m)).collect(),
        records: Vec::new(),
        samples: Vec::new(),
        skipped: Vec::new(),
        labelled_frames: dataset
            .sequences
            .iter()
            .flat_map(|s| &s.frames)
            .filter(|f| f.label.is_some())
            .count(),
        warnings: Vec::new(),
    };
    // Frames that cannot be loaded or segmented (unreadable, not a
    // regular file, over the size bounds, a bad label) are skipped and
    // named; the run goes on.
    let mut waiting = Vec::new();
    let by_horizon = session.engine().params().floor_region == FloorRegion::BelowHorizon;
    let mut unlevelled = 0;
    let bad = walk(
        session,
        dataset,
        OnBadFrame::Skip,
        progress,
        |session, step| {
            let Step {
                sequence: seq,
                index,
                frame: f,
            } = step;
            let results = match session.front(&f.front, Output::MASK)? {
                FrontOutcome::Skipped(reason) => {
                    for m in &mut ev.methods {
                        m.unready += 1;
                    }
                    let what = format!("{}/{}", seq.name, f.name);
                    waiting.push((
                        index,
                        Skipped {
                            what,
                            reason,
                            failed: false,
                        },
                    ));
                    return Ok(());
                }
                FrontOutcome::Segmented(results) => results,
            };
            let (w, h) = (f.front.width, f.front.height);
            unlevelled += (f.front.attitude.is_none() && by_horizon) as usize;
            let truth = f.label.as_ref().map(|l| navigate_label(l, w, h, &nav));
            let keep = index % every == 0 && ev.samples.len() < SAMPLES;
            let mut sample_masks = Vec::new();
            for (metrics, &m) in ev.methods.iter_mut().zip(&methods) {
                if !results.iter().any(|r| r.method == m) {
                    metrics.unready += 1;
                }
            }
            for r in results {
                let k = methods
                    .iter()
                    .position(|&m| m == r.method)
                    .expect("a session method");
                let mask = r.segmentation.mask;
                let n = navigate(&mask, w, h, &nav);
                let record = FrameRecord {
                    sequence: seq.name.clone(),
                    frame: f.name.clone(),
                    method: r.method,
                    score: f.label.as_ref().map(|l| Score::of(&mask, l)),
                    decision: n.decision,
                    truth: truth.as_ref().map(|t| t.decision),
                    outcome: truth.as_ref().map(|t| outcome(n.decision, t, &nav)),
                    ms: r.ms,
                };
                ev.methods[k].add(&record, nav.columns);
                ev.records.push(record);
                if keep {
                    sample_masks.push((r.method, mask, n.decision));
                }
            }
            if let Some(l) = &f.label {
                ev.labelled_pixels += l.iter().filter(|&&v| v == 0 || v == 255).count() as u64;
                ev.floor_pixels += l.iter().filter(|&&v| v == 255).count() as u64;
            }
            if keep {
                ev.samples.push(Sample {
                    sequence: seq.name.clone(),
                    frame: f.name,
                    front: f.front,
                    label: f.label,
                    truth: truth.map(|t| t.decision),
                    masks: sample_masks,
                });
            }
            ev.frames += 1;
            Ok(())
        },
    )?;
    ev.skipped = merge_skipped(bad, waiting);
    ev.collect_warnings();
    if unlevelled > 0 {
        ev.warnings.push(format!(
            "below-horizon: {unlevelled} frame(s) have no camera angles (frames.csv's pitch_deg, roll_deg) and got the bottom-connected rule alone"
        ));
    }
    Ok(ev)
}

/// The frames that could not be used and those that waited for their
/// reference, in the walk's order.
fn merge_skipped(bad: Vec<BadFrame>, waiting: Vec<(usize, Skipped)>) -> Vec<Skipped> {
    let mut all: Vec<(usize, Skipped)> = bad
        .into_iter()
        .map(|b| {
            let skipped = Skipped {
                what: b.what,
                reason: b.reason,
                failed: true,
            };
            (b.index, skipped)
        })
        .chain(waiting)
        .collect();
    all.sort_by_key(|&(index, _)| index);
    all.into_iter().map(|(_, s)| s).collect()
}

//! Per-method figures, accumulated frame by frame.

use super::FrameRecord;
use crate::methods::Method;
use crate::nav::Outcome;
use crate::score::{ratio, Score};
use serde_json::{json, Value};

/// The running totals of one method.
#[derive(Clone, Debug)]
pub struct MethodMetrics {
    /// The method.
    pub method: Method,
    /// Pixel counts over all labelled frames.
    pub score: Score,
    /// Per-frame normalised errors (labelled frames).
    pub errors: Vec<f64>,
    /// Ideal, neutral, wrong counts (labelled frames).
    pub outcomes: [u64; 3],
    /// Frames segmented.
    pub frames: u64,
    /// Frames this method could not segment for want of its reference
    /// (a bottom method before the sequence's first bottom frame) while
    /// another method of the run could.
    pub unready: u64,
    /// Total milliseconds.
    pub ms: f64,
}

impl MethodMetrics {
    /// Empty totals.
    pub fn new(method: Method) -> MethodMetrics {
        MethodMetrics {
            method,
            score: Score::default(),
            errors: Vec::new(),
            outcomes: [0; 3],
            frames: 0,
            unready: 0,
            ms: 0.0,
        }
    }

    /// Adds one frame.
    pub fn add(&mut self, r: &FrameRecord) {
        self.frames += 1;
        self.ms += r.ms;
        if let Some(s) = &r.score {
            self.score.add(s);
        }
        if let Some(e) = r.error() {
            self.errors.push(e);
        }
        if let Some(o) = r.outcome {
            self.outcomes[match o {
                Outcome::Ideal => 0,
                Outcome::Neutral => 1,
                Outcome::Wrong => 2,
            }] += 1;
        }
    }

    /// Mean of the per-frame errors.
    pub fn error_mean(&self) -> f64 {
        if self.errors.is_empty() {
            return 0.0;
        }
        self.errors.iter().sum::<f64>() / self.errors.len() as f64
    }

    /// Population variance of the per-frame errors.
    pub fn error_variance(&self) -> f64 {
        if self.errors.is_empty() {
            return 0.0;
        }
        let m = self.error_mean();
        self.errors.iter().map(|e| (e - m) * (e - m)).sum::<f64>() / self.errors.len() as f64
    }

    /// Fractions of frames whose decision was ideal, neutral, wrong.
    pub fn navigation(&self) -> [f64; 3] {
        let n: u64 = self.outcomes.iter().sum();
        self.outcomes.map(|c| ratio(c, n))
    }

    /// Milliseconds per frame.
    pub fn ms_per_frame(&self) -> f64 {
        if self.frames == 0 {
            0.0
        } else {
            self.ms / self.frames as f64
        }
    }

    /// The method's entry of metrics.json; accuracy fields are null
    /// without labels.
    pub fn to_json(&self, timing: bool) -> Value {
        let s = &self.score;
        let labelled = s.total() > 0;
        let some = |v: f64| if labelled { json!(v) } else { Value::Null };
        let floor_n = s.floor_hit + s.floor_miss;
        let obstacle_n = s.obstacle_hit + s.obstacle_miss;
        let [ideal, neutral, wrong] = self.navigation();
        json!({
            "pixel_accuracy": some(s.pixel_accuracy()),
            "balanced_accuracy": some(s.balanced_accuracy()),
            "floor_iou": some(s.floor_iou()),
            "floor": {"tp_rate": some(ratio(s.floor_hit, floor_n)), "fp_rate": some(ratio(s.obstacle_miss, obstacle_n))},
            "obstacle": {"tp_rate": some(ratio(s.obstacle_hit, obstacle_n)), "fp_rate": some(ratio(s.floor_miss, floor_n))},
            "error_mean": some(self.error_mean()),
            "error_variance": some(self.error_variance()),
            "navigation": {"ideal": some(ideal), "neutral": some(neutral), "wrong": some(wrong)},
            "frames": self.frames,
            "frames_without_reference": self.unready,
            "ms_per_frame": if timing { json!(self.ms_per_frame()) } else { Value::Null },
        })
    }
}

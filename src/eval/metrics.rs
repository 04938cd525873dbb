//! Per-method figures, accumulated frame by frame.

use super::FrameRecord;
use crate::methods::Method;
use crate::nav::{Decision, Outcome};
use crate::score::{ratio, Score};
use serde_json::{json, Value};

/// What a method decided on the frames whose label says stop.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StopTruth {
    /// Such frames.
    pub frames: u64,
    /// Sent ahead: in flight, a collision.
    pub ahead: u64,
    /// Stopped, as the label says.
    pub stop: u64,
}

/// Whether column `k` of `columns` looks straight ahead: the middle one,
/// or either of the middle two of an even count.
pub fn is_ahead(k: u32, columns: u32) -> bool {
    let columns = columns.max(1);
    2 * k + 1 == columns
        || (columns.is_multiple_of(2) && (k == columns / 2 - 1 || k == columns / 2))
}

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
    /// The same over the frames whose label leaves a way free.
    pub free_way: [u64; 3],
    /// Frames whose label says stop, and of them those the method sent
    /// ahead (the middle column, or the middle two of an even count) and
    /// those it stopped on.
    pub stop_truth: StopTruth,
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
            free_way: [0; 3],
            stop_truth: StopTruth::default(),
            frames: 0,
            unready: 0,
            ms: 0.0,
        }
    }

    /// Adds one frame, decided over `columns` columns.
    pub fn add(&mut self, r: &FrameRecord, columns: u32) {
        self.frames += 1;
        self.ms += r.ms;
        if let Some(s) = &r.score {
            self.score.add(s);
        }
        if let Some(e) = r.error() {
            self.errors.push(e);
        }
        if let Some(o) = r.outcome {
            let k = match o {
                Outcome::Ideal => 0,
                Outcome::Neutral => 1,
                Outcome::Wrong => 2,
            };
            self.outcomes[k] += 1;
            if r.truth != Some(Decision::Stop) {
                self.free_way[k] += 1;
            }
        }
        if r.truth == Some(Decision::Stop) {
            let t = &mut self.stop_truth;
            t.frames += 1;
            match r.decision {
                Decision::Stop => t.stop += 1,
                Decision::Column(k) if is_ahead(k, columns) => t.ahead += 1,
                Decision::Column(_) => {}
            }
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

    /// Fractions of the free-way frames whose decision was ideal, neutral, wrong.
    pub fn free_way_navigation(&self) -> [f64; 3] {
        let n: u64 = self.free_way.iter().sum();
        self.free_way.map(|c| ratio(c, n))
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
        let [free_ideal, free_neutral, free_wrong] = self.free_way_navigation();
        let t = self.stop_truth;
        let stop_truth = json!({
            "frames": t.frames,
            "ahead": t.ahead,
            "stop": t.stop,
            "ahead_share": if t.frames > 0 { json!(ratio(t.ahead, t.frames)) } else { Value::Null },
            "stop_share": if t.frames > 0 { json!(ratio(t.stop, t.frames)) } else { Value::Null },
        });
        let free_n: u64 = self.free_way.iter().sum();
        let free = |v: f64| if free_n > 0 { json!(v) } else { Value::Null };
        json!({
            "pixel_accuracy": some(s.pixel_accuracy()),
            "balanced_accuracy": some(s.balanced_accuracy()),
            "floor_iou": some(s.floor_iou()),
            "floor": {"tp_rate": some(ratio(s.floor_hit, floor_n)), "fp_rate": some(ratio(s.obstacle_miss, obstacle_n))},
            "obstacle": {"tp_rate": some(ratio(s.obstacle_hit, obstacle_n)), "fp_rate": some(ratio(s.floor_miss, floor_n))},
            "error_mean": some(self.error_mean()),
            "error_variance": some(self.error_variance()),
            "navigation": {"ideal": some(ideal), "neutral": some(neutral), "wrong": some(wrong)},
            "free_way": {"frames": free_n, "ideal": free(free_ideal), "neutral": free(free_neutral), "wrong": free(free_wrong)},
            "stop_truth": stop_truth,
            "frames": self.frames,
            "frames_without_reference": self.unready,
            "ms_per_frame": if timing { json!(self.ms_per_frame()) } else { Value::Null },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(decision: Decision, truth: Decision, outcome: Outcome) -> FrameRecord {
        FrameRecord {
            sequence: "s".into(),
            frame: "f".into(),
            method: Method::parse("cnn").unwrap(),
            score: None,
            decision,
            truth: Some(truth),
            outcome: Some(outcome),
            ms: 1.0,
        }
    }

    #[test]
    fn stop_truth_frames_are_counted_apart_from_the_free_way_ones() {
        let mut m = MethodMetrics::new(Method::parse("cnn").unwrap());
        let (left, ahead) = (Decision::Column(0), Decision::Column(1));
        m.add(&record(ahead, ahead, Outcome::Ideal), 3);
        m.add(&record(left, ahead, Outcome::Neutral), 3);
        m.add(&record(ahead, Decision::Stop, Outcome::Wrong), 3);
        m.add(&record(left, Decision::Stop, Outcome::Wrong), 3);
        m.add(&record(Decision::Stop, Decision::Stop, Outcome::Ideal), 3);
        assert_eq!(m.outcomes, [2, 1, 2]);
        assert_eq!(m.free_way, [1, 1, 0]);
        assert_eq!(
            m.stop_truth,
            StopTruth {
                frames: 3,
                ahead: 1,
                stop: 1
            }
        );
        let j = m.to_json(false);
        assert_eq!(j["free_way"]["ideal"], 0.5);
        assert!((j["stop_truth"]["ahead_share"].as_f64().unwrap() - 1.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn ahead_is_the_middle_column_or_the_middle_two() {
        assert!(is_ahead(1, 3) && !is_ahead(0, 3) && !is_ahead(2, 3));
        assert!(is_ahead(0, 1));
        assert!(is_ahead(1, 4) && is_ahead(2, 4) && !is_ahead(0, 4) && !is_ahead(3, 4));
        assert!(is_ahead(2, 5) && !is_ahead(1, 5));
    }
}

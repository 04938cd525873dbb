//! What `groundseg eval` says after the report is written: the table of
//! figures, a row a method, and the verdict (an error when the run scored
//! nothing worth a number or skipped a frame that failed).

use super::Evaluation;
use crate::error::{Error, Result};
use std::path::Path;

/// The table of figures: a header, then a row a method in the order asked;
/// a figure over nothing (no labelled pixel) is a dash. `ideal` and `wrong`
/// are over the frames whose label leaves a way free; `stop>ahead` counts
/// the frames whose label says stop that the method sent ahead.
pub fn table(ev: &Evaluation) -> Vec<String> {
    let mut lines = vec![format!(
        "{:<15} {:>8} {:>8} {:>8} {:>7} {:>7} {:>10} {:>7} {:>8}",
        "method",
        "pixel",
        "balanced",
        "floorIoU",
        "ideal",
        "wrong",
        "stop>ahead",
        "error",
        "ms/frame"
    )];
    for m in &ev.methods {
        let j = m.to_json(true);
        let cell = |v: &serde_json::Value, width: usize, digits: usize| {
            v.as_f64().map_or(format!("{:>width$}", "–"), |f| {
                format!("{f:>width$.digits$}")
            })
        };
        let t = m.stop_truth;
        let stop = if t.frames > 0 {
            format!("{}/{}", t.ahead, t.frames)
        } else {
            "–".into()
        };
        lines.push(format!(
            "{:<15} {} {} {} {} {} {:>10} {} {:>8.1}",
            m.method.to_string(),
            cell(&j["pixel_accuracy"], 8, 3),
            cell(&j["balanced_accuracy"], 8, 3),
            cell(&j["floor_iou"], 8, 3),
            cell(&j["free_way"]["ideal"], 7, 2),
            cell(&j["free_way"]["wrong"], 7, 2),
            stop,
            cell(&j["error_mean"], 7, 3),
            m.ms_per_frame()
        ));
    }
    lines
}

/// An error naming `dataset` when the evaluation scored nothing
/// (`Evaluation::scored_nothing`) or skipped a frame that failed; the
/// command then exits non-zero, after writing the report.
pub fn verdict(ev: &Evaluation, dataset: &Path) -> Result<()> {
    let bad = |reason| Error::Dataset {
        path: dataset.to_path_buf(),
        reason,
    };
    if let Some(why) = ev.scored_nothing() {
        return Err(bad(why));
    }
    let failed = ev.skipped.iter().filter(|s| s.failed).count();
    if failed > 0 {
        let why = format!("{failed} frame(s) could not be used and were skipped");
        return Err(bad(why));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::metrics::MethodMetrics;
    use crate::eval::Skipped;
    use crate::methods::Method;
    use crate::score::Score;

    fn evaluation() -> Evaluation {
        let hsv = Method::parse("hsv-outlier").unwrap();
        let ulrich = Method::parse("ulrich").unwrap();
        let mut scored = MethodMetrics::new(hsv);
        scored.score = Score {
            floor_hit: 3,
            floor_miss: 1,
            obstacle_hit: 5,
            obstacle_miss: 1,
        };
        (scored.frames, scored.ms) = (2, 5.0);
        let mut unlabelled = MethodMetrics::new(ulrich);
        (unlabelled.frames, unlabelled.ms) = (2, 3.0);
        Evaluation {
            dataset: "d".into(),
            frames: 2,
            labelled_pixels: 10,
            floor_pixels: 4,
            backend: "reference".into(),
            methods: vec![scored, unlabelled],
            records: Vec::new(),
            samples: Vec::new(),
            skipped: Vec::new(),
            labelled_frames: 2,
            warnings: Vec::new(),
        }
    }

    #[test]
    fn the_table_has_a_row_a_method_and_dashes_for_figures_over_nothing() {
        let t = table(&evaluation());
        assert_eq!(t.len(), 3);
        assert!(t[0].starts_with("method          "), "{}", t[0]);
        assert!(
            t[1].starts_with("hsv-outlier        0.800    0.792    0.600"),
            "{}",
            t[1]
        );
        assert!(t[1].ends_with("     2.5"), "{}", t[1]);
        assert!(
            t[2].starts_with("ulrich                 –        –        –"),
            "{}",
            t[2]
        );
    }

    #[test]
    fn the_verdict_fails_on_a_failed_frame_and_on_nothing_scored() {
        let d = Path::new("scenes/x");
        let mut ev = evaluation();
        verdict(&ev, d).unwrap();
        let waited = Skipped {
            what: "s/1".into(),
            reason: "no bottom frame yet".into(),
            failed: false,
        };
        ev.skipped.push(waited.clone());
        verdict(&ev, d).unwrap();
        ev.skipped.push(Skipped {
            failed: true,
            ..waited
        });
        let e = verdict(&ev, d).unwrap_err().to_string();
        assert!(
            e.contains("scenes/x") && e.contains("1 frame(s) could not be used"),
            "{e}"
        );
        ev.frames = 0;
        let e = verdict(&ev, d).unwrap_err().to_string();
        assert!(e.contains("no frame was segmented (2 skipped)"), "{e}");
    }
}

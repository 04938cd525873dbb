//! The calibration's report: the given and the calibrated thresholds
//! scored on the calibration set and, with a test set, on a set the
//! calibration did not see; as the rows `groundseg calibrate` prints and as
//! the Markdown written beside the parameter file. Also the checks on
//! those two outputs and the parameter file's text.

use super::{engine_score, Calibrated, Metric};
use crate::dataset::Dataset;
use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::files::{check_not_input, check_writable};
use crate::methods::Method;
use crate::params::Params;
use crate::score::Score;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Checks the parameter file to write and its report before any work: a
/// .toml name, neither one an input, both writable. Returns the report's
/// path (the parameter file's, ending in .md).
pub fn check_outputs(out: &Path, inputs: &[&Path], force: bool) -> Result<PathBuf> {
    if !out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
    {
        let why = format!(
            "{}: the parameter file is TOML; give it a .toml name (its report goes beside it as .md)",
            out.display()
        );
        return Err(Error::param("out", why));
    }
    let md = out.with_extension("md");
    check_not_input("out", out, inputs)?;
    check_not_input("out", &md, inputs)?;
    check_writable(out)?;
    check_writable(&md)?;
    if !force {
        // Replace only what an earlier calibration wrote: a P.md the user
        // keeps beside P.toml is not lost to the report.
        for (path, marker) in [(out, PARAMETER_MARK), (md.as_path(), REPORT_MARK)] {
            if path.exists() && !crate::files::begins_with(path, marker.as_bytes()) {
                let why = format!(
                    "{}: exists and is not an earlier calibration's {}; give another --out, or --force to replace it",
                    path.display(),
                    if path == out { "parameter file" } else { "report" }
                );
                return Err(Error::param("out", why));
            }
        }
    }
    Ok(md)
}

/// How a parameter file written by `calibrate` begins.
const PARAMETER_MARK: &str = "# groundseg calibrate ";
/// How its report begins.
const REPORT_MARK: &str = "# Calibration of ";

/// The parameter file's text: a header comment (the command that chose
/// the thresholds on `data`, and what it chose), then the parameters.
pub fn parameter_file(best: &Calibrated, data: &Dataset, method: Method) -> Result<String> {
    let text = toml::to_string(&best.params).map_err(|e| Error::param("params", e.to_string()))?;
    Ok(format!(
        "# groundseg calibrate --dataset {} --method {method}: {}\n{text}",
        data.root.display().to_string().replace('\n', " "),
        best.summary
    ))
}

/// One row of the report: a set, a choice of thresholds, their score.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The set, with its role (`ROOT (calibration set)`, `ROOT (test set, unseen)`).
    pub set: String,
    /// Which thresholds: given, calibrated, calibrated on the other set.
    pub thresholds: &'static str,
    /// Their score on the set.
    pub score: Score,
}

/// The report of a calibration.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// The method calibrated.
    pub method: Method,
    /// The calibration set's root, as given.
    pub dataset: String,
    /// What the calibration maximised.
    pub metric: Metric,
    /// What it chose, in words.
    pub summary: String,
    /// The rows: the calibration set given and calibrated, then the test
    /// set's given and calibrated when there is one.
    pub rows: Vec<Row>,
    /// The calibration set's frames that could not be used.
    pub skipped: Vec<String>,
}

impl Report {
    /// Scores the thresholds `base` gave and those `best` chose, on `data`
    /// (where they were chosen) and on `test`; on `engine`'s backend,
    /// which is handed back.
    pub fn score(
        engine: Engine,
        base: &Params,
        best: &Calibrated,
        data: &Dataset,
        test: Option<&Dataset>,
        method: Method,
        metric: Metric,
    ) -> Result<(Engine, Report)> {
        let (mut engine, given) = engine_score(engine, base.clone(), data, method)?;
        let set = format!("{} (calibration set)", data.root.display());
        let mut rows = vec![
            Row {
                set: set.clone(),
                thresholds: "given",
                score: given,
            },
            Row {
                set,
                thresholds: "calibrated",
                score: best.score,
            },
        ];
        if let Some(t) = test {
            let (e, given) = engine_score(engine, base.clone(), t, method)?;
            let (e, calibrated) = engine_score(e, best.params.clone(), t, method)?;
            engine = e;
            let set = format!("{} (test set, unseen)", t.root.display());
            rows.push(Row {
                set: set.clone(),
                thresholds: "given",
                score: given,
            });
            rows.push(Row {
                set,
                thresholds: "calibrated on the other set",
                score: calibrated,
            });
        }
        let report = Report {
            method,
            dataset: data.root.display().to_string(),
            metric,
            summary: best.summary.clone(),
            rows,
            skipped: best.skipped.clone(),
        };
        Ok((engine, report))
    }

    /// The rows as printed, one a line.
    pub fn lines(&self) -> Vec<String> {
        self.rows
            .iter()
            .map(|r| {
                let s = &r.score;
                format!(
                    "  {:<40} {:<28} pixel {:.3}  balanced {:.3}  floor IoU {:.3}",
                    r.set,
                    r.thresholds,
                    s.pixel_accuracy(),
                    s.balanced_accuracy(),
                    s.floor_iou()
                )
            })
            .collect()
    }

    /// The report as Markdown: what was chosen, the rows as a table, and
    /// the frames left out.
    pub fn markdown(&self) -> String {
        let mut md = format!(
            "# Calibration of {}\n\nChosen on `{}` for {}: {}.\n\n| dataset | thresholds | pixel | balanced | floor IoU |\n|---|---|---|---|---|\n",
            self.method,
            self.dataset,
            self.metric.name(),
            self.summary
        );
        for r in &self.rows {
            let s = &r.score;
            let _ = writeln!(
                md,
                "| {} | {} | {:.3} | {:.3} | {:.3} |",
                r.set,
                r.thresholds,
                s.pixel_accuracy(),
                s.balanced_accuracy(),
                s.floor_iou()
            );
        }
        if !self.skipped.is_empty() {
            let _ = write!(
                md,
                "\n{} frame(s) of the calibration set could not be used:\n\n",
                self.skipped.len()
            );
            for s in &self.skipped {
                let _ = writeln!(md, "- {s}");
            }
        }
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(skipped: Vec<String>) -> Report {
        let score = Score {
            floor_hit: 3,
            floor_miss: 1,
            obstacle_hit: 5,
            obstacle_miss: 1,
        };
        Report {
            method: Method::parse("hsv-outlier").unwrap(),
            dataset: "scenes/patchwork".into(),
            metric: Metric::Balanced,
            summary: "iqr_factor = 1, max_outliers = 12".into(),
            rows: vec![
                Row {
                    set: "scenes/patchwork (calibration set)".into(),
                    thresholds: "given",
                    score: Score::default(),
                },
                Row {
                    set: "scenes/patchwork (calibration set)".into(),
                    thresholds: "calibrated",
                    score,
                },
            ],
            skipped,
        }
    }

    #[test]
    fn the_rows_print_and_tabulate_the_same_figures() {
        let r = report(Vec::new());
        let lines = r.lines();
        assert_eq!(lines.len(), 2);
        assert_eq!(
            lines[1],
            "  scenes/patchwork (calibration set)       calibrated                   pixel 0.800  balanced 0.792  floor IoU 0.600"
        );
        let md = r.markdown();
        assert!(md.starts_with("# Calibration of hsv-outlier\n\nChosen on `scenes/patchwork` for balanced accuracy: iqr_factor = 1, max_outliers = 12.\n\n"));
        assert!(
            md.ends_with(
                "| scenes/patchwork (calibration set) | calibrated | 0.800 | 0.792 | 0.600 |\n"
            ),
            "{md}"
        );
        assert!(!md.contains("could not be used"));
    }

    #[test]
    fn the_markdown_names_every_frame_left_out() {
        let r = report(vec!["s/1: unreadable".into(), "s/2: a folder".into()]);
        let md = r.markdown();
        assert!(md.ends_with(
            "\n2 frame(s) of the calibration set could not be used:\n\n- s/1: unreadable\n- s/2: a folder\n"
        ), "{md}");
    }

    #[test]
    fn the_parameter_file_is_toml_with_the_choice_in_its_header() {
        let dir = std::env::temp_dir().join(format!("groundseg-cal-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = check_outputs(&dir.join("p.json"), &[], false).unwrap_err();
        assert!(e.to_string().contains("give it a .toml name"), "{e}");
        let e =
            check_outputs(&dir.join("p.toml"), &[dir.join("p.md").as_path()], false).unwrap_err();
        assert!(e.to_string().contains("is also an input"), "{e}");
        assert_eq!(
            check_outputs(&dir.join("p.TOML"), &[], false).unwrap(),
            dir.join("p.md")
        );
        // A user's notes in p.md are not replaced by a report without --force;
        // an earlier report is.
        std::fs::write(dir.join("q.md"), "my notes\n").unwrap();
        let e = check_outputs(&dir.join("q.toml"), &[], false).unwrap_err();
        assert!(
            e.to_string()
                .contains("q.md: exists and is not an earlier calibration's report"),
            "{e}"
        );
        assert!(check_outputs(&dir.join("q.toml"), &[], true).is_ok());
        std::fs::write(dir.join("q.md"), "# Calibration of cnn\n").unwrap();
        assert!(check_outputs(&dir.join("q.toml"), &[], false).is_ok());
        std::fs::write(dir.join("q.toml"), "iqr_factor = 2\n").unwrap();
        let e = check_outputs(&dir.join("q.toml"), &[], false).unwrap_err();
        assert!(e.to_string().contains("parameter file"), "{e}");
        let best = Calibrated {
            params: Params::default(),
            score: Score::default(),
            summary: "iqr_factor = 2".into(),
            skipped: Vec::new(),
        };
        let data = Dataset {
            root: PathBuf::from("a\nb"),
            sequences: Vec::new(),
        };
        let text = parameter_file(&best, &data, Method::parse("hsv-outlier").unwrap()).unwrap();
        let (header, body) = text.split_once('\n').unwrap();
        assert_eq!(
            header,
            "# groundseg calibrate --dataset a b --method hsv-outlier: iqr_factor = 2"
        );
        let back: Params = toml::from_str(body).unwrap();
        assert_eq!(
            toml::to_string(&back).unwrap(),
            toml::to_string(&Params::default()).unwrap()
        );
        std::fs::remove_dir_all(dir).unwrap();
    }
}

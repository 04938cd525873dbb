//! `groundseg calibrate`: a method's thresholds searched on a labelled
//! dataset, written as a parameter file with its report beside it.

use crate::args::{method, EngineArgs};
use groundseg::dataset::Dataset;
use groundseg::eval::calibrate::{calibrate, Metric};
use groundseg::files::check_not_input;
use groundseg::{Engine, Error, Method, Params};
use std::path::PathBuf;

/// Searches a method's thresholds and writes them as a parameter file.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Labelled dataset to calibrate on.
    #[arg(long)]
    dataset: PathBuf,
    /// The method.
    #[arg(long, value_parser = method)]
    method: Method,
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
}

/// Runs `calibrate`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let (method, out) = (a.method, a.out.as_path());
    let metric = Metric::parse(&a.metric)?;
    // The parameter file and its report are checked before any work: a
    // .toml name (the report takes .md beside it), neither an input.
    if !out.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
        let why = format!(
            "{}: the parameter file is TOML; give it a .toml name (its report goes beside it as .md)",
            out.display()
        );
        return Err(Error::param("out", why).into());
    }
    let md = out.with_extension("md");
    let mut inputs = vec![a.dataset.as_path()];
    inputs.extend(a.test.as_deref());
    inputs.extend(a.engine.inputs());
    check_not_input("out", out, &inputs)?;
    check_not_input("out", &md, &inputs)?;
    groundseg::files::check_writable(out)?;
    groundseg::files::check_writable(&md)?;
    let data = Dataset::open(&a.dataset)?;
    let test_data = a.test.as_deref().map(Dataset::open).transpose()?;
    // The test set must be able to show something too.
    if let Some(td) = &test_data {
        groundseg::eval::calibrate::survey(td)?;
    }
    let base = a.engine.params()?;
    let engine = a.engine.open()?;
    eprintln!(
        "backend: {}; calibrating {method} on {}",
        engine.backend_name(),
        a.dataset.display()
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
            a.dataset.display().to_string().replace('\n', " "),
            best.summary
        ),
    )?;
    println!("{method}: {}", best.summary);
    println!("wrote {}", out.display());
    // The report: given and calibrated thresholds on the calibration set and,
    // with --test, on a set the calibration did not see; printed and
    // written beside the parameter file as Markdown.
    let mut report = format!("# Calibration of {method}\n\nChosen on `{}` for {}: {}.\n\n| dataset | thresholds | pixel | balanced | floor IoU |\n|---|---|---|---|---|\n", a.dataset.display(), metric.name(), best.summary);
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
    let score = |engine: Engine, params: &Params, d: &Dataset| {
        groundseg::eval::calibrate::engine_score(engine, params.clone(), d, method)
    };
    let (engine, s) = score(engine, &base, &data)?;
    let cal_name = format!("{} (calibration set)", a.dataset.display());
    row(&cal_name, "given", &s);
    row(&cal_name, "calibrated", &best.score);
    if let (Some(t), Some(td)) = (&a.test, &test_data) {
        let (e, s0) = score(engine, &base, td)?;
        let (_, s1) = score(e, &best.params, td)?;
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

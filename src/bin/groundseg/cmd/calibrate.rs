//! `groundseg calibrate`: a method's thresholds searched on a labelled
//! dataset, written as a parameter file with its report beside it.

use crate::args::{method, EngineArgs};
use groundseg::dataset::Dataset;
use groundseg::eval::calibrate::report::{check_outputs, parameter_file, Report};
use groundseg::eval::calibrate::{calibrate, survey, Metric};
use groundseg::Method;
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
    /// Replace OUT or its .md even when they are not an earlier calibration's.
    #[arg(long)]
    force: bool,
}

/// Runs `calibrate`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let (method, out) = (a.method, a.out.as_path());
    let metric = Metric::parse(&a.metric)?;
    let mut inputs = vec![a.dataset.as_path()];
    inputs.extend(a.test.as_deref());
    inputs.extend(a.engine.inputs());
    let md = check_outputs(out, &inputs, a.force)?;
    let data = Dataset::open(&a.dataset)?;
    let test_data = a.test.as_deref().map(Dataset::open).transpose()?;
    // The test set must be able to show something too.
    if let Some(td) = &test_data {
        survey(td)?;
    }
    let base = a.engine.params()?;
    let engine = a.engine.open()?;
    let backend = engine.backend_name();
    eprintln!(
        "backend: {backend}; calibrating {method} on {}",
        a.dataset.display()
    );
    let (engine, best) = calibrate(engine, &base, &data, method, metric)?;
    for s in &best.skipped {
        eprintln!("skipped {s}");
    }
    groundseg::files::write_text(out, &parameter_file(&best, &data, method)?)?;
    println!("{method}: {}", best.summary);
    println!("wrote {}", out.display());
    let (_, report) = Report::score(
        engine,
        &base,
        &best,
        &data,
        test_data.as_ref(),
        method,
        metric,
    )?;
    for line in report.lines() {
        println!("{line}");
    }
    groundseg::files::write_text(&md, &report.markdown())?;
    println!("report: {}", md.display());
    Ok(())
}

//! `groundseg eval` and `groundseg eval-demo`: methods on a labelled
//! dataset, as a report and a table.

use crate::args::{EngineArgs, ForceArg, Methods};
use groundseg::dataset::Dataset;
use groundseg::eval::Evaluation;
use groundseg::files::{OutputDir, OutputKind};
use groundseg::{Error, Session};
use std::path::{Path, PathBuf};

/// Evaluates methods on a labelled dataset.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Dataset folder (the dataset layout).
    #[arg(long)]
    dataset: PathBuf,
    /// Methods, comma-separated, or `all`.
    #[arg(long, default_value = "hsv-outlier,ulrich")]
    method: Methods,
    #[command(flatten)]
    engine: EngineArgs,
    /// Bottom frames in the reference (overrides the parameter file).
    #[arg(long)]
    bottom_history: Option<u32>,
    /// Report folder.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    force: ForceArg,
}

/// The evaluation demo: every method on the built-in scenes.
#[derive(clap::Args, Debug)]
pub struct DemoArgs {
    /// Folder with the fixture scenes.
    #[arg(long, default_value = "fixtures")]
    fixtures: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "out/eval-demo")]
    out: PathBuf,
    #[command(flatten)]
    force: ForceArg,
    #[command(flatten)]
    engine: EngineArgs,
}

/// Runs `eval-demo`: `eval` of every method on the fixture scenes.
pub fn run_demo(a: DemoArgs) -> anyhow::Result<()> {
    run(Args {
        dataset: a.fixtures.join("scenes"),
        method: Methods(groundseg::Method::all()),
        engine: a.engine,
        bottom_history: None,
        out: a.out,
        force: a.force,
    })
}

/// Runs `eval`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let data = Dataset::open(&a.dataset)?;
    let mut inputs = vec![a.dataset.as_path()];
    inputs.extend(a.engine.inputs());
    // The report is built beside --out and swapped in whole at the end.
    let report = OutputDir::stage("out", &a.out, OutputKind::Report, a.force.force, &inputs)?;
    let mut engine = a.engine.open()?;
    if let Some(k) = a.bottom_history {
        let mut params = engine.params().clone();
        params.bottom_history = k;
        engine = engine.with_params(params)?;
    }
    eprintln!("backend: {}", engine.backend_name());
    let mut session = Session::new(engine, &a.method.0);
    let bar = indicatif::ProgressBar::new(data.frame_count() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} frames  {elapsed} ({eta} left)",
        )
        .expect("template"),
    );
    let ev =
        groundseg::eval::evaluate(&mut session, &data, |done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    let columns = session.engine().params().navigation.columns;
    groundseg::eval::report::write_report(&ev, report.path(), columns)?;
    let out = report.commit()?;
    print_table(&ev);
    if ev.labelled_frames == 0 {
        println!(
            "no labels in {}: accuracy needs labels (timing and decisions only)",
            a.dataset.display()
        );
    }
    println!("report: {}", out.join("index.html").display());
    for s in ev.skipped.iter().filter(|s| s.failed) {
        eprintln!("skipped {}: {}", s.what, s.reason);
    }
    for w in &ev.warnings {
        eprintln!("warning: {w}");
    }
    verdict(&ev, &a.dataset)
}

/// The table of figures, a row a method; a figure over nothing is a dash.
fn print_table(ev: &Evaluation) {
    println!(
        "{:<15} {:>8} {:>8} {:>8} {:>7} {:>7} {:>7} {:>8}",
        "method", "pixel", "balanced", "floorIoU", "ideal", "wrong", "error", "ms/frame"
    );
    for m in &ev.methods {
        let j = m.to_json(true);
        let cell = |v: &serde_json::Value, width: usize, digits: usize| {
            v.as_f64().map_or(format!("{:>width$}", "–"), |f| {
                format!("{f:>width$.digits$}")
            })
        };
        println!(
            "{:<15} {} {} {} {} {} {} {:>8.1}",
            m.method.to_string(),
            cell(&j["pixel_accuracy"], 8, 3),
            cell(&j["balanced_accuracy"], 8, 3),
            cell(&j["floor_iou"], 8, 3),
            cell(&j["navigation"]["ideal"], 7, 2),
            cell(&j["navigation"]["wrong"], 7, 2),
            cell(&j["error_mean"], 7, 3),
            m.ms_per_frame()
        );
    }
}

/// An error when the evaluation scored nothing or skipped a frame that failed.
fn verdict(ev: &Evaluation, dataset: &Path) -> anyhow::Result<()> {
    let bad = |reason| Error::Dataset {
        path: dataset.to_path_buf(),
        reason,
    };
    if let Some(why) = ev.scored_nothing() {
        return Err(bad(why).into());
    }
    let failed = ev.skipped.iter().filter(|s| s.failed).count();
    if failed > 0 {
        let why = format!("{failed} frame(s) could not be used and were skipped");
        return Err(bad(why).into());
    }
    Ok(())
}

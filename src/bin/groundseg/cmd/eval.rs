//! `groundseg eval` and `groundseg eval-demo`: methods on a labelled
//! dataset, as a report and a table.

use crate::args::{EngineArgs, ForceArg, Methods};
use groundseg::dataset::Dataset;
use groundseg::files::{OutputDir, OutputKind};
use groundseg::Session;
use std::path::PathBuf;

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
    /// An experiment for sets without camera angles: take their frames as
    /// shot by a level camera, for the `below-horizon` floor region
    /// (hand-held photos seldom are; the report says it was assumed).
    #[arg(long)]
    assume_level: bool,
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
        assume_level: false,
        out: a.out,
        force: a.force,
    })
}

/// Runs `eval`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let mut data = Dataset::open(&a.dataset)?;
    let assumed = if a.assume_level {
        data.assume_level()
    } else {
        0
    };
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
    let mut ev =
        groundseg::eval::evaluate(&mut session, &data, |done, _| bar.set_position(done as u64))?;
    if assumed > 0 {
        ev.warnings.push(format!(
            "--assume-level: {assumed} frame(s) without camera angles were taken as shot by a level camera (an experiment)"
        ));
    }
    bar.finish_and_clear();
    let columns = session.engine().params().navigation.columns;
    groundseg::eval::report::write_report(&ev, report.path(), columns)?;
    let out = report.commit()?;
    for line in groundseg::eval::summary::table(&ev) {
        println!("{line}");
    }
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
    Ok(groundseg::eval::summary::verdict(&ev, &a.dataset)?)
}

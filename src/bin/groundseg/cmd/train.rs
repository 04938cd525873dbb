//! `groundseg train`: a learned floor classifier trained on labelled
//! datasets, written as a model file.

use crate::args::{BackendArg, EngineArgs};
use groundseg::dataset::Dataset;
use groundseg::learn::samples::Samples;
use groundseg::training::sampling::{per_frame_within, sample_datasets, Progress, MAX_SAMPLES};
use groundseg::training::trees::{
    check_model_out, export_csv, feature_method, train, Fit, Trainer,
};
use groundseg::Session;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The trainers.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum TrainerArg {
    /// Histogram gradient boosting.
    Boosted,
    /// The thesis's REP tree, Weka's defaults.
    RepTree,
}

/// Trains a learned floor classifier.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Labelled datasets to train on, comma-separated.
    #[arg(long, value_delimiter = ',', required = true)]
    dataset: Vec<PathBuf>,
    /// The trainer (`--model` is its old name).
    #[arg(long, alias = "model", value_enum, default_value = "boosted")]
    trainer: TrainerArg,
    /// Model file to write (.json).
    #[arg(long)]
    out: PathBuf,
    /// Labelled datasets to report held-out accuracy on, comma-separated.
    #[arg(long, value_delimiter = ',')]
    test: Vec<PathBuf>,
    /// Pixels sampled per labelled frame, half floor, half obstacle.
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u64).range(2..=1_000_000))]
    samples: u64,
    /// Seed of the sampling (and of the REP tree's folds).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// REP tree: seed of the folds alone (default: --seed), to see how
    /// the tree varies with the fold it prunes on, on the same samples.
    #[arg(long)]
    fold_seed: Option<u64>,
    /// Boosted: trees.
    #[arg(long, default_value_t = 60, value_parser = clap::value_parser!(u64).range(1..=1024))]
    trees: u64,
    /// Boosted: leaves per tree.
    #[arg(long, default_value_t = 15, value_parser = clap::value_parser!(u64).range(2..=256))]
    leaves: u64,
    /// Also write the sampled pixels as CSV (train.csv, test.csv) into
    /// this folder, for the peers (tools/peers.py).
    #[arg(long)]
    export: Option<PathBuf>,
    /// Backend that computes the features.
    #[arg(long, value_enum, default_value = "fast")]
    backend: BackendArg,
    /// GPU adapter (as for every command).
    #[arg(long)]
    adapter: Option<String>,
    /// Parameter file (TOML); the model records the parameters that
    /// shape its features.
    #[arg(long)]
    params: Option<PathBuf>,
}

impl Args {
    fn trainer(&self) -> Trainer {
        match self.trainer {
            TrainerArg::Boosted => Trainer::Boosted(groundseg::learn::boost::Settings {
                trees: self.trees as usize,
                leaves: self.leaves as usize,
                ..Default::default()
            }),
            TrainerArg::RepTree => Trainer::RepTree(groundseg::learn::rep_tree::Settings {
                seed: self.fold_seed.unwrap_or(self.seed),
                ..Default::default()
            }),
        }
    }

    fn engine(&self) -> EngineArgs {
        EngineArgs {
            backend: self.backend,
            adapter: self.adapter.clone(),
            params: self.params.clone(),
            model: None,
        }
    }
}

/// Samples `sets` with a progress bar and a summary line each, `what` (train, test) first.
fn sample(
    session: &mut Session,
    sets: &[Dataset],
    a: &Args,
    per_frame: usize,
    what: &str,
) -> anyhow::Result<Samples> {
    let mut bar = indicatif::ProgressBar::hidden();
    let sampled = sample_datasets(session, sets, per_frame, a.seed, |p| match p {
        Progress::Start(ds) => {
            bar = indicatif::ProgressBar::new(ds.frame_count() as u64);
            bar.set_message(format!("{what}: {}", ds.root.display()));
            let style = "{bar:40} {pos}/{len} frames {msg} {elapsed}";
            bar.set_style(indicatif::ProgressStyle::with_template(style).expect("template"));
        }
        Progress::Frames(done, _) => bar.set_position(done as u64),
        Progress::Done(count) => {
            bar.finish_and_clear();
            eprintln!("{what}: {count}");
        }
    })?;
    Ok(sampled.samples)
}

/// Runs `train`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let trainer = a.trainer();
    let out = a.out.as_path();
    let mut inputs: Vec<&Path> = a
        .dataset
        .iter()
        .chain(&a.test)
        .map(PathBuf::as_path)
        .collect();
    inputs.extend(a.params.as_deref());
    check_model_out(out, &inputs)?;
    check_each_once(a.dataset.iter().chain(&a.test))?;
    let (train_sets, test_sets) = (Dataset::open_all(&a.dataset)?, Dataset::open_all(&a.test)?);
    let frames: usize = train_sets
        .iter()
        .chain(&test_sets)
        .map(Dataset::frame_count)
        .sum();
    let (per_frame, cut) = per_frame_within(a.samples as usize, frames);
    if cut {
        eprintln!(
            "samples: {} a frame over {frames} frames would pass the cap of {MAX_SAMPLES}; taking {per_frame} a frame",
            a.samples
        );
    }
    let engine = a.engine().open()?;
    let params = engine.params().clone();
    eprintln!("backend: {}", engine.backend_name());
    let mut session = Session::new(engine, &[feature_method(&params)?]);
    let train_samples = sample(&mut session, &train_sets, &a, per_frame, "train")?;
    let test_samples = sample(&mut session, &test_sets, &a, per_frame, "test")?;
    if let Some(dir) = &a.export {
        export_csv(dir, &train_samples, &test_samples, &params)?;
        eprintln!("samples: {}", dir.display());
    }
    let provenance = groundseg::learn::model::Provenance {
        datasets: a.dataset.iter().map(|p| p.display().to_string()).collect(),
        seed: a.seed,
        ..Default::default()
    };
    let started = Instant::now();
    let bar = indicatif::ProgressBar::new(trainer.steps() as u64);
    let model = train(out, &train_samples, &params, &trainer, provenance, |t| {
        bar.set_position(t as u64)
    })?;
    bar.finish_and_clear();
    groundseg::files::write_text(out, &model.to_json())?;
    let seconds = started.elapsed().as_secs_f64();
    for line in Fit::of(&model, &train_samples, &test_samples).lines(out, seconds) {
        println!("{line}");
    }
    Ok(())
}

/// Refuses a dataset given twice (among --dataset and --test, by its
/// canonical path): its frames would count twice, or be tested on as
/// though unseen.
fn check_each_once<'a>(roots: impl Iterator<Item = &'a PathBuf>) -> anyhow::Result<()> {
    let mut seen: Vec<(PathBuf, &PathBuf)> = Vec::new();
    for r in roots {
        let canonical = r.canonicalize().unwrap_or_else(|_| r.clone());
        if let Some((_, first)) = seen.iter().find(|(c, _)| *c == canonical) {
            anyhow::bail!(
                "dataset {} is given twice (also as {}): name each dataset once",
                r.display(),
                first.display()
            );
        }
        seen.push((canonical, r));
    }
    Ok(())
}

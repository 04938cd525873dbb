//! `groundseg train`: a learned floor classifier trained on labelled
//! datasets, written as a model file.

use crate::args::{BackendArg, EngineArgs};
use groundseg::dataset::Dataset;
use groundseg::eval::train::{feature_method, sample_accuracy, sample_dataset, write_csv, Trainer};
use groundseg::files::{check_not_input, make_dir};
use groundseg::learn::samples::Samples;
use groundseg::{Error, Session};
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

fn open_all(paths: &[PathBuf]) -> anyhow::Result<Vec<(PathBuf, Dataset)>> {
    Ok(paths
        .iter()
        .map(|p| Dataset::open(p).map(|ds| (p.clone(), ds)))
        .collect::<Result<_, _>>()?)
}

/// Runs `train`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let trainer = a.trainer();
    let out = a.out.as_path();
    if out.extension().is_none_or(|e| e != "json") {
        let why = format!("{}: the model file must end in .json", out.display());
        return Err(Error::param("out", why).into());
    }
    let train_sets = open_all(&a.dataset)?;
    let test_sets = open_all(&a.test)?;
    let mut inputs: Vec<&Path> = a.dataset.iter().chain(&a.test).map(PathBuf::as_path).collect();
    inputs.extend(a.params.as_deref());
    check_not_input("out", out, &inputs)?;
    groundseg::files::check_writable(out)?;
    let engine = a.engine().open()?;
    let params = engine.params().clone();
    eprintln!("backend: {}", engine.backend_name());
    let mut session = Session::new(engine, &[feature_method(&params)?]);
    let mut sample = |sets: &[(PathBuf, Dataset)], what: &str| -> anyhow::Result<Samples> {
        let mut all = Samples::default();
        for (path, ds) in sets {
            let bar = indicatif::ProgressBar::new(ds.frame_count() as u64);
            bar.set_message(format!("{what}: {}", path.display()));
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} frames {msg} {elapsed}",
                )
                .expect("template"),
            );
            let name = path
                .file_name()
                .map_or("dataset".into(), |n| n.to_string_lossy().into_owned());
            let s = sample_dataset(&mut session, ds, &name, a.samples as usize, a.seed, |d, _| {
                bar.set_position(d as u64)
            })?;
            bar.finish_and_clear();
            eprintln!(
                "{what}: {} — {} frames, {} floor and {} obstacle pixels",
                path.display(),
                s.frames.len(),
                s.classes()[0],
                s.classes()[1]
            );
            all.extend(s);
        }
        Ok(all)
    };
    let train_samples = sample(&train_sets, "train")?;
    let test_samples = sample(&test_sets, "test")?;
    if let Some(dir) = &a.export {
        make_dir(dir)?;
        write_csv(&train_samples, &params, &dir.join("train.csv"))?;
        if !test_samples.is_empty() {
            write_csv(&test_samples, &params, &dir.join("test.csv"))?;
        }
        eprintln!("samples: {}", dir.display());
    }
    let provenance = groundseg::learn::model::Provenance {
        datasets: a.dataset.iter().map(|p| p.display().to_string()).collect(),
        seed: a.seed,
        ..Default::default()
    };
    let started = Instant::now();
    let bar = indicatif::ProgressBar::new(match &trainer {
        Trainer::Boosted(s) => s.trees as u64,
        Trainer::RepTree(_) => 1,
    });
    let model =
        groundseg::eval::train::train(out, &train_samples, &params, &trainer, provenance, |t| {
            bar.set_position(t as u64)
        })?;
    bar.finish_and_clear();
    groundseg::files::write_text(out, &model.to_json())?;
    let (acc, bal) = sample_accuracy(&model, &train_samples);
    println!(
        "{}: {} trees, {} nodes, trained in {:.1} s on {} samples of {} frames",
        out.display(),
        model.trees(),
        model.nodes(),
        started.elapsed().as_secs_f64(),
        train_samples.len(),
        train_samples.frames.len()
    );
    println!("training samples: accuracy {acc:.3}, balanced {bal:.3} (seen in training)");
    if !test_samples.is_empty() {
        let (acc, bal) = sample_accuracy(&model, &test_samples);
        println!("held-out samples: accuracy {acc:.3}, balanced {bal:.3}");
    }
    Ok(())
}

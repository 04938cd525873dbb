//! `groundseg cnn-data`: the `cnn` method's training data from labelled datasets.

use crate::args::{load_params, ForceArg};
use groundseg::dataset::Dataset;
use groundseg::engine::BackendChoice;
use groundseg::files::{check_not_input, OutputDir, OutputKind};
use groundseg::{Engine, Error, Method, Session};
use std::path::{Path, PathBuf};

/// Writes the `cnn` method's training data.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Labelled datasets, comma-separated.
    #[arg(long, value_delimiter = ',', required = true)]
    dataset: Vec<PathBuf>,
    /// Folder to write into (one subfolder a dataset).
    #[arg(long)]
    out: PathBuf,
    /// Parameter file (TOML).
    #[arg(long)]
    params: Option<PathBuf>,
    /// Replace an OUT/<dataset> folder even when it holds files that
    /// are not an earlier output of this command.
    #[command(flatten)]
    force: ForceArg,
}

/// Runs `cnn-data`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let sets: Vec<Dataset> = a.dataset.iter().map(|p| Dataset::open(p)).collect::<Result<_, _>>()?;
    let mut inputs: Vec<&Path> = a.dataset.iter().map(PathBuf::as_path).collect();
    inputs.extend(a.params.as_deref());
    check_not_input("out", &a.out, &inputs)?;
    let engine = Engine::open(&BackendChoice::Fast, load_params(a.params.as_deref())?)?;
    let mut session = Session::new(engine, &[Method::parse("cnn")?]);
    let names: Vec<String> = a
        .dataset
        .iter()
        .map(|p| p.file_name().map_or("dataset".into(), |n| n.to_string_lossy().into_owned()))
        .collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            let why = format!("two datasets are named `{n}`: each is written to OUT/<its folder name>");
            return Err(Error::param("dataset", why).into());
        }
    }
    for (ds, name) in sets.iter().zip(&names) {
        let dir = a.out.join(name);
        let staged = OutputDir::stage("out", &dir, OutputKind::CnnData, a.force.force, &inputs)?;
        let bar = indicatif::ProgressBar::new(ds.frame_count() as u64);
        let (written, left_out) =
            groundseg::eval::cnn_data::export(&mut session, ds, name, staged.path(), |d, _| {
                bar.set_position(d as u64)
            })?;
        bar.finish_and_clear();
        let dir = staged.commit()?;
        let left = if left_out > 0 {
            format!(", {left_out} left out (no bottom frame yet)")
        } else {
            String::new()
        };
        println!("{}: {written} labelled frames{left}", dir.display());
    }
    Ok(())
}

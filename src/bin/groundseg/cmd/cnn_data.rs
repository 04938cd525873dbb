//! `groundseg cnn-data`: the `cnn` method's training data from labelled datasets.

use crate::args::{load_params, ForceArg};
use groundseg::dataset::Dataset;
use groundseg::engine::BackendChoice;
use groundseg::files::{check_not_input, OutputDir, OutputKind};
use groundseg::training::cnn_data::{check_distinct_names, export, summary};
use groundseg::{Engine, Method, Session};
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
    /// Pass each front frame through the drone's video stream first
    /// (H.264 at 2 Mbit/s and back), so the grids hold the codec's
    /// artefacts as the station sees them.
    #[arg(long)]
    stream: bool,
    /// Replace an OUT/<dataset> folder even when it holds files that
    /// are not an earlier output of this command.
    #[command(flatten)]
    force: ForceArg,
}

/// Runs `cnn-data`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let sets = Dataset::open_all(&a.dataset)?;
    let mut inputs: Vec<&Path> = a.dataset.iter().map(PathBuf::as_path).collect();
    inputs.extend(a.params.as_deref());
    check_not_input("out", &a.out, &inputs)?;
    let engine = Engine::open(&BackendChoice::Fast, load_params(a.params.as_deref())?)?;
    let mut session = Session::new(engine, &[Method::parse("cnn")?]);
    check_distinct_names(&sets)?;
    for ds in &sets {
        let dir = a.out.join(ds.name());
        let staged = OutputDir::stage("out", &dir, OutputKind::CnnData, a.force.force, &inputs)?;
        let bar = indicatif::ProgressBar::new(ds.frame_count() as u64);
        let (written, left_out) = export(
            &mut session,
            ds,
            &ds.name(),
            staged.path(),
            a.stream,
            |d, _| bar.set_position(d as u64),
        )?;
        bar.finish_and_clear();
        if written == 0 {
            // Nothing to train on: an error, and no empty folder left
            // behind (the staged one goes when dropped).
            anyhow::bail!(
                "dataset {}: no labelled frame to export ({left_out} left out); cnn-data needs floor labels (label/)",
                ds.root.display()
            );
        }
        println!("{}", summary(&staged.commit()?, written, left_out));
    }
    Ok(())
}

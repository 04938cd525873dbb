//! `groundseg probe`: what an AR.Drone 2 recording holds.

use groundseg::files::{check_not_input, make_dir};
use groundseg::frame::save_rgb;
use groundseg::Error;
use std::path::PathBuf;

/// The most bytes a probe reads.
const MAX_RECORDING: u64 = 1 << 30;

/// Describes an AR.Drone 2 recording.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The recording (raw bytes as the socket gave them).
    file: PathBuf,
    /// Folder to write the decoded pictures into, as PNG (<frame_number>.png).
    #[arg(long)]
    frames: Option<PathBuf>,
}

/// Runs `probe`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let file = a.file.as_path();
    let bad = |reason: String| Error::Recording {
        path: file.to_path_buf(),
        reason,
    };
    let size = groundseg::files::regular_file(file)?;
    if size > MAX_RECORDING {
        return Err(bad(format!("{size} bytes, over the 1 GiB a probe reads")).into());
    }
    if let Some(dir) = &a.frames {
        check_not_input("frames", dir, &[file])?;
    }
    let bytes = std::fs::read(file).map_err(|source| Error::Io {
        path: file.to_path_buf(),
        source,
    })?;
    let p = groundseg::drone::probe::probe(&bytes);
    print!("{}", p.text);
    if let Some(dir) = &a.frames {
        make_dir(dir)?;
        for pic in &p.pictures {
            let path = dir.join(format!("{:010}.png", pic.frame_number));
            save_rgb(&path, &pic.to_frame().to_rgb())?;
        }
        println!("wrote {} pictures to {}", p.pictures.len(), dir.display());
    }
    if p.problems > 0 {
        return Err(bad(format!(
            "{} problem(s) in the recording (listed above)",
            p.problems
        ))
        .into());
    }
    if p.kind == groundseg::drone::probe::RecordingKind::Unknown {
        return Err(bad("neither PaVE video nor navdata".into()).into());
    }
    Ok(())
}

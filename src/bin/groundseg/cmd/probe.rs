//! `groundseg probe`: what an AR.Drone 2 recording holds.

use groundseg::files::{check_not_input, make_dir};
use groundseg::frame::save_rgb;
use groundseg::Error;
use std::path::PathBuf;

/// The most bytes of a navdata capture a probe reads (it scans one whole;
/// a video stream is read in chunks, whatever its length).
const MAX_NAVDATA: u64 = 1 << 30;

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
    if size > MAX_NAVDATA
        && groundseg::files::begins_with(file, &groundseg::drone::navdata::MAGIC.to_le_bytes())
    {
        return Err(bad(format!(
            "{size} bytes of navdata, over the 1 GiB a probe scans"
        ))
        .into());
    }
    if let Some(dir) = &a.frames {
        check_not_input("frames", dir, &[file])?;
    }
    let reader = std::fs::File::open(file).map_err(|source| Error::Io {
        path: file.to_path_buf(),
        source,
    })?;
    if let Some(dir) = &a.frames {
        make_dir(dir)?;
    }
    // Read in chunks, each picture written as it is decoded and dropped:
    // memory does not grow with the recording.
    let mut failed: Option<groundseg::Error> = None;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let p =
        groundseg::drone::probe::probe_stream(std::io::BufReader::new(reader), &mut out, |pic| {
            if let (Some(dir), None) = (&a.frames, &failed) {
                let path = dir.join(format!("{:010}.png", pic.frame_number));
                if let Err(e) = save_rgb(&path, &pic.to_frame().to_rgb()) {
                    failed = Some(e);
                }
            }
            Ok(())
        })
        .map_err(|source| Error::Io {
            path: file.to_path_buf(),
            source,
        })?;
    drop(out);
    if let Some(e) = failed {
        return Err(e.into());
    }
    if let Some(dir) = &a.frames {
        println!("wrote {} pictures to {}", p.pictures, dir.display());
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

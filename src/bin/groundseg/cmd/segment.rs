//! `groundseg segment`: one front image against one or more bottom images.

use crate::args::{method, EngineArgs};
use groundseg::files::{check_not_input, check_png_name, OutputDir, OutputKind};
use groundseg::frame::{overlay, save_mask, save_rgb};
use groundseg::{Error, Frame, Method, Output, Session};
use std::path::{Path, PathBuf};

/// Segments one front image against one or more bottom images.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Front camera image.
    #[arg(long)]
    front: PathBuf,
    /// Bottom camera image(s), oldest first; the last `bottom_history` are used.
    #[arg(long, required = true)]
    bottom: Vec<PathBuf>,
    /// Method: hsv-outlier, rgb-outlier, edges-outlier, laws-outlier,
    /// hsv-distance, rgb-distance, edges-distance, laws-distance, ulrich,
    /// ulrich-window (the Ulrich methods take their reference from the
    /// front image's own trapezoid; --bottom is then ignored), learned
    /// (a trained classifier: the built-in model, or --model FILE), cnn.
    #[arg(long, default_value = "hsv-outlier", value_parser = method)]
    method: Method,
    #[command(flatten)]
    engine: EngineArgs,
    /// Mask PNG to write (255 floor, 0 obstacle).
    #[arg(long)]
    out: PathBuf,
    /// Overlay PNG to write (floor green, obstacles red).
    #[arg(long)]
    overlay: Option<PathBuf>,
    /// Folder to write every feature plane into, as 16-bit PNGs (values clamped to 65535).
    #[arg(long)]
    features: Option<PathBuf>,
}

/// Checks every output before any work (a PNG name, not an input, not
/// each other) and stages the features folder.
fn check_outputs(a: &Args) -> anyhow::Result<Option<OutputDir>> {
    let mut inputs: Vec<&Path> = vec![&a.front];
    inputs.extend(a.bottom.iter().map(PathBuf::as_path));
    inputs.extend(a.engine.inputs());
    check_png_name(&a.out)?;
    check_not_input("out", &a.out, &inputs)?;
    if let Some(o) = &a.overlay {
        check_png_name(o)?;
        check_not_input("overlay", o, &inputs)?;
        if groundseg::files::resolve(o) == groundseg::files::resolve(&a.out) {
            return Err(Error::param("overlay", "is the same file as --out").into());
        }
    }
    let features = match &a.features {
        Some(dir) => {
            for (field, file) in [("out", Some(&a.out)), ("overlay", a.overlay.as_ref())] {
                if let Some(f) = file {
                    check_not_input(field, f, &[dir])?;
                }
            }
            // Staged and swapped whole: no plane of an earlier method stays.
            Some(OutputDir::stage(
                "features",
                dir,
                OutputKind::Features,
                false,
                &inputs,
            )?)
        }
        None => None,
    };
    for file in [Some(&a.out), a.overlay.as_ref()].into_iter().flatten() {
        groundseg::files::check_writable(file)?;
    }
    Ok(features)
}

/// Runs `segment`.
pub fn run(a: Args) -> anyhow::Result<()> {
    let features_dir = check_outputs(&a)?;
    let front = Frame::load(&a.front)?;
    let engine = a.engine.open()?;
    let mut session = Session::new(engine, &[a.method]);
    session.observe_bottom_files(&a.bottom)?;
    eprintln!("backend: {}", session.engine().backend_name());
    let output = if a.features.is_some() {
        Output::ALL
    } else {
        Output::MASK
    };
    let seg = session.segment_one(&front, output)?;
    save_mask(&a.out, seg.width, seg.height, &seg.mask)?;
    if let Some(o) = &a.overlay {
        save_rgb(o, &overlay(&front, &seg.mask))?;
    }
    if let Some(staged) = features_dir {
        groundseg::frame::save_feature_planes(staged.path(), seg.width, seg.height, &seg.features)?;
        staged.commit()?;
    }
    let floor = seg.mask.iter().filter(|&&m| m == 255).count();
    println!(
        "{}: {} of {} pixels floor ({:.1} %), mask {}",
        a.method,
        floor,
        seg.mask.len(),
        100.0 * floor as f64 / seg.mask.len() as f64,
        a.out.display()
    );
    Ok(())
}

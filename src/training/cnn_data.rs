//! The convolutional classifier's training data (`groundseg cnn-data`):
//! per labelled frame, the input grid the engine computes (`cnn_input`,
//! with the bottom values of the frames held so far) and the label, for
//! tools/train_cnn.py. So the network trains on exactly what it will see.
//!
//! ```text
//!     DIR/index.json          format groundseg-cnn-data, version 1, cell 4 (the
//!                             side at 640 wide), the frames (each with its cell side)
//!     DIR/frames/fNNNNN.in    u8, 6 planes of grid_height x grid_width
//!     DIR/frames/fNNNNN.label u8, height x width: 255 floor, 0 obstacle, else ignored
//! ```

use crate::dataset::Dataset;
use crate::error::{Error, Result};
use crate::learn::cnn::{cell_side, grid};
use crate::methods::cnn::bottom_values;
use crate::session::walk::{walk, OnBadFrame, Step};
use crate::session::Session;
use crate::twin::cnn_input;
use serde::Serialize;
use std::path::Path;

#[derive(Serialize)]
struct Entry {
    name: String,
    width: u32,
    height: u32,
    grid_width: u32,
    grid_height: u32,
    cell: u32,
    input: String,
    label: String,
}

#[derive(Serialize)]
struct Index {
    format: &'static str,
    version: u32,
    cell: u32,
    channels: u32,
    frames: Vec<Entry>,
}

/// The input grid of a front frame with the bottom values `bottom`.
pub fn input_grid(front: &crate::frame::Frame, bottom: [u32; 3]) -> Vec<u32> {
    let cell = cell_side(front.width);
    let (gw, gh) = (grid(front.width, cell), grid(front.height, cell));
    let p = cnn_input::Params {
        n: gw * gh,
        width: front.width,
        height: front.height,
        grid_width: gw,
        ref_base: 0,
        cell,
        ..Default::default()
    };
    let mut out = vec![0u32; (6 * gw * gh) as usize];
    cnn_input::run(&p, &front.pixels, &bottom, &mut out);
    out
}

/// Refuses two datasets of one name: each is written to OUT/<its name>.
pub fn check_distinct_names(sets: &[Dataset]) -> Result<()> {
    let names: Vec<String> = sets.iter().map(Dataset::name).collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            let why =
                format!("two datasets are named `{n}`: each is written to OUT/<its folder name>");
            return Err(Error::param("dataset", why));
        }
    }
    Ok(())
}

/// The line `groundseg cnn-data` prints of a dataset written to `dir`.
pub fn summary(dir: &Path, written: usize, left_out: usize) -> String {
    let left = if left_out > 0 {
        format!(", {left_out} left out (no bottom frame yet)")
    } else {
        String::new()
    };
    format!("{}: {written} labelled frames{left}", dir.display())
}

/// Writes every labelled frame of `dataset` that has a bottom reference
/// into `dir` (a staged output folder); `session` holds the `cnn` method;
/// `name` prefixes the frames' names; a frame that cannot be loaded ends
/// the export with its error. Returns (frames written, labelled frames
/// left out for want of a bottom frame).
///
/// With `stream`, each front frame first goes through the drone's stream
/// (`drone::video::round_trip`: H.264 at 2 Mbit/s and back), so the grid
/// holds the codec's artefacts as the station sees them; the bottom
/// frames, which feed only quartiles of window means, stay as they are.
pub fn export(
    session: &mut Session,
    dataset: &Dataset,
    name: &str,
    dir: &Path,
    stream: bool,
    progress: impl FnMut(usize, usize),
) -> Result<(usize, usize)> {
    crate::files::make_dir(&dir.join("frames"))?;
    let params = session.engine().params().clone();
    let mut index = Index {
        format: "groundseg-cnn-data",
        version: 1,
        cell: 4,
        channels: 6,
        frames: Vec::new(),
    };
    let mut left_out = 0;
    walk(
        session,
        dataset,
        OnBadFrame::Abort,
        progress,
        |session, step| {
            let Step {
                sequence: seq,
                frame: f,
                ..
            } = step;
            let Some(label) = &f.label else {
                return Ok(());
            };
            let Ok(bottom) = bottom_values(session.reference(), &params, "cnn") else {
                left_out += 1;
                return Ok(());
            };
            let stem = format!("frames/f{:05}", index.frames.len());
            let front = if stream {
                crate::drone::video::round_trip(&f.front).map_err(|e| Error::Dataset {
                    path: seq.dir.clone(),
                    reason: format!("frame `{}` through the H.264 stream: {e}", f.name),
                })?
            } else {
                f.front.clone()
            };
            let grid_words = input_grid(&front, bottom);
            let bytes: Vec<u8> = grid_words.iter().map(|&v| v as u8).collect();
            crate::files::write_atomic(&dir.join(format!("{stem}.in")), &bytes)?;
            crate::files::write_atomic(&dir.join(format!("{stem}.label")), label)?;
            index.frames.push(Entry {
                name: format!("{name}/{}/{}", seq.name, f.name),
                width: f.front.width,
                height: f.front.height,
                grid_width: grid(f.front.width, cell_side(f.front.width)),
                grid_height: grid(f.front.height, cell_side(f.front.width)),
                cell: cell_side(f.front.width),
                input: format!("{stem}.in"),
                label: format!("{stem}.label"),
            });
            Ok(())
        },
    )?;
    let text = serde_json::to_string_pretty(&index).expect("an index serialises") + "\n";
    crate::files::write_text(&dir.join("index.json"), &text)?;
    Ok((index.frames.len(), left_out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::Engine;
    use crate::methods::Method;
    use crate::params::Params;

    fn png(path: &Path, w: u32, h: u32) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        image::RgbImage::from_fn(w, h, |x, y| image::Rgb([x as u8, y as u8, 7]))
            .save(path)
            .unwrap();
    }

    #[test]
    fn datasets_of_one_name_are_refused_and_the_summary_names_what_was_left_out() {
        let base = std::env::temp_dir().join(format!("groundseg-cnn-data-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        for d in ["x/same", "y/same", "y/other"] {
            png(&base.join(d).join("front/a.png"), 16, 16);
        }
        let open = |d: &str| Dataset::open(&base.join(d)).unwrap();
        check_distinct_names(&[open("x/same"), open("y/other")]).unwrap();
        let e = check_distinct_names(&[open("x/same"), open("y/same")]).unwrap_err();
        assert!(
            e.to_string().contains("two datasets are named `same`"),
            "{e}"
        );
        assert_eq!(summary(Path::new("o/s"), 3, 0), "o/s: 3 labelled frames");
        assert_eq!(
            summary(Path::new("o/s"), 3, 2),
            "o/s: 3 labelled frames, 2 left out (no bottom frame yet)"
        );
        std::fs::remove_dir_all(base).unwrap();
    }

    #[test]
    fn labelled_frames_with_a_bottom_frame_are_written_the_others_counted() {
        let base =
            std::env::temp_dir().join(format!("groundseg-cnn-export-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let root = base.join("set");
        for f in ["a", "b", "c"] {
            png(&root.join(format!("front/{f}.png")), 32, 24);
        }
        png(&root.join("bottom/b.png"), 32, 24);
        std::fs::create_dir_all(root.join("label")).unwrap();
        for f in ["a", "b"] {
            image::GrayImage::from_pixel(32, 24, image::Luma([255]))
                .save(root.join(format!("label/{f}.png")))
                .unwrap();
        }
        let data = Dataset::open(&root).unwrap();
        let engine = Engine::reference(Params::default()).unwrap();
        let mut session = Session::new(engine, &[Method::parse("cnn").unwrap()]);
        let out = base.join("out");
        let mut calls = 0;
        let (written, left_out) =
            export(&mut session, &data, "set", &out, false, |_, _| calls += 1).unwrap();
        // a: labelled, no bottom yet; b: written; c: no label.
        assert_eq!((written, left_out, calls), (1, 1, 3));
        let index = std::fs::read_to_string(out.join("index.json")).unwrap();
        assert!(index.contains("set/set/b"), "{index}");
        assert_eq!(
            std::fs::read(out.join("frames/f00000.label")).unwrap(),
            vec![255; 32 * 24]
        );
        // Through the stream: the same frames and labels, the codec's
        // marks on the grid.
        let streamed = base.join("streamed");
        let (w2, l2) = export(&mut session, &data, "set", &streamed, true, |_, _| {}).unwrap();
        assert_eq!((w2, l2), (1, 1));
        let grid = |d: &Path| std::fs::read(d.join("frames/f00000.in")).unwrap();
        assert_eq!(grid(&out).len(), grid(&streamed).len());
        assert_ne!(grid(&out), grid(&streamed));
        assert_eq!(
            std::fs::read(streamed.join("frames/f00000.label")).unwrap(),
            vec![255; 32 * 24]
        );
        std::fs::remove_dir_all(base).unwrap();
    }
}

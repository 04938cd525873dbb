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

use crate::cpu::cnn_input;
use crate::dataset::Dataset;
use crate::error::Result;
use crate::learn::cnn::{cell_side, grid};
use crate::methods::cnn::bottom_values;
use crate::session::Session;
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

/// Writes every labelled frame of `dataset` that has a bottom reference
/// into `dir` (a staged output folder); `session` holds the `cnn` method. Returns
/// (frames written, labelled frames left out for want of a bottom frame).
pub fn export(
    session: &mut Session,
    dataset: &Dataset,
    name: &str,
    dir: &Path,
    mut progress: impl FnMut(usize, usize),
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
    let (total, mut done, mut left_out) = (dataset.frame_count(), 0, 0);
    for seq in &dataset.sequences {
        session.start_sequence();
        for i in 0..seq.frames.len() {
            done += 1;
            let f = seq.load(i)?;
            if let Some(b) = &f.bottom {
                session.observe_bottom(b)?;
            }
            let Some(label) = &f.label else {
                progress(done, total);
                continue;
            };
            let Ok(bottom) = bottom_values(session.reference(), &params, "cnn") else {
                left_out += 1;
                progress(done, total);
                continue;
            };
            let stem = format!("frames/f{:05}", index.frames.len());
            let grid_words = input_grid(&f.front, bottom);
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
            progress(done, total);
        }
    }
    let text = serde_json::to_string_pretty(&index).expect("an index serialises") + "\n";
    crate::files::write_text(&dir.join("index.json"), &text)?;
    Ok((index.frames.len(), left_out))
}

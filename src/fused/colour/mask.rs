//! The colour pass's front run: the mask and, when asked, the counts of
//! failed tests, with no feature plane written.

use super::spec::Prepared;
use super::strip::{lanes_dispatch, Sink};
use super::workspace::{prepare, Workspace};
use rayon::prelude::*;

/// Runs the pass over a frame: the mask (255 floor, 0 obstacle, a byte a
/// pixel) and, when given, the per-pixel counts of failed tests. Rows are
/// cut into strips, one per thread, each recomputing its 2r border rows.
#[allow(clippy::too_many_arguments)]
pub fn run(
    prepared: &Prepared,
    rgb: &[u32],
    width: usize,
    height: usize,
    max_outliers: u32,
    ws: &mut Workspace,
    mask: &mut [u8],
    counts: Option<&mut [u32]>,
) {
    let (planes, strips, scratches) = prepare(prepared, rgb, width, height, ws);
    let masks = strips.parts(width, Some(mask)).flatten();
    let jobs = scratches.zip(masks).zip(strips.parts(width, counts));
    strips
        .jobs(jobs)
        .for_each(|(rows, ((scratch, mask), counts))| {
            let mut sink = Sink::Mask {
                mask,
                counts,
                max_outliers,
            };
            let (y0, y1) = (rows.start, rows.end);
            lanes_dispatch(prepared, planes, width, height, y0, y1, scratch, &mut sink);
        });
}

//! The colour pass's features run: every feature buffer in the plan's
//! layouts (and, on a front plan, the counts and mask bytes).

use super::outliers::{centred, distance, entropy_sum};
use super::sliding::Windows;
use super::spec::{ChannelTest, Prepared};
use super::strip::{lanes_dispatch, Sink};
use super::workspace::{prepare, Workspace};
use crate::twin::window_stats;
use rayon::prelude::*;
use std::sync::atomic::AtomicU32;
use std::sync::atomic::Ordering::Relaxed;

/// The feature buffers a features run writes, in the plan's layouts
/// (docs/SPEC.md, stages 2 and 5): per channel the packed window
/// histograms and the three statistics planes, and with a distance test
/// each channel's distance plane. Strips write disjoint rows of them from
/// several threads, so they are atomics, stored with relaxed ordering
/// (plain stores on common CPUs); `into_words` gives the plain words
/// back.
pub struct FeatureOut<'a> {
    /// Per channel, `bins·H·⌈W/2⌉` words.
    pub hists: Vec<&'a [AtomicU32]>,
    /// Per channel, `3·W·H` words; none where the plan has no statistics
    /// (`ulrich-window`).
    pub stats: Vec<&'a [AtomicU32]>,
    /// Per channel (distance test only), `W·H` words.
    pub distances: Vec<&'a [AtomicU32]>,
}

/// Zeroed buffers for a features run.
pub fn zeroed(words: usize) -> Vec<AtomicU32> {
    (0..words).map(|_| AtomicU32::new(0)).collect()
}

/// The words of a buffer a features run wrote.
pub fn into_words(buffer: Vec<AtomicU32>) -> Vec<u32> {
    buffer.into_iter().map(AtomicU32::into_inner).collect()
}

/// Runs the pass over a whole frame, writing every feature buffer (and,
/// on a front plan, the counts and mask bytes); strips as in `run`.
#[allow(clippy::too_many_arguments)]
pub fn features(
    prepared: &Prepared,
    rgb: &[u32],
    width: usize,
    height: usize,
    ws: &mut Workspace,
    out: FeatureOut<'_>,
    tested: Option<(&mut [u8], &mut [u32], u32)>,
) {
    let (planes, strips, scratches) = prepare(prepared, rgb, width, height, ws);
    let out = &out;
    let (masks, counts, max) = match tested {
        Some((mask, counts, max)) => (Some(mask), Some(counts), max),
        None => (None, None, 0),
    };
    let jobs = scratches
        .zip(strips.parts(width, masks))
        .zip(strips.parts(width, counts));
    strips
        .jobs(jobs)
        .for_each(|(rows, ((scratch, mask), counts))| {
            let tested = mask.zip(counts).map(|(mask, counts)| (mask, counts, max));
            let mut sink = Sink::Features { out, tested };
            let (y0, y1) = (rows.start, rows.end);
            lanes_dispatch(prepared, planes, width, height, y0, y1, scratch, &mut sink);
        });
}

/// Row y's features of channel `c` into `out` (and, on a front plan, the
/// failed tests added to `count`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn feature_row<const L: usize>(
    p: &Prepared,
    c: usize,
    row: &Windows<L>,
    y: usize,
    height: usize,
    out: &FeatureOut,
    count: &mut [u32],
) {
    let (width, bins) = (row.counts.len(), p.spec.bins as usize);
    let (n, pairs) = (width * height, width.div_ceil(2));
    let (hist, stats) = (out.hists[c], out.stats.get(c));
    let put = |buf: &[AtomicU32], i: usize, v: u32| buf[i].store(v, Relaxed);
    row.slide(|x, win, s1, s2| {
        for (b, &k) in win.iter().enumerate().take(bins) {
            let word = &hist[(b * height + y) * pairs + x / 2];
            if x % 2 == 0 {
                word.store(k as u32, Relaxed);
            } else {
                word.store(word.load(Relaxed) | ((k as u32) << 16), Relaxed);
            }
        }
        let q = y * width + x;
        if let Some(stats) = stats {
            let counts = win.iter().take(bins).map(|&k| k as u32);
            let [mean16, std16, ent] = stats_out_of_line(p.area, s1, s2, counts, &p.nlogn[..]);
            put(stats, q, mean16);
            put(stats, n + q, std16);
            put(stats, 2 * n + q, ent);
        }
        match p.tests[c] {
            ChannelTest::None => {}
            ChannelTest::Outlier { lo, hi, stats } => {
                let mut bad = 0u32;
                for b in 0..bins {
                    bad += u32::from(win[b] < lo[b] || win[b] > hi[b]);
                }
                bad += u32::from(stats.mean.fails(s1));
                bad += u32::from(stats.std.fails(centred(p, s1, s2)));
                bad += u32::from(stats.entropy.fails(entropy_sum(&p.nlogn, win, bins)));
                count[x] += bad;
            }
            ChannelTest::Distance { scaled, fence } => {
                let d = distance(win, &scaled);
                put(out.distances[c], q, d);
                count[x] += u32::from(fence.fails(d));
            }
        }
    });
}

/// `window_stats::stats`, kept out of line in both builds (as it was before
/// the colour pass was split into files): inlined into the AVX2 strip
/// pass, it cost that build's mask runs 0.6 % more instructions a frame
/// (cachegrind, 640x360 hsv-outlier; register spills in the window slide),
/// and the strips' dispatch holds the mask, features and distributions
/// paths in one function.
#[inline(never)]
fn stats_out_of_line(
    area: u32,
    s1: u32,
    s2: u32,
    counts: impl Iterator<Item = u32>,
    nlogn: &[u32],
) -> [u32; 3] {
    window_stats::stats(area, s1, s2, counts, nlogn)
}

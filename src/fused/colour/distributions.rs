//! The colour pass's bottom run: how often each value of each feature
//! occurs over a frame, and each channel's whole-frame bin counts, counted
//! by the strips as they slide, with no feature plane written.

use super::outliers::{centred, entropy_sum};
use super::sliding::Windows;
use super::spec::{ColourSpec, Prepared, MAX_LANES};
use super::strip::{lanes_dispatch, Sink};
use super::workspace::{prepare, Workspace};
use rayon::prelude::*;

/// How often each value of each feature occurs over a frame, and each
/// channel's whole-frame bin counts: what the reference keeps of a bottom
/// frame (`reference::BottomFrame`), made without writing a feature plane.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Distributions {
    /// Per feature, in the plan's order (per channel: its bins, then mean,
    /// deviation and entropy): `features[f][v]` pixels have value v.
    pub features: Vec<Vec<u32>>,
    /// Per channel, the frame's pixels in each bin.
    pub whole: Vec<Vec<u64>>,
}

/// A strip's counts while the pass runs: the bins' window counts in one
/// flat table (per channel and bin, `A + 1` counters: a window count is at
/// most A), the statistics in vectors that grow to the largest value seen.
pub(super) struct Counting {
    bins: usize,
    stride: usize,
    bin_counts: Vec<u32>,
    stats: Vec<Vec<u32>>,
    whole: Vec<Vec<u64>>,
    /// A row of each statistic (scratch).
    row: Vec<u32>,
}

impl Counting {
    fn new(spec: &ColourSpec) -> Counting {
        let (channels, bins) = (spec.channels.len(), spec.bins as usize);
        let stride = (spec.window * spec.window) as usize + 1;
        Counting {
            bins,
            stride,
            bin_counts: vec![0; channels * bins * stride],
            stats: vec![Vec::new(); channels * 3],
            whole: vec![vec![0; bins]; channels],
            row: Vec::new(),
        }
    }

    fn merge(mut self, other: Counting) -> Counting {
        for (x, y) in self.bin_counts.iter_mut().zip(other.bin_counts) {
            *x += y;
        }
        for (a, b) in self.stats.iter_mut().zip(other.stats) {
            if a.len() < b.len() {
                a.resize(b.len(), 0);
            }
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        for (a, b) in self.whole.iter_mut().zip(other.whole) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        self
    }

    /// The counts in the plan's feature order, each bin's zero counts
    /// made from the pixels counted.
    fn finish(mut self) -> Distributions {
        let per_channel = self.bins * self.stride;
        for (c, whole) in self.whole.iter().enumerate() {
            let pixels = whole.iter().sum::<u64>() as u32;
            for counts in self.bin_counts[c * per_channel..][..per_channel].chunks_mut(self.stride)
            {
                counts[0] = pixels - counts[1..].iter().sum::<u32>();
            }
        }
        let mut stats = self.stats.into_iter();
        let features = self
            .bin_counts
            .chunks(self.bins * self.stride)
            .flat_map(|channel| {
                let bins = channel.chunks(self.stride).map(<[u32]>::to_vec);
                bins.chain(stats.by_ref().take(3)).collect::<Vec<_>>()
            })
            .collect();
        Distributions {
            features,
            whole: self.whole,
        }
    }
}

/// Counts one more pixel with value `v`.
#[inline(always)]
fn bump(counts: &mut Vec<u32>, v: u32) {
    let v = v as usize;
    if v >= counts.len() {
        counts.resize(v + 1, 0);
    }
    counts[v] += 1;
}

/// Runs the pass over a bottom frame (a spec without a test) for the
/// distributions of its features; strips as in `run`, each counting its
/// own rows, merged at the end.
pub fn distributions(
    prepared: &Prepared,
    rgb: &[u32],
    width: usize,
    height: usize,
    ws: &mut Workspace,
) -> Distributions {
    let (planes, strips, scratches) = prepare(prepared, rgb, width, height, ws);
    strips
        .jobs(scratches)
        .map(|(rows, scratch)| {
            let (y0, y1) = (rows.start, rows.end);
            let mut d = Counting::new(&prepared.spec);
            let mut sink = Sink::Distributions(&mut d);
            lanes_dispatch(prepared, planes, width, height, y0, y1, scratch, &mut sink);
            d
        })
        .reduce(|| Counting::new(&prepared.spec), Counting::merge)
        .finish()
}

/// Counts one row's feature values of channel `c` into `d`, and the
/// row's own samples into the channel's whole-frame bins; `acc` is a row
/// of scratch for the entropy sums.
#[inline(always)]
pub(super) fn distribution_row<const L: usize>(
    p: &Prepared,
    c: usize,
    row: &Windows<L>,
    samples: &[[u8; 4]],
    acc: &mut [u32],
    d: &mut Counting,
) {
    let (bins, stride) = (d.bins, d.stride);
    let table = &mut d.bin_counts[c * bins * stride..][..bins * stride];
    // Zero counts are not counted here (`Counting::finish` has them from
    // the pixel count): a bin's zeros along a row would make one long
    // chain of increments of one counter. Whether a bin is empty changes
    // seldom from a window to the next, so the branch predicts well.
    for win in row.counts {
        for (b, &k) in win[..bins].iter().enumerate() {
            if k != 0 {
                table[b * stride + k as usize] += 1;
            }
        }
    }
    let width = row.counts.len();
    let acc = &mut acc[..width];
    entropy_sums(p, row.counts, acc);
    // The statistics of the row first (a loop that vectorises), then their counts.
    let total = p.nlogn[p.area as usize];
    d.row.resize(3 * width, 0);
    let (means, rest) = d.row.split_at_mut(width);
    let (stds, entropies) = rest.split_at_mut(width);
    for x in 0..width {
        let (s1, s2) = (row.sums[x], row.squares[x]);
        [means[x], stds[x], entropies[x]] =
            stats_f64(p.area, total, s1, centred(p, s1, s2), acc[x]);
    }
    let stats = &mut d.stats[3 * c..][..3];
    for (counts, values) in stats.iter_mut().zip(d.row.chunks(width)) {
        for &v in values {
            bump(counts, v);
        }
    }
    // Four tables in turn, so that a run of one bin is four chains.
    let lut = &p.luts[c];
    let mut tables = [[0u32; MAX_LANES]; 4];
    for (i, px) in samples.iter().enumerate() {
        tables[i & 3][lut[px[c] as usize] as usize] += 1;
    }
    for (b, w) in d.whole[c].iter_mut().enumerate() {
        *w += tables.iter().map(|t| t[b] as u64).sum::<u64>();
    }
}

/// The entropy sum Σ T[c_b] of every window of a row.
#[inline(always)]
fn entropy_sums<const L: usize>(p: &Prepared, wins: &[[u16; L]], out: &mut [u32]) {
    let bins = p.spec.bins as usize;
    #[cfg(target_arch = "x86_64")]
    if p.avx2 {
        // SAFETY: the CPU has AVX2 (checked at run time when `p` was made).
        unsafe { super::avx2::entropy_sums(wins.as_flattened(), L, bins, &p.nlogn, out) };
        return;
    }
    for (e, win) in out.iter_mut().zip(wins) {
        *e = entropy_sum(&p.nlogn, win, bins);
    }
}

/// mean16, std16 and entropy as `window_stats::stats` makes them, from S1,
/// the centred sum C and the entropy sum, with the divisions and the root
/// in f64. Each dividend (16·S1, 256·C, T[A] − Σ T) is below 2^32 and the
/// divisor A at most 961, so the correctly rounded quotient lies within
/// 2^-21 of the true one, while a true quotient that is not an integer is
/// at least 1/961 below the next: the floor is the integer quotient. The
/// root of an integer q < 2^32 that is not a square is at least 2^-17 from
/// an integer (k+1 − √q ≥ 1/(2(k+1)) for k² < q < (k+1)² ≤ 2^32), far beyond f64's error: its floor is isqrt(q). (The tests
/// below check every boundary.)
#[inline(always)]
fn stats_f64(area: u32, total: u32, s1: u32, centred: u32, acc: u32) -> [u32; 3] {
    let a = area as f64;
    let mean16 = ((16 * s1) as f64 / a) as u32;
    let q = ((256 * centred) as f64 / a) as u32;
    let std16 = (q as f64).sqrt() as u32;
    let entropy = (total.saturating_sub(acc) as f64 / a) as u32;
    [mean16, std16, entropy]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixed::nlogn_table;

    /// The f64 statistics equal `window_stats::stats` at every area, at
    /// every mean, at the quotients either side of each multiple of the
    /// area for the deviation and the entropy, and either side of each
    /// square for the root.
    #[test]
    fn statistics_in_f64_equal_the_reference_at_every_boundary() {
        use crate::twin::common::isqrt;
        let table = nlogn_table(961);
        for w in (3..=31u32).step_by(2) {
            let area = w * w;
            let total = table[area as usize];
            for s1 in 0..=255 * area {
                let [m, _, _] = stats_f64(area, total, s1, 0, total);
                assert_eq!(m, (16 * s1) / area, "area {area}, S1 {s1}");
            }
            // The deviation: C from 0 to 2^18, the largest 2^16, and either
            // side of each C where the quotient 256·C / A reaches a square.
            let top_c = u32::MAX / 256;
            let squares = (0..=65535u64).flat_map(|j| {
                let c0 = (j * j * area as u64).div_ceil(256);
                [c0.saturating_sub(1), c0, c0 + 1]
            });
            let cs = (0..1u64 << 18)
                .chain(top_c as u64 - 65535..=top_c as u64)
                .chain(squares)
                .filter(|&c| c <= top_c as u64);
            for c in cs.map(|c| c as u32) {
                let [_, sd, _] = stats_f64(area, total, 0, c, total);
                assert_eq!(sd, isqrt((256 * c) / area), "area {area}, C {c}");
            }
            // The entropy: its dividend T[A] − acc either side of each multiple of A.
            for k in 0..=total / area + 1 {
                for v in [k * area, k * area + 1, (k * area).wrapping_sub(1)] {
                    if v <= total {
                        let [_, _, e] = stats_f64(area, total, 0, 0, total - v);
                        assert_eq!(e, v / area, "area {area}, dividend {v}");
                    }
                }
            }
        }
        // The root at every square and its neighbours up to 2^32 − 1.
        for r in 1..=65535u64 {
            for q in [r * r - 1, r * r, (r * r + 1).min(u32::MAX as u64)] {
                assert_eq!(((q as u32) as f64).sqrt() as u32, isqrt(q as u32), "q {q}");
            }
        }
    }
}

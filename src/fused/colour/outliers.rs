//! The front tests of one channel along a row, on the sums the pass
//! holds: each bin's count and the three statistics against their fences
//! (the statistics' fences moved onto S1, the centred sum C and the
//! entropy sum), or the window's L1 distance to the bottom histogram.

use super::sliding::Windows;
use super::spec::{ChannelTest, Prepared, MAX_LANES};
use crate::fused::fences::QFence;

/// The centred sum of squares C about the floored mean (docs/SPEC.md, stage 2).
#[inline(always)]
pub(super) fn centred(p: &Prepared, s1: u32, s2: u32) -> u32 {
    let m = p.divider.div(s1);
    (s2 + p.area * m * m) - 2 * m * s1
}

/// Σ T[c] over the first `bins` lanes of a window (the others hold 0, and
/// T[0] = 0), one table load a lane in every build: on AMD Zen 3 this is
/// faster than AVX2 gathers of the terms (12.9 → 10.7 ms a 640x360
/// hsv-outlier frame on one core; Intel's cores not measured since).
#[inline(always)]
pub(super) fn entropy_sum(nlogn: &[u32; 1024], win: &[u16], bins: usize) -> u32 {
    let mut acc = 0u32;
    for &c in &win[..bins.min(win.len())] {
        acc += nlogn[(c & 1023) as usize];
    }
    acc
}

/// How many lanes are outside their [lo, hi].
#[inline(always)]
fn lanes_outside<const L: usize>(win: &[u16; L], lo: &[u16; L], hi: &[u16; L]) -> u32 {
    let mut out = 0u32;
    for l in 0..L {
        out |= u32::from((win[l] < lo[l]) | (win[l] > hi[l])) << l;
    }
    out.count_ones()
}

/// Adds to each pixel's count its bins outside their fences and whether
/// its entropy sum fails its fence: on AVX2 by 8 lanes at a time (the
/// entropy terms one table load a lane), else lane by lane; both give the same counts
/// (the exactness suite runs both builds).
#[inline(always)]
pub(super) fn bins_and_entropy<const L: usize>(
    p: &Prepared,
    wins: &[[u16; L]],
    (lo, hi): (&[u16; MAX_LANES], &[u16; MAX_LANES]),
    entropy: QFence,
    count: &mut [u32],
) {
    let bins = p.spec.bins as usize;
    #[cfg(target_arch = "x86_64")]
    if p.avx2 {
        // SAFETY: the CPU has AVX2 (checked at run time when `p` was made).
        unsafe {
            super::avx2::bins_and_entropy(
                wins.as_flattened(),
                L,
                bins,
                (lo, hi),
                entropy,
                &p.nlogn,
                count,
            )
        };
        return;
    }
    portable_bins_and_entropy(wins, bins, (lo, hi), entropy, &p.nlogn, count);
}

/// `bins_and_entropy` lane by lane: the portable build (and the AVX2
/// one's check in its test).
#[inline(always)]
pub(super) fn portable_bins_and_entropy<const L: usize>(
    wins: &[[u16; L]],
    bins: usize,
    (lo, hi): (&[u16; MAX_LANES], &[u16; MAX_LANES]),
    entropy: QFence,
    nlogn: &[u32; 1024],
    count: &mut [u32],
) {
    let lo: &[u16; L] = lo[..L].try_into().expect("L <= MAX_LANES");
    let hi: &[u16; L] = hi[..L].try_into().expect("L <= MAX_LANES");
    for (k, win) in count.iter_mut().zip(wins) {
        *k += lanes_outside(win, lo, hi) + u32::from(entropy.fails(entropy_sum(nlogn, win, bins)));
    }
}

/// The window's L1 distance to the scaled bottom histogram: Σ |c·2^16 −
/// scaled| over the lanes (lanes past the bins are 0 on both sides).
#[inline(always)]
pub(super) fn distance<const L: usize>(win: &[u16; L], scaled: &[u32; MAX_LANES]) -> u32 {
    let mut d = 0u32;
    for l in 0..L {
        d += ((win[l] as u32) << 16).abs_diff(scaled[l]);
    }
    d
}

/// Adds to each pixel's count of a row the tests channel `c` fails.
#[inline(always)]
pub(super) fn count_row<const L: usize>(
    p: &Prepared,
    c: usize,
    row: &Windows<L>,
    count: &mut [u32],
) {
    match p.tests[c] {
        ChannelTest::None => {}
        ChannelTest::Outlier { lo, hi, stats } => {
            // The statistics over the row's sums (a loop without lookups,
            // which vectorises), then the bins and the entropy.
            for ((k, &s1), &s2) in count.iter_mut().zip(row.sums).zip(row.squares) {
                *k += u32::from(stats.mean.fails(s1))
                    + u32::from(stats.std.fails(centred(p, s1, s2)));
            }
            bins_and_entropy(p, row.counts, (&lo, &hi), stats.entropy, count);
        }
        ChannelTest::Distance { scaled, fence } => {
            row.slide(|x, win, _, _| {
                count[x] += u32::from(fence.fails(distance(win, &scaled)));
            });
        }
    }
}

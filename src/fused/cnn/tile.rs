//! A layer's output in tiles on AVX2: a tile is `BLOCK` output channels by
//! `TILE` columns of one output row, eight i32 accumulators held in
//! registers through every channel pair and tap of the packed input
//! (`pack`). A step loads the tile's two input vectors at the tap's offset
//! (eight columns of two channels each) and, for each output channel, the
//! pair of its two weights broadcast; `_mm256_madd_epi16` multiplies the
//! four i16 and adds each lane's two products in i32, the exact sum of two
//! taps (a product's magnitude is at most 2^30, two of them 2^31, which
//! wraps only at (−2^15)² + (−2^15)², the same word as the wrapping sum).
//! The accumulators add in i32 as the twin does; the order of a (wrapping)
//! i32 sum does not change it, so every word is the twin's.
//!
//! A unit is (output row y, block): `y·blocks + block`.

use super::pack::{Layout, BLOCK, TILE, VECS};
use crate::fused::simd::avx2_build;
use std::ops::Range;

/// How an output word is made from its sum: with `relu`,
/// clamp((sum + 2^(shift−1)) >> shift, 0, 255) (shift 0: clamp(sum)),
/// else the sum itself.
#[derive(Clone, Copy, Debug)]
pub(super) struct Finish {
    /// Requantise and clamp.
    pub relu: bool,
    /// Below 32.
    pub shift: u32,
}

/// The layer's output (channel-major planes of `width·height` words),
/// written by many threads, each its own rows.
#[derive(Clone, Copy, Debug)]
pub(super) struct Out {
    ptr: *mut u32,
    channels: usize,
    width: usize,
    height: usize,
}

// SAFETY: an `Out` is only written through `units_avx2`, whose callers
// give each thread units of its own, so no word is written by two threads.
unsafe impl Send for Out {}
// SAFETY: as for `Send`.
unsafe impl Sync for Out {}

impl Out {
    /// The planes in `out` (at least `channels·width·height` words).
    pub(super) fn new(out: &mut [u32], channels: usize, width: usize, height: usize) -> Out {
        assert!(out.len() >= channels * width * height, "the output's words");
        Out {
            ptr: out.as_mut_ptr(),
            channels,
            width,
            height,
        }
    }
}

/// Whether every read of the tiles lies in `input` and `weights`, every
/// bias in `bias`, every write in `out`: what `units_avx2` relies on.
pub(super) fn fits(l: &Layout, input: &[u32], weights: &[u32], bias: &[i32], out: &Out) -> bool {
    let rows = out.height;
    let last_read = (l.pairs - 1) * l.plane
        + (rows - 1) * l.row_step
        + l.offsets[..l.taps].iter().max().copied().unwrap_or(0)
        + l.width
        - 1;
    l.width >= out.width
        && l.width.is_multiple_of(TILE)
        && l.taps <= 9
        && l.pairs >= 1
        && rows >= 1
        && last_read < input.len()
        && weights.len() >= l.blocks * l.pairs * l.taps * BLOCK
        && bias.len() >= l.blocks * BLOCK
        && out.channels <= l.blocks * BLOCK
}

avx2_build! {
    /// The tiles of units `units` (each below `out.height·l.blocks`).
    ///
    /// # Safety
    /// The CPU has the AVX2 builds' features; `fits(l, input, weights,
    /// bias, &out)`; no other thread writes these units' rows of `out`.
    pub(super) unsafe fn units_avx2(
        l: &Layout,
        input: &[u32],
        weights: &[u32],
        bias: &[i32],
        finish: Finish,
        out: Out,
        units: Range<usize>,
    ) {
        // SAFETY: as this function's (the same features, the same bounds).
        unsafe {
            match l.taps {
                9 => units_taps::<9>(l, input, weights, bias, finish, out, units),
                4 => units_taps::<4>(l, input, weights, bias, finish, out, units),
                1 => units_taps::<1>(l, input, weights, bias, finish, out, units),
                // (Layout::of takes kernels 1 to 3 only.)
                _ => unreachable!("a kernel of {} taps", l.taps),
            }
        }
    }
}

avx2_build! {
    /// `units_avx2` at `TAPS` (= `l.taps`) taps a channel.
    ///
    /// # Safety
    /// As `units_avx2`'s.
    #[inline]
    unsafe fn units_taps<const TAPS: usize>(
        l: &Layout,
        input: &[u32],
        weights: &[u32],
        bias: &[i32],
        finish: Finish,
        out: Out,
        units: Range<usize>,
    ) {
        use std::arch::x86_64::*;
        debug_assert!(l.taps == TAPS && fits(l, input, weights, bias, &out));
        let offsets: [usize; TAPS] = std::array::from_fn(|t| l.offsets[t]);
        let round = _mm256_set1_epi32(if finish.shift > 0 {
            1i32.wrapping_shl(finish.shift - 1)
        } else {
            0
        });
        let count = _mm_cvtsi32_si128(finish.shift as i32);
        let (zero, top) = (_mm256_setzero_si256(), _mm256_set1_epi32(255));
        let make = |v: __m256i| {
            if !finish.relu {
                return v;
            }
            let v = if finish.shift > 0 {
                _mm256_sra_epi32(_mm256_add_epi32(v, round), count)
            } else {
                v
            };
            _mm256_min_epi32(_mm256_max_epi32(v, zero), top)
        };
        for unit in units {
            let (y, block) = (unit / l.blocks, unit % l.blocks);
            // SAFETY (every pointer below): `fits` bounds each read and
            // write; this unit's rows are this thread's.
            unsafe {
                let w_block = weights.as_ptr().add(block * l.pairs * TAPS * BLOCK);
                let b: [__m256i; BLOCK] =
                    std::array::from_fn(|j| _mm256_set1_epi32(bias[block * BLOCK + j]));
                for x0 in (0..l.width).step_by(TILE) {
                    let mut acc = b.map(|b| [b; VECS]);
                    let mut src = input.as_ptr().add(y * l.row_step + x0);
                    let mut w = w_block;
                    for _ in 0..l.pairs {
                        for (t, &offset) in offsets.iter().enumerate() {
                            let s = src.add(offset);
                            let v: [__m256i; VECS] = std::array::from_fn(|i| {
                                _mm256_loadu_si256(s.add(8 * i) as *const __m256i)
                            });
                            for (j, a) in acc.iter_mut().enumerate() {
                                let wj = _mm256_set1_epi32(*w.add(t * BLOCK + j) as i32);
                                for (a, &v) in a.iter_mut().zip(&v) {
                                    *a = _mm256_add_epi32(*a, _mm256_madd_epi16(v, wj));
                                }
                            }
                        }
                        src = src.add(l.plane);
                        w = w.add(TAPS * BLOCK);
                    }
                    let n = (out.width - x0).min(TILE);
                    for (j, a) in acc.iter().enumerate() {
                        let o = block * BLOCK + j;
                        if o >= out.channels {
                            break;
                        }
                        let row = out.ptr.add((o * out.height + y) * out.width + x0);
                        if n == TILE {
                            for (i, &v) in a.iter().enumerate() {
                                _mm256_storeu_si256(row.add(8 * i) as *mut __m256i, make(v));
                            }
                        } else {
                            let mut tmp = [0u32; TILE];
                            for (i, &v) in a.iter().enumerate() {
                                let at = tmp.as_mut_ptr().add(8 * i) as *mut __m256i;
                                _mm256_storeu_si256(at, make(v));
                            }
                            std::ptr::copy_nonoverlapping(tmp.as_ptr(), row, n);
                        }
                    }
                }
            }
        }
    }
}

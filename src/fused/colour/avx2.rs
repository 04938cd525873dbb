//! The colour pass compiled for AVX2 (16 u16 lanes a register), chosen at
//! run time when `Prepared` is made; the portable build is the one every
//! machine can run, and the tests run both where the CPU has AVX2.
//!
//! `dispatch` and `channel_bytes` are the portable code compiled with the
//! AVX2 builds' features (`fused::simd::avx2_build!`), `entropy_sums` the
//! portable loop so compiled; `bins_and_entropy` tests 8 lanes at a time
//! with SSE intrinsics (the test below holds it to the portable form).
//! Every function may be called only where the CPU has the features
//! (`fused::simd::avx2_detected`), which `Prepared::uses_avx2` records.

use super::outliers::entropy_sum;
use super::spec::{Prepared, MAX_LANES};
use super::strip::{by_lanes, Sink};
use super::workspace::Scratch;
use crate::fused::fences::QFence;
use crate::fused::simd::avx2_build;

avx2_build! {
    /// `strip::lanes_dispatch`'s portable arm (the strip pass at the lane
    /// count the bins need) in AVX2 code.
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn dispatch(
        p: &Prepared,
        planes: &[[u8; 4]],
        width: usize,
        height: usize,
        y0: usize,
        y1: usize,
        scratch: &mut Scratch,
        sink: &mut Sink,
    ) {
        by_lanes!(p, planes, width, height, y0, y1, scratch, sink)
    }
}

avx2_build! {
    /// `planes::channel_bytes` in AVX2 code.
    pub(super) unsafe fn channel_bytes(hsv: bool, dst: &mut [[u8; 4]], src: &[u32]) {
        super::planes::channel_bytes(hsv, dst, src)
    }
}

avx2_build! {
    /// `outliers::bins_and_entropy` over windows of `lanes` u16 lanes (8,
    /// 16 or 32), 8 lanes at a time: a lane is inside its fence when both
    /// saturating differences `lo − c` and `c − hi` are 0; the entropy
    /// terms are looked up one by one. Lanes past the bins hold count 0
    /// and the fence [0, 65535], so chunks past them are skipped.
    pub(super) unsafe fn bins_and_entropy(
        wins: &[u16],
        lanes: usize,
        bins: usize,
        (lo, hi): (&[u16; MAX_LANES], &[u16; MAX_LANES]),
        entropy: QFence,
        nlogn: &[u32; 1024],
        count: &mut [u32],
    ) {
        use std::arch::x86_64::*;
        let chunks = bins.div_ceil(8);
        assert!(chunks * 8 <= lanes && lanes <= MAX_LANES && wins.len() >= count.len() * lanes);
        let load = |a: &[u16], j: usize| _mm_loadu_si128(a.as_ptr().add(8 * j) as *const __m128i);
        let (los, his) = (
            [0, 1, 2, 3].map(|j| load(lo, j)),
            [0, 1, 2, 3].map(|j| load(hi, j)),
        );
        let zero = _mm_setzero_si128();
        for (x, k) in count.iter_mut().enumerate() {
            let win = &wins[x * lanes..][..lanes];
            let mut inside = 0u32;
            for j in 0..chunks {
                let v = load(win, j);
                let off = _mm_or_si128(_mm_subs_epu16(los[j], v), _mm_subs_epu16(v, his[j]));
                inside += (_mm_movemask_epi8(_mm_cmpeq_epi16(off, zero)) as u32).count_ones();
            }
            let sum = entropy_sum(nlogn, win, bins);
            *k += (8 * chunks as u32 - inside / 2) + u32::from(entropy.fails(sum));
        }
    }
}

avx2_build! {
    /// `outliers::entropy_sum` of every window of a row, into `out`.
    pub(super) unsafe fn entropy_sums(
        wins: &[u16],
        lanes: usize,
        bins: usize,
        nlogn: &[u32; 1024],
        out: &mut [u32],
    ) {
        let chunks = bins.div_ceil(8);
        assert!(chunks * 8 <= lanes && lanes <= MAX_LANES && wins.len() >= out.len() * lanes);
        for (x, e) in out.iter_mut().enumerate() {
            *e = entropy_sum(nlogn, &wins[x * lanes..][..lanes], bins);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixed::nlogn_table;
    use crate::fused::colour::outliers::portable_bins_and_entropy;
    use crate::fused::simd::avx2_detected;

    /// The AVX2 bin and entropy tests against the portable ones, on random
    /// windows at every bin count, with fences at the windows' own values
    /// (a test one off at a boundary shows) and the empty and open fences.
    #[test]
    fn avx2_bin_and_entropy_tests_equal_the_portable_ones() {
        if !avx2_detected() {
            eprintln!("no AVX2 on this CPU: the portable build is the one that runs");
            return;
        }
        fn case<const L: usize>(bins: usize, seed: u64) {
            let table = nlogn_table(961);
            let mut nlogn = Box::new([0u32; 1024]);
            nlogn[..table.len()].copy_from_slice(&table);
            let mut rng = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
            let mut next = |m: u32| {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                (rng % m as u64) as u32
            };
            let area = [9, 225, 961][next(3) as usize];
            let wins: Vec<[u16; L]> = (0..200)
                .map(|_| {
                    let mut w = [0u16; L];
                    for _ in 0..area {
                        let spread = 1 + next(bins as u32);
                        w[next(spread) as usize] += 1;
                    }
                    w
                })
                .collect();
            let sums: Vec<u32> = wins.iter().map(|w| entropy_sum(&nlogn, w, bins)).collect();
            let (mut lo, mut hi) = ([0u16; MAX_LANES], [u16::MAX; MAX_LANES]);
            for b in 0..bins {
                let (a, c) = (wins[0][b], wins[1][b]);
                (lo[b], hi[b]) = (a.min(c), a.max(c));
            }
            let (a, c) = (sums[2], sums[3]);
            let fences = [
                QFence {
                    lo: a.min(c),
                    hi: a.max(c),
                },
                QFence {
                    lo: sums[4],
                    hi: sums[4],
                },
                QFence::EMPTY,
                QFence {
                    lo: 0,
                    hi: u32::MAX,
                },
            ];
            for fence in fences {
                let mut want = vec![0u32; wins.len()];
                portable_bins_and_entropy(&wins, bins, (&lo, &hi), fence, &nlogn, &mut want);
                let mut got = vec![0u32; wins.len()];
                // SAFETY: AVX2 was detected above.
                unsafe {
                    bins_and_entropy(
                        wins.as_flattened(),
                        L,
                        bins,
                        (&lo, &hi),
                        fence,
                        &nlogn,
                        &mut got,
                    )
                };
                assert_eq!(got, want, "{bins} bins, {L} lanes, fence {fence:?}");
            }
        }
        for bins in 2..=32 {
            for seed in 0..4 {
                match bins {
                    0..=8 => case::<8>(bins, seed),
                    9..=16 => case::<16>(bins, seed),
                    _ => case::<32>(bins, seed),
                }
            }
        }
    }
}

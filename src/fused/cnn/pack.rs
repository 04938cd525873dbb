//! A layer's input and weights in the form of the packed tiles (`tile`):
//! channels by pairs, each word two i16 (channel 2p in the low half,
//! 2p + 1 in the high half, 0 past the last channel), the multiply-add of
//! two words (`_mm256_madd_epi16`) being two taps' products summed.
//!
//! The input of pair p is one plane of the zero-padded input: padded row r,
//! column c holds in(c − pad, r − pad) (0 outside the input; an upsampled
//! source read at (X>>1, Y>>1)), for exactly the rows and columns that the
//! tiles read: output (x, y), tap (kx, ky) reads padded (s·x + kx, s·y + ky).
//! At stride 2 each padded row is stored as its even columns then its odd
//! ones, so that a tap reads consecutive words for consecutive x: padded
//! column 2x + kx is word x + (kx >> 1) of half kx & 1. Every tap is then
//! one offset (`Layout::offsets`) from the word of output (x, y),
//! `p·plane + y·row_step + x`.
//!
//! A value or weight that is not an i16 cannot be packed: the packing says
//! so and the layer runs in its general form.

use crate::fused::simd::avx2_build;
use crate::twin::conv::Params;
use rayon::prelude::*;

/// Output channels of a tile (one broadcast weight serves them all).
pub(super) const BLOCK: usize = 4;
/// Vectors of eight i32 lanes (output columns) in a tile.
pub(super) const VECS: usize = 2;
/// Output columns of a tile.
pub(super) const TILE: usize = 8 * VECS;

/// Where the packed words of a layer are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Layout {
    /// Channel pairs, ⌈channels / 2⌉.
    pub pairs: usize,
    /// Taps of a channel, k².
    pub taps: usize,
    /// Word offset of each tap (ky·k + kx) from the word of its output.
    pub offsets: [usize; 9],
    /// Words of a pair's plane.
    pub plane: usize,
    /// Words from one output row's first word to the next's.
    pub row_step: usize,
    /// Output columns computed, `out_width` rounded up to `TILE`.
    pub width: usize,
    /// Output blocks of `BLOCK` channels, ⌈out_channels / BLOCK⌉.
    pub blocks: usize,
    /// Padded rows in a plane.
    rows: usize,
    /// Padded columns in a row.
    columns: usize,
    /// Words of a padded row.
    pitch: usize,
    /// Words of a half row (stride 2), else of the row.
    half: usize,
    /// (k − 1) / 2.
    pad: usize,
    /// 1 or 2.
    stride: usize,
}

impl Layout {
    /// The layout of layer `p`, or None where the tiles do not take it:
    /// a kernel past 3, a stride past 2, no output, no input channel, or a
    /// count `n` other than every channel's every cell.
    pub(super) fn of(p: &Params) -> Option<Layout> {
        let (k, stride) = (p.kernel as usize, p.stride as usize);
        let (ow, oh) = (p.out_width as usize, p.out_height as usize);
        let cells = ow * oh;
        if !(1..=3).contains(&k)
            || !(1..=2).contains(&stride)
            || cells == 0
            || p.a_channels + p.b_channels == 0
            || p.n as usize != p.out_channels as usize * cells
        {
            return None;
        }
        let pad = (k - 1) / 2;
        let width = ow.div_ceil(TILE) * TILE;
        // Output x < width and tap kx < k read padded column s·x + kx.
        let (rows, columns) = (stride * (oh - 1) + k, stride * (width - 1) + k);
        let (pitch, half) = if stride == 2 {
            let half = columns.div_ceil(2);
            (2 * half, half)
        } else {
            (columns, columns)
        };
        let mut offsets = [0; 9];
        for ky in 0..k {
            for kx in 0..k {
                offsets[ky * k + kx] = ky * pitch
                    + if stride == 2 {
                        (kx & 1) * half + (kx >> 1)
                    } else {
                        kx
                    };
            }
        }
        Some(Layout {
            pairs: ((p.a_channels + p.b_channels) as usize).div_ceil(2),
            taps: k * k,
            offsets,
            plane: rows * pitch,
            row_step: stride * pitch,
            width,
            blocks: (p.out_channels as usize).div_ceil(BLOCK),
            rows,
            columns,
            pitch,
            half,
            pad,
            stride,
        })
    }

    /// Words of the packed input.
    pub(super) fn words(&self) -> usize {
        self.pairs * self.plane
    }
}

/// Whether the word `v` (an i32) is an i16.
#[inline(always)]
fn misfit(v: u32) -> u32 {
    v.wrapping_add(1 << 15) >> 16
}

/// Two i16 in a word: `lo` in the low half.
#[inline(always)]
pub(super) fn pair(lo: u32, hi: u32) -> u32 {
    (lo & 0xffff) | (hi << 16)
}

/// Row `y` of input channel `c` (`in_width` values), and whether it is an
/// upsampled source's row (value of column X at X >> 1).
fn source_row<'s>(p: &Params, a: &'s [u32], b: &'s [u32], c: u32, y: usize) -> (&'s [u32], bool) {
    let (src, ch, up) = if c < p.a_channels {
        (a, c, p.a_up == 1)
    } else {
        (b, c - p.a_channels, p.b_up == 1)
    };
    let (iw, ih) = (p.in_width as usize, p.in_height as usize);
    let (sw, sh, sy) = if up {
        (iw.div_ceil(2), ih.div_ceil(2), y >> 1)
    } else {
        (iw, ih, y)
    };
    let start = (ch as usize * sh + sy) * sw;
    (&src[start..start + sw], up)
}

/// Packs the layer's input into `packed` (`l.words()` words; every word
/// written), the pairs on every core, on the AVX2 build (`simd`, where the
/// CPU has it) or the portable one. False where a value is not an i16.
pub(super) fn input(
    l: &Layout,
    p: &Params,
    a: &[u32],
    b: &[u32],
    packed: &mut [u32],
    simd: bool,
) -> bool {
    let simd = simd && crate::fused::avx2_enabled();
    packed[..l.words()]
        .par_chunks_mut(l.plane)
        .enumerate()
        .map(|(q, plane)| {
            #[cfg(target_arch = "x86_64")]
            if simd {
                // SAFETY: the CPU has the AVX2 builds' features (checked above).
                return unsafe { plane_avx2(l, p, a, b, q, plane) };
            }
            plane_of(l, p, a, b, q, plane)
        })
        .reduce(|| true, |x, y| x && y)
}

avx2_build! {
    /// `plane_of` in AVX2 code.
    unsafe fn plane_avx2(l: &Layout, p: &Params, a: &[u32], b: &[u32], q: usize, plane: &mut [u32]) -> bool {
        plane_of(l, p, a, b, q, plane)
    }
}

/// Words of a row kept on the stack (longer rows go to the heap).
const ROW: usize = 512;

/// The plane of pair `q`, every word; false where a value is not an i16.
#[inline(always)]
fn plane_of(l: &Layout, p: &Params, a: &[u32], b: &[u32], q: usize, plane: &mut [u32]) -> bool {
    let channels = p.a_channels + p.b_channels;
    let (iw, ih) = (p.in_width as usize, p.in_height as usize);
    // Input columns that land in the padded row.
    let xs = iw.min(l.columns - l.pad);
    let (c0, c1) = (2 * q as u32, 2 * q as u32 + 1);
    let (mut stack, mut heap) = ([[0u32; ROW]; 3], Vec::new());
    let [words, lo, hi] = if iw <= ROW {
        let [w, l, h] = &mut stack;
        [&mut w[..iw], &mut l[..iw], &mut h[..iw]]
    } else {
        heap.resize(3 * iw, 0);
        let (w, rest) = heap.split_at_mut(iw);
        let (l, h) = rest.split_at_mut(iw);
        [w, l, h]
    };
    let mut bad = 0;
    for (r, row) in plane.chunks_mut(l.pitch).enumerate() {
        row.fill(0);
        let Some(y) = r.checked_sub(l.pad).filter(|&y| y < ih) else {
            continue;
        };
        let (s0, up0) = source_row(p, a, b, c0, y);
        let (s1, up1) = if c1 < channels {
            source_row(p, a, b, c1, y)
        } else {
            (&[][..], up0)
        };
        // The pair's words at the sources' own columns: both upsampled
        // (half as many), or each source at the input's columns.
        let up = up0 && up1;
        let n = if up { iw.div_ceil(2) } else { iw };
        let full = |src: &[u32], up: bool, dst: &mut [u32]| {
            if src.is_empty() {
                dst.fill(0);
            } else if up {
                for (d, &v) in dst.chunks_mut(2).zip(src) {
                    d.fill(v);
                }
            } else {
                dst.copy_from_slice(&src[..dst.len()]);
            }
        };
        let (s0, s1): (&[u32], &[u32]) = if up0 == up1 {
            (&s0[..n], if s1.is_empty() { s1 } else { &s1[..n] })
        } else {
            full(s0, up0, lo);
            full(s1, up1, hi);
            (lo, hi)
        };
        if s1.is_empty() {
            for (w, &v0) in words[..n].iter_mut().zip(s0) {
                bad |= misfit(v0);
                *w = v0 & 0xffff;
            }
        } else {
            for ((w, &v0), &v1) in words[..n].iter_mut().zip(s0).zip(s1) {
                bad |= misfit(v0) | misfit(v1);
                *w = pair(v0, v1);
            }
        }
        place(l, row, &words[..n], up, xs);
    }
    bad == 0
}

/// Writes a row's pair words (upsampled: word of column X at X >> 1) into
/// its padded row, the first `xs` columns.
#[inline(always)]
fn place(l: &Layout, row: &mut [u32], words: &[u32], up: bool, xs: usize) {
    match (l.stride, up) {
        (1, false) => row[l.pad..l.pad + xs].copy_from_slice(&words[..xs]),
        (1, true) => {
            for (d, &v) in row[l.pad..l.pad + xs].chunks_mut(2).zip(words) {
                d.fill(v);
            }
        }
        _ => {
            // Padded column c = x + pad is word c >> 1 of half c & 1: the
            // columns x of one parity, in steps of 2.
            for h in 0..2 {
                let first = (h + l.pad) & 1;
                let at = h * l.half + ((first + l.pad) >> 1);
                let count = xs.saturating_sub(first).div_ceil(2);
                let dst = &mut row[at..at + count];
                if up {
                    // x = first + 2i reads word (first >> 1) + i... of X >> 1.
                    dst.copy_from_slice(&words[first >> 1..(first >> 1) + count]);
                } else {
                    for (d, &v) in dst.iter_mut().zip(words[first..].iter().step_by(2)) {
                        *d = v;
                    }
                }
            }
        }
    }
}

/// The layer's weights as the tiles read them: word
/// ((block·pairs + q)·taps + t)·BLOCK + j is the pair (channels 2q,
/// 2q + 1) of tap t of output channel block·BLOCK + j (0 past the last
/// channel); and the biases, one an output channel (0 past the last).
/// False where a weight is not an i16.
pub(super) fn weights(
    l: &Layout,
    p: &Params,
    weights: &[u32],
    packed: &mut Vec<u32>,
    bias: &mut Vec<i32>,
) -> bool {
    let (cin, outs) = (
        (p.a_channels + p.b_channels) as usize,
        p.out_channels as usize,
    );
    let base = p.base as usize;
    let layer = &weights[base..base + outs * cin * l.taps];
    let biases = &weights[base + outs * cin * l.taps..][..outs];
    bias.clear();
    bias.extend(biases.iter().map(|&v| v as i32));
    bias.resize(l.blocks * BLOCK, 0);
    let w = |o: usize, c: usize, t: usize| {
        if o < outs && c < cin {
            layer[(o * cin + c) * l.taps + t]
        } else {
            0
        }
    };
    packed.clear();
    let mut bad = 0;
    for block in 0..l.blocks {
        for q in 0..l.pairs {
            for t in 0..l.taps {
                for o in block * BLOCK..(block + 1) * BLOCK {
                    let (w0, w1) = (w(o, 2 * q, t), w(o, 2 * q + 1, t));
                    bad |= misfit(w0) | misfit(w1);
                    packed.push(pair(w0, w1));
                }
            }
        }
    }
    bad == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(k: u32, stride: u32, (iw, ih): (u32, u32), (ow, oh): (u32, u32)) -> Params {
        Params {
            n: 5 * ow * oh,
            out_width: ow,
            out_height: oh,
            in_width: iw,
            in_height: ih,
            stride,
            kernel: k,
            out_channels: 5,
            a_channels: 3,
            ..Default::default()
        }
    }

    /// Every tap's word of every output of every pair, read back through
    /// the offsets, is the twin's input there (0 outside; an upsampled
    /// source at (X>>1, Y>>1); a pair across the two sources), on both
    /// builds, and every read lies inside the packing.
    #[test]
    fn the_offsets_read_the_twins_samples() {
        for (k, stride) in [(1, 1), (3, 1), (1, 2), (3, 2), (2, 2)] {
            for (iw, ih) in [(1u32, 1u32), (5, 3), (17, 2), (33, 7), (600, 3)] {
                for (a_up, b_up) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    offsets_case(k, stride, (iw, ih), (a_up, b_up));
                }
            }
        }
    }

    fn offsets_case(k: u32, stride: u32, (iw, ih): (u32, u32), (a_up, b_up): (u32, u32)) {
        let (ow, oh) = (iw.div_ceil(stride), ih.div_ceil(stride));
        let p = Params {
            a_up,
            b_up,
            b_channels: 2,
            ..params(k, stride, (iw, ih), (ow, oh))
        };
        let l = Layout::of(&p).expect("takes it");
        let size = |up: u32| {
            if up == 1 {
                (iw.div_ceil(2), ih.div_ceil(2))
            } else {
                (iw, ih)
            }
        };
        let (asz, bsz) = (size(a_up), size(b_up));
        let a: Vec<u32> = (0..3 * asz.0 * asz.1).map(|i| i * 7 % 251 + 1).collect();
        let b: Vec<u32> = (0..2 * bsz.0 * bsz.1).map(|i| i * 13 % 241 + 300).collect();
        let value = |c: u32, x: i32, y: i32| {
            if !(0..iw as i32).contains(&x) || !(0..ih as i32).contains(&y) || c >= 5 {
                return 0;
            }
            let (src, ch, up, (sw, sh)) = if c < 3 {
                (&a, c, a_up, asz)
            } else {
                (&b, c - 3, b_up, bsz)
            };
            let (sx, sy) = if up == 1 {
                (x as u32 >> 1, y as u32 >> 1)
            } else {
                (x as u32, y as u32)
            };
            src[((ch * sh + sy) * sw + sx) as usize]
        };
        let what = format!("k {k} s {stride} {iw}x{ih} up {a_up}{b_up}");
        let pad = (k as i32 - 1) / 2;
        let mut packed = vec![0; l.words()];
        for simd in [false, true] {
            packed.fill(u32::MAX);
            assert!(input(&l, &p, &a, &b, &mut packed, simd), "{what}");
            for q in 0..l.pairs {
                for y in 0..oh as usize {
                    for x in 0..l.width {
                        for t in 0..l.taps {
                            let (ky, kx) = ((t / k as usize) as i32, (t % k as usize) as i32);
                            let at = q * l.plane + y * l.row_step + x + l.offsets[t];
                            assert!(at < l.words(), "{what}");
                            let (sx, sy) = (
                                stride as i32 * x as i32 + kx - pad,
                                stride as i32 * y as i32 + ky - pad,
                            );
                            let c = 2 * q as u32;
                            let want = pair(value(c, sx, sy), value(c + 1, sx, sy));
                            assert_eq!(
                                packed[at], want,
                                "{what} simd {simd} pair {q} ({x}, {y}) tap {t}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_value_or_weight_past_i16_is_refused() {
        let p = params(3, 1, (4, 3), (4, 3));
        let l = Layout::of(&p).unwrap();
        let mut packed = vec![0; l.words()];
        for (v, fits) in [
            (32767u32, true),
            (-32768i32 as u32, true),
            (32768, false),
            (-32769i32 as u32, false),
        ] {
            let mut a = vec![255u32; 3 * 12];
            a[2 * 12 + 11] = v;
            for simd in [false, true] {
                assert_eq!(input(&l, &p, &a, &[], &mut packed, simd), fits, "value {v}");
            }
            let mut w = vec![0u32; 5 * 3 * 9 + 5];
            w[4 * 27 + 26] = v;
            let (mut pw, mut pb) = (Vec::new(), Vec::new());
            assert_eq!(weights(&l, &p, &w, &mut pw, &mut pb), fits, "weight {v}");
        }
    }

    #[test]
    fn layouts_it_does_not_take() {
        let ok = params(3, 1, (4, 3), (4, 3));
        assert!(Layout::of(&ok).is_some());
        for p in [
            Params { kernel: 5, ..ok },
            Params { stride: 3, ..ok },
            Params { n: 7, ..ok },
            Params {
                a_channels: 0,
                ..ok
            },
            Params {
                out_width: 0,
                n: 0,
                ..ok
            },
        ] {
            assert!(Layout::of(&p).is_none(), "{p:?}");
        }
    }
}

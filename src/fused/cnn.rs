//! The fast forms of the convolutional classifier's kernels: `cnn_input`
//! and `cnn_expand` by rows on every core, and `conv` (a layer): the same
//! i32 sums as the twin (`twin::conv`) in another order. On AVX2, a layer
//! whose weights and input values are all i16 (every layer of a valid
//! network: weights in −127..=127, activations in 0..=255) runs in packed
//! tiles (`pack`, `tile`): channel pairs multiplied and added by
//! `_mm256_madd_epi16`, four output channels by sixteen columns a tile;
//! any other layer, and every layer without AVX2, in the general form
//! (`general`). Both give the twin's words.

mod general;
#[cfg(target_arch = "x86_64")]
mod pack;
#[cfg(target_arch = "x86_64")]
mod tile;

use crate::twin::conv::Params;
use crate::twin::{cnn_expand, cnn_input};
use rayon::prelude::*;

/// `cnn_input`, a row of cells a task: each pixel row's cells summed
/// along it, the sums divided as the twin divides them (`cnn_input::cell`).
pub fn input(p: &cnn_input::Params, rgb: &[u32], refdata: &[u32], grid: &mut [u32]) {
    let (n, gw) = (p.n as usize, p.grid_width as usize);
    let (w, h, cell) = (p.width as usize, p.height as usize, p.cell as usize);
    let rows = n.checked_div(gw).unwrap_or(0);
    let mut planes: Vec<&mut [u32]> = grid[..6 * n].chunks_mut(n).collect();
    let mut by_row: Vec<Vec<&mut [u32]>> = (0..rows).map(|_| Vec::with_capacity(6)).collect();
    for plane in planes.iter_mut() {
        for (r, chunk) in plane.chunks_mut(gw).enumerate() {
            by_row[r].push(chunk);
        }
    }
    // Every cell holds pixels (the grid is the frame's, ⌈side / cell⌉),
    // else each cell as the twin computes it.
    let whole = cell > 0 && gw == w.div_ceil(cell) && rows == h.div_ceil(cell) && gw * rows == n;
    by_row
        .into_par_iter()
        .enumerate()
        .for_each(|(cy, mut out)| {
            if !whole {
                for cx in 0..gw {
                    let v = cnn_input::cell(p, rgb, refdata, cx as u32, cy as u32);
                    for (c, plane) in out.iter_mut().enumerate() {
                        plane[cx] = v[c];
                    }
                }
                return;
            }
            let (y0, y1) = (cy * cell, (cy * cell + cell).min(h));
            let [r, g, b, rr, rg, rb] = &mut out[..] else {
                unreachable!("six planes")
            };
            for s in [&mut *r, &mut *g, &mut *b] {
                s.fill(0);
            }
            for y in y0..y1 {
                let row = &rgb[y * w..(y + 1) * w];
                for (cx, px) in row.chunks(cell).enumerate() {
                    let (mut sr, mut sg, mut sb) = (0, 0, 0);
                    for &v in px {
                        sr += v & 255;
                        sg += (v >> 8) & 255;
                        sb += (v >> 16) & 255;
                    }
                    r[cx] += sr;
                    g[cx] += sg;
                    b[cx] += sb;
                }
            }
            let bottom = &refdata[p.ref_base as usize..][..3];
            for (c, (mean, rel)) in [(r, rr), (g, rg), (b, rb)].into_iter().enumerate() {
                for (cx, (m, o)) in mean.iter_mut().zip(rel.iter_mut()).enumerate() {
                    let count = ((cx * cell + cell).min(w) - cx * cell) * (y1 - y0);
                    *m /= count as u32;
                    *o = (128 + *m as i32 - bottom[c] as i32).clamp(0, 255) as u32;
                }
            }
        });
}

/// `cnn_expand`, a row of cells a task: its first pixel row made (each
/// cell's count repeated over its pixels), the others copied from it.
pub fn expand(p: &cnn_expand::Params, logits: &[u32], count: &mut [u32]) {
    let (w, cell, gw) = (p.width as usize, p.cell as usize, p.grid_width as usize);
    if w == 0 || cell == 0 {
        return cnn_expand::run(p, logits, count);
    }
    count[..p.n as usize]
        .par_chunks_mut(w * cell)
        .enumerate()
        .for_each(|(cy, band)| {
            let (first, rest) = band.split_at_mut(w.min(band.len()));
            let cells = &logits[cy * gw..];
            for (px, &logit) in first.chunks_mut(cell).zip(cells) {
                px.fill((cnn_expand::OFFSET - logit as i32) as u32);
            }
            for row in rest.chunks_mut(w) {
                row.copy_from_slice(&first[..row.len()]);
            }
        });
}

/// Runs the layer, on every core.
pub fn run(p: &Params, a: &[u32], b: &[u32], weights: &[u32], out: &mut [u32]) {
    run_build(p, a, b, weights, out, super::avx2_enabled())
}

/// `run` on the AVX2 build (`simd`, where the CPU has it) or the portable one.
pub fn run_build(p: &Params, a: &[u32], b: &[u32], weights: &[u32], out: &mut [u32], simd: bool) {
    #[cfg(target_arch = "x86_64")]
    if simd && super::avx2_enabled() && tiled(p, a, b, weights, out) {
        return;
    }
    general::run(p, a, b, weights, out, simd)
}

/// The words a layer's tiles need, kept from frame to frame.
#[cfg(target_arch = "x86_64")]
#[derive(Default)]
struct Scratch {
    /// The packed input (`pack::input`).
    input: Vec<u32>,
    /// The packed weights (`pack::weights`).
    weights: Vec<u32>,
    /// The biases, padded to whole blocks.
    bias: Vec<i32>,
}

#[cfg(target_arch = "x86_64")]
thread_local! {
    /// This thread's `Scratch` (a layer run from it borrows it).
    static SCRATCH: std::cell::RefCell<Scratch> = Default::default();
}

/// Multiply-adds of vectors (16 products each) below which a layer is one task.
#[cfg(target_arch = "x86_64")]
const TASK_STEPS: usize = 1 << 14;

/// The layer in packed tiles on AVX2 (the caller checked the CPU), on
/// every core; false, with `out` untouched, where the tiles do not take it
/// (`pack::Layout::of`, a shift past 31 with relu, a value or weight past i16).
#[cfg(target_arch = "x86_64")]
fn tiled(p: &Params, a: &[u32], b: &[u32], weights: &[u32], out: &mut [u32]) -> bool {
    let Some(l) = pack::Layout::of(p) else {
        return false;
    };
    if p.relu == 1 && p.shift > 31 {
        return false;
    }
    SCRATCH.with(|cell| {
        // A run nested in this thread's own (a task stolen while it
        // waits) packs into words of its own.
        let mut own = Scratch::default();
        let mut held = cell.try_borrow_mut();
        let s = match held.as_deref_mut() {
            Ok(s) => s,
            Err(_) => &mut own,
        };
        if !pack::weights(&l, p, weights, &mut s.weights, &mut s.bias) {
            return false;
        }
        if s.input.len() < l.words() {
            s.input.resize(l.words(), 0);
        }
        if !pack::input(&l, p, a, b, &mut s.input, true) {
            return false;
        }
        let (ow, oh) = (p.out_width as usize, p.out_height as usize);
        let o = tile::Out::new(&mut out[..p.n as usize], p.out_channels as usize, ow, oh);
        let (input, w, bias) = (&s.input[..l.words()], &s.weights[..], &s.bias[..]);
        assert!(tile::fits(&l, input, w, bias, &o), "the tiles' bounds");
        let finish = tile::Finish {
            relu: p.relu == 1,
            shift: p.shift,
        };
        let units = oh * l.blocks;
        let steps = units * (l.width / pack::TILE) * l.pairs * l.taps * pack::BLOCK * pack::VECS;
        let tasks = (steps / TASK_STEPS)
            .clamp(1, 4 * rayon::current_num_threads())
            .min(units);
        let task = |i: usize| {
            let range = units * i / tasks..units * (i + 1) / tasks;
            // SAFETY: the caller checked the CPU's features; `fits` holds
            // (asserted above); the tasks' units are disjoint, and a unit's
            // rows (its block's channels at its row) are its own.
            unsafe { tile::units_avx2(&l, input, w, bias, finish, o, range) }
        };
        if tasks == 1 {
            task(0);
        } else {
            (0..tasks).into_par_iter().for_each(task);
        }
        true
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A xorshift stream.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }

        /// One of `values`.
        fn pick(&mut self, values: &[i32]) -> u32 {
            values[self.next() as usize % values.len()] as u32
        }
    }

    /// A layer of `p`'s shape on values drawn from `acts` and weights from
    /// `weights` (bias from `biases`): both builds equal the twin.
    fn check(p: Params, acts: &[i32], weights: &[i32], biases: &[i32], seed: u64) {
        let mut rng = Rng(seed | 1);
        let (iw, ih) = (p.in_width, p.in_height);
        let size = |up: u32, c: u32| {
            let (w, h) = if up == 1 {
                (iw.div_ceil(2), ih.div_ceil(2))
            } else {
                (iw, ih)
            };
            (c * w * h) as usize
        };
        let a: Vec<u32> = (0..size(p.a_up, p.a_channels))
            .map(|_| rng.pick(acts))
            .collect();
        let b: Vec<u32> = (0..size(p.b_up, p.b_channels))
            .map(|_| rng.pick(acts))
            .collect();
        let taps = (p.a_channels + p.b_channels) * p.kernel * p.kernel;
        let mut w: Vec<u32> = (0..p.base).map(|_| rng.next() as u32).collect();
        w.extend((0..p.out_channels * taps).map(|_| rng.pick(weights)));
        w.extend((0..p.out_channels).map(|_| rng.pick(biases)));
        let mut want = vec![0u32; p.n as usize];
        crate::twin::conv::run(&p, &a, &b, &w, &mut want);
        for simd in [false, true] {
            let mut got = vec![u32::MAX; p.n as usize];
            run_build(&p, &a, &b, &w, &mut got, simd);
            assert_eq!(got, want, "simd {simd} {p:?}");
        }
    }

    /// A layer of `out` channels from `a` (+ `b`) channels at input size
    /// (iw, ih), its output size what the stride makes of it.
    fn layer(k: u32, stride: u32, (iw, ih): (u32, u32), out: u32, (a, b): (u32, u32)) -> Params {
        let (ow, oh) = (iw.div_ceil(stride), ih.div_ceil(stride));
        Params {
            n: out * ow * oh,
            out_width: ow,
            out_height: oh,
            in_width: iw,
            in_height: ih,
            stride,
            kernel: k,
            relu: 1,
            shift: 7,
            out_channels: out,
            a_channels: a,
            b_channels: b,
            base: 5,
            ..Default::default()
        }
    }

    const SIDES: [(u32, u32); 6] = [(1, 1), (2, 3), (15, 1), (17, 9), (33, 4), (40, 23)];

    /// Odd and even sides (tails of a tile, a tile of one column), both
    /// strides and kernels, one or two sources (odd channel counts: a pair
    /// across them), upsampled ones, relu on and off, shifts 0 to 31, at
    /// the network's extremes: activations 0 and 255, weights ±127, biases
    /// ±2^24 (sums clamped at both ends, raw sums near ±2^26).
    #[test]
    fn tiles_equal_the_twin_at_the_networks_extremes() {
        let acts = [0, 255, 255, 1, 128];
        let weights = [-127, 127, 0, -1, 126];
        let biases = [-(1 << 24), 1 << 24, 0, 77];
        let mut seed = 1;
        for (iw, ih) in SIDES {
            for (k, stride) in [(3, 1), (3, 2), (1, 1), (1, 2)] {
                for (a, b, a_up, b_up) in [(6, 0, 0, 0), (3, 0, 0, 0), (5, 3, 1, 0), (4, 4, 0, 1)] {
                    for (out, relu, shift) in [(16, 1, 7), (5, 1, 0), (1, 0, 0), (6, 1, 24)] {
                        seed += 1;
                        let p = Params {
                            relu,
                            shift,
                            a_up,
                            b_up,
                            ..layer(k, stride, (iw, ih), out, (a, b))
                        };
                        check(p, &acts, &weights, &biases, seed);
                    }
                }
            }
        }
        // Every channel at its largest: 64 + 64 channels of 255 by 127.
        for w in [127, -127] {
            let p = Params {
                relu: 0,
                shift: 0,
                ..layer(3, 1, (17, 9), 5, (64, 64))
            };
            check(p, &[255], &[w], &[1 << 24, -(1 << 24)], 3);
        }
    }

    /// Weights and values at the ends of i16 (−2^15 and 2^15 − 1, the
    /// multiply-add's largest products), sums kept inside i32; and values
    /// or weights just past i16, which the general form takes: every word
    /// the twin's.
    #[test]
    fn tiles_equal_the_twin_at_the_ends_of_i16() {
        let ends = [-32768, 32767, 0, -1, 1];
        for (i, (iw, ih)) in SIDES.into_iter().enumerate() {
            for (k, stride) in [(3, 1), (3, 2), (1, 1)] {
                let seed = 100 + i as u64 * 7 + k as u64 + stride as u64;
                // |sum| ≤ 2·9·2^30 would pass i32: 1 channel (9 taps) of
                // extreme pairs, then 2 channels of small values.
                let p = Params {
                    relu: 0,
                    shift: 0,
                    ..layer(k, stride, (iw, ih), 3, (1, 0))
                };
                check(p, &[-32768, 0, 1], &[-1, 1, 0], &[0], seed);
                check(p, &[255, 0], &ends, &[0, -5], seed + 1);
                let p = Params {
                    shift: 31,
                    ..layer(k, stride, (iw, ih), 3, (2, 0))
                };
                check(p, &[3, 255, 0], &[-127, 127], &[1 << 29, 0], seed + 2);
                let q = layer(k, stride, (iw, ih), 3, (2, 1));
                check(q, &[32768, 255, 0], &[1, -1, 2], &[0], seed + 3);
                check(q, &[-32769, 255, 0], &[1, -1], &[0], seed + 4);
                check(q, &[255, 0, 7], &[32768, -1, 2], &[0], seed + 5);
                check(q, &[255, 0, 7], &[-32769, 1], &[0], seed + 6);
            }
        }
    }
}

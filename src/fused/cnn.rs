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
mod pack;
mod tile;

use crate::twin::conv::Params;
use crate::twin::{cnn_expand, cnn_input};
use rayon::prelude::*;

/// `cnn_input`, a row of cells a task (each cell as the twin computes it).
pub fn input(p: &cnn_input::Params, rgb: &[u32], refdata: &[u32], grid: &mut [u32]) {
    let (n, gw) = (p.n as usize, p.grid_width as usize);
    let rows = n / gw;
    let mut planes: Vec<&mut [u32]> = grid[..6 * n].chunks_mut(n).collect();
    let mut by_row: Vec<Vec<&mut [u32]>> = (0..rows).map(|_| Vec::with_capacity(6)).collect();
    for plane in planes.iter_mut() {
        for (r, chunk) in plane.chunks_mut(gw).enumerate() {
            by_row[r].push(chunk);
        }
    }
    by_row
        .into_par_iter()
        .enumerate()
        .for_each(|(cy, mut out)| {
            for cx in 0..gw {
                let v = cnn_input::cell(p, rgb, refdata, cx as u32, cy as u32);
                for (c, plane) in out.iter_mut().enumerate() {
                    plane[cx] = v[c];
                }
            }
        });
}

/// `cnn_expand`, a row of pixels a task.
pub fn expand(p: &cnn_expand::Params, logits: &[u32], count: &mut [u32]) {
    let w = p.width as usize;
    count[..p.n as usize]
        .par_chunks_mut(w)
        .enumerate()
        .for_each(|(y, row)| {
            let cell = p.cell as usize;
            let cells = &logits[(y / cell) * p.grid_width as usize..];
            for (x, c) in row.iter_mut().enumerate() {
                *c = (cnn_expand::OFFSET - cells[x / cell] as i32) as u32;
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
#[derive(Default)]
struct Scratch {
    /// The packed input (`pack::input`).
    input: Vec<u32>,
    /// The packed weights (`pack::weights`).
    weights: Vec<u32>,
    /// The biases, padded to whole blocks.
    bias: Vec<i32>,
}

thread_local! {
    /// This thread's `Scratch` (a layer run from it borrows it).
    static SCRATCH: std::cell::RefCell<Scratch> = Default::default();
}

/// Tile-steps (a madd of two vectors) below which a layer is one task.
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
        if !pack::input(&l, p, a, b, &mut s.input) {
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
        let steps = units * (l.width / pack::TILE) * l.pairs * l.taps * pack::BLOCK * 2;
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

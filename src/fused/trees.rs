//! The fast form of `tree_score` (the learned classifiers' scoring): the
//! same scores as the twin (`cpu::tree_score`), computed over row blocks
//! on every core and without a branch per node.
//!
//! The trees are rewritten once per run into a walk of bounded length: each
//! tree is walked at most its depth times (a block stops when all of its
//! pixels are at leaves), and a leaf becomes a node that leads to itself (its `next` is its own index − 1 and its threshold 0,
//! so `next + (v ≥ 0)` is the leaf again). A step is then
//! `node = next[node] + (value ≥ threshold[node])` for a block of pixels at
//! once, which has no data-dependent branch and no dependence between the
//! pixels of the block. At a split the twin goes left (to `next`) when
//! value < threshold and right (`next + 1`) otherwise: the same child.
//! Values are first copied per block into a small feature-major table
//! (the planes, then the row position), so the walk reads only L1.

use crate::cpu::tree_score::{Params, LEAF, OFFSET};
use rayon::prelude::*;

/// Pixels scored together.
const BLOCK: usize = 64;

struct Walk {
    /// Per tree: its root and its depth (steps of its walk).
    trees: Vec<(u32, u32)>,
    /// Per node: its feature as a row of the block's table.
    feature: Vec<u32>,
    /// Per node: the left child (leaves: own index − 1, wrapping).
    next: Vec<u32>,
    /// Per node: the threshold (leaves: 0).
    threshold: Vec<u32>,
    /// Per node: the leaf value (splits: 0).
    value: Vec<i32>,
}

fn walk(p: &Params, model: &[u32], refdata: &[u32]) -> Walk {
    let trees = p.trees as usize;
    let nodes = (model.len() - trees) / 2;
    let mut w = Walk {
        trees: Vec::with_capacity(trees),
        feature: vec![0; nodes],
        next: vec![0; nodes],
        threshold: vec![0; nodes],
        value: vec![0; nodes],
    };
    for n in 0..nodes {
        let (f, next) = (model[trees + 2 * n], model[trees + 2 * n + 1]);
        if f == LEAF {
            w.next[n] = (n as u32).wrapping_sub(1);
            w.value[n] = next as i32;
        } else {
            w.feature[n] = if f >= 2 * p.planes {
                p.planes
            } else if f >= p.planes {
                f - p.planes
            } else {
                f
            };
            w.next[n] = next;
            w.threshold[n] = refdata[(p.thr_base as usize) + n];
        }
    }
    for t in 0..trees {
        let root = model[t];
        // The depth: the longest walk from the root to a leaf.
        let mut depth = 0;
        let mut stack = vec![(root, 0u32)];
        while let Some((n, d)) = stack.pop() {
            let n = n as usize;
            if model[trees + 2 * n] == LEAF {
                depth = depth.max(d);
            } else {
                let l = model[trees + 2 * n + 1];
                stack.push((l, d + 1));
                stack.push((l + 1, d + 1));
            }
        }
        w.trees.push((root, depth));
    }
    w
}

/// Scores every pixel as `cpu::tree_score::run` does (same count words).
pub fn score(p: &Params, vector: &[u32], model: &[u32], refdata: &[u32], count: &mut [u32]) {
    let w = walk(p, model, refdata);
    let (n, first) = (p.n as usize, p.first as usize);
    let rows = p.planes as usize + 1;
    count[first..first + n]
        .par_chunks_mut(BLOCK * 16)
        .enumerate()
        .for_each(|(chunk, out)| {
            let mut table = vec![0u32; rows * BLOCK];
            let mut node = [0u32; BLOCK];
            for (b, out) in out.chunks_mut(BLOCK).enumerate() {
                let start = chunk * BLOCK * 16 + b * BLOCK;
                let len = out.len();
                for k in 0..p.planes as usize {
                    table[k * BLOCK..k * BLOCK + len]
                        .copy_from_slice(&vector[k * n + start..k * n + start + len]);
                }
                for j in 0..len {
                    let y = ((first + start + j) as u32) / p.width;
                    table[p.planes as usize * BLOCK + j] = (y * 1024) / p.height;
                }
                let mut score = [p.bias as i32; BLOCK];
                for &(root, depth) in &w.trees {
                    node[..len].fill(root);
                    for _ in 0..depth {
                        // A split's children differ from it and a leaf leads
                        // to itself: once no pixel moved, all are at leaves.
                        let mut moved = 0u32;
                        for j in 0..len {
                            let at = node[j] as usize;
                            let v = table[w.feature[at] as usize * BLOCK + j];
                            let next = w.next[at].wrapping_add(u32::from(v >= w.threshold[at]));
                            moved |= next ^ node[j];
                            node[j] = next;
                        }
                        if moved == 0 {
                            break;
                        }
                    }
                    for j in 0..len {
                        score[j] += w.value[node[j] as usize];
                    }
                }
                for j in 0..len {
                    out[j] = (OFFSET as i32 - score[j]) as u32;
                }
            }
        });
}

/// `gather_planes` in its fast form: the same words, a row at a time on
/// every core (a band starts at a row: `first` is a multiple of the width).
pub fn gather(p: &crate::cpu::gather_planes::Params, features: &[u32], vector: &mut [u32]) {
    let (n, width) = (p.n as usize, p.width as usize);
    let pixels = width * p.height as usize;
    let (row0, band_rows) = (p.first as usize / width, n / width);
    let dst = &mut vector[p.dst_plane as usize * n..(p.dst_plane + p.planes) as usize * n];
    dst.par_chunks_mut(width)
        .enumerate()
        .for_each(|(row, out)| {
            let (plane, y) = (row / band_rows, row0 + row % band_rows);
            if p.packed == 1 {
                let base = (plane * p.height as usize + y) * p.pairs as usize;
                for (x, o) in out.iter_mut().enumerate() {
                    *o = (features[base + x / 2] >> (16 * (x % 2))) & 65535;
                }
            } else {
                let at = plane * pixels + y * width;
                out.copy_from_slice(&features[at..at + width]);
            }
        });
}

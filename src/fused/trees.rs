//! The fast form of `tree_score` (the learned classifiers' scoring): the
//! same scores as the twin (`twin::tree_score`), on every core. Ensembles of
//! trees of at most 64 leaves are scored by QuickScorer (below); others by
//! walks without a branch per node:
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

use crate::twin::tree_score::{position, Params, LEAF, OFFSET};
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

/// The trees in QuickScorer's form (Lucchese et al., SIGIR 2015), for
/// ensembles of trees of at most 64 leaves: per tree a 64-bit set of the
/// leaves still possible, numbered left to right; per feature row, every
/// split testing it, by ascending threshold, with the set of leaves its
/// left subtree holds. A split whose test fails (value ≥ threshold: the
/// pixel goes right) rules its left subtree's leaves out; the pixel's leaf
/// is then the leftmost one left, as a walk from the root would find: at
/// every split on its path it took the side the test said, and every leaf
/// left of its leaf lies in the left subtree of a split whose test failed.
struct Quick {
    /// Per feature row, where its splits start in the arrays below.
    offsets: Vec<usize>,
    threshold: Vec<u32>,
    tree: Vec<u32>,
    keep: Vec<u64>,
    /// Per tree, where its leaves start in `value`.
    leaf_base: Vec<usize>,
    value: Vec<i32>,
}

fn quick(p: &Params, model: &[u32], refdata: &[u32]) -> Option<Quick> {
    let trees = p.trees as usize;
    let word = |n: usize, k: usize| model[trees + 2 * n + k];
    let mut splits: Vec<(u32, u32, u32, u64)> = Vec::new(); // row, threshold, tree, keep
    let mut leaf_base = Vec::with_capacity(trees);
    let mut value = Vec::new();
    for t in 0..trees {
        leaf_base.push(value.len());
        let base = value.len();
        // Depth first, left before right: leaves get their left-to-right numbers.
        fn visit(
            n: usize,
            word: &dyn Fn(usize, usize) -> u32,
            value: &mut Vec<i32>,
            out: &mut Vec<(usize, usize, usize)>,
        ) -> (usize, usize) {
            if word(n, 0) == LEAF {
                value.push(word(n, 1) as i32);
                return (value.len() - 1, value.len());
            }
            let l = word(n, 1) as usize;
            let (lo, mid) = visit(l, word, value, out);
            let (_, hi) = visit(l + 1, word, value, out);
            out.push((n, lo, mid));
            (lo, hi)
        }
        let mut left = Vec::new();
        visit(model[t] as usize, &word, &mut value, &mut left);
        if value.len() - base > 64 {
            return None;
        }
        for (n, lo, mid) in left {
            let (lo, width) = (lo - base, mid - lo);
            let bits = if width == 64 {
                u64::MAX
            } else {
                ((1u64 << width) - 1) << lo
            };
            let f = word(n, 0);
            let row = if f >= 2 * p.planes {
                p.planes
            } else if f >= p.planes {
                f - p.planes
            } else {
                f
            };
            splits.push((row, refdata[p.thr_base as usize + n], t as u32, !bits));
        }
    }
    splits.sort_unstable_by_key(|&(row, thr, tree, _)| (row, thr, tree));
    let rows = p.planes as usize + 1;
    let mut offsets = vec![0; rows + 1];
    for &(row, ..) in &splits {
        offsets[row as usize + 1] += 1;
    }
    for r in 0..rows {
        offsets[r + 1] += offsets[r];
    }
    Some(Quick {
        offsets,
        threshold: splits.iter().map(|s| s.1).collect(),
        tree: splits.iter().map(|s| s.2).collect(),
        keep: splits.iter().map(|s| s.3).collect(),
        leaf_base,
        value,
    })
}

/// Scores every pixel as `twin::tree_score::run` does (same count words):
/// by QuickScorer when every tree has at most 64 leaves, else by walks.
pub fn score(p: &Params, vector: &[u32], model: &[u32], refdata: &[u32], count: &mut [u32]) {
    match quick(p, model, refdata) {
        Some(q) => score_quick(p, &q, vector, refdata, count),
        None => score_walk(p, vector, model, refdata, count),
    }
}

fn score_quick(p: &Params, q: &Quick, vector: &[u32], refdata: &[u32], count: &mut [u32]) {
    let (n, first) = (p.n as usize, p.first as usize);
    let (planes, trees) = (p.planes as usize, p.trees as usize);
    count[first..first + n]
        .par_chunks_mut(BLOCK * 16)
        .enumerate()
        .for_each(|(chunk, out)| {
            let mut live = vec![u64::MAX; trees];
            for (j, out) in out.iter_mut().enumerate() {
                let t = chunk * BLOCK * 16 + j;
                live.fill(u64::MAX);
                for row in 0..=planes {
                    let x = if row == planes {
                        position(p, refdata, (first + t) as u32 / p.width)
                    } else {
                        vector[row * n + t]
                    };
                    for k in q.offsets[row]..q.offsets[row + 1] {
                        if x < q.threshold[k] {
                            break;
                        }
                        live[q.tree[k] as usize] &= q.keep[k];
                    }
                }
                let mut score = p.bias as i32;
                for (tree, &set) in live.iter().enumerate() {
                    score += q.value[q.leaf_base[tree] + set.trailing_zeros() as usize];
                }
                *out = (OFFSET as i32 - score) as u32;
            }
        });
}

/// Scores every pixel by walks (any ensemble; `score` uses it for trees
/// of more than 64 leaves).
pub fn score_walk(p: &Params, vector: &[u32], model: &[u32], refdata: &[u32], count: &mut [u32]) {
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
                    table[p.planes as usize * BLOCK + j] = position(p, refdata, y);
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
pub fn gather(p: &crate::twin::gather_planes::Params, features: &[u32], vector: &mut [u32]) {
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

//! The thesis's REP tree (Weka's REPTree, its defaults): a decision tree
//! grown by information gain on two thirds of the samples (at least
//! `min_num` = 2 samples a side), then pruned by reduced error on the
//! third held out: bottom up, a subtree becomes a leaf when the leaf makes
//! no more errors on the held-out samples than the subtree. The held-out
//! samples are then counted into the leaves (Weka's backfitting). A leaf's
//! value is the log-odds of floor, scale · ln((floor + 1)/(obstacle + 1)),
//! so its sign is the majority class. Grown breadth first up to the model
//! format's bounds (depth 32, 65536 nodes).

use super::model::{Node, MAX_LEAF, MAX_NODES};
use super::samples::{Binned, MAX_BINS};
use crate::twin::tree_score::MAX_DEPTH;
use rayon::prelude::*;

/// The trainer's settings.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Fewest samples on either side of a split (Weka's minNum).
    pub min_num: usize,
    /// Folds; one is held out for pruning (Weka's numFolds).
    pub folds: usize,
    /// Seed of the fold assignment.
    pub seed: u64,
    /// Score units per log-odds unit.
    pub scale: u32,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            min_num: 2,
            folds: 3,
            seed: 1,
            scale: 1024,
        }
    }
}

impl Settings {
    /// The settings in words.
    pub fn describe(&self) -> String {
        format!(
            "rep-tree: min {} a side, {} folds (1 for pruning, fold seed {}), scale {}",
            self.min_num, self.folds, self.seed, self.scale
        )
    }
}

#[derive(Clone, Debug)]
enum Grown {
    Leaf,
    Split {
        f: usize,
        b: usize,
        l: usize,
        r: usize,
    },
}

fn entropy(c: [f64; 2]) -> f64 {
    let n = c[0] + c[1];
    c.iter()
        .filter(|&&x| x > 0.0)
        .map(|&x| -x / n * (x / n).log2())
        .sum()
}

/// Trains a REP tree; returns its nodes (node 0 the root).
pub fn train(binned: &Binned, labels: &[u8], s: &Settings) -> Vec<Node> {
    let n = labels.len();
    let mut seed = s.seed;
    let fold: Vec<usize> = (0..n)
        .map(|_| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 33) % s.folds.max(2) as u64) as usize
        })
        .collect();
    let grow: Vec<u32> = (0..n as u32).filter(|&i| fold[i as usize] != 0).collect();
    let prune: Vec<u32> = (0..n as u32).filter(|&i| fold[i as usize] == 0).collect();
    // Grow breadth first: (node, rows, depth).
    let mut nodes: Vec<Grown> = vec![Grown::Leaf];
    let mut counts: Vec<[f64; 2]> = vec![class_counts(&grow, labels)];
    let mut queue = std::collections::VecDeque::from([(0usize, grow, 0u32)]);
    while let Some((at, rows, depth)) = queue.pop_front() {
        let c = counts[at];
        if depth + 1 >= MAX_DEPTH
            || nodes.len() + 2 > MAX_NODES
            || c[0] == 0.0
            || c[1] == 0.0
            || rows.len() < 2 * s.min_num
        {
            continue;
        }
        let Some((f, b)) = best_split(binned, labels, &rows, c, s.min_num) else {
            continue;
        };
        let col = &binned.bins[f];
        let (left, right): (Vec<u32>, Vec<u32>) =
            rows.iter().partition(|&&i| col[i as usize] as usize <= b);
        let l = nodes.len();
        nodes[at] = Grown::Split { f, b, l, r: l + 1 };
        nodes.extend([Grown::Leaf, Grown::Leaf]);
        counts.push(class_counts(&left, labels));
        counts.push(class_counts(&right, labels));
        queue.push_back((l, left, depth + 1));
        queue.push_back((l + 1, right, depth + 1));
    }
    // The held-out counts at every node.
    let mut held = vec![[0.0f64; 2]; nodes.len()];
    for &i in &prune {
        let mut at = 0;
        loop {
            held[at][labels[i as usize] as usize] += 1.0;
            match nodes[at] {
                Grown::Leaf => break,
                Grown::Split { f, b, l, r } => {
                    at = if binned.bins[f][i as usize] as usize <= b {
                        l
                    } else {
                        r
                    };
                }
            }
        }
    }
    // Reduced-error pruning, children before parents (they have higher numbers).
    let majority = |c: [f64; 2]| usize::from(c[1] >= c[0]);
    let mut errors = vec![0.0f64; nodes.len()];
    for at in (0..nodes.len()).rev() {
        let as_leaf = held[at][1 - majority(counts[at])];
        errors[at] = match nodes[at] {
            Grown::Leaf => as_leaf,
            Grown::Split { l, r, .. } => {
                let subtree = errors[l] + errors[r];
                if as_leaf <= subtree {
                    nodes[at] = Grown::Leaf;
                    as_leaf
                } else {
                    subtree
                }
            }
        };
    }
    // Compact what is reachable; leaves count grown and held-out samples.
    let scale = s.scale as f64;
    let mut out = vec![Node::Leaf { v: 0 }];
    let mut stack = vec![(0usize, 0usize)];
    while let Some((at, to)) = stack.pop() {
        match nodes[at] {
            Grown::Leaf => {
                let c = [counts[at][0] + held[at][0], counts[at][1] + held[at][1]];
                let v = (scale * ((c[1] + 1.0) / (c[0] + 1.0)).ln()).round() as i64;
                out[to] = Node::Leaf {
                    v: v.clamp(-MAX_LEAF, MAX_LEAF),
                };
            }
            Grown::Split { f, b, l, r } => {
                let k = out.len();
                out[to] = Node::Split {
                    f: f as u32,
                    t: binned.cuts[f][b],
                    l: k as u32,
                    r: k as u32 + 1,
                };
                out.extend([Node::Leaf { v: 0 }, Node::Leaf { v: 0 }]);
                stack.push((l, k));
                stack.push((r, k + 1));
            }
        }
    }
    out
}

fn class_counts(rows: &[u32], labels: &[u8]) -> [f64; 2] {
    let floor = rows.iter().filter(|&&i| labels[i as usize] == 1).count();
    [(rows.len() - floor) as f64, floor as f64]
}

/// The split of the largest information gain: (feature, last left bin).
fn best_split(
    binned: &Binned,
    labels: &[u8],
    rows: &[u32],
    total: [f64; 2],
    min_num: usize,
) -> Option<(usize, usize)> {
    let n = total[0] + total[1];
    let parent = entropy(total);
    let per_feature: Vec<Option<(f64, usize)>> = binned
        .bins
        .par_iter()
        .enumerate()
        .map(|(f, col)| {
            let mut hist = vec![[0.0f64; 2]; MAX_BINS];
            for &i in rows {
                hist[col[i as usize] as usize][labels[i as usize] as usize] += 1.0;
            }
            let mut left = [0.0f64; 2];
            let mut best: Option<(f64, usize)> = None;
            for (b, h) in hist.iter().enumerate().take(binned.cuts[f].len()) {
                left = [left[0] + h[0], left[1] + h[1]];
                let right = [total[0] - left[0], total[1] - left[1]];
                let (nl, nr) = (left[0] + left[1], right[0] + right[1]);
                if nl < min_num as f64 || h[0] + h[1] == 0.0 {
                    continue;
                }
                if nr < min_num as f64 {
                    break;
                }
                let gain = parent - (nl / n) * entropy(left) - (nr / n) * entropy(right);
                if gain > 1e-12 && best.is_none_or(|(bg, _)| gain > bg) {
                    best = Some((gain, b));
                }
            }
            best
        })
        .collect();
    let mut best: Option<(f64, usize, usize)> = None;
    for (f, p) in per_feature.into_iter().enumerate() {
        if let Some((gain, b)) = p {
            if best.is_none_or(|(bg, _, _)| gain > bg) {
                best = Some((gain, f, b));
            }
        }
    }
    best.map(|(_, f, b)| (f, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::samples::Samples;

    #[test]
    fn learns_a_box_and_prunes_noise() {
        // Floor iff 200 ≤ x < 600, with 5 % of the labels flipped.
        let mut s = Samples::new(2);
        let mut seed = 9u64;
        for _ in 0..6000 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let x = (seed >> 33) as i32 % 1000;
            let noise = (seed >> 20) % 20 == 0;
            s.columns[0].push(x);
            s.columns[1].push((seed >> 40) as i32 % 50);
            s.labels.push(u8::from((200..600).contains(&x) != noise));
            s.frame.push(0);
        }
        let b = Binned::of(&s);
        let tree = train(&b, &s.labels, &Settings::default());
        let model_like = |x: i64, y: i64| {
            let mut i = 0;
            loop {
                match &tree[i] {
                    Node::Leaf { v } => return *v >= 0,
                    Node::Split { f, t, l, r } => {
                        i = if [x, y][*f as usize] < *t { *l } else { *r } as usize
                    }
                }
            }
        };
        for x in (0..1000).step_by(7) {
            assert_eq!(model_like(x, 25), (200..600).contains(&x), "x {x}");
        }
        // Pruning leaves a small tree, not one leaf per flipped label.
        assert!(tree.len() < 200, "{} nodes", tree.len());
    }
}

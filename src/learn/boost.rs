//! Histogram gradient boosting (as LightGBM and scikit-learn's
//! HistGradientBoostingClassifier do it): logistic loss, trees grown leaf
//! by leaf on binned features, the best split by the second-order gain
//! with L2 regularisation, each child's histogram built for the smaller
//! child and subtracted from the parent for the larger. Deterministic (no
//! sampling inside; ties go to the lower feature, then the lower bin).
//! Leaf values are rounded to the model's fixed point as they are made, so
//! the training scores are the scores the kernel computes.

use super::model::{Node, MAX_LEAF};
use super::samples::{Binned, MAX_BINS};
use crate::twin::tree_score::MAX_DEPTH;
use rayon::prelude::*;

/// The trainer's settings.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Boosting rounds (trees).
    pub trees: usize,
    /// Leaves per tree.
    pub leaves: usize,
    /// Shrinkage of every leaf.
    pub rate: f64,
    /// Fewest samples in a leaf.
    pub min_leaf: usize,
    /// L2 regularisation of the leaf values.
    pub lambda: f64,
    /// Score units per log-odds unit.
    pub scale: u32,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            trees: 60,
            leaves: 15,
            rate: 0.15,
            min_leaf: 40,
            lambda: 1.0,
            scale: 1024,
        }
    }
}

impl Settings {
    /// The settings in words (for the model's provenance).
    pub fn describe(&self) -> String {
        format!(
            "boosted: {} trees of {} leaves, rate {}, min leaf {}, lambda {}, scale {}",
            self.trees, self.leaves, self.rate, self.min_leaf, self.lambda, self.scale
        )
    }
}

type Hist = Vec<[f64; 3]>;

struct Leaf {
    node: usize,
    depth: u32,
    rows: Vec<u32>,
    hist: Vec<Hist>,
    best: Option<(f64, usize, usize)>,
}

/// Trains on binned samples with labels (1 floor); returns the trees and
/// the bias (0: the classes are balanced by sampling). `progress` is told
/// each finished tree.
pub fn train(
    binned: &Binned,
    labels: &[u8],
    s: &Settings,
    mut progress: impl FnMut(usize),
) -> Vec<Vec<Node>> {
    let n = labels.len();
    let scale = s.scale as f64;
    let mut score = vec![0i64; n];
    let mut trees = Vec::with_capacity(s.trees);
    let cap = (8 * s.scale as i64).min(MAX_LEAF);
    for t in 0..s.trees {
        let (g, h): (Vec<f64>, Vec<f64>) = (0..n)
            .map(|i| {
                let p = 1.0 / (1.0 + (-(score[i] as f64) / scale).exp());
                (p - labels[i] as f64, (p * (1.0 - p)).max(1e-6))
            })
            .unzip();
        let mut nodes = vec![Node::Leaf { v: 0 }];
        let rows: Vec<u32> = (0..n as u32).collect();
        let hist = histograms(binned, &rows, &g, &h);
        let mut leaves = vec![Leaf {
            node: 0,
            depth: 0,
            best: best_split(binned, &hist, s),
            rows,
            hist,
        }];
        while leaves.len() < s.leaves {
            let Some(k) = pick(&leaves) else { break };
            let leaf = leaves.swap_remove(k);
            let (_, f, b) = leaf.best.expect("picked leaves have a split");
            let col = &binned.bins[f];
            let (left, right): (Vec<u32>, Vec<u32>) = leaf
                .rows
                .iter()
                .partition(|&&i| col[i as usize] as usize <= b);
            let small_is_left = left.len() <= right.len();
            let small = histograms(binned, if small_is_left { &left } else { &right }, &g, &h);
            let large: Vec<Hist> = leaf
                .hist
                .iter()
                .zip(&small)
                .map(|(p, c)| {
                    p.iter()
                        .zip(c)
                        .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
                        .collect()
                })
                .collect();
            let (lh, rh) = if small_is_left {
                (small, large)
            } else {
                (large, small)
            };
            let l = nodes.len();
            nodes[leaf.node] = Node::Split {
                f: f as u32,
                t: binned.cuts[f][b],
                l: l as u32,
                r: l as u32 + 1,
            };
            nodes.extend([Node::Leaf { v: 0 }, Node::Leaf { v: 0 }]);
            let depth = leaf.depth + 1;
            for (node, rows, hist) in [(l, left, lh), (l + 1, right, rh)] {
                // A leaf at the format's depth bound is never split.
                let best = if depth < MAX_DEPTH {
                    best_split(binned, &hist, s)
                } else {
                    None
                };
                leaves.push(Leaf {
                    node,
                    depth,
                    best,
                    rows,
                    hist,
                });
            }
        }
        for leaf in &leaves {
            let (gs, hs) = leaf.rows.iter().fold((0.0, 0.0), |(a, b), &i| {
                (a + g[i as usize], b + h[i as usize])
            });
            let v = ((-gs / (hs + s.lambda)) * s.rate * scale).round() as i64;
            let v = v.clamp(-cap, cap);
            nodes[leaf.node] = Node::Leaf { v };
            for &i in &leaf.rows {
                score[i as usize] += v;
            }
        }
        trees.push(nodes);
        progress(t + 1);
    }
    trees
}

/// The leaf with the largest positive gain (the first of equals).
fn pick(leaves: &[Leaf]) -> Option<usize> {
    let mut best: Option<(f64, usize)> = None;
    for (k, l) in leaves.iter().enumerate() {
        if let Some((gain, _, _)) = l.best {
            if best.is_none_or(|(bg, _)| gain > bg) {
                best = Some((gain, k));
            }
        }
    }
    best.map(|(_, k)| k)
}

fn histograms(binned: &Binned, rows: &[u32], g: &[f64], h: &[f64]) -> Vec<Hist> {
    binned
        .bins
        .par_iter()
        .map(|col| {
            let mut hist = vec![[0.0; 3]; MAX_BINS];
            for &i in rows {
                let e = &mut hist[col[i as usize] as usize];
                e[0] += g[i as usize];
                e[1] += h[i as usize];
                e[2] += 1.0;
            }
            hist
        })
        .collect()
}

/// The best split of a leaf: (gain, feature, last bin of the left side).
fn best_split(binned: &Binned, hist: &[Hist], s: &Settings) -> Option<(f64, usize, usize)> {
    let total = hist[0]
        .iter()
        .fold([0.0; 3], |a, e| [a[0] + e[0], a[1] + e[1], a[2] + e[2]]);
    let whole = total[0] * total[0] / (total[1] + s.lambda);
    let mut best: Option<(f64, usize, usize)> = None;
    for (f, hf) in hist.iter().enumerate() {
        let mut left = [0.0; 3];
        for b in 0..binned.cuts[f].len() {
            left = [left[0] + hf[b][0], left[1] + hf[b][1], left[2] + hf[b][2]];
            let right = [total[0] - left[0], total[1] - left[1], total[2] - left[2]];
            if left[2] < s.min_leaf as f64 {
                continue;
            }
            if right[2] < s.min_leaf as f64 {
                break;
            }
            let gain = left[0] * left[0] / (left[1] + s.lambda)
                + right[0] * right[0] / (right[1] + s.lambda)
                - whole;
            if gain > 1e-9 && best.is_none_or(|(bg, _, _)| gain > bg) {
                best = Some((gain, f, b));
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::samples::Samples;

    #[test]
    fn learns_a_threshold_and_an_interaction() {
        // Floor iff x < 300 and y ≥ 50: two splits of two features.
        let mut s = Samples::new(3);
        let mut seed = 5u64;
        for _ in 0..4000 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let x = (seed >> 33) as i32 % 1000;
            let y = (seed >> 13) as i32 % 100;
            s.columns[0].push(x);
            s.columns[1].push(y);
            s.columns[2].push(7);
            s.labels.push(u8::from(x < 300 && y >= 50));
            s.frame.push(0);
        }
        let b = Binned::of(&s);
        let settings = Settings {
            trees: 30,
            leaves: 4,
            min_leaf: 5,
            ..Settings::default()
        };
        let trees = train(&b, &s.labels, &settings, |_| {});
        let again = train(&b, &s.labels, &settings, |_| {});
        assert_eq!(trees, again, "deterministic");
        let predict = |x: i64, y: i64| -> i64 {
            trees
                .iter()
                .map(|nodes| {
                    let mut i = 0;
                    loop {
                        match &nodes[i] {
                            Node::Leaf { v } => return *v,
                            Node::Split { f, t, l, r } => {
                                let v = [x, y, 7][*f as usize];
                                i = if v < *t { *l } else { *r } as usize;
                            }
                        }
                    }
                })
                .sum()
        };
        let mut right = 0;
        for (i, &l) in s.labels.iter().enumerate() {
            let p = predict(s.columns[0][i] as i64, s.columns[1][i] as i64);
            right += usize::from((p >= 0) == (l == 1));
        }
        assert!(right as f64 / s.len() as f64 > 0.99, "{right}");
        // The constant feature is never split on.
        for nodes in &trees {
            for n in nodes {
                if let Node::Split { f, .. } = n {
                    assert_ne!(*f, 2);
                }
            }
        }
    }

    #[test]
    fn no_tree_is_deeper_than_the_format_allows() {
        // One feature whose every cut gains: leaf-wise growth with many
        // leaves would peel one value at a time into a chain.
        let mut s = Samples::new(1);
        for i in 0..3000i32 {
            s.columns[0].push(i % 200);
            s.labels.push(u8::from((i % 200) % 2 == 0));
            s.frame.push(0);
        }
        let b = Binned::of(&s);
        let settings = Settings {
            trees: 2,
            leaves: 200,
            min_leaf: 1,
            ..Settings::default()
        };
        let trees = train(&b, &s.labels, &settings, |_| {});
        let file = crate::learn::model::testing::random_file(
            crate::learn::model::FeatureSpec::of(
                &crate::params::Params::default(),
                vec!["x".into()],
            ),
            1,
            1,
        );
        // The chain reaches the bound (so the bound is what stopped it).
        let depth = |nodes: &[Node]| {
            let mut deepest = 0;
            let mut stack = vec![(0usize, 0u32)];
            while let Some((i, d)) = stack.pop() {
                match &nodes[i] {
                    Node::Leaf { .. } => deepest = deepest.max(d),
                    Node::Split { l, r, .. } => {
                        stack.push((*l as usize, d + 1));
                        stack.push((*r as usize, d + 1));
                    }
                }
            }
            deepest
        };
        assert_eq!(trees.iter().map(|t| depth(t)).max(), Some(MAX_DEPTH));
        let file = crate::learn::model::ModelFile { trees, ..file };
        file.validate().unwrap();
    }
}

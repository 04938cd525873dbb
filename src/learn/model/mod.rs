//! The model file of the learned classifiers: a tree ensemble on the
//! engine's integer feature vector, as JSON, validated on load with an
//! error naming the field, and its flat form for the kernels. The format:
//! docs/SPEC.md, "Learned classifiers".
//!
//! Features are numbered over the vector of `planes` raw planes: `f <
//! planes` is raw plane f, `planes ≤ f < 2·planes` the bottom-relative form
//! of plane f − planes (`learn::relative`), `f = 2·planes` the row position
//! 1024·y / height. A split sends a pixel left when the feature is below
//! its threshold. The score is `bias` plus one leaf of every tree, in
//! units of 1/`scale` log-odds of floor; a pixel is floor when its score is
//! at least `threshold`.
//!
//! The parts: `format` (the file's types, its JSON text and the feature
//! numbering), `validate` (the checks of every field), `testing` (random
//! models for the tests); here the validated model, its flat form and the
//! score it gives a pixel.

use crate::error::{Error, Result};
use crate::twin::tree_score::LEAF;
use std::path::{Path, PathBuf};

mod format;
#[doc(hidden)]
pub mod testing;
mod validate;

pub use format::{
    FeatureKind, FeatureSpec, ModelFile, Node, Provenance, FORMAT, MAX_LEAF, MAX_NODES, MAX_TREES,
    POSITION_RANGE, VERSION,
};

/// A validated model and its flat form.
#[derive(Clone, Debug)]
pub struct Model {
    /// The file's contents.
    pub file: ModelFile,
    /// Where it was read from (`built-in` for the default).
    pub origin: PathBuf,
    /// The kernel's model buffer: roots, then two words a node.
    pub flat: Vec<u32>,
    /// Per flat node: the feature it tests and its threshold (leaves: None).
    pub splits: Vec<Option<(FeatureKind, i64)>>,
}

impl Model {
    /// A validated model from its file's contents; `origin` names it in errors.
    pub fn new(file: ModelFile, origin: &Path) -> Result<Model> {
        let bad = |reason: String| Error::Model {
            path: origin.to_path_buf(),
            reason,
        };
        file.validate().map_err(bad)?;
        let (flat, splits) = flatten(&file);
        Ok(Model {
            file,
            origin: origin.to_path_buf(),
            flat,
            splits,
        })
    }

    /// Parses and validates a model file's text.
    pub fn parse(text: &str, origin: &Path) -> Result<Model> {
        Model::new(ModelFile::from_json(text, origin)?, origin)
    }

    /// Reads a model file (a bounded regular file).
    pub fn load(path: &Path) -> Result<Model> {
        let text = crate::files::read_text(path)?;
        Model::parse(&text, path)
    }

    /// The model as JSON text.
    pub fn to_json(&self) -> String {
        self.file.to_json()
    }

    /// Trees in the model.
    pub fn trees(&self) -> u32 {
        self.file.trees.len() as u32
    }

    /// Nodes of all trees (the flat numbering).
    pub fn nodes(&self) -> u32 {
        self.splits.len() as u32
    }

    /// The score of one pixel from its feature values (raw planes, then
    /// the position) and the flat thresholds, as the kernel computes it.
    pub fn score(&self, thresholds: &[u32], value: impl Fn(FeatureKind) -> u32) -> i64 {
        let trees = self.trees() as usize;
        let mut score = self.file.bias;
        for t in 0..trees {
            let mut node = self.flat[t] as usize;
            loop {
                let (f, next) = (self.flat[trees + 2 * node], self.flat[trees + 2 * node + 1]);
                if f == LEAF {
                    score += next as i32 as i64;
                    break;
                }
                let (kind, _) = self.splits[node].expect("a split");
                node = if value(kind) < thresholds[node] {
                    next as usize
                } else {
                    next as usize + 1
                };
            }
        }
        score
    }
}

/// Numbers every node of every tree so that a split's children are
/// adjacent (breadth first); returns the kernel's buffer and the splits.
fn flatten(file: &ModelFile) -> (Vec<u32>, Vec<Option<(FeatureKind, i64)>>) {
    let trees = file.trees.len();
    let mut roots = Vec::with_capacity(trees);
    let mut words = Vec::new();
    let mut splits = Vec::new();
    for nodes in &file.trees {
        let root = splits.len();
        roots.push(root as u32);
        // Queue of (node in the file, its flat index).
        let mut queue = std::collections::VecDeque::from([(0usize, root)]);
        splits.push(None);
        words.extend([0, 0]);
        while let Some((i, at)) = queue.pop_front() {
            match &nodes[i] {
                Node::Leaf { v } => {
                    words[2 * at] = LEAF;
                    words[2 * at + 1] = *v as i32 as u32;
                }
                Node::Split { f, t, l, r } => {
                    let left = splits.len();
                    splits.extend([None, None]);
                    words.extend([0, 0, 0, 0]);
                    words[2 * at] = *f;
                    words[2 * at + 1] = left as u32;
                    splits[at] = Some((file.kind_of(*f).expect("validated"), *t));
                    queue.push_back((*l as usize, left));
                    queue.push_back((*r as usize, left + 1));
                }
            }
        }
    }
    let mut flat = roots;
    flat.extend(words);
    (flat, splits)
}

#[cfg(test)]
mod tests {
    use super::testing::{random_file, through_json as load, two_feature_spec as spec};
    use super::*;

    #[test]
    fn a_model_round_trips_and_scores_as_its_file_says() {
        for seed in 0..40 {
            let file = random_file(spec(), 5, seed);
            let model = load(&file).unwrap();
            assert_eq!(
                Model::parse(&model.to_json(), Path::new("x")).unwrap().file,
                file
            );
            // The flat walk (the kernels' form) against a walk of the file.
            for q in 0..200u64 {
                let values = [
                    q as u32 * 7919 % 3000,
                    (q as u32).wrapping_mul(2654435761),
                    (q * 5) as u32 % 1024,
                ];
                let thresholds: Vec<u32> = model
                    .splits
                    .iter()
                    .map(|s| s.map_or(0, |(_, t)| t.clamp(0, u32::MAX as i64) as u32))
                    .collect();
                let flat = model.score(&thresholds, |k| match k {
                    FeatureKind::Raw(i) | FeatureKind::Relative(i) => values[i],
                    FeatureKind::Position => values[2],
                });
                let mut by_file = file.bias;
                for nodes in &file.trees {
                    let mut at = 0;
                    loop {
                        match &nodes[at] {
                            Node::Leaf { v } => {
                                by_file += v;
                                break;
                            }
                            Node::Split { f, t, l, r } => {
                                // Planes a, b raw (0, 1) and relative (2, 3); 4 the position.
                                let v = values[match *f {
                                    0 | 1 => *f as usize,
                                    2 | 3 => *f as usize - 2,
                                    _ => 2,
                                }];
                                let t = (*t).clamp(0, u32::MAX as i64);
                                at = if (v as i64) < t { *l } else { *r } as usize;
                            }
                        }
                    }
                }
                assert_eq!(flat, by_file, "seed {seed} q {q}");
            }
        }
    }
}

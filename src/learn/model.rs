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

use crate::cpu::tree_score::{LEAF, MAX_DEPTH, OFFSET};
use crate::error::{Error, Result};
use crate::params::Params;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The `format` word of every model file.
pub const FORMAT: &str = "groundseg-model";
/// The version this build reads and writes.
pub const VERSION: u32 = 1;
/// Largest |leaf value|.
pub const MAX_LEAF: i64 = 1 << 20;
/// Most trees in a model.
pub const MAX_TREES: usize = 1024;
/// Most nodes in one tree.
pub const MAX_NODES: usize = 1 << 16;
/// Largest position feature value + 1.
pub const POSITION_RANGE: i64 = 1024;

/// One node of a tree.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Node {
    /// A split: feature `f` below threshold `t` goes to node `l`, else `r`.
    Split {
        /// The feature.
        f: u32,
        /// The threshold.
        t: i64,
        /// The node of the pixels below it.
        l: u32,
        /// The node of the others.
        r: u32,
    },
    /// A leaf adding `v` to the score.
    Leaf {
        /// Its value, 1/scale log-odds.
        v: i64,
    },
}

/// What the features are: the engine parameters that shape them and the
/// names of the planes, in vector order.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureSpec {
    /// `bins`.
    pub bins: u32,
    /// `window`.
    pub window: u32,
    /// `laws_window`.
    pub laws_window: u32,
    /// `laws_remove_mean`.
    pub laws_remove_mean: bool,
    /// `laws_mean_window`.
    pub laws_mean_window: u32,
    /// `laws_normalise`.
    pub laws_normalise: bool,
    /// The raw planes, in vector order.
    pub planes: Vec<String>,
}

impl FeatureSpec {
    /// The spec of the engine parameters with these plane names.
    pub fn of(params: &Params, planes: Vec<String>) -> FeatureSpec {
        FeatureSpec {
            bins: params.bins,
            window: params.window,
            laws_window: params.laws_window,
            laws_remove_mean: params.laws_remove_mean,
            laws_mean_window: params.laws_mean_window,
            laws_normalise: params.laws_normalise,
            planes,
        }
    }

    /// Why features made under `params` are not these, if they are not.
    pub fn mismatch(&self, params: &Params, planes: &[String]) -> Option<String> {
        let here = FeatureSpec::of(params, planes.to_vec());
        for (field, model, engine) in [
            ("bins", self.bins, here.bins),
            ("window", self.window, here.window),
            ("laws_window", self.laws_window, here.laws_window),
            (
                "laws_mean_window",
                self.laws_mean_window,
                here.laws_mean_window,
            ),
            (
                "laws_remove_mean",
                u32::from(self.laws_remove_mean),
                u32::from(here.laws_remove_mean),
            ),
            (
                "laws_normalise",
                u32::from(self.laws_normalise),
                u32::from(here.laws_normalise),
            ),
        ] {
            if model != engine {
                return Some(format!(
                    "the model was trained with {field} = {model}, the engine's parameters have {engine}"
                ));
            }
        }
        if self.planes != here.planes {
            return Some(format!(
                "the model's {} feature planes are not the engine's {} ({})",
                self.planes.len(),
                here.planes.len(),
                here.planes.join(", ")
            ));
        }
        None
    }
}

/// Where a model came from (free text and counts, for its card).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// The datasets, as given to `train`.
    pub datasets: Vec<String>,
    /// Frames sampled.
    pub frames: usize,
    /// Pixels sampled, floor and obstacle.
    pub samples: [usize; 2],
    /// The trainer's settings in words.
    pub settings: String,
    /// The seed.
    pub seed: u64,
}

/// A model file's contents.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Always `groundseg-model`.
    pub format: String,
    /// The format version (1).
    pub version: u32,
    /// The trainer: `boosted` or `rep-tree`.
    pub kind: String,
    /// The features it reads.
    pub features: FeatureSpec,
    /// Score units per log-odds unit.
    pub scale: u32,
    /// The score before any tree.
    pub bias: i64,
    /// Floor where the score is at least this.
    pub threshold: i64,
    /// The trees; node 0 of each is its root.
    pub trees: Vec<Vec<Node>>,
    /// Where it came from.
    pub provenance: Provenance,
}

/// What a model's feature number reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FeatureKind {
    /// Raw plane k.
    Raw(usize),
    /// Bottom-relative form of plane k.
    Relative(usize),
    /// The row position.
    Position,
}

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

impl ModelFile {
    /// The raw planes of the vector.
    pub fn planes(&self) -> usize {
        self.features.planes.len()
    }

    /// What feature number `f` reads.
    pub fn kind_of(&self, f: u32) -> Option<FeatureKind> {
        let p = self.planes();
        let f = f as usize;
        match f {
            _ if f < p => Some(FeatureKind::Raw(f)),
            _ if f < 2 * p => Some(FeatureKind::Relative(f - p)),
            _ if f == 2 * p => Some(FeatureKind::Position),
            _ => None,
        }
    }

    /// Checks every field; the error names the field.
    pub fn validate(&self) -> std::result::Result<(), String> {
        if self.format != FORMAT {
            return Err(format!("format: `{}`, expected `{FORMAT}`", self.format));
        }
        if self.version != VERSION {
            return Err(format!(
                "version: {} (this build reads version {VERSION})",
                self.version
            ));
        }
        if !["boosted", "rep-tree"].contains(&self.kind.as_str()) {
            return Err(format!("kind: `{}` (boosted or rep-tree)", self.kind));
        }
        if self.planes() == 0 || self.planes() > 1024 {
            return Err(format!(
                "features.planes: {} names (1 to 1024)",
                self.planes()
            ));
        }
        if self.scale == 0 || self.scale > 1 << 16 {
            return Err(format!("scale: {} (1 to 65536)", self.scale));
        }
        if self.trees.is_empty() || self.trees.len() > MAX_TREES {
            return Err(format!("trees: {} (1 to {MAX_TREES})", self.trees.len()));
        }
        // The score's bound: |bias| plus every tree's largest |leaf|.
        let mut bound = self.bias.unsigned_abs();
        for (t, nodes) in self.trees.iter().enumerate() {
            let field = |i: usize| format!("trees[{t}][{i}]");
            if nodes.is_empty() || nodes.len() > MAX_NODES {
                return Err(format!(
                    "trees[{t}]: {} nodes (1 to {MAX_NODES})",
                    nodes.len()
                ));
            }
            let mut seen = vec![false; nodes.len()];
            let mut stack = vec![(0usize, 0u32)];
            let mut top = 0u64;
            while let Some((i, depth)) = stack.pop() {
                if depth > MAX_DEPTH {
                    return Err(format!("{}: deeper than {MAX_DEPTH}", field(i)));
                }
                seen[i] = true;
                match &nodes[i] {
                    Node::Leaf { v } => {
                        if v.unsigned_abs() > MAX_LEAF as u64 {
                            return Err(format!("{}.v: {v} (|v| ≤ {MAX_LEAF})", field(i)));
                        }
                        top = top.max(v.unsigned_abs());
                    }
                    Node::Split { f, t: thr, l, r } => {
                        let range = match self.kind_of(*f) {
                            Some(FeatureKind::Raw(_)) => (0, u32::MAX as i64),
                            Some(FeatureKind::Relative(_)) => (i32::MIN as i64, i32::MAX as i64),
                            Some(FeatureKind::Position) => (0, POSITION_RANGE),
                            None => {
                                return Err(format!(
                                    "{}.f: {f} (0 to {}: raw, relative, position)",
                                    field(i),
                                    2 * self.planes()
                                ))
                            }
                        };
                        if *thr < range.0 || *thr > range.1 {
                            return Err(format!(
                                "{}.t: {thr} (feature {f} takes {} to {})",
                                field(i),
                                range.0,
                                range.1
                            ));
                        }
                        for c in [*l, *r] {
                            let c = c as usize;
                            if c >= nodes.len() || seen[c] || c == 0 {
                                return Err(format!(
                                    "{}: child {c} is not a node of its own (the nodes must form a tree from node 0)",
                                    field(i)
                                ));
                            }
                            if stack.iter().any(|&(s, _)| s == c) {
                                return Err(format!("{}: child {c} has two parents", field(i)));
                            }
                            stack.push((c, depth + 1));
                        }
                    }
                }
            }
            if let Some(i) = seen.iter().position(|&s| !s) {
                return Err(format!("{}: not reached from node 0", field(i)));
            }
            bound += top;
        }
        if bound >= (OFFSET as u64) / 2 {
            return Err(format!(
                "trees: |bias| plus the largest leaf of every tree is {bound}, over the bound 2^29"
            ));
        }
        if self.threshold.unsigned_abs() >= (OFFSET as u64) / 2 {
            return Err(format!(
                "threshold: {} (|threshold| < 2^29)",
                self.threshold
            ));
        }
        Ok(())
    }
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
        let file: ModelFile = serde_json::from_str(text).map_err(|e| Error::Model {
            path: origin.to_path_buf(),
            reason: format!("not a model file: {e}"),
        })?;
        Model::new(file, origin)
    }

    /// Reads a model file (a bounded regular file).
    pub fn load(path: &Path) -> Result<Model> {
        let text = crate::files::read_text(path)?;
        Model::parse(&text, path)
    }

    /// The model as JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string(&self.file).expect("a model serialises") + "\n"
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

/// A random model over `spec` (for tests: every feature kind, thresholds
/// at the ends of their ranges and between, leaves of both signs).
pub fn random_file(spec: FeatureSpec, trees: usize, seed: u64) -> ModelFile {
    let mut s = seed;
    let mut next = move |m: u64| {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 17) % m.max(1)
    };
    let p = spec.planes.len() as u64;
    let trees = (0..trees)
        .map(|_| {
            let mut nodes = vec![Node::Leaf { v: 0 }];
            let mut open = vec![(0usize, 0u32)];
            while let Some((at, depth)) = open.pop() {
                if depth >= 6 || next(4) == 0 {
                    nodes[at] = Node::Leaf {
                        v: next(4001) as i64 - 2000,
                    };
                    continue;
                }
                let f = next(2 * p + 1) as u32;
                let t = match f as u64 {
                    f if f < p => [0, 1, u32::MAX as i64, next(64) as i64, next(2000) as i64]
                        [next(5) as usize],
                    f if f < 2 * p => [
                        i32::MIN as i64,
                        i32::MAX as i64,
                        next(64) as i64 - 32,
                        next(400) as i64 - 200,
                    ][next(4) as usize],
                    _ => [0, POSITION_RANGE, next(1025) as i64][next(3) as usize],
                };
                let l = nodes.len();
                nodes[at] = Node::Split {
                    f,
                    t,
                    l: l as u32,
                    r: l as u32 + 1,
                };
                nodes.extend([Node::Leaf { v: 0 }, Node::Leaf { v: 0 }]);
                open.push((l, depth + 1));
                open.push((l + 1, depth + 1));
            }
            nodes
        })
        .collect();
    ModelFile {
        format: FORMAT.into(),
        version: VERSION,
        kind: "boosted".into(),
        features: spec,
        scale: 1024,
        bias: next(201) as i64 - 100,
        threshold: next(101) as i64 - 50,
        trees,
        provenance: Provenance::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> FeatureSpec {
        FeatureSpec::of(&Params::default(), vec!["a".into(), "b".into()])
    }

    fn load(file: &ModelFile) -> std::result::Result<Model, String> {
        let text = serde_json::to_string(file).unwrap();
        Model::parse(&text, Path::new("m.json")).map_err(|e| e.to_string())
    }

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

    #[test]
    fn bad_files_are_refused_naming_the_field() {
        let good = random_file(spec(), 2, 3);
        let cases: Vec<(Box<dyn Fn(&mut ModelFile)>, &str)> = vec![
            (Box::new(|m| m.format = "x".into()), "format"),
            (Box::new(|m| m.version = 2), "version"),
            (Box::new(|m| m.kind = "forest".into()), "kind"),
            (Box::new(|m| m.scale = 0), "scale"),
            (Box::new(|m| m.trees.clear()), "trees"),
            (
                Box::new(|m| {
                    m.trees[0] = vec![Node::Split {
                        f: 0,
                        t: 1,
                        l: 0,
                        r: 0,
                    }]
                }),
                "trees[0][0]",
            ),
            (
                Box::new(|m| {
                    m.trees[1] = vec![
                        Node::Split {
                            f: 0,
                            t: 1,
                            l: 1,
                            r: 1,
                        },
                        Node::Leaf { v: 1 },
                    ]
                }),
                "trees[1][0]",
            ),
            (
                Box::new(|m| {
                    m.trees[0] = vec![
                        Node::Split {
                            f: 0,
                            t: 1,
                            l: 1,
                            r: 5,
                        },
                        Node::Leaf { v: 1 },
                    ]
                }),
                "trees[0][0]",
            ),
            (
                Box::new(|m| m.trees[0] = vec![Node::Leaf { v: 1 }, Node::Leaf { v: 1 }]),
                "trees[0][1]: not reached",
            ),
            (
                Box::new(|m| m.trees[0] = vec![Node::Leaf { v: MAX_LEAF + 1 }]),
                "trees[0][0].v",
            ),
            (
                Box::new(|m| {
                    m.trees[0] = vec![
                        Node::Split {
                            f: 5,
                            t: 1,
                            l: 1,
                            r: 2,
                        },
                        Node::Leaf { v: 1 },
                        Node::Leaf { v: 1 },
                    ]
                }),
                "trees[0][0].f",
            ),
            (
                Box::new(|m| {
                    m.trees[0] = vec![
                        Node::Split {
                            f: 0,
                            t: -1,
                            l: 1,
                            r: 2,
                        },
                        Node::Leaf { v: 1 },
                        Node::Leaf { v: 1 },
                    ]
                }),
                "trees[0][0].t",
            ),
            (
                Box::new(|m| {
                    m.trees[0] = vec![
                        Node::Split {
                            f: 4,
                            t: 1025,
                            l: 1,
                            r: 2,
                        },
                        Node::Leaf { v: 1 },
                        Node::Leaf { v: 1 },
                    ]
                }),
                "trees[0][0].t",
            ),
            (Box::new(|m| m.bias = 1 << 29), "bound"),
            (Box::new(|m| m.threshold = 1 << 29), "threshold"),
            (Box::new(|m| m.features.planes.clear()), "features.planes"),
        ];
        for (break_it, needle) in cases {
            let mut m = good.clone();
            break_it(&mut m);
            let e = load(&m).unwrap_err();
            assert!(
                e.starts_with("m.json: ") && e.contains(needle),
                "{needle}: {e}"
            );
        }
        // A chain deeper than the bound.
        let mut m = good.clone();
        let mut nodes = Vec::new();
        for d in 0..40u32 {
            nodes.push(Node::Split {
                f: 0,
                t: 1,
                l: 2 * d + 1,
                r: 2 * d + 2,
            });
            nodes.push(Node::Leaf { v: 1 });
        }
        nodes.push(Node::Leaf { v: 1 });
        // Renumber: split d at 2d, its leaf at 2d+1, the next split at 2d+2.
        m.trees[0] = nodes;
        let e = load(&m).unwrap_err();
        assert!(e.contains("deeper than 32"), "{e}");
        // Not JSON, unknown fields, missing fields.
        for text in ["", "{", "[1]", r#"{"format":"groundseg-model"}"#] {
            let e = Model::parse(text, Path::new("m.json"))
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("m.json: not a model file"), "{e}");
        }
        let mut v: serde_json::Value = serde_json::to_value(&good).unwrap();
        v["extra"] = 1.into();
        let e = Model::parse(&v.to_string(), Path::new("m.json"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("extra"), "{e}");
    }
}

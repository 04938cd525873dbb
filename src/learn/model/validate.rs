//! The checks of a model file, every field against its documented range
//! (docs/SPEC.md, "Learned classifiers"): the format word and version, the
//! trainer, the planes and the scale, every tree a tree from node 0 within
//! the depth and node bounds, every split's feature and threshold within
//! its kind's range, every leaf within `MAX_LEAF`, and the score's bound.
//! Each refusal names the field, as `trees[t][i].v`.

use super::format::{
    FeatureKind, ModelFile, Node, FORMAT, MAX_LEAF, MAX_NODES, MAX_TREES, POSITION_RANGE, VERSION,
};
use crate::twin::tree_score::{MAX_DEPTH, OFFSET};

impl ModelFile {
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

#[cfg(test)]
mod tests {
    use super::super::testing::{random_file, through_json as load, two_feature_spec as spec};
    use super::*;

    #[test]
    fn bad_files_are_refused_naming_the_field() {
        let good = random_file(spec(), 2, 3);
        type Break = Box<dyn Fn(&mut ModelFile)>;
        let cases: Vec<(Break, &str)> = vec![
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
    }
}

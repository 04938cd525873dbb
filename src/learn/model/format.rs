//! The model file's format: the serde types of its JSON (every struct
//! refusing unknown fields), reading and writing its text, and what each
//! feature number reads. The checks of the fields are `validate`'s; the
//! format itself: docs/SPEC.md, "Learned classifiers".

use crate::error::{Error, Result};
use crate::params::Params;
use serde::{Deserialize, Serialize};
use std::path::Path;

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

    /// Reads a model file's JSON text, not yet validated (`Model::new`
    /// validates); `origin` names the file in the error.
    pub fn from_json(text: &str, origin: &Path) -> Result<ModelFile> {
        serde_json::from_str(text).map_err(|e| Error::Model {
            path: origin.to_path_buf(),
            reason: format!("not a model file: {e}"),
        })
    }

    /// The file as JSON text: one line and a newline.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a model serialises") + "\n"
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::random_file;
    use super::*;

    #[test]
    fn text_that_is_no_model_file_is_refused_naming_the_file() {
        let good = random_file(
            FeatureSpec::of(&Params::default(), vec!["a".into(), "b".into()]),
            2,
            3,
        );
        let back = ModelFile::from_json(&good.to_json(), Path::new("m.json")).unwrap();
        assert_eq!(back, good);
        assert!(good.to_json().ends_with("}\n") && good.to_json().lines().count() == 1);
        // Not JSON, unknown fields, missing fields.
        for text in ["", "{", "[1]", r#"{"format":"groundseg-model"}"#] {
            let e = ModelFile::from_json(text, Path::new("m.json"))
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("m.json: not a model file"), "{e}");
        }
        let mut v: serde_json::Value = serde_json::to_value(&good).unwrap();
        v["extra"] = 1.into();
        let e = ModelFile::from_json(&v.to_string(), Path::new("m.json"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("extra"), "{e}");
    }

    #[test]
    fn feature_numbers_read_raw_relative_then_position() {
        let file = random_file(
            FeatureSpec::of(&Params::default(), vec!["a".into(), "b".into()]),
            1,
            0,
        );
        let kinds: Vec<Option<FeatureKind>> = (0..6).map(|f| file.kind_of(f)).collect();
        assert_eq!(
            kinds,
            [
                Some(FeatureKind::Raw(0)),
                Some(FeatureKind::Raw(1)),
                Some(FeatureKind::Relative(0)),
                Some(FeatureKind::Relative(1)),
                Some(FeatureKind::Position),
                None
            ]
        );
    }
}

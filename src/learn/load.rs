//! Loading a classifier file whose kind is not known in advance
//! (`--model FILE`): a `cnn` network file or a `learned` tree-ensemble
//! model file, told apart by their `format` field, each then parsed and
//! validated by its own parser.

use super::cnn::{self, Cnn};
use super::model::Model;
use crate::error::Result;
use std::path::Path;

/// A parsed classifier file.
pub enum Classifier {
    /// A `cnn` network file (`format = "groundseg-cnn"`).
    Network(Cnn),
    /// A `learned` tree-ensemble model file (`format = "groundseg-model"`).
    Trees(Model),
}

/// The `format` field of a classifier file's JSON text, if it has one.
fn format_of(text: &str) -> Option<String> {
    let value: serde_json::Value = serde_json::from_str(text).ok()?;
    value.get("format")?.as_str().map(str::to_owned)
}

impl Classifier {
    /// Parses `text` (the contents of `origin`): a network when its format
    /// is the network format, else a model file (whose parser names what
    /// is wrong, a wrong or missing format included).
    pub fn parse(text: &str, origin: &Path) -> Result<Classifier> {
        if format_of(text).as_deref() == Some(cnn::FORMAT) {
            Ok(Classifier::Network(Cnn::parse(text, origin)?))
        } else {
            Ok(Classifier::Trees(Model::parse(text, origin)?))
        }
    }

    /// Reads and parses a classifier file (a bounded regular file).
    pub fn load(path: &Path) -> Result<Classifier> {
        let text = crate::files::read_text(path)?;
        Classifier::parse(&text, path)
    }

    /// The method that runs this classifier: `cnn` or `learned`.
    pub fn method_name(&self) -> &'static str {
        match self {
            Classifier::Network(_) => "cnn",
            Classifier::Trees(_) => "learned",
        }
    }

    /// One line naming what was loaded, e.g. `cnn: network F (3 layers, 812 weights)`.
    pub fn describe(&self, path: &Path) -> String {
        match self {
            Classifier::Network(n) => format!(
                "cnn: network {} ({} layers, {} weights)",
                path.display(),
                n.file.layers.len(),
                n.parameters()
            ),
            Classifier::Trees(m) => format!(
                "learned: model {} ({}, {} trees)",
                path.display(),
                m.file.kind,
                m.trees()
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NETWORK: &str = include_str!("../../fixtures/models/cnn.json");
    const MODEL: &str = include_str!("../../fixtures/models/default.json");

    #[test]
    fn the_format_field_picks_the_parser() {
        let n = Classifier::parse(NETWORK, Path::new("n.json")).unwrap();
        assert_eq!(n.method_name(), "cnn");
        assert!(n
            .describe(Path::new("n.json"))
            .starts_with("cnn: network n.json ("));
        let m = Classifier::parse(MODEL, Path::new("m.json")).unwrap();
        assert_eq!(m.method_name(), "learned");
    }

    #[test]
    fn anything_else_is_refused_by_the_model_parser_naming_the_file() {
        for text in ["", "{}", "[1,2]", "{\"format\": \"other\"}", "not json"] {
            let Err(e) = Classifier::parse(text, Path::new("bad.json")) else {
                panic!("{text:?} was accepted")
            };
            assert!(e.to_string().contains("bad.json"), "{e}");
        }
    }
}

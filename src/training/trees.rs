//! Training the learned classifiers on sampled pixels (`sampling`): the
//! trainers of `learn`, the model file, the figures on the training and
//! held-out samples, and the samples as CSV for the peers. `groundseg
//! train` is this module and `sampling`.

use crate::error::{Error, Result};
use crate::files::{check_not_input, check_writable, make_dir};
use crate::learn::model::{FeatureSpec, Model, ModelFile, Node, Provenance, FORMAT, VERSION};
use crate::learn::samples::{Binned, Samples};
use crate::learn::{boost, rep_tree};
use crate::methods::learned::{vector_names, Learned};
use crate::methods::Method;
use crate::params::Params;
use std::path::Path;

/// Which trainer.
#[derive(Clone, Debug)]
pub enum Trainer {
    /// Histogram gradient boosting.
    Boosted(boost::Settings),
    /// The thesis's REP tree.
    RepTree(rep_tree::Settings),
}

impl Trainer {
    /// The model file's `kind`.
    pub fn kind(&self) -> &'static str {
        match self {
            Trainer::Boosted(_) => "boosted",
            Trainer::RepTree(_) => "rep-tree",
        }
    }

    fn describe(&self) -> String {
        match self {
            Trainer::Boosted(s) => s.describe(),
            Trainer::RepTree(s) => s.describe(),
        }
    }

    /// The steps training reports progress in: a tree each for boosting,
    /// one for the REP tree.
    pub fn steps(&self) -> usize {
        match self {
            Trainer::Boosted(s) => s.trees,
            Trainer::RepTree(_) => 1,
        }
    }

    fn scale(&self) -> u32 {
        match self {
            Trainer::Boosted(s) => s.scale,
            Trainer::RepTree(s) => s.scale,
        }
    }
}

/// The method that computes the feature vector and nothing else of note
/// (one tree of one leaf): what sampling runs.
pub fn feature_method(params: &Params) -> Result<Method> {
    let file = model_file(
        params,
        "boosted",
        1024,
        vec![vec![Node::Leaf { v: 0 }]],
        Provenance::default(),
    );
    let model = Model::new(file, Path::new("features"))?;
    Method::from_recipe(Learned::loaded(model))
}

fn model_file(
    params: &Params,
    kind: &str,
    scale: u32,
    trees: Vec<Vec<Node>>,
    provenance: Provenance,
) -> ModelFile {
    ModelFile {
        format: FORMAT.into(),
        version: VERSION,
        kind: kind.into(),
        features: FeatureSpec::of(params, vector_names(params)),
        scale,
        bias: 0,
        threshold: 0,
        trees,
        provenance,
    }
}

/// Trains a model on samples; `origin` (the file it will be written to)
/// names it in errors.
pub fn train(
    origin: &Path,
    samples: &Samples,
    params: &Params,
    trainer: &Trainer,
    mut provenance: Provenance,
    progress: impl FnMut(usize),
) -> Result<Model> {
    if samples.classes().contains(&0) {
        return Err(Error::param(
            "dataset",
            format!(
                "training needs floor and obstacle pixels; the samples hold {} floor and {} obstacle",
                samples.classes()[0],
                samples.classes()[1]
            ),
        ));
    }
    let binned = Binned::of(samples);
    let trees = match trainer {
        Trainer::Boosted(s) => boost::train(&binned, &samples.labels, s, progress),
        Trainer::RepTree(s) => vec![rep_tree::train(&binned, &samples.labels, s)],
    };
    provenance.settings = trainer.describe();
    provenance.frames = samples.frames.len();
    provenance.samples = samples.classes();
    let file = model_file(params, trainer.kind(), trainer.scale(), trees, provenance);
    Model::new(file, origin)
}

/// Accuracy of a model on samples: (right / all, balanced accuracy).
pub fn sample_accuracy(model: &Model, samples: &Samples) -> (f64, f64) {
    let mut right = [0usize; 2];
    let mut all = [0usize; 2];
    // The samples hold relative features in relative units, so the file's
    // thresholds apply as they are.
    for i in 0..samples.len() {
        let score = score_sample(model, samples, i);
        let class = samples.labels[i] as usize;
        all[class] += 1;
        right[class] += usize::from((score >= model.file.threshold) == (class == 1));
    }
    let acc = (right[0] + right[1]) as f64 / samples.len().max(1) as f64;
    let bal =
        0.5 * (right[0] as f64 / all[0].max(1) as f64 + right[1] as f64 / all[1].max(1) as f64);
    (acc, bal)
}

/// A sample's score, walking the file's trees on its stored values.
fn score_sample(model: &Model, samples: &Samples, i: usize) -> i64 {
    let mut score = model.file.bias;
    for nodes in &model.file.trees {
        let mut at = 0usize;
        loop {
            match &nodes[at] {
                Node::Leaf { v } => {
                    score += v;
                    break;
                }
                Node::Split { f, t, l, r } => {
                    let v = samples.columns[*f as usize][i] as i64;
                    at = if v < *t { *l } else { *r } as usize;
                }
            }
        }
    }
    score
}

/// Writes samples as CSV (a header of feature names, then `label`, `frame`):
/// what the peers (scikit-learn, Weka) read.
pub fn write_csv(samples: &Samples, params: &Params, path: &Path) -> Result<()> {
    use std::fmt::Write;
    let names = vector_names(params);
    let mut header: Vec<String> = names.iter().map(|n| n.replace(' ', "_")).collect();
    header.extend(names.iter().map(|n| format!("rel_{}", n.replace(' ', "_"))));
    header.push("row".into());
    header.push("label".into());
    header.push("frame".into());
    let mut text = header.join(",") + "\n";
    for i in 0..samples.len() {
        for c in &samples.columns {
            let _ = write!(text, "{},", c[i]);
        }
        let _ = writeln!(text, "{},{}", samples.labels[i], samples.frame[i]);
    }
    crate::files::write_text(path, &text)
}

/// Checks the model file to write before any work: a .json name, not one
/// of the `inputs`, writable.
pub fn check_model_out(out: &Path, inputs: &[&Path]) -> Result<()> {
    if out.extension().is_none_or(|e| e != "json") {
        let why = format!("{}: the model file must end in .json", out.display());
        return Err(Error::param("out", why));
    }
    check_not_input("out", out, inputs)?;
    check_writable(out)
}

/// Writes the samples as CSV into `dir` (made if absent) for the peers:
/// train.csv, and test.csv when there are test samples.
pub fn export_csv(dir: &Path, train: &Samples, test: &Samples, params: &Params) -> Result<()> {
    make_dir(dir)?;
    write_csv(train, params, &dir.join("train.csv"))?;
    if !test.is_empty() {
        write_csv(test, params, &dir.join("test.csv"))?;
    }
    Ok(())
}

/// What `groundseg train` reports of a trained model: its size, what it
/// was trained on, and its accuracy on the training and held-out samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// Trees in the model.
    pub trees: u32,
    /// Nodes in the model.
    pub nodes: u32,
    /// Training samples.
    pub samples: usize,
    /// Frames they come from.
    pub frames: usize,
    /// On the training samples: (accuracy, balanced accuracy).
    pub train: (f64, f64),
    /// On the held-out samples, when there are any.
    pub test: Option<(f64, f64)>,
}

impl Fit {
    /// The figures of `model` on its training and held-out samples.
    pub fn of(model: &Model, train: &Samples, test: &Samples) -> Fit {
        Fit {
            trees: model.trees(),
            nodes: model.nodes(),
            samples: train.len(),
            frames: train.frames.len(),
            train: sample_accuracy(model, train),
            test: (!test.is_empty()).then(|| sample_accuracy(model, test)),
        }
    }

    /// The lines printed for the model written to `out`, trained in `seconds`.
    pub fn lines(&self, out: &Path, seconds: f64) -> Vec<String> {
        let mut lines = vec![
            format!(
                "{}: {} trees, {} nodes, trained in {seconds:.1} s on {} samples of {} frames",
                out.display(),
                self.trees,
                self.nodes,
                self.samples,
                self.frames
            ),
            format!(
                "training samples: accuracy {:.3}, balanced {:.3} (seen in training)",
                self.train.0, self.train.1
            ),
        ];
        if let Some((acc, bal)) = self.test {
            lines.push(format!(
                "held-out samples: accuracy {acc:.3}, balanced {bal:.3}"
            ));
        }
        lines
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_model_file_must_be_json_and_not_an_input() {
        let dir = std::env::temp_dir().join(format!("groundseg-trees-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = check_model_out(&dir.join("m.toml"), &[]).unwrap_err();
        assert!(e.to_string().contains("must end in .json"), "{e}");
        let e = check_model_out(&dir.join("m.json"), &[dir.as_path()]).unwrap_err();
        assert!(e.to_string().contains("out"), "{e}");
        check_model_out(&dir.join("m.json"), &[]).unwrap();
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn the_fit_prints_held_out_figures_only_with_held_out_samples() {
        let fit = Fit {
            trees: 5,
            nodes: 57,
            samples: 3100,
            frames: 16,
            train: (0.9924, 0.99),
            test: None,
        };
        let lines = fit.lines(Path::new("m.json"), 0.04);
        assert_eq!(
            lines,
            [
                "m.json: 5 trees, 57 nodes, trained in 0.0 s on 3100 samples of 16 frames",
                "training samples: accuracy 0.992, balanced 0.990 (seen in training)",
            ]
        );
        let fit = Fit {
            test: Some((0.4461, 0.5)),
            ..fit
        };
        let lines = fit.lines(Path::new("m.json"), 1.26);
        assert_eq!(lines[2], "held-out samples: accuracy 0.446, balanced 0.500");
        assert!(lines[0].contains("trained in 1.3 s"), "{}", lines[0]);
    }

    #[test]
    fn the_steps_are_the_trees_or_one() {
        let boosted = Trainer::Boosted(boost::Settings {
            trees: 7,
            ..Default::default()
        });
        assert_eq!(boosted.steps(), 7);
        assert_eq!(Trainer::RepTree(Default::default()).steps(), 1);
    }
}

//! Training the learned classifiers on datasets: labelled pixels sampled
//! from every frame (the engine's feature vector, the bottom-relative
//! forms from the sequence's bottom frames, the row position), the
//! trainers of `learn`, the model file, and the figures on held-out
//! samples. `groundseg train` is this module.
//!
//! Sampling: per labelled frame, up to `per_frame / 2` floor and as many
//! obstacle pixels, drawn uniformly without replacement (all of a class
//! when it has fewer), seeded by the run's seed and the frame's number,
//! so a run is reproducible and the classes are balanced within a frame.

use crate::dataset::Dataset;
use crate::engine::Output;
use crate::error::{Error, Result};
use crate::learn::model::{FeatureSpec, Model, ModelFile, Node, Provenance, FORMAT, VERSION};
use crate::learn::relative::relative;
use crate::learn::samples::{Binned, Samples};
use crate::learn::{boost, rep_tree};
use crate::methods::learned::{plane_quartiles, vector_names, Learned};
use crate::methods::Method;
use crate::params::Params;
use crate::session::{FrontOutcome, Session};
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

fn mix(mut x: u64) -> u64 {
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d049bb133111eb);
    x ^ (x >> 31)
}

/// Up to `k` of `items`, uniformly without replacement, by a seeded shuffle.
fn choose(items: &mut [u32], k: usize, seed: u64) -> &[u32] {
    let k = k.min(items.len());
    let mut s = seed;
    for i in 0..k {
        s = mix(s.wrapping_add(0x9e3779b97f4a7c15));
        let j = i + (s % (items.len() - i) as u64) as usize;
        items.swap(i, j);
    }
    &items[..k]
}

/// Samples the labelled frames of a dataset with `session` (whose one
/// method is `feature_method`). `name` prefixes the frames' names;
/// `progress` gets (done, total). Frames that cannot be loaded are errors
/// naming the file (training on a silently partial set is worse).
pub fn sample_dataset(
    session: &mut Session,
    dataset: &Dataset,
    name: &str,
    per_frame: usize,
    seed: u64,
    mut progress: impl FnMut(usize, usize),
) -> Result<Samples> {
    let params = session.engine().params().clone();
    let method = session.methods()[0];
    let planes = vector_names(&params).len();
    let mut out = Samples::new(2 * planes + 1);
    let total = dataset.frame_count();
    let mut done = 0;
    for seq in &dataset.sequences {
        session.start_sequence();
        for i in 0..seq.frames.len() {
            done += 1;
            let f = seq.load(i)?;
            if let Some(b) = &f.bottom {
                session.observe_bottom(b)?;
            }
            let Some(label) = &f.label else {
                progress(done, total);
                continue;
            };
            let results = match session.front(&f.front, Output::ALL)? {
                FrontOutcome::Segmented(r) => r,
                FrontOutcome::Skipped(_) => {
                    progress(done, total);
                    continue;
                }
            };
            let features = &results[0].segmentation.features;
            let quartiles = (0..planes)
                .map(|k| plane_quartiles(session.reference(), k, &params, method.name()))
                .collect::<Result<Vec<_>>>()?;
            let frame_no = out.frames.len() as u32;
            let seed = mix(seed ^ mix(frame_no as u64 + 1));
            let h = f.front.height;
            let mut picked = Vec::new();
            for (class, value) in [(1u8, 255u8), (0, 0)] {
                let mut of: Vec<u32> = (0..label.len() as u32)
                    .filter(|&q| label[q as usize] == value)
                    .collect();
                let chosen = choose(&mut of, per_frame / 2, seed + class as u64).to_vec();
                picked.extend(chosen.into_iter().map(|q| (q, class)));
            }
            for (q, class) in picked {
                for (k, (_, plane)) in features.iter().take(planes).enumerate() {
                    let v = plane[q as usize];
                    let (a, c) = quartiles[k];
                    out.columns[k].push(v.min(i32::MAX as u32) as i32);
                    let r = relative(v, a, c).clamp(i32::MIN as i64, i32::MAX as i64);
                    out.columns[planes + k].push(r as i32);
                }
                out.columns[2 * planes].push(((q / f.front.width) * 1024 / h) as i32);
                out.labels.push(class);
                out.frame.push(frame_no);
            }
            out.frames.push(format!("{name}/{}/{}", seq.name, f.name));
            progress(done, total);
        }
    }
    Ok(out)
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

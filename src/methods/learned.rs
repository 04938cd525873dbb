//! `learned`: a trained tree ensemble (`learn::model`) on every feature
//! family the engine has with a bottom reference (HSV window histograms
//! and statistics, edgeness, the Laws maps), their bottom-relative forms
//! and the row position. The front plan computes the families' features,
//! gathers them into one per-pixel vector, scores every pixel with the
//! trees (`tree_score`) and masks the score at the model's threshold.
//! The reference data are the trees' thresholds, one word a node: a raw
//! or position threshold as the model holds it, a relative one transformed
//! to raw units from the bottom frames' quartiles (`learn::relative`).
//!
//! The default model is built in (`fixtures/models/default.json`, its card
//! in docs/MODEL.md); `Learned::loaded` makes a method of a model file.

use super::{colour, edges, laws, Recipe, Tunables};
use crate::error::{Error, Result};
use crate::family::Family;
use crate::floor::{quartiles_x4_of_hists, FloorModel, ValueHist};
use crate::fused::{FeaturePass, FusedFeatures, Fusion};
use crate::kernels::Kernel;
use crate::learn::model::{FeatureKind, Model};
use crate::learn::relative::raw_threshold;
use crate::params::Params;
use crate::plan::{Builder, FeatureBuf, RefLayout};
use crate::twin::{gather_planes, tree_score};
use std::path::Path;
use std::sync::OnceLock;

/// The default model's text, built in.
pub const DEFAULT_MODEL: &str = include_str!("../../fixtures/models/default.json");

/// The families the vector holds, in vector order.
pub const FAMILIES: &[Family] = &[Family::Hsv, Family::Edges, Family::Laws];

enum Source {
    BuiltIn(OnceLock<std::result::Result<Model, String>>),
    Loaded(Model),
}

/// A learned method: a name and its model.
pub struct Learned {
    name: &'static str,
    source: Source,
}

/// `learned`, with the built-in default model.
pub static LEARNED: Learned = Learned {
    name: "learned",
    source: Source::BuiltIn(OnceLock::new()),
};

impl Learned {
    /// A method of a loaded model, named `learned:<file stem>`; it lives
    /// as long as the process (methods are `'static` handles).
    pub fn loaded(model: Model) -> &'static Learned {
        let stem = model
            .origin
            .file_stem()
            .map_or("model".into(), |s| s.to_string_lossy().into_owned());
        Box::leak(Box::new(Learned {
            name: Box::leak(format!("learned:{stem}").into_boxed_str()),
            source: Source::Loaded(model),
        }))
    }

    /// Makes `learned` use `model` in place of the built-in one, for the
    /// whole process (`--model`). An error once `learned` has used another
    /// model (the same one again is fine): plans made with one model must
    /// never meet another's data.
    pub fn use_model(model: Model) -> Result<()> {
        let Source::BuiltIn(cell) = &LEARNED.source else {
            unreachable!("LEARNED is built in")
        };
        let origin = model.origin.clone();
        if let Some(Ok(held)) = cell.get() {
            // The same model again (an engine opened per flight): nothing changes.
            if held.file == model.file {
                return Ok(());
            }
        }
        cell.set(Ok(model)).map_err(|_| Error::Model {
            path: origin,
            reason: "the learned method already uses another model in this process".into(),
        })
    }

    /// Its model; an error naming the file when the built-in one is broken.
    pub fn model(&self) -> Result<&Model> {
        match &self.source {
            Source::Loaded(m) => Ok(m),
            Source::BuiltIn(cell) => cell
                .get_or_init(|| {
                    Model::parse(DEFAULT_MODEL, Path::new("built-in default model"))
                        .map_err(|e| e.to_string())
                })
                .as_ref()
                .map_err(|reason| Error::Model {
                    path: "fixtures/models/default.json".into(),
                    reason: reason.clone(),
                }),
        }
    }
}

/// The feature planes of the vector (the channel plane must be written).
fn vector_features(b: &mut Builder, params: &Params) -> Vec<FeatureBuf> {
    let start = b.step_count();
    let hsv = colour::features(b, Family::Hsv, params);
    // The fast CPU path computes the HSV planes in its fused features pass
    // in place of these steps.
    let test = crate::fused::colour::ColourTest::None;
    let Fusion::Colour(pass) = colour::fusion(Family::Hsv, params, &hsv, test, 0, Vec::new())
    else {
        unreachable!("a colour fusion")
    };
    let colour_steps = start..b.step_count();
    let mut all = hsv.features;
    all.push(edges::features(b, params));
    // And the Laws maps in its fused Laws pass.
    let start = b.step_count();
    let maps = laws::features(b, params);
    b.fuse(Fusion::Features(vec![
        FusedFeatures {
            pass: FeaturePass::Colour(pass),
            steps: colour_steps,
        },
        FusedFeatures {
            pass: FeaturePass::Laws(laws::fusion(params, maps.buf, None)),
            steps: start..b.step_count(),
        },
    ]));
    all.push(maps);
    all
}

/// Words of the feature vector of one band at most: 2^24 (64 MiB, half the
/// smallest storage-binding limit an adapter may have).
pub const VECTOR_WORDS: u32 = 1 << 24;

/// Rows of a band: as many as fit `VECTOR_WORDS` (at least one).
pub fn band_rows(planes: u32, width: u32) -> u32 {
    (VECTOR_WORDS / (planes * width).max(1)).max(1)
}

/// The names of the vector's planes under `params`, in vector order.
pub fn vector_names(params: &Params) -> Vec<String> {
    let mut b = Builder::new(8, 8, RefLayout::new(0, 0)).expect("8x8 is a legal size");
    b.colour(false);
    vector_features(&mut b, params)
        .into_iter()
        .flat_map(|f| f.names)
        .collect()
}

/// Plane k of the vector as (family, its index among the family's planes).
pub fn plane_source(k: usize, params: &Params) -> (Family, usize) {
    let hsv = colour::feature_count(params) as usize;
    match k {
        _ if k < hsv => (Family::Hsv, k),
        _ if k == hsv => (Family::Edges, 0),
        _ => (Family::Laws, k - hsv - 1),
    }
}

/// Quartiles×4 of vector plane k over the reference's bottom frames.
pub fn plane_quartiles(
    reference: &FloorModel,
    k: usize,
    params: &Params,
    method: &str,
) -> Result<(i64, i64)> {
    let (family, index) = plane_source(k, params);
    let frames = reference.frames(family, method)?;
    let hists: Vec<&ValueHist> = frames.iter().map(|f| &f.features[index]).collect();
    Ok(quartiles_x4_of_hists(&hists))
}

impl Recipe for Learned {
    fn name(&self) -> &'static str {
        self.name
    }

    fn families(&self) -> &'static [Family] {
        FAMILIES
    }

    /// No fences; one threshold word per node of the model.
    fn layout(&self, _params: &Params) -> RefLayout {
        RefLayout::new(0, self.model().map_or(0, Model::nodes)).with_rows()
    }

    fn build(&self, b: &mut Builder, params: &Params) -> (Vec<FeatureBuf>, Vec<FeatureBuf>) {
        let (width, height) = (b.width, b.height);
        b.colour(false);
        let features = vector_features(b, params);
        let planes: u32 = features.iter().map(|f| f.planes).sum();
        let (flat, trees, bias, threshold) = match self.model() {
            Ok(m) => (m.flat.clone(), m.trees(), m.file.bias, m.file.threshold),
            // A broken built-in model: no trees (refdata reports the error
            // before any frame is segmented).
            Err(_) => (vec![0], 0, 0, 0),
        };
        let model = b.static_buffer("model", flat);
        let count = b.count();
        let refdata = b.refdata;
        // The vector holds one band of rows at a time, so that it stays
        // under every adapter's storage-binding limit: gather a band's
        // planes, score the band, go on to the next.
        let band_rows = band_rows(planes, width).min(height);
        let vector = b.buffer("feature vector", (planes * band_rows * width) as usize);
        for row0 in (0..height).step_by(band_rows as usize) {
            let rows = band_rows.min(height - row0);
            let (first, band) = (row0 * width, rows * width);
            let mut dst_plane = 0;
            for f in &features {
                let p = gather_planes::Params {
                    n: band,
                    width,
                    height,
                    pairs: width.div_ceil(2),
                    planes: f.planes,
                    packed: u32::from(f.packed),
                    dst_plane,
                    first,
                };
                let label = format!("gather rows {row0}..: {}", b.name(f.buf));
                b.step(Kernel::GatherPlanes, &p, &[f.buf, vector], label);
                dst_plane += f.planes;
            }
            let p = tree_score::Params {
                n: band,
                width,
                rows_at: b
                    .layout
                    .rows
                    .expect("the learned layout has the rows' words"),
                planes,
                trees,
                thr_base: b.layout.q_base,
                bias: bias as i32 as u32,
                first,
            };
            let label = format!("tree score rows {row0}..{}", row0 + rows);
            b.step(
                Kernel::TreeScore,
                &p,
                &[vector, model, refdata, count],
                label,
            );
        }
        b.mask_of_count((tree_score::OFFSET as i64 - threshold) as u32);
        (features, Vec::new())
    }

    fn tunables(&self, _params: &Params) -> Tunables {
        Tunables::trained(|_| {
            "nothing to tune here: the threshold is the model's (groundseg train)".into()
        })
    }

    fn refdata(
        &self,
        reference: &FloorModel,
        params: &Params,
        layout: &RefLayout,
        data: &mut [u32],
    ) -> Result<()> {
        let model = self.model()?;
        if let Some(why) = model.file.features.mismatch(params, &vector_names(params)) {
            return Err(Error::Model {
                path: model.origin.clone(),
                reason: why,
            });
        }
        let mut quartiles: Vec<Option<(i64, i64)>> = vec![None; model.file.planes()];
        for (node, split) in model.splits.iter().enumerate() {
            let Some((kind, t)) = *split else { continue };
            data[layout.q_base as usize + node] = match kind {
                FeatureKind::Raw(_) | FeatureKind::Position => t as u32,
                FeatureKind::Relative(k) => {
                    if quartiles[k].is_none() {
                        quartiles[k] = Some(plane_quartiles(reference, k, params, self.name)?);
                    }
                    let (a, c) = quartiles[k].expect("just set");
                    raw_threshold(t, a, c)
                }
            };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::fused::trees::score;
    use crate::learn::model::testing::random_file;
    use crate::learn::model::{FeatureKind, FeatureSpec, Model};
    use crate::params::Params as EngineParams;
    use crate::twin::tree_score::Params;

    #[test]
    fn the_fast_scoring_equals_the_twin_on_random_models() {
        for seed in 0..30u64 {
            let planes: Vec<String> = (0..5).map(|k| format!("p{k}")).collect();
            let file = random_file(FeatureSpec::of(&EngineParams::default(), planes), 7, seed);
            let model = Model::new(file, std::path::Path::new("r")).unwrap();
            let (width, height) = (37 + seed as u32 % 5, 23);
            // A band: the rows from row0 on.
            let row0 = seed as u32 % 3;
            let n = width * (height - row0);
            let mut s = seed;
            let vector: Vec<u32> = (0..5 * n)
                .map(|_| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    [0, 1, u32::MAX, (s >> 40) as u32 % 2000, (s >> 20) as u32]
                        [(s >> 61) as usize % 5]
                })
                .collect();
            let mut refdata: Vec<u32> = model
                .splits
                .iter()
                .map(|sp| match sp {
                    Some((FeatureKind::Relative(_), t)) => (*t).clamp(0, 3000) as u32,
                    Some((_, t)) => *t as u32,
                    None => 0,
                })
                .collect();
            // The plan's rows as rows 0.. or a band's further down a taller frame.
            let rows_at = refdata.len() as u32;
            refdata.extend([seed as u32 % 7, height + seed as u32 % 11]);
            let p = Params {
                n,
                width,
                rows_at,
                planes: 5,
                trees: model.trees(),
                thr_base: 0,
                bias: model.file.bias as i32 as u32,
                first: row0 * width,
            };
            let mut a = vec![7u32; (width * height) as usize];
            let mut b = a.clone();
            crate::twin::tree_score::run(&p, &vector, &model.flat, &refdata, &mut a);
            score(&p, &vector, &model.flat, &refdata, &mut b);
            assert_eq!(a, b, "seed {seed}: quick");
            let mut c = vec![7u32; (width * height) as usize];
            crate::fused::trees::score_walk(&p, &vector, &model.flat, &refdata, &mut c);
            assert_eq!(a, c, "seed {seed}: walks");
        }
    }

    #[test]
    fn the_fast_gathering_equals_the_twin_on_every_band() {
        use crate::fused::trees::gather;
        use crate::twin::gather_planes::{run, Params as G};
        let (w, h) = (7u32, 5u32);
        let pairs = w.div_ceil(2);
        let packed: Vec<u32> = (0..3 * h * pairs).map(|i| i * 65537 + 1).collect();
        let plain: Vec<u32> = (0..3 * h * w).map(|i| i * 7919).collect();
        for (features, is_packed) in [(&packed, 1), (&plain, 0)] {
            for first_row in 0..h {
                for dst_plane in [0, 2] {
                    let n = (h - first_row).min(3) * w;
                    let p = G {
                        n,
                        width: w,
                        height: h,
                        pairs,
                        planes: 3,
                        packed: is_packed,
                        dst_plane,
                        first: first_row * w,
                    };
                    let mut a = vec![9u32; (5 * n) as usize];
                    let mut b = a.clone();
                    run(&p, features, &mut a);
                    gather(&p, features, &mut b);
                    assert_eq!(a, b, "packed {is_packed} row {first_row} plane {dst_plane}");
                }
            }
        }
    }
}

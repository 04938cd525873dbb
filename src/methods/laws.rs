//! The Laws family: the 16 responses of the 5x5 Laws kernels (local mean
//! optionally removed), their window energies and the 9 rotation-invariant
//! maps (docs/SPEC.md, stage 4); and its two methods over the maps chosen
//! by `laws_maps` (the others are never outliers): the bottom quartile
//! fences (`laws-outlier`) or the bottom mean energy ± `distance.laws`
//! of it (`laws-distance`).

use super::{Recipe, Tunables, OPEN};
use crate::error::Result;
use crate::family::Family;
use crate::floor::{ceil_div, clamp_u32, FloorModel};
use crate::fused::laws::LawsSpec;
use crate::fused::{Fusion, LawsFusion};
use crate::kernels::Kernel;
use crate::params::{to_q16, Params};
use crate::plan::{BufId, Builder, FeatureBuf, RefLayout};
use crate::twin::{box_columns, laws_combine, laws_filter};

/// The 9 Laws maps (the channel plane must be written).
pub fn features(b: &mut Builder, params: &Params) -> FeatureBuf {
    energy_columns(b, params).maps
}

/// The Laws stage's buffers a fused GPU list starts from.
pub struct LawsStage {
    /// The 9 maps.
    pub maps: FeatureBuf,
    /// The 16 planes of the energies' column sums.
    pub columns: BufId,
}

/// The Laws stage, with where its column sums are.
fn energy_columns(b: &mut Builder, params: &Params) -> LawsStage {
    let (n, width, height) = (b.n, b.width, b.height);
    let local = b.buffer("local sum", n as usize);
    let scratch = b.buffer("box columns", 16 * n as usize);
    let channels = b.channels;
    if params.laws_remove_mean {
        let single = b.buffer("box columns (grey)", n as usize);
        b.box_sum(
            "local mean",
            channels,
            (1, 2, 24, 255),
            box_columns::OP_VALUE,
            1,
            params.laws_mean_window,
            single,
            local,
            0,
        );
    }
    let responses = b.buffer("laws responses", 16 * n as usize);
    let segments = height.div_ceil(laws_filter::ROWS);
    let pf = laws_filter::Params {
        n: width * segments,
        width,
        height,
        remove_mean: u32::from(params.laws_remove_mean),
        mean_area: params.laws_mean_window * params.laws_mean_window,
        seg_rows: laws_filter::ROWS,
        segments,
        ..Default::default()
    };
    b.step(
        Kernel::LawsFilter,
        &pf,
        &[channels, local, responses],
        "laws filter",
    );
    let energy = b.buffer("laws energy", 16 * n as usize);
    b.box_sum(
        "laws energy",
        responses,
        (0, 1, 0, u32::MAX),
        box_columns::OP_VALUE,
        16,
        params.laws_window,
        scratch,
        energy,
        0,
    );
    let maps = b.buffer("laws maps", 9 * n as usize);
    let pm = laws_combine::Params {
        n,
        normalise: u32::from(params.laws_normalise),
        ..Default::default()
    };
    b.step(Kernel::LawsCombine, &pm, &[energy, maps], "laws combine");
    LawsStage {
        maps: FeatureBuf {
            buf: maps,
            planes: 9,
            packed: false,
            names: laws_combine::MAP_NAMES
                .iter()
                .map(|s| s.to_string())
                .collect(),
        },
        columns: scratch,
    }
}

/// The fused form of the Laws stage writing `maps` (with its tests on a
/// front plan, `max_outliers` Some).
pub fn fusion(params: &Params, maps: BufId, max_outliers: Option<u32>) -> LawsFusion {
    LawsFusion {
        spec: LawsSpec {
            remove_mean: params.laws_remove_mean,
            mean_window: params.laws_mean_window,
            window: params.laws_window,
            normalise: params.laws_normalise,
        },
        maps,
        max_outliers,
    }
}

/// `laws-outlier` (`distance` false) and `laws-distance` (true).
pub struct Laws {
    name: &'static str,
    distance: bool,
}

/// `laws-outlier`.
pub static LAWS_OUTLIER: Laws = Laws {
    name: "laws-outlier",
    distance: false,
};

/// `laws-distance`.
pub static LAWS_DISTANCE: Laws = Laws {
    name: "laws-distance",
    distance: true,
};

impl Recipe for Laws {
    fn name(&self) -> &'static str {
        self.name
    }

    fn families(&self) -> &'static [Family] {
        &[Family::Laws]
    }

    fn layout(&self, _params: &Params) -> RefLayout {
        RefLayout::new(9, 0)
    }

    fn build(&self, b: &mut Builder, params: &Params) -> (Vec<FeatureBuf>, Vec<FeatureBuf>) {
        b.colour(false);
        let stage = energy_columns(b, params);
        let f = vec![stage.maps];
        let max = if self.distance {
            0
        } else {
            params.max_outliers.laws
        };
        b.count_and_mask(&f, max);
        b.fused_laws_outliers(stage.columns, params.laws_window, params.laws_normalise);
        b.fuse(Fusion::Laws(fusion(params, f[0].buf, Some(max))));
        (f.clone(), f)
    }

    fn tunables(&self, _params: &Params) -> Tunables {
        if self.distance {
            Tunables::Grid {
                axes: vec![vec![0.1, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0, 1.5, 2.0, 3.0]],
                set: |p, t| p.distance.laws = t[0],
                describe: |t| format!("threshold {:.2}", t[0]),
            }
        } else {
            Tunables::Counts {
                family: Family::Laws,
                most: 9,
            }
        }
    }

    fn refdata(
        &self,
        reference: &FloorModel,
        params: &Params,
        _layout: &RefLayout,
        data: &mut [u32],
    ) -> Result<()> {
        let mut fences = if self.distance {
            // |E − μ| ≤ t·μ with μ = ΣE_b / ΣN_b, the bottom's mean energy.
            let q = reference.frames(Family::Laws, self.name)?;
            let n: i128 = q.iter().map(|f| f.pixels as i128).sum();
            let t = to_q16(params.distance.laws) as i128;
            (0..9)
                .map(|k| {
                    let s: i128 = q.iter().map(|f| f.map_sums[k] as i128).sum();
                    let lo = ceil_div(s * (65536 - t), 65536 * n);
                    let hi = (s * (65536 + t)).div_euclid(65536 * n);
                    [clamp_u32(lo), clamp_u32(hi)]
                })
                .collect()
        } else {
            reference.fences(Family::Laws, params, self.name)?
        };
        for (k, f) in fences.iter_mut().enumerate() {
            if !params.laws_selected(k) {
                *f = OPEN;
            }
        }
        super::write_fences(data, &fences);
        Ok(())
    }
}

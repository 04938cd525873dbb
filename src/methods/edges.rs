//! The edges family: edgeness, the fraction of a window's Sobel magnitudes
//! at or above the bottom frames' mean magnitude (docs/SPEC.md, stage 3);
//! and its two methods, which both test the one feature against an
//! interval: the bottom quartile fences (`edges-outlier`) or the bottom
//! edge fraction plus or minus `distance.edges` (`edges-distance`).

use super::{Recipe, Tunables};
use crate::error::Result;
use crate::family::Family;
use crate::floor::{ceil_div, clamp_u32, FloorModel};
use crate::fused::edges::EdgesSpec;
use crate::fused::{EdgesFusion, Fusion};
use crate::kernels::Kernel;
use crate::params::{to_q16, Params};
use crate::plan::{BufId, Builder, FeatureBuf, RefLayout};
use crate::twin::{box_columns, sobel};

/// The fused form of an edges plan (front or bottom): the edgeness in
/// `edgeness`, floor where at most `max_outliers` tests fail, the edge
/// threshold at refdata word `thr_index`.
pub fn fusion(params: &Params, edgeness: BufId, max_outliers: u32, thr_index: u32) -> Fusion {
    Fusion::Edges(EdgesFusion {
        spec: EdgesSpec {
            window: params.window,
        },
        edgeness,
        max_outliers,
        thr_index,
    })
}

/// The edgeness feature (the channel plane must be written). The Sobel
/// magnitudes are kept as the plan's gradient; the threshold is the
/// refdata's edge-threshold word.
pub fn features(b: &mut Builder, params: &Params) -> FeatureBuf {
    let (n, width, height) = (b.n, b.width, b.height);
    let grad = b.buffer("gradient", n as usize);
    let p = sobel::Params {
        n,
        width,
        height,
        ..Default::default()
    };
    let channels = b.channels;
    b.step(Kernel::Sobel, &p, &[channels, grad], "sobel");
    b.gradient = Some(grad);
    let scratch = b.buffer("box columns", n as usize);
    let edgeness = b.buffer("edgeness", n as usize);
    b.box_sum(
        "edgeness",
        grad,
        (0, 1, 0, u32::MAX),
        box_columns::OP_AT_LEAST,
        1,
        params.window,
        scratch,
        edgeness,
        0,
    );
    FeatureBuf {
        buf: edgeness,
        planes: 1,
        packed: false,
        names: vec!["edgeness".into()],
    }
}

/// `edges-outlier` (`distance` false) and `edges-distance` (true).
pub struct Edges {
    name: &'static str,
    distance: bool,
}

/// `edges-outlier`: obstacle where the edgeness is outside the bottom fences.
pub static EDGES_OUTLIER: Edges = Edges {
    name: "edges-outlier",
    distance: false,
};

/// `edges-distance`: obstacle where |edgeness − bottom edge fraction| > t.
pub static EDGES_DISTANCE: Edges = Edges {
    name: "edges-distance",
    distance: true,
};

impl Recipe for Edges {
    fn name(&self) -> &'static str {
        self.name
    }

    fn families(&self) -> &'static [Family] {
        &[Family::Edges]
    }

    fn layout(&self, _params: &Params) -> RefLayout {
        RefLayout::new(1, 0)
    }

    fn build(&self, b: &mut Builder, params: &Params) -> (Vec<FeatureBuf>, Vec<FeatureBuf>) {
        b.colour(false);
        let f = vec![features(b, params)];
        let max = if self.distance {
            0
        } else {
            params.max_outliers.edges
        };
        b.count_and_mask(&f, max);
        b.fuse(fusion(params, f[0].buf, max, b.layout.thr_index));
        (f.clone(), f)
    }

    fn tunables(&self, _params: &Params) -> Tunables {
        if self.distance {
            Tunables::Grid {
                axes: vec![(1..=12).map(|k| k as f64 * 0.05).collect()],
                set: |p, t| p.distance.edges = t[0],
                describe: |t| format!("threshold {:.2}", t[0]),
            }
        } else {
            Tunables::Counts {
                family: Family::Edges,
                most: 1,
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
        let fences = if self.distance {
            // The edge fraction ΣEdge/ΣN of the bottom frames ± t, on the window count.
            let q = reference.frames(Family::Edges, self.name)?;
            let n: i128 = q.iter().map(|f| f.pixels as i128).sum();
            let e: i128 = q.iter().map(|f| f.edge_pixels as i128).sum();
            let t = to_q16(params.distance.edges) as i128;
            let area = (params.window * params.window) as i128;
            let lo = ceil_div(area * (e * 65536 - t * n), 65536 * n);
            let hi = (area * (e * 65536 + t * n)).div_euclid(65536 * n);
            vec![[clamp_u32(lo), clamp_u32(hi)]]
        } else {
            reference.fences(Family::Edges, params, self.name)?
        };
        super::write_fences(data, &fences);
        Ok(())
    }
}

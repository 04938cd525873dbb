//! The colour families (HSV, RGB): per channel, the window histogram of
//! `bins` bins and the window's mean, standard deviation and entropy
//! (docs/SPEC.md, stage 2); and their two methods. `*-outlier` counts the
//! features outside the bottom frames' quartile fences; `*-distance` tests
//! the L1 distance of each channel's window histogram to the bottom
//! frames' whole-image histogram.

use super::{Recipe, Tunables};
use crate::error::Result;
use crate::family::Family;
use crate::fixed::nlogn_table;
use crate::floor::FloorModel;
use crate::fused::colour::{ColourSpec, ColourTest};
use crate::fused::{ColourFusion, Fusion};
use crate::kernels::Kernel;
use crate::params::{to_q16, Params, WINDOW_RANGE};
use crate::plan::{BufId, Builder, FeatureBuf, RefLayout};
use crate::twin::{box_columns, window_stats};

/// A colour family's feature buffers.
pub struct ColourFeatures {
    /// Per channel: the histogram planes, then mean, std and entropy.
    pub features: Vec<FeatureBuf>,
    /// Per channel: the window histogram buffer.
    pub hists: Vec<BufId>,
    /// Per channel: the statistics buffer (mean, std, entropy).
    pub stats: Vec<BufId>,
    /// The n·log2 n table.
    pub nlogn: BufId,
}

/// The features of a colour family (the channel plane must be written).
pub fn features(b: &mut Builder, family: Family, params: &Params) -> ColourFeatures {
    let (n, width, height) = (b.n, b.width, b.height);
    let (bins, window) = (params.bins, params.window);
    let area = window * window;
    let nlogn = b.static_buffer("nlogn", nlogn_table(WINDOW_RANGE.1 * WINDOW_RANGE.1));
    let hist_words = b.hist_words(bins);
    let columns = b.buffer("hist columns", hist_words);
    let box_scratch = b.buffer("box columns", 2 * n as usize);
    let sums = b.buffer("window sums", 2 * n as usize);
    let mut out = ColourFeatures {
        features: Vec::new(),
        hists: Vec::new(),
        stats: Vec::new(),
        nlogn,
    };
    for &(channel, range, cname) in family.channels() {
        let hist = b.buffer(format!("{cname} hist"), hist_words);
        let stats = b.buffer(format!("{cname} stats"), 3 * n as usize);
        b.window_hist(cname, (channel, range), bins, window, columns, hist);
        let field = (channel / 4, 2, 8 * (channel % 4), 255);
        // Sums of v into plane 0 and of v*v into plane 1 of `sums`.
        let channels = b.channels;
        for (what, op, base) in [
            ("sum", box_columns::OP_VALUE, 0),
            ("square sum", box_columns::OP_SQUARE, n),
        ] {
            let label = format!("{cname} {what}");
            b.box_sum(
                &label,
                channels,
                field,
                op,
                1,
                window,
                box_scratch,
                sums,
                base,
            );
        }
        let ps = window_stats::Params {
            n,
            width,
            pairs: width.div_ceil(2),
            bins,
            area,
            sum_base: 0,
            sq_base: n,
            height,
        };
        b.step(
            Kernel::WindowStats,
            &ps,
            &[hist, sums, nlogn, stats],
            format!("{cname}: window stats"),
        );
        out.features.push(Builder::hist_feature(cname, hist, bins));
        out.features.push(FeatureBuf {
            buf: stats,
            planes: 3,
            packed: false,
            names: ["mean", "std", "entropy"]
                .iter()
                .map(|s| format!("{cname} {s}"))
                .collect(),
        });
        out.hists.push(hist);
        out.stats.push(stats);
    }
    out
}

/// Each channel's index into the channel plane and its range, in fence order.
fn channel_ranges(family: Family) -> Vec<(u32, u32)> {
    family.channels().iter().map(|&(c, r, _)| (c, r)).collect()
}

/// The fused form of a colour plan (`fused::colour`): the same features
/// and test in one pass.
pub fn fusion(
    family: Family,
    params: &Params,
    cf: &ColourFeatures,
    test: ColourTest,
    max_outliers: u32,
    distances: Vec<BufId>,
) -> Fusion {
    Fusion::Colour(ColourFusion {
        spec: ColourSpec {
            channels: channel_ranges(family),
            bins: params.bins,
            window: params.window,
            test,
            blur: false,
        },
        max_outliers,
        hists: cf.hists.clone(),
        stats: cf.stats.clone(),
        distances,
    })
}

/// Features per colour family: per channel, the bins and three statistics.
pub fn feature_count(params: &Params) -> u32 {
    3 * (params.bins + 3)
}

/// `hsv-outlier` and `rgb-outlier`: obstacle where more than
/// `max_outliers.<family>` of the family's features are outside their fences.
pub struct ColourOutlier {
    name: &'static str,
    family: &'static [Family],
}

/// `hsv-outlier`.
pub static HSV_OUTLIER: ColourOutlier = ColourOutlier {
    name: "hsv-outlier",
    family: &[Family::Hsv],
};

/// `rgb-outlier`.
pub static RGB_OUTLIER: ColourOutlier = ColourOutlier {
    name: "rgb-outlier",
    family: &[Family::Rgb],
};

impl Recipe for ColourOutlier {
    fn name(&self) -> &'static str {
        self.name
    }

    fn families(&self) -> &'static [Family] {
        self.family
    }

    fn layout(&self, params: &Params) -> RefLayout {
        RefLayout::new(feature_count(params), 0)
    }

    fn build(&self, b: &mut Builder, params: &Params) -> (Vec<FeatureBuf>, Vec<FeatureBuf>) {
        let family = self.family[0];
        b.colour(false);
        let cf = features(b, family, params);
        let max = params.max_outliers.of(family);
        b.count_and_mask(&cf.features, max);
        b.fused_colour_outliers(
            &channel_ranges(family),
            params.bins,
            params.window,
            cf.nlogn,
            None,
        );
        b.fuse(fusion(
            family,
            params,
            &cf,
            ColourTest::Outlier,
            max,
            Vec::new(),
        ));
        (cf.features.clone(), cf.features)
    }

    fn tunables(&self, params: &Params) -> Tunables {
        Tunables::Counts {
            family: self.family[0],
            most: feature_count(params),
        }
    }

    fn refdata(
        &self,
        reference: &FloorModel,
        params: &Params,
        _layout: &RefLayout,
        data: &mut [u32],
    ) -> Result<()> {
        let fences = reference.fences(self.family[0], params, self.name)?;
        super::write_fences(data, &fences);
        Ok(())
    }
}

/// `hsv-distance` and `rgb-distance`: floor where, for every channel, the
/// L1 distance of the window histogram to the bottom histogram is at most
/// the channel's threshold (`distance.<family>`).
pub struct ColourDistance {
    name: &'static str,
    family: &'static [Family],
}

/// `hsv-distance`.
pub static HSV_DISTANCE: ColourDistance = ColourDistance {
    name: "hsv-distance",
    family: &[Family::Hsv],
};

/// `rgb-distance`.
pub static RGB_DISTANCE: ColourDistance = ColourDistance {
    name: "rgb-distance",
    family: &[Family::Rgb],
};

impl ColourDistance {
    fn thresholds(&self, params: &Params) -> [f64; 3] {
        match self.family[0] {
            Family::Hsv => params.distance.hsv,
            _ => params.distance.rgb,
        }
    }
}

impl Recipe for ColourDistance {
    fn name(&self) -> &'static str {
        self.name
    }

    fn families(&self) -> &'static [Family] {
        self.family
    }

    /// Three fences (one a channel), then the bottom histograms q_b, 3·B words.
    fn layout(&self, params: &Params) -> RefLayout {
        RefLayout::new(3, 3 * params.bins)
    }

    fn build(&self, b: &mut Builder, params: &Params) -> (Vec<FeatureBuf>, Vec<FeatureBuf>) {
        let family = self.family[0];
        b.colour(false);
        let cf = features(b, family, params);
        let (bins, area) = (params.bins, params.window * params.window);
        let q_base = b.layout.q_base;
        let tested: Vec<FeatureBuf> = cf
            .hists
            .iter()
            .zip(family.channels())
            .enumerate()
            .map(|(k, (&hist, c))| b.hist_distance(c.2, hist, bins, area, q_base + k as u32 * bins))
            .collect();
        b.count_and_mask(&tested, 0);
        let channels = channel_ranges(family);
        b.fused_colour_outliers(&channels, bins, params.window, cf.nlogn, Some(q_base));
        let distances = tested.iter().map(|t| t.buf).collect();
        b.fuse(fusion(
            family,
            params,
            &cf,
            ColourTest::Distance { q_base },
            0,
            distances,
        ));
        (cf.features, tested)
    }

    fn tunables(&self, params: &Params) -> Tunables {
        let family = self.family[0];
        let set: fn(&mut Params, &[f64]) = match family {
            Family::Hsv => |p, t| p.distance.hsv = [t[0], t[1], t[2]],
            _ => |p, t| p.distance.rgb = [t[0], t[1], t[2]],
        };
        Tunables::Distances {
            planes: family
                .channels()
                .iter()
                .map(|c| format!("{} distance", c.2))
                .collect(),
            start: self.thresholds(params).to_vec(),
            any: false,
            set,
        }
    }

    fn refdata(
        &self,
        reference: &FloorModel,
        params: &Params,
        layout: &RefLayout,
        data: &mut [u32],
    ) -> Result<()> {
        let q = reference.frames(self.family[0], self.name)?;
        let pixels: u128 = q.iter().map(|f| f.pixels as u128).sum();
        let area = (params.window * params.window) as u64;
        let bins = params.bins as usize;
        let mut fences = Vec::new();
        for (c, &tc) in self.thresholds(params).iter().enumerate() {
            fences.push([0, (to_q16(tc) * area) as u32]);
            for bin in 0..bins {
                let y: u128 = q.iter().map(|f| f.whole_hist[c][bin] as u128).sum();
                data[layout.q_base as usize + c * bins + bin] =
                    ((y * 65536 + pixels / 2) / pixels) as u32;
            }
        }
        super::write_fences(data, &fences);
        Ok(())
    }
}

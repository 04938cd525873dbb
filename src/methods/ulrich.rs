//! Ulrich & Nourbakhsh (2000), the appearance-based baseline, and the
//! thesis's window variant (docs/SPEC.md, "Ulrich & Nourbakhsh"). The
//! reference is not the bottom camera but a trapezoid at the bottom of the
//! previous front frames (the robot has driven over it): its hue and
//! intensity histograms of the 5x5-blurred frame. `ulrich` tests each
//! pixel's own bins against them; `ulrich-window` tests the window
//! histograms' L1 distances, obstacle only when both H and I fail.

use super::{Recipe, Tunables};
use crate::error::{Error, Result};
use crate::family::Family;
use crate::fixed::nlogn_table;
use crate::floor::{FloorModel, TrapezoidHist};
use crate::fused::colour::{ColourSpec, ColourTest};
use crate::fused::{ColourFusion, Fusion};
use crate::kernels::Kernel;
use crate::params::{to_q16, Params, UlrichParams, WINDOW_RANGE};
use crate::plan::{Builder, FeatureBuf, RefLayout};
use crate::twin::ulrich_classify::{self, hsi_saturation};

/// Whether pixel (x, y) of a w x h frame lies in the reference trapezoid:
/// rows from the bottom up to `height * h` (at least one), its width
/// shrinking linearly from `bottom_width * w` at the bottom row to
/// `top_width * w` at its top, centred.
pub fn in_trapezoid(x: u32, y: u32, w: u32, h: u32, u: &UlrichParams) -> bool {
    let rows = ((u.height * h as f64).round() as u32).clamp(1, h);
    let top = h - rows;
    if y < top {
        return false;
    }
    let t = if rows > 1 {
        (h - 1 - y) as f64 / (rows - 1) as f64
    } else {
        0.0
    };
    let half = w as f64 / 2.0 * (u.bottom_width * (1.0 - t) + u.top_width * t);
    (x as f64 + 0.5 - w as f64 / 2.0).abs() <= half
}

/// The trapezoid histograms of a frame from its (blurred) channel plane.
pub fn trapezoid_hist(channels: &[u32], w: u32, h: u32, u: &UlrichParams) -> TrapezoidHist {
    let bins = u.bins;
    let (s_min, i_min) = minima(u);
    let mut hist = TrapezoidHist {
        hue: vec![0; bins as usize],
        intensity: vec![0; bins as usize],
    };
    for y in 0..h {
        for x in 0..w {
            if !in_trapezoid(x, y, w, h, u) {
                continue;
            }
            let p = (y * w + x) as usize;
            let (w0, w1) = (channels[2 * p], channels[2 * p + 1]);
            let (hue, intensity) = (w0 & 255, w0 >> 24);
            hist.intensity[(intensity * bins / 256) as usize] += 1;
            if hsi_saturation(w1) >= s_min && intensity >= i_min {
                hist.hue[(hue * bins / 180) as usize] += 1;
            }
        }
    }
    hist
}

/// The saturation and intensity minima in 0..255: round(255 * fraction).
pub fn minima(u: &UlrichParams) -> (u32, u32) {
    (
        (255.0 * u.min_saturation).round() as u32,
        (255.0 * u.min_intensity).round() as u32,
    )
}

/// Low-pass filter over bins, (1 2 1): circular for hue, replicate for intensity.
pub fn smooth_bins(c: &[u64], circular: bool) -> Vec<u64> {
    let n = c.len();
    (0..n)
        .map(|b| {
            let (l, r) = if circular {
                ((b + n - 1) % n, (b + 1) % n)
            } else {
                (b.saturating_sub(1), (b + 1).min(n - 1))
            };
            c[l] + 2 * c[b] + c[r]
        })
        .collect()
}

/// The smoothed hue and intensity counts summed over the held trapezoids.
fn reference_counts(
    reference: &FloorModel,
    u: &UlrichParams,
    method: &str,
) -> Result<[Vec<u64>; 2]> {
    let front = reference.trapezoids();
    if front.is_empty() {
        return Err(Error::NoTrapezoid(method.to_string()));
    }
    let bins = u.bins as usize;
    let sum = |pick: fn(&TrapezoidHist) -> &Vec<u64>| -> Vec<u64> {
        (0..bins)
            .map(|b| front.iter().map(|h| pick(h)[b]).sum())
            .collect()
    };
    Ok([
        smooth_bins(&sum(|h| &h.hue), true),
        smooth_bins(&sum(|h| &h.intensity), false),
    ])
}

/// `ulrich`: the paper's test, an obstacle where the pixel's hue or
/// intensity bin holds under its threshold of the reference counts.
pub struct UlrichBins;

/// `ulrich`.
pub static ULRICH: UlrichBins = UlrichBins;

impl Recipe for UlrichBins {
    fn name(&self) -> &'static str {
        "ulrich"
    }

    fn families(&self) -> &'static [Family] {
        &[]
    }

    fn needs_trapezoid(&self) -> bool {
        true
    }

    /// No fences; the classify kernel's words (`ulrich_classify::ref_words`).
    fn layout(&self, params: &Params) -> RefLayout {
        RefLayout::new(0, ulrich_classify::ref_words(params.ulrich.bins))
    }

    fn build(&self, b: &mut Builder, params: &Params) -> (Vec<FeatureBuf>, Vec<FeatureBuf>) {
        b.colour(true);
        let count = b.count();
        let p = ulrich_classify::Params {
            n: b.n,
            bins: params.ulrich.bins,
            ref_base: b.layout.q_base,
            ..Default::default()
        };
        let (channels, refdata) = (b.channels, b.refdata);
        b.step(
            Kernel::UlrichClassify,
            &p,
            &[channels, refdata, count],
            "ulrich classify",
        );
        b.count_and_mask(&[], 0);
        (Vec::new(), Vec::new())
    }

    fn tunables(&self, _params: &Params) -> Tunables {
        let grid = vec![0.002, 0.005, 0.01, 0.02, 0.04, 0.08];
        Tunables::Grid {
            axes: vec![grid.clone(), grid],
            set: |p, t| {
                p.ulrich.hue_threshold = t[0];
                p.ulrich.intensity_threshold = t[1];
            },
            describe: |t| {
                format!(
                    "ulrich.hue_threshold = {}, ulrich.intensity_threshold = {}",
                    t[0], t[1]
                )
            },
        }
    }

    fn refdata(
        &self,
        reference: &FloorModel,
        params: &Params,
        layout: &RefLayout,
        data: &mut [u32],
    ) -> Result<()> {
        let u = &params.ulrich;
        let [hue, intensity] = reference_counts(reference, u, self.name())?;
        let bins = u.bins as usize;
        let base = layout.q_base as usize;
        let saturate = |v: u64| v.min(u32::MAX as u64) as u32;
        let thr = |f: f64, c: &[u64]| saturate((f * c.iter().sum::<u64>() as f64).ceil() as u64);
        for b in 0..bins {
            data[base + b] = saturate(hue[b]);
            data[base + bins + b] = saturate(intensity[b]);
        }
        let (s_min, i_min) = minima(u);
        data[base + 2 * bins] = thr(u.hue_threshold, &hue);
        data[base + 2 * bins + 1] = thr(u.intensity_threshold, &intensity);
        data[base + 2 * bins + 2] = s_min;
        data[base + 2 * bins + 3] = i_min;
        Ok(())
    }
}

/// `ulrich-window`: the thesis's variant on window histograms of H and I.
pub struct UlrichWindow;

/// `ulrich-window`.
pub static ULRICH_WINDOW: UlrichWindow = UlrichWindow;

/// The channels of `ulrich-window`: H and I of the blurred frame.
const WINDOW_CHANNELS: [(u32, u32, &str); 2] = [(0, 180, "H"), (3, 256, "I")];

impl Recipe for UlrichWindow {
    fn name(&self) -> &'static str {
        "ulrich-window"
    }

    fn families(&self) -> &'static [Family] {
        &[]
    }

    fn needs_trapezoid(&self) -> bool {
        true
    }

    /// Two fences (H and I distances), then the trapezoid histograms as q16, 2·B words.
    fn layout(&self, params: &Params) -> RefLayout {
        RefLayout::new(2, 2 * params.ulrich.bins)
    }

    fn build(&self, b: &mut Builder, params: &Params) -> (Vec<FeatureBuf>, Vec<FeatureBuf>) {
        b.colour(true);
        let bins = params.ulrich.bins;
        let area = params.window * params.window;
        let hist_words = b.hist_words(bins);
        let columns = b.buffer("hist columns", hist_words);
        let (mut features, mut tested, mut hists) = (Vec::new(), Vec::new(), Vec::new());
        for (k, (channel, range, cname)) in WINDOW_CHANNELS.into_iter().enumerate() {
            let hist = b.buffer(format!("{cname} hist"), hist_words);
            b.window_hist(cname, (channel, range), bins, params.window, columns, hist);
            features.push(Builder::hist_feature(cname, hist, bins));
            let ref_base = b.layout.q_base + k as u32 * bins;
            tested.push(b.hist_distance(cname, hist, bins, area, ref_base));
            hists.push(hist);
        }
        // An obstacle when both H and I are too far: at most one failure is floor.
        const MAX_OUTLIERS: u32 = 1;
        b.count_and_mask(&tested, MAX_OUTLIERS);
        // The fused forms: the colour families' distance test, on the
        // blurred frame's H and I (the GPU's list reads the plan's channel
        // plane, which is the blurred frame's).
        let q_base = b.layout.q_base;
        let channels: Vec<(u32, u32)> = WINDOW_CHANNELS.iter().map(|&(c, r, _)| (c, r)).collect();
        let nlogn = b.static_buffer("nlogn", nlogn_table(WINDOW_RANGE.1 * WINDOW_RANGE.1));
        b.fused_colour_outliers(&channels, bins, params.window, nlogn, Some(q_base));
        b.fuse(Fusion::Colour(ColourFusion {
            spec: ColourSpec {
                channels,
                bins,
                window: params.window,
                test: ColourTest::Distance { q_base },
                blur: true,
            },
            max_outliers: MAX_OUTLIERS,
            hists,
            stats: Vec::new(),
            distances: tested.iter().map(|t| t.buf).collect(),
        }));
        (features, tested)
    }

    fn tunables(&self, params: &Params) -> Tunables {
        Tunables::Distances {
            planes: vec!["H distance".into(), "I distance".into()],
            start: params.ulrich.window_threshold.to_vec(),
            any: true,
            set: |p, t| p.ulrich.window_threshold = [t[0], t[1]],
        }
    }

    fn refdata(
        &self,
        reference: &FloorModel,
        params: &Params,
        layout: &RefLayout,
        data: &mut [u32],
    ) -> Result<()> {
        let u = &params.ulrich;
        let counts = reference_counts(reference, u, self.name())?;
        let bins = u.bins as usize;
        let area = (params.window * params.window) as u64;
        let base = layout.q_base as usize;
        for (k, c) in counts.iter().enumerate() {
            let total: u128 = c.iter().map(|&v| v as u128).sum::<u128>().max(1);
            for b in 0..bins {
                data[base + k * bins + b] = ((c[b] as u128 * 65536 + total / 2) / total) as u32;
            }
            data[2 * k] = 0;
            data[2 * k + 1] = (to_q16(u.window_threshold[k]) * area) as u32;
        }
        Ok(())
    }
}

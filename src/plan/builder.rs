//! Builds plans: buffers, steps and the building blocks every recipe
//! shares (the colour stage, the two sliding passes of window histograms
//! and box sums, histogram distances, the outlier count and the mask).

use super::{check_size, BufId, BufferSpec, FeatureBuf, Plan, RefLayout, Step, SEGMENT};
use crate::error::Result;
use crate::kernels::{words, Kernel, WORKGROUP};
use crate::twin::{
    box_columns, box_rows, colour, colour_outliers, hist_columns, hist_distance, hist_rows,
    laws_outliers, mask, outlier_count, ulrich_blur,
};
use crate::uniform::Uniform;

/// A plan under construction.
pub struct Builder {
    /// Frame width.
    pub width: u32,
    /// Frame height.
    pub height: u32,
    /// Pixels.
    pub n: u32,
    /// The refdata layout.
    pub layout: RefLayout,
    /// Input: packed RGB.
    pub rgb: BufId,
    /// Input: reference data.
    pub refdata: BufId,
    /// The packed channel plane (written by `colour`).
    pub channels: BufId,
    buffers: Vec<BufferSpec>,
    steps: Vec<Step>,
    statics: Vec<(BufId, Vec<u32>)>,
    /// The Sobel magnitudes, when a recipe computes them.
    pub gradient: Option<BufId>,
    count: Option<BufId>,
    mask: Option<BufId>,
    fusion: Option<crate::fused::Fusion>,
    mask_steps: Option<Vec<Step>>,
}

use crate::twin::colour_outliers::FUSED_ROWS;

impl Builder {
    /// A plan for a frame size (checked) and refdata layout, with its inputs
    /// and channel plane allocated.
    pub fn new(width: u32, height: u32, layout: RefLayout) -> Result<Builder> {
        check_size(width, height)?;
        let mut b = Builder {
            width,
            height,
            n: width * height,
            layout,
            rgb: 0,
            refdata: 0,
            channels: 0,
            buffers: Vec::new(),
            steps: Vec::new(),
            statics: Vec::new(),
            gradient: None,
            count: None,
            mask: None,
            fusion: None,
            mask_steps: None,
        };
        b.rgb = b.buffer("rgb", b.n as usize);
        b.refdata = b.buffer("refdata", layout.len as usize);
        b.channels = b.buffer("channels", 2 * b.n as usize);
        Ok(b)
    }

    /// Adds a buffer of `words` u32 (at least 1).
    pub fn buffer(&mut self, name: impl Into<String>, words: usize) -> BufId {
        self.buffers.push(BufferSpec {
            name: name.into(),
            words: words.max(1),
        });
        self.buffers.len() - 1
    }

    /// Adds a buffer whose contents are fixed, written once per plan.
    pub fn static_buffer(&mut self, name: impl Into<String>, data: Vec<u32>) -> BufId {
        let id = self.buffer(name, data.len());
        self.statics.push((id, data));
        id
    }

    /// The name of a buffer.
    pub fn name(&self, id: BufId) -> &str {
        &self.buffers[id].name
    }

    /// Steps added so far.
    pub fn step_count(&self) -> usize {
        self.steps.len()
    }

    /// Adds a dispatch of `kernel` with its uniform and buffers (inputs, then output).
    pub fn step<P: Uniform>(
        &mut self,
        kernel: Kernel,
        p: &P,
        buffers: &[BufId],
        label: impl Into<String>,
    ) {
        assert_eq!(
            buffers.len(),
            kernel.inputs().len() + 1,
            "{} bindings",
            kernel.name()
        );
        assert_eq!(
            std::mem::size_of::<P>(),
            kernel.uniform_bytes(),
            "{} uniform",
            kernel.name()
        );
        self.steps.push(Step {
            kernel,
            params: words(p),
            buffers: buffers.to_vec(),
            label: label.into(),
        });
    }

    /// The shorter list of steps a GPU runs when only the count and the
    /// mask of a colour outlier plan are read (`Plan::mask_steps`): the
    /// plan's blur step where it has one (ulrich-window), its colour step,
    /// the fused test of each channel
    /// (`colour_outliers`), the plan's mask step. `channels` as in
    /// `Family::channels` (index into the channel plane, range), in fence
    /// order; `nlogn` the plan's n·log2 n table. With `distance_q`, the
    /// first channel's bottom histogram in the reference data, each
    /// channel's L1 distance to its bottom histogram is tested against the
    /// channel's fence instead (hsv-/rgb-distance, ulrich-window).
    pub fn fused_colour_outliers(
        &mut self,
        channels: &[(u32, u32)],
        bins: u32,
        window: u32,
        nlogn: BufId,
        distance_q: Option<u32>,
    ) {
        let (width, height) = (self.width, self.height);
        // The shader's workgroup tile is sized for windows up to 31.
        debug_assert!((3..=31).contains(&window), "window {window}");
        let segments = height.div_ceil(FUSED_ROWS);
        let tiles = width.div_ceil(WORKGROUP);
        let count = self.count();
        let first = |k: Kernel| self.steps.iter().find(|s| s.kernel == k).cloned();
        let (Some(colour), Some(mask)) = (first(Kernel::Colour), first(Kernel::Mask)) else {
            panic!("a colour outlier plan has its colour and mask steps before its fused list");
        };
        // The blur before the colour stage, where the plan has one (`ulrich-window`).
        let mut steps: Vec<Step> = first(Kernel::UlrichBlur).into_iter().collect();
        steps.push(colour);
        for (c, &(channel, range)) in channels.iter().enumerate() {
            let p = colour_outliers::Params {
                n: WORKGROUP * tiles * segments,
                width,
                height,
                radius: (window - 1) / 2,
                bins,
                seg_rows: FUSED_ROWS,
                segments,
                channel,
                area: window * window,
                fence_base: match distance_q {
                    Some(_) => 2 * c as u32,
                    None => 2 * c as u32 * (bins + 3),
                },
                accumulate: u32::from(c > 0),
                bin_mul: colour_outliers::bin_mul(range),
                tiles,
                distance: u32::from(distance_q.is_some()),
                q_base: distance_q.map_or(0, |q| q + c as u32 * bins),
                _p15: 0,
            };
            steps.push(Step {
                kernel: Kernel::ColourOutliers,
                params: words(&p),
                buffers: vec![self.channels, self.refdata, nlogn, count],
                label: format!("fused test of channel {c}"),
            });
        }
        steps.push(mask);
        self.mask_steps = Some(steps);
    }

    /// The shorter list of steps a GPU runs when only the count and the
    /// mask of a Laws plan are read (`Plan::mask_steps`): the plan's steps
    /// through the one writing the energies' column sums `columns`, the
    /// fused test of the 9 maps (`laws_outliers`: the energies' box rows,
    /// the maps and their fences from word 0 of the refdata), the plan's
    /// mask step.
    pub fn fused_laws_outliers(&mut self, columns: BufId, window: u32, normalise: bool) {
        let (width, height) = (self.width, self.height);
        let keep = 1 + self
            .steps
            .iter()
            .rposition(|s| s.kernel == Kernel::BoxColumns && s.output() == columns)
            .expect("a Laws plan writes its energies' column sums before its fused list");
        let count = self.count();
        let mask = self
            .steps
            .iter()
            .find(|s| s.kernel == Kernel::Mask)
            .cloned()
            .expect("a Laws plan has its mask step before its fused list");
        let segments = width.div_ceil(SEGMENT);
        let p = laws_outliers::Params {
            n: segments * height,
            width,
            height,
            radius: (window - 1) / 2,
            seg_cols: SEGMENT,
            segments,
            plane_size: self.n,
            normalise: u32::from(normalise),
            fence_base: 0,
            accumulate: 0,
            ..Default::default()
        };
        let mut steps = self.steps[..keep].to_vec();
        steps.push(Step {
            kernel: Kernel::LawsOutliers,
            params: words(&p),
            buffers: vec![columns, self.refdata, count],
            label: "fused test of the laws maps".into(),
        });
        steps.push(mask);
        self.mask_steps = Some(steps);
    }

    /// The colour stage: RGB (or, with `blur`, its 5x5 binomial blur, the
    /// first step of Ulrich & Nourbakhsh) to the packed channel plane.
    pub fn colour(&mut self, blur: bool) {
        let (n, width, height) = (self.n, self.width, self.height);
        let mut src = self.rgb;
        if blur {
            src = self.buffer("blurred", n as usize);
            let p = ulrich_blur::Params {
                n,
                width,
                height,
                ..Default::default()
            };
            self.step(Kernel::UlrichBlur, &p, &[self.rgb, src], "ulrich blur");
        }
        let p = colour::Params {
            n,
            ..Default::default()
        };
        self.step(Kernel::Colour, &p, &[src, self.channels], "colour");
    }

    /// The two sliding passes of the windowed histograms of one channel
    /// ((index into the channel plane, range)), into `hist` via the scratch `columns`.
    #[allow(clippy::too_many_arguments)]
    pub fn window_hist(
        &mut self,
        cname: &str,
        (channel, range): (u32, u32),
        bins: u32,
        window: u32,
        columns: BufId,
        hist: BufId,
    ) {
        let (width, height) = (self.width, self.height);
        let pairs = width.div_ceil(2);
        let radius = (window - 1) / 2;
        let segments = height.div_ceil(SEGMENT);
        let pc = hist_columns::Params {
            n: pairs * segments * bins,
            width,
            height,
            pairs,
            radius,
            bins,
            seg_rows: SEGMENT,
            segments,
            channel,
            range,
            ..Default::default()
        };
        let channels = self.channels;
        self.step(
            Kernel::HistColumns,
            &pc,
            &[channels, columns],
            format!("{cname}: hist columns"),
        );
        let segments = width.div_ceil(SEGMENT);
        let pr = hist_rows::Params {
            n: segments * height * bins,
            width,
            height,
            pairs,
            radius,
            bins,
            seg_cols: SEGMENT,
            segments,
        };
        self.step(
            Kernel::HistRows,
            &pr,
            &[columns, hist],
            format!("{cname}: hist rows"),
        );
    }

    /// Words of one channel's window histograms (packed pairs).
    pub fn hist_words(&self, bins: u32) -> usize {
        (bins * self.height * self.width.div_ceil(2)) as usize
    }

    /// The feature description of a channel's window histograms.
    pub fn hist_feature(cname: &str, hist: BufId, bins: u32) -> FeatureBuf {
        FeatureBuf {
            buf: hist,
            planes: bins,
            packed: true,
            names: (0..bins).map(|i| format!("{cname} bin {i}")).collect(),
        }
    }

    /// The exact L1 distance of a channel's window histograms to the bottom
    /// (or trapezoid) histogram at `ref_base` of the reference data.
    pub fn hist_distance(
        &mut self,
        cname: &str,
        hist: BufId,
        bins: u32,
        area: u32,
        ref_base: u32,
    ) -> FeatureBuf {
        let (n, width, height) = (self.n, self.width, self.height);
        let dist = self.buffer(format!("{cname} distance"), n as usize);
        let pd = hist_distance::Params {
            n,
            width,
            height,
            pairs: width.div_ceil(2),
            bins,
            area,
            ref_base,
            ..Default::default()
        };
        let refdata = self.refdata;
        self.step(
            Kernel::HistDistance,
            &pd,
            &[hist, refdata, dist],
            format!("{cname}: hist distance"),
        );
        FeatureBuf {
            buf: dist,
            planes: 1,
            packed: false,
            names: vec![format!("{cname} distance")],
        }
    }

    /// Box sums over a `window` of `planes` u32 source planes into `dst` at
    /// `dst_base`: the source value is the field (base, stride, shift, mask)
    /// of each word, then `op` (`box_columns::OP_*`), via the scratch buffer.
    #[allow(clippy::too_many_arguments)]
    pub fn box_sum(
        &mut self,
        label: &str,
        src: BufId,
        (base, stride, shift, mask): (u32, u32, u32, u32),
        op: u32,
        planes: u32,
        window: u32,
        scratch: BufId,
        dst: BufId,
        dst_base: u32,
    ) {
        let (w, h, n) = (self.width, self.height, self.n);
        let radius = (window - 1) / 2;
        let segments = h.div_ceil(SEGMENT);
        let pc = box_columns::Params {
            n: w * segments * planes,
            width: w,
            height: h,
            radius,
            seg_rows: SEGMENT,
            segments,
            planes,
            plane_size: n,
            src_base: base,
            src_stride: stride,
            src_shift: shift,
            src_mask: mask,
            op,
            thr_index: self.layout.thr_index,
            dst_base: 0,
            ..Default::default()
        };
        let refdata = self.refdata;
        self.step(
            Kernel::BoxColumns,
            &pc,
            &[src, refdata, scratch],
            format!("{label}: box columns"),
        );
        let segments = w.div_ceil(SEGMENT);
        let pr = box_rows::Params {
            n: segments * h * planes,
            width: w,
            height: h,
            radius,
            seg_cols: SEGMENT,
            segments,
            planes,
            plane_size: n,
            dst_base,
            ..Default::default()
        };
        self.step(
            Kernel::BoxRows,
            &pr,
            &[scratch, dst],
            format!("{label}: box rows"),
        );
    }

    /// The per-pixel count of failed tests (created on first use).
    pub fn count(&mut self) -> BufId {
        if self.count.is_none() {
            self.count = Some(self.buffer("outlier count", self.n as usize));
        }
        self.count.expect("just made")
    }

    /// The front tail: add to the count one per tested feature outside its
    /// fences (fence pairs in `tested` order from word 0 of the refdata),
    /// then the mask, floor where the count is at most `max_outliers`.
    pub fn count_and_mask(&mut self, tested: &[FeatureBuf], max_outliers: u32) {
        let (n, width, height) = (self.n, self.width, self.height);
        let count = self.count();
        let accumulate_first = self.steps.iter().any(|s| s.output() == count);
        debug_assert_eq!(
            self.layout.fences,
            tested.iter().map(|f| f.planes).sum::<u32>(),
            "fences of the layout and tested planes"
        );
        let mut fence_base = 0;
        let refdata = self.refdata;
        for (i, f) in tested.iter().enumerate() {
            let po = outlier_count::Params {
                n,
                width,
                height,
                pairs: width.div_ceil(2),
                planes: f.planes,
                packed: u32::from(f.packed),
                fence_base,
                accumulate: u32::from(i > 0 || accumulate_first),
            };
            let label = format!("outliers: {}", self.name(f.buf));
            self.step(Kernel::OutlierCount, &po, &[f.buf, refdata, count], label);
            fence_base += 2 * f.planes;
        }
        self.mask_of_count(max_outliers);
    }

    /// The mask of the count: floor where it is at most `max_outliers`.
    pub fn mask_of_count(&mut self, max_outliers: u32) {
        let n = self.n;
        let count = self.count();
        let m = self.buffer("mask", n.div_ceil(4) as usize);
        let pm = mask::Params {
            n: n.div_ceil(4),
            pixels: n,
            max_outliers,
            ..Default::default()
        };
        self.step(Kernel::Mask, &pm, &[count, m], "mask");
        self.mask = Some(m);
    }

    /// Records the plan's fused form (what the fast CPU backend runs in
    /// place of the steps; it must compute exactly what they compute).
    pub fn fuse(&mut self, fusion: crate::fused::Fusion) {
        self.fusion = Some(fusion);
    }

    /// The finished plan.
    pub fn finish(self, features: Vec<FeatureBuf>, tested: Vec<FeatureBuf>) -> Plan {
        Plan {
            width: self.width,
            height: self.height,
            buffers: self.buffers,
            steps: self.steps,
            rgb: self.rgb,
            refdata: self.refdata,
            statics: self.statics,
            channels: self.channels,
            gradient: self.gradient,
            features,
            tested,
            count: self.count,
            mask: self.mask,
            layout: self.layout,
            fusion: self.fusion,
            mask_steps: self.mask_steps,
        }
    }
}

//! Plans: the exact sequence of kernel dispatches, with their uniforms and
//! buffers, that turns one frame into features (and, for a front frame, a
//! mask). Both backends execute the same plan, so they run the same kernels
//! in the same order on buffers of the same sizes; a plan depends only on
//! the frame size, the role (front with a method, or bottom with a family)
//! and the parameters, and is built once and reused frame after frame.
//!
//! Per frame, a plan reads two inputs: the packed RGB frame and the
//! reference data (fences, bottom histograms, the edge threshold), laid out
//! as `RefLayout` says.

use crate::cpu::{
    box_columns, box_rows, colour, hist_columns, hist_distance, hist_rows, laws_combine,
    laws_filter, mask, outlier_count, sobel, ulrich_blur, ulrich_classify, window_stats,
};
use crate::error::{Error, Result};
use crate::fixed::nlogn_table;
use crate::kernels::Kernel;
use crate::method::{Family, Method, Test};
use crate::params::{Params, WINDOW_RANGE};
use bytemuck::Pod;

/// Index of a buffer in a plan.
pub type BufId = usize;

/// Largest frame side the engine accepts.
pub const MAX_SIDE: u32 = 4096;
/// Largest frame area the engine accepts (1920x1080 fits): see docs/SPEC.md.
pub const MAX_PIXELS: u32 = 1 << 21;
/// Rows or columns one thread of a sliding pass covers.
pub const SEGMENT: u32 = 64;

/// One buffer of a plan.
#[derive(Clone, Debug)]
pub struct BufferSpec {
    /// Its name in traces and inspection output.
    pub name: String,
    /// Its size in u32 words (at least 1).
    pub words: usize,
}

/// One dispatch of a kernel.
#[derive(Clone, Debug)]
pub struct Step {
    /// The kernel.
    pub kernel: Kernel,
    /// Its uniform, as 16 words (word 0 is the thread count).
    pub params: [u32; 16],
    /// Its storage buffers in binding order: the inputs, then the output.
    pub buffers: Vec<BufId>,
    /// What the step computes, for traces.
    pub label: String,
}

impl Step {
    /// Threads the step runs.
    pub fn threads(&self) -> u32 {
        self.params[0]
    }

    /// The output buffer.
    pub fn output(&self) -> BufId {
        *self.buffers.last().expect("a step has an output")
    }

    /// The uniform as the kernel's typed parameter struct.
    pub fn typed<P: Pod>(&self) -> P {
        bytemuck::pod_read_unaligned(
            &bytemuck::cast_slice(&self.params)[..std::mem::size_of::<P>()],
        )
    }
}

/// A run of feature planes in one buffer.
#[derive(Clone, Debug)]
pub struct FeatureBuf {
    /// The buffer.
    pub buf: BufId,
    /// Planes in it.
    pub planes: u32,
    /// Packed u16 pairs (histograms) rather than u32 planes.
    pub packed: bool,
    /// Name of each plane, e.g. `H bin 3`, `S std`.
    pub names: Vec<String>,
}

/// Where the per-frame reference values sit in the refdata buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RefLayout {
    /// Tested features: (lo, hi) pairs at 0..2 * fences.
    pub fences: u32,
    /// First word of the bottom histograms (3 * bins words), hist distance only.
    pub q_base: u32,
    /// Word of the edge threshold.
    pub thr_index: u32,
    /// Total words.
    pub len: u32,
}

/// What a plan computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Role {
    /// A front frame: features, tests and the mask of a method.
    Front(Method),
    /// A bottom frame: the features of a family, for the reference.
    Bottom(Family),
}

/// A complete plan.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Identifies the plan: equal keys, equal plans.
    pub key: String,
    /// Frame width.
    pub width: u32,
    /// Frame height.
    pub height: u32,
    /// What it computes.
    pub role: Role,
    /// Every buffer.
    pub buffers: Vec<BufferSpec>,
    /// The dispatches, in order.
    pub steps: Vec<Step>,
    /// Input: packed RGB, one word a pixel.
    pub rgb: BufId,
    /// Input: reference data.
    pub refdata: BufId,
    /// Buffers with fixed contents, written once.
    pub statics: Vec<(BufId, Vec<u32>)>,
    /// The packed channel plane.
    pub channels: BufId,
    /// The Sobel magnitudes (edges family).
    pub gradient: Option<BufId>,
    /// All feature planes of the family, in feature order.
    pub features: Vec<FeatureBuf>,
    /// The features the method tests, in fence order (front plans).
    pub tested: Vec<FeatureBuf>,
    /// The per-pixel outlier count (front plans).
    pub count: Option<BufId>,
    /// The mask, four pixels a word (front plans).
    pub mask: Option<BufId>,
    /// The refdata layout.
    pub layout: RefLayout,
}

/// Checks a frame size against the engine's bounds.
pub fn check_size(width: u32, height: u32) -> Result<()> {
    let fail = |reason: &str| {
        Err(Error::FrameSize {
            width,
            height,
            reason: reason.to_string(),
        })
    };
    if width == 0 || height == 0 {
        return fail("the image is empty");
    }
    if width > MAX_SIDE || height > MAX_SIDE {
        return fail("a side is over 4096 pixels");
    }
    if width as u64 * height as u64 > MAX_PIXELS as u64 {
        return fail("more than 2^21 pixels (1920x1080 is the largest common size that fits)");
    }
    Ok(())
}

fn words<P: Pod>(p: &P) -> [u32; 16] {
    let mut out = [0u32; 16];
    let src: &[u32] = bytemuck::cast_slice(bytemuck::bytes_of(p));
    out[..src.len()].copy_from_slice(src);
    out
}

struct Builder {
    width: u32,
    height: u32,
    n: u32,
    layout: RefLayout,
    buffers: Vec<BufferSpec>,
    steps: Vec<Step>,
}

impl Builder {
    fn buffer(&mut self, name: impl Into<String>, words: usize) -> BufId {
        self.buffers.push(BufferSpec {
            name: name.into(),
            words: words.max(1),
        });
        self.buffers.len() - 1
    }

    fn step<P: Pod>(&mut self, kernel: Kernel, p: &P, buffers: &[BufId], label: impl Into<String>) {
        assert_eq!(
            buffers.len(),
            kernel.inputs() + 1,
            "{} bindings",
            kernel.name()
        );
        self.steps.push(Step {
            kernel,
            params: words(p),
            buffers: buffers.to_vec(),
            label: label.into(),
        });
    }

    /// The two sliding passes of the windowed histograms of one channel.
    #[allow(clippy::too_many_arguments)]
    fn window_hist(
        &mut self,
        cname: &str,
        channels: BufId,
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
            pad: [0; 2],
        };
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

    /// The exact L1 distance of a channel's window histograms to the bottom
    /// (or trapezoid) histogram at `ref_base` of the reference data.
    fn hist_distance(
        &mut self,
        cname: &str,
        hist: BufId,
        refdata: BufId,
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
            pad: 0,
        };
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

    /// Box sum of `planes` u32 source planes, source fields given by base/stride/shift/mask.
    #[allow(clippy::too_many_arguments)]
    fn box_sum(
        &mut self,
        label: &str,
        src: BufId,
        (base, stride, shift, mask): (u32, u32, u32, u32),
        op: u32,
        planes: u32,
        window: u32,
        refdata: BufId,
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
            pad: 0,
        };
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
            pad: [0; 3],
        };
        self.step(
            Kernel::BoxRows,
            &pr,
            &[scratch, dst],
            format!("{label}: box rows"),
        );
    }
}

/// The refdata layout of a role: fences of the tested features first, then
/// the bottom histograms (colour distance methods), then the edge threshold.
pub fn ref_layout(role: Role, params: &Params) -> RefLayout {
    let bins = params.bins;
    let (fences, q_words) = match role {
        Role::Bottom(_) => (0, 0),
        Role::Front(m) => match (m.family, m.test) {
            (Family::Hsv | Family::Rgb, Test::Outlier) => (3 * (bins + 3), 0),
            (Family::Hsv | Family::Rgb, Test::Distance) => (3, 3 * bins),
            (Family::Edges, _) => (1, 0),
            (Family::Laws, _) => (9, 0),
            (Family::Ulrich, Test::Outlier) => (0, 2 * params.ulrich.bins + 4),
            (Family::Ulrich, Test::Distance) => (2, 2 * params.ulrich.bins),
        },
    };
    let q_base = 2 * fences;
    let thr_index = q_base + q_words;
    RefLayout {
        fences,
        q_base,
        thr_index,
        len: thr_index + 1,
    }
}

/// Builds the plan for a frame size, role and parameters.
pub fn build(width: u32, height: u32, role: Role, params: &Params) -> Result<Plan> {
    check_size(width, height)?;
    params.validate()?;
    let n = width * height;
    let pairs = width.div_ceil(2);
    let layout = ref_layout(role, params);
    let mut b = Builder {
        width,
        height,
        n,
        layout,
        buffers: Vec::new(),
        steps: Vec::new(),
    };
    let rgb = b.buffer("rgb", n as usize);
    let refdata = b.buffer("refdata", layout.len as usize);
    let channels = b.buffer("channels", 2 * n as usize);
    let mut statics = Vec::new();
    let family = match role {
        Role::Front(m) => m.family,
        Role::Bottom(f) => f,
    };
    // Ulrich & Nourbakhsh start from the 5x5 Gaussian of the frame.
    let colour_src = if family == Family::Ulrich {
        let blurred = b.buffer("blurred", n as usize);
        b.step(
            Kernel::UlrichBlur,
            &ulrich_blur::Params {
                n,
                width,
                height,
                pad: 0,
            },
            &[rgb, blurred],
            "ulrich blur",
        );
        blurred
    } else {
        rgb
    };
    b.step(
        Kernel::Colour,
        &colour::Params { n, pad: [0; 3] },
        &[colour_src, channels],
        "colour",
    );
    let distance = matches!(
        role,
        Role::Front(Method {
            test: Test::Distance,
            ..
        })
    );
    let bins = params.bins;
    let mut features = Vec::new();
    let mut tested = Vec::new();
    let mut gradient = None;
    let mut hist_bufs = Vec::new();

    match family {
        Family::Ulrich => {
            // ulrich-window: window histograms of H and I against the
            // trapezoid's; ulrich itself tests bin counts per pixel below.
            if distance {
                let ub = params.ulrich.bins;
                let area = params.window * params.window;
                let hist_words = (ub * height * pairs) as usize;
                let columns = b.buffer("hist columns", hist_words);
                for (k, (channel, range, cname)) in
                    [(0u32, 180u32, "H"), (3, 256, "I")].into_iter().enumerate()
                {
                    let hist = b.buffer(format!("{cname} hist"), hist_words);
                    b.window_hist(
                        cname,
                        channels,
                        (channel, range),
                        ub,
                        params.window,
                        columns,
                        hist,
                    );
                    features.push(FeatureBuf {
                        buf: hist,
                        planes: ub,
                        packed: true,
                        names: (0..ub).map(|i| format!("{cname} bin {i}")).collect(),
                    });
                    tested.push(b.hist_distance(
                        cname,
                        hist,
                        refdata,
                        ub,
                        area,
                        layout.q_base + k as u32 * ub,
                    ));
                }
            }
        }
        Family::Hsv | Family::Rgb => {
            let area = params.window * params.window;
            let nlogn = b.buffer("nlogn", (WINDOW_RANGE.1 * WINDOW_RANGE.1 + 1) as usize);
            statics.push((nlogn, nlogn_table(WINDOW_RANGE.1 * WINDOW_RANGE.1)));
            let hist_words = (bins * height * pairs) as usize;
            let columns = b.buffer("hist columns", hist_words);
            let box_scratch = b.buffer("box columns", 2 * n as usize);
            let sums = b.buffer("window sums", 2 * n as usize);
            for &(channel, range, cname) in family.channels() {
                let hist = b.buffer(format!("{cname} hist"), hist_words);
                let stats = b.buffer(format!("{cname} stats"), 3 * n as usize);
                b.window_hist(
                    cname,
                    channels,
                    (channel, range),
                    bins,
                    params.window,
                    columns,
                    hist,
                );
                let field = (channel / 4, 2, 8 * (channel % 4), 255);
                // Sums of v into plane 0 and of v*v into plane 1 of `sums`.
                b.box_sum(
                    &format!("{cname} sum"),
                    channels,
                    field,
                    box_columns::OP_VALUE,
                    1,
                    params.window,
                    refdata,
                    box_scratch,
                    sums,
                    0,
                );
                b.box_sum(
                    &format!("{cname} square sum"),
                    channels,
                    field,
                    box_columns::OP_SQUARE,
                    1,
                    params.window,
                    refdata,
                    box_scratch,
                    sums,
                    n,
                );
                let ps = window_stats::Params {
                    n,
                    width,
                    pairs,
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
                let bin_names = (0..bins).map(|i| format!("{cname} bin {i}")).collect();
                features.push(FeatureBuf {
                    buf: hist,
                    planes: bins,
                    packed: true,
                    names: bin_names,
                });
                let stat_names = ["mean", "std", "entropy"]
                    .iter()
                    .map(|s| format!("{cname} {s}"))
                    .collect();
                features.push(FeatureBuf {
                    buf: stats,
                    planes: 3,
                    packed: false,
                    names: stat_names,
                });
                hist_bufs.push(hist);
            }
            if distance {
                for (k, &hist) in hist_bufs.iter().enumerate() {
                    let cname = family.channels()[k].2;
                    tested.push(b.hist_distance(
                        cname,
                        hist,
                        refdata,
                        bins,
                        area,
                        layout.q_base + k as u32 * bins,
                    ));
                }
            } else {
                tested = features.clone();
            }
        }
        Family::Edges => {
            let grad = b.buffer("gradient", n as usize);
            b.step(
                Kernel::Sobel,
                &sobel::Params {
                    n,
                    width,
                    height,
                    pad: 0,
                },
                &[channels, grad],
                "sobel",
            );
            gradient = Some(grad);
            let scratch = b.buffer("box columns", n as usize);
            let edgeness = b.buffer("edgeness", n as usize);
            b.box_sum(
                "edgeness",
                grad,
                (0, 1, 0, u32::MAX),
                box_columns::OP_AT_LEAST,
                1,
                params.window,
                refdata,
                scratch,
                edgeness,
                0,
            );
            features.push(FeatureBuf {
                buf: edgeness,
                planes: 1,
                packed: false,
                names: vec!["edgeness".into()],
            });
            tested = features.clone();
        }
        Family::Laws => {
            let local = b.buffer("local sum", n as usize);
            let scratch = b.buffer("box columns", 16 * n as usize);
            if params.laws_remove_mean {
                let single = b.buffer("box columns (grey)", n as usize);
                b.box_sum(
                    "local mean",
                    channels,
                    (1, 2, 24, 255),
                    box_columns::OP_VALUE,
                    1,
                    params.laws_mean_window,
                    refdata,
                    single,
                    local,
                    0,
                );
            }
            let responses = b.buffer("laws responses", 16 * n as usize);
            let pf = laws_filter::Params {
                n,
                width,
                height,
                remove_mean: u32::from(params.laws_remove_mean),
                mean_area: params.laws_mean_window * params.laws_mean_window,
                pad: [0; 3],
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
                refdata,
                scratch,
                energy,
                0,
            );
            let maps = b.buffer("laws maps", 9 * n as usize);
            let pm = laws_combine::Params {
                n,
                normalise: u32::from(params.laws_normalise),
                pad: [0; 2],
            };
            b.step(Kernel::LawsCombine, &pm, &[energy, maps], "laws combine");
            let names = laws_combine::MAP_NAMES
                .iter()
                .map(|s| s.to_string())
                .collect();
            features.push(FeatureBuf {
                buf: maps,
                planes: 9,
                packed: false,
                names,
            });
            tested = features.clone();
        }
    }

    debug_assert_eq!(layout.fences, tested.iter().map(|f| f.planes).sum::<u32>());
    let (mut count, mut mask_buf) = (None, None);
    if let Role::Front(method) = role {
        let c = b.buffer("outlier count", n as usize);
        if method
            == (Method {
                family: Family::Ulrich,
                test: Test::Outlier,
            })
        {
            let pu = ulrich_classify::Params {
                n,
                bins: params.ulrich.bins,
                ref_base: layout.q_base,
                pad: 0,
            };
            b.step(
                Kernel::UlrichClassify,
                &pu,
                &[channels, refdata, c],
                "ulrich classify",
            );
        }
        let mut fence_base = 0;
        for (i, f) in tested.iter().enumerate() {
            let po = outlier_count::Params {
                n,
                width,
                height,
                pairs,
                planes: f.planes,
                packed: u32::from(f.packed),
                fence_base,
                accumulate: u32::from(i > 0),
            };
            let label = format!("outliers: {}", b.buffers[f.buf].name);
            b.step(Kernel::OutlierCount, &po, &[f.buf, refdata, c], label);
            fence_base += 2 * f.planes;
        }
        let max_outliers = match method.test {
            // ulrich-window: an obstacle when both H and I are too far.
            Test::Distance if family == Family::Ulrich => 1,
            Test::Distance => 0,
            Test::Outlier => match family {
                Family::Hsv => params.max_outliers.hsv,
                Family::Rgb => params.max_outliers.rgb,
                Family::Edges => params.max_outliers.edges,
                Family::Laws => params.max_outliers.laws,
                Family::Ulrich => 0,
            },
        };
        let m = b.buffer("mask", n.div_ceil(4) as usize);
        let pm = mask::Params {
            n: n.div_ceil(4),
            pixels: n,
            max_outliers,
            pad: 0,
        };
        b.step(Kernel::Mask, &pm, &[c, m], "mask");
        count = Some(c);
        mask_buf = Some(m);
    }

    let key = format!("{width}x{height} {role:?} {params:?}");
    Ok(Plan {
        key,
        width,
        height,
        role,
        buffers: b.buffers,
        steps: b.steps,
        rgb,
        refdata,
        statics,
        channels,
        gradient,
        features,
        tested,
        count,
        mask: mask_buf,
        layout,
    })
}

/// Unpacks one plane of a feature buffer to one u32 per pixel.
pub fn unpack_plane(f: &FeatureBuf, data: &[u32], plane: u32, width: u32, height: u32) -> Vec<u32> {
    let n = (width * height) as usize;
    if !f.packed {
        return data[plane as usize * n..(plane as usize + 1) * n].to_vec();
    }
    let pairs = width.div_ceil(2);
    let mut out = Vec::with_capacity(n);
    for y in 0..height {
        for x in 0..width {
            let w = data[((plane * height + y) * pairs + x / 2) as usize];
            out.push(crate::cpu::common::unpack_pair(w, x));
        }
    }
    out
}

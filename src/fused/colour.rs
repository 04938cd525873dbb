//! The fused pass of the colour families (HSV, RGB): for each row of a
//! strip, the column histograms and column sums of every channel are slid
//! down one row (the entering row added, the leaving one subtracted), the
//! window histogram and sums slid along the row, and each pixel's tests
//! made at once against the transformed fences, while the row is in L1.
//! No feature plane is written unless features are asked for. Bin counts
//! live in lanes of u16 (`L` of them, at least the bin count), so that the
//! slide and the bin tests are plain loops over short arrays that the
//! compiler turns into vector code.

use super::fences::{Divider, QFence, StatFences};
use crate::cpu::colour::{hsv_word, rgb_word};
use crate::cpu::common::channel_value;
use crate::cpu::hist_columns::bin_of;
use crate::cpu::window_stats;
use crate::fixed::nlogn_table;
use rayon::prelude::*;
use std::sync::atomic::AtomicU32;
use std::sync::atomic::Ordering::Relaxed;

/// Largest bin count (and lane count).
pub const MAX_LANES: usize = 32;

/// What a colour plan computes, as the fused pass needs it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColourSpec {
    /// Per channel: its index in the channel plane (0..8) and its range.
    pub channels: Vec<(u32, u32)>,
    /// Histogram bins per channel.
    pub bins: u32,
    /// Window side.
    pub window: u32,
    /// The front test, if any.
    pub test: ColourTest,
    /// Whether the channels are those of the frame's 5x5 binomial blur
    /// (`ulrich-window`), not of the frame.
    pub blur: bool,
}

/// The test a front plan makes of each channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColourTest {
    /// None: a bottom plan (features only).
    None,
    /// Every bin count and the three statistics against their fences, in
    /// the reference data from word 0: per channel the bins, then mean,
    /// deviation and entropy.
    Outlier,
    /// Per channel c the L1 distance of the window histogram to the bottom
    /// histogram at `q_base + c·bins`, against fence c.
    Distance {
        /// First word of the bottom histograms.
        q_base: u32,
    },
}

#[derive(Clone, Copy, Debug)]
enum ChannelTest {
    None,
    Outlier {
        lo: [u16; MAX_LANES],
        hi: [u16; MAX_LANES],
        stats: StatFences,
    },
    Distance {
        scaled: [u32; MAX_LANES],
        fence: QFence,
    },
}

/// A colour spec with its reference data transformed for the pass (made
/// once per reference: the engine's reference data changes only then).
pub struct Prepared {
    spec: ColourSpec,
    refdata: Vec<u32>,
    tests: Vec<ChannelTest>,
    area: u32,
    divider: Divider,
    nlogn: Box<[u32; 1024]>,
    luts: Vec<[u8; 256]>,
    avx2: bool,
}

/// Set to 0 to keep the fused passes on their portable build.
pub const SIMD_ENV: &str = "GROUNDSEG_SIMD";

pub(crate) fn simd_allowed() -> bool {
    std::env::var(SIMD_ENV).as_deref() != Ok("0")
}

pub(crate) fn avx2_detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        has!("avx2")
            && has!("bmi1")
            && has!("bmi2")
            && has!("fma")
            && has!("lzcnt")
            && has!("popcnt")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

fn u16_fence(v: u32) -> u16 {
    v.min(u16::MAX as u32) as u16
}

impl Prepared {
    /// Transforms the reference data of a front plan (or nothing, for a
    /// bottom plan) for the pass.
    pub fn new(spec: &ColourSpec, refdata: &[u32]) -> Prepared {
        let (bins, area) = (spec.bins as usize, spec.window * spec.window);
        let table = nlogn_table(crate::params::WINDOW_RANGE.1.pow(2));
        let mut nlogn = Box::new([0u32; 1024]);
        nlogn[..table.len()].copy_from_slice(&table);
        let total = table[area as usize];
        let fence = |i: usize| [refdata[2 * i], refdata[2 * i + 1]];
        let tests = (0..spec.channels.len())
            .map(|c| match spec.test {
                ColourTest::None => ChannelTest::None,
                ColourTest::Outlier => {
                    let base = c * (bins + 3);
                    let (mut lo, mut hi) = ([0u16; MAX_LANES], [u16::MAX; MAX_LANES]);
                    for b in 0..bins {
                        let [l, h] = fence(base + b);
                        (lo[b], hi[b]) = (u16_fence(l), u16_fence(h));
                    }
                    let f = [
                        fence(base + bins),
                        fence(base + bins + 1),
                        fence(base + bins + 2),
                    ];
                    ChannelTest::Outlier {
                        lo,
                        hi,
                        stats: StatFences::new(area, total, total + 64, f),
                    }
                }
                ColourTest::Distance { q_base } => {
                    let mut scaled = [0u32; MAX_LANES];
                    for (b, s) in scaled.iter_mut().enumerate().take(bins) {
                        *s = refdata[q_base as usize + c * bins + b] * area;
                    }
                    let [lo, hi] = fence(c);
                    ChannelTest::Distance {
                        scaled,
                        fence: if lo > hi {
                            QFence::EMPTY
                        } else {
                            QFence { lo, hi }
                        },
                    }
                }
            })
            .collect();
        let luts = spec
            .channels
            .iter()
            .map(|&(_, range)| {
                let mut lut = [0u8; 256];
                for (v, l) in lut.iter_mut().enumerate().take(range as usize) {
                    *l = bin_of(v as u32, spec.bins, range) as u8;
                }
                lut
            })
            .collect();
        Prepared {
            spec: spec.clone(),
            refdata: refdata.to_vec(),
            tests,
            area,
            divider: Divider::new(area),
            nlogn,
            luts,
            avx2: simd_allowed() && avx2_detected(),
        }
    }

    /// The same, on the portable code whatever the CPU (for the tests).
    pub fn portable(mut self) -> Prepared {
        self.avx2 = false;
        self
    }

    /// Whether the pass runs its AVX2 build.
    pub fn uses_avx2(&self) -> bool {
        self.avx2
    }

    /// Whether this was made from `spec` and `refdata`.
    pub fn matches(&self, spec: &ColourSpec, refdata: &[u32]) -> bool {
        self.spec == *spec && self.refdata == refdata
    }
}

/// H, S and V of one pixel as `cpu::colour::hsv` gives them, with the two
/// divisions done in f32: every dividend is below 2^18 and every divisor
/// below 2^10, so the correctly rounded f32 quotient never reaches the next
/// integer and its floor is the integer quotient (the test below checks
/// all 2^24 colours). No branch on the data but the hue's sector choice.
#[inline(always)]
pub fn hsv_f32(r: u32, g: u32, b: u32) -> [u32; 3] {
    let v = r.max(g.max(b));
    let d = v - r.min(g.min(b));
    let s = ((255 * d + v / 2) as f32 / v.max(1) as f32) as u32;
    let (base, num) = if v == r {
        (0i32, g as i32 - b as i32)
    } else if v == g {
        (60, b as i32 - r as i32)
    } else {
        (120, r as i32 - g as i32)
    };
    let di = d as i32;
    let top = ((base + 180) * 2 * di + 60 * num + di) as u32;
    let q = (top as f32 / (2 * d).max(1) as f32) as u32;
    let h = if q >= 180 { q - 180 } else { q };
    [if d > 0 { h } else { 0 }, s, v]
}

/// H, S, V of each pixel in bytes 0, 1, 2 (a loop without branches on
/// the data but selects, which the compiler vectorises).
#[inline(always)]
fn hsv_bytes(dst: &mut [[u8; 4]], src: &[u32]) {
    for (d, &px) in dst.iter_mut().zip(src) {
        let [h, s, v] = hsv_f32(px & 255, (px >> 8) & 255, (px >> 16) & 255);
        *d = [h as u8, s as u8, v as u8, 0];
    }
}

/// H and the intensity (R+G+B)/3 of each pixel in bytes 0 and 1, as
/// `hsv_word` gives them (`ulrich-window`'s channels); a loop the compiler
/// vectorises, as `hsv_bytes`.
#[inline(always)]
fn hue_intensity_bytes(dst: &mut [[u8; 4]], src: &[u32]) {
    for (d, &px) in dst.iter_mut().zip(src) {
        let (r, g, b) = (px & 255, (px >> 8) & 255, (px >> 16) & 255);
        let [h, _, _] = hsv_f32(r, g, b);
        *d = [h as u8, ((r + g + b) / 3) as u8, 0, 0];
    }
}

/// `hsv_bytes` (`hsv`) or `hue_intensity_bytes`.
#[inline(always)]
fn channel_bytes(hsv: bool, dst: &mut [[u8; 4]], src: &[u32]) {
    if hsv {
        hsv_bytes(dst, src)
    } else {
        hue_intensity_bytes(dst, src)
    }
}

/// The frame's channel values, four bytes a pixel (channel k of the spec in byte k).
fn channel_planes(
    spec: &ColourSpec,
    rgb: &[u32],
    width: usize,
    avx2: bool,
    out: &mut Vec<[u8; 4]>,
) {
    out.resize(rgb.len(), [0; 4]);
    #[cfg(not(target_arch = "x86_64"))]
    let _ = avx2;
    let hsv = spec.channels.iter().any(|&(c, _)| c < 4);
    let rgbw = spec.channels.iter().any(|&(c, _)| c >= 4);
    let hsv_only = spec.channels == [(0, 180), (1, 256), (2, 256)];
    let hue_intensity = spec.channels == [(0, 180), (3, 256)];
    out.par_chunks_mut(width * 16)
        .zip(rgb.par_chunks(width * 16))
        .for_each(|(dst, src)| {
            if hsv_only || hue_intensity {
                #[cfg(target_arch = "x86_64")]
                if avx2 {
                    // SAFETY: the CPU has AVX2 (checked at run time when the spec was prepared).
                    unsafe { avx2::channel_bytes(hsv_only, dst, src) };
                    return;
                }
                channel_bytes(hsv_only, dst, src);
                return;
            }
            for (d, &px) in dst.iter_mut().zip(src) {
                let words = [
                    if hsv { hsv_word(px) } else { 0 },
                    if rgbw { rgb_word(px) } else { 0 },
                ];
                for (k, &(c, _)) in spec.channels.iter().enumerate() {
                    d[k] = channel_value(words[(c / 4) as usize], c) as u8;
                }
            }
        });
}

/// Per-strip working memory, kept between frames.
#[derive(Default)]
pub struct Scratch {
    columns: Vec<u16>,
    sums: Vec<u32>,
    squares: Vec<u32>,
    row_count: Vec<u32>,
    windows: Vec<u16>,
    window_sums: Vec<u32>,
    window_squares: Vec<u32>,
}

/// Memory the pass keeps between frames (no allocation per frame once warm).
#[derive(Default)]
pub struct Workspace {
    blurred: Vec<u32>,
    planes: Vec<[u8; 4]>,
    strips: Vec<Scratch>,
}

impl Workspace {
    /// The pixels the last pass took its channels from: `rgb`, or its blur
    /// when the spec asks for one.
    pub fn source<'a>(&'a self, spec: &ColourSpec, rgb: &'a [u32]) -> &'a [u32] {
        if spec.blur {
            &self.blurred
        } else {
            rgb
        }
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        4 * (self.planes.capacity() + self.blurred.capacity())
            + self
                .strips
                .iter()
                .map(|s| {
                    2 * s.columns.capacity()
                        + 4 * (s.sums.capacity() + s.squares.capacity() + s.row_count.capacity())
                })
                .sum::<usize>()
    }
}

/// The feature buffers a features run writes, in the plan's layouts
/// (docs/SPEC.md, stages 2 and 5): per channel the packed window
/// histograms and the three statistics planes, and with a distance test
/// each channel's distance plane. Strips write disjoint rows of them from
/// several threads, so they are atomics, stored with relaxed ordering
/// (plain stores on common CPUs); `FeatureBuffers::into_words` gives the
/// plain words back.
pub struct FeatureOut<'a> {
    /// Per channel, `bins·H·⌈W/2⌉` words.
    pub hists: Vec<&'a [AtomicU32]>,
    /// Per channel, `3·W·H` words; none where the plan has no statistics
    /// (`ulrich-window`).
    pub stats: Vec<&'a [AtomicU32]>,
    /// Per channel (distance test only), `W·H` words.
    pub distances: Vec<&'a [AtomicU32]>,
}

/// Zeroed buffers for a features run.
pub fn zeroed(words: usize) -> Vec<AtomicU32> {
    (0..words).map(|_| AtomicU32::new(0)).collect()
}

/// The words of a buffer a features run wrote.
pub fn into_words(buffer: Vec<AtomicU32>) -> Vec<u32> {
    buffer.into_iter().map(AtomicU32::into_inner).collect()
}

/// One strip's job: its first row and its scratch.
type StripJob<'w> = (usize, &'w mut Scratch);

/// The frame's channel planes, the rows of a strip, and one strip a job.
fn strips<'w>(
    prepared: &Prepared,
    rgb: &[u32],
    width: usize,
    height: usize,
    ws: &'w mut Workspace,
) -> (&'w [[u8; 4]], usize, Vec<StripJob<'w>>) {
    let source = if prepared.spec.blur {
        super::blur::binomial(rgb, width, height, &mut ws.blurred);
        &ws.blurred
    } else {
        rgb
    };
    channel_planes(&prepared.spec, source, width, prepared.avx2, &mut ws.planes);
    let rows = strip_rows(prepared, height);
    let strips = height.div_ceil(rows);
    ws.strips
        .resize_with(strips.max(ws.strips.len()), Scratch::default);
    let jobs = ws
        .strips
        .iter_mut()
        .take(strips)
        .enumerate()
        .map(|(i, s)| (i * rows, s))
        .collect();
    (&ws.planes, rows, jobs)
}

/// Runs the pass over a frame: the mask (255 floor, 0 obstacle, a byte a
/// pixel) and, when given, the per-pixel counts of failed tests. Rows are
/// cut into strips, one per thread, each recomputing its 2r border rows.
#[allow(clippy::too_many_arguments)]
pub fn run(
    prepared: &Prepared,
    rgb: &[u32],
    width: usize,
    height: usize,
    max_outliers: u32,
    ws: &mut Workspace,
    mask: &mut [u8],
    counts: Option<&mut [u32]>,
) {
    let (planes, rows, strips) = strips(prepared, rgb, width, height, ws);
    let mut jobs: Vec<(usize, &mut Scratch, &mut [u8], Option<&mut [u32]>)> = Vec::new();
    let mut counts = counts.map(|c| c.chunks_mut(rows * width));
    for ((y0, scratch), m) in strips.into_iter().zip(mask.chunks_mut(rows * width)) {
        let c = counts.as_mut().and_then(|c| c.next());
        jobs.push((y0, scratch, m, c));
    }
    jobs.into_par_iter().for_each(|(y0, scratch, m, c)| {
        let y1 = (y0 + rows).min(height);
        let mut sink = Sink::Mask {
            mask: m,
            counts: c,
            max_outliers,
        };
        lanes_dispatch(prepared, planes, width, height, y0, y1, scratch, &mut sink);
    });
}

/// Runs the pass over a whole frame, writing every feature buffer (and,
/// on a front plan, the counts and mask bytes); strips as in `run`.
#[allow(clippy::too_many_arguments)]
pub fn features(
    prepared: &Prepared,
    rgb: &[u32],
    width: usize,
    height: usize,
    ws: &mut Workspace,
    out: FeatureOut<'_>,
    tested: Option<(&mut [u8], &mut [u32], u32)>,
) {
    let (planes, rows, strips) = strips(prepared, rgb, width, height, ws);
    let out = &out;
    let mut jobs: Vec<(usize, &mut Scratch, Option<(&mut [u8], &mut [u32], u32)>)> = Vec::new();
    let mut tested = tested.map(|(m, c, max)| {
        m.chunks_mut(rows * width)
            .zip(c.chunks_mut(rows * width))
            .map(move |(m, c)| (m, c, max))
    });
    for (y0, scratch) in strips {
        jobs.push((y0, scratch, tested.as_mut().and_then(|t| t.next())));
    }
    jobs.into_par_iter().for_each(|(y0, scratch, tested)| {
        let y1 = (y0 + rows).min(height);
        let mut sink = Sink::Features { out, tested };
        lanes_dispatch(prepared, planes, width, height, y0, y1, scratch, &mut sink);
    });
}

/// How often each value of each feature occurs over a frame, and each
/// channel's whole-frame bin counts: what the reference keeps of a bottom
/// frame (`reference::BottomFrame`), made without writing a feature plane.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Distributions {
    /// Per feature, in the plan's order (per channel: its bins, then mean,
    /// deviation and entropy): `features[f][v]` pixels have value v.
    pub features: Vec<Vec<u32>>,
    /// Per channel, the frame's pixels in each bin.
    pub whole: Vec<Vec<u64>>,
}

/// A strip's counts while the pass runs: the bins' window counts in one
/// flat table (per channel and bin, `A + 1` counters: a window count is at
/// most A), the statistics in vectors that grow to the largest value seen.
struct Counting {
    bins: usize,
    stride: usize,
    bin_counts: Vec<u32>,
    stats: Vec<Vec<u32>>,
    whole: Vec<Vec<u64>>,
    /// A row of each statistic (scratch).
    row: Vec<u32>,
}

impl Counting {
    fn new(spec: &ColourSpec) -> Counting {
        let (channels, bins) = (spec.channels.len(), spec.bins as usize);
        let stride = (spec.window * spec.window) as usize + 1;
        Counting {
            bins,
            stride,
            bin_counts: vec![0; channels * bins * stride],
            stats: vec![Vec::new(); channels * 3],
            whole: vec![vec![0; bins]; channels],
            row: Vec::new(),
        }
    }

    fn merge(mut self, other: Counting) -> Counting {
        for (x, y) in self.bin_counts.iter_mut().zip(other.bin_counts) {
            *x += y;
        }
        for (a, b) in self.stats.iter_mut().zip(other.stats) {
            if a.len() < b.len() {
                a.resize(b.len(), 0);
            }
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        for (a, b) in self.whole.iter_mut().zip(other.whole) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        self
    }

    /// The counts in the plan's feature order, each bin's zero counts
    /// made from the pixels counted.
    fn finish(mut self) -> Distributions {
        let per_channel = self.bins * self.stride;
        for (c, whole) in self.whole.iter().enumerate() {
            let pixels = whole.iter().sum::<u64>() as u32;
            for counts in self.bin_counts[c * per_channel..][..per_channel].chunks_mut(self.stride)
            {
                counts[0] = pixels - counts[1..].iter().sum::<u32>();
            }
        }
        let mut stats = self.stats.into_iter();
        let features = self
            .bin_counts
            .chunks(self.bins * self.stride)
            .flat_map(|channel| {
                let bins = channel.chunks(self.stride).map(<[u32]>::to_vec);
                bins.chain(stats.by_ref().take(3)).collect::<Vec<_>>()
            })
            .collect();
        Distributions {
            features,
            whole: self.whole,
        }
    }
}

/// Counts one more pixel with value `v`.
#[inline(always)]
fn bump(counts: &mut Vec<u32>, v: u32) {
    let v = v as usize;
    if v >= counts.len() {
        counts.resize(v + 1, 0);
    }
    counts[v] += 1;
}

/// Runs the pass over a bottom frame (a spec without a test) for the
/// distributions of its features; strips as in `run`, each counting its
/// own rows, merged at the end.
pub fn distributions(
    prepared: &Prepared,
    rgb: &[u32],
    width: usize,
    height: usize,
    ws: &mut Workspace,
) -> Distributions {
    let (planes, rows, jobs) = strips(prepared, rgb, width, height, ws);
    jobs.into_par_iter()
        .map(|(y0, scratch)| {
            let y1 = (y0 + rows).min(height);
            let mut d = Counting::new(&prepared.spec);
            let mut sink = Sink::Distributions(&mut d);
            lanes_dispatch(prepared, planes, width, height, y0, y1, scratch, &mut sink);
            d
        })
        .reduce(|| Counting::new(&prepared.spec), Counting::merge)
        .finish()
}

/// Rows of each strip: one strip a thread, each at least four windows high.
fn strip_rows(prepared: &Prepared, height: usize) -> usize {
    let strips = rayon::current_num_threads()
        .min(height.div_ceil(4 * prepared.spec.window as usize))
        .max(1);
    height.div_ceil(strips)
}

enum Sink<'a, 'b> {
    Mask {
        mask: &'a mut [u8],
        counts: Option<&'a mut [u32]>,
        max_outliers: u32,
    },
    Features {
        out: &'b FeatureOut<'b>,
        tested: Option<(&'a mut [u8], &'a mut [u32], u32)>,
    },
    Distributions(&'a mut Counting),
}

/// The strip pass at the lane count the bins need (8, 16 or 32).
macro_rules! by_lanes {
    ($p:expr, $($arg:expr),+) => {
        match $p.spec.bins {
            0..=8 => strip::<8>($p, $($arg),+),
            9..=16 => strip::<16>($p, $($arg),+),
            _ => strip::<32>($p, $($arg),+),
        }
    };
}

#[allow(clippy::too_many_arguments)]
fn lanes_dispatch(
    p: &Prepared,
    planes: &[[u8; 4]],
    width: usize,
    height: usize,
    y0: usize,
    y1: usize,
    scratch: &mut Scratch,
    sink: &mut Sink,
) {
    #[cfg(target_arch = "x86_64")]
    if p.avx2 {
        // SAFETY: the CPU has AVX2 (checked at run time when `p` was made).
        unsafe { avx2::dispatch(p, planes, width, height, y0, y1, scratch, sink) };
        return;
    }
    by_lanes!(p, planes, width, height, y0, y1, scratch, sink)
}

/// The same pass compiled for AVX2 (16 u16 lanes a register), chosen at
/// run time; the portable build above is the one every machine can run,
/// and the tests run both where the CPU has AVX2.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;

    #[target_feature(enable = "avx2,bmi1,bmi2,fma,lzcnt,popcnt")]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn dispatch(
        p: &Prepared,
        planes: &[[u8; 4]],
        width: usize,
        height: usize,
        y0: usize,
        y1: usize,
        scratch: &mut Scratch,
        sink: &mut Sink,
    ) {
        by_lanes!(p, planes, width, height, y0, y1, scratch, sink)
    }

    /// `super::channel_bytes` in AVX2 code.
    #[target_feature(enable = "avx2,bmi1,bmi2,fma,lzcnt,popcnt")]
    pub(super) unsafe fn channel_bytes(hsv: bool, dst: &mut [[u8; 4]], src: &[u32]) {
        super::channel_bytes(hsv, dst, src)
    }

    /// `super::bins_and_entropy` over windows of `lanes` u16 lanes (8, 16
    /// or 32), 8 lanes at a time: a lane is inside its fence when both
    /// saturating differences `lo − c` and `c − hi` are 0; the entropy terms
    /// are looked up one by one. Lanes past the bins hold count 0 and
    /// the fence [0, 65535], so chunks past them are skipped.
    #[target_feature(enable = "avx2,bmi1,bmi2,fma,lzcnt,popcnt")]
    pub(super) unsafe fn bins_and_entropy(
        wins: &[u16],
        lanes: usize,
        bins: usize,
        (lo, hi): (&[u16; MAX_LANES], &[u16; MAX_LANES]),
        entropy: QFence,
        nlogn: &[u32; 1024],
        count: &mut [u32],
    ) {
        use std::arch::x86_64::*;
        let chunks = bins.div_ceil(8);
        assert!(chunks * 8 <= lanes && lanes <= MAX_LANES && wins.len() >= count.len() * lanes);
        let load = |a: &[u16], j: usize| _mm_loadu_si128(a.as_ptr().add(8 * j) as *const __m128i);
        let (los, his) = (
            [0, 1, 2, 3].map(|j| load(lo, j)),
            [0, 1, 2, 3].map(|j| load(hi, j)),
        );
        let zero = _mm_setzero_si128();
        for (x, k) in count.iter_mut().enumerate() {
            let win = &wins[x * lanes..][..lanes];
            let mut inside = 0u32;
            for j in 0..chunks {
                let v = load(win, j);
                let off = _mm_or_si128(_mm_subs_epu16(los[j], v), _mm_subs_epu16(v, his[j]));
                inside += (_mm_movemask_epi8(_mm_cmpeq_epi16(off, zero)) as u32).count_ones();
            }
            let sum = entropy_sum(nlogn, win, bins);
            *k += (8 * chunks as u32 - inside / 2) + u32::from(entropy.fails(sum));
        }
    }

    /// `super::entropy_sum` of every window of a row, into `out`.
    #[target_feature(enable = "avx2,bmi1,bmi2,fma,lzcnt,popcnt")]
    pub(super) unsafe fn entropy_sums(
        wins: &[u16],
        lanes: usize,
        bins: usize,
        nlogn: &[u32; 1024],
        out: &mut [u32],
    ) {
        let chunks = bins.div_ceil(8);
        assert!(chunks * 8 <= lanes && lanes <= MAX_LANES && wins.len() >= out.len() * lanes);
        for (x, e) in out.iter_mut().enumerate() {
            *e = entropy_sum(nlogn, &wins[x * lanes..][..lanes], bins);
        }
    }
}

/// A bin as a lane index: bins <= L, a power of two, so the mask changes
/// nothing and spares the bounds check.
#[inline(always)]
fn lane<const L: usize>(bin: u8) -> usize {
    bin as usize & (L - 1)
}

fn clamp_row(y: isize, height: usize) -> usize {
    y.clamp(0, height as isize - 1) as usize
}

/// Rows y0..y1 of the frame.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn strip<const L: usize>(
    p: &Prepared,
    planes: &[[u8; 4]],
    width: usize,
    height: usize,
    y0: usize,
    y1: usize,
    scratch: &mut Scratch,
    sink: &mut Sink,
) {
    let nch = p.spec.channels.len();
    let r = (p.spec.window as usize - 1) / 2;
    let span = width + 2 * r + 1; // padded columns: index x + r
    scratch.columns.clear();
    scratch.columns.resize(nch * span * L, 0);
    for v in [&mut scratch.sums, &mut scratch.squares] {
        v.clear();
        v.resize(nch * span, 0);
    }
    scratch.row_count.resize(width, 0);
    scratch.windows.resize(width * L, 0);
    scratch.window_sums.resize(width, 0);
    scratch.window_squares.resize(width, 0);
    let (columns, _) = scratch.columns.as_chunks_mut::<L>();
    let (windows, _) = scratch.windows.as_chunks_mut::<L>();
    let (wsums, wsquares) = (&mut scratch.window_sums, &mut scratch.window_squares);
    let mut onehot = [[0u16; L]; L];
    for (b, lanes) in onehot.iter_mut().enumerate() {
        lanes[b] = 1;
    }
    // The 2r+1 rows of y0's window.
    for j in y0 as isize - r as isize..=y0 as isize + r as isize {
        let row = &planes[clamp_row(j, height) * width..][..width];
        for c in 0..nch {
            let lut = &p.luts[c];
            let cols = &mut columns[c * span + r..][..width];
            let sums = &mut scratch.sums[c * span + r..][..width];
            let squares = &mut scratch.squares[c * span + r..][..width];
            for x in 0..width {
                let v = row[x][c];
                cols[x][lane::<L>(lut[v as usize])] += 1;
                sums[x] += v as u32;
                squares[x] += v as u32 * v as u32;
            }
        }
    }
    for y in y0..y1 {
        if y > y0 {
            let enter = &planes[clamp_row(y as isize + r as isize, height) * width..][..width];
            let leave = &planes[clamp_row(y as isize - r as isize - 1, height) * width..][..width];
            for c in 0..nch {
                let lut = &p.luts[c];
                let cols = &mut columns[c * span + r..][..width];
                let sums = &mut scratch.sums[c * span + r..][..width];
                let squares = &mut scratch.squares[c * span + r..][..width];
                for x in 0..width {
                    let (e, l) = (enter[x][c] as u32, leave[x][c] as u32);
                    let (plus, minus) = (lane::<L>(lut[e as usize]), lane::<L>(lut[l as usize]));
                    let col = &mut cols[x];
                    if L <= 16 {
                        // One vector add and subtract of one-hot lanes, not
                        // two read-modify-writes of one column's lanes in a chain.
                        let (plus, minus) = (&onehot[plus], &onehot[minus]);
                        for i in 0..L {
                            col[i] = col[i].wrapping_add(plus[i]).wrapping_sub(minus[i]);
                        }
                    } else {
                        // 32 lanes: LLVM leaves the one-hot form in scalar
                        // code, 32 adds where two do.
                        col[plus] = col[plus].wrapping_add(1);
                        col[minus] = col[minus].wrapping_sub(1);
                    }
                    sums[x] = sums[x] + e - l;
                    squares[x] = squares[x] + e * e - l * l;
                }
            }
        }
        scratch.row_count.fill(0);
        for c in 0..nch {
            let cols = &mut columns[c * span..][..span];
            let sums = &mut scratch.sums[c * span..][..span];
            let squares = &mut scratch.squares[c * span..][..span];
            // Replicate the border columns into the padding.
            for i in 0..r {
                cols[i] = cols[r];
                sums[i] = sums[r];
                squares[i] = squares[r];
            }
            for i in width + r..span {
                cols[i] = cols[width + r - 1];
                sums[i] = sums[width + r - 1];
                squares[i] = squares[width + r - 1];
            }
            let row = Row {
                cols,
                sums,
                squares,
                width,
                r,
            };
            row.windows(windows, wsums, wsquares);
            let row = Windows {
                counts: windows,
                sums: wsums,
                squares: wsquares,
            };
            match sink {
                Sink::Mask { .. } => count_row(p, c, &row, &mut scratch.row_count),
                Sink::Features { out, .. } => {
                    feature_row(p, c, &row, y, height, out, &mut scratch.row_count)
                }
                Sink::Distributions(d) => {
                    let samples = &planes[y * width..][..width];
                    distribution_row(p, c, &row, samples, &mut scratch.row_count, d)
                }
            }
        }
        let counts = &scratch.row_count;
        let (mask, dst, max) = match sink {
            Sink::Mask {
                mask,
                counts: dst,
                max_outliers,
            } => (
                &mut mask[(y - y0) * width..][..width],
                dst.as_deref_mut()
                    .map(|d| &mut d[(y - y0) * width..][..width]),
                *max_outliers,
            ),
            Sink::Features {
                tested: Some((mask, dst, max)),
                ..
            } => (
                &mut mask[(y - y0) * width..][..width],
                Some(&mut dst[(y - y0) * width..][..width]),
                *max,
            ),
            Sink::Features { tested: None, .. } | Sink::Distributions(_) => continue,
        };
        for (m, &k) in mask.iter_mut().zip(counts) {
            *m = if k <= max { 255 } else { 0 };
        }
        if let Some(dst) = dst {
            dst.copy_from_slice(counts);
        }
    }
}

/// One channel's padded column data for one row.
struct Row<'a, const L: usize> {
    cols: &'a [[u16; L]],
    sums: &'a [u32],
    squares: &'a [u32],
    width: usize,
    r: usize,
}

impl<const L: usize> Row<'_, L> {
    /// The window counts and sums of every pixel of the row, slid along it
    /// (a loop of plain adds over arrays, which the compiler vectorises).
    #[inline(always)]
    fn windows(&self, counts: &mut [[u16; L]], s1: &mut [u32], s2: &mut [u32]) {
        let d = 2 * self.r + 1;
        let mut win = [0u16; L];
        let (mut a, mut b) = (0u32, 0u32);
        for i in 0..d {
            for l in 0..L {
                win[l] += self.cols[i][l];
            }
            a += self.sums[i];
            b += self.squares[i];
        }
        let (counts, s1, s2) = (
            &mut counts[..self.width],
            &mut s1[..self.width],
            &mut s2[..self.width],
        );
        for x in 0..self.width {
            counts[x] = win;
            (s1[x], s2[x]) = (a, b);
            let (enter, leave) = (&self.cols[x + d], &self.cols[x]);
            for l in 0..L {
                win[l] = win[l].wrapping_add(enter[l]).wrapping_sub(leave[l]);
            }
            a = a.wrapping_add(self.sums[x + d]).wrapping_sub(self.sums[x]);
            b = b
                .wrapping_add(self.squares[x + d])
                .wrapping_sub(self.squares[x]);
        }
    }
}

/// One channel's window counts and sums along a row.
struct Windows<'a, const L: usize> {
    counts: &'a [[u16; L]],
    sums: &'a [u32],
    squares: &'a [u32],
}

impl<const L: usize> Windows<'_, L> {
    /// Calls `f(x, counts, S1, S2)` for every pixel of the row.
    #[inline(always)]
    fn slide(&self, mut f: impl FnMut(usize, &[u16; L], u32, u32)) {
        for (x, (win, (&s1, &s2))) in self
            .counts
            .iter()
            .zip(self.sums.iter().zip(self.squares))
            .enumerate()
        {
            f(x, win, s1, s2);
        }
    }
}

/// The centred sum of squares C about the floored mean (docs/SPEC.md, stage 2).
#[inline(always)]
fn centred(p: &Prepared, s1: u32, s2: u32) -> u32 {
    let m = p.divider.div(s1);
    (s2 + p.area * m * m) - 2 * m * s1
}

/// Σ T[c] over the first `bins` lanes of a window (the others hold 0, and
/// T[0] = 0), one table load a lane in every build: on AMD Zen 3 this is
/// faster than AVX2 gathers of the terms (12.9 → 10.7 ms a 640x360
/// hsv-outlier frame on one core; Intel's cores not measured since).
#[inline(always)]
fn entropy_sum(nlogn: &[u32; 1024], win: &[u16], bins: usize) -> u32 {
    let mut acc = 0u32;
    for &c in &win[..bins.min(win.len())] {
        acc += nlogn[(c & 1023) as usize];
    }
    acc
}

/// How many lanes are outside their [lo, hi].
#[inline(always)]
fn lanes_outside<const L: usize>(win: &[u16; L], lo: &[u16; L], hi: &[u16; L]) -> u32 {
    let mut out = 0u32;
    for l in 0..L {
        out |= u32::from((win[l] < lo[l]) | (win[l] > hi[l])) << l;
    }
    out.count_ones()
}

/// Adds to each pixel's count its bins outside their fences and whether
/// its entropy sum fails its fence: on AVX2 by 8 lanes at a time (the
/// entropy terms one table load a lane), else lane by lane; both give the same counts
/// (the exactness suite runs both builds).
#[inline(always)]
fn bins_and_entropy<const L: usize>(
    p: &Prepared,
    wins: &[[u16; L]],
    (lo, hi): (&[u16; MAX_LANES], &[u16; MAX_LANES]),
    entropy: QFence,
    count: &mut [u32],
) {
    let bins = p.spec.bins as usize;
    #[cfg(target_arch = "x86_64")]
    if p.avx2 {
        // SAFETY: the CPU has AVX2 (checked at run time when `p` was made).
        unsafe {
            avx2::bins_and_entropy(
                wins.as_flattened(),
                L,
                bins,
                (lo, hi),
                entropy,
                &p.nlogn,
                count,
            )
        };
        return;
    }
    portable_bins_and_entropy(wins, bins, (lo, hi), entropy, &p.nlogn, count);
}

#[inline(always)]
fn portable_bins_and_entropy<const L: usize>(
    wins: &[[u16; L]],
    bins: usize,
    (lo, hi): (&[u16; MAX_LANES], &[u16; MAX_LANES]),
    entropy: QFence,
    nlogn: &[u32; 1024],
    count: &mut [u32],
) {
    let lo: &[u16; L] = lo[..L].try_into().expect("L <= MAX_LANES");
    let hi: &[u16; L] = hi[..L].try_into().expect("L <= MAX_LANES");
    for (k, win) in count.iter_mut().zip(wins) {
        *k += lanes_outside(win, lo, hi) + u32::from(entropy.fails(entropy_sum(nlogn, win, bins)));
    }
}

#[inline(always)]
fn distance<const L: usize>(win: &[u16; L], scaled: &[u32; MAX_LANES]) -> u32 {
    let mut d = 0u32;
    for l in 0..L {
        d += ((win[l] as u32) << 16).abs_diff(scaled[l]);
    }
    d
}

#[inline(always)]
fn count_row<const L: usize>(p: &Prepared, c: usize, row: &Windows<L>, count: &mut [u32]) {
    match p.tests[c] {
        ChannelTest::None => {}
        ChannelTest::Outlier { lo, hi, stats } => {
            // The statistics over the row's sums (a loop without lookups,
            // which vectorises), then the bins and the entropy.
            for ((k, &s1), &s2) in count.iter_mut().zip(row.sums).zip(row.squares) {
                *k += u32::from(stats.mean.fails(s1))
                    + u32::from(stats.std.fails(centred(p, s1, s2)));
            }
            bins_and_entropy(p, row.counts, (&lo, &hi), stats.entropy, count);
        }
        ChannelTest::Distance { scaled, fence } => {
            row.slide(|x, win, _, _| {
                count[x] += u32::from(fence.fails(distance(win, &scaled)));
            });
        }
    }
}

/// Counts one row's feature values of channel `c` into `d`, and the
/// row's own samples into the channel's whole-frame bins; `acc` is a row
/// of scratch for the entropy sums.
#[inline(always)]
fn distribution_row<const L: usize>(
    p: &Prepared,
    c: usize,
    row: &Windows<L>,
    samples: &[[u8; 4]],
    acc: &mut [u32],
    d: &mut Counting,
) {
    let (bins, stride) = (d.bins, d.stride);
    let table = &mut d.bin_counts[c * bins * stride..][..bins * stride];
    // Zero counts are not counted here (`Counting::finish` has them from
    // the pixel count): a bin's zeros along a row would make one long
    // chain of increments of one counter. Whether a bin is empty changes
    // seldom from a window to the next, so the branch predicts well.
    for win in row.counts {
        for (b, &k) in win[..bins].iter().enumerate() {
            if k != 0 {
                table[b * stride + k as usize] += 1;
            }
        }
    }
    let width = row.counts.len();
    let acc = &mut acc[..width];
    entropy_sums(p, row.counts, acc);
    // The statistics of the row first (a loop that vectorises), then their counts.
    let total = p.nlogn[p.area as usize];
    d.row.resize(3 * width, 0);
    let (means, rest) = d.row.split_at_mut(width);
    let (stds, entropies) = rest.split_at_mut(width);
    for x in 0..width {
        let (s1, s2) = (row.sums[x], row.squares[x]);
        [means[x], stds[x], entropies[x]] =
            stats_f64(p.area, total, s1, centred(p, s1, s2), acc[x]);
    }
    let stats = &mut d.stats[3 * c..][..3];
    for (counts, values) in stats.iter_mut().zip(d.row.chunks(width)) {
        for &v in values {
            bump(counts, v);
        }
    }
    // Four tables in turn, so that a run of one bin is four chains.
    let lut = &p.luts[c];
    let mut tables = [[0u32; MAX_LANES]; 4];
    for (i, px) in samples.iter().enumerate() {
        tables[i & 3][lut[px[c] as usize] as usize] += 1;
    }
    for (b, w) in d.whole[c].iter_mut().enumerate() {
        *w += tables.iter().map(|t| t[b] as u64).sum::<u64>();
    }
}

/// The entropy sum Σ T[c_b] of every window of a row.
#[inline(always)]
fn entropy_sums<const L: usize>(p: &Prepared, wins: &[[u16; L]], out: &mut [u32]) {
    let bins = p.spec.bins as usize;
    #[cfg(target_arch = "x86_64")]
    if p.avx2 {
        // SAFETY: the CPU has AVX2 (checked at run time when `p` was made).
        unsafe { avx2::entropy_sums(wins.as_flattened(), L, bins, &p.nlogn, out) };
        return;
    }
    for (e, win) in out.iter_mut().zip(wins) {
        *e = entropy_sum(&p.nlogn, win, bins);
    }
}

/// mean16, std16 and entropy as `window_stats::stats` makes them, from S1,
/// the centred sum C and the entropy sum, with the divisions and the root
/// in f64. Each dividend (16·S1, 256·C, T[A] − Σ T) is below 2^32 and the
/// divisor A at most 961, so the correctly rounded quotient lies within
/// 2^-21 of the true one, while a true quotient that is not an integer is
/// at least 1/961 below the next: the floor is the integer quotient. The
/// root of an integer q < 2^32 that is not a square is at least 2^-17 from
/// an integer (k+1 − √q ≥ 1/(2(k+1)) for k² < q < (k+1)² ≤ 2^32), far beyond f64's error: its floor is isqrt(q). (The tests
/// below check every boundary.)
#[inline(always)]
fn stats_f64(area: u32, total: u32, s1: u32, centred: u32, acc: u32) -> [u32; 3] {
    let a = area as f64;
    let mean16 = ((16 * s1) as f64 / a) as u32;
    let q = ((256 * centred) as f64 / a) as u32;
    let std16 = (q as f64).sqrt() as u32;
    let entropy = (total.saturating_sub(acc) as f64 / a) as u32;
    [mean16, std16, entropy]
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn feature_row<const L: usize>(
    p: &Prepared,
    c: usize,
    row: &Windows<L>,
    y: usize,
    height: usize,
    out: &FeatureOut,
    count: &mut [u32],
) {
    let (width, bins) = (row.counts.len(), p.spec.bins as usize);
    let (n, pairs) = (width * height, width.div_ceil(2));
    let (hist, stats) = (out.hists[c], out.stats.get(c));
    let put = |buf: &[AtomicU32], i: usize, v: u32| buf[i].store(v, Relaxed);
    row.slide(|x, win, s1, s2| {
        for (b, &k) in win.iter().enumerate().take(bins) {
            let word = &hist[(b * height + y) * pairs + x / 2];
            if x % 2 == 0 {
                word.store(k as u32, Relaxed);
            } else {
                word.store(word.load(Relaxed) | ((k as u32) << 16), Relaxed);
            }
        }
        let q = y * width + x;
        if let Some(stats) = stats {
            let counts = win.iter().take(bins).map(|&k| k as u32);
            let [mean16, std16, ent] = window_stats::stats(p.area, s1, s2, counts, &p.nlogn[..]);
            put(stats, q, mean16);
            put(stats, n + q, std16);
            put(stats, 2 * n + q, ent);
        }
        match p.tests[c] {
            ChannelTest::None => {}
            ChannelTest::Outlier { lo, hi, stats } => {
                let mut bad = 0u32;
                for b in 0..bins {
                    bad += u32::from(win[b] < lo[b] || win[b] > hi[b]);
                }
                bad += u32::from(stats.mean.fails(s1));
                bad += u32::from(stats.std.fails(centred(p, s1, s2)));
                bad += u32::from(stats.entropy.fails(entropy_sum(&p.nlogn, win, bins)));
                count[x] += bad;
            }
            ChannelTest::Distance { scaled, fence } => {
                let d = distance(win, &scaled);
                put(out.distances[c], q, d);
                count[x] += u32::from(fence.fails(d));
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The f64 statistics equal `window_stats::stats` at every area, at
    /// every mean, at the quotients either side of each multiple of the
    /// area for the deviation and the entropy, and either side of each
    /// square for the root.
    #[test]
    fn statistics_in_f64_equal_the_reference_at_every_boundary() {
        use crate::cpu::common::isqrt;
        let table = nlogn_table(961);
        for w in (3..=31u32).step_by(2) {
            let area = w * w;
            let total = table[area as usize];
            for s1 in 0..=255 * area {
                let [m, _, _] = stats_f64(area, total, s1, 0, total);
                assert_eq!(m, (16 * s1) / area, "area {area}, S1 {s1}");
            }
            // The deviation: C from 0 to 2^18, the largest 2^16, and either
            // side of each C where the quotient 256·C / A reaches a square.
            let top_c = u32::MAX / 256;
            let squares = (0..=65535u64).flat_map(|j| {
                let c0 = (j * j * area as u64).div_ceil(256);
                [c0.saturating_sub(1), c0, c0 + 1]
            });
            let cs = (0..1u64 << 18)
                .chain(top_c as u64 - 65535..=top_c as u64)
                .chain(squares)
                .filter(|&c| c <= top_c as u64);
            for c in cs.map(|c| c as u32) {
                let [_, sd, _] = stats_f64(area, total, 0, c, total);
                assert_eq!(sd, isqrt((256 * c) / area), "area {area}, C {c}");
            }
            // The entropy: its dividend T[A] − acc either side of each multiple of A.
            for k in 0..=total / area + 1 {
                for v in [k * area, k * area + 1, (k * area).wrapping_sub(1)] {
                    if v <= total {
                        let [_, _, e] = stats_f64(area, total, 0, 0, total - v);
                        assert_eq!(e, v / area, "area {area}, dividend {v}");
                    }
                }
            }
        }
        // The root at every square and its neighbours up to 2^32 − 1.
        for r in 1..=65535u64 {
            for q in [r * r - 1, r * r, (r * r + 1).min(u32::MAX as u64)] {
                assert_eq!(((q as u32) as f64).sqrt() as u32, isqrt(q as u32), "q {q}");
            }
        }
    }

    /// The AVX2 bin and entropy tests against the portable ones, on random
    /// windows at every bin count, with fences at the windows' own values
    /// (a test one off at a boundary shows) and the empty and open fences.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn avx2_bin_and_entropy_tests_equal_the_portable_ones() {
        if !avx2_detected() {
            eprintln!("no AVX2 on this CPU: the portable build is the one that runs");
            return;
        }
        fn case<const L: usize>(bins: usize, seed: u64) {
            let table = nlogn_table(961);
            let mut nlogn = Box::new([0u32; 1024]);
            nlogn[..table.len()].copy_from_slice(&table);
            let mut rng = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
            let mut next = |m: u32| {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                (rng % m as u64) as u32
            };
            let area = [9, 225, 961][next(3) as usize];
            let wins: Vec<[u16; L]> = (0..200)
                .map(|_| {
                    let mut w = [0u16; L];
                    for _ in 0..area {
                        let spread = 1 + next(bins as u32);
                        w[next(spread) as usize] += 1;
                    }
                    w
                })
                .collect();
            let sums: Vec<u32> = wins.iter().map(|w| entropy_sum(&nlogn, w, bins)).collect();
            let (mut lo, mut hi) = ([0u16; MAX_LANES], [u16::MAX; MAX_LANES]);
            for b in 0..bins {
                let (a, c) = (wins[0][b], wins[1][b]);
                (lo[b], hi[b]) = (a.min(c), a.max(c));
            }
            let (a, c) = (sums[2], sums[3]);
            let fences = [
                QFence {
                    lo: a.min(c),
                    hi: a.max(c),
                },
                QFence {
                    lo: sums[4],
                    hi: sums[4],
                },
                QFence::EMPTY,
                QFence {
                    lo: 0,
                    hi: u32::MAX,
                },
            ];
            for fence in fences {
                let mut want = vec![0u32; wins.len()];
                portable_bins_and_entropy(&wins, bins, (&lo, &hi), fence, &nlogn, &mut want);
                let mut got = vec![0u32; wins.len()];
                // SAFETY: AVX2 was detected above.
                unsafe {
                    avx2::bins_and_entropy(
                        wins.as_flattened(),
                        L,
                        bins,
                        (&lo, &hi),
                        fence,
                        &nlogn,
                        &mut got,
                    )
                };
                assert_eq!(got, want, "{bins} bins, {L} lanes, fence {fence:?}");
            }
        }
        for bins in 2..=32 {
            for seed in 0..4 {
                match bins {
                    0..=8 => case::<8>(bins, seed),
                    9..=16 => case::<16>(bins, seed),
                    _ => case::<32>(bins, seed),
                }
            }
        }
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx2_channel_bytes_equal_the_reference_for_every_colour() {
        if !avx2_detected() {
            eprintln!("no AVX2 on this CPU: the portable build is the one that runs");
            return;
        }
        for r in 0..256u32 {
            let src: Vec<u32> = (0..65536u32).map(|gb| r | (gb << 8)).collect();
            let mut dst = vec![[0u8; 4]; src.len()];
            let mut hi = dst.clone();
            // SAFETY: AVX2 was detected above.
            unsafe { avx2::channel_bytes(true, &mut dst, &src) };
            unsafe { avx2::channel_bytes(false, &mut hi, &src) };
            for ((&px, d), e) in src.iter().zip(&dst).zip(&hi) {
                let [h, s, v] = crate::cpu::colour::hsv(px & 255, (px >> 8) & 255, px >> 16);
                assert_eq!(*d, [h as u8, s as u8, v as u8, 0], "rgb {px:06x}");
                let i = hsv_word(px) >> 24;
                assert_eq!(*e, [h as u8, i as u8, 0, 0], "rgb {px:06x}: H and I");
            }
        }
    }

    #[test]
    fn hsv_in_f32_equals_the_reference_for_every_colour() {
        for r in 0..256u32 {
            for g in 0..256u32 {
                for b in 0..256u32 {
                    assert_eq!(
                        super::hsv_f32(r, g, b),
                        crate::cpu::colour::hsv(r, g, b),
                        "rgb {r} {g} {b}"
                    );
                }
            }
        }
    }
}

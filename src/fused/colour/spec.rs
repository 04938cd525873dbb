//! What a colour plan computes (`ColourSpec`) and its reference data
//! transformed once for the pass (`Prepared`): per channel the bins'
//! fences as u16 lanes, the statistics' fences moved onto the sums the
//! pass holds (`fences`), or the bottom histogram scaled for the L1
//! distance; the bin of every channel value; the n·log2 n table.

use crate::fixed::nlogn_table;
use crate::fused::fences::{Divider, QFence, StatFences};
use crate::fused::simd;
use crate::twin::hist_columns::bin_of;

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

/// One channel's test, transformed for the pass.
#[derive(Clone, Copy, Debug)]
pub(super) enum ChannelTest {
    /// No test (a features run).
    None,
    /// Each bin's count against [lo, hi] (lanes past the bins [0, 65535]),
    /// and the statistics' fences on the held sums.
    Outlier {
        lo: [u16; MAX_LANES],
        hi: [u16; MAX_LANES],
        stats: StatFences,
    },
    /// The L1 distance of the window's counts (shifted left 16 bits) to
    /// the bottom histogram's words times the area, against the fence.
    Distance {
        scaled: [u32; MAX_LANES],
        fence: QFence,
    },
}

/// A colour spec with its reference data transformed for the pass (made
/// once per reference: the engine's reference data changes only then).
pub struct Prepared {
    /// What the pass computes.
    pub(super) spec: ColourSpec,
    /// The reference data it was made from.
    refdata: Vec<u32>,
    /// Per channel, its test.
    pub(super) tests: Vec<ChannelTest>,
    /// The window's area A.
    pub(super) area: u32,
    /// Division by A.
    pub(super) divider: Divider,
    /// The reference's n·log2 n table (`fixed::nlogn_table`) up to the
    /// largest window area, 0 past it: 1024 entries, so that a count
    /// masked to 10 bits indexes it without a bounds check.
    pub(super) nlogn: Box<[u32; 1024]>,
    /// Per channel, the bin of each value.
    pub(super) luts: Vec<[u8; 256]>,
    /// Whether the pass runs its AVX2 build.
    pub(super) avx2: bool,
}

/// A bin count's fence bound as a u16 lane (counts are below 2^16).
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
            avx2: simd::avx2_enabled(),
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

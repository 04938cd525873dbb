//! Plans: the exact sequence of kernel dispatches, with their uniforms and
//! buffers, that turns one frame into features (and, for a front frame, a
//! mask). Both backends execute the same plan, so they run the same kernels
//! in the same order on buffers of the same sizes. This module holds the
//! plan's data and the `Builder` with the building blocks shared by the
//! method recipes; which blocks a plan uses is the recipes' business
//! (`methods`), so nothing here knows a method.
//!
//! Per frame, a plan reads two inputs: the packed RGB frame and the
//! reference data (fences, bottom histograms, the edge threshold), laid out
//! as its `RefLayout` says.

mod builder;
mod rows;

pub use builder::Builder;
pub use rows::halo;

use crate::kernels::{Kernel, UNIFORM_WORDS};
use crate::uniform::Uniform;

/// Index of a buffer in a plan.
pub type BufId = usize;

pub use crate::frame::{check_size, MAX_PIXELS, MAX_SIDE};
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
    pub params: [u32; UNIFORM_WORDS],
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

    /// The input buffers, in binding order.
    pub fn inputs(&self) -> &[BufId] {
        &self.buffers[..self.buffers.len() - 1]
    }

    /// The output buffer.
    pub fn output(&self) -> BufId {
        *self.buffers.last().expect("a step has an output")
    }

    /// The uniform as the kernel's typed parameter struct.
    pub fn typed<P: Uniform>(&self) -> P {
        crate::kernels::typed(&self.params)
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

/// Where the per-frame reference values sit in the refdata buffer: the
/// (lo, hi) fences of the tested features at words 0..2·fences, then
/// `extra` words a method fills as it documents (bottom histograms,
/// Ulrich's trapezoid counts and thresholds), then the edge threshold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RefLayout {
    /// Tested features: (lo, hi) pairs at 0..2 * fences.
    pub fences: u32,
    /// First word after the fences (the method's extra words).
    pub q_base: u32,
    /// Word of the edge threshold.
    pub thr_index: u32,
    /// Where the layout has them: the words of (first row of the rows the
    /// plan runs on, the whole frame's height), which the engine writes
    /// before each run (`placed`).
    pub rows: Option<u32>,
    /// Total words.
    pub len: u32,
}

impl RefLayout {
    /// The layout of `fences` fence pairs followed by `extra` words.
    pub fn new(fences: u32, extra: u32) -> RefLayout {
        let q_base = 2 * fences;
        let thr_index = q_base + extra;
        RefLayout {
            fences,
            q_base,
            thr_index,
            rows: None,
            len: thr_index + 1,
        }
    }

    /// The same layout with the two words of the rows' place in the frame
    /// after the rest.
    pub fn with_rows(self) -> RefLayout {
        RefLayout {
            rows: Some(self.len),
            len: self.len + 2,
            ..self
        }
    }

    /// The reference data of a run on the rows `first..` of a frame
    /// `height` rows high: `refdata` with the rows' words set, where the
    /// layout has them.
    pub fn placed<'a>(
        &self,
        refdata: &'a [u32],
        first: u32,
        height: u32,
    ) -> std::borrow::Cow<'a, [u32]> {
        match self.rows {
            None => std::borrow::Cow::Borrowed(refdata),
            Some(at) => {
                let mut r = refdata.to_vec();
                r[at as usize] = first;
                r[at as usize + 1] = height;
                std::borrow::Cow::Owned(r)
            }
        }
    }
}

/// A complete plan.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Frame width.
    pub width: u32,
    /// Frame height.
    pub height: u32,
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
    /// The Sobel magnitudes (plans with edgeness).
    pub gradient: Option<BufId>,
    /// All feature planes of the plan, in feature order.
    pub features: Vec<FeatureBuf>,
    /// The features the method tests, in fence order (front plans).
    pub tested: Vec<FeatureBuf>,
    /// The per-pixel outlier count (front plans).
    pub count: Option<BufId>,
    /// The mask, four pixels a word (front plans).
    pub mask: Option<BufId>,
    /// The refdata layout.
    pub layout: RefLayout,
    /// The plan's fused form, when its recipe has one (`fused`).
    pub fusion: Option<crate::fused::Fusion>,
    /// A shorter list of steps that writes the same count and mask as
    /// `steps` without any feature plane (the fused GPU tests): a backend
    /// that runs steps may run it instead when only the count and the mask
    /// are read. Its uniforms and bindings follow `steps`' in every array a
    /// backend keeps per step.
    pub mask_steps: Option<Vec<Step>>,
}

impl Plan {
    /// Bytes of all its buffers (what a backend allocates for it).
    pub fn bytes(&self) -> u64 {
        self.buffers.iter().map(|b| 4 * b.words as u64).sum()
    }

    /// The tested buffers that are not also feature buffers (distances).
    pub fn tested_only(&self) -> impl Iterator<Item = &FeatureBuf> {
        self.tested
            .iter()
            .filter(|t| !self.features.iter().any(|f| f.buf == t.buf))
    }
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
            out.push(crate::twin::common::unpack_pair(w, x));
        }
    }
    out
}

//! The fused CPU path: a method's whole front plan (or a bottom plan's
//! features) in one pass over row strips, with no feature planes in
//! memory, run by the fast CPU backend (`backend::fast`) in place of the
//! plan's steps. It computes exactly what the scalar reference computes,
//! in another order and form: the window histograms and sums by the same
//! sliding sums, and the tests against fences transformed onto the sums
//! the pass holds (`fences`). docs/SPEC.md, "The fused CPU path", states
//! the forms and why they are equal; the exactness suite holds the mask,
//! the counts and every feature plane to the reference.
//!
//! A plan that has a fused form says so (`Plan::fusion`, set by its recipe);
//! the others run on the reference's kernels.

pub mod blur;
pub mod cnn;
pub mod colour;
pub mod edges;
pub mod fences;
pub mod laws;
pub mod pixels;
pub mod simd;
pub mod strips;
pub mod trees;

use colour::ColourSpec;
pub use simd::avx2_enabled;

/// Index of a buffer in a plan (as `plan::BufId`).
pub type BufId = usize;

/// A plan's fused form.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Fusion {
    /// A colour family's features and, on a front plan, its tests.
    Colour(ColourFusion),
    /// The Laws family's maps and, on a front plan, its tests.
    Laws(LawsFusion),
    /// The edgeness and its test, on an edges front plan.
    Edges(EdgesFusion),
    /// Families' features inside a longer plan: each fused pass writes its
    /// family's feature buffers in place of the plan's steps it names, and
    /// every other step runs as planned.
    Features(Vec<FusedFeatures>),
}

/// One family's fused pass inside a longer plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FusedFeatures {
    /// The pass (with no tests).
    pub pass: FeaturePass,
    /// The steps it replaces (the family's feature steps, in order).
    pub steps: std::ops::Range<usize>,
}

/// A fused features pass.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FeaturePass {
    /// A colour family's histograms and statistics (`ColourTest::None`).
    Colour(ColourFusion),
    /// The Laws maps (`max_outliers` None).
    Laws(LawsFusion),
}

/// The fused form of a Laws plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LawsFusion {
    /// What the pass computes.
    pub spec: laws::LawsSpec,
    /// The maps buffer (9 planes of W·H).
    pub maps: BufId,
    /// On a front plan, floor where at most this many maps fail their
    /// fences (the reference data's first 9 pairs); None on a features run.
    pub max_outliers: Option<u32>,
}

/// The fused form of an edges plan: a front plan's pass and test, or a
/// bottom plan's distributions (`Backend::distributions`; its
/// `max_outliers` unused).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EdgesFusion {
    /// What the pass computes.
    pub spec: edges::EdgesSpec,
    /// The edgeness buffer (one plane of W·H).
    pub edgeness: BufId,
    /// Floor where at most this many tests fail (the reference data's
    /// first pair, on the edgeness).
    pub max_outliers: u32,
    /// The reference data's word of the edge threshold T.
    pub thr_index: u32,
}

/// The fused form of a colour plan: what it computes and into which of the
/// plan's buffers each product goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColourFusion {
    /// What the pass computes.
    pub spec: ColourSpec,
    /// Floor where at most this many tests fail.
    pub max_outliers: u32,
    /// Per channel, the window histogram buffer.
    pub hists: Vec<BufId>,
    /// Per channel, the statistics buffer (mean, std, entropy planes).
    pub stats: Vec<BufId>,
    /// Per channel, the distance buffer (distance tests only).
    pub distances: Vec<BufId>,
}

/// Mask bytes (255 floor, 0 obstacle, a byte a pixel) as the plan's mask
/// words, four pixels a word, pixel 4w+k in byte k.
pub fn pack_mask(bytes: &[u8]) -> Vec<u32> {
    bytes
        .chunks(4)
        .map(|c| {
            let mut w = [0u8; 4];
            w[..c.len()].copy_from_slice(c);
            u32::from_le_bytes(w)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn masks_pack_as_the_mask_kernel_does() {
        assert_eq!(
            super::pack_mask(&[255, 0, 0, 255, 255]),
            vec![0xff00_00ff, 0xff]
        );
    }
}

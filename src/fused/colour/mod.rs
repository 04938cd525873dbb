//! The fused pass of the colour families (HSV, RGB): for each row of a
//! strip, the column histograms and column sums of every channel are slid
//! down one row (the entering row added, the leaving one subtracted), the
//! window histogram and sums slid along the row, and each pixel's tests
//! made at once against the transformed fences, while the row is in L1.
//! No feature plane is written unless features are asked for. Bin counts
//! live in lanes of u16 (`L` of them, at least the bin count), so that the
//! slide and the bin tests are plain loops over short arrays that the
//! compiler turns into vector code.
//!
//! The pass in files, one job each:
//! - `spec`: what a plan computes and its reference data prepared once;
//! - `planes`: the frame's channel values in bytes, before the strips;
//! - `workspace`: the memory kept between frames, a frame's start;
//! - `strip`: the strip pass, slid down its rows, at the lanes the bins need;
//! - `sliding`: a row's window counts and sums from its columns;
//! - `outliers`: a row's front tests against the transformed fences;
//! - `mask`, `features`, `distributions`: the three runs (a front frame's
//!   mask, the feature buffers, a bottom frame's value distributions);
//! - `avx2`: the AVX2 build, chosen at run time.

#[cfg(target_arch = "x86_64")]
mod avx2;
mod distributions;
mod features;
mod mask;
mod outliers;
mod planes;
mod sliding;
mod spec;
mod strip;
mod workspace;

pub use distributions::{distributions, Distributions};
pub use features::{features, into_words, zeroed, FeatureOut};
pub use mask::run;
pub use planes::hsv_f32;
pub use spec::{ColourSpec, ColourTest, Prepared, MAX_LANES};
pub use workspace::{Scratch, Workspace};

//! What a front run returns: the `Output` it reads back, the
//! `Segmentation` it makes, and the `Submitted` token between the two steps.

use crate::methods::PlanKey;
use std::time::Instant;

/// What a segmentation reads back besides the mask.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Output {
    /// The per-pixel count of failed tests.
    pub counts: bool,
    /// Every feature plane, named.
    pub features: bool,
}

impl Output {
    /// The mask only (what a live loop needs).
    pub const MASK: Output = Output {
        counts: false,
        features: false,
    };
    /// The mask and the counts (threshold sweeps).
    pub const COUNTS: Output = Output {
        counts: true,
        features: false,
    };
    /// Everything (inspection, `segment --features`).
    pub const ALL: Output = Output {
        counts: true,
        features: true,
    };
}

/// The result of segmenting one front frame.
#[derive(Clone, Debug)]
pub struct Segmentation {
    /// Width of the frame.
    pub width: u32,
    /// Height of the frame.
    pub height: u32,
    /// 255 floor, 0 obstacle, one byte a pixel (after the floor-region rule).
    pub mask: Vec<u8>,
    /// With `Output::counts`: failed tests per pixel (else empty).
    pub outliers: Vec<u32>,
    /// With `Output::features`: every feature plane, named, one value a pixel.
    pub features: Vec<(String, Vec<u32>)>,
    /// The capture time of the frame it came from.
    pub captured: Option<Instant>,
}

/// A front frame submitted and not yet collected (`Engine::collect`).
#[must_use = "a submitted run must be collected"]
#[derive(Debug)]
pub struct Submitted {
    pub(super) key: PlanKey,
    /// Its place in the order of submission.
    pub(super) seq: u64,
    /// The frame's height (the plan's, or more when it ran in bands).
    pub(super) height: u32,
    pub(super) output: Output,
    pub(super) captured: Option<Instant>,
    /// The frame's attitude, for the `below-horizon` floor region.
    pub(super) attitude: Option<crate::camera::Attitude>,
}

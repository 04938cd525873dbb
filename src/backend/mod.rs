//! The backend trait: something that executes plans. The scalar CPU
//! reference (`scalar`) and the GPU (`crate::gpu`) implement it; the
//! engine chooses one and drives it. A backend keeps per-plan resources
//! (buffers, bind groups) under the plan's id until the engine, which owns
//! the one plan cache, releases them.
//!
//! A run is two steps, so that a live loop can work while a GPU does:
//! `submit` writes the inputs and starts every step (on a GPU it returns
//! without waiting), `collect` waits and returns the buffers asked for.
//! One run is in flight at a time, or up to `depth` on a GPU (collected
//! in order).

pub mod fast;
pub mod scalar;

use crate::error::Result;
use crate::floor::ValueHist;
use crate::plan::{BufId, Plan};

/// One buffer's contents after one step, recorded when tracing.
#[derive(Clone, Debug)]
pub struct TraceEntry {
    /// Index of the step in the plan.
    pub step: usize,
    /// The step's label.
    pub label: String,
    /// The name of the buffer the step wrote.
    pub buffer: String,
    /// The buffer's words after the step.
    pub data: Vec<u32>,
}

/// The output buffer of every step, in order.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// One entry per step.
    pub entries: Vec<TraceEntry>,
}

/// The error of a submit while a run is in flight (`pending`), shared by
/// every backend.
pub fn idle_for_submit<T>(pending: &Option<T>) -> Result<()> {
    if pending.is_some() {
        return Err(crate::error::Error::Backend(
            "submit: a run is already in flight; collect it first".into(),
        ));
    }
    Ok(())
}

/// Identifies a plan to a backend: the engine gives each plan it builds a
/// new id, so resources kept under an id always match their plan.
pub type PlanId = u64;

/// The kinds of backend, as tests and reports tell them apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BackendKind {
    /// The scalar CPU reference (`scalar`): every step, the oracle.
    Reference,
    /// The fast CPU path (`fast`): fused passes; only masks, counts and
    /// features are its own, not the plan's intermediate buffers.
    Fast,
    /// A GPU adapter (`crate::gpu`), hardware or software: every step.
    Gpu,
}

impl BackendKind {
    /// The short name, as `--backend` spells it and test names carry it.
    pub fn name(self) -> &'static str {
        match self {
            BackendKind::Reference => "reference",
            BackendKind::Fast => "fast",
            BackendKind::Gpu => "gpu",
        }
    }

    /// Whether the backend runs each of a plan's steps, so that its traces
    /// and intermediate buffers are its own (the fast path fuses them).
    pub fn runs_the_steps(self) -> bool {
        self != BackendKind::Fast
    }
}

/// Executes plans.
pub trait Backend: Send {
    /// Which kind of backend this is.
    fn kind(&self) -> BackendKind;

    /// What runs the plans, e.g. `cpu (scalar reference)` or the adapter's name and driver.
    fn name(&self) -> String;

    /// Writes this frame's `rgb` and `refdata` and starts every step of
    /// `plan`; `collect` then returns the `read` buffers, in that order.
    /// An error if a run is already in flight.
    fn submit(
        &mut self,
        id: PlanId,
        plan: &Plan,
        rgb: &[u32],
        refdata: &[u32],
        read: &[BufId],
    ) -> Result<()>;

    /// Waits for the submitted run and returns the buffers it was asked for.
    /// An error if nothing was submitted.
    fn collect(&mut self) -> Result<Vec<Vec<u32>>>;

    /// Runs the plan and records the output buffer of every step as that
    /// step leaves it (on a GPU, one submission per step).
    fn trace(&mut self, id: PlanId, plan: &Plan, rgb: &[u32], refdata: &[u32]) -> Result<Trace>;

    /// Runs the plan once more step by step, waiting after each, and returns
    /// each step's label and wall time in milliseconds (for profiling only;
    /// a GPU also times the plan's count-and-mask list, labelled so).
    fn profile(
        &mut self,
        id: PlanId,
        plan: &Plan,
        rgb: &[u32],
        refdata: &[u32],
    ) -> Result<Vec<(String, f64)>>;

    /// Runs the plan on several frames of its size with the same reference
    /// data and returns, frame by frame, the `read` buffers. By default one
    /// run after another; a GPU records every frame in one command buffer
    /// and submits it once. An error if a run is in flight.
    fn run_batch(
        &mut self,
        id: PlanId,
        plan: &Plan,
        frames: &[&[u32]],
        refdata: &[u32],
        read: &[BufId],
    ) -> Result<Vec<Vec<Vec<u32>>>> {
        frames
            .iter()
            .map(|rgb| {
                self.submit(id, plan, rgb, refdata, read)?;
                self.collect()
            })
            .collect()
    }

    /// The value distributions of a bottom plan's features and its
    /// whole-frame summaries, where the backend makes them without the
    /// plan's steps (the fast path's fused passes); None where the engine
    /// is to read the planes and count.
    fn distributions(
        &mut self,
        _id: PlanId,
        _plan: &Plan,
        _rgb: &[u32],
    ) -> Result<Option<Distributions>> {
        Ok(None)
    }

    /// Whether a run of the plan allocates the plan's buffers (the
    /// reference and a GPU do; the fast path's fused passes do not), so
    /// that a large frame is better run in row bands.
    fn allocates(&self, _plan: &Plan) -> bool {
        true
    }

    /// Runs the backend holds in flight at once (`submit` before the last
    /// `collect`): 1, or a GPU's `gpu::DEPTH`.
    fn depth(&self) -> usize {
        1
    }

    /// The most bytes the backend holds in one buffer (a GPU adapter's
    /// storage-binding and buffer limits); None where any size fits. The
    /// engine runs a frame whose plan has a larger buffer in row bands.
    fn buffer_limit(&self) -> Option<u64> {
        None
    }

    /// Frees what the backend keeps for a plan.
    fn release(&mut self, id: PlanId);
}

/// What `Backend::distributions` gives: per feature of the plan, in its
/// order, how often each value occurs; per channel, the frame's pixels in
/// each bin.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Distributions {
    /// Per feature, its values' distribution.
    pub features: Vec<ValueHist>,
    /// Per channel, the whole frame's bin counts.
    pub whole_hist: Vec<Vec<u64>>,
    /// An edges frame's Σ of its Sobel magnitudes (else 0).
    pub gradient_sum: u64,
    /// An edges frame's pixels at or over its own threshold (else 0).
    pub edge_pixels: u64,
    /// A Laws frame's sum of each map (else empty).
    pub map_sums: Vec<u64>,
}

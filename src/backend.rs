//! The backend trait: something that executes a plan. The CPU reference
//! and the GPU implement it; `engine` chooses one and drives it.

use crate::error::Result;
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

/// Executes plans.
pub trait Backend {
    /// What runs the plans, e.g. `cpu (scalar reference)` or the adapter's name and driver.
    fn name(&self) -> String;

    /// Runs every step of `plan` on this frame's `rgb` and `refdata` and
    /// returns the contents of the `read` buffers, in that order. With a
    /// trace, records the output buffer of every step as well.
    fn execute(
        &mut self,
        plan: &Plan,
        rgb: &[u32],
        refdata: &[u32],
        read: &[BufId],
        trace: Option<&mut Trace>,
    ) -> Result<Vec<Vec<u32>>>;

    /// Runs the plan once more step by step, waiting after each, and returns
    /// each step's label and wall time in milliseconds (for profiling only).
    fn profile(&mut self, plan: &Plan, rgb: &[u32], refdata: &[u32]) -> Result<Vec<(String, f64)>>;
}

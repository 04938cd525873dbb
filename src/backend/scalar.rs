//! The scalar CPU backend: runs plans with the twins in `cpu/`, one
//! dispatch after the other, exactly as the shaders would. It is the
//! oracle every other backend is compared with. Buffers are kept per plan
//! (zeroed at creation, as the GPU creates them) until released.

use super::{Backend, PlanId, Trace, TraceEntry};
use crate::error::{Error, Result};
use crate::plan::{BufId, Plan, Step};
use std::collections::HashMap;

/// Runs plans on the CPU with the scalar twins.
#[derive(Default)]
pub struct ScalarBackend {
    plans: HashMap<PlanId, Vec<Vec<u32>>>,
    pending: Option<Vec<Vec<u32>>>,
}

impl ScalarBackend {
    /// A scalar backend.
    pub fn new() -> Self {
        Self::default()
    }

    /// The plan's buffers with this frame's inputs written.
    fn prepare(
        &mut self,
        id: PlanId,
        plan: &Plan,
        rgb: &[u32],
        refdata: &[u32],
    ) -> &mut Vec<Vec<u32>> {
        let buffers = self.plans.entry(id).or_insert_with(|| {
            let mut b: Vec<Vec<u32>> = plan.buffers.iter().map(|b| vec![0u32; b.words]).collect();
            for (id, data) in &plan.statics {
                b[*id].copy_from_slice(data);
            }
            b
        });
        buffers[plan.rgb].copy_from_slice(rgb);
        buffers[plan.refdata].copy_from_slice(refdata);
        buffers
    }
}

/// Buffers a fast pass computed in place of a range of a plan's steps.
pub struct Fill {
    /// The steps left out.
    pub steps: std::ops::Range<usize>,
    /// What they would have written.
    pub buffers: Vec<(BufId, Vec<u32>)>,
}

/// Runs one step on CPU buffers: the output is taken out of the pool while
/// the inputs are borrowed, as a dispatch binds them.
pub fn run_step(step: &Step, buffers: &mut [Vec<u32>]) {
    bind(step, buffers, |inputs, out| {
        step.kernel.run_twin(&step.params, inputs, out)
    });
}

/// Calls `run` with a step's inputs (in binding order) borrowed and its
/// output taken out of the pool, then puts the output back.
pub fn bind(step: &Step, buffers: &mut [Vec<u32>], run: impl FnOnce(&[&[u32]], &mut [u32])) {
    let out_id = step.output();
    let mut out = std::mem::take(&mut buffers[out_id]);
    let inputs: Vec<&[u32]> = step
        .inputs()
        .iter()
        .map(|&b| buffers[b].as_slice())
        .collect();
    run(&inputs, &mut out);
    buffers[out_id] = out;
}

impl ScalarBackend {
    /// Runs a plan's steps with `run` in place of `run_step` (the fast
    /// path's faster forms of some kernels; `run` must compute exactly
    /// what `run_step` does), leaving out the steps of each fill, whose
    /// buffers the fill gives (what those steps would have written).
    #[allow(clippy::too_many_arguments)]
    pub fn submit_with(
        &mut self,
        id: PlanId,
        plan: &Plan,
        rgb: &[u32],
        refdata: &[u32],
        read: &[BufId],
        run: fn(&Step, &mut [Vec<u32>]),
        mut fills: Vec<Fill>,
    ) -> Result<()> {
        super::idle_for_submit(&self.pending)?;
        let buffers = self.prepare(id, plan, rgb, refdata);
        for (i, step) in plan.steps.iter().enumerate() {
            if let Some(fill) = fills.iter_mut().find(|f| f.steps.contains(&i)) {
                // At the fill's first step its buffers go in; the rest of
                // its steps are skipped.
                for (b, words) in fill.buffers.drain(..) {
                    buffers[b] = words;
                }
                continue;
            }
            run(step, buffers);
        }
        self.pending = Some(read.iter().map(|&b| buffers[b].clone()).collect());
        Ok(())
    }
}

impl Backend for ScalarBackend {
    fn kind(&self) -> crate::backend::BackendKind {
        crate::backend::BackendKind::Reference
    }

    fn name(&self) -> String {
        "cpu (scalar reference)".to_string()
    }

    fn submit(
        &mut self,
        id: PlanId,
        plan: &Plan,
        rgb: &[u32],
        refdata: &[u32],
        read: &[BufId],
    ) -> Result<()> {
        self.submit_with(id, plan, rgb, refdata, read, run_step, Vec::new())
    }

    fn collect(&mut self) -> Result<Vec<Vec<u32>>> {
        self.pending
            .take()
            .ok_or_else(|| Error::Backend("collect: nothing was submitted".into()))
    }

    fn trace(&mut self, id: PlanId, plan: &Plan, rgb: &[u32], refdata: &[u32]) -> Result<Trace> {
        let buffers = self.prepare(id, plan, rgb, refdata);
        let mut trace = Trace::default();
        for (i, step) in plan.steps.iter().enumerate() {
            run_step(step, buffers);
            let out = step.output();
            trace.entries.push(TraceEntry {
                step: i,
                label: step.label.clone(),
                buffer: plan.buffers[out].name.clone(),
                data: buffers[out].clone(),
            });
        }
        Ok(trace)
    }

    fn profile(
        &mut self,
        id: PlanId,
        plan: &Plan,
        rgb: &[u32],
        refdata: &[u32],
    ) -> Result<Vec<(String, f64)>> {
        let buffers = self.prepare(id, plan, rgb, refdata);
        let mut out = Vec::new();
        for step in &plan.steps {
            let start = std::time::Instant::now();
            run_step(step, buffers);
            out.push((step.label.clone(), start.elapsed().as_secs_f64() * 1e3));
        }
        Ok(out)
    }

    fn release(&mut self, id: PlanId) {
        self.plans.remove(&id);
    }
}

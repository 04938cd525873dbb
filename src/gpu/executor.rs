//! Runs plans on the GPU. Pipelines are created once per kernel from the
//! kernel table (`pipelines`); buffers, uniforms, bind groups and read-back
//! buffers once per plan (`resources`), kept under the plan's id until the
//! engine releases it. Per frame, `submit` only writes the frame and the
//! reference data, records the dispatches and the copies to the read-back
//! buffers in one command buffer, submits it and asks for the mappings;
//! `collect` waits for them. `run_batch`, `trace` and `profile` are here too.

use super::context::GpuContext;
use super::pipelines::{build_pipelines, Pipeline};
use super::resources::{all_steps, GpuPlan};
use crate::backend::{Backend, PlanId, Trace, TraceEntry};
use crate::error::{Error, Result};
use crate::kernels::{Kernel, WORKGROUP};
use crate::plan::{BufId, Plan};
use std::collections::HashMap;
use std::sync::mpsc;

/// Largest workgroup count used in x; larger dispatches wrap into y.
const MAX_GROUPS_X: u32 = 32768;

/// A submitted run: the plan, its submission and its read-back buffers
/// being mapped (handles of its own, so that a run behind it that fails
/// and drops the plan leaves this one whole).
struct Pending {
    plan: PlanId,
    backs: Vec<wgpu::Buffer>,
    index: wgpu::SubmissionIndex,
    mapped: Mapped,
}

/// Runs a GPU keeps in flight at once: frame N+1's upload and dispatches
/// are queued while frame N computes or is read back.
pub const DEPTH: usize = 2;

/// Hears, for each buffer asked to map, its index and the outcome.
type Mapped = mpsc::Receiver<(usize, std::result::Result<(), wgpu::BufferAsyncError>)>;

/// Asks for every buffer to be mapped for reading. The senders live only
/// in the callbacks, so a mapping that can never complete shows as a
/// closed channel, not a wait without end.
fn map_all<'a>(buffers: impl Iterator<Item = &'a wgpu::Buffer>) -> Mapped {
    let (tx, rx) = mpsc::channel();
    for (i, b) in buffers.enumerate() {
        let tx = tx.clone();
        b.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send((i, r));
        });
    }
    rx
}

/// The steps of a run that reads `read` (indices into `all_steps`): the
/// fused tests when only the count and the mask are read, else the plan's.
fn steps_for(plan: &Plan, read: &[BufId]) -> std::ops::Range<usize> {
    let tail = |b: &BufId| Some(*b) == plan.mask || Some(*b) == plan.count;
    match &plan.mask_steps {
        Some(short) if read.iter().all(tail) => plan.steps.len()..plan.steps.len() + short.len(),
        _ => 0..plan.steps.len(),
    }
}

/// The GPU backend.
pub struct GpuBackend {
    ctx: GpuContext,
    pipelines: HashMap<Kernel, Pipeline>,
    plans: HashMap<PlanId, GpuPlan>,
    /// Runs submitted and not collected, oldest first (at most `DEPTH`).
    pending: std::collections::VecDeque<Pending>,
}

/// Workgroups in x and y for a thread count.
pub fn grid(threads: u32) -> (u32, u32) {
    let groups = threads.div_ceil(WORKGROUP).max(1);
    let x = groups.min(MAX_GROUPS_X);
    (x, groups.div_ceil(x))
}

impl GpuBackend {
    /// Builds every kernel's pipeline on the context's device.
    pub fn new(ctx: GpuContext) -> Result<GpuBackend> {
        let pipelines = build_pipelines(&ctx.device)?;
        Ok(GpuBackend {
            ctx,
            pipelines,
            plans: HashMap::new(),
            pending: std::collections::VecDeque::new(),
        })
    }

    /// The context (device and queue) this backend runs on.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// Creates the plan's buffers, uniforms and bind groups on first use.
    fn prepare(&mut self, id: PlanId, plan: &Plan) -> Result<()> {
        if self.plans.contains_key(&id) {
            return Ok(());
        }
        let gp = GpuPlan::new(&self.ctx, &self.pipelines, plan)?;
        self.plans.insert(id, gp);
        Ok(())
    }

    /// An error while a submitted run waits to be collected.
    fn idle(&self) -> Result<()> {
        if !self.pending.is_empty() {
            return Err(Error::Backend(
                "a run is in flight; collect it first".into(),
            ));
        }
        Ok(())
    }

    fn new_encoder(&self) -> wgpu::CommandEncoder {
        self.ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("groundseg frame"),
            })
    }

    /// Records the dispatches of steps `range` of a prepared plan, indices
    /// into `all_steps` (`plan.steps`, then `plan.mask_steps`).
    fn dispatch(
        &self,
        id: PlanId,
        plan: &Plan,
        encoder: &mut wgpu::CommandEncoder,
        range: std::ops::Range<usize>,
    ) {
        let gp = &self.plans[&id];
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("groundseg"),
            timestamp_writes: None,
        });
        let steps: Vec<&crate::plan::Step> = all_steps(plan).collect();
        for i in range {
            let step = steps[i];
            pass.set_pipeline(&self.pipelines[&step.kernel].pipeline);
            pass.set_bind_group(0, &gp.bind_groups[i], &[]);
            let (x, y) = grid(step.threads());
            pass.dispatch_workgroups(x, y, 1);
        }
    }

    /// Every frame in one command buffer: per frame, a copy of its input
    /// from the upload buffer into the plan's, the dispatches, and copies
    /// of the buffers read into the read-back buffers at the frame's
    /// offset; one submission, one wait. The plan is prepared.
    fn batch_once(
        &mut self,
        id: PlanId,
        plan: &Plan,
        frames: &[&[u32]],
        refdata: &[u32],
        read: &[BufId],
    ) -> Result<Vec<Vec<Vec<u32>>>> {
        let scope = self
            .ctx
            .device
            .push_error_scope(wgpu::ErrorFilter::Validation);
        self.plans.get_mut(&id).expect("prepared").make_batch(
            &self.ctx.device,
            plan,
            frames.len(),
            read,
        );
        let frame_bytes = 4 * plan.buffers[plan.rgb].words as u64;
        let gp = &self.plans[&id];
        let batch = gp.batch.as_ref().expect("made above");
        let queue = &self.ctx.queue;
        for (i, rgb) in frames.iter().enumerate() {
            queue.write_buffer(
                &batch.upload,
                i as u64 * frame_bytes,
                bytemuck::cast_slice(rgb),
            );
        }
        queue.write_buffer(&gp.buffers[plan.refdata], 0, bytemuck::cast_slice(refdata));
        let mut encoder = self.new_encoder();
        for i in 0..frames.len() as u64 {
            let rgb = &gp.buffers[plan.rgb];
            encoder.copy_buffer_to_buffer(&batch.upload, i * frame_bytes, rgb, 0, frame_bytes);
            self.dispatch(id, plan, &mut encoder, steps_for(plan, read));
            for (&b, back) in read.iter().zip(&batch.backs) {
                let size = gp.buffers[b].size();
                encoder.copy_buffer_to_buffer(&gp.buffers[b], 0, back, i * size, size);
            }
        }
        queue.submit([encoder.finish()]);
        let mapped = map_all(batch.backs.iter());
        if let Some(e) = pollster::block_on(scope.pop()) {
            let what = format!("running a batch of {}x{} frames", plan.width, plan.height);
            return Err(Error::gpu(what, e));
        }
        self.wait_mapped(&mapped, batch.backs.len(), None)?;
        let mut out: Vec<Vec<Vec<u32>>> = vec![Vec::with_capacity(read.len()); frames.len()];
        for (&b, back) in read.iter().zip(&batch.backs) {
            let words = plan.buffers[b].words;
            {
                let view = back
                    .get_mapped_range(..)
                    .map_err(|e| Error::gpu("reading a batch back", e))?;
                let all = bytemuck::cast_slice::<u8, u32>(&view);
                for (i, frame) in out.iter_mut().enumerate() {
                    frame.push(all[i * words..(i + 1) * words].to_vec());
                }
            }
            back.unmap();
        }
        Ok(out)
    }

    /// Writes the frame's inputs into a prepared plan's buffers.
    fn write_inputs(&self, id: PlanId, plan: &Plan, rgb: &[u32], refdata: &[u32]) {
        let gp = &self.plans[&id];
        let queue = &self.ctx.queue;
        queue.write_buffer(&gp.buffers[plan.rgb], 0, bytemuck::cast_slice(rgb));
        queue.write_buffer(&gp.buffers[plan.refdata], 0, bytemuck::cast_slice(refdata));
    }

    /// Adds copies of `read` into the plan's staging buffers to the
    /// encoder, submits it and asks for the mappings.
    fn submit_with_reads(
        &mut self,
        id: PlanId,
        mut encoder: wgpu::CommandEncoder,
        read: &[BufId],
    ) -> Pending {
        let device = &self.ctx.device;
        let gp = self.plans.get_mut(&id).expect("prepared");
        let slot = gp.slot;
        gp.slot = (slot + 1) % DEPTH;
        for &b in read {
            let src = &gp.buffers[b];
            let s = gp.staging.entry((b, slot)).or_insert_with(|| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("read back"),
                    size: src.size(),
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            });
            encoder.copy_buffer_to_buffer(src, 0, s, 0, src.size());
        }
        let index = self.ctx.queue.submit([encoder.finish()]);
        let backs: Vec<wgpu::Buffer> = read
            .iter()
            .map(|&b| gp.staging[&(b, slot)].clone())
            .collect();
        Pending {
            plan: id,
            mapped: map_all(backs.iter()),
            backs,
            index,
        }
    }

    /// Waits for the queue (up to submission `index`, or all of it), then
    /// for `count` mappings of `mapped`.
    fn wait_mapped(
        &self,
        mapped: &Mapped,
        count: usize,
        index: Option<wgpu::SubmissionIndex>,
    ) -> Result<()> {
        self.ctx
            .device
            .poll(wgpu::PollType::Wait {
                submission_index: index,
                timeout: None,
            })
            .map_err(|e| Error::gpu("waiting for the queue", e))?;
        for _ in 0..count {
            let (i, r) = mapped
                .recv()
                .map_err(|_| Error::gpu_failed("a read-back mapping never completed"))?;
            r.map_err(|e| Error::gpu(format!("mapping read-back buffer {i}"), e))?;
        }
        Ok(())
    }

    /// Waits for a submitted run and copies out its read-back buffers.
    fn wait(&mut self, pending: Pending) -> Result<Vec<Vec<u32>>> {
        self.wait_mapped(&pending.mapped, pending.backs.len(), Some(pending.index))?;
        let mut out = Vec::with_capacity(pending.backs.len());
        for s in &pending.backs {
            let view = s
                .get_mapped_range(..)
                .map_err(|e| Error::gpu("reading back", e))?;
            out.push(bytemuck::cast_slice::<u8, u32>(&view).to_vec());
            drop(view);
            s.unmap();
        }
        Ok(out)
    }
}

impl Backend for GpuBackend {
    fn kind(&self) -> crate::backend::BackendKind {
        crate::backend::BackendKind::Gpu
    }

    fn name(&self) -> String {
        format!("gpu: {}", self.ctx.describe())
    }

    fn submit(
        &mut self,
        id: PlanId,
        plan: &Plan,
        rgb: &[u32],
        refdata: &[u32],
        read: &[BufId],
    ) -> Result<()> {
        if self.pending.len() >= DEPTH {
            return Err(Error::Backend(format!(
                "submit: {DEPTH} runs are already in flight; collect one first"
            )));
        }
        self.prepare(id, plan)?;
        let scope = self
            .ctx
            .device
            .push_error_scope(wgpu::ErrorFilter::Validation);
        // Queued behind any run in flight: its reads of the inputs finish
        // first, and it reads back into its own slot.
        self.write_inputs(id, plan, rgb, refdata);
        let mut encoder = self.new_encoder();
        self.dispatch(id, plan, &mut encoder, steps_for(plan, read));
        let pending = self.submit_with_reads(id, encoder, read);
        if let Some(e) = pollster::block_on(scope.pop()) {
            // Its read-back buffers may yet be mapped: drop the plan's
            // resources; the next run of the plan makes them again.
            drop(pending);
            self.plans.remove(&id);
            let what = format!("running a {}x{} plan", plan.width, plan.height);
            return Err(Error::gpu(what, e));
        }
        self.pending.push_back(pending);
        Ok(())
    }

    /// Every frame in one command buffer (`batch_once`), in as few batches
    /// as the adapter's largest buffer allows; any error drops the plan's
    /// resources (the next run makes them again), as `collect` does.
    fn run_batch(
        &mut self,
        id: PlanId,
        plan: &Plan,
        frames: &[&[u32]],
        refdata: &[u32],
        read: &[BufId],
    ) -> Result<Vec<Vec<Vec<u32>>>> {
        self.idle()?;
        if frames.is_empty() {
            return Ok(Vec::new());
        }
        self.prepare(id, plan)?;
        let frame_words = read
            .iter()
            .map(|&b| plan.buffers[b].words)
            .chain([plan.buffers[plan.rgb].words])
            .max()
            .unwrap_or(1) as u64;
        let most = (self.ctx.device.limits().max_buffer_size / (4 * frame_words)).max(1) as usize;
        let mut out = Vec::with_capacity(frames.len());
        for chunk in frames.chunks(most) {
            match self.batch_once(id, plan, chunk, refdata, read) {
                Ok(o) => out.extend(o),
                Err(e) => {
                    self.plans.remove(&id);
                    return Err(e);
                }
            }
        }
        Ok(out)
    }

    fn collect(&mut self) -> Result<Vec<Vec<u32>>> {
        let pending = self
            .pending
            .pop_front()
            .ok_or_else(|| Error::Backend("collect: nothing was submitted".into()))?;
        let id = pending.plan;
        let out = self.wait(pending);
        if out.is_err() {
            // Mappings may be left behind; a run still in flight keeps
            // handles of its own read-back buffers.
            self.plans.remove(&id);
        }
        out
    }

    fn trace(&mut self, id: PlanId, plan: &Plan, rgb: &[u32], refdata: &[u32]) -> Result<Trace> {
        self.idle()?;
        self.prepare(id, plan)?;
        let scope = self
            .ctx
            .device
            .push_error_scope(wgpu::ErrorFilter::Validation);
        self.write_inputs(id, plan, rgb, refdata);
        let mut trace = Trace::default();
        // One submission per step, so that every step's output is seen
        // before a later step overwrites its buffer.
        for (i, step) in plan.steps.iter().enumerate() {
            let mut encoder = self.new_encoder();
            self.dispatch(id, plan, &mut encoder, i..i + 1);
            let out = step.output();
            let pending = self.submit_with_reads(id, encoder, &[out]);
            let data = self.wait(pending)?.remove(0);
            trace.entries.push(TraceEntry {
                step: i,
                label: step.label.clone(),
                buffer: plan.buffers[out].name.clone(),
                data,
            });
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            self.plans.remove(&id);
            let what = format!("tracing a {}x{} plan", plan.width, plan.height);
            return Err(Error::gpu(what, e));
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
        self.idle()?;
        self.prepare(id, plan)?;
        let scope = self
            .ctx
            .device
            .push_error_scope(wgpu::ErrorFilter::Validation);
        self.write_inputs(id, plan, rgb, refdata);
        let mut out = Vec::new();
        // The plan's steps, then its count-and-mask list's (what a run
        // that reads only the mask dispatches), named as such.
        let short = plan.mask_steps.iter().flatten();
        let labels = plan
            .steps
            .iter()
            .map(|s| s.label.clone())
            .chain(short.map(|s| format!("count-and-mask list: {}", s.label)));
        for (i, label) in labels.enumerate() {
            let mut encoder = self.new_encoder();
            self.dispatch(id, plan, &mut encoder, i..i + 1);
            let start = std::time::Instant::now();
            self.ctx.queue.submit([encoder.finish()]);
            self.ctx
                .device
                .poll(wgpu::PollType::Wait {
                    submission_index: None,
                    timeout: None,
                })
                .map_err(|e| Error::gpu("waiting for the queue", e))?;
            out.push((label, start.elapsed().as_secs_f64() * 1e3));
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            let what = format!("profiling a {}x{} plan", plan.width, plan.height);
            return Err(Error::gpu(what, e));
        }
        Ok(out)
    }

    fn depth(&self) -> usize {
        DEPTH
    }

    fn buffer_limit(&self) -> Option<u64> {
        let limits = self.ctx.device.limits();
        Some(
            limits
                .max_storage_buffer_binding_size
                .min(limits.max_buffer_size),
        )
    }

    fn release(&mut self, id: PlanId) {
        if self.pending.iter().any(|p| p.plan == id) {
            return; // still in flight; the engine never releases the plan it runs
        }
        self.plans.remove(&id);
    }
}

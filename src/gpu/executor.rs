//! Runs plans on the GPU. Pipelines are created once per kernel from the
//! kernel table; buffers, uniforms, bind groups and read-back buffers once
//! per plan, kept under the plan's id until the engine releases it. Per
//! frame, `submit` only writes the frame and the reference data, records
//! the dispatches and the copies to the read-back buffers in one command
//! buffer, submits it and asks for the mappings; `collect` waits for them.

use super::context::GpuContext;
use crate::backend::{Backend, PlanId, Trace, TraceEntry};
use crate::error::{Error, Result};
use crate::kernels::{Kernel, WORKGROUP};
use crate::plan::{BufId, Plan};
use std::collections::HashMap;
use std::sync::mpsc;

/// Largest workgroup count used in x; larger dispatches wrap into y.
const MAX_GROUPS_X: u32 = 32768;
/// Bytes of one step's uniform.
const UNIFORM_BYTES: u64 = 4 * crate::kernels::UNIFORM_WORDS as u64;

struct Pipeline {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
}

struct GpuPlan {
    buffers: Vec<wgpu::Buffer>,
    /// Mappable copies of the buffers read back, per buffer and slot (one
    /// per run that may be in flight), made on first read and reused.
    staging: HashMap<(BufId, usize), wgpu::Buffer>,
    /// The slot of the plan's next run.
    slot: usize,
    bind_groups: Vec<wgpu::BindGroup>,
    _uniforms: wgpu::Buffer,
    /// The last batch's upload and read-back buffers, reused by the next
    /// batch of the same length and reads.
    batch: Option<Batch>,
}

/// Buffers of a batch of `frames` frames: every frame's input in one upload
/// buffer, and per buffer read, every frame's copy in one read-back buffer.
struct Batch {
    frames: usize,
    read: Vec<BufId>,
    upload: wgpu::Buffer,
    backs: Vec<wgpu::Buffer>,
}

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

/// Every step a backend keeps resources for: the plan's steps, then its
/// shorter list for count-and-mask runs.
fn all_steps(plan: &Plan) -> impl Iterator<Item = &crate::plan::Step> {
    plan.steps.iter().chain(plan.mask_steps.iter().flatten())
}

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

fn layout_entry(binding: u32, ty: wgpu::BufferBindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// The run-time checks wgpu puts into the kernels: buffer bounds checks
/// stay; the guard around every integer division and remainder (a zero
/// divisor gives the dividend) and the counter wgpu adds to every loop are
/// left out. They cost the Laws filter two thirds of its time on lavapipe
/// (25 divisions a pixel) and change no result: no kernel divides by zero
/// (docs/SPEC.md, "Shader run-time checks"; `kernels::AUDITED_DIVISIONS`)
/// and every loop runs a bounded count.
fn runtime_checks() -> wgpu::ShaderRuntimeChecks {
    wgpu::ShaderRuntimeChecks {
        int_div_checks: false,
        force_loop_bounding: false,
        ..wgpu::ShaderRuntimeChecks::checked()
    }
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
        let device = &ctx.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut pipelines = HashMap::new();
        for &kernel in Kernel::ALL {
            let source = kernel.source();
            // SAFETY: the checks left out are the ones `runtime_checks`
            // documents: every integer divisor of every kernel is audited
            // non-zero (`kernels::AUDITED_DIVISIONS`, pinned by a test) and
            // every loop is bounded; buffer bounds checks stay on.
            let module = unsafe {
                device.create_shader_module_trusted(
                    wgpu::ShaderModuleDescriptor {
                        label: Some(kernel.name()),
                        source: wgpu::ShaderSource::Wgsl(source.into()),
                    },
                    runtime_checks(),
                )
            };
            let mut entries = vec![layout_entry(0, wgpu::BufferBindingType::Uniform)];
            for i in 0..kernel.inputs().len() {
                entries.push(layout_entry(
                    1 + i as u32,
                    wgpu::BufferBindingType::Storage { read_only: true },
                ));
            }
            entries.push(layout_entry(
                1 + kernel.inputs().len() as u32,
                wgpu::BufferBindingType::Storage { read_only: false },
            ));
            let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(kernel.name()),
                entries: &entries,
            });
            let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(kernel.name()),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(kernel.name()),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            });
            pipelines.insert(kernel, Pipeline { layout, pipeline });
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!("building the pipelines: {e}")));
        }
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
        let device = &self.ctx.device;
        let limits = device.limits();
        for b in &plan.buffers {
            let bytes = 4 * b.words as u64;
            if bytes > limits.max_storage_buffer_binding_size || bytes > limits.max_buffer_size {
                return Err(Error::FrameSize {
                    width: plan.width,
                    height: plan.height,
                    reason: format!(
                        "buffer `{}` needs {bytes} bytes, over this adapter's storage binding limit of {} bytes (fewer bins or a smaller frame fit)",
                        b.name, limits.max_storage_buffer_binding_size
                    ),
                });
            }
        }
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let usage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC;
        let buffers: Vec<wgpu::Buffer> = plan
            .buffers
            .iter()
            .map(|b| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(&b.name),
                    size: 4 * b.words as u64,
                    usage,
                    mapped_at_creation: false,
                })
            })
            .collect();
        for (id, data) in &plan.statics {
            self.ctx
                .queue
                .write_buffer(&buffers[*id], 0, bytemuck::cast_slice(data));
        }
        let slot = (limits.min_uniform_buffer_offset_alignment as u64).max(UNIFORM_BYTES);
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("uniforms"),
            size: slot * all_steps(plan).count().max(1) as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut bind_groups = Vec::with_capacity(all_steps(plan).count());
        for (i, step) in all_steps(plan).enumerate() {
            self.ctx.queue.write_buffer(
                &uniforms,
                i as u64 * slot,
                bytemuck::cast_slice(&step.params),
            );
            let mut entries = vec![wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &uniforms,
                    offset: i as u64 * slot,
                    size: wgpu::BufferSize::new(UNIFORM_BYTES),
                }),
            }];
            for (j, &b) in step.buffers.iter().enumerate() {
                entries.push(wgpu::BindGroupEntry {
                    binding: 1 + j as u32,
                    resource: buffers[b].as_entire_binding(),
                });
            }
            bind_groups.push(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(&step.label),
                layout: &self.pipelines[&step.kernel].layout,
                entries: &entries,
            }));
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!(
                "preparing a {}x{} plan: {e}",
                plan.width, plan.height
            )));
        }
        self.plans.insert(
            id,
            GpuPlan {
                buffers,
                staging: HashMap::new(),
                slot: 0,
                batch: None,
                bind_groups,
                _uniforms: uniforms,
            },
        );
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
        self.make_batch(id, plan, frames.len(), read);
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
            return Err(Error::Gpu(format!(
                "running a batch of {}x{} frames: {e}",
                plan.width, plan.height
            )));
        }
        self.wait_mapped(&mapped, batch.backs.len(), None)?;
        let mut out: Vec<Vec<Vec<u32>>> = vec![Vec::with_capacity(read.len()); frames.len()];
        for (&b, back) in read.iter().zip(&batch.backs) {
            let words = plan.buffers[b].words;
            {
                let view = back
                    .get_mapped_range(..)
                    .map_err(|e| Error::Gpu(format!("reading a batch back: {e:?}")))?;
                let all = bytemuck::cast_slice::<u8, u32>(&view);
                for (i, frame) in out.iter_mut().enumerate() {
                    frame.push(all[i * words..(i + 1) * words].to_vec());
                }
            }
            back.unmap();
        }
        Ok(out)
    }

    /// Makes the plan's batch buffers for `frames` frames and `read`,
    /// unless the last batch's fit.
    fn make_batch(&mut self, id: PlanId, plan: &Plan, frames: usize, read: &[BufId]) {
        let device = &self.ctx.device;
        let gp = self.plans.get_mut(&id).expect("prepared");
        if gp
            .batch
            .as_ref()
            .is_some_and(|b| b.frames == frames && b.read == read)
        {
            return;
        }
        let buffer = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let n = frames as u64;
        let frame_bytes = 4 * plan.buffers[plan.rgb].words as u64;
        let up = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let back = wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST;
        let backs = read
            .iter()
            .map(|&b| buffer("batch read back", n * gp.buffers[b].size(), back))
            .collect();
        gp.batch = Some(Batch {
            frames,
            read: read.to_vec(),
            upload: buffer("batch upload", n * frame_bytes, up),
            backs,
        });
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
            .map_err(|e| Error::Gpu(format!("waiting for the queue: {e}")))?;
        for _ in 0..count {
            let (i, r) = mapped
                .recv()
                .map_err(|_| Error::Gpu("a read-back mapping never completed".into()))?;
            r.map_err(|e| Error::Gpu(format!("mapping read-back buffer {i}: {e}")))?;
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
                .map_err(|e| Error::Gpu(format!("reading back: {e:?}")))?;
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
            return Err(Error::Gpu(format!(
                "running a {}x{} plan: {e}",
                plan.width, plan.height
            )));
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
            return Err(Error::Gpu(format!(
                "tracing a {}x{} plan: {e}",
                plan.width, plan.height
            )));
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
                .map_err(|e| Error::Gpu(format!("waiting for the queue: {e}")))?;
            out.push((label, start.elapsed().as_secs_f64() * 1e3));
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!(
                "profiling a {}x{} plan: {e}",
                plan.width, plan.height
            )));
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

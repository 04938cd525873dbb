//! A plan's resources on the GPU: its storage buffers (the statics written
//! once), one uniform slot and one bind group per step (the plan's steps,
//! then its count-and-mask list), the staging buffers reads map, and the
//! upload and read-back buffers of the last batch. Made on the plan's first
//! run and kept under its id until the engine releases it (`executor`).

use super::context::GpuContext;
use super::pipelines::Pipeline;
use crate::error::{Error, Result};
use crate::kernels::Kernel;
use crate::plan::{BufId, Plan};
use std::collections::HashMap;

/// Bytes of one step's uniform.
const UNIFORM_BYTES: u64 = 4 * crate::kernels::UNIFORM_WORDS as u64;

/// Every step a backend keeps resources for: the plan's steps, then its
/// shorter list for count-and-mask runs.
pub(super) fn all_steps(plan: &Plan) -> impl Iterator<Item = &crate::plan::Step> {
    plan.steps.iter().chain(plan.mask_steps.iter().flatten())
}

/// One plan's resources.
pub(super) struct GpuPlan {
    /// The plan's buffers, in its numbering.
    pub(super) buffers: Vec<wgpu::Buffer>,
    /// Mappable copies of the buffers read back, per buffer and slot (one
    /// per run that may be in flight), made on first read and reused.
    pub(super) staging: HashMap<(BufId, usize), wgpu::Buffer>,
    /// The slot of the plan's next run.
    pub(super) slot: usize,
    /// One bind group per step of `all_steps`.
    pub(super) bind_groups: Vec<wgpu::BindGroup>,
    _uniforms: wgpu::Buffer,
    /// The last batch's upload and read-back buffers, reused by the next
    /// batch of the same length and reads.
    pub(super) batch: Option<Batch>,
}

/// Buffers of a batch of `frames` frames: every frame's input in one upload
/// buffer, and per buffer read, every frame's copy in one read-back buffer.
pub(super) struct Batch {
    /// Frames it holds.
    pub(super) frames: usize,
    /// The buffers read, in order.
    pub(super) read: Vec<BufId>,
    /// Every frame's input, one after another.
    pub(super) upload: wgpu::Buffer,
    /// Per buffer of `read`: every frame's copy, one after another.
    pub(super) backs: Vec<wgpu::Buffer>,
}

impl GpuPlan {
    /// Creates the plan's buffers (refusing one over the adapter's limits),
    /// writes its statics and uniforms, and makes its bind groups.
    pub(super) fn new(
        ctx: &GpuContext,
        pipelines: &HashMap<Kernel, Pipeline>,
        plan: &Plan,
    ) -> Result<GpuPlan> {
        let device = &ctx.device;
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
            ctx.queue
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
            ctx.queue.write_buffer(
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
                layout: &pipelines[&step.kernel].layout,
                entries: &entries,
            }));
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            let what = format!("preparing a {}x{} plan", plan.width, plan.height);
            return Err(Error::gpu(what, e));
        }
        Ok(GpuPlan {
            buffers,
            staging: HashMap::new(),
            slot: 0,
            batch: None,
            bind_groups,
            _uniforms: uniforms,
        })
    }

    /// Makes the batch buffers for `frames` frames and `read`, unless the
    /// last batch's fit.
    pub(super) fn make_batch(
        &mut self,
        device: &wgpu::Device,
        plan: &Plan,
        frames: usize,
        read: &[BufId],
    ) {
        if self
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
            .map(|&b| buffer("batch read back", n * self.buffers[b].size(), back))
            .collect();
        self.batch = Some(Batch {
            frames,
            read: read.to_vec(),
            upload: buffer("batch upload", n * frame_bytes, up),
            backs,
        });
    }
}

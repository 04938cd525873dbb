//! Runs plans on the GPU. Pipelines are created once per kernel from the
//! kernel table; buffers, uniforms and bind groups once per plan (that is,
//! per frame size, role and parameters). Per frame, the executor only writes
//! the frame and the reference data, records the dispatches in one command
//! buffer, and reads back what was asked for.

use super::context::GpuContext;
use crate::backend::{Backend, Trace, TraceEntry};
use crate::error::{Error, Result};
use crate::kernels::Kernel;
use crate::plan::{BufId, Plan};
use std::collections::HashMap;

/// Largest workgroup count used in x; larger dispatches wrap into y.
const MAX_GROUPS_X: u32 = 32768;
/// Bytes of one step's uniform.
const UNIFORM_BYTES: u64 = 64;
/// Plans kept with their buffers; more and the oldest are dropped.
const PLAN_CACHE: usize = 8;

struct Pipeline {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
}

struct GpuPlan {
    buffers: Vec<wgpu::Buffer>,
    /// Mappable copies of the buffers read back, made on first read and reused.
    staging: std::cell::RefCell<HashMap<BufId, wgpu::Buffer>>,
    bind_groups: Vec<wgpu::BindGroup>,
    _uniforms: wgpu::Buffer,
}

/// The GPU backend.
pub struct GpuBackend {
    ctx: GpuContext,
    pipelines: HashMap<Kernel, Pipeline>,
    plans: Vec<(String, GpuPlan)>,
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

/// Workgroups in x and y for a thread count.
pub fn grid(threads: u32) -> (u32, u32) {
    let groups = threads.div_ceil(64).max(1);
    let x = groups.min(MAX_GROUPS_X);
    (x, groups.div_ceil(x))
}

impl GpuBackend {
    /// Builds every kernel's pipeline on the context's device.
    pub fn new(ctx: GpuContext) -> Result<GpuBackend> {
        let device = &ctx.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut pipelines = HashMap::new();
        for kernel in Kernel::ALL {
            let source = kernel.source();
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(kernel.name()),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
            let mut entries = vec![layout_entry(0, wgpu::BufferBindingType::Uniform)];
            for i in 0..kernel.inputs() {
                entries.push(layout_entry(
                    1 + i as u32,
                    wgpu::BufferBindingType::Storage { read_only: true },
                ));
            }
            entries.push(layout_entry(
                1 + kernel.inputs() as u32,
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
            plans: Vec::new(),
        })
    }

    /// The context (device and queue) this backend runs on.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    fn prepare(&mut self, plan: &Plan) -> Result<usize> {
        if let Some(i) = self.plans.iter().position(|(k, _)| *k == plan.key) {
            return Ok(i);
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
            size: slot * plan.steps.len().max(1) as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut bind_groups = Vec::with_capacity(plan.steps.len());
        for (i, step) in plan.steps.iter().enumerate() {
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
            return Err(Error::Gpu(format!("preparing plan {}: {e}", plan.key)));
        }
        if self.plans.len() >= PLAN_CACHE {
            self.plans.remove(0);
        }
        self.plans.push((
            plan.key.clone(),
            GpuPlan {
                buffers,
                staging: Default::default(),
                bind_groups,
                _uniforms: uniforms,
            },
        ));
        Ok(self.plans.len() - 1)
    }

    /// Copies buffers into mappable staging buffers, submits, waits and returns their words.
    fn read_back(
        &self,
        gp: &GpuPlan,
        mut encoder: wgpu::CommandEncoder,
        ids: &[BufId],
    ) -> Result<Vec<Vec<u32>>> {
        let device = &self.ctx.device;
        let mut cache = gp.staging.borrow_mut();
        for &id in ids {
            let src = &gp.buffers[id];
            let s = cache.entry(id).or_insert_with(|| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("read back"),
                    size: src.size(),
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            });
            encoder.copy_buffer_to_buffer(src, 0, s, 0, src.size());
        }
        let staging: Vec<&wgpu::Buffer> = ids.iter().map(|id| &cache[id]).collect();
        self.ctx.queue.submit([encoder.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        for (i, s) in staging.iter().enumerate() {
            let tx = tx.clone();
            s.map_async(wgpu::MapMode::Read, .., move |r| {
                let _ = tx.send((i, r));
            });
        }
        device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map_err(|e| Error::Gpu(format!("waiting for the queue: {e}")))?;
        drop(tx);
        for (i, r) in rx.iter() {
            r.map_err(|e| Error::Gpu(format!("mapping read-back buffer {i}: {e}")))?;
        }
        let mut out = Vec::with_capacity(staging.len());
        for s in &staging {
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
    fn profile(&mut self, plan: &Plan, rgb: &[u32], refdata: &[u32]) -> Result<Vec<(String, f64)>> {
        self.execute(plan, rgb, refdata, &[plan.rgb], None)?;
        let index = self.prepare(plan)?;
        let gp = &self.plans[index].1;
        let mut out = Vec::new();
        for (i, step) in plan.steps.iter().enumerate() {
            let mut encoder =
                self.ctx
                    .device
                    .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                        label: Some("profile"),
                    });
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("profile"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipelines[&step.kernel].pipeline);
                pass.set_bind_group(0, &gp.bind_groups[i], &[]);
                let (x, y) = grid(step.threads());
                pass.dispatch_workgroups(x, y, 1);
            }
            let start = std::time::Instant::now();
            self.ctx.queue.submit([encoder.finish()]);
            self.ctx
                .device
                .poll(wgpu::PollType::Wait {
                    submission_index: None,
                    timeout: None,
                })
                .map_err(|e| Error::Gpu(format!("waiting for the queue: {e}")))?;
            out.push((step.label.clone(), start.elapsed().as_secs_f64() * 1e3));
        }
        Ok(out)
    }

    fn name(&self) -> String {
        format!("gpu: {}", self.ctx.describe())
    }

    fn execute(
        &mut self,
        plan: &Plan,
        rgb: &[u32],
        refdata: &[u32],
        read: &[BufId],
        trace: Option<&mut Trace>,
    ) -> Result<Vec<Vec<u32>>> {
        let index = self.prepare(plan)?;
        let gp = &self.plans[index].1;
        let scope = self
            .ctx
            .device
            .push_error_scope(wgpu::ErrorFilter::Validation);
        self.ctx
            .queue
            .write_buffer(&gp.buffers[plan.rgb], 0, bytemuck::cast_slice(rgb));
        self.ctx
            .queue
            .write_buffer(&gp.buffers[plan.refdata], 0, bytemuck::cast_slice(refdata));
        let new_encoder = || {
            self.ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("groundseg frame"),
                })
        };
        let dispatch = |encoder: &mut wgpu::CommandEncoder, range: std::ops::Range<usize>| {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("groundseg"),
                timestamp_writes: None,
            });
            for i in range {
                let step = &plan.steps[i];
                pass.set_pipeline(&self.pipelines[&step.kernel].pipeline);
                pass.set_bind_group(0, &gp.bind_groups[i], &[]);
                let (x, y) = grid(step.threads());
                pass.dispatch_workgroups(x, y, 1);
            }
        };
        if let Some(t) = trace {
            // One submission per step, so that every step's output is seen
            // before a later step overwrites its buffer.
            for (i, step) in plan.steps.iter().enumerate() {
                let mut encoder = new_encoder();
                dispatch(&mut encoder, i..i + 1);
                let data = self.read_back(gp, encoder, &[step.output()])?.remove(0);
                let out = step.output();
                t.entries.push(TraceEntry {
                    step: i,
                    label: step.label.clone(),
                    buffer: plan.buffers[out].name.clone(),
                    data,
                });
            }
        } else {
            let mut encoder = new_encoder();
            dispatch(&mut encoder, 0..plan.steps.len());
            self.ctx.queue.submit([encoder.finish()]);
        }
        if read.is_empty() {
            return Ok(Vec::new());
        }
        let out = self.read_back(gp, new_encoder(), read)?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!("running plan {}: {e}", plan.key)));
        }
        Ok(out)
    }
}

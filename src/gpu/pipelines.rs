//! Pipeline building for the GPU backend: one compute pipeline per kernel
//! of the kernel table, each from its WGSL module (compiled with the
//! run-time checks `runtime_checks` documents) and a bind-group layout of
//! the kernel's uniform, inputs and output. Built once, when the backend
//! is made; running plans is `executor`'s.

use crate::error::{Error, Result};
use crate::kernels::Kernel;
use std::collections::HashMap;

/// A kernel's pipeline and the layout of its bind group.
pub(super) struct Pipeline {
    /// Binding 0 the uniform, then the inputs (read only), then the output.
    pub(super) layout: wgpu::BindGroupLayout,
    /// The compute pipeline.
    pub(super) pipeline: wgpu::ComputePipeline,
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

/// Builds every kernel's pipeline on `device`; wgpu's validation errors
/// come back as `Error::Gpu`.
pub(super) fn build_pipelines(device: &wgpu::Device) -> Result<HashMap<Kernel, Pipeline>> {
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
        return Err(Error::gpu("building the pipelines", e));
    }
    Ok(pipelines)
}

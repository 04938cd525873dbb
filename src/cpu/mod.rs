//! The scalar CPU reference: one twin per WGSL kernel, in the shader's
//! shape, and the backend that runs plans with them. This is the executable
//! form of docs/SPEC.md. It knows nothing of wgpu.

pub mod box_columns;
pub mod box_rows;
pub mod colour;
pub mod common;
pub mod hist_columns;
pub mod hist_distance;
pub mod hist_rows;
pub mod laws_combine;
pub mod laws_filter;
pub mod mask;
pub mod outlier_count;
pub mod sobel;
pub mod ulrich_blur;
pub mod ulrich_classify;
pub mod window_stats;

use crate::backend::{Backend, Trace, TraceEntry};
use crate::error::Result;
use crate::kernels::Kernel;
use crate::plan::{BufId, Plan, Step};

/// Runs plans on the CPU with the scalar twins.
#[derive(Default)]
pub struct CpuBackend {
    key: String,
    buffers: Vec<Vec<u32>>,
}

impl CpuBackend {
    /// A CPU backend.
    pub fn new() -> Self {
        Self::default()
    }
}

/// Runs one step on CPU buffers: the output is taken out of the pool while
/// the inputs are borrowed, as a dispatch binds them.
pub fn run_step(step: &Step, buffers: &mut [Vec<u32>]) {
    let out_id = step.output();
    let mut out = std::mem::take(&mut buffers[out_id]);
    let i: Vec<&[u32]> = step.buffers[..step.buffers.len() - 1]
        .iter()
        .map(|&b| buffers[b].as_slice())
        .collect();
    match step.kernel {
        Kernel::Colour => colour::run(&step.typed(), i[0], &mut out),
        Kernel::HistColumns => hist_columns::run(&step.typed(), i[0], &mut out),
        Kernel::HistRows => hist_rows::run(&step.typed(), i[0], &mut out),
        Kernel::BoxColumns => box_columns::run(&step.typed(), i[0], i[1], &mut out),
        Kernel::BoxRows => box_rows::run(&step.typed(), i[0], &mut out),
        Kernel::WindowStats => window_stats::run(&step.typed(), i[0], i[1], i[2], &mut out),
        Kernel::Sobel => sobel::run(&step.typed(), i[0], &mut out),
        Kernel::LawsFilter => laws_filter::run(&step.typed(), i[0], i[1], &mut out),
        Kernel::LawsCombine => laws_combine::run(&step.typed(), i[0], &mut out),
        Kernel::HistDistance => hist_distance::run(&step.typed(), i[0], i[1], &mut out),
        Kernel::OutlierCount => outlier_count::run(&step.typed(), i[0], i[1], &mut out),
        Kernel::Mask => mask::run(&step.typed(), i[0], &mut out),
        Kernel::UlrichBlur => ulrich_blur::run(&step.typed(), i[0], &mut out),
        Kernel::UlrichClassify => ulrich_classify::run(&step.typed(), i[0], i[1], &mut out),
    }
    buffers[out_id] = out;
}

impl Backend for CpuBackend {
    fn name(&self) -> String {
        "cpu (scalar reference)".to_string()
    }

    fn execute(
        &mut self,
        plan: &Plan,
        rgb: &[u32],
        refdata: &[u32],
        read: &[BufId],
        mut trace: Option<&mut Trace>,
    ) -> Result<Vec<Vec<u32>>> {
        if self.key != plan.key {
            // Buffers start zeroed, as the GPU backend creates them.
            self.buffers = plan.buffers.iter().map(|b| vec![0u32; b.words]).collect();
            for (id, data) in &plan.statics {
                self.buffers[*id].copy_from_slice(data);
            }
            self.key = plan.key.clone();
        }
        self.buffers[plan.rgb].copy_from_slice(rgb);
        self.buffers[plan.refdata].copy_from_slice(refdata);
        for (i, step) in plan.steps.iter().enumerate() {
            run_step(step, &mut self.buffers);
            if let Some(t) = trace.as_deref_mut() {
                let out = step.output();
                t.entries.push(TraceEntry {
                    step: i,
                    label: step.label.clone(),
                    buffer: plan.buffers[out].name.clone(),
                    data: self.buffers[out].clone(),
                });
            }
        }
        Ok(read.iter().map(|&b| self.buffers[b].clone()).collect())
    }

    fn profile(&mut self, plan: &Plan, rgb: &[u32], refdata: &[u32]) -> Result<Vec<(String, f64)>> {
        self.execute(plan, rgb, refdata, &[], None)?;
        let mut out = Vec::new();
        for step in &plan.steps {
            let start = std::time::Instant::now();
            run_step(step, &mut self.buffers);
            out.push((step.label.clone(), start.elapsed().as_secs_f64() * 1e3));
        }
        Ok(out)
    }
}

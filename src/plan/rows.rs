//! How far up and down a plan reaches: the rows of context its outputs
//! need on each side. A plan whose steps are all row-local (each output
//! row reads its inputs only within a fixed number of rows, clamped at the
//! frame's edges) gives, on any band of whole rows with that many rows of
//! context above and below, the same values on the band's inner rows as
//! on the whole frame: the engine runs frames too large for a backend's
//! buffers that way (docs/SPEC.md, "Row bands").

use super::{BufId, Plan, Step};
use crate::kernels::Kernel;
use crate::twin::{box_columns, colour_outliers, hist_columns};

/// Rows a step's output reaches beyond its own row in its inputs, or the
/// reason it is not row-local.
fn step_reach(step: &Step) -> Result<u32, String> {
    Ok(match step.kernel {
        Kernel::HistColumns => step.typed::<hist_columns::Params>().radius,
        Kernel::BoxColumns => step.typed::<box_columns::Params>().radius,
        Kernel::ColourOutliers => step.typed::<colour_outliers::Params>().radius,
        Kernel::Sobel => 1,
        Kernel::LawsFilter | Kernel::UlrichBlur => 2,
        Kernel::Colour
        | Kernel::HistRows
        | Kernel::BoxRows
        | Kernel::WindowStats
        | Kernel::LawsCombine
        | Kernel::LawsOutliers
        | Kernel::HistDistance
        | Kernel::OutlierCount
        | Kernel::Mask
        | Kernel::GatherPlanes
        | Kernel::UlrichClassify => 0,
        // The row's position in the frame from the refdata's rows words.
        Kernel::TreeScore => 0,
        Kernel::CnnInput | Kernel::Conv | Kernel::CnnExpand => {
            return Err("its network reads a grid of cells sized by the frame".into())
        }
    })
}

/// The rows of context the plan's buffers `read` need (on each side), over
/// both its step lists, or why the plan cannot run in bands.
pub fn halo(plan: &Plan, read: &[BufId]) -> Result<u32, String> {
    let mut most = 0;
    for steps in std::iter::once(&plan.steps).chain(plan.mask_steps.as_ref()) {
        let mut reach = vec![0u32; plan.buffers.len()];
        for step in steps {
            let r = step_reach(step)?;
            let inputs = step.inputs().iter().map(|&b| reach[b]).max().unwrap_or(0);
            // A buffer written in parts (or added to) keeps the largest
            // reach of its writers.
            let out = step.output();
            reach[out] = reach[out].max(inputs + r);
        }
        most = most.max(read.iter().map(|&b| reach[b]).max().unwrap_or(0));
    }
    Ok(most)
}

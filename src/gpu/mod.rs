//! The GPU backend: the wgpu context (adapter choice, device, queue) and the
//! executor that runs plans with the WGSL kernels. Knows the shaders and the
//! plan format, nothing of drones or datasets.

mod context;
mod executor;
mod pipelines;
mod resources;

pub use context::{
    adapter_kinds, list_adapters, quiet_loader_environment, GpuContext, ADAPTER_ENV,
};
pub use executor::{GpuBackend, DEPTH};

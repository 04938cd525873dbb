//! groundseg: floor recognition for obstacle avoidance with the Parrot
//! AR.Drone 2's cameras, after Kuijpers (TU Delft, 2016). The floor as the
//! bottom camera sees it is the reference for obstacle-free space; every
//! pixel of the front image whose colour and texture features fall outside
//! it is an obstacle.
//!
//! The engine runs the same plan of integer kernels on the GPU (WGSL through
//! wgpu) or on the scalar CPU reference, with identical output.
//!
//! Arrows point one way: `frame`, `params` and `method` are leaves; `cpu`
//! and `kernels` know only them; `plan` composes kernels; `gpu` executes
//! plans; `reference` and `engine` sit on top; the binary only parses
//! arguments and prints.

pub mod backend;
pub mod cpu;
pub mod dataset;
pub mod engine;
pub mod error;
pub mod eval;
pub mod fixed;
pub mod frame;
pub mod gpu;
pub mod kernels;
pub mod method;
pub mod nav;
pub mod params;
pub mod plan;
pub mod reference;
pub mod scene;
pub mod score;

pub use engine::{BackendChoice, Engine, Segmentation};
pub use error::{Error, Result};
pub use frame::Frame;
pub use method::{Family, Method, Test};
pub use params::Params;
pub use reference::Reference;

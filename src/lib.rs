//! groundseg: floor recognition for obstacle avoidance with the Parrot
//! AR.Drone 2's cameras, after Kuijpers (TU Delft, 2016). The floor as the
//! bottom camera sees it is the reference for obstacle-free space; every
//! pixel of the front image whose colour and texture features fall outside
//! it is an obstacle.
//!
//! The engine runs the same plan of integer kernels on the GPU (WGSL through
//! wgpu) or on the scalar CPU reference, with identical output.
//!
//! Layers, each using only those before it (docs/ARCHITECTURE.md;
//! tests/architecture.rs checks it on the source):
//!
//! 0. leaves: `error`, `fixed`, `uniform`, `family`, `score`, `html`;
//! 1. `files` (bounded inputs, outputs written whole);
//! 2. `frame`, `params`, `cpu` (the scalar twins of the kernels);
//! 3. `kernels` (the kernel table), `fused` (the fused CPU passes),
//!    `learn` (the learned classifiers' model file and trainers),
//!    `reference`, `nav`, `dataset`, `scene`, `drone` (the AR.Drone 2
//!    protocol, I/O-free);
//! 4. `plan`: plans and the builder's blocks; `emulator`: the fake AR.Drone 2;
//! 5. `backend` (trait, `scalar`, `fast`) and `methods` (the recipes, the registry);
//! 6. `gpu`;
//! 7. `engine`: the plan cache and the runs;
//! 8. `session`: the per-sequence policy over an engine;
//! 9. `eval`; `training` (sampling, trainers' runs, the `cnn` data); `station`: the ground station; `bench`: the benchmarks;
//! 10. `flight`: closed-loop flights (lock-step and live); the binary parses
//!     arguments and prints.

pub mod avoid;
pub mod backend;
pub mod bench;
pub mod camera;
pub mod dataset;
pub mod drone;
pub mod emulator;
pub mod engine;
pub mod error;
pub mod eval;
pub mod family;
pub mod files;
pub mod fixed;
pub mod flight;
pub mod floor;
pub mod frame;
pub mod fused;
pub mod gpu;
pub mod html;
pub mod kernels;
pub mod learn;
pub mod methods;
pub mod nav;
pub mod params;
pub mod plan;
pub mod scene;
pub mod score;
pub mod session;
pub mod station;
pub mod training;
pub mod twin;
pub mod uniform;

pub use engine::{BackendChoice, Engine, Output, Segmentation};
pub use error::{Error, Result};
pub use family::Family;
pub use floor::FloorModel;
pub use frame::Frame;
pub use methods::Method;
pub use params::Params;
pub use session::{FrontOutcome, Session};

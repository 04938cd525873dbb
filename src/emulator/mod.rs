//! A fake AR.Drone 2: the flight model, the protocol state machine, and
//! (in `net`) the server that speaks it on UDP and TCP.

pub mod drone;
pub mod link;
pub mod model;
pub mod net;

pub use drone::{Camera, Emulator, EmulatorConfig, Received, SentFrame, TickOutput};
pub use model::{Collision, Control, ModelParams, Phase, Quadrotor};

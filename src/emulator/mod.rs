//! A fake AR.Drone 2: the flight model, the protocol state machine, and
//! (in `net`) the server that speaks it on UDP and TCP.

pub mod drone;
pub mod link;
pub mod model;
pub mod net;

pub use drone::{
    Camera, CommandCounts, Emulator, EmulatorConfig, Received, SentFrame, TickOutput, LOG_KEPT,
};
pub use model::{Collision, Control, ModelParams, Phase, Quadrotor};

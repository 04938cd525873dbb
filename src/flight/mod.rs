//! Closed-loop flights: the emulator and the station together, in
//! lock-step virtual time (`lockstep`, for `sim`) or over loopback sockets
//! in real time (`live`, for `demo`), with their logs and reports.

pub mod live;
pub mod lockstep;
pub mod log;
pub mod report;

pub use lockstep::{fly, start_pose, FlightSpec};
pub use log::{FlightLog, Summary};

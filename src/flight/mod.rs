//! Closed-loop flights: the emulator and the station together, in
//! lock-step virtual time (`lockstep`, for `sim`; `suite`, a set of them
//! in generated rooms) or over loopback sockets in real time (`live`, for
//! `demo`, told of with `observers`), with their logs and reports.

pub mod cause;
pub mod latency;
pub mod live;
pub mod lockstep;
pub mod log;
pub mod observers;
pub mod report;
pub mod suite;

pub use lockstep::{clear_start, fly, start_pose, Eyes, FlightSpec, LinkModel};
pub use log::{FlightLog, Summary};

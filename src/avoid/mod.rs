//! Avoidance beyond the thesis's three columns (docs/SPEC.md, "Avoidance"):
//! each mask's floor reach per bearing (`profile`), ranged into a
//! free-space scan by the camera model (`scan`), laid into a local
//! evidence grid at the pose dead-reckoned from navdata (`odometry`,
//! `grid`), from which a VFH+-style planner picks a heading and a speed
//! each tick (`planner`). Free of I/O and of the clock: times are passed in.

pub mod grid;
pub mod odometry;
pub mod picture;
pub mod planner;
pub mod profile;
pub mod scan;

pub use grid::EvidenceGrid;
pub use odometry::{DeadReckoning, OdoPose, Reading};
pub use planner::{Plan, Planner, PlannerParams};
pub use profile::FloorProfile;
pub use scan::Scan;

//! One module a subcommand: its clap `Args` and its `run`.

pub mod bench;
pub mod calibrate;
pub mod cnn_data;
pub mod demo;
pub mod emulate;
pub mod eval;
pub mod fly;
pub mod flying;
pub mod probe;
pub mod replay;
pub mod scene;
pub mod segment;
pub mod sim;
pub mod train;

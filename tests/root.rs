//! One integration-test crate, a module per area (one link, one binary).

mod architecture;
mod bad_input;
mod bands;
mod by_hand;
mod cli;
mod damage;
mod drone;
mod evaluation;
mod exactness;
mod fixtures;
mod flight;
mod learned;
mod recipes;
mod reliability;
mod rooms;
mod scenes;
mod session;
mod support;
mod view;

//! stsc: a sit-to-stand motion compiler for the NAO humanoid.
pub mod chair;
pub mod clearance;
pub mod cli;
pub mod compile;
pub mod emit;
pub mod error;
pub mod io;
pub mod number;
pub mod plot;
pub mod pose;
pub mod read;
pub mod robot;
pub mod schema;
pub mod search;
pub mod simulate;
pub mod stability;
pub mod stages;
pub mod sweep;
pub mod timeline;
pub mod trials;

pub use error::Error;

pub use compile::{CompileRequest, Compiled, compile};

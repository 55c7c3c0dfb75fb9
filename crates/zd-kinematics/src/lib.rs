#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

/// The nalgebra this crate's types are made of: use it through this path
/// so that the versions always match.
pub use nalgebra;

mod error;
mod frame;
pub mod samples;
pub mod serial;
pub mod stewart;

pub use error::{KinematicsError, Result};
pub use frame::Frame;
pub use serial::{ChainData, ChainSpec, SerialChain, Task};

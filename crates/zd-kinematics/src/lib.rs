#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

mod error;
mod frame;
pub mod samples;
pub mod serial;
pub mod stewart;

pub use error::{KinematicsError, Result};
pub use frame::Frame;
pub use serial::{ChainData, ChainSpec, SerialChain, Task};

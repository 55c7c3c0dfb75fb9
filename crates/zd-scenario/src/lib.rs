#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

pub mod outputs;
#[cfg(feature = "progress")]
pub mod progress;
pub mod report;
pub mod scenario;
pub mod sweep;
pub mod verify_order;

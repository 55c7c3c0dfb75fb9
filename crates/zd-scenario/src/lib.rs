#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

pub mod report;
pub mod scenario;
pub mod verify_order;

#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

mod error;
pub mod example1;
pub mod example2;
pub mod path;
pub mod run;
pub mod tracker;

pub use error::{ControlError, Result};
pub use run::{
    run_closed_loop, run_closed_loop_observed, run_wall_clock, RunOptions, RunSummary, Tolerance,
    Verdict,
};
pub use tracker::{
    Algorithm, Derivative, GainReport, LawConfig, LimitPolicy, MapInfo, Measured, Plant, SerialArm,
    SerialTracker, StepInfo, StewartConfig, StewartPlatform, StewartTracker, Tracker,
    TrackerConfig, TrackerStats, ZdTracker,
};

#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

mod error;
pub mod example1;
pub mod example2;
pub mod path;
pub mod run;
pub mod tracker;

pub use error::{ControlError, Result};
pub use path::{
    Circle, Clover, CylinderRose, DesiredPath, FixedOrientation, Line, Lissajous, Orientation,
    PathSample, Waypoints,
};
pub use run::{PlantModel, Servo, Timing, Trace, TraceRow, WindowCounts};
pub use zd_core::{Formula, GainInterval};
pub use zd_kinematics::{ChainSpec, SerialChain, Task};

/// The nalgebra the crate's types are made of: use it through this path so
/// that the versions always match.
pub use nalgebra;
pub use run::{
    run_closed_loop, run_closed_loop_controlled, run_closed_loop_observed, run_wall_clock,
    RunOptions, RunSummary, Tolerance, Verdict,
};
pub use tracker::{
    Algorithm, Derivative, GainReport, HistorySource, LawConfig, LimitPolicy, MapInfo, Measured,
    MotionLimits, MotionPolicy, Plant, PlantKnowledge, Redundancy, RedundancyOptions, SerialArm,
    SerialTracker, ServoEstimate, ServoGain, StepInfo, StewartConfig, StewartPlatform,
    StewartTracker, Tracker, TrackerConfig, TrackerStats, ZdTracker,
};
/// The formulas, their analysis and the generic solver.
pub use zd_core;
/// The kinematics: URDF chains and Stewart platforms.
pub use zd_kinematics;

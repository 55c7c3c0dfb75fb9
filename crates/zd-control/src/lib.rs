#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

mod error;
pub mod example1;
pub mod example2;
pub mod path;
pub mod run;
pub mod tracker;

pub use error::{ControlError, DivergingCause, Result};
pub use path::{
    Circle, Clover, CylinderRose, DesiredPath, FixedOrientation, Line, Lissajous, Orientation,
    PathSample, Waypoints,
};
pub use run::{Servo, SimulatedActuator, Timing, Trace, TraceRow, WindowCounts};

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
    ActuatorModel, Algorithm, ArmConfig, Derivative, GainReport, HealthFlags, HistorySource,
    LawConfig, LimitPolicy, MapInfo, Measured, MotionLimits, MotionPolicy, ParseAlgorithmError,
    Plant, Redundancy, RedundancyOptions, SerialArm, SerialTracker, ServoEstimate, ServoGain,
    StepInfo, StepStatus, StewartConfig, StewartPlatform, StewartTracker, Tracker, TrackerConfig,
    TrackerReport, TrackerStats, WatchConfig, ZdTracker, GAP_FACTOR, HEALTH_ERROR_FLOOR,
    HEALTH_GAP_FLOOR, HEALTH_GROWTH, HEALTH_WINDOW, HOLD_SHRINK, MISMATCH_SHARE, MODEL_MISS_NOTE,
    MODEL_MISS_WINDOWS, RISE_FACTOR,
};
/// The formulas, their analysis and the generic solver.
pub use zd_core;
/// The kinematics: URDF chains and Stewart platforms.
pub use zd_kinematics;

#![doc = include_str!("../README.md")]
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(missing_docs)]

#[cfg(feature = "alloc")]
extern crate alloc;

/// The nalgebra this crate is built on (its [`JacobianMut`] is a nalgebra
/// view): use it through this path so that the versions always match.
pub use nalgebra;

mod backward;
#[cfg(feature = "alloc")]
mod choice;
pub mod convergence;
mod error;
#[cfg(feature = "std")]
pub mod file;
pub mod formula;
mod history;
#[cfg(feature = "alloc")]
pub mod law;
mod linalg;
mod macros;
pub mod poly;
#[cfg(feature = "alloc")]
pub mod qp;
mod rational;
mod rng;
mod shown;
#[cfg(feature = "alloc")]
mod solver;
mod stepper;

pub use backward::{
    backward_weights, BackwardEstimator, BACKWARD_COEFFICIENTS, MAX_BACKWARD_ORDER,
};
#[cfg(feature = "alloc")]
pub use choice::{parse_choice, UnknownName};
pub use error::{
    check_input, check_length, CoreError, InputError, InputName, LimitViolation, Result,
};
#[cfg(feature = "std")]
pub use file::{read_text, FileCap, FileError};
pub use formula::{
    catalogue, Analysis, CatalogueEntry, Formula, FormulaName, GainInterval, HistorySource,
    CATALOGUE, MAX_INSTANTS, MAX_NAME_LEN,
};
pub use history::History;
#[cfg(feature = "alloc")]
pub use law::{
    command_differences, ActuatorModel, ArmDynamics, Arx, ArxEstimate, BoundKind, Derivative,
    GainReport, IdentifiedGains, IdentifiedServo, InverseVerdict, Law, LimitPolicy, MotionLimits,
    MotionPolicy, NotIdentified, PdActuator, RateBound, RigidEstimate, RigidPd, SampledPd,
    SecondOrderModel, ServoEstimate, ServoGain, DEFAULT_H, DEFAULT_TAU, MAX_EULER_SUBSTEPS,
    MAX_LATENCY, MAX_WINDOW, RIGID_BETTER, RIGID_EXCITATION, RIGID_GRAVITY_MAX, RIGID_KP_RANGE,
    RIGID_KV_MAX,
};
pub use linalg::{min_norm_scratch_len, min_norm_solve, Damping, SolveInfo};
#[cfg(feature = "faer")]
pub use linalg::{min_norm_solve_dense, DenseWorkspace, DENSE_CROSSOVER};
pub use num_complex::Complex64;
pub use rational::{parse_rational, ratio, to_f64, Rational};
pub use rng::SplitMix;
pub use shown::ShortNumber;
#[cfg(feature = "alloc")]
pub use solver::{JacobianMut, Problem, SolverConfig, ZdSolver};
pub use stepper::{StabilityPolicy, StepRule, Stepper};

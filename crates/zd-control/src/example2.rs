//! Example 2 exactly as the paper defines it (docs/tracking.md): the default Stewart platform
//! tracks the cylinder rose for two laps from the home pose.

use zd_kinematics::stewart::{PlatformPose, StewartGeometry};

use crate::path::CylinderRose;
use crate::run::{run_closed_loop, RunOptions, RunSummary};
use crate::tracker::{Algorithm, Derivative, StewartConfig, StewartTracker};
use crate::Result;

/// The τ grid (s): the same as Example 1's.
pub const TAUS: [f64; 6] = crate::example1::TAUS;
/// Gain `h` of every ZD algorithm.
pub const H: f64 = 0.1;

/// Two laps: `T = 4π/0.6 ≈ 20.94 s`.
pub fn duration() -> f64 {
    2.0 * CylinderRose::example2().lap_time()
}

/// The paper's default geometry (docs/tracking.md).
pub fn geometry() -> StewartGeometry {
    StewartGeometry::default()
}

/// The home pose `p = (0, 0, 1)`, `R = I` (0.2 m from the path's start).
pub fn pose0() -> PlatformPose {
    PlatformPose::home()
}

/// The desired path (orientation held at `R_d = I`).
pub fn path() -> CylinderRose {
    CylinderRose::example2()
}

/// The tracker configuration for `algorithm` at `tau`.
pub fn config(algorithm: Algorithm, derivative: Derivative, tau: f64) -> StewartConfig {
    let mut c = StewartConfig::new(algorithm, tau);
    c.law.h = H;
    c.law.derivative = Some(derivative);
    c
}

/// One run of Example 2: MSSTE is the position error over the second lap.
///
/// # Errors
/// As [`run_closed_loop`] (not expected for the catalogue algorithms).
pub fn run(algorithm: Algorithm, derivative: Derivative, tau: f64) -> Result<RunSummary> {
    let mut tracker = StewartTracker::new(geometry(), config(algorithm, derivative, tau), pose0())?;
    let legs0 = tracker.legs_at(&pose0())?;
    run_closed_loop(
        &mut tracker,
        &path(),
        &legs0,
        RunOptions {
            duration: duration(),
            record_trace: false,
            tolerance: None,
            ..RunOptions::default()
        },
    )
}

//! The desired path's side that Python keeps: Python samples its own path,
//! so a smooth start from rest is the time warp of the times it samples at
//! (`zd_control::path::StartWarp`, docs/real-plants.md, "Command limits and
//! a smooth start").

use pyo3::prelude::*;
use zd_control::path::StartWarp;
use zd_control::ControlError;

use crate::convert::value_error;

/// The time warp of a start from rest over `ramp` seconds, as a scenario's
/// `[limits] start_ramp`: returns `(sigma, rate)`, the path's own time at
/// time `t` and its rate. Sample the path at `sigma` and scale its velocity
/// by `rate`: the path's speed, acceleration and jerk then start at 0 and
/// join its own after `ramp`, half a ramp behind. A ramp that is negative
/// or not finite is a `ValueError`.
#[pyfunction]
pub fn start_ramp(t: f64, ramp: f64) -> PyResult<(f64, f64)> {
    let warp = StartWarp::new(ramp).map_err(|e| match e {
        ControlError::Path { reason } => value_error(reason),
        other => value_error(other),
    })?;
    if !t.is_finite() {
        return Err(value_error(format!("t: expected a finite time, got {t}")));
    }
    Ok(warp.warp(t))
}

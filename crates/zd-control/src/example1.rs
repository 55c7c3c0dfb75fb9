//! Example 1 exactly as the paper defines it (docs/tracking.md): the planar 5-link arm (links 1 m)
//! tracking a four-leaf clover from `θ(0) = (π/6, …, π/6)`.

use std::f64::consts::FRAC_PI_6;

use nalgebra::Vector3;
use zd_kinematics::{SerialChain, Task};

use crate::path::Clover;
use crate::run::{run_closed_loop, RunOptions, RunSummary, SimulatedActuator};
use crate::tracker::{ActuatorModel, Algorithm, Derivative, SerialTracker, TrackerConfig};
use crate::Result;

/// The τ grid (s): 100, 50, 10, 5, 1, 0.5 ms.
pub const TAUS: [f64; 6] = [0.1, 0.05, 0.01, 0.005, 0.001, 0.0005];
/// Run length `T` (s).
pub const DURATION: f64 = 20.0;
/// Gain `h` of every ZD algorithm.
pub const H: f64 = 0.1;
/// Clover radius (m) and period (s).
pub const RADIUS: f64 = 0.5;
/// Clover period (s): `s = 2πt/10`.
pub const PERIOD: f64 = 10.0;

/// The planar arm: five 1 m links, revolute joints about z.
pub fn chain() -> SerialChain {
    // Five positive lengths: cannot fail.
    SerialChain::planar(&[1.0; 5]).unwrap_or_else(|_| unreachable!())
}

/// `θ(0) = (π/6, π/6, π/6, π/6, π/6)`.
pub fn theta0() -> [f64; 5] {
    [FRAC_PI_6; 5]
}

/// `g(θ(0)) = (0, 2 + √3)`, summed link by link. The chain's own forward
/// kinematics gives the same point to 2e-15 m (tested), not to the bit:
/// this sum fixes the clover's centre that verify-order's published
/// numbers were measured on.
pub fn start_position() -> Vector3<f64> {
    let mut phi = 0.0;
    let mut p = Vector3::zeros();
    for q in theta0() {
        phi += q;
        p += Vector3::new(phi.cos(), phi.sin(), 0.0);
    }
    p
}

/// The clover `r_d(t) = c + 0.5 cos(2s)[cos s, sin s]`, `s = 2πt/10`, with
/// `c = g(θ(0)) − (0.5, 0) = (−0.5, 3.7320508…)`.
pub fn path() -> Clover {
    Clover::through(start_position(), RADIUS, PERIOD).unwrap_or_else(|_| unreachable!())
}

/// The tracker configuration of Example 1 for `algorithm` at `tau`.
/// Derivative unknown uses backward differences of order p (1, 2, 3 for ZD-I, -II, -III).
pub fn config(algorithm: Algorithm, derivative: Derivative, tau: f64) -> TrackerConfig {
    let mut c = TrackerConfig::new(algorithm, Task::Planar, tau);
    c.law.h = H;
    c.law.derivative = Some(derivative);
    c
}

/// One run of Example 1.
///
/// # Errors
/// As [`run_closed_loop`] (not expected for the catalogue algorithms).
pub fn run(algorithm: Algorithm, derivative: Derivative, tau: f64) -> Result<RunSummary> {
    run_on(
        algorithm,
        derivative,
        tau,
        ActuatorModel::default(),
        SimulatedActuator::default(),
    )
}

/// One run of Example 1 through a simulated `plant`, with a law that knows
/// `model` of it (docs/real-plants.md); [`run`] is the ideal plant.
///
/// # Errors
/// As [`run_closed_loop`], and a bad model or plant.
pub fn run_on(
    algorithm: Algorithm,
    derivative: Derivative,
    tau: f64,
    model: ActuatorModel,
    plant: SimulatedActuator,
) -> Result<RunSummary> {
    let config = config(algorithm, derivative, tau).with_model(model);
    let mut tracker = SerialTracker::new(chain(), config)?;
    run_closed_loop(
        &mut tracker,
        &path(),
        &theta0(),
        RunOptions {
            duration: DURATION,
            record_trace: false,
            tolerance: None,
            plant,
        },
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_start_is_the_chains_tip_at_theta0() {
        let chain = super::chain();
        let mut data = chain.data();
        chain
            .forward_kinematics(&mut data, &super::theta0())
            .unwrap();
        let p = super::start_position();
        assert!((data.tip_position() - p).norm() < 2e-15, "{p}");
        assert!((p - nalgebra::Vector3::new(0.0, 2.0 + 3f64.sqrt(), 0.0)).norm() < 2e-15);
    }
}

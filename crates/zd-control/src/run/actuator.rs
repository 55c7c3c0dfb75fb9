//! What happens between a command and the next measurement (docs/real-plants.md):
//! the simulated plant a run closes its loop through. The ideal plant
//! reaches each command and is measured exactly; a real one lags behind
//! its servo, acts on commands a few steps late, and is measured through
//! noise and an encoder's counts.

use zd_core::SplitMix;

use crate::error::{ControlError, Result};

/// The position servo that drives each input toward its command.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Servo {
    /// The input reaches its command within the step.
    #[default]
    Ideal,
    /// A first-order servo that closes this fraction `k_p ∈ (0, 1]` of the
    /// gap each step: `θ_{k+1} = θ_k + k_p (c − θ_k)` (pybullet's position
    /// control at its default gains is `k_p = 0.1` at 1 kHz).
    Gain(f64),
    /// A first-order servo with this time constant `T` (s): the fraction
    /// closed per step of `τ` is `1 − exp(−τ/T)`.
    TimeConstant(f64),
    /// A second-order servo: a PD loop on a rigid body per input
    /// (`m ẍ = k_p (c − x) − k_v ẋ + d`), position and velocity integrated
    /// exactly over each step with the command held.
    Pd(zd_core::PdActuator),
}

impl Servo {
    /// The fraction of the gap closed in one step of `tau` (1 when ideal;
    /// in steady motion for a second-order servo).
    pub fn gain(self, tau: f64) -> f64 {
        match self {
            Servo::Ideal => 1.0,
            Servo::Gain(kp) => kp,
            Servo::TimeConstant(t) => -(-tau / t).exp_m1(),
            Servo::Pd(p) => p.arx(tau).steady_gain(),
        }
    }
}

pub use zd_core::MAX_LATENCY;

/// A simulated plant: a servo, a latency, and how the inputs are measured.
/// The default is the ideal plant, which every number of the paper's
/// examples assumes.
///
/// ```
/// use zd_control::SimulatedActuator;
/// let p = SimulatedActuator::default().with_servo_gain(0.1).with_latency(2).with_noise(1e-5, 7);
/// assert!(!p.is_ideal() && p.latency == 2);
/// assert!(SimulatedActuator::default().is_ideal());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct SimulatedActuator {
    /// The servo.
    pub servo: Servo,
    /// Steps between a command and the servo acting on it (0: the next
    /// step's servo takes the command just sent).
    pub latency: usize,
    /// Standard deviation of white Gaussian noise on each measured input
    /// (rad or m; 0 for none).
    pub noise_sigma: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Measured inputs are rounded to multiples of this step (rad or m per
    /// encoder count; 0 for none).
    pub quantization: f64,
}

impl SimulatedActuator {
    /// The same plant with a first-order servo closing the fraction `kp` of the gap per step.
    #[must_use]
    pub fn with_servo_gain(mut self, kp: f64) -> Self {
        self.servo = Servo::Gain(kp);
        self
    }

    /// The same plant with a first-order servo of time constant `t` (s).
    #[must_use]
    pub fn with_servo_time_constant(mut self, t: f64) -> Self {
        self.servo = Servo::TimeConstant(t);
        self
    }

    /// The same plant with Gaussian measurement noise of `sigma`, seeded.
    #[must_use]
    pub fn with_noise(mut self, sigma: f64, seed: u64) -> Self {
        self.noise_sigma = sigma;
        self.seed = seed;
        self
    }

    /// Whether it is the ideal plant (reaches each command, measured exactly).
    pub fn is_ideal(&self) -> bool {
        self.servo == Servo::Ideal && self.latency == 0 && self.measures_exactly()
    }

    /// Whether the measurement is the true state (no noise, no quantization).
    pub fn measures_exactly(&self) -> bool {
        self.noise_sigma == 0.0 && self.quantization == 0.0
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// [`ControlError::InvalidConfig`] naming the bad one.
    pub fn check(&self) -> Result<()> {
        let bad = |field, reason: String| Err(ControlError::InvalidConfig { field, reason });
        match self.servo {
            Servo::Gain(kp) if !(kp > 0.0 && kp <= 1.0) => {
                return bad("servo_gain", format!("{kp} is not in (0, 1]"));
            }
            Servo::Gain(kp) if kp < MIN_SERVO_GAIN => {
                return bad(
                    "servo_gain",
                    format!(
                        "{kp:e} per step is below {MIN_SERVO_GAIN:e}: the arm would never move"
                    ),
                );
            }
            Servo::TimeConstant(t) if !(t.is_finite() && t > 0.0) => {
                return bad(
                    "servo_time_constant",
                    format!("{t} s must be finite and positive"),
                );
            }
            Servo::Pd(p) => {
                if let Err(e) = p.check() {
                    return bad("servo", e.to_string());
                }
            }
            _ => {}
        }
        if self.latency > MAX_LATENCY {
            return bad(
                "latency",
                format!("{} steps is more than {MAX_LATENCY}", self.latency),
            );
        }
        for (field, v) in [
            ("noise_sigma", self.noise_sigma),
            ("quantization", self.quantization),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(
                    field,
                    format!("{} must be finite and non-negative", super::number_shown(v)),
                );
            }
        }
        let q = self.quantization;
        if q != 0.0 && q < MIN_QUANTIZATION {
            return bad(
                "quantization",
                format!("{q:e} rad or m per count is below {MIN_QUANTIZATION:e}: no encoder counts so fine (0: none)"),
            );
        }
        Ok(())
    }
}

zd_core::with_setters!(SimulatedActuator {
    /// The same plant with this servo.
    with_servo: servo: Servo,
    /// The same plant acting on each command this many steps late.
    with_latency: latency: usize,
    /// The same plant measured in counts of this step.
    with_quantization: quantization: f64,
});

/// `ideal`, or its parts: `servo gain 0.1, latency 2 steps, noise 1e-5
/// (seed 3), counts of 1e-6`.
impl std::fmt::Display for SimulatedActuator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_ideal() {
            return f.write_str("ideal");
        }
        let n = zd_core::ShortNumber;
        let mut parts = Vec::new();
        match self.servo {
            Servo::Ideal => parts.push("ideal servo".to_string()),
            Servo::Gain(kp) => parts.push(format!("servo gain {}", n(kp))),
            Servo::TimeConstant(t) => parts.push(format!("servo time constant {} s", n(t))),
            Servo::Pd(p) => {
                let load = if p.load == 0.0 {
                    String::new()
                } else {
                    format!(", load {}", n(p.load))
                };
                parts.push(format!(
                    "second-order servo kp {} kv {} inertia {}{load}",
                    n(p.kp),
                    n(p.kv),
                    n(p.inertia)
                ));
            }
        }
        if self.latency > 0 {
            parts.push(format!(
                "latency {} step{}",
                self.latency,
                if self.latency == 1 { "" } else { "s" }
            ));
        }
        if self.noise_sigma > 0.0 {
            parts.push(format!(
                "noise {} (seed {})",
                n(self.noise_sigma),
                self.seed
            ));
        }
        if self.quantization > 0.0 {
            parts.push(format!("counts of {}", n(self.quantization)));
        }
        f.write_str(&parts.join(", "))
    }
}

/// A plant model running: the true inputs, the commands in flight, the
/// noise stream. Allocated once per run.
#[derive(Clone, Debug)]
pub(crate) struct ActuatorState {
    model: SimulatedActuator,
    gain: f64,
    truth: Vec<f64>,
    /// A second-order servo's exact step and the inputs' velocities.
    second: Option<(zd_core::SampledPd, Vec<f64>)>,
    /// The last `latency` commands, oldest first at `head`.
    in_flight: Vec<Vec<f64>>,
    head: usize,
    rng: SplitMix,
}

/// The smallest fraction of the gap a simulated servo may close per step:
/// below it the arm does not move within any run.
pub const MIN_SERVO_GAIN: f64 = 1e-9;

/// The finest measurement count a simulated plant takes (rad or m): finer
/// ones overflow the count of any joint value.
pub const MIN_QUANTIZATION: f64 = 1e-15;

/// The error of a servo that closes under [`MIN_SERVO_GAIN`] of the gap
/// per step at `tau` (or whose steady gain is no number), named by what
/// was given: a time constant, or a second-order servo's parameters.
fn never_moves(servo: Servo, gain: f64, tau: f64) -> ControlError {
    let n = zd_core::ShortNumber;
    let (field, reason) = match servo {
        Servo::TimeConstant(t) => (
            "servo_time_constant",
            format!(
                "{} s closes under {MIN_SERVO_GAIN:e} of the gap per step at tau = {} s: the plant would never move",
                n(t),
                n(tau)
            ),
        ),
        Servo::Pd(p) => (
            "servo",
            format!(
                "kp = {}, kv = {}, inertia = {}: at tau = {} s its steady gain per step is {} (kp/inertia and kv/inertia must be sampled to finite numbers, and close at least {MIN_SERVO_GAIN:e} of the gap)",
                n(p.kp),
                n(p.kv),
                n(p.inertia),
                n(tau),
                n(gain)
            ),
        ),
        other => (
            "servo",
            format!("{other:?} closes {} of the gap per step", n(gain)),
        ),
    };
    ControlError::InvalidConfig { field, reason }
}

impl ActuatorState {
    /// The plant at rest at `theta0`, holding it until the first command
    /// arrives.
    pub fn new(model: SimulatedActuator, theta0: &[f64], tau: f64) -> Result<Self> {
        model.check()?;
        if let Servo::Pd(p) = model.servo {
            // Parameters fine one by one can still sample to NaN.
            p.checked_arx(tau)
                .map_err(|e| ControlError::InvalidConfig {
                    field: "servo",
                    reason: e.to_string(),
                })?;
        }
        let gain = model.servo.gain(tau);
        if gain.is_nan() || gain < MIN_SERVO_GAIN {
            return Err(never_moves(model.servo, gain, tau));
        }
        let second = match model.servo {
            Servo::Pd(p) => Some((p.sampled(tau), vec![0.0; theta0.len()])),
            _ => None,
        };
        Ok(Self {
            model,
            gain,
            truth: theta0.to_vec(),
            second,
            in_flight: vec![theta0.to_vec(); model.latency],
            head: 0,
            rng: SplitMix(model.seed),
        })
    }

    /// The true inputs.
    pub fn truth(&self) -> &[f64] {
        &self.truth
    }

    /// The measured inputs into `out`: the truth, with noise and quantization.
    pub fn measure(&mut self, out: &mut [f64]) {
        out.copy_from_slice(&self.truth);
        if self.model.noise_sigma > 0.0 {
            for v in out.iter_mut() {
                *v += self.model.noise_sigma * self.rng.next_gaussian();
            }
        }
        let q = self.model.quantization;
        if q > 0.0 {
            for v in out.iter_mut() {
                *v = (*v / q).round() * q;
            }
        }
    }

    /// Sends `command`; the servo then moves the truth one step toward the
    /// command that arrives now: `command` itself without latency, else
    /// the one sent `latency` steps ago (the start, before the first).
    pub fn command(&mut self, command: &[f64]) {
        if self.in_flight.is_empty() {
            act(&mut self.truth, &mut self.second, self.gain, command);
            return;
        }
        // The oldest command in flight arrives; the new one takes its slot.
        let slot = &mut self.in_flight[self.head];
        act(&mut self.truth, &mut self.second, self.gain, slot);
        slot.copy_from_slice(command);
        self.head = (self.head + 1) % self.in_flight.len();
    }
}

/// One step of the servo under `command`: a second-order servo's exact
/// step (its velocities kept beside), else the first-order `servo`.
fn act(
    truth: &mut [f64],
    second: &mut Option<(zd_core::SampledPd, Vec<f64>)>,
    gain: f64,
    command: &[f64],
) {
    match second.as_mut() {
        Some((step, velocity)) => {
            for ((x, v), c) in truth.iter_mut().zip(velocity.iter_mut()).zip(command) {
                (*x, *v) = step.step(*x, *v, *c);
            }
        }
        None => servo(truth, command, gain),
    }
}

/// `θ ← θ + k_p (c − θ)`, exactly `θ = c` for `k_p = 1`.
fn servo(theta: &mut [f64], command: &[f64], kp: f64) {
    if kp == 1.0 {
        theta.copy_from_slice(command);
    } else {
        for (t, c) in theta.iter_mut().zip(command) {
            *t += kp * (c - *t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_servo_closes_its_fraction_and_latency_delays_by_whole_steps() {
        let model = SimulatedActuator::default()
            .with_servo_gain(0.25)
            .with_latency(2);
        let mut p = ActuatorState::new(model, &[0.0], 0.001).unwrap();
        // Commands 1, 1, 1, …: the first arrives at the third step.
        let mut seen = Vec::new();
        for _ in 0..4 {
            p.command(&[1.0]);
            seen.push(p.truth()[0]);
        }
        assert_eq!(seen, [0.0, 0.0, 0.25, 0.4375]);
        let t = Servo::TimeConstant(0.01).gain(0.001);
        assert!((t - (1.0 - (-0.1f64).exp())).abs() < 1e-15);
        let mut ideal =
            ActuatorState::new(SimulatedActuator::default(), &[0.0, 0.0], 0.001).unwrap();
        ideal.command(&[0.3, -0.7]);
        assert_eq!(ideal.truth(), [0.3, -0.7]);
    }

    #[test]
    fn measurements_carry_seeded_noise_and_counts() {
        let model = SimulatedActuator::default()
            .with_noise(1e-3, 5)
            .with_quantization(1e-4);
        let mut a = ActuatorState::new(model, &[0.5; 3], 0.001).unwrap();
        let mut b = ActuatorState::new(model, &[0.5; 3], 0.001).unwrap();
        let (mut ma, mut mb) = ([0.0; 3], [0.0; 3]);
        a.measure(&mut ma);
        b.measure(&mut mb);
        assert_eq!(ma, mb, "seeded");
        assert!(ma
            .iter()
            .all(|v| (v - 0.5).abs() < 1e-2 && (v / 1e-4 - (v / 1e-4).round()).abs() < 1e-6));
        assert!(ma.iter().any(|v| (v - 0.5).abs() > 1e-5), "noisy");
    }

    #[test]
    fn a_plant_prints_its_parts() {
        assert_eq!(SimulatedActuator::default().to_string(), "ideal");
        let p = SimulatedActuator::default()
            .with_servo_gain(0.1)
            .with_latency(2)
            .with_noise(1e-5, 3);
        assert_eq!(
            p.to_string(),
            "servo gain 0.1, latency 2 steps, noise 1e-5 (seed 3)"
        );
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = |m: SimulatedActuator| m.check().unwrap_err().to_string();
        assert_eq!(
            e(SimulatedActuator::default().with_servo_gain(1.5)),
            "servo_gain: 1.5 is not in (0, 1]"
        );
        assert!(
            e(SimulatedActuator::default().with_servo_time_constant(-1.0))
                .starts_with("servo_time_constant")
        );
        assert!(e(SimulatedActuator::default().with_noise(f64::NAN, 0)).starts_with("noise_sigma"));
        assert!(
            e(SimulatedActuator::default().with_latency(MAX_LATENCY + 1)).starts_with("latency")
        );
    }

    /// A PD servo whose parameters pass one by one but sample to NaN is
    /// refused when the plant is built, not run on NaN.
    #[test]
    fn a_servo_that_samples_to_nan_is_refused() {
        let model = SimulatedActuator {
            servo: Servo::Pd(zd_core::PdActuator::new(1e300, 0.0, 1e-300)),
            ..SimulatedActuator::default()
        };
        model.check().unwrap();
        let e = ActuatorState::new(model, &[0.0; 2], 1e-3)
            .err()
            .unwrap()
            .to_string();
        assert!(e.starts_with("servo: servo a1 = NaN is invalid"), "{e}");
    }
}

//! A second-order position servo (docs/real-plants.md, "Second-order
//! actuators"): per input a PD loop on a rigid body,
//! `m ẍ = k_p (c − x) − k_v ẋ + d`, the command `c` held over each step.
//! Sampled exactly over a step of `τ` it is the difference equation
//!
//! `x_{k+1} = −a₁ x_k − a₂ x_{k−1} + b₀ c_k + b₁ c_{k−1} + e`,
//!
//! which the law inverts for the command that takes the input to its
//! target in one step. The coefficients come from the actuator's
//! parameters ([`PdActuator::sampled`]) or are identified online
//! ([`ArxEstimate`], module `identify`).

use crate::Result;

/// The most semi-implicit Euler substeps a step may be integrated in, for
/// every servo model (a PD servo's [`PdActuator::euler_substeps`], a
/// rigid-body servo's `RigidPd::euler_substeps`) from every entry (the
/// command, Python, the library): 10 000, a physics step of 100 ns within
/// a 1 ms control step. Each substep costs the law work on every step.
pub const MAX_EULER_SUBSTEPS: u32 = 10_000;

/// A PD position actuator on a rigid body, the same for every input:
/// `inertia·ẍ = kp (c − x) − kv ẋ + load`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PdActuator {
    /// Stiffness `k_p` (N·m/rad or N/m), positive.
    pub kp: f64,
    /// Damping `k_v` (N·m·s/rad or N·s/m), not negative.
    pub kv: f64,
    /// Inertia `m` (kg·m² or kg), positive.
    pub inertia: f64,
    /// A constant load `d` (N·m or N): gravity's sag when it is not
    /// compensated (0: compensated).
    pub load: f64,
    /// How a step is integrated: 0, exactly (a continuous plant); `n ≥ 1`,
    /// by `n` substeps of semi-implicit Euler with the damping implicit (a
    /// simulator's, e.g. MuJoCo's `implicitfast` for a position actuator);
    /// at most [`MAX_EULER_SUBSTEPS`].
    #[cfg_attr(feature = "serde", serde(default))]
    pub euler_substeps: u32,
}

impl PdActuator {
    /// A PD actuator of stiffness `kp`, damping `kv` and `inertia`, no load.
    pub fn new(kp: f64, kv: f64, inertia: f64) -> Self {
        Self {
            kp,
            kv,
            inertia,
            load: 0.0,
            euler_substeps: 0,
        }
    }

    /// The same integrated as a simulator does: `n` substeps of
    /// semi-implicit Euler per step, the damping implicit.
    #[must_use]
    pub fn with_euler_substeps(mut self, n: u32) -> Self {
        self.euler_substeps = n;
        self
    }

    /// The same with a constant load.
    #[must_use]
    pub fn with_load(mut self, load: f64) -> Self {
        self.load = load;
        self
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// [`crate::InputError::InvalidParameter`] naming the bad one.
    pub fn check(&self) -> Result<()> {
        let bad = super::invalid;
        if !(self.kp > 0.0 && self.kp.is_finite()) {
            return bad(
                "servo kp",
                self.kp,
                "a stiffness must be finite and positive",
            );
        }
        if !(self.kv >= 0.0 && self.kv.is_finite()) {
            return bad(
                "servo kv",
                self.kv,
                "a damping must be finite and not negative",
            );
        }
        if !(self.inertia > 0.0 && self.inertia.is_finite()) {
            return bad(
                "servo inertia",
                self.inertia,
                "an inertia must be finite and positive",
            );
        }
        if !self.load.is_finite() {
            return bad("servo load", self.load, "a load must be finite");
        }
        if self.euler_substeps > MAX_EULER_SUBSTEPS {
            return bad(
                "servo euler_substeps",
                f64::from(self.euler_substeps),
                "0 (sampled exactly) to 10000 substeps",
            );
        }
        Ok(())
    }

    /// The exact step over `tau` with the command held: position and
    /// velocity after it, from those before it.
    pub fn sampled(&self, tau: f64) -> SampledPd {
        if self.euler_substeps > 0 {
            return self.sampled_euler(tau);
        }
        let m = self.inertia;
        // z = (x, v, u), u = kp c + load held: ż = A z.
        let a = [
            [0.0, 1.0, 0.0],
            [-self.kp / m, -self.kv / m, 1.0 / m],
            [0.0, 0.0, 0.0],
        ];
        let phi = expm3(a, tau);
        SampledPd {
            f: [[phi[0][0], phi[0][1]], [phi[1][0], phi[1][1]]],
            h: [phi[0][2], phi[1][2]],
            kp: self.kp,
            load: self.load,
        }
    }

    /// `n` substeps of `dt = τ/n`: `v' = (m v + dt (k_p (c − x) + d))/(m +
    /// dt k_v)`, `x' = x + dt v'`, composed with the command held.
    fn sampled_euler(&self, tau: f64) -> SampledPd {
        let dt = tau / f64::from(self.euler_substeps);
        let den = self.inertia + dt * self.kv;
        // One substep: (x, v) ← F₁ (x, v) + h₁ u, u = k_p c + d.
        let f1 = [
            [1.0 - dt * dt * self.kp / den, dt * self.inertia / den],
            [-dt * self.kp / den, self.inertia / den],
        ];
        let h1 = [dt * dt / den, dt / den];
        let (mut f, mut h) = ([[1.0, 0.0], [0.0, 1.0]], [0.0, 0.0]);
        for _ in 0..self.euler_substeps {
            // (F, h) ← (F₁ F, F₁ h + h₁).
            let nf = core::array::from_fn(|i| {
                core::array::from_fn(|j| f1[i][0] * f[0][j] + f1[i][1] * f[1][j])
            });
            let nh = core::array::from_fn(|i| f1[i][0] * h[0] + f1[i][1] * h[1] + h1[i]);
            (f, h) = (nf, nh);
        }
        SampledPd {
            f,
            h,
            kp: self.kp,
            load: self.load,
        }
    }

    /// The difference equation of its exact step over `tau`.
    pub fn arx(&self, tau: f64) -> Arx {
        self.sampled(tau).arx()
    }

    /// [`PdActuator::arx`] after checking the parameters and `tau`, with
    /// every coefficient checked finite ([`Arx::check`]): parameters valid
    /// one by one can still be beyond what `f64` samples (`kp = 1e300`,
    /// `inertia = 1e-300`: `kp/inertia` overflows, the coefficients are NaN).
    ///
    /// # Errors
    /// [`crate::InputError::InvalidParameter`] naming the bad parameter, `tau`
    /// or coefficient.
    pub fn checked_arx(&self, tau: f64) -> Result<Arx> {
        self.check()?;
        if !(tau.is_finite() && tau > 0.0) {
            return super::invalid("tau", tau, "a sampling gap must be finite and positive");
        }
        let arx = self.arx(tau);
        arx.check()?;
        Ok(arx)
    }
}

/// What inverting a servo's difference equation does to the command, by
/// its command pole (docs/real-plants.md, "The inverting command's own pole").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InverseVerdict {
    /// `|pole| ≤ 0.95`: the command settles within a few steps.
    Stable,
    /// `0.95 < |pole| < 1`: the command rings for tens of steps.
    Fragile,
    /// `|pole| ≥ 1`: the inverting command grows without bound.
    Unstable,
}

impl InverseVerdict {
    /// The verdict in a word.
    pub fn name(self) -> &'static str {
        match self {
            Self::Stable => "stable",
            Self::Fragile => "fragile",
            Self::Unstable => "unstable",
        }
    }

    /// The verdict with what it means for the command.
    pub fn description(self) -> &'static str {
        match self {
            Self::Stable => "stable",
            Self::Fragile => "fragile: the command rings for tens of steps",
            Self::Unstable => "unstable: the inverting command grows without bound",
        }
    }
}

/// A PD actuator's exact step: `(x, v)_{k+1} = F (x, v)_k + h (k_p c + d)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledPd {
    /// The state transition.
    pub f: [[f64; 2]; 2],
    /// The response to a unit generalized force held over the step.
    pub h: [f64; 2],
    /// The stiffness the command acts through.
    pub kp: f64,
    /// The constant load.
    pub load: f64,
}

impl SampledPd {
    /// One step of a state `(x, v)` under the command `c`.
    pub fn step(&self, x: f64, v: f64, c: f64) -> (f64, f64) {
        let u = self.kp * c + self.load;
        let f = &self.f;
        (
            f[0][0] * x + f[0][1] * v + self.h[0] * u,
            f[1][0] * x + f[1][1] * v + self.h[1] * u,
        )
    }

    /// Its difference equation (Cayley–Hamilton eliminates the velocity).
    pub fn arx(&self) -> Arx {
        let f = &self.f;
        let trace = f[0][0] + f[1][1];
        let det = f[0][0] * f[1][1] - f[0][1] * f[1][0];
        let g = [self.kp * self.h[0], self.kp * self.h[1]];
        Arx {
            a1: -trace,
            a2: det,
            b0: g[0],
            b1: f[0][1] * g[1] - f[1][1] * g[0],
            e: (f[0][1] * self.h[1] + (1.0 - f[1][1]) * self.h[0]) * self.load,
        }
    }
}

/// A second-order actuator's difference equation per step:
/// `x_{k+1} = −a₁ x_k − a₂ x_{k−1} + b₀ c_k + b₁ c_{k−1} + e`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Arx {
    /// `a₁`.
    pub a1: f64,
    /// `a₂`.
    pub a2: f64,
    /// `b₀`: how much of the command reaches the next step.
    pub b0: f64,
    /// `b₁`.
    pub b1: f64,
    /// The constant term (a load's sag).
    pub e: f64,
}

impl Arx {
    /// The first-order servo `x_{k+1} = x_k + k (c_k − x_k)` in this form.
    pub fn first_order(k: f64) -> Self {
        Self {
            a1: k - 1.0,
            a2: 0.0,
            b0: k,
            b1: 0.0,
            e: 0.0,
        }
    }

    /// The next value from the last two and the commands acting on them.
    pub fn predict(&self, x: f64, x_prev: f64, c: f64, c_prev: f64) -> f64 {
        -self.a1 * x - self.a2 * x_prev + self.b0 * c + self.b1 * c_prev + self.e
    }

    /// The command that takes `x` to `target` in one step.
    pub fn invert(&self, target: f64, x: f64, x_prev: f64, c_prev: f64) -> f64 {
        (target + self.a1 * x + self.a2 * x_prev - self.b1 * c_prev - self.e) / self.b0
    }

    /// The pole of the inverting command's own dynamics, `−b₁/b₀`: the
    /// command stays bounded only while `|pole| < 1`.
    pub fn command_pole(&self) -> f64 {
        -self.b1 / self.b0
    }

    /// Checks that every coefficient is finite and `b₀ ≠ 0` (a command
    /// reaches the next step): only then are the command pole and the
    /// steady gain numbers.
    ///
    /// # Errors
    /// [`crate::InputError::InvalidParameter`] naming the first bad
    /// coefficient (`servo a1`, …) and its value.
    pub fn check(&self) -> Result<()> {
        const REASON: &str = "a sampled coefficient must be finite: the servo's kp/inertia or kv/inertia is beyond what f64 can sample at this tau";
        let named = [
            ("servo a1", self.a1),
            ("servo a2", self.a2),
            ("servo b0", self.b0),
            ("servo b1", self.b1),
            ("servo e", self.e),
        ];
        if let Some(&(what, v)) = named.iter().find(|(_, v)| !v.is_finite()) {
            return super::invalid(what, v, REASON);
        }
        if self.b0 == 0.0 {
            return super::invalid(
                "servo b0",
                self.b0,
                "no command reaches the next step: the servo cannot be inverted",
            );
        }
        Ok(())
    }

    /// Whether inverting it keeps the command bounded, from its command
    /// pole ([`InverseVerdict`]).
    ///
    /// # Errors
    /// As [`Arx::check`]: coefficients that are not numbers have no verdict.
    pub fn inverse_verdict(&self) -> Result<InverseVerdict> {
        self.check()?;
        let pole = self.command_pole();
        if !pole.is_finite() {
            return super::invalid(
                "servo command pole",
                pole,
                "the command pole -b1/b0 must be finite",
            );
        }
        Ok(match pole.abs() {
            p if p >= 1.0 => InverseVerdict::Unstable,
            p if p > 0.95 => InverseVerdict::Fragile,
            _ => InverseVerdict::Stable,
        })
    }

    /// The fraction of the gap the servo closes per step in steady motion,
    /// `(b₀ + b₁)/(2 + a₁ − b₀)`: the first-order gain it acts like (`k`
    /// for [`Arx::first_order`]).
    pub fn steady_gain(&self) -> f64 {
        (self.b0 + self.b1) / (2.0 + self.a1 - self.b0)
    }

    /// `self + w (other − self)`, coefficient by coefficient.
    pub fn blend(&self, other: &Arx, w: f64) -> Arx {
        let mix = |a: f64, b: f64| a + w * (b - a);
        Arx {
            a1: mix(self.a1, other.a1),
            a2: mix(self.a2, other.a2),
            b0: mix(self.b0, other.b0),
            b1: mix(self.b1, other.b1),
            e: mix(self.e, other.e),
        }
    }
}

/// `exp(a·t)` of a 3×3 matrix: scaling and squaring over a Taylor series
/// (the norm scaled below 1/4, 16 terms: exact to rounding).
fn expm3(a: [[f64; 3]; 3], t: f64) -> [[f64; 3]; 3] {
    let norm = a
        .iter()
        .map(|r| r.iter().map(|v| (v * t).abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut squarings = 0;
    let mut scale = t;
    while norm * (scale / t) > 0.25 && squarings < 60 {
        scale *= 0.5;
        squarings += 1;
    }
    let m = a.map(|r| r.map(|v| v * scale));
    let mut sum = IDENTITY3;
    let mut term = IDENTITY3;
    for k in 1..=16 {
        term = mul3(&term, &m).map(|r| r.map(|v| v / k as f64));
        for (s, t) in sum.iter_mut().zip(&term) {
            for (si, ti) in s.iter_mut().zip(t) {
                *si += ti;
            }
        }
    }
    for _ in 0..squarings {
        sum = mul3(&sum, &sum);
    }
    sum
}

const IDENTITY3: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn mul3(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, cij) in row.iter_mut().enumerate() {
            *cij = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Panda's stiff joints (kp/kv 4500/450) on an inertia of 0.5.
    fn stiff() -> PdActuator {
        PdActuator::new(4500.0, 450.0, 0.5)
    }

    #[test]
    fn the_sampled_step_is_the_flow_of_the_ode() {
        // Fine explicit integration of the same ODE against the exact step.
        let p = stiff().with_load(-3.0);
        let (tau, n) = (1e-3, 200_000);
        let (mut x, mut v, c) = (0.2, -0.5, 0.3);
        let dt = tau / n as f64;
        for _ in 0..n {
            // Midpoint (RK2) steps: error O(dt²) ~ 1e-17.
            let acc = |x: f64, v: f64| (p.kp * (c - x) - p.kv * v + p.load) / p.inertia;
            let (xm, vm) = (x + 0.5 * dt * v, v + 0.5 * dt * acc(x, v));
            x += dt * vm;
            v += dt * acc(xm, vm);
        }
        let (xe, ve) = p.sampled(tau).step(0.2, -0.5, 0.3);
        assert!(
            (xe - x).abs() < 1e-12 && (ve - v).abs() < 1e-9,
            "{xe} {x} {ve} {v}"
        );
    }

    #[test]
    fn the_difference_equation_predicts_the_sampled_steps() {
        let p = stiff().with_load(-3.0);
        let s = p.sampled(2e-3);
        let arx = s.arx();
        let (mut x, mut v) = (0.1, 0.0);
        let (mut x_prev, mut c_prev) = (0.1, 0.1);
        for k in 0..50 {
            let c = 0.1 + 0.01 * (k as f64 * 0.3).sin();
            let predicted = arx.predict(x, x_prev, c, c_prev);
            let (xn, vn) = s.step(x, v, c);
            if k > 0 {
                assert!((predicted - xn).abs() < 1e-14, "step {k}: {predicted} {xn}");
            }
            // Its inverse gives back the command.
            let back = arx.invert(xn, x, x_prev, c_prev);
            if k > 0 {
                assert!((back - c).abs() < 1e-9, "{back} {c}");
            }
            (x_prev, c_prev, x, v) = (x, c, xn, vn);
        }
        // No load: the servo settles on its command (1 + a₁ + a₂ = b₀ + b₁).
        let a = stiff().arx(1e-3);
        assert!((1.0 + a.a1 + a.a2 - a.b0 - a.b1).abs() < 1e-14);
        assert!(a.command_pole().abs() < 1.0, "{}", a.command_pole());
    }

    #[test]
    fn a_first_order_servo_is_a_difference_equation_too() {
        let a = Arx::first_order(0.1);
        assert_eq!(a.predict(1.0, 5.0, 2.0, 7.0), 1.1);
        assert!((a.steady_gain() - 0.1).abs() < 1e-15);
        assert!((a.invert(1.1, 1.0, 0.0, 0.0) - 2.0).abs() < 1e-12);
        // A stiff PD acts like a first-order servo of gain τ kp/kv.
        let g = stiff().arx(1e-3).steady_gain();
        assert!((g - 1e-3 * 4500.0 / 450.0).abs() < 1e-4, "{g}");
    }

    #[test]
    fn a_simulators_euler_substeps_are_its_difference_equation() {
        // Two substeps by hand against the composed step.
        let p = stiff().with_load(1.0).with_euler_substeps(2);
        let (dt, c) = (5e-4, 0.3);
        let (mut x, mut v) = (0.1, -0.2);
        for _ in 0..2 {
            v = (p.inertia * v + dt * (p.kp * (c - x) + p.load)) / (p.inertia + dt * p.kv);
            x += dt * v;
        }
        let (xs, vs) = p.sampled(1e-3).step(0.1, -0.2, c);
        assert!((xs - x).abs() < 1e-15 && (vs - v).abs() < 1e-13, "{xs} {x}");
        // One substep: the command's own pole is 0 (no delayed term).
        let a = stiff().with_euler_substeps(1).arx(1e-3);
        assert!(
            a.b1.abs() < 1e-18 && a.command_pole().abs() < 1e-15,
            "{a:?}"
        );
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = |p: PdActuator| p.check().unwrap_err().to_string();
        assert!(e(PdActuator::new(0.0, 1.0, 1.0)).contains("servo kp"));
        assert!(e(PdActuator::new(1.0, -1.0, 1.0)).contains("servo kv"));
        assert!(e(PdActuator::new(1.0, 1.0, f64::NAN)).contains("servo inertia"));
        assert!(e(PdActuator::new(1.0, 1.0, 1.0).with_load(f64::INFINITY)).contains("load"));
    }

    /// One cap for every servo model: a PD servo and a rigid-body servo
    /// take `MAX_EULER_SUBSTEPS` and refuse one more, the cap in the message.
    #[test]
    fn euler_substeps_are_capped_alike() {
        let at = stiff().with_euler_substeps(MAX_EULER_SUBSTEPS);
        at.check().unwrap();
        assert!(at.checked_arx(1e-3).is_ok());
        let start = std::time::Instant::now();
        let e = stiff()
            .with_euler_substeps(1_000_000_000)
            .checked_arx(1e-3)
            .unwrap_err()
            .to_string();
        assert!(start.elapsed().as_secs_f64() < 1.0);
        assert_eq!(
            e,
            "servo euler_substeps = 1000000000 is invalid: 0 (sampled exactly) to 10000 substeps"
        );
        assert!(e.contains(&MAX_EULER_SUBSTEPS.to_string()));
        let over = stiff().with_euler_substeps(MAX_EULER_SUBSTEPS + 1);
        assert!(over
            .check()
            .unwrap_err()
            .to_string()
            .contains("10000 substeps"));
        let rigid = |n: usize| super::super::RigidPd {
            kp: vec![4500.0],
            kv: vec![450.0],
            euler_substeps: n,
            gravity: [0.0; 3],
            identify: None,
            follow_substeps: false,
            effort: None,
        };
        assert!(rigid(MAX_EULER_SUBSTEPS as usize).check().is_ok());
        let e = rigid(MAX_EULER_SUBSTEPS as usize + 1)
            .check()
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("1 to {MAX_EULER_SUBSTEPS} substeps")),
            "{e}"
        );
    }

    #[test]
    fn the_inverse_verdict_follows_the_command_pole() {
        // 1 ms: the stiff servo's command pole is -0.742, the soft one's beyond 0.95.
        let stiff_at = stiff().checked_arx(1e-3).unwrap();
        assert!((stiff_at.command_pole() + 0.742).abs() < 1e-3);
        assert_eq!(stiff_at.inverse_verdict().unwrap(), InverseVerdict::Stable);
        let soft = PdActuator::new(450.0, 45.0, 1.4).checked_arx(1e-3).unwrap();
        assert_eq!(soft.inverse_verdict().unwrap(), InverseVerdict::Fragile);
        let growing = Arx {
            b1: -1.5 * stiff_at.b0,
            ..stiff_at
        };
        assert_eq!(growing.inverse_verdict().unwrap(), InverseVerdict::Unstable);
        assert_eq!(InverseVerdict::Fragile.name(), "fragile");
    }

    /// Parameters valid one by one whose sampled coefficients are NaN
    /// (`kp/inertia` overflows) have no verdict: an error naming the
    /// coefficient, never `stable`.
    #[test]
    fn coefficients_that_are_not_numbers_have_no_verdict() {
        let extreme = PdActuator::new(1e300, 0.0, 1e-300);
        extreme.check().unwrap();
        let raw = extreme.arx(0.005);
        assert!(raw.a1.is_nan() || raw.b0.is_nan(), "{raw:?}");
        let e = raw.inverse_verdict().unwrap_err().to_string();
        assert!(e.starts_with("servo a1 = NaN is invalid"), "{e}");
        assert!(e.contains("must be finite"), "{e}");
        let e = extreme.checked_arx(0.005).unwrap_err().to_string();
        assert!(e.starts_with("servo a1 = NaN"), "{e}");
        let e = stiff().checked_arx(0.0).unwrap_err().to_string();
        assert!(e.starts_with("tau = 0 is invalid"), "{e}");
        let no_command = Arx {
            b0: 0.0,
            ..stiff().arx(1e-3)
        };
        let e = no_command.inverse_verdict().unwrap_err().to_string();
        assert!(e.contains("servo b0 = 0"), "{e}");
        assert!(Arx {
            e: f64::INFINITY,
            ..stiff().arx(1e-3)
        }
        .check()
        .unwrap_err()
        .to_string()
        .starts_with("servo e = inf"));
    }
}

//! The rigid-body model's substeps along the step's motion
//! ([`super::RigidPd::follow_substeps`]; docs/real-plants.md, "Physics
//! substeps finer than the control step"): where the simulator steps its
//! physics several times per control step, each substep with the mass
//! matrix and bias forces of its own state, the model evaluates them at the
//! states of its first solve's motion and solves again. Holding those of
//! the step's start costs an error of order three per step; two solves, of
//! order five.

use alloc::boxed::Box;
use alloc::vec;
use alloc::vec::Vec;

use crate::Result;

/// The arm's mass matrix and bias forces at any state, for a rigid-body
/// model that follows them through its substeps (a tracker's plant gives
/// it: zd-control's serial arm evaluates its chain).
pub trait ArmDynamics: core::fmt::Debug + Send + Sync {
    /// `M(q)` (n × n, row-major) and `b(q, v)` (the forces the servo's
    /// torque works against, gravity included, as [`super::Law::set_dynamics`]
    /// takes them) into `mass` and `bias`.
    ///
    /// # Errors
    /// The dynamics' own (a state that is not finite).
    fn evaluate(&mut self, q: &[f64], v: &[f64], mass: &mut [f64], bias: &mut [f64]) -> Result<()>;

    /// A copy with its own workspace (a cloned law's).
    fn boxed_clone(&self) -> Box<dyn ArmDynamics>;
}

/// Per substep: the state it starts from, `M + δK_v` factored and inverted,
/// the bias forces; allocated once.
#[derive(Debug)]
pub(super) struct SubstepPath {
    source: Box<dyn ArmDynamics>,
    n: usize,
    substeps: usize,
    q: Vec<f64>,
    v: Vec<f64>,
    mass: Vec<f64>,
    bias: Vec<f64>,
    lhs: Vec<f64>,
    pivots: Vec<usize>,
    inv: Vec<f64>,
    col: Vec<f64>,
    /// Whether the states are being recorded (the first solve's motion).
    pub(super) recording: bool,
    /// Whether the systems are this step's (set by
    /// [`SubstepPath::evaluate`], cleared once the step is committed).
    pub(super) ready: bool,
}

impl Clone for SubstepPath {
    fn clone(&self) -> Self {
        Self {
            source: self.source.boxed_clone(),
            n: self.n,
            substeps: self.substeps,
            q: self.q.clone(),
            v: self.v.clone(),
            mass: self.mass.clone(),
            bias: self.bias.clone(),
            lhs: self.lhs.clone(),
            pivots: self.pivots.clone(),
            inv: self.inv.clone(),
            col: self.col.clone(),
            recording: self.recording,
            ready: self.ready,
        }
    }
}

impl SubstepPath {
    /// The workspace for `substeps` substeps of `n` inputs.
    pub(super) fn new(source: Box<dyn ArmDynamics>, n: usize, substeps: usize) -> Self {
        let (states, squares) = (vec![0.0; substeps * n], vec![0.0; substeps * n * n]);
        Self {
            source,
            n,
            substeps,
            q: states.clone(),
            v: states.clone(),
            mass: squares.clone(),
            bias: states,
            lhs: squares.clone(),
            pivots: vec![0; substeps * n],
            inv: squares,
            col: vec![0.0; n],
            recording: false,
            ready: false,
        }
    }

    /// Notes substep `j`'s starting state (while recording).
    pub(super) fn record(&mut self, j: usize, x: &[f64], v: &[f64]) {
        let n = self.n;
        self.q[j * n..(j + 1) * n].copy_from_slice(x);
        self.v[j * n..(j + 1) * n].copy_from_slice(v);
    }

    /// Substep `j`'s `M + δK_v` factors, their pivots and its bias forces.
    pub(super) fn system(&self, j: usize) -> (&[f64], &[f64], &[usize]) {
        let (n, nn) = (self.n, self.n * self.n);
        (
            &self.lhs[j * nn..(j + 1) * nn],
            &self.bias[j * n..(j + 1) * n],
            &self.pivots[j * n..(j + 1) * n],
        )
    }

    /// Substep `j`'s `(M + δK_v)⁻¹`.
    pub(super) fn inverse(&self, j: usize) -> &[f64] {
        let nn = self.n * self.n;
        &self.inv[j * nn..(j + 1) * nn]
    }

    /// The dynamics at every recorded state, factored with the gains `kv`
    /// and the substep `dt`.
    ///
    /// # Errors
    /// The source's; [`crate::InputError::InvalidParameter`] for a singular
    /// `M + δK_v`.
    pub(super) fn evaluate(&mut self, kv: &[f64], dt: f64) -> Result<()> {
        let (n, nn) = (self.n, self.n * self.n);
        for j in 0..self.substeps {
            let (mass, lhs) = (
                &mut self.mass[j * nn..(j + 1) * nn],
                &mut self.lhs[j * nn..(j + 1) * nn],
            );
            let pivots = &mut self.pivots[j * n..(j + 1) * n];
            let (q, v) = (&self.q[j * n..(j + 1) * n], &self.v[j * n..(j + 1) * n]);
            self.source
                .evaluate(q, v, mass, &mut self.bias[j * n..(j + 1) * n])?;
            crate::check_input("mass matrix", mass, nn)?;
            crate::check_input("bias forces", &self.bias[j * n..(j + 1) * n], n)?;
            if !super::rigid::factor(lhs, mass, kv, dt, pivots) {
                return super::invalid("mass matrix", 0.0, "M + dt·Kv is singular along the step");
            }
            let inv = &mut self.inv[j * nn..(j + 1) * nn];
            super::rigid::inverse(lhs, n, pivots, inv, &mut self.col);
        }
        self.ready = true;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::rigid::RigidState;
    use super::super::RigidPd;
    use super::*;

    /// Two joints whose inertia and gravity change with the configuration.
    #[derive(Clone, Debug)]
    struct Swinging;

    impl ArmDynamics for Swinging {
        fn evaluate(
            &mut self,
            q: &[f64],
            v: &[f64],
            mass: &mut [f64],
            bias: &mut [f64],
        ) -> Result<()> {
            let c = libm::cos(q[1]);
            mass.copy_from_slice(&[1.0 + 0.8 * c, 0.2 + 0.3 * c, 0.2 + 0.3 * c, 0.5]);
            bias[0] = 9.81 * libm::sin(q[0]) - 0.3 * libm::sin(q[1]) * v[1] * v[1];
            bias[1] = 2.0 * libm::sin(q[0] + q[1]) + 0.3 * libm::sin(q[1]) * v[0] * v[0];
            Ok(())
        }
        fn boxed_clone(&self) -> Box<dyn ArmDynamics> {
            Box::new(self.clone())
        }
    }

    /// Where the joints really go from `(x, v)` under `c`: each substep with
    /// its own state's dynamics.
    fn true_end(x: &[f64; 2], v: &[f64; 2], c: &[f64], substeps: usize, dt: f64) -> [f64; 2] {
        let (kp, kv) = ([400.0, 300.0], [40.0, 30.0]);
        let (mut q, mut w) = (*x, *v);
        let (mut m, mut b, mut lhs, mut piv) = ([0.0; 4], [0.0; 2], [0.0; 4], [0; 2]);
        for _ in 0..substeps {
            Swinging.evaluate(&q, &w, &mut m, &mut b).unwrap();
            assert!(super::super::rigid::factor(&mut lhs, &m, &kv, dt, &mut piv));
            let mut dv = [0.0; 2];
            for i in 0..2 {
                dv[i] = dt * (kp[i] * (c[i] - q[i]) - kv[i] * w[i] - b[i]);
            }
            super::super::rigid::lu_solve(&lhs, 2, &piv, &mut dv);
            for i in 0..2 {
                w[i] += dv[i];
                q[i] += dt * w[i];
            }
        }
        q
    }

    /// How far the command the model inverts for `target` lands from it.
    fn miss(follow: bool, substeps: usize, tau: f64) -> f64 {
        let model = RigidPd {
            kp: vec![400.0, 300.0],
            kv: vec![40.0, 30.0],
            euler_substeps: substeps,
            gravity: [0.0, 0.0, -9.81],
            identify: None,
            follow_substeps: follow,
            effort: None,
        };
        let mut s = RigidState::new(&model, tau, 2).unwrap();
        assert_eq!(s.follows_substeps(), follow && substeps > 1);
        s.set_source(Box::new(Swinging));
        let (x, v) = ([0.4, 0.9], [1.5, -2.0]);
        let (mut m, mut b) = ([0.0; 4], [0.0; 2]);
        Swinging.evaluate(&x, &v, &mut m, &mut b).unwrap();
        s.measure_velocity(&v).unwrap();
        s.set_dynamics(&m, &b).unwrap();
        let target = [x[0] + tau * v[0] + 0.01 * tau, x[1] + tau * v[1]];
        let mut c = target;
        s.invert(&x, &mut c).unwrap();
        let end = true_end(&x, &v, &c, substeps, tau / substeps as f64);
        (end[0] - target[0]).abs().max((end[1] - target[1]).abs())
    }

    #[test]
    fn following_the_substeps_lands_the_command_where_holding_them_misses() {
        // One substep: both exact.
        assert!(miss(false, 1, 1e-3) < 1e-15 && miss(true, 1, 1e-3) < 1e-15);
        for (tau, substeps) in [(1e-3, 10), (5e-3, 50), (2e-3, 4)] {
            let (held, followed) = (miss(false, substeps, tau), miss(true, substeps, tau));
            assert!(held > 1e-9, "{tau} {substeps}: held {held}");
            assert!(
                followed < 1e-3 * held,
                "{tau} {substeps}: held {held}, followed {followed}"
            );
        }
        // Halving the step: held falls by about 2², followed by 2⁴ or more
        // (2.0e-8 → 4.3e-9; 6.1e-12 → 2.8e-13).
        let (h1, h2) = (miss(false, 10, 2e-3), miss(false, 10, 1e-3));
        let (f1, f2) = (miss(true, 10, 2e-3), miss(true, 10, 1e-3));
        assert!((3.0..12.0).contains(&(h1 / h2)), "{h1} {h2}");
        assert!(f1 / f2 > 16.0, "{f1} {f2}");
    }
}

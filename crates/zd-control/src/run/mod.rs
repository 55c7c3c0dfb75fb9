//! Closed-loop runs as the paper does them (the arm reaches each commanded
//! `θ_{k+1}`), with MSSTE, the maximum error and ACTPU; and a wall-clock mode
//! that steps at period τ and counts deadline misses.

mod timing;
mod wall_clock;

pub use timing::Timing;
pub use wall_clock::{run_wall_clock, WallClockSummary};

use std::time::Instant;

use crate::error::{ControlError, Result};
use crate::path::DesiredPath;
use crate::tracker::{GainReport, Tracker};

/// The recorded trace of a run: one row per instant `t_0 … t_K`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Number of joints per row.
    pub dof: usize,
    /// Times `t_k` (s).
    pub times: Vec<f64>,
    /// `θ_k`, row-major (`dof` per row).
    pub thetas: Vec<f64>,
    /// Actual tip position `g(θ_k)`, 3 per row.
    pub actual: Vec<f64>,
    /// Desired position `r_d(t_k)`, 3 per row.
    pub desired: Vec<f64>,
    /// Position error `‖g(θ_k) − r_d(t_k)‖`.
    pub errors: Vec<f64>,
}

impl Trace {
    /// Writes the trace as CSV: `t,theta1..thetan,x,y,z,xd,yd,zd,error`.
    pub fn to_csv(&self) -> String {
        use std::fmt::Write;
        let mut s = String::from("t");
        for j in 0..self.dof {
            let _ = write!(s, ",theta{}", j + 1);
        }
        s.push_str(",x,y,z,x_d,y_d,z_d,error\n");
        for (k, t) in self.times.iter().enumerate() {
            let _ = write!(s, "{t}");
            for v in &self.thetas[k * self.dof..(k + 1) * self.dof] {
                let _ = write!(s, ",{v}");
            }
            for v in self.actual[3 * k..3 * k + 3]
                .iter()
                .chain(&self.desired[3 * k..3 * k + 3])
            {
                let _ = write!(s, ",{v}");
            }
            let _ = writeln!(s, ",{}", self.errors[k]);
        }
        s
    }
}

/// What a run measured.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// Algorithm name (`"ZD-III"`).
    pub algorithm: String,
    /// Sampling gap τ (s).
    pub tau: f64,
    /// Number of updates `K = T/τ`.
    pub steps: usize,
    /// Maximal steady-state tracking error: `max_{k ≥ K/2} ‖g(θ_{k+1}) − r_d(t_{k+1})‖₂` (position).
    pub msste: f64,
    /// The same for the orientation error `‖log(R_a R_dᵀ)‖` (0 unless pose).
    pub msste_orientation: f64,
    /// Largest position error over the whole run.
    pub max_error: f64,
    /// Per-update compute time (ACTPU is its mean; median and p99 beside it).
    pub timing: Timing,
    /// Joint clamps.
    pub clamps: u64,
    /// Updates in which damping engaged.
    pub damped_steps: u64,
    /// Smallest singular value of the task Jacobian seen.
    pub min_sigma: f64,
    /// Where the gain sits in the formula's stability analysis (edge of the
    /// stable range, 0-unstable opt-in): see [`GainReport::cautions`].
    pub gain: GainReport,
    /// The final input `θ_K` (joints, or legs for a Stewart platform).
    pub final_theta: Vec<f64>,
    /// The trace, when asked for.
    pub trace: Option<Trace>,
}

/// Options of [`run_closed_loop`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    /// Run length `T` (s); `K = round(T/τ)` updates.
    pub duration: f64,
    /// Record the full trace.
    pub record_trace: bool,
}

/// Runs a tracker (serial arm or Stewart platform) from the input `theta0`
/// (joints or legs) along `path` for `K = round(T/τ)` updates. The robot is
/// taken to reach each command: `x_{k+1}` becomes the next measured input.
///
/// # Errors
/// [`ControlError::InvalidConfig`] for a bad duration, [`ControlError::Diverged`]
/// when the state stops being finite, or a step's error inside
/// [`ControlError::AtStep`] with the step and time it happened at.
pub fn run_closed_loop<T: Tracker + ?Sized>(
    tracker: &mut T,
    path: &dyn DesiredPath,
    theta0: &[f64],
    options: RunOptions,
) -> Result<RunSummary> {
    let tau = tracker.tau();
    let steps = checked_steps(options.duration, tau)?;
    let n = tracker.input_dim();
    crate::error::check_vector("theta0", theta0, n)?;
    let mut theta = theta0.to_vec();
    let mut next = vec![0.0; n];
    let mut durations = Vec::with_capacity(steps);
    let mut trace = options.record_trace.then(|| Trace {
        dof: n,
        ..Trace::default()
    });
    let (mut msste, mut msste_ori, mut max_error) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..=steps {
        let t = k as f64 * tau;
        let desired = path.sample(t);
        // Error and position at θ_k: from the update itself, or, after the
        // last update, from one more forward kinematics.
        let (pos_err, ori_err, position) = if k < steps {
            let start = Instant::now();
            let info = tracker
                .update(&desired, &theta, &mut next)
                .map_err(|e| diverged(e, k, t))?;
            durations.push(start.elapsed().as_nanos() as u64);
            (info.position_error, info.orientation_error, info.position)
        } else {
            let (p, o) = tracker.error_at(&theta, &desired)?;
            (p, o, tracker.position_at(&theta)?)
        };
        // e_k belongs to the steady state when k = j + 1 with j ≥ K/2.
        if k > steps / 2 {
            msste = msste.max(pos_err);
            msste_ori = msste_ori.max(ori_err);
        }
        max_error = max_error.max(pos_err);
        if let Some(tr) = &mut trace {
            tr.times.push(t);
            tr.thetas.extend_from_slice(&theta);
            tr.actual.extend_from_slice(position.as_slice());
            tr.desired.extend_from_slice(desired.position.as_slice());
            tr.errors.push(pos_err);
        }
        if k < steps {
            std::mem::swap(&mut theta, &mut next);
        }
    }
    if !msste.is_finite() || !max_error.is_finite() {
        return Err(ControlError::Diverged {
            step: steps,
            time: steps as f64 * tau,
        });
    }
    let stats = tracker.stats();
    Ok(RunSummary {
        algorithm: tracker.algorithm_name().to_string(),
        tau,
        steps,
        msste,
        msste_orientation: msste_ori,
        max_error,
        timing: Timing::from_nanos(&mut durations),
        clamps: stats.clamps,
        damped_steps: stats.damped_steps,
        min_sigma: stats.min_sigma,
        gain: tracker.gain_report(),
        final_theta: theta,
        trace,
    })
}

pub(crate) fn checked_steps(duration: f64, tau: f64) -> Result<usize> {
    if !duration.is_finite() || duration <= 0.0 {
        return Err(ControlError::InvalidConfig {
            field: "duration",
            reason: format!("must be finite and positive, got {duration}"),
        });
    }
    let steps = (duration / tau).round();
    if !(2.0..=1e9).contains(&steps) {
        return Err(ControlError::InvalidConfig {
            field: "duration",
            reason: format!("T/τ = {steps} updates; need between 2 and 1e9"),
        });
    }
    Ok(steps as usize)
}

/// An update's error inside a run: a non-finite next state is the run
/// diverging; anything else is reported with the step it happened at.
pub(crate) fn diverged(e: ControlError, step: usize, time: f64) -> ControlError {
    match e {
        ControlError::NotFinite {
            what: "next command",
            ..
        }
        | ControlError::Core(zd_core::CoreError::NotFinite { what: "x_next", .. }) => {
            ControlError::Diverged { step, time }
        }
        other => ControlError::AtStep {
            step,
            time,
            error: Box::new(other),
        },
    }
}

//! Closed-loop runs as the paper does them (the arm reaches each commanded
//! `θ_{k+1}`), with MSSTE, the maximum error and ACTPU; and a wall-clock mode
//! that steps at period τ and counts deadline misses.

mod actuator;
mod peaks;
mod timing;
mod verdict;
mod wall_clock;

pub use actuator::{Servo, SimulatedActuator, MAX_LATENCY, MIN_QUANTIZATION, MIN_SERVO_GAIN};
pub use timing::{Timing, TimingSketch};
pub use verdict::{Tolerance, Verdict, WindowCounts};
pub use wall_clock::{run_wall_clock, WallClockSummary};

use std::fmt;
use std::ops::ControlFlow;
use std::time::Instant;

use nalgebra::Vector3;

use crate::error::{ControlError, Result};
use crate::path::{DesiredPath, PathSample};
use crate::tracker::{GainReport, Measured, StepInfo, Tracker};
use actuator::ActuatorState;
use peaks::CommandPeaks;
use verdict::Evidence;

/// The most updates one run may take (`T/τ`); a scenario caps the sum over
/// its runs at [`MAX_TOTAL_STEPS`].
pub const MAX_STEPS: f64 = 1e8;

/// The fewest updates a run may take: its verdict judges the second half,
/// which then holds at least 10.
pub const MIN_STEPS: f64 = 20.0;

/// The most updates all runs of one scenario may take together.
pub const MAX_TOTAL_STEPS: f64 = 2e8;

/// One instant of a run, as an observer of [`run_closed_loop_observed`]
/// sees it: the input `x_k`, the effector there, the desired sample, the
/// errors, and what the update from `x_k` did.
#[derive(Clone, Copy, Debug)]
pub struct TraceRow<'a> {
    /// Instant index `k` (0 to `K`).
    pub step: usize,
    /// `t_k` (s).
    pub time: f64,
    /// The input `x_k` (joints or legs).
    pub input: &'a [f64],
    /// The effector's position at `x_k`.
    pub position: Vector3<f64>,
    /// The effector's rotation at `x_k`.
    pub rotation: nalgebra::Matrix3<f64>,
    /// The desired sample at `t_k`.
    pub desired: &'a PathSample,
    /// `‖p − p_d‖` at `x_k`.
    pub position_error: f64,
    /// `‖log(R R_dᵀ)‖` at `x_k` (0 unless the task is a pose).
    pub orientation_error: f64,
    /// Whether the update from `x_k` was damped (false on the last row).
    pub damped: bool,
    /// How many inputs the update from `x_k` clamped (0 on the last row).
    pub clamped: usize,
    /// Whether a bound was active in the update's QP (bounds as
    /// constraints; false on the last row).
    pub bounded: bool,
    /// The update's status (`None` on the last row).
    pub status: Option<crate::StepStatus>,
    /// The smallest distance of the collision pairs within their influence
    /// distance at `x_k` (m; `∞` when none is near, on the last row, or
    /// without collision constraints).
    pub min_distance: f64,
    /// The command the update from `x_k` sent, `x_{k+1}` as commanded
    /// (what a non-ideal plant then moves toward; `None` on the last row).
    pub command: Option<&'a [f64]>,
}

/// The recorded trace of a run: one row per instant `t_0 … t_K`.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
    /// Orientation error `‖log(R R_dᵀ)‖` (0 unless the task is a pose).
    pub orientation_errors: Vec<f64>,
    /// Whether the update from `θ_k` was damped.
    pub damped: Vec<bool>,
    /// How many inputs the update from `θ_k` clamped.
    pub clamped: Vec<usize>,
    /// Whether a bound was active in the update's QP.
    #[cfg_attr(feature = "serde", serde(default))]
    pub bounded: Vec<bool>,
}

impl Trace {
    /// Appends one row.
    pub fn push(&mut self, row: &TraceRow<'_>) {
        self.dof = row.input.len();
        self.times.push(row.time);
        self.thetas.extend_from_slice(row.input);
        self.actual.extend_from_slice(row.position.as_slice());
        self.desired
            .extend_from_slice(row.desired.position.as_slice());
        self.errors.push(row.position_error);
        self.orientation_errors.push(row.orientation_error);
        self.damped.push(row.damped);
        self.clamped.push(row.clamped);
        self.bounded.push(row.bounded);
    }
}

/// What a run measured, and whether it tracked.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
    /// Smallest singular value of the task Jacobian seen, with the position
    /// rows scaled by the chain's length (so unit-free; `∞` where it is not
    /// measured per step).
    pub min_sigma: f64,
    /// The clamps and damped updates of the steady-state window.
    pub window: WindowCounts,
    /// Where the gain sits in the formula's stability analysis (edge of the
    /// stable range, 0-unstable opt-in): see [`GainReport::cautions`].
    pub gain: GainReport,
    /// The tolerance the run was judged against.
    pub tolerance: Tolerance,
    /// Whether it tracked.
    pub verdict: Verdict,
    /// Why the verdict is not [`Verdict::Tracked`], in words (empty when tracked).
    pub warnings: Vec<String>,
    /// The final input `θ_K` (joints, or legs for a Stewart platform).
    pub final_theta: Vec<f64>,
    /// The trace, when asked for.
    pub trace: Option<Trace>,
    /// The simulated plant the run closed its loop through.
    pub plant: SimulatedActuator,
    /// The servo gain the law made up for at the end of the run (its
    /// accepted online estimate, when it estimates one); `None` without a
    /// servo in its model, or when no estimate was ever accepted.
    pub servo_gain: Option<f64>,
    /// Per input, the second-order servo the law identified online by the
    /// end of the run (`None`: not identified); empty unless it identifies.
    pub identified: Vec<Option<zd_core::IdentifiedServo>>,
    /// The largest speed of each input's commands, `max |c_k − c_{k−1}|/τ`,
    /// with the commands before the first equal to the start (at rest).
    pub peak_velocity: Vec<f64>,
    /// The same for the acceleration, `max |Δ²c_k|/τ²`.
    pub peak_acceleration: Vec<f64>,
    /// The same for the jerk, `max |Δ³c_k|/τ³`.
    pub peak_jerk: Vec<f64>,
    /// Updates whose command the tracker's motion limits changed.
    pub limit_events: u64,
    /// How close each input came to its limits over the run:
    /// `min_k min(x_k − lower, upper − x_k)` (rad or m; negative when it
    /// left them, `∞` where it has none, empty when the tracker gives no
    /// limits). Serde writes `∞` as `null`, and reads it back.
    #[cfg_attr(feature = "serde", serde(with = "unbounded_as_null"))]
    pub min_limit_distance: Vec<f64>,
    /// For a periodic path, the largest change of an input over the last
    /// whole period `P` ([`DesiredPath::lap`]: the time after which every
    /// part of the path repeats together), `max_i |x_i(t_K) − x_i(t_K − P)|`
    /// (rad or m; `P` rounded to whole steps): 0 for joints that come back
    /// each cycle, the drift per cycle for joints that wander. `None` for a
    /// path without a whole period (docs/redundancy.md) or a run shorter
    /// than one.
    pub cycle_drift: Option<f64>,
    /// Updates with a bound active in their QP (bounds as constraints).
    pub bound_steps: u64,
    /// Updates whose task the bounds kept them from meeting (the run is
    /// then at best degraded, its warning naming the input and the bound).
    pub broken_steps: u64,
    /// How many updates ended in each status ([`crate::StepStatus::name`]),
    /// the statuses no update had left out.
    #[cfg_attr(feature = "serde", serde(default))]
    pub status_steps: std::collections::BTreeMap<String, u64>,
    /// The smallest distance between two shapes of a collision pair over
    /// the run (m; negative when they overlapped), `None` when no pair came
    /// within its influence distance or the run has no collision
    /// constraints (docs/collision.md).
    #[cfg_attr(feature = "serde", serde(default))]
    pub min_distance: Option<f64>,
    /// The two names of that pair (links or obstacles).
    #[cfg_attr(feature = "serde", serde(default))]
    pub min_distance_pair: Option<(String, String)>,
    /// Updates a collision pair kept from their task.
    #[cfg_attr(feature = "serde", serde(default))]
    pub collision_steps: u64,
}

/// Options of [`run_closed_loop`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct RunOptions {
    /// Run length `T` (s); `K = round(T/τ)` updates.
    pub duration: f64,
    /// Record the full trace.
    pub record_trace: bool,
    /// The tolerance of the verdict; `None`: [`Tolerance::for_size`] of the
    /// path's [`DesiredPath::size`], or of the bounding-box diagonal of the
    /// positions the run samples when the path has no size.
    pub tolerance: Option<Tolerance>,
    /// The simulated plant the loop closes through (default: ideal, which
    /// reaches each command and is measured exactly).
    pub plant: SimulatedActuator,
}

impl Default for RunOptions {
    /// 10 s, no trace, the default tolerance.
    fn default() -> Self {
        Self {
            duration: 10.0,
            record_trace: false,
            tolerance: None,
            plant: SimulatedActuator::default(),
        }
    }
}

impl RunOptions {
    /// A run of `duration` seconds, no trace, the default tolerance.
    pub fn new(duration: f64) -> Self {
        Self {
            duration,
            ..Self::default()
        }
    }

    /// Judged against this tolerance instead of the default.
    #[must_use]
    pub fn with_tolerance(mut self, tolerance: Tolerance) -> Self {
        self.tolerance = Some(tolerance);
        self
    }
}

zd_core::with_setters!(RunOptions {
    /// Of this length `T` (s).
    with_duration: duration: f64,
    /// Recording (or not) the full trace.
    with_trace: record_trace: bool,
    /// Closing the loop through this simulated plant.
    with_plant: plant: SimulatedActuator,
});

/// One line: algorithm, τ, updates, MSSTE (and orientation MSSTE when
/// tracked), ACTPU and the verdict, e.g.
/// `ZD-III τ = 0.01 s, 1000 updates: MSSTE 3.1e-7 m, ACTPU 1.2 µs, tracked`.
impl fmt::Display for RunSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} τ = {} s, {} updates: MSSTE {:.3e} m",
            self.algorithm, self.tau, self.steps, self.msste
        )?;
        if self.msste_orientation > 0.0 {
            write!(f, ", {:.3e} rad", self.msste_orientation)?;
        }
        write!(
            f,
            ", ACTPU {:.3} µs, {}",
            self.timing.mean_ns / 1000.0,
            self.verdict
        )
    }
}

/// Runs a tracker (serial arm or Stewart platform) from the input `theta0`
/// (joints or legs) along `path` for `K = round(T/τ)` updates, through the
/// options' plant: the ideal plant reaches each command (`x_{k+1}` becomes
/// the next measured input); another moves by its servo, acts on commands
/// after its latency, and is measured through its noise and counts, while
/// the errors are those of its true inputs. The summary's [`Verdict`] says
/// whether it tracked.
///
/// # Errors
/// [`ControlError::InvalidConfig`] for a bad duration or tolerance,
/// [`ControlError::Diverged`] when the state stops being finite, or a step's
/// error inside [`ControlError::AtStep`] with the step and time it happened at.
pub fn run_closed_loop<T: Tracker + ?Sized>(
    tracker: &mut T,
    path: &dyn DesiredPath,
    theta0: &[f64],
    options: RunOptions,
) -> Result<RunSummary> {
    let mut trace = options.record_trace.then(Trace::default);
    let mut summary = run_closed_loop_observed(tracker, path, theta0, options, &mut |row| {
        if let Some(t) = &mut trace {
            t.push(row);
        }
    })?;
    summary.trace = trace;
    Ok(summary)
}

/// [`run_closed_loop`], handing every instant to `observe` as it happens
/// (to stream a trace to a file, or to keep part of it) instead of
/// recording it; the summary's `trace` is `None`.
///
/// # Errors
/// As [`run_closed_loop`].
pub fn run_closed_loop_observed<T: Tracker + ?Sized>(
    tracker: &mut T,
    path: &dyn DesiredPath,
    theta0: &[f64],
    options: RunOptions,
    observe: &mut dyn FnMut(&TraceRow<'_>),
) -> Result<RunSummary> {
    run_closed_loop_controlled(tracker, path, theta0, options, &mut |row| {
        observe(row);
        ControlFlow::Continue(())
    })
}

/// [`run_closed_loop_observed`] with an observer that may stop the run: a
/// [`ControlFlow::Break`] ends it with [`ControlError::Interrupted`] (to
/// stop promptly on a user's interrupt).
///
/// # Errors
/// As [`run_closed_loop`], and [`ControlError::Interrupted`].
pub fn run_closed_loop_controlled<T: Tracker + ?Sized>(
    tracker: &mut T,
    path: &dyn DesiredPath,
    theta0: &[f64],
    options: RunOptions,
    observe: &mut dyn FnMut(&TraceRow<'_>) -> ControlFlow<()>,
) -> Result<RunSummary> {
    let mut run = ClosedLoop::start(tracker, path, theta0, &options)?;
    for k in 0..=run.steps {
        let t = k as f64 * run.tau;
        if run.instant(tracker, path, k, observe)?.is_break() {
            return Err(ControlError::Interrupted { step: k, time: t });
        }
    }
    run.finish(tracker, path, options)
}

/// The state of one closed-loop run between its instants.
struct ClosedLoop {
    tau: f64,
    steps: usize,
    plant: ActuatorState,
    /// How many samples ahead the law steps toward (its `lead_steps`).
    lead: usize,
    /// Whether the step's own errors are the true ones: an exact
    /// measurement and a law that steps from it (no latency to predict
    /// across).
    exact: bool,
    measured: Vec<f64>,
    next: Vec<f64>,
    peaks: CommandPeaks,
    durations: timing::TimingSketch,
    acc: Accumulator,
    inputs: InputWatch,
}

/// What an instant shows beside its desired sample: the errors and the
/// effector at the true input, and what the update did.
struct InstantRow {
    position_error: f64,
    orientation_error: f64,
    pose: Measured,
    damped: bool,
    clamped: usize,
    bounded: bool,
    status: Option<crate::StepStatus>,
    min_distance: f64,
}

impl ClosedLoop {
    /// The run's options checked against the tracker, and its state at `t_0`.
    fn start<T: Tracker + ?Sized>(
        tracker: &T,
        path: &dyn DesiredPath,
        theta0: &[f64],
        options: &RunOptions,
    ) -> Result<Self> {
        let tau = tracker.tau();
        let steps = checked_steps(options.duration, tau)?;
        if let Some(t) = options.tolerance {
            check_tolerance(t)?;
        }
        let n = tracker.input_dim();
        zd_core::check_input("theta0", theta0, n)?;
        let plant = ActuatorState::new(options.plant, theta0, tau)?;
        if options.plant.latency >= steps {
            return Err(ControlError::InvalidConfig {
                field: "latency",
                reason: format!(
                    "the plant's latency of {} steps is not shorter than the run ({steps} steps): no command would act",
                    options.plant.latency
                ),
            });
        }
        let lead = tracker.lead_steps();
        // The sampled extent is only needed for a default tolerance of a sizeless path.
        let sized = options.tolerance.is_none() && path.size().is_none();
        Ok(Self {
            tau,
            steps,
            plant,
            lead,
            exact: options.plant.measures_exactly() && lead == 0,
            measured: theta0.to_vec(),
            next: vec![0.0; n],
            peaks: CommandPeaks::new(theta0, tau),
            durations: timing::TimingSketch::new(),
            acc: Accumulator::new(steps, sized),
            inputs: InputWatch::new(tracker.input_limits(), path.lap(), tau, steps, n),
        })
    }

    /// Instant `k`: measure, update (before the last instant), judge the
    /// errors at the true input, show the observer, send the command.
    fn instant<T: Tracker + ?Sized>(
        &mut self,
        tracker: &mut T,
        path: &dyn DesiredPath,
        k: usize,
        observe: &mut dyn FnMut(&TraceRow<'_>) -> ControlFlow<()>,
    ) -> Result<ControlFlow<()>> {
        let t = k as f64 * self.tau;
        let desired = path.sample(t);
        self.plant.measure(&mut self.measured);
        let row = if k < self.steps {
            tracker.advance(t).map_err(|e| at_step(e, k, t))?;
            let ahead = (self.lead > 0).then(|| path.sample((k + self.lead) as f64 * self.tau));
            self.update(tracker, ahead.as_ref().unwrap_or(&desired), &desired, k)
                .map_err(|e| at_step(e, k, t))?
        } else {
            // After the last update: one more forward kinematics.
            let (p, o, pose) = true_errors(tracker, self.plant.truth(), &desired)?;
            InstantRow {
                position_error: p,
                orientation_error: o,
                pose,
                damped: false,
                clamped: 0,
                bounded: false,
                status: None,
                min_distance: f64::INFINITY,
            }
        };
        self.acc.error(
            k,
            row.position_error,
            row.orientation_error,
            &desired.position,
        );
        self.inputs.observe(k, self.plant.truth());
        let flow = observe(&TraceRow {
            step: k,
            time: t,
            input: self.plant.truth(),
            position: row.pose.position,
            rotation: row.pose.rotation,
            desired: &desired,
            position_error: row.position_error,
            orientation_error: row.orientation_error,
            damped: row.damped,
            clamped: row.clamped,
            bounded: row.bounded,
            status: row.status,
            min_distance: row.min_distance,
            command: (k < self.steps).then_some(&self.next[..]),
        });
        if flow.is_continue() && k < self.steps {
            self.plant.command(&self.next);
            self.peaks.push(&self.next);
        }
        Ok(flow)
    }

    /// The tracker's update from the measured input toward `target`, timed;
    /// the errors against `desired` at the true input.
    fn update<T: Tracker + ?Sized>(
        &mut self,
        tracker: &mut T,
        target: &PathSample,
        desired: &PathSample,
        k: usize,
    ) -> Result<InstantRow> {
        let start = Instant::now();
        let info = tracker.step(target, &self.measured, &mut self.next)?;
        self.durations.push(start.elapsed().as_nanos() as u64);
        let status = info.status();
        self.acc.update(k, &info, status);
        let (position_error, orientation_error, pose) = if self.exact {
            let pose = Measured {
                position: info.position,
                rotation: info.rotation,
            };
            (info.position_error, info.orientation_error, pose)
        } else {
            true_errors(tracker, self.plant.truth(), desired)?
        };
        Ok(InstantRow {
            position_error,
            orientation_error,
            pose,
            damped: info.damped,
            clamped: info.clamped,
            bounded: info.bounded,
            status: Some(status),
            min_distance: info.min_distance,
        })
    }

    /// The summary once every instant is done (verdict included).
    fn finish<T: Tracker + ?Sized>(
        self,
        tracker: &T,
        path: &dyn DesiredPath,
        options: RunOptions,
    ) -> Result<RunSummary> {
        let (acc, steps) = (self.acc, self.steps);
        if !acc.msste.is_finite() || !acc.max_error.is_finite() {
            return Err(ControlError::Diverged {
                step: steps,
                time: steps as f64 * self.tau,
            });
        }
        let tolerance = options
            .tolerance
            .unwrap_or_else(|| Tolerance::for_size(path.size().unwrap_or_else(|| acc.extent())));
        let truth = self.plant.truth().to_vec();
        let mut summary = summarize(tracker, acc, tolerance, steps, self.durations, truth);
        summary.plant = options.plant;
        (summary.min_limit_distance, summary.cycle_drift) = self.inputs.finish(self.plant.truth());
        [
            summary.peak_velocity,
            summary.peak_acceleration,
            summary.peak_jerk,
        ] = self.peaks.peaks;
        Ok(summary)
    }
}

/// The position and orientation errors, and the effector's position and
/// rotation, at the true input `x` (one forward kinematics).
fn true_errors<T: Tracker + ?Sized>(
    tracker: &mut T,
    x: &[f64],
    desired: &PathSample,
) -> Result<(f64, f64, Measured)> {
    let (m, p, o) = tracker.pose_and_error(x, desired)?;
    Ok((p, o, m))
}

/// The summary once the loop is done (verdict included).
fn summarize<T: Tracker + ?Sized>(
    tracker: &T,
    acc: Accumulator,
    tolerance: Tolerance,
    steps: usize,
    durations: timing::TimingSketch,
    final_theta: Vec<f64>,
) -> RunSummary {
    let report = tracker.report();
    let (stats, gain) = (report.stats, report.gain);
    let (verdict, warnings) = Evidence {
        msste: acc.msste,
        msste_orientation: acc.msste_orientation,
        tolerance,
        window: acc.window,
        min_sigma: stats.min_sigma,
        gain: &gain,
        least_squares: report.least_squares,
        bounds: report.bounds,
        collision: report.collision,
        objectives: report.objectives,
        first_clamped: report.first_clamped,
    }
    .judge();
    RunSummary {
        algorithm: tracker.algorithm().name().to_string(),
        tau: tracker.tau(),
        steps,
        msste: acc.msste,
        msste_orientation: acc.msste_orientation,
        max_error: acc.max_error,
        timing: durations.timing(),
        clamps: stats.clamps,
        damped_steps: stats.damped_steps,
        min_sigma: stats.min_sigma,
        window: acc.window,
        gain,
        tolerance,
        verdict,
        warnings,
        final_theta,
        trace: None,
        plant: SimulatedActuator::default(),
        servo_gain: report.servo_gain,
        identified: report.identified.clone(),
        peak_velocity: Vec::new(),
        peak_acceleration: Vec::new(),
        peak_jerk: Vec::new(),
        limit_events: stats.limit_events,
        min_limit_distance: Vec::new(),
        cycle_drift: None,
        bound_steps: stats.bound_steps,
        broken_steps: stats.broken_steps,
        status_steps: status_counts(&acc.statuses),
        min_distance: stats.min_distance_pair.map(|_| stats.min_distance),
        min_distance_pair: report.min_distance_pair,
        collision_steps: stats.collision_steps,
    }
}

/// How many statuses there are.
const STATUSES: usize = crate::StepStatus::NAMES.len();

/// The counts per status word, those of no update left out.
fn status_counts(counts: &[u64; STATUSES]) -> std::collections::BTreeMap<String, u64> {
    crate::StepStatus::NAMES
        .iter()
        .zip(counts)
        .filter(|(_, n)| **n > 0)
        .map(|(name, n)| (name.to_string(), *n))
        .collect()
}

/// Serde of distances where `∞` (no limit) is `null`, as JSON has no infinity.
#[cfg(feature = "serde")]
mod unbounded_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        let shown: Vec<Option<f64>> = v.iter().map(|d| d.is_finite().then_some(*d)).collect();
        shown.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let read = Vec::<Option<f64>>::deserialize(d)?;
        Ok(read
            .into_iter()
            .map(|x| x.unwrap_or(f64::INFINITY))
            .collect())
    }
}

/// The inputs over a run: how close each came to its limits, and where
/// they were one period before the end.
struct InputWatch {
    limits: Vec<(f64, f64)>,
    distance: Vec<f64>,
    /// The step one period before the last, when the run holds a period.
    snapshot_at: Option<usize>,
    snapshot: Vec<f64>,
}

impl InputWatch {
    fn new(limits: Vec<(f64, f64)>, period: Option<f64>, tau: f64, steps: usize, n: usize) -> Self {
        let snapshot_at = period
            .map(|p| (p / tau).round())
            .filter(|&p| p >= 1.0 && p <= steps as f64)
            .map(|p| steps - p as usize);
        Self {
            distance: vec![f64::INFINITY; limits.len()],
            limits,
            snapshot_at,
            snapshot: vec![0.0; n],
        }
    }

    fn observe(&mut self, k: usize, x: &[f64]) {
        for ((d, &(lo, hi)), &v) in self.distance.iter_mut().zip(&self.limits).zip(x) {
            *d = d.min(v - lo).min(hi - v);
        }
        if self.snapshot_at == Some(k) {
            self.snapshot.copy_from_slice(x);
        }
    }

    /// The distances and the cycle drift, given the last input.
    fn finish(self, last: &[f64]) -> (Vec<f64>, Option<f64>) {
        let drift = self.snapshot_at.map(|_| {
            self.snapshot
                .iter()
                .zip(last)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        });
        (self.distance, drift)
    }
}

/// Running maxima and counts over a run.
struct Accumulator {
    steps: usize,
    /// Whether to keep the desired positions' bounding box.
    extent: bool,
    msste: f64,
    msste_orientation: f64,
    max_error: f64,
    window: WindowCounts,
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    /// Updates per status, by [`crate::StepStatus::severity`].
    statuses: [u64; STATUSES],
}

impl Accumulator {
    fn new(steps: usize, extent: bool) -> Self {
        Self {
            steps,
            extent,
            msste: 0.0,
            msste_orientation: 0.0,
            max_error: 0.0,
            window: WindowCounts::default(),
            lo: Vector3::repeat(f64::INFINITY),
            hi: Vector3::repeat(f64::NEG_INFINITY),
            statuses: [0; STATUSES],
        }
    }

    /// The update from `x_k`: it belongs to the steady-state window when `k ≥ K/2`.
    fn update(&mut self, k: usize, info: &StepInfo, status: crate::StepStatus) {
        self.statuses[usize::from(status.severity())] += 1;
        if k >= self.steps / 2 {
            self.window.updates += 1;
            self.window.damped += u64::from(info.damped);
            self.window.clamps += info.clamped as u64;
        }
    }

    /// The errors at `x_k`: `e_k` belongs to the steady state when `k = j + 1` with `j ≥ K/2`.
    fn error(&mut self, k: usize, position: f64, orientation: f64, desired: &Vector3<f64>) {
        if k > self.steps / 2 {
            self.msste = self.msste.max(position);
            self.msste_orientation = self.msste_orientation.max(orientation);
        }
        // NaN must not hide in a max: it makes the run diverged.
        self.max_error = if position.is_nan() {
            f64::NAN
        } else {
            self.max_error.max(position)
        };
        if self.extent {
            self.lo = self.lo.inf(desired);
            self.hi = self.hi.sup(desired);
        }
    }

    /// The bounding-box diagonal of the desired positions seen.
    fn extent(&self) -> f64 {
        crate::path::diagonal(&self.lo, &self.hi)
    }
}

fn check_tolerance(t: Tolerance) -> Result<()> {
    for (field, v) in [("tolerance", t.position), ("tolerance_rad", t.orientation)] {
        if !v.is_finite() || v <= 0.0 {
            return Err(ControlError::InvalidConfig {
                field,
                reason: format!("must be finite and positive, got {v}"),
            });
        }
    }
    Ok(())
}

pub(crate) fn checked_steps(duration: f64, tau: f64) -> Result<usize> {
    if !duration.is_finite() || duration <= 0.0 {
        return Err(ControlError::InvalidConfig {
            field: "duration",
            reason: format!("must be finite and positive, got {duration}"),
        });
    }
    let steps = (duration / tau).round();
    if !(MIN_STEPS..=MAX_STEPS).contains(&steps) {
        return Err(ControlError::InvalidConfig {
            field: "duration",
            reason: format!(
                "T/tau = {} updates for tau = {tau:e} s; need between {MIN_STEPS} (a steady-state window of 10) and {MAX_STEPS:e}",
                steps_shown(duration / tau)
            ),
        });
    }
    Ok(steps as usize)
}

/// A number for a message or a table: rounded to 12 significant digits,
/// plain in `[1e-3, 1e6)`, in exponent notation outside (never hundreds
/// of digits; [`zd_core::ShortNumber`]).
pub fn number_shown(x: f64) -> String {
    zd_core::ShortNumber(x).to_string()
}

/// An update count for a message: exact below 10^15, else in e-notation
/// (never rounded to 0 or shown with hundreds of digits).
pub fn steps_shown(steps: f64) -> String {
    if steps.is_finite() && steps.abs() < 1e15 && steps.fract() == 0.0 {
        format!("{steps:.0}")
    } else if steps.is_finite() && steps.abs() < 1e15 && steps >= 1.0 {
        format!("{steps:.3}")
    } else {
        format!("{steps:.3e}")
    }
}

/// An update's error inside a run: a divergence becomes
/// [`ControlError::Diverged`]; anything else is reported with the step it
/// happened at.
pub(crate) fn at_step(e: ControlError, step: usize, time: f64) -> ControlError {
    // A loop that runs away keeps its own words, with the step.
    if e.is_divergence() && !matches!(e, ControlError::Diverging { .. }) {
        ControlError::Diverged { step, time }
    } else {
        ControlError::AtStep {
            step,
            time,
            error: Box::new(e),
        }
    }
}

//! `zd.SerialTracker`, and what both trackers share: the settings read from
//! keyword arguments, the desired sample read from arrays, the step's report.

use std::str::FromStr;
use std::sync::Arc;

use nalgebra::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use zd_control::path::{Orientation, PathSample};
use zd_control::{
    ActuatorModel, Algorithm, Derivative, LimitPolicy, Plant, Redundancy, RedundancyOptions,
    SerialArm, StepInfo, Tracker, TrackerConfig, ZdTracker,
};
use zd_kinematics::Task;
use zd_scenario::scenario::{LimitsSpec, ListOrWord, ModelSpec, NumberOrWord};

use crate::chain::SerialChain;
use crate::convert::{
    array1, count, dict, flag, matrix3, number, read_vector, step_error, value_error, vector3, word,
};

/// An optional keyword argument's number (None: not given), a bool refused.
fn optional_number(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<f64>> {
    match obj.filter(|o| !o.is_none()) {
        None => Ok(None),
        some => number(some, name, f64::NAN).map(Some),
    }
}
use crate::formula::Formula;

/// An algorithm: `"NI"`, a catalogue name (`"ZD-III"`, `"lzlm-2018"`), a
/// formula's coefficients (`"26/51, -5/34, …"`) or a [`Formula`].
pub fn algorithm(arg: &Bound<'_, PyAny>) -> PyResult<Algorithm> {
    if let Ok(f) = arg.cast::<Formula>() {
        return Ok(Algorithm::with_formula(f.get().inner));
    }
    let text: String = arg.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "algorithm: expected a name, coefficients or a zd.Formula",
        )
    })?;
    text.parse::<Algorithm>()
        .map_err(|e| value_error(format!("algorithm: {e}")))
}

/// A setting parsed from its name, an error naming the argument.
pub fn parsed<T: FromStr>(name: &str, text: &str) -> PyResult<T>
where
    T::Err: std::fmt::Display,
{
    text.parse()
        .map_err(|e| value_error(format!("{name}: {e}")))
}

/// What the law knows of its plant, from the keyword arguments `history`,
/// `servo_gain` (None, a number in (0, 1], or `"estimate"`),
/// `estimate_window` and `latency`, checked as a scenario's `[model]`.
fn model(
    history: &str,
    servo_gain: Option<&Bound<'_, PyAny>>,
    estimate_window: Option<usize>,
    latency: usize,
    servo: Option<&Bound<'_, PyAny>>,
) -> PyResult<ActuatorModel> {
    let servo_gain = match servo_gain {
        None => None,
        Some(v) => Some(if let Ok(s) = v.extract::<String>() {
            NumberOrWord::Word(s)
        } else {
            crate::convert::refuse_bool(
                v,
                "servo_gain",
                "None, a number in (0, 1] or \"estimate\"",
            )?;
            NumberOrWord::Number(v.extract::<f64>().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(
                    "servo_gain: expected None, a number in (0, 1] or \"estimate\"",
                )
            })?)
        }),
    };
    let mut spec = ModelSpec {
        history: Some(history.to_string()),
        servo_gain,
        estimate_window,
        latency: Some(latency),
        servo_kp: None,
        servo_kv: None,
        servo_inertia: None,
        servo_load: None,
        second_order: None,
        identify_window: None,
        identify_forgetting: None,
        identify_floor: None,
        identify_initial_gain: None,
        identify_time_constant: None,
    };
    let servo = second_order_servo(&mut spec, servo)?;
    // Keyword arguments, not a table: the messages name them bare.
    let mut m = spec.build("").map_err(|e| value_error(format!("{e:#}")))?;
    if let Some(servos) = servo.per_joint {
        m.second_order = Some(zd_core::SecondOrderModel::Known(servos));
    }
    if let Some(rigid) = servo.rigid {
        m.second_order = Some(zd_core::SecondOrderModel::Rigid(rigid));
    }
    if let Some(zd_core::SecondOrderModel::Known(servos)) = m.second_order.as_mut() {
        servos
            .iter_mut()
            .for_each(|p| p.euler_substeps = servo.euler_substeps);
    }
    m.check().map_err(|e| value_error(format!("servo: {e}")))?;
    Ok(m)
}

/// What the `servo` argument says beyond the scenario schema's keys.
#[derive(Default)]
struct ServoArgument {
    /// One servo per joint, when a parameter was given as a list.
    per_joint: Option<Vec<zd_core::PdActuator>>,
    /// Substeps of a simulator's Euler integration (0: a continuous plant,
    /// sampled exactly).
    euler_substeps: u32,
    /// PD servos on the arm's rigid body (`"rigid": True`).
    rigid: Option<zd_core::RigidPd>,
}

/// The keyword argument `servo` into `spec`: None; `"identify"` (a
/// second-order servo identified online); a dict of the actuator's `kp`,
/// `kv`, `inertia` and `load`; or a dict with `"identify": True` and the
/// identification's `window`, `forgetting`, `floor`, `initial_gain`
/// (docs/real-plants.md, "Second-order actuators"). `kp`, `kv`, `inertia`
/// and `load` may be lists, one value per joint: the servos per joint are
/// then returned, with `euler_substeps`.
fn second_order_servo(
    spec: &mut ModelSpec,
    servo: Option<&Bound<'_, PyAny>>,
) -> PyResult<ServoArgument> {
    let Some(v) = servo.filter(|v| !v.is_none()) else {
        return Ok(ServoArgument::default());
    };
    if let Ok(w) = v.extract::<String>() {
        spec.second_order = Some(w);
        return Ok(ServoArgument::default());
    }
    let d = v.cast::<PyDict>().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "servo: expected None, \"identify\" or a dict (kp, kv, inertia, load, or identify with its settings)",
        )
    })?;
    let keys = servo_keys(spec, d)?;
    if keys.rigid {
        return rigid_servo(spec, &keys);
    }
    if let Some(key) = keys.rigid_only() {
        return Err(value_error(format!(
            "servo[{key:?}]: only a rigid-body servo (\"rigid\": True) takes {key}"
        )));
    }
    let (lists, euler_substeps) = (keys.lists, keys.euler_substeps);
    let scalars_given = [
        spec.servo_kp,
        spec.servo_kv,
        spec.servo_inertia,
        spec.servo_load,
    ]
    .iter()
    .any(Option::is_some);
    if !scalars_given && lists.iter().all(Option::is_none) && spec.second_order.is_none() {
        let settings = [
            spec.identify_window.map(|w| w as f64),
            spec.identify_forgetting,
            spec.identify_floor,
            spec.identify_initial_gain,
            spec.identify_time_constant,
        ];
        if settings.iter().all(Option::is_none) {
            return Err(value_error(format!(
                "servo: {} gives no servo model (pass None for none; a dict needs kp and inertia, or \"identify\": True, or \"rigid\": True)",
                d.repr()?
            )));
        }
    }
    if lists.iter().all(Option::is_none) {
        return Ok(ServoArgument {
            per_joint: None,
            euler_substeps,
            rigid: None,
        });
    }
    let scalars = [
        spec.servo_kp,
        spec.servo_kv,
        spec.servo_inertia,
        spec.servo_load,
    ];
    (
        spec.servo_kp,
        spec.servo_kv,
        spec.servo_inertia,
        spec.servo_load,
    ) = (None, None, None, None);
    Ok(ServoArgument {
        per_joint: Some(per_joint_servos(&lists, scalars)?),
        euler_substeps,
        rigid: None,
    })
}

/// `"rigid": True`: PD servos on the arm's rigid body, of gains `kp` and
/// `kv` (numbers, or lists one per joint), `euler_substeps` (default 1)
/// and whether the model follows the dynamics through them, the `gravity`
/// the joints carry and the actuators' `effort` limits (default: the
/// URDF's).
fn rigid_servo(spec: &mut ModelSpec, keys: &ServoKeys) -> PyResult<ServoArgument> {
    let lists = &keys.lists;
    let gains = |i: usize, scalar: Option<f64>| match (&lists[i], scalar) {
        (Some(l), _) => Ok(l.clone()),
        (None, Some(v)) => Ok(vec![v]),
        (None, None) if i == 1 => Ok(vec![0.0]),
        (None, None) => Err(value_error(
            "servo: a rigid-body servo needs kp (kv defaults to 0)",
        )),
    };
    // `"identify": True`: kp and kv are the guess; `window` and
    // `forgetting` the estimate's.
    let identify = (spec.second_order.as_deref() == Some("identify")).then(|| {
        let d = zd_core::RigidEstimate::default();
        zd_core::RigidEstimate {
            forgetting: spec.identify_forgetting.unwrap_or(d.forgetting),
            window: spec.identify_window.unwrap_or(d.window),
            ..d
        }
    });
    for (i, key) in [(2, "inertia"), (3, "load")] {
        let scalar = if i == 2 {
            spec.servo_inertia
        } else {
            spec.servo_load
        };
        if lists[i].is_some() || scalar.is_some() {
            return Err(value_error(format!(
                "servo[{key:?}]: a rigid-body servo (\"rigid\": True) takes no {key}: its inertia is the URDF's <inertial> elements and its load the gravity; leave it out"
            )));
        }
    }
    let r = zd_core::RigidPd {
        kp: gains(0, spec.servo_kp)?,
        kv: gains(1, spec.servo_kv)?,
        euler_substeps: keys.euler_substeps.max(1) as usize,
        gravity: keys.gravity,
        identify,
        follow_substeps: keys.follow_substeps,
        effort: keys.effort.clone(),
    };
    r.check_values().map_err(value_error)?;
    if r.kp.len() != r.kv.len() {
        let values = |n: usize| {
            if n == 1 {
                "1 value".to_string()
            } else {
                format!("{n} values")
            }
        };
        return Err(value_error(format!(
            "servo: kp has {}, kv has {}; give one value for all joints or one per joint, alike for both",
            values(r.kp.len()),
            values(r.kv.len())
        )));
    }
    (spec.servo_kp, spec.servo_kv, spec.servo_inertia) = (None, None, None);
    (
        spec.second_order,
        spec.identify_forgetting,
        spec.identify_window,
    ) = (None, None, None);
    Ok(ServoArgument {
        rigid: Some(r),
        ..ServoArgument::default()
    })
}

/// A rigid-body servo's `gravity`: `"compensated"` (none) or `[gx, gy, gz]`.
fn servo_gravity(v: &Bound<'_, PyAny>) -> PyResult<[f64; 3]> {
    if let Ok(w) = v.extract::<String>() {
        return match w.to_ascii_lowercase().as_str() {
            "compensated" => Ok([0.0; 3]),
            other => Err(value_error(format!(
                "servo[\"gravity\"]: {other:?} is neither \"compensated\" nor [gx, gy, gz]"
            ))),
        };
    }
    v.extract::<[f64; 3]>()
        .map_err(|_| value_error("servo[\"gravity\"]: expected \"compensated\" or [gx, gy, gz]"))
}

/// A rigid-body servo's `effort`: a number for all joints or a list, one
/// per joint (N·m or N); None, the URDF's.
fn servo_effort(v: &Bound<'_, PyAny>) -> PyResult<Option<Vec<f64>>> {
    if v.is_none() {
        return Ok(None);
    }
    let Ok(items) = v.extract::<Vec<Bound<'_, PyAny>>>() else {
        return Ok(Some(vec![crate::convert::number(
            Some(v),
            "servo[\"effort\"]",
            f64::NAN,
        )?]));
    };
    let each = |(i, x): (usize, &Bound<'_, PyAny>)| {
        crate::convert::number(Some(x), &format!("servo[\"effort\"][{i}]"), f64::NAN)
    };
    items
        .iter()
        .enumerate()
        .map(each)
        .collect::<PyResult<_>>()
        .map(Some)
}

/// What a `servo` dict says beyond the scenario schema's keys.
struct ServoKeys {
    /// A parameter given as a list: one value per joint.
    lists: [Option<Vec<f64>>; 4],
    euler_substeps: u32,
    rigid: bool,
    gravity: [f64; 3],
    follow_substeps: bool,
    effort: Option<Vec<f64>>,
    /// Whether `gravity` was given (a rigid-body servo's key).
    gravity_given: bool,
}

impl ServoKeys {
    /// A key given that only a rigid-body servo takes.
    fn rigid_only(&self) -> Option<&'static str> {
        [
            (self.follow_substeps, "follow_substeps"),
            (self.effort.is_some(), "effort"),
            (self.gravity_given, "gravity"),
        ]
        .into_iter()
        .find_map(|(given, key)| given.then_some(key))
    }
}

/// Reads a `servo` dict's keys: the scenario schema's into `spec`, the
/// rest returned.
fn servo_keys(spec: &mut ModelSpec, d: &Bound<'_, PyDict>) -> PyResult<ServoKeys> {
    let number = |key: &str, v: &Bound<'_, PyAny>| -> PyResult<f64> {
        crate::convert::refuse_bool(v, &format!("servo[{key:?}]"), "a number")?;
        v.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!("servo[{key:?}]: expected a number"))
        })
    };
    let mut keys = ServoKeys {
        lists: Default::default(),
        euler_substeps: 0,
        rigid: false,
        gravity: zd_kinematics::serial::STANDARD_GRAVITY.into(),
        follow_substeps: false,
        effort: None,
        gravity_given: false,
    };
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        let slot = SERVO_KEYS.iter().position(|n| *n == key);
        if let (Some(_), Ok(items)) = (slot, v.extract::<Vec<Bound<'_, PyAny>>>()) {
            for item in &items {
                crate::convert::refuse_bool(item, &format!("servo[{key:?}]"), "numbers")?;
            }
        }
        if let (Some(i), Ok(values)) = (slot, v.extract::<Vec<f64>>()) {
            keys.lists[i] = Some(values);
            continue;
        }
        match key.as_str() {
            "kp" => spec.servo_kp = Some(number(&key, &v)?),
            "kv" => spec.servo_kv = Some(number(&key, &v)?),
            "inertia" => spec.servo_inertia = Some(number(&key, &v)?),
            "load" => spec.servo_load = Some(number(&key, &v)?),
            "identify" if crate::convert::flag(Some(&v), "servo[\"identify\"]", false)? => {
                spec.second_order = Some("identify".into())
            }
            "identify" => {}
            "rigid" => keys.rigid = crate::convert::flag(Some(&v), "servo[\"rigid\"]", false)?,
            "gravity" => (keys.gravity, keys.gravity_given) = (servo_gravity(&v)?, true),
            "effort" => keys.effort = servo_effort(&v)?,
            "follow_substeps" => {
                keys.follow_substeps =
                    crate::convert::flag(Some(&v), "servo[\"follow_substeps\"]", false)?
            }
            "window" => spec.identify_window = Some(count(Some(&v), "servo[\"window\"]", 0)?),
            "forgetting" => spec.identify_forgetting = Some(number(&key, &v)?),
            "floor" => spec.identify_floor = Some(number(&key, &v)?),
            "initial_gain" => spec.identify_initial_gain = Some(number(&key, &v)?),
            "time_constant" => spec.identify_time_constant = Some(number(&key, &v)?),
            "euler_substeps" => {
                crate::convert::refuse_bool(&v, "servo[\"euler_substeps\"]", "a count of substeps")?;
                keys.euler_substeps = v.extract().map_err(|_| {
                    value_error(
                        "servo[\"euler_substeps\"]: expected a count of substeps (0: exact)",
                    )
                })?
            }
            other => {
                return Err(value_error(format!(
                    "servo: unknown key {other:?}; expected kp, kv, inertia, load, or identify, window, forgetting, floor, initial_gain, time_constant, or rigid, gravity, effort, follow_substeps"
                )))
            }
        }
    }
    Ok(keys)
}

/// The keys of a second-order servo's parameters, in `PdActuator`'s order.
const SERVO_KEYS: [&str; 4] = ["kp", "kv", "inertia", "load"];

/// One servo per joint from parameters given as lists (one value per
/// joint) or numbers (the same for all; `kv` and `load` default to 0).
fn per_joint_servos(
    lists: &[Option<Vec<f64>>; 4],
    scalars: [Option<f64>; 4],
) -> PyResult<Vec<zd_core::PdActuator>> {
    let n = lists.iter().flatten().map(Vec::len).max().unwrap_or(0);
    let value = |i: usize, j: usize| -> PyResult<f64> {
        match (&lists[i], scalars[i]) {
            (Some(l), _) if l.len() == n => Ok(l[j]),
            (Some(l), _) => Err(value_error(format!(
                "servo[{:?}]: {} values where another parameter has {n}",
                SERVO_KEYS[i],
                l.len()
            ))),
            (None, Some(v)) => Ok(v),
            (None, None) if i == 1 || i == 3 => Ok(0.0),
            (None, None) => Err(value_error(
                "servo: a second-order servo needs kp and inertia (kv and load default to 0)",
            )),
        }
    };
    (0..n)
        .map(|j| {
            let p = zd_core::PdActuator::new(value(0, j)?, value(1, j)?, value(2, j)?);
            Ok(p.with_load(value(3, j)?))
        })
        .collect()
}

/// `tracker` with the motion limits of the keyword argument `limits`:
/// None, or a dict with `velocity` (per input, or `"urdf"` for a chain's
/// own), `acceleration`, `jerk` (per input) and `policy` (`scale`,
/// `saturate` or `error`), built by `build` and checked as a scenario's
/// `[limits]` (docs/real-plants.md).
pub fn with_limits<P: Plant>(
    tracker: ZdTracker<P>,
    limits: Option<&Bound<'_, PyDict>>,
    build: impl FnOnce(&LimitsSpec) -> anyhow::Result<Option<zd_core::MotionLimits>>,
) -> PyResult<ZdTracker<P>> {
    let Some(d) = limits else { return Ok(tracker) };
    let mut spec = LimitsSpec::default();
    let floats = |key: &str, v: &Bound<'_, PyAny>| -> PyResult<Vec<f64>> {
        if let Ok(items) = v.extract::<Vec<Bound<'_, PyAny>>>() {
            for item in &items {
                crate::convert::refuse_bool(item, &format!("limits[{key:?}]"), "numbers")?;
            }
        }
        v.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "limits[{key:?}]: expected a list of numbers, one per input"
            ))
        })
    };
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        match key.as_str() {
            "velocity" => {
                spec.velocity = Some(match v.extract::<String>() {
                    Ok(s) => ListOrWord::Word(s),
                    Err(_) => ListOrWord::List(floats(&key, &v)?),
                })
            }
            "acceleration" => spec.acceleration = Some(floats(&key, &v)?),
            "jerk" => spec.jerk = Some(floats(&key, &v)?),
            "policy" => spec.policy = Some(v.extract()?),
            "position_margin" => {
                crate::convert::refuse_bool(&v, "limits[\"position_margin\"]", "a number (rad or m)")?;
                spec.position_margin = Some(v.extract().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(
                        "limits[\"position_margin\"]: expected a number (rad or m)",
                    )
                })?)
            }
            other => {
                return Err(value_error(format!(
                    "limits: unknown key {other:?}; expected velocity, acceleration, jerk, policy, position_margin \
                     (a start ramp belongs to the desired path, which Python samples)"
                )))
            }
        }
    }
    match build(&spec).map_err(|e| value_error(format!("{e:#}")))? {
        Some(m) => tracker.with_motion_limits(&m).map_err(value_error),
        None => Ok(tracker),
    }
}

/// The keys of a `limits` dict, for messages.
pub const LIMIT_KEYS: &str = "velocity, acceleration, jerk, policy, position_margin";

/// The words a limit policy takes.
pub const LIMIT_WORDS: &str = "ignore, clamp, error";

/// The keyword arguments both trackers take, read with errors that name
/// them.
pub struct Common {
    pub tau: f64,
    pub h: f64,
    pub derivative: Derivative,
    /// What the law knows of its plant (see [`model`]).
    pub model: ActuatorModel,
}

impl Common {
    /// Whether the law's model reads a measured joint velocity (a
    /// rigid-body servo's, `servo={"rigid": True}`).
    pub fn reads_velocity(&self) -> bool {
        matches!(
            self.model.second_order,
            Some(zd_core::SecondOrderModel::Rigid(_))
        )
    }

    #[allow(clippy::too_many_arguments)]
    pub fn read(
        tau: Option<&Bound<'_, PyAny>>,
        h: Option<&Bound<'_, PyAny>>,
        derivative: Option<&Bound<'_, PyAny>>,
        history: Option<&Bound<'_, PyAny>>,
        servo_gain: Option<&Bound<'_, PyAny>>,
        latency: Option<&Bound<'_, PyAny>>,
        window: Option<&Bound<'_, PyAny>>,
        servo: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let derivative = word(derivative, "derivative", "unknown", "known, unknown")?;
        let window = match window.filter(|w| !w.is_none()) {
            None => None,
            w => Some(count(w, "estimate_window", 0)?),
        };
        Ok(Self {
            tau: number(tau, "tau", zd_core::DEFAULT_TAU)?,
            h: number(h, "h", zd_core::DEFAULT_H)?,
            derivative: parsed("derivative", &derivative)?,
            model: model(
                &word(history, "history", "measured", "measured, commanded")?,
                servo_gain,
                window,
                count(latency, "latency", 0)?,
                servo,
            )?,
        })
    }
}

/// The posture objective's `posture` argument: None (no posture
/// objective), `Some(None)` for `"theta0"` (return to the first measured
/// joints), or `Some(Some(q))` for the joint values `q` (docs/redundancy.md).
fn posture_reference(posture: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Option<Vec<f64>>>> {
    let Some(p) = posture else {
        return Ok(None);
    };
    match p.extract::<String>() {
        Ok(w) if w.eq_ignore_ascii_case("theta0") => Ok(Some(None)),
        Ok(w) => Err(value_error(format!(
            "posture: expected \"theta0\" or the joint values, got {w:?}"
        ))),
        Err(_) => Ok(Some(Some(p.extract::<Vec<f64>>().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "posture: expected None, \"theta0\" or a sequence of joint values",
            )
        })?))),
    }
}

/// The keyword arguments of the null-space objectives, a scenario's
/// `[redundancy]` (docs/redundancy.md).
struct Objectives<'a, 'py> {
    posture: Option<&'a Bound<'py, PyAny>>,
    posture_gain: Option<f64>,
    limit_avoidance: bool,
    limit_margin: Option<f64>,
    limit_gain: Option<f64>,
    manipulability: bool,
    manipulability_gain: Option<f64>,
}

impl Objectives<'_, '_> {
    /// The ones given, into the tracker's recorded keyword arguments (the
    /// posture is recorded with the others).
    fn record(&self, settings: &Bound<'_, PyDict>) -> PyResult<()> {
        for (k, on) in [
            ("limit_avoidance", self.limit_avoidance),
            ("manipulability", self.manipulability),
        ] {
            if on {
                settings.set_item(k, true)?;
            }
        }
        for (k, v) in [
            ("posture_gain", self.posture_gain),
            ("limit_margin", self.limit_margin),
            ("limit_gain", self.limit_gain),
            ("manipulability_gain", self.manipulability_gain),
        ] {
            if let Some(x) = v {
                settings.set_item(k, x)?;
            }
        }
        Ok(())
    }

    /// The law's objectives, and the posture's reference when it is given
    /// as joint values (None: θ0).
    fn build(&self) -> PyResult<(Redundancy, Option<Vec<f64>>)> {
        let posture = posture_reference(self.posture)?;
        let redundancy = Redundancy::from_options(&RedundancyOptions {
            posture: posture.is_some(),
            posture_gain: self.posture_gain,
            limit_avoidance: self.limit_avoidance,
            limit_margin: self.limit_margin,
            limit_gain: self.limit_gain,
            manipulability: self.manipulability,
            manipulability_gain: self.manipulability_gain,
        })
        .map_err(value_error)?;
        Ok((redundancy, posture.flatten()))
    }
}

/// The desired sample of one step, read from the arrays given to `step`
/// for a tracker whose samples follow `derivative`.
#[derive(Clone)]
struct Desired {
    sample: PathSample,
    derivative: Derivative,
}

impl Desired {
    fn new(derivative: Derivative) -> Self {
        Self {
            sample: PathSample::translational(Vector3::zeros(), Vector3::zeros()),
            derivative,
        }
    }

    /// Reads the sample. Under `derivative="unknown"` the law estimates the
    /// path's derivative, and a velocity given anyway is refused (it would
    /// be ignored); under "known" a velocity is required. Without `rotation` a pose task holds the
    /// orientation the tool had at its first step.
    fn read(
        &mut self,
        position: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        rotation: Option<&Bound<'_, PyAny>>,
        angular_velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<&PathSample> {
        let (s, derivative) = (&mut self.sample, self.derivative);
        s.position = vector3(position, "position")?;
        match velocity {
            Some(_) if derivative == Derivative::Estimated => {
                return Err(value_error(
                    "velocity: given, but the tracker estimates the path's derivative (derivative=\"unknown\"); build it with derivative=\"known\" to use the velocity",
                ))
            }
            Some(v) => {
                s.velocity = vector3(v, "velocity")?;
                s.velocity_known = true;
            }
            None if derivative == Derivative::Known => {
                return Err(value_error(
                    "velocity: needed with derivative=\"known\" (or build the tracker with derivative=\"unknown\")",
                ))
            }
            None => {
                s.velocity = Vector3::zeros();
                s.velocity_known = false;
            }
        }
        s.orientation =
            match (rotation, angular_velocity) {
                (None, None) => None,
                (None, Some(_)) => {
                    return Err(value_error("angular_velocity: given without a rotation"))
                }
                (Some(_), Some(_)) if derivative == Derivative::Estimated => {
                    return Err(value_error(
                        "angular_velocity: given, but the tracker estimates the path's derivative (derivative=\"unknown\"); build it with derivative=\"known\" to use it",
                    ))
                }
                (Some(r), w) => Some(Orientation {
                    rotation: matrix3(r, "rotation")?,
                    angular_velocity: match w {
                        Some(w) => vector3(w, "angular_velocity")?,
                        None if derivative == Derivative::Known => return Err(value_error(
                            "angular_velocity: needed with a rotation under derivative=\"known\"",
                        )),
                        None => Vector3::zeros(),
                    },
                }),
            };
        Ok(s)
    }
}

/// What both Python trackers hold: the tracker, the buffers a step reads
/// into and writes from, and the last step's report.
pub struct Loop<P> {
    inner: ZdTracker<P>,
    desired: Desired,
    input: Vec<f64>,
    next: Vec<f64>,
    last: Option<StepInfo>,
    /// The robot and the keyword arguments it was built with (what a
    /// pickle keeps).
    pub made_from: Option<(Py<PyAny>, Py<PyDict>)>,
    /// Whether the law's model reads a measured joint velocity (a
    /// rigid-body servo's).
    pub reads_velocity: bool,
}

/// What a tracker's `__reduce__` returns: the maker, with the robot and
/// the settings.
pub type Reduced<'py> = (Bound<'py, PyAny>, (Py<PyAny>, Bound<'py, PyDict>));

/// [`given`] of the keyword arguments named, each under its own name.
macro_rules! given {
    ($py:expr; $($name:ident),* $(,)?) => {
        crate::tracker::given($py, &[$((stringify!($name), $name)),*])
    };
}

/// The keyword arguments given (those not None), as a dict.
pub fn given(py: Python<'_>, args: &[(&str, Option<&Bound<'_, PyAny>>)]) -> PyResult<Py<PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in args {
        if let Some(v) = v.filter(|v| !v.is_none()) {
            d.set_item(k, v)?;
        }
    }
    Ok(d.unbind())
}

impl<P: Plant + Clone> Loop<P> {
    /// A copy of the whole state (the tracker's history, estimates, watch
    /// and counters, the last step), which continues as this one would:
    /// what `copy.copy` and `copy.deepcopy` return.
    pub fn duplicate(&self, py: Python<'_>) -> Self {
        Self {
            inner: self.inner.clone(),
            desired: self.desired.clone(),
            input: self.input.clone(),
            next: self.next.clone(),
            last: self.last,
            made_from: self
                .made_from
                .as_ref()
                .map(|(r, d)| (r.clone_ref(py), d.clone_ref(py))),
            reads_velocity: self.reads_velocity,
        }
    }
}

impl<P: Plant> Loop<P> {
    /// Around `inner`, whose desired samples follow `derivative`.
    pub fn new(inner: ZdTracker<P>, derivative: Derivative) -> Self {
        let n = Tracker::input_dim(&inner);
        Self {
            inner,
            desired: Desired::new(derivative),
            input: vec![0.0; n],
            next: vec![0.0; n],
            last: None,
            made_from: None,
            reads_velocity: false,
        }
    }

    /// The settings as keyword arguments (a copy).
    pub fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match &self.made_from {
            Some((_, d)) => d.bind(py).copy(),
            None => Ok(PyDict::new(py)),
        }
    }

    /// A pickle: the class called again with the robot and the settings,
    /// for a tracker that has not stepped; one that has carries state
    /// (history, estimates, the watch) that a pickle cannot rebuild, and is
    /// refused with a `TypeError` (`copy.deepcopy` copies it whole).
    pub fn reduce<'py>(&self, slf: &Bound<'py, PyAny>) -> PyResult<Reduced<'py>> {
        let py = slf.py();
        let steps = self.inner.stats().steps;
        if steps > 0 || self.last.is_some() {
            let name = slf.get_type().name()?;
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "cannot pickle this zd.{name}: it has stepped ({steps} steps) and carries state (its history, estimates and health watch) that pickle cannot rebuild; pickle it before its first step or after reset(), or use copy.deepcopy to continue it"
            )));
        }
        let (robot, _) = self
            .made_from
            .as_ref()
            .ok_or_else(|| value_error("this tracker cannot be pickled"))?;
        let make = slf.get_type().getattr("_from_settings")?;
        Ok((make, (robot.clone_ref(py), self.settings(py)?)))
    }

    /// The tracker.
    pub fn tracker(&self) -> &ZdTracker<P> {
        &self.inner
    }

    /// The tracker, to change.
    pub fn tracker_mut(&mut self) -> &mut ZdTracker<P> {
        &mut self.inner
    }

    /// One update from the measured input `x` (named `name` in errors) and
    /// the desired sample; the command for the next instant.
    #[allow(clippy::too_many_arguments)]
    pub fn step<'py>(
        &mut self,
        py: Python<'py>,
        name: &str,
        x: &Bound<'py, PyAny>,
        position: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
        rotation: Option<&Bound<'py, PyAny>>,
        angular_velocity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        read_vector(x, name, &mut self.input)?;
        let sample = self
            .desired
            .read(position, velocity, rotation, angular_velocity)?;
        let info = self
            .inner
            .step(sample, &self.input, &mut self.next)
            .map_err(step_error)?;
        self.last = Some(info);
        Ok(array1(py, &self.next))
    }

    /// The last step as a dict: `status` (one word, the most severe of what
    /// the step did: `tracking`, `damped`, `bounded`, `avoiding`, `limited`,
    /// `clamped`, `held`, `collision`, `unhealthy`; the other keys are its
    /// details), `min_distance` (m, the nearest collision pair within its
    /// influence distance, None when none is), `collision` and `avoiding`
    /// (the two names of the pair that held the task or shaped the step),
    /// `position_error`, `orientation_error`,
    /// `damped`, `clamped`, `limited`, `bounded`, `broken` (None, or the
    /// bound that kept the step from its task: `input`, `kind`, `upper`),
    /// `position`, `healthy` and `warnings` (the tracker's watch over its
    /// own health; a loop that runs away raises `TrackingError`) and
    /// `model_miss` (how far the arm missed the law's prediction over the
    /// run, as a share of the motion; None when it is not compared) (None
    /// before the first).
    pub fn last_step<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(i) = &self.last else { return Ok(None) };
        let d = PyDict::new(py);
        d.set_item("position_error", i.position_error)?;
        d.set_item("orientation_error", i.orientation_error)?;
        d.set_item("damped", i.damped)?;
        d.set_item("clamped", i.clamped)?;
        d.set_item("limited", i.limited)?;
        d.set_item("bounded", i.bounded)?;
        let broken = i
            .broken
            .map(|b| {
                let w = PyDict::new(py);
                w.set_item("input", b.input)?;
                w.set_item("kind", b.kind.name())?;
                w.set_item("upper", b.upper)?;
                Ok::<_, PyErr>(w)
            })
            .transpose()?;
        d.set_item("broken", broken)?;
        d.set_item("position", array1(py, i.position.as_slice()))?;
        d.set_item("status", i.status().name())?;
        d.set_item("healthy", i.health.healthy())?;
        d.set_item("warnings", i.health.warnings())?;
        d.set_item("model_miss", self.inner.model_miss())?;
        let plant = self.inner.plant();
        let distance = i.min_distance.is_finite().then_some(i.min_distance);
        d.set_item("min_distance", distance)?;
        d.set_item(
            "collision",
            i.collision.and_then(|t| plant.constraint_pair(t)),
        )?;
        d.set_item(
            "avoiding",
            i.avoiding.and_then(|t| plant.constraint_pair(t)),
        )?;
        Ok(Some(d))
    }

    /// The tracker's counters as a dict.
    pub fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.stats();
        let d = PyDict::new(py);
        d.set_item("steps", s.steps)?;
        d.set_item("clamps", s.clamps)?;
        d.set_item("damped_steps", s.damped_steps)?;
        d.set_item("min_sigma", s.min_sigma)?;
        d.set_item("limit_events", s.limit_events)?;
        d.set_item("bound_steps", s.bound_steps)?;
        d.set_item("broken_steps", s.broken_steps)?;
        d.set_item("collision_steps", s.collision_steps)?;
        d.set_item("avoiding_steps", s.avoiding_steps)?;
        d.set_item("near_steps", s.near_steps)?;
        d.set_item(
            "min_distance",
            s.min_distance.is_finite().then_some(s.min_distance),
        )?;
        let pair = s
            .min_distance_pair
            .and_then(|t| self.inner.plant().constraint_pair(t));
        d.set_item("min_distance_pair", pair)?;
        Ok(d)
    }

    /// The servo gain the law makes up for now.
    pub fn servo_gain(&self) -> Option<f64> {
        self.inner.servo_gain()
    }

    /// Per input, the second-order servo identified online (a dict of its
    /// difference equation `a1`, `a2`, `b0`, `b1`, `e`, its `steady_gain`,
    /// `command_pole` and the law's `trust`; for a rigid-body servo its
    /// `kp`, `kv`, `trust` and `unexplained`, the share of the motion the
    /// fit left unexplained; None where not identified); None unless the
    /// model identifies one.
    pub fn identified_servo<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<Vec<Option<Bound<'py, PyDict>>>>> {
        if let Some(gains) = self.inner.identified_gains() {
            return gains
                .iter()
                .map(|g| {
                    g.map(|g| -> PyResult<Bound<'py, PyDict>> {
                        let d = PyDict::new(py);
                        d.set_item("kp", g.kp)?;
                        d.set_item("kv", g.kv)?;
                        d.set_item("trust", g.trust)?;
                        d.set_item("unexplained", g.unexplained)?;
                        Ok(d)
                    })
                    .transpose()
                })
                .collect::<PyResult<_>>()
                .map(Some);
        }
        let fits = self.inner.identified_servos();
        if fits.is_empty() {
            return Ok(None);
        }
        let dict = |f: &zd_core::IdentifiedServo| -> PyResult<Bound<'py, PyDict>> {
            let d = PyDict::new(py);
            for (k, v) in [
                ("a1", f.arx.a1),
                ("a2", f.arx.a2),
                ("b0", f.arx.b0),
                ("b1", f.arx.b1),
                ("e", f.arx.e),
                ("steady_gain", f.arx.steady_gain()),
                ("command_pole", f.arx.command_pole()),
                ("trust", f.trust),
            ] {
                d.set_item(k, v)?;
            }
            Ok(d)
        };
        fits.iter()
            .map(|f| f.as_ref().map(dict).transpose())
            .collect::<PyResult<_>>()
            .map(Some)
    }

    /// Forgets the history, the counters and the last step.
    pub fn reset(&mut self) {
        self.inner.reset();
        self.last = None;
    }
}

/// A look-ahead tracker of a serial chain (docs/tracking.md): each `step`
/// takes the measured joints `θ_k` and the desired sample at `t_k` and
/// returns `θ_{k+1}`, the command for the next instant. `derivative`
/// defaults to `"unknown"` (the law estimates the path's velocity; pass
/// `derivative="known"` and a `velocity` to each step to give it), where a
/// scenario file defaults to `"known"` for its analytic paths.
#[pyclass(name = "SerialTracker", module = "zd")]
pub struct SerialTracker(Loop<SerialArm>);

/// The health watch's settings from the keyword argument `watch`: None, or
/// a dict with `tolerance` (m, plus rad for a pose) and `diverge_after`
/// (s), the scenario's `[watch]` (docs/reliability.md, "The health watch").
pub fn watch_config(watch: Option<&Bound<'_, PyDict>>) -> PyResult<zd_control::WatchConfig> {
    let mut w = zd_control::WatchConfig::default();
    let Some(d) = watch else { return Ok(w) };
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        let slot = match key.as_str() {
            "tolerance" => &mut w.tolerance,
            "diverge_after" => &mut w.diverge_after,
            other => {
                return Err(value_error(format!(
                    "watch: unknown key {other:?}; expected tolerance, diverge_after"
                )))
            }
        };
        *slot = crate::convert::number(Some(&v), &format!("watch[{key:?}]"), *slot)?;
    }
    w.check().map_err(value_error)?;
    Ok(w)
}

/// The serial tracker of `config` on `chain`, with the posture objective's
/// reference (None: θ0) and the motion limits of the keyword argument
/// `limits`.
fn serial_tracker(
    chain: &Arc<zd_kinematics::SerialChain>,
    config: TrackerConfig,
    reference: Option<&[f64]>,
    limits: Option<&Bound<'_, PyDict>>,
) -> PyResult<zd_control::SerialTracker> {
    let mut inner = zd_control::SerialTracker::new(chain.clone(), config).map_err(value_error)?;
    if let Some(r) = reference {
        inner = inner.with_posture_reference(r).map_err(value_error)?;
    }
    with_limits(inner, limits, |s| s.for_chain(chain))
}

/// A serial tracker's configuration from its keyword arguments (no
/// algorithm: the default's).
fn serial_config(
    algorithm: Option<Algorithm>,
    task: Option<&Bound<'_, PyAny>>,
    joint_limits: Option<&Bound<'_, PyAny>>,
    underactuated: bool,
    common: Common,
) -> PyResult<TrackerConfig> {
    let task = word(task, "task", "pose", "planar, position, pose")?;
    let joint_limits = word(joint_limits, "joint_limits", "clamp", LIMIT_WORDS)?;
    let algorithm = algorithm.unwrap_or(TrackerConfig::default().law.algorithm);
    Ok(
        TrackerConfig::new(algorithm, parsed::<Task>("task", &task)?, common.tau)
            .with_h(common.h)
            .with_derivative(common.derivative)
            .with_joint_limits(parsed::<LimitPolicy>("joint_limits", &joint_limits)?)
            .with_underactuated(underactuated)
            .with_model(common.model),
    )
}

#[pymethods]
impl SerialTracker {
    /// Builds the tracker; `ValueError` names a bad setting. `history`,
    /// `servo_gain`, `estimate_window` and `latency` are the scenario's
    /// `[model]`, `limits` (a dict) its `[limits]` (docs/real-plants.md);
    /// `posture` (None, `"theta0"` or joint values) with `posture_gain`,
    /// `limit_avoidance` with `limit_margin` and `limit_gain`, and
    /// `manipulability` with `manipulability_gain` are its `[redundancy]`
    /// (docs/redundancy.md). `servo` is a second-order servo the law makes
    /// up for: a dict of the actuator's `kp`, `kv`, `inertia`, `load`, or
    /// `"identify"` (docs/real-plants.md, "Second-order actuators").
    /// `watch` (a dict of `tolerance` and `diverge_after`) is its `[watch]`
    /// (docs/reliability.md, "The health watch"). `collision` (a dict of
    /// `self`, `d_safe`, `d_influence`, `approach_speed`, `srdf`,
    /// `package_path`) and `obstacles` (a list of `zd.Obstacle` or dicts of
    /// `shape`, `size`, `radius`, `length`, `filename`, `scale`, `xyz`,
    /// `rpy`, `name`) are its `[collision]` and `[[obstacles]]`
    /// (docs/collision.md); either alone turns collision constraints on.
    #[new]
    #[pyo3(signature = (chain, algorithm = None, task = None, tau = None, h = None,
        derivative = None, joint_limits = None, history = None,
        servo_gain = None, latency = None, estimate_window = None, underactuated = None,
        limits = None, *, posture = None, posture_gain = None, limit_avoidance = None,
        limit_margin = None, limit_gain = None, manipulability = None,
        manipulability_gain = None, servo = None, watch = None, collision = None,
        obstacles = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        chain: PyRef<'_, SerialChain>,
        algorithm: Option<&Bound<'_, PyAny>>,
        task: Option<&Bound<'_, PyAny>>,
        tau: Option<&Bound<'_, PyAny>>,
        h: Option<&Bound<'_, PyAny>>,
        derivative: Option<&Bound<'_, PyAny>>,
        joint_limits: Option<&Bound<'_, PyAny>>,
        history: Option<&Bound<'_, PyAny>>,
        servo_gain: Option<&Bound<'_, PyAny>>,
        latency: Option<&Bound<'_, PyAny>>,
        estimate_window: Option<&Bound<'_, PyAny>>,
        underactuated: Option<&Bound<'_, PyAny>>,
        limits: Option<&Bound<'_, PyAny>>,
        posture: Option<&Bound<'_, PyAny>>,
        posture_gain: Option<&Bound<'_, PyAny>>,
        limit_avoidance: Option<&Bound<'_, PyAny>>,
        limit_margin: Option<&Bound<'_, PyAny>>,
        limit_gain: Option<&Bound<'_, PyAny>>,
        manipulability: Option<&Bound<'_, PyAny>>,
        manipulability_gain: Option<&Bound<'_, PyAny>>,
        servo: Option<&Bound<'_, PyAny>>,
        watch: Option<&Bound<'_, PyAny>>,
        collision: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let py = chain.py();
        #[rustfmt::skip]
        let settings = given!(py; algorithm, task, tau, h, derivative, joint_limits, history,
            servo_gain, latency, estimate_window, limits, posture, servo, watch, underactuated,
            collision, obstacles)?;
        let limits = dict(limits, "limits", LIMIT_KEYS)?;
        let watch = dict(watch, "watch", "tolerance, diverge_after")?;
        let underactuated = flag(underactuated, "underactuated", false)?;
        let objectives = Objectives {
            posture,
            posture_gain: optional_number(posture_gain, "posture_gain")?,
            limit_avoidance: flag(limit_avoidance, "limit_avoidance", false)?,
            limit_margin: optional_number(limit_margin, "limit_margin")?,
            limit_gain: optional_number(limit_gain, "limit_gain")?,
            manipulability: flag(manipulability, "manipulability", false)?,
            manipulability_gain: optional_number(manipulability_gain, "manipulability_gain")?,
        };
        objectives.record(settings.bind(py))?;
        let (redundancy, reference) = objectives.build()?;
        let algorithm = algorithm.map(self::algorithm).transpose()?;
        let common = Common::read(
            tau,
            h,
            derivative,
            history,
            servo_gain,
            latency,
            estimate_window,
            servo,
        )?;
        let (derivative, reads_velocity) = (common.derivative, common.reads_velocity());
        let config = serial_config(algorithm, task, joint_limits, underactuated, common)?
            .with_redundancy(redundancy)
            .with_watch(watch_config(watch)?);
        let mut inner = serial_tracker(&chain.chain, config, reference.as_deref(), limits)?;
        if let Some(model) = crate::collision::model(&chain, collision, obstacles)? {
            inner = inner.with_collision(model).map_err(value_error)?;
        }
        let mut l = Loop::new(inner, derivative);
        l.reads_velocity = reads_velocity;
        l.made_from = Some((chain.into_pyobject(py)?.into_any().unbind(), settings));
        Ok(Self(l))
    }

    /// One update: from the measured joints `theta` (n,) and the desired
    /// sample (position (3,), its velocity, rotation (3, 3), angular
    /// velocity), the joints to command for the next instant, shape (n,).
    /// Pass the sample at `t_{k+L}`, `L = lead_steps` (the model's latency,
    /// one more for DIK). `joint_velocity` (n,): the joints' measured
    /// velocity, which a rigid-body servo model then takes instead of its
    /// own estimate.
    #[pyo3(signature = (theta, position, velocity = None, rotation = None, angular_velocity = None, *, joint_velocity = None))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        position: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
        rotation: Option<&Bound<'py, PyAny>>,
        angular_velocity: Option<&Bound<'py, PyAny>>,
        joint_velocity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let task = self.0.tracker().arm_config().task;
        if task != Task::Pose {
            for (name, given) in [
                ("rotation", rotation),
                ("angular_velocity", angular_velocity),
            ] {
                if given.is_some_and(|v| !v.is_none()) {
                    return Err(value_error(format!(
                        "{name}: given, but the {} task has no orientation (build the tracker with task=\"pose\" to track one)",
                        task.name()
                    )));
                }
            }
        }
        if joint_velocity.is_some_and(|v| !v.is_none()) && !self.0.reads_velocity {
            return Err(value_error(
                "joint_velocity: given, but only a rigid-body servo model (servo={\"rigid\": True, ...}) reads a measured joint velocity; this tracker's does not (leave it out)",
            ));
        }
        if let Some(v) = joint_velocity.filter(|v| !v.is_none()) {
            let mut rates = vec![0.0; self.0.tracker().input_dim()];
            read_vector(v, "joint_velocity", &mut rates)?;
            self.0
                .tracker_mut()
                .measure_velocity(&rates)
                .map_err(|e| value_error(format!("joint_velocity: {e}")))?;
        }
        self.0.step(
            py,
            "theta",
            theta,
            position,
            velocity,
            rotation,
            angular_velocity,
        )
    }

    /// What the last step did (None before the first): `position_error`
    /// and `orientation_error` at the measured θ, `damped`, `clamped`
    /// (joints clamped), `limited`, and the tip `position` it measured.
    #[getter]
    fn last_step<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.0.last_step(py)
    }

    /// Counters over the tracker's life.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.0.stats(py)
    }

    /// Steps ahead the desired sample must be: the model's latency, plus
    /// one for DIK (which steps toward the next sample).
    #[getter]
    fn lead_steps(&self) -> usize {
        Tracker::lead_steps(self.0.tracker())
    }

    /// The servo gain the law makes up for now (its estimate when it
    /// identifies it online); None without a servo in its model.
    #[getter]
    fn servo_gain(&self) -> Option<f64> {
        self.0.servo_gain()
    }

    /// Per joint, the second-order servo identified online (`servo =
    /// "identify"`): a dict of its difference equation, steady gain,
    /// command pole and trust, None where not identified; None without.
    #[getter]
    fn identified_servo<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<Vec<Option<Bound<'py, PyDict>>>>> {
        self.0.identified_servo(py)
    }

    /// Why the rigid-body servo's gains identified online are not accepted
    /// yet, in words (None once they are, or without such an estimate).
    #[getter]
    fn not_identified(&self) -> Option<&'static str> {
        self.0
            .tracker()
            .not_identified()
            .map(zd_core::NotIdentified::reason)
    }

    /// The algorithm's name.
    #[getter]
    fn algorithm(&self) -> String {
        Tracker::algorithm(self.0.tracker()).name().to_string()
    }

    /// Sampling gap τ (s).
    #[getter]
    fn tau(&self) -> f64 {
        Tracker::tau(self.0.tracker())
    }

    /// The keyword arguments it was built with: `zd.SerialTracker(chain,
    /// **t.settings)` builds the same tracker, afresh.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.0.settings(py)
    }

    /// A pickle: a fresh tracker of the same chain and settings (the
    /// history of steps is not kept).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py>> {
        slf.borrow().0.reduce(slf.as_any())
    }

    /// A copy that continues as this tracker would: its whole state (the
    /// history, estimates, health watch, counters) copied.
    fn __copy__(&self, py: Python<'_>) -> Self {
        Self(self.0.duplicate(py))
    }

    /// As `__copy__` (the chain is shared: it does not change).
    fn __deepcopy__(&self, py: Python<'_>, _memo: &Bound<'_, PyAny>) -> Self {
        Self(self.0.duplicate(py))
    }

    /// The tracker of `chain` with `settings` (what a pickle calls).
    #[staticmethod]
    fn _from_settings<'py>(
        chain: &Bound<'py, PyAny>,
        settings: &Bound<'py, PyDict>,
    ) -> PyResult<Bound<'py, PyAny>> {
        chain
            .py()
            .get_type::<SerialTracker>()
            .call((chain,), Some(settings))
    }

    fn __repr__(&self) -> String {
        let t = self.0.tracker();
        format!(
            "zd.SerialTracker(algorithm={:?}, task={:?}, tau={}, dof={})",
            Tracker::algorithm(t).name(),
            t.arm_config().task.name(),
            zd_core::ShortNumber(Tracker::tau(t)),
            Tracker::input_dim(t)
        )
    }

    /// Moves obstacle `index` to `xyz` (base frame; turned by `rpy`, by
    /// default as given), moving on with `velocity` (m/s) and
    /// `angular_velocity` (rad/s), for the next step: the step's rows make
    /// up for the distance its motion closes (docs/collision.md, "Moving
    /// obstacles"). `ValueError` without collision constraints, for an
    /// index past the obstacles or values that are not finite.
    #[pyo3(signature = (index, xyz, rpy = None, velocity = None, angular_velocity = None))]
    fn set_obstacle(
        &mut self,
        index: &Bound<'_, PyAny>,
        xyz: &Bound<'_, PyAny>,
        rpy: Option<&Bound<'_, PyAny>>,
        velocity: Option<&Bound<'_, PyAny>>,
        angular_velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let vector = |v: Option<&Bound<'_, PyAny>>, name: &str| -> PyResult<Option<[f64; 3]>> {
            let Some(v) = v.filter(|v| !v.is_none()) else {
                return Ok(None);
            };
            let mut out = [0.0; 3];
            crate::convert::read_vector(v, name, &mut out)?;
            Ok(Some(out))
        };
        crate::convert::refuse_bool(index, "index", "an obstacle's index")?;
        let index: i64 = index.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err("index: expected an obstacle's index (an int)")
        })?;
        let index = usize::try_from(index).map_err(|_| {
            value_error(format!(
                "index: {index} is not an obstacle's index (0 or more)"
            ))
        })?;
        if xyz.is_none() {
            return Err(pyo3::exceptions::PyTypeError::new_err(
                "xyz: expected the obstacle's position (3 numbers), got None",
            ));
        }
        let at = vector(Some(xyz), "xyz")?.unwrap_or_default();
        let t = self.0.tracker_mut();
        let model = t.plant().collision_model().ok_or_else(|| {
            value_error("set_obstacle: the tracker has no collision constraints (give collision= or obstacles=)")
        })?;
        let rotation = match vector(rpy, "rpy")? {
            Some(r) => nalgebra::UnitQuaternion::from_euler_angles(r[0], r[1], r[2]),
            None => model.obstacle_pose(index).map_err(value_error)?.rotation,
        };
        let pose = nalgebra::Isometry3::from_parts(at.into(), rotation);
        let v = vector(velocity, "velocity")?.unwrap_or_default();
        let w = vector(angular_velocity, "angular_velocity")?.unwrap_or_default();
        t.set_obstacle_motion(index, &pose, v, w)
            .map_err(value_error)
    }

    /// The collision pairs within their influence distance at the last
    /// step, each a dict of `pair`, `distance`, `point_a`, `point_b`,
    /// `normal`, `drift` (empty without collision constraints).
    fn near_pairs<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let arm = self.0.tracker().plant();
        let Some(model) = arm.collision_model() else {
            return Ok(Vec::new());
        };
        arm.near_pairs()
            .iter()
            .map(|n| crate::collision::near_pair(py, model, n))
            .collect()
    }

    /// Forgets the history and the counters: the next step starts afresh.
    fn reset(&mut self) {
        self.0.reset();
    }
}

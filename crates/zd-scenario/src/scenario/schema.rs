//! The scenario file as written: the TOML schema, each table with its
//! defaults. Building a scenario from it is `build.rs`.

use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use serde::Deserialize;
use zd_control::path::PathSpec;
use zd_control::{Redundancy, RedundancyOptions, SimulatedActuator};
use zd_core::{ActuatorModel, Damping, MotionLimits, MotionPolicy, ServoEstimate};
use zd_kinematics::stewart::{GeometrySpec, StewartGeometry};

use super::{shown, toml_error};

/// The JSON Schema of a scenario file (draft 2020-12), generated from
/// [`ScenarioFile`] and the tables it holds: what `zd schema` prints and
/// `docs/scenario.schema.json` holds, for an editor to check a scenario
/// file as it is written (docs/scenario.md). Its text ends in a newline.
pub fn json_schema() -> String {
    let mut schema = schemars::schema_for!(ScenarioFile);
    schema.insert("title".into(), "zd scenario file".into());
    // serde's aliases, which schemars leaves out: the same schema under
    // the other name.
    for (table, name, alias) in SCHEMA_ALIASES {
        let properties = schema
            .get_mut("$defs")
            .and_then(|d| d.get_mut(table))
            .and_then(|t| t.get_mut("properties"))
            .and_then(|p| p.as_object_mut());
        if let Some(p) = properties {
            if let Some(s) = p.get(name).cloned() {
                p.insert(alias.into(), s);
            }
        }
    }
    let mut text = serde_json::to_string_pretty(&schema).expect("a schema is JSON");
    text.push('\n');
    text
}

/// The keys a table also reads under another name (serde's `alias`):
/// `(table, key, alias)`.
const SCHEMA_ALIASES: [(&str, &str, &str); 3] = [
    ("PathSpec", "time", "duration"),
    ("GeometrySpec", "base_anchors", "base"),
    ("GeometrySpec", "platform_anchors", "platform"),
];

/// The scenario file as written.
#[derive(Deserialize, Debug, Clone, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// `serial` (default) or `stewart`.
    pub robot: Option<String>,
    /// Serial arms: URDF file, relative to the scenario file.
    pub urdf: Option<String>,
    /// Base link.
    pub base: Option<String>,
    /// Tip link.
    pub tip: Option<String>,
    /// Serial arms: `planar`, `position` or `pose`.
    pub task: Option<String>,
    /// Serial arms: initial joint values (default: the middle of each joint's limits, 0 where unlimited).
    pub theta0: Option<Vec<f64>>,
    /// Stewart platforms: initial pose `[x, y, z]` or `[x, y, z, roll, pitch, yaw]` (default: home).
    pub pose0: Option<Vec<f64>>,
    /// Stewart platforms: anchors and leg limits (default: the paper's geometry, docs/tracking.md).
    pub geometry: Option<GeometrySpec>,
    /// Sampling gap(s) in seconds: a number or a list.
    #[schemars(with = "NumberOrList")]
    pub tau: toml::Value,
    /// Run length in seconds.
    pub duration: f64,
    /// Gain h = λτ (default 0.1).
    pub h: Option<f64>,
    /// Algorithms: `NI`, catalogue trackers (`ZD-III`), formula names, or
    /// a formula's coefficients (`"26/51, -5/34, …"`).
    pub algorithms: Vec<String>,
    /// `known` or `unknown` (default: known for analytic paths, unknown for waypoints).
    pub derivative: Option<String>,
    /// `ignore`, `clamp` (default) or `error`, for joint limits.
    pub joint_limits: Option<String>,
    /// The same for a Stewart platform's leg limits.
    pub leg_limits: Option<String>,
    /// Largest steady-state position error (m) that still counts as
    /// tracking (default: 1 % of the path's size).
    pub tolerance: Option<f64>,
    /// The same for the orientation (rad, pose tasks; default 0.01).
    pub tolerance_rad: Option<f64>,
    /// Accept a task with more rows than the arm has joints (tracked in
    /// the least-squares sense).
    pub underactuated: Option<bool>,
    /// Damped least squares near singularities.
    pub damping: Option<DampingSpec>,
    /// The simulated plant the loop closes through (default: ideal).
    pub plant: Option<PlantSpec>,
    /// What the law knows of the plant (default: nothing, the paper's law).
    pub model: Option<ModelSpec>,
    /// Velocity, acceleration and jerk limits on the commands, and a
    /// smooth start.
    pub limits: Option<LimitsSpec>,
    /// Secondary objectives of a redundant arm, in its task's null space.
    pub redundancy: Option<RedundancySpec>,
    /// The health watch: `tolerance` (m, plus rad for a pose; default
    /// 0.01) and `diverge_after` (s, default 0.25) (docs/reliability.md,
    /// "The health watch").
    pub watch: Option<zd_control::WatchConfig>,
    /// Serial arms: collision pairs as constraints of the step —
    /// self-collision, the safety and influence distances, an SRDF, the
    /// package path (docs/collision.md).
    pub collision: Option<zd_collision::CollisionConfig>,
    /// Serial arms: obstacles around the arm, each a shape at a pose in the
    /// base frame, fixed or moving along a path (docs/collision.md).
    pub obstacles: Option<Vec<ObstacleTable>>,
    /// The desired path.
    pub path: PathSpec,
}

/// An `[[obstacles]]` table: the shape and pose in URDF's words, and an
/// `[obstacles.path]` of the kinds of `[path]` that moves its origin (from
/// `xyz` where the path starts at a start point).
#[derive(Debug, Clone, schemars::JsonSchema)]
#[schemars(deny_unknown_fields)]
pub struct ObstacleTable {
    /// The shape and its pose.
    #[serde(flatten)]
    pub spec: zd_collision::ObstacleSpec,
    /// The path its origin follows over the run (its turn held).
    pub path: Option<PathSpec>,
}

impl<'de> Deserialize<'de> for ObstacleTable {
    /// The table less `path` read as the shape, whose unknown keys are
    /// refused (serde's `flatten` would let them through).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let mut table = serde_json::Map::<String, serde_json::Value>::deserialize(d)?;
        let path = table
            .remove("path")
            .map(|p| serde_json::from_value(p).map_err(|e| D::Error::custom(format!("path: {e}"))))
            .transpose()?;
        let spec =
            serde_json::from_value(serde_json::Value::Object(table)).map_err(D::Error::custom)?;
        Ok(Self { spec, path })
    }
}

/// The `[damping]` table: damped least squares engages when the smallest
/// singular value of the task Jacobian, position rows divided by the
/// chain's length, falls below `threshold`.
#[derive(Deserialize, Debug, Clone, Copy, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// Unit-free `σ_min` threshold (default 0.05).
    pub threshold: Option<f64>,
    /// The damping reached at `σ_min = 0` (default 0.05).
    pub max_damping: Option<f64>,
    /// Below the threshold, take the undamped step when every joint stays
    /// within its URDF velocity limit (default: the arm's,
    /// `zd_control::ArmConfig::exact_within_limits`).
    pub exact_within_limits: Option<bool>,
}

impl DampingSpec {
    pub(super) fn build(&self) -> Result<Damping> {
        let d = Damping::DEFAULT;
        let threshold = self.threshold.unwrap_or(d.threshold);
        let max_damping = self.max_damping.unwrap_or(d.max_damping);
        for (field, v) in [("threshold", threshold), ("max_damping", max_damping)] {
            if !v.is_finite() || v < 0.0 {
                bail!("damping.{field} = {v}: must be finite and at least 0");
            }
        }
        Ok(Damping {
            threshold,
            max_damping,
        })
    }
}

/// The `[redundancy]` table (docs/redundancy.md): secondary objectives in
/// the task's null space. `posture = "theta0"` (or a list of joint values)
/// returns to that configuration at `posture_gain` (1/s, default 1);
/// `limit_avoidance = true` pushes joints out of `limit_margin` (a
/// fraction of each range, default 0.1) at `limit_gain` (1/s, default 1);
/// `manipulability = true` climbs `log √det(J Jᵀ)` at `manipulability_gain`
/// (rad/s, default 0.1).
#[derive(Deserialize, Debug, Clone, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RedundancySpec {
    /// `"theta0"` or a list of joint values.
    #[schemars(with = "Option<ListOrWord>")]
    pub posture: Option<toml::Value>,
    /// 1/s.
    pub posture_gain: Option<f64>,
    /// Whether to stay away from the joint limits.
    pub limit_avoidance: Option<bool>,
    /// A fraction of each joint's range.
    pub limit_margin: Option<f64>,
    /// 1/s.
    pub limit_gain: Option<f64>,
    /// Whether to stay away from singularities.
    pub manipulability: Option<bool>,
    /// rad/s.
    pub manipulability_gain: Option<f64>,
}

impl RedundancySpec {
    /// The objectives, and the posture reference when one is given as a list.
    pub(super) fn build(&self, dof: usize) -> Result<(Redundancy, Option<Vec<f64>>)> {
        let reference = match &self.posture {
            None => None,
            Some(toml::Value::String(w)) if w.eq_ignore_ascii_case("theta0") => Some(None),
            Some(toml::Value::Array(items)) => Some(Some(posture_list(items, dof)?)),
            Some(other) => bail!(
                "redundancy.posture: expected \"theta0\" or a list of {dof} joint values, got {other}"
            ),
        };
        let options = RedundancyOptions {
            posture: reference.is_some(),
            posture_gain: self.posture_gain,
            limit_avoidance: self.limit_avoidance.unwrap_or(false),
            limit_margin: self.limit_margin,
            limit_gain: self.limit_gain,
            manipulability: self.manipulability.unwrap_or(false),
            manipulability_gain: self.manipulability_gain,
        };
        let r = Redundancy::from_options(&options).map_err(|e| anyhow!("redundancy.{e}"))?;
        Ok((r, reference.flatten()))
    }
}

/// A posture given as a list of `dof` finite joint values.
fn posture_list(items: &[toml::Value], dof: usize) -> Result<Vec<f64>> {
    if items.len() != dof {
        bail!(
            "redundancy.posture: {} values for a chain of {dof} joints",
            items.len()
        );
    }
    items
        .iter()
        .enumerate()
        .map(|(i, v)| match v {
            toml::Value::Float(x) if x.is_finite() => Ok(*x),
            toml::Value::Integer(k) => Ok(*k as f64),
            other => bail!("redundancy.posture[{i}]: expected a finite number, got {other}"),
        })
        .collect()
}

/// The `[plant]` table (docs/real-plants.md): a first-order servo
/// (`servo_gain`, the fraction of the gap closed per step, or
/// `servo_time_constant` in seconds), a `latency` in steps, Gaussian
/// `noise_sigma` on the measured inputs with its `seed`, and `quantization`
/// (rad or m per count).
#[derive(Deserialize, Debug, Clone, Copy, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// Fraction of the gap closed per step, in (0, 1].
    pub servo_gain: Option<f64>,
    /// Servo time constant (s).
    pub servo_time_constant: Option<f64>,
    /// Steps between a command and the servo acting on it.
    #[serde(default, deserialize_with = "latency_steps")]
    pub latency: Option<usize>,
    /// Measurement noise (rad or m).
    pub noise_sigma: Option<f64>,
    /// Seed of the noise (default 0).
    #[serde(default, deserialize_with = "noise_seed")]
    pub seed: Option<u64>,
    /// Measurement counts (rad or m per count).
    pub quantization: Option<f64>,
    /// A second-order servo's stiffness (with `servo_inertia`).
    #[serde(default, deserialize_with = "one_number")]
    pub servo_kp: Option<f64>,
    /// A second-order servo's damping (default 0).
    #[serde(default, deserialize_with = "one_number")]
    pub servo_kv: Option<f64>,
    /// A second-order servo's inertia per joint.
    #[serde(default, deserialize_with = "one_number")]
    pub servo_inertia: Option<f64>,
    /// A second-order servo's constant load (default 0).
    #[serde(default, deserialize_with = "one_number")]
    pub servo_load: Option<f64>,
}

/// A whole number of at least 0 for `key`, in the user's words when it is
/// not one: `latency: expected a whole number of steps >= 0, got -1`
/// (serde's own message names the Rust type, `expected usize`).
fn whole_number<'de, D, T>(d: D, key: &str, what: &str) -> std::result::Result<Option<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: TryFrom<u64>,
{
    use serde::de::Error;
    let v = toml::Value::deserialize(d)?;
    let fail = |got: String| D::Error::custom(format!("{key}: expected {what} >= 0, got {got}"));
    match v {
        toml::Value::Integer(i) => u64::try_from(i)
            .ok()
            .and_then(|u| T::try_from(u).ok())
            .map(Some)
            .ok_or_else(|| fail(i.to_string())),
        toml::Value::Float(x) => Err(fail(zd_control::run::number_shown(x))),
        toml::Value::String(w) => Err(fail(format!("{w:?}"))),
        other => Err(fail(format!("a {}", other.type_str()))),
    }
}

fn latency_steps<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<usize>, D::Error> {
    whole_number(d, "latency", "a whole number of steps")
}

fn noise_seed<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<u64>, D::Error> {
    whole_number(d, "seed", "a whole number")
}

fn estimate_window_steps<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<usize>, D::Error> {
    whole_number(d, "estimate_window", "a whole number of steps")
}

fn identify_window_steps<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<usize>, D::Error> {
    whole_number(d, "identify_window", "a whole number of steps")
}

/// A second-order servo from the four `servo_*` keys of `[plant]` or
/// `[model]`: `None` when none is given; `kp` and `inertia` go together,
/// and a message names the keys given and the ones missing.
fn pd_servo(
    kp: Option<f64>,
    kv: Option<f64>,
    inertia: Option<f64>,
    load: Option<f64>,
    prefix: &str,
) -> Result<Option<zd_core::PdActuator>> {
    match (kp, inertia) {
        (None, None) if kv.is_none() && load.is_none() => Ok(None),
        (Some(kp), Some(m)) => {
            let p =
                zd_core::PdActuator::new(kp, kv.unwrap_or(0.0), m).with_load(load.unwrap_or(0.0));
            p.check().map_err(|e| anyhow!("{prefix}{e}"))?;
            Ok(Some(p))
        }
        _ => {
            let keys = [
                ("servo_kp", kp),
                ("servo_kv", kv),
                ("servo_inertia", inertia),
                ("servo_load", load),
            ];
            let given: Vec<String> = keys
                .iter()
                .filter_map(|(k, v)| {
                    v.map(|v| format!("{prefix}{k} = {}", zd_control::run::number_shown(v)))
                })
                .collect();
            let missing: Vec<&str> = [("servo_kp", kp), ("servo_inertia", inertia)]
                .iter()
                .filter(|(_, v)| v.is_none())
                .map(|(k, _)| *k)
                .collect();
            bail!(
                "{} without {}: a second-order servo needs servo_kp and servo_inertia (servo_kv and servo_load default to 0)",
                given.join(", "),
                missing.join(" and ")
            )
        }
    }
}

/// One number for a servo key of a scenario: its servo is the same on
/// every joint (a list is refused in words; serde's says `expected f64`).
fn one_number<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<f64>, D::Error> {
    use serde::de::Error;
    match toml::Value::deserialize(d)? {
        toml::Value::Float(x) => Ok(Some(x)),
        toml::Value::Integer(i) => Ok(Some(i as f64)),
        toml::Value::Array(_) => Err(D::Error::custom(
            "expected one number, got a list: a scenario's servo is the same on every joint (per-joint lists are for the Python package's servo dict)",
        )),
        other => Err(D::Error::custom(format!(
            "expected a number, got a {}",
            other.type_str()
        ))),
    }
}

impl PlantSpec {
    pub(super) fn build(&self) -> Result<SimulatedActuator> {
        let mut p = SimulatedActuator::default();
        match (self.servo_gain, self.servo_time_constant) {
            (Some(_), Some(_)) => {
                bail!("plant: servo_gain and servo_time_constant: give one of them")
            }
            (Some(kp), None) => p = p.with_servo_gain(kp),
            (None, Some(t)) => p = p.with_servo_time_constant(t),
            (None, None) => {}
        }
        let pd = pd_servo(
            self.servo_kp,
            self.servo_kv,
            self.servo_inertia,
            self.servo_load,
            "plant.",
        )?;
        if let Some(pd) = pd {
            if p.servo != zd_control::Servo::Ideal {
                bail!("plant: a first-order servo and servo_kp: give one of them");
            }
            p = p.with_servo(zd_control::Servo::Pd(pd));
        }
        p = p
            .with_latency(self.latency.unwrap_or(0))
            .with_noise(self.noise_sigma.unwrap_or(0.0), self.seed.unwrap_or(0))
            .with_quantization(self.quantization.unwrap_or(0.0));
        p.check().map_err(|e| anyhow!("plant.{e}"))?;
        Ok(p)
    }
}

/// A value that is a number or a word: `servo_gain = 0.1` or `"estimate"`.
/// The Python package builds it straight from its argument.
#[derive(Deserialize, Debug, Clone, PartialEq, schemars::JsonSchema)]
#[serde(untagged)]
pub enum NumberOrWord {
    /// A number.
    Number(f64),
    /// A word.
    Word(String),
    /// Anything else: the table's check refuses it, saying what it got.
    #[schemars(skip)]
    Other(toml::Value),
}

/// A value that is a list of numbers or a word: `velocity = [2.1, …]` or
/// `"urdf"`. The Python package builds it straight from its argument.
#[derive(Deserialize, Debug, Clone, PartialEq, schemars::JsonSchema)]
#[serde(untagged)]
pub enum ListOrWord {
    /// Numbers, one per input.
    List(Vec<f64>),
    /// A word.
    Word(String),
    /// Anything else: the table's check refuses it, saying what it got.
    #[schemars(skip)]
    Other(toml::Value),
}

/// A number or a list of numbers (the schema of `tau`).
#[derive(schemars::JsonSchema)]
#[serde(untagged)]
#[allow(dead_code)]
enum NumberOrList {
    /// One number.
    Number(f64),
    /// Several.
    List(Vec<f64>),
}

/// The `[model]` table (docs/real-plants.md): what the law knows of its
/// plant, `history = "measured" | "commanded"`, a first-order servo's
/// `servo_gain` (a number, or `"estimate"` with an optional
/// `estimate_window`) and the `latency` in steps to predict across.
#[derive(Deserialize, Debug, Clone, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Where the formula's values come from.
    pub history: Option<String>,
    /// The servo's fraction of the gap closed per step, or `"estimate"`.
    pub servo_gain: Option<NumberOrWord>,
    /// Steps the online estimate's least squares runs over (default 50).
    #[serde(default, deserialize_with = "estimate_window_steps")]
    pub estimate_window: Option<usize>,
    /// Steps of latency to predict across.
    #[serde(default, deserialize_with = "latency_steps")]
    pub latency: Option<usize>,
    /// A known second-order servo's stiffness (with `servo_inertia`).
    #[serde(default, deserialize_with = "one_number")]
    pub servo_kp: Option<f64>,
    /// A known second-order servo's damping (default 0).
    #[serde(default, deserialize_with = "one_number")]
    pub servo_kv: Option<f64>,
    /// A known second-order servo's inertia.
    #[serde(default, deserialize_with = "one_number")]
    pub servo_inertia: Option<f64>,
    /// A known second-order servo's constant load (default 0).
    #[serde(default, deserialize_with = "one_number")]
    pub servo_load: Option<f64>,
    /// `"identify"`: a second-order servo identified online.
    pub second_order: Option<String>,
    /// The identification's settings (docs/real-plants.md): steps before
    /// a fit is trusted, forgetting per step, smallest steady gain, and
    /// the first-order gain assumed until then.
    #[serde(default, deserialize_with = "identify_window_steps")]
    pub identify_window: Option<usize>,
    /// Forgetting factor per step, in (0, 1].
    pub identify_forgetting: Option<f64>,
    /// Smallest steady gain of a fit accepted.
    pub identify_floor: Option<f64>,
    /// The gain assumed until a fit is accepted.
    pub identify_initial_gain: Option<f64>,
    /// Or a time constant (s) to guess it from at each sampling gap.
    pub identify_time_constant: Option<f64>,
}

impl ModelSpec {
    /// What the law knows, checked; `prefix` names the table in messages
    /// (`"model."`: `model.servo_gain: …`).
    ///
    /// # Errors
    /// A value that cannot be used.
    pub fn build(&self, prefix: &str) -> Result<ActuatorModel> {
        let mut m = ActuatorModel::default();
        if let Some(h) = &self.history {
            m = m.with_history(h.parse().map_err(|e| anyhow!("{prefix}history: {e}"))?);
        }
        match &self.servo_gain {
            None => {}
            Some(NumberOrWord::Number(kp)) => m = m.with_servo_gain(*kp),
            Some(NumberOrWord::Word(s)) if s.eq_ignore_ascii_case("estimate") => {
                let mut e = ServoEstimate::default();
                if let Some(w) = self.estimate_window {
                    e.window = w;
                }
                m = m.with_estimated_servo_gain(e);
            }
            Some(other) => {
                let got = match other {
                    NumberOrWord::Word(w) => format!("{w:?}"),
                    NumberOrWord::Other(v) => v.to_string(),
                    NumberOrWord::Number(kp) => kp.to_string(),
                };
                bail!("{prefix}servo_gain: expected a number in (0, 1] or \"estimate\", got {got}")
            }
        }
        if self.estimate_window.is_some()
            && !matches!(m.servo_gain, Some(zd_core::ServoGain::Estimate(_)))
        {
            bail!("{prefix}estimate_window: only with servo_gain = \"estimate\"");
        }
        if let Some(second) = self.second_order(prefix)? {
            m = m.with_second_order(second);
        }
        m = m.with_latency(self.latency.unwrap_or(0));
        m.check().map_err(|e| anyhow!("{prefix}{e}"))?;
        Ok(m)
    }

    /// The second-order servo the law is told of: its parameters
    /// (`servo_kp`, …) or `second_order = "identify"` with its settings.
    fn second_order(&self, prefix: &str) -> Result<Option<zd_core::SecondOrderModel>> {
        let servo_keys = [
            ("servo_kp", self.servo_kp),
            ("servo_kv", self.servo_kv),
            ("servo_inertia", self.servo_inertia),
            ("servo_load", self.servo_load),
        ];
        if let (Some(_), Some((key, _))) = (
            &self.second_order,
            servo_keys.iter().find(|(_, v)| v.is_some()),
        ) {
            bail!("{prefix}second_order and {key}: identify the servo or give its parameters, not both");
        }
        let known = pd_servo(
            self.servo_kp,
            self.servo_kv,
            self.servo_inertia,
            self.servo_load,
            prefix,
        )?;
        let settings = [
            self.identify_forgetting,
            self.identify_floor,
            self.identify_initial_gain,
            self.identify_time_constant,
        ];
        let tuned = self.identify_window.is_some() || settings.iter().any(Option::is_some);
        match (&self.second_order, known) {
            (Some(_), Some(_)) => {
                bail!(
                    "{prefix}second_order and servo_kp: identify the servo or give its parameters"
                )
            }
            (Some(w), None) if w.eq_ignore_ascii_case("identify") => {
                let d = zd_core::ArxEstimate::default();
                Ok(Some(zd_core::SecondOrderModel::Identified(
                    zd_core::ArxEstimate {
                        window: self.identify_window.unwrap_or(d.window),
                        forgetting: self.identify_forgetting.unwrap_or(d.forgetting),
                        floor: self.identify_floor.unwrap_or(d.floor),
                        initial_gain: self.identify_initial_gain.unwrap_or(d.initial_gain),
                        initial_time_constant: self
                            .identify_time_constant
                            .unwrap_or(d.initial_time_constant),
                        ..d
                    },
                )))
            }
            (Some(w), None) => bail!("{prefix}second_order: expected \"identify\", got {w:?}"),
            (None, _) if tuned => {
                bail!("{prefix}identify_*: only with second_order = \"identify\"")
            }
            (None, known) => Ok(known.map(|p| zd_core::SecondOrderModel::Known(vec![p]))),
        }
    }
}

/// The `[limits]` table (docs/real-plants.md, "Command limits"): per-input
/// `velocity` (a list, or `"urdf"` for the URDF's), `acceleration` and
/// `jerk` limits on the commands, the `policy` for a command beyond them,
/// and a `start_ramp` in seconds over which the path starts from rest.
#[derive(Deserialize, Debug, Clone, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Per input (rad/s or m/s), or `"urdf"`.
    pub velocity: Option<ListOrWord>,
    /// Per input (rad/s² or m/s²).
    pub acceleration: Option<Vec<f64>>,
    /// Per input (rad/s³ or m/s³).
    pub jerk: Option<Vec<f64>>,
    /// `scale` (default), `saturate`, `error`, or `qp` (bounds as
    /// constraints of each step's QP, joint positions included).
    pub policy: Option<String>,
    /// Under `qp`: how far inside its position limits each joint's target
    /// stays (rad or m, default 0).
    pub position_margin: Option<f64>,
    /// Seconds over which the path's speed rises from 0 (default 0: none).
    pub start_ramp: Option<f64>,
}

impl LimitsSpec {
    /// The motion limits of a serial chain's joints (`velocity = "urdf"`
    /// takes the chain's own).
    ///
    /// # Errors
    /// A limit that cannot be used, named by its field.
    pub fn for_chain(&self, chain: &zd_kinematics::SerialChain) -> Result<Option<MotionLimits>> {
        let velocity: Vec<Option<f64>> = chain.joint_limits().iter().map(|l| l.velocity).collect();
        let names = chain.joint_names();
        self.build(chain.dof(), Some((&velocity, &names)))
    }

    /// The motion limits for `n` inputs; `urdf` gives the URDF's velocity
    /// limits (`None` for a robot without a URDF), with joint names.
    ///
    /// # Errors
    /// A limit that cannot be used, named by its field.
    pub fn build(
        &self,
        n: usize,
        urdf: Option<(&[Option<f64>], &[&str])>,
    ) -> Result<Option<MotionLimits>> {
        let policy: MotionPolicy = self
            .policy
            .as_deref()
            .unwrap_or("scale")
            .parse()
            .map_err(|e| anyhow!("limits.policy: {e}"))?;
        if self.position_margin.is_some() && policy != MotionPolicy::Qp {
            bail!("limits.position_margin: only with policy = \"qp\"");
        }
        let motion = self.velocity.is_some() || self.acceleration.is_some() || self.jerk.is_some();
        if !motion && policy != MotionPolicy::Qp {
            if self.policy.is_some() {
                bail!("limits.policy: no velocity, acceleration or jerk limits to apply it to");
            }
            return Ok(None);
        }
        let mut m = MotionLimits::none(n, policy);
        m.position_margin = self.position_margin.unwrap_or(0.0);
        match &self.velocity {
            None => {}
            Some(ListOrWord::Word(s)) if s.eq_ignore_ascii_case("urdf") => {
                let (limits, names) = urdf.ok_or_else(|| {
                    anyhow!("limits.velocity = \"urdf\": only for a robot loaded from a URDF")
                })?;
                for (i, v) in limits.iter().enumerate() {
                    m.velocity[i] = v.ok_or_else(|| {
                        anyhow!(
                            "limits.velocity = \"urdf\": joint {:?} has no velocity limit in the URDF",
                            names[i]
                        )
                    })?;
                }
            }
            Some(ListOrWord::List(v)) => {
                m.velocity = per_input("limits.velocity", Some(v.clone()), n)?
            }
            Some(ListOrWord::Other(toml::Value::Array(_))) => {
                m.velocity = per_input("limits.velocity", None, n)?
            }
            Some(other) => {
                let got = match other {
                    ListOrWord::Word(w) => format!("{w:?}"),
                    ListOrWord::Other(v) => v.to_string(),
                    ListOrWord::List(_) => unreachable!("lists are taken above"),
                };
                bail!("limits.velocity: expected \"urdf\" or a list of {n} numbers, got {got}")
            }
        }
        if let Some(a) = &self.acceleration {
            m.acceleration = per_input("limits.acceleration", Some(a.clone()), n)?;
        }
        if let Some(j) = &self.jerk {
            m.jerk = per_input("limits.jerk", Some(j.clone()), n)?;
        }
        m.check(n).map_err(|e| anyhow!("limits: {e}"))?;
        Ok(Some(m))
    }
}

/// A list of `n` positive limits.
fn per_input(field: &str, v: Option<Vec<f64>>, n: usize) -> Result<Vec<f64>> {
    let v = v.ok_or_else(|| anyhow!("{field}: expected a list of numbers"))?;
    if v.len() != n {
        bail!("{field}: {} values for {n} inputs", v.len());
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| x.is_nan() || **x <= 0.0) {
        bail!("{field}[{i}] = {x}: a limit must be positive");
    }
    Ok(v)
}

/// Reads a geometry file (TOML with the keys of a scenario's `[geometry]`
/// table, [`GeometrySpec`]); errors name the file and the key.
///
/// # Errors
/// A file that cannot be read, is not TOML, or is not a geometry.
pub fn load_geometry(file: &Path) -> std::result::Result<StewartGeometry, super::ScenarioError> {
    let text = super::read_file(file, zd_core::FileCap::GEOMETRY, "geometry")?;
    let spec: GeometrySpec = toml::from_str(&text).map_err(|e| toml_error(file, &text, &e))?;
    Ok(spec.build().with_context(|| shown(file))?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_words_read_as_written() {
        let m: ModelSpec = toml::from_str("servo_gain = 1").unwrap();
        assert_eq!(m.servo_gain, Some(NumberOrWord::Number(1.0)));
        let m: ModelSpec = toml::from_str("servo_gain = \"estimate\"").unwrap();
        assert_eq!(m.servo_gain, Some(NumberOrWord::Word("estimate".into())));
        let m: ModelSpec = toml::from_str("servo_gain = true").unwrap();
        let e = m.build("model.").unwrap_err().to_string();
        assert!(e.ends_with("got true"), "{e}");
        let l: LimitsSpec = toml::from_str("velocity = [1, 2.5]").unwrap();
        assert_eq!(l.velocity, Some(ListOrWord::List(vec![1.0, 2.5])));
        let l: LimitsSpec = toml::from_str("velocity = [\"a\"]").unwrap();
        assert!(l.build(1, None).is_err());
        let l: LimitsSpec = toml::from_str("velocity = \"urdf\"").unwrap();
        assert_eq!(l.velocity, Some(ListOrWord::Word("urdf".into())));
    }

    /// /dev/zero has no end: a scenario or a geometry read from it stops
    /// at its cap of 16 MiB and is refused, naming the cap.
    #[cfg(target_os = "linux")]
    #[test]
    fn files_without_end_are_refused_at_their_cap() {
        let zero = Path::new("/dev/zero");
        let e = load_geometry(zero).unwrap_err().to_string();
        assert_eq!(
            e,
            "/dev/zero is larger than the 16 MiB a geometry file may be"
        );
        let e = super::super::Scenario::load(zero)
            .err()
            .unwrap()
            .to_string();
        assert_eq!(e, "/dev/zero is larger than the 16 MiB a scenario may be");
        let e = load_geometry(Path::new("/no/such/geometry.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("cannot read geometry /no/such/geometry.toml: "),
            "{e}"
        );
    }
}

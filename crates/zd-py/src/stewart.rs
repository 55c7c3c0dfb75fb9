//! `zd.StewartPlatform` (closed-form IK, Newton FK) and `zd.StewartTracker`.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use zd_control::{LimitPolicy, StewartConfig};
use zd_kinematics::stewart::{GeometrySpec, PlatformPose, StewartData, StewartGeometry};
use zd_kinematics::KinematicsError;
use zd_scenario::scenario::load_geometry;

use crate::convert::word;
use crate::convert::{array1, array33, matrix3, read_vector, value_error, vector3, PoseArrays};
use crate::tracker::{algorithm, given, parsed, with_limits, Common, Loop, Reduced, LIMIT_WORDS};
use crate::TrackingError;

/// A geometry: None (the paper's, docs/tracking.md), a TOML file with the
/// keys of a scenario's `[geometry]` table, or a dict with those keys:
/// `base_anchors` and `platform_anchors` (six `[x, y, z]` each; one left out
/// is the paper's) and `leg_limits` (`[min, max]`).
fn geometry(arg: Option<&Bound<'_, PyAny>>) -> PyResult<StewartGeometry> {
    let Some(arg) = arg else {
        return Ok(StewartGeometry::default());
    };
    if let Ok(d) = arg.cast::<PyDict>() {
        return geometry_spec(d)?
            .build()
            .map_err(|e| value_error(format!("geometry.{e}")));
    }
    let path: PathBuf = arg.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "geometry: expected None, a dict or a TOML file's path",
        )
    })?;
    load_geometry(&path).map_err(value_error)
}

/// A dict read as a `[geometry]` table ([`GeometrySpec`], the one written
/// form): the same keys, unknown ones refused; the values are checked by
/// [`GeometrySpec::build`].
fn geometry_spec(d: &Bound<'_, PyDict>) -> PyResult<GeometrySpec> {
    let mut spec = GeometrySpec::default();
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| value_error("geometry: keys must be strings"))?;
        let anchors = || {
            v.extract()
                .map_err(|_| value_error(format!("geometry.{key}: expected six [x, y, z]")))
        };
        match key.as_str() {
            "base_anchors" => spec.base_anchors = Some(anchors()?),
            "platform_anchors" => spec.platform_anchors = Some(anchors()?),
            "leg_limits" => {
                spec.leg_limits = Some(
                    v.extract()
                        .map_err(|_| value_error("geometry.leg_limits: expected [min, max]"))?,
                )
            }
            other => {
                return Err(value_error(format!(
                    "geometry: unknown key {other:?}, expected one of base_anchors, \
                     platform_anchors, leg_limits"
                )))
            }
        }
    }
    Ok(spec)
}

/// What `fk` returns: the position, the rotation and Newton's iterations.
type FkArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>, usize);

/// A pose from `position` (3,) and `rotation` (3, 3).
fn pose(position: &Bound<'_, PyAny>, rotation: &Bound<'_, PyAny>) -> PyResult<PlatformPose> {
    named_pose(position, rotation, ["position", "rotation"])
}

/// A pose from two arrays that errors name `names`; the rotation must be
/// one (orthonormal, `det = +1`, within `zd_control`'s tolerance).
fn named_pose(
    position: &Bound<'_, PyAny>,
    rotation: &Bound<'_, PyAny>,
    names: [&'static str; 2],
) -> PyResult<PlatformPose> {
    let rotation = matrix3(rotation, names[1])?;
    zd_control::tracker::check_rotation(names[1], &rotation).map_err(value_error)?;
    Ok(PlatformPose {
        position: vector3(position, names[0])?,
        rotation,
    })
}

/// A Stewart (6-UPS) platform: leg lengths from a pose in closed form, a
/// pose from leg lengths by Newton's method.
#[pyclass(name = "StewartPlatform", module = "zd")]
pub struct StewartPlatform {
    pub(crate) geometry: StewartGeometry,
    data: StewartData,
    legs: [f64; 6],
    /// The `geometry` argument as given (what a pickle keeps).
    given: Option<Py<PyAny>>,
}

#[pymethods]
impl StewartPlatform {
    /// The platform of `geometry`: None (the paper's), a dict with the keys
    /// of a scenario's `[geometry]` table (`base_anchors`,
    /// `platform_anchors`, `leg_limits`; each optional, an anchor set left
    /// out is the paper's), or a geometry TOML file.
    #[new]
    #[pyo3(signature = (geometry = None))]
    fn new(geometry: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Ok(Self {
            geometry: self::geometry(geometry)?,
            data: StewartData::default(),
            legs: [0.0; 6],
            given: geometry.map(|g| g.clone().unbind()),
        })
    }

    /// A pickle: the platform of the same `geometry` argument.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (Py<PyAny>,))> {
        let py = slf.py();
        let given = slf
            .borrow()
            .given
            .as_ref()
            .map_or_else(|| py.None(), |g| g.clone_ref(py));
        Ok((slf.get_type().into_any(), (given,)))
    }

    /// The six leg lengths (6,) of the pose `position` (3,), `rotation` (3, 3).
    fn ik<'py>(
        &mut self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        rotation: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let pose = pose(position, rotation)?;
        self.geometry
            .inverse_kinematics(&pose, &mut self.data)
            .map_err(value_error)?;
        Ok(array1(py, self.data.legs()))
    }

    /// `(p, R, iterations)`: the pose whose legs are `legs` (6,), by Newton's
    /// method from `guess` (a `(p, R)` pair; default the home pose).
    /// `zd.TrackingError` when it does not converge (legs no pose has).
    #[pyo3(signature = (legs, guess = None))]
    fn fk<'py>(
        &mut self,
        py: Python<'py>,
        legs: &Bound<'py, PyAny>,
        guess: Option<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
    ) -> PyResult<FkArrays<'py>> {
        read_vector(legs, "legs", &mut self.legs)?;
        let guess = match guess {
            Some((p, r)) => named_pose(&p, &r, ["guess[0]", "guess[1]"])?,
            None => PlatformPose::home(),
        };
        let (pose, report) = self
            .geometry
            .forward_kinematics(&self.legs, &guess, &mut self.data)
            .map_err(|e| match e {
                KinematicsError::Input(_) => value_error(e),
                _ => TrackingError::new_err(e.to_string()),
            })?;
        Ok((
            array1(py, pose.position.as_slice()),
            array33(py, &pose.rotation),
            report.iterations,
        ))
    }

    /// `(min, max)` leg length, or None without limits.
    #[getter]
    fn leg_limits(&self) -> Option<(f64, f64)> {
        self.geometry.leg_limits().map(|l| (l.min, l.max))
    }

    fn __repr__(&self) -> String {
        match self.leg_limits() {
            Some((lo, hi)) => format!("zd.StewartPlatform(leg_limits=({lo}, {hi}))"),
            None => "zd.StewartPlatform(leg_limits=None)".to_string(),
        }
    }
}

/// A look-ahead tracker of a Stewart platform's pose: each `step` takes
/// the measured legs `l_k` and the desired sample at `t_k` and returns
/// `l_{k+1}`; the pose is measured by forward kinematics warm-started at
/// the last one.
#[pyclass(name = "StewartTracker", module = "zd")]
pub struct StewartTracker(Loop<zd_control::StewartPlatform>);

#[pymethods]
impl StewartTracker {
    /// Builds the tracker; the settings are the serial tracker's, with
    /// `leg_limits` for `joint_limits` and the platform (or a geometry as
    /// `StewartPlatform` takes it) first. The first forward kinematics
    /// starts from `initial_pose` (a `(p, R)` pair; default home).
    #[new]
    #[pyo3(signature = (platform = None, algorithm = None, tau = None, h = None,
        derivative = None, leg_limits = None, history = None,
        servo_gain = None, latency = None, estimate_window = None, initial_pose = None,
        limits = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        platform: Option<&Bound<'_, PyAny>>,
        algorithm: Option<&Bound<'_, PyAny>>,
        tau: Option<&Bound<'_, PyAny>>,
        h: Option<&Bound<'_, PyAny>>,
        derivative: Option<&Bound<'_, PyAny>>,
        leg_limits: Option<&Bound<'_, PyAny>>,
        history: Option<&Bound<'_, PyAny>>,
        servo_gain: Option<&Bound<'_, PyAny>>,
        latency: Option<&Bound<'_, PyAny>>,
        estimate_window: Option<&Bound<'_, PyAny>>,
        initial_pose: Option<(Bound<'_, PyAny>, Bound<'_, PyAny>)>,
        limits: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let limits = crate::convert::dict(limits, "limits", crate::tracker::LIMIT_KEYS)?;
        let pose = initial_pose
            .as_ref()
            .map(|(p, r)| pyo3::types::PyTuple::new(py, [p, r]).map(|t| t.into_any()))
            .transpose()?;
        let settings = given(
            py,
            &[
                ("algorithm", algorithm),
                ("tau", tau),
                ("h", h),
                ("derivative", derivative),
                ("leg_limits", leg_limits),
                ("history", history),
                ("servo_gain", servo_gain),
                ("latency", latency),
                ("estimate_window", estimate_window),
                ("initial_pose", pose.as_ref()),
                ("limits", limits.map(|d| d.as_any())),
            ],
        )?;
        let robot = platform.map(|p| p.clone().unbind());
        let geometry = match platform {
            Some(p) if p.is_instance_of::<StewartPlatform>() => {
                p.cast::<StewartPlatform>()?.borrow().geometry
            }
            other => self::geometry(other)?,
        };
        let mut config = StewartConfig::default();
        if let Some(a) = algorithm {
            config.law.algorithm = self::algorithm(a)?;
        }
        let common = Common::read(
            tau,
            h,
            derivative,
            history,
            servo_gain,
            latency,
            estimate_window,
            None,
        )?;
        let leg_limits = word(leg_limits, "leg_limits", "clamp", LIMIT_WORDS)?;
        let derivative = common.derivative;
        let config = config
            .with_tau(common.tau)
            .with_h(common.h)
            .with_derivative(derivative)
            .with_leg_limits(parsed::<LimitPolicy>("leg_limits", &leg_limits)?)
            .with_model(common.model);
        let initial = match initial_pose {
            Some((p, r)) => named_pose(&p, &r, ["initial_pose[0]", "initial_pose[1]"])?,
            None => PlatformPose::home(),
        };
        let inner =
            zd_control::StewartTracker::new(geometry, config, initial).map_err(value_error)?;
        let inner = with_limits(inner, limits, |s| s.build(6, None))?;
        let mut l = Loop::new(inner, derivative);
        l.made_from = Some((robot.unwrap_or_else(|| py.None()), settings));
        Ok(Self(l))
    }

    /// One update: from the measured legs (6,) and the desired sample, the
    /// legs to command for the next instant, shape (6,).
    #[pyo3(signature = (legs, position, velocity = None, rotation = None, angular_velocity = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        legs: &Bound<'py, PyAny>,
        position: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
        rotation: Option<&Bound<'py, PyAny>>,
        angular_velocity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.0.step(
            py,
            "legs",
            legs,
            position,
            velocity,
            rotation,
            angular_velocity,
        )
    }

    /// The six leg lengths of a pose (closed-form IK).
    fn legs_at<'py>(
        &mut self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        rotation: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let legs = self
            .0
            .tracker_mut()
            .legs_at(&pose(position, rotation)?)
            .map_err(value_error)?;
        Ok(array1(py, &legs))
    }

    /// Steps ahead the desired sample must be (the model's latency).
    #[getter]
    fn lead_steps(&self) -> usize {
        zd_control::Tracker::lead_steps(self.0.tracker())
    }

    /// The algorithm's name.
    #[getter]
    fn algorithm(&self) -> String {
        zd_control::Tracker::algorithm(self.0.tracker())
            .name()
            .to_string()
    }

    /// Sampling gap τ (s).
    #[getter]
    fn tau(&self) -> f64 {
        zd_control::Tracker::tau(self.0.tracker())
    }

    /// The keyword arguments it was built with (the platform aside).
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.0.settings(py)
    }

    /// A pickle: a fresh tracker of the same platform and settings.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py>> {
        slf.borrow().0.reduce(slf.as_any())
    }

    /// A copy that continues as this tracker would: its whole state (the
    /// history, estimates, health watch, counters) copied.
    fn __copy__(&self, py: Python<'_>) -> Self {
        Self(self.0.duplicate(py))
    }

    /// As `__copy__` (the platform is shared: it does not change).
    fn __deepcopy__(&self, py: Python<'_>, _memo: &Bound<'_, PyAny>) -> Self {
        Self(self.0.duplicate(py))
    }

    /// The tracker of `platform` with `settings` (what a pickle calls).
    #[staticmethod]
    fn _from_settings<'py>(
        platform: &Bound<'py, PyAny>,
        settings: &Bound<'py, PyDict>,
    ) -> PyResult<Bound<'py, PyAny>> {
        platform
            .py()
            .get_type::<StewartTracker>()
            .call((platform,), Some(settings))
    }

    fn __repr__(&self) -> String {
        let t = self.0.tracker();
        format!(
            "zd.StewartTracker(algorithm={:?}, tau={})",
            zd_control::Tracker::algorithm(t).name(),
            zd_core::ShortNumber(zd_control::Tracker::tau(t))
        )
    }

    /// `(p, R)`: the last measured pose.
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> PoseArrays<'py> {
        let p = self.0.tracker().pose();
        (array1(py, p.position.as_slice()), array33(py, &p.rotation))
    }

    /// What the last step did (None before the first), as for `SerialTracker`.
    #[getter]
    fn last_step<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.0.last_step(py)
    }

    /// Counters over the tracker's life.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.0.stats(py)
    }

    /// The servo gain the law makes up for now (None without a servo).
    #[getter]
    fn servo_gain(&self) -> Option<f64> {
        self.0.servo_gain()
    }

    /// Forgets the history and the counters.
    fn reset(&mut self) {
        self.0.reset();
    }
}

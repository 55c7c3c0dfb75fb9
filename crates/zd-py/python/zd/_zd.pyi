"""Type stubs of the native module zd._zd (re-exported by zd)."""

from os import PathLike
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Vec = Union[npt.NDArray[np.float64], Sequence[float]]
_Mat = Union[npt.NDArray[np.float64], Sequence[Sequence[float]]]
_Path = Union[str, "PathLike[str]"]
_F64 = npt.NDArray[np.float64]

__version__: str
"""The version of the zd crates this module was built from."""

class TrackingError(RuntimeError):
    """A step or a run that did not track. From zd.track, ``report`` holds the run's dict."""

    report: dict[str, Any]

class Formula:
    """A one-step-ahead discretization formula with exact rational coefficients."""

    @staticmethod
    def named(name: str) -> Formula:
        """A catalogue formula by its name ('lzlm-2018') or its tracker's ('ZD-III')."""
    @staticmethod
    def parse(coefficients: str) -> Formula:
        """A formula from its coefficients, '8/18, 1/18, -6/18, -5/18, 2/18'."""
    def analyze(self, h: Optional[float] = None) -> dict[str, Any]:
        """The dict of `zd formula analyze --json` (with h: spectral radius, noise gains)."""
    @property
    def name(self) -> str: ...
    @property
    def coefficients(self) -> list[str]: ...
    @property
    def order(self) -> int: ...
    @property
    def instants(self) -> int: ...

def formulas() -> list[dict[str, Any]]:
    """The catalogue, as `zd formula list --json` prints it."""

class SerialChain:
    """A serial chain from base to tip, loaded from URDF."""

    @staticmethod
    def from_urdf(path: _Path, base: Optional[str] = None, tip: Optional[str] = None) -> SerialChain:
        """Loads the chain; ValueError names what is wrong and where."""
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def dof(self) -> int: ...
    @property
    def limits(self) -> Tuple[_F64, _F64]:
        """(lower, upper), each of shape (n,)."""
    @property
    def base_link(self) -> str: ...
    @property
    def tip_link(self) -> str: ...
    def forward_kinematics(self, q: _Vec) -> Tuple[_F64, _F64]:
        """(p, R): tip position (3,) and rotation (3, 3) in the base frame."""
    def jacobian(self, q: _Vec) -> _F64:
        """The (6, n) geometric Jacobian, linear rows first."""
    def mass_matrix(self, q: _Vec) -> _F64:
        """The (n, n) joint-space mass matrix from the URDF's inertials."""
    def bias_forces(self, q: _Vec, v: _Vec, gravity: _Vec | None = None) -> _F64:
        """The (n,) bias forces C(q, v) v + g(q) (default gravity [0, 0, -9.80665])."""

class SerialTracker:
    """A look-ahead tracker of a serial chain: step(theta_k, desired at t_k) -> theta_{k+1}.

    A setting given as None takes its default. derivative defaults to
    "unknown" (the law estimates the path's velocity), where a scenario
    file defaults to "known" for its analytic paths."""

    def __init__(
        self,
        chain: SerialChain,
        algorithm: Union[str, Formula, None] = None,
        task: str = "pose",
        tau: float = 1e-3,
        h: float = 0.1,
        derivative: str = "unknown",
        joint_limits: str = "clamp",
        history: str = "measured",
        servo_gain: Union[None, float, str] = None,
        latency: int = 0,
        estimate_window: Optional[int] = None,
        underactuated: bool = False,
        limits: Optional[dict[str, Any]] = None,
        *,
        posture: Union[None, str, _Vec] = None,
        posture_gain: Optional[float] = None,
        limit_avoidance: bool = False,
        limit_margin: Optional[float] = None,
        limit_gain: Optional[float] = None,
        manipulability: bool = False,
        manipulability_gain: Optional[float] = None,
        servo: Union[None, str, dict[str, Any]] = None,
        watch: Optional[dict[str, float]] = None,
        collision: Optional[dict[str, Any]] = None,
        obstacles: Optional[list[dict[str, Any]]] = None,
    ) -> None: ...
    def step(
        self,
        theta: _Vec,
        position: _Vec,
        velocity: Optional[_Vec] = None,
        rotation: Optional[_Mat] = None,
        angular_velocity: Optional[_Vec] = None,
        *,
        joint_velocity: Optional[_Vec] = None,
    ) -> _F64:
        """The joints to command for the next instant, shape (n,)."""
    @property
    def last_step(self) -> Optional[dict[str, Any]]:
        """status (tracking, damped, bounded, avoiding, limited, clamped, held, collision or unhealthy: the most severe of what the step did), then its details: position_error, orientation_error, damped, clamped, limited, bounded, broken, position, healthy, warnings, model_miss (docs/reliability.md, "The health watch"), min_distance, collision, avoiding (docs/collision.md)."""
    @property
    def stats(self) -> dict[str, Any]: ...
    @property
    def settings(self) -> dict[str, Any]:
        """The keyword arguments it was built with: SerialTracker(chain, **t.settings) builds it afresh."""
    @property
    def lead_steps(self) -> int: ...
    @property
    def servo_gain(self) -> Optional[float]: ...
    @property
    def identified_servo(self) -> Optional[list[Optional[dict[str, float]]]]:
        """Per joint, the second-order servo identified online (servo="identify"): a1, a2, b0, b1, e, steady_gain, command_pole, trust (a rigid-body servo: kp, kv, trust, unexplained); None where not identified."""
    @property
    def not_identified(self) -> Optional[str]:
        """Why a rigid-body servo's gains identified online are not accepted yet; None once they are."""
    @property
    def algorithm(self) -> str: ...
    @property
    def tau(self) -> float: ...
    def set_obstacle(
        self,
        index: int,
        xyz: _Vec,
        rpy: Optional[_Vec] = None,
        velocity: Optional[_Vec] = None,
        angular_velocity: Optional[_Vec] = None,
    ) -> None:
        """Moves obstacle index (base frame) for the next step, with its velocity."""
    def near_pairs(self) -> list[dict[str, Any]]:
        """The collision pairs within their influence distance at the last step."""
    def reset(self) -> None: ...
    def __copy__(self) -> "SerialTracker": ...
    def __deepcopy__(self, memo: Any) -> "SerialTracker": ...

_Geometry = Union[None, dict[str, Any], _Path]

class StewartPlatform:
    """A Stewart (6-UPS) platform: closed-form IK, Newton FK."""

    def __init__(self, geometry: _Geometry = None) -> None: ...
    def ik(self, position: _Vec, rotation: _Mat) -> _F64:
        """The six leg lengths (6,)."""
    def fk(self, legs: _Vec, guess: Optional[Tuple[_Vec, _Mat]] = None) -> Tuple[_F64, _F64, int]:
        """(p, R, iterations); TrackingError when Newton does not converge."""
    @property
    def leg_limits(self) -> Optional[Tuple[float, float]]: ...

class StewartTracker:
    """A look-ahead tracker of a Stewart platform's pose."""

    def __init__(
        self,
        platform: Union[StewartPlatform, _Geometry] = None,
        algorithm: Union[str, Formula, None] = None,
        tau: float = 1e-3,
        h: float = 0.1,
        derivative: str = "unknown",
        leg_limits: str = "clamp",
        history: str = "measured",
        servo_gain: Union[None, float, str] = None,
        latency: int = 0,
        estimate_window: Optional[int] = None,
        initial_pose: Optional[Tuple[_Vec, _Mat]] = None,
        limits: Optional[dict[str, Any]] = None,
    ) -> None: ...
    def step(
        self,
        legs: _Vec,
        position: _Vec,
        velocity: Optional[_Vec] = None,
        rotation: Optional[_Mat] = None,
        angular_velocity: Optional[_Vec] = None,
    ) -> _F64: ...
    def legs_at(self, position: _Vec, rotation: _Mat) -> _F64: ...
    @property
    def settings(self) -> dict[str, Any]:
        """The keyword arguments it was built with (the platform aside)."""
    @property
    def lead_steps(self) -> int: ...
    @property
    def algorithm(self) -> str: ...
    @property
    def tau(self) -> float: ...
    @property
    def pose(self) -> Tuple[_F64, _F64]: ...
    @property
    def last_step(self) -> Optional[dict[str, Any]]: ...
    @property
    def stats(self) -> dict[str, Any]: ...
    @property
    def servo_gain(self) -> Optional[float]: ...
    def reset(self) -> None: ...
    def __copy__(self) -> "StewartTracker": ...
    def __deepcopy__(self, memo: Any) -> "StewartTracker": ...

def start_ramp(t: float, ramp: float) -> tuple[float, float]:
    """(sigma, rate): the path's own time at t under a start from rest over ramp s, and its rate."""

def track(
    scenario: _Path,
    check: bool = True,
    overrides: dict[str, Any] | None = None,
    html: _Path | None = None,
) -> dict[str, Any]:
    """The dict of `zd track --json`, with `overrides` (dotted keys) set in the file first;
    `html` writes the replay page; TrackingError (with .report) when a run failed and check."""

def verify_order(quick: bool = False) -> dict[str, Any]:
    """The dict of `cargo xtask verify-order --json`."""

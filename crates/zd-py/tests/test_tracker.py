"""zd.SerialTracker: a Python step loop gives zd.track's numbers; every error case."""

import math

import numpy as np
import pytest

import zd
from conftest import PANDA

THETA0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
RADIUS, PERIOD, TAU, DURATION = 0.05, 4.0, 1e-3, 1.0


def scenario(tmp_path, algorithms, extra=""):
    """The Panda pose circle (scenarios/panda-pose-circle.toml), one second long."""
    file = tmp_path / "circle.toml"
    file.write_text(
        f"""urdf = "{PANDA}"
base = "panda_link0"
tip = "panda_hand_tcp"
task = "pose"
theta0 = {THETA0}
tau = {TAU}
duration = {DURATION}
h = 0.1
algorithms = {algorithms!r}
derivative = "unknown"
joint_limits = "clamp"
{extra}
[path]
kind = "circle"
radius = {RADIUS}
period = {PERIOD}
""".replace("'", '"')
    )
    return file


def circle(center, t):
    w = 2.0 * math.pi / PERIOD
    return center + RADIUS * np.array([math.cos(w * t), math.sin(w * t), 0.0])


def python_loop(chain, algorithm, ramp=0.0, **model):
    """The run `zd track` makes, written in Python: its MSSTE and largest error.
    `ramp` (s) starts the circle from rest, as a scenario's `start_ramp`."""
    tracker = zd.SerialTracker(chain, algorithm=algorithm, task="pose", tau=TAU, h=0.1, **model)
    theta = np.array(THETA0)
    start, rotation = chain.forward_kinematics(theta)
    center = start - np.array([RADIUS, 0.0, 0.0])
    steps = round(DURATION / TAU)
    errors = []
    for k in range(steps + 1):
        desired = circle(center, zd.start_ramp(k * TAU, ramp)[0])
        errors.append(np.linalg.norm(chain.forward_kinematics(theta)[0] - desired))
        if k < steps:
            theta = tracker.step(theta, desired, rotation=rotation)
            assert tracker.last_step["position_error"] == pytest.approx(errors[-1], rel=1e-12, abs=1e-18)
    return max(errors[steps // 2 + 1 :]), max(errors), tracker


@pytest.mark.parametrize("algorithm", ["NI", "ZD-I", "ZD-III"])
def test_a_python_step_loop_gives_zd_tracks_numbers(tmp_path, panda, algorithm):
    report = zd.track(scenario(tmp_path, [algorithm]))
    (run,) = report["runs"]
    assert run["verdict"] == "tracked"
    msste, max_error, tracker = python_loop(panda, algorithm)
    assert msste == pytest.approx(run["msste"], rel=1e-9)
    assert max_error == pytest.approx(run["max_error"], rel=1e-9)
    assert tracker.stats["steps"] == run["steps"]
    assert tracker.stats["clamps"] == run["clamps"]


def test_a_start_ramp_is_the_scenarios(tmp_path, panda):
    # zd.start_ramp warps the times Python samples its path at as a
    # scenario's [limits] start_ramp warps the path zd track samples.
    extra = '[limits]\nvelocity = "urdf"\nstart_ramp = 0.5\n'
    (run,) = zd.track(scenario(tmp_path, ["ZD-III"], extra))["runs"]
    assert run["verdict"] == "tracked"
    msste, max_error, tracker = python_loop(panda, "ZD-III", ramp=0.5, limits={"velocity": "urdf"})
    assert msste == pytest.approx(run["msste"], rel=1e-9)
    assert max_error == pytest.approx(run["max_error"], rel=1e-9)
    # Started from rest, the largest error is far below the unramped run's.
    assert max_error < 0.1 * python_loop(panda, "ZD-III")[1]


def test_the_start_ramps_time_warp():
    assert zd.start_ramp(0.0, 0.5) == (0.0, 0.0)
    assert zd.start_ramp(0.5, 0.5) == pytest.approx((0.25, 1.0), rel=1e-15)
    assert zd.start_ramp(2.0, 0.5) == (1.75, 1.0)
    assert zd.start_ramp(1.0, 0.0) == (1.0, 1.0)
    # The rate is the warped time's derivative, rising from 0 to 1.
    dt = 1e-6
    for t in [0.05, 0.2, 0.31, 0.49]:
        rate = (zd.start_ramp(t + dt, 0.5)[0] - zd.start_ramp(t - dt, 0.5)[0]) / (2 * dt)
        assert rate == pytest.approx(zd.start_ramp(t, 0.5)[1], abs=1e-8)
    rates = [zd.start_ramp(t, 0.5)[1] for t in np.linspace(0.0, 0.5, 51)]
    assert rates[0] == 0.0 and rates[-1] == 1.0 and np.all(np.diff(rates) > 0)
    for ramp, message in [(-1.0, "^start_ramp = -1 s: expected"), (math.nan, "^start_ramp = NaN s")]:
        with pytest.raises(ValueError, match=message):
            zd.start_ramp(0.0, ramp)
    with pytest.raises(TypeError):
        zd.start_ramp(0.0, "long")


def test_the_order_shows_from_python(panda):
    # ZD-III's error is far below NI's O(tau) lag on the same circle.
    ni, _, _ = python_loop(panda, "NI")
    zd3, _, _ = python_loop(panda, "ZD-III")
    assert zd3 < 1e-3 * ni


def test_the_model_keywords_are_the_scenarios(tmp_path, panda):
    model = "[plant]\nservo_gain = 0.2\n[model]\nhistory = \"commanded\"\nservo_gain = 0.2\n"
    report = zd.track(scenario(tmp_path, ["ZD-III"], model))
    # Python has no servo to simulate here; the settings must be accepted
    # and reported as the scenario's are.
    assert report["model"]["history"] == "commanded"
    assert report["model"]["description"].startswith("commanded history")
    t = zd.SerialTracker(panda, history="commanded", servo_gain=0.2)
    assert t.servo_gain == 0.2
    t = zd.SerialTracker(panda, servo_gain="estimate", estimate_window=20)
    assert t.servo_gain is None  # not identified before any step
    assert zd.SerialTracker(panda, latency=2).lead_steps == 2


def test_a_formula_object_and_coefficients_are_algorithms(panda):
    f = zd.Formula.named("ZD-III")
    a = zd.SerialTracker(panda, algorithm=f)
    b = zd.SerialTracker(panda, algorithm=",".join(f.coefficients))
    theta = np.array(THETA0)
    p, r = panda.forward_kinematics(theta)
    target = p + [0.001, 0.0, 0.0]
    np.testing.assert_array_equal(a.step(theta, target, rotation=r), b.step(theta, target, rotation=r))
    assert a.algorithm == "ZD-III"


def test_reset_starts_afresh(panda):
    t = zd.SerialTracker(panda, task="position")
    theta = np.array(THETA0)
    p, _ = panda.forward_kinematics(theta)
    first = t.step(theta, p + [0.001, 0, 0])
    t.step(first, p + [0.002, 0, 0])
    assert t.stats["steps"] == 2
    t.reset()
    assert t.last_step is None and t.stats["steps"] == 0
    np.testing.assert_array_equal(t.step(theta, p + [0.001, 0, 0]), first)


def test_known_derivative_needs_the_velocity(panda):
    t = zd.SerialTracker(panda, derivative="known", task="position")
    theta = np.array(THETA0)
    p, r = panda.forward_kinematics(theta)
    with pytest.raises(ValueError, match="velocity: needed"):
        t.step(theta, p)
    out = t.step(theta, p, velocity=np.zeros(3))
    assert out.shape == (7,)
    t = zd.SerialTracker(panda, derivative="known")
    with pytest.raises(ValueError, match="angular_velocity: needed"):
        t.step(theta, p, velocity=np.zeros(3), rotation=r)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"algorithm": "ZD-IX"}, "algorithm: unknown algorithm"),
        ({"algorithm": "1/2, x"}, "algorithm: \"1/2, x\""),
        ({"task": "twist"}, "task"),
        ({"derivative": "maybe"}, "derivative"),
        ({"joint_limits": "bounce"}, "joint_limits"),
        ({"history": "guessed"}, "history"),
        ({"servo_gain": 2.0}, "servo_gain"),
        ({"servo_gain": "learn"}, "servo_gain"),
        ({"estimate_window": 10}, "estimate_window: only with servo_gain"),
        ({"latency": 100000}, "latency"),
        ({"tau": 0.0}, "tau"),
        ({"tau": math.nan}, "tau"),
        ({"h": 5.0}, "h"),
    ],
)
def test_bad_settings_are_value_errors(panda, kwargs, message):
    with pytest.raises(ValueError, match=message):
        zd.SerialTracker(panda, **kwargs)


def test_settings_of_the_wrong_type_are_type_errors(panda):
    with pytest.raises(TypeError):
        zd.SerialTracker(panda, algorithm=3)
    with pytest.raises(TypeError):
        zd.SerialTracker(panda, servo_gain=[0.1])
    with pytest.raises(TypeError):
        zd.SerialTracker("panda.urdf")


def test_bad_step_inputs_name_the_argument(panda):
    t = zd.SerialTracker(panda)
    theta = np.array(THETA0)
    p, r = panda.forward_kinematics(theta)
    with pytest.raises(ValueError, match=r"theta: expected shape \(7,\), got \(6,\)"):
        t.step(theta[:6], p)
    with pytest.raises(TypeError, match="theta: .*got dtype float32"):
        t.step(theta.astype(np.float32), p)
    with pytest.raises(ValueError, match=r"position: expected shape \(3,\)"):
        t.step(theta, np.zeros(4))
    with pytest.raises(ValueError, match=r"rotation: expected shape \(3, 3\)"):
        t.step(theta, p, rotation=np.eye(4))
    with pytest.raises(ValueError, match="not a rotation"):
        t.step(theta, p, rotation=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="angular_velocity: given without a rotation"):
        t.step(theta, p, angular_velocity=np.zeros(3))
    with pytest.raises(ValueError, match="theta"):
        t.step(np.full(7, math.nan), p)
    # Nothing above changed the tracker.
    assert t.stats["steps"] == 0 and t.last_step is None


def test_a_limit_under_the_error_policy_is_a_tracking_error(panda):
    t = zd.SerialTracker(panda, task="position", joint_limits="error")
    theta = np.array(THETA0)
    p, _ = panda.forward_kinematics(theta)
    with pytest.raises(zd.TrackingError, match="panda_joint"):
        for _ in range(50):
            # A target 2 m away: the arm is driven into a joint limit.
            theta = t.step(theta, p + [2.0, 0.0, 0.0])
    assert issubclass(zd.TrackingError, RuntimeError)


#: Franka's published acceleration limits (rad/s^2), as scenarios/panda-limits.toml.
FRANKA_ACCELERATION = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]


def test_motion_limits_are_the_scenarios(panda):
    theta = np.array(THETA0)
    p, r = panda.forward_kinematics(theta)
    far = p + [0.05, 0.0, 0.0]
    # Under "error" a step 5 cm away asks for more than the joint may do.
    t = zd.SerialTracker(panda, limits={"velocity": "urdf", "acceleration": FRANKA_ACCELERATION, "policy": "error"})
    with pytest.raises(zd.TrackingError, match='joint "panda_joint.*beyond its limit'):
        t.step(theta, far, rotation=r)
    # Under "scale" the command is held back, and the step says so.
    t = zd.SerialTracker(panda, limits={"acceleration": FRANKA_ACCELERATION})
    free = zd.SerialTracker(panda)
    held = t.step(theta, far, rotation=r)
    assert t.last_step["limited"] and t.stats["limit_events"] == 1
    step = np.abs(held - theta).max()
    assert 0 < step < np.abs(free.step(theta, far, rotation=r) - theta).max()
    # From rest, an acceleration limit a bounds the first move by a * tau^2.
    assert step <= max(FRANKA_ACCELERATION) * TAU**2 * (1 + 1e-9)


@pytest.mark.parametrize(
    "limits, error, message",
    [
        ({"acceleration": [1.0] * 3}, ValueError, "limits.acceleration: 3 values for 7 inputs"),
        ({"jerk": [-1.0] * 7}, ValueError, r"limits.jerk\[0\] = -1: a limit must be positive"),
        ({"velocity": "fast"}, ValueError, "limits.velocity"),
        ({"acceleration": [1.0] * 7, "policy": "clip"}, ValueError, "limits.policy"),
        ({"policy": "scale"}, ValueError, "no velocity, acceleration or jerk limits"),
        ({"start_ramp": 0.5}, ValueError, "unknown key \"start_ramp\""),
        ({"acceleration": "high"}, TypeError, "limits\\[\"acceleration\"\\]"),
    ],
)
def test_bad_motion_limits_name_the_field(panda, limits, error, message):
    with pytest.raises(error, match=message):
        zd.SerialTracker(panda, limits=limits)


def servo_loop(chain, told, steps=400, latency=0):
    """A Python loop through a first-order servo closing 0.1 of the gap per
    step (with `latency` steps of delay), its law told `told` of it; the
    healthy flags seen and the step at which it raised, if it did."""
    t = zd.SerialTracker(chain, task="position", **told)
    theta = np.array(THETA0)
    start, _ = chain.forward_kinematics(theta)
    center = start - np.array([RADIUS, 0.0, 0.0])
    queue = [theta.copy()] * latency
    flags = []
    for k in range(steps):
        try:
            command = t.step(theta, circle(center, k * TAU))
        except zd.TrackingError as e:
            return flags, k, str(e)
        flags.append(t.last_step["healthy"])
        queue.append(command)
        theta = theta + 0.1 * (queue.pop(0) - theta)
    return flags, None, None


def test_a_loop_that_runs_away_raises_and_one_that_tracks_stays_healthy(panda):
    flags, raised, _ = servo_loop(panda, {"servo_gain": 0.1, "history": "commanded"})
    assert raised is None and all(flags), "the model matches: healthy throughout"
    # Told a servo twice as slow as it is, the inverted commands overshoot
    # and run away; the step loop gets a TrackingError within 0.1 s.
    flags, raised, message = servo_loop(panda, {"servo_gain": 0.05, "history": "commanded"})
    assert raised is not None and raised * TAU < 0.1, raised
    assert "the loop diverges" in message and "gap bound" in message
    assert not all(flags), "the steps before it said it was not healthy"
    t = zd.SerialTracker(panda, task="position")
    t.step(np.array(THETA0), panda.forward_kinematics(np.array(THETA0))[0])
    assert t.last_step["healthy"] is True and t.last_step["warnings"] == []

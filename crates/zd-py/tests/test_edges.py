"""Inputs that must never give a silently wrong answer: a matrix that is not
a rotation at every Stewart entry point, a velocity that the tracker would
ignore, a non-finite velocity."""

import math

import numpy as np
import pytest

import zd
from conftest import PANDA
from test_tracker import THETA0

NOT_A_ROTATION = 2.0 * np.eye(3)
HOME = np.array([0.0, 0.0, 1.0])


def test_stewart_refuses_a_matrix_that_is_not_a_rotation_everywhere():
    platform = zd.StewartPlatform()
    legs = platform.ik(HOME, np.eye(3))
    with pytest.raises(ValueError, match="rotation.*not a rotation"):
        platform.ik(HOME, NOT_A_ROTATION)
    with pytest.raises(ValueError, match=r"guess\[1\].*not a rotation"):
        platform.fk(legs, guess=(HOME, NOT_A_ROTATION))
    with pytest.raises(ValueError, match=r"initial_pose\[1\].*not a rotation"):
        zd.StewartTracker(platform, initial_pose=(HOME, NOT_A_ROTATION))
    tracker = zd.StewartTracker(platform)
    with pytest.raises(ValueError, match="rotation.*not a rotation"):
        tracker.legs_at(HOME, NOT_A_ROTATION)
    # A rotation a hair off orthonormal, as a float computation leaves it, is one.
    r = zd.StewartTracker(platform).pose[1] @ (np.eye(3) + 1e-9 * np.ones((3, 3)))
    assert platform.ik(HOME, r).shape == (6,)


def test_a_velocity_the_tracker_would_ignore_is_refused():
    chain = zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")
    theta = np.array(THETA0)
    p, r = chain.forward_kinematics(theta)
    unknown = zd.SerialTracker(chain, task="position")
    with pytest.raises(ValueError, match="velocity: given, but the tracker estimates"):
        unknown.step(theta, p, velocity=np.zeros(3))
    with pytest.raises(ValueError, match="velocity: given, but"):
        unknown.step(theta, p, velocity=[math.inf, 0.0, 0.0])
    pose = zd.SerialTracker(chain)
    with pytest.raises(ValueError, match="angular_velocity: given, but"):
        pose.step(theta, p, rotation=r, angular_velocity=np.zeros(3))
    known = zd.SerialTracker(chain, task="position", derivative="known")
    with pytest.raises(ValueError, match="velocity"):
        known.step(theta, p, velocity=[math.inf, 0.0, 0.0])
    assert known.step(theta, p, velocity=np.zeros(3)).shape == (7,)
    assert unknown.stats["steps"] == 0


@pytest.mark.parametrize(
    "kwargs, error, words",
    [
        ({"latency": -1}, ValueError, "latency: expected a whole number of at least 0, got -1"),
        ({"latency": 1.5}, TypeError, "latency: expected a whole number"),
        ({"tau": "0.001"}, TypeError, "tau: expected a number, got str"),
        ({"h": [0.1]}, TypeError, "h: expected a number, got list"),
        ({"task": 3}, TypeError, "task: expected one of planar, position, pose, got int"),
        ({"derivative": 3}, TypeError, "derivative: expected one of known, unknown"),
        ({"joint_limits": 1}, TypeError, "joint_limits: expected one of ignore, clamp, error"),
        ({"estimate_window": -5}, ValueError, "estimate_window: expected a whole number of at least 0"),
    ],
)
def test_arguments_of_the_wrong_kind_are_named(kwargs, error, words):
    chain = zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")
    with pytest.raises(error, match=words.replace("(", r"\(").replace(")", r"\)")):
        zd.SerialTracker(chain, **kwargs)
    stewart = {k: v for k, v in kwargs.items() if k not in ("task", "joint_limits")}
    if stewart:
        with pytest.raises(error, match=list(stewart)[0]):
            zd.StewartTracker(**stewart)


def test_none_is_the_default():
    chain = zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")
    t = zd.SerialTracker(chain, task=None, tau=None, latency=None)
    assert (t.tau, t.lead_steps) == (1e-3, 0)
    assert t.step(np.array(THETA0), chain.forward_kinematics(np.array(THETA0))[0]).shape == (7,)


def test_words_are_read_without_regard_to_case():
    chain = zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")
    t = zd.SerialTracker(chain, task="Position", history="COMMANDED", servo_gain="Estimate",
                         derivative="Unknown", limits={"velocity": "URDF"})
    assert t.servo_gain is None  # not identified before a step
    with pytest.raises(ValueError, match='limits.velocity: expected "urdf" or a list of 7 numbers'):
        zd.SerialTracker(chain, limits={"velocity": "fast"})


def test_a_start_ramp_at_a_time_that_is_not_one_is_refused():
    with pytest.raises(ValueError, match="t: expected a finite time, got NaN"):
        zd.start_ramp(math.nan, 0.5)
    assert zd.start_ramp(0.25, 0.5)[0] > 0.0


def test_ctrl_c_stops_a_long_run_promptly(tmp_path):
    # 10^7 steps of the planar arm: a Ctrl-C after a second ends it with
    # KeyboardInterrupt within a second, not at the end of the run.
    import signal
    import subprocess
    import sys
    import time

    from conftest import ROBOTS

    scenario = tmp_path / "long.toml"
    scenario.write_text(
        f"""urdf = "{ROBOTS}/planar5.urdf"
task = "planar"
theta0 = [0.5, 0.5, 0.5, 0.5, 0.5]
tau = 0.001
duration = 10000.0
algorithms = ["NI"]
[path]
kind = "circle"
radius = 0.1
period = 10.0
"""
    )
    child = subprocess.Popen(
        [sys.executable, "-c", f"import zd; zd.track({str(scenario)!r})"],
        stderr=subprocess.PIPE,
    )
    time.sleep(1.5)
    if child.poll() is not None:
        pytest.fail("the run ended before it could be interrupted")
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=60)
    took = time.monotonic() - sent
    assert child.returncode != 0
    assert b"KeyboardInterrupt" in err, err
    assert took < 2.0, f"stopped {took:.2f} s after the interrupt"


def test_objects_say_what_they_are_and_formulas_compare():
    chain = zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")
    assert repr(zd.SerialTracker(chain, algorithm="ZD-I", task="position")) == (
        'zd.SerialTracker(algorithm="ZD-I", task="position", tau=0.001, dof=7)'
    )
    assert repr(zd.StewartTracker(tau=0.002)).startswith('zd.StewartTracker(algorithm="ZD-III", tau=0.002')
    assert repr(zd.StewartPlatform()).startswith("zd.StewartPlatform(leg_limits=")
    assert zd.Formula.named("ZD-III") == zd.Formula.parse("8/18,1/18,-6/18,-5/18,2/18")
    assert zd.Formula.named("ZD-III") != zd.Formula.named("ZD-II")
    assert isinstance(zd.__version__, str) and zd.__version__.count(".") == 2
    t = zd.StewartTracker(latency=2, history="commanded", servo_gain=0.5)
    assert (t.lead_steps, t.algorithm, t.tau) == (2, "ZD-III", 1e-3)


def test_chains_and_formulas_copy_and_pickle():
    import copy
    import pickle

    chain = zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")
    q = np.array(THETA0)
    for other in (copy.copy(chain), copy.deepcopy(chain), pickle.loads(pickle.dumps(chain))):
        np.testing.assert_array_equal(other.forward_kinematics(q)[0], chain.forward_kinematics(q)[0])
        assert other.joint_names == chain.joint_names
    for f in (zd.Formula.named("ZD-III"), zd.Formula.parse("26/51, -5/34, -3/17, -19/102, -1/17, 1/17")):
        for g in (copy.copy(f), copy.deepcopy(f), pickle.loads(pickle.dumps(f))):
            assert g == f and g.name == f.name


def test_trackers_pickle_as_fresh_trackers_of_the_same_settings():
    import pickle

    chain = zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")
    t = zd.SerialTracker(chain, algorithm="ZD-I", task="position", tau=2e-3, posture="theta0",
                         limits={"velocity": "urdf", "policy": "qp"})
    assert t.settings["algorithm"] == "ZD-I" and t.settings["posture"] == "theta0"
    again = pickle.loads(pickle.dumps(t))
    assert repr(again) == repr(t) and again.settings == t.settings
    theta = np.array(THETA0)
    p, _ = chain.forward_kinematics(theta)
    np.testing.assert_array_equal(again.step(theta, p), t.step(theta, p))
    s = zd.StewartTracker(zd.StewartPlatform(), tau=2e-3, latency=1, history="commanded", servo_gain=0.5)
    back = pickle.loads(pickle.dumps(s))
    assert (back.tau, back.lead_steps, back.settings) == (2e-3, 1, s.settings)
    assert pickle.loads(pickle.dumps(zd.StewartTracker())).tau == 1e-3

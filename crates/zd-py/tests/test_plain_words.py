"""What a bad or idle setting gets from Python: a typed error naming the
argument, its value and what is allowed; a copied tracker that continues
as the original would (docs/python.md, docs/reliability.md)."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import zd
from conftest import PANDA, PLANAR

THETA0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]


@pytest.fixture
def chain():
    return zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")


def circle(chain, t):
    """A 1 cm circle through the tip's start, with its velocity."""
    p0, _ = chain.forward_kinematics(np.array(THETA0))
    w = 2 * np.pi / 4.0
    c = p0 - np.array([0.01, 0.0, 0.0])
    p = c + 0.01 * np.array([np.cos(w * t), np.sin(w * t), 0.0])
    v = 0.01 * w * np.array([-np.sin(w * t), np.cos(w * t), 0.0])
    return p, v


def run(t, chain, steps, start=0, theta=None):
    theta = np.array(THETA0) if theta is None else theta
    for k in range(start, start + steps):
        theta = t.step(theta, circle(chain, k * t.tau)[0])
    return theta


def test_a_copied_tracker_continues_as_the_original(chain):
    t = zd.SerialTracker(chain, algorithm="ZD-III", task="position", servo_gain="estimate")
    theta = run(t, chain, 30)
    for other in (copy.copy(t), copy.deepcopy(t)):
        a = run(t if other is None else other, chain, 50, 30, theta.copy())
        b = run(copy.deepcopy(t), chain, 50, 30, theta.copy())
        np.testing.assert_array_equal(a, b)
    # Against the original itself, stepped the same 50 more times.
    twin = copy.deepcopy(t)
    mine, theirs = theta.copy(), theta.copy()
    for k in range(30, 80):
        p = circle(chain, k * t.tau)[0]
        mine, theirs = t.step(mine, p), twin.step(theirs, p)
        assert np.array_equal(mine, theirs), k
    assert twin.stats == t.stats and twin.servo_gain == t.servo_gain
    # A fresh tracker would have stepped elsewhere: the copy is not one.
    fresh = zd.SerialTracker(chain, **t.settings)
    assert not np.array_equal(fresh.step(mine, circle(chain, 80 * t.tau)[0]),
                              copy.deepcopy(t).step(mine, circle(chain, 80 * t.tau)[0]))
    s = zd.StewartTracker(tau=1e-3)
    legs = s.legs_at(np.array([0.0, 0.0, 1.0]), np.eye(3))
    for k in range(5):
        legs = s.step(legs, np.array([0.0, 0.0, 1.0 + 1e-4 * k]), rotation=np.eye(3))
    c = copy.deepcopy(s)
    p = np.array([0.0, 0.0, 1.001])
    np.testing.assert_array_equal(c.step(legs, p, rotation=np.eye(3)), s.step(legs, p, rotation=np.eye(3)))


def test_a_stepped_tracker_refuses_to_pickle(chain):
    t = zd.SerialTracker(chain, task="position")
    pickle.loads(pickle.dumps(t))  # fresh: as before
    run(t, chain, 3)
    with pytest.raises(TypeError, match=r"has stepped \(3 steps\) and carries state .* that pickle cannot rebuild"):
        pickle.dumps(t)
    t.reset()
    assert repr(pickle.loads(pickle.dumps(t))) == repr(t)
    s = zd.StewartTracker()
    legs = s.legs_at(np.array([0.0, 0.0, 1.0]), np.eye(3))
    s.step(legs, np.array([0.0, 0.0, 1.0]), rotation=np.eye(3))
    with pytest.raises(TypeError, match="cannot pickle this zd.StewartTracker"):
        pickle.dumps(s)


def test_a_servo_dict_that_gives_no_servo_is_refused(chain):
    for servo in ({}, {"identify": False}):
        with pytest.raises(ValueError, match="gives no servo model"):
            zd.SerialTracker(chain, task="position", servo=servo)
    zd.SerialTracker(chain, task="position", servo=None)


def test_bools_are_not_numbers(chain):
    with pytest.raises(TypeError, match=r'servo\["kp"\]: expected a number, got a bool \(True\)'):
        zd.SerialTracker(chain, task="position", servo={"kp": True, "inertia": 1.0})
    with pytest.raises(TypeError, match=r'servo\["kp"\]: expected numbers, got a bool'):
        zd.SerialTracker(chain, task="position", servo={"kp": [True] * 7, "inertia": 1.0})
    with pytest.raises(TypeError, match=r"tau: expected a number, got a bool \(True\)"):
        zd.SerialTracker(chain, tau=True)
    with pytest.raises(TypeError, match=r"latency: expected a whole number, got a bool"):
        zd.SerialTracker(chain, latency=True)
    with pytest.raises(TypeError, match=r"posture_gain: expected a number, got a bool"):
        zd.SerialTracker(chain, posture="theta0", posture_gain=True)
    with pytest.raises(TypeError, match=r"servo_gain: expected .*, got a bool"):
        zd.SerialTracker(chain, servo_gain=True)
    with pytest.raises(TypeError, match=r'limits\["acceleration"\]: expected numbers, got a bool'):
        zd.SerialTracker(chain, limits={"acceleration": [True] * 7})


def test_type_errors_name_the_argument(chain, tmp_path):
    with pytest.raises(TypeError, match=r"limit_avoidance: expected True or False, got str \('yes'\)"):
        zd.SerialTracker(chain, limit_avoidance="yes")
    with pytest.raises(TypeError, match=r"limits: expected None or a dict of velocity, .*, got list"):
        zd.SerialTracker(chain, limits=[1.0, 2.0])
    with pytest.raises(TypeError, match=r"watch: expected None or a dict"):
        zd.SerialTracker(chain, watch=[0.1])
    with pytest.raises(TypeError, match=r"limits: expected None or a dict"):
        zd.StewartTracker(limits=[1.0])
    with pytest.raises(TypeError, match=r"check: expected True or False, got str \('no'\)"):
        zd.track(tmp_path / "none.toml", check="no")


def test_words_read_in_any_case(chain):
    # The shipped Panda has no inertials: the word is read (in any case)
    # and the tracker is then refused for the URDF, not for the word.
    servo = {"rigid": True, "kp": 4500.0, "kv": 450.0}
    for g in ("compensated", "Compensated", "COMPENSATED"):
        with pytest.raises(ValueError, match="needs the URDF's <inertial> elements"):
            zd.SerialTracker(chain, task="Position", derivative="Known", servo={**servo, "gravity": g})
    with pytest.raises(ValueError, match='"none" is neither "compensated"'):
        zd.SerialTracker(chain, task="position", servo={**servo, "gravity": "none"})
    zd.SerialTracker(chain, task="POSITION", derivative="Known", joint_limits="Clamp", history="Measured")


def test_a_position_task_refuses_an_orientation(chain):
    t = zd.SerialTracker(chain, task="position")
    p, r = chain.forward_kinematics(np.array(THETA0))
    with pytest.raises(ValueError, match=r'rotation: given, but the position task has no orientation \(build the tracker with task="pose"'):
        t.step(np.array(THETA0), p, rotation=r)
    t.step(np.array(THETA0), p)
    with pytest.raises(ValueError, match="joint_velocity: given, but only a rigid-body servo model"):
        t.step(np.array(THETA0), p, joint_velocity=np.full(7, np.nan))


def test_rigid_servo_messages_say_what_is_wrong(chain):
    base = {"rigid": True, "kp": 4500.0, "kv": 450.0}
    with pytest.raises(ValueError, match=r'servo\["inertia"\]: a rigid-body servo .* takes no inertia: its inertia is the URDF\'s <inertial> elements'):
        zd.SerialTracker(chain, task="position", servo={**base, "inertia": 1.0})
    with pytest.raises(ValueError, match=r"servo kp = 0 is invalid: a position gain of 1e-3 to 1e9"):
        zd.SerialTracker(chain, task="position", servo={**base, "kp": 0.0, "kv": [450.0] * 7})
    with pytest.raises(ValueError, match=r"servo kv = -1 is invalid"):
        zd.SerialTracker(chain, task="position", servo={**base, "kv": -1.0, "kp": [4500.0] * 7})
    with pytest.raises(ValueError, match=r"servo: kp has 1 value, kv has 7 values; give one value for all joints or one per joint"):
        zd.SerialTracker(chain, task="position", servo={**base, "kv": [450.0] * 7})
    bare = zd.SerialChain.from_urdf(PLANAR)
    with pytest.raises(ValueError, match=r"the rigid-body model needs the URDF's <inertial> elements: no link moved .* \(links .*link1.*\)") as e:
        zd.SerialTracker(bare, task="planar", servo={**base, "kp": 10.0})
    assert "invalid URDF" not in str(e.value)


def test_numbers_are_echoed_short(chain):
    t = zd.SerialTracker(chain, task="position", tau=1e-300)
    assert repr(t) == 'zd.SerialTracker(algorithm="ZD-III", task="position", tau=1e-300, dof=7)'
    assert "tau=1e-4)" in repr(zd.StewartTracker(tau=1e-7 * 1e3))

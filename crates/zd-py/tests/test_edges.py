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

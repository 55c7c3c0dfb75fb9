"""The health watch from Python (docs/reliability.md, "The health watch"):
a loop whose plant acts on each command two steps late, under the paper's
law told nothing of it, is flagged within 0.1 s and raises TrackingError
within the watch's time; the time is the user's; a bad setting is named."""

import math
from pathlib import Path

import numpy as np
import pytest

import zd

PANDA = Path(__file__).resolve().parents[2] / "zd-kinematics" / "robots" / "panda.urdf"
THETA0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
TAU = 1e-3


def late_loop(late, steps=2000, statuses=None, **kwargs):
    """The step at which the loop raised (None), the first unhealthy step,
    and the message; each step's status appended to `statuses`."""
    chain = zd.SerialChain.from_urdf(str(PANDA), tip="panda_hand_tcp")
    t = zd.SerialTracker(chain, task="position", tau=TAU, **kwargs)
    theta = np.array(THETA0)
    start, _ = chain.forward_kinematics(theta)
    center = start - np.array([0.05, 0.0, 0.0])
    queue = [theta.copy()] * late
    flagged = None
    for k in range(steps):
        w = 2.0 * math.pi / 4.0
        p = center + 0.05 * np.array([math.cos(w * k * TAU), math.sin(w * k * TAU), 0.0])
        try:
            command = t.step(theta, p)
        except zd.TrackingError as e:
            return k, flagged, str(e)
        if flagged is None and not t.last_step["healthy"]:
            flagged = k
        if statuses is not None:
            statuses.append(t.last_step["status"])
        queue.append(command)
        theta = queue.pop(0)
    return None, flagged, None


def test_a_loop_two_steps_late_is_flagged_and_raises():
    raised, flagged, message = late_loop(2)
    assert flagged is not None and flagged * TAU < 0.1, flagged
    assert raised is not None and raised * TAU < 0.35, raised
    assert "the loop diverges" in message and "stayed there" in message, message


def test_the_time_an_excess_may_last_is_the_user_s_and_a_bad_one_is_named():
    quick, _, _ = late_loop(2)
    slow, _, _ = late_loop(2, watch={"diverge_after": 1.0})
    assert slow is not None and slow >= quick + 700, (quick, slow)
    raised, flagged, _ = late_loop(0, steps=500)
    assert raised is None and flagged is None
    with pytest.raises(ValueError, match="diverge_after"):
        zd.SerialTracker(zd.SerialChain.from_urdf(str(PANDA)), watch={"diverge_after": -1.0})
    with pytest.raises(ValueError, match="unknown key"):
        zd.SerialTracker(zd.SerialChain.from_urdf(str(PANDA)), watch={"tolerence": 1.0})
    with pytest.raises(TypeError, match="watch"):
        zd.SerialTracker(zd.SerialChain.from_urdf(str(PANDA)), watch={"tolerance": True})


def test_each_step_reports_one_status():
    # A loop that tracks: every step "tracking"; one two steps late: it
    # turns "unhealthy" where the watch flags it, as last_step["healthy"].
    fine, late = [], []
    assert late_loop(0, steps=300, statuses=fine)[0] is None
    assert set(fine) == {"tracking"}, set(fine)
    raised, flagged, _ = late_loop(2, statuses=late)
    assert late[flagged] == "unhealthy" and set(late[:flagged]) <= {"tracking", "clamped"}, late[: flagged + 1]
    # A command the velocity limits change: "limited".
    chain = zd.SerialChain.from_urdf(str(PANDA), tip="panda_hand_tcp")
    t = zd.SerialTracker(chain, task="position", tau=TAU, limits={"velocity": [1e-3] * 7})
    theta = np.array(THETA0)
    p, _ = chain.forward_kinematics(theta)
    t.step(theta, p + np.array([0.0, 0.0, 0.02]))
    assert t.last_step["status"] == "limited" and t.last_step["limited"], t.last_step

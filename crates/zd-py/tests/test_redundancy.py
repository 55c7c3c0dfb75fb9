"""Secondary objectives in the task's null space, and DIK, from Python: a
Python step loop gives zd.track's numbers; the keyword arguments' errors."""

import numpy as np
import pytest

import zd
from conftest import PANDA
from test_tracker import THETA0, TAU, DURATION, circle, scenario


def loop(chain, algorithm, task="pose", **kwargs):
    """A step loop on the Panda circle (pose or position task); the sample
    handed to `step` is `lead_steps` ahead. Its MSSTE, the tracker and the
    last joints."""
    tracker = zd.SerialTracker(chain, algorithm=algorithm, task=task, tau=TAU, **kwargs)
    theta = np.array(THETA0)
    start, rotation = chain.forward_kinematics(theta)
    center = start - np.array([0.05, 0.0, 0.0])
    steps = round(DURATION / TAU)
    errors = []
    for k in range(steps + 1):
        errors.append(np.linalg.norm(chain.forward_kinematics(theta)[0] - circle(center, k * TAU)))
        if k < steps:
            ahead = circle(center, (k + tracker.lead_steps) * TAU)
            held = {"rotation": rotation} if task == "pose" else {}
            theta = tracker.step(theta, ahead, **held)
    return max(errors[steps // 2 + 1 :]), tracker, theta


def test_a_posture_loop_gives_zd_tracks_numbers(tmp_path):
    chain = zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")
    extra = '[redundancy]\nposture = "theta0"\nposture_gain = 2.0\nlimit_avoidance = true\n'
    report = zd.track(scenario(tmp_path, ["ZD-III", "DIK"], extra))
    by_name = {r["algorithm"]: r for r in report["runs"]}
    for name in ["ZD-III", "DIK"]:
        msste, tracker, theta = loop(
            chain, name, posture="theta0", posture_gain=2.0, limit_avoidance=True
        )
        run = by_name[name]
        assert msste == pytest.approx(run["msste"], rel=1e-9)
        assert run["clamps"] == 0 and run["verdict"] == "tracked"
        assert len(run["min_limit_distance"]) == 7
        assert tracker.lead_steps == (1 if name == "DIK" else 0)
    assert by_name["ZD-III"]["msste"] < by_name["DIK"]["msste"] / 100


def test_a_given_posture_is_approached():
    chain = zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")
    reference = np.array(THETA0) + [0.2, 0, -0.2, 0, 0, 0, 0]
    # The position task leaves four joints' worth of null space to move in.
    msste, _, theta = loop(chain, "ZD-III", task="position", posture=reference, posture_gain=5.0)
    far = lambda q: np.linalg.norm(q - reference)
    assert far(theta) < 0.9 * far(np.array(THETA0))
    assert msste < 1e-10


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"posture": "home"}, "posture"),
        ({"posture": [0.0] * 6}, "posture"),
        ({"posture": "theta0", "posture_gain": -1.0}, "posture_gain"),
        ({"posture_gain": 1.0}, "posture_gain: needs posture"),
        ({"limit_margin": 0.2}, "limit_margin: needs limit_avoidance"),
        ({"limit_avoidance": True, "limit_margin": 0.9}, "limit_margin"),
        ({"manipulability_gain": 1.0}, "manipulability_gain: needs manipulability"),
    ],
)
def test_bad_objectives_are_named(kwargs, words):
    chain = zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")
    with pytest.raises(ValueError, match=words):
        zd.SerialTracker(chain, **kwargs)
    with pytest.raises(TypeError, match="posture"):
        zd.SerialTracker(chain, posture=3.0)

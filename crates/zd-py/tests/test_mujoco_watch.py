"""The health watch in MuJoCo with the Panda's torque limits (87/12 N m,
examples/mujoco_panda.py; docs/reliability.md, "The health watch"): a model
told wrong gains, a latency not told, a path too fast for the actuators, an
identification from a guess three times off. Each run ends raised or
flagged, never healthy throughout, and no command is further from the arm
than the watch's bound (the joint's range at most)."""

import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
sys.path.insert(0, str(EXAMPLES))
mujoco_panda = pytest.importorskip("mujoco_panda", reason="mujoco or pybullet is not installed")

SECONDS = 2.0
#: The widest range of the Panda's joints (rad): no command may stand further
#: from the measurement.
WIDEST_RANGE = 2 * 2.9671


@pytest.mark.parametrize(
    "plant,law,tau,wrong",
    [
        ("stiff", "ZD-III+model", 1e-3, {"told": 0.5}),
        ("stiff", "ZD-III+model", 2e-3, {"told": 0.5}),
        ("soft", "ZD-III+model", 1e-3, {"told": 0.5}),
        ("stiff", "ZD-III+model", 5e-3, {"untold_latency": 1}),
        ("stiff", "ZD-III+model", 1e-3, {"untold_latency": 1}),
        ("stiff", "ZD-III+model", 5e-3, {"period": 0.25}),
    ],
)
def test_a_wrong_model_under_torque_limits_is_never_healthy(plant, law, tau, wrong):
    row = mujoco_panda.run(plant, law, tau, SECONDS, wrong=wrong)
    print(row)
    assert row["widest"] <= WIDEST_RANGE, row
    if not row["diverged"]:
        assert row["unhealthy"] > 0.5, row
    else:
        assert "the loop diverges" in row["error"], row


def test_the_right_model_stays_healthy():
    row = mujoco_panda.run("stiff", "ZD-III+model", 1e-3, SECONDS, wrong={"told": 1.0})
    assert not row["diverged"] and row["unhealthy"] < 0.01, row
    assert row["msste"] < 1e-9, row


def test_a_guess_three_times_off_is_not_reported_as_identified():
    row = mujoco_panda.run("stiff-sag", "ZD-III+identified", 2e-3, SECONDS, wrong={"guess": 3.0})
    print(row)
    identified = row.get("identified") or []
    for joint, fit in enumerate(identified):
        if fit is None:
            continue
        kp, _, _ = mujoco_panda.STIFF[joint]
        # Never the guess itself with full trust: near the truth, or none.
        assert abs(fit["kp"] / kp - 1.0) < 0.1, (joint, fit)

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


def test_effort_limits_given_are_the_model_s_own():
    # The URDF's limits given by hand: the same flags; limits given ten
    # times higher than the actuators': the saturation goes unseen, which
    # is what the watch was told.
    urdf = {"told": 0.5}
    given = {"told": 0.5, "effort": [87.0] * 4 + [12.0] * 3}
    high = {"told": 0.5, "effort": [870.0] * 4 + [120.0] * 3}
    rows = [mujoco_panda.run("stiff", "ZD-III+model", 1e-3, 1.0, wrong=w) for w in (urdf, given, high)]
    print(rows)
    assert rows[0]["unhealthy"] == rows[1]["unhealthy"] > 0.5, rows
    assert rows[2]["unhealthy"] < rows[0]["unhealthy"], rows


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


@pytest.mark.parametrize(
    "plant,wrong",
    [
        ("stiff", {"armature": 0.1}),  # M off by 0.1 on its diagonal
        ("stiff-sag", {"gravity": 9.80665}),  # MuJoCo's gravity is 9.81
        ("stiff", {"damping": 0.5}),  # joint damping the model does not know
        ("stiff", {"told": 1.02}),  # gains 2 % off
    ],
)
def test_a_model_slightly_off_is_noted_inexact_and_stays_healthy(plant, wrong):
    # Each tracks to 1e-8..1e-7 m (the right model: 1.1e-12): no fault, but
    # the watch says the model does not match the plant exactly.
    row = mujoco_panda.run(plant, "ZD-III+model", 1e-3, SECONDS, wrong=wrong)
    print(row)
    assert not row["diverged"] and row["unhealthy"] < 0.01, row
    assert 1e-9 < row["msste"] < 1e-6, row
    assert row["inexact"] > 0.8 and row["model_miss"] > 1e-5, row


def test_the_right_model_is_graded_exact():
    row = mujoco_panda.run("stiff-sag", "ZD-III+model", 1e-3, SECONDS, wrong={"told": 1.0})
    assert row["inexact"] == 0 and row["model_miss"] < 1e-9, row


def test_another_arm_the_kuka_iiwa():
    # Gains told x0.5 under its 300 N m limits: flagged or raised, with no
    # command beyond the joints' range.
    row = mujoco_panda.run("stiff", "ZD-III+model", 1e-3, SECONDS, wrong={"told": 0.5}, robot="iiwa")
    print(row)
    assert row["widest"] <= 2 * 3.0543, row
    assert row["diverged"] or row["unhealthy"] > 0.5, row
    # Told right but for the joint damping of its URDF (0.5 N m s/rad, which
    # MuJoCo applies and zd's model does not read): healthy, noted inexact.
    row = mujoco_panda.run("stiff", "ZD-III+model", 1e-3, SECONDS, wrong={"told": 1.0}, robot="iiwa")
    print(row)
    assert not row["diverged"] and row["unhealthy"] < 0.01, row
    assert row["inexact"] > 0.8 and row["msste"] < 1e-5, row

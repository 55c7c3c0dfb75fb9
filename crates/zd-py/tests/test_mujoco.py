"""Second-order actuators in a second physics engine (examples/mujoco_panda.py):
MuJoCo's position actuators are PD loops on the Panda's rigid bodies. The
paper's law lags there by the servo's time; identified online, the servo is
made up for; a loop that runs away raises instead of going on silently."""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
sys.path.insert(0, str(EXAMPLES))
mujoco_panda = pytest.importorskip("mujoco_panda", reason="mujoco or pybullet is not installed")
zd = mujoco_panda.zd

SECONDS = 4.0


@pytest.fixture(scope="module")
def stiff():
    return {
        (law, tau): mujoco_panda.run("stiff", law, tau, SECONDS)
        for law in mujoco_panda.LAWS
        for tau in mujoco_panda.TAUS
    }


def test_the_paper_law_lags_by_the_servos_time_whatever_tau(stiff):
    # kv/kp = 0.1 s of lag: NI 7.8e-3 m and ZD-III 2.8e-2 m at every tau.
    for law, expected in [("NI", 7.8e-3), ("ZD-III", 2.8e-2)]:
        errors = [stiff[law, tau]["msste"] for tau in mujoco_panda.TAUS]
        assert all(abs(e / expected - 1) < 0.05 for e in errors), (law, errors)
        assert abs(mujoco_panda.slope(mujoco_panda.TAUS, errors)) < 0.1


def test_identified_online_the_servo_is_made_up_for(stiff):
    ni = stiff["NI", 1e-3]["msste"]
    errors = [stiff["ZD-III+per-joint-identified", tau]["msste"] for tau in mujoco_panda.TAUS]
    assert all(e is not None for e in errors), errors
    # 5 ms 7.6e-7, 2 ms 4.2e-8, 1 ms 8.4e-9 m (8 s): about 900x below NI,
    # slope 2.8 (docs/real-plants.md: the coupling of the joints, which a
    # per-joint model does not see, takes the rest).
    assert errors[2] * 500 < ni, (errors, ni)
    assert mujoco_panda.slope(mujoco_panda.TAUS, errors) > 2.0, errors


@pytest.mark.parametrize("plant", ["stiff", "soft"])
def test_with_the_engines_coupled_inverse_zd3_keeps_its_order(plant):
    # zd's target, turned into the command with MuJoCo's own mass matrix and
    # bias forces (the coupled inverse zd's per-joint models lack): 5.7e-9,
    # 2.2e-10, 1.1e-12 m on the stiff plant, the soft one alike.
    rows = [mujoco_panda.run(plant, "ZD-III+engine", tau, SECONDS) for tau in mujoco_panda.TAUS]
    errors = [r["msste"] for r in rows]
    ni = mujoco_panda.run(plant, "NI", 1e-3, SECONDS)["msste"]
    assert all(e is not None for e in errors), rows
    assert mujoco_panda.slope(mujoco_panda.TAUS, errors) >= 3.5, errors
    assert errors[2] * 1e6 < ni, (errors, ni)


@pytest.mark.parametrize("law", ["ZD-III+model", "ZD-III+identified"])
@pytest.mark.parametrize("plant", ["stiff", "stiff-sag", "soft"])
def test_zds_own_rigid_body_model_keeps_the_order(plant, law):
    # zd's model: the actuators' kp and kv (given, or identified online from
    # a guess 30 % off), the arm's M(q) and bias forces from the URDF's
    # inertials (8 s, stiff: 6.5e-9, 3.3e-10, 1.1e-12 m given; 2.5e-8,
    # 4.8e-11, 1.1e-12 identified).
    rows = [mujoco_panda.run(plant, law, tau, SECONDS) for tau in mujoco_panda.TAUS]
    errors = [r["msste"] for r in rows]
    ni = mujoco_panda.run(plant, "NI", 1e-3, SECONDS)["msste"]
    assert all(e is not None for e in errors), rows
    assert mujoco_panda.slope(mujoco_panda.TAUS, errors) >= 3.5, errors
    assert errors[2] * 1e6 < ni, (errors, ni)


def test_physics_substeps_finer_than_the_step_cost_the_order_unless_followed():
    # docs/real-plants.md, "Physics substeps finer than the control step":
    # MuJoCo in 0.1 ms substeps, the model told them. Holding M and b over
    # the step: 7.7e-11 m at 1 ms (1.1e-12 with 1 ms substeps), graded
    # 1.7e-7, not noted; 5.4e-10 at 2 ms. Following them
    # (follow_substeps): 1.8e-11 and 1.1e-12, the order kept.
    def rows(follow):
        wrong = {"told": 1.0, "follow": follow}
        return [
            mujoco_panda.run("stiff-sag", "ZD-III+model", tau, SECONDS, substep=1e-4, wrong=wrong)
            for tau in mujoco_panda.TAUS
        ]

    held, followed = rows(False), rows(True)
    errors = [r["msste"] for r in held]
    assert 1e-11 < errors[2] < 3e-9 and errors[2] < errors[1] < errors[0], held
    assert 2.0 < mujoco_panda.slope(mujoco_panda.TAUS, errors) < 3.5, errors
    assert 1e-8 < held[2]["model_miss"] < 1e-5 and held[2]["inexact"] == 0, held[2]
    errors = [r["msste"] for r in followed]
    assert errors[2] < 2e-12 and mujoco_panda.slope(mujoco_panda.TAUS, errors) >= 3.8, errors
    assert followed[2]["model_miss"] < 1e-9, followed[2]


def test_the_rigid_body_model_told_a_step_of_latency():
    # 8 s, 1 ms: 1.1e-12 m on every plant, against NI's 7.9e-3.
    for plant in ["stiff", "stiff-sag", "soft"]:
        zd3 = mujoco_panda.run(plant, "ZD-III+model", 1e-3, SECONDS, latency=1)
        ni = mujoco_panda.run(plant, "NI", 1e-3, SECONDS, latency=1)
        assert not zd3["diverged"] and zd3["msste"] * 1e6 < ni["msste"], (plant, zd3, ni)


def test_a_rigid_body_model_that_runs_away_raises_with_its_commands_held():
    # Identifying from a guess 30 % off across a step of latency: the loop
    # runs away, and the watch holds each command within its gap bound
    # until it raises (no command sent metres away).
    row = mujoco_panda.run("stiff", "ZD-III+identified", 1e-3, 1.0, latency=1)
    assert row["diverged"] and "the loop diverges" in row["error"], row


def test_zds_mass_matrix_and_bias_forces_are_mujocos():
    np = mujoco_panda.np
    mujoco = mujoco_panda.mujoco
    model = mujoco_panda.panda_spec("stiff-sag", 1e-3).compile()
    data = mujoco.MjData(model)
    chain = zd.SerialChain.from_urdf(mujoco_panda.URDF, base="panda_link0", tip=mujoco_panda.TIP)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = mujoco_panda.THETA0 + 0.4 * rng.standard_normal(7)
        v = rng.standard_normal(7)
        data.qpos[:7], data.qvel[:7] = q, v
        mujoco.mj_forward(model, data)
        mass = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, mass)
        assert np.abs(chain.mass_matrix(q) - mass).max() < 1e-9
        bias = chain.bias_forces(q, v, gravity=[0.0, 0.0, -9.81])
        assert np.abs(bias - data.qfrc_bias[:7]).max() < 1e-9


def test_a_rigid_body_servo_needs_inertials_and_says_what_is_wrong():
    chain = zd.SerialChain.from_urdf(mujoco_panda.URDF, base="panda_link0", tip=mujoco_panda.TIP)
    servo = {"rigid": True, "kp": 4500.0, "kv": 450.0, "gravity": "compensated"}
    zd.SerialTracker(chain, task="position", servo=servo)
    with pytest.raises(ValueError, match="neither \"compensated\""):
        zd.SerialTracker(chain, task="position", servo={**servo, "gravity": "none"})
    with pytest.raises(ValueError, match="servo kp"):
        zd.SerialTracker(chain, task="position", servo={**servo, "kp": -1.0})
    zd.SerialTracker(chain, task="position", servo={**servo, "follow_substeps": True, "euler_substeps": 4})
    with pytest.raises(ValueError, match="only a rigid-body servo .* takes follow_substeps"):
        zd.SerialTracker(chain, task="position", servo={"kp": 100.0, "inertia": 1.0, "follow_substeps": True})
    with pytest.raises(TypeError, match="follow_substeps"):
        zd.SerialTracker(chain, task="position", servo={**servo, "follow_substeps": "yes"})
    zd.SerialTracker(chain, task="position", servo={**servo, "effort": 50.0})
    zd.SerialTracker(chain, task="position", servo={**servo, "effort": [87.0] * 4 + [12.0] * 3})
    for bad, error in [(0.0, ValueError), ([1.0, 2.0], ValueError), (True, TypeError), ("87", TypeError)]:
        with pytest.raises(error, match="effort"):
            zd.SerialTracker(chain, task="position", servo={**servo, "effort": bad})
    for key, value in [("effort", 87.0), ("gravity", "compensated")]:
        with pytest.raises(ValueError, match=f"only a rigid-body servo .* takes {key}"):
            zd.SerialTracker(chain, task="position", servo={"kp": 100.0, "inertia": 1.0, key: value})
    planar = Path(__file__).resolve().parents[2] / "zd-kinematics" / "robots" / "planar5.urdf"
    bare = zd.SerialChain.from_urdf(str(planar))
    with pytest.raises(ValueError, match="inertial"):
        zd.SerialTracker(bare, task="planar", servo={**servo, "kp": 10.0})


def test_no_run_diverges_silently():
    # The soft plant and one step of latency: every run either ends with a
    # finite error or raised TrackingError (diverged, with its message).
    rows = [
        mujoco_panda.run("soft", "ZD-III+per-joint", 2e-3, 1.0),
        mujoco_panda.run("stiff", "ZD-III+per-joint-identified", 2e-3, 1.0, latency=1),
        mujoco_panda.run("stiff", "ZD-III", 2e-3, 1.0, latency=1),
    ]
    for r in rows:
        if r["diverged"]:
            assert "the loop diverges" in r["error"], r
        else:
            assert r["msste"] is not None and math.isfinite(r["msste"]), r
    assert rows[1]["diverged"], rows


def test_the_example_prints_one_json_document():
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / "mujoco_panda.py"), "--json", "--seconds", "0.5",
         "--plants", "stiff", "--laws", "NI"],
        capture_output=True, text=True, check=True,
    ).stdout
    rows = json.loads(out)
    assert [r["tau"] for r in rows] == mujoco_panda.TAUS
    for r in rows:
        assert set(r) >= {"plant", "law", "tau", "msste", "diverged"}
        assert r["plant"] == "stiff" and r["law"] == "NI" and not r["diverged"]
    bad = subprocess.run(
        [sys.executable, str(EXAMPLES / "mujoco_panda.py"), "--plants", "wobbly"],
        capture_output=True, text=True,
    )
    assert bad.returncode == 2 and "unknown plant 'wobbly'" in bad.stderr


def test_a_servo_is_given_per_joint_or_identified_and_reported(tmp_path):
    chain = zd.SerialChain.from_urdf(mujoco_panda.URDF, base="panda_link0", tip=mujoco_panda.TIP)
    t = zd.SerialTracker(chain, task="position", servo={"identify": True, "time_constant": 0.1})
    assert t.identified_servo == [None] * 7, "not identified before any step"
    assert zd.SerialTracker(chain, task="position").identified_servo is None
    per_joint = {"kp": [4500.0] * 7, "kv": 450.0, "inertia": [1.0] * 7}
    zd.SerialTracker(chain, task="position", servo=per_joint)
    with pytest.raises(ValueError, match="servo"):
        zd.SerialTracker(chain, task="position", servo={"kp": [1.0] * 6, "inertia": [1.0] * 7})
    with pytest.raises(ValueError, match='unknown key "stiffness"'):
        zd.SerialTracker(chain, task="position", servo={"stiffness": 1.0})
    with pytest.raises(ValueError, match="without servo_inertia|needs both|kp and inertia"):
        zd.SerialTracker(chain, task="position", servo={"kp": 1.0})
    with pytest.raises(TypeError, match="servo"):
        zd.SerialTracker(chain, task="position", servo=3)
    with pytest.raises(ValueError, match="servo_gain or a second-order servo"):
        zd.SerialTracker(chain, task="position", servo="identify", servo_gain=0.1)
    # The settings rebuild it.
    again = zd.SerialTracker(chain, **t.settings)
    assert again.identified_servo == [None] * 7

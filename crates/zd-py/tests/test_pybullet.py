"""The closed loop against pybullet's physics (examples/pybullet_panda.py),
for a few seconds: with the servo in its model, ZD-III keeps its error at
least 10x below NI's."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
pybullet_panda = pytest.importorskip("pybullet_panda", reason="pybullet is not installed")

SECONDS = 2.0


@pytest.fixture(scope="module")
def results():
    runs = {}
    for model in ["ideal", "servo known", "servo estimated"]:
        for algorithm in ["NI", "ZD-III"]:
            try:
                runs[algorithm, model] = pybullet_panda.run(algorithm, model, SECONDS)
            except pybullet_panda.zd.TrackingError as e:
                runs[algorithm, model] = e
    return runs


def test_a_loop_that_runs_away_raises(results):
    # NI's commanded history with the gain estimated from its initial guess
    # of 1 runs away in pybullet (docs/python.md): the tracker's watch ends
    # it with a TrackingError instead of sending commands metres away.
    e = results["NI", "servo estimated"]
    assert isinstance(e, pybullet_panda.zd.TrackingError), e
    assert "the loop diverges" in str(e)


@pytest.mark.parametrize("model", ["servo known", "servo estimated"])
def test_zd3_with_the_plant_model_is_10x_below_ni(results, model):
    zd3 = results["ZD-III", model]
    assert zd3.tracked
    assert zd3.msste * 10 <= results["NI", "ideal"].msste
    assert zd3.msste * 10 <= results["NI", "servo known"].msste
    if model == "servo estimated":
        assert zd3.final_gain == pytest.approx(pybullet_panda.SERVO_GAIN, rel=0.02)


def test_without_the_model_zd3_lags_behind_ni(results):
    # The paper's law on a servo it does not know: the order is lost.
    assert results["ZD-III", "ideal"].msste > results["NI", "ideal"].msste
    assert not results["ZD-III", "ideal"].tracked


def test_franka_limits_through_the_servo_model():
    # Velocity and acceleration limits are met with the path ramped up from
    # rest; a jerk limit is not: the servo-inverting command carries nine
    # times the arm's own step-to-step variation (docs/python.md).
    va = pybullet_panda.run("ZD-III", "servo known", SECONDS, limits="franka-va", start_ramp=0.5)
    assert va.tracked
    assert 0 < va.limited < 0.05 * SECONDS / pybullet_panda.TAU
    vaj = pybullet_panda.run("ZD-III", "servo known", SECONDS, limits="franka", start_ramp=0.5)
    assert not vaj.tracked
    assert vaj.limited > 0.9 * SECONDS / pybullet_panda.TAU


def test_franka_limits_as_qp_constraints():
    # The same limits as the constraints of each step's QP: no command the
    # stream sends exceeds a limit, and ZD-III stays far below NI.
    ni = pybullet_panda.run("NI", "servo known", SECONDS, limits="franka-qp", start_ramp=0.5)
    zd3 = pybullet_panda.run("ZD-III", "servo known", SECONDS, limits="franka-qp", start_ramp=0.5)
    for r in (ni, zd3):
        # Within the limits to 1e-6 (third differences of commands near 1 rad
        # carry their rounding).
        assert all(p <= 1.0 + 1e-6 for p in r.peaks), (r.algorithm, r.peaks)
    assert zd3.msste * 10 <= ni.msste, (zd3.msste, ni.msste)


def test_dik_runs_from_the_script_and_noise_is_seeded(results):
    # DIK, fed the sample lead_steps ahead, with the servo given: at the
    # engine's floor beside ZD-III (docs/python.md).
    dik = pybullet_panda.run("DIK", "servo known", SECONDS)
    assert dik.tracked and dik.msste <= 2.0 * results["ZD-III", "servo known"].msste
    a = pybullet_panda.run("ZD-III", "servo known", 0.5, noise=1e-5, seed=3)
    b = pybullet_panda.run("ZD-III", "servo known", 0.5, noise=1e-5, seed=3)
    c = pybullet_panda.run("ZD-III", "servo known", 0.5, noise=1e-5, seed=4)
    assert a.msste == b.msste and a.msste != c.msste

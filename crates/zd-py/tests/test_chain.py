"""zd.SerialChain against `zd kinematics --json`; its errors."""

import math

import numpy as np
import pytest

import zd
from conftest import PANDA, PLANAR, zd_json

Q = [0.1, -0.7, 0.2, -2.3, 0.1, 1.6, 0.8]


def test_forward_kinematics_and_jacobian_are_the_commands(panda):
    want = zd_json(
        "kinematics", "--urdf", str(PANDA), "--tip", "panda_hand_tcp", "--q", ",".join(map(str, Q))
    )
    p, r = panda.forward_kinematics(np.array(Q))
    assert p.shape == (3,) and r.shape == (3, 3) and p.dtype == np.float64
    assert p.tolist() == want["position"]
    assert r.tolist() == want["rotation"]
    j = panda.jacobian(Q)
    assert j.shape == (6, 7)
    assert j.tolist() == want["jacobian"]
    assert panda.joint_names == want["joints"]


def test_jacobian_linear_rows_first():
    # A planar arm's angular rows are (0, 0, 1) for every joint.
    chain = zd.SerialChain.from_urdf(PLANAR)
    j = chain.jacobian(np.zeros(chain.dof))
    np.testing.assert_array_equal(j[5], np.ones(chain.dof))
    np.testing.assert_array_equal(j[3:5], np.zeros((2, chain.dof)))
    # d(tip)/d(theta_1) at the stretched-out pose is the arm's length along y.
    p, _ = chain.forward_kinematics(np.zeros(chain.dof))
    assert j[1, 0] == pytest.approx(p[0], rel=1e-12)


def test_description(panda):
    assert panda.dof == 7
    assert (panda.base_link, panda.tip_link) == ("panda_link0", "panda_hand_tcp")
    lo, hi = panda.limits
    assert lo.shape == hi.shape == (7,)
    assert lo[3] == pytest.approx(-3.0718) and hi[3] == pytest.approx(-0.0698)
    assert "7 joints" in repr(panda)


def test_a_noncontiguous_array_is_read(panda):
    q2 = np.zeros((7, 2))
    q2[:, 0] = Q
    assert panda.forward_kinematics(q2[:, 0])[0].tolist() == panda.forward_kinematics(Q)[0].tolist()


def test_bad_files_and_links_are_value_errors(tmp_path):
    with pytest.raises(ValueError, match="nope.urdf"):
        zd.SerialChain.from_urdf(tmp_path / "nope.urdf")
    with pytest.raises(ValueError, match="no_such_link"):
        zd.SerialChain.from_urdf(PANDA, tip="no_such_link")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='r'><link name='a'/><joint name='j' type='revolute'>")
    with pytest.raises(ValueError):
        zd.SerialChain.from_urdf(bad)


def test_bad_joint_vectors_name_the_argument(panda):
    with pytest.raises(ValueError, match=r"q: expected shape \(7,\), got \(3,\)"):
        panda.forward_kinematics(np.zeros(3))
    with pytest.raises(TypeError, match="q: expected a float64 array of shape \\(7,\\), got dtype int64"):
        panda.jacobian(np.zeros(7, dtype=np.int64))
    with pytest.raises(ValueError, match=r"q: expected shape \(7,\), got \(7, 1\)"):
        panda.jacobian(np.zeros((7, 1)))
    with pytest.raises(ValueError, match="q: expected 7 values, got 2"):
        panda.forward_kinematics([0.0, 1.0])
    with pytest.raises(TypeError, match="q: expected 7 floats"):
        panda.forward_kinematics("0,0,0,0,0,0,0")
    with pytest.raises(ValueError, match="q"):
        panda.forward_kinematics([math.nan] + [0.0] * 6)

"""zd.StewartPlatform against `zd stewart ik/fk --json`; zd.StewartTracker."""

import math

import numpy as np
import pytest

import zd
from conftest import zd_json

LEGS = [1.0, 1.01, 1.02, 1.0, 0.99, 1.0]


def test_ik_and_fk_are_the_commands():
    s = zd.StewartPlatform()
    want = zd_json("stewart", "ik", "--pose", "0.01,0.02,1.0,0.05,-0.03,0.1")
    legs = s.ik(want["position"], np.array(want["rotation"]))
    assert legs.shape == (6,)
    assert legs.tolist() == want["legs"]
    want = zd_json("stewart", "fk", "--legs", ",".join(map(str, LEGS)))
    p, r, iterations = s.fk(LEGS)
    assert p.tolist() == want["position"]
    assert r.tolist() == want["rotation"]
    assert iterations == want["iterations"]
    # Back through the IK: the legs it came from.
    np.testing.assert_allclose(s.ik(p, r), LEGS, atol=1e-12)


def test_a_guess_and_a_geometry_dict(tmp_path):
    # A 6-6 platform: base anchors in pairs 20 degrees apart, each leg to the
    # platform anchor 40 degrees round from it.
    base = [[math.cos(a), math.sin(a), 0.0] for a in np.radians([-10, 10, 110, 130, 230, 250])]
    top = [[0.5 * math.cos(a), 0.5 * math.sin(a), 0.0] for a in np.radians([-50, 50, 70, 170, 190, 290])]
    s = zd.StewartPlatform({"base_anchors": base, "platform_anchors": top, "leg_limits": [0.5, 2.0]})
    assert s.leg_limits == (0.5, 2.0)
    legs = s.ik([0.0, 0.0, 1.0], np.eye(3))
    p, r, _ = s.fk(legs, guess=([0.01, 0.0, 0.98], np.eye(3)))
    np.testing.assert_allclose(p, [0.0, 0.0, 1.0], atol=1e-12)
    file = tmp_path / "geometry.toml"
    file.write_text(f"base_anchors = {base}\nplatform_anchors = {top}\nleg_limits = [0.5, 2.0]\n")
    np.testing.assert_array_equal(zd.StewartPlatform(file).ik([0.0, 0.0, 1.0], np.eye(3)), legs)


def test_a_geometry_dict_reads_as_a_geometry_table(tmp_path):
    # One anchor set given and the other left out (the paper's), as a
    # scenario's [geometry] table may.
    top = [[0.4 * math.cos(a), 0.4 * math.sin(a), 0.0] for a in np.radians([-50, 50, 70, 170, 190, 290])]
    file = tmp_path / "geometry.toml"
    file.write_text(f"platform_anchors = {top}\n")
    pose = ([0.01, 0.02, 1.0], np.eye(3))
    legs = zd.StewartPlatform({"platform_anchors": top}).ik(*pose)
    np.testing.assert_array_equal(legs, zd.StewartPlatform(file).ik(*pose))
    assert np.abs(legs - zd.StewartPlatform().ik(*pose)).max() > 1e-3
    np.testing.assert_array_equal(zd.StewartPlatform({}).ik(*pose), zd.StewartPlatform().ik(*pose))


def test_bad_platforms_and_poses():
    with pytest.raises(ValueError, match="geometry.platform_anchors: needs 6 anchors, got 0"):
        zd.StewartPlatform({"platform_anchors": []})
    with pytest.raises(ValueError, match="geometry.base_anchors: needs 6 anchors, got 2"):
        zd.StewartPlatform({"base_anchors": [[0, 0, 0]] * 2, "platform_anchors": [[0, 0, 0]] * 6})
    with pytest.raises(ValueError, match=r"geometry.base_anchors\[1\]: needs \[x, y, z\], got 2 values"):
        zd.StewartPlatform({"base_anchors": [[0, 0, 0], [0, 0]] + [[0, 0, 0]] * 4})
    with pytest.raises(ValueError, match='geometry: unknown key "base_anchor", expected one of base_anchors'):
        zd.StewartPlatform({"base_anchor": [[0, 0, 0]] * 6})
    with pytest.raises(ValueError, match="geometry: keys must be strings"):
        zd.StewartPlatform({1: [[0, 0, 0]] * 6})
    with pytest.raises(ValueError, match="geometry.leg_limits: expected \\[min, max\\]"):
        zd.StewartPlatform({"leg_limits": "short"})
    with pytest.raises(ValueError, match="geometry"):
        zd.StewartPlatform({"base_anchors": [[0, 0, 0]] * 6, "platform_anchors": [[0, 0, 0]] * 6})
    with pytest.raises(ValueError, match="nowhere.toml"):
        zd.StewartPlatform("nowhere.toml")
    with pytest.raises(TypeError):
        zd.StewartPlatform(42)
    s = zd.StewartPlatform()
    with pytest.raises(ValueError, match=r"legs: expected shape \(6,\)"):
        s.fk(np.ones(5))
    with pytest.raises(ValueError, match="leg"):
        s.fk([1.0, 1.0, -1.0, 1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match=r"rotation: expected shape \(3, 3\)"):
        s.ik([0, 0, 1], np.eye(2))
    # Legs no pose has: Newton does not converge, a failure at run time.
    with pytest.raises(zd.TrackingError, match="converge"):
        s.fk([0.1, 5.0, 0.1, 5.0, 0.1, 5.0])


def test_the_tracker_reaches_a_pose_and_names_its_errors():
    s = zd.StewartPlatform()
    t = zd.StewartTracker(s, algorithm="ZD-III", tau=1e-2)
    target = np.array([0.02, -0.01, 1.05])
    legs = t.legs_at([0.0, 0.0, 1.0], np.eye(3))
    for _ in range(400):
        legs = t.step(legs, target, rotation=np.eye(3))
    p, r = t.pose
    np.testing.assert_allclose(p, target, atol=1e-9)
    np.testing.assert_allclose(r, np.eye(3), atol=1e-9)
    np.testing.assert_allclose(legs, s.ik(target, np.eye(3)), atol=1e-9)
    assert t.last_step["position_error"] < 1e-9 and t.stats["steps"] == 400
    t.reset()
    assert t.last_step is None
    with pytest.raises(ValueError, match=r"legs: expected shape \(6,\)"):
        t.step(legs[:3], target)
    with pytest.raises(ValueError, match="leg_limits"):
        zd.StewartTracker(leg_limits="soft")
    with pytest.raises(ValueError, match="servo_gain"):
        zd.StewartTracker(servo_gain=0.0)
    with pytest.raises(ValueError, match=r"initial_pose\[1\]: expected shape \(3, 3\)"):
        zd.StewartTracker(initial_pose=([0.0, 0.0, 1.0], np.eye(2)))
    with pytest.raises(ValueError, match=r"guess\[0\]: expected shape \(3,\)"):
        s.fk(legs, guess=(np.zeros(2), np.eye(3)))


@pytest.mark.parametrize("algorithm", ["NI", "ZD-III"])
def test_a_python_step_loop_gives_zd_tracks_numbers(tmp_path, algorithm):
    tau, duration, radius, period = 0.01, 4.0, 0.05, 2.0
    file = tmp_path / "stewart-circle.toml"
    file.write_text(
        f"""robot = "stewart"
pose0 = [0.0, 0.0, 1.0]
tau = {tau}
duration = {duration}
h = 0.1
algorithms = ["{algorithm}"]
derivative = "unknown"
[path]
kind = "circle"
radius = {radius}
period = {period}
"""
    )
    # NI's O(tau) lag at 10 ms is beyond the tolerance: compare it all the same.
    (run,) = zd.track(file, check=False)["runs"]
    assert run["verdict"] == ("failed" if algorithm == "NI" else "tracked")
    t = zd.StewartTracker(algorithm=algorithm, tau=tau)
    center = np.array([-radius, 0.0, 1.0])
    w = 2 * math.pi / period
    steps = round(duration / tau)
    legs = t.legs_at([0.0, 0.0, 1.0], np.eye(3))
    errors = []
    for k in range(steps):
        desired = center + radius * np.array([math.cos(w * k * tau), math.sin(w * k * tau), 0.0])
        legs = t.step(legs, desired, rotation=np.eye(3))
        errors.append(t.last_step["position_error"])
    p, _, _ = zd.StewartPlatform().fk(legs, guess=t.pose)
    desired = center + radius * np.array([math.cos(w * steps * tau), math.sin(w * steps * tau), 0.0])
    errors.append(np.linalg.norm(p - desired))
    assert max(errors[steps // 2 + 1 :]) == pytest.approx(run["msste"], rel=1e-6)
    assert max(errors) == pytest.approx(run["max_error"], rel=1e-6)


def test_leg_motion_limits():
    with pytest.raises(ValueError, match="only for a robot loaded from a URDF"):
        zd.StewartTracker(limits={"velocity": "urdf"})
    t = zd.StewartTracker(tau=1e-2, limits={"velocity": [0.01] * 6})
    legs = t.legs_at([0.0, 0.0, 1.0], np.eye(3))
    nxt = t.step(legs, [0.0, 0.0, 1.1], rotation=np.eye(3))
    assert t.last_step["limited"]
    # No leg moves faster than 0.01 m/s: 1e-4 m in a 10 ms step.
    assert np.abs(nxt - legs).max() <= 1e-4 * (1 + 1e-9)

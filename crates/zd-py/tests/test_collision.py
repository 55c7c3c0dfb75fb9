"""Collision constraints from Python (docs/collision.md): the scenario's
written form as the tracker's `collision=` and `obstacles=`, the pairs of the
last step, bad input refused by name, and a run checked by MuJoCo's own
collision pipeline with the obstacle as a real body in the scene."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import zd

# A three-joint arm (yaw, pitch, pitch) of two 0.4 m capsule links: the
# fixture of crates/zd-control/tests/collision.rs.
FIXTURES = Path(__file__).resolve().parents[2] / "zd-control" / "tests" / "fixtures"
ARM = (FIXTURES / "capsule_arm.urdf").read_text()

# The same arm in MuJoCo's words, with a ball (placed by the test).
MJCF = """<mujoco>
  <worldbody>
    <geom name="base" type="cylinder" size="0.06 0.1" pos="0 0 0.1"/>
    <body name="turret" pos="0 0 0.3">
      <joint name="yaw" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="0.1" diaginertia="1e-3 1e-3 1e-3"/>
      <body name="upper">
        <joint name="shoulder" axis="0 1 0"/>
        <geom name="upper" type="capsule" size="0.04" fromto="0 0 0 0.4 0 0"/>
        <body name="fore" pos="0.4 0 0">
          <joint name="elbow" axis="0 1 0"/>
          <geom name="fore" type="capsule" size="0.04" fromto="0 0 0 0.4 0 0"/>
        </body>
      </body>
    </body>
    <geom name="ball" type="sphere" size="0.03" pos="{x} {y} {z}"/>
  </worldbody>
</mujoco>"""

TAU = 1e-3
PERIOD = 2.0
START = np.array([0.0, -0.4, 1.2])
RADIUS = 0.2
D_SAFE = 0.005


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    path = tmp_path_factory.mktemp("arm") / "capsule_arm.urdf"
    path.write_text(ARM)
    return zd.SerialChain.from_urdf(str(path))


def tracker(chain, **collision):
    return zd.SerialTracker(
        chain, "ZD-III", task="position", tau=TAU, derivative="known", **collision
    )


def circle(centre, t):
    """A circle in the base's x-z plane through the tip's start."""
    w = 2 * math.pi / PERIOD
    p = centre + RADIUS * np.array([math.cos(w * t), 0.0, math.sin(w * t)])
    v = RADIUS * w * np.array([-math.sin(w * t), 0.0, math.cos(w * t)])
    return p, v


def run(t, chain, steps):
    """The joints of every instant and every step's last_step."""
    start = chain.forward_kinematics(START)[0]
    centre = start - np.array([RADIUS, 0.0, 0.0])
    q, qs, steps_seen = START.copy(), [START.copy()], []
    for k in range(steps):
        p, v = circle(centre, k * TAU)
        q = t.step(q, p, v)
        steps_seen.append(t.last_step)
        qs.append(q.copy())
    return np.array(qs), steps_seen


def test_an_obstacle_is_checked_when_made():
    ball = zd.Obstacle("sphere", radius=0.03, xyz=[0.5, 0, 0.3])
    assert ball == {"shape": "sphere", "radius": 0.03, "xyz": [0.5, 0, 0.3]}
    with pytest.raises(ValueError, match="a box needs size"):
        zd.Obstacle("box")
    with pytest.raises(ValueError, match="size"):
        zd.Obstacle("box", size=[float("nan"), 1, 1])
    with pytest.raises(ValueError, match="a sphere takes no size"):
        zd.Obstacle("sphere", radius=0.1, size=[1, 1, 1])
    with pytest.raises(ValueError, match="unknown field `colour`"):
        zd.Obstacle("sphere", radius=0.1, colour="red")
    with pytest.raises(ValueError, match="unknown shape"):
        zd.Obstacle("cone", radius=0.1)


def test_bad_collision_settings_are_refused_by_name(chain):
    with pytest.raises(ValueError, match="collision: unknown field `d_safety`"):
        tracker(chain, collision={"d_safety": 0.01})
    with pytest.raises(ValueError, match="d_influence"):
        tracker(chain, collision={"d_influence": 0.001})
    with pytest.raises(ValueError, match=r"obstacles\[1\]"):
        tracker(chain, obstacles=[{"shape": "sphere", "radius": 0.1}, {"shape": "box"}])
    with pytest.raises(ValueError, match="no collision constraints"):
        tracker(chain).set_obstacle(0, [0, 0, 0])
    t = tracker(chain, obstacles=[zd.Obstacle("sphere", radius=0.1, xyz=[3, 3, 3])])
    with pytest.raises(ValueError, match="past the obstacles"):
        t.set_obstacle(1, [0, 0, 0])
    with pytest.raises(ValueError, match="finite"):
        t.set_obstacle(0, [0, 0, 0], velocity=[float("inf"), 0, 0])
    with pytest.raises(TypeError, match="xyz: expected the obstacle's position"):
        t.set_obstacle(0, None)
    with pytest.raises(ValueError, match="index: -1 is not an obstacle's index"):
        t.set_obstacle(-1, [0, 0, 0])
    with pytest.raises(TypeError, match="index: expected an obstacle's index, got a bool"):
        t.set_obstacle(True, [0, 0, 0])
    with pytest.raises(ValueError, match="within 1e3 m"):
        t.set_obstacle(0, [1e20, 0, 0])
    with pytest.raises(TypeError, match="collision: expected a dict, got list"):
        tracker(chain, collision=[])
    with pytest.raises(TypeError, match="obstacles: expected a list"):
        tracker(chain, obstacles="box")
    ball = {"shape": "sphere", "radius": 0.1, "name": "ball"}
    with pytest.raises(ValueError, match=r'obstacles\[1\] \("ball"\): its name is a link'):
        tracker(chain, obstacles=[ball, ball])
    with pytest.raises(ValueError, match="its name is a link's"):
        tracker(chain, obstacles=[dict(ball, name="upper")])
    with pytest.raises(ValueError, match="at most 1000 m, got 1e300"):
        zd.Obstacle("box", size=[1e300] * 3)


@pytest.fixture(scope="module")
def free(chain):
    qs, _ = run(tracker(chain), chain, int(PERIOD / TAU))
    return qs


def beside_the_forearm(q, gap, radius):
    """The centre of a ball of `radius` `gap` from the forearm (0.35 m along
    it, on its upper side) at joints `q`, by MuJoCo's forward kinematics."""
    mujoco = pytest.importorskip("mujoco")
    model = mujoco.MjModel.from_xml_string(MJCF.format(x=3, y=3, z=3))
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    g = model.geom("fore").id
    along = data.geom_xmat[g].reshape(3, 3)[:, 2]
    middle = data.geom_xpos[g] + along * 0.15
    up = np.array([0.0, 0.0, 1.0]) - along * along[2]
    up /= np.linalg.norm(up)
    return middle + up * (0.04 + radius + gap)


@pytest.fixture(scope="module")
def mujoco_ball(free):
    """The 3 cm ball 1 cm into the forearm where the free run has it at
    half the lap."""
    return beside_the_forearm(free[len(free) // 2], -0.01, 0.03)


def contacts(qs, ball):
    """MuJoCo's contacts between the arm and the ball over a run, and the
    smallest distance MuJoCo measures between them."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(MJCF.format(x=ball[0], y=ball[1], z=ball[2]))
    data = mujoco.MjData(model)
    b = model.geom("ball").id
    arm = [model.geom(n).id for n in ("upper", "fore")]
    touching, smallest = 0, math.inf
    for q in qs:
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        touching += sum(
            1 for c in data.contact[: data.ncon] if b in (c.geom1, c.geom2)
        )
        for a in arm:
            smallest = min(smallest, mujoco.mj_geomDistance(model, data, a, b, 0.1, None))
    return touching, smallest


def test_mujoco_sees_no_contact_with_the_constraint_and_contacts_without(chain, free, mujoco_ball):
    ball = zd.Obstacle("sphere", name="ball", radius=0.03, xyz=mujoco_ball.tolist())
    touching, smallest = contacts(free, mujoco_ball)
    assert touching > 100 and smallest < -0.009, (touching, smallest)
    t = tracker(chain, obstacles=[ball])
    qs, seen = run(t, chain, int(PERIOD / TAU))
    touching, smallest = contacts(qs, mujoco_ball)
    assert touching == 0
    assert smallest >= D_SAFE - 1e-6, smallest
    held = [s for s in seen if s["status"] == "collision"]
    assert len(held) > 10
    # The forearm folds back over the upper arm at half the lap (elbow
    # 2.4 rad): the upper arm is the one the ball holds.
    assert {s["collision"] for s in held} == {("upper", "ball")}
    stats = t.stats
    assert stats["collision_steps"] == len(held)
    assert stats["min_distance_pair"] == ("upper", "ball")
    # zd's smallest distance is MuJoCo's, to the solvers' agreement.
    assert abs(stats["min_distance"] - smallest) < 1e-6, (stats["min_distance"], smallest)
    near = t.near_pairs()
    assert all(set(n) == {"pair", "distance", "point_a", "point_b", "normal", "drift"} for n in near)


def test_a_far_obstacle_changes_no_step(chain, free):
    far = zd.Obstacle("box", size=[0.1, 0.1, 0.1], xyz=[3, 3, 3])
    qs, seen = run(tracker(chain, obstacles=[far], collision={"self": True}), chain, len(free) - 1)
    assert np.array_equal(qs, free)
    assert all(s["min_distance"] is None and s["collision"] is None for s in seen)


def test_a_moving_obstacle_is_told_by_set_obstacle(chain):
    # A ball 2 cm above the forearm, falling onto it at 0.1 m/s while the
    # tip holds still: its pair drifts closed at 0.1 m/s along the normal,
    # and the arm gives way, never nearer than d_safe.
    t = tracker(chain, obstacles=[zd.Obstacle("sphere", radius=0.04, xyz=[3, 3, 3])])
    above = beside_the_forearm(START, 0.02, 0.04)
    hold = chain.forward_kinematics(START)[0]
    q, fall = START.copy(), np.array([0.0, 0.0, -0.1])
    for k in range(400):
        t.set_obstacle(0, above + fall * k * TAU, velocity=fall)
        q = t.step(q, hold, np.zeros(3))
        near = t.near_pairs()
        assert all(n["distance"] >= D_SAFE - 1e-6 for n in near), (k, near)
    assert near and all(n["drift"] < 0 for n in near), near
    assert all(abs(n["drift"] - n["normal"] @ fall) < 1e-15 for n in near), near
    assert t.stats["collision_steps"] > 100
    # set_obstacle without rpy keeps the obstacle's turn; rpy turns it.
    t.set_obstacle(0, [3, 3, 3], rpy=[0.1, 0.2, 0.3])

"""zd beside mink on one obstacle scene (docs/collision.md): the Franka
Panda of example-robot-data (its collision meshes, as convex hulls in both)
on a 5 cm circle (period 4 s) from the ready pose, position task on
panda_hand, 1 kHz, an ideal plant, with a 10 cm box placed beside link 3
so that the run without constraints passes 1 cm into it.

    python crates/zd-py/examples/mink_collision.py [--laps 1] [--json]

(needs `pip install example-robot-data mink daqp mujoco`). mink keeps the
box away with its CollisionAvoidanceLimit (MuJoCo's mj_geomDistance per
pair, one QP row each: gain 0.85, minimum distance 5 mm, detection 5 cm),
its posture a weighted task; zd with its collision constraint (d_safe 5 mm,
d_influence 5 cm), ZD-III, the posture in the task's null space. Both see
the box and the arm's links, no self-collision pairs. MuJoCo measures every
run's distances. Each row: the smallest arm–box distance (m), the deepest
penetration (m), the largest tip error after the first 0.1 s (m), and the
mean cost of a step from Python (µs).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path

import numpy as np

import zd

THETA0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
TAU, RADIUS, PERIOD = 1e-3, 0.05, 4.0
BOX_AT = np.array([-0.3378, -0.00525, 0.5517])
BOX = 0.1
D_SAFE, D_INFLUENCE = 0.005, 0.05
WARM_UP = 100


def share() -> Path:
    """The folder holding example-robot-data/: `ZD_PACKAGE_PATH`'s first
    entry that has it, else pip's cmeel prefix in this environment."""
    import sysconfig

    candidates = [Path(p) for p in os.environ.get("ZD_PACKAGE_PATH", "").split(os.pathsep) if p]
    candidates.append(Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share")
    for c in candidates:
        if (c / "example-robot-data").is_dir():
            return c
    raise SystemExit("example-robot-data not found: pip install example-robot-data, or set ZD_PACKAGE_PATH")


def panda_files():
    root = share() / "example-robot-data" / "robots" / "panda_description"
    return root / "urdf" / "panda.urdf", root / "srdf" / "panda.srdf"


def mujoco_model():
    """The Panda as a MuJoCo model from example-robot-data's URDF, its
    `package://` meshes made absolute, and the box as a body fixed to the
    base."""
    import mujoco

    urdf, _ = panda_files()
    text = urdf.read_text().replace("package://", str(share()) + os.sep)
    robot_open = text.index(">", text.index("<robot")) + 1
    box = (
        '<link name="box"><collision><origin xyz="{} {} {}"/><geometry><box size="{b} {b} {b}"/>'
        '</geometry></collision></link><joint name="box_joint" type="fixed">'
        '<parent link="panda_link0"/><child link="box"/></joint>'
    ).format(*BOX_AT, b=BOX)
    text = (
        text[:robot_open]
        + '<mujoco><compiler fusestatic="false" discardvisual="true"/></mujoco>'
        + text[robot_open:]
    )
    end = text.rindex("</robot>")
    text = text[:end] + box + text[end:]
    model = mujoco.MjModel.from_xml_string(text)
    return model


def geoms(model):
    """The box's geom and the arm's (every other)."""
    import mujoco

    box_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "box")
    box = [g for g in range(model.ngeom) if model.geom_bodyid[g] == box_body]
    arm = [g for g in range(model.ngeom) if model.geom_bodyid[g] != box_body]
    return arm, box


def distances(model, qs):
    """The smallest arm–box distance over the joint vectors `qs` (MuJoCo's)."""
    import mujoco

    data = mujoco.MjData(model)
    arm, box = geoms(model)
    smallest = math.inf
    for q in qs:
        data.qpos[: len(q)] = q
        mujoco.mj_forward(model, data)
        for a in arm:
            smallest = min(smallest, mujoco.mj_geomDistance(model, data, a, box[0], 0.2, None))
    return smallest


def circle(center, t):
    w = 2.0 * math.pi / PERIOD
    return center + RADIUS * np.array([math.cos(w * t), math.sin(w * t), 0.0])


def velocity(t):
    w = 2.0 * math.pi / PERIOD
    return RADIUS * w * np.array([-math.sin(w * t), math.cos(w * t), 0.0])


def row(name, model, qs, errors, elapsed):
    d = distances(model, qs)
    return {
        "setup": name,
        "min_distance": d,
        "penetration": max(0.0, -d),
        "tip_error": float(max(errors[WARM_UP:])),
        "step_us": 1e6 * elapsed / len(errors),
    }


def run_mink(model, steps, collision):
    import mink

    configuration = mink.Configuration(model)
    configuration.update(np.concatenate([THETA0, np.zeros(model.nq - 7)]))
    frame = mink.FrameTask("panda_hand", "body", position_cost=1.0, orientation_cost=0.0)
    posture = mink.PostureTask(model, cost=1e-3)
    posture.set_target(configuration.q.copy())
    limits = [mink.ConfigurationLimit(model)]
    if collision:
        arm, box = geoms(model)
        limits.append(
            mink.CollisionAvoidanceLimit(
                model,
                geom_pairs=[(arm, box)],
                minimum_distance_from_collisions=D_SAFE,
                collision_detection_distance=D_INFLUENCE,
            )
        )
    start = configuration.get_transform_frame_to_world("panda_hand", "body")
    center = start.translation() - np.array([RADIUS, 0.0, 0.0])
    rotation = start.rotation()
    qs, errors, elapsed = [configuration.q[:7].copy()], [], 0.0
    for k in range(steps):
        target = circle(center, (k + 1) * TAU)
        t0 = time.perf_counter()
        frame.set_target(mink.SE3.from_rotation_and_translation(rotation, target))
        v = mink.solve_ik(configuration, [frame, posture], TAU, solver="daqp", limits=limits)
        configuration.integrate_inplace(v, TAU)
        elapsed += time.perf_counter() - t0
        qs.append(configuration.q[:7].copy())
        tip = configuration.get_transform_frame_to_world("panda_hand", "body").translation()
        errors.append(float(np.linalg.norm(tip - target)))
    label = "mink FrameTask + CollisionAvoidanceLimit" if collision else "mink FrameTask"
    return row(label, model, qs, errors, elapsed)


def run_zd(model, steps, collision):
    urdf, srdf = panda_files()
    chain = zd.SerialChain.from_urdf(str(urdf), base="panda_link0", tip="panda_hand")
    kwargs = {}
    if collision:
        kwargs = {
            "collision": {
                "self": False,
                "d_safe": D_SAFE,
                "d_influence": D_INFLUENCE,
                "srdf": str(srdf),
                "package_path": [str(share())],
            },
            "obstacles": [
                zd.Obstacle("box", name="box", size=[BOX] * 3, xyz=BOX_AT.tolist())
            ],
        }
    tracker = zd.SerialTracker(
        chain, "ZD-III", task="position", tau=TAU, derivative="known", posture="theta0", **kwargs
    )
    start, _ = chain.forward_kinematics(THETA0)
    center = start - np.array([RADIUS, 0.0, 0.0])
    theta = THETA0.copy()
    qs, errors, elapsed = [theta], [], 0.0
    for k in range(steps):
        t = k * TAU
        t0 = time.perf_counter()
        theta = tracker.step(theta, circle(center, t), velocity=velocity(t))
        elapsed += time.perf_counter() - t0
        qs.append(theta)
        errors.append(float(np.linalg.norm(chain.forward_kinematics(theta)[0] - circle(center, t + TAU))))
    label = "zd ZD-III + collision constraint" if collision else "zd ZD-III"
    return row(label, model, qs, errors, elapsed)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--laps", type=float, default=1.0, help="laps of the circle")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    args = parser.parse_args()
    model = mujoco_model()
    steps = int(round(args.laps * PERIOD / TAU))
    rows = [
        run_mink(model, steps, False),
        run_mink(model, steps, True),
        run_zd(model, steps, False),
        run_zd(model, steps, True),
    ]
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print(f"Panda (example-robot-data), 5 cm circle past a box, 1 kHz, ideal plant, {args.laps:g} laps")
    print(f"{'setup':<44} {'min dist (m)':>13} {'penetr. (m)':>12} {'tip err (m)':>12} {'step (us)':>10}")
    for r in rows:
        print(
            f"{r['setup']:<44} {r['min_distance']:>13.6f} {r['penetration']:>12.2e}"
            f" {r['tip_error']:>12.3e} {r['step_us']:>10.1f}"
        )


if __name__ == "__main__":
    main()

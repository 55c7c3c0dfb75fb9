"""zd beside mink on the same task: the Franka Panda's tool centre point on the
5 cm circle (period 4 s) from the ready pose, position task, 1 kHz, an ideal
plant (each step's joints reached exactly), for minutes.

    python crates/zd-py/examples/mink_compare.py [--seconds 60] [--json]

(`mink_compare.sh` beside it makes a venv with mink, daqp and zd and runs
this.) mink, differential IK on MuJoCo, solves a QP (daqp) per step for the
joint velocity that takes the frame toward its target; the target is the
next sample, and the velocity is integrated over the step, as mink's own
examples do. Its posture is a weighted task beside the frame's. zd runs DIK
(its next-sample loop, the same law without a QP) and ZD-III, with the
posture objective strictly in the task's null space. Each row: the largest
tip error over the second half (m), the largest joint change over the last
whole period (rad), and the mean cost of a step from Python (µs).

The MuJoCo model is made here from zd's own Panda URDF
(crates/zd-kinematics/robots/panda.urdf): MuJoCo's URDF reader keeps the
fixed frames as bodies (fusestatic off), and every link gets a small
inertia, since the kinematic URDF has none (mink never reads it).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time

import numpy as np

import zd

HERE = os.path.dirname(os.path.abspath(__file__))
URDF = os.path.join(HERE, "..", "..", "zd-kinematics", "robots", "panda.urdf")
THETA0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
TAU, RADIUS, PERIOD = 1e-3, 0.05, 4.0


def mujoco_model():
    """The Panda as a MuJoCo model, from the URDF text with a compiler
    directive and an inertia per link added."""
    import mujoco

    text = open(URDF).read()
    inertial = (
        '<inertial><mass value="1"/>'
        '<inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>'
    )
    out = []
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("<link ") and stripped.endswith("/>"):
            name = stripped[len("<link ") : -2]
            line = f"  <link {name}>{inertial}</link>"
        out.append(line)
    text = "\n".join(out)
    robot_open = text.index(">", text.index("<robot")) + 1
    text = (
        text[:robot_open]
        + '<mujoco><compiler fusestatic="false" discardvisual="true"/></mujoco>'
        + text[robot_open:]
    )
    return mujoco.MjModel.from_xml_string(text)


def circle(center, t):
    w = 2.0 * math.pi / PERIOD
    return center + RADIUS * np.array([math.cos(w * t), math.sin(w * t), 0.0])


def summary(name, errors, thetas, elapsed, steps):
    period = int(round(PERIOD / TAU))
    drift = float(np.abs(thetas[-1] - thetas[-1 - period]).max())
    return {
        "setup": name,
        "msste": float(max(errors[steps // 2 + 1 :])),
        "cycle_drift": drift,
        "step_us": 1e6 * elapsed / steps,
    }


def run_mink(posture_cost, seconds):
    import mink

    model = mujoco_model()
    configuration = mink.Configuration(model)
    configuration.update(THETA0.copy())
    frame = mink.FrameTask(
        "panda_hand_tcp", "body", position_cost=1.0, orientation_cost=0.0, lm_damping=0.0
    )
    tasks = [frame]
    if posture_cost:
        posture = mink.PostureTask(model, cost=posture_cost)
        posture.set_target(THETA0.copy())
        tasks.append(posture)
    start = configuration.get_transform_frame_to_world("panda_hand_tcp", "body")
    center = start.translation() - np.array([RADIUS, 0.0, 0.0])
    rotation = start.rotation()
    chain = zd.SerialChain.from_urdf(URDF, tip="panda_hand_tcp")
    steps = int(round(seconds / TAU))
    errors, thetas = [], [configuration.q.copy()]
    elapsed = 0.0
    for k in range(steps):
        target = circle(center, (k + 1) * TAU)
        t0 = time.perf_counter()
        frame.set_target(mink.SE3.from_rotation_and_translation(rotation, target))
        velocity = mink.solve_ik(configuration, tasks, TAU, solver="daqp")
        configuration.integrate_inplace(velocity, TAU)
        elapsed += time.perf_counter() - t0
        q = configuration.q.copy()
        thetas.append(q)
        errors.append(np.linalg.norm(chain.forward_kinematics(q)[0] - target))
    label = "mink FrameTask" + (f" + PostureTask cost {posture_cost:g}" if posture_cost else "")
    return summary(label, errors, thetas, elapsed, steps)


def run_zd(algorithm, posture, seconds):
    chain = zd.SerialChain.from_urdf(URDF, tip="panda_hand_tcp")
    kwargs = {"posture": "theta0"} if posture else {}
    tracker = zd.SerialTracker(
        chain, algorithm=algorithm, task="position", tau=TAU, derivative="known", **kwargs
    )
    start, _ = chain.forward_kinematics(THETA0)
    center = start - np.array([RADIUS, 0.0, 0.0])
    w = 2.0 * math.pi / PERIOD
    steps = int(round(seconds / TAU))
    theta = THETA0.copy()
    errors, thetas = [], [theta]
    elapsed = 0.0
    lead = tracker.lead_steps
    for k in range(steps):
        t = (k + lead) * TAU
        p = circle(center, t)
        v = RADIUS * w * np.array([-math.sin(w * t), math.cos(w * t), 0.0])
        t0 = time.perf_counter()
        theta = tracker.step(theta, p, velocity=v)
        elapsed += time.perf_counter() - t0
        thetas.append(theta)
        errors.append(np.linalg.norm(chain.forward_kinematics(theta)[0] - circle(center, (k + 1) * TAU)))
    label = f"zd {algorithm}" + (" + posture (null space)" if posture else "")
    return summary(label, errors, thetas, elapsed, steps)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="run length (s)")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    args = parser.parse_args()
    rows = [
        run_mink(0.0, args.seconds),
        run_mink(1e-3, args.seconds),
        run_mink(1e-2, args.seconds),
        run_zd("DIK", False, args.seconds),
        run_zd("DIK", True, args.seconds),
        run_zd("ZD-III", False, args.seconds),
        run_zd("ZD-III", True, args.seconds),
    ]
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print(f"Panda, 5 cm circle, position task, 1 kHz, ideal plant, {args.seconds:g} s")
    print(f"{'setup':<40} {'MSSTE (m)':>11} {'drift/cycle (rad)':>18} {'step (us)':>10}")
    for r in rows:
        print(f"{r['setup']:<40} {r['msste']:>11.3e} {r['cycle_drift']:>18.2e} {r['step_us']:>10.1f}")


if __name__ == "__main__":
    main()

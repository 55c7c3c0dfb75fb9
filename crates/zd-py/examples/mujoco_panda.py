"""A second physics engine with second-order actuators: zd drives the Franka
Panda that pybullet ships, simulated by MuJoCo, through MuJoCo's position
actuators (a PD loop on each joint of the rigid body).

The URDF is parsed into a ``mujoco.MjSpec``: inertials kept, visuals and
collisions dropped, the fingers fixed, contacts off. Seven joint position
actuators: kp/kv 4500/450 on joints 1-4 and 2000/200 on joints 5-7 (close to
MuJoCo Menagerie's Panda), torque limits 87/12 N m, integrator
implicitfast. Each control step of tau the joint angles MuJoCo measures go
into ``zd.SerialTracker.step``; the joints it returns become the actuators'
targets; MuJoCo steps its physics (in substeps of at most 1 ms, or of
``--substep``). The tip draws a 5 cm circle after a 0.5 s start ramp; the
error is the largest distance of the tip (zd's forward kinematics of
MuJoCo's joints) from the desired sample over the second half of the run.

Plants: ``stiff`` (the gains above, gravity compensated), ``stiff-sag``
(the same, gravity not compensated) and ``soft`` (kp and kv divided by 10,
compensated). Laws: ``NI``; ``ZD-III`` (the paper's law, told nothing);
``ZD-III+model`` (the actuators' kp and kv given as PD servos on the arm's
rigid body, whose mass matrix and bias forces zd computes from the URDF);
``ZD-III+identified`` (the same, the gains identified online from a guess
30 % off, with MuJoCo's joint velocities); ``ZD-III+per-joint`` (commanded
history, kp, kv and the mass matrix's diagonal at the start given as a
second-order servo per joint); ``ZD-III+per-joint-identified`` (commanded
history, the second-order servo identified online per joint);
``ZD-III+engine`` (zd's paper law gives the next joint target, and this
script turns it into the actuators' command with MuJoCo's own mass matrix
and bias forces). docs/real-plants.md has the numbers.

Run:  python crates/zd-py/examples/mujoco_panda.py [--json] [--seconds 8]
          [--plants stiff,soft] [--latency 1] [--noise 1e-6] [--substep 5e-4]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys

import mujoco
import numpy as np
import pybullet_data

import zd

URDF = os.path.join(pybullet_data.getDataPath(), "franka_panda", "panda.urdf")
TIP = "panda_grasptarget"
THETA0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
RADIUS = 0.05
PERIOD = 4.0
RAMP = 0.5
#: Per joint (kp, kv, torque limit) of the stiff actuators.
STIFF = [(4500.0, 450.0, 87.0)] * 4 + [(2000.0, 200.0, 12.0)] * 3
#: The arms `run(robot=...)` drives: the Panda (the default) and, to try the
#: watch on an arm it was not developed on, pybullet's KUKA iiwa with its
#: URDF's torque limits (300 N m) and the Panda's stiff gains.
ROBOTS = {
    "panda": {"urdf": URDF, "base": "panda_link0", "tip": TIP, "joint": "panda_joint{}",
              "theta0": THETA0, "stiff": STIFF},
    "iiwa": {"urdf": os.path.join(pybullet_data.getDataPath(), "kuka_iiwa", "model.urdf"),
             "base": "lbr_iiwa_link_0", "tip": "lbr_iiwa_link_7", "joint": "lbr_iiwa_joint_{}",
             "theta0": np.array([0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0]),
             "stiff": [(4500.0, 450.0, 300.0)] * 7},
}
PLANTS = {
    "stiff": {"scale": 1.0, "gravity_compensated": True},
    "stiff-sag": {"scale": 1.0, "gravity_compensated": False},
    "soft": {"scale": 0.1, "gravity_compensated": True},
}
LAWS = [
    "NI",
    "ZD-III",
    "ZD-III+per-joint",
    "ZD-III+per-joint-identified",
    "ZD-III+model",
    "ZD-III+identified",
    "ZD-III+engine",
]
#: The laws that read MuJoCo's joint velocities (the rigid-body model
#: identified online: over several Euler substeps the positions alone do
#: not give the velocity while the gains are still wrong).
MEASURED_VELOCITY = {"ZD-III+identified"}
#: The rigid-body model identified online starts from gains this far off:
#: kp 30 % too stiff, kv 30 % too soft.
RIGID_GUESS = (1.3, 0.7)
#: The identification's settings: the initial guess from the servos' time
#: constant kv/kp = 0.1 s, a memory of 2000 steps (with zd's default of
#: 1000 the stiff plant's loop runs away at 1 and 2 ms: docs/real-plants.md).
IDENTIFY = {"identify": True, "time_constant": 0.1, "forgetting": 0.9995}
TAUS = [5e-3, 2e-3, 1e-3]


def panda_spec(plant: str, timestep: float, wrong: dict | None = None, robot: str = "panda") -> mujoco.MjSpec:
    """The Panda of pybullet's URDF as a MuJoCo spec with position actuators
    (`wrong`: "armature" and "damping" added to each joint, which zd's model
    is not told)."""
    arm = ROBOTS[robot]
    text = open(arm["urdf"]).read()
    text = re.sub(r"<visual>.*?</visual>", "", text, flags=re.S)
    text = re.sub(r"<collision>.*?</collision>", "", text, flags=re.S)
    text = re.sub(r'(<joint name="panda_finger_joint\d" type=")prismatic(")', r"\1fixed\2", text)
    spec = mujoco.MjSpec.from_string(text)
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    p = PLANTS[plant]
    for body in spec.bodies:
        body.gravcomp = 1.0 if p["gravity_compensated"] else 0.0
    wrong = wrong or {}
    for joint in spec.joints:
        joint.armature += wrong.get("armature", 0.0)
        if wrong.get("damping"):
            # A number in MuJoCo 4.1, [linear, ...] in 4.2.
            damping = np.atleast_1d(np.array(joint.damping, dtype=float))
            damping[0] += wrong["damping"]
            joint.damping = damping if np.ndim(joint.damping) else float(damping[0])
    for j, (kp, kv, effort) in enumerate(arm["stiff"], start=1):
        kp, kv = kp * p["scale"], kv * p["scale"]
        a = spec.add_actuator()
        a.name = f"actuator{j}"
        a.target = arm["joint"].format(j)
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        a.gainprm[0] = kp
        a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        a.biasprm[0], a.biasprm[1], a.biasprm[2] = 0.0, -kp, -kv
        a.forcelimited = True
        a.forcerange = [-effort, effort]
    return spec


def servo_model(plant: str, model: mujoco.MjModel, substeps: int) -> dict:
    """The second-order servo per joint as zd is told it: the actuators'
    kp and kv, the mass matrix's diagonal at THETA0 as the inertia, and
    MuJoCo's integration (semi-implicit Euler in `substeps` per step)."""
    data = mujoco.MjData(model)
    data.qpos[:7] = THETA0
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    scale = PLANTS[plant]["scale"]
    return {
        "kp": [kp * scale for kp, _, _ in STIFF],
        "kv": [kv * scale for _, kv, _ in STIFF],
        "inertia": [float(mass[i, i]) for i in range(7)],
        "euler_substeps": substeps,
    }


def rigid_servo(
    plant: str, substeps: int, told: float = 1.0, gravity: float = 9.81, robot: str = "panda"
) -> dict:
    """The actuators as zd's rigid-body servo model is told them: kp and kv
    per joint (times `told`, a model told wrongly), MuJoCo's Euler
    substeps, the gravity the joints carry; the arm's mass matrix and bias
    forces zd computes from the URDF itself (`gravity`: the magnitude it is
    told, MuJoCo's 9.81 unless a model told wrongly)."""
    p = PLANTS[plant]
    return {
        "rigid": True,
        "kp": [kp * p["scale"] * told for kp, _, _ in ROBOTS[robot]["stiff"]],
        "kv": [kv * p["scale"] * told for _, kv, _ in ROBOTS[robot]["stiff"]],
        "euler_substeps": substeps,
        "gravity": "compensated" if p["gravity_compensated"] else [0.0, 0.0, -gravity],
    }


def tracker_arguments(law: str, servo: dict, latency: int, rigid: dict | None = None) -> dict:
    """The keyword arguments of zd.SerialTracker for a law."""
    if law == "NI":
        return {"algorithm": "NI"}
    if law == "ZD-III+model":
        return {"algorithm": "ZD-III", "latency": latency, "servo": rigid}
    if law == "ZD-III+identified":
        guess = {
            "kp": [k * RIGID_GUESS[0] for k in rigid["kp"]],
            "kv": [k * RIGID_GUESS[1] for k in rigid["kv"]],
        }
        servo = {**rigid, **guess, "identify": True}
        return {"algorithm": "ZD-III", "latency": latency, "servo": servo}
    if law in ("ZD-III", "ZD-III+engine"):
        return {"algorithm": "ZD-III"}
    told = {"algorithm": "ZD-III", "history": "commanded", "latency": latency}
    if law == "ZD-III+per-joint":
        return {**told, "servo": servo}
    if law == "ZD-III+per-joint-identified":
        return {**told, "servo": IDENTIFY}
    raise ValueError(f"unknown law {law!r}")


def engine_command(
    model, data, plant: str, target: np.ndarray, dt: float, substeps: int
) -> np.ndarray:
    """The actuators' command that takes the joints to `target` after
    `substeps` steps of MuJoCo's implicitfast Euler of `dt`, each
    (M + dt Kv)(v' - v) = dt (Kp (c - q) - Kv v + b), q' = q + dt v', with
    M and b (passive minus bias forces) MuJoCo's own at the start."""
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    scale = PLANTS[plant]["scale"]
    kp = np.array([k * scale for k, _, _ in STIFF])
    kv = np.array([v * scale for _, v, _ in STIFF])
    q0, v0 = data.qpos[:7].copy(), data.qvel[:7].copy()
    bias = data.qfrc_passive[:7] - data.qfrc_bias[:7]
    lhs = np.linalg.inv(mass + dt * np.diag(kv))

    def end(command: np.ndarray) -> np.ndarray:
        q, v = q0.copy(), v0.copy()
        for _ in range(substeps):
            v = v + lhs @ (dt * (kp * (command - q) - kv * v + bias))
            q = q + dt * v
        return q

    # The end is affine in the command: its value at q0 and its columns.
    base = end(q0)
    columns = np.column_stack([end(q0 + e) - base for e in np.eye(7)])
    return q0 + np.linalg.solve(columns, target - base)


def run(
    plant: str,
    law: str,
    tau: float,
    seconds: float = 8.0,
    substep: float = 1e-3,
    latency: int = 0,
    noise: float = 0.0,
    seed: int = 0,
    wrong: dict | None = None,
    robot: str = "panda",
) -> dict:
    """One closed loop; a row {"plant", "law", "tau", "msste", "diverged"}
    (and "error", the message, when the tracker raised). `wrong` tries the
    watch (docs/reliability.md, "The health watch"): `told` scales the
    rigid-body model's gains, `untold_latency` delays the commands without
    telling the law, `period` shortens the circle, `guess` scales the
    identification's initial gains; the row then also holds "unhealthy"
    (the share of steps the watch flagged), "widest" (the largest gap of a
    command from the measurement, rad) and "identified" (the tracker's
    identified_servo at the end)."""
    substeps = max(1, int(math.ceil(tau / substep - 1e-9)))
    wrong = wrong or {}
    arm = ROBOTS[robot]
    theta0 = arm["theta0"]
    model = panda_spec(plant, tau / substeps, wrong, robot).compile()
    data = mujoco.MjData(model)
    data.qpos[:7] = theta0
    data.ctrl[:] = theta0
    mujoco.mj_forward(model, data)
    chain = zd.SerialChain.from_urdf(arm["urdf"], base=arm["base"], tip=arm["tip"])
    rigid = rigid_servo(plant, substeps, wrong.get("told", 1.0), wrong.get("gravity", 9.81), robot)
    if wrong.get("follow"):
        rigid["follow_substeps"] = True
    if "effort" in wrong:
        rigid["effort"] = wrong["effort"]
    arguments = tracker_arguments(law, servo_model(plant, model, substeps), latency, rigid)
    if "guess" in wrong:
        servo = arguments["servo"]
        servo["kp"] = [k * wrong["guess"] for k in rigid["kp"]]
        servo["kv"] = [k * wrong["guess"] for k in rigid["kv"]]
    tracker = zd.SerialTracker(chain, task="position", tau=tau, derivative="known", **arguments)
    lead = tracker.lead_steps
    start, _ = chain.forward_kinematics(theta0)
    center = start - np.array([RADIUS, 0.0, 0.0])
    w = 2.0 * math.pi / wrong.get("period", PERIOD)
    latency_sent = latency + wrong.get("untold_latency", 0)

    def desired(t: float) -> tuple[np.ndarray, np.ndarray]:
        s, rate = zd.start_ramp(t, RAMP)
        p = center + RADIUS * np.array([math.cos(w * s), math.sin(w * s), 0.0])
        v = RADIUS * w * rate * np.array([-math.sin(w * s), math.cos(w * s), 0.0])
        return p, v

    rng = np.random.default_rng(seed)
    in_flight = [theta0.copy() for _ in range(latency_sent)]
    flagged, inexact, widest, graded = 0, 0, 0.0, None
    steps = int(round(seconds / tau))
    errors = np.full(steps, np.inf)
    row = {"plant": plant, "law": law, "tau": tau, "msste": None, "diverged": False}
    try:
        for k in range(steps):
            theta = data.qpos[:7].copy()
            measured = theta + noise * rng.standard_normal(7) if noise > 0 else theta
            p, v = desired((k + lead) * tau)
            if law in MEASURED_VELOCITY:
                qvel = data.qvel[:7].copy()
                command = tracker.step(measured, p, velocity=v, joint_velocity=qvel)
            else:
                command = tracker.step(measured, p, velocity=v)
            if law == "ZD-III+engine":
                command = engine_command(model, data, plant, command, tau / substeps, substeps)
            flagged += not tracker.last_step["healthy"]
            inexact += any("does not match the plant exactly" in w for w in tracker.last_step["warnings"])
            if tracker.last_step["model_miss"] is not None:
                graded = tracker.last_step["model_miss"]
            widest = max(widest, float(np.max(np.abs(command - measured))))
            if latency_sent:
                in_flight.append(command)
                command = in_flight.pop(0)
            data.ctrl[:] = command
            for _ in range(substeps):
                mujoco.mj_step(model, data)
            tip, _ = chain.forward_kinematics(data.qpos[:7])
            errors[k] = float(np.linalg.norm(tip - desired((k + 1) * tau)[0]))
    except zd.TrackingError as e:
        row["diverged"] = True
        row["error"] = str(e)
        return row
    finally:
        if wrong:
            row["unhealthy"] = flagged / steps
            row["inexact"] = inexact / steps
            row["widest"] = widest
            row["model_miss"] = tracker.last_step["model_miss"] if tracker.last_step else None
            row["graded"] = graded
            row["identified"] = tracker.identified_servo
    tail = errors[steps // 2 :]
    if not np.all(np.isfinite(tail)):
        row["diverged"] = True
        return row
    row["msste"] = float(tail.max())
    return row


def slope(taus: list[float], values: list[float | None]) -> float | None:
    """The least-squares slope of log(value) over log(tau); None unless all are finite."""
    if any(v is None or not v > 0 for v in values):
        return None
    return float(np.polyfit(np.log(taus), np.log(values), 1)[0])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON document of rows")
    parser.add_argument("--seconds", type=float, default=8.0, help="run length (s)")
    parser.add_argument("--plants", default=",".join(PLANTS), help="comma-separated plants")
    parser.add_argument("--laws", default=",".join(LAWS), help="comma-separated laws")
    parser.add_argument("--latency", type=int, default=0, help="steps of latency (told to the models)")
    parser.add_argument("--noise", type=float, default=0.0, help="measurement noise sigma (rad)")
    parser.add_argument("--substep", type=float, default=1e-3, help="largest physics step (s)")
    args = parser.parse_args()
    plants = args.plants.split(",")
    laws = args.laws.split(",")
    for name, known in [("plant", PLANTS), ("law", LAWS)]:
        for given in plants if name == "plant" else laws:
            if given not in known:
                parser.error(f"--{name}s: unknown {name} {given!r} (expected one of {', '.join(known)})")
    if args.latency < 0 or not args.seconds > 0 or not args.substep > 0 or args.noise < 0:
        parser.error("--latency, --noise must be >= 0; --seconds, --substep > 0")
    rows = [
        run(p, law, tau, args.seconds, args.substep, args.latency, args.noise)
        for p in plants
        for law in laws
        for tau in TAUS
    ]
    if args.json:
        json.dump(rows, sys.stdout, indent=1)
        print()
        return 0
    print(
        f"Panda in MuJoCo {mujoco.__version__} ({URDF}), 5 cm circle, position task, "
        f"{args.seconds} s, ramp {RAMP} s, latency {args.latency}, noise {args.noise}, "
        f"substep {args.substep * 1e3:g} ms: largest tip error over the second half (m)"
    )
    print(f"{'plant':<10} {'law':<18}" + "".join(f"{t * 1e3:>10g} ms" for t in TAUS) + "     slope")
    for p in plants:
        for law in laws:
            mine = [r for r in rows if r["plant"] == p and r["law"] == law]
            cells = "".join(
                f"{'diverged':>13}" if r["diverged"] else f"{r['msste']:>13.3e}" for r in mine
            )
            s = slope(TAUS, [r["msste"] for r in mine])
            print(f"{p:<10} {law:<18}{cells}" + (f"{s:>10.2f}" if s is not None else f"{'-':>10}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())

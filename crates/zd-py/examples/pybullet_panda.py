"""A closed loop against a physics engine not written here: zd drives the
Franka Panda that pybullet ships, in pybullet's physics, at 1 kHz.

Each millisecond the joint angles pybullet measures go into
``zd.SerialTracker.step``; the joints it returns become pybullet's
position-servo targets; pybullet steps its physics. The tip draws a 5 cm
circle holding its orientation, and the tip error reported is the one
pybullet measures (its own forward kinematics of its own joint state).

Run:  python crates/zd-py/examples/pybullet_panda.py [--seconds 8]
          [--limits franka] [--start-ramp 0.5] [--noise 1e-5] [--seed 0]

The algorithms are NI, DIK (the next-sample baseline), ZD-I and ZD-III.
Each algorithm runs twice: with the plant model at its default (the paper's
ideal plant, which reaches each command) and with the model of the servo
(commanded history; servo gain given, or estimated online).
docs/python.md has the numbers and what dominates the error.
"""

from __future__ import annotations

import argparse
import math
import os
from dataclasses import dataclass

import numpy as np
import pybullet as pb
import pybullet_data

import zd

TAU = 1e-3
RADIUS = 0.05
PERIOD = 4.0
THETA0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
#: pybullet's position control closes this fraction of the gap per step:
#: POSITION_CONTROL's default position gain (velocity gain 1, target velocity 0).
SERVO_GAIN = 0.1
#: zd's default tolerance for a path: 1 % of its size.
TOLERANCE = 0.01 * RADIUS
TIP = "panda_grasptarget"
URDF = os.path.join(pybullet_data.getDataPath(), "franka_panda", "panda.urdf")

#: The plant models compared: keyword arguments of zd.SerialTracker.
MODELS = {
    "ideal": {},
    "servo known": {"history": "commanded", "servo_gain": SERVO_GAIN},
    "servo estimated": {"history": "commanded", "servo_gain": "estimate"},
    # The same estimate from the measured history (docs/python.md says why NI needs it).
    "estimated, measured": {"history": "measured", "servo_gain": "estimate"},
}

#: Franka's published limits on the command stream (as scenarios/panda-limits.toml):
#: velocity from the URDF, acceleration (rad/s^2) and jerk (rad/s^3) per joint.
FRANKA_ACCELERATION = [15, 7.5, 10, 12.5, 15, 20, 20]
FRANKA_JERK = [7500, 3750, 5000, 6250, 7500, 10000, 10000]
#: Franka's published joint velocity limits (rad/s).
FRANKA_VELOCITY = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
#: The `limits` argument of zd.SerialTracker for each choice of --limits.
LIMITS = {
    "none": None,
    "franka-va": {"velocity": "urdf", "acceleration": FRANKA_ACCELERATION},
    "franka": {"velocity": "urdf", "acceleration": FRANKA_ACCELERATION, "jerk": FRANKA_JERK},
    # The same limits as the constraints of each step's QP (docs/redundancy.md).
    "franka-qp": {
        "velocity": FRANKA_VELOCITY,
        "acceleration": FRANKA_ACCELERATION,
        "jerk": FRANKA_JERK,
        "policy": "qp",
    },
}


def peak_ratios(commands: np.ndarray) -> tuple[float, float, float]:
    """The largest velocity, acceleration and jerk of a command stream (one
    row per step, the start at rest before it) over Franka's limits."""
    padded = np.vstack([np.repeat(commands[:1], 3, axis=0), commands])
    ratios = []
    for order, limit in [(1, FRANKA_VELOCITY), (2, FRANKA_ACCELERATION), (3, FRANKA_JERK)]:
        d = np.diff(padded, n=order, axis=0)[3 - order :] / TAU**order
        ratios.append(float((np.abs(d) / np.array(limit)).max()))
    return ratios[0], ratios[1], ratios[2]


@dataclass
class Result:
    """One closed-loop run: its errors as pybullet measured them."""

    algorithm: str
    model: str
    msste: float
    """Largest tip error over the second half of the run (m)."""
    max_error: float
    """Largest tip error over the whole run (m)."""
    final_gain: float | None
    """The servo gain the law made up for at the end."""
    limited: int = 0
    """Steps whose command the motion limits changed."""
    peaks: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """The sent commands' largest velocity, acceleration, jerk over Franka's limits."""

    @property
    def tracked(self) -> bool:
        """Whether the steady-state error is within 1 % of the radius (zd's default tolerance)."""
        return self.msste <= TOLERANCE


class Panda:
    """The Panda in its own pybullet physics client (DIRECT, no window)."""

    def __init__(self, gravity: bool = True) -> None:
        self.client = pb.connect(pb.DIRECT)
        pb.setTimeStep(TAU, physicsClientId=self.client)
        pb.setGravity(0, 0, -9.81 if gravity else 0.0, physicsClientId=self.client)
        self.body = pb.loadURDF(URDF, useFixedBase=True, physicsClientId=self.client)
        joints, links = {}, {}
        for i in range(pb.getNumJoints(self.body, physicsClientId=self.client)):
            info = pb.getJointInfo(self.body, i, physicsClientId=self.client)
            joints[info[1].decode()] = i
            links[info[12].decode()] = i
        self.tip_link = links[TIP]
        # The arm's seven joints, driven with the torque limits of the URDF.
        self.efforts, self.indices = [], []
        self.names = [f"panda_joint{j}" for j in range(1, 8)]
        for name in self.names:
            i = joints[name]
            self.indices.append(i)
            self.efforts.append(pb.getJointInfo(self.body, i, physicsClientId=self.client)[10])

    def reset(self, theta: np.ndarray) -> None:
        for i, q in zip(self.indices, theta):
            pb.resetJointState(self.body, i, float(q), 0.0, physicsClientId=self.client)
        self.command(theta)

    def measure(self) -> np.ndarray:
        states = pb.getJointStates(self.body, self.indices, physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def tip(self) -> np.ndarray:
        s = pb.getLinkState(
            self.body, self.tip_link, computeForwardKinematics=True, physicsClientId=self.client
        )
        return np.array(s[4])

    def command(self, theta: np.ndarray) -> None:
        pb.setJointMotorControlArray(
            self.body,
            self.indices,
            pb.POSITION_CONTROL,
            targetPositions=[float(q) for q in theta],
            forces=self.efforts,
            physicsClientId=self.client,
        )

    def step(self) -> None:
        pb.stepSimulation(physicsClientId=self.client)

    def close(self) -> None:
        pb.disconnect(self.client)


def circle(center: np.ndarray, t: float) -> np.ndarray:
    """The desired tip position at time t: a circle in a horizontal plane."""
    w = 2.0 * math.pi / PERIOD
    return center + RADIUS * np.array([math.cos(w * t), math.sin(w * t), 0.0])


def run(
    algorithm: str,
    model: str,
    seconds: float,
    gravity: bool = True,
    limits: str = "none",
    start_ramp: float = 0.0,
    noise: float = 0.0,
    seed: int = 0,
) -> Result:
    """One closed loop of `seconds` at 1 kHz; errors measured by pybullet.
    `limits` names an entry of LIMITS; `start_ramp` (s) ramps the path's speed up from rest;
    `noise` (rad) is the standard deviation of seeded Gaussian noise on the measured joints."""
    rng = np.random.default_rng(seed)
    chain = zd.SerialChain.from_urdf(URDF, base="panda_link0", tip=TIP)
    assert chain.joint_names == [f"panda_joint{j}" for j in range(1, 8)]
    tracker = zd.SerialTracker(
        chain, algorithm=algorithm, task="pose", tau=TAU, limits=LIMITS[limits], **MODELS[model]
    )
    panda = Panda(gravity)
    try:
        panda.reset(THETA0)
        start, rotation = chain.forward_kinematics(THETA0)
        center = start - np.array([RADIUS, 0.0, 0.0])
        steps = int(round(seconds / TAU))
        errors = np.empty(steps)
        commands = np.empty((steps, 7))
        limited = 0

        def desired(t: float) -> np.ndarray:
            # The circle, started from rest over `start_ramp` s as a scenario's is.
            return circle(center, zd.start_ramp(t, start_ramp)[0])

        # DIK (and a model with latency) reads the sample lead_steps ahead.
        lead = tracker.lead_steps
        for k in range(steps):
            theta = panda.measure()
            if noise > 0:
                theta = theta + noise * rng.standard_normal(7)
            target = tracker.step(theta, desired((k + lead) * TAU), rotation=rotation)
            commands[k] = target
            limited += tracker.last_step["limited"] or tracker.last_step["bounded"]
            panda.command(target)
            panda.step()
            # The error is measured against the next instant's sample.
            errors[k] = np.linalg.norm(panda.tip() - desired((k + 1) * TAU))
        if not np.all(np.isfinite(errors)):
            raise zd.TrackingError(f"{algorithm} ({model}): the tip error is not finite")
        return Result(
            algorithm,
            model,
            float(errors[steps // 2 :].max()),
            float(errors.max()),
            tracker.servo_gain,
            limited,
            peak_ratios(np.vstack([THETA0, commands])),
        )
    finally:
        panda.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=8.0, help="run length (s)")
    parser.add_argument("--no-gravity", action="store_true", help="switch gravity off")
    parser.add_argument(
        "--limits", choices=list(LIMITS), default="none", help="limits on the sent commands"
    )
    parser.add_argument(
        "--start-ramp", type=float, default=0.0, help="seconds over which the path starts from rest"
    )
    parser.add_argument(
        "--noise", type=float, default=0.0, help="measurement noise sigma on the joints (rad)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the measurement noise")
    args = parser.parse_args()
    if not args.noise >= 0:
        parser.error(f"--noise: must be at least 0, got {args.noise}")
    try:
        zd.start_ramp(0.0, args.start_ramp)
    except ValueError as e:
        parser.error(f"--start-ramp: {e}")
    print(
        f"Panda (pybullet {URDF}), 5 cm circle, pose task, tau = 1 ms, {args.seconds} s, "
        f"limits {args.limits}, start ramp {args.start_ramp} s, noise {args.noise} rad"
    )
    print(
        f"{'algorithm':<10} {'model':<20} {'MSSTE (m)':>12} {'max (m)':>12} {'gain':>8} "
        f"{'limited':>8}  verdict"
    )
    for model in MODELS:
        for algorithm in ["NI", "DIK", "ZD-I", "ZD-III"]:
            try:
                r = run(
                    algorithm,
                    model,
                    args.seconds,
                    gravity=not args.no_gravity,
                    limits=args.limits,
                    start_ramp=args.start_ramp,
                    noise=args.noise,
                    seed=args.seed,
                )
            except zd.TrackingError as e:
                # The tracker's watch ended a loop that ran away.
                print(f"{algorithm:<10} {model:<20} FAILED: {e}")
                continue
            gain = "" if r.final_gain is None else f"{r.final_gain:.4f}"
            verdict = "tracked" if r.tracked else "FAILED"
            print(
                f"{r.algorithm:<10} {r.model:<20} {r.msste:>12.3e} {r.max_error:>12.3e} {gain:>8} "
                f"{r.limited:>8}  {verdict}"
            )


if __name__ == "__main__":
    main()

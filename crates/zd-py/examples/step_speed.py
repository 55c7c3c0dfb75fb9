"""Cost of one ``SerialTracker.step`` called from Python, beside the Rust
figure of ``zd bench`` for the same tracker (docs/python.md).

Run:  python crates/zd-py/examples/step_speed.py [--zd target/release/zd]

The Python figure is the whole call: reading the numpy arrays, the update,
the new numpy array it returns. The loop feeds each step's output back as
the next measurement and tracks a 5 cm circle, as a real loop does.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import time
from pathlib import Path

import numpy as np

import zd

REPO = Path(__file__).resolve().parents[3]
PANDA = REPO / "crates" / "zd-kinematics" / "robots" / "panda.urdf"
THETA0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def python_us_per_step(task: str, steps: int = 20000, repeats: int = 5) -> float:
    """The median over `repeats` of the mean µs per step over `steps` steps."""
    chain = zd.SerialChain.from_urdf(PANDA, tip="panda_hand_tcp")
    start, rotation = chain.forward_kinematics(THETA0)
    center = start - np.array([0.05, 0.0, 0.0])
    w = 2.0 * math.pi / 4.0
    # The desired samples, made before the clock starts.
    targets = [center + 0.05 * np.array([math.cos(w * k * 1e-3), math.sin(w * k * 1e-3), 0.0]) for k in range(steps)]
    rot = rotation if task == "pose" else None
    means = []
    for _ in range(repeats):
        tracker = zd.SerialTracker(chain, algorithm="ZD-III", task=task, tau=1e-3)
        theta = THETA0.copy()
        t0 = time.perf_counter()
        for target in targets:
            theta = tracker.step(theta, target, rotation=rot)
        means.append((time.perf_counter() - t0) / steps * 1e6)
    return float(np.median(means))


def rust_us_per_step(zd_bin: Path, task: str) -> float:
    """`zd bench`'s mean µs per update for the same arm, task and algorithm."""
    out = subprocess.run(
        [str(zd_bin), "bench", "--urdf", str(PANDA), "--tip", "panda_hand_tcp", "--task", task,
         "--q0", ",".join(map(str, THETA0)), "--json"],
        check=True, capture_output=True, text=True,
    )
    doc = json.loads(out.stdout)
    return doc["mean_ns"] * 1e-3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--zd", type=Path, default=REPO / "target" / "release" / "zd", help="the zd binary")
    args = parser.parse_args()
    for task in ["position", "pose"]:
        py = python_us_per_step(task)
        rust = rust_us_per_step(args.zd, task) if args.zd.exists() else float("nan")
        print(f"Panda {task:<8} ZD-III: {py:6.2f} us per step from Python, {rust:6.2f} us in Rust (zd bench)")


if __name__ == "__main__":
    main()

"""Writes scenarios/sweeps/urdf-collection.toml: the sweep over the URDF
collection (docs/sweeps.md, "The URDF collection").

The chains: every .urdf file of example-robot-data and pybullet_data (a
file whose bytes another has is taken once), in each the first leaf (in
the file's order of links) whose chain from the root has three or more
movable joints. Each tracks a circle (position task, from the middle of
its joint ranges) whose radius is 2 % of its reach, the farthest its tip
came from the base over 64 seeded random configurations within the joint
limits ([-pi, pi] for an unlimited joint).

    pip install example-robot-data pybullet
    python crates/zd-py/examples/collection_sweep.py > scenarios/sweeps/urdf-collection.toml
"""
import glob
import hashlib
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pybullet_data
import zd

ROOTS = {
    # The variable the sweep file reads each collection's folder from.
    "ZD_EXAMPLE_ROBOT_DATA": os.path.join(
        sys.prefix, "lib", f"python{sys.version_info.major}.{sys.version_info.minor}",
        "site-packages", "cmeel.prefix", "share", "example-robot-data",
    ),
    "ZD_PYBULLET_DATA": pybullet_data.getDataPath(),
}


def leaves(path):
    """The file's leaf links, in its order of links."""
    root = ET.parse(path).getroot()
    links = [l.get("name") for l in root.findall("link")]
    children = {j.find("child").get("link") for j in root.findall("joint") if j.find("child") is not None}
    parents = {j.find("parent").get("link") for j in root.findall("joint") if j.find("parent") is not None}
    return [l for l in links if l in children and l not in parents]


def reach(chain, rng):
    lo, hi = chain.limits
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    return max(np.linalg.norm(chain.forward_kinematics(rng.uniform(lo, hi))[0]) for _ in range(64))


def chains():
    seen = set()
    for var, root in ROOTS.items():
        for path in sorted(glob.glob(os.path.join(root, "**", "*.urdf"), recursive=True)):
            digest = hashlib.sha256(open(path, "rb").read()).hexdigest()
            if digest in seen:
                continue
            seen.add(digest)
            try:
                tips = leaves(path)
            except ET.ParseError:
                continue
            for tip in tips:
                try:
                    chain = zd.SerialChain.from_urdf(path, tip=tip)
                except ValueError:
                    continue
                if chain.dof >= 3:
                    yield var, os.path.relpath(path, root), chain
                    break


def main():
    rng = np.random.default_rng(0)
    print("# The sweep over the URDF collection (docs/sweeps.md, \"The URDF collection\"):")
    print("# 80 chains of example-robot-data and pybullet_data, NI, DIK and ZD-III on a")
    print("# circle of 2 % of each chain's reach. The two folders come from the environment:")
    print("#   export ZD_EXAMPLE_ROBOT_DATA=.../site-packages/cmeel.prefix/share/example-robot-data")
    print('#   export ZD_PYBULLET_DATA="$(python -c "import pybullet_data; print(pybullet_data.getDataPath())")"')
    print("#   zd sweep scenarios/sweeps/urdf-collection.toml --out collection.csv [--shard i/N]")
    print("# Made by crates/zd-py/examples/collection_sweep.py.")
    print('task = "position"\nduration = 4.0\nh = 0.1')
    print('algorithms = ["NI", "DIK", "ZD-III"]\nderivative = "known"\n')
    print('[path]\nkind = "circle"\nperiod = 4.0\n')
    print('[grid]\ntau = [0.004, 0.002, 0.001]\n')
    for n, (var, rel, chain) in enumerate(chains()):
        radius = 0.02 * reach(chain, rng)
        print("[[robots]]")
        print(f'name = "{rel[:-len(".urdf")]}:{chain.tip_link}"')
        print(f'urdf = "${{{var}}}/{rel}"')
        print(f'base = "{chain.base_link}"\ntip = "{chain.tip_link}"')
        print(f'"path.radius" = {radius:.6g}   # {chain.dof} joints\n')


if __name__ == "__main__":
    main()

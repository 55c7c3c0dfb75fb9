"""Distances of primitive pairs from coal (the collision library under
Pinocchio) and from MuJoCo's mj_geomDistance: the references
tests/references.rs checks zd-collision's (parry3d's) against.

Regenerate with the packages `coal`, `mujoco` and `numpy` installed:

    python crates/zd-collision/tests/references/make_references.py

It writes pairs.json beside this file. Shapes are in URDF's words (a
cylinder and a capsule along their z axis, `length` the cylinder's full
length), poses as URDF's xyz and rpy.
"""

import json
import math
import pathlib

import coal
import mujoco
import numpy as np

HERE = pathlib.Path(__file__).parent


def rotation(rpy):
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def coal_shape(s):
    kind = s["shape"]
    if kind == "box":
        return coal.Box(*s["size"])
    if kind == "sphere":
        return coal.Sphere(s["radius"])
    if kind == "cylinder":
        return coal.Cylinder(s["radius"], s["length"])
    if kind == "capsule":
        return coal.Capsule(s["radius"], s["length"])
    raise ValueError(kind)


def coal_distance(a, pa, b, pb):
    ta = coal.Transform3s(rotation(pa["rpy"]), np.array(pa["xyz"], dtype=float))
    tb = coal.Transform3s(rotation(pb["rpy"]), np.array(pb["xyz"], dtype=float))
    request = coal.DistanceRequest()
    request.gjk_tolerance = 1e-12
    request.epa_tolerance = 1e-12
    request.enable_signed_distance = True
    result = coal.DistanceResult()
    d = coal.distance(coal_shape(a), ta, coal_shape(b), tb, request, result)
    return d, list(result.getNearestPoint1()), list(result.getNearestPoint2())


MJ_TYPES = {"box": "box", "sphere": "sphere", "cylinder": "cylinder", "capsule": "capsule"}


def mj_size(s):
    kind = s["shape"]
    if kind == "box":
        return " ".join(str(v / 2) for v in s["size"])
    if kind == "sphere":
        return str(s["radius"])
    return f'{s["radius"]} {s["length"] / 2}'


def mujoco_distance(a, pa, b, pb):
    geoms = ""
    for s, p in ((a, pa), (b, pb)):
        euler = " ".join(str(v) for v in p["rpy"])
        pos = " ".join(str(v) for v in p["xyz"])
        geoms += f'<geom type="{MJ_TYPES[s["shape"]]}" size="{mj_size(s)}" pos="{pos}" euler="{euler}"/>'
    xml = f'<mujoco><compiler angle="radian" eulerseq="XYZ"/><worldbody>{geoms}</worldbody></mujoco>'
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    fromto = np.zeros(6)
    d = mujoco.mj_geomDistance(model, data, 0, 1, 10.0, fromto)
    return d, list(fromto[:3]), list(fromto[3:])


SHAPES = [
    {"shape": "box", "size": [0.2, 0.1, 0.3]},
    {"shape": "sphere", "radius": 0.05},
    {"shape": "capsule", "radius": 0.04, "length": 0.3},
    {"shape": "cylinder", "radius": 0.06, "length": 0.25},
]

POSES = [
    ({"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]}, {"xyz": [0.31, 0.05, 0.02], "rpy": [0.3, -0.2, 0.5]}),
    ({"xyz": [0.1, -0.2, 0.3], "rpy": [0.5, 0.1, -0.4]}, {"xyz": [0.2, 0.15, 0.45], "rpy": [-0.6, 0.7, 0.2]}),
    ({"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]}, {"xyz": [0.0, 0.0, 0.5], "rpy": [1.2, 0.0, 0.0]}),
    # Overlapping: the signed distance is minus the penetration depth.
    ({"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]}, {"xyz": [0.12, 0.03, 0.05], "rpy": [0.1, 0.2, 0.3]}),
]


def main():
    cases = []
    for i, a in enumerate(SHAPES):
        for b in SHAPES[i:]:
            for pa, pb in POSES:
                d, p1, p2 = coal_distance(a, pa, b, pb)
                md, m1, m2 = mujoco_distance(a, pa, b, pb)
                cases.append(
                    {
                        "a": a, "pose_a": pa, "b": b, "pose_b": pb,
                        "coal": {"distance": d, "point_a": p1, "point_b": p2},
                        "mujoco": {"distance": md, "point_a": m1, "point_b": m2},
                    }
                )
    (HERE / "pairs.json").write_text(json.dumps({"cases": cases}, indent=1) + "\n")
    print(f"{len(cases)} pairs written")


if __name__ == "__main__":
    main()

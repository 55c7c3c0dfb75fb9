"""The Panda in pybullet (position servos with the URDF's torque limits: the
plant lags the command) tracking a 5 cm circle past a box, with and without
zd's collision constraints; the true distance from pybullet's
getClosestPoints (docs/collision.md, "What is not built yet").

    python pybullet_collision.py [MODEL] [ALGORITHM] [OFFSET]

MODEL is a key of pybullet_panda.MODELS ("servo known" by default),
OFFSET (m) moves the box's face beyond the circle's far point."""
import os
import sys

import numpy as np
import pybullet as pb
import pybullet_data
import zd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pybullet_panda as pp  # noqa: E402

model = sys.argv[1] if len(sys.argv) > 1 else "servo known"
alg = sys.argv[2] if len(sys.argv) > 2 else "ZD-III"
offset = float(sys.argv[3]) if len(sys.argv) > 3 else 0.0
chain = zd.SerialChain.from_urdf(pp.URDF, base="panda_link0", tip=pp.TIP)
start, rot = chain.forward_kinematics(pp.THETA0)
center = start - np.array([pp.RADIUS, 0, 0])
# box: edge 6 cm, its near face `offset` m beyond the circle's far point (x = center - R)
far = center - np.array([pp.RADIUS, 0, 0])
half = 0.03
box_c = far - np.array([half + offset, 0, 0])
def tracker(coll):
    kw = dict(pp.MODELS[model])
    if coll:
        kw["collision"] = {"self": False, "package_path": [pybullet_data.getDataPath() + "/franka_panda"]}
        kw["obstacles"] = [zd.Obstacle("box", name="box", size=[2*half]*3, xyz=box_c.tolist())]
    return zd.SerialTracker(chain, algorithm=alg, task="position", tau=pp.TAU, **kw)
def run(coll):
    t = tracker(coll)
    panda = pp.Panda(True)
    vis = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[half]*3, physicsClientId=panda.client)
    box = pb.createMultiBody(0, vis, basePosition=box_c.tolist(), physicsClientId=panda.client)
    # no physical contact: the box only measures (collision filter off with the arm)
    for l in range(-1, pb.getNumJoints(panda.body, physicsClientId=panda.client)):
        pb.setCollisionFilterPair(panda.body, box, l, -1, 0, physicsClientId=panda.client)
    panda.reset(pp.THETA0)
    mind, errs, st = 1e9, [], {}
    steps = int(pp.PERIOD / pp.TAU)
    for k in range(steps):
        th = panda.measure()
        p = pp.circle(center, k * pp.TAU)
        cmd = t.step(th, p)
        s = t.last_step["status"]; st[s] = st.get(s, 0) + 1
        panda.command(cmd); panda.step()
        cps = pb.getClosestPoints(panda.body, box, 0.2, physicsClientId=panda.client)
        if cps: mind = min(mind, min(c[8] for c in cps))
        errs.append(np.linalg.norm(panda.tip() - pp.circle(center, (k + 1) * pp.TAU)))
    panda.close()
    return mind, max(errs[steps // 10:]), st, t.stats if coll else None
for coll in (False, True):
    mind, e, st, stats = run(coll)
    print(f"{model} {alg} offset {offset} collision={coll}: pybullet min distance {mind*1e3:.3f} mm, max err {e:.2e} m, {st}")
    if stats: print("   zd stats min_distance", stats["min_distance"], "collision_steps", stats["collision_steps"], "avoiding", stats["avoiding_steps"])

#!/usr/bin/env python3
"""Mesh self-collision verdicts of the Franka Panda from coal (via pinocchio), for the sphere model's test.

For 2000 random in-limit arm configurations (fingers at 0.01 m, as the sphere model assumes), every link
pair the SRDF leaves enabled is tested on example-robot-data's collision meshes (as convex hulls, so coal's
GJK/EPA reports penetration depth). Writes crates/mpao-check/tests/fixtures/panda_self_collision_coal.json:
per configuration, whether any pair collides and the deepest penetration (m).

Setup: python3 -m venv .venv && .venv/bin/pip install pin==4.1.0 example-robot-data==6.0.0
Run:   .venv/bin/python tools/make_self_collision_fixture.py
"""
import json
import pathlib
import sys

import coal
import numpy as np
import pinocchio as pin

SEED = 20261214
N = 2000
FINGER = 0.01


def share_dir() -> pathlib.Path:
    for base in map(pathlib.Path, sys.path):
        cand = base / "cmeel.prefix/share"
        if (cand / "example-robot-data/robots/panda_description/urdf/panda.urdf").exists():
            return cand
    raise SystemExit("example-robot-data not found: pip install example-robot-data")


def main() -> None:
    share = share_dir()
    robot_dir = share / "example-robot-data/robots/panda_description"
    urdf = str(robot_dir / "urdf/panda.urdf")
    model = pin.buildModelFromUrdf(urdf)
    geom = pin.buildGeomFromUrdf(model, urdf, pin.COLLISION, package_dirs=[str(share)])
    for g in geom.geometryObjects:
        if isinstance(g.geometry, coal.BVHModelBase):
            g.geometry.buildConvexRepresentation(False)
            g.geometry = g.geometry.convex
    geom.addAllCollisionPairs()
    pin.removeCollisionPairs(model, geom, str(robot_dir / "srdf/panda.srdf"))
    data = model.createData()
    gdata = pin.GeometryData(geom)
    for req in gdata.collisionRequests:
        req.enable_contact = True
    arm = [model.getJointId(f"panda_joint{i}") for i in range(1, 8)]
    idx = [model.joints[j].idx_q for j in arm]
    lo, hi = model.lowerPositionLimit[idx], model.upperPositionLimit[idx]
    rng = np.random.default_rng(SEED)
    samples = []
    pair_names = sorted({
        tuple(sorted((geom.geometryObjects[p.first].name.rsplit("_", 1)[0], geom.geometryObjects[p.second].name.rsplit("_", 1)[0])))
        for p in geom.collisionPairs
    })
    for _ in range(N):
        q = pin.neutral(model)
        q[idx] = rng.uniform(lo, hi)
        q[model.joints[model.getJointId("panda_finger_joint1")].idx_q] = FINGER
        q[model.joints[model.getJointId("panda_finger_joint2")].idx_q] = FINGER
        pin.computeCollisions(model, data, geom, gdata, q, False)
        depth = 0.0
        colliding = []
        for k, res in enumerate(gdata.collisionResults):
            if res.isCollision():
                p = geom.collisionPairs[k]
                d = max((c.penetration_depth for c in res.getContacts()), default=0.0)
                depth = max(depth, abs(d))
                colliding.append([geom.geometryObjects[p.first].name, geom.geometryObjects[p.second].name])
        samples.append({"q": q[idx].tolist(), "collides": bool(colliding), "max_penetration_m": depth, "pairs": colliding})
    out = {
        "generator": "tools/make_self_collision_fixture.py",
        "pinocchio_version": pin.__version__,
        "finger_opening_m": FINGER,
        "enabled_pairs": [list(p) for p in pair_names],
        "samples": samples,
    }
    path = pathlib.Path(__file__).resolve().parents[1] / "crates/mpao-check/tests/fixtures/panda_self_collision_coal.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, separators=(",", ":")) + "\n")
    n = sum(s["collides"] for s in samples)
    print(f"wrote {len(samples)} configurations ({n} in self-collision) to {path}")
    print("enabled pairs:", pair_names)


if __name__ == "__main__":
    main()

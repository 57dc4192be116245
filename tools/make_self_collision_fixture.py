#!/usr/bin/env python3
"""Self-collision verdicts of the UR5's exact collision meshes on random configurations, from an
independent checker (pinocchio's URDF parser and FK with coal's mesh distances), for the pairs
robots/ur5/mpao/robot.json checks. crates/mpao-check/tests/robot_self_collision.rs compares the
sphere model's verdicts with it.

    python3 -m venv /tmp/pinvenv && /tmp/pinvenv/bin/pip install pin==4.1.0 numpy
    /tmp/pinvenv/bin/python tools/make_self_collision_fixture.py
"""
import json
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parent.parent
ROBOT = ROOT / "robots" / "ur5"
OUT = ROOT / "crates" / "mpao-check" / "tests" / "fixtures" / "ur5_self_collision.json"
CONFIGURATIONS = 400


def main() -> None:
    description = json.loads((ROBOT / "mpao" / "robot.json").read_text())
    urdf = str(ROBOT / "ur5_gripper.urdf")
    model, collision = pin.buildModelsFromUrdf(urdf, package_dirs=[str(ROBOT)])[:2]
    link_of = {}
    for i, g in enumerate(collision.geometryObjects):
        link_of.setdefault(model.frames[g.parentFrame].name, []).append(i)
    pairs = [p for p in description["self_collision_pairs"] if p[0] in link_of and p[1] in link_of]
    for a, b in pairs:
        for i in link_of[a]:
            for j in link_of[b]:
                collision.addCollisionPair(pin.CollisionPair(i, j))
    data, cdata = model.createData(), pin.GeometryData(collision)
    rng = np.random.default_rng(0)
    configs, distances = [], []
    for _ in range(CONFIGURATIONS):
        q = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit)
        pin.computeDistances(model, data, collision, cdata, q)
        per_link_pair = {}
        for k, cp in enumerate(collision.collisionPairs):
            key = (model.frames[collision.geometryObjects[cp.first].parentFrame].name,
                   model.frames[collision.geometryObjects[cp.second].parentFrame].name)
            d = cdata.distanceResults[k].min_distance
            per_link_pair[key] = min(per_link_pair.get(key, np.inf), d)
        configs.append(q.tolist())
        distances.append([per_link_pair[(a, b)] for a, b in pairs])
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps({
        "generator": "tools/make_self_collision_fixture.py (pinocchio " + pin.__version__ + ")",
        "robot_hash_note": "made for robots/ur5/mpao/robot.json",
        "joints": [model.names[j] for j in range(1, model.njoints)],
        "pairs": pairs,
        "configurations": configs,
        "mesh_distance_m": distances,
    }) + "\n")
    hits = sum(d <= 0 for row in distances for d in row)
    print(f"wrote {OUT}: {len(configs)} configurations x {len(pairs)} pairs, {hits} in contact")


if __name__ == "__main__":
    main()

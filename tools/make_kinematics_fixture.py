#!/usr/bin/env python3
"""Reference forward kinematics and Jacobians of the Franka Panda from pinocchio.

Writes crates/mpao-robot/tests/fixtures/panda_pinocchio_fk.json, which the Rust tests read
(they never need Python). The robot is example-robot-data's Panda, an implementation
independent of mpao's built-in URDF and its kinematics code.

Setup (once):  python3 -m venv .venv && .venv/bin/pip install pin==4.1.0 example-robot-data==6.0.0
Run:           .venv/bin/python tools/make_kinematics_fixture.py
"""
import json
import pathlib
import sys

import numpy as np
import pinocchio as pin

SEED = 20261213
N_CONFIGS = 256
FRAMES = ["panda_link1", "panda_link4", "panda_link7", "panda_link8", "panda_hand", "panda_hand_tcp"]


def find_urdf() -> pathlib.Path:
    for base in map(pathlib.Path, sys.path):
        cand = base / "cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf"
        if cand.exists():
            return cand
    raise SystemExit("example-robot-data's panda.urdf not found: pip install example-robot-data")


def main() -> None:
    urdf = find_urdf()
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    arm = [model.getJointId(f"panda_joint{i}") for i in range(1, 8)]
    idx_q = [model.joints[j].idx_q for j in arm]
    idx_v = [model.joints[j].idx_v for j in arm]
    lower = model.lowerPositionLimit[idx_q]
    upper = model.upperPositionLimit[idx_q]
    rng = np.random.default_rng(SEED)
    samples = []
    for _ in range(N_CONFIGS):
        q_arm = rng.uniform(lower, upper)
        q = pin.neutral(model)
        q[idx_q] = q_arm
        pin.forwardKinematics(model, data, q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        frames = {}
        for name in FRAMES:
            fid = model.getFrameId(name)
            placement = data.oMf[fid]
            jac = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:, idx_v]
            frames[name] = {
                "translation": placement.translation.tolist(),
                "rotation": placement.rotation.tolist(),
                "jacobian": jac.tolist(),
            }
        samples.append({"q": q_arm.tolist(), "frames": frames})
    out = {
        "generator": "tools/make_kinematics_fixture.py",
        "pinocchio_version": pin.__version__,
        "urdf": "example-robot-data panda_description/urdf/panda.urdf",
        "jacobian_convention": "rows vx vy vz wx wy wz, LOCAL_WORLD_ALIGNED (base-frame axes, frame origin)",
        "seed": SEED,
        "samples": samples,
    }
    path = pathlib.Path(__file__).resolve().parents[1] / "crates/mpao-robot/tests/fixtures/panda_pinocchio_fk.json"
    path.write_text(json.dumps(out, indent=None, separators=(",", ":")) + "\n")
    print(f"wrote {len(samples)} samples to {path}")


if __name__ == "__main__":
    main()

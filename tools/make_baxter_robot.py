#!/usr/bin/env python3
"""Makes robots/baxter/ from example-robot-data's Baxter (BSD, upstream RethinkRobotics/baxter_common):
its URDF, SRDF and license, unchanged. mpao imports the right arm (right_arm_mount -> right_gripper),
whose collision geometry is cylinders; the torso, head and left arm hang above the arm's mount and are
not carried by that chain, so their COLLADA meshes are never read and are not copied.

    python3 -m venv /tmp/erd-venv && /tmp/erd-venv/bin/pip download --no-deps \
        example-robot-data==6.0.0 -d /tmp/erd
    python3 tools/make_baxter_robot.py /tmp/erd/example_robot_data-6.0.0-0-py3-none-any.whl

then `mpao robot import` (see robots/README.md) writes robots/baxter/mpao/.
"""
import sys
import zipfile
from pathlib import Path

PREFIX = "cmeel.prefix/share/example-robot-data/robots/baxter_description/"
OUT = Path(__file__).resolve().parent.parent / "robots" / "baxter"
FILES = {"urdf/baxter.urdf": "baxter.urdf", "srdf/baxter_manipulation.srdf": "baxter.srdf",
         "LICENSE": "LICENSE"}


def main(wheel: str) -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(wheel) as z:
        for source, name in FILES.items():
            (OUT / name).write_bytes(z.read(PREFIX + source))
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main(sys.argv[1])

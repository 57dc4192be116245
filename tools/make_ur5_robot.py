#!/usr/bin/env python3
"""Makes robots/ur5/ from example-robot-data's UR5 with its gripper (BSD, upstream
ros-industrial/universal_robot): the URDF with mesh paths made relative, a `tcp` link between the
gripper's fingertips in mpao's grasp-frame convention (z out of the flange, y the fingers' closing
direction), and the collision STL meshes as shipped.

    python3 -m venv /tmp/erd-venv && /tmp/erd-venv/bin/pip download --no-deps \
        example-robot-data==6.0.0 -d /tmp/erd
    python3 tools/make_ur5_robot.py /tmp/erd/example_robot_data-6.0.0-0-py3-none-any.whl

then `mpao robot import` (see robots/ur5/README.md) writes robots/ur5/mpao/.
"""
import re
import sys
import zipfile
from pathlib import Path

PREFIX = "cmeel.prefix/share/example-robot-data/robots/ur_description/"
OUT = Path(__file__).resolve().parent.parent / "robots" / "ur5"
# The gripper's fingers span z 0.01-0.06 m above tool0 and close along tool0's x: the TCP sits
# between the fingertips' middles, turned -90 degrees about z so that its y is that closing axis.
TCP = """
  <link name="tcp"/>
  <joint name="tool0-tcp_fixed_joint" type="fixed">
    <origin rpy="0 0 -1.5707963267948966" xyz="0 0 0.045"/>
    <parent link="tool0"/>
    <child link="tcp"/>
  </joint>
"""


def main(wheel: str) -> None:
    with zipfile.ZipFile(wheel) as z:
        urdf = z.read(PREFIX + "urdf/ur5_gripper.urdf").decode()
        (OUT / "meshes").mkdir(parents=True, exist_ok=True)
        for name in re.findall(r'meshes/ur5/collision/(\w+\.stl)', urdf):
            (OUT / "meshes" / name).write_bytes(z.read(PREFIX + "meshes/ur5/collision/" + name))
        (OUT / "ur5_gripper.srdf").write_bytes(z.read(PREFIX + "srdf/ur5_gripper.srdf"))
    # Visual meshes are COLLADA and not needed: mpao draws robots other than the Panda as spheres.
    urdf = re.sub(r"\s*<visual>\s*<geometry>\s*<mesh[^>]*\.dae\"/>\s*</geometry>.*?</visual>", "",
                  urdf, flags=re.S)
    urdf = urdf.replace(
        "package://example-robot-data/robots/ur_description/meshes/ur5/collision/", "meshes/")
    urdf = urdf.replace("</robot>", TCP + "</robot>")
    (OUT / "ur5_gripper.urdf").write_text(urdf)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main(sys.argv[1])

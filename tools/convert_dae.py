#!/usr/bin/env python3
"""Converts COLLADA (.dae) meshes to binary STL, which `mpao robot import` reads (it does not read
COLLADA). Units are taken from the file (trimesh applies its <unit> scale); the mesh's node
transforms are baked in.

    python3 -m venv /tmp/meshvenv && /tmp/meshvenv/bin/pip install trimesh==5.2.5 pycollada==0.9.3
    /tmp/meshvenv/bin/python tools/convert_dae.py meshes/*.dae

writes meshes/NAME.stl beside each NAME.dae; then point the URDF's <mesh filename> at the .stl.
"""
import sys
from pathlib import Path

import trimesh


def main(paths: list[str]) -> None:
    for p in map(Path, paths):
        mesh = trimesh.load(p, file_type="dae", force="mesh")
        out = p.with_suffix(".stl")
        mesh.export(out, file_type="stl")
        print(f"{p} -> {out} ({len(mesh.faces)} triangles)")


if __name__ == "__main__":
    main(sys.argv[1:])

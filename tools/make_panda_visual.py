#!/usr/bin/env python3
"""Make the Franka Panda's simplified visual meshes for the 3D plan viewer.

Reads the Panda's visual meshes (COLLADA, one per link) from the PyPI package example-robot-data
(robots/panda_description, upstream frankaemika/franka_description, Apache-2.0), bakes each file's
node transforms, splits every link into its light (white shell) and dark (joint rings, grey parts)
surfaces, decimates each with fast-simplification and writes them as one small glTF binary,
crates/mpao-view/assets/panda_visual.glb: one node per link, named after the link, holding a mesh
in the link's own frame with a primitive per surface group (material "light" or "dark").

The hand carries both fingers at the opening the sphere model uses (FINGER_OPENING per finger, as
tools/fit_panda_spheres.py), placed by the URDF's finger joints (z 0.0584 m; the right finger
turned by pi about z).

Setup: python3 -m venv /tmp/meshvenv && /tmp/meshvenv/bin/pip install trimesh pycollada fast-simplification numpy
       pip download --no-deps example-robot-data==6.0.0 -d /tmp/erd && unzip the wheel into /tmp/erd/x
Run:   /tmp/meshvenv/bin/python tools/make_panda_visual.py /tmp/erd/x/cmeel.prefix/share/example-robot-data/robots/panda_description
"""
import json
import pathlib
import struct
import sys

import fast_simplification
import numpy as np
import trimesh

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUT = ROOT / "crates/mpao-view/assets/panda_visual.glb"
LINKS = [f"link{i}" for i in range(8)] + ["hand"]
FINGER_OPENING = 0.01  # m per finger
FINGER_Z = 0.0584  # m: the finger joints' origin in the hand frame
# Triangles kept per link and surface group (about 1.5k per link: ~25 kB a link in the file).
TARGET_FACES = {"light": 1200, "dark": 400}
COLOURS = {"light": [0.93, 0.93, 0.92, 1.0], "dark": [0.18, 0.18, 0.2, 1.0]}


def groups_of(path, transform=None):
    """The meshes of one COLLADA file, transforms baked, split by brightness."""
    scene = trimesh.load(path, force="scene")
    out = {"light": [], "dark": []}
    for mesh in scene.dump():
        colour = np.asarray(mesh.visual.material.main_color[:3], dtype=float)
        group = "light" if colour.mean() > 128 else "dark"
        if transform is not None:
            mesh.apply_transform(transform)
        out[group].append(mesh)
    return out


def simplified(meshes, target):
    """One merged mesh, decimated to about `target` triangles."""
    mesh = trimesh.util.concatenate(meshes)
    mesh.merge_vertices()
    points = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if len(faces) > target:
        points, faces = fast_simplification.simplify(points, faces, 1.0 - target / len(faces))
    return points.astype(np.float32), faces.astype(np.uint16)


def link_groups(mesh_dir, link):
    groups = groups_of(mesh_dir / f"{link}.dae")
    if link == "hand":
        for side, turn in (("left", 0.0), ("right", np.pi)):
            t = trimesh.transformations.rotation_matrix(turn, [0, 0, 1])
            t[:3, 3] = [0.0, 0.0, FINGER_Z]
            slide = trimesh.transformations.translation_matrix([0.0, FINGER_OPENING, 0.0])
            for g, ms in groups_of(mesh_dir / "finger.dae", t @ slide).items():
                groups[g].extend(ms)
    return groups


def write_glb(links, path):
    """A glTF 2.0 binary: node per link, mesh per node, primitive per surface group."""
    blob = bytearray()
    views, accessors, meshes, nodes = [], [], [], []

    def add(data, target):
        while len(blob) % 4:
            blob.append(0)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
        blob.extend(data)
        return len(views) - 1

    for name, groups in links:
        primitives = []
        for group, (points, faces) in groups.items():
            pv = add(points.tobytes(), 34962)
            accessors.append({
                "bufferView": pv, "componentType": 5126, "count": len(points), "type": "VEC3",
                "min": points.min(axis=0).tolist(), "max": points.max(axis=0).tolist(),
            })
            iv = add(faces.reshape(-1).tobytes(), 34963)
            accessors.append({"bufferView": iv, "componentType": 5123, "count": faces.size, "type": "SCALAR"})
            primitives.append({
                "attributes": {"POSITION": len(accessors) - 2},
                "indices": len(accessors) - 1,
                "material": 0 if group == "light" else 1,
            })
        meshes.append({"name": name, "primitives": primitives})
        nodes.append({"name": name, "mesh": len(meshes) - 1})
    while len(blob) % 4:
        blob.append(0)
    doc = {
        "asset": {"version": "2.0", "generator": "mpao tools/make_panda_visual.py",
                  "copyright": "Franka Emika GmbH, Apache-2.0 (franka_description, via example-robot-data)"},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": [
            {"name": g, "pbrMetallicRoughness": {"baseColorFactor": COLOURS[g], "metallicFactor": 0.0}}
            for g in ("light", "dark")
        ],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob)}],
    }
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(blob), 0x004E4942) + bytes(blob)
    path.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)


def main():
    mesh_dir = pathlib.Path(sys.argv[1]) / "meshes/visual"
    links = []
    for link in LINKS:
        groups = link_groups(mesh_dir, link)
        kept = {g: simplified(ms, TARGET_FACES[g]) for g, ms in groups.items() if ms}
        links.append((f"panda_{link}", kept))
        print(link, {g: len(f) for g, (_, f) in kept.items()})
    write_glb(links, OUT)
    print(f"wrote {OUT} ({OUT.stat().st_size} bytes)")


if __name__ == "__main__":
    main()

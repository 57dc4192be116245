#!/usr/bin/env python3
"""Writes the binary and generated files of the bad-input corpus (crates/mpao-cli/tests/corpus/files/).

The corpus cases (crates/mpao-cli/tests/corpus/*.json) name these files; the Rust test
`crates/mpao-cli/tests/hostile.rs` runs each case against the real binary. Only the Python
standard library is used, so: `python3 tools/make_hostile_corpus.py` (no setup). The output is
deterministic; rerunning it rewrites the same bytes.
"""
import json
import math
import pathlib
import struct
import zlib

OUT = pathlib.Path(__file__).resolve().parent.parent / "crates/mpao-cli/tests/corpus/files"
ROOT = pathlib.Path(__file__).resolve().parent.parent


def png(path, width, height, bit_depth, color_type, rows):
    """A PNG from raw rows (bytes each, without the filter byte)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    raw = b"".join(b"\x00" + r for r in rows)
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def glb(path, gltf, binary):
    """A binary glTF: JSON chunk (space-padded) and BIN chunk (zero-padded)."""
    js = json.dumps(gltf, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    binary += b"\x00" * (-len(binary) % 4)
    body = struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(binary), b"BIN\x00") + binary
    path.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)


def triangle_gltf(nodes, scene_nodes):
    positions = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    return {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": len(positions)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(positions)}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "nodes": nodes,
        "scenes": [{"nodes": scene_nodes}],
        "scene": 0,
    }, positions


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    # A node hierarchy with a cycle: 0 -> 1 -> 0.
    gltf, positions = triangle_gltf([{"mesh": 0, "children": [1]}, {"children": [0]}], [0])
    glb(OUT / "cycle.glb", gltf, positions)
    # 200 nested levels: deeper than any scan's hierarchy.
    nodes = [{"children": [i + 1]} for i in range(199)] + [{"mesh": 0}]
    gltf, positions = triangle_gltf(nodes, [0])
    glb(OUT / "deep.glb", gltf, positions)
    # The fuzz target glb_scans' finding: one byte of deep.glb flipped (byte 138 ^= 1) renames the
    # "accessors" key, so the primitive's POSITION accessor 0 does not exist: gltf-json panicked on it.
    broken = bytearray((OUT / "deep.glb").read_bytes())
    broken[138] ^= 1
    (OUT / "position_accessor_missing.glb").write_bytes(bytes(broken))
    # Depth images of a 32 x 24 camera: 8-bit grey and 8-bit RGB are not millimetres.
    png(OUT / "depth_8bit.png", 32, 24, 8, 0, [bytes([120] * 32)] * 24)
    png(OUT / "depth_rgb.png", 32, 24, 8, 2, [bytes([200, 100, 50] * 32)] * 24)
    # A valid one: a wall 1 m in front of the camera (16-bit millimetres, big-endian in PNG).
    png(OUT / "depth_1m.png", 32, 24, 16, 0, [struct.pack(">32H", *([1000] * 32))] * 24)
    # A model whose weights hold a NaN (a valid header, one f32 tensor).
    values = struct.pack("<4f", 0.5, math.nan, 1.0, -2.0)
    header = json.dumps({"backbone.stem.weight": {"dtype": "F32", "shape": [4], "data_offsets": [0, 16]}},
                        separators=(",", ":")).encode()
    header += b" " * (-len(header) % 8)
    (OUT / "nan_model").mkdir(exist_ok=True)
    (OUT / "nan_model/model.safetensors").write_bytes(struct.pack("<Q", len(header)) + header + values)
    # A detector whose weights hold a NaN, beside a valid detector.json.
    (OUT / "nan_detector").mkdir(exist_ok=True)
    (OUT / "nan_detector/detector.safetensors").write_bytes(struct.pack("<Q", len(header)) + header + values)
    text_files()


def model_json(**config_changes):
    config = {"blocks": [2, 2, 2, 2], "width": 16, "hidden": 512, "head_channels": 64,
              "input_width": 160, "input_height": 120}
    config.update(config_changes)
    return {"format": "mpao-ranknet", "config": config,
            "options": {"epochs": 1, "batch_size": 32, "learning_rate": 0.001, "seed": 0,
                        "listwise_weight": 0.0, "seqik_substeps": 3},
            "metrics": []}


def detector_json(**config_changes):
    config = {"widths": [12, 24, 32, 48], "input_width": 160, "input_height": 120}
    config.update(config_changes)
    return {"format": "mpao-detector", "config": config,
            "options": {"epochs": 1, "batch_size": 16, "learning_rate": 0.002, "seed": 0, "fixed_views": False},
            "world_hash": "corpus", "metrics": []}


def urdf(joint_type, lower, upper, origin="0 0 0.1", extra_link=""):
    return f"""<?xml version="1.0"?>
<robot name="one_joint">
  <link name="base"/>
  <link name="tip"/>{extra_link}
  <joint name="j1" type="{joint_type}">
    <parent link="base"/>
    <child link="tip"/>
    <origin xyz="{origin}" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def text_files():
    ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
    theta = {"arms": [ready] * 10, "provenance": "corpus: ten copies of the ready pose"}
    variants = {
        "nan_model": model_json(),
        "width0_model": model_json(width=0),
        "input0_model": model_json(input_width=0),
        "huge_input_model": model_json(input_width=200000, input_height=150000),
    }
    for name, info in variants.items():
        (OUT / name).mkdir(exist_ok=True)
        (OUT / name / "model.json").write_text(json.dumps(info, indent=1) + "\n")
        (OUT / name / "theta.json").write_text(json.dumps(theta, indent=1) + "\n")
    # An imitation model's model.json (only its format matters: it is named before anything else).
    (OUT / "imitation_model").mkdir(exist_ok=True)
    (OUT / "imitation_model" / "model.json").write_text(json.dumps({"format": "mpao-imitation"}, indent=1) + "\n")
    detectors = {
        "nan_detector": detector_json(),
        "huge_detector": detector_json(widths=[12, 24, 32, 100000]),
        "ranknet_as_detector": dict(detector_json(), format="mpao-ranknet"),
    }
    for name, info in detectors.items():
        (OUT / name).mkdir(exist_ok=True)
        (OUT / name / "detector.json").write_text(json.dumps(info, indent=1) + "\n")
    (OUT / "revolute_4_5.urdf").write_text(urdf("revolute", 4, 5))
    (OUT / "prismatic_4_5.urdf").write_text(urdf("prismatic", 4, 5))
    (OUT / "origin_1e308.urdf").write_text(urdf("revolute", -1, 1, origin="1e308 0 0"))
    (OUT / "disconnected.urdf").write_text(urdf("revolute", -1, 1, extra_link='\n  <link name="floating"/>'))
    full = urdf("revolute", -1, 1)
    (OUT / "truncated.urdf").write_text(full[: len(full) // 2])
    camera = {"width": 32, "height": 24, "fx": 20.0, "fy": 20.0, "cx": 16.0, "cy": 12.0,
              "scene_from_camera": {"translation": [0, 0, 1], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}
    (OUT / "camera_32x24.json").write_text(json.dumps(camera, indent=1) + "\n")
    camera["fx"] = camera["fy"] = 1e-300
    (OUT / "camera_tiny_focal.json").write_text(json.dumps(camera, indent=1) + "\n")
    annotation = {"category": "drawer", "articulation": "prismatic",
                  "face_polygon": [[4, 4], [28, 4], [28, 20], [4, 20]], "handle": [16, 8]}
    (OUT / "annotation.json").write_text(json.dumps(annotation, indent=1) + "\n")
    (OUT / "no_objects.json").write_text("[]\n")
    # A valid ASCII STL without a single facet: with no objects, an empty world.
    (OUT / "empty.stl").write_text("solid empty\nendsolid empty\n")
    # A robot directory whose name would make its Θ file `theta-../../x.json`, and a URDF whose
    # collision mesh is a device that never ends.
    robot = json.loads((ROOT / "robots/baxter/mpao/robot.json").read_text())
    robot["name"] = "../../x"
    (OUT / "robot_dotdot").mkdir(exist_ok=True)
    (OUT / "robot_dotdot" / "robot.json").write_text(json.dumps(robot, indent=1) + "\n")
    (OUT / "robot_dotdot" / "robot.urdf").write_text((ROOT / "robots/baxter/mpao/robot.urdf").read_text())
    (OUT / "arm_3m.urdf").write_text(urdf("revolute", -1, 1, origin="3 0 0.1").replace(
        '<link name="tip"/>',
        '<link name="tip"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>'))
    (OUT / "mesh_dev_zero.urdf").write_text(urdf("revolute", -1, 1).replace(
        '<link name="tip"/>',
        '<link name="tip"><collision><geometry><mesh filename="file:///dev/zero"/></geometry></collision></link>'))
    (OUT / "negative_index.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n")


if __name__ == "__main__":
    main()

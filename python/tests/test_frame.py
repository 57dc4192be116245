"""A camera frame alone, no world: `Model.plan_frame` against `mpao plan --rgbd P --detect D`
without `--world`, and the standard-library client of docs/robot.md against `mpao serve`."""

import json
import pathlib
import struct
import subprocess
import sys
import zlib

import numpy as np
import pytest

import mpao

REPO = pathlib.Path(__file__).resolve().parents[2]
CLIENT = REPO / "examples" / "robot_client.py"


def read_png(path):
    """An 8-bit RGB or 16-bit grey, non-interlaced PNG (what `mpao render` writes) as an array."""
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos : pos + 8])
        chunk = data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", chunk)
        elif kind == b"IDAT":
            idat += chunk
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    assert interlace == 0 and (depth, colour) in ((8, 2), (16, 0)), (path, depth, colour)
    channels, size = (3, 1) if colour == 2 else (1, 2)
    bpp = channels * size
    stride = width * bpp
    raw = zlib.decompress(idat)
    rows, prev = [], bytearray(stride)
    for r in range(height):
        kind, line = raw[r * (stride + 1)], bytearray(raw[r * (stride + 1) + 1 : (r + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], (prev[i - bpp] if i >= bpp else 0)
            if kind == 1:
                line[i] = (line[i] + a) & 0xFF
            elif kind == 2:
                line[i] = (line[i] + b) & 0xFF
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 0xFF
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 0xFF
        rows.append(bytes(line))
        prev = line
    buf = b"".join(rows)
    if colour == 2:
        return np.frombuffer(buf, dtype=np.uint8).reshape(height, width, 3)
    return np.frombuffer(buf, dtype=">u2").astype(np.uint16).reshape(height, width)


@pytest.fixture(scope="module")
def frames(cli, tmp_path_factory):
    """Frames of test-split drawers and doors of the `paper` world (ids removed: a camera has none)."""
    root = tmp_path_factory.mktemp("frames")
    world = root / "paper"
    cli(["world", "generate", "--preset", "paper", "--seed", "0", "--out", str(world)])
    picked = []
    for scene in sorted((world / "scenes").iterdir()):
        s = json.loads((scene / "scene.json").read_text())
        if s["split"] == "test":
            picked += [o["id"] for o in s["objects"] if o["articulation"] in ("prismatic", "vertical_hinge")]
    out = []
    for object_id in picked[:: max(1, len(picked) // 6)][:6]:
        cli(["render", "--world", str(world), "--object", object_id, "--views", "1", "--out", str(root)])
        prefix = root / f"{object_id}_view0"
        (root / f"{object_id}_view0_ids.png").unlink()
        out.append(prefix)
    return out


def cli_plan(mpao_bin, prefix):
    """`mpao plan --rgbd PREFIX --detect geometric --json`, or None when nothing is detected."""
    run = subprocess.run(
        [str(mpao_bin), "plan", "--rgbd", str(prefix), "--detect", "geometric", "--json"],
        capture_output=True,
        text=True,
        check=False,
    )
    if run.returncode != 0:
        assert "detecting the target" in run.stderr, run.stderr
        return None
    return json.loads(run.stdout)


def test_plan_frame_plans_as_the_cli_without_a_world(mpao_bin, frames):
    model = mpao.Model.load()
    compared = 0
    for prefix in frames:
        cli = cli_plan(mpao_bin, prefix)
        camera = json.loads(pathlib.Path(f"{prefix}_camera.json").read_text())
        rgb, depth = read_png(f"{prefix}_rgb.png"), read_png(f"{prefix}_depth.png")
        if cli is None:
            with pytest.raises(mpao.QueryError, match="detecting the target"):
                model.plan_frame(rgb, depth, camera)
            continue
        py = model.plan_frame(rgb, depth, camera)
        assert py["frame"] == "camera floor frame"
        for key in ("found", "tries", "examined", "candidate_index", "base", "arm", "detection"):
            assert py[key] == cli[key], (prefix, key)
        assert np.array_equal(py["trajectory"], np.array(cli["trajectory"]).reshape(py["trajectory"].shape))
        compared += 1
    assert compared >= 3, f"only {compared} frames detected"


def test_plan_frame_refuses_images_that_disagree_with_the_camera(frames):
    model = mpao.Model.load()
    prefix = frames[0]
    camera = json.loads(pathlib.Path(f"{prefix}_camera.json").read_text())
    rgb, depth = read_png(f"{prefix}_rgb.png"), read_png(f"{prefix}_depth.png")
    with pytest.raises(ValueError, match="but the camera says 320 × 240"):
        model.plan_frame(rgb[:, :100], depth[:, :100], camera)
    with pytest.raises(ValueError, match="camera: not a camera file's fields"):
        model.plan_frame(rgb, depth, {"width": 320})
    with pytest.raises(mpao.QueryError, match="outside the 320 × 240 image"):
        model.plan_frame(rgb, depth, camera, pixel=(400, 3))


def test_the_standard_library_client_of_docs_robot_md_gets_the_cli_plan_from_the_service(mpao_bin, frames):
    doc = (REPO / "docs" / "robot.md").read_text()
    assert CLIENT.read_text().strip() in doc, "docs/robot.md must show examples/robot_client.py as it is"
    server = subprocess.Popen(
        [str(mpao_bin), "serve", "--port", "0", "--workers", "1"], stdout=subprocess.PIPE, text=True
    )
    try:
        line = server.stdout.readline()
        url = "http://" + line.split("http://")[1].split(" ")[0]
        for prefix in frames:
            cli = cli_plan(mpao_bin, prefix)
            if cli is None:
                continue
            run = subprocess.run(
                [sys.executable, str(CLIENT), str(prefix), url], capture_output=True, text=True, check=True
            )
            served = json.loads(run.stdout)
            for key in ("found", "candidate_index", "base", "arm", "trajectory", "detection"):
                assert served[key] == cli[key], (prefix, key)
            return
        pytest.fail("no frame was detected")
    finally:
        server.terminate()
        assert server.wait(timeout=30) == 0

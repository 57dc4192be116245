#!/usr/bin/env python3
"""Fit the Franka Panda sphere model to its collision meshes.

Reads crates/mpao-check/assets/panda_collision/*.stl (example-robot-data's collision meshes) and the
finger collision boxes of its URDF, and writes crates/mpao-check/assets/panda_spheres.json.

Per link: sample the mesh surface (vertices + area-weighted points), cluster the samples with k-means
seeded along the principal axis, and give each cluster its minimal enclosing ball shrunk by 7.5 mm, so
no surface point is more than 1 cm outside the union (the Rust test re-checks this on the meshes).
Every k up to K_MAX is tried, with plain and axis-stretched clustering; the smallest k whose union/mesh volume ratio is within 3% of the best
ratio found wins (fewer spheres, nearly as tight).

Setup: python3 -m venv .venv && .venv/bin/pip install numpy
Run:   .venv/bin/python tools/fit_panda_spheres.py
"""
import json
import math
import pathlib
import struct

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
ASSETS = ROOT / "crates/mpao-check/assets"
MESHES = ASSETS / "panda_collision"
SEED = 7
COVER_TOLERANCE = 0.01  # m: allowed distance of a surface point outside the spheres
SHRINK = 0.0075  # m: radius reduction from the enclosing ball (2.5 mm margin under the tolerance)
K_MAX = 10
FINGER_OPENING = 0.01  # m per finger: the gripper closed on a ~2 cm handle

# Finger collision boxes from example-robot-data's panda.urdf: (xyz, roll, size) in the finger frame.
FINGER_BOXES = [
    ((0, 18.5e-3, 11e-3), 0.0, (22e-3, 15e-3, 20e-3)),
    ((0, 6.8e-3, 2.2e-3), 0.0, (22e-3, 8.8e-3, 3.8e-3)),
    ((0, 15.9e-3, 28.35e-3), math.pi / 6, (17.5e-3, 7e-3, 23.5e-3)),
    ((0, 7.58e-3, 45.25e-3), 0.0, (17.5e-3, 15.2e-3, 18.5e-3)),
]


def read_stl(path):
    data = path.read_bytes()
    (n,) = struct.unpack_from("<I", data, 80)
    tris = np.frombuffer(data, dtype=np.dtype([("n", "<3f4"), ("v", "<9f4"), ("a", "<u2")]), count=n, offset=84)
    return tris["v"].reshape(n, 3, 3).astype(np.float64)


def box_triangles(center, roll, size):
    hx, hy, hz = (s / 2 for s in size)
    corners = np.array([[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    c, s = math.cos(roll), math.sin(roll)
    rot = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    corners = corners @ rot.T + np.array(center)
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = []
    for a, b, cc, d in faces:
        tris.append(corners[[a, b, cc]])
        tris.append(corners[[a, cc, d]])
    return np.array(tris)


def surface_samples(tris, rng, n=4000):
    v0, v1, v2 = tris[:, 0], tris[:, 1], tris[:, 2]
    area = 0.5 * np.linalg.norm(np.cross(v1 - v0, v2 - v0), axis=1)
    idx = rng.choice(len(tris), size=n, p=area / area.sum())
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    pts = v0[idx] + u[:, None] * (v1[idx] - v0[idx]) + v[:, None] * (v2[idx] - v0[idx])
    return np.vstack([tris.reshape(-1, 3), pts])


def mesh_volume(tris):
    return abs(np.einsum("ij,ij->i", tris[:, 0], np.cross(tris[:, 1], tris[:, 2])).sum()) / 6.0


def enclosing_ball(points, iters=400):
    c = points.mean(axis=0)
    for i in range(1, iters + 1):
        far = points[np.argmax(np.linalg.norm(points - c, axis=1))]
        c = c + (far - c) / (i + 1)
    return c, np.linalg.norm(points - c, axis=1).max()


def kmeans(points, k, rng, iters=60, axis_weight=1.0):
    centered = points - points.mean(axis=0)
    basis = np.linalg.svd(centered, full_matrices=False)[2]
    axis = basis[0]
    order = np.argsort(centered @ axis)
    # Stretching the principal axis makes clusters slabs across the link (spheres centred on its
    # axis, tight on cylinders); weight 1 is plain k-means (better on boxy links).
    points = (centered @ basis.T) * np.array([axis_weight, 1.0, 1.0])
    centers = np.array([points[order[int((i + 0.5) * len(points) / k)]] for i in range(k)])
    for _ in range(iters):
        labels = np.argmin(((points[:, None, :] - centers[None]) ** 2).sum(-1), axis=1)
        new = np.array([points[labels == j].mean(axis=0) if np.any(labels == j) else centers[j] for j in range(k)])
        if np.allclose(new, centers):
            break
        centers = new
    return labels


def union_volume(spheres, rng, n=60000):
    lo = (spheres[:, :3] - spheres[:, 3:]).min(axis=0)
    hi = (spheres[:, :3] + spheres[:, 3:]).max(axis=0)
    pts = lo + rng.random((n, 3)) * (hi - lo)
    inside = np.zeros(n, dtype=bool)
    for s in spheres:
        inside |= np.linalg.norm(pts - s[:3], axis=1) <= s[3]
    return inside.mean() * np.prod(hi - lo)


def fit(tris, rng):
    pts = surface_samples(tris, rng)
    volume = mesh_volume(tris)
    fits = []
    for k, weight in [(k, w) for k in range(1, K_MAX + 1) for w in (1.0, 3.0, 10.0)]:
        labels = kmeans(pts, k, rng, axis_weight=weight)
        spheres = []
        for j in range(k):
            cluster = pts[labels == j]
            if len(cluster) == 0:
                continue
            c, r = enclosing_ball(cluster)
            spheres.append([*c, max(r - SHRINK, 0.005)])
        spheres = np.array(spheres)
        fits.append((spheres, union_volume(spheres, rng) / volume))
    best_ratio = min(r for _, r in fits)
    best = next(f for f in fits if f[1] <= 1.03 * best_ratio)
    return best, volume


def main():
    rng = np.random.default_rng(SEED)
    links = []
    for i in range(8):
        links.append((f"panda_link{i}", f"panda_link{i}", read_stl(MESHES / f"link{i}.stl"), np.zeros(3), 1.0))
    links.append(("panda_hand", "panda_hand", read_stl(MESHES / "hand.stl"), np.zeros(3), 1.0))
    finger = np.vstack([box_triangles(*b) for b in FINGER_BOXES])
    # Finger frames in the hand frame: 0.0584 m along z, opened FINGER_OPENING along ±y.
    links.append(("panda_leftfinger", "panda_hand", finger, np.array([0, FINGER_OPENING, 0.0584]), 1.0))
    links.append(("panda_rightfinger", "panda_hand", finger, np.array([0, -FINGER_OPENING, 0.0584]), -1.0))
    out = []
    total = 0
    for name, frame, tris, offset, mirror in links:
        (spheres, ratio), volume = fit(tris, rng)
        spheres = spheres.copy()
        # The right finger is the left one turned 180° about z: (x, y) -> (-x, -y).
        spheres[:, 0] *= mirror
        spheres[:, 1] *= mirror
        spheres[:, :3] += offset
        total += len(spheres)
        out.append({
            "link": name,
            "frame": frame,
            "volume_ratio": round(float(ratio), 3),
            "spheres": [[round(float(v), 5) for v in s] for s in spheres],
        })
        print(f"{name}: {len(spheres)} spheres, union/mesh volume {ratio:.2f}")
    doc = {
        "generator": "tools/fit_panda_spheres.py",
        "cover_tolerance_m": COVER_TOLERANCE,
        "finger_opening_m": FINGER_OPENING,
        "note": "spheres are [x, y, z, radius] in metres, in the frame named by `frame`",
        "links": out,
    }
    (ASSETS / "panda_spheres.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(f"{total} spheres in all")


if __name__ == "__main__":
    main()

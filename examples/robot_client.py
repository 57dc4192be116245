"""Asks a running `mpao serve` for a plan from one camera frame, with the standard library only.

Usage: python3 robot_client.py PREFIX [URL]
  PREFIX_rgb.png (8-bit RGB), PREFIX_depth.png (16-bit millimetres) and PREFIX_camera.json (the
  intrinsics and the camera's pose in the base footprint's floor frame, optionally handle_pixel);
  URL defaults to http://127.0.0.1:8700. Prints the plan's JSON on stdout.
"""

import base64
import json
import sys
import urllib.error
import urllib.request


def plan(prefix, url="http://127.0.0.1:8700", pixel=None, max_tries=100, timeout=60):
    """The service's answer to POST /v1/plan for the frame PREFIX_*, as a dict."""

    def b64(suffix):
        with open(f"{prefix}_{suffix}", "rb") as f:
            return base64.b64encode(f.read()).decode("ascii")

    with open(f"{prefix}_camera.json") as f:
        camera = json.load(f)
    body = {"rgb_png": b64("rgb.png"), "depth_png": b64("depth.png"), "camera": camera, "max_tries": max_tries}
    if pixel is not None:
        body["pixel"] = list(pixel)
    request = urllib.request.Request(
        f"{url}/v1/plan", data=json.dumps(body).encode(), headers={"Content-Type": "application/json"}
    )
    try:
        with urllib.request.urlopen(request, timeout=timeout) as response:
            return json.load(response)
    except urllib.error.HTTPError as e:
        # 4xx: the request's fault, with the message the CLI would print; 503: busy, retry.
        raise RuntimeError(f"HTTP {e.code}: {json.load(e)['error']}") from None


if __name__ == "__main__":
    answer = plan(sys.argv[1], *sys.argv[2:3])
    if answer["found"]:
        x, y, height, heading = answer["base"]
        print(
            f"drive the base to ({x:.3f}, {y:.3f}) m heading {heading:.3f} rad in the {answer['frame']}, "
            f"set the mount to {height:.2f} m, play {len(answer['trajectory'])} arm states",
            file=sys.stderr,
        )
    else:
        print(f"no plan within {answer['tries']} tries", file=sys.stderr)
    json.dump(answer, sys.stdout)

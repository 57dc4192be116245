#!/usr/bin/env bash
# The 3D viewer's end-to-end test, run by .ci/run after the Rust tests (about a minute once
# Chromium is installed):
#   1. `mpao plan --out` on the `paper` preset's door s082_o020 (the shipped model) and
#      `mpao world show --glb` on its scene; both GLBs through the Khronos glTF validator (npm
#      gltf-validator): 0 errors;
#   2. `mpao view DIR --port 0` prints a loopback URL that serves the page;
#   3. headless Chromium (Debian's `chromium`; installed here with apt-get when missing and
#      possible, else skipped with the reason) opens plan.html from disk with the network refused,
#      plays it to the end, and the start and end screenshots show the robot in different places.
# Artefacts (GLBs, page, screenshots, browser_test.json) land in target/viewer-test/.
# Usage: tools/viewer/test.sh [path/to/mpao]
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
MPAO="$(realpath "${1:-$ROOT/target/release/mpao}")"
OUT="$ROOT/target/viewer-test"
rm -rf "$OUT"
mkdir -p "$OUT"
cd "$HERE"
timeout 600 npm ci --no-audit --no-fund --loglevel=error

"$MPAO" world generate --preset paper --seed 0 --out "$OUT/world"
"$MPAO" plan --world "$OUT/world" --object s082_o020 --out "$OUT/plan"
"$MPAO" world show "$OUT/world" --scene s082 --glb "$OUT/scene.glb"
node validate.mjs "$OUT/plan/plan.glb" "$OUT/scene.glb"

"$MPAO" view "$OUT/plan" --port 0 > "$OUT/view_url.txt" 2> "$OUT/view_log.txt" &
VIEW_PID=$!
trap 'kill $VIEW_PID 2>/dev/null || true' EXIT
for _ in $(seq 1 50); do
  [ -s "$OUT/view_url.txt" ] && break
  sleep 0.1
done
URL="$(head -n1 "$OUT/view_url.txt")"
case "$URL" in
  http://127.0.0.1:*/plan.html) ;;
  *) echo "mpao view printed no loopback URL: '$URL'" >&2; exit 1 ;;
esac
node -e "fetch(process.argv[1]).then(r => r.text()).then(t => { if (!t.includes('<model-viewer')) process.exit(1); console.log('mpao view serves', process.argv[1]); })" "$URL"
kill $VIEW_PID

if ! command -v chromium >/dev/null 2>&1 && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "installing Debian's chromium for the browser test (a few minutes)"
  (timeout 600 apt-get update -qq && DEBIAN_FRONTEND=noninteractive timeout 900 apt-get install -y -qq chromium) \
    > "$OUT/apt.log" 2>&1 || echo "apt-get could not install chromium (see $OUT/apt.log)"
fi
if command -v chromium >/dev/null 2>&1; then
  node browser_test.mjs "$OUT/plan/plan.html" "$OUT/browser" "$(command -v chromium)"
else
  echo "browser test SKIPPED: chromium is not installed and could not be installed here (needs root and apt-get)"
fi

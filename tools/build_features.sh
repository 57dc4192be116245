#!/usr/bin/env bash
# Checks that the README's second command reuses the first one's build: after `cargo build --release -p mpao-cli`
# (what `cargo run --release -p mpao-cli -- demo` builds), `cargo test --release --workspace --no-run` may compile
# the test targets, the workspace's crates and the dev-dependencies, but no crate of the binary's build again. A
# crate compiled twice means a dev-dependency turns on a feature the binary's build lacks (docs/building.md says how
# to name it in crates/mpao-cli/Cargo.toml). Prints what it would rebuild and fails if that is not empty.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo build --release -p mpao-cli --quiet
# The binary's dependencies, by name and version (the workspace's own crates excepted).
binary_deps=$(cargo tree -p mpao-cli -e normal,build --prefix none -f '{p}' \
  | sed 's/ (.*//' | grep -v '^mpao' | sort -u)
rebuilt=$(cargo test --release --workspace --no-run --quiet --message-format=json \
  | python3 -c '
import json, sys
for line in sys.stdin:
    if not line.startswith("{"):
        continue
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and not m.get("fresh", True):
        # package_id: "registry+https://...#name@version" (or "path+file://...#name@version").
        name, _, version = m["package_id"].rsplit("#", 1)[1].partition("@")
        print(f"{name} v{version}")
' | sort -u)
again=$(comm -12 <(echo "$binary_deps") <(echo "$rebuilt"))
if [ -n "$again" ]; then
  echo "the test build compiles again what the binary's build compiled:" >&2
  echo "$again" >&2
  exit 1
fi
echo "the test build reuses the binary's build: it compiled $(echo "$rebuilt" | grep -c . || true) other crates (test targets and dev-dependencies)"

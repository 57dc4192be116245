#!/usr/bin/env bash
# Labelling throughput with 1, 2 and 4 shards run side by side on this machine (what a node of N cores
# does with N array tasks of one thread each), on the first K scenes of the `paper` preset's test split.
#   tools/cluster/scaling.sh [path/to/mpao] [K]      (defaults: target/release/mpao, 3)
# Prints per shard count: wall time, CPU seconds, objects, CPU seconds per object and objects per second.
set -euo pipefail
mpao=$(realpath "${1:-target/release/mpao}")
scenes=${2:-3}
work=$(mktemp -d /tmp/mpao-scaling.XXXXXX)
trap 'rm -rf "$work"' EXIT
"$mpao" world generate --preset paper --seed 0 --out "$work/paper" 2>/dev/null
"$mpao" theta select --world "$work/paper" >/dev/null 2>&1
python3 - "$work/paper/world.json" "$scenes" <<'PY'
import json, sys
path, k = sys.argv[1], int(sys.argv[2])
w = json.load(open(path))
w["scenes"] = [s for s in w["scenes"] if s["split"] == "test"][:k]
json.dump(w, open(path, "w"), indent=2)
PY
objects=$("$mpao" world stats "$work/paper" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["total"]["objects"])')
echo "| shards (1 thread each) | objects | wall (s) | CPU (s) | CPU s / object | objects / s |"
echo "|---|---|---|---|---|---|"
for n in 1 2 4; do
  out="$work/labels$n"
  t0=$(date +%s.%N)
  for i in $(seq 0 $((n - 1))); do
    /usr/bin/time -f "%U %S" -o "$work/time$n.$i" "$mpao" label --world "$work/paper" --out "$out" --shard "$i/$n" --threads 1 2>/dev/null &
  done
  wait
  t1=$(date +%s.%N)
  cpu=$(cat "$work"/time"$n".* | awk '{s += $1 + $2} END {print s}')
  python3 -c "w=$t1-$t0; c=$cpu; o=$objects; print(f'| {$n} | {o} | {w:.1f} | {c:.1f} | {c/o:.3f} | {o/w:.2f} |')"
done

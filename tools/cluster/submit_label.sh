#!/usr/bin/env bash
# Labels a world on a Slurm cluster: an array of N shards, then a merge that waits for all of them.
#   tools/cluster/submit_label.sh MPAO WORLD OUT N [extra sbatch options…]
# Prints "array <id>" and "merge <id>". WORLD and OUT must be on a file system every node sees.
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: $0 MPAO WORLD OUT SHARDS [sbatch options…]" >&2
  exit 2
fi
mpao=$(realpath "$1"); world=$(realpath "$2"); out=$(realpath -m "$3"); shards=$4; shift 4
case "$shards" in ''|*[!0-9]*) echo "SHARDS: $shards is not a whole number ≥ 1" >&2; exit 2;; esac
[ "$shards" -ge 1 ] || { echo "SHARDS: must be ≥ 1" >&2; exit 2; }
here=$(dirname "$(realpath "$0")")
export MPAO="$mpao" WORLD="$world" OUT="$out"
array=$(sbatch --parsable --export=ALL --array="0-$((shards - 1))" "$@" "$here/label_array.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --export=ALL --dependency="afterok:$array" "$@" "$here/merge.sbatch")
merge=${merge%%;*}
echo "array $array"
echo "merge $merge"

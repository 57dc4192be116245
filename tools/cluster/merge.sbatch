#!/usr/bin/env bash
# Combines the shards' object files into OUT/labels.safetensors. submit_label.sh runs it with
# --dependency=afterok on the whole array, so it starts only after every shard succeeded. If a shard is
# missing anyway, the merge refuses and names it.
#SBATCH --job-name=mpao-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=%x-%j.out
set -euo pipefail
: "${MPAO:?path of the mpao binary}" "${OUT:?label directory}"
"$MPAO" label merge --out "$OUT"

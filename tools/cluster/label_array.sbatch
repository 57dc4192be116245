#!/usr/bin/env bash
# One shard of `mpao label` per array task. Submitted by submit_label.sh, which sets the array size and
# exports MPAO, WORLD and OUT. A preempted or failed task is requeued (--requeue). Its rerun skips the
# objects already written: files are renamed into place whole, so nothing is lost or corrupted.
# MPAO_SHARDS overrides the shard count (when one shard is resubmitted as an array of one task);
# MPAO_LABEL_ARGS adds options of `mpao label` (e.g. --seqik-substeps 1).
#SBATCH --job-name=mpao-label
#SBATCH --requeue
#SBATCH --cpus-per-task=1
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
: "${MPAO:?path of the mpao binary}" "${WORLD:?world directory}" "${OUT:?label directory}"
# shellcheck disable=SC2086 # MPAO_LABEL_ARGS is a list of options
"$MPAO" label --world "$WORLD" --out "$OUT" \
  --shard "$SLURM_ARRAY_TASK_ID/${MPAO_SHARDS:-$SLURM_ARRAY_TASK_COUNT}" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" ${MPAO_LABEL_ARGS:-}

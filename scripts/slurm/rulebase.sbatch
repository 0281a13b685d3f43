#!/bin/bash
# One shard of a sifrc rule-base build (a block of its 625 states) per task of a job array:
#   sbatch --array=0-15 scripts/slurm/rulebase.sbatch SHARDS [rulebase options]
# Task I of an array of N writes SHARDS/shard-I-of-N; a requeued or resubmitted task continues
# its own checkpoint (--resume) and writes the same part. A task resubmitted alone sees only
# its own index, so give the count:
#   SIFRC_SHARDS=16 sbatch --array=5 scripts/slurm/rulebase.sbatch SHARDS [the same options]
# Then `sifrc merge SHARDS --out results/rulebase.csv`, or let submit.sh queue it after the array.
# SIFRC: the sifrc binary (default: the one on the PATH). On a GPU partition add
# `--partition=gpu --gpus-per-task=1` to sbatch and `--backend gpu` to the options.
#SBATCH --job-name=sifrc-rulebase
#SBATCH --array=0-3
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%x-%A_%a.out
#SBATCH --requeue
set -euo pipefail
if [ $# -lt 1 ]; then
  echo "usage: sbatch --array=0-N-1 $0 SHARDS [rulebase options]" >&2
  exit 2
fi
shards=$1
shift
# rayon would start a thread for every core of the node, not for each CPU of the task.
if [ -n "${SLURM_CPUS_PER_TASK:-}" ]; then export RAYON_NUM_THREADS=$SLURM_CPUS_PER_TASK; fi
exec "${SIFRC:-sifrc}" rulebase --shard "slurm${SIFRC_SHARDS:+/$SIFRC_SHARDS}" --resume --out "$shards" "$@"

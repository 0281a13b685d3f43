#!/bin/bash
# The merge of a sharded sifrc sweep or rule base, queued to run when its array succeeded:
#   sbatch --dependency=afterok:ARRAY_JOB scripts/slurm/merge.sbatch SHARDS --out PATH
# If a task of the array fails, Slurm cancels this job (the dependency can never be met):
# resubmit the failed index (see sweep.sbatch) and then this, depending on that job.
#SBATCH --job-name=sifrc-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%x-%j.out
#SBATCH --kill-on-invalid-dep=yes
set -euo pipefail
exec "${SIFRC:-sifrc}" merge "$@"

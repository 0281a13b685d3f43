#!/bin/bash
# Run a sifrc sweep or rule base on a Slurm cluster: a job array of N shards, then the merge
# as a job that starts when every task succeeded.
#   scripts/slurm/submit.sh sweep|rulebase N SHARDS OUT [options of the command]
# e.g. scripts/slurm/submit.sh sweep 16 results/sweep-shards results/sweep --days 1000
# Prints the two job ids. SBATCH_ARGS: more sbatch options for the array (a partition, GPUs,
# a time limit); SIFRC: the sifrc binary; SIFRC_WAIT=1: return only when the merge has run
# (sbatch --wait; the exit status is the merge's).
set -euo pipefail
if [ $# -lt 4 ]; then
  sed -n '2,8p' "$0" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
command=$1 n=$2 shards=$3 out=$4
shift 4
case $command in
  sweep | rulebase) ;;
  *) echo "submit.sh: '$command' is not sweep or rulebase" >&2; exit 2 ;;
esac
case $n in
  '' | *[!0-9]* | 0) echo "submit.sh: N '$n' is not a positive whole number" >&2; exit 2 ;;
esac
# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options
array=$(sbatch --parsable --array=0-$((n - 1)) ${SBATCH_ARGS:-} "$here/$command.sbatch" "$shards" "$@")
array=${array%%;*}
echo "array job $array: $n shards of sifrc $command into $shards"
merge_args=(--parsable --dependency=afterok:"$array")
if [ -n "${SIFRC_WAIT:-}" ]; then merge_args+=(--wait); fi
merge=$(sbatch "${merge_args[@]}" "$here/merge.sbatch" "$shards" --out "$out")
echo "merge job ${merge%%;*}: into $out"

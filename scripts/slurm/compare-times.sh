#!/bin/bash
# The wall time of a sifrc sweep or rule base as one process against the same as an N-task
# job array with its merge (submit.sh), on this cluster, and whether the outputs agree:
#   scripts/slurm/compare-times.sh sweep|rulebase N [options of the command]
# Runs in a new folder under the current one. Prints the one-process time, the array's time
# from submission to the end of the merge (from Slurm's own job times, whole seconds), and
# the time until `sbatch --wait` noticed (it polls, at growing intervals).
set -euo pipefail
if [ $# -lt 2 ]; then
  sed -n '2,7p' "$0" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
sifrc=${SIFRC:-sifrc}
command=$1 n=$2
shift 2
dir=$(mktemp -d "./compare-times.XXXX")
cd "$dir"
now() { date +%s.%N; }
t=$(now)
"$sifrc" "$command" --out single "$@" >single.log 2>&1
one=$(awk "BEGIN { print $(now) - $t }")
t=$(now)
SIFRC=$sifrc SIFRC_WAIT=1 bash "$here/submit.sh" "$command" "$n" shards merged "$@" >submit.log
waited=$(awk "BEGIN { print $(now) - $t }")
field() { scontrol show job "$1" | tr ' ' '\n' | sed -n "s/^$2=//p" | sort | "$3" -n1; }
array=$(sed -n 's/^array job \([0-9]*\).*/\1/p' submit.log)
merge=$(sed -n 's/^merge job \([0-9]*\).*/\1/p' submit.log)
submitted=$(date -d "$(field "$array" SubmitTime head)" +%s)
ended=$(date -d "$(field "$merge" EndTime tail)" +%s)
printf 'one process: %.1f s\n%s-task array and merge: %d s from submission to the merged outputs (sbatch --wait returned after %.1f s)\n' \
  "$one" "$n" $((ended - submitted)) "$waited"
if [ "$command" = sweep ]; then
  same=$(cmp -s single/report.html merged/report.html && echo "report.html identical" || echo "report.html DIFFERS")
else
  same=$(diff <(grep -v '^# made by' single) <(grep -v '^# made by' merged) >/dev/null && echo "rule bases identical" || echo "rule bases DIFFER")
fi
echo "$same (in $dir)"

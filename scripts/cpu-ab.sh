#!/usr/bin/env bash
# Compare two sifrc binaries on a shared, noisy host: on each core, A and B run the same
# command at the same time (one thread each, time-sliced on that core), so that whatever slows
# the host slows both alike; each one's CPU seconds are compared, pair by pair.
#
#   bash scripts/cpu-ab.sh ROUNDS BIN_A BIN_B SIFRC-ARGS...
#   bash scripts/cpu-ab.sh 3 /tmp/sifrc-before target/release/sifrc rulebase --backend cpu --reps 6
#
# The command must do a fixed amount of work (a rule base, a sweep; not `bench`, whose timed
# runs are wall-clock and sized to it) and take --out, which is given a fresh path per run.
# Prints each pair's ratio B/A of CPU seconds and their median: below 1, B is faster. On the
# 2-core machine of docs/benchmarks.md one binary against itself read 0.986-1.010, where
# invocations one after the other differed by up to 40 %.
set -euo pipefail

if [ $# -lt 4 ]; then
    sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
fi
rounds=$1 a=$2 b=$3
shift 3
for bin in "$a" "$b"; do
    [ -x "$bin" ] || { echo "cpu-ab.sh: $bin is not an executable" >&2; exit 2; }
done
cores=$(nproc)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

pairs=()
for round in $(seq "$rounds"); do
    pids=()
    for core in $(seq 0 $((cores - 1))); do
        for side in a b; do
            bin=$a
            [ "$side" = b ] && bin=$b
            tag="$round-$core-$side"
            RAYON_NUM_THREADS=1 /usr/bin/time -o "$work/$tag.time" -f "%U %S" \
                taskset -c "$core" "$bin" "$@" --out "$work/$tag.out" >/dev/null 2>"$work/$tag.err" &
            pids+=($!)
        done
    done
    for pid in "${pids[@]}"; do
        wait "$pid" || { echo "cpu-ab.sh: a run failed:" >&2; cat "$work"/*.err >&2; exit 1; }
    done
    for core in $(seq 0 $((cores - 1))); do
        pairs+=("$(awk '{print $1 + $2}' "$work/$round-$core-a.time") $(awk '{print $1 + $2}' "$work/$round-$core-b.time")")
    done
done
printf '%s\n' "${pairs[@]}" | python3 -c '
import statistics, sys
pairs = [tuple(map(float, line.split())) for line in sys.stdin]
ratios = [b / a for a, b in pairs]
print("A s:", " ".join("%.2f" % a for a, _ in pairs))
print("B s:", " ".join("%.2f" % b for _, b in pairs))
print("B/A:", " ".join("%.3f" % r for r in ratios), " median %.3f" % statistics.median(ratios))
'

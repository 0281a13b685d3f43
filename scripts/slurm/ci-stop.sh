#!/bin/bash
# Stop the daemons ci-start.sh started, by their PID files (slurmctld cannot remove its own
# from the root-owned /run/slurm, so this does).
for f in /run/slurm/slurmd.pid /run/slurm/slurmctld.pid /run/munge/munged.pid; do
  [ -s "$f" ] || continue
  pid=$(cat "$f")
  kill "$pid" 2>/dev/null
  for _ in $(seq 1 20); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.5
  done
  rm -f "$f"
done

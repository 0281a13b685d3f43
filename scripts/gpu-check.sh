#!/usr/bin/env bash
# The device check for a session that is lent a GPU machine: build, run the GPU parity tests
# on the real adapter (they must not skip), and benchmark CPU and GPU side by side. Prints
# everything and copies the logs to $OUT (if set). Meant to run from the repository root, e.g.
#   for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig; bash scripts/gpu-check.sh
set -uo pipefail
out=${OUT:-/tmp/sifrc-gpu-check}
mkdir -p "$out"
{
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv 2>&1 || true
  cargo build --release 2>&1 | tail -2
  SIFRC_REQUIRE_GPU=1 cargo test --release --test gpu -- --nocapture 2>&1 | grep -Ev '^\s*$'
  # A batch big enough to fill the GPU: 2,000 tables x 103 splits x 900 s = 1.9e11 isec.
  ./target/release/sifrc bench --tables 2000 --runs 5
  ./target/release/sifrc bench --backend gpu --runs 5
} 2>&1 | tee "$out/gpu-check.log"

#!/usr/bin/env bash
# The device check for a machine with a GPU that has no Rust toolchain and reaches no package
# registry: the binaries are built here and carried there.
#
#   bash scripts/gpu-check.sh prepare   # here: build, stage .device/ and the Vulkan loader .gl/
#   bash scripts/gpu-check.sh run       # there (device run with carry [".device", ".gl"])
#
# `run` installs the loader, runs the GPU parity tests on the real adapter with
# SIFRC_REQUIRE_GPU=1 (they must not skip) and the lockstep parity tests on that CPU, and
# benchmarks CPU and GPU side by side, end to end and kernel only. Everything is printed and
# logged to $OUT/gpu-check.log; the figures go into docs/benchmarks.md ("Real GPU").
set -uo pipefail
cd "$(dirname "$0")/.."

prepare() {
    set -e
    cargo build --release
    # The parity tests' binaries (GPU against CPU; the CPU's lockstep plant against its scalar
    # plant, on that machine's instruction sets, the 16-bit kernel at its bounds); they run
    # `sifrc` from the path compiled in.
    rm -rf .device && mkdir -p .device
    cp target/release/sifrc .device/sifrc
    local suite tests
    for suite in gpu lockstep narrow_kernel; do
        tests=$(cargo test --release --test "$suite" --no-run 2>&1 | sed -n "s/.*Executable tests\/$suite.rs (\(.*\))/\1/p")
        cp "$tests" ".device/$suite-tests"
        strip ".device/$suite-tests"
    done
    strip .device/sifrc
    echo "$PWD/target/release/sifrc" >.device/sifrc-path
    if [ ! -d .gl ]; then
        # The Vulkan loader (libvulkan1), downloaded as a .deb and unpacked there.
        local o='-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=/tmp/amd64'
        mkdir -p .gl /tmp/amd64/partial
        apt-get $o update -qq
        (cd .gl && apt-get $o download libvulkan1)
    fi
    du -sh .device .gl
}

run() {
    local out=${OUT:-/tmp/sifrc-gpu-check}
    mkdir -p "$out"
    for f in .gl/*.deb; do dpkg -x "$f" /; done
    ldconfig
    # The NVIDIA driver's Vulkan manifest lives outside the loader's search path there.
    local nvidia=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
    if [ -f "$nvidia" ]; then
        export VK_DRIVER_FILES=${VK_DRIVER_FILES:-$nvidia}
    fi
    local sifrc_path
    sifrc_path=$(cat .device/sifrc-path)
    mkdir -p "$(dirname "$sifrc_path")"
    cp .device/sifrc "$sifrc_path"
    {
        nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv
        nproc
        SIFRC_REQUIRE_GPU=1 .device/gpu-tests --nocapture
        .device/lockstep-tests --nocapture
        .device/narrow_kernel-tests --nocapture
        # The CPU backend alone: lockstep and scalar plants on that machine's cores.
        .device/sifrc bench --backend cpu --tables 2000 --runs 3 --out "$out/bench-cpu"
        # 2,000 tables x 103 splits x 900 s = 1.9e8 isec (206,000 jobs, one part);
        # 8,000 tables: 7.4e8 isec, more than one part, so parts overlap.
        .device/sifrc bench --tables 2000 --runs 5 --out "$out/bench-2000"
        # The same candidates taking every measure (a day's plant jobs), not only their delay.
        .device/sifrc bench --tables 2000 --runs 5 --all-measures --out "$out/bench-2000-all"
        .device/sifrc bench --tables 8000 --runs 3 --out "$out/bench-8000"
        .device/sifrc bench --backend gpu --runs 5 --out "$out/bench-gpu"
        # The realistic scenario's plant (bounded storage, lost time in parts, per-lane
        # headways, lane groups): 100 tables x 62 splits, GPU against CPU.
        .device/sifrc bench -c configs/abshar-realistic.toml --runs 5 --out "$out/bench-realistic"
        # The multi-phase search: one realtime decision of the protected-left scenario (its
        # 6,201 splits of 120 s on the default 2-s grid) on 30 tables: 186,030 jobs, 1.7e8 isec;
        # GPU against CPU in the same run.
        .device/sifrc bench -c configs/abshar-protected.toml --tables 30 --runs 5 --out "$out/bench-protected"
    } 2>&1 | grep -Ev '^\s*$' | tee "$out/gpu-check.log"
}

case "${1:-}" in
prepare) prepare ;;
run) run ;;
*)
    echo "usage: $0 prepare|run" >&2
    exit 2
    ;;
esac

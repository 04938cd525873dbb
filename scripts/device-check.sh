#!/usr/bin/env bash
# The prepared check for a machine with a real GPU (the project's lent
# device machine, or a user's laptop): the GPU-vs-CPU bit-exactness tests and
# the benchmarks, on the hardware adapter, with results under $OUT.
#
# The device machine has no network, so build here first and carry the
# binaries:
#     bash scripts/device-check.sh --prepare     # fills device/ (git-ignored)
# then run on the device machine with carry ["device"]:
#     bash scripts/device-check.sh
set -uo pipefail
cd "$(dirname "$0")/.."

if [ "${1:-}" = "--prepare" ]; then
    cargo build --release --locked && cargo test --release --locked --no-run 2>/dev/null
    mkdir -p device
    cp target/release/groundseg device/groundseg
    tests=$(ls -t target/release/deps/root-* | grep -v '\.d$' | head -n 1)
    cp "$tests" device/root-tests
    echo "device/ ready: $(du -sh device | cut -f1)"
    exit 0
fi

OUT="${OUT:-out/device}"
mkdir -p "$OUT"
# The test binary reads fixtures through the path it was built in.
if [ ! -e /work/main/fixtures ]; then
    mkdir -p /work && ln -sfn "$PWD" /work/main
fi
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp/groundseg-xdg}"
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
export GROUNDSEG_ADAPTER="${GROUNDSEG_ADAPTER:-hardware}"
{
    echo "== adapters"; ./device/groundseg adapters
    command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version --format=csv
} 2>&1 | tee "$OUT/adapters.txt"
echo "== bit-exactness (GPU vs CPU, every step of every method)"
./device/root-tests --test-threads 2 exactness bands evaluation::gpu cli::gpu --show-output 2>&1 | tee "$OUT/exactness.txt" | grep -E "GPU tests run on|test result|panicked" | sort | uniq -c
# Every backend side by side (GPU adapters, the fast CPU path, the reference).
./device/groundseg bench --size 640x360,1280x720 \
    --method hsv-outlier,hsv-distance,edges-outlier,laws-outlier,ulrich,learned \
    --backends all --frames 200 --seconds 2 --json "$OUT/bench.json" 2>&1 | grep -v XDG | tee "$OUT/bench.txt"
# Batches of 32 frames in one submission (the issue's batched throughput;
# p50/p99 are then a batch's time), GPU adapters only.
./device/groundseg bench --size 640x360,1280x720 --method hsv-outlier,rgb-outlier \
    --backends gpu --batch 32 --frames 640 --seconds 3 --json "$OUT/batch.json" 2>&1 | grep -v XDG | tee "$OUT/batch.txt"
# One stream with two runs in flight (frame N+1 queued while N computes):
# the issue's single-stream p99.
./device/groundseg bench --size 640x360 --method hsv-outlier,rgb-outlier --backends gpu --stream \
    --frames 1000 --seconds 3 --json "$OUT/stream.json" 2>&1 | grep -v XDG | tee "$OUT/stream.txt"
# 4096x2160: whole where the adapter's binding limit allows, else in row bands.
./device/groundseg bench --size 4096x2160 --method hsv-outlier,laws-outlier \
    --backends gpu,fast --frames 20 --seconds 2 --json "$OUT/uhd.json" 2>&1 | grep -v XDG | tee "$OUT/uhd.txt"
./device/groundseg bench --size 640x360 --method hsv-outlier --frames 5 --steps --backends gpu:0 2>&1 | tee "$OUT/steps.txt" | tail -3

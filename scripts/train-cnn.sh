#!/usr/bin/env bash
# Trains the built-in network of the `cnn` method (fixtures/models/cnn.json;
# its card is docs/MODEL.md) on the same data as the trees' default model:
# hypersim, the 96 rendered frames of scripts/training-scenes.sh and their
# 96 widened twins (rendered here if absent). hospital is left out, so that `eval --dataset hospital
# --method cnn` measures a network that never saw it. Needs python3 with
# torch (CPU) and numpy.
#   scripts/train-cnn.sh [DATASETS_DIR] [WORK_DIR]
# GROUNDSEG_BIN=PATH uses that groundseg binary instead of building
# target/release/groundseg.
set -euo pipefail
data=${1:-../shared/datasets}
work=${2:-target/learned}
if [ -n "${GROUNDSEG_BIN:-}" ]; then
  bin=$GROUNDSEG_BIN
else
  bin=target/release/groundseg
  cargo build --release --quiet
fi
source "$(dirname "$0")/training-scenes.sh"
training_scenes "$bin" "$work"
"$bin" cnn-data --dataset "$data/hospital,$data/hypersim,$work/scenes" --out "$work/cnn-data" --force
"$bin" cnn-data --dataset "$work/wide" --out "$work/cnn-wide" --force
# One thread: the run is deterministic for a given seed, thread count and machine.
python3 tools/train_cnn.py --data "$work/cnn-data/hypersim,$work/cnn-data/scenes,$work/cnn-wide/wide" \
  --test "$work/cnn-data/hospital" --seed 1 --threads 1 --out fixtures/models/cnn.json

#!/usr/bin/env bash
# Trains the built-in default model of the `learned` method
# (fixtures/models/default.json; its card is docs/MODEL.md): histogram
# boosting on hypersim (photorealistic renders), 96 frames of rendered
# scenes (16 generated rooms, 6 frames each) and the same 16 rooms widened
# (`scene --wide`: lights, cameras, floor tint, clutter). hospital is left out, so
# that `eval --dataset hospital --method learned` measures a model that
# never saw it.
#   scripts/train-default.sh [DATASETS_DIR] [WORK_DIR]
set -euo pipefail
data=${1:-../shared/datasets}
work=${2:-target/learned}
bin=target/release/groundseg
cargo build --release --quiet
source "$(dirname "$0")/training-scenes.sh"
training_scenes "$bin" "$work"
"$bin" train --dataset "$data/hypersim,$work/scenes,$work/wide" --trainer boosted --seed 1 \
  --test "$data/hospital" --out fixtures/models/default.json

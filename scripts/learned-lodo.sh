#!/usr/bin/env bash
# Leave-one-dataset-out figures of the learned classifiers (docs/RESULTS.md):
# for each of hospital, hypersim and the rendered scenes, train on the other
# two and evaluate on the one left out, with the boosted trees and the REP
# tree, beside hsv-outlier. Needs the rendered scenes of
# scripts/train-default.sh in WORK_DIR/scenes.
#   scripts/learned-lodo.sh [DATASETS_DIR] [WORK_DIR]
set -euo pipefail
data=${1:-../shared/datasets}
work=${2:-target/learned}
bin=target/release/groundseg
declare -A sets=([hospital]="$data/hospital" [hypersim]="$data/hypersim" [scenes]="$work/scenes")
for out in hospital hypersim scenes; do
  train=()
  for k in hospital hypersim scenes; do [ "$k" = "$out" ] || train+=("${sets[$k]}"); done
  list=$(IFS=,; echo "${train[*]}")
  for kind in boosted rep-tree; do
    "$bin" train --dataset "$list" --model "$kind" --out "$work/lodo-$out-$kind.json" >/dev/null 2>&1
    echo "== left out: $out, trained: $kind on $list"
    "$bin" eval --dataset "${sets[$out]}" --model "$work/lodo-$out-$kind.json" --method learned,hsv-outlier \
      --backend cpu --out "$work/lodo-$out-$kind" --force 2>/dev/null | grep -E '^(method|learned|hsv)'
  done
done

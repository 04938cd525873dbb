#!/usr/bin/env bash
# Leave-one-dataset-out figures of the `cnn` method (docs/RESULTS.md): for
# each of hospital, hypersim and the rendered scenes, train the network on
# the other two and evaluate on the one left out with the engine, beside
# hsv-outlier. Needs the cnn-data of scripts/train-cnn.sh in WORK_DIR/cnn-data.
#   scripts/cnn-lodo.sh [DATASETS_DIR] [WORK_DIR] [SETS...]
set -euo pipefail
data=${1:-../shared/datasets}
work=${2:-target/learned}
shift $(( $# < 2 ? $# : 2 ))
bin=target/release/groundseg
declare -A sets=([hospital]="$data/hospital" [hypersim]="$data/hypersim" [scenes]="$work/scenes")
for out in "${@:-hospital hypersim scenes}"; do
  for o in $out; do
    train=()
    for k in hospital hypersim scenes; do [ "$k" = "$o" ] || train+=("$work/cnn-data/$k"); done
    list=$(IFS=,; echo "${train[*]}")
    python3 tools/train_cnn.py --data "$list" --seed 1 --out "$work/lodo-$o-cnn.json" >"$work/lodo-$o-cnn.log" 2>&1
    echo "== left out: $o, trained: cnn on $list"
    "$bin" eval --dataset "${sets[$o]}" --model "$work/lodo-$o-cnn.json" --method cnn,hsv-outlier \
      --backend fast --out "$work/lodo-$o-cnn" --force 2>/dev/null | grep -E '^(method|cnn|hsv)'
  done
done

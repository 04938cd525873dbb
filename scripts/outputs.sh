#!/usr/bin/env bash
# scripts/outputs.sh BIN OUT BACKEND: the outputs a refactoring must leave
# byte-identical (every method's masks on BACKEND and the reference; eval,
# calibrate, train, cnn-data, scene and sim on BACKEND), written under OUT.
# Run it with the binaries before and after a change, then
# scripts/compare-outputs.py OUT_BEFORE OUT_AFTER [OLD_BACKEND NEW_BACKEND].
set -u
BIN=$1; OUT=$2; B=$3
rm -rf $OUT; mkdir -p $OUT
S="$(cd "$(dirname "$0")/.." && pwd)/fixtures/scenes"
F=$S/dark-carpet/front/$(ls $S/dark-carpet/front | head -1)
BT=$S/dark-carpet/bottom/$(ls $S/dark-carpet/bottom | head -1)
for m in hsv-outlier rgb-outlier edges-outlier laws-outlier hsv-distance rgb-distance edges-distance laws-distance ulrich ulrich-window learned cnn; do
  for b in $B reference; do
    $BIN segment --front $F --bottom $BT --method $m --backend $b --out $OUT/seg-$m-$b.png --overlay $OUT/ov-$m-$b.png > $OUT/seg-$m-$b.txt 2>&1; echo "rc $?" >> $OUT/seg-$m-$b.txt
  done
done
$BIN eval --dataset $S/patchwork --method all --backend $B --out $OUT/eval > $OUT/eval.txt 2>&1; echo "rc $?" >> $OUT/eval.txt
mkdir -p $OUT/cal; $BIN calibrate --dataset $S/patchwork --method hsv-outlier --test $S/dark-carpet --backend $B --out $OUT/cal/params.toml > $OUT/cal.txt 2>&1; echo "rc $?" >> $OUT/cal.txt
$BIN train --dataset $S/patchwork,$S/dark-carpet --test $S/tiled-corridor --samples 200 --trees 5 --backend $B --out $OUT/model.json > $OUT/train.txt 2>&1; echo "rc $?" >> $OUT/train.txt
$BIN train --dataset $S/patchwork --model rep-tree --samples 200 --backend $B --out $OUT/rep.json > $OUT/trainrep.txt 2>&1; echo "rc $?" >> $OUT/trainrep.txt
$BIN cnn-data --dataset $S/patchwork --out $OUT/cnndata > $OUT/cnndata.txt 2>&1; echo "rc $?" >> $OUT/cnndata.txt
$BIN scene --seed 7 --frames 3 --out $OUT/scene > $OUT/scene.txt 2>&1; echo "rc $?" >> $OUT/scene.txt
$BIN sim --rooms 2 --seconds 15 --seed 101 --backend $B --out $OUT/sim > $OUT/sim.txt 2>&1; echo "rc $?" >> $OUT/sim.txt
$BIN sim --rooms 1 --seconds 10 --seed 5 --method cnn --backend $B --out $OUT/simcnn > $OUT/simcnn.txt 2>&1; echo "rc $?" >> $OUT/simcnn.txt
$BIN segment --front $F --bottom $BT --method learned --model $OUT/model.json --backend $B --out $OUT/seg-mymodel.png > $OUT/seg-mymodel.txt 2>&1; echo "rc $?" >> $OUT/seg-mymodel.txt
$BIN segment --front $F --bottom $BT --method cnn --model $S/../models/cnn.json --backend $B --out $OUT/seg-mycnn.png > $OUT/seg-mycnn.txt 2>&1; echo "rc $?" >> $OUT/seg-mycnn.txt
echo done

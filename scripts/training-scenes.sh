#!/usr/bin/env bash
# Renders the training scenes both classifiers' defaults use, unless
# present: 16 generated rooms (seeds 7919·k), 6 frames each along the walk
# path, into WORK/scenes/sK, and the same rooms widened (`scene --wide`)
# into WORK/wide/wK. Sourced by train-default.sh and train-cnn.sh.
#   training_scenes BIN WORK
training_scenes() {
  local bin=$1 work=$2
  mkdir -p "$work/scenes" "$work/wide"
  for s in $(seq 1 16); do
    [ -d "$work/scenes/s$s" ] || "$bin" scene --seed $((s * 7919)) --frames 6 --path walk --out "$work/scenes/s$s" >/dev/null
    [ -d "$work/wide/w$s" ] || "$bin" scene --seed $((s * 7919)) --wide --frames 6 --path walk --out "$work/wide/w$s" >/dev/null
  done
}

# The harder rooms only the `cnn` network trains on (scripts/train-cnn.sh),
# unless present: seeds 7919·k, 6 frames each, the flight height 0.3 to
# 0.8 m by k. k = 17..52: the version-2 layouts (room, suite, corridor in
# turn; patterned carpets, polished floors, rugs, floors the walls'
# colour) along walk, circle and spin paths (spin turns on the spot and
# faces every wall), into WORK/v2a/kK (k ≤ 34) and WORK/v2b/kK; k = 53..64:
# classic rooms widened (`--wide`), circle and spin in turn, into
# WORK/wx/kK.
#   training_scenes_v2 BIN WORK
training_scenes_v2() {
  local bin=$1 work=$2 layouts=(room suite corridor) paths=(walk circle spin) k j d h p
  mkdir -p "$work/v2a" "$work/v2b" "$work/wx"
  for k in $(seq 17 52); do
    j=$(((k - 17) % 9)) h=0.$((3 + k % 6))
    d=$work/v2a/k$k
    [ "$k" -le 34 ] || d=$work/v2b/k$k
    [ -d "$d" ] || "$bin" scene --seed $((k * 7919)) --layout "${layouts[$((j % 3))]}" --height "$h" \
      --frames 6 --path "${paths[$((j / 3))]}" --out "$d" >/dev/null
  done
  for k in $(seq 53 64); do
    h=0.$((3 + k % 6)) p=spin
    [ $((k % 2)) -ne 0 ] || p=circle
    [ -d "$work/wx/k$k" ] || "$bin" scene --seed $((k * 7919)) --wide --height "$h" \
      --frames 6 --path "$p" --out "$work/wx/k$k" >/dev/null
  done
}

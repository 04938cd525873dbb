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

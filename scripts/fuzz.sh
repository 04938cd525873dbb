#!/usr/bin/env bash
# Fuzzes the protocol parsers and the file loaders with cargo-fuzz
# (nightly): pave, navdata, at, video (PaVE + H.264 decode), image (the
# image loader: header bounds, bounded decoding, label values), dataset
# (frames.csv, room, parameter and pilot files) and station (the whole
# station under arbitrary datagrams, video bytes, results and tick times:
# no panic, no failing tick, sendable sticks, never forward on a stale
# frame). Seeds the protocol corpora
# from node-ar-drone's real recordings (.cache/ar-drone, see
# tests/drone.rs), the loaders' from fixtures/, and runs each target for
# RUNS executions (default 10 million), printing libFuzzer's final stats.
# Exits non-zero when a target crashes, leaks, hangs or runs out of memory.
#
#     cargo install cargo-fuzz    # once
#     scripts/fuzz.sh [RUNS] [TARGET...]
#
# A crash leaves its input in fuzz/artifacts/<target>/; keep it in
# fuzz/regressions/<target>/ (tests/drone.rs runs every file there).
set -uo pipefail
cd "$(dirname "$0")/../fuzz"
RUNS="${1:-10000000}"
shift || true
if [ "$#" -gt 0 ]; then TARGETS=("$@"); else TARGETS=(pave navdata at video image dataset station); fi
FIX=../.cache/ar-drone/node_modules/ar-drone/test/fixtures
failed=0
mkdir -p logs
for t in "${TARGETS[@]}"; do
    mkdir -p "corpus/$t"
    if [ -d "$FIX" ]; then
        case "$t" in
            pave|video)
                cp "$FIX/pave.bin" "corpus/$t/pave.bin"
                cp "$FIX/pave-68.bin" "corpus/$t/pave-68.bin"
                head -c 30000 "$FIX/pave.bin" > "corpus/$t/pave-head.bin" ;;
            navdata) cp "$FIX/navdata.bin" "corpus/$t/navdata.bin" ;;
            at) printf 'AT*REF=1,290718208\rAT*PCMD=2,1,-1085485875,0,0,0\rAT*CONFIG=3,"video:video_channel","1"\rAT*COMWDG=4\r' > "corpus/$t/seed.txt" ;;
        esac
    fi
    case "$t" in
        image)
            cp ../fixtures/scenes/dark-carpet/front/000001.png "corpus/$t/front.png"
            cp ../fixtures/scenes/dark-carpet/label/000001.png "corpus/$t/label.png" ;;
        dataset)
            { printf '\000'; cat ../fixtures/scenes/dark-carpet/frames.csv; } > "corpus/$t/table"
            { printf '\001'; cat ../fixtures/rooms/dark-carpet.toml; } > "corpus/$t/room"
            { printf '\002'; printf 'window = 15\nbottom_history = 3\niqr_factor = 1.5\n'; } > "corpus/$t/params"
            { printf '\003'; printf 'fresh = 0.2\n[refresh]\nframes = 3\n'; } > "corpus/$t/pilot" ;;
    esac
    echo "== $t: $RUNS runs"
    start=$(date +%s)
    if ! cargo +nightly fuzz run --codegen-units 16 "$t" -- -runs="$RUNS" -max_len=65536 -timeout=10 \
        -print_final_stats=1 > "logs/$t.log" 2>&1; then
        failed=1
        echo "== $t FAILED (fuzz/logs/$t.log):"
        grep -E "ERROR|SUMMARY|panicked|Test unit written" "logs/$t.log" | head -20
    fi
    grep -E "^Done|stat::number_of_executed_units|stat::peak_rss_mb" "logs/$t.log" || true
    echo "== $t: $(( $(date +%s) - start )) s"
done
exit "$failed"

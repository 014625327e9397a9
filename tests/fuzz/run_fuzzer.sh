#!/usr/bin/env bash
# Runs one libFuzzer binary for a bounded time: run_fuzzer.sh BINARY CORPUS_DIR SEEDS_DIR SECONDS.
# New inputs go to CORPUS_DIR (in the build tree); a crash or sanitizer report fails the test and
# leaves the input as crash-* in the current directory.
set -euo pipefail
bin=$1 corpus=$2 seeds=$3 seconds=$4
mkdir -p "$corpus"
cd "$(dirname "$corpus")"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
exec "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
    -print_final_stats=1 "$corpus" "$seeds"

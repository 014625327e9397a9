#!/usr/bin/env bash
# Paired A/B of two builds of `vsl serve` under bench/service_load.sh's load, alternating run by
# run on this machine (shared and noisy: the load of the other builds moves p99 by 2x between
# runs minutes apart, so only ratios of neighbouring runs mean something):
#   bash bench/service_load_ab.sh OLD_BUILD NEW_BUILD [ROUNDS=3] [RESULTS_FILE]
# Both servers get the same load client, NEW_BUILD's service_load_client (LOAD_CLIENT overrides).
# OLD_LABEL and NEW_LABEL name the builds in the results (default: the commit above each).
# Odd rounds run old first, even rounds new first. Prints each run's lines, then per metric each
# build's median and the median over rounds of NEW/OLD, with the count of rounds NEW was better.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
old=$(realpath "$1")
new=$(realpath "$2")
rounds=${3:-3}
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1 | tr 'A-Z ' 'a-z-' | cut -d- -f1-2)
out=${4:-$here/results/$(date -u +%Y-%m-%d-%H%M)-service-load-ab-$cpu.txt}
export LOAD_CLIENT=${LOAD_CLIENT:-$new/service_load_client}
runs=$(mktemp -d)
trap 'rm -rf "$runs"' EXIT
for r in $(seq "$rounds"); do
    order="old new"
    [ $((r % 2)) -eq 0 ] && order="new old"
    for role in $order; do
        if [ "$role" = old ]; then b=$old; else b=$new; fi
        bash "$here/service_load.sh" "$b" "$runs/$r-$role.txt" >/dev/null || true
    done
done
{
    echo "# bench/service_load_ab.sh $(date -u '+%Y-%m-%d %H:%M UTC') on $(hostname), $rounds rounds"
    echo "# old: $old (${OLD_LABEL:-$(git -C "$old/.." rev-parse --short HEAD 2>/dev/null || echo '?')})"
    echo "# new: $new (${NEW_LABEL:-$(git -C "$new/.." rev-parse --short HEAD 2>/dev/null || echo '?')})"
    for f in "$runs"/*.txt; do
        echo "## run $(basename "$f" .txt)"
        grep -v '^# CPU family' "$f"
    done
    python3 "$here/service_load_ab.py" "$runs" "$rounds"
} | tee "$out"

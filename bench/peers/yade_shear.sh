#!/usr/bin/env bash
# YADE peer driver: bash yade_shear.sh PACKING [STEPS=2000] [THREADS=1] [DT=default]
# Extra options after DT are passed to yade_shear.py (e.g. --rate 0.01 --mu 0.5).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
packing="${1:?usage: yade_shear.sh PACKING [STEPS] [THREADS] [DT]}"
steps="${2:-2000}"
threads="${3:-1}"
dt="${4:-0}"
shift $(( $# < 4 ? $# : 4 ))
command -v yade >/dev/null || { echo "yade not installed: run bash $here/install.sh" >&2; exit 1; }
log="$(mktemp /tmp/yade_shear.XXXXXX)"
trap 'rm -f "$log"' EXIT
# -n: no GUI, -x: exit when the script ends, -j: OpenMP threads
rc=0
yade -n -x -j "$threads" "$here/yade_shear.py" "$packing" "$steps" --dt "$dt" "$@" > "$log" 2>&1 || rc=$?
# yade prints its banner on stderr, sometimes after the script output:
# re-emit the RESULT line last
grep -v '^RESULT ' "$log" || true
grep '^RESULT ' "$log" | tail -1 || true
exit "$rc"

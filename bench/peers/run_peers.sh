#!/usr/bin/env bash
# Run both benchmark peers on the same packing with the same fixed time step:
#   bash run_peers.sh PACKING [STEPS=2000] [DT=default]
# Environment: THREADS="1 2" (thread counts to run), STRAIN_RATE (1/s, default 0.01),
#              NTYPES (LAMMPS radius bins, default 8), INSTALL=1 installs missing peers.
# Prints each peer's log and, at the end, the RESULT lines only.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
packing="${1:?usage: run_peers.sh PACKING [STEPS] [DT]}"
steps="${2:-2000}"
dt="${3:-}"
threads_list="${THREADS:-1 2}"
rate="${STRAIN_RATE:-0.01}"
[ "${INSTALL:-0}" = 1 ] && bash "$here/install.sh"
[ -n "$dt" ] || dt="$(python3 "$here/peerlib.py" dt "$packing")"

echo "# $(date -u '+%Y-%m-%d %H:%M UTC')  host: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1)"
echo "# load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# packing: $packing  $(python3 "$here/peerlib.py" info "$packing")"
echo "# steps=$steps  dt=$dt s (identical in both peers)  strain_rate_zz=-$rate 1/s"
results=()
for t in $threads_list; do
    echo "=== yade threads=$t"
    out="$(bash "$here/yade_shear.sh" "$packing" "$steps" "$t" "$dt" --rate "$rate" 2>&1)" || { echo "$out"; exit 1; }
    echo "$out" | grep -vE '^(Welcome to Yade|Using python|TCP python prompt|XMLRPC info|Running script)' || true
    results+=("$(echo "$out" | grep '^RESULT' | tail -1)")
    echo "=== lammps threads=$t"
    out="$(STRAIN_RATE="$rate" bash "$here/lammps_shear.sh" "$packing" "$steps" "$t" "$dt" 2>&1)" || { echo "$out"; exit 1; }
    echo "$out"
    results+=("$(echo "$out" | grep '^RESULT' | tail -1)")
done
echo "# load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%s\n' "${results[@]}"

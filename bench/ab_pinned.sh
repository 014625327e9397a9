#!/bin/bash
# A/B timing of two builds of bench_shear on one vCPU, alternating run by run:
#   bash bench/ab_pinned.sh OLD_BUILD_DIR NEW_BUILD_DIR [PACKING] [ROUNDS] [CPU]
# Prints the contact kernel and integrate times (us/step) and their total for each run. The
# two vCPUs of these machines can differ by 40 % in speed for minutes at a time, so a
# comparison across them, or one run after another on whichever vCPU the scheduler picks,
# measures the host more than the change.
set -euo pipefail
old=$1
new=$2
packing=${3:-bench/peers/data/dense10k.txt}
rounds=${4:-3}
cpu=${5:-0}
dt=$(python3 "$(dirname "$0")/peers/peerlib.py" dt "$packing")
echo "# $(date -u +%F' '%H:%M) vCPU $cpu, dt $dt, 1000 steps, full model, 1 thread"
for r in $(seq "$rounds"); do
    for b in "$old" "$new"; do
        taskset -c "$cpu" "$b/bench_shear" "$packing" --steps 1000 --dt "$dt" --threads-list 1 \
            --no-features |
            awk -v b="$b" '/compute_forces|integrate \(/ {t[n++] = $(NF - 1)}
                END {printf "%-40s kernel %8.1f  integrate %8.1f  total %8.1f us/step\n",
                     b, t[0], t[1], t[0] + t[1]}'
    done
done

#!/bin/bash
# A/B timing of two builds of bench_shear on one vCPU, alternating run by run:
#   bash bench/ab_pinned.sh OLD_BUILD_DIR NEW_BUILD_DIR [PACKING] [ROUNDS] [CPU]
# Prints the contact kernel and integrate times (us/step) and their total for each run, then
# each build's medians and the median over rounds of NEW/OLD (each round's two runs are
# neighbours in time, so the ratio cancels most of the host's drift), with the number of rounds
# NEW was faster. The two vCPUs of these machines can differ by 40 % in speed for minutes at a
# time, so a comparison across them, or one run after another on whichever vCPU the scheduler
# picks, measures the host more than the change. STEPS (default 1000) sets the run length.
set -euo pipefail
old=$1
new=$2
packing=${3:-bench/peers/data/dense10k.txt}
rounds=${4:-3}
cpu=${5:-0}
steps=${STEPS:-1000}
dt=$(python3 "$(dirname "$0")/peers/peerlib.py" dt "$packing")
log=$(mktemp)
trap 'rm -f "$log"' EXIT
echo "# $(date -u +%F' '%H:%M) vCPU $cpu, dt $dt, $steps steps, full model, 1 thread"
for r in $(seq "$rounds"); do
    # Odd rounds run old first, even rounds new first: in A/A runs one place in the round ran
    # up to 5 % faster or slower than the other for a while, which a fixed order puts on new.
    order="old new"
    [ $((r % 2)) -eq 0 ] && order="new old"
    for role in $order; do
        if [ "$role" = old ]; then b=$old; else b=$new; fi
        taskset -c "$cpu" "$b/bench_shear" "$packing" --steps "$steps" --dt "$dt" \
            --threads-list 1 --no-features |
            awk -v b="$role:$b" '/compute_forces|integrate \(/ {t[n++] = $(NF - 1)}
                END {printf "%-40s kernel %8.1f  integrate %8.1f  total %8.1f us/step\n",
                     b, t[0], t[1], t[0] + t[1]}' | tee -a "$log"
    done
done
python3 - "$log" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
def runs(role):
    return [(float(r[2]), float(r[4]), float(r[6])) for r in rows if r[0].startswith(role + ":")]
a, b = runs("old"), runs("new")
names = ("kernel", "integrate", "total", "kernel/integrate")
def with_ratio(v):
    return v + (v[0] / v[1],)
a, b = [with_ratio(v) for v in a], [with_ratio(v) for v in b]
print("# medians over %d rounds (us/step; kernel/integrate is host-independent when only the kernel changed)" % len(a))
for k, name in enumerate(names):
    ma, mb = statistics.median(v[k] for v in a), statistics.median(v[k] for v in b)
    paired = [y[k] / x[k] for x, y in zip(a, b)]
    faster = sum(p < 1 for p in paired)
    print("%-17s old %8.3f  new %8.3f  new/old paired median %.3f (new lower in %d of %d rounds)"
          % (name, ma, mb, statistics.median(paired), faster, len(paired)))
PY

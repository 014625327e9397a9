#!/usr/bin/env bash
# The 1 -> 2 thread speed-up of vsl's full model, round by round, with LAMMPS' in the same
# rounds as a gauge of the machine: on a shared 2-vCPU host the second vCPU comes and goes,
# and a round where LAMMPS does not scale either says the host, not the engine, was busy.
# Each round starts with core_latency, the round trip of a cache line between the two vCPUs,
# and ends with vsl at 1 thread pinned to each vCPU alone: two threads reach at most the sum
# of the two rates, so a slow second vCPU bounds the speed-up below 2 whatever the engine does.
# The efficiency printed (2-thread rate over that sum) is the part the engine answers for.
# Saves to bench/results/<date>-<HHMM>-threads-<cpu>.txt.
#   bash bench/thread_scaling.sh PACKING [ROUNDS=5] [STEPS=1000]
# Environment: BUILD_DIR (default build-bench, built by run_all.sh or by hand).
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
packing="$(realpath "${1:?usage: thread_scaling.sh PACKING [ROUNDS] [STEPS]}")"
rounds="${2:-5}"
steps="${3:-1000}"
build="${BUILD_DIR:-$root/build-bench}"
bench="$build/bench_shear"
for t in bench_shear core_latency; do
    [ -x "$build/$t" ] || { echo "no $build/$t: cmake --build $build --target $t" >&2; exit 1; }
done
cpu="$(lscpu | sed -n 's/^Model name: *//p' | head -1)"
short="$(echo "${cpu:-unknown}" | tr 'A-Z' 'a-z' | sed -E 's/[^a-z0-9]+/-/g; s/^-+|-+$//g')"
mkdir -p "$here/results"
out="$here/results/$(date -u +%Y-%m-%d-%H%M)-threads-$short.txt"
exec > >(tee "$out") 2>&1

date -u
echo "# $cpu, $(nproc) vCPUs; uptime: $(uptime)"
bash "$here/host_info.sh"
echo "# git: $(git -C "$root" rev-parse --short HEAD 2>/dev/null); $rounds rounds of $steps steps"
echo "# OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-(unset)} GOMP_SPINCOUNT=${GOMP_SPINCOUNT:-(unset)}"
dt="$(python3 "$here/peers/peerlib.py" dt "$packing")"
rate() { sed -n 's/.*particle_steps_per_s=\([0-9.e+]*\).*/\1/p'; }
ratios=()
for r in $(seq 1 "$rounds"); do
    lat="$("$build/core_latency" | sed -n 's/.*round_trip_ns=\([0-9]*\).*/\1/p')"
    echo "round $r: core_latency round trip ${lat} ns"
    vsl="$("$bench" "$packing" --steps "$steps" --dt "$dt" --threads-list 1,2 --repeat 2 \
        --no-features --no-stages | grep '^RESULT')"
    v1="$(echo "$vsl" | grep 'threads=1' | rate)"
    v2="$(echo "$vsl" | grep 'threads=2' | rate)"
    l1="$(bash "$here/peers/lammps_shear.sh" "$packing" "$steps" 1 "$dt" 2>&1 | grep '^RESULT' | rate)"
    l2="$(bash "$here/peers/lammps_shear.sh" "$packing" "$steps" 2 "$dt" 2>&1 | grep '^RESULT' | rate)"
    # Each vCPU alone, pinned: what two threads could reach at most is the sum of the two.
    c0="$(taskset -c 0 "$bench" "$packing" --steps "$steps" --dt "$dt" --threads-list 1 \
        --no-features --no-stages | grep '^RESULT' | rate)"
    c1="$(taskset -c 1 "$bench" "$packing" --steps "$steps" --dt "$dt" --threads-list 1 \
        --no-features --no-stages | grep '^RESULT' | rate)"
    line="$(python3 -c "print('round %d: vsl %.3g -> %.3g  speed-up %.2f   lammps %.3g -> %.3g  speed-up %.2f' % ($r, $v1, $v2, $v2/$v1, $l1, $l2, $l2/$l1))")"
    echo "$line"
    python3 -c "print('         vsl pinned 1 thread: vCPU 0 %.3g, vCPU 1 %.3g; host bound on the speed-up %.2f; vsl 2 threads / (vCPU 0 + vCPU 1) = %.2f' % ($c0, $c1, ($c0 + $c1) / max($c0, $c1), $v2 / ($c0 + $c1)))"
    ratios+=("$(python3 -c "print($v2/$v1, $l2/$l1, ${lat:-0}, $v2/($c0 + $c1))")")
done
printf '%s\n' "${ratios[@]}" | python3 -c "
import sys, statistics as st
rows = [tuple(map(float, l.split())) for l in sys.stdin if l.strip()]
for name, keep in (('vCPUs near (round trip < 200 ns)', lambda t: t < 200),
                   ('vCPUs far (round trip >= 200 ns)', lambda t: t >= 200)):
    sel = [(a, b, e) for a, b, t, e in rows if keep(t)]
    if not sel: continue
    v = [a for a, b, e in sel]; l = [b for a, b, e in sel]; e = [e for a, b, e in sel]
    print('%s, %d rounds: vsl speed-up median %.2f (%.2f to %.2f; target >= 1.8), '
          'lammps median %.2f (%.2f to %.2f); vsl efficiency (2 threads against the two vCPUs '
          'alone) median %.2f (%.2f to %.2f)' % (name, len(sel), st.median(v), min(v), max(v),
                                                st.median(l), min(l), max(l), st.median(e),
                                                min(e), max(e)))
"
echo "# written to $out"

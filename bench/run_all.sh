#!/usr/bin/env bash
# Build bench_shear (Release), run it and the peers (YADE, LAMMPS) on the same packing with the
# same fixed time step in one go, print the ratios, and save everything to
# bench/results/<date>-<cpu>.txt.
#   bash bench/run_all.sh PACKING [STEPS=2000]
# Environment: BUILD_DIR (default build-bench), BENCH_ARGS (extra bench_shear options, e.g.
#              "--repeat 3"), THREADS (peer thread counts, default "1 2"), SKIP_PEERS=1,
#              PIN_CPU (default 0) and PIN_ROUNDS (default 2): the 1-thread runs of the three
#              codes again, all on that one vCPU, round by round (PIN_ROUNDS=0 skips them).
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
packing="$(realpath "${1:?usage: run_all.sh PACKING [STEPS]}")"
steps="${2:-2000}"
build="${BUILD_DIR:-$root/build-bench}"

cpu="$(lscpu | sed -n 's/^Model name: *//p' | head -1)"
short="$(echo "${cpu:-unknown}" | tr 'A-Z' 'a-z' |
         sed -E 's/\((r|tm)\)//g; s/@.*//; s/ (cpu|processor)( |$)/ /g; s/[^a-z0-9]+/-/g; s/^-+|-+$//g')"
mkdir -p "$here/results"
out="$here/results/$(date -u +%Y-%m-%d)-$short.txt"
[ -e "$out" ] && out="$here/results/$(date -u +%Y-%m-%d-%H%M)-$short.txt"
work="$(mktemp -d /tmp/run_all.XXXXXX)"
trap 'rm -rf "$work"' EXIT
exec > >(tee "$out") 2>&1

date -u
lscpu | grep 'Model name'
bash "$here/host_info.sh"
echo "# $(nproc) cores; uptime: $(uptime)"
echo "# git: $(git -C "$root" rev-parse --short HEAD 2>/dev/null) ($(git -C "$root" status --porcelain engine 2>/dev/null | wc -l) changed files under engine/)"
echo "# packing: $packing  steps: $steps"

echo "=== build ($build, Release)"
build_ok=0
for attempt in 1 2 3; do
    if cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >"$work/cmake.log" 2>&1 &&
       cmake --build "$build" -j2 --target bench_shear core_latency >>"$work/cmake.log" 2>&1; then
        build_ok=1
        break
    fi
    echo "build attempt $attempt failed (someone else's file?), retrying in 60 s:"
    grep -E 'error|Error' "$work/cmake.log" | head -5
    sleep 60
done
[ "$build_ok" = 1 ] || { tail -30 "$work/cmake.log"; exit 1; }
grep -E 'Built target bench_shear' "$work/cmake.log" || true

# one time step for every code, formatted once (peerlib's rule, printed with 7 digits)
dt="$(python3 "$here/peers/peerlib.py" dt "$packing")"
echo "# dt = $dt s (python3 bench/peers/peerlib.py dt), the same for vsl, YADE and LAMMPS"

# Where the host put the two vCPUs decides the 2-thread numbers (README, Thread scaling).
[ -x "$build/core_latency" ] && "$build/core_latency"
echo "=== vsl: bench_shear"
# shellcheck disable=SC2086
"$build/bench_shear" "$packing" --steps "$steps" --dt "$dt" ${BENCH_ARGS:-} | tee "$work/vsl.txt"
echo "# uptime after vsl: $(uptime)"

if [ "${SKIP_PEERS:-0}" != 1 ] && [ -f "$here/peers/run_peers.sh" ]; then
    echo "=== peers: run_peers.sh"
    bash "$here/peers/run_peers.sh" "$packing" "$steps" "$dt" | tee "$work/peers.txt" ||
        echo "# peers failed (see above)"
    echo "# uptime after peers: $(uptime)"
else
    echo "# peers not run"
    : >"$work/peers.txt"
fi

# The two vCPUs of a shared host can differ by 40 % in speed for minutes (README, "Comparing
# two builds"): the ratios between codes are fair only with every code on the same vCPU.
pin="${PIN_CPU:-0}"
if [ "${SKIP_PEERS:-0}" != 1 ] && [ "${PIN_ROUNDS:-2}" -gt 0 ]; then
    echo "=== 1 thread, every code on vCPU $pin, ${PIN_ROUNDS:-2} rounds (each keeps its best)"
    for r in $(seq "${PIN_ROUNDS:-2}"); do
        taskset -c "$pin" "$build/bench_shear" "$packing" --steps "$steps" --dt "$dt" \
            --threads-list 1 --no-features --no-stages | grep '^RESULT' |
            sed 's/code=vsl/code=vsl_pinned/' | tee -a "$work/pinned.txt"
        taskset -c "$pin" bash "$here/peers/yade_shear.sh" "$packing" "$steps" 1 "$dt" 2>&1 |
            grep '^RESULT' | sed 's/code=yade/code=yade_pinned/' | tee -a "$work/pinned.txt"
        taskset -c "$pin" bash "$here/peers/lammps_shear.sh" "$packing" "$steps" 1 "$dt" 2>&1 |
            grep '^RESULT' | sed 's/code=lammps/code=lammps_pinned/' | tee -a "$work/pinned.txt"
    done
fi
touch "$work/pinned.txt"

[ -x "$build/core_latency" ] && "$build/core_latency"
echo "=== summary"
cat "$work/vsl.txt" "$work/peers.txt" "$work/pinned.txt" | grep '^RESULT' | sort -u | awk '
function field(k,   i, kv) { for (i = 2; i <= NF; ++i) { split($i, kv, "="); if (kv[1] == k) return kv[2] } return "" }
{
    code = field("code"); cfg = field("config"); if (cfg == "") cfg = "-"
    pps = field("particles") * field("steps") / field("seconds")
    key = code "/" cfg "/" field("threads")
    if (!(key in rate) || pps > rate[key]) rate[key] = pps
}
function show(label, a, b, target) {
    if ((a in rate) && (b in rate))
        printf "%-46s %7.2f   (%.3g / %.3g particle-steps/s)%s\n", label, rate[a] / rate[b],
               rate[a], rate[b], target
    else
        printf "%-46s     n/a   (missing %s or %s)\n", label, a, b
}
END {
    show("vsl full / LAMMPS, 1 thread, same vCPU", "vsl_pinned/full/1", "lammps_pinned/-/1",
         "  target >= 4")
    show("vsl full / YADE, 1 thread, same vCPU", "vsl_pinned/full/1", "yade_pinned/-/1",
         "  target >= 40")
    show("vsl full / LAMMPS, 1 thread, any vCPU", "vsl/full/1", "lammps/-/1", "")
    show("vsl full / YADE, 1 thread, any vCPU", "vsl/full/1", "yade/-/1", "")
    show("vsl rolling (peers physics) / LAMMPS, 1 thr", "vsl/rolling/1", "lammps/-/1", "")
    show("vsl rolling (peers physics) / YADE, 1 thr", "vsl/rolling/1", "yade/-/1", "")
    show("vsl full speed-up 1 -> 2 threads", "vsl/full/2", "vsl/full/1", "  target >= 1.8")
    show("LAMMPS speed-up 1 -> 2", "lammps/-/2", "lammps/-/1", "")
    show("YADE speed-up 1 -> 2", "yade/-/2", "yade/-/1", "")
}'
echo "# written to $out"

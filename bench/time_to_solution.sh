#!/usr/bin/env bash
# Time to the answer: the same drained triaxial test in vsl (its defaults) and in YADE 2023.02a
# (0.5 * PWaveTimeStep(), then GlobalStiffnessTimeStepper), one after the other, 1 thread each.
# Run by hand; results go to bench/results/DATE-time_to_solution-HOST.txt.
#
#   bench/time_to_solution.sh [PACKING ...]     (default: bench/peers/data/dense1k.txt)
#   YADE_RULES="pwave" bench/time_to_solution.sh ...   (only 0.5 * PWaveTimeStep(); default both)
#
# The test: the imported packing brought to p0 = 300 kPa, Table 1 springs with constant
# mu = 0.5 (as the peers have it), axial compression at a true strain rate of 30 /s with the
# lateral stresses held at p0, to eps1 = 10 % (log strain). Printed per code: steps of the
# shear, wall time of the whole test (consolidation included), its CPU time (user + system of the
# process: on a shared machine the wall time of whichever code ran while the other core was busy
# stretches, its CPU time much less, so the CPU ratio is the one to quote when the load varied),
# q_peak, and the RMS difference of q(eps1) against vsl's before vsl's peak, over vsl's q_peak.
# Needs yade (bench/peers/install.sh) and a build (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
vsl="${VSL:-$root/build/vsl}" # VSL: another build, e.g. a copy that a rebuild leaves alone
[ -x "$vsl" ] || { echo "build first: bash scripts/build.sh" >&2; exit 2; }
command -v yade >/dev/null || { echo "yade missing: bash bench/peers/install.sh" >&2; exit 2; }
packings=("$@")
[ ${#packings[@]} -gt 0 ] || packings=(bench/peers/data/dense1k.txt)

mkdir -p bench/results
out="bench/results/$(date +%Y-%m-%d-%H%M)-time_to_solution-$(hostname -s).txt"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
{
    bash bench/host_info.sh 2>/dev/null || true
    echo "# vsl $(git rev-parse --short HEAD), $(yade --version 2>/dev/null | head -1)"
} | tee "$out"

for packing in "${packings[@]}"; do
    name=$(basename "$packing" .txt)
    python3 - "$packing" "$work/spec.json" <<'EOF'
import json, sys
spec = {"kind": "drained", "name": "time to solution", "sample": {"packing": open(sys.argv[1]).read()},
        "p0_kPa": 300, "contact": {"constant_mu": 0.5}, "axial_strain_max": 0.1,
        "numerics": {"strain_rate": 30, "records": 200}}
json.dump(spec, open(sys.argv[2], "w"))
EOF
    rm -f "$work/vsl.db"
    t0=$(date +%s.%N)
    /usr/bin/time -f "%U %S" -o "$work/vsl.cpu" \
        "$vsl" run "$work/spec.json" --db "$work/vsl.db" >/dev/null 2>"$work/vsl.err"
    t1=$(date +%s.%N)
    "$vsl" show 1 --db "$work/vsl.db" > "$work/vsl.show"
    "$vsl" show 1 --db "$work/vsl.db" --csv main --columns eps1,q_kPa > "$work/vsl.csv"
    vsl_wall=$(python3 -c "print(f'{$t1 - $t0:.1f}')")
    for rule in ${YADE_RULES:-pwave gsts}; do
        t0=$(date +%s.%N)
        (cd bench/peers && /usr/bin/time -f "%U %S" -o "$work/yade_$rule.cpu" \
            yade -n -x -j 1 yade_drained.py "$root/$packing" "$work/yade_$rule.csv" \
            --dt-rule "$rule") > "$work/yade_$rule.log" 2>&1
        t1=$(date +%s.%N)
        python3 -c "print(f'{$t1 - $t0:.1f}')" > "$work/yade_$rule.wall"
    done
    python3 - "$work" "$name" "$vsl_wall" <<'EOF' | tee -a "$out"
import csv, json, re, sys
work, name, vsl_wall = sys.argv[1], sys.argv[2], float(sys.argv[3])
def cpu(code):
    return sum(float(x) for x in open(f"{work}/{code}.cpu").read().split()[-2:])
vsl_cpu = cpu("vsl")
show = open(f"{work}/vsl.show").read()
summary = json.loads(show.split("summary:\n", 1)[1].split("\nseries", 1)[0])
def curve(path):
    rows = list(csv.DictReader(open(path)))
    return [float(r["eps1"]) for r in rows], [float(r["q_kPa"]) for r in rows]
ve, vq = curve(f"{work}/vsl.csv")
ipk = max(range(len(vq)), key=vq.__getitem__)
def at(xs, ys, x):
    for k in range(1, len(xs)):
        if xs[k] >= x:
            t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]) if xs[k] > xs[k - 1] else 0
            return ys[k - 1] + t * (ys[k] - ys[k - 1])
    return ys[-1]
print(f"\n## {name}: drained, p0 300 kPa, mu 0.5, 30 /s to eps1 = 10 %, 1 thread")
print(f"{'code':<24}{'steps':>10}{'wall s':>9}{'CPU s':>9}{'q_peak kPa':>12}{'RMS dq/q_peak':>15}"
      f"{'wall / vsl':>12}{'CPU / vsl':>11}")
print(f"{'vsl (defaults)':<24}{summary['steps']:>10}{vsl_wall:>9.1f}{vsl_cpu:>9.1f}{max(vq):>12.1f}"
      f"{'-':>15}{1.0:>12.2f}{1.0:>11.2f}")
for rule, label in (("pwave", "yade 0.5 PWaveTimeStep"), ("gsts", "yade GlobalStiffnessTS")):
    try:
        log = open(f"{work}/yade_{rule}.log").read()
    except FileNotFoundError:
        continue
    m = re.search(r"RESULT .*steps=(\d+) .*q_peak_kPa=([0-9.e+-]+)", log)
    wall = float(open(f"{work}/yade_{rule}.wall").read())
    if not m:
        print(f"{label:<24} failed: {log.strip().splitlines()[-1] if log.strip() else 'no output'}")
        continue
    ye, yq = curve(f"{work}/yade_{rule}.csv")
    pts = [e for e in ve[: ipk + 1] if e > 0]
    rms = (sum((at(ye, yq, e) - at(ve, vq, e)) ** 2 for e in pts) / max(len(pts), 1)) ** 0.5
    c = cpu(f"yade_{rule}")
    print(f"{label:<24}{m.group(1):>10}{wall:>9.1f}{c:>9.1f}{float(m.group(2)):>12.1f}"
          f"{rms / max(vq):>15.4f}{wall / vsl_wall:>12.2f}{c / vsl_cpu:>11.2f}")
EOF
done
echo "# written to $out"

#!/usr/bin/env bash
# The cyclic undrained test side by side: vsl and YADE 2023.02a (yade_cyclic.py) on ONE packing,
# the same law, the same loading, the same time step. Says whether YADE gives vsl's N_liq on
# vsl's sample (then a gap to the paper's N lies in the sample), or not (then in the engine).
#
#   bash bench/peers/cyclic_compare.sh                      (env below; all optional)
#
#   WORK=/tmp/yc/compare   scratch: vsl.db, packing.txt, specs, logs, CSVs (never the repo)
#   PACKING=FILE           use this packing text instead of generating one
#   SPHERES=2000 SEED=1 N_T=0.4445 ADHESION=3000 GEN_I=3e-4
#                          the generation (docs/replicate.py's loose recipe, section 4.1:
#                          n_t 0.4445, sigma_A 3000 kPa, p0 300 kPa, I = 3e-4, density x100)
#   P0=300 CSR=0.1         p0 (kPa) and q_cyc / (2 p0): q_cyc = 60 kPa
#   RATES="3e-3"           inertial numbers of the tests (vsl's default 3e-3); I -> strain rate
#                          as vsl's reference_rate: I sqrt(p0 / rho) / d_mean
#   LAWS="constant"        constant: mu = MU on every contact in both codes (consolidation and
#                          test); eq4: the paper's Eq. 4 (mu_min 0.35, mu_max 1.22, sigma_c^R 167
#                          kPa), vsl's default law, in YADE re-evaluated every 10 steps
#   MU=0.5 MAX_CYCLES=100
#   DT_SAFETY="0.95"       vsl's numerics.dt_safety, one pair of runs per value (0.95: vsl's
#                          default); YADE takes the dt vsl used in the same pair. Several values
#                          give each code's spread under a tiny change, against which the gap
#                          between the codes is read (N_liq of a loose sample is chaotic)
#   STORED=1               also vsl on its own stored sample (contact history and Eq. 4 kept),
#                          the configuration of docs/replicate.py, for each rate
#
# The packing leaves vsl as positions and radii only (`vsl show ID --packing FILE`, the text of
# GET /api/samples/ID?format=packing): both codes start it without
# contact history and consolidate it to p0 isotropically (each axis within 1 %, unbalanced force
# below 0.01) at the test's rate, then run the isochoric cyclic test (section 6.3) with q driven
# on a ramp to +-q_cyc; N counts half cycles (N_liq = reversals / 2), liquefaction at p' < 0.05 p0
# (yade_cyclic.py says how its loading follows vsl's jobs/paths/cyclic.cpp).
# Prints per run: N_liq, the criterion, p'/p0 at the end of cycles 1, 5, 10, 20, p' (kPa) at the
# softening onset (a half cycle straining twice the first cycle's double amplitude), steps, wall and
# CPU seconds (whole process, consolidation included) and the YADE/vsl ratios.
# Needs yade (bench/peers/install.sh) and a build (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
vsl="${VSL:-$root/build/vsl}"
[ -x "$vsl" ] || { echo "build first: bash scripts/build.sh" >&2; exit 2; }
command -v yade >/dev/null || { echo "yade missing: bash bench/peers/install.sh" >&2; exit 2; }
WORK=${WORK:-/tmp/yc/compare}
SPHERES=${SPHERES:-2000} SEED=${SEED:-1} N_T=${N_T:-0.4445} ADHESION=${ADHESION:-3000}
GEN_I=${GEN_I:-3e-4} P0=${P0:-300} CSR=${CSR:-0.1} RATES=${RATES:-3e-3} LAWS=${LAWS:-constant}
MU=${MU:-0.5} MAX_CYCLES=${MAX_CYCLES:-100} DT_SAFETY=${DT_SAFETY:-0.95} STORED=${STORED:-0}
mkdir -p "$WORK"
db="$WORK/vsl.db"
runs="$WORK/runs.txt" # one line per run: label, the files that the table reads
: > "$runs"

bash bench/host_info.sh 2>/dev/null || true
echo "# vsl $(git rev-parse --short HEAD 2>/dev/null || echo '?')," \
    "$(yade --version 2>/dev/null | head -1)"
echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), WORK=$WORK"

# 1. The sample: vsl's loose recipe, then its packing text.
if [ -n "${PACKING:-}" ]; then
    cp "$PACKING" "$WORK/packing.txt"
    echo "# packing: $PACKING"
else
    rm -f "$db" "$db"-wal "$db"-shm "$db".token
    python3 - "$WORK/gen.json" "$SPHERES" "$SEED" "$N_T" "$ADHESION" "$P0" "$GEN_I" <<'EOF'
import json, sys
out, n, seed, nt, adh, p0, gi = sys.argv[1:]
json.dump({"kind": "generate", "name": "cyclic_compare loose", "spheres": int(n),
           "seed": int(seed), "target_porosity": float(nt), "adhesion_kPa": float(adh),
           "p0_kPa": float(p0),
           "numerics": {"inertial_number": float(gi), "density_scale": 100}}, open(out, "w"))
EOF
    echo "# generation spec: $(cat "$WORK/gen.json")"
    t0=$(date +%s.%N)
    gen_id=$("$vsl" run "$WORK/gen.json" --db "$db" 2>"$WORK/gen.err")
    t1=$(date +%s.%N)
    "$vsl" show "$gen_id" --db "$db" > "$WORK/gen.show"
    gen_state=$(python3 - "$WORK/gen.show" <<'EOF'
import json, sys
s = json.loads(open(sys.argv[1]).read().split("summary:\n", 1)[1].split("\nseries", 1)[0])
print("n0 %.4f, 2C/N %.3f, zm0 %.3f, p %.1f kPa" % (s["n0"], s["z0"], s["zm0"], s["p_kPa"]))
EOF
)
    echo "# generation: job $gen_id, $(python3 -c "print(f'{$t1 - $t0:.1f}')") s; $gen_state"
    # the generation job's sample as text; the stored-sample runs take it by its job
    "$vsl" show "$gen_id" --db "$db" --packing "$WORK/packing.txt" 2>/dev/null
    echo "# packing: job $gen_id's sample -> $WORK/packing.txt" \
        "($(grep -vc '^#' "$WORK/packing.txt") lines)"
fi

# 2. The runs, one at a time.
spec() { # spec OUT LAW I DT_SAFETY SOURCE(packing|stored)
    python3 - "$@" "$WORK/packing.txt" "$P0" "$CSR" "$MU" "$MAX_CYCLES" "${gen_id:-0}" <<'EOF'
import json, sys
out, law, inertial, dts, source, packing, p0, csr, mu, cap, gen_job = sys.argv[1:]
num = {"inertial_number": float(inertial), "dt_safety": float(dts)}
spec = {"kind": "cyclic_undrained", "name": "cyclic_compare %s I=%s" % (law, inertial),
        "p0_kPa": float(p0), "cyclic_stress_ratio": float(csr), "max_cycles": int(cap),
        "numerics": num}
if source == "stored":
    spec["sample"] = {"job": int(gen_job)}
else:
    # an imported packing is consolidated to p0 by the sample's consolidation block: the same
    # law and rate as the test, as YADE's PeriTriaxController stage
    cons = {"p0_kPa": float(p0), "numerics": num}
    spec["sample"] = {"packing": open(packing).read(), "consolidation": cons}
    if law == "constant":
        cons["contact"] = {"constant_mu": float(mu)}
if law == "constant":
    spec["contact"] = {"constant_mu": float(mu)}
json.dump(spec, open(out, "w"))
EOF
}

run_vsl() { # run_vsl TAG LAW I DT_SAFETY SOURCE
    local tag=$1
    spec "$WORK/$tag.json" "$2" "$3" "$4" "$5"
    rm -f "$WORK/$tag.db" "$WORK/$tag.db"-wal "$WORK/$tag.db"-shm
    local dbr="$WORK/$tag.db" id
    [ "$5" = stored ] && dbr="$db"
    local t0 t1
    t0=$(date +%s.%N)
    id=$(/usr/bin/time -f "%U %S" -o "$WORK/$tag.cpu" "$vsl" run "$WORK/$tag.json" --db "$dbr" \
        2>"$WORK/$tag.err")
    t1=$(date +%s.%N)
    python3 -c "print(f'{$t1 - $t0:.2f}')" > "$WORK/$tag.wall"
    "$vsl" show "$id" --db "$dbr" > "$WORK/$tag.show"
    "$vsl" show "$id" --db "$dbr" --csv cycles > "$WORK/$tag.cycles.csv"
    echo "vsl $tag" >> "$runs"
    echo "# ran vsl $tag: $(cat "$WORK/$tag.wall") s" >&2
}

run_yade() { # run_yade TAG LAW I DT
    local tag=$1 t0 t1
    t0=$(date +%s.%N)
    /usr/bin/time -f "%U %S" -o "$WORK/$tag.cpu" \
        yade -n -x -j 1 bench/peers/yade_cyclic.py "$WORK/packing.txt" "$WORK/$tag.csv" \
        --p0 "$(python3 -c "print($P0 * 1e3)")" --csr "$CSR" --inertial-number "$3" --dt "$4" \
        --mu "$MU" --mu-law "$2" --max-cycles "$MAX_CYCLES" > "$WORK/$tag.log" 2>&1
    t1=$(date +%s.%N)
    python3 -c "print(f'{$t1 - $t0:.2f}')" > "$WORK/$tag.wall"
    echo "yade $tag" >> "$runs"
    echo "# ran yade $tag: $(cat "$WORK/$tag.wall") s" >&2
}

for law in $LAWS; do
    for rate in $RATES; do
        for dts in $DT_SAFETY; do
            tag="${law}_I${rate}_s${dts}"
            run_vsl "vsl_$tag" "$law" "$rate" "$dts" packing
            dt=$(python3 - "$WORK/vsl_$tag.show" <<'EOF'
import json, sys
s = json.loads(open(sys.argv[1]).read().split("summary:\n", 1)[1].split("\nseries", 1)[0])
print("%.10e" % s["dt"])
EOF
)
            run_yade "yade_$tag" "$law" "$rate" "$dt"
        done
    done
done
if [ "$STORED" = 1 ] && [ -n "${gen_id:-}" ]; then
    for rate in $RATES; do run_vsl "vsl_stored_I${rate}" eq4 "$rate" 0.95 stored; done
fi

# 3. The table.
python3 - "$WORK" "$runs" "$P0" <<'EOF'
import csv, json, re, sys
work, runs, p0 = sys.argv[1], sys.argv[2], float(sys.argv[3])
def cpu(tag):
    return sum(float(x) for x in open(f"{work}/{tag}.cpu").read().split()[-2:])
def p_ratio(rows, k):
    for r in rows:
        if abs(float(r["cycle"]) - k) < 1e-9:
            return "%.3f" % (float(r["p_end_kPa"]) / p0)
    return "-"
print(f"\n{'run':<34}{'N_liq':>7}{'criterion':>16}{'p/p0@1':>8}{'@5':>7}{'@10':>7}{'@20':>7}"
      f"{'onset p':>8}{'steps':>10}{'dt s':>11}{'wall s':>9}{'CPU s':>8}"
      "  n0 / zm0 after consolidation")
info = {}
for line in open(runs):
    code, tag = line.split()
    cycles = list(csv.DictReader(open(f"{work}/{tag}.cycles.csv")))
    wall = float(open(f"{work}/{tag}.wall").read())
    if code == "vsl":
        s = json.loads(open(f"{work}/{tag}.show").read().split("summary:\n", 1)[1]
                       .split("\nseries", 1)[0])
        n = s.get("N_liq")
        n = "none" if n is None else "%g" % n
        crit = s.get("liquefaction_criterion", "-")
        steps, dt = s["steps"], s["dt"]
        sm = s if "n0" in s else s.get("sample", {})  # a stored sample's state is its own
        state = "%.4f / %.3f" % (sm.get("n0", float("nan")), sm.get("zm0", float("nan")))
        onset = "%.1f" % s["softening_onset"]["p_kPa"] if "softening_onset" in s else "none"
    else:
        log = open(f"{work}/{tag}.log").read()
        m = re.search(r"^RESULT .*$", log, re.M)
        if not m:
            print(f"{tag:<34} failed: {log.strip().splitlines()[-1] if log.strip() else '?'}")
            continue
        kv = dict(t.split("=", 1) for t in m.group(0).split()[1:])
        n, crit, steps, dt = kv["N_liq"], kv["criterion"], int(kv["steps"]), float(kv["dt"])
        state = "%.4f / %.3f" % (float(kv["n0"]), float(kv["zm0"]))
        onset = kv.get("softening_p_kPa", "-")
    info[tag] = (n, wall, cpu(tag))
    print(f"{tag:<34}{n:>7}{crit:>16}{p_ratio(cycles, 1):>8}{p_ratio(cycles, 5):>7}"
          f"{p_ratio(cycles, 10):>7}{p_ratio(cycles, 20):>7}{onset:>8}{steps:>10}{dt:>11.4e}"
          f"{wall:>9.1f}"
          f"{cpu(tag):>8.1f}  {state}")
print("\npairs (same law, rate and dt): N_liq yade / vsl, wall yade / vsl, CPU yade / vsl")
for tag in info:
    if tag.startswith("yade_") and "vsl_" + tag[5:] in info:
        (ny, wy, cy), (nv, wv, cv) = info[tag], info["vsl_" + tag[5:]]
        ratio = "%.2f" % (float(ny) / float(nv)) if "none" not in (ny, nv) else "-"
        print(f"  {tag[5:]:<28} N_liq {ny} / {nv} = {ratio};  wall {wy / wv:.1f};"
              f"  CPU {cy / cv:.1f}")
EOF

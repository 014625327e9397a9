#!/usr/bin/env bash
# Drained simple shear side by side: vsl's `simple_shear` program preset and YADE 2023.02a's
# Peri3dController (yade_simple_shear.py) on ONE packing, the same law, rate and time step.
# Writes the comparison (tau and sigma_v at gamma = 0.5, 1, 2 % and at the peak) to OUT.
#
#   VSL=/path/to/vsl bash bench/peers/simple_shear_compare.sh          (env below; all optional)
#
#   WORK=/tmp/yss          scratch: vsl.db, packing.txt, specs, logs, CSVs (never the repo)
#   PACKING=FILE           use this packing text instead of generating one
#   SPHERES=2000 SEED=1 N_T=0.3691 ADHESION=300 GEN_P0=350 GEN_I=3e-4
#                          the generation: docs/replicate.py's dense recipe (section 4.1, Table 1:
#                          n_t 0.3691, sigma_A 300 kPa, p0 350 kPa, I = 3e-4, density x100)
#   P0=300                 both codes consolidate the packing isotropically to P0 (kPa); the
#                          shear then holds the vertical stress s11 reached there
#   I=1e-3                 the inertial number; the shear rate gamma_dot = I sqrt(p0/rho)/d_mean
#                          (vsl's reference_rate, d_mean the number mean diameter)
#   GAMMA=0.1              the shear strain at the end
#   LAW=eq4                eq4: Table 1's Eq. 4 (vsl's default; YADE every 10 steps);
#                          constant: mu = MU (0.5) on every contact in both codes
#   PURE=1                 also YADE with Peri3dController's own pure shear (no spin)
#   OUT=bench/results/DATE-yade-simple-shear-MACHINE.txt
#
# Both codes: x vertical, the shear in the x-y plane (vsl's "12": L_21 alone); s11 held by stress
# control at its value after the consolidation; eps22 = eps33 = 0 held (strain control, not
# stress); the other shears at zero strain. Table 1 springs, rolling resistance, damping 0.2, the
# spheres' own moments of inertia (vsl: rotational_inertia_scale 1), no density scaling; YADE at
# the dt vsl started its shear with. The packing leaves vsl as positions and radii only
# (`vsl show ID --packing FILE`): both codes start it without contact history.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
vsl="${VSL:-$root/build/vsl}"
[ -x "$vsl" ] || { echo "build first (scripts/build.sh) or set VSL" >&2; exit 2; }
command -v yade >/dev/null || { echo "yade missing: bash bench/peers/install.sh" >&2; exit 2; }
WORK=${WORK:-/tmp/yss}
SPHERES=${SPHERES:-2000} SEED=${SEED:-1} N_T=${N_T:-0.3691} ADHESION=${ADHESION:-300}
GEN_P0=${GEN_P0:-350} GEN_I=${GEN_I:-3e-4} P0=${P0:-300} I=${I:-1e-3} GAMMA=${GAMMA:-0.1}
LAW=${LAW:-eq4} MU=${MU:-0.5} PURE=${PURE:-1}
machine=$(lscpu | sed -n 's/^Model name: *//p' | head -1 | tr 'A-Z ' 'a-z-')
OUT=${OUT:-bench/results/$(date -u +%Y-%m-%d)-yade-simple-shear-${machine:-host}.txt}
mkdir -p "$WORK"
rm -f "$WORK"/vsl.db "$WORK"/vsl.db-wal "$WORK"/vsl.db-shm

header() {
    echo "# Drained simple shear, vsl against YADE 2023.02a's Peri3dController on one packing"
    echo "# (bench/peers/simple_shear_compare.sh, bench/peers/yade_simple_shear.py)."
    echo "# $(date -u '+%Y-%m-%d %H:%M UTC'); lscpu model name \"$(lscpu |
        sed -n 's/^Model name: *//p' | head -1)\", $(nproc) cores"
    bash bench/host_info.sh 2>/dev/null || true
    echo "# vsl: $vsl ($(date -u -r "$vsl" '+built %Y-%m-%d %H:%M UTC')), source tree" \
        "$(git -C "$(dirname "$vsl")" rev-parse --short HEAD 2>/dev/null || echo '?');" \
        "scripts $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
    echo "# $(dpkg-query -W -f='${Package} ${Version}' yade 2>/dev/null), one thread (yade -j 1)"
    echo "# load average at the start: $(cut -d' ' -f1-3 /proc/loadavg)"
}
header > "$WORK/header.txt"

# 1. The packing: vsl's dense recipe, exported as positions and radii.
if [ -n "${PACKING:-}" ]; then
    cp "$PACKING" "$WORK/packing.txt"
    echo "# packing: $PACKING" >> "$WORK/header.txt"
else
    cat > "$WORK/gen.json" <<EOF
{"kind": "generate", "name": "simple shear compare dense", "spheres": $SPHERES, "seed": $SEED,
 "target_porosity": $N_T, "adhesion_kPa": $ADHESION, "p0_kPa": $GEN_P0,
 "numerics": {"inertial_number": $GEN_I, "density_scale": 100}}
EOF
    gen_id=$("$vsl" run "$WORK/gen.json" --db "$WORK/vsl.db" 2>"$WORK/gen.err")
    "$vsl" show "$gen_id" --db "$WORK/vsl.db" --packing "$WORK/packing.txt" 2>/dev/null
    echo "# packing: vsl job $gen_id, $(tr -s ' \n' ' ' < "$WORK/gen.json")" >> "$WORK/header.txt"
fi

# 2. vsl's program job on that packing.
python3 - "$WORK" "$P0" "$I" "$GAMMA" "$LAW" "$MU" <<'EOF'
import json, sys
work, p0, inertial, gamma, law, mu = sys.argv[1:]
num = {"inertial_number": float(inertial), "rotational_inertia_scale": 1, "records": 400}
cons = {"p0_kPa": float(p0), "numerics": num}
spec = {"kind": "program", "name": "simple shear against YADE", "p0_kPa": float(p0),
        "sample": {"packing": open(work + "/packing.txt").read(), "consolidation": cons},
        "preset": {"name": "simple_shear", "gamma12": float(gamma)}, "numerics": num}
if law == "constant":
    spec["contact"] = cons["contact"] = {"constant_mu": float(mu)}
json.dump(spec, open(work + "/vsl_ss.json", "w"))
EOF
/usr/bin/time -f "%U %S %e" -o "$WORK/vsl.cpu" \
    "$vsl" run "$WORK/vsl_ss.json" --db "$WORK/vsl.db" > "$WORK/vsl.id" 2>"$WORK/vsl.err"
id=$(cat "$WORK/vsl.id")
"$vsl" show "$id" --db "$WORK/vsl.db" > "$WORK/vsl.show"
"$vsl" show "$id" --db "$WORK/vsl.db" --csv main \
    --columns gamma12,s12_kPa,s1_kPa,s2_kPa,s3_kPa,eps_v > "$WORK/vsl.csv"
dt=$(python3 - "$WORK/vsl.show" <<'EOF'
import json, sys
s = json.loads(open(sys.argv[1]).read().split("summary:\n", 1)[1].split("\nseries", 1)[0])
print("%.12e" % s["dt"])
EOF
)

# 3. YADE at vsl's dt: with vsl's spin, and (PURE=1) Peri3dController's pure shear.
run_yade() { # run_yade TAG [--pure-shear]
    local tag=$1
    shift
    /usr/bin/time -f "%U %S %e" -o "$WORK/$tag.cpu" \
        yade -n -x -j 1 bench/peers/yade_simple_shear.py "$WORK/packing.txt" "$WORK/$tag.csv" \
        --p0 "$(python3 -c "print($P0 * 1e3)")" --inertial-number "$I" --gamma "$GAMMA" \
        --dt "$dt" --mu-law "$LAW" --mu "$MU" "$@" > "$WORK/$tag.log" 2>&1
}
run_yade yade
[ "$PURE" = 1 ] && run_yade yade_pure --pure-shear

# 4. The table.
{
    cat "$WORK/header.txt"
    echo "# settings: P0=$P0 kPa, I=$I, GAMMA=$GAMMA, LAW=$LAW (MU=$MU if constant), dt=$dt s"
    python3 bench/peers/simple_shear_table.py "$WORK"
} | tee "$OUT"
echo "wrote $OUT" >&2

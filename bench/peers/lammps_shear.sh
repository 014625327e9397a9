#!/usr/bin/env bash
# LAMMPS peer driver: bash lammps_shear.sh PACKING [STEPS=2000] [THREADS=1] [DT=default]
# Environment: STRAIN_RATE (1/s, compression along z, default 0.01),
#              NTYPES (radius bins = atom types, default 8), KEEP=1 keeps the work dir.
# Parallelism: the Debian lammps package has no OPENMP package (no "-sf omp"),
# so THREADS>1 runs THREADS MPI ranks (mpirun -np THREADS); if an lmp with
# OPENMP is found it uses OMP_NUM_THREADS=THREADS + "-sf omp" instead.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
packing="${1:?usage: lammps_shear.sh PACKING [STEPS] [THREADS] [DT]}"
steps="${2:-2000}"
threads="${3:-1}"
dt="${4:-0}"
rate="${STRAIN_RATE:-0.01}"
ntypes="${NTYPES:-8}"
LMP="${LMP:-lmp}"
command -v "$LMP" >/dev/null || { echo "lammps not installed: run bash $here/install.sh" >&2; exit 1; }
PY="$(command -v python3)"

work="$(mktemp -d /tmp/lammps_shear.XXXXXX)"
[ "${KEEP:-0}" = 1 ] || trap 'rm -rf "$work"' EXIT

"$PY" "$here/packing_to_lammps.py" "$packing" "$work/pack" --ntypes "$ntypes"
if [ "$dt" = 0 ]; then
    dt="$("$PY" "$here/peerlib.py" dt "$packing")"
    dtsrc="default 0.5*sqrt(m_min/kn_max)"
else
    dtsrc="given"
fi
# neighbour skin = 2 * YADE verletDist (0.5 r_min): same detection range and
# the same rebuild trigger (displacement > skin/2 = verletDist)
skin="$("$PY" -c "import sys; sys.path.insert(0, '$here'); import peerlib as pl; H, s = pl.read_packing('$packing'); print('%.6e' % (2 * 0.5 * min(t[3] for t in s)))")"
erate="-$rate"
echo "lammps: $("$LMP" -h | sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' | head -1)  dt=$dt s ($dtsrc)  strain_rate_zz=$erate 1/s  skin=$skin m  ntypes=$ntypes  steps=$steps"

args=(-in "$here/lammps_shear.in" -log "$work/log.lammps" -screen "$work/screen.txt"
      -var data "$work/pack.data" -var coeffs "$work/pack.coeffs"
      -var steps "$steps" -var dt "$dt" -var erate "$erate" -var skin "$skin")
fail() { echo "lammps failed:" >&2; tail -20 "$work/screen.txt" >&2; exit 1; }
if "$LMP" -h | sed -n '/Installed packages/,/^List of individual/p' | grep -qw OPENMP; then
    mode="openmp"
    OMP_NUM_THREADS="$threads" "$LMP" -sf omp -pk omp "$threads" "${args[@]}" || fail
elif [ "$threads" -gt 1 ]; then
    mode="mpi"
    root=(); [ "$(id -u)" -eq 0 ] && root=(--allow-run-as-root)
    OMP_NUM_THREADS=1 mpirun "${root[@]}" -np "$threads" "$LMP" "${args[@]}" || fail
else
    mode="serial"
    OMP_NUM_THREADS=1 "$LMP" "${args[@]}" || fail
fi
grep -E '^STRESS' "$work/screen.txt" || true
grep -E '^(Loop time|.*% CPU use with|Neighbor list builds|Dangerous builds)' "$work/screen.txt" | tail -4 || true
loop="$(grep '^Loop time of' "$work/screen.txt" | tail -1)"
# "Loop time of 1.72607 on 1 procs for 2000 steps with 1000 atoms"
read -r secs procs nsteps natoms < <(echo "$loop" | awk '{print $4, $6, $9, $12}')
"$PY" - "$secs" "$procs" "$nsteps" "$natoms" "$mode" "$here" <<'PYEOF'
import sys
secs, procs, nsteps, natoms, mode, here = sys.argv[1:]
sys.path.insert(0, here)
import peerlib as pl
print('parallel mode: %s (%s rank(s)/thread(s))' % (mode, procs))
print(pl.result_line('lammps', int(procs), int(natoms), int(nsteps), float(secs)))
PYEOF

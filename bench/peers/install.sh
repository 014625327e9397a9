#!/usr/bin/env bash
# Install the benchmark peers (YADE, LAMMPS) and GNU time from Debian 12 packages if missing.
# Idempotent: does nothing when both packages are already installed.
set -euo pipefail
pkgs=(yade lammps time) # time: the CPU seconds of bench/time_to_solution.sh
missing=()
for p in "${pkgs[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
        missing+=("$p")
    fi
done
if [ "${#missing[@]}" -eq 0 ]; then
    echo "peers already installed: $(dpkg-query -W -f='${Package} ${Version}  ' "${pkgs[@]}")"
    exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "installing: ${missing[*]}"
$SUDO apt-get update
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y "${missing[@]}"
dpkg-query -W -f='${Package} ${Version}\n' "${pkgs[@]}"

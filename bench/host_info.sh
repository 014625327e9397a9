#!/usr/bin/env bash
# One line naming what sets this host's speed, for the header of a results file: hosts that
# all call themselves "AMD EPYC" here have been Zen 3 (family 25, AVX2, 512 KiB L2 a core) and
# Zen 5 (family 26, AVX-512, 1 MiB), and vsl's kernel runs at its widest instruction set.
field() { lscpu | sed -n "s/^$1: *//p" | head -1; }
if grep -qw avx512f /proc/cpuinfo && grep -qw avx512dq /proc/cpuinfo; then
    simd=AVX-512
elif grep -qw avx2 /proc/cpuinfo; then
    simd=AVX2
else
    simd=base
fi
echo "# CPU family $(field 'CPU family') model $(field 'Model'); vsl kernel: $simd;" \
    "L2 $(field 'L2 cache'), L3 $(field 'L3 cache'); $(nproc) vCPUs"

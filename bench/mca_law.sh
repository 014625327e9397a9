#!/bin/bash
# The law's loop (pass 2 of the contact kernel: AVX2, full model, no energy tracking) through
# llvm-mca, a static model of one CPU's pipelines: a cost estimate that the host's noise does
# not move, for changes too small for bench/ab_pinned.sh to tell apart.
#   bash bench/mca_law.sh [SOURCE_ROOT]       (default: this checkout; MCPU=znver3 by default)
# Needs llvm-mca (Debian: apt-get install llvm). It compiles the one kernel with the engine's
# flags (its compile command from CMake) and VSL_MCA, which brackets the loop body with llvm-mca's region markers, and prints the
# loop's instructions, the model's cycles per pack, and the pressure on the FP pipes with the
# multiplies, divisions and square roots that load them. The model runs every instruction
# between the markers, branches' rare sides included, and knows nothing of cache misses: use it
# to compare two versions of the loop, not to predict a time.
set -euo pipefail
root=$(cd "${1:-$(dirname "$0")/..}" && pwd)
mcpu=${MCPU:-znver3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/law.cpp" <<'CPP'
#include "engine/contact_kernel.hpp"
namespace vsl {
template ContactBlockSums ContactKernel<4>::block<true, true, false, false>(const ContactStep&,
                                                                             std::size_t,
                                                                             std::size_t);
}
CPP
# The engine's compile command for scene.cpp (which includes the kernel), from a Release
# configure of the tree, with law.cpp compiled to assembly in its place.
cmake -S "$root" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
    >/dev/null
python3 - "$work" <<'PY'
import json, shlex, subprocess, sys
work = sys.argv[1]
entry = next(e for e in json.load(open(f"{work}/build/compile_commands.json"))
             if e["file"].endswith("engine/scene.cpp"))
argv, keep, skip = shlex.split(entry["command"]), [], False
for a in argv:
    if skip:
        skip = False
    elif a in ("-o", "-c"):
        skip = True
    else:
        keep.append(a)
subprocess.run(keep + ["-DVSL_MCA", "-S", "-o", f"{work}/law.s", f"{work}/law.cpp"],
               cwd=entry["directory"], check=True)
PY
# The region alone, without assembler directives and labels. GCC may lay the loop out rotated,
# its END block (and the blocks before it) placed above BEGIN: then the region is BEGIN down to
# the jump back up, followed by the blocks from the first label it jumps to up to END.
python3 - "$work/law.s" <<'PY' |
import re, sys
lines = open(sys.argv[1]).read().splitlines()
b = next(k for k, l in enumerate(lines) if "LLVM-MCA-BEGIN" in l)
e = next(k for k, l in enumerate(lines) if "LLVM-MCA-END" in l)
if b < e:
    region = lines[b : e + 1]
else:
    at = {l[:-1]: k for k, l in enumerate(lines) if re.match(r"^\.L\w+:$", l)}
    up, k = [], b
    while True:
        m = re.match(r"^\s+(j\w+)\s+(\.L\w+)$", lines[k])
        if m and at.get(m.group(2), e + 1) <= e:
            up.append(at[m.group(2)])
            if m.group(1) == "jmp":
                break
        k += 1
    region = lines[b : k + 1] + lines[min(up) : e + 1]
print("\n".join(region))
PY
    grep -v -e '^[[:space:]]*\.' -e '^#APP' -e '^#NO_APP' -e '^[^[:space:]#].*:$' >"$work/region.s"
n=$(grep -c -v -e 'LLVM-MCA' -e '^[[:space:]]*$' "$work/region.s")
[ "$n" -gt 0 ] || { echo "no region between the markers in $root" >&2; exit 1; }
iters=200
llvm-mca -mcpu="$mcpu" -iterations=$iters -resource-pressure "$work/region.s" >"$work/mca.txt"
python3 - "$work/mca.txt" "$n" "$iters" "$mcpu" "$root" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
n, iters, mcpu, root = int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5]
cycles = int(re.search(r"Total Cycles:\s+(\d+)", text).group(1))
names = dict(re.findall(r"^\[([\d.]+)\]\s+-\s+(\S+)", text, re.M))
head = re.search(r"Resource pressure per iteration:\n(.*)\n(.*)\n", text)
cols = re.findall(r"\[([\d.]+)\]", head.group(1))
pressure = dict(zip(cols, head.group(2).split()))
print(f"# {root}, llvm-mca -mcpu={mcpu}, pass 2 of ContactKernel<4> (full model)")
print(f"instructions a pack      {n}")
print(f"model cycles a pack      {cycles / iters:.1f}")
for c in cols:
    if "FPP" in names.get(c, ""):
        print(f"pressure {names[c]:<15} {pressure[c]}")
by = re.search(r"Resource pressure by instruction:\n(.*)", text, re.S).group(1)
count = {}
for line in by.splitlines():
    m = re.search(r"\s(v(?:mul|div|sqrt)p[ds])\s", line)
    if m:
        count[m.group(1)] = count.get(m.group(1), 0) + 1
print("multiplies, divisions, square roots: " + ", ".join(f"{k} {v}" for k, v in sorted(count.items())))
PY

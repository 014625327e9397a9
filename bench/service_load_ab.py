#!/usr/bin/env python3
"""Summary of bench/service_load_ab.sh: RUNS_DIR holds ROUND-old.txt and ROUND-new.txt, each a
service_load.sh result. Prints, per metric, each build's median, the median over rounds of
new/old (neighbours in time: the ratio cancels most of the host's drift) and how many rounds new
was better (higher throughput, lower latency)."""
import re
import statistics
import sys

runs, rounds = sys.argv[1], int(sys.argv[2])


def metrics(path):
    m = {}
    for line in open(path):
        for phase in ("no keep-alive", "keep-alive"):
            if not line.startswith(phase + ":"):
                continue
            tag = "close" if phase == "no keep-alive" else "keep"
            if (g := re.search(r"\((\d+)/s\); client p50 ([\d.]+) ms p99 ([\d.]+) ms", line)):
                m[f"{tag} rate /s"] = float(g[1])
                m[f"{tag} p50 ms"] = float(g[2])
                m[f"{tag} p99 ms"] = float(g[3])
            if (g := re.search(r"failed or dropped: (\d+)", line)):
                m[f"{tag} dropped"] = float(g[1])
            if (g := re.search(r"/api/health .* p99 ([\d.]+) ms", line)):
                m[f"{tag} health p99 ms"] = float(g[1])
        if (g := re.search(r"timed by curl: .* p99 ([\d.]+) ms", line)):
            m["curl health p99 ms"] = float(g[1])
        if (g := re.search(r"RSS before (\d+) kB, after (\d+) kB", line)):
            m["RSS after MB"] = float(g[2]) / 1024
        if (g := re.search(r"load average ([\d.]+)", line)):
            m["load average"] = float(g[1])
    return m


old = [metrics(f"{runs}/{r}-old.txt") for r in range(1, rounds + 1)]
new = [metrics(f"{runs}/{r}-new.txt") for r in range(1, rounds + 1)]
print(f"{'metric':<22} {'old median':>11} {'new median':>11} {'new/old':>8}  new better")
for key in old[0]:
    pairs = [(o[key], n[key]) for o, n in zip(old, new) if key in o and key in n]
    if not pairs:
        continue
    higher_better = "rate" in key
    ratios = [n / o for o, n in pairs if o > 0]
    better = sum((n > o) if higher_better else (n < o) for o, n in pairs)
    ratio = f"{statistics.median(ratios):8.2f}" if ratios else f"{'-':>8}"
    print(f"{key:<22} {statistics.median(o for o, _ in pairs):11.1f} "
          f"{statistics.median(n for _, n in pairs):11.1f} {ratio}  {better} of {len(pairs)}")

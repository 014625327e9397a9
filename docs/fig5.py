#!/usr/bin/python3
"""Fig. 5 of the reference paper (section 4.1): the coordination numbers z0 and zm0 of generated
samples against the adhesion sigma_A of the compaction, for a dense (n0 about 0.36) and a loose
(n0 about 0.41) target, at p0 = 300 kPa. Writes docs/fig5.md and docs/replication/fig5.png.

  /usr/bin/python3 docs/fig5.py                         # 2000 spheres, seeds 1-3
  /usr/bin/python3 docs/fig5.py --spheres 500 --seeds 1,2

Needs the built CLI (bash scripts/build.sh) and python3-matplotlib (Debian package).
"""
import argparse
import os
import re
import statistics
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from replicate import ROOT, plt, run, summary  # noqa: E402

# The paper fixes n0 and varies sigma_A; a loose state needs a high adhesion, so its range
# starts where the dense one ends (section 4.1: "low adhesion values are not considered for the
# loose case").
BRANCHES = {
    "dense": {"target_porosity": 0.36, "adhesion_kPa": [0, 100, 200, 300, 500, 1000]},
    "loose": {"target_porosity": 0.41, "adhesion_kPa": [1000, 2000, 3000, 5000, 10000, 30000]},
}


def generation(spheres, seed, nt, adhesion):
    return {"kind": "generate", "spheres": spheres, "seed": seed, "target_porosity": nt,
            "adhesion_kPa": adhesion, "p0_kPa": 300,
            "numerics": {"inertial_number": 0.01, "density_scale": 100}}


def mean_sd(values):
    return statistics.mean(values), (statistics.stdev(values) if len(values) > 1 else 0.0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spheres", type=int, default=2000)
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--vsl", default=os.path.join(ROOT, "build", "vsl"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    figdir = os.path.join(args.out, "replication")
    os.makedirs(figdir, exist_ok=True)

    rows = {}
    failures = []
    t_start = time.time()
    with tempfile.TemporaryDirectory() as work:
        db = os.path.join(work, "fig5.db")
        for branch, b in BRANCHES.items():
            for adhesion in b["adhesion_kPa"]:
                runs = []
                for seed in seeds:
                    spec = generation(args.spheres, seed, b["target_porosity"], adhesion)
                    try:
                        job, wall = run(args.vsl, db, spec, work, "%s_%g_%d" % (branch, adhesion, seed))
                    except RuntimeError as e:  # the engine's diagnosis, e.g. adhesion too strong
                        why = re.sub(r"^.*?vsl: job \d+ failed: ", "", str(e).splitlines()[-1])
                        failures.append("%s, sigma_A = %g kPa, seed %d: %s" % (branch, adhesion, seed, why))
                        print(failures[-1], flush=True)
                        continue
                    s = summary(db, job)
                    runs.append((s["n0"], s["z0"], s["zm0"], wall))
                    print("%s sigma_A=%g kPa seed %d: n0 %.4f z0 %.3f zm0 %.3f (%.0f s)" % (
                        branch, adhesion, seed, s["n0"], s["z0"], s["zm0"], wall), flush=True)
                if runs:
                    rows[(branch, adhesion)] = runs
    total = time.time() - t_start

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for ax, branch in zip(axes, BRANCHES):
        a = [v for v in BRANCHES[branch]["adhesion_kPa"] if (branch, v) in rows]
        x = [max(v, 30) for v in a]  # sigma_A = 0 drawn at 30 kPa on the log axis
        for k, label, style in ((1, "z0", "o-"), (2, "zm0", "s--")):
            stats = [mean_sd([r[k] for r in rows[(branch, v)]]) for v in a]
            ax.errorbar(x, [m for m, _ in stats], yerr=[sd for _, sd in stats], fmt=style, label=label,
                        capsize=3)
        ax.set_xscale("log")
        ax.set_xlabel("sigma_A (kPa)%s" % (" (0 drawn at 30)" if 0 in a else ""))
        ax.set_ylabel("coordination number")
        ax.set_title("%s, n_t = %.2f" % (branch, BRANCHES[branch]["target_porosity"]))
        ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(figdir, "fig5.png"), dpi=90)
    plt.close(fig)

    md = ["# Fig. 5: connectivity against the adhesion of the compaction", "",
          "Produced by `docs/fig5.py --spheres %d --seeds %s` on %s (%s), %.0f s in all." % (
              args.spheres, args.seeds, time.strftime("%Y-%m-%d"), os.uname().machine, total), "",
          "Section 4.1 of the paper: at a fixed porosity, adhesion raises the connectivity of a "
          "dense sample and lowers that of a loose one, whose range of coordination numbers is "
          "narrower. Each row is the mean (and standard deviation) over the seeds; p0 = 300 kPa, "
          "Table 1 contact parameters. z0 counts every particle (2C/N), zm0 is Thornton's.", "",
          "| branch | n_t | sigma_A (kPa) | n0 | z0 | zm0 | wall per run (s) |",
          "|---|---|---|---|---|---|---|"]
    for (branch, adhesion), runs in rows.items():
        n0, z0, zm0 = (mean_sd([r[k] for r in runs]) for k in range(3))
        wall = statistics.mean(r[3] for r in runs)
        md.append("| %s | %.2f | %g | %.4f | %.2f +- %.2f | %.2f +- %.2f | %.0f |" % (
            branch, BRANCHES[branch]["target_porosity"], adhesion, n0[0], z0[0], z0[1], zm0[0],
            zm0[1], wall))
    md += ["", "## Reading", ""]
    for branch in BRANCHES:
        pts = [(v, statistics.mean(r[1] for r in rows[(branch, v)]))
               for v in BRANCHES[branch]["adhesion_kPa"] if (branch, v) in rows]
        top = max(pts, key=lambda p: p[1])
        falls = all(b[1] < a[1] for a, b in zip(pts, pts[1:]))
        rises = all(b[1] > a[1] for a, b in zip(pts, pts[1:]))
        trend = ("falls with every step of adhesion" if falls else "rises with every step of adhesion"
                 if rises else "peaks at sigma_A = %g kPa (z0 %.2f)" % top)
        md.append("- %s: z0 %s, from %.2f at %g kPa to %.2f at %g kPa (range %.2f-%.2f)." % (
            branch, trend, pts[0][1], pts[0][0], pts[-1][1], pts[-1][0],
            min(p[1] for p in pts), max(p[1] for p in pts)))
    md.append("- The paper's trends: adhesion raises the connectivity of a dense sample and lowers "
              "that of a loose one, whose range of adhesions starts high because a loose state "
              "needs it (section 4.1). Where a branch peaks instead, adhesion beyond the peak "
              "lowers its connectivity, which Fig. 5 does not show.")
    if failures:
        md += ["", "Runs the engine stopped, with its diagnosis:", ""] + ["- " + f for f in failures]
    md += ["", "![Fig. 5](replication/fig5.png)", ""]
    with open(os.path.join(args.out, "fig5.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("wrote", os.path.join(args.out, "fig5.md"))


if __name__ == "__main__":
    sys.exit(main())

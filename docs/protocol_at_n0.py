#!/usr/bin/python3
"""The protocol study's main variants at the paper's densities (issue 20): for each variant,
`sample_target` campaigns find the n_t that gives Table 1's n0 (dense 0.369 at 350 kPa, loose
0.444 at 300 kPa) over three draws; the loose draws are then loaded undrained (5 % from 200 kPa,
OCR 1.5, as in docs/protocol.md) and cyclically (q_cyc / (2 p0) = 0.1 from 300 kPa, Fig. 13's
amplitude). Writes docs/protocol/at_n0.md and .json, the campaign files it ran under
docs/protocol/at_n0/.

  /usr/bin/python3 docs/protocol_at_n0.py [--spheres 2000] [--jobs 2] [--max-cycles 100]
      [--variants protocol|generation-rate] [--out DIR]

--variants generation-rate runs the default protocol with the generation's inertial number
from 0.01 down to 1e-4 instead of the protocol's variants.

Needs the built CLI (bash scripts/build.sh).
"""
import argparse
import concurrent.futures
import json
import os
import sqlite3
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Table 1's states and section 4.1's recipes; the start n_t is where the default protocol
# reached n0 at 1000 spheres (docs/calibration.md).
STATES = {
    "dense": {"n0": 0.369, "p0_kPa": 350, "adhesion_kPa": 300, "start_n_t": 0.3681},
    "loose": {"n0": 0.444, "p0_kPa": 300, "adhesion_kPa": 3000, "start_n_t": 0.4435},
}
# The variants that moved the connectivity most in docs/protocol.md, one at a time.
VARIANTS = {
    "default (mass passing, I = 0.01)": {},
    "grading as number passing": {"protocol": {"grading": "number"}},
    "generation at I = 0.003": {"numerics": {"inertial_number": 0.003}},
    "adhesion lost at the first slip": {"protocol": {"adhesion_lost_at_first_slip": True}},
    # What a YADE script gets by default: makeCloud reads psdCumm as number passing unless
    # distributeMass is set, and CohFrictMat's bonds are fragile.
    "YADE's defaults (number passing, adhesion lost at the first slip)":
        {"protocol": {"grading": "number", "adhesion_lost_at_first_slip": True}},
}
# The generation's loading rate alone (density x100 throughout), down to where its samples
# stop changing: a packing made too fast is a numerical artefact, whatever the paper's text.
GENERATION_RATES = {
    "generation at I = %g" % rate: ({"numerics": {"inertial_number": rate}} if rate != 0.01 else {})
    for rate in (0.01, 0.003, 0.001, 0.0003, 0.0001)
}
VARIANT_SETS = {"protocol": VARIANTS, "generation-rate": GENERATION_RATES}
SAMPLE_MEASURES = [("n0", "n0"), ("z0", "z (2C/N)"), ("zm0", "zm (Thornton)"),
                   ("microstructure.rattlers", "rattlers"),
                   ("microstructure.strong_contacts", "strong contacts"),
                   ("microstructure.fabric_anisotropy", "fabric anisotropy")]


def slug(text):
    return "".join(c if c.isalnum() else "_" for c in text).strip("_").lower()


def generate_spec(spheres, state, overrides):
    s = STATES[state]
    g = {"spheres": spheres, "p0_kPa": s["p0_kPa"], "target_porosity": s["start_n_t"],
         "adhesion_kPa": s["adhesion_kPa"],
         "numerics": {"inertial_number": 0.01, "density_scale": 100}}
    for key, value in overrides.items():
        g[key] = dict(g.get(key, {}), **value)
    return g


def campaign(vsl, db, path, out):
    r = subprocess.run([vsl, "campaign", path, "--db", db, "--workers", "2", "--json", out],
                       capture_output=True, text=True)
    if not os.path.exists(out):
        raise RuntimeError("%s: %s" % (path, r.stderr.strip()[-2000:]))
    with open(out) as f:
        return json.load(f)


def run_job(vsl, db, spec, path):
    with open(path, "w") as f:
        json.dump(spec, f, indent=1)
    r = subprocess.run([vsl, "run", path, "--db", db], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("%s: %s" % (path, r.stderr.strip()[-2000:]))
    return int(r.stdout.strip().split()[-1])


def query(db, sql, args):
    con = sqlite3.connect(db)
    row = con.execute(sql, args).fetchone()
    con.close()
    return row


def summary(db, job):
    return json.loads(query(db, "select summary from summaries where job_id = ?", (job,))[0])


def dig(d, path):
    for key in path.split("."):
        d = d.get(key) if isinstance(d, dict) else None
    return d


def mean_sd(values):
    v = [x for x in values if x is not None]
    if not v:
        return "-"
    if len(v) == 1:
        return "%.4g" % v[0]
    return "%.4g +- %.2g" % (statistics.mean(v), statistics.stdev(v))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spheres", type=int, default=2000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--max-cycles", type=int, default=100)
    ap.add_argument("--tolerance", type=float, default=0.002)
    ap.add_argument("--vsl", default=os.path.join(ROOT, "build", "vsl"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "protocol"))
    ap.add_argument("--variants", choices=sorted(VARIANT_SETS), default="protocol")
    ap.add_argument("--name", default="at_n0", help="the files' stem under --out")
    args = ap.parse_args()
    files = os.path.join(args.out, args.name)
    os.makedirs(files, exist_ok=True)
    db = os.path.join(files, args.name + ".db")
    if os.path.exists(db):
        os.remove(db)
    t_start = time.time()
    rows = []
    for variant, overrides in VARIANT_SETS[args.variants].items():
        for state, s in STATES.items():
            spec = {"kind": "sample_target",
                    "name": "%s, %s at n0 %.3f, %d spheres" % (variant, state, s["n0"], args.spheres),
                    "generate": generate_spec(args.spheres, state, overrides),
                    "target": {"n0": s["n0"], "n0_tolerance": args.tolerance},
                    "draws": 3, "max_rounds": 8}
            path = os.path.join(files, "%s_%s.json" % (state, slug(variant)))
            with open(path, "w") as f:
                json.dump(spec, f, indent=1)
            t0 = time.time()
            report = campaign(args.vsl, db, path, path.replace(".json", ".report.json"))
            st = report["sample_target"]
            best = st["best"]
            gens = [summary(db, j) for j in best["jobs"]]
            samples = [query(db, "select id from samples where job_id = ?", (j,))[0]
                       for j in best["jobs"]]
            row = {"variant": variant, "state": state, "reached": st["reached"],
                   "n_t": best["target_porosity"], "generations": len(st["points"]) * 3,
                   "search_wall_s": time.time() - t0, "samples": samples,
                   "sample": {m: [dig(g, m) for g in gens] for m, _ in SAMPLE_MEASURES}}
            print("%s / %s: n_t %.4f -> n0 %s (%s, %.0f s)" % (
                variant, state, row["n_t"], mean_sd(row["sample"]["n0"]),
                "reached" if st["reached"] else "NOT reached", row["search_wall_s"]), flush=True)
            if state == "loose":
                specs = []
                for k, sid in enumerate(samples):
                    specs.append(("undrained", {"kind": "undrained", "sample": {"id": sid},
                                                "p0_kPa": 200, "axial_strain_max": 0.05,
                                                "numerics": {"records": 100}}, k))
                    specs.append(("cyclic", {"kind": "cyclic_undrained", "sample": {"id": sid},
                                             "cyclic_stress_ratio": 0.1,
                                             "max_cycles": args.max_cycles,
                                             "numerics": {"records": 100}}, k))

                def one(item):
                    what, spec, k = item
                    p = os.path.join(files, "%s_%s_draw%d.json" % (what, slug(variant), k))
                    return what, summary(db, run_job(args.vsl, db, spec, p))
                with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
                    done = list(pool.map(one, specs))
                und = [s for w, s in done if w == "undrained"]
                cyc = [s for w, s in done if w == "cyclic"]
                row["undrained_lowest_p_over_p0"] = [u["p_min_kPa"] / 200 for u in und]
                row["undrained_q_peak_kPa"] = [u["q_peak_kPa"] for u in und]
                row["N_liq"] = [c.get("N_liq") for c in cyc]
                row["liquefied"] = [bool(c.get("liquefied")) for c in cyc]
                row["cycles_run"] = [c.get("cycles_run") for c in cyc]
                row["cyclic_instability"] = [c.get("instability") for c in cyc]
                print("   undrained lowest p'/p0 %s; N_liq %s" % (
                    mean_sd(row["undrained_lowest_p_over_p0"]), row["N_liq"]), flush=True)
            rows.append(row)
    with open(os.path.join(args.out, args.name + ".json"), "w") as f:
        json.dump(rows, f, indent=1)
    write_md(args, rows, time.time() - t_start)


def write_md(args, rows, wall):
    md = ["# The protocol's variants at Table 1's n0", "",
          "Produced by `docs/protocol_at_n0.py --variants %s --spheres %d --max-cycles %d "
          "--tolerance %g` on %s (%s, %d jobs at a time, %.0f min in all); campaign and job "
          "files in [%s/](%s/). Each variant's n_t was searched by `sample_target` (3 draws, n0 "
          "within %g of the target); the loose draws then ran undrained (5 %% from 200 kPa, OCR "
          "1.5) and cyclic undrained (q_cyc / (2 p0) = 0.1 from 300 kPa, liquefaction at p'/p0 < "
          "0.05, up to %d cycles)." % (
              args.variants, args.spheres, args.max_cycles, args.tolerance, time.strftime("%Y-%m-%d %H:%M UTC",
                                                                             time.gmtime()),
              os.uname().machine, args.jobs, wall / 60, args.name, args.name, args.tolerance,
              args.max_cycles), "",
          "| variant | state | n_t found | " + " | ".join(n for _, n in SAMPLE_MEASURES) +
          " | undrained lowest p'/p0 | N_liq per draw | search wall s |",
          "|---|---|---|" + "---|" * len(SAMPLE_MEASURES) + "---|---|---|"]
    for r in rows:
        cells = [r["variant"], r["state"], "%.4f%s" % (r["n_t"], "" if r["reached"] else " (not reached)")]
        cells += [mean_sd(r["sample"][m]) for m, _ in SAMPLE_MEASURES]
        if r["state"] == "loose":
            cells.append(mean_sd(r["undrained_lowest_p_over_p0"]))
            cells.append(", ".join("%g" % n if n is not None else "none in %g" % c
                                   for n, c in zip(r["N_liq"], r["cycles_run"])))
        else:
            cells += ["-", "-"]
        cells.append("%.0f" % r["search_wall_s"])
        md.append("| " + " | ".join(cells) + " |")
    md += ["", "Table 1: dense n0 0.369, z0 4.33; loose n0 0.444, z0 4.17; N_liq 31 (22-43 over six "
           "draws at 10 000 spheres).", ""]
    with open(os.path.join(args.out, args.name + ".md"), "w") as f:
        f.write("\n".join(md))
    print("wrote", os.path.join(args.out, args.name + ".md"))


if __name__ == "__main__":
    sys.exit(main())

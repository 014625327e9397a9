#!/usr/bin/python3
"""The static-liquefaction study of issue 36 (docs/static_liquefaction.md): what makes the loose
sample at Table 1's n0 collapse under undrained compression (Fig. 11).

Stages, each a set of sweep campaigns written under docs/static_liquefaction/ and run by the CLI:
  map      2000 spheres, three draws: every preparation variant (the bond's reading and sigma_A)
           made at 300 kPa (the connectivity against Table 1) and at 200 kPa, then undrained at
           200 kPa to eps1 10 % at the headline rate (R-rate, I = 3e-4)
  rate     the map's two reference variants, undrained at I = 1e-4, 1e-3 and 3e-3
  headline the protocol chosen by the rule of docs/static_liquefaction.md, 10 000 spheres, six
           draws, undrained at 200 and 279 kPa (R-fig11-collapse)
  fig12_headline  Fig. 12 on the chosen variant at 10 000 spheres, six draws (R-fig12-collapse)
  rate_slow   the rate stage's two variants at I = 3e-5 (below the text's central 1e-4)
  rate_check  R-rate's own check of the headline: the same six draws at I = 1e-4

  /usr/bin/python3 docs/static_liquefaction.py --stage map [--workers 2] [--write-only]
  /usr/bin/python3 docs/static_liquefaction.py --report     # the page from the stored runs

--write-only writes the campaign files and stops (they are committed before the run).
"""
import argparse
import csv
import io
import json
import os
import sqlite3
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "docs", "static_liquefaction")
TABLE1_LOOSE = {"n0": 0.444, "zm0": 4.17, "z0": 2.73}  # R-z0: z0 column = zm, z0m column = 2C/N
HEADLINE_I = 3e-4  # R-rate
GEN_NUMERICS = {"inertial_number": 3e-4, "density_scale": 100}

# The map's variants: the bond's reading (R-adhesion and its alternative, YADE's fragile bond)
# crossed with sigma_A over the range section 4.1 allows for a loose state ("a sufficiently high
# adhesion is necessary to promote loose initial states"). n_t: where n0 lands near 0.444 (the
# kept bond compacts about 0.0005 in step 3, the fragile one about 0.002, issue 36's leads).
VARIANTS = {
    "kept, 1000 kPa": {"adhesion_kPa": 1000, "target_porosity": 0.4450},
    "kept, 3000 kPa": {"adhesion_kPa": 3000, "target_porosity": 0.4450},
    "kept, 10000 kPa": {"adhesion_kPa": 10000, "target_porosity": 0.4450},
    "kept, 30000 kPa": {"adhesion_kPa": 30000, "target_porosity": 0.4450},
    # Added after the first eight ran (docs/static_liquefaction.md, "the gap"): the kept bond's
    # 2C/N falls with sigma_A, so larger ones reach into the gap between the two bonds.
    "kept, 100000 kPa": {"adhesion_kPa": 100000, "target_porosity": 0.4450},
    "kept, 300000 kPa": {"adhesion_kPa": 300000, "target_porosity": 0.4450},
    "fragile, 300 kPa": {"adhesion_kPa": 300, "target_porosity": 0.4465, "fragile": True},
    "fragile, 1000 kPa": {"adhesion_kPa": 1000, "target_porosity": 0.4465, "fragile": True},
    "fragile, 3000 kPa": {"adhesion_kPa": 3000, "target_porosity": 0.4465, "fragile": True},
    "fragile, 10000 kPa": {"adhesion_kPa": 10000, "target_porosity": 0.4465, "fragile": True},
}
RATE_VARIANTS = ["kept, 3000 kPa", "fragile, 3000 kPa"]
RATES = [1e-4, 1e-3, 3e-3]
MAP_SEEDS = [1, 2, 3]


def generation(spheres, variant, p0_kPa):
    v = VARIANTS[variant]
    g = {"spheres": spheres, "p0_kPa": p0_kPa, "target_porosity": v["target_porosity"],
         "adhesion_kPa": v["adhesion_kPa"], "numerics": dict(GEN_NUMERICS)}
    if v.get("fragile"):
        g["protocol"] = {"adhesion_lost_at_first_slip": True}
    return g


def undrained_base(spheres, variant, p0_kPa, rate):
    return {"kind": "undrained", "p0_kPa": p0_kPa, "axial_strain_max": 0.10,
            "sample": {"generate": generation(spheres, variant, p0_kPa)},
            "numerics": {"inertial_number": rate, "rotational_inertia_scale": 1,
                         "records": 400}}


def q_constant_base(spheres, variant, q_kPa):
    """R-fig12-collapse's test: made at 300 kPa, drained to q, then Eq. 18 with c = -p0 x the
    strain rate; the engine's own collapse flag is set out of reach (factor 1e3, 20 %), so that
    the test runs to p < 0.01 p0 or eps1 20 % and the reading judges the rows."""
    return {"kind": "q_constant", "p0_kPa": 300, "q_kPa": q_kPa, "axial_strain_max": 0.20,
            "collapse_strain_rate_factor": 1000, "collapse_strain": 0.2,
            "sample": {"generate": generation(spheres, variant, 300)},
            "numerics": {"inertial_number": HEADLINE_I, "rotational_inertia_scale": 1,
                         "records": 1000}}


def sweep(name, base, seeds, seed_key):
    return {"kind": "sweep", "name": name, "base": base,
            "rows": [{"name": "seed %d" % s, seed_key: s} for s in seeds]}


def campaigns(stage, chosen=None):
    """(file stem, campaign) pairs of a stage."""
    out = []
    if stage == "map":
        for v in VARIANTS:
            gen = {"kind": "generate", **generation(2000, v, 300)}
            out.append(("map_%s_generate300" % slug(v),
                        sweep("static liquefaction map: %s, made at 300 kPa" % v, gen,
                              MAP_SEEDS, "seed")))
            out.append(("map_%s_undrained200" % slug(v),
                        sweep("static liquefaction map: %s, undrained at 200 kPa" % v,
                              undrained_base(2000, v, 200, HEADLINE_I), MAP_SEEDS,
                              "sample.generate.seed")))
    elif stage == "rate":
        for v in RATE_VARIANTS:
            for rate in RATES:
                out.append(("rate_%s_I%g" % (slug(v), rate),
                            sweep("static liquefaction rate: %s, undrained at 200 kPa, I = %g"
                                  % (v, rate), undrained_base(2000, v, 200, rate), MAP_SEEDS,
                                  "sample.generate.seed")))
    elif stage == "fig12":
        for q in (119, 54):
            out.append(("fig12_%s_q%d" % (slug(chosen), q),
                        sweep("Fig. 12: %s, 2000 spheres, q-constant at q = %d kPa from 300 kPa"
                              % (chosen, q), q_constant_base(2000, chosen, q), MAP_SEEDS,
                              "sample.generate.seed")))
    elif stage == "headline":
        for p0 in (200, 279):
            out.append(("headline_%s_undrained%d" % (slug(chosen), p0),
                        sweep("Fig. 11 headline: %s, 10 000 spheres, undrained at %d kPa"
                              % (chosen, p0), undrained_base(10000, chosen, p0, HEADLINE_I),
                              range(1, 7), "sample.generate.seed")))
        gen = {"kind": "generate", **generation(10000, chosen, 300)}
        out.append(("headline_%s_generate300" % slug(chosen),
                    sweep("Fig. 11 headline: %s, 10 000 spheres, made at 300 kPa" % chosen, gen,
                          range(1, 7), "seed")))
    elif stage == "fig12_headline":
        for q in (119, 54):
            out.append(("fig12_headline_%s_q%d" % (slug(chosen), q),
                        sweep("Fig. 12 headline: %s, 10 000 spheres, q-constant at q = %d kPa "
                              "from 300 kPa" % (chosen, q), q_constant_base(10000, chosen, q),
                              range(1, 7), "sample.generate.seed")))
    elif stage == "rate_slow":
        for v in RATE_VARIANTS:
            out.append(("rate_%s_I3e-05" % slug(v),
                        sweep("static liquefaction rate: %s, undrained at 200 kPa, I = 3e-05" % v,
                              undrained_base(2000, v, 200, 3e-5), MAP_SEEDS,
                              "sample.generate.seed")))
    elif stage == "rate_check":
        for p0 in (200, 279):
            out.append(("rate_check_%s_undrained%d_I1e-4" % (slug(chosen), p0),
                        sweep("R-rate check: %s, 10 000 spheres, undrained at %d kPa, I = 1e-4"
                              % (chosen, p0), undrained_base(10000, chosen, p0, 1e-4),
                              range(1, 7), "sample.generate.seed")))
    return out


def slug(text):
    return "".join(c if c.isalnum() else "_" for c in text).strip("_").lower()


def campaign_by_name(db, stem):
    with open(os.path.join(OUT, stem + ".json")) as f:
        name = json.load(f)["name"]
    con = sqlite3.connect(db)
    row = con.execute("select max(id) from campaigns where json_extract(spec, '$.name') = ?",
                      (name,)).fetchone()
    con.close()
    return row[0]


def jobs_of(db, campaign_id):
    con = sqlite3.connect(db)
    rows = con.execute("select j.id, j.state, j.error, s.summary, j.started_ms, j.finished_ms "
                       "from jobs j left join summaries s on s.job_id = j.id "
                       "where j.campaign_id = ? order by j.id", (campaign_id,)).fetchall()
    con.close()
    return [{"id": r[0], "state": r[1], "error": r[2],
             "summary": json.loads(r[3]) if r[3] else None,
             "wall_s": (r[5] - r[4]) / 1000 if r[4] and r[5] else None} for r in rows]


def series(vsl, db, job):
    r = subprocess.run([vsl, "show", str(job), "--db", db, "--csv", "main", "--columns",
                        "eps1,eps_v,p_kPa,q_kPa"], capture_output=True, text=True, check=True)
    return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(io.StringIO(r.stdout))]


def collapse_measures(rows, p0_kPa):
    """R-fig11-collapse: the first record with p' < 0.1 p0 at eps1 < 5 %, after its q peak."""
    within = [r for r in rows if r["eps1"] <= 0.05]
    hit = next((r for r in within if r["p_kPa"] < 0.1 * p0_kPa), None)
    before = [r for r in within if hit is None or r["eps1"] <= hit["eps1"]]
    peak = max(before, key=lambda r: r["q_kPa"])
    return {"q_peak_kPa": peak["q_kPa"], "eps1_at_q_peak": peak["eps1"],
            "lowest_p_over_p0_5pc": min(r["p_kPa"] for r in within) / p0_kPa,
            "lowest_p_over_p0_10pc": min(r["p_kPa"] for r in rows) / p0_kPa,
            "eps1_at_collapse": hit["eps1"] if hit else None,
            "collapsed": hit is not None and peak["eps1"] < hit["eps1"],
            "q_end_kPa": rows[-1]["q_kPa"], "eps1_end": rows[-1]["eps1"]}


def fig12_measures(rows, p0_kPa, q_kPa):
    """R-fig12-collapse: on the constant-q rows, the first state at which eps1 has grown by 1 %
    since a state at which p was at most 0.01 p0 higher; the dilation peak before it."""
    start = next(i for i, r in enumerate(rows) if r["q_kPa"] >= q_kPa - 0.01 * p0_kPa)
    path = rows[start:]
    hit = None
    for b, rb in enumerate(path):
        if any(rb["eps1"] - ra["eps1"] >= 0.01 and ra["p_kPa"] - rb["p_kPa"] <= 0.01 * p0_kPa
               for ra in path[:b]):
            hit = b
            break
    before = path[:hit + 1] if hit is not None else path
    peak = min(before, key=lambda r: r["eps_v"])
    return {"collapsed": hit is not None,
            "p_at_collapse_kPa": path[hit]["p_kPa"] if hit is not None else None,
            "eps1_at_collapse": path[hit]["eps1"] if hit is not None else None,
            "dilation": path[0]["eps_v"] - peak["eps_v"],
            "p_at_dilation_peak_kPa": peak["p_kPa"], "eps1_at_dilation_peak": peak["eps1"],
            "p_end_kPa": path[-1]["p_kPa"], "eps1_end": path[-1]["eps1"]}


def run_campaign(vsl, db, path, workers):
    report = path.replace(".json", ".report.json")
    t0 = time.time()
    r = subprocess.run([vsl, "campaign", path, "--db", db, "--workers", str(workers),
                        "--json", report], capture_output=True, text=True)
    if not os.path.exists(report):
        raise RuntimeError("%s: %s" % (path, r.stderr.strip()[-2000:]))
    with open(report) as f:
        rep = json.load(f)
    return rep, time.time() - t0


def plot(stem, curves, out):
    """q against eps1 and against p' for every draw of a campaign (PNG beside its file)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    q_constant = stem.startswith("fig12_")
    for seed, rows in curves:
        if q_constant:  # Fig. 12: eps1 against p, and the volume change
            a.plot([r["p_kPa"] for r in rows], [r["eps1"] * 100 for r in rows], lw=1,
                   label="seed %s" % seed)
            b.plot([r["eps1"] * 100 for r in rows], [r["eps_v"] * 100 for r in rows], lw=1)
        else:
            a.plot([r["eps1"] * 100 for r in rows], [r["q_kPa"] for r in rows], lw=1,
                   label="seed %s" % seed)
            b.plot([r["p_kPa"] for r in rows], [r["q_kPa"] for r in rows], lw=1)
    labels = ((("p (kPa)", "eps1 (%)"), ("eps1 (%)", "eps_v (%), compression +")) if q_constant
              else (("eps1 (%)", "q (kPa)"), ("p' (kPa)", "q (kPa)")))
    a.set_xlabel(labels[0][0])
    a.set_ylabel(labels[0][1])
    b.set_xlabel(labels[1][0])
    b.set_ylabel(labels[1][1])
    (a if q_constant else b).set_xlim(left=0)
    a.legend(fontsize=7)
    fig.suptitle(stem, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, stem + ".png"), dpi=80)
    plt.close(fig)


def measure(vsl, db, stem, cid):
    """One record per job of a campaign: the sample's state and, for a test, its collapse."""
    out, curves = [], []
    for j in jobs_of(db, cid):
        rec = {"campaign": stem, "job": j["id"], "state": j["state"], "error": j["error"],
               "wall_s": j["wall_s"]}
        s = j["summary"] or {}
        sample = s.get("sample", s)
        for k in ("n0", "z0", "zm0", "seed"):
            rec[k] = sample.get(k)
        rec["rattlers"] = (sample.get("microstructure") or {}).get("rattlers")
        if ("undrained" in stem or stem.startswith("rate_")) and j["state"] == "done":
            rec["p0_kPa"] = s["p0_kPa"]
            rows = series(vsl, db, j["id"])
            curves.append((rec["seed"], rows))
            rec.update(collapse_measures(rows, s["p0_kPa"]))
        if stem.startswith("fig12") and j["state"] == "done":
            rec["p0_kPa"] = s["p0_kPa"]
            q_kPa = float(stem.rsplit("_q", 1)[1])
            rows = series(vsl, db, j["id"])
            curves.append((rec["seed"], rows))
            rec.update(fig12_measures(rows, s["p0_kPa"], q_kPa))
        out.append(rec)
    if curves:
        plot(stem, curves, OUT)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--stage", choices=["map", "rate", "fig12", "headline", "fig12_headline",
                                        "rate_slow", "rate_check"])
    ap.add_argument("--chosen", help="the headline's variant (the rule's choice, see the page)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--write-only", action="store_true")
    ap.add_argument("--report", action="store_true")
    ap.add_argument("--replot", action="store_true", help="the plots again from the database")
    ap.add_argument("--vsl", default=os.path.join(ROOT, "build", "vsl"))
    ap.add_argument("--db", default=os.path.join(OUT, "static_liquefaction.db"))
    args = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    results_path = os.path.join(OUT, "results.json")
    results = json.load(open(results_path)) if os.path.exists(results_path) else {}
    if args.replot:
        for stem, r in results.items():
            if r["jobs"] and r["jobs"][0].get("p0_kPa"):
                measure(args.vsl, args.db, stem, campaign_by_name(args.db, stem))
    if args.stage:
        for stem, c in campaigns(args.stage, args.chosen):
            path = os.path.join(OUT, stem + ".json")
            with open(path, "w") as f:
                json.dump(c, f, indent=1)
            if args.write_only or stem in results:
                continue
            rep, wall = run_campaign(args.vsl, args.db, path, args.workers)
            cid = rep["id"]  # the campaign's view, as `vsl campaign --json` writes it
            results[stem] = {"wall_s": wall, "campaign_id": cid,
                             "jobs": measure(args.vsl, args.db, stem, cid)}
            with open(results_path, "w") as f:
                json.dump(results, f, indent=1)
            print("%s: %.0f s" % (stem, wall), flush=True)
    if args.report or (args.stage and not args.write_only):
        import static_liquefaction_report
        static_liquefaction_report.write(results, OUT)


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    sys.exit(main())

#!/usr/bin/python3
"""The headline table against the paper (issue 36, item 4): one row per number of the paper, with
the reading it is judged by (docs/readings.md), our value (mean, spread, draws that pass) and a
verdict, read from the stored results of the runs that made them:

  docs/replication/results.json          docs/replicate.py (Table 1 samples, I = 3e-3 tests)
  docs/replication/rate/results.json     the same samples' cyclic tests at I = 1e-3 and 3e-4
  docs/static_liquefaction/results.json  docs/static_liquefaction.py (Figs. 11, 12 under the readings)

A row whose runs do not yet follow its reading says so and gives the nearest measured number
beside it, marked, rather than a verdict.

  /usr/bin/python3 docs/headline.py        # writes docs/headline.md
"""
import json
import os
import statistics

DOCS = os.path.dirname(os.path.abspath(__file__))


def load(*parts):
    path = os.path.join(DOCS, *parts)
    return json.load(open(path)) if os.path.exists(path) else None


def ms(values, fmt="%.3g"):
    v = [x for x in values if x is not None]
    if not v:
        return "-"
    return (fmt % statistics.mean(v)) + ("" if len(v) < 2 else " +- %.2g" % statistics.stdev(v))


def table1_rows(rep):
    rows = []
    paper = {"dense": {"n0": 0.369, "zm0": 4.33, "z0": 1.90},
             "loose": {"n0": 0.444, "zm0": 4.17, "z0": 2.73}}
    for state in ("dense", "loose"):
        gens = rep["states"][state]["generations"]
        n0 = [g["n0"] for g in gens]
        ok = abs(statistics.mean(n0) - paper[state]["n0"]) <= 0.003
        rows.append(("Table 1, %s n0" % state, "%.3f" % paper[state]["n0"],
                     "%s (%d draws)" % (ms(n0, "%.4f"), len(n0)), "R-n0",
                     "met" if ok else "missed"))
        for key, label in (("zm0", "z0 (Thornton's zm)"), ("z0", "z0m (2C/N)")):
            v = [g[key] for g in gens]
            off = statistics.mean(v) / paper[state][key] - 1
            rows.append(("Table 1, %s %s" % (state, label), "%.2f" % paper[state][key],
                         "%s (%+.0f %%)" % (ms(v), 100 * off), "R-z0",
                         "within 10 %" if abs(off) <= 0.1 else "off by more than 10 %"))
    return rows


def collapse_rows(sl):
    rows = []
    for p0 in (200, 279):
        stem = "headline_kept__3000_kpa_undrained%d" % p0
        if sl and stem in sl:
            jobs = [j for j in sl[stem]["jobs"] if j["state"] == "done"]
            n = sum(1 for j in jobs if j["collapsed"])
            lowest = " / ".join("%.2f" % j["lowest_p_over_p0_5pc"] for j in jobs)
            rows.append(("Fig. 11, undrained at %d kPa: draws collapsed" % p0,
                         "complete liquefaction at a low strain",
                         "%d of %d (lowest p'/p0 by 5 %%: %s)" % (n, len(jobs), lowest),
                         "R-fig11-collapse, R-rate", "met" if n >= 5 else "missed"))
    checks = [sl.get("rate_check_kept__3000_kpa_undrained%d_I1e-4" % p0) for p0 in (200, 279)]
    if sl and all(checks):
        counts = [sum(1 for j in c["jobs"] if j["collapsed"]) for c in checks]
        by10 = sum(1 for c in checks for j in c["jobs"] if j["lowest_p_over_p0_10pc"] < 0.1)
        same = all(n == sum(1 for j in sl["headline_kept__3000_kpa_undrained%d" % p0]["jobs"]
                            if j["collapsed"]) for n, p0 in zip(counts, (200, 279)))
        rows.append(("R-rate's check: Fig. 11 collapsed at I = 1e-4 (200 / 279 kPa)",
                     "(the text: about 1e-4)",
                     "%d / %d of 6 by eps1 5 %%; %d of 12 below 0.1 p0 by 10 %%"
                     % (counts[0], counts[1], by10), "R-rate",
                     "Fig. 11 part passes (counts unchanged); its Fig. 12 and N_liq parts not run" if same else "fails (counts changed)"))
    for q, name in ((119, "CSD1"), (54, "CSD2")):
        stem = "fig12_headline_kept__3000_kpa_q%d" % q
        small = "fig12_kept__3000_kpa_q%d" % q
        if sl and stem in sl:
            jobs = [j for j in sl[stem]["jobs"] if j["state"] == "done"]
            n = sum(1 for j in jobs if j["collapsed"])
            rows.append(("Fig. 12, %s (q = %d kPa): draws collapsed" % (name, q),
                         "a collapse after the dilation peak", "%d of %d" % (n, len(jobs)),
                         "R-fig12-collapse", "met" if n >= 5 else "missed"))
        elif sl and small in sl:
            jobs = [j for j in sl[small]["jobs"] if j["state"] == "done"]
            n = sum(1 for j in jobs if j["collapsed"])
            rows.append(("Fig. 12, %s (q = %d kPa): draws collapsed" % (name, q),
                         "a collapse after the dilation peak",
                         "nearest: %d of %d at 2000 spheres" % (n, len(jobs)),
                         "R-fig12-collapse", "not run at 10 000 spheres"))
    return rows


def cyclic_rows(rate):
    runs = [r for r in (rate or {}).get("runs", [])
            if "p0=200 CSR=0.115" in r["name"] and "3e-4" in r["name"]]
    if not runs:
        return []
    n = [r["N_liq"] for r in runs]
    onset = [r["softening_onset"] for r in runs if r.get("softening_onset")]
    note = "not run under R-sample-p0 (samples made at 300 kPa and unloaded)"
    return [("Fig. 13, N_liq (mean of six)", "31 (22-43)",
             "nearest: %s (%d draws, %s-%s)" % (ms(n), len(n), min(n), max(n)),
             "R-fig13-p0, -amplitude, -nliq, R-rate", note),
            ("Fig. 13, onset p' and du (kPa)", "100, 100",
             "nearest: %s, %s" % (ms([o["p_kPa"] for o in onset], "%.0f"),
                                  ms([o["du_kPa"] for o in onset], "%.0f")),
             "R-fig13-onset", note)]


def other_rows(rep):
    rows = [("Fig. 15, slope of CSR against log10 N", "-0.0365",
             "nearest: -0.0697 (p0 300, I = 3e-3, CSR 0.065-0.2, docs/replication.md)",
             "R-fig15-amplitudes, -regression", "not run under the readings (p0 200, 0.065-0.15)"),
            ("Fig. 15, CSR 0.05: no liquefaction", "none in 10 000 cycles",
             "nearest: none of six in 2000 cycles at I = 3e-3", "R-fig15-low",
             "not run to 10 000 cycles")]
    circ = [t for t in rep["tests"] if t["name"].startswith("circular")]
    if circ:
        d = [x["summary"] for x in circ[0]["draws"]]
        p = max(x["max_p_error"] for x in d)
        i2 = max(x["max_i2_error"] for x in d)
        rows.append(("Fig. 10, circular path: p and I2sigma held", "p constant, I2 constant",
                     "largest p error %.2g of p0, I2 error %.2g of I2t (%d draws, I = 3e-3)"
                     % (p, i2, len(d)), "R-fig10",
                     ("met at 3e-3; " if p <= 0.01 and i2 <= 0.02 else "missed at 3e-3; ")
                     + "not run at R-rate's 3e-4"))
    rows.append(("Fig. 9, stress-proportional cycles SFHD72, SFHD216", "b, p held", "-",
                 "R-fig9", "not run"))
    rows.append(("Fig. 1, the previous model (mu 0.344, eta_r 0.55)", "less stable, less dilatant",
                 "-", "R-fig1", "not run"))
    return rows


def main():
    rep = load("replication", "results.json")
    rate = load("replication", "rate", "results.json")
    sl = load("static_liquefaction", "results.json")
    rows = table1_rows(rep) + collapse_rows(sl) + cyclic_rows(rate) + other_rows(rep)
    md = ["# The paper's numbers against ours, under the readings", "",
          "Written by `docs/headline.py` from the stored results of the runs that made each "
          "number (its docstring lists them). Each row is judged by the reading named beside it "
          "([readings.md](readings.md)); where the runs do not yet follow that reading, the "
          "nearest measured number is given, marked \"nearest\", with no verdict. The "
          "alternatives and the older readings' numbers are in [replication.md](replication.md) "
          "and [static_liquefaction.md](static_liquefaction.md).", "",
          "| quantity | paper | ours | reading | verdict |", "|---|---|---|---|---|"]
    md += ["| %s |" % " | ".join(r) for r in rows]
    out = os.path.join(DOCS, "headline.md")
    with open(out, "w") as f:
        f.write("\n".join(md) + "\n")
    print("wrote", out)


if __name__ == "__main__":
    main()

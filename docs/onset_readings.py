#!/usr/bin/env python3
"""The onset of instability of the page's cyclic tests under several readings.

Section 6.3 puts "the initiation threshold of the instability" at about p' = 100 kPa and
du = 100 kPa without saying how it is read. A cyclic summary marks two points (the softening
onset, where a half cycle strains the sample `softening_ratio` times as much as the first cycle,
and |eps1| > `instability_strain`); this script reads the same criteria at other thresholds off
the stored rows of the page's runs (docs/replication/replication.db), so that the sensitivity of
the onset to its threshold is measured, not assumed. Rows are recorded every 1/100 of a cycle,
so a reading here lags the job's own by up to that; the table gives the job's own beside it.

    docs/onset_readings.py [--db docs/replication/replication.db] [--md FILE] [--json FILE]
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from replicate import finished_job_named, mean_sd, series, summary  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The page's cyclic tests, then the first two rerun at I = 1e-3 (replication/rate/): the job
# names of their draws.
TESTS = [(t, t + ", draw %d") for t in (
    "cyclic undrained loose p0=200 CSR=0.115", "cyclic undrained loose p0=300 CSR=0.115",
    "cyclic undrained loose p0=200 q_cyc=40", "cyclic undrained loose q_cyc=60")] + [
    (t + ", I = 1e-3", t + ", draw %d, I = 1e-3") for t in (
        "cyclic undrained loose p0=200 CSR=0.115", "cyclic undrained loose p0=300 CSR=0.115")]
RATIOS = (1.25, 1.5, 2, 3, 4)
STRAINS = (0.002, 0.005)


def state(cols, i):
    return {"cycle": cols["cycle"][i], "p_kPa": cols["p_kPa"][i], "du_kPa": cols["du_kPa"][i],
            "q_kPa": cols["q_kPa"][i]}


def softening_onset(cols, ratio):
    """The first row whose axial strain since the last reversal exceeds ratio times the first
    cycle's double amplitude (the job's criterion, read at the rows)."""
    cyc, eps = cols["cycle"], cols["eps1"]
    first = [e for c, e in zip(cyc, eps) if c < 1.0]
    da_first = max(first) - min(first)
    reversal, current = None, None
    for i, (c, e) in enumerate(zip(cyc, eps)):
        if c != current:
            current, reversal = c, e
        if c >= 1.0 and abs(e - reversal) > ratio * da_first:
            return state(cols, i)
    return None


def strain_onset(cols, strain):
    for i, e in enumerate(cols["eps1"]):
        if abs(e) > strain:
            return state(cols, i)
    return None


def readings(vsl, db, template, draws):
    runs = []
    for d in range(1, draws + 1):
        job = finished_job_named(db, template % d)
        if not job:
            raise RuntimeError("no finished job %r in %s" % (template % d, db))
        cols = series(vsl, db, job)
        s = summary(db, job)
        runs.append({
            "job": job, "N_liq": s.get("N_liq"), "p0_kPa": s.get("p0_kPa"),
            "own": {"softening_onset": s.get("softening_onset"),
                    "instability": s.get("instability")},
            "softening": {str(r): softening_onset(cols, r) for r in RATIOS},
            "strain": {str(e): strain_onset(cols, e) for e in STRAINS}})
    return runs


def cell(points, key):
    values = [p[key] for p in points if p]
    missing = sum(1 for p in points if not p)
    text = mean_sd(values, "%.0f") if values else "-"
    return text + (" (%d not reached)" % missing if missing else "")


def lead(points, runs):
    """Cycles from the onset to liquefaction, mean over the draws that reached both."""
    v = [r["N_liq"] - p["cycle"] for p, r in zip(points, runs) if p and r["N_liq"] is not None]
    return mean_sd(v, "%.1f") if v else "-"


def table(results):
    rows = ["| test | reading | p' (kPa) | du (kPa) | cycles before N_liq |", "|---|---|---|---|---|"]
    for name, runs in results.items():
        for r in RATIOS:
            pts = [x["softening"][str(r)] for x in runs]
            rows.append("| %s | half cycle > %g x first cycle's DA%s | %s | %s | %s |" % (
                name, r, " (the job's default)" if r == 2 else "", cell(pts, "p_kPa"),
                cell(pts, "du_kPa"), lead(pts, runs)))
        own = [x["own"]["softening_onset"] for x in runs]
        if any(own):  # runs from before the criterion have none
            rows.append("| %s | the job's own softening_onset | %s | %s | %s |" % (
                name, cell(own, "p_kPa"), cell(own, "du_kPa"), lead(own, runs)))
        for e in STRAINS:
            pts = [x["strain"][str(e)] for x in runs]
            rows.append("| %s | \\|eps1\\| > %g %%%s | %s | %s | %s |" % (
                name, 100 * e, " (the job's instability)" if e == 0.005 else "",
                cell(pts, "p_kPa"), cell(pts, "du_kPa"), lead(pts, runs)))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--db", default=os.path.join(ROOT, "docs", "replication", "replication.db"))
    ap.add_argument("--vsl", default=os.path.join(ROOT, "build", "vsl"))
    ap.add_argument("--draws", type=int, default=6)
    ap.add_argument("--md", default=os.path.join(ROOT, "docs", "protocol", "onset_readings.md"))
    ap.add_argument("--json", default=os.path.join(ROOT, "docs", "protocol",
                                                   "onset_readings.json"))
    args = ap.parse_args()
    results = {name: readings(args.vsl, args.db, template, args.draws)
               for name, template in TESTS}
    with open(args.json, "w") as f:
        json.dump(results, f, indent=1)
    lines = ["# The onset of instability under several readings", "",
             "`docs/onset_readings.py` on the runs of [replication.md](../replication.md) "
             "(10 000 spheres, %d draws each; mean +- sd over the draws). The paper: p' ~ 100 "
             "kPa, du ~ 100 kPa (Fig. 13; p0 ~ 200 kPa by p' + du = p0 + q/3)." % args.draws, ""]
    lines += table(results)
    with open(args.md, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())

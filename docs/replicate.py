#!/usr/bin/python3
"""Replicates the reference paper's element tests (Sibille et al. 2021, Table 1 setups) with the
`vsl` CLI and writes docs/replication.md with plots, the paper's numbers beside ours, and the
wall time of every run.

  /usr/bin/python3 docs/replicate.py                      # paper scale: 10 000 spheres, I = 3e-3
  /usr/bin/python3 docs/replicate.py --spheres 2000 --inertial-number 0.005   # a quicker look
  /usr/bin/python3 docs/replicate.py --from-db docs/replication/replication.db  # the page again

Needs the built CLI (bash scripts/build.sh) and python3-matplotlib (Debian package).
"""
import argparse
import concurrent.futures
import csv
import glob
import io
import json
import math
import os
import re
import sqlite3
import statistics
import subprocess
import sys
import threading
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The paper's reported values (Table 1, sections 4.3 and 6).
PAPER = {
    "dense": {"n0": 0.369, "z0": 4.33, "zm0": 1.90, "p0_kPa": 350},
    "loose": {"n0": 0.444, "z0": 4.17, "zm0": 2.73, "p0_kPa": 300},
    "N_liq": 31, "N_liq_spread": "22-43 over six seeds",
    "instability": "p' ~ 100 kPa, du ~ 100 kPa",
}


# The generation's loading rate: the first rung of docs/protocol/generation_rate.md whose
# samples no longer change (at I = 0.01, the default until 2026-12-22, the dense 2C/N was 3.0
# against 4.4 converged). The start n_t is where the search ended at 10 000 spheres.
GENERATION_INERTIAL_NUMBER = 3e-4
START_N_T = {0.01: {"dense": 0.3709, "loose": 0.4465}, 3e-4: {"dense": 0.3691, "loose": 0.4445}}


def setups(spheres, seed, inertial_number=GENERATION_INERTIAL_NUMBER):
    """Section 4.1's recipes as sample_target generations (density x100 at the generation's
    inertial number); draw d has seed `seed` + d."""
    gen_numerics = {"inertial_number": inertial_number, "density_scale": 100}
    start = START_N_T.get(inertial_number, START_N_T[GENERATION_INERTIAL_NUMBER])
    return {
        "dense": {"spheres": spheres, "seed": seed, "target_porosity": start["dense"],
                  "adhesion_kPa": 300, "p0_kPa": 350, "numerics": gen_numerics},
        "loose": {"spheres": spheres, "seed": seed, "target_porosity": start["loose"],
                  "adhesion_kPa": 3000, "p0_kPa": 300, "numerics": gen_numerics},
    }


def tests(numerics, quick):
    strain = 0.05 if quick else 0.2
    t = []
    for p0 in (200, 350, 500):
        t.append(("drained dense p0=%d" % p0, "dense",
                  {"kind": "drained", "p0_kPa": p0, "axial_strain_max": strain}))
    for p0 in (200, 300):
        t.append(("drained loose p0=%d" % p0, "loose",
                  {"kind": "drained", "p0_kPa": p0, "axial_strain_max": strain}))
    for p0 in (200, 279):
        t.append(("undrained loose p0=%d" % p0, "loose",
                  {"kind": "undrained", "p0_kPa": p0, "axial_strain_max": 0.05 if quick else 0.1}))
    for q in (119, 54):
        t.append(("q-constant loose q=%d" % q, "loose",
                  {"kind": "q_constant", "q_kPa": q, "axial_strain_max": 0.1}))
    t.append(("cyclic undrained loose q_cyc=60", "loose",
              {"kind": "cyclic_undrained", "q_cyc_kPa": 60, "max_cycles": 20 if quick else 200}))
    # Fig. 13 as its onset reads (docs/protocol.md: p0 = p' + du - q/3 ~ 200 kPa at CSR 0.1),
    # on the sample made at 300 kPa and unloaded, as Fig. 11's undrained tests
    t.append(("cyclic undrained loose p0=200 q_cyc=40", "loose",
              {"kind": "cyclic_undrained", "p0_kPa": 200, "q_cyc_kPa": 40,
               "max_cycles": 20 if quick else 200}))
    # Fig. 13's amplitude as Fig. 15's experimental line reads it (docs/protocol.md): the test
    # whose experiment liquefied in N = 5 lies at CSR 0.11-0.12 on the line of slope -0.0299
    # through 500-1000 cycles at 0.05; at p0 = 200 kPa (the onset) and at Table 1's 300 kPa
    for p0 in (200, 300):
        t.append(("cyclic undrained loose p0=%d CSR=0.115" % p0, "loose",
                  {"kind": "cyclic_undrained", "p0_kPa": p0, "cyclic_stress_ratio": 0.115,
                   "max_cycles": 20 if quick else 200}))
    t.append(("circular dense p0=500 I2=420", "dense",
              {"kind": "circular", "p0_kPa": 500, "I2_kPa": 420,
               "lode_end_deg": 240 if quick else 600}))
    for _, _, spec in t:
        spec["numerics"] = dict(numerics)
    return t


# CPU seconds of each job run by this script, by name (not known for --from-db)
cpu_times = {}
cpu_lock = threading.Lock()
# CPU seconds per test, the mean over its draws
cpu_by_test = {}
# The stored reason of each job that failed, by name
failures = {}
# The machine's load average when the tests ended (kept in results.json; None when unknown)
run_load = None


def run(vsl, db, spec, workdir, name):
    spec = dict(spec, name=name)
    path = os.path.join(workdir, slug(name) + ".json")
    with open(path, "w") as f:
        json.dump(spec, f, indent=1)
    t0 = time.time()
    # os.wait4 gives this child's own CPU time, which the wall time of jobs run side by side on a
    # shared machine does not
    with open(path + ".out", "w+") as out, open(path + ".err", "w+") as err:
        proc = subprocess.Popen([vsl, "run", path, "--db", db], stdout=out, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read(), err.read()
    os.remove(path + ".out")
    os.remove(path + ".err")
    wall = time.time() - t0
    if proc.returncode != 0:
        # A job that failed is stored with its reason: the page reports it and the run goes on.
        try:
            job_id = job_named(db, name)
        except RuntimeError:
            raise RuntimeError("%s failed: %s" % (name, stderr.strip()[-2000:]))
        print("%s failed: %s" % (name, job_error(db, job_id)), flush=True)
        return job_id, wall
    job_id = int(stdout.strip().split()[-1])
    cpu_times[name] = usage.ru_utime + usage.ru_stime
    return job_id, wall


def summary(db, job_id):
    con = sqlite3.connect(db)
    row = con.execute("select summary from summaries where job_id = ?", (job_id,)).fetchone()
    con.close()
    return json.loads(row[0]) if row else {}


def series(vsl, db, job_id, name="main"):
    out = subprocess.run([vsl, "show", str(job_id), "--db", db, "--csv", name],
                         capture_output=True, text=True, check=True)
    rows = list(csv.reader(io.StringIO(out.stdout)))
    header = [h.split(" ")[0] for h in rows[0]]
    cols = {h: [] for h in header}
    for r in rows[1:]:
        for h, v in zip(header, r):
            cols[h].append(float(v) if v not in ("", "nan") else float("nan"))
    return cols


def plot(name, kind, draws, outdir, summaries=()):
    """One figure per test, every draw's curve overlaid; a cyclic test's softening onset (from
    its summary) is a star on each draw's curves."""
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
    for d, cols in enumerate(draws):
        lab = "draw %d" % (d + 1)
        if kind in ("drained", "undrained", "q_constant"):
            ax[0].plot(cols["eps1"], cols["q_kPa"], label=lab)
            ax[0].set_xlabel("eps1"); ax[0].set_ylabel("q (kPa)")
            if kind == "drained":
                ax[1].plot(cols["eps1"], cols["eps_v"]); ax[1].set_xlabel("eps1"); ax[1].set_ylabel("eps_v")
            else:
                ax[1].plot(cols["p_kPa"], cols["q_kPa"]); ax[1].set_xlabel("p' (kPa)"); ax[1].set_ylabel("q (kPa)")
        elif kind == "cyclic_undrained":
            ax[0].plot(cols["p_kPa"], cols["q_kPa"], lw=0.6, label=lab)
            ax[0].set_xlabel("p' (kPa)"); ax[0].set_ylabel("q (kPa)")
            ax[1].plot(cols["cycle"], cols["du_kPa"], lw=0.6); ax[1].set_xlabel("cycles"); ax[1].set_ylabel("du (kPa)")
            onset = summaries[d].get("softening_onset") if d < len(summaries) else None
            if onset:
                colour = ax[0].lines[-1].get_color()
                ax[0].plot([onset["p_kPa"]], [onset["q_kPa"]], "*", ms=11, color=colour, mec="k", mew=0.5)
                ax[1].plot([onset["cycle"]], [onset["du_kPa"]], "*", ms=11, color=colour, mec="k", mew=0.5)
        else:
            ax[0].plot(cols["dev_x"], cols["dev_y"], label=lab)
            ax[0].set_xlabel("deviatoric strain x"); ax[0].set_ylabel("y")
            ax[1].plot(cols["lode_deg"], cols["eps_v"], ".", ms=2); ax[1].set_xlabel("Lode angle (deg)"); ax[1].set_ylabel("eps_v")
    if len(draws) > 1:
        ax[0].legend(fontsize=7)
    fig.suptitle(name)
    fig.tight_layout()
    fname = slug(name) + ".png"
    fig.savefig(os.path.join(outdir, fname), dpi=90)
    plt.close(fig)
    return fname


def slug(name):
    return name.replace(", ", "_").replace(" ", "_").replace("=", "")


def mean_sd(values, fmt="%.4g"):
    v = [x for x in values if x is not None]
    if not v:
        return "-"
    if len(v) == 1:
        return fmt % v[0]
    return (fmt + " +- %.2g") % (statistics.mean(v), statistics.stdev(v))


def range_text(values):
    """'a to b' of a list of numbers, or 'a' when they are all a."""
    lo, hi = min(values), max(values)
    return "%g" % lo if lo == hi else "%g to %g" % (lo, hi)


def mean(values):
    v = [x for x in values if x is not None]
    return statistics.mean(v) if v else None


def cpu_of(names, test):
    """The test's mean CPU seconds over its draws: of this run's jobs when it ran them (kept
    for the next page), else as stored beside the database."""
    v = [cpu_times[n] for n in names if n in cpu_times]
    if v:
        cpu_by_test[test] = statistics.mean(v)
    return "%.0f" % cpu_by_test[test] if test in cpu_by_test else "-"


def cpu_path(figdir):
    """CPU seconds per job name, beside the database: the database keeps wall times only, and
    a page written again with --from-db or --resume takes the CPU times of the run that ran
    the jobs from here."""
    return os.path.join(figdir, "cpu_s.json")


def load_cpu(figdir):
    if os.path.exists(cpu_path(figdir)):
        with open(cpu_path(figdir)) as f:
            stored = json.load(f)
        cpu_times.update(stored.get("jobs", {}))
        cpu_by_test.update(stored.get("tests", {}))


def save_cpu(figdir):
    """Per job, and per test the mean over its draws (what the page shows)."""
    with open(cpu_path(figdir), "w") as f:
        json.dump({"jobs": cpu_times, "tests": cpu_by_test}, f, indent=1, sort_keys=True)


def steps_of(summaries, with_generation=False):
    """The mean of the tests' own steps. Summaries written before 897fe33 counted their stored
    sample's generation in "steps" as well (with_generation: subtract it)."""
    v = [s["steps"] - (s.get("sample", {}).get("steps", 0) if with_generation else 0)
         for s in summaries if "steps" in s]
    return "{:,}".format(round(statistics.mean(v))).replace(",", " ") if v else "-"


def find_states(args, db, figdir):
    """Each Table 1 state by a sample_target campaign (n_t searched until n0 is within the
    tolerance over the draws): {state: (sample ids per draw, generation summaries, report,
    wall s)}. The campaign specs and reports are kept beside the page."""
    found = {}
    for key, gen in setups(args.spheres, args.seed, args.generation_inertial_number).items():
        spec = {"kind": "sample_target",
                "name": "Table 1 %s state, %d spheres, %d draws" % (key, args.spheres, args.draws),
                "generate": gen,
                "target": {"n0": PAPER[key]["n0"], "n0_tolerance": args.tolerance},
                "draws": args.draws, "max_rounds": 8}
        path = os.path.join(figdir, "sample_target_%s.json" % key)
        report_path = path.replace(".json", ".report.json")
        t0 = time.time()
        ran_now = not args.from_db and not (args.resume and os.path.exists(report_path))
        if ran_now:
            with open(path, "w") as f:
                json.dump(spec, f, indent=1)
            r = subprocess.run([args.vsl, "campaign", path, "--db", db, "--workers",
                                str(args.jobs), "--json", report_path],
                               capture_output=True, text=True)
            if not os.path.exists(report_path):
                raise RuntimeError("%s: %s" % (path, r.stderr.strip()[-2000:]))
        with open(report_path) as f:
            report = json.load(f)
        best = report["sample_target"]["best"]
        gens = [summary(db, j) for j in best["jobs"]]
        wall = sum(job_wall(db, j["id"] if isinstance(j, dict) else j)
                   for j in jobs_of(report)) / max(1, args.jobs)
        found[key] = ([sample_of(db, j) for j in best["jobs"]], gens, report,
                      time.time() - t0 if ran_now else wall)
        print("%s: n_t %.4f -> n0 %s (%s)" % (key, best["target_porosity"],
                                            mean_sd([g["n0"] for g in gens]),
                                            "reached" if report["sample_target"]["reached"]
                                            else "NOT reached"), flush=True)
    return found


def jobs_of(report):
    return [j for p in report["sample_target"]["points"] for j in p["jobs"]]


def job_named(db, name):
    con = sqlite3.connect(db)
    row = con.execute("select id from jobs where json_extract(spec, '$.name') = ? "
                      "order by id desc limit 1", (name,)).fetchone()
    con.close()
    if not row:
        raise RuntimeError("no job named %r in %s" % (name, db))
    return row[0]


def run_all(args, db, figdir, named_specs):
    """Runs (name, spec) pairs, args.jobs at a time (each job on one thread), or finds them in
    --from-db by name; returns {name: (job id, wall s)} and prints each as it ends."""
    def one(item):
        name, spec = item
        if args.from_db:
            job = job_named(db, name)
            return name, (job, job_wall(db, job))
        if args.resume:
            job = finished_job_named(db, name)
            if job:
                return name, (job, job_wall(db, job))
        result = run(args.vsl, db, spec, figdir, name)
        with cpu_lock:
            save_cpu(figdir)
        return name, result
    done = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for name, result in pool.map(one, named_specs):
            done[name] = result
    return done


def finished_job_named(db, name):
    """The last job of that name that ended (done or failed), None if none did."""
    con = sqlite3.connect(db)
    row = con.execute("select id from jobs where json_extract(spec, '$.name') = ? and state in "
                      "('done', 'failed') order by id desc limit 1", (name,)).fetchone()
    con.close()
    return row[0] if row else None


def job_error(db, job_id):
    """The stored reason of a failed job, None for one that did not fail."""
    con = sqlite3.connect(db)
    state, error = con.execute("select state, error from jobs where id = ?", (job_id,)).fetchone()
    con.close()
    return error if state == "failed" else None


def job_wall(db, job_id):
    con = sqlite3.connect(db)
    started, finished = con.execute("select started_ms, finished_ms from jobs where id = ?",
                                    (job_id,)).fetchone()
    con.close()
    return (finished - started) / 1000.0


def sample_of(db, job_id):
    con = sqlite3.connect(db)
    sample_id = con.execute("select id from samples where job_id = ?", (job_id,)).fetchone()[0]
    con.close()
    return sample_id


def fits_both(off, within=5.0):
    """Which reading of Table 1's z0 fits both states within `within` per cent, as words."""
    fit = [name for r, name in (("z0", "2C/N"), ("zm0", "Thornton's zm"))
           if abs(off["dense", r]) <= within and abs(off["loose", r]) <= within]
    if not fit:
        return "neither reading fits both states within %g %%" % within
    return " and ".join(fit) + " fits both states within %g %%" % within


def reading_notes(args, found, results):
    """What the numbers mean, from the numbers."""
    notes = ["## Reading these numbers", ""]
    notes.append(
        "- Scale: %d spheres (the paper: 10 000), %d draw%s, tests at inertial number %g; the "
        "project's default is 3e-3, the cheapest setting whose error stayed below the seed "
        "scatter in [accuracy.md](accuracy.md). Samples are generated at inertial number %g "
        "with density scaling 100 (the default protocol, docs/protocol.md; the generation's "
        "rate ladder is docs/protocol/generation_rate.md); the tests run without it."
        % (args.spheres, args.draws, "" if args.draws == 1 else "s", args.inertial_number,
           args.generation_inertial_number))
    notes.append(
        "- Initial states by construction: `sample_target` searched each state's n_t until n0 "
        "over the draws was within %g of Table 1 (its campaign files and reports are in "
        "replication/); the contact parameters are Table 1's throughout." % args.tolerance)
    notes.append(
        "- Wall time: one thread per job, %d jobs at a time on this machine (%s), which was "
        "shared with other work%s: CPU time is the steadier figure."
        % (args.jobs, os.uname().machine,
           " (load average %s at the end)" % " ".join("%.1f" % v for v in run_load)
           if run_load else ""))
    drained = [w for name, runs, fig in results if name.startswith("drained") for _, w, _ in runs]
    if drained:
        notes.append(
            "- Speed: the paper reports 2 to 4 hours per simulation on one 2.5 GHz core (section "
            "3, cyclic tests longer); here a drained test to %g %% axial strain took %.0f to %.0f s."
            % (5 if args.quick else 20, min(drained), max(drained)))
    off = {}
    for key in ("dense", "loose"):
        gens = found[key][1]
        for reading in ("z0", "zm0"):
            mean = statistics.mean(g[reading] for g in gens)
            off[key, reading] = 100 * (mean / PAPER[key]["z0"] - 1)
    notes.append(
        "- Coordination: `z0` is 2C/N (every particle) and `zm0` Thornton's (rattlers and single "
        "contacts out). Against Table 1's z0, 2C/N is off by %+.1f %% (dense) and %+.1f %% "
        "(loose), Thornton's zm by %+.1f %% and %+.1f %%: %s (docs/protocol.md has every "
        "variant's); what the paper's z0m (below its z0) counts remains open."
        % (off["dense", "z0"], off["loose", "z0"], off["dense", "zm0"], off["loose", "zm0"],
           fits_both(off)))
    for name, error in sorted(failures.items()):
        notes.append("- **%s failed** (stored with its reason, left out of the means): %s"
                     % (name, error))
    notes.append(
        "- Fig. 13's amplitude is not in the text. The tests at CSR = q_cyc/(2 p0) = 0.115 read "
        "it from Fig. 15's experimental line (slope -0.0299, 500 to 1000 cycles at 0.05) at its "
        "experiment's N = 5, and p0 = 200 kPa from the onset's p' + du = p0 + q/3 ([protocol.md]"
        "(protocol.md), \"Fig. 13's amplitude\"); the tests at 0.1 are the issue's earlier "
        "reading. The paper's N_liq is compared with each.")
    leads = {key: [s["N_liq"] - s[key]["cycle"] for name, runs, _ in results
                   if name.startswith("cyclic") for s, _, _ in runs
                   if s and s.get(key) and s.get("N_liq") is not None] for key, _ in ONSETS}
    if all(leads.values()):
        notes.append(
            "- The onset: the text gives no criterion for its \"initiation threshold of the "
            "instability\". The summaries mark two points: `softening_onset`, where a half "
            "cycle's axial strain since its reversal first exceeds twice the first cycle's "
            "double amplitude (its secant stiffness halved against the first cycle's), %s "
            "cycles before N_liq on these runs; and `instability`, the first |eps1| > 0.5 %%, "
            "%s cycles before, inside the collapse itself. [protocol.md](protocol.md) (\"The "
            "onset\") has the readings between and what each threshold gives."
            % (range_text(leads["softening_onset"]), range_text(leads["instability"])))
    for name, draws, _ in slower_rate_results(os.path.join(args.out, "replication", "rate")):
        notes.append("- %s, on the same samples (replication/rate/): N_liq %s, against the "
                     "default rate's above." % (name, mean_sd([r["N_liq"] for r, _, _ in draws],
                                                            "%.3g")))
    notes.append(
        "- The cyclic numbers against the paper (N_liq, the onset, the curve's slope) are what "
        "the preparation's open choices move at a fixed n0 and contact law: "
        "[protocol.md](protocol.md) measures each (at 2000 spheres the paper's N_liq lies "
        "between the kept bond of Eqs. 10-12, this page's protocol, and the bond lost at the "
        "first slip).")
    notes.append(
        "- The cyclic tests run at the tests' inertial number (%g). At the default 3e-3 a "
        "10 000-sphere sample's N_liq at q_cyc/(2 p0) = 0.1 is 0.71 to 0.79 of a rate-converged "
        "run's (I = 3e-4) on every sample of [accuracy.md](accuracy.md)'s cyclic study (samples "
        "generated at I = 0.01): below "
        "the seed scatter, so the default, but a mean over draws is about 24 %% low; I = 1e-3 "
        "gives 0.89 to 0.93 at 2.3x the steps. The cyclic test reverses at q_cyc since "
        "b1fb815 (before, q ran past it by up to a 50-step chunk: 1.18 q_cyc at 3e-3)."
        % args.inertial_number)
    if not os.path.exists(args.liquefaction):
        notes.append(
            "- The slope of the liquefaction curve over amplitudes and draws is a campaign "
            "(--liquefaction-spec), not run for this page.")
    return notes


def slower_rate_results(ratedir):
    """The page's tests rerun at a slower rate (job files and their results.json in ratedir, run
    apart), as run_and_gather's results: [(test, [(run, wall s, draw name)], None)], by test name
    (the draw left out) in order of appearance. A run holds N_liq and the onsets."""
    path = os.path.join(ratedir, "results.json")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        runs = json.load(f)["runs"]
    by_test = {}
    for r in runs:
        by_test.setdefault(re.sub(r", draw \d+", "", r["name"]), []).append(
            (r, r.get("wall_s"), r["name"]))
    return [(name, draws, None) for name, draws in by_test.items()]


def long_cyclic_specs(args, sub=""):
    """The smallest amplitude's job files, one per seed (csr*_seed*.json, not their summaries);
    sub="rate": the same amplitude at other loading rates, beside the page's runs."""
    return sorted(p for p in glob.glob(os.path.join(args.long_cyclic_dir, sub, "csr*_seed*.json"))
                  if not p.endswith(".summary.json"))


def summary_path(spec_path):
    return spec_path.replace(".json", ".summary.json")


def store_long_cyclic(args, db):
    """The smallest amplitude's jobs found in the database they ran in (by name), as the page
    reads them: a summary file beside each job file."""
    for path in long_cyclic_specs(args) + long_cyclic_specs(args, "rate"):
        with open(path) as f:
            spec = json.load(f)
        job = finished_job_named(db, spec["name"])
        if not job:
            continue
        with open(summary_path(path), "w") as f:
            json.dump({"cyclic_stress_ratio": spec["cyclic_stress_ratio"],
                       "seed": spec["sample"]["generate"]["seed"],
                       "spec_file": os.path.relpath(path, ROOT), "wall_s": job_wall(db, job),
                       "error": job_error(db, job), "summary": summary(db, job)}, f, indent=1)


def read_long_runs(args, sub=""):
    """The summaries written beside the smallest amplitude's job files (store_long_cyclic),
    each with its job file's spec under "spec"."""
    runs = []
    for path in long_cyclic_specs(args, sub):
        if not os.path.exists(summary_path(path)):
            continue
        with open(summary_path(path)) as f:
            run = json.load(f)
        with open(path) as f:
            run["spec"] = json.load(f)
        runs.append(run)
    return runs


def long_run_result(run):
    """(what a long cyclic run ended in, the page's account of it)."""
    if run.get("error"):
        return "failed: " + run["error"], "failed: " + run["error"]
    s = run["summary"]
    result = ("liquefied at N = %g" % s["N_liq"] if s.get("liquefied")
              else "no liquefaction in %g cycles" % s.get("cycles_run"))
    return result, "%s; lowest p'/p0 %.3f; %s steps, %.0f min of wall time on one thread" % (
        result, s["p_min_kPa"] / s["p0_kPa"], "{:,}".format(s["steps"]).replace(",", " "),
        run["wall_s"] / 60)


def fit_log10(points):
    """Least squares of q_cyc/(2 p0) against log10 N over (amplitude, N) points: (slope, r2),
    as the campaign's own regression over all its runs."""
    xs = [math.log10(n) for _, n in points]
    ys = [a for a, _ in points]
    return statistics.linear_regression(xs, ys).slope, statistics.correlation(xs, ys) ** 2


def slope_over(lo, hi, points):
    """(range, runs, slope, r2) of the regression over the points with lo <= amplitude <= hi,
    or None when they hold fewer than two amplitudes."""
    pts = [(a, n) for a, n in points if lo <= a <= hi]
    if len({a for a, _ in pts}) < 2:
        return None
    return ((lo, hi), len(pts)) + fit_log10(pts)


# The amplitude ranges the text admits for Fig. 15's model runs (docs/protocol.md, "Fig. 15's
# slope"): from Fig. 13's N = 31 at about 0.115 down to where N is some ten times the
# experiments' 500-1000 cycles at 0.05.
PAPER_RANGES = ((0.08, 0.1), (0.065, 0.1), (0.065, 0.125))


def slopes_by_range(amplitudes, points):
    """The slope over each pair of neighbouring amplitudes, and over each of PAPER_RANGES that
    the amplitudes span: the curve is not a straight line in log N, so a slope is a statement
    about an amplitude range."""
    pairs = [slope_over(a, b, points) for a, b in zip(amplitudes, amplitudes[1:])]
    paper = [slope_over(lo, hi, points) for lo, hi in PAPER_RANGES
             if lo in amplitudes and hi in amplitudes]
    return [r for r in pairs if r], [r for r in paper if r]


def low_end_runs(args):
    """The runs of Fig. 15's low end, run apart from the campaign (docs/liquefaction_n0_10000/
    csr*.json beside the campaign's report, each with its campaign file)."""
    runs, files = [], []
    for path in sorted(glob.glob(os.path.join(os.path.dirname(args.liquefaction), "csr*.json"))):
        if "_seed" in os.path.basename(path):
            continue  # the smallest amplitude's job files (long_cyclic_specs)
        with open(path) as f:
            extra = json.load(f)
        runs += extra["runs"]
        files.append(extra["campaign_file"])
    return runs, files


def liquefaction_curve(args):
    """Fig. 15 and the smallest amplitude, run by their own files (a liquefaction_curve
    campaign and one long cyclic job, their reports kept beside them): (rows for the table
    against the paper, the page's section), or ([], []) when they have not been run."""
    if not os.path.exists(args.liquefaction):
        return [], []
    with open(args.liquefaction) as f:
        report = json.load(f)
    liq = report["liquefaction"]
    reg = liq.get("regression") or {}
    spec = report["spec"]
    seeds = spec["seeds"]
    low_runs, low_files = low_end_runs(args)
    all_runs = liq["runs"] + low_runs
    amplitudes = sorted(set(spec["amplitudes"]) | {r["amplitude"] for r in low_runs})
    by = {(r["amplitude"], r["seed"]): r for r in all_runs}
    rel = os.path.relpath(os.path.dirname(args.liquefaction), args.out)

    def cell(r):
        if r is None:
            return "-"
        if r.get("state", "done") != "done":
            return r.get("state", "-")
        if r.get("liquefied"):
            return "%g" % r["N_liq"]
        return "none in %g" % r.get("cycles_run", spec["max_cycles"])
    sec = ["## The liquefaction curve (Fig. 15)", "",
           "`vsl campaign %s` (%d seeds, the loose state's generation at n_t %.4f, up to %d "
           "cycles, liquefaction at p'/p0 < 0.05): N_liq per seed and amplitude." % (
               os.path.relpath(args.liquefaction_spec, ROOT), len(seeds),
               spec["sample"]["generate"]["target_porosity"], spec["max_cycles"]), "",
           "| q_cyc/(2 p0) | " + " | ".join("seed %d" % x for x in seeds) + " | mean N |",
           "|---|" + "---|" * (len(seeds) + 1)]
    for a in amplitudes:
        runs = [by.get((a, x)) for x in seeds]
        n = [r["N_liq"] for r in runs if r and r.get("liquefied")]
        sec.append("| %g | %s | %s |" % (a, " | ".join(cell(r) for r in runs), mean_sd(n, "%.3g")))
    rows = []
    if reg:
        sec += ["", "Regression over the %d runs that liquefied: q_cyc/(2 p0) = %.4f %+.4f log10 N "
                "(r2 %.2f); the paper: slope -0.0365 (its model), -0.0299 (experiments)."
                % (reg["points"], reg["intercept"], reg["slope"], reg["r2"]), ""]
        rows.append("| liquefaction curve slope (Fig. 15) | -0.0365 | %.4f (%d runs, %d seeds) | "
                    "%+.0f %% |" % (reg["slope"], reg["points"], len(seeds),
                                    100 * (reg["slope"] / -0.0365 - 1)))
        if low_runs:
            sec += ["The amplitudes below the campaign's were run apart (%s, up to 2000 cycles; "
                    "their runs are in %s); the regression above is the campaign's own." % (
                        ", ".join("`vsl campaign %s`" % f for f in low_files),
                        os.path.relpath(os.path.dirname(args.liquefaction), args.out)), ""]
        points = [(r["amplitude"], r["N_liq"]) for r in all_runs if r.get("liquefied")]
        pairs, paper_ranges = slopes_by_range(amplitudes, points)
        sec += ["The curve bends: its slope over neighbouring amplitudes (the regression over "
                "the runs between them that liquefied) steepens with the amplitude, so which "
                "amplitudes a fit spans decides its slope. The paper does not list its "
                "amplitudes in the text ([protocol.md](protocol.md), \"Fig. 15's slope\", has "
                "the curve's low end at 0.065).", "",
                "| q_cyc/(2 p0) range | runs | slope | r2 | against -0.0365 |", "|---|---|---|---|---|"]
        for (lo, hi), n, slope, r2 in pairs + [r for r in paper_ranges if r not in pairs]:
            sec.append("| %g-%g | %d | %.4f | %.2f | %+.0f %% |" % (
                lo, hi, n, slope, r2, 100 * (slope / -0.0365 - 1)))
        sec.append("")
        for (lo, hi), n, slope, _ in paper_ranges:
            rows.append("| liquefaction curve slope over q_cyc/(2 p0) %g-%g | -0.0365 | %.4f "
                        "(%d runs) | %+.0f %% |" % (lo, hi, slope, n, 100 * (slope / -0.0365 - 1)))
    svg = os.path.join(os.path.dirname(args.liquefaction), "curve.svg")
    if os.path.exists(svg):
        sec += ["![liquefaction curve](%s)" % os.path.join(rel, "curve.svg"), ""]
    long_runs = read_long_runs(args)
    results = []
    for long_run in long_runs:
        result, text = long_run_result(long_run)
        sec.append("- The smallest amplitude, q_cyc/(2 p0) = %g, on seed %d's sample (`vsl run %s`): "
                   "%s." % (long_run["cyclic_stress_ratio"], long_run["seed"],
                            long_run["spec_file"], text))
        results.append((long_run["seed"], result, bool(long_run["summary"].get("liquefied"))))
    for run in read_long_runs(args, "rate"):
        sec.append("- The same on seed %d's sample at inertial number %g (`vsl run %s`; the runs "
                   "above are at the tests' %g): %s." % (
                       run["seed"], run["spec"].get("numerics", {}).get("inertial_number"),
                       run["spec_file"], args.inertial_number, long_run_result(run)[1]))
    if long_runs:
        sec.append("")
        rows.append("| q_cyc/(2 p0) = %g | no liquefaction in 10 000 cycles | %s | %s |" % (
            long_runs[0]["cyclic_stress_ratio"],
            "; ".join("seed %d: %s" % (seed, r) for seed, r, _ in results),
            "agrees within the cycles run" if not any(l for _, _, l in results) else "differs"))
    return rows, sec


# The cyclic summaries' two readings of the paper's "initiation threshold of the instability"
# (section 6.3): the key and what it marks.
ONSETS = (("softening_onset", "a half cycle's secant stiffness halved"),
          ("instability", "\\|eps1\\| > 0.5 %"))  # escaped: the text goes in a table


def against_paper(found, results):
    """The issue's comparison: paper value, ours (mean, spread over draws), difference."""
    rows = ["## Against the paper", "",
            "| quantity | paper | ours (mean +- sd over draws) | difference |", "|---|---|---|---|"]

    def row(what, paper, values, fmt="%.4g"):
        m = mean(values)
        diff = "-" if m is None or paper is None else ("%+.3g" % (m - paper))
        rows.append("| %s | %s | %s | %s |" % (what, "-" if paper is None else fmt % paper,
                                               mean_sd(values, fmt), diff))
    for key in ("dense", "loose"):
        gens = found[key][1]
        p = PAPER[key]
        row("%s n0" % key, p["n0"], [g["n0"] for g in gens], "%.4f")
        row("%s z0 read as 2C/N (`z0`)" % key, p["z0"], [g["z0"] for g in gens], "%.3g")
        row("%s z0 read as Thornton's zm (`zm0`)" % key, p["z0"], [g["zm0"] for g in gens], "%.3g")
    for name, runs, fig in results:
        if not name.startswith("cyclic"):
            continue
        ss = [s for s, _, _ in runs if s]
        n = [s.get("N_liq") for s in ss]
        rows.append("| N_liq, %s | 31 (22-43) | %s (per draw: %s) | %s |" % (
            name, mean_sd(n, "%.3g"), ", ".join("%g" % v if v is not None else "none in %g" %
                                                s.get("cycles_run", 0) for v, s in zip(n, ss)),
            "-" if mean(n) is None else "%+.3g" % (mean(n) - 31)))
        for key, reading in ONSETS:
            onset = [s.get(key) or {} for s in ss]
            if not any(onset):
                continue  # runs from before the reading
            for what in ("p'", "du"):
                row("onset (%s), %s: %s (kPa)" % (reading, name, what), 100,
                    [o.get("p_kPa" if what == "p'" else "du_kPa") for o in onset], "%.0f")
    rows.append("")
    return rows


def run_and_gather(args, db, figdir, numerics):
    """Runs (or finds in the database) the states and the tests: (found, results), where
    results is [(test name, [(summary, wall s, draw name)], figure file)]."""
    found = find_states(args, db, figdir)
    planned = tests(numerics, args.quick)

    def draw_name(name, d):
        return name if args.draws == 1 else "%s, draw %d" % (name, d + 1)
    named = []
    for name, state, spec in planned:
        for d, sample_id in enumerate(found[state][0]):
            named.append((draw_name(name, d), dict(spec, sample={"id": sample_id})))
    ran = run_all(args, db, figdir, named)
    results = []
    for name, state, spec in planned:
        runs = []
        for d in range(len(found[state][0])):
            job, wall = ran[draw_name(name, d)]
            error = job_error(db, job)
            if error:
                failures[draw_name(name, d)] = error
            runs.append(({} if error else summary(db, job), wall, draw_name(name, d)))
        fig = plot(name, spec["kind"], [series(args.vsl, db, ran[n][0]) for r, _, n in runs if r],
                   figdir, [r for r, _, _ in runs if r])
        results.append((name, runs, fig))
        print("%s: done in %s s" % (name, mean_sd([w for _, w, _ in runs], "%.1f")), flush=True)
    return found, results


def results_path(figdir):
    return os.path.join(figdir, "results.json")


def save_results(figdir, found, results):
    """What the page is written from, kept beside it (the database is not): --from-results
    writes the page again without the database."""
    with open(results_path(figdir), "w") as f:
        json.dump({"load_average": run_load,
                   "states": {k: {"sample_ids": sids, "generations": gens, "search_wall_s": wall}
                              for k, (sids, gens, _, wall) in found.items()},
                   "tests": [{"name": name, "figure": fig,
                              "draws": [{"name": n, "summary": r, "wall_s": w,
                                         "error": failures.get(n)} for r, w, n in runs]}
                             for name, runs, fig in results]}, f, indent=1)


def load_results(figdir):
    """(found, results) as save_results kept them; the states' reports are the campaign
    reports beside them."""
    global run_load
    with open(results_path(figdir)) as f:
        saved = json.load(f)
    run_load = saved.get("load_average")
    found = {}
    for key, st in saved["states"].items():
        with open(os.path.join(figdir, "sample_target_%s.report.json" % key)) as f:
            report = json.load(f)
        found[key] = (st["sample_ids"], st["generations"], report, st["search_wall_s"])
    results = []
    for t in saved["tests"]:
        for d in t["draws"]:
            if d["error"]:
                failures[d["name"]] = d["error"]
        results.append((t["name"], [(d["summary"], d["wall_s"], d["name"]) for d in t["draws"]],
                        t["figure"]))
    return found, results


def main():
    global run_load
    ap = argparse.ArgumentParser()
    ap.add_argument("--spheres", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--draws", type=int, default=1, help="samples per state (seeds)")
    ap.add_argument("--tolerance", type=float, default=0.003, help="on n0, over the draws")
    ap.add_argument("--inertial-number", type=float, default=3e-3)
    ap.add_argument("--generation-inertial-number", type=float,
                    default=GENERATION_INERTIAL_NUMBER)
    ap.add_argument("--steps-include-generation", action="store_true",
                    help="the database's test summaries were written before 897fe33, when a "
                    "test's steps counted its sample's generation too: subtract it")
    ap.add_argument("--quick", action="store_true", help="shorter paths (5 %% strain, 20 cycles)")
    ap.add_argument("--vsl", default=os.path.join(ROOT, "build", "vsl"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    ap.add_argument("--jobs", type=int, default=2,
                    help="jobs run at a time, each on one thread (default 2: this project's machines)")
    ap.add_argument("--resume", action="store_true",
                    help="keep the database of an interrupted run with the same arguments and "
                    "run only the jobs it has not ended")
    ap.add_argument("--from-db", help="write the page from the database of an earlier run of "
                    "this script with the same arguments (its jobs found by name)")
    ap.add_argument("--from-results", action="store_true",
                    help="write the page again from replication/results.json, which every run "
                    "writes (no database needed; the figures are not redrawn)")
    ap.add_argument("--liquefaction-spec",
                    default=os.path.join(ROOT, "docs", "campaigns", "liquefaction_n0_10000.json"),
                    help="the Fig. 15 campaign file (run apart: vsl campaign FILE --json REPORT)")
    ap.add_argument("--liquefaction",
                    default=os.path.join(ROOT, "docs", "liquefaction_n0_10000", "campaign.json"),
                    help="that campaign's report; the page has the section when it exists")
    ap.add_argument("--long-cyclic-dir", default=os.path.join(ROOT, "docs", "liquefaction_n0_10000"),
                    help="the smallest amplitude's job files (csr*_seed*.json), run apart, and "
                    "their summaries beside them (*.summary.json)")
    ap.add_argument("--long-cyclic-db", action="append", default=[],
                    help="a database that `vsl run FILE --db DB` stored such jobs in: their "
                    "summaries are written first (repeatable)")
    args = ap.parse_args()
    for db in args.long_cyclic_db:
        store_long_cyclic(args, db)
    figdir = os.path.join(args.out, "replication")
    os.makedirs(figdir, exist_ok=True)
    db = args.from_db or os.path.join(figdir, "replication.db")
    if not (args.from_db or args.resume or args.from_results) and os.path.exists(db):
        os.remove(db)
        # the job files of an earlier run (the figures are written again; fig5.png is not ours)
        for f in os.listdir(figdir):
            if f.endswith(".json"):
                os.remove(os.path.join(figdir, f))
    numerics = {"inertial_number": args.inertial_number, "records": 200}

    if args.from_db or args.resume or args.from_results:
        load_cpu(figdir)
    if args.from_results:
        found, results = load_results(figdir)
    else:
        found, results = run_and_gather(args, db, figdir, numerics)
        if not args.from_db:
            run_load = os.getloadavg()
        save_results(figdir, found, results)

    md = ["# Replication of the reference paper's element tests", "",
          "Produced by `docs/replicate.py --spheres %d --draws %d --inertial-number %g "
          "--generation-inertial-number %g%s` on %s "
          "(%s)." % (args.spheres, args.draws, args.inertial_number,
                     args.generation_inertial_number,
                     (" --quick" if args.quick else "") +
                     (" --steps-include-generation" if args.steps_include_generation else ""),
                     time.strftime("%Y-%m-%d"), os.uname().machine), "",
          "The paper used 10 000 spheres and six draws; runs with fewer spheres scatter more and "
          "are cheaper. Wall and CPU times are per job (one thread), %d jobs at a time; with "
          "several draws, the mean over them." % args.jobs, "",
          "**The headline table against the paper under the readings of "
          "[readings.md](readings.md) is [headline.md](headline.md)** (`docs/headline.py`); this "
          "page's tests run at the cheap rate and on the readings before them.", ""]
    liquefaction_rows, liquefaction_section = liquefaction_curve(args)
    md += against_paper(found, results + slower_rate_results(
        os.path.join(figdir, "rate")))[:-1] + liquefaction_rows + [""]
    md += ["## Initial states (Table 1)", "",
           "| setup | n_t found | n0 paper | n0 ours | z0 paper | z0 ours (2C/N) | zm0 ours (Thornton) "
           "| zm0 paper | search: generations | search wall (s) |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for key, (sids, gens, report, wall) in found.items():
        p = PAPER[key]
        st = report["sample_target"]
        md.append("| %s (p0 = %d kPa) | %.4f%s | %.3f | %s | %.2f | %s | %s | %.2f | %d | %.0f |" % (
            key, p["p0_kPa"], st["best"]["target_porosity"], "" if st["reached"] else " (not reached)",
            p["n0"], mean_sd([g["n0"] for g in gens], "%.4f"), p["z0"],
            mean_sd([g["z0"] for g in gens], "%.3g"), mean_sd([g["zm0"] for g in gens], "%.3g"),
            p["zm0"], len(jobs_of(report)), wall))
    md += ["", "## Tests", "",
           "| test | q peak (kPa) | eps1 at peak | eps_v end | p end (kPa) | notes | steps | wall (s) | CPU (s) |",
           "|---|---|---|---|---|---|---|---|---|"]
    for name, runs, fig in results:
        ss = [s for s, _, _ in runs if s]
        failed = ["%s: %s" % (n, failures[n]) for _, _, n in runs if n in failures]
        if not ss:
            md.append("| %s | failed: %s | | | | | | | |" % (name, "; ".join(failed)))
            continue
        s = ss[0]
        note = ""
        if "N_liq" in s:
            note = "N_liq = %s (paper: %d, %s)" % (
                ", ".join(str(x.get("N_liq")) for x in ss), PAPER["N_liq"], PAPER["N_liq_spread"])
        if "dilation_peak" in s:
            note = "dilation peak at p = %s kPa; collapsed: %s" % (
                mean_sd([x["dilation_peak"]["p_kPa"] for x in ss], "%.0f"),
                ", ".join(str(x.get("collapsed")) for x in ss))
        if "max_i2_error" in s:
            note = "max abs(p - p0)/p0 = %.3g, max abs(I2 - I2t)/I2t = %.3g" % (
                max(x["max_p_error"] for x in ss), max(x["max_i2_error"] for x in ss))
        if failed:
            note = (note + "; " if note else "") + "failed: " + "; ".join(failed)
        md.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            name, mean_sd([x["q_peak_kPa"] for x in ss], "%.1f"),
            mean_sd([x["eps1_at_q_peak"] for x in ss], "%.4f"),
            mean_sd([x["eps_v_end"] for x in ss], "%.4f"), mean_sd([x["p_end_kPa"] for x in ss], "%.1f"),
            note, steps_of(ss, args.steps_include_generation), mean_sd([w for _, w, _ in runs], "%.1f"),
            cpu_of([n for _, _, n in runs], name)))
    md += [""] + liquefaction_section
    md += ["## Curves", ""]
    for name, runs, fig in results:
        md.append("![%s](replication/%s)" % (name, fig))
    md += [""] + reading_notes(args, found, results)
    if not (args.from_db or args.from_results):
        save_cpu(figdir)
    with open(os.path.join(args.out, "replication.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("wrote", os.path.join(args.out, "replication.md"))


if __name__ == "__main__":
    sys.exit(main())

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
import io
import json
import os
import sqlite3
import subprocess
import sys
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


def setups(spheres, seed):
    gen_numerics = {"inertial_number": 0.01, "density_scale": 100}
    return {
        "dense": {"kind": "generate", "spheres": spheres, "seed": seed, "target_porosity": 0.37,
                  "adhesion_kPa": 300, "p0_kPa": 350, "numerics": gen_numerics},
        "loose": {"kind": "generate", "spheres": spheres, "seed": seed, "target_porosity": 0.46,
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
    t.append(("circular dense p0=500 I2=420", "dense",
              {"kind": "circular", "p0_kPa": 500, "I2_kPa": 420,
               "lode_end_deg": 240 if quick else 600}))
    for _, _, spec in t:
        spec["numerics"] = dict(numerics)
    return t


# CPU seconds of each job run by this script, by name (not known for --from-db)
cpu_times = {}


def run(vsl, db, spec, workdir, name):
    spec = dict(spec, name=name)
    path = os.path.join(workdir, name.replace(" ", "_").replace("=", "") + ".json")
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
        raise RuntimeError("%s failed: %s" % (name, stderr.strip()[-2000:]))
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


def plot(name, kind, cols, outdir):
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
    if kind in ("drained", "undrained", "q_constant"):
        ax[0].plot(cols["eps1"], cols["q_kPa"]); ax[0].set_xlabel("eps1"); ax[0].set_ylabel("q (kPa)")
        if kind == "drained":
            ax[1].plot(cols["eps1"], cols["eps_v"]); ax[1].set_xlabel("eps1"); ax[1].set_ylabel("eps_v")
        else:
            ax[1].plot(cols["p_kPa"], cols["q_kPa"]); ax[1].set_xlabel("p' (kPa)"); ax[1].set_ylabel("q (kPa)")
    elif kind == "cyclic_undrained":
        ax[0].plot(cols["p_kPa"], cols["q_kPa"], lw=0.6); ax[0].set_xlabel("p' (kPa)"); ax[0].set_ylabel("q (kPa)")
        ax[1].plot(cols["cycle"], cols["du_kPa"], lw=0.6); ax[1].set_xlabel("cycles"); ax[1].set_ylabel("du (kPa)")
    else:
        ax[0].plot(cols["dev_x"], cols["dev_y"]); ax[0].set_xlabel("deviatoric strain x"); ax[0].set_ylabel("y")
        ax[1].plot(cols["lode_deg"], cols["eps_v"], ".", ms=2); ax[1].set_xlabel("Lode angle (deg)"); ax[1].set_ylabel("eps_v")
    fig.suptitle(name)
    fig.tight_layout()
    fname = name.replace(" ", "_").replace("=", "") + ".png"
    fig.savefig(os.path.join(outdir, fname), dpi=90)
    plt.close(fig)
    return fname


def cpu_of(name):
    return "%.0f" % cpu_times[name] if name in cpu_times else "-"


def steps_of(s):
    return "{:,}".format(s["steps"]).replace(",", " ") if "steps" in s else "-"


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
        return name, run(args.vsl, db, spec, figdir, name)
    done = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for name, result in pool.map(one, named_specs):
            done[name] = result
    return done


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


def reading_notes(args, samples, results):
    """What the numbers mean, from the numbers."""
    loose = samples["loose"][1]
    notes = ["## Reading these numbers", ""]
    notes.append(
        "- Scale: %d spheres (the paper: 10 000) at inertial number %g; the project's default is "
        "3e-3, the cheapest setting whose error stayed below the seed scatter in "
        "[accuracy.md](accuracy.md). Samples are generated with density scaling 100; the tests "
        "run without it. One seed (%d): the paper's spread between seeds is not reproduced here."
        % (args.spheres, args.inertial_number, args.seed))
    notes.append(
        "- Wall time: one thread per run; the machine (%s) was shared with other work, so a run "
        "may have had less than a core (load average %s at the end)." % (
            os.uname().machine, " ".join("%.1f" % v for v in os.getloadavg())))
    drained = [wall for name, s, wall, fig in results if name.startswith("drained")]
    if drained:
        notes.append(
            "- Speed: the paper reports 2 to 4 hours per simulation on one 2.5 GHz core (section "
            "3, cyclic tests longer); here a drained test to %g %% axial strain took %.0f to %.0f s."
            % (5 if args.quick else 20, min(drained), max(drained)))
    notes.append(
        "- Loose state: our loose recipe (n_t = 0.46, sigma_A = 3 MPa) gives n0 = %.3f against the "
        "paper's 0.444; with n0 near 0.444 our undrained tests did not liquefy statically, so "
        "the looser state is used. The contact parameters are Table 1's throughout." % loose["n0"])
    notes.append(
        "- Coordination: our z0 counts every particle (2C/N) and zm0 is Thornton's (rattlers "
        "out). The paper's z0 is close to our zm0 and its zm0 below its z0, which Thornton's "
        "definition cannot give, so its columns may use the other convention. How z0 depends on "
        "the adhesion of the compaction (Fig. 5) is in [fig5.md](fig5.md).")
    for name, s, wall, fig in results:
        if "N_liq" in s:
            inst = s.get("instability") or {}
            notes.append(
                "- Cyclic test: N_liq = %s against the paper's 31 (22-43 over six seeds), one seed, "
                "q_cyc = 60 kPa; the onset of instability came at p' = %s kPa, du = %s kPa (the "
                "paper: about 100 and 100). The slope of the liquefaction curve over amplitudes "
                "and seeds is a campaign: [liquefaction.md](liquefaction.md)." % (
                    s.get("N_liq"), "%.0f" % inst["p_kPa"] if "p_kPa" in inst else "?",
                    "%.0f" % inst["du_kPa"] if "du_kPa" in inst else "?"))
    return notes


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spheres", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--inertial-number", type=float, default=3e-3)
    ap.add_argument("--quick", action="store_true", help="shorter paths (5 %% strain, 20 cycles)")
    ap.add_argument("--vsl", default=os.path.join(ROOT, "build", "vsl"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    ap.add_argument("--jobs", type=int, default=2,
                    help="jobs run at a time, each on one thread (default 2: this project's machines)")
    ap.add_argument("--from-db", help="write the page from the database of an earlier run of "
                    "this script with the same arguments (its jobs found by name)")
    args = ap.parse_args()
    figdir = os.path.join(args.out, "replication")
    os.makedirs(figdir, exist_ok=True)
    db = args.from_db or os.path.join(figdir, "replication.db")
    if not args.from_db and os.path.exists(db):
        os.remove(db)
    numerics = {"inertial_number": args.inertial_number, "records": 200}

    samples = {}
    made = run_all(args, db, figdir, [("generate " + key, spec) for key, spec in
                                      setups(args.spheres, args.seed).items()])
    for key in setups(args.spheres, args.seed):
        job, wall = made["generate " + key]
        s = summary(db, job)
        samples[key] = (sample_of(db, job), s, wall)
        print("%s: n0 %.3f z0 %.2f zm0 %.2f (%.0f s)" % (key, s["n0"], s["z0"], s["zm0"], wall), flush=True)

    planned = tests(numerics, args.quick)
    for name, sample, spec in planned:
        spec["sample"] = {"id": samples[sample][0]}
    ran = run_all(args, db, figdir, [(name, spec) for name, _, spec in planned])
    results = []
    for name, sample, spec in planned:
        job, wall = ran[name]
        s = summary(db, job)
        fig = plot(name, spec["kind"], series(args.vsl, db, job), figdir)
        results.append((name, s, wall, fig))
        print("%s: done in %.0f s" % (name, wall), flush=True)

    md = ["# Replication of the reference paper's element tests", "",
          "Produced by `docs/replicate.py --spheres %d --inertial-number %g%s` on %s (%s)." % (
              args.spheres, args.inertial_number, " --quick" if args.quick else "",
              time.strftime("%Y-%m-%d"), os.uname().machine), "",
          "The paper used 10 000 spheres; runs with fewer spheres scatter more and are cheaper. "
          "Wall times are for one thread per job on this machine, %d jobs at a time." % args.jobs, "",
          "## Initial states (Table 1)", "",
          "| setup | n0 paper | n0 ours | z0 paper | z0 ours | zm0 paper | zm0 ours | steps | wall (s) | CPU (s) |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    for key, (sid, s, wall) in samples.items():
        p = PAPER[key]
        md.append("| %s (p0 = %d kPa) | %.3f | %.3f | %.2f | %.2f | %.2f | %.2f | %s | %.0f | %s |" % (
            key, p["p0_kPa"], p["n0"], s["n0"], p["z0"], s["z0"], p["zm0"], s["zm0"],
            steps_of(s), wall, cpu_of("generate " + key)))
    md += ["", "## Tests", "", "| test | q peak (kPa) | eps1 at peak | eps_v end | p end (kPa) | notes | steps | wall (s) | CPU (s) |",
           "|---|---|---|---|---|---|---|---|---|"]
    for name, s, wall, fig in results:
        note = ""
        if "N_liq" in s:
            inst = s.get("instability") or {}
            where = ", ".join("%s = %.3g" % (k, v) for k, v in sorted(inst.items())) or "none"
            note = "N_liq = %s (paper: %d, %s); instability at %s (paper: %s)" % (
                s.get("N_liq"), PAPER["N_liq"], PAPER["N_liq_spread"], where, PAPER["instability"])
        if "dilation_peak" in s:
            note = "dilation peak at p = %.0f kPa, eps_v = %.4f; collapsed: %s" % (
                s["dilation_peak"]["p_kPa"], s["dilation_peak"]["eps_v"], s.get("collapsed"))
        if "max_i2_error" in s:
            note = "max abs(p - p0)/p0 = %.3g, max abs(I2 - I2t)/I2t = %.3g" % (s["max_p_error"], s["max_i2_error"])
        md.append("| %s | %.1f | %.4f | %.4f | %.1f | %s | %s | %.0f | %s |" % (
            name, s["q_peak_kPa"], s["eps1_at_q_peak"], s["eps_v_end"], s["p_end_kPa"], note,
            steps_of(s), wall, cpu_of(name)))
    md += ["", "## Curves", ""]
    for name, s, wall, fig in results:
        md.append("![%s](replication/%s)" % (name, fig))
    md += [""] + reading_notes(args, samples, results)
    with open(os.path.join(args.out, "replication.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("wrote", os.path.join(args.out, "replication.md"))


if __name__ == "__main__":
    sys.exit(main())

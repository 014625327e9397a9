#!/usr/bin/env python3
"""The tables of docs/programs.md from its campaigns (readings as that page fixes them).

    python3 docs/programs_tables.py k0 DB K0_DENSE.json K0_LOOSE.json
    python3 docs/programs_tables.py k0checks DB K0_CHECKS.json
    python3 docs/programs_tables.py cdss DB CDSS.json [--png docs/programs/cdss_curve.png]

DB: the campaigns' database; *.json: what `vsl campaign ... --json` wrote. The jobs' summaries and
series are read with `vsl show` (VSL: the binary, default build/vsl). Prints Markdown tables.
"""
import argparse
import csv
import io
import json
import math
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VSL = os.environ.get("VSL", os.path.join(ROOT, "build", "vsl"))


def summary(db, job):
    text = subprocess.run([VSL, "show", str(job), "--db", db], check=True, capture_output=True,
                          text=True).stdout
    return json.loads(text.split("summary:\n", 1)[1].split("\nseries", 1)[0])


def series(db, job, columns):
    text = subprocess.run([VSL, "show", str(job), "--db", db, "--csv", "main", "--columns",
                           ",".join(columns)], check=True, capture_output=True, text=True).stdout
    return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(io.StringIO(text))]


def campaign_jobs(path):
    """(row name, job id) in the campaign's row order."""
    c = json.load(open(path))
    rows = c["spec"]["rows"]
    return [(rows[j["tags"]["row"]]["name"], j["id"]) for j in c["jobs"]]


def mean(xs):
    return sum(xs) / len(xs)


# ---- K0 against Jaky -----------------------------------------------------------------------

def k0_tangent(rows, p0, lo=2, hi=4):
    """d sigma_h / d sigma_v between the first rows with s11 >= lo p0 and >= hi p0 (the last row
    when the stage stopped just short of the latter)."""
    def first(limit):
        for r in rows:
            if r["s1_kPa"] >= limit:
                return r
        return rows[-1]
    a, b = first(lo * p0), first(hi * p0)
    sh = lambda r: 0.5 * (r["s2_kPa"] + r["s3_kPa"])  # noqa: E731
    return (sh(b) - sh(a)) / (b["s1_kPa"] - a["s1_kPa"])


def phi_peak(s):
    """sin phi' = (s1 - s3) / (s1 + s3) at the q peak, from q and p there (s3 = p - q / 3)."""
    q, p = s["q_peak_kPa"], s["p_at_q_peak_kPa"]
    return math.degrees(math.asin(q / (2 * p + q / 3)))


def k0_draws(db, path):
    """{(state, seed): {...}} from one recipe's campaign."""
    out = {}
    for name, job in campaign_jobs(path):
        state, rest = name.split(" seed ", 1)
        seed = int(rest.split(":", 1)[0])
        d = out.setdefault((state, seed), {})
        s = summary(db, job)
        if "K0 to" in name:
            p0 = s["p0_kPa"]
            st = s["stages"]["K0 compression"]
            d.update(p0=p0, n0=s["n0"], K0_secant=st["K0"], s11_end=st["s11_kPa"],
                     eps11_end=st["eps11"], steps_k0=st["steps"],
                     K0_tangent=k0_tangent(series(db, job, ["s1_kPa", "s2_kPa", "s3_kPa"]), p0))
        else:
            key = "1" if s["p0_kPa"] < 1.5 * d["p0"] else "2"  # the K0 row comes first
            end = abs(s["eps1_at_q_peak"] - s["eps1_end"]) < 1e-3
            d["phi" + key] = phi_peak(s)
            d["eps_peak" + key] = s["eps1_at_q_peak"]
            d["q_peak" + key] = s["q_peak_kPa"]
            d["at_end" + key] = end
    return out


def k0_table(db, paths):
    draws = {}
    for p in paths:
        draws.update(k0_draws(db, p))
    jaky = lambda phi: 1 - math.sin(math.radians(phi))  # noqa: E731
    print("| sample | seed | n0 | K0 secant (s11 = 4 p0) | K0 tangent (2 p0 to 4 p0) | "
          "phi' peak, s3 = p0 (eps1) | Jaky 1 - sin phi' | K0 secant / Jaky | "
          "K0 tangent / Jaky | phi' peak, s3 = 2 p0 (eps1) | Jaky at 2 p0 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    by_state = {}
    for (state, seed), d in sorted(draws.items()):
        j1, j2 = jaky(d["phi1"]), jaky(d["phi2"])
        mark = lambda k: " (end)" if d["at_end" + k] else ""  # noqa: E731
        print("| %s | %d | %.4f | %.3f | %.3f | %.1f deg (%.3f%s) | %.3f | %.2f | %.2f | "
              "%.1f deg (%.3f%s) | %.3f |" % (
                  state, seed, d["n0"], d["K0_secant"], d["K0_tangent"], d["phi1"],
                  d["eps_peak1"], mark("1"), j1, d["K0_secant"] / j1, d["K0_tangent"] / j1,
                  d["phi2"], d["eps_peak2"], mark("2"), j2))
        by_state.setdefault(state, []).append((d, j1, j2))
    for state, ds in by_state.items():
        ks, kt = mean([d["K0_secant"] for d, _, _ in ds]), mean([d["K0_tangent"] for d, _, _ in ds])
        phi = mean([d["phi1"] for d, _, _ in ds])
        j1 = mean([j for _, j, _ in ds])
        print("| %s | mean | %.4f | %.3f | %.3f | %.1f deg | %.3f | %.2f | %.2f | %.1f deg | %.3f |"
              % (state, mean([d["n0"] for d, _, _ in ds]), ks, kt, phi, j1, ks / j1, kt / j1,
                 mean([d["phi2"] for d, _, _ in ds]), mean([j for _, _, j in ds])))
    print("\nK0 stages: " + "; ".join(
        "%s %d: eps11 %.4f to s11 %.0f kPa in %d steps" % (st, sd, d["eps11_end"], d["s11_end"],
                                                           d["steps_k0"])
        for (st, sd), d in sorted(draws.items())))


def k0_checks(db, path):
    """The checks added after the fixed runs: a 10x slower K0, and K0 to s11 = 10 p0."""
    print("| run | K0 secant at the end | K0 tangent 2 p0 to 4 p0 | K0 tangent 5 p0 to 10 p0 | "
          "eps11 at the end | steps |")
    print("|---|---|---|---|---|---|")
    for name, job in campaign_jobs(path):
        s = summary(db, job)
        st, p0 = s["stages"]["K0 compression"], s["p0_kPa"]
        rows = series(db, job, ["s1_kPa", "s2_kPa", "s3_kPa"])
        far = "%.3f" % k0_tangent(rows, p0, 5, 10) if st["s11_kPa"] > 9 * p0 else "-"
        print("| %s | %.3f | %.3f | %s | %.4f | %d |" % (
            name, st["K0"], k0_tangent(rows, p0), far, st["eps11"], st["steps"]))


# ---- CDSS ----------------------------------------------------------------------------------

def first_cycle(rows, test):
    for r in rows:
        if test(r):
            return r["cycle"]
    return None


def cdss_runs(db, path):
    runs = []
    for name, job in campaign_jobs(path):
        s = summary(db, job)
        st = s["stages"]["cyclic simple shear"]
        rows = series(db, job, ["cycle", "gamma12", "s1_kPa", "time"])
        sv0 = rows[0]["s1_kPa"]
        csr = float(name.split()[1])
        runs.append({
            "name": name, "csr": csr, "seed": int(name.split()[-1]), "csr_run": st.get("CSR"),
            "n_gamma": first_cycle(rows, lambda r: abs(r["gamma12"]) >= 0.0375),
            "n_ru": first_cycle(rows, lambda r: 1 - r["s1_kPa"] / sv0 >= 0.95),
            "cycles": st.get("cycles"), "ended_by": st["ended_by"], "steps": st["steps"],
            "n0": s.get("n0"), "dt": s["dt"]})
    return runs


def text_n(n, cycles):
    return "%g" % n if n is not None else "> %g" % cycles


def geo_mean(xs):
    return math.exp(mean([math.log(x) for x in xs]))


def cdss_table(db, path, png):
    runs = cdss_runs(db, path)
    print("| CSR | seed | n0 | N_liq (3.75 %) | N_liq (r_u 0.95) | ended by | cycles run | "
          "steps | CSR measured |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in runs:
        print("| %.2f | %d | %.4f | %s | %s | %s | %g | %d | %.4f |" % (
            r["csr"], r["seed"], r["n0"], text_n(r["n_gamma"], r["cycles"]),
            text_n(r["n_ru"], r["cycles"]), r["ended_by"], r["cycles"], r["steps"],
            r["csr_run"] or float("nan")))
    print("\n| CSR | N_liq (3.75 %), geometric mean | N_liq (r_u 0.95), geometric mean |")
    print("|---|---|---|")
    csrs = sorted({r["csr"] for r in runs})
    means = {}
    for c in csrs:
        cell = []
        for key in ("n_gamma", "n_ru"):
            ns = [r[key] for r in runs if r["csr"] == c]
            if all(n is not None for n in ns):
                means[(c, key)] = geo_mean(ns)
                cell.append("%.3g" % means[(c, key)])
            else:
                cell.append("not both liquefied")
        print("| %.2f | %s | %s |" % (c, cell[0], cell[1]))
    if png:
        plot_cdss(runs, csrs, means, png)


def plot_cdss(runs, csrs, means, png):
    import matplotlib
    import matplotlib.ticker
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.2))
    styles = {"n_gamma": ("o", "C0", "3.75 % single amplitude"),
              "n_ru": ("s", "C3", "r_u = 0.95")}
    for key, (marker, color, label) in styles.items():
        pts = [(r[key], r["csr"]) for r in runs if r[key] is not None]
        ax.scatter([p[0] for p in pts], [p[1] for p in pts], marker=marker, facecolors="none",
                   edgecolors=color, label=label + " (each draw)")
        line = [(means[(c, key)], c) for c in csrs if (c, key) in means]
        if line:
            ax.plot([p[0] for p in line], [p[1] for p in line], color=color, lw=1,
                    label=label + " (geometric mean)")
        out = [(r["cycles"], r["csr"]) for r in runs if r[key] is None]
        if out:
            ax.scatter([p[0] for p in out], [p[1] for p in out], marker=">", color=color,
                       label=label + ": not reached (cycles run)")
    ax.set_xscale("log")
    ax.set_xlim(8, 300)
    ax.set_xticks([10, 20, 50, 100, 200])
    ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.set_xlabel("N_liq (cycles)")
    ax.set_ylabel("CSR = tau_cyc / sigma'_v0")
    ax.set_title("CDSS, loose Table 1 sample, 2000 spheres, p0 = 300 kPa")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=120)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("what", choices=["k0", "k0checks", "cdss"])
    ap.add_argument("db")
    ap.add_argument("campaigns", nargs="+")
    ap.add_argument("--png", default="")
    a = ap.parse_args()
    if a.what == "k0":
        k0_table(a.db, a.campaigns)
    elif a.what == "k0checks":
        k0_checks(a.db, a.campaigns[0])
    else:
        cdss_table(a.db, a.campaigns[0], a.png)


if __name__ == "__main__":
    sys.exit(main())

"""Writes the results section of docs/static_liquefaction.md from static_liquefaction/results.json
(called by docs/static_liquefaction.py)."""
import os
import statistics

TABLE1 = {"n0": 0.444, "zm0": 4.17, "z0": 2.73}


def ms(values, fmt="%.3g"):
    v = [x for x in values if x is not None]
    if not v:
        return "-"
    if len(v) == 1:
        return fmt % v[0]
    return (fmt + " +- " + fmt) % (statistics.mean(v), statistics.stdev(v))


def mean(values):
    v = [x for x in values if x is not None]
    return statistics.mean(v) if v else None


def connectivity_distance(jobs):
    zm, z = mean([j["zm0"] for j in jobs]), mean([j["z0"] for j in jobs])
    if zm is None or z is None:
        return None
    return max(abs(zm / TABLE1["zm0"] - 1), abs(z / TABLE1["z0"] - 1))


def sample_row(label, jobs):
    return "| %s | %s | %s | %s | %s | %.3f |" % (
        label, ms([j["n0"] for j in jobs], "%.4f"), ms([j["z0"] for j in jobs]),
        ms([j["zm0"] for j in jobs]), ms([j["rattlers"] for j in jobs], "%.2f"),
        connectivity_distance(jobs) or float("nan"))


def test_row(label, jobs):
    done = [j for j in jobs if j["state"] == "done"]
    return "| %s | %s | %s | %s | %s | %s | %s | %d / %d | %s |" % (
        label, ms([j["n0"] for j in done], "%.4f"), ms([j["z0"] for j in done]),
        ms([j["q_peak_kPa"] for j in done]), ms([j["eps1_at_q_peak"] * 100 for j in done], "%.2f"),
        " / ".join("%.3f" % j["lowest_p_over_p0_5pc"] for j in done),
        " / ".join("%.3f" % j["lowest_p_over_p0_10pc"] for j in done),
        sum(1 for j in done if j["collapsed"]), len(jobs),
        ms([j["wall_s"] for j in done], "%.0f"))


def choose(results):
    """The page's rule: n0 within 0.003 at 300 kPa, then the least connectivity distance."""
    best = None
    for stem, r in results.items():
        if not (stem.startswith("map_") and stem.endswith("_generate300")):
            continue
        jobs = [j for j in r["jobs"] if j["state"] == "done"]
        n0 = mean([j["n0"] for j in jobs])
        d = connectivity_distance(jobs)
        if n0 is None or d is None or abs(n0 - TABLE1["n0"]) > 0.003:
            continue
        if best is None or d < best[1]:
            best = (stem[len("map_"):-len("_generate300")], d)
    return best


def write(results, out):
    md = ["## Results", ""]
    gens = [(s, r) for s, r in results.items() if s.endswith("_generate300")]
    if gens:
        md += ["### The map: samples made at 300 kPa (Table 1's p0), 2000 spheres", "",
               "| variant | n0 | 2C/N | zm | rattlers | distance to Table 1 |",
               "|---|---|---|---|---|---|"]
        md += [sample_row(s[4:-12], r["jobs"]) for s, r in gens]
        md += ["", "Table 1 (R-z0): n0 0.444, zm 4.17, 2C/N 2.73. Distance: max(|zm/4.17 - 1|, "
               "|2C/N/2.73 - 1|).", ""]
        best = choose(results)
        md += ["**The rule's choice:** %s" % ("%s (distance %.3f)" % best if best else
                                              "none: no variant has n0 within 0.003"), ""]
    tests = [(s, r) for s, r in results.items() if "undrained" in s or s.startswith("rate_")]
    if tests:
        md += ["### Undrained compressions", "",
               "| campaign | n0 | 2C/N | q peak (kPa) | eps1 at peak (%) | lowest p'/p0 by 5 %, "
               "per draw | by 10 % | collapsed (R-fig11) | wall s |",
               "|---|---|---|---|---|---|---|---|---|"]
        md += [test_row(s, r["jobs"]) for s, r in tests]
        md += [""]
    fig12 = [(s, r) for s, r in results.items() if s.startswith("fig12_")]
    if fig12:
        md += ["### Fig. 12: q-constant paths (R-fig12-collapse)", "",
               "| campaign | dilation to its peak | p at the dilation peak (kPa) | p at collapse "
               "(kPa), per draw | eps1 at collapse (%) | collapsed | wall s |",
               "|---|---|---|---|---|---|---|"]
        for stem, r in fig12:
            done = [j for j in r["jobs"] if j["state"] == "done"]
            md.append("| %s | %s | %s | %s | %s | %d / %d | %s |" % (
                stem, ms([j["dilation"] for j in done], "%.4f"),
                ms([j["p_at_dilation_peak_kPa"] for j in done], "%.0f"),
                " / ".join("%.0f" % j["p_at_collapse_kPa"] if j["collapsed"] else "-"
                           for j in done),
                ms([j["eps1_at_collapse"] * 100 for j in done if j["collapsed"]], "%.2f"),
                sum(1 for j in done if j["collapsed"]), len(r["jobs"]),
                ms([j["wall_s"] for j in done], "%.0f")))
        md += [""]
    if any(s.startswith("map_") for s in results):
        plot_map(results, out)
        md += ["![collapse map](collapse_map.png)", ""]
    with open(os.path.join(out, "results.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("wrote", os.path.join(out, "results.md"))


def plot_map(results, out):
    """The collapse boundary: the lowest p'/p0 by eps1 5 % against the tested sample's
    connectivity (both readings of R-z0), one point per draw, by bond."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for stem, r in results.items():
        if not (stem.startswith("map_") and stem.endswith("_undrained200")):
            continue
        done = [j for j in r["jobs"] if j["state"] == "done"]
        fragile = "fragile" in stem
        for ax, key in zip(axes, ("z0", "zm0")):
            ax.scatter([j[key] for j in done], [j["lowest_p_over_p0_5pc"] for j in done],
                       marker="^" if fragile else "o", s=28,
                       c="tab:red" if fragile else "tab:blue",
                       label="fragile bond" if fragile else "bond kept (R-adhesion)")
    for ax, key, paper in zip(axes, ("2C/N", "Thornton zm"), (2.73, 4.17)):
        ax.axhline(0.1, color="grey", lw=0.8, ls="--")
        ax.axvline(paper, color="k", lw=0.8, ls=":")
        ax.set_xlabel("%s of the tested sample (Table 1: %.2f, dotted)" % (key, paper))
    axes[0].set_ylabel("lowest p'/p0 by eps1 5 % (collapse below 0.1, dashed)")
    handles, labels = axes[0].get_legend_handles_labels()
    uniq = dict(zip(labels, handles))
    axes[0].legend(uniq.values(), uniq.keys(), fontsize=8)
    fig.suptitle("Undrained compression at 200 kPa, n0 0.440-0.445, 2000 spheres, I = 3e-4",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "collapse_map.png"), dpi=80)
    plt.close(fig)

#!/usr/bin/env python3
"""Markdown tables of an accuracy study's JSON (from `vsl study accuracy --json FILE`).

Usage: python3 docs/accuracy_tables.py docs/accuracy/accuracy.json > docs/accuracy/tables.md
"""
import json
import sys

METRICS = ["q_peak", "second_at_5pct", "second_at_10pct", "q_residual", "q_rms", "second_rms"]


def pct(v, absolute_strain=False):
    if v is None:
        return "-"
    return f"{v * 100:.2f}" if not absolute_strain else f"{v * 100:.3f}"


def n_liq_text(e):
    """A cyclic run's N_liq against the reference's, or the cap it held."""
    if e.get("censored"):
        return f"none within the cap (log10 >= {e['n_liq_at_least_log10']:.3f})"
    return f"{e['n_liq']:g} / {e['n_liq_reference']:g}" if "n_liq" in e else "-"


def cyclic_table(t):
    """A cyclic test's table: N_liq per sample and the log10 error the rung is judged on."""
    samples = next((r["samples"] for r in t["runs"] if r.get("samples")), None)
    print(f"Reference: job {t.get('reference_job')}, {t.get('reference_wall_s', 0):.1f} s. "
          "Errors are log10(N_liq / N_liq of the reference run on the same sample)"
          + (f"; a setting is judged on their RMS over the samples of seeds "
             f"{', '.join(map(str, samples))}" if samples else "") + ".\n")
    print("| setting | value | N_liq / reference, per sample | wall s (first sample) "
          "| log10 error (RMS) | below scatter |")
    print("|---|---|---|---|---|---|")
    sc = t["scatter"].get("n_liq_log10")
    print(f"| **seed scatter** | | | | {sc:.3f} | |" if sc is not None else "| **seed scatter** | | | | - | |")
    runs = t["runs"]
    for r in runs:
        if r.get("paired_seed") is not None or r["factor"] == "reference":
            continue
        same = [r] + [p for p in runs if p.get("paired_seed") is not None
                      and p["factor"] == r["factor"] and p["value"] == r["value"]]
        judged = r.get("errors_over_samples") or r.get("errors", {})
        err = judged.get("n_liq_log10")
        cells = [r["factor"], json.dumps(r["value"]),
                 ", ".join(n_liq_text(p.get("errors", {})) for p in same),
                 f"{r.get('wall_s', 0):.1f}",
                 "censored" if judged.get("censored") else (f"{err:.3f}" if err is not None else "-"),
                 "" if r["factor"] == "seed" else ("yes" if r.get("below_scatter") else "no")]
        print("| " + " | ".join(cells) + " |")
    print(f"\nCheapest rung below the scatter: "
          + (", ".join(f"`{k}` = {v}" for k, v in t["recommended"].items()) or "none") + "\n")


def main(path):
    view = json.load(open(path))
    for t in view["accuracy"]["tests"]:
        if t["second"] == "N_liq":
            print(f"### {t['label']}\n")
            cyclic_table(t)
            continue
        drained = t["second"] == "eps_v"
        second = "eps_v" if drained else "p'"
        print(f"### {t['label']}\n")
        samples = next((r["samples"] for r in t["runs"] if r.get("samples")), None)
        print(f"Reference: job {t.get('reference_job')}, {t.get('reference_wall_s', 0):.1f} s. "
              f"Errors in % ({second} at 5 % / 10 %: "
              f"{'absolute, in % strain' if drained else 'relative'})"
              + (f"; a setting's errors are the RMS over the samples of seeds "
                 f"{', '.join(map(str, samples))}, each against the reference run on its own "
                 f"sample (steps and wall time: seed {samples[0]}'s run)" if samples else "")
              + ".\n")
        head = ["setting", "value", "steps", "wall s", "speed-up", "q_peak", f"{second}@5%",
                f"{second}@10%", "q residual", "q RMS", f"{second} RMS", "below scatter"]
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        sc = t["scatter"]
        print("| **seed scatter** | | | | | " + " | ".join(
            pct(sc.get(m), drained and m.startswith("second_at")) for m in METRICS) + " | |")
        for r in t["runs"]:
            if r.get("paired_seed") is not None:
                continue
            e = r.get("errors_over_samples") or r.get("errors", {})
            cells = [r["factor"], json.dumps(r["value"]) if r["value"] is not None else "",
                     f"{r['steps']:,}".replace(",", " ") if r.get("steps") else "-",
                     f"{r.get('wall_s', 0):.1f}",
                     f"{r['speedup']:.2f}" if r.get("speedup") else "",
                     *[pct(e.get(m), drained and m.startswith("second_at")) for m in METRICS],
                     "yes" if r.get("below_scatter") else "no"]
            print("| " + " | ".join(cells) + " |")
        print(f"\nCheapest rung below the scatter: "
              + (", ".join(f"`{k}` = {v}" for k, v in t["recommended"].items()) or "none")
              + "\n")


if __name__ == "__main__":
    main(sys.argv[1])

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


def main(path):
    view = json.load(open(path))
    for t in view["accuracy"]["tests"]:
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

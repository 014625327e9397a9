#!/usr/bin/env python3
"""Measures how far a suite's quantities move, in units of their tolerances, when a contact
parameter of every scene changes: by a rounding-level amount (numerical noise, which must stay well
inside the tolerances) and by 5 % (which must fail). Usage:

    python3 regress/sensitivity.py build/vsl regress/suite [--scenes a,b] [--json OUT]

Each case copies the suite's scenes and baselines to a temporary folder, changes the parameter in
every scene's material (the contact law of the sample's generation or consolidation, which the
test inherits; or the test's own contact law only, with the "test." cases), runs `vsl regress --report` there and prints, per scene,
the largest |diff| / tolerance and the quantity it belongs to. Quantities that are pure functions
of Ec (dt) are left out of the ranking, so the 5 % cases show what the physics detects.
"""
import argparse
import copy
import json
import os
import shutil
import subprocess
import sys
import tempfile

DEFAULTS = {"Ec_MPa": 500.0, "mu_min": 0.35, "mu_max": 1.22, "alpha_r": 5.0, "eta_r": 0.25,
            "alpha_t": 0.3}
# (label, where, parameter, factor): where is "material" (the sample's contact law, inherited
# by the test) or "test" (the test's contact law only; the sample stays as it was).
NOISE = [("noise Ec x(1+1e-12)", "material", "Ec_MPa", 1 + 1e-12),
         ("noise Ec x(1-1e-12)", "material", "Ec_MPa", 1 - 1e-12),
         ("noise Ec x(1+3e-12)", "material", "Ec_MPa", 1 + 3e-12),
         ("noise alpha_t x(1+1e-12)", "material", "alpha_t", 1 + 1e-12),
         ("noise alpha_r x(1+1e-12)", "material", "alpha_r", 1 + 1e-12),
         ("noise mu_min x(1+1e-12)", "material", "mu_min", 1 + 1e-12),
         ("noise test.Ec x(1+1e-12)", "test", "Ec_MPa", 1 + 1e-12)]
CASES = NOISE + [
         ("Ec +5%", "material", "Ec_MPa", 1.05),
         ("test.Ec +5%", "test", "Ec_MPa", 1.05),
         ("mu_min +5%", "material", "mu_min", 1.05),
         ("mu_max +5%", "material", "mu_max", 1.05),
         ("alpha_r +5%", "material", "alpha_r", 1.05),
         ("eta_r +5%", "material", "eta_r", 1.05),
         ("alpha_t +5%", "material", "alpha_t", 1.05)]
DETERMINED = {"dt", "reference_strain_rate"}


def changed(spec, where, param, factor):
    s = copy.deepcopy(spec)
    if s["kind"] == "generate":
        if where == "test":
            return None
        law = s.setdefault("contact", {})
    elif where == "test":
        block = "generate" if "generate" in s["sample"] else "consolidation"
        law = s.setdefault("contact", copy.deepcopy(s["sample"].get(block, {}).get("contact", {})))
    else:
        block = "generate" if "generate" in s["sample"] else "consolidation"
        law = s["sample"].setdefault(block, {}).setdefault("contact", {})
        if "contact" in s:
            s["contact"][param] = s["contact"].get(param, DEFAULTS[param]) * factor
    law[param] = law.get(param, DEFAULTS[param]) * factor
    return s


def run_case(vsl, suite, scenes, case):
    label, where, param, factor = case
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copytree(os.path.join(suite, "baselines"), os.path.join(tmp, "baselines"))
        if os.path.exists(os.path.join(suite, "tolerances.json")):
            shutil.copy(os.path.join(suite, "tolerances.json"), tmp)
        if os.path.isdir(os.path.join(suite, "samples")):
            shutil.copytree(os.path.join(suite, "samples"), os.path.join(tmp, "samples"))
        for name in scenes:
            with open(os.path.join(suite, name + ".json")) as f:
                spec = changed(json.load(f), where, param, factor)
            if spec is not None:
                with open(os.path.join(tmp, name + ".json"), "w") as f:
                    json.dump(spec, f)
        report = os.path.join(tmp, "report.json")
        run = subprocess.run([vsl, "regress", tmp, "--report", report], capture_output=True,
                             text=True)
        if run.returncode not in (0, 1):
            sys.exit(f"{label}: vsl regress exited {run.returncode}: {run.stderr}")
        with open(report) as f:
            return run.returncode, json.load(f)["scenes"]


def ratio_of(c):
    """|diff| / tolerance of a check (a failed non-numeric check counts as infinitely far)."""
    if "diff" not in c:
        return 0.0 if c["pass"] else float("inf")
    if c["allowed"] > 0:
        return abs(c["diff"]) / c["allowed"]
    return 0.0 if c["diff"] == 0 else float("inf")


def worst(checks):
    best = (0.0, "-", 0)
    failed = 0
    for c in checks:
        failed += not c["pass"]
        if c["quantity"] in DETERMINED:
            continue
        ratio = ratio_of(c)
        if ratio > best[0]:
            best = (ratio, c["quantity"], 0)
    return best[0], best[1], failed


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vsl")
    ap.add_argument("suite")
    ap.add_argument("--scenes", default="")
    ap.add_argument("--json", default="")
    ap.add_argument("--cases", default="", help="only the cases whose label contains this")
    a = ap.parse_args()
    scenes = a.scenes.split(",") if a.scenes else sorted(
        f[:-5] for f in os.listdir(a.suite) if f.endswith(".json") and f != "tolerances.json")
    table = []
    for case in (c for c in CASES if a.cases in c[0]):
        rc, results = run_case(a.vsl, a.suite, scenes, case)
        for r in results:
            ratio, quantity, failed = worst(r["checks"])
            table.append({"case": case[0], "exit": rc, "scene": r["scene"], "worst_ratio": ratio,
                          "worst_quantity": quantity, "failed_checks": failed,
                          "checks": len(r["checks"]), "error": r.get("error", ""),
                          "ratios": {c["quantity"]: ratio_of(c) for c in r["checks"]}})
            print(f"{case[0]:26s} exit {rc}  {r['scene']:18s} worst {ratio:9.3g} x tol  "
                  f"{quantity:40s} {failed:3d}/{len(r['checks'])} beyond", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(table, f, indent=1)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Identifiability of the calibration campaign on synthetic data (issue 21, docs/calibration.md).

"Laboratory" curves are made by the project itself at Table 1's parameters (mu_min 0.35,
mu_max 1.22, eta_r 0.25): drained compressions of the dense and loose states at the chosen
pressures, on packings of seed 101. They are stored as references through the REST API, then a
calibration campaign starts far away (mu_min 0.2, mu_max 0.8, eta_r 0.5) on packings of another
seed (1), so the fit meets the packings' scatter as it would meet a laboratory's. Everything goes
through `vsl serve` on a fresh database: POST /api/jobs, GET .../series?format=csv,
POST /api/references, POST /api/campaigns, GET /api/campaigns/{id}.

    python3 docs/calibration_study.py --vsl build/vsl --spheres 300 --pressures 300 \
        --strain 0.1 --budget 20 --out docs/calibration/reduced_300.json
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.request

TABLE1 = {"mu_min": 0.35, "mu_max": 1.22, "eta_r": 0.25}
FAR = {"mu_min": 0.2, "mu_max": 0.8, "eta_r": 0.5}
# The project's dense and loose recipes (docs/replicate.py).
STATES = {"dense": {"target_porosity": 0.37, "adhesion_kPa": 300},
          "loose": {"target_porosity": 0.46, "adhesion_kPa": 3000}}


def call(port, method, path, body=None, ctype="application/json"):
    data = None if body is None else (body if isinstance(body, bytes) else body.encode())
    req = urllib.request.Request("http://127.0.0.1:%d%s" % (port, path), data=data, method=method,
                                 headers={"Content-Type": ctype})
    try:
        with urllib.request.urlopen(req) as r:
            text = r.read().decode()
    except urllib.error.HTTPError as e:
        sys.exit("%s %s: %d %s" % (method, path, e.code, e.read().decode()))
    return text if path.endswith("format=csv") else json.loads(text)


def state_gen(args, name, seed):
    g = {"spheres": args.spheres, "seed": seed,
         "numerics": {"inertial_number": 0.01, "density_scale": 100}}
    g.update(STATES[name])
    return g


def test_fields(args):
    return {"axial_strain_max": args.strain,
            "numerics": {"inertial_number": args.inertial_number, "records": 100}}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--vsl", default="build/vsl")
    ap.add_argument("--spheres", type=int, default=300)
    ap.add_argument("--states", default="dense,loose")
    ap.add_argument("--pressures", default="200,300,500")
    ap.add_argument("--strain", type=float, default=0.1)
    ap.add_argument("--inertial-number", type=float, default=0.005)
    ap.add_argument("--budget", type=int, default=20)
    ap.add_argument("--batch", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--parameters", default="mu_min,mu_max,eta_r")
    ap.add_argument("--calibration-seed", type=int, default=1,
                    help="the evaluations' packings (101: the lab's own, no packing scatter)")
    ap.add_argument("--start-at-truth", action="store_true",
                    help="start at Table 1 (with --budget 1 --order joint: the noise floor)")
    ap.add_argument("--order", default="staged")
    ap.add_argument("--method", default="sbplx")
    ap.add_argument("--draws", type=int, default=1, help="seeds per evaluation, averaged")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    states = args.states.split(",")
    pressures = [float(p) for p in args.pressures.split(",")]
    work = tempfile.mkdtemp(prefix="vsl-calibration-")
    port_file = os.path.join(work, "port")
    serve = subprocess.Popen([args.vsl, "serve", "--db", os.path.join(work, "study.db"), "--port", "0",
                              "--workers", str(args.workers), "--port-file", port_file],
                             stderr=open(os.path.join(work, "serve.log"), "w"))
    try:
        while not os.path.exists(port_file) or not open(port_file).read().strip():
            time.sleep(0.2)
        port = int(open(port_file).read())
        t0 = time.time()
        lab = []
        for s in states:
            for p0 in pressures:
                gen = state_gen(args, s, 101)
                gen["p0_kPa"] = p0
                gen["contact"] = dict(TABLE1)
                spec = dict(test_fields(args), kind="drained", sample={"generate": gen},
                            name="lab %s %g kPa" % (s, p0))
                lab.append((s, p0, call(port, "POST", "/api/jobs", json.dumps(spec))["id"]))
        refs = []
        for s, p0, job in lab:
            while call(port, "GET", "/api/jobs/%d" % job)["state"] not in ("done", "failed"):
                time.sleep(1)
            csv = call(port, "GET", "/api/jobs/%d/series?columns=eps1,q_kPa,eps_v&format=csv" % job)
            ref = call(port, "POST", "/api/references?name=lab-%s-%g" % (s, p0), csv, "text/csv")
            refs.append({"id": ref["id"], "state": s, "p0_kPa": p0})
        lab_s = time.time() - t0
        params = {}
        for name in args.parameters.split(","):
            params[name] = {"start": TABLE1[name] if args.start_at_truth else FAR[name]}
        campaign = {"kind": "calibration", "name": "identifiability %d spheres" % args.spheres,
                    "states": {s: state_gen(args, s, args.calibration_seed) for s in states},
                    "references": refs, "order": args.order, "method": args.method,
                    "test": test_fields(args), "contact": {}, "parameters": params,
                    "budget": args.budget, "batch": args.batch, "draws": args.draws}
        for name in ("mu_min", "mu_max", "eta_r"):
            if name not in params:
                campaign["contact"][name] = TABLE1[name]
        cid = call(port, "POST", "/api/campaigns", json.dumps(campaign))["id"]
        t1 = time.time()
        while True:
            view = call(port, "GET", "/api/campaigns/%d" % cid)
            if view["state"] not in ("queued", "running", "cancelling"):
                break
            time.sleep(5)
        cal_s = time.time() - t1
        out = {"args": vars(args), "lab_wall_s": lab_s, "calibration_wall_s": cal_s,
               "true": TABLE1, "start": FAR, "state": view["state"],
               "calibration": view.get("calibration"), "table": view.get("table"),
               "problem": view.get("problem")}
        with open(args.out, "w") as f:
            json.dump(out, f, separators=(",", ":"))
        best = view["calibration"]["best"]
        print("state %s, %d evaluations, lab %.0f s, calibration %.0f s" %
              (view["state"], view["calibration"]["evaluations_run"], lab_s, cal_s))
        for k, v in best["parameters"].items():
            u = best["uncertainty"].get(k, {})
            true = TABLE1[k]
            print("%-8s true %.3f start %.3f fit %.3f (%+.1f %%)  accepted [%s, %s] %s" %
                  (k, true, FAR[k], v, 100 * (v - true) / true, u.get("accepted_min"),
                   u.get("accepted_max"), u.get("note", "")))
    finally:
        serve.terminate()
        serve.wait()


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""The served OpenAPI document against the project's own examples (issue 22): every job and
campaign spec in a JSON block of README.md and docs/*.md validates against the document's
JobSpec / CampaignSpec schemas (JSON Schema, draft 4 as OpenAPI 3.0 uses it), each spec of
regress/suite too, and a spec with a misspelt field, a value out of range or a name over its
limit fails. Also: an operationId on every route, unique, and the bearer scheme on every POST
and DELETE. Usage: check_schemas.py VSL_BINARY SOURCE_DIR [--lint REDOCLY] (starts `vsl serve`
itself); with --lint it runs `redocly lint` on the served document instead (exit 77, skipped,
when that redocly is not installed: scripts/build_web.sh installs it)."""
import json
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import time
import urllib.request

import jsonschema

vsl, source = sys.argv[1], pathlib.Path(sys.argv[2])
failures = []


def fail(message):
    failures.append(message)
    print("FAIL:", message)


def served_document():
    with tempfile.TemporaryDirectory() as tmp:
        port_file = os.path.join(tmp, "port")
        server = subprocess.Popen([vsl, "serve", "--db", os.path.join(tmp, "s.db"), "--port", "0",
                                   "--port-file", port_file, "--workers", "0"],
                                  stderr=subprocess.DEVNULL)
        try:
            for _ in range(600):
                if os.path.exists(port_file) and open(port_file).read().strip():
                    break
                time.sleep(0.05)
            port = open(port_file).read().strip()
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/openapi.json") as r:
                return json.load(r)
        finally:
            server.terminate()
            server.wait()


def example_specs():
    """(where, spec) of every JSON object with a "kind" in the docs' code blocks."""
    files = [source / "README.md", *sorted((source / "docs").glob("*.md"))]
    for f in files:
        for block in re.findall(r"```json\n(.*?)```", f.read_text(), re.S):
            try:
                spec = json.loads(block)
            except json.JSONDecodeError:
                continue  # an excerpt ("..."), not a whole spec
            if isinstance(spec, dict) and "kind" in spec:
                yield f"{f.relative_to(source)}", spec
    for f in sorted((source / "regress/suite").glob("*.json")):
        spec = json.loads(f.read_text())
        sample = spec.get("sample", {})
        if "packing_file" in sample:  # the suite's own shorthand, resolved by vsl regress
            sample["packing"] = "1 0 0 0 1 0 0 0 1\n0.5 0.5 0.5 0.1\n"
            del sample["packing_file"]
        yield f"{f.relative_to(source)}", spec


doc = served_document()
if "--lint" in sys.argv:
    redocly = sys.argv[sys.argv.index("--lint") + 1]
    if not os.path.exists(redocly):
        print(f"skipped: {redocly} is not installed (bash scripts/build_web.sh installs it)")
        sys.exit(77)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "openapi.json")
        json.dump(doc, open(path, "w"))
        sys.exit(subprocess.run([redocly, "lint", path]).returncode)
components = doc["components"]
campaign_kinds = set(components["schemas"]["CampaignSpec"]["discriminator"]["mapping"])


def validator(name):
    schema = {"$ref": f"#/components/schemas/{name}", "components": components}
    return jsonschema.Draft4Validator(schema)


job, campaign = validator("JobSpec"), validator("CampaignSpec")
count = 0
for where, spec in example_specs():
    v = campaign if spec["kind"] in campaign_kinds else job
    errors = list(v.iter_errors(spec))
    count += 1
    if errors:
        fail(f"{where}: {spec['kind']} spec does not validate: {errors[0].message}")
if count < 5:
    fail(f"only {count} example specs found")

good = {"kind": "drained", "sample": {"generate": {"spheres": 500, "seed": 1}},
        "axial_strain_max": 0.05, "numerics": {"inertial_number": 0.005}}
if not job.is_valid(good):
    fail("a plain drained spec does not validate")
for what, patch in [("misspelt field", {"axial_strain_mx": 0.05}),
                    ("misspelt nested field", {"numerics": {"inertial_numbr": 0.005}}),
                    ("value out of range", {"axial_strain_max": 2}),
                    ("rate below its minimum", {"numerics": {"strain_rate": 1e-300}}),
                    ("name over its limit", {"name": "n" * 201}),
                    ("unknown kind", {"kind": "drainedd"})]:
    bad = json.loads(json.dumps(good))
    for k, val in patch.items():
        if isinstance(val, dict):
            bad[k] = {**bad.get(k, {}), **val}
        else:
            bad[k] = val
    if job.is_valid(bad):
        fail(f"a spec with a {what} validates")

ids = []
for path, item in doc["paths"].items():
    for method, op in item.items():
        if method == "parameters":
            continue
        ids.append(op.get("operationId"))
        if method in ("post", "delete") and {"bearer": []} not in op.get("security", []):
            fail(f"{method.upper()} {path} has no bearer security")
        if not any(str(s).startswith("4") for s in op["responses"]):
            fail(f"{method.upper()} {path} has no 4xx answer")
if None in ids or len(set(ids)) != len(ids):
    fail("operationIds missing or repeated")

print(f"{count} example specs checked; {len(failures)} failures")
sys.exit(1 if failures else 0)

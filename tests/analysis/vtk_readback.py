#!/usr/bin/env python3
"""The .vtu files vsl writes, read back by VTK itself (Debian's python3-vtk9, the library
ParaView is built on): a small sample is generated with `vsl run`, written with
`vsl show ID --vtk DIR`, and read with vtkXMLUnstructuredGridReader. Checked: the particle
count is the spec's, the radii are positive, every contact's normal_force_N is its force vector
along its branch, and the mean stress of the contact forces, sum f_n |branch| / (3 V) over the
cell read from the file's field data, is the p0 the sample was consolidated to. Then a small
drained test: its .pvd series (one .vtu per stored snapshot, ParaView's time the axial strain)
read back file by file: at least three states, times growing, every file readable, the first
state's displacement_m zero and the last's not, and the last state's forces giving the test's
final mean stress.

    python3 tests/analysis/vtk_readback.py --vsl build/vsl
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

SPHERES = 150
P0_KPA = 200.0


def fail(msg):
    print("vtk_readback: FAIL: " + msg)
    sys.exit(1)


def run_and_export(args, tmp, spec, name):
    """`vsl run` of the spec on a database of its own, then `vsl show --vtk`: the database, the
    job's id and the folder of its files."""
    spec_path = os.path.join(tmp, name + ".json")
    with open(spec_path, "w") as f:
        json.dump(spec, f)
    db = os.path.join(tmp, name + ".db")
    run = subprocess.run([args.vsl, "run", "--db", db, spec_path], capture_output=True,
                         text=True, timeout=600)
    if run.returncode != 0:
        fail(f"vsl run ({name}): " + run.stderr[-2000:])
    job = run.stdout.strip().splitlines()[-1]
    out = os.path.join(tmp, name + "-vtk")
    show = subprocess.run([args.vsl, "show", job, "--db", db, "--vtk", out],
                          capture_output=True, text=True, timeout=120)
    if show.returncode != 0:
        fail(f"vsl show --vtk ({name}): " + show.stderr)
    return db, job, out


def cell_volume(cell):
    return abs(
        cell[0, 0] * (cell[1, 1] * cell[2, 2] - cell[1, 2] * cell[2, 1])
        - cell[0, 1] * (cell[1, 0] * cell[2, 2] - cell[1, 2] * cell[2, 0])
        + cell[0, 2] * (cell[1, 0] * cell[2, 1] - cell[1, 1] * cell[2, 0]))


def contact_mean_stress_kpa(contacts, vtk_to_numpy):
    """sum f_n |branch| / (3 V): the mean stress of the contact forces over the file's cell."""
    pts = vtk_to_numpy(contacts.GetPoints().GetData())
    fn = vtk_to_numpy(contacts.GetCellData().GetArray("normal_force_N"))
    cell = vtk_to_numpy(contacts.GetFieldData().GetArray("cell_m")).reshape(3, 3)
    total = 0.0
    for k in range(contacts.GetNumberOfCells()):
        b = pts[2 * k + 1] - pts[2 * k]
        total += fn[k] * math.sqrt(float((b * b).sum()))
    return total / (3 * cell_volume(cell)) / 1e3


def check_series(args, tmp, read_file, vtk_to_numpy):
    """A drained test's snapshots as a ParaView series."""
    spec = {"kind": "drained", "axial_strain_max": 0.02,
            "sample": {"generate": {"spheres": 300, "seed": 1, "target_porosity": 0.38,
                                    "p0_kPa": 300, "numerics": {"inertial_number": 0.01,
                                                                "density_scale": 100}}},
            "numerics": {"inertial_number": 0.005, "records": 60}}
    db, job, out = run_and_export(args, tmp, spec, "drained")
    series = {}
    for part in ("particles", "contacts"):
        root = ET.parse(os.path.join(out, f"job-{job}-{part}.pvd")).getroot()
        series[part] = [(float(d.get("timestep")), d.get("file"))
                        for d in root.iter("DataSet")]
    states = series["particles"]
    times = [t for t, _ in states]
    print(f"job-{job}-particles.pvd: {len(states)} states, axial strain {times}")
    if len(states) < 3:
        fail(f"the series holds {len(states)} states, not 3 or more")
    if any(b <= a for a, b in zip(times, times[1:])) or abs(times[0]) > 1e-12:
        fail(f"the series' times (axial strain) do not start at 0 and grow: {times}")
    if [t for t, _ in series["contacts"]] != times:
        fail("the contacts' series has other times than the particles'")
    largest = []
    for _, name in states:
        grid = read_file(os.path.join(out, name))
        if grid.GetNumberOfPoints() != 300:
            fail(f"{name}: {grid.GetNumberOfPoints()} spheres, not 300")
        d = vtk_to_numpy(grid.GetPointData().GetArray("displacement_m"))
        largest.append(float((d * d).sum(axis=1).max()) ** 0.5)
    print(f"largest displacement since the first state, m: {largest}")
    if largest[0] != 0 or not largest[-1] > 1e-5:
        fail(f"displacements {largest}: the first state's must be 0, the sheared one's not")
    p_kpa = contact_mean_stress_kpa(read_file(os.path.join(out, series["contacts"][-1][1])),
                                    vtk_to_numpy)
    text = subprocess.run([args.vsl, "show", job, "--db", db], capture_output=True, text=True,
                          timeout=120).stdout
    start = text.index("summary:\n") + len("summary:\n")
    summary = json.JSONDecoder().raw_decode(text[start:])[0]
    print(f"last state's contact mean stress {p_kpa:.2f} kPa, the test's p_end {summary['p_end_kPa']:.2f}")
    if abs(p_kpa - summary["p_end_kPa"]) > 0.05 * summary["p_end_kPa"]:
        fail(f"the last state's forces give {p_kpa:.2f} kPa, the test ended at {summary['p_end_kPa']}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vsl", required=True)
    args = ap.parse_args()
    try:
        from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
        from vtkmodules.util.numpy_support import vtk_to_numpy
    except ImportError as e:
        fail(f"VTK's python module is missing (bash scripts/setup.sh installs python3-vtk9): {e}")

    with tempfile.TemporaryDirectory() as tmp:
        spec = {"kind": "generate", "spheres": SPHERES, "seed": 3, "target_porosity": 0.4,
                "p0_kPa": P0_KPA, "numerics": {"inertial_number": 0.01, "density_scale": 100}}
        db, job, out = run_and_export(args, tmp, spec, "generate")

        def read_file(path):
            r = vtkXMLUnstructuredGridReader()
            r.SetFileName(path)
            r.Update()
            if r.GetErrorCode() != 0:
                fail(f"VTK could not read {path} (error {r.GetErrorCode()})")
            return r.GetOutput()

        def read(part):
            return read_file(os.path.join(out, f"job-{job}-{part}.vtu"))

        particles = read("particles")
        n = particles.GetNumberOfPoints()
        print(f"particles.vtu: {n} points, {particles.GetNumberOfCells()} cells")
        if n != SPHERES or particles.GetNumberOfCells() != SPHERES:
            fail(f"{n} particles read back, the spec has {SPHERES}")
        radius = vtk_to_numpy(particles.GetPointData().GetArray("radius_m"))
        if not (radius > 0).all():
            fail("a radius is not positive")

        contacts = read("contacts")
        m = contacts.GetNumberOfCells()
        pts = vtk_to_numpy(contacts.GetPoints().GetData())
        fn = vtk_to_numpy(contacts.GetCellData().GetArray("normal_force_N"))
        force = vtk_to_numpy(contacts.GetCellData().GetArray("force_N"))
        cell = vtk_to_numpy(contacts.GetFieldData().GetArray("cell_m")).reshape(3, 3)
        volume = cell_volume(cell)
        print(f"contacts.vtu: {m} contacts, cell volume {volume:.4g} m^3")
        # the job's summary counts them too: z0 = 2 C / N
        text = subprocess.run([args.vsl, "show", job, "--db", db], capture_output=True, text=True,
                              timeout=120).stdout
        start = text.index("summary:\n") + len("summary:\n")
        summary = json.JSONDecoder().raw_decode(text[start:])[0]
        if m == 0 or abs(m - summary["z0"] * SPHERES / 2) > 0.5:
            fail(f"{m} contacts read back, the job counted {summary['z0'] * SPHERES / 2:g}")
        p_sum = 0.0
        for k in range(m):
            b = pts[2 * k + 1] - pts[2 * k]
            d = math.sqrt(float((b * b).sum()))
            along = float((force[k] * b).sum()) / d  # the force on j pushes it away from i
            if abs(along - fn[k]) > 1e-9 * max(1.0, abs(fn[k])):
                fail(f"contact {k}: normal_force_N {fn[k]} but its force along the branch is {along}")
            p_sum += fn[k] * d
        p_kpa = p_sum / (3 * volume) / 1e3
        print(f"mean stress of the contact forces: {p_kpa:.2f} kPa (consolidated to {P0_KPA})")
        if abs(p_kpa - P0_KPA) > 0.05 * P0_KPA:
            fail(f"the forces' mean stress {p_kpa:.2f} kPa is not the sample's p0 {P0_KPA} kPa")
        check_series(args, tmp, read_file, vtk_to_numpy)
    print("vtk_readback: 2 passed, 0 failed")


if __name__ == "__main__":
    main()

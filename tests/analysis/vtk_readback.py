#!/usr/bin/env python3
"""The .vtu files vsl writes, read back by VTK itself (Debian's python3-vtk9, the library
ParaView is built on): a small sample is generated with `vsl run`, written with
`vsl show ID --vtk DIR`, and read with vtkXMLUnstructuredGridReader. Checked: the particle
count is the spec's, the radii are positive, every contact's normal_force_N is its force vector
along its branch, and the mean stress of the contact forces, sum f_n |branch| / (3 V) over the
cell read from the file's field data, is the p0 the sample was consolidated to.

    python3 tests/analysis/vtk_readback.py --vsl build/vsl
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

SPHERES = 150
P0_KPA = 200.0


def fail(msg):
    print("vtk_readback: FAIL: " + msg)
    sys.exit(1)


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
        spec_path = os.path.join(tmp, "gen.json")
        with open(spec_path, "w") as f:
            json.dump(spec, f)
        db = os.path.join(tmp, "t.db")
        run = subprocess.run([args.vsl, "run", "--db", db, spec_path], capture_output=True,
                             text=True, timeout=600)
        if run.returncode != 0:
            fail("vsl run: " + run.stderr[-2000:])
        job = run.stdout.strip().splitlines()[-1]
        out = os.path.join(tmp, "vtk")
        show = subprocess.run([args.vsl, "show", job, "--db", db, "--vtk", out],
                              capture_output=True, text=True, timeout=120)
        if show.returncode != 0:
            fail("vsl show --vtk: " + show.stderr)

        def read(part):
            r = vtkXMLUnstructuredGridReader()
            r.SetFileName(os.path.join(out, f"job-{job}-{part}.vtu"))
            r.Update()
            if r.GetErrorCode() != 0:
                fail(f"VTK could not read the {part} file (error {r.GetErrorCode()})")
            return r.GetOutput()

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
        volume = abs(
            cell[0, 0] * (cell[1, 1] * cell[2, 2] - cell[1, 2] * cell[2, 1])
            - cell[0, 1] * (cell[1, 0] * cell[2, 2] - cell[1, 2] * cell[2, 0])
            + cell[0, 2] * (cell[1, 0] * cell[2, 1] - cell[1, 1] * cell[2, 0]))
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
    print("vtk_readback: 1 passed, 0 failed")


if __name__ == "__main__":
    main()

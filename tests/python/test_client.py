"""The client against a real `vsl serve`: jobs, series, samples, campaigns, references, errors."""
import io
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

import vsl_client
from vsl_client import VslError, parse_csv
from conftest import ROOT, discard, small_drained


def test_health_and_kinds(client):
    assert client.health()["status"] == "ok"
    assert "drained" in client.kinds()


def test_series_is_the_cli_csv_to_the_last_digit(client, server, done_drained):
    detail = client.job(done_drained)
    assert detail["state"] == "done"
    names = [s["name"] for s in detail["series"]]
    assert "main" in names
    for name in names:
        df = client.series(done_drained, name)
        cli = subprocess.run([server.vsl, "show", str(done_drained.id), "--csv", name,
                              "--db", server.db], capture_output=True, text=True, check=True)
        expected = parse_csv(cli.stdout)
        assert list(df.columns) == cli.stdout.splitlines()[0].split(",")
        assert list(df.columns) == list(expected.columns)
        assert len(df) > 0 and len(df) == len(expected)
        for col in df.columns:  # the same doubles, bit for bit (nan included)
            a, b = df[col].to_numpy(), expected[col].to_numpy()
            assert a.dtype == np.float64
            assert np.array_equal(a.view(np.int64), b.view(np.int64)), (name, col)
    main = client.series(done_drained, "main", columns=["eps1", "q_kPa"])
    assert list(main.columns) == ["eps1", "q_kPa"]


def test_result_is_the_summary(client, done_drained):
    summary = client.result(done_drained)
    assert summary == client.job(done_drained)["summary"]
    assert summary


def test_wait_prints_plain_lines_off_a_terminal(client, done_drained):
    out = io.StringIO()
    client.wait(done_drained, stream=out)
    assert out.getvalue().startswith(f"job {done_drained.id}: done 100%")
    assert "\r" not in out.getvalue()


def test_wait_draws_a_bar_on_a_terminal(client, done_drained):
    class Tty(io.StringIO):
        def isatty(self):
            return True

    out = Tty()
    client.wait(done_drained, stream=out)
    assert "\r" in out.getvalue() and "[" + "#" * 30 + "]" in out.getvalue()


def test_sample_as_arrays(client, generation):
    s = client.sample(generation)
    n = len(s.radii)
    assert n == 300 and s.positions.shape == (n, 3) and s.cell.shape == (3, 3)
    assert s.contacts.shape == (len(s.contact_i), 2) and len(s.contact_i) > n
    assert s.contacts.max() < n and s.branch.shape == (len(s.contact_i), 3)
    assert np.all(s.radii > 0) and np.all(s.normal_force_N >= 0)


def test_invalid_spec_names_every_field(client, dense_packing):
    bad = vsl_client.drained(sample=vsl_client.stored(999999), axial_strain_max=2.0,
                             numerics={"records": 1})
    for call in (client.validate, client.submit):
        with pytest.raises(VslError) as e:
            call(bad)
        assert e.value.status == 400 and e.value.code == "invalid_spec"
        assert {"axial_strain_max", "sample.id", "numerics.records"} <= set(e.value.fields)
        for field in ("axial_strain_max", "sample.id", "numerics.records"):
            assert field in str(e.value)


def test_validate_gives_the_canonical_spec(client, dense_packing):
    canonical = client.validate(small_drained(dense_packing))
    assert canonical["kind"] == "drained" and "inertial_number" in canonical["numerics"]


def test_a_typo_fails_in_python():
    with pytest.raises(TypeError, match="axial_strain_mx"):
        vsl_client.drained(sample=vsl_client.stored(1), axial_strain_mx=0.1)
    with pytest.raises(TypeError, match="inertial_numbr"):
        vsl_client.drained(sample=vsl_client.generate(numerics={"inertial_numbr": 0.01}))
    with pytest.raises(TypeError, match="p0_kPa"):
        vsl_client.drained(sample=vsl_client.stored(1), p0_kPa="300")
    with pytest.raises(TypeError, match="sample"):
        vsl_client.drained(p0_kPa=300)
    with pytest.raises(ValueError, match="exactly one"):
        vsl_client.cyclic_undrained(sample=vsl_client.stored(1))


def test_not_found_is_a_vsl_error(client):
    with pytest.raises(VslError) as e:
        client.job(999999)
    assert e.value.status == 404 and e.value.code == "not_found"


def test_cancel(client, dense_packing):
    job = client.submit(small_drained(dense_packing, axial_strain_max=0.5,
                                      numerics={"inertial_number": 1e-4}))
    answer = client.cancel(job)
    assert answer["cancel_requested"]
    with pytest.raises(vsl_client.JobFailed) as e:
        client.wait(job, progress=False, timeout=30)
    assert e.value.state == "cancelled"
    assert client.wait(job, progress=False, check=False)["state"] == "cancelled"


def test_ctrl_c_leaves_the_job_running(client, server, dense_packing):
    job = client.submit(small_drained(dense_packing, axial_strain_max=0.5,
                                      numerics={"inertial_number": 1e-4}))
    script = (f"import sys; sys.path.insert(0, {str(ROOT / 'clients/python')!r})\n"
              "import vsl_client\n"
              "print('waiting', flush=True)\n"
              f"vsl_client.Client({server.url!r}).wait({job.id}, poll=0.1)\n")
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline() == "waiting\n"
        time.sleep(0.5)  # into the waiting loop
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=20)
        assert p.returncode != 0 and "KeyboardInterrupt" in err
        assert f"job {job.id} keeps running on the service" in err
        assert client.job(job)["state"] in ("queued", "running")
        assert not client.job(job)["cancel_requested"]
    finally:
        p.kill()
        discard(client, job)


def test_references_and_compare(client, done_drained):
    main = client.series(done_drained, "main", columns=["eps1", "q_kPa"])
    lab = pd.DataFrame({"eps1 [-]": main["eps1"], "q_kPa [kPa]": main["q_kPa"] * 1.05})
    ref = client.upload_reference("pytest lab", lab)
    try:
        assert any(r["id"] == ref["id"] for r in client.references())
        back = client.reference(ref["id"])
        assert list(back.columns) == ["eps1 [-]", "q_kPa [kPa]"]
        assert np.array_equal(back["q_kPa [kPa]"].to_numpy(), lab["q_kPa [kPa]"].to_numpy())
        cmp = client.compare(jobs=[done_drained], refs=[ref["id"]], x="eps1", y="q_kPa")
        assert len(cmp["curves"]) == 2 and cmp["reference"]["id"] == ref["id"]
    finally:
        client.delete_reference(ref["id"])


def test_every_builder_gives_a_spec_the_service_accepts(client, dense_packing):
    sample = vsl_client.packing(dense_packing)
    specs = [vsl_client.generate(spheres=100, seed=2),
             vsl_client.drained(sample=sample), vsl_client.undrained(sample=sample),
             vsl_client.q_constant(sample=sample, q_kPa=100),
             vsl_client.cyclic_undrained(sample=sample, cyclic_stress_ratio=0.1),
             vsl_client.proportional(sample=sample, strain_turning_points=[0.01, 0.005]),
             vsl_client.circular(sample=sample, I2_kPa=50),
             vsl_client.program(sample=sample, p0_kPa=300,
                                preset={"name": "cyclic_simple_shear", "csr": 0.1})]
    assert {s.kind for s in specs} == set(client.kinds())
    for spec in specs:
        assert client.validate(spec)["kind"] == spec.kind
    sweep = vsl_client.sweep(base=specs[1], rows=[{"contact.mu_max": 0.8}])
    assert client.validate(sweep)["kind"] == "sweep"

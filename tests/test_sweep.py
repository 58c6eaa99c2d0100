"""Tire design sweeps (rig.sweep): specification, sampling, executors, resume and failures."""

import json
from pathlib import Path

import numpy as np
import pytest

from rig.cli import main
from rig.errors import SweepError
from rig.sweep import SweepSpec, read_job, run_sweep

FAST = dict(f_min=30.0, f_max=70.0, df=1.0)


def spec(**kw):
    base = dict(
        parameters={"tire_static_scale": [0.8, 1.25], "tire_dynamic_scale": [0.7, 1.4]},
        samples=3,
        seed=5,
        validate_fraction=0.0,
        **FAST,
    )
    base.update(kw)
    return SweepSpec(**base)


@pytest.mark.parametrize(
    "kw, message",
    [
        (
            dict(parameters={"tyre_scale": [0.5, 2]}),
            "parameter 'tyre_scale' is not sweepable; valid: tire_static_scale",
        ),
        (
            dict(parameters={"tire_static_scale": [2.0, 1.0]}),
            "parameter tire_static_scale: latin_hypercube needs [lo, hi] with 0 < lo < hi",
        ),
        (dict(sampling="sobol"), "sampling 'sobol' is not one of latin_hypercube, full_factorial"),
        (dict(validate_fraction=1.5), "validate_fraction must lie in [0, 1]; got 1.5"),
        (
            dict(sampling="full_factorial", parameters={"tire_static_scale": [1.0, 50.0]}),
            "parameter tire_static_scale: assembled: option tire_static_scale=50.0 is outside [0.3, 3.0]",
        ),
        (
            dict(parameters={"spring_rate_n_per_m": [700.0, 1500.0]}),
            "parameter spring_rate_n_per_m: assembled: option spring_rate_n_per_m=700.0 is outside [824.0, 1538.0]",
        ),
    ],
)
def test_bad_specifications_are_refused_by_name(kw, message):
    with pytest.raises(SweepError) as info:
        spec(**kw)
    assert str(info.value).startswith(message)


def test_latin_hypercube_is_seeded_stratified_and_in_range():
    s = spec(samples=40)
    a, b = s.points(), s.points()
    assert a == b and len(a) == 40
    x = np.log([p["tire_static_scale"] for p in a])
    lo, hi = np.log(0.8), np.log(1.25)
    assert np.all((x >= lo) & (x <= hi))
    # one point in each of the 40 equal (log) strata
    assert sorted(np.floor((x - lo) / (hi - lo) * 40).astype(int)) == list(range(40))
    assert spec(samples=40, seed=6).points() != a


def test_full_factorial_and_the_validated_share():
    s = spec(
        sampling="full_factorial",
        parameters={"tire_static_scale": [0.9, 1.0, 1.1], "tread_scale": [0.5, 2.0]},
        validate_fraction=0.5,
    )
    pts = s.points()
    assert len(pts) == 6 and {p["tread_scale"] for p in pts} == {0.5, 2.0}
    assert len(s.validated(len(pts))) == 3 and s.validated(6) == s.validated(6)


def test_toml_spec_and_cli_errors(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text("samples = 2\nsed = 1\n[parameters]\ntire_static_scale = [0.9, 1.1]\n")
    assert main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.strip().startswith(f"rig: {path}: unknown key(s) sed; valid:")
    assert main(["sweep", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")]) == 2
    path.write_text(
        "samples = 2\n[frequency]\nf_min = 30.0\nf_max = 40.0\ndf = 2.0\n[parameters]\ntire_dynamic_scale = [0.9, 1.1]\n"
    )
    s = SweepSpec.from_toml(path)
    assert s.samples == 2 and s.df == 2.0 and list(s.parameters) == ["tire_dynamic_scale"]


@pytest.mark.slow
def test_local_dask_and_ray_executors_give_identical_results(tmp_path):
    """The same jobs on a local process pool, a Dask LocalCluster and a local Ray instance, bit
    for bit; the validated point's prediction matches its full simulation (recoupling is exact
    here up to the hub-z interface's neglect of the hub rotations)."""
    s = spec(samples=2, validate_fraction=0.5)
    for executor in ("local", "dask", "ray"):
        run_sweep(s, tmp_path / executor, executor=executor, workers=2, progress=False)
    for i in range(2):
        a = read_job(tmp_path / "local", i)
        for other in ("dask", "ray"):
            b = read_job(tmp_path / other, i)
            assert np.array_equal(a["predicted"], b["predicted"]) and np.array_equal(
                a["tire"], b["tire"]
            )
    checked = [i for i in range(2) if "simulated" in read_job(tmp_path / "local", i)]
    assert len(checked) == 1
    r = read_job(tmp_path / "local", checked[0])
    assert np.abs(r["predicted"] - r["simulated"]).max() / np.abs(r["simulated"]).max() < 0.2


def _fails_on_2(job):
    """A point whose job always raises (job 2), the others run normally."""
    from rig.sweep import run_job

    if job.index == 2:
        raise ValueError("tire model refused this point")
    return run_job(job)


def test_resume_redoes_only_missing_jobs_and_a_bad_point_loses_nothing(tmp_path):
    s = spec(sampling="full_factorial", parameters={"tire_static_scale": [1.0, 1.1, 1.2]})
    index = run_sweep(s, tmp_path, workers=2, progress=False, job_function=_fails_on_2)
    status = {j["index"]: j for j in index["jobs"]}
    assert status[0]["status"] == status[1]["status"] == "done"
    assert (
        status[2]["status"] == "failed"
        and status[2]["attempts"] == 2
        and "refused" in status[2]["error"]
    )
    before = read_job(tmp_path, 1)["predicted"]
    (tmp_path / "jobs" / "job_00001.h5").unlink()
    index = run_sweep(s, tmp_path, workers=2, resume=True, progress=False, job_function=_fails_on_2)
    status = {j["index"]: j for j in index["jobs"]}
    assert status[0].get("resumed") is True and "resumed" not in status[1]
    assert np.array_equal(read_job(tmp_path, 1)["predicted"], before)
    assert json.loads((tmp_path / "index.json").read_text())["n_jobs"] == 3
    # Beside the index, the table a spreadsheet opens: a row per job, the failed one's peaks empty.
    import csv

    rows = list(csv.DictReader((tmp_path / "table.csv").open()))
    assert [r["status"] for r in rows] == ["done", "done", "failed"]
    assert [float(r["tire_static_scale"]) for r in rows] == [1.0, 1.1, 1.2]
    for r, j in zip(rows[:2], index["jobs"][:2], strict=True):
        assert float(r["predicted_top_peak_hz"]) == j["results"]["predicted_top_peak_hz"]
    assert rows[2]["predicted_top_peak_hz"] == ""


def _dies_once(job):
    """Kills its own worker process the first time it sees job 1 (a marker file remembers)."""
    import os
    from pathlib import Path

    from rig.sweep import run_job

    marker = Path(os.environ["RIG_TEST_MARKER"])
    if job.index == 1 and not marker.exists():
        marker.write_text("killed")
        os._exit(9)
    return run_job(job)


def test_a_killed_worker_is_retried_and_the_sweep_finishes(tmp_path, monkeypatch):
    monkeypatch.setenv("RIG_TEST_MARKER", str(tmp_path / "marker"))
    index = run_sweep(
        spec(samples=3), tmp_path / "out", workers=2, progress=False, job_function=_dies_once
    )
    status = {j["index"]: j for j in index["jobs"]}
    assert (tmp_path / "marker").exists()
    assert all(status[i]["status"] == "done" for i in range(3))
    assert status[1]["attempts"] == 2


def test_spring_rate_points_get_their_own_suspension(tmp_path):
    """A suspension parameter gives each distinct suspension its own decoupling: each car is
    predicted within the hub-z interface's error of its full simulation, and the change the
    stiffer spring makes (about 1 % of the hub receptance, the tire dominates) is predicted."""
    s = spec(
        sampling="full_factorial",
        parameters={"spring_rate_n_per_m": [1199.0, 1538.0], "tire_dynamic_scale": [1.2]},
        validate_fraction=1.0,
        f_min=5.0,
        f_max=30.0,
    )
    index = run_sweep(s, tmp_path, workers=2, progress=False)
    assert [j["status"] for j in index["jobs"]] == ["done", "done"]
    stock, stiff = read_job(tmp_path, 0), read_job(tmp_path, 1)
    assert np.array_equal(stock["tire"], stiff["tire"])  # the same (stiffer) tire on both
    for r in (stock, stiff):
        assert np.abs(r["predicted"] - r["simulated"]).max() / np.abs(r["simulated"]).max() < 0.05
    change_predicted = stiff["predicted"] - stock["predicted"]
    change_simulated = stiff["simulated"] - stock["simulated"]
    assert np.abs(change_predicted - change_simulated).max() < 0.1 * np.abs(change_simulated).max()


def test_full_hub_interface_carries_a_wheel_mass_change_that_hub_z_cannot():
    """A lighter wheel moves the car's top peak through the wheel's inertia on the hub
    rotations: recoupling on the five hub DOFs predicts it, on hub z alone it does not."""
    from rig.sweep import Job, run_job, suspension_for

    f = np.arange(30.0, 70.0, 0.5)
    err = {}
    for interface in ("hub_z", "full"):
        S = suspension_for(f, interface=interface).H
        r = run_job(Job(0, {"wheel_mass_scale": 0.83}, f, S, "stock", True, interface))
        err[interface] = (
            np.abs(r["predicted"] - r["simulated"]).max() / np.abs(r["simulated"]).max()
        )
    assert err["full"] < 0.01 and err["hub_z"] > 10 * err["full"]


def test_an_unreachable_cluster_is_one_line_before_any_work(tmp_path, capsys, monkeypatch):
    """--executor dask at an address nobody listens on, --executor ray --address auto with no
    cluster on this machine: one line naming the address, exit 2, within seconds and before
    a suspension is decoupled."""
    import socket
    import tempfile
    import time

    path = tmp_path / "s.toml"
    path.write_text(
        "samples = 2\n[frequency]\nf_min = 30.0\nf_max = 40.0\ndf = 2.0\n[parameters]\ntire_dynamic_scale = [0.9, 1.1]\n"
    )
    monkeypatch.setattr(
        "rig.sweep.run.suspension_for",
        lambda *a, **k: pytest.fail("did work before checking the cluster"),
    )
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    t0 = time.monotonic()
    assert (
        main(
            [
                "sweep",
                str(path),
                "--out",
                str(tmp_path / "o"),
                "--executor",
                "dask",
                "--address",
                f"tcp://127.0.0.1:{port}",
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"no Dask scheduler answers at tcp://127.0.0.1:{port}" in err
    assert time.monotonic() - t0 < 10
    if not (Path(tempfile.gettempdir()) / "ray" / "ray_current_cluster").exists():
        assert (
            main(
                [
                    "sweep",
                    str(path),
                    "--out",
                    str(tmp_path / "o"),
                    "--executor",
                    "ray",
                    "--address",
                    "auto",
                ]
            )
            == 2
        )
        assert "no Ray cluster is running on this machine" in capsys.readouterr().err


def test_the_example_spec_runs_and_ends_with_an_accuracy_line(tmp_path, capsys):
    """experiments/design/example_sweep.toml (the README's example) through `rig sweep`: every
    job done, and the last line says how well the validated points were predicted, as does
    index.json."""
    example = (
        Path(__file__).resolve().parent.parent / "experiments" / "design" / "example_sweep.toml"
    )
    assert main(["sweep", str(example), "--out", str(tmp_path / "s"), "--workers", "2"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert out[-2].endswith("4 jobs, 0 failed")
    assert out[-1].startswith("accuracy on 2 validated point(s): top peak within ")
    acc = json.loads((tmp_path / "s" / "index.json").read_text())["accuracy"]
    assert (
        acc["validated"] == 2
        and 0 <= acc["max_peak_error_pct"] < 1.0
        and acc["max_frf_error"] < 0.1
    )


def test_a_spec_says_what_it_cannot_mean(tmp_path):
    """samples with full_factorial, and an unknown key under [frequency], are errors naming them."""
    path = tmp_path / "s.toml"
    path.write_text(
        'sampling = "full_factorial"\nsamples = 5\n[parameters]\ntire_static_scale = [0.9, 1.1]\n'
    )
    with pytest.raises(SweepError, match="samples applies to latin_hypercube"):
        SweepSpec.from_toml(path)
    path.write_text("[frequency]\nfmax = 60.0\n[parameters]\ntire_static_scale = [0.9, 1.1]\n")
    with pytest.raises(SweepError, match=r"unknown key\(s\) fmax under \[frequency\]"):
        SweepSpec.from_toml(path)

"""HDF5 FRF files and the `rig` command line."""

import re

import h5py
import numpy as np
import pytest

import fbs
from rig.cli import main
from rig.errors import StoreError
from rig.io.store import Series, StoredFRF, provenance, read_frfs, write_frfs
from rig.io.viewer import entity_paths


def frf():
    f = np.linspace(1, 10, 5)
    return fbs.FRF(
        f,
        (np.arange(20) + 1j).reshape(5, 2, 2),
        ["hub:z", "sprung:z"],
        ["hub:z", "hub:x"],
        "accelerance",
    )


def test_round_trip_keeps_everything(tmp_path):
    path = tmp_path / "a.h5"
    coh = np.full((5, 2, 2), 0.99)
    raw = {"force": Series(np.arange(10.0), 0.00025, "N", ("load-cell force",))}
    write_frfs(path, {"assembled": StoredFRF(frf(), coh, provenance({"x": 1}, seed=7), raw)})
    back = read_frfs(path)["assembled"]
    np.testing.assert_array_equal(back.frf.H, frf().H)
    assert back.frf.outputs == ("hub:z", "sprung:z") and back.frf.quantity == "accelerance"
    np.testing.assert_array_equal(back.coherence, coh)
    assert back.provenance["seed"] == 7 and len(back.provenance["mjcf_sha256"]) == 64
    np.testing.assert_array_equal(back.raw["force"].samples, np.arange(10.0))
    assert (back.raw["force"].timestep_s, back.raw["force"].units, back.raw["force"].columns) == (
        0.00025,
        "N",
        ("load-cell force",),
    )
    assert not any(p.name.endswith(".tmp") for p in tmp_path.iterdir())


def test_foreign_truncated_and_missing_files_are_refused(tmp_path):
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as h5:
        h5.attrs["format"] = "something-else"
    with pytest.raises(StoreError) as info:
        read_frfs(foreign)
    assert (
        str(info.value)
        == f"{foreign}: not a virtual-shaker-rig/frf file (format attribute 'something-else')"
    )
    good = tmp_path / "good.h5"
    write_frfs(good, {"g": StoredFRF(frf())})
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(good.read_bytes()[:600])
    with pytest.raises(StoreError) as info:
        read_frfs(truncated)
    assert str(info.value).startswith(f"{truncated}: not an HDF5 file or truncated")
    with pytest.raises(StoreError) as info:
        read_frfs(tmp_path / "nope.h5")
    assert str(info.value) == f"{tmp_path / 'nope.h5'}: no such file"


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            "linear rolling_road --out x.h5".split(),
            "rig: unknown configuration 'rolling_road'; valid: bare, assembled, tire_only, suspension_only",
        ),
        (
            "run assembled --excitation stepped-sine --df 0 --out x.h5".split(),
            "rig: --df must be positive; got 0.0",
        ),
        (
            "run assembled --excitation stepped-sine --level -1 --out x.h5".split(),
            "rig: --level must be a positive number of newtons; got -1.0",
        ),
        (
            "linear tire_only --f-max 900 --out x.h5".split(),
            "rig: --f-max 900 Hz is above what the 0.25 ms timestep resolves (500 Hz)",
        ),
        (
            "run assembled --excitation sweep --tail-s -1 --out x.h5".split(),
            "rig: --tail-s must be a non-negative number of seconds; got -1.0",
        ),
        (["show", "missing.h5"], "rig: missing.h5: no such file"),
        (
            "linear assembled --option tire --out x.h5".split(),
            "rig: --option expects key=value; got 'tire'",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err == message + "\n"


def test_linear_then_show(tmp_path, capsys):
    out = tmp_path / "tire.h5"
    assert main("linear tire_only --f-min 30 --f-max 60 --df 0.1 --out".split() + [str(out)]) == 0
    assert main(["show", str(out)]) == 0
    text = capsys.readouterr().out
    assert (
        "tire_only" in text and "47.3" in text
    )  # the calibrated peak of the wire-preloaded tire alone
    assert (tmp_path / "tire.png").stat().st_size > 0


def test_run_random_stores_h1_h2_and_coherence(tmp_path):
    out = tmp_path / "random.h5"
    argv = (
        "run tire_only --option excitation=virtual --excitation random --f-min 20 --f-max 80 --df 0.5 --level 0.05 --averages 2 --quantity receptance --out".split()
        + [str(out), "--rerun", str(tmp_path / "random.rrd")]
    )
    assert main(argv) == 0
    groups = read_frfs(out)
    force, dt = (
        groups["tire_only"].raw["force_n"].samples,
        groups["tire_only"].raw["force_n"].timestep_s,
    )
    response = groups["tire_only"].raw["response"].samples
    assert dt == 0.25e-3 and force.shape == (2 * 2.0 / dt,) and response.shape == (force.size, 1)
    assert np.std(force[: force.size // 4]) > 0.04  # the burst, at its 0.05 N RMS level
    paths = entity_paths(tmp_path / "random.rrd")
    assert {
        "/series/force_n",
        "/series/hub_z/displacement",
        "/series/hub_z/acceleration_m_per_s2",
    } <= set(paths)
    assert set(groups) == {"tire_only", "tire_only_H2"}
    h1, h2 = groups["tire_only"], groups["tire_only_H2"]
    assert h1.frf.frequency_hz[0] == 20.0 and np.allclose(np.diff(h1.frf.frequency_hz), 0.5)
    assert h1.coherence.shape[0] == h1.frf.frequency_hz.size and h1.coherence.min() > 0.99
    np.testing.assert_allclose(np.abs(h2.frf.H), np.abs(h1.frf.H), rtol=0.02)


@pytest.mark.slow
def test_a_sweep_without_tail_warns_in_one_line(tmp_path):
    """The leakage warning reaches the terminal as one `rig: warning:` line (own process, so
    pytest's warning capture stays out of the way)."""
    import subprocess
    import sys

    argv = (
        "run tire_only --option excitation=virtual --excitation sweep --f-min 20 --f-max 80 --df 1 --level 0.05 --tail-s 0 --out".split()
        + [str(tmp_path / "s.h5")]
    )
    done = subprocess.run(
        [sys.executable, "-c", f"from rig.cli import main; raise SystemExit(main({argv!r}))"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert done.stderr.startswith(
        "rig: warning: response has not died out at the end of each record"
    )
    assert done.stderr.count("\n") == 1


def test_run_drives_the_shaker_and_divides_by_the_load_cell(tmp_path, built):
    """tire_only has the wire and shaker by default: the CLI run drives the coil and its FRF,
    per load-cell force, equals the linearised measured FRF."""
    from rig.measure.linear import measured_frf

    out = tmp_path / "shaker.h5"
    argv = (
        "run tire_only --excitation multisine --f-min 5 --f-max 60 --df 0.5 --level 0.05 --quantity receptance --out".split()
        + [str(out)]
    )
    assert main(argv) == 0
    got = read_frfs(out)["tire_only"].frf
    assert got.inputs == ("hub:z",)
    want = measured_frf(
        built("tire_only"),
        outputs=got.outputs,
        frequency_hz=got.frequency_hz,
        quantity="receptance",
    )
    assert np.abs(got.H / want.H - 1).max() < 1e-3


def test_run_files_of_the_car_and_the_suspension_decouple_the_tire(tmp_path, built):
    """Measured FRFs reach fbs as they are: `rig run` of the assembled car (through the wire)
    and of the suspension alone (on the stinger) are both per upward force on the hub, labelled
    hub:z, so fbs.decouple on the two files gives the tire, as the linearised twin's FRFs do."""
    import fbs
    from rig.measure.linear import measured_hub_z

    files = {}
    for name, config, option in (
        ("car", "assembled", "excitation=wire"),
        ("suspension", "suspension_only", "support=stinger"),
    ):
        files[name] = tmp_path / f"{name}.h5"
        argv = [
            "run",
            config,
            "--option",
            option,
            "--option",
            "friction=false",
            "--excitation",
            "stepped-sine",
            "--f-min",
            "30",
            "--f-max",
            "60",
            "--df",
            "6",
            "--level",
            "0.1",
            "--quantity",
            "receptance",
            "--out",
            str(files[name]),
        ]
        assert main(argv) == 0
    car, suspension = (
        read_frfs(files[n])[c].frf
        for n, c in (("car", "assembled"), ("suspension", "suspension_only"))
    )
    assert car.inputs == suspension.inputs == ("hub:z",)
    tire = fbs.decouple(
        car.select(["hub:z"], None), suspension.select(["hub:z"], None), interface=["hub:z"]
    )
    f = car.frequency_hz
    want = fbs.decouple(
        measured_hub_z(built("assembled", excitation="wire", friction=False), f),
        measured_hub_z(built("suspension_only", support="stinger", friction=False), f),
        interface=["hub:z"],
    )
    assert np.abs(tire.H / want.H - 1).max() < 1e-2


def test_run_stepped_sine_stores_each_lines_last_cycle(tmp_path):
    """Through the shaker: the stored cycles are the load-cell force and the responses."""
    out = tmp_path / "ss.h5"
    argv = (
        "run tire_only --excitation stepped-sine --f-min 40 --f-max 50 --df 10 --level 0.05 --out".split()
        + [str(out)]
    )
    assert main(argv) == 0
    cycles = read_frfs(out)["tire_only"].cycles
    assert cycles.key.tolist() == [40.0, 50.0]
    assert (cycles.force_label, cycles.columns) == ("load-cell force", ("hub:z",))
    force, response = cycles.of(50.0)
    dt = cycles.timestep_s
    assert (
        force.shape == (round(1 / (50 * dt)),)
        and np.abs(force).max() > 0
        and response.shape == (force.size, 1)
    )


def test_export_uff_round_trip(tmp_path):
    import pyuff

    h5 = tmp_path / "a.h5"
    write_frfs(h5, {"assembled": StoredFRF(frf())})
    uff = tmp_path / "a.uff"
    assert main(["export", str(h5), "--uff", str(uff)]) == 0
    sets = pyuff.UFF(str(uff)).read_sets()
    sets = [d for d in (sets if isinstance(sets, list) else [sets]) if d["type"] == 58]
    assert len(sets) == 4  # 2 outputs x 2 inputs
    first = sets[0]
    assert (first["rsp_node"], first["rsp_dir"], first["ref_node"], first["ref_dir"]) == (
        1,
        3,
        1,
        3,
    )
    np.testing.assert_allclose(first["data"], frf().H[:, 0, 0], rtol=1e-10)
    np.testing.assert_allclose(first["x"], frf().frequency_hz)


def test_collect_results_builds_its_headline_table_from_summary_json(tmp_path):
    """The results page's headline table shows what the studies' summary.json files hold (here
    values no study would measure), under the seed's values, and names studies not yet run."""
    import json

    for study, summary in (
        ("rig_validation", {"arm_peaks_hz": [12.125, 15.875], "first_vertical_peak_hz": 8.0625}),
        ("suspension_known", {"tire_alone_peak_hz": 46.8125}),
    ):
        (tmp_path / study).mkdir()
        (tmp_path / study / "summary.json").write_text(json.dumps(summary))
        (tmp_path / study / "report.md").write_text(f"# {study} title\n\n| a | b |\n")
    from studies import load_study

    assert load_study("collect_results.py").main(["--results", str(tmp_path)]) == 0
    page = (tmp_path / "RESULTS.md").read_text()
    assert (
        "| assembled car, control-arm peaks 10-20 Hz (Hz) | 13.5, 14.7, 16.5 | 12.12, 15.88 |"
        in page
    )
    assert "| assembled car, first vertical mode (Hz) | 9 | 8.062 |" in page
    assert "| tire alone, stock (Hz) | 47.3 | 46.81 |" in page
    assert (
        "decoupled_tire_peak_hz_stock` |" in page and "| missing |" in page
    )  # the key the summary lacks
    assert "tire alone, soft" not in page  # tire_known has not run
    assert "Not run yet: tire_known" in page


def test_results_are_written_with_the_umask_not_private(tmp_path):
    """frfs.h5, summary.json and report.md are renamed into place from temporary files; those
    take the user's umask (0644 under 022, 0664 under 002), as the PNGs do, not mkstemp's 0600."""
    import os
    import stat

    from rig.study.report import write_report, write_summary

    f = np.linspace(1.0, 10.0, 5)
    frf = fbs.FRF(f, np.ones((5, 1, 1), complex), ["hub:z"], ["hub:z"], "receptance")
    for umask in (0o022, 0o002):
        old = os.umask(umask)
        try:
            out = tmp_path / f"u{umask:o}"
            write_frfs(out / "frfs.h5", {"x": StoredFRF(frf)})
            write_summary(out, {"a": 1})
            write_report(out, "t", [("q", 1, 2, "")])
        finally:
            os.umask(old)
        for name in ("frfs.h5", "summary.json", "report.md"):
            assert stat.S_IMODE((out / name).stat().st_mode) == 0o666 & ~umask, name
    assert not list(tmp_path.rglob("*.tmp"))


def test_every_cli_command_works_on_the_bare_rig(tmp_path):
    """The bare rig records only its plate: `linear`, `run` (every excitation), `show` and
    `export` take it like any other configuration."""
    assert (
        main(["linear", "bare", "--out", str(tmp_path / "b.h5"), "--f-max", "20", "--df", "1"]) == 0
    )
    assert read_frfs(tmp_path / "b.h5")["bare"].frf.outputs == ("plate:z",)
    for excitation in ("stepped-sine", "multisine", "sweep", "random"):
        out = tmp_path / f"{excitation}.h5"
        assert (
            main(
                [
                    "run",
                    "bare",
                    "--excitation",
                    excitation,
                    "--f-min",
                    "5",
                    "--f-max",
                    "20",
                    "--df",
                    "1",
                    "--level",
                    "0.1",
                    "--out",
                    str(out),
                    "--tail-s",
                    "1",
                ]
            )
            == 0
        ), excitation
        assert read_frfs(out)["bare"].frf.inputs == ("plate:z",)
    assert main(["show", str(tmp_path / "b.h5")]) == 0
    assert main(["export", str(tmp_path / "b.h5"), "--uff", str(tmp_path / "b.uff")]) == 0


def test_bad_paths_exit_2_with_one_line_before_any_work(tmp_path, capsys, monkeypatch):
    """A folder as --out, an unwritable folder, an unwritable --rerun or --uff, --spawn without a
    display: one line, exit 2, before a model is built."""
    import os

    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    (tmp_path / "folder.h5").mkdir()
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(
        "rig.cli._build", lambda *a, **k: pytest.fail("built a model before checking the paths")
    )
    cases = [
        (
            ["linear", "assembled", "--out", str(tmp_path / "folder.h5")],
            "is a folder; give a file name",
        ),
        (
            "run assembled --excitation stepped-sine --out".split() + [str(locked / "x.h5")],
            "not writable",
        ),
        (
            "run assembled --excitation stepped-sine --out".split()
            + [str(tmp_path / "x.h5"), "--rerun", str(locked / "x.rrd")],
            "--rerun",
        ),
        (["linear", "assembled", "--out", str(tmp_path / "y.h5"), "--spawn"], "needs a display"),
    ]
    if os.geteuid() == 0:  # root writes anywhere: the permission cases cannot fail
        cases = [c for c in cases if "locked" not in " ".join(c[0])]
    for argv, message in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, (argv, err)
    assert main(["export", str(tmp_path / "missing.h5"), "--uff", str(tmp_path / "folder.h5")]) == 2
    assert "is a folder" in capsys.readouterr().err


def test_resume_says_when_a_test_is_complete_and_refuses_another_test(tmp_path, capsys):
    """A finished file: run again without --resume or --force is refused; --resume of the same
    test says it is complete and does nothing; --resume with another level or excitation is
    refused naming what differs; --force reruns."""
    out = tmp_path / "t.h5"
    argv = "run tire_only --excitation stepped-sine --f-min 30 --f-max 34 --df 2 --out".split() + [
        str(out)
    ]
    assert main(argv) == 0
    stamp = out.stat().st_mtime_ns
    capsys.readouterr()
    assert (
        main(argv) == 2
        and "exists (a finished test); --resume continues the same test, --force overwrites it"
        in capsys.readouterr().err
    )
    assert (
        main(argv + ["--resume"]) == 0
        and "this test is complete; nothing to do" in capsys.readouterr().out
    )
    assert out.stat().st_mtime_ns == stamp
    assert (
        main(argv + ["--resume", "--level", "0.2"]) == 2
        and "differs in level_n" in capsys.readouterr().err
    )
    other = "run tire_only --excitation multisine --f-min 30 --f-max 34 --df 2 --out".split() + [
        str(out),
        "--resume",
    ]
    assert main(other) == 2 and re.search(
        r"differs in .*excitation 'stepped-sine' -> 'multisine'", capsys.readouterr().err
    )
    assert main(argv + ["--force"]) == 0 and out.stat().st_mtime_ns != stamp


@pytest.mark.slow
def test_sigterm_keeps_the_finished_lines_and_names_the_resume_command(tmp_path):
    """SIGTERM (like Ctrl-C) ends a stepped sine with one line that says how many lines are kept
    and names the --resume command, exit 143 (128 + SIGTERM; Ctrl-C gives 130); the checkpoint
    holds the finished lines, and --resume finishes the test."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "t.h5"
    argv = [
        sys.executable,
        "-m",
        "rig.cli",
        "run",
        "assembled",
        "--excitation",
        "stepped-sine",
        "--f-min",
        "2",
        "--f-max",
        "70",
        "--df",
        "0.05",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while (
        not out.exists() and time.monotonic() < deadline
    ):  # the first checkpoint: some lines are done
        time.sleep(0.2)
    time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err[-2000:]
    last = [line for line in err.splitlines() if line.startswith("rig:")]
    assert (
        len(last) == 1
        and re.search(r"interrupted; \d+ of 1361 lines are kept in ", last[0])
        and last[0].endswith("--resume")
    )
    with h5py.File(out, "r") as h5:
        done = int(h5["assembled/checkpoint/done"][()].sum())
    assert done > 0
    resumed = subprocess.run(argv + ["--resume"], capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert read_frfs(out)["assembled"].frf.frequency_hz.size == 1361


def test_the_default_band_shows_the_cars_dominant_peak(tmp_path, capsys):
    """`rig linear assembled` on its default band (to 70 Hz): `rig show` lists the dominant
    peak near 45 Hz, which a band ending at 60 Hz hid (its valley above it was cut off)."""
    out = tmp_path / "a.h5"
    assert main("linear assembled --df 0.25 --out".split() + [str(out)]) == 0
    capsys.readouterr()
    assert main(["show", str(out)]) == 0
    table = capsys.readouterr().out
    hub_row = next(line for line in table.splitlines() if " hub:z " in line)
    assert any(
        40.0 < float(p.split(" (")[0]) < 50.0 for p in hub_row.split(None, 3)[3].split(", ")
    ), hub_row


def test_uff_nodes_are_the_same_in_every_file_and_read_back_by_pyuff(tmp_path):
    """A car file (hub, unsprung, sprung) and a tire file (hub only): hub:z is node 1, +3 in
    both, unsprung:z node 2 and sprung:z node 3 whatever else the file holds; the reference
    direction is +3 (per force on the structure up); pyuff reads back the same numbers."""
    import pyuff

    from rig.io.uff import UFF_NODES

    f = np.linspace(5.0, 50.0, 10)
    car = fbs.FRF(
        f,
        np.arange(30).reshape(10, 3, 1) * (1 + 1j),
        ["sprung:z", "unsprung:z", "hub:z"],
        ["hub:z"],
        "accelerance",
    )
    tire = fbs.FRF(f, np.ones((10, 1, 1)) * (2 - 1j), ["hub:z"], ["hub:z"], "accelerance")
    nodes = {}
    for name, frf_ in (("assembled", car), ("tire_only", tire)):
        write_frfs(tmp_path / f"{name}.h5", {name: StoredFRF(frf_)})
        assert (
            main(["export", str(tmp_path / f"{name}.h5"), "--uff", str(tmp_path / f"{name}.uff")])
            == 0
        )
        sets = pyuff.UFF(str(tmp_path / f"{name}.uff")).read_sets()
        frf_sets = [d for d in sets if d["type"] == 58 and d["func_type"] == 4]
        for k, rec in enumerate(frf_sets):
            out = frf_.outputs[k]
            nodes.setdefault(out, set()).add((rec["rsp_node"], rec["rsp_dir"]))
            assert (rec["ref_node"], rec["ref_dir"]) == (UFF_NODES["hub"], 3)
            np.testing.assert_allclose(rec["data"], frf_.H[:, k, 0], rtol=1e-12)
    assert nodes == {"hub:z": {(1, 3)}, "unsprung:z": {(2, 3)}, "sprung:z": {(3, 3)}}


def test_progress_off_a_terminal_is_a_line_per_tenth():
    """Redirected (a log, a batch job), a run's progress is one line each time another tenth is
    done, and a final one; on a terminal it is one bar redrawn in place, its line ended by close."""
    import io

    from rig.progress import Progress

    log = io.StringIO()
    bar = Progress("assembled", 200, stream=log)
    for done in range(1, 201):
        bar(done)
    lines = log.getvalue().splitlines()
    assert (
        len(lines) == 11
        and lines[0].startswith("assembled: 1/200 lines (0 %")
        and lines[-1].startswith("assembled: 200/200 lines (100 %")
    )

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    tty = Terminal()
    bar = Progress("sweep", 10, "jobs", stream=tty)
    bar(3)
    bar.close()
    assert (
        tty.getvalue().startswith("\rsweep: [#########")
        and tty.getvalue().endswith("\n")
        and tty.getvalue().count("\n") == 1
    )


@pytest.mark.slow
def test_sdynpy_reads_the_uff_export_to_the_same_nodes_and_numbers(tmp_path):
    """SDynPy's `readuff` (installed by `make test`, requirements-test.lock), a peer reader,
    reads `rig export`'s records back: the SI units (164), the nodes and their coordinates
    (2411), the wireframe (82), each label's node and direction from `UFF_NODES`, the reference
    hub:z +3, the unit labels and exponents, the same complex numbers and even frequencies, and
    the coherence (58, function type 6). Run in its own process: SDynPy
    starts Qt, which needs an offscreen platform without a display."""
    import json
    import os
    import subprocess
    import sys

    from rig.io.uff import UFF_NODES

    f = np.linspace(5.0, 50.0, 10)
    car = fbs.FRF(
        f,
        (np.arange(30).reshape(10, 3, 1) + 1) * (1 + 1j),
        ["sprung:z", "unsprung:z", "hub:z"],
        ["hub:z"],
        "accelerance",
    )
    coherence = np.linspace(0.5, 1.0, 10)[:, None, None] * np.ones((1, 3, 1))
    write_frfs(tmp_path / "car.h5", {"assembled": StoredFRF(car, coherence)})
    assert main(["export", str(tmp_path / "car.h5"), "--uff", str(tmp_path / "car.uff")]) == 0
    script = (
        "import json, sys, numpy as np\n"
        "from sdynpy.fileio.sdynpy_uff import readuff\n"
        "d = readuff(sys.argv[1])\n"
        "frf = [r for r in d[58] if r.function_type == 4]\n"
        "coh = [r for r in d[58] if r.function_type == 6]\n"
        "print(json.dumps({'units': d[164][0].units_code,"
        " 'nodes': np.asarray(d[2411][0].node_labels).tolist(),"
        " 'xyz': np.asarray(d[2411][0].coordinates).tolist(),"
        " 'lines': [int(n) for n in d[82][0].nodes],"
        " 'labels': [frf[0].ordinate_num_units_label, frf[0].ordinate_den_units_label,"
        " frf[0].abscissa_units_label, frf[0].ordinate_num_length_exponent, frf[0].ordinate_den_force_exponent],"
        " 'coherence': [np.asarray(r.ordinate).real.tolist() for r in coh],"
        " 'frf': [[int(r.response_node), int(r.response_direction), int(r.reference_node), int(r.reference_direction),"
        " np.asarray(r.ordinate).real.tolist(), np.asarray(r.ordinate).imag.tolist(), np.asarray(r.abscissa).tolist()] for r in frf]}))\n"
    )
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen", XDG_RUNTIME_DIR=str(tmp_path))
    done = subprocess.run(
        [sys.executable, "-c", script, str(tmp_path / "car.uff")],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert done.returncode == 0, (
        "SDynPy could not read the export (is requirements-test.lock installed? make test does):\n"
        + done.stderr[-1500:]
    )
    read = json.loads(done.stdout.strip().splitlines()[-1])
    assert read["units"] == 1  # SI
    assert sorted(read["nodes"]) == [1, 2, 3] and len(read["xyz"]) == 3
    assert set(n for n in read["lines"] if n) <= {1, 2, 3} and read["lines"]
    assert read["labels"] == ["m/s^2", "N", "Hz", 1, 1]
    assert len(read["coherence"]) == 3
    np.testing.assert_allclose(read["coherence"][0], coherence[:, 0, 0], rtol=1e-12)
    records = read["frf"]
    assert len(records) == 3
    for k, (rsp_node, rsp_dir, ref_node, ref_dir, real, imag, x) in enumerate(records):
        assert (rsp_node, rsp_dir) == (UFF_NODES[car.outputs[k].split(":")[0]], 3)
        assert (ref_node, ref_dir) == (UFF_NODES["hub"], 3)
        np.testing.assert_allclose(np.array(real) + 1j * np.array(imag), car.H[:, k, 0], rtol=1e-12)
        np.testing.assert_allclose(x, f)

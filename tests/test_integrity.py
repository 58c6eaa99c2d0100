"""Nothing a user does corrupts or hides a result: resumes that check the work is the same, numbers
checked before any model is built, failed tests that do not block their retry, unfinished files
shown as unfinished, checksums, unsettled lines marked, signals and messages, files that
describe themselves."""

import io
import json
import re
import signal
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import h5py
import numpy as np
import pytest

import fbs
from rig.cli import _parser, _test_parameters, main
from rig.errors import ConfigError, InvalidTestError, StoreError, SweepError
from rig.interrupts import Terminated, exit_status
from rig.io.store import (
    Cycles,
    Series,
    StoredFRF,
    provenance,
    read_frfs,
    stored_state,
    write_checkpoint,
    write_frfs,
)
from rig.model.fixtures import WIRE_PRETENSION_N
from rig.model.options import resolve_options

EXAMPLE = Path(__file__).resolve().parent.parent / "experiments" / "design" / "example_sweep.toml"


def no_build(monkeypatch):
    """Fail the test if the command builds a model."""
    monkeypatch.setattr("rig.cli._build", lambda *a, **k: pytest.fail("built a model"))


def frf(n=5, quantity="accelerance"):
    f = np.linspace(1.0, 10.0, n)
    return fbs.FRF(
        f, (np.arange(n * 2) + 1j).reshape(n, 2, 1), ["hub:z", "sprung:z"], ["hub:z"], quantity
    )


def run_args(argv):
    """The parsed `rig run` arguments of ``argv``."""
    return _parser().parse_args(argv)


# --- 1. a sweep resumed with an edited spec -------------------------------------------------


def _fake_job(job):
    """A job without a model: a synthetic FRF that depends on the point."""
    f = job.frequency_hz
    k = 1e4 * job.parameters["tire_static_scale"]
    h = 1.0 / (k - (2 * np.pi * f) ** 2 * 0.2 + 2j * np.pi * f * 3.0)
    out = {"index": job.index, "tire": h, "predicted": 1.01 * h, "predict_s": 0.0, "couple_s": 0.0}
    if job.validate:
        out["simulated"], out["simulate_s"] = h, 0.0
    return out


def _fake_suspension(f, tire, interface, **suspension):
    return fbs.FRF(f, np.ones((f.size, 1, 1), complex), ["hub:z"], ["hub:z"], "receptance")


@pytest.fixture
def fake_sweep(monkeypatch):
    from rig.sweep import SweepSpec, run_sweep

    monkeypatch.setattr("rig.sweep.run.suspension_for", _fake_suspension)

    def run(spec_kw, out, resume=False):
        spec = SweepSpec(
            **{
                "parameters": {"tire_static_scale": [0.9, 1.1]},
                "samples": 4,
                "validate_fraction": 0.5,
                "f_min": 30.0,
                "f_max": 60.0,
                "df": 0.5,
                **spec_kw,
            }
        )
        with ThreadPoolExecutor(2) as pool:
            return run_sweep(
                spec, out, executor=pool, resume=resume, progress=False, job_function=_fake_job
            )

    return run


def test_a_sweep_resumed_with_another_spec_is_refused_naming_each_difference(tmp_path, fake_sweep):
    """The seed of a corruption: resuming with samples 4 -> 6 and f_max 60 -> 50 kept the old
    jobs under the new spec's parameters. Now the index holds the spec and the model's identity,
    and a resume of anything else is refused, naming what differs; the same spec resumes."""
    out = tmp_path / "sw"
    first = fake_sweep({}, out)
    with pytest.raises(SweepError) as info:
        fake_sweep({"samples": 6, "f_max": 50.0}, out, resume=True)
    assert (
        "holds another sweep (it differs in frequency.f_max 60.0 -> 50.0; samples 4 -> 6)"
        in str(info.value)
    )
    again = fake_sweep({}, out, resume=True)
    assert all(j.get("resumed") for j in again["jobs"]) and again["accuracy"] == first["accuracy"]


def test_the_index_holds_the_spec_and_each_jobs_point_and_results_as_its_file_does(
    tmp_path, fake_sweep
):
    from rig.sweep import SweepSpec
    from rig.sweep.jobs import job_parameters, read_job

    out = tmp_path / "sw"
    index = fake_sweep({}, out)
    stored = json.loads((out / "index.json").read_text())
    spec = SweepSpec(
        parameters={"tire_static_scale": [0.9, 1.1]},
        samples=4,
        validate_fraction=0.5,
        f_min=30.0,
        f_max=60.0,
        df=0.5,
    )
    assert (
        stored["spec"] == spec.as_dict()
        and stored["spec_sha256"] == spec.digest
        and len(stored["mjcf_sha256"]) == 64
    )
    for job in stored["jobs"]:
        own = job_parameters(out, job["index"])
        assert own == {
            "parameters": job["parameters"],
            "spec_sha256": spec.digest,
            "mjcf_sha256": stored["mjcf_sha256"],
            "calibration_sha256": stored["calibration_sha256"],
        }
        r = read_job(out, job["index"])
        assert job["results"]["predicted_top_peak_hz"] == pytest.approx(
            fbs.peaks.highest_peak(
                r["frequency_hz"], -((2 * np.pi * r["frequency_hz"]) ** 2) * r["predicted"]
            ).frequency_hz
        )
        assert ("frf_error" in job["results"]) == job["validate"]
    assert index["accuracy"]["validated"] == 2


def test_a_job_file_of_another_sweep_is_refused_on_resume(tmp_path, fake_sweep):
    """Without the index (deleted), the job files themselves say which sweep they belong to."""
    out = tmp_path / "sw"
    fake_sweep({}, out)
    (out / "index.json").unlink()
    with pytest.raises(SweepError, match=r"job_00000.h5 holds a job of another sweep"):
        fake_sweep({"seed": 3}, out, resume=True)


def test_sweep_job_files_are_accelerance_and_say_how_each_frf_was_obtained(tmp_path, fake_sweep):
    out = tmp_path / "sw"
    fake_sweep({}, out)
    groups = read_frfs(out / "jobs" / "job_00001.h5")
    assert {g.frf.quantity for g in groups.values()} == {"accelerance"}
    assert "linearised" in groups["tire"].provenance["parameters"]["method"]
    assert (
        groups["predicted"].estimator == "FBS coupling" and groups["tire"].estimator == "linearised"
    )


def test_resume_of_a_sweep_that_is_not_there_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("rig.sweep.run.suspension_for", lambda *a, **k: pytest.fail("did work"))
    assert main(["sweep", str(EXAMPLE), "--out", str(tmp_path / "none"), "--resume"]) == 2
    assert "holds no sweep, so there is nothing to continue" in capsys.readouterr().err


# --- 2. non-finite and zero numbers, before any model is built ------------------------------


@pytest.mark.parametrize(
    "argv, message",
    [
        ("linear assembled --f-min nan".split(), "--f-min must be a finite number; got nan"),
        ("linear assembled --f-max inf".split(), "--f-max must be a finite number; got inf"),
        ("linear assembled --df nan".split(), "--df must be a finite number; got nan"),
        (
            "linear assembled --df 1e-9".split(),
            "--df 1e-09 gives 6.9e+10 lines from 1 to 70 Hz; at most 100000 are taken",
        ),
        (
            "run assembled --excitation stepped-sine --f-min nan".split(),
            "--f-min must be a finite number; got nan",
        ),
        (
            "run assembled --excitation stepped-sine --level 0".split(),
            "--level must be a positive number of newtons; got 0.0",
        ),
        (
            "run assembled --excitation stepped-sine --level nan".split(),
            "--level must be a positive number of newtons; got nan",
        ),
        (
            "run assembled --excitation sweep --tail-s inf".split(),
            "--tail-s must be a non-negative number of seconds; got inf",
        ),
        (
            "run tire_only --excitation stepped-sine --option preload_n=nan".split(),
            "--option preload_n=nan: not a finite number",
        ),
        (
            "run assembled --excitation stepped-sine --option spring_rate_n_per_m=inf".split(),
            "--option spring_rate_n_per_m=inf: not a finite number",
        ),
        (
            "run assembled --excitation random --seed -1".split(),
            "--seed must be a non-negative integer; got -1",
        ),
        ("linear bare --df 1e-310".split(), "--df 1e-310 gives inf lines"),
        (
            "linear bare --f-max 1e308 --df 1e-10".split(),
            "lines from 1 to 1e+308 Hz; at most 100000",
        ),
        (
            "run assembled --excitation sweep --tail-s 1e12".split(),
            "longer than the 600 s of simulated record",
        ),
        (
            "run assembled --excitation random --averages 100000000".split(),
            "--averages / --df) is longer than the 600 s",
        ),
    ],
)
def test_bad_numbers_are_one_line_before_any_model_is_built(
    argv, message, tmp_path, capsys, monkeypatch
):
    no_build(monkeypatch)
    assert main(argv + ["--out", str(tmp_path / "x.h5")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not (tmp_path / "x.h5").exists()


def test_the_python_api_refuses_non_finite_options_and_specs():
    with pytest.raises(ConfigError, match="preload_n must be a non-negative number"):
        resolve_options("tire_only", {"preload_n": float("nan")})
    from rig.sweep import SweepSpec

    for bad in (
        {"f_max": float("inf")},
        {"df": float("nan")},
        {"samples": "4"},
        {"seed": -1},
        {"tire": "slick"},
        {"parameters": {"tire_static_scale": [0.9, float("nan")]}},
    ):
        with pytest.raises(SweepError):
            SweepSpec(**{"parameters": {"tire_static_scale": [0.9, 1.1]}, **bad})


def test_a_study_refuses_an_infinite_step(tmp_path, capsys):
    from rig.study.cli import parse_study, study_parser

    for bad in ("inf", "nan"):
        with pytest.raises(SystemExit):
            parse_study(study_parser("doc", "x"), ["--df", bad, "--out", str(tmp_path / "out")])
        assert f"--df must be a positive finite number, got {bad}" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


# --- 3. a failed test does not block its retry; limits checked before the test ---------------


def test_the_coil_rating_is_refused_before_the_build_and_leaves_no_file(
    tmp_path, capsys, monkeypatch
):
    """The advised level passes the same check (it is rounded down, not to nearest)."""
    from rig.measure.limits import check_coil_rating
    from rig.model.build import timestep_s

    no_build(monkeypatch)
    out = tmp_path / "t.h5"
    for excitation, level in (
        ("stepped-sine --open-loop", "500"),
        ("multisine", "400"),
        ("random", "150"),
    ):
        argv = ["run", "assembled", "--excitation", *excitation.split(), "--df", "0.5"]
        argv += ["--out", str(out)]
        assert main(argv + ["--level", level]) == 2
        err = capsys.readouterr().err
        advised = re.search(
            r"above the VG-100's 445 N rating; lower the level to at most ([\d.]+) N", err
        )
        assert advised and err.count("\n") == 1, err
        args = run_args(argv + ["--level", advised.group(1)])
        from rig.cli import _excitation

        check_coil_rating(_excitation(args), timestep_s(), "assembled")  # does not raise
    assert not out.exists()


def test_a_force_controlled_stepped_sine_is_refused_on_its_predicted_coil_drive(
    tmp_path, capsys, built
):
    """Under force control the coil's drive on each line is what puts the level through the
    load cell: predicted after the build, before the first step; the advised level passes."""
    from rig.measure.excitation import SteppedSine
    from rig.measure.limits import predicted_drive_n

    out = tmp_path / "t.h5"
    argv = "run assembled --excitation stepped-sine --f-min 5 --f-max 40 --df 5 --level 500".split()
    assert main(argv + ["--out", str(out)]) == 2
    err = capsys.readouterr().err
    advised = re.search(
        r"above the VG-100's 445 N rating; lower the level to at most ([\d.]+) N", err
    )
    assert advised and "takes a coil force of" in err and err.count("\n") == 1, err
    assert not out.exists()
    m = built("assembled")
    exc = SteppedSine(5.0, 40.0, 5.0, float(advised.group(1)))
    assert 440.0 < predicted_drive_n(m, exc).max() <= 445.0  # the advised level is the rating's
    open_loop = SteppedSine(5.0, 40.0, 5.0, 1.0, control="open_loop")
    np.testing.assert_array_equal(predicted_drive_n(m, open_loop), 1.0)


def test_sigterm_raises_the_interrupt_that_exits_143():
    import os

    from rig.interrupts import restore, terminate_as_interrupt

    previous = terminate_as_interrupt()
    try:
        with pytest.raises(Terminated):
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(1000):  # the handler runs between bytecodes
                pass
    finally:
        restore(previous)


def _swallowing(signum: int):
    """A command body that sends itself ``signum`` and, as pybind11 does with an interrupt
    raised while it converts a call's arguments, turns the interrupt into a TypeError."""
    import os

    def body(*_):
        try:
            os.kill(os.getpid(), signum)
            for _ in range(1000):  # the handler runs between bytecodes
                pass
        except KeyboardInterrupt:
            raise TypeError("incompatible function arguments") from None
        return 0

    return body


def test_an_interrupt_a_c_extension_turned_into_its_own_error_still_exits_143(capsys):
    """A SIGTERM that lands while pybind11 converts a call's arguments comes out as that call's
    TypeError ("incompatible function arguments", seen on a study stopped while it built a
    model); the study still says it was interrupted and exits 143 (Ctrl-C: 130, its handler
    put back after). The same TypeError with no signal is a bug and propagates."""
    from rig.study.cli import run_study

    assert run_study(_swallowing(signal.SIGTERM)) == 143
    assert "interrupted" in capsys.readouterr().err

    def main_with_a_bug():
        raise TypeError("incompatible function arguments")

    with pytest.raises(TypeError):
        run_study(main_with_a_bug)

    before = signal.getsignal(signal.SIGINT)
    assert run_study(_swallowing(signal.SIGINT)) == 130
    assert signal.getsignal(signal.SIGINT) is before


def test_the_rig_command_reports_a_swallowed_interrupt_as_the_interrupt(monkeypatch, capsys):
    """The `rig` CLI does as a study does: a SIGTERM turned into a C extension's TypeError
    exits 143 with its one interrupted line."""
    from rig import cli

    monkeypatch.setattr(cli, "cmd_modes", _swallowing(signal.SIGTERM))
    assert cli.main(["modes", "assembled"]) == 143
    assert "interrupted" in capsys.readouterr().err


def test_force_replaces_a_damaged_out_and_a_refused_test_leaves_the_old_file(tmp_path, capsys):
    """--force writes over a damaged file; a test refused after the build (the armature past
    its stroke) leaves what --out held as it was, even with --force."""
    out = tmp_path / "t.h5"
    out.write_bytes(b"garbage")
    argv = "run bare --excitation stepped-sine --f-min 5 --f-max 10 --df 5 --out".split() + [
        str(out)
    ]
    assert main(argv) == 2 and "--force overwrites it" in capsys.readouterr().err
    assert main(argv + ["--force"]) == 0
    good = out.read_bytes()
    refused = "--force --open-loop --level 100 --f-min 0.5 --f-max 1 --df 0.5"
    assert main(argv + refused.split()) == 2
    assert "armature would leave its stroke" in capsys.readouterr().err
    assert out.read_bytes() == good


def test_the_help_states_the_hardware_limits(capsys):
    with pytest.raises(SystemExit):
        _parser().parse_args(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert (
        "445 N rating" in text
        and "+/-12.7 mm stroke" in text
        and f"{WIRE_PRETENSION_N:g} N on the assembled car" in text
    )


def test_a_slack_wire_and_the_stroke_are_predicted_before_the_first_step(
    tmp_path, capsys, monkeypatch
):
    """The wire-driven car at 30 N, the stinger car at 200 N: refused after the build, before any
    line runs (no rollout), naming the limit and the level that would pass; no file is left, and
    the retry at that level on the same --out runs without --force."""
    import mujoco.rollout

    out = tmp_path / "t.h5"
    real = mujoco.rollout.rollout
    monkeypatch.setattr(mujoco.rollout, "rollout", lambda *a, **k: pytest.fail("simulated a step"))
    argv = (
        "run assembled --option excitation=wire --excitation stepped-sine --f-min 40 --f-max 50 --df 5 --out".split()
        + [str(out)]
    )
    assert main(argv + ["--level", "30"]) == 2
    err = capsys.readouterr().err
    assert re.search(
        r"the wire would go slack on the (40|45|50) Hz line at --level 30 N: its tension would swing by [\d.]+ N about "
        rf"its {WIRE_PRETENSION_N:.2f} N pretension \(predicted by the stuck linearisation\); lower the level to at most [\d.]+ N",
        err,
    ), err
    assert (
        main(
            "run assembled --excitation stepped-sine --f-min 10 --f-max 11 --level 200 --out".split()
            + [str(out)]
        )
        == 2
    )
    assert "armature would leave its stroke on the 10" in capsys.readouterr().err
    assert not out.exists()
    monkeypatch.setattr(mujoco.rollout, "rollout", real)
    assert main(argv + ["--level", "0.5"]) == 0


def _failing_above(limit_hz):
    """A stand-in for the shaker check that finds the test invalid on lines above ``limit_hz``."""

    def check(model, sensordata, command, dt, label, names, level_n, *, first_step=0):
        if float(names[0].split()[0]) > limit_hz:
            raise InvalidTestError(
                f"{label}: the shaker's armature leaves its stroke on the {names[0]} at {level_n:g} N"
            )

    return check


def test_a_test_that_fails_after_some_lines_keeps_them_marked_failed_and_its_retry_replaces_them(
    tmp_path, capsys, monkeypatch
):
    """Bare rig, four lines, the last invalid: the finished lines stay in the file, marked
    failed (not resumable, shown by `rig show`), and the retry at another level on the same
    --out runs without --force, saying it replaces them."""
    out = tmp_path / "t.h5"
    argv = "run bare --excitation stepped-sine --f-min 5 --f-max 20 --df 5 --out".split() + [
        str(out)
    ]
    monkeypatch.setattr("rig.measure.stepped_sine.check_shaker", _failing_above(17.0))
    assert main(argv + ["--level", "0.4"]) == 2
    assert "leaves its stroke on the 20 Hz line" in capsys.readouterr().err
    state = stored_state(out, "bare")
    assert state.kind == "failed" and 1 <= state.done < 4 and "20 Hz line" in state.failure
    assert main(argv + ["--level", "0.4", "--resume"]) == 2
    assert "run the test again without --resume" in capsys.readouterr().err
    assert main(["show", str(out), "--no-png"]) == 0
    assert "a stepped sine that stopped after" in capsys.readouterr().out
    monkeypatch.undo()
    assert main(argv + ["--level", "0.2"]) == 0
    assert "it holds a stepped sine that stopped after" in capsys.readouterr().err
    assert read_frfs(out)["bare"].provenance["parameters"]["level_n"] == 0.2


def test_a_test_that_fails_before_any_line_finished_leaves_no_file(tmp_path, capsys, monkeypatch):
    out = tmp_path / "t.h5"
    monkeypatch.setattr("rig.measure.stepped_sine.check_shaker", _failing_above(0.0))
    assert (
        main(
            "run bare --excitation stepped-sine --f-min 5 --f-max 10 --df 5 --out".split()
            + [str(out)]
        )
        == 2
    )
    assert not out.exists() and not list(tmp_path.iterdir())


# --- 4. resuming another test names what differs ----------------------------------------------


def _checkpoint(path, argv, done=(True, False)):
    """A checkpoint as `rig run ARGV` would leave it, ``done`` lines finished."""
    args = run_args(argv)
    parameters = _test_parameters(args, resolve_options(args.config, {}), True)
    f = np.array([5.0, 10.0])[: len(done)]
    write_checkpoint(
        path,
        args.config,
        f,
        np.ones((f.size, 1, 1), complex),
        np.array(done),
        ["plate:z"],
        ["plate:z"],
        "print",
        about={
            "provenance": provenance(parameters),
            "command": "rig " + " ".join(argv) + " --resume",
        },
    )


def test_resume_of_another_test_names_each_difference_before_any_build(
    tmp_path, capsys, monkeypatch
):
    no_build(monkeypatch)
    out = tmp_path / "t.h5"
    base = "run bare --excitation stepped-sine --f-min 5 --f-max 10 --df 5 --out".split() + [
        str(out)
    ]
    _checkpoint(out, base)
    assert main(base + "--level 0.2 --option stinger=short --resume".split()) == 2
    err = capsys.readouterr().err
    assert (
        "unfinished stepped sine of another test (it differs in level_n 0.1 -> 0.2; options.stinger 'long' -> 'short')"
        in err
    )
    assert main(base + ["--resume", "--excitation", "random"]) == 2
    err = capsys.readouterr().err
    assert "excitation 'stepped-sine' -> 'random'" in err and "averages (unset) -> 8" in err
    assert (
        main("run bare --excitation random --out".split() + [str(tmp_path / "r.h5"), "--resume"])
        == 2
    )
    assert "nothing to continue; run the test without --resume" in capsys.readouterr().err


# --- 5. an unfinished file reads as unfinished ------------------------------------------------


def test_an_unfinished_file_says_how_far_it_got_and_how_to_finish_it(tmp_path, capsys):
    out = tmp_path / "t.h5"
    argv = "run bare --excitation stepped-sine --f-min 5 --f-max 10 --df 5 --out".split() + [
        str(out)
    ]
    _checkpoint(out, argv)
    with pytest.raises(StoreError) as info:
        read_frfs(out)
    assert str(info.value) == (
        f"{out}: 'bare' is an unfinished stepped sine, 1 of 2 lines; finish it with: rig {' '.join(argv)} --resume"
    )
    assert main(["show", str(out)]) == 0
    text = capsys.readouterr().out
    assert "bare: an unfinished stepped sine, 1 of 2 lines; finish it with: rig run bare" in text
    assert (tmp_path / "t.png").stat().st_size > 0
    partial = read_frfs(out, unfinished=True)["bare"]
    assert partial.state == "unfinished" and partial.frf.frequency_hz.tolist() == [5.0]


# --- 6. a flipped bit is refused --------------------------------------------------------------


def test_a_flipped_bit_in_any_dataset_or_attribute_is_refused_in_one_line(tmp_path, capsys):
    path = tmp_path / "a.h5"
    raw = {"force_n": Series(np.arange(8.0), 2.5e-4, "N", ("load-cell force",))}
    write_frfs(
        path, {"assembled": StoredFRF(frf(), diagnostics={"converged": np.ones(5, bool)}, raw=raw)}
    )
    with h5py.File(path, "r") as h5:
        assert all(
            h5[f"assembled/{k}"].fletcher32
            for k in ("frequency_hz", "H", "diagnostics/converged", "raw/force_n")
        )
        offset = h5["assembled/H"].id.get_chunk_info(0).byte_offset
    good = path.read_bytes()
    flipped = bytearray(good)
    flipped[offset + 21] ^= 0x04  # one bit of one stored number
    path.write_bytes(bytes(flipped))
    with pytest.raises(StoreError, match=r"assembled/H fails its checksum \(the file is damaged\)"):
        read_frfs(path)
    assert main(["show", str(path), "--no-png"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "fails its checksum" in err
    tamperings = {
        "a label": lambda h5: h5["assembled"].attrs.__setitem__(
            "outputs", json.dumps(["hub:z", "sprung:x"])
        ),
        "a raw series' sampling step": lambda h5: h5["assembled/raw/force_n"].attrs.__setitem__(
            "timestep_s", 5e-4
        ),
        "a deleted dataset": lambda h5: h5.__delitem__("assembled/diagnostics/converged"),
        "the version, lowered": lambda h5: h5.attrs.__setitem__("version", 1),
        "a deleted group": lambda h5: h5.__delitem__("assembled"),
    }
    for what, tamper in tamperings.items():
        path.write_bytes(good)
        with h5py.File(path, "r+") as h5:
            tamper(h5)
        with pytest.raises(
            StoreError,
            match=r"fails its checksum \(its attributes or members were changed or damaged\)",
        ):
            read_frfs(path)
            pytest.fail(f"{what} was not caught")
    path.write_bytes(good)
    assert read_frfs(path)["assembled"].raw["force_n"].timestep_s == 2.5e-4


def test_a_version_1_file_still_reads_and_its_checkpoint_resumes(tmp_path, capsys, monkeypatch):
    """Files written before the checksums (version 1): a finished one reads (unchecked), and an
    interrupted stepped sine of one is resumed by the same test (its fingerprint decides: the
    old checkpoint stored no parameters), not refused as another test."""
    old = tmp_path / "old.h5"
    with h5py.File(old, "w") as h5:
        h5.attrs["format"], h5.attrs["version"] = "virtual-shaker-rig/frf", 1
        g = h5.create_group("assembled")
        g["frequency_hz"], g["H"] = frf().frequency_hz, frf().H
        g.attrs["outputs"], g.attrs["inputs"], g.attrs["quantity"] = (
            '["hub:z", "sprung:z"]',
            '["hub:z"]',
            "accelerance",
        )
    assert read_frfs(old)["assembled"].frf.n_freq == 5
    out = tmp_path / "t.h5"
    argv = "run bare --excitation stepped-sine --f-min 5 --f-max 10 --df 5 --out".split() + [
        str(out)
    ]
    seen = {}
    from rig.measure import runner

    def spy(*args, **kwargs):
        seen.update(kwargs)
        raise KeyboardInterrupt

    with h5py.File(out, "w") as h5:
        h5.attrs["format"], h5.attrs["version"] = "virtual-shaker-rig/frf", 1
        c = h5.create_group("bare/checkpoint")
        c["frequency_hz"], c["H"], c["done"] = (
            [5.0, 10.0],
            np.zeros((2, 1, 1), complex),
            [True, False],
        )
        c.attrs["outputs"], c.attrs["inputs"], c.attrs["fingerprint"] = (
            '["plate:z"]',
            '["plate:z"]',
            "old",
        )
    monkeypatch.setattr(runner, "stepped_sine", spy)
    assert main(argv + ["--resume"]) == 130  # reached the stepped sine, resuming
    assert seen["resume"] is True and "another test" not in capsys.readouterr().err


# --- 7. lines that did not settle -------------------------------------------------------------


def _unsettled_file(path):
    """A stepped sine with a resonance near 29.3 Hz and a spike at 24 Hz on lines that did not
    settle (23.5-24.5 Hz)."""
    f = np.arange(20.0, 36.0, 0.5)
    h = 1.0 / (1.0 - (f / 30.0) ** 2 + 0.3j * f / 30.0)
    spike = (f >= 23.5) & (f <= 24.5)
    h[f == 24.0] *= 4.0
    H = h[:, None, None]
    write_frfs(
        path,
        {
            "assembled": StoredFRF(
                fbs.FRF(f, H, ["hub:z"], ["hub:z"], "accelerance"),
                diagnostics={"converged": ~spike},
            )
        },
    )
    return f, spike


def test_unsettled_lines_are_marked_in_the_table_and_the_figure_and_not_listed_as_peaks(
    tmp_path, capsys, monkeypatch
):
    from rig.study.report import Curve, bode_axes

    path = tmp_path / "s.h5"
    f, spike = _unsettled_file(path)
    assert main(["show", str(path), "--no-png"]) == 0
    text = capsys.readouterr().out
    row = next(line for line in text.splitlines() if line.startswith("assembled "))
    assert "24.01" not in row and "29.32" in row, (
        row
    )  # the resonance is listed, the spike on unsettled lines is not
    assert (
        "3 of 32 lines did not settle within their cap (23.5, 24, 24.5 Hz); peaks on them are not listed"
        in text
    )
    assert main(["show", str(path), "--no-png", "--unsettled"]) == 0
    row = next(
        line for line in capsys.readouterr().out.splitlines() if line.startswith("assembled ")
    )
    assert "24.01 (19.3)*" in row and "29.32 (10.6)," not in row and row.endswith("29.32 (10.6)"), (
        row
    )
    drawn = {}
    monkeypatch.setattr(
        "rig.study.report.bode_figure", lambda png, curves, **kw: drawn.update(curves=curves)
    )
    assert main(["show", str(path)]) == 0
    (curve,) = drawn["curves"]
    assert (
        curve.flagged.tolist() == spike.tolist()
    )  # rig show hands the unsettled lines to the figure
    fig = bode_axes(
        [Curve(f, np.ones(f.size), "c", flagged=spike)], title="t", ylabel="accelerance"
    )
    marked = [line for line in fig.axes[0].get_lines() if line.get_marker() == "x"]
    assert len(marked) == 1 and marked[0].get_xdata().tolist() == f[spike].tolist()


# --- 8. signals and messages ------------------------------------------------------------------


def test_sigterm_exits_143_and_ctrl_c_130(monkeypatch, capsys):
    assert (
        exit_status(Terminated()) == 128 + signal.SIGTERM == 143
        and exit_status(KeyboardInterrupt()) == 130
    )

    def stopped(args):
        raise Terminated

    monkeypatch.setattr("rig.cli.cmd_configs", stopped)
    assert main(["configs"]) == 143
    assert capsys.readouterr().err.startswith("rig: interrupted; nothing was written")


def test_messages_name_what_a_cli_user_can_reach(tmp_path, capsys, monkeypatch):
    no_build(monkeypatch)
    assert (
        main("linear assembled --option friction=true --out".split() + [str(tmp_path / "a.h5")])
        == 2
    )
    err = capsys.readouterr().err
    assert "rig run assembled" in err and "rig.build(" not in err and "stuck=True" not in err


def test_show_never_overwrites_a_figure_unasked_and_writes_where_told(tmp_path, capsys):
    path = tmp_path / "a.h5"
    write_frfs(path, {"assembled": StoredFRF(frf())})
    assert main(["show", str(path)]) == 0 and (tmp_path / "a.png").exists()
    stamp = (tmp_path / "a.png").stat().st_mtime_ns
    capsys.readouterr()
    assert main(["show", str(path)]) == 0  # the table again; the figure is left alone, and said so
    text = capsys.readouterr().out
    assert "assembled" in text and "a.png exists and is left as it is (--force redraws it" in text
    assert (tmp_path / "a.png").stat().st_mtime_ns == stamp
    assert (
        main(["show", str(path), "--png", str(tmp_path / "a.png")]) == 2
    )  # asked for that file: refused, not overwritten
    assert (
        "--force overwrites it" in capsys.readouterr().err
        and (tmp_path / "a.png").stat().st_mtime_ns == stamp
    )
    assert (
        main(["show", str(path), "--force"]) == 0
        and (tmp_path / "a.png").stat().st_mtime_ns != stamp
    )
    assert (
        main(["show", str(path), "--png", str(tmp_path / "figs" / "b.png")]) == 0
        and (tmp_path / "figs" / "b.png").exists()
    )
    assert (
        main(["show", str(path), "--png", str(path / "c.png")]) == 2
    )  # its folder would be a file: one line, no traceback
    assert capsys.readouterr().err.count("\n") == 1
    sweep = tmp_path / "sweep"
    (sweep / "jobs").mkdir(parents=True)
    (sweep / "index.json").write_text("{}")
    write_frfs(sweep / "jobs" / "job_00000.h5", {"tire": StoredFRF(frf())})
    assert main(["show", str(sweep / "jobs" / "job_00000.h5")]) == 0
    assert (
        sorted(p.name for p in (sweep / "jobs").iterdir()) == ["job_00000.h5"]
        and (sweep / "figures" / "job_00000.png").exists()
    )


def test_a_stored_frf_prints_in_a_line_not_its_arrays(tmp_path):
    path = tmp_path / "a.h5"
    raw = {
        f"series_{k}": Series(np.zeros((400, 2)), 2.5e-4, ("m", "m"), ("hub:z", "sprung:z"))
        for k in range(30)
    }
    cycles = Cycles.of_lines(
        {float(k): (np.zeros(400), np.zeros((400, 2))) for k in range(1, 301)},
        2.5e-4,
        ("m", "m"),
        ("hub:z", "sprung:z"),
    )
    write_frfs(path, {"assembled": StoredFRF(frf(), raw=raw, cycles=cycles)})
    text = repr(read_frfs(path))
    assert len(text) < 600 and "30 series" in text and "last cycles of 300 lines" in text


def test_progress_after_a_resume_counts_only_this_runs_lines_and_says_the_time_left():
    from rig.progress import Progress

    log = io.StringIO()
    bar = Progress("assembled", 1000, stream=log, start=900)
    bar.t0 -= 10.0  # ten seconds into this run
    bar(950)
    line = log.getvalue().strip()
    assert "5.00 lines/s" in line and "10 s left" in line, line


# --- 9. files that describe themselves --------------------------------------------------------


def test_a_run_file_carries_units_columns_estimators_and_every_option(tmp_path):
    out = tmp_path / "r.h5"
    assert (
        main(
            "run bare --excitation random --f-min 5 --f-max 20 --df 1 --averages 2 --out".split()
            + [str(out)]
        )
        == 0
    )
    groups = read_frfs(out)
    h1, h2 = groups["bare"], groups["bare_H2"]
    assert (h1.estimator, h2.estimator) == ("H1", "H2")
    assert h1.raw["response"].units == ("m",) and h1.raw["response"].columns == ("plate:z",)
    assert h1.raw["force_n"].units == "N" and h1.raw["force_n"].columns == ("load-cell force",)
    parameters = h1.provenance["parameters"]
    assert parameters["options"] == resolve_options("bare", {}) and parameters["drive"] == "shaker"
    out = tmp_path / "s.h5"
    assert (
        main(
            "run bare --excitation stepped-sine --f-min 5 --f-max 10 --df 5 --out".split()
            + [str(out)]
        )
        == 0
    )
    stored = read_frfs(out)["bare"]
    assert stored.estimator.startswith("stepped sine") and stored.settled.tolist() == [True, True]
    c = stored.cycles
    assert (c.units, c.columns, c.force_label) == (("m",), ("plate:z",), "load-cell force")
    force, response = stored.cycles.of(5.0)
    assert response.shape == (force.size, 1) and force.size == round(
        1 / (5.0 * stored.cycles.timestep_s)
    )

"""`rig decouple` and `rig couple` on FRF files, and `rig show` of several files."""

from __future__ import annotations

import numpy as np
import pytest

import fbs
from fbs.peaks import peak_frequencies
from rig.cli import main
from rig.io.store import read_frfs


def _only(path):
    (item,) = read_frfs(path).values()
    return item


def _linear(tmp_path, config, name, *extra):
    out = tmp_path / f"{name}.h5"
    argv = ["linear", config, "--f-min", "20", "--f-max", "60", "--df", "0.5", "--out", str(out)]
    assert main(argv + list(extra)) == 0
    return out


def test_decouple_and_couple_on_files_are_the_python_apis_and_round_trip(tmp_path, capsys):
    car = _linear(tmp_path, "assembled", "car", "--option", "stinger=short")
    suspension = _linear(tmp_path, "suspension_only", "suspension")
    tire, coupled = tmp_path / "tire.h5", tmp_path / "coupled.h5"
    assert main(["decouple", str(car), str(suspension), "--out", str(tire)]) == 0
    a, b = _only(car).frf, _only(suspension).frf
    expected = fbs.decouple(
        a.select(["hub:z"], ["hub:z"]), b.select(["hub:z"], ["hub:z"]), interface=["hub:z"]
    )
    got = _only(tire)
    np.testing.assert_array_equal(got.frf.H, expected.H)
    assert got.frf.quantity == a.quantity and got.frf.outputs == ("hub:z",)
    about = got.provenance["parameters"]
    assert about["command"] == "decouple" and about["interface"] == ["hub:z"]
    assert about["assembled"]["file"] == str(car) and len(about["known"]["sha256"]) == 64
    assert main(["couple", str(tire), str(suspension), "--out", str(coupled)]) == 0
    np.testing.assert_allclose(
        _only(coupled).frf.H, a.select(["hub:z"], ["hub:z"]).H, rtol=1e-9, atol=1e-12
    )
    capsys.readouterr()
    assert main(["show", str(car), str(coupled), "--png", str(tmp_path / "o.png")]) == 0
    table = capsys.readouterr().out
    assert "car/assembled" in table and "coupled/coupled" in table
    assert (tmp_path / "o.png").stat().st_size > 0


def test_substructuring_commands_refuse_what_they_cannot_do_in_one_line(tmp_path, capsys):
    car = _linear(tmp_path, "assembled", "car")
    other_axis = tmp_path / "coarse.h5"
    argv = ["linear", "suspension_only", "--f-min", "20", "--f-max", "60", "--df", "1"]
    assert main(argv + ["--out", str(other_axis)]) == 0
    receptance = _linear(tmp_path, "suspension_only", "rec", "--quantity", "receptance")
    out = tmp_path / "x.h5"
    cases = (
        (["decouple", str(car), str(other_axis)], "frequency axes differ"),
        (["decouple", str(car), str(car), "--interface", "hub:x"], "interface DOF hub:x"),
        (["show", str(car), str(receptance), "--no-png"], "different quantities"),
    )
    for argv, message in cases:
        capsys.readouterr()
        assert main(argv + (["--out", str(out)] if argv[0] != "show" else [])) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err
    assert not out.exists()
    out.write_bytes(b"")
    assert main(["couple", str(car), str(car), "--out", str(out)]) == 2
    assert "--force overwrites it" in capsys.readouterr().err


@pytest.mark.slow
def test_rig_decouple_on_rig_run_files_gives_the_tire_the_python_api_gives(tmp_path):
    """The issue's line: stepped sines of the car and of the suspension through the shaker,
    decoupled on hub z from the command line and with `fbs.decouple`: the same tire."""
    common = "--excitation stepped-sine --f-min 30 --f-max 60 --df 2 --level 1".split()
    car, suspension, tire = (tmp_path / f"{n}.h5" for n in ("car", "suspension", "tire"))
    assert main(["run", "assembled", "--option", "stinger=short", *common, "--out", str(car)]) == 0
    assert main(["run", "suspension_only", *common, "--out", str(suspension)]) == 0
    assert main(["decouple", str(car), str(suspension), "--out", str(tire)]) == 0
    a = _only(car).frf.select(["hub:z"], ["hub:z"])
    b = _only(suspension).frf.select(["hub:z"], ["hub:z"])
    np.testing.assert_array_equal(_only(tire).frf.H, fbs.decouple(a, b, interface=["hub:z"]).H)
    f, h = _only(tire).frf.frequency_hz, _only(tire).frf.H[:, 0, 0]
    assert any(40.0 < p < 55.0 for p in peak_frequencies(f, h))  # the tire's own peak

"""A study's measured tests keep their lines as they run (`rig.study.measure.Bench`'s
checkpoints): a resumed study reads a finished test back bit for bit without simulating it, and
runs again a test that stopped on an invalid line."""

import numpy as np
import pytest

from rig.errors import ConfigError, InvalidTestError, StoreError
from rig.io.store import stored_state
from rig.measure import stepped_sine as ss
from rig.study.measure import Bench, Measurement

LINES_HZ = np.array([20.0, 30.0, 40.0])


def _measure(built, tmp_path, *, resume: bool):
    bench = Bench(Measurement(), checkpoints=tmp_path / "tests", resume=resume)
    model = built("tire_only", tire="stock")
    return bench.shaker("tire alone", model, LINES_HZ, ["hub:z"])


def _refuse_to_simulate(self, k, *args, **kwargs):
    raise AssertionError(f"line {k} was simulated again")


def test_a_resumed_study_reads_its_finished_test_back_bit_for_bit(built, tmp_path, monkeypatch):
    first = _measure(built, tmp_path, resume=False)
    assert stored_state(tmp_path / "tests" / "tire_alone.h5", "tire alone").done == LINES_HZ.size
    monkeypatch.setattr(ss._Plan, "run_line", _refuse_to_simulate)
    again = _measure(built, tmp_path, resume=True)
    assert np.array_equal(again.H, first.H)
    with pytest.raises(AssertionError, match="simulated again"):
        _measure(built, tmp_path, resume=False)  # without --resume, every test runs afresh


def test_a_test_that_failed_runs_afresh_on_resume(built, tmp_path, monkeypatch):
    clean = _measure(built, tmp_path / "clean", resume=False)
    run_line = ss._Plan.run_line

    def fail_on_the_top_line(self, k, *args, **kwargs):
        if k == LINES_HZ.size - 1:
            raise InvalidTestError("the 40 Hz line went wrong")
        return run_line(self, k, *args, **kwargs)

    monkeypatch.setattr(ss._Plan, "run_line", fail_on_the_top_line)
    with pytest.raises(InvalidTestError):
        _measure(built, tmp_path, resume=False)
    assert stored_state(tmp_path / "tests" / "tire_alone.h5", "tire alone").kind == "failed"
    monkeypatch.setattr(ss._Plan, "run_line", run_line)
    again = _measure(built, tmp_path, resume=True)
    assert np.array_equal(again.H, clean.H)


def test_resuming_another_test_names_what_differs(built, tmp_path):
    _measure(built, tmp_path, resume=False)
    bench = Bench(Measurement(level_n=0.5), checkpoints=tmp_path / "tests", resume=True)
    with pytest.raises(StoreError, match=r"level_n.*without --resume"):
        bench.shaker("tire alone", built("tire_only", tire="stock"), LINES_HZ, ["hub:z"])


def test_two_tests_never_share_a_file(built, tmp_path):
    bench = Bench(Measurement(), checkpoints=tmp_path / "tests")
    bench.shaker("tire alone", built("tire_only", tire="stock"), LINES_HZ[:1], ["hub:z"])
    with pytest.raises(ConfigError, match="one file"):
        bench.shaker("tire_alone", built("tire_only", tire="stock"), LINES_HZ[:1], ["hub:z"])

"""Stage 2 under the physical dissipation (`experiments/calibration/calibrate.py
--dissipation physical`): it measures the car as the studies' force-controlled stepped sine does
at a level, its knobs are the ones that model has, and a level the tire cannot carry is not a
test it may fit at."""

from __future__ import annotations

import numpy as np
import pytest

import rig
from fbs.peaks import find_peaks
from rig.checks import first_vertical_mode, linear_modes
from rig.resources import calibration_path
from tests.studies import load_study

#: Far below any breakaway force: the friction elements stay in their stuck limit.
VANISHING_LEVEL_N = 1e-6


@pytest.fixture(scope="module")
def calibrate():
    return load_study("calibration/calibrate.py")


@pytest.fixture(scope="module")
def cal():
    return rig.Calibration.load(calibration_path())


def hub_at_level(calibrate, cal, level_n, f) -> np.ndarray:
    m = rig.build("assembled", calibration=cal, stinger="short", dissipation="physical")
    return calibrate.at_level(m, level_n, f).frf.response("hub:z", "hub:z")


def test_at_a_vanishing_level_it_is_the_physical_models_stuck_twin(calibrate, cal):
    r = calibrate.evaluate(cal, VANISHING_LEVEL_N)
    f = calibrate.FIT_AXIS_HZ
    _, H = calibrate.hub_response(cal, "assembled", stinger="short", dissipation="physical")
    stuck = [p.frequency_hz for p in find_peaks(f, H)]
    assert [p for p, _ in r["assembled_peaks"]] == pytest.approx(stuck, abs=0.01)
    twin = rig.build(
        "assembled", calibration=cal, stinger="short", dissipation="physical", friction=False
    )
    f1, z1, _ = first_vertical_mode(r["modes"])
    g1, y1, _ = first_vertical_mode(linear_modes(twin))
    assert f1 == pytest.approx(g1, rel=1e-3)
    assert z1 == pytest.approx(y1, rel=1e-2, abs=1e-4)
    assert r["lift_off"] == 0.0 and r["unconverged_lines"] == 0


def test_a_level_that_lifts_the_tire_is_not_a_test_to_fit_at(calibrate, cal):
    gentle = calibrate.evaluate(cal, calibrate.PHYSICAL_FIT_LEVEL_N)
    assert gentle["lift_off"] == 0.0  # the default level is one the tire carries
    hard = calibrate.evaluate(cal, 5.0)  # past the ringing tire's ceiling (dissipation.py lift_off)
    assert hard["lift_off"] > 0.0
    # the penalty comes on top of the misses
    assert calibrate.vertical_cost(hard) >= calibrate.INVALID_TEST_COST + hard["lift_off"]


@pytest.mark.slow
def test_every_physical_knob_moves_the_physical_car_and_the_stand_ins_do_not(calibrate, cal):
    f = np.arange(3.0, 65.0, 0.1)
    level = calibrate.PHYSICAL_FIT_LEVEL_N
    base = hub_at_level(calibrate, cal, level, f)

    def change_db(path) -> float:
        moved = hub_at_level(calibrate, cal.replace({path: 1.3 * cal.value(*path)}), level, f)
        return float(np.max(np.abs(20 * np.log10(np.abs(moved / base)))))

    for name, path in calibrate.PHYSICAL_KNOBS.items():
        assert change_db(path) > 1e-4, name  # beyond round-off (1e-15); the arms matter little
    for name in set(calibrate.VERTICAL_KNOBS) - set(calibrate.PHYSICAL_KNOBS):
        assert change_db(calibrate.VERTICAL_KNOBS[name]) < 1e-9, name


def test_the_level_is_the_physical_fits_and_a_positive_force(calibrate):
    for argv in (["--level", "2"], ["--dissipation", "physical", "--level", "0"]):
        with pytest.raises(SystemExit) as stop:
            calibrate.main(["--dry-run", *argv])
        assert stop.value.code == 2


def test_a_start_the_rig_could_not_measure_is_refused(calibrate, tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        calibrate.main(
            ["--dry-run", "--dissipation", "physical", "--level", "5", "--out", str(tmp_path)]
        )
    assert stop.value.code == 2
    assert "lifts the tire" in capsys.readouterr().err


def test_mode_on_its_line_returns_the_modes_of_the_line_it_names(built):
    from rig.errors import ConfigError
    from rig.measure.quasilinear import mode_on_its_line, quasilinear_frf, quasilinear_modes

    m = built("assembled", stinger="short", dissipation="physical")
    f = np.arange(5.0, 25.0, 0.1)
    q = quasilinear_frf(m, level_n=1.0, frequency_hz=f, outputs=["hub:z"], control="force")
    nearest = lambda modes, line: int(np.argmin(np.abs(modes.frequency_hz - line)))  # noqa: E731
    for iterations in (1, 4):
        modes, k, line, settled = mode_on_its_line(m, q, 12.0, nearest, iterations=iterations)
        again = quasilinear_modes(
            m, level_n=float(np.interp(line, f, q.coil_drive_n)), frequency_hz=line
        )
        np.testing.assert_array_equal(modes.frequency_hz, again.frequency_hz)
        assert settled == (abs(modes.frequency_hz[k] - line) < 0.05)
    assert settled  # four moves settle it
    assert mode_on_its_line(m, q, 12.0, lambda modes, line: None)[1:] == (None, 12.0, False)
    with pytest.raises(ConfigError, match="iterations"):
        mode_on_its_line(m, q, 12.0, nearest, iterations=0)


def test_stage_1_physical_gives_the_committed_ringing_tires(calibrate, cal):
    """Stage 1 of the physical dissipation (``--tires-only``), started from a Maxwell stiffness a
    quarter off, solves each ringing tire back to the committed one (the file is its output) with
    its loss dashpot at the chosen damping ratio on the wheel's mass, and the tire alone peaks at
    the seed's frequency."""
    import math

    from rig.model.tire import RINGING_TIRE_DAMPING_RATIO, WHEEL_ASSEMBLY_MASS_KG
    from rig.seed import TIRE_ALONE_HZ

    for tire in ("stock", "soft"):
        group = f"tire_{tire}_ringing"
        k1 = cal.value(group, "maxwell_stiffness_n_per_m")
        off = cal.replace({(group, "maxwell_stiffness_n_per_m"): 0.75 * k1})
        refit, row = calibrate.fit_ringing_tire(off, tire)
        assert refit.value(group, "maxwell_stiffness_n_per_m") == pytest.approx(k1, abs=2.0)
        expected_c = (
            2
            * RINGING_TIRE_DAMPING_RATIO
            * WHEEL_ASSEMBLY_MASS_KG
            * 2
            * math.pi
            * (TIRE_ALONE_HZ[tire])
        )
        assert refit.value(group, "loss_damping_n_s_per_m") == pytest.approx(expected_c, rel=1e-3)
        assert refit.value(group, "loss_damping_n_s_per_m") == pytest.approx(
            cal.value(group, "loss_damping_n_s_per_m"), rel=1e-6
        )
        assert row["peak_hz"] == pytest.approx(TIRE_ALONE_HZ[tire], abs=0.02)

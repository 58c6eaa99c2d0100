"""rig_validation's keys of the first vertical mode by level and the dominant peak's damping."""

from __future__ import annotations

import pytest
from studies import load_study

from rig.energy import mode_energies
from rig.model.build import settled_data
from rig.study.measure import Bench, Measurement


def test_the_first_vertical_mode_by_level_spans_a_tenfold_range_and_finds_the_twins_mode(built):
    """On the linear twin every level measures the same car: three levels spanning 25x, each
    with the sprung mass's hump and the damping of the mode that moves it most, which is the
    twin's heavily damped first mode (its driven modes, `rig.energy.mode_energies`); no level
    changes anything."""
    study = load_study("seed/rig_validation.py")
    levels = study.by_level(Bench(Measurement("linear", df_hz=0.1)))
    one = levels["one_bearing"]["levels"]
    values = sorted(float(k) for k in one)
    assert len(values) >= 3 and values[-1] / values[0] >= 10
    twin = built("assembled", stinger="short", friction=False)
    first = max(
        (q for q in mode_energies(twin, settled_data(twin), f_min_hz=5, f_max_hz=13, driven=True)),
        key=lambda q: q.damping_ratio,
    )
    for entry in one.values():
        assert 5.0 <= entry["peak_hz"] <= 13.0
        assert entry["mode_hz"] == pytest.approx(first.frequency_hz, rel=0.02)
        assert entry["damping_ratio"] == pytest.approx(first.damping_ratio, rel=0.05)
    for change in levels["one_bearing"]["level_change_6_12_hz_db"].values():
        assert change < 1e-6

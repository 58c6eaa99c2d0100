"""The report-table helpers the studies share (`rig.study.report`, `rig.study.measure.stored_runs`)."""

import numpy as np
from studies import load_study

from rig.study.measure import stored_runs
from rig.study.report import NOT_RUN, MeasuredTable, SeedTable, or_none, rel_dev, rounded


def test_formatters_round_floats_only_and_name_an_empty_band():
    r2 = rounded(2)
    assert (
        r2(13.2871) == 13.29
        and r2(np.float64(1.005001)) == 1.01
        and r2([1.234]) == [1.234]
        and r2("x") == "x"
    )
    assert or_none([]) == "none" and or_none([13.5]) == [13.5] and or_none(None) == "none"


def test_a_seed_table_deviates_only_from_a_seed_number():
    t = SeedTable()
    t.add("peak (Hz)", 14.4, 14.1, " [compromise]")
    t.add("damping", "heavily damped", 0.3)
    t.add("missing peak (Hz)", 11.1, None)
    t.add("flag", True, 1.0)
    t.row("raw", "a", "b", "c")
    assert t.rows == [
        ("peak (Hz) [compromise]", 14.4, 14.1, rel_dev(14.1, 14.4)),
        ("damping", "heavily damped", 0.3, ""),
        ("missing peak (Hz)", 11.1, None, ""),
        ("flag", True, 1.0, ""),
        ("raw", "a", "b", "c"),
    ]
    assert rel_dev(14.1, 14.4) == "-2.08 %"


def test_a_measured_table_reads_both_columns_alike_and_says_when_not_measured():
    summary, linear = (
        {"peak_hz": 47.3456, "nested": {"x": 1.23456}},
        {"peak_hz": 47.1111, "nested": {"x": 2.0}},
    )
    t = MeasuredTable(summary, linear, measured=True)
    t.add("peak (Hz)", 47.3, "peak_hz", rounded(2), "note")
    t.add("nested", "", lambda s: s["nested"]["x"], rounded(1))
    assert t.rows == [
        ("peak (Hz)", 47.3, 47.35, 47.11, "predicted; note"),
        ("nested", "", 1.2, 2.0, ""),
    ]
    linear_only = MeasuredTable(summary, linear, measured=False)
    linear_only.add("peak (Hz)", 47.3, "peak_hz", rounded(2))
    assert linear_only.rows == [("peak (Hz)", 47.3, NOT_RUN, 47.11, "predicted")]


class _Bench:
    def __init__(self, tag):
        self.tag = tag

    def stored(self, name, frf, parameters):
        return (self.tag, name, frf, parameters)


def test_stored_runs_prefixes_the_linear_cross_check():
    runs = {
        "shaker": (_Bench("s"), {"k": 1}, {"a": "A"}),
        "linear": (_Bench("l"), {"k": 2}, {"a": "B"}),
    }
    groups = stored_runs(
        runs, "shaker", lambda summary, frfs: ((n, f, {"n": n}) for n, f in frfs.items())
    )
    assert groups == {"a": ("s", "a", "A", {"n": "a"}), "linear_a": ("l", "a", "B", {"n": "a"})}


def test_rows_say_whether_the_calibration_fitted_them_or_the_twin_predicts_them():
    """A seed row read off a summary key the calibration fits (`rig.seed.CALIBRATION_TARGETS`)
    is marked fitted, any other seed row predicted, a row without a seed value neither; and
    calibrate.py's targets are those named ones."""
    from rig.seed import CALIBRATION_TARGETS, FITTED_SUMMARY_KEYS
    from rig.study.report import MeasuredTable

    summary = {"arm_peaks_hz": [13.4], "arm_peaks_wire_hz": [14.9], "coherence": 1.0}
    t = MeasuredTable(summary, summary, measured=True)
    t.add("arm peaks", "13.5, 14.7, 16.5", "arm_peaks_hz", note="short stinger")
    t.add("wire", "merge", "arm_peaks_wire_hz")
    t.add("coherence", "-", "coherence")
    assert [r[-1] for r in t.rows] == ["fitted; short stinger", "predicted", ""]
    assert "arm_peaks_hz" in FITTED_SUMMARY_KEYS and "arm_peaks_wire_hz" not in FITTED_SUMMARY_KEYS
    calibrate = load_study("calibration/calibrate.py")
    fitted = {
        calibrate.FIRST_MODE_HZ,
        calibrate.DOMINANT_PEAK_HZ,
        tuple(calibrate.ARM_TARGETS_HZ),
        tuple(calibrate.SUSPENSION_PEAKS_HZ),
        tuple(sorted(calibrate.TIRE_TARGETS_HZ.values())),
    }
    named = {
        tuple(sorted(v.values())) if isinstance(v, dict) else v
        for v, _ in CALIBRATION_TARGETS.values()
    }
    assert fitted == named

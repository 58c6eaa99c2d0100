"""Analytic quarter-car models of seed §3.1 / §5.1 against their closed forms."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from studies import run_study

import fbs
from fbs.analytic import FULL_SCALE, SMALL_SCALE, closed_form_2dof
from fbs.peaks import find_peaks, peak_frequencies
from rig import seed

ROOT = Path(__file__).resolve().parent.parent
F = np.linspace(0.3, 60.0, 3000)


@pytest.mark.parametrize("qc", [FULL_SCALE, SMALL_SCALE], ids=["full", "small"])
def test_undamped_models_match_equations_102_to_104(qc):
    undamped = qc.with_(suspension_damping_n_s_per_m=0.0, tire_damping_n_s_per_m=0.0)
    m_tire = qc.tire_mass_fraction * qc.unsprung_mass_kg
    y_q, y_t, y_s = closed_form_2dof(
        F,
        qc.sprung_mass_kg,
        qc.unsprung_mass_kg,
        qc.suspension_stiffness_n_per_m,
        qc.tire_stiffness_n_per_m,
        m_tire,
    )
    np.testing.assert_allclose(undamped.assembled(F).response("hub:z", "hub:z"), y_q, rtol=1e-9)
    np.testing.assert_allclose(undamped.tire(F).response("hub:z", "hub:z"), y_t, rtol=1e-9)
    np.testing.assert_allclose(undamped.suspension(F).response("hub:z", "hub:z"), y_s, rtol=1e-9)


@pytest.mark.parametrize("fraction", [0.0, 0.1, 0.5, 0.9, 1.0])
@pytest.mark.parametrize("belt", [0.0, 7.25])
def test_any_split_of_the_unsprung_mass_couples_back(fraction, belt):
    qc = FULL_SCALE.with_(
        tire_mass_fraction=fraction,
        belt_mass_kg=belt,
        residual_stiffness_n_per_m=6.7e5 if belt else 0.0,
        residual_damping_n_s_per_m=400.0,
    )
    C = qc.assembled(F)
    got = fbs.couple(qc.tire(F), qc.suspension(F), interface=["hub:z"]).select(C.outputs, C.inputs)
    np.testing.assert_allclose(got.H, C.H, rtol=0, atol=1e-12 * np.abs(C.H).max())


def test_small_scale_peaks_follow_reference():
    """REFERENCE §2: analytic unsprung receptance of the small-scale model peaks at 4.34 / 17.17 Hz."""
    peaks = peak_frequencies(F, SMALL_SCALE.assembled(F).response("hub:z", "hub:z"))
    np.testing.assert_allclose(peaks, [4.34, 17.17], rtol=0.01)


def test_peak_finder_refines_between_lines_and_respects_band():
    f = np.arange(1.0, 30.0, 0.1)  # the seed's 0.1 Hz step-sine grid
    y = 1.0 / (1 - (f / 10.33) ** 2 + 0.04j * f / 10.33)  # zeta = 0.02, peak between lines
    (peak,) = find_peaks(f, y)
    exact = 10.33 * np.sqrt(1 - 2 * 0.02**2)
    assert abs(peak.frequency_hz - exact) < 0.01 < abs(f[np.argmax(abs(y))] - exact)
    assert find_peaks(f, y, f_min=11.0) == []
    with pytest.raises(fbs.ShapeError):
        find_peaks(f, y[:-1])


@pytest.mark.slow
def test_analytical_experiment_reproduces_table_2_values(tmp_path):
    out = tmp_path / "analytical"
    assert run_study("seed/analytical.py", ["--out", out]) == 0
    s = json.loads((out / "summary.json").read_text())
    rel = lambda got, want: abs(got / want - 1)  # noqa: E731
    assert all(rel(g, w) < 0.01 for g, w in zip(s["full_2dof_peaks_hz"], seed.TWO_DOF_PEAKS_HZ))
    assert rel(s["tire_peak_hz"], seed.TIRE_SUBSYSTEM_PEAK_HZ) < 0.01
    assert rel(s["new_tire_peak_hz"], seed.NEW_TIRE_PEAK_HZ) < 0.01
    assert rel(s["recoupled_new_peaks_hz"][1], seed.NEW_TIRE_CAR_SECOND_PEAK_HZ) < 0.01
    for key, want in (
        ("three_dof_peaks_hz", seed.THREE_DOF_PEAKS_HZ),
        ("three_dof_tire_peaks_hz", seed.THREE_DOF_TIRE_PEAKS_HZ),
        ("three_dof_new_tire_peaks_hz", seed.THREE_DOF_NEW_TIRE_PEAKS_HZ),
    ):
        assert len(s[key]) == len(want)
        assert all(rel(g, w) < 0.04 for g, w in zip(s[key], want)), key
    assert s["max_rel_error_decoupled"] < 1e-10
    for name in (
        "report.md",
        "fig32_assembled_2dof.png",
        "fig36_recoupled_2dof.png",
        "fig43_recoupled_3dof.png",
    ):
        assert (out / name).stat().st_size > 0


def test_fbs_imports_neither_mujoco_nor_rig():
    code = (
        "import sys, fbs, fbs.uncertainty, fbs.conditioning, fbs.interface, fbs.peaks; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('mujoco', 'rig')))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True, cwd=ROOT
    )
    assert out.stdout.strip() == "[]"

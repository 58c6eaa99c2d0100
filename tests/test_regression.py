"""CI regression on the decoupled tire peak (issue 5), through the experiments' own code paths.

Coarse frequency axes, no stored answers: each test recomputes the decoupling and compares it
with the tire alone and with the seed's 47.3 Hz.
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "experiments"))

from suspension_known import decoupled_tire_peak, seed_faithful_decoupling  # noqa: E402

AXIS_HZ = np.arange(25.0, 70.0, 0.05)


def test_decoupled_tire_peak():
    """Best practice: suspension linearised at the assembled pose under the tire's static load,
    the five-DOF hub interface the wheel bearing transmits."""
    decoupled, alone = decoupled_tire_peak(AXIS_HZ)
    assert abs(decoupled / alone - 1) < 0.02
    assert abs(decoupled / 47.3 - 1) < 0.05


def test_seed_faithful_decoupling_stays_near_the_tire_alone():
    """Stinger-supported suspension, hub z only, as the seed did (it got 49.3 Hz against 47.3 Hz,
    +4.1 %, with spurious 10-20 Hz peaks left because the stinger stiffened the suspension-only
    test): the decoupled peak stays within 6 % of the tire alone and the residue stays."""
    decoupled, alone, residue = seed_faithful_decoupling(np.arange(2.0, 70.0, 0.05))
    assert abs(decoupled / alone - 1) < 0.06
    assert residue and all(10.0 <= f <= 20.0 for f in residue)


def test_recoupled_soft_tire_top_peak():
    """The flagship (`experiments/tire_known.py`, hub z interface as the seed): decouple the
    stock tire, recouple the soft one; the top peak lands within 3 % of the simulated car's."""
    from tire_known import peaks, study, zz

    f = np.arange(2.0, 70.0, 0.1)
    v = study(f)["vertical"]
    top = lambda frf: max(peaks(f, zz(frf), 25.0, 70.0), key=lambda p: p.magnitude_db).frequency_hz
    assert abs(top(v["recoupled_soft"]) / top(v["assembled_soft"]) - 1) < 0.03


def test_small_scale_mujoco_model_is_the_closed_form():
    """experiments/small_scale_simulation.py: the Table 4 quarter car as a MuJoCo model
    linearises to the closed form, and decoupling the analytic suspension from it gives the
    analytic tire (both to round-off; the step is RK4, no integrator damping enters)."""
    import mujoco

    import fbs
    from fbs.analytic import SMALL_SCALE
    from small_scale_simulation import linear_frf_of, model_xml, settled, suspension_frf

    f = np.arange(1.0, 40.0, 0.05)
    m = mujoco.MjModel.from_xml_string(model_xml(nonlinear=False, spring_n_per_m=1199.0))
    Y = linear_frf_of(m, settled(m), f)
    ref = SMALL_SCALE.assembled(f).response("hub:z", "hub:z")
    assert np.abs(Y.response("hub:z", "hub:z") - ref).max() / np.abs(ref).max() < 1e-6
    T = fbs.decouple(Y, suspension_frf(f, 1199.0), interface=["hub:z"]).response("hub:z", "hub:z")
    tire = SMALL_SCALE.tire(f).response("hub:z", "hub:z")
    assert np.abs(T - tire).max() / np.abs(tire).max() < 1e-6


def test_the_flagship_writes_its_outputs_and_a_recording(tmp_path):
    """`experiments/tire_known.py --rerun`: frfs.h5, summary.json with the issue's keys, the
    report table, and a recording whose entities hold every configuration's FRF."""
    import json

    from rig.store import read_frfs
    from rig.viewer import entity_paths
    from tire_known import main

    assert main(["--out", str(tmp_path), "--rerun", str(tmp_path / "tk.rrd"), "--df", "0.5"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("tire_alone_peak_hz", "soft_tire_alone_peak_hz", "assembled_peaks_10_20_hz", "recoupled_soft_peaks_hz",
                "simulated_soft_peaks_hz", "max_peak_offset_pct", "max_peak_offset_pct_full_interface", "top_peak_offset_pct",
                "top_peak_db_offset"):
        assert key in summary
    groups = read_frfs(tmp_path / "frfs.h5")
    assert {"vertical_recoupled_soft", "full_recoupled_soft", "vertical_assembled_soft"} <= set(groups)
    paths = entity_paths(tmp_path / "tk.rrd")
    for case in ("vertical", "full"):
        for name in ("tire_stock", "tire_soft", "assembled_stock", "assembled_soft", "suspension", "recoupled_soft"):
            assert any(p.startswith(f"/frf/{case}_{name}/hub_z/hub_z/") for p in paths), (case, name)
    assert "| worst matched peak offset, hub z (%) | 6.6 |" in (tmp_path / "report.md").read_text()

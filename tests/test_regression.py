"""CI regression on the decoupled tire peak, through the code paths the seed studies use.

Coarse frequency axes, no stored answers: each test recomputes the decoupling and compares it
with the tire alone and with the seed's 47.3 Hz. The flagship study itself runs as a user runs
it (``python experiments/seed/tire_known.py``), and its summary is checked.
"""

import json
from pathlib import Path

import numpy as np
import pytest
from studies import run_study

import fbs
import rig
from rig.measure.fixture_frf import suspension_on_overhead_wire
from rig.measure.labels import HUB_INTERFACE
from rig.seed import TIRE_ALONE_HZ
from rig.study.analysis import hub_z, residual_peaks, top_peak_hz
from rig.study.measure import Bench, Measurement

ROOT = Path(__file__).resolve().parent.parent
AXIS_HZ = np.arange(25.0, 70.0, 0.05)


@pytest.mark.slow
def test_decoupled_tire_peak():
    """Best practice on the measured path (experiments/seed/suspension_known.py, full interface):
    the assembled car, the suspension alone on a dead load at the car's pose and the tire alone
    (held against rolling, the support taken out) each measured by stepped sines on the
    frictional rig, one per hub input, on the five DOFs the wheel bearing transmits; the
    decoupled tire's peak within 2 % of the measured tire alone's and 5 % of the seed's 47.3 Hz."""
    bench = Bench(Measurement(full_interface_df_hz=0.5))
    f, hub = bench.lines(30.0, 65.0, full_interface=True), list(HUB_INTERFACE)
    build = bench.measurement.build
    car = bench.full("car", build("assembled", excitation="virtual"), f, hub)
    suspension = bench.full("suspension", build("suspension_only", support="dead_load"), f, hub)
    alone = bench.full_tire_alone("tire", f, hub)
    tire = fbs.decouple(car, suspension, interface=hub)
    decoupled, reference = top_peak_hz(f, hub_z(tire)), top_peak_hz(f, hub_z(alone))
    assert abs(decoupled / reference - 1) < 0.02
    assert abs(decoupled / TIRE_ALONE_HZ["stock"] - 1) < 0.05
    assert bench.measurement.friction and all(
        c["min"] > 0.9 for c in bench.min_coherence((30.0, 60.0)).values()
    )


@pytest.mark.slow
def test_decoupled_tire_peak_through_the_overhead_wire():
    """The suspension hung on the overhead wire at the assembled pose under the tire's static
    wrench, the wire decoupled (its fixture identified on the linear twin), full interface,
    linearised throughout."""
    f, hub = AXIS_HZ, list(HUB_INTERFACE)
    car = rig.linear_frf(
        rig.build("assembled", excitation="virtual", friction=False),
        inputs=hub,
        outputs=hub,
        frequency_hz=f,
    )
    alone = rig.linear_frf(
        rig.build("tire_only", excitation="virtual"),
        inputs=["hub:z"],
        outputs=["hub:z"],
        frequency_hz=f,
    )
    tire = fbs.decouple(car, suspension_on_overhead_wire(f), interface=hub)
    decoupled, reference = top_peak_hz(f, hub_z(tire)), top_peak_hz(f, hub_z(alone))
    assert abs(decoupled / reference - 1) < 0.02
    assert abs(decoupled / TIRE_ALONE_HZ["stock"] - 1) < 0.05


@pytest.mark.slow
def test_seed_faithful_decoupling_stays_near_the_tire_alone():
    """Measured as the seed did: shaker stepped sines through the short stinger (car, suspension
    alone) and the wire (tire alone), load-cell force, friction on, sensor noise; hub z only (it
    got 49.3 Hz against 47.3 Hz, +4.1 %, with spurious 10-20 Hz peaks left because the z-only
    interface hands the car's steer and spin modes to the tire): the decoupled peak stays within
    6 % of the tire alone and the residue stays."""
    bench = Bench(Measurement(df_hz=0.25))
    f, build = bench.lines(2.0, 70.0), bench.measurement.build
    alone = bench.hub_z("tire", build("tire_only", tire="stock"), f)
    car = bench.hub_z("car", build("assembled", stinger="short"), f)
    suspension = bench.hub_z(
        "suspension", build("suspension_only", support="stinger", stinger="short"), f
    )
    tire = fbs.decouple(car, suspension, interface=["hub:z"])
    decoupled, reference = top_peak_hz(f, hub_z(tire)), top_peak_hz(f, hub_z(alone))
    residue = residual_peaks(f, hub_z(tire), hub_z(alone))
    assert abs(decoupled / reference - 1) < 0.06
    assert residue and all(10.0 <= p <= 20.0 for p in residue)


def test_small_scale_mujoco_model_is_the_closed_form():
    """The Table 4 quarter car as a MuJoCo model (`rig.model.lumped`, experiments/seed/
    small_scale_simulation.py) linearises to the closed form, and decoupling the analytic
    suspension from it gives the analytic tire (both to round-off; the step is RK4, no
    integrator damping enters)."""
    from fbs.analytic import SMALL_SCALE
    from rig.model.lumped import (
        receptance,
        settled_state,
        small_scale_model,
        small_scale_suspension,
    )

    f = np.arange(1.0, 40.0, 0.05)
    m = small_scale_model(nonlinear=False, spring_n_per_m=1199.0)
    Y = receptance(m, settled_state(m), f)
    ref = SMALL_SCALE.assembled(f).response("hub:z", "hub:z")
    assert np.abs(Y.response("hub:z", "hub:z") - ref).max() / np.abs(ref).max() < 1e-6
    T = fbs.decouple(Y, small_scale_suspension(f, 1199.0), interface=["hub:z"]).response(
        "hub:z", "hub:z"
    )
    tire = SMALL_SCALE.tire(f).response("hub:z", "hub:z")
    assert np.abs(T - tire).max() / np.abs(tire).max() < 1e-6


@pytest.mark.slow
def test_the_flagship_recouples_the_soft_tire_and_writes_its_outputs(tmp_path):
    """`python experiments/seed/tire_known.py --rerun`, measured on coarse lines: the hub z
    recoupling's top peak lands within 3 % of the simulated soft-tire car's, measured and in the
    linear cross-check; frfs.h5, summary.json with its keys and measurement block, the report
    table, and a recording whose entities hold every configuration's FRF."""
    from rig.io.store import read_frfs
    from rig.io.viewer import entity_paths

    assert (
        run_study(
            "seed/tire_known.py",
            ["--out", tmp_path, "--rerun", tmp_path / "tk.rrd", "--df", "0.5", "--full-df", "1.0"],
        )
        == 0
    )
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in (
        "tire_alone_peak_hz",
        "soft_tire_alone_peak_hz",
        "assembled_peaks_10_20_hz",
        "recoupled_soft_peaks_hz",
        "simulated_soft_peaks_hz",
        "max_peak_offset_pct",
        "max_peak_offset_pct_full_interface",
        "top_peak_offset_pct",
        "top_peak_db_offset",
        "stock_car_top_hz",
        "stock_car_top_above_tire_alone_hz",
        "soft_car_top_above_tire_alone_hz",
    ):
        assert key in summary
    assert (
        abs(summary["top_peak_offset_pct"]) < 3.0
        and abs(summary["linear"]["top_peak_offset_pct"]) < 3.0
    )
    assert (
        summary["measurement"]["method"] == "shaker" and summary["measurement"]["friction"] is True
    )
    groups = read_frfs(tmp_path / "frfs.h5")
    assert {"vertical_recoupled_soft", "full_recoupled_soft", "vertical_assembled_soft"} <= set(
        groups
    )
    paths = entity_paths(tmp_path / "tk.rrd")
    for case in ("vertical", "full"):
        for name in (
            "tire_stock",
            "tire_soft",
            "assembled_stock",
            "assembled_soft",
            "suspension",
            "recoupled_soft",
        ):
            assert any(p.startswith(f"/frf/{case}_{name}/hub_z/hub_z/") for p in paths), (
                case,
                name,
            )
    assert "| worst matched peak offset, hub z (%) | 6.6 |" in (tmp_path / "report.md").read_text()
    assert (
        "linear_vertical_recoupled_soft" in groups
        and groups["vertical_tire_stock"].coherence is not None
    )

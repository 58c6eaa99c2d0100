"""The studies' measurement path (`rig.study.measure`) and what it rests on: the stepped sine's
coherence, the datasheet noise, the spin support of the free tire and its removal."""

import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from studies import run_study

import fbs
import rig
from rig.errors import ConfigError
from rig.measure.estimation import sine_power_fraction
from rig.measure.excitation import SteppedSine
from rig.measure.labels import HUB_INTERFACE
from rig.measure.readout import (
    ACCELEROMETER_RESOLUTION_M_PER_S2,
    LOAD_CELL_RESOLUTION_N,
    SensorNoise,
)
from rig.measure.stepped_sine import stepped_sine
from rig.study.measure import (
    DEFAULT_LEVEL_N,
    STATED_LEVEL_N,
    Bench,
    Measurement,
    input_levels,
    remove_grounded_support,
)

ROOT = Path(__file__).resolve().parent.parent


def test_power_fraction_is_one_for_a_clean_sine_on_any_window_and_falls_with_noise():
    dt, f = 1e-3, 7.3  # 137 samples a cycle, not a whole number
    t = np.arange(int(2.5 / (f * dt))) * dt
    clean = 0.3 + 2.0 * np.cos(2 * np.pi * f * t + 0.4)
    assert sine_power_fraction(clean[:, None], dt, f)[0] == pytest.approx(1.0, abs=1e-12)
    # White noise of variance s^2 next to a sine of power A^2 / 2: the fraction is about P / (P + s^2).
    noisy = clean + 0.5 * np.random.default_rng(1).standard_normal(t.size)
    expected = 2.0 / (2.0 + 0.25)
    assert sine_power_fraction(noisy[:, None], dt, f)[0] == pytest.approx(expected, rel=0.1)
    assert sine_power_fraction(noisy[:, None], dt, f)[0] < 0.95


def test_datasheet_noise_keeps_the_noise_density_at_any_timestep():
    a, b = SensorNoise.datasheet(2.5e-4), SensorNoise.datasheet(1e-3)
    # density = rms^2 / (1 / (2 T)): the same at both rates, and the datasheet's over its band.
    density = lambda n, dt: n.force_rms_n**2 * 2 * dt
    assert density(a, 2.5e-4) == pytest.approx(density(b, 1e-3), rel=1e-12)
    assert density(a, 2.5e-4) == pytest.approx(
        LOAD_CELL_RESOLUTION_N**2 / (10_000.0 - 1.0), rel=1e-12
    )
    assert a.acceleration_rms_m_per_s2 / a.force_rms_n == pytest.approx(
        ACCELEROMETER_RESOLUTION_M_PER_S2 / LOAD_CELL_RESOLUTION_N
    )
    with pytest.raises(ConfigError):
        SensorNoise(acceleration_rms_m_per_s2=-1.0)


def test_grounded_support_comes_out_exactly():
    """A 2-DOF chain on a grounded spring: the free chain's receptance comes back."""
    f = np.linspace(1.0, 30.0, 50)
    w = 2 * np.pi * f
    M, K, C = (
        np.diag([1.0, 0.5]),
        np.array([[3e3, -1e3], [-1e3, 1e3]]),
        np.array([[2.0, -1.0], [-1.0, 1.0]]),
    )
    support = np.zeros((2, 2))
    support[1, 1] = 1.0
    k, c = 500.0, 3.0
    free = np.linalg.inv(
        K[None] + 1j * w[:, None, None] * C[None] - w[:, None, None] ** 2 * M[None]
    )
    held = np.linalg.inv(np.linalg.inv(free) + (k + 1j * w[:, None, None] * c) * support[None])
    got = remove_grounded_support(
        fbs.FRF(f, held, ["a:z", "b:z"], ["a:z", "b:z"], "receptance"), "b:z", k, c
    )
    assert np.abs(got.H - free).max() / np.abs(free).max() < 1e-10


def test_measurement_refuses_what_it_cannot_run():
    for bad in (
        dict(method="modal"),
        dict(level_n=0.0),
        dict(df_hz=-0.1),
        dict(full_interface_df_hz=0.0),
        dict(measure_cycles=0),
    ):
        with pytest.raises(ConfigError):
            Measurement(**bad)
    assert Measurement("linear").block() == {
        "method": "linear",
        "friction": False,
        "dissipation": "stand_in",
        "level_n": None,
        "control": None,
        "df_hz": None,
        "noise": None,
    }
    block = Measurement().block(2.5e-4)
    assert block["friction"] and block["noise"]["force_rms_n"] > 0
    assert Measurement(dissipation="physical").block()["dissipation"] == "physical"
    # each dissipation's own level unless told: the physical one's friction must slide
    assert Measurement().level_n == DEFAULT_LEVEL_N
    assert Measurement(dissipation="physical").level_n == STATED_LEVEL_N != DEFAULT_LEVEL_N
    assert Measurement(dissipation="physical", level_n=0.5).level_n == 0.5
    with pytest.raises(ConfigError, match="dissipation"):
        Measurement(dissipation="viscous")


def test_a_stepped_sine_reports_its_coherence(built):
    """Ideal actuator, no noise: coherence 1 (the force is the command, the response a sine);
    through the shaker with the datasheet noise: below 1."""
    m = built("tire_only", tire="stock")
    exc = SteppedSine(20.0, 60.0, 20.0, 1.0)
    clean = stepped_sine(m, exc, input="hub:z", outputs=["hub:z"])
    assert np.allclose(clean.coherence, 1.0, atol=1e-9)
    noisy = stepped_sine(
        m, exc, input="shaker", outputs=["hub:z"], noise=SensorNoise.datasheet(m.opt.timestep)
    )
    assert noisy.coherence.shape == (3, 1)
    assert np.all(noisy.coherence < 1.0) and np.all(noisy.coherence > 0.5)


def test_the_free_tire_on_its_spin_support_is_stable_and_unloaded(built):
    """Under the car's hub wrench the free wheel's rolling is a slow real pole pair (unstable);
    the spin support makes every mode decay and carries no torque where the wheel sits."""
    from rig.measure.linear import linearize

    free = built("tire_only", excitation="virtual")
    held = built("tire_only", excitation="virtual", spin_support_n_m_per_rad=0.1)
    growth = lambda m: (
        np.log(np.linalg.eigvals(linearize(m).A).astype(complex)) / m.opt.timestep
    ).real.max()
    assert growth(free) > 0 > growth(held)
    d = rig.settled_data(held)
    i = [held.actuator(k).name for k in range(held.nu)].index("spin_support")
    assert abs(d.actuator_force[i]) < 1e-6
    with pytest.raises(ConfigError, match="spin_support"):
        rig.build("tire_only", excitation="wire", spin_support_n_m_per_rad=0.1)


@pytest.mark.slow
def test_the_measured_full_tire_alones_drive_points_are_the_linear_ones(built):
    """One stepped sine per hub input (and the spin) on the supported tire, the support taken out:
    the drive points within 1 % of the linearised free tire (the linear FRF of an unstable
    system is what the support's removal recovers)."""
    bench = Bench(Measurement(full_interface_df_hz=1.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        got = bench.full_tire_alone("tire", np.arange(10.0, 50.0, 10.0), HUB_INTERFACE)
    f = got.frequency_hz
    hub = list(HUB_INTERFACE)
    ref = rig.linear_frf(
        built("tire_only", excitation="virtual"), inputs=hub, outputs=hub, frequency_hz=f
    )
    for dof in ("hub:x", "hub:y", "hub:z", "hub:rx"):
        a, b = got.response(dof, dof), ref.response(dof, dof)
        assert np.abs(a / b - 1).max() < 0.01, dof
    assert bench.coherence["tire"].shape == (f.size, 5, 5)


def test_virtual_inputs_are_no_harder_than_the_level(built):
    m = built("assembled", excitation="virtual")
    levels = input_levels(m, list(HUB_INTERFACE), np.linspace(2.0, 70.0, 30), 1.0)
    assert levels["hub:z"] == 1.0
    assert all(0 < v <= 1.0 for v in levels.values())
    assert levels["hub:rz"] < 1e-2  # the soft steer is driven gently


@pytest.mark.slow
def test_a_measured_study_writes_its_measurement_and_three_columns(tmp_path):
    """`preload.py`, measured on coarse lines: the measurement block, the linear cross-check in
    the summary, coherence, and the report's seed / measured / linear columns."""
    assert run_study("seed/preload.py", ["--out", tmp_path, "--df", "1.0"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    block = summary["measurement"]
    assert {"method", "friction", "level_n", "df_hz", "noise"} <= set(block)
    assert block["method"] == "shaker" and block["friction"] is True and block["df_hz"] == 1.0
    assert "error_mismatched_pct" in summary["linear"]
    assert all(0.0 < c["min"] <= 1.0 for c in summary["min_coherence"].values())
    report = (tmp_path / "report.md").read_text()
    assert "| quantity | seed | measured (shaker) | linear twin | note |" in report
    # The mismatched tire decouples wrongly, measured as in the twin.
    assert summary["error_mismatched_pct"] > 10 * max(summary["error_matched_pct"], 1e-6)
    assert (
        run_study(
            "seed/preload.py", ["--out", tmp_path / "lin", "--measure", "linear", "--df", "0.25"]
        )
        == 0
    )
    assert (
        json.loads((tmp_path / "lin" / "summary.json").read_text())["measurement"]["method"]
        == "linear"
    )


@pytest.mark.slow
def test_a_study_stopped_by_sigterm_says_so_in_one_line(tmp_path):
    """A measured study takes minutes: SIGTERM ends it with one line, exit 143 (Ctrl-C: 130), and
    leaves no half-written file."""
    import signal

    proc = subprocess.Popen(
        [sys.executable, str(ROOT / "experiments" / "seed" / "preload.py"), "--out", str(tmp_path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout.readline().startswith(
        "preload (shaker)"
    )  # it is measuring: its handler is in place
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err[-2000:]
    assert err.strip().splitlines()[-1].startswith("interrupted: the study did not finish")
    assert not (tmp_path / "summary.json").exists() and not list(tmp_path.glob(".*.tmp"))

"""Sensor noise on `rig run` (``--noise datasheet``) and in broadband records."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rig.cli import main
from rig.io.store import read_frfs
from rig.measure.readout import SensorNoise


def test_an_accelerometers_noise_in_a_broadband_record_is_white_in_acceleration():
    """Read as displacement, the accelerometer's white noise is its double integral: times
    -omega^2 its spectrum is flat (the same power per bin at 10 and at 100 Hz), and the load
    cell's noise has the datasheet's RMS."""
    dt, n = 2.5e-4, 2**16
    noise = SensorNoise(force_rms_n=0.01, acceleration_rms_m_per_s2=0.3, seed=4)
    y, force = noise.applied(np.zeros((n, 2)), np.zeros(n), dt, np.random.default_rng(4))
    f = np.fft.rfftfreq(n, dt)
    accel = -((2 * np.pi * f[:, None]) ** 2) * np.fft.rfft(y, axis=0)
    low = np.mean(np.abs(accel[(f > 5) & (f < 15)]) ** 2)
    high = np.mean(np.abs(accel[(f > 95) & (f < 105)]) ** 2)
    assert 0.8 < low / high < 1.25
    np.testing.assert_allclose(np.sqrt(low / n), 0.3, rtol=0.15)
    np.testing.assert_allclose(force.std(), 0.01, rtol=0.05)


def test_rig_run_adds_the_datasheet_noise_seeded_and_only_when_asked(tmp_path):
    argv = "run tire_only --excitation multisine --f-min 20 --f-max 60 --df 2"
    argv = argv.split()
    files = {}
    for name, extra in (
        ("clean", []),
        ("noisy", ["--noise", "datasheet"]),
        ("again", ["--noise", "datasheet"]),
        ("other", ["--noise", "datasheet", "--seed", "1"]),
    ):
        out = tmp_path / f"{name}.h5"
        assert main(argv + extra + ["--out", str(out), "--level", "0.01"]) == 0
        (files[name],) = read_frfs(out).values()
    clean, noisy = files["clean"], files["noisy"]
    assert np.all(clean.coherence > 0.999999)
    assert noisy.coherence.min() < clean.coherence.min()
    np.testing.assert_array_equal(noisy.frf.H, files["again"].frf.H)  # bit for bit
    assert not np.array_equal(noisy.frf.H, files["other"].frf.H)
    np.testing.assert_allclose(noisy.frf.H, clean.frf.H, rtol=0.2)  # small next to the signal
    assert noisy.provenance["parameters"]["noise"] == "datasheet"
    assert "noise" not in clean.provenance["parameters"]


def test_a_lines_first_order_variance_is_what_noise_seeds_give():
    """Monte Carlo over noise seeds on one line's window (two cycles of a 20 Hz sine through a
    known H, the datasheet noise, each seed the estimate the stepped sine makes): the spread of
    the estimates is `frf_noise_variance`'s, within the sampling error of 2000 seeds."""
    from rig.measure.stepped_sine import _frf_of, frf_noise_variance, with_line_noise

    dt, f = 2.5e-4, 20.0
    t = np.arange(int(round(2 / (f * dt)))) * dt
    force = 0.05 * np.sin(2 * np.pi * f * t)
    H = np.array([2e-4 * np.exp(-0.7j), 5e-5 * np.exp(2.1j)])
    y = np.column_stack([(h * 0.05 * np.exp(2j * np.pi * f * t) / 1j).real for h in H])
    base = SensorNoise.datasheet(dt, 0)
    estimates = np.array(
        [
            _frf_of(*with_line_noise(replace(base, seed=s), y, force, f, 3), f, dt)
            for s in range(2000)
        ]
    )
    np.testing.assert_allclose(estimates.mean(axis=0), H, rtol=0.02)
    empirical = np.mean(np.abs(estimates - H) ** 2, axis=0)
    predicted = frf_noise_variance(base, H, 0.05, f, t.size)
    np.testing.assert_allclose(empirical, predicted, rtol=0.12)


def test_a_measured_frfs_noise_draws_spread_as_its_first_order_variance_says(built):
    """Monte Carlo over noise seeds on a measured FRF: the car's stepped sine with the datasheet
    noise, each line estimated again under 200 other seeds from its simulated window; their
    spread is each line's stored first-order variance (median over the lines within 10 %)."""
    from rig.measure.excitation import SteppedSine
    from rig.measure.stepped_sine import stepped_sine

    m = built("assembled", stinger="short", friction=False)
    r = stepped_sine(
        m,
        SteppedSine(20.0, 60.0, 2.0, 1.0, measure_cycles=4),
        input="shaker",
        outputs=["hub:z"],
        noise=SensorNoise.datasheet(m.opt.timestep, 3),
        noise_draws=200,
    )
    d = r.noise_draws[:, :, 0]
    spread = np.mean(np.abs(d - d.mean(axis=1, keepdims=True)) ** 2, axis=1)
    ratio = spread / r.frf_variance[:, 0]
    assert abs(np.median(ratio) - 1.0) < 0.1 and ratio.min() > 0.6 and ratio.max() < 1.5
    assert len(r.noise_draw_frfs()) == 200 and r.noise_draw_frfs()[0].quantity == r.frf.quantity

"""Time-domain shaker tests against the linearised twin (issue 4, item 8, first part)."""

import re

import numpy as np
import pytest

import rig
from rig.excitation import BurstRandom, Multisine, SteppedSine, Sweep
from rig.runner import SensorNoise, multisine, stepped_sine, transient

OUTPUTS = ["hub:z", "sprung:z"]


def test_stepped_sine_matches_the_linearised_frf_and_is_deterministic():
    m = rig.build("assembled", excitation="virtual", friction=False)
    # 0.05 N keeps the tire on one segment of its piecewise-linear static curve: a linear test.
    exc = SteppedSine(f_min=3.0, f_max=57.0, df=9.0, level_n=0.05, settle_cycles=30, settle_s=4.0, measure_cycles=10)
    H = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, quantity="accelerance")
    L = rig.linear_frf(m, inputs=["hub:z"], outputs=OUTPUTS, frequency_hz=exc.frequency_hz, quantity="accelerance")
    ratio = H.H / L.H
    assert np.abs(np.abs(ratio) - 1).max() < 0.005
    assert np.degrees(np.abs(np.angle(ratio))).max() < 0.5
    again = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, quantity="accelerance")
    np.testing.assert_array_equal(again.H, H.H)


def test_multisine_matches_the_linearised_frf_with_unit_coherence():
    m = rig.build("assembled", excitation="virtual", friction=False)
    exc = Multisine(f_min=1.0, f_max=60.0, resolution_hz=0.5, level_n=0.05, seed=1)
    record = {}
    # 8 settle periods (16 s): the lightly damped steer mode (8.85 Hz, damping ratio 0.015) must
    # die out before two periods can agree to the coherence's 1e-9.
    H, coh = multisine(m, exc, input="hub:z", outputs=OUTPUTS, quantity="accelerance", settle_periods=8, record=record)
    # The record keeps the two measured periods, stamped from the start of the run.
    n = exc.period(m.opt.timestep).size
    assert record["response"].shape == (2 * n, 2) and record["time_s"][0] == 8 * n * m.opt.timestep
    np.testing.assert_allclose(record["qpos_time_s"], record["time_s"] + m.opt.timestep, rtol=0, atol=1e-9)
    L = rig.linear_frf(m, inputs=["hub:z"], outputs=OUTPUTS, frequency_hz=H.frequency_hz, quantity="accelerance")
    ratio = H.H / L.H
    assert np.abs(np.abs(ratio) - 1).max() < 0.005
    assert np.degrees(np.abs(np.angle(ratio))).max() < 0.5
    assert coh.min() > 1 - 1e-9  # no noise


def test_sweep_and_burst_random_match_the_linearised_frf():
    """Transient tests on the friction-free car: a burst-random frame and a sweep record with its
    silent tail both contain the whole response, so the rectangular transform is leakage free."""
    m = rig.build("assembled", excitation="virtual", friction=False)
    burst = BurstRandom(f_min=2.0, f_max=60.0, frame_s=4.0, n_frames=6, level_n=0.05, seed=3)
    sweep = Sweep(f_min=2.0, f_max=60.0, duration_s=8.0, level_n=0.05)
    results = {}
    for exc, tol in ((burst, 0.02), (sweep, 0.005)):
        H1, H2, coh = results[exc] = transient(m, exc, input="hub:z", outputs=OUTPUTS, quantity="accelerance")
        L = rig.linear_frf(m, inputs=["hub:z"], outputs=OUTPUTS, frequency_hz=H1.frequency_hz, quantity="accelerance")
        assert H1.frequency_hz[0] >= 2.0 and H1.frequency_hz[-1] <= 60.0
        for H in (H1, H2):
            assert np.abs(H.H / L.H - 1).max() < tol, type(exc).__name__
        assert coh.min() > 0.999
    record = {}
    again = transient(m, burst, input="hub:z", outputs=OUTPUTS, quantity="accelerance", record=record)[0]
    np.testing.assert_array_equal(again.H, results[burst][0].H)
    # The kept record is the signal the FRF came from; poses are stamped one step after the sensors.
    np.testing.assert_allclose(record["qpos_time_s"], record["time_s"] + m.opt.timestep, rtol=0, atol=1e-9)
    assert np.abs(record["qpos"][0] - rig.settled_data(m).qpos).max() < 1e-6
    assert record["force_n"].shape == (burst.n_frames * 16000,) and record["response"].shape == (16000 * 6, 2)
    np.testing.assert_array_equal(record["force_n"], burst.signal(m.opt.timestep))


def test_a_record_that_ends_before_the_response_dies_out_warns():
    m = rig.build("assembled", excitation="virtual", friction=False)
    sweep = Sweep(f_min=2.0, f_max=28.0, duration_s=4.0, level_n=0.05)  # ends by the lightly damped 27 Hz spin mode
    with pytest.warns(UserWarning, match=r"not died out at the end of each record.*lengthen tail_s"):
        transient(m, sweep, input="hub:z", outputs=OUTPUTS, tail_s=0.0)
    short = BurstRandom(f_min=2.0, f_max=60.0, frame_s=0.25, n_frames=2, level_n=0.05, burst_fraction=0.9)
    with pytest.warns(UserWarning, match=r"not died out at the end of each frame.*lengthen frame_s"):
        transient(m, short, input="hub:z", outputs=OUTPUTS)


def test_response_noise_lowers_burst_random_coherence_and_biases_h2_up():
    """Noise on the response only: H1 stays unbiased, H2 = H1/coherence is biased up, and the
    coherence drops below one where the response is small."""
    m = rig.build("assembled", excitation="virtual", friction=False)
    burst = BurstRandom(f_min=2.0, f_max=60.0, frame_s=4.0, n_frames=6, level_n=0.05, seed=3)
    noise = SensorNoise(response_rms=2e-6, force_rms_n=0.0, seed=5)
    H1, H2, coh = transient(m, burst, input="hub:z", outputs=OUTPUTS, quantity="receptance", noise=noise)
    assert coh.min() < 0.99
    np.testing.assert_allclose(np.abs(H2.H[:, :, 0]), np.abs(H1.H[:, :, 0]) / coh, rtol=1e-9)
    assert (np.abs(H2.H) >= np.abs(H1.H) * (1 - 1e-12)).all()


def test_shaker_driven_stepped_sine_divides_by_the_load_cell():
    """Through the wire, response per load-cell force from the time runs equals the linearised
    measured FRF (the shaker and wire drop out of both the same way)."""
    from rig.linear import measured_frf

    m = rig.build("assembled", excitation="wire", friction=False)
    exc = SteppedSine(f_min=5.0, f_max=55.0, df=10.0, level_n=0.2, settle_cycles=30, settle_s=4.0, measure_cycles=10)
    H = stepped_sine(m, exc, input="shaker", outputs=["unsprung:z", "sprung:z"], quantity="accelerance")
    assert H.inputs == ("loadcell",)
    L = measured_frf(m, outputs=["unsprung:z", "sprung:z"], frequency_hz=exc.frequency_hz)
    ratio = H.H / L.H
    assert np.abs(np.abs(ratio) - 1).max() < 0.005
    assert np.degrees(np.abs(np.angle(ratio))).max() < 0.5


def test_noise_is_seeded_and_divergence_is_named():
    from rig.runner import DivergenceError, SensorNoise

    m = rig.build("assembled", excitation="virtual", friction=False)
    exc = SteppedSine(f_min=10.0, f_max=30.0, df=10.0, level_n=0.05, settle_cycles=2, settle_s=0.0, measure_cycles=10)
    noise = SensorNoise(force_rms_n=0.005, response_rms=1e-7, seed=4)
    a = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, noise=noise)
    b = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, noise=noise)
    clean = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS)
    np.testing.assert_array_equal(a.H, b.H)
    assert np.abs(a.H - clean.H).max() > 0
    unstable = m.__copy__()
    unstable.opt.timestep = 0.05  # far past the stability limit
    import pytest

    with pytest.raises(DivergenceError) as info:
        stepped_sine(unstable, SteppedSine(f_min=1.0, f_max=2.0, df=1.0, level_n=0.05, settle_cycles=2, settle_s=0.0),
                     input="hub:z", outputs=OUTPUTS, warm_start=False, label="assembled")
    assert re.fullmatch(r"assembled: diverged on the [12] Hz line at t = \d+\.\d{4} s \(step \d+\)", str(info.value))


def test_interrupted_stepped_sine_resumes_without_redoing_lines(tmp_path, monkeypatch):
    import mujoco.rollout

    m = rig.build("assembled", excitation="virtual", friction=False)
    exc = SteppedSine(f_min=10.0, f_max=40.0, df=5.0, level_n=0.05, settle_cycles=2, settle_s=0.0, measure_cycles=5)
    reference = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS)
    path = tmp_path / "run.h5"
    real = mujoco.rollout.rollout
    calls = []

    def interrupted(model, data, initial, control, **kw):
        calls.append(initial.shape[0])
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(model, data, initial, control, **kw)

    monkeypatch.setattr(mujoco.rollout, "rollout", interrupted)
    import pytest

    with pytest.raises(KeyboardInterrupt):
        stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, batch=3, checkpoint=path)
    assert calls == [3, 3]
    calls.clear()
    monkeypatch.setattr(mujoco.rollout, "rollout", lambda *a, **k: (calls.append(a[2].shape[0]), real(*a, **k))[1])
    record = {}
    resumed = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, batch=3, checkpoint=path, record=record)
    assert sum(calls) == exc.frequency_hz.size - 3  # the first batch is not redone
    np.testing.assert_array_equal(resumed.H, reference.H)
    # lines finished before the interrupt keep their last cycle too, identical to an uninterrupted run
    fresh = {}
    stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, batch=3, record=fresh)
    assert set(record["last_cycles"]) == set(fresh["last_cycles"]) == {float(f) for f in exc.frequency_hz}
    for f, (force, y) in fresh["last_cycles"].items():
        np.testing.assert_array_equal(record["last_cycles"][f][0], force)
        np.testing.assert_array_equal(record["last_cycles"][f][1], y)


def test_stepped_sine_keeps_each_lines_last_cycle():
    """The record holds one whole measured cycle per line: the commanded force at the test
    level, and responses whose one-cycle demodulation reproduces the line's FRF."""
    from rig.frf import demodulate

    m = rig.build("assembled", excitation="virtual", friction=False)
    exc = SteppedSine(f_min=10.0, f_max=40.0, df=30.0, level_n=0.05, settle_cycles=30, settle_s=4.0, measure_cycles=10)
    record = {}
    H = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, record=record)
    dt = record["timestep_s"]
    assert record["outputs"] == OUTPUTS and set(record["last_cycles"]) == {10.0, 40.0}
    for k, f in enumerate(exc.frequency_hz):
        force, y = record["last_cycles"][float(f)]
        assert force.shape[0] == y.shape[0] == round(1 / (f * dt)) and y.shape[1] == 2
        assert np.abs(force).max() == pytest.approx(0.05, rel=1e-3)
        one = demodulate(y, dt, f) / demodulate(force, dt, f)
        np.testing.assert_allclose(one, H.H[k, :, 0], rtol=2e-3)

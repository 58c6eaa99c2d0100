"""Time-domain shaker tests against the linearised twin: stepped sine, multisine, sweep, burst random."""

import re

import numpy as np
import pytest

import rig
from rig.measure.excitation import BurstRandom, Multisine, SteppedSine, Sweep
from rig.measure.runner import SensorNoise, multisine, stepped_sine, transient

OUTPUTS = ["hub:z", "sprung:z"]


def test_stepped_sine_matches_the_linearised_frf_and_is_deterministic(built):
    """Least-squares lines from the warm start: within 1e-4 of each output's peak of the
    linearised FRF (the same discrete model), and bit for bit the same on one or two threads."""
    m = built("assembled", excitation="virtual", friction=False)
    # 0.05 N keeps the tire on one segment of its piecewise-linear static curve: a linear test.
    exc = SteppedSine(f_min=0.7, f_max=59.0, df=4.1, level_n=0.05)
    record = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, quantity="accelerance")
    H = record.frf
    L = rig.linear_frf(
        m, inputs=["hub:z"], outputs=OUTPUTS, frequency_hz=exc.frequency_hz, quantity="accelerance"
    )
    peak = np.abs(L.H).max(axis=0)
    assert (np.abs(H.H - L.H) / peak).max() < 1e-4
    ratio = H.H / L.H
    assert (
        np.abs(np.abs(ratio) - 1).max() < 2e-3 and np.degrees(np.abs(np.angle(ratio))).max() < 0.1
    )
    # Every line settled in a few cycles, and says so.
    assert record.converged.all() and (record.cycles >= 1.5).all() and record.cycles.max() <= 8
    assert (record.remaining_change <= exc.tolerance).all() and (
        record.cycle_change <= record.remaining_change
    ).all()
    again = stepped_sine(
        m, exc, input="hub:z", outputs=OUTPUTS, quantity="accelerance", nthread=1
    ).frf
    np.testing.assert_array_equal(again.H, H.H)


def sliding_bearing(m, breakaway_n: float, stiffness_n_per_m: float | None = None):
    """A copy of a frictional model whose bearing breaks away at ``breakaway_n`` (the calibrated
    bearing holds at every test level), its presliding spring ``stiffness_n_per_m`` if given."""
    import mujoco

    slippery = m.__copy__()
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")
    if stiffness_n_per_m is not None:
        slippery.jnt_stiffness[b] = stiffness_n_per_m
    slippery.jnt_springyield[b] = breakaway_n / slippery.jnt_stiffness[b]
    return slippery


@pytest.mark.slow
def test_the_convergence_check_keeps_a_frictional_line_going_and_caps_it_with_a_warning(built):
    """Above breakaway the bearing slides and the warm start (the stuck linearisation) is off:
    the line runs until its cycle-to-cycle change has settled, more cycles than a stuck line; a
    cap below that stops it unsettled, says so in the record and warns, naming the line."""
    m = sliding_bearing(built("assembled", stinger="short"), breakaway_n=1e-3)
    free = stepped_sine(
        m, SteppedSine(f_min=8.0, f_max=8.0, df=1.0, level_n=2.0), input="shaker", outputs=OUTPUTS
    )
    stuck = stepped_sine(
        m, SteppedSine(f_min=8.0, f_max=8.0, df=1.0, level_n=0.005), input="shaker", outputs=OUTPUTS
    )
    assert free.converged[0] and stuck.converged[0]
    assert free.cycles[0] > stuck.cycles[0] == 1.5
    exc = SteppedSine(
        f_min=8.0, f_max=8.0, df=1.0, level_n=2.0, max_cycles=int(free.cycles[0] // 2)
    )
    with pytest.warns(
        UserWarning, match=r"1 of 1 lines did not settle to 0.001 within their cap .*: 8 Hz"
    ):
        capped = stepped_sine(m, exc, input="shaker", outputs=OUTPUTS)
    assert not capped.converged[0] and capped.cycles[0] == exc.max_cycles
    assert capped.remaining_change[0] > exc.tolerance


def test_multisine_matches_the_linearised_frf_with_unit_coherence(built):
    m = built("assembled", excitation="virtual", friction=False)
    exc = Multisine(f_min=1.0, f_max=60.0, resolution_hz=0.5, level_n=0.05, seed=1)
    record = {}
    # 8 settle periods (16 s): the lightly damped steer mode (8.85 Hz, damping ratio 0.015) must
    # die out before two periods can agree to the coherence's 1e-9.
    H, coh = multisine(
        m,
        exc,
        input="hub:z",
        outputs=OUTPUTS,
        quantity="accelerance",
        settle_periods=8,
        record=record,
    )
    # The record keeps the two measured periods, stamped from the start of the run.
    n = exc.period(m.opt.timestep).size
    assert record["response"].shape == (2 * n, 2) and record["time_s"][0] == 8 * n * m.opt.timestep
    np.testing.assert_allclose(
        record["qpos_time_s"], record["time_s"] + m.opt.timestep, rtol=0, atol=1e-9
    )
    L = rig.linear_frf(
        m, inputs=["hub:z"], outputs=OUTPUTS, frequency_hz=H.frequency_hz, quantity="accelerance"
    )
    ratio = H.H / L.H
    assert np.abs(np.abs(ratio) - 1).max() < 0.005
    assert np.degrees(np.abs(np.angle(ratio))).max() < 0.5
    assert coh.min() > 1 - 1e-9  # no noise


@pytest.mark.slow
def test_multisine_realisations_average_to_the_best_linear_approximation(built):
    """Two random-phase realisations run side by side: on a linear car each is the FRF, so their
    average equals the single run's and coherence stays 1; on the frictional car driven hard
    enough to slide part of each period (a stiff bearing breaking away at 0.05 N), the realisations differ (the distortion depends on the phases) and the
    coherence of their average falls below 1. Bit for bit repeatable on any thread count."""
    exc = Multisine(f_min=2.0, f_max=40.0, resolution_hz=1.0, level_n=0.05, seed=1)
    smooth = built("assembled", excitation="virtual", friction=False)
    one, _ = multisine(
        smooth, exc, input="hub:z", outputs=OUTPUTS, settle_periods=8, measure_periods=1
    )
    two, coh = multisine(
        smooth,
        exc,
        input="hub:z",
        outputs=OUTPUTS,
        settle_periods=8,
        measure_periods=1,
        realizations=2,
    )
    assert np.abs(two.H - one.H).max() < 1e-3 * np.abs(one.H).max()
    assert coh.min() > 1 - 1e-6
    # A stiff presliding spring that breaks away at 0.05 N: stuck, the plate is held; sliding, free.
    rough = sliding_bearing(
        built("assembled", excitation="virtual"), breakaway_n=0.05, stiffness_n_per_m=1e4
    )
    hard = Multisine(f_min=2.0, f_max=40.0, resolution_hz=1.0, level_n=0.5, seed=1)
    a, coh_a = multisine(
        rough,
        hard,
        input="hub:z",
        outputs=OUTPUTS,
        settle_periods=2,
        measure_periods=1,
        realizations=2,
        nthread=2,
    )
    b, coh_b = multisine(
        rough,
        hard,
        input="hub:z",
        outputs=OUTPUTS,
        settle_periods=2,
        measure_periods=1,
        realizations=2,
        nthread=1,
    )
    np.testing.assert_array_equal(a.H, b.H)
    np.testing.assert_array_equal(coh_a, coh_b)
    gentle = Multisine(f_min=2.0, f_max=40.0, resolution_hz=1.0, level_n=0.002, seed=1)
    _, coh_gentle = multisine(
        rough,
        gentle,
        input="hub:z",
        outputs=OUTPUTS,
        settle_periods=2,
        measure_periods=1,
        realizations=2,
    )
    assert (
        coh_a.min() < 0.99 < 0.998 < coh_gentle.min()
    )  # the drop comes with the level: sliding, not the transient
    with pytest.raises(rig.ConfigError, match="realizations"):
        multisine(smooth, exc, input="hub:z", outputs=OUTPUTS, realizations=0)


def test_sweep_and_burst_random_match_the_linearised_frf(built):
    """Transient tests on the friction-free car: a burst-random frame and a sweep record with its
    silent tail both contain the whole response, so the rectangular transform is leakage free."""
    m = built("assembled", excitation="virtual", friction=False)
    burst = BurstRandom(f_min=2.0, f_max=60.0, frame_s=4.0, n_frames=6, level_n=0.05, seed=3)
    sweep = Sweep(f_min=2.0, f_max=60.0, duration_s=8.0, level_n=0.05)
    results = {}
    for exc, tol in ((burst, 0.02), (sweep, 0.005)):
        H1, H2, coh = results[exc] = transient(
            m, exc, input="hub:z", outputs=OUTPUTS, quantity="accelerance"
        )
        L = rig.linear_frf(
            m,
            inputs=["hub:z"],
            outputs=OUTPUTS,
            frequency_hz=H1.frequency_hz,
            quantity="accelerance",
        )
        assert H1.frequency_hz[0] >= 2.0 and H1.frequency_hz[-1] <= 60.0
        for H in (H1, H2):
            assert np.abs(H.H / L.H - 1).max() < tol, type(exc).__name__
        assert coh.min() > 0.999
    record = {}
    again = transient(
        m, burst, input="hub:z", outputs=OUTPUTS, quantity="accelerance", record=record
    )[0]
    np.testing.assert_array_equal(again.H, results[burst][0].H)
    # The kept record is the signal the FRF came from; poses are stamped one step after the sensors.
    np.testing.assert_allclose(
        record["qpos_time_s"], record["time_s"] + m.opt.timestep, rtol=0, atol=1e-9
    )
    assert np.abs(record["qpos"][0] - rig.settled_data(m).qpos).max() < 1e-6
    assert record["force_n"].shape == (burst.n_frames * 16000,) and record["response"].shape == (
        16000 * 6,
        2,
    )
    np.testing.assert_array_equal(record["force_n"], burst.signal(m.opt.timestep))


def test_a_record_that_ends_before_the_response_dies_out_warns(built):
    m = built("assembled", excitation="virtual", friction=False)
    sweep = Sweep(
        f_min=2.0, f_max=28.0, duration_s=4.0, level_n=0.05
    )  # ends by the lightly damped 27 Hz spin mode
    with pytest.warns(
        UserWarning,
        match=r"not died out at the end of each record.*lengthen the tail \(tail_s; rig run --tail-s\)",
    ):
        transient(m, sweep, input="hub:z", outputs=OUTPUTS, tail_s=0.0)
    short = BurstRandom(
        f_min=2.0, f_max=60.0, frame_s=0.25, n_frames=2, level_n=0.05, burst_fraction=0.9
    )
    with pytest.warns(
        UserWarning,
        match=r"not died out at the end of each frame.*lengthen the frames \(BurstRandom.frame_s; rig run.s frame is 1/--df: a smaller --df\)",
    ):
        transient(m, short, input="hub:z", outputs=OUTPUTS)


def test_response_noise_lowers_burst_random_coherence_and_biases_h2_up(built):
    """Noise on the response only: H1 stays unbiased, H2 = H1/coherence is biased up, and the
    coherence drops below one where the response is small."""
    m = built("assembled", excitation="virtual", friction=False)
    burst = BurstRandom(f_min=2.0, f_max=60.0, frame_s=4.0, n_frames=6, level_n=0.05, seed=3)
    noise = SensorNoise(response_rms=2e-6, force_rms_n=0.0, seed=5)
    H1, H2, coh = transient(
        m, burst, input="hub:z", outputs=OUTPUTS, quantity="receptance", noise=noise
    )
    assert coh.min() < 0.99
    np.testing.assert_allclose(np.abs(H2.H[:, :, 0]), np.abs(H1.H[:, :, 0]) / coh, rtol=1e-9)
    assert (np.abs(H2.H) >= np.abs(H1.H) * (1 - 1e-12)).all()


def test_shaker_driven_stepped_sine_divides_by_the_load_cell(built):
    """Through the wire, response per load-cell force from the time runs equals the linearised
    measured FRF (the shaker and wire drop out of both the same way); both are per upward force
    on the hub (the wire's tension pulls down), labelled hub:z."""
    from rig.measure.linear import measured_frf

    m = built("assembled", excitation="wire", friction=False)
    exc = SteppedSine(f_min=5.0, f_max=55.0, df=10.0, level_n=0.2)
    H = stepped_sine(
        m, exc, input="shaker", outputs=["unsprung:z", "sprung:z"], quantity="accelerance"
    ).frf
    assert H.inputs == ("hub:z",)
    L = measured_frf(m, outputs=["unsprung:z", "sprung:z"], frequency_hz=exc.frequency_hz)
    ratio = H.H / L.H
    assert np.abs(np.abs(ratio) - 1).max() < 2e-3
    assert np.degrees(np.abs(np.angle(ratio))).max() < 0.1


def test_noise_is_seeded_and_divergence_is_named(built):
    from rig.errors import DivergenceError

    m = built("assembled", excitation="virtual", friction=False)
    exc = SteppedSine(f_min=10.0, f_max=30.0, df=10.0, level_n=0.05, measure_cycles=10)
    noise = SensorNoise(force_rms_n=0.005, response_rms=1e-7, seed=4)
    a = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, noise=noise).frf
    b = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, noise=noise).frf
    clean = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS).frf
    np.testing.assert_array_equal(a.H, b.H)
    assert np.abs(a.H - clean.H).max() > 0
    unstable = m.__copy__()
    unstable.opt.timestep = 0.05  # far past the stability limit
    import pytest

    with pytest.raises(DivergenceError) as info, pytest.warns(UserWarning, match="growing mode"):
        stepped_sine(
            unstable,
            SteppedSine(f_min=1.0, f_max=2.0, df=1.0, level_n=0.05),
            input="hub:z",
            outputs=OUTPUTS,
            warm_start=False,
            label="assembled",
        )
    assert re.fullmatch(
        r"assembled: diverged on the [12] Hz line at t = \d+\.\d{4} s \(step \d+\)", str(info.value)
    )


def test_interrupted_stepped_sine_resumes_without_redoing_lines(tmp_path, monkeypatch, built):
    """An interrupt (here in the third line's rollout) keeps the finished lines in the checkpoint;
    the resumed test runs only the rest and gives the uninterrupted FRF, last cycles and
    diagnostics bit for bit."""
    import mujoco.rollout

    m = built("assembled", excitation="virtual", friction=False)
    exc = SteppedSine(f_min=10.0, f_max=40.0, df=5.0, level_n=0.05, measure_cycles=2)
    fresh = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, nthread=1)
    path = tmp_path / "run.h5"
    real = mujoco.rollout.rollout
    calls, interrupt = [], [True]

    def interrupted(model, data, initial, control, **kw):
        if np.any(control):  # a line's rollout (not the undriven background)
            calls.append(control.shape[1])
            if len(calls) == 3 and interrupt and interrupt.pop():
                raise KeyboardInterrupt
        return real(model, data, initial, control, **kw)

    monkeypatch.setattr(mujoco.rollout, "rollout", interrupted)
    with pytest.raises(KeyboardInterrupt):
        stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, checkpoint=path, nthread=1)
    finished = (
        len(calls) - 1
    )  # the lines whose rollouts completed (one rollout each: they settle in their first chunk)
    assert finished == 2
    calls.clear()
    resumed = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, checkpoint=path, nthread=1)
    assert len(calls) == exc.frequency_hz.size - finished  # the finished lines are not redone
    np.testing.assert_array_equal(resumed.frf.H, fresh.frf.H)
    assert (
        set(resumed.last_cycles) == set(fresh.last_cycles) == {float(f) for f in exc.frequency_hz}
    )
    for f, (force, y) in fresh.last_cycles.items():
        np.testing.assert_array_equal(resumed.last_cycles[f][0], force)
        np.testing.assert_array_equal(resumed.last_cycles[f][1], y)
    for key in ("cycles", "cycle_change", "remaining_change", "converged", "coherence"):
        np.testing.assert_array_equal(resumed.diagnostics[key], fresh.diagnostics[key])


def test_a_failing_line_stops_the_line_beside_it_at_its_next_chunk(monkeypatch, built):
    """When one line fails, the line running beside it stops between chunks instead of running
    on to its cap (here about ten chunks away: no line can meet a tolerance of 1e-300)."""
    import threading

    import mujoco.rollout

    m = built("assembled", excitation="virtual", friction=False)
    exc = SteppedSine(f_min=10.0, f_max=12.0, df=1.0, level_n=0.05, tolerance=1e-300, max_cycles=40)
    real = mujoco.rollout.rollout
    lock = threading.Lock()
    calls, after_failure = [0], [None]

    def failing(model, data, initial, control, **kw):
        if np.any(control):
            with lock:
                calls[0] += 1
                if calls[0] == 3:
                    after_failure[0] = 0
                    raise RuntimeError("a line broke")
                if after_failure[0] is not None:
                    after_failure[0] += 1
        return real(model, data, initial, control, **kw)

    monkeypatch.setattr(mujoco.rollout, "rollout", failing)
    with pytest.raises(RuntimeError, match="a line broke"):
        stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS, nthread=2)
    assert after_failure[0] <= 2  # the chunk in flight, at most one more before the stop is seen


def test_stepped_sine_keeps_each_lines_last_cycle(built):
    """The record holds one whole measured cycle per line: the commanded force at the test
    level, and responses whose one-cycle fit reproduces the line's FRF."""
    from rig.measure.estimation import sine_fit

    m = built("assembled", excitation="virtual", friction=False)
    exc = SteppedSine(f_min=10.0, f_max=40.0, df=30.0, level_n=0.05)
    record = stepped_sine(m, exc, input="hub:z", outputs=OUTPUTS)
    H = record.frf
    dt = record.timestep_s
    assert list(record.outputs) == OUTPUTS and set(record.last_cycles) == {10.0, 40.0}
    for k, f in enumerate(exc.frequency_hz):
        force, y = record.last_cycles[float(f)]
        assert abs(force.shape[0] - 1 / (f * dt)) <= 1 and y.shape == (force.shape[0], 2)
        assert np.abs(force).max() == pytest.approx(0.05, rel=1e-3)
        one = sine_fit(y, dt, f) / sine_fit(force, dt, f)
        np.testing.assert_allclose(one, H.H[k, :, 0], rtol=1e-9)


def test_a_slack_wire_stops_the_test_naming_the_line_and_the_level(built):
    """The wire only pulls: driven past its pretension it goes slack, the load cell reads
    nothing useful, and the test stops with a message naming the line, the level and the
    pretension; the multisine checks the same. A gentle level runs."""
    m = built("assembled", excitation="wire", friction=False)
    with pytest.raises(
        rig.errors.InvalidTestError,
        match=r"assembled: the wire went slack on the 45 Hz line at 20 N, t = .* pretension",
    ):
        stepped_sine(
            m,
            SteppedSine(f_min=45.0, f_max=45.0, df=1.0, level_n=20.0, control="open_loop"),
            input="shaker",
            outputs=["hub:z"],
            label="assembled",
        )
    with pytest.raises(  # force control: the wire's swing is the level, refused beforehand
        rig.errors.InvalidTestError,
        match=r"assembled: the wire would go slack on the 45 Hz line at --level 20 N: its tension "
        r"would swing by 20.00 N",
    ):
        stepped_sine(
            m,
            SteppedSine(f_min=45.0, f_max=45.0, df=1.0, level_n=20.0),
            input="shaker",
            outputs=["hub:z"],
            label="assembled",
        )
    with pytest.raises(
        rig.errors.InvalidTestError,
        match=r"multisine: the wire went slack on the multisine realisation 0 at 20 N",
    ):
        multisine(
            m,
            Multisine(f_min=30.0, f_max=60.0, resolution_hz=2.0, level_n=20.0),
            input="shaker",
            outputs=["hub:z"],
            settle_periods=1,
            measure_periods=1,
        )
    stepped_sine(
        m,
        SteppedSine(f_min=45.0, f_max=45.0, df=1.0, level_n=0.2),
        input="shaker",
        outputs=["hub:z"],
    )


def test_a_shaker_past_its_rating_or_stroke_stops_the_test_naming_the_line_and_the_level(built):
    """The VG-100 carries 445 N of sine force and +/-12.7 mm of stroke: a coil force above the
    rating stops the test before the armature moves; the bare plate driven hard at 0.5 Hz runs
    the armature out of its stroke. A level inside both runs."""
    car = built("assembled", stinger="short", friction=False)
    with pytest.raises(
        rig.errors.InvalidTestError,
        match=r"coil force reaches 500 N on the 2 Hz line at 500 N, .* 445 N rating",
    ):
        stepped_sine(
            car,
            SteppedSine(f_min=2.0, f_max=2.0, df=1.0, level_n=500.0, control="open_loop"),
            input="shaker",
            outputs=["hub:z"],
        )
    with pytest.raises(  # force control: refused before the first step, on its predicted drive
        rig.errors.InvalidTestError,
        match=r"holding 500 N at the load cell takes a coil force of (5[1-9]\d|[6-9]\d\d) N on "
        r"the 2 Hz line .* 445 N rating; lower the level to at most",
    ):
        stepped_sine(
            car,
            SteppedSine(f_min=2.0, f_max=2.0, df=1.0, level_n=500.0),
            input="shaker",
            outputs=["hub:z"],
        )
    with pytest.raises(
        rig.errors.InvalidTestError, match=r"multisine: the shaker's coil force reaches"
    ):
        multisine(
            car,
            Multisine(f_min=30.0, f_max=60.0, resolution_hz=2.0, level_n=400.0),
            input="shaker",
            outputs=["hub:z"],
            settle_periods=1,
            measure_periods=1,
        )
    bare = built("bare", friction=False)
    with pytest.raises(
        rig.errors.InvalidTestError,
        match=r"armature leaves its stroke on the 0.5 Hz line at 150 N, .* [+]/-12.7 mm",
    ):
        stepped_sine(
            bare,
            SteppedSine(f_min=0.5, f_max=0.5, df=1.0, level_n=150.0, control="open_loop"),
            input="shaker",
            outputs=["plate:z"],
        )
    stepped_sine(
        bare,
        SteppedSine(f_min=0.5, f_max=0.5, df=1.0, level_n=1.0, control="open_loop"),
        input="shaker",
        outputs=["plate:z"],
    )


def test_a_wire_the_hubs_swing_would_slacken_is_refused_with_a_level_that_passes(built):
    """Near 19 Hz the spring-supported suspension's hub swings so far sideways that the wire's
    geometry, not its tension alone, would slacken it: refused before the first step, saying
    so, with the largest level whose predicted cycle keeps the wire taut on every line, which
    the check then passes (from 20 N, a line other than the refused one binds there)."""
    import re

    from rig.measure.limits import check_predicted_limits

    m = built("suspension_only", support="spring")
    for level in (6.0, 20.0):
        with pytest.raises(rig.errors.InvalidTestError) as info:
            check_predicted_limits(m, SteppedSine(18.5, 20.0, 0.1, level), "suspension")
        message = str(info.value)
        assert "the hub's swing shortens it by its geometry too" in message
        allowed = float(re.search(r"lower the level to at most ([\d.]+) N", message).group(1))
        assert 1.0 < allowed < 6.0
        check_predicted_limits(m, SteppedSine(18.5, 20.0, 0.1, allowed), "suspension")
        with pytest.raises(rig.errors.InvalidTestError):
            check_predicted_limits(m, SteppedSine(18.5, 20.0, 0.1, 1.02 * allowed), "suspension")

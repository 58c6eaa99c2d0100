"""The quasi-linear twin (rig.measure.quasilinear): the stuck twin at a vanishing level, and what
the frictional rig's stepped sine measures at a level."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

from rig.errors import ConfigError, InvalidTestError
from rig.measure.excitation import SteppedSine
from rig.measure.linear import measured_frf
from rig.measure.quasilinear import lift_off_level_n, quasilinear_frf
from rig.measure.stepped_sine import stepped_sine

PHYSICAL = dict(stinger="short", dissipation="physical")
OUTPUTS = ["hub:z", "sprung:z"]


def test_at_a_vanishing_level_the_quasilinear_twin_is_the_stuck_twin(built):
    f = np.arange(2.0, 60.0, 0.5)
    twin = built("assembled", friction=False, **PHYSICAL)
    q = quasilinear_frf(twin, level_n=1e-6, frequency_hz=f, outputs=OUTPUTS)
    stuck = measured_frf(twin, outputs=OUTPUTS, frequency_hz=f)
    assert q.converged.all()
    np.testing.assert_allclose(q.frf.H, stuck.H, rtol=1e-6)
    assert list(q.frf.inputs) == ["hub:z"] and q.frf.quantity == "accelerance"


def test_friction_changes_the_quasilinear_twin_with_level(built):
    """At a level where the elements slide, the FRF leaves the stuck twin, and the amplitudes
    the harmonic balance settles on grow with the drive; the frictional rig and its twin give
    the same quasi-linear twin (both are stuck at rest)."""
    f = np.array([9.0, 20.0, 45.0])
    low, high = (
        quasilinear_frf(
            built("assembled", **PHYSICAL), level_n=level, frequency_hz=f, outputs=OUTPUTS
        )
        for level in (0.2, 5.0)
    )
    twin = quasilinear_frf(
        built("assembled", friction=False, **PHYSICAL), level_n=5.0, frequency_hz=f, outputs=OUTPUTS
    )
    np.testing.assert_allclose(twin.frf.H, high.frf.H, rtol=1e-4)
    assert low.converged.all() and high.converged.all()
    for name in ("bearing/iwan", "corner/seal_iwan"):
        assert np.all(high.amplitude_m[name] > 2 * low.amplitude_m[name])
    # the sprung mass rides on the sliding bearing and seal: its response moves most
    db = 20 * np.log10(np.abs(high.frf.H[:, 1, 0] / low.frf.H[:, 1, 0]))
    assert np.abs(db).max() > 3.0


def test_a_model_without_friction_is_its_own_quasilinear_twin(built):
    f = np.arange(20.0, 60.0, 1.0)
    m = built("tire_only", dissipation="physical")
    q = quasilinear_frf(m, level_n=0.5, frequency_hz=f, outputs=["hub:z"])
    lin = measured_frf(m, outputs=["hub:z"], frequency_hz=f)
    assert q.amplitude_m == {}
    np.testing.assert_allclose(q.frf.H, lin.H, rtol=1e-9)


def test_the_quasilinear_twin_refuses_a_level_that_is_no_force(built):
    m = built("assembled", **PHYSICAL)
    with pytest.raises(ConfigError, match="level_n"):
        quasilinear_frf(m, level_n=0.0, frequency_hz=[10.0], outputs=["hub:z"])


@pytest.mark.slow
def test_the_quasilinear_twin_is_what_the_frictional_stepped_sine_measures(built):
    """At a level where the bearing and the seal slide, the describing function predicts the
    time-domain stepped sine on the frictional rig within 1 dB and 5 degrees, where the stuck twin
    is off by far more."""
    level = 5.0
    m = built("assembled", **PHYSICAL)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # lines that reach their cap are fine for this check
        measured = stepped_sine(
            m,
            SteppedSine(8.0, 32.0, 8.0, level, control="open_loop"),  # coil drive, as modelled
            input="shaker",
            outputs=OUTPUTS,
            quantity="accelerance",
        ).frf
    f = measured.frequency_hz
    q = quasilinear_frf(m, level_n=level, frequency_hz=f, outputs=OUTPUTS)
    stuck = measured_frf(
        built("assembled", friction=False, **PHYSICAL), outputs=OUTPUTS, frequency_hz=f
    )
    ratio = q.frf.H[:, :, 0] / measured.H[:, :, 0]  # hub and sprung
    assert np.abs(20 * np.log10(np.abs(ratio))).max() < 1.0
    assert np.abs(np.degrees(np.angle(ratio))).max() < 5.0
    # the sprung mass rides on the sliding bearing and seal: stuck, the twin misses it by far
    off = np.abs(20 * np.log10(np.abs(stuck.H[:, 1, 0] / measured.H[:, 1, 0])))
    assert off.max() > 5.0


def test_the_road_force_swing_is_newtons_law_on_the_wheel(built):
    """On the tire alone the wheel (with its foam nodes) is the only mass between the load cell
    and the road, so the road force's swing is the load-cell force less the wheel's mass times
    its acceleration: |F (1 - m A)|, with A the measured accelerance, to within the wire's share.
    Counting the slack ramps, or leaving out the engaged ones, misses it by more. The foam's loss
    dashpot is made light here: the implicit integrator applies a tendon's damping at the step's
    end velocity while its rate sensor reads the start's, so the sensed road force is off by about
    omega dt of the dashpot's force (with the committed dashpot, 1.9 % at 60 Hz), which is the
    time step's, not the rows'."""
    f = np.array([10.0, 30.0, 47.0, 60.0])
    m = built("tire_only", dissipation="physical", tire_damping_scale=0.1)
    q = quasilinear_frf(m, level_n=0.5, frequency_hz=f, outputs=["hub:z"])
    wheel_kg = sum(m.body_mass[b] for b in range(m.nbody) if m.body(b).name.startswith("tire/"))
    newton = q.load_cell_n * np.abs(1 - wheel_kg * q.frf.H[:, 0, 0])
    np.testing.assert_allclose(q.road_swing_n, newton, rtol=0.01)


def test_a_level_past_the_lift_off_level_lifts_the_ringing_tire_and_the_stepped_sine_refuses_it(
    built,
):
    """`lift_off_level_n` is where the quasi-linear road force first swings past the static
    load; just below it the quasi-linear twin keeps the tire on every line, just above it the
    stepped sine refuses the line it lifts on before its first step, with the swing the
    quasi-linear twin gives there; force control has its own ceiling; a model without a tire has
    none; a tolerance that is no number is refused."""
    f = np.arange(30.0, 50.0, 0.25)
    m = built("assembled", **PHYSICAL)
    for control in ("open_loop", "force"):
        ceiling = lift_off_level_n(m, frequency_hz=f, rel_tol=0.005, control=control)
        assert ceiling is not None and 0.1 < ceiling < 20.0
        below, above = (
            quasilinear_frf(
                m, level_n=k * ceiling, frequency_hz=f, outputs=["hub:z"], control=control
            )
            for k in (0.99, 1.01)
        )
        assert not below.lifts_tire().any() and above.lifts_tire().any()
        np.testing.assert_allclose(above.road_swing_n.max(), above.road_static_n, rtol=0.02)
    line = int(np.argmax(above.road_swing_n))
    with pytest.raises(InvalidTestError, match="leave the road plate") as refused:
        stepped_sine(
            m,
            SteppedSine(f[line], f[line], 1.0, 1.01 * ceiling, control="force"),
            input="shaker",
            outputs=["hub:z"],
        )
    swing = float(re.search(r"swing by ([0-9.]+) N", str(refused.value)).group(1))
    assert swing == pytest.approx(above.road_swing_n[line], abs=0.1)
    bare = built("suspension_only", support="stinger", stinger="short", dissipation="physical")
    assert lift_off_level_n(bare, frequency_hz=f) is None
    with pytest.raises(ConfigError, match="rel_tol"):
        lift_off_level_n(m, frequency_hz=f, rel_tol=float("nan"))


def test_force_control_holds_the_load_cell_at_the_level_and_matches_the_stepped_sine(built):
    """Under force control each line's coil drive is solved so the load cell carries the level:
    its amplitude is the level on every line, and the coil drive is what the force-controlled
    time-domain stepped sine settles on (within 0.1 %), its hub FRF within 0.5 dB and 2 degrees.
    The sprung mass near the hump, where the bearing starts to slide, is where the first harmonic
    is weakest; there the open-loop twin at the level is several dB off and the force-controlled
    one at least three times closer."""
    level = 2.0
    m = built("assembled", **PHYSICAL)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        measured = stepped_sine(
            m,
            SteppedSine(8.0, 16.0, 2.0, level, control="force"),
            input="shaker",
            outputs=OUTPUTS,
            quantity="accelerance",
        )
    f = measured.frf.frequency_hz
    q = quasilinear_frf(m, level_n=level, frequency_hz=f, outputs=OUTPUTS, control="force")
    assert q.converged.all()
    np.testing.assert_allclose(q.load_cell_n, level, rtol=1e-4)
    np.testing.assert_allclose(q.coil_drive_n, measured.drive_n, rtol=1e-3)
    hub = q.frf.H[:, 0, 0] / measured.frf.H[:, 0, 0]
    assert np.abs(20 * np.log10(np.abs(hub))).max() < 0.5
    assert np.abs(np.degrees(np.angle(hub))).max() < 2.0
    open_loop = quasilinear_frf(m, level_n=level, frequency_hz=f, outputs=OUTPUTS)
    off_open, off_force = (
        np.abs(x.frf.H[:, 1, 0] / measured.frf.H[:, 1, 0] - 1) for x in (open_loop, q)
    )
    assert off_open.max() > 0.3  # several dB
    assert np.all(off_force[off_open > 0.1] < off_open[off_open > 0.1] / 3)
    with pytest.raises(ConfigError, match="control"):
        quasilinear_frf(m, level_n=level, frequency_hz=f, outputs=OUTPUTS, control="voltage")

"""The quasi-linear twin (rig.measure.quasilinear): the stuck twin at a vanishing level, and what
the frictional rig's stepped sine measures at a level."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from rig.errors import ConfigError
from rig.measure.excitation import SteppedSine
from rig.measure.linear import measured_frf
from rig.measure.quasilinear import quasilinear_frf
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

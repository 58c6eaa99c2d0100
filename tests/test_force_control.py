"""Force control of the stepped sine: the load cell holds the level on every line, the coil drive
corrected as a shaker controller corrects it, within what the hardware carries."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from rig.cli import main
from rig.errors import ExcitationError, InvalidTestError
from rig.io.store import read_frfs
from rig.measure.excitation import SteppedSine
from rig.measure.limits import drive_capacity_n, predicted_drive_n
from rig.measure.stepped_sine import stepped_sine


def test_a_linear_car_holds_the_level_on_its_predicted_drive(built):
    """Friction-free, the stuck linearisation's drive is the drive: every line meets the level
    without a correction, at a coil drive that differs from the level by tens of percent."""
    m = built("assembled", stinger="short", friction=False)
    exc = SteppedSine(5.0, 40.0, 5.0, 1.0)
    r = stepped_sine(m, exc, input="shaker", outputs=["hub:z"])
    np.testing.assert_allclose(r.force_n, 1.0, rtol=1e-3)
    np.testing.assert_allclose(r.drive_n, predicted_drive_n(m, exc), rtol=1e-8)
    assert np.all(np.isnan(r.drive_history_n[:, 1:]))  # no correction
    assert np.ptp(r.drive_n) > 0.3 and not r.drive_limited.any()
    open_loop = stepped_sine(
        m, SteppedSine(5.0, 40.0, 5.0, 1.0, control="open_loop"), input="shaker", outputs=["hub:z"]
    )
    assert np.abs(open_loop.force_n - 1.0).max() > 0.2  # the coil's level is not the force
    np.testing.assert_allclose(open_loop.drive_n, 1.0)
    # Per load-cell force, the FRF is the same either way: the car is linear.
    np.testing.assert_allclose(r.frf.H, open_loop.frf.H, rtol=1e-4)


@pytest.mark.slow
def test_rig_run_holds_one_newton_on_every_line_of_the_frictional_car(tmp_path):
    """The issue's line: at --level 1 the load-cell force is within 2 % of 1 N on every line,
    5-40 Hz, on the frictional car whose describing functions make the prediction inexact (the
    physical dissipation); the drive each line tried is stored. Open loop misses by far more."""
    common = "run assembled --option stinger=short --option dissipation=physical --excitation "
    common += "stepped-sine --f-min 5 --f-max 40 --df 2.5 --level 1"
    out, open_out = tmp_path / "force.h5", tmp_path / "open.h5"
    assert main(common.split() + ["--out", str(out)]) == 0
    assert main(common.split() + ["--open-loop", "--out", str(open_out)]) == 0
    (stored,) = read_frfs(out).values()
    d = stored.diagnostics
    assert d["force_n"].shape == (15,)
    assert np.abs(d["force_n"] - 1.0).max() <= 0.02
    assert d["drive_history_n"].shape == (15, SteppedSine(5, 40, 2.5, 1).max_corrections + 1)
    np.testing.assert_array_equal(d["drive_history_n"][:, 0] > 0, True)
    (loose,) = read_frfs(open_out).values()
    assert np.abs(loose.diagnostics["force_n"] - 1.0).max() > 0.1
    np.testing.assert_allclose(loose.diagnostics["drive_n"], 1.0)


def test_a_line_the_hardware_cannot_carry_is_refused_or_held(built):
    """The bare plate on its bearing, driven at 0.5 Hz: a newton through the load cell would
    take the armature decimetres. Refused before the first step by default, naming the limit;
    held at 90 % of what the stroke allows with at_limit="hold", flagged and warned about, the
    lines above it at the level."""
    m = built("bare", stinger="long", friction=False)
    with pytest.raises(InvalidTestError, match=r"0.5 Hz line.* lower the level to at most"):
        stepped_sine(m, SteppedSine(0.5, 3.0, 0.5, 1.0), input="shaker", outputs=["plate:z"])
    exc = SteppedSine(0.5, 3.0, 0.5, 1.0, at_limit="hold")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = stepped_sine(m, exc, input="shaker", outputs=["plate:z"])
    held = r.drive_limited
    assert held[0] and not held[-1]
    np.testing.assert_allclose(r.drive_n[held], 0.9 * drive_capacity_n(m, exc)[held], rtol=1e-12)
    assert np.all(r.force_n[held] < 1.0) and np.allclose(r.force_n[~held], 1.0, rtol=5e-3)
    assert any("held at the drive the shaker" in str(w.message) for w in caught)


@pytest.mark.parametrize(
    "config, options, output",
    [
        ("bare", {"stinger": "short"}, "plate:z"),
        ("suspension_only", {"support": "stinger"}, "hub:z"),
    ],
)
def test_a_stand_in_lines_held_drive_is_its_first_order_capacity(built, config, options, output):
    """The stand-in's stuck state and no wire: the predicted swings are linear in the drive, so
    every line's held drive is `HOLD_MARGIN` of its first-order capacity exactly. The check on
    the line's own steady state must not bisect a line whose binding swing is its room to
    round-off, which would hold the default studies' lines a fraction lower."""
    from rig.measure.limits import HOLD_MARGIN
    from rig.measure.stepped_sine import _Plan

    m = built(config, **options)
    exc = SteppedSine(0.5, 60.0, 0.1, 1.0, at_limit="hold")
    plan = _Plan(m, exc, "shaker", [output], warm_start=False, label=config)
    np.testing.assert_allclose(plan.cap, HOLD_MARGIN * drive_capacity_n(m, exc), rtol=1e-12)


def test_bad_control_settings_are_refused_by_name(capsys):
    with pytest.raises(ExcitationError, match="control must be one of force, open_loop"):
        SteppedSine(5.0, 10.0, 1.0, 1.0, control="closed")
    with pytest.raises(ExcitationError, match="at_limit must be one of refuse, hold"):
        SteppedSine(5.0, 10.0, 1.0, 1.0, at_limit="clip")
    with pytest.raises(ExcitationError, match="force_tolerance must be a positive number"):
        SteppedSine(5.0, 10.0, 1.0, 1.0, force_tolerance=0.0)
    argv = "run bare --excitation multisine --f-min 5 --f-max 10 --df 1 --open-loop --out x.h5"
    assert main(argv.split()) == 2
    assert "--open-loop is a stepped sine's" in capsys.readouterr().err

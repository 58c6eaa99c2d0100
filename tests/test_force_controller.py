"""The force controller's drive update (`rig.measure.control.next_drive`) and a held line of a
frictional rig that the stuck prediction cannot hold: the suspension alone on its stinger, whose
plate and seal slide at the stated level."""

import math
import warnings

import numpy as np
import pytest

from rig.measure.control import MAX_DRIVE_STEP, next_drive
from rig.measure.excitation import SteppedSine
from rig.measure.limits import HOLD_MARGIN, travel_room
from rig.measure.stepped_sine import stepped_sine
from rig.model.build import settled_data

#: A load-cell level past the suspension alone's jump at 3.6 Hz (physical dissipation).
PAST_THE_JUMP_N = 5.0


def test_a_linear_line_is_corrected_in_one_proportional_step():
    assert next_drive([(3.0, 1.5)], 2.0) == pytest.approx(4.0)
    assert next_drive([(3.0, 1.5)], 2.0, cap_n=3.5) == 3.5


def test_a_correction_changes_the_drive_by_at_most_its_step():
    assert next_drive([(7.0, 0.93)], 5.0) == pytest.approx(7.0 * MAX_DRIVE_STEP)
    assert next_drive([(7.0, 50.0)], 5.0) == pytest.approx(7.0 / MAX_DRIVE_STEP)


def test_a_jump_is_bracketed_and_the_drive_found_between_the_drives_tried():
    """7 N gave 0.93 N and 14 N gave 10.7 N (the force per drive jumped as the seal broke away):
    the proportional step from 14 N (6.5 N) leaves the bracket, the log-log secant stays in it."""
    tried = [(7.0, 0.93), (14.0, 10.73)]
    got = next_drive(tried, 5.0)
    assert 7.0 < got < 14.0
    slope = math.log(10.73 / 0.93) / math.log(2.0)
    assert got == pytest.approx(7.0 * (5.0 / 0.93) ** (1 / slope))


def test_the_measured_travel_stops_a_rise_but_never_lowers_the_drive():
    assert next_drive([(10.0, 1.0)], 5.0, room_scale=1.3) == pytest.approx(13.0)
    assert next_drive([(10.0, 1.0)], 5.0, room_scale=0.5) == 10.0
    assert next_drive([(10.0, 9.0)], 5.0, room_scale=0.5) == pytest.approx(10.0 * 5 / 9)
    with pytest.raises(ValueError, match="positive"):
        next_drive([(10.0, 0.0)], 5.0)


def test_the_sliding_suspension_alone_reaches_the_level_past_the_coils_jump(built):
    """Physical dissipation at 5 N: on the suspension alone's 3.6 Hz line the seal breaks away
    and the corner bounces on its coil, so the load cell's force per drive jumps (the
    proportional correction, from 7 to 38 N, took the armature out of its stroke); the
    controller's limited, bracketed steps find the level inside the stroke."""
    m = built("suspension_only", support="stinger", stinger="short", dissipation="physical")
    exc = SteppedSine(3.6, 3.6, 0.1, PAST_THE_JUMP_N, at_limit="hold")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = stepped_sine(m, exc, input="shaker", outputs=["hub:z"])
    room = travel_room(m, settled_data(m))["armature"]
    assert abs(r.force_n[0] / PAST_THE_JUMP_N - 1) <= exc.force_tolerance
    assert np.abs(r.frf.H[0, 0, 0]) * r.force_n[0] < HOLD_MARGIN * room
    steps = np.diff(np.log(r.drive_history_n[0][np.isfinite(r.drive_history_n[0])]))
    assert steps.size >= 2 and np.all(np.abs(steps) <= math.log(MAX_DRIVE_STEP) + 1e-12)


@pytest.mark.slow
def test_a_line_that_settles_slowly_is_still_corrected_to_its_level(built, monkeypatch):
    """The physical car, long stinger, 42 Hz, at a level its tire carries: a slow, lightly damped
    mode far from the line keeps it from settling within its cap, so it never reaches the point
    where a settled line is corrected. Started 10 % low, it is corrected halfway through instead
    of being measured off its level. The foam's loss is the seed model's 2 % here (a fifth of the
    committed), so the tire's mode near the line rings long enough to make the case."""
    from rig.measure import stepped_sine as ss

    predicted = ss._Plan._predicted_drive
    monkeypatch.setattr(ss._Plan, "_predicted_drive", lambda self, *a: 0.9 * predicted(self, *a))
    m = built("assembled", stinger="long", dissipation="physical", tire_damping_scale=0.2)
    exc = SteppedSine(42.0, 42.0, 0.1, 0.8, at_limit="hold")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = stepped_sine(m, exc, input="shaker", outputs=["hub:z", "sprung:z"], nthread=1)
    assert not r.converged[0]
    assert np.isfinite(r.drive_history_n[0]).sum() >= 2
    assert abs(r.force_n[0] / exc.level_n - 1) <= exc.force_tolerance


def test_a_line_trimmed_by_its_measured_travel_is_flagged_held(built):
    """`_corrected_drive` on a force cycle at half the level: the controller wants twice the
    drive; measured room for 1.3x gives 1.3x, flagged held; room within round-off of the drive
    itself is no correction at all (not six corrections of 1e-16), still flagged held; a cycle
    on the level is no correction and not held."""
    from rig.measure import stepped_sine as ss

    m = built("tire_only", tire="stock")
    exc = SteppedSine(20.0, 20.0, 0.1, 1.0, at_limit="hold")
    plan = ss._Plan(m, exc, "shaker", ["hub:z"], True, "probe")
    t = np.arange(round(1 / (20.0 * m.opt.timestep))) * m.opt.timestep
    drive = float(plan.drive[0])

    def cycle(amplitude):
        return amplitude * np.sin(2 * np.pi * 20.0 * t)

    corrected, held = plan._corrected_drive(drive, cycle(0.5), 0, "probe", [], 1.3)
    assert corrected == pytest.approx(1.3 * drive) and held
    corrected, held = plan._corrected_drive(drive, cycle(0.5), 0, "probe", [], 1 + 1e-15)
    assert corrected is None and held
    assert plan._corrected_drive(drive, cycle(1.0), 0, "probe", [], 1.3) == (None, False)

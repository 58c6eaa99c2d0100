"""The physical dissipation (``dissipation="physical"``) at the stated level: the seed's heavily
damped first vertical mode with one bearing, from friction, changing with level, and gone with
two bearings (seed §5.3.1, Figs 76 and 86). Quasi-linear (`rig.measure.quasilinear`), at coil
drives: near 9 Hz the load cell reads within a fifth of the coil's force."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from rig.checks import linear_modes
from rig.energy import line_budgets
from rig.measure.labels import input_weights
from rig.measure.linear import linearize_at_rest
from rig.measure.quasilinear import (
    friction_loops,
    line_response,
    quasilinear_frf,
    quasilinear_modes,
)
from rig.model.bearing import BEARING_IWAN
from rig.model.build import settled_data
from rig.model.friction import iwan_in, tendon_jacobian
from rig.seed import FIRST_VERTICAL_HZ
from rig.study.measure import STATED_LEVEL_N

LINES_HZ = np.arange(5.0, 13.001, 0.1)
LEVEL_BAND_HZ = (6.0, 12.0)


@pytest.fixture(scope="module")
def cars(built):
    return {
        b: built("assembled", stinger="short", bearings=b, dissipation="physical") for b in (1, 2)
    }


def sprung_and_hub(m, level_n):
    q = quasilinear_frf(m, level_n=level_n, frequency_hz=LINES_HZ, outputs=["hub:z", "sprung:z"])
    assert q.converged.all()
    return q


def hump_hz(q) -> float:
    sprung = np.abs(q.frf.response("sprung:z", q.frf.inputs[0]))
    return float(LINES_HZ[np.argmax(sprung)])


def test_one_bearing_the_first_vertical_mode_is_heavily_damped_by_friction(cars):
    m = cars[1]
    line = hump_hz(sprung_and_hub(m, STATED_LEVEL_N))
    assert line == pytest.approx(FIRST_VERTICAL_HZ, rel=0.15)
    modes = quasilinear_modes(m, level_n=STATED_LEVEL_N, frequency_hz=line)
    slide = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")]
    first = modes.most_moving(slide, 5.0, 13.0)
    assert first is not None
    assert modes.frequency_hz[first] == pytest.approx(FIRST_VERTICAL_HZ, rel=0.15)
    assert modes.damping_ratio[first] > 0.1  # heavily damped
    budget = line_budgets(m, level_n=STATED_LEVEL_N, frequency_hz=[line])[0]
    assert budget.hysteresis_share >= 0.5
    # the plate slides: its bearing moves beyond its presliding distance
    assert modes.amplitude_m["bearing/iwan"] > iwan_in(m, BEARING_IWAN).presliding_m


def test_one_bearing_the_level_changes_the_car_in_6_12_hz(cars):
    gentle, firm = (sprung_and_hub(cars[1], level) for level in (0.2, 2.0))
    band = (LINES_HZ >= LEVEL_BAND_HZ[0]) & (LINES_HZ <= LEVEL_BAND_HZ[1])
    change = np.abs(20 * np.log10(np.abs(firm.frf.H[band, :, 0] / gentle.frf.H[band, :, 0])))
    assert change.max(axis=0).min() >= 1.0  # hub and sprung both


def test_two_bearings_hold_the_plate_and_the_first_mode_is_gone(cars):
    one, two = (sprung_and_hub(cars[b], STATED_LEVEL_N) for b in (1, 2))
    presliding = iwan_in(cars[2], BEARING_IWAN).presliding_m
    assert two.amplitude_m["bearing/iwan"].max() < presliding  # stuck, on every line

    def sprung_max(q):
        return np.abs(q.frf.response("sprung:z", q.frf.inputs[0])).max()

    assert 20 * np.log10(sprung_max(one) / sprung_max(two)) > 20.0


def test_the_quasilinear_modes_at_a_vanishing_level_are_the_stuck_twins(cars, built):
    m = cars[1]
    twin = built("assembled", stinger="short", dissipation="physical", friction=False)
    stuck = [(f, z) for f, z, _ in linear_modes(twin) if 3.0 < f < 60.0]
    assert stuck
    modes = quasilinear_modes(m, level_n=1e-9, frequency_hz=10.0)
    # two linearisations (the twin's, the frictional rig's stuck one) by finite differences of
    # their own steps: they agree to about 1e-6
    for f, z in stuck:
        k = np.argmin(np.abs(modes.frequency_hz - f))
        assert modes.frequency_hz[k] == pytest.approx(f, rel=1e-5)
        assert modes.damping_ratio[k] == pytest.approx(z, rel=1e-3, abs=1e-6)


def test_a_held_line_keeps_the_sliding_plate_inside_the_stroke(built):
    """The bare plate slides on its bearing: held at the hardware's limit, a low line's largest
    drive keeps the armature inside its stroke on the quasi-linear response, where the stuck
    linearisation (the plate held by its presliding spring) would allow far more."""
    from rig.measure.excitation import SteppedSine
    from rig.measure.limits import HOLD_MARGIN, drive_capacity_n
    from rig.measure.stepped_sine import _Plan
    from rig.model.fixtures import SHAKER_STROKE_PEAK_M

    m = built("bare", dissipation="physical")
    excitation = SteppedSine(0.5, 2.0, 0.5, STATED_LEVEL_N, at_limit="hold")
    plan = _Plan(m, excitation, "shaker", ["plate:z"], warm_start=False, label="bare")
    stuck = HOLD_MARGIN * drive_capacity_n(m, excitation)
    assert np.all(plan.cap < 0.5 * stuck)  # sliding: the stuck limit overstates the capacity
    loops = friction_loops(m, settled_data(m))
    arm = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "shaker/armature")]
    ss = linearize_at_rest(m)
    # at the cap itself, the largest drive the controller may raise a line to
    for f, cap in zip(excitation.frequency_hz, plan.cap):
        swing = abs(plan._line_response(ss, loops, f, cap)[arm])
        assert swing <= HOLD_MARGIN * SHAKER_STROKE_PEAK_M * (1 + 1e-6)


def test_most_moving_picks_the_mode_in_the_band_that_moves_the_dof_most():
    from rig.measure.quasilinear import QuasiLinearModes

    shapes = np.array([[1.0, 0.1, 0.9, 1.0], [0.0, 1.0, 0.1, 0.0]])  # dof 0's share: 1, .1, .99, 1
    modes = QuasiLinearModes(np.array([4.0, 8.0, 9.0, 20.0]), np.zeros(4), shapes, {})
    assert modes.most_moving(0, 5.0, 13.0) == 2
    assert modes.most_moving(1, 5.0, 13.0) == 1
    assert modes.most_moving(0, 30.0, 40.0) is None


@pytest.mark.slow
def test_the_wire_stays_taut_at_the_stated_level_on_the_spring_supported_suspension(built):
    """The wire's tension is the load-cell force, so its pretension must exceed the stated
    level. Near 19.3 Hz the spring-supported suspension's hub swings so far (the bracket rocking
    on its soft mount) that the wire's geometry shortens it by more than its stretch, which its
    first-order row does not see: those lines are held at the largest drive whose predicted
    cycle keeps the wire taut (within the margin), and run."""
    from rig.measure.excitation import SteppedSine
    from rig.measure.limits import HOLD_MARGIN, drive_capacity_n, travel_room, wire_shortening_m
    from rig.measure.stepped_sine import _Plan, stepped_sine
    from rig.model.fixtures import WIRE_PRETENSION_N

    assert WIRE_PRETENSION_N > STATED_LEVEL_N
    m = built("suspension_only", support="spring", dissipation="physical")
    excitation = SteppedSine(19.1, 19.5, 0.2, STATED_LEVEL_N, at_limit="hold")
    d0 = settled_data(m)
    room = HOLD_MARGIN * travel_room(m, d0)["wire"]
    ss, loops = linearize_at_rest(m, d0), friction_loops(m, d0)
    wire = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, "wire")
    row = tendon_jacobian(m, d0, wire)
    # the geometry: first order for a small swing (24 phases of the cycle resolve its extreme
    # to about 1 %); at the 7 N coil drive that holds 3 N at the load cell on the 19.5 Hz line,
    # several times more
    x = line_response(ss, loops, ss.B @ input_weights(m, d0, "shaker"), 19.5, -7.0j)[0][: m.nv]
    assert wire_shortening_m(m, d0, 1e-3 * x) == pytest.approx(1e-3 * abs(row @ x), rel=0.02)
    assert wire_shortening_m(m, d0, x) > 3.0 * abs(row @ x)
    # held: the largest drive whose cycle fits, below the first-order capacity
    plan = _Plan(m, excitation, "shaker", ["hub:z"], warm_start=False, label="s")
    first_order = HOLD_MARGIN * drive_capacity_n(m, excitation)
    held = plan.cap < 0.99 * first_order
    assert held.sum() >= 2
    for f, cap in zip(excitation.frequency_hz[held], plan.cap[held]):
        at = (
            wire_shortening_m(m, d0, plan._line_response(ss, loops, f, g)[: m.nv])
            for g in (cap, 1.01 * cap)
        )
        assert next(at) <= room < next(at)
    with pytest.warns(UserWarning, match="held at the drive the shaker and the stinger or wire"):
        result = stepped_sine(
            m, excitation, input="shaker", outputs=["hub:z"], label="suspension_spring_support"
        )
    forces = np.array([np.abs(force).max() for force, _ in result.last_cycles.values()])
    assert np.all((forces > 0.5) & (forces < STATED_LEVEL_N))

"""The real-parts twin of `experiments/investigations/real_parts.py` and the two spec edits it is
made with (`rig.model.variants`): each edit builds the freedom or the part it says, and the
investigation's Done-when check reads a known case as it should."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from studies import load_study

import rig
from rig.errors import ConfigError
from rig.model.arm_sections import section_joint_stiffness
from rig.model.variants import (
    rod_lateral_stiffness_n_per_m,
    single_bearing_turning_on_its_rail,
    steel_stinger_of_diameter,
    stinger_length_m,
)
from rig.study.analysis import PHASE_PAIRS


def test_the_turning_bearing_turns_about_its_rail_and_has_no_tilt():
    """The plate's new hinge turns it about the front rail (rig.xml's ``rail_front``, the
    single bearing's): its axis is the rail's, a point on the rail stays put however far the
    plate turns, a point off it moves round it; the tilt is gone."""
    m = rig.build("assembled", friction=False, spec_edit=single_bearing_turning_on_its_rail())
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "plate_pitch") == -1
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("settled").id)
    mujoco.mj_forward(m, d)
    rail = m.geom("rail_front").id
    rail_point, rail_axis = d.geom_xpos[rail].copy(), d.geom_xmat[rail].reshape(3, 3)[:, 2]
    yaw = m.joint("plate_yaw").id
    assert abs(abs(d.xaxis[yaw] @ rail_axis) - 1) < 1e-12
    offset = d.xanchor[yaw] - rail_point
    assert np.linalg.norm(offset - (offset @ rail_axis) * rail_axis) < 1e-9
    plate = m.body("bearing_plate").id
    on_rail = rail_point
    off_rail = on_rail + np.array([0.0, 0.2, 0.0])
    # The two points fixed in the plate (its frame), then where the turn takes them.
    local = [d.xmat[plate].reshape(3, 3).T @ (p - d.xpos[plate]) for p in (on_rail, off_rail)]

    def world():
        return [d.xpos[plate] + d.xmat[plate].reshape(3, 3) @ q for q in local]

    before = world()
    d.qpos[m.jnt_qposadr[m.joint("plate_yaw").id]] += 0.05
    mujoco.mj_forward(m, d)
    after = world()
    assert np.linalg.norm(after[0] - before[0]) < 1e-9
    # 0.2 m from the rail, 0.05 rad moves a point 10 mm, round the rail (no vertical motion).
    moved = after[1] - before[1]
    assert np.linalg.norm(moved) == pytest.approx(0.2 * 2 * np.sin(0.025), rel=1e-9)
    assert abs(moved[2]) < 1e-12


def test_the_turning_bearing_is_refused_with_two_bearings():
    with pytest.raises(ConfigError, match="one bearing"):
        rig.build("assembled", bearings=2, spec_edit=single_bearing_turning_on_its_rail())


def test_a_thinner_steel_stinger_is_the_same_rod_thinner():
    """Both lateral springs at 12 E I / L^3 of the new diameter, their dashpots scaled alike; the
    axial spring (the load cell's path) unchanged; a plastic stinger or a bad size refused."""
    committed = rig.build("assembled", stinger="long", friction=False)
    thin = rig.build(
        "assembled",
        stinger="long",
        friction=False,
        spec_edit=steel_stinger_of_diameter("long", 0.001),
    )
    k = rod_lateral_stiffness_n_per_m(stinger_length_m("long"), 0.001)
    for name in ("stinger_x", "stinger_y"):
        a, b = committed.tendon(name).id, thin.tendon(name).id
        assert thin.tendon_stiffness[b] == pytest.approx(k)
        assert thin.tendon_damping[b] / thin.tendon_stiffness[b] == pytest.approx(
            committed.tendon_damping[a] / committed.tendon_stiffness[a]
        )
    s = committed.tendon("stinger").id
    assert thin.tendon_stiffness[s] == committed.tendon_stiffness[s]
    with pytest.raises(ConfigError, match="not steel"):
        steel_stinger_of_diameter("plastic", 0.001)
    with pytest.raises(ConfigError, match="not the short one"):
        rig.build(
            "assembled", stinger="plastic", spec_edit=steel_stinger_of_diameter("short", 1e-3)
        )
    with pytest.raises(ConfigError, match="positive"):
        rod_lateral_stiffness_n_per_m(0.09, 0.0)


def test_the_real_parts_twin_has_section_arms_and_stiff_stand_ins():
    rp = load_study("investigations/real_parts.py")
    base = rig.build("assembled", friction=False, dissipation="physical")
    m, _ = rp.real_parts("short", 1, "tilts", tie_rod_n_per_m=17e3, tread_x_factor=2.0)
    for family, k in section_joint_stiffness().items():
        assert m.jnt_stiffness[m.joint(family).id] == pytest.approx(k)
    for joint in ("plate_pitch", "corner/bracket_pitch"):
        j = base.joint(joint).id
        assert m.jnt_stiffness[j] == pytest.approx(rp.RIG_FACTOR * base.jnt_stiffness[j])
    assert m.tendon_stiffness[m.tendon("corner/tierod").id] == pytest.approx(17e3)
    for side in ("left", "right"):
        t = base.tendon(f"tire/tread_x_{side}").id
        assert m.tendon_stiffness[t] == pytest.approx(2.0 * base.tendon_stiffness[t])
    turning, _ = rp.real_parts("short", 1, "turns")
    assert mujoco.mj_name2id(turning, mujoco.mjtObj.mjOBJ_JOINT, "plate_yaw") >= 0
    with pytest.raises(ConfigError, match="reading"):
        rp.real_parts("short", 1, "wobbles")


def test_the_done_when_check_reads_a_known_case():
    """Three corner-owned band modes on every configuration, 1.5 % apart across the stingers,
    and the hub triplet on the short and plastic stingers: the modes listed, the spread 1.5 %,
    not met (the long stinger's hub shows two peaks); a stinger with two corner-owned modes
    leaves no spread."""
    rp = load_study("investigations/real_parts.py")

    def case(scale, peaks):
        modes = [
            {"frequency_hz": f * scale, "corner": c}
            for f, c in ((8.0, 0.9), (13.5, 0.6), (14.7, 0.7), (16.5, 0.55), (18.0, 0.2))
        ]
        return {"modes": modes, "hub_peaks_hz": peaks}

    cases = {
        "short_stinger": case(1.0, [13.6, 14.6, 16.4]),
        "long_stinger": case(1.01, [13.6, 16.4]),
        "plastic_stinger": case(0.995, [9.0, 13.6, 14.6, 16.4]),
        "two_bearings": case(1.0, []),
    }
    out = rp.done_when(cases)
    assert out["corner_owned_modes_hz"]["short_stinger"] == [13.5, 14.7, 16.5]
    assert out["triplet_met"] == {
        "short_stinger": True,
        "long_stinger": False,
        "plastic_stinger": True,  # 9.0 Hz is outside the band
        "two_bearings": False,
    }
    assert out["stinger_spread"] == pytest.approx(1.01 / 0.995 - 1, abs=1e-4)
    assert not out["met"]
    cases["long_stinger"]["hub_peaks_hz"] = [13.6, 14.6, 16.4]
    assert rp.done_when(cases)["met"]
    cases["plastic_stinger"]["modes"][2]["corner"] = 0.4
    two = rp.done_when(cases)
    assert two["corner_owned_modes_hz"]["plastic_stinger"] == [13.4325, 16.4175]
    assert two["stinger_spread"] is None and not two["met"]


def test_a_parts_mode_is_the_one_it_holds_most_or_the_lowest_it_leads():
    rp = load_study("investigations/real_parts.py")
    rows = [
        {"frequency_hz": 8.0, "parts": {"tie rod": 0.5, "ball joints": 0.25}},
        {"frequency_hz": 20.0, "parts": {"ball joints": 0.6, "tie rod": 0.3}},
        {"frequency_hz": 30.0, "parts": {"ball joints": 0.9}},
    ]
    assert rp.owned_mode(rows, "tie rod")["frequency_hz"] == 8.0
    assert rp.owned_mode(rows, "ball joints")["frequency_hz"] == 30.0
    assert rp.owned_mode(rows, "ball joints", lowest=True)["frequency_hz"] == 20.0
    assert rp.owned_mode(rows, "tire tread") is None


def test_caster_moves_the_upper_joint_back_and_turns_the_kingpin_along_the_joint_line():
    """The built car's kingpin runs through both ball joints at the caster asked (the side
    view), its inclination (the front view) unchanged, and the upper joint's springs still
    centred on it; a caster out of range is refused."""
    from rig.model.build import build_spec
    from rig.model.variants import caster_deg, with_caster

    spec, _ = build_spec("assembled")
    before = caster_deg(spec)
    with_caster(12.0)(spec)
    assert caster_deg(spec) == pytest.approx(12.0)
    assert before == pytest.approx(3.52, abs=0.01)  # corner.xml's hardpoints
    m = rig.build("assembled", friction=False, spec_edit=with_caster(12.0))
    base = rig.build("assembled", friction=False)
    axis = m.jnt_axis[m.joint("corner/kingpin").id]
    lower, upper = m.site("corner/lbj").pos, m.site("corner/ubj").pos
    line = (upper - lower) / np.linalg.norm(upper - lower)
    assert np.allclose(axis, line, atol=1e-12)
    assert np.degrees(np.arctan2(-line[0], line[2])) == pytest.approx(12.0)
    b_line = base.site("corner/ubj").pos - base.site("corner/lbj").pos
    assert axis[1] / axis[2] == pytest.approx(b_line[1] / b_line[2])  # inclination kept
    for name in ("corner/ubj_upright_xp", "corner/ubj_upright_zn", "corner/acc_uca_hub"):
        shift = m.site(name).pos - base.site(name).pos
        assert np.allclose(shift, m.site("corner/ubj").pos - base.site("corner/ubj").pos)
    with pytest.raises(ConfigError, match="caster"):
        with_caster(45.0)


def test_the_triplet_miss_is_zero_at_the_triplet_and_charges_each_missing_peak():
    rp = load_study("investigations/real_parts.py")
    assert rp.triplet_miss([9.0, 13.5, 14.7, 16.5, 21.0]) == 0.0  # outside the band ignored
    assert rp.triplet_miss([13.5, 14.0, 14.7, 16.5]) == 0.0  # the best three of four
    assert rp.triplet_miss([13.5, 16.5]) == pytest.approx(rp.MISSING_PEAK_COST)
    assert rp.triplet_miss([]) == pytest.approx(3 * rp.MISSING_PEAK_COST)
    # Two peaks near one target: one takes it, the other the next (each target one peak).
    expected_two = (13.6 / 14.7 - 1) ** 2 + rp.MISSING_PEAK_COST
    assert rp.triplet_miss([13.5, 13.6]) == pytest.approx(expected_two)
    # in order: 14.7 against 13.5, 14.85 against 14.7
    expected = (14.7 / 13.5 - 1) ** 2 + (14.85 / 14.7 - 1) ** 2
    assert rp.triplet_miss([14.85, 14.7, 16.5]) == pytest.approx(expected)


def test_the_stiff_spring_prediction_is_nothing_when_the_spring_is_not_changed(monkeypatch):
    """The stiff-spring row compares the car with the stiff coil against the car: with the
    "stiff" rate set to the committed one the change is nil in every band; with the seed's
    stiff spring it is not."""
    rp = load_study("investigations/real_parts.py")
    stock = rig.build("assembled", friction=False)
    t = stock.tendon("corner/coilover").id
    monkeypatch.setattr(rp, "STIFF_SPRING_N_PER_M", float(stock.tendon_stiffness[t]))
    pred = rp.predictions(lambda **o: rp.real_parts("short", 1, "tilts", **o))
    assert max(pred["stiff_spring_max_db_change"].values()) < 1e-6
    assert set(pred["arm_phase"]) == set(PHASE_PAIRS)
    monkeypatch.setattr(rp, "STIFF_SPRING_N_PER_M", 1538.0)
    pred = rp.predictions(lambda **o: rp.real_parts("short", 1, "tilts", **o))
    assert max(pred["stiff_spring_max_db_change"].values()) > 0.1


def test_a_hump_at_the_bands_edge_is_no_hump():
    rp = load_study("investigations/real_parts.py")
    f = np.linspace(5.0, 13.0, 9)
    assert rp._hump_hz(f, np.array([1, 2, 5, 3, 2, 1, 1, 1, 1.0])) == 7.0
    assert rp._hump_hz(f, np.arange(9.0)) is None  # still rising at 13 Hz
    assert rp._hump_hz(f, np.arange(9.0)[::-1]) is None

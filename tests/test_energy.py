"""Energy and damping budgets per element (rig.energy)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from rig.energy import (
    PARTS,
    SIDES,
    element_matrices,
    kinetic_energy_by_body,
    line_budgets,
    mode_energies,
    part_of,
)
from rig.errors import ConfigError
from rig.model.build import settled_data

K_JOINT, K_TENDON, C_JOINT, C_TENDON, MASS = 3000.0, 1000.0, 0.6, 1.8, 2.0


def _oscillator() -> mujoco.MjModel:
    """A mass on a slide held by a joint spring and dashpot and a fixed tendon's spring and
    dashpot, in parallel."""
    return mujoco.MjModel.from_xml_string(
        f"""<mujoco><option gravity="0 0 0"/><worldbody><body>
        <joint name="slide" type="slide" axis="0 0 1" stiffness="{K_JOINT}" damping="{C_JOINT}"/>
        <geom type="sphere" size=".01" mass="{MASS}"/></body></worldbody>
        <tendon><fixed name="link" stiffness="{K_TENDON}" damping="{C_TENDON}">
        <joint joint="slide" coef="1"/></fixed></tendon></mujoco>"""
    )


def test_a_mode_keeps_and_loses_its_energy_in_proportion_to_its_elements():
    m = _oscillator()
    (mode,) = mode_energies(m, mujoco.MjData(m))
    k, c = K_JOINT + K_TENDON, C_JOINT + C_TENDON
    assert mode.frequency_hz == pytest.approx(
        math.sqrt(k / MASS - (c / (2 * MASS)) ** 2)
        / (2 * math.pi)
        / math.sqrt(1 - (c / (2 * math.sqrt(k * MASS))) ** 2),
        rel=1e-6,
    )
    assert mode.damping_ratio == pytest.approx(c / (2 * math.sqrt(k * MASS)), rel=1e-6)
    assert mode.strain_by_element["slide:spring"] == pytest.approx(K_JOINT / k, rel=1e-6)
    assert mode.strain_by_element["link:spring"] == pytest.approx(K_TENDON / k, rel=1e-6)
    assert mode.loss_by_element["slide:damper"] == pytest.approx(C_JOINT / c, rel=1e-6)
    assert mode.loss_by_element["link:damper"] == pytest.approx(C_TENDON / c, rel=1e-6)
    assert sum(mode.loss_by_part.values()) == pytest.approx(1.0)
    assert abs(mode.loss_by_part.get("other", 0.0)) < 1e-9


def test_a_frictional_models_elements_are_its_twins_and_a_tiny_yield_is_refused(built):
    opts = dict(stinger="short", dissipation="physical")
    m, twin = built("assembled", **opts), built("assembled", friction=False, **opts)
    qpos = settled_data(twin).qpos
    ours, theirs = element_matrices(m, qpos), element_matrices(twin, qpos)
    assert ours.keys() == theirs.keys()
    for name in ours:
        np.testing.assert_allclose(
            ours[name][0], theirs[name][0], atol=1e-6 * np.abs(theirs[name][0]).max() + 1e-9
        )
    tiny = mujoco.MjModel.from_xml_string(
        """<mujoco><worldbody><body><joint name="j" type="slide" stiffness="10" springyield="1e-7"/>
        <geom size=".01" mass="1"/></body></worldbody></mujoco>"""
    )
    with pytest.raises(ConfigError, match="yields"):
        element_matrices(tiny, np.zeros(1))


def _chain(k: float, mass: float) -> mujoco.MjModel:
    """Ground - a corner spring - a mass - a stinger spring - a mass, along z (absolute
    coordinates: each slide joint on the world, the second spring a tendon between them)."""
    return mujoco.MjModel.from_xml_string(
        f"""<mujoco><option gravity="0 0 0"/><worldbody>
        <body><joint name="corner/lca_bend" type="slide" axis="0 0 1" stiffness="{k}"/>
        <geom type="sphere" size=".01" mass="{mass}"/></body>
        <body><joint name="free_end" type="slide" axis="0 0 1"/>
        <geom type="sphere" size=".01" mass="{mass}"/></body></worldbody>
        <tendon><fixed name="stinger_z" stiffness="{k}">
        <joint joint="free_end" coef="1"/><joint joint="corner/lca_bend" coef="-1"/></fixed>
        </tendon></mujoco>"""
    )


def test_a_chains_strain_energy_splits_between_corner_and_rig_as_its_closed_form_says():
    """Equal masses on equal springs in a chain: the modes are at omega^2 = (3 -/+ sqrt 5)/2 k/m
    with the free end moving the golden ratio (1 + sqrt 5)/2 times the middle in the first,
    and -1 over it in the second; the corner spring holds x1^2 / (x1^2 + (x2 - x1)^2)."""
    k, mass = 4000.0, 0.5
    low, high = mode_energies(_chain(k, mass), mujoco.MjData(_chain(k, mass)))
    golden = (1 + math.sqrt(5)) / 2
    for mode, sign, ratio in ((low, -1, golden), (high, 1, 1 - golden)):
        omega2 = (3 + sign * math.sqrt(5)) / 2 * k / mass
        assert mode.frequency_hz == pytest.approx(math.sqrt(omega2) / (2 * math.pi), rel=1e-6)
        corner = 1 / (1 + (ratio - 1) ** 2)
        sides = mode.strain_by_side()
        assert sides["corner"] == pytest.approx(corner, rel=1e-6)
        assert sides["rig"] == pytest.approx(1 - corner, rel=1e-6)
        assert sides["tire"] == 0.0 and abs(sides["other"]) < 1e-9
    assert low.strain_by_side()["corner"] == pytest.approx(0.7236, abs=1e-4)
    # The kinetic energy splits as the shape's squares: x1^2 / (x1^2 + x2^2) in the first body.
    for mode, ratio in ((low, golden), (high, 1 - golden)):
        assert mode.kinetic_by_body["body 1"] == pytest.approx(1 / (1 + ratio**2), rel=1e-6)
        assert mode.kinetic_by_body["body 2"] == pytest.approx(ratio**2 / (1 + ratio**2), rel=1e-6)
    # The report row carries the same split, rounded as reports print it.
    row, corner_low = low.row(largest=1), low.strain_by_side()["corner"]
    assert row["corner"] == pytest.approx(corner_low, abs=5e-4)
    assert row["rig"] == pytest.approx(1 - corner_low, abs=5e-4) and row["tire"] == 0.0
    assert row["frequency_hz"] == pytest.approx(low.frequency_hz, abs=5e-4)
    assert len(row["largest"]) == 1


def test_the_bodies_kinetic_energies_add_up_to_the_mass_matrixs():
    """A tilted hinge carrying a body with products of inertia, and a slide on it carrying
    another: for any velocity the bodies' kinetic energies sum to ``v^H M v / 2`` with MuJoCo's
    own mass matrix, rotations included (the inertia turned from its principal frame)."""
    m = mujoco.MjModel.from_xml_string(
        """<mujoco><option gravity="0 0 0"/><worldbody>
        <body name="arm" pos="0 0 0.1" euler="10 20 30">
          <joint type="hinge" axis="0.3 0.4 0.87"/>
          <inertial pos="0.05 0.01 0" mass="0.4" fullinertia="0.004 0.003 0.002 0.0005 -0.0003 0.0002"/>
          <body name="slider" pos="0.1 0 0">
            <joint type="slide" axis="0 0.6 0.8"/>
            <inertial pos="0.02 0 0.01" mass="0.2" fullinertia="0.001 0.002 0.0015 0.0002 0 -0.0001"/>
          </body>
        </body></worldbody></mujoco>"""
    )
    d = mujoco.MjData(m)
    d.qpos[:] = [0.4, 0.01]
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    for v in (np.array([1.0, 0.0]), np.array([0.3, -2.0]), np.array([1.0 + 0.5j, 0.2 - 1.0j])):
        by_body = kinetic_energy_by_body(m, d, v)
        assert set(by_body) == {"arm", "slider"}
        assert sum(by_body.values()) == pytest.approx(0.5 * np.real(v.conj() @ M @ v), rel=1e-9)
    assert set(kinetic_energy_by_body(m, d, v, skip=("slid",))) == {"arm"}


def test_every_part_is_on_one_side():
    placed = [p for parts in SIDES.values() for p in parts]
    assert sorted(placed) == sorted(PARTS)


def test_the_rigs_elements_fall_in_their_parts():
    assert part_of("bearing:spring") == part_of("bearing/iwan_3:spring") == "bearing friction"
    assert (
        part_of("corner/seal_iwan_0:spring") == part_of("corner/seal_node:damper") == "shock seal"
    )
    assert part_of("tire/maxwell_left:spring") == part_of("tire/foam_right:damper") == "tire foam"
    assert part_of("corner/lca_bend:spring") == "arms"
    assert part_of("stinger_x:spring") == "stinger"


def test_the_stand_ins_first_vertical_mode_loses_its_energy_in_dashpots(built):
    """The budget of what issue 28 measured: the stand-in twin's 9 Hz mode (driven through the
    load cell) loses nearly all of its energy in the stuck seal's and the tire's dashpots, and
    the seal holds most of its strain energy; the bearing's share is small."""
    m = built("assembled", friction=False, stinger="short")
    modes = mode_energies(m, settled_data(m), f_min_hz=8.0, f_max_hz=10.0, driven=True)
    (first,) = modes
    assert first.damping_ratio > 0.25
    assert first.loss("shock seal", "tire foam") > 0.85
    assert first.loss("bearing friction") < 0.1
    assert first.strain("shock seal") > 0.5


def test_a_lines_friction_loss_is_what_the_time_domain_dissipates(built):
    """The budget's hysteresis (each Iwan element at its describing function on the quasi-linear
    steady state) against the frictional rig driven at the same line for 3 s: the energy its
    yielding tendons dissipate over the last cycle (the loop integral of their forces over their
    lengths) and their first-harmonic amplitude. The describing function keeps the first
    harmonic only, which the loop's corners are not: 20 % on the loss, 5 % on the amplitude."""
    from rig.measure.estimation import sine_fit
    from rig.measure.labels import actuator
    from rig.model.friction import iwan_prefixes, iwan_tendons

    m = built("assembled", stinger="short", dissipation="physical")
    level, f = 5.0, 20.0
    (budget,) = line_budgets(m, level_n=level, frequency_hz=[f])
    d = settled_data(m)
    shaker = actuator(m, "shaker", "shaker")
    w, dt = 2 * math.pi * f, m.opt.timestep
    n = int(round(1 / (f * dt)))
    groups = {p.rstrip("_"): iwan_tendons(m, p) for p in iwan_prefixes(m)}
    lengths, forces = [], []
    for _ in range(60 * n):
        d.ctrl[shaker] = level * math.sin(w * d.time)
        mujoco.mj_step(m, d)
        lengths.append(np.array(d.ten_length))
        forces.append(-m.tendon_stiffness * (lengths[-1] - d.plastic[m.tendon_plasticadr]))
    L, F = np.array(lengths[-n - 1 :]), np.array(forces[-n - 1 :])
    for name, tendons in groups.items():
        dissipated = -np.sum(
            0.5 * (F[1:, tendons] + F[:-1, tendons]) * np.diff(L[:, tendons], axis=0)
        )
        expected = budget.loss_per_cycle_j * budget.loss_by_element[f"{name}:hysteresis"]
        assert dissipated == pytest.approx(expected, rel=0.2), name
        amplitude = abs(sine_fit(L[:-1, tendons[:1]], dt, f)[0])
        assert amplitude == pytest.approx(budget.friction_amplitude_m[name], rel=0.05), name


@pytest.mark.slow
def test_the_dissipation_investigation_budgets_both_models(tmp_path):
    """`experiments/investigations/dissipation.py` runs and reports, for each model and bearing
    count, the stuck modes and the lines at each level with shares that sum to one; the
    stand-in's level changes nothing (its bearing holds), the physical model's does with one
    bearing (with two, held, it hardly does: not asserted); the lift-off ceilings, the tilt scan, the 10-20 Hz modes at level, issue 28's first two
    Done-when lines and its lightly damped modes at the stated level."""
    import json

    from studies import run_study

    from rig.seed import FIRST_VERTICAL_HZ, TIRE_ALONE_HZ
    from rig.study.measure import STATED_LEVEL_N

    assert run_study("investigations/dissipation.py", ["--out", tmp_path]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("stand_in/bearings_1", "physical/bearings_1", "physical/bearings_2"):
        entry = summary[key]
        assert entry["modes"] and len(entry["levels"]) >= 3
    assert summary["stand_in/bearings_1"]["level_change_6_12_hz_db"]["hub"] < 1e-3
    assert max(summary["physical/bearings_1"]["level_change_6_12_hz_db"].values()) > 1.0
    # the ringing tire carries the stated level, and lifts off below the stand-in's lossy one
    lift = summary["lift_off"]
    for tire in ("stock", "soft"):
        physical, stand_in = (lift[f"{d}/{tire}"]["load_cell_n"] for d in ("physical", "stand_in"))
        assert physical is not None and stand_in is not None
        assert STATED_LEVEL_N < physical < stand_in
    # below the ceiling, a softer single-bearing tilt lowers the physical model's first hump
    # at every level, and the level moves it far less than the tilt does
    scan = summary["first_hump_by_tilt"]
    assert not any(e["lifts_tire"] for e in scan.values())
    humps = {
        level: [scan[f"tilt_x{k:g}/{level}_n"]["first_hump_hz"] for k in (1.0, 0.5, 0.25)]
        for level in ("0.2", "0.5")
    }
    for h in humps.values():
        assert h == sorted(h, reverse=True) and h[0] - h[-1] > 1.0
    assert max(abs(a - b) for a, b in zip(*humps.values())) < 0.5
    # the 10-20 Hz modes: at a gentle level two bearings hold the plate, so friction takes no
    # part in their loss; at the stated level, with one, friction takes a large part of the loss
    # of at least one of them
    band = summary["band_modes"]
    stated = f"{STATED_LEVEL_N:g}_n"
    assert band[f"bearings_2/{stated}"] and band[f"bearings_1/{stated}"]
    assert all(e["hysteresis_share"] < 0.05 for e in band["bearings_2/0.2_n"])
    assert max(e["hysteresis_share"] for e in band[f"bearings_1/{stated}"]) > 0.3
    # issue 28's Done-when, lines 1 and 2, at the stated level
    done = summary["done_when"]
    one, two = done["bearings_1"], done["bearings_2"]
    assert one["all_lines_converged"] and not one["lifts_tire"]
    assert one["first_mode"]["frequency_hz"] == pytest.approx(FIRST_VERTICAL_HZ, rel=0.15)
    assert one["first_mode"]["hysteresis_share"] >= 0.5
    assert max(one["level_change_6_12_hz_db"].values()) >= 1.0
    assert two["bearing_amplitude_over_presliding"]["first_band_max"] < 1.0  # stuck
    assert done["sprung_5_13_hz_drop_with_two_bearings_db"] > 20.0  # the ~9 Hz peak gone
    assert one["first_over_dominant_damping"] >= 2.0
    for tire, e in done["tires_alone"].items():
        assert e["peak_hz"] == pytest.approx(TIRE_ALONE_HZ[tire], rel=0.03)
        assert e["over_valley_db"] > 15.0
    # a seal that breaks away harder (and is stiffer stuck) shows more of the band at the hub at
    # the stated level, with one bearing three peaks, but then the first vertical mode is no
    # longer near the seed's 9 Hz; every such test valid (tire on the road, every line settled)
    seal = summary["band_peaks_by_seal_breakaway"]
    one_bearing = [v for k, v in seal.items() if k.endswith("/bearings_1")]

    def band_count(e):
        return sum(10.0 <= x <= 20.0 for x in e["hub_peaks_hz"])

    committed = seal[f"{seal['committed_n']:g}_n/bearings_1"]
    assert max(band_count(e) for e in one_bearing) >= 3 > band_count(committed)
    for e in one_bearing:
        assert not e["lifts_tire"] and e["unconverged_lines"] == 0
        if band_count(e) >= 3:
            assert abs(e["first_mode"]["frequency_hz"] / FIRST_VERTICAL_HZ - 1) > 0.1
    # issue 28: every lightly damped mode below 60 Hz at the stated level, each settled on its
    # line, is near a peak the seed reports or one its hub and sprung accelerometers could not
    # see; the suspension alone has no plate peak near 1.5 Hz, on lines that all settled
    light = summary["light_modes_at_level"]
    for bearings in (1, 2):
        e = light[f"bearings_{bearings}"]
        assert e["light_modes"] and e["unexplained"] == []
        assert e["not_on_their_line"] == [] and e["lines_without_steady_state_hz"] == []
    for e in light["suspension_alone_plate_peaks"].values():
        assert e["band_lines_settled"] and e["peaks_hz"] == []
    assert (tmp_path / "report.md").exists()


def test_a_stiffer_element_moves_the_chains_modes_as_the_closed_form_says():
    """Raising the corner spring of `_chain` by 20 % (its rest force held) moves each mode to
    the closed form's frequency for k1 = 1.2 k, and the first-order estimate (half the strain
    share times the stiffening) is close to it."""
    from rig.sensitivity import stiffened, stiffness_sensitivities

    k, mass = 4000.0, 0.5
    m = _chain(k, mass)
    d = mujoco.MjData(m)
    shifts = stiffness_sensitivities(m, d, f_min_hz=1.0, f_max_hz=100.0, driven=False)
    k1 = 1.2 * k
    # det([[k1 + k - w m, -k], [-k, k - w m]]) = 0
    trace, det = (k1 + 2 * k) / mass, k1 * k / mass**2
    roots = sorted(((trace - s * math.sqrt(trace**2 - 4 * det)) / 2) for s in (1, -1))
    for shift, w2, sign in zip(shifts, roots, (-1, 1), strict=True):
        w0 = (3 + sign * math.sqrt(5)) / 2 * k / mass
        assert shift.shift_by_family["corner/lca_bend"] == pytest.approx(
            math.sqrt(w2 / w0) - 1, rel=1e-4
        )
        assert shift.estimate_by_family["corner/lca_bend"] == pytest.approx(
            shift.shift_by_family["corner/lca_bend"], rel=0.15
        )
    assert shifts[0].owner() == "corner/lca_bend" and shifts[1].owner() == "stinger_z"
    d.qpos[:] = [0.01, 0.02]  # d's lengths left stale: a linearisation's leftovers are
    stiff = stiffened(m, d, "stinger_z", 1.2)
    mujoco.mj_forward(m, d)
    d2 = mujoco.MjData(stiff)
    d2.qpos[:] = d.qpos
    mujoco.mj_forward(stiff, d2)
    np.testing.assert_allclose(d2.qfrc_passive, d.qfrc_passive, rtol=1e-12, atol=1e-12)
    with pytest.raises(ConfigError, match="no spring"):
        stiffened(m, d, "wire", 1.2)


def test_a_softened_element_keeps_its_loss_factor_only_when_asked():
    """``keep_loss`` scales a joint's and a tendon's dashpot with its spring, so the loss factor
    c omega / k stays; without it the dashpot stays and the softer element loses more."""
    from rig.sensitivity import stiffened

    m = mujoco.MjModel.from_xml_string(
        """<mujoco><option gravity="0 0 0"/><worldbody>
        <body><joint name="corner/lca_twist" type="hinge" stiffness="10" damping="0.02"/>
        <geom size=".01" mass="0.1"/></body>
        <body><joint name="free_end" type="slide"/><geom size=".01" mass="0.1"/></body>
        </worldbody><tendon><fixed name="corner/tierod" stiffness="3000" damping="2">
        <joint joint="free_end" coef="1"/></fixed></tendon></mujoco>"""
    )
    d = mujoco.MjData(m)
    for family, kind in (("corner/lca_twist", "joint"), ("corner/tierod", "tendon")):
        kept = stiffened(m, d, family, 0.25, keep_loss=True)
        plain = stiffened(m, d, family, 0.25)
        if kind == "joint":
            j = m.joint(family).id
            k, c = m.jnt_stiffness[j], m.dof_damping[m.jnt_dofadr[j]]
            got = [(x.jnt_stiffness[j], x.dof_damping[x.jnt_dofadr[j]]) for x in (kept, plain)]
        else:
            t = m.tendon(family).id
            k, c = m.tendon_stiffness[t], m.tendon_damping[t]
            got = [(x.tendon_stiffness[t], x.tendon_damping[t]) for x in (kept, plain)]
        (k_kept, c_kept), (k_plain, c_plain) = got
        assert k_kept == k_plain == pytest.approx(0.25 * k)
        assert c_kept / k_kept == pytest.approx(c / k)
        assert c_plain == pytest.approx(c)

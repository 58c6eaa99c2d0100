"""The corner-compliance what-if of `experiments/investigations/corner_triplet.py`: its stinger
formula gives the stinger files' own numbers, and its spec edit builds the variant it describes."""

from __future__ import annotations

import numpy as np
import pytest
from studies import load_study

import rig
from fbs.peaks import find_peaks
from rig.model.arm_sections import section_joint_stiffness
from rig.model.variants import STEEL_STINGERS, rod_lateral_stiffness_n_per_m, stinger_length_m


def test_the_stinger_formula_gives_the_2_mm_rods_of_the_stinger_files():
    """12 E I / L^3 of a 2 mm steel rod is the lateral stiffness the committed short and long
    stingers carry, so the 1 mm variant is the same rod thinner."""
    for stinger in STEEL_STINGERS:
        m = rig.build("assembled", stinger=stinger, friction=False)
        committed = m.tendon_stiffness[m.tendon("stinger_x").id]
        length = stinger_length_m(stinger)
        assert rod_lateral_stiffness_n_per_m(length, 0.002) == pytest.approx(committed, rel=1e-4)
        # Stiffness goes as the fourth power of the diameter.
        thin = rod_lateral_stiffness_n_per_m(length, 0.001)
        assert thin == pytest.approx(committed / 16, rel=1e-4)


@pytest.mark.parametrize("stinger", ["short", "plastic"])
def test_the_variant_has_the_bushes_the_narrow_patch_and_the_thin_steel_stinger(stinger):
    """The edited car carries each hinge pin's give as a slide joint with its spring and its lugs'
    opposite give as turns about the pin's middle (the upper arm's yaw in series with its in-plane
    bend), the foam's radial springs at the searched half spacing, a thin stinger only where the
    stinger is steel, and the arms at their sections (times the factor of those the search
    scales); it settles at a pose near the unedited car's."""
    ct = load_study("investigations/corner_triplet.py")
    p = dict(ct.SEARCHED)
    m, d = ct.variant(p, stinger=stinger)
    for name in ct.BUSHES:
        j = m.joint(f"corner/{name}")
        assert int(j.type[0]) == 2  # slide
        assert j.id >= 0 and m.jnt_stiffness[j.id] == pytest.approx(p[name])
    # The lugs' opposite give turns the arm about the pin's middle: k a^2 with a the half spacing
    # of corner.xml's front and back pivot sites.
    for name, (arm, give, _) in ct.LUG_TURNS.items():
        j = m.joint(f"corner/{name}")
        assert int(j.type[0]) == 3  # hinge
        front = m.site(f"corner/{arm}_pivot_front").pos
        back = m.site(f"corner/{arm}_pivot_back").pos
        half = float(np.linalg.norm(front - back)) / 2
        assert m.jnt_stiffness[j.id] == pytest.approx(p[give] * half**2, rel=0.01)
    for side, sign in (("left", 1), ("right", -1)):
        assert m.site(f"tire/axle_{side}").pos[1] == pytest.approx(
            sign * p["radial_half_spacing_m"]
        )
        assert m.site(f"tire/below_{side}").pos[1] == pytest.approx(
            sign * p["radial_half_spacing_m"]
        )
    k_lat = m.tendon_stiffness[m.tendon("stinger_x").id]
    committed = rig.build("assembled", stinger=stinger, friction=False, dissipation="physical")
    if stinger == "short":
        assert k_lat == pytest.approx(
            rod_lateral_stiffness_n_per_m(stinger_length_m("short"), ct.STINGER_DIAMETER_M)
        )
    else:
        assert k_lat == pytest.approx(committed.tendon_stiffness[committed.tendon("stinger_x").id])
    for family, k in section_joint_stiffness().items():
        joint = family.removeprefix("corner/")
        searched = p[f"{joint}_factor"] if joint in ct.SCALED_ARM_JOINTS else 1.0
        expected = k * searched
        j, jc = m.joint(family).id, committed.joint(family).id
        committed_s = committed.dof_damping[committed.jnt_dofadr[jc]] / committed.jnt_stiffness[jc]
        damping_s = committed_s  # each arm joint keeps the committed joint's loss factor
        if joint == "uca_bend_inplane":  # in series with the upper lugs' yaw about z
            yaw = ct.uca_lug_yaw_stiffness(p)
            damping_s = (committed_s * yaw + ct.BUSH_DAMPING_S * expected) / (expected + yaw)
            expected = expected * yaw / (expected + yaw)
        assert m.jnt_stiffness[j] == pytest.approx(expected)
        assert m.dof_damping[m.jnt_dofadr[j]] / m.jnt_stiffness[j] == pytest.approx(damping_s)
    # The pins carry the corner's static load with a give under the limit the search holds every
    # point to, and the lower float's give is its slide's own deflection.
    assert ct.pin_give_m(m, d, p) < ct.PIN_GIVE_LIMIT_M
    j = m.joint("corner/lca_bush_float").id
    adr = m.jnt_qposadr[j]
    assert ct.pin_give_m(m, d, p) >= abs(d.qpos[adr] - m.qpos_spring[adr]) > 0


def test_the_pin_give_sees_a_pin_too_soft_to_carry_the_corner():
    """With the lower lugs' give across the pin a hundred times softer, the arm pitches on its
    pin under the corner's load: the give reads several millimetres, over the limit, though the
    hub's height hardly moves (the coil-over's free length holds it)."""
    ct = load_study("investigations/corner_triplet.py")
    p = dict(ct.SEARCHED)
    stiff, d_stiff = ct.variant(p)
    soft_p = p | {"lca_bush_vertical": p["lca_bush_vertical"] / 100}
    soft, d_soft = ct.variant(soft_p)
    assert ct.pin_give_m(soft, d_soft, soft_p) > 3 * ct.PIN_GIVE_LIMIT_M
    hub = soft.sensor("tire/pos:hub").adr[0] + 2
    assert abs(d_soft.sensordata[hub] - d_stiff.sensordata[hub]) < 0.1 * ct.PIN_GIVE_LIMIT_M


def test_the_suspension_alone_variant_has_the_bushes_and_no_tire():
    """The suspension alone (for the anti-resonance prediction) takes the same corner edits;
    it has no tire to narrow or tread to scale, and its short stinger is the thin one."""
    ct = load_study("investigations/corner_triplet.py")
    p = dict(ct.SEARCHED)
    m, _ = ct.variant(p, config="suspension_only", support="stinger")
    for name in ct.BUSHES:
        assert m.jnt_stiffness[m.joint(f"corner/{name}").id] == pytest.approx(p[name])
    assert not any(m.tendon(t).name.startswith("tire/") for t in range(m.ntendon))
    k_lat = m.tendon_stiffness[m.tendon("stinger_x").id]
    assert k_lat == pytest.approx(
        rod_lateral_stiffness_n_per_m(stinger_length_m("short"), ct.STINGER_DIAMETER_M)
    )


def test_at_a_level_the_variants_friction_still_acts():
    """The variant's stiffened elements keep the physical dissipation's friction exact: at a
    vanishing level the quasi-linear twin measures the stuck variant's own peaks (the bearing
    not softened), and at 2 N, the bearing sliding, other peaks."""
    ct = load_study("investigations/corner_triplet.py")
    p = dict(ct.SEARCHED)
    peaks = ct.at_levels(p, levels_n=(1e-4, 2.0), stingers=("short",))
    m, d = ct.variant(p, soften_bearing=False)
    h = ct.measured_frf(m, outputs=["hub:z"], frequency_hz=ct.LEVEL_HZ, data=d).H[:, 0, 0]
    stuck = find_peaks(ct.LEVEL_HZ, np.abs(h), min_prominence_db=ct.PROMINENCE_DB)
    # at_levels rounds to the millihertz.
    assert peaks["short_0.0001_n"] == pytest.approx([x.frequency_hz for x in stuck], abs=5e-4)
    assert peaks["short_2_n"] != peaks["short_0.0001_n"]


def test_the_twin_equivalent_at_a_level_softens_only_the_friction_that_slides():
    """At a vanishing level every friction element stays stuck: the equivalent twin is the stuck
    variant, stiffness for stiffness. At 2 N on the triplet's middle line the single bearing
    slides, so its springs are softer than stuck; the corner's own springs are untouched."""
    ct = load_study("investigations/corner_triplet.py")
    p = dict(ct.SEARCHED)
    m, d = ct.variant(p, fit=ct.Fit(2.0))
    bearing = [t for t in range(m.ntendon) if m.tendon(t).name.startswith("bearing")]
    assert bearing
    still = ct.equivalent_at_level(m, d, 1e-6)
    np.testing.assert_allclose(still.tendon_stiffness, m.tendon_stiffness, rtol=1e-6)
    sliding = ct.equivalent_at_level(m, d, 2.0)
    assert (sliding.tendon_stiffness[bearing] < 0.9 * m.tendon_stiffness[bearing]).all()
    np.testing.assert_array_equal(sliding.jnt_stiffness, m.jnt_stiffness)


def test_the_foam_treads_loss_sets_the_tread_dashpots():
    """With the tread's loss on, each tread dashpot is the loss factor times its (searched)
    stiffness over the reference frequency; without it, the committed dashpots stay."""
    ct = load_study("investigations/corner_triplet.py")
    p = dict(ct.SEARCHED)
    lossy, _ = ct.variant(p, fit=ct.Fit(0.8, tread_loss=True))
    plain, _ = ct.variant(p, fit=ct.Fit(0.8))
    omega = 2 * np.pi * ct.TREAD_LOSS_REFERENCE_HZ
    for name in ("tire/tread_x_left", "tire/tread_x_right", "tire/tread_y"):
        t = lossy.tendon(name).id
        assert lossy.tendon_stiffness[t] == pytest.approx(plain.tendon_stiffness[t])
        assert lossy.tendon_damping[t] == pytest.approx(
            ct.TREAD_LOSS_FACTOR * lossy.tendon_stiffness[t] / omega
        )
        assert plain.tendon_damping[t] < lossy.tendon_damping[t]


def test_the_mode_cost_asks_for_three_corner_modes_at_the_triplet():
    """Three corner modes at the seed's peaks cost nothing; a tire-owned one at its place costs
    its shortfall of corner strain; one mode too few costs what a missing peak does; an extra
    mode elsewhere changes nothing (the best three are chosen)."""
    ct = load_study("investigations/corner_triplet.py")

    def mode(f, corner=0.9):
        return {"frequency_hz": f, "corner": corner}

    exact = [mode(f) for f in ct.ARM_PEAKS_HZ]
    assert ct.mode_cost(exact) == pytest.approx(0.0)
    assert ct.mode_cost([mode(6.0)] + exact) == pytest.approx(0.0)
    tire_owned = [mode(ct.ARM_PEAKS_HZ[0], corner=0.2)] + exact[1:]
    assert ct.mode_cost(tire_owned) == pytest.approx(10 * (ct.CORNER_SHARE - 0.2) ** 2)
    assert ct.mode_cost(exact[:2]) == pytest.approx(ct.MISS_COST)
    # Whichever target is left without a mode costs a miss, and a mode far from every target
    # costs no more than a miss: it is not forced onto a target.
    assert ct.mode_cost(exact[1:]) == pytest.approx(ct.MISS_COST)
    assert ct.mode_cost([mode(6.0)] + exact[1:]) == pytest.approx(ct.MISS_COST)
    assert ct.mode_cost([]) == pytest.approx(3 * ct.MISS_COST)
    # The frequencies are matched in order whatever order they come in.
    assert ct.mode_cost(exact[::-1]) == pytest.approx(0.0)
    assert ct.triplet_cost(list(ct.ARM_PEAKS_HZ[::-1]), lambda i: 0.0) == pytest.approx(0.0)
    # Near a target, the distance is the log squared.
    off = [mode(ct.ARM_PEAKS_HZ[0] * 1.02)] + exact[1:]
    assert ct.mode_cost(off) == pytest.approx(100 * np.log(1.02) ** 2)


def test_the_peak_cost_matches_peaks_in_order_and_charges_a_peak_without_a_corner_mode():
    """Two peaks at the triplet's upper two cost one miss; a peak whose mode is the tire's costs
    its shortfall; a peak with no mode within 5 % costs the whole shortfall."""
    ct = load_study("investigations/corner_triplet.py")
    modes = [{"frequency_hz": f, "corner": 0.9} for f in ct.ARM_PEAKS_HZ]
    upper = {"peaks_hz": list(ct.ARM_PEAKS_HZ[1:]), "modes": modes}
    assert ct.cost(upper) == pytest.approx(ct.MISS_COST)
    tire = [dict(modes[0], corner=0.3)] + modes[1:]
    full = {"peaks_hz": list(ct.ARM_PEAKS_HZ), "modes": tire}
    assert ct.cost(full) == pytest.approx(10 * (ct.CORNER_SHARE - 0.3) ** 2)
    alone = {"peaks_hz": list(ct.ARM_PEAKS_HZ), "modes": modes[1:]}
    assert ct.cost(alone) == pytest.approx(10 * ct.CORNER_SHARE**2)


def test_the_command_refuses_a_level_it_cannot_drive_and_a_start_it_does_not_search(
    tmp_path, capsys
):
    """Bad input stops before the search, with a message naming the option."""
    ct = load_study("investigations/corner_triplet.py")

    def refused(*argv) -> str:
        with pytest.raises(SystemExit):
            ct.main(["--out", str(tmp_path / "out"), *argv])
        return capsys.readouterr().err

    assert "--level must be a positive number" in refused("--level", "-1")
    assert "not allowed with argument" in refused("--stuck", "--level", "3")
    start = tmp_path / "summary.json"
    start.write_text('{"search": {"best": {"parameters": {"not_a_part": 1.0}}}}')
    assert "unknown parameters ['not_a_part']" in refused("--start", str(start))
    start.write_text('{"search": {"best": {"parameters": {"tierod_n_per_m": 0}}}}')
    assert "values must be positive numbers" in refused("--start", str(start))
    start.write_text('{"search": {"best": {"parameters": {"tierod_n_per_m": true}}}}')
    assert "values must be positive numbers" in refused("--start", str(start))
    start.write_text('{"cases": {}}')
    assert "not a corner_triplet summary" in refused("--start", str(start))
    start.write_text("{")
    assert "cannot read it as JSON" in refused("--start", str(start))


def test_the_triplet_lines_loss_is_read_off_the_line_budgets():
    """At a level, each of the triplet's lines reports its largest loss shares, as
    `rig.energy.line_budgets` gives them, largest first; in the stuck limit there is no level to
    read them at."""
    from rig.energy import line_budgets

    ct = load_study("investigations/corner_triplet.py")
    p = dict(ct.SEARCHED)
    fit = ct.Fit(ct.STATED_LEVEL_N, tread_loss=True)
    got = ct.triplet_line_losses(p, fit, largest=2)
    assert list(got) == [f"{f:g}_hz" for f in ct.ARM_PEAKS_HZ]
    m, _ = ct.variant(p, fit=fit)
    budget = line_budgets(m, level_n=fit.level_n, frequency_hz=[ct.ARM_PEAKS_HZ[1]])[0]
    top = sorted(budget.loss_by_part.items(), key=lambda kv: -kv[1])[:2]
    assert got[f"{ct.ARM_PEAKS_HZ[1]:g}_hz"] == {k: round(v, 3) for k, v in top}
    assert ct.triplet_line_losses(p, ct.STUCK) is None

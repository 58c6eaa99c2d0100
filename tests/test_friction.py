"""Dry friction with presliding hysteresis (rig.model.friction): the Iwan element as MuJoCo runs
it, its describing function, and the physical bearing and seal in the rig."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from rig.errors import ConfigError
from rig.measure.linear import STUCK_EPS, linearize, linearize_at_rest
from rig.model.bearing import (
    BEARING_IWAN,
    BEARING_MU,
    breakaway_force_n,
    normal_load,
    tilt_test_load_n,
)
from rig.model.build import settled_data
from rig.model.corner import SEAL_IWAN
from rig.model.equilibrium import _stepped_transition_fd
from rig.model.friction import Iwan, iwan_in
from rig.model.tire import RINGING_TIRE_DAMPING_RATIO

IWAN = Iwan(breakaway_n=1.5, presliding_m=10e-6, n=8)


def _iwan_on_a_slide(iwan: Iwan) -> mujoco.MjModel:
    tendons = "".join(
        f'<fixed name="t{i}" stiffness="{k}" springyield="{y}" springlength="0">'
        f'<joint joint="j" coef="1"/></fixed>'
        for i, (k, y) in enumerate(zip(iwan.stiffnesses_n_per_m, iwan.yields_m))
    )
    return mujoco.MjModel.from_xml_string(
        f"""<mujoco><option timestep="0.00025" integrator="implicitfast" gravity="0 0 0"/>
        <worldbody><body><joint name="j" type="slide" axis="0 0 1"/>
        <geom type="sphere" size=".01" mass="1"/></body></worldbody>
        <tendon>{tendons}</tendon></mujoco>"""
    )


def _first_harmonic_stiffness(m, amplitude_m: float, f_hz: float = 10.0) -> complex:
    """The element's force per displacement at the drive frequency, the slide moved as
    ``X sin(w t)`` by setting its state every step (4 cycles after one to settle)."""
    w, dt = 2 * math.pi * f_hz, m.opt.timestep
    n = int(round(1 / (f_hz * dt)))
    d = mujoco.MjData(m)
    forces, xs = [], []
    for k in range(5 * n):
        x0, x1 = (amplitude_m * math.sin(w * i * dt) for i in (k, k + 1))
        d.qpos[0], d.qvel[0] = x0, (x1 - x0) / dt
        mujoco.mj_step(m, d)
        d.qpos[0] = x1
        mujoco.mj_forward(m, d)
        forces.append(-d.qfrc_passive[0])
        xs.append(x1)
    t = dt * np.arange(1, 5 * n + 1)[n:]
    e = np.exp(-1j * w * t)
    return complex(np.mean(np.array(forces[n:]) * e) / np.mean(np.array(xs[n:]) * e))


@pytest.mark.parametrize("amplitude_um", [0.5, 2.0, 5.0, 10.0, 20.0, 100.0])
def test_mujoco_runs_an_iwan_element_as_its_describing_function_says(amplitude_um):
    """MuJoCo's yielding tendons, driven harmonically, give the closed-form describing function:
    the stuck stiffness below the first slip, then softening with a loss that peaks near the
    presliding distance and falls as 4 F / (pi X) in gross slip."""
    X = amplitude_um * 1e-6
    measured = _first_harmonic_stiffness(_iwan_on_a_slide(IWAN), X)
    k_eq, k_loss = (float(v) for v in IWAN.describing_function(X))
    assert measured.real == pytest.approx(k_eq, rel=0.03)
    assert measured.imag == pytest.approx(k_loss, rel=0.04, abs=1e-3 * IWAN.stuck_stiffness_n_per_m)


def test_an_iwan_element_slides_at_its_breakaway_force_after_its_presliding_distance():
    assert IWAN.virgin_force_n(IWAN.presliding_m) == pytest.approx(IWAN.breakaway_n)
    assert IWAN.virgin_force_n(10 * IWAN.presliding_m) == pytest.approx(IWAN.breakaway_n)
    assert IWAN.virgin_force_n(0.5 * IWAN.yields_m[0]) == pytest.approx(
        0.5 * IWAN.yields_m[0] * IWAN.stuck_stiffness_n_per_m
    )
    # Loss per cycle: none while stuck, Coulomb's 4 F X in gross slip (less the presliding).
    assert IWAN.loss_per_cycle_j(0.9 * IWAN.yields_m[0]) == 0.0
    X = 100 * IWAN.presliding_m
    assert IWAN.loss_per_cycle_j(X) == pytest.approx(4 * IWAN.breakaway_n * X, rel=0.02)
    # In presliding it grows faster than the amplitude's square (Masing: about its cube).
    small = IWAN.loss_per_cycle_j(np.array([0.4, 0.8]) * IWAN.presliding_m)
    assert small[1] / small[0] > 5.0


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(breakaway_n=-1.0, presliding_m=1e-5),
        dict(breakaway_n=1.0, presliding_m=0.0),
        dict(breakaway_n=float("nan"), presliding_m=1e-5),
        dict(breakaway_n=1.0, presliding_m=1e-5, n=0),
    ],
)
def test_a_bad_iwan_element_is_refused(kwargs):
    with pytest.raises(ConfigError):
        Iwan(**kwargs)


@pytest.mark.parametrize("bearings", [1, 2])
def test_the_physical_bearing_breaks_away_at_the_friction_tests_force(built, bearings):
    """mu times the bare plate's weight: the force the seed's tilt test measured
    (`tilt_test_load_n`), not mu times the overhung corner's moment load, which the stand-in
    was calibrated with."""
    opts = dict(stinger="short", dissipation="physical", bearings=bearings)
    m = built("assembled", **opts)
    twin = built("assembled", friction=False, **opts)
    plate = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "bearing_plate")
    weight = m.body_mass[plate] * 9.81
    assert tilt_test_load_n(m) == pytest.approx(weight)
    assert breakaway_force_n(m) == pytest.approx(BEARING_MU[bearings] * weight)
    assert breakaway_force_n(twin) == pytest.approx(breakaway_force_n(m))
    stand_in = built("assembled", stinger="short", bearings=bearings)
    length = 0.038  # the TWN8's (models/calibration.json bearing.length_m)
    moment_load = normal_load(stand_in, settled_data(stand_in), length)
    assert breakaway_force_n(stand_in) == pytest.approx(BEARING_MU[bearings] * moment_load)
    assert moment_load > 5 * weight  # the two bases differ: the choice is a real one
    # nothing viscous stands in for the friction: the slide has no spring and no dashpot
    j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")
    assert m.jnt_stiffness[j] == 0 and m.dof_damping[m.jnt_dofadr[j]] == 0
    assert iwan_in(m, SEAL_IWAN) is not None and iwan_in(m, BEARING_IWAN) is not None
    seal = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, "corner/coilover")
    assert m.tendon_damping[seal] == 0.0


def test_the_physical_frictional_rig_linearised_at_rest_is_its_friction_free_twin(built):
    """The stuck limit is exact: the frictional rig at rest (every Jenkins element inside its
    yield) linearises to its twin, which is the same model with the tendons elastic."""
    opts = dict(stinger="short", dissipation="physical")
    m, twin = built("assembled", **opts), built("assembled", friction=False, **opts)
    assert m.nplastic > 0 and twin.nplastic == 0
    stuck, free = linearize_at_rest(m), linearize(twin, eps=STUCK_EPS)
    assert np.abs(stuck.A - free.A).max() < 1e-6 * np.abs(free.A).max()
    assert np.abs(stuck.B - free.B).max() < 1e-6 * np.abs(free.B).max()
    assert np.abs(stuck.C - free.C).max() < 1e-6 * np.abs(free.C).max()


def test_the_stepped_differences_are_mujocos_on_a_model_without_plastic_state(built):
    """The finite differences the yielding models need (MuJoCo 4.0.1 resets their plastic state
    in its own) agree with `mjd_transitionFD` where that one is right."""
    m = built("assembled", stinger="short", dissipation="physical", friction=False)
    d = settled_data(m)
    nx = 2 * m.nv + m.na
    ours = [np.zeros((nx, nx)), np.zeros((nx, m.nu)), np.zeros((m.nsensordata, nx))]
    theirs = [np.zeros_like(x) for x in ours]
    _stepped_transition_fd(m, d, 1e-6, *ours, None)
    mujoco.mjd_transitionFD(m, d, 1e-6, True, *theirs, None)
    for a, b in zip(ours, theirs):
        assert np.abs(a - b).max() < 1e-9 * max(1.0, np.abs(b).max())


@pytest.mark.parametrize("tire", ["stock", "soft"])
def test_the_physical_tire_alone_rings_at_the_seeds_peak(built, tire):
    """The foam relaxes below the band, so the wire-preloaded tire alone is a sharp peak at the
    seed's 47.3 / 39.8 Hz (3 %), standing far above its valleys, where the stand-in's relaxing
    foam gives a broad hump; its half-power width is the damping ratio stage 1 sized the loss
    dashpot for (`rig.model.tire.RINGING_TIRE_DAMPING_RATIO`)."""
    from fbs.peaks import find_peaks
    from rig.measure.linear import measured_frf
    from rig.seed import TIRE_ALONE_HZ

    f = np.arange(20.0, 70.0, 0.05)

    def response(dissipation):
        m = built("tire_only", tire=tire, dissipation=dissipation)
        return np.abs(measured_frf(m, outputs=["hub:z"], frequency_hz=f).H[:, 0, 0])

    physical, stand_in = response("physical"), response("stand_in")
    top = f[np.argmax(physical)]
    assert top == pytest.approx(TIRE_ALONE_HZ[tire], rel=0.03)
    (peak,) = [
        p
        for p in find_peaks(f, physical, f_min=30.0, f_max=65.0)
        if abs(p.frequency_hz - top) < 0.5
    ]
    valley = physical[(f > 25.0) & (f < top)].min()
    assert 20 * np.log10(physical.max() / valley) > 15.0
    assert 20 * np.log10(physical.max() / valley) > 2 * 20 * np.log10(
        stand_in.max() / stand_in[(f > 25.0) & (f < top)].min()
    )
    above = f[physical >= physical.max() / np.sqrt(2)]
    half_power_ratio = (above[-1] - above[0]) / (2 * top)
    assert half_power_ratio == pytest.approx(RINGING_TIRE_DAMPING_RATIO, rel=0.25)

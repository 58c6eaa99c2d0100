"""The MuJoCo twin: every configuration builds, settles, linearises stably and adds up."""

import mujoco
import numpy as np
import pytest

import fbs
import rig
from fbs.peaks import find_peaks, peak_frequencies
from rig.checks import additivity_models, hub_additivity, reduced_quarter_car
from rig.errors import LabelError
from rig.measure.linear import linearize
from rig.measure.press import eq141_force_n, press_test
from rig.model.bearing import BEARING_MU, breakaway_force_n, normal_load
from rig.model.corner import MOTION_RATIO

settled_data = rig.settled_data

HUB = ["hub:x", "hub:y", "hub:z", "hub:rx", "hub:rz"]  # what the wheel bearing transmits

VARIANTS = [
    ("bare", ()),
    ("assembled", ()),
    ("assembled", (("excitation", "wire"),)),
    ("assembled", (("stinger", "short"), ("bearings", 2))),
    ("assembled", (("stinger", "plastic"), ("tire", "soft"), ("damper", "normal"))),
    ("assembled", (("excitation", "virtual"), ("spring_rate_n_per_m", 1538.0))),
    ("assembled", (("reduction", "rigid_arms"),)),
    ("assembled", (("reduction", "quarter_car"), ("damper", "normal"))),
    ("tire_only", ()),
    ("tire_only", (("tire", "soft"),)),
    ("tire_only", (("excitation", "virtual"),)),
    ("suspension_only", ()),
    ("suspension_only", (("support", "spring"),)),
    ("suspension_only", (("support", "overhead_wire"),)),
    ("suspension_only", (("support", "overhead_wire"), ("static_wrench", "tire"))),
    ("suspension_only", (("support", "dead_load"),)),
]


@pytest.fixture(scope="module")
def model(built):
    """``model(config, options=(), friction=True)``: a shared build (`built`), friction as asked."""

    def get(config, options=(), friction=True):
        kw = dict(options)
        if config != "tire_only":
            kw["friction"] = friction
        return built(config, **kw)

    return get


def ids(v):
    return v[0] + "".join(f"-{k}={val}" for k, val in v[1])


@pytest.mark.parametrize("variant", VARIANTS, ids=ids)
def test_every_configuration_settles_without_warnings(variant, model):
    m = model(*variant)
    d = settled_data(m)
    for _ in range(int(0.2 / m.opt.timestep)):
        mujoco.mj_step(m, d)
    assert all(w.number == 0 for w in d.warning)
    assert np.abs(d.qvel).max() < 1e-3  # it stays put: a static equilibrium


@pytest.mark.parametrize("variant", VARIANTS, ids=ids)
def test_every_linearisation_is_stable(variant, model):
    m = model(*variant, friction=False)
    rates = np.log(np.linalg.eigvals(linearize(m).A).astype(complex)) / m.opt.timestep
    growing = rates[rates.real > 0.01]  # faster than e-fold in 100 s
    if variant == ("tire_only", (("excitation", "virtual"),)):
        # The free wheel held only by dead loads on its axle line: rolling on the patch is
        # nearly neutral, and its coupling with steer tips it into one slow real divergence, far
        # below the lowest analysed line (2 Hz = 12.6 rad/s). In the car the upright holds the
        # axle and nothing grows.
        assert growing.size <= 1 and np.all(np.abs(growing) < 0.5)
    else:
        assert growing.size == 0


def test_linearising_a_frictional_model_is_refused(model):
    with pytest.raises(ValueError) as info:
        linearize(model("assembled"))
    assert str(info.value).startswith("the model has bearing friction")


@pytest.mark.parametrize("dissipation", ["stand_in", "physical"])
def test_linearising_leaves_the_state_it_is_taken_about_as_it_was(built, dissipation):
    """MuJoCo's differences restore the state they perturb but not what is derived from it; a
    caller reading the settled data after linearising (the wire's settled length, the armature's
    place: what a held line's room is measured from) must read the settled values. (The physical
    model is differentiated by stepping copies, which never touched its data; the stand-in's
    `mujoco.mjd_transitionFD` left it 1e-5 off.)"""
    from rig.measure.linear import linearize_at_rest
    from rig.model.build import settled_data

    m = built("assembled", excitation="wire", dissipation=dissipation)
    d = settled_data(m)
    before = {
        k: np.array(getattr(d, k)) for k in ("qpos", "sensordata", "ten_length", "qfrc_passive")
    }
    linearize_at_rest(m, d)
    for k, v in before.items():
        np.testing.assert_array_equal(getattr(d, k), v, err_msg=k)


def _modes_hz(m, data=None, f_max=40.0, zeta_max=1.0):
    ss = linearize(m, data)
    s = np.log(np.linalg.eigvals(ss.A).astype(complex)) / ss.timestep
    return np.sort(
        [
            abs(x) / (2 * np.pi)
            for x in s
            if x.imag > 0 and abs(x) / (2 * np.pi) < f_max and -x.real / abs(x) < zeta_max
        ]
    )


def test_closed_loops_are_springs_and_out_of_band(model):
    """No equality constraints (their stiffness would depend on the attached mass, and a
    prototype's connect constraints put spurious modes at 4-15 Hz). Making the upper ball
    joint's springs ten times stiffer moves no mode below 40 Hz by more than 1 %: there they act
    as a ball joint. Their compliance (with the tie rod's) does set the ~50 Hz hub mode, one of
    the arm and hub modes the calibration tunes."""
    m = model("assembled", (("excitation", "virtual"),), friction=False)
    assert m.neq == 0
    stiff = m.__copy__()
    for name in [f"corner/ubj_{a}{t}" for a in "xyz" for t in "pn"]:
        stiff.tendon_stiffness[mujoco.mj_name2id(stiff, mujoco.mjtObj.mjOBJ_TENDON, name)] *= 10
    base, other = _modes_hz(m), _modes_hz(stiff, rig.settle(stiff))
    assert base.size == other.size >= 2
    np.testing.assert_allclose(other, base, rtol=0.01)


@pytest.mark.parametrize("dissipation", ["stand_in", "physical"])
def test_press_test_follows_eq141_within_3_percent(dissipation):
    force, deflection_mm = press_test("stock", dissipation=dissipation)
    assert force[0] < 3 and force[-1] > 60  # spans 0-62 N
    np.testing.assert_allclose(force, eq141_force_n(deflection_mm), rtol=0.03)


def test_soft_tire_is_softer_in_the_press():
    f_stock, d_stock = press_test("stock", loads_n=(10, 30))
    f_soft, d_soft = press_test("soft", loads_n=(10, 30))
    assert np.all(d_soft > d_stock * 1.1)


def test_bearing_friction_is_mu_times_the_settled_normal_load(model):
    for bearings in (1, 2):
        m = model("assembled", (("bearings", bearings),))
        normal = normal_load(
            m, settled_data(m), rig.Calibration.committed().value("bearing", "length_m")
        )
        assert normal > 20.0  # the tire load acts 0.2 m from the rail: a large tilting moment
        assert breakaway_force_n(m) == pytest.approx(BEARING_MU[bearings] * normal, rel=1e-9)


#: The calibration with the tie rod at its material stiffness (E A / L, 1.7e5 N/m) instead of the
#: fitted steering compliance.
STIFF_STEERING = (("corner", "tierod_stiffness_n_per_m"), 1.7e5)


def test_substructures_add_up_on_the_full_hub_interface():
    """Tire alone + suspension alone, coupled on the five DOFs the wheel bearing transmits,
    give the assembled car (linearised, exact data), with the calibrated steering compliance and
    with stiff steering. It needs the wheel bearing without drag (neither subsystem would hold
    it) and the linearisation step of least noise (rig.checks.hub_additivity), and it holds
    because each side's static interface moment is a couple of fixed forces on the axle line
    (rig.model.fixtures.DeadLoad): a fixed moment would leave a spurious spin torque under
    camber and steer. An interface that misses DOFs (z only) is far off."""
    f = np.linspace(2.0, 60.0, 233)
    check = hub_additivity(
        f, calibration=rig.Calibration.committed().replace(dict([STIFF_STEERING]))
    )
    err, YA, YT, YS = check.error, check.assembled, check.tire, check.suspension
    assert err.max() < 2e-5
    assert err[2, 2] < 2e-6  # hub z
    z_only = fbs.couple(
        YT.select(["hub:z"], ["hub:z"]),
        YS.select(None, ["hub:z"]).select(["hub:z", "sprung:z"], None),
        interface=["hub:z"],
    )
    z_err = (
        np.abs(z_only.response("hub:z", "hub:z") - YA.response("hub:z", "hub:z")).max()
        / np.abs(YA.response("hub:z", "hub:z")).max()
    )
    assert z_err > 10 * err[2, 2]
    calibrated = hub_additivity(f).error
    assert calibrated.max() < 1e-4
    assert calibrated[2, 2] < 2e-6


def test_implicitfast_keeps_the_implicit_integrators_frfs_and_additivity():
    """The twin steps with implicitfast (it leaves out the velocity derivatives of the Coriolis
    forces, which vanish at rest): the substructures still add up as well as under implicit,
    and the linearised FRFs agree far inside the time step's own error."""
    import mujoco

    f = np.linspace(2.0, 60.0, 117)
    fast = additivity_models()
    slow = tuple(m.__copy__() for m in fast)
    for m in slow:
        m.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICIT
    assert all(m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST for m in fast)
    e_fast, e_slow = hub_additivity(f, models=fast), hub_additivity(f, models=slow)
    assert e_fast.error.max() < 1e-4 and e_fast.error[2, 2] < 2e-6
    assert e_fast.error.max() < 1.5 * e_slow.error.max()
    peak = np.abs(e_slow.assembled.H).max(axis=0)
    assert (np.abs(e_fast.assembled.H - e_slow.assembled.H).max(axis=0) / peak).max() < 1e-6


def test_halving_the_timestep_moves_no_in_band_mode_or_peak_more_than_0p2_percent(model):
    """Natural frequencies and peaks of every mode below 60 Hz damped less than 20 % move less
    than 0.2 % at half the step (peaks within 3 % of such a mode). Heavily damped modes are left
    out: the implicit step discretises their damping with an error of order zeta omega T (the
    whole car bouncing on its tire, 12.1 Hz at damping ratio 0.55, moves 0.39 %), and their
    flat-topped bumps are not a sharp enough measure."""
    m = model("assembled", (("excitation", "virtual"),), friction=False)
    half = m.__copy__()
    half.opt.timestep = m.opt.timestep / 2
    d = mujoco.MjData(half)
    d.qpos[:] = settled_data(m).qpos
    base, fine = (
        _modes_hz(m, f_max=60.0, zeta_max=0.2),
        _modes_hz(half, d, f_max=60.0, zeta_max=0.2),
    )
    assert (
        base.size == fine.size >= 2
    )  # the steer / spin pair; the car's vertical modes are heavily damped
    np.testing.assert_allclose(fine, base, rtol=0.002)
    f = np.arange(1.0, 60.0, 0.02)
    guarded = 0
    for out in ("hub:z", "sprung:z"):
        H0 = rig.linear_frf(
            m, inputs=["hub:z"], outputs=[out], frequency_hz=f, quantity="accelerance"
        ).response(out, "hub:z")
        H1 = rig.linear_frf(
            half, inputs=["hub:z"], outputs=[out], frequency_hz=f, quantity="accelerance", data=d
        ).response(out, "hub:z")
        light = _modes_hz(m, f_max=60.0, zeta_max=0.2)
        p0 = [p for p in peak_frequencies(f, H0) if np.min(np.abs(light / p - 1)) < 0.03]
        p1 = [p for p in peak_frequencies(f, H1) if np.min(np.abs(light / p - 1)) < 0.03]
        assert len(p0) == len(p1)
        np.testing.assert_allclose(p1, p0, rtol=0.002)
        guarded += len(p0)
    assert guarded >= 1


def test_unknown_labels_name_the_valid_ones(model):
    m = model("assembled", (("excitation", "virtual"),), friction=False)
    with pytest.raises(LabelError) as info:
        rig.linear_frf(m, inputs=["hub:z"], outputs=["axle:z"], frequency_hz=[10.0])
    assert str(info.value).startswith(
        "output label 'axle:z': no sensor pos:axle; points: hub, lca_chassis_back"
    )
    with pytest.raises(LabelError) as info:
        rig.linear_frf(m, inputs=["shaker"], outputs=["hub:z"], frequency_hz=[10.0])
    assert str(info.value) == (
        "input label 'shaker' has no actuator in this configuration; inputs: hub:rx, hub:ry, hub:rz, hub:x, hub:y, hub:z, sprung:z"
    )


def test_measured_frf_through_the_wire_is_the_structures_own(model):
    """The load cell reads the force into the structure, so response / load-cell force of the
    wire-driven tire alone is the tire's own FRF: it peaks where the ideal dead-load twin does
    (the wire's axial stiffness and the shaker drop out)."""
    f = np.arange(20.0, 70.0, 0.02)
    wire = model("tire_only")
    virtual = model("tire_only", (("excitation", "virtual"),))
    from rig.measure.linear import measured_frf

    Hm = measured_frf(wire, outputs=["hub:z"], frequency_hz=f).response("hub:z", "hub:z")
    Hv = rig.linear_frf(
        virtual, inputs=["hub:z"], outputs=["hub:z"], frequency_hz=f, quantity="accelerance"
    ).response("hub:z", "hub:z")
    pm, pv = peak_frequencies(f, Hm), peak_frequencies(f, Hv)
    assert len(pm) == len(pv) == 1
    assert pm[0] == pytest.approx(pv[0], rel=0.005)
    assert pm[0] == pytest.approx(47.3, rel=0.01)


def test_the_stuck_shock_seal_carries_no_static_load_and_makes_the_arm_mode(model):
    """The emptied shock's dry seal is stuck at the settled length (no static force, so the
    design pose is unchanged), and it is what brings the suspension alone's arm peak down into
    the seed's 45-57 Hz band (Fig 98): with the oil-filled damper, whose seal slides, the
    suspension alone has no peak below 57 Hz."""
    from rig.measure.linear import measured_frf

    m = model("suspension_only", (("stinger", "short"),), friction=False)
    d = settled_data(m)
    mujoco.mj_forward(m, d)
    for name in ("corner/seal_static", "corner/seal_maxwell"):
        t = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, name)
        assert m.tendon_stiffness[t] > 1e3
        assert d.ten_length[t] == pytest.approx(m.tendon_lengthspring[t, 0], abs=1e-9)
    f = np.arange(2.0, 70.0, 0.05)
    peaks = {}
    for damper in ("emptied", "normal"):
        mm = model("suspension_only", (("stinger", "short"), ("damper", damper)), friction=False)
        peaks[damper] = [
            p
            for p in peak_frequencies(
                f, measured_frf(mm, outputs=["hub:z"], frequency_hz=f).response("hub:z", "hub:z")
            )
            if 30.0 <= p <= 60.0
        ]
    assert peaks["emptied"] and 40.0 <= peaks["emptied"][0] <= 47.0, (
        peaks
    )  # the lower arm flexing, near 45 Hz
    assert not [p for p in peaks["normal"] if p <= 57.0], peaks
    assert mujoco.mj_name2id(mm, mujoco.mjtObj.mjOBJ_JOINT, "corner/seal_node") == -1


def test_bearing_presliding_terms_scale_with_its_friction_force(model):
    """The friction-free twin's bearing stiffness is the calibrated one at the calibration's
    friction force, scaled by this configuration's breakaway force: two bearings hold harder,
    the bare plate (no tilting load) is free, so the bare rig is flat."""
    cal = rig.Calibration.committed()["bearing"]
    for config, options in (
        ("assembled", (("bearings", 1),)),
        ("assembled", (("bearings", 2),)),
        ("bare", ()),
    ):
        rough = model(config, options)
        smooth = model(config, options, friction=False)
        j = mujoco.mj_name2id(smooth, mujoco.mjtObj.mjOBJ_JOINT, "bearing")
        friction = breakaway_force_n(rough)
        assert smooth.jnt_stiffness[j] == pytest.approx(
            cal["presliding_stiffness_n_per_m"] * friction / cal["reference_friction_n"], rel=1e-9
        )
        # The frictional rig takes its twin's rest state and preloads as they are.
        np.testing.assert_array_equal(rough.key_qpos, smooth.key_qpos)
    assert smooth.jnt_stiffness[j] < 1e-6  # the bare plate


def test_tire_variant_factors_act_and_keep_the_design_pose(model):
    """`tire_*_scale` options (the sweeps' variants): a stiffer foam raises the tire-alone peak,
    a stiffer static curve still seats the car at its design ride height (the ramps are placed
    for the scaled curve), and the factors reach the tendons they name."""
    from rig.measure.linear import measured_frf

    f = np.arange(2.0, 120.0, 0.05)  # wide: the foam-damped tire peak stands out on the whole axis
    peak = lambda m: peak_frequencies(
        f, measured_frf(m, outputs=["hub:z"], frequency_hz=f).response("hub:z", "hub:z")
    )
    assert (
        peak(model("tire_only", (("tire_dynamic_scale", 1.3),)))[0]
        > 1.05 * peak(model("tire_only"))[0]
    )
    hub = lambda m: settled_data(m).site_xpos[
        mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tire/centre")
    ][2]
    base = model("assembled", (("excitation", "virtual"),), friction=False)
    stiff = model(
        "assembled",
        (("excitation", "virtual"), ("tire_static_scale", 1.2), ("tread_scale", 2.0)),
        friction=False,
    )
    mujoco.mj_forward(base, settled_data(base))
    mujoco.mj_forward(stiff, settled_data(stiff))
    assert hub(stiff) == pytest.approx(hub(base), abs=2e-5)
    t = lambda m, name: m.tendon_stiffness[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, name)]
    # The static factor reaches the ramps: their slope at the static point (the engaged ramps)
    # is the scaled curve's tangent there, within the piecewise fit.
    from rig.model.spec_tools import tendon_ids
    from rig.model.tire import design_deflection_m

    def tangent(m):
        d = settled_data(m)
        return sum(
            m.tendon_stiffness[i]
            for i in tendon_ids(m, "tire/static_")
            if d.ten_length[i] < m.tendon_lengthspring[i, 0]
        )

    curve = 1.2 * np.array(rig.seed.EQ141_N_MM)  # Eq 141 (models/mjcf/tire_stock.xml)
    slope = 1e3 * np.polyval(np.polyder(curve), 1e3 * design_deflection_m(curve))  # N/m
    assert tangent(stiff) == pytest.approx(slope, rel=2e-2)
    assert tangent(stiff) > 1.1 * tangent(base)
    assert t(stiff, "tire/tread_y") == pytest.approx(2.0 * t(base, "tire/tread_y"), rel=1e-9)


def test_mode_visibility_estimates_a_dominant_modes_peak(built):
    """The wheel on its tire (ideal hub force) has one dominant vertical mode: its own peak size
    from the eigen-decomposition matches the FRF at its damped frequency. The foam's Maxwell
    damping is scaled up tenfold (a slower relaxation, so a lightly damped mode): the estimate
    neglects the conjugate pole, an error of about half the damping ratio."""
    from rig.checks import mode_visibility

    m = built("tire_only", excitation="virtual", tire_damping_scale=10.0)
    # above 1 Hz: the free wheel rolls on its patch, a near-neutral mode at a few hundredths of a Hz
    modes = [q for q in mode_visibility(m, input="hub:z", f_max_hz=200.0) if q.frequency_hz > 1.0]
    top = max(modes, key=lambda q: q.peak_receptance_m_per_n)
    assert 40.0 < top.frequency_hz < 60.0 and top.damping_ratio < 0.05
    f_d = top.frequency_hz * np.sqrt(1.0 - top.damping_ratio**2)
    H = rig.linear_frf(m, inputs=["hub:z"], outputs=["hub:z"], frequency_hz=[f_d]).H[0, 0, 0]
    assert abs(H) == pytest.approx(top.peak_receptance_m_per_n, rel=0.05)
    assert all(
        q.peak_receptance_m_per_n < 0.2 * top.peak_receptance_m_per_n for q in modes if q is not top
    )


def test_force_driven_modes_are_the_zeros_of_the_load_cell_force(model):
    """The suspension alone on the stinger: at each force-driven mode (an eigenvalue lambda of
    the discrete linearisation's Rosenbrock pencil) the load cell's force per coil force
    vanishes, against its size on the frequency axis; these are the poles of response /
    load-cell force, what the rig measures."""
    from rig.checks import force_driven_modes
    from rig.measure.labels import actuator
    from rig.measure.linear import load_cell_force_rows

    m = model("suspension_only", (), friction=False)
    modes = [q for q in force_driven_modes(m, 60.0) if q.frequency_hz > 5.0]
    assert len(modes) >= 3  # the bearing's tilt, the bracket's rocking, the shock-seal bounce
    ss = linearize(m, settled_data(m))
    rows, w = load_cell_force_rows(m)
    c, b = w @ ss.C[rows], ss.B[:, actuator(m, "shaker", "shaker")]
    n = ss.A.shape[0]

    def force(z):
        return c @ np.linalg.solve(z * np.eye(n) - ss.A, b)

    on_axis = max(
        abs(force(np.exp(2j * np.pi * f * ss.timestep))) for f in np.linspace(5.0, 60.0, 56)
    )
    for q in modes:
        s = 2 * np.pi * q.frequency_hz * (-q.damping_ratio + 1j * np.sqrt(1.0 - q.damping_ratio**2))
        assert abs(force(np.exp(s * ss.timestep))) < 1e-5 * on_axis


def test_motion_ratio_is_the_linkages_and_puts_table_4s_damping_at_the_wheel():
    """The normal damper is set at the shock as 17.6 N s/m (Table 4's c_s) over the motion
    ratio squared; with the ratio the linkage has, the reduced twin's Rayleigh damping at the
    wheel is Table 4's (a stale 0.824 once gave 13.9 N s/m). The ratio is of the order of the
    shock mount's lever on the lower arm, 88 / 120 mm."""
    r = reduced_quarter_car(np.array([10.0]))
    ratio = r.parameters["motion_ratio"]
    assert MOTION_RATIO == pytest.approx(ratio, rel=2e-3)
    assert ratio == pytest.approx(88.0 / 120.0, rel=0.05)  # the mount's lever, the lean aside
    # The wheel also sees the arm joints' and the ball joints' small damping: within 3 %.
    assert r.parameters["wheel_damping_n_s_per_m"] == pytest.approx(17.6, rel=3e-2)


def test_reduced_twin_is_the_two_mass_quarter_car(built):
    """Rigid arms, steering and spin locked, linear tire, no friction: the twin is the seed's
    two-mass model (Table 4, §5.2.2) with parameters read off its parts (rig.checks; the
    figures: experiments/investigations/model_checks.py). The Rayleigh masses sit near Table
    4's, the anti-dive path's fore-aft motion adding to both."""
    f = np.arange(1.0, 70.0, 0.05)
    r = reduced_quarter_car(f)
    acc = lambda frf: -((2 * np.pi * f) ** 2) * frf.H[:, 0, 0]
    (twin,), (model,) = find_peaks(f, acc(r.twin)), find_peaks(f, acc(r.two_dof))
    assert twin.frequency_hz == pytest.approx(model.frequency_hz, rel=1e-2)
    assert abs(twin.magnitude_db - model.magnitude_db) < 0.5
    err = np.abs(r.twin.H - r.two_dof.H)[:, 0, 0] / np.abs(r.two_dof.H[:, 0, 0])
    assert err[f < 29.0].max() < 1e-2
    assert err.max() < 6e-2
    assert r.parameters["sprung_mass_kg"] == pytest.approx(1.257, rel=2e-2)
    # The hub rises along the anti-dive path, 12 deg forward of vertical (models/mjcf/corner.xml),
    # so a unit of hub lift also moves the unsprung parts tan(12 deg) fore-aft: their Rayleigh
    # mass exceeds Table 4's by up to tan^2 = 4.5 %, never by more.
    assert (
        0.848 * (1 - 2e-2)
        <= r.parameters["unsprung_mass_kg"]
        <= 0.848 * (1 + np.tan(np.radians(12.0)) ** 2)
    )
    # Not a tautology: the compliant twin (arm, steer and spin modes in band) is more than ten
    # times as far from the two-mass model as the reduced twin.
    full = rig.linear_frf(
        built("assembled", excitation="virtual", damper="normal", friction=False),
        inputs=["hub:z"],
        outputs=["hub:z"],
        frequency_hz=f,
    )
    assert (
        np.abs(full.H - r.two_dof.H)[:, 0, 0] / np.abs(r.two_dof.H[:, 0, 0])
    ).max() > 10 * err.max()


def test_measured_hub_z_is_per_upward_force_whatever_pulls_or_pushes(built):
    """A wire from below reads its tension, a downward force on the hub; a stinger reads its
    push, an upward one. measured_hub_z must give both per upward force (as the ideal hub
    actuator does), or FRFs measured the two ways cannot be coupled or corrected together."""
    from rig.measure.linear import measured_hub_z

    f = [2.0]
    # (excitation, bound on |measured / ideal - 1|): on the car the wire's pretension adds to
    # the tire's load and moves its static point across a ramp of the static curve, so only the
    # sign and the rough size are the same there.
    for config, options, cases in (
        ("assembled", {"friction": False}, (("stinger", 0.01), ("wire", 0.1))),
        ("tire_only", {}, (("wire", 0.01),)),
    ):
        ideal = rig.linear_frf(
            built(config, excitation="virtual", **options),
            inputs=["hub:z"],
            outputs=["hub:z"],
            frequency_hz=f,
        ).H[0, 0, 0]
        for excitation, bound in cases:
            m = built(config, excitation=excitation, **options)
            got = measured_hub_z(m, f).H[0, 0, 0]
            assert rig.measured_frf(
                m, outputs=["hub:z"], frequency_hz=f, quantity="receptance"
            ).inputs == ("hub:z",)
            assert got.real > 0 and ideal.real > 0  # a spring to the road: in phase with the force
            assert abs(got / ideal - 1) < bound


def test_spec_edit_reaches_the_compiled_settled_car():
    """`rig.build(spec_edit=...)` (what-if studies, experiments/investigations/plate_dofs.py): a yaw joint
    added to the bearing plate (of the twin without the bearing's tilt and the bracket's
    rocking, as plate_dofs studies it) is compiled, settled and linearised with the car, and
    its restraint adds one mode below 30 Hz."""
    from rig.checks import linear_modes
    from rig.model.variants import added_joint, chained, without_plate_tilt_and_bracket_rocking

    def plate_yaw(
        k,
    ):  # as experiments/investigations/plate_dofs.py adds it: about the front rail, at the bearing
        return chained(
            without_plate_tilt_and_bracket_rocking,
            added_joint(
                "bearing_plate",
                "plate_yaw",
                (0.0, 0.0, 1.0),
                (0.05, -0.215, 0.12),
                stiffness=k,
                damping=0.01,
            ),
        )

    base = rig.build(
        "assembled",
        stinger="short",
        friction=False,
        spec_edit=without_plate_tilt_and_bracket_rocking,
    )
    edited = rig.build("assembled", stinger="short", friction=False, spec_edit=plate_yaw(300.0))
    assert (
        mujoco.mj_name2id(edited, mujoco.mjtObj.mjOBJ_JOINT, "plate_yaw") >= 0
        and edited.nv == base.nv + 1
    )
    assert len(linear_modes(edited, 30.0)) == len(linear_modes(base, 30.0)) + 1


def test_added_joint_refuses_a_negative_stiffness_and_an_unknown_body():
    from rig.model.variants import added_joint

    with pytest.raises(ValueError, match="stiffness and damping"):
        added_joint("bearing_plate", "plate_yaw", (0, 0, 1), (0, 0, 0), stiffness=-1.0, damping=0.0)
    with pytest.raises(ValueError, match="no body 'plate'"):
        rig.build(
            "bare",
            spec_edit=added_joint(
                "plate", "plate_yaw", (0, 0, 1), (0, 0, 0), stiffness=1.0, damping=0.0
            ),
        )


def test_moved_joint_moves_the_axis_and_refuses_an_unknown_joint():
    from rig.model.build import build_spec
    from rig.model.variants import moved_joint

    spec, _ = build_spec("assembled", friction=False)
    moved_joint("corner/bracket_pitch", (0.0, -0.165, 0.085))(spec)
    m = spec.compile()
    j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "corner/bracket_pitch")
    assert m.jnt_pos[j] == pytest.approx([0.0, -0.165, 0.085])  # in the chassis frame
    with pytest.raises(ValueError, match="no joint 'bracket_roll'"):
        moved_joint("bracket_roll", (0, 0, 0))(spec)


def test_added_resonator_has_its_frequency_and_damping_on_a_fixed_parent(built):
    from rig.checks import linear_modes
    from rig.model.variants import added_resonator

    edit = added_resonator(
        "road",
        "probe",
        (0, 0, 0.01),
        (0, 0, 1),
        mass_kg=0.005,
        frequency_hz=47.0,
        damping_ratio=0.02,
    )
    base = linear_modes(built("bare", friction=False), 100.0)
    modes = linear_modes(built("bare", friction=False, spec_edit=edit), 100.0)
    assert len(modes) == len(base) + 1
    new = [m for m in modes if abs(m[0] - 47.0) < 1.0]
    assert (
        len(new) == 1
        and new[0][0] == pytest.approx(47.0, rel=2e-3)
        and new[0][1] == pytest.approx(0.02, rel=0.02)
    )
    with pytest.raises(ValueError, match="mass and frequency"):
        added_resonator(
            "road",
            "probe",
            (0, 0, 0),
            (0, 0, 1),
            mass_kg=0.0,
            frequency_hz=47.0,
            damping_ratio=0.02,
        )
    with pytest.raises(ValueError, match="no body 'plate'"):
        rig.build(
            "bare",
            friction=False,
            spec_edit=added_resonator(
                "plate",
                "probe",
                (0, 0, 0),
                (0, 0, 1),
                mass_kg=0.005,
                frequency_hz=47.0,
                damping_ratio=0.02,
            ),
        )


def test_without_joints_skips_a_joint_the_configuration_dropped_and_refuses_an_unknown_one(built):
    from rig.model.variants import without_joints

    two = built("assembled", bearings=2, friction=False)
    edited = built(
        "assembled",
        bearings=2,
        friction=False,
        spec_edit=without_joints("plate_pitch", "corner/bracket_pitch"),
    )
    assert edited.nv == two.nv - 1  # the plate's tilt was gone already; the bracket's rocking goes
    with pytest.raises(ValueError, match="no joint 'plate_yaw'"):
        rig.build("assembled", friction=False, spec_edit=without_joints("plate_yaw"))


def test_the_time_steps_error_is_first_order_and_about_a_percent(model):
    """The twin's discretisation error (`rig.checks.timestep_error`, models/README.md): MuJoCo's
    implicit Euler family is first order, so against a step eight times finer the error at the
    step and at half of it stand as (1 - 1/8) / (1/2 - 1/8) = 2.33; at 0.25 ms it stays within
    2 % of the FRF's peak."""
    from rig.checks import timestep_error

    e = timestep_error(
        model("assembled", (("stinger", "short"),), friction=False),
        np.arange(0.5, 70.0, 0.1),
        divisions=(1, 2),
    )
    assert e.timestep_s == (0.00025, 0.000125) and e.reference_timestep_s == 0.00025 / 8
    assert e.max_rel_error[0] < 0.02
    assert 2.2 < e.max_rel_error[0] / e.max_rel_error[1] < 2.45

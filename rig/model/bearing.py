"""The bearing plate on its guide rail (models/mjcf/rig.xml): its tilt, and its bearing, a Jenkins
element: the presliding spring (with its viscous term) in series with Coulomb friction, whose
breakaway force is mu times the settled normal load (the stand-in), or an Iwan element of dry
friction that breaks away at the force the seed's friction test measured (``dissipation="physical"``).

The element is MuJoCo's elasto-plastic joint spring (``springyield``): the spring's rest
position is a state (``mjData.plastic``) that follows the plate once the spring's deflection
exceeds the yield, so the spring force never exceeds ``stiffness x springyield``, the
breakaway force. Below breakaway the bearing is its presliding spring; the friction-free twin
(``friction=False``) is the same model with an elastic spring, which makes it exactly the
frictional model's stuck limit: linearising either at rest gives the same system (a yield of
0 would be free slip, not elastic, so the twin is composed without the plastic state). The
calibrated presliding terms travel with the model (a custom numeric written by
`add_presliding_data` when the spec is composed), so `set_bearing` needs nothing but the model.
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..calibration import Calibration
from ..errors import ModelDataError
from ..seed import BEARING_MU
from .friction import add_iwan, iwan_in, set_iwan
from .readouts import external_wrench
from .spec_tools import set_or_remove_joint

__all__ = [
    "BEARING_CENTRE",
    "BEARING_MU",
    "PRESLIDING_NUMERIC",
    "set_plate_tilt",
    "fix_plate",
    "add_presliding_data",
    "normal_load",
    "tilt_test_load_n",
    "make_yielding",
    "BEARING_IWAN",
    "add_bearing_friction",
    "set_bearing",
    "set_bearing_yield",
    "breakaway_force_n",
    "has_dry_friction",
]

BEARING_CENTRE = np.array([0.05, -0.215, 0.12])
#: The model's custom numeric holding the presliding terms `set_bearing` applies:
#: (stiffness N/m, damping N s/m, the friction force N they were calibrated at, bearing length m).
PRESLIDING_NUMERIC = "rig:bearing_presliding"


def set_plate_tilt(spec: mujoco.MjSpec, calibration: Calibration, *, locked: bool) -> None:
    """The single bearing's fore-aft tilt (calibrated stiffness and damping), or, ``locked``,
    the joint removed (two bearings: the second block sits on the other rail; the reduced twins)."""
    b = calibration["bearing"]
    set_or_remove_joint(
        spec,
        "plate_pitch",
        b["tilt_stiffness_n_m_per_rad"],
        b["tilt_damping_n_m_s_per_rad"],
        remove=locked,
    )


def fix_plate(spec: mujoco.MjSpec) -> None:
    """The plate held still (the tire alone, a probe: nothing rides on the plate): its slide on
    the bearing, that slide's sensor and its tilt removed."""
    spec.delete(spec.sensor("q:bearing"))
    spec.delete(spec.joint("bearing"))
    spec.delete(spec.joint("plate_pitch"))


def add_presliding_data(spec: mujoco.MjSpec, calibration: Calibration) -> None:
    """Record the calibrated presliding terms in the spec, for `set_bearing`."""
    b = calibration["bearing"]
    field = spec.add_numeric()
    field.name = PRESLIDING_NUMERIC
    field.data = [
        b["presliding_stiffness_n_per_m"],
        b["presliding_damping_n_s_per_m"],
        b["reference_friction_n"],
        b["length_m"],
    ]


def _presliding(m: mujoco.MjModel) -> np.ndarray:
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_NUMERIC, PRESLIDING_NUMERIC)
    if i < 0:
        raise ModelDataError(
            f"the model has no {PRESLIDING_NUMERIC} numeric: compose it with rig.model.build.build_spec"
        )
    return m.numeric_data[m.numeric_adr[i] : m.numeric_adr[i] + m.numeric_size[i]]


def normal_load(m: mujoco.MjModel, d: mujoco.MjData, length_m: float) -> float:
    """Normal load (N) on the plate's linear bearing in the current (static) state.

    The rail reacts every external force on the bearing plate's subtree except along the rail.
    The lateral reaction and the tilting moments are carried by the bearing's two ball circuits,
    ``length_m`` apart; the normal load is the sum of the magnitudes of those contact forces.
    """
    W = external_wrench(m, d, "bearing_plate", BEARING_CENTRE)
    Rx, Ry, Mx, My = -W[0], -W[1], -W[3], -W[4]
    half = length_m / 2
    # Ball circuits at z = +-half: x forces balance My = half (Fx_top - Fx_bot); y forces
    # balance Mx = -half (Fy_top - Fy_bot).
    fx_top, fx_bot = 0.5 * Rx + My / (2 * half), 0.5 * Rx - My / (2 * half)
    fy_top, fy_bot = 0.5 * Ry - Mx / (2 * half), 0.5 * Ry + Mx / (2 * half)
    return float(abs(fx_top) + abs(fx_bot) + abs(fy_top) + abs(fy_bot))


def tilt_test_load_n(m: mujoco.MjModel) -> float:
    """The normal load (N) of the seed's friction test (§4.3, Fig 31): the bare mounting plate's
    weight on its rails, tilted until it slid, so mu times it is the friction force the seed
    measured.

    The physical bearing breaks away at that force. On the vertical rail of the rig the block
    carries no weight; what presses its balls is the fit (the seed: "some inherent friction in
    the system due to the fit of the bearings/rails") and the corner's overhung moment
    (`normal_load`). The fit is what the tilt test measured (its 0.013 is several times the
    catalogue's 0.001-0.004 rolling coefficient). The moment's share, the rolling coefficient
    times `normal_load`, is left out: the catalogue gives only its range, and the seed's one
    measured number is the test's force.
    """
    plate = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "bearing_plate")
    return float(m.body_mass[plate] * np.linalg.norm(m.opt.gravity))


def make_yielding(spec: mujoco.MjSpec) -> None:
    """Give the bearing's spring a yield in the spec, so that the compiled model carries its
    plastic state (`set_bearing` sets the yield itself once the breakaway force is known)."""
    spec.joint("bearing").springyield = 1.0


#: The tendons of the bearing's Iwan element (``dissipation="physical"``).
BEARING_IWAN = "bearing/iwan_"


def add_bearing_friction(spec: mujoco.MjSpec, calibration: Calibration, *, yielding: bool) -> None:
    """The bearing as dry friction with presliding hysteresis (``dissipation="physical"``): an
    Iwan element on the bearing's slide (`rig.model.friction`), its presliding distance the
    calibration's (``bearing_friction``), its breakaway force mu times the friction test's load
    (`tilt_test_load_n`, applied by `set_bearing`). The slide itself has no spring and no dashpot."""
    b = calibration["bearing_friction"]
    add_iwan(
        spec,
        BEARING_IWAN,
        b["presliding_m"],
        int(b["jenkins_elements"]),
        yielding=yielding,
        joint="bearing",
    )


def set_bearing(m: mujoco.MjModel, d: mujoco.MjData, bearings: int) -> float:
    """The bearing about the settled state ``d``, in place; returns its breakaway force (N).

    The physical bearing (an Iwan element) breaks away at mu (by number of bearings) times the
    friction test's load (`tilt_test_load_n`). The stand-in's breakaway force is mu times the
    normal load in ``d`` (`normal_load`), as it was calibrated. A stuck
    ball bearing creeps a fixed presliding distance before it slides, so the presliding
    stiffness and damping (calibrated for ``reference_friction_n``, the friction force of the
    assembled car on one bearing) scale with that force: two bearings, or a larger tilting load,
    hold harder; the bare plate, loaded by nothing, is free. The spring is centred on ``d``
    (which stays an equilibrium). A yielding bearing (`make_yielding`, the frictional model)
    slides at the breakaway force, its yield the presliding distance; otherwise the spring stays
    elastic (the friction-free twin, the stuck limit).
    """
    bearing = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")
    if bearing < 0:
        return 0.0
    stiffness, damping, reference_friction, length = _presliding(m)
    dof, qadr = m.jnt_dofadr[bearing], m.jnt_qposadr[bearing]
    if iwan_in(m, BEARING_IWAN) is not None:  # dry friction: the Iwan element, nothing else
        breakaway = BEARING_MU[bearings] * tilt_test_load_n(m)
        m.jnt_stiffness[bearing] = 0.0
        m.dof_damping[dof] = 0.0
        set_iwan(m, d, BEARING_IWAN, breakaway)
        return float(breakaway)
    breakaway = BEARING_MU[bearings] * normal_load(m, d, float(length))
    scale = breakaway / reference_friction
    m.jnt_stiffness[bearing] = stiffness * scale
    m.qpos_spring[qadr] = d.qpos[qadr]
    m.dof_damping[dof] = damping * scale
    set_bearing_yield(m)
    return float(breakaway)


def set_bearing_yield(m: mujoco.MjModel) -> None:
    """A yielding bearing's yield: the presliding distance, the calibrated friction force over
    the calibrated stiffness, whatever this configuration's load scales them by (with no load
    the stiffness is 0 too: the plate is free). An elastic bearing (the twin) is left elastic."""
    bearing = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")
    if bearing < 0 or m.jnt_plasticadr[bearing] < 0:
        return
    stiffness, _, reference_friction, _ = _presliding(m)
    m.jnt_springyield[bearing] = reference_friction / stiffness


def breakaway_force_n(m: mujoco.MjModel) -> float:
    """The bearing's breakaway force (N): its Iwan element's (also in the friction-free twin,
    which is that element stuck), or the stand-in's presliding stiffness times its yield (0:
    elastic or absent)."""
    iwan = iwan_in(m, BEARING_IWAN)
    if iwan is not None:
        return iwan.breakaway_n
    bearing = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")
    return 0.0 if bearing < 0 else float(m.jnt_stiffness[bearing] * m.jnt_springyield[bearing])


def has_dry_friction(m: mujoco.MjModel) -> bool:
    """Whether ``m`` has an element that slides (a yielding spring or a Coulomb frictionloss)."""
    return bool(
        m.nplastic > 0 or np.any(m.dof_frictionloss > 0) or np.any(m.tendon_frictionloss > 0)
    )

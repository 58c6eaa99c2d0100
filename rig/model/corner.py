"""The 1/5-scale double-wishbone corner (models/mjcf/corner.xml) as an element of the rig: its
compliant arm and bracket joints, steering, coil-over and the emptied shock's stuck dry seal,
from the calibration and the configuration's options."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from fbs.analytic import SMALL_SCALE

from ..calibration import Calibration
from .constants import AXLE_END, DOF_AXES
from .friction import add_iwan, iwan_in, set_iwan
from .spec_tools import add_spatial, attach, load_spec, object_id, set_or_remove_joint, site_pos

__all__ = [
    "Corner",
    "MOTION_RATIO",
    "EMPTIED_SHOCK_DAMPING_N_S_PER_M",
    "SEAL_NODE_MASS_KG",
    "SEAL_IWAN",
    "set_shock_seal",
]

#: Coil-over length change per unit of hub travel relative to the sprung mass, at the design
#: pose, along the reduced twin's linkage shape (`rig.checks.reduced_quarter_car` measures it and
#: tests/test_rig_model.py guards this copy): about the lever ratio of the shock mount, 88 of the
#: arm's 120 mm, times the shock's 11 deg lean. It places the normal damper at the wheel.
MOTION_RATIO = 0.727
#: The spring (N/m) that holds the weightless seal node at its design place while the corner
#: settles, before the seal's own elements exist (any stiffness will do: nothing else acts on it).
SEAL_NODE_HOLD_N_PER_M = 1.0
#: The emptied shock's residual viscous damping at the shock (N s/m; its dry seal is a separate
#: element). Chosen: 2 % of the normal damper as the calibration first set it, with a motion
#: ratio of 0.824 later found stale (17.6 / 0.824^2 * 0.02); kept at that value because the
#: calibrated seal and bearing terms were fitted with it.
EMPTIED_SHOCK_DAMPING_N_S_PER_M = 0.5184
#: Table 4's suspension damping at the wheel (N s/m), the normal damper's.
NORMAL_DAMPING_AT_WHEEL_N_S_PER_M = SMALL_SCALE.suspension_damping_n_s_per_m
SEAL_NODE_MASS_KG = 0.001
#: The tendons of the emptied shock's dry seal as an Iwan element (``dissipation="physical"``).
SEAL_IWAN = "corner/seal_iwan_"


@dataclass(frozen=True)
class Corner:
    """The corner bolted to the bearing plate, with the configuration's spring, damper and
    reduction (``"none"``, ``"rigid_arms"``, ``"quarter_car"``). ``dissipation`` says what the
    emptied shock's seal is (`rig.model.options`); ``yielding``, whether its dry friction slides
    (the frictional rig) or stays stuck (the twin)."""

    calibration: Calibration
    spring_rate_n_per_m: float
    damper: str
    reduction: str
    dissipation: str = "stand_in"
    yielding: bool = True

    def add_to(self, spec: mujoco.MjSpec) -> None:
        corner = load_spec("corner.xml")
        calib = self.calibration
        # Compliant arm and bracket joints: rotational stiffness and damping set directly (the
        # calibrated values). In the reduced twins each arm is one rigid body (its parts welded
        # together) on a rigid bracket: the joints are removed.
        rigid = self.reduction != "none"
        for group in ("arm_joints", "arm_legs"):
            for name, p in calib[group].items():
                set_or_remove_joint(
                    corner,
                    name,
                    p["stiffness_n_m_per_rad"],
                    p["damping_n_m_s_per_rad"],
                    remove=rigid,
                )
        pitch = calib["bracket_mount"]["pitch"]
        set_or_remove_joint(
            corner,
            "bracket_pitch",
            pitch["stiffness_n_m_per_rad"],
            pitch["damping_n_m_s_per_rad"],
            remove=rigid,
        )
        corner.tendon("tierod").stiffness = [
            calib.value("corner", "tierod_stiffness_n_per_m"),
            0.0,
            0.0,
        ]
        if self.reduction == "quarter_car":
            corner.delete(corner.joint("kingpin"))  # steering locked: the tie rod has nothing to do
        coil = corner.tendon("coilover")
        coil.stiffness = [self.spring_rate_n_per_m, 0.0, 0.0]
        # Damping at the shock: "normal" reproduces the seed's c_s = 17.6 N s/m at the wheel
        # (Table 4) through the motion ratio (17.6 / MR^2 at the shock); "emptied" leaves the
        # seal's friction (the shock seal element) and a small residual viscous term.
        c_shock = (
            NORMAL_DAMPING_AT_WHEEL_N_S_PER_M / MOTION_RATIO**2
            if self.damper == "normal"
            else EMPTIED_SHOCK_DAMPING_N_S_PER_M
        )
        if self.damper == "emptied" and self.dissipation == "physical":
            c_shock = 0.0  # drained: the seal's dry friction is all that is left
        coil.damping = [c_shock, 0.0, 0.0]
        # Free length: the design-pose length plus the static compression for the sprung load
        # (refined by the preload solver).
        L_design = float(
            np.linalg.norm(site_pos(corner, "shock_top") - site_pos(corner, "shock_bottom"))
        )
        coil.springlength = [
            L_design + 12.6 / self.spring_rate_n_per_m,
            L_design + 12.6 / self.spring_rate_n_per_m,
        ]
        if self.damper == "emptied" and self.dissipation == "stand_in":
            _add_shock_seal(corner)
        # The axle bolt end on the hub carrier, for driving the suspension without its wheel.
        site = corner.body("upright").add_site()
        site.name = "axle_end"
        site.pos = list(AXLE_END)
        attach(spec.body("bearing_plate"), corner, "chassis", "corner/")
        for axis in DOF_AXES:
            spec.actuator(f"corner/f:hub:{axis}").refsite = "corner_frame"
        spec.actuator("corner/f:sprung:z").refsite = "corner_frame"
        if self.damper == "emptied" and self.dissipation == "physical":
            seal = calib["seal_friction"]
            add_iwan(
                spec,
                SEAL_IWAN,
                seal["presliding_m"],
                int(seal["jenkins_elements"]),
                yielding=self.yielding,
                sites=("corner/shock_bottom", "corner/shock_top"),
            )


def _add_shock_seal(corner: mujoco.MjSpec) -> None:
    """The emptied shock's dry seal, stuck: a standard linear solid along the shock axis.

    With the oil drained for the tests (§5.3.1) the shaft's O-rings run dry, and dry seal
    friction holds the shaft at a shaker's small amplitudes; what is left is the O-ring
    rubber's presliding shear compliance, viscoelastic like the foam. So the coil-over acts as
    a strut that is soft at the first vertical mode and stiff at the arm modes, and the lower
    arm flexes about the shock mount instead (Fig 97). Elements (values set by `set_shock_seal`
    once the corner has settled, so they carry no static load): a relaxed spring between the
    shock's ends and a Maxwell branch, a spring from the shaft to a 1 g node that slides along
    the shock axis in the shock body, damped against it.
    """
    top, bottom = site_pos(corner, "shock_top"), site_pos(corner, "shock_bottom")
    axis = (bottom - top) / np.linalg.norm(bottom - top)
    node = corner.body("chassis").add_body()
    node.name = "seal_node"
    node.mass = SEAL_NODE_MASS_KG
    node.pos = list(top)
    node.inertia = [1e-9, 1e-9, 1e-9]
    node.explicitinertial = True
    node.gravcomp = 1.0  # weightless
    j = node.add_joint()
    j.name = "seal_node"
    j.type = mujoco.mjtJoint.mjJNT_SLIDE
    j.axis = list(axis)
    # Until the seal is set, a spring holds the node at its design place, so that the static
    # solve has one equilibrium to find; `set_shock_seal` takes it out again.
    j.stiffness = [SEAL_NODE_HOLD_N_PER_M, 0.0, 0.0]
    site = node.add_site()
    site.name = "seal_node"
    for name, sites in (
        ("seal_static", ["shock_bottom", "shock_top"]),
        ("seal_maxwell", ["shock_bottom", "seal_node"]),
    ):
        add_spatial(corner, name, sites, stiffness=0.0, rgba=(0, 0, 0, 0))


def set_shock_seal(m: mujoco.MjModel, d: mujoco.MjData, calibration: Calibration) -> None:
    """Give the emptied shock's seal (if any) its terms, centred on the state ``d``: the dry
    friction's breakaway force (``dissipation="physical"``), or the stand-in's stiffness and
    damping."""
    if iwan_in(m, SEAL_IWAN) is not None:
        set_iwan(m, d, SEAL_IWAN, calibration.value("seal_friction", "breakaway_n"))
        return
    node = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "corner/seal_node")
    if node < 0:
        return
    mujoco.mj_forward(m, d)
    sc = calibration["shock_seal"]
    for name, k in (
        ("seal_static", sc["static_stiffness_n_per_m"]),
        ("seal_maxwell", sc["maxwell_stiffness_n_per_m"]),
    ):
        t = object_id(m, mujoco.mjtObj.mjOBJ_TENDON, f"corner/{name}")
        m.tendon_stiffness[t] = k
        m.tendon_lengthspring[t, :] = d.ten_length[t]
    m.dof_damping[m.jnt_dofadr[node]] = sc["maxwell_damping_n_s_per_m"]
    m.jnt_stiffness[node] = (
        0.0  # the hold of the build (`SEAL_NODE_HOLD_N_PER_M`) is gone: the seal holds it now
    )

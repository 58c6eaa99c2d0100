"""The rig's test hardware as elements that add themselves to a spec (as dm_control's
``Entity._build()`` / ``attach``): the shaker, the stinger, the excitation wire, the compression
spring support, ideal hub actuators and dead loads.

Each element is a frozen description; ``element.add_to(spec)`` puts it into a composed spec.
Values that live in the fixture files (models/mjcf/fixtures/) are read there.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from .constants import DOF_AXES, WHEEL_CENTRE
from .spec_tools import (
    add_length_sensors,
    add_spatial,
    attach,
    load_spec,
    numeric,
    object_id,
    site_actuator,
    site_pos,
)

__all__ = [
    "DRIVE_POINT_TEXT",
    "record_drive_point",
    "Shaker",
    "Stinger",
    "Wire",
    "SpringSupport",
    "HubActuators",
    "DeadLoad",
    "set_dead_load",
    "SpinSupport",
    "zero_spin_support",
    "SPIN_SUPPORT_DAMPING_TIME_S",
    "WIRE_PRETENSION_N",
    "SHAKER_BELOW_ROAD_M",
    "SHAKER_FORCE_RATING_N",
    "SHAKER_STROKE_PEAK_M",
    "SHAKER_ABOVE_HUB_M",
    "DEAD_LOAD_AXLE_ARM_M",
]

#: Pretension that keeps the wire taut when it excites the car or the suspension alone (N,
#: chosen). The wire's tension is the load-cell force, so a drive of amplitude A about a
#: pretension P leaves it slack once A > P. Twice the stated level (3 N,
#: `rig.study.measure.STATED_LEVEL_N`) leaves half the pretension for what a line's start and
#: the harmonics of sliding friction add (at a pretension equal to the level the tension would
#: touch zero on every cycle). It bears on the tire too (the wire-driven car's tire load;
#: `rig.matched_preload_n`).
WIRE_PRETENSION_N = 6.0
SHAKER_BELOW_ROAD_M = 0.30
SHAKER_ABOVE_HUB_M = 0.30
#: The VTS VG-100's ratings (the maker's published figures for the VG-100, quoted, not checked
#: against a sheet in this repository; the seed names the shaker only): 100 lbf sine force peak
#: and 1 inch of armature stroke, peak to peak. A test beyond either is invalid
#: (`rig.measure.readout.check_shaker`).
SHAKER_FORCE_RATING_N = 100 * 4.4482216152605
SHAKER_STROKE_PEAK_M = 0.5 * 0.0254
#: A `SpinSupport`'s damping over its stiffness (s): with 0.1 N m/rad the free wheel's rolling
#: sits near 0.55 Hz, damped about 50 % (chosen so: an undamped support mode would ring through
#: every line of a stepped sine and none would settle).
SPIN_SUPPORT_DAMPING_TIME_S = 0.3
#: Offset along the axle of the second point of a dead load (see `DeadLoad`).
DEAD_LOAD_AXLE_ARM_M = 0.02


@dataclass(frozen=True)
class Shaker:
    """The VTS VG-100 armature on its flexure with the drive point at ``drive_point`` (world),
    driving up, or down with ``down``."""

    drive_point: tuple
    down: bool = False

    def add_to(self, spec: mujoco.MjSpec) -> mujoco.MjsBody:
        shaker = load_spec("fixtures/shaker.xml")
        quat = (0, 1, 0, 0) if self.down else (1, 0, 0, 0)
        return attach(
            spec.worldbody, shaker, "armature", "shaker/", pos=self.drive_point, quat=quat
        )


#: The model's custom text naming the point the shaker drives (its output label's point): the
#: input label of a shaker-driven FRF is that point's z (`rig.measure.linear.drive_point_label`).
DRIVE_POINT_TEXT = "rig:drive_point"


def record_drive_point(spec: mujoco.MjSpec, point: str) -> None:
    """Name the driven point in the spec (a custom text), for the FRFs' input label."""
    text = spec.add_text()
    text.name = DRIVE_POINT_TEXT
    text.data = point


@dataclass(frozen=True)
class Stinger:
    """A stinger (``kind``: long, short, plastic) from a shaker straight below ``target_point``
    (on ``target_body``), as an axial spring (the load cell reads its force) and two lateral
    springs at the tip; its mass is split between its two ends. ``drive_point``: the output
    point the stinger drives (``hub``, or ``plate`` on the bare rig)."""

    kind: str
    target_body: str
    target_point: tuple
    drive_point: str = "hub"

    def add_to(self, spec: mujoco.MjSpec) -> None:
        record_drive_point(spec, self.drive_point)
        stinger = load_spec(f"fixtures/stinger_{self.kind}.xml")
        length = float(numeric(stinger, "length_m")[0])
        target = np.asarray(self.target_point, float)
        drive = target - np.array([0.0, 0.0, length])
        armature = Shaker(drive).add_to(spec)
        site = spec.body(self.target_body).add_site()
        site.name = "stinger_target"
        site.pos = list(target)
        for name, offset in (("stinger_x", (1.0, 0.0, length)), ("stinger_y", (0.0, 1.0, length))):
            anchor = armature.add_site()
            anchor.name = f"shaker/{name}_anchor"
            anchor.pos = list(offset)
            anchor.group = 4
        half_mass = 0.5 * float(numeric(stinger, "mass_kg")[0])
        armature.mass = armature.mass + half_mass
        tb = spec.body(self.target_body)
        tb.mass = tb.mass + half_mass
        add_spatial(
            spec,
            "stinger",
            ["shaker/drive", "stinger_target"],
            stiffness=float(numeric(stinger, "axial_stiffness_n_per_m")[0]),
            damping=float(numeric(stinger, "axial_damping_n_s_per_m")[0]),
            springlength=(length, length),
            rgba=(0.55, 0.56, 0.6, 1),
            width=0.001,
        )
        add_length_sensors(spec, "stinger")
        k_lat = float(numeric(stinger, "lateral_stiffness_n_per_m")[0])
        c_lat = float(numeric(stinger, "lateral_damping_n_s_per_m")[0])
        for name in ("stinger_x", "stinger_y"):
            add_spatial(
                spec,
                name,
                ["stinger_target", f"shaker/{name}_anchor"],
                stiffness=k_lat,
                damping=c_lat,
                springlength=(1.0, 1.0),
                rgba=(0, 0, 0, 0),
            )


@dataclass(frozen=True)
class Wire:
    """The excitation wire from a shaker straight below the road (or above, ``from_above``, at
    `SHAKER_ABOVE_HUB_M`) to ``target_site``; ``target`` is the point the shaker is placed under
    or over (m, world). A tension-only spring: zero force up to its slack length, then E A / L."""

    target_site: str
    from_above: bool = False
    target: tuple = tuple(WHEEL_CENTRE)

    def add_to(self, spec: mujoco.MjSpec) -> None:
        record_drive_point(spec, "hub")
        wire = load_spec("fixtures/wire.xml")
        ea = float(numeric(wire, "wire_ea_n")[0])
        c = float(numeric(wire, "wire_damping_n_s_per_m")[0])
        target = np.asarray(self.target, float)
        drive = (
            target + np.array([0, 0, SHAKER_ABOVE_HUB_M])
            if self.from_above
            else np.array([0, 0, -SHAKER_BELOW_ROAD_M])
        )
        Shaker(drive, down=self.from_above).add_to(spec)
        length = float(np.linalg.norm(target - drive))
        add_spatial(
            spec,
            "wire",
            ["shaker/drive", self.target_site],
            stiffness=ea / length,
            damping=c,
            springlength=(0.0, length),
            rgba=(0.9, 0.9, 0.95, 1),
            width=0.0005,
        )
        add_length_sensors(spec, "wire")


@dataclass(frozen=True)
class SpringSupport:
    """A compression spring on the road under the hub; its top holds the hub centre through a
    stiff ball joint made of three orthogonal pairs of springs (as the upper ball joint)."""

    def add_to(self, spec: mujoco.MjSpec) -> None:
        support = load_spec("fixtures/spring_support.xml")
        attach(spec.body("road"), support, "coil", "support/", pos=(0, 0, 0))
        top = site_pos(support, "top")
        upright = spec.body("corner/upright")
        for k, axis in enumerate("xyz"):
            for sign, tag in ((1.0, "p"), (-1.0, "n")):  # opposed pairs, as the upper ball joint
                site = upright.add_site()
                site.name = f"support_top_{axis}{tag}"
                offset = np.zeros(3)
                offset[k] = sign * 0.02
                site.pos = list(top + offset)
                add_spatial(
                    spec,
                    f"support_top_{axis}{tag}",
                    ["support/top", site.name],
                    stiffness=1e5,
                    damping=1.5,
                    springlength=(0.02, 0.02),
                    rgba=(0, 0, 0, 0),
                )


@dataclass(frozen=True)
class HubActuators:
    """Ideal force and moment actuators ``f:hub:<axis>`` at ``site``, fixed in the corner frame."""

    site: str

    def add_to(self, spec: mujoco.MjSpec) -> None:
        for k, axis in enumerate(DOF_AXES):
            site_actuator(spec, f"f:hub:{axis}", self.site, k)


def _dead_actuator(spec: mujoco.MjSpec, name: str, site: str, k: int) -> None:
    """A site actuator with gain 0 and a constant bias: a dead load set by `set_dead_load`."""
    a = site_actuator(spec, name, site, k)
    a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
    a.gainprm[0] = 0.0
    a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    a.biasprm[:3] = [0.0, 0.0, 0.0]
    a.ctrllimited = False


@dataclass(frozen=True)
class DeadLoad:
    """A constant wrench at ``site`` in corner-frame axes, with gain-0, affine-bias actuators, so
    it is part of the model and settle and linearisation see it without any control input.
    `set_dead_load` sets its components (the static wrench between tire and upright).

    The moment perpendicular to the axle (the site's y axis) is applied as a force at a second
    point on the axle, `DEAD_LOAD_AXLE_ARM_M` out, and its opposite at the site: a couple of
    fixed forces on the axle line. When the axle tilts, that moment stays perpendicular to it
    and does not turn with the wheel's spin, as the reaction of a wheel bearing does; a fixed
    moment would not, and its component along the tilted axle would be a spurious spin torque
    (|M| per radian of tilt), which breaks the additivity of tire and suspension."""

    site: str

    def add_to(self, spec: mujoco.MjSpec) -> None:
        for k, axis in enumerate(DOF_AXES):
            _dead_actuator(spec, f"dead_load:{axis}", self.site, k)
        s = spec.site(self.site)
        axle = np.zeros(9)
        mujoco.mju_quat2Mat(axle, np.asarray(s.quat, float))
        arm = s.parent.add_site()
        arm.name = f"{self.site.split('/')[-1]}_dead_load_arm"
        arm.pos = list(np.asarray(s.pos, float) + DEAD_LOAD_AXLE_ARM_M * axle.reshape(3, 3)[:, 1])
        arm.group = 4
        for k, axis in enumerate("xyz"):
            _dead_actuator(spec, f"dead_load:arm_{axis}", arm.name, k)


@dataclass(frozen=True)
class SpinSupport:
    """A torsion spring and damper about the axle (the site's y axis), from the wheel at ``site``
    to the rig: what a test of the free wheel needs to hold its rolling still. Under the car's
    hub wrench a free wheel's rolling is neutral at best (slightly unstable in the twin, a slow
    real pole pair): a time-domain test of it would drift away. A gain-0, affine-bias actuator
    (torque ``-k angle - c rate`` about the axle, the angle measured from the corner frame);
    `zero_spin_support` makes it carry no torque where the wheel starts. Its stiffness is known,
    so a test that measures the spin too can take it out again (`rig.study.measure`)."""

    site: str
    stiffness_n_m_per_rad: float

    @property
    def damping_n_m_s_per_rad(self) -> float:
        """`SPIN_SUPPORT_DAMPING_TIME_S` times the stiffness: a support mode that decays."""
        return SPIN_SUPPORT_DAMPING_TIME_S * self.stiffness_n_m_per_rad

    def add_to(self, spec: mujoco.MjSpec) -> None:
        a = site_actuator(spec, "spin_support", self.site, 4)
        a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        a.gainprm[0] = 0.0
        a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        a.biasprm[:3] = [0.0, -self.stiffness_n_m_per_rad, -self.damping_n_m_s_per_rad]
        a.ctrllimited = False


def zero_spin_support(m: mujoco.MjModel) -> None:
    """Shift a `SpinSupport`'s spring so that it carries no torque at the model's initial pose."""
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "spin_support")
    if i < 0:
        return
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    m.actuator_biasprm[i, 0] = -m.actuator_biasprm[i, 1] * d.actuator_length[i]


def set_dead_load(m: mujoco.MjModel, wrench, axle=None) -> None:
    """Set a `DeadLoad`'s actuators to ``wrench`` (force, moment about its site; corner frame).
    With ``axle`` (unit, corner frame), the moment's part perpendicular to it is the couple of
    the arm force F at the axle point and -F at the site: arm x F = M_perp."""
    force, moment = np.asarray(wrench[:3], float), np.asarray(wrench[3:], float)
    couple = np.zeros(3)
    if axle is not None:
        a = np.asarray(axle, float) / np.linalg.norm(axle)
        perpendicular = moment - (moment @ a) * a
        couple = np.cross(perpendicular, a) / DEAD_LOAD_AXLE_ARM_M
        moment = moment - perpendicular
    values = {
        **dict(zip(DOF_AXES, [*(force - couple), *moment])),
        **{f"arm_{k}": v for k, v in zip("xyz", couple)},
    }
    for name, value in values.items():
        m.actuator_biasprm[object_id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f"dead_load:{name}"), 0] = (
            value
        )

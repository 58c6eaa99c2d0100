"""Spec edits for what-if studies: pass one to ``rig.build(config, spec_edit=...)``.

The twin's freedoms live in models/mjcf; a study that asks "what if the rig had one more (or one
fewer)" edits the composed spec before it is compiled and settled, so the variant goes through
the same settling, preloads and linearisation as every configuration.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence

import mujoco

from ..errors import ConfigError, ModelDataError
from .build import build_spec
from .spec_tools import load_spec, numeric

__all__ = [
    "SpecEdit",
    "added_joint",
    "added_resonator",
    "chained",
    "moved_joint",
    "without_joints",
    "without_plate_tilt_and_bracket_rocking",
    "STEEL_E_PA",
    "STEEL_STINGERS",
    "stinger_length_m",
    "rod_lateral_stiffness_n_per_m",
    "steel_stinger_of_diameter",
    "SINGLE_BEARING_RAIL_AXIS",
    "single_bearing_turning_on_its_rail",
    "UPPER_BALL_JOINT_SITES",
    "caster_deg",
    "with_caster",
]

SpecEdit = Callable[[mujoco.MjSpec], None]


def without_joints(*names: str) -> SpecEdit:
    """An edit removing the named joints (the freedoms locked). A joint the configuration has
    already dropped (two bearings lock the plate's tilt; the reduced twins have rigid arms and
    bracket) is skipped; a name the full twin does not have either is refused when the edit
    runs."""

    def edit(spec: mujoco.MjSpec) -> None:
        for name in names:
            joint = spec.joint(name)
            if joint is not None:
                spec.delete(joint)
            elif name not in _full_twin_joints():
                raise ModelDataError(f"the spec has no joint {name!r} to remove")

    return edit


@functools.cache
def _full_twin_joints() -> frozenset[str]:
    """The joints of the assembled twin with every freedom in (one bearing, no reduction)."""
    spec, _ = build_spec("assembled")
    return frozenset(j.name for j in spec.joints)


#: The twin without the single bearing's fore-aft tilt (rig.xml ``plate_pitch``) and the
#: bracket's fore-aft rocking (corner.xml ``bracket_pitch``): the twin as it was before those two
#: 10-20 Hz freedoms were added, which the steer/spin and plate studies were written for.
without_plate_tilt_and_bracket_rocking = without_joints("plate_pitch", "corner/bracket_pitch")


def added_joint(
    body: str,
    name: str,
    axis: Sequence[float],
    pos: Sequence[float],
    *,
    stiffness: float,
    damping: float,
    slide: bool = False,
) -> SpecEdit:
    """An edit adding a hinge (or, with ``slide``, a slide joint) to ``body``: axis and position
    in the body frame (the corner frame for every body of the twin), restrained by a spring of
    ``stiffness`` (N m/rad or N/m) and a damper of ``damping`` (N m s/rad or N s/m) about its
    reference (zero) position."""
    if stiffness < 0 or damping < 0:
        raise ConfigError(
            f"joint {name!r}: stiffness and damping must be >= 0, got {stiffness}, {damping}"
        )

    def edit(spec: mujoco.MjSpec) -> None:
        _add_spring_joint(
            _body(spec, body, f"to add joint {name!r} to"),
            name,
            slide,
            axis,
            pos,
            stiffness,
            damping,
        )

    return edit


def _body(spec: mujoco.MjSpec, name: str, purpose: str) -> mujoco.MjsBody:
    """The spec's body ``name``, or a ValueError saying what it was wanted for."""
    body = spec.body(name)
    if body is None:
        raise ModelDataError(f"the spec has no body {name!r} {purpose}")
    return body


def _add_spring_joint(
    body: mujoco.MjsBody,
    name: str,
    slide: bool,
    axis: Sequence[float],
    pos: Sequence[float],
    stiffness: float,
    damping: float,
) -> None:
    """A hinge (or slide) joint on ``body`` with a spring and a damper about its zero position."""
    j = body.add_joint()
    j.name = name
    j.type = mujoco.mjtJoint.mjJNT_SLIDE if slide else mujoco.mjtJoint.mjJNT_HINGE
    j.axis, j.pos = [float(v) for v in axis], [float(v) for v in pos]
    j.stiffness = [float(stiffness), 0.0, 0.0]
    j.damping = [float(damping), 0.0, 0.0]


def added_resonator(
    parent: str,
    name: str,
    pos: Sequence[float],
    axis: Sequence[float],
    *,
    mass_kg: float,
    frequency_hz: float,
    damping_ratio: float,
) -> SpecEdit:
    """An edit hanging a point mass on ``parent`` by a slide joint along ``axis`` at ``pos`` (the
    parent's frame): a one-mode oscillator whose frequency with the parent held is
    ``frequency_hz`` and whose damping ratio is ``damping_ratio``. What-if studies use it for a
    mode the twin lacks, at the place it would act; the mass adds to the parent's side."""
    if mass_kg <= 0 or frequency_hz <= 0 or damping_ratio < 0:
        raise ConfigError(
            f"resonator {name!r}: mass and frequency must be > 0 and the damping ratio >= 0, "
            f"got {mass_kg}, {frequency_hz}, {damping_ratio}"
        )
    omega = 2.0 * math.pi * frequency_hz

    def edit(spec: mujoco.MjSpec) -> None:
        child = _body(spec, parent, f"to hang resonator {name!r} on").add_body()
        child.name = name
        child.pos = [float(v) for v in pos]
        child.mass = float(mass_kg)
        child.ipos = [
            0.0,
            0.0,
            0.0,
        ]  # the mass at the body's origin (unset, the compiler would place it elsewhere)
        child.inertia = [1e-9, 1e-9, 1e-9]
        child.explicitinertial = True
        _add_spring_joint(
            child,
            name,
            True,
            axis,
            (0.0, 0.0, 0.0),
            mass_kg * omega**2,
            2.0 * damping_ratio * mass_kg * omega,
        )

    return edit


def moved_joint(name: str, pos: Sequence[float]) -> SpecEdit:
    """An edit moving joint ``name`` (a hinge's axis, in its body's frame) to ``pos``."""

    def edit(spec: mujoco.MjSpec) -> None:
        joint = spec.joint(name)
        if joint is None:
            raise ModelDataError(f"the spec has no joint {name!r} to move")
        joint.pos = [float(v) for v in pos]

    return edit


def chained(*edits: SpecEdit) -> SpecEdit:
    """One edit applying ``edits`` in order."""

    def edit(spec: mujoco.MjSpec) -> None:
        for e in edits:
            e(spec)

    return edit


#: Steel's Young's modulus (Pa), the stinger files' value.
STEEL_E_PA = 2e11
#: The steel stingers (models/mjcf/fixtures/stinger_<kind>.xml); the third is 4 mm nylon.
STEEL_STINGERS = ("short", "long")


def stinger_length_m(kind: str) -> float:
    """The stinger's length (m), from its fixture file."""
    return float(numeric(load_spec(f"fixtures/stinger_{kind}.xml"), "length_m")[0])


def rod_lateral_stiffness_n_per_m(
    length_m: float, diameter_m: float, modulus_pa: float = STEEL_E_PA
) -> float:
    """A round rod clamped at the load cell whose tip slides sideways without turning:
    12 E I / L^3 (the stinger files' formula; the moment the rod puts on the hub is left out,
    as there)."""
    if length_m <= 0 or diameter_m <= 0 or modulus_pa <= 0:
        raise ConfigError(
            f"a rod needs a positive length, diameter and modulus, got {length_m}, "
            f"{diameter_m}, {modulus_pa}"
        )
    return 12 * modulus_pa * (math.pi * diameter_m**4 / 64) / length_m**3


def steel_stinger_of_diameter(kind: str, diameter_m: float) -> SpecEdit:
    """An edit making the steel stinger ``kind`` a rod of ``diameter_m`` sideways: its two
    lateral springs at `rod_lateral_stiffness_n_per_m`, their dashpots scaled alike (the same
    steel's loss), its mass and axial spring kept (the fixture's mass is several times a bare
    2 mm rod's, so it holds more than the rod). The configuration must have that
    stinger: its lateral springs are checked against the fixture file's."""
    if kind not in STEEL_STINGERS:
        raise ConfigError(f"stinger {kind!r} is not steel; the steel ones are {STEEL_STINGERS}")
    k = rod_lateral_stiffness_n_per_m(stinger_length_m(kind), diameter_m)
    k_file = float(
        numeric(load_spec(f"fixtures/stinger_{kind}.xml"), "lateral_stiffness_n_per_m")[0]
    )

    def edit(spec: mujoco.MjSpec) -> None:
        for name in ("stinger_x", "stinger_y"):
            tendon = spec.tendon(name)
            if tendon is None:
                raise ModelDataError(f"the spec has no {name!r}: it has no stinger to thin")
            if not math.isclose(tendon.stiffness[0], k_file, rel_tol=1e-9):
                raise ConfigError(
                    f"the configuration's stinger is not the {kind} one (its lateral spring is "
                    f"{tendon.stiffness[0]:g} N/m, the {kind} stinger's {k_file:g} N/m)"
                )
            loss_s = tendon.damping[0] / tendon.stiffness[0]
            tendon.stiffness = [k, 0.0, 0.0]
            tendon.damping = [k * loss_s, 0.0, 0.0]

    return edit


#: The single bearing's rail (rig.xml: the TWN8 block on the front rail): a point on it and its
#: direction, the corner frame.
SINGLE_BEARING_RAIL_AXIS = ((0.05, -0.215, 0.12), (0.0, 0.0, 1.0))


def single_bearing_turning_on_its_rail(
    stiffness_n_m_per_rad: float = 0.0, damping_n_m_s_per_rad: float = 1e-3
) -> SpecEdit:
    """An edit giving the single bearing the freedom a linear ball bushing has on its round
    rail, turning about it (the seed, §5.3.1: "rotation about the guide rail of the
    single-bearing system", which it tested by adding the second bearing, Figs 85-86), in place
    of its fore-aft tilt (rig.xml ``plate_pitch``, which a block of two bushings spaced along
    the rail holds stiffly). The turn is held by ``stiffness_n_m_per_rad`` (default none: the
    bushing's balls slide round the rail) and a light dashpot; what holds the plate then is
    the tire on the road and the stinger. Two bearings lock it: the edit is for one."""
    point, axis = SINGLE_BEARING_RAIL_AXIS
    add = added_joint(
        "bearing_plate",
        "plate_yaw",
        axis,
        point,
        stiffness=stiffness_n_m_per_rad,
        damping=damping_n_m_s_per_rad,
    )

    def edit(spec: mujoco.MjSpec) -> None:
        if spec.joint("plate_pitch") is None:
            raise ConfigError(
                "the single bearing's turn on its rail is for one bearing; this configuration "
                "has no single-bearing tilt to replace (two bearings lock both; the reduced "
                "twins have neither)"
            )
        without_joints("plate_pitch")(spec)
        add(spec)

    return edit


#: The upper ball joint's sites (the arm's ball, the upright's six spring ends around it and
#: the accelerometer on the arm's hub end), moved together when the joint moves.
UPPER_BALL_JOINT_SITES = (
    ("corner/ubj",)
    + tuple(f"corner/ubj_upright_{axis}{sign}" for axis in "xyz" for sign in "pn")
    + ("corner/acc_uca_hub",)
)


def _ball_joints(spec: mujoco.MjSpec) -> tuple:
    lower, upper = spec.site("corner/lbj"), spec.site("corner/ubj")
    if lower is None or upper is None:
        raise ModelDataError("the spec has no corner ball joints (corner/lbj, corner/ubj)")
    return lower.pos, upper.pos


def caster_deg(spec: mujoco.MjSpec) -> float:
    """The kingpin's caster (degrees): the lower-to-upper joint line's tilt back from vertical
    in the side view (positive with the upper joint behind the lower)."""
    lower, upper = _ball_joints(spec)
    return math.degrees(math.atan2(-(upper[0] - lower[0]), upper[2] - lower[2]))


def with_caster(angle_deg: float) -> SpecEdit:
    """An edit giving the kingpin ``angle_deg`` of caster: the upper ball joint moved fore-aft
    (with the upright's spring ends around it) until the lower-to-upper joint line tilts that
    far back, and the kingpin hinge along that line. The kingpin's inclination in the front
    view is kept; the arm's and the upright's geoms (drawing only) and inertias stay where
    they were (a shift of millimetres to a couple of centimetres). Caster is a hardpoint
    the seed does not give (corner.xml has 3.5 deg, chosen); through it the wheel's steer moves
    the axle bolt's end up and down."""
    if not -30.0 < angle_deg < 30.0:
        raise ConfigError(f"caster must be within +-30 deg, got {angle_deg}")

    def edit(spec: mujoco.MjSpec) -> None:
        kingpin = spec.joint("corner/kingpin")
        if kingpin is None:
            raise ModelDataError("the spec has no corner/kingpin to turn")
        lower, upper = _ball_joints(spec)
        height = upper[2] - lower[2]
        dx = lower[0] - height * math.tan(math.radians(angle_deg)) - upper[0]
        for name in UPPER_BALL_JOINT_SITES:
            site = spec.site(name)
            if site is None:
                raise ModelDataError(f"the spec has no {name!r} to move with the upper joint")
            site.pos = [site.pos[0] + dx, site.pos[1], site.pos[2]]
        line = [u - v for u, v in zip(spec.site("corner/ubj").pos, lower)]
        norm = math.sqrt(sum(c * c for c in line))
        kingpin.axis = [c / norm for c in line]

    return edit

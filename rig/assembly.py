"""Compose the rig's MJCF assemblies into test configurations with `mujoco.MjSpec`.

`build(config, **options)` returns a compiled `mujoco.MjModel` whose keyframe ``"settled"``
holds the static equilibrium under gravity and preloads (see `settled_data`). Every
configuration is an edit of one spec: a change to ``models/mjcf/corner.xml`` reaches them all.

Configurations (`configs()` lists them with their options):

* ``bare`` - the bearing plate alone on its rail, driven by a stinger (seed Fig 73).
* ``assembled`` - corner + tire on the road plate, driven at the axle bolt by a stinger or at
  the hub centre by the wire (Figs 75, 83); ``excitation="virtual"`` keeps only the ideal hub
  actuators.
* ``tire_only`` - the wheel and tire alone on the road, preloaded by the wire (Fig 93).
* ``suspension_only`` - the corner without its wheel, supported by the stinger (Fig 95), a
  compression spring with wire excitation (Fig 106), an overhead wire (the seed's proposal) or
  an ideal dead load equal to the tire's static force.

Modelling choices are documented in ``models/README.md``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

__all__ = [
    "ConfigError",
    "configs",
    "build",
    "build_spec",
    "settled_data",
    "settle",
    "MJCF_DIR",
    "CALIBRATION_FILE",
    "load_calibration",
    "tire_force",
    "bearing_normal_load",
]

REPO = Path(__file__).resolve().parent.parent
MJCF_DIR = REPO / "models" / "mjcf"
CALIBRATION_FILE = REPO / "models" / "calibration.json"

GRAVITY = 9.81
WHEEL_CENTRE = np.array([0.0, 0.0, 0.0885])
AXLE_END = np.array([0.0, 0.055, 0.0885])
BEARING_CENTRE = np.array([0.05, -0.215, 0.12])
#: Measured static friction coefficients of the bearing plate (seed §4.3).
BEARING_MU = {1: 0.013, 2: 0.057}
#: Pretension that keeps the wire taut when it excites the assembled car (chosen: 3 N).
WIRE_PRETENSION_N = 3.0
SHAKER_BELOW_ROAD_M = 0.30
SHAKER_ABOVE_HUB_M = 0.30


class ConfigError(ValueError):
    """Unknown configuration or option, or an option value out of range."""


@dataclass(frozen=True)
class Option:
    default: object
    choices: tuple | None = None
    bounds: tuple[float, float] | None = None
    help: str = ""

    def check(self, config: str, name: str, value):
        if self.choices is not None and value not in self.choices:
            raise ConfigError(
                f"{config}: option {name}={value!r} is not one of {', '.join(map(repr, self.choices))}"
            )
        if self.bounds is not None:
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
                raise ConfigError(f"{config}: option {name} must be a number; got {value!r}")
            lo, hi = self.bounds
            if not lo <= value <= hi:
                raise ConfigError(f"{config}: option {name}={value!r} is outside [{lo}, {hi}]")
        return value


_SUSPENSION = {
    "spring_rate_n_per_m": Option(1199.0, bounds=(824.0, 1538.0), help="coil rate; stock 1199, stiff 1538 (§4.2.1.1)"),
    "damper": Option("emptied", ("emptied", "normal"), help="shock damper emptied (as tested, §5.3.1) or normal"),
    "bearings": Option(1, (1, 2), help="linear ball bearings on the plate: 1 (mu 0.013) or 2 (mu 0.057)"),
    "friction": Option(True, (True, False), help="Coulomb bearing friction; False gives the friction-free linear twin"),
    "reduction": Option("none", ("none", "rigid_arms", "quarter_car"), help="'rigid_arms': the arms' bend and twist joints removed; 'quarter_car': also the steering and the wheel's spin locked, leaving the two-mass model's motions (issue 3's reduced model)"),
}
_STINGER = Option("long", ("long", "short", "plastic"), help="stinger: long steel (original), short steel, plastic")
#: Tire design variants (issue 6 sweeps): factors on the chosen tire's parameters.
_TIRE_SCALES = {
    "tire_static_scale": Option(1.0, bounds=(0.3, 3.0), help="factor on the static curve (Eq 141) of the tire"),
    "tire_dynamic_scale": Option(1.0, bounds=(0.1, 5.0), help="factor on the foam's Maxwell stiffness (the dynamic stiffening)"),
    "tire_damping_scale": Option(1.0, bounds=(0.1, 10.0), help="factor on the foam's Maxwell damping"),
    "tread_scale": Option(1.0, bounds=(0.1, 10.0), help="factor on the tread's fore-aft and lateral stiffness"),
    "wheel_mass_scale": Option(1.0, bounds=(0.5, 2.0), help="factor on the wheel-and-tire mass and inertia"),
}
TIRE_SCALE_OPTIONS = tuple(_TIRE_SCALES)

_CONFIGS: dict[str, tuple[str, dict[str, Option]]] = {
    "bare": ("bearing plate alone, driven by a stinger (Fig 73)", {
        "stinger": _STINGER,
        "bearings": _SUSPENSION["bearings"],
        "friction": _SUSPENSION["friction"],
    }),
    "assembled": ("corner + tire on the road plate (Figs 75, 83)", {
        "excitation": Option("stinger", ("stinger", "wire", "virtual"), help="stinger at the axle bolt, wire at the hub centre, or ideal hub actuators only"),
        "stinger": _STINGER,
        "tire": Option("stock", ("stock", "soft")),
        **_SUSPENSION,
        **_TIRE_SCALES,
    }),
    "tire_only": ("wheel and tire alone on the road, wire-preloaded (Fig 93)", {
        "tire": Option("stock", ("stock", "soft")),
        "excitation": Option("wire", ("wire", "virtual"), help="wire preload and drive, or an ideal dead-load preload with hub actuators"),
        "preload_n": Option(None, help="wire tension (N); default: the assembled car's static tire load less the wheel's weight (matched_preload_n gives the wire-driven car's)"),
        **_TIRE_SCALES,
    }),
    "suspension_only": ("corner without its wheel (Figs 95, 106; overhead wire)", {
        "support": Option("stinger", ("stinger", "spring", "overhead_wire", "dead_load"), help="what carries the tire's static load at the hub"),
        "static_wrench": Option("support", ("support", "tire"), help="'tire': ideal hub actuators add what the support cannot carry of the tire's static wrench (fore-aft and lateral force, moments), so the corner sits in the car's pose"),
        "stinger": _STINGER,
        **_SUSPENSION,
    }),
}


def configs() -> dict[str, dict]:
    """The configurations, each with a description and its options (default, choices, bounds)."""
    return {
        name: {
            "description": desc,
            "options": {k: {"default": o.default, "choices": o.choices, "bounds": o.bounds, "help": o.help} for k, o in opts.items()},
        }
        for name, (desc, opts) in _CONFIGS.items()
    }


def resolve_options(config: str, overrides: dict) -> dict:
    """Defaults merged with ``overrides``; unknown configs and options raise `ConfigError`."""
    if config not in _CONFIGS:
        raise ConfigError(f"unknown configuration {config!r}; valid: {', '.join(_CONFIGS)}")
    opts = _CONFIGS[config][1]
    for key in overrides:
        if key not in opts:
            raise ConfigError(f"{config}: unknown option {key!r}; valid: {', '.join(opts)}")
    out = {k: o.default for k, o in opts.items()}
    out.update(overrides)
    for k, o in opts.items():
        if k == "preload_n":
            if out[k] is not None and (not isinstance(out[k], (int, float)) or out[k] < 0):
                raise ConfigError(f"{config}: option preload_n must be a non-negative number of N; got {out[k]!r}")
            continue
        if (k == "spring_rate_n_per_m" or k in _TIRE_SCALES) and isinstance(out[k], int) and not isinstance(out[k], bool):
            out[k] = float(out[k])
        o.check(config, k, out[k])
    return out


# ----------------------------------------------------------------------------- calibration
def load_calibration(path: Path | None = None) -> dict:
    """The calibrated parameters (``models/calibration.json``)."""
    return json.loads(Path(path or CALIBRATION_FILE).read_text())


# ----------------------------------------------------------------------------- spec helpers
def _spec(name: str) -> mujoco.MjSpec:
    spec = mujoco.MjSpec.from_file(str(MJCF_DIR / name))
    # Deep-copy children on attach: by default MjSpec attaches by reference, and a child spec
    # that goes out of scope then leaves the parent with dangling pointers (heap corruption).
    spec.copy_during_attach = True
    return spec


def _custom(spec: mujoco.MjSpec, name: str) -> np.ndarray:
    return np.array(spec.numeric(name).data, dtype=float)


def _site_pos(spec: mujoco.MjSpec, name: str) -> np.ndarray:
    return np.array(spec.site(name).pos, dtype=float)


def fit_ramps(coeffs_n_mm: np.ndarray, range_mm: tuple[float, float], n_segments: int):
    """Thresholds (m) and stiffnesses (N/m) of ramps ``sum k_i max(0, d - d_i)`` fitting F(d).

    The breakpoints are spaced evenly; the stiffnesses solve a least-squares fit of the cubic on
    a fine grid, so the piecewise-linear curve stays within a fraction of a newton of it.
    """
    lo, hi = range_mm
    d_i = np.linspace(lo, hi, n_segments + 1)[:-1]
    d = np.linspace(lo, hi, 400)
    F = np.polyval(coeffs_n_mm, d)
    A = np.maximum(0.0, d[:, None] - d_i[None, :])
    k_n_per_mm, *_ = np.linalg.lstsq(A, F, rcond=None)
    return d_i * 1e-3, k_n_per_mm * 1e3


def _add_spatial(spec, name, sites, *, stiffness, damping=0.0, springlength=None, rgba=None, width=0.0005):
    t = spec.add_tendon()
    t.name = name
    t.stiffness = [stiffness, 0.0, 0.0]
    t.damping = [damping, 0.0, 0.0]
    if springlength is not None:
        t.springlength = list(springlength)
    if rgba is not None:
        t.rgba = list(rgba)
    t.width = width
    for s in sites:
        t.wrap_site(s)
    return t


#: Coil-over length change per unit of hub travel relative to the sprung mass, at the design
#: pose, along the reduced twin's linkage shape: `rig.checks.reduced_quarter_car` measures 0.727
#: (tests/test_rig_model.py guards this copy). About the lever ratio of the shock mount, 88 of
#: the arm's 120 mm, times the shock's 11 deg lean. It places the normal damper at the wheel.
MOTION_RATIO = 0.727
#: The emptied shock's residual viscous damping at the shock (N s/m; its dry seal is a separate
#: element, `_add_shock_seal`). Chosen: 2 % of the normal damper as the calibration first set
#: it, with a motion ratio of 0.824 later found stale (17.6 / 0.824^2 * 0.02); kept at that
#: value because the calibrated seal and bearing terms were fitted with it.
EMPTIED_SHOCK_DAMPING_N_S_PER_M = 0.5184

# ----------------------------------------------------------------------------- assembly
def _attach(parent_body: mujoco.MjsBody, child: mujoco.MjSpec, body: str, prefix: str, pos=(0, 0, 0), quat=(1, 0, 0, 0)):
    frame = parent_body.add_frame()
    frame.pos = list(pos)
    frame.quat = list(quat)
    return frame.attach_body(child.body(body), prefix, "")


def _add_corner(spec: mujoco.MjSpec, options: dict, calib: dict) -> None:
    corner = _spec("corner.xml")
    # Compliant arm and bracket joints: rotational stiffness and damping set directly (the
    # calibrated values in models/calibration.json). In the reduced twins each arm is one rigid
    # body (its parts welded together) on a rigid bracket: the joints are removed.
    rigid = options["reduction"] != "none"
    for name, p in calib["arm_joints"].items():
        _set_or_remove_joint(corner, name, p["stiffness_n_m_per_rad"], p["damping_n_m_s_per_rad"], remove=rigid)
    pitch = calib["bracket_mount"]["pitch"]
    _set_or_remove_joint(corner, "bracket_pitch", pitch["stiffness_n_m_per_rad"], pitch["damping_n_m_s_per_rad"], remove=rigid)
    joints = calib.get("corner", {})
    if "ubj_stiffness_n_per_m" in joints:  # per axis, shared by each opposed pair
        for a in "xyz":
            for t in "pn":
                corner.tendon(f"ubj_{a}{t}").stiffness = [0.5 * joints["ubj_stiffness_n_per_m"], 0.0, 0.0]
    if "tierod_stiffness_n_per_m" in joints:
        corner.tendon("tierod").stiffness = [joints["tierod_stiffness_n_per_m"], 0.0, 0.0]
    if options["reduction"] == "quarter_car":
        corner.delete(corner.joint("kingpin"))  # steering locked: the tie rod has nothing to do
    coil = corner.tendon("coilover")
    coil.stiffness = [options["spring_rate_n_per_m"], 0.0, 0.0]
    # Damping at the shock: "normal" reproduces the seed's c_s = 17.6 N s/m at the wheel
    # (Table 4) through the motion ratio (17.6 / MR^2 at the shock); "emptied" leaves the
    # seal's friction (the shock seal element) and a small residual viscous term.
    c_shock = 17.6 / MOTION_RATIO**2 if options["damper"] == "normal" else EMPTIED_SHOCK_DAMPING_N_S_PER_M
    coil.damping = [c_shock, 0.0, 0.0]
    # Free length: the design-pose length plus the static compression for the sprung load
    # (refined by the settle loop in build()).
    L_design = float(np.linalg.norm(_site_pos(corner, "shock_top") - _site_pos(corner, "shock_bottom")))
    coil.springlength = [L_design + 12.6 / options["spring_rate_n_per_m"], L_design + 12.6 / options["spring_rate_n_per_m"]]
    if options["damper"] == "emptied":
        _add_shock_seal(corner)
    # The axle bolt end on the hub carrier, for driving the suspension without its wheel.
    site = corner.body("upright").add_site()
    site.name = "axle_end"
    site.pos = list(AXLE_END)
    _attach(spec.body("bearing_plate"), corner, "chassis", "corner/")
    for axis in ("x", "y", "z", "rx", "ry", "rz"):
        spec.actuator(f"corner/f:hub:{axis}").refsite = "corner_frame"


SEAL_NODE_MASS_KG = 0.001


def _add_shock_seal(corner: mujoco.MjSpec) -> None:
    """The emptied shock's dry seal, stuck: a standard linear solid along the shock axis.

    With the oil drained for the tests (§5.3.1) the shaft's O-rings run dry, and dry seal
    friction holds the shaft at a shaker's small amplitudes; what is left is the O-ring
    rubber's presliding shear compliance, viscoelastic like the foam. So the coil-over acts as
    a strut that is soft at the first vertical mode and stiff at the arm modes, and the lower
    arm flexes about the shock mount instead (Fig 97). Elements (values set by `rig.build`
    once the corner has settled, so they carry no static load): a relaxed spring between the
    shock's ends and a Maxwell branch, a spring from the shaft to a 1 g node that slides along
    the shock axis in the shock body, damped against it.
    """
    top, bottom = _site_pos(corner, "shock_top"), _site_pos(corner, "shock_bottom")
    axis = (bottom - top) / np.linalg.norm(bottom - top)
    node = corner.body("chassis").add_body()
    node.name = "seal_node"
    node.mass = SEAL_NODE_MASS_KG
    node.pos = list(top)
    node.inertia = [1e-9, 1e-9, 1e-9]
    node.explicitinertial = True
    node.gravcomp = 1.0  # weightless: nothing holds it before the seal is set
    j = node.add_joint()
    j.name = "seal_node"
    j.type = mujoco.mjtJoint.mjJNT_SLIDE
    j.axis = list(axis)
    site = node.add_site()
    site.name = "seal_node"
    for name, sites in (("seal_static", ["shock_bottom", "shock_top"]), ("seal_maxwell", ["shock_bottom", "seal_node"])):
        _add_spatial(corner, name, sites, stiffness=0.0, rgba=(0, 0, 0, 0))


def _set_shock_seal(m: mujoco.MjModel, d: mujoco.MjData, calib: dict) -> None:
    """Give the stuck seal (if any) its stiffness and damping, centred on the state ``d``."""
    node = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "corner/seal_node")
    if node < 0:
        return
    mujoco.mj_forward(m, d)
    sc = calib["shock_seal"]
    for name, k in (("seal_static", sc["static_stiffness_n_per_m"]), ("seal_maxwell", sc["maxwell_stiffness_n_per_m"])):
        t = _id(m, mujoco.mjtObj.mjOBJ_TENDON, f"corner/{name}")
        m.tendon_stiffness[t] = k
        m.tendon_lengthspring[t, :] = d.ten_length[t]
    m.dof_damping[m.jnt_dofadr[node]] = sc["maxwell_damping_n_s_per_m"]


TIRE_SIDES = ("left", "right")
#: Distance of the tire's tendon anchors. A compressed strut of length L has a lateral
#: stiffness of -P / L; at 1 m that is -20 N/m under the car's weight, enough to make a free
#: wheel roll away on a dead load. At 10 km it is -0.002 N/m (a free wheel on a dead load then
#: drifts with an e-folding time of tens of seconds), and lengths still resolve 1e-12 m.
TIRE_ANCHOR_M = 1.0e4


def _add_tire(spec: mujoco.MjSpec, variant: str, free: bool, calib: dict, scales: dict | None = None, lock_spin: bool = False) -> None:
    """Attach the wheel (spin hinge on the upright, welded with ``lock_spin``, or free) and its
    tendons to the road plate.

    ``scales`` holds the tire-variant factors (`TIRE_SCALE_OPTIONS`, default 1)."""
    tire = _spec(f"tire_{variant}.xml")
    scales = {k: float((scales or {}).get(k, 1.0)) for k in _TIRE_SCALES}
    factor = {"maxwell_stiffness_n_per_m": scales["tire_dynamic_scale"], "maxwell_damping_n_s_per_m": scales["tire_damping_scale"],
              "tread_x_stiffness_n_per_m": scales["tread_scale"], "tread_y_stiffness_n_per_m": scales["tread_scale"]}

    def value(key):
        return factor.get(key, 1.0) * float(calib.get(f"tire_{variant}", {}).get(key, _custom(tire, key)[0]))

    k_maxwell, c_maxwell = value("maxwell_stiffness_n_per_m"), value("maxwell_damping_n_s_per_m")
    for side in TIRE_SIDES:
        tire.joint(f"foam_{side}").damping = [0.5 * c_maxwell, 0.0, 0.0]
    # A stiffer or softer static curve keeps the design pose: the ramps are placed for the
    # scaled curve's deflection under the car's weight.
    coeffs = _custom(tire, "static_curve_n_mm") * scales["tire_static_scale"]
    lo, hi = _custom(tire, "static_range_mm")
    n = int(_custom(tire, "static_segments")[0])
    d_i, k_i = fit_ramps(coeffs, (lo, _centred_range_mm(coeffs, lo, hi, n)), n)
    axle = {side: _site_pos(tire, f"axle_{side}") for side in TIRE_SIDES}
    patch = {n: _site_pos(tire, n) for n in ("patch", "patch_left", "patch_right")}
    rim = tire.body("wheel")
    rim.mass = rim.mass * scales["wheel_mass_scale"]
    rim.inertia = [x * scales["wheel_mass_scale"] for x in rim.inertia]
    parent = spec.worldbody if free else spec.body("corner/upright")
    wheel = _attach(parent, tire, "wheel", "tire/")
    if free:
        wheel.add_freejoint().name = "tire/free"
    elif not lock_spin:  # locked: welded to the upright
        j = wheel.add_joint()
        j.name = "tire/spin"
        j.type = mujoco.mjtJoint.mjJNT_HINGE
        j.pos = list(WHEEL_CENTRE)
        j.axis = [0.0, 1.0, 0.0]
        # No bearing drag (tire_*.xml: no resistance to spin, as on a real wheel). A drag here
        # would also belong to neither subsystem: the tire alone and the suspension alone
        # coupled on the hub would lose it (a 1e-5 N m s/rad drag broke additivity by 2.7e-4).
        j.damping = [0.0, 0.0, 0.0]
    road = spec.body("road")

    def anchor(name, pos):
        site = road.add_site()
        site.name = f"tire/{name}"
        site.pos = list(pos)
        site.group = 4
        return site.name

    # Radial path on the axle line, each side carrying half: compression-only ramps (static
    # curve) and the Maxwell branch. At the design pose every strut is L long; a ramp starting
    # at deflection d_i engages below L + d0 - d_i, where d0 is the design deflection.
    L = TIRE_ANCHOR_M
    d0 = _design_deflection_m(coeffs)
    for side, pos in axle.items():
        below = anchor(f"below_{side}", pos - np.array([0.0, 0.0, L]))
        for i, (d, k) in enumerate(zip(d_i, k_i)):
            _add_spatial(spec, f"tire/static_{side}_{i}", [f"tire/axle_{side}", below],
                         stiffness=0.5 * k, springlength=(L + d0 - d, 10.0 * L), rgba=(0, 0, 0, 0))
        _add_spatial(spec, f"tire/maxwell_{side}", [f"tire/node_{side}", below],
                     stiffness=0.5 * k_maxwell, springlength=(L, L), rgba=(0, 0, 0, 0))
    # Tread shear at the patch (material points of the spinning wheel).
    for side in TIRE_SIDES:
        ahead = anchor(f"ahead_{side}", patch[f"patch_{side}"] + np.array([L, 0.0, 0.0]))
        _add_spatial(spec, f"tire/tread_x_{side}", [f"tire/patch_{side}", ahead],
                     stiffness=0.5 * value("tread_x_stiffness_n_per_m"),
                     damping=0.5 * value("tread_x_damping_n_s_per_m"), springlength=(L, L), rgba=(0, 0, 0, 0))
    beside = anchor("beside", patch["patch"] + np.array([0.0, L, 0.0]))
    _add_spatial(spec, "tire/tread_y", ["tire/patch", beside], stiffness=value("tread_y_stiffness_n_per_m"),
                 damping=value("tread_y_damping_n_s_per_m"), springlength=(L, L), rgba=(0, 0, 0, 0))


def _centred_range_mm(coeffs_n_mm, lo: float, hi: float, n_segments: int) -> float:
    """The upper end of the ramp range, moved from ``hi`` by less than half a segment so that the
    design deflection sits mid-segment: the car's static point is then half a segment (about
    0.25 mm) from the nearest kink of the piecewise-linear curve, not by chance a few um (16.6 um
    with the nominal 0-7.5 mm grid), and the linearisation holds to that amplitude."""
    d0 = 1e3 * _design_deflection_m(coeffs_n_mm) - lo
    h = (hi - lo) / n_segments
    j = max(0, int(round(d0 / h - 0.5)))
    return lo + n_segments * d0 / (j + 0.5)


def _design_deflection_m(coeffs_n_mm) -> float:
    """Deflection (m) of the design pose: the static curve at the car's weight."""
    load = (1.257 + 0.848) * GRAVITY
    roots = np.roots(np.asarray(coeffs_n_mm, float) - np.array([0, 0, 0, load]))
    real = sorted(r.real for r in roots if abs(r.imag) < 1e-9 and r.real > 0)
    return real[0] * 1e-3


def _add_shaker(spec: mujoco.MjSpec, drive_point, *, down: bool = False) -> mujoco.MjsBody:
    shaker = _spec("fixtures/shaker.xml")
    quat = (0, 1, 0, 0) if down else (1, 0, 0, 0)
    return _attach(spec.worldbody, shaker, "armature", "shaker/", pos=drive_point, quat=quat)


def _add_stinger(spec: mujoco.MjSpec, kind: str, target_body: str, target_point) -> None:
    """Shaker below ``target_point`` and the stinger as axial + lateral springs to it."""
    stinger = _spec(f"fixtures/stinger_{kind}.xml")
    length = float(_custom(stinger, "length_m")[0])
    target = np.asarray(target_point, float)
    drive = target - np.array([0.0, 0.0, length])
    armature = _add_shaker(spec, drive)
    site = spec.body(target_body).add_site()
    site.name = "stinger_target"
    site.pos = list(target)
    for name, offset in (("stinger_x", (1.0, 0.0, length)), ("stinger_y", (0.0, 1.0, length))):
        anchor = armature.add_site()
        anchor.name = f"shaker/{name}_anchor"
        anchor.pos = list(offset)
        anchor.group = 4
    half_mass = 0.5 * float(_custom(stinger, "mass_kg")[0])
    armature.mass = armature.mass + half_mass
    tb = spec.body(target_body)
    tb.mass = tb.mass + half_mass
    _add_spatial(spec, "stinger", ["shaker/drive", "stinger_target"],
                 stiffness=float(_custom(stinger, "axial_stiffness_n_per_m")[0]),
                 damping=float(_custom(stinger, "axial_damping_n_s_per_m")[0]),
                 springlength=(length, length), rgba=(0.55, 0.56, 0.6, 1), width=0.001)
    _add_length_sensors(spec, "stinger")
    k_lat = float(_custom(stinger, "lateral_stiffness_n_per_m")[0])
    c_lat = float(_custom(stinger, "lateral_damping_n_s_per_m")[0])
    for name in ("stinger_x", "stinger_y"):
        _add_spatial(spec, name, ["stinger_target", f"shaker/{name}_anchor"], stiffness=k_lat,
                     damping=c_lat, springlength=(1.0, 1.0), rgba=(0, 0, 0, 0))


def _add_wire(spec: mujoco.MjSpec, target_site: str, *, from_above: bool, target=WHEEL_CENTRE) -> None:
    """The wire from a shaker straight below the road (or above, at ``SHAKER_ABOVE_HUB_M``) to
    ``target_site``; ``target`` is the point the shaker is placed under or over (m, world)."""
    wire = _spec("fixtures/wire.xml")
    ea = float(_custom(wire, "wire_ea_n")[0])
    c = float(_custom(wire, "wire_damping_n_s_per_m")[0])
    target = np.asarray(target, float)
    drive = target + np.array([0, 0, SHAKER_ABOVE_HUB_M]) if from_above else np.array([0, 0, -SHAKER_BELOW_ROAD_M])
    _add_shaker(spec, drive, down=from_above)
    length = float(np.linalg.norm(target - drive))
    # Tension-only: zero force up to the slack length, then E A / L per metre of stretch.
    _add_spatial(spec, "wire", ["shaker/drive", target_site], stiffness=ea / length, damping=c,
                 springlength=(0.0, length), rgba=(0.9, 0.9, 0.95, 1), width=0.0005)
    _add_length_sensors(spec, "wire")


def _add_length_sensors(spec: mujoco.MjSpec, tendon: str) -> None:
    """Length and rate of the load-cell element: its force is k (L - L0) + c dL/dt."""
    for kind, stype in (("len", mujoco.mjtSensor.mjSENS_TENDONPOS), ("rate", mujoco.mjtSensor.mjSENS_TENDONVEL)):
        sensor = spec.add_sensor()
        sensor.name = f"{kind}:{tendon}"
        sensor.type = stype
        sensor.objtype = mujoco.mjtObj.mjOBJ_TENDON
        sensor.objname = tendon


def _add_spring_support(spec: mujoco.MjSpec) -> None:
    """Compression spring on the road under the hub; its top holds the hub centre through a
    stiff ball joint made of three orthogonal springs (as the upper ball joint)."""
    support = _spec("fixtures/spring_support.xml")
    _attach(spec.body("road"), support, "coil", "support/", pos=(0, 0, 0))
    top = _site_pos(support, "top")
    upright = spec.body("corner/upright")
    for k, axis in enumerate("xyz"):
        for sign, tag in ((1.0, "p"), (-1.0, "n")):  # opposed pairs, as the upper ball joint
            site = upright.add_site()
            site.name = f"support_top_{axis}{tag}"
            offset = np.zeros(3)
            offset[k] = sign * 0.02
            site.pos = list(top + offset)
            _add_spatial(spec, f"support_top_{axis}{tag}", ["support/top", site.name], stiffness=1e5, damping=1.5,
                         springlength=(0.02, 0.02), rgba=(0, 0, 0, 0))


DOF_AXES = ("x", "y", "z", "rx", "ry", "rz")


#: Offset along the axle of the second point of a dead load (see `_add_dead_load`).
DEAD_LOAD_AXLE_ARM_M = 0.02


def _site_actuator(spec: mujoco.MjSpec, name: str, site: str, k: int) -> mujoco.MjsActuator:
    """A force (k < 3) or moment along corner-frame axis k at ``site``: its direction is fixed
    in the corner frame however the site moves."""
    a = spec.add_actuator()
    a.name = name
    a.trntype = mujoco.mjtTrn.mjTRN_SITE
    a.target = site
    a.refsite = "corner_frame"
    gear = [0.0] * 6
    gear[k] = 1.0
    a.gear = gear
    return a


def _dead_actuator(spec: mujoco.MjSpec, name: str, site: str, k: int) -> None:
    """A `_site_actuator` with gain 0 and a constant bias: a dead load set by `_set_dead_load`."""
    a = _site_actuator(spec, name, site, k)
    a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
    a.gainprm[0] = 0.0
    a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    a.biasprm[:3] = [0.0, 0.0, 0.0]
    a.ctrllimited = False


def _add_dead_load(spec: mujoco.MjSpec, site: str) -> None:
    """A constant wrench at ``site`` in corner-frame axes, with gain-0, affine-bias actuators, so
    it is part of the model and settle and linearisation see it without any control input.
    build() sets its components (the static wrench between tire and upright).

    The moment perpendicular to the axle (the site's y axis) is applied as a force at a second
    point on the axle, ``DEAD_LOAD_AXLE_ARM_M`` out, and its opposite at the site: a couple of
    fixed forces on the axle line. When the axle tilts, that moment stays perpendicular to it
    and does not turn with the wheel's spin, as the reaction of a wheel bearing does; a fixed
    moment would not, and its component along the tilted axle would be a spurious spin torque
    (|M| per radian of tilt: 0.045 N m/rad with the car's camber moment), which broke the
    additivity of tire and suspension."""
    for k, axis in enumerate(DOF_AXES):
        _dead_actuator(spec, f"dead_load:{axis}", site, k)
    s = spec.site(site)
    axle = np.zeros(9)
    mujoco.mju_quat2Mat(axle, np.asarray(s.quat, float))
    arm = s.parent.add_site()
    arm.name = f"{site.split('/')[-1]}_dead_load_arm"
    arm.pos = list(np.asarray(s.pos, float) + DEAD_LOAD_AXLE_ARM_M * axle.reshape(3, 3)[:, 1])
    arm.group = 4
    for k, axis in enumerate("xyz"):
        _dead_actuator(spec, f"dead_load:arm_{axis}", arm.name, k)


def _set_dead_load(m: mujoco.MjModel, wrench, axle=None) -> None:
    """Set a dead load's actuators to ``wrench`` (force, moment about its site; corner frame).
    With ``axle`` (unit, corner frame), the moment's part perpendicular to it is the couple of
    the arm force F at the axle point and -F at the site: arm x F = M_perp."""
    force, moment = np.asarray(wrench[:3], float), np.asarray(wrench[3:], float)
    couple = np.zeros(3)
    if axle is not None:
        a = np.asarray(axle, float) / np.linalg.norm(axle)
        perpendicular = moment - (moment @ a) * a
        couple = np.cross(perpendicular, a) / DEAD_LOAD_AXLE_ARM_M
        moment = moment - perpendicular
    values = {**dict(zip(DOF_AXES, [*(force - couple), *moment])), **{f"arm_{k}": v for k, v in zip("xyz", couple)}}
    for name, value in values.items():
        m.actuator_biasprm[_id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f"dead_load:{name}"), 0] = value


def _add_hub_actuators(spec: mujoco.MjSpec, site: str) -> None:
    for k, axis in enumerate(DOF_AXES):
        _site_actuator(spec, f"f:hub:{axis}", site, k)


def _set_or_remove_joint(spec: mujoco.MjSpec, name: str, stiffness: float, damping: float, *, remove: bool) -> None:
    """A compliant joint's spring and damper (N m/rad and N m s/rad, or N/m and N s/m for a
    slide), or, with ``remove``, the joint deleted: the freedom locked."""
    joint = spec.joint(name)
    if joint is None:
        raise ValueError(f"models/mjcf has no joint {name!r} (models/calibration.json names it)")
    if remove:
        spec.delete(joint)
        return
    joint.stiffness = [float(stiffness), 0.0, 0.0]
    joint.damping = [float(damping), 0.0, 0.0]


def _set_plate_tilt(spec: mujoco.MjSpec, options: dict, calib: dict) -> None:
    """The single bearing's fore-aft tilt (calibrated stiffness and damping); locked, i.e. the
    joint removed, with two bearings (the second block sits on the other rail) and in the
    reduced twins (no bearing terms)."""
    b = calib["bearing"]
    locked = options.get("bearings", 1) == 2 or options.get("reduction", "none") != "none"
    _set_or_remove_joint(spec, "plate_pitch", b["tilt_stiffness_n_m_per_rad"], b["tilt_damping_n_m_s_per_rad"], remove=locked)


def _fix_plate(spec: mujoco.MjSpec) -> None:
    """The plate held still, for the tire alone (no corner: the plate carries nothing): its
    slide on the bearing, that slide's sensor and its tilt removed."""
    spec.delete(spec.sensor("q:bearing"))
    spec.delete(spec.joint("bearing"))
    spec.delete(spec.joint("plate_pitch"))


def build_spec(config: str, **overrides) -> tuple[mujoco.MjSpec, dict]:
    """The composed (uncompiled) spec and the resolved options; no settling."""
    options = resolve_options(config, overrides)
    calib = load_calibration()
    spec = _spec("rig.xml")
    if config == "tire_only":
        _fix_plate(spec)
    else:
        _set_plate_tilt(spec, options, calib)
    if config in ("assembled", "suspension_only"):
        _add_corner(spec, options, calib)
    if config == "assembled":
        _add_tire(spec, options["tire"], free=False, calib=calib, scales=options,
                  lock_spin=options["reduction"] == "quarter_car")
        if options["excitation"] == "stinger":
            _add_stinger(spec, options["stinger"], "tire/wheel", AXLE_END)
        elif options["excitation"] == "wire":
            _add_wire(spec, "tire/centre", from_above=False)
    elif config == "tire_only":
        _add_tire(spec, options["tire"], free=True, calib=calib, scales=options)
        _add_hub_actuators(spec, "tire/centre")
        if options["excitation"] == "wire":
            _add_wire(spec, "tire/centre", from_above=False)
        else:
            _add_dead_load(spec, "tire/centre")
    elif config == "suspension_only":
        support = options["support"]
        if support == "stinger":
            _add_stinger(spec, options["stinger"], "corner/upright", AXLE_END)
        elif support == "spring":
            _add_spring_support(spec)
            _add_wire(spec, "corner/hub", from_above=False)
        elif support == "overhead_wire":
            # Hung plumb over the hub's place in the car: a slanted wire would pull it fore-aft.
            statics = assembled_statics("stock", options["spring_rate_n_per_m"], options["damper"], options["reduction"])
            _add_wire(spec, "corner/hub", from_above=True, target=statics.wheel_centre)
        if support == "dead_load" or options["static_wrench"] == "tire":
            _add_dead_load(spec, "corner/hub")
    elif config == "bare":
        target = _site_pos(spec, "plate_drive")
        _add_stinger(spec, options["stinger"], "bearing_plate", target)
    return spec, options


# ----------------------------------------------------------------------------- forces
def _tendon_force(m: mujoco.MjModel, d: mujoco.MjData, t: int) -> float:
    """Passive tendon force (positive pushes the ends apart), as MuJoCo applies it."""
    L = d.ten_length[t]
    lo, hi = m.tendon_lengthspring[t]
    k = m.tendon_stiffness[t]
    f = -k * (L - lo) if L < lo else (-k * (L - hi) if L > hi else 0.0)
    return f - m.tendon_damping[t] * d.ten_velocity[t]


def _tendon_ids(m: mujoco.MjModel, prefix: str) -> list[int]:
    return [t for t in range(m.ntendon) if (m.tendon(t).name or "").startswith(prefix)]


def tire_force(m: mujoco.MjModel, d: mujoco.MjData) -> float:
    """Vertical road force on the tire (N, upward positive): static ramps plus Maxwell branch."""
    total = 0.0
    for t in _tendon_ids(m, "tire/static_") + _tendon_ids(m, "tire/maxwell_"):
        total += _tendon_force(m, d, t)
    return total


def wire_tension(m: mujoco.MjModel, d: mujoco.MjData) -> float:
    t = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, "wire")
    return -_tendon_force(m, d, t) if t >= 0 else 0.0


def _subtree(m: mujoco.MjModel, root: int) -> set[int]:
    return {b for b in range(m.nbody) if _is_descendant(m, b, root)}


def _is_descendant(m, b, root) -> bool:
    while b > 0:
        if b == root:
            return True
        b = m.body_parentid[b]
    return False


def external_wrench(m: mujoco.MjModel, d: mujoco.MjData, root_body: str, point) -> np.ndarray:
    """Force and moment about ``point`` of everything acting on a subtree from outside it.

    Counts gravity, two-site tendons with one end outside, actuators on sites of the subtree,
    and connect constraints with one side outside; joints inside the subtree are internal.
    Returns ``[Fx, Fy, Fz, Mx, My, Mz]`` in the corner frame (N, N m). In static equilibrium
    the subtree's support (its parent joint or weld) supplies minus this.
    """
    root = _id(m, mujoco.mjtObj.mjOBJ_BODY, root_body)
    inside = _subtree(m, root)
    point = np.asarray(point, float)
    F = np.zeros(3)
    M = np.zeros(3)

    def add(at, force):
        nonlocal F, M
        F += force
        M += np.cross(np.asarray(at) - point, force)

    for b in inside:
        add(d.xipos[b], m.body_mass[b] * m.opt.gravity)
    for t in range(m.ntendon):
        adr, num = m.tendon_adr[t], m.tendon_num[t]
        if num != 2 or m.wrap_type[adr] != mujoco.mjtWrap.mjWRAP_SITE:
            continue
        s1, s2 = m.wrap_objid[adr], m.wrap_objid[adr + 1]
        in1, in2 = m.site_bodyid[s1] in inside, m.site_bodyid[s2] in inside
        if in1 == in2:
            continue
        f = _tendon_force(m, d, t)
        p_in, p_out = (d.site_xpos[s1], d.site_xpos[s2]) if in1 else (d.site_xpos[s2], d.site_xpos[s1])
        add(p_in.copy(), f * (p_in - p_out) / np.linalg.norm(p_in - p_out))
    for a in range(m.nu):
        if m.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_SITE:
            continue
        site = m.actuator_trnid[a, 0]
        if m.site_bodyid[site] not in inside:
            continue
        gear = m.actuator_gear[a]
        ref = m.actuator_trnid[a, 1]
        R = d.site_xmat[ref].reshape(3, 3) if ref >= 0 else d.site_xmat[site].reshape(3, 3)
        force = d.actuator_force[a]
        add(d.site_xpos[site].copy(), R @ gear[:3] * force)
        M += R @ gear[3:] * force
    for e in range(m.neq):
        if m.eq_type[e] != mujoco.mjtEq.mjEQ_CONNECT or not d.eq_active[e] or m.eq_objtype[e] != mujoco.mjtObj.mjOBJ_SITE:
            continue
        rows = [i for i in range(d.nefc) if d.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_EQUALITY and d.efc_id[i] == e]
        s1, s2 = m.eq_obj1id[e], m.eq_obj2id[e]
        in1, in2 = m.site_bodyid[s1] in inside, m.site_bodyid[s2] in inside
        if len(rows) != 3 or in1 == in2:
            continue
        f = d.efc_force[rows]
        # J = d(p1 - p2)/dq, qfrc = J^T f: force +f on site 1, -f on site 2.
        add(d.site_xpos[s1].copy() if in1 else d.site_xpos[s2].copy(), f if in1 else -f)
    return np.concatenate([F, M])


def bearing_normal_load(m: mujoco.MjModel, d: mujoco.MjData, length_m: float) -> float:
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


# ----------------------------------------------------------------------------- settling
def _settle(m: mujoco.MjModel, *, seconds: float = 8.0, qpos=None, tol: float = 1e-6, substeps: int = 4) -> mujoco.MjData:
    """Static equilibrium: simulate with extra damping on every DOF until nothing moves.

    The equilibrium does not depend on damping, so the artificial damping only speeds the
    settling; friction is off while settling (it would stop the motion short of equilibrium).
    Stops when every |qvel| < ``tol`` and every |qacc| < 100 ``tol`` (SI units), or raises
    `RuntimeError` after ``seconds`` of simulated time.
    """
    work = m.__copy__()
    work.dof_frictionloss[:] = 0.0
    # From the design pose, a quarter of the model's step: the first instants carry large
    # unbalanced forces, and at 0.25 ms that transient could diverge although the model is
    # linearly stable there (the equilibrium itself does not depend on the step).
    work.opt.timestep = m.opt.timestep / substeps
    d = mujoco.MjData(work)
    if qpos is not None:
        d.qpos[:] = qpos
    mujoco.mj_forward(work, d)
    M = np.zeros((work.nv, work.nv))
    mujoco.mj_fullM(work, d, M)
    w_ref = 2 * math.pi * 3.0
    work.dof_damping[:] = m.dof_damping + 2.0 * w_ref * np.maximum(np.diag(M), 1e-6)
    n = int(round(seconds / work.opt.timestep))
    check = max(1, int(round(0.05 / work.opt.timestep)))
    for i in range(n):
        mujoco.mj_step(work, d)
        if not np.all(np.isfinite(d.qacc)):
            raise RuntimeError(f"settling diverged at t = {d.time:.4f} s")
        if i % check == 0 and np.abs(d.qvel).max() < tol and np.abs(d.qacc).max() < 100 * tol:
            break
    # Nearly neutral modes (a free wheel rolling on its patch) creep on; the Newton polish below
    # finds the equilibrium without them. Refuse only states that are still really moving.
    if np.abs(d.qvel).max() > 1e3 * tol:
        raise RuntimeError(
            f"settling did not converge in {seconds} s: max |qvel| = {np.abs(d.qvel).max():.3g}"
        )
    work.dof_damping[:] = m.dof_damping
    work.opt.timestep = m.opt.timestep
    qpos = _polish(work, d.qpos.copy(), d.act.copy())
    residual = _step_residual(work, qpos, d.act)
    if residual > 1e-6:  # one step from rest moves nothing by more than 1 um (qacc < ~0.02)
        raise RuntimeError(f"no static equilibrium found: step residual {residual:.3g} after polishing")
    out = mujoco.MjData(m)
    out.qpos[:] = qpos
    out.act[:] = d.act
    mujoco.mj_forward(m, out)
    return out


def _step_residual(m: mujoco.MjModel, qpos: np.ndarray, act: np.ndarray) -> float:
    """Max |change| of (q, v) over one step from (qpos, v = 0): zero at an equilibrium."""
    d = mujoco.MjData(m)
    d.qpos[:], d.act[:] = qpos, act
    mujoco.mj_step(m, d)
    dq = np.zeros(m.nv)
    mujoco.mj_differentiatePos(m, dq, 1.0, qpos, d.qpos)
    return float(max(np.abs(dq).max(), np.abs(d.qvel).max()))


def _polish(m: mujoco.MjModel, qpos: np.ndarray, act: np.ndarray, iterations: int = 3) -> np.ndarray:
    """Newton steps on the fixed point of MuJoCo's step map at zero velocity.

    Settling by simulation stops at |qvel| ~ 1e-6, and slow, nearly neutral modes (a wheel
    rolling on its patch) creep on for seconds. The equilibrium is the ``q`` with
    ``step(q, v=0) = (q, 0)``; with the step linearised, ``[A_qq - I; A_vq] dq = -g`` is solved
    in the least-squares sense, so neutral directions are left where they are.
    """
    d = mujoco.MjData(m)
    nv = m.nv
    A = np.zeros((2 * nv + m.na, 2 * nv + m.na))
    for _ in range(iterations):
        d.qpos[:], d.qvel[:], d.act[:], d.ctrl[:] = qpos, 0.0, act, 0.0
        mujoco.mj_forward(m, d)
        mujoco.mjd_transitionFD(m, d, 1e-7, True, A, None, None, None)
        d.qpos[:], d.qvel[:], d.act[:] = qpos, 0.0, act
        mujoco.mj_step(m, d)
        g_q = np.zeros(nv)
        mujoco.mj_differentiatePos(m, g_q, 1.0, qpos, d.qpos)
        g = np.concatenate([g_q, d.qvel])
        J = A[: 2 * nv, :nv] - np.vstack([np.eye(nv), np.zeros((nv, nv))])
        # rcond 1e-6: directions that are nearly neutral (stiffness ~1e-6 of the stiffest)
        # are left alone rather than pushed by a huge step.
        dq, *_ = np.linalg.lstsq(J, -g, rcond=1e-6)
        new = qpos.copy()
        mujoco.mj_integratePos(m, new, dq, 1.0)
        if _step_residual(m, new, act) >= _step_residual(m, qpos, act):
            break
        qpos = new
        if np.abs(dq).max() < 1e-12:
            break
    return qpos


def _hub_height(m, d) -> float:
    for name in ("corner/hub", "tire/centre"):
        s = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)
        if s >= 0:
            return float(d.site_xpos[s][2])
    return float("nan")


def compile_with_settled_key(spec: mujoco.MjSpec) -> mujoco.MjModel:
    """Compile ``spec`` with a keyframe ``"settled"`` (filled in once the equilibrium is known)."""
    key = spec.add_key()
    key.name = "settled"
    key.qpos = [0.0] * spec.compile().nq
    return spec.compile()


def build(config: str, *, spec_edit: Callable[[mujoco.MjSpec], None] | None = None, **overrides) -> mujoco.MjModel:
    """Compile a configuration and record its static equilibrium as keyframe ``"settled"``.

    Options are keyword-only and validated (`ConfigError` names a bad one). Preloads are set
    here: the coil-over's free length puts the corner at its design ride height, the wire's
    slack length gives its target tension, and bearing friction is mu times the settled normal
    load. ``spec_edit``, for what-if studies, edits the composed spec before it is compiled and
    settled (say, a joint the twin does not have); statics reused from other configurations
    (`assembled_statics`) stay those of the unedited car.
    """
    spec, options = build_spec(config, **overrides)
    if spec_edit is not None:
        spec_edit(spec)
    calib = load_calibration()
    m = compile_with_settled_key(spec)
    targets = _preload_targets(config, options)
    if "dead_load" in targets and config == "tire_only" and options["preload_n"] is None:
        # Start the free wheel where it sits in the car, so that the car's hub wrench holds
        # it there exactly (rolling is neutral: a wheel started elsewhere stays elsewhere).
        j = _id(m, mujoco.mjtObj.mjOBJ_JOINT, "tire/free")
        m.qpos0[m.jnt_qposadr[j] : m.jnt_qposadr[j] + 7] = assembled_statics(options["tire"]).wheel_pose
    m.key_qpos[0] = m.qpos0
    _initial_preloads(m, targets)
    d = _solve_preloads(m, config, targets)
    bearing = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")
    if bearing >= 0:
        normal = bearing_normal_load(m, d, calib["bearing"]["length_m"])
        m.dof_frictionloss[m.jnt_dofadr[bearing]] = BEARING_MU[options["bearings"]] * normal
    _set_shock_seal(m, d, calib)
    if not options.get("friction", True):
        stick(m, d, calib)
    m.key_qpos[0] = d.qpos
    if m.na:
        m.key_act[0] = d.act
    return m


def stick(m: mujoco.MjModel, d: mujoco.MjData, calib: dict | None = None) -> None:
    """Turn ``m`` into its friction-free twin about the state ``d``, in place.

    The bearing's Coulomb friction is taken as stuck at the test's small amplitudes and replaced
    by its presliding stiffness and an equivalent viscous term (models/calibration.json, given
    for ``reference_friction_n``, the friction force of the assembled car on one bearing),
    centred on ``d`` so the settled state stays an equilibrium. The shock seal is stuck in both
    models already.
    """
    calib = load_calibration() if calib is None else calib
    bearing = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")
    if bearing >= 0 and m.dof_frictionloss[m.jnt_dofadr[bearing]] > 0:
        dof = m.jnt_dofadr[bearing]
        b = calib["bearing"]
        # A stuck ball bearing creeps a fixed presliding distance before it slides, so its
        # presliding stiffness and damping scale with its friction force (two bearings, or a
        # larger tilting load, hold harder; the bare plate, loaded by nothing, is free).
        scale = m.dof_frictionloss[dof] / b["reference_friction_n"]
        m.jnt_stiffness[bearing] = b["presliding_stiffness_n_per_m"] * scale
        m.qpos_spring[m.jnt_qposadr[bearing]] = d.qpos[m.jnt_qposadr[bearing]]
        m.dof_damping[dof] = b["presliding_damping_n_s_per_m"] * scale
    m.dof_frictionloss[:] = 0.0


@dataclass(frozen=True)
class AssembledStatics:
    """Statics of the assembled car that other configurations reuse."""

    tire_load_n: float  # vertical road force on the tire
    coilover_free_length_m: float  # puts the linkage at its design pose
    hub_wrench: tuple  # what the upright applies to the wheel assembly at the hub centre
    axle_axis: tuple = (0.0, 1.0, 0.0)  # the wheel's spin axis (world), settled
    wheel_pose: tuple = ()  # the wheel body's settled position and quaternion (7,), world
    wheel_centre: tuple = (0.0, 0.0, 0.0885)  # settled, world (m)


@lru_cache(maxsize=16)
def assembled_statics(tire: str = "stock", spring_rate_n_per_m: float = 1199.0, damper: str = "emptied",
                      reduction: str = "none", excitation: str = "virtual") -> AssembledStatics:
    """Tire load (the quarter car's weight, plus the wire's pretension when the car is driven by
    the wire) and coil-over free length of the assembled car."""
    m = build("assembled", excitation=excitation, tire=tire, spring_rate_n_per_m=spring_rate_n_per_m,
              damper=damper, friction=False, reduction=reduction)
    d = settled_data(m)
    t = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, "corner/coilover")
    # In equilibrium the upright holds the wheel assembly against everything else acting on it.
    # About the settled wheel centre, where the dead loads act (about the design point the
    # vertical load's lever would leave a spurious moment about the axle).
    centre = d.site_xpos[_id(m, mujoco.mjtObj.mjOBJ_SITE, "tire/centre")].copy()
    hub_wrench = -external_wrench(m, d, "tire/wheel", centre)
    wheel = _id(m, mujoco.mjtObj.mjOBJ_BODY, "tire/wheel")
    axle = d.xmat[wheel].reshape(3, 3)[:, 1]
    pose = np.concatenate([d.xpos[wheel], d.xquat[wheel]])
    return AssembledStatics(tire_force(m, d), float(m.tendon_lengthspring[t, 0]), tuple(hub_wrench), tuple(map(float, axle)),
                            tuple(map(float, pose)), tuple(map(float, centre)))


WHEEL_ASSEMBLY_MASS_KG = 0.643  # wheel and tire 0.641 + two 1 g foam nodes (tire_*.xml)


def matched_preload_n(tire: str = "stock", excitation: str = "wire") -> float:
    """Wire tension (N) that loads the tire alone as the assembled car driven by ``excitation``
    loads it: the car's static tire load less the wheel's weight. With the wire, the car's tire
    also carries the wire's pretension (WIRE_PRETENSION_N), and the seed's lesson is that a
    tire tested at another preload decouples wrongly (experiments/preload.py)."""
    return assembled_statics(tire, excitation=excitation).tire_load_n - WHEEL_ASSEMBLY_MASS_KG * GRAVITY


def _preload_targets(config: str, options: dict) -> dict:
    """What each preload must achieve, and with which knob.

    'plate': the bearing plate at its design height (the linkage at its design pose), reached
    with the knob named by 'plate_knob' (coil-over free length in the assembled car; the
    support's position when the suspension stands alone). 'stinger': axial stinger force.
    'wire': wire tension. 'dead_load': constant vertical hub force (+z up). 'coilover': a
    fixed coil-over free length.
    """
    t: dict = {}
    if config == "assembled":
        t["plate"], t["plate_knob"] = 0.0, "coilover"
        if options["excitation"] == "stinger":
            t["stinger"] = 0.0  # the stinger carries no weight (§5.3.2.1)
        elif options["excitation"] == "wire":
            t["wire"] = WIRE_PRETENSION_N
    elif config == "tire_only":
        load = options["preload_n"]
        if load is None:  # the tire's static load in the car, less the wheel's own weight
            # (nominal both: a heavier wheel adds its extra weight in the car and here alike).
            # A study that decouples from the wire-driven car passes that car's load instead
            # (`matched_preload_n`): its wire pretension bears on the tire too.
            load = matched_preload_n(options["tire"], excitation="virtual")
        if options["excitation"] == "wire":
            t["wire"] = float(load)
        elif options["preload_n"] is None:
            # The static wrench the upright applies to the wheel assembly in the car, less its
            # force along the rolling direction and its moment about the axle: a free wheel
            # rolls, so it can take neither (in the car both are ~1e-4 of the vertical load; any
            # residue would roll the wheel away). Both are taken along the settled axle, which
            # camber and steer tilt off the world Y axis.
            statics = assembled_statics(options["tire"])
            a = np.asarray(statics.axle_axis)
            rolling = np.cross(a, [0.0, 0.0, 1.0])
            rolling /= np.linalg.norm(rolling)
            force, moment = np.asarray(statics.hub_wrench[:3]), np.asarray(statics.hub_wrench[3:])
            force = force - (force @ rolling) * rolling
            moment = moment - (moment @ a) * a
            t["dead_load"] = [*map(float, force), *map(float, moment)]
            t["dead_load_axle"] = [*map(float, a)]
        else:
            t["dead_load"] = [0.0, 0.0, -float(load), 0.0, 0.0, 0.0]
    elif config == "suspension_only":
        statics = assembled_statics("stock", options["spring_rate_n_per_m"], options["damper"], options["reduction"])
        t["coilover"] = statics.coilover_free_length_m
        support = options["support"]
        if support == "spring":
            t["wire"] = WIRE_PRETENSION_N  # the wire only excites
        if support == "dead_load" or options["static_wrench"] == "tire":
            # The wheel assembly's static wrench on the upright, exactly as in the car (with a
            # support, less the vertical force, which the support carries).
            t["dead_load"] = [-w for w in statics.hub_wrench]
            t["dead_load_axle"] = list(statics.axle_axis)
            if support != "dead_load":
                t["dead_load"][2] = 0.0
        if support != "dead_load":
            # The support holds the hub where the tire did; it carries the suspension's weight.
            t["plate"], t["plate_knob"] = 0.0, {"stinger": "armature", "overhead_wire": "wire_slack", "spring": "spring"}[support]
    return t


def _id(m, kind, name) -> int:
    i = mujoco.mj_name2id(m, kind, name)
    if i < 0:
        raise KeyError(name)
    return i


def _subtree_weight(m: mujoco.MjModel, root_name: str) -> float:
    root = _id(m, mujoco.mjtObj.mjOBJ_BODY, root_name)
    return float(sum(m.body_mass[b] for b in _subtree(m, root))) * GRAVITY


def _initial_preloads(m: mujoco.MjModel, targets: dict) -> None:
    """Set the preloads that have a direct value before the first settle."""
    if "coilover" in targets:
        t = _id(m, mujoco.mjtObj.mjOBJ_TENDON, "corner/coilover")
        m.tendon_lengthspring[t, :] = targets["coilover"]
    if "dead_load" in targets:
        _set_dead_load(m, targets["dead_load"], targets.get("dead_load_axle"))
    a = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "shaker/armature")
    if a >= 0:
        # The armature's flexure carries its own weight at the design position.
        body = m.jnt_bodyid[a]
        m.qpos_spring[m.jnt_qposadr[a]] = -m.body_mass[body] * GRAVITY / m.jnt_stiffness[a]
    if targets.get("plate_knob") in ("armature", "spring", "wire_slack"):
        weight = _subtree_weight(m, "bearing_plate")
        if targets["plate_knob"] == "armature":
            m.qpos_spring[m.jnt_qposadr[a]] += weight / m.jnt_stiffness[a]
        elif targets["plate_knob"] == "spring":
            j = _id(m, mujoco.mjtObj.mjOBJ_JOINT, "support/compress")
            m.qpos_spring[m.jnt_qposadr[j]] = weight / m.jnt_stiffness[j]
        else:
            targets = {**targets, "wire": weight}
    if "wire" in targets:
        t = _id(m, mujoco.mjtObj.mjOBJ_TENDON, "wire")
        m.tendon_lengthspring[t, 1] -= targets["wire"] / m.tendon_stiffness[t]


def stinger_force(m: mujoco.MjModel, d: mujoco.MjData) -> float:
    """Axial force in the stinger (N, compression positive: pushing on the structure)."""
    t = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, "stinger")
    return _tendon_force(m, d, t) if t >= 0 else 0.0


@dataclass
class _Knob:
    """One preload parameter of the model and the static error it drives to zero."""

    name: str
    get: callable
    set: callable
    error: callable  # (m, d) -> float
    tolerance: float
    step: float  # finite-difference step for the Jacobian


def _knobs(m: mujoco.MjModel, targets: dict) -> list[_Knob]:
    knobs = []

    def model_value(array, index):
        return (lambda: float(array[index]), lambda v: array.__setitem__(index, v))

    wire = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, "wire")
    arm = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "shaker/armature")
    if "wire" in targets:
        g, s_ = model_value(m.tendon_lengthspring, (wire, 1))
        T = targets["wire"]
        knobs.append(_Knob("wire slack length", g, s_, lambda m, d: wire_tension(m, d) - T, 1e-4 * max(1.0, T), 1e-5))
    if "stinger" in targets:
        g, s_ = model_value(m.qpos_spring, m.jnt_qposadr[arm])
        F = targets["stinger"]
        knobs.append(_Knob("armature rest position", g, s_, lambda m, d: stinger_force(m, d) - F, 1e-4 * max(1.0, abs(F)), 1e-5))
    if "plate" in targets:
        bearing = _id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")
        qadr = m.jnt_qposadr[bearing]
        knob = targets["plate_knob"]
        if knob == "coilover":
            t = _id(m, mujoco.mjtObj.mjOBJ_TENDON, "corner/coilover")
            g = lambda: float(m.tendon_lengthspring[t, 0])  # noqa: E731  (plate rises ~1/MR per m)

            def s_(v, t=t):
                m.tendon_lengthspring[t, :] = v
        elif knob == "armature":
            g, s_ = model_value(m.qpos_spring, m.jnt_qposadr[arm])
        elif knob == "spring":
            j = _id(m, mujoco.mjtObj.mjOBJ_JOINT, "support/compress")
            g, s_ = model_value(m.qpos_spring, m.jnt_qposadr[j])
        else:
            g, s_ = model_value(m.tendon_lengthspring, (wire, 1))
        knobs.append(_Knob(f"{knob} (plate height)", g, s_, lambda m, d: float(d.qpos[qadr]) - targets["plate"], 1e-7, 1e-5))
    return knobs


def _solve_preloads(m: mujoco.MjModel, config: str, targets: dict, iterations: int = 12) -> mujoco.MjData:
    """Settle, then Newton-iterate the preload knobs (finite-difference Jacobian, Broyden updates)."""
    d = _settle(m)
    knobs = _knobs(m, targets)
    if not knobs:
        return d

    def errors(d):
        return np.array([k.error(m, d) for k in knobs])

    x = np.array([k.get() for k in knobs])
    e = errors(d)
    J = None
    for _ in range(iterations):
        if np.all(np.abs(e) <= [k.tolerance for k in knobs]):
            return d
        if J is None:
            J = np.zeros((len(knobs), len(knobs)))
            for i, k in enumerate(knobs):
                k.set(x[i] + k.step)
                J[:, i] = (errors(_settle(m, qpos=d.qpos, substeps=1)) - e) / k.step
                k.set(x[i])
        dx = -np.linalg.solve(J, e)
        x_new = x + dx
        for k, v in zip(knobs, x_new):
            k.set(v)
        d = _settle(m, qpos=d.qpos, substeps=1)
        e_new = errors(d)
        J += np.outer((e_new - e) - J @ dx, dx) / (dx @ dx)  # Broyden
        x, e = x_new, e_new
    raise RuntimeError(
        f"{config}: preloads did not converge: "
        + ", ".join(f"{k.name} error {v:.3g}" for k, v in zip(knobs, e))
    )


def settle(m: mujoco.MjModel) -> mujoco.MjData:
    """Static equilibrium of any model from its current parameters (a fresh computation; a model
    from `build` already carries its equilibrium, see `settled_data`)."""
    return _settle(m)


def settled_data(m: mujoco.MjModel) -> mujoco.MjData:
    """A fresh `MjData` at the configuration's static equilibrium (zero velocity and control)."""
    d = mujoco.MjData(m)
    k = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "settled")
    if k < 0:
        raise ConfigError("model has no 'settled' keyframe; build it with rig.build")
    mujoco.mj_resetDataKeyframe(m, d, k)
    mujoco.mj_forward(m, d)
    return d

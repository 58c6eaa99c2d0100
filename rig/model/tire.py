"""The wheel and foam tire (models/mjcf/tire_*.xml) as an element: the static curve (seed Eq 141)
as compression-only ramps, the foam's Maxwell branch and the tread's shear springs, all tendons
to anchors on the road plate.

The tire file holds what is fixed (the static curve, its fit range, the tread damping, masses and
geometry); the calibration holds what is fitted or chosen (Maxwell stiffness and damping, the
tread's stiffnesses). Each parameter has one home.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..calibration import Calibration
from .constants import GRAVITY, TABLE4_SPRUNG_KG, TABLE4_UNSPRUNG_KG, WHEEL_CENTRE
from .options import TIRE_SCALE_OPTIONS
from .spec_tools import add_length_sensors, add_spatial, attach, load_spec, numeric, site_pos

__all__ = [
    "Tire",
    "TIRE_SIDES",
    "TIRE_ANCHOR_M",
    "WHEEL_ASSEMBLY_MASS_KG",
    "fit_ramps",
    "centred_range_mm",
    "design_deflection_m",
    "static_curve_n_mm",
]

TIRE_SIDES = ("left", "right")
#: Distance of the tire's tendon anchors. A compressed strut of length L has a lateral
#: stiffness of -P / L; at 1 m that is -20 N/m under the car's weight, enough to make a free
#: wheel roll away on a dead load. At 10 km it is -0.002 N/m (a free wheel on a dead load then
#: drifts with an e-folding time of tens of seconds), and lengths still resolve 1e-12 m.
TIRE_ANCHOR_M = 1.0e4
WHEEL_ASSEMBLY_MASS_KG = 0.643  # wheel and tire 0.641 + two 1 g foam nodes (tire_*.xml)
#: The ringing tire's damping ratio on the tire alone's mode (``dissipation="physical"``), which
#: its loss dashpot is sized for (`experiments/calibration/calibrate.py`, stage 1 physical:
#: c = 2 zeta m omega at the target peak, m the wheel's mass): a loss factor of 0.2, a flexible
#: polyurethane foam's (0.1-0.3 in 10-100 Hz) under a rubber tread. The seed gives no loss for
#: its foam; its own two-mass model assumed 2 % (§4.2), with which the tire's road force swings
#: past its static load at about 1.4 N of load-cell force, below the levels at which the car's
#: first vertical mode comes down to the seed's 9 Hz (`experiments/investigations/dissipation.py`,
#: ``lift_off`` and ``done_when``).
RINGING_TIRE_DAMPING_RATIO = 0.10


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


def centred_range_mm(coeffs_n_mm, lo: float, hi: float, n_segments: int) -> float:
    """The upper end of the ramp range, moved from ``hi`` by less than half a segment so that the
    design deflection sits mid-segment: the car's static point is then half a segment (about
    0.25 mm) from the nearest kink of the piecewise-linear curve, not by chance a few um from
    one, and the linearisation holds to that amplitude."""
    d0 = 1e3 * design_deflection_m(coeffs_n_mm) - lo
    h = (hi - lo) / n_segments
    j = max(0, int(round(d0 / h - 0.5)))
    return lo + n_segments * d0 / (j + 0.5)


def design_deflection_m(coeffs_n_mm) -> float:
    """Deflection (m) of the design pose: the static curve at the car's weight."""
    load = (TABLE4_SPRUNG_KG + TABLE4_UNSPRUNG_KG) * GRAVITY
    roots = np.roots(np.asarray(coeffs_n_mm, float) - np.array([0, 0, 0, load]))
    real = sorted(r.real for r in roots if abs(r.imag) < 1e-9 and r.real > 0)
    return real[0] * 1e-3


def static_curve_n_mm(variant: str) -> np.ndarray:
    """A tire's static force-deflection polynomial (N, d in mm; highest power first)."""
    return numeric(load_spec(f"tire_{variant}.xml"), "static_curve_n_mm")


@dataclass(frozen=True)
class Tire:
    """The wheel on its spin hinge on the upright (welded with ``lock_spin``) or ``free`` on the
    road, its tire as tendons to the road plate. ``scales`` holds the tire-variant factors
    (`rig.model.options.TIRE_SCALE_OPTIONS`, default 1). ``dissipation`` (`rig.model.options`):
    "stand_in", the foam's Maxwell branch relaxing in band (the calibrated ``tire_<variant>``);
    "physical", a foam that relaxes below the band (``tire_<variant>_ringing``: a slow Maxwell
    branch) and loses little in it (a light dashpot), so the tire rings."""

    variant: str
    calibration: Calibration
    free: bool = False
    lock_spin: bool = False
    scales: Mapping[str, float] = field(default_factory=dict)
    dissipation: str = "stand_in"

    def add_to(self, spec: mujoco.MjSpec) -> None:
        tire = load_spec(f"tire_{self.variant}.xml")
        scales = {k: float(self.scales.get(k, 1.0)) for k in TIRE_SCALE_OPTIONS}
        calibrated = self.calibration[f"tire_{self.variant}"]

        def value(key, factor=1.0):  # a calibrated (or chosen) value
            return factor * float(calibrated[key])

        def fixed(key):  # a value of the tire file
            return float(numeric(tire, key)[0])

        loss_damping = 0.0
        if self.dissipation == "physical":
            ringing = self.calibration[f"tire_{self.variant}_ringing"]
            k_maxwell = scales["tire_dynamic_scale"] * float(ringing["maxwell_stiffness_n_per_m"])
            c_maxwell = k_maxwell * float(ringing["relaxation_time_s"])
            loss_damping = scales["tire_damping_scale"] * float(ringing["loss_damping_n_s_per_m"])
        else:
            k_maxwell = value("maxwell_stiffness_n_per_m", scales["tire_dynamic_scale"])
            c_maxwell = value("maxwell_damping_n_s_per_m", scales["tire_damping_scale"])
        for side in TIRE_SIDES:
            tire.joint(f"foam_{side}").damping = [0.5 * c_maxwell, 0.0, 0.0]
        # A stiffer or softer static curve keeps the design pose: the ramps are placed for the
        # scaled curve's deflection under the car's weight.
        coeffs = numeric(tire, "static_curve_n_mm") * scales["tire_static_scale"]
        lo, hi = numeric(tire, "static_range_mm")
        n = int(numeric(tire, "static_segments")[0])
        d_i, k_i = fit_ramps(coeffs, (lo, centred_range_mm(coeffs, lo, hi, n)), n)
        axle = {side: site_pos(tire, f"axle_{side}") for side in TIRE_SIDES}
        patch = {n: site_pos(tire, n) for n in ("patch", "patch_left", "patch_right")}
        rim = tire.body("wheel")
        rim.mass = rim.mass * scales["wheel_mass_scale"]
        rim.inertia = [x * scales["wheel_mass_scale"] for x in rim.inertia]
        parent = spec.worldbody if self.free else spec.body("corner/upright")
        wheel = attach(parent, tire, "wheel", "tire/")
        if self.free:
            wheel.add_freejoint().name = "tire/free"
        elif not self.lock_spin:  # locked: welded to the upright
            j = wheel.add_joint()
            j.name = "tire/spin"
            j.type = mujoco.mjtJoint.mjJNT_HINGE
            j.pos = list(WHEEL_CENTRE)
            j.axis = [0.0, 1.0, 0.0]
            # No bearing drag (tire_*.xml: no resistance to spin, as on a real wheel). A drag here
            # would also belong to neither subsystem: the tire alone and the suspension alone
            # coupled on the hub would lose it and no longer add up to the car.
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
        d0 = design_deflection_m(coeffs)
        for side, pos in axle.items():
            below = anchor(f"below_{side}", pos - np.array([0.0, 0.0, L]))
            for i, (d, k) in enumerate(zip(d_i, k_i)):
                add_spatial(
                    spec,
                    f"tire/static_{side}_{i}",
                    [f"tire/axle_{side}", below],
                    stiffness=0.5 * k,
                    springlength=(L + d0 - d, 10.0 * L),
                    rgba=(0, 0, 0, 0),
                )
            add_spatial(
                spec,
                f"tire/maxwell_{side}",
                [f"tire/node_{side}", below],
                stiffness=0.5 * k_maxwell,
                springlength=(L, L),
                rgba=(0, 0, 0, 0),
            )
            if loss_damping > 0:  # the foam's loss in band: a dashpot beside the springs
                add_spatial(
                    spec,
                    f"tire/loss_{side}",
                    [f"tire/axle_{side}", below],
                    stiffness=0.0,
                    damping=0.5 * loss_damping,
                    rgba=(0, 0, 0, 0),
                )
        # The radial path's lengths and rates, so a test can watch the road force (a tire the
        # drive lifts off the road is an invalid test: `rig.measure.readout.check_tire_on_road`).
        for side in TIRE_SIDES:
            radial = [f"tire/static_{side}_{i}" for i in range(len(d_i))] + [f"tire/maxwell_{side}"]
            for name in radial + ([f"tire/loss_{side}"] if loss_damping > 0 else []):
                add_length_sensors(spec, name)
        # Tread shear at the patch (material points of the spinning wheel).
        for side in TIRE_SIDES:
            ahead = anchor(f"ahead_{side}", patch[f"patch_{side}"] + np.array([L, 0.0, 0.0]))
            add_spatial(
                spec,
                f"tire/tread_x_{side}",
                [f"tire/patch_{side}", ahead],
                stiffness=0.5 * value("tread_x_stiffness_n_per_m", scales["tread_scale"]),
                damping=0.5 * fixed("tread_x_damping_n_s_per_m"),
                springlength=(L, L),
                rgba=(0, 0, 0, 0),
            )
        beside = anchor("beside", patch["patch"] + np.array([0.0, L, 0.0]))
        add_spatial(
            spec,
            "tire/tread_y",
            ["tire/patch", beside],
            stiffness=value("tread_y_stiffness_n_per_m", scales["tread_scale"]),
            damping=fixed("tread_y_damping_n_s_per_m"),
            springlength=(L, L),
            rgba=(0, 0, 0, 0),
        )

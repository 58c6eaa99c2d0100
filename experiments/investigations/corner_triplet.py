"""Which corner compliances could own the seed's 10-20 Hz triplet? A search over the hinge pins'
give, the steering and the tread, with arms of a real section, stiff rig parts and a stinger
that is flexible sideways, for three peaks of the measured hub FRF that are the corner's modes
and stay when the stinger is changed.

`arm_feasibility.py` found that arms of a real section hold their own modes far above 20 Hz,
and that with the rig's stand-ins (the single bearing's tilt, the bracket's rocking) made as
stiff as a pillow block and a bolted bulkhead one mode is left in the band, the wheel's steer,
held mostly by the stinger. The seed (§5.3.1) saw three peaks that stay with another tire, a
shorter and a plastic stinger and two bearings, and put them down to "flexing and rotating of
the control arms"; with the tire rolling, "some slight rotation of the wheel hub and an
accompanying flexing of the control arms". Here, with the physical dissipation:

1. **The fixed changes** (`variant_edit`, `fixed_parts`): each arm joint at its section's
   stiffness (`rig.model.arm_sections`); the tilt and the rocking 100x stiffer than fitted;
   the steel stingers of 1 mm music wire (`STINGER_DIAMETER_M`: a stinger is meant to be
   flexible sideways; 12 E I / L^3 at the tip, 1/16 of the 2 mm rod's). Fitted at a level
   (the default, `Fit`), the tread's dashpots at a foam's loss (`TREAD_LOSS_FACTOR`). Fitted in
   the stuck limit (``--stuck``), the single bearing's presliding softened (`BEARING_FACTOR`) so
   the first vertical mode sits near the seed's 9 Hz hump, a stand-in for the bearing sliding at
   the test level (two bearings stick, and keep their stuck limit).
2. **The freedoms searched** (`PINS`, `BUSHES`, `SEARCHED`): each arm's hinge pin lets the arm
   float along the pin, and its two lugs give sideways and across the pin, alike (a slide joint
   each) or oppositely, which turns the arm about the pin's middle (yaw and pitch, the same lugs'
   stiffness times the half spacing squared: `LUG_TURNS`); linear springs, an effective
   stiffness whose origin, a pin's clearance, the bush's contact or the bulkhead's lugs'
   bending, is not modelled, the same at every level; the steering linkage (tie rod to the
   servo); the tread's fore-aft and lateral stiffness; the lower arm's twist and bend and the
   upper arm's in-plane bend, as factors on their sections; the foam's radial springs'
   spacing, at the contact patch's radius of gyration across its width, inside what a 40-90 mm
   patch gives (`RADIAL_HALF_SPACING_RANGE_M`; the twin has 30 mm either side); and the shock
   seal's breakaway force, which with the bearing's friction sets the first hump at a level.
3. **The criterion**, on the short and the long stinger: the hub z accelerance per load-cell
   force peaks at 13.5, 14.7 and 16.5 Hz, and each peak's mode keeps at least 60 % of its strain
   energy in the corner (`rig.energy.SIDES`). In the stuck limit, the linear twin's FRF
   (`rig.measure.linear.measured_frf`) and modes. At a level (`STATED_LEVEL_N` unless
   ``--level``), the quasi-linear twin's FRF (`rig.measure.quasilinear`: what the stepped sine
   measures there) and the modes of the twin equivalent at that level on the triplet's middle
   line (`equivalent_at_level`); three of those modes near the triplet and corner-owned
   (`mode_cost`: smooth where a peak can vanish into its neighbour); and the sprung mass's first
   hump near 9 Hz. Nelder-Mead on the log-parameters from a fixed start (deterministic); a
   point whose pins give more than `PIN_GIVE_LIMIT_M` under the corner's own load
   (`pin_give_m`) is refused.

It reports the best point's peaks, modes and energy shares on the short, long and plastic
stingers and with two bearings, and the diagnostics it was not searched for (`predictions`):
the stiff coil spring's change of the car per band, the suspension alone's anti-resonances and
the arm phase tests, measured as the fit measures; and the hub peaks a stepped sine would
measure at three levels (`hub_peaks_at_level_5_25_hz`, quasi-linear, the bearing's friction
doing the softening). A few minutes per hundred evaluations.

    python experiments/investigations/corner_triplet.py [--out DIR] [--evaluations N]
        [--level N | --stuck] [--start SUMMARY_JSON]
"""

from __future__ import annotations

import itertools
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from scipy.optimize import minimize

import rig
from fbs.peaks import find_peaks
from rig.calibration import Calibration
from rig.energy import line_budgets, mode_energies
from rig.errors import ModelDataError
from rig.measure.linear import measured_frf
from rig.measure.quasilinear import quasilinear_frf, quasilinear_modes
from rig.model.arm_sections import section_joint_stiffness
from rig.model.build import settled_data
from rig.model.friction import iwan_in, iwan_prefixes, iwan_tendons
from rig.model.variants import (
    STEEL_STINGERS,
    rod_lateral_stiffness_n_per_m,
    steel_stinger_of_diameter,
    stinger_length_m,
)
from rig.seed import (
    ARM_PEAKS_HZ,
    DOMINANT_PEAK_FIT_HZ,
    DOMINANT_PEAK_HZ,
    FIRST_VERTICAL_HZ,
    SOFT_CAR,
    STIFF_SPRING_N_PER_M,
)
from rig.sensitivity import element_family, stiffened
from rig.study.analysis import ARM_POINTS, phase_rows, phase_summary, stiff_spring_change_db
from rig.study.cli import finish_study, parse_study, run_study, study_parser
from rig.study.report import write_summary

#: The lower and upper pivot axes (corner.xml): pitched 12 degrees (anti-dive).
PIVOT_AXIS = (0.9781, 0.0, 0.2079)
#: Perpendicular to the pins in the arms' vertical plane, and sideways.
PIN_NORMAL_AXIS = (-0.2079, 0.0, 0.9781)
LATERAL_AXIS = (0.0, 1.0, 0.0)
#: Each arm's hinge pin: (arm body, the pin's middle, half the distance between its two lugs,
#: corner frame; the lugs at corner.xml's front and back pivot sites, 65.4 / 53.2 mm apart).
PINS = {
    "lca": ("corner/lca_inner", (0.0, -0.150, 0.045), 0.0327),
    "uca": ("corner/uca", (0.0, -0.128, 0.1155), 0.0266),
}
#: Each pin's give: the arm floats along the pin (its lugs' faces), and both lugs give alike
#: sideways and across the pin (a slide joint each, the searched stiffness the two lugs' sum),
#: or in opposite directions, which turns the arm about the pin's middle, yawing with the
#: sideways give and pitching with the give across: the same lugs' stiffness times the half
#: spacing squared (a hinge each, not searched). The upper arm's body has no freedom left for a
#: yaw hinge: its in-plane bend joint sits at the pin's middle, so the lugs' yaw goes in series
#: with it (`fixed_parts`).
BUSHES = {
    f"{arm}_bush_{give}": (arm, axis)
    for arm in PINS
    for give, axis in (
        ("float", PIVOT_AXIS),
        ("lateral", LATERAL_AXIS),
        ("vertical", PIN_NORMAL_AXIS),
    )
}
#: The turns the lugs' opposite give makes: (hinge name, arm, the give it comes from, axis).
LUG_TURNS = {
    "lca_bush_yaw": ("lca", "lca_bush_lateral", PIN_NORMAL_AXIS),
    "lca_bush_pitch": ("lca", "lca_bush_vertical", LATERAL_AXIS),
    "uca_bush_pitch": ("uca", "uca_bush_vertical", LATERAL_AXIS),
}
#: A bush's damping as a fraction of its stiffness (s): light, a plastic part's.
BUSH_DAMPING_S = 1e-5

#: 1 mm steel music wire for both steel stingers (the plastic one stays 4 mm nylon).
STINGER_DIAMETER_M = 0.001
#: The foam's radial springs either side of the wheel centre stand for a patch of pressure
#: across the tread: for a uniform pressure, two springs at 1 / sqrt 12 = 0.29 of its width give
#: its roll stiffness, 11.5-26 mm for a patch 40-90 mm wide (the tire is 90 mm wide; the foam's
#: spread across the rim is left out). Searched inside that range, its lower end rounded up.
RADIAL_HALF_SPACING_RANGE_M = (0.012, 0.026)
#: The single stuck bearing's presliding x this, so that its first vertical mode comes near the
#: seed's 9 Hz hump, as the bearing sliding at a test level puts it.
BEARING_FACTOR = 0.1
#: The rig's stand-ins x this (a pillow block's ball contacts, a bolted bulkhead).
RIG_FACTOR = 100.0
#: The tread's loss, as a loss factor at `TREAD_LOSS_REFERENCE_HZ` (its dashpots set to
#: eta k / omega there): a polyurethane foam's, 0.2-0.4 in the band (chosen). The committed
#: tread's dashpots are far lighter than that, which leaves the wheel's roll on its tread a
#: lightly damped peak below the first hump that the seed's FRFs do not show.
TREAD_LOSS_FACTOR = 0.3
TREAD_LOSS_REFERENCE_HZ = 6.0
#: The search's first simplex: each log-parameter stepped by this (about 22 %).
SIMPLEX_LOG_STEP = 0.2

#: The searched stiffnesses and their start: bushes (N/m), steering (N/m), factors on the
#: committed tread and on three arm joints' sections, the radial springs' spacing (m). The start
#: is the best point of earlier searches, so a run refines it.
SEARCHED = {
    "lca_bush_float": 2085.4,
    "uca_bush_float": 8163,
    "lca_bush_lateral": 24286,
    "uca_bush_lateral": 1926.6,
    "lca_bush_vertical": 30988,
    "uca_bush_vertical": 33387,
    "tierod_n_per_m": 8093,
    "tread_x_factor": 0.9599,
    "tread_y_factor": 0.19455,
    "lca_twist_factor": 0.25748,
    "lca_bend_factor": 1.2161,
    "uca_bend_inplane_factor": 1.1308,
    "radial_half_spacing_m": 0.01272,
    "seal_breakaway_n": 0.58297,
}
#: The arm joints the search scales from their section value (`*_factor` in `SEARCHED`).
SCALED_ARM_JOINTS = ("lca_twist", "lca_bend", "uca_bend_inplane")
BAND_HZ = (10.0, 20.0)
TRIPLET = ", ".join(f"{f:g}" for f in ARM_PEAKS_HZ)
FREQUENCY_HZ = np.arange(8.0, 24.0, 0.05)
PROMINENCE_DB = 0.3
CORNER_SHARE = 0.6


@dataclass(frozen=True)
class Fit:
    """Where the search measures: ``level_n`` None, the stuck limit with the single bearing
    softened (`BEARING_FACTOR`, a stand-in for its sliding); a coil drive level (N), the
    quasi-linear twin at it, the friction doing the softening. ``tread_loss``: the tread's
    dashpots at `TREAD_LOSS_FACTOR`."""

    level_n: float | None = None
    tread_loss: bool = False

    def describe(self) -> str:
        tread = ", the tread at its foam's loss" if self.tread_loss else ""
        if self.level_n is None:
            return f"stuck limit, the single bearing's presliding x {BEARING_FACTOR:g}{tread}"
        return f"quasi-linear twin at {self.level_n:g} N coil drive{tread}"


STUCK = Fit()


def variant_edit(
    bushes: dict[str, float], stinger: str, radial_half_spacing_m: float, has_tire: bool
):
    """A `rig.build` spec edit: the hinge pins' give (slide joints with springs, and hinges for
    the lugs' opposite give, `LUG_TURNS`), the foam's
    radial springs ``radial_half_spacing_m`` either side of the wheel centre (``has_tire``: a
    configuration without the tire has none to move) and, for a steel ``stinger``,
    `STINGER_DIAMETER_M` (its damping scaled with its stiffness, its mass kept: the file's mass
    is several times a bare 2 mm rod's, so it holds more than the rod)."""

    def edit(spec: mujoco.MjSpec) -> None:
        def add(name: str, arm: str, kind, axis, stiffness: float) -> None:
            body, pos, _ = PINS[arm]
            j = spec.body(body).add_joint()
            j.name = f"corner/{name}"
            j.type = kind
            j.pos = list(pos)
            j.axis = list(axis)
            j.stiffness = [stiffness, 0.0, 0.0]
            j.damping = [stiffness * BUSH_DAMPING_S, 0.0, 0.0]

        for name, (arm, axis) in BUSHES.items():
            add(name, arm, mujoco.mjtJoint.mjJNT_SLIDE, axis, bushes[name])
        for name, (arm, give, axis) in LUG_TURNS.items():
            add(name, arm, mujoco.mjtJoint.mjJNT_HINGE, axis, lug_turn_stiffness(arm, bushes[give]))
        for side, sign in (("left", 1.0), ("right", -1.0)):
            y = sign * radial_half_spacing_m
            if not has_tire:
                continue
            for name in (f"tire/axle_{side}", f"tire/node_{side}", f"tire/below_{side}"):
                site = _named(spec.site(name), name)
                site.pos = [site.pos[0], y, site.pos[2]]
            joint = _named(spec.joint(f"tire/foam_{side}"), f"tire/foam_{side}")
            joint.pos = [joint.pos[0], y, joint.pos[2]]
        if stinger in STEEL_STINGERS:
            steel_stinger_of_diameter(stinger, STINGER_DIAMETER_M)(spec)

    return edit


def lug_turn_stiffness(arm: str, give_n_per_m: float) -> float:
    """The arm's turn about its pin's middle when its two lugs give oppositely (N m/rad): each
    lug half the pair's ``give_n_per_m``, at half the lugs' spacing from the middle."""
    half_spacing_m = PINS[arm][2]
    return give_n_per_m * half_spacing_m**2


def _named(element, name: str):
    """``element``, or a `ModelDataError` naming what the edit expected and did not find."""
    if element is None:
        raise ModelDataError(f"corner_triplet's edit expects {name!r} in the composed model")
    return element


def fixed_parts(
    m, d, p: dict[str, float], bearings: int, soften_bearing: bool = True, tread_loss: bool = False
):
    """Arms at their sections, the rig's stand-ins stiff, the bearing softened (unless
    ``soften_bearing`` is false: at a level its friction does that), and the searched steering,
    tread and arm joints; ``tread_loss``: the tread's dashpots at `TREAD_LOSS_FACTOR`. Every part
    whose stiffness changes keeps its committed loss factor (its dashpot scaled alike): a softer
    part of the same material, not a soft spring beside the old dashpot."""
    for family, k in section_joint_stiffness().items():
        m = stiffened(m, d, family, k / m.jnt_stiffness[m.joint(family).id], keep_loss=True)
    for family in ("corner/bracket_pitch",) + (("plate_pitch",) if bearings == 1 else ()):
        m = stiffened(m, d, family, RIG_FACTOR, keep_loss=True)
    if bearings == 1 and soften_bearing:  # two bearings stick (Fig 86): their stuck limit stays
        m = stiffened(m, d, "bearing friction", BEARING_FACTOR, keep_loss=True)
    tierod = m.tendon("corner/tierod").id
    m = stiffened(
        m, d, "corner/tierod", p["tierod_n_per_m"] / m.tendon_stiffness[tierod], keep_loss=True
    )
    if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, "tire/tread_y") >= 0:
        m = stiffened(m, d, "tire/tread_x", p["tread_x_factor"], keep_loss=True)
        m = stiffened(m, d, "tire/tread_y", p["tread_y_factor"], keep_loss=True)
        if tread_loss:
            omega = 2 * math.pi * TREAD_LOSS_REFERENCE_HZ
            for name in ("tire/tread_x_left", "tire/tread_x_right", "tire/tread_y"):
                t = m.tendon(name).id
                m.tendon_damping[t] = TREAD_LOSS_FACTOR * m.tendon_stiffness[t] / omega
    for joint in SCALED_ARM_JOINTS:
        m = stiffened(m, d, f"corner/{joint}", p[f"{joint}_factor"], keep_loss=True)
    # The upper pin's lugs yawing, in series with the upper arm's in-plane bend at the pin's
    # middle; the pair's damping time the compliance-weighted mean of the two parts' (the bend's
    # own, the lugs' `BUSH_DAMPING_S`), so each keeps its loss factor.
    j = m.joint("corner/uca_bend_inplane").id
    dof = m.jnt_dofadr[j]
    bend, yaw = m.jnt_stiffness[j], uca_lug_yaw_stiffness(p)
    bend_s = m.dof_damping[dof] / bend
    m = stiffened(m, d, "corner/uca_bend_inplane", yaw / (bend + yaw))
    m.dof_damping[dof] = m.jnt_stiffness[j] * (bend_s * yaw + BUSH_DAMPING_S * bend) / (bend + yaw)
    return m


def variant(
    p: dict[str, float],
    *,
    config: str = "assembled",
    stinger: str = "short",
    bearings: int = 1,
    fit: Fit = STUCK,
    soften_bearing: bool | None = None,
    **options,
):
    """The variant at ``p`` (`SEARCHED`'s keys) of ``config``, stuck, and its rest state; the
    single bearing softened where ``fit`` measures the stuck limit (or as ``soften_bearing``
    says)."""
    if soften_bearing is None:
        soften_bearing = fit.level_n is None
    bushes = {k: p[k] for k in BUSHES}
    seal = Calibration.committed().replace(
        {("seal_friction", "breakaway_n"): p.get("seal_breakaway_n", SEARCHED["seal_breakaway_n"])}
    )
    m = rig.build(
        config,
        calibration=seal,
        stinger=stinger,
        bearings=bearings,
        friction=False,
        dissipation="physical",
        spec_edit=variant_edit(
            bushes,
            stinger,
            p["radial_half_spacing_m"],
            has_tire=config in ("assembled", "tire_only"),
        ),
        **options,
    )
    d = settled_data(m)
    return fixed_parts(m, d, p, bearings, soften_bearing, fit.tread_loss), d


def response(m, d, outputs: list[str], frequency_hz: np.ndarray, fit: Fit):
    """The FRF (per load-cell force) ``fit`` measures: the stuck twin's, or the quasi-linear
    twin's at its level."""
    if fit.level_n is None:
        return measured_frf(m, outputs=outputs, frequency_hz=frequency_hz, data=d)
    return quasilinear_frf(
        m, level_n=fit.level_n, frequency_hz=frequency_hz, outputs=outputs, data=d
    ).frf


def measure(m, d, fit: Fit = STUCK) -> dict:
    """What the search judges (`measure_stuck` or `measure_at_level`)."""
    return measure_stuck(m, d) if fit.level_n is None else measure_at_level(m, d, fit.level_n)


def measure_stuck(m, d) -> dict:
    """The hub z peaks in 10-20 Hz and the modes in 5-30 Hz with their strain shares."""
    h = measured_frf(m, outputs=["hub:z"], frequency_hz=FREQUENCY_HZ, data=d)
    peaks = [
        p.frequency_hz
        for p in find_peaks(
            FREQUENCY_HZ,
            np.abs(h.H[:, 0, 0]),
            min_prominence_db=PROMINENCE_DB,
            f_min=BAND_HZ[0],
            f_max=BAND_HZ[1],
        )
    ]
    return {"peaks_hz": [round(f, 3) for f in peaks], "modes": modes_of(m, d)}


def modes_of(m, d) -> list[dict]:
    """The modes in 5-30 Hz of what the rig measures, with their strain shares, the hinge pins'
    give apart from the arms' own flexing."""
    modes = []
    for q in mode_energies(m, d, f_min_hz=5.0, f_max_hz=30.0, driven=True):
        row = q.row()
        bush = sum(v for k, v in q.strain_by_element.items() if "_bush_" in k)
        row["bushes"] = round(bush, 3)
        row["arms_without_bushes"] = round(q.strain("arms") - bush, 3)
        modes.append(row)
    return modes


#: The predictions' frequency axis (rig_validation's).
PREDICTION_HZ = np.arange(5.0, 60.0 + 1e-9, 0.05)


def hub_accelerance(m, d, fit: Fit) -> np.ndarray:
    return np.abs(response(m, d, ["hub:z"], PREDICTION_HZ, fit).H[:, 0, 0])


def top_hz(accelerance: np.ndarray) -> float:
    """The frequency (Hz) of the largest response on `PREDICTION_HZ`, refined between lines."""
    return max(find_peaks(PREDICTION_HZ, accelerance), key=lambda q: q.magnitude_db).frequency_hz


def predictions(p: dict[str, float], fit: Fit = STUCK) -> dict:
    """The seed's diagnostics, not searched for: the stiff coil spring's change of the car's hub
    FRF per band (seed Figs 99-102: only in 10-20 Hz), the soft-tire car's 10-20 Hz peaks and
    top (Figs 111-114), the stock car's top, the suspension alone's anti-resonances in
    10-20 Hz against the car's peaks (Fig 103) and the arm phase tests (Figs 88-92,
    `rig.study.analysis.PHASE_PAIRS`), short stinger."""
    m, d = variant(p, fit=fit)
    car = hub_accelerance(m, d, fit)
    arms = response(m, d, [f"{a}:{axis}" for a in ARM_POINTS for axis in "xz"], PREDICTION_HZ, fit)
    stiff = hub_accelerance(*variant(p, fit=fit, spring_rate_n_per_m=STIFF_SPRING_N_PER_M), fit)
    bands = stiff_spring_change_db(PREDICTION_HZ, car, stiff)
    soft = hub_accelerance(*variant(p, fit=fit, tire="soft"), fit)
    alone = hub_accelerance(*variant(p, fit=fit, config="suspension_only", support="stinger"), fit)
    anti = find_peaks(PREDICTION_HZ, 1.0 / alone, f_min=BAND_HZ[0], f_max=BAND_HZ[1])
    peaks = find_peaks(
        PREDICTION_HZ, car, min_prominence_db=PROMINENCE_DB, f_min=BAND_HZ[0], f_max=BAND_HZ[1]
    )
    return {
        "stiff_spring_max_db_change": bands,
        "suspension_alone_antiresonances_10_20_hz": [round(a.frequency_hz, 3) for a in anti],
        "car_peaks_10_20_hz": [round(a.frequency_hz, 3) for a in peaks],
        "car_top_hz": round(top_hz(car), 3),
        "soft_tire_car_peaks_10_20_hz": [
            round(a.frequency_hz, 3)
            for a in find_peaks(
                PREDICTION_HZ,
                soft,
                min_prominence_db=PROMINENCE_DB,
                f_min=BAND_HZ[0],
                f_max=BAND_HZ[1],
            )
        ],
        "soft_tire_car_top_hz": round(top_hz(soft), 3),
        "arm_phase": {
            key: {k: round(v, 3) for k, v in q.items()}
            for key, q in phase_summary(arms, PREDICTION_HZ).items()
        },
    }


#: Coil drive levels (N) of the quasi-linear check at level, on lines 0.05 Hz apart (the
#: studies' default).
LEVELS_N = (0.2, 0.8, 2.0)
LEVEL_HZ = np.arange(5.0, 25.0, 0.05)


def at_levels(
    p: dict[str, float], levels_n=LEVELS_N, stingers=("short", "long"), tread_loss: bool = False
) -> dict[str, list[float]]:
    """The hub z peaks in 5-25 Hz that a stepped sine at each of ``levels_n`` would measure, by
    the quasi-linear twin (`rig.measure.quasilinear`: each friction element at its describing
    function), with the bearing not softened: the friction softens it, at its level."""
    out = {}
    for stinger in stingers:
        m, d = variant(p, stinger=stinger, fit=Fit(tread_loss=tread_loss), soften_bearing=False)
        for level in levels_n:
            q = quasilinear_frf(m, level_n=level, frequency_hz=LEVEL_HZ, outputs=["hub:z"], data=d)
            peaks = find_peaks(LEVEL_HZ, np.abs(q.frf.H[:, 0, 0]), min_prominence_db=PROMINENCE_DB)
            out[f"{stinger}_{level:g}_n"] = [round(x.frequency_hz, 3) for x in peaks]
    return out


#: The level the at-level search fits at (N of coil drive, open loop), chosen when the ringing
#: tire had the seed model's 2 % loss, with a margin below the largest drive it then carried on the
#: road plate near its peak (about 1.75 N; above it a test stops:
#: `rig.measure.readout.check_tire_on_road`). It is this investigation's own, not the studies'
#: stated level (`rig.study.measure.STATED_LEVEL_N`, load cell, force control).
STATED_LEVEL_N = 0.8
#: The line whose friction amplitudes the at-level modes are taken at: the triplet's middle.
MODE_LINE_HZ = ARM_PEAKS_HZ[1]
#: The seed's first vertical hump (heavily damped, ~9 Hz, "not very visible" at the hub, Fig 99):
#: the sprung mass's largest response in this band (`rig_validation`'s first-hump band).
HUMP_BAND_HZ = (5.0, 13.0)
#: The hump's weight against a triplet peak's in the at-level cost.
HUMP_WEIGHT = 0.5


def equivalent_at_level(m, d, level_n: float, line_hz: float = MODE_LINE_HZ):
    """A copy of ``m`` whose dry-friction elements are springs of their describing function's
    in-phase stiffness at the amplitude they move with on the line ``line_hz`` at coil drive
    ``level_n`` (the quasi-linear twin's equivalent linearisation there), each carrying at ``d``
    the force it carried: its modes are the modes a test at that level excites near that line."""
    modes = quasilinear_modes(m, level_n=level_n, frequency_hz=line_hz, data=d)
    out = m
    for prefix in iwan_prefixes(m):
        element = iwan_in(m, prefix)
        amplitude = modes.amplitude_m[prefix.rstrip("_")]
        k_eq, _ = element.describing_function(np.array([amplitude]))
        factor = float(k_eq[0]) / element.stuck_stiffness_n_per_m
        family = element_family(m.tendon(iwan_tendons(m, prefix)[0]).name)
        out = stiffened(out, d, family, factor)
    return out


def measure_at_level(m, d, level_n: float) -> dict:
    """What a stepped sine at ``level_n`` measures (quasi-linear twin): the hub z peaks in 10-20 Hz
    and in 5-25 Hz, and the first hump, the sprung mass's largest response in `HUMP_BAND_HZ`; and
    the modes in 5-30 Hz of the twin equivalent at that level on the triplet's middle line, with
    their strain shares (their damping ratios leave the friction's loss out: the equivalent twin
    carries only its in-phase stiffness)."""
    q = quasilinear_frf(
        m, level_n=level_n, frequency_hz=LEVEL_HZ, outputs=["hub:z", "sprung:z"], data=d
    )
    hub, sprung = np.abs(q.frf.H[:, 0, 0]), np.abs(q.frf.H[:, 1, 0])
    peaks = find_peaks(LEVEL_HZ, hub, min_prominence_db=PROMINENCE_DB)
    band = (LEVEL_HZ >= HUMP_BAND_HZ[0]) & (LEVEL_HZ <= HUMP_BAND_HZ[1])
    return {
        "peaks_hz": [
            round(x.frequency_hz, 3) for x in peaks if BAND_HZ[0] <= x.frequency_hz <= BAND_HZ[1]
        ],
        "peaks_5_25_hz": [round(x.frequency_hz, 3) for x in peaks],
        "first_hump_hz": round(float(LEVEL_HZ[band][np.argmax(sprung[band])]), 3),
        "modes": modes_of(equivalent_at_level(m, d, level_n), d),
    }


#: What a target of the triplet left without a peak (or a mode) costs; a matched one never costs
#: more.
MISS_COST = 5.0


def triplet_cost(frequencies_hz: list[float], penalty) -> float:
    """The best match of ``frequencies_hz`` to the triplet's targets, in order (the lowest matched
    one to the lowest matched target), any target left unmatched: a matched pair costs its
    distance (100 log^2) and ``penalty(i)`` of its item, an unmatched target `MISS_COST` (so no
    pair is kept that costs more than leaving its target unmatched)."""
    order = sorted(range(len(frequencies_hz)), key=frequencies_hz.__getitem__)
    best = MISS_COST * len(ARM_PEAKS_HZ)
    for k in range(1, min(len(ARM_PEAKS_HZ), len(order)) + 1):
        for targets in itertools.combinations(ARM_PEAKS_HZ, k):
            for items in itertools.combinations(order, k):
                c = MISS_COST * (len(ARM_PEAKS_HZ) - k)
                for i, t in zip(items, targets):
                    distance = 100 * math.log(frequencies_hz[i] / t) ** 2
                    c += distance + penalty(i)
                best = min(best, c)
    return best


def share_shortfall(share: float) -> float:
    """The cost of a mode's corner strain share below `CORNER_SHARE`."""
    return 10 * max(0.0, CORNER_SHARE - share) ** 2


def mode_cost(modes: list[dict]) -> float:
    """`triplet_cost` of the modes, each also costing its shortfall of corner strain: smooth in
    the parameters where the peaks are not (a peak can vanish into its neighbour), so it leads
    the search to a third corner mode."""
    return triplet_cost(
        [q["frequency_hz"] for q in modes], lambda i: share_shortfall(modes[i]["corner"])
    )


def cost_at_level(result: dict) -> float:
    """`cost`, `mode_cost` and the first hump's distance from the seed's ~9 Hz (log, squared,
    `HUMP_WEIGHT`)."""
    hump = HUMP_WEIGHT * 100 * math.log(result["first_hump_hz"] / FIRST_VERTICAL_HZ) ** 2
    return cost(result) + mode_cost(result["modes"]) + hump


def mode_at(modes: list[dict], f: float) -> dict | None:
    """The mode within 5 % of ``f``, nearest (a peak can sit off its mode's frequency where an
    anti-resonance is close)."""
    near = min(modes, key=lambda q: abs(math.log(q["frequency_hz"] / f)), default=None)
    if near is None or abs(math.log(near["frequency_hz"] / f)) > 0.05:
        return None
    return near


def cost(result: dict) -> float:
    """`triplet_cost` of the hub peaks, each also costing its mode's shortfall of corner strain
    (`mode_at`; a peak without a mode of its own, none)."""
    peaks, modes = result["peaks_hz"], result["modes"]

    def penalty(i: int) -> float:
        q = mode_at(modes, peaks[i])
        return share_shortfall(q["corner"] if q else 0.0)

    return triplet_cost(peaks, penalty)


#: The largest static give a pin's lugs may take under the corner's own load (m): a give a fitter
#: would see as a loose pin is not a bush carrying its load.
PIN_GIVE_LIMIT_M = 1e-3


def uca_lug_yaw_stiffness(p: dict[str, float]) -> float:
    """The upper lugs' opposite sideways give as a stiffness about the corner's z, the axis of the
    upper arm's in-plane bend joint at the pin's middle (N m/rad): about the pin's normal, times
    its z component squared."""
    return lug_turn_stiffness("uca", p["uca_bush_lateral"]) * PIN_NORMAL_AXIS[2] ** 2


def pin_give_m(m, d, p: dict[str, float]) -> float:
    """The largest static give of a pin's lugs in the settled variant ``m`` at ``d`` (m): each
    slide's deflection, each lug turn's angle times the lugs' half spacing, and the upper lugs'
    share of the yaw the in-plane bend joint carries (its moment over `uca_lug_yaw_stiffness`,
    times the half spacing). The hub's own pose cannot show it: the coil-over's free length and
    the tire hold the hub at its design height whatever the pins give."""

    def deflection(name: str) -> float:
        j = m.joint(name).id
        adr = m.jnt_qposadr[j]
        return float(d.qpos[adr] - m.qpos_spring[adr])

    gives = [abs(deflection(f"corner/{name}")) for name in BUSHES]
    gives += [abs(deflection(f"corner/{n}")) * PINS[arm][2] for n, (arm, _, _) in LUG_TURNS.items()]
    bend = m.joint("corner/uca_bend_inplane").id
    moment = m.jnt_stiffness[bend] * deflection("corner/uca_bend_inplane")
    gives.append(abs(moment) / uca_lug_yaw_stiffness(p) * PINS["uca"][2])
    return max(gives)


def search(evaluations: int, fit: Fit = STUCK, start: dict[str, float] | None = None) -> dict:
    """Nelder-Mead over `SEARCHED` from ``start`` (default `SEARCHED`'s values), judged as ``fit``
    measures, on the short and the long stinger."""
    names = list(SEARCHED)
    trace = []

    def at(z) -> dict[str, float]:
        return {n: float(v) for n, v in zip(names, np.exp(z))}

    def objective(z) -> float:
        p = at(z)
        lo, hi = RADIAL_HALF_SPACING_RANGE_M
        if not lo <= p["radial_half_spacing_m"] <= hi:
            return 1e3  # outside what a patch of this tire could be
        judge = cost if fit.level_n is None else cost_at_level
        c = 0.0
        for stinger in ("short", "long"):
            m, d = variant(p, stinger=stinger, fit=fit)
            if pin_give_m(m, d, p) > PIN_GIVE_LIMIT_M:
                return 1e3  # the pins give more than a bush carrying its load
            c += judge(measure(m, d, fit))
        if not trace or c < trace[-1]["cost"]:
            trace.append({"cost": round(c, 4), "parameters": p})
            print(f"  {len(trace)}: cost {c:.3f}", flush=True)
        return c

    start = SEARCHED | (start or {})
    z0 = np.log([start[n] for n in names])
    # A simplex of fixed log steps: scipy's default steps 5 % of each log value, which is no step
    # at all for a factor near 1 (log 0) and a step out of range for the spacing.
    simplex = np.vstack([z0, z0 + SIMPLEX_LOG_STEP * np.eye(len(names))])
    minimize(
        objective,
        z0,
        method="Nelder-Mead",
        options={
            "maxfev": evaluations,
            "xatol": 0.01,
            "fatol": 1e-4,
            "initial_simplex": simplex,
        },
    )
    return {"best": trace[-1], "improvements": len(trace)}


def triplet_line_losses(p: dict[str, float], fit: Fit, largest: int = 4) -> dict | None:
    """Where a stepped sine at the fit's level loses its energy on each of the triplet's lines
    (`rig.energy.line_budgets`, short stinger): the ``largest`` parts' shares, what damps the
    modes there. None in the stuck limit (no level)."""
    if fit.level_n is None:
        return None
    m, _ = variant(p, fit=fit)
    out = {}
    for budget in line_budgets(m, level_n=fit.level_n, frequency_hz=list(ARM_PEAKS_HZ)):
        parts = sorted(budget.loss_by_part.items(), key=lambda kv: -kv[1])[:largest]
        out[f"{budget.frequency_hz:g}_hz"] = {k: round(v, 3) for k, v in parts}
    return out


def evaluate(evaluations: int, fit: Fit = STUCK, start: dict[str, float] | None = None) -> dict:
    found = search(evaluations, fit, start)
    p = found["best"]["parameters"]
    cases = {
        "short_stinger": {"stinger": "short"},
        "long_stinger": {"stinger": "long"},
        "plastic_stinger": {"stinger": "plastic"},
        "two_bearings": {"stinger": "short", "bearings": 2},
    }
    return {
        "fixed": {
            "stinger_diameter_m": STINGER_DIAMETER_M,
            "stinger_lateral_n_per_m": {
                kind: round(
                    rod_lateral_stiffness_n_per_m(stinger_length_m(kind), STINGER_DIAMETER_M), 1
                )
                for kind in STEEL_STINGERS
            },
            "bearing_factor": BEARING_FACTOR if fit.level_n is None else None,
            "rig_factor": RIG_FACTOR,
            "level_n": fit.level_n,
            "tread_loss_factor": TREAD_LOSS_FACTOR if fit.tread_loss else None,
            "measured_on": fit.describe(),
        },
        "search": found,
        "cases": {name: measure(*variant(p, fit=fit, **kw), fit) for name, kw in cases.items()},
        "predictions": predictions(p, fit),
        "hub_peaks_at_level_5_25_hz": at_levels(p, tread_loss=fit.tread_loss),
        "loss_at_triplet_lines": triplet_line_losses(p, fit),
    }


def report_rows(summary: dict) -> list[tuple]:
    rows = [
        (
            f"best point (cost {summary['search']['best']['cost']})",
            "-",
            ", ".join(f"{k} {v:.4g}" for k, v in summary["search"]["best"]["parameters"].items()),
            "",
        )
    ]
    for name, case in summary["cases"].items():
        matched = []
        for f in case["peaks_hz"]:
            q = mode_at(case["modes"], f)
            matched.append(
                f"{f:.2f} Hz"
                + (
                    f" (corner {100 * q['corner']:.0f} %, bushes {100 * q['bushes']:.0f} %)"
                    if q
                    else " (no mode)"
                )
            )
        if "first_hump_hz" in case:
            rows.append(
                (
                    f"{name}: first hump (sprung z, {HUMP_BAND_HZ[0]:g}-{HUMP_BAND_HZ[1]:g} Hz)",
                    f"~{FIRST_VERTICAL_HZ:g} Hz, heavily damped",
                    f"{case['first_hump_hz']:.2f} Hz",
                    "hub z peaks 5-25 Hz: " + ", ".join(f"{x:.2f}" for x in case["peaks_5_25_hz"]),
                )
            )
        rows.append(
            (
                f"{name}: hub z peaks 10-20 Hz",
                f"{TRIPLET} Hz; stay with the stinger and with two bearings",
                ", ".join(matched) or "none",
                "; ".join(f"{q['frequency_hz']:.2f} Hz {q['largest']}" for q in case["modes"]),
            )
        )
    pred = summary["predictions"]
    change = pred["stiff_spring_max_db_change"]
    rows.append(
        (
            f"stiff spring ({STIFF_SPRING_N_PER_M:g} N/m): largest change of the car's hub FRF, "
            "5-10 / 10-20 / 20-60 Hz",
            "only in 10-20 Hz (Figs 99-102)",
            f"{change['5_10_hz']:.2f} / {change['10_20_hz']:.2f} / {change['20_60_hz']:.2f} dB",
            "predicted (not searched)",
        )
    )
    rows.append(
        (
            "suspension alone's anti-resonances 10-20 Hz",
            "at the car's peaks (Fig 103)",
            ", ".join(f"{a:.2f}" for a in pred["suspension_alone_antiresonances_10_20_hz"])
            or "none",
            "car peaks "
            + ", ".join(f"{a:.2f}" for a in pred["car_peaks_10_20_hz"])
            + " Hz; predicted (not searched)",
        )
    )
    rows.append(
        (
            "soft-tire car: hub z peaks 10-20 Hz; top",
            ", ".join(f"{x:g}" for x in SOFT_CAR["peaks_measured_hz"]) + " Hz (Figs 111-114)",
            ", ".join(f"{x:.2f}" for x in pred["soft_tire_car_peaks_10_20_hz"])
            + f"; top {pred['soft_tire_car_top_hz']:.2f} Hz",
            f"stock car's top {pred['car_top_hz']:.2f} Hz (seed ~{DOMINANT_PEAK_HZ:g}, the "
            f"calibration's target {DOMINANT_PEAK_FIT_HZ:g}); "
            "predicted (not searched)",
        )
    )
    rows.extend(phase_rows(pred["arm_phase"], suffix="; predicted (not searched)"))
    for line, parts in (summary.get("loss_at_triplet_lines") or {}).items():
        rows.append(
            (
                f"loss per cycle at {line.removesuffix('_hz')} Hz, {summary['fixed']['level_n']:g} N: "
                "largest parts",
                "-",
                ", ".join(f"{k} {100 * v:.0f} %" for k, v in parts.items()),
                "what damps the band's modes at the level (rig.energy.line_budgets)",
            )
        )
    for key, peaks in summary["hub_peaks_at_level_5_25_hz"].items():
        stinger, level, _ = key.split("_")
        rows.append(
            (
                f"hub z peaks 5-25 Hz at {level} N coil drive, {stinger} stinger (quasi-linear)",
                f"first hump ~{FIRST_VERTICAL_HZ:g} Hz; {TRIPLET} Hz",
                ", ".join(f"{x:.2f}" for x in peaks) or "none",
                "the bearing's friction at its level, not softened",
            )
        )
    return rows


def read_start(parser, path: Path) -> dict[str, float]:
    """The best point of an earlier run's summary.json, or a parser error saying what is wrong
    with it: unreadable, not a summary of this search, a parameter it does not search, a value
    that is not a positive number (the search moves log-parameters)."""
    try:
        start = json.loads(path.read_text())["search"]["best"]["parameters"]
    except (OSError, ValueError) as e:
        parser.error(f"--start {path}: cannot read it as JSON ({e})")
    except (KeyError, TypeError):
        parser.error(f"--start {path}: no search.best.parameters (not a corner_triplet summary)")
    if not isinstance(start, dict):
        parser.error(f"--start {path}: search.best.parameters is not a mapping")
    unknown = set(start) - set(SEARCHED)
    if unknown:
        parser.error(f"--start: unknown parameters {sorted(unknown)}; searched: {list(SEARCHED)}")
    bad = {
        k: v
        for k, v in start.items()
        if isinstance(v, bool)
        or not isinstance(v, (int, float))
        or not (math.isfinite(v) and v > 0)
    }
    if bad:
        parser.error(f"--start: values must be positive numbers, got {bad}")
    return {k: float(v) for k, v in start.items()}


def main(argv=None) -> int:
    parser = study_parser(__doc__, "corner_triplet", df_hz=None)
    parser.add_argument("--evaluations", type=int, default=150, help="search budget")
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--level",
        type=float,
        default=None,
        help="coil drive (N) the quasi-linear twin is fitted at, the tread at its foam's loss "
        f"(default {STATED_LEVEL_N:g})",
    )
    where.add_argument(
        "--stuck",
        action="store_true",
        help="fit the stuck limit instead, the single bearing softened, the tread as committed",
    )
    parser.add_argument(
        "--start", type=Path, help="start from the best point of an earlier run's summary.json"
    )
    args = parse_study(parser, argv)
    if args.evaluations < len(SEARCHED) + 1:
        parser.error(f"--evaluations must be at least {len(SEARCHED) + 1} (the first simplex)")
    level = STATED_LEVEL_N if args.level is None else args.level
    if not (math.isfinite(level) and level > 0):
        parser.error(f"--level must be a positive number of N, got {level}")
    start = None if args.start is None else read_start(parser, args.start)
    fit = STUCK if args.stuck else Fit(level, tread_loss=True)
    t0 = time.perf_counter()
    summary = evaluate(args.evaluations, fit, start)
    summary["wall_s"] = time.perf_counter() - t0
    write_summary(args.out, summary)
    return finish_study(
        args.out,
        "Which corner compliances could own the 10-20 Hz triplet?",
        report_rows(summary),
        notes=f"Measured on the {fit.describe()}, the physical dissipation with the fixed changes "
        "of the docstring; peaks of the hub z accelerance per load-cell force, modes of what "
        "the rig measures (`rig.energy.mode_energies`, driven; at a level, of the twin "
        "equivalent on the triplet's middle line). "
        "Regenerate: `python experiments/investigations/corner_triplet.py`.",
        wall_s=summary["wall_s"],
    )


if __name__ == "__main__":
    sys.exit(run_study(main))

"""Calibrate the parameters the seed leaves open against its measured peaks (seed §5.3.1).

Everything is fitted on the friction-free linearised twin, through what the rig measures
(response per load-cell force, `rig.measure.linear.measured_frf`), with the short stinger and one
bearing unless said otherwise. Stages:

1. **Tire** (stock and soft): the foam's Maxwell branch. Its relaxation time is set by
   ``omega_tau`` at the target frequency (stage 2 fits it) and its stiffness is solved so that
   the tire alone, wire-preloaded, peaks at 47.3 Hz (stock, Fig 94) and 39.8 Hz (soft,
   Fig 110). The static curve (Eq 141) is not touched: the press test still follows it.
2. **Corner, vertical**: Nelder-Mead (log parameters) over the stuck shock seal (relaxed and
   Maxwell stiffness, Maxwell damping), the stuck bearing (presliding stiffness, equivalent
   viscous term), the lower arm's bend stiffness, both arms' in-plane (fore-aft) bend
   stiffness, the foam's ``omega_tau``, the tread's fore-aft stiffness (wheel spin on the
   patch), the steering compliance (tie rod to a servo saver), the lower arm's twist, the
   bracket's fore-aft rocking and the single bearing's tilt (models/mjcf/). Targets: the
   assembled car's dominant peak at 46.5 Hz (seed: near 45 Hz, Figs 76 and 84; the stock tire
   alone 47.3 Hz) standing at least 10 dB above the 15 Hz level; the
   assembled peaks at 13.5, 14.7 and 16.5 Hz (Figs 81-84); the suspension alone on the stinger
   peaking at 45, 52 and 57 Hz (Fig 98); the first vertical mode (the mode with the largest
   bearing share below 25 Hz) at 9 Hz, showing as a hump of the FRF (a peak of 1 dB prominence
   in 7-11 Hz; Figs 76-78). During the search the foam is refitted with the closed-form
   single-mass tire (fast); stage 1 then refits it exactly and the report uses that.
2b. **Arm legs**: Nelder-Mead (log stiffness) over the bending stiffness of the lower and
   the upper arm's legs (their first bending mode, lumped, models/mjcf/corner.xml), so that the
   suspension alone on the stinger peaks at 45, 52 and 57 Hz (Fig 98): the hub z peaks in
   25-65 Hz, each target its own peak. Stage 2 fitted the rest before the legs were in the
   twin; it keeps its values.
3. **Report** both eigenvalues and FRF peaks next to the seed.
4. **The measured check**: the fit's inner loop is the linear twin (the rig's stuck limit, fast
   and smooth); its result is checked on the scripted shaker tests, stepped sines on the
   frictional rig (`rig.study.measure`), against the same rows: which the measured rig meets
   within 5 % and which the linear twin meets (``--no-measured-check`` skips it).

Under ``--dissipation physical`` only stage 2 runs, on the physical dissipation (dry friction in
the bearing and the seal, a ringing tire) as the studies' force-controlled stepped sine measures
it at ``--level`` N of load-cell force (the quasi-linear twin, `rig.measure.quasilinear`: each
evaluation a fraction of a second), over the parameters that model has (`PHYSICAL_KNOBS`: the
seal's breakaway and presliding in place of the stand-ins'), the first vertical mode that of the
line it sits on; a point whose test lifts the tire or has a line without a steady state costs
`INVALID_TEST_COST` more. Stage 3 reports the stuck limit and the rows at the level; stage 4
measures with the physical dissipation at the level. Writing its result leaves the stand-in's
own groups (stuck seal, presliding bearing, in-band foam) as they were fitted with the shared
values before. With ``--tires-only`` it runs stage 1 of the physical dissipation instead: the
ringing tires' slow Maxwell stiffness solved so that each tire alone peaks at its target, their
loss dashpots at `rig.model.tire.RINGING_TIRE_DAMPING_RATIO` (the ``tire_*_ringing`` groups only).

    python experiments/calibration/calibrate.py [--out DIR] [--dry-run] [--report-only] [--max-evaluations N]
                                    [--start-from DIR/vertical_fit_best.json] [--tires-only | --arm-legs-only]
                                    [--dissipation stand_in|physical [--tires-only]] [--level N]

Stage 2 writes its best point so far to DIR/vertical_fit_best.json at every improvement; after
an interrupt, ``--start-from`` that file picks up from there.

Each stage works on a `rig.Calibration` value and hands on a new one (`Calibration.replace`);
nothing global changes. Writes the fitted values with their provenance to
models/calibration.json (unless --dry-run) and a report to DIR (default results/calibrate/).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from itertools import combinations
from pathlib import Path

import mujoco
import numpy as np
from scipy.optimize import brentq, minimize

import rig
from fbs.peaks import find_peaks, highest_peak, peak_frequencies
from rig import Calibration
from rig.checks import first_vertical_mode, linear_modes
from rig.energy import budget_on_line
from rig.errors import CalibrationError, ConfigError, ModelDataError
from rig.measure.linear import measured_frf
from rig.measure.press import eq141_force_n, press_test
from rig.measure.quasilinear import mode_on_its_line, quasilinear_frf
from rig.model.bearing import breakaway_force_n
from rig.model.spec_tools import tendon_ids
from rig.model.tire import RINGING_TIRE_DAMPING_RATIO, WHEEL_ASSEMBLY_MASS_KG
from rig.resources import calibration_path
from rig.seed import (
    ARM_PEAKS_HZ,
    CALIBRATION_TARGETS,
    DOMINANT_PEAK_FIT_HZ,
    FIRST_VERTICAL_HZ,
    SUSPENSION_ALONE_PEAKS_HZ,
    TIRE_ALONE_HZ,
)
from rig.study.cli import default_out_dir, run_study
from rig.study.measure import DEFAULT_MEASURED_DF_HZ, STATED_LEVEL_N, Bench, Measurement
from rig.study.report import Curve, bode_figure, rel_dev, write_report, write_summary

#: Its targets, by name (`rig.seed.CALIBRATION_TARGETS`: the studies mark the rows that report
#: them "fitted", every other seed row "predicted").
TARGETS = CALIBRATION_TARGETS
TIRE_TARGETS_HZ = TIRE_ALONE_HZ
#: The soft tire's static curve and tread are the stock's times (39.8 / 47.3)^2 (tire_soft.xml).
SOFT_TIRE_FACTOR = (TIRE_TARGETS_HZ["soft"] / TIRE_TARGETS_HZ["stock"]) ** 2
FIRST_MODE_HZ = FIRST_VERTICAL_HZ
#: The first vertical mode must also show as a hump of the FRF (seed Figs 76-78: heavily damped
#: but visible, with a slight phase shift): a peak of at least 1 dB prominence in this band (Hz).
FIRST_PEAK_BAND_HZ = (7.0, 11.0)
DOMINANT_PEAK_HZ = DOMINANT_PEAK_FIT_HZ
DOMINANCE_DB = 10.0
SUSPENSION_PEAKS_HZ = SUSPENSION_ALONE_PEAKS_HZ
ARM_TARGETS_HZ = ARM_PEAKS_HZ
#: Frequency axis of every fit (Hz).
FIT_AXIS_HZ = np.arange(1.0, 70.0, 0.05)
#: Stage 2b's band of the suspension alone's peaks (Hz).
SUSPENSION_BAND_HZ = (25.0, 65.0)
#: The physical fit's axis for the suspension alone: its band's lines.
SUSPENSION_AXIS_HZ = FIT_AXIS_HZ[
    (FIT_AXIS_HZ >= SUSPENSION_BAND_HZ[0]) & (FIT_AXIS_HZ <= SUSPENSION_BAND_HZ[1])
]

#: Stage 2's parameters: name -> path in the calibration.
VERTICAL_KNOBS = {
    "seal_static": ("shock_seal", "static_stiffness_n_per_m"),
    "seal_maxwell": ("shock_seal", "maxwell_stiffness_n_per_m"),
    "seal_damping": ("shock_seal", "maxwell_damping_n_s_per_m"),
    "bearing_stiffness": ("bearing", "presliding_stiffness_n_per_m"),
    "bearing_damping": ("bearing", "presliding_damping_n_s_per_m"),
    "lca_bend": ("arm_joints", "lca_bend", "stiffness_n_m_per_rad"),
    "omega_tau": ("tire_stock", "omega_tau_at_peak"),
    "tread_x": ("tire_stock", "tread_x_stiffness_n_per_m"),
    "steering": ("corner", "tierod_stiffness_n_per_m"),
    "lca_inplane": ("arm_joints", "lca_bend_inplane", "stiffness_n_m_per_rad"),
    "uca_inplane": ("arm_joints", "uca_bend_inplane", "stiffness_n_m_per_rad"),
    "lca_twist": ("arm_joints", "lca_twist", "stiffness_n_m_per_rad"),
    "bracket_pitch": ("bracket_mount", "pitch", "stiffness_n_m_per_rad"),
    "plate_tilt": ("bearing", "tilt_stiffness_n_m_per_rad"),
}
#: The load-cell force amplitude (N) the physical dissipation is fitted at by default: the
#: stated level (`rig.study.measure.STATED_LEVEL_N`), below the force-controlled level at which
#: the ringing tire first lifts off the road plate (`experiments/investigations/dissipation.py`,
#: ``lift_off``).
PHYSICAL_FIT_LEVEL_N = STATED_LEVEL_N
#: Stage 2's parameters under the physical dissipation (``--level``): the stand-in's that the
#: physical model shares, and the seal's dry friction in place of the stand-ins' stuck seal,
#: presliding bearing and in-band foam relaxation (which it does not have). The bearing's
#: friction is the seed's (mu times the tilt test's load) and its presliding distance a
#: catalogue's: neither is fitted.
PHYSICAL_KNOBS = {
    name: VERTICAL_KNOBS[name]
    for name in (
        "lca_bend",
        "tread_x",
        "steering",
        "lca_inplane",
        "uca_inplane",
        "lca_twist",
        "bracket_pitch",
        "plate_tilt",
    )
} | {
    "seal_breakaway": ("seal_friction", "breakaway_n"),
    "seal_presliding": ("seal_friction", "presliding_m"),
}
#: What a point of the physical fit costs on top of its misses when its test at the level is
#: invalid (the tire lifts off the road plate on some line, or a line has no steady state):
#: more than missing every peak target (1.09 + 7 x 0.09 = 1.72), so the search keeps to points
#: the rig could measure.
INVALID_TEST_COST = 2.0
#: Weight of the first vertical mode in stage 2's cost: a target like the others. (It was 0.1
#: while the twin's 0.41 kg wheel could not put the first mode near 9 Hz and the dominant peak
#: near 45 Hz at once; with most of the unsprung mass in the wheel, models/mjcf/corner.xml, it can.)
FIRST_MODE_WEIGHT = 1.0


T = "experiments/calibration/calibrate.py"
#: What each stage does, written once into the calibration's sources (the groups name them).
SOURCES = {
    "stage 1": (
        f"{T} stage 1: the foam's Maxwell branch, its stiffness solved so that the wire-preloaded tire alone peaks at "
        f"{TIRE_TARGETS_HZ['stock']} Hz (stock, seed Fig 94) or {TIRE_TARGETS_HZ['soft']} Hz (soft, Fig 110), its damping "
        "from omega tau at that peak"
    ),
    "stage 2": (
        f"{T} stage 2: Nelder-Mead on the linearised twin (short stinger, one bearing) against the dominant assembled peak "
        f"({DOMINANT_PEAK_HZ} Hz), the assembled peaks {ARM_TARGETS_HZ} Hz, the suspension-alone peaks "
        f"{SUSPENSION_PEAKS_HZ} Hz and the first vertical mode ({FIRST_MODE_HZ} Hz, as a mode and as a peak, weight "
        f"{FIRST_MODE_WEIGHT})"
    ),
    "stage 2 physical": (
        f"{T} stage 2 --dissipation physical: Nelder-Mead on the physical dissipation's force-controlled "
        "quasi-linear stepped sine at {level:g} N of load-cell force (short stinger, one bearing) against stage 2's "
        "targets, the first vertical mode that of the line it sits on; a point whose test lifts the tire or has a "
        "line without a steady state penalised, a start or a result that does either refused"
    ),
    "stage 1 physical": (
        f"{T} stage 1 --dissipation physical --tires-only: the ringing foam's slow Maxwell branch, its stiffness "
        f"solved so that the wire-preloaded tire alone peaks at {TIRE_TARGETS_HZ['stock']} Hz (stock, seed Fig 94) or "
        f"{TIRE_TARGETS_HZ['soft']} Hz (soft, Fig 110), with the loss dashpot beside it at "
        f"{RINGING_TIRE_DAMPING_RATIO:g} of critical on the wheel's mass at that peak"
    ),
    "stage 2b": (
        f"{T} stage 2b: Nelder-Mead on the suspension alone's hub z peaks in {SUSPENSION_BAND_HZ[0]:g}-"
        f"{SUSPENSION_BAND_HZ[1]:g} Hz against {SUSPENSION_PEAKS_HZ} Hz (seed Fig 98), the rest kept at stage 2's values"
    ),
}
#: Each group's provenance after the stage that fits it.
PROVENANCE = {
    "stage 2": {
        "arm_joints": "stiffness: stage 2; damping: chosen",
        "bracket_mount": "pitch stiffness: stage 2; its damping: chosen (a hand search of the 10-20 Hz peaks)",
        "bearing": (
            "presliding stiffness and damping, tilt stiffness: stage 2, at reference_friction_n (the assembled car's "
            "friction force on one bearing, short stinger), which rig.build scales by each configuration's friction "
            "force (two bearings: 0.057 / 0.013); tilt damping: chosen (a hand search of the 10-20 Hz peaks); length: "
            "the TWN8 bearing's"
        ),
        "corner": "tie-rod (steering) stiffness: stage 2",
        "shock_seal": "stage 2",
    },
    "stage 2 physical": {
        "arm_joints": "stiffness: stage 2 physical; damping: chosen",
        "bracket_mount": "pitch stiffness: stage 2 physical; its damping: chosen (a hand search of the 10-20 Hz peaks)",
        "bearing": (
            "tilt stiffness: stage 2 physical; presliding stiffness and damping (the stand-in's): stage 2, at "
            "reference_friction_n, which rig.build scales by each configuration's friction force (two bearings: "
            "0.057 / 0.013); tilt damping: chosen (a hand search of the 10-20 Hz peaks); length: the TWN8 bearing's"
        ),
        "corner": "tie-rod (steering) stiffness: stage 2 physical",
        "seal_friction": "breakaway force and presliding distance: stage 2 physical; 8 Jenkins elements",
        "tire_stock": (
            "Maxwell stiffness and damping: stage 1, at omega tau from stage 2; fore-aft tread stiffness: stage 2 "
            "physical; lateral tread stiffness: chosen"
        ),
    },
    "stage 2b": {
        "arm_legs": "stiffness: stage 2b; damping: chosen (light: the seed's 52 / 57 Hz peaks are sharp)"
    },
    "stage 1 physical": {
        f"tire_{tire}_ringing": (
            "Maxwell stiffness and loss dashpot: stage 1 physical (the dashpot at the chosen damping ratio); "
            "relaxation time: chosen (models/README.md, Dissipation)"
        )
        for tire in ("stock", "soft")
    },
    "stage 1": {
        "tire_stock": (
            "Maxwell stiffness and damping: stage 1, at omega tau from stage 2; fore-aft tread stiffness: stage 2; "
            "lateral tread stiffness: chosen"
        ),
        "tire_soft": (
            "Maxwell stiffness and damping: stage 1, at the stock tire's omega tau; tread stiffness: the stock's times "
            "the soft static curve's factor (39.8 / 47.3)^2"
        ),
    },
}


def refitted(cal: Calibration, stage: str, **settings) -> Calibration:
    """``cal`` with the provenance of the groups ``stage`` fits and the stage's description
    (its ``settings`` filled in: the physical fit's ``level``)."""
    return cal.replace(
        provenance=PROVENANCE[stage], sources={stage: SOURCES[stage].format(**settings)}
    )


def with_soft_tread(cal: Calibration) -> Calibration:
    """``cal`` with the soft foam's fore-aft tread the stock's scaled like its static curve
    (tire_soft.xml)."""
    return cal.replace(
        {
            ("tire_soft", "tread_x_stiffness_n_per_m"): SOFT_TIRE_FACTOR
            * cal.value("tire_stock", "tread_x_stiffness_n_per_m")
        }
    )


# ----------------------------------------------------------------------------- stage 1: tire
def tire_alone_peak(cal: Calibration, tire: str, f, dissipation: str = "stand_in") -> float:
    """Peak (Hz) of the wire-preloaded tire alone, response per load-cell force (Fig 94)."""
    m = rig.build("tire_only", calibration=cal, tire=tire, dissipation=dissipation)
    H = measured_frf(m, outputs=["hub:z"], frequency_hz=f)
    peak = highest_peak(f, H.response("hub:z", "hub:z"))
    return peak.frequency_hz if peak else float("nan")


def with_maxwell(cal: Calibration, tire: str, k1: float, omega_tau: float) -> Calibration:
    """``cal`` with a tire's Maxwell branch set by its stiffness and omega tau at its target."""
    g = f"tire_{tire}"
    return cal.replace(
        {
            (g, "maxwell_stiffness_n_per_m"): k1,
            (g, "maxwell_damping_n_s_per_m"): omega_tau
            * k1
            / (2 * math.pi * TIRE_TARGETS_HZ[tire]),
            (g, "omega_tau_at_peak"): omega_tau,
        }
    )


def fit_tire(cal: Calibration, tire: str, omega_tau: float) -> tuple[Calibration, dict]:
    target = TIRE_TARGETS_HZ[tire]
    f = np.arange(0.5 * target, 2.0 * target, 0.01)

    def residual(k1):
        return tire_alone_peak(with_maxwell(cal, tire, k1, omega_tau), tire, f) - target

    start = closed_form_maxwell(tire, omega_tau, tire_tangent(cal, tire), WHEEL_ASSEMBLY_MASS_KG)
    k1 = brentq(residual, 0.6 * start, 1.6 * start, xtol=1.0)
    cal = with_maxwell(cal, tire, k1, omega_tau)
    return cal, {
        "maxwell_stiffness_n_per_m": round(k1, 1),
        "omega_tau_at_peak": omega_tau,
        "maxwell_damping_n_s_per_m": round(
            cal.value(f"tire_{tire}", "maxwell_damping_n_s_per_m"), 3
        ),
        "peak_hz": tire_alone_peak(cal, tire, f),
    }


def with_ringing(cal: Calibration, tire: str, k1: float, damping_ratio: float) -> Calibration:
    """``cal`` with a ringing tire's slow Maxwell stiffness ``k1`` and the loss dashpot beside it
    at ``damping_ratio`` of critical on the wheel's mass at the tire's target peak."""
    omega = 2 * math.pi * TIRE_TARGETS_HZ[tire]
    return cal.replace(
        {
            (f"tire_{tire}_ringing", "maxwell_stiffness_n_per_m"): k1,
            (f"tire_{tire}_ringing", "loss_damping_n_s_per_m"): round(
                2 * damping_ratio * WHEEL_ASSEMBLY_MASS_KG * omega, 3
            ),
        }
    )


def fit_ringing_tire(
    cal: Calibration, tire: str, damping_ratio: float = RINGING_TIRE_DAMPING_RATIO
) -> tuple[Calibration, dict]:
    """Stage 1 of the physical dissipation: the ringing tire's Maxwell stiffness solved so that
    the tire alone peaks at its target, its loss dashpot at ``damping_ratio``."""
    target = TIRE_TARGETS_HZ[tire]
    f = np.arange(0.5 * target, 2.0 * target, 0.01)
    start = float(cal.value(f"tire_{tire}_ringing", "maxwell_stiffness_n_per_m"))

    def residual(k1):
        return (
            tire_alone_peak(with_ringing(cal, tire, k1, damping_ratio), tire, f, "physical")
            - target
        )

    k1 = round(brentq(residual, 0.5 * start, 2.0 * start, xtol=1.0), 1)
    cal = with_ringing(cal, tire, k1, damping_ratio)
    return cal, {
        "maxwell_stiffness_n_per_m": k1,
        "damping_ratio": damping_ratio,
        "loss_damping_n_s_per_m": cal.value(f"tire_{tire}_ringing", "loss_damping_n_s_per_m"),
        "peak_hz": tire_alone_peak(cal, tire, f, "physical"),
    }


def closed_form_maxwell(
    tire: str, omega_tau: float, tangent_n_per_m: float, mass_kg: float
) -> float:
    """Maxwell stiffness putting a single mass on the standard linear solid at the target peak.

    A fast stand-in for stage 1 during the search (the wheel on its foam, vertical only)."""
    target = TIRE_TARGETS_HZ[tire]
    w0 = 2 * math.pi * target
    f = np.arange(0.4 * target, 2.0 * target, 0.01)
    w = 2 * math.pi * f

    def residual(k1):
        tau = omega_tau / w0
        K = tangent_n_per_m + k1 * 1j * w * tau / (1 + 1j * w * tau)
        return f[np.argmax(np.abs(w**2 / (K - w**2 * mass_kg)))] - target

    return brentq(residual, 1e3, 1e6, xtol=1.0)


def tire_tangent(cal: Calibration, tire: str) -> float:
    """Small-amplitude static stiffness (N/m) of the tire at its preload: the active ramp's slope."""
    m = rig.build("tire_only", calibration=cal, tire=tire, excitation="virtual")
    d = rig.settled_data(m)
    mujoco.mj_forward(m, d)
    k = 0.0
    for t in tendon_ids(m, "tire/static_"):
        if d.ten_length[t] < m.tendon_lengthspring[t, 0]:
            k += m.tendon_stiffness[t]
    return float(k)


# ----------------------------------------------------------------------------- stage 2: corner
def reference_friction(cal: Calibration) -> float:
    """Bearing breakaway force (N) of the assembled car on one bearing, short stinger: the state
    the presliding terms are fitted in (`rig.model.bearing.set_bearing` scales them with it)."""
    return breakaway_force_n(rig.build("assembled", calibration=cal, stinger="short"))


def hub_response(cal: Calibration, config: str, **options):
    m = rig.build(config, calibration=cal, friction=False, **options)
    return m, measured_frf(m, outputs=["hub:z"], frequency_hz=FIT_AXIS_HZ).response(
        "hub:z", "hub:z"
    )


def evaluate(cal: Calibration, level_n: float | None = None) -> dict:
    """Stage 2's rows of ``cal``: the assembled car's and the suspension alone's hub z peaks
    (Hz, dB), the car's 15 Hz level and its modes (Hz, damping ratio, bearing share).

    ``level_n`` None: the friction-free twin (the stand-in dissipation's stuck limit, which is
    what it measures). A level (N of load-cell force): the physical dissipation as the studies'
    force-controlled stepped sine measures it there, each friction element at its describing
    function (`rig.measure.quasilinear`), the modes those of the line the first vertical mode
    sits on; with how far the tire's road force swings past its static load on the worst line
    (``lift_off``: 0 when the tire stays on) and the lines whose steady state was not found."""
    if level_n is None:
        f = FIT_AXIS_HZ
        m, H = hub_response(cal, "assembled", stinger="short")
        _, S = hub_response(cal, "suspension_only", support="stinger", stinger="short")
        modes, lift, unconverged, fs = linear_modes(m), 0.0, 0, f
    else:
        f, fs = FIT_AXIS_HZ, SUSPENSION_AXIS_HZ
        m, d, q = physical_test(cal, level_n, "assembled", stinger="short")
        _, _, s = physical_test(cal, level_n, "suspension_only", support="stinger", stinger="short")
        H, S = (x.frf.response("hub:z", "hub:z") for x in (q, s))
        modes, _ = modes_on_first_vertical_line(m, d, q)
        lift = q.lift_excess()
        unconverged = int((~q.converged).sum() + (~s.converged).sum())
    return {
        "assembled_peaks": [(p.frequency_hz, p.magnitude_db) for p in find_peaks(f, H)],
        "level_15_hz_db": float(20 * np.log10(abs(H[np.argmin(abs(f - 15.0))]))),
        "suspension_peaks": [(p.frequency_hz, p.magnitude_db) for p in find_peaks(fs, S)],
        "modes": modes,
        "lift_off": lift,
        "unconverged_lines": unconverged,
    }


def at_level(m, level_n: float, f: np.ndarray, data=None):
    """The force-controlled quasi-linear stepped sine of ``m`` at ``level_n`` (N), hub z."""
    return quasilinear_frf(
        m, level_n=level_n, frequency_hz=f, outputs=["hub:z"], data=data, control="force"
    )


def physical_test(cal: Calibration, level_n: float, config: str, **options):
    """``config`` built with the physical dissipation, its settled state and its `at_level` test
    on the fit's axis (a car: `FIT_AXIS_HZ`; the suspension alone: `SUSPENSION_AXIS_HZ`, since
    below it the friction-damped plate has no steady state at a level the tire carries)."""
    m = rig.build(config, calibration=cal, dissipation="physical", **options)
    d = rig.settled_data(m)
    axis = FIT_AXIS_HZ if config == "assembled" else SUSPENSION_AXIS_HZ
    return m, d, at_level(m, level_n, axis, d)


def modes_on_first_vertical_line(m, d, q) -> tuple[list[tuple[float, float, float]], float]:
    """The quasi-linear twin's modes, as `rig.checks.linear_modes` lists them (Hz, damping
    ratio, bearing share), on the line its first vertical mode (`rig.checks.first_vertical_mode`:
    the largest bearing share below 25 Hz) sits on, from the seed's 9 Hz
    (`rig.measure.quasilinear.mode_on_its_line`); and that line (Hz)."""
    slide = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")]
    modes, _, line, _ = mode_on_its_line(
        m, q, FIRST_MODE_HZ, lambda modes, line: modes.most_moving(slide, 0.0, 25.0), data=d
    )
    listed = [
        (float(fk), float(zk), float(sk))
        for fk, zk, sk in zip(modes.frequency_hz, modes.damping_ratio, modes.shares(slide))
        if fk < q.frf.frequency_hz[-1]
    ]
    return listed, line


def _match(peaks, targets, lo, hi) -> float:
    """Squared relative misses of ``targets`` by the peaks in [lo, hi], each peak serving one
    target (ascending order kept); a target left without a peak costs 0.3**2."""
    found = sorted(x for x, _ in peaks if lo <= x <= hi)
    targets = sorted(targets)
    if len(found) >= len(targets):  # the best ordered choice of len(targets) peaks
        return min(
            sum((x / t - 1) ** 2 for x, t in zip(c, targets))
            for c in combinations(found, len(targets))
        )
    best = (
        min(
            sum((x / t - 1) ** 2 for x, t in zip(found, c))
            for c in combinations(targets, len(found))
        )
        if found
        else 0.0
    )
    return best + (len(targets) - len(found)) * 0.3**2


def vertical_cost(r: dict) -> float:
    top = max(r["assembled_peaks"], key=lambda q: q[1], default=None)
    if top is None or top[0] < 30.0:
        e = 0.09 + 1.0
    else:
        e = (top[0] / DOMINANT_PEAK_HZ - 1) ** 2 + 0.01 * max(
            0.0, DOMINANCE_DB - (top[1] - r["level_15_hz_db"])
        ) ** 2
    e += _match(r["suspension_peaks"], SUSPENSION_PEAKS_HZ, 30.0, 60.0)
    e += _match(r["assembled_peaks"], ARM_TARGETS_HZ, 10.0, 20.0)
    f1, _, _ = first_vertical_mode(r["modes"])
    e += FIRST_MODE_WEIGHT * _match(r["assembled_peaks"], (FIRST_MODE_HZ,), *FIRST_PEAK_BAND_HZ)
    if r["lift_off"] > 0 or r["unconverged_lines"]:
        e += INVALID_TEST_COST + r["lift_off"]
    if not math.isfinite(f1):  # no first vertical mode below 25 Hz
        return e + INVALID_TEST_COST
    return e + FIRST_MODE_WEIGHT * (f1 / FIRST_MODE_HZ - 1) ** 2


def fit_vertical(
    cal: Calibration,
    max_evaluations: int,
    best_file: Path | None = None,
    start: dict | None = None,
    level_n: float | None = None,
) -> tuple[Calibration, dict]:
    """Stage 2's Nelder-Mead. Every improvement is written to ``best_file`` at once (so an
    interrupted fit loses nothing); ``start`` (a file written that way) is the starting point.
    ``level_n`` None: the stand-in dissipation on the friction-free twin (`VERTICAL_KNOBS`); a
    level (N): the physical dissipation at that load-cell force (`PHYSICAL_KNOBS`, `evaluate`)."""
    tangent = tire_tangent(cal, "stock") if level_n is None else None
    knobs = VERTICAL_KNOBS if level_n is None else PHYSICAL_KNOBS
    names = list(knobs)
    best = {"cost": math.inf}

    def at(z) -> Calibration:
        trial = cal.replace({knobs[name]: v for name, v in zip(names, np.exp(z))})
        if level_n is not None:  # the physical model has no in-band foam relaxation to refit
            return trial
        ot = trial.value("tire_stock", "omega_tau_at_peak")
        return with_maxwell(
            trial, "stock", closed_form_maxwell("stock", ot, tangent, WHEEL_ASSEMBLY_MASS_KG), ot
        )

    def cost(z):
        try:
            c = vertical_cost(evaluate(at(z), level_n))
        except (
            ConfigError,
            CalibrationError,
            ModelDataError,
        ):  # a mistake, not a bad parameter set
            raise
        except (
            RuntimeError,
            ValueError,
        ) as exc:  # a parameter set that does not settle, or whose peaks are not found
            print(f"  rejected: {exc}", flush=True)
            return 10.0
        if c < best["cost"]:
            best.update(cost=c, z=z.copy())
            print(
                f"  cost {c:.4f}: " + ", ".join(f"{n} {v:.4g}" for n, v in zip(names, np.exp(z))),
                flush=True,
            )
            if best_file is not None:
                tmp = best_file.with_suffix(".tmp")
                tmp.write_text(
                    json.dumps(
                        {
                            "cost": c,
                            "values": dict(zip(names, map(float, np.exp(z)))),
                            "dissipation": "stand_in" if level_n is None else "physical",
                            "level_n": level_n,
                        },
                        indent=2,
                    )
                    + "\n"
                )
                tmp.replace(best_file)
        return c

    if start is not None:
        fitted = (start.get("dissipation", "stand_in"), start.get("level_n"))
        if fitted != ("stand_in" if level_n is None else "physical", level_n):
            raise SystemExit(
                f"--start-from: that fit was of the {fitted[0]} dissipation"
                + (f" at {fitted[1]:g} N" if fitted[1] is not None else "")
                + "; this one is not: give the same --dissipation and --level"
            )
        unknown = set(start["values"]) - set(names)
        if unknown:
            raise SystemExit(
                f"--start-from: unknown parameters {sorted(unknown)}; stage 2 fits {names}"
            )
        cal = cal.replace({knobs[name]: v for name, v in start["values"].items()})
    z0 = np.log([cal.value(*knobs[n]) for n in names])
    minimize(
        cost, z0, method="Nelder-Mead", options=dict(maxfev=max_evaluations, xatol=1e-3, fatol=1e-6)
    )
    return at(best["z"]), {n: float(v) for n, v in zip(names, np.exp(best["z"]))} | {
        "cost": best["cost"]
    }


# ----------------------------------------------------------------------------- stage 2b: arm legs
ARM_LEG_KNOBS = {
    "lca_leg": ("arm_legs", "lca_leg_bend", "stiffness_n_m_per_rad"),
    "uca_leg": ("arm_legs", "uca_leg_bend", "stiffness_n_m_per_rad"),
}


def suspension_alone_peaks(cal: Calibration) -> list[tuple[float, float]]:
    """(Hz, dB) peaks of the suspension alone on the short stinger, hub z per load-cell force."""
    _, S = hub_response(cal, "suspension_only", support="stinger", stinger="short")
    return [(p.frequency_hz, p.magnitude_db) for p in find_peaks(FIT_AXIS_HZ, S)]


def fit_arm_legs(cal: Calibration, max_evaluations: int = 60) -> tuple[Calibration, dict]:
    """Stage 2b: the legs' bending stiffnesses for the suspension alone's 45, 52 and 57 Hz."""
    names = list(ARM_LEG_KNOBS)

    def at(z) -> Calibration:
        return cal.replace({ARM_LEG_KNOBS[name]: v for name, v in zip(names, np.exp(z))})

    def cost(z):
        return _match(suspension_alone_peaks(at(z)), SUSPENSION_PEAKS_HZ, *SUSPENSION_BAND_HZ)

    z0 = np.log([cal.value(*ARM_LEG_KNOBS[n]) for n in names])
    # Nelder-Mead evaluates the start first and returns the best point it evaluated, so the
    # result is never worse than the start.
    r = minimize(
        cost, z0, method="Nelder-Mead", options=dict(maxfev=max_evaluations, xatol=1e-3, fatol=1e-7)
    )
    return at(r.x), {n: float(v) for n, v in zip(names, np.exp(r.x))} | {"cost": float(r.fun)}


# ----------------------------------------------------------------------------- report
def peaks_report(cal: Calibration, out: Path, dissipation: str = "stand_in") -> dict:
    f = FIT_AXIS_HZ
    res = {}
    curves = []
    for label, config, kw in (
        ("short stinger, 1 bearing", "assembled", dict(stinger="short")),
        ("short stinger, 2 bearings", "assembled", dict(stinger="short", bearings=2)),
        ("wire", "assembled", dict(excitation="wire")),
        (
            "suspension alone on the stinger",
            "suspension_only",
            dict(support="stinger", stinger="short"),
        ),
    ):
        m, H = hub_response(cal, config, dissipation=dissipation, **kw)
        f1, z1, _ = first_vertical_mode(linear_modes(m))
        res[label] = {
            "hub_peaks_hz": peak_frequencies(f, H),
            "first_vertical_mode_hz": f1,
            "first_vertical_damping_ratio": z1,
            "modes_hz": [round(q[0], 2) for q in linear_modes(m)],
        }
        curves.append(Curve(f, H, label, "--" if config == "suspension_only" else "-"))
    bode_figure(
        out / "calibrated_hub_accelerance.png",
        curves,
        title="Linearised hub accelerance per load-cell force after calibration",
        ylabel="accelerance (1/kg)",
    )
    return res


def at_level_report(cal: Calibration, level_n: float) -> dict:
    """The physical dissipation at ``level_n`` (N, force control): per configuration the
    quasi-linear hub z peaks, whether the tire lifts or a line has no steady state, and for the
    cars the first vertical mode on its line with the share of that line's loss in friction
    hysteresis (`rig.energy.line_budgets`)."""
    out = {}
    for label, config, kw in (
        ("short stinger, 1 bearing", "assembled", dict(stinger="short")),
        ("short stinger, 2 bearings", "assembled", dict(stinger="short", bearings=2)),
        (
            "suspension alone on the stinger",
            "suspension_only",
            dict(support="stinger", stinger="short"),
        ),
    ):
        m, d, q = physical_test(cal, level_n, config, **kw)
        entry = {
            "hub_peaks_hz": peak_frequencies(q.frf.frequency_hz, q.frf.response("hub:z", "hub:z")),
            "lifts_tire": bool(q.lifts_tire().any()),
            "unconverged_lines": int((~q.converged).sum()),
        }
        if config == "assembled":
            modes, line = modes_on_first_vertical_line(m, d, q)
            f1, z1, _ = first_vertical_mode(modes)
            if math.isfinite(f1):  # none below 25 Hz: nothing to budget
                entry |= {
                    "first_vertical_mode_hz": f1,
                    "first_vertical_damping_ratio": z1,
                    "first_vertical_line_hz": line,
                    "first_vertical_hysteresis_share": budget_on_line(m, q, line).hysteresis_share,
                }
        out[label] = entry
    return out


#: How close a row's peak must be to the seed's to count as met (REFERENCE §4: within 5 %).
ROW_TOLERANCE = 0.05


def _within(found, targets, lo: float, hi: float) -> bool:
    """Every target has a peak of its own in [lo, hi] within `ROW_TOLERANCE` (targets and
    peaks matched in ascending order, so one broad peak cannot stand for two targets)."""
    found, targets = sorted(x for x in found if lo <= x <= hi), sorted(targets)
    return any(
        all(abs(x / t - 1) <= ROW_TOLERANCE for x, t in zip(c, targets))
        for c in combinations(found, len(targets))
    )


def measured_check(cal: Calibration, measurement: Measurement) -> dict:
    """The calibration's rows, as the rig measures them and as the linear twin gives them: the
    hub z peaks of the configurations the fit targets, each row met or not within 5 %.

    The fit's inner loop is the linear twin (fast, smooth); this is its final check on the
    scripted shaker tests, friction on (`rig.study.measure`). Peaks of the hub z accelerance,
    as the fit's."""
    rows = {}
    timestep = None
    for method in ("shaker", "linear"):
        bench = Bench(dataclasses.replace(measurement, method=method))
        f = bench.lines(1.0, 70.0)

        def hub(name, config, bench=bench, f=f, **kw):
            model = bench.measurement.build(config, calibration=cal, **kw)
            return bench.hub_z(name, model, f).to("accelerance").response("hub:z", "hub:z")

        one_h = hub("one bearing", "assembled", stinger="short")
        one = peak_frequencies(f, one_h)
        two = peak_frequencies(f, hub("two bearings", "assembled", stinger="short", bearings=2))
        susp = peak_frequencies(
            f, hub("suspension alone", "suspension_only", support="stinger", stinger="short")
        )
        tires = {
            t: peak_frequencies(f, hub(f"{t} tire alone", "tire_only", tire=t))
            for t in ("stock", "soft")
        }
        top = highest_peak(f, one_h, f_min=30.0)
        timestep = bench.timestep_s
        rows[method] = {
            "first vertical hump 7-11 Hz, 1 bearing": (
                [x for x in one if 7 <= x <= 11],
                _within(one, (FIRST_MODE_HZ,), *FIRST_PEAK_BAND_HZ),
            ),
            "assembled peaks 10-20 Hz, 1 bearing": (
                [x for x in one if 10 <= x <= 20],
                _within(one, ARM_TARGETS_HZ, 10.0, 20.0),
            ),
            "assembled peaks 10-20 Hz, 2 bearings (stay)": (
                [x for x in two if 10 <= x <= 20],
                _within(two, ARM_TARGETS_HZ, 10.0, 20.0),
            ),
            "no 9 Hz hump with 2 bearings": (
                [x for x in two if 7 <= x <= 11],
                not any(7 <= x <= 11 for x in two),
            ),
            "dominant peak near 45 Hz": (
                [top.frequency_hz] if top else [],
                bool(top) and abs(top.frequency_hz / 45.0 - 1) <= ROW_TOLERANCE,
            ),
            "suspension alone 45, 52, 57 Hz": (
                [x for x in susp if 30 <= x <= 60],
                _within(susp, SUSPENSION_PEAKS_HZ, 30.0, 60.0),
            ),
            "stock tire alone 47.3 Hz": (
                [x for x in tires["stock"] if 20 <= x <= 60],
                _within(tires["stock"], (TIRE_TARGETS_HZ["stock"],), 20.0, 60.0),
            ),
            "soft tire alone 39.8 Hz": (
                [x for x in tires["soft"] if 20 <= x <= 60],
                _within(tires["soft"], (TIRE_TARGETS_HZ["soft"],), 20.0, 60.0),
            ),
        }
    return {
        "rows": {
            name: {
                "measured_hz": rows["shaker"][name][0],
                "measured_met": rows["shaker"][name][1],
                "linear_hz": rows["linear"][name][0],
                "linear_met": rows["linear"][name][1],
            }
            for name in rows["shaker"]
        },
        "measurement": measurement.block(timestep),
    }


def refuse_invalid(parser, r: dict, level_n: float, what: str) -> None:
    """Stop (`argparse` error) if ``r``, an `evaluate` at ``level_n``, is not a valid test."""
    if r["lift_off"] > 0:
        parser.error(
            f"at --level {level_n:g} N {what} lifts the tire off the road plate (its road force swings "
            f"{1 + r['lift_off']:.2f} times its static load on some line): choose a level below the "
            "ceiling (rig.measure.quasilinear.lift_off_level_n; experiments/investigations/dissipation.py, lift_off)"
        )
    if r["unconverged_lines"]:
        parser.error(
            f"at --level {level_n:g} N {what} has {r['unconverged_lines']} lines without a steady "
            "state (rig.measure.quasilinear): a lower level, or a point that settles"
        )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=default_out_dir("calibrate"))
    parser.add_argument(
        "--dry-run", action="store_true", help="do not rewrite models/calibration.json"
    )
    parser.add_argument(
        "--report-only", action="store_true", help="fit nothing: report the current calibration"
    )
    parser.add_argument(
        "--max-evaluations",
        type=int,
        default=250,
        help="stage 2 budget (about 3 s each; under a second under --dissipation physical)",
    )
    parser.add_argument(
        "--tires-only",
        action="store_true",
        help="refit stage 1 (the tires) only, keeping stage 2's values; with --dissipation "
        "physical, the ringing tires (tire_*_ringing)",
    )
    parser.add_argument(
        "--arm-legs-only",
        action="store_true",
        help="refit stage 2b (the arms' legs) only, keeping the rest",
    )
    parser.add_argument(
        "--start-from",
        type=Path,
        help="start stage 2 from a vertical_fit_best.json of an earlier (interrupted) run",
    )
    parser.add_argument(
        "--no-measured-check",
        action="store_true",
        help="skip stage 4, the final check on the scripted shaker tests (friction on)",
    )
    parser.add_argument(
        "--dissipation",
        choices=("stand_in", "physical"),
        default="stand_in",
        help="stand_in: stages 1, 2 and 2b on the friction-free twin; physical: stage 2 on the "
        "physical dissipation at --level (PHYSICAL_KNOBS), force-controlled, the tires and the "
        "legs kept, or with --tires-only its stage 1 (default %(default)s)",
    )
    parser.add_argument(
        "--level",
        type=float,
        help=f"the physical fit's load-cell force amplitude, N (default {PHYSICAL_FIT_LEVEL_N:g})",
    )
    parser.add_argument(
        "--check-df",
        type=float,
        default=DEFAULT_MEASURED_DF_HZ,
        help="line spacing of stage 4's tests, measured and linear, Hz (default %(default)s)",
    )
    args = parser.parse_args(argv)
    if not args.check_df > 0:
        parser.error(f"--check-df must be > 0, got {args.check_df}")
    physical = args.dissipation == "physical"
    if args.level is not None and not physical:
        parser.error("--level is the physical fit's: give --dissipation physical")
    if args.level is None:
        args.level = PHYSICAL_FIT_LEVEL_N
    if not (math.isfinite(args.level) and args.level > 0):
        parser.error(f"--level must be a positive number of N, got {args.level}")
    if physical and args.arm_legs_only:
        parser.error("--dissipation physical fits stage 2, or stage 1 with --tires-only")
    level = args.level if physical else None
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    summary: dict = {}
    cal = Calibration.load(calibration_path())
    if not (args.report_only or (physical and args.tires_only)):  # stage 1 physical: tires only
        cal = cal.replace({("bearing", "reference_friction_n"): reference_friction(cal)})
    if physical and not (args.report_only or args.tires_only):
        refuse_invalid(parser, evaluate(cal, level), level, "the starting point")
    if not (args.report_only or args.tires_only or args.arm_legs_only):
        print("stage 2: corner, vertical targets ...", flush=True)
        start = json.loads(args.start_from.read_text()) if args.start_from else None
        cal, summary["vertical_fit"] = fit_vertical(
            cal, args.max_evaluations, args.out / "vertical_fit_best.json", start, level
        )
        if physical:
            cal = refitted(cal, "stage 2 physical", level=level)
            cal = with_soft_tread(cal)  # the stock's tread was refitted
        else:
            cal = refitted(cal, "stage 2")
    if not (args.report_only or args.tires_only or physical):
        print("stage 2b: the arms' legs ...", flush=True)
        cal, summary["arm_legs_fit"] = fit_arm_legs(cal)
        cal = refitted(cal, "stage 2b")
    if not (args.report_only or args.arm_legs_only or physical):
        cal = with_soft_tread(cal)
        omega_tau = cal.value("tire_stock", "omega_tau_at_peak")
        for tire in ("stock", "soft"):
            print(f"stage 1: {tire} tire Maxwell branch ...", flush=True)
            cal, summary[f"tire_{tire}"] = fit_tire(cal, tire, omega_tau)
        cal = refitted(cal, "stage 1")
    elif physical and args.tires_only and not args.report_only:
        for tire in ("stock", "soft"):
            print(f"stage 1 physical: {tire} ringing tire ...", flush=True)
            cal, summary[f"tire_{tire}"] = fit_ringing_tire(cal, tire)
        cal = refitted(cal, "stage 1 physical")
    else:
        for tire in ("stock", "soft"):
            target = TIRE_TARGETS_HZ[tire]
            summary[f"tire_{tire}"] = {
                "peak_hz": tire_alone_peak(
                    cal, tire, np.arange(0.5 * target, 2.0 * target, 0.01), args.dissipation
                )
            }
    print("stage 3: report ...", flush=True)
    result = evaluate(cal, level)
    summary["vertical_cost"] = vertical_cost(result)
    if physical:
        summary["at_level"] = at_level_report(cal, level)
    summary["peaks"] = peaks_report(cal, args.out, args.dissipation)
    force, deflection = press_test("stock")
    summary["press_test_max_rel_error"] = float(
        np.max(np.abs(force / eq141_force_n(deflection) - 1))
    )
    write_summary(args.out, summary)
    if physical and not args.report_only:
        refuse_invalid(parser, result, level, "the fit's result")
    if not (args.dry_run or args.report_only):
        print(f"wrote {cal.save(calibration_path())}")
    one = summary["peaks"]["short stinger, 1 bearing"]
    two = summary["peaks"]["short stinger, 2 bearings"]
    susp = summary["peaks"]["suspension alone on the stinger"]["hub_peaks_hz"]
    top = max(result["assembled_peaks"], key=lambda q: q[1], default=(float("nan"), 0.0))
    arm = [x for x in one["hub_peaks_hz"] if 10 <= x <= 20]
    rows = [
        (
            "stock tire alone peak (Hz)",
            TIRE_TARGETS_HZ["stock"],
            summary["tire_stock"]["peak_hz"],
            rel_dev(summary["tire_stock"]["peak_hz"], TIRE_TARGETS_HZ["stock"]),
        ),
        (
            "soft tire alone peak (Hz)",
            TIRE_TARGETS_HZ["soft"],
            summary["tire_soft"]["peak_hz"],
            rel_dev(summary["tire_soft"]["peak_hz"], TIRE_TARGETS_HZ["soft"]),
        ),
        (
            "first vertical mode, 1 bearing (Hz)",
            FIRST_MODE_HZ,
            round(one["first_vertical_mode_hz"], 2),
            rel_dev(one["first_vertical_mode_hz"], FIRST_MODE_HZ),
        ),
        ("its damping ratio", "heavily damped", round(one["first_vertical_damping_ratio"], 3), ""),
        (
            "its peak, 7-11 Hz (Hz)",
            "near 9 (a hump, Figs 76-78)",
            [x for x in one["hub_peaks_hz"] if FIRST_PEAK_BAND_HZ[0] <= x <= FIRST_PEAK_BAND_HZ[1]]
            or "none",
            "",
        ),
        (
            "first vertical mode, 2 bearings (Hz)",
            "vanishes",
            round(two["first_vertical_mode_hz"], 2),
            f"damping ratio {two['first_vertical_damping_ratio']:.3f}",
        ),
        (
            "dominant assembled peak (Hz)",
            "near 45",
            round(top[0], 2),
            f"{top[1] - result['level_15_hz_db']:.1f} dB above the 15 Hz level",
        ),
        ("assembled peaks, 10-20 Hz (Hz)", ", ".join(map(str, ARM_TARGETS_HZ)), arm or "none", ""),
        (
            "suspension alone peaks, 30-60 Hz (Hz)",
            ", ".join(map(str, SUSPENSION_PEAKS_HZ)),
            [x for x in susp if 30 <= x <= 60] or "none",
            "",
        ),
        (
            "assembled modes below 70 Hz (Hz)",
            "",
            one["modes_hz"],
            "eigenvalues of the linearised twin",
        ),
        (
            "press test max relative error",
            "< 3 %",
            f"{100 * summary['press_test_max_rel_error']:.2f} %",
            "",
        ),
    ]
    if physical:  # the linearised rows are the physical model's stuck limit, not its test
        rows = [
            (
                name
                if name.startswith(("stock", "soft", "press"))
                else f"at {args.level:g} N: {name}"
                if name.startswith("dominant")  # from evaluate at the level
                else f"stuck limit: {name}",
                *rest,
            )
            for name, *rest in rows
        ]
    for label, e in summary.get("at_level", {}).items():
        rows.append(
            (
                f"at {args.level:g} N, {label}: hub peaks (Hz)",
                "",
                e["hub_peaks_hz"],
                ("the tire lifts; " if e["lifts_tire"] else "")
                + f"{e['unconverged_lines']} lines without a steady state"
                + (
                    f"; first vertical mode {e['first_vertical_mode_hz']:.2f} Hz, damping ratio "
                    f"{e['first_vertical_damping_ratio']:.3f}, {100 * e['first_vertical_hysteresis_share']:.0f} % "
                    "of its line's loss friction hysteresis"
                    if "first_vertical_mode_hz" in e
                    else ""
                ),
            )
        )
    if not args.no_measured_check:
        print("stage 4: the measured check (stepped sines, friction on) ...", flush=True)
        check = measured_check(
            cal,
            Measurement(df_hz=args.check_df, dissipation=args.dissipation, level_n=args.level)
            if physical
            else Measurement(df_hz=args.check_df),
        )
        summary["measured_check"] = check
        write_summary(args.out, summary)
        shown = lambda v: ", ".join(f"{x:.2f}" for x in v) or "none"
        for name, r in check["rows"].items():
            rows.append(
                (
                    f"measured check: {name}",
                    "",
                    f"measured {shown(r['measured_hz'])} ({'met' if r['measured_met'] else 'not met'})",
                    f"linear {shown(r['linear_hz'])} ({'met' if r['linear_met'] else 'not met'})",
                )
            )
    write_report(args.out, "Calibration against the seed's measured peaks", rows)
    print(f"done in {time.perf_counter() - t0:.0f} s")
    print(json.dumps(summary, indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(run_study(main))

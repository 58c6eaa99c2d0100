"""Where the car loses its energy: damping budgets of the stand-in and the physical dissipation.

For each dissipation model (`rig.model.options`: "stand_in", the calibrated viscous stand-ins;
"physical", dry friction with presliding hysteresis in the bearing and the emptied shock's seal
and a foam that rings; `models/README.md`, Dissipation), the assembled car with the short
stinger, one and two bearings:

* the modes of what the rig measures (response per load-cell force) in its stuck limit, each
  with its damping ratio and the shares of its loss and strain energy per part (`rig.energy`);
* at each shaker level, the quasi-linear stepped sine (`rig.measure.quasilinear`: every friction
  element at its describing function): the first vertical hump (the sprung mass's largest
  response in 5-13 Hz) and the top peak (the hub's largest), each with its loss budget at that
  line (`rig.energy.line_budgets`: friction hysteresis included);
* how much the level changes the FRF: the largest hub and sprung dB difference in 6-12 Hz
  between the lowest and the highest level;
* the ceiling a test level must stay under (`lift_off`): per model and tire, the smallest coil
  drive and the smallest load-cell force (force control) at which a stepped sine over the band
  would lift the tire off the road plate on some line (`rig.measure.quasilinear.lift_off_level_n`);
* what holds the physical model's first hump at a level below that ceiling (`first_hump_by_tilt`):
  the force-controlled quasi-linear stepped sine with the single bearing's tilt stiffness scaled
  (one bearing; two have no tilt joint): the first hump and the hub's peaks in 5-25 Hz.

* what the friction does to the 10-20 Hz modes at a level the tire carries (`band_modes`): each
  stuck mode of the physical twin in 10-20 Hz followed to its own line under force control at
  a gentle level and at the stated one (`rig.study.measure.STATED_LEVEL_N`), one and two
  bearings: its frequency and damping there, and the share of that line's loss in friction
  hysteresis (the seed's triplet stays with two bearings and is sharp, so its modes cannot be
  ones the friction damps).

* issue 28's first two Done-when lines on the physical model under force control (`done_when`):
  at the stated level (`rig.study.measure.STATED_LEVEL_N`, load cell), with one bearing, the
  first vertical mode on its line (frequency, damping ratio, the share of its line's loss in
  friction hysteresis); the car's change in 6-12 Hz between the two levels `LEVEL_CHANGE_N`;
  with two bearings, the bearing's largest amplitude over its presliding distance on the first
  mode's lines (5-13 Hz) and on any line, and how far the sprung mass's 5-13 Hz response drops;
  the dominant peak's mode (the one nearest the hub's top line) and the first mode's damping
  over its; the tires alone's peaks and their half-power damping; the first vertical mode at each
  of `SCAN_LEVELS_N` (`first_mode_by_level_one_bearing`); and the suspension alone's lines
  without a steady state at the stated level (`suspension_alone_at_level`).

* how much of the 10-20 Hz band the hub shows at the stated level as the seal's breakaway varies
  (`band_peaks_by_seal_breakaway`), one and two bearings.

* issue 28's lightly damped modes (`light_modes_at_level`): at the stated level, each mode below
  60 Hz damped less than 5 % on its own line, whether the hub and the sprung mass show it and
  whether it is near a peak the seed reports; and the suspension alone's hub peaks near 1.5 Hz
  (the stand-in's plate on its presliding spring).

Linear and quasi-linear only (seconds): the time-domain checks of the describing function are
`tests/test_quasilinear.py` and `tests/test_energy.py`.

    python experiments/investigations/dissipation.py [--out DIR]
"""

from __future__ import annotations

import math
import sys
import time
from functools import cache

import mujoco
import numpy as np

import rig
from fbs.peaks import find_peaks
from rig.energy import budget_on_line, line_budgets, mode_energies
from rig.measure.linear import measured_frf
from rig.measure.quasilinear import (
    lift_off_level_n,
    mode_on_its_line,
    quasilinear_frf,
    quasilinear_modes,
)
from rig.model.bearing import BEARING_IWAN
from rig.model.build import settled_data
from rig.model.corner import SEAL_IWAN
from rig.model.friction import iwan_in
from rig.resources import calibration_path
from rig.seed import ARM_PEAKS_HZ, DOMINANT_PEAK_HZ, FIRST_VERTICAL_HZ, TIRE_ALONE_HZ
from rig.study.cli import finish_study, parse_study, run_study, study_parser
from rig.study.measure import STATED_LEVEL_N
from rig.study.report import Curve, bode_figure, write_summary

MODELS = ("stand_in", "physical")
BEARINGS = (1, 2)
#: Shaker coil drive levels (N, open loop): a gentle test, the tenfold one, and the stated
#: level's number (`rig.study.measure.STATED_LEVEL_N` is load-cell force, force-controlled, in
#: `done_when`; near the first hump the load cell reads within a fifth of the coil's force).
LEVELS_N = (0.2, 2.0, STATED_LEVEL_N)
AXIS_HZ = np.arange(3.0, 65.0, 0.05)
FIRST_BAND_HZ = (5.0, 13.0)
LEVEL_BAND_HZ = (6.0, 12.0)
OUTPUTS = ["hub:z", "sprung:z"]
TOP_PARTS = 4
#: The lift-off ceilings' and the tilt scan's axis (Hz, coarser than the levels' to keep the
#: bisection quick), and the ceilings' bracket (N) and tolerance.
SCAN_AXIS_HZ = np.arange(3.0, 65.0, 0.1)
LIFT_BRACKET_N = (0.05, 20.0)
LIFT_REL_TOL = 0.02
#: The tilt scan: factors on the single bearing's calibrated tilt stiffness, and load-cell force
#: levels (N, force control) below the ringing tire's lift-off ceiling.
TILT_FACTORS = (1.0, 0.5, 0.25)
TILT_LEVELS_N = (0.2, 0.5)
PEAK_BAND_HZ = (5.0, 25.0)
#: `band_modes`: the band, and the load-cell force levels (N, force control).
BAND_HZ = (10.0, 20.0)
BAND_LEVELS_N = (0.2, STATED_LEVEL_N)
#: Factors on the committed seal breakaway force of `band_peaks_by_seal_breakaway` (1 first).
SEAL_BREAKAWAY_FACTORS = (1.0, 2.0, 3.0, 5.0)
#: The load-cell levels (N) of the first vertical mode's scan (`first_mode_by_level`).
SCAN_LEVELS_N = (0.2, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5)
#: The two load-cell levels (N) whose FRFs issue 28's level change compares in 6-12 Hz.
LEVEL_CHANGE_N = (0.2, 2.0)
#: The dominant peak's band (Hz), and the tires alone's lines (Hz).
DOMINANT_BAND_HZ = (30.0, 60.0)
TIRE_AXIS_HZ = np.arange(20.0, 70.0, 0.02)
PEAK_PROMINENCE_DB = 0.5


def top(shares: dict, n: int = TOP_PARTS) -> dict:
    """The ``n`` largest shares, rounded to 0.1 %."""
    return {k: round(float(v), 3) for k, v in list(shares.items())[:n]}


def mode_rows(m) -> list[dict]:
    return [
        {
            "frequency_hz": round(q.frequency_hz, 2),
            "damping_ratio": round(q.damping_ratio, 4),
            "loss": top(q.loss_by_part),
            "strain": top(q.strain_by_part),
        }
        for q in mode_energies(m, settled_data(m), f_min_hz=3.0, f_max_hz=65.0, driven=True)
    ]


def sliding_mode(m, level: float, line_hz: float) -> dict:
    """The quasi-linear twin's mode (`rig.measure.quasilinear.quasilinear_modes`) on the first
    hump's line that moves the plate's slide most in `FIRST_BAND_HZ`: the friction-damped first
    vertical mode's frequency and damping at this level."""
    modes = quasilinear_modes(m, level_n=level, frequency_hz=line_hz)
    k = modes.most_moving(_slide_dof(m), *FIRST_BAND_HZ)
    if k is None:
        return {}
    return {
        "frequency_hz": round(float(modes.frequency_hz[k]), 2),
        "damping_ratio": round(float(modes.damping_ratio[k]), 3),
    }


def evaluate_model(dissipation: str, bearings: int) -> tuple[dict, list]:
    """One model and bearing count: its driven modes, and its lines at each level."""
    m = rig.build("assembled", stinger="short", bearings=bearings, dissipation=dissipation)
    twin = rig.build(
        "assembled", stinger="short", bearings=bearings, dissipation=dissipation, friction=False
    )
    entry: dict = {"modes": mode_rows(twin), "levels": {}}
    curves, responses = [], {}
    f = AXIS_HZ
    first = (f >= FIRST_BAND_HZ[0]) & (f <= FIRST_BAND_HZ[1])
    for level in LEVELS_N:
        if dissipation == "physical":
            frf = quasilinear_frf(m, level_n=level, frequency_hz=f, outputs=OUTPUTS).frf
        else:  # the stand-in holds its bearing at these levels: its stuck twin is what it measures
            frf = measured_frf(twin, outputs=OUTPUTS, frequency_hz=f)
        hub, sprung = (frf.response(o, "hub:z") for o in OUTPUTS)
        responses[level] = (hub, sprung)
        f1 = float(f[first][np.argmax(np.abs(sprung[first]))])
        f_top = float(f[np.argmax(np.abs(hub))])
        b1, b_top = line_budgets(m, level_n=level, frequency_hz=[f1, f_top])
        entry["levels"][f"{level:g}"] = {
            "first_hump_hz": round(f1, 2),
            "first_hump_loss": top(b1.loss_by_part),
            "first_hump_friction_amplitude_um": {
                k: round(v * 1e6, 3) for k, v in b1.friction_amplitude_m.items()
            },
            "top_peak_hz": round(f_top, 2),
            "top_peak_db": round(float(20 * np.log10(np.abs(hub).max())), 2),
            "top_peak_loss": top(b_top.loss_by_part),
        }
        if dissipation == "physical":
            entry["levels"][f"{level:g}"]["first_mode"] = sliding_mode(m, level, f1)
        curves.append(Curve(f, sprung, f"sprung z, {level:g} N"))
        curves.append(Curve(f, hub, f"hub z, {level:g} N", "--"))
    band = (f >= LEVEL_BAND_HZ[0]) & (f <= LEVEL_BAND_HZ[1])
    lo, hi = responses[LEVELS_N[0]], responses[LEVELS_N[-1]]
    entry["level_change_6_12_hz_db"] = {
        name: _largest_db_change(a[band], b[band])
        for name, a, b in (("hub", hi[0], lo[0]), ("sprung", hi[1], lo[1]))
    }
    return entry, curves


def lift_off() -> dict:
    """Per model and tire (one bearing, short stinger): the level (N) at which a stepped sine
    would first lift the tire off the road, open loop (coil drive) and force-controlled
    (load-cell force); None where none does inside `LIFT_BRACKET_N`."""
    out: dict = {}
    for dissipation in MODELS:
        for tire in ("stock", "soft"):
            m = rig.build("assembled", stinger="short", tire=tire, dissipation=dissipation)
            d = settled_data(m)
            entry = {}
            for control, key in (("open_loop", "coil_drive_n"), ("force", "load_cell_n")):
                level = lift_off_level_n(
                    m,
                    frequency_hz=SCAN_AXIS_HZ,
                    min_level_n=LIFT_BRACKET_N[0],
                    max_level_n=LIFT_BRACKET_N[1],
                    rel_tol=LIFT_REL_TOL,
                    data=d,
                    control=control,
                )
                entry[key] = None if level is None else round(level, 2)
                if level is not None:  # the line it lifts on first
                    q = quasilinear_frf(
                        m,
                        level_n=level,
                        frequency_hz=SCAN_AXIS_HZ,
                        outputs=["hub:z"],
                        data=d,
                        control=control,
                    )
                    entry[f"{control}_line_hz"] = round(
                        float(SCAN_AXIS_HZ[np.argmax(q.road_swing_n)]), 2
                    )
            out[f"{dissipation}/{tire}"] = entry
    return out


def first_hump_by_tilt() -> dict:
    """The physical model's first hump (the sprung mass's largest response in `FIRST_BAND_HZ`)
    and hub peaks in `PEAK_BAND_HZ` under force control at `TILT_LEVELS_N`, with the single
    bearing's tilt stiffness times each of `TILT_FACTORS`."""
    cal = rig.Calibration.load(calibration_path())
    tilt = ("bearing", "tilt_stiffness_n_m_per_rad")
    f = SCAN_AXIS_HZ
    first = (f >= FIRST_BAND_HZ[0]) & (f <= FIRST_BAND_HZ[1])
    out: dict = {}
    for factor in TILT_FACTORS:
        scaled = cal.replace({tilt: factor * cal.value(*tilt)})
        m = rig.build("assembled", calibration=scaled, stinger="short", dissipation="physical")
        d = settled_data(m)
        for level in TILT_LEVELS_N:
            q = quasilinear_frf(
                m, level_n=level, frequency_hz=f, outputs=OUTPUTS, data=d, control="force"
            )
            hub, sprung = (np.abs(q.frf.response(o, "hub:z")) for o in OUTPUTS)
            out[f"tilt_x{factor:g}/{level:g}_n"] = {
                "first_hump_hz": round(float(f[first][np.argmax(sprung[first])]), 2),
                "hub_peaks_hz": [
                    round(p.frequency_hz, 2)
                    for p in find_peaks(f, hub, min_prominence_db=PEAK_PROMINENCE_DB)
                    if PEAK_BAND_HZ[0] <= p.frequency_hz <= PEAK_BAND_HZ[1]
                ],
                "lifts_tire": bool(q.lifts_tire().any()),
                "unconverged_lines": int((~q.converged).sum()),
            }
    return out


@cache
def _physical_car(bearings: int):
    """The physical car on the short stinger and its settled state (built once per study)."""
    m = rig.build("assembled", stinger="short", bearings=bearings, dissipation="physical")
    return m, settled_data(m)


@cache
def _physical_car_at(bearings: int, level_n: float):
    """`_physical_car`'s force-controlled quasi-linear stepped sine at ``level_n`` (N of
    load-cell force) on `AXIS_HZ`, hub and sprung: solved once, read by every block."""
    m, d = _physical_car(bearings)
    return quasilinear_frf(
        m, level_n=level_n, frequency_hz=AXIS_HZ, outputs=OUTPUTS, data=d, control="force"
    )


def band_modes() -> dict:
    """Per bearing count and level: each stuck 10-20 Hz mode of the physical twin on its own line
    of the force-controlled quasi-linear stepped sine (`mode_on_its_line`, the mode nearest the
    line), its damping there and the share of the line's loss in friction hysteresis."""
    out: dict = {}
    for bearings in BEARINGS:
        m, d = _physical_car(bearings)
        twin = rig.build(
            "assembled", stinger="short", bearings=bearings, dissipation="physical", friction=False
        )
        stuck = [
            q
            for q in mode_energies(
                twin, settled_data(twin), f_min_hz=3.0, f_max_hz=65.0, driven=True
            )
            if BAND_HZ[0] <= q.frequency_hz <= BAND_HZ[1]
        ]
        for level in BAND_LEVELS_N:
            q = _physical_car_at(bearings, level)
            rows = []
            for mode in stuck:
                modes, k, line, settled = mode_on_its_line(
                    m,
                    q,
                    mode.frequency_hz,
                    lambda modes, line: int(np.argmin(np.abs(modes.frequency_hz - line))),
                    data=d,
                )
                budget = budget_on_line(m, q, line)
                rows.append(
                    {
                        "stuck_hz": round(mode.frequency_hz, 2),
                        "stuck_damping_ratio": round(mode.damping_ratio, 4),
                        "frequency_hz": round(float(modes.frequency_hz[k]), 2),
                        "damping_ratio": round(float(modes.damping_ratio[k]), 4),
                        "line_hz": round(line, 2),
                        "on_its_line": settled,
                        "hysteresis_share": round(budget.hysteresis_share, 3),
                        "loss": top(budget.loss_by_part, 3),
                    }
                )
            out[f"bearings_{bearings}/{level:g}_n"] = rows
    return out


def _nearest(modes, line: float):
    return int(np.argmin(np.abs(modes.frequency_hz - line)))


def _slide_dof(m) -> int:
    """The bearing's slide in the tangent space (the first vertical mode moves it most)."""
    return int(m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")])


def _largest_db_change(a: np.ndarray, b: np.ndarray) -> float:
    """The largest dB difference between two responses on the same lines."""
    return round(float(np.max(np.abs(20 * np.log10(np.abs(a / b))))), 3)


def _first_mode_on_its_line(m, q, hump_hz: float, data) -> tuple[dict, float]:
    """The quasi-linear mode in `FIRST_BAND_HZ` that moves the bearing's slide most, followed
    from the hump's line to its own (`mode_on_its_line`): its frequency, damping, whether it
    settled there and its line's friction hysteresis share; and that line (Hz)."""
    slide = _slide_dof(m)
    modes, k, line, settled = mode_on_its_line(
        m, q, hump_hz, lambda mo, ln: mo.most_moving(slide, *FIRST_BAND_HZ), data=data
    )
    if k is None:
        return {}, line
    return {
        "frequency_hz": round(float(modes.frequency_hz[k]), 2),
        "damping_ratio": round(float(modes.damping_ratio[k]), 4),
        "on_its_line": settled,
        "hysteresis_share": round(budget_on_line(m, q, line).hysteresis_share, 3),
    }, line


def _runs_hz(lines_hz: np.ndarray, flagged: np.ndarray) -> list[list[float]]:
    """The contiguous runs of flagged lines, each as [first, last] (Hz)."""
    runs, start = [], None
    for i, on in enumerate(flagged):
        if on and start is None:
            start = i
        if start is not None and (not on or i == flagged.size - 1):
            end = i if on else i - 1
            runs.append([round(float(lines_hz[start]), 2), round(float(lines_hz[end]), 2)])
            start = None
    return runs


def band_peaks_by_seal_breakaway() -> dict:
    """The physical car's hub peaks in `PEAK_BAND_HZ` and first vertical mode at the stated
    level (force control), one and two bearings, with the emptied shock's seal breaking away at
    `SEAL_BREAKAWAY_FACTORS` times its committed force, the rest as committed (its presliding
    distance too, so a seal that breaks away harder is also stiffer stuck): how much of the
    car's 10-20 Hz modes the hub shows at level depends on the seal (a stage-2 parameter of the
    physical fit). With each, how far the seal and the bearing move on the first mode's lines,
    over their presliding distances."""
    cal = rig.Calibration.load(calibration_path())
    key = ("seal_friction", "breakaway_n")
    f = SCAN_AXIS_HZ
    first = (f >= FIRST_BAND_HZ[0]) & (f <= FIRST_BAND_HZ[1])
    committed = cal.value(*key)
    out: dict = {"committed_n": committed}
    for breakaway in (round(factor * committed, 6) for factor in SEAL_BREAKAWAY_FACTORS):
        for bearings in BEARINGS:
            m = rig.build(
                "assembled",
                calibration=cal.replace({key: breakaway}),
                stinger="short",
                bearings=bearings,
                dissipation="physical",
            )
            d = settled_data(m)
            q = quasilinear_frf(
                m, level_n=STATED_LEVEL_N, frequency_hz=f, outputs=OUTPUTS, data=d, control="force"
            )
            hub, sprung = (q.frf.response(o, "hub:z") for o in OUTPUTS)
            mode, _ = _first_mode_on_its_line(
                m, q, float(f[first][np.argmax(np.abs(sprung[first]))]), d
            )
            out[f"{breakaway:g}_n/bearings_{bearings}"] = {
                "hub_peaks_hz": [
                    round(p.frequency_hz, 2)
                    for p in find_peaks(
                        f,
                        hub,
                        f_min=PEAK_BAND_HZ[0],
                        f_max=PEAK_BAND_HZ[1],
                        min_prominence_db=PEAK_PROMINENCE_DB,
                    )
                ],
                "first_mode": mode,
                "first_band_amplitude_over_presliding": {
                    name: round(
                        float(q.amplitude_m[prefix.rstrip("_")][first].max())
                        / iwan_in(m, prefix).presliding_m,
                        3,
                    )
                    for name, prefix in (("seal", SEAL_IWAN), ("bearing", BEARING_IWAN))
                },
                "lifts_tire": bool(q.lifts_tire().any()),
                "unconverged_lines": int((~q.converged).sum()),
            }
    return out


def first_mode_by_level() -> dict:
    """The one-bearing car's first vertical mode on its line at each of `SCAN_LEVELS_N` (force
    control): where the bearing starts to slide, the mode leaves the tilt's frequency and falls
    towards the seed's 9 Hz, its damping and its friction share rising."""
    m, d = _physical_car(1)
    presliding = iwan_in(m, BEARING_IWAN).presliding_m
    f = AXIS_HZ
    first = (f >= FIRST_BAND_HZ[0]) & (f <= FIRST_BAND_HZ[1])
    out = {}
    for level in SCAN_LEVELS_N:
        q = _physical_car_at(1, level)
        sprung = q.frf.response("sprung:z", "hub:z")
        hump = float(f[first][np.argmax(np.abs(sprung[first]))])
        mode, _ = _first_mode_on_its_line(m, q, hump, d)
        out[f"{level:g}"] = {
            "hump_hz": round(hump, 2),
            "frequency_hz": mode.get("frequency_hz"),
            "damping_ratio": mode.get("damping_ratio"),
            "hysteresis_share": mode.get("hysteresis_share"),
            "bearing_amplitude_over_presliding": round(
                float(q.amplitude_m["bearing/iwan"][first].max() / presliding), 3
            ),
            "lifts_tire": bool(q.lifts_tire().any()),
        }
    return out


def suspension_alone_at_level() -> dict:
    """The suspension alone on the stinger (physical, force control) at the stated level: the
    lines on which the force-controlled quasi-linear twin finds no steady state at that
    load-cell force (the seal's breakaway makes the force per drive jump), as runs of lines,
    which a test of it at this level would meet."""
    m = rig.build("suspension_only", support="stinger", stinger="short", dissipation="physical")
    q = quasilinear_frf(
        m, level_n=STATED_LEVEL_N, frequency_hz=SCAN_AXIS_HZ, outputs=["hub:z"], control="force"
    )
    return {
        "level_n": STATED_LEVEL_N,
        "lines": int(SCAN_AXIS_HZ.size),
        "lines_without_steady_state": int((~q.converged).sum()),
        "their_runs_hz": _runs_hz(SCAN_AXIS_HZ, ~q.converged),
    }


#: `light_modes_at_level`: a mode below `LIGHT_BELOW_HZ` damped less than this is a lightly
#: damped one (a peak of Q above 10), which the seed's FRFs would show as a sharp peak.
LIGHT_DAMPING_RATIO = 0.05
LIGHT_BELOW_HZ = 60.0
#: A mode shows in a response with a peak of at least `PEAK_PROMINENCE_DB` this near (relative).
SHOWN_WITHIN = 0.03
#: The peaks the seed reports for the car (Hz; Figs 76-86) and its 55-60 Hz arm bending
#: (§5.3.2.2): a lightly damped mode within 5 % of one, or in that band, is one the seed saw.
SEED_CAR_PEAKS_HZ = (FIRST_VERTICAL_HZ, *ARM_PEAKS_HZ, DOMINANT_PEAK_HZ)
SEED_ARM_BENDING_BAND_HZ = (55.0, 60.0)
#: The suspension alone's low lines (Hz) where the stand-in showed its plate on the presliding
#: spring (a 1.5 Hz peak), and the levels (N of load-cell force) it is looked at.
PLATE_AXIS_HZ = np.arange(0.5, 10.0, 0.05)
PLATE_PEAK_BAND_HZ = (1.0, 2.5)
PLATE_LEVELS_N = (0.2, STATED_LEVEL_N)


#: The car's lines for `light_modes_at_level` (Hz): from below the plate's and the wheel's
#: lowest modes to above `LIGHT_BELOW_HZ`, so a mode the level moves across it is followed.
LIGHT_AXIS_HZ = np.arange(0.5, 65.0, 0.05)


def _seed_saw(f_hz: float) -> bool:
    """Whether ``f_hz`` is within 5 % of a peak the seed reports for the car or in its 55-60 Hz
    arm bending (its triplet's windows all but cover 12.8-17.3 Hz: a mode there is "near a
    seed peak", not shown to be the one the seed saw)."""
    lo, hi = SEED_ARM_BENDING_BAND_HZ
    return lo <= f_hz <= hi or any(abs(f_hz / s - 1) <= 0.05 for s in SEED_CAR_PEAKS_HZ)


def _shown(f, response, f_hz: float) -> bool:
    """Whether ``response`` on lines ``f`` peaks (`PEAK_PROMINENCE_DB`) within `SHOWN_WITHIN`
    of ``f_hz``."""
    return any(
        abs(p.frequency_hz / f_hz - 1) <= SHOWN_WITHIN
        for p in find_peaks(f, response, min_prominence_db=PEAK_PROMINENCE_DB)
    )


def light_modes_at_level() -> dict:
    """Issue 28's "no lightly damped mode below 60 Hz that the seed's FRFs do not show, unless
    the report explains why the seed could not see it; no 1.5 Hz plate peak in the suspension
    alone", on the physical model at the stated level (force control, short stinger).

    Each driven mode of the stuck physical twin on `LIGHT_AXIS_HZ`, followed to its own line
    (`mode_on_its_line`): those below `LIGHT_BELOW_HZ` and damped less than
    `LIGHT_DAMPING_RATIO` there (each once), whether the hub and the sprung mass (the seed's
    accelerometers) show a peak within `SHOWN_WITHIN`, whether it is near a peak the seed
    reports (`_seed_saw`), whether it settled on its line, and the bodies that move most in the
    stuck mode it was followed from; and every followed mode, light or not, that did not settle
    on its line (``not_on_their_line``). A light mode neither response shows is one the seed
    could not see in those FRFs. And the suspension alone's hub peaks in `PLATE_PEAK_BAND_HZ`
    at `PLATE_LEVELS_N`."""
    out: dict = {"level_n": STATED_LEVEL_N, "damping_ratio_below": LIGHT_DAMPING_RATIO}
    f = LIGHT_AXIS_HZ
    for bearings in BEARINGS:
        m = rig.build("assembled", stinger="short", bearings=bearings, dissipation="physical")
        twin = rig.build(
            "assembled", stinger="short", bearings=bearings, dissipation="physical", friction=False
        )
        d = settled_data(m)
        q = quasilinear_frf(
            m, level_n=STATED_LEVEL_N, frequency_hz=f, outputs=OUTPUTS, data=d, control="force"
        )
        hub, sprung = (q.frf.response(o, "hub:z") for o in OUTPUTS)
        rows, seen, unsettled = [], [], []
        for mode in mode_energies(
            twin, settled_data(twin), f_min_hz=f[0], f_max_hz=f[-1], driven=True
        ):
            modes, k, line, settled = mode_on_its_line(m, q, mode.frequency_hz, _nearest, data=d)
            fk, zk = float(modes.frequency_hz[k]), float(modes.damping_ratio[k])
            if not settled:
                unsettled.append(round(fk, 2))
            # not light, above the band, or a mode already followed to (within the tolerance
            # `mode_on_its_line` settles to)
            if (
                zk >= LIGHT_DAMPING_RATIO
                or fk >= LIGHT_BELOW_HZ
                or any(abs(fk - x) < 0.05 for x in seen)
            ):
                continue
            seen.append(fk)
            kinetic = sorted(mode.kinetic_by_body.items(), key=lambda kv: -kv[1])
            rows.append(
                {
                    "frequency_hz": round(fk, 2),
                    "damping_ratio": round(zk, 4),
                    "on_its_line": settled,
                    "stuck_hz": round(mode.frequency_hz, 2),
                    "shown_at_hub": _shown(f, hub, fk),
                    "shown_at_sprung": _shown(f, sprung, fk),
                    "a_seed_peak": _seed_saw(fk),
                    # what moves in the stuck mode it was followed from
                    "stuck_moving": top(dict(kinetic), 3),
                }
            )
        out[f"bearings_{bearings}"] = {
            "light_modes": rows,
            "unexplained": [
                r["frequency_hz"]
                for r in rows
                if (r["shown_at_hub"] or r["shown_at_sprung"]) and not r["a_seed_peak"]
            ],
            "not_on_their_line": unsettled,
            "lines_without_steady_state_hz": _runs_hz(f, ~q.converged),
        }
    m = rig.build("suspension_only", support="stinger", stinger="short", dissipation="physical")
    d = settled_data(m)
    plate = {}
    for level in PLATE_LEVELS_N:
        q = quasilinear_frf(
            m, level_n=level, frequency_hz=PLATE_AXIS_HZ, outputs=["hub:z"], data=d, control="force"
        )
        plate[f"{level:g}_n"] = {
            "peaks_hz": [
                round(p.frequency_hz, 2)
                for p in find_peaks(
                    PLATE_AXIS_HZ,
                    q.frf.response("hub:z", "hub:z"),
                    f_min=PLATE_PEAK_BAND_HZ[0],
                    f_max=PLATE_PEAK_BAND_HZ[1],
                    min_prominence_db=PEAK_PROMINENCE_DB,
                )
            ],
            "band_lines_settled": bool(
                q.converged[
                    (PLATE_AXIS_HZ >= PLATE_PEAK_BAND_HZ[0])
                    & (PLATE_AXIS_HZ <= PLATE_PEAK_BAND_HZ[1])
                ].all()
            ),
            "lines_without_steady_state_hz": _runs_hz(PLATE_AXIS_HZ, ~q.converged),
        }
    out["suspension_alone_plate_peaks"] = plate
    return out


def done_when() -> dict:
    """Issue 28's first two Done-when lines, measured on the physical model at the stated level
    under force control (the quasi-linear stepped sine, short stinger)."""
    out: dict = {"level_n": STATED_LEVEL_N}
    f = AXIS_HZ
    band = (f >= LEVEL_BAND_HZ[0]) & (f <= LEVEL_BAND_HZ[1])
    first = (f >= FIRST_BAND_HZ[0]) & (f <= FIRST_BAND_HZ[1])
    dominant = (f >= DOMINANT_BAND_HZ[0]) & (f <= DOMINANT_BAND_HZ[1])
    sprung_max = {}
    for bearings in BEARINGS:
        m, d = _physical_car(bearings)
        tests = {
            level: _physical_car_at(bearings, level)
            for level in sorted({*LEVEL_CHANGE_N, STATED_LEVEL_N})
        }
        q = tests[STATED_LEVEL_N]
        hub, sprung = (q.frf.response(o, "hub:z") for o in OUTPUTS)
        sprung_max[bearings] = float(np.abs(sprung[first]).max())
        lo, hi = (tests[level].frf for level in LEVEL_CHANGE_N)
        entry: dict = {
            "level_change_6_12_hz_db": {
                o.split(":")[0]: _largest_db_change(
                    hi.response(o, "hub:z")[band], lo.response(o, "hub:z")[band]
                )
                for o in OUTPUTS
            },
            "all_lines_converged": bool(q.converged.all()),
            "lifts_tire": bool(q.lifts_tire().any()),
        }
        presliding = iwan_in(m, BEARING_IWAN).presliding_m
        amplitude = q.amplitude_m["bearing/iwan"] / presliding
        entry["bearing_amplitude_over_presliding"] = {
            "first_band_max": round(float(amplitude[first].max()), 3),
            "max": round(float(amplitude.max()), 3),
            "max_on_hz": round(float(f[np.argmax(amplitude)]), 2),
        }
        hump = float(f[first][np.argmax(np.abs(sprung[first]))])
        mode, _ = _first_mode_on_its_line(m, q, hump, d)
        if mode:
            entry["first_mode"] = mode
        top = float(f[dominant][np.argmax(np.abs(hub[dominant]))])
        modes, k, line, settled = mode_on_its_line(m, q, top, _nearest, data=d)
        entry["dominant_mode"] = {
            "peak_hz": round(top, 2),
            "frequency_hz": round(float(modes.frequency_hz[k]), 2),
            "damping_ratio": round(float(modes.damping_ratio[k]), 4),
            "on_its_line": settled,
        }
        if "first_mode" in entry:
            entry["first_over_dominant_damping"] = round(
                entry["first_mode"]["damping_ratio"] / entry["dominant_mode"]["damping_ratio"], 2
            )
        out[f"bearings_{bearings}"] = entry
    out["first_mode_by_level_one_bearing"] = first_mode_by_level()
    out["suspension_alone_at_level"] = suspension_alone_at_level()
    out["sprung_5_13_hz_drop_with_two_bearings_db"] = round(
        20 * math.log10(sprung_max[1] / sprung_max[2]), 2
    )
    tires = {}
    for tire in ("stock", "soft"):
        m = rig.build("tire_only", tire=tire, dissipation="physical")
        a = np.abs(measured_frf(m, outputs=["hub:z"], frequency_hz=TIRE_AXIS_HZ).H[:, 0, 0])
        top = float(TIRE_AXIS_HZ[np.argmax(a)])
        above = TIRE_AXIS_HZ[a >= a.max() / math.sqrt(2)]
        tires[tire] = {
            "peak_hz": round(top, 2),
            "seed_hz": TIRE_ALONE_HZ[tire],
            "half_power_damping_ratio": round(float((above[-1] - above[0]) / (2 * top)), 4),
            "over_valley_db": round(
                float(
                    20 * np.log10(a.max() / a[(TIRE_AXIS_HZ > 25.0) & (TIRE_AXIS_HZ < top)].min())
                ),
                1,
            ),
        }
    out["tires_alone"] = tires
    return out


def evaluate() -> dict:
    out: dict = {}
    for dissipation in MODELS:
        for bearings in BEARINGS:
            print(f"{dissipation}, {bearings} bearing(s) ...", flush=True)
            out[f"{dissipation}/bearings_{bearings}"] = evaluate_model(dissipation, bearings)
    return out


def report_rows(summary: dict) -> list[tuple]:
    rows = []
    for key, entry in summary.items():
        if not isinstance(entry, dict) or "modes" not in entry:
            continue
        for mode in entry["modes"]:
            if mode["frequency_hz"] < 25.0 or mode["damping_ratio"] > 0.05:
                rows.append(
                    (
                        f"{key}: stuck mode {mode['frequency_hz']} Hz",
                        "-",
                        f"zeta {mode['damping_ratio'] * 100:.1f} %",
                        f"loss {mode['loss']}; strain {mode['strain']}",
                    )
                )
        for level, e in entry["levels"].items():
            rows.append(
                (
                    f"{key}: {level} N coil drive, first hump",
                    "~9 Hz, heavily damped (one bearing); gone with two",
                    f"{e['first_hump_hz']} Hz"
                    + (
                        f"; quasi-linear mode {e['first_mode']['frequency_hz']} Hz, zeta {e['first_mode']['damping_ratio']}"
                        if e.get("first_mode")
                        else ""
                    ),
                    f"loss {e['first_hump_loss']}; friction amplitude um {e['first_hump_friction_amplitude_um']}",
                )
            )
            rows.append(
                (
                    f"{key}: {level} N coil drive, top peak",
                    "near 45 Hz, considerably less damped",
                    f"{e['top_peak_hz']} Hz, {e['top_peak_db']} dB",
                    f"loss {e['top_peak_loss']}",
                )
            )
        rows.append(
            (
                f"{key}: level change 6-12 Hz ({LEVELS_N[0]:g} vs {LEVELS_N[-1]:g} N)",
                "friction: the level matters",
                f"hub {entry['level_change_6_12_hz_db']['hub']} dB, sprung {entry['level_change_6_12_hz_db']['sprung']} dB",
                "",
            )
        )
    for key, e in summary.get("lift_off", {}).items():
        rows.append(
            (
                f"lift-off ceiling, {key} tire, one bearing",
                "-",
                f"{e['coil_drive_n']} N coil drive (first on {e.get('open_loop_line_hz')} Hz); "
                f"{e['load_cell_n']} N load cell, force control (on {e.get('force_line_hz')} Hz)",
                "quasi-linear road force swing past the static load on some line",
            )
        )
    for key, e in summary.get("first_hump_by_tilt", {}).items():
        factor, level = key.removeprefix("tilt_x").split("/")
        rows.append(
            (
                f"physical, one bearing, tilt stiffness x{factor}, {level.removesuffix('_n')} N "
                "load cell",
                "first hump ~9 Hz; peaks 13.5, 14.7, 16.5 Hz",
                f"first hump {e['first_hump_hz']} Hz; hub peaks 5-25 Hz {e['hub_peaks_hz']}",
                ("the tire lifts; " if e["lifts_tire"] else "")
                + f"{e['unconverged_lines']} lines unconverged",
            )
        )
    for key, modes in summary.get("band_modes", {}).items():
        bearings, level = key.split("/")
        for e in modes:
            rows.append(
                (
                    f"physical, {bearings.replace('_', ' ')}, {level.removesuffix('_n')} N load cell: "
                    f"stuck {e['stuck_hz']} Hz mode",
                    f"{', '.join(map(str, ARM_PEAKS_HZ))} Hz sharp; stay with two bearings",
                    f"{e['frequency_hz']} Hz, zeta {e['damping_ratio'] * 100:.1f} % "
                    f"(stuck {e['stuck_damping_ratio'] * 100:.1f} %)",
                    f"{e['hysteresis_share'] * 100:.0f} % of its line's loss friction hysteresis; "
                    f"loss {e['loss']}",
                )
            )
    for key, e in summary.get("band_peaks_by_seal_breakaway", {}).items():
        if not isinstance(e, dict):
            continue
        breakaway, bearings = key.split("/")
        fm = e["first_mode"]
        rows.append(
            (
                f"physical, {STATED_LEVEL_N:g} N load cell, seal breakaway {breakaway.removesuffix('_n')} N, "
                f"{bearings.replace('_', ' ')}: hub peaks 5-25 Hz",
                f"{', '.join(map(str, ARM_PEAKS_HZ))} Hz; first mode ~9 Hz",
                f"{e['hub_peaks_hz']}; first mode {fm.get('frequency_hz')} Hz, zeta {fm.get('damping_ratio')}; "
                "on its lines the seal moves "
                f"{e['first_band_amplitude_over_presliding']['seal']} x, the bearing "
                f"{e['first_band_amplitude_over_presliding']['bearing']} x their presliding distances",
                ("the tire lifts; " if e["lifts_tire"] else "")
                + f"{e['unconverged_lines']} lines unconverged",
            )
        )
    w = summary.get("done_when")
    if w:
        one, two = w["bearings_1"], w["bearings_2"]
        fm = one.get("first_mode", {})
        rows.append(
            (
                f"issue 28, one bearing, {w['level_n']:g} N: first vertical mode",
                "damping mostly (>= 50 %) friction hysteresis",
                f"{fm.get('frequency_hz')} Hz, zeta {fm.get('damping_ratio')}",
                f"{100 * fm.get('hysteresis_share', float('nan')):.0f} % of its line's loss hysteresis",
            )
        )
        rows.append(
            (
                f"issue 28, one bearing: level change 6-12 Hz ({LEVEL_CHANGE_N[0]:g} vs {LEVEL_CHANGE_N[1]:g} N)",
                ">= 1 dB somewhere",
                f"hub {one['level_change_6_12_hz_db']['hub']} dB, sprung {one['level_change_6_12_hz_db']['sprung']} dB",
                "",
            )
        )
        rows.append(
            (
                f"issue 28, two bearings, {w['level_n']:g} N",
                "sticks, the ~9 Hz peak gone",
                f"bearing amplitude in {FIRST_BAND_HZ[0]:g}-{FIRST_BAND_HZ[1]:g} Hz at most "
                f"{two['bearing_amplitude_over_presliding']['first_band_max']} x its presliding distance "
                f"({two['bearing_amplitude_over_presliding']['max']} x on {two['bearing_amplitude_over_presliding']['max_on_hz']} Hz); "
                f"sprung 5-13 Hz {w['sprung_5_13_hz_drop_with_two_bearings_db']} dB below one bearing's",
                "",
            )
        )
        rows.append(
            (
                f"issue 28, one bearing, {w['level_n']:g} N: first mode over dominant peak, damping",
                ">= 2",
                f"{one.get('first_over_dominant_damping')}",
                f"dominant mode {one['dominant_mode']['frequency_hz']} Hz, zeta {one['dominant_mode']['damping_ratio']}",
            )
        )
        for level, e in w["first_mode_by_level_one_bearing"].items():
            rows.append(
                (
                    f"physical, one bearing, {level} N load cell: first vertical mode",
                    "~9 Hz, heavily damped",
                    f"{e['frequency_hz']} Hz, zeta {e['damping_ratio']} (hump {e['hump_hz']} Hz)",
                    f"{100 * e['hysteresis_share']:.0f} % hysteresis; bearing {e['bearing_amplitude_over_presliding']} x "
                    "its presliding distance" + ("; the tire lifts" if e["lifts_tire"] else ""),
                )
            )
        sa = w["suspension_alone_at_level"]
        rows.append(
            (
                f"physical, suspension alone on the stinger, {sa['level_n']:g} N load cell",
                "-",
                f"{sa['lines_without_steady_state']} of {sa['lines']} lines without a steady state"
                + (
                    " in " + ", ".join(f"{lo:g}-{hi:g} Hz" for lo, hi in sa["their_runs_hz"])
                    if sa["their_runs_hz"]
                    else ""
                ),
                "force control, quasi-linear",
            )
        )
        for tire, e in w["tires_alone"].items():
            rows.append(
                (
                    f"issue 28: {tire} tire alone peak (Hz)",
                    f"{e['seed_hz']} (3 %), sharp",
                    f"{e['peak_hz']}",
                    f"half-power zeta {e['half_power_damping_ratio']}, {e['over_valley_db']} dB over its valley",
                )
            )
    light = summary.get("light_modes_at_level")
    if light:
        for bearings in BEARINGS:
            e = light[f"bearings_{bearings}"]
            for r in e["light_modes"]:
                where = [
                    n for n, k in (("hub", "shown_at_hub"), ("sprung", "shown_at_sprung")) if r[k]
                ]
                rows.append(
                    (
                        f"physical, {bearings} bearing(s), {light['level_n']:g} N: lightly damped mode "
                        f"(zeta < {light['damping_ratio_below']:g})",
                        "near a seed peak" if r["a_seed_peak"] else "not a seed peak",
                        f"{r['frequency_hz']} Hz, zeta {r['damping_ratio']}; "
                        + (
                            f"shows at the {' and '.join(where)}"
                            if where
                            else "shows at neither hub nor sprung"
                        ),
                        ("" if r["on_its_line"] else "not settled on its line; ")
                        + f"followed from the stuck {r['stuck_hz']} Hz, moving: "
                        + ", ".join(f"{k} {100 * v:.0f} %" for k, v in r["stuck_moving"].items()),
                    )
                )
        for level, e in light["suspension_alone_plate_peaks"].items():
            rows.append(
                (
                    f"physical, suspension alone on the stinger, {level.replace('_n', ' N')}: hub peaks "
                    f"{PLATE_PEAK_BAND_HZ[0]:g}-{PLATE_PEAK_BAND_HZ[1]:g} Hz",
                    "none (the stand-in's plate peak was at 1.5 Hz)",
                    ", ".join(f"{x:g}" for x in e["peaks_hz"]) or "none",
                    "every band line settled"
                    if e["band_lines_settled"]
                    else "some band lines without a steady state",
                )
            )
    return rows


#: The study's blocks after the models' budgets, in order: summary key, progress line, function.
BLOCKS = (
    ("lift_off", "lift-off ceilings", lift_off),
    ("first_hump_by_tilt", "first hump by tilt", first_hump_by_tilt),
    ("band_modes", "10-20 Hz modes at level", band_modes),
    ("done_when", "issue 28's Done-when at the stated level", done_when),
    (
        "band_peaks_by_seal_breakaway",
        "band peaks by the seal's breakaway",
        band_peaks_by_seal_breakaway,
    ),
    ("light_modes_at_level", "lightly damped modes at the stated level", light_modes_at_level),
)


def main(argv=None) -> int:
    args = parse_study(study_parser(__doc__, "dissipation", df_hz=None), argv)
    t0 = time.perf_counter()
    results = evaluate()
    summary = {key: entry for key, (entry, _) in results.items()}
    for key, what, block in BLOCKS:
        print(f"{what} ...", flush=True)
        summary[key] = block()
    for key, (_, curves) in results.items():
        bode_figure(
            args.out / f"{key.replace('/', '_')}.png",
            curves,
            title=f"Assembled, short stinger, {key}: quasi-linear stepped sine by level",
            ylabel="accelerance (1/kg)",
        )
    summary["wall_s"] = time.perf_counter() - t0
    write_summary(args.out, summary)
    return finish_study(
        args.out,
        "Where the car loses its energy: stand-in against physical dissipation",
        report_rows(summary),
        notes="Stuck modes: `rig.energy.mode_energies` (driven through the load cell); lines: "
        "`rig.energy.line_budgets` on the quasi-linear stepped sine at each shaker coil level. "
        "Regenerate: `python experiments/investigations/dissipation.py`.",
        wall_s=summary["wall_s"],
    )


if __name__ == "__main__":
    sys.exit(run_study(main))

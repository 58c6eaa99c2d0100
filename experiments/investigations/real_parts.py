"""What real parts put in the 10-20 Hz band: the twin with its fitted stand-ins taken out, every
corner and rig part at a stiffness a real part could have, and the modes that are left.

The seed (§5.3.1) put its 10-20 Hz triplet down to "flexing and rotating of the control arms",
and ruled out the stinger, the tire, the excitation point and "rotation about the guide rail of
the single-bearing system". The calibrated twin meets the triplet with parts the seed did not
name (`arm_stiffness.py`: the single bearing's fore-aft tilt, the stinger's lateral stiffness,
the bracket's rocking). Here every one of them is a real part:

1. **The parts** (`real_parts`): the arms' joints at their sections (`rig.model.arm_sections`,
   each keeping its loss factor); the single bearing's tilt and the bracket's rocking
   `RIG_FACTOR` times as stiff as fitted (a block of two bushings spaced along the rail, a
   bolted bulkhead); the steel stingers as rods of `STINGER_DIAMETER_M` music wire (a stinger is
   meant to be flexible sideways: 12 E I / L^3, `rig.model.variants.steel_stinger_of_diameter`).
   The rest (steering linkage, tread, foam, coil-over, seal, bearing friction) as committed.
2. **Two readings of the single bearing** (`BEARINGS`): it tilts fore-aft (the twin's freedom,
   now stiff), or it turns on its round rail as a linear ball bushing can, held only by the tire
   and the stinger (`rig.model.variants.single_bearing_turning_on_its_rail`: the freedom the
   seed suspected and tested with the second bearing). Two bearings lock both.
3. **What is measured**, in the stuck limit of the physical dissipation (linear, seconds): the
   modes in 3-100 Hz of what the rig measures with the corner's, the rig's and the tire's strain
   shares and the parts that hold each (`rig.energy`), and the hub z peaks in 5-25 Hz, on the
   short, long and plastic stingers and with two bearings; the steer mode over the range a
   steering linkage could have (`TIE_ROD_N_PER_M`: from a soft servo saver to the plastic rod
   alone), the wheel's roll on its tread over a range of tread shear (`TREAD_X_FACTORS`) and its
   first mode on a softer upper ball joint (`BALL_JOINT_FACTORS`); the steer with more caster
   (`CASTER_DEG`, `rig.model.variants.with_caster`); and
   the first Done-when line of issue 29 checked on each reading (`done_when`).
4. **With ``--search``**, the point in real parts' ranges (`SEARCH_BOUNDS`) whose hub peaks come
   nearest the seed's triplet on the short and the long stinger (`search`: differential
   evolution, a light search, not a proof), the Done-when check there, and the hub peaks there
   as the bearing's tilt is made softer than the bounds allow (`TILT_CONTINUATION`); and that
   point measured at test levels with its friction (`LEVELS_N`, quasi-linear, force control).

    python experiments/investigations/real_parts.py [--out DIR] [--search]
"""

from __future__ import annotations

import itertools
import math
import sys
import time

import numpy as np

import rig
from fbs.peaks import find_peaks
from rig.energy import mode_energies
from rig.errors import ConfigError
from rig.measure.labels import ARM_POINTS
from rig.measure.linear import measured_frf
from rig.measure.quasilinear import quasilinear_frf
from rig.model.arm_sections import section_joint_stiffness
from rig.model.build import settled_data
from rig.model.variants import (
    STEEL_STINGERS,
    chained,
    single_bearing_turning_on_its_rail,
    steel_stinger_of_diameter,
    with_caster,
)
from rig.progress import Progress
from rig.seed import ARM_PEAKS_HZ, STIFF_SPRING_N_PER_M
from rig.sensitivity import stiffened
from rig.study.analysis import SPRING_BANDS_HZ, phase_rows, phase_summary, stiff_spring_change_db
from rig.study.cli import finish_study, parse_study, run_study, study_parser
from rig.study.measure import STATED_LEVEL_N
from rig.study.report import write_summary

#: 1 mm steel music wire for both steel stingers (the plastic one stays as its file has it).
STINGER_DIAMETER_M = 0.001
#: The rig's stand-ins (the single bearing's tilt, the bracket's rocking) x this.
RIG_FACTOR = 100.0
#: The single bearing: tilting fore-aft (stiff), or turning on its rail.
BEARINGS = ("tilts", "turns")
#: Configurations: name -> (stinger, bearings).
CASES = {
    "short_stinger": ("short", 1),
    "long_stinger": ("long", 1),
    "plastic_stinger": ("plastic", 1),
    "two_bearings": ("short", 2),
}
#: The steering linkage (tie rod to the servo saver), N/m along the rod: the committed fit
#: (corner.tierod_stiffness_n_per_m) is the first; the last is the 3 mm, 105 mm plastic rod
#: alone (E A / L, corner.xml), with the servo saver and the servo's gears held rigid.
TIE_ROD_N_PER_M = (None, 8e3, 17e3, 35e3, 1.7e5)
#: The tread's fore-aft shear, x the committed (a foam-filled tire's patch: not in the seed).
TREAD_X_FACTORS = (1.0, 2.0, 5.0)
#: The upper ball joint's springs (corner.xml: 2e5 N/m per axis, chosen), x these: whether a
#: softer joint brings a mode into the band that the hub z FRF shows. Its first mode is the
#: wheel's camber, which moves the drive point (the axle bolt's end, 55 mm outboard) most.
BALL_JOINT_FACTORS = (1.0, 0.1, 0.03, 0.01)
#: The kingpin's caster (deg; None: corner.xml's 3.5, chosen), with the steering linkage at each
#: of `CASTER_TIE_RODS_N_PER_M`: through the caster the steer moves the axle bolt's end
#: vertically, which is what the hub z FRF sees. A truck's caster is some degrees to tens.
CASTER_DEG = (None, 8.0, 12.0, 16.0)
CASTER_TIE_RODS_N_PER_M = (8e3, 17e3)
BAND_HZ = (10.0, 20.0)
#: The modes listed: from the steer and the roll up past the wheel's camber on its ball joints.
MODES_HZ = (3.0, 100.0)
PEAKS_HZ = np.arange(5.0, 25.0 + 1e-9, 0.02)
PROMINENCE_DB = 0.3
CORNER_SHARE = 0.5
#: The first Done-when line: the three peaks within this of the triplet, and of each other
#: across the stingers.
TRIPLET_TOLERANCE = 0.05
STINGER_SPREAD = 0.03


def real_parts(
    stinger: str,
    bearings: int,
    reading: str,
    *,
    tie_rod_n_per_m: float | None = None,
    tread_x_factor: float = 1.0,
    ball_joint_factor: float = 1.0,
    caster_deg: float | None = None,
    tread_y_factor: float = 1.0,
    bracket_factor: float = RIG_FACTOR,
    tilt_factor: float = RIG_FACTOR,
    **options,
):
    """The assembled car with real parts (module docstring, 1), the single bearing as
    ``reading`` says (`BEARINGS`: ``"tilts"`` keeps its tilt `RIG_FACTOR` x as stiff,
    ``"turns"`` drops the tilt for the turn on the rail; ignored with two bearings), the
    steering linkage at ``tie_rod_n_per_m`` (None: committed), the tread's fore-aft shear x
    ``tread_x_factor``, the upper ball joint's springs x ``ball_joint_factor`` and the
    kingpin's caster at ``caster_deg`` (None: corner.xml's), the tread's lateral shear x
    ``tread_y_factor``, the bracket's rocking and the tilt x ``bracket_factor`` and
    ``tilt_factor`` of their fitted stiffness, other build ``options`` (say the coil's
    ``spring_rate_n_per_m``) passed on; stuck limit of the physical dissipation. Returns
    (model, rest state)."""
    if reading not in BEARINGS:
        raise ConfigError(f"reading must be one of {BEARINGS}, got {reading!r}")
    edits = []
    if stinger in STEEL_STINGERS:
        edits.append(steel_stinger_of_diameter(stinger, STINGER_DIAMETER_M))
    turns = bearings == 1 and reading == "turns"
    if turns:
        edits.append(single_bearing_turning_on_its_rail())
    if caster_deg is not None:
        edits.append(with_caster(caster_deg))
    m = rig.build(
        "assembled",
        stinger=stinger,
        bearings=bearings,
        friction=False,
        dissipation="physical",
        spec_edit=chained(*edits),
        **options,
    )
    d = settled_data(m)
    for family, k in section_joint_stiffness().items():
        m = stiffened(m, d, family, k / m.jnt_stiffness[m.joint(family).id], keep_loss=True)
    m = stiffened(m, d, "corner/bracket_pitch", bracket_factor, keep_loss=True)
    if bearings == 1 and not turns:
        m = stiffened(m, d, "plate_pitch", tilt_factor, keep_loss=True)
    if tie_rod_n_per_m is not None:
        k0 = m.tendon_stiffness[m.tendon("corner/tierod").id]
        m = stiffened(m, d, "corner/tierod", tie_rod_n_per_m / k0, keep_loss=True)
    if tread_x_factor != 1.0:
        m = stiffened(m, d, "tire/tread_x", tread_x_factor, keep_loss=True)
    if ball_joint_factor != 1.0:
        m = stiffened(m, d, "ball joints", ball_joint_factor, keep_loss=True)
    if tread_y_factor != 1.0:
        m = stiffened(m, d, "tire/tread_y", tread_y_factor, keep_loss=True)
    return m, d


def modes(m, d) -> list[dict]:
    """The modes in `MODES_HZ` of what the rig measures: frequency, damping, the sides' strain
    shares (`ModeEnergy.row`), every part's share of at least 0.5 % (largest first) and the
    two bodies that move most."""
    rows = []
    for q in mode_energies(m, d, f_min_hz=MODES_HZ[0], f_max_hz=MODES_HZ[1], driven=True):
        row = q.row()
        row["frequency_hz"] = round(q.frequency_hz, 2)
        row["parts"] = {
            k: round(v, 3)
            for k, v in sorted(q.strain_by_part.items(), key=lambda kv: -kv[1])
            if v >= 0.005
        }
        row["moving"] = {
            k: round(v, 2) for k, v in sorted(q.kinetic_by_body.items(), key=lambda kv: -kv[1])[:2]
        }
        rows.append(row)
    return rows


def hub_peaks_hz(m, d) -> list[float]:
    """The hub z accelerance's peaks per load-cell force on `PEAKS_HZ` (stuck limit)."""
    h = measured_frf(m, outputs=["hub:z"], frequency_hz=PEAKS_HZ, data=d)
    return [
        round(p.frequency_hz, 2)
        for p in find_peaks(PEAKS_HZ, np.abs(h.H[:, 0, 0]), min_prominence_db=PROMINENCE_DB)
    ]


#: A mode is a part's own when the part holds at least this share of its strain.
OWNED_SHARE = 0.2


def owned_mode(rows: list[dict], part: str, lowest: bool = False) -> dict | None:
    """The mode whose strain is most in ``part`` (``"tie rod"``: the steer; ``"tire tread"``:
    the wheel's roll on its tread) among those holding `OWNED_SHARE` there; with ``lowest``,
    the lowest mode whose largest part it is (``"ball joints"``: the joint's first mode).
    None if there is none in `MODES_HZ`."""
    owned = [r for r in rows if r["parts"].get(part, 0.0) >= OWNED_SHARE]
    if lowest:
        owned = [r for r in owned if next(iter(r["parts"])) == part]
        return owned[0] if owned else None
    return max(owned, key=lambda r: r["parts"][part], default=None)


def spread(frequencies_hz: list[float | None]) -> float | None:
    """The largest relative difference between the frequencies (None if one is missing)."""
    if not frequencies_hz or any(f is None for f in frequencies_hz):
        return None
    return round(max(frequencies_hz) / min(frequencies_hz) - 1, 4)


STINGER_CASES = ("short_stinger", "long_stinger", "plastic_stinger")

#: The seed's diagnostics' frequency axis (rig_validation's).
PREDICTION_HZ = np.arange(5.0, 60.0 + 1e-9, 0.05)


def predictions(car) -> dict:
    """The seed's diagnostics on one car, short stinger (``car(**options)`` builds it): the
    stiff coil spring's largest change of the hub z FRF per band (Figs 99-102: only in
    10-20 Hz) and the arm phase tests (Figs 88-92, `rig.study.analysis.PHASE_PAIRS`: the
    median split and the shares of lines in and out of phase)."""
    m, d = car()
    outputs = ["hub:z"] + [f"{a}:{axis}" for a in ARM_POINTS for axis in "xz"]
    h = measured_frf(m, outputs=outputs, frequency_hz=PREDICTION_HZ, data=d)
    stiff_m, stiff_d = car(spring_rate_n_per_m=STIFF_SPRING_N_PER_M)
    stiff = measured_frf(stiff_m, outputs=["hub:z"], frequency_hz=PREDICTION_HZ, data=stiff_d)
    return {
        "stiff_spring_max_db_change": stiff_spring_change_db(
            PREDICTION_HZ, h.H[:, 0, 0], stiff.H[:, 0, 0]
        ),
        "arm_phase": {
            key: {k: round(v, 3) for k, v in q.items()}
            for key, q in phase_summary(h, PREDICTION_HZ).items()
        },
    }


#: ``--search``: bounds of what real parts could have (log-uniform but the caster), as
#: `real_parts`' keywords: the caster (deg), the steering linkage (N/m, up to the plastic rod
#: alone), the tread's fore-aft and lateral shear and the upper ball joint's springs (x
#: committed), the bracket's rocking and the single bearing's tilt (x their fitted stiffness: a
#: plastic bulkhead bolted on, a block of two bushings, at least 3x as stiff as the fitted
#: stand-ins).
SEARCH_BOUNDS = {
    "caster_deg": (3.0, 20.0),
    "tie_rod_n_per_m": (5e3, TIE_ROD_N_PER_M[-1]),
    "tread_x_factor": (1.0, 6.0),
    "tread_y_factor": (0.3, 3.0),
    "ball_joint_factor": (0.03, 1.0),
    "bracket_factor": (3.0, 100.0),
    "tilt_factor": (3.0, 100.0),
}
#: Differential evolution's population (x the parameters) and generations; its seed.
SEARCH_POPULATION, SEARCH_GENERATIONS, SEARCH_SEED = 6, 12, 1
#: At the search's best point, the bearing's tilt (x its fitted stiffness) taken below the
#: search's bound: whether a softer stand-in alone brings the hub's peaks to the triplet.
TILT_CONTINUATION = (3.0, 2.0, 1.5, 1.0, 0.7, 0.5)
#: Load-cell levels (N, force control) at which the search's best point is measured as a
#: stepped sine would (`rig.measure.quasilinear`: the bearing's and the seal's friction at
#: their describing functions): a small one and the stated one.
LEVELS_N = (0.2, STATED_LEVEL_N)
#: The sprung mass's first hump is looked for in this band (rig_validation's).
HUMP_BAND_HZ = (5.0, 13.0)
#: A target peak left without one costs this (a 30 % miss).
MISSING_PEAK_COST = 0.3**2


def triplet_miss(peaks_hz: list[float]) -> float:
    """Squared relative misses of the seed's triplet by the hub peaks in the band, matched in
    order: the best three peaks, or with fewer peaks the best targets for them (each target
    one peak at most) and `MISSING_PEAK_COST` for each target left."""
    found = sorted(f for f in peaks_hz if BAND_HZ[0] <= f <= BAND_HZ[1])
    targets = ARM_PEAKS_HZ
    if len(found) >= len(targets):
        return min(
            sum((f / t - 1) ** 2 for f, t in zip(c, targets))
            for c in itertools.combinations(found, len(targets))
        )
    near = min(
        (
            sum((f / t - 1) ** 2 for f, t in zip(found, c))
            for c in itertools.combinations(targets, len(found))
        ),
        default=0.0,
    )
    return near + (len(targets) - len(found)) * MISSING_PEAK_COST


def search_car(p: dict[str, float], stinger: str, bearings: int = 1, **options):
    """The tilting-bearing real-parts car at a search point ``p`` (`SEARCH_BOUNDS`' keys, the
    keywords of `real_parts`), other build ``options`` passed on."""
    return real_parts(stinger, bearings, "tilts", **p, **options)


def _hump_hz(frequency_hz: np.ndarray, sprung: np.ndarray) -> float | None:
    """The frequency of the sprung mass's largest response in its band, or None when that is
    at the band's edge (no hump inside it)."""
    i = int(np.argmax(sprung))
    return None if i in (0, sprung.size - 1) else round(float(frequency_hz[i]), 2)


def search() -> dict:
    """The real-parts car nearest the seed's triplet at the hub: differential evolution over
    `SEARCH_BOUNDS` (deterministic: a fixed seed, one worker) on `triplet_miss` of the short
    and the long stinger's hub z peaks, stuck limit, the bearing tilting. A light search, not
    a proof that no real point exists. The best point's modes and peaks on every
    configuration, and the Done-when check there."""
    from scipy.optimize import differential_evolution

    names = list(SEARCH_BOUNDS)
    logs = {n for n in names if n != "caster_deg"}
    bounds = [tuple(np.log(b)) if n in logs else SEARCH_BOUNDS[n] for n, b in SEARCH_BOUNDS.items()]

    def point(x) -> dict[str, float]:
        return {n: float(np.exp(v)) if n in logs else float(v) for n, v in zip(names, x)}

    evaluations = [0]
    most_band_peaks = [0]  # the fewest band peaks of the two stingers, most over the search
    lowest = [math.inf]
    # At most the first population and one per generation (it may stop earlier, converged).
    progress = Progress(
        "real_parts search",
        SEARCH_POPULATION * len(names) * (SEARCH_GENERATIONS + 1),
        unit="evaluations",
    )

    def cost(x) -> float:
        evaluations[0] += 1
        p = point(x)
        peaks = [hub_peaks_hz(*search_car(p, s)) for s in ("short", "long")]
        band = min(sum(BAND_HZ[0] <= f <= BAND_HZ[1] for f in fs) for fs in peaks)
        most_band_peaks[0] = max(most_band_peaks[0], band)
        value = sum(triplet_miss(fs) for fs in peaks)
        lowest[0] = min(lowest[0], value)
        progress(evaluations[0], f", lowest cost {lowest[0]:.4f}")
        return value

    found = differential_evolution(
        cost,
        bounds,
        popsize=SEARCH_POPULATION,
        maxiter=SEARCH_GENERATIONS,
        seed=SEARCH_SEED,
        polish=False,
        workers=1,
    )
    progress.close()
    best = point(found.x)
    cases = {}
    for name, (stinger, bearings) in CASES.items():
        m, d = search_car(best, stinger, bearings)
        cases[name] = {"modes": modes(m, d), "hub_peaks_hz": hub_peaks_hz(m, d)}
    softer_tilt = []
    for factor in TILT_CONTINUATION:
        p = {**best, "tilt_factor": factor}
        peaks = {s: hub_peaks_hz(*search_car(p, s)) for s in ("short", "long")}
        softer_tilt.append(
            {
                "tilt_factor": factor,
                "hub_peaks_10_20_hz": {
                    s: [f for f in fs if BAND_HZ[0] <= f <= BAND_HZ[1]] for s, fs in peaks.items()
                },
                "triplet_miss": round(sum(triplet_miss(fs) for fs in peaks.values()), 5),
            }
        )
    at_level = {}
    for stinger in ("short", "long"):
        m, d = search_car(best, stinger)
        for level in LEVELS_N:
            q = quasilinear_frf(
                m,
                level_n=level,
                frequency_hz=PEAKS_HZ,
                outputs=["hub:z", "sprung:z"],
                data=d,
                control="force",
            )
            hub, sprung = np.abs(q.frf.H[:, 0, 0]), np.abs(q.frf.H[:, 1, 0])
            hump = (PEAKS_HZ >= HUMP_BAND_HZ[0]) & (PEAKS_HZ <= HUMP_BAND_HZ[1])
            at_level[f"{stinger}_{level:g}_n"] = {
                "hub_peaks_hz": [
                    round(p.frequency_hz, 2)
                    for p in find_peaks(PEAKS_HZ, hub, min_prominence_db=PROMINENCE_DB)
                ],
                "first_hump_hz": _hump_hz(PEAKS_HZ[hump], sprung[hump]),
                "unconverged_lines": int(np.sum(~q.converged)),
                "lifts_tire": bool(q.lift_excess() > 0),
            }
    return {
        "at_level": at_level,
        "predictions": predictions(lambda **o: search_car(best, "short", **o)),
        "softer_tilt": softer_tilt,
        "bounds": SEARCH_BOUNDS,
        "population": SEARCH_POPULATION,
        "generations": SEARCH_GENERATIONS,
        "seed": SEARCH_SEED,
        "evaluations": evaluations[0],
        "most_band_peaks_on_both_stingers": most_band_peaks[0],
        "cost": round(float(found.fun), 5),
        "best": {k: round(v, 4) for k, v in best.items()},
        "cases": cases,
        "done_when": done_when(cases),
    }


def done_when(cases: dict) -> dict:
    """Issue 29's first Done-when line on one reading. Per configuration: the 10-20 Hz modes
    with at least `CORNER_SHARE` of their strain in the corner, and whether the hub z peaks in
    the band are the seed's three, each within `TRIPLET_TOLERANCE`. The spread of those modes
    across the stingers, mode by mode, only where every stinger has three. ``met``: three
    corner-owned modes on every configuration (two bearings too), the triplet at the hub on
    every stinger, and a spread within `STINGER_SPREAD`."""
    out: dict = {"corner_owned_modes_hz": {}, "triplet_met": {}}
    for name, case in cases.items():
        band = [r for r in case["modes"] if BAND_HZ[0] <= r["frequency_hz"] <= BAND_HZ[1]]
        out["corner_owned_modes_hz"][name] = [
            r["frequency_hz"] for r in band if r["corner"] >= CORNER_SHARE
        ]
        peaks = [f for f in case["hub_peaks_hz"] if BAND_HZ[0] <= f <= BAND_HZ[1]]
        out["triplet_met"][name] = len(peaks) == len(ARM_PEAKS_HZ) and all(
            abs(f / t - 1) <= TRIPLET_TOLERANCE for f, t in zip(peaks, ARM_PEAKS_HZ)
        )
    owned = [out["corner_owned_modes_hz"][c] for c in STINGER_CASES]
    three = all(len(o) == len(ARM_PEAKS_HZ) for o in out["corner_owned_modes_hz"].values())
    spreads = [spread(list(fs)) for fs in zip(*owned)] if three else []
    out["stinger_spread"] = max(spreads) if spreads else None
    out["met"] = (
        three
        and all(out["triplet_met"][c] for c in STINGER_CASES)
        and out["stinger_spread"] is not None
        and out["stinger_spread"] <= STINGER_SPREAD
    )
    return out


def evaluate(with_search: bool = False) -> dict:
    summary: dict = {
        "fixed": {
            "stinger_diameter_m": STINGER_DIAMETER_M,
            "rig_factor": RIG_FACTOR,
            "arm_joints_n_m_per_rad": {
                k: round(v, 2) for k, v in section_joint_stiffness().items()
            },
        },
        "readings": {},
    }
    committed = rig.build("assembled", stinger="short", friction=False, dissipation="physical")
    tie_rod_committed = float(committed.tendon_stiffness[committed.tendon("corner/tierod").id])

    def case(stinger, bearings, reading):
        m, d = real_parts(stinger, bearings, reading)
        return {"modes": modes(m, d), "hub_peaks_hz": hub_peaks_hz(m, d)}

    # Two bearings lock the tilt and the turn alike: one case for both readings.
    locked = case(*CASES["two_bearings"], BEARINGS[0])
    for reading in BEARINGS:
        cases = {
            name: locked if bearings == 2 else case(stinger, bearings, reading)
            for name, (stinger, bearings) in CASES.items()
        }
        steer, roll, joint = [], [], []
        for k in TIE_ROD_N_PER_M:
            q = owned_mode(modes(*real_parts("short", 1, reading, tie_rod_n_per_m=k)), "tie rod")
            steer.append(
                {
                    "tie_rod_n_per_m": round(k or tie_rod_committed, 1),
                    "frequency_hz": q and q["frequency_hz"],
                    "corner": q and q["corner"],
                }
            )
        for factor in TREAD_X_FACTORS:
            rows = modes(*real_parts("short", 1, reading, tread_x_factor=factor))
            q = owned_mode(rows, "tire tread")
            roll.append(
                {
                    "tread_x_factor": factor,
                    "frequency_hz": q and q["frequency_hz"],
                    "tire": q and q["tire"],
                }
            )
        for factor in BALL_JOINT_FACTORS:
            m, d = real_parts("short", 1, reading, ball_joint_factor=factor)
            q = owned_mode(modes(m, d), "ball joints", lowest=True)
            joint.append(
                {
                    "ball_joint_factor": factor,
                    "frequency_hz": q and q["frequency_hz"],
                    "corner": q and q["corner"],
                    "hub_peaks_10_20_hz": [
                        f for f in hub_peaks_hz(m, d) if BAND_HZ[0] <= f <= BAND_HZ[1]
                    ],
                }
            )
        caster = []
        for angle in CASTER_DEG:
            for k in CASTER_TIE_RODS_N_PER_M:
                m, d = real_parts("short", 1, reading, tie_rod_n_per_m=k, caster_deg=angle)
                q = owned_mode(modes(m, d), "tie rod")
                caster.append(
                    {
                        "caster_deg": angle,
                        "tie_rod_n_per_m": k,
                        "steer_hz": q and q["frequency_hz"],
                        "corner": q and q["corner"],
                        "hub_peaks_10_20_hz": [
                            f for f in hub_peaks_hz(m, d) if BAND_HZ[0] <= f <= BAND_HZ[1]
                        ],
                    }
                )
        by_stinger = {
            part: {
                c: (lambda q: q and q["frequency_hz"])(owned_mode(cases[c]["modes"], part))
                for c in STINGER_CASES
            }
            for part in ("tie rod", "tire tread")
        }
        summary["readings"][reading] = {
            "cases": cases,
            "steer_hz_by_stinger": by_stinger["tie rod"],
            "roll_on_tread_hz_by_stinger": by_stinger["tire tread"],
            "steer_spread": spread(list(by_stinger["tie rod"].values())),
            "roll_on_tread_spread": spread(list(by_stinger["tire tread"].values())),
            "steer_by_tie_rod": steer,
            "roll_on_tread_by_tread_x": roll,
            "ball_joint_first_mode": joint,
            "steer_by_caster": caster,
            "predictions": predictions(
                lambda **o: real_parts("short", 1, reading, **o)  # noqa: B023 (used at once)
            ),
            "done_when": done_when(cases),
        }
    if with_search:
        summary["search"] = search()
    return summary


def _mode_text(r: dict) -> str:
    return (
        f"{r['frequency_hz']:.2f} Hz (corner {100 * r['corner']:.0f} %, rig "
        f"{100 * r['rig']:.0f} %, tire {100 * r['tire']:.0f} %: "
        + ", ".join(f"{k} {100 * v:.0f} %" for k, v in list(r["parts"].items())[:3])
        + ")"
    )


def _swept(rows: list[dict], key: str, label, share: str) -> str:
    return "; ".join(
        f"{label(r[key])}: "
        + (
            f"{r['frequency_hz']:.2f} Hz, {share} {100 * r[share]:.0f} %"
            if r["frequency_hz"]
            else f"none owned in {MODES_HZ[0]:g}-{MODES_HZ[1]:g} Hz"
        )
        for r in rows
    )


def prediction_rows(label: str, pred: dict) -> list[tuple]:
    """The seed's diagnostics on one car as report rows (predicted: nothing here fits them)."""
    change = pred["stiff_spring_max_db_change"]
    rows = [
        (
            f"{label}: stiff spring ({STIFF_SPRING_N_PER_M:g} N/m), largest change of the hub FRF "
            "5-10 / 10-20 / 20-60 Hz",
            "only in 10-20 Hz (Figs 99-102)",
            " / ".join(f"{change[k]:.2f}" for k in SPRING_BANDS_HZ) + " dB",
            "predicted; short stinger",
        )
    ]
    return rows + phase_rows(pred["arm_phase"], prefix=f"{label}: ", suffix="; predicted")


def report_rows(summary: dict) -> list[tuple]:
    band = f"{BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz"
    seed = f"three corner modes at {' / '.join(f'{f:g}' for f in ARM_PEAKS_HZ)} Hz (§5.3.1)"
    peaks = f"hub z peaks {PEAKS_HZ[0]:g}-{PEAKS_HZ[-1]:g} Hz: "
    rows = []
    for reading, r in summary["readings"].items():
        label = f"single bearing {reading}"
        for name, case in r["cases"].items():
            if CASES[name][1] == 2:
                if reading != BEARINGS[0]:
                    continue  # the same locked case for both readings
                who = "two bearings (tilt and turn locked)"
            else:
                who = f"{label}, {name.replace('_', ' ')}"
            rows.append(
                (
                    f"{who}: modes {MODES_HZ[0]:g}-{MODES_HZ[1]:g} Hz",
                    seed,
                    "; ".join(_mode_text(m) for m in case["modes"]) or "none",
                    peaks + (", ".join(f"{f}" for f in case["hub_peaks_hz"]) or "none"),
                )
            )
        rows.append(
            (
                f"{label}: the steer and the roll on the tread across the stingers",
                "the band's modes stay with the stinger",
                "steer "
                + ", ".join(f"{v}" for v in r["steer_hz_by_stinger"].values())
                + " Hz; roll "
                + ", ".join(f"{v}" for v in r["roll_on_tread_hz_by_stinger"].values())
                + " Hz",
                f"short, long, plastic; spread steer {r['steer_spread']}, roll "
                f"{r['roll_on_tread_spread']}",
            )
        )
        rows.append(
            (
                f"{label}: the steer over the steering linkage's range (N/m)",
                "-",
                _swept(r["steer_by_tie_rod"], "tie_rod_n_per_m", lambda k: f"{k:.4g}", "corner"),
                "short stinger; the mode holding most tie-rod strain",
            )
        )
        rows.append(
            (
                f"{label}: the wheel's roll on its tread over the tread's shear (x committed)",
                "-",
                _swept(
                    r["roll_on_tread_by_tread_x"], "tread_x_factor", lambda f: f"x{f:g}", "tire"
                ),
                "short stinger; the mode holding most tread strain",
            )
        )
        rows.append(
            (
                f"{label}: a softer upper ball joint (x its springs): its first mode",
                "-",
                "; ".join(
                    _swept([j], "ball_joint_factor", lambda f: f"x{f:g}", "corner")
                    + f", hub z peaks {band}: "
                    + (", ".join(str(f) for f in j["hub_peaks_10_20_hz"]) or "none")
                    for j in r["ball_joint_first_mode"]
                ),
                "short stinger; the lowest mode whose largest part is the ball joint",
            )
        )
        rows.append(
            (
                f"{label}: the kingpin's caster (deg) and the steering linkage (N/m)",
                "-",
                "; ".join(
                    (f"{c['caster_deg']:g}" if c["caster_deg"] else "committed")
                    + f" deg, {c['tie_rod_n_per_m']:.0f}: steer "
                    + (f"{c['steer_hz']:.2f} Hz" if c["steer_hz"] else "none owned")
                    + f", hub z peaks {band}: "
                    + (", ".join(str(f) for f in c["hub_peaks_10_20_hz"]) or "none")
                    for c in r["steer_by_caster"]
                ),
                "short stinger; through the caster the steer moves the axle bolt's end vertically",
            )
        )
        rows.extend(prediction_rows(label, r["predictions"]))
        dw = r["done_when"]
        rows.append(
            (
                f"{label}: {band} modes with >= {100 * CORNER_SHARE:.0f} % corner strain",
                f"three, at the hub, within {100 * TRIPLET_TOLERANCE:.0f} % of the seed's and "
                f"{100 * STINGER_SPREAD:.0f} % across the stingers; three with two bearings",
                "; ".join(
                    f"{k.replace('_', ' ')}: {', '.join(str(f) for f in v) or 'none'}"
                    for k, v in dw["corner_owned_modes_hz"].items()
                ),
                ("met" if dw["met"] else "not met")
                + "; hub z triplet on: "
                + (", ".join(k for k, v in dw["triplet_met"].items() if v) or "none")
                + "; spread across stingers: "
                + (
                    f"{dw['stinger_spread']}"
                    if dw["stinger_spread"] is not None
                    else "n/a (not three corner-owned modes everywhere)"
                ),
            )
        )
    if "search" in summary:
        found = summary["search"]
        dw = found["done_when"]
        rows.append(
            (
                f"search over real parts' ranges ({found['evaluations']} evaluations, cost "
                f"{found['cost']}; at most {found['most_band_peaks_on_both_stingers']} hub "
                f"peaks in {BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz on both stingers at any point)",
                "the triplet at the hub, short and long stinger",
                ", ".join(f"{k} {v:.4g}" for k, v in found["best"].items()),
                ("Done-when line met" if dw["met"] else "Done-when line not met")
                + f"; hub z peaks {PEAKS_HZ[0]:g}-{PEAKS_HZ[-1]:g} Hz at the best point: "
                + "; ".join(
                    f"{k.replace('_', ' ')}: "
                    + (", ".join(str(f) for f in c["hub_peaks_hz"]) or "none")
                    for k, c in found["cases"].items()
                )
                + "; corner-owned band modes: "
                + "; ".join(
                    f"{k.replace('_', ' ')} {', '.join(str(f) for f in v) or 'none'}"
                    for k, v in dw["corner_owned_modes_hz"].items()
                ),
            )
        )
        for key, q in found["at_level"].items():
            stinger, level = key.split("_", 1)
            rows.append(
                (
                    f"search's best point at {level.replace('_n', ' N')} (load cell, force "
                    f"control), {stinger} stinger: hub z peaks {PEAKS_HZ[0]:g}-{PEAKS_HZ[-1]:g} Hz",
                    "first hump ~9 Hz, heavily damped; the triplet",
                    ", ".join(str(f) for f in q["hub_peaks_hz"]) or "none",
                    (
                        f"sprung first hump {q['first_hump_hz']} Hz"
                        if q["first_hump_hz"]
                        else f"no sprung hump in {HUMP_BAND_HZ[0]:g}-{HUMP_BAND_HZ[1]:g} Hz"
                    )
                    + "; quasi-linear, "
                    f"{q['unconverged_lines']} lines unconverged"
                    + ("; the tire lifts" if q["lifts_tire"] else ""),
                )
            )
        rows.extend(prediction_rows("search's best point", found["predictions"]))
        rows.append(
            (
                "the search's best point with the bearing's tilt softer (x its fitted stiffness)",
                "-",
                "; ".join(
                    f"x{t['tilt_factor']:g}: short "
                    + (", ".join(str(f) for f in t["hub_peaks_10_20_hz"]["short"]) or "none")
                    + ", long "
                    + (", ".join(str(f) for f in t["hub_peaks_10_20_hz"]["long"]) or "none")
                    for t in found["softer_tilt"]
                ),
                f"hub z peaks {BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz, stuck limit",
            )
        )
    return rows


def main(argv=None) -> int:
    parser = study_parser(__doc__, "real_parts", df_hz=None)
    parser.add_argument(
        "--search",
        action="store_true",
        help="also search the real parts' ranges (SEARCH_BOUNDS) for the triplet at the hub "
        "(a few minutes)",
    )
    args = parse_study(parser, argv)
    t0 = time.perf_counter()
    summary = evaluate(with_search=args.search)
    summary["wall_s"] = time.perf_counter() - t0
    write_summary(args.out, summary)
    return finish_study(
        args.out,
        "What real parts put in the 10-20 Hz band",
        report_rows(summary),
        notes="Stuck limit of the physical dissipation; modes of what the rig measures "
        "(`rig.energy.mode_energies`, driven), the parts that hold each; hub z accelerance per "
        "load-cell force. Arms at their sections, rig stand-ins x"
        f"{RIG_FACTOR:g}, steel stingers of {1000 * STINGER_DIAMETER_M:g} mm wire. "
        "Regenerate: `python experiments/investigations/real_parts.py`.",
        wall_s=summary["wall_s"],
    )


if __name__ == "__main__":
    sys.exit(run_study(main))

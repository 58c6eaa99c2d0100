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
accompanying flexing of the control arms". Here, on the stuck limit of the physical dissipation:

1. **The fixed changes** (`variant_edit`, `fixed_parts`): each arm joint at its section's
   stiffness (`rig.model.arm_sections`); the tilt and the rocking 100x stiffer than fitted;
   the steel stingers of 1 mm music wire (`STINGER_DIAMETER_M`: a stinger is meant to be
   flexible sideways; 12 E I / L^3 at the tip, 1/16 of the 2 mm rod's); the single bearing's
   presliding softened (`BEARING_FACTOR`) so the first vertical mode sits near the seed's 9 Hz
   hump, as a bearing sliding at the test level does (two bearings stick, and keep their stuck
   limit).
2. **The freedoms searched** (`BUSHES`, `SEARCHED`): each arm's hinge pin lets the arm float
   along the pin and give sideways in its bushes (a slide joint each, with a linear spring: an
   effective stiffness whose origin, a pin's clearance, the bush's contact or the bulkhead's
   lugs, is not modelled; it stays the same at every level); the steering linkage (tie rod to the
   servo); the tread's fore-aft and lateral stiffness; the lower arm's twist and bend and the
   upper arm's in-plane bend, as factors on their sections; and the foam's radial springs'
   spacing, at the contact patch's radius of gyration across its width, inside what a 40-90 mm
   patch gives (`RADIAL_HALF_SPACING_RANGE_M`; the twin has 30 mm either side).
3. **The criterion**: the hub z accelerance per load-cell force (`rig.measure.linear.measured_frf`)
   on the short and the long stinger peaks at 13.5, 14.7 and 16.5 Hz, and each peak's mode keeps
   at least 60 % of its strain energy in the corner (`rig.energy.SIDES`). Nelder-Mead on the
   log-stiffnesses from a fixed start (deterministic).

It reports the best point's peaks, modes and energy shares on the short, long and plastic
stingers and with two bearings, and the diagnostics it was not searched for (`predictions`):
the stiff coil spring's change of the car per band, the suspension alone's anti-resonances and
the arm phase tests; and the hub peaks a stepped sine would measure at three levels
(`hub_peaks_at_level_5_25_hz`, quasi-linear, the bearing's friction doing the softening).
Linear; a few minutes per hundred evaluations.

    python experiments/investigations/corner_triplet.py [--out DIR] [--evaluations N]
"""

from __future__ import annotations

import itertools
import math
import sys
import time

import mujoco
import numpy as np
from scipy.optimize import minimize

import rig
from fbs.peaks import find_peaks
from rig.energy import mode_energies
from rig.errors import ModelDataError
from rig.measure.linear import measured_frf
from rig.measure.quasilinear import quasilinear_frf
from rig.model.arm_sections import section_joint_stiffness
from rig.model.build import settled_data
from rig.seed import ARM_PEAKS_HZ, FIRST_VERTICAL_HZ, STIFF_SPRING_N_PER_M
from rig.sensitivity import stiffened
from rig.study.analysis import ARM_POINTS, PHASE_PAIRS, phase_summary
from rig.study.cli import finish_study, parse_study, run_study, study_parser
from rig.study.report import write_summary

#: The lower and upper pivot axes (corner.xml): pitched 12 degrees (anti-dive).
PIVOT_AXIS = (0.9781, 0.0, 0.2079)
#: Each hinge pin's give: (arm body, the pin's middle, the direction), corner frame.
BUSHES = {
    "lca_bush_float": ("corner/lca_inner", (0.0, -0.150, 0.045), PIVOT_AXIS),
    "lca_bush_lateral": ("corner/lca_inner", (0.0, -0.150, 0.045), (0.0, 1.0, 0.0)),
    "uca_bush_float": ("corner/uca", (0.0, -0.128, 0.1155), PIVOT_AXIS),
    "uca_bush_lateral": ("corner/uca", (0.0, -0.128, 0.1155), (0.0, 1.0, 0.0)),
}
#: A bush's damping as a fraction of its stiffness (s): light, a plastic part's.
BUSH_DAMPING_S = 1e-5

#: 1 mm steel music wire for both steel stingers (the plastic one stays 4 mm nylon).
STINGER_DIAMETER_M = 0.001
STEEL_E_PA = 2e11
#: The steel stingers' lengths (models/mjcf/fixtures/stinger_*.xml).
STEEL_STINGER_LENGTH_M = {"short": 0.09, "long": 0.14}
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
#: The search's first simplex: each log-parameter stepped by this (about 22 %).
SIMPLEX_LOG_STEP = 0.2

#: The searched stiffnesses and their start: bushes (N/m), steering (N/m), factors on the
#: committed tread and on three arm joints' sections, the radial springs' spacing (m). The start
#: is the best point of earlier searches, so a run refines it.
SEARCHED = {
    "lca_bush_float": 823.9,
    "uca_bush_float": 7217.0,
    "lca_bush_lateral": 18820.0,
    "uca_bush_lateral": 1319.0,
    "tierod_n_per_m": 8364.0,
    "tread_x_factor": 1.0,
    "tread_y_factor": 0.1432,
    "lca_twist_factor": 0.2803,
    "lca_bend_factor": 0.9998,
    "uca_bend_inplane_factor": 0.9999,
    "radial_half_spacing_m": 0.01213,
}
#: The arm joints the search scales from their section value (`*_factor` in `SEARCHED`).
SCALED_ARM_JOINTS = ("lca_twist", "lca_bend", "uca_bend_inplane")
BAND_HZ = (10.0, 20.0)
TRIPLET = ", ".join(f"{f:g}" for f in ARM_PEAKS_HZ)
FREQUENCY_HZ = np.arange(8.0, 24.0, 0.05)
PROMINENCE_DB = 0.3
CORNER_SHARE = 0.6


def lateral_stiffness_n_per_m(length_m: float, diameter_m: float) -> float:
    """A rod clamped at the load cell whose tip slides sideways without turning: 12 E I / L^3
    (the stinger files' formula; the moment the rod puts on the hub is left out, as there)."""
    second_moment = math.pi * diameter_m**4 / 64
    return 12 * STEEL_E_PA * second_moment / length_m**3


def variant_edit(
    bushes: dict[str, float], stinger: str, radial_half_spacing_m: float, has_tire: bool
):
    """A `rig.build` spec edit: the hinge pins' give (slide joints with springs), the foam's
    radial springs ``radial_half_spacing_m`` either side of the wheel centre (``has_tire``: a
    configuration without the tire has none to move) and, for a steel ``stinger``,
    `STINGER_DIAMETER_M` (its damping scaled with its stiffness, its mass kept: the file's mass
    is several times a bare 2 mm rod's, so it holds more than the rod)."""

    def edit(spec: mujoco.MjSpec) -> None:
        for name, (body, pos, axis) in BUSHES.items():
            j = spec.body(body).add_joint()
            j.name = f"corner/{name}"
            j.type = mujoco.mjtJoint.mjJNT_SLIDE
            j.pos = list(pos)
            j.axis = list(axis)
            j.stiffness = [bushes[name], 0.0, 0.0]
            j.damping = [bushes[name] * BUSH_DAMPING_S, 0.0, 0.0]
        for side, sign in (("left", 1.0), ("right", -1.0)):
            y = sign * radial_half_spacing_m
            if not has_tire:
                continue
            for name in (f"tire/axle_{side}", f"tire/node_{side}", f"tire/below_{side}"):
                site = _named(spec.site(name), name)
                site.pos = [site.pos[0], y, site.pos[2]]
            joint = _named(spec.joint(f"tire/foam_{side}"), f"tire/foam_{side}")
            joint.pos = [joint.pos[0], y, joint.pos[2]]
        if stinger in STEEL_STINGER_LENGTH_M:
            k = lateral_stiffness_n_per_m(STEEL_STINGER_LENGTH_M[stinger], STINGER_DIAMETER_M)
            for name in ("stinger_x", "stinger_y"):
                tendon = _named(spec.tendon(name), name)
                loss_s = tendon.damping[0] / tendon.stiffness[0]
                tendon.stiffness = [k, 0.0, 0.0]
                tendon.damping = [k * loss_s, 0.0, 0.0]

    return edit


def _named(element, name: str):
    """``element``, or a `ModelDataError` naming what the edit expected and did not find."""
    if element is None:
        raise ModelDataError(f"corner_triplet's edit expects {name!r} in the composed model")
    return element


def fixed_parts(m, d, p: dict[str, float], bearings: int, soften_bearing: bool = True):
    """Arms at their sections, the rig's stand-ins stiff, the bearing softened (unless
    ``soften_bearing`` is false: at a level its friction does that), and the searched steering,
    tread and arm joints."""
    for family, k in section_joint_stiffness().items():
        m = stiffened(m, d, family, k / m.jnt_stiffness[m.joint(family).id])
    for family in ("corner/bracket_pitch",) + (("plate_pitch",) if bearings == 1 else ()):
        m = stiffened(m, d, family, RIG_FACTOR)
    if bearings == 1 and soften_bearing:  # two bearings stick (Fig 86): their stuck limit stays
        m = stiffened(m, d, "bearing friction", BEARING_FACTOR)
    tierod = m.tendon("corner/tierod").id
    m = stiffened(m, d, "corner/tierod", p["tierod_n_per_m"] / m.tendon_stiffness[tierod])
    if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, "tire/tread_y") >= 0:
        m = stiffened(m, d, "tire/tread_x", p["tread_x_factor"])
        m = stiffened(m, d, "tire/tread_y", p["tread_y_factor"])
    for joint in SCALED_ARM_JOINTS:
        m = stiffened(m, d, f"corner/{joint}", p[f"{joint}_factor"])
    return m


def variant(
    p: dict[str, float],
    *,
    config: str = "assembled",
    stinger: str = "short",
    bearings: int = 1,
    soften_bearing: bool = True,
    **options,
):
    """The variant at ``p`` (`SEARCHED`'s keys) of ``config``, stuck, and its rest state."""
    bushes = {k: p[k] for k in BUSHES}
    m = rig.build(
        config,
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
    return fixed_parts(m, d, p, bearings, soften_bearing), d


def measure(m, d) -> dict:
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
    modes = []
    for q in mode_energies(m, d, f_min_hz=5.0, f_max_hz=30.0, driven=True):
        sides = q.strain_by_side()
        bush = sum(v for k, v in q.strain_by_element.items() if "_bush_" in k)
        modes.append(
            {
                "frequency_hz": round(q.frequency_hz, 3),
                "damping_ratio": round(q.damping_ratio, 4),
                "corner": round(sides["corner"], 3),
                "rig": round(sides["rig"], 3),
                "tire": round(sides["tire"], 3),
                "bushes": round(bush, 3),
                "arms_without_bushes": round(q.strain("arms") - bush, 3),
                "largest": {
                    k.removesuffix(":spring"): round(v, 2)
                    for k, v in list(q.strain_by_element.items())[:3]
                },
            }
        )
    return {"peaks_hz": [round(f, 3) for f in peaks], "modes": modes}


#: The predictions' frequency axis and bands (rig_validation's).
PREDICTION_HZ = np.arange(5.0, 60.0 + 1e-9, 0.05)
SPRING_BANDS_HZ = {"5_10_hz": (5.0, 10.0), "10_20_hz": (10.0, 20.0), "20_60_hz": (20.0, 60.0)}


def hub_accelerance(m, d) -> np.ndarray:
    h = measured_frf(m, outputs=["hub:z"], frequency_hz=PREDICTION_HZ, data=d)
    return np.abs(h.H[:, 0, 0])


def predictions(p: dict[str, float]) -> dict:
    """The seed's diagnostics, not searched for: the stiff coil spring's change of the car's hub
    FRF per band (seed Figs 99-102: only in 10-20 Hz), the suspension alone's anti-resonances in
    10-20 Hz against the car's peaks (Fig 103) and the arm phase tests (Figs 88-92,
    `rig.study.analysis.PHASE_PAIRS`), short stinger."""
    m, d = variant(p)
    car = hub_accelerance(m, d)
    arms = measured_frf(
        m,
        outputs=[f"{a}:{axis}" for a in ARM_POINTS for axis in "xz"],
        frequency_hz=PREDICTION_HZ,
        data=d,
    )
    stiff = hub_accelerance(*variant(p, spring_rate_n_per_m=STIFF_SPRING_N_PER_M))
    change = np.abs(20 * np.log10(stiff / car))
    bands = {
        name: round(float(change[(PREDICTION_HZ >= lo) & (PREDICTION_HZ <= hi)].max()), 3)
        for name, (lo, hi) in SPRING_BANDS_HZ.items()
    }
    alone = hub_accelerance(*variant(p, config="suspension_only", support="stinger"))
    anti = find_peaks(PREDICTION_HZ, 1.0 / alone, f_min=BAND_HZ[0], f_max=BAND_HZ[1])
    peaks = find_peaks(
        PREDICTION_HZ, car, min_prominence_db=PROMINENCE_DB, f_min=BAND_HZ[0], f_max=BAND_HZ[1]
    )
    return {
        "stiff_spring_max_db_change": bands,
        "suspension_alone_antiresonances_10_20_hz": [round(a.frequency_hz, 3) for a in anti],
        "car_peaks_10_20_hz": [round(a.frequency_hz, 3) for a in peaks],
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
    p: dict[str, float], levels_n=LEVELS_N, stingers=("short", "long")
) -> dict[str, list[float]]:
    """The hub z peaks in 5-25 Hz that a stepped sine at each of ``levels_n`` would measure, by
    the quasi-linear twin (`rig.measure.quasilinear`: each friction element at its describing
    function), with the bearing not softened: the friction softens it, at its level."""
    out = {}
    for stinger in stingers:
        m, d = variant(p, stinger=stinger, soften_bearing=False)
        for level in levels_n:
            q = quasilinear_frf(m, level_n=level, frequency_hz=LEVEL_HZ, outputs=["hub:z"], data=d)
            peaks = find_peaks(LEVEL_HZ, np.abs(q.frf.H[:, 0, 0]), min_prominence_db=PROMINENCE_DB)
            out[f"{stinger}_{level:g}_n"] = [round(x.frequency_hz, 3) for x in peaks]
    return out


def mode_at(modes: list[dict], f: float) -> dict | None:
    """The mode within 5 % of ``f``, nearest (a peak can sit off its mode's frequency where an
    anti-resonance is close)."""
    near = min(modes, key=lambda q: abs(math.log(q["frequency_hz"] / f)), default=None)
    if near is None or abs(math.log(near["frequency_hz"] / f)) > 0.05:
        return None
    return near


def cost(result: dict) -> float:
    """Distance of the peaks from the triplet (log, squared), 5 per missing peak, and the
    shortfall of each matched peak's mode from `CORNER_SHARE` of corner strain."""
    peaks = result["peaks_hz"]
    if not peaks:
        return 15.0
    best = math.inf
    for combo in itertools.permutations(peaks, min(3, len(peaks))):
        c = sum(100 * math.log(p / t) ** 2 for p, t in zip(combo, ARM_PEAKS_HZ))
        c += 5.0 * (3 - len(combo))
        for p in combo:
            q = mode_at(result["modes"], p)
            c += 10 * max(0.0, CORNER_SHARE - (q["corner"] if q else 0.0)) ** 2
        best = min(best, c)
    return best


def search(evaluations: int) -> dict:
    names = list(SEARCHED)
    trace = []

    def at(z) -> dict[str, float]:
        return {n: float(v) for n, v in zip(names, np.exp(z))}

    def objective(z) -> float:
        p = at(z)
        lo, hi = RADIAL_HALF_SPACING_RANGE_M
        if not lo <= p["radial_half_spacing_m"] <= hi:
            return 1e3  # outside what a patch of this tire could be
        c = sum(cost(measure(*variant(p, stinger=s))) for s in ("short", "long"))
        if not trace or c < trace[-1]["cost"]:
            trace.append({"cost": round(c, 4), "parameters": p})
            print(f"  {len(trace)}: cost {c:.3f}", flush=True)
        return c

    z0 = np.log([SEARCHED[n] for n in names])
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


def evaluate(evaluations: int) -> dict:
    found = search(evaluations)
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
                kind: round(lateral_stiffness_n_per_m(length, STINGER_DIAMETER_M), 1)
                for kind, length in STEEL_STINGER_LENGTH_M.items()
            },
            "bearing_factor": BEARING_FACTOR,
            "rig_factor": RIG_FACTOR,
        },
        "search": found,
        "cases": {name: measure(*variant(p, **kw)) for name, kw in cases.items()},
        "predictions": predictions(p),
        "hub_peaks_at_level_5_25_hz": at_levels(p),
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
    for key, q in pred["arm_phase"].items():
        a, b, axis, (lo, hi), seed = PHASE_PAIRS[key]
        rows.append(
            (
                f"arm phase: {a} vs {b}, {axis}, {lo}-{hi} Hz: median split (deg)",
                seed,
                f"{q['median_deg']:.0f}",
                f"in phase on {100 * q['share_in_phase']:.0f} % of lines, out of phase on "
                f"{100 * q['share_out_of_phase']:.0f} %; predicted (not searched)",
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


def main(argv=None) -> int:
    parser = study_parser(__doc__, "corner_triplet", df_hz=None)
    parser.add_argument("--evaluations", type=int, default=150, help="search budget")
    args = parse_study(parser, argv)
    if args.evaluations < len(SEARCHED) + 1:
        parser.error(f"--evaluations must be at least {len(SEARCHED) + 1} (the first simplex)")
    t0 = time.perf_counter()
    summary = evaluate(args.evaluations)
    summary["wall_s"] = time.perf_counter() - t0
    write_summary(args.out, summary)
    return finish_study(
        args.out,
        "Which corner compliances could own the 10-20 Hz triplet?",
        report_rows(summary),
        notes="Stuck limit of the physical dissipation with the fixed changes of the docstring; "
        "peaks of the hub z accelerance per load-cell force, modes of what the rig measures "
        "(`rig.energy.mode_energies`, driven). "
        "Regenerate: `python experiments/investigations/corner_triplet.py`.",
        wall_s=summary["wall_s"],
    )


if __name__ == "__main__":
    sys.exit(run_study(main))

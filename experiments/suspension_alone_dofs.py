"""What-if: which added freedom would give the suspension alone its 52 and 57 Hz peaks (issue 3).

The seed's suspension alone, wheel off and carried by the stinger at the axle bolt, peaks at
45, 52 and 57 Hz at the lower arm (Fig 98). The calibrated twin shows only the first: what the
rig measures there (response / load-cell force) peaks at the structure's force-driven modes
(`rig.checks.force_driven_modes`), and below 100 Hz those are the rigid slide on the bearing, the
bearing's tilt (14 Hz), the bracket's rocking (19 Hz) and the light unsprung parts bouncing on
the stuck shock seal (43 Hz); the arms' bend and twist joints between light segments sit above
150 Hz. This study adds one freedom at a time (or two) to the calibrated twin through
`rig.build(spec_edit=...)`, solves its stiffness so that the suspension alone gets a
force-driven mode at 52 Hz (and 57 Hz for the pair), and reports what that freedom does to the
assembled car (short stinger, one and two bearings, and the wire; friction-free): with the wheel
on, the same freedom carries the wheel's mass too and comes down to 35-41 Hz, where the seed's
car shows no peak besides the dominant one (the price is the largest such peak, in dB below the
top):

* ``bracket_yaw``: the chassis bracket turning about Z on the plate (a plastic bulkhead on
  bolts);
* ``plate_yaw``: the bearing plate turning about the front rail, which a single ball bushing
  allows;
* ``bracket_lateral``: the bracket sliding along Y on the plate (slide joint);
* ``bracket_yaw_and_lateral``: the first and the last together, solved for 52 and 57 Hz.

Each freedom's damping is chosen (0.01 N m s/rad, 2 N s/m), so the peak levels are indicative.

    python experiments/suspension_alone_dofs.py [--out DIR] [--rerun FILE.rrd] [--df HZ]
"""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy.optimize import brentq, least_squares

import rig
from fbs.peaks import find_peaks
from rig.checks import force_driven_modes
from rig.linear import measured_frf
from rig.report import Curve, bode_figure, parse_study, study_parser, finish_study, write_summary
from rig.store import StoredFRF, provenance, write_frfs
from rig.variants import added_joint, chained

SEED_SUSPENSION_PEAKS_HZ = (45.0, 52.0, 57.0)
BRACKET_FOOT = (0.0, -0.165, 0.11)  # where the bracket stands on the plate (models/mjcf/corner.xml)
FRONT_RAIL = (0.05, -0.215, 0.12)  # the single bearing (models/mjcf/rig.xml)
HINGE_DAMPING = 0.01  # N m s/rad, chosen
SLIDE_DAMPING = 2.0  # N s/m, chosen

#: name -> (body, axis, position, slide, stiffness bracket for the solve: N m/rad or N/m).
FREEDOMS = {
    "bracket_yaw": ("corner/chassis", (0, 0, 1), BRACKET_FOOT, False, (120.0, 600.0)),
    "plate_yaw": ("bearing_plate", (0, 0, 1), FRONT_RAIL, False, (500.0, 2500.0)),
    "bracket_lateral": ("corner/chassis", (0, 1, 0), BRACKET_FOOT, True, (2.0e4, 2.0e5)),
}
PAIR = ("bracket_yaw", "bracket_lateral")
CONFIGURATIONS = ("assembled", "two_bearings", "wire", "suspension")


def freedom(name: str, stiffness: float):
    """An edit adding freedom ``name`` with ``stiffness`` (N m/rad, or N/m for a slide)."""
    body, axis, pos, slide, _ = FREEDOMS[name]
    return added_joint(body, name, axis, pos, stiffness=stiffness, damping=SLIDE_DAMPING if slide else HINGE_DAMPING, slide=slide)


def suspension_modes_hz(edit) -> list[float]:
    """Force-driven modes, 20-70 Hz, of the suspension alone on the short stinger."""
    m = rig.build("suspension_only", support="stinger", stinger="short", friction=False, spec_edit=edit)
    return [q.frequency_hz for q in force_driven_modes(m, 70.0) if q.frequency_hz > 20.0]


def _new_modes_hz(edit, bounce_hz: float) -> list[float]:
    """The suspension alone's force-driven modes above 20 Hz other than the shock-seal bounce
    (``bounce_hz``: the calibrated twin's lowest above 20 Hz)."""
    return sorted(f for f in suspension_modes_hz(edit) if abs(f - bounce_hz) > 0.5)


def solve_single(name: str, bounce_hz: float, target_hz: float = 52.0) -> float:
    """The stiffness that puts the freedom's new mode at ``target_hz``."""
    lo, hi = FREEDOMS[name][4]

    def miss(z):
        return min(_new_modes_hz(freedom(name, np.exp(z)), bounce_hz) or [70.0], key=lambda f: abs(f - target_hz)) - target_hz

    return float(np.exp(brentq(miss, np.log(lo), np.log(hi), xtol=1e-3)))


def solve_pair(bounce_hz: float, x0=(260.0, 6.0e4)) -> tuple[float, float]:
    """The two stiffnesses of `PAIR` that put its two new modes at 52 and 57 Hz."""
    def residual(z):
        k = np.exp(z)
        extra = _new_modes_hz(chained(freedom(PAIR[0], k[0]), freedom(PAIR[1], k[1])), bounce_hz)[:2]
        extra += [70.0] * (2 - len(extra))
        return np.log(np.array(extra) / np.array(SEED_SUSPENSION_PEAKS_HZ[1:]))

    sol = least_squares(residual, np.log(x0), diff_step=0.02, max_nfev=30)
    return tuple(float(v) for v in np.exp(sol.x))


def _stiffness_text(k) -> str:
    return " / ".join(f"{v:.4g}" for v in np.atleast_1d(k))


def measure(edit, f: np.ndarray) -> dict:
    """Peaks (Hz, dB) of the assembled car and of the suspension alone, hub z per load-cell force."""
    out = {}
    for key, config, options in (("assembled", "assembled", dict(stinger="short")),
                                 ("two_bearings", "assembled", dict(stinger="short", bearings=2)),
                                 ("wire", "assembled", dict(excitation="wire")),
                                 ("suspension", "suspension_only", dict(support="stinger", stinger="short"))):
        m = rig.build(config, friction=False, spec_edit=edit, **options)
        frf = measured_frf(m, outputs=["hub:z"], frequency_hz=f)
        acc = frf.response("hub:z", "loadcell")
        out[key] = {"frf": frf, "accelerance": acc,
                    "peaks": [(round(p.frequency_hz, 2), round(p.magnitude_db, 2)) for p in find_peaks(f, acc)]}
        if key == "suspension":
            out["suspension_modes_hz"] = [round(q.frequency_hz, 2) for q in force_driven_modes(m, 70.0) if q.frequency_hz > 20.0]
    asm = out["assembled"]["peaks"]
    top = max(asm, key=lambda p: p[1])
    others = [p for p in asm if 20.0 <= p[0] <= 60.0 and p is not top]
    runner_up = max(others, key=lambda p: p[1], default=None)
    out["assembled_top"] = top
    out["assembled_runner_up_20_60"] = runner_up
    out["runner_up_below_top_db"] = None if runner_up is None else round(top[1] - runner_up[1], 2)
    out["assembled_peaks_10_20_hz"] = [p[0] for p in asm if 10.0 <= p[0] <= 20.0]
    out["suspension_peaks_20_60_hz"] = [p[0] for p in out["suspension"]["peaks"] if 20.0 <= p[0] <= 60.0]
    out["two_bearings_peaks_10_20_hz"] = [p[0] for p in out["two_bearings"]["peaks"] if 10.0 <= p[0] <= 20.0]
    out["wire_peaks_10_20_hz"] = [p[0] for p in out["wire"]["peaks"] if 10.0 <= p[0] <= 20.0]
    return out


def main(argv=None) -> int:
    args = parse_study(study_parser(__doc__, "suspension_alone_dofs"), argv)
    t0 = time.perf_counter()
    f = np.arange(5.0, 70.0 + 1e-9, args.df)
    bounce_hz = suspension_modes_hz(None)[0]
    variants = {"calibrated": (None, {})}
    for name in FREEDOMS:
        print(f"{name}: solving its stiffness for a 52 Hz mode of the suspension alone ...", flush=True)
        k = solve_single(name, bounce_hz)
        variants[name] = (freedom(name, k), {"stiffness": k})
    print(f"{' + '.join(PAIR)}: solving for 52 and 57 Hz ...", flush=True)
    k_pair = solve_pair(bounce_hz)
    variants["bracket_yaw_and_lateral"] = (
        chained(freedom(PAIR[0], k_pair[0]), freedom(PAIR[1], k_pair[1])), {"stiffness": list(k_pair)})
    results = {}
    for name, (edit, extra) in variants.items():
        r = measure(edit, f)
        results[name] = {**r, **extra}
        print(f"  {name} {extra}: suspension alone modes {r['suspension_modes_hz']}, peaks {r['suspension_peaks_20_60_hz']}; "
              f"assembled 10-20 Hz {r['assembled_peaks_10_20_hz']}, top {r['assembled_top']}, "
              f"next in 20-60 Hz {r['assembled_runner_up_20_60']}", flush=True)
    summary = {name: {k: v for k, v in r.items() if k not in CONFIGURATIONS} for name, r in results.items()}
    summary["shock_seal_bounce_hz"] = bounce_hz
    summary["wall_s"] = time.perf_counter() - t0
    write_summary(args.out, summary)
    frfs = {}
    for name, r in results.items():
        for key in CONFIGURATIONS:
            frfs[f"{name}/{key}"] = StoredFRF(r[key]["frf"], provenance=provenance({"variant": name, "configuration": key, "method": "linearised measured FRF"}))
    write_frfs(args.out / "frfs.h5", frfs)
    if args.rerun:
        from rig.viewer import save_frfs

        save_frfs(args.rerun, {name: r[key]["frf"] for name, r in results.items() for key in CONFIGURATIONS})
    for key, title in (("suspension", "suspension alone on the short stinger"), ("assembled", "assembled, short stinger, one bearing")):
        bode_figure(args.out / f"{key}.png", [Curve(f, r[key]["accelerance"], name) for name, r in results.items()],
                    title=f"{title}: hub z per load-cell force", ylabel="accelerance (1/kg)")
    rows = []
    for name, r in results.items():
        k = r.get("stiffness")
        rows.append((f"{name}: suspension alone, peaks 20-60 Hz (Hz)", "45, 52, 57", ", ".join(map(str, r["suspension_peaks_20_60_hz"])) or "none",
                     f"stiffness {_stiffness_text(k)} (N m/rad; N/m for the slide)" if k is not None else "the calibrated twin"))
        rows.append((f"{name}: assembled peaks 10-20 Hz (Hz)", "13.5, 14.7, 16.5", ", ".join(map(str, r["assembled_peaks_10_20_hz"])) or "none", ""))
        rows.append((f"{name}: two bearings, peaks 10-20 Hz (Hz)", "the 10-20 Hz peaks stay", ", ".join(map(str, r["two_bearings_peaks_10_20_hz"])) or "none", ""))
        rows.append((f"{name}: wire, peaks 10-20 Hz (Hz)", "14.7 and 16.5 merge", ", ".join(map(str, r["wire_peaks_10_20_hz"])) or "none", ""))
        rows.append((f"{name}: assembled top peak; next largest in 20-60 Hz (Hz, dB)", "one dominant peak near 45 Hz",
                     f"{r['assembled_top']}; {r['assembled_runner_up_20_60']}",
                     "" if r["runner_up_below_top_db"] is None else f"{r['runner_up_below_top_db']} dB below the top"))
    return finish_study(args.out, "Freedoms for the suspension alone's 52 and 57 Hz peaks", rows,
                        notes="Peaks: `fbs.peaks.find_peaks` (1 dB prominence) on the linearised twin with the added joint(s); "
                              "stiffnesses solved for force-driven modes of the suspension alone at 52 (and 57) Hz. "
                              "Regenerate: `python experiments/suspension_alone_dofs.py`.",
                        wall_s=summary['wall_s'])


if __name__ == "__main__":
    sys.exit(main())

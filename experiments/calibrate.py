"""Calibrate the parameters the seed leaves open against its measured peaks (seed §5.3.1).

Stages, each on the friction-free linearised twin (`rig.linear_frf`):

1. Foam tire, stock and soft: the Maxwell branch of the standard linear solid. Its relaxation
   time is held at ``omega tau = 4`` at the target frequency (the dashpot is nearly locked in
   vibration, so the peak stays clear) and its stiffness is solved so that the tire alone peaks
   at 47.3 Hz (stock, Fig 94) and 39.8 Hz (soft, Fig 110). The static curve (Eq 141) is not
   touched: the press test still follows it.
2. Bearing: the stuck linear bearing's presliding stiffness and an equivalent viscous term,
   solved so that the assembled car (short stinger, one bearing) shows its first vertical mode
   at 9 Hz in the sprung accelerance, heavily damped (damping ratio 0.3, chosen: Fig 77 shows a
   barely visible bump).
3. Report (not yet fitted): the arm and hub peaks against the seed's 13.5 / 14.7 / 16.5 Hz,
   45-48 Hz, and 45 / 52 / 57 Hz for the suspension alone.

    python experiments/calibrate.py [--out DIR] [--dry-run]

Writes the fitted values with their provenance to models/calibration.json (unless --dry-run)
and a report to DIR (default results/calibrate/).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

import rig
import rig.assembly as assembly
from fbs.peaks import find_peaks, peak_frequencies
from rig.press import eq141_force_n, press_test
from rig.report import Curve, bode_figure, default_out_dir, rel_dev, write_report, write_summary

TIRE_TARGETS_HZ = {"stock": 47.3, "soft": 39.8}
OMEGA_TAU = 4.0
FIRST_MODE_HZ = 9.0
FIRST_MODE_ZETA = 0.3
ARM_TARGETS_HZ = (13.5, 14.7, 16.5)


class Calibration:
    """The calibration dictionary that rig.build reads, swapped in while fitting."""

    def __init__(self):
        self.data = assembly.load_calibration()
        self._original = assembly.load_calibration

    def __enter__(self):
        assembly.load_calibration = lambda path=None: self.data
        return self

    def __exit__(self, *exc):
        assembly.load_calibration = self._original

    def changed(self):
        assembly.assembled_statics.cache_clear()


def tire_alone_peak(cal: Calibration, tire: str, f) -> float:
    cal.changed()
    m = rig.build("tire_only", tire=tire, excitation="virtual")
    H = rig.linear_frf(m, inputs=["hub:z"], outputs=["hub:z"], frequency_hz=f, quantity="accelerance")
    peaks = find_peaks(f, H.response("hub:z", "hub:z"))
    return max(peaks, key=lambda p: p.magnitude_db).frequency_hz if peaks else float("nan")


def fit_tire(cal: Calibration, tire: str) -> dict:
    target = TIRE_TARGETS_HZ[tire]
    w = 2 * math.pi * target
    f = np.arange(0.5 * target, 2.0 * target, 0.01)
    entry = cal.data[f"tire_{tire}"]

    def residual(k1):
        entry["maxwell_stiffness_n_per_m"] = k1
        entry["maxwell_damping_n_s_per_m"] = OMEGA_TAU * k1 / w
        return tire_alone_peak(cal, tire, f) - target

    k1 = brentq(residual, 5e3, 5e4, xtol=1.0)
    residual(k1)
    return {"maxwell_stiffness_n_per_m": round(k1, 1), "maxwell_damping_n_s_per_m": round(OMEGA_TAU * k1 / w, 3),
            "peak_hz": tire_alone_peak(cal, tire, f)}


def first_mode(cal: Calibration):
    """(frequency Hz, damping ratio) of the mode with the largest sprung-mass share below 20 Hz."""
    cal.changed()
    m = rig.build("assembled", stinger="short", friction=False)
    ss = rig.linearize(m)
    lam, V = np.linalg.eig(ss.A)
    s = np.log(lam.astype(complex)) / ss.timestep
    bearing = m.jnt_dofadr[assembly._id(m, assembly.mujoco.mjtObj.mjOBJ_JOINT, "bearing")]
    best = None
    for k in range(s.size):
        fk = abs(s[k].imag) / (2 * math.pi)
        if s[k].imag <= 0 or not 1.0 < fk < 20.0:
            continue
        share = abs(V[bearing, k]) / np.linalg.norm(V[: m.nv, k])
        if best is None or share > best[0]:
            best = (share, abs(s[k]) / (2 * math.pi), -s[k].real / abs(s[k]))
    return best[1], best[2]


def fit_bearing(cal: Calibration) -> dict:
    b = cal.data["bearing"]
    m_s = 1.257

    def set_k(k):
        b["presliding_stiffness_n_per_m"] = k
        b["presliding_damping_n_s_per_m"] = 2 * FIRST_MODE_ZETA * math.sqrt(k * m_s)

    def residual(k):
        set_k(k)
        return first_mode(cal)[0] - FIRST_MODE_HZ

    k = brentq(residual, 500.0, 8e3, xtol=1.0)
    set_k(k)
    f_hz, zeta = first_mode(cal)
    return {"presliding_stiffness_n_per_m": round(k, 1), "presliding_damping_n_s_per_m": round(b["presliding_damping_n_s_per_m"], 3),
            "first_mode_hz": f_hz, "first_mode_damping_ratio": zeta}


def peaks_report(cal: Calibration, out: Path) -> dict:
    cal.changed()
    f = np.arange(1.0, 60.0, 0.02)
    res = {}
    curves = []
    for label, kw in (("short stinger, 1 bearing", dict(stinger="short")), ("short stinger, 2 bearings", dict(stinger="short", bearings=2)),
                      ("wire", dict(excitation="wire"))):
        m = rig.build("assembled", friction=False, **kw)
        H = rig.linear_frf(m, inputs=["hub:z"], outputs=["hub:z", "sprung:z"], frequency_hz=f, quantity="accelerance")
        res[label] = {"hub_peaks_hz": peak_frequencies(f, H.response("hub:z", "hub:z")),
                      "sprung_peaks_hz": peak_frequencies(f, H.response("sprung:z", "hub:z"))}
        curves.append(Curve(f, H.response("hub:z", "hub:z"), f"assembled, {label}"))
    m = rig.build("suspension_only", stinger="short", friction=False)
    H = rig.linear_frf(m, inputs=["hub:z"], outputs=["hub:z"], frequency_hz=f, quantity="accelerance")
    res["suspension alone on the stinger"] = {"hub_peaks_hz": peak_frequencies(f, H.response("hub:z", "hub:z"))}
    curves.append(Curve(f, H.response("hub:z", "hub:z"), "suspension alone (stinger)", "--"))
    bode_figure(out / "calibrated_hub_accelerance.png", curves, title="Linearised hub accelerance after calibration",
                ylabel="accelerance (1/kg)")
    return res


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=default_out_dir("calibrate"))
    parser.add_argument("--dry-run", action="store_true", help="do not rewrite models/calibration.json")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    summary: dict = {}
    with Calibration() as cal:
        for tire in ("stock", "soft"):
            print(f"stage 1: {tire} tire Maxwell branch ...", flush=True)
            fit = fit_tire(cal, tire)
            summary[f"tire_{tire}"] = fit
            cal.data["provenance"][f"tire_{tire}"] = (
                f"experiments/calibrate.py stage 1: Maxwell branch with omega tau = {OMEGA_TAU} at "
                f"{TIRE_TARGETS_HZ[tire]} Hz, stiffness solved for the tire-alone peak (seed Fig "
                f"{'94' if tire == 'stock' else '110'}); tread stiffness nominal"
            )
        print("stage 2: bearing presliding stiffness ...", flush=True)
        summary["bearing"] = fit_bearing(cal)
        cal.data["provenance"]["bearing"] = (
            f"experiments/calibrate.py stage 2: first vertical mode at {FIRST_MODE_HZ} Hz with damping "
            f"ratio {FIRST_MODE_ZETA} (seed Figs 76-78), short stinger, one bearing; two bearings scale "
            "both terms by 0.057 / 0.013"
        )
        print("stage 3: peaks with the fitted values ...", flush=True)
        summary["peaks"] = peaks_report(cal, args.out)
        force, deflection = press_test("stock")
        summary["press_test_max_rel_error"] = float(np.max(np.abs(force / eq141_force_n(deflection) - 1)))
        if not args.dry_run:
            path = assembly.CALIBRATION_FILE
            path.write_text(json.dumps(cal.data, indent=2) + "\n")
            print(f"wrote {path}")
    write_summary(args.out, summary)
    p = summary["peaks"]["short stinger, 1 bearing"]["hub_peaks_hz"]
    rows = [
        ("stock tire alone peak (Hz)", 47.3, summary["tire_stock"]["peak_hz"], rel_dev(summary["tire_stock"]["peak_hz"], 47.3)),
        ("soft tire alone peak (Hz)", 39.8, summary["tire_soft"]["peak_hz"], rel_dev(summary["tire_soft"]["peak_hz"], 39.8)),
        ("first vertical mode (Hz)", 9.0, summary["bearing"]["first_mode_hz"], rel_dev(summary["bearing"]["first_mode_hz"], 9.0)),
        ("assembled hub peaks, 10-20 Hz (Hz)", "13.5, 14.7, 16.5", [x for x in p if 10 <= x <= 20] or "none", "not yet fitted"),
        ("assembled dominant peak (Hz)", "~45-48", [x for x in p if x > 30] or "none", "not yet fitted"),
        ("suspension alone peaks (Hz)", "45, 52, 57", summary["peaks"]["suspension alone on the stinger"]["hub_peaks_hz"], "not yet fitted"),
        ("press test max relative error", "< 3 %", f"{100 * summary['press_test_max_rel_error']:.2f} %", ""),
    ]
    write_report(args.out, "Calibration against the seed's measured peaks", rows)
    print(f"done in {time.perf_counter() - t0:.0f} s")
    print(json.dumps(summary, indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())

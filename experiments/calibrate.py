"""Calibrate the parameters the seed leaves open against its measured peaks (seed §5.3.1).

Everything is fitted on the friction-free linearised twin, through what the rig measures
(response per load-cell force, `rig.linear.measured_frf`), with the short stinger and one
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

    python experiments/calibrate.py [--out DIR] [--dry-run] [--report-only] [--max-evaluations N]
                                    [--start-from DIR/vertical_fit_best.json] [--tires-only | --arm-legs-only]

Stage 2 writes its best point so far to DIR/vertical_fit_best.json at every improvement; after
an interrupt, ``--start-from`` that file picks up from there.

Writes the fitted values with their provenance to models/calibration.json (unless --dry-run)
and a report to DIR (default results/calibrate/).
"""

from __future__ import annotations

import argparse
import json
import math
from itertools import combinations
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
from scipy.optimize import brentq, minimize

import rig
import rig.assembly as assembly
from fbs.peaks import find_peaks, highest_peak, peak_frequencies
from rig.checks import first_vertical_mode, linear_modes
from rig.linear import measured_frf
from rig.press import eq141_force_n, press_test
from rig.report import Curve, bode_figure, default_out_dir, rel_dev, write_report, write_summary

TIRE_TARGETS_HZ = {"stock": 47.3, "soft": 39.8}
#: The soft tire's static curve and tread are the stock's times (39.8 / 47.3)^2 (tire_soft.xml).
SOFT_TIRE_FACTOR = (TIRE_TARGETS_HZ["soft"] / TIRE_TARGETS_HZ["stock"]) ** 2
FIRST_MODE_HZ = 9.0
#: The first vertical mode must also show as a hump of the FRF (seed Figs 76-78: heavily damped
#: but visible, with a slight phase shift): a peak of at least 1 dB prominence in this band (Hz).
FIRST_PEAK_BAND_HZ = (7.0, 11.0)
DOMINANT_PEAK_HZ = 46.5
DOMINANCE_DB = 10.0
SUSPENSION_PEAKS_HZ = (45.0, 52.0, 57.0)
ARM_TARGETS_HZ = (13.5, 14.7, 16.5)
#: Frequency axis of every fit (Hz).
FIT_AXIS_HZ = np.arange(1.0, 70.0, 0.05)

#: Stage 2's parameters: name -> (path in calibration.json).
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
#: Weight of the first vertical mode in stage 2's cost: a target like the others. (It was 0.1
#: while the twin's 0.41 kg wheel could not put the first mode near 9 Hz and the dominant peak
#: near 45 Hz at once; with most of the unsprung mass in the wheel, models/mjcf/corner.xml, it can.)
FIRST_MODE_WEIGHT = 1.0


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
        assembly.assembled_statics.cache_clear()  # statics cached under the swapped values

    def changed(self):
        assembly.assembled_statics.cache_clear()

    def get(self, path):
        d = self.data
        for k in path:
            d = d[k]
        return d

    def set(self, path, value):
        d = self.data
        for k in path[:-1]:
            d = d[k]
        d[path[-1]] = float(value)


# ----------------------------------------------------------------------------- stage 1: tire
def tire_alone_peak(cal: Calibration, tire: str, f) -> float:
    """Peak (Hz) of the wire-preloaded tire alone, response per load-cell force (Fig 94)."""
    cal.changed()
    m = rig.build("tire_only", tire=tire)
    H = measured_frf(m, outputs=["hub:z"], frequency_hz=f)
    peak = highest_peak(f, H.response("hub:z", "loadcell"))
    return peak.frequency_hz if peak else float("nan")


def _set_maxwell(cal: Calibration, tire: str, k1: float, omega_tau: float) -> None:
    entry = cal.data[f"tire_{tire}"]
    entry["maxwell_stiffness_n_per_m"] = float(k1)
    entry["maxwell_damping_n_s_per_m"] = float(omega_tau * k1 / (2 * math.pi * TIRE_TARGETS_HZ[tire]))
    entry["omega_tau_at_peak"] = float(omega_tau)


def fit_tire(cal: Calibration, tire: str, omega_tau: float) -> dict:
    target = TIRE_TARGETS_HZ[tire]
    f = np.arange(0.5 * target, 2.0 * target, 0.01)

    def residual(k1):
        _set_maxwell(cal, tire, k1, omega_tau)
        return tire_alone_peak(cal, tire, f) - target

    start = closed_form_maxwell(tire, omega_tau, tire_tangent(cal, tire), assembly.WHEEL_ASSEMBLY_MASS_KG)
    k1 = brentq(residual, 0.6 * start, 1.6 * start, xtol=1.0)
    _set_maxwell(cal, tire, k1, omega_tau)
    return {"maxwell_stiffness_n_per_m": round(k1, 1), "omega_tau_at_peak": omega_tau,
            "maxwell_damping_n_s_per_m": round(cal.data[f"tire_{tire}"]["maxwell_damping_n_s_per_m"], 3),
            "peak_hz": tire_alone_peak(cal, tire, f)}


def closed_form_maxwell(tire: str, omega_tau: float, tangent_n_per_m: float, mass_kg: float) -> float:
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
    cal.changed()
    m = rig.build("tire_only", tire=tire, excitation="virtual")
    d = assembly.settled_data(m)
    mujoco.mj_forward(m, d)
    k = 0.0
    for t in assembly._tendon_ids(m, "tire/static_"):
        if d.ten_length[t] < m.tendon_lengthspring[t, 0]:
            k += m.tendon_stiffness[t]
    return float(k)


# ----------------------------------------------------------------------------- stage 2: corner
def reference_friction(cal: Calibration) -> float:
    """Bearing friction force (N) of the assembled car on one bearing, short stinger: the state
    the presliding terms are fitted in (`rig.assembly.stick` scales them with friction force)."""
    cal.changed()
    m = rig.build("assembled", stinger="short")
    return float(m.dof_frictionloss[m.jnt_dofadr[assembly._id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")]])



def hub_response(cal: Calibration, config: str, **options) -> np.ndarray:
    cal.changed()
    m = rig.build(config, friction=False, **options)
    return m, measured_frf(m, outputs=["hub:z"], frequency_hz=FIT_AXIS_HZ).response("hub:z", "loadcell")


def evaluate(cal: Calibration) -> dict:
    f = FIT_AXIS_HZ
    m, H = hub_response(cal, "assembled", stinger="short")
    _, S = hub_response(cal, "suspension_only", support="stinger", stinger="short")
    asm = [(p.frequency_hz, p.magnitude_db) for p in find_peaks(f, H)]
    return {
        "assembled_peaks": asm,
        "level_15_hz_db": float(20 * np.log10(abs(H[np.argmin(abs(f - 15.0))]))),
        "suspension_peaks": [(p.frequency_hz, p.magnitude_db) for p in find_peaks(f, S)],
        "modes": linear_modes(m),
    }


def _match(peaks, targets, lo, hi) -> float:
    """Squared relative misses of ``targets`` by the peaks in [lo, hi], each peak serving one
    target (ascending order kept); a target left without a peak costs 0.3**2."""
    found = sorted(x for x, _ in peaks if lo <= x <= hi)
    targets = sorted(targets)
    if len(found) >= len(targets):  # the best ordered choice of len(targets) peaks
        return min(sum((x / t - 1) ** 2 for x, t in zip(c, targets)) for c in combinations(found, len(targets)))
    best = min(sum((x / t - 1) ** 2 for x, t in zip(found, c)) for c in combinations(targets, len(found))) if found else 0.0
    return best + (len(targets) - len(found)) * 0.3**2


def vertical_cost(r: dict) -> float:
    top = max(r["assembled_peaks"], key=lambda q: q[1], default=None)
    if top is None or top[0] < 30.0:
        e = 0.09 + 1.0
    else:
        e = (top[0] / DOMINANT_PEAK_HZ - 1) ** 2 + 0.01 * max(0.0, DOMINANCE_DB - (top[1] - r["level_15_hz_db"])) ** 2
    e += _match(r["suspension_peaks"], SUSPENSION_PEAKS_HZ, 30.0, 60.0)
    e += _match(r["assembled_peaks"], ARM_TARGETS_HZ, 10.0, 20.0)
    f1, _, _ = first_vertical_mode(r["modes"])
    e += FIRST_MODE_WEIGHT * _match(r["assembled_peaks"], (FIRST_MODE_HZ,), *FIRST_PEAK_BAND_HZ)
    return e + FIRST_MODE_WEIGHT * (f1 / FIRST_MODE_HZ - 1) ** 2


def fit_vertical(cal: Calibration, max_evaluations: int, best_file: Path | None = None, start: dict | None = None) -> dict:
    """Stage 2's Nelder-Mead. Every improvement is written to ``best_file`` at once (so an
    interrupted fit loses nothing); ``start`` (a file written that way) is the starting point."""
    tangent = tire_tangent(cal, "stock")
    mass = assembly.WHEEL_ASSEMBLY_MASS_KG
    names = list(VERTICAL_KNOBS)
    best = {"cost": math.inf}

    def apply(z):
        for name, v in zip(names, np.exp(z)):
            cal.set(VERTICAL_KNOBS[name], v)
        ot = cal.data["tire_stock"]["omega_tau_at_peak"]
        _set_maxwell(cal, "stock", closed_form_maxwell("stock", ot, tangent, mass), ot)

    def cost(z):
        apply(z)
        try:
            c = vertical_cost(evaluate(cal))
        except (RuntimeError, ValueError) as exc:  # a parameter set that does not settle
            print(f"  rejected: {exc}", flush=True)
            return 10.0
        if c < best["cost"]:
            best.update(cost=c, z=z.copy())
            print(f"  cost {c:.4f}: " + ", ".join(f"{n} {v:.4g}" for n, v in zip(names, np.exp(z))), flush=True)
            if best_file is not None:
                tmp = best_file.with_suffix(".tmp")
                tmp.write_text(json.dumps({"cost": c, "values": dict(zip(names, map(float, np.exp(z))))}, indent=2) + "\n")
                tmp.replace(best_file)
        return c

    if start is not None:
        unknown = set(start["values"]) - set(names)
        if unknown:
            raise SystemExit(f"--start-from: unknown parameters {sorted(unknown)}; stage 2 fits {names}")
        for name, v in start["values"].items():
            cal.set(VERTICAL_KNOBS[name], v)
    z0 = np.log([cal.get(VERTICAL_KNOBS[n]) for n in names])
    minimize(cost, z0, method="Nelder-Mead", options=dict(maxfev=max_evaluations, xatol=1e-3, fatol=1e-6))
    apply(best["z"])
    return {n: float(v) for n, v in zip(names, np.exp(best["z"]))} | {"cost": best["cost"]}


# ----------------------------------------------------------------------------- stage 2b: arm legs
ARM_LEG_KNOBS = {"lca_leg": ("arm_joints", "lca_leg_bend", "stiffness_n_m_per_rad"),
                 "uca_leg": ("arm_joints", "uca_leg_bend", "stiffness_n_m_per_rad")}
SUSPENSION_BAND_HZ = (25.0, 65.0)


def suspension_alone_peaks(cal: Calibration) -> list[tuple[float, float]]:
    """(Hz, dB) peaks of the suspension alone on the short stinger, hub z per load-cell force."""
    _, S = hub_response(cal, "suspension_only", support="stinger", stinger="short")
    return [(p.frequency_hz, p.magnitude_db) for p in find_peaks(FIT_AXIS_HZ, S)]


def fit_arm_legs(cal: Calibration, max_evaluations: int = 60) -> dict:
    """Stage 2b: the legs' bending stiffnesses for the suspension alone's 45, 52 and 57 Hz."""
    names = list(ARM_LEG_KNOBS)

    def apply(z):
        for name, v in zip(names, np.exp(z)):
            cal.set(ARM_LEG_KNOBS[name], v)

    def cost(z):
        apply(z)
        return _match(suspension_alone_peaks(cal), SUSPENSION_PEAKS_HZ, *SUSPENSION_BAND_HZ)

    z0 = np.log([cal.get(ARM_LEG_KNOBS[n]) for n in names])
    # Nelder-Mead evaluates the start first and returns the best point it evaluated, so the
    # result is never worse than the start.
    r = minimize(cost, z0, method="Nelder-Mead", options=dict(maxfev=max_evaluations, xatol=1e-3, fatol=1e-7))
    apply(r.x)  # the calibration left at the best point (the last evaluation may be another)
    return {n: float(v) for n, v in zip(names, np.exp(r.x))} | {"cost": float(r.fun)}


# ----------------------------------------------------------------------------- report
def peaks_report(cal: Calibration, out: Path) -> dict:
    f = FIT_AXIS_HZ
    res = {}
    curves = []
    for label, config, kw in (
        ("short stinger, 1 bearing", "assembled", dict(stinger="short")),
        ("short stinger, 2 bearings", "assembled", dict(stinger="short", bearings=2)),
        ("wire", "assembled", dict(excitation="wire")),
        ("suspension alone on the stinger", "suspension_only", dict(support="stinger", stinger="short")),
    ):
        m, H = hub_response(cal, config, **kw)
        f1, z1, _ = first_vertical_mode(linear_modes(m))
        res[label] = {"hub_peaks_hz": peak_frequencies(f, H), "first_vertical_mode_hz": f1, "first_vertical_damping_ratio": z1,
                      "modes_hz": [round(q[0], 2) for q in linear_modes(m)]}
        curves.append(Curve(f, H, label, "--" if config == "suspension_only" else "-"))
    bode_figure(out / "calibrated_hub_accelerance.png", curves, title="Linearised hub accelerance per load-cell force after calibration",
                ylabel="accelerance (1/kg)")
    return res


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=default_out_dir("calibrate"))
    parser.add_argument("--dry-run", action="store_true", help="do not rewrite models/calibration.json")
    parser.add_argument("--report-only", action="store_true", help="fit nothing: report the current calibration")
    parser.add_argument("--max-evaluations", type=int, default=250, help="stage 2 budget (about 3 s each)")
    parser.add_argument("--tires-only", action="store_true", help="refit stage 1 (the tires) only, keeping stage 2's values")
    parser.add_argument("--arm-legs-only", action="store_true", help="refit stage 2b (the arms' legs) only, keeping the rest")
    parser.add_argument("--start-from", type=Path, help="start stage 2 from a vertical_fit_best.json of an earlier (interrupted) run")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    summary: dict = {}
    with Calibration() as cal:
        if not args.report_only:
            cal.data["bearing"]["reference_friction_n"] = reference_friction(cal)
        if not (args.report_only or args.tires_only or args.arm_legs_only):
            print("stage 2: corner, vertical targets ...", flush=True)
            start = json.loads(args.start_from.read_text()) if args.start_from else None
            summary["vertical_fit"] = fit_vertical(cal, args.max_evaluations, args.out / "vertical_fit_best.json", start)
            cal.data["provenance"]["shock_seal"] = cal.data["provenance"]["bearing"] = (
                "experiments/calibrate.py stage 2: Nelder-Mead on the linearised twin against the dominant assembled peak "
                f"({DOMINANT_PEAK_HZ} Hz), the assembled peaks {ARM_TARGETS_HZ} Hz, the suspension-alone peaks "
                f"{SUSPENSION_PEAKS_HZ} Hz and the first vertical mode ({FIRST_MODE_HZ} Hz, as a mode and as a peak, "
                f"weight {FIRST_MODE_WEIGHT}); two bearings scale the bearing terms by 0.057 / 0.013; the single bearing's "
                "tilt stiffness from the same fit, its damping chosen (a hand search of the 10-20 Hz peaks)"
            )
            cal.data["provenance"]["corner"] = (
                "plastic RC ball joint (chosen); tie rod: experiments/calibrate.py stage 2 (the steering compliance of the "
                "toe link and servo saver, fitted with the other stage 2 parameters)")
            cal.data["provenance"]["arm_joints"] = (
                "lca_bend, lca_bend_inplane, uca_bend_inplane and lca_twist stiffness: experiments/calibrate.py stage 2; damping chosen")
            cal.data["provenance"]["bracket_mount"] = (
                "pitch stiffness: experiments/calibrate.py stage 2, its damping from a hand search of the 10-20 Hz peaks")
        if not (args.report_only or args.tires_only):
            print("stage 2b: the arms' legs ...", flush=True)
            summary["arm_legs_fit"] = fit_arm_legs(cal)
            cal.data["provenance"]["arm_legs"] = (
                "lca_leg_bend and uca_leg_bend stiffness: experiments/calibrate.py stage 2b, Nelder-Mead on the suspension "
                f"alone's hub z peaks against {SUSPENSION_PEAKS_HZ} Hz (Fig 98); their damping chosen (0.001 N m s/rad)")
        if not (args.report_only or args.arm_legs_only):
            # The soft foam's tread is the stock's scaled like its static curve (tire_soft.xml).
            cal.data["tire_soft"]["tread_x_stiffness_n_per_m"] = SOFT_TIRE_FACTOR * cal.data["tire_stock"]["tread_x_stiffness_n_per_m"]
            omega_tau = cal.data["tire_stock"]["omega_tau_at_peak"]
            for tire in ("stock", "soft"):
                print(f"stage 1: {tire} tire Maxwell branch ...", flush=True)
                summary[f"tire_{tire}"] = fit_tire(cal, tire, omega_tau)
                cal.data["provenance"][f"tire_{tire}"] = (
                    f"experiments/calibrate.py stage 1: Maxwell branch with omega tau = {omega_tau:.4g} at "
                    f"{TIRE_TARGETS_HZ[tire]} Hz (stage 2), stiffness solved for the wire-preloaded tire-alone peak (seed Fig "
                    f"{'94' if tire == 'stock' else '110'}); "
                    + ("fore-aft tread stiffness from stage 2, lateral nominal" if tire == "stock"
                       else f"fore-aft tread stiffness {SOFT_TIRE_FACTOR:.3f} x the stock's, lateral nominal")
                )
        else:
            for tire in ("stock", "soft"):
                target = TIRE_TARGETS_HZ[tire]
                summary[f"tire_{tire}"] = {"peak_hz": tire_alone_peak(cal, tire, np.arange(0.5 * target, 2.0 * target, 0.01))}
        print("stage 3: report ...", flush=True)
        cal.changed()
        result = evaluate(cal)
        summary["vertical_cost"] = vertical_cost(result)
        summary["peaks"] = peaks_report(cal, args.out)
        force, deflection = press_test("stock")
        summary["press_test_max_rel_error"] = float(np.max(np.abs(force / eq141_force_n(deflection) - 1)))
        if not (args.dry_run or args.report_only):
            assembly.CALIBRATION_FILE.write_text(json.dumps(cal.data, indent=2) + "\n")
            print(f"wrote {assembly.CALIBRATION_FILE}")
    write_summary(args.out, summary)
    one = summary["peaks"]["short stinger, 1 bearing"]
    two = summary["peaks"]["short stinger, 2 bearings"]
    susp = summary["peaks"]["suspension alone on the stinger"]["hub_peaks_hz"]
    top = max(result["assembled_peaks"], key=lambda q: q[1], default=(float("nan"), 0.0))
    arm = [x for x in one["hub_peaks_hz"] if 10 <= x <= 20]
    rows = [
        ("stock tire alone peak (Hz)", 47.3, summary["tire_stock"]["peak_hz"], rel_dev(summary["tire_stock"]["peak_hz"], 47.3)),
        ("soft tire alone peak (Hz)", 39.8, summary["tire_soft"]["peak_hz"], rel_dev(summary["tire_soft"]["peak_hz"], 39.8)),
        ("first vertical mode, 1 bearing (Hz)", FIRST_MODE_HZ, round(one["first_vertical_mode_hz"], 2), rel_dev(one["first_vertical_mode_hz"], FIRST_MODE_HZ)),
        ("its damping ratio", "heavily damped", round(one["first_vertical_damping_ratio"], 3), ""),
        ("its peak, 7-11 Hz (Hz)", "near 9 (a hump, Figs 76-78)", [x for x in one["hub_peaks_hz"] if FIRST_PEAK_BAND_HZ[0] <= x <= FIRST_PEAK_BAND_HZ[1]] or "none", ""),
        ("first vertical mode, 2 bearings (Hz)", "vanishes", round(two["first_vertical_mode_hz"], 2),
         f"damping ratio {two['first_vertical_damping_ratio']:.3f}"),
        ("dominant assembled peak (Hz)", "near 45", round(top[0], 2), f"{top[1] - result['level_15_hz_db']:.1f} dB above the 15 Hz level"),
        ("assembled peaks, 10-20 Hz (Hz)", ", ".join(map(str, ARM_TARGETS_HZ)), arm or "none", ""),
        ("suspension alone peaks, 30-60 Hz (Hz)", ", ".join(map(str, SUSPENSION_PEAKS_HZ)), [x for x in susp if 30 <= x <= 60] or "none", ""),
        ("assembled modes below 70 Hz (Hz)", "", one["modes_hz"], "eigenvalues of the linearised twin"),
        ("press test max relative error", "< 3 %", f"{100 * summary['press_test_max_rel_error']:.2f} %", ""),
    ]
    write_report(args.out, "Calibration against the seed's measured peaks", rows)
    print(f"done in {time.perf_counter() - t0:.0f} s")
    print(json.dumps(summary, indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())

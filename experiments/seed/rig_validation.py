"""Seed §5.3.1 on the virtual rig: the bare rig, the assembled car with each exciter and one or
two bearings, the tire alone (stock and soft), the suspension alone, and the arm accelerometer
phase tests (Figs 87-92).

Every FRF is what the rig measures, response per load-cell force. By default (``--measure
shaker``, `rig.study.measure`) it is measured: a stepped sine through the stinger or wire on the
frictional rig, with sensor noise; the study then runs again on the friction-free twin
linearised about the settled state (`rig.measure.linear.measured_frf`; the stuck bearing and
shock seal are their presliding elements there, models/README.md), and the report shows seed,
measured and linear side by side. Modal quantities (the first vertical mode and its damping)
are the twin's in both columns. Peaks come from `fbs.peaks.find_peaks` (>= 1 dB prominence),
everywhere. The first vertical mode is also measured at three levels (0.2 and 2 N and the stated level, `LEVELS_N`)
with one and two bearings, 3-25 Hz: the sprung mass's hump and the damping of its
mode by a modal fit (`rig.identification`), and the dominant peak's damping the same way.

    python experiments/seed/rig_validation.py [--out DIR] [--rerun FILE.rrd] [--df HZ] [--measure shaker|linear]
        [--level N] [--no-noise] [--dissipation stand_in|physical]

Writes DIR/frfs.h5, DIR/summary.json, DIR/report.md and seed-style figures (default DIR:
results/rig_validation/).
"""

from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np

from fbs.peaks import peak_frequencies
from rig.checks import first_vertical_mode, linear_modes
from rig.energy import mode_energies
from rig.identification import identify_modes
from rig.io.store import write_frfs
from rig.model.build import settled_data
from rig.seed import (
    ARM_PEAKS_HZ,
    DOMINANT_PEAK_HZ,
    FIRST_VERTICAL_HZ,
    STIFF_SPRING_N_PER_M,
    SUSPENSION_ALONE_PEAKS_HZ,
    TIRE_ALONE_HZ,
)
from rig.study.analysis import ARM_POINTS, PHASE_PAIRS, phase_summary
from rig.study.cli import finish_study, parse_study, run_study, study_parser
from rig.study.measure import (
    STATED_LEVEL_N,
    Bench,
    add_measure_arguments,
    coherence_row,
    measurement_note,
    run_methods,
    stored_runs,
)
from rig.study.report import (
    MEASURED_HEADER,
    Curve,
    MeasuredTable,
    bode_figure,
    or_none,
    phase_figure,
    rounded,
    seed_marks,
    write_summary,
)

#: name -> (configuration, options, response points): the runs of §5.3.1.
RUNS = {
    "bare": ("bare", dict(stinger="long"), ("plate:z",)),
    "assembled_long_stinger": ("assembled", dict(stinger="long"), ("hub:z", "sprung:z")),
    "assembled_short_stinger": (
        "assembled",
        dict(stinger="short"),
        ("hub:z", "sprung:z") + tuple(f"{p}:{a}" for p in ARM_POINTS for a in "xz"),
    ),
    "assembled_plastic_stinger": ("assembled", dict(stinger="plastic"), ("hub:z", "sprung:z")),
    "assembled_wire": ("assembled", dict(excitation="wire"), ("hub:z", "sprung:z")),
    "assembled_two_bearings": (
        "assembled",
        dict(stinger="short", bearings=2),
        ("hub:z", "sprung:z"),
    ),
    "assembled_stiff_spring": (
        "assembled",
        dict(stinger="short", spring_rate_n_per_m=STIFF_SPRING_N_PER_M),
        ("hub:z", "sprung:z"),
    ),
    "tire_alone_stock": ("tire_only", dict(tire="stock"), ("hub:z",)),
    "tire_alone_soft": ("tire_only", dict(tire="soft"), ("hub:z",)),
    "suspension_alone": (
        "suspension_only",
        dict(support="stinger", stinger="short"),
        ("hub:z", "sprung:z"),
    ),
}
SEED = {
    "bare_rig_flatness_db": "flat (Fig 74)",
    "first_vertical_peak_hz": FIRST_VERTICAL_HZ,
    "arm_peaks_hz": list(ARM_PEAKS_HZ),
    "arm_peaks_wire_hz": "14.7 and 16.5 merge",
    "tire_alone_peak_hz": TIRE_ALONE_HZ["stock"],
    "soft_tire_alone_peak_hz": TIRE_ALONE_HZ["soft"],
    "suspension_alone_peaks_hz": list(SUSPENSION_ALONE_PEAKS_HZ),
}


def run_all(bench: Bench, frequency_hz: np.ndarray) -> dict:
    """Every run of `RUNS`: name -> (accelerance per load-cell force, the friction-free twin, options)."""
    frfs = {}
    for name, (config, options, outputs) in RUNS.items():
        m = bench.measurement.build(config, **options)
        frf = bench.shaker(name, m, frequency_hz, outputs, quantity="accelerance")
        twin_options = dict(options) if config == "tire_only" else dict(options, friction=False)
        # Measured linearly, the tested model is the twin already.
        twin = (
            m
            if bench.measurement.method == "linear"
            else bench.measurement.build(config, **twin_options)
        )
        frfs[name] = (frf, twin, twin_options)
    return frfs


def vertical_mode_of(m) -> tuple[float, float]:
    """(natural frequency Hz, damping ratio) of the first vertical mode of ``m`` (`rig.checks`)."""
    f1, z1, _ = first_vertical_mode(linear_modes(m))
    return f1, z1


def arm_modes(m) -> list[dict]:
    """The modes of what the rig measures (`rig.energy.mode_energies`, driven) of the twin ``m``
    in the 10-20 Hz band: each with its damping ratio, the share of its strain energy in the
    corner's own compliance against the rig's and the tire's (`rig.energy.SIDES`), the arms'
    flexing alone, and the three parts that hold most of it."""
    out = []
    for q in mode_energies(m, settled_data(m), f_min_hz=10.0, f_max_hz=20.0, driven=True):
        sides = q.strain_by_side()
        out.append(
            {
                "frequency_hz": round(q.frequency_hz, 3),
                "damping_ratio": round(q.damping_ratio, 4),
                "corner_strain_energy_share": round(sides["corner"], 4),
                "rig_strain_energy_share": round(sides["rig"], 4),
                "tire_strain_energy_share": round(sides["tire"], 4),
                "arms_strain_energy_share": round(q.strain("arms"), 4),
                "largest_parts": {k: round(v, 3) for k, v in list(q.strain_by_part.items())[:3]},
            }
        )
    return out


#: The load-cell force levels (N) of the first vertical mode by level: a gentle test, the
#: tenfold one the level change compares it with (`LEVEL_CHANGE_N`), and the level the physical
#: dissipation is fitted at (`rig.study.measure.STATED_LEVEL_N`).
LEVELS_N = (0.2, 2.0, STATED_LEVEL_N)
#: The two levels (N) whose FRFs the level change compares in 6-12 Hz.
LEVEL_CHANGE_N = (0.2, 2.0)
#: Where the first vertical mode is sought (Hz), and the dominant peak.
FIRST_MODE_BAND_HZ = (5.0, 13.0)
DOMINANT_BAND_HZ = (35.0, 60.0)
#: The lines of the tests by level (Hz): wider than the first mode's band, which a modal fit
#: of a heavily damped mode needs on both sides.
BY_LEVEL_LINES_HZ = (3.0, 25.0)


def _first_vertical_of(frf, f) -> dict:
    """The first vertical hump of a car's FRF: the sprung mass's largest response in
    `FIRST_MODE_BAND_HZ`, and the damping ratio of the mode that moves the sprung mass most
    there (`rig.identification.identify_modes`; None if none is stable)."""
    sprung = frf.response("sprung:z", frf.inputs[0])
    band = (f >= FIRST_MODE_BAND_HZ[0]) & (f <= FIRST_MODE_BAND_HZ[1])
    peak = float(f[band][np.argmax(np.abs(sprung[band]))])
    fit = identify_modes(frf, *FIRST_MODE_BAND_HZ)
    mode = max(fit.modes, key=lambda q: abs(q.shape["sprung:z"]), default=None)
    return {
        "peak_hz": round(peak, 3),
        "mode_hz": None if mode is None else round(mode.frequency_hz, 3),
        "damping_ratio": None if mode is None else round(mode.damping_ratio, 4),
    }


def by_level(bench: Bench, **options) -> dict:
    """The first vertical mode at each of `LEVELS_N`, with one and with two bearings:
    ``{bearings: {level_n: {"peak_hz", "mode_hz", "damping_ratio"}}}``, and the largest hub and
    sprung dB difference in 6-12 Hz between the `LEVEL_CHANGE_N` levels.
    ``options`` go to the car's build (say ``dissipation="physical"``)."""
    out = {}
    for bearings in (1, 2):
        entries, responses = {}, {}
        for level in LEVELS_N:
            b = Bench(
                dataclasses.replace(bench.measurement, level_n=level),
                checkpoints=bench.checkpoints,
                resume=bench.resume,
            )
            f = b.lines(*BY_LEVEL_LINES_HZ)
            m = b.measurement.build("assembled", stinger="short", bearings=bearings, **options)
            frf = b.shaker(
                f"assembled_{bearings}_bearings_{level:g}_n",
                m,
                f,
                ("hub:z", "sprung:z"),
                quantity="accelerance",
            )
            entries[f"{level:g}"] = _first_vertical_of(frf, f)
            responses[level] = frf
        lo, hi = (responses[level] for level in LEVEL_CHANGE_N)
        f = lo.frequency_hz
        sel = (f >= 6.0) & (f <= 12.0)
        change = {
            o: round(
                float(np.max(np.abs(20 * np.log10(np.abs(hi.H[sel, k, 0] / lo.H[sel, k, 0]))))), 3
            )
            for k, o in enumerate(lo.outputs)
        }
        out["one_bearing" if bearings == 1 else "two_bearings"] = {
            "levels": entries,
            "level_change_6_12_hz_db": change,
        }
    return out


def in_band(peaks, lo, hi):
    return [round(p, 2) for p in peaks if lo <= p <= hi]


def visible(f_mode: float, zeta: float, peaks) -> bool:
    """Whether a mode shows as a peak: a peak within 25 % of it, and damped below 1/sqrt(2)
    (at or above that a single mode has no resonant peak, whatever lies near it)."""
    return bool(zeta < 1 / np.sqrt(2) and any(abs(p / f_mode - 1) < 0.25 for p in peaks))


def evaluate(bench: Bench) -> tuple[dict, dict, np.ndarray]:
    """Every run under ``bench``'s measurement: (summary, runs, lines)."""
    # Measured to 70 Hz, reported over the seed's 0.5-60 Hz: a peak near the seed's upper edge
    # (the car's dominant peak above its arm-bending ripple, the suspension alone's 57 Hz) needs
    # its valley beyond the edge to count as a peak (fbs.peaks: prominence on the whole axis).
    f = bench.lines(0.5, 70.0)
    print(
        f"rig validation ({bench.measurement.method}): {len(RUNS)} runs, 0.5-70 Hz, {f.size} lines",
        flush=True,
    )
    frfs = run_all(bench, f)

    def acc(name, out="hub:z"):
        frf = frfs[name][0]
        return frf.response(out, frf.inputs[0])  # the driven point (hub:z; plate:z on the bare rig)

    band = (f >= 1.0) & (f <= 60.0)
    bare_db = 20 * np.log10(np.abs(acc("bare", "plate:z")[band]))
    short_peaks = peak_frequencies(f, acc("assembled_short_stinger"))
    f1, z1 = vertical_mode_of(frfs["assembled_short_stinger"][1])
    f2, z2 = vertical_mode_of(frfs["assembled_two_bearings"][1])
    two_peaks = peak_frequencies(f, acc("assembled_two_bearings"))
    short = frfs["assembled_short_stinger"][0]
    summary = {
        "bare_rig_flatness_db": float(bare_db.max() - bare_db.min()),
        "first_vertical_peak_hz": f1,
        "first_vertical_damping_ratio": z1,
        "first_vertical_visible_one_bearing": visible(f1, z1, short_peaks),
        "first_vertical_visible_two_bearings": visible(f2, z2, two_peaks),
        "first_vertical_two_bearings_hz": f2,
        "first_vertical_two_bearings_damping_ratio": z2,
        "arm_peaks_hz": in_band(short_peaks, 10, 20),
        "arm_peaks_two_bearings_hz": in_band(two_peaks, 10, 20),
        "arm_peaks_wire_hz": in_band(peak_frequencies(f, acc("assembled_wire")), 10, 20),
        "arm_peaks_long_stinger_hz": in_band(
            peak_frequencies(f, acc("assembled_long_stinger")), 10, 20
        ),
        "arm_peaks_plastic_stinger_hz": in_band(
            peak_frequencies(f, acc("assembled_plastic_stinger")), 10, 20
        ),
        "assembled_peaks_hz": [round(p, 2) for p in in_band(short_peaks, 0.5, 60)],
        "tire_alone_peak_hz": in_band(peak_frequencies(f, acc("tire_alone_stock")), 20, 60),
        "soft_tire_alone_peak_hz": in_band(peak_frequencies(f, acc("tire_alone_soft")), 20, 60),
        "suspension_alone_peaks_hz": in_band(peak_frequencies(f, acc("suspension_alone")), 20, 60),
        # Fig 103: the suspension alone's anti-resonances (peaks of 1 / H) where the car peaks.
        "suspension_alone_antiresonances_10_20_hz": in_band(
            peak_frequencies(f, 1.0 / acc("suspension_alone")), 10, 20
        ),
        "stiff_spring_max_db_change": {
            band: float(
                np.max(
                    np.abs(
                        20
                        * np.log10(
                            np.abs(
                                acc("assembled_stiff_spring")[sel]
                                / acc("assembled_short_stinger")[sel]
                            )
                        )
                    )
                )
            )
            for band, sel in (
                ("5_10_hz", (f >= 5) & (f < 10)),
                ("10_20_hz", (f >= 10) & (f <= 20)),
                ("20_60_hz", (f > 20) & (f <= 60)),
            )
        },
        "arm_phase": phase_summary(short, f),
        "arm_modes": arm_modes(frfs["assembled_short_stinger"][1]),
    }
    levels = by_level(bench)
    summary["first_vertical_by_level"] = levels["one_bearing"]["levels"]
    summary["first_vertical_by_level_two_bearings"] = levels["two_bearings"]["levels"]
    summary["level_change_6_12_hz_db"] = {
        k: v["level_change_6_12_hz_db"] for k, v in levels.items()
    }
    dominant = identify_modes(short, *DOMINANT_BAND_HZ)
    top = max(dominant.modes, key=lambda q: abs(q.shape["hub:z"]), default=None)
    summary["dominant_peak_damping_ratio"] = None if top is None else round(top.damping_ratio, 4)
    summary["dominant_mode_hz"] = None if top is None else round(top.frequency_hz, 3)
    for k in ("tire_alone_peak_hz", "soft_tire_alone_peak_hz"):
        summary[k] = summary[k][0] if len(summary[k]) == 1 else summary[k]

    summary.update(bench.results())
    return summary, frfs, f


def write_figures(out, frfs: dict, f: np.ndarray, what: str) -> None:
    """The seed-style figures of the runs (accelerance per load-cell force)."""

    def acc(name, out="hub:z"):
        frf = frfs[name][0]
        return frf.response(out, frf.inputs[0])

    def fig(name, curves, title, marks=()):
        bode_figure(out / name, curves, title=title, ylabel="accelerance (1/kg)", marks=marks)

    fig(
        "bare_rig.png",
        [Curve(f, acc("bare", "plate:z"), f"bare rig, plate ({what})")],
        "Bare rig, plate z per load-cell force (cf. seed Fig 74: flat)",
    )
    fig(
        "assembled_exciters.png",
        [
            Curve(f, acc(n), n.replace("assembled_", "").replace("_", " "))
            for n in (
                "assembled_long_stinger",
                "assembled_short_stinger",
                "assembled_plastic_stinger",
                "assembled_wire",
            )
        ],
        f"Assembled car, hub z per load-cell force, {what} (cf. Figs 76, 81-84)",
        seed_marks(
            [FIRST_VERTICAL_HZ, *ARM_PEAKS_HZ, DOMINANT_PEAK_HZ], "seed: ~9, arm peaks, ~45"
        ),
    )
    fig(
        "bearings.png",
        [
            Curve(f, acc("assembled_short_stinger"), "one bearing"),
            Curve(f, acc("assembled_two_bearings"), "two bearings", "--"),
        ],
        f"One vs two bearings, hub z, {what} (cf. Figs 85-86)",
        seed_marks(ARM_PEAKS_HZ, "seed arm peaks"),
    )
    fig(
        "tire_alone.png",
        [
            Curve(f, acc("tire_alone_stock"), "stock tire"),
            Curve(f, acc("tire_alone_soft"), "soft tire", "--"),
        ],
        f"Tire alone, wire-preloaded, hub z, {what} (cf. Figs 94, 110)",
        seed_marks([TIRE_ALONE_HZ["stock"], TIRE_ALONE_HZ["soft"]], "seed, stock and soft"),
    )
    fig(
        "suspension_alone.png",
        [
            Curve(f, acc("suspension_alone"), "suspension alone, stinger"),
            Curve(f, acc("assembled_short_stinger"), "assembled", "--"),
        ],
        f"Suspension alone, hub z, {what} (cf. Figs 96-98)",
        seed_marks(SUSPENSION_ALONE_PEAKS_HZ, "seed, suspension alone"),
    )
    phase_figure(
        out / "arm_phase.png",
        frfs["assembled_short_stinger"][0],
        f,
        ARM_POINTS,
        title=f"Arm accelerometers, assembled car, short stinger, {what} (cf. seed Figs 87-92)",
    )


def report_rows(summary: dict, lin: dict, measured: bool) -> list[tuple]:
    """The report's rows: seed, measured, linear twin (`MeasuredTable`)."""
    t = MeasuredTable(summary, lin, measured)
    r2, r3 = rounded(2), rounded(3)

    def db3(d):
        return " / ".join(f"{d[b]:.2f}" for b in ("5_10_hz", "10_20_hz", "20_60_hz"))

    t.add(
        "bare rig flatness 1-60 Hz (dB)", SEED["bare_rig_flatness_db"], "bare_rig_flatness_db", r3
    )
    t.row(
        "first vertical mode, 1 bearing (Hz)",
        SEED["first_vertical_peak_hz"],
        r2(summary["first_vertical_peak_hz"]),
        r2(lin["first_vertical_peak_hz"]),
        "fitted; a mode of the twin (its stuck limit), both columns",
    )
    t.row(
        "  its damping ratio",
        "heavily damped",
        r3(summary["first_vertical_damping_ratio"]),
        r3(lin["first_vertical_damping_ratio"]),
        "",
    )
    t.add("  visible as a peak with 2 bearings", "no", "first_vertical_visible_two_bearings")

    def by_level_cell(key):
        def show(levels):
            return "; ".join(
                f"{lv} N: {e['peak_hz']:.2f} Hz, zeta "
                + ("-" if e["damping_ratio"] is None else f"{e['damping_ratio']:.3f}")
                for lv, e in levels.items()
            )

        return key, show

    for label, key, seed in (
        (
            "first vertical hump by level, 1 bearing",
            "first_vertical_by_level",
            "heavily damped, by friction",
        ),
        (
            "first vertical hump by level, 2 bearings",
            "first_vertical_by_level_two_bearings",
            "gone (Fig 86)",
        ),
    ):
        t.add(label, seed, *by_level_cell(key))
    t.add(
        "level change 6-12 Hz, 0.2 vs 2 N, 1 / 2 bearings (dB)",
        "friction: the level matters",
        "level_change_6_12_hz_db",
        lambda d: " / ".join(
            ", ".join(f"{o} {v:.2f}" for o, v in d[k].items())
            for k in ("one_bearing", "two_bearings")
        ),
    )
    t.add(
        "dominant peak's damping ratio (LSCF)",
        "considerably less damped than the first mode",
        "dominant_peak_damping_ratio",
        lambda z: "-" if z is None else f"{z:.3f}",
    )
    t.add("arm peaks 10-20 Hz, short stinger (Hz)", SEED["arm_peaks_hz"], "arm_peaks_hz", or_none)
    corner = ", ".join(
        f"{q['frequency_hz']:.2f} Hz {100 * q['corner_strain_energy_share']:.0f} %"
        for q in summary["arm_modes"]
    )
    t.row(
        "arm modes 10-20 Hz: strain energy in the corner's own compliance",
        "rotation of the tire and control arms (§5.3.1)",
        corner,
        corner,
        "predicted; modes of the twin, both columns; "
        + "; ".join(
            f"{q['frequency_hz']:.2f} Hz: arms {100 * q['arms_strain_energy_share']:.1f} %, "
            + ", ".join(f"{k} {100 * v:.0f} %" for k, v in q["largest_parts"].items())
            for q in summary["arm_modes"]
        ),
    )
    t.add("arm peaks 10-20 Hz, 2 bearings (Hz)", "stay", "arm_peaks_two_bearings_hz", or_none)
    t.add("arm peaks 10-20 Hz, wire (Hz)", SEED["arm_peaks_wire_hz"], "arm_peaks_wire_hz", or_none)
    arms = ", ".join(f"{p:g}" for p in ARM_PEAKS_HZ)
    seen = f"~{FIRST_VERTICAL_HZ:g}, {arms}, ~{DOMINANT_PEAK_HZ:g}"
    t.add("assembled peaks 0.5-60 Hz (Hz)", seen, "assembled_peaks_hz")
    t.add("stock tire alone (Hz)", SEED["tire_alone_peak_hz"], "tire_alone_peak_hz", r2)
    t.add("soft tire alone (Hz)", SEED["soft_tire_alone_peak_hz"], "soft_tire_alone_peak_hz", r2)
    t.add(
        "suspension alone 20-60 Hz (Hz)",
        SEED["suspension_alone_peaks_hz"],
        "suspension_alone_peaks_hz",
        or_none,
    )
    t.add(
        "suspension alone anti-resonances 10-20 Hz (Hz)",
        "at the car's 10-20 Hz peaks (Fig 103)",
        "suspension_alone_antiresonances_10_20_hz",
        or_none,
        f"car: {', '.join(map(str, summary['arm_peaks_hz']))}",
    )
    t.add(
        f"stiff spring {STIFF_SPRING_N_PER_M:g} N/m: largest hub z change 5-10 / 10-20 / 20-60 Hz (dB)",
        "only in 10-20 Hz (Figs 99-102)",
        "stiff_spring_max_db_change",
        db3,
    )
    for key, (a, b, axis, (lo, hi), seed) in PHASE_PAIRS.items():
        q, ql = summary["arm_phase"][key], lin["arm_phase"][key]
        t.row(
            f"arm phase: {a} vs {b}, {axis}, {lo}-{hi} Hz: median split (deg)",
            seed,
            round(q["median_deg"], 1) if measured else "not run",
            round(ql["median_deg"], 1),
            f"predicted; in phase on {100 * q['share_in_phase']:.0f} % of lines, out of phase on {100 * q['share_out_of_phase']:.0f} %; "
            f"largest {q['largest_deg']:.1f}",
        )
    if measured:
        t.row(*coherence_row(summary))
    return t.rows


def main(argv=None) -> int:
    parser = study_parser(__doc__, "rig_validation", df_hz=None)
    add_measure_arguments(parser, full_interface=False)
    args = parse_study(parser, argv, positive=("level",))
    t0 = time.perf_counter()
    runs, (bench, summary, frfs, f) = run_methods(args, evaluate)
    measured = args.measure == "shaker"
    write_frfs(
        args.out / "frfs.h5",
        stored_runs(
            runs,
            args.measure,
            lambda _, fr, __: (
                (name, frf, {"config": RUNS[name][0], "options": kw})
                for name, (frf, _, kw) in fr.items()
            ),
        ),
    )
    write_summary(args.out, summary)
    write_figures(args.out, frfs, f, "measured" if measured else "linear twin")
    if args.rerun:
        from rig.io.viewer import save_frfs

        save_frfs(args.rerun, {name: frf for name, (frf, _, _) in frfs.items()})
    return finish_study(
        args.out,
        "Rig validation (seed §5.3.1) on the virtual rig",
        report_rows(summary, runs["linear"][1], measured),
        notes=measurement_note(summary["measurement"])
        + " Regenerate: `python experiments/seed/rig_validation.py`.",
        wall_s=time.perf_counter() - t0,
        echo=summary,
        header=MEASURED_HEADER,
    )


if __name__ == "__main__":
    sys.exit(run_study(main))

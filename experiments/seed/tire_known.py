"""Seed §5.3.2.2 on the virtual rig, the flagship study (`make run`): the tire as the known
subsystem. Test the stock and the soft tire alone, decouple the stock tire from the assembled
car to get the suspension, recouple the soft tire, and compare the prediction with the
simulated assembly on the soft tire (Figs 109-114).

Done twice:

* ``vertical``: as the seed, wire excitation at the hub centre, interface = hub z; FRFs are
  what the rig measures (response per load-cell force);
* ``full``: the five DOFs the wheel bearing transmits (hub x, y, z, rx, rz), from the twin's
  virtual hub sensors and ideal hub actuators, the tire alone under the car's static hub
  wrench as a dead load.

By default every FRF is measured (``--measure shaker``, `rig.study.measure`): stepped sines on the
frictional rig, hub z through the wire and load cell with sensor noise, the full interface through
ideal hub actuators one input at a time; the study then runs again on the linearised
friction-free twin (its stuck limit), and the report shows seed, measured and linear side by
side. ``--measure linear`` runs only the linear twin (``--df`` sets its grid). Peaks:
`fbs.peaks.find_peaks` on the hub z accelerance; a recoupled peak is matched to the nearest
simulated one within 15 %.

    python experiments/seed/tire_known.py [--out DIR] [--rerun FILE.rrd] [--df HZ] [--measure shaker|linear]
        [--level N] [--full-df HZ] [--no-noise]
"""

from __future__ import annotations

import sys
import time

import numpy as np

import fbs
import rig
from rig.io.store import write_frfs
from rig.measure.labels import HUB_INTERFACE
from rig.seed import (
    ARM_PEAKS_HZ,
    DOMINANT_PEAK_FIT_HZ,
    DOMINANT_PEAK_HZ,
    SOFT_CAR,
    STOCK_WIRE_CAR_TOP_IMPLIED_HZ,
    TIRE_ALONE_HZ,
)
from rig.study.analysis import (
    MATCH_TOLERANCE,
    accelerance,
    accelerance_peaks,
    hub_z,
    matched_offsets_pct,
    top_peak,
)
from rig.study.cli import finish_study, parse_study, run_study, study_parser
from rig.study.measure import (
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
    rounded,
    seed_marks,
    write_summary,
)


def study(bench: Bench, f_vertical, f_full) -> dict:
    """Both interfaces: every FRF (hub z / hub z receptances and the full-interface blocks),
    measured or linearised as ``bench`` says."""
    res = {}
    build = bench.measurement.build
    # The tires alone at the wire-driven cars' tire loads (their wire pretension included).
    T_stock = bench.hub_z(
        "vertical_tire_stock",
        build("tire_only", tire="stock", preload_n=rig.matched_preload_n("stock")),
        f_vertical,
    )
    T_soft = bench.hub_z(
        "vertical_tire_soft",
        build("tire_only", tire="soft", preload_n=rig.matched_preload_n("soft")),
        f_vertical,
    )
    A_stock = bench.hub_z(
        "vertical_assembled_stock", build("assembled", excitation="wire"), f_vertical
    )
    A_soft = bench.hub_z(
        "vertical_assembled_soft", build("assembled", excitation="wire", tire="soft"), f_vertical
    )
    S = fbs.decouple(A_stock, T_stock, interface=["hub:z"])
    res["vertical"] = {
        "tire_stock": T_stock,
        "tire_soft": T_soft,
        "assembled_stock": A_stock,
        "assembled_soft": A_soft,
        "suspension": S,
        "recoupled_soft": fbs.couple(S, T_soft, interface=["hub:z"]),
    }
    hub = list(HUB_INTERFACE)
    Tf_stock = bench.full_tire_alone("full_tire_stock", f_full, hub, tire="stock")
    Tf_soft = bench.full_tire_alone("full_tire_soft", f_full, hub, tire="soft")
    Af_stock = bench.full(
        "full_assembled_stock", build("assembled", excitation="virtual"), f_full, hub
    )
    Af_soft = bench.full(
        "full_assembled_soft", build("assembled", excitation="virtual", tire="soft"), f_full, hub
    )
    Sf = fbs.decouple(Af_stock, Tf_stock, interface=hub)
    res["full"] = {
        "tire_stock": Tf_stock,
        "tire_soft": Tf_soft,
        "assembled_stock": Af_stock,
        "assembled_soft": Af_soft,
        "suspension": Sf,
        "recoupled_soft": fbs.couple(Sf, Tf_soft, interface=hub).select(
            Af_soft.outputs, Af_soft.inputs
        ),
    }
    return res


def soft_tire_with_stock_tread(bench: Bench, f, suspension) -> dict:
    """The vertical-only recoupling again, with the soft tire given the stock tire's tread
    stiffness (fore-aft and lateral; its vertical foam unchanged), in the tire alone and in the
    simulated car: what is left of the hub z interface's error when the two tires differ only
    in what that interface sees."""
    calib = rig.Calibration.committed()
    scale = calib.value("tire_stock", "tread_x_stiffness_n_per_m") / calib.value(
        "tire_soft", "tread_x_stiffness_n_per_m"
    )
    build = bench.measurement.build
    T = bench.hub_z(
        "tread_tire_soft",
        build("tire_only", tire="soft", preload_n=rig.matched_preload_n("soft"), tread_scale=scale),
        f,
    )
    A = bench.hub_z(
        "tread_assembled_soft",
        build("assembled", excitation="wire", tire="soft", tread_scale=scale),
        f,
    )
    sim, rec = (
        accelerance_peaks(f, hub_z(A)),
        accelerance_peaks(f, hub_z(fbs.couple(suspension, T, interface=["hub:z"]))),
    )
    offsets = matched_offsets_pct(rec, sim)
    return {
        "tread_scale": scale,
        "simulated_peaks_hz": [round(p.frequency_hz, 2) for p in sim],
        "recoupled_peaks_hz": [round(p.frequency_hz, 2) for p in rec],
        "max_peak_offset_pct": max((abs(o) for *_, o in offsets), default=float("nan")),
    }


def evaluate(bench: Bench) -> tuple[dict, dict, np.ndarray, np.ndarray]:
    """Run the study under ``bench``'s measurement: (summary, FRFs by interface, hub z lines,
    full-interface lines)."""
    f = bench.lines(2.0, 70.0)
    f_full = bench.lines(2.0, 70.0, full_interface=True)
    res = study(bench, f, f_full)
    v, full = res["vertical"], res["full"]
    sim_soft, rec_soft = (
        accelerance_peaks(f, hub_z(v["assembled_soft"])),
        accelerance_peaks(f, hub_z(v["recoupled_soft"])),
    )
    sim_full, rec_full = (
        accelerance_peaks(f_full, hub_z(full["assembled_soft"])),
        accelerance_peaks(f_full, hub_z(full["recoupled_soft"])),
    )
    m_v, m_f = matched_offsets_pct(rec_soft, sim_soft), matched_offsets_pct(rec_full, sim_full)
    t_rec, t_sim = top_peak(f, hub_z(v["recoupled_soft"])), top_peak(f, hub_z(v["assembled_soft"]))
    alone = {tire: top_peak(f, hub_z(v[f"tire_{tire}"])).frequency_hz for tire in ("stock", "soft")}
    car_top = {
        "stock": top_peak(f, hub_z(v["assembled_stock"])).frequency_hz,
        "soft": t_sim.frequency_hz,
    }
    summary = {
        "tire_alone_peak_hz": alone["stock"],
        "soft_tire_alone_peak_hz": alone["soft"],
        "stock_car_top_hz": car_top["stock"],
        # What the suspension does to each tire's top: the seed's soft car rises above its tire.
        **{f"{t}_car_top_above_tire_alone_hz": car_top[t] - alone[t] for t in alone},
        "assembled_peaks_10_20_hz": [
            round(p.frequency_hz, 2)
            for p in accelerance_peaks(f, hub_z(v["assembled_stock"]), 10, 20)
        ],
        "recoupled_soft_peaks_hz": [round(p.frequency_hz, 2) for p in rec_soft],
        "simulated_soft_peaks_hz": [round(p.frequency_hz, 2) for p in sim_soft],
        "max_peak_offset_pct": max((abs(o) for *_, o in m_v), default=float("nan")),
        # Over the peaks the seed matched: its wire-driven cars show no first-vertical hump (the
        # first peaks of its Fig 113, 5-25 Hz, are at 13.5 and 14.4 Hz).
        "max_peak_offset_pct_10_60_hz": max(
            (abs(o) for s, _, o in m_v if 10.0 <= s <= 60.0), default=float("nan")
        ),
        "unmatched_simulated_peaks_hz": [
            round(p.frequency_hz, 2) for p in sim_soft if p.frequency_hz not in [s for s, *_ in m_v]
        ],
        "unmatched_recoupled_peaks_hz": [
            round(p.frequency_hz, 2)
            for p in rec_soft
            if min((abs(p.frequency_hz / s.frequency_hz - 1) for s in sim_soft), default=1.0)
            > MATCH_TOLERANCE
        ],
        "max_peak_offset_pct_full_interface": max((abs(o) for *_, o in m_f), default=float("nan")),
        "full_interface_max_rel_error": float(
            np.abs(hub_z(full["recoupled_soft"]) - hub_z(full["assembled_soft"])).max()
            / np.abs(hub_z(full["assembled_soft"])).max()
        ),
        "top_peak_offset_pct": 100 * (t_rec.frequency_hz / t_sim.frequency_hz - 1),
        "top_peak_db_offset": t_rec.magnitude_db - t_sim.magnitude_db,
        "top_peak_simulated_hz": t_sim.frequency_hz,
        "top_peak_simulated_db": t_sim.magnitude_db,
        "soft_tire_with_stock_tread": soft_tire_with_stock_tread(bench, f, v["suspension"]),
    }
    summary.update(bench.results())
    return summary, res, f, f_full


def write_figures(out, res: dict, f, f_full, what: str, linear: tuple | None) -> None:
    """The tires alone, and the soft tire recoupled on each interface, against the seed's
    peaks; ``linear`` (its FRFs and lines) draws the linear twin's stock tire beside a
    measurement."""
    v = res["vertical"]
    curves = [
        Curve(f, accelerance(f, hub_z(v["tire_stock"])), f"stock tire, {what}"),
        Curve(f, accelerance(f, hub_z(v["tire_soft"])), f"soft tire, {what}", "--"),
    ]
    if linear is not None:
        lin_res, f_lin = linear
        curves.append(
            Curve(
                f_lin,
                accelerance(f_lin, hub_z(lin_res["vertical"]["tire_stock"])),
                "stock tire, linear twin",
                ":",
            )
        )
    bode_figure(
        out / "tire_alone.png",
        curves,
        title="Tire alone, wire-preloaded, hub z per hub z force (cf. seed Fig 110)",
        ylabel="accelerance (1/kg)",
        marks=seed_marks([TIRE_ALONE_HZ["stock"], TIRE_ALONE_HZ["soft"]], "seed, stock and soft"),
    )
    for case, title in (
        ("vertical", "hub z interface (as the seed)"),
        ("full", "full hub interface"),
    ):
        fc = f if case == "vertical" else f_full
        bode_figure(
            out / f"recoupled_soft_{case}.png",
            [
                Curve(
                    fc,
                    accelerance(fc, hub_z(res[case]["assembled_soft"])),
                    f"simulated, soft tire ({what})",
                ),
                Curve(
                    fc,
                    accelerance(fc, hub_z(res[case]["recoupled_soft"])),
                    "recoupled, soft tire",
                    "--",
                ),
                Curve(
                    fc,
                    accelerance(fc, hub_z(res[case]["assembled_stock"])),
                    "simulated, stock tire",
                    ":",
                ),
            ],
            title=f"Soft tire recoupled, {title}, hub z (cf. Figs 112-114)",
            ylabel="accelerance (1/kg)",
            marks=seed_marks(SOFT_CAR["peaks_measured_hz"], "seed, soft-tire car"),
        )


def report_rows(summary: dict, lin: dict, measured: bool) -> list[tuple]:
    """The report's rows: seed, measured, linear twin (`MeasuredTable`)."""
    t = MeasuredTable(summary, lin, measured)
    r2, r3 = rounded(2), rounded(3)

    def listed(values):
        return ", ".join(f"{v:g}" for v in values)

    t.add(
        "stock tire alone, at the wire-driven car's tire load (Hz)",
        TIRE_ALONE_HZ["stock"],
        "tire_alone_peak_hz",
        r2,
        f"calibrated to {TIRE_ALONE_HZ['stock']} at the car's weight alone",
    )
    t.add(
        "soft tire alone, likewise (Hz)",
        TIRE_ALONE_HZ["soft"],
        "soft_tire_alone_peak_hz",
        r2,
        f"calibrated to {TIRE_ALONE_HZ['soft']}",
    )
    t.add(
        "assembled peaks 10-20 Hz (Hz)", listed(ARM_PEAKS_HZ), "assembled_peaks_10_20_hz", or_none
    )
    soft_car = SOFT_CAR["peaks_measured_hz"][-1]
    implied = STOCK_WIRE_CAR_TOP_IMPLIED_HZ
    t.add(
        "stock-tire car's top, wire (Hz)",
        f"> {soft_car:g} (Fig 109); {implied:.1f} on one reading",
        "stock_car_top_hz",
        r2,
        "the reading: one hub mode per car, the same suspension under both tires, equal masses "
        "(notes)",
    )
    t.add(
        "stock-tire car's top above its tire alone, wire (Hz)",
        f"{implied - TIRE_ALONE_HZ['stock']:.1f} on that reading",
        "stock_car_top_above_tire_alone_hz",
        r2,
    )
    t.add(
        "soft-tire car's top above its tire alone (Hz)",
        round(soft_car - TIRE_ALONE_HZ["soft"], 2),
        "soft_car_top_above_tire_alone_hz",
        r2,
    )
    t.add(
        "simulated soft-tire car, peaks 5-60 Hz (Hz)",
        f"{listed(SOFT_CAR['peaks_measured_hz'])} (measured)",
        "simulated_soft_peaks_hz",
    )
    t.add(
        "recoupled soft-tire car, peaks (Hz)",
        listed(SOFT_CAR["peaks_recoupled_hz"]),
        "recoupled_soft_peaks_hz",
    )
    t.add(
        "worst matched peak offset, hub z (%)",
        SOFT_CAR["worst_offset_pct"],
        "max_peak_offset_pct",
        r3,
    )
    t.add(
        "  the same over 10-60 Hz, the seed's matched peaks (%)",
        SOFT_CAR["worst_offset_pct"],
        "max_peak_offset_pct_10_60_hz",
        r3,
        "the seed's wire-driven cars show no first-vertical hump (Fig 113)",
    )
    t.add(
        "simulated peaks with no recoupled one within 15 %, hub z (Hz)",
        "none",
        "unmatched_simulated_peaks_hz",
        or_none,
        "not in the matched offsets above",
    )
    t.add(
        "recoupled peaks with no simulated one within 15 %, hub z (Hz)",
        "none",
        "unmatched_recoupled_peaks_hz",
        or_none,
        "spurious: not in the matched offsets above",
    )
    t.add(
        "worst matched peak offset, hub z, soft tire given the stock tire's tread (%)",
        "",
        lambda s: s["soft_tire_with_stock_tread"]["max_peak_offset_pct"],
        r3,
        "what the hub z interface cannot see: the tires' fore-aft and lateral tread stiffness",
    )
    t.add(
        "worst matched peak offset, full interface (%)",
        "",
        "max_peak_offset_pct_full_interface",
        rounded(4),
    )
    t.add("top peak offset (%)", SOFT_CAR["top_offset_pct"], "top_peak_offset_pct", r3)
    t.add(
        "top peak level offset (dB)",
        0.0,
        "top_peak_db_offset",
        r3,
        f"simulated {summary['top_peak_simulated_db']:.2f} dB",
    )
    if measured:
        t.row(*coherence_row(summary))
    return t.rows


def conflict_note(summary: dict) -> str:
    """Where the seed's rows on the tire's top in the car disagree on the one-hub-mode reading
    (`rig.seed.car_top_if_suspension_adds_alike_hz`), and what the twin, which fits the stinger
    car's top, does to each tire's top (``summary``: the linear twin's)."""
    soft_car, soft, stock = (
        SOFT_CAR["peaks_measured_hz"][-1],
        TIRE_ALONE_HZ["soft"],
        TIRE_ALONE_HZ["stock"],
    )
    return (
        f"The seed's rows disagree on what the suspension does to the tire's top, if each car's "
        f"top is one hub mode on the tire and the suspension (`rig.seed."
        f"car_top_if_suspension_adds_alike_hz`). Its soft-tire wire car tops at {soft_car:g} Hz, "
        f"{soft_car - soft:.1f} Hz above the soft tire alone ({soft:g} Hz), so the suspension "
        f"stiffens the hub; the same suspension would put the stock-tire wire car above "
        f"{soft_car:g} Hz, at {STOCK_WIRE_CAR_TOP_IMPLIED_HZ:.1f} Hz if the tire-alone test "
        f"shakes the car's hub mass (the seed prints no number for it and calls the two wire cars "
        f"very similar, the soft one slightly lower, Fig 109). Its stinger car tops near "
        f"{DOMINANT_PEAK_HZ:g} Hz (Fig 76), below the stock tire alone's {stock:g} Hz, and the seed "
        f'puts that band down to "a combination of tire and control arm dynamics" (Figs 94-98), '
        f"not one hub mode. The twin's calibration fits the stinger car's top "
        f"({DOMINANT_PEAK_FIT_HZ:g} Hz, experiments/calibration/calibrate.py); its wire cars' tops "
        f"sit {summary['stock_car_top_above_tire_alone_hz']:+.2f} Hz (stock) and "
        f"{summary['soft_car_top_above_tire_alone_hz']:+.2f} Hz (soft) from their tires alone "
        f"(linear twin), against the seed's {soft_car - soft:+.1f} Hz for the soft one."
    )


def main(argv=None) -> int:
    parser = study_parser(__doc__, "tire_known", df_hz=None)
    add_measure_arguments(parser)
    args = parse_study(parser, argv, positive=("level", "full_df"))
    t0 = time.perf_counter()
    runs, (bench, summary, res, f, f_full) = run_methods(
        args,
        evaluate,
        announce="tire known ({method}): tire alone (stock, soft), assembled (stock, soft), decouple, recouple ...",
    )
    measured = args.measure == "shaker"
    write_frfs(
        args.out / "frfs.h5",
        stored_runs(
            runs,
            args.measure,
            lambda _, r, *__: (
                (f"{case}_{name}", frf, {"interface": case, "frf": name})
                for case, frfs in r.items()
                for name, frf in frfs.items()
            ),
        ),
    )
    write_summary(args.out, summary)
    write_figures(
        args.out,
        res,
        f,
        f_full,
        "measured" if measured else "linearised",
        (runs["linear"][2], runs["linear"][3]) if measured else None,
    )
    if args.rerun:
        from rig.io.viewer import save_frfs

        save_frfs(
            args.rerun,
            {
                f"{case}/{name}": frf.select(["hub:z"], ["hub:z"])
                for case, frfs in res.items()
                for name, frf in frfs.items()
            },
        )
    notes = (
        measurement_note(summary["measurement"], full_interface=True)
        + " Regenerate: `python experiments/seed/tire_known.py` (or `make run`).\n\n"
        f"The tires alone are wire-preloaded to the tire load of the wire-driven car ({rig.matched_preload_n('stock'):.2f} N "
        f"stock, {rig.matched_preload_n('soft'):.2f} N soft, less the wheel's weight), which includes the wire's pretension: "
        "a tire tested at another preload decouples wrongly (seed/preload.py).\n\n"
        + conflict_note(runs["linear"][1])
    )
    return finish_study(
        args.out,
        "Tire known: decouple the stock tire, recouple the soft one (seed §5.3.2.2)",
        report_rows(summary, runs["linear"][1], measured),
        notes=notes,
        wall_s=time.perf_counter() - t0,
        echo=summary,
        header=MEASURED_HEADER,
    )


if __name__ == "__main__":
    sys.exit(run_study(main))

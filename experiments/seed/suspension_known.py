"""Seed §5.3.2.1 on the virtual rig: the suspension as the known subsystem, decoupled from the
assembled car to give the tire, as the seed did and as its author could not.

Cases (each decouples with `fbs.decouple`, dual, default truncated SVD):

* ``stinger``: suspension alone carried by the stinger at the axle bolt, interface = hub z
  only (seed Figs 103-105), with the stock and the stiff (1538 N/m) spring;
* ``spring_support``: suspension alone on a compression spring under the hub, wire excitation;
  the spring's analytic vertical model (axial rate, damping, a third of its mass) is decoupled
  first, as in the seed (Figs 106-108);
* ``overhead_wire``: suspension alone hanging on a wire from a shaker above, vertical-only;
* ``full_interface``: beyond the seed, the suspension hung on the overhead wire and measured on
  the five DOFs the wheel bearing transmits (hub x, y, z, rx, rz; not the spin) with the twin's
  virtual hub sensors and ideal hub actuators; the actuators also add what the wire cannot carry
  of the tire's static wrench (fore-aft and lateral force, moments), so the corner sits in the
  car's pose. The wire and its shaker are then decoupled from it (`rig.measure.fixture_frf`, measured on a
  light probe) and the suspension from the car; the tire alone is on the same interface.
  Two controls: the suspension on an ideal dead load (no fixture at all), and the overhead
  wire carrying only the vertical load (the corner off the car's pose by the missing moment).

Vertical-only FRFs are what the rig measures (response per load-cell force); the full-interface
ones are receptances from the virtual actuators. By default every FRF is measured (``--measure
shaker``, `rig.study.measure`: stepped sines on the frictional rig, through the shaker and load
cell with sensor noise, or one per hub input); the overhead-wire fixture of the full-interface
cases is identified on the linear twin (a probe on the same wire). The study then runs again on the
linear twin and the report shows seed, measured and linear side by side. "Residual peaks" are peaks of the decoupled
tire in 10-20 Hz that the tire alone does not have (within 3 %).

Uncertainty: the measured stinger case's decoupled tire carries its error from the sensor noise
(first-order propagation of each line's variance, a Monte Carlo over noise seeds of the two
measurements, a +/-2 sigma band in its figure), and the seed's cited comparison of direct
decoupling with inverse coupling is made on the linear twin with the sprung mass as the internal
DOF inverse coupling needs (`error_amplification_with_an_internal_dof`).

    python experiments/seed/suspension_known.py [--out DIR] [--rerun FILE.rrd] [--df HZ] [--measure shaker|linear]
        [--level N] [--full-df HZ] [--no-noise]
"""

from __future__ import annotations

import math
import sys
import time

import mujoco
import numpy as np

import fbs
import rig
from fbs.uncertainty import decouple_with_uncertainty, monte_carlo
from rig.checks import first_vertical_mode, linear_modes
from rig.io.store import write_frfs
from rig.measure.labels import HUB_INTERFACE
from rig.seed import DECOUPLED_TIRE_HZ, STIFF_SPRING_N_PER_M, STOCK_SPRING_N_PER_M, TIRE_ALONE_HZ
from rig.study.analysis import accelerance, residual_peaks, top_peak_hz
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
    rel_dev,
    rounded,
    seed_marks,
    write_summary,
)

#: The compression-spring fixture's analytic vertical model (fixtures/spring_support.xml).
SUPPORT_SPRING = {
    "stiffness_n_per_m": 3000.0,
    "damping_n_s_per_m": 0.3,
    "moving_mass_kg": 0.030 / 3,
}


def without_support_spring(frf: fbs.FRF) -> fbs.FRF:
    """Remove the analytic compression spring from a hub-z receptance (inverse decoupling)."""
    w = 2 * math.pi * frf.frequency_hz
    s = SUPPORT_SPRING
    Z = s["stiffness_n_per_m"] + 1j * w * s["damping_n_s_per_m"] - w**2 * s["moving_mass_kg"]
    H = 1.0 / (1.0 / frf.H[:, 0, 0] - Z)
    return fbs.FRF(frf.frequency_hz, H[:, None, None], frf.outputs, frf.inputs, "receptance")


def decoupled_cases(bench: Bench, frequency_hz, full_frequency_hz) -> dict:
    """Every case's decoupled tire (hub z / hub z receptance) and its ingredients, measured or
    linearised as ``bench`` says (hub z on ``frequency_hz``, the full interface on
    ``full_frequency_hz``). In the overhead wire's full-interface cases the fixture (the wire
    and its shaker) is identified on a probe with the linear twin either way
    (`rig.measure.fixture_frf`); the suspension on it is measured."""
    f, ff = frequency_hz, full_frequency_hz
    build = bench.measurement.build
    out = {}
    out["tire_alone"] = bench.hub_z("tire_alone", build("tire_only", tire="stock"), f)
    for label, rate in (("stock", STOCK_SPRING_N_PER_M), ("stiff", STIFF_SPRING_N_PER_M)):
        draws = NOISE_DRAWS if label == "stock" else 0
        A = bench.hub_z(
            f"assembled_{label}",
            build("assembled", stinger="short", spring_rate_n_per_m=rate),
            f,
            noise_draws=draws,
        )
        S = bench.hub_z(
            f"suspension_stinger_{label}",
            build("suspension_only", support="stinger", stinger="short", spring_rate_n_per_m=rate),
            f,
            noise_draws=draws,
        )
        out[f"assembled_{label}"], out[f"suspension_stinger_{label}"] = A, S
        out[f"decoupled_stinger_{label}"] = fbs.decouple(A, S, interface=["hub:z"])

    # Diagnosis of the residue: the same suspension test with a stinger that restrains nothing
    # laterally (its lateral springs carry no static load, so the settled state stands).
    m = build("suspension_only", support="stinger", stinger="short")
    for name in ("stinger_x", "stinger_y"):
        t = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, name)
        m.tendon_stiffness[t] = m.tendon_damping[t] = 0.0
    out["suspension_stinger_axial_only"] = S = bench.hub_z("suspension_stinger_axial_only", m, f)
    out["decoupled_stinger_axial_only"] = fbs.decouple(
        out["assembled_stock"], S, interface=["hub:z"]
    )
    A_wire = bench.hub_z("assembled_wire", build("assembled", excitation="wire"), f)
    S_spring = without_support_spring(
        bench.hub_z("suspension_spring_support", build("suspension_only", support="spring"), f)
    )
    out["assembled_wire"], out["suspension_spring_support"] = A_wire, S_spring
    out["decoupled_spring_support"] = fbs.decouple(A_wire, S_spring, interface=["hub:z"])
    S_over = bench.hub_z(
        "suspension_overhead_wire", build("suspension_only", support="overhead_wire"), f
    )
    out["suspension_overhead_wire"] = S_over
    out["decoupled_overhead_wire"] = fbs.decouple(
        out["assembled_stock"], S_over, interface=["hub:z"]
    )
    hub = list(HUB_INTERFACE)
    YA = bench.full("assembled_full", build("assembled", excitation="virtual"), ff, hub)
    YT = bench.full_tire_alone("tire_alone_full", ff, hub, tire="stock")
    out["assembled_full"], out["tire_alone_full"] = YA, YT
    for label, static_wrench in (("full", "tire"), ("full_wire_only", "support")):
        S = bench.suspension_on_overhead_wire(f"suspension_{label}", ff, static_wrench)
        out[f"suspension_{label}"] = S
        out[f"decoupled_{label}"] = fbs.decouple(YA, S, interface=hub)
    YS = bench.full(
        "suspension_full_dead_load", build("suspension_only", support="dead_load"), ff, hub
    )
    out["suspension_full_dead_load"] = YS
    out["decoupled_full_dead_load"] = fbs.decouple(YA, YS, interface=hub)
    return out


#: What the linear column says of the noise's error: the linear twin has no sensor noise.
NOT_RUN_NOISE = "no noise (linear twin)"
#: The noise seeds each line of the stinger case's two measurements is estimated again under,
#: for the Monte Carlo over the sensors' noise of the decoupled tire.
NOISE_DRAWS = 60
#: Monte Carlo draws of the error-amplification comparison (seed §2.1.3.8.7).
AMPLIFICATION_SAMPLES = 400
#: The band (Hz) the decoupled tire's relative error and the amplification are summarised over.
UNCERTAINTY_BAND_HZ = (20.0, 60.0)


def decoupled_uncertainty(bench: Bench, c: dict, f, *, samples: int = 0) -> dict | None:
    """The decoupled tire's error from the sensor noise of a noisy measurement (stinger,
    stock spring): the first-order std of each line (`fbs.uncertainty`, dual decoupling of the
    two measured FRFs with their own first-order errors), and, with ``samples``, Monte Carlo of
    the same with dual and with inverse decoupling (seed §2.1.3.8.7 cites direct decoupling
    amplifying input error 5-10x less than inverse coupling): each method's amplification, the
    decoupled tire's relative std over the inputs' combined relative std, median over
    `UNCERTAINTY_BAND_HZ`. None for a noise-free or linear measurement."""
    uA = bench.uncertainty.get("assembled_stock")
    uS = bench.uncertainty.get("suspension_stinger_stock")
    if uA is None or uS is None:
        return None
    A, S = c["assembled_stock"], c["suspension_stinger_stock"]
    tire, u = decouple_with_uncertainty(A, S, uA, uS, interface=["hub:z"])
    band = (f >= UNCERTAINTY_BAND_HZ[0]) & (f <= UNCERTAINTY_BAND_HZ[1])
    h = np.abs(tire.H[:, 0, 0])
    relative = u.std[:, 0, 0] / h
    inputs = np.sqrt(
        (uA.std[:, 0, 0] / np.abs(A.H[:, 0, 0])) ** 2
        + (uS.std[:, 0, 0] / np.abs(S.H[:, 0, 0])) ** 2
    )
    k_top = int(np.argmax(np.where(band, h * f**2, 0.0)))  # the accelerance's top
    out = {
        "std": u.std[:, 0, 0],
        "relative_std_median": float(np.median(relative[band])),
        "relative_std_at_top_peak": float(relative[k_top]),
        "top_peak_hz": float(f[k_top]),
        "input_relative_std_median": float(np.median(inputs[band])),
        "amplification_first_order_dual": float(np.median((relative / inputs)[band])),
    }
    draws_A = bench.noise_draws.get("assembled_stock") if hasattr(bench, "noise_draws") else None
    draws_S = (
        bench.noise_draws.get("suspension_stinger_stock") if hasattr(bench, "noise_draws") else None
    )
    if draws_A and draws_S:  # the measurement itself under other noise seeds, decoupled
        seeds = np.stack(
            [
                fbs.decouple(a, b, interface=["hub:z"]).H[:, 0, 0]
                for a, b in zip(draws_A, draws_S, strict=True)
            ]
        )
        seeds_std = np.sqrt(np.mean(np.abs(seeds - seeds.mean(axis=0)) ** 2, axis=0))
        out["noise_seeds"] = len(draws_A)
        out["relative_std_median_noise_seeds"] = float(np.median((seeds_std / h)[band]))
        out["noise_seeds_over_first_order"] = float(np.median((seeds_std / u.std[:, 0, 0])[band]))
    if samples:
        for method in ("dual", "inverse"):
            try:
                _, mc = monte_carlo(
                    lambda a, b, m=method: fbs.decouple(a, b, interface=["hub:z"], method=m),
                    [A, S],
                    [uA, uS],
                    n_samples=samples,
                    seed=0,
                )
            except fbs.InterfaceError as err:  # inverse coupling needs internal DOFs of B
                out[f"amplification_monte_carlo_{method}"] = None
                out[f"{method}_not_possible"] = str(err)
                continue
            out[f"amplification_monte_carlo_{method}"] = float(
                np.median((mc.std[:, 0, 0] / h / inputs)[band])
            )
        dual, inverse = (out[f"amplification_monte_carlo_{m}"] for m in ("dual", "inverse"))
        out["inverse_over_direct"] = None if inverse is None else inverse / dual
    return out


#: The input error of the formulations' comparison, on every entry.
COMPARISON_MAGNITUDE_ERROR_REL = 0.01
COMPARISON_PHASE_ERROR_DEG = 0.5
#: The seed's cited range (§2.1.3.8.7): direct decoupling amplifies input error this many times
#: less than inverse coupling.
SEED_DIRECT_ADVANTAGE = (5.0, 10.0)


def error_amplification_with_an_internal_dof(samples: int = 300) -> dict:
    """Voormeeren's comparison (seed §2.1.3.8.7: direct decoupling amplifies input error 5-10x
    less than inverse coupling), which needs an internal DOF of the suspension measured on the
    car: on the linear twin's car and suspension (dead-load support), each driven and read at
    hub z and at the sprung mass (an ideal force there), every entry given the same random
    error (`COMPARISON_MAGNITUDE_ERROR_REL`, `COMPARISON_PHASE_ERROR_DEG`), Monte Carlo of the decoupled tire's hub z by inverse
    coupling (the sprung mass the internal DOF), by direct decoupling on the interface alone and
    with the sprung mass as an extended DOF: each one's median relative error over the input's,
    in `UNCERTAINTY_BAND_HZ`, and its largest error against the tire alone without noise."""
    f = np.arange(UNCERTAINTY_BAND_HZ[0], UNCERTAINTY_BAND_HZ[1] + 1e-9, 0.5)
    dofs = ["hub:z", "sprung:z"]
    car = rig.build("assembled", excitation="virtual", friction=False)
    suspension = rig.build("suspension_only", support="dead_load", friction=False)
    A = rig.linear_frf(car, inputs=dofs, outputs=dofs, frequency_hz=f)
    S = rig.linear_frf(suspension, inputs=dofs, outputs=dofs, frequency_hz=f)
    tire = rig.linear_frf(
        rig.build("tire_only", excitation="virtual"),
        inputs=["hub:z"],
        outputs=["hub:z"],
        frequency_hz=f,
    ).H[:, 0, 0]
    noise = fbs.uncertainty.MagnitudePhaseNoise(
        COMPARISON_MAGNITUDE_ERROR_REL, COMPARISON_PHASE_ERROR_DEG
    )
    input_error = math.hypot(
        COMPARISON_MAGNITUDE_ERROR_REL, math.radians(COMPARISON_PHASE_ERROR_DEG)
    )
    hub = ["hub:z"]
    methods = {
        "inverse": lambda a, b: fbs.decouple(
            a, b, interface=hub, method="inverse", extended=["sprung:z"]
        ),
        "direct_interface_only": lambda a, b: fbs.decouple(
            a.select(hub, hub), b.select(hub, hub), interface=hub
        ),
        "direct_extended": lambda a, b: fbs.decouple(a, b, interface=hub, extended=["sprung:z"]),
    }
    out = {
        "input_error": {
            "magnitude_rel": COMPARISON_MAGNITUDE_ERROR_REL,
            "phase_deg": COMPARISON_PHASE_ERROR_DEG,
        }
    }
    for name, fn in methods.items():
        z = lambda a, b, fn=fn: fn(a, b).select(hub, hub)  # noqa: E731 - one entry of it
        _, u = monte_carlo(z, [A, S], [noise, noise], n_samples=samples, seed=0)
        h = z(A, S).H[:, 0, 0]
        out[name] = {
            "amplification": float(np.median(u.std[:, 0, 0] / np.abs(h)) / input_error),
            "error_against_tire_alone": float(np.abs(h - tire).max() / np.abs(tire).max()),
        }
    lo, hi = SEED_DIRECT_ADVANTAGE
    for name in ("direct_interface_only", "direct_extended"):
        ratio = out["inverse"]["amplification"] / out[name]["amplification"]
        out[f"inverse_over_{name}"] = ratio
        out[f"seed_claim_{name}"] = (
            "confirmed" if lo <= ratio <= hi else f"refuted: {ratio:.1f}x, outside {lo:g}-{hi:g}x"
        )
    return out


def steer_and_spin_modes_hz() -> list[float]:
    """The assembled car's modes in 10-30 Hz other than its first vertical (bearing) mode."""
    modes = linear_modes(rig.build("assembled", stinger="short", friction=False))
    first = first_vertical_mode(modes)
    return [round(float(q[0]), 2) for q in modes if 10 <= q[0] <= 30 and q is not first]


def evaluate(bench: Bench) -> tuple[dict, dict, np.ndarray, np.ndarray]:
    """(summary, every case's FRFs, hub z lines, full-interface lines) under ``bench``'s measurement."""
    f = bench.lines(2.0, 70.0)
    ff = bench.lines(2.0, 70.0, full_interface=True)
    print(
        f"suspension known ({bench.measurement.method}): {f.size} hub z lines, {ff.size} full-interface lines ...",
        flush=True,
    )
    c = decoupled_cases(bench, f, ff)
    t_alone = c["tire_alone"].response("hub:z", "hub:z")
    z = lambda name: c[name].response("hub:z", "hub:z")
    t_full = c["tire_alone_full"].response("hub:z", "hub:z")
    full_err = lambda name: float(np.abs(z(name) - t_full).max() / np.abs(t_full).max())
    summary = {
        "tire_alone_peak_hz": top_peak_hz(f, t_alone),
        "decoupled_tire_peak_hz_stock": top_peak_hz(f, z("decoupled_stinger_stock")),
        "decoupled_tire_peak_hz_stiff": top_peak_hz(f, z("decoupled_stinger_stiff")),
        "decoupled_tire_peak_hz_spring_support": top_peak_hz(f, z("decoupled_spring_support")),
        "decoupled_tire_peak_hz_overhead_wire": top_peak_hz(f, z("decoupled_overhead_wire")),
        "decoupled_tire_peak_hz_full_interface": top_peak_hz(ff, z("decoupled_full")),
        "tire_alone_peak_hz_full_interface": top_peak_hz(ff, t_full),
        "full_interface_max_rel_error": full_err("decoupled_full"),
        "decoupled_tire_peak_hz_full_interface_dead_load": top_peak_hz(
            ff, z("decoupled_full_dead_load")
        ),
        "full_interface_dead_load_max_rel_error": full_err("decoupled_full_dead_load"),
        "decoupled_tire_peak_hz_full_interface_wire_only": top_peak_hz(
            ff, z("decoupled_full_wire_only")
        ),
        "full_interface_wire_only_max_rel_error": full_err("decoupled_full_wire_only"),
        "full_interface_wire_only_worst_hz": float(
            ff[np.argmax(np.abs(z("decoupled_full_wire_only") - t_full))]
        ),
        "residual_peaks_10_20_hz_stinger": residual_peaks(f, z("decoupled_stinger_stock"), t_alone),
        "residual_peaks_10_20_hz_stinger_stiff": residual_peaks(
            f, z("decoupled_stinger_stiff"), t_alone
        ),
        "decoupled_tire_peak_hz_stinger_axial_only": top_peak_hz(
            f, z("decoupled_stinger_axial_only")
        ),
        "residual_peaks_10_20_hz_stinger_axial_only": residual_peaks(
            f, z("decoupled_stinger_axial_only"), t_alone
        ),
        "assembled_modes_10_30_hz": steer_and_spin_modes_hz(),
        "residual_peaks_10_20_hz_spring_support": residual_peaks(
            f, z("decoupled_spring_support"), t_alone
        ),
        "spurious_peaks_5_40_hz_spring_support": residual_peaks(
            f, z("decoupled_spring_support"), t_alone, 5.0, 40.0
        ),
        "spurious_peaks_5_40_hz_stinger": residual_peaks(
            f, z("decoupled_stinger_stock"), t_alone, 5.0, 40.0
        ),
        "residual_peaks_10_20_hz_overhead_wire": residual_peaks(
            f, z("decoupled_overhead_wire"), t_alone
        ),
        "residual_peaks_10_20_hz_full_interface": residual_peaks(ff, z("decoupled_full"), t_full),
        "residual_peaks_10_20_hz_full_interface_wire_only": residual_peaks(
            ff, z("decoupled_full_wire_only"), t_full
        ),
    }
    summary["error_amplification_internal_dof"] = error_amplification_with_an_internal_dof()
    u = decoupled_uncertainty(bench, c, f, samples=AMPLIFICATION_SAMPLES)
    summary["decoupled_tire_uncertainty"] = (
        None if u is None else {k: v for k, v in u.items() if k != "std"}
    )
    summary.update(bench.results())
    return summary, c, f, ff


def write_figures(out, c: dict, f, ff, what: str, std=None) -> None:
    """The decoupled tires against the tire alone, on hub z and on the full hub interface;
    ``std``: the stinger-stock decoupled tire's first-order standard deviation (receptance),
    drawn as a band."""

    def z(name):
        return c[name].response("hub:z", "hub:z")

    def acc(h):
        return accelerance(f, h)

    def accf(h):
        return accelerance(ff, h)

    bode_figure(
        out / "decoupled_tire_vertical.png",
        [
            Curve(f, acc(z("tire_alone")), "tire alone"),
            Curve(
                f,
                acc(z("decoupled_stinger_stock")),
                "decoupled, stinger, stock spring",
                "--",
                std=None if std is None else (2 * np.pi * f) ** 2 * std,
            ),
            Curve(f, acc(z("decoupled_stinger_stiff")), "decoupled, stinger, stiff spring", ":"),
            Curve(f, acc(z("decoupled_overhead_wire")), "decoupled, overhead wire", "-."),
            Curve(f, acc(z("decoupled_spring_support")), "decoupled, spring support (wire)", "k:"),
        ],
        title=f"Decoupled tire, hub z only, {what} (cf. seed Fig 105)",
        ylabel="accelerance (1/kg)",
        marks=seed_marks(
            [TIRE_ALONE_HZ["stock"], DECOUPLED_TIRE_HZ], "seed: tire alone, decoupled"
        ),
    )
    bode_figure(
        out / "decoupled_tire_full_interface.png",
        [
            Curve(ff, accf(z("tire_alone_full")), "tire alone"),
            Curve(
                ff, accf(z("decoupled_full")), "decoupled, overhead wire, full hub interface", "--"
            ),
            Curve(
                ff,
                accf(z("decoupled_full_dead_load")),
                "decoupled, dead-load support, full hub interface",
                ":",
            ),
            Curve(
                ff,
                accf(z("decoupled_full_wire_only")),
                "the same, wire carrying the vertical load only",
                "-.",
            ),
        ],
        title=f"Decoupled tire with the full hub interface, hub z, {what}",
        ylabel="accelerance (1/kg)",
        marks=seed_marks(TIRE_ALONE_HZ["stock"], "seed, tire alone"),
    )


def report_rows(summary: dict, lin: dict, measured: bool) -> list[tuple]:
    """The report's rows: seed, measured, linear twin (`MeasuredTable`)."""
    t = MeasuredTable(summary, lin, measured)
    r2 = rounded(2)

    def e2(x):
        return f"{x:.2e}"

    def vs(key, ref="tire_alone_peak_hz"):
        """How far a decoupled tire's peak is from the tire alone's, in each column."""
        return (
            f"measured {rel_dev(summary[key], summary[ref])}, " if measured else ""
        ) + f"linear {rel_dev(lin[key], lin[ref])} vs tire alone"

    def spurious(d):
        return (
            ", ".join(map(str, d["spurious_peaks_5_40_hz_spring_support"]))
            + " / "
            + ", ".join(map(str, d["spurious_peaks_5_40_hz_stinger"]))
        )

    t.add("tire alone peak (Hz)", TIRE_ALONE_HZ["stock"], "tire_alone_peak_hz", r2)
    t.add(
        "decoupled tire, stinger, stock spring (Hz)",
        DECOUPLED_TIRE_HZ,
        "decoupled_tire_peak_hz_stock",
        r2,
        vs("decoupled_tire_peak_hz_stock") + " (seed +4.1 %)",
    )
    t.add(
        "decoupled tire, stinger, stiff spring (Hz)",
        "as stock",
        "decoupled_tire_peak_hz_stiff",
        r2,
        vs("decoupled_tire_peak_hz_stiff"),
    )
    t.add("residue 10-20 Hz, stinger (Hz)", "present", "residual_peaks_10_20_hz_stinger", or_none)
    t.add(
        "  the same, stinger without lateral stiffness (Hz)",
        "",
        "residual_peaks_10_20_hz_stinger_axial_only",
        or_none,
        f"decoupled peak {summary['decoupled_tire_peak_hz_stinger_axial_only']:.2f} Hz",
    )
    t.add(
        "  the car's steer and spin modes, 10-30 Hz (Hz)",
        "",
        "assembled_modes_10_30_hz",
        note="modes of the twin, both columns: hub rotations and fore-aft, not on a z-only interface",
    )
    t.add(
        "decoupled tire, spring support (Hz)",
        "worse",
        "decoupled_tire_peak_hz_spring_support",
        r2,
        vs("decoupled_tire_peak_hz_spring_support"),
    )
    t.add(
        "residue 10-20 Hz, spring support (Hz)",
        "more",
        "residual_peaks_10_20_hz_spring_support",
        or_none,
    )
    t.add(
        "  spurious peaks 5-40 Hz: spring support / stinger (Hz)",
        "new peaks near 10 Hz",
        lambda d: d,
        spurious,
    )
    t.add(
        "decoupled tire, overhead wire, z only (Hz)",
        "not built",
        "decoupled_tire_peak_hz_overhead_wire",
        r2,
        vs("decoupled_tire_peak_hz_overhead_wire"),
    )
    t.add(
        "residue 10-20 Hz, overhead wire (Hz)",
        "not built",
        "residual_peaks_10_20_hz_overhead_wire",
        or_none,
    )
    t.add("tire alone, full hub interface (Hz)", "", "tire_alone_peak_hz_full_interface", r2)
    t.add(
        "decoupled tire, dead-load support, full hub interface (Hz)",
        "",
        "decoupled_tire_peak_hz_full_interface_dead_load",
        r2,
        vs("decoupled_tire_peak_hz_full_interface_dead_load", "tire_alone_peak_hz_full_interface"),
    )
    t.add("  max abs error / max abs tire alone", "", "full_interface_dead_load_max_rel_error", e2)
    t.add(
        "decoupled tire, overhead wire, full hub interface (Hz)",
        "not possible",
        "decoupled_tire_peak_hz_full_interface",
        r2,
        vs("decoupled_tire_peak_hz_full_interface", "tire_alone_peak_hz_full_interface")
        + "; the wire fixture identified on the linear twin (a probe), in both columns",
    )
    t.add("  max abs error / max abs tire alone", "", "full_interface_max_rel_error", e2)
    t.add(
        "residue 10-20 Hz, full hub interface (Hz)",
        "",
        "residual_peaks_10_20_hz_full_interface",
        or_none,
    )
    t.add(
        "  control: wire carries the vertical load only (Hz)",
        "",
        "decoupled_tire_peak_hz_full_interface_wire_only",
        r2,
        f"error {summary['full_interface_wire_only_max_rel_error']:.2e} at {summary['full_interface_wire_only_worst_hz']:.2f} Hz "
        "(the corner off the car's pose by the missing static moment)",
    )
    u = summary.get("decoupled_tire_uncertainty")
    if u is not None:
        t.row(
            "decoupled tire's relative error from the sensor noise, stinger, stock spring",
            "-",
            f"median {100 * u['relative_std_median']:.3f} % over {UNCERTAINTY_BAND_HZ[0]:g}-"
            f"{UNCERTAINTY_BAND_HZ[1]:g} Hz; {100 * u['relative_std_at_top_peak']:.3f} % at its "
            f"{u['top_peak_hz']:.2f} Hz top",
            NOT_RUN_NOISE,
            f"first order (fbs.uncertainty); the inputs' combined median "
            f"{100 * u['input_relative_std_median']:.3f} %"
            + (
                f"; Monte Carlo over {u['noise_seeds']} noise seeds of the measurements: median "
                f"{100 * u['relative_std_median_noise_seeds']:.3f} %, "
                f"{u['noise_seeds_over_first_order']:.2f} x first order"
                if "noise_seeds" in u
                else ""
            ),
        )
        inverse = u["amplification_monte_carlo_inverse"]
        t.row(
            "error amplification of direct decoupling, and inverse coupling's over it (hub z)",
            "direct amplifies input error 5-10x less than inverse (§2.1.3.8.7)",
            f"direct {u['amplification_monte_carlo_dual']:.3f} (first order "
            f"{u['amplification_first_order_dual']:.3f}); inverse "
            + (
                f"{inverse:.3f}, {u['inverse_over_direct']:.2f}x direct"
                if inverse is not None
                else "not possible: it needs internal DOFs of the suspension measured on the car "
                "as outputs and inputs, which the seed's hub-only tests do not have"
            ),
            NOT_RUN_NOISE,
            f"predicted; Monte Carlo, {AMPLIFICATION_SAMPLES} draws of the measured FRFs' own errors",
        )
    t.add(
        "error amplification with the sprung mass as internal DOF: inverse / direct (extended) / "
        "direct (interface only)",
        "direct 5-10x less than inverse (§2.1.3.8.7)",
        "error_amplification_internal_dof",
        lambda e: (
            f"{e['inverse']['amplification']:.1f} / {e['direct_extended']['amplification']:.1f} / "
            f"{e['direct_interface_only']['amplification']:.1f}: direct "
            f"{e['inverse_over_direct_extended']:.1f}x / {e['inverse_over_direct_interface_only']:.1f}x less; "
            f"seed's 5-10x: extended {e['seed_claim_direct_extended']}, interface only "
            f"{e['seed_claim_direct_interface_only']}"
        ),
        "linear twin, 1 % / 0.5 deg error on every entry, Monte Carlo; inverse coupling's own error "
        "against the tire alone (no noise): "
        f"{summary['error_amplification_internal_dof']['inverse']['error_against_tire_alone']:.2f}",
    )
    if measured:
        t.row(*coherence_row(summary))
    return t.rows


def main(argv=None) -> int:
    parser = study_parser(__doc__, "suspension_known", df_hz=None)
    add_measure_arguments(parser)
    args = parse_study(parser, argv, positive=("level", "full_df"))
    t0 = time.perf_counter()
    runs, (bench, summary, c, f, ff) = run_methods(args, evaluate)
    measured = args.measure == "shaker"
    write_frfs(
        args.out / "frfs.h5",
        stored_runs(
            runs,
            args.measure,
            lambda _, cases, *__: ((name, frf, {"case": name}) for name, frf in cases.items()),
        ),
    )
    write_summary(args.out, summary)
    u = decoupled_uncertainty(bench, c, f)
    write_figures(
        args.out,
        c,
        f,
        ff,
        "measured" if measured else "linear twin",
        None if u is None else u["std"],
    )
    if args.rerun:
        from rig.io.viewer import save_frfs

        save_frfs(args.rerun, c)
    return finish_study(
        args.out,
        "Suspension known: decoupling the tire (seed §5.3.2.1)",
        report_rows(summary, runs["linear"][1], measured),
        notes=(
            measurement_note(summary["measurement"], full_interface=True)
            + " Regenerate: `python experiments/seed/suspension_known.py`.\n\n"
            "The residue, from the model: it stays when the stinger restrains nothing laterally "
            f"({summary['residual_peaks_10_20_hz_stinger_axial_only']} Hz), so it is not mainly the stinger's "
            "stiffening. It is what the vertical-only interface ignores: the car's own steer and spin modes "
            f"({summary['assembled_modes_10_30_hz']} Hz), restrained by the tire's tread through the hub's fore-aft "
            "motion and rotations, show in the car's hub z FRF, and a z-only decoupling hands them to the tire. "
            "On the full hub interface the residue is gone."
        ),
        wall_s=time.perf_counter() - t0,
        echo=summary,
        header=MEASURED_HEADER,
    )


if __name__ == "__main__":
    sys.exit(run_study(main))

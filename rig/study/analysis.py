"""What the studies read off FRFs: accelerance peaks of receptances, the top peak, peak matching
between a prediction and a simulation, residual peaks of a decoupled tire, and the arm phase
tests (seed Figs 87-92)."""

from __future__ import annotations

import math

import numpy as np

import fbs
from fbs.peaks import Peak, find_peaks, highest_peak, peak_frequencies

from ..measure.labels import ARM_POINTS

__all__ = [
    "MATCH_TOLERANCE",
    "ARM_POINTS",
    "PHASE_PAIRS",
    "accelerance",
    "hub_z",
    "accelerance_peaks",
    "top_peak",
    "top_peak_hz",
    "matched_offsets_pct",
    "residual_peaks",
    "phase_split_deg",
    "phase_summary",
    "phase_rows",
    "SPRING_BANDS_HZ",
    "stiff_spring_change_db",
]

#: A predicted peak is matched to the nearest simulated one within this relative distance.
MATCH_TOLERANCE = 0.15
#: The seed's phase observations (Figs 88-92): key -> (point a, point b, axis, band Hz, what the seed saw).
PHASE_PAIRS = {
    "lca_front_back_near_chassis_z": (
        "lca_chassis_front",
        "lca_chassis_back",
        "z",
        (5, 60),
        "in phase (Fig 88)",
    ),
    "lca_front_back_near_hub_z": (
        "lca_hub_front",
        "lca_hub_back",
        "z",
        (14, 60),
        "slight split above 14 Hz (Fig 89)",
    ),
    "uca_lca_near_chassis_x": (
        "uca_chassis",
        "lca_chassis_front",
        "x",
        (5, 60),
        "out of phase (Fig 91)",
    ),
    "uca_lca_near_hub_x": (
        "uca_hub",
        "lca_hub_front",
        "x",
        (5, 60),
        "in phase except 20-30 Hz (Fig 92)",
    ),
    "uca_lca_near_hub_x_20_30_hz": (
        "uca_hub",
        "lca_hub_front",
        "x",
        (20, 30),
        "out of phase there (Fig 92)",
    ),
}


def accelerance(f, h):
    """Accelerance of a receptance array on the axis ``f`` (Hz)."""
    return -((2 * math.pi * f) ** 2) * h


def hub_z(frf: fbs.FRF) -> np.ndarray:
    """The hub z / hub z entry of an FRF, (n_freq,)."""
    return frf.response("hub:z", "hub:z")


def accelerance_peaks(f, h, lo: float = 5.0, hi: float = 60.0) -> list[Peak]:
    """Peaks (`fbs.peaks.find_peaks`) of a receptance's accelerance in [lo, hi] Hz."""
    return find_peaks(f, accelerance(f, h), f_min=lo, f_max=hi)


def top_peak(f, h, lo: float = 25.0, hi: float = 70.0) -> Peak | None:
    """The highest accelerance peak of a receptance in [lo, hi] Hz (`fbs.peaks.highest_peak`)."""
    return highest_peak(f, accelerance(f, h), f_min=lo, f_max=hi)


def top_peak_hz(f, h, lo: float = 25.0, hi: float = 70.0) -> float:
    """Frequency (Hz) of `top_peak`, or nan if there is none."""
    p = top_peak(f, h, lo, hi)
    return p.frequency_hz if p else float("nan")


def matched_offsets_pct(
    predicted, simulated, tolerance: float = MATCH_TOLERANCE
) -> list[tuple[float, float, float]]:
    """(simulated Hz, predicted Hz, offset %) for each simulated peak with a prediction within
    ``tolerance``."""
    out = []
    for s in simulated:
        if not predicted:
            break
        p = min(predicted, key=lambda q: abs(q.frequency_hz / s.frequency_hz - 1))
        off = 100 * (p.frequency_hz / s.frequency_hz - 1)
        if abs(off) <= 100 * tolerance:
            out.append((s.frequency_hz, p.frequency_hz, off))
    return out


def residual_peaks(f, decoupled, tire_alone, lo: float = 10.0, hi: float = 20.0) -> list[float]:
    """Peaks (Hz) of a decoupled tire's accelerance in [lo, hi] that the tire alone does not
    have (none within 3 %)."""
    own = peak_frequencies(f, accelerance(f, tire_alone))
    return [
        round(p, 2)
        for p in peak_frequencies(f, accelerance(f, decoupled))
        if lo <= p <= hi and all(abs(p / q - 1) > 0.03 for q in own)
    ]


def phase_split_deg(
    frf: fbs.FRF, a: str, b: str, axis: str, lo: float, hi: float, f, reference: str = "hub:z"
) -> np.ndarray:
    """|Phase difference| (deg, wrapped to 0-180) between two points' responses, per line in
    [lo, hi] Hz."""
    band = (f >= lo) & (f <= hi)
    return np.degrees(
        np.abs(
            np.angle(
                frf.response(f"{a}:{axis}", reference)[band]
                / frf.response(f"{b}:{axis}", reference)[band]
            )
        )
    )


def phase_summary(frf: fbs.FRF, f) -> dict:
    """Per pair of `PHASE_PAIRS`: the median and largest split over its band and the share of its
    lines in phase (split < 45 deg) and out of phase (> 135 deg). The seed reads its phase plots
    over most of the band; single lines at a mode's anti-resonance swing to 180 deg."""
    out = {}
    for key, (a, b, axis, (lo, hi), _) in PHASE_PAIRS.items():
        split = phase_split_deg(frf, a, b, axis, lo, hi, f)
        out[key] = {
            "median_deg": float(np.median(split)),
            "largest_deg": float(split.max()),
            "share_in_phase": float(np.mean(split < 45.0)),
            "share_out_of_phase": float(np.mean(split > 135.0)),
        }
    return out


#: The bands the stiff coil spring's change of the car is read in (seed Figs 99-102: only in
#: the middle one), each closed.
SPRING_BANDS_HZ = {"5_10_hz": (5.0, 10.0), "10_20_hz": (10.0, 20.0), "20_60_hz": (20.0, 60.0)}


def stiff_spring_change_db(f, car, stiff) -> dict[str, float]:
    """Per band of `SPRING_BANDS_HZ`, the largest change (dB, rounded to 3 places) from the
    car's FRF ``car`` to the stiff-spring car's ``stiff`` on the lines ``f`` (magnitudes or
    complex)."""
    f = np.asarray(f)
    change = np.abs(20 * np.log10(np.abs(np.asarray(stiff)) / np.abs(np.asarray(car))))
    return {
        name: round(float(change[(f >= lo) & (f <= hi)].max()), 3)
        for name, (lo, hi) in SPRING_BANDS_HZ.items()
    }


def phase_rows(summary: dict, prefix: str = "", suffix: str = "") -> list[tuple]:
    """A `phase_summary` (rounded or not) as report rows: per pair, the seed's reading, the
    median split and the shares of lines in and out of phase; ``prefix`` opens each label,
    ``suffix`` closes each last cell."""
    rows = []
    for key, q in summary.items():
        a, b, axis, (lo, hi), seed = PHASE_PAIRS[key]
        rows.append(
            (
                f"{prefix}arm phase: {a} vs {b}, {axis}, {lo}-{hi} Hz: median split (deg)",
                seed,
                f"{q['median_deg']:.0f}",
                f"in phase on {100 * q['share_in_phase']:.0f} % of lines, out of phase on "
                f"{100 * q['share_out_of_phase']:.0f} %{suffix}",
            )
        )
    return rows

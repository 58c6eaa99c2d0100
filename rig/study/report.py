"""Outputs every experiment writes: summary.json, report.md and seed-style Bode figures.

Figures follow the seed's Figs 32-43: magnitude in dB over a log frequency axis, phase in
degrees underneath. Estimators never plot; experiments call these helpers.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io.files import create_temporary

__all__ = [
    "Curve",
    "bode_figure",
    "bode_axes",
    "db_label",
    "seed_marks",
    "DB_REFERENCE",
    "phase_axes",
    "phase_figure",
    "pyplot",
    "save_figure",
    "write_summary",
    "write_report",
    "REPORT_HEADER",
    "MEASURED_HEADER",
    "NOT_RUN",
    "rel_dev",
    "atomic_write_text",
    "SeedTable",
    "MeasuredTable",
    "rounded",
    "or_none",
]


@dataclass(frozen=True)
class Curve:
    """One FRF curve of a figure: frequency axis, complex response, legend label, line style."""

    frequency_hz: np.ndarray
    response: np.ndarray
    label: str
    style: str = "-"
    flagged: np.ndarray | None = (
        None  # lines to mark (a stepped sine's unsettled lines), drawn as x
    )
    coherence: np.ndarray | None = None  # (n_freq,) 0-1, drawn in a third panel if any curve has it
    std: np.ndarray | None = None  # (n_freq,) the response's standard deviation: a +/-2 sigma band


def atomic_write_text(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = create_temporary(path)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value)
    if isinstance(value, (np.integer, int)) and not isinstance(value, bool):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def write_summary(out_dir: Path, summary: dict) -> Path:
    """Write ``summary.json`` atomically (a crash never leaves half a file)."""
    path = Path(out_dir) / "summary.json"
    atomic_write_text(path, json.dumps(_jsonable(summary), indent=2, sort_keys=False) + "\n")
    return path


def _fmt(value) -> str:
    if isinstance(value, (list, tuple)):
        return ", ".join(_fmt(v) for v in value)
    if isinstance(value, (float, np.floating)):
        return f"{value:.4g}"
    return str(value)


#: The columns of a report's table unless a study names its own.
REPORT_HEADER = ("quantity", "seed", "this project", "deviation")


def write_report(
    out_dir: Path,
    title: str,
    rows: Iterable[Sequence],
    notes: str = "",
    header: Sequence[str] = REPORT_HEADER,
) -> Path:
    """Write ``report.md``: a table of rows under ``header`` (by default quantity, seed, this
    project, deviation)."""
    lines = [
        f"# {title}",
        "",
        "| " + " | ".join(header) + " |",
        "| " + " | ".join("---" for _ in header) + " |",
    ]
    for row in rows:
        lines.append("| " + " | ".join(_fmt(v) for v in row) + " |")
    if notes:
        lines += ["", notes.strip()]
    path = Path(out_dir) / "report.md"
    atomic_write_text(path, "\n".join(lines) + "\n")
    return path


#: A measured study's table: the seed, the measured value and the linear twin's, a note.
MEASURED_HEADER = ("quantity", "seed", "measured (shaker)", "linear twin", "note")
#: What a measured column says when the study ran on the linear twin only.
NOT_RUN = "not run (--measure linear)"


def rounded(digits: int):
    """A cell formatter: a float rounded to ``digits``, anything else as it is."""
    return lambda x: round(x, digits) if isinstance(x, float) else x


def or_none(x):
    """A cell formatter: a value, or ``"none"`` where it is empty (a band without peaks)."""
    return x or "none"


class SeedTable:
    """The rows of a seed-against-project report (`REPORT_HEADER`): each quantity with the seed's
    value, this project's and, where the seed gives a number, the deviation (`rel_dev`)."""

    def __init__(self):
        self.rows: list[tuple] = []

    def add(self, quantity: str, seed, value, how: str = "") -> None:
        """A row; ``how`` (say, " [identified]") is appended to the quantity."""
        numeric = (
            isinstance(seed, (int, float)) and not isinstance(seed, bool) and value is not None
        )
        self.rows.append((quantity + how, seed, value, rel_dev(value, seed) if numeric else ""))

    def row(self, *cells) -> None:
        """A row as it is."""
        self.rows.append(tuple(cells))


def fit_mark(key) -> str:
    """ "fitted" for a summary key the calibration fitted (`rig.seed.FITTED_SUMMARY_KEYS`),
    else "predicted"."""
    from ..seed import FITTED_SUMMARY_KEYS

    return "fitted" if isinstance(key, str) and key in FITTED_SUMMARY_KEYS else "predicted"


def _with_fit(note: str, seed, key) -> str:
    if seed in (None, "", "-") or not isinstance(key, str):
        return note
    mark = fit_mark(key)
    return f"{mark}; {note}" if note else mark


class MeasuredTable:
    """The rows of a measured study's report (`MEASURED_HEADER`): each value read off the study's
    summary and off its linear cross-check by the same key (a summary key or a function of the
    summary) and shown by the same formatter; the measured column says `NOT_RUN` when the study
    ran linear only."""

    def __init__(self, summary: dict, linear: dict, measured: bool):
        self.summary, self.linear, self.measured = summary, linear, measured
        self.rows: list[tuple] = []

    def cells(self, key, fmt=None) -> tuple:
        """(measured, linear) cells of ``key`` shown by ``fmt``."""
        get = key if callable(key) else (lambda s: s[key])
        show = fmt or (lambda x: x)
        return (show(get(self.summary)) if self.measured else NOT_RUN, show(get(self.linear)))

    def add(self, quantity: str, seed, key, fmt=None, note: str = "") -> None:
        """A row read off the summaries by ``key``; a row with a seed value says in its note
        whether the calibration fitted it (`rig.seed.FITTED_SUMMARY_KEYS`) or the twin
        predicts it."""
        self.rows.append((quantity, seed, *self.cells(key, fmt), _with_fit(note, seed, key)))

    def row(self, *cells) -> None:
        """A row as it is."""
        self.rows.append(tuple(cells))


def pyplot():
    """matplotlib's pyplot on the file-only Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path) -> Path:
    """Lay ``fig`` out, save it as PNG at ``path`` (folders made) and close it."""
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    pyplot().close(fig)
    return path


#: The unit each FRF quantity's dB is referred to (20 log10 of the magnitude in that unit).
DB_REFERENCE = {"accelerance": "(m/s²)/N", "receptance": "m/N", "mobility": "(m/s)/N"}
#: The least span (dB) of a magnitude axis: a response flat to a hundredth of a dB is drawn flat,
#: not stretched into a steep rise.
MIN_DB_SPAN = 20.0
#: Likewise the least span (deg) of a phase axis.
MIN_PHASE_SPAN_DEG = 90.0


def db_label(ylabel: str) -> str:
    """The magnitude axis label with its dB reference: ``"accelerance (1/kg)"`` becomes
    ``"|accelerance| (dB re 1 (m/s²)/N)"``."""
    name = ylabel.split(" (")[0]
    for quantity, unit in DB_REFERENCE.items():
        if quantity in name:
            return f"|{name}| (dB re 1 {unit})"
    unit = ylabel.split(" (", 1)[1].rstrip(")") if " (" in ylabel else "unit"
    return f"|{name}| (dB re 1 {unit})"


def bode_axes(
    curves: Sequence[Curve], *, title: str, ylabel: str, marks: Sequence[tuple[float, str]] = ()
):
    """The figure `bode_figure` saves: magnitude (dB, its reference in the label, at least
    `MIN_DB_SPAN` tall) and unwrapped phase (deg) against log frequency, with the seed's values
    ``marks`` (frequency Hz, label) drawn as dotted vertical lines and each curve's ``flagged``
    lines as red x; a coherence panel below when any curve carries its coherence."""
    plt = pyplot()
    from matplotlib.ticker import FixedLocator, FuncFormatter, MultipleLocator, NullFormatter

    with_coherence = any(c.coherence is not None for c in curves)
    if with_coherence:
        fig, (ax_m, ax_p, ax_c) = plt.subplots(
            3, 1, sharex=True, figsize=(7.0, 7.0), height_ratios=[2, 1, 0.8]
        )
    else:
        fig, (ax_m, ax_p) = plt.subplots(
            2, 1, sharex=True, figsize=(7.0, 5.5), height_ratios=[2, 1]
        )
    lows, highs = [], []
    flagged_said = False
    for c in curves:
        mag = np.abs(c.response)
        db = 20 * np.log10(np.where(mag > 0, mag, np.nan))
        (line,) = ax_m.semilogx(c.frequency_hz, db, c.style, label=c.label)
        if c.std is not None:
            upper = 20 * np.log10(mag + 2 * c.std)
            lower = 20 * np.log10(np.clip(mag - 2 * c.std, mag * 1e-3, None))
            ax_m.fill_between(
                c.frequency_hz,
                lower,
                upper,
                color=line.get_color(),
                alpha=0.25,
                linewidth=0,
                label=f"{c.label}: +/-2 sigma (sensor noise)",
            )
        phase = np.degrees(np.unwrap(np.angle(c.response)))
        ax_p.semilogx(c.frequency_hz, phase, c.style, color=line.get_color())
        if c.coherence is not None:
            ax_c.semilogx(c.frequency_hz, c.coherence, c.style, color=line.get_color())
        if c.flagged is not None and np.any(c.flagged):
            k = np.flatnonzero(c.flagged)
            ax_m.semilogx(
                c.frequency_hz[k],
                db[k],
                "x",
                color="tab:red",
                markersize=5,
                label=None if flagged_said else "x: a line that did not settle",
            )
            flagged_said = True
            ax_p.semilogx(c.frequency_hz[k], phase[k], "x", color="tab:red", markersize=5)
        if np.isfinite(db).any():
            lows.append(np.nanmin(db))
            highs.append(np.nanmax(db))
    if lows:
        lo, hi = min(lows), max(highs)
        pad = max(0.0, MIN_DB_SPAN - (hi - lo)) / 2 + 2.0
        ax_m.set_ylim(lo - pad, hi + pad)
    for f_hz, label in marks:
        for ax in (ax_m, ax_p):
            ax.axvline(
                f_hz, color="0.4", linestyle=":", linewidth=1.0, label=label if ax is ax_m else None
            )
    ax_m.set_title(title)
    ax_m.set_ylabel(db_label(ylabel))
    ax_p.set_ylabel("phase (deg, unwrapped)")
    bottom = ax_p
    if with_coherence:
        ax_c.set_ylabel("coherence")
        ax_c.set_ylim(-0.02, 1.02)
        ax_c.grid(True, which="both", alpha=0.3)
        ax_p.set_xlabel("")
        bottom = ax_c
    bottom.set_xlabel("frequency (Hz)")
    p_lo, p_hi = ax_p.get_ylim()
    if p_hi - p_lo < MIN_PHASE_SPAN_DEG:  # a nearly constant phase is drawn flat too
        mid = 0.5 * (p_lo + p_hi)
        ax_p.set_ylim(mid - MIN_PHASE_SPAN_DEG / 2, mid + MIN_PHASE_SPAN_DEG / 2)
    ax_p.yaxis.set_major_locator(
        MultipleLocator(
            45 if np.ptp(ax_p.get_ylim()) <= 180 else 90 if np.ptp(ax_p.get_ylim()) <= 720 else 180
        )
    )
    # Plain numbers at 1-2-5 steps: matplotlib's default labels the minor ticks of a short log
    # axis in scientific notation, and they overlap.
    f_lo = min(float(np.min(c.frequency_hz)) for c in curves)
    f_hi = max(float(np.max(c.frequency_hz)) for c in curves)
    ticks = [m * 10.0**e for e in range(-2, 5) for m in (1, 2, 5) if f_lo <= m * 10.0**e <= f_hi]
    bottom.xaxis.set_major_locator(FixedLocator(ticks))
    bottom.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
    bottom.xaxis.set_minor_formatter(NullFormatter())
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", alpha=0.3)
    ax_m.legend(loc="best", fontsize=8)
    return fig


def bode_figure(
    path: Path,
    curves: Sequence[Curve],
    *,
    title: str,
    ylabel: str,
    marks: Sequence[tuple[float, str]] = (),
) -> Path:
    """Magnitude (dB) and phase (deg) against log frequency (`bode_axes`), saved as PNG."""
    return save_figure(bode_axes(curves, title=title, ylabel=ylabel, marks=marks), path)


def seed_marks(values_hz, what: str = "seed") -> list[tuple[float, str]]:
    """`bode_figure` marks for the seed's frequencies: one legend entry for all of them."""
    values = [
        float(v) for v in (values_hz if isinstance(values_hz, (list, tuple)) else [values_hz])
    ]
    return [
        (v, f"{what}: {', '.join(f'{x:g}' for x in values)} Hz" if k == 0 else None)
        for k, v in enumerate(values)
    ]


def rel_dev(value: float, reference: float) -> str:
    """Signed relative deviation in percent, as text."""
    if reference == 0 or not math.isfinite(value):
        return "n/a"
    return f"{100.0 * (value - reference) / reference:+.2f} %"


def phase_figure(
    path: Path, frf, frequency_hz, points: Sequence[str], *, title: str, reference: str = "hub:z"
) -> Path:
    """`phase_axes`, saved as PNG."""
    return save_figure(
        phase_axes(frf, frequency_hz, points, title=title, reference=reference), path
    )


def phase_axes(frf, frequency_hz, points: Sequence[str], *, title: str, reference: str = "hub:z"):
    """Phase (deg, unwrapped) of each point's x and z response against the drive, on a log
    frequency axis, each point its own colour and line style (seed Figs 87-92)."""
    plt = pyplot()

    styles = ["-", "--", "-.", ":"]
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7.5, 6.5))
    for ax, axis in zip(axes, "xz"):
        for k, p in enumerate(points):
            phase = np.degrees(np.unwrap(np.angle(frf.response(f"{p}:{axis}", reference))))
            ax.semilogx(frequency_hz, phase, styles[k % len(styles)], linewidth=1.2, label=p)
        ax.set_ylabel(f"phase of {axis} re {reference} (deg)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_title(title)
    axes[0].legend(fontsize=7, ncol=3, loc="lower left")
    axes[1].set_xlabel("frequency (Hz)")
    return fig

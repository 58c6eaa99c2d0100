"""Experimental modal analysis of an FRF file: poles by the least-squares complex frequency
method (LSCF, the PolyMAX family) over a range of model orders, the stable ones picked
automatically from the stability diagram, and residues (shapes) by least-squares frequency
domain fitting (LSFD), with sdypy-EMA doing the fitting; the modal assurance criterion (MAC)
against the twin's modes.

Why sdypy-EMA: of the well-kept Python modal libraries (sdypy-EMA, its port pyema, SDynPy's
PolyPy), it is the one with LSCF, LSFD and a stability computation behind a small API, pure
numpy/scipy (plus tqdm); SDynPy starts Qt on import and brings a large stack, pyema is the same
code under another name. What this module adds is the pole picking a person does on the
stability diagram, made repeatable: a pole counts as physical where stable poles (frequency
within `FREQUENCY_STABILITY`, damping within `DAMPING_STABILITY` of the next lower order) of at
least `MIN_STABLE_ORDERS` model orders gather within `CLUSTER_WIDTH` of each other.
"""

from __future__ import annotations

import contextlib
import io
import math
import warnings
from dataclasses import dataclass, field

import numpy as np

import fbs

from .errors import ConfigError

__all__ = [
    "IdentifiedMode",
    "ModalFit",
    "identify_modes",
    "mac",
    "stability_figure",
    "twin_modes",
    "CLUSTER_WIDTH",
    "MIN_STABLE_ORDERS",
]

#: Relative frequency change between consecutive model orders for a pole to be stable.
FREQUENCY_STABILITY = 0.01
#: Relative damping change between consecutive model orders for a pole to be stable.
DAMPING_STABILITY = 0.1
#: Stable poles within this relative distance of each other are one physical mode.
CLUSTER_WIDTH = 0.01
#: A cluster of stable poles is a mode only if this many model orders hold one.
MIN_STABLE_ORDERS = 5
#: The fit runs over the band widened by this factor each way (within the file's lines): a
#: mode near an edge of a narrow band needs the FRF on both of its sides to be fitted.
BAND_MARGIN = 1.6
#: The highest model order the LSCF fit goes to by default.
DEFAULT_MAX_ORDER = 30


@dataclass(frozen=True)
class IdentifiedMode:
    """One identified mode: natural frequency, damping ratio and its residues per output (the
    shape at the file's outputs for the file's input, complex), and how many orders held it."""

    frequency_hz: float
    damping_ratio: float
    shape: dict[str, complex]
    stable_orders: int

    def as_dict(self) -> dict:
        return {
            "frequency_hz": self.frequency_hz,
            "damping_ratio": self.damping_ratio,
            "stable_orders": self.stable_orders,
            "shape": {k: [v.real, v.imag] for k, v in self.shape.items()},
        }


@dataclass(frozen=True)
class ModalFit:
    """The modes of one FRF column in a band, and the stability diagram they were picked from:
    each model order's pole frequencies and whether each was stable."""

    modes: list[IdentifiedMode]
    band_hz: tuple[float, float]
    input: str
    outputs: tuple[str, ...]
    orders: list[int] = field(default_factory=list)
    pole_frequency_hz: list[np.ndarray] = field(default_factory=list)
    pole_stable: list[np.ndarray] = field(default_factory=list)


def identify_modes(
    frf: fbs.FRF,
    f_min_hz: float,
    f_max_hz: float,
    *,
    input: str | None = None,
    max_order: int = DEFAULT_MAX_ORDER,
) -> ModalFit:
    """The modes of ``frf``'s column ``input`` (default: its only input) in the band, by LSCF
    poles picked from the stability diagram and LSFD residues (sdypy-EMA), fitted over the band
    widened by `BAND_MARGIN`."""
    from sdypy import EMA
    from sdypy.EMA import stabilization

    if input is None:
        if len(frf.inputs) != 1:
            raise ConfigError(f"the FRF has {len(frf.inputs)} inputs; say which ({frf.inputs})")
        input = frf.inputs[0]
    j = frf.input_index([input])[0]
    frf.band(f_min_hz, f_max_hz)  # refused if it holds no line
    band = frf.band(f_min_hz / BAND_MARGIN, f_max_hz * BAND_MARGIN)
    if band.n_freq < 8:
        raise ConfigError(
            f"{band.n_freq} lines in {f_min_hz:g}-{f_max_hz:g} Hz are too few for a modal fit"
        )
    if not (isinstance(max_order, int) and 2 <= max_order <= 200):
        raise ConfigError(f"max_order must be an integer in 2 ... 200; got {max_order!r}")
    H = band.H[:, :, j].T  # (n_outputs, n_freq), as sdypy-EMA takes it
    with _quiet():
        model = EMA.Model(
            frf=H,
            freq=band.frequency_hz,
            lower=float(band.frequency_hz[0]),
            upper=float(band.frequency_hz[-1]),
            pol_order_high=max_order,
            frf_form=frf.quantity,
        )
        model.get_poles("lscf", show_progress=False)
        fn, xi, test_fn, test_xi = stabilization._stabilization(
            model.all_poles,
            model.n_bands * max_order,
            err_fn=FREQUENCY_STABILITY,
            err_xi=DAMPING_STABILITY,
        )
    stable = (test_fn > 0) & (test_xi > 0) & (xi > 0) & (fn > 0)
    orders, freqs, flags = [], [], []
    for k in range(fn.shape[1]):
        present = fn[:, k] > 0
        if present.any():
            orders.append(k + 1)
            freqs.append(fn[present, k].copy())
            flags.append(stable[present, k].copy())
    lo, hi = max(f_min_hz, band.frequency_hz[0]), min(f_max_hz, band.frequency_hz[-1])
    rows, cols = np.nonzero(stable)
    picked = _clusters(fn[rows, cols], xi[rows, cols], cols, lo, hi)
    if not picked:
        return ModalFit([], (lo, hi), input, band.outputs, orders, freqs, flags)
    pole_ind = []
    for _, _, _, (k, f_n, zeta) in picked:
        w = 2 * np.pi * f_n
        pole = complex(-zeta * w, w * math.sqrt(1 - zeta**2))
        order = k + 1  # sdypy-EMA's stability column k holds the poles of all_poles[k + 1]
        pole_ind.append([order, int(np.argmin(np.abs(np.asarray(model.all_poles[order]) - pole)))])
    model.pole_ind = np.asarray(pole_ind, dtype=int)
    with _quiet():
        model.get_constants(method="lsfd", whose_poles="own", FRF_ind="all")
    modes = []
    for m, (_, _, count, (_, f_n, zeta)) in enumerate(picked):
        residues = np.asarray(model.A)[:, m]
        shape = {o: complex(r) for o, r in zip(band.outputs, residues, strict=True)}
        modes.append(IdentifiedMode(float(f_n), float(zeta), shape, count))
    modes.sort(key=lambda q: q.frequency_hz)
    return ModalFit(modes, (lo, hi), input, band.outputs, orders, freqs, flags)


def _clusters(
    freqs: np.ndarray, dampings: np.ndarray, orders: np.ndarray, lo: float, hi: float
) -> list[tuple[float, float, int, tuple[int, float, float]]]:
    """The groups of stable poles (frequency Hz, damping ratio, model order each) within
    `CLUSTER_WIDTH` of each other in the band that at least `MIN_STABLE_ORDERS` orders hold:
    each group's median frequency and damping, its order count, and its pole nearest the median
    (order, frequency, damping), the one the fit reports."""
    keep = (freqs >= lo) & (freqs <= hi)
    freqs, dampings, orders = freqs[keep], dampings[keep], orders[keep]
    if freqs.size == 0:
        return []
    by = np.argsort(freqs, kind="stable")
    freqs, dampings, orders = freqs[by], dampings[by], orders[by]
    groups, start = [], 0
    for k in range(1, freqs.size + 1):
        if k == freqs.size or freqs[k] > freqs[start] * (1 + CLUSTER_WIDTH):
            groups.append((start, k))
            start = k
    out = []
    for a, b in groups:
        count = np.unique(orders[a:b]).size
        if count >= MIN_STABLE_ORDERS:
            median = float(np.median(freqs[a:b]))
            # the pole nearest the group's median (a stray pole of one order does not drag
            # the report), the highest order among equals
            top = a + int(np.lexsort((-orders[a:b], np.abs(freqs[a:b] - median)))[0])
            out.append(
                (
                    float(np.median(freqs[a:b])),
                    float(np.median(dampings[a:b])),
                    int(count),
                    (int(orders[top]), float(freqs[top]), float(dampings[top])),
                )
            )
    return out


@contextlib.contextmanager
def _quiet():
    """sdypy-EMA prints progress and warns on the orders' empty entries: neither is ours."""
    with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
        warnings.simplefilter("ignore")
        with contextlib.redirect_stderr(io.StringIO()):
            yield


def mac(a: np.ndarray, b: np.ndarray) -> float:
    """The modal assurance criterion of two complex shapes on the same DOFs."""
    a, b = np.asarray(a, complex), np.asarray(b, complex)
    denominator = np.vdot(a, a).real * np.vdot(b, b).real
    return float(abs(np.vdot(a, b)) ** 2 / denominator) if denominator > 0 else math.nan


def twin_modes(model, outputs, f_min_hz: float, f_max_hz: float, *, driven: bool = True):
    """The twin's modes in the band as ``[(frequency_hz, damping_ratio, shape)]``, each shape
    the mode's displacement at ``outputs`` (complex, the labels' sensor rows of the
    linearisation): the modes of what the rig measures (``driven``) or the free modes."""
    from .energy import free_modes
    from .measure.labels import output_rows
    from .measure.linear import linearize, load_cell_zeros
    from .model.build import settled_data

    d = settled_data(model)
    shapes = load_cell_zeros(model, d) if driven else free_modes(model, d)
    ss = linearize(model, d)
    maps = [output_rows(model, d, label) for label in outputs]
    out = []
    for s, phi in shapes:
        f = abs(s) / (2 * math.pi)
        if not f_min_hz <= f <= f_max_hz:
            continue
        y = ss.C[:, : model.nv] @ phi
        shape = np.array([(M @ y[rows])[0] for rows, M in maps])
        out.append((float(f), float(-s.real / abs(s)), shape))
    return sorted(out, key=lambda m: m[0])


def stability_figure(path, fit: ModalFit, frf: fbs.FRF, title: str):
    """The stability diagram: each model order's poles (stable filled, others hollow) over the
    band's FRF magnitudes, the picked modes marked."""
    from .study.report import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    for k, f, s in zip(fit.orders, fit.pole_frequency_hz, fit.pole_stable, strict=True):
        inside = (f >= fit.band_hz[0]) & (f <= fit.band_hz[1])
        ax.plot(f[inside & ~s], np.full((inside & ~s).sum(), k), "o", mfc="none", mec="0.6", ms=3)
        ax.plot(f[inside & s], np.full((inside & s).sum(), k), "o", color="tab:blue", ms=3)
    for q in fit.modes:
        ax.axvline(q.frequency_hz, color="tab:red", linestyle=":", linewidth=1.0)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("model order (filled: stable)")
    ax.set_xlim(*fit.band_hz)
    twin = ax.twinx()
    band = frf.band(*fit.band_hz)
    j = frf.input_index([fit.input])[0]
    for i, o in enumerate(band.outputs):
        twin.semilogy(band.frequency_hz, np.abs(band.H[:, i, j]), linewidth=1.0, label=o)
    twin.set_ylabel(f"|{frf.quantity}|")
    twin.legend(loc="upper right", fontsize=7)
    ax.set_title(title)
    return save_figure(fig, path)

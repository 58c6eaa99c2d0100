"""The FRF container shared by `rig` (which produces FRFs) and `fbs` (which consumes them).

Conventions
-----------
* Harmonic time dependence ``e^{+j omega t}``: a damped SDOF receptance is
  ``1 / (k - m omega^2 + j omega c)``, so a passive receptance has a negative imaginary part.
* ``H`` has shape ``(n_freq, n_out, n_in)``: frequency first, so batched ``numpy.linalg``
  acts on the last two axes.
* DOF labels are strings such as ``"hub:z"``; ``outputs`` label the response DOFs (rows),
  ``inputs`` the excitation DOFs (columns).
* Quantities: ``receptance`` (displacement/force, m/N), ``mobility`` (velocity/force, m/(N s))
  and ``accelerance`` (acceleration/force, 1/kg). Rotational DOFs carry rad and N m instead.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from .errors import FrequencyAxisError, LabelError, NonFiniteError, QuantityError, ShapeError

__all__ = ["FRF", "QUANTITIES", "UNITS"]

QUANTITIES = ("receptance", "mobility", "accelerance")

#: Units of a translational FRF of each quantity.
UNITS = {"receptance": "m/N", "mobility": "m/(N s)", "accelerance": "m/(N s^2)"}

#: Power of (j omega) that turns a receptance into each quantity.
_ORDER = {"receptance": 0, "mobility": 1, "accelerance": 2}


def check_labels(name: str, labels: Iterable[str]) -> tuple[str, ...]:
    """``labels`` as a tuple of unique non-empty strings; `LabelError` naming ``name`` otherwise."""
    if isinstance(labels, str):
        raise LabelError(f"{name} must be a sequence of labels, got the string {labels!r}")
    out = tuple(labels)
    seen: set[str] = set()
    for label in out:
        if not isinstance(label, str) or not label:
            raise LabelError(f"{name} holds {label!r}; every label must be a non-empty string")
        if label in seen:
            raise LabelError(f"{name} has duplicate label {label!r}")
        seen.add(label)
    return out


def check_quantity(name: str, quantity: str) -> str:
    """Return ``quantity`` if it is one of `QUANTITIES`, else raise `QuantityError`."""
    if quantity not in QUANTITIES:
        raise QuantityError(
            f"{name} must be one of {', '.join(repr(q) for q in QUANTITIES)}; got {quantity!r}"
        )
    return quantity


class FRF:
    """A matrix of frequency response functions on labelled DOFs.

    Parameters
    ----------
    frequency_hz : (n_freq,) float
        Strictly increasing, finite, non-negative frequencies in Hz.
    H : (n_freq, n_out, n_in) complex
        ``H[k, i, j]`` is the response at ``outputs[i]`` to a unit excitation at ``inputs[j]``
        at ``frequency_hz[k]``.
    outputs, inputs : sequence of str
        Unique DOF labels of the rows and columns of ``H``.
    quantity : {"receptance", "mobility", "accelerance"}

    The arrays are copied and made read-only, so an FRF never changes after construction.
    """

    __slots__ = ("frequency_hz", "H", "outputs", "inputs", "quantity")

    def __init__(
        self,
        frequency_hz: Sequence[float] | np.ndarray,
        H: np.ndarray,
        outputs: Sequence[str],
        inputs: Sequence[str],
        quantity: str = "receptance",
    ) -> None:
        f = np.array(frequency_hz, dtype=float)
        if f.ndim != 1 or f.size == 0:
            raise ShapeError(f"frequency_hz must be a non-empty 1-D array; got shape {f.shape}")
        if not np.all(np.isfinite(f)):
            bad = int(np.flatnonzero(~np.isfinite(f))[0])
            raise NonFiniteError(f"frequency_hz holds {f[bad]} at line {bad}")
        if f[0] < 0:
            raise FrequencyAxisError(f"frequency_hz must be non-negative; line 0 is {f[0]} Hz")
        steps = np.diff(f)
        if np.any(steps <= 0):
            k = int(np.flatnonzero(steps <= 0)[0]) + 1
            raise FrequencyAxisError(
                f"frequency_hz must be strictly increasing; line {k} ({f[k]} Hz) "
                f"follows {f[k - 1]} Hz"
            )
        outputs_t = check_labels("outputs", outputs)
        inputs_t = check_labels("inputs", inputs)
        h = np.array(H, dtype=complex)
        expected = (f.size, len(outputs_t), len(inputs_t))
        if h.shape != expected:
            raise ShapeError(f"H must have shape (n_freq, n_out, n_in) = {expected}; got {h.shape}")
        finite = np.isfinite(h)
        if not finite.all():
            k, i, j = (int(v[0]) for v in np.nonzero(~finite))
            raise NonFiniteError(
                f"H has {int((~finite).sum())} non-finite values; first at line {k} "
                f"({f[k]} Hz), output {outputs_t[i]!r}, input {inputs_t[j]!r}"
            )
        f.setflags(write=False)
        h.setflags(write=False)
        self.frequency_hz = f
        self.H = h
        self.outputs = outputs_t
        self.inputs = inputs_t
        self.quantity = check_quantity("quantity", quantity)

    # ------------------------------------------------------------------ basic properties
    @property
    def n_freq(self) -> int:
        return self.frequency_hz.size

    @property
    def omega(self) -> np.ndarray:
        """Angular frequency in rad/s, shape (n_freq,)."""
        return 2.0 * np.pi * self.frequency_hz

    @property
    def is_square(self) -> bool:
        """True when outputs and inputs are the same labels in the same order."""
        return self.outputs == self.inputs

    def __repr__(self) -> str:
        return (
            f"FRF({self.quantity}, {self.n_freq} lines {self.frequency_hz[0]:g}-"
            f"{self.frequency_hz[-1]:g} Hz, outputs={list(self.outputs)}, "
            f"inputs={list(self.inputs)})"
        )

    def replace(self, H: np.ndarray | None = None, **changes) -> FRF:
        """A copy with ``H`` and/or other constructor arguments replaced."""
        args = dict(
            frequency_hz=self.frequency_hz,
            H=self.H if H is None else H,
            outputs=self.outputs,
            inputs=self.inputs,
            quantity=self.quantity,
        )
        args.update(changes)
        return FRF(**args)

    # ------------------------------------------------------------------ indexing
    def output_index(self, labels: Iterable[str], *, name: str = "outputs") -> np.ndarray:
        """Row indices of ``labels``; raises `LabelError` naming the unknown label."""
        return _index(self.outputs, labels, f"{name}", "output")

    def input_index(self, labels: Iterable[str], *, name: str = "inputs") -> np.ndarray:
        """Column indices of ``labels``; raises `LabelError` naming the unknown label."""
        return _index(self.inputs, labels, f"{name}", "input")

    def select(
        self, outputs: Sequence[str] | None = None, inputs: Sequence[str] | None = None
    ) -> FRF:
        """The sub-matrix on ``outputs`` x ``inputs`` (None keeps all), in the order given."""
        outs = self.outputs if outputs is None else check_labels("outputs", outputs)
        ins = self.inputs if inputs is None else check_labels("inputs", inputs)
        rows = self.output_index(outs)
        cols = self.input_index(ins)
        return FRF(self.frequency_hz, self.H[:, rows][:, :, cols], outs, ins, self.quantity)

    def response(self, output: str, input: str) -> np.ndarray:
        """The single FRF ``H[:, output, input]`` as a (n_freq,) complex array."""
        i = self.output_index([output], name="output")[0]
        j = self.input_index([input], name="input")[0]
        return self.H[:, i, j]

    # ------------------------------------------------------------------ frequency axis
    def band(self, f_min: float, f_max: float) -> FRF:
        """The lines with ``f_min <= f <= f_max`` (Hz); refused if the band holds none."""
        if not (np.isfinite(f_min) and np.isfinite(f_max) and f_min <= f_max):
            raise FrequencyAxisError(
                f"a band needs finite f_min <= f_max; got {f_min} to {f_max} Hz"
            )
        keep = (self.frequency_hz >= f_min) & (self.frequency_hz <= f_max)
        if not keep.any():
            raise FrequencyAxisError(
                f"no line in {f_min:g}-{f_max:g} Hz: this FRF's lines span "
                f"{self.frequency_hz[0]:g}-{self.frequency_hz[-1]:g} Hz"
            )
        return FRF(self.frequency_hz[keep], self.H[keep], self.outputs, self.inputs, self.quantity)

    def interpolated(self, frequency_hz: Sequence[float] | np.ndarray) -> FRF:
        """This FRF on another axis, by linear interpolation of its real and imaginary parts
        between neighbouring lines (fine enough lines for the peaks they hold: interpolation
        does not restore a resonance the lines step over); refused outside its lines."""
        f = np.array(frequency_hz, dtype=float)
        axis = self.frequency_hz
        if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)):
            raise FrequencyAxisError("interpolation needs a non-empty 1-D axis of finite lines")
        outside = (f < axis[0]) | (f > axis[-1])
        if outside.any():
            bad = float(f[np.flatnonzero(outside)[0]])
            raise FrequencyAxisError(
                f"cannot interpolate at {bad:g} Hz: this FRF's lines span {axis[0]:g}-{axis[-1]:g} Hz "
                "(no extrapolation)"
            )
        if axis.size == 1:
            return FRF(
                f, np.repeat(self.H, f.size, axis=0), self.outputs, self.inputs, self.quantity
            )
        k = np.clip(np.searchsorted(axis, f, side="right") - 1, 0, axis.size - 2)
        w = ((f - axis[k]) / (axis[k + 1] - axis[k]))[:, None, None]
        H = (1.0 - w) * self.H[k] + w * self.H[k + 1]
        return FRF(f, H, self.outputs, self.inputs, self.quantity)

    # ------------------------------------------------------------------ quantity
    def to(self, quantity: str) -> FRF:
        """The same FRF as receptance, mobility or accelerance (factors of j omega).

        Converting to a lower derivative order divides by ``j omega`` and is refused at 0 Hz.
        """
        check_quantity("quantity", quantity)
        power = _ORDER[quantity] - _ORDER[self.quantity]
        if power == 0:
            return self
        if power < 0 and self.frequency_hz[0] == 0.0:
            raise FrequencyAxisError(
                f"cannot convert {self.quantity} to {quantity} at 0 Hz (line 0): "
                "it divides by j*omega"
            )
        factor = (1j * self.omega) ** power
        return FRF(
            self.frequency_hz, self.H * factor[:, None, None], self.outputs, self.inputs, quantity
        )

    # ------------------------------------------------------------------ comparisons
    def check_compatible(self, other: FRF, names: tuple[str, str] = ("first", "second")) -> None:
        """Raise unless ``other`` has the same frequency axis and quantity as this FRF."""
        check_same_axis(self, other, names)
        if self.quantity != other.quantity:
            raise QuantityError(
                f"quantity differs: {names[0]} is {self.quantity!r}, {names[1]} is {other.quantity!r}"
            )


def _index(have: tuple[str, ...], labels: Iterable[str], name: str, kind: str) -> np.ndarray:
    position = {label: k for k, label in enumerate(have)}
    out = []
    for label in labels:
        if label not in position:
            raise LabelError(
                f"{name} label {label!r} is not an {kind} of this FRF "
                f"({kind}s: {', '.join(repr(h) for h in have)})"
            )
        out.append(position[label])
    return np.array(out, dtype=int)


def check_same_axis(a: FRF, b: FRF, names: tuple[str, str]) -> None:
    """Raise `FrequencyAxisError` unless ``a`` and ``b`` share their frequency lines exactly."""
    if a.n_freq != b.n_freq:
        raise FrequencyAxisError(
            f"frequency axes differ: {names[0]} has {a.n_freq} lines, {names[1]} {b.n_freq}"
        )
    differ = a.frequency_hz != b.frequency_hz
    if differ.any():
        k = int(np.flatnonzero(differ)[0])
        raise FrequencyAxisError(
            f"frequency axes differ: {names[0]} and {names[1]} have {a.n_freq} lines but differ "
            f"at line {k} ({a.frequency_hz[k]} Hz vs {b.frequency_hz[k]} Hz)"
        )

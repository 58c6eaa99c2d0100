"""Validation errors of the `fbs` package.

Every error is a `ValueError` subclass whose message names the argument and the offending
value, so that a caller can tell at a glance what to fix.
"""

from __future__ import annotations

__all__ = [
    "FBSError",
    "ShapeError",
    "NonFiniteError",
    "FrequencyAxisError",
    "LabelError",
    "QuantityError",
    "InterfaceError",
]


class FBSError(ValueError):
    """Base class of all input errors raised by `fbs`."""


class ShapeError(FBSError):
    """An array has the wrong number of dimensions or the wrong size."""


class NonFiniteError(FBSError):
    """An array holds NaN or infinite values."""


class FrequencyAxisError(FBSError):
    """A frequency axis is not strictly increasing, or two FRFs have different axes."""


class LabelError(FBSError):
    """A DOF label is unknown, duplicated or malformed."""


class QuantityError(FBSError):
    """An FRF quantity is unknown, or two FRFs carry different quantities."""


class InterfaceError(FBSError):
    """An interface definition is inconsistent (e.g. violates Eq 63, N_C >= N_E >= n_c)."""

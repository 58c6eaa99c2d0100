"""fbs: frequency based substructuring (coupling and decoupling of FRFs).

Pure numpy/scipy (`read_uff` imports pyuff when called); imports neither mujoco nor `rig`. See
the seed's §2.1 for the theory.
"""

from . import analytic
from .coupling import couple
from .decoupling import METHODS, decouple
from .errors import (
    FBSError,
    FrequencyAxisError,
    InterfaceError,
    LabelError,
    NonFiniteError,
    QuantityError,
    ShapeError,
)
from .frf import FRF, QUANTITIES, UNITS
from .linalg import DEFAULT_RCOND, Diagnostics, truncated_pinv
from .uff import read_uff, read_uff_coherence

__version__ = "0.1.0"

__all__ = [
    "FRF",
    "QUANTITIES",
    "UNITS",
    "couple",
    "decouple",
    "METHODS",
    "analytic",
    "DEFAULT_RCOND",
    "Diagnostics",
    "truncated_pinv",
    "read_uff",
    "read_uff_coherence",
    "FBSError",
    "FrequencyAxisError",
    "InterfaceError",
    "LabelError",
    "NonFiniteError",
    "QuantityError",
    "ShapeError",
]

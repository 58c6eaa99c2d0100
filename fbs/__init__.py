"""fbs: frequency based substructuring (coupling and decoupling of FRFs).

Pure numpy/scipy; imports neither mujoco nor `rig`. See the seed's §2.1 for the theory.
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
    "FBSError",
    "FrequencyAxisError",
    "InterfaceError",
    "LabelError",
    "NonFiniteError",
    "QuantityError",
    "ShapeError",
]

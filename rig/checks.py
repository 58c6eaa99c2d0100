"""Self-checks of the twin shared by the tests and `experiments/model_checks.py`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import fbs

from .assembly import build
from .linear import linear_frf

#: What the wheel bearing transmits between tire and upright: all but the spin moment.
HUB_INTERFACE = ("hub:x", "hub:y", "hub:z", "hub:rx", "hub:rz")


@dataclass(frozen=True)
class Additivity:
    assembled: fbs.FRF  # outputs HUB_INTERFACE + sprung:z, inputs HUB_INTERFACE
    tire: fbs.FRF
    suspension: fbs.FRF
    coupled: fbs.FRF  # tire + suspension on HUB_INTERFACE, in the assembled's order

    @property
    def error(self) -> np.ndarray:
        """Per entry: max |coupled - assembled| / max |assembled| over the frequency axis."""
        return np.abs(self.coupled.H - self.assembled.H).max(axis=0) / np.abs(self.assembled.H).max(axis=0)


def hub_additivity(frequency_hz, tire: str = "stock") -> Additivity:
    """Linearised tire alone (dead load) + suspension alone (dead load), coupled on the full hub
    interface, against the linearised assembled car with the same tire (receptances)."""
    hub = list(HUB_INTERFACE)
    outs = hub + ["sprung:z"]
    A = build("assembled", excitation="virtual", friction=False, tire=tire)
    T = build("tire_only", excitation="virtual", tire=tire)
    S = build("suspension_only", support="dead_load", friction=False)
    YA = linear_frf(A, inputs=hub, outputs=outs, frequency_hz=frequency_hz)
    YT = linear_frf(T, inputs=hub, outputs=hub, frequency_hz=frequency_hz)
    YS = linear_frf(S, inputs=hub, outputs=outs, frequency_hz=frequency_hz)
    coupled = fbs.couple(YT, YS, interface=hub).select(YA.outputs, YA.inputs)
    return Additivity(YA, YT, YS, coupled)

"""Self-checks of the twin shared by the tests and `experiments/model_checks.py`."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

import fbs

from .assembly import build
from .linear import linear_frf, linearize

def _eigen(m: mujoco.MjModel):
    """(settled data, linearisation, continuous-time eigenvalues s, eigenvectors V) of the
    friction-free twin about its settled state."""
    from .assembly import settled_data

    d = settled_data(m)
    ss = linearize(m, d)
    lam, V = np.linalg.eig(ss.A)
    return d, ss, np.log(lam.astype(complex)) / ss.timestep, V


def linear_modes(m: mujoco.MjModel, f_max_hz: float = 70.0) -> list[tuple[float, float, float]]:
    """(natural frequency Hz, damping ratio, bearing share) of each mode of the friction-free
    twin below ``f_max_hz``, ascending; the share is the bearing's part of the mode shape."""
    _, _, s, V = _eigen(m)
    b = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "bearing")]
    out = []
    for k in range(s.size):
        fk = abs(s[k]) / (2 * math.pi)
        if s[k].imag > 0 and fk < f_max_hz:
            out.append((fk, -s[k].real / abs(s[k]), abs(V[b, k]) / np.linalg.norm(V[: m.nv, k])))
    return sorted(out)


@dataclass(frozen=True)
class ModeVisibility:
    frequency_hz: float
    damping_ratio: float
    peak_receptance_m_per_n: float  # the mode's own contribution at its resonance, |c v||w b| / (|Re s| T)


def mode_visibility(m: mujoco.MjModel, *, input: str, output: str = "hub:z", f_max_hz: float = 70.0) -> list[ModeVisibility]:
    """How strongly each mode below ``f_max_hz`` shows in one FRF of the friction-free twin.

    From the discrete linearisation's eigen-decomposition A = V diag(lambda) V^-1: mode k adds
    (C v_k)(w_k B) / (z - lambda_k) to the FRF, whose size at resonance is about
    |C v_k||w_k B| / (|Re s_k| T). A mode can sit in band and still not show as a peak when
    this is small next to the FRF's level there (the seed's 10-20 Hz question).
    """
    from .linear import _input_weights, _output_rows

    d, ss, s, V = _eigen(m)
    mujoco.mj_forward(m, d)
    b = np.linalg.inv(V) @ (ss.B @ _input_weights(m, d, input))
    rows, M = _output_rows(m, d, output)
    c = (M @ (ss.C[rows] @ V))[0]
    out = []
    for k in range(s.size):
        fk = abs(s[k]) / (2 * math.pi)
        if s[k].imag > 0 and fk < f_max_hz:
            out.append(ModeVisibility(fk, -s[k].real / abs(s[k]), float(abs(c[k] * b[k]) / (abs(s[k].real) * ss.timestep))))
    return sorted(out, key=lambda q: q.frequency_hz)


def first_vertical_mode(modes) -> tuple[float, float, float]:
    """The first vertical mode among `linear_modes`: the largest bearing share below 25 Hz."""
    low = [q for q in modes if q[0] < 25.0]
    return max(low, key=lambda q: q[2]) if low else (float("nan"), float("nan"), 0.0)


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

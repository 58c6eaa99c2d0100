"""Linearised FRFs of a rig configuration, from `mujoco.mjd_transitionFD` about its equilibrium.

The linearisation is of MuJoCo's own discrete-time step map,

    x_{k+1} = A x_k + B u_k,    y_k = C x_k + D u_k,

so the FRF is evaluated at ``z = exp(j omega T)``: ``H = C (z I - A)^-1 B + D``. It is only
meaningful for friction-free configurations (``friction=False``): a sliding bearing is not smooth.
DOF labels are those of `rig.measure.labels`.

Outputs are computed as receptances from the position and orientation sensors (the states
themselves) and converted with `fbs.FRF.to`, so every quantity is consistent with the others.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
import scipy.linalg

import fbs

from ..errors import ConfigError, LabelError
from ..model.bearing import has_dry_friction
from ..model.build import settled_data
from ..model.equilibrium import transition_fd
from ..model.fixtures import DRIVE_POINT_TEXT
from .labels import actuator, find, input_weights, output_rows

__all__ = [
    "StateSpace",
    "STUCK_EPS",
    "linearize",
    "linearize_at_rest",
    "linear_frf",
    "measured_frf",
    "measured_hub_z",
    "transfer",
    "load_cell_force_rows",
    "load_cell_direction_z",
    "load_cell_zeros",
    "drive_point_label",
]


@dataclass(frozen=True)
class StateSpace:
    """Discrete-time linear model about an equilibrium (tangent-space state, 2 nv + na)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    timestep: float


def linearize(
    model: mujoco.MjModel,
    data: mujoco.MjData | None = None,
    *,
    eps: float = 1e-5,
    stuck: bool = False,
) -> StateSpace:
    """Centred finite-difference linearisation of the step map about ``data`` (default: settled).

    A model with dry friction (the bearing's yielding spring, `rig.model.bearing.has_dry_friction`)
    is refused unless ``stuck``: then it is linearised as it is at rest, every friction element
    stuck (its force inside the breakaway limit), which holds for a small enough ``eps`` (the
    breakaway is far off) and says nothing about sliding. The bearing's stuck limit is the
    friction-free twin itself."""
    if has_dry_friction(model) and not stuck:
        raise ConfigError(
            "the model has bearing friction (a yielding bearing spring): linearise the friction-free twin, "
            "rig.build(..., friction=False), or pass stuck=True for its stuck limit"
        )
    d = settled_data(model) if data is None else data
    nx = 2 * model.nv + model.na
    A = np.zeros((nx, nx))
    B = np.zeros((nx, model.nu))
    C = np.zeros((model.nsensordata, nx))
    D = np.zeros((model.nsensordata, model.nu))
    transition_fd(model, d, eps, A, B, C, D)
    return StateSpace(A, B, C, D, float(model.opt.timestep))


#: The finite-difference step of the stuck linearisation (state units): small enough that no
#: dry-friction element reaches its breakaway force, large enough to stay above round-off. A
#: friction-free model takes `linearize`'s own step.
STUCK_EPS = 1e-6


def linearize_at_rest(model: mujoco.MjModel, data: mujoco.MjData | None = None) -> StateSpace:
    """The model linearised at rest: a friction-free one as it is, a frictional one in its stuck
    limit (every dry-friction element stuck, step `STUCK_EPS`): what a small test starts from."""
    if has_dry_friction(model):
        return linearize(model, data, eps=STUCK_EPS, stuck=True)
    return linearize(model, data)


def transfer(
    ss: StateSpace, frequency_hz: np.ndarray, rows: np.ndarray, cols: np.ndarray
) -> np.ndarray:
    """``(C (zI - A)^-1 B + D)[rows][:, cols]`` at ``z = e^{j 2 pi f T}``, shape (n_freq, n_rows, n_cols).

    Solved line by line (batched), not by eigendecomposition: rigid-body and repeated modes make
    ``A`` defective, and its eigenvectors would then lose accuracy.
    """
    return ss.C[rows] @ state_response(ss, frequency_hz, ss.B[:, cols]) + ss.D[rows][:, cols][None]


def state_response(ss: StateSpace, frequency_hz: np.ndarray, inputs: np.ndarray) -> np.ndarray:
    """``(zI - A)^-1 inputs`` at ``z = e^{j 2 pi f T}``: the complex state amplitude per unit of
    each column of ``inputs`` (n_state, k), shape (n_freq, n_state, k); solved line by line in
    batches, as `transfer` needs it."""
    f = np.asarray(frequency_hz, float)
    z = np.exp(2j * np.pi * f * ss.timestep)
    n = ss.A.shape[0]
    out = np.empty((f.size, n, inputs.shape[1]), dtype=complex)
    for start in range(0, f.size, 256):
        zz = z[start : start + 256]
        M = zz[:, None, None] * np.eye(n)[None] - ss.A[None]
        out[start : start + 256] = np.linalg.solve(
            M, np.broadcast_to(inputs, (zz.size,) + inputs.shape)
        )
    return out


def linear_frf(
    model: mujoco.MjModel,
    *,
    inputs: Sequence[str],
    outputs: Sequence[str],
    frequency_hz: Sequence[float] | np.ndarray,
    quantity: str = "receptance",
    data: mujoco.MjData | None = None,
    eps: float = 1e-5,
    stuck: bool = False,
) -> fbs.FRF:
    """Linearised FRF of a friction-free configuration on labelled DOFs (or, ``stuck``, of a
    frictional one in its stuck limit, as `linearize` takes it).

    Parameters
    ----------
    model : from `rig.build` with ``friction=False``.
    inputs : labels of ideal actuators, e.g. ``"hub:z"`` (force), ``"hub:rx"`` (moment), ``"shaker"``.
    outputs : labels ``"<point>:<axis>"``, e.g. ``"hub:z"``, ``"sprung:z"``, ``"hub:ry"``.
    frequency_hz : (n_freq,) strictly increasing, below the Nyquist frequency 1 / (2 T).
    quantity : receptance, mobility or accelerance of the returned FRF.
    data : the state to linearise about (default: the settled equilibrium).
    eps : finite-difference step of `linearize` (state units). Smaller steps meet round-off
        (the tire's 10 km anchor struts carry lengths of 1e4 m), larger ones the kinks of the
        tire's piecewise-linear static curve (about 0.2 mm from the static point, see
        `rig.model.tire.centred_range_mm`); ``experiments/investigations/model_checks.py`` shows the trade.
    """
    f = np.asarray(frequency_hz, float)
    nyquist = 0.5 / model.opt.timestep
    if f.size and f.max() >= nyquist:
        raise ConfigError(
            f"frequency_hz reaches {f.max()} Hz; the timestep resolves only below {nyquist} Hz"
        )
    d = settled_data(model) if data is None else data
    ss = linearize(model, d, eps=eps, stuck=stuck)
    mujoco.mj_forward(model, d)
    maps = [output_rows(model, d, label) for label in outputs]
    rows = np.concatenate([r for r, _ in maps])
    W = np.stack([input_weights(model, d, label) for label in inputs], axis=1)  # (nu, n_in)
    ss = StateSpace(ss.A, ss.B @ W, ss.C, ss.D @ W, ss.timestep)
    raw = transfer(ss, f, rows, np.arange(len(inputs)))
    H = np.empty((f.size, len(outputs), len(inputs)), dtype=complex)
    start = 0
    for k, (r, M) in enumerate(maps):
        H[:, k, :] = (M @ raw[:, start : start + r.size, :])[:, 0, :]
        start += r.size
    return fbs.FRF(f, H, outputs, inputs, "receptance").to(quantity)


def load_cell_force_rows(
    model: mujoco.MjModel, data: mujoco.MjData | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Sensor rows and weights giving the load-cell force on the structure along +z: the force
    in the stinger's axial spring or in the wire, ``k (L - L0) + c dL/dt`` from its length and
    rate sensors (the stinger's push, the wire's tension), times the z component of its
    direction at the settled state (or ``data``)."""
    for element in ("stinger", "wire"):
        t = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, element)
        if t < 0:
            continue
        length = find(model, mujoco.mjtObj.mjOBJ_SENSOR, f"len:{element}")
        rate = find(model, mujoco.mjtObj.mjOBJ_SENSOR, f"rate:{element}")
        # Tendon force is -k dL - c dL/dt (positive pushes the ends apart, i.e. onto the
        # structure for the stinger); the wire pulls, so its reading is the tension.
        sign = -1.0 if element == "stinger" else 1.0
        rows = np.array([model.sensor_adr[length], model.sensor_adr[rate]])
        return rows, sign * load_cell_direction_z(model, data) * np.array(
            [model.tendon_stiffness[t], model.tendon_damping[t]]
        )
    raise LabelError("this configuration has no load cell (no stinger or wire)")


def load_cell_zeros(
    model: mujoco.MjModel, data: mujoco.MjData | None = None
) -> list[tuple[complex, np.ndarray]]:
    """``(s, shape)`` of each pole of what the rig measures (response / load-cell force), upper
    half-plane: the structure beyond the load cell, driven by a known force, whose modes are the
    zeros of the load-cell force's FRF to the shaker coil (the shaker's own dynamics drop out,
    which is why an analyser divides by the load cell). From the generalised eigenproblem of the
    friction-free linearisation's Rosenbrock pencil; ``s`` in rad/s, ``shape`` the (nv,) tangent
    displacement (complex, unnormalised)."""
    d = settled_data(model) if data is None else data
    ss = linearize(model, d)
    rows, w = load_cell_force_rows(model, d)
    a = actuator(model, "shaker", "shaker")
    n = ss.A.shape[0]
    pencil = np.block(
        [[ss.A, ss.B[:, [a]]], [(w @ ss.C[rows])[None], (w @ ss.D[rows][:, [a]])[None]]]
    )
    lhs = np.zeros_like(pencil)
    lhs[:n, :n] = np.eye(n)
    lam, vectors = scipy.linalg.eig(pencil, lhs)
    out = []
    for k in np.flatnonzero(np.isfinite(lam) & (np.abs(lam) > 1e-12)):
        s = np.log(complex(lam[k])) / ss.timestep
        if s.imag > 0:
            out.append((s, vectors[: model.nv, k]))
    return out


def load_cell_direction_z(model: mujoco.MjModel, data: mujoco.MjData | None = None) -> float:
    """Vertical component of the force a positive load-cell reading puts on the structure.

    The stinger's reading is its push (along the stinger, from the shaker to the structure); the
    wire's is its tension (along the wire, towards the shaker). From below the stinger pushes up
    (+1) and the wire pulls down (-1); the overhead wire pulls up (+1).
    """
    d = settled_data(model) if data is None else data
    for element, sign in (("stinger", 1.0), ("wire", -1.0)):
        t = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, element)
        if t < 0:
            continue
        adr = model.tendon_adr[t]
        drive, target = (
            d.site_xpos[model.wrap_objid[adr + k]] for k in (0, model.tendon_num[t] - 1)
        )
        return float(sign * (target - drive)[2] / np.linalg.norm(target - drive))
    raise LabelError("this configuration has no load cell (no stinger or wire)")


def measured_hub_z(model: mujoco.MjModel, frequency_hz, quantity: str = "receptance") -> fbs.FRF:
    """`measured_frf` of hub z on a shaker-driven hub: the 1x1 hub:z / hub:z FRF that
    substructuring on the seed's vertical-only interface couples and decouples."""
    label = drive_point_label(model)
    if label != "hub:z":
        raise LabelError(
            f"measured_hub_z needs the shaker on the hub; this configuration drives {label}"
        )
    return measured_frf(model, outputs=["hub:z"], frequency_hz=frequency_hz, quantity=quantity)


def measured_frf(
    model: mujoco.MjModel,
    *,
    outputs: Sequence[str],
    frequency_hz: Sequence[float] | np.ndarray,
    quantity: str = "accelerance",
    data: mujoco.MjData | None = None,
) -> fbs.FRF:
    """What the rig measures, linearised: response per load-cell force, driving the shaker.

    Each output's FRF to the shaker coil force divided by the load-cell force's FRF to it, as
    an analyser computes response / force. The force is the load cell's reading as a force on
    the structure along +z (`load_cell_force_rows`: a wire pulling from below reads a downward
    force), so FRFs measured through a stinger or a wire are per the same force and combine in
    FBS. The input label is the driven point's z (`drive_point_label`, ``"hub:z"`` on the car).
    """
    f = np.asarray(frequency_hz, float)
    d = settled_data(model) if data is None else data
    ss = linearize(model, d)
    mujoco.mj_forward(model, d)
    shaker = actuator(model, "shaker", "shaker")
    maps = [output_rows(model, d, label) for label in outputs]
    rows = np.concatenate([r for r, _ in maps])
    lc_rows, lc_w = load_cell_force_rows(model, d)
    raw = transfer(ss, f, np.concatenate([rows, lc_rows]), np.array([shaker]))
    force = raw[:, rows.size :, 0] @ lc_w
    H = np.empty((f.size, len(outputs), 1), dtype=complex)
    start = 0
    for k, (r, M) in enumerate(maps):
        H[:, k, 0] = (M @ raw[:, start : start + r.size, :])[:, 0, 0] / force
        start += r.size
    return fbs.FRF(f, H, outputs, [drive_point_label(model)], "receptance").to(quantity)


def drive_point_label(model: mujoco.MjModel) -> str:
    """The input label of a shaker-driven FRF: the driven point's z (``"hub:z"``, ``"plate:z"``)."""
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, DRIVE_POINT_TEXT)
    if i < 0:
        raise LabelError("this configuration has no shaker (no stinger or wire drives it)")
    adr, size = model.text_adr[i], model.text_size[i]
    return model.text_data[adr : adr + size - 1].decode() + ":z"

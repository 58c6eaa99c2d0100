"""Linearised FRFs of a rig configuration, from `mujoco.mjd_transitionFD` about its equilibrium.

The linearisation is of MuJoCo's own discrete-time step map,

    x_{k+1} = A x_k + B u_k,    y_k = C x_k + D u_k,

so the FRF is evaluated at ``z = exp(j omega T)``: ``H = C (z I - A)^-1 B + D``. It is only
meaningful for friction-free configurations (``friction=False``): frictionloss is not smooth.

DOF labels are ``"<point>:<axis>"`` with axis in x, y, z (translation, m) or rx, ry, rz
(rotation, rad, about the axes of `rotation_axes`: at the hub, perpendicular to and along the
axle). Points are the sensor sites of the model:
``hub``, ``sprung``, ``unsprung``, ``lca_chassis_front``, ... (a ``pos:<point>`` sensor gives
the translations, a ``quat:<point>`` sensor the rotations). Input labels name the ideal
actuators ``f:<point>:<axis>`` (force in N or moment in N m), or ``shaker`` (coil force).

Outputs are computed as receptances from the position and orientation sensors (the states
themselves) and converted with `fbs.FRF.to`, so every quantity is consistent with the others.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

import fbs

from .assembly import settled_data

__all__ = ["StateSpace", "linearize", "linear_frf", "measured_frf", "measured_hub_z", "transfer", "LabelError"]

TRANSLATIONS = ("x", "y", "z")
ROTATIONS = ("rx", "ry", "rz")
_PREFERRED_PREFIXES = ("corner/", "tire/", "", "shaker/", "stinger/", "support/")


class LabelError(ValueError):
    """An input or output label that the model does not provide."""


@dataclass(frozen=True)
class StateSpace:
    """Discrete-time linear model about an equilibrium (tangent-space state, 2 nv + na)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    timestep: float


def linearize(model: mujoco.MjModel, data: mujoco.MjData | None = None, *, eps: float = 1e-5) -> StateSpace:
    """Centred finite-difference linearisation of the step map about ``data`` (default: settled)."""
    if np.any(model.dof_frictionloss > 0):
        raise ValueError(
            "the model has bearing friction (frictionloss > 0): linearise the friction-free twin, "
            "rig.build(..., friction=False)"
        )
    d = settled_data(model) if data is None else data
    nx = 2 * model.nv + model.na
    A = np.zeros((nx, nx))
    B = np.zeros((nx, model.nu))
    C = np.zeros((model.nsensordata, nx))
    D = np.zeros((model.nsensordata, model.nu))
    mujoco.mjd_transitionFD(model, d, eps, True, A, B, C, D)
    return StateSpace(A, B, C, D, float(model.opt.timestep))


def transfer(ss: StateSpace, frequency_hz: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """``(C (zI - A)^-1 B + D)[rows][:, cols]`` at ``z = e^{j 2 pi f T}``, shape (n_freq, n_rows, n_cols).

    Solved line by line (batched), not by eigendecomposition: rigid-body and repeated modes make
    ``A`` defective, and its eigenvectors would then lose accuracy.
    """
    f = np.asarray(frequency_hz, float)
    z = np.exp(2j * np.pi * f * ss.timestep)
    n = ss.A.shape[0]
    Bc = ss.B[:, cols]
    Cr = ss.C[rows]
    out = np.empty((f.size, len(rows), len(cols)), dtype=complex)
    for start in range(0, f.size, 256):
        zz = z[start : start + 256]
        M = zz[:, None, None] * np.eye(n)[None] - ss.A[None]
        X = np.linalg.solve(M, np.broadcast_to(Bc, (zz.size,) + Bc.shape))
        out[start : start + 256] = Cr @ X + ss.D[rows][:, cols][None]
    return out


# ----------------------------------------------------------------------------- labels
def _find(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    for prefix in _PREFERRED_PREFIXES:
        i = mujoco.mj_name2id(model, kind, prefix + name)
        if i >= 0:
            return i
    return -1


def _points(model: mujoco.MjModel) -> list[str]:
    names = [model.sensor(i).name.split("/")[-1] for i in range(model.nsensor)]
    return sorted({n.split(":", 1)[1] for n in names if n.startswith(("pos:", "quat:"))})


def _output_rows(model: mujoco.MjModel, d: mujoco.MjData, label: str) -> tuple[np.ndarray, np.ndarray]:
    """Sensor rows and a (1, len(rows)) map from sensor perturbations to the DOF."""
    point, sep, axis = label.rpartition(":")
    if not sep or axis not in TRANSLATIONS + ROTATIONS:
        raise LabelError(f"output label {label!r} must be '<point>:<axis>' with axis in x, y, z, rx, ry, rz")
    if axis in TRANSLATIONS:
        s = _find(model, mujoco.mjtObj.mjOBJ_SENSOR, f"pos:{point}")
        if s < 0:
            raise LabelError(f"output label {label!r}: no sensor pos:{point}; points: {', '.join(_points(model))}")
        adr = model.sensor_adr[s]
        return np.array([adr + TRANSLATIONS.index(axis)]), np.ones((1, 1))
    s = _find(model, mujoco.mjtObj.mjOBJ_SENSOR, f"quat:{point}")
    if s < 0:
        raise LabelError(f"output label {label!r}: no sensor quat:{point}; points: {', '.join(_points(model))}")
    adr = model.sensor_adr[s]
    q0 = np.array(d.sensordata[adr : adr + 4])
    # World-frame small rotation: q = exp(dtheta/2) (x) q0  =>  dtheta = 2 vec(dq (x) q0*).
    w, x, y, z = q0[0], -q0[1], -q0[2], -q0[3]  # q0* = (w, x, y, z)
    right = np.array([  # dq (x) p as a matrix acting on dq, for p = q0*
        [w, -x, -y, -z],
        [x, w, z, -y],
        [y, -z, w, x],
        [z, y, -x, w],
    ])
    axes = rotation_axes(model, d, point)
    return np.arange(adr, adr + 4), 2.0 * (axes[ROTATIONS.index(axis)] @ right[1:])[None, :]


def rotation_axes(model: mujoco.MjModel, d: mujoco.MjData, point: str) -> np.ndarray:
    """Rows: the axes (corner frame) of a point's rx, ry, rz DOFs.

    ``ry`` is the point's own y axis (at the hub: the axle, about which the wheel bearing
    transmits no moment); ``rx`` is the corner frame's X made perpendicular to it and ``rz``
    completes the right-handed set. At the design pose these are X, Y, Z; at a settled pose
    they follow the axle exactly, so a spin-free hub interface is exactly (x, y, z, rx, rz).
    """
    s = _find(model, mujoco.mjtObj.mjOBJ_SENSOR, f"quat:{point}")
    site = model.sensor_objid[s]
    a = d.site_xmat[site].reshape(3, 3)[:, 1]
    ex = np.array([1.0, 0.0, 0.0]) - a[0] * a
    ex /= np.linalg.norm(ex)
    return np.array([ex, a, np.cross(ex, a)])


def _input_weights(model: mujoco.MjModel, d: mujoco.MjData, label: str) -> np.ndarray:
    """Weights over the actuators that make up one input (a moment about a rotation axis
    combines the three corner-frame moment actuators)."""
    w = np.zeros(model.nu)
    point, _, axis = label.rpartition(":")
    if axis in ROTATIONS:
        axes = rotation_axes(model, d, point)[ROTATIONS.index(axis)]
        for k, ax in enumerate(ROTATIONS):
            w[_actuator(model, f"{point}:{ax}", label)] = axes[k]
        return w
    w[_actuator(model, label, label)] = 1.0
    return w


def _actuator(model: mujoco.MjModel, label: str, asked: str) -> int:
    name = "shaker" if label == "shaker" else f"f:{label}"
    a = _find(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
    if a < 0:
        valid = sorted(n.removeprefix("f:") for n in (model.actuator(i).name.split("/")[-1] for i in range(model.nu)) if not n.startswith("dead_load"))
        raise LabelError(f"input label {asked!r} has no actuator in this configuration; inputs: {', '.join(valid)}")
    return a


def linear_frf(
    model: mujoco.MjModel,
    *,
    inputs: Sequence[str],
    outputs: Sequence[str],
    frequency_hz: Sequence[float] | np.ndarray,
    quantity: str = "receptance",
    data: mujoco.MjData | None = None,
    eps: float = 1e-5,
) -> fbs.FRF:
    """Linearised FRF of a friction-free configuration on labelled DOFs.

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
        `rig.assembly._centred_range_mm`); ``experiments/model_checks.py`` shows the trade.
    """
    f = np.asarray(frequency_hz, float)
    nyquist = 0.5 / model.opt.timestep
    if f.size and f.max() >= nyquist:
        raise ValueError(f"frequency_hz reaches {f.max()} Hz; the timestep resolves only below {nyquist} Hz")
    d = settled_data(model) if data is None else data
    ss = linearize(model, d, eps=eps)
    mujoco.mj_forward(model, d)
    maps = [_output_rows(model, d, label) for label in outputs]
    rows = np.concatenate([r for r, _ in maps])
    W = np.stack([_input_weights(model, d, label) for label in inputs], axis=1)  # (nu, n_in)
    ss = StateSpace(ss.A, ss.B @ W, ss.C, ss.D @ W, ss.timestep)
    raw = transfer(ss, f, rows, np.arange(len(inputs)))
    H = np.empty((f.size, len(outputs), len(inputs)), dtype=complex)
    start = 0
    for k, (r, M) in enumerate(maps):
        H[:, k, :] = (M @ raw[:, start : start + r.size, :])[:, 0, :]
        start += r.size
    return fbs.FRF(f, H, outputs, inputs, "receptance").to(quantity)


def load_cell_force_rows(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    """Sensor rows and weights giving the load-cell force: the force in the stinger's axial
    spring or in the wire, ``k (L - L0) + c dL/dt`` from its length and rate sensors
    (positive when it pushes on the structure)."""
    for element in ("stinger", "wire"):
        t = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, element)
        if t < 0:
            continue
        length = _find(model, mujoco.mjtObj.mjOBJ_SENSOR, f"len:{element}")
        rate = _find(model, mujoco.mjtObj.mjOBJ_SENSOR, f"rate:{element}")
        # Tendon force is -k dL - c dL/dt (positive pushes the ends apart, i.e. onto the
        # structure for the stinger); the wire pulls, so its reading is the tension.
        sign = -1.0 if element == "stinger" else 1.0
        rows = np.array([model.sensor_adr[length], model.sensor_adr[rate]])
        return rows, sign * np.array([model.tendon_stiffness[t], model.tendon_damping[t]])
    raise LabelError("this configuration has no load cell (no stinger or wire)")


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
        drive, target = (d.site_xpos[model.wrap_objid[adr + k]] for k in (0, model.tendon_num[t] - 1))
        return float(sign * (target - drive)[2] / np.linalg.norm(target - drive))
    raise LabelError("this configuration has no load cell (no stinger or wire)")


def measured_hub_z(model: mujoco.MjModel, frequency_hz, quantity: str = "receptance") -> fbs.FRF:
    """`measured_frf` of hub z as the 1x1 hub:z / hub:z FRF that substructuring on the seed's
    vertical-only interface couples and decouples: per unit force along +z on the hub, so a
    wire pulling from below (whose reading is a downward force) gives the same sign as a stinger
    pushing from below, and FRFs measured either way can be combined."""
    f = np.asarray(frequency_hz, float)
    d = settled_data(model)
    H = measured_frf(model, outputs=["hub:z"], frequency_hz=f, quantity=quantity, data=d).H
    return fbs.FRF(f, H / load_cell_direction_z(model, d), ["hub:z"], ["hub:z"], quantity)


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
    an analyser computes response / force. The input label is ``"loadcell"``. The reading's
    sign is the transducer's: a wire's tension pulls the hub towards the shaker
    (`load_cell_direction_z`); `measured_hub_z` turns it into a per-upward-force FRF for FBS.
    """
    f = np.asarray(frequency_hz, float)
    d = settled_data(model) if data is None else data
    ss = linearize(model, d)
    mujoco.mj_forward(model, d)
    shaker = _actuator(model, "shaker", "shaker")
    maps = [_output_rows(model, d, label) for label in outputs]
    rows = np.concatenate([r for r, _ in maps])
    lc_rows, lc_w = load_cell_force_rows(model)
    raw = transfer(ss, f, np.concatenate([rows, lc_rows]), np.array([shaker]))
    force = raw[:, rows.size :, 0] @ lc_w
    H = np.empty((f.size, len(outputs), 1), dtype=complex)
    start = 0
    for k, (r, M) in enumerate(maps):
        H[:, k, 0] = (M @ raw[:, start : start + r.size, :])[:, 0, 0] / force
        start += r.size
    return fbs.FRF(f, H, outputs, ["loadcell"], "receptance").to(quantity)

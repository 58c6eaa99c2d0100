"""DOF labels on a model: ``"<point>:<axis>"`` outputs read from its sensors and inputs mapped
onto its actuators.

Axes are x, y, z (translation, m) or rx, ry, rz (rotation, rad, about the axes of
`rotation_axes`: at the hub, perpendicular to and along the axle). Points are the sensor sites of
the model: ``hub``, ``sprung``, ``unsprung``, ``lca_chassis_front``, ... (a ``pos:<point>``
sensor gives the translations, a ``quat:<point>`` sensor the rotations). Input labels name the
ideal actuators ``f:<point>:<axis>`` (force in N or moment in N m), or ``shaker`` (coil force).
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..errors import LabelError

__all__ = [
    "HUB_INTERFACE",
    "TRANSLATIONS",
    "ROTATIONS",
    "find",
    "points",
    "output_rows",
    "rotation_axes",
    "input_weights",
    "actuator",
    "input_labels",
]

#: What the wheel bearing transmits between tire and upright: all but the spin moment.
HUB_INTERFACE = ("hub:x", "hub:y", "hub:z", "hub:rx", "hub:rz")
TRANSLATIONS = ("x", "y", "z")
ROTATIONS = ("rx", "ry", "rz")
_PREFERRED_PREFIXES = ("corner/", "tire/", "", "shaker/", "stinger/", "support/")


def find(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    """Id of ``name`` under the first prefix that has it (corner/, tire/, none, ...), or -1."""
    for prefix in _PREFERRED_PREFIXES:
        i = mujoco.mj_name2id(model, kind, prefix + name)
        if i >= 0:
            return i
    return -1


#: The arm accelerometer points (seed Figs 87-92), each a site ``acc_<point>`` of corner.xml.
ARM_POINTS = (
    "lca_chassis_front",
    "lca_chassis_back",
    "lca_hub_front",
    "lca_hub_back",
    "uca_chassis",
    "uca_hub",
)


def points(model: mujoco.MjModel) -> list[str]:
    """The points the model has sensors for, sorted."""
    names = [model.sensor(i).name.split("/")[-1] for i in range(model.nsensor)]
    return sorted({n.split(":", 1)[1] for n in names if n.startswith(("pos:", "quat:"))})


def output_rows(
    model: mujoco.MjModel, d: mujoco.MjData, label: str
) -> tuple[np.ndarray, np.ndarray]:
    """Sensor rows and a (1, len(rows)) map from sensor perturbations to the DOF."""
    point, sep, axis = label.rpartition(":")
    if not sep or axis not in TRANSLATIONS + ROTATIONS:
        raise LabelError(
            f"output label {label!r} must be '<point>:<axis>' with axis in x, y, z, rx, ry, rz"
        )
    if axis in TRANSLATIONS:
        s = find(model, mujoco.mjtObj.mjOBJ_SENSOR, f"pos:{point}")
        if s < 0:
            raise LabelError(
                f"output label {label!r}: no sensor pos:{point}; points: {', '.join(points(model))}"
            )
        adr = model.sensor_adr[s]
        return np.array([adr + TRANSLATIONS.index(axis)]), np.ones((1, 1))
    s = find(model, mujoco.mjtObj.mjOBJ_SENSOR, f"quat:{point}")
    if s < 0:
        raise LabelError(
            f"output label {label!r}: no sensor quat:{point}; points: {', '.join(points(model))}"
        )
    adr = model.sensor_adr[s]
    q0 = np.array(d.sensordata[adr : adr + 4])
    # World-frame small rotation: q = exp(dtheta/2) (x) q0  =>  dtheta = 2 vec(dq (x) q0*).
    w, x, y, z = q0[0], -q0[1], -q0[2], -q0[3]  # q0* = (w, x, y, z)
    right = np.array(
        [  # dq (x) p as a matrix acting on dq, for p = q0*
            [w, -x, -y, -z],
            [x, w, z, -y],
            [y, -z, w, x],
            [z, y, -x, w],
        ]
    )
    axes = rotation_axes(model, d, point)
    return np.arange(adr, adr + 4), 2.0 * (axes[ROTATIONS.index(axis)] @ right[1:])[None, :]


def rotation_axes(model: mujoco.MjModel, d: mujoco.MjData, point: str) -> np.ndarray:
    """Rows: the axes (corner frame) of a point's rx, ry, rz DOFs.

    ``ry`` is the point's own y axis (at the hub: the axle, about which the wheel bearing
    transmits no moment); ``rx`` is the corner frame's X made perpendicular to it and ``rz``
    completes the right-handed set. At the design pose these are X, Y, Z; at a settled pose
    they follow the axle exactly, so a spin-free hub interface is exactly (x, y, z, rx, rz).
    """
    s = find(model, mujoco.mjtObj.mjOBJ_SENSOR, f"quat:{point}")
    site = model.sensor_objid[s]
    a = d.site_xmat[site].reshape(3, 3)[:, 1]
    ex = np.array([1.0, 0.0, 0.0]) - a[0] * a
    ex /= np.linalg.norm(ex)
    return np.array([ex, a, np.cross(ex, a)])


def input_weights(model: mujoco.MjModel, d: mujoco.MjData, label: str) -> np.ndarray:
    """Weights over the actuators that make up one input (a moment about a rotation axis
    combines the three corner-frame moment actuators)."""
    w = np.zeros(model.nu)
    point, _, axis = label.rpartition(":")
    if axis in ROTATIONS:
        axes = rotation_axes(model, d, point)[ROTATIONS.index(axis)]
        for k, ax in enumerate(ROTATIONS):
            w[actuator(model, f"{point}:{ax}", label)] = axes[k]
        return w
    w[actuator(model, label, label)] = 1.0
    return w


def input_labels(model: mujoco.MjModel) -> list[str]:
    """The input labels the model's actuators offer (dead loads are not inputs), sorted."""
    return sorted(
        n.removeprefix("f:")
        for n in (model.actuator(i).name.split("/")[-1] for i in range(model.nu))
        if not n.startswith("dead_load")
    )


def actuator(model: mujoco.MjModel, label: str, asked: str) -> int:
    """The actuator of an input label (``"shaker"`` or ``"<point>:<axis>"``); ``asked`` is the
    label as the caller gave it, for the message."""
    name = "shaker" if label == "shaker" else f"f:{label}"
    a = find(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
    if a < 0:
        raise LabelError(
            f"input label {asked!r} has no actuator in this configuration; inputs: {', '.join(input_labels(model))}"
        )
    return a

"""Operating deflection shapes and mode shapes of an FRF file as the corner's motion: the
responses measured at the file's points mapped onto the model's joints, so that the bodies
move as the measurement says and can be animated in the viewer.

A measured complex response ``y`` at the file's outputs (one per point and axis) is the
motion of those points; the joint motion that best explains it is the least-squares (minimum
norm) ``dq = J^+ y``, with ``J`` the points' positions' derivative with respect to the joints
at the settled state (the linearisation's sensor rows). With few points (a rig run's three
vertical ones) the joints the points do not see stay still; `--responses arms` records more.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

import fbs

from .errors import ConfigError

__all__ = ["joint_motion", "shape_frames", "FRAMES_PER_CYCLE"]

#: Frames of one cycle of an animated shape.
FRAMES_PER_CYCLE = 40
#: The largest point motion an animated shape is scaled to (m): visible on a 0.2 m wheel.
SHOWN_AMPLITUDE_M = 0.01


def joint_motion(model: mujoco.MjModel, outputs, response: np.ndarray) -> np.ndarray:
    """The joint motion (nv,) complex, least squares and minimum norm, that moves the points of
    ``outputs`` (translational labels ``<point>:<axis>``) by ``response`` (complex, m)."""
    from .measure.labels import output_rows
    from .measure.linear import linearize
    from .model.build import settled_data

    d = settled_data(model)
    ss = linearize(model, d)
    rows = []
    for label in outputs:
        r, M = output_rows(model, d, label)
        rows.append(M @ ss.C[r, : model.nv])
    J = np.vstack(rows)
    if J.shape[0] != len(outputs):
        raise ConfigError("every output must be a single point axis")
    return np.linalg.pinv(J, rcond=1e-8) @ np.asarray(response, complex)


def shape_frames(
    model: mujoco.MjModel, dq: np.ndarray, *, frames: int = FRAMES_PER_CYCLE
) -> np.ndarray:
    """``frames`` qpos rows of one cycle of the joint motion ``dq`` about the settled state,
    scaled so that no point of the model moves more than `SHOWN_AMPLITUDE_M`."""
    from .model.build import settled_data

    d = settled_data(model)
    work = mujoco.MjData(model)
    # the largest body displacement per unit of the motion, to scale it to what can be seen
    jac = np.zeros((3, model.nv))
    largest = 0.0
    for b in range(1, model.nbody):
        mujoco.mj_jacBody(model, d, jac, None, b)
        largest = max(largest, float(np.abs(jac @ dq).max()))
    if largest == 0:
        raise ConfigError("the shape moves nothing the model can show")
    scale = SHOWN_AMPLITUDE_M / largest
    out = np.empty((frames, model.nq))
    for k in range(frames):
        phase = 2 * math.pi * k / frames
        work.qpos[:] = d.qpos
        mujoco.mj_integratePos(model, work.qpos, scale * (dq * np.exp(1j * phase)).real, 1.0)
        out[k] = work.qpos
    return out


def file_shapes(frf: fbs.FRF, frequencies_hz, modes) -> list[tuple[str, np.ndarray]]:
    """The complex point responses to animate: the operating deflection shape at each of
    ``frequencies_hz`` (the file's line nearest it, its receptance per unit force), and each
    identified mode's shape (`rig.identification.IdentifiedMode`), labelled."""
    receptance = frf.to("receptance")
    axis = frf.frequency_hz
    out = []
    for f in frequencies_hz:
        if not axis[0] <= f <= axis[-1]:
            raise ConfigError(
                f"an operating deflection shape at {f:g} Hz: the file's lines span "
                f"{axis[0]:g}-{axis[-1]:g} Hz"
            )
        k = int(np.argmin(np.abs(axis - f)))
        out.append((f"ODS {frf.frequency_hz[k]:.2f} Hz", receptance.H[k, :, 0]))
    for q in modes:
        out.append(
            (
                f"mode {q.frequency_hz:.2f} Hz, zeta {100 * q.damping_ratio:.2f} %",
                np.array([q.shape[o] for o in frf.outputs]),
            )
        )
    return out


def shape_stills(path, outputs, shapes: list[tuple[str, np.ndarray]]):
    """A still of each shape: the measured points' wireframe (`rig.io.uff` geometry, side view
    x-z) at rest and displaced by the shape at the phase of its largest motion, scaled to be
    seen. Saved as one PNG."""
    from .io.uff import _LINES, point_positions_m
    from .study.report import pyplot, save_figure

    points = sorted({o.rpartition(":")[0] for o in outputs})
    where = point_positions_m(points)
    plt = pyplot()
    n = len(shapes)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.6), squeeze=False)
    for ax, (label, response) in zip(axes[0], shapes, strict=True):
        r = np.asarray(response, complex)
        phase = np.angle(r[np.argmax(np.abs(r))])
        moved = (r * np.exp(-1j * phase)).real
        scale = 0.02 / max(np.abs(moved).max(), 1e-30)
        shift = {p: np.zeros(3) for p in where}
        for o, v in zip(outputs, moved, strict=True):
            p, _, a = o.rpartition(":")
            if p in shift and a in "xyz":
                shift[p]["xyz".index(a)] = scale * v
        for pts, style in ((where, "-o"), ({p: where[p] + shift[p] for p in where}, "-o")):
            colour = "0.7" if pts is where else "tab:red"
            for a, b in _LINES:
                if a in pts and b in pts:
                    ax.plot(
                        [pts[a][0], pts[b][0]], [pts[a][2], pts[b][2]], style, color=colour, ms=3
                    )
        ax.set_title(label, fontsize=8)
        ax.set_xlabel("x (m)")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("z (m)")
    fig.suptitle(
        "shapes at the measured points (grey: at rest; red: displaced, scaled)", fontsize=9
    )
    return save_figure(fig, path)

"""Which element owns which mode: how each mode's frequency moves when one element (or a family
of them) is made stiffer, the rest state held.

A part made stiffer by a factor keeps the force it carried at rest (its spring length or its
joint's spring position is moved so), so the model stays in the same static equilibrium and
only its tangent stiffness changes: the question a designer asks of a stiffer arm or bushing,
without the pose change a stiffer preloaded spring would also bring (which the build's statics
would redo). Modes are tracked by the modal assurance criterion of their shapes.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from .energy import free_modes, mode_energies, part_of
from .errors import ConfigError
from .measure.linear import load_cell_zeros

__all__ = ["ModeShift", "element_family", "stiffened", "stiffness_sensitivities"]

_HINGE_OR_SLIDE = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))


def element_family(name: str) -> str:
    """The family an element is stiffened with: the elements of one part that act as one (the
    tire's static curve's segments, a ball joint's six springs, the Jenkins elements of a
    friction element, left and right of the tire) together, every other joint and tendon on
    its own."""
    if part_of(name) in ("tire static curve", "ball joints", "shock seal", "bearing friction"):
        return part_of(name)
    return re.sub(r"(_left|_right)$", "", name)


def _springs(m: mujoco.MjModel) -> list[tuple[str, str, int]]:
    """(name, "joint" | "tendon", index) of every element with a linear spring."""
    out = [
        (m.joint(j).name, "joint", j)
        for j in range(m.njnt)
        if m.jnt_stiffness[j] != 0 and int(m.jnt_type[j]) in _HINGE_OR_SLIDE
    ]
    out += [(m.tendon(t).name, "tendon", t) for t in range(m.ntendon) if m.tendon_stiffness[t]]
    return out


def stiffened(
    m: mujoco.MjModel, d: mujoco.MjData, family: str, factor: float, *, keep_loss: bool = False
) -> mujoco.MjModel:
    """A copy of ``m`` whose elements of ``family`` (`element_family`) are ``factor`` times as
    stiff, each carrying at ``d``'s state the force it carried before; ``keep_loss``: their
    dampers scaled alike, so each keeps its loss factor (a part made softer of the same
    material), where otherwise a softened spring keeps its dashpot and loses more per cycle."""
    if not np.isfinite(factor) or factor <= 0:
        raise ConfigError(f"a stiffness factor must be a positive number, not {factor!r}")
    out = copy.copy(m)
    rest = mujoco.MjData(m)  # lengths at d's pose (d's own may be a linearisation's leftovers)
    rest.qpos[:] = d.qpos
    mujoco.mj_forward(m, rest)
    found = False
    for name, kind, i in _springs(m):
        if element_family(name) != family:
            continue
        found = True
        if kind == "joint":
            adr = m.jnt_qposadr[i]
            q = rest.qpos[adr]
            out.qpos_spring[adr] = q - (q - m.qpos_spring[adr]) / factor
            out.jnt_stiffness[i] = m.jnt_stiffness[i] * factor
            if keep_loss:
                dof = m.jnt_dofadr[i]
                out.dof_damping[dof] = m.dof_damping[dof] * factor
        else:
            length = rest.ten_length[i]
            lo, hi = m.tendon_lengthspring[i]
            if length > hi:  # a dead-band spring stretched past its upper edge
                out.tendon_lengthspring[i, 1] = length - (length - hi) / factor
            if length < lo:
                out.tendon_lengthspring[i, 0] = length - (length - lo) / factor
            out.tendon_stiffness[i] = m.tendon_stiffness[i] * factor
            if keep_loss:
                out.tendon_damping[i] = m.tendon_damping[i] * factor
    if not found:
        raise ConfigError(f"no spring of the family {family!r} in this model")
    return out


@dataclass(frozen=True)
class ModeShift:
    """One mode and how far its frequency moves (fraction) when each family is stiffened, with
    the first-order estimate from its strain energy share (half the share times the stiffening)."""

    frequency_hz: float
    shift_by_family: dict[str, float]
    estimate_by_family: dict[str, float]

    def owner(self) -> str:
        """The family whose stiffening moves the mode most."""
        return max(self.shift_by_family, key=lambda k: abs(self.shift_by_family[k]))


def _mac(a: np.ndarray, b: np.ndarray) -> float:
    return float(abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real))


def stiffness_sensitivities(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    *,
    f_min_hz: float,
    f_max_hz: float,
    factor: float = 1.2,
    driven: bool = True,
    progress: Callable[[str], None] | None = None,
) -> list[ModeShift]:
    """For each mode of ``m`` about ``d`` between ``f_min_hz`` and ``f_max_hz`` (``driven``: the
    modes of what the rig measures, `load_cell_zeros`; otherwise the free modes), the
    fractional frequency change when each spring family is ``factor`` times as stiff, matched
    by shape (MAC)."""

    def modes(model):
        return load_cell_zeros(model, d) if driven else free_modes(model, d)

    base = [(s, phi) for s, phi in modes(m) if f_min_hz <= abs(s) / (2 * np.pi) <= f_max_hz]
    base.sort(key=lambda sp: abs(sp[0]))
    energies = {
        round(q.frequency_hz, 6): q
        for q in mode_energies(
            m, d, f_min_hz=f_min_hz * 0.999, f_max_hz=f_max_hz * 1.001, driven=driven
        )
    }
    families = sorted({element_family(n) for n, _, _ in _springs(m)})
    shifts: list[dict[str, float]] = [{} for _ in base]
    for family in families:
        if progress is not None:
            progress(family)
        moved = modes(stiffened(m, d, family, factor))
        for k, (s0, phi0) in enumerate(base):
            s1, _ = max(moved, key=lambda sp: _mac(sp[1], phi0))
            shifts[k][family] = float(abs(s1) / abs(s0) - 1)
    out = []
    for (s0, _), shift in zip(base, shifts, strict=True):
        f0 = float(abs(s0) / (2 * np.pi))
        q = min(energies.values(), key=lambda e: abs(e.frequency_hz - f0))
        estimate = {
            fam: 0.5
            * (factor - 1)
            * sum(
                v for n, v in q.strain_by_element.items() if element_family(n.split(":")[0]) == fam
            )
            for fam in families
        }
        out.append(
            ModeShift(
                frequency_hz=f0,
                shift_by_family=dict(sorted(shift.items(), key=lambda kv: -abs(kv[1]))),
                estimate_by_family=estimate,
            )
        )
    return out

"""Where each mode keeps its energy and where it loses it: the strain energy and the dissipation
of every mode of a linear(ised) model split per element (each joint's spring and damper, each
tendon), and gathered into the rig's parts (`PARTS`).

The model is taken about a rest state as ``M q'' + C q' + K q = 0`` (`tangent_matrix`); each
element's own ``K_e`` and ``C_e`` are tangent matrices of a copy of the model in which every
other element is switched off, so they include what a hand formula would miss (a tendon's
geometric stiffness, a joint spring's moving axis). For a mode of shape ``phi`` and frequency
``omega`` an element stores ``phi^H K_e phi / 2`` and loses ``pi omega phi^H C_e phi`` per cycle.
What no element accounts for (gravity, dead loads, the shaker's drive) is the part ``"other"``.
A hysteretic element enters through its describing function: a quasi-linear model
(`rig.measure.quasilinear`) carries its equivalent stiffness and damping as a tendon's. Each
mode's kinetic energy is split per body too (`kinetic_energy_by_body`): which parts move in it,
where the strain shares say which parts it deforms.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .errors import ConfigError
from .model.tangent import tangent_matrix

__all__ = [
    "PARTS",
    "SIDES",
    "ARM_BODIES",
    "ModeEnergy",
    "kinetic_energy_by_body",
    "LineBudget",
    "element_matrices",
    "free_modes",
    "mode_energies",
    "line_budgets",
    "budget_on_line",
    "part_of",
]

#: The rig's parts, each a list of element-name prefixes (joints and tendons as the compiled model
#: names them), matched in this order; an element matching none is its own part.
PARTS: dict[str, tuple[str, ...]] = {
    "bearing friction": ("bearing/", "bearing"),
    "bearing tilt": ("plate_pitch",),
    "bearing turn": ("plate_yaw",),
    "shock seal": ("corner/seal",),
    "coil-over": ("corner/coilover",),
    "tire static curve": ("tire/static_",),
    "tire foam": ("tire/maxwell_", "tire/foam_", "tire/loss_"),
    "tire tread": ("tire/tread_",),
    "tire spin": ("tire/spin", "tire/free", "tire/spin_support"),
    "arms": ("corner/lca_", "corner/uca_"),
    "bracket": ("corner/bracket_pitch",),
    "ball joints": ("corner/ubj_",),
    "hub pins": ("corner/lbj_pin", "corner/kingpin"),
    "tie rod": ("corner/tierod",),
    "stinger": ("stinger",),
    "wire": ("wire",),
    "shaker": ("shaker/",),
    "spring support": ("support",),
}


#: The rig's parts gathered into whose compliance they are: the corner's own (its arms, pivots,
#: ball joints, hub pins, steering linkage, coil-over and shock), the rig's (stinger, wire,
#: shaker, the bearing plate, its tilt or its turn on the rail, and the corner's mount on the
#: plate) and the tire's.
#: A part in none of them (``"other"``: gravity, dead loads) is left out of every side.
SIDES: dict[str, tuple[str, ...]] = {
    "corner": ("arms", "ball joints", "hub pins", "tie rod", "coil-over", "shock seal"),
    "rig": (
        "bearing friction",
        "bearing tilt",
        "bearing turn",
        "bracket",
        "stinger",
        "wire",
        "shaker",
        "spring support",
    ),
    "tire": ("tire static curve", "tire foam", "tire tread", "tire spin"),
}


#: The control arms' bodies (corner.xml, as the composed model names them): a mode whose kinetic
#: energy is mostly in them is the arms' own, not the wheel's on the arms. Body names, not the
#: arms' element prefixes (`PARTS`): ``"corner/uca"`` is the upper arm and its leg.
ARM_BODIES = ("corner/lca_", "corner/uca")


def part_of(element: str) -> str:
    """The part (`PARTS`) an element belongs to: a joint's or tendon's name, with its kind
    suffix (``"bearing:spring"``, ``"corner/seal_node:damper"``) ignored."""
    name = element.split(":")[0]
    for part, prefixes in PARTS.items():
        if name.startswith(prefixes):
            return part
    return name


#: The position step of the element matrices' differences (m or rad).
_EPS_QPOS = 1e-7

# Every parameter that puts a passive force on the model: each is zeroed in the isolating copy,
# then restored for one element at a time.
_PASSIVE = (
    "jnt_stiffness",
    "jnt_stiffnesspoly",
    "dof_damping",
    "dof_dampingpoly",
    "tendon_stiffness",
    "tendon_stiffnesspoly",
    "tendon_damping",
    "tendon_dampingpoly",
    "body_gravcomp",
)


def _elements(m: mujoco.MjModel):
    """(name, kind, [(field, index), ...]) of every element with a nonzero passive parameter."""
    out = []
    for j in range(m.njnt):
        name = m.joint(j).name or f"joint{j}"
        dofs = range(m.jnt_dofadr[j], m.jnt_dofadr[j] + _dof_count(m, j))
        spring = [("jnt_stiffness", j), ("jnt_stiffnesspoly", j)]
        if m.jnt_stiffness[j] != 0 or np.any(m.jnt_stiffnesspoly[j] != 0):
            out.append((f"{name}:spring", spring))
        damper = [(f, i) for i in dofs for f in ("dof_damping", "dof_dampingpoly")]
        if any(np.any(getattr(m, f)[i] != 0) for f, i in damper):
            out.append((f"{name}:damper", damper))
    for t in range(m.ntendon):
        name = m.tendon(t).name or f"tendon{t}"
        spring = [("tendon_stiffness", t), ("tendon_stiffnesspoly", t)]
        if m.tendon_stiffness[t] != 0 or np.any(m.tendon_stiffnesspoly[t] != 0):
            out.append((f"{name}:spring", spring))
        damper = [("tendon_damping", t), ("tendon_dampingpoly", t)]
        if m.tendon_damping[t] != 0 or np.any(m.tendon_dampingpoly[t] != 0):
            out.append((f"{name}:damper", damper))
    return out


def _dof_count(m: mujoco.MjModel, j: int) -> int:
    return {mujoco.mjtJoint.mjJNT_FREE: 6, mujoco.mjtJoint.mjJNT_BALL: 3}.get(int(m.jnt_type[j]), 1)


def element_matrices(
    m: mujoco.MjModel, qpos: np.ndarray
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``{element: (K_e, C_e)}`` at ``qpos`` (zero velocity): each element's tangent stiffness
    and damping, ``(nv, nv)``, from a copy of ``m`` with every other passive element switched
    off. Elements are named ``"<joint or tendon>:spring"`` or ``":damper"``. A frictional model
    is taken stuck, as it is at rest (its elements' differences stay far inside their yields):
    its matrices are its friction-free twin's."""
    yields = np.concatenate(
        [m.jnt_springyield[m.jnt_plasticadr >= 0], m.tendon_springyield[m.tendon_plasticadr >= 0]]
    )
    if yields.size and yields.min() < 10 * _EPS_QPOS:
        raise ConfigError(
            f"element_matrices takes a frictional model stuck, at rest; one of its elements yields "
            f"at {yields.min():.2g}, within the differences' reach: use its friction-free twin"
        )
    isolated = copy.copy(m)
    saved = {f: np.array(getattr(m, f)) for f in _PASSIVE}
    for f in _PASSIVE:
        getattr(isolated, f)[:] = 0
    out = {}
    for name, fields in _elements(m):
        for f, i in fields:
            getattr(isolated, f)[i] = saved[f][i]
        K = tangent_matrix(isolated, qpos, "qpos", forces=("passive",), eps=_EPS_QPOS)
        C = tangent_matrix(isolated, qpos, "qvel", forces=("passive",))
        out[name] = (0.5 * (K + K.T), 0.5 * (C + C.T))
        for f, i in fields:
            getattr(isolated, f)[i] = 0
    return out


@dataclass(frozen=True)
class ModeEnergy:
    """One mode: its frequency, damping ratio, and the shares (summing to 1) of its strain
    energy and of its loss per cycle, per part (`PARTS`) and per element."""

    frequency_hz: float
    damping_ratio: float
    strain_by_part: dict[str, float]
    loss_by_part: dict[str, float]
    strain_by_element: dict[str, float]
    loss_by_element: dict[str, float]
    #: The share of the mode's kinetic energy in each body (by name, summing to 1): which parts
    #: move in it, where the strain shares say which parts it deforms.
    kinetic_by_body: dict[str, float] = field(default_factory=dict)

    def kinetic(self, *prefixes: str) -> float:
        """The share of the kinetic energy in the bodies whose names start with ``prefixes``."""
        return float(sum(v for k, v in self.kinetic_by_body.items() if k.startswith(prefixes)))

    def loss(self, *parts: str) -> float:
        """The share of the loss per cycle in these parts."""
        return float(sum(self.loss_by_part.get(p, 0.0) for p in parts))

    def strain(self, *parts: str) -> float:
        """The share of the strain energy in these parts."""
        return float(sum(self.strain_by_part.get(p, 0.0) for p in parts))

    def strain_by_side(self) -> dict[str, float]:
        """The share of the strain energy in the corner's, the rig's and the tire's compliance
        (`SIDES`), and in what is in none of them (``"other"``)."""
        out = {side: self.strain(*parts) for side, parts in SIDES.items()}
        out["other"] = 1.0 - sum(out.values())
        return out

    def row(self, largest: int = 3) -> dict:
        """The mode as a report row: frequency, damping ratio, the strain shares of the corner,
        the rig and the tire (`SIDES`) and of the arms, the arms' share of its kinetic energy
        (`ARM_BODIES`), and the ``largest`` elements' shares (rounded as the reports print
        them)."""
        sides = self.strain_by_side()
        return {
            "frequency_hz": round(self.frequency_hz, 3),
            "damping_ratio": round(self.damping_ratio, 4),
            **{side: round(sides[side], 3) for side in SIDES},
            "arms": round(self.strain("arms"), 3),
            "arms_kinetic": round(self.kinetic(*ARM_BODIES), 3),
            "largest": {
                k.removesuffix(":spring"): round(v, 2)
                for k, v in list(self.strain_by_element.items())[:largest]
            },
        }


def mode_energies(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    *,
    f_max_hz: float = 70.0,
    f_min_hz: float = 0.0,
    driven: bool = False,
    extra: Sequence[tuple[str, np.ndarray, np.ndarray]] = (),
) -> list[ModeEnergy]:
    """The modes of ``m`` about the rest state ``d`` between ``f_min_hz`` and ``f_max_hz``
    (ascending), each with its energy split.

    ``driven``: the modes of what the rig measures (response per load-cell force), the
    structure beyond the load cell (`rig.measure.linear.load_cell_zeros`); the shaker, whose
    energy the drive supplies, is left out of the shares. Otherwise the free modes of the whole
    model. ``extra`` adds elements that are not in the model as ``(name, K_e, C_e)`` (an
    equivalent linearisation's increments, say)."""
    qpos = np.array(d.qpos)
    parts = element_matrices(m, qpos)
    K = tangent_matrix(m, qpos, "qpos")
    C = tangent_matrix(m, qpos, "qvel")
    for name, Ke, Ce in extra:
        parts[name] = (Ke, Ce)
        K = K + Ke
        C = C + Ce
    parts["other"] = (
        0.5 * (K + K.T) - sum(k for k, _ in parts.values()),
        0.5 * (C + C.T) - sum(c for _, c in parts.values()),
    )
    if driven:
        if extra:
            raise ConfigError("driven modes come from the model itself: give no extra elements")
        from .measure.linear import load_cell_zeros

        shapes = load_cell_zeros(m, d)
        parts = {n: kc for n, kc in parts.items() if part_of(n) != "shaker"}
    else:
        shapes = _free_modes(m, qpos, K, C)
    # The shaker's bodies are left out of a driven mode's kinetic shares as its springs are of
    # the strain shares: the drive moves them.
    skip = ("shaker/",) if driven else ()
    work = mujoco.MjData(m)
    work.qpos[:] = qpos
    mujoco.mj_forward(m, work)
    out = []
    for s, phi in shapes:
        f = abs(s) / (2 * math.pi)
        if not f_min_hz <= f <= f_max_hz:
            continue
        strain = {n: float(np.real(phi.conj() @ Ke @ phi)) / 2 for n, (Ke, _) in parts.items()}
        loss = {
            n: float(math.pi * s.imag * np.real(phi.conj() @ Ce @ phi))
            for n, (_, Ce) in parts.items()
        }
        out.append(
            ModeEnergy(
                frequency_hz=float(f),
                damping_ratio=float(-s.real / abs(s)),
                strain_by_part=_shares(_by_part(strain)),
                loss_by_part=_shares(_by_part(loss)),
                strain_by_element=_shares(strain),
                loss_by_element=_shares(loss),
                kinetic_by_body=_shares(kinetic_energy_by_body(m, work, phi, skip=skip)),
            )
        )
    return sorted(out, key=lambda q: q.frequency_hz)


def kinetic_energy_by_body(
    m: mujoco.MjModel, work: mujoco.MjData, phi: np.ndarray, skip: Sequence[str] = ()
) -> dict[str, float]:
    """Each body's kinetic energy ``v^H M_b v / 2`` with the generalised velocity ``phi`` (a mode
    shape: the energy to a common factor) at the pose ``work`` (forward computed): its centre of
    mass's velocity and its rotation, from its Jacobians, the rotational inertia turned from its
    inertial frame (``ximat``). Summed over every body it is ``phi^H M phi / 2``. Bodies whose
    names start with ``skip`` are left out; an unnamed body is ``"body <id>"``."""
    out = {}
    jacp, jacr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    for b in range(1, m.nbody):
        name = m.body(b).name or f"body {b}"
        if m.body_mass[b] == 0 or (skip and name.startswith(tuple(skip))):
            continue
        mujoco.mj_jacBodyCom(m, work, jacp, jacr, b)
        v, w = jacp @ phi, jacr @ phi
        R = work.ximat[b].reshape(3, 3)
        inertia = R @ np.diag(m.body_inertia[b]) @ R.T
        out[name] = 0.5 * float(m.body_mass[b] * np.vdot(v, v).real + np.vdot(w, inertia @ w).real)
    return out


def free_modes(m: mujoco.MjModel, d: mujoco.MjData) -> list[tuple[complex, np.ndarray]]:
    """``(s, shape)`` of the free modes of ``m`` linearised about the rest state ``d``."""
    qpos = np.array(d.qpos)
    return _free_modes(m, qpos, tangent_matrix(m, qpos, "qpos"), tangent_matrix(m, qpos, "qvel"))


def _free_modes(m, qpos, K, C) -> list[tuple[complex, np.ndarray]]:
    """``(s, shape)`` of the free modes of ``M q'' + C q' + K q = 0`` (upper half-plane)."""
    work = mujoco.MjData(m)
    work.qpos[:] = qpos
    mujoco.mj_forward(m, work)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, work, M)
    nv = m.nv
    A = np.block(
        [[np.zeros((nv, nv)), np.eye(nv)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]]
    )
    s, V = np.linalg.eig(A)
    return [(complex(s[k]), V[:nv, k]) for k in np.flatnonzero(s.imag > 0)]


def _by_part(values: dict[str, float]) -> dict[str, float]:
    out: dict[str, float] = {}
    for name, v in values.items():
        p = "other" if name == "other" else part_of(name)
        out[p] = out.get(p, 0.0) + v
    return out


def _shares(values: dict[str, float]) -> dict[str, float]:
    total = sum(values.values())
    if total == 0:
        return {k: 0.0 for k in values}
    return dict(sorted(((k, v / total) for k, v in values.items()), key=lambda kv: -abs(kv[1])))


@dataclass(frozen=True)
class LineBudget:
    """Where the energy a stepped-sine line puts into the structure goes: per part (`PARTS`) and
    per element, the share of what the structure beyond the load cell dissipates per cycle at the
    line's steady state, each dry-friction element's hysteresis at its describing function
    (``"<element>:hysteresis"``); each friction element's amplitude (m); and the total loss per
    cycle (J), continuous-time physics: the integrator's own small energy error is not in it."""

    frequency_hz: float
    level_n: float
    loss_by_part: dict[str, float]
    loss_by_element: dict[str, float]
    friction_amplitude_m: dict[str, float]
    loss_per_cycle_j: float

    def loss(self, *parts: str) -> float:
        """The share of the loss per cycle in these parts."""
        return float(sum(self.loss_by_part.get(p, 0.0) for p in parts))

    @property
    def hysteresis_share(self) -> float:
        """The share of the loss per cycle in the dry-friction elements' hysteresis."""
        return float(sum(v for k, v in self.loss_by_element.items() if k.endswith(":hysteresis")))


#: Elements on the shaker's side of the load cell: what they dissipate the coil supplies, not
#: the force the load cell measures (the armature's flexure, the load-cell element itself).
_UPSTREAM = ("shaker/", "stinger:", "wire:")


def line_budgets(
    model: mujoco.MjModel, *, level_n: float, frequency_hz: Sequence[float] | np.ndarray
) -> list[LineBudget]:
    """The loss budget of each stepped-sine line at coil drive ``level_n`` (N) on a
    shaker-driven model (frictional or its twin), at its quasi-linear steady state
    (`rig.measure.quasilinear`): the structure beyond the load cell."""
    from .measure.labels import actuator
    from .measure.linear import linearize_at_rest
    from .measure.quasilinear import friction_loops, line_response
    from .model.build import settled_data

    if not (np.isfinite(level_n) and level_n > 0):
        raise ConfigError(f"level_n must be a positive number of N; got {level_n!r}")
    d = settled_data(model)
    loops = friction_loops(model, d)
    ss = linearize_at_rest(model, d)
    Bu = ss.B[:, actuator(model, "shaker", "shaker")]
    mats = {
        n: c
        for n, (_, c) in element_matrices(model, np.array(d.qpos)).items()
        if not n.startswith(_UPSTREAM) and np.any(c != 0)
    }
    drive, nv, out = -1j * level_n, model.nv, []
    for f in np.asarray(frequency_hz, float):
        w = 2 * math.pi * f
        state, amplitude = line_response(ss, loops, Bu, f, drive)
        v = state[nv : 2 * nv]
        loss = {n: float(math.pi / w * np.real(v.conj() @ c @ v)) for n, c in mats.items()}
        for g, (name, element) in enumerate(zip(loops.names, loops.elements)):
            a = float(amplitude[g])
            loss[f"{name}:hysteresis"] = float(element.loss_per_cycle_j(a))
        out.append(
            LineBudget(
                frequency_hz=float(f),
                level_n=float(level_n),
                loss_by_part=_shares(_by_part(loss)),
                loss_by_element=_shares(loss),
                friction_amplitude_m={
                    name: float(amplitude[g]) for g, name in enumerate(loops.names)
                },
                loss_per_cycle_j=float(sum(loss.values())),
            )
        )
    return out


def budget_on_line(model: mujoco.MjModel, test, frequency_hz: float) -> LineBudget:
    """The loss budget (`line_budgets`) of the line ``frequency_hz`` of the quasi-linear stepped
    sine ``test`` (`rig.measure.quasilinear.QuasiLinear`), at the coil drive it found there
    (interpolated between its lines), so open loop and force control alike."""
    drive = float(np.interp(frequency_hz, test.frf.frequency_hz, test.coil_drive_n))
    return line_budgets(model, level_n=drive, frequency_hz=[frequency_hz])[0]

"""Static equilibrium of a model: Newton's method on the fixed point of MuJoCo's own step map
(so the equilibrium is exact for the integrator every test uses), from the model's design pose
or a given one; settling by simulation with artificial damping only where Newton does not
converge (a start too far from any equilibrium)."""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np

from ..errors import SettleError

__all__ = [
    "settle",
    "newton_equilibrium",
    "step_residual",
    "polish",
    "transition_fd",
    "force_columns",
    "EQUILIBRIUM_TOLERANCE",
    "NEWTON_TOLERANCE",
    "FINE_RCOND",
    "LOOSE_RCOND",
]

#: The largest change one step from rest may make at an equilibrium settled by simulation and
#: polished (state units: m, rad, m/s, rad/s): 1 um, qacc below about 0.02 m/s^2 at 0.25 ms.
EQUILIBRIUM_TOLERANCE = 1e-6
#: What Newton's method must reach to be taken as it is (without the simulation fallback): a
#: step residual of 1e-9, qacc below about 2e-5 m/s^2, a hundred times tighter than the
#: simulation's own stop (|qacc| < 1e-4).
NEWTON_TOLERANCE = 1e-9
#: Where Newton stops improving: a step residual this small is round-off.
NEWTON_FLOOR = 1e-12
#: Newton's least-squares cutoffs, relative to the stiffest direction of the step map: below the
#: cutoff a direction counts as neutral and is left where it starts. The fine one (every
#: configuration but the free wheel's) leaves only what nothing holds at all; the loose one
#: (`rig.build`'s tire alone) also leaves a free wheel's rolling on its patch, about 1e-6 of the
#: stiffest, where it was started: in the car's pose, where the car's hub wrench holds it and
#: where the tire alone must sit for the subsystems to add up.
FINE_RCOND = 1e-10
LOOSE_RCOND = 1e-6
#: MuJoCo's warnings of a step gone bad (it then resets the data and carries on from the
#: design pose, which would pass for an equilibrium).
_BAD_STEP = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
)


def _static_model(m: mujoco.MjModel) -> mujoco.MjModel:
    """A copy of ``m`` without dry friction (it would hold a state short of equilibrium)."""
    work = m.__copy__()
    work.dof_frictionloss[:] = 0.0
    return work


def _went_bad(d: mujoco.MjData) -> bool:
    return any(d.warning[w].number > 0 for w in _BAD_STEP)


def settle(
    m: mujoco.MjModel,
    *,
    seconds: float = 8.0,
    qpos=None,
    tol: float = 1e-6,
    substeps: int = 4,
    neutral_rcond: float = FINE_RCOND,
) -> mujoco.MjData:
    """Static equilibrium of ``m`` (friction off: it would stop short of equilibrium), from
    ``qpos`` (default: the model's design pose ``qpos0``).

    `newton_equilibrium` first (directions below ``neutral_rcond`` of the stiffest left where they
    start, `FINE_RCOND` or `LOOSE_RCOND`): a few linearisations of the step map, milliseconds,
    taken if it reaches `NEWTON_TOLERANCE`. Otherwise (a start far from any equilibrium, a step
    that went bad) the model is settled by simulation, with extra damping on every DOF until
    |qvel| < ``tol`` and |qacc| < 100 ``tol`` (SI units) or ``seconds`` of simulated time
    (`SettleError` then), at a ``substeps``-th of its step, and polished by Newton to
    `EQUILIBRIUM_TOLERANCE`. A fresh computation from the model's current parameters (a model
    from `rig.build` already carries its equilibrium, see `rig.settled_data`). A model with
    actuator states (none in the rig today) goes by simulation: its states need their dynamics.
    """
    work = _static_model(m)
    start = m.qpos0.copy() if qpos is None else np.asarray(qpos, float).copy()
    act = np.zeros(m.na)
    qpos_eq, residual = start, math.inf
    if not m.na:
        qpos_eq, residual = newton_equilibrium(work, start, act, rcond=neutral_rcond)
    if not residual <= NEWTON_TOLERANCE:  # a non-finite residual too
        qpos_eq, act = _settle_by_simulation(
            work, start, seconds=seconds, tol=tol, substeps=substeps
        )
        qpos_eq, residual = newton_equilibrium(
            work, qpos_eq, act, iterations=3, rcond=neutral_rcond
        )
        if not residual <= EQUILIBRIUM_TOLERANCE:
            raise SettleError(
                f"no static equilibrium found: step residual {residual:.3g} after polishing"
            )
    out = mujoco.MjData(m)
    out.qpos[:] = qpos_eq
    out.act[:] = act
    mujoco.mj_forward(m, out)
    return out


def _settle_by_simulation(
    work: mujoco.MjModel, qpos: np.ndarray, *, seconds: float, tol: float, substeps: int
):
    """Simulate with artificial damping until nothing moves: ``(qpos, act)``. The equilibrium
    does not depend on damping, which only speeds the settling. From a far start the first
    instants carry large unbalanced forces, so the step is a ``substeps``-th of the model's (the
    equilibrium itself does not depend on the step). A step MuJoCo finds bad (it would reset
    the data and carry on) is a `SettleError`."""
    timestep, damping = work.opt.timestep, work.dof_damping.copy()
    work.opt.timestep = timestep / substeps
    d = mujoco.MjData(work)
    d.qpos[:] = qpos
    mujoco.mj_forward(work, d)
    M = np.zeros((work.nv, work.nv))
    mujoco.mj_fullM(work, d, M)
    w_ref = 2 * math.pi * 3.0
    work.dof_damping[:] = damping + 2.0 * w_ref * np.maximum(np.diag(M), 1e-6)
    try:
        n = int(round(seconds / work.opt.timestep))
        check = max(1, int(round(0.05 / work.opt.timestep)))
        for i in range(n):
            mujoco.mj_step(work, d)
            if i % check == 0:
                if _went_bad(d) or not np.all(np.isfinite(d.qacc)):
                    raise SettleError(f"settling diverged by t = {d.time:.4f} s")
                if np.abs(d.qvel).max() < tol and np.abs(d.qacc).max() < 100 * tol:
                    break
        # Nearly neutral modes (a free wheel rolling on its patch) creep on; the Newton polish
        # finds the equilibrium without them. Refuse only states that are still really moving.
        if _went_bad(d) or not np.all(np.isfinite(d.qacc)):
            raise SettleError(f"settling diverged by t = {d.time:.4f} s")
        if np.abs(d.qvel).max() > 1e3 * tol:
            raise SettleError(
                f"settling did not converge in {seconds} s: max |qvel| = {np.abs(d.qvel).max():.3g}"
            )
        return d.qpos.copy(), d.act.copy()
    finally:
        work.opt.timestep, work.dof_damping[:] = timestep, damping


def newton_equilibrium(
    m: mujoco.MjModel,
    qpos: np.ndarray,
    act: np.ndarray,
    *,
    iterations: int = 60,
    rcond: float = FINE_RCOND,
) -> tuple[np.ndarray, float]:
    """Newton's method on the step map's fixed point at zero velocity, from ``qpos``, with a
    backtracking line search on the norm of the fixed-point residual: ``(qpos, step
    residual)`` (infinite where a step went bad). Directions below ``rcond`` of the stiffest
    are left alone. Stops at `NEWTON_FLOOR`, when no step along Newton's direction lowers the
    residual, or after ``iterations``; the caller judges the step residual."""
    d = mujoco.MjData(m)
    A = np.zeros((2 * m.nv + m.na, 2 * m.nv + m.na))
    qpos = np.asarray(qpos, float).copy()
    g = _fixed_point_residual(m, qpos, act, d)
    for _ in range(iterations):
        if not np.abs(g).max() > NEWTON_FLOOR:  # converged, or not finite
            break
        dq = _newton_step(m, qpos, act, g, d, A, rcond)
        for alpha in (1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125):
            trial = qpos.copy()
            mujoco.mj_integratePos(m, trial, dq, alpha)
            g_trial = _fixed_point_residual(m, trial, act, d)
            if np.linalg.norm(g_trial) < np.linalg.norm(g):
                qpos, g = trial, g_trial
                break
        else:
            break
    residual = float(np.abs(g).max())
    return qpos, residual if math.isfinite(residual) else math.inf


def _fixed_point_residual(
    m: mujoco.MjModel, qpos: np.ndarray, act: np.ndarray, d: mujoco.MjData
) -> np.ndarray:
    """``(q_1 - q_0, v_1)`` over one step from ``(qpos, v = 0)``, (2 nv,): zero at an equilibrium;
    infinite where MuJoCo found the step bad. ``d`` is work space, reset first (no warm start,
    plastic states at rest, warnings cleared), as a fresh one."""
    mujoco.mj_resetData(m, d)
    d.qpos[:], d.act[:] = qpos, act
    mujoco.mj_step(m, d)
    if _went_bad(d):
        return np.full(2 * m.nv, np.inf)
    dq = np.zeros(m.nv)
    mujoco.mj_differentiatePos(m, dq, 1.0, qpos, d.qpos)
    return np.concatenate([dq, d.qvel])


def _newton_step(
    m: mujoco.MjModel,
    qpos: np.ndarray,
    act: np.ndarray,
    g: np.ndarray,
    d: mujoco.MjData,
    A: np.ndarray,
    rcond: float,
) -> np.ndarray:
    """The least-squares Newton step ``dq`` on the step map's fixed point at ``qpos``, whose
    residual is ``g``: with the step linearised, ``[A_qq - I; A_vq] dq = -g``, cut at ``rcond``:
    neutral directions are left alone rather than pushed by a huge step. ``d`` and ``A`` are
    work space."""
    nv = m.nv
    mujoco.mj_resetData(m, d)
    d.qpos[:], d.act[:] = qpos, act
    mujoco.mj_forward(m, d)
    transition_fd(
        m, d, 1e-7, A, one_sided_pair=True
    )  # the same arithmetic with or without a plastic state
    J = A[: 2 * nv, :nv] - np.vstack([np.eye(nv), np.zeros((nv, nv))])
    dq, *_ = np.linalg.lstsq(J, -g, rcond=rcond)
    return dq


def transition_fd(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    eps: float,
    A,
    B=None,
    C=None,
    D=None,
    *,
    one_sided_pair: bool = False,
) -> None:
    """Centred finite-difference derivatives of the step map (`mujoco.mjd_transitionFD`), into
    the arrays given. MuJoCo 4.0.1's centred differences halve the position rows of a model with
    a plastic state (a yielding spring); for such a model the mean of a forward and a backward
    difference, the same centred difference, is taken instead (and for any model with
    ``one_sided_pair``, so that a model and its twin without the plastic state are
    differentiated by the same arithmetic). A model with yielding tendons (Iwan friction,
    `rig.model.friction`) is differentiated by stepping it (`_stepped_transition_fd`): MuJoCo
    4.0.1's differences of such a model step its perturbed states with the tendons' plastic
    state reset, as if every tendon's rest length were zero.

    Differentiated on a copy of ``d``: MuJoCo's differences restore the state they perturb but
    leave its derived quantities (sensors, tendon lengths) at the last perturbed evaluation,
    which a caller reading ``d`` afterwards (a settled state's wire length, the armature's place)
    would take for the settled ones."""
    d = copy.copy(d)
    if np.any(m.tendon_plasticadr >= 0):
        _stepped_transition_fd(m, d, eps, A, B, C, D)
        return
    if not (m.nplastic or one_sided_pair):
        mujoco.mjd_transitionFD(m, d, eps, True, A, B, C, D)
        return
    outs = [X for X in (A, B, C, D)]
    parts = []
    for step in (eps, -eps):
        work = [None if X is None else np.zeros_like(X) for X in outs]
        mujoco.mjd_transitionFD(m, d, step, False, *work)
        parts.append(work)
    for X, forward, backward in zip(outs, *parts):
        if X is not None:
            X[:] = 0.5 * (forward + backward)


class _SteppedDifferences:
    """Centred differences of one `mj_step` about ``d`` (state ``[dq, dv, dact]`` in the tangent
    space, as `mujoco.mjd_transitionFD`), each perturbed step started from ``d``'s full physics
    state (plastic state included) with only its own input perturbed; the sensors are those
    `mj_step` computes, of the state it starts from."""

    def __init__(self, m: mujoco.MjModel, d: mujoco.MjData):
        self.m = m
        self.spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.nominal = np.empty(mujoco.mj_stateSize(m, self.spec))
        mujoco.mj_getState(m, d, self.nominal, self.spec)
        self.ctrl0 = np.array(d.ctrl)
        self.work = mujoco.MjData(m)
        self.next = mujoco.MjData(m)
        mujoco.mj_setState(m, self.next, self.nominal, self.spec)
        self.next.ctrl[:] = self.ctrl0
        mujoco.mj_step(m, self.next)

    def _step(self, dx, du, dforce) -> tuple[np.ndarray, np.ndarray]:
        m, work, nv = self.m, self.work, self.m.nv
        mujoco.mj_setState(m, work, self.nominal, self.spec)
        work.ctrl[:] = self.ctrl0 + du
        work.qfrc_applied[:] = dforce
        mujoco.mj_integratePos(m, work.qpos, dx[:nv], 1.0)
        work.qvel[:] += dx[nv : 2 * nv]
        work.act[:] += dx[2 * nv :]
        mujoco.mj_step(m, work)
        out = np.empty(2 * nv + m.na)
        mujoco.mj_differentiatePos(m, out[:nv], 1.0, self.next.qpos, work.qpos)
        out[nv : 2 * nv] = work.qvel - self.next.qvel
        out[2 * nv :] = work.act - self.next.act
        return out, np.array(work.sensordata)

    def column(self, eps: float, dx=None, du=None, dforce=None) -> tuple[np.ndarray, np.ndarray]:
        """(d next state, d sensors) per unit of the perturbation ``(dx, du, dforce)``."""
        m = self.m
        dx = np.zeros(2 * m.nv + m.na) if dx is None else dx
        du = np.zeros(m.nu) if du is None else du
        dforce = np.zeros(m.nv) if dforce is None else dforce
        plus, s_plus = self._step(eps * dx, eps * du, eps * dforce)
        minus, s_minus = self._step(-eps * dx, -eps * du, -eps * dforce)
        return (plus - minus) / (2 * eps), (s_plus - s_minus) / (2 * eps)


def _stepped_transition_fd(m: mujoco.MjModel, d: mujoco.MjData, eps: float, A, B, C, D) -> None:
    """`mujoco.mjd_transitionFD`'s matrices by `_SteppedDifferences`."""
    diff = _SteppedDifferences(m, d)
    nx = 2 * m.nv + m.na
    for j in range(nx):
        col, scol = diff.column(eps, dx=np.eye(nx)[j])
        if A is not None:
            A[:, j] = col
        if C is not None:
            C[:, j] = scol
    for j in range(m.nu):
        col, scol = diff.column(eps, du=np.eye(m.nu)[j])
        if B is not None:
            B[:, j] = col
        if D is not None:
            D[:, j] = scol


def force_columns(
    m: mujoco.MjModel, d: mujoco.MjData, directions: np.ndarray, eps: float
) -> np.ndarray:
    """``(2 nv + na, k)``: the step map's derivative with respect to a scalar force along each
    generalised-force direction (rows of ``directions``, ``(k, nv)``, applied as
    ``qfrc_applied``): the input column a motor on a tendon would have, for a model that has no
    such motor (a friction element's force, fed back by the quasi-linear twin)."""
    diff = _SteppedDifferences(m, d)
    return np.stack([diff.column(eps, dforce=g)[0] for g in np.atleast_2d(directions)], axis=1)


def step_residual(
    m: mujoco.MjModel, qpos: np.ndarray, act: np.ndarray, d: mujoco.MjData | None = None
) -> float:
    """Max |change| of (q, v) over one step from (qpos, v = 0): zero at an equilibrium, infinite
    where the step went bad (``d``: work space, else a fresh `MjData`)."""
    return float(
        np.abs(_fixed_point_residual(m, qpos, act, mujoco.MjData(m) if d is None else d)).max()
    )


def polish(
    m: mujoco.MjModel,
    qpos: np.ndarray,
    act: np.ndarray,
    iterations: int = 3,
    rcond: float = FINE_RCOND,
) -> np.ndarray:
    """A few Newton steps (`newton_equilibrium`) from a state that is nearly an equilibrium (a
    settled simulation stops at |qvel| ~ 1e-6, and nearly neutral modes creep on for seconds)."""
    return newton_equilibrium(m, qpos, act, iterations=iterations, rcond=rcond)[0]

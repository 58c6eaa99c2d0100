"""Shaker tests in the time domain: MuJoCo simulates each line from the settled state.

`stepped_sine` runs every line of a `SteppedSine` as an independent trajectory with
`mujoco.rollout` (lines of similar length in one batch, several threads), then demodulates
force and responses over the whole-period measurement window. Force and responses are read at
the same steps. With an ideal actuator (``input="hub:z"``) the force is its command; driving
the shaker (``input="shaker"``) it is the load-cell reading.
"""

from __future__ import annotations

import os
import sys
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import mujoco.rollout
import numpy as np

import fbs

from .assembly import settled_data, stick
from .excitation import BurstRandom, Multisine, SteppedSine, Sweep
from .frf import coherence, demodulate, h1, h2, periodic_spectra, spectra
from .linear import _input_weights, _output_rows, linearize, load_cell_force_rows

__all__ = ["stepped_sine", "multisine", "transient", "DivergenceError", "SensorNoise"]


@dataclass(frozen=True)
class SensorNoise:
    """Seeded white noise added to the measured force (N RMS) and responses (RMS, in the
    sensors' units: m for positions, rad for rotations) before estimation."""

    force_rms_n: float = 0.0
    response_rms: float = 0.0
    seed: int = 0

    def __post_init__(self):
        if self.force_rms_n < 0 or self.response_rms < 0:
            raise ValueError(f"noise levels must be non-negative; got force_rms_n={self.force_rms_n}, response_rms={self.response_rms}")


@dataclass(frozen=True)
class _Readout:
    """Which sensor rows a test records and how they map onto the output DOFs and the force.

    Driving the shaker (``input="shaker"``) the force is what the load cell reads (the stinger's
    or wire's spring force), as on the real rig; an ideal actuator's force is its command.
    """

    rows: np.ndarray          # all recorded sensor rows: responses, then load cell
    y0: np.ndarray            # their values at the settled state
    maps: list                # per output: (rows, projection)
    n_response_rows: int
    load_cell_weights: np.ndarray | None
    input_label: str
    outputs: tuple
    nq: int

    @classmethod
    def of(cls, model, d0, input: str, outputs: Sequence[str]) -> "_Readout":
        maps = [_output_rows(model, d0, label) for label in outputs]
        rows = np.concatenate([r for r, _ in maps])
        lc_rows, lc_w = load_cell_force_rows(model) if input == "shaker" else (np.zeros(0, int), None)
        rows_all = np.concatenate([rows, lc_rows])
        return cls(rows_all, np.array(d0.sensordata[rows_all]), maps, rows.size, lc_w,
                   "loadcell" if input == "shaker" else input, tuple(outputs), model.nq)

    def keep(self, record: dict | None, state: np.ndarray, y: np.ndarray, force: np.ndarray, dt: float,
             first_step: int = 0) -> None:
        """Fill ``record`` (if given) with the test's time series: ``time_s``, ``force_n``,
        ``response`` (n_step, n_out, sensors' units), ``outputs``, and the poses ``qpos``
        (n_step, nq) at ``qpos_time_s``. rollout's state row i is the state after step i, one
        step later than the sensors of step i, so the poses carry their own time stamps."""
        if record is None:
            return
        record.update(time_s=(first_step + np.arange(y.shape[0])) * dt, force_n=np.asarray(force, float).copy(),
                      response=y.copy(), outputs=list(self.outputs),
                      qpos_time_s=state[:, 0].copy(), qpos=state[:, 1 : 1 + self.nq].copy())  # full-physics state: time, qpos, ...

    def time_series(self, sensordata: np.ndarray, command: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Responses ``(n_step, n_out)`` and force ``(n_step,)`` from one trajectory's sensors."""
        return self.mapped(sensordata[:, self.rows] - self.y0, command)

    def mapped(self, raw: np.ndarray, command: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Responses and force from sensor rows already taken about the settled state."""
        y = np.empty((raw.shape[0], len(self.maps)))
        start = 0
        for j, (r, M) in enumerate(self.maps):
            y[:, j] = raw[:, start : start + r.size] @ M[0]
            start += r.size
        force = command if self.load_cell_weights is None else raw[:, self.n_response_rows :] @ self.load_cell_weights
        return y, force


def _progress(done: int, total: int, label: str, enabled: bool) -> None:
    if enabled:
        width = 30
        filled = int(width * done / total)
        sys.stderr.write(f"\r{label}: [{'#' * filled}{'.' * (width - filled)}] {done}/{total} lines")
        if done == total:
            sys.stderr.write("\n")
        sys.stderr.flush()


class DivergenceError(RuntimeError):
    """The simulation produced non-finite values (names the configuration time and line)."""


def _fingerprint(model, excitation, input, outputs, noise, warm_start) -> str:
    """Identity of a stepped-sine test, so a checkpoint is only resumed by the same test."""
    import hashlib

    h = hashlib.sha256()
    for part in (repr(excitation), input, repr(list(outputs)), repr(noise), repr(warm_start),
                 np.asarray(model.qpos0).tobytes(), model.opt.timestep, model.nv, model.nu):
        h.update(part if isinstance(part, bytes) else str(part).encode())
    return h.hexdigest()


def _check_divergence(state, sensordata, dt, label, names) -> None:
    """MuJoCo resets a diverging simulation (warning "Nan, Inf or huge value in QACC") and runs
    on from the model's initial pose, so the time stamp (state[..., 0]) jumps back; NaNs may
    also reach the sensors. Either is reported with the trajectory, time and step."""
    bad = ~np.all(np.isfinite(sensordata), axis=2)
    bad[:, 1:] |= np.diff(state[:, :, 0], axis=1) <= 0
    if bad.any():
        b = int(np.flatnonzero(bad.any(axis=1))[0])
        step = int(np.flatnonzero(bad[b])[0])
        raise DivergenceError(f"{label}: diverged on the {names[b]} at t = {step * dt:.4f} s (step {step})")


def _initial_state(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state, spec)
    return state


def _steady_states(model: mujoco.MjModel, d0: mujoco.MjData, weights: np.ndarray, excitation: SteppedSine) -> list[np.ndarray]:
    """Initial states on each line's linear steady state (warm start).

    For ``u_k = level sin(w k T) = Re(U z^k)`` with ``U = -j level``, the discrete twin's steady
    state is ``x_k = Re(X z^k)``, ``X = (z I - A)^-1 B U``; the run starts at ``x_0 = Re(X)``
    about the equilibrium. The twin holds every dry-friction element stuck
    (`rig.assembly.stick`); whatever it misses (sliding, nonlinearity) is an ordinary transient
    that the settle cycles let decay.
    """
    twin = model.__copy__()
    stick(twin, d0)
    ss = linearize(twin, d0)
    nv = model.nv
    Bu = ss.B @ weights
    work = mujoco.MjData(model)
    states = []
    for f in excitation.frequency_hz:
        z = np.exp(2j * np.pi * f * model.opt.timestep)
        X = np.linalg.solve(z * np.eye(ss.A.shape[0]) - ss.A, Bu * (-1j * excitation.level_n))
        dx = X.real
        work.qpos[:] = d0.qpos
        mujoco.mj_integratePos(model, work.qpos, dx[:nv], 1.0)
        work.qvel[:] = dx[nv : 2 * nv]
        work.act[:] = d0.act + dx[2 * nv :]
        work.time = 0.0
        states.append(_initial_state(model, work))
    return states


def stepped_sine(
    model: mujoco.MjModel,
    excitation: SteppedSine,
    *,
    input: str,
    outputs: Sequence[str],
    quantity: str = "receptance",
    nthread: int | None = None,
    batch: int = 16,
    warm_start: bool = True,
    noise: SensorNoise | None = None,
    progress: bool = False,
    label: str = "stepped sine",
    checkpoint: str | os.PathLike | None = None,
    record: dict | None = None,
) -> fbs.FRF:
    """Stepped-sine FRF of ``outputs`` to ``input`` (labels as `rig.linear_frf`).

    ``input="shaker"`` drives the shaker coil and divides by the load-cell force (input label
    ``"loadcell"``), as the real rig does; an ideal actuator label divides by its command.
    ``warm_start`` starts every line on the friction-free twin's steady state, so a few settle
    cycles suffice; without it every line starts from rest and must settle out its transient.
    ``checkpoint`` names an HDF5 file that receives every finished batch of lines; run again
    with the same file after an interrupt and the finished lines are not redone.
    Deterministic: the same model and excitation give the same FRF bit for bit.
    A ``record`` dict receives each line's last measured cycle as the analyser saw it (with
    the noise, if any): ``last_cycles`` maps the line (Hz) to ``(force_n (n,), response (n,
    n_out))``, plus ``outputs`` and ``timestep_s``. The checkpoint keeps these cycles too, so
    lines finished before a resume still have theirs.
    """
    d0 = settled_data(model)
    weights = _input_weights(model, d0, input)
    readout = _Readout.of(model, d0, input, outputs)
    maps, rows_all, y0, lc_w = readout.maps, readout.rows, readout.y0, readout.load_cell_weights
    state0 = _initial_state(model, d0)
    starts = _steady_states(model, d0, weights, excitation) if warm_start else [state0] * excitation.frequency_hz.size
    dt = model.opt.timestep
    lines = excitation.frequency_hz
    signals = [excitation.line(f, dt) for f in lines]
    order = np.argsort([len(x) for x, _ in signals])
    nthread = nthread or max(1, os.cpu_count() or 1)
    datas = [mujoco.MjData(model) for _ in range(nthread)]
    H = np.zeros((lines.size, len(outputs), 1), dtype=complex)
    done = np.zeros(lines.size, dtype=bool)
    cycles: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # line index -> its last (force, response) cycle
    keep_cycles = record is not None or checkpoint is not None
    fingerprint = _fingerprint(model, excitation, input, outputs, noise, warm_start)
    if checkpoint is not None:
        from .store import read_checkpoint

        previous = read_checkpoint(checkpoint, label, fingerprint)
        if previous is not None:
            H[:], done[:], cycles = previous
    order = np.array([k for k in order if not done[k]], dtype=int)
    for start in range(0, order.size, batch):
        group = order[start : start + batch]
        n_step = max(len(signals[k][0]) for k in group)
        control = np.zeros((group.size, n_step, model.nu))
        for b, k in enumerate(group):
            x = signals[k][0]
            control[b, : x.size] = x[:, None] * weights[None, :]
        initial = np.stack([starts[k] for k in group])
        state, sensordata = mujoco.rollout.rollout(model, datas, initial, control)
        _check_divergence(state, sensordata, dt, label, [f"{lines[k]:g} Hz line" for k in group])
        for b, k in enumerate(group):
            x, first = signals[k]
            # rollout records, for step i, the sensors its forward pass computed: the state at
            # t_i with the control of step i, the same pairing as the linearisation's
            # y_k = C x_k + D u_k. Force and response are therefore taken at the same indices.
            window = slice(first, x.size)
            y = sensordata[b, window][:, rows_all] - y0
            force = x[window]
            if noise is not None:
                rng = np.random.default_rng([noise.seed, int(k)])
                y = y + noise.response_rms * rng.standard_normal(y.shape)
                force = force + noise.force_rms_n * rng.standard_normal(force.shape)
            if keep_cycles:
                n_cycle = min(y.shape[0], int(round(1.0 / (lines[k] * dt))))
                yy, ff = readout.mapped(y[-n_cycle:], force[-n_cycle:])
                cycles[int(k)] = (ff.copy(), yy.copy())
            Y = demodulate(y, dt, lines[k])
            f_amp = demodulate(force, dt, lines[k]) if lc_w is None else Y[readout.n_response_rows :] @ lc_w
            start_col = 0
            for j, (r, M) in enumerate(maps):
                H[k, j, 0] = (M @ Y[start_col : start_col + r.size])[0] / f_amp
                start_col += r.size
            done[k] = True
        if checkpoint is not None:
            from .store import write_checkpoint

            write_checkpoint(checkpoint, label, lines, H, done, outputs, [readout.input_label], fingerprint, cycles)
        _progress(int(done.sum()), lines.size, label, progress)
    if record is not None:
        record.setdefault("last_cycles", {}).update({float(lines[k]): cycles[k] for k in sorted(cycles)})
        record.update(outputs=list(outputs), timestep_s=dt)
    return fbs.FRF(lines, H, outputs, [readout.input_label], "receptance").to(quantity)


def _one_record(model, input: str, outputs: Sequence[str], command: np.ndarray, label: str, name: str):
    """One rollout from the settled state driven by ``command`` (N, per step) on ``input``;
    returns the readout and the trajectory's state and sensor rows, checked for divergence."""
    d0 = settled_data(model)
    control = command[None, :, None] * _input_weights(model, d0, input)[None, None, :]
    state, sensordata = mujoco.rollout.rollout(model, mujoco.MjData(model), _initial_state(model, d0)[None], control)
    _check_divergence(state, sensordata, model.opt.timestep, label, [name])
    return _Readout.of(model, d0, input, outputs), state, sensordata


def multisine(
    model: mujoco.MjModel,
    excitation: Multisine,
    *,
    input: str,
    outputs: Sequence[str],
    quantity: str = "receptance",
    settle_periods: int = 2,
    measure_periods: int = 2,
    record: dict | None = None,
) -> tuple[fbs.FRF, np.ndarray]:
    """Periodic multisine FRF (H1 at the excited bins, leakage-free) and its coherence.

    The first ``settle_periods`` periods let the transient from the settled state die out; the
    next ``measure_periods`` are averaged. Returns ``(FRF, coherence (n_freq, n_out))``.
    Driving the shaker (``input="shaker"``) the force is the load-cell reading. A ``record``
    dict receives the measured periods' time series (see `_Readout.keep`).
    """
    if settle_periods < 0 or measure_periods < 1:
        raise ValueError(f"need settle_periods >= 0 and measure_periods >= 1; got {settle_periods}, {measure_periods}")
    dt = model.opt.timestep
    period = excitation.period(dt)
    n = period.size
    command = np.tile(period, settle_periods + measure_periods)
    readout, state, sensordata = _one_record(model, input, outputs, command, "multisine", "multisine record")
    keep = slice(settle_periods * n, None)
    y, force = readout.time_series(sensordata[0, keep], command[keep])
    readout.keep(record, state[0, keep], y, force, dt, first_step=settle_periods * n)
    s = periodic_spectra(force, y, dt, period_samples=n).at(excitation.bins())
    frf = fbs.FRF(s.frequency_hz, h1(s)[:, :, None], outputs, [readout.input_label], "receptance").to(quantity)
    return frf, coherence(s)


RINGING_LIMIT = 1e-2  # response RMS at a record's end over its overall peak: above it, leakage shows


def _warn_if_still_ringing(y: np.ndarray, dt: float, excitation) -> None:
    """A rectangular transform is leakage-free only if the response has died out by the end of
    each frame (burst random) or of the record (sweep plus its tail); warn when it has not."""
    frame = int(round(excitation.frame_s / dt)) if isinstance(excitation, BurstRandom) else y.shape[0]
    ends = y[: y.shape[0] // frame * frame].reshape(-1, frame, y.shape[1])[:, -max(1, frame // 50) :]
    ratio = float(np.sqrt((ends**2).mean(axis=(0, 1))).max() / max(np.abs(y).max(), np.finfo(float).tiny))
    if ratio > RINGING_LIMIT:
        what = "frame" if isinstance(excitation, BurstRandom) else "record (sweep plus tail)"
        warnings.warn(f"response has not died out at the end of each {what}: {ratio:.1e} of its peak; "
                      f"lengthen {'frame_s' if isinstance(excitation, BurstRandom) else 'tail_s'} or expect leakage",
                      stacklevel=3)


def transient(
    model: mujoco.MjModel,
    excitation: Sweep | BurstRandom,
    *,
    input: str,
    outputs: Sequence[str],
    tail_s: float = 3.0,
    quantity: str = "receptance",
    noise: SensorNoise | None = None,
    record: dict | None = None,
) -> tuple[fbs.FRF, fbs.FRF, np.ndarray]:
    """Sweep or burst-random test: H1, H2 and coherence.

    One trajectory from the settled state. Burst random: one rectangular segment per frame (the
    response dies out within it), averaged. Sweep: followed by ``tail_s`` of silence so the
    response dies out, then one rectangular transform of the whole record (a sweep is not
    stationary, so Welch segments would smear it; one average gives coherence 1 by
    construction). Returns ``(H1, H2, coherence (n_freq, n_out))`` on the lines in the band.
    Driving the shaker (``input="shaker"``) the force is the load-cell reading. A ``record``
    dict receives the whole record's time series, noise included (see `_Readout.keep`).
    """
    if tail_s < 0:
        raise ValueError(f"tail_s must be non-negative; got {tail_s}")
    dt = model.opt.timestep
    x = excitation.signal(dt)
    if isinstance(excitation, Sweep):
        x = np.concatenate([x, np.zeros(int(round(tail_s / dt)))])
    readout, state, sensordata = _one_record(model, input, outputs, x, "transient test", type(excitation).__name__)
    y, force = readout.time_series(sensordata[0], x)
    _warn_if_still_ringing(y, dt, excitation)
    if noise is not None:
        rng = np.random.default_rng(noise.seed)
        y = y + noise.response_rms * rng.standard_normal(y.shape)
        force = force + noise.force_rms_n * rng.standard_normal(force.shape)
    readout.keep(record, state[0], y, force, dt)
    if isinstance(excitation, BurstRandom):
        n = int(round(excitation.frame_s / dt))
        s = spectra(force, y, dt, segment_samples=n, overlap=0.0, window="rect")
    else:
        s = spectra(force, y, dt, segment_samples=force.size, overlap=0.0, window="rect")
    band = (s.frequency_hz >= excitation.f_min) & (s.frequency_hz <= excitation.f_max)
    s = s.at(np.flatnonzero(band))
    inp = [readout.input_label]
    H1 = fbs.FRF(s.frequency_hz, h1(s)[:, :, None], outputs, inp, "receptance").to(quantity)
    H2 = fbs.FRF(s.frequency_hz, h2(s)[:, :, None], outputs, inp, "receptance").to(quantity)
    return H1, H2, coherence(s)

"""Shaker tests in the time domain, on `mujoco.rollout` from the settled state.

* `stepped_sine` (`rig.measure.stepped_sine`): one line at a time, each until it has settled.
* `multisine`: a periodic multisine, H1 at its lines, leakage-free; several random-phase
  realisations in parallel for a nonlinear rig's best linear approximation.
* `transient`: a sweep or burst random, H1, H2 and coherence.

Force and responses are read at the same steps. With an ideal actuator (``input="hub:z"``) the
force is its command; driving the shaker (``input="shaker"``) it is the load-cell reading.
"""

from __future__ import annotations

import dataclasses
import os
import warnings
from collections.abc import Sequence

import mujoco
import mujoco.rollout
import numpy as np

import fbs

from ..errors import ConfigError
from ..model.build import settled_data
from .estimation import Spectra, coherence, h1, h2, periodic_spectra, spectra
from .excitation import BurstRandom, Multisine, Sweep
from .labels import input_weights
from .readout import (
    Readout,
    SensorNoise,
    TireContact,
    check_divergence,
    check_shaker,
    check_tire_on_road,
    check_wire_taut,
    initial_state,
)
from .stepped_sine import stepped_sine

__all__ = ["stepped_sine", "multisine", "transient", "SensorNoise"]


def _records(
    model,
    input: str,
    outputs: Sequence[str],
    commands: np.ndarray,
    label: str,
    names: Sequence[str],
    level_n: float,
    nthread: int | None = None,
):
    """Rollouts from the settled state, one per row of ``commands`` (N, per step) on ``input``, on
    ``nthread`` threads; returns the readout and the trajectories' states and sensor rows,
    checked for divergence and for a wire gone slack (at ``level_n``, for the message)."""
    d0 = settled_data(model)
    control = commands[:, :, None] * input_weights(model, d0, input)[None, None, :]
    nthread = max(1, min(commands.shape[0], nthread or os.cpu_count() or 1))
    data = [mujoco.MjData(model) for _ in range(nthread)]
    initial = np.repeat(initial_state(model, d0)[None], commands.shape[0], axis=0)
    state, sensordata = mujoco.rollout.rollout(
        model, data if nthread > 1 else data[0], initial, control
    )
    check_divergence(state, sensordata, model.opt.timestep, label, list(names))
    check_wire_taut(model, sensordata, model.opt.timestep, label, list(names), level_n)
    if input == "shaker":
        check_shaker(model, sensordata, commands, model.opt.timestep, label, list(names), level_n)
    check_tire_on_road(
        TireContact.of(model), sensordata, model.opt.timestep, label, list(names), level_n
    )
    return Readout.of(model, d0, input, outputs), state, sensordata


def multisine(
    model: mujoco.MjModel,
    excitation: Multisine,
    *,
    input: str,
    outputs: Sequence[str],
    quantity: str = "receptance",
    settle_periods: int = 2,
    measure_periods: int = 2,
    realizations: int = 1,
    nthread: int | None = None,
    record: dict | None = None,
    noise: SensorNoise | None = None,
) -> tuple[fbs.FRF, np.ndarray]:
    """Periodic multisine FRF (H1 at the excited bins, leakage-free) and its coherence.

    The first ``settle_periods`` periods let the transient from the settled state die out; the
    next ``measure_periods`` are averaged. ``realizations`` runs that many multisines with
    independent random phases (seeds ``excitation.seed``, ``+ 1``, ...), in parallel on
    ``nthread`` threads, and averages their spectra: the best linear approximation of a
    nonlinear (frictional) rig, whose coherence then falls where the distortion is, as
    Pintelon and Schoukens measure it. Returns ``(FRF, coherence (n_freq, n_out))``. Driving the
    shaker (``input="shaker"``) the force is the load-cell reading. A ``record`` dict receives
    the first realisation's measured periods (see `Readout.keep`). ``noise`` adds the sensors'
    noise to each realisation's measured periods (`SensorNoise.applied`, seeded per
    realisation).
    """
    for name, value, least in (
        ("settle_periods", settle_periods, 0),
        ("measure_periods", measure_periods, 1),
        ("realizations", realizations, 1),
    ):
        if not isinstance(value, (int, np.integer)) or value < least:
            raise ConfigError(f"{name} must be an integer of at least {least}; got {value!r}")
    dt = model.opt.timestep
    periods = [
        dataclasses.replace(excitation, seed=excitation.seed + r).period(dt)
        for r in range(realizations)
    ]
    n = periods[0].size
    commands = np.stack([np.tile(p, settle_periods + measure_periods) for p in periods])
    readout, state, sensordata = _records(
        model,
        input,
        outputs,
        commands,
        "multisine",
        [f"multisine realisation {r}" for r in range(realizations)],
        excitation.level_n,
        nthread,
    )
    keep = slice(settle_periods * n, None)
    parts = []
    for r in range(realizations):
        y, force = readout.time_series(sensordata[r, keep], commands[r, keep])
        if noise is not None:
            y, force = noise.applied(y, force, dt, np.random.default_rng([noise.seed, r]))
        if r == 0:
            readout.keep(record, state[0, keep], y, force, dt, first_step=settle_periods * n)
        parts.append(periodic_spectra(force, y, dt, period_samples=n).at(excitation.bins()))
    s = Spectra(
        parts[0].frequency_hz,
        *(np.mean([getattr(p, g) for p in parts], axis=0) for g in ("G_ff", "G_fx", "G_xx")),
        sum(p.n_avg for p in parts),
    )
    frf = fbs.FRF(
        s.frequency_hz, h1(s)[:, :, None], outputs, [readout.input_label], "receptance"
    ).to(quantity)
    return frf, coherence(s)


RINGING_LIMIT = (
    1e-2  # response RMS at a record's end over its overall peak: above it, leakage shows
)


def _warn_if_still_ringing(y: np.ndarray, dt: float, excitation) -> None:
    """A rectangular transform is leakage-free only if the response has died out by the end of
    each frame (burst random) or of the record (sweep plus its tail); warn when it has not."""
    frame = (
        int(round(excitation.frame_s / dt)) if isinstance(excitation, BurstRandom) else y.shape[0]
    )
    ends = y[: y.shape[0] // frame * frame].reshape(-1, frame, y.shape[1])[
        :, -max(1, frame // 50) :
    ]
    ratio = float(
        np.sqrt((ends**2).mean(axis=(0, 1))).max() / max(np.abs(y).max(), np.finfo(float).tiny)
    )
    if ratio > RINGING_LIMIT:
        what = "frame" if isinstance(excitation, BurstRandom) else "record (sweep plus tail)"
        longer = (
            "lengthen the frames (BurstRandom.frame_s; rig run's frame is 1/--df: a smaller --df)"
            if isinstance(excitation, BurstRandom)
            else "lengthen the tail (tail_s; rig run --tail-s)"
        )
        warnings.warn(
            f"response has not died out at the end of each {what}: {ratio:.1e} of its peak; {longer} or expect leakage",
            stacklevel=3,
        )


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
    dict receives the whole record's time series, noise included (see `Readout.keep`).
    """
    if tail_s < 0:
        raise ConfigError(f"tail_s must be non-negative; got {tail_s}")
    dt = model.opt.timestep
    x = excitation.signal(dt)
    if isinstance(excitation, Sweep):
        x = np.concatenate([x, np.zeros(int(round(tail_s / dt)))])
    readout, state, sensordata = _records(
        model,
        input,
        outputs,
        x[None],
        "transient test",
        [type(excitation).__name__],
        excitation.level_n,
    )
    y, force = readout.time_series(sensordata[0], x)
    _warn_if_still_ringing(y, dt, excitation)
    if noise is not None:
        y, force = noise.applied(y, force, dt, np.random.default_rng(noise.seed))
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

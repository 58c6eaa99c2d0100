"""The stepped sine at its floor: every line runs only as long as it takes to settle.

Each line starts on the linear steady state of the model itself linearised at rest, where every
dry-friction element is stuck (`rig.measure.linear.linearize` with ``stuck=True``; the warm
start), and runs half a cycle at a time, in growing chunks, in `mujoco.rollout`. The settled
model's own undriven motion (a drift from the round-off of its equilibrium, about 1e-8 N in the
tire's 10 km struts, which a slow mode carries for seconds) is recorded once and taken off every
line, as an analyser takes off a background. Force and responses over one-cycle windows are
fitted by least squares (`rig.measure.estimation.sine_fit`: the fundamental, its 2nd and 3rd
harmonics and an offset over the window's samples, which need not be a whole number), so no
sample is lost to a window that assumes whole periods and a frictional line's distortion does
not pass for a transient. The line has settled when the change of its FRF between its last
cycle and the cycle that ended half a period earlier (not the cycle before it: half a cycle
apart, the same check costs half a cycle less), relative to the peak of the stuck
linearisation's FRF of each output and extrapolated over the slowest decay of the modes the
test excites and observes (the system's own decay), is within the excitation's tolerance; a
line that reaches its cap is kept, reported and warned about. The FRF is the least-squares fit over the line's last ``measure_cycles``
cycles, with the sensor noise, if any.

Lines run in parallel on a pool of threads, one `mujoco.MjData` each (rollout releases the GIL),
longest first, so no line waits for another's length.
"""

from __future__ import annotations

import math
import os
import threading
import time
import warnings
from collections.abc import Sequence
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass, replace

import mujoco
import mujoco.rollout
import numpy as np

import fbs

from ..errors import ConfigError, DivergenceError, InvalidTestError
from ..io.store import read_checkpoint, write_checkpoint
from ..model.build import settled_data
from ..model.fixtures import SHAKER_FORCE_RATING_N
from ..progress import Progress
from .control import next_drive
from .estimation import sine_fit, sine_power_fraction
from .excitation import SteppedSine, check_resolvable
from .labels import find, input_weights
from .limits import (
    HOLD_MARGIN,
    check_predicted_limits,
    drive_capacity_n,
    round_down,
    travel_room,
    wire_shortening_m,
)
from .linear import linearize_at_rest, transfer
from .quasilinear import friction_loops, line_response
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

__all__ = ["stepped_sine", "SteppedSineResult", "LineResult", "DIAGNOSTICS"]

#: Per-line diagnostics a stepped sine reports (record and checkpoint keys).
DIAGNOSTICS = (
    "cycles",
    "cycle_change",
    "remaining_change",
    "converged",
    "coherence",
    "drive_n",
    "force_n",
    "drive_history_n",
    "drive_limited",
    "frf_variance",
)
#: Fixed-point iterations of the predicted coil drive of a force-controlled line of a model with
#: friction elements (its quasi-linear load-cell force depends on the drive).
DRIVE_PREDICTION_ITERATIONS = 8
#: Bisections of a held line's drive that does not fit at its first-order capacity
#: (`_Plan._held_capacity`): the drive found is below the largest that fits by at most 2^-10 of
#: that capacity, finer than the wire's cycle is sampled (`rig.measure.limits.WIRE_CYCLE_SAMPLES`).
HOLD_BISECTIONS = 10
#: A mode counts for the settling decay if it is at least this coupled to the test's input and
#: outputs (relative to the most coupled mode); modes the drive cannot excite (a free wheel's
#: neutral roll, by symmetry) do not hold a line back.
PARTICIPATION_FLOOR = 1e-10
#: The slowest decay rate (1/s) assumed, whatever the model says: a time constant of 16 s (a
#: slower mode is warned about, since a line's remaining transient is then underestimated).
SLOWEST_DECAY_PER_S = 2 * math.pi * 0.01
#: Frequencies (Hz) of the log grid on which, with the lines and the modes, the stuck
#: linearisation's peak (the scale of a line's change) is sought: a fixed grid, so that a test
#: of a few lines is judged on the same scale as a full one.
SCALE_GRID_POINTS = 400
#: A corrected drive within this relative change of the current one is no correction (a held
#: drive's room, measured, comes back within round-off of the drive itself).
UNCHANGED_DRIVE = 1e-9
#: Part of every test's fingerprint: raised whenever a change alters what a line measures (the
#: controller, the settling), so a checkpoint of the older code is not resumed into a newer test.
MEASUREMENT_REVISION = "2"
#: Seconds between checkpoint writes (and at the end).
CHECKPOINT_EVERY_S = 2.0


@dataclass(frozen=True)
class LineResult:
    """One line: its FRF (outputs, noise included), its last cycle as measured, and how it settled."""

    index: int
    H: np.ndarray  # (n_out,) complex
    last_cycle: tuple  # (force (n,), response (n, n_out)) as the analyser saw it
    cycles: float  # cycles run (a whole number of half cycles)
    cycle_change: (
        float  # change of the FRF between the last cycle and the one half a cycle before it
    )
    remaining_change: float  # that change extrapolated over the slowest decay
    converged: bool
    coherence: (
        np.ndarray
    )  # (n_out,) the share of force and response that is the fundamental (`sine_power_fraction`)
    drive_n: float  # the coil drive's (or the actuator's) amplitude it was measured at
    force_n: float  # the fundamental's amplitude of the force it was measured with (N)
    drive_history_n: np.ndarray  # (max_corrections + 1,) each drive tried, NaN after the last
    drive_limited: bool  # measured at the drive the hardware carries, below the level's
    frf_variance: np.ndarray  # (n_out,) first-order E|dH|^2 of H from the sensor noise (receptance)
    noise_draws: np.ndarray  # (n_draws, n_out) H again under other noise seeds (receptance)


def with_line_noise(
    noise: SensorNoise, y: np.ndarray, force: np.ndarray, f_hz: float, line: int
) -> tuple[np.ndarray, np.ndarray]:
    """A line's measured window with the sensors' noise added, seeded by the noise's seed and
    the line: the response's own white noise, the accelerometer's at this line as displacement
    (``/ omega^2``) and the load cell's."""
    rng = np.random.default_rng([noise.seed, int(line)])
    y = y + noise.response_rms * rng.standard_normal(y.shape)
    force = force + noise.force_rms_n * rng.standard_normal(force.shape)
    if noise.acceleration_rms_m_per_s2 > 0:
        y = y + noise.acceleration_rms_m_per_s2 / (2 * math.pi * f_hz) ** 2 * rng.standard_normal(
            y.shape
        )
    return y, force


def frf_noise_variance(
    noise: SensorNoise | None, H: np.ndarray, force_n: float, f_hz: float, n_samples: int
) -> np.ndarray:
    """First-order variance ``E|dH|^2`` (n_out,) of a line's receptance from the sensors' white
    noise: a least-squares sine fit over ``n_samples`` samples estimates each of an amplitude's
    cosine and sine parts with error variance ``2 sigma^2 / n`` (so ``E|dA|^2 = 4 sigma^2 / n``),
    and ``dH = (dY - H dF) / F``; the response's noise in
    displacement is its own and the accelerometer's at this line (``/ omega^2``)."""
    if noise is None or force_n <= 0:
        return np.zeros(np.shape(H))
    sigma_y2 = (
        noise.response_rms**2 + (noise.acceleration_rms_m_per_s2 / (2 * math.pi * f_hz) ** 2) ** 2
    )
    return 4.0 / n_samples * (sigma_y2 + np.abs(H) ** 2 * noise.force_rms_n**2) / force_n**2


def _frf_of(y: np.ndarray, force: np.ndarray, f_hz: float, dt: float) -> np.ndarray:
    """Response per force, (n_out,), from one window's mapped responses and force."""
    A = sine_fit(np.column_stack([y, force]), dt, f_hz)
    return A[:-1] / A[-1]


class _Background:
    """The settled model's own motion with no drive, recorded in fixed blocks as the lines ask
    for it (so it is the same trajectory whoever asks first): the sensor rows a test records."""

    BLOCK_STEPS = 8192

    def __init__(self, model: mujoco.MjModel, state0: np.ndarray, rows: np.ndarray):
        self.model, self.rows, self.state = model, rows, state0
        self.data = mujoco.MjData(model)
        self.blocks: list[np.ndarray] = []
        self.samples = np.zeros((0, rows.size))
        self.lock = threading.Lock()
        self.warmstart = None

    def __call__(self, first: int, last: int) -> np.ndarray:
        """Its sensor rows at steps ``first ... last - 1``."""
        with self.lock:
            if self.samples.shape[0] < last:
                while sum(b.shape[0] for b in self.blocks) < last:
                    control = np.zeros((1, self.BLOCK_STEPS, self.model.nu))
                    states, sensordata = mujoco.rollout.rollout(
                        self.model,
                        self.data,
                        self.state[None],
                        control,
                        initial_warmstart=self.warmstart,
                    )
                    self.blocks.append(sensordata[0][:, self.rows])
                    self.state, self.warmstart = (
                        states[0, -1],
                        self.data.qacc_warmstart[None].copy(),
                    )
                self.samples = np.concatenate(self.blocks)
            return self.samples[first:last]

    @property
    def steps(self) -> int:
        """Steps simulated so far (serially, shared by every line)."""
        return int(self.samples.shape[0])


class _Plan:
    """What every line of one test shares: the model, the drive, the readout, the warm starts
    and the decay that says when a line has settled."""

    def __init__(
        self,
        model,
        excitation: SteppedSine,
        input: str,
        outputs: Sequence[str],
        warm_start: bool,
        label: str,
        settle_on: Sequence[str] | None = None,
    ):
        self.model, self.excitation = model, excitation
        self.dt = model.opt.timestep
        d0 = settled_data(model)
        self.weights = input_weights(model, d0, input)
        self.shaker = input == "shaker"
        self.readout = Readout.of(model, d0, input, outputs)
        self.tire = TireContact.of(model)
        self.state0 = initial_state(model, d0)
        ss = linearize_at_rest(model, d0)
        self.decay_per_s = self._slowest_decay(ss, label)
        #: whether each line's drive is corrected until the load cell reads the level
        self.controlled = self.shaker and excitation.control == "force" and excitation.level_n > 0
        loops = friction_loops(model, d0)
        #: each line's first drive amplitude (N): the level, or under force control the drive
        #: the model predicts for it
        self.drive = np.full(excitation.frequency_hz.size, excitation.level_n)
        #: each line's largest drive (N): what the hardware carries, where the controller holds it
        self.cap = np.full(excitation.frequency_hz.size, np.inf)
        if self.controlled:
            self.drive = self._predicted_drive(ss, loops)
            if excitation.at_limit == "refuse":
                check_predicted_limits(model, excitation, label)
            else:
                self.cap = self._held_capacity(ss, loops, d0)
                self.drive = np.minimum(self.drive, self.cap)
        #: the limited elements' sensors a held line's travel is measured on (`_travel_of`)
        self.travel = (
            self._travel_sensors(d0) if self.controlled and excitation.at_limit == "hold" else []
        )
        # each line's steady state at its first drive: the warm start, and the tire's check
        steady = (
            [
                self._line_response(ss, loops, f, g)
                for f, g in zip(excitation.frequency_hz, self.drive)
            ]
            if warm_start or self.tire is not None
            else None
        )
        # the hardware's own limits first: a drive past the coil's rating stops on its first step
        if self.tire is not None and not (self.shaker and self.drive.max() > SHAKER_FORCE_RATING_N):
            self._check_tire_predicted(ss, d0, steady, label)
        self.starts = self._steady_states(d0, steady) if warm_start else None
        #: per output: the peak of the stuck linearisation's FRF, the scale of a line's cycle-to-cycle change
        self.scale = np.abs(self._stuck_frf(ss, self._scale_frequencies(ss))).max(axis=0)
        #: the outputs whose change says when a line has settled (all, unless ``settle_on`` names some)
        self.judged = (
            np.arange(len(outputs))
            if settle_on is None
            else np.array([list(outputs).index(o) for o in settle_on])
        )
        self.background = _Background(model, self.state0, self.readout.rows)
        self.noise_draws = 0  # set by `stepped_sine`

    def _modes(self, ss) -> tuple[np.ndarray, np.ndarray]:
        """The stuck linearisation's continuous-time poles (1/s) and whether the input excites
        each and the recorded rows see it (modes the drive cannot excite, such as a free wheel's
        neutral roll by symmetry, do not hold a line back)."""
        lam, V = np.linalg.eig(ss.A)
        b = np.linalg.solve(V, ss.B @ self.weights)
        c = ss.C[self.readout.rows] @ V
        coupling = np.abs(c).max(axis=0) * np.abs(b)
        return np.log(
            lam.astype(complex)
        ) / ss.timestep, coupling >= PARTICIPATION_FLOOR * coupling.max()

    def _slowest_decay(self, ss, label: str) -> float:
        """The slowest decay rate (1/s) among the coupled modes, at least `SLOWEST_DECAY_PER_S`."""
        s, counted = self._modes(ss)
        slowest = float(np.min(-s.real[counted]))
        if slowest <= 0:
            warnings.warn(
                f"{label}: the stuck linearisation has a growing mode ({-slowest:.2e} 1/s): the model is unstable "
                "about its equilibrium and the test will likely diverge",
                stacklevel=4,
            )
        elif slowest < SLOWEST_DECAY_PER_S:
            warnings.warn(
                f"{label}: a mode the test excites decays at {slowest:.2e} 1/s, slower than the "
                f"{SLOWEST_DECAY_PER_S:.3f} 1/s a line's settling assumes at least; lines may stop before "
                "their transient has died out",
                stacklevel=4,
            )
        return max(SLOWEST_DECAY_PER_S, slowest)

    def _scale_frequencies(self, ss) -> np.ndarray:
        """Where the stuck FRF's peak is sought: the lines, the coupled modes' frequencies and a log
        grid, all within the band the time step resolves."""
        top = 1.0 / (8.0 * self.dt)
        s, counted = self._modes(ss)
        modes = np.abs(s.imag[counted]) / (2 * np.pi)
        grid = np.geomspace(0.1, top, SCALE_GRID_POINTS)
        f = np.concatenate(
            [self.excitation.frequency_hz, modes[(modes > 0) & (modes <= top)], grid]
        )
        return np.unique(f)

    def _stuck_frf(self, ss, frequency_hz: np.ndarray) -> np.ndarray:
        """The stuck linearisation's FRF of the outputs per unit force, (n_freq, n_out)."""
        cols = np.arange(ss.B.shape[1])
        raw = transfer(ss, frequency_hz, self.readout.rows, cols) @ self.weights  # (n_freq, n_rows)
        return np.array([self._mapped_frf(r) for r in raw])

    def _line_response(self, ss, loops, f_hz: float, drive_n: float) -> np.ndarray:
        """The complex state amplitude of a line's steady state at a drive amplitude: the stuck
        linearisation's, with the friction elements (if any) at their describing functions."""
        return line_response(ss, loops, ss.B @ self.weights, f_hz, -1j * drive_n)[0]

    def _load_cell_amplitude(self, ss, x: np.ndarray) -> float:
        """The load-cell force amplitude of a steady state's complex amplitude ``x``."""
        rows = self.readout.rows[self.readout.n_response_rows :]
        return float(abs(self.readout.load_cell_weights @ (ss.C[rows] @ x)))

    def _held_capacity(self, ss, loops, d0) -> np.ndarray:
        """Each line's largest held drive (N): `HOLD_MARGIN` of what the hardware carries. First
        by the stuck linearisation's first-order swings (`drive_capacity_n`); then on the line's
        own predicted steady state at that drive (quasi-linear with friction elements, whose
        sliding lets the armature and the wire swing further than stuck: the bare plate slides
        on its bearing), with the wire's shortening its length over the cycle
        (`wire_shortening_m`: a hub that swings far sideways shortens it by the geometry too).
        A line whose steady state does not fit at its first-order capacity is held at the
        largest drive that fits, by bisection (the swings grow with the drive, faster than in
        proportion once the geometry or sliding enters)."""
        m = self.model
        cap = HOLD_MARGIN * drive_capacity_n(m, self.excitation)
        work = mujoco.MjData(m)
        swings = []  # (what a steady state's amplitude swings a limited element by, its room)
        for name, room in travel_room(m, d0).items():
            if name == "armature":
                arm = m.jnt_dofadr[
                    mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "shaker/armature")
                ]
                swings.append((lambda x, arm=arm: abs(x[arm]), room))
            else:
                swings.append((lambda x: wire_shortening_m(m, d0, x[: m.nv], work), room))
        if not swings:
            return cap

        def fits(f_hz: float, drive_n: float) -> bool:
            x = self._line_response(ss, loops, f_hz, drive_n)
            # round-off slack: at a first-order capacity the binding swing is its room itself
            return all(swing(x) <= HOLD_MARGIN * room * (1 + 1e-9) for swing, room in swings)

        for k, f in enumerate(self.excitation.frequency_hz):
            if fits(f, cap[k]):
                continue
            lo, hi = 0.0, cap[k]
            for _ in range(HOLD_BISECTIONS):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if fits(f, mid) else (lo, mid)
            cap[k] = lo
        return cap

    def _check_tire_predicted(self, ss, d0, steady: list[np.ndarray], label: str) -> None:
        """`InvalidTestError` before the first step if a line's steady state at its first drive
        (its quasi-linear one: the stuck linearisation with the friction elements at their
        describing functions) would swing the tire's road force past its static load, so that
        the road would have to pull on it; the time-domain check still watches every step."""
        row = self.tire.road_force_row(ss.C, d0.sensordata)
        f = self.excitation.frequency_hz
        swing = np.abs(np.array(steady) @ row)
        k = int(np.argmax(swing))
        if swing[k] > self.tire.static_n:
            level = self.excitation.level_n
            raise InvalidTestError(
                f"{label}: the tire would leave the road plate on the {f[k]:g} Hz line at {level:g} N: its road "
                f"force would swing by {swing[k]:.1f} N about the {self.tire.static_n:.1f} N it carries at rest "
                f"(predicted before the test); lower the level to at most "
                f"{round_down(level * self.tire.static_n / float(swing[k]))} N"
            )

    def _travel_sensors(self, d0) -> list[tuple[int, float, float, bool]]:
        """Per limited element (`travel_room`): its sensor's address, its settled reading, the
        swing it has room for and whether both directions use that room (the armature's stroke)
        or only a shortening (the wire's slack)."""
        m, out = self.model, []
        for name, room in travel_room(m, d0).items():
            sensor = "shaker/q:armature" if name == "armature" else "len:wire"
            adr = int(m.sensor_adr[find(m, mujoco.mjtObj.mjOBJ_SENSOR, sensor)])
            out.append((adr, float(d0.sensordata[adr]), room, name == "armature"))
        return out

    def _room_scale(self, samples: np.ndarray) -> float:
        """How many times its travel over ``samples`` (n, n_limited) a line may swing to stay
        within `HOLD_MARGIN` of each limited element's room (inf with none)."""
        scale = math.inf
        for j, (_, centre, room, both) in enumerate(self.travel):
            swing = samples[:, j] - centre
            used = float(np.abs(swing).max() if both else max(0.0, -swing.min()))
            if used > 0:
                scale = min(scale, HOLD_MARGIN * room / used)
        return scale

    def _predicted_drive(self, ss, loops) -> np.ndarray:
        """Each line's coil drive that puts the level through the load cell, as the model
        predicts it (the stuck linearisation's; with friction elements, iterated on their
        describing functions, whose force depends on the drive)."""
        level = self.excitation.level_n
        drive = np.empty(self.excitation.frequency_hz.size)
        for k, f in enumerate(self.excitation.frequency_hz):
            g = level
            for _ in range(DRIVE_PREDICTION_ITERATIONS if loops.names else 1):
                g *= level / self._load_cell_amplitude(ss, self._line_response(ss, loops, f, g))
            drive[k] = g
        return drive

    def _steady_states(self, d0, steady: list[np.ndarray]) -> list[np.ndarray]:
        """Initial states on each line's linear steady state at its first drive (``steady``, each
        line's complex state amplitude).

        For ``u_k = a sin(w k T) = Re(U z^k)`` with ``U = -j a``, the discrete model's
        steady state is ``x_k = Re(X z^k)``, ``X = (z I - A)^-1 B U``; the run starts at
        ``x_0 = Re(X)`` about the equilibrium. The linearisation holds every dry-friction element
        stuck; a model with Iwan elements (`rig.model.friction`) has them fed back at their
        describing functions (`rig.measure.quasilinear`: its quasi-linear steady state), so
        that its lines start near the sliding they settle to. Whatever the start misses
        (the plastic states' phase, higher harmonics, nonlinearity) is a transient the line
        settles out.
        """
        m, nv = self.model, self.model.nv
        work = mujoco.MjData(m)
        states = []
        for x in steady:
            dx = x.real
            work.qpos[:] = d0.qpos
            mujoco.mj_integratePos(m, work.qpos, dx[:nv], 1.0)
            work.qvel[:] = dx[nv : 2 * nv]
            work.act[:] = d0.act + dx[2 * nv :]
            work.time = 0.0
            states.append(initial_state(m, work))
        return states

    def _mapped_frf(self, raw: np.ndarray) -> np.ndarray:
        """Response per force (n_out,) from the recorded rows' complex amplitudes per unit drive."""
        readout = self.readout
        y = np.empty(len(readout.maps), dtype=complex)
        start = 0
        for j, (r, M) in enumerate(readout.maps):
            y[j] = raw[start : start + r.size] @ M[0]
            start += r.size
        force = (
            1.0
            if readout.load_cell_weights is None
            else raw[readout.n_response_rows :] @ readout.load_cell_weights
        )
        return y / force

    def extrapolation(self, f_hz: float) -> float:
        """How much of a transient is left, per unit of the change between two estimates half a
        cycle apart: ``r / (1 - r)`` with ``r`` the slowest mode's decay over half a period (at
        least 1)."""
        r = math.exp(-self.decay_per_s / (2.0 * f_hz))
        return max(1.0, r / (1.0 - r))

    def run_line(
        self,
        k: int,
        data: mujoco.MjData,
        noise: SensorNoise | None,
        label: str,
        stop: threading.Event,
    ) -> LineResult | None:
        """Run line ``k`` half a cycle at a time (in growing chunks) until it settles or reaches
        its cap. Its settling is judged on one-cycle windows half a cycle apart: the last cycle
        and the cycle that ended half a period before it. Returns None, unfinished, once ``stop``
        is set (checked between chunks: an interrupted test does not wait for its lines)."""
        exc, dt, readout = self.excitation, self.dt, self.readout
        f = float(exc.frequency_hz[k])
        check_resolvable(f, dt)
        cap, need = 2 * exc.max_line_cycles(f), round(2 * exc.min_cycles())  # in half cycles
        state = self.starts[k] if self.starts is not None else self.state0
        warmstart = None
        halves, chunk = 0, need
        ys, forces = [], []  # the line's mapped samples, chunk by chunk
        travels = []  # the limited elements' sensors, chunk by chunk (a held line's)
        travel_rows = [adr for adr, *_ in self.travel]
        change = remaining = math.inf
        drive = float(self.drive[k])
        history = [drive]
        tried: list[tuple[float, float]] = []  # (drive, load-cell force) of each settled drive
        room_held = False  # the drive stopped rising where the measured travel has no more room
        checked = False  # the force was checked at this drive before the line settled
        since = 0  # half cycles run when the drive last changed: the settling is judged after it

        def window(cycles_from: float, cycles_to: float) -> tuple[np.ndarray, np.ndarray]:
            a, b = exc.cycle_start(f, dt, cycles_from), exc.cycle_start(f, dt, cycles_to)
            return y[a:b], force[a:b]

        while True:
            if stop.is_set():
                return None
            n_new = min(chunk, cap - halves)
            first, last = (
                exc.cycle_start(f, dt, halves / 2),
                exc.cycle_start(f, dt, (halves + n_new) / 2),
            )
            command = exc.force(f, dt, first, last - first, drive)
            control = (command[:, None] * self.weights[None, :])[None]
            states, sensordata = mujoco.rollout.rollout(
                self.model, data, state[None], control, initial_warmstart=warmstart
            )
            check_divergence(
                states,
                sensordata,
                dt,
                label,
                [f"{f:g} Hz line"],
                first_step=first,
                start_time_s=None if first == 0 else float(state[0]),
            )
            check_wire_taut(
                self.model, sensordata, dt, label, [f"{f:g} Hz line"], exc.level_n, first_step=first
            )
            if self.shaker:
                check_shaker(
                    self.model,
                    sensordata,
                    command[None],
                    dt,
                    label,
                    [f"{f:g} Hz line"],
                    exc.level_n,
                    first_step=first,
                )
            check_tire_on_road(
                self.tire, sensordata, dt, label, [f"{f:g} Hz line"], exc.level_n, first_step=first
            )
            warmstart = data.qacc_warmstart[None].copy()
            chunk_y, chunk_force = readout.mapped(
                sensordata[0][:, readout.rows] - self.background(first, last), command
            )
            ys.append(chunk_y)
            forces.append(chunk_force)
            y, force = np.concatenate(ys), np.concatenate(forces)
            ys, forces = [y], [force]
            if travel_rows:
                travels.append(sensordata[0][:, travel_rows])
                travels = [np.concatenate(travels)]
            state = states[0, -1]
            halves += n_new
            end = halves / 2  # cycles run
            if halves - since >= need:
                latest, earlier = (
                    _frf_of(*window(end - 1, end), f, dt),
                    _frf_of(*window(end - 1.5, end - 0.5), f, dt),
                )
                change = float(np.max((np.abs(latest - earlier) / self.scale)[self.judged]))
                remaining = change * self.extrapolation(f)
                settled = remaining <= exc.tolerance
                # A controlled line that has spent half its time left at this drive without
                # settling (a slow, lightly damped mode far from the line) is corrected on the
                # force it has, as a controller would, rather than measured off its level.
                overdue = self.controlled and not checked and 2 * (halves - since) >= cap - since
                if settled or overdue:
                    a, b = exc.cycle_start(f, dt, end - 1), exc.cycle_start(f, dt, end)
                    room = self._room_scale(travels[0][a:b]) if travel_rows else math.inf
                    corrected, room_held = self._corrected_drive(
                        drive, window(end - 1, end)[1], k, label, tried, room, settled
                    )
                    if (
                        corrected is None
                        or len(history) > exc.max_corrections
                        or cap - halves < need  # no time left to settle at another drive
                    ):
                        if settled:
                            break
                        checked = True  # on its level, or it cannot change: settle on
                    else:
                        # settle again at the new drive
                        drive, since, chunk = corrected, halves, need
                        history.append(drive)
                        change = remaining = math.inf
                        checked = False
                        continue
            if halves >= cap:
                break
            chunk = max(1, (halves - since) // 2)  # grow the line by half its length at this drive
        end = halves / 2
        y_m, force_m = window(end - exc.measure_cycles, end)
        draws = np.zeros((0, len(readout.maps)), complex)
        if noise is not None:
            if self.noise_draws:
                draws = np.array(
                    [
                        _frf_of(
                            *with_line_noise(
                                replace(noise, seed=noise.seed + 1 + j), y_m, force_m, f, k
                            ),
                            f,
                            dt,
                        )
                        for j in range(self.noise_draws)
                    ]
                )
            y_m, force_m = with_line_noise(noise, y_m, force_m, f, k)
        n_last = window(end - 1, end)[1].size
        fraction = sine_power_fraction(np.column_stack([y_m, force_m]), dt, f)
        drives = np.full(exc.max_corrections + 1, np.nan)
        drives[: len(history)] = history
        H = _frf_of(y_m, force_m, f, dt)
        force_amplitude = float(abs(sine_fit(force_m[:, None], dt, f)[0]))
        return LineResult(
            k,
            H,
            (force_m[-n_last:].copy(), y_m[-n_last:].copy()),
            end,
            change,
            remaining,
            bool(remaining <= exc.tolerance),
            fraction[:-1] * fraction[-1],
            drive,
            force_amplitude,
            drives,
            bool(drive >= self.cap[k] or room_held),
            frf_noise_variance(noise, H, force_amplitude, f, force_m.size),
            draws,
        )

    def _corrected_drive(
        self,
        drive: float,
        force: np.ndarray,
        k: int,
        label: str,
        tried: list[tuple[float, float]],
        room_scale: float = math.inf,
        settled: bool = True,
    ) -> tuple[float | None, bool]:
        """Under force control, the drive that brings the last cycle's load-cell force (its
        fundamental) to the level (`rig.measure.control.next_drive` on the settled drives
        ``tried``, which a ``settled`` line's extends, and this one), within the line's cap and
        the room its measured travel leaves (``room_scale``), if it is off by more than the
        tolerance and would change by more than round-off, else None; and whether the line is held
        below what it wants by that room."""
        if not self.controlled:
            return None, False
        f_hz = float(self.excitation.frequency_hz[k])
        measured = float(abs(sine_fit(force[:, None], self.dt, f_hz)[0]))
        level = self.excitation.level_n
        if measured > 0 and abs(measured / level - 1.0) <= self.excitation.force_tolerance:
            return None, False
        if measured <= 0:
            raise InvalidTestError(
                f"{label}: the load cell reads no force on the {f_hz:g} Hz line: force control cannot hold "
                f"{level:g} N; check the stinger or wire"
            )
        candidates = [*tried, (drive, measured)]
        if settled:  # a bracket is made of settled forces only: a transient's would mislead it
            tried.append((drive, measured))
        wanted = next_drive(candidates, level, cap_n=float(self.cap[k]))
        corrected = next_drive(candidates, level, cap_n=float(self.cap[k]), room_scale=room_scale)
        held = corrected < wanted
        unchanged = abs(corrected / drive - 1.0) <= UNCHANGED_DRIVE  # round-off of a held drive
        return (None if unchanged else corrected), held


def _fingerprint(model, excitation, input, outputs, noise, warm_start, settle_on=None) -> str:
    """Identity of a stepped-sine test, so a checkpoint is only resumed by the same test: the
    measuring code's revision (`MEASUREMENT_REVISION`), the excitation, labels, noise and the
    whole compiled model (its binary form, so friction, stiffness, masses and options all
    count)."""
    import hashlib
    import pickle

    h = hashlib.sha256()
    parts = [
        MEASUREMENT_REVISION,
        repr(excitation),
        input,
        repr(list(outputs)),
        repr(noise),
        repr(warm_start),
        pickle.dumps(model),
    ]
    if settle_on is not None:
        parts.append(repr(list(settle_on)))
    for part in parts:
        h.update(part if isinstance(part, bytes) else str(part).encode())
    return h.hexdigest()


@dataclass(frozen=True)
class SteppedSineResult:
    """A stepped sine's FRF and what it measured on the way.

    ``last_cycles`` maps each line (Hz) to its last measured cycle as the analyser saw it (with
    the noise, if any): ``(force_n (n,), response (n, n_out))``. Per line, in line order:
    ``cycles`` run, ``cycle_change`` (the FRF's relative change between the last cycle and the
    one half a period before it), ``remaining_change`` (that change extrapolated over the slowest
    decay, ``decay_per_s``), ``converged`` and ``coherence`` (n_lines, n_out): the product of the
    force's and the response's shares of their power that is the fundamental, over the measured
    cycles (1 for a clean line; noise and distortion lower it); ``drive_n``, the drive amplitude
    each line was measured at, ``force_n`` the amplitude of the force it was measured with (the
    load cell's fundamental, noise included), ``drive_history_n`` (n_lines, max_corrections + 1)
    every drive a force-controlled line tried, NaN after its last, ``drive_limited`` whether a
    line was held at the drive the hardware carries (its force below the level), ``frf_variance``
    (n_lines, n_out) the first-order variance of each receptance entry from the sensor noise
    (`frf_noise_variance`; `uncertainty` gives it in the FRF's quantity). ``background_steps``: the
    steps of the undriven run, simulated once for all lines."""

    frf: fbs.FRF
    last_cycles: dict
    outputs: tuple
    timestep_s: float
    decay_per_s: float
    background_steps: int
    cycles: np.ndarray
    cycle_change: np.ndarray
    remaining_change: np.ndarray
    converged: np.ndarray
    coherence: np.ndarray
    drive_n: np.ndarray
    force_n: np.ndarray
    drive_history_n: np.ndarray
    drive_limited: np.ndarray
    frf_variance: np.ndarray
    #: (n_lines, n_draws, n_out) each line's receptance estimated again from its simulated window
    #: under other noise seeds (``noise_draws``; NaN for lines resumed from a checkpoint), or None
    noise_draws: np.ndarray | None = None

    def noise_draw_frfs(self) -> list[fbs.FRF]:
        """The FRF of each noise draw (`noise_draws`), in the result's quantity."""
        if self.noise_draws is None:
            return []
        return [
            self.frf.replace(
                H=fbs.FRF(
                    self.frf.frequency_hz,
                    self.noise_draws[:, j, :, None],
                    self.frf.outputs,
                    self.frf.inputs,
                )
                .to(self.frf.quantity)
                .H
            )
            for j in range(self.noise_draws.shape[1])
        ]

    def uncertainty(self):
        """The FRF's first-order uncertainty from the sensor noise (`frf_variance`, in the FRF's
        quantity), as `fbs.uncertainty.FRFUncertainty` (the noise is circular: no pseudo-variance)."""
        from fbs.frf import _ORDER
        from fbs.uncertainty import FRFUncertainty

        power = _ORDER[self.frf.quantity] - _ORDER["receptance"]
        scale = (2 * np.pi * self.frf.frequency_hz) ** (2 * power)
        variance = self.frf_variance[:, :, None] * scale[:, None, None]
        return FRFUncertainty(variance, np.zeros_like(variance, dtype=complex))

    @property
    def diagnostics(self) -> dict:
        """The per-line arrays (`DIAGNOSTICS`), by name."""
        return {key: getattr(self, key) for key in DIAGNOSTICS}


class _Lines:
    """The lines of one test as they finish: FRF entries, last cycles and diagnostics, by index."""

    def __init__(self, n: int, n_out: int, corrections: int):
        self.noise_draws: np.ndarray | None = None  # (n, n_draws, n_out), lines run here only
        self.H = np.zeros((n, n_out, 1), dtype=complex)
        self.done = np.zeros(n, dtype=bool)
        self.last_cycles: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.diagnostics = {
            "cycles": np.zeros(n),
            "cycle_change": np.full(n, np.nan),
            "remaining_change": np.full(n, np.nan),
            "converged": np.zeros(n, bool),
            "coherence": np.full((n, n_out), np.nan),
            "drive_n": np.full(n, np.nan),
            "force_n": np.full(n, np.nan),
            "drive_history_n": np.full((n, corrections + 1), np.nan),
            "drive_limited": np.zeros(n, bool),
            "frf_variance": np.zeros((n, n_out)),
        }

    def store(self, r: LineResult) -> None:
        if r.noise_draws.size:
            if self.noise_draws is None:
                self.noise_draws = np.full((self.H.shape[0], *r.noise_draws.shape), np.nan + 0j)
            self.noise_draws[r.index] = r.noise_draws
        self.H[r.index, :, 0] = r.H
        self.last_cycles[r.index] = r.last_cycle
        for key in DIAGNOSTICS:
            self.diagnostics[key][r.index] = getattr(r, key)
        self.done[r.index] = True

    def restore(self, previous) -> None:
        """The finished lines of a checkpoint (`rig.io.store.read_checkpoint`'s tuple)."""
        self.H[:], self.done[:], self.last_cycles, saved = previous
        for key in DIAGNOSTICS:
            if key in saved and saved[key].shape == self.diagnostics[key].shape:
                self.diagnostics[key][:] = saved[key]


@dataclass(frozen=True)
class _Checkpoint:
    """The file a stepped sine keeps its finished lines in (`rig.io.store.write_checkpoint`)."""

    path: str | os.PathLike
    label: str
    fingerprint: str
    about: dict | None
    frequency_hz: np.ndarray
    outputs: tuple
    input_label: str

    def read_into(self, lines: _Lines) -> None:
        previous = read_checkpoint(self.path, self.label, self.fingerprint, self.about)
        if previous is not None:
            lines.restore(previous)

    def save(self, lines: _Lines, failure: str = "") -> None:
        if lines.done.any():  # nothing finished, nothing to keep: no file
            about = {**(self.about or {}), **({"failure": failure} if failure else {})}
            write_checkpoint(
                self.path,
                self.label,
                self.frequency_hz,
                lines.H,
                lines.done,
                self.outputs,
                [self.input_label],
                self.fingerprint,
                lines.last_cycles,
                lines.diagnostics,
                about,
            )


def _run_lines(
    plan: _Plan,
    lines: _Lines,
    nthread: int,
    noise: SensorNoise | None,
    label: str,
    bar: Progress,
    checkpoint: _Checkpoint | None,
) -> None:
    """Every unfinished line on a pool of ``nthread`` threads, longest first (a period is 1/f),
    so that the pool ends together; the finished lines saved every `CHECKPOINT_EVERY_S` and at
    the end, whatever ends it (a line that failed on an invalid test marks the save failed; an
    interrupt stops the running lines at their next chunk)."""
    frequency_hz = plan.excitation.frequency_hz
    todo = [int(k) for k in np.argsort(frequency_hz) if not lines.done[k]]
    free = [mujoco.MjData(plan.model) for _ in range(nthread)]
    stop = threading.Event()
    running: dict = {}
    saved_at = time.monotonic()
    failure = ""
    try:
        with ThreadPoolExecutor(max_workers=nthread) as pool:
            try:
                while todo or running:
                    while todo and free:
                        k, data = todo.pop(0), free.pop()
                        running[pool.submit(plan.run_line, k, data, noise, label, stop)] = data
                    finished, _ = wait(running, return_when=FIRST_COMPLETED)
                    failed = None
                    for fut in finished:  # every finished line is kept, even if one of them failed
                        free.append(running.pop(fut))
                        if fut.exception() is not None:
                            failed = failed or fut.exception()
                        else:
                            lines.store(fut.result())
                    if failed is not None:
                        raise failed
                    bar(int(lines.done.sum()))
                    if checkpoint is not None and time.monotonic() - saved_at >= CHECKPOINT_EVERY_S:
                        checkpoint.save(lines)
                        saved_at = time.monotonic()
            except BaseException as exc:
                todo.clear()
                stop.set()  # running lines stop at their next chunk; the pool's shutdown waits for that
                if isinstance(exc, (InvalidTestError, DivergenceError)):
                    failure = str(exc)
                raise
    finally:
        bar.close()
        for fut in running:  # lines that finished while the pool shut down
            if (
                fut.done()
                and not fut.cancelled()
                and fut.exception() is None
                and fut.result() is not None
            ):
                lines.store(fut.result())
        if checkpoint is not None:
            checkpoint.save(lines, failure)


def _warn_off_level(
    excitation: SteppedSine, force_n: np.ndarray, limited: np.ndarray, label: str
) -> None:
    """One warning naming the force-controlled lines held at the hardware's limit, and one for
    those whose force missed the level after every correction, if any."""
    lines = excitation.frequency_hz

    def shown(which):
        return ", ".join(f"{lines[k]:g}" for k in which[:8]) + (" ..." if which.size > 8 else "")

    held = np.flatnonzero(limited)
    if held.size:
        warnings.warn(
            f"{label}: {held.size} of {lines.size} lines were held at the drive the shaker and the "
            f"stinger or wire carry, below {excitation.level_n:g} N at the load cell (down to "
            f"{float(np.nanmin(force_n[held])):.3g} N): {shown(held)} Hz",
            stacklevel=3,
        )
    error = np.abs(force_n / excitation.level_n - 1.0)
    off = np.flatnonzero((error > excitation.force_tolerance) & ~limited)
    if off.size:
        warnings.warn(
            f"{label}: on {off.size} of {lines.size} lines the load-cell force missed "
            f"{excitation.level_n:g} N by more than {100 * excitation.force_tolerance:g} % after "
            f"{excitation.max_corrections} corrections: {shown(off)} Hz; largest miss "
            f"{100 * float(np.nanmax(error[off])):.1f} %",
            stacklevel=3,
        )


def _warn_unsettled(
    excitation: SteppedSine, converged: np.ndarray, remaining: np.ndarray, label: str
) -> None:
    """One warning naming the lines that reached their cap before settling, if any."""
    unsettled = np.flatnonzero(~converged)
    if unsettled.size:
        lines = excitation.frequency_hz
        worst = float(np.nanmax(remaining[unsettled]))
        shown = ", ".join(f"{lines[k]:g}" for k in unsettled[:8]) + (
            " ..." if unsettled.size > 8 else ""
        )
        warnings.warn(
            f"{label}: {unsettled.size} of {lines.size} lines did not settle to {excitation.tolerance:g} within their cap "
            f"({excitation.max_cycles} cycles or {excitation.max_s:g} s): {shown} Hz; largest remaining change "
            f"{worst:.1e}",
            stacklevel=3,
        )


def stepped_sine(
    model: mujoco.MjModel,
    excitation: SteppedSine,
    *,
    input: str,
    outputs: Sequence[str],
    quantity: str = "receptance",
    nthread: int | None = None,
    warm_start: bool = True,
    noise: SensorNoise | None = None,
    progress: bool = False,
    label: str = "stepped sine",
    checkpoint: str | os.PathLike | None = None,
    checkpoint_about: dict | None = None,
    resume: bool = True,
    settle_on: Sequence[str] | None = None,
    noise_draws: int = 0,
) -> SteppedSineResult:
    """Stepped-sine FRF of ``outputs`` to ``input`` (labels as `rig.linear_frf`), with what each
    line measured (`SteppedSineResult`).

    ``input="shaker"`` drives the shaker coil and divides by the load-cell force on the structure
    along +z, as the real rig does (input label: the driven point's z, ``"hub:z"``); an ideal
    actuator label divides by its command.
    ``warm_start`` starts every line on the stuck linearisation's steady state; without it every line
    starts from rest and settles out its whole transient. How long each line runs is the
    excitation's (`SteppedSine`): until it has settled, within its cap; lines that reach the cap
    are warned about in one warning.
    ``checkpoint`` names an HDF5 file that receives the finished lines every few seconds (once
    a line is finished: a test stopped before that leaves no file); run again with the same file
    after an interrupt and the finished lines are not redone. ``checkpoint_about`` says what the
    test is, for the file (`rig.io.store.write_checkpoint`'s ``about``: its provenance and the
    command that finishes it). A test stopped by an invalid line (`InvalidTestError`,
    `DivergenceError`) keeps its finished lines in the checkpoint marked failed: not resumable
    (it would stop on the same line), replaced by the next test run into the file. ``resume``
    False starts afresh whatever the checkpoint holds (the file is replaced, atomically, at the
    first save: a test stopped before that leaves it as it was).
    Deterministic: the same model and excitation give the same FRF bit for bit, whatever the
    number of threads.

    ``settle_on`` names the outputs whose change decides when a line has settled (default:
    all): a test of several outputs can wait for its drive point without waiting for a cross
    entry the drive hardly excites (1e-4 of the drive point's, ringing in a lightly damped mode
    for longer than any line should wait); the other outputs are measured on the same cycles.
    """
    # ``noise_draws``: with ``noise``, each line's FRF estimated again this many times from the
    # same simulated window with other noise seeds (`SteppedSineResult.noise_draws`), for a
    # Monte Carlo over the sensors' noise without simulating again.
    for name in settle_on or ():
        if name not in outputs:
            raise ConfigError(
                f"settle_on names {name!r}, which is not one of the outputs {list(outputs)}"
            )
    if not (isinstance(noise_draws, int) and noise_draws >= 0):
        raise ConfigError(f"noise_draws must be a non-negative integer; got {noise_draws!r}")
    plan = _Plan(model, excitation, input, outputs, warm_start, label, settle_on)
    plan.noise_draws = noise_draws if noise is not None else 0
    frequency_hz = excitation.frequency_hz
    lines = _Lines(frequency_hz.size, len(outputs), excitation.max_corrections)
    keeper = None
    if checkpoint is not None:
        keeper = _Checkpoint(
            checkpoint,
            label,
            _fingerprint(model, excitation, input, outputs, noise, warm_start, settle_on),
            checkpoint_about,
            frequency_hz,
            tuple(outputs),
            plan.readout.input_label,
        )
        if resume:
            keeper.read_into(lines)
    bar = Progress(label, frequency_hz.size, enabled=progress, start=int(lines.done.sum()))
    _run_lines(plan, lines, nthread or max(1, os.cpu_count() or 1), noise, label, bar, keeper)
    d = lines.diagnostics
    _warn_unsettled(excitation, d["converged"], d["remaining_change"], label)
    if plan.controlled:
        _warn_off_level(excitation, d["force_n"], d["drive_limited"], label)
    frf = fbs.FRF(frequency_hz, lines.H, outputs, [plan.readout.input_label], "receptance").to(
        quantity
    )
    return SteppedSineResult(
        frf,
        {float(frequency_hz[k]): lines.last_cycles[k] for k in sorted(lines.last_cycles)},
        tuple(outputs),
        plan.dt,
        plan.decay_per_s,
        plan.background.steps,
        *(d[key].copy() for key in DIAGNOSTICS),
        noise_draws=lines.noise_draws,
    )

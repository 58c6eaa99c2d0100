"""What a time-domain test records, and the checks every test shares: the sensor rows of its
outputs and of the load cell, seeded sensor noise, the initial state, divergence and the
hardware's limits."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import ConfigError, DivergenceError, InvalidTestError
from ..model.build import settled_data
from ..model.fixtures import SHAKER_FORCE_RATING_N, SHAKER_STROKE_PEAK_M
from ..model.readouts import tire_force
from .labels import find, output_rows
from .linear import drive_point_label, load_cell_force_rows

__all__ = [
    "SensorNoise",
    "LOAD_CELL_RESOLUTION_N",
    "ACCELEROMETER_RESOLUTION_M_PER_S2",
    "Readout",
    "initial_state",
    "check_divergence",
    "check_wire_taut",
    "check_shaker",
    "TireContact",
    "check_tire_on_road",
]


def _first(failed: np.ndarray, first_step: int) -> tuple[int, int]:
    """The first trajectory with a failed step in ``failed`` (n_traj, n_step), and that step's
    index counted from the test's start."""
    b = int(np.flatnonzero(failed.any(axis=1))[0])
    return b, first_step + int(np.flatnonzero(failed[b])[0])


@dataclass(frozen=True)
class SensorNoise:
    """Seeded white noise added to the measured force (N RMS) and responses before estimation.

    ``response_rms`` is in the sensors' units (m for positions, rad for rotations), added to the
    response as it is. ``acceleration_rms_m_per_s2`` is an accelerometer's noise, in its own
    units: a stepped sine, which reads displacement, adds it at each line as ``1 / omega^2`` of
    that (what an accelerometer's white noise is at the line's frequency, once integrated twice).
    All levels are per sample at the simulation's rate (see `datasheet`)."""

    force_rms_n: float = 0.0
    response_rms: float = 0.0
    seed: int = 0
    acceleration_rms_m_per_s2: float = 0.0

    def __post_init__(self):
        if min(self.force_rms_n, self.response_rms, self.acceleration_rms_m_per_s2) < 0:
            raise ConfigError(
                f"noise levels must be non-negative; got force_rms_n={self.force_rms_n}, response_rms={self.response_rms}, "
                f"acceleration_rms_m_per_s2={self.acceleration_rms_m_per_s2}"
            )

    @classmethod
    def datasheet(cls, timestep_s: float, seed: int = 0) -> SensorNoise:
        """The seed's transducers' broadband noise floors (`LOAD_CELL_RESOLUTION_N`,
        `ACCELEROMETER_RESOLUTION_M_PER_S2`, each specified over `DATASHEET_BAND_HZ`), as white
        noise per sample at a timestep of ``timestep_s``: the same noise density, so the same
        noise within any line's bandwidth, over the simulation's band (0 to 1 / (2 T))."""
        if not timestep_s > 0:
            raise ConfigError(f"timestep_s must be positive; got {timestep_s}")
        band = DATASHEET_BAND_HZ[1] - DATASHEET_BAND_HZ[0]
        scale = (0.5 / timestep_s / band) ** 0.5
        return cls(
            force_rms_n=LOAD_CELL_RESOLUTION_N * scale,
            seed=seed,
            acceleration_rms_m_per_s2=ACCELEROMETER_RESOLUTION_M_PER_S2 * scale,
        )

    def applied(
        self, y: np.ndarray, force: np.ndarray, dt: float, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """A record's responses ``y`` (n, n_out) and force (n,) with this noise added: the
        response's own white noise, the accelerometer's white noise integrated twice over the
        record (its spectrum divided by -omega^2, the mean left out: what a response read as
        acceleration carries at every frequency of a broadband test) and the load cell's."""
        y = y + self.response_rms * rng.standard_normal(y.shape)
        if self.acceleration_rms_m_per_s2 > 0:
            n = y.shape[0]
            spectrum = np.fft.rfft(
                self.acceleration_rms_m_per_s2 * rng.standard_normal(y.shape), axis=0
            )
            omega = 2 * np.pi * np.fft.rfftfreq(n, dt)
            spectrum[0] = 0.0
            spectrum[1:] /= -(omega[1:, None] ** 2) if y.ndim == 2 else -(omega[1:] ** 2)
            y = y + np.fft.irfft(spectrum, n, axis=0)
        force = force + self.force_rms_n * rng.standard_normal(force.shape)
        return y, force

    def block(self) -> dict:
        """What a summary.json says of the noise."""
        return {
            "force_rms_n": self.force_rms_n,
            "response_rms": self.response_rms,
            "acceleration_rms_m_per_s2": self.acceleration_rms_m_per_s2,
            "seed": self.seed,
        }


#: Broadband resolution of the seed's load cell, PCB 208A02 (§4.2 names it): 0.001 lbf RMS
#: (PCB's published specification of the 208 series' 100 lbf ICP force sensors; the value is
#: the manufacturer's, quoted, not checked against a sheet in this repository).
LOAD_CELL_RESOLUTION_N = 0.001 * 4.4482216152605
#: Broadband resolution of the seed's accelerometers, PCB U352C67: 0.00015 g RMS (PCB's
#: published specification of the 352C67, 100 mV/g; quoted as above).
ACCELEROMETER_RESOLUTION_M_PER_S2 = 0.00015 * 9.80665
#: The band over which PCB specifies broadband resolution: 1 Hz to 10 kHz.
DATASHEET_BAND_HZ = (1.0, 10_000.0)


@dataclass(frozen=True)
class Readout:
    """Which sensor rows a test records and how they map onto the output DOFs and the force.

    Driving the shaker (``input="shaker"``) the force is what the load cell reads (the stinger's
    or wire's spring force), as on the real rig, as a force on the structure along +z, and the
    input label is the driven point's z (``"hub:z"``); an ideal actuator's force is its command.
    """

    rows: np.ndarray  # all recorded sensor rows: responses, then load cell
    y0: np.ndarray  # their values at the settled state
    maps: list  # per output: (rows, projection)
    n_response_rows: int
    load_cell_weights: np.ndarray | None
    input_label: str
    outputs: tuple
    nq: int

    @classmethod
    def of(cls, model, d0, input: str, outputs: Sequence[str]) -> Readout:
        maps = [output_rows(model, d0, label) for label in outputs]
        rows = np.concatenate([r for r, _ in maps])
        lc_rows, lc_w = (
            load_cell_force_rows(model, d0) if input == "shaker" else (np.zeros(0, int), None)
        )
        rows_all = np.concatenate([rows, lc_rows])
        return cls(
            rows_all,
            np.array(d0.sensordata[rows_all]),
            maps,
            rows.size,
            lc_w,
            drive_point_label(model) if input == "shaker" else input,
            tuple(outputs),
            model.nq,
        )

    def keep(
        self,
        record: dict | None,
        state: np.ndarray,
        y: np.ndarray,
        force: np.ndarray,
        dt: float,
        first_step: int = 0,
    ) -> None:
        """Fill ``record`` (if given) with the test's time series: ``time_s``, ``force_n``,
        ``response`` (n_step, n_out, sensors' units), ``outputs``, and the poses ``qpos``
        (n_step, nq) at ``qpos_time_s``. rollout's state row i is the state after step i, one
        step later than the sensors of step i, so the poses carry their own time stamps."""
        if record is None:
            return
        record.update(
            time_s=(first_step + np.arange(y.shape[0])) * dt,
            force_n=np.asarray(force, float).copy(),
            response=y.copy(),
            outputs=list(self.outputs),
            qpos_time_s=state[:, 0].copy(),
            qpos=state[:, 1 : 1 + self.nq].copy(),
        )  # full-physics state: time, qpos, ...

    def time_series(
        self, sensordata: np.ndarray, command: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Responses ``(n_step, n_out)`` and force ``(n_step,)`` from one trajectory's sensors."""
        return self.mapped(sensordata[:, self.rows] - self.y0, command)

    def mapped(self, raw: np.ndarray, command: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Responses and force from sensor rows already taken about the settled state."""
        y = np.empty((raw.shape[0], len(self.maps)))
        start = 0
        for j, (r, M) in enumerate(self.maps):
            y[:, j] = raw[:, start : start + r.size] @ M[0]
            start += r.size
        force = (
            command
            if self.load_cell_weights is None
            else raw[:, self.n_response_rows :] @ self.load_cell_weights
        )
        return y, force


def initial_state(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    """The full physics state of ``d`` (what `mujoco.rollout` starts from)."""
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state, spec)
    return state


def check_divergence(
    state, sensordata, dt, label, names, *, first_step: int = 0, start_time_s: float | None = None
) -> None:
    """MuJoCo resets a diverging simulation (warning "Nan, Inf or huge value in QACC") and runs
    on from the model's initial pose, so the time stamp (state[..., 0]) jumps back; NaNs may
    also reach the sensors. Either is reported with the trajectory, time and step.

    A trajectory that continues another (a chunk of a longer run) gives its ``first_step`` and
    the time it started from, ``start_time_s``, so that a reset on its first step is caught too."""
    bad = ~np.all(np.isfinite(sensordata), axis=2)
    bad[:, 1:] |= np.diff(state[:, :, 0], axis=1) <= 0
    if start_time_s is not None:
        bad[:, 0] |= state[:, 0, 0] <= start_time_s
    if bad.any():
        b, step = _first(bad, first_step)
        raise DivergenceError(
            f"{label}: diverged on the {names[b]} at t = {step * dt:.4f} s (step {step})"
        )


def check_wire_taut(
    model: mujoco.MjModel,
    sensordata: np.ndarray,
    dt: float,
    label: str,
    names,
    level_n: float,
    *,
    first_step: int = 0,
) -> None:
    """A wire can only pull: once the drive takes more than its pretension it goes slack, the
    load cell reads nothing and the test is invalid. Raised with the trajectory, the level and
    the time, where any recorded wire length falls below the wire's slack length."""
    t = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, "wire")
    if t < 0:
        return
    length = model.sensor_adr[find(model, mujoco.mjtObj.mjOBJ_SENSOR, "len:wire")]
    slack = sensordata[:, :, length] < model.tendon_lengthspring[t, 1]
    if slack.any():
        b, step = _first(slack, first_step)
        pretension = model.tendon_stiffness[t] * (
            settled_data(model).ten_length[t] - model.tendon_lengthspring[t, 1]
        )
        raise InvalidTestError(
            f"{label}: the wire went slack on the {names[b]} at {level_n:g} N, t = {step * dt:.4f} s "
            f"(step {step}): the drive exceeded its {pretension:.2f} N pretension; lower the level"
        )


def check_shaker(
    model: mujoco.MjModel,
    sensordata: np.ndarray,
    command: np.ndarray,
    dt: float,
    label: str,
    names,
    level_n: float,
    *,
    first_step: int = 0,
) -> None:
    """A shaker test beyond the VG-100's ratings is invalid: a coil force above its sine force
    rating (`SHAKER_FORCE_RATING_N`), or the armature past its stroke (`SHAKER_STROKE_PEAK_M`
    from its centre). Raised with the trajectory, the level and the time. ``command`` is the coil
    force, (n_traj, n_step)."""
    j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "shaker/armature")
    if j < 0:
        return
    command = np.atleast_2d(command)
    over = np.abs(command) > SHAKER_FORCE_RATING_N
    if over.any():
        b, step = _first(over, first_step)
        raise InvalidTestError(
            f"{label}: the shaker's coil force reaches {np.abs(command[b]).max():.0f} N on the {names[b]} at "
            f"{level_n:g} N, t = {step * dt:.4f} s, above the VG-100's {SHAKER_FORCE_RATING_N:.0f} N rating; lower the level"
        )
    q = sensordata[
        :, :, model.sensor_adr[find(model, mujoco.mjtObj.mjOBJ_SENSOR, "shaker/q:armature")]
    ]
    out = np.abs(q) > SHAKER_STROKE_PEAK_M
    if out.any():
        b, step = _first(out, first_step)
        raise InvalidTestError(
            f"{label}: the shaker's armature leaves its stroke on the {names[b]} at {level_n:g} N, "
            f"t = {step * dt:.4f} s ({1e3 * np.abs(q[b]).max():.1f} mm from its centre, the VG-100 has "
            f"+/-{1e3 * SHAKER_STROKE_PEAK_M:.1f} mm); lower the level"
        )


@dataclass(frozen=True)
class TireContact:
    """What the road force of a model's tire is made of, read off its sensors: the radial
    path's tendons (the static curve's compression-only ramps, the foam's Maxwell branch and its
    loss dashpot), each's length and rate sensor rows, dead band, stiffness and damping
    (`rig.model.readouts.tire_force` in the time domain)."""

    length_rows: np.ndarray
    rate_rows: np.ndarray
    lower_m: np.ndarray
    upper_m: np.ndarray
    stiffness_n_per_m: np.ndarray
    damping_n_s_per_m: np.ndarray
    static_n: float

    @classmethod
    def of(cls, model: mujoco.MjModel) -> TireContact | None:
        """The model's tire on the road, or None (a model without a tire)."""
        tendons = [
            t
            for t in range(model.ntendon)
            if model.tendon(t).name.startswith(("tire/static_", "tire/maxwell_", "tire/loss_"))
        ]
        if not tendons:
            return None
        rows = []
        for kind in ("len", "rate"):
            rows.append(
                np.array(
                    [
                        model.sensor_adr[
                            find(
                                model, mujoco.mjtObj.mjOBJ_SENSOR, f"{kind}:{model.tendon(t).name}"
                            )
                        ]
                        for t in tendons
                    ]
                )
            )
        return cls(
            rows[0],
            rows[1],
            model.tendon_lengthspring[tendons, 0].copy(),
            model.tendon_lengthspring[tendons, 1].copy(),
            model.tendon_stiffness[tendons].copy(),
            model.tendon_damping[tendons].copy(),
            float(tire_force(model, settled_data(model))),
        )

    def road_force_n(self, sensordata: np.ndarray) -> np.ndarray:
        """The road's force on the tire (N, upward positive), (..., n_step), from sensor rows
        (..., n_step, nsensordata)."""
        L, v = sensordata[..., self.length_rows], sensordata[..., self.rate_rows]
        spring = np.where(
            L < self.lower_m,
            -self.stiffness_n_per_m * (L - self.lower_m),
            np.where(L > self.upper_m, -self.stiffness_n_per_m * (L - self.upper_m), 0.0),
        )
        return (spring - self.damping_n_s_per_m * v).sum(axis=-1)

    def road_force_sensor_weights(
        self, settled_sensordata: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The road force's small-amplitude change per sensor change about the settled sensor
        readings: the sensor rows (the tendons' lengths, then their rates) and their weights.
        The ramps engaged at rest and the Maxwell branch (its dead band closed) count, the slack
        ramps do not."""
        L0 = settled_sensordata[self.length_rows]
        engaged = (L0 < self.lower_m) | (L0 > self.upper_m) | (self.lower_m == self.upper_m)
        rows = np.concatenate([self.length_rows, self.rate_rows])
        weights = -np.concatenate(
            [np.where(engaged, self.stiffness_n_per_m, 0.0), self.damping_n_s_per_m]
        )
        return rows, weights

    def road_force_row(self, C: np.ndarray, settled_sensordata: np.ndarray) -> np.ndarray:
        """The road force's small-amplitude change per state change, from a linearisation's
        sensor rows ``C`` (nsensordata, n_state) about the settled sensor readings
        (`road_force_sensor_weights`)."""
        rows, weights = self.road_force_sensor_weights(settled_sensordata)
        return weights @ C[rows]


def check_tire_on_road(
    contact: TireContact | None,
    sensordata: np.ndarray,
    dt: float,
    label: str,
    names,
    level_n: float,
    *,
    first_step: int = 0,
) -> None:
    """A tire can only push on the road: where the drive would make the road pull on it (its
    road force below zero), a real tire leaves the plate and bounces, the test is invalid and
    the model (whose foam holds on in tension) no longer says what the rig would measure.
    Raised with the trajectory, the level, the time and the force it fell to."""
    if contact is None:
        return
    force = contact.road_force_n(sensordata)
    lifted = force < 0.0
    if lifted.any():
        b, step = _first(lifted, first_step)
        raise InvalidTestError(
            f"{label}: the tire leaves the road plate on the {names[b]} at {level_n:g} N, "
            f"t = {step * dt:.4f} s: the road would have to pull on it ({float(force[b].min()):.1f} N; "
            f"it carries {contact.static_n:.1f} N at rest); lower the level"
        )

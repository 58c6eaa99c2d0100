"""The shaker's and the wire's limits, checked before a test runs, so a test the hardware could
not carry stops at once, naming the limit, instead of on its first bad line.

* The coil's force rating (`SHAKER_FORCE_RATING_N`) is the drive signal's own peak: known before
  any model is built (`check_coil_rating`), except for a force-controlled stepped sine, whose
  drive on each line is what puts the level through the load cell: predicted from the built
  model's stuck linearisation (`check_predicted_limits`).
* The armature's stroke (`SHAKER_STROKE_PEAK_M`) and the wire's pretension depend on what the
  shaker drives: they are predicted from the built model's stuck linearisation (a few
  milliseconds) on every line of a stepped sine, or over a multisine's period
  (`check_predicted_limits`), before the first step is simulated; on a stepped sine's lines the
  wire's room also by its length over the cycle (`wire_shortening_m`: a hub that swings far
  sideways shortens it by the geometry too).

The time-domain checks (`rig.measure.readout.check_shaker`, `check_wire_taut`) still watch every
step of every test: sliding friction and the tire's nonlinearity, which the stuck linearisation
leaves out, and the sweep's and burst random's transients, which it does not predict here.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ..errors import InvalidTestError
from ..model.build import settled_data
from ..model.fixtures import SHAKER_FORCE_RATING_N, SHAKER_STROKE_PEAK_M
from .excitation import BurstRandom, Multisine, SteppedSine, Sweep
from .labels import find, input_weights
from .linear import linearize_at_rest, load_cell_force_rows, state_response, transfer

__all__ = [
    "coil_peak_n",
    "check_coil_rating",
    "check_predicted_limits",
    "round_down",
    "drive_capacity_n",
    "predicted_drive_n",
    "travel_room",
    "wire_pretension_n",
    "wire_shortening_m",
    "WIRE_CYCLE_SAMPLES",
]

#: Phases of a line's cycle at which the wire's length is evaluated (`wire_shortening_m`).
WIRE_CYCLE_SAMPLES = 24


def round_down(x: float) -> str:
    """``x`` rounded down to 4 significant digits, as text: an advised level that passes."""
    if x <= 0:
        return "0"
    scale = 10.0 ** (math.floor(math.log10(x)) - 3)
    return f"{math.floor(x / scale) * scale:.4g}"


def coil_peak_n(excitation, timestep_s: float) -> float | None:
    """The largest coil force (N) the excitation commands: a stepped sine's or a sweep's
    amplitude, a multisine's or a burst random's largest sample (their level is an RMS); None
    for a force-controlled stepped sine, whose drive depends on what the shaker drives."""
    if isinstance(excitation, SteppedSine) and excitation.control == "force":
        return None
    if isinstance(excitation, (SteppedSine, Sweep)):
        return float(excitation.level_n)
    if isinstance(excitation, Multisine):
        return float(np.abs(excitation.period(timestep_s)).max())
    if isinstance(excitation, BurstRandom):
        return float(np.abs(excitation.signal(timestep_s)).max())
    raise TypeError(f"not an excitation: {type(excitation).__name__}")


def check_coil_rating(excitation, timestep_s: float, label: str) -> None:
    """`InvalidTestError` if the excitation asks the coil for more than its rating (a
    force-controlled stepped sine is checked on its predicted drive, `check_predicted_limits`)."""
    peak = coil_peak_n(excitation, timestep_s)
    if peak is not None and peak > SHAKER_FORCE_RATING_N:
        what = (
            "amplitude"
            if isinstance(excitation, (SteppedSine, Sweep))
            else f"peak (crest factor {peak / excitation.level_n:.2f})"
        )
        raise InvalidTestError(
            f"{label}: a coil force {what} of {peak:.0f} N at --level {excitation.level_n:g} N is above the "
            f"VG-100's {SHAKER_FORCE_RATING_N:.0f} N rating; lower the level to at most "
            f"{round_down(excitation.level_n * SHAKER_FORCE_RATING_N / peak)} N"
        )


def wire_pretension_n(model: mujoco.MjModel) -> float | None:
    """The excitation wire's static tension (N) in the settled model, or None without a wire."""
    t = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, "wire")
    if t < 0:
        return None
    return float(
        model.tendon_stiffness[t]
        * (settled_data(model).ten_length[t] - model.tendon_lengthspring[t, 1])
    )


def wire_shortening_m(
    model: mujoco.MjModel, d0: mujoco.MjData, position_amplitude: np.ndarray, work=None
) -> float:
    """How far below its settled length (m) the wire's length falls over the cycle of a steady
    state whose position amplitude (complex, in the tangent space of ``d0.qpos``) is
    ``position_amplitude``: at `WIRE_CYCLE_SAMPLES` phases, each pose the settled one moved by
    ``Re(amplitude e^(j phase))``, as a line's warm start places it. A hub swinging far sideways
    shortens the wire by its geometry too, which the wire's first-order row does not see.
    ``work``: an `mujoco.MjData` to reuse."""
    t = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, "wire")
    work = mujoco.MjData(model) if work is None else work
    shortest = math.inf
    for phase in np.linspace(0.0, 2 * np.pi, WIRE_CYCLE_SAMPLES, endpoint=False):
        work.qpos[:] = d0.qpos
        mujoco.mj_integratePos(
            model, work.qpos, (position_amplitude * np.exp(1j * phase)).real, 1.0
        )
        mujoco.mj_kinematics(model, work)
        mujoco.mj_comPos(model, work)
        mujoco.mj_tendon(model, work)
        shortest = min(shortest, float(work.ten_length[t]))
    return max(0.0, float(d0.ten_length[t]) - shortest)


def predicted_drive_n(model: mujoco.MjModel, excitation: SteppedSine) -> np.ndarray:
    """The coil drive amplitude (N) on each line of a stepped sine through the shaker: its
    level, or under force control the drive that puts the level through the load cell by the
    stuck linearisation (the stepped sine itself corrects it as it runs)."""
    if excitation.control != "force":
        return np.full(excitation.frequency_hz.size, excitation.level_n)
    d0 = settled_data(model)
    ss = linearize_at_rest(model, d0)
    rows, weights = load_cell_force_rows(model, d0)
    force = (
        transfer(ss, excitation.frequency_hz, rows, np.arange(model.nu))
        @ input_weights(model, d0, "shaker")
    ) @ weights
    return excitation.level_n / np.abs(force)


#: The share of the predicted capacity a force-controlled line held at the hardware's limit
#: is driven at (the stuck linearisation leaves out sliding and the tire's nonlinearity).
HOLD_MARGIN = 0.9


def travel_room(model: mujoco.MjModel, d0: mujoco.MjData) -> dict[str, float]:
    """What a test may swing each limited element by about the settled state ``d0``: the
    armature's stroke left beside its settled place (m), the wire's stretch before it goes
    slack (m), for those the model has."""
    room = {}
    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "shaker/armature") >= 0:
        q0 = float(
            d0.sensordata[
                model.sensor_adr[find(model, mujoco.mjtObj.mjOBJ_SENSOR, "shaker/q:armature")]
            ]
        )
        room["armature"] = SHAKER_STROKE_PEAK_M - abs(q0)
    t = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, "wire")
    if t >= 0:
        room["wire"] = float(d0.ten_length[t] - model.tendon_lengthspring[t, 1])
    return room


def drive_capacity_n(model: mujoco.MjModel, excitation: SteppedSine) -> np.ndarray:
    """The largest coil drive amplitude (N) on each line of a stepped sine through the shaker
    that the hardware carries, by the stuck linearisation: the coil's rating, the armature's
    stroke about its settled place, the wire's pretension."""
    f, swing = _swing_per_n(model, excitation)
    capacity = np.full(f.size, SHAKER_FORCE_RATING_N)
    room = travel_room(model, settled_data(model))
    for name, h in swing.items():
        capacity = np.minimum(capacity, room[name] / np.abs(h))
    return capacity


def _swing_per_n(model, excitation) -> tuple[np.ndarray, dict]:
    """Per unit coil force, the armature's and the wire length's complex response (stuck
    linearisation), at the stepped sine's lines or the multisine's bins: ``(frequency_hz,
    {"armature": (n,), "wire": (n,)})`` for the sensors the model has."""
    d0 = settled_data(model)
    ss = linearize_at_rest(model, d0)
    rows = {}
    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "shaker/armature") >= 0:
        rows["armature"] = model.sensor_adr[
            find(model, mujoco.mjtObj.mjOBJ_SENSOR, "shaker/q:armature")
        ]
    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, "wire") >= 0:
        rows["wire"] = model.sensor_adr[find(model, mujoco.mjtObj.mjOBJ_SENSOR, "len:wire")]
    f = excitation.frequency_hz
    if not rows:
        return f, {}
    w = input_weights(model, d0, "shaker")
    raw = (
        transfer(ss, f, np.array(list(rows.values())), np.arange(model.nu)) @ w
    )  # (n_freq, n_rows)
    return f, {name: raw[:, k] for k, name in enumerate(rows)}


def check_predicted_limits(model: mujoco.MjModel, excitation, label: str) -> None:
    """`InvalidTestError` if the stuck linearisation predicts the armature past its stroke or
    the wire slack on a line of a stepped sine (or over a multisine's period) driven through
    the shaker, or a force-controlled stepped sine's coil drive above its rating; other
    excitations are left to the time-domain checks."""
    if not isinstance(excitation, (SteppedSine, Multisine)):
        return
    if (
        isinstance(excitation, SteppedSine)
        and excitation.control == "force"
        and excitation.at_limit == "hold"
    ):
        return  # its controller holds each line within what the hardware carries
    level = excitation.level_n
    if isinstance(excitation, SteppedSine):
        drive = predicted_drive_n(model, excitation)
        k = int(np.argmax(drive))
        if drive[k] > SHAKER_FORCE_RATING_N:
            raise InvalidTestError(
                f"{label}: holding {level:g} N at the load cell takes a coil force of {drive[k]:.0f} N on "
                f"the {excitation.frequency_hz[k]:g} Hz line (predicted by the stuck linearisation), above the "
                f"VG-100's {SHAKER_FORCE_RATING_N:.0f} N rating; lower the level to at most "
                f"{round_down(level * SHAKER_FORCE_RATING_N / float(drive[k]))} N"
            )
    f, swing = _swing_per_n(model, excitation)
    if not swing:
        return
    d0 = settled_data(model)
    if isinstance(excitation, SteppedSine):
        peak = {name: drive * np.abs(h) for name, h in swing.items()}  # amplitude per line
        if "wire" in peak:  # and the wire's geometry: its length over each line's cycle
            work = mujoco.MjData(model)
            ss = linearize_at_rest(model, d0)  # per unit coil force, each line's stuck state
            states = state_response(ss, f, (ss.B @ input_weights(model, d0, "shaker"))[:, None])[
                ..., 0
            ]
            amplitudes = drive[:, None] * states[:, : model.nv]
            geometric = np.array([wire_shortening_m(model, d0, x, work) for x in amplitudes])
            first_order = peak["wire"]
            peak["wire"] = np.maximum(first_order, geometric)
    else:  # the periodic steady state over one period, by the bins' responses
        period = excitation.period(model.opt.timestep)
        n = period.size
        spectrum = np.fft.rfft(period)
        bins = excitation.bins()
        peak = {}
        for name, h in swing.items():
            Y = np.zeros(n // 2 + 1, dtype=complex)
            Y[bins] = h * spectrum[bins]
            peak[name] = np.array([np.abs(np.fft.irfft(Y, n)).max()])
    where = (
        (lambda k: f"the {f[k]:g} Hz line")
        if isinstance(excitation, SteppedSine)
        else (lambda k: "the multisine")
    )
    room = travel_room(model, d0)
    if "armature" in peak:
        travel = SHAKER_STROKE_PEAK_M - room["armature"] + peak["armature"]
        k = int(np.argmax(travel))
        if travel[k] > SHAKER_STROKE_PEAK_M:
            allowed = level * room["armature"] / float(peak["armature"][k])
            raise InvalidTestError(
                f"{label}: the shaker's armature would leave its stroke on {where(k)} at --level {level:g} N "
                f"({1e3 * travel[k]:.1f} mm from its centre, predicted by the stuck linearisation; the VG-100 has "
                f"+/-{1e3 * SHAKER_STROKE_PEAK_M:.1f} mm); lower the level to at most {round_down(allowed)} N"
            )
    if "wire" in peak:
        stretch = room["wire"]
        k = int(np.argmax(peak["wire"]))
        if peak["wire"][k] > stretch:
            pretension = wire_pretension_n(model)
            if isinstance(excitation, SteppedSine) and geometric[k] > 1.01 * first_order[k]:
                # the hub's swing shortens it too: the largest level whose cycle keeps it taut on
                # every line, by bisection on a common scale of the lines refused at this level
                # (the others stay taut below it; the shortening grows faster than the level)
                refused = np.flatnonzero(peak["wire"] > stretch)

                def taut(scale: float) -> bool:
                    return all(
                        max(
                            scale * first_order[r],
                            wire_shortening_m(model, d0, scale * amplitudes[r], work),
                        )
                        <= stretch
                        for r in refused
                    )

                lo, hi = 0.0, 1.0
                for _ in range(20):
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if taut(mid) else (lo, mid)
                raise InvalidTestError(
                    f"{label}: the wire would go slack on {where(k)} at --level {level:g} N: over the line's "
                    f"cycle its length would fall by {1e6 * peak['wire'][k]:.0f} um ({1e6 * first_order[k]:.0f} um "
                    f"of it at first order), more than the {1e6 * stretch:.0f} um its {pretension:.2f} N "
                    "pretension stretches it: the hub's swing shortens it by its geometry too (predicted by "
                    f"the stuck linearisation); lower the level to at most {round_down(level * lo)} N"
                )
            raise InvalidTestError(
                f"{label}: the wire would go slack on {where(k)} at --level {level:g} N: its tension would swing "
                f"by {pretension * peak['wire'][k] / stretch:.2f} N about its {pretension:.2f} N pretension "
                f"(predicted by the stuck linearisation); lower the level to at most "
                f"{round_down(level * stretch / float(peak['wire'][k]))} N"
            )

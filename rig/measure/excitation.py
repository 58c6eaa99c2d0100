"""Excitation signals for the virtual shaker (seed §5.3: step sine 0.5-60 Hz in 0.1 Hz steps).

Every signal carries its level in newtons and produces samples on the simulation's time grid
(``timestep_s``). Frequencies must lie below the Nyquist frequency of that grid.

* `SteppedSine`: one line at a time; each line runs until it has settled (its cycle-to-cycle
  change, extrapolated over the system's slowest decay, within a tolerance; capped) and is
  measured by least squares over its last cycles.
* `Sweep`: linear or logarithmic chirp.
* `Multisine`: periodic, bin-aligned (every line an integer number of periods of the record),
  random phases refined for a low crest factor; leakage-free with a rectangular window.
* `BurstRandom`: band-limited noise on for a fraction of each frame, then off, so the response
  decays inside the frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ExcitationError

__all__ = ["SteppedSine", "Sweep", "Multisine", "BurstRandom", "CONTROLS"]

#: How a stepped sine sets each line's drive (`SteppedSine.control`).
CONTROLS = ("force", "open_loop")
#: What a force-controlled stepped sine does where the hardware cannot carry its level.
AT_LIMIT = ("refuse", "hold")


def _positive(name: str, value: float) -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ExcitationError(f"{name} must be a positive number; got {value!r}")
    return float(value)


def _level(value: float) -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        raise ExcitationError(f"level_n must be a non-negative number of newtons; got {value!r}")
    return float(value)


def _band(f_min: float, f_max: float) -> tuple[float, float]:
    f_min, f_max = _positive("f_min", f_min), _positive("f_max", f_max)
    if f_max <= f_min:
        raise ExcitationError(f"f_max must exceed f_min; got f_min={f_min}, f_max={f_max}")
    return f_min, f_max


def check_resolvable(f_max: float, timestep_s: float) -> None:
    """Refuse frequencies the time step cannot resolve (at least 8 samples a period)."""
    limit = 1.0 / (8.0 * timestep_s)
    if f_max > limit:
        raise ExcitationError(
            f"f_max={f_max} Hz needs at least 8 samples a period; the {timestep_s * 1e3:g} ms "
            f"timestep resolves up to {limit:g} Hz"
        )


@dataclass(frozen=True)
class SteppedSine:
    """Lines ``f_min, f_min + df, ..., <= f_max`` (Hz), one sine each at ``level_n``.

    ``control="force"`` (the default, as a shaker controller runs a stepped sine): ``level_n``
    is the force amplitude the load cell holds on every line; the coil drive of each line starts
    at the model's prediction and is corrected, as the line runs, until the measured force is
    within ``force_tolerance`` of it (at most ``max_corrections`` times; each correction lets
    the line settle again). Where holding the level would take the shaker past its coil rating
    or stroke or slacken the wire (predicted before the first step), ``at_limit="refuse"`` stops
    the test naming the line and the limit, and ``"hold"`` runs the line at 90 % of the drive the
    hardware carries, measured at the force that gives (flagged per line), as a controller's
    drive limit does. ``control="open_loop"``: ``level_n`` is the coil drive's amplitude on
    every line, whatever force it puts through the load cell. A test through an ideal actuator
    commands its force directly: both are the same.

    How long each line runs is decided as it runs (`rig.measure.stepped_sine.stepped_sine`): half
    a cycle at a time, until the line's response has settled, then measured by least squares over
    its last ``measure_cycles`` cycles. A line has settled when the change of its FRF between its
    last cycle and the cycle that ended half a period earlier, extrapolated over the slowest decay
    of the modes the test excites, is at most ``tolerance`` (relative to the output's peak); it
    runs at least ``settle_cycles + measure_cycles + 0.5`` cycles (1.5 by default), and at most
    ``max_cycles`` cycles or ``max_s`` seconds, whichever is fewer (a line stopped by the cap is
    reported, with a warning).
    """

    f_min: float
    f_max: float
    df: float
    level_n: float
    settle_cycles: int = 0
    measure_cycles: int = 1
    tolerance: float = 1e-3
    max_cycles: int = 200
    max_s: float = 30.0
    control: str = "force"
    force_tolerance: float = 0.005
    max_corrections: int = 6
    at_limit: str = "refuse"

    def __post_init__(self):
        if self.control not in CONTROLS:
            raise ExcitationError(
                f"control must be one of {', '.join(CONTROLS)}; got {self.control!r}"
            )
        if self.at_limit not in AT_LIMIT:
            raise ExcitationError(
                f"at_limit must be one of {', '.join(AT_LIMIT)}; got {self.at_limit!r}"
            )
        _positive("force_tolerance", self.force_tolerance)
        if self.f_max != self.f_min:  # one line is a stepped sine too
            _band(self.f_min, self.f_max)
        _positive("f_min", self.f_min)
        _positive("df", self.df)
        _level(self.level_n)
        for name in ("settle_cycles", "measure_cycles", "max_cycles", "max_corrections"):
            value = getattr(self, name)
            if (
                not isinstance(value, (int, np.integer))
                or isinstance(value, bool)
                or value < (0 if name in ("settle_cycles", "max_corrections") else 1)
            ):
                raise ExcitationError(
                    f"{name} must be a {'non-negative' if name in ('settle_cycles', 'max_corrections') else 'positive'} integer; "
                    f"got {value!r}"
                )
            object.__setattr__(self, name, int(value))
        _positive("tolerance", self.tolerance)
        _positive("max_s", self.max_s)

    @property
    def frequency_hz(self) -> np.ndarray:
        n = int(math.floor((self.f_max - self.f_min) / self.df + 1e-9)) + 1
        return self.f_min + self.df * np.arange(n)

    def min_cycles(self) -> float:
        """Cycles every line runs at least: its settle and measure cycles, and half a cycle more
        (two one-cycle windows half a cycle apart to compare)."""
        return self.settle_cycles + self.measure_cycles + 0.5

    def max_line_cycles(self, f_hz: float) -> int:
        """The cap on a line's cycles: `max_cycles`, or `max_s` of simulated time if fewer."""
        return max(
            math.ceil(self.min_cycles()), min(self.max_cycles, int(math.floor(self.max_s * f_hz)))
        )

    @staticmethod
    def samples_per_cycle(f_hz: float, timestep_s: float) -> float:
        """Steps per period (not a whole number in general)."""
        return 1.0 / (f_hz * timestep_s)

    def cycle_start(self, f_hz: float, timestep_s: float, cycle: float) -> int:
        """The first step at or after ``cycle`` periods of a line (``cycle`` may be fractional:
        a half cycle starts at the first step after half a period)."""
        return int(math.ceil(cycle * self.samples_per_cycle(f_hz, timestep_s) - 1e-9))

    def force(
        self,
        f_hz: float,
        timestep_s: float,
        first_step: int,
        n_steps: int,
        amplitude_n: float | None = None,
    ) -> np.ndarray:
        """The drive ``amplitude_n sin(2 pi f t)`` (default ``level_n``) at steps
        ``first_step ... first_step + n_steps - 1``."""
        check_resolvable(f_hz, timestep_s)
        t = (first_step + np.arange(n_steps)) * timestep_s
        amplitude = self.level_n if amplitude_n is None else amplitude_n
        return amplitude * np.sin(2 * np.pi * f_hz * t)


@dataclass(frozen=True)
class Sweep:
    """Chirp from ``f_min`` to ``f_max`` over ``duration_s``; ``kind`` linear or log."""

    f_min: float
    f_max: float
    duration_s: float
    level_n: float
    kind: str = "log"

    def __post_init__(self):
        _band(self.f_min, self.f_max)
        _positive("duration_s", self.duration_s)
        _level(self.level_n)
        if self.kind not in ("linear", "log"):
            raise ExcitationError(f"kind must be 'linear' or 'log'; got {self.kind!r}")

    def signal(self, timestep_s: float) -> np.ndarray:
        check_resolvable(self.f_max, timestep_s)
        t = np.arange(int(round(self.duration_s / timestep_s))) * timestep_s
        T, f0, f1 = self.duration_s, self.f_min, self.f_max
        if self.kind == "linear":
            phase = 2 * np.pi * (f0 * t + 0.5 * (f1 - f0) / T * t**2)
        else:
            k = math.log(f1 / f0) / T
            phase = 2 * np.pi * f0 * (np.exp(k * t) - 1.0) / k
        return self.level_n * np.sin(phase)


@dataclass(frozen=True)
class Multisine:
    """Periodic multisine on the lines ``k / period`` within [f_min, f_max].

    ``resolution_hz`` sets the period (1 / resolution). Amplitudes are flat; ``level_n`` is the
    RMS force. Phases start random (``seed``) and are refined by clipping iterations for a low
    crest factor (Van der Ouderaa's method): clip at 1.4 RMS, keep the phases, repeat; the best
    set found is used.
    """

    f_min: float
    f_max: float
    resolution_hz: float
    level_n: float
    seed: int = 0
    crest_iterations: int = 50

    def __post_init__(self):
        _band(self.f_min, self.f_max)
        _positive("resolution_hz", self.resolution_hz)
        _level(self.level_n)

    @property
    def period_s(self) -> float:
        return 1.0 / self.resolution_hz

    def bins(self) -> np.ndarray:
        lo = math.ceil(self.f_min / self.resolution_hz - 1e-9)
        hi = math.floor(self.f_max / self.resolution_hz + 1e-9)
        return np.arange(lo, hi + 1)

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.bins() * self.resolution_hz

    def period(self, timestep_s: float) -> np.ndarray:
        """One period of the force, ``n = period / timestep`` samples (must be an integer)."""
        check_resolvable(self.f_max, timestep_s)
        n = self.period_s / timestep_s
        if abs(n - round(n)) > 1e-6:
            raise ExcitationError(
                f"resolution_hz={self.resolution_hz} gives a period of {n:g} timesteps; it must be whole"
            )
        n = int(round(n))
        bins = self.bins()
        rng = np.random.default_rng(self.seed)
        phases = rng.uniform(0, 2 * np.pi, bins.size)
        spectrum = np.zeros(n // 2 + 1, dtype=complex)

        def synthesise(ph):
            spectrum[:] = 0
            spectrum[bins] = np.exp(1j * ph)
            return np.fft.irfft(spectrum, n)

        best, best_crest = phases, np.inf
        for _ in range(max(1, self.crest_iterations)):
            x = synthesise(phases)
            rms = np.sqrt(np.mean(x**2))
            crest = np.abs(x).max() / rms
            if crest < best_crest:
                best, best_crest = phases, crest
            # Clip at 1.4 RMS and keep only the phases of the clipped signal's lines.
            phases = np.angle(np.fft.rfft(np.clip(x, -1.4 * rms, 1.4 * rms))[bins])
        x = synthesise(best)
        return self.level_n * x / np.sqrt(np.mean(x**2))

    def crest_factor(self, timestep_s: float) -> float:
        x = self.period(timestep_s)
        return float(np.abs(x).max() / np.sqrt(np.mean(x**2)))


@dataclass(frozen=True)
class BurstRandom:
    """Frames of ``frame_s``: band-limited white noise (RMS ``level_n``) for ``burst_fraction``
    of each frame, then silence, so the response dies out within the frame."""

    f_min: float
    f_max: float
    frame_s: float
    n_frames: int
    level_n: float
    burst_fraction: float = 0.5
    seed: int = 0

    def __post_init__(self):
        _band(self.f_min, self.f_max)
        _positive("frame_s", self.frame_s)
        _level(self.level_n)
        if not 0 < self.burst_fraction <= 1:
            raise ExcitationError(f"burst_fraction must lie in (0, 1]; got {self.burst_fraction!r}")
        if not isinstance(self.n_frames, int) or self.n_frames < 1:
            raise ExcitationError(f"n_frames must be a positive integer; got {self.n_frames!r}")

    def signal(self, timestep_s: float) -> np.ndarray:
        check_resolvable(self.f_max, timestep_s)
        n = int(round(self.frame_s / timestep_s))
        on = int(round(self.burst_fraction * n))
        rng = np.random.default_rng(self.seed)
        freq = np.fft.rfftfreq(n, timestep_s)
        band = (freq >= self.f_min) & (freq <= self.f_max)
        frames = []
        for _ in range(self.n_frames):
            spectrum = np.zeros(freq.size, dtype=complex)
            spectrum[band] = np.exp(2j * np.pi * rng.uniform(size=band.sum()))
            x = np.fft.irfft(spectrum, n)
            x[on:] = 0.0
            rms = np.sqrt(np.mean(x[:on] ** 2))
            frames.append(self.level_n * x / rms if rms > 0 else x)
        return np.concatenate(frames)

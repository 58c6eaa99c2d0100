"""How a seed study gets its FRFs: measured on the rig as the seed measured them, or linearised.

``--measure shaker`` (the default): scripted shaker tests in the time domain, as the seed ran
them: the shaker drives the hub through the stinger or wire, the load-cell force is the
reference, a stepped sine at a stated level, the bearing friction on, seeded sensor noise at the
seed's transducers' noise floors (`rig.measure.readout.SensorNoise.datasheet`), coherence kept.
Full-hub-interface FRFs are measured too: ideal hub actuators (virtual excitation), one stepped
sine per input, friction on, noise-free: those sensors and actuators are the twin's own, with no
transducer whose noise floor the seed gives (its EMPC hub interface was not built), and five
small-amplitude inputs would otherwise be noise-limited where the cross terms are small.
``--measure linear``: the friction-free twin linearised (the
bearing's stuck limit), fast; the cross-check every report shows beside the measurement.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import re
import sys
import time
import warnings
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

import fbs

from ..errors import ConfigError, DivergenceError, InvalidTestError, StoreError
from ..io.store import StoredFRF, provenance, stored_state
from ..measure.excitation import SteppedSine
from ..measure.fixture_frf import TRANSLATION_DOFS, overhead_wire_frf, suspension_on_overhead_wire
from ..measure.labels import HUB_INTERFACE
from ..measure.linear import STUCK_EPS, drive_point_label, linear_frf, measured_frf
from ..measure.readout import SensorNoise
from ..measure.stepped_sine import stepped_sine
from ..model.build import build
from ..model.fixtures import SpinSupport
from ..model.options import CONFIGS
from .report import MEASURED_HEADER

__all__ = [
    "METHODS",
    "DEFAULT_LEVEL_N",
    "STATED_LEVEL_N",
    "default_level_n",
    "DEFAULT_DISSIPATION",
    "DISSIPATIONS",
    "DEFAULT_MEASURED_DF_HZ",
    "DEFAULT_FULL_INTERFACE_DF_HZ",
    "DEFAULT_LINEAR_DF_HZ",
    "DEFAULT_MEASURE_CYCLES",
    "input_levels",
    "remove_grounded_support",
    "SPIN_SUPPORT_N_M_PER_RAD",
    "Measurement",
    "Bench",
    "add_measure_arguments",
    "run_methods",
    "stored_runs",
    "MEASURED_HEADER",
    "measurement_note",
    "coherence_row",
    "measurement_of",
]

METHODS = ("shaker", "linear")
#: The stepped sine's force amplitude (N) the studies measure at. The seed does not state its
#: drive level. 1 N is well inside what the hardware carries: the wire's pretension (6 N,
#: `rig.model.fixtures.WIRE_PRETENSION_N`; a larger drive slackens it), the load cell's 100 lbf
#: range, a small shaker's rating; and far above the load cell's noise floor (about 4 mN).
DEFAULT_LEVEL_N = 1.0
#: The level (N of load-cell force) the physical dissipation (``dissipation="physical"``) is
#: measured and fitted at. The seed does not print its level; its heavily damped 9 Hz hump needs
#: the single bearing sliding far enough: under force control the first vertical mode stays at the
#: bearing's tilt, above 12 Hz, up to about 1 N and comes down to about 9 Hz only from 2.5-3 N
#: (`experiments/investigations/dissipation.py`, ``done_when``). The ringing tire must carry it:
#: with its foam's loss (`rig.model.tire.RINGING_TIRE_DAMPING_RATIO`) its road force swings past
#: its static load only above about 4 N, near its peak (``lift_off``). 3 N sits between, inside
#: the load cell's 100 lbf range and the coil's rating; the wire's pretension
#: (`rig.model.fixtures.WIRE_PRETENSION_N`) is twice it.
STATED_LEVEL_N = 3.0


def default_level_n(dissipation: str) -> float:
    """The load-cell level (N) a study measures at unless told: the physical dissipation's
    stated level (`STATED_LEVEL_N`: its friction must slide, its tire stay on the road), the
    stand-in's `DEFAULT_LEVEL_N` (its bearing holds at any level a test uses)."""
    return STATED_LEVEL_N if dissipation == "physical" else DEFAULT_LEVEL_N


#: The dissipation models a study can measure with (`rig.model.options`).
DISSIPATIONS = CONFIGS["assembled"][1]["dissipation"].choices
#: What the studies' models lose energy in, unless asked otherwise: the models' own default.
DEFAULT_DISSIPATION = CONFIGS["assembled"][1]["dissipation"].default
#: The virtual hub actuators' amplitudes: each input at the test level, or less where its own
#: drive point's peak response (stuck limit, sensors' units) would exceed the hub z response to
#: the test level in z. A 1 N fore-aft force or a 1 N m moment on the 1/5-scale hub would move it by
#: millimetres or steer it by tenths of a radian and slide the friction; scaled so, every input
#: probes the same small-amplitude regime as the seed's vertical test.
REFERENCE_DOF = "hub:z"
#: Line spacing (Hz) of a measured study: the seed's 0.1 Hz (596 lines over 5-65 Hz).
DEFAULT_MEASURED_DF_HZ = 0.1
#: Cycles each line of a noisy shaker test is measured over (the fit's window): the sensor
#: noise's share of a line's estimate falls as one over its square root. The full-interface
#: tests are noise-free and measure one cycle.
DEFAULT_MEASURE_CYCLES = 4
#: Grid spacing (Hz) of a linear-only study (``--measure linear``): a linearised FRF costs
#: little per line.
DEFAULT_LINEAR_DF_HZ = 0.05
#: Line spacing (Hz) of the full-hub-interface tests: one stepped sine per hub input (five), so
#: coarser lines keep a study within minutes; peaks are refined between lines (`fbs.peaks`).
DEFAULT_FULL_INTERFACE_DF_HZ = 0.25


@dataclass(frozen=True)
class Measurement:
    """How a study's FRFs are obtained (``method`` one of `METHODS`), and at what settings."""

    method: str = "shaker"
    #: None: the dissipation's own level (`default_level_n`), resolved when the Measurement is
    #: made: `dataclasses.replace` with another dissipation keeps it unless given level_n=None.
    level_n: float | None = None
    df_hz: float = DEFAULT_MEASURED_DF_HZ
    full_interface_df_hz: float = DEFAULT_FULL_INTERFACE_DF_HZ
    noise: bool = True
    seed: int = 0
    measure_cycles: int = DEFAULT_MEASURE_CYCLES
    control: str = "force"  # the stepped sines' (`rig.measure.excitation.SteppedSine.control`)
    dissipation: str = DEFAULT_DISSIPATION  # the models' (`rig.model.options`)

    def __post_init__(self):
        if self.method not in METHODS:
            raise ConfigError(
                f"unknown measurement method {self.method!r}; valid: {', '.join(METHODS)}"
            )
        if self.dissipation not in DISSIPATIONS:
            raise ConfigError(
                f"unknown dissipation {self.dissipation!r}; valid: {', '.join(DISSIPATIONS)}"
            )
        if self.level_n is None:
            object.__setattr__(self, "level_n", default_level_n(self.dissipation))
        if not self.level_n > 0:
            raise ConfigError(f"the test level must be positive; got {self.level_n} N")
        if self.control not in ("force", "open_loop"):
            raise ConfigError(f"control must be force or open_loop; got {self.control!r}")
        if not isinstance(self.measure_cycles, int) or self.measure_cycles < 1:
            raise ConfigError(
                f"measure_cycles must be a positive integer; got {self.measure_cycles!r}"
            )
        if not (self.df_hz > 0 and self.full_interface_df_hz > 0):
            raise ConfigError(
                f"the line spacings must be positive; got {self.df_hz} Hz, {self.full_interface_df_hz} Hz (full interface)"
            )

    @property
    def friction(self) -> bool:
        """Measured on the frictional rig; linearised on its stuck limit, the friction-free twin."""
        return self.method == "shaker"

    def build(self, config: str, **options) -> mujoco.MjModel:
        """`rig.build` with the bearing friction and the dissipation this measurement uses (where
        the configuration has them)."""
        if "friction" in CONFIGS[config][1]:
            options.setdefault("friction", self.friction)
        if "dissipation" in CONFIGS[config][1]:
            options.setdefault("dissipation", self.dissipation)
        return build(config, **options)

    def noise_of(self, model: mujoco.MjModel, test: str = "") -> SensorNoise | None:
        """The datasheet noise of a measured test, seeded per test (``seed`` and the test's name):
        the subsystems decoupled against each other carry independent noise, as separate
        measurements do, and the same study gives the same noise run after run."""
        if not (self.method == "shaker" and self.noise):
            return None
        return SensorNoise.datasheet(model.opt.timestep, zlib.crc32(f"{self.seed}:{test}".encode()))

    def block(self, timestep_s: float | None = None) -> dict:
        """The ``"measurement"`` block of a summary.json."""
        if self.method == "linear":
            return {
                "method": "linear",
                "friction": False,
                "dissipation": self.dissipation,
                "level_n": None,
                "control": None,
                "df_hz": None,
                "noise": None,
            }
        noise = (
            SensorNoise.datasheet(timestep_s, self.seed).block()
            if self.noise and timestep_s
            else None
        )
        return {
            "method": "shaker",
            "friction": True,
            "dissipation": self.dissipation,
            "level_n": self.level_n,
            "control": (
                "force: the load-cell force amplitude held at level_n on every line, or at 90 % of "
                "the drive the shaker and the stinger or wire carry where that is less"
                if self.control == "force"
                else "open loop: the shaker coil driven at level_n on every line"
            ),
            "df_hz": self.df_hz,
            "measure_cycles": self.measure_cycles if self.noise else 1,
            "full_interface_df_hz": self.full_interface_df_hz,
            "noise": noise,
            "estimator": "stepped sine, least-squares fit per line, response per load-cell force",
            "full_interface": "virtual hub actuators, one stepped sine per input, noise-free, inputs scaled (input_levels)",
        }


@dataclass
class Bench:
    """Runs a study's tests under one `Measurement`, keeping each FRF's coherence and how long
    the tests took; prints a line per test (a study's progress).

    With ``checkpoints`` (a folder), every stepped sine keeps its finished lines in a file of
    its own there as it runs (`rig.measure.stepped_sine.stepped_sine`'s checkpoint), so a
    study stopped by an interrupt or by an invalid test loses none of the tests it finished;
    ``resume`` reads them back (a finished test costs nothing, an unfinished one continues, one
    that failed runs afresh), else every test starts afresh. A test that keeps noise draws is
    not checkpointed (its draws are not stored)."""

    measurement: Measurement
    checkpoints: Path | None = None
    resume: bool = False
    checkpoint_labels: dict = field(
        default_factory=dict
    )  # file -> the test keeping its lines there
    coherence: dict = field(default_factory=dict)  # name -> (n_freq, n_out, n_in)
    unsettled: dict = field(
        default_factory=dict
    )  # name -> {"lines", "capped", "largest_remaining_change"}
    converged: dict = field(
        default_factory=dict
    )  # name -> (n_freq,) bool: each line settled in every test of it
    measured: set = field(
        default_factory=set
    )  # the names of the FRFs this bench measured (or linearised)
    drive_rows: dict = field(
        default_factory=dict
    )  # name -> rows of a shaker test that are its drive point
    frequency_hz: dict = field(default_factory=dict)  # name -> its lines
    uncertainty: dict = field(
        default_factory=dict
    )  # name -> its FRF's first-order uncertainty from the sensor noise (a noisy shaker test)
    noise_draws: dict = field(
        default_factory=dict
    )  # name -> its FRF under other noise seeds, when asked for (`shaker`'s noise_draws)
    timestep_s: float | None = None
    seconds: float = 0.0

    def lines(self, f_min: float, f_max: float, *, full_interface: bool = False) -> np.ndarray:
        """The frequency axis, ``f_min, f_min + df, ...`` up to ``f_max``: the stepped sine's lines
        (the full interface's if ``full_interface``), and the same for the linear twin, so that a
        linear cross-check is on the measurement's lines."""
        m = self.measurement
        return SteppedSine(
            f_min, f_max, m.full_interface_df_hz if full_interface else m.df_hz, m.level_n
        ).frequency_hz

    def _excitation(self, f: np.ndarray, noisy: bool = False) -> SteppedSine:
        """The stepped sine on lines ``f``: measured over `Measurement.measure_cycles` cycles when
        ``noisy`` (and the measurement has noise), else one."""
        df = float(np.diff(f).mean()) if f.size > 1 else self.measurement.df_hz
        cycles = self.measurement.measure_cycles if noisy and self.measurement.noise else 1
        exc = SteppedSine(
            float(f[0]),
            float(f[-1]),
            df,
            self.measurement.level_n,
            measure_cycles=cycles,
            control=self.measurement.control,
            at_limit="hold",  # a soft fixture's lowest lines at what the shaker carries
        )
        if exc.frequency_hz.size != f.size or not np.allclose(
            exc.frequency_hz, f, rtol=0, atol=1e-9
        ):
            raise ConfigError(
                "a measured study's frequency axis must be evenly spaced lines (Bench.lines)"
            )
        return exc

    def hub_z(
        self, name: str, model: mujoco.MjModel, f: np.ndarray, *, noise_draws: int = 0
    ) -> fbs.FRF:
        """The 1x1 hub:z / hub:z receptance through the shaker, per load-cell force."""
        if drive_point_label(model) != "hub:z":
            raise ConfigError(
                f"{name}: hub_z needs the shaker on the hub; this configuration drives {drive_point_label(model)}"
            )
        return self.shaker(name, model, f, ["hub:z"], noise_draws=noise_draws)

    def shaker(
        self,
        name: str,
        model: mujoco.MjModel,
        f: np.ndarray,
        outputs: Sequence[str],
        quantity: str = "receptance",
        *,
        noise_draws: int = 0,
    ) -> fbs.FRF:
        """``outputs`` per load-cell force, driving the shaker (input label: the drive point's z);
        ``noise_draws``: a noisy measurement also keeps that many estimates under other noise
        seeds (`noise_draws` by name, for a Monte Carlo over the sensors' noise)."""
        t0 = time.perf_counter()
        self.timestep_s = model.opt.timestep
        outputs = list(outputs)
        if self.measurement.method == "linear":
            frf = measured_frf(model, outputs=outputs, frequency_hz=f, quantity=quantity)
        else:
            with self._tests(name) as results:
                results.append(
                    stepped_sine(
                        model,
                        self._excitation(f, noisy=True),
                        input="shaker",
                        outputs=outputs,
                        quantity=quantity,
                        noise=self.measurement.noise_of(model, name),
                        label=name,
                        noise_draws=noise_draws,
                        **self._checkpoint(name, keep=not noise_draws),
                    )
                )
            frf = results[0].frf
            self.coherence[name] = results[0].coherence[:, :, None]
            if self.measurement.noise:
                self.uncertainty[name] = results[0].uncertainty()
                if noise_draws:
                    self.noise_draws[name] = results[0].noise_draw_frfs()
            self.frequency_hz[name] = np.asarray(f, float)
            self.drive_rows[name] = [i for i, out in enumerate(outputs) if out == frf.inputs[0]]
        self._done(name, t0)
        return frf

    def full(
        self,
        name: str,
        model: mujoco.MjModel,
        f: np.ndarray,
        dofs: Sequence[str],
        *,
        tolerance: float | None = None,
    ) -> fbs.FRF:
        """The receptance of ``dofs`` to ideal hub actuators on ``dofs`` (virtual excitation): one
        stepped sine per input, friction on, when measured (each line settled to ``tolerance``,
        default the stepped sine's)."""
        t0 = time.perf_counter()
        self.timestep_s = model.opt.timestep
        dofs = list(dofs)
        if self.measurement.method == "linear":
            frf = linear_frf(model, inputs=dofs, outputs=dofs, frequency_hz=f)
        else:
            exc = self._excitation(f)
            if tolerance is not None:
                exc = dataclasses.replace(exc, tolerance=tolerance)
            H = np.empty((f.size, len(dofs), len(dofs)), complex)
            coh = np.empty(H.shape)
            levels = input_levels(model, dofs, f, exc.level_n)
            with self._tests(name) as results:
                for j, dof in enumerate(dofs):
                    results.append(
                        stepped_sine(
                            model,
                            dataclasses.replace(exc, level_n=levels[dof]),
                            input=dof,
                            outputs=dofs,
                            label=f"{name} ({dof})",
                            settle_on=[dof],
                            **self._checkpoint(f"{name} ({dof})"),
                        )
                    )
                    H[:, :, j] = results[-1].frf.H[:, :, 0]
                    coh[:, :, j] = results[-1].coherence
            frf = fbs.FRF(f, H, dofs, dofs, "receptance")
            self.coherence[name] = coh
            self.frequency_hz[name] = np.asarray(f, float)
        self._done(name, t0)
        return frf

    def full_tire_alone(self, name: str, f: np.ndarray, dofs: Sequence[str], **options) -> fbs.FRF:
        """The tire alone's receptance on ``dofs`` under the car's hub wrench (virtual
        excitation). Measured, the free wheel is held by a `rig.model.fixtures.SpinSupport`
        (its rolling would drift away), the spin ``hub:ry`` is measured too, and the support's
        known dynamic stiffness is taken out on it (`remove_grounded_support`)."""
        dofs = list(dofs)
        if self.measurement.method == "linear":
            return self.full(
                name, self.measurement.build("tire_only", excitation="virtual", **options), f, dofs
            )
        model = self.measurement.build(
            "tire_only",
            excitation="virtual",
            spin_support_n_m_per_rad=SPIN_SUPPORT_N_M_PER_RAD,
            **options,
        )
        held = self.full(name, model, f, [*dofs, SPIN_DOF])
        support = SpinSupport("tire/centre", SPIN_SUPPORT_N_M_PER_RAD)
        free = remove_grounded_support(
            held,
            SPIN_DOF,
            support.stiffness_n_m_per_rad,
            support.damping_n_m_s_per_rad,
            model.opt.timestep,
        )
        keep = [held.outputs.index(d) for d in dofs]
        self.coherence[name] = self.coherence[name][:, keep][:, :, keep]
        return free.select(dofs, dofs)

    def suspension_on_overhead_wire(
        self, name: str, f: np.ndarray, static_wrench: str = "tire"
    ) -> fbs.FRF:
        """The suspension alone on the full hub interface, hung on the overhead wire (with the
        tire's static wrench from the hub actuators, ``static_wrench="tire"``), the wire and its
        shaker decoupled (`rig.measure.fixture_frf`). Measured, the suspension on the wire is
        tested by stepped sines, one per hub input, friction on, settled to
        `FIXTURE_REMOVAL_TOLERANCE`; the fixture's own receptance is identified on the twin (a
        light probe on the same wire), as a lab calibrates a fixture once, apart from the tests."""
        if self.measurement.method == "linear":
            t0 = time.perf_counter()
            frf = suspension_on_overhead_wire(f, static_wrench)
            self._done(name, t0)
            return frf
        model = self.measurement.build(
            "suspension_only", support="overhead_wire", static_wrench=static_wrench
        )
        on_wire = self.full(name, model, f, HUB_INTERFACE, tolerance=FIXTURE_REMOVAL_TOLERANCE)
        return fbs.decouple(on_wire, overhead_wire_frf(model, f), interface=list(TRANSLATION_DOFS))

    def _checkpoint(self, label: str, keep: bool = True) -> dict:
        """The checkpoint arguments of the stepped sine ``label`` (none without `checkpoints`
        or when not ``keep``): its own file, resumed if asked and it did not fail."""
        if self.checkpoints is None or not keep:
            return {}
        self.checkpoints.mkdir(parents=True, exist_ok=True)
        path = self.checkpoints / (re.sub(r"[^A-Za-z0-9_.-]+", "_", label).strip("_") + ".h5")
        if self.checkpoint_labels.setdefault(path, label) != label:
            raise ConfigError(
                f"the tests {self.checkpoint_labels[path]!r} and {label!r} would keep their lines in one file, {path}"
            )
        resume = self.resume and stored_state(path, label).kind != "failed"
        about = {
            "provenance": provenance({"test": label, "measurement": self.measurement.block()}),
            "command": "the same study with --resume",
        }
        return {"checkpoint": path, "resume": resume, "checkpoint_about": about}

    @contextlib.contextmanager
    def _tests(self, name: str):
        """Around the stepped sines of test ``name``: yields a list for their results
        (`SteppedSineResult`), and afterwards keeps how their lines settled (`_settling`), one
        line instead of a warning each. An invalid test or an interrupt says where the tests
        finished so far are kept."""
        results: list = []
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                yield results
        except StoreError as err:
            if self.resume and "another test" in str(err):
                raise StoreError(
                    f"{err}. In a study: run it without --resume to measure this test afresh"
                ) from None
            raise
        except (InvalidTestError, DivergenceError, KeyboardInterrupt):
            if self.checkpoints is not None:
                print(
                    f"  {name} stopped; the tests finished so far are kept in {self.checkpoints}: "
                    "the same command with --resume continues from them",
                    file=sys.stderr,
                    flush=True,
                )
            raise
        self._settling(name, results, caught)

    def results(self) -> dict:
        """What a measured study's summary.json says of its tests: each FRF's drive-point
        coherence and capped lines (measured), and the ``"measurement"`` block with the tests'
        wall time."""
        out = (
            {"min_coherence": self.min_coherence(), "unsettled_lines": self.unsettled}
            if self.coherence
            else {}
        )
        return {
            **out,
            "measurement": dict(self.measurement.block(self.timestep_s), tests_wall_s=self.seconds),
        }

    def _settling(self, name: str, results: list, caught) -> None:
        """Keep how the lines of ``name``'s tests settled (`unsettled`) and say it in one line,
        instead of one warning per test; other warnings pass on."""
        if results:
            self.converged[name] = np.logical_and.reduce([r.converged for r in results])
        lines = sum(r.converged.size for r in results)
        capped = sum(int((~r.converged).sum()) for r in results)
        worst = max(
            (
                float(np.nanmax(r.remaining_change[~r.converged]))
                for r in results
                if (~r.converged).any()
            ),
            default=0.0,
        )
        self.unsettled[name] = {"lines": lines, "capped": capped, "largest_remaining_change": worst}
        for w in caught:
            if "did not settle" not in str(w.message):
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        if capped:
            print(
                f"  {name}: {capped} of {lines} lines stopped at their cap (largest remaining change {worst:.1e})",
                file=sys.stderr,
                flush=True,
            )

    def _done(self, name: str, t0: float) -> None:
        self.measured.add(name)
        dt = time.perf_counter() - t0
        self.seconds += dt
        what = "measured" if self.measurement.method == "shaker" else "linearised"
        print(f"  {what} {name} in {dt:.1f} s", file=sys.stderr, flush=True)

    def stored(self, name: str, frf: fbs.FRF, parameters: dict) -> StoredFRF:
        """``frf`` for `rig.io.store.write_frfs`, with its coherence and which of its lines settled
        (if measured), the measurement in its provenance and how it was estimated."""
        block = self.measurement.block(self.timestep_s)
        converged = self.converged.get(name)
        diagnostics = (
            {"converged": converged}
            if converged is not None and converged.size == frf.n_freq
            else {}
        )
        estimator = (
            block.get("estimator", "linearised (mjd_transitionFD about the settled state)")
            if name in self.measured
            else ""
        )  # an FRF the study derived says nothing of an estimator
        return StoredFRF(
            frf,
            self.coherence.get(name),
            provenance({**parameters, "method": block["method"], "measurement": block}),
            diagnostics=diagnostics,
            estimator=estimator,
        )

    def min_coherence(self, band_hz: tuple[float, float] = (5.0, 60.0)) -> dict:
        """Per measured FRF, the lowest coherence of its drive-point entries over ``band_hz``
        (the seed's band: below it the accelerometers' noise, which grows as 1 / f^2 in
        displacement, takes over) and the line where it is: ``{"min", "at_hz"}``. A cross entry
        the drive hardly excites (a wheel's lateral response to a vertical force, zero by
        symmetry) has a coherence near zero that says nothing of the test; every entry's is in
        frfs.h5."""
        out = {}
        for name, c in self.coherence.items():
            f = self.frequency_hz[name]
            sel = (f >= band_hz[0]) & (f <= band_hz[1])
            if (
                name in self.drive_rows
            ):  # a shaker test: its drive point's row if it measured it, else every row
                drive = c[:, self.drive_rows[name] or list(range(c.shape[1])), 0]
            else:  # one test per input: the diagonal
                drive = np.diagonal(c, axis1=1, axis2=2)
            worst = np.min(drive[sel], axis=1) if sel.any() else np.zeros(0)
            finite = np.isfinite(worst)
            if not finite.any():
                out[name] = {"min": None, "at_hz": None}
                continue
            k = int(np.flatnonzero(finite)[np.argmin(worst[finite])])
            out[name] = {"min": float(worst[k]), "at_hz": float(f[sel][k])}
        return out


def input_levels(
    model: mujoco.MjModel, dofs: Sequence[str], frequency_hz: np.ndarray, level_n: float
) -> dict:
    """Each virtual input's amplitude (N or N m): ``level_n`` times the peak of the hub z drive
    point receptance over the peak of the input's own (both of the stuck linearisation over
    ``frequency_hz``), so that no drive point moves more than hub z does at ``level_n`` (a stiffer
    DOF is driven at ``level_n`` itself, not harder)."""
    labels = list(dict.fromkeys([REFERENCE_DOF, *dofs]))
    H = linear_frf(
        model, inputs=labels, outputs=labels, frequency_hz=frequency_hz, stuck=True, eps=STUCK_EPS
    ).H
    peaks = dict(zip(labels, np.abs(np.diagonal(H, axis1=1, axis2=2)).max(axis=0)))
    return {dof: level_n * min(1.0, peaks[REFERENCE_DOF] / peaks[dof]) for dof in dofs}


#: How far a line of the suspension-on-the-wire test settles (relative to its drive point's
#: peak) before its fixture is taken out: the wire's stiff axial spring dominates that
#: receptance, and removing it, then the suspension from the car, amplifies the measurement's
#: error many times over; so these lines settle a hundred times tighter than the default.
FIXTURE_REMOVAL_TOLERANCE = 1e-5
#: The free wheel's spin, which the tire alone's full-interface test measures to take its support out.
SPIN_DOF = "hub:ry"
#: Stiffness of the spin support a measured tire alone is held by (N m/rad): puts the wheel's
#: rolling near 0.55 Hz, below every line, and well above the twin's slightly negative rolling
#: stiffness under a dead load.
SPIN_SUPPORT_N_M_PER_RAD = 0.1


def remove_grounded_support(
    frf: fbs.FRF, dof: str, stiffness: float, damping: float, timestep_s: float | None = None
) -> fbs.FRF:
    """Take a grounded spring-damper on ``dof`` out of a measured receptance matrix: the
    support adds its dynamic stiffness ``Z`` at ``dof`` only, so ``Y_free = (Y^-1 - Z e e^T)^-1``,
    exact for a linear structure (e^{+j omega t}). ``Z = k + j omega c``; with ``timestep_s``, the
    stiffness of the support as MuJoCo's step integrates it (its damping implicit, on the step's
    new velocity), ``Z = k + c (e^{j omega T} - 1) / T``: what a simulated test measured, which
    the continuous form misses by about ``omega T / 2`` of the damping (1 % near a mode the
    support moves)."""
    if frf.outputs != frf.inputs:
        raise ConfigError("remove_grounded_support needs a square receptance on one set of DOFs")
    i = list(frf.outputs).index(dof)
    omega = 2 * np.pi * np.asarray(frf.frequency_hz)
    Z = np.linalg.inv(frf.to("receptance").H)
    rate = (
        1j * omega if timestep_s is None else (np.exp(1j * omega * timestep_s) - 1.0) / timestep_s
    )
    Z[:, i, i] -= stiffness + rate * damping
    return fbs.FRF(
        frf.frequency_hz, np.linalg.inv(Z), list(frf.outputs), list(frf.inputs), "receptance"
    )


#: The columns of a measured study's report.


def measurement_note(block: dict, full_interface: bool = False) -> str:
    """A few sentences for a report: how its FRFs were measured (a summary's ``"measurement"``),
    with the full hub interface's tests if it has them."""
    if block["method"] == "linear":
        return "Linearised FRFs of the friction-free twin (`--measure linear`); no measured column."
    noise = block["noise"]
    said = (
        (
            f"sensor noise {noise['force_rms_n']:.2g} N and {noise['acceleration_rms_m_per_s2']:.2g} m/s^2 RMS per sample "
            "(the load cell's and accelerometers' datasheet floors at the simulation's rate), each line measured over "
            f"{block.get('measure_cycles', 1)} cycles"
        )
        if noise
        else "no sensor noise"
    )
    full = (
        (
            f" The full hub interface through ideal hub actuators, one stepped sine per input at {block['full_interface_df_hz']:g} Hz "
            "lines, noise-free, each input scaled so that no drive point moves more than hub z does; the free tire held against "
            "rolling by a spin support that is taken out again."
        )
        if full_interface
        else ""
    )
    return (
        f"Measured: stepped sines of {block['level_n']:g} N on the frictional rig (bearing friction on) through the stinger or "
        f"wire, response per load-cell force, at {block['df_hz']:g} Hz lines, {said}.{full} Coherence: per line, the share of "
        "force and response power in the fundamental. The linear column is the friction-free twin, the rig's stuck limit."
    )


def coherence_row(summary: dict) -> tuple:
    """The report row of a measured study's lowest drive-point coherence (`Bench.min_coherence`)."""
    known = {k: v for k, v in summary["min_coherence"].items() if v["min"] is not None}
    if not known:
        return (
            "lowest drive-point coherence 5-60 Hz of a measured FRF",
            "",
            "no lines in 5-60 Hz",
            "",
            "",
        )
    name, worst = min(known.items(), key=lambda kv: kv[1]["min"])
    return (
        "lowest drive-point coherence 5-60 Hz of a measured FRF",
        "",
        round(worst["min"], 4),
        "",
        f"{name} at {worst['at_hz']:g} Hz; every FRF's in summary.json",
    )


def add_measure_arguments(parser: argparse.ArgumentParser, *, full_interface: bool = True) -> None:
    """``--measure shaker|linear``, ``--df`` (the line spacing of either method, by default
    `DEFAULT_MEASURED_DF_HZ` measured and `DEFAULT_LINEAR_DF_HZ` linear), ``--level``,
    ``--no-noise`` and, for a study with full-interface tests, ``--full-df``. The study's
    parser comes from `rig.study.cli.study_parser` with ``df_hz=None``."""
    parser.add_argument(
        "--measure",
        choices=METHODS,
        default="shaker",
        help="shaker: stepped sines on the frictional rig through the shaker and load cell (default); "
        "linear: the friction-free twin linearised",
    )
    parser.add_argument(
        "--df",
        type=float,
        default=None,
        help=f"line spacing, Hz (default {DEFAULT_MEASURED_DF_HZ} measured, the seed's; {DEFAULT_LINEAR_DF_HZ} "
        "with --measure linear); a measured study's linear cross-check uses the same lines",
    )
    parser.add_argument(
        "--level",
        type=float,
        default=None,
        help=f"stepped-sine force amplitude, N (default {DEFAULT_LEVEL_N:g}; "
        f"{STATED_LEVEL_N:g} with --dissipation physical)",
    )
    if full_interface:
        parser.add_argument(
            "--full-df",
            type=float,
            default=None,
            help=f"line spacing of the measured full-hub-interface tests, Hz (default {DEFAULT_FULL_INTERFACE_DF_HZ}; "
            "with --measure linear, --df)",
        )
    parser.add_argument("--no-noise", action="store_true", help="measure without sensor noise")
    parser.add_argument(
        "--dissipation",
        choices=DISSIPATIONS,
        default=DEFAULT_DISSIPATION,
        help="what the models lose energy in (default %(default)s): 'physical' is dry friction "
        f"in the bearing and the seal and a ringing tire, measured at {STATED_LEVEL_N:g} N "
        "unless --level says otherwise",
    )
    parser.add_argument(
        "--open-loop",
        action="store_true",
        help="drive the shaker coil at --level on every line instead of holding the load-cell "
        "force at it",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue from the measured tests kept in OUT/tests (each stepped sine's finished "
        "lines, saved as it runs): a finished test is read back, an unfinished one continues, "
        "one that stopped on an invalid line runs again; without it every test runs afresh",
    )


#: The folder under a study's --out where its measured tests keep their lines as they run.
TESTS_DIR = "tests"


def run_methods(
    args: argparse.Namespace, evaluate, *extra, announce: str | None = None
) -> tuple[dict, tuple]:
    """Run a study's ``evaluate(bench, *extra)`` (returning its summary first) under
    ``--measure``, and, when that is the shaker, again on the linear twin on the same lines:
    ``(runs, primary)``, ``runs`` by method as ``(bench, *evaluate's results)``, ``primary`` the
    ``--measure`` one, its summary carrying the linear cross-check under ``"linear"``.
    ``announce`` (with ``{method}``) is printed before each run."""
    runs = {}
    for method in ["shaker", "linear"] if args.measure == "shaker" else ["linear"]:
        bench = Bench(
            measurement_of(args, method),
            checkpoints=args.out / TESTS_DIR if method == "shaker" else None,
            resume=getattr(args, "resume", False),
        )
        if announce:
            print(announce.format(method=method), flush=True)
        runs[method] = (bench, *evaluate(bench, *extra))
    primary = runs[args.measure]
    if args.measure == "shaker":
        primary[1]["linear"] = {k: v for k, v in runs["linear"][1].items() if k != "measurement"}
    return runs, primary


def stored_runs(runs: dict, primary: str, frfs_of) -> dict:
    """Every method's FRFs for a study's frfs.h5 (`Bench.stored`): the ``primary`` method's under
    their names, the linear cross-check's prefixed ``linear_``. ``frfs_of(*result)`` yields
    ``(name, frf, parameters)`` from one method's results (`run_methods`'s tuple after its bench)."""
    groups = {}
    for method, (bench, *result) in runs.items():
        prefix = "" if method == primary else "linear_"
        for name, frf, parameters in frfs_of(*result):
            groups[prefix + name] = bench.stored(name, frf, parameters)
    return groups


def measurement_of(args: argparse.Namespace, method: str | None = None) -> Measurement:
    """The `Measurement` the parsed options ask for (``method`` overrides ``--measure``; the
    lines follow ``--measure``, so a measured study's linear cross-check is on its lines)."""
    measured = args.measure == "shaker"
    df = (
        args.df
        if args.df is not None
        else (DEFAULT_MEASURED_DF_HZ if measured else DEFAULT_LINEAR_DF_HZ)
    )
    full_df = getattr(args, "full_df", None)
    full = full_df if full_df is not None else (DEFAULT_FULL_INTERFACE_DF_HZ if measured else df)
    return Measurement(
        method or args.measure,
        level_n=args.level,
        df_hz=df,
        full_interface_df_hz=full,
        noise=not args.no_noise,
        control="open_loop" if getattr(args, "open_loop", False) else "force",
        dissipation=getattr(args, "dissipation", DEFAULT_DISSIPATION),
    )

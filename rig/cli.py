"""The `rig` command line.

    rig configs
    rig linear CONFIG [--option k=v ...] --out FILE.h5 [--f-min F] [--f-max F] [--df F]
    rig run CONFIG [--option k=v ...] --excitation stepped-sine|multisine|sweep|random
            --f-min F --f-max F --df F --level N --out FILE.h5 [--averages N] [--seed S] [--tail-s T]
            [--open-loop] [--noise none|datasheet] [--rerun FILE.rrd] [--spawn] [--resume]
    rig show FILE.h5 [FILE.h5 ...] [--png FILE.png | --no-png] [--force] [--unsettled]
             [--rerun OUT.rrd --ods F ... --modes F_MIN F_MAX]
    rig export FILE.h5 --uff FILE.uff
    rig import FILE.uff --out FILE.h5
    rig modes FILE.h5 [--f-min F --f-max F] [--json OUT] [--png FILE | --no-png] [--no-mac]
    rig decouple ASSEMBLED.h5 KNOWN.h5 [--interface hub:z ...] [--method dual|primal|hybrid] --out OTHER.h5
    rig couple A.h5 B.h5 [...] [--interface hub:z ...] --out COUPLED.h5
    rig sweep SPEC.toml --out DIR [--executor local|dask|ray] [--address HOST:PORT] [--workers N] [--resume]

Bad input exits with status 2 and one line naming the bad value, before any model is built:
every number is checked (finite, in range), and so is what the hardware can carry as far as it
is known in advance (the coil's force rating; the armature's stroke and the wire's pretension
are predicted from the built model's stuck linearisation before the first step). `run` drives
the shaker coil and divides by the load-cell force when the configuration has a shaker, else
the ideal hub actuator (the force into the structure is the commanded force); `--rerun
FILE.rrd` saves the model and the FRF for the rerun viewer, `--spawn` opens it. A sweep lasts
1/df s (plus --tail-s, default 3 s, of silence); random is burst random with --averages frames
of 1/df s; both store H1 under CONFIG and H2 under CONFIG_H2, with coherence. A stepped sine
runs each line until it has settled (`rig.measure.stepped_sine`), checkpoints the finished
lines into --out every few seconds (`--resume` continues from it), and stores each line's last
measured cycle (force and responses) under cycles/ and how each line settled under diagnostics/
(with the coil drive each line was measured at and every drive it tried). A stepped sine through
the shaker holds the load-cell force at --level on every line, correcting the coil drive as a
shaker controller does, unless --open-loop, which drives the coil at --level. Ctrl-C ends a command with exit status 130, SIGTERM with 143.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shlex
import sys
import warnings
from pathlib import Path

import numpy as np

import fbs

from . import __version__
from .errors import RigError
from .interrupts import exit_status, restore, signal_received, terminate_as_interrupt

QUANTITIES = ("receptance", "mobility", "accelerance")
#: The most lines a command takes (a smaller --df than this allows is a typing error).
MAX_LINES = 100_000
#: The longest record (s of simulated time) a sweep or burst random test takes: it is held in
#: memory whole (about 1 GB per 300 s of the assembled car's sensors and states).
MAX_RECORD_S = 600.0


class UsageError(Exception):
    """Reported as one line, exit status 2."""


def _value(text: str):
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


def _options(pairs) -> dict:
    out = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise UsageError(f"--option expects key=value; got {pair!r}")
        out[key] = _value(value)
        if isinstance(out[key], float) and not math.isfinite(out[key]):
            raise UsageError(f"--option {key}={value}: not a finite number")
    return out


def _finite(flag: str, value: float) -> float:
    if not math.isfinite(value):
        raise UsageError(f"{flag} must be a finite number; got {value}")
    return value


def _axis(args) -> np.ndarray:
    for flag, value in (("--f-min", args.f_min), ("--f-max", args.f_max), ("--df", args.df)):
        _finite(flag, value)
    if args.df <= 0:
        raise UsageError(f"--df must be positive; got {args.df}")
    if args.f_min <= 0 or args.f_max <= args.f_min:
        raise UsageError(f"need 0 < --f-min < --f-max; got {args.f_min}, {args.f_max}")
    ratio = (args.f_max - args.f_min) / args.df
    if not (math.isfinite(ratio) and ratio < MAX_LINES):
        raise UsageError(
            f"--df {args.df:g} gives {ratio + 1:.6g} lines from {args.f_min:g} to {args.f_max:g} Hz; "
            f"at most {MAX_LINES} are taken"
        )
    n = int(np.floor(ratio + 1e-9)) + 1
    f = args.f_min + args.df * np.arange(n)
    from .model.build import timestep_s

    limit = 1.0 / (8.0 * timestep_s())
    if f.max() > limit:
        raise UsageError(
            f"--f-max {f.max():g} Hz is above what the {timestep_s() * 1e3:g} ms timestep resolves ({limit:g} Hz)"
        )
    return f


def _resolved(config: str, options: dict) -> dict:
    """Every option of ``config`` with its value, defaults included (validated: `ConfigError`)."""
    from .model.options import resolve_options

    return resolve_options(config, options)


def _build(config: str, options: dict):
    from .model.build import build

    return build(config, **options)


#: What `--responses` records beside the vertical ones: the arm accelerometers' x and z.
ARM_RESPONSE_AXES = ("x", "z")


def _outputs(model, responses: str = "vertical") -> list[str]:
    """The responses a test records: hub, unsprung and sprung mass vertical where the
    configuration has them (else the driven point, the bare rig's plate); with ``responses``
    "arms" also every arm accelerometer point's x and z (`ARM_RESPONSE_AXES`)."""
    from .measure import labels

    present = labels.points(model)
    outputs = [f"{p}:z" for p in ("hub", "unsprung", "sprung") if p in present]
    if not outputs and "plate" in present:
        outputs = ["plate:z"]
    if not outputs:
        raise UsageError(
            f"the configuration has none of the responses a test records (hub, unsprung, sprung, plate): {present}"
        )
    if responses == "arms":
        outputs += [
            f"{p}:{a}" for p in present if p in labels.ARM_POINTS for a in ARM_RESPONSE_AXES
        ]
    return outputs


def _units(label: str) -> str:
    """The sensors' unit of an output label's displacement: rad for rotations, else m."""
    return "rad" if label.rpartition(":")[2] in ("rx", "ry", "rz") else "m"


def cmd_configs(args) -> int:
    from .model.options import configs

    for name, info in configs().items():
        print(f"{name}: {info['description']}")
        for key, opt in info["options"].items():
            choices = f" one of {', '.join(map(str, opt['choices']))}" if opt["choices"] else ""
            bounds = f" in [{opt['bounds'][0]}, {opt['bounds'][1]}]" if opt["bounds"] else ""
            print(f"    {key} = {opt['default']}{choices}{bounds}  {opt['help']}")
    return 0


#: How each kind of test estimates its FRF (the ``estimator`` attribute of its group).
ESTIMATORS = {
    "linear": "linearised (mjd_transitionFD about the settled state)",
    "stepped-sine": "stepped sine (least-squares sine fit of each settled line)",
    "multisine": "H1 (periodic multisine, leakage-free)",
    "sweep": "H1",
    "random": "H1",
}


def _save(
    path: Path, name: str, frf, coherence, parameters: dict, estimator: str, h2=None, record=None
) -> None:
    """The test's file: its FRF, coherence and provenance, and what its ``record`` holds (a
    stepped sine's result: each line's last cycle and how it settled; a transient test's
    record dict: the time series), units and column labels with them."""
    from .io.store import Cycles, Series, StoredFRF, provenance, write_frfs
    from .measure.stepped_sine import SteppedSineResult

    raw, diagnostics, cycles = {}, {}, None
    outputs = list(frf.outputs)
    units = tuple(_units(o) for o in outputs)
    force = "load-cell force" if parameters["drive"] == "shaker" else "force"
    if isinstance(record, SteppedSineResult):  # each line's last measured cycle, how it settled
        diagnostics = record.diagnostics
        cycles = Cycles.of_lines(
            record.last_cycles, record.timestep_s, units, tuple(outputs), force
        )
    elif record:  # the time series the FRF came from: load-cell/commanded force and responses
        dt = float(record["time_s"][1] - record["time_s"][0])
        raw = {
            "force_n": Series(record["force_n"], dt, "N", (force,)),
            "response": Series(record["response"], dt, units, tuple(outputs)),
        }
    groups = {
        name: StoredFRF(
            frf, coherence, provenance(parameters), raw, diagnostics, estimator, cycles=cycles
        )
    }
    if h2 is not None:  # transient tests: the H2 estimate beside H1
        groups[f"{name}_H2"] = StoredFRF(
            h2, coherence, provenance({**parameters, "estimator": "H2"}), estimator="H2"
        )
    write_frfs(path, groups)
    print(f"wrote {path}")


MAX_VIEWER_FRAMES = 2000  # rig poses sent to rerun per recording; the time series go at full rate


def _record(args, model, frf, record: dict | None = None) -> None:
    if args.rerun is None and not args.spawn:
        return
    from .io.viewer import close_recording, log_frf, log_model, log_series, open_recording
    from .model.build import settled_data

    rec = open_recording(args.rerun, spawn=args.spawn)
    if record:
        t = record["time_s"]
        stride = max(1, -(-t.size // MAX_VIEWER_FRAMES))
        log_model(rec, model, record["qpos"][::stride], record["qpos_time_s"][::stride])
        log_series(rec, "series/force_n", t, record["force_n"])
        dt = t[1] - t[0]
        for j, out in enumerate(record["outputs"]):
            y = record["response"][:, j]
            name = out.replace(":", "_")
            log_series(rec, f"series/{name}/displacement", t, y)
            # acceleration by central differences of the displacement sensor (second order in dt)
            log_series(
                rec, f"series/{name}/acceleration_m_per_s2", t, np.gradient(np.gradient(y, dt), dt)
            )
    else:
        log_model(rec, model, settled_data(model).qpos[None], np.array([0.0]))
    log_frf(rec, args.config, frf)
    close_recording(rec)
    if args.rerun is not None:
        print(f"wrote {args.rerun}")


def cmd_linear(args) -> int:
    from .measure.linear import linear_frf, measured_frf
    from .model.build import has_shaker

    f = _axis(args)
    typed = _options(args.option)
    options = _resolved(
        args.config, {**({"friction": False} if args.config != "tire_only" else {}), **typed}
    )
    if options.get("friction"):
        raise UsageError(
            "rig linear linearises the friction-free twin (the bearing's stuck limit); the frictional rig is "
            f"measured in the time domain: rig run {args.config} (friction is on there by default)"
        )
    _check_writable(args.out, "--out")
    _check_writable(args.rerun, "--rerun")
    _check_viewer(args)
    _check_display(args)
    if args.out.exists() and not args.force:
        raise UsageError(f"--out {args.out} exists; --force overwrites it")
    m = _build(args.config, options)
    outputs = _outputs(m, args.responses)
    shaker = has_shaker(args.config, options)
    if shaker:
        frf = measured_frf(m, outputs=outputs, frequency_hz=f, quantity=args.quantity)
    else:
        frf = linear_frf(
            m, inputs=["hub:z"], outputs=outputs, frequency_hz=f, quantity=args.quantity
        )
    parameters = {
        "command": "linear",
        "config": args.config,
        "options": options,
        "drive": _drive(shaker),
        "f_min_hz": args.f_min,
        "f_max_hz": args.f_max,
        "df_hz": args.df,
        "quantity": args.quantity,
    }
    if args.responses != "vertical":
        parameters.update(responses=args.responses)
    _save(args.out, args.config, frf, None, parameters, ESTIMATORS["linear"])
    _record(args, m, frf)
    return 0


def _drive(shaker: bool) -> str:
    """What drives a test and what its FRFs are per (the ``drive`` parameter)."""
    return "shaker" if shaker else "hub actuator"


def _check_writable(path: Path | None, what: str) -> None:
    """Before any long work: ``path`` can be written (not a folder; its folder exists or can be
    made, and is writable; the file itself, if there, is writable)."""
    if path is None:
        return
    if path.is_dir():
        raise UsageError(f"{what} {path} is a folder; give a file name")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise UsageError(
            f"{what} {path}: cannot create its folder ({err.strerror or err})"
        ) from None
    if not os.access(path.parent, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise UsageError(f"{what} {path}: not writable")


def _check_viewer(args) -> None:
    """``--rerun``/``--spawn`` need the rerun SDK (the viewer extra), checked before any work."""
    if getattr(args, "rerun", None) is None and not getattr(args, "spawn", False):
        return
    import importlib.util

    if importlib.util.find_spec("rerun") is None:
        raise UsageError(
            "--rerun and --spawn need the rerun SDK (the viewer extra: pip install 'virtual-shaker-rig[viewer]')"
        )


def _check_display(args) -> None:
    if (
        getattr(args, "spawn", False)
        and sys.platform.startswith("linux")
        and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    ):
        raise UsageError(
            "--spawn opens the rerun viewer, which needs a display (DISPLAY or WAYLAND_DISPLAY is unset); "
            "save the recording with --rerun FILE.rrd and open it where there is one"
        )


def _test_parameters(args, options: dict, shaker: bool) -> dict:
    """What identifies a `run` test in its file: the configuration with every option resolved,
    what drives it, the excitation and what it uses. A resume continues only the same test."""
    p = {
        "command": "run",
        "config": args.config,
        "options": options,
        "drive": _drive(shaker),
        "excitation": args.excitation,
        "level_n": args.level,
        "f_min_hz": args.f_min,
        "f_max_hz": args.f_max,
        "df_hz": args.df,
        "quantity": args.quantity,
    }
    if args.responses != "vertical":
        p.update(responses=args.responses)
    if args.excitation == "stepped-sine":
        p.update(control="open_loop" if args.open_loop else "force")
    if args.noise != "none":
        p.update(noise=args.noise, seed=args.seed)
    if args.excitation == "random":
        p.update(averages=args.averages, seed=args.seed)
    if args.excitation == "sweep":
        p.update(tail_s=args.tail_s)
    return json.loads(json.dumps(p))  # as it reads back from the file (lists, not tuples)


def _resume_command(argv) -> str:
    """The command that continues this one: the same words, without --force, with --resume."""
    words = [
        w for w in (sys.argv[1:] if argv is None else argv) if w != "--force"
    ]  # --force would discard what was kept
    return "rig " + " ".join(
        shlex.quote(w) for w in words + ([] if "--resume" in words else ["--resume"])
    )


def _comparable(stored: dict, config: str, now: dict) -> dict:
    """A stored provenance made comparable with this version's: a file written before the
    options were stored resolved (and the drive named) gets its options resolved and the
    drive it could only have had."""
    parameters = dict(stored.get("parameters") or {})
    if parameters and "drive" not in parameters:
        try:
            parameters["options"] = _resolved(config, parameters.get("options") or {})
        except RigError:
            pass
        parameters["drive"] = (now.get("parameters") or {}).get("drive")
    return {**stored, "parameters": parameters}


def _resume_plan(args, parameters: dict) -> tuple[bool, bool]:
    """``(run, afresh)``: whether to run, and whether to start afresh (replacing what ``--out``
    holds when the test writes, not before: a refused or failed test leaves it as it was).

    ``--force`` starts afresh over anything. A finished file is not overwritten without
    ``--force``, nor resumed as another test; ``--resume`` of the same finished test says so
    (run False). An unfinished stepped sine is continued only by the same test (what differs is
    named; a checkpoint written before the parameters were stored is left to the stepped sine's
    fingerprint). A file that holds no finished line, or a test that stopped on an invalid line,
    is replaced by the next test without ``--force`` (said). ``--resume`` with nothing to
    continue is refused."""
    from .io.store import provenance, provenance_differences, stored_state

    out = args.out
    if args.force:
        return True, True
    try:
        state = stored_state(out, args.config, verify_data=args.resume)
    except RigError as err:
        raise UsageError(
            f"--out {out}: {str(err).split(': ', 1)[-1]}; --force overwrites it, or choose another --out"
        ) from None
    if state.kind == "none":
        if args.resume:
            raise UsageError(
                f"--resume: {out} does not exist, so there is nothing to continue; run the test without --resume"
            )
        return True, True
    if state.kind == "failed" or (state.kind == "unfinished" and state.done == 0):
        if args.resume:
            raise UsageError(f"--resume: {out} holds {state.summary()}")
        print(
            f"{out}: it holds {state.summary().split(';')[0]}; this test replaces it",
            file=sys.stderr,
        )
        return True, True
    if state.kind == "other":
        raise UsageError(
            f"--out {out} holds other FRFs, not a {args.config} test; --force overwrites it, or choose another --out"
        )
    now = provenance(parameters)
    differing = (
        provenance_differences(_comparable(state.provenance, args.config, now), now)
        if state.provenance
        else []
    )
    if state.kind == "unfinished":
        if not args.resume:
            raise UsageError(
                f"--out {out} exists (an unfinished stepped sine, {state.done} of {state.total} lines); "
                "--resume continues the same test, --force starts it afresh"
            )
        if args.excitation != "stepped-sine":
            differing = differing or [f"excitation 'stepped-sine' -> {args.excitation!r}"]
        if differing:
            raise UsageError(
                f"--out {out} holds an unfinished stepped sine of another test (it differs in {'; '.join(differing)}); "
                "--force starts this one afresh, or choose another --out"
            )
        return (
            True,
            False,
        )  # the stepped sine also checks that the checkpoint is of this very compiled model
    if not args.resume:
        raise UsageError(
            f"--out {out} exists (a finished test); --resume continues the same test, --force overwrites it"
        )
    if not differing and state.provenance:
        print(f"{out}: this test is complete; nothing to do (--force reruns it)")
        return False, False
    raise UsageError(
        f"--out {out} holds another test (it differs in {'; '.join(differing) or 'what it is: its file does not say'}); "
        "--force overwrites it, or choose another --out"
    )


def _excitation(args):
    """The test's excitation (its parameters validated; no model needed)."""
    from .measure.excitation import BurstRandom, Multisine, SteppedSine, Sweep

    record_s = 1.0 / args.df  # the line spacing fixes the record (sweep) or frame (random) length
    if args.excitation == "stepped-sine":
        return SteppedSine(
            f_min=args.f_min,
            f_max=args.f_max,
            df=args.df,
            level_n=args.level,
            control="open_loop" if args.open_loop else "force",
        )
    if args.excitation == "sweep":
        return Sweep(f_min=args.f_min, f_max=args.f_max, duration_s=record_s, level_n=args.level)
    if args.excitation == "random":
        return BurstRandom(
            f_min=args.f_min,
            f_max=args.f_max,
            frame_s=record_s,
            n_frames=args.averages,
            level_n=args.level,
            seed=args.seed,
        )
    return Multisine(f_min=args.f_min, f_max=args.f_max, resolution_hz=args.df, level_n=args.level)


def cmd_run(args, argv=None) -> int:
    from .measure.limits import check_coil_rating, check_predicted_limits
    from .measure.runner import SensorNoise, multisine, stepped_sine, transient
    from .model.build import has_shaker, timestep_s

    if not (math.isfinite(args.level) and args.level > 0):
        raise UsageError(f"--level must be a positive number of newtons; got {args.level}")
    if not (math.isfinite(args.tail_s) and args.tail_s >= 0):
        raise UsageError(f"--tail-s must be a non-negative number of seconds; got {args.tail_s}")
    if args.averages < 1:
        raise UsageError(f"--averages must be a positive integer; got {args.averages}")
    if args.open_loop and args.excitation != "stepped-sine":
        raise UsageError(
            f"--open-loop is a stepped sine's: a {args.excitation} test drives the coil at --level already"
        )
    if args.seed < 0:
        raise UsageError(f"--seed must be a non-negative integer; got {args.seed}")
    _axis(args)  # the lines are the excitation's; checked here, before anything else
    record_s = {"sweep": 1.0 / args.df + args.tail_s, "random": args.averages / args.df}.get(
        args.excitation, 0.0
    )
    if record_s > MAX_RECORD_S:
        what = "1/--df + --tail-s" if args.excitation == "sweep" else "--averages / --df"
        raise UsageError(
            f"a {args.excitation} test of {record_s:.6g} s ({what}) is longer than the {MAX_RECORD_S:g} s of "
            "simulated record a test keeps in memory; ask for fewer or shorter frames"
        )
    options = _resolved(args.config, _options(args.option))
    exc = _excitation(args)
    shaker = has_shaker(args.config, options)
    if shaker:  # the coil's rating is the drive's own: refused before any model is built
        check_coil_rating(exc, timestep_s(), args.config)
    _check_writable(args.out, "--out")
    _check_writable(args.rerun, "--rerun")
    _check_viewer(args)
    _check_display(args)
    parameters = _test_parameters(args, options, shaker)
    run, afresh = _resume_plan(args, parameters)
    if not run:
        return 0
    m = _build(args.config, options)
    outputs = _outputs(m, args.responses)
    vertical = _outputs(m)  # a line settles on these; the arm points are measured on its cycles
    # With a shaker in the model, drive its coil and divide by the load cell, as the real rig does.
    drive = "shaker" if shaker else "hub:z"
    if shaker:  # stroke and wire, predicted on every line before the first step
        check_predicted_limits(m, exc, args.config)
    h2 = None
    record = {}  # a transient test's time series; a stepped sine's result
    noise = SensorNoise.datasheet(m.opt.timestep, args.seed) if args.noise == "datasheet" else None
    if args.excitation in ("sweep", "random"):
        frf, h2, coh = transient(
            m,
            exc,
            input=drive,
            outputs=outputs,
            tail_s=args.tail_s if args.excitation == "sweep" else 0.0,
            quantity=args.quantity,
            record=record,
            noise=noise,
        )
    elif args.excitation == "stepped-sine":
        from .io.store import provenance

        about = {"provenance": provenance(parameters), "command": _resume_command(argv)}
        record = stepped_sine(
            m,
            exc,
            input=drive,
            outputs=outputs,
            quantity=args.quantity,
            progress=True,
            label=args.config,
            checkpoint=args.out,
            checkpoint_about=about,
            resume=not afresh,
            noise=noise,
            settle_on=vertical if vertical != outputs else None,
        )
        frf, coh = record.frf, record.coherence
    else:
        frf, coh = multisine(
            m,
            exc,
            input=drive,
            outputs=outputs,
            quantity=args.quantity,
            record=record,
            noise=noise,
        )
    _save(
        args.out,
        args.config,
        frf,
        coh[:, :, None],
        parameters,
        ESTIMATORS[args.excitation],
        h2,
        record,
    )
    _record(args, m, frf, None if args.excitation == "stepped-sine" else record)
    return 0


def _default_png(file: Path) -> Path:
    """Where `rig show` draws ``file`` unless told: beside it, except for a sweep's job files,
    which go to the sweep's ``figures/`` (its ``jobs/`` holds only job files)."""
    if file.parent.name == "jobs" and (file.parent.parent / "index.json").exists():
        return file.parent.parent / "figures" / file.with_suffix(".png").name
    return file.with_suffix(".png")


def _on_lines(f: np.ndarray, flagged: np.ndarray, f_peak: float) -> bool:
    """Whether a peak refined to ``f_peak`` rests on a flagged line (its nearest or a neighbour)."""
    k = int(np.argmin(np.abs(f - f_peak)))
    return bool(flagged[max(0, k - 1) : k + 2].any())


def cmd_show(args) -> int:
    from fbs.peaks import find_peaks

    from .io.store import read_frfs
    from .study.report import Curve, bode_figure

    files = args.file
    if len(set(map(str, files))) != len(files):
        raise UsageError("rig show: a file is named twice")
    _check_writable(args.rerun, "--rerun")
    _check_viewer(args)
    if args.rerun is None and (args.ods or args.modes):
        raise UsageError("--ods and --modes animate shapes in a recording: give --rerun FILE.rrd")
    several = len(files) > 1
    groups = {}
    for file in files:  # every file read (and refused, naming it) before anything is drawn
        for name, item in read_frfs(file, unfinished=True).items():
            groups[f"{file.stem}/{name}" if several else name] = item
    quantities = sorted({item.frf.quantity for item in groups.values()})
    if len(quantities) > 1:
        raise UsageError(
            f"rig show: the groups hold different quantities ({', '.join(quantities)}); "
            "one figure draws one: show them apart"
        )
    default = (
        _default_png(files[0])
        if not several
        else files[0].with_name(f"{files[0].stem}_overlay.png")
    )
    png = None if args.no_png else args.png if args.png is not None else default
    _check_writable(png, "--png")
    kept = None
    if png is not None and png.exists() and not args.force:
        if args.png is not None:
            raise UsageError(
                f"--png {png} exists; --force overwrites it, or give --png another file"
            )
        png, kept = None, png  # the table still; the figure is left as it is
    curves, notes = [], []
    width = max(18, *(len(n) + 1 for n in groups))
    print(f"{'group':{width}s} {'output':12s} {'input':9s} peaks (Hz, dB)")
    for name, item in groups.items():
        frf = item.frf
        f = frf.frequency_hz
        settled = item.settled if item.settled is not None else np.ones(f.size, bool)
        unsettled = ~settled
        if item.state != "finished":
            notes.append(f"{name}: {item.note}")
        if unsettled.any():
            shown = ", ".join(f"{x:g}" for x in f[unsettled][:8]) + (
                " ..." if unsettled.sum() > 8 else ""
            )
            notes.append(
                f"{name}: {int(unsettled.sum())} of {f.size} lines did not settle within their cap ({shown} Hz); "
                + (
                    "peaks on them are marked *"
                    if args.unsettled
                    else "peaks on them are not listed (--unsettled lists them, marked *)"
                )
            )
        for i, out in enumerate(frf.outputs):
            for j, inp in enumerate(frf.inputs):
                h = frf.H[:, i, j]
                listed = []
                for p in find_peaks(f, h):
                    on_unsettled = _on_lines(f, unsettled, p.frequency_hz)
                    if on_unsettled and not args.unsettled:
                        continue
                    listed.append(
                        f"{p.frequency_hz:.2f} ({p.magnitude_db:.1f}){'*' if on_unsettled else ''}"
                    )
                print(f"{name:{width}s} {out:12s} {inp:9s} {', '.join(listed) or '-'}")
                label = f"{name} {out}/{inp}" + (
                    "" if item.state == "finished" else f" ({item.state}: {f.size} lines)"
                )
                curves.append(
                    Curve(
                        f,
                        h,
                        label,
                        "-" if item.state == "finished" else ".-",
                        unsettled if unsettled.any() else None,
                        None if item.coherence is None else item.coherence[:, i, j],
                    )
                )
    for note in notes:
        print(note)
    if args.rerun is not None:
        _animate_shapes(args, files[0], groups)
    if kept is not None:
        print(f"{kept} exists and is left as it is (--force redraws it, --png draws elsewhere)")
    if png is None:
        return 0
    outs = sorted({o for g in groups.values() for o in g.frf.outputs})
    ins = sorted({i for g in groups.values() for i in g.frf.inputs})
    first = next(iter(groups.values())).frf
    try:
        bode_figure(
            png,
            curves,
            title=f"{', '.join(f.name for f in files)}: {', '.join(outs)} per {', '.join(ins)}",
            ylabel=first.quantity,
        )
    except OSError as err:
        raise UsageError(f"--png {png}: cannot write it ({err.strerror or err})") from None
    print(f"wrote {png}")
    return 0


def _animate_shapes(args, file: Path, groups: dict) -> None:
    """`rig show --rerun`: the file's FRFs, and its operating deflection shapes (``--ods``) and
    identified modes (``--modes F_MIN F_MAX``) as the twin's bodies moving, one cycle of each
    in turn on the timeline ``time`` (one second a shape), with the shape's name logged."""
    import rerun as rr

    from .identification import identify_modes
    from .io.viewer import close_recording, log_frf, log_model, open_recording
    from .shapes import file_shapes, joint_motion, shape_frames, shape_stills

    name, item = next(iter(groups.items()))
    parameters = (item.provenance or {}).get("parameters", {})
    if not parameters.get("config") or parameters.get("command") not in ("run", "linear"):
        raise UsageError(
            f"--rerun animates a rig run or rig linear file (its model); {file} says no configuration"
        )
    translational = [o for o in item.frf.outputs if o.rpartition(":")[2] in ("x", "y", "z")]
    frf = item.frf.select(translational, item.frf.inputs[:1])
    options = {k: v for k, v in parameters.get("options", {}).items() if v is not None}
    if "friction" in options:
        options["friction"] = False
    model = _build(parameters["config"], options)
    modes = identify_modes(frf, *args.modes).modes if args.modes else []
    shapes = file_shapes(frf, args.ods or [], modes)
    if not shapes:
        raise UsageError(
            "--rerun with rig show animates shapes: give --ods F ... or --modes F_MIN F_MAX"
        )
    rec = open_recording(args.rerun)
    frames, times = [], []
    for k, (label, response) in enumerate(shapes):
        q = shape_frames(model, joint_motion(model, frf.outputs, response))
        frames.append(q)
        times.append(k + np.arange(q.shape[0]) / q.shape[0])
        rec.set_time("time", duration=float(k))
        rec.log("shapes/name", rr.TextLog(label))
        print(f"  {k + 1}. {label}: t = {k}-{k + 1} s")
    log_model(rec, model, np.vstack(frames), np.concatenate(times))
    for group, stored in groups.items():
        log_frf(rec, group, stored.frf)
    close_recording(rec)
    print(f"wrote {args.rerun}")
    still = args.rerun.with_name(f"{args.rerun.stem}_shapes.png")
    if still.exists() and not args.force:
        print(f"{still} exists and is left as it is (--force redraws it)")
    else:
        shape_stills(still, frf.outputs, shapes)
        print(f"wrote {still} (a still of each shape)")


def cmd_export(args) -> int:
    from .io.uff import export_uff

    _check_writable(args.uff, "--uff")
    if args.uff.exists() and not args.force:
        raise UsageError(f"--uff {args.uff} exists; --force overwrites it")
    n = export_uff(args.file, args.uff)
    print(f"wrote {args.uff}: {n} UFF records (units, geometry, FRFs and their coherence)")
    return 0


def cmd_import(args) -> int:
    """A UFF58 file's FRFs (a real rig's, or another tool's) as an FRF file of this project:
    nodes named by `rig.io.uff.UFF_NODES` where they match, the coherence records kept."""
    import hashlib

    from .io.store import StoredFRF, provenance
    from .io.uff import UFF_NODES

    _check_out(args)
    nodes = {n: p for p, n in UFF_NODES.items()}
    frfs = fbs.read_uff(args.file, nodes=nodes)
    coherence = fbs.read_uff_coherence(args.file, frfs, nodes=nodes)
    about = {
        "command": "import",
        "file": str(args.file),
        "sha256": hashlib.sha256(args.file.read_bytes()).hexdigest(),
    }
    groups = {
        name: StoredFRF(
            frf,
            coherence[name],
            provenance({**about, "group": name}),
            estimator=f"imported from UFF58 ({args.file.name})",
        )
        for name, frf in frfs.items()
    }
    _substructuring_out(args, groups)
    for name, frf in frfs.items():
        print(f"  {name}: {frf}")
    return 0


def cmd_modes(args) -> int:
    """Modes of an FRF file's group (LSCF poles, LSFD shapes; `rig.identification`), printed
    and written as JSON, with the stability diagram, and MAC against the twin's modes."""
    from .identification import identify_modes, mac, stability_figure, twin_modes
    from .io.store import read_frfs

    groups = read_frfs(args.file)
    names = [n for n in groups if not n.endswith("_H2")] if args.group is None else [args.group]
    if args.group is not None and args.group not in groups:
        raise UsageError(f"{args.file} has no group {args.group!r}; it has {', '.join(groups)}")
    if len(names) != 1:
        raise UsageError(f"{args.file} holds {', '.join(names)}; name one with --group")
    item = groups[names[0]]
    frf = item.frf
    f_min = frf.frequency_hz[0] if args.f_min is None else args.f_min
    f_max = frf.frequency_hz[-1] if args.f_max is None else args.f_max
    for name, value in (("--f-min", f_min), ("--f-max", f_max)):
        if not math.isfinite(value):
            raise UsageError(f"{name} must be a finite number of hertz; got {value}")
    fit = identify_modes(frf, float(f_min), float(f_max), max_order=args.max_order)
    twin = []
    parameters = (item.provenance or {}).get("parameters", {})
    if (
        not args.no_mac
        and parameters.get("config")
        and parameters.get("command") in ("run", "linear")
    ):
        options = {k: v for k, v in parameters.get("options", {}).items() if v is not None}
        if "friction" in options:
            options["friction"] = False
        twin_model = _build(parameters["config"], options)
        twin = twin_modes(
            twin_model,
            list(frf.outputs),
            fit.band_hz[0] * 0.8,
            fit.band_hz[1] * 1.2,
            driven=parameters.get("drive") == "shaker",
        )
    rows = []
    print(
        f"{'mode':>4s} {'frequency (Hz)':>15s} {'damping (%)':>12s} {'orders':>7s}  twin (Hz, MAC)"
    )
    for k, q in enumerate(fit.modes):
        shape = np.array([q.shape[o] for o in frf.outputs])
        # The twin's mode it is: the nearest in frequency (within 5 %); MAC then says whether
        # the shapes agree (with few outputs, unrelated modes can share a high MAC).
        near = [t for t in twin if abs(t[0] / q.frequency_hz - 1) <= 0.05]
        best = min(near, key=lambda t: abs(t[0] - q.frequency_hz), default=None)
        pairing = (
            {
                "twin_frequency_hz": best[0],
                "twin_damping_ratio": best[1],
                "mac": mac(shape, best[2]),
            }
            if best is not None
            else {}
        )
        rows.append({**q.as_dict(), **pairing})
        shown = f"{best[0]:.2f}, {mac(shape, best[2]):.3f}" if best is not None else "-"
        print(
            f"{k + 1:4d} {q.frequency_hz:15.3f} {100 * q.damping_ratio:12.2f} {q.stable_orders:7d}  {shown}"
        )
    if not fit.modes:
        print(f"no stable mode in {fit.band_hz[0]:g}-{fit.band_hz[1]:g} Hz")
    summary = {
        "file": str(args.file),
        "group": names[0],
        "band_hz": list(fit.band_hz),
        "input": fit.input,
        "outputs": list(fit.outputs),
        "method": "LSCF poles (sdypy-EMA), stable-pole clusters, LSFD residues",
        "modes": rows,
        "twin_modes": [{"frequency_hz": f, "damping_ratio": z} for f, z, _ in twin],
    }
    for path, what in ((args.json, "--json"), (None if args.no_png else args.png, "--png")):
        if path is not None and path.exists() and not args.force:
            raise UsageError(f"{what} {path} exists; --force overwrites it")
    if args.json is not None:
        _check_writable(args.json, "--json")
        args.json.write_text(json.dumps(summary, indent=1) + "\n")
        print(f"wrote {args.json}")
    png = None if args.no_png else args.png or args.file.with_name(f"{args.file.stem}_modes.png")
    if png is not None and png.exists() and not args.force and args.png is None:
        print(f"{png} exists and is left as it is (--force redraws it)")
        png = None
    if png is not None:
        _check_writable(png, "--png")
        stability_figure(png, fit, frf, f"{args.file.name}: stability diagram, {names[0]}")
        print(f"wrote {png}")
    return 0


def _substructure(path: Path, group: str | None, interface: list[str], what: str):
    """The FRF of one file's group on the interface DOFs (outputs and inputs), and the group
    named: the only one (an H2 estimate beside its H1 aside) unless ``group`` names it."""
    import hashlib

    from .io.store import read_frfs

    groups = read_frfs(path)
    names = [n for n in groups if not n.endswith("_H2")] if group is None else [group]
    if group is not None and group not in groups:
        raise UsageError(f"{what} {path} has no group {group!r}; it has {', '.join(groups)}")
    if len(names) != 1:
        raise UsageError(
            f"{what} {path} holds {len(names)} FRFs ({', '.join(names)}); name one with "
            f"--{what.split()[0]}-group"
        )
    name = names[0]
    frf = groups[name].frf
    missing = [d for d in interface if d not in frf.outputs or d not in frf.inputs]
    if missing:
        raise UsageError(
            f"{what} {path}: the interface DOF {missing[0]} is not both an output and an input of "
            f"{name} (outputs {', '.join(frf.outputs)}; inputs {', '.join(frf.inputs)})"
        )
    about = {
        "file": str(path),
        "group": name,
        "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
    }
    return frf.select(interface, interface), about


def _substructuring_out(args, groups: dict) -> None:
    from .io.store import write_frfs

    write_frfs(args.out, groups)
    print(f"wrote {args.out}")


def _check_out(args) -> None:
    _check_writable(args.out, "--out")
    if args.out.exists() and not args.force:
        raise UsageError(f"--out {args.out} exists; --force overwrites it")


def cmd_decouple(args) -> int:
    """The other subsystem of an assembly from the assembled and the known subsystem's files,
    on the interface DOFs (`fbs.decouple`)."""
    from .io.store import StoredFRF, provenance

    _check_out(args)
    interface = list(dict.fromkeys(args.interface))
    assembled, a_about = _substructure(
        args.assembled, args.assembled_group, interface, "assembled file"
    )
    known, k_about = _substructure(args.known, args.known_group, interface, "known file")
    known = known.to(assembled.quantity)  # a factor of j omega: the same subsystem
    other = fbs.decouple(assembled, known, interface=interface, method=args.method)
    parameters = {
        "command": "decouple",
        "assembled": a_about,
        "known": k_about,
        "interface": interface,
        "method": args.method,
    }
    estimator = (
        f"decoupled (fbs.decouple, {args.method}) from {a_about['group']} and {k_about['group']}"
    )
    _substructuring_out(
        args,
        {"decoupled": StoredFRF(other, provenance=provenance(parameters), estimator=estimator)},
    )
    return 0


def cmd_couple(args) -> int:
    """The assembly of two or more subsystems' files coupled at the interface DOFs
    (`fbs.couple`)."""
    from .io.store import StoredFRF, provenance

    _check_out(args)
    interface = list(dict.fromkeys(args.interface))
    parts = [_substructure(f, None, interface, f"file {k + 1}") for k, f in enumerate(args.files)]
    quantity = parts[0][0].quantity
    coupled = fbs.couple(*(frf.to(quantity) for frf, _ in parts), interface=interface)
    parameters = {
        "command": "couple",
        "subsystems": [about for _, about in parts],
        "interface": interface,
    }
    estimator = "coupled (fbs.couple, LM-FBS) from " + ", ".join(a["group"] for _, a in parts)
    _substructuring_out(
        args,
        {"coupled": StoredFRF(coupled, provenance=provenance(parameters), estimator=estimator)},
    )
    return 0


def cmd_sweep(args) -> int:
    from .sweep import SweepSpec, accuracy_line, check_reachable, run_sweep

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    spec = SweepSpec.from_toml(args.spec)
    check_reachable(args.executor, args.address)
    if args.out.exists() and not args.out.is_dir():
        raise UsageError(f"--out {args.out} is a file; a sweep writes a folder")
    started = (
        (args.out / "index.json").exists() or any((args.out / "jobs").glob("*"))
        if args.out.is_dir()
        else False
    )
    if started and not (args.resume or args.force):
        raise UsageError(
            f"--out {args.out} holds a sweep; --resume continues it, --force starts it again"
        )
    if args.resume and not started:
        raise UsageError(
            f"--resume: {args.out} holds no sweep, so there is nothing to continue; run the sweep without --resume"
        )
    if args.force and args.out.is_dir():
        import shutil

        shutil.rmtree(args.out / "jobs", ignore_errors=True)
        shutil.rmtree(args.out / "figures", ignore_errors=True)
        (args.out / "index.json").unlink(missing_ok=True)
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise UsageError(f"--out {args.out}: cannot create it ({err.strerror or err})") from None
    if not os.access(args.out, os.W_OK):
        raise UsageError(f"--out {args.out}: not writable")
    index = run_sweep(
        spec,
        args.out,
        executor=args.executor,
        workers=args.workers,
        address=args.address,
        resume=args.resume,
    )
    failed = [j["index"] for j in index["jobs"] if j.get("status") == "failed"]
    print(
        f"wrote {args.out}: {index['n_jobs']} jobs, {len(failed)} failed"
        + (f" ({failed})" if failed else "")
    )
    print(accuracy_line(index["accuracy"]))
    return 1 if failed else 0


def _interrupted_hint(args, argv) -> str:
    """What an interrupted command kept, and the command that goes on from there."""
    if args.command == "run" and args.excitation == "stepped-sine":
        from .io.store import stored_state

        try:
            state = stored_state(args.out, args.config)
        except RigError:
            state = None
        if state is not None and state.kind == "unfinished" and state.done:
            return f"{state.done} of {state.total} lines are kept in {args.out}; continue with: {_resume_command(argv)}"
        return "no line had finished, so nothing was kept; run the command again"
    if args.command == "sweep":
        return f"the finished jobs are kept in {args.out}; continue with: {_resume_command(argv)}"
    return "nothing was written; run the command again"


def _one_line_warning(message, category, filename, lineno, line=None) -> str:
    return f"rig: warning: {message}\n"


def _parser() -> argparse.ArgumentParser:
    from .model.fixtures import SHAKER_FORCE_RATING_N, SHAKER_STROKE_PEAK_M, WIRE_PRETENSION_N

    parser = argparse.ArgumentParser(prog="rig", description="Virtual shaker test rig.")
    parser.add_argument("--version", action="version", version=f"rig {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("configs", help="list configurations and their options")

    def common(p):
        p.add_argument("config")
        p.add_argument(
            "--responses",
            choices=("vertical", "arms"),
            default="vertical",
            help="what is recorded: the hub, unsprung and sprung mass vertical (default), or those "
            "and the arm accelerometer points' x and z (seed Figs 87-92; for rig modes' shapes)",
        )
        p.add_argument(
            "--option",
            action="append",
            metavar="K=V",
            help="configuration option, repeatable (rig configs lists them)",
        )
        p.add_argument(
            "--f-min", type=float, default=1.0, help="lowest line, Hz (default %(default)s)"
        )
        p.add_argument(
            "--f-max",
            type=float,
            default=70.0,
            help="highest line, Hz (default %(default)s: a peak near the top of the band needs its valley "
            "above it to count, and the car's dominant one is near 45 Hz)",
        )
        p.add_argument(
            "--df",
            type=float,
            default=0.1,
            help="line spacing, Hz (default %(default)s); a sweep lasts and a random frame is 1/df s",
        )
        p.add_argument(
            "--quantity",
            choices=QUANTITIES,
            default="accelerance",
            help="FRF stored (default %(default)s)",
        )
        p.add_argument("--out", type=Path, required=True, help="the FRF file to write (HDF5)")
        p.add_argument("--force", action="store_true", help="overwrite --out if it exists")
        p.add_argument(
            "--rerun", type=Path, metavar="FILE.rrd", help="save a rerun recording (model and FRF)"
        )
        p.add_argument("--spawn", action="store_true", help="open the rerun viewer")

    common(sub.add_parser("linear", help="linearised FRF of a friction-free configuration"))
    run = sub.add_parser("run", help="time-domain shaker test")
    common(run)
    run.add_argument(
        "--excitation", choices=("stepped-sine", "sweep", "multisine", "random"), required=True
    )
    run.add_argument(
        "--level",
        type=float,
        default=0.1,
        help="the force, N: a stepped sine's load-cell force amplitude on every line (its coil drive corrected "
        "until the load cell reads it; the coil's own with --open-loop), the shaker coil's force amplitude "
        "(sweep) or RMS (multisine, random), the ideal hub actuator's without a shaker; default %(default)s. "
        "The bearing friction is on unless --option "
        f"friction=false. The hardware's limits, checked before the test runs: the coil's {SHAKER_FORCE_RATING_N:.0f} N "
        f"rating (the drive's peak; a force-controlled stepped sine's predicted drive), the armature's +/-{1e3 * SHAKER_STROKE_PEAK_M:.1f} mm stroke and the wire's "
        f"pretension, which a wire drive must stay below or the wire goes slack ({WIRE_PRETENSION_N:g} N on the assembled "
        "car and on the suspension on its spring; the load it carries, about 14 N, on the tire alone and the "
        "overhead wire)",
    )
    run.add_argument(
        "--noise",
        choices=("none", "datasheet"),
        default="none",
        help="sensor noise added to what the analyser reads: none, or the seed's transducers' "
        "datasheet floors (load cell 0.001 lbf, accelerometers; seeded by --seed), as the "
        "studies add it (default %(default)s)",
    )
    run.add_argument(
        "--open-loop",
        action="store_true",
        help="stepped sine: drive the coil at --level on every line, whatever force the load cell reads",
    )
    run.add_argument(
        "--averages",
        type=int,
        default=8,
        help="random: number of burst frames averaged (default %(default)s)",
    )
    run.add_argument(
        "--tail-s",
        type=float,
        default=3.0,
        help="sweep: silence after it for the response to die out, s (default %(default)s)",
    )
    run.add_argument(
        "--seed",
        type=int,
        default=0,
        help="seed of the burst signal (random) and of the sensor noise (--noise datasheet); "
        "default %(default)s",
    )
    run.add_argument(
        "--resume",
        action="store_true",
        help="continue the interrupted stepped sine in --out (the same test: what differs is named), "
        "or say that the same test is finished there",
    )
    show = sub.add_parser(
        "show",
        help="table of peaks and a Bode PNG of an FRF file (an unfinished one's finished lines too)",
    )
    show.add_argument(
        "file",
        type=Path,
        nargs="+",
        help="one FRF file, or several drawn over each other (groups named FILE/GROUP; the figure "
        "FIRST_overlay.png unless --png)",
    )
    show.add_argument(
        "--png",
        type=Path,
        help="the figure to write (default: FILE with .png, beside it; a sweep job's in "
        "the sweep's figures/)",
    )
    show.add_argument("--no-png", action="store_true", help="print the table only")
    show.add_argument("--force", action="store_true", help="overwrite the figure if it exists")
    show.add_argument(
        "--rerun",
        type=Path,
        metavar="FILE.rrd",
        help="a rerun recording of the FRFs and the corner moving in each shape asked for "
        "(--ods, --modes), one cycle each, driven by the measured responses at the file's points",
    )
    show.add_argument(
        "--ods",
        type=float,
        nargs="+",
        metavar="F",
        help="operating deflection shapes at these frequencies (Hz)",
    )
    show.add_argument(
        "--modes",
        type=float,
        nargs=2,
        metavar=("F_MIN", "F_MAX"),
        help="also animate the modes identified in this band (rig modes)",
    )
    show.add_argument(
        "--unsettled",
        action="store_true",
        help="also list peaks that rest on lines which did not settle (marked *; they are drawn with x either way)",
    )
    export = sub.add_parser("export", help="write an FRF file as UFF dataset 58")
    export.add_argument("file", type=Path)
    export.add_argument("--uff", type=Path, required=True)
    export.add_argument("--force", action="store_true", help="overwrite --uff if it exists")
    modes = sub.add_parser(
        "modes",
        help="modes of an FRF file (LSCF stability diagram, LSFD shapes; MAC against the twin)",
    )
    modes.add_argument("file", type=Path)
    modes.add_argument("--group", help="the file's group, if it holds several")
    modes.add_argument(
        "--f-min", type=float, help="lowest line of the fit, Hz (default the file's)"
    )
    modes.add_argument(
        "--f-max", type=float, help="highest line of the fit, Hz (default the file's)"
    )
    modes.add_argument(
        "--max-order", type=int, default=30, help="highest LSCF model order (default %(default)s)"
    )
    modes.add_argument("--json", type=Path, help="write the modes as JSON")
    modes.add_argument("--png", type=Path, help="the stability diagram (default FILE_modes.png)")
    modes.add_argument("--no-png", action="store_true", help="draw no stability diagram")
    modes.add_argument(
        "--no-mac", action="store_true", help="skip the twin's modes (no model is built)"
    )
    modes.add_argument("--force", action="store_true", help="overwrite --json and the figure")
    imp = sub.add_parser(
        "import", help="a UFF58 file's FRFs (and coherence) as an FRF file (fbs.read_uff)"
    )
    imp.add_argument("file", type=Path, help="the UFF file (ASCII or binary 58)")
    imp.add_argument("--out", type=Path, required=True, help="the FRF file to write (HDF5)")
    imp.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    interface_help = (
        "the interface DOFs (labels such as hub:z; default %(default)s): each file's FRF is taken "
        "on them, as outputs and inputs"
    )
    decouple = sub.add_parser(
        "decouple",
        help="the other subsystem from the assembled and a known subsystem's FRF files (fbs.decouple)",
    )
    decouple.add_argument(
        "assembled", type=Path, help="the assembly's FRF file (rig run, rig linear)"
    )
    decouple.add_argument("known", type=Path, help="the known subsystem's FRF file")
    decouple.add_argument("--interface", nargs="+", default=["hub:z"], help=interface_help)
    decouple.add_argument(
        "--method",
        choices=[m for m in fbs.METHODS if m != "inverse"],
        default="dual",
        help="decoupling (default %(default)s; inverse coupling needs internal DOFs of the known "
        "subsystem, which the files' interface-only FRFs do not carry: fbs.decouple does it)",
    )
    decouple.add_argument(
        "--assembled-group", help="the assembled file's group, if it holds several"
    )
    decouple.add_argument("--known-group", help="the known file's group, if it holds several")
    decouple.add_argument("--out", type=Path, required=True, help="the FRF file to write (HDF5)")
    decouple.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    couple = sub.add_parser(
        "couple", help="the assembly of two or more subsystems' FRF files (fbs.couple, LM-FBS)"
    )
    couple.add_argument("files", type=Path, nargs="+", help="the subsystems' FRF files")
    couple.add_argument("--interface", nargs="+", default=["hub:z"], help=interface_help)
    couple.add_argument("--out", type=Path, required=True, help="the FRF file to write (HDF5)")
    couple.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    sweep = sub.add_parser(
        "sweep", help="tire design sweep: many variants, predicted by FBS recoupling"
    )
    sweep.add_argument(
        "spec", type=Path, help="TOML specification (see rig.sweep.SweepSpec.from_toml)"
    )
    sweep.add_argument("--out", type=Path, required=True)
    sweep.add_argument(
        "--executor",
        choices=("local", "dask", "ray"),
        default="local",
        help="local process pool, Dask or Ray",
    )
    sweep.add_argument(
        "--address", help="Dask scheduler or Ray cluster address (default: a local cluster)"
    )
    sweep.add_argument("--workers", type=int, help="workers (default: all cores)")
    sweep.add_argument(
        "--resume",
        action="store_true",
        help="continue the sweep in --out: its finished jobs are kept (refused if the spec, the model files "
        "or the calibration changed, naming what)",
    )
    sweep.add_argument(
        "--force", action="store_true", help="start again, discarding the jobs already in --out"
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exit_:
        return int(exit_.code or 0)
    commands = {
        "configs": cmd_configs,
        "linear": cmd_linear,
        "run": lambda a: cmd_run(a, argv),
        "show": cmd_show,
        "export": cmd_export,
        "decouple": cmd_decouple,
        "import": cmd_import,
        "modes": cmd_modes,
        "couple": cmd_couple,
        "sweep": cmd_sweep,
    }
    previous = terminate_as_interrupt()
    formatwarning = warnings.formatwarning
    warnings.formatwarning = _one_line_warning  # warnings read as the CLI's own lines, not source

    def interrupted(interrupt: KeyboardInterrupt) -> int:
        print(f"rig: interrupted; {_interrupted_hint(args, argv)}", file=sys.stderr)
        return exit_status(interrupt)

    try:
        return commands[args.command](args)
    except (UsageError, RigError, fbs.FBSError) as err:
        if signal_received() is not None:
            return interrupted(signal_received())
        print(f"rig: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as interrupt:
        return interrupted(interrupt)
    except Exception:
        # An interrupt a C extension swallowed into an error of its own (`rig.interrupts`).
        if signal_received() is None:
            raise
        return interrupted(signal_received())
    finally:
        warnings.formatwarning = formatwarning
        restore(previous)


if __name__ == "__main__":
    sys.exit(main())

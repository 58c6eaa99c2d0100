"""The command line every study shares: ``--out DIR`` (default ``results/<name>`` under the
working directory), ``--rerun FILE.rrd``, ``--df``, and its last step (report, time, summary)."""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path

from .report import REPORT_HEADER, write_report

__all__ = [
    "default_out_dir",
    "study_parser",
    "parse_study",
    "parse_time_domain_study",
    "finish_study",
    "run_study",
]


def default_out_dir(name: str) -> Path:
    """``results/<name>`` under the working directory (the repository root for ``make run``)."""
    return Path.cwd() / "results" / name


def study_parser(doc: str, name: str, *, df_hz: float | None = 0.05) -> argparse.ArgumentParser:
    """The options every study takes: ``--out DIR`` (default results/NAME/), ``--rerun
    FILE.rrd`` and, with a frequency axis, ``--df`` (default ``df_hz``)."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument(
        "--out",
        type=Path,
        default=default_out_dir(name),
        help=f"output folder (default results/{name})",
    )
    parser.add_argument("--rerun", type=Path, help="save the FRFs as a rerun recording")
    if df_hz is not None:
        parser.add_argument(
            "--df", type=float, default=df_hz, help="frequency step, Hz (default %(default)s)"
        )
    return parser


def parse_study(
    parser: argparse.ArgumentParser, argv=None, *, positive: Sequence[str] = ()
) -> argparse.Namespace:
    """Parse, refuse a ``--df`` that is not a positive finite number (and the other ``positive``
    options; one left unset, None, takes its default later) by name, and ``--rerun`` without
    the rerun SDK (the viewer extra), before any work; create ``--out``."""
    args = parser.parse_args(argv)
    if getattr(args, "rerun", None) is not None:
        import importlib.util

        if importlib.util.find_spec("rerun") is None:
            parser.error(
                "--rerun needs the rerun SDK (the viewer extra: pip install 'virtual-shaker-rig[viewer]')"
            )
    for name in list(dict.fromkeys((["df"] if hasattr(args, "df") else []) + list(positive))):
        value = getattr(args, name)
        if value is not None and not (math.isfinite(value) and value > 0):
            parser.error(
                f"--{name.replace('_', '-')} must be a positive finite number, got {value}"
            )
    args.out.mkdir(parents=True, exist_ok=True)
    return args


def parse_time_domain_study(
    doc: str, name: str, argv=None, *, duration_help: str
) -> argparse.Namespace:
    """`study_parser` and `parse_study` for a study of time-domain tests: ``--duration S`` (each
    test's length, default the seed's 360 s) and ``--segment S`` (Welch segment, default 40 s),
    the segment at most half the duration."""
    parser = study_parser(doc, name, df_hz=None)
    parser.add_argument(
        "--duration",
        type=float,
        default=360.0,
        help=f"{duration_help}, s (default: the seed's 360)",
    )
    parser.add_argument(
        "--segment",
        type=float,
        default=40.0,
        help="Welch segment, s: the FRFs' resolution is 1/segment Hz",
    )
    args = parse_study(parser, argv, positive=["duration", "segment"])
    if args.segment > args.duration / 2:
        parser.error(f"--segment {args.segment} s needs a --duration of at least twice that")
    return args


def finish_study(
    out_dir: Path,
    title: str,
    rows: Iterable[Sequence],
    *,
    notes: str = "",
    wall_s: float,
    echo: dict | None = None,
    header: Sequence[str] = REPORT_HEADER,
) -> int:
    """A study's last step: write its ``report.md`` (`write_report`, columns ``header``), say how
    long it took and where it wrote, print ``echo`` (say, its summary) as JSON, and return the
    exit status 0."""
    write_report(out_dir, title, rows, notes, header)
    print(f"done in {wall_s:.0f} s; wrote {out_dir}")
    if echo is not None:
        print(json.dumps(echo, indent=2, default=float))
    return 0


def run_study(main, argv=None) -> int:
    """Run a study's ``main`` as a command: Ctrl-C or SIGTERM (a batch system's stop) ends it
    with one line, exit 130 or 143, and an error of the rig or of `fbs` (an invalid test, a peak too
    narrow for the frequency step, ...) with one line naming it, exit 2, instead of a traceback."""
    import sys

    import fbs

    from ..errors import RigError
    from ..interrupts import exit_status, restore, signal_received, terminate_as_interrupt

    def interrupted(interrupt: KeyboardInterrupt) -> int:
        print(
            "interrupted: the study did not finish; what is in its output folder is from an earlier run, or only partly "
            "from this one (each file is written whole); run it again",
            file=sys.stderr,
        )
        return exit_status(interrupt)

    previous = terminate_as_interrupt()
    try:
        return main() if argv is None else main(argv)
    except (RigError, fbs.FBSError) as err:
        if signal_received() is not None:
            return interrupted(signal_received())
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as interrupt:
        return interrupted(interrupt)
    except Exception:
        # An interrupt a C extension swallowed into an error of its own (`rig.interrupts`).
        if signal_received() is None:
            raise
        return interrupted(signal_received())
    finally:
        restore(previous)

"""Gather every study's seed-against-virtual table into one page, ``results/RESULTS.md``.

The page opens with the headline findings, a table generated here from the studies'
``summary.json`` (the key of each value is shown) against the seed's measured values
(`rig.seed`). Each study also writes a ``report.md`` whose table it generates from its own
results; this script copies those tables, in the order of ``experiments/README.md`` (the seed's
studies first), with when and at which commit each was measured (the provenance of its
``frfs.h5``, where it has one). It types no number itself.

    python experiments/collect_results.py [--run KIND ...] [--results DIR] [--out FILE]

``--run seed`` (or investigations, design) first runs that kind's studies, one after another,
into ``--results``; the calibration is not run this way (it rewrites models/calibration.json).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import h5py

from rig import seed

#: The studies by kind, in reading order (experiments/README.md).
KINDS = {
    "seed": (
        "tire_known",
        "suspension_known",
        "rig_validation",
        "preload",
        "small_scale_simulation",
        "analytical",
        "rigid_ring",
        "full_scale_rig",
    ),
    "calibration": ("calibrate",),
    "investigations": (
        "friction_check",
        "visibility",
        "steer_spin",
        "plate_dofs",
        "bracket_axis",
        "hub_resonator",
        "tire_stiffer_in_car",
        "dissipation",
        "arm_stiffness",
        "arm_feasibility",
    ),
    "design": ("tire_design_study",),
}


#: The headline findings: (what, seed value(s), study, summary key).
HEADLINES = (
    (
        "tire alone, stock (Hz)",
        seed.TIRE_ALONE_HZ["stock"],
        "suspension_known",
        "tire_alone_peak_hz",
    ),
    ("tire alone, soft (Hz)", seed.TIRE_ALONE_HZ["soft"], "tire_known", "soft_tire_alone_peak_hz"),
    (
        "assembled car, first vertical mode (Hz)",
        seed.FIRST_VERTICAL_HZ,
        "rig_validation",
        "first_vertical_peak_hz",
    ),
    (
        "assembled car, control-arm peaks 10-20 Hz (Hz)",
        seed.ARM_PEAKS_HZ,
        "rig_validation",
        "arm_peaks_hz",
    ),
    (
        "suspension alone on the stinger (Hz)",
        seed.SUSPENSION_ALONE_PEAKS_HZ,
        "rig_validation",
        "suspension_alone_peaks_hz",
    ),
    (
        "decoupled tire, suspension known, stinger (Hz)",
        seed.DECOUPLED_TIRE_HZ,
        "suspension_known",
        "decoupled_tire_peak_hz_stock",
    ),
    (
        "full scale: loaded tire by decoupling (Hz)",
        seed.LOADED_TIRE_HZ,
        "rigid_ring",
        "loaded_tire_peak_hz",
    ),
    (
        "full scale: residual stiffness, car over tire alone (%)",
        seed.RESIDUAL_STIFFNESS_SHIFT_PCT,
        "rigid_ring",
        "residual_stiffness_shift_pct",
    ),
    (
        "full scale: CenTiRe frame as built, modes below 100 Hz (Hz)",
        "-".join(f"{x:g}" for x in seed.AS_BUILT_SWAY_HZ),
        "full_scale_rig",
        "frame_modes_hz.as_built",
    ),
    (
        "full scale: CenTiRe frame redesigned, modes below 100 Hz (Hz)",
        f"above {seed.REDESIGN_FIRST_MODE_ABOVE_HZ:g}",
        "full_scale_rig",
        "frame_modes_hz.redesigned",
    ),
)


def _shown(value) -> str:
    if isinstance(value, (list, tuple)):
        return ", ".join(_shown(v) for v in value)
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def headlines(results: Path) -> list[str]:
    """The headline table from the studies' summary.json files (rows whose study has not run are left out)."""
    rows = []
    for what, seed_value, study, key in HEADLINES:
        path = results / study / "summary.json"
        if not path.is_file():
            continue
        value = json.loads(path.read_text())
        for part in key.split("."):  # a dotted key reads into a nested summary
            value = value.get(part) if isinstance(value, dict) else None
        rows.append(
            f"| {what} | {_shown(seed_value)} | {_shown(value) if value is not None else 'missing'} | "
            f"`{study}/summary.json` `{key}` |"
        )
    if not rows:
        return []
    return [
        "## Headline findings",
        "",
        "| | seed | virtual rig | from |",
        "|---|---|---|---|",
        *rows,
        "",
    ]


def provenance_of(study_dir: Path) -> dict:
    """The provenance of the first FRF group in the study's ``frfs.h5`` (empty without one)."""
    path = study_dir / "frfs.h5"
    if not path.is_file():
        return {}
    try:
        with h5py.File(path, "r") as h5:
            for group in h5.values():
                return json.loads(group.attrs.get("provenance", "{}"))
    except OSError:
        return {}
    return {}


def section(study: str, study_dir: Path) -> list[str]:
    report = (study_dir / "report.md").read_text().splitlines()
    title = report[0].lstrip("# ").strip() if report and report[0].startswith("#") else study
    prov = provenance_of(study_dir)
    written = time.strftime(
        "%Y-%m-%d %H:%M UTC", time.gmtime((study_dir / "report.md").stat().st_mtime)
    )
    where = f"commit {prov['git_commit'][:10]}, " if prov.get("git_commit") else ""
    body = report[1:]
    while body and not body[0].strip():
        body = body[1:]
    return [
        f"## {study}: {title}",
        "",
        f"`results/{study}/` ({where}written {written}; numbers in `summary.json`)",
        "",
        *body,
        "",
    ]


def run(kind: str, results: Path) -> None:
    """Run every study of ``kind`` into ``results/<study>``, stopping at the first that fails."""
    here = Path(__file__).resolve().parent
    for study in KINDS[kind]:
        print(f"== {kind}/{study}", flush=True)
        done = subprocess.run(
            [sys.executable, str(here / kind / f"{study}.py"), "--out", str(results / study)]
        )
        if done.returncode != 0:
            raise SystemExit(f"{kind}/{study}.py failed with exit status {done.returncode}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    runnable = [
        k for k in KINDS if k != "calibration"
    ]  # the calibration rewrites models/calibration.json: run it by hand
    parser.add_argument(
        "--run",
        action="append",
        choices=runnable,
        default=[],
        metavar="KIND",
        help=f"run the studies of a kind first ({', '.join(runnable)}); repeatable",
    )
    parser.add_argument(
        "--results",
        type=Path,
        default=Path.cwd() / "results",
        help="the studies' output folders (default results/)",
    )
    parser.add_argument(
        "--out", type=Path, help="the page to write (default RESULTS.md in --results)"
    )
    args = parser.parse_args(argv)
    out = args.out or args.results / "RESULTS.md"
    for kind in args.run:
        run(kind, args.results)
    lines = [
        "# Results",
        "",
        "Generated by `experiments/collect_results.py`: the headline table from the studies' `summary.json`, then each study's `report.md` (which the study generates "
        "from its own results); rerun the studies and this script to refresh it.",
        "",
    ]
    lines += headlines(args.results)
    found, missing = [], []
    for kind, studies in KINDS.items():
        present = [s for s in studies if (args.results / s / "report.md").is_file()]
        missing += [s for s in studies if s not in present]
        if present:
            lines += [f"# {kind}", ""]
        for s in present:
            lines += section(s, args.results / s)
            found.append(s)
    if missing:
        lines += ["Not run yet: " + ", ".join(missing) + "."]
    if not found:
        print(
            f"no study results under {args.results}; run a study first (make run)", file=sys.stderr
        )
        return 2
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    print(
        f"wrote {out}: {len(found)} studies"
        + (f", {len(missing)} not run ({', '.join(missing)})" if missing else "")
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Running a sweep: its jobs on an executor, retried once on failure, streamed into job files and
an index that records the spec, the model's identity and every job's status and results; and a
resume that continues only the same sweep."""

from __future__ import annotations

import json
import os
import sys
from concurrent.futures import FIRST_COMPLETED, Executor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from .. import __version__
from ..calibration import Calibration
from ..errors import StoreError, SweepError
from ..io.store import mjcf_hash
from ..progress import Progress
from .accuracy import accuracy, job_results
from .executors import make_executor
from .jobs import (
    Job,
    job_parameters,
    job_path,
    read_job,
    run_job,
    split_parameters,
    suspension_for,
    write_job,
)
from .spec import SweepSpec, spec_differences

__all__ = ["run_sweep", "sweep_identity", "INDEX_FORMAT", "INDEX_VERSION"]

INDEX_FORMAT = "virtual-shaker-rig/sweep"
INDEX_VERSION = 2
#: What, beside the spec, makes two sweeps the same work, by the name a message gives.
_IDENTITY = {"mjcf_sha256": "model files", "calibration_sha256": "calibration"}


def sweep_identity(spec: SweepSpec) -> dict:
    """What a sweep's index records of the work: the whole spec, its digest, and the hashes of
    the model files and the calibration its jobs are built from."""
    return {
        "spec": spec.as_dict(),
        "spec_sha256": spec.digest,
        "mjcf_sha256": mjcf_hash(),
        "calibration_sha256": Calibration.committed().digest,
    }


def _write_json(path: Path, data: dict) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, path)


#: The result columns of a sweep's table, in order (`rig.sweep.accuracy.job_results`' keys).
TABLE_RESULTS = (
    "tire_top_peak_hz",
    "tire_top_peak_db",
    "predicted_top_peak_hz",
    "predicted_top_peak_db",
    "simulated_top_peak_hz",
    "simulated_top_peak_db",
    "peak_error_pct",
    "level_error_db",
    "frf_error",
)


def _write_index(out_dir: Path, index: dict) -> None:
    """``index.json`` and beside it ``table.csv``: a row per job, its status, parameters and
    predicted peaks (empty cells where a job has none yet), for a spreadsheet."""
    import csv
    import io

    _write_json(out_dir / "index.json", index)
    names = sorted({k for j in index["jobs"] for k in j["parameters"]})
    text = io.StringIO()
    table = csv.writer(text, lineterminator="\n")
    table.writerow(["job", "status", "validated", *names, *TABLE_RESULTS])
    for j in index["jobs"]:
        results = j.get("results") or {}
        table.writerow(
            [
                j["index"],
                j["status"],
                int(bool(j["validate"])),
                *(j["parameters"].get(n, "") for n in names),
                *("" if results.get(k) is None else repr(float(results[k])) for k in TABLE_RESULTS),
            ]
        )
    tmp = out_dir / ".table.csv.tmp"
    tmp.write_text(text.getvalue())
    os.replace(tmp, out_dir / "table.csv")


def _index(identity: dict, jobs: list[Job], status: dict, acc: dict | None = None) -> dict:
    index = {
        "format": INDEX_FORMAT,
        "version": INDEX_VERSION,
        "name": identity["spec"]["name"],
        **identity,
        "package_version": __version__,
        "n_jobs": len(jobs),
        "jobs": [
            {
                "index": j.index,
                "parameters": j.parameters,
                "validate": j.validate,
                **status.get(j.index, {"status": "pending"}),
            }
            for j in jobs
        ],
    }
    if acc is not None:
        index["accuracy"] = acc
    return index


def _stored_index(out_dir: Path) -> dict | None:
    path = out_dir / "index.json"
    if not path.exists():
        return None
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as err:
        raise SweepError(
            f"{path}: cannot be read ({err}); --force starts the sweep again"
        ) from None


def _kept_jobs(
    out_dir: Path, identity: dict, points: list[dict], stored: dict | None
) -> dict[int, dict]:
    """The finished jobs a resume keeps, each with its index entry, once it is clear that
    ``out_dir`` holds this very sweep: the index's spec and model hashes equal this one's (each
    difference named otherwise), and every job file's own point and spec digest are what this
    sweep gives it. A job file that fails its checksum is said and run again."""
    if stored is not None:
        if "spec" not in stored:
            raise SweepError(
                f"--resume: {out_dir}/index.json does not record its spec (a sweep written before resumes were "
                "checked), so it cannot be told to be the same sweep; --force starts it again"
            )
        differing = spec_differences(stored["spec"], identity["spec"])
        differing += [what for key, what in _IDENTITY.items() if stored.get(key) != identity[key]]
        if differing:
            raise SweepError(
                f"--resume: {out_dir} holds another sweep (it differs in {'; '.join(differing)}); "
                "--force starts this one afresh, or choose another --out"
            )
    extra = sorted(
        p.name
        for p in (out_dir / "jobs").glob("job_*.h5")
        if not p.stem[4:].isdigit() or int(p.stem[4:]) >= len(points)
    )
    if extra:
        raise SweepError(
            f"--resume: {out_dir}/jobs holds {', '.join(extra[:3])}{' ...' if len(extra) > 3 else ''}, beyond this "
            f"sweep's {len(points)} jobs: it is another sweep's; --force starts this one afresh"
        )
    before = {j["index"]: j for j in (stored or {}).get("jobs", [])}
    kept = {}
    for i, point in enumerate(points):
        path = job_path(out_dir, i)
        if not path.exists():
            continue
        try:
            own = job_parameters(out_dir, i)
        except StoreError as err:
            print(f"sweep: job {i} is run again: {err}", file=sys.stderr, flush=True)
            continue
        if own["spec_sha256"] != identity["spec_sha256"] or own["parameters"] != point:
            raise SweepError(
                f"--resume: {path} holds a job of another sweep (its point {own['parameters']}, this sweep's {point}); "
                "--force starts this one afresh, or choose another --out"
            )
        stale = [what for key, what in _IDENTITY.items() if own[key] != identity[key]]
        if stale:
            raise SweepError(
                f"--resume: {path} was computed with other {' and '.join(stale)}; --force starts the sweep afresh"
            )
        results = (before.get(i) or {}).get("results")
        if results is None:
            r = read_job(out_dir, i)
            results = job_results(r["frequency_hz"], r)
        kept[i] = {"status": "done", "resumed": True, "results": results}
    return kept


def run_sweep(
    spec: SweepSpec,
    out_dir: str | os.PathLike,
    *,
    executor: str | Executor = "local",
    workers: int | None = None,
    address: str | None = None,
    resume: bool = False,
    progress: bool = True,
    job_function=run_job,
) -> dict:
    """Run (or resume) a sweep; returns the final index (also in ``out_dir/index.json``).

    The index records the whole spec, its digest, the model files' and the calibration's hashes
    and, per job, its point, status and results (`rig.sweep.accuracy.job_results`), and at the
    end the sweep's `accuracy`. ``resume=True`` keeps the jobs already finished, after checking
    that ``out_dir`` holds this very sweep (`SweepError` naming each difference otherwise). A job
    that raises, or whose worker process dies (the local pool is then rebuilt), is retried once
    and then marked failed; Dask reschedules work from lost workers itself. ``job_function`` (a
    picklable ``Job -> dict``) defaults to `run_job`."""
    out_dir = Path(out_dir)
    (out_dir / "jobs").mkdir(parents=True, exist_ok=True)
    identity = sweep_identity(spec)
    f = spec.frequency_hz
    points = spec.points()
    check = spec.validated(len(points))
    keys = [
        tuple(sorted(split_parameters(p)[1].items())) for p in points
    ]  # each point's suspension
    status: dict[int, dict] = (
        _kept_jobs(out_dir, identity, points, _stored_index(out_dir)) if resume else {}
    )
    # Only the suspensions the jobs left to do need decoupling (a finished sweep resumes at once).
    suspensions = {
        key: suspension_for(f, spec.tire, spec.interface, **dict(key)).H
        for key in dict.fromkeys(k for i, k in enumerate(keys) if i not in status)
    }
    jobs = [
        Job(i, p, f, suspensions.get(key), spec.tire, i in check, spec.interface)
        for i, (p, key) in enumerate(zip(points, keys))
    ]
    todo = [j for j in jobs if j.index not in status]
    _write_index(out_dir, _index(identity, jobs, status))
    owned = isinstance(executor, str)
    if owned:
        pool, close = make_executor(executor, workers=workers, address=address)
    else:
        pool, close = executor, (lambda: None)
    done = len(jobs) - len(todo)
    bar = Progress("sweep", len(jobs), "jobs", enabled=progress, start=done)

    def submit(j):
        nonlocal pool, close
        try:
            return pool.submit(job_function, j)
        except BrokenProcessPool:  # a worker died: rebuild the local pool
            close()
            pool, close = make_executor(executor, workers=workers, address=address)
            return pool.submit(job_function, j)

    try:
        attempts = {j.index: 0 for j in todo}
        pending = {submit(j): j for j in todo}
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                j = pending.pop(fut)
                attempts[j.index] += 1
                try:
                    result = fut.result()
                    write_job(out_dir, j, result, identity["spec_sha256"])
                    status[j.index] = {
                        "status": "done",
                        "attempts": attempts[j.index],
                        "results": job_results(f, result),
                    }
                    done += 1
                except Exception as exc:  # noqa: BLE001 - a bad point must not lose the others
                    if attempts[j.index] < 2:
                        pending[submit(j)] = j
                        status[j.index] = {"status": "retrying", "error": repr(exc)[:300]}
                    else:
                        status[j.index] = {
                            "status": "failed",
                            "attempts": attempts[j.index],
                            "error": repr(exc)[:300],
                        }
                        done += 1
            _write_index(out_dir, _index(identity, jobs, status))
            bar(done)
    finally:
        bar.close()
        close()
    index = _index(identity, jobs, status)
    index["accuracy"] = accuracy(index)
    _write_index(out_dir, index)
    return index

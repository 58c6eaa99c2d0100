"""Tire design sweeps: many tire variants, each predicted on the car by FBS recoupling.

A sweep is declared in TOML (see `SweepSpec.from_toml`). Each point is an independent job: the
variant's wire-preloaded tire-alone test (linearised measured FRF), recoupled on the hub z
interface with the suspension decoupled once from the stock car (as `experiments/tire_known.py`
does), and, for the points picked for validation, the full simulated assembled car with that
tire. Jobs run on any `concurrent.futures.Executor`: a local process pool (the default) or
Dask's (`distributed.Client.get_executor`), so the same jobs give the same numbers on either.

Results stream into ``DIR/jobs/job_NNNNN.h5`` (one atomically written FRF file per job,
`rig.store` format) and ``DIR/index.json`` (every job's parameters and status, rewritten
atomically whenever jobs finish). A failing job is retried once, then recorded as failed; the others
go on. ``resume=True`` skips every job whose file reads back.
"""

from __future__ import annotations

import itertools
import json
import os
import sys
import time
import tomllib
from concurrent.futures import FIRST_COMPLETED, Executor, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import fbs

from .assembly import TIRE_SCALE_OPTIONS, build
from .linear import measured_hub_z as _vertical
from .store import StoredFRF, StoreError, provenance, read_frfs, write_frfs

__all__ = ["SweepSpec", "SweepError", "Job", "run_sweep", "suspension_for", "run_job", "EXECUTORS"]

EXECUTORS = ("local", "dask")
SAMPLINGS = ("latin_hypercube", "full_factorial")


class SweepError(ValueError):
    """A sweep specification or run that cannot be used (names the bad value)."""


@dataclass(frozen=True)
class SweepSpec:
    """What to sweep: tire-variant factors (`rig.assembly.TIRE_SCALE_OPTIONS`), how to sample
    them, the frequency axis and the share of points validated by full simulation."""

    parameters: dict  # name -> (lo, hi) for latin_hypercube, or list of levels for full_factorial
    sampling: str = "latin_hypercube"
    samples: int = 100
    seed: int = 0
    validate_fraction: float = 0.1
    f_min: float = 5.0
    f_max: float = 70.0
    df: float = 0.1
    tire: str = "stock"
    name: str = "sweep"

    def __post_init__(self):
        if self.sampling not in SAMPLINGS:
            raise SweepError(f"sampling {self.sampling!r} is not one of {', '.join(SAMPLINGS)}")
        if not self.parameters:
            raise SweepError("parameters: give at least one")
        for k, v in self.parameters.items():
            if k not in TIRE_SCALE_OPTIONS:
                raise SweepError(f"parameter {k!r} is not sweepable; valid: {', '.join(TIRE_SCALE_OPTIONS)}")
            if self.sampling == "latin_hypercube":
                if len(v) != 2 or not 0 < v[0] < v[1]:
                    raise SweepError(f"parameter {k}: latin_hypercube needs [lo, hi] with 0 < lo < hi; got {v!r}")
            elif not v or any(x <= 0 for x in v):
                raise SweepError(f"parameter {k}: full_factorial needs a list of positive levels; got {v!r}")
        if self.sampling == "latin_hypercube" and self.samples < 1:
            raise SweepError(f"samples must be >= 1; got {self.samples}")
        if not 0.0 <= self.validate_fraction <= 1.0:
            raise SweepError(f"validate_fraction must lie in [0, 1]; got {self.validate_fraction}")
        if not (0 < self.f_min < self.f_max and self.df > 0):
            raise SweepError(f"frequency: need 0 < f_min < f_max and df > 0; got {self.f_min}, {self.f_max}, {self.df}")

    @classmethod
    def from_toml(cls, path: str | os.PathLike) -> "SweepSpec":
        """Read a spec::

            name = "tire_design"
            sampling = "latin_hypercube"      # or "full_factorial"
            samples = 100                     # latin_hypercube only
            seed = 0
            validate_fraction = 0.1
            tire = "stock"
            [frequency]
            f_min = 5.0
            f_max = 70.0
            df = 0.1
            [parameters]                      # [lo, hi], or levels for full_factorial
            tire_static_scale = [0.8, 1.25]
            tire_dynamic_scale = [0.7, 1.4]
        """
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text())
        except FileNotFoundError:
            raise SweepError(f"{path}: no such file") from None
        except tomllib.TOMLDecodeError as exc:
            raise SweepError(f"{path}: not valid TOML ({exc})") from None
        freq = data.pop("frequency", {})
        params = data.pop("parameters", None)
        known = {"name", "sampling", "samples", "seed", "validate_fraction", "tire"}
        unknown = set(data) - known
        if unknown:
            raise SweepError(f"{path}: unknown key(s) {', '.join(sorted(unknown))}; valid: {', '.join(sorted(known | {'frequency', 'parameters'}))}")
        return cls(parameters=params or {}, **data, **{k: float(v) for k, v in freq.items() if k in ("f_min", "f_max", "df")})

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.arange(self.f_min, self.f_max + 0.5 * self.df, self.df)

    def points(self) -> list[dict]:
        """Every sample point (parameter name -> factor), in a fixed order."""
        names = list(self.parameters)
        if self.sampling == "full_factorial":
            return [dict(zip(names, combo)) for combo in itertools.product(*(self.parameters[n] for n in names))]
        from scipy.stats import qmc

        u = qmc.LatinHypercube(d=len(names), seed=self.seed).random(self.samples)
        lo = np.log([self.parameters[n][0] for n in names])
        hi = np.log([self.parameters[n][1] for n in names])
        return [dict(zip(names, map(float, np.exp(lo + row * (hi - lo))))) for row in u]  # log-uniform: factors

    def validated(self, n_points: int) -> set[int]:
        """Indices of the points validated by full simulation: a seeded random share."""
        k = int(round(self.validate_fraction * n_points))
        rng = np.random.default_rng(self.seed + 1)
        return set(int(i) for i in rng.choice(n_points, size=k, replace=False)) if k else set()


@dataclass(frozen=True)
class Job:
    index: int
    parameters: dict
    frequency_hz: np.ndarray
    suspension_h: np.ndarray  # hub z receptance of the decoupled suspension, (n_freq,)
    tire: str = "stock"
    validate: bool = False


def suspension_for(frequency_hz, tire: str = "stock") -> fbs.FRF:
    """The suspension, decoupled once from the simulated stock car (wire, hub z; `tire_known`)."""
    f = np.asarray(frequency_hz, float)
    A = _vertical(build("assembled", excitation="wire", tire=tire, friction=False), f)
    T = _vertical(build("tire_only", tire=tire), f)
    return fbs.decouple(A, T, interface=["hub:z"])


def run_job(job: Job) -> dict:
    """One point: the variant tire alone, recoupled with the suspension; optionally simulated."""
    t0 = time.perf_counter()
    f = job.frequency_hz
    S = fbs.FRF(f, job.suspension_h[:, None, None], ["hub:z"], ["hub:z"], "receptance")
    T = _vertical(build("tire_only", tire=job.tire, **job.parameters), f)
    tc = time.perf_counter()
    P = fbs.couple(S, T, interface=["hub:z"])
    t_couple = time.perf_counter() - tc
    t_predict = time.perf_counter() - t0
    out = {"index": job.index, "tire": T.H[:, 0, 0], "predicted": P.H[:, 0, 0], "predict_s": t_predict, "couple_s": t_couple}
    if job.validate:
        t1 = time.perf_counter()
        A = _vertical(build("assembled", excitation="wire", tire=job.tire, friction=False, **job.parameters), f)
        out["simulated"] = A.H[:, 0, 0]
        out["simulate_s"] = time.perf_counter() - t1
    return out


def _job_path(out_dir: Path, index: int) -> Path:
    return out_dir / "jobs" / f"job_{index:05d}.h5"


def _write_job(out_dir: Path, job: Job, result: dict) -> None:
    f = job.frequency_hz
    groups = {}
    for key in ("tire", "predicted", "simulated"):
        if key in result:
            frf = fbs.FRF(f, np.asarray(result[key])[:, None, None], ["hub:z"], ["hub:z"], "receptance")
            groups[key] = StoredFRF(frf, provenance=provenance({"job": job.index, "parameters": job.parameters, "frf": key,
                                                                "seconds": {k: result[k] for k in ("predict_s", "couple_s", "simulate_s") if k in result}}))
    write_frfs(_job_path(out_dir, job.index), groups)


def read_job(out_dir: str | os.PathLike, index: int) -> dict:
    """A finished job's FRFs (hub z receptances) and its recorded times."""
    groups = read_frfs(_job_path(Path(out_dir), index))
    out = {k: g.frf.H[:, 0, 0] for k, g in groups.items()}
    out["frequency_hz"] = groups["tire"].frf.frequency_hz
    out.update(groups["tire"].provenance["parameters"]["seconds"])
    return out


def _write_index(out_dir: Path, spec: SweepSpec, jobs: list[Job], status: dict) -> None:
    index = {"name": spec.name, "n_jobs": len(jobs),
             "jobs": [{"index": j.index, "parameters": j.parameters, "validate": j.validate, **status.get(j.index, {"status": "pending"})}
                      for j in jobs]}
    tmp = out_dir / ".index.json.tmp"
    tmp.write_text(json.dumps(index, indent=1) + "\n")
    os.replace(tmp, out_dir / "index.json")


def _progress(done: int, total: int, t0: float, _last=[-1]) -> None:
    """A one-line bar on stderr, redrawn when it grows (at most 30 times a run)."""
    width = 30
    k = int(width * done / max(total, 1))
    if k == _last[0] and done != total:
        return
    _last[0] = k
    rate = done / max(time.perf_counter() - t0, 1e-9)
    sys.stderr.write(f"\rsweep [{'#' * k}{'.' * (width - k)}] {done}/{total} jobs, {rate:.2f} jobs/s")
    sys.stderr.flush()
    if done == total:
        sys.stderr.write("\n")


def make_executor(kind: str = "local", *, workers: int | None = None, address: str | None = None):
    """(executor, closer): a process pool, or Dask's executor on ``address`` or a local cluster."""
    if kind == "local":
        pool = ProcessPoolExecutor(max_workers=workers or os.cpu_count())
        return pool, pool.shutdown
    if kind == "dask":
        from distributed import Client, LocalCluster

        if address:
            client = Client(address)
            return client.get_executor(), client.close
        cluster = LocalCluster(n_workers=workers or os.cpu_count(), threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)

        def close():
            client.close()
            cluster.close()

        return client.get_executor(), close
    raise SweepError(f"executor {kind!r} is not one of {', '.join(EXECUTORS)}")


def run_sweep(spec: SweepSpec, out_dir: str | os.PathLike, *, executor: str | Executor = "local", workers: int | None = None,
              address: str | None = None, resume: bool = False, progress: bool = True, job_function=run_job) -> dict:
    """Run (or resume) a sweep; returns the final index (also in ``out_dir/index.json``).

    A job that raises, or whose worker process dies (the local pool is then rebuilt), is
    retried once and then marked failed; Dask reschedules work from lost workers itself.
    ``job_function`` (a picklable ``Job -> dict``) defaults to `run_job`."""
    out_dir = Path(out_dir)
    (out_dir / "jobs").mkdir(parents=True, exist_ok=True)
    f = spec.frequency_hz
    points = spec.points()
    check = spec.validated(len(points))
    S = suspension_for(f, spec.tire).H[:, 0, 0]
    jobs = [Job(i, p, f, S, spec.tire, i in check) for i, p in enumerate(points)]
    status: dict[int, dict] = {}
    todo = []
    for j in jobs:
        if resume:
            try:
                read_frfs(_job_path(out_dir, j.index))
                status[j.index] = {"status": "done", "resumed": True}
                continue
            except StoreError:
                pass
        todo.append(j)
    _write_index(out_dir, spec, jobs, status)
    owned = isinstance(executor, str)
    if owned:
        pool, close = make_executor(executor, workers=workers, address=address)
    else:
        pool, close = executor, (lambda: None)
    t0 = time.perf_counter()
    done = len(jobs) - len(todo)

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
                    _write_job(out_dir, j, fut.result())
                    status[j.index] = {"status": "done", "attempts": attempts[j.index]}
                    done += 1
                except Exception as exc:  # noqa: BLE001 - a bad point must not lose the others
                    if attempts[j.index] < 2:
                        pending[submit(j)] = j
                        status[j.index] = {"status": "retrying", "error": repr(exc)[:300]}
                    else:
                        status[j.index] = {"status": "failed", "attempts": attempts[j.index], "error": repr(exc)[:300]}
                        done += 1
            _write_index(out_dir, spec, jobs, status)
            if progress:
                _progress(done, len(jobs), t0)
    finally:
        close()
    return json.loads((out_dir / "index.json").read_text())

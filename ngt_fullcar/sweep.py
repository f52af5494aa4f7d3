"""Many runs: worker processes on all cores, or a Dask cluster; cached and resumable.

Every run is a :class:`Task`. Its key is :func:`ngt_fullcar.simulate.settings_hash`
of (case, FDA mode, parameters, FDA, FMU file, code version), so a changed
parameter recomputes and an unchanged one is read back from the cache. Finished
runs are written to the cache as they complete (atomically, summary last), so an
interrupted sweep resumes where it stopped.

Common random numbers: the irregularity seed is part of the parameters, and every
case of one seed gets the same seed, so all cases see the same track.
"""

from __future__ import annotations

import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

from .fda import FDAParams
from .parameters import ModelParams, ParameterError
from .simulate import RunResult, normalize_case, resolve_fda, settings_hash


@dataclass(frozen=True)
class Task:
    """One run of a sweep."""

    case: str
    fda_mode: str
    params: ModelParams
    fda: FDAParams | None = None
    fmu_path: str | None = None
    keep_series: bool = False
    tag: dict = field(default_factory=dict, hash=False, compare=False)

    def resolved(self) -> "Task":
        case = normalize_case(self.case)
        mode, fda = resolve_fda(case, self.fda_mode, self.fda)
        return Task(case, mode, self.params, fda, self.fmu_path if mode == "fmu" else None,
                    self.keep_series, self.tag)

    @property
    def key(self) -> str:
        t = self.resolved()
        return settings_hash(t.case, t.fda_mode, t.params, t.fda, t.fmu_path)


def _execute(task: Task) -> RunResult:
    """Run one task (in a worker process)."""
    from .simulate import run_case
    t = task.resolved()
    return run_case(t.case, t.fda_mode, t.params, t.fda, fmu_path=t.fmu_path,
                    keep_series=t.keep_series)


class Cache:
    """Run results stored as ``root/<key>/summary.json`` (+ ``timeseries.npz``)."""

    def __init__(self, root: str | Path):
        self.root = Path(root)

    def path(self, key: str) -> Path:
        return self.root / key

    def has(self, task: Task) -> bool:
        p = self.path(task.key)
        if not (p / "summary.json").exists():
            return False
        return not task.keep_series or (p / "timeseries.npz").exists()

    def load(self, task: Task) -> RunResult:
        return RunResult.load(self.path(task.key))

    def store(self, task: Task, result: RunResult) -> None:
        result.save(self.path(task.key), plots=False)


def default_jobs() -> int:
    return max(1, os.cpu_count() or 1)


def run_tasks(tasks: list[Task], cache: Cache, jobs: int | None = None,
              scheduler: str | None = None, progress: bool = True,
              max_new: int | None = None) -> list[RunResult]:
    """Run ``tasks`` (cached ones are read back), in parallel; results in task order.

    Parameters
    ----------
    tasks : list of Task
    cache : Cache
    jobs : int, optional
        Worker processes (default: all cores); 1 runs in this process.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``), or a
        ``dask.distributed.Client``-compatible object; needs the ``dask`` extra.
    progress : bool
        Show a progress bar over runs.
    max_new : int, optional
        Stop after this many new runs (used to test interruption and resume).

    Returns
    -------
    list of RunResult, one per task (None for tasks not run because of ``max_new``).
    """
    jobs = jobs or default_jobs()
    if jobs < 1:
        raise ParameterError(f"jobs = {jobs} is not allowed: must be >= 1")
    keys = [t.key for t in tasks]
    todo: dict[str, Task] = {}
    for t, k in zip(tasks, keys):
        if not cache.has(t) and k not in todo:
            todo[k] = t
    todo_items = list(todo.items())
    if max_new is not None:
        todo_items = todo_items[:max_new]
    bar = None
    if progress and todo_items:
        from tqdm import tqdm
        bar = tqdm(total=len(todo_items), unit="run", desc="runs")
    try:
        if not todo_items:
            pass  # everything is cached
        elif scheduler is not None:
            _run_dask(todo_items, cache, scheduler, bar)
        elif jobs == 1 or len(todo_items) == 1:
            for k, t in todo_items:
                cache.store(t, _execute(t))
                if bar:
                    bar.update()
        else:
            _run_pool(todo_items, cache, jobs, bar)
    finally:
        if bar:
            bar.close()
    return [cache.load(t) if cache.has(t) else None for t in tasks]


def _run_pool(items, cache: Cache, jobs: int, bar) -> None:
    import multiprocessing as mp
    ctx = mp.get_context("spawn")  # a clean interpreter per worker: Exudyn state is per process
    with ProcessPoolExecutor(max_workers=min(jobs, len(items)), mp_context=ctx) as pool:
        pending = {pool.submit(_execute, t): t for _, t in items}
        try:
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    t = pending.pop(fut)
                    cache.store(t, fut.result())
                    if bar:
                        bar.update()
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise


def _run_dask(items, cache: Cache, scheduler, bar) -> None:
    try:
        from dask.distributed import Client, as_completed
    except ImportError:  # pragma: no cover - optional extra
        raise ParameterError("--scheduler needs dask.distributed: pip install 'ngt_fullcar[dask]'") from None
    client = scheduler if hasattr(scheduler, "submit") else Client(scheduler)
    try:
        futs = {client.submit(_execute, t, pure=False, key=f"ngt-{k}"): t for k, t in items}
        for fut in as_completed(list(futs)):
            cache.store(futs[fut], fut.result())
            if bar:
                bar.update()
    finally:
        if client is not scheduler:
            client.close()


# ---------------------------------------------------------------------------
# generic parameter sweep:  section.name=start:stop:count  or  section.name=v1,v2,v3
# ---------------------------------------------------------------------------

def parse_set(spec: str) -> tuple[str, list[float]]:
    """Parse ``fda.k_pi=20e3:400e3:20`` (linear, count values) or ``a.b=1,2,3``.

    Raises
    ------
    ParameterError
        With the expected grammar.
    """
    import numpy as np
    grammar = "expected SECTION.NAME=START:STOP:COUNT or SECTION.NAME=V1,V2,..."
    if "=" not in spec:
        raise ParameterError(f"--set {spec!r}: {grammar}")
    name, values = spec.split("=", 1)
    if "." not in name:
        raise ParameterError(f"--set {spec!r}: {grammar} (e.g. fda.k_pi, run.speed)")
    try:
        if ":" in values:
            a, b, n = values.split(":")
            n = int(n)
            if n < 1:
                raise ValueError
            vals = list(np.linspace(float(a), float(b), n))
        else:
            vals = [float(v) for v in values.split(",") if v.strip()]
    except ValueError:
        raise ParameterError(f"--set {spec!r}: {grammar}") from None
    if not vals:
        raise ParameterError(f"--set {spec!r}: no values")
    return name.strip(), [float(v) for v in vals]


def apply_setting(params: ModelParams, fda: FDAParams | None, name: str, value: float):
    """Return (params, fda) with ``section.name`` set to ``value``."""
    section, key = name.split(".", 1)
    if section == "fda":
        if fda is None:
            raise ParameterError(f"{name}: the baseline has no FDA; choose --case 1..5")
        return params, FDAParams.from_dict({key: value}, fda, "fda.")
    return ModelParams.from_dict({section: {key: value}}, params), fda

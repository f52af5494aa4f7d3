"""Many runs: worker processes on all cores, or a Dask cluster; cached, resumable, robust.

A study hands a list of ``ngt_fullcar.spec.RunSpec`` to ``Runner.run``. Each
run's key is ``RunSpec.key`` (the spec, the numerical source code and the FMU),
so a changed parameter or model recomputes and an unchanged one is read back from
the ``Cache``. Finished runs are written to the cache as they complete
(atomically, summary last), so an interrupted study resumes where it stopped.

What a study can rely on
------------------------
* **Validated cache.** A cached run is validated when it is read (schema, finite
  numbers, readable series). A bad entry is named in one line, moved aside to
  ``<cache>/corrupt/`` and recomputed.
* **One computation per run, also across studies.** A worker holds an exclusive lock
  on ``<cache>/locks/<key>.lock`` while it computes a run; a second study that needs
  the same run waits for the lock and then reads the first one's result.
* **Workers die with their parent.** Each worker asks the kernel for SIGTERM when its
  parent dies (Linux ``PR_SET_PDEATHSIG``) and also watches its parent's pid.
* **A dead worker costs one retry, not the study.** When a worker dies (killed, out of
  memory), the run it held is retried once in a fresh pool; if it dies again it is
  reported in one line (``ngt_fullcar.errors.RunFailed``), and every other run
  is kept in the cache.
* **Ctrl-C** stops the workers (they ignore SIGINT themselves) and raises
  KeyboardInterrupt in the parent only.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import hashlib
import io as _io
import json
import multiprocessing as mp
import os
import re
import signal
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Sequence

import numpy as np
from tqdm import tqdm

from .io import atomic_write_bytes, atomic_write_json, json_bytes
from .errors import OutputError, ParameterError, RunFailed, SimulationError, shorten
from .simulate import CorruptRun, RunResult, run
from .spec import RunSpec

try:  # POSIX advisory locks; absent on Windows, where runs are not shared between studies
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None


def default_jobs() -> int:
    """All cores."""
    return max(1, os.cpu_count() or 1)


def check_writable(folder: str | Path, what: str) -> Path:
    """Create ``folder`` if needed and prove it writable, else raise OutputError (one line)."""
    if str(folder) == "":
        raise OutputError(f"{what} is empty: give a folder (. for the current one)")
    folder = Path(folder)
    try:
        if folder.exists() and not folder.is_dir():
            raise OutputError(f"{what} {shorten(folder)!r} is a file, not a folder")
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / f".write_probe_{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError(f"{what} {shorten(folder)!r} is not writable "
                          f"({exc.strerror or type(exc).__name__})") from None
    return folder


#: the file of a cache entry that holds the SHA-256 digests of its other files
DIGESTS = "digests.json"


def _sha256(path: Path) -> str | None:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


def _read_digests(entry: Path) -> dict:
    try:
        d = json.loads((entry / DIGESTS).read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        raise CorruptRun(f"{entry / DIGESTS} is missing or unreadable: the entry's files cannot "
                         "be verified") from None
    if not isinstance(d, dict) or not all(isinstance(v, str) for v in d.values()):
        raise CorruptRun(f"{entry / DIGESTS} is not a table of digests")
    return d


#: the form of a run key (``RunSpec.key``): 16 lower-case hex digits
KEY_PATTERN = re.compile(r"[0-9a-f]{16}")
#: how long a broken pool's workers get to end after SIGTERM before SIGKILL [s]
POOL_JOIN_S = 10.0
#: how long a Dask scheduler may have no worker before a study gives up [s]; [A] 60 s:
#: long enough for a worker to restart, short against a study's minutes
DASK_STALL_S = float(os.environ.get("NGT_DASK_STALL_S", "60"))


#: how long a study waits for a Dask scheduler to answer [s]; [A] 10 s
DASK_CONNECT_S = 10.0
#: the address of a Dask scheduler: scheme://host:port (the schemes of dask.distributed's
#: comms that reach another process)
SCHEDULER_PATTERN = re.compile(r"(tcp|tls|ws|wss)://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9.-]+):(\d{1,5})")


def check_scheduler(address: str) -> str:
    """``address`` if it is a Dask scheduler address (``tcp://host:8786``), else one line.

    Parameters
    ----------
    address : str
        The ``--scheduler`` option.
    """
    m = SCHEDULER_PATTERN.fullmatch(address.strip())
    if m is None or not 1 <= int(m.group(3)) <= 65535:
        shown = address if len(address) <= 60 else address[:57] + "..."
        raise ParameterError(f"--scheduler = {shown!r} is not allowed: must be a Dask scheduler "
                             "address scheme://host:port, scheme tcp, tls, ws or wss "
                             "(for example tcp://127.0.0.1:8786)")
    return address.strip()


def dask_client(address: str):
    """A ``dask.distributed.Client`` of the scheduler at ``address``, or one line.

    Parameters
    ----------
    address : str
        A checked scheduler address (``check_scheduler``).
    """
    try:
        from dask.distributed import Client  # optional extra "dask"
    except ImportError:  # pragma: no cover - optional extra
        raise ParameterError("--scheduler needs dask.distributed: "
                             "pip install 'ngt_fullcar[dask]'") from None
    try:
        return Client(address, timeout=DASK_CONNECT_S)
    except (OSError, TimeoutError) as exc:
        raise RunFailed(f"--scheduler {address}: no Dask scheduler answered within "
                        f"{DASK_CONNECT_S:g} s ({type(exc).__name__})") from None


def check_key(key, where: str = "run key") -> str:
    """``key`` if it has the form the cache writes (16 hex digits), else ParameterError.

    A key is a folder name under the cache; anything else (a path, ``..``, an absolute
    folder) is refused, so that no key can reach outside the cache.
    """
    if not isinstance(key, str) or KEY_PATTERN.fullmatch(key) is None:
        shown = repr(key) if len(repr(key)) <= 60 else repr(key)[:57] + "..."
        raise ParameterError(f"{where} = {shown} is not a run key: must be 16 hex digits "
                             "(as the run cache writes them)")
    return key


class Cache:
    """Run results stored as ``root/<key>/summary.json`` (+ ``timeseries.npz``).

    Keys are checked (``check_key``): only a folder directly under ``root`` is ever
    read, moved or written.
    """

    def __init__(self, root: str | Path, on_corrupt: str = "recomputing"):
        self.root = Path(root)
        #: what the warning about a corrupt entry says happens next
        self.on_corrupt = on_corrupt

    def path(self, key: str) -> Path:
        return self.root / check_key(key)

    def lock_path(self, key: str) -> Path:
        return self.root / "locks" / f"{key}.lock"

    def check_writable(self) -> None:
        """Raise OutputError unless the cache folder can be written."""
        check_writable(self.root, "the run cache")
        check_writable(self.root / "locks", "the run cache")

    def load(self, key: str, need_series: bool) -> RunResult | None:
        """The valid cached run of ``key`` (with series if ``need_series``), else None.

        An entry is valid when its files match the SHA-256 digests written with them
        (``digests.json``) and the summary passes ``validate_summary``. A corrupt entry
        (edited, truncated, replaced by a file) is moved aside (one line on stderr) and
        None is returned.
        """
        p = self.path(key)
        if p.exists() and not p.is_dir():
            self.quarantine(key, f"{p} is a file, not a run folder")
            return None
        if not (p / "summary.json").exists():
            return None
        try:
            digests = _read_digests(p)
            if need_series and "timeseries.npz" not in digests:
                return None     # stored without series: computed again, with them
            for name in ("summary.json",) + (("timeseries.npz",) if need_series else ()):
                if _sha256(p / name) != digests.get(name):
                    raise CorruptRun(f"{p / name} does not match the digest stored with it "
                                     "(edited or damaged)")
            res = RunResult.load(p, series=need_series)
        except CorruptRun as exc:
            self.quarantine(key, str(exc))
            return None
        if res.summary.get("key") != key:
            self.quarantine(key, f"{p / 'summary.json'} belongs to run {res.summary.get('key')!r}")
            return None
        return res

    def quarantine(self, key: str, reason: str) -> None:
        """Move the entry of ``key`` to ``root/corrupt/`` and say so in one line.

        Only the entry itself moves (a folder or link directly under the cache, renamed
        within the cache); the line says "moved" only when it did.
        """
        src = self.path(key)
        dst = self.root / "corrupt" / f"{key}-{int(time.time() * 1000)}"
        moved = False
        with contextlib.suppress(OSError):
            dst.parent.mkdir(parents=True, exist_ok=True)
            os.rename(src, dst)     # a rename inside the cache: a link moves, not its target
            moved = True
        where = f"moved to {dst}" if moved else "could not be moved aside"
        print(f"ngt-fullcar: warning: cached run {key} is corrupt ({reason}); {where}; "
              f"{self.on_corrupt}", file=sys.stderr)

    def store(self, key: str, result: RunResult) -> None:
        """Write the run of ``key``: its digests first, the series, the summary last.

        ``summary.json`` marks a complete entry, so a reader never sees a summary without
        the digests of the files beside it.
        """
        p = self.path(key)
        files = {}
        if result.series:
            buf = _io.BytesIO()
            np.savez_compressed(buf, **result.series)
            files["timeseries.npz"] = buf.getvalue()
        files["summary.json"] = json_bytes(result.summary)
        try:
            p.mkdir(parents=True, exist_ok=True)
            (p / "summary.json").unlink(missing_ok=True)
            if "timeseries.npz" not in files:
                (p / "timeseries.npz").unlink(missing_ok=True)
        except OSError as exc:
            raise OutputError(f"the run cache entry {p} cannot be written "
                              f"({exc.strerror or type(exc).__name__})") from None
        atomic_write_json(p / DIGESTS, {n: hashlib.sha256(b).hexdigest() for n, b in files.items()})
        for name, data in files.items():
            atomic_write_bytes(p / name, data)

    def log(self, key: str, spec: RunSpec) -> None:
        """Append "key pid time label seed" to ``computed.log``: what was computed, by whom."""
        line = f"{key} {os.getpid()} {time.time():.3f} {spec.label} {spec.seed}\n"
        with contextlib.suppress(OSError):
            with open(self.root / "computed.log", "a", encoding="utf-8") as fh:
                fh.write(line)

    @contextlib.contextmanager
    def claim(self, key: str):
        """Hold the exclusive lock of ``key`` (blocks while another process computes it).

        The lock file holds the pid of its holder, so that a parent can tell which run
        a dead worker held.
        """
        if fcntl is None:  # pragma: no cover - Windows
            yield
            return
        path = self.lock_path(key)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fh = open(path, "a+")
        except OSError as exc:
            raise OutputError(f"the run cache's lock {path} cannot be opened "
                              f"({exc.strerror or type(exc).__name__})") from None
        with fh:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
            try:
                fh.seek(0)
                fh.truncate()
                fh.write(str(os.getpid()))
                fh.flush()
                yield
            finally:
                fh.seek(0)
                fh.truncate()
                fh.flush()
                fcntl.flock(fh.fileno(), fcntl.LOCK_UN)

    def holder(self, key: str) -> int | None:
        """Pid written in the lock file of ``key``, if any."""
        try:
            txt = self.lock_path(key).read_text().strip()
            return int(txt) if txt else None
        except (OSError, ValueError):
            return None


def compute(spec: RunSpec, cache: Cache | None, keep_series: bool) -> RunResult:
    """One run: from the cache if it is there (and valid), else simulated and stored.

    With a cache, the run's lock is held while it is computed, so concurrent studies
    compute it once.

    Parameters
    ----------
    spec : RunSpec
        The run.
    cache : Cache or None
        The run cache; None: always simulate, store nothing.
    keep_series : bool
        Keep the time series in the result (a cached run without them is computed again).
    """
    if cache is None:
        return run(spec, keep_series=keep_series)
    key = spec.key()
    res = cache.load(key, keep_series)
    if res is not None:
        return res
    with cache.claim(key):
        res = cache.load(key, keep_series)  # another study may have finished it meanwhile
        if res is None:
            res = run(spec, keep_series=keep_series)
            cache.store(key, res)
            cache.log(key, spec)
    return res


# --------------------------------------------------------------------------
# worker processes
# --------------------------------------------------------------------------

def _die_with_parent(parent: int) -> None:
    """SIGTERM when the parent dies (Linux), and a watchdog thread everywhere."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            libc = ctypes.CDLL("libc.so.6", use_errno=True)
            libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:  # the parent died before the prctl
        os._exit(1)

    def watch():
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)
    threading.Thread(target=watch, daemon=True).start()


def _worker_init(parent: int) -> None:
    # Ctrl-C reaches the whole process group: the parent alone handles it. The worker
    # was started with SIGINT blocked (see _sigint_blocked), so a Ctrl-C during its
    # start-up stays pending until here, where it is discarded instead of printing a
    # KeyboardInterrupt traceback from the middle of an import.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    _die_with_parent(parent)


@contextlib.contextmanager
def _sigint_blocked():
    """Block SIGINT in this thread while worker processes are started.

    A blocked signal mask is inherited through fork and exec, so a new worker cannot be
    interrupted before ``_worker_init`` ignores SIGINT. In the parent the signal stays
    pending and is delivered (as KeyboardInterrupt) when the block ends: none is lost.
    """
    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _worker_task(spec_dict: dict, cache_root: str | None, keep_series: bool) -> tuple[str, dict]:
    """Run one spec in a worker; the result goes to the cache, the summary back."""
    spec = RunSpec.from_dict(spec_dict)
    cache = Cache(cache_root) if cache_root else None
    res = compute(spec, cache, keep_series)
    return spec.key(), (res.summary if cache is not None else {"summary": res.summary,
                                                                 "series": res.series})


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except OSError as exc:
        return exc.errno == errno.EPERM
    return True


class Runner:
    """Runs specs: cached, in parallel (processes or Dask), with a progress bar.

    Parameters
    ----------
    cache : Cache or path, optional
        Where finished runs are kept (None: nothing is kept; needed for ``jobs > 1``).
    jobs : int, optional
        Worker processes (default: all cores); 1 runs in this process.
    scheduler : str or dask.distributed.Client, optional
        A Dask scheduler address (``tcp://host:8786``) or client; needs the ``dask`` extra.
    progress : bool
        Show a progress bar over the runs.
    """

    def __init__(self, cache: Cache | str | Path | None = None, jobs: int | None = None,
                 scheduler=None, progress: bool = True):
        self.cache = Cache(cache) if isinstance(cache, (str, Path)) else cache
        self.jobs = default_jobs() if jobs is None else jobs
        if not isinstance(self.jobs, int) or isinstance(self.jobs, bool) or self.jobs < 1:
            raise ParameterError(f"jobs = {jobs!r} is not allowed: must be an integer >= 1")
        self.scheduler = check_scheduler(scheduler) if isinstance(scheduler, str) else scheduler
        self.progress = progress
        self.stall_s = DASK_STALL_S
        #: every spec this runner was asked for, by key (``stored`` recomputes from them)
        self._specs: dict[str, RunSpec] = {}

    def check(self) -> None:
        """Checks that need no computing: the cache folder is writable."""
        if self.cache is not None:
            self.cache.check_writable()

    def run(self, specs: Sequence[RunSpec], keep_series: bool | Sequence[bool] = False
            ) -> list[RunResult]:
        """Results of ``specs`` in order (cached ones read back, the rest computed).

        ``keep_series`` (one bool, or one per spec) asks for the time series too.
        """
        specs = list(specs)
        keeps = [keep_series] * len(specs) if isinstance(keep_series, bool) else list(keep_series)
        keys = [s.key() for s in specs]
        results: dict[str, RunResult] = {}
        want: dict[str, bool] = {}
        todo: dict[str, RunSpec] = {}
        for s, k, keep in zip(specs, keys, keeps):
            want[k] = want.get(k, False) or keep
            todo.setdefault(k, s)
            self._specs.setdefault(k, s)
        # cached first: no worker for what is done
        for k in list(todo):
            if self.cache is not None:
                res = self.cache.load(k, want[k])
                if res is not None:
                    results[k] = res
                    del todo[k]
        bar = tqdm(total=len(todo), unit="run", desc="runs") if self.progress and todo else None
        try:
            if not todo:
                pass
            elif self.scheduler is not None:
                self._run_dask(todo, want, results, bar)
            elif self.jobs == 1 or len(todo) == 1:
                for k, s in todo.items():
                    results[k] = compute(s, self.cache, want[k])
                    if bar is not None:
                        bar.update()
            else:
                if self.cache is None:
                    raise ParameterError("parallel runs need a cache (--cache DIR)")
                self._run_pool(todo, want, results, bar)
        finally:
            if bar is not None:
                bar.close()
        return [results[k] for k in keys]

    def stored(self, key: str) -> RunResult:
        """The run of ``key`` with its series, for a report after the study.

        Read from the cache; an entry found missing or corrupt by then (deleted, edited,
        truncated) is computed again in this process when this runner ran its spec, so
        that "recomputing" is what happens. A key this runner never ran raises RunFailed.

        Parameters
        ----------
        key : str
            A run key of a spec given to ``run``.
        """
        res = self.cache.load(key, True) if self.cache is not None else None
        if res is not None:
            return res
        spec = self._specs.get(key)
        if spec is None:
            raise RunFailed(f"the cached run {key} is missing or corrupt, and this study did "
                            "not run it: run the study again")
        return compute(spec, self.cache, True)

    def map(self, fn, items: Sequence, desc: str = "runs") -> list:
        """``[fn(item) for item in items]`` on this runner's workers, in order.

        For work that is not a ``RunSpec`` (the quarter cars): the same processes (spawned,
        dying with their parent), progress bar, Ctrl-C handling and broken-pool teardown
        as ``run``, a Dask cluster with ``scheduler``; nothing is cached. A worker that
        dies costs its item one retry in a fresh pool; a second death is RunFailed.

        Parameters
        ----------
        fn : callable
            A module-level function of one item (it is sent to the worker processes).
        items : sequence
            The work; each item must pickle.
        desc : str
            The progress bar's label.
        """
        items = list(items)
        out: dict[int, object] = {}
        bar = tqdm(total=len(items), unit="run", desc=desc) if self.progress and items else None
        try:
            if self.scheduler is not None and items:
                client = self.scheduler if hasattr(self.scheduler, "submit") else \
                    dask_client(self.scheduler)
                futs = {client.submit(fn, it, pure=False): i for i, it in enumerate(items)}
                for fut in _completed_or_stalled(client, list(futs), self.stall_s):
                    out[futs[fut]] = fut.result()
                    if bar is not None:
                        bar.update()
            elif self.jobs == 1 or len(items) <= 1:
                for i, it in enumerate(items):
                    out[i] = fn(it)
                    if bar is not None:
                        bar.update()
            else:
                attempts = dict.fromkeys(range(len(items)), 0)
                while len(out) < len(items):
                    died = self._map_round(fn, items, out, bar)
                    for i in died:
                        attempts[i] += 1
                        if attempts[i] >= 2:
                            raise RunFailed(f"{desc} item {i + 1} of {len(items)} failed twice: "
                                            "its worker process died (killed or out of memory)")
        finally:
            if bar is not None:
                bar.close()
        return [out[i] for i in range(len(items))]

    def _map_round(self, fn, items: list, out: dict, bar) -> list[int]:
        """One pool over the items not yet in ``out``; returns the items in flight when a
        worker died (each is charged: a map item holds no lock that names its worker).
        The pool is handled as in ``_pool_round``."""
        todo = [i for i in range(len(items)) if i not in out]
        pool = ProcessPoolExecutor(max_workers=min(self.jobs, len(todo)),
                                   mp_context=mp.get_context("spawn"),
                                   initializer=_worker_init, initargs=(os.getpid(),))
        futs, broken = {}, False
        try:
            with _sigint_blocked():
                for i in todo:
                    futs[pool.submit(fn, items[i])] = i
            while futs:
                done, _ = wait(list(futs), return_when=FIRST_COMPLETED)
                for fut in done:
                    i = futs.pop(fut)
                    try:
                        out[i] = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        return [i] + [j for f, j in futs.items() if f.running()]
                    if bar is not None:
                        bar.update()
            return []
        except BaseException:
            for f in futs:
                f.cancel()
            _terminate(pool)
            raise
        finally:
            if broken:
                _terminate(pool, join_s=POOL_JOIN_S)
                pool.shutdown(wait=False, cancel_futures=True)
            else:
                pool.shutdown(wait=True, cancel_futures=True)

    # ------------------------------------------------------------------ pools
    def _run_pool(self, todo: dict, want: dict, results: dict, bar) -> None:
        attempts = {k: 0 for k in todo}
        pending = dict(todo)
        while pending:
            broken = self._pool_round(pending, want, results, attempts, bar)
            if broken is None:
                break
            # the pool broke: charge the runs whose worker died, resubmit the rest
            for k in broken:
                attempts[k] += 1
                if attempts[k] >= 2:
                    raise RunFailed(f"run {todo[k].label} (seed {todo[k].seed}, key {k}) failed "
                                    "twice: its worker process died (killed or out of memory); "
                                    f"{len(results)} finished runs are kept in the cache")

    def _pool_round(self, pending: dict, want: dict, results: dict, attempts: dict,
                    bar) -> list[str] | None:
        """Submit ``pending``; None when all finished, else the keys whose worker died."""
        workers = min(self.jobs, len(pending))
        # spawn: a clean interpreter per worker (Exudyn's state is global)
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"),
                                   initializer=_worker_init, initargs=(os.getpid(),))
        futs = {}
        broken = False
        try:
            with _sigint_blocked():  # submit() starts the worker processes
                for k, s in pending.items():
                    futs[pool.submit(_worker_task, s.to_dict(), str(self.cache.root), want[k])] = k
            while futs:
                done, _ = wait(list(futs), return_when=FIRST_COMPLETED)
                for fut in done:
                    k = futs.pop(fut)
                    try:
                        fut.result()
                    except BrokenProcessPool:
                        # a worker died, busy or idle: its siblings may wait forever on a
                        # lock it held, so the pool is torn down, never waited on
                        broken = True
                        futs[fut] = k
                        return self._culprits(futs, pending)
                    res = self.cache.load(k, want[k])
                    if res is None:
                        raise RunFailed(f"run {pending[k].label} finished, but its cache "
                                        f"entry {self.cache.path(k)} is not readable")
                    results[k] = res
                    del pending[k]
                    if bar is not None:
                        bar.update()
            return None
        except BaseException:
            # Ctrl-C, SIGTERM, an error here: stop the workers; shutdown(wait=True) below
            # then joins the pool's own thread (waiting for the workers to die first makes
            # Python 3.11's pool thread fail on the cancelled futures)
            for f in futs:
                f.cancel()
            _terminate(pool)
            raise
        finally:
            if broken:
                _terminate(pool, join_s=POOL_JOIN_S)
                pool.shutdown(wait=False, cancel_futures=True)
            else:
                pool.shutdown(wait=True, cancel_futures=True)

    def _culprits(self, futs: dict, pending: dict) -> list[str]:
        """Keys of the unfinished runs whose lock holder is dead (the killed worker's)."""
        time.sleep(0.2)
        dead = []
        for k in futs.values():
            pid = self.cache.holder(k)
            if pid is not None and not _pid_alive(pid):
                dead.append(k)
        return dead

    def _run_dask(self, todo: dict, want: dict, results: dict, bar) -> None:
        client = self.scheduler if hasattr(self.scheduler, "submit") else \
            dask_client(self.scheduler)
        try:
            futs = {client.submit(_worker_task, s.to_dict(), None, want[k], pure=False,
                                  key=f"ngt-{k}"): k for k, s in todo.items()}
            for fut in _completed_or_stalled(client, list(futs), self.stall_s):
                k = futs[fut]
                _, out = fut.result()
                res = RunResult(out["summary"], out["series"] if want[k] else {})
                if self.cache is not None:
                    self.cache.store(k, res)
                results[k] = res
                if bar is not None:
                    bar.update()
        finally:
            if client is not self.scheduler:
                client.close()


def _completed_or_stalled(client, futs: list, stall_s: float):
    """The futures as they complete; a one-line RunFailed when the scheduler has had no
    worker for ``stall_s`` seconds (a cluster that lost its workers never finishes)."""
    from dask.distributed import as_completed
    it = as_completed(futs)
    left = len(futs)
    since = None
    while left:
        try:
            batch = it.next_batch(block=False)
        except StopIteration:
            return
        if batch:
            since = None
            for f in batch:
                left -= 1
                yield f
            continue
        try:
            n_workers = len(client.scheduler_info().get("workers", {}))
        except Exception:  # noqa: BLE001 - the scheduler itself is gone
            n_workers = 0
        now = time.monotonic()
        if n_workers:
            since = None
        elif since is None:
            since = now
        elif now - since > stall_s:
            raise RunFailed(f"the Dask scheduler has had no worker for {stall_s:g} s with "
                            f"{left} runs left: start workers (dask worker ADDRESS) and run "
                            "again; the finished runs are kept in the cache")
        time.sleep(0.2)


def _terminate(pool: ProcessPoolExecutor, join_s: float = 0.0) -> None:
    """Stop a pool's workers now (Ctrl-C, an error in the parent, a broken pool): SIGTERM,
    then SIGKILL for those still alive after ``join_s`` seconds, each joined."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for p in procs:
        with contextlib.suppress(Exception):
            p.terminate()
    if join_s <= 0:
        return
    end = time.monotonic() + join_s
    for p in procs:
        with contextlib.suppress(Exception):
            p.join(max(0.0, end - time.monotonic()))
    for p in procs:
        with contextlib.suppress(Exception):
            if p.is_alive():
                p.kill()
                p.join(1.0)


__all__ = ["Cache", "Runner", "compute", "check_writable", "default_jobs", "SimulationError"]

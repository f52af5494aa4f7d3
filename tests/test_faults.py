"""Faults, corrupt state and bad input: one line, exit 2 (130 for an interrupt), no traceback,
nothing half-written that looks finished, checks before any computing.

Fault injection is real: worker processes are killed with SIGKILL, the parent too, runs
are interrupted with SIGINT, cache files are truncated and garbled, folders are made
unwritable (a path under /proc, which no user can write, not even root).
"""

import json
import os
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helpers import run_case
from ngt_fullcar.errors import OutputError, ParameterError, UserError
from ngt_fullcar.io import read_csv_columns
from ngt_fullcar.parameters import ModelParams
from ngt_fullcar.paramtools import read_toml
from ngt_fullcar.runner import Cache, Runner
from ngt_fullcar.spec import RunSpec

CLI = [sys.executable, "-m", "ngt_fullcar"]
UNWRITABLE = "/proc/ngt_fullcar_cannot_write_here"

# fault injection runs the CLI in subprocesses and real runs: the full tier (CI)
pytestmark = pytest.mark.slow


def cli(*args, env=None, timeout=300, cwd=None):
    return subprocess.run(CLI + list(args), capture_output=True, text=True, timeout=timeout,
                          env=dict(os.environ, **(env or {})), cwd=cwd)


def one_line_error(r, needle: str, code: int = 2) -> str:
    assert r.returncode == code, (r.returncode, r.stderr[-2000:])
    assert "Traceback" not in r.stderr, r.stderr
    lines = [seg.strip() for ln in r.stderr.splitlines() for seg in ln.split("\r")]
    err = [ln for ln in lines if ln.startswith("ngt-fullcar")]
    assert len(err) == 1, r.stderr
    assert needle in err[0], err[0]
    return err[0]


def _short(n, seconds=6.0):
    p = ModelParams.from_dict({"run": {"duration": seconds}})
    return [RunSpec.for_case("case1", "native", p).with_seed(s) for s in range(1, n + 1)]


# --------------------------------------------------------------------------
# 3. a corrupt cache entry is named, moved aside and recomputed
# --------------------------------------------------------------------------

@pytest.mark.parametrize("damage", ["truncate", "garble", "nan_rms", "schema", "broken_npz"])
def test_corrupt_cache_entry_is_quarantined_and_recomputed(tmp_path, damage, capsys):
    spec = _short(1)[0]
    root = tmp_path / "cache"
    first = Runner(root, jobs=1, progress=False).run([spec], keep_series=True)[0]
    entry = root / spec.key()
    summary = entry / "summary.json"
    if damage == "truncate":
        summary.write_text(summary.read_text()[:100])
    elif damage == "garble":
        summary.write_bytes(b"\x00\xff" * 50)
    elif damage == "nan_rms":     # valid JSON, non-finite number: must not reach a table
        d = json.loads(summary.read_text())
        d["rms_acc_z_m_s2"]["centre"] = float("nan")
        summary.write_text(json.dumps(d))
    elif damage == "schema":
        d = json.loads(summary.read_text())
        del d["wz"]
        summary.write_text(json.dumps(d))
    else:
        (entry / "timeseries.npz").write_bytes(b"PK\x03\x04 not a real archive")
    again = Runner(root, jobs=1, progress=False).run([spec], keep_series=True)[0]
    err = capsys.readouterr().err
    assert f"cached run {spec.key()} is corrupt" in err and "recomputing" in err
    assert again.summary["rms_acc_z_m_s2"] == first.summary["rms_acc_z_m_s2"]
    assert list((root / "corrupt").iterdir()), "the bad entry is kept aside"


def test_report_with_a_corrupt_result_is_one_line(tmp_path):
    bad = tmp_path / "table_5_2.json"
    bad.write_text('{"kind": "table52", "rows": [')
    one_line_error(cli("report", str(bad), "--out", str(tmp_path / "o")), "is not valid JSON")


# --------------------------------------------------------------------------
# 4. unwritable outputs are found before computing; no stale summary stays
# --------------------------------------------------------------------------

@pytest.mark.parametrize("argv", [
    ["run", "--duration-s", "6", "--out", UNWRITABLE],
    ["table52", "--quick", "--out", UNWRITABLE],
    ["table52", "--quick", "--cache", UNWRITABLE],
    ["sweep", "--set", "run.seed=1,2", "--duration-s", "6", "--out", UNWRITABLE],
    ["results", "--quick", "--only", "table52", "--out", UNWRITABLE],
])
def test_unwritable_output_is_one_line_before_any_run(argv):
    t0 = time.perf_counter()
    one_line_error(cli(*argv), "not writable")
    assert time.perf_counter() - t0 < 30, "the check must come before the computing"


def test_output_that_is_a_file(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    one_line_error(cli("run", "--duration-s", "6", "--out", str(f)), "is a file")


def test_failed_run_leaves_no_summary_of_an_earlier_run(tmp_path):
    out = tmp_path / "run"
    assert cli("run", "--duration-s", "6", "--out", str(out), "--no-plots").returncode == 0
    assert (out / "summary.json").exists()
    toml = tmp_path / "diverge.toml"
    toml.write_text("[contact]\nk_contact = 1e16\n")     # far out of range: diverges
    r = cli("run", "--case", "2", "--duration-s", "6", "--params", str(toml), "--out", str(out))
    one_line_error(r, "s simulated")
    assert not (out / "summary.json").exists()


# --------------------------------------------------------------------------
# 5-7, 10-13: types, files, divergence, late checks, FMUs, integer sweeps
# --------------------------------------------------------------------------

@pytest.mark.parametrize("content, needle", [
    ("[vehicle]\nk_secondary = true\n", "vehicle.k_secondary = True is not allowed: must be a number"),
    ('[track]\ngeometry = "false"\n', "track.geometry = 'false' is not allowed: must be true or false"),
    ("[run]\nseed = 1.5\n", "must be an integer"),
])
def test_toml_types_are_checked(tmp_path, content, needle):
    f = tmp_path / "p.toml"
    f.write_text(content)
    one_line_error(cli("run", "--params", str(f)), needle)


def test_binary_files_are_one_line(tmp_path):
    b = tmp_path / "bin"
    b.write_bytes(bytes(range(256)) * 8)
    one_line_error(cli("run", "--params", str(b)), "not UTF-8 text")
    one_line_error(cli("comfort", str(b)), "not UTF-8 text")


def test_divergent_run_names_the_simulated_time(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("[contact]\nk_contact = 1e16\n")
    err = one_line_error(cli("run", "--case", "2", "--duration-s", "6", "--params", str(f),
                             "--out", str(tmp_path / "o")), "s simulated")
    assert "t = " in err


@pytest.mark.parametrize("argv, needle", [
    (["run", "--step-s", "0.008"], "solver.step"),              # sensors below 160 Hz
    (["run", "--duration-s", "3"], "--duration-s"),             # no 5 s comfort block
    (["run", "--duration-s", "1e9"], "needs about"),            # memory, before computing
    (["run", "--speed-kmh", "5000"], "600 km/h"),
    (["sweep", "--set", "fda.k_pi=1:2:1000000000"], "COUNT = 1000000000"),
    (["table52", "--seeds", "0"], "seeds"),
])
def test_checks_before_any_simulation(argv, needle):
    t0 = time.perf_counter()
    one_line_error(cli(*argv), needle)
    assert time.perf_counter() - t0 < 20


def _fmus(tmp_path, fmu_file):
    text = tmp_path / "text.fmu"
    text.write_text("not an fmu")
    nomd = tmp_path / "nomd.fmu"
    with zipfile.ZipFile(nomd, "w") as z:
        z.writestr("binaries/linux64/FDA.so", b"")
    badxml = tmp_path / "badxml.fmu"
    with zipfile.ZipFile(badxml, "w") as z:
        z.writestr("modelDescription.xml", "<fmiModelDescription fmiVersion='2.0' <<")
    nobin = tmp_path / "nobin.fmu"
    with zipfile.ZipFile(fmu_file) as src, zipfile.ZipFile(nobin, "w") as z:
        for name in src.namelist():
            if not name.startswith("binaries/"):
                z.writestr(name, src.read(name))
    return {"text": (text, "not a zip"), "nomd": (nomd, "no modelDescription.xml"),
            "badxml": (badxml, "not well-formed XML"), "nobin": (nobin, "no binary"),
            "folder": (tmp_path, "is a folder")}


@pytest.mark.parametrize("kind", ["text", "nomd", "badxml", "nobin", "folder"])
def test_malformed_fmus_are_one_line_before_any_run(tmp_path, fmu_file, kind):
    path, needle = _fmus(tmp_path, fmu_file)[kind]
    t0 = time.perf_counter()
    one_line_error(cli("table52", "--fmu", str(path), "--out", str(tmp_path / "o"),
                       "--cache", str(tmp_path / "c")), needle)
    assert time.perf_counter() - t0 < 20, "the FMU is checked before the native runs"
    one_line_error(cli("fmu", "check", str(path)), needle)


def test_sweep_of_an_integer_field(tmp_path):
    r = cli("sweep", "--case", "1", "--set", "run.seed=1,2", "--duration-s", "6", "--jobs", "1",
            "--out", str(tmp_path / "o"), "--cache", str(tmp_path / "c"))
    assert r.returncode == 0, r.stderr
    rows = (tmp_path / "o" / "sweep.csv").read_text().splitlines()
    assert [ln.split(",")[0] for ln in rows[1:]] == ["1", "2"]


def test_comfort_of_extreme_values_is_one_line(tmp_path):
    t = np.arange(0, 10, 0.002)
    f = tmp_path / "a.csv"
    f.write_text("t,a\n" + "\n".join(f"{x},{1e300 * np.sin(x)}" for x in t))
    one_line_error(cli("comfort", str(f), "--columns", "a"), "not finite")


# --------------------------------------------------------------------------
# 1, 2, 14: processes (slow: each starts real studies)
# --------------------------------------------------------------------------

def _sweep_args(tmp_path, cache, seeds=4, seconds=8):
    return ["sweep", "--case", "1", "--set", f"run.seed=1:{seeds}:{seeds}", "--duration-s",
            str(seconds), "--jobs", "2", "--cache", str(cache), "--out", str(tmp_path / "o")]


def _lock_holders(cache: Path) -> list[int]:
    out = []
    for f in (cache / "locks").glob("*.lock"):
        txt = f.read_text().strip()
        if txt:
            out.append(int(txt))
    return out


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except OSError:
        return False
    try:  # a zombie is not alive
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


def _wait_for_workers(cache: Path, proc, n: int = 1, timeout: float = 60.0) -> list[int]:
    t0 = time.time()
    while time.time() - t0 < timeout:
        pids = [p for p in _lock_holders(cache) if _alive(p)] if (cache / "locks").exists() else []
        if len(pids) >= n:
            return pids
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.1)
    raise AssertionError("no worker started")


@pytest.mark.slow
def test_a_killed_worker_costs_one_retry_and_the_study_finishes(tmp_path):
    cache = tmp_path / "cache"
    proc = subprocess.Popen(CLI + _sweep_args(tmp_path, cache), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    victim = _wait_for_workers(cache, proc)[0]
    os.kill(victim, signal.SIGKILL)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert "Traceback" not in err
    assert len((tmp_path / "o" / "sweep.csv").read_text().splitlines()) == 5


def _children(pid: int) -> list[int]:
    """The pool workers among the child processes of ``pid`` (Linux /proc; not
    multiprocessing's resource tracker)."""
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            kids = [int(c) for c in (task / "children").read_text().split()]
        except OSError:
            continue
        for c in kids:
            try:
                cmd = Path(f"/proc/{c}/cmdline").read_bytes()
            except OSError:
                continue
            if b"spawn_main" in cmd and b"resource_tracker" not in cmd:
                out.append(c)
    return out


@pytest.mark.slow
def test_a_killed_idle_worker_does_not_hang_the_study(tmp_path):
    """Three runs of different length on two workers: when one worker has finished and
    waits idle beside the last run, SIGKILL it. The broken pool is torn down (its other worker killed, joined
    with a timeout) and the unfinished run retried: the study ends, exit 0, within the
    timeout (before the fix it hung in 2 of 3 tries)."""
    cache = tmp_path / "cache"
    # the baseline and 8, 64, 120 s simulated: the last runs on long after the others have
    # ended, so that its sibling waits idle (a finished run's lock file is empty)
    proc = subprocess.Popen(CLI + ["sweep", "--case", "1", "--set", "run.duration=8:120:3",
                                   "--jobs", "2", "--cache", str(cache),
                                   "--out", str(tmp_path / "o")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0, victim = time.time(), None
    while time.time() - t0 < 240 and victim is None:
        assert proc.poll() is None, proc.communicate()
        done = {d.name for d in cache.glob("*") if (d / "summary.json").exists()} \
            if cache.exists() else set()
        busy = [p for p in _lock_holders(cache) if _alive(p)] if (cache / "locks").exists() else []
        idle = [c for c in _children(proc.pid) if c not in busy and _alive(c)]
        if len(done) >= 2 and len(busy) == 1 and idle:
            victim = idle[0]
        time.sleep(0.05)
    if victim is None:
        pytest.fail("never saw an idle worker beside a busy one")
    os.kill(victim, signal.SIGKILL)
    out, err = proc.communicate(timeout=180)
    assert proc.returncode == 0, err
    assert "Traceback" not in err
    assert len((tmp_path / "o" / "sweep.csv").read_text().splitlines()) == 4


@pytest.mark.slow
def test_workers_die_with_their_parent(tmp_path):
    cache = tmp_path / "cache"
    proc = subprocess.Popen(CLI + _sweep_args(tmp_path, cache, seconds=30), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    workers = _wait_for_workers(cache, proc, 2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    t0 = time.time()
    while time.time() - t0 < 10 and any(_alive(p) for p in workers):
        time.sleep(0.2)
    assert not any(_alive(p) for p in workers), "orphaned workers"


@pytest.mark.slow
def test_ctrl_c_while_the_workers_start_is_one_line(tmp_path):
    # Ctrl-C as soon as the progress bar shows, i.e. while the spawned workers are still
    # importing: before the fix each worker printed a KeyboardInterrupt traceback
    # (found when CI ran under load). Workers now start with SIGINT blocked.
    proc = subprocess.Popen(CLI + _sweep_args(tmp_path, tmp_path / "cache", seconds=30),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    seen = b""
    while b"runs:" not in seen:
        chunk = proc.stderr.read1(256)
        assert chunk, seen.decode(errors="replace")
        seen += chunk
    time.sleep(0.3)                          # the first worker is being spawned now
    os.killpg(proc.pid, signal.SIGINT)
    rest = proc.communicate(timeout=120)[1]
    err = (seen + rest).decode(errors="replace")
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "ngt-fullcar: interrupted" in err


@pytest.mark.slow
@pytest.mark.parametrize("argv", [["run", "--duration-s", "400"],
                                  ["table52", "--quick", "--duration-s", "200", "--jobs", "1"],
                                  ["table52", "--quick", "--duration-s", "200", "--jobs", "2"]])
def test_ctrl_c_is_interrupted_exit_130(tmp_path, argv):
    out = tmp_path / "o"
    proc = subprocess.Popen(CLI + argv + ["--out", str(out)] + (
        ["--cache", str(tmp_path / "c")] if argv[0] == "table52" else []),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    time.sleep(6.0)
    os.killpg(proc.pid, signal.SIGINT)       # Ctrl-C reaches the whole process group
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "ngt-fullcar: interrupted" in err
    assert not (out / "summary.json").exists() and not (out / "table_5_2.md").exists()


@pytest.mark.slow
def test_two_studies_on_one_cache_compute_each_run_once(tmp_path):
    cache = tmp_path / "cache"
    args = [_sweep_args(tmp_path / f"s{k}", cache, seeds=3, seconds=6) for k in (0, 1)]
    for k in (0, 1):
        (tmp_path / f"s{k}").mkdir()
    procs = [subprocess.Popen(CLI + a, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for a in args]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    a = (tmp_path / "s0" / "o" / "sweep.json").read_text()
    b = (tmp_path / "s1" / "o" / "sweep.json").read_text()
    assert json.loads(a)["rows"] == json.loads(b)["rows"]
    # one entry per run, each computed once (the second study waited and read it)
    entries = [d for d in cache.iterdir() if (d / "summary.json").exists()]
    assert len(entries) == 4          # 3 seeds + the baseline
    log = [ln.split()[0] for ln in (cache / "computed.log").read_text().splitlines()]
    assert sorted(log) == sorted(d.name for d in entries), "a run was computed twice"
    assert not (cache / "corrupt").exists()


# --------------------------------------------------------------------------
# the API: the same checks as exceptions
# --------------------------------------------------------------------------

def test_api_checks(tmp_path):
    with pytest.raises(OutputError, match="not writable"):
        Runner(UNWRITABLE).check()
    with pytest.raises(ParameterError, match="jobs"):
        Runner(tmp_path, jobs=0)
    c = Cache(tmp_path / "c")
    assert c.load("0123456789abcdef", False) is None


def test_nonphysical_regime_is_flagged_in_the_summary():
    """A car far too light on a rough, short-wave track: the wheels lift, the summary says so."""
    p = ModelParams.from_dict({"run": {"duration": 6.0, "speed": 160.0},
                               "track": {"lambda_min": 1.0, "layout": "straight"},
                               "vehicle": {"m_carbody": 4000.0, "m_bogie": 600.0,
                                           "m_wheelset": 300.0, "i_carbody_pitch": 2.3e5,
                                           "i_carbody_roll": 9000.0, "i_bogie_pitch": 600.0,
                                           "i_bogie_roll": 400.0}})
    s = run_case("baseline", params=p, keep_series=False).summary
    assert s["contact_loss_share"] > 1e-3
    assert s["operating_range"]["valid"] is False and "tension" in s["operating_range"]["notes"][0]


# --------------------------------------------------------------------------
# fuzzing the parameter loader and the CSV reader
# --------------------------------------------------------------------------

_scalars = st.one_of(st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True),
                     st.text(max_size=8), st.none())
_keys = st.sampled_from(["vehicle", "track", "run", "solver", "contact", "track_model", "fda",
                         "m_carbody", "speed", "seed", "lambda_max", "geometry", "k_pi", "x"])
_tables = st.dictionaries(_keys, st.one_of(_scalars, st.dictionaries(_keys, _scalars, max_size=4)),
                          max_size=4)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_tables)
def test_fuzz_parameter_tables(data):
    """Any table either gives valid parameters or a ParameterError, nothing else."""
    try:
        ModelParams.from_dict(data)
    except ParameterError:
        pass


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=400))
def test_fuzz_toml_files(tmp_path_factory, content):
    f = tmp_path_factory.mktemp("t") / "p.toml"
    f.write_bytes(content)
    try:
        ModelParams.from_dict(read_toml(f))
    except ParameterError:
        pass


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.one_of(st.binary(max_size=400), st.text(max_size=400).map(str.encode)))
def test_fuzz_csv_files(tmp_path_factory, content):
    f = tmp_path_factory.mktemp("c") / "a.csv"
    f.write_bytes(content)
    try:
        read_csv_columns(f, "t", None)
    except UserError:
        pass


# --------------------------------------------------------------------------
# parameter files that are not files, too big or too deep
# --------------------------------------------------------------------------

@pytest.mark.parametrize("make, needle", [
    (lambda d: "/dev/zero", "is a device"),
    (lambda d: _fifo(d), "is a FIFO"),
    (lambda d: _write(d / "big.toml", "# " + "x" * (1 << 20) + "\n"), "bytes: must be <="),
    (lambda d: _write(d / "deep.toml", "a = " + "[" * 500 + "]" * 500 + "\n"), "nests"),
])
def test_parameter_files_that_cannot_be_one_are_one_line(tmp_path, make, needle):
    """--params /dev/zero once grew to 7.9 GB in 8 s; now each of these is one line and
    exit 2 within seconds, before any computing."""
    path = make(tmp_path)
    r = subprocess.run(CLI + ["run", "--params", str(path), "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in r.stderr
    assert not (tmp_path / "o").exists()


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def _fifo(d: Path) -> Path:
    p = d / "params.fifo"
    os.mkfifo(p)
    return p


def test_a_scheduler_without_workers_gives_up_in_one_line(tmp_path):
    """A Dask scheduler with no worker: after the stall time (here 2 s) the study stops with
    RunFailed naming the scheduler and what to do, instead of waiting for ever."""
    distributed = pytest.importorskip("dask.distributed")
    from ngt_fullcar.errors import RunFailed
    with distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=None) as cl:
        with distributed.Client(cl) as client:
            runner = Runner(Cache(tmp_path / "cache"), 1, client, progress=False)
            runner.stall_s = 2.0
            spec = RunSpec.for_case("baseline", params=ModelParams.from_dict(
                {"run": {"duration": 6.0}}))
            t0 = time.time()
            with pytest.raises(RunFailed, match="no worker for 2 s with 1 runs left"):
                runner.run([spec])
            assert time.time() - t0 < 30

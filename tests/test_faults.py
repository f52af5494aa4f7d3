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
    # one error line; a warning (a deprecated spelling) may stand beside it
    err = [ln for ln in lines if ln.startswith("ngt-fullcar") and ": warning: " not in ln]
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


def _as_from_a_shell():
    """In the child before exec: SIGINT as a shell starts a command, with its default
    action and not blocked, whatever the test process's own state is (the pytest-xdist
    worker that starts it is not a shell)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


@pytest.mark.slow
def test_ctrl_c_while_the_workers_start_is_one_line(tmp_path):
    # Ctrl-C as soon as the progress bar shows, i.e. while the spawned workers are still
    # importing: before the fix each worker printed a KeyboardInterrupt traceback
    # (found when CI ran under load). Workers now start with SIGINT blocked.
    proc = subprocess.Popen(CLI + _sweep_args(tmp_path, tmp_path / "cache", seconds=30),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, preexec_fn=_as_from_a_shell)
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


# --------------------------------------------------------------------------
# round 2: cache integrity, sizes, outputs checked first, the last resort
# --------------------------------------------------------------------------

def _cached(tmp_path, keep_series=True):
    spec = _short(1)[0]
    root = tmp_path / "cache"
    runner = Runner(root, jobs=1, progress=False)
    first = runner.run([spec], keep_series=keep_series)[0]
    return spec, root, runner, first


def test_an_edited_but_valid_summary_fails_its_digest(tmp_path, capsys):
    """A well-formed summary with an rms of 0.9 written into the cache must not reach a
    table: the digest stored with the entry no longer matches, so it is recomputed."""
    spec, root, _, first = _cached(tmp_path)
    summary = root / spec.key() / "summary.json"
    d = json.loads(summary.read_text())
    d["rms_acc_z_m_s2"]["centre"] = 0.9
    summary.write_text(json.dumps(d, indent=2))
    again = Runner(root, jobs=1, progress=False).run([spec])[0]
    err = capsys.readouterr().err
    assert "does not match the digest" in err and "recomputing" in err
    # the recomputed value is the first run's, to the bit (the same spec, deterministic)
    assert again.summary["rms_acc_z_m_s2"]["centre"] == first.summary["rms_acc_z_m_s2"]["centre"]
    assert again.summary["rms_acc_z_m_s2"]["centre"] != 0.9


def test_an_entry_without_digests_is_recomputed(tmp_path, capsys):
    spec, root, _, first = _cached(tmp_path)
    (root / spec.key() / "digests.json").unlink()
    again = Runner(root, jobs=1, progress=False).run([spec])[0]
    assert "cannot be verified" in capsys.readouterr().err
    assert again.summary["wz"] == first.summary["wz"]


def test_a_summary_truncated_before_the_report_is_recomputed(tmp_path, capsys):
    """Between the runs and the report stage the entry is damaged: ``Runner.stored``
    computes it again (what "recomputing" promises), with its series."""
    spec, root, runner, first = _cached(tmp_path)
    summary = root / spec.key() / "summary.json"
    summary.write_text(summary.read_text()[:80])
    res = runner.stored(spec.key())
    assert "recomputing" in capsys.readouterr().err
    assert res.series and res.summary["rms_acc_z_m_s2"] == first.summary["rms_acc_z_m_s2"]
    assert (root / spec.key() / "summary.json").stat().st_size > 1000, "stored again"
    from ngt_fullcar.errors import RunFailed
    with pytest.raises(RunFailed, match="did not run it"):
        Runner(root, jobs=1, progress=False).stored("0123456789abcdef")


def test_an_entry_replaced_by_a_file_and_a_lock_that_is_a_folder(tmp_path, capsys):
    spec, root, _, first = _cached(tmp_path, keep_series=False)
    entry = root / spec.key()
    import shutil
    shutil.rmtree(entry)
    entry.write_text("not a folder")
    again = Runner(root, jobs=1, progress=False).run([spec])[0]
    assert "is a file, not a run folder" in capsys.readouterr().err
    assert entry.is_dir() and again.summary["wz"] == first.summary["wz"]
    other = _short(2)[1]
    (root / "locks" / f"{other.key()}.lock").mkdir(parents=True)
    with pytest.raises(OutputError, match="lock .* cannot be opened"):
        Runner(root, jobs=1, progress=False).run([other])


def test_a_full_disk_is_one_line(tmp_path, monkeypatch, capsys):
    """ENOSPC on the output (here the rename of the temporary file) is one line, exit 2,
    and leaves no temporary file behind."""
    import errno
    from ngt_fullcar import cli as cli_mod, io as io_mod
    csv = tmp_path / "a.csv"
    t = np.arange(0, 20, 0.002)
    csv.write_text("t,az\n" + "".join(f"{a},{0.1 * np.sin(6 * a)}\n" for a in t))

    def full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(io_mod.os, "replace", full)
    out = tmp_path / "o" / "c.json"
    assert cli_mod.main(["comfort", str(csv), "--time-column", "t", "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "No space left on device" in err[0] and "c.json" in err[0]
    assert list((tmp_path / "o").iterdir()) == [], "no temporary file is left"
    spec = _short(1)[0]
    with pytest.raises(OutputError, match="No space left"):
        Runner(tmp_path / "cache", jobs=1, progress=False).run([spec])


@pytest.mark.parametrize("exc, needle", [(MemoryError(), "out of memory"),
                                         (OSError(5, "Input/output error", "/x/y"),
                                          "Input/output error: /x/y"),
                                         (RecursionError(), "nests too deeply")])
def test_the_last_resort_is_one_line(monkeypatch, capsys, exc, needle):
    from ngt_fullcar import cli as cli_mod
    from ngt_fullcar.commands import track_cmd

    def boom(args):
        raise exc
    monkeypatch.setattr(track_cmd, "run", boom)
    assert cli_mod.main(["track"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"ngt-fullcar: error: {err[0].split('error: ', 1)[1]}"] and needle in err[0]


def test_an_error_does_not_share_the_progress_bars_line(capsys):
    from tqdm import tqdm
    from ngt_fullcar.cli import _say
    bar = tqdm(total=10, desc="runs")
    bar.update(3)
    _say("ngt-fullcar: error: x")
    err = capsys.readouterr().err
    # the bar's last state ends its line; the error stands on a line of its own
    assert "it/s]\nngt-fullcar: error: x\n" in err and bar.disable, err


LONG = "a" * 300


@pytest.mark.parametrize("argv, needle", [
    (["run", "--duration-s", "6", "--out", LONG], "File name too long"),
    (["run", "--duration-s", "6", "--out", ""], "--out is empty"),
    (["comfort", "x.csv", "--json", "b" * 260 + ".json"], "must be <= 255"),
    (["track", "--length-m", "1e12", "--out", "x.csv"], "--length-m = 1e+12"),
    (["track", "--length-m", "1e6", "--dx-m", "1e-2", "--out", "x.csv"], "1e+08 points"),
    (["track", "--dx-m", "1e-300", "--out", "x.csv"], "--dx-m (dx) = 1e-300"),
    (["fmu", "check", "--duration-s", "1e12"], "--duration-s = 1e+12"),
    (["fmu", "check", "--dt", "1e-300"], "--dt = 1e-300"),
    (["fmu", "check", "--dt", "10"], "--dt = 10"),
    (["table52", "--quick", "--scheduler", "not a url"], "--scheduler = 'not a url'"),
    (["table52", "--quick", "--scheduler", "http://example.com"], "scheme tcp, tls"),
    (["design", "--alpha", "1e300"], "alpha = 1e+300"),
    (["sweep", "--set", "run.seed=0:99999999999999999999999998:2"], "within +-9e+15"),
    (["sweep", "--set", "run.seed=1:3:3", "--max-runs", "0"], "--max-runs = 0"),
    (["table52", "--first-seed", "-1"], "--first-seed = -1"),
])
def test_round_two_inputs_are_one_line_before_any_run(tmp_path, argv, needle):
    t0 = time.perf_counter()
    one_line_error(cli(*argv, cwd=tmp_path), needle)
    assert time.perf_counter() - t0 < 30, "checked before the computing"


def test_an_unreachable_scheduler_is_one_line(tmp_path):
    r = cli("table52", "--quick", "--scheduler", "tcp://127.0.0.1:1", "--out",
            str(tmp_path / "o"), "--cache", str(tmp_path / "c"), timeout=120)
    one_line_error(r, "no Dask scheduler answered within 10 s")


@pytest.mark.parametrize("toml, needle", [
    ("[track]\nstart_x = 1e9\n", "track.start_x = 1000000000.0"),
    ("[track]\ndx = 1e-300\n", "track.dx = 1e-300 is not allowed: must be >= 1e-3 m"),
    ("[carbody]\nelement_length = 1e-6\n", "carbody.element_length = 1e-06"),
    ("[carbody]\nn_floor_points = 100000000\n", "carbody.n_floor_points = 100000000"),
    ("[fda]\nalpha = 1e300\n", "fda.alpha = 1e+300"),
])
def test_sizes_have_bounds_that_the_checks_see(tmp_path, toml, needle):
    f = _write(tmp_path / "p.toml", toml)
    t0 = time.perf_counter()
    one_line_error(cli("run", "--case", "5", "--carbody", "flexible", "--duration-s", "6",
                       "--params", str(f), "--out", str(tmp_path / "o")), needle)
    assert time.perf_counter() - t0 < 30


@pytest.mark.parametrize("toml, needle", [
    ("[search]\npop_size = 1000000000\n", "pop_size = 1000000000"),
    ("[search]\nseed = -1\n", "seed = -1"),
    ("[bounds]\nalpha = [10, 1e300]\n", "bounds.alpha = [10, 1e+300]"),
])
def test_optimize_sizes_and_seeds_are_bounded(tmp_path, toml, needle):
    f = _write(tmp_path / "o.toml", toml)
    one_line_error(cli("optimize", "--config", str(f), "--quick", "--out", str(tmp_path / "o")),
                   needle)


def test_the_memory_budget_must_be_a_number_and_names_the_largest_part(tmp_path):
    one_line_error(cli("run", "--duration-s", "6", env={"NGT_MAX_MEMORY_MB": "nan"}),
                   "NGT_MAX_MEMORY_MB = 'nan'")
    # a 1 mm track over 100 m + 6 s at 122.2 m/s + 2 x 26 m: 8.85e5 points x 96 bytes =
    # 81 MB, against 21 MB of series (3000 samples x 51 channels x 128 bytes)
    # the track is named, with its parameters
    f = _write(tmp_path / "p.toml", "[track]\ndx = 0.001\n")
    err = one_line_error(cli("run", "--duration-s", "6", "--params", str(f),
                             env={"NGT_MAX_MEMORY_MB": "50"}), "track.dx = 0.001 m")
    assert "needs about 81 MB for its track; the run needs 102 MB" in err, err


@pytest.mark.parametrize("argv_of", [
    lambda d: ["track", "--length-m", "200", "--out", str(d / "afile" / "p.csv")],
    lambda d: ["track", "--length-m", "200", "--plot", str(d / "afile" / "p.png")],
    lambda d: ["track", "--length-m", "200", "--out", str(d)],
    lambda d: ["comfort", str(d / "a.csv"), "--json", str(d / "afile" / "c.json")],
    lambda d: ["quarter", "--duration-s", "50", "--out", str(d / "afile")],
    lambda d: ["quarter", "--duration-s", "50", "--json", str(d / "afile" / "q.json")],
    lambda d: ["fmu", "build", "--out", str(d / "afile" / "x.fmu")],
    lambda d: ["run", "--duration-s", "6", "--out", str(d / "afile" / "r")],
])
def test_outputs_that_cannot_be_written_fail_first(tmp_path, argv_of):
    """A folder that is a file (a path under a regular file cannot be made, even by root),
    or a file that is a folder: one line before anything is computed (the quarter car's
    50 s run would take seconds)."""
    (tmp_path / "afile").write_text("x")
    (tmp_path / "a.csv").write_text("t,az\n0,0\n0.01,0\n")
    t0 = time.perf_counter()
    r = cli(*argv_of(tmp_path), cwd=tmp_path)
    one_line_error(r, "")
    assert any(w in r.stderr for w in ("cannot be written", "is a folder", "not writable",
                                       "is a file"))
    assert time.perf_counter() - t0 < 20
    assert (tmp_path / "afile").read_text() == "x"


def test_modes_fmu_alone_runs_the_seeds_with_the_fmu():
    from ngt_fullcar.cli import build_parser
    from ngt_fullcar.commands import table52_cmd
    args = build_parser("table52").parse_args(["table52", "--modes", "fmu", "--seeds", "3"])
    cfg = table52_cmd.config_from_args(args)
    assert cfg.modes == ("fmu",) and cfg.mc_modes == ("fmu",)
    args = build_parser("table52").parse_args(["table52", "--seeds", "3"])
    assert table52_cmd.config_from_args(args).mc_modes == ("native",)


def test_a_relative_fmu_is_given_to_the_workers_absolute(tmp_path, fmu_file, monkeypatch):
    import shutil
    from ngt_fullcar.commands.common import checked_fmu
    shutil.copy(fmu_file, tmp_path / "mine.fmu")
    monkeypatch.chdir(tmp_path)
    assert checked_fmu("mine.fmu", skip_check=True) == str(tmp_path / "mine.fmu")


def _edited_result(tmp_path, edit) -> Path:
    d = json.loads((Path(__file__).parents[1] / "results" / "table_5_2.json").read_text())
    edit(d)
    return _write(tmp_path / "t.json", json.dumps(d))


@pytest.mark.parametrize("edit, needle", [
    (lambda d: d.pop("rows"), "rows is missing"),
    (lambda d: d.pop("meta"), "meta is missing"),
    (lambda d: d.__setitem__("rows", "x"), "rows is missing or not a JSON array"),
    (lambda d: d.__setitem__("rows", [1, 2]), "every entry of rows"),
    (lambda d: d.__setitem__("stats", []), "stats is missing or not a JSON object"),
    (lambda d: d.__setitem__("kind", "other"), "holds a 'other' result"),
    (lambda d: d.__setitem__("report_runs", [{"key": 5}]), "report_runs[0].key = 5"),
    (lambda d: d.__setitem__("rows", [{"case": "x"}]), "KeyError: 'fda'"),
    (lambda d: d["rows"][0].__setitem__("rms_acc_z_m_s2", "abc"), "lacks the layout"),
])
def test_report_of_an_edited_result_is_one_line_and_writes_nothing(tmp_path, edit, needle):
    f = _edited_result(tmp_path, edit)
    out = tmp_path / "o"
    out.mkdir()
    (out / "table_5_2.md").write_text("the earlier report")
    one_line_error(cli("report", str(f), "--out", str(out), "--cache", str(tmp_path / "c")),
                   needle)
    assert sorted(p.name for p in out.iterdir()) == ["table_5_2.md"]
    assert (out / "table_5_2.md").read_text() == "the earlier report"

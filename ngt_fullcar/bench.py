"""Speed benchmark (``ngt-fullcar bench``): every figure is a ratio within one run.

Setups, all 100 s simulated on Test Track 3 at 440 km/h, the Exudyn runs at the default
step (1.25 ms), the two linear anchors at 1 ms:

* ``zoh`` - **the limit anchor**: the exact zero-order-hold state-space loop of our
  own linear full car (``ngt_fullcar.linear.full_car``, 66 states), stepped in
  plain numpy (``x = Ad @ x + Bd @ u`` per step) with the same rail inputs;
* ``baseline`` - the Exudyn full car without FDA;
* ``native`` - four native FDAs (case 2, Table 5.1);
* ``fmu`` - four FDA FMUs (case 2);
* ``flexible`` - the baseline with the flexible car body (when it is available);
* ``--model 3d``: ``zoh3d`` (the exact zero-order-hold loop of the linear car in 3-D,
  its own linearization with the rail heights and the lateral track positions as inputs),
  ``baseline3d`` and ``native3d`` (the car in 3-D without and with four native FDAs,
  case 2), ``profile3d`` (native3d on S1002 / 60E1 with Polach's creep); targets
  native3d <= 15 x zoh3d, profile3d <= 25 x zoh3d (the anchor is its linearization's
  size: the equivalent cone's linear car).

Every setup runs in a fresh Python process (``python -m ngt_fullcar.bench --worker``),
so its peak resident memory is its own and no cache is shared. The targets are ratios
measured in the same run: native <= 10 x zoh, fmu <= 1.2 x native, flexible <= 1.3 x
baseline. The Exudyn runs also report Newton iterations per step, the time split of
the run (build, inputs, solve, post-processing), and whether Exudyn printed its
"memory allocations" warning.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from . import fmu_build, linear
from .errors import ParameterError
from .io import atomic_write_json
from .parameters import ModelParams
from .paramtools import check_choice
from .simulate import evaluation_mask, fade_in_time, run, software_versions
from .spec import RunSpec
from .track import RailInputs, rail_inputs
from .vehicle import describe

SETUPS = ("zoh", "baseline", "native", "fmu", "flexible", "zoh3d", "baseline3d", "native3d",
          "profile3d")
DEFAULT_SETUPS = ("zoh", "baseline", "native", "fmu", "flexible")
#: the setups of ``--model 3d``
SETUPS_3D = ("zoh3d", "baseline3d", "native3d", "profile3d")
#: the targets, as ratios of wall times measured in one run, and absolute ones
TARGETS = {"native_over_zoh": 10.0, "fmu_over_native": 1.2, "flexible_over_baseline": 1.3,
           "native3d_over_zoh3d": 15.0, "profile3d_over_zoh3d": 25.0, "peak_rss_mb": 250.0, "table52_wall_s": 240.0,
           "table52_quick_wall_s": 60.0, "help_wall_s": 1.0}
#: the ratios of a run (numerator, denominator setup), in the order of the record
RATIOS = (("native", "zoh"), ("baseline", "zoh"), ("fmu", "native"), ("flexible", "baseline"),
          ("native3d", "zoh3d"), ("baseline3d", "zoh3d"), ("profile3d", "zoh3d"))
RESULT_TAG = "NGT_BENCH_RESULT "
ALLOCATION_WARNING = "memory allocations"


# --------------------------------------------------------------------------
# worker side (a fresh interpreter per setup)
# --------------------------------------------------------------------------

def _peak_rss_mb() -> float:
    """This process's peak resident memory [MB].

    Linux: VmHWM of /proc/self/status, the high-water mark of this process's own memory
    (getrusage's ru_maxrss carries the parent's peak over fork and exec: a worker started
    by a large parent would report the parent's size)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return float(line.split()[1]) / 1024.0
    except OSError:
        pass
    import resource  # POSIX only (the benchmark runs on Linux), and only the worker needs it
    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return r / 1024.0 if sys.platform != "darwin" else r / 2 ** 20


def _worker_exudyn(spec: dict) -> dict:
    setup = spec["setup"]
    changes = {"run": {"duration": spec["duration"]}}
    if setup == "flexible":
        changes["carbody"] = {"model": "flexible"}
    if setup.endswith("3d"):
        changes["lateral"] = {"model": "3d"}
    if setup == "profile3d":
        changes["wheelrail"] = {"profile": "s1002-60e1", "creep": "polach"}
    params = ModelParams.from_dict(changes)
    if setup in ("baseline", "flexible", "baseline3d"):
        rs = RunSpec.for_case("baseline", params=params)
    else:
        mode = "native" if setup in ("native3d", "profile3d") else setup
        rs = RunSpec.for_case("case2", mode, params, fmu=spec.get("fmu_path"))
    load0 = os.getloadavg()
    cpu0 = time.process_time()
    w0 = time.perf_counter()
    res = run(rs, keep_series=False)
    wall = time.perf_counter() - w0
    s = res.summary
    return {"setup": setup, "case": s["case"], "fda": s["fda"], "duration_s": spec["duration"],
            "wall_s": wall, "cpu_s": time.process_time() - cpu0, "rtf": spec["duration"] / wall,
            "split_s": s["timing_s"], "peak_rss_mb": _peak_rss_mb(),
            "newton_per_step": s["solver"]["newton_per_step"],
            "jacobians": s["solver"]["jacobians"],
            "exudyn_module": next((m for m in sys.modules if m.startswith("exudyn.exudynCPP")
                                   and m.count(".") == 1), "?"),
            "load_avg": [load0[0], os.getloadavg()[0]],
            "results": {"rms_acc_z_centre": s["rms_acc_z_m_s2"]["centre"],
                        "rms_acc_z_front": s["rms_acc_z_m_s2"]["front"],
                        "wz_centre": s["wz"]["centre"],
                        "rms_dyn_wheel_force_N": s["rms_dyn_wheel_force_N"],
                        "fda_rms_s_rel_m": s.get("fda_rms_s_rel_m")},
            "step_s": s["step_s"], "output_rate_hz": s["output_rate_hz"],
            "software": software_versions()}


def _worker_zoh(spec: dict) -> dict:
    """The limit anchor: the exact ZOH loop of the linear baseline car in plain numpy (1 ms).

    ``zoh3d``: the linear car in 3-D at the run's speed (its inputs: the rail heights and
    the lateral track positions), at the same 1 ms step.
    """
    duration = spec["duration"]
    three_d = spec["setup"] == "zoh3d"
    load0 = os.getloadavg()
    cpu0 = time.process_time()
    w0 = time.perf_counter()
    # the anchors run at a 1 ms step, whatever step the Exudyn runs use (the vertical
    # car: 66 states; the car in 3-D: its linear model's states)
    model = {"lateral": {"model": "3d"}} if three_d else {}
    p = ModelParams.from_dict({"run": {"duration": duration}, "solver": {"step": 1e-3}, **model})
    h = p.solver.step
    n_steps = int(round(duration / h))
    sysm = (linear.assemble(describe(p)) if three_d
            else linear.full_car(p.vehicle, p.track_model, p.contact))
    A, B = linear.state_space(sysm)
    Ad, Bd = linear.zoh(A, B, h)
    t1 = time.perf_counter()
    if three_d:
        src = RailInputs(p.track, p.vehicle.wheelset_x, p.run.speed, duration, p.run.seed,
                         n_steps, h, fade_in_time(p), p.vehicle.contact_semi_width,
                         lateral=True)
        blk = src.block(0, n_steps + 1)
        heights = np.hstack([blk[:, :8], blk[:, 8:16:2]])     # heights, then y_r per wheelset
    else:
        _, heights, _, _ = rail_inputs(p.track, p.vehicle.wheelset_x, p.run.speed, duration,
                                       p.run.seed, n_steps, h, fade_in_time(p),
                                       p.vehicle.contact_semi_width)
    # irregularities only: the linear model has no design geometry (it is about the
    # static equilibrium); the loop's cost does not depend on the input values
    t2 = time.perf_counter()
    n = sysm.n
    every = max(1, int(round(1.0 / (p.run.output_rate * h))))
    rows = heights[1:]
    x = np.zeros(2 * n)
    out = np.empty((n_steps // every + 1, 2 * n))
    out[0] = x
    j = 1
    for k in range(n_steps):
        x = Ad @ x + Bd @ rows[k]
        if (k + 1) % every == 0:
            out[j] = x
            j += 1
    t3 = time.perf_counter()
    u = heights[::every][:j]
    qdd = (A @ out[:j].T)[n:] + (B @ u.T)[n:]
    az = sysm.outputs["floor_centre"].q @ qdd
    tt = np.arange(j) * every * h
    mask = evaluation_mask(tt, duration, p.run.eval_fraction)
    wall = time.perf_counter() - w0
    return {"setup": spec["setup"], "duration_s": duration, "wall_s": t3 - t2,
            "cpu_s": time.process_time() - cpu0, "rtf": duration / (t3 - t2),
            "split_s": {"build": t1 - w0, "inputs": t2 - t1, "solve": t3 - t2,
                        "post": wall - (t3 - w0)},
            "states": 2 * n, "peak_rss_mb": _peak_rss_mb(),
            "load_avg": [load0[0], os.getloadavg()[0]],
            "results": {"rms_acc_z_centre": float(np.sqrt(np.mean(az[mask] ** 2)))}}


def worker(spec: dict) -> dict:
    """Run one benchmark setup in this process (call it in a fresh interpreter)."""
    check_choice("setup", spec["setup"], SETUPS)
    return _worker_zoh(spec) if spec["setup"] in ("zoh", "zoh3d") else _worker_exudyn(spec)


# --------------------------------------------------------------------------
# parent side
# --------------------------------------------------------------------------

def run_in_subprocess(spec: dict, timeout: float | None = None) -> dict:
    """One setup in a fresh ``python -m ngt_fullcar.bench --worker`` process."""
    env = dict(os.environ, PYTHONHASHSEED="0", NGT_EXUDYN=spec.get("module", "fast"))
    cmd = [sys.executable, "-m", "ngt_fullcar.bench", "--worker", json.dumps(spec)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    outer = time.perf_counter() - t0
    rec = None
    for line in proc.stdout.splitlines():
        if line.startswith(RESULT_TAG):
            rec = json.loads(line[len(RESULT_TAG):])
    if proc.returncode != 0 or rec is None:
        tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-8:])
        raise RuntimeError(f"benchmark worker {spec['setup']} failed (exit {proc.returncode}):\n{tail}")
    rec["process_wall_s"] = outer  # includes the interpreter start and the imports
    rec["allocation_warning"] = ALLOCATION_WARNING in (proc.stdout + proc.stderr)
    return rec


def _summary(recs: list[dict]) -> dict:
    walls = [r["wall_s"] for r in recs]
    med = statistics.median(walls)
    best = min(recs, key=lambda r: r["wall_s"])
    d = recs[0]["duration_s"]
    out = {"runs": len(recs), "wall_s_median": med, "wall_s_min": min(walls),
           "wall_s_max": max(walls), "rtf_median": d / med,
           "cpu_s_median": statistics.median(r["cpu_s"] for r in recs),
           "peak_rss_mb": max(r["peak_rss_mb"] for r in recs),
           "allocation_warning": any(r.get("allocation_warning") for r in recs),
           "split_s_median": {k: statistics.median(r["split_s"][k] for r in recs)
                              for k in best["split_s"]},
           "results": best["results"]}
    for key in ("newton_per_step", "jacobians", "exudyn_module", "states"):
        if key in best:
            out[key] = best[key]
    return out


def time_table52(quick: bool, jobs: int = 2, log=print) -> dict:
    """Wall time of ``ngt-fullcar table52`` (full: 65 runs of 100 s; quick) on ``jobs`` workers.

    Parameters
    ----------
    quick : bool
        Time ``table52 --quick`` instead of the full table.
    jobs : int
        Worker processes of the run (``--jobs``).
    log : callable
        Called with each progress line.
    """
    with tempfile.TemporaryDirectory(prefix="ngt_bench_t52_") as tmp:
        cmd = [sys.executable, "-m", "ngt_fullcar", "table52", "--jobs", str(jobs),
               "--cache", str(Path(tmp) / "cache"), "--out", str(Path(tmp) / "out"), "--no-report"]
        if quick:
            cmd.append("--quick")
        log(f"[bench] table52{' --quick' if quick else ''} on {jobs} workers ...")
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
    if proc.returncode != 0:
        tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-5:])
        raise RuntimeError(f"table52 failed (exit {proc.returncode}):\n{tail}")
    log(f"[bench]   wall {wall:.1f} s")
    return {"wall_s": wall, "jobs": jobs, "quick": quick}


def time_help(repeat: int = 3, log=print) -> dict:
    """Wall time of ``ngt-fullcar --help`` in a fresh interpreter (median of ``repeat``)."""
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "ngt_fullcar", "--help"],
                              capture_output=True, text=True)
        walls.append(time.perf_counter() - t0)
        if proc.returncode != 0:
            raise RuntimeError(f"ngt-fullcar --help failed (exit {proc.returncode})")
    wall = sorted(walls)[len(walls) // 2]
    log(f"[bench] ngt-fullcar --help: {wall:.2f} s")
    return {"wall_s": wall, "runs_s": walls}


def run_bench(duration: float = 100.0, repeat: int = 1, setups=DEFAULT_SETUPS,
              safe: bool = False, fmu_path=None, table52: bool = False,
              table52_quick: bool = False, log=print) -> dict:
    """Run the benchmark; returns the record written to ``results/bench.json``.

    Parameters
    ----------
    duration : float
        Simulated time per run [s].
    repeat : int
        Runs per setup, each in a fresh process; the median is reported.
    setups : sequence of str
        The setups to time, each one of ``SETUPS``.
    safe : bool
        Use the safe Exudyn module in the workers instead of the fast one.
    fmu_path : str or Path, optional
        The FDA FMU of the ``fmu`` setup; None: ours (``fmu_build.fmu_path()``).
    table52 : bool
        Also time the whole Table 5.2 (``time_table52``).
    table52_quick : bool
        Also time ``ngt-fullcar table52 --quick``.
    log : callable
        Called with each progress line.
    """
    t_start = time.perf_counter()
    for s in setups:
        check_choice("setup", s, SETUPS)
    fmu = (str(fmu_path) if fmu_path else str(fmu_build.fmu_path())) if "fmu" in setups else None
    runs = {s: [] for s in setups}
    for k in range(repeat):
        for s in setups:
            log(f"[bench] {s}: {duration:g} s simulated (run {k + 1}/{repeat}) ...")
            rec = run_in_subprocess({"setup": s, "duration": duration, "fmu_path": fmu,
                                     "module": "safe" if safe else "fast"})
            runs[s].append(rec)
            log(f"[bench]   wall {rec['wall_s']:.2f} s, RTF {rec['rtf']:.1f}, "
                f"peak {rec['peak_rss_mb']:.0f} MB"
                + (f", Newton/step {rec['newton_per_step']:.2f}" if "newton_per_step" in rec else ""))
    st = {s: _summary(r) for s, r in runs.items() if r}
    w = {s: v["wall_s_median"] for s, v in st.items()}
    ratios = {f"{a}_over_{b}": w[a] / w[b] for a, b in RATIOS if a in w and b in w}
    out = {"benchmark": "ngt_fullcar speed",
           "settings": {"duration_s": duration, "repeat": repeat,
                        "exudyn_module": "safe" if safe else "fast",
                        "speed_kmh": 440.0, "layout": "test-track-3", "fda_case": "case2",
                        "fmu": None if fmu is None else ("ours (fda_fmu/)" if fmu_path is None
                                                         else Path(fmu).name)},
           "machine": {"platform": platform.platform(), "processor": platform.processor(),
                       "cpu_count": os.cpu_count(), "load_avg_start": os.getloadavg()[0]},
           "software": next((r["software"] for r in runs.get("baseline", []) + runs.get("native", [])
                             if "software" in r), {}), "setups": st, "ratios": ratios,
           "runs": [r for s in setups for r in runs[s]]}
    out["help"] = time_help(log=log)
    if table52_quick:
        out["table52_quick"] = time_table52(True, log=log)
    if table52:
        out["table52"] = time_table52(False, log=log)
    met = {k: ratios[k] <= TARGETS[k] for k in ("native_over_zoh", "fmu_over_native",
                                                 "flexible_over_baseline", "native3d_over_zoh3d",
                                                 "profile3d_over_zoh3d")
           if k in ratios}
    # the memory target is the vertical car's (the Table 5.2 runs); the car in 3-D stores
    # about twice the channels and is reported, not judged
    met["peak_rss_mb"] = all(v["peak_rss_mb"] <= TARGETS["peak_rss_mb"] for k, v in st.items()
                             if k not in SETUPS_3D)
    met["no_allocation_warning"] = not any(v["allocation_warning"] for v in st.values())
    if "table52" in out:
        met["table52_wall_s"] = out["table52"]["wall_s"] <= TARGETS["table52_wall_s"]
    if "table52_quick" in out:
        met["table52_quick_wall_s"] = out["table52_quick"]["wall_s"] <= TARGETS["table52_quick_wall_s"]
    met["help_wall_s"] = out["help"]["wall_s"] <= TARGETS["help_wall_s"]
    out["targets"] = {"values": TARGETS, "met": met}
    out["machine"]["load_avg_end"] = os.getloadavg()[0]
    out["bench_wall_s"] = time.perf_counter() - t_start
    return out


def format_table(rec: dict) -> str:
    """A plain-text table of the record."""
    d = rec["settings"]["duration_s"]
    lines = [f"ngt_fullcar speed benchmark: {d:g} s simulated, Test Track 3, 440 km/h",
             f"{'setup':10s} {'wall s':>8s} {'RTF':>7s} {'x zoh':>7s} {'peak MB':>8s} "
             f"{'Newton/step':>11s} {'alloc.':>6s}   split build/inputs/solve/post [s]"]
    zoh = rec["setups"].get("zoh", {}).get("wall_s_median")
    for s, v in rec["setups"].items():
        sp = v["split_s_median"]
        ratio = f"{v['wall_s_median'] / zoh:7.2f}" if zoh else f"{'-':>7s}"
        nps = v.get("newton_per_step")
        lines.append(f"{s:10s} {v['wall_s_median']:8.2f} {v['rtf_median']:7.1f} {ratio} "
                     f"{v['peak_rss_mb']:8.0f} {'-' if nps is None else format(nps, '.2f'):>11s} "
                     f"{'yes' if v['allocation_warning'] else 'no':>6s}   "
                     + " / ".join(f"{sp.get(k, 0.0):.2f}" for k in ("build", "inputs", "solve", "post")))
    for k, v in rec["ratios"].items():
        lines.append(f"{k}: {v:.2f}" + (f" (target <= {TARGETS[k]:g})" if k in TARGETS else ""))
    if "help" in rec:
        lines.append(f"ngt-fullcar --help: {rec['help']['wall_s']:.2f} s (target <= "
                     f"{TARGETS['help_wall_s']:g} s)")
    for key in ("table52_quick", "table52"):
        if key in rec:
            lines.append(f"{key}: {rec[key]['wall_s']:.1f} s on {rec[key]['jobs']} workers "
                         f"(target <= {TARGETS[key + '_wall_s']:g} s)")
    met = rec["targets"]["met"]
    lines.append("targets: " + ", ".join(f"{k} {'met' if ok else 'NOT met'}" for k, ok in met.items()))
    la = rec["machine"]
    lines.append(f"machine: {la['cpu_count']} CPUs, load average {la['load_avg_start']:.1f} -> "
                 f"{la['load_avg_end']:.1f}; bench took {rec['bench_wall_s']:.0f} s")
    return "\n".join(lines)


def add_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--duration-s", type=float, default=100.0,
                   help="simulated time per run [s] (default 100)")
    p.add_argument("--repeat", type=int, default=1,
                   help="runs per setup, each in a fresh process; the median is reported (default 1)")
    p.add_argument("--out", default=None, metavar="FILE.json",
                   help="write the record as JSON (atomic), e.g. results/bench.json")
    p.add_argument("--setups", default=",".join(DEFAULT_SETUPS),
                   help=f"comma list of {','.join(SETUPS)} (default all)")
    p.add_argument("--carbody", default=None, choices=("rigid", "flexible"),
                   help="shortcut: 'flexible' times baseline and flexible only")
    p.add_argument("--model", default=None, choices=("vertical", "3d"),
                   help="3d: also the car in 3-D (zoh3d, baseline3d, native3d, profile3d: "
                        "S1002 / 60E1 with Polach's creep; targets native3d <= 15 x zoh3d, "
                        "profile3d <= 25 x zoh3d)")
    p.add_argument("--safe", action="store_true",
                   help="the safe exudyn module in the workers (default: exudynCPPfast, as runs use)")
    p.add_argument("--table52", action="store_true",
                   help="also time the whole Table 5.2 (65 runs of 100 s) on 2 workers")
    p.add_argument("--table52-quick", action="store_true",
                   help="also time 'ngt-fullcar table52 --quick' on 2 workers")
    p.add_argument("--fmu", default=None, metavar="PATH", help="FMU to use (default: ours)")


def main_args(args) -> int:
    if not args.duration_s > 0:
        raise ParameterError(f"--duration-s = {args.duration_s} is not allowed: must be > 0")
    if args.repeat < 1:
        raise ParameterError(f"--repeat = {args.repeat} is not allowed: must be >= 1")
    setups = tuple(s.strip() for s in args.setups.split(",") if s.strip())
    if args.carbody == "flexible":
        setups = ("baseline", "flexible")
    if args.model == "3d":
        setups = tuple(dict.fromkeys(setups + SETUPS_3D))
    for s in setups:
        check_choice("--setups", s, SETUPS)
    rec = run_bench(args.duration_s, args.repeat, setups, args.safe, args.fmu, args.table52,
                    args.table52_quick, log=lambda m: print(m, file=sys.stderr, flush=True))
    if args.out:
        atomic_write_json(Path(args.out), rec)
    print(format_table(rec))
    if args.out:
        print(f"-> {args.out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["--worker"]:
        rec = worker(json.loads(argv[1]))
        print(RESULT_TAG + json.dumps(rec), flush=True)
        return 0
    p = argparse.ArgumentParser(prog="python -m ngt_fullcar.bench", description=__doc__.split("\n")[0])
    add_options(p)
    return main_args(p.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())

"""Speed benchmark of the full car (issue 7): wall time, real-time factor, peak memory.

Setups, all on Test Track 3 at the default speed (440 km/h) and the default step:

* ``baseline``: the car without FDA;
* ``native``: four native FDA elements, case 2 (Table 5.1);
* ``fmu``: four FDA FMU instances, case 2;
* ``solve_ivp``: what a user would write instead: the linear full car of
  :func:`ngt_fullcar.linear.full_car` (M, C, K, B_u) as a first-order system for
  :func:`scipy.integrate.solve_ivp`, method ``BDF`` (the track modes, 100-1500 Hz,
  make the system stiff) with the constant Jacobian supplied, the same rail inputs
  (:func:`ngt_fullcar.simulate.rail_inputs`) interpolated linearly inside the
  right-hand side (``numpy.interp``), rtol 1e-3 (scipy's default; the step is set by
  the kinks of the 1 ms input samples, not by rtol: 1e-6 gives the same rms to 3e-8),
  atol 1e-9.

Every run is a fresh Python process (``python -m ngt_fullcar.bench --worker SPEC``),
so that the peak resident memory (``resource.getrusage(...).ru_maxrss``) belongs to
that run alone and no import or cache is shared. The Exudyn runs time
:func:`ngt_fullcar.simulate.run_case` itself; the split into build / track synthesis /
solve / post-processing comes from timing wrappers around the functions run_case calls
(``build_full_car``, ``rail_inputs``, ``collect_series`` + ``summarize``; "solve" is the
rest: assembly, FMU set-up, ``SolveDynamic``).

Wall times on a shared machine depend on its load: the record keeps the process CPU
time next to the wall time and the load average before and after each run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

from .parameters import check_choice

SETUPS = ("baseline", "native", "fmu")
IVP = "solve_ivp"
#: issue 7 targets (2-core machine)
TARGETS = {"native_rtf": 20.0, "fmu_rtf": 15.0, "peak_rss_mb": 1024.0, "table52_wall_s": 60.0}
RESULT_TAG = "NGT_BENCH_RESULT "


# --------------------------------------------------------------------------
# worker side (runs in a fresh interpreter)
# --------------------------------------------------------------------------

def _peak_rss_mb() -> float:
    import resource
    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return r / 1024.0 if sys.platform != "darwin" else r / 2 ** 20  # kB on Linux, bytes on macOS


def _worker_exudyn(spec: dict) -> dict:
    if spec.get("fast"):
        sys.exudynFast = True  # must precede the first import of exudyn (this process only)
    import exudyn

    from . import simulate
    from .model import _exu, vehicle
    from .parameters import ModelParams

    setup = spec["setup"]
    params = ModelParams.from_dict({"run": {"duration": spec["duration"]}})
    case, mode = ("baseline", "none") if setup == "baseline" else ("case2", setup)
    t = {"build": 0.0, "track": 0.0, "post": 0.0}
    held = {}

    def timed(name, fn, keep=None):
        def wrapper(*a, **k):
            t0 = time.perf_counter()
            try:
                out = fn(*a, **k)
            finally:
                t[name] += time.perf_counter() - t0
            if keep:
                held[keep] = out
            return out
        return wrapper

    originals = {(vehicle, "build_full_car"): vehicle.build_full_car,
                 (simulate, "rail_inputs"): simulate.rail_inputs,
                 (simulate, "collect_series"): simulate.collect_series,
                 (simulate, "summarize"): simulate.summarize,
                 (_exu, "simulation_settings"): _exu.simulation_settings}
    vehicle.build_full_car = timed("build", vehicle.build_full_car, keep="model")
    simulate.rail_inputs = timed("track", simulate.rail_inputs)
    simulate.collect_series = timed("post", simulate.collect_series)
    simulate.summarize = timed("post", simulate.summarize)
    if spec.get("profile"):
        def settings(*a, **k):
            ss = originals[(_exu, "simulation_settings")](*a, **k)
            ss.show.computationTime = True  # Exudyn's timers, printed to stdout at the end
            ss.show.statistics = True
            ss.timeIntegration.verboseMode = 1  # the timers are printed only when verbose
            return ss
        _exu.simulation_settings = settings
    try:
        load0 = os.getloadavg()
        cpu0 = time.process_time()
        w0 = time.perf_counter()
        res = simulate.run_case(case, "native" if mode == "none" else mode, params,
                                fmu_path=spec.get("fmu_path"), keep_series=False)
        wall = time.perf_counter() - w0
        cpu = time.process_time() - cpu0
        load1 = os.getloadavg()
    finally:
        for (mod, name), fn in originals.items():
            setattr(mod, name, fn)
    it = held["model"].mbs.sys["dynamicSolver"].it
    s = res.summary
    steps = max(1, it.currentStepIndex - 1)
    return {
        "setup": setup, "case": case, "fda": s["fda"], "duration_s": spec["duration"],
        "wall_s": wall, "cpu_s": cpu, "rtf": spec["duration"] / wall,
        "split_s": {"build": t["build"], "track": t["track"],
                    "solve": wall - t["build"] - t["track"] - t["post"], "post": t["post"]},
        "peak_rss_mb": _peak_rss_mb(),
        "newton_iterations": it.newtonStepsCount, "jacobians": it.newtonJacobiCount,
        "steps": steps, "newton_per_step": it.newtonStepsCount / steps,
        "exudyn_module": getattr(exudyn, "_compiledModuleName", "?"),
        "load_avg": [load0[0], load1[0]],
        "results": {"rms_acc_z_centre": s["rms_acc_z_m_s2"]["centre"],
                    "rms_acc_z_front": s["rms_acc_z_m_s2"]["front"],
                    "wz_centre": s["wz"]["centre"],
                    "rms_dyn_wheel_force_N": s["rms_dyn_wheel_force_N"],
                    "fda_rms_s_rel_m": s.get("fda_rms_s_rel_m")},
        "step_s": s["step_s"], "output_rate_hz": s["output_rate_hz"],
    }


def _worker_ivp(spec: dict) -> dict:
    """The straightforward scipy alternative for the linear baseline car."""
    import numpy as np
    from scipy.integrate import solve_ivp

    from . import comfort, linear
    from .parameters import ModelParams
    from .simulate import evaluation_mask, fade_in_time, rail_inputs

    duration = spec["duration"]
    load0 = os.getloadavg()
    cpu0 = time.process_time()
    w0 = time.perf_counter()
    p = ModelParams.from_dict({"run": {"duration": duration}})
    h = p.solver.step
    n_steps = int(round(duration / h))
    t1 = time.perf_counter()
    sysm = linear.full_car(p.vehicle, p.track_model, p.contact)
    n = sysm.n
    minv = np.linalg.inv(sysm.M)
    a_mat = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ sysm.K, -minv @ sysm.C]])
    bu = minv @ sysm.B_u
    t2 = time.perf_counter()
    tg, heights, _, _ = rail_inputs(p, p.vehicle.wheelset_x, n_steps, h, fade_in_time(p),
                                    p.vehicle.contact_semi_width)
    t3 = time.perf_counter()
    zeros = np.zeros(n)

    def rhs(t, y):
        u = np.array([np.interp(t, tg, heights[:, j]) for j in range(8)])
        return a_mat @ y + np.concatenate([zeros, bu @ u])

    t_out = tg[::max(1, int(round(1.0 / (p.run.output_rate * h))))]
    sol = solve_ivp(rhs, (0.0, duration), np.zeros(2 * n), method=spec.get("method", "BDF"),
                    t_eval=t_out, jac=a_mat, rtol=spec.get("rtol", 1e-3), atol=1e-9)
    t4 = time.perf_counter()
    if sol.status != 0:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    u = np.stack([np.interp(sol.t, tg, heights[:, j]) for j in range(8)], 0)
    qdd = (a_mat @ sol.y)[n:] + bu @ u
    az = sysm.outputs["floor_centre"].q @ qdd
    mask = evaluation_mask(sol.t, duration, p.run.eval_fraction)
    fs = 1.0 / np.median(np.diff(sol.t))
    rms = float(np.sqrt(np.mean(az[mask] ** 2)))
    try:
        wz = float(comfort.comfort_summary(az[mask], fs, "vertical")["wz"])
    except Exception:  # evaluation window too short for the comfort filters
        wz = None
    t5 = time.perf_counter()
    wall = t5 - w0
    return {
        "setup": IVP, "method": spec.get("method", "BDF"), "rtol": spec.get("rtol", 1e-3),
        "duration_s": duration, "wall_s": wall, "cpu_s": time.process_time() - cpu0,
        "rtf": duration / wall,
        "split_s": {"build": t2 - t1 + (t1 - w0), "track": t3 - t2, "solve": t4 - t3,
                    "post": t5 - t4},
        "peak_rss_mb": _peak_rss_mb(), "nfev": int(sol.nfev), "nlu": int(sol.nlu),
        "load_avg": [load0[0], os.getloadavg()[0]],
        "results": {"rms_acc_z_centre": rms, "wz_centre": wz},
    }


def worker(spec: dict) -> dict:
    """Run one benchmark setup in this process (call in a fresh interpreter)."""
    if spec["setup"] == IVP:
        return _worker_ivp(spec)
    if spec["setup"] not in SETUPS:
        raise ValueError(f"unknown setup {spec['setup']!r}")
    return _worker_exudyn(spec)


# --------------------------------------------------------------------------
# parent side
# --------------------------------------------------------------------------

def _parse_exudyn_timers(text: str) -> dict:
    """Exudyn's 'CPU-time statistics' block -> {timer: percent}."""
    out, on = {}, False
    for line in text.splitlines():
        if "CPU-time statistics" in line:
            on = True
            continue
        if on:
            s = line.strip()
            if s.startswith("Solver iteration statistics") or not s:
                if out:
                    break
                continue
            if "=" in s and s.endswith("%") and "time" not in s.split("=")[0]:
                k, v = s.split("=", 1)
                try:
                    out[k.strip()] = float(v.strip().rstrip("%"))
                except ValueError:
                    pass
    return out


def run_in_subprocess(spec: dict, timeout: float | None = None) -> dict:
    """One setup in a fresh ``python -m ngt_fullcar.bench --worker`` process."""
    env = dict(os.environ)
    env.setdefault("PYTHONHASHSEED", "0")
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
    if spec.get("profile"):
        rec["exudyn_timers_percent"] = _parse_exudyn_timers(proc.stdout)
    return rec


def _summary(recs: list[dict]) -> dict:
    walls = [r["wall_s"] for r in recs]
    med = statistics.median(walls)
    best = min(recs, key=lambda r: r["wall_s"])
    d = recs[0]["duration_s"]
    out = {"runs": len(recs), "wall_s_median": med, "wall_s_min": min(walls),
           "wall_s_max": max(walls), "rtf_median": d / med, "rtf_best": d / min(walls),
           "cpu_s_median": statistics.median(r["cpu_s"] for r in recs),
           "peak_rss_mb": max(r["peak_rss_mb"] for r in recs),
           "split_s_median": {k: statistics.median(r["split_s"][k] for r in recs)
                              for k in best["split_s"]},
           "results": best["results"]}
    for key in ("newton_per_step", "jacobians", "exudyn_module", "nfev", "method"):
        if key in best:
            out[key] = best[key]
    return out


def _resolve_fmu(fmu_path):
    if fmu_path:
        return str(fmu_path)
    from .fmu_build import fmu_path as build
    return str(build())  # built (or found up to date) before any timing


def run_bench(duration: float = 100.0, repeat: int = 1, setups=SETUPS,
              ivp_duration: float | None = 10.0, fast: bool = False, profile: bool = False,
              fmu_path=None, table52: bool = False, log=print) -> dict:
    """Run the benchmark; returns the record written to ``results/bench.json``."""
    from .simulate import software_versions
    t_start = time.perf_counter()
    for s in setups:
        check_choice("setup", s, SETUPS)
    fmu = _resolve_fmu(fmu_path) if "fmu" in setups else None
    runs = {s: [] for s in setups}
    for k in range(repeat):
        for s in setups:
            spec = {"setup": s, "duration": duration, "fast": fast, "fmu_path": fmu}
            log(f"[bench] {s}: {duration:g} s simulated (run {k + 1}/{repeat}) ...")
            rec = run_in_subprocess(spec)
            runs[s].append(rec)
            log(f"[bench]   wall {rec['wall_s']:.2f} s, RTF {rec['rtf']:.2f}, "
                f"peak {rec['peak_rss_mb']:.0f} MB, Newton/step {rec['newton_per_step']:.2f}")
    out = {"benchmark": "ngt_fullcar speed (issue 7)",
           "settings": {"duration_s": duration, "repeat": repeat, "exudyn_fast": fast,
                        "speed_kmh": 440.0, "layout": "test-track-3", "fda_case": "case2",
                        "fmu_path": fmu},
           "machine": {"platform": platform.platform(), "processor": platform.processor(),
                       "cpu_count": os.cpu_count(), "load_avg_start": os.getloadavg()[0]},
           "software": software_versions(),
           "setups": {s: _summary(r) for s, r in runs.items() if r},
           "runs": [r for s in setups for r in runs[s]]}
    if profile:
        prof = {}
        for s in setups:
            log(f"[bench] {s}: profile run with Exudyn timers ...")
            rec = run_in_subprocess({"setup": s, "duration": duration, "fast": fast,
                                     "fmu_path": fmu, "profile": True})
            prof[s] = {"exudyn_timers_percent": rec.get("exudyn_timers_percent", {}),
                       "split_s": rec["split_s"], "wall_s": rec["wall_s"]}
        out["profile"] = prof
    if ivp_duration:
        log(f"[bench] {IVP}: linear baseline, {ivp_duration:g} s simulated ...")
        rec = run_in_subprocess({"setup": IVP, "duration": ivp_duration})
        out["runs"].append(rec)
        ivp = _summary([rec])
        ivp["duration_s"] = ivp_duration
        if "baseline" in out["setups"]:
            ivp["rtf_ratio_exudyn_baseline_over_ivp"] = (
                out["setups"]["baseline"]["rtf_median"] / ivp["rtf_median"])
            if abs(ivp_duration - duration) < 1e-9:
                ref = out["setups"]["baseline"]["results"]["rms_acc_z_centre"]
                ivp["rms_acc_z_centre_rel_diff_vs_exudyn"] = (
                    ivp["results"]["rms_acc_z_centre"] / ref - 1.0)
        out["solve_ivp"] = ivp
        log(f"[bench]   wall {rec['wall_s']:.2f} s, RTF {rec['rtf']:.3f}")
    if table52:
        out["table52"] = time_table52(log=log)
    st = out["setups"]
    checks = {}
    if "native" in st:
        checks["native_rtf>=20"] = st["native"]["rtf_median"] >= TARGETS["native_rtf"]
    if "fmu" in st:
        checks["fmu_rtf>=15"] = st["fmu"]["rtf_median"] >= TARGETS["fmu_rtf"]
    checks["peak_rss<=1GB"] = all(v["peak_rss_mb"] <= TARGETS["peak_rss_mb"] for v in st.values())
    if "table52" in out:
        checks["table52<=60s"] = out["table52"]["wall_s"] <= TARGETS["table52_wall_s"]
    out["targets"] = {"values": TARGETS, "met": checks}
    out["machine"]["load_avg_end"] = os.getloadavg()[0]
    out["bench_wall_s"] = time.perf_counter() - t_start
    return out


def time_table52(jobs: int = 2, log=print) -> dict:
    """Wall time of ``ngt-fullcar table52`` with 1 seed, native FDA, ``jobs`` workers."""
    import tempfile
    with tempfile.TemporaryDirectory(prefix="ngt_bench_t52_") as tmp:
        cmd = [sys.executable, "-m", "ngt_fullcar", "table52", "--seeds", "1", "--modes", "native",
               "--mc-modes", "native", "--jobs", str(jobs), "--cache", str(Path(tmp) / "cache"),
               "--out", str(Path(tmp) / "out"), "--no-report"]
        log(f"[bench] table52: {' '.join(cmd[2:])} ...")
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
    if proc.returncode != 0:
        tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-5:])
        raise RuntimeError(f"table52 failed (exit {proc.returncode}):\n{tail}")
    log(f"[bench]   table52 wall {wall:.1f} s")
    return {"wall_s": wall, "jobs": jobs, "seeds": 1, "modes": "native"}


def format_table(rec: dict) -> str:
    """A plain-text table of the record."""
    d = rec["settings"]["duration_s"]
    lines = [f"ngt_fullcar speed benchmark: {d:g} s simulated, Test Track 3, 440 km/h "
             f"(exudyn module: {next(iter(rec['setups'].values()), {}).get('exudyn_module', '?')})",
             f"{'setup':10s} {'wall s':>8s} {'RTF':>7s} {'CPU s':>7s} {'peak MB':>8s} "
             f"{'Newton/step':>11s}   split build/track/solve/post [s]"]
    def split(v):
        sp = v["split_s_median"]
        return f"{sp['build']:.2f} / {sp['track']:.2f} / {sp['solve']:.2f} / {sp['post']:.2f}"

    for s, v in rec["setups"].items():
        lines.append(f"{s:10s} {v['wall_s_median']:8.2f} {v['rtf_median']:7.2f} "
                     f"{v['cpu_s_median']:7.2f} {v['peak_rss_mb']:8.0f} "
                     f"{v.get('newton_per_step', float('nan')):11.2f}   {split(v)}")
    if "solve_ivp" in rec:
        v = rec["solve_ivp"]
        lines.append(f"{'solve_ivp':10s} {v['wall_s_median']:8.2f} {v['rtf_median']:7.3f} "
                     f"{v['cpu_s_median']:7.2f} {v['peak_rss_mb']:8.0f} {'-':>11s}   {split(v)}"
                     f"   ({v['method']}, {v['duration_s']:g} s simulated)")
        if "rtf_ratio_exudyn_baseline_over_ivp" in v:
            lines.append(f"Exudyn baseline is {v['rtf_ratio_exudyn_baseline_over_ivp']:.1f} x faster "
                         "than solve_ivp (real-time factors)")
    if "table52" in rec:
        lines.append(f"Table 5.2 (1 seed, native, {rec['table52']['jobs']} workers): "
                     f"{rec['table52']['wall_s']:.1f} s")
    if "profile" in rec:
        for s, v in rec["profile"].items():
            top = sorted(v["exudyn_timers_percent"].items(), key=lambda kv: -kv[1])[:6]
            lines.append(f"profile {s}: " + ", ".join(f"{k} {p:.0f}%" for k, p in top))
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
    p.add_argument("--setups", default=",".join(SETUPS),
                   help="comma list of baseline,native,fmu (default all)")
    p.add_argument("--ivp-duration-s", type=float, default=10.0,
                   help="simulated time of the solve_ivp comparison [s]; it runs at a real-time "
                        "factor of ~0.1, so 100 s take about 15 min (default 10; 0 skips it)")
    p.add_argument("--fast", action="store_true",
                   help="load exudynCPPfast (no range checks) in the workers")
    p.add_argument("--profile", action="store_true",
                   help="one more run per setup with Exudyn's timers (show.computationTime)")
    p.add_argument("--table52", action="store_true",
                   help="also time 'ngt-fullcar table52 --seeds 1 --modes native --jobs 2'")
    p.add_argument("--fmu", default=None, metavar="PATH", help="FMU to use (default: ours)")


def main_args(args) -> int:
    from .parameters import ParameterError
    if args.duration_s <= 0 or args.repeat < 1:
        raise ParameterError("--duration-s must be > 0 and --repeat >= 1")
    setups = tuple(s.strip() for s in args.setups.split(",") if s.strip())
    bad = [s for s in setups if s not in SETUPS]
    if bad:
        raise ParameterError(f"--setups: unknown {', '.join(bad)} (known: {', '.join(SETUPS)})")
    rec = run_bench(args.duration_s, args.repeat, setups, args.ivp_duration_s or None,
                    args.fast, args.profile, args.fmu, args.table52,
                    log=lambda m: print(m, file=sys.stderr, flush=True))
    if args.out:
        from .io import atomic_write_json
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

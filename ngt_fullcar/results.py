"""``ngt-fullcar results``: regenerate everything under ``results/`` in dependency order.

Each step computes one study and renders its files; later steps use earlier results
(the sensitivity and band studies use Table 5.2, the FMU comparison its cached runs).
Every file states the command that wrote it. ``--quick`` shortens every study (fewer
seeds, shorter runs, coarser grids) and writes to ``out/results-quick`` unless
``--out`` is given, so that the committed results are not overwritten by a smoke test.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

from . import bench
from .errors import ParameterError
from .io import atomic_write_json
from .parameters import CarbodyParams, ModelParams
from .render import band_sensitivity as r_band
from .render import design_method as r_design
from .render import fda_variants as r_var
from .render import flexible_sensitivity as r_flex
from .render import active_robust as r_active
from .render import optimization as r_opt
from .render import fmu_vs_native as r_fmu
from .render import markdown as md_
from .render import quarter_car as r_quarter
from .render import sensitivity as r_sens
from .render import contact as r_contact
from .render import stability as r_stab
from .render import lateral as r_lat
from .render import table52 as r_t52
from .render import yaw_fda as r_yaw
from .runner import Cache, Runner, check_key, check_writable
from .studies import (active_robust, band_sensitivity, combined_3d, contact_geometry, design_method, fda_variants,
                      flexible_sensitivity, fmu_vs_native, lateral_ride, nonlinear_stability,
                      optimization, quarter_car, running_safety, sensitivity, stability, table52,
                      yaw_fda, yaw_optimization)
from .studies.base import Result


@dataclass
class Context:
    """What the steps share: the output folder, the runner, the mode, earlier results."""

    out: Path
    runner: Runner
    quick: bool
    command: str
    results: dict


def _params(ctx: Context, duration: float | None = None) -> ModelParams:
    return ModelParams.from_dict({"run": {"duration": duration}}) if duration else ModelParams()


def step_quarter(ctx: Context) -> list[Path]:
    kw = dict(seeds=(1, 2), duration=20.0) if ctx.quick else {}
    res = quarter_car.compute(runner=ctx.runner, command=ctx.command, **kw)
    return r_quarter.write(res, ctx.out)


def step_design(ctx: Context) -> list[Path]:
    cfg = design_method.DesignMethodConfig()
    if ctx.quick:
        cfg = replace(cfg, duration_s=20.0, settle_s=5.0, seeds=(1,), n_k=5,
                      iteration_alphas=(50, 100), excitations=("low_3_150m",), max_iter=3)
    res = design_method.compute(cfg, command=ctx.command)
    return r_design.write(res, ctx.out)


def step_table52(ctx: Context) -> list[Path]:
    cfg = table52.Table52Config(command=ctx.command)
    if ctx.quick:
        cfg = table52.Table52Config(params=_params(ctx, 20.0), seeds=2, command=ctx.command)
    res = table52.compute(cfg, ctx.runner)
    ctx.results["table52"] = res
    return r_t52.write(res, ctx.out, ctx.runner.stored)


def step_table52_flexible(ctx: Context) -> list[Path]:
    params = _params(ctx, 20.0 if ctx.quick else None).replace(
        carbody=CarbodyParams(model="flexible"))
    cfg = table52.Table52Config(params=params, seeds=2 if ctx.quick else 10, command=ctx.command)
    res = table52.compute(cfg, ctx.runner)
    return r_t52.write(res, ctx.out, ctx.runner.stored,
                       stem=table52.stem_for(params), title="Table 5.2 with the flexible car body")


def step_flexible(ctx: Context) -> list[Path]:
    cfg = flexible_sensitivity.FlexibleConfig(command=ctx.command)
    if ctx.quick:
        cfg = flexible_sensitivity.FlexibleConfig(params=_params(ctx, 20.0), bending_hz=(8.0, 10.0, 14.0),
                                                  time_domain_hz=(10.0,), seeds=2, check_seeds=2,
                                                  n_freq=200, command=ctx.command)
    res = flexible_sensitivity.compute(cfg, ctx.runner)
    return r_flex.write(res, ctx.out)


def step_sensitivity(ctx: Context) -> list[Path]:
    cfg = sensitivity.SensitivityConfig()
    if ctx.quick:
        cfg = sensitivity.SensitivityConfig(lambda_max_values=(25, 150), lambda_min_values=(3,),
                                            factors=(1.0,), a_values=(9.5,), speeds_kmh=(440.0,),
                                            fda_bands=(150,), fda_cases=("case2",), n=800,
                                            n_fda=400)
    t52 = ctx.results.get("table52")
    ref = None
    if t52 is not None:
        b = next(r for r in t52["rows"] if r["case"] == "baseline")
        ref = {"rms_m_s2": {p: b[f"rms_acc_z_{p}_m_s2"] for p in ("front", "centre", "rear")},
               "wz_centre": b["wz_centre"], "source": "Table 5.2 baseline, seed "
               f"{t52.meta['report_seed']}, {t52.meta['duration_s']:g} s"}
    res = sensitivity.compute(cfg, ref, command=ctx.command)
    return r_sens.write(res, ctx.out)


def step_fmu_vs_native(ctx: Context) -> list[Path]:
    params = _params(ctx, 20.0 if ctx.quick else None)
    res = fmu_vs_native.compute(ctx.runner, params, 10.0 if ctx.quick else 20.0, ctx.command)
    return r_fmu.write(res, ctx.out)


def step_band(ctx: Context) -> list[Path]:
    params = _params(ctx, 20.0 if ctx.quick else None)
    res = band_sensitivity.compute(ctx.runner, ctx.results.get("table52"),
                                   1 if ctx.quick else 3, params, command=ctx.command)
    return r_band.write(res, ctx.out)


def step_variants(ctx: Context) -> list[Path]:
    cfg = fda_variants.VariantsConfig(command=ctx.command)
    if ctx.quick:
        cfg = fda_variants.VariantsConfig(params=_params(ctx, 20.0), seeds=2,
                                          bands=((3.0, 25.0), (3.0, 150.0)),
                                          orifice_factors=(0.45, 0.65), n_freq=300,
                                          command=ctx.command)
    res = fda_variants.compute(cfg, ctx.runner)
    return r_var.write(res, ctx.out)


def step_optimize(ctx: Context) -> list[Path]:
    cfg = (optimization.quick_config(command=ctx.command) if ctx.quick
           else optimization.OptimizationConfig(command=ctx.command))
    res = optimization.compute(cfg, ctx.runner,
                               checkpoint=optimization.checkpoint_path(ctx.runner))
    return r_opt.write(res, ctx.out)


def step_active(ctx: Context) -> list[Path]:
    # the references are the passive optimization's, as this run wrote them (or the
    # committed ones when that step was not run)
    ref, high = active_robust.references(ctx.out / "optimization" / "verified.json"
                                         if (ctx.out / "optimization" / "verified.json").exists()
                                         else active_robust.PASSIVE_RESULT)
    cfg = (active_robust.quick_config(ref, high, command=ctx.command) if ctx.quick
           else active_robust.ActiveRobustConfig(reference=ref, high_alpha=high,
                                                 command=ctx.command))
    res = active_robust.compute(cfg, ctx.runner,
                                checkpoint=active_robust.checkpoint_path(ctx.runner))
    return r_active.write(res, ctx.out)


def step_bench(ctx: Context) -> list[Path]:
    # three runs per setup, the median: a single run takes whatever else the machine is
    # doing into its ratio (the last single-run record had a load average of 1.4-2.0)
    rec = bench.run_bench(10.0 if ctx.quick else 100.0, repeat=1 if ctx.quick else 3,
                          setups=bench.DEFAULT_SETUPS + bench.SETUPS_3D,
                          table52=not ctx.quick,
                          table52_quick=not ctx.quick)
    rec["command"] = ctx.command
    atomic_write_json(ctx.out / "bench.json", rec)
    return [ctx.out / "bench.json"]


#: the cars of results/lateral/stability: name -> (preset, overrides, conicities)
LATERAL_CARS = {"ngt": ("ngt", None, (0.05, 0.1, 0.2, 0.3, 0.4)),
                "ngt_without_yaw_dampers": ("ngt", {"lateral": {"c_yd": 0.0}},
                                            (0.05, 0.1, 0.2, 0.3, 0.4)),
                "mb1": ("mb1", None, (0.05, 0.1, 0.2, 0.3, 0.4))}


def step_lateral_stability(ctx: Context) -> list[Path]:
    results = {}
    for name, (veh, over, lams) in LATERAL_CARS.items():
        cfg = stability.StabilityConfig(
            vehicle=veh, conicities=lams[1:4:2] if ctx.quick else lams,
            overrides=over,
            n_speeds=20 if ctx.quick else 60, time_domain=True,
            duration_s=5.0 if ctx.quick else 8.0, command=ctx.command)
        results[name] = stability.compute(cfg)
    return r_lat.write_stability(results, ctx.out / "lateral", ctx.command)


def step_lateral_ride(ctx: Context) -> list[Path]:
    cfg = lateral_ride.LateralRideConfig(command=ctx.command)
    if ctx.quick:
        cfg = lateral_ride.LateralRideConfig(params=_params(ctx, 20.0), speeds_kmh=(440.0,),
                                             conicities=(0.1,), seeds=2, command=ctx.command)
    res = lateral_ride.compute(cfg, ctx.runner)
    return r_lat.write_ride(res, ctx.out / "lateral")


#: the cases of results/lateral/nonlinear_stability: name -> (car, friction)
NONLINEAR_CASES = {"ngt_dry": ("ngt", 0.4), "ngt_wet": ("ngt", 0.2), "mb1_dry": ("mb1", 0.4),
                   "mb1_wet": ("mb1", 0.2)}


def step_lateral_nonlinear(ctx: Context) -> list[Path]:
    results = {}
    for name, (car, mu) in NONLINEAR_CASES.items():
        cfg = nonlinear_stability.NonlinearConfig(
            vehicle=car, profile="s1002-60e1", creep="polach", friction=mu,
            v_start_kmh=400.0 if ctx.quick else 600.0, v_end_kmh=100.0,
            decel_kmh_s=20.0 if ctx.quick else 2.5, command=ctx.command)
        results[name] = nonlinear_stability.compute(cfg)
        if ctx.quick:
            break
    return r_stab.write_nonlinear_set(results, ctx.out / "lateral", ctx.command)


def step_safety(ctx: Context) -> list[Path]:
    cfg = running_safety.SafetyConfig(command=ctx.command)
    if ctx.quick:
        cfg = running_safety.SafetyConfig(cases=(("curve R 600 m, 100 km/h", "curve-r600", 100.0,
                                                  20.0),), seeds=1, command=ctx.command)
    return r_lat.write_safety(running_safety.compute(cfg, ctx.runner), ctx.out / "lateral")


def step_yaw_fda(ctx: Context) -> list[Path]:
    cfg = (yaw_fda.quick_config(ctx.command) if ctx.quick
           else yaw_fda.YawStudyConfig(command=ctx.command))
    return r_yaw.write(yaw_fda.compute(cfg, ctx.runner), ctx.out / "yaw_fda")


def step_yaw_optimize(ctx: Context) -> list[Path]:
    cfg = (yaw_optimization.quick_config(command=ctx.command) if ctx.quick
           else yaw_optimization.YawOptConfig(command=ctx.command))
    res = yaw_optimization.compute(cfg, ctx.runner,
                                   checkpoint=yaw_optimization.checkpoint_path(ctx.runner))
    return r_yaw.write_optimization(res, ctx.out / "yaw_fda")


def step_combined_3d(ctx: Context) -> list[Path]:
    cfg = combined_3d.CombinedConfig(command=ctx.command)
    if ctx.quick:
        cfg = combined_3d.CombinedConfig(cases=("baseline", "case5"), speeds_kmh=(400.0,),
                                         seeds=1, duration_s=20.0, command=ctx.command)
    return r_lat.write_combined(combined_3d.compute(cfg, ctx.runner), ctx.out / "lateral")


def step_contact(ctx: Context) -> list[Path]:
    cfg = contact_geometry.ContactConfig(command=ctx.command)
    return r_contact.write(contact_geometry.compute(cfg), ctx.out / "lateral" / "contact_s1002_60e1")


#: (name, what it writes, step) in dependency order
STEPS: list[tuple[str, str, Callable]] = [
    ("quarter", "quarter_car_tables.md/.json", step_quarter),
    ("design", "design_method.md/.json, design/*.png", step_design),
    ("table52", "table_5_2.md/.csv/.json, report/", step_table52),
    ("table52_flexible", "table_5_2_flexible.md/.csv/.json, report_table_5_2_flexible/",
     step_table52_flexible),
    ("flexible", "flexible_sensitivity.md/.json, flexible_sensitivity/", step_flexible),
    ("sensitivity", "sensitivity_linear.md/.json, sensitivity/*.png", step_sensitivity),
    ("fmu_vs_native", "fmu_vs_native.md/.json", step_fmu_vs_native),
    ("band", "band_sensitivity.md/.json, band_sensitivity/", step_band),
    ("variants", "fda_variants.md/.json, fda_variants/", step_variants),
    ("optimize", "optimization/ (optimization.md, pareto.csv/png, verified.json)", step_optimize),
    ("active", "active_robust/ (active_robust.md/.json, verified.json, *.png)", step_active),
    ("lateral_stability", "lateral/stability.md/.json, lateral/stability_*", step_lateral_stability),
    ("lateral_ride", "lateral/ride.md/.json", step_lateral_ride),
    ("contact", "lateral/contact_s1002_60e1/ (contact.md/.json, contact_functions.csv)",
     step_contact),
    ("lateral_nonlinear", "lateral/nonlinear_stability.md/.json, lateral/nonlinear_*",
     step_lateral_nonlinear),
    ("safety", "lateral/safety.md/.json", step_safety),
    ("combined_3d", "lateral/combined.md/.json", step_combined_3d),
    ("yaw_fda", "yaw_fda/ (yaw_fda.md/.json, yaw_fda/critical_speed.png)", step_yaw_fda),
    ("yaw_optimize", "yaw_fda/ (optimization.md, pareto.csv/png, verified.json)",
     step_yaw_optimize),
    ("bench", "bench.json", step_bench),
]
STEP_NAMES = tuple(s[0] for s in STEPS)

#: the JSON file of each step whose ``meta`` names the command that wrote it
STEP_JSON = {"quarter": "quarter_car_tables.json", "design": "design_method.json",
             "table52": "table_5_2.json", "table52_flexible": "table_5_2_flexible.json",
             "flexible": "flexible_sensitivity.json", "sensitivity": "sensitivity_linear.json",
             "fmu_vs_native": "fmu_vs_native.json", "band": "band_sensitivity.json",
             "variants": "fda_variants.json", "optimize": "optimization/verified.json",
             "active": "active_robust/verified.json",
             "lateral_stability": "lateral/stability.json", "lateral_ride": "lateral/ride.json",
             "contact": "lateral/contact_s1002_60e1/contact.json",
             "lateral_nonlinear": "lateral/nonlinear_stability.json",
             "safety": "lateral/safety.json", "yaw_fda": "yaw_fda/yaw_fda.json",
             "combined_3d": "lateral/combined.json",
             "yaw_optimize": "yaw_fda/verified.json",
             "bench": "bench.json"}


def entry_from_files(out: Path, name: str, what: str) -> dict | None:
    """A manifest entry for a step of an earlier run, read from the step's own JSON.

    Used when ``MANIFEST.json`` has no entry for a step whose files are present (a
    folder written by runs of single steps), or an entry that names another command than
    the files do (a run stopped before it wrote the manifest): the command comes from the
    file's ``meta`` (or top-level ``command``), the wall time when the file records it.

    Parameters
    ----------
    out : Path
        The results folder.
    name : str
        The step, one of ``STEP_NAMES``; its JSON file is ``STEP_JSON[name]``.
    what : str
        What the step writes, for the entry's ``files``.
    """
    path = out / STEP_JSON[name]
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict):
        return None
    meta = data.get("meta", {})
    command = meta.get("command", data.get("command"))
    if not command:
        return None
    wall = meta.get("wall_time_s")
    return {"step": name, "files": what, "command": command,
            "wall_s": round(wall) if isinstance(wall, (int, float)) else None}


def regenerate(out: str | Path, runner: Runner, quick: bool = False, only=None,
               command: str = "ngt-fullcar results", log=print) -> list[Path]:
    """Run the steps (all, or ``only``) in order; write ``out/MANIFEST.md``.

    Parameters
    ----------
    out : str or Path
        The results folder (created if needed).
    runner : Runner
        Runs the simulations (and caches them).
    quick : bool
        Shorten every study (fewer seeds, shorter runs, coarser grids).
    only : iterable of str, optional
        The steps to run, names from ``STEP_NAMES``; None or empty: all.
    command : str
        The command that writes the files (passed to every step, named in the manifest).
    log : callable
        Called with one line as each step starts.
    """
    only = list(only) if only else list(STEP_NAMES)
    for name in only:
        if name not in STEP_NAMES:
            raise ParameterError(f"step {name!r} is not allowed: must be one of "
                                 f"{', '.join(STEP_NAMES)}")
    out = check_writable(out, "--out")
    runner.check()
    ctx = Context(out, runner, quick, command, {})
    t52 = out / "table_5_2.json"
    if "table52" not in only and t52.exists():  # later steps reuse the stored Table 5.2
        ctx.results["table52"] = Result.load(t52, "table52")
    written = []
    manifest = out / "MANIFEST.json"
    done = {}
    if manifest.exists():                 # steps not run now keep their last entry
        try:
            done = {r["step"]: r for r in json.loads(manifest.read_text()).get("steps", [])}
        except (ValueError, KeyError, TypeError):
            done = {}
    for name, what, _ in STEPS:
        if name in only:
            continue
        entry = entry_from_files(out, name, what)
        # the files are the record: a run stopped after writing them, before the
        # manifest, leaves an entry that names the command of an older run
        if entry and (name not in done or done[name].get("command") != entry["command"]):
            done[name] = entry
    for name, what, fn in STEPS:
        if name not in only:
            continue
        log(f"[results] {name}: {what} ...")
        t0 = time.perf_counter()
        files = fn(ctx)
        written += files
        done[name] = {"step": name, "files": what, "wall_s": round(time.perf_counter() - t0),
                      "command": command}
    steps = [done[n] for n, _, _ in STEPS if n in done]
    atomic_write_json(manifest, {"steps": steps})
    lines = ["# What is in this folder", "", md_.written_by(command), "",
             "Every file here is written by `ngt-fullcar results` (in this order; each file "
             "names the command inside it: markdown and HTML in their header, JSON in `meta`, "
             "PNG in its `Description` metadata), except `mutation*.md`/`.json` "
             "(`tools/mutation_score.py`).", ""]
    lines += md_.table(["step", "files", "wall time of its last run [s]", "written by"],
                       [[r["step"], r["files"], "-" if r.get("wall_s") is None else str(r["wall_s"]),
                          f"`{r['command']}`"] for r in steps])
    md_.write(out / "MANIFEST.md", lines)
    return written


#: the studies whose files ``rebuild`` re-renders from a stored result
REBUILD_KINDS = ("table52", "fda_variants", "optimization", "active_robust")


def rebuild(result_path: str | Path, out: str | Path | None = None,
            cache: str | Path = ".ngt_cache/runs") -> tuple[list[Path], list[str]]:
    """Re-render the study stored in ``result_path``; return (files, runs missing from cache).

    Parameters
    ----------
    result_path : str or Path
        The stored result, of a kind in ``REBUILD_KINDS``.
    out : str or Path, optional
        The folder to write into; None: the result's folder (its parent for an
        ``optimization`` result).
    cache : str or Path
        The run cache the report's runs of a ``table52`` result are read from.
    """
    result = Result.load(result_path)
    if result.kind not in REBUILD_KINDS:
        raise ParameterError(f"RESULT {result_path} holds a {result.kind!r} result: "
                             f"must be one of {', '.join(REBUILD_KINDS)}")
    if result.kind == "table52":   # every run key before anything is read or moved
        runs = result.data.get("report_runs", [])
        if not isinstance(runs, list):
            raise ParameterError(f"RESULT {result_path}: report_runs must be a list")
        for i, r in enumerate(runs):
            check_key(r.get("key") if isinstance(r, dict) else r,
                      f"RESULT {result_path}: report_runs[{i}].key")
    check_layout(result, result_path)
    here = Path(result_path).parent
    default = here.parent if result.kind in ("optimization", "active_robust") else here
    out = check_writable(out or default, "--out")
    store, missing = Cache(cache, on_corrupt="left out of the report"), []

    def load(key):
        r = store.load(key, True)
        if r is None:
            missing.append(key)
        return r

    write = {"fda_variants": lambda o: r_var.write(result, o),
             "optimization": lambda o: r_opt.write(result, o),
             "active_robust": lambda o: r_active.write(result, o),
             "table52": lambda o: r_t52.write(result, o, load)}[result.kind]
    return _staged(write, out, result_path, result.kind), missing


#: the top-level layout of each rebuilt result: key -> JSON type (beside ``meta``)
LAYOUTS = {"table52": {"rows": list, "stats": dict, "seeds": list, "ranking": dict,
                       "report_runs": list},
           "fda_variants": {"variants": dict},
           "optimization": {"variables": list, "objectives": list, "scenarios": list,
                            "pareto": list, "designs": list, "table51": list, "search": dict},
           "active_robust": {"variables": list, "objectives": list, "scenarios": list,
                             "designs": list, "front": list, "search": dict, "cost": dict,
                             "search_reference": dict}}


#: layout keys whose entries are plain values (names, numbers), not records
PLAIN_KEYS = ("seeds", "variables", "objectives", "search", "cost")


def check_layout(result: Result, where) -> None:
    """One line naming the first key of ``result`` that lacks its layout (``LAYOUTS``).

    Parameters
    ----------
    result : Result
        A result read from a file.
    where : str or Path
        The file, for the message.
    """
    if not isinstance(result.meta, dict) or not isinstance(result.meta.get("command"), str):
        raise ParameterError(f"RESULT {where}: meta is missing or has no command (not a "
                             "result this version writes)")
    for key, kind in LAYOUTS[result.kind].items():
        v = result.data.get(key)
        if not isinstance(v, kind):
            raise ParameterError(f"RESULT {where}: {key} is missing or not a JSON "
                                 f"{'array' if kind is list else 'object'}")
        items = v if kind is list else list(v.values())
        if key not in PLAIN_KEYS and not all(isinstance(x, dict) for x in items):
            raise ParameterError(f"RESULT {where}: every entry of {key} must be a JSON object")
    if result.kind == "table52" and not result.data["rows"]:
        raise ParameterError(f"RESULT {where}: rows is empty")


def _staged(write, out: Path, where, kind: str) -> list[Path]:
    """Render into a fresh folder inside ``out``, then move the files into ``out``: a
    result that passes ``check_layout`` but still lacks what a page needs is one line,
    and leaves the files already in ``out`` as they were."""
    import shutil
    import tempfile
    stage = Path(tempfile.mkdtemp(prefix=".rebuild-", dir=out))
    try:
        try:
            files = write(stage)
        except (KeyError, TypeError, AttributeError, IndexError, ValueError) as exc:
            raise ParameterError(f"RESULT {where} lacks the layout of a {kind} result this "
                                 f"version writes ({type(exc).__name__}: {exc})") from None
        for item in sorted(stage.iterdir()):
            dst = out / item.name
            if dst.is_dir() and item.is_dir():
                shutil.rmtree(dst)
            os.replace(item, dst)
        return [out / Path(f).relative_to(stage) for f in files]
    finally:
        shutil.rmtree(stage, ignore_errors=True)

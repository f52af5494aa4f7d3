"""FMU versus native FDA: the quarter car and the full car, all five Table 5.1 cases.

For each pair the same model runs once with the native Exudyn FDA and once with
our FMU (co-simulation, one doStep per Exudyn step) on the same excitation, and
we compare: rms car-body acceleration (0.5 % allowed, at every floor position),
Wz (0.01), the reduction against the baseline (0.2 percentage points) and the
normalized rms difference of the time histories (2 %).

Writes ``results/fmu_vs_native.md`` and ``.json``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..io import atomic_write_json, atomic_write_text
from ..parameters import ModelParams
from ..simulate import CASES, POSITIONS
from ..stats import reduction
from ..sweep import Cache, Task, run_tasks

LIMITS = {"rms_rel": 5e-3, "wz_abs": 0.01, "reduction_pp": 0.2, "nrms": 0.02}


def nrms(x, y) -> float:
    """||x - y|| / ||x|| over the samples."""
    x, y = np.asarray(x), np.asarray(y)
    return float(np.sqrt(np.mean((x - y) ** 2) / np.mean(x ** 2)))


# ---------------------------------------------------------------------------
# quarter car with the FMU (the native one is ngt_fullcar.model.quarter_car)
# ---------------------------------------------------------------------------

def quarter_car_fmu_run(car: str, fda, u: np.ndarray, step: float, fmu_path=None):
    """The quarter car of ``ngt_fullcar.model.quarter_car`` with the FDA as FMU.

    Returns (t, car-body acceleration, s_rel) on the step grid.
    """
    from ..model import quarter_car as qc
    from ..model._exu import simulation_settings
    from ..model.fda_fmu_coupling import AttachmentPoint, FmuCoupling, add_fmu_loads

    model = qc.build_quarter_car(car, None)
    b = model.builder
    lower = "wheel" if car == "road" else "bogie"
    markers = [(b.point(model.bodies["carbody"], [0, 0, 0]), b.point(model.bodies[lower], [0, 0, 0]))]
    names = add_fmu_loads(b, markers)
    coupling = FmuCoupling(model.mbs, [(AttachmentPoint(model.nodes["carbody"]),
                                        AttachmentPoint(model.nodes[lower]))],
                           names, fda, fmu_path, step)
    rows = np.asarray(u, float).tolist()
    n = len(rows) - 1
    inv_h = 1.0 / step

    def pre_step(mbs_, t):
        k = min(int(t * inv_h + 0.5), n)
        model.set_input(rows[k])
        coupling.pre_step(t)
        return True

    model.set_input(rows[0])
    mbs = model.mbs
    mbs.SetPreStepUserFunction(pre_step)
    mbs.Assemble()
    coupling.initialize()
    ss = simulation_settings(step, n * step, 0.8, 1e-8, False, step)
    try:
        mbs.SolveDynamic(ss)
    finally:
        coupling.close()
    acc = b.stored("carbody_acc")
    t = acc[:, 0]
    s_rel = coupling.series(t)["fda_s_rel"][:, 0]
    return t, acc[:, 1], s_rel


def quarter_car_pairs(car: str = "ngt", variants=("case1", "case2", "case3", "case4", "case5"),
                      duration: float = 20.0, seed: int = 1, step: float = 1e-3,
                      fmu_path=None) -> list[dict]:
    """Native vs FMU on one quarter car for several FDAs (one shared baseline)."""
    from ..fda import preset
    from ..model import quarter_car as qc
    from .quarter_car import excitation, input_history
    exc = excitation(car)
    t, u, du = input_history(exc, duration, step, seed)
    base = qc.build_quarter_car(car, None)
    qc.simulate(base, u, step)
    acc0 = base.builder.stored("carbody_acc")
    mask = acc0[:, 0] >= min(10.0, 0.5 * duration)
    rms0 = float(np.sqrt(np.mean(acc0[mask, 1] ** 2)))
    rows = []
    for variant in variants:
        fda = preset(variant)
        m = qc.build_quarter_car(car, fda)
        qc.simulate(m, u, step)
        a_n = m.builder.stored("carbody_acc")[:, 1]
        s_n = m.builder.stored("fda_damper_disp")[:, 3]
        _, a_f, s_f = quarter_car_fmu_run(car, fda, u, step, fmu_path)
        rn = float(np.sqrt(np.mean(a_n[mask] ** 2)))
        rf = float(np.sqrt(np.mean(a_f[mask] ** 2)))
        red_n, red_f = reduction(rms0, rn), reduction(rms0, rf)
        rows.append({"model": f"quarter car {car}, FDA {variant}", "duration_s": duration,
                     "seed": seed, "speed_kmh": exc.speed * 3.6, "psd": exc.psd,
                     "band_m": [exc.lambda_min, exc.lambda_max], "rms_baseline": rms0,
                     "rms_native": rn, "rms_fmu": rf, "rms_rel_diff": abs(rf / rn - 1),
                     "reduction_native_pct": red_n, "reduction_fmu_pct": red_f,
                     "reduction_diff_pp": abs(red_f - red_n),
                     "nrms_acc": nrms(a_n[mask], a_f[mask]), "nrms_s_rel": nrms(s_n[mask], s_f[mask])})
    return rows


# ---------------------------------------------------------------------------
# full car: the Table 5.2 runs of the table seed (read from the cache when there)
# ---------------------------------------------------------------------------

def full_car_pairs(params: ModelParams, cache_dir, jobs=None, fmu_path=None,
                   progress: bool = True) -> list[dict]:
    if fmu_path is None:  # resolve as table52 does, so both share the cached runs
        from ..fmu_build import fmu_path as built_fmu
        fmu_path = str(built_fmu())
    tasks = [Task("baseline", "none", params, keep_series=True)]
    for case in CASES[1:]:
        for mode in ("native", "fmu"):
            tasks.append(Task(case, mode, params, None, fmu_path, keep_series=True))
    res = run_tasks(tasks, Cache(cache_dir), jobs=jobs, progress=progress)
    base = res[0].summary
    out = []
    for k, case in enumerate(CASES[1:]):
        nat, fmu = res[1 + 2 * k], res[2 + 2 * k]
        sn, sf = nat.summary, fmu.summary
        row = {"model": f"full car {case}", "duration_s": sn["duration_s"], "seed": sn["seed"],
               "wall_native_s": sn["wall_time_s"], "wall_fmu_s": sf["wall_time_s"]}
        mask = nat.series["t"] >= (1 - params.run.eval_fraction) * params.run.duration - 1e-12
        for p in POSITIONS:
            row[f"rms_native_{p}"] = sn["rms_acc_z_m_s2"][p]
            row[f"rms_fmu_{p}"] = sf["rms_acc_z_m_s2"][p]
            row[f"rms_rel_diff_{p}"] = abs(sf["rms_acc_z_m_s2"][p] / sn["rms_acc_z_m_s2"][p] - 1)
            row[f"wz_abs_diff_{p}"] = abs(sf["wz"][p] - sn["wz"][p])
            rb = base["rms_acc_z_m_s2"][p]
            row[f"reduction_diff_pp_{p}"] = abs(reduction(rb, sf["rms_acc_z_m_s2"][p])
                                                - reduction(rb, sn["rms_acc_z_m_s2"][p]))
            row[f"nrms_acc_{p}"] = nrms(nat.series[f"acc_z_{p}"][mask], fmu.series[f"acc_z_{p}"][mask])
        row["nrms_s_rel"] = nrms(nat.series["fda_s_rel"][mask], fmu.series["fda_s_rel"][mask])
        row["rms_rel_diff"] = max(row[f"rms_rel_diff_{p}"] for p in POSITIONS)
        row["wz_abs_diff"] = max(row[f"wz_abs_diff_{p}"] for p in POSITIONS)
        row["reduction_diff_pp"] = max(row[f"reduction_diff_pp_{p}"] for p in POSITIONS)
        row["nrms_acc"] = max(row[f"nrms_acc_{p}"] for p in POSITIONS)
        row["wall_ratio_fmu_native"] = sf["wall_time_s"] / sn["wall_time_s"]
        out.append(row)
    return out


def passes(row: dict) -> bool:
    return (row["rms_rel_diff"] <= LIMITS["rms_rel"] and row.get("wz_abs_diff", 0) <= LIMITS["wz_abs"]
            and row["reduction_diff_pp"] <= LIMITS["reduction_pp"] and row["nrms_acc"] <= LIMITS["nrms"])


def run_fmu_vs_native(out: str | Path = "results", params: ModelParams | None = None,
                      cache_dir=".ngt_cache/runs", jobs=None, quarter_duration: float = 20.0,
                      progress: bool = True) -> dict:
    """Both comparisons; writes ``out/fmu_vs_native.md`` and ``.json``."""
    from ..simulate import software_versions
    params = params or ModelParams()
    quarter = quarter_car_pairs("ngt", ("case1", "case2", "case3", "case4", "case5", "ngt-quarter"),
                                quarter_duration)
    full = full_car_pairs(params, cache_dir, jobs, progress=progress)
    doc = {"limits": LIMITS, "quarter_car": quarter, "full_car": full,
           "all_pass": all(passes(r) for r in quarter + full),
           "software": software_versions()}
    atomic_write_json(Path(out) / "fmu_vs_native.json", doc)
    atomic_write_text(Path(out) / "fmu_vs_native.md", format_markdown(doc, params))
    return doc


def _bench_ratio(path: Path = Path("results") / "bench.json") -> str:
    """' (FMU/native x.xx for case 2)' from a stored benchmark, or ''."""
    import json
    try:
        st = json.loads(path.read_text())["setups"]
        return f" (FMU/native {st['fmu']['wall_s_median'] / st['native']['wall_s_median']:.2f} for case 2)"
    except (OSError, KeyError, ValueError, ZeroDivisionError):
        return ""


def _e(x) -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.2e}"


def format_markdown(doc: dict, params: ModelParams) -> str:
    L = doc["limits"]
    lines = ["# FMU versus native FDA", "",
             "Written by `scenarios/fmu_vs_native.py`; do not edit by hand.", "",
             f"Limits (issue 5): rms within {100 * L['rms_rel']:.1f} %, Wz within {L['wz_abs']}, "
             f"reduction within {L['reduction_pp']} pp, normalized rms difference of the time "
             f"histories below {100 * L['nrms']:.0f} %. Coupling: one FMU doStep per Exudyn step "
             f"({params.solver.step * 1e3:g} ms), explicit, inputs linearly extrapolated with "
             "their rates (see ngt_fullcar/model/fda_fmu_coupling.py).", "",
             "## Quarter cars", "",
             "| model | duration [s] | rms native [m/s^2] | rms FMU | rel. diff | reduction native [%] "
             "| FMU [%] | diff [pp] | nrms acc | nrms s_rel | pass |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in doc["quarter_car"]:
        lines.append(f"| {r['model']} | {r['duration_s']:g} | {r['rms_native']:.5f} | {r['rms_fmu']:.5f} | "
                     f"{_e(r['rms_rel_diff'])} | {r['reduction_native_pct']:.3f} | "
                     f"{r['reduction_fmu_pct']:.3f} | {_e(r['reduction_diff_pp'])} | "
                     f"{_e(r['nrms_acc'])} | {_e(r['nrms_s_rel'])} | {'yes' if passes(r) else 'NO'} |")
    lines += ["", f"## Full car, Test Track 3, {params.run.speed * 3.6:.0f} km/h, "
              f"{params.run.duration:g} s, seed {params.run.seed} (the Table 5.2 runs)", "",
              "Worst of the three floor positions (front, centre, rear):", "",
              "| case | max rms rel. diff | max Wz diff | max reduction diff [pp] | max nrms acc "
              "| nrms s_rel | wall native [s] | wall FMU [s] | FMU/native | pass |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for r in doc["full_car"]:
        lines.append(f"| {r['model'].split()[-1]} | {_e(r['rms_rel_diff'])} | {_e(r['wz_abs_diff'])} | "
                     f"{_e(r['reduction_diff_pp'])} | {_e(r['nrms_acc'])} | {_e(r['nrms_s_rel'])} | "
                     f"{r['wall_native_s']:.1f} | {r['wall_fmu_s']:.1f} | "
                     f"{r['wall_ratio_fmu_native']:.2f} | {'yes' if passes(r) else 'NO'} |")
    lines += ["", "Wall times are those of the stored runs, which ran two at a time beside other "
              "jobs; the benchmark (`ngt-fullcar bench`, results/bench.json) times the setups on "
              "an idle machine" + _bench_ratio() + ".", "",
              f"All pass: {'yes' if doc['all_pass'] else 'NO'}.", "",
              "Software: " + ", ".join(f"{k} {v}" for k, v in doc["software"].items()
                                       if k != "platform"), ""]
    return "\n".join(lines)

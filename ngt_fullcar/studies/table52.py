"""Reproduce the study's Table 5.2: baseline and FDA cases 1-5 on Test Track 3.

For every seed (common random numbers: all cases of one seed see the same track)
we run the baseline and the five FDA designs of Table 5.1, with the FDA native
and as FMU. Seed 1 is the row of the table (the study had one realization);
all seeds give the mean and the 95 % confidence interval (Student t) of each
case's reduction of the rms car-body vertical acceleration.

Outputs (atomic): ``results/table_5_2.md``, ``.csv``, ``.json`` and the comfort
report ``results/report/index.html`` with its PNGs.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from ..io import atomic_write_json, atomic_write_text
from ..parameters import ModelParams, ParameterError
from ..simulate import CASES, POSITIONS, TABLE_POSITION
from ..stats import mean_ci95 as mean_ci, reduction
from ..sweep import Cache, Task, run_tasks

#: the study's Table 5.2 (REFERENCE.md section 7): rms acc z [m/s^2], Wz, reduction [%]
STUDY = {"baseline": (0.1778, 1.72, None), "case1": (0.1729, 1.70, 2.74),
         "case2": (0.1671, 1.66, 6.03), "case3": (0.1727, 1.69, 2.86),
         "case4": (0.1703, 1.68, 4.22), "case5": (0.1656, 1.66, 6.86)}
#: the study's ranking of the reductions: 5 > 2 > 4 > 3 ~ 1
STUDY_RANKING = ("case5", "case2", "case4", "case3", "case1")


def build_tasks(params: ModelParams, seeds: list[int], modes: list[str],
                fmu_path: str | None, report_seed: int,
                mc_modes: list[str] | None = None) -> list[Task]:
    """The table seed runs every mode; the other seeds run ``mc_modes`` (default all)."""
    tasks = []
    for seed in seeds:
        p = ModelParams.from_dict({"run": {"seed": seed}}, params)
        keep = seed == report_seed
        tasks.append(Task("baseline", "none", p, keep_series=keep, tag={"seed": seed}))
        for case in CASES[1:]:
            for mode in (modes if keep or mc_modes is None else mc_modes):
                tasks.append(Task(case, mode, p, None, fmu_path if mode == "fmu" else None,
                                  keep_series=keep, tag={"seed": seed}))
    return tasks


def analyse(results, modes: list[str], report_seed: int) -> dict:
    """Rows of the table and the Monte-Carlo statistics."""
    by = {}
    for r in results:
        if r is None:
            continue
        s = r.summary
        by[(s["case"], s["fda"], s["seed"])] = s
    seeds = sorted({k[2] for k in by})
    rows = []
    stats = {}
    for case in CASES:
        for mode in (["none"] if case == "baseline" else modes):
            s = by.get((case, mode, report_seed))
            base = by.get(("baseline", "none", report_seed))
            if s is None or base is None:
                continue
            study_rms, study_wz, study_red = STUDY[case]
            row = {"case": case, "fda": mode, "seed": report_seed,
                   "position": TABLE_POSITION,
                   "rms_acc_z_m_s2": s["rms_acc_z_m_s2"][TABLE_POSITION],
                   "rms_acc_z_dyn_m_s2": s["rms_acc_z_dyn_m_s2"][TABLE_POSITION],
                   "rms_acc_z_qs_m_s2": s["rms_acc_z_qs_m_s2"][TABLE_POSITION],
                   "rms_acc_z_body_m_s2": s["rms_acc_z_body_m_s2"][TABLE_POSITION],
                   "wz": s["wz"][TABLE_POSITION],
                   "n_mv_vertical": s["n_mv_vertical"][TABLE_POSITION],
                   "reduction_pct": None if case == "baseline" else reduction(
                       base["rms_acc_z_m_s2"][TABLE_POSITION], s["rms_acc_z_m_s2"][TABLE_POSITION]),
                   "reduction_dyn_pct": None if case == "baseline" else reduction(
                       base["rms_acc_z_dyn_m_s2"][TABLE_POSITION],
                       s["rms_acc_z_dyn_m_s2"][TABLE_POSITION]),
                   "study_rms_acc_z_m_s2": study_rms, "study_wz": study_wz,
                   "study_reduction_pct": study_red}
            for p in POSITIONS:
                row[f"rms_acc_z_{p}_m_s2"] = s["rms_acc_z_m_s2"][p]
                row[f"rms_acc_z_dyn_{p}_m_s2"] = s["rms_acc_z_dyn_m_s2"][p]
                row[f"wz_{p}"] = s["wz"][p]
            row["diff_rms_acc_z_m_s2"] = row["rms_acc_z_m_s2"] - study_rms
            row["diff_wz"] = row["wz"] - study_wz
            row["diff_reduction_pp"] = (None if study_red is None
                                        else row["reduction_pct"] - study_red)
            row["max_wheel_force_N"] = s["max_wheel_force_N"]
            row["min_wheel_force_N"] = s["min_wheel_force_N"]
            rows.append(row)
            # statistics over seeds
            reds, reds_dyn, wzs, rmss = [], [], [], []
            for seed in seeds:
                sc, sb = by.get((case, mode, seed)), by.get(("baseline", "none", seed))
                if sc is None or sb is None:
                    continue
                rmss.append(sc["rms_acc_z_m_s2"][TABLE_POSITION])
                wzs.append(sc["wz"][TABLE_POSITION])
                if case != "baseline":
                    reds.append(reduction(sb["rms_acc_z_m_s2"][TABLE_POSITION],
                                          sc["rms_acc_z_m_s2"][TABLE_POSITION]))
                    reds_dyn.append(reduction(sb["rms_acc_z_dyn_m_s2"][TABLE_POSITION],
                                              sc["rms_acc_z_dyn_m_s2"][TABLE_POSITION]))
            st = {"n_seeds": len(rmss)}
            st["rms_mean"], st["rms_ci95"], _ = mean_ci(rmss)
            st["wz_mean"], st["wz_ci95"], _ = mean_ci(wzs)
            if reds:
                st["reduction_mean_pct"], st["reduction_ci95_pct"], st["reduction_sd_pct"] = mean_ci(reds)
                st["reduction_dyn_mean_pct"], st["reduction_dyn_ci95_pct"], _ = mean_ci(reds_dyn)
                lo = st["reduction_mean_pct"] - st["reduction_ci95_pct"]
                if len(reds) >= 2:
                    st["significant"] = bool(lo > 0)
                st["reductions_pct"] = reds
            stats[f"{case}/{mode}"] = st
    ranking = {}
    for mode in modes:
        means = {c: stats.get(f"{c}/{mode}", {}).get("reduction_mean_pct") for c in CASES[1:]}
        if all(v is not None for v in means.values()):
            order = sorted(means, key=lambda c: -means[c])
            n = min(stats.get(f"{c}/{mode}", {}).get("n_seeds", 0) for c in CASES[1:])
            ranking[mode] = {"order": order, "n_seeds": n,
                             "study_order_holds": _ranking_holds(means)}
    return {"rows": rows, "stats": stats, "seeds": seeds, "ranking": ranking}


def _ranking_holds(means: dict) -> bool:
    """5 > 2 > 4 > {3, 1} (3 ~ 1: their order is not tested)."""
    return means["case5"] > means["case2"] > means["case4"] > max(means["case3"], means["case1"])


def _fmt(v, nd=4):
    if v is None:
        return "-"
    if isinstance(v, float):
        if not math.isfinite(v):
            return "-"
        return f"{v:.{nd}f}"
    return str(v)


def write_tables(out: Path, analysis: dict, meta: dict) -> None:
    rows, stats = analysis["rows"], analysis["stats"]
    # CSV
    buf = io.StringIO()
    if rows:
        w = csv.DictWriter(buf, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    atomic_write_text(out / "table_5_2.csv", buf.getvalue())
    atomic_write_json(out / "table_5_2.json", {"meta": meta, **analysis})
    # Markdown
    md = ["# Table 5.2 reproduced: rms car-body vertical acceleration and Wz",
          "",
          "Written by `scenarios/table_5_2.py` (`ngt-fullcar table52`); do not edit by hand.",
          "",
          f"- speed {meta['speed_kmh']:.0f} km/h, {meta['duration_s']:.0f} s simulated, "
          f"evaluation over the last {100 * meta['eval_fraction']:.0f} % of the run; step "
          f"{meta['step_s'] * 1e3:g} ms",
          f"- irregularities ERRI B176 {meta['psd_vertical']} / {meta['psd_crosslevel']}, "
          f"wavelengths {meta['lambda_min_m']:g}-{meta['lambda_max_m']:g} m; layout "
          f"{meta['layout']}",
          f"- table row: seed {meta['report_seed']}; statistics over seeds {analysis['seeds']} "
          f"(common random numbers: every case of a seed sees the same track)",
          f"- position: car-body floor at the {TABLE_POSITION} (all three below); "
          "'dyn' is the acceleration minus the quasi-static part of the design geometry "
          "(v^2 times its vertical curvature); 'body' is what a floor accelerometer reads "
          "(car-body frame: rolled with the cant, with the design centripetal acceleration "
          "in curves), less 1 g",
          "",
          "| case | FDA | rms acc z [m/s^2] | study | diff | rms dyn [m/s^2] | rms body [m/s^2] "
          "| Wz | study | diff | reduction [%] | study | diff [pp] | N_MV (z only) |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['case']} | {r['fda']} | {_fmt(r['rms_acc_z_m_s2'])} | "
                  f"{_fmt(r['study_rms_acc_z_m_s2'])} | {_fmt(r['diff_rms_acc_z_m_s2'])} | "
                  f"{_fmt(r['rms_acc_z_dyn_m_s2'])} | {_fmt(r['rms_acc_z_body_m_s2'])} | "
                  f"{_fmt(r['wz'], 2)} | {_fmt(r['study_wz'], 2)} | "
                  f"{_fmt(r['diff_wz'], 2)} | {_fmt(r['reduction_pct'], 2)} | "
                  f"{_fmt(r['study_reduction_pct'], 2)} | {_fmt(r['diff_reduction_pp'], 2)} | "
                  f"{_fmt(r['n_mv_vertical'], 2)} |")
    md += ["", "## All three floor positions (table seed)", "",
           "| case | FDA | rms front | rms centre | rms rear | dyn front | dyn centre | dyn rear "
           "| Wz front | Wz centre | Wz rear |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['case']} | {r['fda']} | " + " | ".join(
            _fmt(r[f"rms_acc_z_{p}_m_s2"]) for p in POSITIONS) + " | " + " | ".join(
            _fmt(r[f"rms_acc_z_dyn_{p}_m_s2"]) for p in POSITIONS) + " | " + " | ".join(
            _fmt(r[f"wz_{p}"], 2) for p in POSITIONS) + " |")
    md += ["", f"## Monte-Carlo statistics over {len(analysis['seeds'])} seeds", "",
           "| case | FDA | seeds | mean rms [m/s^2] | mean Wz | reduction mean [%] | 95 % CI [%] | "
           "dyn reduction mean [%] | significant (CI > 0) |", "|---|---|---|---|---|---|---|---|---|"]
    for key, st in stats.items():
        case, mode = key.split("/")
        ci = st.get("reduction_ci95_pct")
        ci_txt = "-" if ci is None or not math.isfinite(ci) else "+-" + _fmt(ci, 2)
        md.append(f"| {case} | {mode} | {st['n_seeds']} | {_fmt(st['rms_mean'])} | {_fmt(st['wz_mean'], 2)} | "
                  f"{_fmt(st.get('reduction_mean_pct'), 2)} | {ci_txt} | "
                  f"{_fmt(st.get('reduction_dyn_mean_pct'), 2)} | "
                  f"{'-' if case == 'baseline' else '- (one seed)' if 'significant' not in st else ('yes' if st['significant'] else 'no')} |")
    md += [""]
    for mode, rk in analysis["ranking"].items():
        md.append(f"- ranking of the mean reductions ({mode}, {rk['n_seeds']} seed(s)): {' > '.join(rk['order'])}; "
                  f"the study's 5 > 2 > 4 > 3 ~ 1 {'holds' if rk['study_order_holds'] else 'does not hold'}")
    md += ["", "Software: " + ", ".join(f"{k} {v}" for k, v in meta["software"].items()
                                       if k != "platform"), ""]
    atomic_write_text(out / "table_5_2.md", "\n".join(md) + "\n")


def run_table52(out: str | Path = "results", seeds: int = 10, speed_kmh: float = 440.0,
                duration_s: float = 100.0, modes: tuple[str, ...] = ("native", "fmu"),
                jobs: int | None = None, scheduler=None, cache_dir: str | Path = ".ngt_cache/runs",
                params: ModelParams | None = None, fmu_path: str | None = None,
                report: bool = True, progress: bool = True,
                mc_modes: tuple[str, ...] | None = ("native",)) -> dict:
    """Run the study and write the tables and the report. Returns the analysis.

    The table seed runs every mode in ``modes``; the further Monte-Carlo seeds run
    ``mc_modes`` only (default native: the FMU agrees with it to about 1e-4, see
    results/fmu_vs_native.md, and would double the cost); None runs all modes.
    """
    from ..simulate import software_versions
    if seeds < 1:
        raise ParameterError(f"seeds = {seeds} is not allowed: must be >= 1")
    for m in modes:
        if m not in ("native", "fmu"):
            raise ParameterError(f"mode {m!r} is not allowed: must be native or fmu")
    params = params or ModelParams()
    params = ModelParams.from_dict({"run": {"speed": speed_kmh / 3.6, "duration": duration_s}},
                                   params)
    report_seed = params.run.seed
    seed_list = [report_seed + k for k in range(seeds)]
    if "fmu" in modes and fmu_path is None:
        from ..fmu_build import fmu_path as built_fmu
        fmu_path = str(built_fmu())
    mc = None if mc_modes is None else [m for m in mc_modes if m in modes] or list(modes[:1])
    tasks = build_tasks(params, seed_list, list(modes), fmu_path, report_seed, mc)
    cache = Cache(cache_dir)
    results = run_tasks(tasks, cache, jobs=jobs, scheduler=scheduler, progress=progress)
    analysis = analyse(results, list(modes), report_seed)
    tr = params.track
    meta = {"speed_kmh": speed_kmh, "duration_s": duration_s,
            "eval_fraction": params.run.eval_fraction, "step_s": params.solver.step,
            "psd_vertical": tr.psd_vertical, "psd_crosslevel": tr.psd_crosslevel,
            "lambda_min_m": tr.lambda_min, "lambda_max_m": tr.lambda_max, "layout": tr.layout,
            "report_seed": report_seed, "modes": list(modes),
            "mc_modes": list(modes) if mc is None else mc, "software": software_versions(),
            "params": params.to_dict()}
    out = Path(out)
    write_tables(out, analysis, meta)
    if report:
        from ..report import write_report
        seed_runs = [r for t, r in zip(tasks, results)
                     if r is not None and t.params.run.seed == report_seed]
        write_report(out / "report", seed_runs, analysis, meta)
    return analysis

"""Table 5.2: markdown, CSV and the HTML comfort report from a ``table52`` result."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Callable

from .. import reference
from ..constants import FDA_CASES, POSITIONS, TABLE_POSITION
from ..io import atomic_write_text
from . import fmt, markdown, plots, report
from .html import figure, section, table, text, write_page

STEM = "table_5_2"


def write(result, out: str | Path, load_run: Callable | None = None, stem: str = STEM,
          title: str = "Table 5.2 reproduced") -> list[Path]:
    """Write ``<stem>.md``, ``.csv``, ``.json`` and (with ``load_run``) ``report/index.html``.

    ``load_run(key)`` returns the stored run (with series) of a key in
    ``result["report_runs"]``; without it the report is not written.

    Parameters
    ----------
    result : Result
        A ``table52`` result.
    out : str or Path
        The folder to write into.
    load_run : callable, optional
        ``load_run(key)`` returns the stored run of a key, or None; None: no report.
    stem : str
        The name of the files, without suffix; another than ``STEM`` puts the report in
        ``report_<stem>``.
    title : str
        The title of the markdown file and the report.
    """
    out = Path(out)
    files = [result.save(out / f"{stem}.json"), write_csv(result, out / f"{stem}.csv"),
             write_markdown(result, out / f"{stem}.md", title)]
    if load_run is not None:
        files.append(write_report(result, out / "report" if stem == STEM else out / f"report_{stem}",
                                  load_run, title))
    return files


def write_csv(result, path: Path) -> Path:
    rows = result["rows"]
    buf = io.StringIO()
    if rows:
        w = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    atomic_write_text(path, buf.getvalue())
    return path


def _significant(st: dict, case: str) -> str:
    if case == "baseline":
        return "-"
    if "significant" not in st:
        return "- (one seed)"
    return "yes" if st["significant"] else "no"


def write_markdown(result, path: Path, title: str) -> Path:
    """Write the markdown table of Table 5.2, the three positions and the statistics.

    Parameters
    ----------
    result : Result
        A ``table52`` result.
    path : Path
        The markdown file to write.
    title : str
        The title in the first heading.
    """
    m, rows, stats = result.meta, result["rows"], result["stats"]
    f4 = lambda v: fmt.fixed(v, 4)  # noqa: E731
    f2 = lambda v: fmt.fixed(v, 2)  # noqa: E731
    L = [f"# {title}: rms car-body vertical acceleration and Wz", "",
         markdown.written_by(m["command"]), "",
         f"- speed {m['speed_kmh']:.0f} km/h, {m['duration_s']:g} s simulated, evaluation over the "
         f"last {100 * m['eval_fraction']:.0f} % of the run; step {m['step_s'] * 1e3:g} ms",
         f"- irregularities ERRI B176 {m['psd_vertical']} / {m['psd_crosslevel']}, wavelengths "
         f"{m['lambda_min_m']:g}-{m['lambda_max_m']:g} m; layout {m['layout']}",
         f"- table row: seed {m['report_seed']}; statistics over seeds {result['seeds']} (common "
         "random numbers: every case of a seed sees the same track)",
         f"- position: car-body floor at the {TABLE_POSITION} (all three below); 'dyn' is the "
         "acceleration minus the quasi-static part of the design geometry (v^2 times its vertical "
         "curvature); 'body' is what a floor accelerometer reads (car-body frame: rolled with the "
         "cant, with the design centripetal acceleration in curves), less 1 g"]
    if m.get("carbody"):
        cb = m["carbody"]
        L.append(f"- car body: {cb['model']}" + (
            f", free-free modes {', '.join(fmt.fixed(f, 2) for f in cb['free_modes_hz'])} Hz, "
            f"modal damping {cb['damping_ratio']:g}" if cb["model"] == "flexible" else ""))
    if m.get("fda_overrides"):
        L.append(f"- FDA changes on every Table 5.1 design: {m['fda_overrides']}")
    L += [""]
    L += markdown.table(
        ["case", "FDA", "rms acc z [m/s^2]", "study", "diff", "rms dyn [m/s^2]", "rms body [m/s^2]",
         "Wz", "study", "diff", "reduction [%]", "study", "diff [pp]", "N_MV (z only)"],
        [[r["case"] + ("" if r.get("valid", True) else " (!)"), r["fda"], f4(r["rms_acc_z_m_s2"]),
          f4(r["study_rms_acc_z_m_s2"]),
          f4(r["diff_rms_acc_z_m_s2"]), f4(r["rms_acc_z_dyn_m_s2"]), f4(r["rms_acc_z_body_m_s2"]),
          f2(r["wz"]), f2(r["study_wz"]), f2(r["diff_wz"]), f2(r["reduction_pct"]),
          f2(r["study_reduction_pct"]), f2(r["diff_reduction_pp"]), f2(r["n_mv_vertical"])]
         for r in rows])
    invalid = [r for r in rows if not r.get("valid", True)]
    if invalid:
        L += ["", "(!) outside the model's validity: a wheel is in tension during "
              + ", ".join(f"{100 * r['contact_loss_share']:.2f} % ({r['case']}, {r['fda']})"
                          for r in invalid) + " of the evaluation window (the linear contact "
              "does not model lifting wheels)."]
    L += ["", "## All three floor positions (table seed)", ""]
    L += markdown.table(
        ["case", "FDA"] + [f"rms {p}" for p in POSITIONS] + [f"dyn {p}" for p in POSITIONS]
        + [f"Wz {p}" for p in POSITIONS],
        [[r["case"], r["fda"]] + [f4(r[f"rms_acc_z_{p}_m_s2"]) for p in POSITIONS]
         + [f4(r[f"rms_acc_z_dyn_{p}_m_s2"]) for p in POSITIONS]
         + [f2(r[f"wz_{p}"]) for p in POSITIONS] for r in rows])
    L += ["", f"## Monte-Carlo statistics over {len(result['seeds'])} seeds", ""]
    srows = []
    for key, st in stats.items():
        case, mode = key.split("/")
        srows.append([case, mode, st["n_seeds"], f4(st["rms_mean"]), f2(st["wz_mean"]),
                      f2(st.get("reduction_mean_pct")),
                      "-" if st.get("reduction_ci95_pct") is None else "+-" + f2(st.get("reduction_ci95_pct")),
                      f2(st.get("reduction_dyn_mean_pct")), _significant(st, case)])
    L += markdown.table(["case", "FDA", "seeds", "mean rms [m/s^2]", "mean Wz", "reduction mean [%]",
                         "95 % CI [%]", "dyn reduction mean [%]", "significant (CI > 0)"], srows)
    L += [""]
    for mode, rk in result["ranking"].items():
        L.append(f"- ranking of the mean reductions ({mode}, {rk['n_seeds']} seed(s)): "
                 f"{' > '.join(rk['order'])}; the study's 5 > 2 > 4 > 3 ~ 1 "
                 f"{'holds' if rk['study_order_holds'] else 'does not hold'}")
    L += ["", "Software: " + ", ".join(f"{k} {v}" for k, v in m["software"].items()
                                       if k != "platform")]
    return markdown.write(path, L)


def seeds_cell(st: dict, n_seeds: int) -> str:
    """The mean reduction with its 95 % interval, and the number of seeds behind it when
    that is not the table's ``n_seeds`` (the FMU runs only the first seed by default)."""
    cell = fmt.pm(st.get("reduction_mean_pct"), st.get("reduction_ci95_pct"))
    n = st.get("n_seeds")
    if cell and cell != "-" and n is not None and n != n_seeds:
        cell += f" ({n} seed{'s' if n != 1 else ''})"
    return cell


def write_report(result, out: Path, load_run: Callable, title: str) -> Path:
    """The comfort report: summary, comparison, one section per run, the model.

    Parameters
    ----------
    result : Result
        A ``table52`` result.
    out : Path
        The folder of the report (created); ``index.html`` and the figures go there.
    load_run : callable
        ``load_run(key)`` returns the stored run (with series) of a key in
        ``result["report_runs"]``, or None (that run is left out).
    title : str
        The title of the report, in its page title.
    """
    out.mkdir(parents=True, exist_ok=True)
    m, cmd = result.meta, result.meta["command"]
    runs = [load_run(r["key"]) for r in result["report_runs"]]
    runs = [r for r in runs if r is not None and r.series]
    base = next((r for r in runs if r.summary["case"] == "baseline"), None)
    pos = TABLE_POSITION
    stats = result["stats"]
    n_seeds = len(result["seeds"])

    # summary ---------------------------------------------------------------
    srows = []
    for r in result["rows"]:
        st = stats.get(f"{r['case']}/{r['fda']}", {})
        srows.append([r["case"], r["fda"], fmt.num(r["rms_acc_z_m_s2"]),
                      fmt.num(r["study_rms_acc_z_m_s2"]), fmt.fixed(r["wz"]), fmt.fixed(r["study_wz"]),
                      fmt.fixed(r["reduction_pct"]), fmt.fixed(r["study_reduction_pct"]),
                      seeds_cell(st, n_seeds)])
    modes = list(m["modes"])
    series = {}
    for mode in modes:
        mean, half, n = report.ci_series(stats, list(FDA_CASES), mode)
        series[f"ours, {mode}" + (f" ({n} seeds: mean, 95 % CI)" if n > 1 else " (one seed)")] = (mean, half)
    chart = plots.reduction_bars(list(FDA_CASES), series,
                                 [reference.TABLE_5_2[c]["reduction"] for c in FDA_CASES],
                                 out / "reductions.png", cmd,
                                 f"Reduction of the rms floor acceleration ({pos}) against the baseline")
    summary = section("summary", "Summary", [
        text(f"{fmt.num(m['speed_kmh'])} km/h, {fmt.num(m['duration_s'])} s simulated on "
             f"{m['layout']}, ERRI B176 {m['psd_vertical']} / {m['psd_crosslevel']} in "
             f"{m['lambda_min_m']:g}-{m['lambda_max_m']:g} m; evaluation over the last "
             f"{100 * m['eval_fraction']:.0f} %; floor at the car-body {pos}. Row: seed "
             f"{m['report_seed']}; the last column is the mean over {n_seeds} seeds with its 95 % "
             "confidence interval (common random numbers)."),
        table(["case", "FDA", "rms acc z [m/s²]", "study", "Wz", "study", "reduction [%]", "study",
               f"reduction, {n_seeds} seeds [%]"], srows),
        figure(chart, "Reductions of the rms floor acceleration: ours (mean and 95 % CI) and the "
                      "study's single realization.")])

    # comparison --------------------------------------------------------------
    native = [r for r in runs if r.summary["fda"] in ("none", modes[0])]
    comp = [report.positions_table([r for r in runs])]
    f_psd = plots.floor_psd(native, pos, out / "comparison_psd.png", cmd,
                            title=f"PSD of the floor acceleration ({pos}), all cases ({modes[0]})")
    f_run = plots.running_comfort(native, pos, out / "comparison_running.png", cmd,
                                  title=f"Running rms and Wz ({pos}), all cases ({modes[0]})")
    comp += [figure(f_psd, "All cases' floor-acceleration PSDs over the Sperling weighting B_v."),
             figure(f_run, "All cases' running rms and running Wz.")]
    rb = []
    for c in FDA_CASES:
        st = stats.get(f"{c}/{modes[0]}", {})
        bp = st.get("reduction_by_position", {})
        rb.append([c] + [fmt.pm(bp.get(p, {}).get("mean_pct"), bp.get(p, {}).get("ci95_pct"))
                         for p in POSITIONS])
    comp.append(table(["case"] + [f"reduction {p} [%]" for p in POSITIONS], rb,
                      f"Reductions at the three positions ({modes[0]}, mean and 95 % CI over "
                      f"{n_seeds} seeds)."))
    if m.get("carbody") and base is not None and "acc_z_along" in base.series:
        comp.append(figure(plots.comfort_along_car(native, out / "comparison_along_car.png", cmd),
                           "Floor comfort along the car (rms and Wz against the position)."))
    comparison = section("comparison", "Comparison of the cases", comp)

    cases = section("cases", "Cases", [text("Every case has the same figures, in the same "
                                            "order, each against the baseline.")],
                    [report.run_section(r, base, out, cmd, pos) for r in runs])
    model = report.model_section(m["params"], m["software"], m.get("fda_designs"))
    return write_page(out / "index.html", f"NGT full car with FDA: comfort report ({title})", cmd,
                      [summary, comparison, cases, model])

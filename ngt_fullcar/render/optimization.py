"""The robust optimization: optimization.md, pareto.csv, pareto.png, verified.json, index.html."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from ..io import atomic_write_bytes, atomic_write_json
from ..studies.base import finite
from . import fmt
from . import markdown as md_
from . import plots
from .html import figure, section, table, text, write_page


def _json(path: Path, obj) -> Path:
    atomic_write_json(path, obj)
    return path


def _pareto_csv(result, path: Path) -> Path:
    buf = io.StringIO()
    names, objs = result["variables"], result["objectives"]
    scen = [s["name"] for s in result["scenarios"]]
    w = csv.writer(buf)
    w.writerow(names + [f"objective_{o}" for o in objs]
               + [f"quasi_linear_reduction_{s}_pct" for s in scen]
               + ["stroke_3sigma_m", "plunger_force_3sigma_N", "satisfies_constraints"])
    for p in result["pareto"]:
        w.writerow([f"{p['x'][n]:.6g}" for n in names] + [f"{p['objectives'][o]:.6g}" for o in objs]
                   + [f"{p['quasi_linear'][s]:.4f}" for s in scen]
                   + [f"{p['stroke_3sigma_m']:.5g}", f"{p['plunger_force_3sigma_N']:.5g}",
                      int(p["satisfies_constraints"])])
    atomic_write_bytes(path, buf.getvalue().encode())
    return path


def _plot(result, path: Path, command: str) -> Path:
    fig, axes = plots.figure(1, 2, figsize=(11, 4.4))
    P = result["pareto"]
    c = np.array([100 * (1 - p["objectives"]["centre"]) for p in P])
    wp = np.array([100 * (1 - p["objectives"]["worst_position"]) for p in P])
    wf = np.array([100 * (1 - p["objectives"]["wheel_force"]) for p in P])
    ok = np.array([p["satisfies_constraints"] for p in P], bool)
    for ax, y, lab in ((axes[0], wp, "worst of front/centre/rear"), (axes[1], wf, "dynamic wheel force")):
        if len(c):
            ax.scatter(c[ok], y[ok], s=18, label="Pareto front (feasible)")
            if (~ok).any():
                ax.scatter(c[~ok], y[~ok], s=18, marker="x", label="Pareto front (violates)")
        for t in result["table51"]:
            o = t["objectives"]
            yy = 100 * (1 - (o["worst_position"] if ax is axes[0] else o["wheel_force"]))
            ax.scatter([100 * (1 - o["centre"])], [yy], marker="s", color="k", s=26)
            ax.annotate(t["label"].replace("case", "c"), (100 * (1 - o["centre"]), yy), fontsize=8,
                        xytext=(3, 3), textcoords="offset points")
        for d in result["designs"]:
            if d["best_robust"]:
                o = d["objectives"]
                yy = 100 * (1 - (o["worst_position"] if ax is axes[0] else o["wheel_force"]))
                ax.scatter([100 * (1 - o["centre"])], [yy], marker="*", color="C3", s=120,
                           label="best robust")
        ax.axvline(0, color="k", lw=0.8)
        ax.axhline(0, color="k", lw=0.8)
        ax.set_xlabel("worst-case reduction of the centre floor rms [%]")
        ax.set_ylabel(f"worst-case reduction, {lab} [%]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Robust FDA designs (quasi-linear, worst case over the scenarios); "
                 "squares: Table 5.1")
    return plots.save(fig, path, command)


def _intro(result) -> str:
    meta = result.meta
    scen = [s["name"] for s in result["scenarios"]]
    return (f"NSGA-II (pymoo) on the quasi-linear full car: {result['search']['n_evals']} designs "
            f"evaluated ({result['search']['pop_size']} x {result['search']['n_gen']} generations), "
            f"objectives = {meta['robust']} case over {len(scen)} scenarios ({', '.join(scen)}) of "
            "the rms ratios to the conventional car. Constraints: "
            f"{meta['stroke_sigmas']:g} sigma stroke <= S/2, {meta['stroke_sigmas']:g} sigma "
            f"plunger force <= {meta['plunger_force_max_N']:g} N. Verified in the time domain "
            f"({meta['duration_s']:g} s runs on Test Track 3, {len(meta['verify_seeds'])} seeds per "
            "scenario, common random numbers, centre floor, 95 % Student-t interval) on the dynamic "
            "floor acceleration: the quasi-static response to the track's design geometry, which "
            "no FDA changes, is taken out, as the quasi-linear model has none.")


def _bounds(result) -> str:
    return "Bounds: " + ", ".join(f"{k} [{fmt.num(v[0], 3)}, {fmt.num(v[1], 3)}]"
                                  for k, v in result.meta["bounds"].items()) + "."


def _answer(result) -> str:
    anywhere = [d for d in result["designs"] if d["improves_centre_everywhere_ci"]]
    if anywhere:
        return (f"{len(anywhere)} verified design(s) improve the centre floor in every scenario "
                "(the lower end of the 95 % interval above 0).")
    return ("No verified design improves the centre floor in every scenario with 95 % "
            "confidence: see the worst scenario of each design below.")


def verified_table(result) -> tuple[list[str], list[list[str]]]:
    """The verified designs and Table 5.1: header and formatted rows."""
    scen = [s["name"] for s in result["scenarios"]]
    header = ["design", "alpha", "R [m]", "S [m]", "beta", "k_pi [N/m]", "m_pi [kg]", "n"] + scen \
        + ["3 sigma stroke [m]", "constraints"]
    rows = []
    for d in result["designs"] + result["table51"]:
        f = d["fda"]
        cells = []
        for s in scen:
            td = d["time_domain"][s]
            mark = "!" if s in d["flag_quasi_linear_vs_time_domain"] else ""
            cells.append(f"{fmt.pm(td['reduction_mean_pct'], td['reduction_ci95_pct'])} "
                         f"({d['quasi_linear'][s]:.1f}){mark}")
        rows.append([d["label"], fmt.num(f["alpha"], 4), fmt.num(f["R"], 3), fmt.num(f["stroke"], 3),
                     fmt.num(f["beta"], 3), fmt.num(f["k_pi"], 4), fmt.num(f["m_pi"], 3),
                     str(f["n_per_point"])] + cells
                    + [fmt.num(d["stroke_3sigma_m"], 3), "ok" if d["satisfies_constraints"] else "violated"])
    return header, rows


TABLE_NOTE = ("Time domain mean +- 95 % CI (quasi-linear in brackets); `!` marks a difference of "
              "more than 2 points between the two.")


def html_page(result, out: Path, pareto_png: Path, verified: tuple[list, list]) -> Path:
    """``out/index.html`` (``out`` = the optimization folder) through the report layer;
    ``verified`` is ``verified_table``'s header and rows, shared with the markdown.

    Parameters
    ----------
    result : Result
        An ``optimization`` result.
    out : Path
        The optimization folder.
    pareto_png : Path
        The written Pareto-front figure (linked by its file name).
    verified : tuple of (list, list)
        The header and rows of ``verified_table``.
    """
    meta = result.meta
    secs = [section("answer", "Answer", [text(_answer(result))]),
            section("method", "Method", [text(_intro(result)), text(_bounds(result))]),
            section("verified", "Verified designs",
                    [table(*verified, "Reduction of the centre floor rms [%]. "
                           + TABLE_NOTE.replace("`", ""))]),
            section("pareto", "Pareto front",
                    [figure(pareto_png, "Worst-case reductions over the scenarios (quasi-linear); "
                                        "squares: Table 5.1. pareto.csv lists the whole front."),
                     ])]
    return write_page(out / "index.html", "Robust multi-objective FDA design", meta["command"], secs)


def write(result, out: str | Path) -> list[Path]:
    """Write ``out/optimization/`` (markdown, CSV, PNG, JSON and index.html)."""
    out = Path(out) / "optimization"
    meta = result.meta
    cmd = meta["command"]
    L = ["# Robust multi-objective FDA design", "",
         md_.written_by(cmd) + " The same as a web page: [index.html](index.html).", "",
         _intro(result), "", _bounds(result), ""]
    L += ["## Answer", "", _answer(result)]
    L += ["", "## Verified designs: reduction of the centre floor rms [%]", "", TABLE_NOTE, ""]
    vt = verified_table(result)
    L += md_.table(*vt)
    L += ["", "![Pareto front](pareto.png)", "",
          "`pareto.csv` lists the whole front; `verified.json` the verified designs and the "
          "Table 5.1 designs (scenarios, FDA, quasi-linear and time-domain reductions).", ""]
    verified = {"scenarios": result["scenarios"], "designs": result["designs"],
                "table51": result["table51"], "meta": meta}
    png = _plot(result, out / "pareto.png", cmd)
    files = [_pareto_csv(result, out / "pareto.csv"), png, html_page(result, out, png, vt),
             _json(out / "verified.json", finite(verified)),
             result.save(out / "optimization.json"), md_.write(out / "optimization.md", L)]
    return files

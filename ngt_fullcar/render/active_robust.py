"""The scheduled active FDA: active_robust.md, verified.json, plots and index.html."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import atomic_write_json
from ..studies.active_robust import margins
from ..studies.base import finite
from ..studies.optimization import Scenario
from . import fmt
from . import markdown as md_
from . import plots
from .html import figure, section, table, text, write_page


def _scen(result) -> list[str]:
    return [s["name"] for s in result["scenarios"]]


def best(result) -> dict | None:
    """The best verified scheduled design: never worse (95 %) first, then the target margin.

    Parameters
    ----------
    result : Result
        An ``active_robust`` result.
    """
    ds = [d for d in result["designs"] if d["fda"]["variant"] == "active"]
    return max(ds, key=lambda d: (d["never_worse_ci"], d["target_margin_pts"]), default=None)


def answer_lines(result) -> list[str]:
    """The answer in numbers: does a scheduled FDA dominate the robust passive one?

    Parameters
    ----------
    result : Result
        An ``active_robust`` result.
    """
    b = best(result)
    if b is None:
        return ["No scheduled design was verified."]
    tg = result["target_scenarios"]
    m = b["margin_over_reference"]
    worst_n = min(m, key=lambda n: m[n]["margin_mean_pts"])
    worst = m[worst_n]
    lines = []
    if b["meets_goal"]:
        lines.append(f"Yes: {b['label']} is at least as good as the robust passive FDA in every "
                     "scenario (95 % paired intervals) and at least 5 points better in every "
                     "3-150 m scenario of the rigid car.")
    elif b["never_worse_ci"]:
        lines.append(f"Partly: {b['label']} is never worse than the robust passive FDA (95 % "
                     "paired intervals), but gains less than 5 points in some target scenario.")
    else:
        lines.append(f"No: the best scheduled design ({b['label']}) is worse than the robust "
                     f"passive FDA in {worst_n} ({fmt.pm(worst['margin_mean_pts'], worst['margin_ci95_pts'])} "
                     "points).")
    lines.append("Margin over the robust passive FDA in the target scenarios: " + ", ".join(
        f"{n} {fmt.pm(m[n]['margin_mean_pts'], m[n]['margin_ci95_pts'])} points" for n in tg)
        + f"; worst scenario {worst_n} {worst['margin_mean_pts']:+.2f} points.")
    lines.append(f"Actuator: mean positive power {b['actuator_power_mean_positive_W']:.3g} W per FDA "
                 "(the largest over the scenarios' means).")
    o = result["oracle"]
    if o:
        gap = {n: v["controller_minus_oracle_pts"] for n, v in o["per_scenario"].items()}
        lines.append("Against the oracle (the best fixed alpha of each scenario, same geometry): "
                     + ", ".join(f"{n} {v:+.2f}" for n, v in gap.items()) + " points.")
    return lines


def verified_table(result) -> tuple[list[str], list[list[str]]]:
    """Header and rows: reduction of the centre floor rms per scenario [%], mean +- 95 % CI.

    Parameters
    ----------
    result : Result
        An ``active_robust`` result.
    """
    scen = _scen(result)
    header = ["design", "alpha (low/high)"] + scen + ["max stroke [m]"]
    rows = []
    for d in result["designs"]:
        f = d["fda"]
        al = (f"{fmt.num(f['alpha_low'], 3)}/{fmt.num(f['alpha_high'], 3)}"
              if f["variant"] == "active" else fmt.num(f["alpha"], 3))
        rows.append([d["label"], al] + [fmt.pm(d["time_domain"][s]["reduction_mean_pct"],
                                               d["time_domain"][s]["reduction_ci95_pct"])
                                        for s in scen] + [fmt.num(d["max_stroke_m"], 3)])
    return header, rows


def margin_table(result) -> tuple[list[str], list[list[str]]]:
    """Header and rows: paired margin over the robust passive FDA [points] and mean alpha.

    Parameters
    ----------
    result : Result
        An ``active_robust`` result.
    """
    scen = _scen(result)
    header = ["design"] + scen + ["never worse (95 %)", "goal met"]
    rows = []
    for d in result["designs"][1:]:
        m = d["margin_over_reference"]
        rows.append([d["label"]] + [fmt.pm(m[s]["margin_mean_pts"], m[s]["margin_ci95_pts"])
                                    for s in scen]
                    + ["yes" if d["never_worse_ci"] else "no", "yes" if d["meets_goal"] else "no"])
    return header, rows


def design_table(result) -> tuple[list[str], list[list[str]]]:
    """Header and rows: the verified scheduled designs' parameters.

    Parameters
    ----------
    result : Result
        An ``active_robust`` result.
    """
    keys = ("R", "stroke", "beta", "k_pi", "m_pi", "alpha_low", "alpha_high", "sched_split_hz",
            "sched_threshold", "sched_window", "sched_hysteresis")
    header = ["design"] + list(keys)
    rows = [[d["label"]] + [fmt.num(d["fda"][k], 4) for k in keys]
            for d in result["designs"] if d["fda"]["variant"] == "active"]
    return header, rows


def oracle_table(result) -> tuple[list[str], list[list[str]]]:
    """Header and rows: the oracle's alpha and reduction per scenario, and the controller's gap.

    Parameters
    ----------
    result : Result
        An ``active_robust`` result.
    """
    o = result["oracle"]
    header = ["scenario", "best fixed alpha", "oracle reduction [%]",
              "controller - oracle [points]"]
    if not o:
        return header, []
    rows = [[n, fmt.num(v["alpha"], 3), fmt.pm(v["reduction_mean_pct"], v["reduction_ci95_pct"]),
             fmt.pm(v["controller_minus_oracle_pts"], v["controller_minus_oracle_ci95_pts"])]
            for n, v in o["per_scenario"].items()]
    return header, rows


def _front_plot(result, path: Path, command: str) -> Path:
    fig, ax = plots.figure(1, 1, figsize=(7, 5))
    front = result["front"]
    allx = [h["worst_margin"] for h in front]
    ally = [h["target_margin"] for h in front]
    ax.scatter(allx, ally, s=22, label="final front (search runs)")
    for d in result["designs"][2:]:
        h = d.get("search")
        if h:
            ax.scatter([h["worst_margin"]], [h["target_margin"]], marker="*", s=130, color="C3")
            ax.annotate(d["label"], (h["worst_margin"], h["target_margin"]), fontsize=8,
                        xytext=(4, 4), textcoords="offset points")
    hx, hy, _ = margins(result["search_reference"]["high_alpha"]["reductions"],
                        result["search_reference"]["reference"]["reductions"],
                        [Scenario(**s) for s in result["scenarios"]])
    ax.scatter([0], [0], marker="s", color="k", s=40, label="robust passive (reference)")
    ax.scatter([hx], [hy], marker="D", color="C1", s=40, label="passive at alpha_high")
    ax.axvline(0, color="k", lw=0.8)
    ax.axhline(5, color="C2", lw=0.8, ls="--", label="goal: +5 points in the targets")
    ax.set_xlabel("worst margin over the reference across the scenarios [points]")
    ax.set_ylabel("mean margin in the rigid car's 3-150 m scenarios [points]")
    ax.set_xscale("symlog", linthresh=2.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle("Time-domain search: margins over the robust passive FDA")
    return plots.save(fig, path, command)


def _bars_plot(result, path: Path, command: str) -> Path:
    scen = _scen(result)
    b = best(result)
    series = {}
    for d in result["designs"][:2] + ([b] if b else []):
        series[d["label"]] = [d["time_domain"][s]["reduction_mean_pct"] for s in scen]
    if result["oracle"]:
        series["oracle (best fixed alpha per scenario)"] = [
            result["oracle"]["per_scenario"][s]["reduction_mean_pct"] for s in scen]
    fig, ax = plots.figure(1, 1, figsize=(11, 4.6))
    w = 0.8 / max(1, len(series))
    x = np.arange(len(scen))
    for k, (lab, v) in enumerate(series.items()):
        ax.bar(x + (k - (len(series) - 1) / 2) * w, np.clip(v, -30, None), w, label=lab)
    ax.set_xticks(x)
    ax.set_xticklabels(scen, rotation=20, ha="right", fontsize=8)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_ylabel("reduction of the centre floor rms [%] (clipped at -30)")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.28), ncol=2)
    fig.suptitle("Verified reductions (mean of the seeds)")
    return plots.save(fig, path, command)


def _mixed_plot(result, path: Path, command: str) -> Path:
    m = result["mixed_track"]
    fig, axes = plots.figure(2, 1, figsize=(10, 6), sharex=True)
    sch = m["scheduled"]
    if "alpha" in sch:
        for j, (a, name) in enumerate(zip(sch["alpha"], sch["alpha_points"])):
            axes[0].plot(sch["alpha_t_s"], a, lw=1.6 - 0.3 * j, label=f"FDA {name}")
    axes[0].set_ylabel("alpha [-]")
    for lab, key in (("conventional", "baseline"), ("robust passive", "reference"),
                     ("scheduled", "scheduled")):
        axes[1].plot(m[key]["wz_t_s"], m[key]["wz"], marker="o", ms=3, lw=1, label=lab)
    axes[1].set_ylabel(f"Wz, centre floor ({m['block_s']:g} s blocks)")
    axes[1].set_xlabel("time [s]")
    for ax in axes:
        ax.axvline(m["switch_s"], color="k", ls="--", lw=0.8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"Mixed track at {m['speed_kmh']:g} km/h: 3-25 m waves only, then the full band "
                 f"from {m['switch_s']:g} s (dashed)")
    return plots.save(fig, path, command)


def _intro(result) -> str:
    meta, s = result.meta, result["search"]
    return (f"NSGA-II (pymoo) in the nonlinear time domain: {s['n_evals']} designs "
            f"({s['pop_size']} x {s['n_gen']} generations), each run in {len(result['scenarios'])} "
            f"scenarios with seed(s) {meta['search_seeds']} of {meta['search_duration_s']:g} s "
            "(common random numbers: the same seeds for every design, the conventional car and "
            "the references). Objectives: the worst margin over the robust passive FDA across "
            "the scenarios, and the mean margin in the rigid car's 3-150 m scenarios; "
            "constraint: the largest stroke within S/2. Verified: "
            f"{len(meta['verify_seeds'])} seeds of {meta['verify_duration_s']:g} s per scenario on "
            "Test Track 3, the dynamic centre-floor rms, 95 % Student-t intervals; margins are "
            "paired by seed.")


def _cost(result) -> list[str]:
    c = result["cost"]
    sc = c.get("scaling") or {}
    lines = [f"Compute time of the runs (the sum of each run's own wall time, on one core): "
             f"search {c['search_run_s'] / 60:.0f} min for {c['search_runs']} runs, "
             f"verification with the oracle's reruns {c['verify_run_s'] / 60:.0f} min for "
             f"{c['verify_runs']} runs (runs read back from the cache count what they cost "
             "when computed).",
             f"This invocation: {c['total_wall_s'] / 60:.1f} min of wall time with {c['jobs']} "
             "worker(s)" + (f" on {c['scheduler']}" if c.get("scheduler") else "") + "."]
    if sc.get("wall_s"):
        lines.append(f"Scaling, one batch of {sc['runs']} runs of {sc['duration_s']:g} s (a "
                     "fresh cache each): " + ", ".join(f"{j} worker(s) {w:.1f} s"
                                                    for j, w in sc["wall_s"].items())
                     + (f", speed-up {sc['speedup_2_over_1']:.2f}" if "speedup_2_over_1" in sc
                        else "") + ".")
    return lines


def write(result, out: str | Path) -> list[Path]:
    """Write ``out/active_robust/`` (markdown, JSON, PNG and index.html).

    Parameters
    ----------
    result : Result
        An ``active_robust`` result.
    out : str or Path
        The results folder.
    """
    out = Path(out) / "active_robust"
    cmd = result.meta["command"]
    vt, mt, dt, ot = (verified_table(result), margin_table(result), design_table(result),
                      oracle_table(result))
    front = _front_plot(result, out / "front.png", cmd)
    bars = _bars_plot(result, out / "reductions.png", cmd)
    mixed = _mixed_plot(result, out / "mixed_track.png", cmd) if result["mixed_track"] else None
    ans = answer_lines(result)
    L = ["# The scheduled active FDA against the robust passive one", "",
         md_.written_by(cmd) + " The same as a web page: [index.html](index.html).", "",
         _intro(result), "", "## Answer", ""] + [f"- {a}" for a in ans]
    L += ["", "## Verified: reduction of the centre floor rms [%]", "",
          "Mean +- 95 % CI over the seeds.", ""] + md_.table(*vt)
    L += ["", "## Margin over the robust passive FDA [points]", "",
          "Paired by seed: mean +- 95 % CI of (design - reference).", ""] + md_.table(*mt)
    L += ["", "## The scheduled designs", ""] + md_.table(*dt)
    L += ["", "## Oracle: the best fixed alpha per scenario", "",
          "The best verified design's geometry with a fixed alpha from the grid "
          f"{result['oracle']['alphas'] if result['oracle'] else []}, chosen per scenario at the "
          "search's seeds and rerun at the verification seeds.", ""] + md_.table(*ot)
    L += ["", "![Search front](front.png)", "", "![Reductions](reductions.png)", ""]
    if mixed:
        L += ["## Mixed track", "", "![Mixed track](mixed_track.png)", ""]
    L += ["## Cost", ""] + [f"- {c}" for c in _cost(result)] + [""]
    secs = [section("answer", "Answer", [text(a) for a in ans]),
            section("method", "Method", [text(_intro(result))]),
            section("verified", "Verified designs",
                    [table(*vt, "Reduction of the centre floor rms [%], mean +- 95 % CI."),
                     table(*mt, "Margin over the robust passive FDA [points], paired by seed."),
                     table(*dt, "The scheduled designs.")]),
            section("oracle", "Oracle", [table(*ot, "The best fixed alpha per scenario.")]),
            section("plots", "Plots", [figure(front, "The search's front."),
                                       figure(bars, "Verified reductions.")]
                    + ([figure(mixed, "Mixed track: alpha and the running Wz.")] if mixed else [])),
            section("cost", "Cost", [text(c) for c in _cost(result)])]
    verified = {"scenarios": result["scenarios"],
                "designs": [{"label": d["label"], "fda": d["fda"], "time_domain": d["time_domain"],
                             "margin_over_reference": d["margin_over_reference"],
                             "meets_goal": d["meets_goal"]} for d in result["designs"]],
                "meta": result.meta}
    atomic_write_json(out / "verified.json", finite(verified))
    files = [front, bars] + ([mixed] if mixed else []) + [
        write_page(out / "index.html", "The scheduled active FDA", cmd, secs),
        out / "verified.json", result.save(out / "active_robust.json"),
        md_.write(out / "active_robust.md", L)]
    return files

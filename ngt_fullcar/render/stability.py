"""Hunting stability: stability.json, stability.md and its plots from a ``stability`` result."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..io import atomic_write_json
from ..studies.base import finite
from . import markdown as md_
from .plots import figure, save

#: the mode kinds of the plot, with their colours
KINDS = (("wheelset", "tab:red"), ("bogie", "tab:blue"), ("carbody", "tab:green"))


def _f(x, fmt: str = ".1f") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, fmt)


def _ranges(r: list) -> str:
    if not r:
        return "none"
    return ", ".join(f"{_f(a, '.0f')}-{'top' if b is None else _f(b, '.0f')}" for a, b in r)


def plots(res: dict, folder: Path, command: str) -> list[Path]:
    """The damping ratio of the least damped mode of each kind against speed (per
    conicity; negative: unstable) and, for several
    conicities, the critical speed against conicity.

    Parameters
    ----------
    res : dict
        The ``stability`` result as a dict (``scan``, ``curve``, ``vehicle_name``,
        ``v_max_kmh``).
    folder : Path
        The folder to write the PNG files into (created).
    command : str
        The command that wrote them (put in the PNGs' metadata).
    """
    folder.mkdir(parents=True, exist_ok=True)
    files = []
    for scan in res["scan"]:
        fig, ax = figure(figsize=(7, 4))
        v = np.asarray(scan["speed_kmh"])
        for kind, colour in KINDS:
            z = np.array(scan["least_damped"][kind], dtype=float)
            if z.size and np.isfinite(z).any():
                zeta = -z[:, 0] / np.hypot(z[:, 0], z[:, 1])
                ax.plot(v, zeta, color=colour, label=f"least damped {kind} mode")
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_ylim(-0.1, 0.6)
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel("damping ratio -Re(s) / |s| [-]")
        ax.set_title(f"{res['vehicle_name']}, conicity {scan['conicity']:g}: linear stability")
        ax.legend(fontsize=8)
        files.append(save(fig, folder / f"eigenvalues_{scan['conicity']:g}.png", command))
    if len(res["curve"]) > 1:
        fig, ax = figure(figsize=(6, 4))
        lam = [c["conicity"] for c in res["curve"]]
        lin = [c["linear"]["critical_speed_kmh"] for c in res["curve"]]
        ax.plot(lam, [np.nan if x is None else x for x in lin], "o-", label="linear (eigenvalues)")
        if all("time_domain" in c for c in res["curve"]):
            td = [c["time_domain"]["critical_speed_kmh"] for c in res["curve"]]
            ax.plot(lam, [np.nan if x is None else x for x in td], "s--",
                    label="time domain (Exudyn)")
        ax.axhline(res["v_max_kmh"], color="0.6", lw=0.8, ls=":", label="top of the scan")
        ax.set_xlabel("equivalent conicity [-]")
        ax.set_ylabel("critical speed [km/h]")
        ax.set_title(f"{res['vehicle_name']}: critical speed against conicity")
        ax.legend(fontsize=8)
        files.append(save(fig, folder / "critical_speed.png", command))
    return files


def page(res: dict) -> str:
    m = res["meta"]
    L = [f"# Hunting stability: {res['vehicle_name']}", "", md_.written_by(m["command"]), "",
         f"Conical profile, Kalker's linear creep at the static wheel load, speeds "
         f"{m['v_min_kmh']:g}-{m['v_max_kmh']:g} km/h. Linear: the eigenvalues of the linear "
         "model (the mode by its kinetic energy); time domain: Exudyn runs on ideal straight "
         f"track after a 2 mm lateral disturbance, {m['duration_s']:g} s each, the growth rate's "
         "sign change found by Brent's method (docs/studies/stability.md).", ""]
    rows = []
    for c in res["curve"]:
        lin = c["linear"]
        td = c.get("time_domain", {})
        tdv = td.get("critical_speed_kmh")
        diff = (f"{100 * (tdv / lin['critical_speed_kmh'] - 1):+.2f}"
                if tdv is not None and lin["critical_speed_kmh"] else "-")
        stable = (f"stable to {td['stable_to_kmh']:.0f}" if td.get("stable_to_kmh") else
                  ("-" if not td else "see growth rates"))
        rows.append([f"{c['conicity']:g}", _f(lin["critical_speed_kmh"]),
                     _f(lin["hunting_frequency_hz"], ".2f"), lin["mode"] or "-",
                     _ranges(lin["unstable_ranges_kmh"]),
                     _f(tdv) if td else "-", diff if td else "-",
                     stable if td and tdv is None else ""])
    L += md_.table(["conicity", "linear critical speed [km/h]", "frequency [Hz]", "mode",
                    "unstable ranges [km/h]", "time domain [km/h]", "difference [%]", "note"],
                   rows)
    cr = res["creep"][0]
    L += ["", f"Creep coefficients per wheel (Hertz ellipse a = {1e3 * cr['a_m']:.2f} mm, "
          f"b = {1e3 * cr['b_m']:.2f} mm): f11 = {cr['f11_N'] / 1e6:.3f} MN, "
          f"f22 = {cr['f22_N'] / 1e6:.3f} MN, f23 = {cr['f23_Nm'] / 1e3:.2f} kN m, "
          f"f33 = {cr['f33_Nm2']:.1f} N m^2.", "", "## Parameters", ""]
    L += md_.table(["name", "value"], [[k, "-" if v is None else (f"{v:g}" if isinstance(v, float)
                                                                  else str(v))]
                                       for k, v in res["parameters"].items()])
    if res.get("plots"):
        L += ["", "## Figures", ""] + [f"![{Path(p).stem}]({p})" for p in res["plots"]]
    L += ["", "Software: " + ", ".join(f"{k} {v}" for k, v in m["software"].items()
                                      if k != "platform")]
    return "\n".join(L)


def write(result, out: str | Path, stem: str = "stability") -> list[Path]:
    """``<stem>.json``, ``<stem>.md`` and the figures in ``<stem>/``.

    Parameters
    ----------
    result : Result
        A ``stability`` result.
    out : str or Path
        The folder to write into.
    stem : str
        The name of the files and of the figures' folder.
    """
    result.data["v_max_kmh"] = result.meta["v_max_kmh"]
    return md_.write_study(result, out, stem, stem, plots, page)


def _nonlinear_plots(res: dict, folder: Path, command: str) -> list[Path]:
    """The bifurcation diagram: the limit cycle's amplitude against the speed, with the
    critical speeds."""
    fig, ax = figure(figsize=(7.5, 4.5))
    nl = res["nonlinear"]
    if nl["limit_cycle"]:
        v, a = np.asarray(nl["limit_cycle"]).T
        ax.plot(v, a, "o-", ms=3, lw=1.2, label="run-down: wheelset amplitude")
    for key, ls, lab in (("nonlinear", "-", "nonlinear critical speed"),
                         ("linear_exudyn", "--", "linear (Exudyn's linearization)"),
                         ("linear_equivalent_cone", ":", "linear (equivalent cone)")):
        vk = res[key]["critical_speed_kmh"]
        if vk is not None:
            ax.axvline(vk, color="k", ls=ls, lw=1, label=f"{lab}: {vk:.0f} km/h")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("limit-cycle amplitude [mm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{res['vehicle']}, {res['profile']}, {res['creep']} creep, mu {res['friction']:g}",
                 fontsize=9)
    return [save(fig, folder / "bifurcation.png", command)]


def _nonlinear_page(res: dict) -> str:
    m = res["meta"]
    L = [f"# Nonlinear hunting stability: {res['vehicle']}", "", md_.written_by(m["command"]), "",
         f"Profile {res['profile']}, {res['creep']} creep, friction {res['friction']:g}; "
         f"equivalent conicity {res['equivalent_conicity']:.3f}.", ""]
    rows = [["nonlinear (run-down)", _f(res["nonlinear"]["critical_speed_kmh"]),
             res["nonlinear"]["method"]],
            ["linear, Exudyn's linearization", _f(res["linear_exudyn"]["critical_speed_kmh"]),
             res["linear_exudyn"]["method"]],
            ["linear, equivalent cone", _f(res["linear_equivalent_cone"]["critical_speed_kmh"]),
             res["linear_equivalent_cone"]["method"]]]
    L += md_.table(["method", "critical speed [km/h]", "how"], rows)
    if res.get("plots"):
        L += ["", "## Figures", ""] + [f"![{Path(p).stem}]({p})" for p in res["plots"]]
    return "\n".join(L)


def write_nonlinear(result, out: str | Path, stem: str = "stability") -> list[Path]:
    """``<stem>.json`` (with ``nonlinear``), ``<stem>.md`` and ``<stem>/bifurcation.png``.

    Parameters
    ----------
    result : Result
        A nonlinear stability result (``nonlinear_stability.compute``).
    out : str or Path
        The folder to write into.
    stem : str
        The name of the files and of the figure's folder.
    """
    return md_.write_study(result, out, stem, stem, _nonlinear_plots, _nonlinear_page)


def write_nonlinear_set(results: dict, out: str | Path, command: str) -> list[Path]:
    """``nonlinear_stability.json``/``.md`` over several cases ({name: result}) and each
    case's page and bifurcation diagram (``nonlinear_<name>.md``, ``nonlinear_<name>/``).

    Parameters
    ----------
    results : dict
        Case name -> nonlinear stability result.
    out : str or Path
        The folder to write into.
    command : str
        The command that wrote the files (in the JSON's ``meta`` and the markdown header).
    """
    out = Path(out)
    files, rows = [], []
    for name, res in results.items():
        files += write_nonlinear(res, out, stem=f"nonlinear_{name}")
        d = res.data
        rows.append([name, d["vehicle"], d["profile"], d["creep"], f"{d['friction']:g}",
                     f"{d['equivalent_conicity']:.3f}",
                     _f(d["nonlinear"]["critical_speed_kmh"]),
                     _f(d["linear_exudyn"]["critical_speed_kmh"]),
                     _f(d["linear_equivalent_cone"]["critical_speed_kmh"])])
    p = out / "nonlinear_stability.json"
    atomic_write_json(p, finite({"kind": "nonlinear_stability_set", "meta": {"command": command},
                                 "cases": {k: r.to_dict() for k, r in results.items()}}))
    L = ["# Nonlinear hunting stability (run-down) against the linear critical speed", "",
         md_.written_by(command), "",
         "The car on ideal straight track starts at the top speed with every wheelset 5 mm "
         "to the side and slows down at 2.5 (km/h)/s; the nonlinear critical speed is the "
         "lowest speed at which it still sustains a limit cycle (docs/studies/stability.md). "
         "Beside it the linear critical speeds of the same model: Exudyn's linearization at "
         "the centred position, and the linear model with the equivalent cone at 3 mm.", ""]
    L += md_.table(["case", "car", "profile", "creep", "friction", "equivalent conicity",
                    "nonlinear [km/h]", "linear, Exudyn [km/h]", "linear, equivalent cone [km/h]"],
                   rows)
    L += ["", "Pages: " + ", ".join(f"[{k}](nonlinear_{k}.md)" for k in results)]
    files.insert(0, md_.write(out / "nonlinear_stability.md", L))
    files.insert(0, p)
    return files

"""The yaw FDA study: yaw_fda.json, yaw_fda.md and the critical-speed plot."""

from __future__ import annotations

import math
from pathlib import Path

from . import markdown as md_
from .plots import figure, save

_STYLES = {"linear": ("o-", "linear, stated amplitude"),
           "linear_onset": ("^:", "linear, vanishing amplitude"),
           "time_domain": ("s--", "run-down (cone, Polach)")}


def _f(x, fmt: str = ".0f") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, fmt)


def _crit(row: dict, key: str, v_max: float) -> str:
    if key not in row:
        return "-"
    v = row[key]["critical_speed_kmh"]
    if v is None:
        return f"> {v_max:g}"
    return _f(v)


def _pm(d: dict | None, fmt: str) -> str:
    if d is None:
        return "-"
    m, ci = d["mean"], d["ci95"]
    if ci is None or (isinstance(ci, float) and not math.isfinite(ci)):
        return format(m, fmt)
    return f"{format(m, fmt)} +- {format(ci, fmt)}"


def plot(res: dict, folder: Path, command: str) -> list[Path]:
    """Critical speed against conicity, every design and method."""
    folder.mkdir(parents=True, exist_ok=True)
    fig, ax = figure(figsize=(7, 4.5))
    v_max = res["meta"]["v_max_kmh"]
    for k, (name, d) in enumerate(res["designs"].items()):
        colour = f"C{k}"
        for key, (style, label) in _STYLES.items():
            pts = [(r["conicity"], r[key]["critical_speed_kmh"]) for r in d["critical_speed"]
                   if key in r]
            if not pts:
                continue
            lam = [p[0] for p in pts]
            v = [v_max if p[1] is None else p[1] for p in pts]
            ax.plot(lam, v, style, color=colour, label=f"{name}: {label}", ms=4)
    ax.axhline(440.0, color="0.4", lw=0.8, ls="-.", label="440 km/h (1.1 x 400)")
    ax.axhline(v_max, color="0.7", lw=0.8, ls=":", label=f"top of the scan ({v_max:g}: stable)")
    ax.set_xlabel("equivalent conicity [-]")
    ax.set_ylabel("critical speed [km/h]")
    ax.set_title("The FDA as a yaw damper: critical speed against conicity")
    ax.legend(fontsize=6.5, loc="lower left")
    return [save(fig, folder / "critical_speed.png", command)]


def page(res: dict) -> str:
    m = res["meta"]
    v_max = m["v_max_kmh"]
    L = ["# The FDA as a yaw damper", "", md_.written_by(m["command"]), "",
         "Three designs per side of each bogie (docs/studies/yaw_fda.md): the conventional yaw "
         "damper, the yaw FDA matched to its damping in its place, and case 5's FDA in "
         "parallel with it. The linear model takes the FDA's quadratic loss as the equivalent "
         f"damping 8/(3 pi) C_q omega X at a stroke amplitude of "
         f"{1e3 * m['fda_linear_amplitude_m']:g} mm and {m['fda_linear_frequency_hz']:g} Hz "
         "('stated amplitude') and at vanishing amplitude (no damping: whether a small "
         "disturbance grows); the run-down has the loss itself, on the cone with Polach's "
         f"creep (friction {m['friction']:g}, {m['decel_kmh_s']:g} (km/h)/s from "
         f"{v_max:g} km/h).", "", "## The designs", ""]
    rows = []
    for name, d in res["designs"].items():
        p = d["parameters"]
        if d["yaw_fda"]:
            f, dv = d["yaw_fda"], d["yaw_fda_derived"]
            rows.append([name, d["yaw_damper"], f"{f['alpha']:.4g}", f"{1e3 * f['R']:.0f}",
                         f"{f['stroke']:.2f}", f"{1e-6 * f['k_pi']:g}",
                         f"{dv['inerter_constant_kg']:.0f}", f"{1e-3 * p['c_fda_yd']:.1f}",
                         f"{2e3 * f['R'] / math.sqrt(f['alpha']):.1f}",
                         f"{1e-3 * p['c_yd']:.0f}"])
        else:
            rows.append([name, d["yaw_damper"], "-", "-", "-", f"{1e-6 * p['k_yd']:g}", "-", "-",
                         "-", f"{1e-3 * p['c_yd']:.0f}"])
    L += md_.table(["design", "yaw damper", "alpha", "R [mm]", "S [m]", "k series [MN/m]",
                    "inertance b [kg]", "FDA c_eq [kN s/m]", "channel [mm]",
                    "total c_yd [kN s/m]"], rows)
    L += ["", "## Critical speed [km/h] against conicity", ""]
    rows = []
    for name, d in res["designs"].items():
        for r in d["critical_speed"]:
            lin = r["linear"]
            rows.append([name, f"{r['conicity']:g}", _crit(r, "linear", v_max),
                         lin["mode"] or "-", _crit(r, "linear_onset", v_max),
                         _crit(r, "time_domain", v_max)])
    L += md_.table(["design", "conicity", "linear, stated amplitude", "mode",
                    "linear, vanishing amplitude", "run-down"], rows)
    L += ["", "![critical speed](" + next((p for p in res.get("plots", [])), "") + ")", "",
          "## Lateral comfort and running safety, S1002 on 60E1", "",
          f"Mean +- 95 % interval over {m['seeds']} seeds (the curve: one seed); Polach's creep.",
          ""]
    rows = []
    for name, d in res["designs"].items():
        for r in d["runs"]:
            rows.append([name, r["case"], f"{r['hunting_runs']}/{r['n_seeds']}",
                         _pm(r.get("wz_lateral_centre"), ".2f"), _pm(r.get("n_mv_centre"), ".2f"),
                         _pm(r.get("rms_acc_y_dyn_centre_m_s2"), ".3f"),
                         _pm(r.get("max_sum_y_kN"), ".1f"),
                         _pm(r.get("max_angle_of_attack_mrad"), ".1f"),
                         _pm(r.get("t_gamma_mean_N"), ".1f"),
                         _pm(r.get("yaw_fda_max_stroke_mm"), ".1f"),
                         _pm(r.get("yaw_fda_max_force_kN"), ".1f")])
    L += md_.table(["design", "case", "hunting", "Wz lateral", "N_MV", "rms y dyn [m/s^2]",
                    "max ΣY [kN]", "max aoa [mrad]", "T gamma mean [N]",
                    "yaw FDA max stroke [mm]", "yaw FDA max force [kN]"], rows)
    L += ["", "Software: " + ", ".join(f"{k} {v}" for k, v in m["software"].items()
                                      if k != "platform")]
    return "\n".join(L)


def write(result, out: str | Path) -> list[Path]:
    """``yaw_fda.json``, ``yaw_fda.md`` and ``yaw_fda/critical_speed.png`` under ``out``."""
    return md_.write_study(result, out, "yaw_fda", "yaw_fda", plot, page)


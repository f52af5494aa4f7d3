"""The yaw FDA study: yaw_fda.json, yaw_fda.md and the critical-speed plot."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from ..io import atomic_write_bytes, atomic_write_json
from ..studies.base import finite
from . import markdown as md_
from .lateral import _pm
from .plots import figure, save
from .stability import _f

_STYLES = {"linear": ("o-", "linear, stated amplitude"),
           "linear_onset": ("^:", "linear, vanishing amplitude"),
           "time_domain": ("s--", "run-down (cone, Polach)")}


def _crit(row: dict, key: str, v_max: float) -> str:
    if key not in row:
        return "-"
    v = row[key]["critical_speed_kmh"]
    if v is None:
        return f"> {v_max:g}"
    return _f(v, ".0f")


def plot(res: dict, folder: Path, command: str) -> list[Path]:
    """Critical speed against conicity, every design and method.

    Parameters
    ----------
    res : dict
        The ``yaw_fda`` result as a dict (``meta["v_max_kmh"]``, ``designs``).
    folder : Path
        The folder to write ``critical_speed.png`` into (created).
    command : str
        The command that wrote it (put in the PNG's metadata).
    """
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



# --------------------------------------------------------------------------
# the robust design (studies/yaw_optimization.py)
# --------------------------------------------------------------------------

def _pareto_csv(res: dict, path: Path) -> Path:
    buf = io.StringIO()
    names, objs = res["variables"], res["objectives"]
    w = csv.writer(buf)
    lams = list(res["pareto"][0]["critical_speed_kmh"]) if res["pareto"] else []
    w.writerow(names + [f"objective_{o}" for o in objs]
               + [f"critical_speed_kmh_{lam}" for lam in lams]
               + ["stroke_3sigma_m", "plunger_force_3sigma_N", "satisfies_constraints"])
    for p in res["pareto"]:
        w.writerow([f"{p['x'][n]:.6g}" for n in names]
                   + [f"{p['objectives'][o]:.6g}" for o in objs]
                   + [f"{p['critical_speed_kmh'][lam]:.1f}" for lam in lams]
                   + [f"{p['stroke_3sigma_m']:.5g}", f"{p['plunger_force_3sigma_N']:.5g}",
                      int(p["satisfies_constraints"])])
    atomic_write_bytes(path, buf.getvalue().encode())
    return path


def _pareto_plot(res: dict, path: Path, command: str) -> Path:
    fig, axes = figure(1, 2, figsize=(11, 4.4))
    P = res["pareto"]
    v = [-p["objectives"]["critical_speed"] for p in P]
    ok = [p["satisfies_constraints"] for p in P]
    for ax, key, lab in ((axes[0], "comfort", "lateral floor rms / conventional [-]"),
                         (axes[1], "curving", "transition force / conventional [-]")):
        y = [p["objectives"][key] for p in P]
        ax.scatter([a for a, o in zip(v, ok) if o], [b for b, o in zip(y, ok) if o], s=18,
                   label="front (feasible)")
        ax.scatter([a for a, o in zip(v, ok) if not o], [b for b, o in zip(y, ok) if not o],
                   s=18, marker="x", label="front (violates a constraint)")
        ax.axvline(440.0, color="0.4", lw=0.8, ls="-.", label="440 km/h")
        ax.set_xlabel("worst linear critical speed over conicity [km/h]")
        ax.set_ylabel(lab)
        ax.legend(fontsize=7)
    fig.suptitle("The yaw FDA in the yaw damper's place: the linear Pareto front")
    return save(fig, path, command)


def write_optimization(result, out: str | Path) -> list[Path]:
    """``optimization.md``, ``pareto.csv``, ``pareto.png`` and ``verified.json`` under ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    res = result.to_dict()
    m = result.meta
    files = [_pareto_csv(res, out / "pareto.csv"), _pareto_plot(res, out / "pareto.png",
                                                               m["command"])]
    ver = out / "verified.json"
    atomic_write_json(ver, finite({"kind": "yaw_optimization", "meta": m,
                                   "designs": res["designs"], "baseline": res["baseline"],
                                   "search": res["search"]}))
    files.append(ver)
    L = ["# Robust design of the yaw FDA", "", md_.written_by(m["command"]), "",
         "NSGA-II (pymoo) over the yaw FDA in the yaw damper's place (docs/studies/yaw_fda.md): "
         f"{res['search']['n_evals']} designs in {res['search']['n_gen']} generations on the "
         "linear model; the quadratic loss at a stroke amplitude of "
         f"{1e3 * m['robust_amplitude_m']:g} mm for the critical speed (worst over conicity "
         f"{', '.join(f'{c:g}' for c in m['search_conicities'])}), at the stated amplitude for "
         "comfort. Constraints: stable to 440 km/h at each of those conicities, "
         f"{m['stroke_sigmas']:g} sigma stroke within S/2, plunger force below "
         f"{1e-3 * m['force_max_N']:g} kN.", "", "Bounds: "
         + ", ".join(f"{k} {v[0]:g}-{v[1]:g}" for k, v in m["bounds"].items()), "",
         ("A design meets every constraint: the front below." if res["search"]["feasible_found"]
          else "**No design meets the constraints**: the front below is pymoo's least "
               "infeasible set (its constraint values in pareto.csv)."), "",
         "## The verified designs", "",
         f"Critical speed [km/h]: linear / run-down (the quadratic loss itself, cone with "
         f"Polach's creep, {m['decel_kmh_s']:g} (km/h)/s; '-' no limit cycle from 600 km/h "
         "down); * where they differ by more than 2 %. Comfort on Test Track 3, S1002 / 60E1, "
         f"{m['verify_seeds']} seeds of {m['duration_s']:g} s: Wz lateral at the centre, mean "
         "+- 95 % interval.", ""]
    rows = []
    for d in res["designs"]:
        f = d["fda"]
        n = d["n_per_side"] or 1
        geo = ("conventional damper" if f is None else
               f"{n} x (alpha {f['alpha']:.4g}, R {1e3 * f['R']:.0f} mm, S {f['stroke']:.2f} m, "
               f"k {1e-6 * f['k_pi'] / n:.3g} MN/m), b {d['inertance_kg']:.0f} kg per side")
        cs = "; ".join(f"{c['conicity']:g}: {_f(c['linear'], '.0f')} / {_f(c['time_domain'], '.0f')}"
                       + ("*" if c["flag"] else "") for c in d["critical_speed_kmh"])
        cm = [_pm(d["comfort"][k]["wz_lateral_centre"], ".2f") for k in ("400 km/h", "440 km/h")]
        c440 = d["comfort"]["440 km/h"]
        cm.append(f"{c440['hunting_runs']}/{c440['wz_lateral_centre']['n_seeds']}")
        cm.append("-" if "yaw_fda_max_force_per_fda_kN" not in c440 else
                  f"{c440['yaw_fda_max_force_per_fda_kN']:.1f} / {c440['yaw_fda_max_stroke_mm']:.1f}")
        ok = "-" if d["linear"] is None else ("yes" if d["linear"]["satisfies_constraints"]
                                              else "no")
        rows.append([d["label"], geo, cs, *cm, ok])
    L += md_.table(["design", "geometry", "critical speed, linear / run-down", "Wz y 400",
                    "Wz y 440", "hunting at 440", "max force per FDA [kN] / stroke [mm] at 440",
                    "linear constraints met"], rows)
    L += ["", "![Pareto front](pareto.png)", "",
          "Files: pareto.csv (the front, linear numbers), verified.json (the verified designs).",
          "", "Software: " + ", ".join(f"{k} {v}" for k, v in m["software"].items()
                                       if k != "platform")]
    files.insert(0, md_.write(out / "optimization.md", L))
    return files

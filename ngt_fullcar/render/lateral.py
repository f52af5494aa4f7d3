"""The lateral results: results/lateral/stability.* (several cars) and ride.*."""

from __future__ import annotations

import math
from pathlib import Path

from ..io import atomic_write_json
from ..studies.base import finite
from . import markdown as md_
from . import stability as r_stab


def _pm(d: dict | None, fmt: str = ".3f") -> str:
    """``mean +- ci95`` of a statistic (the mean alone without an interval; ``-`` for none)."""
    if d is None:
        return "-"
    m, ci = d["mean"], d["ci95"]
    if ci is None or (isinstance(ci, float) and not math.isfinite(ci)):
        return format(m, fmt)
    return f"{format(m, fmt)} +- {format(ci, fmt)}"


def write_stability(results: dict, out: str | Path, command: str) -> list[Path]:
    """``stability.json`` ({car: the stability result}), ``stability.md`` and each car's
    page and plots (``stability_<car>.md``, ``stability_<car>/``).

    Parameters
    ----------
    results : dict
        Car name -> ``stability`` result.
    out : str or Path
        The folder to write into.
    command : str
        The command that wrote the files (in the JSON's ``meta`` and the markdown header).
    """
    out = Path(out)
    files = []
    summary = []
    for name, res in results.items():
        files += r_stab.write(res, out, stem=f"stability_{name}")
        for c in res["curve"]:
            lin, td = c["linear"], c.get("time_domain", {})
            lv, tv = lin["critical_speed_kmh"], td.get("critical_speed_kmh")
            summary.append([name, f"{c['conicity']:g}",
                            "above " + f"{res.meta['v_max_kmh']:g}" if lv is None else f"{lv:.1f}",
                            lin["mode"] or "-",
                            ("stable to " + f"{td['stable_to_kmh']:.0f}" if td.get("stable_to_kmh")
                             else "-") if tv is None else f"{tv:.1f}",
                            "-" if lv is None or tv is None else f"{100 * (tv / lv - 1):+.2f}"])
    doc = {"kind": "lateral_stability", "meta": {"command": command},
           "cars": {k: r.to_dict() for k, r in results.items()}}
    p = out / "stability.json"
    atomic_write_json(p, finite(doc))
    L = ["# Hunting stability of the car in 3-D", "", md_.written_by(command), "",
         "Critical speed against the equivalent conicity (conical profile, Kalker's linear "
         "creep), by the eigenvalues of the linear model and by Exudyn runs on ideal track "
         "(docs/studies/stability.md). One page per car below.", ""]
    L += md_.table(["car", "conicity", "linear [km/h]", "mode", "time domain [km/h]",
                    "difference [%]"], summary)
    L += ["", "Pages: " + ", ".join(f"[{k}](stability_{k}.md)" for k in results)]
    files.insert(0, md_.write(out / "stability.md", L))
    files.insert(0, p)
    return files


def write_ride(result, out: str | Path) -> list[Path]:
    """``ride.json`` and ``ride.md``."""
    out = Path(out)
    res = result.to_dict()
    m = result.meta
    rows = []
    for r in res["rows"]:
        rows.append([r["level"], f"{r['speed_kmh']:g}", f"{r['conicity']:g}",
                     _pm(r["rms_acc_y_centre_m_s2"]),
                     _pm(r["rms_acc_y_dyn_centre_m_s2"]), _pm(r["wz_lateral_centre"], ".2f"),
                     _pm(r["n_mv_centre"], ".2f"), _pm(r["rms_acc_z_centre_m_s2"]),
                     _pm(r["wz_centre"], ".2f"), _pm(r["max_y_over_q"], ".2f"),
                     _pm(r["max_sum_y_kN"], ".1f"), _pm(r["max_wheelset_lateral_mm"], ".2f"),
                     f"{r['hunting_runs']}/{r['n_seeds']}",
                     f"{r['flange_runs']}/{r['n_seeds']}",
                     f"{r['contact_loss_runs']}/{r['n_seeds']}",
                     f"{r['valid_runs']}/{r['n_seeds']}"])
    L = ["# Lateral ride of the car in 3-D on Test Track 3", "", md_.written_by(m["command"]), "",
         f"{m['vehicle']}, no FDA; {m['duration_s']:g} s per run, {m['seeds']} seeds (common "
         f"random numbers) from {m['first_seed']}; ERRI B176 vertical, crosslevel and "
         f"alignment irregularities of the level in the first column (high: the study's), "
         f"{m['band_m'][0]:g}-{m['band_m'][1]:g} m; comfort over the last "
         f"{100 * m['eval_fraction']:.0f} %; floor at the car-body centre, lateral in the "
         "car-body frame (with g sin(roll)). Mean +- 95 % interval over the seeds.", ""]
    L += md_.table(["track", "speed [km/h]", "conicity", "rms acc y [m/s^2]", "dynamic",
                    "Wz lateral", "N_MV", "rms acc z [m/s^2]", "Wz", "max Y/Q",
                    "max Sum Y [kN]", "wheelsets max [mm]", "hunting runs",
                    "runs past the flange clearance", "runs with a lifted wheel",
                    "valid runs"], rows)
    L += ["", "A run is outside the model's validity (summary.json: operating_range) when it "
          "hunts (EN 14363: the rms over 100 m of a guiding force sum, band-pass filtered "
          "at its spectral peak +- 2 Hz, above half of Prud'homme's limit), lifts a wheel "
          "(the conical contact is a linear spring), or moves a wheelset further sideways "
          f"than the flange clearance ({m['flange_clearance_mm']:g} mm), where the conical "
          "profile lacks the flange contact a real one has. Its comfort values are shown but "
          "not valid. Y/Q above Nadal's 0.8 and guiding forces above Prud'homme's limit are "
          "the car's running safety (summary.json: safety), in their columns."]
    L += ["", "Software: " + ", ".join(f"{k} {v}" for k, v in m["software"].items()
                                      if k != "platform")]
    return [result.save(out / "ride.json"), md_.write(out / "ride.md", L)]


def write_safety(result, out: str | Path) -> list[Path]:
    """``safety.json`` and ``safety.md`` (the running-safety study)."""
    out = Path(out)
    res = result.to_dict()
    m = result.meta
    rows = []
    for r in res["rows"]:
        rows.append([r["case"], _pm(r["max_y_over_q"], ".2f"), _pm(r["max_sum_y_kN"], ".1f"),
                     f"{r['prudhomme_limit_kN']:.1f}",
                     _pm({k: (None if v is None else 100 * v) for k, v in
                          r["flange_contact_share"].items()}, ".2f"),
                     _pm({k: (None if v is None else 100 * v) for k, v in
                          r["wheel_lift_share"].items()}, ".3f"),
                     _pm(r["max_angle_of_attack_mrad"], ".1f"), _pm(r["t_gamma_mean_N"], ".1f"),
                     _pm(r["t_gamma_max_N"], ".0f"), _pm(r["max_wheelset_lateral_mm"], ".2f"),
                     _pm(r["rms_acc_y_dyn_centre_m_s2"], ".3f"),
                     f"{r['hunting_runs']}/{r['n_seeds']}", f"{r['safe_runs']}/{r['n_seeds']}"])
    L = ["# Running safety on real profiles (EN 14363's quantities)", "", md_.written_by(m["command"]),
         "", f"{m['vehicle']}, no FDA, new S1002 wheels on new 60E1 rails (1:40, 1435 / 1360 mm), "
         f"Polach's creep at friction {m['friction']:g}; {m['seeds']} seeds (common random "
         f"numbers) from {m['first_seed']}; ERRI B176 {', '.join(m['psd'])}, "
         f"{m['band_m'][0]:g}-{m['band_m'][1]:g} m; the last 90 % of each run. Mean +- 95 % "
         "interval over the seeds of each run's extreme (Y/Q and Sum Y of 2 m sliding means).",
         ""]
    L += md_.table(["case", "max Y/Q", "max Sum Y [kN]", "Prud'homme [kN]", "flange contact [%]",
                    "wheel lifted [%]", "max angle of attack [mrad]", "T gamma mean [N]",
                    "T gamma max [N]", "wheelsets max [mm]", "rms acc y dynamic [m/s^2]",
                    "hunting runs", "runs within EN 14363's limits"], rows)
    L += ["", "Limits: Y/Q 0.8 (Nadal, flange angle 70 degrees, friction 0.36), Sum Y "
          "10 + P/3 kN (Prud'homme, P the static axle load in kN). Flange contact: a contact "
          "angle above 30 degrees on any wheel. T gamma: creep force times creepage, the "
          "energy dissipated in the contact per metre rolled (wear)."]
    L += ["", "Software: " + ", ".join(f"{k} {v}" for k, v in m["software"].items()
                                      if k != "platform")]
    return [result.save(out / "safety.json"), md_.write(out / "safety.md", L)]


def write_combined(result, out: str | Path) -> list[Path]:
    """``combined.json`` and ``combined.md`` (the Table 5.1 FDAs in the car in 3-D)."""
    out = Path(out)
    res = result.to_dict()
    m = result.meta

    def ch(d):
        return "-" if d is None else (f"{d['mean_pct']:+.1f}" if d["ci95_pct"] is None
                                      else f"{d['mean_pct']:+.1f} +- {d['ci95_pct']:.1f}")
    rows = [[r["case"], f"{r['speed_kmh']:g}", _pm(r["z"]), ch(r.get("change_z")),
             _pm(r["y"]), ch(r.get("change_y")), _pm(r["n_mv"], ".2f"), ch(r.get("change_n_mv")),
             _pm(r["wz"], ".2f"), _pm(r["wz_lateral"], ".2f"), _pm(r["sum_y"], ".1f"),
             f"{r['hunting_runs']}/{r['n_seeds']}"] for r in res["rows"]]
    L = ["# The Table 5.1 FDAs in the car in 3-D: vertical and lateral together", "",
         md_.written_by(m["command"]), "",
         "The five FDA designs of Table 5.1 at the secondary points of the car in 3-D on "
         "S1002 / 60E1 with Polach's creep, Test Track 3, "
         f"{m['seeds']} seeds of {m['duration_s']:g} s (common random numbers), centre floor, "
         "dynamic rms in the car-body frame. Changes are against the conventional car, per "
         "seed, mean +- 95 % interval (negative: lower).", ""]
    L += md_.table(["case", "speed [km/h]", "rms z dyn [m/s^2]", "change z [%]",
                    "rms y dyn [m/s^2]", "change y [%]", "N_MV", "change N_MV [%]", "Wz",
                    "Wz lateral", "max ΣY [kN]", "hunting"], rows)
    L += ["", "Software: " + ", ".join(f"{k} {v}" for k, v in m["software"].items()
                                      if k != "platform")]
    return [result.save(out / "combined.json"), md_.write(out / "combined.md", L)]

"""Building blocks of the comfort reports shared by every study that writes one.

A study's renderer collects runs (with their time series) and calls these to build
the sections of ``ngt_fullcar.render.html.write_page``: one section per run with
the same order of figures, a comparison across runs, the model description, the
parameters grouped by section with units, the software.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..constants import KMH, POSITIONS
from ..fda import FDAParams
from . import fmt, plots
from .html import bullets, figure, section, table, text

MODEL_DESCRIPTION = (
    "Exudyn multibody model of the NGT leading car: the car body and two bogie frames free "
    "in bounce, pitch and roll; four wheelsets free in bounce and roll (longitudinal, lateral "
    "and yaw motion held). Primary suspension per wheel, secondary suspension at four points, "
    "one linearized Hertzian contact spring per wheel, and under each wheelset a moving track "
    "model B (sleeper with rails in bounce and roll, two ballast masses, sleeper and ballast "
    "supports). The rail heights of Test Track 3 (design geometry plus ERRI B176 "
    "irregularities) enter as displacements in the contact springs, each wheel with its own "
    "delay. The FDA (fluid inertance in the mass matrix, quadratic pressure-loss damping, "
    "plunger spring to the bogie frame) acts in parallel with each secondary suspension, as "
    "native Exudyn element or as FMU. Implicit generalized-alpha at a fixed step.")


def slug(s: str) -> str:
    """An HTML id from a label: ``case2 (native)`` -> ``case2-native``."""
    return re.sub(r"[^a-z0-9]+", "-", s.lower()).strip("-")


def run_section(run, base, out: Path, command: str, position: str = "centre") -> dict:
    """One run's sub-section: figures in a fixed order, then its wheel-force table.

    Parameters
    ----------
    run : RunResult
        The run, with its series.
    base : RunResult or None
        The baseline run, drawn behind ``run`` in its figures; None (or ``run`` itself):
        not drawn.
    out : Path
        The folder of the report; the figures are written there.
    command : str
        The command that wrote the report (put in the PNGs' metadata).
    position : str
        The floor position of the text and figures, one of ``POSITIONS``.
    """
    sm = run.summary
    lab = plots.label(sm)
    stem = slug(lab)
    ref = base if (base is not None and base is not run) else None
    blocks = [text(f"rms floor acceleration z at the {position} {fmt.num(sm['rms_acc_z_m_s2'][position])} "
                   f"m/s² (dynamic part {fmt.num(sm['rms_acc_z_dyn_m_s2'][position])} m/s²), Sperling "
                   f"Wz {fmt.fixed(sm['wz'][position])}; {fmt.num(sm['speed_kmh'])} km/h, "
                   f"{fmt.num(sm['duration_s'])} s simulated, seed {sm['seed']}; wall time "
                   f"{fmt.num(sm['wall_time_s'], 3)} s.")]
    f1 = plots.floor_time_history(run, position, out / f"{stem}_acc.png", command, ref)
    blocks.append(figure(f1, f"Floor vertical acceleration at the {position}"
                         + (", against the baseline (grey)" if ref else "") + "."))
    f2 = plots.running_comfort([r for r in (ref, run) if r is not None], position,
                               out / f"{stem}_running.png", command)
    blocks.append(figure(f2, "Running rms and running Sperling Wz over 5 s windows."))
    f3 = plots.floor_psd([r for r in (ref, run) if r is not None], position,
                         out / f"{stem}_psd.png", command,
                         title=f"PSD of the floor acceleration ({position}), {lab}")
    blocks.append(figure(f3, "Power spectral density of the floor acceleration over the "
                             "evaluation window, with the Sperling weighting B_v (right axis)."))
    if "fda_s_rel" in run.series:
        f4 = plots.fda_motion(run, out / f"{stem}_fda.png", command)
        blocks.append(figure(f4, "FDA relative stroke and plunger spring force at the four points."))
    blocks.append(wheel_force_table(run))
    return section(stem, lab, blocks)


def wheel_force_table(run) -> dict:
    """Wheel-rail forces over the evaluation window, per wheel, in kN."""
    mask = plots.evaluation_mask(run.series, run.summary)
    wf = run.series["wheel_force"][mask] / 1e3
    names = [f"wheelset {i + 1} {s}" for i in range(wf.shape[1] // 2) for s in ("left", "right")]
    rows = [[n, fmt.num(wf[:, k].mean()), fmt.num(wf[:, k].min()), fmt.num(wf[:, k].max()),
             fmt.num(wf[:, k].std(), 3)] for k, n in enumerate(names)]
    return table(["wheel", "mean [kN]", "min [kN]", "max [kN]", "std [kN]"], rows,
                 "Wheel-rail forces over the evaluation window (compression positive).")


def positions_table(runs: list) -> dict:
    """rms and Wz at front, centre and rear for every run."""
    rows = []
    for r in runs:
        sm = r.summary if hasattr(r, "summary") else r
        rows.append([plots.label(sm)] + [fmt.num(sm["rms_acc_z_m_s2"][p]) for p in POSITIONS]
                    + [fmt.fixed(sm["wz"][p]) for p in POSITIONS])
    return table(["run"] + [f"rms {p} [m/s²]" for p in POSITIONS] + [f"Wz {p}" for p in POSITIONS],
                 rows, "Floor acceleration at the three positions (x = +a, 0, -a).")


def fda_designs_table(designs: dict[str, dict]) -> dict:
    """The FDA designs with their derived fluid mass and tuning frequency."""
    rows = []
    for name, d in designs.items():
        f = FDAParams.from_dict(d)
        rows.append([name, fmt.num(f.alpha), fmt.num(f.R), fmt.num(f.stroke), fmt.num(f.beta),
                     fmt.num(f.k_pi / 1e3), fmt.num(f.m_F, 3), fmt.num(f.C_q),
                     fmt.fixed(f.tuning_frequency)])
    return table(["design", "alpha [-]", "R [m]", "S [m]", "beta [-]", "k_pi [kN/m]", "m_F [kg]",
                  "C_q [N s²/m²]", "tuning frequency [Hz]"], rows,
                 "FDA designs (m_F = rho a l; tuning frequency sqrt(k_pi / m_eff) / 2 pi).")


def parameter_tables(params: dict) -> list[dict]:
    """One table per parameter section, with units (speeds in km/h)."""
    out = []
    for sec, d in params.items():
        if not isinstance(d, dict):
            continue
        rows = [[k, fmt.param_value(k, v), fmt.unit(k)] for k, v in d.items()
                if not isinstance(v, dict)]
        out.append(table(["parameter", "value", "unit"], rows, f"[{sec}]", "lrl"))
    return out


def software_table(software: dict) -> dict:
    return table(["package", "version"], [[k, v] for k, v in software.items()], "", "ll")


def model_section(params: dict, software: dict, designs: dict | None = None) -> dict:
    """The model description, the FDA designs, the parameters and the software.

    Parameters
    ----------
    params : dict
        The model parameters by section (``ModelParams`` as a dict), one table a section.
    software : dict
        Package name -> version.
    designs : dict, optional
        FDA design name -> ``FDAParams`` fields, shown in a table; None or empty: no table.
    """
    blocks = [text(MODEL_DESCRIPTION)]
    if designs:
        blocks.append(fda_designs_table(designs))
    blocks += [text("Parameters and run settings (SI units; the speed in km/h)."),
               *parameter_tables(params), text("Software."), software_table(software)]
    return section("model", "Model, parameters and software", blocks)


def speed_text(speed_m_s: float) -> str:
    return f"{fmt.num(speed_m_s * KMH)} km/h"


def ci_series(stats: dict, cases: list[str], mode: str) -> tuple[list, list, int]:
    """Means, half-widths and the smallest seed count of a mode's reductions.

    Parameters
    ----------
    stats : dict
        Statistics by ``"<case>/<mode>"``, with ``reduction_mean_pct``,
        ``reduction_ci95_pct`` [%] and ``n_seeds``; a missing entry gives NaN and 0 seeds.
    cases : list of str
        The cases, in the order of the lists returned.
    mode : str
        The FDA mode, e.g. ``"native"``.
    """
    st = [stats.get(f"{c}/{mode}", {}) for c in cases]
    m = [s.get("reduction_mean_pct", np.nan) for s in st]
    e = [s.get("reduction_ci95_pct", np.nan) for s in st]
    n = min((s.get("n_seeds", 0) for s in st), default=0)
    return m, e, n


__all__ = ["run_section", "positions_table", "model_section", "parameter_tables", "slug",
           "bullets", "ci_series", "speed_text", "fda_designs_table", "wheel_force_table"]

"""FMU versus native FDA: the quarter car and the full car, all five Table 5.1 cases.

For each pair the same model runs once with the native Exudyn FDA and once with
our FMU (co-simulation, one doStep per Exudyn step) on the same excitation, and
we compare: rms car-body acceleration (0.5 % allowed, at every floor position),
Wz (0.01), the reduction against the baseline (0.2 percentage points) and the
normalized rms difference of the time histories (2 %).

Writes ``results/fmu_vs_native.md`` and ``.json``.
"""

from __future__ import annotations

import numpy as np

from ..constants import FDA_CASES, KMH, POSITIONS
from ..fda import preset
from ..model import quarter_car as qc
from ..parameters import ModelParams
from ..runner import Runner
from ..simulate import software_versions
from ..spec import RunSpec
from ..stats import reduction
from .base import Result
from .quarter_car import excitation, input_history

#: what "agree" means (issue 5): rms within 0.5 %, Wz within 0.01, the reduction within
#: 0.2 percentage points, the time histories within 2 % normalized rms
LIMITS = {"rms_rel": 5e-3, "wz_abs": 0.01, "reduction_pp": 0.2, "nrms": 0.02}


def nrms(x, y) -> float:
    """||x - y|| / ||x|| over the samples."""
    x, y = np.asarray(x), np.asarray(y)
    return float(np.sqrt(np.mean((x - y) ** 2) / np.mean(x ** 2)))


# ---------------------------------------------------------------------------
# quarter car with the FMU (the native one is ngt_fullcar.model.quarter_car)
# ---------------------------------------------------------------------------

def quarter_car_pairs(car: str = "ngt", variants=("case1", "case2", "case3", "case4", "case5"),
                      duration: float = 20.0, seed: int = 1, step: float = 1e-3,
                      fmu_path=None) -> list[dict]:
    """Native vs FMU on one quarter car for several FDAs (one shared baseline).

    Parameters
    ----------
    car : str
        The quarter car: "road", "mb1" or "ngt".
    variants : sequence of str
        FDA presets (``ngt_fullcar.fda.preset``).
    duration : float
        Simulated time of each run [s].
    seed : int
        Seed of the irregularity.
    step : float
        Time step [s].
    fmu_path : str or Path, optional
        The .fmu; None builds / reuses ours.
    """
    exc = excitation(car)
    t, u, du = input_history(exc, duration, step, seed)
    base = qc.build_quarter_car(car, None)
    qc.simulate(base, u, step)
    s0 = base.series()
    mask = s0["t"] >= min(10.0, 0.5 * duration)
    rms0 = float(np.sqrt(np.mean(s0["carbody_acc"][mask] ** 2)))
    rows = []
    for variant in variants:
        fda = preset(variant)
        m = qc.build_quarter_car(car, fda)
        qc.simulate(m, u, step)
        sn = m.series()
        mf = qc.build_quarter_car(car, fda, fda_mode="fmu")
        qc.simulate(mf, u, step, fmu_path=fmu_path)
        sf = mf.series()
        a_n, s_n, a_f, s_f = sn["carbody_acc"], sn["fda_s_rel"], sf["carbody_acc"], sf["fda_s_rel"]
        rn = float(np.sqrt(np.mean(a_n[mask] ** 2)))
        rf = float(np.sqrt(np.mean(a_f[mask] ** 2)))
        red_n, red_f = reduction(rms0, rn), reduction(rms0, rf)
        rows.append({"model": f"quarter car {car}, FDA {variant}", "duration_s": duration,
                     "seed": seed, "speed_kmh": exc.speed * KMH, "psd": exc.psd,
                     "band_m": [exc.lambda_min, exc.lambda_max], "rms_baseline": rms0,
                     "rms_native": rn, "rms_fmu": rf, "rms_rel_diff": abs(rf / rn - 1),
                     "reduction_native_pct": red_n, "reduction_fmu_pct": red_f,
                     "reduction_diff_pp": abs(red_f - red_n),
                     "nrms_acc": nrms(a_n[mask], a_f[mask]), "nrms_s_rel": nrms(s_n[mask], s_f[mask])})
    return rows


# ---------------------------------------------------------------------------
# full car: the Table 5.2 runs of the table seed (read from the cache when there)
# ---------------------------------------------------------------------------

def full_car_pairs(params: ModelParams, runner: Runner, fmu=None) -> list[dict]:
    """Native vs FMU on the full car, every Table 5.1 case (the Table 5.2 runs of that seed).

    Parameters
    ----------
    params : ModelParams
        The runs' parameters (its FDA is replaced by each case's).
    runner : Runner
        Runs (or reads from the cache) the runs.
    fmu : str, optional
        The FMU file of the FMU runs; None uses ours.
    """
    base = params.replace(fda=None)
    specs = [RunSpec(base, "baseline", "none")]
    for case in FDA_CASES:
        for mode in ("native", "fmu"):
            specs.append(RunSpec(base.replace(fda=preset(case)), case, mode,
                                 fmu if mode == "fmu" else None))
    res = runner.run(specs, True)
    sb = res[0].summary
    out = []
    for k, case in enumerate(FDA_CASES):
        nat, fmu_r = res[1 + 2 * k], res[2 + 2 * k]
        sn, sf = nat.summary, fmu_r.summary
        row = {"model": f"full car {case}", "duration_s": sn["duration_s"], "seed": sn["seed"],
               "wall_native_s": sn["wall_time_s"], "wall_fmu_s": sf["wall_time_s"]}
        mask = nat.series["t"] >= (1 - params.run.eval_fraction) * params.run.duration - 1e-12
        for p in POSITIONS:
            row[f"rms_native_{p}"] = sn["rms_acc_z_m_s2"][p]
            row[f"rms_fmu_{p}"] = sf["rms_acc_z_m_s2"][p]
            row[f"rms_rel_diff_{p}"] = abs(sf["rms_acc_z_m_s2"][p] / sn["rms_acc_z_m_s2"][p] - 1)
            row[f"wz_abs_diff_{p}"] = abs(sf["wz"][p] - sn["wz"][p])
            rb = sb["rms_acc_z_m_s2"][p]
            row[f"reduction_diff_pp_{p}"] = abs(reduction(rb, sf["rms_acc_z_m_s2"][p])
                                                - reduction(rb, sn["rms_acc_z_m_s2"][p]))
            row[f"nrms_acc_{p}"] = nrms(nat.series[f"acc_z_{p}"][mask],
                                        fmu_r.series[f"acc_z_{p}"][mask])
        row["nrms_s_rel"] = nrms(nat.series["fda_s_rel"][mask], fmu_r.series["fda_s_rel"][mask])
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


def compute(runner: Runner, params: ModelParams | None = None, quarter_duration: float = 20.0,
            command: str = "python scenarios/fmu_vs_native.py") -> Result:
    """Both comparisons (quarter car: the five designs and the NGT quarter-car FDA).

    Parameters
    ----------
    runner : Runner
        Runs (or reads from the cache) the full-car runs.
    params : ModelParams or None
        The full car's parameters; None: the defaults.
    quarter_duration : float
        Simulated time of each quarter-car run [s].
    command : str
        The command line recorded in the result's meta.
    """
    params = params or ModelParams()
    quarter = quarter_car_pairs("ngt", FDA_CASES + ("ngt-quarter",), quarter_duration)
    full = full_car_pairs(params, runner)
    data = {"limits": LIMITS, "quarter_car": quarter, "full_car": full,
            "all_pass": all(passes(r) for r in quarter + full)}
    meta = {"command": command, "software": software_versions(), "step_s": params.solver.step,
            "speed_kmh": params.run.speed * KMH, "duration_s": params.run.duration,
            "seed": params.run.seed}
    return Result("fmu_vs_native", data, meta)

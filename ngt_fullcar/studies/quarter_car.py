"""The study's quarter-car results in Exudyn: Tables 4.7, 4.8, 4.12, 4.13 and section 3.4.

What is reproduced (docs/study.md section 3):

* road car (Table 3.1), without and with the FDA (alpha 10, k_pi 84 kN/m), 54 km/h,
  50 s, "bad unfortified road" (Appendix C, Table C.1): rms car-body acceleration
  0.478 -> 0.490 m/s^2, rms tyre force 3237.2 -> 3238.0 N;
* Manchester benchmark 1 (Table 4.3) with the FDAs of Table 4.6 (alpha 50, k_pi
  10300; alpha 100, k_pi 21500), 120 km/h, 50 s, track model B: Table 4.7 rms
  acceleration 0.0291 -> 0.0281 (-3.4 %) / 0.0278 (-4.5 %), Table 4.8 rms wheel-rail
  force 109099 -> 109123 / 109152 N;
* NGT quarter car (Table 4.10) with the FDA of Table 4.11 (alpha 50, k_pi 6700),
  same conditions: Table 4.12 0.0395 -> 0.0380 (-3.8 %), Table 4.13 153145 ->
  153138 N.

The study's "rms force" is the rms of the total wheel-rail force, static load
included (e.g. 109099 N against a static 108981 N); we report that and, because the
static load dominates it, also the rms of the dynamic part (the standard deviation).

SpectrumBand
----------
The study names the spectra but neither the level nor the band of its "standard
German track", and its numbers cannot come from the published levels: with the
German high-speed spectrum (``ngt_fullcar.track.psd.german_psd``, = ERRI B176
"vertical-low"/"-high") no level and band gives both conventional baselines (the
linear models give MB1/NGT = 1.3-2.3, the study 0.74; ``baseline_calibration``),
and the road spectrum of Table C.1 as printed gives 7 m/s^2 instead of 0.478 m/s^2.
Because the FDA is nonlinear (its equivalent damping grows with its stroke), its
effect depends on the excitation level, and the one level the study does give is
the conventional car's rms acceleration. So the tables use (``matched``):

* rail: the German high-speed spectrum shape in the band **3-150 m** (0.22-11 Hz at
  120 km/h, so that the car-body bounce the FDA is tuned to is excited; the project's
  full-car band), its level scaled per car so that the linear baseline (exact for the
  conventional car) equals the study's: x 0.0292 (MB1) and x 0.0962 (NGT) of "low";
* road: Table C.1 "bad unfortified road", S = b0 / (a0 + a2 Omega^2 + a4 Omega^4)
  [m^2/(rad/m), one-sided, Omega = 2 pi / lambda], band **0.5-100 m** (0.15-30 Hz
  at 54 km/h), scaled x 0.0047 the same way.

``published-short`` (German "low" as published, 3-25 m, the ERRI measured range;
road as printed) and ``published-long`` (German "low", 3-150 m) are run beside it.

* Random-phase synthesis (as ``ngt_fullcar.track.irregularities``) on the grid
  dx = v h, so each time step reads one exact sample; the irregularity fades in with
  a raised cosine over the first 2 s; evaluation from 10 s to the end (the study's
  rail figures start at 10 or 15 s).
* Seeds: 1 gives the table row (the study had one realization); seeds 1..n give the
  mean and the 95 % confidence interval (Student t) of each change. All variants of
  one seed see the same profile (common random numbers).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, replace

import numpy as np
import scipy.optimize

from .. import design, linear, reference
from ..constants import KMH
from ..errors import ParameterError, SimulationError
from ..fda import FDAParams, preset
from ..model import quarter_car as qc
from ..paramtools import check_choice, check_positive
from ..runner import Runner
from ..simulate import software_versions
from ..stats import mean_ci95
from ..track.excitation import raised_cosine
from ..track.irregularities import check_seed, synthesize
from ..track.psd import SpectrumBand
from .base import Result


_V_ROAD = reference.QUARTER_SPEED_KMH["road"] / KMH
_V_RAIL = reference.QUARTER_SPEED_KMH["rail"] / KMH
ROAD_PUBLISHED = SpectrumBand("bad-unfortified-road", 0.5, 100.0, _V_ROAD)
RAIL_SHORT = SpectrumBand("german-low", 3.0, 25.0, _V_RAIL)
RAIL_LONG = SpectrumBand("german-low", 3.0, 150.0, _V_RAIL)


def linear_baseline_rms(car: str, exc: SpectrumBand) -> float:
    """Frequency-domain rms car-body acceleration of the conventional quarter car [m/s^2].

    Road: ``linear.road_quarter_car``; rail: ``linear.rail_quarter_car_track``
    (rigid contact), for the one-sided spectrum of ``exc`` over its band.
    """
    if car == "road":
        s = linear.road_quarter_car()
    else:
        fn = {"mb1": linear.manchester_benchmark_1_quarter, "ngt": linear.ngt_quarter_car}[car]
        s = linear.rail_quarter_car_track(fn())
    h = lambda w: linear.output_response(s, w, "z_c", "acceleration")[:, 0]  # noqa: E731
    return float(linear.rms_from_psd(h, exc.psd_func(), exc.speed, exc.lambda_min, exc.lambda_max))


def level_matched(car: str, exc: SpectrumBand) -> SpectrumBand:
    """``exc`` with the PSD scaled so that the linear baseline rms equals the study's.

    The study gives neither the level nor the band of its "standard German track"
    (and its road level makes no sense with a linear tyre, see the docs), but it gives
    the conventional car's rms acceleration. The FDA's damping grows with its stroke
    (c = 8/(3 pi) C_q w X), so its effect depends on the excitation level: matching the
    baseline rms fixes that level. The linear model is exact for the baseline.
    """
    base = replace(exc, scale=1.0)
    target = STUDY[car]["baseline"]["rms_acc"]
    return replace(exc, scale=(target / linear_baseline_rms(car, base)) ** 2)


# the study's numbers (thesis Fig. 3.5/3.6, 4.14-4.17, 4.22/4.23)
STUDY = reference.QUARTER_RESULTS
#: the study's FDA variants per car
VARIANTS = {"road": ("road-car",), "mb1": ("mb1-alpha50", "mb1-alpha100"), "ngt": ("ngt-quarter",)}
CAR_TITLES = {"road": "road car (Table 3.1), 54 km/h", "mb1": "Manchester benchmark 1 (Tables 4.7, 4.8), 120 km/h",
              "ngt": "NGT quarter car (Tables 4.12, 4.13), 120 km/h"}


def input_history(exc: SpectrumBand, duration: float, step: float, seed: int,
                  fade_in: float = 2.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, u, u') on t_k = k step: the profile at s = v t, faded in over ``fade_in`` s.

    Parameters
    ----------
    exc : SpectrumBand
        The spectrum, wavelength band and speed.
    duration : float
        Simulated time [s].
    step : float
        Time step [s]; v step must be <= lambda_min / 4.
    seed : int
        Seed of the random profile.
    fade_in : float
        Duration of the raised-cosine fade-in [s].
    """
    n = int(round(duration / step)) + 1
    dx = exc.speed * step
    if dx > exc.lambda_min / 4:
        raise ParameterError(f"step = {step} is too long: v h = {dx:.3f} m must be <= "
                             f"lambda_min / 4 = {exc.lambda_min / 4} m")
    z, dz = synthesize(n, dx, exc.psd_func(), exc.lambda_min, exc.lambda_max,
                       np.random.default_rng(check_seed(seed)))
    t = np.arange(n) * step
    ramp = raised_cosine(t, fade_in)
    dramp = np.gradient(ramp, t)
    return t, ramp * z, ramp * dz * exc.speed + dramp * z


@dataclass
class QuarterRun:
    """Settings of one quarter-car run."""

    car: str = "ngt"
    fda: str | FDAParams | None = None      # None/"none", preset name, or FDAParams
    duration: float = 50.0                  # [s]
    seed: int = 1
    step: float = 1e-3                      # [s]
    eval_start: float = 10.0                # [s]
    fade_in: float = 2.0                    # [s]
    contact: str = "rigid"
    k_pi_factor: float = 1.0                # scales the FDA's k_pi (sensitivity)
    symbolic: bool = True
    excitation: SpectrumBand | None = None

    def validate(self) -> None:
        check_choice("car", self.car, qc.CARS)
        check_choice("contact", self.contact, qc.CONTACTS)
        check_positive("duration", self.duration)
        check_positive("step", self.step)
        check_positive("k_pi_factor", self.k_pi_factor)
        check_seed(self.seed)
        if self.duration / self.step < 10:
            raise ParameterError(f"duration = {self.duration} is too short for step = {self.step}: "
                                 "need at least 10 steps")
        if not 0 <= self.eval_start < self.duration:
            raise ParameterError(f"eval_start = {self.eval_start} is not allowed: must be in "
                                 f"[0, duration = {self.duration}) s")


def run_quarter(run: QuarterRun, keep_series: bool = False) -> dict:
    """Simulate one quarter car; return the rms values and run facts (SI, JSON-able)."""
    run.validate()
    fda = qc.resolve_fda(run.car, run.fda)
    if fda is not None and run.k_pi_factor != 1.0:
        fda = replace(fda, k_pi=fda.k_pi * run.k_pi_factor)
    exc = run.excitation or excitation(run.car)
    wall0 = time.perf_counter()
    t, u, du = input_history(exc, run.duration, run.step, run.seed, run.fade_in)
    model = qc.build_quarter_car(run.car, fda, contact=run.contact, symbolic=run.symbolic)
    qc.simulate(model, u, run.step, du if model.rate_name else None)
    ser = model.series()
    ts, a, F = ser["t"], ser["carbody_acc"], ser["contact_force"]
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(F))):
        raise SimulationError("the quarter-car run produced non-finite values")
    mask = ts >= run.eval_start - 1e-9
    out = {"car": run.car, "fda": None if fda is None else (run.fda if isinstance(run.fda, str) else "custom"),
           "fda_params": None if fda is None else fda.to_dict(),
           "k_pi_N_m": None if fda is None else fda.k_pi, "k_pi_factor": run.k_pi_factor,
           "contact": model.contact, "speed_kmh": exc.speed * 3.6, "duration_s": run.duration,
           "seed": run.seed, "step_s": run.step, "psd": exc.psd,
           "band_m": [exc.lambda_min, exc.lambda_max],
           "evaluation_window_s": [float(ts[mask][0]), float(ts[mask][-1])],
           "fade_in_s": run.fade_in,
           "rms_acc_m_s2": float(np.sqrt(np.mean(a[mask] ** 2))),
           "rms_force_N": float(np.sqrt(np.mean(F[mask] ** 2))),
           "std_force_N": float(np.std(F[mask])),
           "static_force_N": model.static_contact_force,
           "min_force_N": float(F[mask].min()),
           "contact_loss_fraction": float(np.mean(F[mask] <= 0)),
           "rms_input_m": float(np.sqrt(np.mean(u[t >= run.eval_start - 1e-9] ** 2)))}
    if fda is not None:
        s_rel = ser["fda_s_rel"]
        out["fda_rms_s_rel_m"] = float(np.sqrt(np.mean(s_rel[mask] ** 2)))
        out["fda_max_s_rel_m"] = float(np.abs(s_rel[mask]).max())
        out["fda_stroke_margin_m"] = float(fda.stroke / 2 - out["fda_max_s_rel_m"])
    out["wall_time_s"] = time.perf_counter() - wall0
    if keep_series:
        out["series"] = {"t": ts, "acc": a, "force": F,
                         "s_rel": ser.get("fda_s_rel")}
    return out


EXCITATION_CONFIGS = ("matched", "published-short", "published-long")


def excitation(car: str, config: str = "matched") -> SpectrumBand:
    """The excitation of a car for one of ``EXCITATION_CONFIGS``.

    * ``matched`` (the tables): rail - German high-speed spectrum shape, 3-150 m,
      level scaled so the linear baseline equals the study's conventional rms
      (``level_matched``); road - Table C.1 "bad unfortified road", 0.5-100 m,
      scaled the same way;
    * ``published-short``: rail - German "low" level as published, 3-25 m (the ERRI
      measured range); road - Table C.1 as printed;
    * ``published-long``: rail - German "low" as published, 3-150 m; road - as printed.
    """
    check_choice("excitation", config, EXCITATION_CONFIGS)
    if car == "road":
        return level_matched(car, ROAD_PUBLISHED) if config == "matched" else ROAD_PUBLISHED
    if config == "matched":
        return level_matched(car, RAIL_LONG)
    return RAIL_SHORT if config == "published-short" else RAIL_LONG


# --------------------------------------------------------------------------
# linear checks of the excitation level
# --------------------------------------------------------------------------

def baseline_calibration(levels=("low", "high"),
                         bands=((3.0, 25.0), (3.0, 150.0), (1.0, 150.0))) -> list[dict]:
    """Linear rms car-body acceleration of the rail baselines for published spectra and bands.

    The evidence for ``level_matched``: no published level and band gives both
    of the study's baselines.
    """
    rows = []
    for car in ("mb1", "ngt"):
        for q in levels:
            for lo, hi in bands:
                e = SpectrumBand(f"german-{q}", lo, hi, RAIL_LONG.speed)
                rows.append({"car": car, "level": q, "band_m": [lo, hi],
                             "rms_acc_m_s2": linear_baseline_rms(car, e),
                             "study_m_s2": STUDY[car]["baseline"]["rms_acc"]})
    return rows


def quasi_linear_reduction(car: str, variant: str, exc: SpectrumBand | None = None,
                           k_pi_factor: float = 1.0) -> dict:
    """The study's design model: change of rms car-body acceleration with c_fda(w, X).

    c_fda(w) = 8/(3 pi) C_q w X (Eq. 2.43) with the self-consistent X = sqrt(2)
    sigma_rel (Brent; ``ngt_fullcar.design.random_amplitude`` for the rail cars),
    then the frequency-domain rms of the linear quarter car (rail: on track B, rigid
    contact; road: ``ngt_fullcar.linear.road_quarter_car``).

    Parameters
    ----------
    car : str
        "road", "mb1" or "ngt".
    variant : str
        The FDA preset (one of ``VARIANTS[car]``).
    exc : SpectrumBand or None
        The excitation; None: ``excitation(car)``.
    k_pi_factor : float
        Factor on the preset's k_pi.
    """
    exc = exc or excitation(car)
    fda = preset(variant)
    fda = replace(fda, k_pi=fda.k_pi * k_pi_factor)
    psd = exc.psd_func()
    band = (exc.speed, exc.lambda_min, exc.lambda_max)

    def rms(s, out="z_c", kind="acceleration"):
        h = lambda w: linear.output_response(s, w, out, kind)[:, 0]  # noqa: E731
        return float(linear.rms_from_psd(h, psd, *band))

    if car == "road":
        def system(X):
            return linear.road_quarter_car(fda=fda, c_fda=linear.c_fda_law(fda, X))
        g = lambda X: X - math.sqrt(2.0) * rms(system(X), "fda_rel", "displacement")  # noqa: E731
        hi = max(math.sqrt(2.0) * rms(system(1e-9), "fda_rel", "displacement"), 2e-9)
        X = float(scipy.optimize.brentq(g, 1e-9, hi, rtol=1e-6))
        r0, r1 = rms(linear.road_quarter_car()), rms(system(X))
    else:
        data = {"mb1": linear.manchester_benchmark_1_quarter, "ngt": linear.ngt_quarter_car}[car]()
        X = design.random_amplitude(data, fda, psd, *band)
        r0 = rms(design.quarter_car_system(data, None))
        r1 = rms(design.quarter_car_system(data, fda, X))
    return {"amplitude_m": X, "rms_base_m_s2": r0, "rms_fda_m_s2": r1,
            "reduction_pct": 100 * (r1 / r0 - 1)}


# --------------------------------------------------------------------------
# the scenario
# --------------------------------------------------------------------------

def _run_task(task: QuarterRun) -> dict:
    return run_quarter(task)


def _ci95(x) -> tuple[float, float, float]:
    """Mean and the bounds of the 95 % Student-t confidence interval of the mean."""
    m, h, _ = mean_ci95(x)
    return m, m - h, m + h


def _change(runs, base, seeds, key):
    return [100 * (runs[s][key] / base[s][key] - 1) for s in seeds]


def compute(seeds=tuple(range(1, 11)), k_pi_factors=(0.5, 1.0, 2.0), duration: float = 50.0,
            step: float = 1e-3, contact: str = "rigid", runner: Runner | None = None,
            table_seed: int | None = None, configs=EXCITATION_CONFIGS,
            command: str = "ngt-fullcar quarter tables") -> Result:
    """Run the scenario; the result holds the tables (no files are written).

    Parameters
    ----------
    seeds : sequence of int
        Monte-Carlo seeds (common random numbers).
    k_pi_factors : sequence of float
        The NGT k_pi sensitivity (factors on the study's 6700 N/m), run with
        the first of ``configs``.
    duration : float
        Simulated time of each run [s].
    step : float
        Time step [s].
    contact : {"rigid", "spring"}
        How the irregularity enters between wheel and rail (rail cars).
    runner : Runner, optional
        Runs the simulations (``Runner.map``: its processes or Dask cluster, its progress
        bar; quarter runs are not cached); None: one process, no progress bar.
    table_seed : int or None
        The seed that gives the table row (one of ``seeds``); None: the first.
    configs : sequence of str
        Excitation configurations (``EXCITATION_CONFIGS``); the first is the table's.
    command : str
        The command line recorded in the result's meta.
    """
    seeds = [check_seed(s) for s in seeds]
    if not seeds:
        raise ParameterError("seeds must not be empty")
    table_seed = seeds[0] if table_seed is None else check_seed(table_seed)
    if table_seed not in seeds:
        raise ParameterError(f"table_seed = {table_seed} is not among the seeds {seeds}")
    configs = list(configs)
    for c in configs:
        check_choice("excitation", c, EXCITATION_CONFIGS)
    for f in k_pi_factors:
        check_positive("k_pi factor", f)
    wall0 = time.perf_counter()
    exc = {(cfg, car): excitation(car, cfg) for cfg in configs for car in ("road", "mb1", "ngt")}
    # the road car has one published excitation: run it for "matched" and "published-short"
    road_cfgs = [c for c in configs if c != "published-long"] or configs[:1]
    tasks, keys = [], []

    def add(cfg, car, variant, seed, f=1.0):
        tasks.append(QuarterRun(car, None if variant == "baseline" else variant, duration, seed,
                                step, contact=contact, k_pi_factor=f, excitation=exc[(cfg, car)]))
        keys.append((cfg, car, variant, f, seed))

    for cfg in configs:
        for car in ("road", "mb1", "ngt"):
            if car == "road" and cfg not in road_cfgs:
                continue
            for seed in seeds:
                for v in ("baseline",) + VARIANTS[car]:
                    add(cfg, car, v, seed)
    for f in k_pi_factors:
        if f != 1.0:
            for seed in seeds:
                add(configs[0], "ngt", "ngt-quarter", seed, f)
    runner = runner if runner is not None else Runner(jobs=1, progress=False)
    results = runner.map(_run_task, tasks, desc="quarter-car runs")
    by = dict(zip(keys, results))

    main = configs[0]
    cars = {}
    for car in ("road", "mb1", "ngt"):
        base = {s: by[(main, car, "baseline", 1.0, s)] for s in seeds}
        rows = [_row(car, "baseline", base, None, table_seed)]
        for v in VARIANTS[car]:
            rows.append(_row(car, v, {s: by[(main, car, v, 1.0, s)] for s in seeds}, base,
                             table_seed))
        for r in rows[1:]:
            r["quasi_linear_change_acc_pct"] = quasi_linear_reduction(
                car, r["variant"], exc[(main, car)])["reduction_pct"]
        cars[car] = {"excitation": asdict(exc[(main, car)]) | {"description": exc[(main, car)].describe()},
                     "rows": rows}

    sens = []
    base = {s: by[(main, "ngt", "baseline", 1.0, s)] for s in seeds}
    for f in k_pi_factors:
        rs = {s: by[(main, "ngt", "ngt-quarter", f, s)] for s in seeds}
        red = _change(rs, base, seeds, "rms_acc_m_s2")
        m, lo, hi = _ci95(red)
        ql = quasi_linear_reduction("ngt", "ngt-quarter", exc[(main, "ngt")], k_pi_factor=f)
        sens.append({"k_pi_factor": f, "k_pi_N_m": rs[seeds[0]]["k_pi_N_m"],
                     "change_table_seed_pct": red[seeds.index(table_seed)],
                     "change_mean_pct": m, "change_ci95_pct": [lo, hi],
                     "max_stroke_m": rs[table_seed]["fda_max_s_rel_m"],
                     "quasi_linear_change_pct": ql["reduction_pct"],
                     "quasi_linear_amplitude_m": ql["amplitude_m"]})

    other = []
    for cfg in configs[1:]:
        for car in ("road", "mb1", "ngt"):
            if car == "road" and cfg not in road_cfgs:
                continue
            base = {s: by[(cfg, car, "baseline", 1.0, s)] for s in seeds}
            for v in VARIANTS[car]:
                rs = {s: by[(cfg, car, v, 1.0, s)] for s in seeds}
                m, lo, hi = _ci95(_change(rs, base, seeds, "rms_acc_m_s2"))
                fm, flo, fhi = _ci95(_change(rs, base, seeds, "std_force_N"))
                sb = STUDY[car]
                other.append({"config": cfg, "car": car, "variant": v,
                              "excitation": exc[(cfg, car)].describe(),
                              "rms_acc_base_mean_m_s2": float(np.mean([base[s]["rms_acc_m_s2"] for s in seeds])),
                              "change_acc_mean_pct": m, "change_acc_ci95_pct": [lo, hi],
                              "change_std_force_mean_pct": fm, "change_std_force_ci95_pct": [flo, fhi],
                              "contact_loss_fraction_base": float(np.mean([base[s]["contact_loss_fraction"] for s in seeds])),
                              "quasi_linear_change_acc_pct": quasi_linear_reduction(car, v, exc[(cfg, car)])["reduction_pct"],
                              "study_change_acc_pct": 100 * (sb[v]["rms_acc"] / sb["baseline"]["rms_acc"] - 1)})

    doc = {"description": "Quarter cars of the study (Tables 4.7, 4.8, 4.12, 4.13; section 3.4) in Exudyn",
           "settings": {"duration_s": duration, "step_s": step, "seeds": seeds,
                        "table_seed": table_seed, "contact": contact, "fade_in_s": 2.0,
                        "evaluation_start_s": 10.0, "table_excitation": main,
                        "configs": configs, "speed_kmh": dict(reference.QUARTER_SPEED_KMH)},
           "cars": cars, "k_pi_sensitivity_ngt": sens, "other_excitations": other,
           "baseline_calibration": baseline_calibration(),
           "runs": [dict(r, config=k[0]) for k, r in zip(keys, results)]}
    meta = {"command": command, "wall_time_s": time.perf_counter() - wall0,
            "software": software_versions()}
    return Result("quarter_car_tables", doc, meta)


def _row(car, variant, runs: dict, base: dict | None, table_seed: int) -> dict:
    seeds = sorted(runs)
    r = runs[table_seed]
    st = STUDY[car].get(variant, {})
    row = {"variant": variant, "k_pi_N_m": r["k_pi_N_m"],
           "rms_acc_m_s2": r["rms_acc_m_s2"], "rms_force_N": r["rms_force_N"],
           "std_force_N": r["std_force_N"], "static_force_N": r["static_force_N"],
           "study_rms_acc_m_s2": st.get("rms_acc"), "study_rms_force_N": st.get("rms_force"),
           "rms_acc_mean_m_s2": float(np.mean([runs[s]["rms_acc_m_s2"] for s in seeds])),
           "contact_loss_fraction": r["contact_loss_fraction"]}
    if st:
        row["diff_rms_acc_vs_study_pct"] = 100 * (r["rms_acc_m_s2"] / st["rms_acc"] - 1)
        row["diff_rms_force_vs_study_N"] = r["rms_force_N"] - st["rms_force"]
    if "fda_max_s_rel_m" in r:
        row["fda_max_s_rel_m"] = r["fda_max_s_rel_m"]
        row["fda_rms_s_rel_m"] = r["fda_rms_s_rel_m"]
    if base is not None:
        b0 = base[table_seed]
        row["change_acc_pct"] = 100 * (r["rms_acc_m_s2"] / b0["rms_acc_m_s2"] - 1)
        row["change_std_force_pct"] = 100 * (r["std_force_N"] / b0["std_force_N"] - 1)
        row["change_rms_force_N"] = r["rms_force_N"] - b0["rms_force_N"]
        m, lo, hi = _ci95(_change(runs, base, seeds, "rms_acc_m_s2"))
        row["change_acc_mean_pct"], row["change_acc_ci95_pct"] = m, [lo, hi]
        m, lo, hi = _ci95(_change(runs, base, seeds, "std_force_N"))
        row["change_std_force_mean_pct"], row["change_std_force_ci95_pct"] = m, [lo, hi]
        sb = STUDY[car]["baseline"]
        row["study_change_acc_pct"] = 100 * (st["rms_acc"] / sb["rms_acc"] - 1)
        row["study_change_rms_force_N"] = st["rms_force"] - sb["rms_force"]
        row["diff_change_acc_vs_study_pp"] = row["change_acc_mean_pct"] - row["study_change_acc_pct"]
    return row







"""Robust design of the yaw FDA: NSGA-II on the linear model, verified in the time domain.

Can an FDA replace the yaw damper? The search (docs/studies/yaw_fda.md) varies the yaw FDA's
geometry (alpha, R, S, beta), its plunger spring (the series stiffness of the whole chain),
its plunger mass and the number per side (n identical FDAs in parallel act as one of n
times the fluid density, spring and mass: every force scales by n), in the yaw damper's
place. Objectives, all minimized:

* ``critical_speed``: minus the worst linear critical speed over the conicities
  ``SEARCH_CONICITIES``, with the quadratic loss taken at the small stroke amplitude
  ``robust_amplitude`` (0.1 mm [A]: a limit cycle of the yaw FDA below that is not hunting;
  the loss gives no damping at vanishing amplitude);
* ``comfort``: the rms lateral floor acceleration at the car-body centre (in the car-body
  frame) on the lateral ERRI PSD at 400 km/h, conicity 0.2, as a ratio to the conventional
  car's, the loss taken at the stated amplitude ``lateral.fda_linear_amplitude``;
* ``curving``: the force of the yaw FDA as the bogie turns against the car body in a curve
  transition (R 600 m after 100 m at 100 km/h: the damper's stroke d a / R is reached in
  L / v, so its rate is d a v / (R L)), C_q v^2 against the conventional damper's c v.

Constraints: stable to 440 km/h (1.1 x 400) at every conicity of the search; the
3-sigma stroke within S/2 and the 3-sigma plunger force below ``force_max_N`` in the ride
scenario at 440 km/h.

The verification runs the front in the time domain: the run-down at each of
``verify_conicities`` on the cone with Polach's creep (the quadratic loss itself), and
Test Track 3 at 400 and 440 km/h on S1002 / 60E1 (``verify_seeds`` seeds, 95 % intervals),
beside the linear numbers, flagged where the critical speeds differ by more than 2 %.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pymoo.core.problem import ElementwiseProblem

from .. import linear as L
from ..constants import KMH
from ..errors import ParameterError
from ..fda import FDAParams
from ..parameters import YAW_FDA_PRESETS, ModelParams
from ..paramtools import read_toml
from ..runner import Runner
from ..simulate import software_versions
from ..spec import RunSpec, code_version, file_digest
from ..stability import max_real_part
from ..stats import mean_ci95
from ..track.psd import erri_psd
from ..vehicle import describe
from .base import Result
from .nonlinear_stability import NonlinearConfig, run_down
from .optimization import check_bound_table, search, spread
from .running_safety import on_real_profiles
from .yaw_fda import with_yaw_damper, yaw_tables

#: the design variables and their default ranges
DEFAULT_BOUNDS = {"alpha": (10.0, 2000.0), "R": (0.03, 0.075), "stroke": (0.2, 0.73),
                  "beta": (0.2, 2.0), "k_pi": (1.0e6, 20.0e6), "m_pi": (1.0, 10.0),
                  "n_per_side": (1.0, 2.0)}
OBJECTIVES = ("critical_speed", "comfort", "curving")
SEARCH_CONICITIES = (0.05, 0.2, 0.4)
#: the coarse speed grid of the critical-speed search [km/h] (then bisection)
SPEED_GRID_KMH = (150.0, 250.0, 350.0, 440.0, 520.0, 600.0)
#: the required speed: EN 14363's 1.1 x the 400 km/h service speed [km/h]
V_REQUIRED_KMH = 440.0
#: the curve transition of the curving measure: radius [m], transition [m], speed [km/h]
CURVE = (600.0, 100.0, 100.0)


@dataclass(frozen=True)
class YawOptConfig:
    """The search and its verification (validated at once: one line per bad value)."""

    bounds: dict = field(default_factory=lambda: dict(DEFAULT_BOUNDS))
    robust_amplitude: float = 1.0e-4
    force_max_N: float = 25.0e3
    stroke_sigmas: float = 3.0
    pop_size: int = 20
    n_gen: int = 10
    seed: int = 1
    n_freq: int = 300
    n_verify: int = 3
    verify_seeds: int = 10
    verify_duration_s: float = 100.0
    decel_kmh_s: float = 5.0
    verify_conicities: tuple = (0.05, 0.2, 0.4)
    params: ModelParams = field(default_factory=ModelParams)
    command: str = "ngt-fullcar yaw-optimize"

    def __post_init__(self):
        b = self.bounds
        check_bound_table(b, DEFAULT_BOUNDS)
        for name, lim in (("alpha", 1.0), ("R", 0.0), ("stroke", 0.0), ("beta", 0.0),
                          ("k_pi", 0.0), ("m_pi", 0.0)):
            if not b[name][0] > lim:
                raise ParameterError(f"bounds.{name} = {list(b[name])} is not allowed: must be "
                                     f"> {lim:g} (non-physical)")
        if not (b["n_per_side"][0] >= 1 and b["n_per_side"][1] <= 4):
            raise ParameterError(f"bounds.n_per_side = {list(b['n_per_side'])} is not allowed: "
                                 "must lie in [1, 4]")
        for name, v, lo, hi in (("robust_amplitude", self.robust_amplitude, 1e-6, 0.01),
                                ("force_max_N", self.force_max_N, 1.0, 1e6),
                                ("stroke_sigmas", self.stroke_sigmas, 0.5, 10.0),
                                ("verify_duration_s", self.verify_duration_s, 10.0, 1000.0),
                                ("decel_kmh_s", self.decel_kmh_s, 0.5, 100.0)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
                raise ParameterError(f"{name} = {v!r} is not allowed: must be in [{lo:g}, {hi:g}]")
        for name, v, lo in (("pop_size", self.pop_size, 4), ("n_gen", self.n_gen, 1),
                            ("n_freq", self.n_freq, 50), ("n_verify", self.n_verify, 1),
                            ("verify_seeds", self.verify_seeds, 1)):
            if not isinstance(v, int) or isinstance(v, bool) or v < lo:
                raise ParameterError(f"{name} = {v!r} is not allowed: must be an integer >= {lo}")

    @property
    def names(self) -> list[str]:
        return list(self.bounds)


def config_from_toml(path, **overrides) -> YawOptConfig:
    """A ``YawOptConfig`` from ``[bounds]``, ``[constraints]`` and ``[search]`` tables."""
    data = read_toml(path)
    keys = {"constraints": ("robust_amplitude", "force_max_N", "stroke_sigmas"),
            "search": ("pop_size", "n_gen", "seed", "n_freq", "n_verify", "verify_seeds",
                       "verify_duration_s", "decel_kmh_s")}
    kw = dict(overrides)
    for table, vals in data.items():
        if table == "bounds":
            kw["bounds"] = {**DEFAULT_BOUNDS, **{k: tuple(v) if isinstance(v, list) else v
                                                 for k, v in vals.items()}}
            continue
        if table not in keys:
            raise ParameterError(f"unknown table [{table}] (known: bounds, constraints, search)")
        for name, v in vals.items():
            if name not in keys[table]:
                raise ParameterError(f"unknown parameter {table}.{name!r} (known: "
                                     f"{', '.join(keys[table])})")
            kw[name] = v
    return YawOptConfig(**kw)


def design_fda(x: dict) -> FDAParams:
    """One FDA per side standing for ``n_per_side`` identical ones in parallel."""
    n = int(round(x.get("n_per_side", 1)))
    base = YAW_FDA_PRESETS["yaw-case5"]
    return base.replace(alpha=x["alpha"], R=x["R"], stroke=x["stroke"], beta=x["beta"],
                        k_pi=x["k_pi"] * n, m_pi=x["m_pi"] * n, rho=base.rho * n)


def _layout(fda: FDAParams | None) -> str:
    """The yaw damper of a design: the FDA in the damper's place, or the conventional car."""
    return "conventional" if fda is None else "fda"


def design_params(cfg: YawOptConfig, fda: FDAParams | None, conicity: float,
                  amplitude: float | None = None) -> ModelParams:
    """The car in 3-D with ``fda`` in the yaw damper's place (None: the conventional car).

    Parameters
    ----------
    cfg : YawOptConfig
        The study's settings (its ``params``).
    fda : FDAParams or None
        The yaw FDA; None: the conventional car.
    conicity : float
        The equivalent conicity [-].
    amplitude : float or None
        Stroke amplitude of the loss's linearization [m]; None: the stated
        ``lateral.fda_linear_amplitude``.
    """
    p = with_yaw_damper(cfg.params, _layout(fda), fda)
    lt = p.lateral if amplitude is None else p.lateral.replace(fda_linear_amplitude=amplitude)
    return p.replace(lateral=lt, wheelrail=p.wheelrail.replace(conicity=conicity))


def critical_speed_kmh(veh, grid=SPEED_GRID_KMH, iters: int = 6) -> float:
    """The lowest speed of the grid's first unstable interval, bisected ``iters`` times
    [km/h]; the grid's top when stable on it, its bottom when unstable there.

    Parameters
    ----------
    veh : Vehicle
        The car in 3-D (``ngt_fullcar.vehicle.describe``).
    grid : sequence of float
        The coarse speed grid [km/h], increasing.
    iters : int
        Bisection steps in the first unstable interval.
    """
    prev = None
    for v in grid:
        if max_real_part(veh, v / KMH) >= 0:
            if prev is None:
                return float(grid[0])
            lo, hi = prev, v
            for _ in range(iters):
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if max_real_part(veh, mid / KMH) >= 0 else (mid, hi)
            return float(0.5 * (lo + hi))
        prev = v
    return float(grid[-1])


def _ride(cfg: YawOptConfig, fda: FDAParams | None, speed_kmh: float) -> dict:
    """Linear lateral ride at ``speed_kmh`` (conicity 0.2, the stated amplitude): the
    centre floor's lateral rms and the yaw FDAs' stroke and plunger-force sigmas."""
    p = design_params(cfg, fda, 0.2)
    v = speed_kmh / KMH
    sysm = L.assemble(describe(p.replace(run=p.run.replace(speed=v))), speed=v)
    tags = [k.removeprefix("fda_rel_") for k in sysm.outputs if k.startswith("fda_rel_yaw")]
    outs = {"floor_centre_y_body": "displacement",
            **{f"fda_rel_{t}": "displacement" for t in tags},
            **{f"fda_force_{t}": "displacement" for t in tags}}
    tr = p.track
    var = L.band_variances(sysm, outs, {"lateral": lambda Om: erri_psd(tr.psd_lateral, Om)}, v,
                           tr.lambda_min, tr.lambda_max, cfg.n_freq)["lateral"]
    rms = dict(zip(outs, np.sqrt(var)))
    return {"acc_y": float(rms["floor_centre_y_body"]),
            "stroke": max((float(rms[f"fda_rel_{t}"]) for t in tags), default=0.0),
            "force": max((float(rms[f"fda_force_{t}"]) for t in tags), default=0.0)}


def curving_force(p: ModelParams, fda: FDAParams | None) -> float:
    """The yaw damper's force in the curve transition of ``CURVE`` [N] (module docstring)."""
    R, Lt, v_kmh = CURVE
    lt, v = p.lateral, v_kmh / KMH
    rate = lt.yaw_damper_semi_width * p.vehicle.bogie_semi_distance * v / (R * Lt)
    if fda is None:
        return lt.c_yd * rate
    return float(fda.C_q * rate ** 2)


def baselines(cfg: YawOptConfig) -> dict:
    """The conventional car: its ride, curving force and critical speeds."""
    p = design_params(cfg, None, 0.2)
    return {"ride": _ride(cfg, None, 400.0), "curving_N": curving_force(p, None),
            "critical_speed_kmh": {lam: critical_speed_kmh(describe(design_params(cfg, None, lam)))
                                   for lam in SEARCH_CONICITIES}}


def evaluate_design(x: dict, cfg: YawOptConfig, base: dict) -> dict:
    """Objectives, constraints and the linear numbers of one design.

    Parameters
    ----------
    x : dict
        The design: variable name -> value (the names of ``DEFAULT_BOUNDS``).
    cfg : YawOptConfig
        The study's settings and constraints.
    base : dict
        The conventional car (``baselines``).
    """
    fda = design_fda(x)
    crit = {lam: critical_speed_kmh(describe(design_params(cfg, fda, lam, cfg.robust_amplitude)))
            for lam in SEARCH_CONICITIES}
    worst = min(crit.values())
    ride400, ride440 = _ride(cfg, fda, 400.0), _ride(cfg, fda, 440.0)
    n = int(round(x.get("n_per_side", 1)))
    comfort = ride400["acc_y"] / base["ride"]["acc_y"]
    curving = curving_force(cfg.params, fda) / base["curving_N"]
    stroke3 = cfg.stroke_sigmas * ride440["stroke"]
    force3 = cfg.stroke_sigmas * ride440["force"] / n
    g = [V_REQUIRED_KMH - worst, stroke3 - x["stroke"] / 2, force3 - cfg.force_max_N]
    return {"objectives": [-worst, comfort, curving], "constraints": g,
            "critical_speed_kmh": {f"{k:g}": v for k, v in crit.items()},
            "comfort_ratio": comfort, "curving_ratio": curving,
            "stroke_3sigma_m": stroke3, "plunger_force_3sigma_N": force3,
            "satisfies_constraints": bool(all(gi <= 0 for gi in g))}


class YawProblem(ElementwiseProblem):
    """pymoo problem: design vector -> objectives (minimized), constraints (<= 0)."""

    def __init__(self, cfg: YawOptConfig, base: dict, **kw):
        self.cfg, self.base, self.names = cfg, base, cfg.names
        xl = np.array([cfg.bounds[n][0] for n in self.names], float)
        xu = np.array([cfg.bounds[n][1] for n in self.names], float)
        super().__init__(n_var=len(self.names), n_obj=len(OBJECTIVES), n_ieq_constr=3,
                         xl=xl, xu=xu, **kw)

    def _evaluate(self, xv, out, *args, **kwargs):
        e = evaluate_design(dict(zip(self.names, map(float, xv))), self.cfg, self.base)
        out["F"], out["G"] = e["objectives"], e["constraints"]


def _make_problem(cfg, base, runner=None):
    return YawProblem(cfg, base, elementwise_runner=runner) if runner is not None \
        else YawProblem(cfg, base)


def fingerprint(cfg: YawOptConfig) -> str:
    """What a checkpoint must match (everything but n_gen and the verification)."""
    key = repr((sorted((k, tuple(v)) for k, v in cfg.bounds.items()), cfg.robust_amplitude,
                cfg.force_max_N, cfg.stroke_sigmas, cfg.pop_size, cfg.seed, cfg.n_freq,
                cfg.params.to_dict(), code_version(), file_digest(__file__)))
    return hashlib.sha256(key.encode()).hexdigest()


def checkpoint_path(runner: Runner) -> Path:
    """Where the search keeps its checkpoint: beside the run cache."""
    return Path(runner.cache.root) / "yaw_optimize" / "checkpoint.pkl"


def _verify_specs(cfg: YawOptConfig, fda: FDAParams | None) -> list[tuple]:
    out = []
    for v in (400.0, 440.0):
        for k in range(cfg.verify_seeds):
            p = on_real_profiles(design_params(cfg, fda, 0.2), "test-track-3", v,
                                 cfg.params.run.seed + k, cfg.verify_duration_s)
            out.append((v, RunSpec(p, "baseline", "native" if p.has_fda else "none")))
    return out


def compute(cfg: YawOptConfig, runner: Runner, checkpoint: Path | None = None,
            progress: bool = True) -> Result:
    """Search, then verify the chosen designs and the presets in the time domain.

    Parameters
    ----------
    cfg : YawOptConfig
        The search and its verification.
    runner : Runner
        Runs the time-domain verification; its jobs and scheduler run the search.
    checkpoint : Path, optional
        The search's checkpoint file (see ``optimization.search``); None: none.
    progress : bool
        Show the search's progress bar.
    """
    base = baselines(cfg)
    found = search(cfg, base, runner.jobs, getattr(runner, "scheduler", None), checkpoint,
                   progress, make_problem=_make_problem, stamp=fingerprint(cfg))
    X, F = found["X"], found["F"]
    pareto = []
    for xv, fv in zip(X, F):
        x = dict(zip(cfg.names, map(float, xv)))
        pareto.append({**evaluate_design(x, cfg, base), "x": x,
                       "objectives": dict(zip(OBJECTIVES, map(float, fv)))})
    chosen = spread(F, cfg.n_verify) if len(F) else []
    designs = [{"label": f"pareto{i}", "x": pareto[i]["x"], "fda": design_fda(pareto[i]["x"])}
               for i in chosen]
    designs.append({"label": "yaw-matched (preset)", "x": None,
                    "fda": YAW_FDA_PRESETS["yaw-matched"]})
    designs.append({"label": "conventional", "x": None, "fda": None})
    labels, specs = [], []
    for d in designs:
        for v, s in _verify_specs(cfg, d["fda"]):
            labels.append((d["label"], v))
            specs.append(s)
    runs = runner.run(specs, [False] * len(specs))
    out = []
    for d in designs:
        fda = d["fda"]
        sums = {v: [r.summary for lab, r in zip(labels, runs) if lab == (d["label"], v)]
                for v in (400.0, 440.0)}
        crit = []
        for lam in cfg.verify_conicities:
            lin = critical_speed_kmh(describe(design_params(cfg, fda, lam, cfg.robust_amplitude)))
            nc = NonlinearConfig(profile="conical", creep="polach", conicity=lam,
                                 v_start_kmh=600.0, v_end_kmh=100.0, decel_kmh_s=cfg.decel_kmh_s,
                                 overrides=yaw_tables(_layout(fda), fda))
            rd = run_down(nc)["critical_speed_kmh"]
            td = 600.0 if rd is None else rd       # None: no limit cycle from the top down
            crit.append({"conicity": lam, "linear": lin, "time_domain": rd,
                         "flag": abs(td - lin) > 0.02 * lin})
        comfort = {}
        for v, ss in sums.items():
            for q, get in (("wz_lateral_centre", lambda s: s["wz_lateral"]["centre"]),
                           ("n_mv_centre", lambda s: s["n_mv"]["centre"]),
                           ("rms_acc_y_dyn_centre_m_s2",
                            lambda s: s["rms_acc_y_dyn_m_s2"]["centre"])):
                m, ci, _ = mean_ci95([get(s) for s in ss])
                comfort.setdefault(f"{v:g} km/h", {})[q] = {"mean": m, "ci95": ci,
                                                            "n_seeds": len(ss)}
            comfort[f"{v:g} km/h"]["hunting_runs"] = sum(1 for s in ss if s["hunting"]["detected"])
            if fda is not None and all("yaw_fda" in s for s in ss):
                n = 1 if d["x"] is None else int(round(d["x"]["n_per_side"]))
                comfort[f"{v:g} km/h"]["yaw_fda_max_stroke_mm"] = max(
                    1e3 * s["yaw_fda"]["max_s_rel_m"] for s in ss)
                comfort[f"{v:g} km/h"]["yaw_fda_max_force_per_fda_kN"] = max(
                    1e-3 * s["yaw_fda"]["max_plunger_force_N"] / n for s in ss)
        ev = evaluate_design(d["x"], cfg, base) if d["x"] is not None else None
        out.append({"label": d["label"], "fda": None if fda is None else fda.to_dict(),
                    "n_per_side": None if d["x"] is None else int(round(d["x"]["n_per_side"])),
                    "inertance_kg": None if fda is None else fda.inerter_constant,
                    "linear": ev, "critical_speed_kmh": crit, "comfort": comfort,
                    "flag_linear_vs_time_domain": [c["conicity"] for c in crit if c["flag"]]})
    data = {"designs": out, "pareto": pareto, "objectives": list(OBJECTIVES),
            "variables": cfg.names, "baseline": {"ride": base["ride"], "curving_N":
                                                  base["curving_N"],
                                                  "critical_speed_kmh": {
                                                      f"{k:g}": v for k, v in
                                                      base["critical_speed_kmh"].items()}},
            "search": {"n_evals": found["n_evals"], "n_gen": found["n_gen"],
                       "pop_size": cfg.pop_size, "algorithm": "NSGA-II (pymoo)",
                       "feasible_found": found.get("feasible", True)}}
    meta = {"command": cfg.command, "bounds": {k: list(v) for k, v in cfg.bounds.items()},
            "robust_amplitude_m": cfg.robust_amplitude, "force_max_N": cfg.force_max_N,
            "stroke_sigmas": cfg.stroke_sigmas, "verify_seeds": cfg.verify_seeds,
            "duration_s": cfg.verify_duration_s, "decel_kmh_s": cfg.decel_kmh_s,
            "search_conicities": list(SEARCH_CONICITIES),
            "verify_conicities": list(cfg.verify_conicities), "software": software_versions()}
    return Result("yaw_optimization", data, meta)


def quick_config(**kw) -> YawOptConfig:
    """The ``--quick`` settings: a small search, one design verified with one short run."""
    return YawOptConfig(pop_size=6, n_gen=2, n_freq=120, n_verify=1, verify_seeds=1,
                        verify_duration_s=20.0, decel_kmh_s=40.0, verify_conicities=(0.4,),
                        **kw)

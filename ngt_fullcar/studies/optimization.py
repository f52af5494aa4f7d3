"""Robust multi-objective design of the FDA (the study's section 6.3 next step).

Search: pymoo's NSGA-II on the quasi-linear full car
(``ngt_fullcar.linear.fullcar_quasi_linear``, statistical linearization of the
quadratic loss, Gaussian law), each design evaluated in every scenario of
``DEFAULT_SCENARIOS`` (wavelength band x speed [x car body]). The objectives,
all minimized, are robust ratios to the conventional car in the same scenario:

* ``centre``: the centre floor rms acceleration;
* ``worst_position``: the worst of front, centre and rear;
* ``wheel_force``: the dynamic wheel-force rms (quadratic mean of the eight wheels);

reduced over the scenarios by their worst case (``robust="worst"``) or by mean + k sd.
Constraints: the stroke (``stroke_sigmas`` x sigma of z_pi - z_c) fits in S/2, and
the plunger force (the same multiple of the sigma of k_pi (z_pi - z_b)) stays below
``plunger_force_max_N``.

Verification: designs spread along the Pareto front, the best robust design and
the five Table 5.1 designs run in the nonlinear Exudyn time domain, ``verify_seeds``
seeds per scenario with common random numbers; reductions get 95 % Student-t
intervals and are compared with the quasi-linear ones (flagged beyond 2 points).

``n_per_point = 2`` (two FDAs side by side at a point, Table 2.2's "x2") is exactly
one FDA with twice rho, m_pi and k_pi: the two move together, so their mass matrix,
loss and spring add.
"""

from __future__ import annotations

import math
import pickle
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pymoo.core.problem import ElementwiseProblem

from .. import linear as L
from .. import reference
from ..constants import FDA_CASES, KMH, POSITIONS, SECONDARY_POINTS
from ..errors import ParameterError
from ..fda import ALPHA_MAX, FDAParams, preset
from ..io import atomic_write_bytes
from ..parameters import CarbodyParams, ModelParams
from ..paramtools import read_toml
from ..runner import Runner, dask_client
from ..simulate import software_versions
from ..spec import RunSpec, code_version, file_digest
from ..stats import mean_ci95, reduction
from ..track import erri_psd
from .base import Result

#: design variables and their default bounds [SI]. R <= 0.075 m: the FDA's largest
#: lateral dimension 0.15 m (section 2.2); S <= 0.73 m: the longest stroke of Table 5.1;
#: alpha from 10 (the design iteration's start, section 4.3.2) to 200; k_pi spans the
#: Table 5.1 values (21-400 kN/m) with margin; m_pi 0.1-2 kg, a plunger of steel or
#: aluminium at these radii [A]
DEFAULT_BOUNDS = {"alpha": (10.0, 200.0), "R": (0.03, 0.075), "stroke": (0.2, 0.73),
                  "beta": (0.2, 2.0), "k_pi": (5e3, 6e5), "m_pi": (0.1, 2.0)}
#: optional variables: FDAs per point (1 or 2, rounded), the secondary damping [N s/m]
OPTIONAL_BOUNDS = {"n_per_point": (1, 2), "c_secondary": (5e3, 3e4)}
#: Table 2.2's FDA-L: the alternative space of the long device (R <= 0.05 m, S <= 1.0 m)
FDA_L_BOUNDS = {"R": (0.03, 0.05), "stroke": (0.2, 1.0)}
#: plunger force limit [N]; [A] 25 kN, the rated force of a vertical secondary
#: damper of a high-speed bogie (hydraulic dampers of this class are rated 10-30 kN)
PLUNGER_FORCE_MAX_N = 25e3


@dataclass(frozen=True)
class Scenario:
    """One operating condition: wavelength band, speed, car body."""

    name: str
    lambda_min_m: float
    lambda_max_m: float
    speed_kmh: float
    carbody: str = "rigid"

    def to_dict(self) -> dict:
        return {"name": self.name, "lambda_min_m": self.lambda_min_m,
                "lambda_max_m": self.lambda_max_m, "speed_kmh": self.speed_kmh,
                "carbody": self.carbody}


def make_scenarios(bands=((3.0, 25.0), (3.0, 70.0), (3.0, 150.0)), speeds=(400.0, 440.0),
                   carbodies=("rigid",)) -> tuple[Scenario, ...]:
    """Every band x speed x car body; a car body is "rigid" or "flexible-<f>Hz".

    Parameters
    ----------
    bands : sequence of (float, float)
        Wavelength bands (lambda_min, lambda_max) [m].
    speeds : sequence of float
        Speeds [km/h].
    carbodies : sequence of str
        Car bodies: "rigid" or "flexible-<f>Hz" (first bending at f [Hz]).
    """
    out = []
    for cb in carbodies:
        for v in speeds:
            for lo, hi in bands:
                out.append(Scenario(f"{lo:g}-{hi:g}m@{v:g}" + ("" if cb == "rigid" else f"/{cb}"),
                                    lo, hi, v, cb))
    return tuple(out)


#: the robust set: the three bands at 400 and 440 km/h with the rigid car body, and the
#: flexible car body with its first bending at 8, 10 and 12 Hz in the long band at
#: 440 km/h (the FDA's band; the time-domain verification of every scenario with 10
#: seeds must fit the 1-hour budget on 2 cores, which limits the set to nine)
DEFAULT_SCENARIOS = (make_scenarios()
                     + make_scenarios(((3.0, 150.0),), (440.0,),
                                      ("flexible-8Hz", "flexible-10Hz", "flexible-12Hz")))
OBJECTIVES = ("centre", "worst_position", "wheel_force")
#: the time-domain quantity compared with the quasi-linear model: the rms of the floor
#: acceleration without the quasi-static response to the design geometry
TD_METRIC = "rms_acc_z_dyn_m_s2"


@dataclass(frozen=True)
class OptimizationConfig:
    """Everything the optimization and its verification use (validated at once).

    Parameters
    ----------
    bounds : dict name -> (low, high)
        Design variables of ``DEFAULT_BOUNDS`` (all of them) and any of
        ``OPTIONAL_BOUNDS``.
    scenarios : tuple of Scenario
    robust : "worst" or "mean_k_sd"; k : the k of mean + k sd
    stroke_sigmas : multiple of sigma in the stroke and force constraints (3)
    plunger_force_max_N : plunger force limit [N]
    pop_size, n_gen, seed : NSGA-II settings
    n_freq : frequency points of the quasi-linear model
    n_verify : designs verified along the front (plus the best robust one)
    verify_seeds : seeds per scenario in the time domain
    verify_duration_s : simulated time of each time-domain run [s]; 100 s as the study's
        Table 5.2 runs (Test Track 3 at 440 km/h takes 100 s). Shorter runs cover only
        the start of Test Track 3, whose design geometry moves the nonlinear FDA: 60 s
        runs gave reductions about 1 point smaller in 3-25 m (docs/optimization.md)
    params : ModelParams of the time-domain runs (band and speed per scenario; the
        duration is verify_duration_s)
    """

    bounds: dict = field(default_factory=lambda: dict(DEFAULT_BOUNDS))
    scenarios: tuple = DEFAULT_SCENARIOS
    robust: str = "worst"
    k: float = 1.0
    stroke_sigmas: float = 3.0
    plunger_force_max_N: float = PLUNGER_FORCE_MAX_N
    pop_size: int = 32
    n_gen: int = 20
    seed: int = 1
    n_freq: int = 200
    n_verify: int = 8
    verify_seeds: int = 10
    verify_duration_s: float = 100.0
    params: ModelParams = field(default_factory=ModelParams)
    command: str = "ngt-fullcar optimize"

    def __post_init__(self):
        check_bounds(self.bounds)
        if self.robust not in ("worst", "mean_k_sd"):
            raise ParameterError(f"robust = {self.robust!r} is not allowed: must be 'worst' or "
                                 "'mean_k_sd'")
        for name, v, lo in (("k", self.k, 0.0), ("stroke_sigmas", self.stroke_sigmas, 0.5),
                            ("plunger_force_max_N", self.plunger_force_max_N, 1.0)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= lo):
                raise ParameterError(f"{name} = {v!r} is not allowed: must be a number >= {lo:g}")
        # [A] upper bounds far above any useful search (a 1000 x 1000 search is 1e6
        # evaluations, days on 2 cores), so that no size reaches the memory unbounded
        for name, v, lo, hi in (("pop_size", self.pop_size, 4, 1000),
                                ("n_gen", self.n_gen, 1, 1000),
                                ("seed", self.seed, 0, 2 ** 32 - 1),
                                ("n_freq", self.n_freq, 50, 100_000),
                                ("n_verify", self.n_verify, 1, 1000),
                                ("verify_seeds", self.verify_seeds, 2, 100)):
            if not isinstance(v, int) or isinstance(v, bool) or not lo <= v <= hi:
                raise ParameterError(f"{name} = {v!r} is not allowed: must be an integer in "
                                     f"[{lo}, {hi}]")
        v = self.verify_duration_s
        if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                and 10.0 <= v <= 1000.0):
            raise ParameterError(f"verify_duration_s = {v!r} is not allowed: must be a number "
                                 "in [10, 1000] s (the evaluated last 90 % of a run must hold "
                                 "comfort blocks of 5 s)")
        if not self.scenarios:
            raise ParameterError("scenarios must not be empty")
        for s in self.scenarios:
            if not (0 < s.lambda_min_m < s.lambda_max_m and 0 < s.speed_kmh <= 600):
                raise ParameterError(f"scenario {s.name!r} is not allowed: needs 0 < lambda_min < "
                                     "lambda_max and 0 < speed <= 600 km/h")
            carbody_of(s)        # a bad car body is one line here
        # an infeasible constraint set: even the smallest stroke must leave room
        if self.bounds["stroke"][1] / 2 <= 0.005:
            raise ParameterError(f"bounds.stroke = {self.bounds['stroke']} is not allowed: the "
                                 "stroke constraint cannot hold below S = 10 mm")

    @property
    def names(self) -> list[str]:
        return list(self.bounds)


def check_bound_table(bounds, known, required=None) -> None:
    """One line naming the variable of a bounds table that is unknown, malformed,
    inverted or missing (the check every search's bounds share).

    Parameters
    ----------
    bounds : object
        The table as given: variable name -> [low, high].
    known : iterable of str
        The variables allowed.
    required : iterable of str, optional
        The variables that must be given (default: ``known``).
    """
    known = list(known)
    if not isinstance(bounds, dict):
        raise ParameterError("bounds must be a table name = [low, high]")
    for name, b in bounds.items():
        if name not in known:
            raise ParameterError(f"bounds.{name} is not allowed: unknown variable (known: "
                                 f"{', '.join(known)})")
        if (not isinstance(b, (list, tuple)) or len(b) != 2
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                           and math.isfinite(x) for x in b)):
            raise ParameterError(f"bounds.{name} = {b!r} is not allowed: must be [low, high] numbers")
        lo, hi = b
        if not lo < hi:
            raise ParameterError(f"bounds.{name} = [{lo:g}, {hi:g}] is not allowed: low must be "
                                 "below high (an inverted or empty range)")
    need = known if required is None else list(required)
    for name in need:
        if name not in bounds:
            raise ParameterError(f"bounds.{name} is missing: every one of "
                                 f"{', '.join(need)} needs a range")


def check_bounds(bounds: dict) -> None:
    """One line naming the variable for unknown, inverted, empty or non-physical bounds."""
    check_bound_table(bounds, {**DEFAULT_BOUNDS, **OPTIONAL_BOUNDS}, DEFAULT_BOUNDS)
    phys = {"alpha": (1.0, "> 1"), "R": (0.0, "> 0"), "stroke": (0.0, "> 0"),
            "beta": (0.0, "> 0"), "k_pi": (0.0, "> 0"), "m_pi": (0.0, "> 0"),
            "c_secondary": (0.0, "> 0")}
    for name, (lim, text) in phys.items():
        if name in bounds and not bounds[name][0] > lim:
            raise ParameterError(f"bounds.{name} = {list(bounds[name])} is not allowed: must be "
                                 f"{text} (non-physical)")
    if bounds["alpha"][1] > ALPHA_MAX:
        raise ParameterError(f"bounds.alpha = {list(bounds['alpha'])} is not allowed: must be "
                             f"<= {ALPHA_MAX:g} (see FDAParams.alpha)")
    if "n_per_point" in bounds and not (bounds["n_per_point"][0] >= 1 and bounds["n_per_point"][1] <= 2):
        raise ParameterError(f"bounds.n_per_point = {list(bounds['n_per_point'])} is not allowed: "
                             "must lie in [1, 2] (one or two FDAs per point)")
    if bounds["R"][1] > reference.MAX_LATERAL_DIMENSION / 2 * 1.5:
        raise ParameterError(f"bounds.R = {list(bounds['R'])} is not allowed: R above "
                             f"{reference.MAX_LATERAL_DIMENSION * 0.75:g} m cannot fit the running "
                             "gear (section 2.2: 0.15 m largest lateral dimension)")


def config_from_toml(path, **overrides) -> OptimizationConfig:
    """An ``OptimizationConfig`` from a TOML file: ``[bounds]``, ``[constraints]``,
    ``[robust]``, ``[search]`` tables (every key optional)."""
    data = read_toml(path)
    allowed = {"bounds", "constraints", "robust", "search"}
    for key in data:
        if key not in allowed:
            raise ParameterError(f"unknown table [{key}] (known: {', '.join(sorted(allowed))})")
    kw = dict(overrides)
    if "bounds" in data:
        b = dict(DEFAULT_BOUNDS)
        for name, v in data["bounds"].items():
            b[name] = tuple(v) if isinstance(v, list) else v
        kw["bounds"] = b
    for table, keys in (("constraints", ("stroke_sigmas", "plunger_force_max_N")),
                        ("robust", ("robust", "k")),
                        ("search", ("pop_size", "n_gen", "seed", "n_freq", "n_verify",
                                    "verify_seeds", "verify_duration_s"))):
        for name, v in data.get(table, {}).items():
            if name not in keys:
                raise ParameterError(f"unknown parameter {table}.{name!r} (known: {', '.join(keys)})")
            kw[name] = v
    return OptimizationConfig(**kw)


# --------------------------------------------------------------------------
# the fast model
# --------------------------------------------------------------------------

def design_fda(x: dict) -> tuple[FDAParams, int]:
    """FDAParams of one FDA per point standing for ``n_per_point`` identical ones."""
    n = int(round(x.get("n_per_point", 1)))
    f = FDAParams(alpha=x["alpha"], R=x["R"], stroke=x["stroke"], beta=x["beta"],
                  k_pi=x["k_pi"] * n, m_pi=x["m_pi"] * n, rho=reference.RHO * n)
    return f, n


def carbody_of(s: Scenario) -> CarbodyParams:
    """The car body of a scenario: "rigid" or "flexible-<f>Hz" (first bending at f)."""
    if s.carbody == "rigid":
        return CarbodyParams()
    if s.carbody.startswith("flexible-") and s.carbody.endswith("Hz"):
        try:
            f = float(s.carbody[len("flexible-"):-2])
        except ValueError:
            f = None
        if f is not None:
            return CarbodyParams(model="flexible", bending_hz=f)
    raise ParameterError(f"scenario {s.name!r}: carbody {s.carbody!r} is not allowed: must be "
                         "'rigid' or 'flexible-<f>Hz'")


def _psds(params: ModelParams):
    tr = params.track
    return (lambda Om: erri_psd(tr.psd_vertical, Om)), (lambda Om: erri_psd(tr.psd_crosslevel, Om))


_CONTACTS = [f"contact_force_{s}{i}" for i in range(1, 5) for s in "LR"]


def scenario_response(vehicle, fda: FDAParams | None, s: Scenario, params: ModelParams,
                      n: int) -> dict:
    """Quasi-linear rms at the three floor points, of the wheel forces, stroke and
    plunger-spring deflection in one scenario (the conventional car for ``fda=None``).

    Parameters
    ----------
    vehicle : VehicleParams
        The vehicle's parameters.
    fda : FDAParams or None
        The FDA at every secondary point; None: the conventional car.
    s : Scenario
        The wavelength band, speed and car body.
    params : ModelParams
        The track spectra, track model and contact.
    n : int
        Frequency points of the quasi-linear model.
    """
    pv, pc = _psds(params)
    sp = s.speed_kmh / KMH
    cb = carbody_of(s)
    H = None
    if fda is None:
        sysm = L.full_car(vehicle, params.track_model, params.contact, carbody=cb)
        stroke = 0.0
    else:
        q = L.fullcar_quasi_linear(vehicle, fda, pv, pc, sp, s.lambda_min_m, s.lambda_max_m,
                                   law="gaussian", n=n, track=params.track_model,
                                   contact=params.contact, rtol=1e-4, carbody=cb,
                                   solver="low-rank")
        sysm, H = q["system"], q["frequency_response"]
        stroke = q["sigma_rel"]
        # plunger spring deflection z_pi - z_b = (z_pi - z_c) + (z_c - z_b)
        for tag in SECONDARY_POINTS:
            a, b = sysm.outputs[f"fda_rel_{tag}"], sysm.outputs[f"secondary_{tag}"]
            sysm.outputs[f"plunger_{tag}"] = L.Output(a.q + b.q, a.u + b.u)
    plungers = [f"plunger_{t}" for t in SECONDARY_POINTS] if fda is not None else []
    outputs = {**{f"floor_{p}": "acceleration" for p in POSITIONS},
               **{c: "displacement" for c in _CONTACTS + plungers}}
    # one frequency response for every output (the quasi-linear fixed point's, when
    # there is an FDA: the same system on the same grid)
    var = L.band_variances(sysm, outputs, {"vertical": pv, "crosslevel": pc}, sp,
                           s.lambda_min_m, s.lambda_max_m, n, H=H)
    rms = dict(zip(outputs, np.sqrt(var["vertical"] + var["crosslevel"])))
    spring = math.sqrt(np.mean([rms[k] ** 2 for k in plungers])) if plungers else 0.0
    return {"floor": {p: float(rms[f"floor_{p}"]) for p in POSITIONS},
            "wheel_force": math.sqrt(np.mean([rms[c] ** 2 for c in _CONTACTS])),
            "sigma_stroke_m": stroke, "sigma_spring_m": spring}


def _vehicle(params: ModelParams, x: dict):
    v = params.vehicle
    return v.replace(c_secondary=x["c_secondary"]) if "c_secondary" in x else v


def evaluate_design(x: dict, cfg: OptimizationConfig, baselines: dict) -> dict:
    """Objectives, constraint values and the per-scenario quasi-linear reductions.

    Parameters
    ----------
    x : dict
        The design: variable name -> value (the names of ``cfg.bounds``).
    cfg : OptimizationConfig
        The scenarios, robust measure and constraints.
    baselines : dict
        The conventional car per scenario name (``baselines``).
    """
    fda, n_pp = design_fda(x)
    veh = _vehicle(cfg.params, x)
    ratios = {o: [] for o in OBJECTIVES}
    red, stroke, force = {}, 0.0, 0.0
    for s in cfg.scenarios:
        r = scenario_response(veh, fda, s, cfg.params, cfg.n_freq)
        b = baselines[s.name]
        rc = r["floor"]["centre"] / b["floor"]["centre"]
        ratios["centre"].append(rc)
        ratios["worst_position"].append(max(r["floor"][p] / b["floor"][p] for p in POSITIONS))
        ratios["wheel_force"].append(r["wheel_force"] / b["wheel_force"])
        red[s.name] = 100 * (1 - rc)
        stroke = max(stroke, r["sigma_stroke_m"])
        force = max(force, fda.k_pi / n_pp * r["sigma_spring_m"])
    if cfg.robust == "worst":
        obj = [max(ratios[o]) for o in OBJECTIVES]
    else:
        obj = [float(np.mean(ratios[o]) + cfg.k * np.std(ratios[o])) for o in OBJECTIVES]
    g_stroke = cfg.stroke_sigmas * stroke - x["stroke"] / 2
    g_force = cfg.stroke_sigmas * force - cfg.plunger_force_max_N
    return {"objectives": obj, "constraints": [g_stroke, g_force], "quasi_linear": red,
            "stroke_3sigma_m": cfg.stroke_sigmas * stroke,
            "plunger_force_3sigma_N": cfg.stroke_sigmas * force,
            "satisfies_constraints": bool(g_stroke <= 0 and g_force <= 0)}


def baselines(cfg: OptimizationConfig) -> dict:
    """The conventional car in every scenario (with c_secondary a variable too: the FDA
    and damper pair is judged against today's car)."""
    veh = cfg.params.vehicle
    out = {}
    for s in cfg.scenarios:
        out[s.name] = scenario_response(veh, None, s, cfg.params, cfg.n_freq)
    return out


class FDAProblem(ElementwiseProblem):
    """pymoo problem: design vector -> robust objectives (minimized), constraints (<= 0)."""

    def __init__(self, cfg: OptimizationConfig, base: dict, **kw):
        self.cfg, self.base, self.names = cfg, base, cfg.names
        xl = np.array([cfg.bounds[n][0] for n in self.names], float)
        xu = np.array([cfg.bounds[n][1] for n in self.names], float)
        super().__init__(n_var=len(self.names), n_obj=len(OBJECTIVES), n_ieq_constr=2,
                         xl=xl, xu=xu, **kw)

    def _evaluate(self, xv, out, *args, **kwargs):
        e = evaluate_design(dict(zip(self.names, map(float, xv))), self.cfg, self.base)
        out["F"] = e["objectives"]
        out["G"] = e["constraints"]


def _make_problem(cfg: OptimizationConfig, base: dict, runner=None):
    return FDAProblem(cfg, base, elementwise_runner=runner) if runner is not None else FDAProblem(cfg, base)


def search(cfg: OptimizationConfig, base: dict, jobs: int = 1, scheduler: str | None = None,
           checkpoint: Path | None = None, progress: bool = True, make_problem=None,
           stamp: str | None = None, sampling=None) -> dict:
    """NSGA-II on the quasi-linear model; resumes from ``checkpoint`` (one per generation).

    Parameters
    ----------
    cfg : OptimizationConfig or any config with ``pop_size``, ``n_gen``, ``seed``, ``names``
    base : dict
        The baselines the problem compares with.
    jobs, scheduler
        Processes of a local pool, or a Dask scheduler's address.
    checkpoint : Path, optional
    progress : bool
    make_problem : callable, optional
        ``make_problem(cfg, base, runner)`` -> a pymoo problem (default this module's).
    stamp : str, optional
        What a checkpoint must match (default ``fingerprint`` of ``cfg``).
    sampling : array (pop_size, n_var), optional
        The first population (default pymoo's random sampling).
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.termination import get_termination

    runner, pool, client = None, None, None
    if scheduler:
        from pymoo.parallelization import DaskParallelization
        client = dask_client(scheduler)
        runner = DaskParallelization(client)
    elif jobs > 1:
        import multiprocessing
        from pymoo.parallelization import StarmapParallelization
        pool = multiprocessing.get_context("spawn").Pool(jobs)
        runner = StarmapParallelization(pool.starmap)
    problem = (make_problem or _make_problem)(cfg, base, runner)
    algo = None
    stamp = stamp or fingerprint(cfg)
    if checkpoint is not None and checkpoint.exists():
        try:
            with open(checkpoint, "rb") as fh:
                saved_stamp, algo = pickle.load(fh)
            if saved_stamp != stamp:      # another study's checkpoint: start afresh
                algo = None
            else:
                algo.problem = problem
                algo.termination = get_termination("n_gen", cfg.n_gen)
        except Exception:  # noqa: BLE001 - a damaged checkpoint: start again
            algo = None
    if algo is None:
        algo = NSGA2(pop_size=cfg.pop_size) if sampling is None else \
            NSGA2(pop_size=cfg.pop_size, sampling=sampling)
        algo.setup(problem, termination=get_termination("n_gen", cfg.n_gen), seed=cfg.seed,
                   verbose=False)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=cfg.n_gen, initial=algo.n_gen - 1 if algo.n_gen else 0,
                   desc="NSGA-II", unit="gen")
    # pymoo's n_gen counts the initial population as generation 1; a fresh termination
    # object does not know the loaded progress, so a finished search must not step again
    done = algo.n_gen is not None and algo.n_gen - 1 >= cfg.n_gen
    try:
        while not done and algo.has_next():
            algo.next()
            if bar is not None:
                bar.update(1)
            if checkpoint is not None:
                prob, algo.problem = algo.problem, None
                try:
                    atomic_write_bytes(checkpoint, pickle.dumps((stamp, algo)))
                finally:
                    algo.problem = prob
    finally:
        if bar is not None:
            bar.close()
        if pool is not None:
            pool.close()
        if client is not None:
            client.close()
    res = algo.result()
    X = np.atleast_2d(res.X) if res.X is not None else np.zeros((0, len(cfg.names)))
    F = np.atleast_2d(res.F) if res.F is not None else np.zeros((0, problem.n_obj))
    feasible = res.X is not None
    if not feasible and algo.opt is not None and len(algo.opt):
        # no design meets the constraints: the least infeasible ones (pymoo's opt)
        X, F = np.atleast_2d(algo.opt.get("X")), np.atleast_2d(algo.opt.get("F"))
    return {"X": X, "F": F, "n_evals": int(algo.evaluator.n_eval), "n_gen": int(algo.n_gen - 1),
            "feasible": feasible}


def checkpoint_path(runner: Runner) -> Path:
    """Where the search keeps its checkpoint: beside the run cache."""
    return Path(runner.cache.root) / "optimize" / "checkpoint.pkl"


def fingerprint(cfg: OptimizationConfig) -> str:
    """What a checkpoint must match to be resumed (everything but n_gen and verification).

    The code of the model and of this module count too: a search interrupted before a
    change of the fast model starts afresh instead of mixing the two models.
    """
    import hashlib
    key = repr((sorted((k, tuple(v)) for k, v in cfg.bounds.items()), cfg.scenarios, cfg.robust,
                cfg.k, cfg.stroke_sigmas, cfg.plunger_force_max_N, cfg.pop_size, cfg.seed,
                cfg.n_freq, cfg.params.to_dict(), code_version(), file_digest(__file__)))
    return hashlib.sha256(key.encode()).hexdigest()


def spread(F: np.ndarray, n: int) -> list[int]:
    """Indices of ``n`` designs spread along the front (by the centre objective)."""
    order = np.argsort(F[:, 0])
    if len(order) <= n:
        return [int(i) for i in order]
    pick = np.unique(np.round(np.linspace(0, len(order) - 1, n)).astype(int))
    return [int(order[i]) for i in pick]


# --------------------------------------------------------------------------
# the study
# --------------------------------------------------------------------------

def scenario_params(params: ModelParams, s: Scenario, seed: int, duration: float) -> ModelParams:
    """The run parameters of scenario ``s`` (band, speed, car body), without an FDA.

    Parameters
    ----------
    params : ModelParams
        Vehicle, track model and solver of every run.
    s : Scenario
        The wavelength band, speed and car body.
    seed : int
        Irregularity seed.
    duration : float
        Simulated time [s].
    """
    p = ModelParams.from_dict({"track": {"lambda_min": s.lambda_min_m, "lambda_max": s.lambda_max_m},
                               "run": {"seed": seed, "speed": s.speed_kmh / KMH,
                                       "duration": duration}},
                              params.replace(fda=None))
    return p.replace(carbody=carbody_of(s))


def _scenario_params(cfg: OptimizationConfig, s: Scenario, seed: int) -> ModelParams:
    return scenario_params(cfg.params, s, seed, cfg.verify_duration_s)


def _fda_entry(fda_like: dict) -> dict:
    keys = ("alpha", "R", "stroke", "beta", "k_pi", "m_pi")
    return {**{k: float(fda_like[k]) for k in keys},
            "n_per_point": int(round(fda_like.get("n_per_point", 1))),
            **({"c_secondary": float(fda_like["c_secondary"])} if "c_secondary" in fda_like else {})}


def compute(cfg: OptimizationConfig, runner: Runner, checkpoint: Path | None = None,
            progress: bool = True) -> Result:
    """Search, then verify in the time domain (cached runs reused).

    Parameters
    ----------
    cfg : OptimizationConfig
        The search and its verification.
    runner : Runner
        Runs the time-domain verification; its jobs and scheduler run the search.
    checkpoint : Path, optional
        The search's checkpoint file (see ``search``); None: none.
    progress : bool
        Show the search's progress bar.
    """
    base = baselines(cfg)
    found = search(cfg, base, runner.jobs, getattr(runner, "scheduler", None), checkpoint, progress)
    X, F = found["X"], found["F"]
    names = cfg.names
    pareto = []
    for xv, fv in zip(X, F):
        x = dict(zip(names, map(float, xv)))
        e = evaluate_design(x, cfg, base)
        pareto.append({**e, "x": x, "objectives": dict(zip(OBJECTIVES, map(float, fv)))})
    chosen = spread(F, cfg.n_verify) if len(F) else []
    feasible = [i for i, p in enumerate(pareto) if p["satisfies_constraints"]]
    best = min(feasible or range(len(pareto)), key=lambda i: pareto[i]["objectives"]["centre"]) \
        if pareto else None
    if best is not None and best not in chosen:
        chosen.append(best)
    designs = [{"label": f"pareto{i}" + (" (best robust)" if i == best else ""),
                "pareto_index": i, "best_robust": i == best, "x": pareto[i]["x"]} for i in chosen]
    table51 = []
    for case in FDA_CASES:
        p = preset(case)
        x = {"alpha": p.alpha, "R": p.R, "stroke": p.stroke, "beta": p.beta, "k_pi": p.k_pi,
             "m_pi": p.m_pi}
        table51.append({"label": case, "x": x})
    # time domain
    seeds = [cfg.params.run.seed + k for k in range(cfg.verify_seeds)]
    labels, specs = [], []
    entries = designs + table51
    for s in cfg.scenarios:
        for seed in seeds:
            p = _scenario_params(cfg, s, seed)
            labels.append((s.name, "baseline", seed))
            specs.append(RunSpec(p, "baseline", "none"))
            for e in entries:
                fda, _ = design_fda(e["x"])
                pv = p.replace(fda=fda, vehicle=_vehicle(p, e["x"]))
                labels.append((s.name, e["label"], seed))
                specs.append(RunSpec(pv, "case5", "native"))
    runs = runner.run(specs)
    by = {lab: r.summary for lab, r in zip(labels, runs)}
    out_designs, out_t51 = [], []
    for e, target in [(d, out_designs) for d in designs] + [(t, out_t51) for t in table51]:
        ev = evaluate_design(e["x"], cfg, base)
        td, flags = {}, []
        for s in cfg.scenarios:
            # the dynamic part (irregularity response; the quasi-static response to the
            # design geometry, which no FDA changes, removed): what the quasi-linear
            # model computes
            reds = [reduction(by[(s.name, "baseline", sd)][TD_METRIC]["centre"],
                              by[(s.name, e["label"], sd)][TD_METRIC]["centre"])
                    for sd in seeds if (s.name, e["label"], sd) in by]
            m, ci, sdv = mean_ci95(reds)
            td[s.name] = {"reduction_mean_pct": m, "reduction_ci95_pct": ci, "n_seeds": len(reds)}
            if abs(m - ev["quasi_linear"][s.name]) > 2.0:
                flags.append(s.name)
        strokes = [by[(s.name, e["label"], sd)]["fda_max_s_rel_m"] for s in cfg.scenarios
                   for sd in seeds if (s.name, e["label"], sd) in by]
        target.append({"label": e["label"], "best_robust": e.get("best_robust", False),
                       "fda": _fda_entry(e["x"]), "objectives": dict(zip(OBJECTIVES, ev["objectives"])),
                       "quasi_linear": ev["quasi_linear"], "time_domain": td,
                       "stroke_3sigma_m": ev["stroke_3sigma_m"],
                       "plunger_force_3sigma_N": ev["plunger_force_3sigma_N"],
                       "satisfies_constraints": ev["satisfies_constraints"],
                       "time_domain_max_stroke_m": max(strokes) if strokes else None,
                       "improves_centre_everywhere": all(v["reduction_mean_pct"] > 0 for v in td.values()),
                       "improves_centre_everywhere_ci": all(
                           v["reduction_mean_pct"] - (v["reduction_ci95_pct"] or 0) > 0 for v in td.values()),
                       "flag_quasi_linear_vs_time_domain": flags})
    data = {"scenarios": [s.to_dict() for s in cfg.scenarios], "designs": out_designs,
            "table51": out_t51, "pareto": pareto,
            "search": {"n_evals": found["n_evals"], "n_gen": found["n_gen"],
                       "pop_size": cfg.pop_size, "algorithm": "NSGA-II (pymoo)"},
            "baselines_quasi_linear": {k: {"floor": v["floor"], "wheel_force": v["wheel_force"]}
                                       for k, v in base.items()},
            "objectives": list(OBJECTIVES), "variables": names}
    meta = {"command": cfg.command, "bounds": {k: list(v) for k, v in cfg.bounds.items()},
            "robust": cfg.robust, "k": cfg.k, "stroke_sigmas": cfg.stroke_sigmas,
            "plunger_force_max_N": cfg.plunger_force_max_N, "verify_seeds": seeds,
            "duration_s": cfg.verify_duration_s, "n_freq": cfg.n_freq,
            "software": software_versions()}
    return Result("optimization", data, meta)


def quick_config(**kw) -> OptimizationConfig:
    """The ``--quick`` settings: two scenarios, a small population, short runs."""
    return OptimizationConfig(scenarios=make_scenarios(((3.0, 25.0), (3.0, 150.0)), (440.0,)),
                              pop_size=12, n_gen=4, n_freq=150, n_verify=2, verify_seeds=2,
                              verify_duration_s=20.0, **kw)

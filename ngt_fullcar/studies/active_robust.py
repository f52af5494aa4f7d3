"""The scheduled active FDA, searched in the time domain against the robust passive one.

The question (docs/active_robust.md): the robust passive FDA of the quasi-linear
optimization (``pareto1``, alpha 11.8) gains 1-2 % in every scenario; the same
geometry at alpha 199 (``pareto0``) gains up to 17 % where the long waves are and
loses up to 90 % where only short waves are. Does an FDA whose alpha follows the
excitation (``controller = "scheduled"``, ``ngt_fullcar.fda.schedule_update``) do at
least as well as ``pareto1`` everywhere and clearly better where the long waves are?

* **Search.** pymoo's NSGA-II over the geometry (R, S, beta, k_pi, m_pi), the
  alpha range (alpha_low, alpha_high) and the controller (window, split frequency,
  threshold). The controller is nonlinear and time-varying, so each candidate is
  judged by Exudyn runs: every scenario of the robust set, ``search_seeds`` seeds of
  ``search_duration_s``, common random numbers (the same seeds for every candidate,
  the conventional car and the reference). Objectives (minimized): minus the worst
  margin over ``pareto1`` across the scenarios, and minus the mean margin in the
  rigid car's full-band scenarios (the "target" ones). Constraint: the largest
  stroke within S/2. The first population holds the reference geometry with its two
  alphas (pareto1's and pareto0's) at a spread of thresholds; the rest is pymoo's
  random sampling.
* **Verification.** The front's designs that lose nowhere in the search (or the
  best compromises, if none), and the two passive references, with
  ``verify_seeds`` seeds of ``verify_duration_s``: reductions with 95 % Student-t
  intervals, and the paired margin over ``pareto1`` (same seeds) with its interval.
* **Oracle.** For the best verified geometry, the best fixed alpha of each scenario
  (a grid at the search's seeds, the winner rerun at the verification seeds): the
  bound an alpha that knew the scenario would reach.
* **Mixed track.** The best design on Test Track 3 with short waves only, then
  the full band (``TrackParams.long_waves_from``): alpha and the running Wz.

Runs go through the ``Runner``: parallel (``--jobs``, ``--scheduler``) and cached,
so an interrupted study recomputes nothing it has (the search also checkpoints each
generation).
"""

from __future__ import annotations

import hashlib
import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from pymoo.core.problem import Problem

from .. import comfort
from ..constants import KMH, SECONDARY_POINTS
from ..errors import ParameterError
from ..fda import SCHEDULE_BOUNDS, FDAParams
from ..io import atomic_write_json, read_json
from ..parameters import ModelParams
from ..runner import Runner
from ..simulate import software_versions
from ..spec import RunSpec, code_version, file_digest
from ..stats import mean_ci95, reduction
from . import optimization as O
from .base import Result

#: the search's variables and default bounds. Geometry as the passive optimization
#: (optimization.DEFAULT_BOUNDS); alpha_low up to 60 and alpha_high from 60: the two
#: regimes; the controller within the FDA's own limits (fda.SCHEDULE_BOUNDS), the
#: threshold [A] 0.06-0.6 (a share below 0.05 or above 0.6 was never seen in the robust
#: set: docs/active_robust.md), the window [A] 1-10 s (car-body periods to a few 100 m)
DEFAULT_BOUNDS = {"alpha_low": (10.0, 60.0), "alpha_high": (60.0, 200.0),
                  "R": O.DEFAULT_BOUNDS["R"], "stroke": O.DEFAULT_BOUNDS["stroke"],
                  "beta": O.DEFAULT_BOUNDS["beta"], "k_pi": O.DEFAULT_BOUNDS["k_pi"],
                  "m_pi": O.DEFAULT_BOUNDS["m_pi"],
                  "sched_split_hz": (0.5, 5.0), "sched_threshold": (0.06, 0.6),
                  "sched_window": (1.0, 10.0)}
GEOMETRY = ("R", "stroke", "beta", "k_pi", "m_pi")
OBJECTIVES = ("worst_margin", "target_margin")
#: [A] the wedge's range (FDAParams.alpha_min/alpha_max defaults): the actuator's limits
WEDGE_RANGE = (10.0, 200.0)
#: fixed alphas of the oracle grid [-]: the wedge's range, about evenly in log alpha
ORACLE_ALPHAS = (10.0, 12.0, 16.0, 25.0, 40.0, 65.0, 100.0, 150.0, 200.0)
#: the committed result of the passive robust optimization (the references)
PASSIVE_RESULT = Path("results/optimization/verified.json")


@dataclass(frozen=True)
class ActiveRobustConfig:
    """Everything the study uses (validated at once).

    Parameters
    ----------
    reference : dict
        The robust passive design (``alpha``, ``R``, ``stroke``, ``beta``, ``k_pi``,
        ``m_pi``): the margins are over it.
    high_alpha : float
        The alpha of the long-wave reference (pareto0's) [-]: the first population's
        alpha_high, and a second passive reference.
    bounds : dict name -> (low, high)
        Every variable of ``DEFAULT_BOUNDS``.
    scenarios : tuple of optimization.Scenario
        The robust set (``optimization.DEFAULT_SCENARIOS``).
    pop_size, n_gen, seed : int
        NSGA-II settings.
    search_seeds : tuple of int
        Irregularity seeds of the search's runs (common random numbers).
    search_duration_s, verify_duration_s : float
        Simulated time of a search run and of a verification run [s].
    verify_seeds : int
        Seeds of each verified design per scenario (from ``params.run.seed``).
    n_verify : int
        Designs of the front verified.
    oracle_alphas : tuple of float
        The oracle's grid of fixed alphas.
    mixed_speed_kmh, mixed_duration_s, mixed_switch_s : float
        The mixed track: speed, run time, and when the long waves come in [s].
    active_mode : {"fmu", "native"}
        How the scheduled FDAs run (the passive ones run native).
    params : ModelParams
        Vehicle, track model and solver of every run.
    command : str
        The command line that made the study.
    """

    reference: dict
    high_alpha: float
    bounds: dict = field(default_factory=lambda: dict(DEFAULT_BOUNDS))
    scenarios: tuple = O.DEFAULT_SCENARIOS
    pop_size: int = 16
    n_gen: int = 6
    seed: int = 1
    search_seeds: tuple = (1,)
    search_duration_s: float = 40.0
    verify_seeds: int = 10
    verify_duration_s: float = 100.0
    n_verify: int = 3
    oracle_alphas: tuple = ORACLE_ALPHAS
    mixed_speed_kmh: float = 400.0
    mixed_duration_s: float = 100.0
    mixed_switch_s: float = 50.0
    #: how the scheduled FDAs run: "fmu" (our FMU, fda_fmu/: 2.4x faster than the
    #: native element with a moving alpha, which rebuilds the mass matrix every step;
    #: measured 0.02 % apart on the centre rms, tests/test_fda_variants.py) or "native"
    active_mode: str = "fmu"
    params: ModelParams = field(default_factory=ModelParams)
    command: str = "ngt-fullcar active-robust"

    def __post_init__(self):
        check_bounds(self.bounds)
        ref = self.reference
        for k in ("alpha", *GEOMETRY):
            if not isinstance(ref.get(k), (int, float)) or isinstance(ref.get(k), bool):
                raise ParameterError(f"reference.{k} is missing or not a number (the passive "
                                     "design the margins are over)")
        FDAParams(**{k: float(ref[k]) for k in ("alpha", *GEOMETRY)}).validate()
        if not (isinstance(self.high_alpha, (int, float)) and 1 < self.high_alpha <= 200):
            raise ParameterError(f"high_alpha = {self.high_alpha!r} is not allowed: must be in "
                                 "(1, 200]")
        for name, v, lo, hi in (("pop_size", self.pop_size, 4, 1000),
                                ("n_gen", self.n_gen, 1, 1000),
                                ("seed", self.seed, 0, 2 ** 32 - 1),
                                ("verify_seeds", self.verify_seeds, 2, 100),
                                ("n_verify", self.n_verify, 1, 100)):
            if not isinstance(v, int) or isinstance(v, bool) or not lo <= v <= hi:
                raise ParameterError(f"{name} = {v!r} is not allowed: must be an integer in "
                                     f"[{lo}, {hi}]")
        if not self.search_seeds or not all(isinstance(s, int) and 0 <= s < 2 ** 32
                                            for s in self.search_seeds):
            raise ParameterError(f"search_seeds = {self.search_seeds!r} is not allowed: must be "
                                 "a non-empty list of integers in [0, 2^32)")
        for name, v in (("search_duration_s", self.search_duration_s),
                        ("verify_duration_s", self.verify_duration_s),
                        ("mixed_duration_s", self.mixed_duration_s)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 10.0 <= v <= 1000.0):
                raise ParameterError(f"{name} = {v!r} is not allowed: must be in [10, 1000] s")
        if not (0 < self.mixed_switch_s < self.mixed_duration_s):
            raise ParameterError(f"mixed_switch_s = {self.mixed_switch_s!r} is not allowed: must "
                                 f"be in (0, mixed_duration_s = {self.mixed_duration_s:g}) s")
        if not self.oracle_alphas or not all(WEDGE_RANGE[0] <= a <= WEDGE_RANGE[1]
                                             for a in self.oracle_alphas):
            raise ParameterError(f"oracle_alphas = {self.oracle_alphas!r} is not allowed: must "
                                 f"lie in the wedge's range {list(WEDGE_RANGE)}")
        if not any(is_target(s) for s in self.scenarios):
            raise ParameterError("scenarios need at least one rigid-car scenario whose band "
                                 "reaches 150 m (the target of the second objective)")
        for s in self.scenarios:
            O.carbody_of(s)
        if self.active_mode not in ("fmu", "native"):
            raise ParameterError(f"active_mode = {self.active_mode!r} is not allowed: must be "
                                 "'fmu' or 'native'")

    @property
    def names(self) -> list[str]:
        return list(self.bounds)


def check_bounds(bounds: dict) -> None:
    """One line naming the variable for unknown, missing, inverted or inconsistent bounds.

    Parameters
    ----------
    bounds : dict
        Variable name -> (low, high).
    """
    O.check_bound_table(bounds, DEFAULT_BOUNDS)
    lo, hi = WEDGE_RANGE
    if not (lo <= bounds["alpha_low"][0] and bounds["alpha_high"][1] <= hi):
        raise ParameterError(f"bounds.alpha_low = {list(bounds['alpha_low'])}, bounds.alpha_high "
                             f"= {list(bounds['alpha_high'])} are not allowed: must lie in the "
                             f"wedge's range [{lo:g}, {hi:g}]")
    if bounds["alpha_low"][1] > bounds["alpha_high"][0]:
        raise ParameterError(f"bounds.alpha_low = {list(bounds['alpha_low'])} is not allowed: "
                             f"its top must not exceed the bottom of bounds.alpha_high = "
                             f"{list(bounds['alpha_high'])} (an inconsistent alpha range)")
    for name, (blo, bhi, unit) in SCHEDULE_BOUNDS.items():
        if name in bounds and not (blo <= bounds[name][0] and bounds[name][1] <= bhi):
            raise ParameterError(f"bounds.{name} = {list(bounds[name])} is not allowed: must lie "
                                 f"in [{blo:g}, {bhi:g}] {unit}")
    half = 0.5 * FDAParams().sched_hysteresis
    if not (bounds["sched_threshold"][0] - half > 0 and bounds["sched_threshold"][1] + half < 1):
        raise ParameterError(f"bounds.sched_threshold = {list(bounds['sched_threshold'])} is not "
                             f"allowed: must lie in ({half:g}, {1 - half:g}) (the hysteresis "
                             "band must fit in (0, 1))")
    O.check_bounds({k: bounds[k] for k in GEOMETRY}
                   | {"alpha": (bounds["alpha_low"][0], bounds["alpha_high"][1])})


def is_target(s) -> bool:
    """A target scenario: the rigid car in a band reaching 150 m (the long waves)."""
    return s.carbody == "rigid" and s.lambda_max_m >= 150.0


def references(path: Path = PASSIVE_RESULT) -> tuple[dict, float]:
    """The robust passive design (best robust) and the largest alpha of its verified front
    at nearly its geometry (pareto0's), from a passive optimization's ``verified.json``.

    Parameters
    ----------
    path : Path
        The file (``results/optimization/verified.json``).
    """
    d = read_json(Path(path), ParameterError, "does not exist: run `ngt-fullcar optimize` first, "
                  "or give --passive FILE")
    designs = d.get("designs") if isinstance(d, dict) else None
    best = next((x for x in designs or () if x.get("best_robust")), None)
    if best is None:
        raise ParameterError(f"--passive {path}: holds no design marked best_robust")
    ref = {k: best["fda"][k] for k in ("alpha", *GEOMETRY)}
    # the long-wave end: the design of the front with the largest alpha whose R and k_pi
    # are within 10 % of the reference's (the same device at another alpha)
    near = [x["fda"]["alpha"] for x in designs
            if abs(x["fda"]["R"] / ref["R"] - 1) < 0.1 and abs(x["fda"]["k_pi"] / ref["k_pi"] - 1) < 0.1]
    return ref, float(max(near))


def design_fda(x: dict) -> FDAParams:
    """The scheduled FDA of the design ``x`` (alpha starts at alpha_low).

    Parameters
    ----------
    x : dict
        Values of every variable of ``DEFAULT_BOUNDS``.
    """
    return FDAParams(alpha=x["alpha_low"], R=x["R"], stroke=x["stroke"], beta=x["beta"],
                     k_pi=x["k_pi"], m_pi=x["m_pi"], rho=FDAParams().rho, variant="active",
                     controller="scheduled", alpha_min=WEDGE_RANGE[0], alpha_max=WEDGE_RANGE[1],
                     alpha_low=x["alpha_low"], alpha_high=x["alpha_high"],
                     sched_split_hz=x["sched_split_hz"], sched_threshold=x["sched_threshold"],
                     sched_window=x["sched_window"])


def passive_fda(ref: dict, alpha: float | None = None) -> FDAParams:
    """The passive FDA of the geometry ``ref`` at ``alpha`` (default its own).

    Parameters
    ----------
    ref : dict
        alpha and the geometry (``GEOMETRY``).
    alpha : float, optional
        Another area ratio.
    """
    return FDAParams(alpha=float(ref["alpha"] if alpha is None else alpha),
                     **{k: float(ref[k]) for k in GEOMETRY})


def _spec(cfg: ActiveRobustConfig, s, seed: int, duration: float, fda: FDAParams | None) -> RunSpec:
    p = O.scenario_params(cfg.params, s, seed, duration)
    if fda is None:
        return RunSpec(p, "baseline", "none")
    mode = cfg.active_mode if fda.variant == "active" else "native"
    return RunSpec(p.replace(fda=fda), "case5", mode)


class Evaluator:
    """Runs designs over the scenarios and seeds, with the conventional car, and counts
    what the runs cost.

    Parameters
    ----------
    cfg : ActiveRobustConfig
    runner : Runner
    seeds : sequence of int
    duration : float
        Simulated time of each run [s].
    """

    def __init__(self, cfg: ActiveRobustConfig, runner: Runner, seeds, duration: float):
        self.cfg, self.runner, self.seeds, self.duration = cfg, runner, list(seeds), float(duration)
        #: distinct runs, wall time of this process, and the runs' own compute time (the
        #: sum of their summaries' wall_time_s: what they cost when computed, also when
        #: they are read back from the cache; the shared conventional car counts once)
        self.n_runs, self.wall_s, self.run_s = 0, 0.0, 0.0
        self._counted: set[str] = set()     # each distinct run counts once

    def reductions(self, fdas: list[FDAParams]) -> list[dict]:
        """Per design: scenario -> list of reductions [%] over the seeds, and the largest
        stroke [m]; the conventional car's runs are shared (and cached).

        Parameters
        ----------
        fdas : list of FDAParams
        """
        cfg = self.cfg
        specs, where = [], []
        for s in cfg.scenarios:
            for sd in self.seeds:
                specs.append(_spec(cfg, s, sd, self.duration, None))
                where.append((None, s.name, sd))
                for i, f in enumerate(fdas):
                    specs.append(_spec(cfg, s, sd, self.duration, f))
                    where.append((i, s.name, sd))
        t0 = time.perf_counter()
        runs = self.runner.run(specs)
        self.wall_s += time.perf_counter() - t0
        for sp, r in zip(specs, runs):
            k = sp.key()
            if k not in self._counted:
                self._counted.add(k)
                self.n_runs += 1
                self.run_s += float(r.summary.get("wall_time_s") or 0.0)
        base = {(n, sd): r.summary[O.TD_METRIC]["centre"]
                for (i, n, sd), r in zip(where, runs) if i is None}
        out = [{"reductions": {s.name: [] for s in cfg.scenarios}, "max_stroke_m": 0.0,
                "alpha_mean": {}, "power_W": 0.0} for _ in fdas]
        for (i, n, sd), r in zip(where, runs):
            if i is None:
                continue
            sm = r.summary
            out[i]["reductions"][n].append(reduction(base[(n, sd)], sm[O.TD_METRIC]["centre"]))
            out[i]["max_stroke_m"] = max(out[i]["max_stroke_m"], sm.get("fda_max_s_rel_m") or 0.0)
            if sm.get("fda_alpha"):
                out[i]["alpha_mean"].setdefault(n, []).append(sm["fda_alpha"]["mean"])
                out[i]["power_W"] = max(out[i]["power_W"],
                                        sm["fda_actuator_power_W"]["mean_positive_per_fda"])
        for o in out:
            o["alpha_mean"] = {k: float(np.mean(v)) for k, v in o["alpha_mean"].items()}
        return out


def margins(red: dict, ref: dict, scenarios) -> tuple[float, float, dict]:
    """Worst margin, mean target margin and per-scenario margins [points] of the mean
    reductions ``red`` over ``ref`` (scenario -> list of reductions, paired by seed).

    Parameters
    ----------
    red, ref : dict
        Scenario name -> reductions [%] over the same seeds.
    scenarios : sequence of optimization.Scenario
    """
    per = {s.name: float(np.mean(np.asarray(red[s.name]) - np.asarray(ref[s.name])))
           for s in scenarios}
    target = [per[s.name] for s in scenarios if is_target(s)]
    return min(per.values()), float(np.mean(target)), per


class ScheduledProblem(Problem):
    """pymoo problem: each population is one batch of Exudyn runs (parallel, cached).

    Minimized: -worst margin and -target margin over the reference; constraint: the
    largest stroke within S/2.
    """

    def __init__(self, cfg: ActiveRobustConfig, ev: Evaluator, ref_red: dict):
        self.cfg, self.ev, self.ref_red, self.names = cfg, ev, ref_red, cfg.names
        self.history: list[dict] = []
        #: called after each batch (the study keeps the history beside the checkpoint)
        self.record = None
        xl = np.array([cfg.bounds[n][0] for n in self.names], float)
        xu = np.array([cfg.bounds[n][1] for n in self.names], float)
        super().__init__(n_var=len(self.names), n_obj=2, n_ieq_constr=1, xl=xl, xu=xu)

    def _evaluate(self, X, out, *args, **kwargs):
        xs = [dict(zip(self.names, map(float, xv))) for xv in np.atleast_2d(X)]
        res = self.ev.reductions([design_fda(x) for x in xs])
        F, G = [], []
        for x, r in zip(xs, res):
            worst, target, per = margins(r["reductions"], self.ref_red, self.cfg.scenarios)
            F.append([-worst, -target])
            G.append([r["max_stroke_m"] - x["stroke"] / 2])
            self.history.append({"x": x, "worst_margin": worst, "target_margin": target,
                                 "margins": per, "max_stroke_m": r["max_stroke_m"],
                                 "alpha_mean": r["alpha_mean"]})
        out["F"], out["G"] = np.array(F), np.array(G)
        if self.record is not None:
            self.record()


def initial_population(cfg: ActiveRobustConfig, n_random_seed: int) -> np.ndarray:
    """The first population: the reference geometry with alpha_low = its alpha and
    alpha_high = ``high_alpha`` at a spread of thresholds and split frequencies, then
    random designs (uniform in the bounds, seeded).

    Parameters
    ----------
    cfg : ActiveRobustConfig
    n_random_seed : int
        Seed of the random part.
    """
    b, names = cfg.bounds, cfg.names
    ref = cfg.reference

    def clip(name, v):
        return float(np.clip(v, *b[name]))

    rows = []
    n_seeded = max(2, cfg.pop_size // 2)
    thresholds = np.linspace(b["sched_threshold"][0], min(0.35, b["sched_threshold"][1]), n_seeded)
    splits = (2.0, 1.0, 3.0)
    for k, thr in enumerate(thresholds):
        x = {"alpha_low": clip("alpha_low", ref["alpha"]),
             "alpha_high": clip("alpha_high", cfg.high_alpha),
             **{g: clip(g, ref[g]) for g in GEOMETRY},
             "sched_split_hz": clip("sched_split_hz", splits[k % len(splits)]),
             "sched_threshold": float(thr),
             "sched_window": clip("sched_window", 3.0)}
        rows.append([x[n] for n in names])
    rng = np.random.default_rng(n_random_seed)
    lo = np.array([b[n][0] for n in names])
    hi = np.array([b[n][1] for n in names])
    while len(rows) < cfg.pop_size:
        rows.append(list(lo + rng.random(len(names)) * (hi - lo)))
    return np.array(rows[:cfg.pop_size])


def fingerprint(cfg: ActiveRobustConfig) -> str:
    """What a checkpoint must match to be resumed (the code of the model and this module too)."""
    key = repr((sorted((k, tuple(v)) for k, v in cfg.bounds.items()), cfg.scenarios,
                sorted(cfg.reference.items()), cfg.high_alpha, cfg.pop_size, cfg.seed,
                cfg.search_seeds, cfg.search_duration_s, cfg.params.to_dict(), code_version(),
                file_digest(__file__)))
    return hashlib.sha256(key.encode()).hexdigest()


def checkpoint_path(runner: Runner) -> Path:
    """Where the search keeps its checkpoint: beside the run cache.

    Parameters
    ----------
    runner : Runner
    """
    return Path(runner.cache.root) / "active_robust" / "checkpoint.pkl"


def _summary_td(reds: dict) -> dict:
    out = {}
    for n, v in reds.items():
        m, ci, _ = mean_ci95(v)
        out[n] = {"reduction_mean_pct": m, "reduction_ci95_pct": ci, "n_seeds": len(v)}
    return out


def _paired(reds: dict, ref: dict) -> dict:
    out = {}
    for n, v in reds.items():
        m, ci, _ = mean_ci95(list(np.asarray(v) - np.asarray(ref[n])))
        out[n] = {"margin_mean_pts": m, "margin_ci95_pts": ci}
    return out


def _fda_entry(f: FDAParams) -> dict:
    keys = ["alpha", "R", "stroke", "beta", "k_pi", "m_pi", "variant"]
    if f.variant == "active":
        keys += ["controller", "alpha_min", "alpha_max", "actuator_hz", "alpha_rate",
                 "alpha_low", "alpha_high", "sched_window", "sched_split_hz", "sched_threshold",
                 "sched_hysteresis"]
    return {k: getattr(f, k) for k in keys} | {"n_per_point": 1}


#: a near-safe design loses at most this much in its worst scenario in the search
#: [points]; [A] 1 point, a few times the paired seed scatter of the references (the
#: verification's paired intervals are 0.01-0.04 points wide, docs/active_robust.md)
NEAR_SAFE_PTS = 1.0


def choose(history: list[dict], front_idx: list[int], n: int) -> list[int]:
    """Designs to verify, at most ``n``: the safe design (worst margin >= 0) with the
    largest target margin, the near-safe one (worst margin >= -``NEAR_SAFE_PTS``) with the
    largest target margin, then the rest of the front by worst margin; designs whose two
    margins are both within 0.1 points of a chosen one are left out as duplicates.

    Parameters
    ----------
    history : list of dict
        Every evaluated design (``worst_margin``, ``target_margin``).
    front_idx : list of int
        Indices of the final front in ``history``.
    n : int
    """
    chosen: list[int] = []

    def dup(i):
        return any(abs(history[i]["worst_margin"] - history[c]["worst_margin"]) < 0.1
                   and abs(history[i]["target_margin"] - history[c]["target_margin"]) < 0.1
                   for c in chosen)

    for floor in (0.0, -NEAR_SAFE_PTS):
        pool = [i for i in front_idx if history[i]["worst_margin"] >= floor and not dup(i)]
        if pool and len(chosen) < n:
            chosen.append(max(pool, key=lambda i: history[i]["target_margin"]))
    for i in sorted(front_idx, key=lambda i: -history[i]["worst_margin"]):
        if len(chosen) >= n:
            break
        if i not in chosen and not dup(i):
            chosen.append(i)
    return chosen


def scaling(cfg: ActiveRobustConfig, jobs=(1, 2), n_designs: int = 4,
            duration: float = 20.0) -> dict:
    """Wall time of one small evaluation batch on 1 and 2 workers (fresh caches).

    The batch: the first ``n_designs`` of the first population in the first scenario and
    the first target one, one seed of ``duration`` s, with the conventional car: the search's own
    unit of work.

    Parameters
    ----------
    cfg : ActiveRobustConfig
    jobs : sequence of int
        The worker counts measured.
    n_designs : int
        Designs in the batch.
    duration : float
        Simulated time of each run [s].
    """
    import tempfile
    first_target = next(s for s in cfg.scenarios if is_target(s))
    sub = replace(cfg, scenarios=tuple(dict.fromkeys((cfg.scenarios[0], first_target))))
    xs = initial_population(cfg, cfg.seed)[:n_designs]
    fdas = [design_fda(dict(zip(cfg.names, map(float, x)))) for x in xs]
    out = {"runs": 2 * (1 + n_designs), "duration_s": duration, "wall_s": {}}
    for j in jobs:
        with tempfile.TemporaryDirectory(prefix="ngt-scaling-") as tmp:
            ev = Evaluator(sub, Runner(Path(tmp) / "runs", j, progress=False),
                           cfg.search_seeds[:1], duration)
            ev.reductions(fdas)
            out["wall_s"][str(j)] = ev.wall_s
    w = out["wall_s"]
    if "1" in w and "2" in w and w["2"] > 0:
        out["speedup_2_over_1"] = w["1"] / w["2"]
    return out


def compute(cfg: ActiveRobustConfig, runner: Runner, checkpoint: Path | None = None,
            progress: bool = True, measure_scaling: bool = True) -> Result:
    """Search, verify, the oracle and the mixed track (every run cached).

    Parameters
    ----------
    cfg : ActiveRobustConfig
        The study.
    runner : Runner
        Runs everything (its jobs or scheduler).
    checkpoint : Path, optional
        The search's checkpoint (one per generation); None: none.
    progress : bool
        Show the search's progress bar.
    measure_scaling : bool
        Also time one small batch on 1 and 2 workers (``scaling``).
    """
    t_start = time.perf_counter()
    scale = scaling(cfg) if measure_scaling else None
    ref_fda = passive_fda(cfg.reference)
    high_fda = passive_fda(cfg.reference, cfg.high_alpha)
    ev = Evaluator(cfg, runner, cfg.search_seeds, cfg.search_duration_s)
    ref_s, high_s = ev.reductions([ref_fda, high_fda])
    problem = ScheduledProblem(cfg, ev, ref_s["reductions"])
    stamp = fingerprint(cfg)
    # the designs evaluated so far and what their runs cost, kept beside the checkpoint:
    # a resumed search knows its whole history and cost, not only this invocation's
    base = {"n_runs": ev.n_runs, "run_s": ev.run_s, "wall_s": ev.wall_s}
    hist_path = None if checkpoint is None else Path(checkpoint).with_name("history.json")
    if hist_path is not None and hist_path.exists():
        try:
            saved = read_json(hist_path, ParameterError, "")
        except ParameterError:
            saved = None
        if isinstance(saved, dict) and saved.get("stamp") == stamp:
            problem.history[:] = saved["history"]
            for k in base:
                setattr(ev, k, getattr(ev, k) + saved[k])
            ev._counted |= set(saved.get("counted", []))

    def record():
        atomic_write_json(hist_path, {"stamp": stamp, "history": problem.history,
                                      **{k: getattr(ev, k) - base[k] for k in base},
                                      "counted": sorted(ev._counted)})

    problem.record = record if hist_path is not None else None
    found = O.search(cfg, None, 1, None, checkpoint, progress,
                     make_problem=lambda c, b, r: problem, stamp=stamp,
                     sampling=initial_population(cfg, cfg.seed))
    search_wall, search_run_s, search_runs = ev.wall_s, ev.run_s, ev.n_runs
    # the final front in the history (a resumed search evaluates only what was left:
    # its designs' numbers come from the cached runs)
    X = found["X"]
    hist = problem.history

    def where(xv):
        # pymoo hands the front back as it evaluated it; match to 1e-9 relative
        for i, h in enumerate(hist):
            if np.allclose(list(h["x"].values()), xv, rtol=1e-9, atol=0):
                return i
        return None

    missing = [xv for xv in X if where(xv) is None]
    if missing:
        problem.evaluate(np.array(missing))
    front = [where(xv) for xv in X]
    chosen = choose(hist, front, cfg.n_verify)

    # verification: 10 seeds, the long runs, the references on the same seeds
    seeds = [cfg.params.run.seed + k for k in range(cfg.verify_seeds)]
    vev = Evaluator(cfg, runner, seeds, cfg.verify_duration_s)
    fdas = [ref_fda, high_fda] + [design_fda(hist[i]["x"]) for i in chosen]
    vres = vev.reductions(fdas)
    ref_v = vres[0]["reductions"]
    designs = []
    labels = ["reference (robust passive)", f"passive at alpha {cfg.high_alpha:.4g}"] + \
        [f"scheduled{k}" for k in range(len(chosen))]
    searched = [None, None] + [hist[i] for i in chosen]
    tg = [s.name for s in cfg.scenarios if is_target(s)]
    for lab, f, r, h in zip(labels, fdas, vres, searched):
        paired = _paired(r["reductions"], ref_v)
        never_worse = all(p["margin_mean_pts"] + (p["margin_ci95_pts"] or 0) >= 0
                          for p in paired.values())
        designs.append({
            "label": lab, "fda": _fda_entry(f), "time_domain": _summary_td(r["reductions"]),
            "margin_over_reference": paired,
            "max_stroke_m": r["max_stroke_m"], "alpha_mean": r["alpha_mean"],
            "actuator_power_mean_positive_W": r["power_W"] if f.variant == "active" else 0.0,
            "never_worse_ci": never_worse,
            "target_margin_pts": float(np.mean([paired[n]["margin_mean_pts"] for n in tg])),
            "meets_goal": bool(never_worse
                               and all(paired[n]["margin_mean_pts"] >= 5.0 for n in tg)),
            "search": h})
    verify_wall = vev.wall_s

    # the oracle: the best fixed alpha per scenario at the best verified geometry
    oracle = None
    best = max(designs[2:], key=lambda d: (d["never_worse_ci"], d["target_margin_pts"]),
               default=None)
    if best is not None:
        geo = {k: best["fda"][k] for k in GEOMETRY} | {"alpha": best["fda"]["alpha_low"]}
        grid = [passive_fda(geo, a) for a in cfg.oracle_alphas]
        gres = ev.reductions(grid)
        pick = {s.name: int(np.argmax([np.mean(g["reductions"][s.name]) for g in gres]))
                for s in cfg.scenarios}
        alphas = sorted(set(pick.values()))
        ores = vev.reductions([grid[i] for i in alphas])
        by_alpha = dict(zip(alphas, ores))
        best_v = vres[designs.index(best)]["reductions"]
        oracle = {"geometry_of": best["label"], "alphas": list(cfg.oracle_alphas),
                  "grid_search_mean_pct": {s.name: [float(np.mean(g["reductions"][s.name]))
                                                    for g in gres] for s in cfg.scenarios},
                  "per_scenario": {}}
        for s in cfg.scenarios:
            r = by_alpha[pick[s.name]]["reductions"][s.name]
            m, ci, _ = mean_ci95(r)
            d_m, d_ci, _ = mean_ci95(list(np.asarray(best_v[s.name]) - np.asarray(r)))
            oracle["per_scenario"][s.name] = {
                "alpha": cfg.oracle_alphas[pick[s.name]], "reduction_mean_pct": m,
                "reduction_ci95_pct": ci, "controller_minus_oracle_pts": d_m,
                "controller_minus_oracle_ci95_pts": d_ci}

    mixed = mixed_track(cfg, runner, designs[2:] and best)
    data = {"scenarios": [s.to_dict() for s in cfg.scenarios],
            "target_scenarios": tg,
            "designs": designs, "oracle": oracle, "mixed_track": mixed,
            "front": [hist[i] for i in front],
            "search_reference": {"reference": ref_s, "high_alpha": high_s},
            "search": {"n_evals": found["n_evals"], "n_gen": found["n_gen"],
                       "pop_size": cfg.pop_size, "algorithm": "NSGA-II (pymoo)",
                       "runs": ev.n_runs, "wall_s": search_wall,
                       "feasible": found["feasible"]},
            "cost": {"search_wall_s": search_wall, "verify_wall_s": verify_wall,
                     "search_run_s": search_run_s, "verify_run_s": vev.run_s,
                     "search_runs": search_runs, "verify_runs": vev.n_runs,
                     "total_wall_s": time.perf_counter() - t_start, "jobs": runner.jobs,
                     "scheduler": str(runner.scheduler) if runner.scheduler else None,
                     "scaling": scale},
            "variables": cfg.names, "objectives": list(OBJECTIVES)}
    meta = {"command": cfg.command, "bounds": {k: list(v) for k, v in cfg.bounds.items()},
            "reference": cfg.reference, "high_alpha": cfg.high_alpha,
            "search_seeds": list(cfg.search_seeds), "search_duration_s": cfg.search_duration_s,
            "verify_seeds": seeds, "verify_duration_s": cfg.verify_duration_s,
            "software": software_versions()}
    return Result("active_robust", data, meta)


def mixed_track(cfg: ActiveRobustConfig, runner: Runner, best: dict | None) -> dict | None:
    """The best design on Test Track 3, short waves first, the full band from
    ``mixed_switch_s``: each FDA's alpha and the running Wz, with the conventional car
    and the reference on the same track.

    Parameters
    ----------
    cfg : ActiveRobustConfig
    runner : Runner
    best : dict or None
        A verified design (its ``fda``); None: nothing.
    """
    if not best:
        return None
    v = cfg.mixed_speed_kmh / KMH
    switch_x = cfg.params.track.start_x + v * cfg.mixed_switch_s
    p = ModelParams.from_dict({"track": {"long_waves_from": switch_x},
                               "run": {"speed": v, "duration": cfg.mixed_duration_s}},
                              cfg.params.replace(fda=None))
    fd = {k: val for k, val in best["fda"].items() if k != "n_per_point"}
    specs = [RunSpec(p, "baseline", "none"), RunSpec(p.replace(fda=passive_fda(cfg.reference)),
                                                     "case5", "native"),
             RunSpec(p.replace(fda=FDAParams(**fd)), "case5", cfg.active_mode)]
    runs = runner.run(specs, keep_series=True)
    out = {"switch_s": cfg.mixed_switch_s, "switch_x_m": switch_x, "speed_kmh": cfg.mixed_speed_kmh,
           "duration_s": cfg.mixed_duration_s, "block_s": comfort.BLOCK_S}
    for lab, r in zip(("baseline", "reference", "scheduled"), runs):
        s = r.series
        t = np.asarray(s["t"])
        acc = np.asarray(s["acc_z_centre"])
        fs = 1.0 / float(t[1] - t[0])
        nb = int(round(comfort.BLOCK_S * fs))
        blocks = [(float(t[k + nb // 2]), float(comfort.wz(acc[k:k + nb], fs, "vertical")))
                  for k in range(0, len(acc) - nb + 1, nb)]
        out[lab] = {"wz_t_s": [b[0] for b in blocks], "wz": [b[1] for b in blocks]}
        if "fda_alpha" in s:
            step = max(1, int(round(0.1 * fs)))
            al = np.asarray(s["fda_alpha"])[::step]
            out[lab]["alpha_t_s"] = [float(x) for x in t[::step]]
            # one list per FDA, in the order of constants.SECONDARY_POINTS
            out[lab]["alpha"] = [[float(x) for x in al[:, j]] for j in range(al.shape[1])]
            out[lab]["alpha_points"] = list(SECONDARY_POINTS[:al.shape[1]])
    return out


def quick_config(reference: dict, high_alpha: float, **kw) -> ActiveRobustConfig:
    """The ``--quick`` settings: two scenarios, a small population, short runs.

    Parameters
    ----------
    reference : dict
    high_alpha : float
    **kw
        Other ``ActiveRobustConfig`` fields.
    """
    return ActiveRobustConfig(reference=reference, high_alpha=high_alpha,
                              scenarios=O.make_scenarios(((3.0, 25.0), (3.0, 150.0)), (400.0,)),
                              pop_size=4, n_gen=2, search_duration_s=20.0, verify_seeds=2,
                              verify_duration_s=20.0, n_verify=1, oracle_alphas=(12.0, 200.0),
                              mixed_duration_s=20.0, mixed_switch_s=10.0, **kw)

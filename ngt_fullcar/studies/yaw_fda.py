"""The FDA as a yaw damper: stability, lateral comfort and curving against the conventional.

For each design (``DESIGNS``: the conventional yaw damper, the yaw FDA matched to its
damping in its place, case 5's FDA in parallel with it), three questions
(docs/studies/yaw_fda.md):

* **critical speed against conicity** on the cone:
  - ``linear``: the linear model with the FDA's quadratic loss as equivalent damping at
    the stated stroke amplitude (``lateral.fda_linear_amplitude``, ``_frequency``);
  - ``linear_onset``: the same at vanishing amplitude (the loss gives no damping there:
    what decides whether a small disturbance grows);
  - ``time_domain``: the run-down of the car with the quadratic loss itself, on the cone
    with Polach's creep (its saturation bounds the limit cycle);
* **lateral comfort and running safety** on Test Track 3 at 400 and 440 km/h, S1002 on
  60E1 with Polach's creep, over seeds (mean and 95 % interval);
* **curving** in the R 600 m curve at 100 km/h: angle of attack, ΣY, the wear number.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from ..constants import KMH
from ..errors import ParameterError
from ..fda import FDAParams
from ..parameters import YAW_FDA_PRESETS, ModelParams
from ..runner import Runner
from ..simulate import software_versions
from ..spec import RunSpec
from ..stability import linear_stability
from ..stats import mean_ci95
from ..vehicle import FdaElement, describe
from .base import Result
from .nonlinear_stability import NonlinearConfig, run_down
from .running_safety import on_real_profiles
from .stability import stability_parameters

#: name -> (lateral.yaw_damper, yaw FDA preset or None)
DESIGNS = {"conventional": ("conventional", None),
           "fda-matched": ("fda", "yaw-matched"),
           "fda-case5+conventional": ("fda+conventional", "yaw-case5")}
#: the ride and safety cases: (name, layout, speed km/h, duration s)
RIDE_CASES = (("test-track-3 400 km/h", "test-track-3", 400.0, 100.0),
              ("test-track-3 440 km/h", "test-track-3", 440.0, 100.0))
CURVE_CASE = ("curve R 600 m, 100 km/h", "curve-r600", 100.0, 60.0)
#: the quantities of a run's summary the ride and curving tables give
QUANTITIES = {
    "wz_lateral_centre": lambda s: s["wz_lateral"]["centre"],
    "n_mv_centre": lambda s: s["n_mv"]["centre"],
    "rms_acc_y_dyn_centre_m_s2": lambda s: s["rms_acc_y_dyn_m_s2"]["centre"],
    "max_y_over_q": lambda s: s["max_y_over_q"],
    "max_sum_y_kN": lambda s: max(s["max_sum_y_kN"].values()),
    "max_angle_of_attack_mrad": lambda s: s["max_angle_of_attack_mrad"],
    "t_gamma_mean_N": lambda s: s["t_gamma_N"]["mean"],
    "yaw_fda_max_stroke_mm": lambda s: (1e3 * s["yaw_fda"]["max_s_rel_m"] if "yaw_fda" in s
                                        else None),
    "yaw_fda_max_force_kN": lambda s: (1e-3 * s["yaw_fda"]["max_plunger_force_N"]
                                       if "yaw_fda" in s else None),
}


@dataclass(frozen=True)
class YawStudyConfig:
    """What ``compute`` does.

    Parameters
    ----------
    designs : tuple of str
        Keys of ``DESIGNS``.
    conicities : tuple of float
        Of the critical-speed curve, each in (0, 0.6].
    time_domain_conicities : tuple of float
        Those that also get the run-down (a minute or two each).
    seeds : int
        Seeds of the ride cases (the curve takes the first).
    friction : float
        Polach's friction coefficient.
    decel_kmh_s : float
        The run-down's deceleration [(km/h)/s].
    """

    params: ModelParams = field(default_factory=ModelParams)
    designs: tuple = tuple(DESIGNS)
    conicities: tuple = (0.05, 0.1, 0.2, 0.3, 0.4)
    time_domain_conicities: tuple = (0.05, 0.2, 0.4)
    v_max_kmh: float = 600.0
    seeds: int = 10
    ride_cases: tuple = RIDE_CASES
    curve_case: tuple | None = CURVE_CASE
    friction: float = 0.4
    decel_kmh_s: float = 5.0
    command: str = "ngt-fullcar yaw-study"

    def validate(self) -> None:
        for d in self.designs:
            if d not in DESIGNS:
                raise ParameterError(f"design {d!r} is not allowed: must be one of "
                                     f"{', '.join(DESIGNS)}")
        for c in tuple(self.conicities) + tuple(self.time_domain_conicities):
            if not 0 < c <= 0.6:
                raise ParameterError(f"--conicity = {c:g} is not allowed: must be in (0, 0.6]")
        if not isinstance(self.seeds, int) or not 1 <= self.seeds <= 100:
            raise ParameterError(f"--seeds = {self.seeds!r} is not allowed: must be an integer "
                                 "in [1, 100]")
        if not 0 < self.friction <= 1:
            raise ParameterError(f"--friction = {self.friction:g} is not allowed: must be in (0, 1]")

    def design_params(self, name: str, base: ModelParams | None = None) -> ModelParams:
        """``base`` (default the study's) with design ``name``, the car in 3-D."""
        yd, preset = DESIGNS[name]
        return with_yaw_damper(base or self.params, yd, YAW_FDA_PRESETS[preset] if preset else None)

    def overrides(self, name: str) -> dict:
        """The design as tables for ``NonlinearConfig``."""
        yd, preset = DESIGNS[name]
        return yaw_tables(yd, YAW_FDA_PRESETS[preset] if preset else None)

    def run_specs(self, name: str) -> list[RunSpec]:
        cases = list(self.ride_cases) + ([self.curve_case] if self.curve_case else [])
        out = []
        for case in cases:
            _, lay, v, dur = case
            n = self.seeds if case is not self.curve_case else 1
            for k in range(n):
                p = on_real_profiles(self.design_params(name), lay, v, self.params.run.seed + k,
                                     dur, self.friction)
                out.append(RunSpec(p, "baseline", "native" if p.has_fda else "none"))
        return out


def with_yaw_damper(p: ModelParams, yaw_damper: str, fda: FDAParams | None) -> ModelParams:
    """``p`` as the car in 3-D (no secondary FDA) with ``yaw_damper`` and, for the FDA
    layouts, the yaw FDA ``fda``.

    Parameters
    ----------
    p : ModelParams
        The parameters to start from.
    yaw_damper : str
        "conventional", "fda" or "fda+conventional" (``parameters.YAW_DAMPERS``).
    fda : FDAParams or None
        The yaw FDA per side; None: ``p``'s yaw FDA is kept.
    """
    p = p.replace(lateral=p.lateral.replace(model="3d", yaw_damper=yaw_damper), fda=None)
    return p if fda is None else p.replace(yaw_fda=fda)


def yaw_tables(yaw_damper: str, fda: FDAParams | None) -> dict:
    """The same as TOML tables (for ``NonlinearConfig.overrides``)."""
    d = {"lateral": {"yaw_damper": yaw_damper}}
    if fda is not None:
        d["yaw_fda"] = fda.to_dict()
    return d


def _onset(veh):
    """The description with the yaw FDAs' equivalent damping at vanishing amplitude (0)."""
    return replace(veh, elements=tuple(
        replace(e, c_linear=0.0) if isinstance(e, FdaElement) and e.group != "secondary" else e
        for e in veh.elements))


def critical_speeds(cfg: YawStudyConfig, name: str) -> list[dict]:
    """The design's critical speed at each conicity (module docstring)."""
    v_max, v_min = cfg.v_max_kmh / KMH, 20.0 / KMH
    out = []
    for lam in cfg.conicities:
        p = cfg.design_params(name)
        p = p.replace(wheelrail=p.wheelrail.replace(conicity=lam),
                      run=p.run.replace(speed=v_max))
        veh = describe(p)
        lin = linear_stability(veh, v_max, v_min, n=60)
        row = {"conicity": lam, "linear": lin.to_dict()}
        if p.lateral.has_yaw_fda:
            row["linear_onset"] = linear_stability(_onset(veh), v_max, v_min, n=60).to_dict()
        if lam in cfg.time_domain_conicities:
            nc = NonlinearConfig(profile="conical", creep="polach", friction=cfg.friction,
                                 conicity=lam, v_start_kmh=cfg.v_max_kmh, v_end_kmh=100.0,
                                 decel_kmh_s=cfg.decel_kmh_s, overrides=cfg.overrides(name))
            row["time_domain"] = run_down(nc)
        out.append(row)
    return out


def compute(cfg: YawStudyConfig, runner: Runner) -> Result:
    """Every design's critical speeds, ride and curving (module docstring)."""
    cfg.validate()
    designs = {}
    all_specs, spans = [], {}
    for name in cfg.designs:
        specs = cfg.run_specs(name)
        spans[name] = (len(all_specs), len(specs))
        all_specs += specs
    runs = runner.run(all_specs, [False] * len(all_specs))
    for name in cfg.designs:
        p = cfg.design_params(name)
        entry = {"yaw_damper": p.lateral.yaw_damper,
                 "parameters": stability_parameters(p.replace(run=p.run.replace(
                     speed=cfg.v_max_kmh / KMH))),
                 "yaw_fda": p.yaw_fda.to_dict() if p.lateral.has_yaw_fda else None,
                 "yaw_fda_derived": p.yaw_fda.derived() if p.lateral.has_yaw_fda else None,
                 "critical_speed": critical_speeds(cfg, name)}
        i0, n = spans[name]
        sums = [r.summary for r in runs[i0:i0 + n]]
        rows, i = [], 0
        cases = list(cfg.ride_cases) + ([cfg.curve_case] if cfg.curve_case else [])
        for case in cases:
            k = cfg.seeds if case is not cfg.curve_case else 1
            ss = sums[i:i + k]
            i += k
            row = {"case": case[0], "layout": case[1], "speed_kmh": case[2], "n_seeds": k,
                   "hunting_runs": sum(1 for s in ss if s["hunting"]["detected"]),
                   "safe_runs": sum(1 for s in ss if s["safety"]["ok"])}
            for qn, get in QUANTITIES.items():
                vals = [get(s) for s in ss]
                if any(v is None for v in vals):
                    continue
                m, ci, sd = mean_ci95(vals)
                row[qn] = {"mean": m, "ci95": ci, "std": sd}
            rows.append(row)
        entry["runs"] = rows
        designs[name] = entry
    lt = cfg.params.lateral
    meta = {"command": cfg.command, "seeds": cfg.seeds, "friction": cfg.friction,
            "decel_kmh_s": cfg.decel_kmh_s, "v_max_kmh": cfg.v_max_kmh,
            "fda_linear_amplitude_m": lt.fda_linear_amplitude,
            "fda_linear_frequency_hz": lt.fda_linear_frequency,
            "software": software_versions()}
    return Result("yaw_fda", {"designs": designs}, meta)


def quick_config(command: str = "ngt-fullcar yaw-study --quick") -> YawStudyConfig:
    """The quick check: two conicities, one short ride run per design, no curve."""
    return YawStudyConfig(conicities=(0.05, 0.4), time_domain_conicities=(0.4,), seeds=1,
                          ride_cases=(("test-track-3 400 km/h", "test-track-3", 400.0, 20.0),),
                          curve_case=None, decel_kmh_s=20.0, v_max_kmh=500.0, command=command)

"""The Table 5.1 FDA designs in the car in 3-D: their vertical benefit beside their lateral effect.

Table 5.2 judges the FDAs in the vertical model. Here the same five designs sit at the
secondary points of the car in 3-D on S1002 / 60E1 with Polach's creep. Each runs on Test
Track 3 at 400 and 440 km/h over the same seeds as the conventional car (common random
numbers). For each design the study gives the reduction of the centre floor's dynamic
vertical rms and the change of its dynamic lateral rms, with 95 % intervals, and N_MV,
which combines both. So a design that helps vertically is also judged on what it does
laterally.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import ParameterError
from ..fda import preset
from ..parameters import ModelParams
from ..runner import Runner
from ..simulate import software_versions
from ..spec import RunSpec
from ..stats import mean_ci95
from .base import Result
from .running_safety import on_real_profiles

CASES = ("baseline", "case1", "case2", "case3", "case4", "case5")
SPEEDS_KMH = (400.0, 440.0)


@dataclass(frozen=True)
class CombinedConfig:
    """The cases, speeds, seeds and run length."""

    params: ModelParams = field(default_factory=ModelParams)
    cases: tuple = CASES
    speeds_kmh: tuple = SPEEDS_KMH
    seeds: int = 10
    duration_s: float = 100.0
    command: str = "ngt-fullcar results --only combined_3d"

    def __post_init__(self) -> None:
        if not isinstance(self.seeds, int) or self.seeds < 1:
            raise ParameterError(f"seeds = {self.seeds!r} is not allowed: must be an integer >= 1")
        if "baseline" not in self.cases:
            raise ParameterError("cases must include 'baseline' (the reductions refer to it)")

    def spec(self, case: str, speed_kmh: float, k: int) -> RunSpec:
        """The run of ``case`` at ``speed_kmh`` on Test Track 3 with the ``k``-th seed.

        Parameters
        ----------
        case : str
            "baseline" or a Table 5.1 case (``CASES``).
        speed_kmh : float
            [km/h].
        k : int
            Seed index: the irregularity seed is ``params.run.seed + k``.
        """
        p = on_real_profiles(self.params.replace(fda=None), "test-track-3", speed_kmh,
                             self.params.run.seed + k, self.duration_s)
        if case == "baseline":
            return RunSpec(p, "baseline", "none")
        return RunSpec(p.replace(fda=preset(case)), case, "native")


def _change(base: list, other: list) -> dict:
    """Per-seed change of ``other`` against ``base`` [%] (negative: lower), mean and 95 %."""
    m, ci, sd = mean_ci95([100.0 * (o / b - 1.0) for b, o in zip(base, other)])
    return {"mean_pct": m, "ci95_pct": ci, "std_pct": sd}


def compute(cfg: CombinedConfig, runner: Runner) -> Result:
    """Every case at every speed over the seeds, and the changes against the baseline."""
    keys = [(c, v, k) for c in cfg.cases for v in cfg.speeds_kmh for k in range(cfg.seeds)]
    runs = runner.run([cfg.spec(*key) for key in keys], [False] * len(keys))
    by = {key: r.summary for key, r in zip(keys, runs)}
    rows = []
    for v in cfg.speeds_kmh:
        base = [by[("baseline", v, k)] for k in range(cfg.seeds)]
        for c in cfg.cases:
            ss = [by[(c, v, k)] for k in range(cfg.seeds)]
            get = {"z": lambda s: s["rms_acc_z_dyn_m_s2"]["centre"],
                   "y": lambda s: s["rms_acc_y_dyn_m_s2"]["centre"],
                   "n_mv": lambda s: s["n_mv"]["centre"],
                   "wz": lambda s: s["wz"]["centre"],
                   "wz_lateral": lambda s: s["wz_lateral"]["centre"],
                   "sum_y": lambda s: max(s["max_sum_y_kN"].values())}
            row = {"case": c, "speed_kmh": v, "n_seeds": cfg.seeds,
                   "hunting_runs": sum(1 for s in ss if s["hunting"]["detected"])}
            for q, g in get.items():
                m, ci, sd = mean_ci95([g(s) for s in ss])
                row[q] = {"mean": m, "ci95": ci, "std": sd}
            if c != "baseline":
                for q in ("z", "y", "n_mv"):
                    row[f"change_{q}"] = _change([get[q](s) for s in base],
                                                 [get[q](s) for s in ss])
            rows.append(row)
    meta = {"command": cfg.command, "seeds": cfg.seeds, "duration_s": cfg.duration_s,
            "first_seed": cfg.params.run.seed, "software": software_versions()}
    return Result("combined_3d", {"rows": rows}, meta)

"""Running safety of the car in 3-D on real profiles (EN 14363's quantities) over seeds.

For each case (a layout and its speed: Test Track 3 at 400 and 440 km/h, the R 600 m
curve of Test Track 2 at 100 km/h), the car (no FDA) on new S1002 wheels and new 60E1
rails with Polach's creep runs the same seeds; each run's summary gives Y/Q (Nadal),
the guiding force sums (Prud'homme), the flange-contact and wheel-lift shares, the angle
of attack, the wear number T gamma and whether the car hunts. The result holds the mean
and 95 % interval of each.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..constants import KMH
from ..errors import ParameterError
from ..parameters import ModelParams
from ..runner import Runner
from ..simulate import software_versions
from ..spec import RunSpec
from ..stats import mean_ci95
from .base import Result

#: (name, layout, speed km/h, duration s)
CASES = (("test-track-3 400 km/h", "test-track-3", 400.0, 100.0),
         ("test-track-3 440 km/h", "test-track-3", 440.0, 100.0),
         ("curve R 600 m, 100 km/h", "curve-r600", 100.0, 60.0))

#: the quantities of the table: name -> how a summary gives it
QUANTITIES = {
    "max_y_over_q": lambda s: s["max_y_over_q"],
    "max_sum_y_kN": lambda s: max(s["max_sum_y_kN"].values()),
    "flange_contact_share": lambda s: s["flange_contact_share"],
    "wheel_lift_share": lambda s: s["wheel_lift_share"],
    "max_angle_of_attack_mrad": lambda s: s["max_angle_of_attack_mrad"],
    "t_gamma_mean_N": lambda s: s["t_gamma_N"]["mean"],
    "t_gamma_max_N": lambda s: s["t_gamma_N"]["max"],
    "max_wheelset_lateral_mm": lambda s: s["max_wheelset_lateral_mm"],
    "rms_acc_y_dyn_centre_m_s2": lambda s: s["rms_acc_y_dyn_m_s2"]["centre"],
}


@dataclass(frozen=True)
class SafetyConfig:
    """The cases, the seeds, the friction and the base parameters."""

    params: ModelParams = field(default_factory=ModelParams)
    cases: tuple = CASES
    seeds: int = 10
    friction: float = 0.4
    command: str = "ngt-fullcar results --only safety"

    def __post_init__(self) -> None:
        if not isinstance(self.seeds, int) or self.seeds < 1:
            raise ParameterError(f"seeds = {self.seeds!r} is not allowed: must be an integer >= 1")

    def specs(self) -> list[RunSpec]:
        out = []
        for _, lay, v, dur in self.cases:
            for k in range(self.seeds):
                p = on_real_profiles(self.params.replace(fda=None), lay, v,
                                     self.params.run.seed + k, dur, self.friction)
                out.append(RunSpec(p, "baseline", "none"))
        return out


def on_real_profiles(base: ModelParams, layout: str, speed_kmh: float, seed: int,
                     duration: float, friction: float = 0.4) -> ModelParams:
    """``base`` as the car in 3-D on new S1002 wheels and 60E1 rails with Polach's creep,
    on ``layout`` at ``speed_kmh`` [km/h] with irregularity ``seed`` for ``duration`` [s]
    (the runs of the safety, yaw-FDA and combined studies).

    Parameters
    ----------
    base : ModelParams
        The parameters to start from.
    layout : str
        The track layout (e.g. "test-track-3").
    speed_kmh : float
        [km/h].
    seed : int
        Seed of the irregularity.
    duration : float
        Simulated time [s].
    friction : float
        Wheel-rail friction coefficient [-].
    """
    return ModelParams.from_dict(
        {"run": {"speed": speed_kmh / KMH, "seed": seed, "duration": duration},
         "lateral": {"model": "3d"}, "track": {"layout": layout},
         "wheelrail": {"profile": "s1002-60e1", "creep": "polach", "friction": friction}}, base)


def compute(cfg: SafetyConfig, runner: Runner) -> Result:
    """Run (or read from the cache) every run and take the statistics."""
    specs = cfg.specs()
    runs = runner.run(specs, [False] * len(specs))
    rows, i = [], 0
    for name, lay, v, dur in cfg.cases:
        sums = [r.summary for r in runs[i:i + cfg.seeds]]
        i += cfg.seeds
        row = {"case": name, "layout": lay, "speed_kmh": v, "duration_s": dur,
               "n_seeds": len(sums),
               "prudhomme_limit_kN": sums[0]["prudhomme_limit_kN"],
               "hunting_runs": sum(1 for s in sums if s["hunting"]["detected"]),
               "safe_runs": sum(1 for s in sums if s["safety"]["ok"])}
        for qn, get in QUANTITIES.items():
            m, ci, sd = mean_ci95([get(s) for s in sums])
            row[qn] = {"mean": m, "ci95": ci, "std": sd}
        rows.append(row)
    p = cfg.params
    meta = {"command": cfg.command, "friction": cfg.friction, "seeds": cfg.seeds,
            "first_seed": p.run.seed,
            "psd": [p.track.psd_vertical, p.track.psd_crosslevel, p.track.psd_lateral],
            "band_m": [p.track.lambda_min, p.track.lambda_max], "vehicle": p.vehicle.name,
            "software": software_versions()}
    return Result("running_safety", {"rows": rows}, meta)

"""The flexible car body: what its first bending frequency does to comfort and to Table 5.2.

* Frequency domain (quasi-linear full car, Gaussian law): the baseline and the five
  Table 5.1 designs for ``bending_hz`` from 8 to 14 Hz, and the rigid car body; rms of
  the floor acceleration at front, centre and rear and each design's reduction.
* Time domain (Exudyn, Test Track 3): the same cases for the rigid car body and for
  ``time_domain_hz`` (10 and 12 Hz), ``seeds`` seeds with common random numbers,
  reductions with 95 % intervals, and the comfort along the car.
* The check of the linear flexible model: the time-domain dynamic rms of the flexible
  baseline (``check_seeds`` seeds) against the frequency-domain rms at the three points.

``compute`` returns a Result of kind ``flexible_sensitivity``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import linear as L
from ..constants import FDA_CASES, KMH, POSITIONS
from ..errors import ParameterError
from ..fda import preset
from ..parameters import CarbodyParams, ModelParams
from ..runner import Runner
from ..simulate import software_versions
from ..spec import RunSpec
from ..stats import mean_ci95, reduction
from ..track import erri_psd
from .base import Result


@dataclass(frozen=True)
class FlexibleConfig:
    """What the study runs (see the module docstring)."""

    params: ModelParams = field(default_factory=ModelParams)
    bending_hz: tuple = (8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0)
    time_domain_hz: tuple = (10.0, 12.0)
    seeds: int = 3
    check_seeds: int = 10
    n_freq: int = 600
    command: str = "ngt-fullcar results --only flexible"

    def __post_init__(self):
        for f in (*self.bending_hz, *self.time_domain_hz):
            CarbodyParams(model="flexible", bending_hz=f)     # one-line error if bad
        if not isinstance(self.seeds, int) or self.seeds < 2:
            raise ParameterError(f"seeds = {self.seeds!r} is not allowed: must be an integer >= 2")
        if not isinstance(self.check_seeds, int) or self.check_seeds < 1:
            raise ParameterError(f"check_seeds = {self.check_seeds!r} is not allowed: must be >= 1")


def _carbody(f: float | None) -> CarbodyParams:
    return CarbodyParams() if f is None else CarbodyParams(model="flexible", bending_hz=f)


def frequency_domain(cfg: FlexibleConfig) -> list[dict]:
    p, tr = cfg.params, cfg.params.track
    pv = lambda Om: erri_psd(tr.psd_vertical, Om)  # noqa: E731
    pc = lambda Om: erri_psd(tr.psd_crosslevel, Om)  # noqa: E731
    sp = p.run.speed
    rows = []
    for f in (None,) + tuple(cfg.bending_hz):
        cb = _carbody(f)
        base = L.fullcar_floor_rms(L.full_car(p.vehicle, p.track_model, p.contact, carbody=cb),
                                   pv, pc, sp, tr.lambda_min, tr.lambda_max, cfg.n_freq)
        row = {"bending_hz": f, "model": cb.model,
               "baseline_rms_m_s2": {q: base[f"floor_{q}"]["total"] for q in POSITIONS},
               "reduction_pct": {}}
        for case in FDA_CASES:
            res = L.fullcar_quasi_linear(p.vehicle, preset(case), pv, pc, sp, tr.lambda_min,
                                         tr.lambda_max, law="gaussian", n=cfg.n_freq,
                                         track=p.track_model, contact=p.contact, carbody=cb)
            row["reduction_pct"][case] = {q: reduction(base[f"floor_{q}"]["total"],
                                                       res["floor"][f"floor_{q}"]["total"])
                                          for q in POSITIONS}
        rows.append(row)
    return rows


def _params(cfg: FlexibleConfig, f: float | None, seed: int) -> ModelParams:
    return cfg.params.replace(fda=None, carbody=_carbody(f)).replace(
        run=cfg.params.run.replace(seed=seed))


def compute(cfg: FlexibleConfig, runner: Runner) -> Result:
    fd = frequency_domain(cfg)
    seeds = [cfg.params.run.seed + k for k in range(max(cfg.seeds, cfg.check_seeds))]
    labels, specs = [], []
    for f in (None,) + tuple(cfg.time_domain_hz):
        n = cfg.check_seeds if f == cfg.time_domain_hz[0] else cfg.seeds
        for k, seed in enumerate(seeds):
            p = _params(cfg, f, seed)
            if k < n:
                labels.append((f, "baseline", seed))
                specs.append(RunSpec(p, "baseline", "none"))
            if k < cfg.seeds:
                for case in FDA_CASES:
                    labels.append((f, case, seed))
                    specs.append(RunSpec(p.replace(fda=preset(case)), case, "native"))
    runs = runner.run(specs)
    by = {lab: r.summary for lab, r in zip(labels, runs)}
    td = []
    for f in (None,) + tuple(cfg.time_domain_hz):
        entry = {"bending_hz": f, "model": _carbody(f).model, "cases": {}}
        base_runs = [by[(f, "baseline", s)] for s in seeds[:cfg.seeds]]
        entry["baseline_rms_m_s2"] = {q: float(np.mean([b["rms_acc_z_m_s2"][q] for b in base_runs]))
                                      for q in POSITIONS}
        entry["baseline_wz"] = {q: float(np.mean([b["wz"][q] for b in base_runs])) for q in POSITIONS}
        cb0 = base_runs[0].get("carbody") or {}
        entry["along"] = {"x_m": cb0.get("floor_x_m"),
                          "rms_m_s2": list(np.mean([b["carbody"]["rms_acc_z_along_m_s2"]
                                                    for b in base_runs], axis=0)),
                          "wz": list(np.mean([b["carbody"]["wz_along"] for b in base_runs], axis=0))}
        for case in FDA_CASES:
            st = {}
            for q in POSITIONS:
                reds = [reduction(by[(f, "baseline", s)]["rms_acc_z_m_s2"][q],
                                  by[(f, case, s)]["rms_acc_z_m_s2"][q]) for s in seeds[:cfg.seeds]]
                m, ci, _ = mean_ci95(reds)
                st[q] = {"reduction_mean_pct": m, "reduction_ci95_pct": ci, "n_seeds": len(reds)}
            entry["cases"][case] = st
        td.append(entry)
    # the linear flexible model against the time domain: dynamic rms of the baseline
    f0 = cfg.time_domain_hz[0]
    chk = [by[(f0, "baseline", s)] for s in seeds[:cfg.check_seeds]]
    lin = next(r for r in fd if r["bending_hz"] == f0)["baseline_rms_m_s2"] \
        if f0 in cfg.bending_hz else None
    check = {"bending_hz": f0, "n_seeds": len(chk), "positions": {}}
    for q in POSITIONS:
        m, ci, _ = mean_ci95([c["rms_acc_z_dyn_m_s2"][q] for c in chk])
        check["positions"][q] = {"time_domain_dyn_rms_mean_m_s2": m, "ci95_m_s2": ci,
                                 "frequency_domain_rms_m_s2": lin[q] if lin else None,
                                 "difference_pct": 100 * (m / lin[q] - 1) if lin else None}
    data = {"frequency_domain": fd, "time_domain": td, "linear_check": check,
            "free_modes_hz": {f"{f:g}": (by[(f, "baseline", seeds[0])].get("carbody") or {})
                              .get("free_modes_hz") for f in cfg.time_domain_hz}}
    tr = cfg.params.track
    meta = {"command": cfg.command, "speed_kmh": cfg.params.run.speed * KMH,
            "duration_s": cfg.params.run.duration, "lambda_min_m": tr.lambda_min,
            "lambda_max_m": tr.lambda_max, "seeds": seeds[:cfg.seeds],
            "check_seeds": seeds[:cfg.check_seeds], "damping_ratio": CarbodyParams().damping_ratio,
            "software": software_versions()}
    return Result("flexible_sensitivity", data, meta)

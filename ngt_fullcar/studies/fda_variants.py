"""The FDA variants of the study's section 6.3 on the full car, in three wavelength bands.

Case 5's geometry (Table 5.1) as

* **passive**: the study's FDA;
* **orifice**: with the best orifice of a sweep of its diameter. The sweep is done in
  the frequency domain (the quasi-linear full car,
  ``ngt_fullcar.linear.fullcar_quasi_linear``, statistical linearization of the
  quadratic loss), best = the largest mean reduction over the bands; the chosen
  orifice is then run in the time domain;
* **active**: the controlled cross-section with each controller (skyhook, adaptive).
  The adaptive law's reference amplitude x0 is the passive FDA's quasi-linear stroke
  amplitude in the longest band (a rule, not a fit: alpha then stays near its design
  value in the long-wave excitation and backs off where the strokes are smaller).

Every configuration runs on the same seeds as the baseline (common random numbers),
in each band; the reductions of the rms car-body vertical acceleration at the Table 5.2
position get a mean and a 95 % Student-t interval. One seed of the longest band runs
again with the FDA as FMU: the largest relative difference of the rms values at the
three floor points is ``fmu_vs_native_max_rms_diff``.

``compute`` returns a Result of kind ``fda_variants``; the render layer writes
``fda_variants.md``, ``.json`` and a figure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import linear as L
from ..constants import KMH, POSITIONS, TABLE_POSITION
from ..errors import ParameterError
from ..fda import FDAParams, preset
from ..parameters import CarbodyParams, ModelParams
from ..runner import Runner
from ..simulate import software_versions
from ..spec import RunSpec
from ..stats import mean_ci95, reduction
from ..track import erri_psd
from .base import Result

CONTROLLERS = ("skyhook", "adaptive")


@dataclass(frozen=True)
class VariantsConfig:
    """What the study runs.

    Parameters
    ----------
    params : ModelParams
        Run parameters of every run (its ``fda`` and track band are replaced).
    case : str
        The Table 5.1 geometry (case 5, the study's best).
    bands : tuple of (lambda_min, lambda_max) [m]
    seeds : int
        Seeds per band and configuration, from ``params.run.seed``.
    orifice_factors : tuple of float
        Orifice diameters of the sweep, as fractions of the channel diameter.
    controllers : tuple of str
    fmu_check : bool
        Run one seed of the longest band with the FDA as FMU too.
    carbody : str
        "rigid", or "flexible" (the flexible car body, when the model has it).
    command : str
    """

    params: ModelParams = field(default_factory=ModelParams)
    case: str = "case5"
    bands: tuple = ((3.0, 25.0), (3.0, 70.0), (3.0, 150.0))
    seeds: int = 5
    orifice_factors: tuple = (0.35, 0.45, 0.55, 0.65, 0.8, 1.0)
    controllers: tuple = CONTROLLERS
    fmu_check: bool = True
    #: the first bending frequency [Hz] of the flexible car body on which every variant
    #: also runs (in the longest band); None: rigid only
    flexible_hz: float | None = 10.0
    n_freq: int = 600
    command: str = "ngt-fullcar variants"

    def __post_init__(self):
        if not isinstance(self.seeds, int) or self.seeds < 2:
            raise ParameterError(f"seeds = {self.seeds!r} is not allowed: must be an integer >= 2 "
                                 "(a confidence interval needs two)")
        for c in self.controllers:
            if c not in CONTROLLERS:
                raise ParameterError(f"controller {c!r} is not allowed: must be one of "
                                     f"{', '.join(CONTROLLERS)}")
        for f in self.orifice_factors:
            if not 0 < f <= 1:
                raise ParameterError(f"orifice factor {f!r} is not allowed: must be in (0, 1]")

    @property
    def base_fda(self) -> FDAParams:
        return preset(self.case)


def band_key(band) -> str:
    return f"{band[0]:g}-{band[1]:g}"


def _psds(params: ModelParams):
    tr = params.track
    return (lambda Om: erri_psd(tr.psd_vertical, Om)), (lambda Om: erri_psd(tr.psd_crosslevel, Om))


def frequency_domain_design(cfg: VariantsConfig) -> dict:
    """The orifice sweep and the adaptive law's x0, quasi-linear (no time simulation)."""
    p = cfg.params
    pv, pc = _psds(p)
    sp = p.run.speed
    base = cfg.base_fda
    conv = L.full_car(p.vehicle, p.track_model, p.contact)
    pos = f"floor_{TABLE_POSITION}"
    rows = []
    for fac in (0.0,) + tuple(cfg.orifice_factors):
        f = base if fac == 0.0 else base.replace(variant="orifice",
                                                 orifice_d=fac * base.channel_diameter)
        row = {"orifice_factor": fac, "orifice_d_m": f.orifice_d if fac else None,
               "C_q_Ns2_m2": f.C_q, "K_o": f.orifice_loss, "bands": {}}
        for band in cfg.bands:
            r0 = L.fullcar_floor_rms(conv, pv, pc, sp, band[0], band[1], cfg.n_freq)[pos]["total"]
            q = L.fullcar_quasi_linear(p.vehicle, f, pv, pc, sp, band[0], band[1], law="gaussian",
                                       n=cfg.n_freq, track=p.track_model, contact=p.contact)
            row["bands"][band_key(band)] = {"reduction_pct": reduction(r0, q["floor"][pos]["total"]),
                                            "X_m": q["amplitude"]}
        row["mean_reduction_pct"] = float(np.mean([b["reduction_pct"] for b in row["bands"].values()]))
        rows.append(row)
    orifices = [r for r in rows if r["orifice_factor"] > 0]
    best = max(orifices, key=lambda r: r["mean_reduction_pct"])
    x0 = rows[0]["bands"][band_key(cfg.bands[-1])]["X_m"]
    return {"sweep": rows, "best_orifice_factor": best["orifice_factor"],
            "best_orifice_d_m": best["orifice_d_m"], "adaptive_x0_m": x0,
            "x0_rule": f"quasi-linear stroke amplitude sqrt(2) sigma_rel of the passive FDA, "
                       f"band {band_key(cfg.bands[-1])} m"}


def configurations(cfg: VariantsConfig, design: dict) -> dict[str, FDAParams]:
    """name -> FDAParams of every time-domain configuration."""
    base = cfg.base_fda
    out = {"passive": base,
           "orifice": base.replace(variant="orifice", orifice_d=design["best_orifice_d_m"])}
    for c in cfg.controllers:
        kw = {"adaptive_x0": design["adaptive_x0_m"]} if c == "adaptive" else {}
        out[f"active-{c}"] = base.replace(variant="active", controller=c, **kw)
    return out


def _band_params(cfg: VariantsConfig, band, seed: int) -> ModelParams:
    return ModelParams.from_dict({"track": {"lambda_min": band[0], "lambda_max": band[1]},
                                  "run": {"seed": seed}}, cfg.params.replace(fda=None))


def compute(cfg: VariantsConfig, runner: Runner) -> Result:
    """Design in the frequency domain, then every run (or the cache), then statistics."""
    design = frequency_domain_design(cfg)
    confs = configurations(cfg, design)
    seeds = [cfg.params.run.seed + k for k in range(cfg.seeds)]
    labels, specs = [], []
    for band in cfg.bands:
        for seed in seeds:
            p = _band_params(cfg, band, seed)
            labels.append((band_key(band), "baseline", seed, "none"))
            specs.append(RunSpec(p, "baseline", "none"))
            for name, f in confs.items():
                labels.append((band_key(band), name, seed, "native"))
                specs.append(RunSpec(p.replace(fda=f), cfg.case, "native"))
    if cfg.flexible_hz is not None:
        flex_key = band_key(cfg.bands[-1]) + f"/flexible-{cfg.flexible_hz:g}Hz"
        for seed in seeds:
            p = _band_params(cfg, cfg.bands[-1], seed).replace(
                carbody=CarbodyParams(model="flexible", bending_hz=cfg.flexible_hz))
            labels.append((flex_key, "baseline", seed, "none"))
            specs.append(RunSpec(p, "baseline", "none"))
            for name, f in confs.items():
                labels.append((flex_key, name, seed, "native"))
                specs.append(RunSpec(p.replace(fda=f), cfg.case, "native"))
    if cfg.fmu_check:
        p = _band_params(cfg, cfg.bands[-1], seeds[0])
        for name, f in confs.items():
            labels.append((band_key(cfg.bands[-1]), name, seeds[0], "fmu"))
            specs.append(RunSpec(p.replace(fda=f), cfg.case, "fmu"))
    runs = runner.run(specs)
    by = {lab: r.summary for lab, r in zip(labels, runs)}
    data = analyse(by, cfg, confs, seeds)
    if cfg.flexible_hz is not None:
        fk = band_key(cfg.bands[-1]) + f"/flexible-{cfg.flexible_hz:g}Hz"
        data["flexible"] = {"band": fk, "bending_hz": cfg.flexible_hz,
                            "configurations": {name: _stats(by, fk, name, seeds) for name in confs}}
    data["design"] = design
    data["configurations"] = {k: v.to_dict() for k, v in confs.items()}
    meta = {"command": cfg.command, "case": cfg.case, "speed_kmh": cfg.params.run.speed * KMH,
            "duration_s": cfg.params.run.duration, "seeds": seeds, "position": TABLE_POSITION,
            "bands": [band_key(b) for b in cfg.bands], "software": software_versions(),
            "params": cfg.params.replace(fda=None).to_dict()}
    return Result("fda_variants", data, meta)


def _stats(by, band, name, seeds, pos=TABLE_POSITION) -> dict:
    reds, wz_b, wz_v, alpha, power = [], [], [], [], []
    for seed in seeds:
        b, s = by.get((band, "baseline", seed, "none")), by.get((band, name, seed, "native"))
        if b is None or s is None:
            continue
        reds.append(reduction(b["rms_acc_z_m_s2"][pos], s["rms_acc_z_m_s2"][pos]))
        wz_b.append(b["wz"][pos])
        wz_v.append(s["wz"][pos])
        if "fda_alpha" in s:
            alpha.append(s["fda_alpha"])
            power.append(s["fda_actuator_power_W"])
    m, ci, sd = mean_ci95(reds)
    out = {"reduction_mean_pct": m, "reduction_ci95_pct": ci, "reduction_sd_pct": sd,
           "n_seeds": len(reds), "wz_mean": float(np.mean(wz_v)) if wz_v else None,
           "wz_baseline_mean": float(np.mean(wz_b)) if wz_b else None}
    if alpha:
        out["alpha"] = {k: float(np.mean([a[k] for a in alpha]))
                        for k in ("mean", "min", "max", "std", "share_at_min", "share_at_max")}
        out["actuator_power_W"] = {k: float(np.mean([p[k] for p in power]))
                                   for k in ("mean_abs_per_fda", "mean_positive_per_fda",
                                             "mean_net_per_fda", "peak_abs")}
    return out


def _fmu_diff(by, band, name, seed) -> float | None:
    a, b = by.get((band, name, seed, "native")), by.get((band, name, seed, "fmu"))
    if a is None or b is None:
        return None
    return float(max(abs(b["rms_acc_z_m_s2"][p] / a["rms_acc_z_m_s2"][p] - 1) for p in POSITIONS))


def analyse(by: dict, cfg: VariantsConfig, confs: dict, seeds: list[int]) -> dict:
    """The JSON shape of the issue: variants -> bands -> reduction mean, CI, n.

    Parameters
    ----------
    by : dict
        (band key, configuration name, seed, FDA mode) -> run summary.
    cfg : VariantsConfig
        The study's settings (its bands).
    confs : dict
        Configuration name -> FDAParams (``configurations``).
    seeds : list of int
        The irregularity seeds.
    """
    bands = [band_key(b) for b in cfg.bands]
    long_band = bands[-1]
    per_conf = {}
    for name in confs:
        per_conf[name] = {"bands": {bk: _stats(by, bk, name, seeds) for bk in bands},
                          "fmu_vs_native_max_rms_diff": _fmu_diff(by, long_band, name, seeds[0])}
        per_conf[name]["mean_reduction_over_bands_pct"] = float(np.mean(
            [per_conf[name]["bands"][bk]["reduction_mean_pct"] for bk in bands]))
    controllers = {n.split("-", 1)[1]: v for n, v in per_conf.items() if n.startswith("active-")}
    best = max(controllers, key=lambda c: controllers[c]["mean_reduction_over_bands_pct"])
    variants = {"passive": per_conf["passive"],
                "orifice": {**per_conf["orifice"],
                            "orifice_d_m": confs["orifice"].orifice_d,
                            "orifice_factor": confs["orifice"].orifice_d / confs["orifice"].channel_diameter},
                "active": {**controllers[best], "controller": best, "controllers": controllers}}
    baseline = {bk: {"rms_mean_m_s2": float(np.mean([by[(bk, "baseline", s, "none")]["rms_acc_z_m_s2"]
                                                      [TABLE_POSITION] for s in seeds
                                                      if (bk, "baseline", s, "none") in by])),
                     "wz_mean": float(np.mean([by[(bk, "baseline", s, "none")]["wz"][TABLE_POSITION]
                                               for s in seeds if (bk, "baseline", s, "none") in by]))}
                for bk in bands}
    return {"variants": variants, "baseline": baseline, "configurations_run": list(confs),
            "best_controller": best,
            "note": "reduction of the rms car-body vertical acceleration at the "
                    f"{TABLE_POSITION} floor point against the conventional car, same seeds"}


def headline(result) -> list[str]:
    """One line per variant: what it buys in which band (for README and report)."""
    v = result["variants"]
    lines = []
    for name in ("passive", "orifice", "active"):
        e = v[name]
        parts = [f"{bk} m: {b['reduction_mean_pct']:+.1f} % (+-{b['reduction_ci95_pct']:.1f})"
                 for bk, b in e["bands"].items()]
        extra = ""
        if name == "active":
            pw = next(iter(e["bands"].values())).get("actuator_power_W", {})
            extra = (f", controller {e['controller']}, mean |P| "
                     f"{pw.get('mean_abs_per_fda', math.nan):.2g} W per FDA")
        lines.append(f"{name}{extra}: " + "; ".join(parts))
    return lines

"""The study's FDA design method (Fig. 4.4) on the quarter cars: Tables 4.6 and 4.11.

What this study does (issue 4, items 5 and 6):

1. **Tuned k_pi beside the study's tables.** Den Hartog equal-peak tuning of the
   car-body transfer function |z_c / z_0| (``ngt_fullcar.design.tune_k_pi``)
   for the Manchester benchmark 1 quarter car (Table 4.6: alpha 10/20/50/100 ->
   2320/4200/10300/21500 N/m) and the NGT quarter car (Table 4.11: alpha 50 ->
   6700 N/m), with three choices of the amplitude X of z_pi - z_c that sets the
   equivalent damping c_fda(w) = 8/(3 pi) C_q w X:

   * the study's X = 1.5 mm (section 4.3.2, read from its alpha = 10 Dymola run);
   * the quasi-linear estimate (``ngt_fullcar.design.random_amplitude``),
     iterated with the tuning until X and k_pi agree;
   * the nonlinear estimate: X = sqrt(2) rms(z_pi - z_c) of an Exudyn time
     simulation of the FDA quarter car (``ngt_fullcar.model.quarter_car``),
     iterated with the tuning in the same way (the study's Fig. 4.4 loop).

2. **Transfer functions** like the study's Fig. 4.10-4.13: |z_c/z_0| without FDA,
   with the equal-peak FDA, and with k_pi x 0.5 and x 2.
3. **The alpha iteration** (``ngt_fullcar.design.design_fda``).
4. **The k_pi sweep** like the study's Fig. 4.19: rms car-body displacement and
   acceleration against k_pi, from nonlinear Exudyn time simulations (if the
   Exudyn quarter car is usable; otherwise quasi-linear only, which the outputs
   then say), beside the quasi-linear frequency-domain sweep with X solved
   self-consistently at every k_pi.
5. **Table 4.7 / 4.12**: rms car-body acceleration, conventional vs FDA at the
   study's k_pi, nonlinear.

Excitation of the quarter-car runs: the study used 120 km/h, 50 s and "a standard
German track" PSD (section 4.3.1) without giving level or band. The ERRI B176
vertical rows are the German high-speed spectrum (docs/study.md section 5). We use
ERRI "vertical-low" at 120 km/h in two bands: 3-25 m (ERRI's measured range; it
gives a quasi-linear X of 1.6 mm for the alpha = 10 design, close to the study's
1.5 mm) and 3-150 m (the full car's band; it excites the car-body mode at
0.8-1.2 Hz, which 3-25 m at 120 km/h, 1.3-11 Hz, barely does).

Outputs (atomic): ``results/design_method.md``, ``results/design_method.json``,
``results/design/*.png``.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from .. import design as D
from .. import linear as L
from .. import reference
from ..errors import ParameterError
from ..fda import FDAParams, preset
from ..model import quarter_car as Q
from ..paramtools import check_positive
from ..track.irregularities import random_profile
from ..track.psd import SpectrumBand
from .base import Result

#: the study's tuned k_pi [N/m]: Table 4.6 (Manchester benchmark 1) and Table 4.11 (NGT)
STUDY_K_PI = reference.TUNED_K_PI
#: the study's amplitude X of z_pi - z_c [m] (section 4.3.2, from its alpha = 10 run)
STUDY_X = reference.DESIGN_AMPLITUDE
#: the study's rms car-body acceleration [m/s^2]: conventional, and FDA per alpha
#: (Table 4.7 Manchester benchmark 1, Table 4.12 NGT)
_QR = reference.QUARTER_RESULTS
STUDY_RMS_ACC = {"mb1": (_QR["mb1"]["baseline"]["rms_acc"],
                         {50: _QR["mb1"]["mb1-alpha50"]["rms_acc"],
                          100: _QR["mb1"]["mb1-alpha100"]["rms_acc"]}),
                 "ngt": (_QR["ngt"]["baseline"]["rms_acc"],
                         {50: _QR["ngt"]["ngt-quarter"]["rms_acc"]})}
#: the alphas of the study's tables per car
STUDY_ALPHAS = {"mb1": tuple(sorted(a for c, a in STUDY_K_PI if c == "mb1")),
                "ngt": tuple(sorted(a for c, a in STUDY_K_PI if c == "ngt"))}
#: the alpha the study verified by the k_pi sweep (Fig. 4.19) and the NGT design
SWEEP_ALPHA = {"mb1": 50, "ngt": 50}
#: upper end of the "car-body-mode" part of the k_pi sweep [N/m] (absorber frequency
#: below about 3.4 Hz for m_eff ~ 215 kg)
LOCAL_K_MAX = 1e5
CAR_NAMES = {"mb1": "Manchester benchmark 1 (Table 4.3)", "ngt": "NGT quarter car (Table 4.10)"}


def base_fda(car: str, alpha: float) -> FDAParams:
    """The study's quarter-car FDA geometry (Table 4.5: S 0.732, R 0.071, beta 0.72,
    m_pi 0.2 kg, rho 880) at area ratio ``alpha``; k_pi = the study's value if any."""
    base = preset("ngt-quarter" if car == "ngt" else "mb1-alpha50")
    k = STUDY_K_PI.get((car, int(alpha)) if float(alpha).is_integer() else None, base.k_pi)
    return replace(base, alpha=float(alpha), k_pi=float(k))


EXCITATIONS = (SpectrumBand("vertical-low", 3.0, 25.0, key="low_3_25m"),
               SpectrumBand("vertical-low", 3.0, 150.0, key="low_3_150m"))


@dataclass
class DesignMethodConfig:
    """Settings of the scenario (defaults: the full run; tests pass a coarse one)."""

    #: quarter-car speed [km/h]; 120 as in the study (section 4.3)
    speed_kmh: float = 120.0
    #: simulated time [s]; 50 s as in the study
    duration_s: float = 50.0
    #: start of the evaluation window [s] (the study's plots start at 5-10 s)
    settle_s: float = 10.0
    #: time step [s]
    step_s: float = 1e-3
    #: irregularity seeds (results are seed means; common random numbers across k_pi)
    seeds: tuple = (1, 2, 3)
    #: points of the k_pi sweep grid (log-spaced over k_range, plus the tuned values)
    n_k: int = 19
    #: k_pi sweep range [N/m]; the study's Fig. 4.19 spans 6e3 .. 1.2e6
    k_range: tuple = (1.5e3, 1.2e6)
    #: alphas of the alpha iteration
    iteration_alphas: tuple = (10, 20, 50, 100, 200)
    #: valley/peak criterion of the alpha iteration
    valley_ratio: float = 0.9
    #: excitation keys to run (subset of EXCITATIONS)
    excitations: tuple = tuple(e.key for e in EXCITATIONS)
    #: cars/alphas of the k_pi table (default the study's)
    alphas: dict = field(default_factory=lambda: dict(STUDY_ALPHAS))
    #: max iterations of the X <-> k_pi fixed point
    max_iter: int = 8
    #: relative convergence of X in the fixed point
    x_rtol: float = 0.01
    #: use the Exudyn quarter car (None: if usable)
    nonlinear: bool | None = None
    #: write PNGs
    plots: bool = True

    @property
    def speed(self) -> float:
        return self.speed_kmh / 3.6

    def validate(self) -> None:
        for nm in ("speed_kmh", "duration_s", "step_s", "valley_ratio", "x_rtol"):
            check_positive(nm, getattr(self, nm))
        if not 0 <= self.settle_s < self.duration_s:
            raise ParameterError(f"settle_s = {self.settle_s!r} is not allowed: must be in "
                                 f"[0, duration_s = {self.duration_s!r})")
        known = {e.key for e in EXCITATIONS}
        for k in self.excitations:
            if k not in known:
                raise ParameterError(f"excitation {k!r} is not allowed: must be one of "
                                     f"{', '.join(sorted(known))}")
        if not self.seeds:
            raise ParameterError("seeds must not be empty")


# ==========================================================================
# nonlinear quarter car (Exudyn)
# ==========================================================================

def nonlinear_status() -> tuple[bool, str]:
    """Is the Exudyn quarter car usable? A 2 s smoke run of the MB1 car with FDA.

    Returns (usable, reason): the reason is the exception's first line when not.
    """
    try:
        h = 1e-3
        t = np.arange(2001) * h
        u = 1e-3 * np.sin(2 * np.pi * 1.0 * t)
        m = Q.build_quarter_car("mb1", base_fda("mb1", 50))
        Q.simulate(m, u, h)
        zc = m.builder.stored("carbody_z")
        zp = m.builder.stored("plunger_z")
        acc = m.builder.stored("carbody_acc")
        if not (np.all(np.isfinite(zc)) and np.all(np.isfinite(zp)) and np.all(np.isfinite(acc))):
            return False, "smoke run gave non-finite values"
        if zc.shape[0] < 1000:
            return False, f"smoke run stored only {zc.shape[0]} samples"
        return True, "Exudyn quarter car (ngt_fullcar.model.quarter_car) usable"
    except Exception as exc:  # noqa: BLE001 - any failure means "not usable"
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        return False, f"Exudyn quarter car not usable: {type(exc).__name__}: {msg}"


class _Inputs:
    """Rail input u(t_k) per (excitation, seed), cached."""

    def __init__(self, cfg: DesignMethodConfig):
        self.cfg = cfg
        self._cache = {}

    def get(self, exc: SpectrumBand, seed: int) -> np.ndarray:
        key = (exc.key, seed)
        if key not in self._cache:
            c = self.cfg
            n = int(round(c.duration_s / c.step_s))
            x = c.speed * c.step_s * np.arange(n + 1)
            self._cache[key] = random_profile(x, exc.psd, exc.lambda_min, exc.lambda_max, seed)
        return self._cache[key]


def nonlinear_run(car: str, fda: FDAParams | None, u: np.ndarray, step: float,
                  settle: float) -> dict:
    """One Exudyn quarter-car run; statistics over t >= ``settle``.

    Returns rms car-body acceleration [m/s^2] and displacement [m] (about the
    mean), and for an FDA X = sqrt(2) rms(z_pi - z_c) [m] (mean removed) and
    max |z_pi - z_c - mean| [m].

    Parameters
    ----------
    car : str
        The quarter car: "mb1" (Manchester benchmark 1) or "ngt".
    fda : FDAParams or None
        The FDA; None: the conventional car.
    u : numpy.ndarray
        Rail input [m] at t_k = k ``step``.
    step : float
        Time step [s].
    settle : float
        Start of the evaluation window [s].
    """
    m = Q.build_quarter_car(car, fda)
    Q.simulate(m, u, step)
    zc = m.builder.stored("carbody_z")
    acc = m.builder.stored("carbody_acc")
    sel = zc[:, 0] >= settle - 0.5 * step
    z = zc[sel, -1] - zc[sel, -1].mean()
    a = acc[sel, -1]
    out = {"rms_acc_m_s2": float(np.sqrt(np.mean(a * a))),
           "rms_z_m": float(np.sqrt(np.mean(z * z)))}
    if fda is not None:
        zp = m.builder.stored("plunger_z")
        s = zp[sel, -1] - zc[sel, -1]
        s = s - s.mean()
        out["X_m"] = float(math.sqrt(2.0) * np.sqrt(np.mean(s * s)))
        out["s_rel_max_m"] = float(np.max(np.abs(s)))
    return out


def nonlinear_mean(car, fda, exc, cfg, inputs) -> dict:
    """Seed mean of ``nonlinear_run`` (and the per-seed values).

    Parameters
    ----------
    car : str
        The quarter car: "mb1" (Manchester benchmark 1) or "ngt".
    fda : FDAParams or None
        The FDA; None: the conventional car.
    exc : SpectrumBand
        The excitation.
    cfg : DesignMethodConfig
        The scenario's settings (seeds, step and settling time).
    inputs : _Inputs
        The cached rail inputs per excitation and seed.
    """
    runs = [nonlinear_run(car, fda, inputs.get(exc, s), cfg.step_s, cfg.settle_s)
            for s in cfg.seeds]
    out = {k: float(np.mean([r[k] for r in runs])) for k in runs[0]}
    out["per_seed"] = runs
    return out


# ==========================================================================
# quasi-linear pieces
# ==========================================================================

def quasi_linear_stats(car: str, fda: FDAParams | None, exc: SpectrumBand, speed: float,
                       n: int = 1500) -> dict:
    """Frequency-domain rms of the car body (and X) with X solved self-consistently.

    Parameters
    ----------
    car : str
        The quarter car: "mb1" (Manchester benchmark 1) or "ngt".
    fda : FDAParams or None
        The FDA; None: the conventional car (no X).
    exc : SpectrumBand
        The excitation (spectrum and wavelength band).
    speed : float
        [m/s].
    n : int
        Grid points of the rms integrals (``linear.rms_from_psd``).
    """
    data = L.quarter_car_data(car)
    psd = exc.psd_func()
    if fda is None:
        s, X = D.quarter_car_system(data, None), None
    else:
        X = D.random_amplitude(data, fda, psd, speed, exc.lambda_min, exc.lambda_max, n=n)
        s = D.quarter_car_system(data, fda, X)
    out = {}
    for kind, key in (("acceleration", "rms_acc_m_s2"), ("displacement", "rms_z_m")):
        h = lambda w, kind=kind: L.output_response(s, w, "z_c", kind)[:, 0]  # noqa: E731
        out[key] = float(L.rms_from_psd(h, psd, speed, exc.lambda_min, exc.lambda_max, n))
    if X is not None:
        out["X_m"] = float(X)
    return out


def consistent_design(car: str, alpha: float, x_of_k, x0: float, cfg: DesignMethodConfig
                      ) -> dict:
    """Fixed point of the study's loop: X -> tune k_pi(X) -> X(k_pi) -> ...

    ``x_of_k(fda)`` returns the amplitude for an FDA with that k_pi (a quasi-linear
    estimate or a nonlinear run). Stops when X changes by less than cfg.x_rtol.

    Parameters
    ----------
    car : str
        The quarter car: "mb1" (Manchester benchmark 1) or "ngt".
    alpha : float
        The FDA's area ratio.
    x_of_k : callable
        FDAParams -> amplitude X [m].
    x0 : float
        The start value of X [m].
    cfg : DesignMethodConfig
        The scenario's settings (max_iter, x_rtol).
    """
    data = L.quarter_car_data(car)
    X, hist = x0, []
    converged = False
    for _ in range(cfg.max_iter):
        res = D.tune_k_pi(data, base_fda(car, alpha), X)
        X_new = float(x_of_k(res.fda))
        hist.append({"X_in_m": X, "k_pi_N_m": res.k_pi, "X_out_m": X_new})
        if abs(X_new - X) <= cfg.x_rtol * X:
            X = X_new
            converged = True
            break
        X = X_new
    res = D.tune_k_pi(data, base_fda(car, alpha), X)
    return {"X_m": X, "k_pi_N_m": res.k_pi, "valley_ratio": res.valley_ratio,
            "converged": converged, "iterations": hist}


# ==========================================================================
# the scenario
# ==========================================================================

def _pct(a, b):
    return 100.0 * (a / b - 1.0)


def tuned_table(cfg: DesignMethodConfig, nl_ok: bool, inputs: _Inputs) -> list[dict]:
    """Item 1: tuned k_pi per car and alpha, for the three sources of X.

    Parameters
    ----------
    cfg : DesignMethodConfig
        The scenario's settings.
    nl_ok : bool
        Whether the Exudyn quarter car is usable (else quasi-linear only).
    inputs : _Inputs
        The cached rail inputs per excitation and seed.
    """
    rows = []
    for car, alphas in cfg.alphas.items():
        data = L.quarter_car_data(car)
        for al in alphas:
            f = base_fda(car, al)
            r_d = D.tune_k_pi(data, f, STUDY_X, kind="displacement")
            r_a = D.tune_k_pi(data, f, STUDY_X, kind="acceleration")
            k_st = STUDY_K_PI.get((car, int(al)))
            row = {"car": car, "alpha": float(al), "k_pi_study_N_m": k_st,
                   "X_study_m": STUDY_X,
                   "k_pi_X_study_N_m": r_d.k_pi,
                   "diff_X_study_pct": _pct(r_d.k_pi, k_st) if k_st else None,
                   "k_pi_X_study_acc_N_m": r_a.k_pi,
                   "diff_X_study_acc_pct": _pct(r_a.k_pi, k_st) if k_st else None,
                   "valley_ratio_X_study": r_d.valley_ratio,
                   "peak_reduction_X_study": r_d.peak_reduction,
                   "tuning_frequency_Hz": r_d.fda.tuning_frequency,
                   "by_excitation": {}}
            for exc in _excitations(cfg):
                ql = consistent_design(
                    car, al, lambda fd, exc=exc: D.random_amplitude(
                        data, fd, exc.psd_func(), cfg.speed, exc.lambda_min, exc.lambda_max),
                    STUDY_X, cfg)
                ent = {"quasi_linear": ql}
                if nl_ok:
                    ent["nonlinear"] = consistent_design(
                        car, al, lambda fd, exc=exc: nonlinear_mean(car, fd, exc, cfg,
                                                                    inputs)["X_m"],
                        STUDY_X, cfg)
                row["by_excitation"][exc.key] = ent
            rows.append(row)
    return rows


def _excitations(cfg) -> list[SpectrumBand]:
    return [e for e in EXCITATIONS if e.key in cfg.excitations]


def alpha_iteration(cfg: DesignMethodConfig) -> dict:
    """Item 3: the alpha iteration with X = 1.5 mm for both cars."""
    out = {}
    for car in cfg.alphas:
        data = L.quarter_car_data(car)
        res = D.design_fda(data, base_fda(car, 50), STUDY_X, alphas=cfg.iteration_alphas,
                           valley_ratio=cfg.valley_ratio)
        out[car] = {"criterion": res.criterion,
                    "chosen_alpha": res.chosen.fda.alpha if res.chosen else None,
                    "steps": [{"alpha": s.fda.alpha, "k_pi_N_m": s.k_pi,
                               "peak": s.peak_height, "conventional_peak":
                               s.conventional_peak.height, "peak_reduction": s.peak_reduction,
                               "valley_ratio": s.valley_ratio, "merged": s.merged,
                               "peak_freqs_Hz": [p.freq_hz for p in s.peaks]}
                              for s in res.steps]}
    return out


def kpi_sweep(cfg: DesignMethodConfig, nl_ok: bool, inputs: _Inputs, tuned: list[dict]
              ) -> dict:
    """Item 4: rms car body vs k_pi (Fig. 4.19), nonlinear and quasi-linear.

    Parameters
    ----------
    cfg : DesignMethodConfig
        The scenario's settings.
    nl_ok : bool
        Whether the Exudyn quarter car is usable (else quasi-linear only).
    inputs : _Inputs
        The cached rail inputs per excitation and seed.
    tuned : list of dict
        The rows of ``tuned_table``.
    """
    out = {}
    for car in cfg.alphas:
        al = SWEEP_ALPHA[car]
        if al not in cfg.alphas[car]:
            al = cfg.alphas[car][0]
        row = next(r for r in tuned if r["car"] == car and r["alpha"] == al)
        marks = [row["k_pi_X_study_N_m"]] + ([row["k_pi_study_N_m"]] if row["k_pi_study_N_m"]
                                             else [])
        ks = np.unique(np.round(np.concatenate([np.geomspace(*cfg.k_range, cfg.n_k), marks]),
                                1))
        car_out = {"alpha": al, "k_pi_N_m": ks.tolist(), "k_pi_marks": {
            "tuned_X_study": row["k_pi_X_study_N_m"], "study": row["k_pi_study_N_m"]},
            "by_excitation": {}}
        for exc in _excitations(cfg):
            be = row["by_excitation"][exc.key]
            ent = {"quasi_linear": {"conventional": quasi_linear_stats(car, None, exc, cfg.speed)},
                   "k_pi_tuned_quasi_linear_X": be["quasi_linear"]["k_pi_N_m"]}
            ql = [quasi_linear_stats(car, replace(base_fda(car, al), k_pi=float(k)), exc,
                                     cfg.speed) for k in ks]
            for key in ("rms_acc_m_s2", "rms_z_m", "X_m"):
                ent["quasi_linear"][key] = [r[key] for r in ql]
            if nl_ok:
                ent["k_pi_tuned_nonlinear_X"] = be["nonlinear"]["k_pi_N_m"]
                conv = nonlinear_mean(car, None, exc, cfg, inputs)
                runs = [nonlinear_mean(car, replace(base_fda(car, al), k_pi=float(k)), exc,
                                       cfg, inputs) for k in ks]
                nl = {"conventional": {k: v for k, v in conv.items() if k != "per_seed"}}
                for key in ("rms_acc_m_s2", "rms_z_m", "X_m"):
                    nl[key] = [r[key] for r in runs]
                ent["nonlinear"] = nl
            for meth in ("quasi_linear", "nonlinear"):
                if meth in ent:
                    m = ent[meth]
                    for key in ("rms_acc_m_s2", "rms_z_m"):
                        i = int(np.argmin(m[key]))
                        m[f"k_min_{key}"] = float(ks[i])
                        m[f"min_{key}"] = float(m[key][i])
                        loc = np.where(ks <= LOCAL_K_MAX)[0]
                        j = int(loc[np.argmin(np.asarray(m[key])[loc])]) if loc.size else i
                        m[f"k_local_min_{key}"] = float(ks[j])
            car_out["by_excitation"][exc.key] = ent
        out[car] = car_out
    return out


def study_rms_table(cfg: DesignMethodConfig, nl_ok: bool, inputs: _Inputs) -> list[dict]:
    """Item 5: Tables 4.7 / 4.12, conventional vs FDA at the study's k_pi.

    Parameters
    ----------
    cfg : DesignMethodConfig
        The scenario's settings.
    nl_ok : bool
        Whether the Exudyn quarter car is usable (else quasi-linear only).
    inputs : _Inputs
        The cached rail inputs per excitation and seed.
    """
    rows = []
    for car, (conv_st, fda_st) in STUDY_RMS_ACC.items():
        if car not in cfg.alphas:
            continue
        for exc in _excitations(cfg):
            conv = {"quasi_linear": quasi_linear_stats(car, None, exc, cfg.speed)}
            if nl_ok:
                conv["nonlinear"] = nonlinear_mean(car, None, exc, cfg, inputs)
            for al, rms_st in fda_st.items():
                f = base_fda(car, al)
                ent = {"car": car, "alpha": float(al), "k_pi_N_m": f.k_pi,
                       "excitation": exc.key, "study_conventional_m_s2": conv_st,
                       "study_fda_m_s2": rms_st, "study_change_pct": _pct(rms_st, conv_st)}
                for meth in conv:
                    r = (quasi_linear_stats(car, f, exc, cfg.speed) if meth == "quasi_linear"
                         else nonlinear_mean(car, f, exc, cfg, inputs))
                    ent[meth] = {"conventional_m_s2": conv[meth]["rms_acc_m_s2"],
                                 "fda_m_s2": r["rms_acc_m_s2"],
                                 "change_pct": _pct(r["rms_acc_m_s2"],
                                                    conv[meth]["rms_acc_m_s2"]),
                                 "conventional_z_m": conv[meth]["rms_z_m"],
                                 "fda_z_m": r["rms_z_m"],
                                 "change_z_pct": _pct(r["rms_z_m"], conv[meth]["rms_z_m"]),
                                 "X_m": r.get("X_m")}
                rows.append(ent)
    return rows


def transfer_curves(cfg: DesignMethodConfig, tuned: list[dict]) -> dict:
    """Item 2: |z_c/z_0| curves (conventional, equal-peak FDA, k_pi x 0.5 and x 2)."""
    f = np.linspace(0.05, 5.0, 1000)
    w = 2 * np.pi * f
    out = {"f_Hz": f.tolist(), "X_m": STUDY_X, "cars": {}}
    for car in cfg.alphas:
        data = L.quarter_car_data(car)
        conv = D.carbody_magnitude(D.quarter_car_system(data, None), w)
        cur = {"conventional": conv.tolist(), "alphas": {}}
        for row in (r for r in tuned if r["car"] == car):
            k = row["k_pi_X_study_N_m"]
            al = row["alpha"]
            c = {}
            for lab, kk in (("k_x0.5", 0.5 * k), ("equal_peak", k), ("k_x2", 2.0 * k)):
                s = D.quarter_car_system(data, replace(base_fda(car, al), k_pi=kk), STUDY_X)
                c[lab] = {"k_pi_N_m": kk, "mag": D.carbody_magnitude(s, w).tolist()}
            cur["alphas"][str(int(al))] = c
        out["cars"][car] = cur
    return out


# ==========================================================================
# plots and report
# ==========================================================================











def compute(cfg: DesignMethodConfig | None = None, progress: bool = False,
            command: str = "ngt-fullcar design --scenario") -> Result:
    """Run the scenario; the result holds every table and curve (no files are written).

    Parameters
    ----------
    cfg : DesignMethodConfig or None
        The settings; None: the defaults (the full run).
    progress : bool
        Print a line at each stage.
    command : str
        The command line recorded in the result's meta.
    """
    cfg = cfg or DesignMethodConfig()
    cfg.validate()
    t0 = time.perf_counter()
    if cfg.nonlinear is False:
        nl_ok, reason = False, "switched off by the caller"
    else:
        nl_ok, reason = nonlinear_status()
        if cfg.nonlinear and not nl_ok:
            raise ParameterError(reason)
    say = (lambda m: print(m, flush=True)) if progress else (lambda m: None)
    say(f"nonlinear quarter car: {reason}")
    inputs = _Inputs(cfg)
    say("tuning k_pi (table 4.6 / 4.11) ...")
    tuned = tuned_table(cfg, nl_ok, inputs)
    say("alpha iteration ...")
    it = alpha_iteration(cfg)
    say("Tables 4.7 / 4.12 ...")
    srms = study_rms_table(cfg, nl_ok, inputs)
    say("k_pi sweep ...")
    sweep = kpi_sweep(cfg, nl_ok, inputs, tuned)
    tf = transfer_curves(cfg, tuned)
    c = asdict(cfg)
    c["seeds"] = list(cfg.seeds)
    c["alphas"] = {k: list(v) for k, v in cfg.alphas.items()}
    data = {"config": c,
            "nonlinear": {"used": nl_ok, "reason": reason,
                          "x_definition": "X = sqrt(2) * rms(z_pi - z_c), mean removed"},
            "X_study_m": STUDY_X,
            "excitations": {e.key: {"psd": e.psd, "lambda_min_m": e.lambda_min,
                                    "lambda_max_m": e.lambda_max} for e in _excitations(cfg)},
            "tuned_k_pi": tuned, "alpha_iteration": it, "study_rms": srms,
            "kpi_sweep": sweep, "transfer_functions": tf, "plots": []}
    meta = {"command": command, "wall_time_s": time.perf_counter() - t0, "plots": cfg.plots}
    return Result("design_method", data, meta)

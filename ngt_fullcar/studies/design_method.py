"""The study's FDA design method (Fig. 4.4) on the quarter cars: Tables 4.6 and 4.11.

What this study does (issue 4, items 5 and 6):

1. **Tuned k_pi beside the study's tables.** Den Hartog equal-peak tuning of the
   car-body transfer function |z_c / z_0| (:func:`ngt_fullcar.design.tune_k_pi`)
   for the Manchester benchmark 1 quarter car (Table 4.6: alpha 10/20/50/100 ->
   2320/4200/10300/21500 N/m) and the NGT quarter car (Table 4.11: alpha 50 ->
   6700 N/m), with three choices of the amplitude X of z_pi - z_c that sets the
   equivalent damping c_fda(w) = 8/(3 pi) C_q w X:

   * the study's X = 1.5 mm (section 4.3.2, read from its alpha = 10 Dymola run);
   * the quasi-linear estimate (:func:`ngt_fullcar.design.random_amplitude`),
     iterated with the tuning until X and k_pi agree;
   * the nonlinear estimate: X = sqrt(2) rms(z_pi - z_c) of an Exudyn time
     simulation of the FDA quarter car (:mod:`ngt_fullcar.model.quarter_car`),
     iterated with the tuning in the same way (the study's Fig. 4.4 loop).

2. **Transfer functions** like the study's Fig. 4.10-4.13: |z_c/z_0| without FDA,
   with the equal-peak FDA, and with k_pi x 0.5 and x 2.
3. **The alpha iteration** (:func:`ngt_fullcar.design.design_fda`).
4. **The k_pi sweep** like the study's Fig. 4.19: rms car-body displacement and
   acceleration against k_pi, from nonlinear Exudyn time simulations (if the
   Exudyn quarter car is usable; otherwise quasi-linear only, which the outputs
   then say), beside the quasi-linear frequency-domain sweep with X solved
   self-consistently at every k_pi.
5. **Table 4.7 / 4.12**: rms car-body acceleration, conventional vs FDA at the
   study's k_pi, nonlinear.

Excitation of the quarter-car runs: the study used 120 km/h, 50 s and "a standard
German track" PSD (section 4.3.1) without giving level or band. The ERRI B176
vertical rows are the German high-speed spectrum (REFERENCE.md section 5). We use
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
from pathlib import Path

import numpy as np

from .. import design as D
from .. import linear as L
from ..fda import FDAParams, preset
from ..io import atomic_write_json, atomic_write_text
from ..parameters import ParameterError, check_positive

#: the study's tuned k_pi [N/m]: Table 4.6 (Manchester benchmark 1) and Table 4.11 (NGT)
STUDY_K_PI = {("mb1", 10): 2320.0, ("mb1", 20): 4200.0, ("mb1", 50): 10300.0,
              ("mb1", 100): 21500.0, ("ngt", 50): 6700.0}
#: the study's amplitude X of z_pi - z_c [m] (section 4.3.2, from its alpha = 10 run)
STUDY_X = 0.0015
#: the study's rms car-body acceleration [m/s^2]: conventional, and FDA per alpha
#: (Table 4.7 Manchester benchmark 1, Table 4.12 NGT)
STUDY_RMS_ACC = {"mb1": (0.0291, {50: 0.0281, 100: 0.0278}), "ngt": (0.0395, {50: 0.0380})}
#: the alphas of the study's tables per car
STUDY_ALPHAS = {"mb1": (10, 20, 50, 100), "ngt": (50,)}
#: the alpha the study verified by the k_pi sweep (Fig. 4.19) and the NGT design
SWEEP_ALPHA = {"mb1": 50, "ngt": 50}
#: upper end of the "car-body-mode" part of the k_pi sweep [N/m] (absorber frequency
#: below about 3.4 Hz for m_eff ~ 215 kg)
LOCAL_K_MAX = 1e5
CAR_NAMES = {"mb1": "Manchester benchmark 1 (Table 4.3)", "ngt": "NGT quarter car (Table 4.10)"}


def car_data(car: str) -> L.RailQuarterCar:
    """The quarter-car data set: ``mb1`` (Table 4.3) or ``ngt`` (Table 4.10)."""
    if car == "mb1":
        return L.manchester_benchmark_1_quarter()
    if car == "ngt":
        return L.ngt_quarter_car()
    raise ParameterError(f"car = {car!r} is not allowed: must be one of mb1, ngt")


def base_fda(car: str, alpha: float) -> FDAParams:
    """The study's quarter-car FDA geometry (Table 4.5: S 0.732, R 0.071, beta 0.72,
    m_pi 0.2 kg, rho 880) at area ratio ``alpha``; k_pi = the study's value if any."""
    base = preset("ngt-quarter" if car == "ngt" else "mb1-alpha50")
    k = STUDY_K_PI.get((car, int(alpha)) if float(alpha).is_integer() else None, base.k_pi)
    return replace(base, alpha=float(alpha), k_pi=float(k))


@dataclass(frozen=True)
class Excitation:
    """Quarter-car excitation: ERRI B176 spectrum ``psd`` in a wavelength band."""

    key: str
    psd: str
    lambda_min: float
    lambda_max: float

    @property
    def label(self) -> str:
        return f"ERRI {self.psd}, {self.lambda_min:g}-{self.lambda_max:g} m"

    def psd_func(self):
        from ..track.psd import erri_psd
        return lambda Om: erri_psd(self.psd, Om)


EXCITATIONS = (Excitation("low_3_25m", "vertical-low", 3.0, 25.0),
               Excitation("low_3_150m", "vertical-low", 3.0, 150.0))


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
        from ..model import quarter_car as Q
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

    def get(self, exc: Excitation, seed: int) -> np.ndarray:
        key = (exc.key, seed)
        if key not in self._cache:
            from ..track.irregularities import random_profile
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
    """
    from ..model import quarter_car as Q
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
    """Seed mean of :func:`nonlinear_run` (and the per-seed values)."""
    runs = [nonlinear_run(car, fda, inputs.get(exc, s), cfg.step_s, cfg.settle_s)
            for s in cfg.seeds]
    out = {k: float(np.mean([r[k] for r in runs])) for k in runs[0]}
    out["per_seed"] = runs
    return out


# ==========================================================================
# quasi-linear pieces
# ==========================================================================

def quasi_linear_stats(car: str, fda: FDAParams | None, exc: Excitation, speed: float,
                       n: int = 1500) -> dict:
    """Frequency-domain rms of the car body (and X) with X solved self-consistently."""
    data = car_data(car)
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
    """
    data = car_data(car)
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
    """Item 1: tuned k_pi per car and alpha, for the three sources of X."""
    rows = []
    for car, alphas in cfg.alphas.items():
        data = car_data(car)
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


def _excitations(cfg) -> list[Excitation]:
    return [e for e in EXCITATIONS if e.key in cfg.excitations]


def alpha_iteration(cfg: DesignMethodConfig) -> dict:
    """Item 3: the alpha iteration with X = 1.5 mm for both cars."""
    out = {}
    for car in cfg.alphas:
        data = car_data(car)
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
    """Item 4: rms car body vs k_pi (Fig. 4.19), nonlinear and quasi-linear."""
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
    """Item 5: Tables 4.7 / 4.12, conventional vs FDA at the study's k_pi."""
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
        data = car_data(car)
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

def _plots(res: dict, out_dir: Path) -> list[Path]:
    from ..report import _plt, _save
    plt = _plt()
    files = []
    tc = res["transfer_functions"]
    f = np.asarray(tc["f_Hz"])
    for car, cur in tc["cars"].items():
        als = list(cur["alphas"])
        ncol = 2 if len(als) > 1 else 1
        nrow = math.ceil(len(als) / ncol)
        fig, axes = plt.subplots(nrow, ncol, figsize=(5.5 * ncol, 3.8 * nrow), squeeze=False)
        for ax, al in zip(axes.flat, als):
            c = cur["alphas"][al]
            ax.plot(f, cur["conventional"], "k-", lw=1.5, label="conventional (no FDA)")
            ax.plot(f, c["equal_peak"]["mag"], "C3-", lw=1.8,
                    label=f"FDA, equal peaks k_pi = {c['equal_peak']['k_pi_N_m']:.0f} N/m")
            ax.plot(f, c["k_x0.5"]["mag"], "C0--", lw=1,
                    label=f"FDA, k_pi = {c['k_x0.5']['k_pi_N_m']:.0f} N/m (x0.5)")
            ax.plot(f, c["k_x2"]["mag"], "C2--", lw=1,
                    label=f"FDA, k_pi = {c['k_x2']['k_pi_N_m']:.0f} N/m (x2)")
            ax.set_title(f"area ratio alpha = {al}, X = {tc['X_m'] * 1e3:g} mm")
            ax.set_xlabel("frequency f [Hz]")
            ax.set_ylabel("|z_c / z_0| [m/m]")
            ax.set_xlim(0, f[-1])
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        for ax in list(axes.flat)[len(als):]:
            ax.axis("off")
        fig.suptitle(f"Car-body transfer function, {CAR_NAMES[car]}, track B, linearized FDA")
        fig.tight_layout()
        files.append(out_dir / f"transfer_{car}.png")
        _save(fig, files[-1])

    for car, sw in res["kpi_sweep"].items():
        ks = np.asarray(sw["k_pi_N_m"])
        excs = list(sw["by_excitation"])
        fig, axes = plt.subplots(2, len(excs), figsize=(5.8 * len(excs), 7.2), squeeze=False)
        for j, ek in enumerate(excs):
            ent = sw["by_excitation"][ek]
            for i, (key, ylab, scale) in enumerate((("rms_z_m", "rms car-body displacement [mm]",
                                                     1e3),
                                                    ("rms_acc_m_s2",
                                                     "rms car-body acceleration [m/s$^2$]", 1))):
                ax = axes[i, j]
                if "nonlinear" in ent:
                    nl = ent["nonlinear"]
                    ax.semilogx(ks, np.asarray(nl[key]) * scale, "o-", color="C3", ms=4,
                                label="FDA, nonlinear (Exudyn), seed mean")
                    ax.axhline(nl["conventional"][key] * scale, color="C3", ls="--", lw=1,
                               label="conventional, nonlinear")
                ql = ent["quasi_linear"]
                ax.semilogx(ks, np.asarray(ql[key]) * scale, "s-", color="C0", ms=3, lw=1,
                            label="FDA, quasi-linear (X self-consistent)")
                ax.axhline(ql["conventional"][key] * scale, color="C0", ls=":", lw=1,
                           label="conventional, linear")
                for kk, st, lab in ((sw["k_pi_marks"]["tuned_X_study"], "k", "tuned, X = 1.5 mm"),
                                    (sw["k_pi_marks"]["study"], "m", "study's k_pi"),
                                    (ent.get("k_pi_tuned_nonlinear_X"), "C3",
                                     "tuned, X from nonlinear run")):
                    if kk:
                        ax.axvline(kk, color=st, lw=0.8, ls="-.", label=lab)
                ax.set_xlabel("plunger spring k_pi [N/m]")
                ax.set_ylabel(ylab)
                ax.grid(alpha=0.3, which="both")
                if i == 0:
                    ax.set_title(_exc_label(ek))
                if i == 0 and j == 0:
                    ax.legend(fontsize=7)
        fig.suptitle(f"k_pi sweep (study's Fig. 4.19), {CAR_NAMES[car]}, alpha {sw['alpha']:g}, "
                     f"{res['config']['speed_kmh']:g} km/h")
        fig.tight_layout()
        files.append(out_dir / f"kpi_sweep_{car}.png")
        _save(fig, files[-1])

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for car, it in res["alpha_iteration"].items():
        al = [s["alpha"] for s in it["steps"]]
        axes[0].semilogx(al, [s["valley_ratio"] for s in it["steps"]], "o-", label=CAR_NAMES[car])
        axes[1].semilogx(al, [1 - s["peak_reduction"] for s in it["steps"]], "o-",
                         label=CAR_NAMES[car])
    axes[0].axhline(res["config"]["valley_ratio"], color="k", ls="--", lw=1,
                    label="acceptance criterion")
    axes[0].set_ylabel("valley / peak of |z_c/z_0| [-]")
    axes[1].set_ylabel("equal-peak height / conventional peak [-]")
    for ax in axes:
        ax.set_xlabel("area ratio alpha [-]")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.suptitle(f"Alpha iteration (Fig. 4.4), X = {STUDY_X * 1e3:g} mm")
    fig.tight_layout()
    files.append(out_dir / "alpha_iteration.png")
    _save(fig, files[-1])
    return files


def _exc_label(key: str) -> str:
    return next(e.label for e in EXCITATIONS if e.key == key)


def _f(x, fmt=".4g"):
    return "-" if x is None else format(x, fmt)


def markdown(res: dict) -> str:
    """The results page."""
    cfg = res["config"]
    nl = res["nonlinear"]["used"]
    md = ["# FDA design method (the study's Fig. 4.4) on the quarter cars", "",
          f"Generated by `python scenarios/design_method.py` (`ngt-fullcar design --scenario`) "
          f"in {res['wall_time_s']:.0f} s. Data: `design_method.json`, plots: `design/`.", "",
          "## Amplitude X and method", "",
          f"* Nonlinear time simulations: **{'yes' if nl else 'no'}** "
          f"({res['nonlinear']['reason']}).",
          f"* X used for the headline tuning: the study's **{STUDY_X * 1e3:g} mm** (section "
          "4.3.2: read from its alpha = 10 Dymola run). Beside it, X from our own runs: the "
          "quasi-linear estimate (`design.random_amplitude`, X = sqrt(2) sigma_rel) and"
          + (" the nonlinear Exudyn quarter car (X = sqrt(2) rms(z_pi - z_c) over "
             f"{cfg['settle_s']:g}-{cfg['duration_s']:g} s, mean of seeds {cfg['seeds']})"
             if nl else " (no nonlinear run: the Exudyn quarter car was not usable)")
          + ", each iterated with the tuning until X changes by < "
          f"{cfg['x_rtol'] * 100:g} % (the loop of Fig. 4.4).",
          f"* Excitation of the runs: {cfg['speed_kmh']:g} km/h, {cfg['duration_s']:g} s, "
          + "; ".join(_exc_label(k) for k in cfg["excitations"]) + ". The study's \"standard "
          "German track\" is the spectrum of the ERRI vertical rows; its level and band are not "
          "stated.",
          "* Tuned transfer function: |z_c/z_0| (the study's Fig. 4.10-4.13), track model B, "
          "rigid wheel-rail contact (as the Dymola model).", ""]

    md += ["## Tuned k_pi beside Tables 4.6 and 4.11", "",
           "| car | alpha | study k_pi [N/m] | ours, X = 1.5 mm [N/m] | diff | ours on z_c'' "
           "[N/m] | valley/peak | " + " | ".join(
               f"{k}: X ql [mm] / k_pi [N/m]" + (f" | {k}: X nl [mm] / k_pi [N/m]" if nl else "")
               for k in cfg["excitations"]) + " |",
           "|---" * (7 + len(cfg["excitations"]) * (2 if nl else 1)) + "|"]
    for r in res["tuned_k_pi"]:
        cells = [r["car"], f"{r['alpha']:g}", _f(r["k_pi_study_N_m"], ".0f"),
                 f"{r['k_pi_X_study_N_m']:.0f}",
                 "-" if r["diff_X_study_pct"] is None else f"{r['diff_X_study_pct']:+.1f} %",
                 f"{r['k_pi_X_study_acc_N_m']:.0f}", f"{r['valley_ratio_X_study']:.3f}"]
        for k in cfg["excitations"]:
            e = r["by_excitation"][k]
            for meth in ("quasi_linear", "nonlinear") if nl else ("quasi_linear",):
                d = e[meth]
                cells.append(f"{d['X_m'] * 1e3:.2f} / {d['k_pi_N_m']:.0f}"
                             + ("" if d["converged"] else " (not converged)"))
        md.append("| " + " | ".join(cells) + " |")
    mb = [r for r in res["tuned_k_pi"] if r["car"] == "mb1" and r["diff_X_study_pct"] is not None]
    ng = [r for r in res["tuned_k_pi"] if r["car"] == "ngt"]
    md += [""]
    if mb:
        md.append(f"With the study's X, the equal-peak k_pi reproduces Table 4.6 within "
                  f"{max(abs(r['diff_X_study_pct']) for r in mb):.1f} % for every alpha; ")
    if ng:
        r = ng[0]
        md[-1:] = [(md[-1] if mb else "") +
                   f"for NGT it is {r['diff_X_study_pct']:+.1f} % from Table 4.11 on |z_c/z_0| and "
                   f"{r['diff_X_study_acc_pct']:+.1f} % on the acceleration (the study gives no X "
                   "for NGT). X from our own runs is larger than 1.5 mm wherever the band "
                   "reaches the car-body mode, and a larger X (more damping) moves the "
                   "equal-peak k_pi; the table shows by how much."]
    md.append("")

    md += ["## Alpha iteration (X = 1.5 mm)", ""]
    for car, it in res["alpha_iteration"].items():
        md += [f"{CAR_NAMES[car]}: criterion {it['criterion']}; accepted alpha = "
               f"**{_f(it['chosen_alpha'], 'g')}**.", "",
               "| alpha | k_pi [N/m] | peak | conventional peak | peak reduction | valley/peak |",
               "|---|---|---|---|---|---|"]
        for s in it["steps"]:
            md.append(f"| {s['alpha']:g} | {s['k_pi_N_m']:.0f} | {s['peak']:.3f} | "
                      f"{s['conventional_peak']:.3f} | {s['peak_reduction'] * 100:.1f} % | "
                      f"{s['valley_ratio']:.3f}{' (merged)' if s['merged'] else ''} |")
        md.append("")
    md.append("The study stopped at alpha = 100 for the Manchester car and used alpha = 50 for "
              "NGT; the valley/peak criterion is our quantitative reading of its \"smooth "
              "transition with reduced peaks\" (`design.design_fda`).")
    md.append("")

    md += ["## Rms car-body acceleration: Tables 4.7 and 4.12 (study's k_pi)", "",
           "| car | alpha | k_pi [N/m] | excitation | study conv -> FDA [m/s^2] | study change | "
           "quasi-linear conv -> FDA [m/s^2] | change | "
           + ("nonlinear conv -> FDA [m/s^2] | change | nonlinear z change |" if nl else ""),
           "|---" * (8 + (3 if nl else 0)) + "|"]
    for r in res["study_rms"]:
        q = r["quasi_linear"]
        line = (f"| {r['car']} | {r['alpha']:g} | {r['k_pi_N_m']:.0f} | {r['excitation']} | "
                f"{r['study_conventional_m_s2']:.4f} -> {r['study_fda_m_s2']:.4f} | "
                f"{r['study_change_pct']:+.1f} % | {q['conventional_m_s2']:.4f} -> "
                f"{q['fda_m_s2']:.4f} | {q['change_pct']:+.1f} % |")
        if nl:
            n_ = r["nonlinear"]
            line += (f" {n_['conventional_m_s2']:.4f} -> {n_['fda_m_s2']:.4f} | "
                     f"{n_['change_pct']:+.1f} % | {n_['change_z_pct']:+.1f} % |")
        md.append(line)
    md += ["", "Our accelerations are several times the study's for the same spectrum family: "
           "the study's level or band must have been lower (its rms displacement in Fig. 4.19, "
           "about 0.9 mm, is close to ours in the 3-25 m band). The percent change is the "
           "comparable quantity.", ""]

    md += ["## k_pi sweep (the study's Fig. 4.19)", "",
           f"Global minimum over the sweep range, and the lowest point with k_pi <= "
           f"{LOCAL_K_MAX:.0e} N/m (absorber frequency near the car-body mode). \"(end)\" marks "
           "a minimum at the end of the range.", "",
           "| car | alpha | excitation | method | conventional rms z [mm] | k_pi at min rms z "
           "[N/m] | min rms z [mm] | k_pi at min rms acc [N/m] | min rms acc [m/s^2] | "
           f"conventional rms acc [m/s^2] | k_pi <= {LOCAL_K_MAX:.0e}: at min z / at min acc "
           "[N/m] |", "|---" * 11 + "|"]
    for car, sw in res["kpi_sweep"].items():
        ks = sw["k_pi_N_m"]
        for ek, ent in sw["by_excitation"].items():
            for meth in ("nonlinear", "quasi_linear"):
                if meth not in ent:
                    continue
                m = ent[meth]
                end = lambda k: " (end)" if k in (ks[0], ks[-1]) else ""  # noqa: E731
                md.append(f"| {car} | {sw['alpha']:g} | {ek} | {meth.replace('_', '-')} | "
                          f"{m['conventional']['rms_z_m'] * 1e3:.4f} | {m['k_min_rms_z_m']:.0f}"
                          f"{end(m['k_min_rms_z_m'])} | {m['min_rms_z_m'] * 1e3:.4f} | "
                          f"{m['k_min_rms_acc_m_s2']:.0f}{end(m['k_min_rms_acc_m_s2'])} | "
                          f"{m['min_rms_acc_m_s2']:.4f} | "
                          f"{m['conventional']['rms_acc_m_s2']:.4f} | "
                          f"{m['k_local_min_rms_z_m']:.0f}{end(m['k_local_min_rms_z_m'])} / "
                          f"{m['k_local_min_rms_acc_m_s2']:.0f}"
                          f"{end(m['k_local_min_rms_acc_m_s2'])} |")
    md += ["", "Tuned k_pi for comparison: " + "; ".join(
        f"{car} {sw['k_pi_marks']['tuned_X_study']:.0f} N/m with X = 1.5 mm (study "
        f"{sw['k_pi_marks']['study']:.0f})" + "".join(
            f", {ek}: {e['k_pi_tuned_nonlinear_X']:.0f} N/m with the nonlinear X"
            for ek, e in sw["by_excitation"].items() if "k_pi_tuned_nonlinear_X" in e)
        for car, sw in res["kpi_sweep"].items()) + ".", "",
        res["sweep_interpretation"], "",
        "The sweep is not a single valley: the plunger is itself a resonator whose frequency "
        "sqrt(k_pi/m_eff) (m_eff about 215 kg at alpha 50, S 0.732 m) moves through the "
        "excitation band as k_pi grows, so the rms has several local extremes; at the top "
        "of the range (1.2e6 N/m, about 12 Hz) it sits at the upper end of the 120 km/h band. "
        "Only the 3-150 m excitation reaches the car-body mode that the equal-peak design "
        "targets.", ""]
    md += ["## Plots", ""] + [f"* `{p}`" for p in res["plots"]] + [""]
    return "\n".join(md)


def _sweep_interpretation(sweep: dict) -> str:
    parts = []
    for car, sw in sweep.items():
        ks = np.asarray(sw["k_pi_N_m"])
        kt = sw["k_pi_marks"]["tuned_X_study"]
        it = int(np.argmin(np.abs(np.log(ks / kt))))
        for ek, ent in sw["by_excitation"].items():
            meth = "nonlinear" if "nonlinear" in ent else "quasi_linear"
            m = ent[meth]
            conv = m["conventional"]["rms_z_m"]
            z = np.asarray(m["rms_z_m"])
            parts.append(
                f"{car}/{ek} ({meth.replace('_', '-')}): rms z at the tuned k_pi "
                f"{_pct(z[it], conv):+.1f} % vs conventional (sweep range "
                f"{_pct(z.min(), conv):+.1f} to {_pct(z.max(), conv):+.1f} %), lowest at "
                f"k_pi = {m['k_min_rms_z_m']:.0f} N/m = {m['k_min_rms_z_m'] / kt:.2g} x tuned")
    return "; ".join(parts) + "."


def run(out_dir: str | Path = "results", cfg: DesignMethodConfig | None = None,
        progress: bool = False) -> dict:
    """Run the scenario and write ``design_method.md``/``.json`` and ``design/*.png``.

    Returns the results dict (as written to the JSON).
    """
    cfg = cfg or DesignMethodConfig()
    cfg.validate()
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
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
    res = {"config": c,
           "nonlinear": {"used": nl_ok, "reason": reason,
                         "x_definition": "X = sqrt(2) * rms(z_pi - z_c), mean removed"},
           "X_study_m": STUDY_X,
           "excitations": {e.key: {"psd": e.psd, "lambda_min_m": e.lambda_min,
                                   "lambda_max_m": e.lambda_max} for e in _excitations(cfg)},
           "tuned_k_pi": tuned, "alpha_iteration": it, "study_rms": srms,
           "kpi_sweep": sweep, "sweep_interpretation": _sweep_interpretation(sweep),
           "transfer_functions": tf, "plots": []}
    if cfg.plots:
        files = _plots(res, out_dir / "design")
        res["plots"] = [str(p.relative_to(out_dir)) for p in files]
    res["wall_time_s"] = time.perf_counter() - t0
    atomic_write_json(out_dir / "design_method.json", res)
    atomic_write_text(out_dir / "design_method.md", markdown(res))
    say(f"wrote {out_dir / 'design_method.md'} in {res['wall_time_s']:.0f} s")
    return res

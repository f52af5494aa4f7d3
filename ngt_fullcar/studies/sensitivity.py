"""How sensitive the full car's comfort numbers are to the choices the study left open.

The Exudyn full car gives, at 440 km/h with ERRI vertical-high + crosslevel-high
in 3-150 m, rms floor accelerations of 0.31/0.27/0.48 m/s^2 (front/centre/rear)
and Wz ~2.4 at the centre; the study's Table 5.2 has 0.1778 m/s^2 and Wz 1.72
(position not stated). This study quantifies, with the LINEAR full car in the
frequency domain (``ngt_fullcar.linear.full_car``; fast, no time
simulation), how the baseline rms, the Sperling-weighted rms

    a_w^2 = int B_v(f)^2 |H(f)|^2 S(f) df      (comfort.sperling_b)

and Wz = 4.42 a_w^0.3 depend on the wavelength band, the irregularity level, the
car-body inertias, the bogie distance, the secondary damping, the measurement
position and the speed; and, for the five FDA cases of Table 5.1 (quasi-linear,
``ngt_fullcar.linear.fullcar_quasi_linear``), how their reductions depend on
the band. It also states the quasi-static content that the study's numbers imply.

Spectra: one-sided spatial PSDs S(Omega) [m^2/(rad/m)]; the integrals run over
Omega in [2 pi/lambda_max, 2 pi/lambda_min] on a log grid (trapezoid in Omega),
the conventions of ``ngt_fullcar.linear.rms_from_psd``. The vertical profile
is shared by both rails, the crosslevel adds +-0.75 phi; the two are independent.
On the car-body centre line (where the floor points are) the crosslevel gives
exactly nothing (roll is decoupled from bounce and pitch in the symmetric car),
and so does the roll inertia; both are reported to show it.

Outputs (atomic): ``results/sensitivity_linear.md``, ``.json``, ``results/sensitivity/*.png``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import linear as L
from .. import reference
from ..comfort import sperling_b
from ..constants import FDA_CASES, G_ACC, KMH, POSITIONS
from ..errors import ParameterError
from ..fda import preset
from ..parameters import RunSettings, TrackParams, VehicleParams
from ..paramtools import check_choice, check_positive
from ..track.geometry import test_track_3
from ..track.psd import erri_psd
from .base import Result

OUTPUTS = tuple(f"floor_{p}" for p in POSITIONS)
#: the study's Table 5.2 baseline: rms acc z [m/s^2] and Wz (position not stated)
STUDY_RMS = reference.TABLE_5_2["baseline"]["rms"]
STUDY_WZ = reference.TABLE_5_2["baseline"]["wz"]


def wz_from_aw(a_w):
    """Sperling Wz = 4.42 a_w^0.3 (a_w in m/s^2; docs/study.md section 6)."""
    return 4.42 * np.asarray(a_w, float) ** 0.3


def aw_from_wz(wz):
    """The inverse: a_w = (Wz / 4.42)^(1/0.3) [m/s^2]."""
    return (np.asarray(wz, float) / 4.42) ** (1.0 / 0.3)


def floor_spectra(sysm: L.LinearSystem, speed: float, lambda_min: float, lambda_max: float,
                  level: str = "high", n: int = 3000) -> dict:
    """Floor-acceleration spectra of the three positions for vertical + crosslevel input.

    Parameters
    ----------
    sysm : a full car (``ngt_fullcar.linear.full_car``), FDA damping already set
    speed : [m/s]
    lambda_min, lambda_max : wavelength band [m]
    level : "low" or "high" (ERRI B176 vertical-<level> and crosslevel-<level>)
    n : log-grid points in Omega

    Returns
    -------
    dict: ``Omega`` [rad/m], ``f_Hz``, ``S_Omega`` {position: (m/s^2)^2/(rad/m) per
    Omega, vertical + crosslevel}, ``S_crosslevel`` (its crosslevel part), and
    per position ``rms``, ``rms_crosslevel``, ``a_w`` [m/s^2] and ``wz``.
    """
    check_choice("level", level, ("low", "high"))
    check_positive("lambda_min", lambda_min)
    if not lambda_max > lambda_min:
        raise ParameterError(f"lambda_max = {lambda_max!r} is not allowed: must be > "
                             f"lambda_min = {lambda_min!r}")
    Om = np.geomspace(2 * np.pi / lambda_max, 2 * np.pi / lambda_min, n)
    w = speed * Om
    f = w / (2 * np.pi)
    Hv = L.profile_transfer(sysm, w, speed, list(OUTPUTS), "acceleration", "vertical")
    Hc = L.profile_transfer(sysm, w, speed, list(OUTPUTS), "acceleration", "crosslevel")
    Sv = erri_psd(f"vertical-{level}", Om)
    Sc = erri_psd(f"crosslevel-{level}", Om)
    B2 = sperling_b(f, "vertical") ** 2
    out = {"Omega": Om, "f_Hz": f, "S_Omega": {}, "S_crosslevel": {}}
    for k, p in enumerate(POSITIONS):
        sc = np.abs(Hc[:, k]) ** 2 * Sc
        s = np.abs(Hv[:, k]) ** 2 * Sv + sc
        out["S_Omega"][p], out["S_crosslevel"][p] = s, sc
        aw = math.sqrt(np.trapezoid(B2 * s, Om))
        out[p] = {"rms": math.sqrt(np.trapezoid(s, Om)),
                  "rms_crosslevel": math.sqrt(np.trapezoid(sc, Om)),
                  "a_w": aw, "wz": float(wz_from_aw(aw))}
    return out


def psd_per_hz(spec: dict, position: str, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """(f [Hz], one-sided temporal PSD [(m/s^2)^2/Hz]) of a position: S_f = S_Omega 2 pi / v.

    Parameters
    ----------
    spec : dict
        Floor spectra (``floor_spectra``).
    position : str
        "front", "centre" or "rear".
    speed : float
        The speed of the spectra [m/s].
    """
    return spec["f_Hz"], spec["S_Omega"][position] * 2 * np.pi / speed


def _stats(spec: dict) -> dict:
    return {p: {k: float(v) for k, v in spec[p].items()} for p in POSITIONS}


class SensitivityConfig:
    """Grid of the study (defaults: the brief's; tests pass coarse ones)."""

    def __init__(self, speed_kmh: float = 440.0, lambda_min: float = 3.0,
                 lambda_max: float = 150.0, level: str = "high",
                 lambda_max_values=(25, 40, 70, 100, 150, 200),
                 lambda_min_values=(1, 2, 3, 5), factors=(0.7, 1.0, 1.3),
                 a_values=(8.5, 9.5, 10.5), speeds_kmh=(400.0, 440.0),
                 fda_bands=(25, 70, 150), fda_cases=FDA_CASES, n: int = 3000,
                 n_fda: int = 2000, plots: bool = True):
        self.speed_kmh, self.lambda_min, self.lambda_max = speed_kmh, lambda_min, lambda_max
        self.level = level
        self.lambda_max_values = tuple(float(x) for x in lambda_max_values)
        self.lambda_min_values = tuple(float(x) for x in lambda_min_values)
        self.factors = tuple(float(x) for x in factors)
        self.a_values = tuple(float(x) for x in a_values)
        self.speeds_kmh = tuple(float(x) for x in speeds_kmh)
        self.fda_bands = tuple(float(x) for x in fda_bands)
        self.fda_cases = tuple(fda_cases)
        self.n, self.n_fda, self.plots = int(n), int(n_fda), plots
        check_positive("speed_kmh", speed_kmh)
        check_choice("level", level, ("low", "high"))
        for c in self.fda_cases:
            check_choice("fda case", c, FDA_CASES)

    def to_dict(self) -> dict:
        return dict(vars(self))


def _variant(label: str, value, vehicle: VehicleParams, cfg: SensitivityConfig, *,
             speed_kmh=None, lambda_min=None, lambda_max=None, level=None, keep=False) -> dict:
    sysm = L.full_car(vehicle)
    sp = (speed_kmh or cfg.speed_kmh) / 3.6
    spec = floor_spectra(sysm, sp, lambda_min or cfg.lambda_min, lambda_max or cfg.lambda_max,
                         level or cfg.level, cfg.n)
    row = {"parameter": label, "value": value, "speed_kmh": sp * 3.6,
           "lambda_min_m": lambda_min or cfg.lambda_min,
           "lambda_max_m": lambda_max or cfg.lambda_max, "level": level or cfg.level,
           **_stats(spec)}
    if keep:
        row["_spec"] = spec
    return row


def compute(cfg: SensitivityConfig | None = None, exudyn_reference: dict | None = None,
            progress: bool = False, command: str = "ngt-fullcar results") -> Result:
    """Run the study (frequency domain only).

    ``exudyn_reference`` is the time-domain baseline of Table 5.2 for the comparison
    column: ``{"rms_m_s2": {position: ...}, "wz_centre": ..., "source": "..."}``.

    Parameters
    ----------
    cfg : SensitivityConfig or None
        The grid; None: the defaults.
    exudyn_reference : dict or None
        The time-domain baseline (above), or None (no comparison).
    progress : bool
        Print a line at each stage.
    command : str
        The command line recorded in the result's meta.
    """
    cfg = cfg or SensitivityConfig()
    t0 = time.perf_counter()
    say = (lambda m: print(m, flush=True)) if progress else (lambda m: None)
    v0 = VehicleParams()
    groups: dict[str, list[dict]] = {}

    say("reference and wavelength bands ...")
    ref = _variant("reference", "-", v0, cfg)
    groups["lambda_max"] = [_variant("lambda_max_m", lm, v0, cfg, lambda_max=lm, keep=True)
                            for lm in cfg.lambda_max_values]
    groups["lambda_min"] = [_variant("lambda_min_m", lm, v0, cfg, lambda_min=lm)
                            for lm in cfg.lambda_min_values]
    say("level, inertias, geometry, damping, speed ...")
    groups["level"] = [_variant("level", lv, v0, cfg, level=lv) for lv in ("low", "high")]
    groups["pitch_inertia"] = [_variant("i_carbody_pitch x", fa, v0.replace(
        i_carbody_pitch=v0.i_carbody_pitch * fa), cfg) for fa in cfg.factors]
    groups["roll_inertia"] = [_variant("i_carbody_roll x", fa, v0.replace(
        i_carbody_roll=v0.i_carbody_roll * fa), cfg) for fa in cfg.factors]
    groups["bogie_semi_distance"] = [_variant("bogie_semi_distance_m", a, v0.replace(
        bogie_semi_distance=a), cfg) for a in cfg.a_values]
    groups["secondary_damping"] = [_variant("c_secondary x", fa, v0.replace(
        c_secondary=v0.c_secondary * fa), cfg) for fa in cfg.factors]
    groups["speed"] = [_variant("speed_kmh", s, v0, cfg, speed_kmh=s) for s in cfg.speeds_kmh]

    say("dense band curve, modes ...")
    dense = dense_band_curve(v0, cfg)
    modes = carbody_modes(v0, cfg)
    say("FDA cases (quasi-linear) vs band ...")
    fda_rows = fda_band_study(cfg)
    qs = quasi_static(groups["lambda_max"], cfg)
    spectra = {}
    for row in groups["lambda_max"]:
        spec = row.pop("_spec")
        if row["value"] in cfg.fda_bands:
            f, s = psd_per_hz(spec, "centre", cfg.speed_kmh / KMH)
            idx = np.unique(np.linspace(0, len(f) - 1, 400).astype(int))
            spectra[f"{row['value']:g}"] = {"f_Hz": f[idx], "psd_centre_m2_s4_Hz": s[idx]}
    data = {"config": cfg.to_dict(),
            "method": "linear full car (ngt_fullcar.linear.full_car), frequency domain; FDA "
                      "cases quasi-linear (fullcar_quasi_linear, harmonic law, X = sqrt(2) "
                      "sigma_rel, one c_fda shared by the four FDAs)",
            "study": {"rms_m_s2": STUDY_RMS, "wz": STUDY_WZ,
                      "a_w_implied_m_s2": float(aw_from_wz(STUDY_WZ)),
                      "reduction_pct": {c: reference.TABLE_5_2[c]["reduction"] for c in FDA_CASES}},
            "exudyn_reference": exudyn_reference, "reference": ref, "groups": groups,
            "carbody_modes": modes, "dense_lambda_max": dense,
            "fda_vs_band": fda_rows, "quasi_static": qs, "centre_psd": _lists(spectra),
            "plots": []}
    meta = {"command": command, "wall_time_s": time.perf_counter() - t0, "plots": cfg.plots}
    return Result("sensitivity_linear", _lists(data), meta)


def _lists(obj):
    """numpy arrays to lists (JSON), recursively."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, dict):
        return {k: _lists(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_lists(v) for v in obj]
    return obj


def cumulative_band(spec: dict, lambda_max_values) -> dict:
    """rms, a_w, Wz per position for bands [lambda_min, lambda_max] cut from ONE spectrum.

    ``spec`` is a ``floor_spectra`` result over the widest band; the integral from
    Omega = 2 pi / lambda_max to the top of the grid is the cumulative trapezoid from
    the top, interpolated linearly in Omega at the lower limit.
    """
    Om = spec["Omega"]
    B2 = sperling_b(spec["f_Hz"], "vertical") ** 2
    lm = np.asarray(lambda_max_values, float)
    lo = 2 * np.pi / lm
    if np.any(lo < Om[0] * (1 - 1e-12)) or np.any(lo > Om[-1]):
        raise ParameterError("lambda_max values must lie inside the spectrum's band")

    def tail(y):
        # c[k] = int_{Om[k]}^{Om[-1]} y dOmega
        seg = 0.5 * (y[1:] + y[:-1]) * np.diff(Om)
        c = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
        return np.interp(lo, Om, c)

    out = {"lambda_max_m": lm.tolist()}
    for p in POSITIONS:
        s = spec["S_Omega"][p]
        rms = np.sqrt(tail(s))
        aw = np.sqrt(tail(B2 * s))
        out[p] = {"rms": rms.tolist(), "a_w": aw.tolist(), "wz": wz_from_aw(aw).tolist()}
    return out


def dense_band_curve(vehicle: VehicleParams, cfg: SensitivityConfig) -> dict:
    """rms/a_w/Wz on a fine lambda_max grid (for the plot), from one spectrum."""
    top = max(250.0, max(cfg.lambda_max_values))
    spec = floor_spectra(L.full_car(vehicle), cfg.speed_kmh / 3.6, cfg.lambda_min, top,
                         cfg.level, max(cfg.n, 4000))
    lm = np.unique(np.concatenate([np.geomspace(max(cfg.lambda_min * 1.5, 10.0), top, 120),
                                   cfg.lambda_max_values]))
    return cumulative_band(spec, lm)


def carbody_modes(vehicle: VehicleParams, cfg: SensitivityConfig) -> dict:
    """Car-body bounce and pitch (undamped) and the wavelength v / f that excites them."""
    m = L.modal_analysis(L.full_car(vehicle))
    out = {}
    for lab in ("carbody bounce", "carbody pitch"):
        i = m.find(lab)
        if i.size:
            f = float(m.freq_hz[i[0]])
            out[lab] = {"f_Hz": f, "wavelength_m": {f"{s:g}": s / 3.6 / f
                                                    for s in sorted({*cfg.speeds_kmh,
                                                                     cfg.speed_kmh})}}
    return out


def fda_band_study(cfg: SensitivityConfig) -> list[dict]:
    """Reduction of rms / a_w / Wz by each FDA case vs the band (quasi-linear)."""
    sp = cfg.speed_kmh / 3.6
    pv = lambda Om: erri_psd(f"vertical-{cfg.level}", Om)  # noqa: E731
    pc = lambda Om: erri_psd(f"crosslevel-{cfg.level}", Om)  # noqa: E731
    rows = []
    for lm in cfg.fda_bands:
        base = floor_spectra(L.full_car(), sp, cfg.lambda_min, lm, cfg.level, cfg.n)
        for case in cfg.fda_cases:
            q = L.fullcar_quasi_linear(None, preset(case), pv, pc, sp, cfg.lambda_min, lm,
                                       n=cfg.n_fda)
            spec = floor_spectra(q["system"], sp, cfg.lambda_min, lm, cfg.level, cfg.n)
            row = {"case": case, "lambda_max_m": lm, "X_m": q["amplitude"],
                   "f_pi_Hz": preset(case).tuning_frequency, "k_pi_N_m": preset(case).k_pi,
                   "c_fda_at_1_rad_s": q["c_fda"], "study_reduction_pct": reference.TABLE_5_2[case]['reduction']}
            for p in POSITIONS:
                b, s = base[p], spec[p]
                row[p] = {"rms_baseline": b["rms"], "rms_fda": s["rms"],
                          "reduction_rms_pct": 100 * (1 - s["rms"] / b["rms"]),
                          "a_w_baseline": b["a_w"], "a_w_fda": s["a_w"],
                          "reduction_a_w_pct": 100 * (1 - s["a_w"] / b["a_w"]),
                          "wz_baseline": b["wz"], "wz_fda": s["wz"]}
            rows.append(row)
    return rows


def quasi_static(band_rows: list[dict], cfg: SensitivityConfig) -> dict:
    """What the study's Wz 1.72 / 0.1778 m/s^2 imply for our spectral shape, per band.

    a_w,study = (1.72/4.42)^(1/0.3). For our model in each band, r = rms / a_w;
    an excitation of our shape with the study's a_w has rms r a_w,study. The rest of
    the study's 0.1778 m/s^2, sqrt(0.1778^2 - (r a_w,study)^2), must lie where B_v is
    ~0 (quasi-static content from the track's design geometry, or > 30 Hz).
    """
    aw_st = float(aw_from_wz(STUDY_WZ))
    rows = []
    for r in band_rows:
        ent = {"lambda_max_m": r["value"], "lambda_min_m": r["lambda_min_m"]}
        for p in POSITIONS:
            ratio = r[p]["rms"] / r[p]["a_w"]
            implied = ratio * aw_st
            ent[p] = {"rms_over_a_w": ratio, "rms_implied_m_s2": implied,
                      "missing_rms_m_s2": math.sqrt(max(STUDY_RMS ** 2 - implied ** 2, 0.0)),
                      "level_factor_psd": (aw_st / r[p]["a_w"]) ** 2}
        rows.append(ent)
    return {"a_w_study_m_s2": aw_st, "rms_study_m_s2": STUDY_RMS, "bands": rows,
            "test_track_3": track_quasi_static(cfg.speed_kmh / 3.6)}


def track_quasi_static(speed: float) -> dict:
    """Quasi-static vertical floor acceleration v^2 kappa_v(s) from Test Track 3's
    vertical curves (radius 120 km), rms over the study's evaluation window.

    The car body follows the design profile quasi-statically (its vertical curves
    last ~10 s, far below the 0.8 Hz bounce), so a point at x along the car has
    a = v^2 d2z/ds2 at s = start_x + v t + x. Window: the last 90 % of 100 s
    (RunSettings defaults), start_x from TrackParams. The cant is split about the
    centre line and adds nothing there.
    """
    lay, run, trk = test_track_3(), RunSettings(), TrackParams()
    a = VehicleParams().bogie_semi_distance
    t = np.arange(0.0, run.duration, 0.01)
    t = t[t >= (1 - run.eval_fraction) * run.duration]
    out = {"speed_kmh": speed * 3.6, "window_s": [float(t[0]), run.duration]}
    h = VehicleParams().contact_semi_width
    for p, x in zip(POSITIONS, (a, 0.0, -a)):
        sx = trk.start_x + speed * t + x
        acc = speed ** 2 * lay.vertical_curvature(sx)
        # body-frame variant: in a canted curve a car-body-fixed sensor also sees
        # g (cos phi - 1) + v^2 kappa sin phi (phi = -cant / (2 h) rolls the body
        # into the curve: both kappa and -cant are > 0 for a left-hand curve)
        phi = -lay.cant(sx) / (2 * h)
        body = acc + G_ACC * (np.cos(phi) - 1) + speed ** 2 * lay.curvature(sx) * np.sin(phi)
        out[p] = {"rms_m_s2": float(np.sqrt(np.mean(acc ** 2))),
                  "max_abs_m_s2": float(np.max(np.abs(acc))),
                  "rms_body_frame_m_s2": float(np.sqrt(np.mean(body ** 2))),
                  "max_abs_body_frame_m_s2": float(np.max(np.abs(body)))}
    return out


# --------------------------------------------------------------------------
# report
# --------------------------------------------------------------------------
















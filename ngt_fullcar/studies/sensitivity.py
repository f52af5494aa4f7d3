"""How sensitive the full car's comfort numbers are to the choices the study left open.

The Exudyn full car gives, at 440 km/h with ERRI vertical-high + crosslevel-high
in 3-150 m, rms floor accelerations of 0.31/0.27/0.48 m/s^2 (front/centre/rear)
and Wz ~2.4 at the centre; the study's Table 5.2 has 0.1778 m/s^2 and Wz 1.72
(position not stated). This study quantifies, with the LINEAR full car in the
frequency domain (:func:`ngt_fullcar.linear.full_car`; fast, no time
simulation), how the baseline rms, the Sperling-weighted rms

    a_w^2 = int B_v(f)^2 |H(f)|^2 S(f) df      (comfort.sperling_b)

and Wz = 4.42 a_w^0.3 depend on the wavelength band, the irregularity level, the
car-body inertias, the bogie distance, the secondary damping, the measurement
position and the speed; and, for the five FDA cases of Table 5.1 (quasi-linear,
:func:`ngt_fullcar.linear.fullcar_quasi_linear`), how their reductions depend on
the band. It also states the quasi-static content that the study's numbers imply.

Spectra: one-sided spatial PSDs S(Omega) [m^2/(rad/m)]; the integrals run over
Omega in [2 pi/lambda_max, 2 pi/lambda_min] on a log grid (trapezoid in Omega),
the conventions of :func:`ngt_fullcar.linear.rms_from_psd`. The vertical profile
is shared by both rails, the crosslevel adds +-0.75 phi; the two are independent.
On the car-body centre line (where the floor points are) the crosslevel gives
exactly nothing (roll is decoupled from bounce and pitch in the symmetric car),
and so does the roll inertia; both are reported to show it.

Outputs (atomic): ``results/sensitivity_linear.md``, ``.json``, ``results/sensitivity/*.png``.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from .. import linear as L
from ..comfort import sperling_b
from ..fda import preset
from ..io import atomic_write_json, atomic_write_text
from ..parameters import ParameterError, VehicleParams, check_choice, check_positive
from ..track.psd import erri_psd

POSITIONS = ("front", "centre", "rear")
OUTPUTS = tuple(f"floor_{p}" for p in POSITIONS)
#: the study's Table 5.2 baseline: rms acc z [m/s^2] and Wz (position not stated)
STUDY_RMS = 0.1778
STUDY_WZ = 1.72
#: the study's Table 5.2 reductions of the rms [%]
STUDY_REDUCTION = {"case1": 2.74, "case2": 6.03, "case3": 2.86, "case4": 4.22, "case5": 6.86}
#: our Exudyn full car at the reference settings (issue 6), for the comparison line
EXUDYN_REFERENCE = {"rms_m_s2": {"front": 0.31, "centre": 0.27, "rear": 0.48}, "wz_centre": 2.4}
FDA_CASES = ("case1", "case2", "case3", "case4", "case5")


def wz_from_aw(a_w):
    """Sperling Wz = 4.42 a_w^0.3 (a_w in m/s^2; REFERENCE.md section 6)."""
    return 4.42 * np.asarray(a_w, float) ** 0.3


def aw_from_wz(wz):
    """The inverse: a_w = (Wz / 4.42)^(1/0.3) [m/s^2]."""
    return (np.asarray(wz, float) / 4.42) ** (1.0 / 0.3)


def floor_spectra(sysm: L.LinearSystem, speed: float, lambda_min: float, lambda_max: float,
                  level: str = "high", n: int = 3000) -> dict:
    """Floor-acceleration spectra of the three positions for vertical + crosslevel input.

    Parameters
    ----------
    sysm : a full car (:func:`ngt_fullcar.linear.full_car`), FDA damping already set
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
    """(f [Hz], one-sided temporal PSD [(m/s^2)^2/Hz]) of a position: S_f = S_Omega 2 pi / v."""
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


def run(out_dir: str | Path = "results", cfg: SensitivityConfig | None = None,
        progress: bool = False) -> dict:
    """Run the study; write ``sensitivity_linear.md``/``.json`` and ``sensitivity/*.png``."""
    cfg = cfg or SensitivityConfig()
    out_dir = Path(out_dir)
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
            f, s = psd_per_hz(spec, "centre", cfg.speed_kmh / 3.6)
            idx = np.unique(np.linspace(0, len(f) - 1, 400).astype(int))
            spectra[f"{row['value']:g}"] = {"f_Hz": f[idx], "psd_centre_m2_s4_Hz": s[idx]}
    res = {"config": cfg.to_dict(),
           "method": "linear full car (ngt_fullcar.linear.full_car), frequency domain; FDA "
                     "cases quasi-linear (fullcar_quasi_linear, harmonic law, X = sqrt(2) "
                     "sigma_rel, one c_fda shared by the four FDAs)",
           "study": {"rms_m_s2": STUDY_RMS, "wz": STUDY_WZ,
                     "a_w_implied_m_s2": float(aw_from_wz(STUDY_WZ)),
                     "reduction_pct": STUDY_REDUCTION},
           "exudyn_reference": EXUDYN_REFERENCE, "reference": ref, "groups": groups,
           "carbody_modes": modes, "dense_lambda_max": dense,
           "fda_vs_band": fda_rows, "quasi_static": qs, "centre_psd": spectra, "plots": []}
    if cfg.plots:
        res["plots"] = [str(p.relative_to(out_dir)) for p in _plots(res, out_dir / "sensitivity")]
    res["wall_time_s"] = time.perf_counter() - t0
    atomic_write_json(out_dir / "sensitivity_linear.json", res)
    atomic_write_text(out_dir / "sensitivity_linear.md", markdown(res))
    say(f"wrote {out_dir / 'sensitivity_linear.md'} in {res['wall_time_s']:.0f} s")
    return res


def cumulative_band(spec: dict, lambda_max_values) -> dict:
    """rms, a_w, Wz per position for bands [lambda_min, lambda_max] cut from ONE spectrum.

    ``spec`` is a :func:`floor_spectra` result over the widest band; the integral from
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
                   "c_fda_at_1_rad_s": q["c_fda"], "study_reduction_pct": STUDY_REDUCTION[case]}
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
    from ..parameters import RunSettings, TrackParams
    from ..track.geometry import test_track_3
    lay, run, trk = test_track_3(), RunSettings(), TrackParams()
    a = VehicleParams().bogie_semi_distance
    t = np.arange(0.0, run.duration, 0.01)
    t = t[t >= (1 - run.eval_fraction) * run.duration]
    out = {"speed_kmh": speed * 3.6, "window_s": [float(t[0]), run.duration]}
    from ..parameters import G_ACC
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

def _pct(a, b):
    return 100.0 * (a / b - 1.0)


def _group_table(rows: list[dict], head: str) -> list[str]:
    md = [f"| {head} | " + " | ".join(f"rms {p} [m/s^2]" for p in POSITIONS)
          + " | " + " | ".join(f"a_w {p} [m/s^2]" for p in POSITIONS)
          + " | " + " | ".join(f"Wz {p}" for p in POSITIONS) + " |",
          "|---" * 10 + "|"]
    for r in rows:
        v = r["value"]
        md.append(f"| {v:g} | " if isinstance(v, (int, float)) else f"| {v} | ")
        md[-1] += (" | ".join(f"{r[p]['rms']:.4f}" for p in POSITIONS) + " | "
                   + " | ".join(f"{r[p]['a_w']:.4f}" for p in POSITIONS) + " | "
                   + " | ".join(f"{r[p]['wz']:.3f}" for p in POSITIONS) + " |")
    return md


def _span(rows, p="centre", key="rms"):
    vals = [r[p][key] for r in rows]
    return min(vals), max(vals), 100 * (max(vals) / min(vals) - 1)


def _mode_text(res: dict) -> str:
    sp = f"{cfg_speed(res):g}"
    parts = [f"{lab} {mo['f_Hz']:.2f} Hz (wavelength v/f = {mo['wavelength_m'][sp]:.0f} m at "
             f"{sp} km/h)" for lab, mo in res["carbody_modes"].items()]
    return "Car-body modes: " + ", ".join(parts) + "."


def interpretations(res: dict) -> dict:
    """One line per table, from the numbers."""
    g = res["groups"]
    out = {}
    lm = g["lambda_max"]
    c0, c1 = lm[0]["centre"], lm[-1]["centre"]
    out["lambda_max"] = (
        f"Centre: from lambda_max {lm[0]['value']:g} to {lm[-1]['value']:g} m the rms grows "
        f"{c0['rms']:.3f} -> {c1['rms']:.3f} m/s^2 ({_pct(c1['rms'], c0['rms']):+.0f} %) and Wz "
        f"{c0['wz']:.2f} -> {c1['wz']:.2f}. " + _mode_text(res)
        + " A band edge near these wavelengths decides whether the car-body resonances are "
          "excited at all: the band is the first-order choice.")
    ln = g["lambda_min"]
    lo, hi, sp = _span(ln)
    out["lambda_min"] = (
        f"Centre rms spans {lo:.4f}-{hi:.4f} m/s^2 ({sp:.1f} %) over lambda_min "
        f"{ln[0]['value']:g}-{ln[-1]['value']:g} m: the short waves (> 24 Hz at 440 km/h "
        "for < 5 m) are filtered by the suspension and weigh little.")
    lv = g["level"]
    out["level"] = (
        f"Linear in the amplitude: low/high = {lv[0]['centre']['rms'] / lv[1]['centre']['rms']:.3f}"
        f" (= sqrt of the b0 ratio, {math.sqrt(2.741619 / 7.343623):.3f}); Wz changes by the 0.3 "
        f"power, {lv[1]['centre']['wz']:.2f} -> {lv[0]['centre']['wz']:.2f}. The 'low' level "
        f"gives {lv[0]['centre']['rms']:.3f} m/s^2 at the centre (study {STUDY_RMS}) but Wz "
        f"{lv[0]['centre']['wz']:.2f} (study {STUDY_WZ}): no level matches both, because the "
        "ratio rms/a_w is fixed by the spectral shape.")
    for key, what in (("pitch_inertia", "car-body pitch inertia"),
                      ("roll_inertia", "car-body roll inertia"),
                      ("bogie_semi_distance", "bogie semi-distance a"),
                      ("secondary_damping", "secondary damping")):
        rows = g[key]
        parts = []
        for p in POSITIONS:
            a, b = rows[0][p]["rms"], rows[-1][p]["rms"]
            parts.append(f"{p} {a:.3f} -> {b:.3f} ({_pct(b, a):+.1f} %)")
        out[key] = (f"{what} {rows[0]['value']:g} -> {rows[-1]['value']:g}: rms "
                    + ", ".join(parts) + ".")
    out["pitch_inertia"] += " The centre is a node of pitch, so only front and rear change."
    out["bogie_semi_distance"] += (" A longer a moves the floor points (at +-a) further from "
                                   "the pitch node and changes the wheelbase filter.")
    out["roll_inertia"] += (" Roll does not reach the centre-line floor points (symmetric car: "
                            "roll is decoupled), so the roll inertia has no effect there.")
    r = res["reference"]
    out["position"] = (
        f"At the reference ({r['lambda_min_m']:g}-{r['lambda_max_m']:g} m, {r['level']}, "
        f"{r['speed_kmh']:.0f} km/h) front/centre/rear rms "
        f"{r['front']['rms']:.3f}/{r['centre']['rms']:.3f}/{r['rear']['rms']:.3f} m/s^2, Wz "
        f"{r['front']['wz']:.2f}/{r['centre']['wz']:.2f}/{r['rear']['wz']:.2f} (Exudyn full car: "
        "0.31/0.27/0.48, Wz 2.4 at the centre): the position alone moves the rms by a factor "
        f"{max(r[p]['rms'] for p in POSITIONS) / min(r[p]['rms'] for p in POSITIONS):.2f}.")
    s = g["speed"]
    bo = res["carbody_modes"].get("carbody bounce", {}).get("wavelength_m", {})
    bw = ", ".join(f"{v:.0f} m at {k} km/h" for k, v in bo.items()) + \
        f"; lambda_max {s[0]['lambda_max_m']:g} m"
    out["speed"] = (f"{s[0]['value']:g} -> {s[-1]['value']:g} km/h: centre rms "
                    f"{s[0]['centre']['rms']:.3f} -> {s[-1]['centre']['rms']:.3f} m/s^2 "
                    f"({_pct(s[-1]['centre']['rms'], s[0]['centre']['rms']):+.1f} %), Wz "
                    f"{s[0]['centre']['wz']:.2f} -> {s[-1]['centre']['wz']:.2f}: with a fixed "
                    "wavelength band a higher speed moves the bounce wavelength v/f_bounce "
                    f"up to lambda_max ({bw}), so part of the resonance peak falls outside "
                    "the band; that outweighs the higher input per second.")
    fr = res["fda_vs_band"]
    if fr:
        best = {}
        for row in fr:
            best.setdefault(row["lambda_max_m"], []).append(row["centre"]["reduction_rms_pct"])
        out["fda"] = ("Centre rms reduction of the five cases, range per band: " + "; ".join(
            f"{b:g} m: {min(v):+.1f} to {max(v):+.1f} %" for b, v in best.items())
            + " (study: +2.7 to +6.9 %). The FDAs lower the centre rms only in the band that "
              "holds the car-body bounce; in the shorter bands, where the floor sees only "
              "frequencies above the car-body modes, they raise it, most for the cases whose "
              "own frequency f_pi = sqrt(k_pi/m_eff)/(2 pi) (1.6-6.9 Hz with the study's "
              "full-car k_pi) lies highest in the comfort band (case 2 at 6.9 Hz worst, case 3 "
              "at 1.6 Hz least). Sign and size of the reductions depend on the band as much as "
              "the baseline does.")
    qs = res["quasi_static"]
    ent = {b["lambda_max_m"]: b["centre"] for b in qs["bands"]}
    out["quasi_static"] = (
        f"The study's Wz {STUDY_WZ} means a_w = {qs['a_w_study_m_s2']:.4f} m/s^2. With our "
        "spectral shape that is an unweighted rms of " + ", ".join(
            f"{v['rms_implied_m_s2']:.3f} ({b:g} m)" for b, v in ent.items())
        + " m/s^2 at the centre, against the study's 0.1778: the rest must be content the "
          "Sperling filter ignores (quasi-static acceleration from the track's design geometry "
          "below about 0.4 Hz, or content far above 30 Hz), or the study's rms and Wz do not "
          "come from the same signal.")
    return out


def markdown(res: dict) -> str:
    it = interpretations(res)
    cfg = res["config"]
    g = res["groups"]
    ref = res["reference"]
    md = ["# Sensitivity of the baseline comfort numbers (linear full car, frequency domain)", "",
          f"Generated by `python scenarios/sensitivity_linear.py` in {res['wall_time_s']:.0f} s. "
          "Data: `sensitivity_linear.json`, plots: `sensitivity/`.", "",
          f"Method: {res['method']}. Reference: {cfg['speed_kmh']:g} km/h, ERRI vertical-"
          f"{cfg['level']} + crosslevel-{cfg['level']}, {cfg['lambda_min']:g}-"
          f"{cfg['lambda_max']:g} m. a_w^2 = int B_v^2 |H|^2 S (comfort.sperling_b), "
          "Wz = 4.42 a_w^0.3. Floor points on the car-body centre line at x = +a, 0, -a. The "
          "crosslevel contributes "
          f"{max(ref[p]['rms_crosslevel'] for p in POSITIONS):.1e} m/s^2 there (decoupled roll).",
          "", "Study (Table 5.2 baseline): rms 0.1778 m/s^2, Wz 1.72, position not stated. "
          "Our Exudyn full car: 0.31/0.27/0.48 m/s^2 front/centre/rear, Wz ~2.4 centre.", ""]
    sections = [("lambda_max", "Wavelength band: lambda_max (lambda_min 3 m)", "lambda_max [m]"),
                ("lambda_min", f"Wavelength band: lambda_min (lambda_max {cfg['lambda_max']:g} m)",
                 "lambda_min [m]"),
                ("level", "Irregularity level (ERRI vertical + crosslevel)", "level"),
                ("pitch_inertia", "Car-body pitch inertia", "factor"),
                ("roll_inertia", "Car-body roll inertia", "factor"),
                ("bogie_semi_distance", "Bogie semi-distance a", "a [m]"),
                ("secondary_damping", "Secondary damping", "factor"),
                ("speed", "Speed", "speed [km/h]")]
    for key, title, head in sections:
        md += [f"## {title}", ""] + _group_table(g[key], head) + ["", it[key], ""]
    md += ["## Measurement position (reference settings)", "",
           "| position | rms [m/s^2] | a_w [m/s^2] | Wz | Exudyn rms [m/s^2] |",
           "|---|---|---|---|---|"]
    for p in POSITIONS:
        md.append(f"| {p} | {ref[p]['rms']:.4f} | {ref[p]['a_w']:.4f} | {ref[p]['wz']:.3f} | "
                  f"{EXUDYN_REFERENCE['rms_m_s2'][p]:.2f} |")
    md += ["", it["position"], ""]
    if res["fda_vs_band"]:
        md += ["## FDA cases (quasi-linear) vs the band: reduction at the centre", "",
               "| case | lambda_max [m] | X [mm] | rms base -> FDA [m/s^2] | reduction rms | "
               "reduction a_w | Wz base -> FDA | f_pi [Hz] | front / rear reduction rms | "
               "study reduction |", "|---" * 10 + "|"]
        for r in res["fda_vs_band"]:
            c = r["centre"]
            md.append(f"| {r['case']} | {r['lambda_max_m']:g} | {r['X_m'] * 1e3:.2f} | "
                      f"{c['rms_baseline']:.4f} -> {c['rms_fda']:.4f} | "
                      f"{c['reduction_rms_pct']:+.2f} % | {c['reduction_a_w_pct']:+.2f} % | "
                      f"{c['wz_baseline']:.3f} -> {c['wz_fda']:.3f} | {r['f_pi_Hz']:.2f} | "
                      f"{r['front']['reduction_rms_pct']:+.1f} / "
                      f"{r['rear']['reduction_rms_pct']:+.1f} % | "
                      f"{r['study_reduction_pct']:.2f} % |")
        md += ["", it["fda"] + " Positive = lower acceleration with the FDA.", ""]
    qs = res["quasi_static"]
    ent150 = next((b["centre"]["rms_implied_m_s2"] for b in qs["bands"]
                   if b["lambda_max_m"] == cfg["lambda_max"]), float("nan"))
    md += ["## Quasi-static content implied by the study's numbers", "",
           f"a_w,study = (1.72/4.42)^(1/0.3) = {qs['a_w_study_m_s2']:.4f} m/s^2. Per band, r = "
           "rms/a_w of our model; r a_w,study is the unweighted rms that an excitation of our "
           "spectral shape would have at the study's Wz; the remainder of 0.1778 m/s^2 (in "
           "quadrature) is what the Sperling weighting must not see; the PSD factor is how much "
           "lower than ERRI high the study's level would be for that Wz.", "",
           "| lambda_max [m] | position | rms/a_w [-] | implied rms [m/s^2] | remainder of "
           "0.1778 [m/s^2] | PSD level factor [-] |", "|---|---|---|---|---|---|"]
    for b in qs["bands"]:
        for p in POSITIONS:
            e = b[p]
            md.append(f"| {b['lambda_max_m']:g} | {p} | {e['rms_over_a_w']:.3f} | "
                      f"{e['rms_implied_m_s2']:.4f} | {e['missing_rms_m_s2']:.4f} | "
                      f"{e['level_factor_psd']:.3f} |")
    tt = qs["test_track_3"]
    md += ["", it["quasi_static"], "",
           f"For scale: Test Track 3's vertical curves (radius 120 km, 1200 m long) give a "
           f"quasi-static floor acceleration v^2/R_v = {tt['centre']['max_abs_m_s2']:.3f} m/s^2 "
           f"at {tt['speed_kmh']:.0f} km/h while the car is on one; over the evaluation window "
           f"{tt['window_s'][0]:g}-{tt['window_s'][1]:g} s that is an rms of "
           f"{tt['centre']['rms_m_s2']:.3f} m/s^2 at the centre (front/rear "
           f"{tt['front']['rms_m_s2']:.3f}/{tt['rear']['rms_m_s2']:.3f}), for our layout "
           "(the study's placement of the slopes is not published). B_v weights it by "
           f"{sperling_b(0.05):.3f} at 0.05 Hz. Together with the implied dynamic rms at "
           f"{cfg['lambda_max']:g} m this gives sqrt({ent150:.3f}^2 + "
           f"{tt['centre']['rms_m_s2']:.3f}^2) = "
           f"{math.hypot(ent150, tt['centre']['rms_m_s2']):.3f} m/s^2 against 0.1778. If the "
           "study's sensor measured in car-body axes (a body-fixed Simpack sensor does), the "
           "canted curves add g (cos phi - 1) + v^2/R sin phi (170 mm cant, R 8500 m: "
           f"up to {tt['centre']['max_abs_body_frame_m_s2']:.3f} m/s^2); the quasi-static rms is "
           f"then {tt['centre']['rms_body_frame_m_s2']:.3f} m/s^2 and the total "
           f"{math.hypot(ent150, tt['centre']['rms_body_frame_m_s2']):.3f} m/s^2: of the order "
           "of the study's 0.1778 m/s^2, at a Wz that does not see it.",
           "", "## Plots", ""] + [f"* `{p}`" for p in res["plots"]] + [""]
    return "\n".join(md)


def cfg_speed(res: dict) -> float:
    return float(res["config"]["speed_kmh"])


def _plots(res: dict, out_dir: Path) -> list[Path]:
    from ..report import _plt, _save
    plt = _plt()
    files = []
    rows = res["groups"]["lambda_max"]
    lm = [r["value"] for r in rows]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    dn = res["dense_lambda_max"]
    for p, mk, col in zip(POSITIONS, ("o", "s", "^"), ("C0", "C1", "C2")):
        axes[0].plot(dn["lambda_max_m"], dn[p]["rms"], "-", color=col, lw=1.2,
                     label=f"{p}: rms")
        axes[0].plot(dn["lambda_max_m"], dn[p]["a_w"], "--", color=col, lw=1.0,
                     label=f"{p}: a_w (Sperling-weighted)")
        axes[0].plot(lm, [r[p]["rms"] for r in rows], mk, color=col, ls="none")
        axes[0].plot(lm, [r[p]["a_w"] for r in rows], mk, color=col, mfc="none", ls="none")
        axes[1].plot(dn["lambda_max_m"], dn[p]["wz"], "-", color=col, lw=1.2, label=p)
        axes[1].plot(lm, [r[p]["wz"] for r in rows], mk, color=col, ls="none")
    for lab, mo in res["carbody_modes"].items():
        wl = mo["wavelength_m"].get(f"{cfg_speed(res):g}")
        if wl:
            for ax in axes:
                ax.axvline(wl, color="0.6", lw=0.8, ls="-.")
            axes[1].text(wl, 0.02, f" {lab.split()[-1]} {mo['f_Hz']:.2f} Hz",
                         transform=axes[1].get_xaxis_transform(), rotation=90,
                         va="bottom", fontsize=7, color="0.4")
    axes[0].axhline(STUDY_RMS, color="k", ls=":", label="study rms 0.1778")
    axes[0].axhline(res["study"]["a_w_implied_m_s2"], color="0.5", ls=":",
                    label="study a_w from Wz 1.72")
    axes[1].axhline(STUDY_WZ, color="k", ls=":", label="study Wz 1.72")
    axes[0].set_ylabel("floor acceleration [m/s$^2$]")
    axes[1].set_ylabel("Sperling Wz [-]")
    for ax in axes:
        ax.set_xlabel("longest wavelength lambda_max [m] (lambda_min 3 m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    cfg = res["config"]
    fig.suptitle(f"Linear full car, {cfg['speed_kmh']:g} km/h, ERRI {cfg['level']}: "
                 "comfort vs the wavelength band")
    fig.tight_layout()
    files.append(out_dir / "rms_wz_vs_lambda_max.png")
    _save(fig, files[-1])

    fig, ax = plt.subplots(figsize=(8.5, 4.6))
    # the bands share the spectrum where they overlap: widest first (thick), narrower on
    # top (thin), and a vertical line at each band's lowest frequency v / lambda_max
    items = sorted(res["centre_psd"].items(), key=lambda kv: -float(kv[0]))
    for j, (band, d) in enumerate(items):
        col = f"C{j}"
        ax.loglog(d["f_Hz"], d["psd_centre_m2_s4_Hz"], lw=3.2 - 1.1 * j, color=col,
                  alpha=0.9, label=f"{res['config']['lambda_min']:g}-{band} m")
        ax.axvline(d["f_Hz"][0], color=col, ls=":", lw=1)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD of centre floor acceleration [(m/s$^2$)$^2$/Hz]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="lower left", fontsize=8, title="band (dotted: v / lambda_max)")
    ax2 = ax.twinx()
    ff = np.logspace(-1, 2, 300)
    from ..comfort import sperling_b as _b
    ax2.semilogx(ff, _b(ff, "vertical"), "k--", lw=1, label="Sperling B$_v$")
    ax2.set_ylabel("Sperling weighting B$_v$ [-]")
    ax2.legend(loc="upper right", fontsize=8)
    ax.set_title(f"Centre floor acceleration PSD, {cfg['speed_kmh']:g} km/h, linear full car")
    fig.tight_layout()
    files.append(out_dir / "psd_centre_bands.png")
    _save(fig, files[-1])

    if res["fda_vs_band"]:
        fig, ax = plt.subplots(figsize=(8, 4.2))
        bands = sorted({r["lambda_max_m"] for r in res["fda_vs_band"]})
        cases = list(dict.fromkeys(r["case"] for r in res["fda_vs_band"]))
        wdt = 0.8 / len(bands)
        for j, b in enumerate(bands):
            vals = [next(r for r in res["fda_vs_band"] if r["case"] == c and
                         r["lambda_max_m"] == b)["centre"]["reduction_rms_pct"] for c in cases]
            ax.bar(np.arange(len(cases)) + (j - (len(bands) - 1) / 2) * wdt, vals, wdt,
                   label=f"3-{b:g} m (quasi-linear)")
        ax.plot(np.arange(len(cases)), [STUDY_REDUCTION[c] for c in cases], "k*", ms=10,
                label="study, Table 5.2")
        ax.set_xticks(np.arange(len(cases)), cases)
        ax.set_ylabel("reduction of rms centre floor acc. [%]")
        ax.axhline(0, color="k", lw=0.6)
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=8)
        ax.set_title("FDA cases of Table 5.1: reduction vs wavelength band")
        fig.tight_layout()
        files.append(out_dir / "fda_reduction_vs_band.png")
        _save(fig, files[-1])
    return files

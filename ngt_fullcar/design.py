"""FDA design by the study's method (Fig. 4.4), automated; plain numpy/scipy.

The method: take an amplitude X of z_pi - z_c (from a nonlinear run, or the
quasi-linear estimate ``random_amplitude``), build the linear quarter car
with the frequency-dependent equivalent damping c_fda(w) = 8/(3 pi) C_q w X
(Eq. 2.43) at every frequency, tune the plunger spring k_pi so that the car-body
transfer function has two equal peaks (Den Hartog's equal-peak criterion,
``tune_k_pi``), and raise the area ratio alpha until the damping suffices
(``design_fda``).

Criterion for "the damping suffices" (the study's "smooth transition with reduced
peaks", made quantitative): at the equal-peak tuning, the valley between the two
peaks is at least ``valley_ratio`` (default 0.9) of the peak height, or the two
peaks have merged into one. At Den Hartog's optimum damping the response is flat
between the two fixed points (valley/peak -> 1); too little damping leaves two
sharp peaks with a deep valley. Optionally the peak must also be below
``target_peak_ratio`` times the conventional car's peak.

Which transfer function: from the rail input (irregularity between wheel and rail)
to the car body, as displacement |z_c / z_0| by default (``kind="displacement"``),
because that is what the study tuned: its Fig. 4.10-4.13 and 4.20 plot |z_c/z_0|,
and with X = 1.5 mm this reproduces its Manchester-benchmark values for all four
area ratios within 1.5 % (alpha 10/20/50/100: 2286/4255/10316/21379 N/m against
2320/4200/10300/21500), whereas tuning the acceleration |z_c'' / z_0| gives values
26-36 % higher. ``kind="acceleration"`` is available; it weights the upper peak by
omega^2 and so pushes k_pi up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable, Sequence

import numpy as np
import scipy.optimize

from . import linear
from .fda import FDAParams


@dataclass(frozen=True)
class Peak:
    """A local extremum of |H|: angular frequency [rad/s] and height."""

    omega: float
    height: float

    @property
    def freq_hz(self) -> float:
        """Frequency [Hz]."""
        return self.omega / (2 * math.pi)


def find_extrema(mag: Callable[[np.ndarray], np.ndarray], omega_band: tuple[float, float],
                 n: int = 600) -> tuple[list[Peak], list[Peak]]:
    """Local maxima and minima of ``mag(omega)`` in a band, refined by Brent search.

    Parameters
    ----------
    mag : callable, omega [rad/s] (array) -> |H| (array)
    omega_band : (w_lo, w_hi) [rad/s]
    n : points of the logarithmic search grid

    Returns
    -------
    (maxima, minima), each sorted by frequency; end points are not extrema.
    """
    w = np.geomspace(*omega_band, n)
    h = np.asarray(mag(w))
    out = ([], [])
    for i in range(1, n - 1):
        for kind, sgn in ((0, 1.0), (1, -1.0)):
            if sgn * h[i] > sgn * h[i - 1] and sgn * h[i] >= sgn * h[i + 1]:
                res = scipy.optimize.minimize_scalar(
                    lambda x: -sgn * float(mag(np.array([math.exp(x)]))[0]),
                    bounds=(math.log(w[i - 1]), math.log(w[i + 1])), method="bounded",
                    options={"xatol": 1e-9})
                out[kind].append(Peak(math.exp(res.x), -sgn * res.fun))
    return out


def two_peaks(mag, omega_band, n: int = 600):
    """The two highest maxima (sorted by frequency) and the lowest minimum between them.

    Returns (peaks, valley); peaks has fewer than two entries if they merged.

    Parameters
    ----------
    mag : callable
        omega [rad/s] (array) -> |H| (array).
    omega_band : tuple of float
        (w_lo, w_hi) [rad/s], the band searched.
    n : int
        Points of the logarithmic search grid (see ``find_extrema``).
    """
    maxima, minima = find_extrema(mag, omega_band, n)
    if len(maxima) < 2:
        return maxima, None
    top = sorted(sorted(maxima, key=lambda p: -p.height)[:2], key=lambda p: p.omega)
    between = [m for m in minima if top[0].omega < m.omega < top[1].omega]
    valley = min(between, key=lambda p: p.height) if between else None
    return top, valley


def tune_equal_peaks(mag_k: Callable[[float, np.ndarray], np.ndarray],
                     k_bounds: tuple[float, float], omega_band: tuple[float, float],
                     n_scan: int = 41, n_grid: int = 600, rtol: float = 1e-8):
    """Find k with two equal peaks of |H(k, omega)| in a band (Den Hartog).

    Scans k on a logarithmic grid for sign changes of
    d(k) = (h_low - h_high) / (h_low + h_high) and solves d = 0 by Brent's method;
    among several roots, the one with the lowest peaks wins.

    Parameters
    ----------
    mag_k : callable
        (k, omega array [rad/s]) -> |H| array.
    k_bounds : tuple of float
        (k_lo, k_hi), search range of the tuned stiffness [N/m].
    omega_band : tuple of float
        (w_lo, w_hi) [rad/s] holding the two peaks (and no other mode).
    n_scan : int
        Points of the logarithmic scan of k (per refinement level).
    n_grid : int
        Points of the logarithmic frequency grid of the peak search.
    rtol : float
        Relative tolerance of Brent's method (on log k).

    Returns
    -------
    (k, peaks, valley). If no equal-peak point exists (the peaks merged over the
    whole range: more damping than Den Hartog's optimum), k minimizes the single
    peak instead and valley is None.
    """
    def d(logk):
        pk, _ = two_peaks(lambda w: mag_k(math.exp(logk), w), omega_band, n_grid)
        if len(pk) < 2:
            return math.nan
        return (pk[0].height - pk[1].height) / (pk[0].height + pk[1].height)

    wg = np.geomspace(*omega_band, n_grid)
    worst = lambda x: float(np.max(mag_k(math.exp(x), wg)))  # noqa: E731
    lo, hi = math.log(k_bounds[0]), math.log(k_bounds[1])
    roots = []
    for _level in range(4):
        # the equal-peak interval in k can be narrow (small mass ratio): if the
        # scan finds no sign change, rescan finer around the minimax point
        lk = np.linspace(lo, hi, n_scan)
        dv = np.array([d(x) for x in lk])
        for i in range(n_scan - 1):
            if np.isfinite(dv[i]) and np.isfinite(dv[i + 1]) and dv[i] * dv[i + 1] <= 0:
                try:
                    r = scipy.optimize.brentq(d, lk[i], lk[i + 1], xtol=1e-12, rtol=rtol)
                except ValueError:          # NaN inside the bracket (peak merging)
                    continue
                k = math.exp(r)
                pk, val = two_peaks(lambda w: mag_k(k, w), omega_band, n_grid)
                if len(pk) == 2:
                    roots.append((max(p.height for p in pk), k, pk, val))
        if roots or not np.any(np.isfinite(dv)):
            break
        i0 = int(np.argmin([worst(x) for x in lk]))
        step = lk[1] - lk[0]
        lo, hi = lk[i0] - 2 * step, lk[i0] + 2 * step
    if not roots:
        # no equal-peak point (peaks merged: damping above Den Hartog's optimum):
        # fall back to the minimax k, the lowest single peak
        lk = np.linspace(math.log(k_bounds[0]), math.log(k_bounds[1]), n_scan)
        i0 = int(np.argmin([worst(x) for x in lk]))
        res = scipy.optimize.minimize_scalar(
            worst, bounds=(lk[max(i0 - 1, 0)], lk[min(i0 + 1, n_scan - 1)]), method="bounded")
        k = math.exp(res.x)
        pk, _ = find_extrema(lambda w: mag_k(k, w), omega_band, n_grid)
        return k, pk, None
    _, k, pk, val = min(roots, key=lambda r: r[0])
    return k, pk, val


# ==========================================================================
# the FDA quarter car
# ==========================================================================

def quarter_car_system(car: linear.RailQuarterCar, fda: FDAParams | None,
                       amplitude: float | None = None, track: str = "B",
                       k_contact: float | None = None) -> linear.LinearSystem:
    """The linear design model: quarter car with c_fda(w) = 8/(3 pi) C_q w X.

    Parameters
    ----------
    car : RailQuarterCar (e.g. ``linear.ngt_quarter_car``)
    fda : FDAParams or None (conventional car)
    amplitude : X of z_pi - z_c [m] (required with an FDA)
    track : "B" (moving track model B, as the study's Dymola model) or "ground"
        (contact k_g = 2 x ContactParams().k_contact on ground)
    k_contact : contact stiffness per wheel [N/m] for track "B"; None = rigid
        contact as in the study's Dymola model
    """
    c = 0.0 if fda is None else linear.c_fda_law(fda, amplitude)
    if track == "B":
        return linear.rail_quarter_car_track(car, fda, k_contact=k_contact, c_fda=c)
    if track == "ground":
        return linear.rail_quarter_car(car, fda, c_fda=c)
    raise ValueError(f"track must be 'B' or 'ground', not {track!r}")


def carbody_magnitude(sysm: linear.LinearSystem, omega, kind: str = "displacement"):
    """|H| from the rail input to the car body z_c (m/m, or m/s^2 per m).

    Parameters
    ----------
    sysm : LinearSystem
        The quarter car (e.g. from ``quarter_car_system``).
    omega : array_like
        Angular frequencies [rad/s].
    kind : str
        "displacement", "velocity" or "acceleration" (see ``linear.output_response``).
    """
    return np.abs(linear.output_response(sysm, omega, "z_c", kind)[:, 0])


@dataclass
class TuningResult:
    """Result of ``tune_k_pi``.

    Attributes
    ----------
    k_pi : tuned plunger spring [N/m]; equal peaks, or (merged) the lowest single peak
    peaks : the two equal peaks (low, high frequency), or the one merged peak
    valley : minimum between them (None if merged)
    fda : the FDA with the tuned k_pi
    amplitude : X used [m]
    conventional_peak : the car-body peak without FDA in the same band
    kind : "displacement" or "acceleration"
    """

    k_pi: float
    peaks: list[Peak]
    valley: Peak | None
    fda: FDAParams
    amplitude: float
    conventional_peak: Peak
    kind: str

    @property
    def merged(self) -> bool:
        """True if the peaks merged (no equal-peak point; k_pi is the minimax one)."""
        return self.valley is None

    @property
    def peak_height(self) -> float:
        """Height of the (equal) peaks, or of the single merged peak."""
        return max(p.height for p in self.peaks) if self.peaks else math.nan

    @property
    def peak_reduction(self) -> float:
        """1 - peak / conventional peak [-]."""
        return 1.0 - self.peak_height / self.conventional_peak.height

    @property
    def valley_ratio(self) -> float:
        """Valley / peak height [-] (1 = flat top, also for merged peaks)."""
        return self.valley.height / self.peak_height if self.valley else 1.0

    def summary(self) -> str:
        """One line for reports."""
        pk = ", ".join(f"{p.freq_hz:.3f} Hz: {p.height:.4g}" for p in self.peaks)
        return (f"alpha {self.fda.alpha:g}, X {self.amplitude:g} m: k_pi = {self.k_pi:.5g} N/m; "
                f"peaks {pk}; valley/peak {self.valley_ratio:.3f}; conventional peak "
                f"{self.conventional_peak.height:.4g} at {self.conventional_peak.freq_hz:.3f} Hz")


def tune_k_pi(car: linear.RailQuarterCar, fda: FDAParams, amplitude: float, *,
              track: str = "B", k_contact: float | None = None, kind: str = "displacement",
              f_band: tuple[float, float] = (0.2, 3.0),
              k_bounds: tuple[float, float] | None = None) -> TuningResult:
    """Tune k_pi for two equal car-body peaks (Den Hartog), the study's Fig. 4.4 step.

    Parameters
    ----------
    car : RailQuarterCar
    fda : FDAParams (its k_pi is the start value only through k_bounds' default)
    amplitude : X of z_pi - z_c [m] for c_fda(w) = 8/(3 pi) C_q w X
    track, k_contact : see ``quarter_car_system``
    kind : "displacement" (default, the study's |z_c/z_0|) or "acceleration"
    f_band : band [Hz] holding the car-body mode and the absorber, not the bogie
    k_bounds : search range [N/m]; default a factor 10 around the plunger's
        effective mass times the conventional car-body frequency squared

    Returns
    -------
    TuningResult
    """
    wb = (2 * math.pi * f_band[0], 2 * math.pi * f_band[1])
    conv = quarter_car_system(car, None, track=track, k_contact=k_contact)
    conv_max, _ = find_extrema(lambda w: carbody_magnitude(conv, w, kind), wb)
    conv_peak = max(conv_max, key=lambda p: p.height)
    if k_bounds is None:
        k_ref = fda.plunger_effective_mass * conv_peak.omega ** 2
        k_bounds = (k_ref / 10, k_ref * 10)

    def mag_k(k, w):
        s = quarter_car_system(car, replace(fda, k_pi=k), amplitude, track, k_contact)
        return carbody_magnitude(s, w, kind)

    k, pk, val = tune_equal_peaks(mag_k, k_bounds, wb)
    return TuningResult(k, pk, val, replace(fda, k_pi=k), amplitude, conv_peak, kind)


@dataclass
class DesignResult:
    """Result of ``design_fda``: every alpha tried, and the accepted one."""

    steps: list[TuningResult]
    chosen: TuningResult | None
    criterion: str


def design_fda(car: linear.RailQuarterCar, fda: FDAParams, amplitude: float | Callable, *,
               alphas: Sequence[float] = (10, 20, 50, 100, 200), valley_ratio: float = 0.9,
               target_peak_ratio: float | None = None, **tune_kwargs) -> DesignResult:
    """The alpha iteration of Fig. 4.4: raise alpha until the damping suffices.

    For each alpha (increasing), k_pi is tuned by ``tune_k_pi``. The design is
    accepted at the first alpha whose equal-peak response has valley/peak >=
    ``valley_ratio`` or merged peaks, and (if given) peak <= ``target_peak_ratio``
    x the conventional peak.

    Parameters
    ----------
    car : RailQuarterCar
        The quarter car.
    fda : FDAParams
        The geometry (R, stroke, beta, rho, m_pi); alpha is varied.
    amplitude : float or callable
        X [m], or a callable FDAParams -> X (e.g. a quasi-linear estimate
        or a nonlinear run per alpha).
    alphas : sequence of float
        The area ratios to try, increasing.
    valley_ratio : float
        Least valley/peak height of an accepted design [-].
    target_peak_ratio : float or None
        Highest accepted peak as a fraction of the conventional car's peak [-];
        None: no limit.
    **tune_kwargs
        Passed on to ``tune_k_pi`` (track, k_contact, kind, f_band, k_bounds).
    """
    steps = []
    chosen = None
    crit = (f"valley/peak >= {valley_ratio} (or merged peaks)"
            + (f" and peak <= {target_peak_ratio} x conventional" if target_peak_ratio else ""))
    for al in alphas:
        f = replace(fda, alpha=float(al))
        X = amplitude(f) if callable(amplitude) else amplitude
        res = tune_k_pi(car, f, X, **tune_kwargs)
        steps.append(res)
        flat = res.merged or res.valley_ratio >= valley_ratio
        low = target_peak_ratio is None or res.peak_height <= target_peak_ratio * \
            res.conventional_peak.height
        if flat and low:
            chosen = res
            break
    return DesignResult(steps, chosen, crit)


def random_amplitude(car: linear.RailQuarterCar, fda: FDAParams, psd: Callable,
                     speed: float, lambda_min: float, lambda_max: float, *,
                     peak_factor: float = math.sqrt(2.0), track: str = "B",
                     k_contact: float | None = None, n: int = 1500) -> float:
    """Quasi-linear estimate of X for random excitation, instead of a nonlinear run.

    Solves X = peak_factor * sigma_rel(X) by Brent's method, sigma_rel the
    frequency-domain rms of z_pi - z_c with c_fda(w) = 8/(3 pi) C_q w X.
    peak_factor sqrt(2) makes X the amplitude of a sine of the same rms.

    Parameters
    ----------
    car : RailQuarterCar
        The quarter car.
    fda : FDAParams
        The FDA (its k_pi and alpha as given).
    psd : callable
        Omega [rad/m] -> one-sided S [m^2/(rad/m)].
    speed : float
        [m/s].
    lambda_min, lambda_max : float
        The wavelength band [m].
    peak_factor : float
        X / sigma_rel [-].
    track, k_contact
        See ``quarter_car_system``.
    n : int
        Grid points of the rms integral (``linear.rms_from_psd``).
    """
    def sigma(X):
        s = quarter_car_system(car, fda, X, track, k_contact)
        h = lambda w: linear.output_response(s, w, "fda_rel")[:, 0]  # noqa: E731
        return float(linear.rms_from_psd(h, psd, speed, lambda_min, lambda_max, n))

    g = lambda X: X - peak_factor * sigma(X)  # noqa: E731
    hi = peak_factor * sigma(1e-9)
    return float(scipy.optimize.brentq(g, 1e-9, max(hi, 2e-9), rtol=1e-6))


def sweep_k_pi_linear(car: linear.RailQuarterCar, fda: FDAParams, amplitude: float,
                      k_values, psd: Callable, speed: float, lambda_min: float,
                      lambda_max: float, *, kind: str = "acceleration", track: str = "B",
                      k_contact: float | None = None, n: int = 2000) -> dict:
    """Linear version of the study's k_pi sweep (Fig. 4.19): car-body rms vs k_pi.

    Returns {"k_pi": array, "rms": array, "rms_conventional": float} with the
    frequency-domain rms of the car-body output ``kind`` (m/s^2 or m) for the
    spatial PSD at ``speed`` in the band [lambda_min, lambda_max].

    Parameters
    ----------
    car : RailQuarterCar
        The quarter car.
    fda : FDAParams
        The FDA; its k_pi is replaced by each of ``k_values``.
    amplitude : float
        X of z_pi - z_c [m] for c_fda(w) = 8/(3 pi) C_q w X.
    k_values : array_like
        The plunger springs k_pi [N/m] to evaluate.
    psd : callable
        Omega [rad/m] -> one-sided S [m^2/(rad/m)].
    speed : float
        [m/s].
    lambda_min, lambda_max : float
        The wavelength band [m].
    kind : str
        Car-body output: "acceleration" (m/s^2) or "displacement" (m).
    track, k_contact
        See ``quarter_car_system``.
    n : int
        Grid points of the rms integral (``linear.rms_from_psd``).
    """
    def rms(s):
        h = lambda w: linear.output_response(s, w, "z_c", kind)[:, 0]  # noqa: E731
        return float(linear.rms_from_psd(h, psd, speed, lambda_min, lambda_max, n))

    k_values = np.asarray(k_values, float)
    vals = np.array([rms(quarter_car_system(car, replace(fda, k_pi=float(k)), amplitude,
                                            track, k_contact)) for k in k_values])
    return {"k_pi": k_values, "rms": vals,
            "rms_conventional": rms(quarter_car_system(car, None, track=track,
                                                       k_contact=k_contact))}

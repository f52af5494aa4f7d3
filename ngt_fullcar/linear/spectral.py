"""Spectral and quasi-linear analysis: profile transfer, rms under track spectra, the FDA.

Frequency-domain integrals of the responses of ``ngt_fullcar.linear.lti`` under the
spectra of ``ngt_fullcar.track``, and the quasi-linear (equivalent-damping) FDA of
the study (Eq. 2.40/2.43), harmonic and statistical.

Conventions: a harmonic profile exp(j Omega s) reaches a wheel at x_i along the car
with the phase factor exp(+j omega x_i / v), omega = Omega v, relative to the car-body
centre. Crosslevel phi (rad): z_left = z_v + h phi, z_right = z_v - h phi, h = 0.75 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import scipy.optimize

from ..constants import SECONDARY_POINTS
from ..fda import FDAParams
from ..parameters import CarbodyParams, ContactParams, TrackModelParams, VehicleParams
from .assembly import full_car
from .lti import (LinearSystem, LowRankResponse, _c_value, frequency_response,
                  outputs_response)


def profile_inputs(sysm: LinearSystem, omega, speed: float, excitation: str = "vertical",
                   half_gauge: float = 0.75) -> np.ndarray:
    """Input vector per unit profile amplitude at the car-body centre, (n_omega, n_in).

    A vertical profile z_v(s) shared by all wheels reaches input m (at x_m) with
    exp(+j w x_m / v). A crosslevel phi(s) [rad] gives +-half_gauge phi on the
    left/right rail (input_side +1 / -1). Quarter cars have input_side 0, so
    they see no crosslevel. An alignment (lateral) profile y_a(s) [m] reaches the
    lateral track inputs of the car in 3-D (``input_kind`` "y").

    Parameters
    ----------
    sysm : LinearSystem
        The system (its ``input_x``, ``input_side`` and input kinds are used).
    omega : float or array-like
        Angular frequencies [rad/s].
    speed : float
        The vehicle speed [m/s].
    excitation : str
        "vertical", "crosslevel" or "lateral".
    half_gauge : float
        Half the gauge h [m] for the crosslevel.
    """
    w = np.atleast_1d(np.asarray(omega, float))
    phase = np.exp(1j * w[:, None] * sysm.input_x[None] / speed)
    if excitation == "vertical":
        return phase * sysm.kind_mask("z")[None]
    if excitation == "crosslevel":
        return phase * (half_gauge * sysm.input_side[None] * sysm.kind_mask("z")[None])
    if excitation == "lateral":
        return phase * sysm.kind_mask("y")[None]
    raise ValueError(f"excitation must be 'vertical', 'crosslevel' or 'lateral', not {excitation!r}")


def profile_transfer(sysm: LinearSystem, omega, speed: float, outputs: str | Sequence[str],
                     kind: str = "acceleration", excitation: str = "vertical",
                     half_gauge: float = 0.75, H: np.ndarray | None = None) -> np.ndarray:
    """Transfer from a track profile (vertical [m] or crosslevel [rad]) to outputs.

    Includes the wheelbase time delays. Returns (n_omega,) for one output name,
    (n_omega, n_outputs) for a sequence.

    Parameters
    ----------
    sysm : LinearSystem
        The system.
    omega : float or array-like
        Angular frequencies [rad/s].
    speed : float
        The vehicle speed [m/s].
    outputs : str or sequence of str
        One output name or several.
    kind : str
        "displacement", "velocity" or "acceleration".
    excitation : str
        "vertical", "crosslevel" or "lateral" (as in ``profile_inputs``).
    half_gauge : float
        Half the gauge [m] for the crosslevel.
    H : array, optional
        A precomputed ``frequency_response`` on ``omega`` (None: computed).
    """
    single = isinstance(outputs, str)
    names = [outputs] if single else list(outputs)
    w = np.atleast_1d(np.asarray(omega, float))
    u = profile_inputs(sysm, w, speed, excitation, half_gauge)
    out = np.sum(outputs_response(sysm, w, names, kind, H) * u[:, None, :], axis=2)
    return out[:, 0] if single else out


# ==========================================================================
# FDA equivalent damping and quasi-linear harmonic response
# ==========================================================================

def equivalent_damping(fda: FDAParams, omega, amplitude):
    """c_fda = 8 / (3 pi) C_q omega X [N s/m] (Eq. 2.40/2.43).

    Parameters
    ----------
    fda : FDAParams
        The FDA (its quadratic coefficient ``C_q`` is used).
    omega : float or array-like
        Angular frequency [rad/s].
    amplitude : float or array-like
        Amplitude X of z_pi - z_c [m].
    """
    return 8.0 / (3.0 * np.pi) * fda.C_q * np.asarray(omega, float) * np.asarray(amplitude, float)


def c_fda_law(fda: FDAParams, amplitude: float) -> Callable[[np.ndarray], np.ndarray]:
    """omega -> c_fda(omega, X) for a fixed amplitude X [m] (the study's Fig. 4.4 model)."""
    return lambda omega: equivalent_damping(fda, omega, amplitude)


@dataclass
class HarmonicResult:
    """Quasi-linear harmonic steady state (``quasi_linear_harmonic``).

    amplitude_rel : X = |z_pi - z_c| [m]; c_fda : [N s/m]; q : complex DOF
    amplitudes [m, rad] (z = Re(q exp(j w t)) for input u = Re(U exp(j w t)));
    outputs : complex amplitudes of the displacement-level outputs.
    """

    omega: float
    amplitude_rel: float
    c_fda: float
    q: np.ndarray
    outputs: dict[str, complex]


def quasi_linear_harmonic(sysm: LinearSystem, omega: float, input_amplitude,
                          rel_output: str = "fda_rel", rtol: float = 1e-10) -> HarmonicResult:
    """Self-consistent harmonic response with c_fda = 8/(3 pi) C_q w X (one FDA).

    Solves X = |H_rel(w; c_fda(w, X))| |U| for X by Brent's method; the
    relative-motion amplitude falls monotonically with damping, so the root is
    unique.

    Parameters
    ----------
    sysm : LinearSystem
        A system with ``fda`` set (e.g. ``rail_quarter_car_track``).
    omega : float
        Excitation angular frequency [rad/s].
    input_amplitude : float or (n_in,) complex
        Amplitude of the rail input u [m] (complex for phased multi-input).
    rel_output : str
        The output giving z_pi - z_c.
    rtol : float
        Relative tolerance of Brent's method on X.
    """
    if sysm.fda is None:
        raise ValueError("the system has no FDA")
    U = np.atleast_1d(np.asarray(input_amplitude, complex))
    if U.size == 1 and len(sysm.input_names) > 1:
        U = U * np.ones(len(sysm.input_names))

    def solve(X):
        s = sysm.with_c_fda(float(equivalent_damping(sysm.fda, omega, X)))
        H = frequency_response(s, [omega])[0]
        return s, H @ U

    o = sysm.outputs[rel_output]

    def g(X):
        _, q = solve(X)
        return X - abs(o.q @ q + o.u @ U)

    # bracket the root: g < 0 for small X (little damping, large motion), g > 0 for
    # large X; c = 0 itself may be singular (undamped resonance), so start at |U|
    lo = hi = max(float(np.max(np.abs(U))), 1e-12)
    if g(hi) < 0:
        while g(hi) < 0:
            lo, hi = hi, hi * 4
    else:
        while g(lo) >= 0 and lo > 1e-30:
            hi, lo = lo, lo / 4
    X = scipy.optimize.brentq(g, lo, hi, xtol=1e-300, rtol=rtol) if g(lo) < 0 else 0.0
    s, q = solve(X)
    jw = 1j * omega
    outs = {}
    for nm, oo in s.outputs.items():
        rq, ru, rqd, rud, rqdd, rudd = oo.rows(s.n, len(s.input_names))
        outs[nm] = complex((rq + jw * rqd + jw ** 2 * rqdd) @ q
                           + (ru + jw * rud + jw ** 2 * rudd) @ U)
    return HarmonicResult(omega, float(X), float(equivalent_damping(sysm.fda, omega, X)), q, outs)


# ==========================================================================
# frequency-domain rms
# ==========================================================================

def rms_from_psd(H_func, psd_func, speed: float, lambda_min: float, lambda_max: float,
                 n: int = 4000) -> np.ndarray | float:
    """rms of an output for a spatial PSD input, by sigma^2 = int |H(w)|^2 S_t(w) dw.

    Convention: ``psd_func(Omega)`` is a ONE-SIDED spatial PSD [m^2/(rad/m)] (or
    rad^2/(rad/m) for crosslevel) with sigma_z^2 = int_0^inf S(Omega) dOmega.
    At speed v the temporal one-sided PSD is S_t(w) = S(w / v) / v [m^2/(rad/s)],
    w = v Omega; the integral runs over the wavelength band
    w in [2 pi v / lambda_max, 2 pi v / lambda_min] on a logarithmic grid of ``n``
    points (trapezoidal rule in Omega).

    Parameters
    ----------
    H_func : callable or sequence of callables
        omega [rad/s] -> transfer (n_omega,) or (n_omega, n_out).
    psd_func : callable or sequence of callables (same length)
        Omega [rad/m] -> S(Omega). Independent inputs (vertical, crosslevel): the
        variances of the pairs add.
    speed : v [m/s]
    lambda_min, lambda_max : wavelength band [m]
    n : grid points

    Returns
    -------
    rms (float, or (n_out,) array).
    """
    if callable(H_func):
        H_func, psd_func = [H_func], [psd_func]
    if len(H_func) != len(psd_func):
        raise ValueError("H_func and psd_func must pair up")
    Om = np.geomspace(2 * np.pi / lambda_max, 2 * np.pi / lambda_min, n)
    w = speed * Om
    var = 0.0
    for h, s in zip(H_func, psd_func):
        Hw = np.asarray(h(w))
        S = np.asarray(s(Om), float)
        integrand = np.abs(Hw) ** 2 * (S if Hw.ndim == 1 else S[:, None])
        var = var + np.trapezoid(integrand, Om, axis=0)   # == int |H|^2 S(w/v)/v dw
    return np.sqrt(var)


def band_variances(sysm: LinearSystem, outputs: dict, psds: dict, speed: float,
                   lambda_min: float, lambda_max: float, n: int = 4000,
                   half_gauge: float = 0.75, H: np.ndarray | None = None) -> dict:
    """Variances of outputs of several kinds under independent profile excitations.

    ``rms_from_psd`` for many outputs at once: one frequency response on its grid
    (``n`` log-spaced wavenumbers of the band, trapezoidal rule), shared by every output
    and excitation.

    Parameters
    ----------
    sysm : LinearSystem
        The system.
    outputs : dict
        Output name -> kind ("displacement", "velocity", "acceleration").
    psds : dict
        Excitation ("vertical", "crosslevel") -> one-sided spatial PSD callable
        (or None: that excitation is left out).
    speed : float
        The vehicle speed [m/s].
    lambda_min, lambda_max : float
        The wavelength band [m].
    n : int
        Grid points.
    half_gauge : float
        Half the gauge [m] for the crosslevel.
    H : array, optional
        A precomputed ``frequency_response`` on that grid (w = speed * Omega).

    Returns
    -------
    dict excitation -> (n_out,) variances, in the order of ``outputs``.
    """
    Om = np.geomspace(2 * np.pi / lambda_max, 2 * np.pi / lambda_min, n)
    w = speed * Om
    H = frequency_response(sysm, w) if H is None else H
    names = list(outputs)
    Y = np.empty((len(w), len(names), len(sysm.input_names)), complex)
    for kind in set(outputs.values()):
        idx = [i for i, nm in enumerate(names) if outputs[nm] == kind]
        Y[:, idx, :] = outputs_response(sysm, w, [names[i] for i in idx], kind, H)
    out = {}
    for e, psd in psds.items():
        if psd is None:
            continue
        h = np.sum(Y * profile_inputs(sysm, w, speed, e, half_gauge)[:, None, :], axis=2)
        S = np.asarray(psd(Om), float)
        out[e] = np.trapezoid(np.abs(h) ** 2 * S[:, None], Om, axis=0)
    return out


def fullcar_floor_rms(sysm: LinearSystem, psd_vertical, psd_crosslevel, speed: float,
                      lambda_min: float, lambda_max: float, n: int = 4000,
                      outputs: Sequence[str] = ("floor_front", "floor_centre", "floor_rear"),
                      kind: str = "acceleration", half_gauge: float = 0.75,
                      H: np.ndarray | None = None) -> dict:
    """Frequency-domain rms of floor outputs for vertical + crosslevel irregularities.

    Returns {output: {"vertical": rms, "crosslevel": rms, "total": rms}} in m/s^2
    (for kind="acceleration").

    Parameters
    ----------
    sysm : LinearSystem
        The full car.
    psd_vertical : callable
        One-sided spatial PSD of the vertical profile, Omega [rad/m] -> [m^2/(rad/m)].
    psd_crosslevel : callable or None
        One-sided spatial PSD of the crosslevel [rad^2/(rad/m)] (None: left out).
    speed : float
        The vehicle speed [m/s].
    lambda_min, lambda_max : float
        The wavelength band [m].
    n : int
        Grid points.
    outputs : sequence of str
        The output names.
    kind : str
        "displacement", "velocity" or "acceleration".
    half_gauge : float
        Half the gauge [m] for the crosslevel.
    H : array, optional
        As in ``band_variances``.
    """
    var = band_variances(sysm, {nm: kind for nm in outputs},
                         {"vertical": psd_vertical, "crosslevel": psd_crosslevel}, speed,
                         lambda_min, lambda_max, n, half_gauge, H)
    rv = np.sqrt(var["vertical"])
    rc = np.sqrt(var["crosslevel"]) if "crosslevel" in var else np.zeros(len(outputs))
    return {nm: {"vertical": float(rv[k]), "crosslevel": float(rc[k]),
                 "total": float(math.hypot(rv[k], rc[k]))} for k, nm in enumerate(outputs)}


def fullcar_quasi_linear(vehicle: VehicleParams | None, fda: FDAParams, psd_vertical,
                         psd_crosslevel, speed: float, lambda_min: float,
                         lambda_max: float, *, law: str = "harmonic",
                         peak_factor: float = math.sqrt(2.0), n: int = 2000,
                         track: TrackModelParams | None = None,
                         contact: ContactParams | None = None, rtol: float = 1e-6,
                         carbody: CarbodyParams | None = None, solver: str = "direct") -> dict:
    """Quasi-linear full car with four FDAs under random irregularities.

    One equivalent damping is shared by the four FDAs, found self-consistently
    (Brent) from the quadratic mean over the four points of the relative motion:

    * ``law="harmonic"`` (the study's Eq. 2.43): c(w) = 8/(3 pi) C_q w X with
      X = peak_factor * sigma_rel (sqrt(2): the amplitude of a sine of equal rms);
    * ``law="gaussian"`` (statistical linearization of C_q v|v| for a Gaussian
      v_rel): c = sqrt(8/pi) C_q sigma_vrel, constant in w.

    Parameters
    ----------
    vehicle : VehicleParams or None
        The vehicle (None: the NGT defaults).
    fda : FDAParams
        The FDA at each of the four secondary points.
    psd_vertical, psd_crosslevel : callable
        One-sided spatial PSDs of the vertical profile [m^2/(rad/m)] and the crosslevel
        [rad^2/(rad/m)], Omega [rad/m] -> S(Omega).
    speed : float
        The vehicle speed [m/s].
    lambda_min, lambda_max : float
        The wavelength band [m].
    law : str
        "harmonic" or "gaussian" (above).
    peak_factor : float
        X / sigma_rel of the harmonic law.
    n : int
        Wavenumbers of the grid.
    track, contact : TrackModelParams, ContactParams, optional
        As in ``full_car`` (None: the defaults).
    rtol : float
        The relative tolerance of the fixed point.
    carbody : CarbodyParams, optional
        As in ``full_car``.
    solver : str
        "direct" solves the dynamic stiffness at every damping value the fixed
        point tries; "low-rank" (constant-in-w laws only) solves it once, at the first
        value, and updates it for the others exactly (Woodbury: the FDA damping matrix
        has the rank of the number of FDAs, ``LowRankResponse``), several times faster;
        the two agree to round-off (tests/test_linear_lowrank.py).

    Returns
    -------
    dict with ``sigma_rel`` [m], ``sigma_vrel`` [m/s], ``c_fda`` (float, or the
    law's value at 1 rad/s for "harmonic") [N s/m], ``amplitude`` X [m] (harmonic),
    ``floor`` = ``fullcar_floor_rms`` result [m/s^2], ``system``,
    ``frequency_response`` (its ``frequency_response`` on the grid of ``n``
    wavenumbers, for ``band_variances``).
    """
    if solver not in ("direct", "low-rank"):
        raise ValueError(f"solver must be 'direct' or 'low-rank', not {solver!r}")
    if solver == "low-rank" and law != "gaussian":
        raise ValueError("solver='low-rank' needs a damping constant in w (law='gaussian')")
    base = full_car(vehicle, track, contact, fda, carbody=carbody)
    rel = [f"fda_rel_{p}" for p in SECONDARY_POINTS]
    Om = np.geomspace(2 * np.pi / lambda_max, 2 * np.pi / lambda_min, n)
    w = speed * Om
    S = {"vertical": np.asarray(psd_vertical(Om), float),
         "crosslevel": np.asarray(psd_crosslevel(Om), float)}
    U = {e: profile_inputs(base, w, speed, e) for e in S}
    response = LowRankResponse(base, w) if solver == "low-rank" else None

    def stats(c):
        # one solve per damping value, reused for both kinds and excitations (this is
        # rms_from_psd's integral written out on the same grid)
        s = base.with_c_fda(c)
        H = frequency_response(s, w) if response is None else response(c)
        Y = outputs_response(s, w, rel, "displacement", H)          # (n_w, 4, n_in)
        var = {"displacement": np.zeros(len(rel)), "velocity": np.zeros(len(rel))}
        for e in S:
            h = np.sum(Y * U[e][:, None, :], axis=2)
            for kind, p in (("displacement", 0), ("velocity", 1)):
                hk = h * (1j * w[:, None]) ** p
                var[kind] += np.trapezoid(np.abs(hk) ** 2 * S[e][:, None], Om, axis=0)
        out = {kind: float(np.sqrt(np.mean(v))) for kind, v in var.items()}
        return s, out, H

    memo: dict = {}
    if law == "harmonic":
        c_of = lambda X: c_fda_law(fda, X)  # noqa: E731

        def g(X):
            if X not in memo:
                memo[X] = X - peak_factor * stats(c_of(X))[1]["displacement"]
            return memo[X]
    elif law == "gaussian":
        c_of = lambda sv: math.sqrt(8 / math.pi) * fda.C_q * sv  # noqa: E731

        def g(sv):
            if sv not in memo:
                memo[sv] = sv - stats(c_of(sv))[1]["velocity"]
            return memo[sv]
    else:
        raise ValueError(f"law must be 'harmonic' or 'gaussian', not {law!r}")
    # g(p) = p - out(p) rises with p (more damping, less relative motion), so one
    # evaluation at a guess brackets the root: it lies between p0 and out(p0)
    p0 = 1e-2 if law == "gaussian" else 5e-3
    g0 = g(p0)
    if g0 == 0.0:
        p = p0
    else:
        p1 = p0 - g0                     # = out(p0)
        lo, hi = (p0, p1) if g0 < 0 else (p1, p0)
        lo = max(lo, 1e-12)
        while g(hi) < 0:                 # out() at the bound can only move it outward
            lo, hi = hi, hi * 4
        while g(lo) > 0 and lo > 1e-12:
            lo /= 4
        p = scipy.optimize.brentq(g, lo, hi, rtol=rtol)
    c = c_of(p)
    s, st, H = stats(c)
    # the floor on the same grid, with the same frequency response
    floor = fullcar_floor_rms(s, psd_vertical, psd_crosslevel, speed, lambda_min, lambda_max, n,
                              H=H)
    return {"sigma_rel": st["displacement"], "sigma_vrel": st["velocity"],
            "amplitude": p if law == "harmonic" else math.sqrt(2) * st["displacement"],
            "c_fda": float(_c_value(c, 1.0)) if law == "harmonic" else float(c),
            "floor": floor, "system": s, "frequency_response": H}


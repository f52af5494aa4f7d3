"""Equivalent conicity of a wheel-rail pair against the amplitude (EN 15302).

Two of EN 15302's methods, from the rolling-radius difference Delta r(y) of a contact
table:

* **harmonic linearization** (``equivalent_conicity``): the conicity of the cone
  whose Delta r has the same first harmonic along a sinusoidal path of amplitude y0,
  tan gamma_e = 1 / (pi y0) * integral over 0..2 pi of Delta r(y0 sin t) / 2 sin t dt;
* **the kinematic wavelength** (``kinematic_wavelength_conicity``): Klingel's motion
  y'' = -Delta r(y) / (2 r0 e0) along the track, its wavelength L for the amplitude y0
  from the energy integral, and the cone of the same wavelength,
  tan gamma_e = e0 r0 (2 pi / L)^2.

For conical wheels both give the cone's conicity exactly (tests/test_profiles.py).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError


def _delta_r(table):
    y, dr = np.asarray(table.y, float), np.asarray(table.delta_r, float)
    return lambda q: np.interp(q, y, dr)


def _check(table, amplitudes):
    a = np.atleast_1d(np.asarray(amplitudes, dtype=float))
    if np.any(~np.isfinite(a)) or np.any(a <= 0) or np.any(a > np.max(np.abs(table.y))):
        raise ParameterError(f"amplitudes must be in (0, {np.max(np.abs(table.y)) * 1e3:g}] mm "
                             "(the table's range)")
    return a


def equivalent_conicity(table, amplitudes, n: int = 2048) -> np.ndarray:
    """Harmonic linearization of Delta r: tan gamma_e at each amplitude [m] (module docstring).

    Parameters
    ----------
    table : ContactTable
        The contact functions (``y`` and ``delta_r``).
    amplitudes : array_like
        Amplitudes y0 [m], within the table.
    n : int
        Points of the integral over one period.
    """
    a = _check(table, amplitudes)
    dr = _delta_r(table)
    t = (np.arange(n) + 0.5) * 2 * np.pi / n
    return np.array([np.mean(dr(y0 * np.sin(t)) / 2 * np.sin(t)) * 2 / y0 for y0 in a])


def kinematic_wavelength_conicity(table, amplitudes, n: int = 4000):
    """tan gamma_e from the kinematic wavelength at each amplitude [m] (module docstring).

    Returns ``(conicity, wavelength)`` arrays; e0 is the table's contact semi-width and r0
    its taping-line radius.

    Parameters
    ----------
    table : ContactTable
        The contact functions (``y`` and ``delta_r``).
    amplitudes : array_like
        Amplitudes y0 [m], within the table.
    n : int
        Points of the integral over a quarter period.
    """
    a = _check(table, amplitudes)
    dr = _delta_r(table)
    r0, e0 = table.wheel_radius, table.contact_semi_width
    ygrid = np.linspace(0.0, np.max(np.abs(table.y)), 20001)
    # the potential V(y) = integral of Delta r / (2 r0 e0) (the odd part of Delta r)
    f = (dr(ygrid) - dr(-ygrid)) / 2 / (2 * r0 * e0)
    V = np.concatenate([[0.0], np.cumsum((f[1:] + f[:-1]) / 2 * np.diff(ygrid))])
    th = (np.arange(n) + 0.5) * (np.pi / 2) / n
    lam, L = [], []
    for y0 in a:
        dv = np.interp(y0, ygrid, V) - np.interp(y0 * np.sin(th), ygrid, V)
        if np.any(dv <= 0):
            raise ParameterError(f"the wheelset does not oscillate at {y0 * 1e3:g} mm: Delta r "
                                 "does not restore it (not a wheel-rail pair that centres)")
        wl = 4 * np.sum(y0 * np.cos(th) / np.sqrt(2 * dv)) * (np.pi / 2) / n
        L.append(wl)
        lam.append(e0 * r0 * (2 * np.pi / wl) ** 2)
    return np.array(lam), np.array(L)

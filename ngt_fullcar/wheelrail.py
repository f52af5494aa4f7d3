"""Wheel-rail contact mechanics: the Hertz ellipse and Kalker's linear creep coefficients.

* ``hertz_ellipse``: the semi-axes of the elliptical Hertz contact from the normal
  load and the principal relative curvatures (the exact solution with complete elliptic
  integrals);
* ``kalker_coefficients``: C11, C22, C23, C33 of Kalker's linear theory against the
  ellipse ratio and Poisson's ratio (his table, interpolated);
* ``creep_coefficients``: f11 = G a b C11, f22 = G a b C22, f23 = G (ab)^1.5 C23,
  f33 = G (ab)^2 C33 at a wheel's normal load.

Linear theory (forces on the wheel, Kalker 1967/1990): F_x = -f11 xi_x,
F_y = -f22 xi_y - f23 phi, M_z = f23 xi_y - f33 phi, for the longitudinal, lateral and
spin creepages xi_x, xi_y [-], phi [1/m].

Sources
-------
[K90]  J. J. Kalker, *Three-dimensional elastic bodies in rolling contact*, Kluwer 1990,
       Table E.3 (C11, C22, C23 for nu = 0, 0.25, 0.5), as tabulated in the CONTACT
       code (github eve70a/CONTACT, src/m_hertz.f90, routine ``linrol``, snapshot
       d431cdbd) and transcribed independently in wenquantongxin/OpenRailVehicleDynamics
       (libs/wheel_rail_contact/src/kalker_coefficient_table.cc, 84ea1c80).
[C33]  C33 for nu = 0.25, whose C11, C22, C23 columns equal [K90]'s: github
       zzh158shallow-tech/JBG_SDITT, SDITT-RW-FT-250728/Par_Con.m (6d7a1668). No C33 for
       other Poisson ratios was found; [A] C33 is taken at nu = 0.25 for every nu (it
       enters only the spin moment, a small term).
[H]    The Hertz solution in elliptic integrals as in CONTACT (src/m_hertz.f90, hzcalc3d):
       A/B = (K - E) / (E / (1 - e^2) - K), c = sqrt(ab) = (3 N rho E(e) / (4 pi E* sqrt(g)))^(1/3),
       rho = 2 / (A + B), g = b/a <= 1, e^2 = 1 - g^2, 1/E* = 2 (1 - nu^2) / E. Checked in
       tests/test_wheelrail.py against CONTACT's published examples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from . import reference
from .errors import ParameterError

#: the ellipse ratios g of Kalker's table (the same for a <= b, g = a/b, and a >= b, g = b/a)
_G = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0])
#: Poisson ratios of Kalker's table
_NU = (0.0, 0.25, 0.5)
_TABLE = reference.KALKER_C11_C22_C23
_C33 = reference.KALKER_C33


def _nu_weights(nu: float) -> tuple[float, float, float]:
    """Quadratic Lagrange weights through nu = 0, 0.25, 0.5."""
    return (8 * (nu - 0.25) * (nu - 0.5), -16 * nu * (nu - 0.5), 8 * nu * (nu - 0.25))


def kalker_coefficients(a_over_b: float, nu: float) -> dict:
    """Kalker's C11, C22, C23, C33 for the ellipse ratio a/b and Poisson's ratio nu.

    Parameters
    ----------
    a_over_b : float
        Semi-axis in the rolling direction over the lateral one, in [0.1, 10].
    nu : float
        Poisson's ratio, in [0, 0.5].

    Returns
    -------
    dict with ``C11``, ``C22``, ``C23``, ``C33`` [-]

    Notes
    -----
    As CONTACT does ([K90]): linear in g = min(a/b, b/a) between the table's rows, then a
    quadratic Lagrange interpolation in nu through 0, 0.25 and 0.5, applied to 1/C.
    """
    r = float(a_over_b)
    if not (0.1 - 1e-12 <= r <= 10.0 + 1e-12) or not math.isfinite(r):
        raise ParameterError(f"the contact ellipse ratio a/b = {r:g} is not allowed: must be in "
                             "[0.1, 10] (Kalker's table)")
    if not (0.0 <= nu <= 0.5):
        raise ParameterError(f"nu = {nu:g} is not allowed: must be in [0, 0.5]")
    case = "a<=b" if r <= 1.0 else "a>=b"
    g = r if r <= 1.0 else 1.0 / r
    w = _nu_weights(nu)
    out = {}
    for name, rows in _TABLE[case].items():
        inv = sum(wk / np.interp(g, _G, row) for wk, row in zip(w, rows))
        out[name] = float(1.0 / inv)
    out["C33"] = float(np.interp(g, _G, _C33[case]))
    return out


@dataclass(frozen=True)
class HertzContact:
    """The elliptical Hertz contact of one wheel: semi-axes, approach, peak pressure."""

    #: semi-axis in the rolling direction [m]
    a: float
    #: semi-axis in the lateral direction [m]
    b: float
    #: mutual approach of the bodies [m]
    approach: float
    #: peak pressure [Pa]
    p0: float


def hertz_ellipse(load: float, A: float, B: float, E: float, nu: float) -> HertzContact:
    """The Hertz contact ellipse of two bodies of the same material.

    Parameters
    ----------
    load : float
        Normal load N [N], > 0.
    A, B : float
        Relative curvatures [1/m] in the rolling (x) and the lateral (y) direction, > 0
        (A = 1/(2 r_wheel) for a rail straight along x; B = 1/(2 R_rail) + 1/(2 R_wheel,y)).
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio.

    Returns
    -------
    HertzContact
        The major semi-axis lies along the direction of the smaller curvature.
    """
    if not (load > 0 and A > 0 and B > 0 and E > 0 and 0 <= nu < 0.5):
        raise ParameterError(f"hertz_ellipse: load = {load:g} N, A = {A:g}, B = {B:g} 1/m, "
                             f"E = {E:g} Pa must be > 0 and nu = {nu:g} in [0, 0.5)")
    e_star = E / (2.0 * (1.0 - nu ** 2))
    lo, hi = min(A, B), max(A, B)
    ratio = lo / hi
    rho = 2.0 / (A + B)
    if ratio > 1.0 - 1e-12:
        g = 1.0
        Ee = math.pi / 2
        Ke = math.pi / 2
    else:
        if 1.0 - ratio < 1e-6:
            # nearly circular: the curvature ratio is 1 - 3 m / 4 + O(m^2) (below 1e-6 the
            # two differences of the closed form lose their digits)
            m = (1.0 - ratio) / 0.75
        else:
            def f(m):        # m = e^2; smaller/larger curvature against the eccentricity
                K, Ee_ = ellipk(m), ellipe(m)
                return (K - Ee_) / (Ee_ / (1.0 - m) - K) - ratio
            m = brentq(f, 1e-8, 1.0 - 1e-15, xtol=1e-16, rtol=1e-14)
        g = math.sqrt(1.0 - m)
        Ee, Ke = float(ellipe(m)), float(ellipk(m))
    c = (3.0 * load * rho * Ee / (4.0 * math.pi * e_star * math.sqrt(g))) ** (1.0 / 3.0)
    major, minor = c / math.sqrt(g), c * math.sqrt(g)
    a, b = (major, minor) if A <= B else (minor, major)
    approach = 2.0 * minor ** 2 * Ke / (rho * Ee)
    return HertzContact(a, b, approach, 3.0 * load / (2.0 * math.pi * a * b))


@dataclass(frozen=True)
class CreepCoefficients:
    """Kalker's linear creep coefficients of one wheel at its normal load."""

    #: longitudinal [N]
    f11: float
    #: lateral [N]
    f22: float
    #: lateral-spin [N m]
    f23: float
    #: spin [N m^2]
    f33: float
    #: the contact ellipse they were computed for
    contact: HertzContact

    def to_dict(self) -> dict:
        return {"f11_N": self.f11, "f22_N": self.f22, "f23_Nm": self.f23, "f33_Nm2": self.f33,
                "a_m": self.contact.a, "b_m": self.contact.b}


def creep_coefficients(load: float, wheel_radius: float, rail_crown_radius: float, E: float,
                       nu: float, wheel_transverse_radius: float = math.inf) -> CreepCoefficients:
    """f11, f22, f23, f33 of a wheel (Kalker's linear theory with the Hertz ellipse).

    Parameters
    ----------
    load : float
        Normal load [N].
    wheel_radius : float
        Rolling radius [m] (the rail is straight along x).
    rail_crown_radius : float
        Transverse radius of the rail head at the contact [m].
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio of both bodies.
    wheel_transverse_radius : float
        Transverse radius of the wheel tread [m] (inf: a conical tread; negative: concave).
    """
    A = 0.5 / wheel_radius
    B = 0.5 / rail_crown_radius + (0.0 if math.isinf(wheel_transverse_radius)
                                   else 0.5 / wheel_transverse_radius)
    hz = hertz_ellipse(load, A, B, E, nu)
    C = kalker_coefficients(hz.a / hz.b, nu)
    G = E / (2.0 * (1.0 + nu))
    ab = hz.a * hz.b
    return CreepCoefficients(G * ab * C["C11"], G * ab * C["C22"], G * ab ** 1.5 * C["C23"],
                             G * ab ** 2 * C["C33"], hz)

"""Saturating creep forces: Polach's method and Kalker's FASTSIM.

Both take the contact ellipse (semi-axes a along the rolling direction, b across), the
normal load Q, the friction coefficient mu and the creepages (longitudinal xi_x, lateral
xi_y [-], spin phi [1/m]), and return the creep forces on the wheel (F_x, F_y) [N]:
for small creepages Kalker's linear forces -f11 xi_x, -f22 xi_y, for large ones the
Coulomb limit mu Q along the creepage.

* ``polach`` (Polach 1999, 2000): the closed form
  F = (2 Q mu / pi) (eps / (1 + eps^2) + atan(eps)), eps = (2/3) C pi a^2 b s / (Q mu),
  s = sqrt(xi_x^2 + xi_y^2), C = (3/8) (G / a) sqrt((C11 xi_x / s)^2 + (C22 xi_y / s)^2).
  [A] The force points along Kalker's linear force (-C11 xi_x, -C22 xi_y) rather than
  along the creepage, so that small creepages give Kalker's forces exactly (Polach's own
  direction, the creepage's, differs from them by the ratio C11 / C22, 7 % for the NGT
  wheel); with spin, xi_y + (f23 / f22) phi, [A] the spin as an equivalent lateral
  creepage. Its pieces are the operations of Exudyn's symbolic math;
* ``fastsim`` (Kalker 1982): the simplified theory on a grid of strips across the
  ellipse, the traction built up from the leading edge and limited by mu times the Hertz
  pressure; the reference for ``polach`` between the two limits.

Sources
-------
[P99]  O. Polach, A fast wheel-rail forces calculation computer code, Vehicle System
       Dynamics 33 (suppl.) 1999, 728-739; and Creep forces in simulations of traction
       vehicles running on adhesion limit, Wear 258 (2005) 992-1000 (the reduction
       factors k_A, k_S, here 1: the original method).
[K82]  J. J. Kalker, A fast algorithm for the simplified theory of rolling contact,
       Vehicle System Dynamics 11 (1982) 1-13: flexibilities L_x = 8a / (3 G C11),
       L_y = 8a / (3 G C22), L_phi = pi a sqrt(a/b) / (4 G C23).
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ParameterError
from .wheelrail import kalker_coefficients


def _check(a, b, Q, mu, G):
    if not (a > 0 and b > 0 and Q > 0 and 0 < mu <= 1 and G > 0):
        raise ParameterError(f"creep: a = {a:g}, b = {b:g} m, Q = {Q:g} N and G = {G:g} Pa must "
                             f"be > 0 and mu = {mu:g} in (0, 1]")


def polach(xi_x, xi_y, a, b, Q, mu, G, nu=0.25, phi=0.0, m=math, eps0=1e-12):
    """Polach's creep forces on the wheel (module docstring).

    Parameters
    ----------
    xi_x, xi_y : float
        Longitudinal and lateral creepage [-].
    a, b : float
        Semi-axes of the contact ellipse along and across the rolling direction [m].
    Q : float
        Normal load [N].
    mu : float
        Friction coefficient [-].
    G, nu : float
        Shear modulus [Pa] and Poisson's ratio (Kalker's coefficients).
    phi : float
        Spin creepage [1/m] (an equivalent lateral creepage, f23 / f22 phi).
    m : module
        The math of the expression (``math``/``numpy``, or Exudyn's symbolic module).
    eps0 : float
        Regularization of the total creepage at zero [-].

    Returns
    -------
    (F_x, F_y) [N]
    """
    if m is math or m is np:
        _check(a, b, Q, mu, G)
    c = kalker_coefficients(a / b, nu)
    return polach_scaled(xi_x, xi_y, phi, a, b, Q, mu, G, c["C11"], c["C22"], c["C23"], m, eps0)


def polach_scaled(xi_x, xi_y, phi, a, b, Q, mu, G, c11, c22, c23, m=math, eps0=1e-12):
    """``polach`` with Kalker's coefficients given (a table of them over the contact
    position, as the time-domain element has); the same arguments otherwise.

    Parameters
    ----------
    xi_x, xi_y, phi, a, b, Q, mu, G, m, eps0
        As ``polach``.
    c11, c22, c23 : float
        Kalker's coefficients C11, C22 and C23 [-] of the contact's a / b.
    """
    yeq = xi_y + (c23 * math.sqrt(a * b) / c22) * phi
    # Kalker's linear forces (per unit of G a b) and their magnitude
    lx, ly = c11 * xi_x, c22 * yeq
    lin = m.sqrt(lx * lx + ly * ly + (c11 * eps0) ** 2)
    # Polach: eps from C s = (3/8)(G/a) |linear|, the saturated magnitude F(eps)
    e = 2.0 / 3.0 * (3.0 / 8.0 * G / a * lin) * math.pi * a * a * b / (Q * mu)
    F = 2.0 * Q * mu / math.pi * (e / (1.0 + e * e) + m.atan(e))
    # along Kalker's linear force: F / |F_linear| is the saturation factor
    k = F / (G * a * b * lin)
    return -k * G * a * b * lx, -k * G * a * b * ly


def fastsim(xi_x, xi_y, a, b, Q, mu, G, nu=0.25, phi=0.0, n_y=40, n_x=40):
    """Kalker's FASTSIM (module docstring): (F_x, F_y, M_z) on the wheel [N, N, N m].

    Parameters
    ----------
    xi_x, xi_y, a, b, Q, mu, G, nu, phi
        As ``polach``.
    n_y, n_x : int
        Strips across the ellipse and cells along each strip.
    """
    _check(a, b, Q, mu, G)
    c = kalker_coefficients(a / b, nu)
    Lx = 8.0 * a / (3.0 * G * c["C11"])
    Ly = 8.0 * a / (3.0 * G * c["C22"])
    Lp = math.pi * a * math.sqrt(a / b) / (4.0 * G * c["C23"]) if phi else 1.0
    p0 = 3.0 * Q / (2.0 * math.pi * a * b)
    yb = -b + (np.arange(n_y) + 0.5) * (2 * b / n_y)      # strip centres
    dy = 2 * b / n_y
    Fx = Fy = Mz = 0.0
    for y in yb:
        ax = a * math.sqrt(max(1.0 - (y / b) ** 2, 0.0))
        dx = 2 * ax / n_x
        px = py = 0.0
        # from the leading edge x = +ax towards the trailing edge; the traction at each
        # cell's centre: half a cell's slip from the edge, then a whole one per cell
        for k in range(n_x):
            x = ax - (k + 0.5) * dx
            w = 0.5 if k == 0 else 1.0
            # the rigid slip over the step (Kalker: dp = -(xi / L - phi y / L_phi) dx, ...)
            px -= w * (xi_x / Lx - (phi * y / Lp if phi else 0.0)) * dx
            py -= w * (xi_y / Ly + (phi * x / Lp if phi else 0.0)) * dx
            pz = p0 * math.sqrt(max(1.0 - (x / a) ** 2 - (y / b) ** 2, 0.0))
            pt = math.hypot(px, py)
            lim = mu * pz
            if pt > lim:
                px, py = px * lim / pt, py * lim / pt
            Fx += px * dx * dy
            Fy += py * dx * dy
            Mz += (x * py - y * px) * dx * dy
    return Fx, Fy, Mz

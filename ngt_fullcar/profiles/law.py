"""The wheel-rail law of real profiles for one wheelset: forces from its motion and the tables.

The same law is compiled in ``model/contact_bank.c`` (the time step calls it); this is its
Python twin (the reference of tests/test_profile_contact.py, the fallback without a C
compiler, and the post-processing of a run).

**Frames.** The car's coordinates are taken in the track frame at the car body's centre,
z up. The wheelset's two rails, with their heights (the track's deflection plus the
irregularity and the cant), define the rail plane: its origin halfway between the rail
tops at the track's lateral position y_r, its roll theta = asin((z_l - z_r) / 2 b0). The
wheelset's centre, its lateral shift and its roll are taken relative to that plane (a
canted curve rolls everything by 0.11 rad: no small-angle step there), the contact
tables are read at the lateral shift y' in it, and the forces are turned back.

**Per wheel** s = +1 (left), -1 (right), at y':

* normal: the gap of the wheel's contact point to its rail, normal to the rail plane,
  is (z' - r0 - rise(y')) + s b(y') (phi' - roll(y')), the rigid contact's rise and roll
  taken out; the load Q = Q0 - k gap (- c gap'), zero when the wheel lifts; the
  normal force N = Q / cos(gamma) along the contact normal (tilted by the contact angle
  gamma towards the track centre): its lateral part -s Q tan(gamma);
* creepages in the contact plane: xi_x = -(r - r0) / r0 - s b (psi' / v + kappa_c),
  xi_y = (y'' / v - psi + kappa_c x) / cos(gamma), spin
  phi = (psi' / v + kappa_c) cos(gamma) - s sin(gamma) / r;
* creep forces: Kalker's linear (f11 = G a b C11, f22 = G a b C22, f23 = G (ab)^1.5 C23)
  or Polach's saturating law (``ngt_fullcar.creep``), the ellipse a = a^ N^(1/3),
  b = b^ N^(1/3) and C11, C22, C23 from the tables (the spin moment is left out);
* the forces at the contact point (-s b sin psi, s b cos psi, -r) relative to the centre
  (the yaw carries the points along x: the lateral normal forces' yaw moment, Wickens'
  gravitational angular stiffness), in the rail frame,
  turned to the track frame, and their moments mapped to the Tait-Bryan coordinates.

Returns the generalized forces on [X, Y, Z, phi, theta, psi] of the wheelset and on the
two rails' height coordinates, and per wheel Q (normal to the rail plane), Y (in it),
the creepages, whether the wheel is lifted, its shift, its contact angle's tangent and its
creep forces (in the contact plane).
"""

from __future__ import annotations

import math

import numpy as np

from ..creep import polach_scaled
from .dynamic import WHEEL_KEYS, DynamicTables

#: creep laws of the element
CREEP = {"linear": 0, "polach": 1}
#: the diagnostic outputs per wheel, in order
DIAG = ("Q", "Y", "xi_x", "xi_y", "spin", "lifted", "y_rel", "tan_gamma", "fx", "fy")


def _lookup(tab: DynamicTables, y: float):
    """Linear interpolation of every table at y (clamped to the grid); the wheel tables as a
    (2, 9) array in WHEEL_KEYS order, the rise and roll."""
    x = (y - tab.y0) / tab.dy
    x = min(max(x, 0.0), tab.n - 1.000001)
    i = int(x)
    t = x - i
    W = np.stack([tab.wheel[k] for k in WHEEL_KEYS], 2)        # (n, 2, 9)
    w = W[i] * (1 - t) + W[i + 1] * t
    rise = tab.wheelset["rise"][i] * (1 - t) + tab.wheelset["rise"][i + 1] * t
    roll = tab.wheelset["roll"][i] * (1 - t) + tab.wheelset["roll"][i + 1] * t
    return w, rise, roll


def wheelset_forces(tab: DynamicTables, p: dict, q, qd, u):
    """The law for one wheelset (module docstring).

    Parameters
    ----------
    tab : DynamicTables
    p : dict
        ``r0, b0, k, c, load, mu, G, nu, speed, x, creep`` (0 linear, 1 Polach),
        ``spin`` (0/1), ``free`` (6 bools).
    q, qd : sequences of 8
        The wheelset's [X, Y, Z, phi, theta, psi] and the left and right rail heights
        (displacements), and their rates.
    u : sequence of 7
        w_l, w_r, w_l', w_r' (rail inputs), y_r, y_r' (track's lateral position), kappa_c.

    Returns
    -------
    (forces (8,), diag (2, len(DIAG)))
    """
    r0, b0, v = p["r0"], p["b0"], p["speed"]
    Y, Z, ph, ps = q[1], q[2], q[3], q[5]
    Yd, Zd, phd, psd = qd[1], qd[2], qd[3], qd[5]
    wl, wr, wld, wrd, yr, yrd, kc = u
    zl, zr = q[6] + wl, q[7] + wr
    zld, zrd = qd[6] + wld, qd[7] + wrd
    th = math.asin(max(-1.0, min(1.0, (zl - zr) / (2 * b0))))
    ct, st = math.cos(th), math.sin(th)
    zm, zmd = 0.5 * (zl + zr), 0.5 * (zld + zrd)
    dy, dz = Y - yr, r0 + Z - zm
    dyd, dzd = Yd - yrd, Zd - zmd
    yp = dy * ct + dz * st
    zp = -dy * st + dz * ct
    ypd = dyd * ct + dzd * st
    zpd = -dyd * st + dzd * ct
    php = ph - th
    thd = (zld - zrd) / (2 * b0 * max(ct, 1e-9))
    phpd = phd - thd
    w, rise, roll = _lookup(tab, yp)
    forces = np.zeros(8)
    diag = np.zeros((2, len(DIAG)))
    Fy_t = Fz_t = Mx = My_t = Mz_t = Fx_t = 0.0
    for j, s in enumerate((1.0, -1.0)):
        r, tg, cg, b, ah, bh, c11, c22, c23 = w[j]
        gap = (zp - r0 - rise) + s * b * (php - roll)
        gapd = zpd + s * b * phpd
        Q = p["load"] - p["k"] * gap - p["c"] * gapd
        lifted = Q <= 0.0
        if lifted:
            diag[j] = (0.0, 0.0, 0.0, 0.0, 0.0, 1.0, yp, tg, 0.0, 0.0)
            continue
        N = Q / cg
        sg = tg * cg
        xi_x = -(r - r0) / r0 - s * b * (psd / v + kc)
        xi_y = (ypd / v - ps + kc * p["x"]) / cg
        spin = ((psd / v + kc) * cg - s * sg / r) if p["spin"] else 0.0
        a_, b_ = ah * N ** (1.0 / 3.0), bh * N ** (1.0 / 3.0)
        G = p["G"]
        if p["creep"] == CREEP["polach"]:
            fx, fy = polach_scaled(xi_x, xi_y, spin, a_, b_, N, p["mu"], G, c11, c22, c23)
        else:
            fx = -G * a_ * b_ * c11 * xi_x
            fy = -G * a_ * b_ * c22 * xi_y - G * (a_ * b_) ** 1.5 * c23 * spin
        # the forces on the wheel in the rail frame
        Fx = fx
        Fy = -s * Q * tg + fy * cg
        Fz = Q + s * fy * sg
        Fx_t += Fx
        Fy_t += Fy
        Fz_t += Fz
        # the contact point (-s b sin psi, s b cos psi, -r) relative to the centre: the yaw
        # moves it back on one side and forward on the other
        px, py = -s * b * math.sin(ps), s * b * math.cos(ps)
        Mx += py * Fz + r * Fy
        My_t += -r * Fx - px * Fz
        Mz_t += px * Fy - py * Fx
        # the rail takes the vertical part of the force, turned to the track frame
        forces[6 + j] = -(Fy * st + Fz * ct)
        diag[j] = (Fz, Fy, xi_x, xi_y, spin, 0.0, yp, tg, fx, fy)
    # turn the rail-frame resultants to the track frame
    Fy_g = Fy_t * ct - Fz_t * st
    Fz_g = Fy_t * st + Fz_t * ct
    My_g = My_t * ct - Mz_t * st
    Mz_g = My_t * st + Mz_t * ct
    cp, sp = math.cos(ph), math.sin(ph)
    gen = [Fx_t, Fy_g, Fz_g, Mx, cp * My_g + sp * Mz_g, -sp * My_g + cp * Mz_g]
    free = p.get("free", (True,) * 6)
    forces[:6] = [g if free[i] else 0.0 for i, g in enumerate(gen)]
    return forces, diag

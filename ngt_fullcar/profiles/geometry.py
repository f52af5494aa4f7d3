"""The contact geometry of a wheelset on its two rails, as functions of its lateral shift.

The wheelset is rigid and shifted by y (positive to the left) relative to the track
centre line; it rolls by phi and rises by z until each wheel touches its rail (rigid
contact, one point per wheel: where the vertical gap between the wheel and the rail
profile is smallest). Yaw is left out: at the small angles of attack on straight track
and in wide curves it moves the contact points by b0 psi^2 / 2, far below a millimetre.

Track frame: y to the left, z up, the top of the rails at z = 0. Each rail is inclined
towards the track centre (``inclination``, 1:40 by default) and placed so that its gauge
point, ``gauge_depth`` below the top of the rail on the gauge face, lies at half the
gauge from the centre line. Each wheel's taping line lies ``back`` from its flange back;
the flange backs are ``flange_back`` apart.

For each shift the table holds, per wheel (left, right), the rolling radius, the contact
angle (positive: the contact normal tilts towards the track centre, as on the flange),
the contact point's lateral position on the wheel (s, from the taping line) and on the
rail (from the rail's axis, before inclination), the wheelset's roll and rise, and
whether a second point of the wheel comes within ``two_point_tol`` of its rail away from
the first (two-point contact: tread and flange together).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .rail import RailProfile
from .wheel import WheelProfile

#: the depth of the gauge point below the top of the rail [mm] (EN 13848-1)
GAUGE_DEPTH = 14.0
#: a second contact point counts when its gap is below this [mm] and the wheel's slope
#: there differs from the first point's by more than TWO_POINT_ANGLE (tread and flange;
#: on the tread alone the gap stays within a few micrometres over many millimetres of a
#: new S1002 wheel on 60E1 1:40, which is one conformal contact, not two)
TWO_POINT_TOL = 0.01
TWO_POINT_ANGLE = math.radians(15.0)
#: contact angles above this are flange contact [rad] (the tread's are a few degrees; the
#: S1002 flange flank's 70 degrees)
FLANGE_ANGLE = math.radians(30.0)


@dataclass(frozen=True)
class ContactGeometry:
    """The wheelset and track data of a contact table (lengths in mm, wheel radius in m)."""

    wheel: WheelProfile
    rail: RailProfile
    wheel_radius: float = 0.46          # the taping line's radius [m]
    inclination: float = 1.0 / 40.0     # the rails' inclination [-] (tan of the angle)
    gauge: float = 1435.0               # [mm]
    flange_back: float = 1360.0         # [mm]
    gauge_depth: float = GAUGE_DEPTH    # [mm]

    def __post_init__(self) -> None:
        if not 0.0 <= self.inclination <= 0.1:
            raise ParameterError(f"rail inclination = {self.inclination!r} is not allowed: "
                                 "must be in [0, 0.1] (1:40 is 0.025, 1:20 is 0.05)")
        if not 1000.0 <= self.gauge <= 1700.0:
            raise ParameterError(f"gauge = {self.gauge!r} mm is not allowed: must be in [1000, 1700] mm")
        if not 900.0 <= self.flange_back <= self.gauge - 20.0:
            raise ParameterError(f"flange_back = {self.flange_back!r} mm is not allowed: must be in "
                                 f"[900, gauge - 20] mm")
        if not 0.2 <= self.wheel_radius <= 0.7:
            raise ParameterError(f"wheel_radius = {self.wheel_radius!r} m is not allowed: must be "
                                 "in [0.2, 0.7] m")

    @property
    def taping_semi_width(self) -> float:
        """Half the distance of the taping lines [mm] (750 mm for S1002 at 1360 mm)."""
        return self.flange_back / 2 + self.wheel.back

    def rail_in_track(self):
        """The left rail's running surface in the track frame: (y, z, u) [mm], y increasing.

        The rail's profile turned by the inclination (its crown's normal towards the
        track centre), its top at z = 0, its gauge point at y = gauge / 2; u is each
        point's position in the rail's own profile (from its axis, + gauge side).
        """
        a = math.atan(self.inclination)
        u, z = self.rail.u, self.rail.z
        # the gauge side (+u) goes down: rotation by -a in the (u, z) plane
        uu = u * math.cos(a) + z * math.sin(a)
        zz = -u * math.sin(a) + z * math.cos(a)
        zz = zz - zz.max()
        # the gauge point: the gauge-side point of the face at gauge_depth below the top
        side = uu > uu[np.argmax(zz)]
        us, zs = uu[side], zz[side]
        below = np.where(zs <= -self.gauge_depth)[0]
        if below.size == 0:
            raise ParameterError("rail profile: its gauge face does not reach "
                                 f"{self.gauge_depth:g} mm below the top")
        k = below[0]
        if k == 0:
            raise ParameterError("rail profile: no gauge point (the face starts below it)")
        t = (-self.gauge_depth - zs[k - 1]) / (zs[k] - zs[k - 1])
        u_gauge = us[k - 1] + t * (us[k] - us[k - 1])
        # the left rail: its gauge side faces the centre (-y); y = gauge/2 + (u_gauge - u)
        y = self.gauge / 2 + (u_gauge - uu)
        o = np.argsort(y)
        return y[o], zz[o], u[o]


@dataclass(frozen=True)
class ContactTable:
    """The contact functions over the lateral shifts ``y`` [m] (module docstring).

    Arrays of shape (n,) or (n, 2) (left, right), SI units: radii [m], angles [rad],
    positions [m].
    """

    y: np.ndarray
    radius: np.ndarray
    angle: np.ndarray
    s_wheel: np.ndarray
    u_rail: np.ndarray
    roll: np.ndarray
    rise: np.ndarray
    two_point: np.ndarray
    wheel_radius: float
    contact_semi_width: float

    @property
    def delta_r(self) -> np.ndarray:
        """The rolling-radius difference r_left - r_right [m]."""
        return self.radius[:, 0] - self.radius[:, 1]

    def flange_shift(self) -> float | None:
        """The smallest |y| [m] at which a wheel touches with its flange (contact angle above
        ``FLANGE_ANGLE`` or two-point contact), or None within the table."""
        flange = (self.angle.max(1) > FLANGE_ANGLE) | self.two_point.any(1)
        pos = (self.y > 0) & flange
        return float(self.y[pos].min()) if pos.any() else None


def _wheel_points(g: ContactGeometry, side: float):
    """A wheel's profile points in the wheelset frame: lateral p_y and height p_z [mm]."""
    w = g.wheel
    py = side * (g.taping_semi_width + w.s)
    pz = -(g.wheel_radius * 1000.0 + w.f)
    return py, pz


def _lift(g, rail_y, rail_z, py, pz, y, phi):
    """The rise z of the wheelset's centre at which this wheel touches (min gap 0), and the
    index of the contact point, and the gaps."""
    c, s = math.cos(phi), math.sin(phi)
    Y = y + py * c - pz * s
    Zrel = py * s + pz * c
    zr = np.interp(Y, rail_y, rail_z, left=-1e9, right=-1e9)
    need = zr - Zrel              # the rise that brings each point onto the rail
    k = int(np.argmax(need))
    return float(need[k]), k, need[k] - need


def contact_table(g: ContactGeometry, y_max: float = 0.012, step: float = 1e-4) -> ContactTable:
    """The contact functions for lateral shifts -y_max..y_max [m] every ``step`` [m].

    Parameters
    ----------
    g : ContactGeometry
        Wheel, rail and track data.
    y_max : float
        The largest shift [m] (at most 20 mm).
    step : float
        The spacing of the shifts [m] (at least 0.01 mm).
    """
    if not 0.0 < y_max <= 0.02:
        raise ParameterError(f"y_max = {y_max!r} m is not allowed: must be in (0, 0.02] m")
    if not 1e-5 <= step <= y_max:
        raise ParameterError(f"step = {step!r} m is not allowed: must be in [1e-5, y_max] m")
    ry, rz, ru = g.rail_in_track()
    ryr = -ry[::-1]                     # the right rail: the left one mirrored
    rzr = rz[::-1]
    rur = ru[::-1]
    pl = _wheel_points(g, 1.0)
    pr = _wheel_points(g, -1.0)
    # the right wheel's points as seen in the mirrored frame are the left's; keep order
    ys = np.round(np.arange(-y_max, y_max + step / 2, step), 12)
    n = len(ys)
    out = {k: np.zeros((n, 2)) for k in ("radius", "angle", "s_wheel", "u_rail")}
    roll, rise, two = np.zeros(n), np.zeros(n), np.zeros((n, 2), dtype=bool)
    wslope = np.arctan(np.gradient(g.wheel.f, g.wheel.s))
    slope_l = np.gradient(rz, ry)
    slope_r = np.gradient(rzr, ryr)
    for i, yi in enumerate(ys):
        ymm = yi * 1000.0

        def mismatch(phi):
            zl, _, _ = _lift(g, ry, rz, *pl, ymm, phi)
            zr, _, _ = _lift(g, ryr, rzr, *pr, ymm, phi)
            return zl - zr
        lo, hi = -0.03, 0.03
        flo = mismatch(lo)
        for _ in range(40):             # bisection to 5e-14 rad
            mid = 0.5 * (lo + hi)
            fm = mismatch(mid)
            if (fm > 0) == (flo > 0):
                lo, flo = mid, fm
            else:
                hi = mid
        phi = 0.5 * (lo + hi)
        roll[i] = phi
        for j, (p, (yy, zz, uu, sl)) in enumerate(((pl, (ry, rz, ru, slope_l)),
                                                   (pr, (ryr, rzr, rur, slope_r)))):
            zc, k, gaps = _lift(g, yy, zz, *p, ymm, phi)
            if j == 0:
                rise[i] = zc
            c, s = math.cos(phi), math.sin(phi)
            Yk = ymm + p[0][k] * c - p[1][k] * s
            out["radius"][i, j] = g.wheel_radius + g.wheel.f[k] / 1000.0
            sl_k = float(np.interp(Yk, yy, sl))
            out["angle"][i, j] = math.atan(sl_k) * (1.0 if j == 0 else -1.0)
            out["s_wheel"][i, j] = g.wheel.s[k] / 1000.0
            out["u_rail"][i, j] = float(np.interp(Yk, yy, uu)) / 1000.0
            far = np.abs(wslope - wslope[k]) > TWO_POINT_ANGLE
            two[i, j] = bool(np.any(far & (gaps < TWO_POINT_TOL)))
    return ContactTable(ys, out["radius"], out["angle"], out["s_wheel"], out["u_rail"], roll,
                        rise / 1000.0, two, g.wheel_radius, g.taping_semi_width / 1000.0)

"""Design geometry of the track: Test Track 3 (the study's Table B.1) and a straight.

Conventions
-----------
s is the track coordinate [m] (distance along the centre line from the layout
start). Horizontal curvature kappa [1/m] is positive for a left-hand curve
(y left, z up). Cant c = z_left - z_right [m]: the outer rail is raised and the
difference is split symmetrically about the centre line, so a left-hand curve has
c < 0 (its right rail is outer). Design height z(s) [m] of the centre line,
gradient dz/ds [-], vertical curvature d2z/ds2 [1/m] (> 0 in a sag).

Test Track 3
------------
Table B.1 gives: initial straight 260 m, transitions 510 m, curve R = 8500 m
with 170 mm cant over 3000 m, intermediate straight 1350 m, an S-curve, slope 1 %
with 1200 m slope transitions and 2295 m constant slope. The rest is ours [A]:

* plan: the S-curve is left (first) then right (second), each curve with the
  same 510 m entry and exit transitions (clothoid: curvature linear in s; cant
  ramp linear over the same length) and 3000 m of constant radius; then a
  straight to the end at 13 000 m;
* profile: the study's "descending and ascending slope": a sag valley of two
  slopes, each 0 -> 1 % -> 0 with 1200 m vertical curves and 2295 m constant
  gradient. A vertical curve is a parabola of constant vertical curvature
  0.01/1200 = 8.33e-6 1/m (radius 120 km). The descent starts at 900 m inside
  the first curve and ends at 5595 m in the intermediate straight; the ascent
  starts at 6300 m inside the second curve and ends at 10 995 m in the final
  straight. No vertical curve overlaps a cant ramp (a common design rule), and
  every section lies within the 100 s run at 440 km/h;
* length 13 000 m, which covers start 100 m + 100 s x 122.2 m/s + half car
  (12.34 km) with margin; the design height returns to 0 at the end. Beyond the
  ends the track continues straight and level.

The design quantities are evaluated exactly (piecewise polynomials), not
interpolated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..parameters import LAYOUT_NAMES
from ..paramtools import check_choice

#: Table B.1 values
R_CURVE = 8500.0
CANT = 0.170
GRADIENT = 0.01
L_INITIAL = 260.0
L_TRANSITION = 510.0
L_CURVE = 3000.0
L_INTERMEDIATE = 1350.0
L_SLOPE_TRANSITION = 1200.0
L_SLOPE = 2295.0
#: total length of our Test Track 3 layout [m] (see the module docstring)
TEST_TRACK_3_LENGTH = 13000.0
#: the tight curve of the study's Test Track 2 (a conventional line, run at 100 km/h,
#: thesis section 2.2: "curves with a radius of 600 m"); [A] the rest is ours: 150 mm of
#: cant (0.30 m/s^2 uncompensated at 100 km/h), 100 m transitions, 1000 m of curve after
#: 200 m of straight, 3000 m in all
R_600 = 600.0
CANT_600 = 0.150
L_TRANSITION_600 = 100.0
L_CURVE_600 = 1000.0
L_INITIAL_600 = 200.0
CURVE_600_LENGTH = 3000.0


@dataclass(frozen=True)
class PlanSection:
    """One plan section: curvature and cant vary linearly from start to end."""

    start: float
    length: float
    kind: str
    curvature_start: float = 0.0
    curvature_end: float = 0.0
    cant_start: float = 0.0
    cant_end: float = 0.0


@dataclass(frozen=True)
class VerticalSection:
    """One profile section: the gradient varies linearly (constant vertical curvature)."""

    start: float
    length: float
    kind: str
    gradient_start: float = 0.0
    gradient_end: float = 0.0


def _chain(specs, cls):
    out, s = [], 0.0
    for length, kind, *vals in specs:
        out.append(cls(s, float(length), kind, *vals))
        s += length
    return tuple(out)


class Layout:
    """A design layout: plan and profile sections evaluated along s.

    Every method takes ``s`` [m] as array_like and returns an array of its shape.
    """

    def __init__(self, name: str, plan, vertical):
        self.name = name
        self.plan = tuple(plan)
        self.vertical = tuple(vertical)
        self.length = self.plan[-1].start + self.plan[-1].length
        vend = self.vertical[-1].start + self.vertical[-1].length
        assert abs(vend - self.length) < 1e-9, "plan and profile must have one length"
        p = self.plan
        self._p_start = np.array([q.start for q in p])
        self._p_len = np.array([q.length for q in p])
        self._k0 = np.array([q.curvature_start for q in p])
        self._k1 = np.array([q.curvature_end for q in p])
        self._c0 = np.array([q.cant_start for q in p])
        self._c1 = np.array([q.cant_end for q in p])
        v = self.vertical
        self._v_start = np.array([q.start for q in v])
        self._v_len = np.array([q.length for q in v])
        self._g0 = np.array([q.gradient_start for q in v])
        self._g1 = np.array([q.gradient_end for q in v])
        # height at each section start: integral of the linear gradient
        self._z0 = np.concatenate([[0.0], np.cumsum(0.5 * (self._g0 + self._g1) * self._v_len)[:-1]])

    # -- locate ------------------------------------------------------------
    @staticmethod
    def _where(starts, lengths, s):
        s = np.asarray(s, dtype=float)
        i = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, starts.size - 1)
        u = np.clip(s - starts[i], 0.0, lengths[i])  # beyond the ends: hold the end values
        return i, u

    # -- plan ----------------------------------------------------------------
    def curvature(self, s) -> np.ndarray:
        """Horizontal curvature [1/m], > 0 for a left-hand curve."""
        i, u = self._where(self._p_start, self._p_len, s)
        return self._k0[i] + (self._k1[i] - self._k0[i]) * u / self._p_len[i]

    def cant(self, s) -> np.ndarray:
        """Cant z_left - z_right [m]."""
        i, u = self._where(self._p_start, self._p_len, s)
        return self._c0[i] + (self._c1[i] - self._c0[i]) * u / self._p_len[i]

    def cant_slope(self, s) -> np.ndarray:
        """d cant / ds [-] (piecewise constant; 0 beyond the ends)."""
        s = np.asarray(s, dtype=float)
        i, _ = self._where(self._p_start, self._p_len, s)
        inside = (s >= 0) & (s < self.length)
        return np.where(inside, (self._c1[i] - self._c0[i]) / self._p_len[i], 0.0)

    # -- profile -------------------------------------------------------------
    def height(self, s) -> np.ndarray:
        """Design height of the centre line [m]."""
        i, u = self._where(self._v_start, self._v_len, s)
        dg = self._g1[i] - self._g0[i]
        return self._z0[i] + self._g0[i] * u + 0.5 * dg * u * u / self._v_len[i]

    def gradient(self, s) -> np.ndarray:
        """Gradient dz/ds of the centre line [-]."""
        s = np.asarray(s, dtype=float)
        i, u = self._where(self._v_start, self._v_len, s)
        g = self._g0[i] + (self._g1[i] - self._g0[i]) * u / self._v_len[i]
        return np.where((s >= 0) & (s <= self.length), g, 0.0)

    def vertical_curvature(self, s) -> np.ndarray:
        """d2z/ds2 of the centre line [1/m] (> 0 in a sag, piecewise constant)."""
        s = np.asarray(s, dtype=float)
        i, _ = self._where(self._v_start, self._v_len, s)
        inside = (s >= 0) & (s < self.length)
        return np.where(inside, (self._g1[i] - self._g0[i]) / self._v_len[i], 0.0)

    # -- rails ---------------------------------------------------------------
    def rail_heights(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Design heights of the left and right rails [m]: z -+ cant/2."""
        z, c = self.height(s), self.cant(s)
        return z + 0.5 * c, z - 0.5 * c

    def rail_slopes(self, s) -> tuple[np.ndarray, np.ndarray]:
        """d/ds of the design rail heights [-]."""
        g, dc = self.gradient(s), self.cant_slope(s)
        return g + 0.5 * dc, g - 0.5 * dc

    # -- table ---------------------------------------------------------------
    def table(self) -> list[dict]:
        """Sections split at every plan and profile break, as dicts (SI units)."""
        breaks = sorted({q.start for q in self.plan} | {q.start for q in self.vertical}
                        | {self.length})
        rows = []
        for a, b in zip(breaks[:-1], breaks[1:]):
            ip = int(np.searchsorted(self._p_start, a, side="right") - 1)
            iv = int(np.searchsorted(self._v_start, a, side="right") - 1)
            p, v = self.plan[ip], self.vertical[iv]
            eps = 1e-9
            rows.append(dict(
                start_m=a, length_m=b - a, plan=p.kind, profile=v.kind,
                curvature_start_1_m=float(self.curvature(a)),
                curvature_end_1_m=float(self.curvature(b - eps)),
                cant_start_m=float(self.cant(a)), cant_end_m=float(self.cant(b - eps)),
                gradient_start=float(self.gradient(a)),
                gradient_end=float(self.gradient(b - eps)),
                vertical_curvature_1_m=float(self.vertical_curvature(a)),
                height_start_m=float(self.height(a))))
        return rows

    def format_table(self) -> str:
        """The section table as fixed-width text (curvature in 1/km, cant in mm, gradient in %)."""
        def rng(a, b, scale, fmt):
            x, y = (0.0 if abs(v) < 1e-6 else v for v in (a * scale, b * scale))
            return (fmt % x) if abs(x - y) < 1e-12 else f"{fmt % x} -> {fmt % y}"
        head = (f"{'start s [m]':>11} {'length [m]':>10}  {'plan':<22} {'curvature [1/km]':<18} "
                f"{'cant [mm]':<14} {'gradient [%]':<14} {'profile':<22} {'z0 [m]':>7}")
        lines = [f"layout {self.name!r}: {self.length:.0f} m "
                 "(cant = z_left - z_right; curvature > 0 turns left)", head, "-" * len(head)]
        for r in self.table():
            lines.append(
                f"{r['start_m']:11.0f} {r['length_m']:10.0f}  {r['plan']:<22} "
                f"{rng(r['curvature_start_1_m'], r['curvature_end_1_m'], 1e3, '%.4f'):<18} "
                f"{rng(r['cant_start_m'], r['cant_end_m'], 1e3, '%.0f'):<14} "
                f"{rng(r['gradient_start'], r['gradient_end'], 1e2, '%.2f'):<14} "
                f"{r['profile']:<22} {r['height_start_m']:7.2f}")
        return "\n".join(lines)


def test_track_3() -> Layout:
    """Our complete Test Track 3 (Table B.1 plus the stated assumptions of the module)."""
    k, u, T = 1.0 / R_CURVE, CANT, L_TRANSITION
    plan = _chain([
        (L_INITIAL, "straight"),
        (T, "transition (clothoid)", 0.0, k, 0.0, -u),
        (L_CURVE, "curve left R 8500", k, k, -u, -u),
        (T, "transition (clothoid)", k, 0.0, -u, 0.0),
        (L_INTERMEDIATE, "intermediate straight"),
        (T, "transition (clothoid)", 0.0, -k, 0.0, u),
        (L_CURVE, "curve right R 8500", -k, -k, u, u),
        (T, "transition (clothoid)", -k, 0.0, u, 0.0),
    ], PlanSection)
    end = plan[-1].start + plan[-1].length
    plan = plan + (PlanSection(end, TEST_TRACK_3_LENGTH - end, "final straight"),)
    g, Lv, Lc = GRADIENT, L_SLOPE_TRANSITION, L_SLOPE
    vertical = _chain([
        (900.0, "level"),
        (Lv, "vertical curve (crest)", 0.0, -g),
        (Lc, "constant slope (down)", -g, -g),
        (Lv, "vertical curve (sag)", -g, 0.0),
        (705.0, "level"),
        (Lv, "vertical curve (sag)", 0.0, g),
        (Lc, "constant slope (up)", g, g),
        (Lv, "vertical curve (crest)", g, 0.0),
    ], VerticalSection)
    end = vertical[-1].start + vertical[-1].length
    vertical = vertical + (VerticalSection(end, TEST_TRACK_3_LENGTH - end, "level"),)
    return Layout("test-track-3", plan, vertical)


def straight(length: float = TEST_TRACK_3_LENGTH) -> Layout:
    """A straight, level track (all design quantities zero, also beyond ``length``)."""
    return Layout("straight", [PlanSection(0.0, float(length), "straight")],
                  [VerticalSection(0.0, float(length), "level")])


def curve_600() -> Layout:
    """The R 600 m curve of Test Track 2 (module constants; level)."""
    k, u, T = 1.0 / R_600, CANT_600, L_TRANSITION_600
    plan = _chain([
        (L_INITIAL_600, "straight"),
        (T, "transition (clothoid)", 0.0, k, 0.0, -u),
        (L_CURVE_600, "curve left R 600", k, k, -u, -u),
        (T, "transition (clothoid)", k, 0.0, -u, 0.0),
    ], PlanSection)
    end = plan[-1].start + plan[-1].length
    plan = plan + (PlanSection(end, CURVE_600_LENGTH - end, "final straight"),)
    return Layout("curve-r600", plan, [VerticalSection(0.0, CURVE_600_LENGTH, "level")])


def layout(name: str) -> Layout:
    """The layout called ``name`` (one of ``ngt_fullcar.parameters.LAYOUT_NAMES``)."""
    check_choice("layout", name, LAYOUT_NAMES)
    return {"test-track-3": test_track_3, "curve-r600": curve_600}.get(name, straight)()

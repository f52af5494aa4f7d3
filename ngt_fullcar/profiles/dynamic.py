"""The tables a time-domain wheel-rail element reads: the contact geometry and the contact
ellipse against the wheelset's lateral shift relative to its rails.

For each lateral shift y on a uniform grid and each wheel (left, right): the rolling
radius, the tangent and cosine of the contact angle, the contact point's lateral distance
from the wheelset's centre, the contact ellipse's semi-axes per cube root of the normal
load and Kalker's coefficients C11, C22, C23 at its ratio; for the wheelset, its rigid
rise and roll relative to the rail plane.

**The ellipse.** Hertz's ellipse from the principal relative curvatures at the contact
point: along the rolling direction A = cos(gamma) / (2 r) (the wheel's circle cut by the
contact plane), across it B = (k_w + k_r) / 2 with the transverse curvatures of wheel
and rail profile (positive where convex towards the other body). [A] Where the wheel's
concave throat makes the contact nearly conformal (B below 5 % of A), B is held at 5 %
of A: Hertz's theory does not hold there and the real patch is long and narrow.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io import atomic_save_npz, user_cache_dir
from ..wheelrail import hertz_ellipse, kalker_coefficients
from .geometry import ContactGeometry, ContactTable, contact_table

#: the half-width of the moving average over the lateral shift that the tables get [m]:
#: [A] 0.25 mm, the scale over which an elastic contact spreads the rigid geometry's jumps
#: (CONTACT's roll of the Manchester benchmark rises from the tread to the flange over
#: 0.5 mm, tests/test_profiles.py); the jumps of the rigid tables do not converge at 1.25 ms
SMOOTH_WIDTH = 0.25e-3
#: the smallest lateral relative curvature, as a share of the longitudinal one ([A], above)
MIN_B_OVER_A = 0.05
#: the names of the per-wheel tables, in the order of the compiled element's arrays
WHEEL_KEYS = ("r", "tan", "cos", "b", "ah", "bh", "c11", "c22", "c23")
#: the per-wheelset tables
WHEELSET_KEYS = ("rise", "roll")


@dataclass(frozen=True)
class DynamicTables:
    """Uniform-grid tables (SI units) of a wheel-rail pair: ``y0`` [m] the first shift,
    ``dy`` [m] the spacing, ``wheel[key]`` (n, 2) left and right, ``wheelset[key]`` (n,)."""

    y0: float
    dy: float
    wheel: dict
    wheelset: dict
    wheel_radius: float
    contact_semi_width: float
    flange_shift: float | None

    @property
    def n(self) -> int:
        return len(self.wheelset["rise"])


def _curvature(x, z):
    """Curvature of the curve z(x) [1/length], positive where it bulges up (z'' < 0)."""
    d1 = np.gradient(z, x)
    d2 = np.gradient(d1, x)
    return -d2 / (1.0 + d1 ** 2) ** 1.5


def dynamic_tables(g: ContactGeometry, table: ContactTable, E: float, nu: float,
                   ref_load: float) -> DynamicTables:
    """The element's tables from a contact table (module docstring).

    Parameters
    ----------
    g : ContactGeometry
        The profiles and track data the table was computed for.
    table : ContactTable
        ``ngt_fullcar.profiles.geometry.contact_table`` on a uniform grid.
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio of wheel and rail.
    ref_load : float
        The load at which the ellipse is computed [N] (its axes scale with N^(1/3)).
    """
    y = np.asarray(table.y, float)
    dy = float(np.median(np.diff(y)))
    # the wheel's transverse curvature: the wheel's surface seen from the rail is
    # z = -(r0 + f(s)), convex towards the rail where f'' < 0
    kw_all = _curvature(g.wheel.s, -g.wheel.f) * 1e3          # [1/m]
    kr_all = _curvature(g.rail.u, g.rail.z) * 1e3
    n = len(y)
    wheel = {k: np.zeros((n, 2)) for k in WHEEL_KEYS}
    for j in range(2):
        s_mm = table.s_wheel[:, j] * 1e3
        u_mm = table.u_rail[:, j] * 1e3
        kw = np.interp(s_mm, g.wheel.s, kw_all)
        kr = np.interp(u_mm, g.rail.u, kr_all)
        gam = table.angle[:, j]
        r = table.radius[:, j]
        wheel["r"][:, j] = r
        wheel["tan"][:, j] = np.tan(gam)
        wheel["cos"][:, j] = np.cos(gam)
        wheel["b"][:, j] = (g.taping_semi_width + s_mm) / 1e3
        scale = ref_load ** (1.0 / 3.0)
        for i in range(n):
            A = np.cos(gam[i]) / (2.0 * r[i])
            B = max(0.5 * (kw[i] + kr[i]), MIN_B_OVER_A * A)
            h = hertz_ellipse(ref_load, A, B, E, nu)
            c = kalker_coefficients(float(np.clip(h.a / h.b, 0.1, 10.0)), nu)
            wheel["ah"][i, j], wheel["bh"][i, j] = h.a / scale, h.b / scale
            wheel["c11"][i, j], wheel["c22"][i, j], wheel["c23"][i, j] = c["C11"], c["C22"], c["C23"]
    rise = table.rise - np.interp(0.0, y, table.rise)
    ws = {"rise": rise, "roll": np.asarray(table.roll, dtype=float)}
    if SMOOTH_WIDTH > 0:
        k = max(1, int(round(SMOOTH_WIDTH / dy)))
        win = np.ones(2 * k + 1) / (2 * k + 1)

        def smooth(a):
            pad = np.concatenate([np.repeat(a[:1], k), a, np.repeat(a[-1:], k)])
            return np.convolve(pad, win, mode="valid")
        wheel = {key: np.stack([smooth(v[:, j]) for j in range(2)], 1) for key, v in wheel.items()}
        ws = {key: smooth(v) for key, v in ws.items()}
    return DynamicTables(float(y[0]), dy, wheel, ws, g.wheel_radius, g.taping_semi_width / 1e3,
                         table.flange_shift())


def cone_tables(lam: float, r0: float, b0: float, rail_crown_radius: float, E: float, nu: float,
                load: float, y_max: float = 0.012, step: float = 5e-5) -> DynamicTables:
    """The tables of conical wheels (conicity ``lam``) on knife-edge rails, the textbook
    geometry of ``ngt_fullcar.vehicle.elements.WheelsetContact``: rolling radii
    r0 +- lam y, contact angles lam, contact points at +-b0, no rise, roll lam y / b0, the
    ellipse of the wheel radius and the rail crown.

    Parameters
    ----------
    lam : float
        The conicity [-].
    r0 : float
        The rolling radius in the centred position [m].
    b0 : float
        Lateral distance of each contact point from the wheelset's centre [m].
    rail_crown_radius : float
        The rail head's crown radius [m] (the ellipse's lateral curvature).
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio of wheel and rail.
    load : float
        The load at which the ellipse is computed [N] (its axes scale with N^(1/3)).
    y_max, step : float
        The tables' lateral shifts -y_max..y_max [m] every ``step`` [m].
    """
    y = np.arange(-y_max, y_max + step / 2, step)
    n = len(y)
    h = hertz_ellipse(load, 0.5 / r0, 0.5 / rail_crown_radius, E, nu)
    c = kalker_coefficients(h.a / h.b, nu)
    scale = load ** (1.0 / 3.0)
    wheel = {k: np.zeros((n, 2)) for k in WHEEL_KEYS}
    for j, s in enumerate((1.0, -1.0)):
        wheel["r"][:, j] = r0 + s * lam * y
        wheel["tan"][:, j] = lam
        wheel["cos"][:, j] = 1.0 / np.sqrt(1.0 + lam * lam)
        wheel["b"][:, j] = b0
        wheel["ah"][:, j], wheel["bh"][:, j] = h.a / scale, h.b / scale
        wheel["c11"][:, j], wheel["c22"][:, j], wheel["c23"][:, j] = c["C11"], c["C22"], c["C23"]
    return DynamicTables(float(y[0]), step, wheel, {"rise": np.zeros(n), "roll": lam * y / b0},
                         r0, b0, None)


_MEMO: dict = {}
#: the version of the cached tables' layout (a change of the law's tables renews them)
CACHE_VERSION = 2


def cache_dir() -> Path:
    """Where computed contact tables are kept: ``$NGT_CACHE_DIR/contact`` or
    ``~/.cache/ngt_fullcar/contact``."""
    return user_cache_dir("contact")


def profile_tables(g: ContactGeometry, E: float, nu: float, ref_load: float,
                   y_max: float = 0.012, step: float = 5e-5) -> DynamicTables:
    """``dynamic_tables`` of ``g`` (its contact table first: a few seconds), kept per
    process and on disk (``cache_dir``, keyed by a digest of every input; a file that
    does not read back is computed again).

    Parameters
    ----------
    g : ContactGeometry
        Wheel, rail and track data.
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio of wheel and rail.
    ref_load : float
        The load at which the ellipse is computed [N] (its axes scale with N^(1/3)).
    y_max, step : float
        The lateral shifts -y_max..y_max [m] every ``step`` [m] (``contact_table``).
    """
    key = (CACHE_VERSION, g.wheel.name, g.wheel.s.tobytes(), g.wheel.f.tobytes(), g.wheel.back,
           g.rail.name, g.rail.u.tobytes(), g.rail.z.tobytes(), g.wheel_radius, g.inclination,
           g.gauge, g.flange_back, g.gauge_depth, E, nu, ref_load, y_max, step)
    if key in _MEMO:
        return _MEMO[key]
    digest = hashlib.sha256(repr(key).encode()).hexdigest()[:20]
    path = cache_dir() / f"tables-{digest}.npz"
    tab = None
    if path.is_file():
        try:
            with np.load(path) as d:
                wheel = {k: np.array(d[f"w_{k}"]) for k in WHEEL_KEYS}
                ws = {k: np.array(d[f"s_{k}"]) for k in WHEELSET_KEYS}
                fl = float(d["flange"])
                tab = DynamicTables(float(d["y0"]), float(d["dy"]), wheel, ws, float(d["r0"]),
                                    float(d["b0"]), None if np.isnan(fl) else fl)
        except (OSError, KeyError, ValueError):
            tab = None
    if tab is None:
        tab = dynamic_tables(g, contact_table(g, y_max, step), E, nu, ref_load)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_save_npz(path, y0=tab.y0, dy=tab.dy, r0=tab.wheel_radius,
                            b0=tab.contact_semi_width,
                            flange=np.nan if tab.flange_shift is None else tab.flange_shift,
                            **{f"w_{k}": tab.wheel[k] for k in WHEEL_KEYS},
                            **{f"s_{k}": tab.wheelset[k] for k in WHEELSET_KEYS})
        except OSError:
            pass                 # a read-only home: compute again next time
    _MEMO[key] = tab
    return tab

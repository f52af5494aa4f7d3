"""Numbers as an engineer writes them: significant digits, SI units, km/h for speeds."""

from __future__ import annotations

import math

from ..constants import KMH


def num(v, sig: int = 4) -> str:
    """``v`` with ``sig`` significant digits (no exponent between 1e-3 and 1e6); '-' for None/NaN."""
    if v is None or isinstance(v, str):
        return "-" if v is None else v
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if not math.isfinite(v):
        return "-"
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 1e6 or a < 1e-3:
        return f"{v:.{sig - 1}e}"
    digits = sig - 1 - int(math.floor(math.log10(a)))
    return f"{v:.{max(digits, 0)}f}"


def fixed(v, nd: int = 2) -> str:
    """``v`` with ``nd`` decimals; '-' for None/NaN."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{nd}f}"


def pm(mean, half, nd: int = 2) -> str:
    """``mean +- half`` (the half-width of a confidence interval), or the mean alone.

    Parameters
    ----------
    mean : float or None
        The mean; None gives '-'.
    half : float or None
        The half-width of the interval; None or NaN gives the mean alone.
    nd : int
        Decimals of both numbers.
    """
    if mean is None:
        return "-"
    if half is None or (isinstance(half, float) and not math.isfinite(half)):
        return fixed(mean, nd)
    return f"{mean:.{nd}f} ± {half:.{nd}f}"


#: units of parameter fields by exact name, then by prefix (SI)
UNITS = {"speed": "km/h", "duration": "s", "step": "s", "seed": "", "eval_fraction": "",
         "output_rate": "Hz", "spectral_radius": "", "newton_rel_tol": "", "modified_newton": "",
         "lambda_min": "m", "lambda_max": "m", "dx": "m", "start_x": "m", "alpha": "",
         "beta": "", "R": "m", "stroke": "m", "rho": "kg/m³", "atf": "s/m", "sign_mode": "",
         "layout": "", "psd_vertical": "", "psd_crosslevel": "", "geometry": "",
         "irregularities": "", "name": "", "carbody_length": "m", "floor_height": "m",
         "wheel_radius": "m", "bogie_semi_distance": "m", "wheelbase_semi": "m",
         "bending_hz": "Hz", "torsion_hz": "Hz", "damping_ratio": "", "model": "",
         "second_bending": "", "torsion": "", "n_floor_points": "", "element_length": "m"}
_PREFIX = (("m_", "kg"), ("i_", "kg m²"), ("k_", "N/m"), ("c_", "N s/m"))


def unit(field: str) -> str:
    """The unit of a parameter field (SI; speeds shown in km/h)."""
    if field in UNITS:
        return UNITS[field]
    if field.endswith("_semi_width"):
        return "m"
    for p, u in _PREFIX:
        if field.startswith(p):
            return u
    return ""


def param_value(field: str, v) -> str:
    """A parameter value for a table: speeds in km/h, numbers with 4-5 significant digits."""
    if field == "speed" and isinstance(v, (int, float)):
        return num(v * KMH, 4)
    if isinstance(v, float):
        return "-" if not math.isfinite(v) else format(v, ".5g")
    if isinstance(v, (list, tuple)):
        return ", ".join(param_value(field, x) for x in v)
    return str(v)

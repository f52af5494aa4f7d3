"""ERRI B176 track irregularity spectra and the German high-speed spectrum.

All spectra are **one-sided** power spectral densities in the angular spatial
frequency Omega = 2 pi / lambda [rad/m]:

* vertical and horizontal (alignment) irregularities in m^2/(rad/m);
* crosslevel as an angle in rad^2/(rad/m).

One-sided means that the variance of the irregularity in a wavelength band
[lambda_1, lambda_2] is the integral of S(Omega) dOmega from 2 pi/lambda_2 to
2 pi/lambda_1 (no factor 2, no negative frequencies). Converted to cycles per
metre F = Omega / (2 pi), S_F(F) = 2 pi S(Omega).

Source: docs/study.md section 5 (ERRI B176 coefficient table, and the closed form
of the vertical rows).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from scipy.integrate import simpson

from .. import reference
from ..errors import ParameterError
from ..parameters import PSD_NAMES
from ..paramtools import check_choice, check_positive

#: ERRI B176 coefficients (b0, b2, a0, a2, a4, a6) of
#: S(Omega) = (b0 + b2 Omega^2) / (a0 + a2 Omega^2 + a4 Omega^4 + a6 Omega^6);
#: docs/study.md section 5. Vertical/horizontal in m^2/(rad/m), crosslevel in rad^2/(rad/m).
ERRI_B176 = {
    "horizontal-low": (1.440846e-7, 0.0, 0.00028855, 0.6803895, 1.0, 0.0),
    "horizontal-high": (4.164787e-7, 0.0, 0.00028855, 0.6803895, 1.0, 0.0),
    "vertical-low": (2.741619e-7, 0.0, 0.00028855, 0.6803895, 1.0, 0.0),
    "vertical-high": (7.343623e-7, 0.0, 0.00028855, 0.6803895, 1.0, 0.0),
    "crosslevel-low": (0.0, 4.87399e-7, 5.535659e-5, 0.1308172, 0.8722335, 1.0),
    "crosslevel-high": (0.0, 1.305533e-6, 5.535659e-5, 0.1308172, 0.8722335, 1.0),
}

#: German high-speed spectrum constants (docs/study.md section 5): cut-off and
#: roll-off angular frequencies [rad/m] and the level A_v [m rad] per quality.
GERMAN_OMEGA_C = 0.8246
GERMAN_OMEGA_R = 0.0206
GERMAN_A_V = {"low": 4.032e-7, "high": 1.080e-6}

if tuple(ERRI_B176) != PSD_NAMES:  # the parameters module and this table must agree
    raise ImportError("ERRI_B176 and parameters.PSD_NAMES differ")


def psd_unit(name: str) -> str:
    """Unit of the spectrum ``name``: 'm^2/(rad/m)' or 'rad^2/(rad/m)' (crosslevel)."""
    check_choice("psd", name, PSD_NAMES)
    return "rad^2/(rad/m)" if name.startswith("crosslevel") else "m^2/(rad/m)"


def erri_psd(name: str, omega) -> np.ndarray:
    """One-sided ERRI B176 PSD ``name`` at angular spatial frequency ``omega``.

    Parameters
    ----------
    name : str
        One of ``ngt_fullcar.parameters.PSD_NAMES``.
    omega : array_like
        Angular spatial frequency Omega = 2 pi / lambda [rad/m], >= 0.

    Returns
    -------
    numpy.ndarray
        S(Omega) in m^2/(rad/m) (crosslevel: rad^2/(rad/m)), same shape as ``omega``.

    Raises
    ------
    ParameterError
        For an unknown ``name`` (the message lists the allowed names).
    """
    check_choice("psd", name, PSD_NAMES)
    b0, b2, a0, a2, a4, a6 = ERRI_B176[name]
    w2 = np.asarray(omega, dtype=float) ** 2
    return (b0 + b2 * w2) / (a0 + w2 * (a2 + w2 * (a4 + w2 * a6)))


def german_psd(quality: str, omega) -> np.ndarray:
    """German high-speed vertical spectrum S = A_v Oc^2 / ((Omega^2 + Or^2)(Omega^2 + Oc^2)).

    Parameters
    ----------
    quality : {'low', 'high'}
        Irregularity level, matching the ERRI B176 'vertical-low' and
        'vertical-high' rows ('high' has the larger amplitude; the study used it).
    omega : array_like
        Angular spatial frequency [rad/m].

    Returns
    -------
    numpy.ndarray
        One-sided PSD in m^2/(rad/m).
    """
    check_choice("quality", quality, tuple(GERMAN_A_V))
    w2 = np.asarray(omega, dtype=float) ** 2
    oc2, or2 = GERMAN_OMEGA_C ** 2, GERMAN_OMEGA_R ** 2
    return GERMAN_A_V[quality] * oc2 / ((w2 + or2) * (w2 + oc2))


def band_variance(name: str, lambda_min: float, lambda_max: float, n: int = 20001) -> float:
    """Variance [m^2 or rad^2] of spectrum ``name`` between two wavelengths [m].

    The integral of S(Omega) dOmega over [2 pi/lambda_max, 2 pi/lambda_min]
    (composite Simpson on a logarithmic grid, relative error < 1e-8 for these
    smooth spectra).

    Parameters
    ----------
    name : str
        ERRI B176 spectrum name (``erri_psd``).
    lambda_min, lambda_max : float
        The wavelength band [m], 0 < lambda_min < lambda_max.
    n : int
        Points of the logarithmic grid.
    """
    check_positive("lambda_min", lambda_min)
    check_positive("lambda_max", lambda_max)
    if lambda_min >= lambda_max:
        raise ParameterError(f"lambda_min = {lambda_min!r} is not allowed: must be "
                             f"< lambda_max = {lambda_max!r}")
    u = np.linspace(np.log(2 * np.pi / lambda_max), np.log(2 * np.pi / lambda_min), n)
    w = np.exp(u)
    return float(simpson(erri_psd(name, w) * w, x=u))  # dOmega = Omega du


def road_psd(omega) -> np.ndarray:
    """Table C.1 "bad unfortified road", one-sided [m^2/(rad/m)] at Omega [rad/m]."""
    b0, a0, a2, a4 = reference.ROAD_PSD_C1
    w2 = np.asarray(omega, float) ** 2
    return b0 / (a0 + w2 * (a2 + w2 * a4))


#: spectra a ``SpectrumBand`` can name: the ERRI B176 rows, the German high-speed
#: spectrum ("german-low/high", = ERRI vertical-low/high) and the road of Table C.1
SPECTRA = PSD_NAMES + ("german-low", "german-high", "bad-unfortified-road")


@dataclass(frozen=True)
class SpectrumBand:
    """A one-sided spatial spectrum in a wavelength band, at a speed, times a level factor.

    The excitation of the quarter-car and design studies (the full car uses
    ``ngt_fullcar.track.excitation.Excitation`` with two rails and a layout).

    Attributes
    ----------
    psd : str
        One of ``SPECTRA``.
    lambda_min, lambda_max : float
        Wavelength band [m].
    speed : float
        Running speed [m/s].
    scale : float
        Factor on the PSD (1 = as published).
    key : str
        Short name for tables (optional).
    """

    psd: str
    lambda_min: float
    lambda_max: float
    speed: float = 0.0
    scale: float = 1.0
    key: str = ""

    def __post_init__(self) -> None:
        check_choice("psd", self.psd, SPECTRA)
        check_positive("lambda_min", self.lambda_min)
        check_positive("lambda_max", self.lambda_max)
        if self.lambda_min >= self.lambda_max:
            raise ParameterError(f"lambda_min = {self.lambda_min!r} is not allowed: must be "
                                 f"< lambda_max = {self.lambda_max!r} [m]")
        check_positive("scale", self.scale)

    def psd_func(self) -> Callable[[np.ndarray], np.ndarray]:
        """Omega [rad/m] -> scale * S(Omega), one-sided [m^2/(rad/m)]."""
        c, name = self.scale, self.psd
        if name == "bad-unfortified-road":
            return lambda om: c * road_psd(om)
        if name.startswith("german-"):
            q = name.split("-")[1]
            return lambda om: c * german_psd(q, om)
        return lambda om: c * erri_psd(name, om)

    @property
    def label(self) -> str:
        return f"ERRI {self.psd}, {self.lambda_min:g}-{self.lambda_max:g} m"

    def describe(self) -> str:
        lvl = "" if self.scale == 1.0 else f" x {self.scale:.4g} (level-matched)"
        return (f"{self.psd}{lvl}, {self.lambda_min:g}-{self.lambda_max:g} m, "
                f"{self.speed * 3.6:g} km/h")

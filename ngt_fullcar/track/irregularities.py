"""Random-phase synthesis of track irregularities from a one-sided PSD.

Method
------
On a periodic grid x_k = k dx, k = 0 .. N-1, the profile is the sum of cosines

    z(x) = sum_m A_m cos(Omega_m x + phi_m),   Omega_m = 2 pi m / (N dx),
    A_m = sqrt(2 S(Omega_m) dOmega),           dOmega = 2 pi / (N dx),

over every grid frequency with lambda_min <= 2 pi / Omega_m <= lambda_max, with
independent phases phi_m uniform on [0, 2 pi). Each cosine carries the variance
A_m^2 / 2 = S(Omega_m) dOmega, so the variance of the profile in any band is the
Riemann sum of the one-sided S over that band (variance = integral of S dOmega).
The sum is evaluated with one inverse real FFT, O(N log N); its exact
derivative dz/dx (the same sum times i Omega_m) comes from a second one.

The amplitudes are deterministic (random phase, not random amplitude): the
realized spectrum has no estimator scatter, only the phases are random. This is
the "random phase shift" method the study names (Appendix B).

Reproducibility
---------------
Phases are drawn for *every* FFT bin, in order, from the generator given, so a
seed gives bit-identical profiles, and changing the band [lambda_min,
lambda_max] leaves the phases of the remaining components unchanged. Vertical
and crosslevel use independent streams spawned from ``SeedSequence(seed)``.

Defaults (in ``ngt_fullcar.parameters.TrackParams``): 3 m to 150 m, dx =
0.1 m. 3 m is the short end of ERRI B176's measured range; 150 m reaches 0.8 Hz
at 440 km/h, below car-body bounce and pitch, as EN 14363 (D2 range) asks at high
speed; 0.1 m gives 30 points per shortest wave.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy import fft as sfft

from ..errors import ParameterError
from ..parameters import TrackParams
from ..paramtools import check_positive
from .psd import erri_psd

#: period of the synthesized profile [m] unless a run needs a longer track: the
#: Test Track 3 layout length, so that every case of a study (any speed or
#: duration that fits) sees the same irregularities for the same seed.
SYNTHESIS_LENGTH = 13000.0


def _check_band(lambda_min: float, lambda_max: float, dx: float) -> None:
    check_positive("lambda_min", lambda_min)
    check_positive("lambda_max", lambda_max)
    check_positive("dx", dx)
    if lambda_min >= lambda_max:
        raise ParameterError(f"lambda_min = {lambda_min!r} is not allowed: must be "
                             f"< lambda_max = {lambda_max!r} [m]")
    if dx > lambda_min / 4:
        raise ParameterError(f"dx = {dx!r} is not allowed: must be <= lambda_min/4 = "
                             f"{lambda_min / 4} m (at least 4 points per shortest wave)")


def check_seed(seed) -> int:
    """Return ``seed`` if it is an integer >= 0, else raise ParameterError."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed = {seed!r} is not allowed: must be an integer >= 0")
    return int(seed)


def synthesize(n: int, dx: float, psd: str | Callable, lambda_min: float, lambda_max: float,
               rng: np.random.Generator, n_period: int | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """Random-phase profile and its slope on x_k = k dx, k = 0 .. n-1.

    Parameters
    ----------
    n : int
        Number of points returned.
    dx : float
        Grid spacing [m].
    psd : str or callable
        ERRI B176 spectrum name (``ngt_fullcar.parameters.PSD_NAMES``), or any
        one-sided spectrum as a function Omega [rad/m] -> S(Omega).
    lambda_min, lambda_max : float
        Wavelength band synthesized [m].
    rng : numpy.random.Generator
        Source of the phases (one uniform draw per FFT bin).
    n_period : int, optional
        Period of the profile in points; default ``max(n, ceil(4 lambda_max/dx))``
        so that the longest wave fits at least four times.

    Returns
    -------
    z, dz : numpy.ndarray
        Profile [m, or rad for crosslevel] and its exact derivative d z/d x
        [1/1, or rad/m], shape (n,).
    """
    _check_band(lambda_min, lambda_max, dx)
    if n < 1:
        raise ParameterError(f"n = {n!r} is not allowed: must be >= 1 point")
    if n_period is None:
        n_period = max(n, math.ceil(4 * lambda_max / dx))
    if n_period < n:
        raise ParameterError(f"n_period = {n_period} is not allowed: must be >= n = {n}")
    nb = n_period // 2 + 1
    k = np.arange(nb)
    d_omega = 2 * np.pi / (n_period * dx)
    omega = k * d_omega
    phase = rng.uniform(0.0, 2 * np.pi, size=nb)  # drawn for every bin: band-independent
    with np.errstate(divide="ignore"):
        lam = np.where(k > 0, 2 * np.pi / np.where(k > 0, omega, 1.0), np.inf)
    # the bin at Nyquist (even n_period) is excluded: its cosine cannot carry a phase,
    # and dx <= lambda_min/4 keeps it out of band anyway
    band = (lam >= lambda_min) & (lam <= lambda_max) & (k > 0) & (2 * k < n_period)
    amp = np.zeros(nb)
    spectrum = psd if callable(psd) else (lambda om: erri_psd(psd, om))
    amp[band] = np.sqrt(2.0 * np.asarray(spectrum(omega[band]), float) * d_omega)
    # irfft: x_j = (2/N) |X_m| cos(...) for 0 < m < N/2, hence X_m = N A_m / 2
    spec = (0.5 * n_period) * amp * np.exp(1j * phase)
    z = sfft.irfft(spec, n_period)[:n]
    dz = sfft.irfft(1j * omega * spec, n_period)[:n]
    return z, dz


def random_profile(x, psd: str = "vertical-high", lambda_min: float = 3.0,
                   lambda_max: float = 150.0, seed: int = 1) -> np.ndarray:
    """Random-phase irregularity on a given uniform grid ``x`` [m].

    The profile is periodic with period ``max(len(x), ceil(4 lambda_max/dx))`` points
    and starts at ``x[0]`` (only the spacing of ``x`` matters).

    Parameters
    ----------
    x : array_like
        Uniformly spaced, increasing positions [m], at least 2.
    psd : str
        ERRI B176 spectrum name (``ngt_fullcar.parameters.PSD_NAMES``).
    lambda_min, lambda_max : float
        Wavelength band [m].
    seed : int
        Seed of ``numpy.random.default_rng``; same seed, same profile (bit-identical).

    Returns
    -------
    numpy.ndarray
        z(x) [m] (crosslevel spectra: angle [rad]).
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 2:
        raise ParameterError("x must be a 1-D grid of at least 2 positions [m]")
    dx = (x[-1] - x[0]) / (x.size - 1)
    if not (dx > 0) or not np.allclose(np.diff(x), dx, rtol=1e-6, atol=1e-9 * abs(dx)):
        raise ParameterError("x must be uniformly spaced and increasing")
    z, _ = synthesize(x.size, dx, psd, lambda_min, lambda_max,
                      np.random.default_rng(check_seed(seed)))
    return z


@dataclass(frozen=True)
class RailIrregularities:
    """Irregularities on the periodic grid x_k = k dx, k = 0 .. n-1.

    Attributes
    ----------
    dx : float
        Grid spacing [m].
    vertical, d_vertical : numpy.ndarray
        Vertical (mean of the two rails) irregularity [m] and its slope [-].
    crosslevel, d_crosslevel : numpy.ndarray
        Crosslevel angle phi [rad] and its derivative [rad/m].
    semi_width : float
        Half distance of the contact points [m].
    """

    dx: float
    vertical: np.ndarray
    d_vertical: np.ndarray
    crosslevel: np.ndarray
    d_crosslevel: np.ndarray
    semi_width: float
    #: alignment (lateral position of the track centre line) [m] and its slope [-]
    #: (None unless asked for)
    alignment: np.ndarray | None = None
    d_alignment: np.ndarray | None = None

    @property
    def n(self) -> int:
        """Number of grid points (the period)."""
        return self.vertical.size

    @property
    def left(self) -> np.ndarray:
        """Left rail z_v + b phi [m]."""
        return self.vertical + self.semi_width * self.crosslevel

    @property
    def right(self) -> np.ndarray:
        """Right rail z_v - b phi [m]."""
        return self.vertical - self.semi_width * self.crosslevel


def long_wave_weight(x, start: float, ramp: float) -> tuple[np.ndarray, np.ndarray]:
    """Weight of a mixed track's long waves and its slope: 0 before ``start``, 1 after
    ``start + ramp``, a raised cosine between.

    Parameters
    ----------
    x : array
        Track positions [m].
    start, ramp : float
        Where the long waves begin to fade in, and over what length [m].
    """
    u = np.clip((np.asarray(x, float) - start) / ramp, 0.0, 1.0)
    w = 0.5 - 0.5 * np.cos(np.pi * u)
    dw = np.where((u > 0) & (u < 1), 0.5 * np.pi / ramp * np.sin(np.pi * u), 0.0)
    return w, dw


def _profile(n: int, track: TrackParams, psd, ss) -> tuple[np.ndarray, np.ndarray]:
    """One irregularity over n points: the band, or a mixed track's two parts.

    A mixed track sums the band [lambda_min, mixed_split] and, weighted by
    ``long_wave_weight``, (mixed_split, lambda_max]: both from generators of the same
    seed sequence, so every component keeps the phase it has in the plain band (the
    phases are drawn for every bin), and past the fade-in the profile is the plain one.
    """
    lo, hi, dx = track.lambda_min, track.lambda_max, track.dx
    if not track.long_waves_from > 0:
        return synthesize(n, dx, psd, lo, hi, np.random.default_rng(ss), n)
    split = track.mixed_split
    zs, dzs = synthesize(n, dx, psd, lo, split, np.random.default_rng(ss), n)
    # the bin at exactly split belongs to the short part
    zl, dzl = synthesize(n, dx, psd, split * (1 + 1e-12), hi, np.random.default_rng(ss), n)
    w, dw = long_wave_weight(np.arange(n) * dx, track.long_waves_from, hi)
    return zs + w * zl, dzs + w * dzl + dw * zl


def rail_irregularities(track: TrackParams, seed: int, length: float = SYNTHESIS_LENGTH,
                        semi_width: float = 0.75, alignment: bool = False) -> RailIrregularities:
    """Left/right rail irregularities from independent vertical and crosslevel realizations.

    z_left = z_v + b phi, z_right = z_v - b phi, with z_v from ``track.psd_vertical``
    and phi [rad] from ``track.psd_crosslevel``, b = ``semi_width`` [m]. The two
    realizations use the two children of ``numpy.random.SeedSequence(seed)``.

    Parameters
    ----------
    track : TrackParams
        Spectra, band [lambda_min, lambda_max] and spacing dx.
    seed : int
        Irregularity seed (integer >= 0).
    length : float
        Period of the profile [m]; rounded up to whole dx.
    semi_width : float
        Contact-point half distance b [m]; 0.75 m.
    alignment : bool
        Also the alignment from ``track.psd_lateral``, from the third child of the seed
        sequence (the first two, and so the vertical and crosslevel, are the same).
    """
    check_seed(seed)
    check_positive("length", length)
    check_positive("semi_width", semi_width)
    n = max(2, math.ceil(length / track.dx - 1e-9))
    ss_vertical, ss_cross, ss_align = np.random.SeedSequence(int(seed)).spawn(3)
    zv, dzv = _profile(n, track, track.psd_vertical, ss_vertical)
    ph, dph = _profile(n, track, track.psd_crosslevel, ss_cross)
    ya = dya = None
    if alignment:
        ya, dya = _profile(n, track, track.psd_lateral, ss_align)
    return RailIrregularities(track.dx, zv, dzv, ph, dph, float(semi_width), ya, dya)

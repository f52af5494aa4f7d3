"""Ride comfort from acceleration time series: Sperling Wz and EN 12299 (plain numpy/scipy).

Weightings
----------
* Sperling B_v (docs/study.md section 6) and B_l = 1.25 B_v. B_v^2 is a rational
  function of f^2; with p = s / (2 pi) it factors exactly as
  |H(j 2 pi f)|^2 = B_v(f)^2 for

      H(s) = 0.588 (0.25 p^2 + sqrt(1.911) p) / (0.0368 p^3 + 0.277 p^2 + 1.563 p + 1),

  because (1 - 0.277 f^2) + j (1.563 f - 0.0368 f^3) is the denominator
  polynomial at p = j f and 1.911 f^2 + (0.25 f^2)^2 = |0.25 (j f)^2 + sqrt(1.911) j f|^2.
  The denominator is Hurwitz (0.277 * 1.563 > 0.0368 * 1), the zeros are p = 0
  and p = -5.530 (f = 5.53 Hz): a stable, minimum-phase realization.
* ISO 2631-1 / ISO 8041 weightings Wb (vertical, EN 12299 and ISO 2631-4), Wd
  (horizontal) and Wk: band limiting (2nd-order Butterworth high-pass f1 = 0.4 Hz
  and low-pass f2 = 100 Hz, Q1 = 1/sqrt 2), a-v transition (f3, f4, Q4) and
  upward step (f5, Q5, f6, Q6), gain K, with the parameters of ISO 8041:2005
  (for Wb as ISO 2631-4:2001 Table A.1, which rounds Q1 to 0.71; we use the exact
  1/sqrt 2. BS 6841 writes Wb with K = 0.4 and the step normalized to 1 at DC;
  the product is the same curve, since 1.024 (2.5/4)^2 = 0.400).

Discretization
--------------
The weightings are applied in the frequency domain: the record is extended by its
mirror image (even extension, so there is no jump at the ends), transformed with
one real FFT, multiplied by |H(j 2 pi f)| of the analog filter at every bin, and
transformed back. So the gain at every frequency up to Nyquist is that of the
analog filter exactly, at any sampling rate, with none of the warping of a
bilinear transform (which at 500 Hz is already 1 % in frequency at 30 Hz). The
filter is zero-phase; every index here is an rms (Wz, a_w,rms, 5 s rms, P95,
Cc), which depends on the gain only (Parseval), so the analog phase is not needed.

Limits
------
Sampling rate fs >= 160 Hz (``FS_MIN``): the weightings matter up to 80 Hz
(the EN 12299 / ISO 2631-4 band is 0.4-80 Hz), so Nyquist must reach 80 Hz.
Records shorter than 5 s (``MIN_RECORD_S``, one EN 12299 block) are rejected.
Accelerations are in m/s^2 (gravity removed), time in s.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import fft as sfft

from .errors import ParameterError
from .paramtools import check_choice, check_positive

#: lowest accepted sampling rate [Hz]: Nyquist at 80 Hz, the top of the comfort band
FS_MIN = 160.0
#: shortest accepted record [s]: one EN 12299 5 s block
MIN_RECORD_S = 5.0
#: EN 12299 block / Cc window length [s]
BLOCK_S = 5.0
#: default band of the spectral Sperling method [Hz] (Sperling's range of validity)
SPECTRAL_BAND_HZ = (0.5, 30.0)

DIRECTIONS = ("vertical", "lateral")
WEIGHTINGS = ("sperling-vertical", "sperling-lateral", "wb", "wd", "wk")

#: ISO 8041:2005 weighting parameters: f1, f2, f3, f4, Q4, f5, Q5, f6, Q6, K
#: (f in Hz; None = that stage absent). Q1 = 1/sqrt(2) for both band limits.
ISO_PARAMETERS = {
    "wb": (0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024),
    "wd": (0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None, 1.0),
    "wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
}


# --------------------------------------------------------------------------
# analog filters
# --------------------------------------------------------------------------

def sperling_filter(direction: str = "vertical") -> tuple[np.ndarray, np.ndarray]:
    """Analog Sperling weighting H(s) with |H(j 2 pi f)| = B_v(f) (or B_l = 1.25 B_v).

    Parameters
    ----------
    direction : {'vertical', 'lateral'}

    Returns
    -------
    b, a : numpy.ndarray
        Numerator and denominator coefficients in descending powers of s [s in rad/s],
        as ``scipy.signal.freqs`` takes them.
    """
    check_choice("direction", direction, DIRECTIONS)
    w = 2 * np.pi
    gain = 0.588 * (1.25 if direction == "lateral" else 1.0)
    b = gain * np.array([0.25 / w**2, math.sqrt(1.911) / w, 0.0])
    a = np.array([0.0368 / w**3, 0.277 / w**2, 1.563 / w, 1.0])
    return b, a


def sperling_b(f, direction: str = "vertical") -> np.ndarray:
    """Sperling weighting B_v(f) (or B_l = 1.25 B_v) from the closed formula, f in Hz."""
    check_choice("direction", direction, DIRECTIONS)
    f = np.asarray(f, dtype=float)
    f2 = f * f
    bv = 0.588 * np.sqrt((1.911 * f2 + (0.25 * f2) ** 2)
                         / ((1 - 0.277 * f2) ** 2 + (1.563 * f - 0.0368 * f * f2) ** 2))
    return bv * (1.25 if direction == "lateral" else 1.0)


def _iso_sections(name: str):
    f1, f2, f3, f4, q4, f5, q5, f6, q6, k = ISO_PARAMETERS[name]
    w1, w2, w3, w4 = (2 * np.pi * x for x in (f1, f2, f3, f4))
    q1 = 1 / math.sqrt(2)
    secs = [([1.0, 0.0, 0.0], [1.0, w1 / q1, w1 * w1]),            # high-pass f1
            ([w2 * w2], [1.0, w2 / q1, w2 * w2]),                  # low-pass f2
            ([w4 * w4 / w3, w4 * w4], [1.0, w4 / q4, w4 * w4])]    # a-v transition
    if f5 is not None:
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        secs.append(([1.0, w5 / q5, w5 * w5], [1.0, w6 / q6, w6 * w6]))  # upward step
    return secs, k


def iso_filter(name: str) -> tuple[np.ndarray, np.ndarray]:
    """Analog ISO 2631-1 / ISO 8041 weighting ``name`` ('wb', 'wd' or 'wk') as (b, a) in s."""
    check_choice("weighting", name, tuple(ISO_PARAMETERS))
    secs, k = _iso_sections(name)
    b, a = np.array([k]), np.array([1.0])
    for bs, as_ in secs:
        b, a = np.polymul(b, bs), np.polymul(a, as_)
    return b, a


def weighting_gain(weighting: str, f) -> np.ndarray:
    """|H(j 2 pi f)| of weighting ``weighting`` at frequencies ``f`` [Hz] (exact analog gain).

    ISO weightings are evaluated section by section (better conditioned than the
    expanded polynomials).
    """
    check_choice("weighting", weighting, WEIGHTINGS)
    f = np.asarray(f, dtype=float)
    if weighting.startswith("sperling"):
        return sperling_b(f, weighting.split("-")[1])
    s = 2j * np.pi * f
    secs, k = _iso_sections(weighting)
    h = np.full(f.shape, k, dtype=complex)
    for bs, as_ in secs:
        h *= np.polyval(bs, s) / np.polyval(as_, s)
    return np.abs(h)


# --------------------------------------------------------------------------
# signal checks and weighting
# --------------------------------------------------------------------------

def _check_signal(a, fs: float, name: str = "a", min_s: float = MIN_RECORD_S) -> np.ndarray:
    check_positive("fs", fs)
    if fs < FS_MIN:
        raise ParameterError(f"fs = {fs!r} Hz is not allowed: must be >= {FS_MIN:g} Hz "
                             "(Nyquist must reach 80 Hz, the top of the comfort band)")
    x = np.asarray(a, dtype=float)
    if x.ndim != 1:
        raise ParameterError(f"{name} must be a 1-D acceleration series [m/s^2]")
    bad = ~np.isfinite(x)
    if bad.any():
        raise ParameterError(f"{name} contains NaN or inf (first at sample {int(np.argmax(bad))})")
    if x.size < min_s * fs:
        raise ParameterError(f"{name} = {x.size} samples ({x.size / fs:g} s) is too short: "
                             f"must be >= {min_s:g} s at fs = {fs:g} Hz")
    return x


def weighted(a, fs: float, weighting: str) -> np.ndarray:
    """Frequency-weighted acceleration [m/s^2], same length as ``a``.

    Parameters
    ----------
    a : array_like
        Acceleration [m/s^2], 1-D, sampled at ``fs``; at least 5 s.
    fs : float
        Sampling rate [Hz], >= 160.
    weighting : str
        One of ``WEIGHTINGS``.

    Notes
    -----
    Zero-phase, exact analog gain at every FFT bin of the even (mirror) extension;
    see the module docstring.
    """
    check_choice("weighting", weighting, WEIGHTINGS)
    x = _check_signal(a, fs)
    n = x.size
    ext = np.concatenate([x, x[::-1]])
    f = sfft.rfftfreq(2 * n, 1.0 / fs)
    return sfft.irfft(sfft.rfft(ext) * weighting_gain(weighting, f), 2 * n)[:n]


def rms(x) -> float:
    """Root mean square sqrt(mean(x^2)) (about zero, not about the mean)."""
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x)))


def running_rms(x, fs: float, window_s: float = BLOCK_S) -> tuple[np.ndarray, np.ndarray]:
    """Sliding rms over the ``window_s`` [s] that end at each sample.

    Parameters
    ----------
    x : array_like
        The signal, 1-D (e.g. a weighted acceleration [m/s^2]).
    fs : float
        Sampling rate [Hz].
    window_s : float
        Window length [s], between 1/fs and the record length.

    Returns
    -------
    t, r : numpy.ndarray
        Window end times [s] (first sample at t = 0) and rms values, one per sample
        from the first full window on.
    """
    check_positive("window_s", window_s)
    x = np.asarray(x, dtype=float)
    w = int(round(window_s * fs))
    if w < 1 or w > x.size:
        raise ParameterError(f"window_s = {window_s!r} is not allowed: must be between "
                             f"1/fs and the record length {x.size / fs:g} s")
    c = np.concatenate([[0.0], np.cumsum(x * x)])
    ms = np.maximum(c[w:] - c[:-w], 0.0) / w  # cumulative sums: O(n) at any window
    t = (np.arange(w, x.size + 1) - 1) / fs
    return t, np.sqrt(ms)


def block_rms(x, fs: float, block_s: float = BLOCK_S) -> np.ndarray:
    """rms of consecutive, non-overlapping blocks of ``block_s`` [s] (an incomplete last
    block is dropped).

    Parameters
    ----------
    x : array_like
        The signal, 1-D (e.g. a weighted acceleration [m/s^2]).
    fs : float
        Sampling rate [Hz].
    block_s : float
        Block length [s]; the record must hold at least one block.
    """
    x = np.asarray(x, dtype=float)
    w = int(round(block_s * fs))
    nb = x.size // w
    if nb < 1:
        raise ParameterError(f"record of {x.size / fs:g} s is not allowed: must hold at least "
                             f"one {block_s:g} s block")
    return np.sqrt(np.mean(x[: nb * w].reshape(nb, w) ** 2, axis=1))


# --------------------------------------------------------------------------
# Sperling
# --------------------------------------------------------------------------

def _sperling_weighting(direction: str) -> str:
    check_choice("direction", direction, DIRECTIONS)
    return f"sperling-{direction}"


def wz(a, fs: float, direction: str = "vertical") -> float:
    """Sperling ride index of the whole record, Wz = 4.42 a_w,rms^0.3 (a_w in m/s^2).

    Parameters
    ----------
    a : array_like
        Floor acceleration [m/s^2] (vertical or lateral), >= 5 s.
    fs : float
        Sampling rate [Hz], >= 160.
    direction : {'vertical', 'lateral'}
        B_v or B_l = 1.25 B_v.
    """
    return 4.42 * rms(weighted(a, fs, _sperling_weighting(direction))) ** 0.3


def running_wz(a, fs: float, window_s: float = BLOCK_S, direction: str = "vertical"
               ) -> tuple[np.ndarray, np.ndarray]:
    """Running Sperling index: 4.42 (rms of the weighted signal over ``window_s``)^0.3.

    Returns (t, wz): window end times [s] and Wz, one per sample once the first
    window (default 5 s) is full.

    Parameters
    ----------
    a : array_like
        Floor acceleration [m/s^2] (vertical or lateral), >= 5 s.
    fs : float
        Sampling rate [Hz], >= 160.
    window_s : float
        Window length [s].
    direction : {'vertical', 'lateral'}
        B_v or B_l = 1.25 B_v.
    """
    aw = weighted(a, fs, _sperling_weighting(direction))
    t, r = running_rms(aw, fs, window_s)
    return t, 4.42 * r ** 0.3


def wz_spectral(a, fs: float, direction: str = "vertical",
                band_hz: tuple[float, float] = SPECTRAL_BAND_HZ) -> float:
    """Sperling's per-frequency method, Wz = (sum_i Wz_i^10)^(1/10).

    Wz_i = (100 B(f_i) a_i)^0.3 with a_i the amplitude [m/s^2] (100: to cm/s^2) of
    the i-th line of the record's amplitude spectrum (one-sided, 2|X_i|/N,
    rectangular window, mean removed) in ``band_hz`` (default 0.5-30 Hz).

    For a single sinusoid on a spectral line this equals ``wz`` (since
    a_i = sqrt 2 a_rms and 4.42 = (100 sqrt 2)^0.3). Unlike the rms method, which
    adds powers (Parseval, independent of the record length), it adds Wz_i^10 =
    (100 B a_i)^3: for broadband signals the result depends on the line spacing
    1/T (for a fixed PSD, a_i ~ T^-1/2, so Wz ~ T^(-1/20) once many lines count)
    and is therefore only comparable between records of equal length.

    Parameters
    ----------
    a : array_like
        Floor acceleration [m/s^2] (vertical or lateral), >= 5 s.
    fs : float
        Sampling rate [Hz], >= 160.
    direction : {'vertical', 'lateral'}
        B_v or B_l = 1.25 B_v.
    band_hz : tuple of float
        The (lowest, highest) frequency of the spectral lines summed [Hz].
    """
    check_choice("direction", direction, DIRECTIONS)
    x = _check_signal(a, fs)
    n = x.size
    amp = 2.0 * np.abs(sfft.rfft(x - x.mean())) / n
    f = sfft.rfftfreq(n, 1.0 / fs)
    sel = (f >= band_hz[0]) & (f <= band_hz[1]) & (f > 0) & (f < fs / 2)
    wzi = (100.0 * sperling_b(f[sel], direction) * amp[sel]) ** 0.3
    return float(np.sum(wzi ** 10) ** 0.1)


# --------------------------------------------------------------------------
# EN 12299
# --------------------------------------------------------------------------

def p95(a, fs: float, weighting: str, block_s: float = BLOCK_S) -> float:
    """95th percentile [m/s^2] of the 5 s rms values of the ``weighting``-weighted ``a``.

    The percentile interpolates linearly between order statistics (numpy default).
    EN 12299 asks for 5 min records (60 blocks); shorter records give fewer blocks.

    Parameters
    ----------
    a : array_like
        Acceleration [m/s^2], 1-D, >= 5 s.
    fs : float
        Sampling rate [Hz], >= 160.
    weighting : str
        One of ``WEIGHTINGS``.
    block_s : float
        Block length of the rms values [s].
    """
    return float(np.percentile(block_rms(weighted(a, fs, weighting), fs, block_s), 95))


def en12299_nmv(ax, ay, az, fs: float, block_s: float = BLOCK_S) -> float:
    """EN 12299 mean comfort, standard method (floor):

        N_MV = 6 sqrt((a_XP95^Wd)^2 + (a_YP95^Wd)^2 + (a_ZP95^Wb)^2),

    a_P95 the 95th percentile of the 5 s rms of the weighted floor accelerations
    [m/s^2]. Any of ``ax``, ``ay`` may be None (taken as zero). Scale: < 1.5 very
    comfortable, 1.5-2.5 comfortable, 2.5-3.5 medium, 3.5-4.5 uncomfortable.

    Parameters
    ----------
    ax, ay : array_like or None
        Longitudinal and lateral floor accelerations [m/s^2] (Wd-weighted); None: zero.
    az : array_like
        Vertical floor acceleration [m/s^2] (Wb-weighted); required.
    fs : float
        Sampling rate [Hz], >= 160.
    block_s : float
        Block length of the rms values [s].
    """
    if az is None:
        raise ParameterError("az is required for N_MV")
    terms = []
    for comp, w in ((ax, "wd"), (ay, "wd"), (az, "wb")):
        if comp is not None:
            terms.append(p95(comp, fs, w, block_s) ** 2)
    return 6.0 * math.sqrt(sum(terms))


def en12299_nmv_vertical(az, fs: float, block_s: float = BLOCK_S) -> float:
    """Vertical-only mean comfort: N_MV with the longitudinal and lateral terms zero,
    N_MV,z = 6 a_ZP95^Wb (``az`` floor vertical acceleration [m/s^2]).

    Parameters
    ----------
    az : array_like
        Vertical floor acceleration [m/s^2].
    fs : float
        Sampling rate [Hz], >= 160.
    block_s : float
        Block length of the rms values [s].
    """
    return en12299_nmv(None, None, az, fs, block_s)


def continuous_comfort(a, fs: float, axis: str = "z", window_s: float = BLOCK_S
                       ) -> tuple[np.ndarray, np.ndarray]:
    """EN 12299 continuous comfort Cc(t) [m/s^2]: rms of the weighted acceleration
    over the 5 s before t (Wb for ``axis='z'``, Wd for 'x' and 'y').

    Returns (t, cc), one value per sample once the first window is full.

    Parameters
    ----------
    a : array_like
        Floor acceleration [m/s^2] along ``axis``, >= 5 s.
    fs : float
        Sampling rate [Hz], >= 160.
    axis : {'x', 'y', 'z'}
        The direction of ``a`` (Wb for 'z', Wd for 'x' and 'y').
    window_s : float
        Window length [s].
    """
    check_choice("axis", axis, ("x", "y", "z"))
    return running_rms(weighted(a, fs, "wb" if axis == "z" else "wd"), fs, window_s)


# --------------------------------------------------------------------------
# summary
# --------------------------------------------------------------------------

def comfort_summary(a, fs: float, direction: str = "vertical") -> dict:
    """All indices of one floor acceleration record, as a flat dict (SI units).

    Keys: ``duration_s``, ``fs_hz``, ``mean_m_s2``, ``rms_m_s2`` (about zero, unweighted),
    ``a_w_rms_m_s2`` (Sperling-weighted rms), ``wz`` (rms method), ``wz_spectral``,
    ``wz_running_max`` (5 s windows), and EN 12299 with the weighting of that
    direction: ``en12299_weighting`` ('wb' vertical, 'wd' lateral),
    ``a_iso_w_rms_m_s2``, ``a_p95_m_s2``, ``n_mv_1axis`` (6 a_P95: N_MV with the
    other axes zero), ``cc_max_m_s2`` and ``cc_mean_m_s2``.

    Parameters
    ----------
    a : array_like
        Floor acceleration [m/s^2], 1-D, >= 5 s.
    fs : float
        Sampling rate [Hz], >= 160.
    direction : {'vertical', 'lateral'}
        The direction of ``a``: it chooses the Sperling and the EN 12299 weighting.
    """
    check_choice("direction", direction, DIRECTIONS)
    x = _check_signal(a, fs)
    sw = weighted(x, fs, _sperling_weighting(direction))
    iso = "wb" if direction == "vertical" else "wd"
    iw = weighted(x, fs, iso)
    aw = rms(sw)
    _, run = running_rms(sw, fs, BLOCK_S)
    _, cc = running_rms(iw, fs, BLOCK_S)
    a95 = float(np.percentile(block_rms(iw, fs, BLOCK_S), 95))
    return {
        "direction": direction,
        "duration_s": x.size / fs,
        "fs_hz": float(fs),
        "mean_m_s2": float(x.mean()),
        "rms_m_s2": rms(x),
        "a_w_rms_m_s2": aw,
        "wz": 4.42 * aw ** 0.3,
        "wz_spectral": wz_spectral(x, fs, direction),
        "wz_running_max": float(4.42 * run.max() ** 0.3),
        "en12299_weighting": iso,
        "a_iso_w_rms_m_s2": rms(iw),
        "a_p95_m_s2": a95,
        "n_mv_1axis": 6.0 * a95,
        "cc_max_m_s2": float(cc.max()),
        "cc_mean_m_s2": float(cc.mean()),
    }

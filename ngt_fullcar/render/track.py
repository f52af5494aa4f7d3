"""The figure of ``ngt-fullcar track``: a synthesized profile, its PSD and the layout."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy import signal

from ..parameters import TrackParams
from ..track import erri_psd
from .plots import plt, save


def track_figure(path: Path, x, irr, n, track: TrackParams, rails: bool, lay) -> None:
    """The profile (first km), its Welch PSD over the target PSD and the layout.

    Parameters
    ----------
    path : Path
        The PNG file to write.
    x : numpy.ndarray
        Track coordinates s of the profile [m], spaced ``track.dx``.
    irr : RailIrregularities
        The synthesized irregularities (their first ``n`` points are drawn).
    n : int
        The number of points of the profile.
    track : TrackParams
        The spectra, band [lambda_min, lambda_max] and spacing dx of the synthesis.
    rails : bool
        Draw the left and right rails instead of the vertical irregularity z_v.
    lay : Layout or None
        The design layout, drawn (height and cant) in a third panel; None: no panel.
    """
    nrows = 3 if lay is not None else 2
    fig, ax = plt.subplots(nrows, 1, figsize=(8, 3.0 * nrows), constrained_layout=True)
    show = x <= min(x[-1], 1000.0)  # at most 1 km, so that single waves stay visible
    if rails:
        ax[0].plot(x[show], irr.left[:n][show] * 1e3, lw=0.7, label="left rail z_v + b phi")
        ax[0].plot(x[show], irr.right[:n][show] * 1e3, lw=0.7, label="right rail z_v - b phi")
    else:
        ax[0].plot(x[show], irr.vertical[:n][show] * 1e3, lw=0.7, label="vertical z_v")
    ax[0].legend(loc="upper right")
    ax[0].set(xlabel="track coordinate s [m]", ylabel="irregularity [mm]",
              title=f"{track.psd_vertical} ({track.lambda_min:g}-{track.lambda_max:g} m), "
                    f"first {x[show][-1]:.0f} m of {x[-1]:.0f} m")
    ax[0].grid(alpha=0.3)

    # Welch estimate: S_F [m^2/(1/m)] -> S_Omega = S_F / (2 pi) [m^2/(rad/m)]
    nper = min(n, int(2 ** round(math.log2(max(16, 8 * track.lambda_max / track.dx)))))
    fF, sF = signal.welch(irr.vertical[:n], fs=1 / track.dx, nperseg=nper)
    om = 2 * np.pi * fF[1:]
    ax[1].loglog(om, sF[1:] / (2 * np.pi), lw=0.8,
                 label=f"Welch PSD of z_v ({x[-1]:.0f} m, {nper * track.dx:.0f} m segments)")
    om_t = np.geomspace(om[0], om[-1], 400)
    ax[1].loglog(om_t, erri_psd(track.psd_vertical, om_t), "k--", lw=1,
                 label="ERRI B176 target (one-sided)")
    for lam in (track.lambda_min, track.lambda_max):
        ax[1].axvline(2 * np.pi / lam, color="grey", lw=0.8, ls=":")
    ax[1].set(xlabel="angular spatial frequency Omega [rad/m]",
              ylabel="PSD [m$^2$/(rad/m)]", title="band [lambda_min, lambda_max] dotted")
    ax[1].set_ylim(erri_psd(track.psd_vertical, 2 * np.pi / track.lambda_min) * 1e-3, None)
    ax[1].legend(loc="lower left")
    ax[1].grid(alpha=0.3, which="both")

    if lay is not None:
        ax[2].plot(x, lay.height(x), label="design height z [m]")
        ax[2].set(xlabel="track coordinate s [m]", ylabel="design height [m]",
                  title=f"layout {lay.name}")
        tw = ax[2].twinx()
        tw.plot(x, lay.cant(x) * 1e3, color="C3", label="cant z_left - z_right [mm]")
        tw.set_ylabel("cant [mm]")
        ax[2].legend(loc="lower left")
        tw.legend(loc="lower right")
        ax[2].grid(alpha=0.3)
    save(fig, path, "ngt-fullcar track")

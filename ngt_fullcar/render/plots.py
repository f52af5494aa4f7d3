"""Figures (matplotlib, Agg backend): labelled axes in SI units, ranges that follow the data.

Every figure is saved by ``save``, atomically, as a PNG whose ``Description``
metadata names the command that wrote it.
"""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display: files only
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.signal import welch  # noqa: E402

from .. import comfort  # noqa: E402
from ..constants import POSITIONS  # noqa: E402
from ..io import atomic_write_bytes  # noqa: E402

#: decades below the highest PSD value that a PSD axis shows
PSD_DECADES = 5
#: frequency range of the PSD plots [Hz]: below the slowest car-body mode, above the
#: top of the comfort band (80 Hz)
PSD_F_RANGE = (0.1, 100.0)
#: labels of the four FDA points
FDA_LABELS = ("front left", "front right", "rear left", "rear right")


def save(fig, path: str | Path, command: str = "") -> Path:
    """Save ``fig`` as PNG at ``path`` (atomic; the command in the PNG metadata) and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to save.
    path : str or Path
        The PNG file to write.
    command : str
        The command that wrote it (put in the PNG's ``Description`` metadata).
    """
    path = Path(path)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight",
                metadata={"Software": "ngt_fullcar", "Description": f"written by {command}"})
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())
    return path


def figure(*args, **kwargs):
    """A new figure (``plt.subplots``)."""
    return plt.subplots(*args, **kwargs)


def welch_psd(x: np.ndarray, fs: float, seg_s: float = 10.0):
    """One-sided Welch PSD [(m/s^2)^2/Hz], Hann windows of ``seg_s`` seconds, 50 % overlap.

    Parameters
    ----------
    x : numpy.ndarray
        The signal, e.g. an acceleration [m/s^2].
    fs : float
        Sampling rate [Hz].
    seg_s : float
        Segment length [s]; at least 256 samples, at most the whole signal.
    """
    nper = int(min(len(x), max(256, seg_s * fs)))
    return welch(x, fs=fs, nperseg=nper)


def psd_limits(curves, decades: int = PSD_DECADES):
    """(low, high) of a PSD axis: the largest value in range and ``decades`` below it."""
    top = 0.0
    for f, p in curves:
        sel = (f >= PSD_F_RANGE[0]) & (f <= PSD_F_RANGE[1])
        if np.any(sel):
            top = max(top, float(np.max(p[sel])))
    if top <= 0:
        return None
    hi = 10 ** np.ceil(np.log10(top))
    return hi / 10 ** decades, hi


def evaluation_mask(series: dict, summary: dict) -> np.ndarray:
    """The evaluation window of a stored run."""
    t0 = summary["evaluation_window_s"][0]
    return series["t"] >= t0 - 1e-12


def label(summary: dict) -> str:
    """``case2 (native)``, ``baseline``; with what sets the run apart from the study's car:
    ``case5 (native, orifice 14.2 mm)``, ``case2 (fmu, active adaptive, flexible car body
    10 Hz)``, ``baseline (native, yaw FDA)``."""
    extra = []
    if summary["fda"] != "none":
        extra.append(summary["fda"])
    fp = summary.get("fda_params") or {}
    variant = summary.get("fda_variant") or fp.get("variant")
    if variant == "orifice" and fp.get("orifice_d"):
        extra.append(f"orifice {1e3 * fp['orifice_d']:.3g} mm")
    elif variant == "active":
        extra.append(f"active {summary.get('fda_controller') or fp.get('controller')}")
    cb = summary.get("carbody") or {}
    if cb.get("model") == "flexible":
        hz = cb.get("bending_hz") or (cb.get("free_modes_hz") or [None])[0]
        extra.append("flexible car body" + (f" {hz:.3g} Hz" if hz else ""))
    for grp in ("yaw", "lateral"):
        if summary.get(f"{grp}_fda"):
            extra.append(f"{grp} FDA")
    return summary["case"] + (f" ({', '.join(extra)})" if extra else "")


# --------------------------------------------------------------------------
# per-run figures (each with the baseline for reference where one is given)
# --------------------------------------------------------------------------

def floor_time_history(run, position: str, path, command: str, base=None) -> Path:
    """Floor vertical acceleration against time, its quasi-static part and the window.

    Parameters
    ----------
    run : RunResult
        The run, with its series.
    position : str
        The floor position, one of ``POSITIONS``.
    path : str or Path
        The PNG file to write.
    command : str
        The command that wrote it (put in the PNG's metadata).
    base : RunResult, optional
        The baseline run, drawn in grey behind it; None: not drawn.
    """
    s, sm = run.series, run.summary
    t = s["t"]
    fig, ax = figure(figsize=(9, 3.6))
    if base is not None:
        ax.plot(base.series["t"], base.series[f"acc_z_{position}"], lw=0.5, color="0.6",
                label="baseline")
    ax.plot(t, s[f"acc_z_{position}"], lw=0.5, color="C0", label=label(sm))
    ax.plot(t, s[f"acc_z_qs_{position}"], lw=1.0, color="C3", label="quasi-static part")
    t_eval = sm["evaluation_window_s"][0]
    ax.axvspan(t[0], t_eval, color="0.92", label="not evaluated")
    ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(f"floor acceleration z, {position} [m/s²]")
    ax.set_title(f"Car-body floor vertical acceleration, {position}, {label(sm)}")
    ax.legend(fontsize=8, loc="upper right", ncol=4)
    ax.grid(alpha=0.3)
    return save(fig, path, command)


def running_comfort(runs: list, position: str, path, command: str, title: str = "",
                    window_s: float = comfort.BLOCK_S) -> Path:
    """Running rms and running Sperling Wz (``window_s`` windows) of several runs.

    Parameters
    ----------
    runs : list of RunResult
        The runs, with their series (a baseline is drawn in grey).
    position : str
        The floor position, one of ``POSITIONS``.
    path : str or Path
        The PNG file to write.
    command : str
        The command that wrote it (put in the PNG's metadata).
    title : str
        The figure title ('': a default naming the position).
    window_s : float
        Length of the running windows [s].
    """
    fig, (a1, a2) = figure(1, 2, figsize=(11, 3.6))
    for i, r in enumerate(runs):
        x = r.series[f"acc_z_{position}"]
        fs = r.summary["output_rate_hz"]
        color = "0.55" if r.summary["case"] == "baseline" else f"C{i % 10}"
        tr, rr = comfort.running_rms(x, fs, window_s)
        tw, wz = comfort.running_wz(x, fs, window_s)
        a1.plot(tr, rr, color=color, lw=1.0, label=label(r.summary))
        a2.plot(tw, wz, color=color, lw=1.0, label=label(r.summary))
    a1.set_ylabel(f"running rms ({window_s:g} s) [m/s²]")
    a2.set_ylabel(f"running Sperling Wz ({window_s:g} s) [-]")
    for a in (a1, a2):
        a.set_xlabel("time t [s]")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(title or f"Running rms and running Sperling index, floor {position}")
    return save(fig, path, command)


def psd_panel(ax, curves: list, title: str, direction: str = "vertical") -> None:
    """Log-log PSDs ``curves`` = [(f, psd, label, color[, line style])] with Sperling's
    weighting of ``direction`` ("vertical": B_v, "lateral": B_h) on a right axis; the
    optional fifth entry (a dict of matplotlib line properties) sets a curve's style.

    The y range follows the data (``psd_limits``), the x range is ``PSD_F_RANGE``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw on.
    curves : list of tuple
        ``(f, psd, label, color[, style])``: frequencies [Hz], PSD [(m/s^2)^2/Hz], legend
        label, colour and optional dict of line properties.
    title : str
        The axes title.
    direction : {'vertical', 'lateral'}
        Which Sperling weighting is drawn.
    """
    for f, p, lab, color, *style in curves:
        ax.loglog(f[1:], p[1:], **({"lw": 0.9, "color": color, "label": lab}
                                   | (style[0] if style else {})))
    ax.set_xlim(*PSD_F_RANGE)
    lim = psd_limits([(c[0][1:], c[1][1:]) for c in curves])
    if lim:
        ax.set_ylim(*lim)
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("PSD of the floor acceleration [(m/s²)²/Hz]")
    ax.grid(alpha=0.3, which="both")
    ax2 = ax.twinx()
    ff = np.logspace(np.log10(PSD_F_RANGE[0]), np.log10(PSD_F_RANGE[1]), 300)
    bv = comfort.sperling_b(ff, direction)
    sub = "v" if direction == "vertical" else "h"
    ax2.semilogx(ff, bv, "k--", lw=1, label=f"Sperling B$_{sub}$")
    ax2.set_ylabel(f"Sperling weighting B$_{sub}$ [-]")
    ax2.set_ylim(0, 1.1 * float(np.max(bv)))
    ax.legend(fontsize=7, loc="lower left")
    ax2.legend(fontsize=7, loc="upper right")
    ax.set_title(title)


def floor_psd(runs: list, position: str, path, command: str, title: str = "",
              part: str = "acc_z") -> Path:
    """PSD of the floor acceleration of several runs, with the Sperling weighting B_v.

    Parameters
    ----------
    runs : list of RunResult
        The runs, with their series (a baseline is drawn in grey).
    position : str
        The floor position, one of ``POSITIONS``.
    path : str or Path
        The PNG file to write.
    command : str
        The command that wrote it (put in the PNG's metadata).
    title : str
        The axes title ('': a default naming the position).
    part : str
        The series prefix, e.g. ``"acc_z"`` (total) or ``"acc_z_dyn"`` (dynamic part);
        only the evaluation window is used.
    """
    fig, ax = figure(figsize=(9, 4.4))
    curves = []
    for i, r in enumerate(runs):
        mask = evaluation_mask(r.series, r.summary)
        f, p = welch_psd(r.series[f"{part}_{position}"][mask], r.summary["output_rate_hz"])
        color = "0.45" if r.summary["case"] == "baseline" else f"C{i % 10}"
        curves.append((f, p, label(r.summary), color))
    psd_panel(ax, curves, title or f"PSD of the floor acceleration ({position})")
    return save(fig, path, command)


def fda_motion(run, path, command: str) -> Path:
    """FDA relative stroke z_pi - z_c and plunger spring force at the four points.

    Parameters
    ----------
    run : RunResult
        The run, with the series ``fda_s_rel`` and ``fda_plunger_force``.
    path : str or Path
        The PNG file to write.
    command : str
        The command that wrote it (put in the PNG's metadata).
    """
    s = run.series
    t = s["t"]
    fig, (a1, a2) = figure(2, 1, figsize=(9, 5), sharex=True)
    for k in range(s["fda_s_rel"].shape[1]):
        a1.plot(t, 1e3 * s["fda_s_rel"][:, k], lw=0.5, label=FDA_LABELS[k])
        a2.plot(t, 1e-3 * s["fda_plunger_force"][:, k], lw=0.5)
    fda = run.summary.get("fda_params") or {}
    half = 1e3 * fda["stroke"] / 2 if fda.get("stroke") else None
    peak = float(np.max(np.abs(1e3 * s["fda_s_rel"]))) if s["fda_s_rel"].size else 0.0
    limit_note = "dotted: half the stroke length"
    if half is not None and peak >= 0.3 * half:
        for sgn in (1, -1):
            a1.axhline(sgn * half, color="k", ls=":", lw=0.8)
    elif half is not None:      # far off the signal's scale: say it, do not flatten it
        limit_note = f"half the stroke length +-{half:.0f} mm, off the scale"
    a1.set_ylabel("relative stroke\nz$_\\pi$ - z$_c$ [mm]")
    a2.set_ylabel("plunger spring\nforce [kN]")
    a2.set_xlabel("time t [s]")
    a2.set_xlim(t[0], t[-1])
    a1.legend(fontsize=7, ncol=4, loc="upper right")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.suptitle(f"FDA relative stroke ({limit_note}) and plunger force, "
                 f"{label(run.summary)}")
    return save(fig, path, command)


def _floor_figures(run, out_dir, command: str, axis: str, direction: str, names: tuple,
                   labels: tuple, stem: str) -> list[Path]:
    """The floor acceleration of a run along ``axis`` ("z" or "y") against time at the three
    positions, with its quasi-static part, and its PSD with Sperling's weighting.
    ``names``: the series (total, quasi-static, dynamic) as format strings of the position."""
    out_dir = Path(out_dir)
    s, sm = run.series, run.summary
    t = s["t"]
    t_eval = sm["evaluation_window_s"][0]
    fig, axes = figure(3, 1, figsize=(9, 7), sharex=True)
    for ax, p in zip(axes, POSITIONS):
        ax.plot(t, s[names[0].format(p)], lw=0.5, label=labels[0])
        ax.plot(t, s[names[1].format(p)], lw=1.2, label=labels[1])
        ax.axvspan(t[0], t_eval, color="0.9", label="not evaluated")
        ax.set_ylabel(f"{p}\nacc. {axis} [m/s²]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, ncol=3)
    axes[-1].set_xlabel("time t [s]")
    axes[-1].set_xlim(t[0], t[-1])
    fig.suptitle(f"Car-body floor {direction} acceleration, {label(sm)}, {sm['speed_kmh']:.0f} km/h")
    files = [save(fig, out_dir / f"{stem}.png", command)]
    fig, ax = figure(figsize=(8, 4.5))
    mask = evaluation_mask(s, sm)
    # front and rear of a symmetric car have nearly the same PSD: the front drawn wide
    # and light under the rear's dashed line, so that neither hides the other
    styles = {"front": {"lw": 2.2, "alpha": 0.55, "zorder": 1},
              "centre": {"lw": 0.9, "zorder": 3}, "rear": {"lw": 1.0, "ls": "--", "zorder": 2}}
    curves = [(*welch_psd(s[names[2].format(p)][mask], sm["output_rate_hz"]),
               f"{p} (dynamic part)", f"C{i}", styles.get(p, {}))
              for i, p in enumerate(POSITIONS)]
    extra = "" if direction == "vertical" else f" {direction}"
    psd_panel(ax, curves, f"PSD of the{extra} floor acceleration, with the Sperling weighting",
              direction)
    files.append(save(fig, out_dir / f"{stem}_psd.png", command))
    return files


def run_figures(run, out_dir, command: str) -> list[Path]:
    """The figures of a single run (``ngt-fullcar run``): floor acceleration and PSD (and
    for the car in 3-D the lateral ones and the wheel-rail forces).

    Parameters
    ----------
    run : RunResult
        The run, with its series.
    out_dir : str or Path
        The folder to write the PNG files into.
    command : str
        The command that wrote them (put in the PNGs' metadata).
    """
    files = _floor_figures(run, out_dir, command, "z", "vertical",
                           ("acc_z_{}", "acc_z_qs_{}", "acc_z_dyn_{}"),
                           ("absolute", "quasi-static (design geometry)"), "floor_acceleration")
    if "Y_N" in run.series:
        files += lateral_run_figures(run, out_dir, command)
    if "fda_s_rel" in run.series and "fda_plunger_force" in run.series:
        files.append(fda_motion(run, Path(out_dir) / "fda_motion.png", command))
    return files


def lateral_run_figures(run, out_dir, command: str) -> list[Path]:
    """The lateral figures of a run of the car in 3-D: the lateral floor acceleration (car-
    body frame) and its PSD with Sperling's B_h, and the wheel-rail forces (Q, Y, the
    guiding force sums against Prud'homme's limit, Y/Q against Nadal's).

    Parameters
    ----------
    run : RunResult
        The run of the car in 3-D, with its series.
    out_dir : str or Path
        The folder to write the PNG files into.
    command : str
        The command that wrote them (put in the PNGs' metadata).
    """
    out_dir = Path(out_dir)
    files = _floor_figures(run, out_dir, command, "y", "lateral",
                           ("acc_y_body_{}", "acc_y_qs_{}", "acc_y_dyn_{}"),
                           ("floor accelerometer (car-body frame)",
                            "uncompensated (design geometry)"), "floor_lateral_acceleration")
    s, sm = run.series, run.summary
    t = s["t"]
    t_eval = sm["evaluation_window_s"][0]
    fig, (a1, a2, a3) = figure(3, 1, figsize=(9, 8), sharex=True)
    Q, Y = s["Q_N"] / 1e3, s["Y_N"] / 1e3
    for i in range(0, Q.shape[1], 2):
        a1.plot(t, Q[:, i], lw=0.4, color=f"C{i // 2}", label=f"axle {i // 2 + 1} left")
        sy = Y[:, i] + Y[:, i + 1]
        a2.plot(t, sy, lw=0.4, color=f"C{i // 2}", label=f"axle {i // 2 + 1}")
        a3.plot(t, np.abs(Y[:, i]) / np.maximum(Q[:, i], 1e-3), lw=0.4, color=f"C{i // 2}")
    lim = sm["prudhomme_limit_kN"]
    for sign in (1, -1):
        a2.axhline(sign * lim, color="r", lw=1, ls="--")
    a2.text(t[0], lim, " Prud'homme 10 + P/3", color="r", fontsize=8, va="bottom")
    a3.axhline(sm["y_over_q_limit"], color="r", lw=1, ls="--")
    a3.text(t[0], sm["y_over_q_limit"], " Nadal", color="r", fontsize=8, va="bottom")
    a3.set_ylim(0, 1.5 * sm["y_over_q_limit"])
    a1.set_ylabel("Q left wheels [kN]")
    a2.set_ylabel("guiding force sum ΣY [kN]")
    a3.set_ylabel("Y/Q left wheels [-]")
    for ax in (a1, a2, a3):
        ax.axvspan(t[0], t_eval, color="0.9")
        ax.grid(alpha=0.3)
    a1.legend(fontsize=7, ncol=4, loc="upper right")
    a3.set_xlabel("time t [s]")
    a3.set_xlim(t[0], t[-1])
    fig.suptitle(f"Wheel-rail forces (unfiltered), {label(sm)}, {sm['speed_kmh']:.0f} km/h")
    files.append(save(fig, out_dir / "wheel_rail_forces.png", command))
    return files


def reduction_bars(cases: list[str], series: dict, study: list[float], path, command: str,
                   title: str, ylabel: str = "reduction of the rms floor acceleration [%]",
                   xlabel: str = "FDA design of Table 5.1 [-]") -> Path:
    """Grouped bars with confidence intervals: ``series`` = {label: (means, half-widths)}.

    Parameters
    ----------
    cases : list of str
        The groups along the x axis, e.g. the FDA designs.
    series : dict
        ``{label: (means, half-widths)}``, one value per case; a half-width of None or
        NaN draws no error bar.
    study : list of float
        Values of the study, one per case, drawn as grey bars; empty: none.
    path : str or Path
        The PNG file to write.
    command : str
        The command that wrote it (put in the PNG's metadata).
    title : str
        The axes title.
    ylabel, xlabel : str
        The axis labels.
    """
    fig, ax = figure(figsize=(8.5, 4.2))
    n = len(series) + (1 if study else 0)
    w = 0.8 / max(n, 1)
    x = np.arange(len(cases))
    for i, (lab, (m, e)) in enumerate(series.items()):
        e = [0.0 if v is None or not np.isfinite(v) else v for v in e]
        ax.bar(x + i * w, m, w, yerr=e, capsize=3, label=lab)
    if study:
        ax.bar(x + len(series) * w, study, w, color="0.6", label="study (one realization)")
    ax.set_xticks(x + w * (n - 1) / 2, [c.replace("case", "case ") for c in cases])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.axhline(0, color="k", lw=0.8)
    # the legend under the axes: inside, it covered bars
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=min(n, 3),
              frameon=False)
    ax.grid(alpha=0.3, axis="y")
    ax.set_title(title)
    return save(fig, path, command)


def comfort_along_car(runs: list, path, command: str, title: str = "") -> Path:
    """rms floor acceleration and Wz against the position along the car, one line a run.

    Uses each run's summary ``carbody`` entry (``floor_x_m``, ``rms_acc_z_along_m_s2``,
    ``wz_along``): the points from the rear end (x < 0) to the front end (x > 0).

    Parameters
    ----------
    runs : list of RunResult
        The runs; a run without ``floor_x_m`` in its ``carbody`` entry is left out.
    path : str or Path
        The PNG file to write.
    command : str
        The command that wrote it (put in the PNG's metadata).
    title : str
        The figure title ('': none).
    """
    fig, (a1, a2) = figure(1, 2, figsize=(11, 4.0))
    xs_all = []
    for r in runs:
        cb = r.summary.get("carbody") or {}
        if "floor_x_m" not in cb:
            continue
        x = np.asarray(cb["floor_x_m"], dtype=float)
        xs_all.append(x)
        lab = label(r.summary) + ("" if cb.get("model") != "flexible" else
                                  f", flexible {cb['free_modes_hz'][0]:.1f} Hz")
        a1.plot(x, cb["rms_acc_z_along_m_s2"], marker="o", ms=3, label=lab)
        a2.plot(x, cb["wz_along"], marker="o", ms=3, label=lab)
    for ax, yl in ((a1, "rms vertical floor acceleration [m/s²]"), (a2, "Sperling Wz [-]")):
        ax.set_xlabel("position along the car from its centre, front > 0 [m]")
        ax.set_ylabel(yl)
        ax.grid(alpha=0.3)
        if xs_all:
            lo, hi = min(float(x.min()) for x in xs_all), max(float(x.max()) for x in xs_all)
            ax.set_xlim(lo - 0.5, hi + 0.5)
    a1.set_ylim(bottom=0)
    a1.legend(fontsize=7)
    if title:
        fig.suptitle(title)
    return save(fig, path, command)

"""Plots and the self-contained HTML comfort report, from stored runs."""

from __future__ import annotations

import html
import io
from pathlib import Path

import numpy as np

from .io import atomic_write_bytes, atomic_write_text

POSITIONS = ("front", "centre", "rear")


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    _plt().close(fig)
    atomic_write_bytes(path, buf.getvalue())


def welch_psd(x: np.ndarray, fs: float, seg_s: float = 10.0):
    """One-sided Welch PSD [(m/s^2)^2/Hz] with Hann windows of ``seg_s`` seconds."""
    from scipy.signal import welch
    nper = int(min(len(x), max(256, seg_s * fs)))
    return welch(x, fs=fs, nperseg=nper)


def plot_run(result, out_dir: Path) -> list[Path]:
    """Floor-acceleration time history and PSD (with B_v overlaid) of one run."""
    from . import comfort
    from .simulate import evaluation_mask
    plt = _plt()
    s, sm = result.series, result.summary
    out_dir = Path(out_dir)
    t = s["t"]
    mask = evaluation_mask(t, sm["duration_s"], sm["params"]["run"]["eval_fraction"])
    files = []

    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for ax, p in zip(axes, POSITIONS):
        ax.plot(t, s[f"acc_z_{p}"], lw=0.5, label="absolute")
        ax.plot(t, s[f"acc_z_qs_{p}"], lw=1.2, label="quasi-static (design geometry)")
        ax.axvspan(t[0], t[mask][0], color="0.9", label="not evaluated")
        ax.set_ylabel(f"{p}\nacc. z [m/s$^2$]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, ncol=3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"Car-body floor vertical acceleration, {sm['case']} ({sm['fda']}), "
                 f"{sm['speed_kmh']:.0f} km/h")
    files.append(out_dir / "floor_acceleration.png")
    _save(fig, files[-1])

    fs = sm["output_rate_hz"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for p in POSITIONS:
        f, pxx = welch_psd(s[f"acc_z_dyn_{p}"][mask], fs)
        ax.loglog(f[1:], pxx[1:], lw=0.8, label=f"{p} (dynamic part)")
    ax.set_xlim(0.1, 100)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD [(m/s$^2$)$^2$/Hz]")
    ax.grid(alpha=0.3, which="both")
    ax2 = ax.twinx()
    ff = np.logspace(-1, 2, 300)
    ax2.semilogx(ff, comfort.sperling_b(ff, "vertical"), "k--", lw=1, label="B$_v$")
    ax2.set_ylabel("Sperling weighting B$_v$ [-]")
    ax.legend(loc="lower left", fontsize=8)
    ax2.legend(loc="upper right", fontsize=8)
    ax.set_title("PSD of the floor acceleration, with the Sperling weighting")
    files.append(out_dir / "floor_acceleration_psd.png")
    _save(fig, files[-1])
    return files


def _img(path: Path, rel_to: Path) -> str:
    return f'<img src="{html.escape(str(path.relative_to(rel_to)))}" style="max-width:100%">'


def _table(rows: list[list], header: list[str]) -> str:
    h = "".join(f"<th>{html.escape(str(c))}</th>" for c in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>"
                   for r in rows)
    return f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>"


CSS = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4}
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;
text-align:right}th{background:#eee}h2{border-bottom:1px solid #ccc}code{background:#f4f4f4}"""


def write_html(path: Path, title: str, sections: list[str]) -> None:
    """A self-contained page (PNG files beside it, linked relatively)."""
    doc = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}"
           f"</title><style>{CSS}</style></head><body><h1>{html.escape(title)}</h1>"
           + "\n".join(sections) + "</body></html>\n")
    atomic_write_text(path, doc)


# ---------------------------------------------------------------------------
# the Table 5.2 comfort report
# ---------------------------------------------------------------------------

MODEL_DESCRIPTION = """<p>Exudyn multibody model of the NGT leading car: the car body and two
bogie frames as rigid bodies free in bounce, pitch and roll; four wheelsets free in bounce and
roll (longitudinal, lateral and yaw motion held by coordinate constraints). Primary suspension
per wheel, secondary suspension at four points, one linearized Hertzian contact spring per wheel,
and under each wheelset a moving track model B (sleeper with rails in bounce and roll, two
ballast masses, sleeper and ballast supports). The rail heights of Test Track 3 (design geometry
plus ERRI B176 irregularities) enter as displacements in the contact springs, each wheel with its
own delay. The FDA (fluid inertance in the mass matrix, quadratic pressure-loss damping, plunger
spring to the bogie frame) acts in parallel with each secondary suspension, as native Exudyn
element or as FMU. Implicit generalized-alpha at a fixed step.</p>"""


def _series_fig_case(run, base, out: Path, stem: str) -> list[str]:
    """The per-case figures; returns their file names."""
    from . import comfort
    from .simulate import TABLE_POSITION, evaluation_mask
    plt = _plt()
    s, sm = run.series, run.summary
    t = s["t"]
    fs = sm["output_rate_hz"]
    mask = evaluation_mask(t, sm["duration_s"], sm["params"]["run"]["eval_fraction"])
    p = TABLE_POSITION
    names = []
    label = f"{sm['case']} ({sm['fda']})"

    fig, ax = plt.subplots(figsize=(9, 3.6))
    if base is not None and base is not run:
        ax.plot(base.series["t"], base.series[f"acc_z_{p}"], lw=0.5, color="0.55", label="baseline")
    ax.plot(t, s[f"acc_z_{p}"], lw=0.5, color="C0", label=label)
    ax.plot(t, s[f"acc_z_qs_{p}"], lw=1.0, color="C3", label="quasi-static part")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"floor acc. z, {p} [m/s$^2$]")
    ax.set_title(f"Car-body vertical acceleration (cf. Fig. 5.12), {label}")
    ax.legend(fontsize=8, loc="upper right", ncol=3)
    ax.grid(alpha=0.3)
    names.append(f"{stem}_acc.png")
    _save(fig, out / names[-1])

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.4))
    for r, col, lab in ((base, "0.55", "baseline"), (run, "C0", label)):
        if r is None or (r is base and base is run):
            continue
        x = r.series[f"acc_z_{p}"]
        tr, rr = comfort.running_rms(x, fs, 5.0)
        a1.plot(tr, rr, color=col, label=lab)
        tw, wz = comfort.running_wz(x, fs, 5.0)
        a2.plot(tw, wz, color=col, label=lab)
    a1.set_xlabel("time [s]"); a1.set_ylabel("running rms (5 s) [m/s$^2$]")
    a2.set_xlabel("time [s]"); a2.set_ylabel("running Wz (5 s) [-]")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8)
    fig.suptitle(f"Running rms and running Sperling index, {p}")
    names.append(f"{stem}_running.png")
    _save(fig, out / names[-1])

    fig, ax = plt.subplots(figsize=(8, 4))
    for r, col, lab in ((base, "0.55", "baseline"), (run, "C0", label)):
        if r is None or (r is base and base is run):
            continue
        f, pxx = welch_psd(r.series[f"acc_z_{p}"][mask], fs)
        ax.loglog(f[1:], pxx[1:], color=col, lw=0.8, label=lab)
    ax.set_xlim(0.1, 100)
    ax.set_xlabel("frequency [Hz]"); ax.set_ylabel("PSD [(m/s$^2$)$^2$/Hz]")
    ax.grid(alpha=0.3, which="both")
    ax2 = ax.twinx()
    ff = np.logspace(-1, 2, 300)
    ax2.semilogx(ff, comfort.sperling_b(ff, "vertical"), "k--", lw=1, label="B$_v$")
    ax2.set_ylabel("B$_v$ [-]")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, loc="lower left")
    ax2.legend(fontsize=8, loc="upper right")
    ax.set_title(f"PSD of the floor acceleration ({p}) with the Sperling weighting")
    names.append(f"{stem}_psd.png")
    _save(fig, out / names[-1])

    if "fda_s_rel" in s:
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
        labels = ("front left", "front right", "rear left", "rear right")
        for k in range(s["fda_s_rel"].shape[1]):
            a1.plot(t, 1e3 * s["fda_s_rel"][:, k], lw=0.5, label=labels[k])
            a2.plot(t, 1e-3 * s["fda_plunger_force"][:, k], lw=0.5)
        a1.set_ylabel("relative stroke\nz$_\\pi$ - z$_c$ [mm]")
        a2.set_ylabel("plunger spring\nforce [kN]")
        a2.set_xlabel("time [s]")
        a1.legend(fontsize=7, ncol=4)
        for a in (a1, a2):
            a.grid(alpha=0.3)
        fig.suptitle(f"FDA relative stroke and plunger force, {label}")
        names.append(f"{stem}_fda.png")
        _save(fig, out / names[-1])
    return names


def _reduction_chart(analysis: dict, out: Path) -> str:
    from .studies.table52 import STUDY
    plt = _plt()
    cases = ["case1", "case2", "case3", "case4", "case5"]
    modes = sorted({k.split("/")[1] for k in analysis["stats"] if not k.startswith("baseline")})
    fig, ax = plt.subplots(figsize=(8, 4))
    w = 0.8 / max(1, len(modes) + 1)
    x = np.arange(len(cases))
    for i, mode in enumerate(modes):
        st = [analysis["stats"].get(f"{c}/{mode}", {}) for c in cases]
        m = [s.get("reduction_mean_pct", np.nan) for s in st]
        e = [s.get("reduction_ci95_pct", np.nan) for s in st]
        e = [0 if not np.isfinite(v) else v for v in e]
        n = min(s.get("n_seeds", 0) for s in st)
        lab = f"ours, {mode} (seed 1)" if n < 2 else f"ours, {mode} ({n} seeds: mean, 95 % CI)"
        ax.bar(x + i * w, m, w, yerr=e, capsize=3, label=lab)
    ax.bar(x + len(modes) * w, [STUDY[c][2] for c in cases], w, color="0.6", label="study (1 realization)")
    ax.set_xticks(x + w * len(modes) / 2, [c.replace("case", "case ") for c in cases])
    ax.set_ylabel("reduction of rms car-body acc. z [%]")
    ax.axhline(0, color="k", lw=0.8)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    ax.set_title("Reduction of the rms car-body acceleration against the baseline")
    _save(fig, out / "reductions.png")
    return "reductions.png"


def _wheel_table(run) -> str:
    wf = run.series["wheel_force"]
    from .simulate import evaluation_mask
    sm = run.summary
    mask = evaluation_mask(run.series["t"], sm["duration_s"], sm["params"]["run"]["eval_fraction"])
    wf = wf[mask]
    names = [f"ws{i + 1} {s}" for i in range(4) for s in ("left", "right")]
    rows = [[n, f"{wf[:, k].mean() / 1e3:.1f}", f"{wf[:, k].min() / 1e3:.1f}",
             f"{wf[:, k].max() / 1e3:.1f}", f"{wf[:, k].std() / 1e3:.2f}"] for k, n in enumerate(names)]
    return _table(rows, ["wheel", "mean [kN]", "min [kN]", "max [kN]", "std [kN]"])


def write_report(out: str | Path, runs: list, analysis: dict, meta: dict) -> Path:
    """Write ``out/index.html`` and its PNGs from the table seed's runs."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    runs = [r for r in runs if r is not None and r.series]
    base = next((r for r in runs if r.summary["case"] == "baseline"), None)
    sections = []
    # summary
    chart = _reduction_chart(analysis, out)
    rows = []
    for r in analysis["rows"]:
        st = analysis["stats"].get(f"{r['case']}/{r['fda']}", {})
        ci = st.get("reduction_ci95_pct")
        rows.append([r["case"], r["fda"], f"{r['rms_acc_z_m_s2']:.4f}", f"{r['study_rms_acc_z_m_s2']:.4f}",
                     f"{r['wz']:.2f}", f"{r['study_wz']:.2f}",
                     "-" if r["reduction_pct"] is None else f"{r['reduction_pct']:.2f}",
                     "-" if r["study_reduction_pct"] is None else f"{r['study_reduction_pct']:.2f}",
                     "-" if st.get("reduction_mean_pct") is None else
                     f"{st['reduction_mean_pct']:.2f} +- {ci:.2f}" if ci is not None and np.isfinite(ci)
                     else f"{st.get('reduction_mean_pct', float('nan')):.2f}"])
    sections.append("<h2>Summary</h2>" + _table(rows, [
        "case", "FDA", "rms acc z [m/s²]", "study", "Wz", "study", "reduction [%]", "study",
        f"mean reduction over {len(analysis['seeds'])} seeds, 95 % CI [%]"])
        + f'<img src="{chart}" style="max-width:100%">')
    # per case
    for r in runs:
        sm = r.summary
        stem = f"{sm['case']}_{sm['fda']}"
        figs = _series_fig_case(r, base, out, stem)
        sections.append(f"<h2>{sm['case']} ({sm['fda']})</h2>"
                        f"<p>rms acc z centre {sm['rms_acc_z_m_s2']['centre']:.4f} m/s², "
                        f"dynamic {sm['rms_acc_z_dyn_m_s2']['centre']:.4f} m/s², Wz "
                        f"{sm['wz']['centre']:.2f}; wall time {sm['wall_time_s']:.1f} s</p>"
                        + "".join(f'<img src="{f}" style="max-width:100%">' for f in figs)
                        + "<h3>Wheel-rail forces (evaluation window)</h3>" + _wheel_table(r))
    # settings
    p = meta["params"]
    prow = [[f"{sec}.{k}", v] for sec, d in p.items() for k, v in d.items()]
    from .fda import PRESETS
    frows = [[c] + [f"{PRESETS[c].to_dict()[k]}" for k in ("alpha", "R", "stroke", "beta", "k_pi")]
             + [f"{PRESETS[c].m_F:.4f}", f"{PRESETS[c].tuning_frequency:.2f}"]
             for c in ("case1", "case2", "case3", "case4", "case5")]
    sections.append("<h2>Model</h2>" + MODEL_DESCRIPTION
                    + "<h2>FDA designs (Table 5.1)</h2>"
                    + _table(frows, ["case", "alpha", "R [m]", "S [m]", "beta", "k_pi [N/m]",
                                     "m_F [kg]", "tuning frequency [Hz]"])
                    + "<h2>Parameters and run settings</h2>" + _table(prow, ["parameter", "value"])
                    + "<h2>Software</h2>" + _table([[k, v] for k, v in meta["software"].items()],
                                                    ["package", "version"]))
    write_html(out / "index.html", "NGT full car with FDA: comfort report (Table 5.2)", sections)
    return out / "index.html"

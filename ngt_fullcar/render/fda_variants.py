"""The FDA-variants study: markdown, JSON, a figure and an HTML page from its result.

The tables are built once (``tables``) and written both as markdown
(``fda_variants.md``) and through the report layer (``fda_variants/index.html``).
"""

from __future__ import annotations

from pathlib import Path

from ..studies.fda_variants import headline
from . import fmt
from . import markdown as md_
from . import plots, report
from .html import bullets, figure, section, table, text, write_page


def _configurations(v: dict) -> list[tuple[str, dict]]:
    confs = [("passive", v["passive"]), ("orifice", v["orifice"])]
    return confs + [(f"active, {c}", e) for c, e in v["active"]["controllers"].items()]


def tables(result) -> dict[str, tuple[list[str], list[list[str]]]]:
    """The study's tables as ``name -> (header, rows)`` (cells formatted)."""
    meta, v = result.meta, result["variants"]
    bands = meta["bands"]
    out = {}
    out["reductions"] = (
        ["configuration"] + [f"{b} m" for b in bands] + ["FMU vs native, max rms diff [-]"],
        [[name] + [fmt.pm(e["bands"][b]["reduction_mean_pct"], e["bands"][b]["reduction_ci95_pct"])
                   for b in bands] + [fmt.num(e["fmu_vs_native_max_rms_diff"], 2)]
         for name, e in _configurations(v)])
    if result.data.get("flexible"):
        fl = result["flexible"]
        out["flexible"] = (["configuration", "reduction [%]"],
                           [[n, fmt.pm(e["reduction_mean_pct"], e["reduction_ci95_pct"])]
                            for n, e in fl["configurations"].items()])
    rows = []
    for c, e in v["active"]["controllers"].items():
        for b in bands:
            st = e["bands"][b]
            a, p = st.get("alpha", {}), st.get("actuator_power_W", {})
            rows.append([c, b, fmt.num(a.get("mean"), 4), fmt.num(a.get("min"), 4),
                         fmt.num(a.get("max"), 4), fmt.fixed(100 * a.get("share_at_min", 0), 1),
                         fmt.fixed(100 * a.get("share_at_max", 0), 1),
                         fmt.num(p.get("mean_abs_per_fda"), 3), fmt.num(p.get("mean_net_per_fda"), 3),
                         fmt.num(p.get("peak_abs"), 3)])
    out["controllers"] = (["controller", "band [m]", "alpha mean", "alpha min", "alpha max",
                           "time at alpha_min [%]", "time at alpha_max [%]", "mean abs power [W]",
                           "mean net power [W]", "peak power [W]"], rows)
    d = result["design"]
    out["orifice"] = (
        ["d_o / d", "K_o [-]", "C_q [N s^2/m^2]"] + [f"{b} m [%]" for b in bands] + ["mean [%]"],
        [[fmt.num(r["orifice_factor"], 3) if r["orifice_factor"] else "none",
          fmt.num(r["K_o"], 3), fmt.num(r["C_q_Ns2_m2"], 4)]
         + [fmt.fixed(r["bands"][b]["reduction_pct"]) for b in bands]
         + [fmt.fixed(r["mean_reduction_pct"])] for r in d["sweep"]])
    return out


def _texts(result) -> dict[str, str]:
    meta = result.meta
    base, d = result["baseline"], result["design"]
    t = {"intro": f"{meta['duration_s']:g} s runs, seeds {meta['seeds']}, {meta['position']} floor "
                  "point; reduction of the rms car-body vertical acceleration against the "
                  "conventional car on the same seeds, mean with its 95 % Student-t interval. "
                  "Equations and controllers: docs/model/fda_variants.md.",
         "baseline": "Baseline (conventional car): " + "; ".join(
             f"{b} m: rms {base[b]['rms_mean_m_s2']:.4f} m/s^2, Wz {base[b]['wz_mean']:.2f}"
             for b in meta["bands"]) + ".",
         "controllers": "alpha statistics (mean over seeds) and the actuator power per FDA.",
         "orifice": f"Best orifice: d_o = {fmt.num(d['best_orifice_d_m'] * 1e3, 3)} mm "
                    f"({d['best_orifice_factor']:g} x the channel diameter). Adaptive law: x0 = "
                    f"{fmt.num(d['adaptive_x0_m'] * 1e3, 3)} mm ({d['x0_rule']})."}
    if result.data.get("flexible"):
        fl = result["flexible"]
        t["flexible"] = (f"With the flexible car body (first bending {fl['bending_hz']:g} Hz, 2 % "
                         f"damping), band {fl['band'].split('/')[0]} m:")
    return t


def html_page(result, out: str | Path, figure_path: Path, tabs: dict, txt: dict) -> Path:
    """``out/fda_variants/index.html``: the markdown's tables (``tables``) and texts
    (``_texts``) and its figure, through the report layer.

    Parameters
    ----------
    result : Result
        An ``fda_variants`` result.
    out : str or Path
        The folder of ``fda_variants.md``; the page goes to ``out/fda_variants/``.
    figure_path : Path
        The written figure of the reductions by band (linked by its file name).
    tabs : dict
        The tables of ``tables``: name -> (header, rows).
    txt : dict
        The texts of ``_texts``: name -> paragraph.
    """
    meta = result.meta
    secs = [section("summary", "What each variant buys",
                    [text(txt["intro"]), bullets(headline(result)), text(txt["baseline"])]),
            section("reductions", "Reductions by band",
                    [table(*tabs["reductions"], "Reduction of the centre floor rms [%]"),
                     figure(figure_path, "Reduction by wavelength band, 95 % intervals")])]
    if "flexible" in tabs:
        secs.append(section("flexible", "On the flexible car body",
                            [text(txt["flexible"]), table(*tabs["flexible"])]))
    secs += [section("controllers", "The controlled cross-section",
                     [text(txt["controllers"]), table(*tabs["controllers"])]),
             section("orifice", "The orifice sweep (quasi-linear)",
                     [text(txt["orifice"]), table(*tabs["orifice"])])]
    if isinstance(meta.get("params"), dict) and isinstance(meta.get("software"), dict):
        secs.append(report.model_section(meta["params"], meta["software"]))
    title = f"FDA variants on the full car ({meta['case']} geometry, {meta['speed_kmh']:g} km/h)"
    return write_page(Path(out) / "fda_variants" / "index.html", title, meta["command"], secs)


def write(result, out: str | Path) -> list[Path]:
    """Write ``fda_variants.md``, ``.json``, ``fda_variants/reductions.png`` and ``index.html``."""
    out = Path(out)
    meta, v = result.meta, result["variants"]
    bands = meta["bands"]
    cmd = meta["command"]
    tabs, txt = tables(result), _texts(result)
    L = [f"# FDA variants on the full car ({meta['case']} geometry, {meta['speed_kmh']:g} km/h)", "",
         md_.written_by(cmd) + " " + txt["intro"] + " The same as a web page: "
         "[fda_variants/index.html](fda_variants/index.html).", "",
         "## What each variant buys", ""]
    L += [f"* {line}" for line in headline(result)]
    L += ["", "## Reductions by band [%]", ""] + md_.table(*tabs["reductions"])
    if "flexible" in tabs:
        L += ["", txt["flexible"], ""] + md_.table(*tabs["flexible"])
    L += ["", txt["baseline"], ""]
    L += ["## The controlled cross-section", "", txt["controllers"], ""]
    L += md_.table(*tabs["controllers"])
    L += ["", "## The orifice sweep (frequency domain, quasi-linear)", "", txt["orifice"], ""]
    L += md_.table(*tabs["orifice"])
    series = {name: ([e["bands"][b]["reduction_mean_pct"] for b in bands],
                     [e["bands"][b]["reduction_ci95_pct"] for b in bands])
              for name, e in _configurations(v)}
    fig = plots.reduction_bars(bands, series, [], out / "fda_variants" / "reductions.png", cmd,
                               "FDA variants: reduction by wavelength band",
                               xlabel="wavelength band [m]")
    L += ["", "![reductions by band](fda_variants/reductions.png)", ""]
    page = html_page(result, out, fig, tabs, txt)
    return [fig, page, result.save(out / "fda_variants.json"), md_.write(out / "fda_variants.md", L)]

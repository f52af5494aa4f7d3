"""The rendering layer (:mod:`ngt_fullcar.render`): numbers as an engineer writes them, plots
that carry data, and the comfort report as a reader sees it in a real browser."""

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from ngt_fullcar.parameters import ModelParams
from ngt_fullcar.render import fmt, html, plots
from ngt_fullcar.render import table52 as render_t52
from ngt_fullcar.runner import Runner
from ngt_fullcar.render import fda_variants as render_var
from ngt_fullcar.studies import table52
from ngt_fullcar.studies.base import Result

from helpers import assert_page_works, browse

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.parametrize("value, text", [
    (2334.8000000000006, "2335"), (5352.079999999999, "5352"), (0.28234, "0.2823"),
    (1.51e9, "1.510e+09"), (4.2e-5, "4.200e-05"), (0.0, "0"), (12, "12"), (None, "-"),
    (float("nan"), "-"),
])
def test_numbers_have_sensible_significant_digits(value, text):
    assert fmt.num(value) == text


def test_parameters_show_units_and_speed_in_kmh():
    assert fmt.param_value("speed", 440 / 3.6) == "440.0"
    assert fmt.unit("speed") == "km/h" and fmt.unit("i_bogie_roll") == "kg m²"
    assert fmt.unit("k_secondary") == "N/m" and fmt.unit("c_primary") == "N s/m"
    assert fmt.unit("m_carbody") == "kg" and fmt.unit("lambda_max") == "m"
    assert fmt.param_value("i_bogie_roll", 2334.8000000000006) == "2334.8"
    assert fmt.param_value("step", 0.00125) == "0.00125"
    assert fmt.pm(4.921, 0.3312) == "4.92 ± 0.33"


def test_psd_axis_follows_the_data():
    f = np.linspace(0.05, 200, 4000)
    p = 1e-2 / (1 + f ** 4)
    lo, hi = plots.psd_limits([(f, p)])
    assert hi == pytest.approx(1e-2, rel=1e-9)       # the decade above the highest value
    assert lo == pytest.approx(1e-2 / 10 ** plots.PSD_DECADES, rel=1e-9)


def test_html_is_escaped():
    page = html.render_page("a <b> & c", "cmd", [html.section("s", "S <x>", [html.text("1 < 2")])])
    assert "a &lt;b&gt; &amp; c" in page and "1 &lt; 2" in page and "<x>" not in page


# --------------------------------------------------------------------------
# a tiny study, rendered: every figure carries data; the page in a browser
# --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def tiny_report(tmp_path_factory):
    """Table 5.2 with 2 seeds of 6 s, native and FMU; every figure's lines recorded."""
    tmp = tmp_path_factory.mktemp("report")
    cfg = table52.Table52Config(params=ModelParams.from_dict({"run": {"duration": 6.0}}), seeds=2)
    runner = Runner(tmp / "cache", jobs=2, progress=False)
    res = table52.compute(cfg, runner)
    figures, legends_over_bars = {}, {}
    orig = plots.save

    def recording_save(fig, path, command=""):
        fig.canvas.draw()      # the legends' and bars' places on the canvas
        for ax in fig.axes:
            leg = ax.get_legend()
            if leg is not None and ax.patches:
                # bars overlapped, and whether the legend lies inside the axes at all
                box = leg.get_window_extent()
                legends_over_bars[Path(path).name] = (
                    sum(box.overlaps(b.get_window_extent()) for b in ax.patches),
                    box.overlaps(ax.get_window_extent()))
        figures[Path(path).name] = [(ax.get_title(), ax.get_xlabel(), ax.get_ylabel(),
                                     [ln.get_xydata() for ln in ax.get_lines()],
                                     [p.get_height() for p in ax.patches],
                                     any(o is not ax and ax.get_shared_x_axes().joined(ax, o)
                                         for o in fig.axes))
                                    for ax in fig.axes]
        return orig(fig, path, command)
    plots.save = recording_save
    try:
        render_t52.write(res, tmp / "out", lambda k: runner.cache.load(k, True))
    finally:
        plots.save = orig
    figures["legends over bars"] = legends_over_bars
    return tmp / "out" / "report", figures, res


@pytest.mark.slow
def test_every_figure_of_the_report_carries_data(tiny_report):
    out, figures, res = tiny_report
    figures = dict(figures)
    # no legend lies over a bar (the reduction chart's legend once covered case 2)
    over = figures.pop("legends over bars")
    assert all(n == 0 for n, _ in over.values()), over
    # the reduction chart's legend once covered the case 2 bars: it now stands below the
    # axes, where no bar can be, whatever the numbers
    assert over["reductions.png"] == (0, False)
    pngs = {p.name for p in out.glob("*.png")}
    assert pngs == set(figures)
    # one section per run with the same figures: the baseline's too
    for stem in ("baseline", "case1-native", "case5-fmu"):
        for kind in ("acc", "running", "psd"):
            assert f"{stem}_{kind}.png" in pngs, f"{stem}_{kind}"
    for name, axes in figures.items():
        assert axes, name
        for title, xlabel, ylabel, lines, bars, shared in axes:
            if xlabel or lines:   # a data axis (twin axes carry B_v, also a line)
                assert lines or bars, f"{name}: an axis without data ({title})"
                for xy in lines:
                    assert len(xy) >= 2 and np.all(np.isfinite(xy)), f"{name}: empty line"
                assert "[" in ylabel, f"{name}: the y label needs a unit ({ylabel!r})"
                assert "[" in xlabel or shared, f"{name}: the x label needs a unit ({xlabel!r})"


@pytest.mark.slow
def test_report_reads_like_an_engineer_wrote_it(tiny_report):
    out, _, res = tiny_report
    page = (out / "index.html").read_text()
    # navigation: every run and the comparison are linked from the contents
    for anchor in ("summary", "comparison", "cases", "model", "baseline", "case3-native", "case5-fmu"):
        assert f'href="#{anchor}"' in page and f'id="{anchor}"' in page, anchor
    # numbers: the speed in km/h, no long float tails
    assert "122.22222" not in page and "2334.8000000000006" not in page
    assert re.search(r"<td[^>]*>speed</td><td[^>]*>440.0</td><td[^>]*>km/h</td>", page)
    assert not re.search(r"\d\.\d{7,}", page), "a number with too many digits"
    # the seed column says when a row has fewer seeds than its header (the FMU: one)
    fmu_row = re.search(r"<tr><td[^>]*>case2</td><td[^>]*>fmu</td>.*?</tr>", page, re.S).group(0)
    assert fmu_row.count("(1 seed)") == 1 and "(2 seeds)" not in page
    native_row = re.search(r"<tr><td[^>]*>case2</td><td[^>]*>native</td>.*?</tr>", page, re.S)
    assert "seed)" not in native_row.group(0)
    # every table scrolls sideways within the page when it is wider than it
    assert page.count("<table>") == page.count('<div class="scroll"><table>') > 3


@pytest.mark.slow
@pytest.mark.browser
def test_report_in_a_real_browser(tiny_report):
    """Headless Chromium (Debian's, driven by Playwright): images load, links resolve, no errors."""
    assert CHROMIUM, "chromium is not installed (.ci/run installs it with apt-get)"
    out, _, _ = tiny_report
    # two clicks to a case's figures: contents link, then the figure is on screen
    info = browse(out / "index.html", click="nav a[href='#case4-native']",
                  shot=out / "screenshot.png")
    assert_page_works(info)
    assert 0 <= info["clicked_top"] < 1000, "the case's first figure is not on screen after the click"


@pytest.fixture(scope="module")
def variants_page(tmp_path_factory):
    """The variants page rendered from the committed study result (nothing is simulated)."""
    src = Path(__file__).resolve().parents[1] / "results" / "fda_variants.json"
    res = Result.load(src, "fda_variants")
    out = tmp_path_factory.mktemp("variants")
    render_var.write(res, out)
    return out, res


def test_variants_page_carries_the_study_numbers(variants_page):
    out, res = variants_page
    page = (out / "fda_variants" / "index.html").read_text()
    for anchor in ("summary", "reductions", "flexible", "controllers", "orifice", "model"):
        assert f'href="#{anchor}"' in page and f'id="{anchor}"' in page, anchor
    # every reduction of the JSON appears, formatted as mean +- CI (the markdown's cells)
    for name in ("passive", "orifice"):
        for band, b in res["variants"][name]["bands"].items():
            cell = fmt.pm(b["reduction_mean_pct"], b["reduction_ci95_pct"])
            assert f">{cell}<" in page, (name, band, cell)
    assert '<img src="reductions.png"' in page
    assert not re.search(r"\d\.\d{7,}", page), "a number with too many digits"


@pytest.mark.slow
@pytest.mark.browser
def test_variants_page_in_a_real_browser(variants_page):
    out, _ = variants_page
    assert_page_works(browse(out / "fda_variants" / "index.html"))

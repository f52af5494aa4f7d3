"""Small helpers the tests share (imported as ``helpers``; pytest puts tests/ on sys.path)."""

from __future__ import annotations

import numpy as np

from ngt_fullcar.parameters import ModelParams
from ngt_fullcar.simulate import RunResult, run
from ngt_fullcar.spec import RunSpec


def run_case(case="baseline", mode: str = "native", params: ModelParams | None = None,
             keep_series: bool = True, **kw) -> RunResult:
    """One full-car run of a Table 5.2 case (the test shorthand for RunSpec.for_case)."""
    return run(RunSpec.for_case(case, mode, params, fmu=kw.pop("fmu", None)),
               keep_series=keep_series, **kw)


def nrms(x, y) -> float:
    """||x - y|| / ||x||."""
    x, y = np.asarray(x), np.asarray(y)
    return float(np.sqrt(np.mean((x - y) ** 2) / np.mean(x ** 2)))


def browse(index, click: str | None = None, shot=None) -> dict:
    """Open a self-contained HTML page in headless Chromium (Debian's, driven by Playwright).

    Returns the images (src, complete, naturalWidth), the internal links that resolve to
    no id, the console and page errors, and (with ``click``, a CSS selector of a link)
    the top of the first image of the section it points to after the click.
    """
    import shutil

    from playwright.sync_api import sync_playwright  # the test extra; only browser tests need it
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    assert chromium, "chromium is not installed (.ci/run installs it with apt-get)"
    errors, out = [], {}
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=chromium, headless=True, args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run"])
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(index.as_uri())
        page.wait_for_load_state("load")
        out["images"] = page.eval_on_selector_all(
            "img", "els => els.map(e => [e.getAttribute('src'), e.complete, e.naturalWidth])")
        anchors = page.eval_on_selector_all("a[href^='#']",
                                            "els => els.map(e => e.getAttribute('href'))")
        ids = set(page.eval_on_selector_all("[id]", "els => els.map(e => e.id)"))
        out["missing_anchors"] = [a for a in anchors if a[1:] not in ids and a != "#top"]
        out["n_anchors"] = len(anchors)
        if click:
            page.click(click)
            target = click.split("href='")[1].rstrip("']")
            out["clicked_top"] = page.eval_on_selector(
                f"{target} img", "e => e.getBoundingClientRect().top")
        if shot:
            page.screenshot(path=str(shot), full_page=False)
        browser.close()
    out["errors"] = errors
    return out


def assert_page_works(info: dict) -> None:
    """Every image loads, every internal link resolves, no console errors."""
    assert info["images"] and all(ok and w > 0 for _, ok, w in info["images"]), \
        [src for src, ok, w in info["images"] if not (ok and w > 0)]
    assert info["n_anchors"] > 0, "a page without navigation"
    assert not info["missing_anchors"], info["missing_anchors"]
    assert not info["errors"], info["errors"]


def die_once(marker: str) -> int:
    """For ``Runner.map``'s tests: kill this process the first time (``marker`` does not
    exist yet), else return 42."""
    import os
    import signal
    from pathlib import Path
    if not Path(marker).exists():
        Path(marker).write_text("died")
        os.kill(os.getpid(), signal.SIGKILL)
    return 42


def die_always(_) -> None:
    """For ``Runner.map``'s tests: kill this process."""
    import os
    import signal
    os.kill(os.getpid(), signal.SIGKILL)

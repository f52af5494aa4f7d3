"""Shared fixtures and the two test tiers.

* ``pytest -q`` runs the fast tier (the default; the mutation score is measured on it;
  ``-n auto`` spreads it over the cores with pytest-xdist).
* ``pytest -q --full`` runs everything, the slow end-to-end tests too (what CI runs).

Slow tests carry ``@pytest.mark.slow``; the fast tier *deselects* them (they are not
skips). A skip in CI fails CI unless the test is on the allow-list of
``tests/skip_allowlist.txt`` (see ``.ci/check_skips.py``).
"""

from __future__ import annotations

import pytest

from ngt_fullcar.parameters import ModelParams


def pytest_addoption(parser):
    parser.addoption("--full", action="store_true", default=False,
                     help="also run the slow tests (the tier CI runs)")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long end-to-end runs, only with --full")
    config.addinivalue_line("markers", "browser: needs Chromium (installed by .ci/run)")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--full"):
        return
    keep, drop = [], []
    for item in items:
        (drop if item.get_closest_marker("slow") else keep).append(item)
    if drop:
        config.hook.pytest_deselected(items=drop)
        items[:] = keep


@pytest.fixture
def short_params() -> ModelParams:
    """6 s on Test Track 3 (the shortest run with a 5 s comfort block in its window)."""
    return ModelParams.from_dict({"run": {"duration": 6.0}})


@pytest.fixture
def straight_params():
    """A factory: the straight layout (no design geometry), a duration and run settings."""
    def make(duration: float, **run) -> ModelParams:
        return ModelParams.from_dict({"track": {"layout": "straight"},
                                      "run": {"duration": duration, **run}})
    return make


@pytest.fixture(scope="session")
def fmu_file():
    """Our FDA FMU, built once per session when stale."""
    from ngt_fullcar import fmu_build
    return fmu_build.fmu_path()


@pytest.fixture(autouse=True)
def _signals_are_left_as_found(request):
    """A test must leave SIGINT's handler and this thread's signal mask as it found them:
    a subprocess started later inherits an ignored or blocked SIGINT, and then no Ctrl-C
    reaches it (a CI run lost one that way)."""
    import signal as _signal
    before = (_signal.getsignal(_signal.SIGINT), _signal.pthread_sigmask(_signal.SIG_BLOCK, []))
    yield
    after = (_signal.getsignal(_signal.SIGINT), _signal.pthread_sigmask(_signal.SIG_BLOCK, []))
    assert after == before, f"{request.node.nodeid} changed SIGINT: {before} -> {after}"

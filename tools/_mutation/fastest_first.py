"""pytest plugin for the mutation run: the tests of a mutant run fastest first.

mutmut runs, for each mutant, the tests that cover the mutated function with ``-x`` (stop
at the first failure), in the order of a Python set. A mutant that a 0.1 s unit test
kills may then wait for a 12 s Exudyn run first. This plugin sorts the collected tests by
the durations that mutmut measured in its stats run (``mutmut-stats.json`` in the working
directory), so a killed mutant costs about its fastest killing test. The verdict does not
change: the same tests run, and a mutant is killed if any of them fails.
"""

from __future__ import annotations

import json
from pathlib import Path


def _durations() -> dict:
    try:
        return json.loads(Path("mutmut-stats.json").read_text()).get("duration_by_test", {})
    except (OSError, ValueError):
        return {}


def pytest_collection_modifyitems(session, config, items):
    d = _durations()
    if d:
        # unknown tests last; sort is stable, so equal durations keep pytest's order
        items.sort(key=lambda it: d.get(it.nodeid, float("inf")))

"""The tools of the mutation run (tools/mutation_score.py and its pytest plugin)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path
from types import SimpleNamespace

REPO = Path(__file__).resolve().parents[1]


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def test_fastest_first_orders_a_mutants_tests_by_their_measured_durations(tmp_path, monkeypatch):
    # mutmut's stats give each test's duration; the plugin must run the fastest first and
    # tests without a duration last, keeping pytest's order among equals (stable sort)
    plugin = _load("fastest_first", REPO / "tools" / "_mutation" / "fastest_first.py")
    (tmp_path / "mutmut-stats.json").write_text(json.dumps(
        {"duration_by_test": {"t::slow": 12.1, "t::fast": 0.1, "t::mid": 2.0, "t::fast2": 0.1}}))
    monkeypatch.chdir(tmp_path)
    items = [SimpleNamespace(nodeid=n) for n in ("t::slow", "t::new", "t::fast2", "t::mid", "t::fast")]
    plugin.pytest_collection_modifyitems(None, None, items)
    assert [i.nodeid for i in items] == ["t::fast2", "t::fast", "t::mid", "t::slow", "t::new"]
    # no stats (the stats run itself): pytest's order stays
    (tmp_path / "mutmut-stats.json").unlink()
    items2 = [SimpleNamespace(nodeid=n) for n in ("b", "a")]
    plugin.pytest_collection_modifyitems(None, None, items2)
    assert [i.nodeid for i in items2] == ["b", "a"]


def test_equivalent_patterns_match_only_their_own_mutants():
    # each listed equivalence must match the mutant it explains and not the original
    # line's other mutations (a mutant that changes a value is never equivalent)
    ms = _load("mutation_score", REPO / "tools" / "mutation_score.py")
    why = ms._equivalent("al = np.asarray(alpha, dtype=float)", "al = np.asarray(alpha, dtype=None)")
    assert why is not None and "dtype" in why
    assert ms._equivalent("a1 = np.clip(a0 + h * rate, fda.alpha_min, fda.alpha_max)",
                          "a1 = np.clip(a0 + h * rate, None, fda.alpha_max)") is None
    assert ms._function("ngt_fullcar.fda.xǁFDAParamsǁM_f_of__mutmut_3") == "ngt_fullcar.fda.FDAParams.M_f_of"
    assert ms._function("ngt_fullcar.fda.x_controller_step__mutmut_28") == "ngt_fullcar.fda.controller_step"


def test_added_tests_are_found_and_changed_ones_refuse_the_recheck(tmp_path):
    # the recheck keeps mutmut's earlier verdicts, which is sound only if the test files
    # gained tests and nothing else changed; anything else must be refused with a reason
    ms = _load("mutation_score", REPO / "tools" / "mutation_score.py")
    work, repo = tmp_path / "work", tmp_path / "repo"
    old = "import math\n\nK = 2\n\n\ndef helper():\n    return K\n\n\ndef test_a():\n    assert helper() == 2\n"
    (work / "mutants" / "tests").mkdir(parents=True)
    (repo / "tests").mkdir(parents=True)
    (work / "mutants" / "tests" / "test_x.py").write_text(old)

    def added(new):
        (repo / "tests" / "test_x.py").write_text(new)
        return ms._added_tests(work, ["tests/test_x.py"], repo=repo)

    assert added(old) == {"tests/test_x.py": []}
    more = old + "\n\nimport os\n\n\ndef test_b():\n    assert math.pi > 3\n\n\ndef test_c():\n    pass\n"
    assert added(more) == {"tests/test_x.py": ["test_b", "test_c"]}
    assert "test test_a changed" in added(old.replace("== 2", "== 2.0"))
    assert "test test_a changed" in added(old.replace("def test_a", "def test_z"))
    assert "a statement other than a test changed" in added(old.replace("K = 2", "K = 3"))
    assert "K is bound again" in added(old + "\nK = 3\n")
    assert "helper is bound again" in added(old + "\n\ndef helper():\n    return 3\n")
    assert "not in the scratch copy" in ms._added_tests(work, ["tests/test_y.py"], repo=repo)


def test_render_writes_every_sets_score_into_mutation_md(tmp_path):
    # results/mutation.md opens with the scores of every set, read from each set's JSON;
    # the score is killed (with timeouts) over killed + survived + no tests, and a set
    # with untested mutants is not judged against its target
    ms = _load("mutation_score", REPO / "tools" / "mutation_score.py")

    def payload(name, mods, command):
        return {"meta": {"command": command, "set": name, "mutmut": "mutmut, version 3.10.0",
                         "tests": ["tests/test_x.py"], "n_mutants": 10, "wall_s": 120.0,
                         "stopped_by_time_box": False, "max_minutes": None, "rechecked": None},
                "modules": mods, "survivors": {}, "details": []}

    def mod(killed, timeout, survived, no_tests, not_tested):
        bad = survived + no_tests
        return {"killed": killed, "timeout": timeout, "survived": survived, "no_tests": no_tests,
                "equivalent": 1, "import_time": 0, "not_tested": not_tested,
                "complete": not_tested == 0, "score": (killed + timeout) / (killed + timeout + bad)}
    core = {k: mod(8, 1, 1, 0, 0) for k in ms.SETS["core"]["modules"]}
    model = {k: mod(6, 0, 3, 1, 0 if k != "linear" else 5) for k in ms.SETS["model"]["modules"]}
    (tmp_path / "mutation.json").write_text(json.dumps(payload("core", core, "run core")))
    (tmp_path / "mutation_model.json").write_text(json.dumps(payload("model", model, "run model")))
    written = ms._render(tmp_path, "python tools/mutation_score.py --render", ["model"])
    assert sorted(p.name for p in written) == ["mutation.md", "mutation_model.md"]
    text = (tmp_path / "mutation.md").read_text()
    # 9 of 10 = 90.0 % meets the 90 % target; 6 of 10 = 60 % does not; untested: not judged
    assert "| core | fda | 9 | 1 | 0 | 1 | 0 | 0 | 90.0 % | yes | `mutation.md` |" in text
    assert "| model | fda element | 6 | 3 | 1 | 1 | 0 | 0 | 60.0 % | no | `mutation_model.md` |" in text
    assert "| model | linear | 6 | 3 | 1 | 1 | 0 | 5 | 60.0 % | not all tested |" in text
    assert "Scores of the run `run core`" in text and "Wall time of the last run 2 min" in text
    assert "Scores of the run `run model`" in (tmp_path / "mutation_model.md").read_text()


def test_recheck_verdicts_and_the_untested_mutants_of_a_module(tmp_path):
    # a failed test (1), pytest's internal error (3) and a child ended by a signal (the
    # time limit, a crash) kill; a pass (0), an interrupted run (2) and no tests (5) do not
    ms = _load("mutation_score", REPO / "tools" / "mutation_score.py")
    assert [ms._killed(c) for c in (1, 3, -14, -11, 0, 2, 5)] == [True] * 4 + [False] * 3
    meta = tmp_path / "mutants" / "ngt_fullcar" / "model"
    meta.mkdir(parents=True)
    (meta / "fda_native.py.meta").write_text(json.dumps({"exit_code_by_key": {
        "ngt_fullcar.model.fda_native.x_a__mutmut_1": None,
        "ngt_fullcar.model.fda_native.x_a__mutmut_2": 1,
        "ngt_fullcar.model.fda_native.x_b__mutmut_1": None}}))
    (meta / "other.py.meta").write_text(json.dumps({"exit_code_by_key": {
        "ngt_fullcar.model.other.x_c__mutmut_1": None}}))
    assert ms._untested(tmp_path, "ngt_fullcar.model.fda_native.*") == [
        "ngt_fullcar.model.fda_native.x_a__mutmut_1", "ngt_fullcar.model.fda_native.x_b__mutmut_1"]

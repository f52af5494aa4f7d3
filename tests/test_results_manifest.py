"""The results manifest: steps of earlier runs keep their entry, or get one from their files."""

import json
import shutil
from pathlib import Path

from ngt_fullcar import results as res


class _Runner:
    def check(self):  # the runner's own checks are tested in test_faults.py
        pass


def _fake_step(name):
    def step(ctx):
        path = ctx.out / f"{name}.txt"
        path.write_text(name)
        return [path]
    return step


def test_manifest_lists_steps_of_earlier_runs(tmp_path, monkeypatch):
    # quarter: written earlier, no MANIFEST entry, its JSON names command and wall time;
    # design: no file at all, so it must not be listed; table52 is run now.
    (tmp_path / "quarter_car_tables.json").write_text(json.dumps(
        {"meta": {"command": "ngt-fullcar results --jobs 2", "wall_time_s": 51.6}}))
    steps = [("quarter", "q", _fake_step("quarter")), ("design", "d", _fake_step("design")),
             ("table52", "t", _fake_step("table52"))]
    monkeypatch.setattr(res, "STEPS", steps)
    monkeypatch.setattr(res, "STEP_NAMES", tuple(s[0] for s in steps))
    written = res.regenerate(tmp_path, _Runner(), only=["table52"], command="cmd now",
                             log=lambda *_: None)
    assert [p.name for p in written] == ["table52.txt"]
    manifest = json.loads((tmp_path / "MANIFEST.json").read_text())["steps"]
    assert [r["step"] for r in manifest] == ["quarter", "table52"], manifest
    assert manifest[0]["command"] == "ngt-fullcar results --jobs 2"
    assert manifest[0]["wall_s"] == 52          # rounded from the file's wall_time_s
    assert manifest[1]["command"] == "cmd now"
    md = (tmp_path / "MANIFEST.md").read_text()
    assert "| quarter | q | 52 | `ngt-fullcar results --jobs 2` |" in md, md
    # a second run of another step keeps table52's entry from MANIFEST.json
    res.regenerate(tmp_path, _Runner(), only=["design"], command="cmd later",
                   log=lambda *_: None)
    manifest = json.loads((tmp_path / "MANIFEST.json").read_text())["steps"]
    assert [(r["step"], r["command"]) for r in manifest] == [
        ("quarter", "ngt-fullcar results --jobs 2"), ("design", "cmd later"),
        ("table52", "cmd now")]


def test_entry_without_wall_time_or_command(tmp_path):
    (tmp_path / "bench.json").write_text(json.dumps({"command": "ngt-fullcar bench"}))
    assert res.entry_from_files(tmp_path, "bench", "b") == {
        "step": "bench", "files": "b", "command": "ngt-fullcar bench", "wall_s": None}
    (tmp_path / "band_sensitivity.json").write_text("{not json")
    assert res.entry_from_files(tmp_path, "band", "b") is None
    assert res.entry_from_files(tmp_path, "variants", "v") is None   # no file


RESULTS = Path(__file__).resolve().parents[1] / "results"


def test_report_rebuilds_the_variants_files_from_the_stored_result(tmp_path):
    """Rendering is a pure function of the stored result: the rebuilt markdown equals the
    committed one, and the HTML page is written beside it."""
    from ngt_fullcar.cli import main
    shutil.copy(RESULTS / "fda_variants.json", tmp_path / "fda_variants.json")
    assert main(["report", str(tmp_path / "fda_variants.json")]) == 0
    assert (tmp_path / "fda_variants.md").read_text() == (RESULTS / "fda_variants.md").read_text()
    assert (tmp_path / "fda_variants" / "index.html").stat().st_size > 5000
    assert (tmp_path / "fda_variants" / "reductions.png").stat().st_size > 5000


def test_report_rebuilds_the_optimization_files_from_the_stored_result(tmp_path):
    """The optimization's stored result, whose ``search`` table holds plain numbers, is
    rebuilt: the markdown and verified.json equal the committed ones."""
    from ngt_fullcar.cli import main
    (tmp_path / "optimization").mkdir()
    shutil.copy(RESULTS / "optimization" / "optimization.json",
                tmp_path / "optimization" / "optimization.json")
    assert main(["report", str(tmp_path / "optimization" / "optimization.json")]) == 0
    for name in ("optimization.md", "verified.json"):
        assert ((tmp_path / "optimization" / name).read_text()
                == (RESULTS / "optimization" / name).read_text()), name
    assert (tmp_path / "optimization" / "index.html").stat().st_size > 5000


def test_report_refuses_a_study_it_cannot_rebuild(tmp_path, capsys):
    from ngt_fullcar.cli import main
    (tmp_path / "q.json").write_text(json.dumps({"kind": "quarter_car_tables", "meta": {}}))
    assert main(["report", str(tmp_path / "q.json")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "must be one of table52, fda_variants, optimization" in err, err


def test_files_newer_than_the_manifest_entry_win(tmp_path, monkeypatch):
    # a run wrote quarter's files and was stopped before the manifest: the manifest still
    # names the older command, the file the newer one; the file is the record
    (tmp_path / "MANIFEST.json").write_text(json.dumps({"steps": [
        {"step": "quarter", "files": "q", "command": "cmd old", "wall_s": 100}]}))
    (tmp_path / "quarter_car_tables.json").write_text(json.dumps(
        {"meta": {"command": "cmd stopped"}}))
    steps = [("quarter", "q", _fake_step("quarter")), ("design", "d", _fake_step("design"))]
    monkeypatch.setattr(res, "STEPS", steps)
    monkeypatch.setattr(res, "STEP_NAMES", tuple(s[0] for s in steps))
    res.regenerate(tmp_path, _Runner(), only=["design"], command="cmd now", log=lambda *_: None)
    manifest = json.loads((tmp_path / "MANIFEST.json").read_text())["steps"]
    assert manifest[0] == {"step": "quarter", "files": "q", "command": "cmd stopped",
                           "wall_s": None}, manifest
    # an entry whose command agrees with its files keeps its wall time
    (tmp_path / "MANIFEST.json").write_text(json.dumps({"steps": [
        {"step": "quarter", "files": "q", "command": "cmd stopped", "wall_s": 7}]}))
    res.regenerate(tmp_path, _Runner(), only=["design"], command="cmd now", log=lambda *_: None)
    manifest = json.loads((tmp_path / "MANIFEST.json").read_text())["steps"]
    assert manifest[0]["wall_s"] == 7, manifest

"""What a new user meets: defaults that name themselves, outputs that stay out of results/."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys

import pytest
from numpy.testing import assert_allclose

from ngt_fullcar.commands import common
from ngt_fullcar.fda import preset
from ngt_fullcar.render.plots import label


def _args(**kw):
    p = argparse.ArgumentParser()
    common.add_run_options(p)
    ns = p.parse_args([])
    for k, v in kw.items():
        setattr(ns, k, v)
    return ns


def test_orifice_without_a_diameter_takes_the_channel():
    """--variant orifice alone: the orifice of the channel's own diameter, 2 R / sqrt(alpha)
    (case 5: 142 mm / 10 = 14.2 mm), not a complaint about a 0 the user did not type."""
    spec = common.spec_from_args(_args(variant="orifice"), "5", "native")
    assert_allclose(spec.params.fda.orifice_d, 2 * 0.071 / 100 ** 0.5, rtol=1e-12)
    # an [fda] alpha in the file moves the channel, and so the default orifice
    spec2 = common.spec_from_args(_args(variant="orifice"), "5", "native",
                                  toml={"fda": {"alpha": 50.0}})
    assert_allclose(spec2.params.fda.orifice_d, 2 * 0.071 / 50 ** 0.5, rtol=1e-12)
    # a given diameter wins
    spec3 = common.spec_from_args(_args(variant="orifice", orifice_d_mm=8.0), "5", "native")
    assert_allclose(spec3.params.fda.orifice_d, 8e-3, rtol=1e-12)
    assert preset("case5").variant == "passive"


@pytest.mark.parametrize("summary, text", [
    ({"case": "baseline", "fda": "none"}, "baseline"),
    ({"case": "case2", "fda": "native", "fda_params": {"variant": "passive"}}, "case2 (native)"),
    ({"case": "case5", "fda": "fmu", "fda_params": {"variant": "orifice", "orifice_d": 0.0142}},
     "case5 (fmu, orifice 14.2 mm)"),
    ({"case": "case5", "fda": "native", "fda_variant": "active", "fda_controller": "adaptive",
      "fda_params": {"variant": "active"}}, "case5 (native, active adaptive)"),
    ({"case": "case1", "fda": "native", "carbody": {"model": "flexible", "free_modes_hz": [10.0]}},
     "case1 (native, flexible car body 10 Hz)"),
    ({"case": "baseline", "fda": "native", "yaw_fda": {"max_s_rel_m": 0.01}},
     "baseline (native, yaw FDA)"),
])
def test_run_labels_name_what_sets_a_run_apart(summary, text):
    assert label(summary) == text


@pytest.mark.slow
def test_table52_quick_leaves_results_alone(tmp_path):
    """In a fresh folder, table52 --quick writes out/table52-quick/ and no results/."""
    env = {**os.environ, "NGT_CACHE_DIR": str(tmp_path / "xdg")}
    r = subprocess.run([sys.executable, "-m", "ngt_fullcar", "table52", "--quick", "--jobs", "2",
                        "--no-report", "--cache", str(tmp_path / "cache")], cwd=tmp_path,
                       capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    assert (tmp_path / "out" / "table52-quick" / "table_5_2.md").exists()
    assert not (tmp_path / "results").exists()


def test_every_numeric_default_in_the_help_is_the_codes():
    """Each run flag whose help says "(default N ...)" names the value the parameters
    really have (converted to the flag's unit): a help text that drifts from the code is
    what a user reads and believes."""
    import re

    from ngt_fullcar.parameters import ModelParams
    p = argparse.ArgumentParser()
    common.add_run_options(p)
    helps = {a.dest: a.help or "" for a in p._actions}
    base = ModelParams()
    checked = 0
    for flag, (sec, field, factor) in common.RUN_FLAGS.items():
        m = re.search(r"\(default ([-+0-9.eE]+)", helps.get(flag, ""))
        if not m:
            continue
        value = getattr(getattr(base, sec), field)
        shown = float(m.group(1)) * (factor or 1.0)
        assert_allclose(shown, value, rtol=1e-9, err_msg=f"--{flag}: help says {m.group(1)}")
        checked += 1
    assert checked >= 7      # speed, duration, seed, step, both wavelengths, conicity, ...


def test_the_lazy_command_table_matches_the_modules():
    """--help lists the commands from a table without importing them; each line is the one
    the command's own module registers, and the top-level help imports no command module."""
    from ngt_fullcar import cli
    full = cli.build_parser("*")
    sub = next(a for a in full._actions if isinstance(a, argparse._SubParsersAction))
    helps = {c.dest: c.help for c in sub._choices_actions}
    for name, _, line in cli.COMMANDS:
        assert helps[name] == line, name
    r = subprocess.run([sys.executable, "-c",
                        "import sys; from ngt_fullcar import cli; cli.main(['--help']); "
                        "print(sorted(m for m in sys.modules if m.startswith('ngt_fullcar.commands.')))"],
                       capture_output=True, text=True, timeout=60)
    assert r.stdout.strip().splitlines()[-1] == "['ngt_fullcar.commands']" or \
        r.stdout.strip().splitlines()[-1] == "[]"


def test_outputs_name_the_command_main_was_given(tmp_path, monkeypatch):
    # a scenario script calls cli.main with its own list: the files name that command,
    # not the script's sys.argv (here pytest's, made obviously wrong)
    import json
    from ngt_fullcar.cli import main
    monkeypatch.setattr("sys.argv", ["scenario.py", "--jobs", "2"])
    out = tmp_path / "c"
    assert main(["contact", "--out", str(out)]) == 0
    meta = json.loads((out / "contact.json").read_text())["meta"]
    assert meta["command"] == f"ngt-fullcar contact --out {out}"

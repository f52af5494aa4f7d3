"""The robust optimization (ngt_fullcar.studies.optimization): input checks, the fast
model's limits, the search's resume, and (full tier) the whole chain in quick mode."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ngt_fullcar.errors import ParameterError
from ngt_fullcar.fda import preset
from ngt_fullcar.studies import optimization as O

from helpers import assert_page_works, browse


def small_config(**kw) -> O.OptimizationConfig:
    base = dict(scenarios=O.make_scenarios(((3.0, 150.0),), (440.0,)), pop_size=4, n_gen=2,
                n_freq=80, n_verify=1, verify_seeds=2)
    base.update(kw)
    return O.OptimizationConfig(**base)


@pytest.mark.parametrize("bounds, needle", [
    ({"alpha": (200.0, 10.0)}, "bounds.alpha = [200, 10] is not allowed: low must be below high"),
    ({"alpha": (50.0, 50.0)}, "an inverted or empty range"),
    ({"R": (-0.01, 0.05)}, "bounds.R = [-0.01, 0.05] is not allowed: must be > 0 (non-physical)"),
    ({"alpha": (0.5, 100.0)}, "must be > 1"),
    ({"R": (0.03, 0.3)}, "cannot fit the running gear"),
    ({"zeta": (0, 1)}, "bounds.zeta is not allowed: unknown variable"),
    ({"n_per_point": (1, 3)}, "one or two FDAs per point"),
    ({"k_pi": ("a", 3)}, "must be [low, high] numbers"),
    ({"stroke": (0.001, 0.008)}, "the stroke constraint cannot hold"),
])
def test_bad_bounds_are_one_line(bounds, needle):
    b = {**O.DEFAULT_BOUNDS, **bounds}
    with pytest.raises(ParameterError) as err:
        O.OptimizationConfig(bounds=b)
    assert needle in str(err.value) and "\n" not in str(err.value), str(err.value)


def test_bad_settings_and_toml(tmp_path, capsys):
    with pytest.raises(ParameterError, match="robust = 'best' is not allowed"):
        O.OptimizationConfig(robust="best")
    with pytest.raises(ParameterError, match="plunger_force_max_N = -1"):
        O.OptimizationConfig(plunger_force_max_N=-1.0)
    f = tmp_path / "o.toml"
    f.write_text("[bounds]\nalpha = [150, 20]\n")
    from ngt_fullcar.cli import main
    assert main(["optimize", "--config", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "bounds.alpha = [150, 20] is not allowed" in err and len(err.strip().splitlines()) == 1
    f.write_text("[search]\npopulation = 3\n")
    assert main(["optimize", "--config", str(f), "--out", str(tmp_path / "o")]) == 2
    assert "unknown parameter search.'population'" in capsys.readouterr().err
    # nothing was computed: no output folder content
    assert not (tmp_path / "o" / "optimization" / "pareto.csv").exists()


def test_two_fdas_per_point_double_inertance_loss_and_spring():
    x = {"alpha": 80.0, "R": 0.06, "stroke": 0.5, "beta": 0.7, "k_pi": 1e5, "m_pi": 0.5}
    one, n1 = O.design_fda(x)
    two, n2 = O.design_fda({**x, "n_per_point": 2})
    assert (n1, n2) == (1, 2)
    assert_allclose(two.M_total, 2 * one.M_total, rtol=1e-14, err_msg="mass matrix")
    assert_allclose([two.C_q, two.k_pi], [2 * one.C_q, 2 * one.k_pi], rtol=1e-14)
    # the absorber's own frequency stays: two identical absorbers in parallel
    assert_allclose(two.tuning_frequency, one.tuning_frequency, rtol=1e-14)


def test_decoupled_fda_changes_nothing_and_ratios_are_one():
    # a plunger spring of 1 N/m and a near-massless fluid: the car is the conventional one,
    # so every objective ratio is 1 (to the fixed point's 1e-4 and the tiny fluid mass)
    cfg = small_config()
    base = O.baselines(cfg)
    x = {"alpha": 1.5, "R": 0.005, "stroke": 0.3, "beta": 0.5, "k_pi": 1.0, "m_pi": 1e-3}
    e = O.evaluate_design(x, cfg, base)
    assert_allclose(e["objectives"], 1.0, atol=1e-4, err_msg="decoupled FDA")


def test_case5_quasi_linear_reduction_matches_the_sensitivity_study():
    # the same quasi-linear model through two paths: the optimizer's scenario evaluation
    # and linear.fullcar_quasi_linear's own floor output (gaussian law, 3-150 m, 440 km/h)
    from ngt_fullcar import linear as L
    from ngt_fullcar.track import erri_psd
    cfg = small_config(n_freq=300)
    base = O.baselines(cfg)
    p = preset("case5")
    x = {"alpha": p.alpha, "R": p.R, "stroke": p.stroke, "beta": p.beta, "k_pi": p.k_pi, "m_pi": p.m_pi}
    e = O.evaluate_design(x, cfg, base)
    pv = lambda Om: erri_psd("vertical-high", Om)  # noqa: E731
    pc = lambda Om: erri_psd("crosslevel-high", Om)  # noqa: E731
    q = L.fullcar_quasi_linear(None, p, pv, pc, 440 / 3.6, 3.0, 150.0, law="gaussian", n=300)
    r0 = L.fullcar_floor_rms(L.full_car(), pv, pc, 440 / 3.6, 3.0, 150.0, 300)["floor_centre"]["total"]
    want = 100 * (1 - q["floor"]["floor_centre"]["total"] / r0)
    # fixed point at rtol 1e-4 here against 1e-6 there
    assert_allclose(e["quasi_linear"]["3-150m@440"], want, atol=0.02, err_msg="case 5 reduction")
    # the stroke constraint value is 3 sigma of z_pi - z_c
    assert_allclose(e["stroke_3sigma_m"], 3 * q["sigma_rel"], rtol=1e-3, err_msg="3 sigma stroke")


def test_spread_picks_designs_along_the_front():
    F = np.column_stack([np.linspace(1, 0, 20), np.linspace(0, 1, 20)])
    idx = O.spread(F, 5)
    assert len(idx) == 5 and len(set(idx)) == 5
    assert F[idx[0], 0] == F[:, 0].min() and F[idx[-1], 0] == F[:, 0].max()


def test_search_resumes_from_its_checkpoint(tmp_path):
    cfg = small_config(n_gen=2)
    base = O.baselines(cfg)
    ck = tmp_path / "checkpoint.pkl"
    a = O.search(cfg, base, checkpoint=ck, progress=False)
    assert ck.exists() and a["n_gen"] == 2 and a["n_evals"] == 2 * cfg.pop_size
    # the same study again: nothing left to do, not one generation more
    again = O.search(cfg, base, checkpoint=ck, progress=False)
    assert again["n_gen"] == 2 and again["n_evals"] == 2 * cfg.pop_size, again
    assert_allclose(again["F"], a["F"], rtol=0, err_msg="a finished search changed on resume")
    # a longer study picks up where the first stopped: one more generation only
    cfg3 = small_config(n_gen=3)
    b = O.search(cfg3, base, checkpoint=ck, progress=False)
    assert b["n_gen"] == 3 and b["n_evals"] == 3 * cfg.pop_size
    # another study (other bounds) does not pick up this checkpoint
    other = small_config(n_gen=2, bounds={**O.DEFAULT_BOUNDS, "alpha": (20.0, 150.0)})
    c = O.search(other, base, checkpoint=ck, progress=False)
    assert c["n_gen"] == 2 and c["n_evals"] == 2 * cfg.pop_size


@pytest.mark.slow
@pytest.mark.browser
def test_quick_optimization_end_to_end(tmp_path):
    from ngt_fullcar.cli import main
    assert main(["optimize", "--quick", "--jobs", "1", "--out", str(tmp_path),
                 "--cache", str(tmp_path / "cache")]) == 0
    d = tmp_path / "optimization"
    for f in ("optimization.md", "pareto.csv", "pareto.png", "verified.json", "index.html"):
        assert (d / f).stat().st_size > 100, f
    # the web page through the report layer: navigation, the answer, the figure, in a browser
    page = (d / "index.html").read_text()
    for anchor in ("answer", "method", "verified", "pareto"):
        assert f'href="#{anchor}"' in page and f'id="{anchor}"' in page, anchor
    assert_page_works(browse(d / "index.html"))
    v = json.loads((d / "verified.json").read_text())
    assert {s["name"] for s in v["scenarios"]} == {"3-25m@440", "3-150m@440"}
    for s in v["scenarios"]:
        assert set(s) == {"name", "lambda_min_m", "lambda_max_m", "speed_kmh", "carbody"}
    assert len(v["table51"]) == 5 and len(v["designs"]) >= 1
    for e in v["designs"] + v["table51"]:
        assert set(e["fda"]) >= {"alpha", "R", "stroke", "beta", "k_pi", "m_pi", "n_per_point"}
        for s in v["scenarios"]:
            td = e["time_domain"][s["name"]]
            assert td["n_seeds"] == 2 and np.isfinite(td["reduction_mean_pct"])
            assert np.isfinite(e["quasi_linear"][s["name"]])
        assert isinstance(e["satisfies_constraints"], bool) and e["stroke_3sigma_m"] > 0
    # the long band: time domain and quasi-linear agree for case 1 within the 2-point flag
    c1 = next(e for e in v["table51"] if e["label"] == "case1")
    assert "3-150m@440" not in c1["flag_quasi_linear_vs_time_domain"]


def test_verification_duration_reaches_the_runs_and_bad_ones_are_one_line(tmp_path):
    # the time-domain runs take verify_duration_s (from TOML [search] too); the search's
    # checkpoint does not depend on it (the verification is not part of the search)
    f = tmp_path / "o.toml"
    f.write_text("[search]\nverify_duration_s = 45.5\n")
    cfg = O.config_from_toml(f)
    p = O._scenario_params(cfg, cfg.scenarios[0], 3)
    assert (p.run.duration, p.run.seed) == (45.5, 3)
    assert O.OptimizationConfig().verify_duration_s == 100.0   # as the study's runs
    assert O.fingerprint(cfg) == O.fingerprint(O.OptimizationConfig())
    for bad in (5.0, float("nan"), "60", True, 2000.0):
        with pytest.raises(ParameterError) as err:
            O.OptimizationConfig(verify_duration_s=bad)
        msg = str(err.value)
        assert msg.startswith(f"verify_duration_s = {bad!r} is not allowed: must be a number in "
                              "[10, 1000] s") and "\n" not in msg, msg


def test_checkpoint_fingerprint_follows_the_model_code(monkeypatch):
    # a search interrupted before a change of the fast model must not be resumed with
    # the new one (2026-12-17: the low-rank solver resumed the direct solver's search)
    cfg = O.OptimizationConfig()
    a = O.fingerprint(cfg)
    monkeypatch.setattr(O, "code_version", lambda: "0123456789abcdef")
    assert O.fingerprint(cfg) != a
    monkeypatch.undo()
    monkeypatch.setattr(O, "file_digest", lambda path: "fedcba9876543210")
    assert O.fingerprint(cfg) != a

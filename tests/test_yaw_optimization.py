"""The robust design of the yaw FDA (studies/yaw_optimization.py)."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest
from numpy.testing import assert_allclose

from ngt_fullcar.errors import ParameterError
from ngt_fullcar.parameters import YAW_FDA_PRESETS, ModelParams
from ngt_fullcar.stability import linear_stability
from ngt_fullcar.studies import yaw_optimization as Y
from ngt_fullcar.vehicle import describe


def test_bisected_critical_speed_meets_the_fine_scan():
    """The search's critical speed (coarse grid, six bisections) against the stability
    study's scan refined by Brent's method: the car without yaw dampers at conicity 0.2,
    264.6 km/h, within the bisection's resolution (100 km/h / 2^6 = 1.6 km/h)."""
    p = ModelParams.from_dict({"lateral": {"model": "3d", "c_yd": 0.0},
                               "run": {"speed": 400 / 3.6}})
    fine = linear_stability(describe(p), 600 / 3.6, 50 / 3.6, n=40).critical_speed * 3.6
    assert_allclose(Y.critical_speed_kmh(describe(p)), fine, atol=1.6)


def test_curving_force_in_the_transition():
    """The conventional damper's force in the R 600 m transition (100 m at 100 km/h):
    c d a v / (R L) = 300 kN s/m x 1.35 m x 9.5 m x 27.78 m/s / (600 m x 100 m) = 1781 N;
    the FDA's C_q v^2."""
    cfg = Y.YawOptConfig()
    assert_allclose(Y.curving_force(cfg.params, None), 300e3 * 1.35 * 9.5 * (100 / 3.6)
                    / (600 * 100), rtol=1e-12)
    f = YAW_FDA_PRESETS["yaw-matched"]
    rate = 1.35 * 9.5 * (100 / 3.6) / (600 * 100)
    assert_allclose(Y.curving_force(cfg.params, f), f.C_q * rate ** 2, rtol=1e-12)


def test_two_fdas_per_side_double_every_force():
    """n FDAs in parallel: the inertance, the quadratic loss, the spring and the plunger
    mass all n times one FDA's (the fluid density scales M_f and C_q)."""
    x = {"alpha": 300.0, "R": 0.05, "stroke": 0.4, "beta": 0.72, "k_pi": 5e6, "m_pi": 3.0}
    one, two = Y.design_fda({**x, "n_per_side": 1}), Y.design_fda({**x, "n_per_side": 2})
    assert_allclose([two.inerter_constant, two.C_q, two.k_pi, two.m_pi],
                    [2 * one.inerter_constant, 2 * one.C_q, 2 * one.k_pi, 2 * one.m_pi],
                    rtol=1e-12)
    assert_allclose(one.inerter_constant, 880 * math.pi * 0.05 ** 2 * 0.4 / 2.44 * 299,
                    rtol=1e-12)


@pytest.mark.parametrize("bounds, msg", [
    ({"alpha": (200.0, 10.0)}, "bounds.alpha = \\[200, 10\\] is not allowed: low must be below"),
    ({"alpha": (0.5, 10.0)}, "bounds.alpha .* must be > 1"),
    ({"gamma": (1.0, 2.0)}, "bounds.gamma is not allowed: unknown variable"),
    ({"n_per_side": (1.0, 6.0)}, "bounds.n_per_side .* must lie in \\[1, 4\\]"),
])
def test_bad_bounds_are_one_line(bounds, msg):
    with pytest.raises(ParameterError, match=msg):
        Y.YawOptConfig(bounds={**Y.DEFAULT_BOUNDS, **bounds})


def test_cli_bad_bounds_exit_2(tmp_path):
    cfg = tmp_path / "yo.toml"
    cfg.write_text("[bounds]\nk_pi = [2e7, 1e6]\n")
    r = subprocess.run([sys.executable, "-m", "ngt_fullcar", "yaw-optimize", "--config", str(cfg),
                        "--out", str(tmp_path / "o")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "bounds.k_pi" in lines[0]


@pytest.mark.slow
def test_resumed_search_gives_the_same_front(tmp_path):
    """Two generations at once, or one and then a resumed second: the same front."""
    small = dict(pop_size=4, n_freq=80)
    base = Y.baselines(Y.YawOptConfig(**small))
    from ngt_fullcar.studies.optimization import search
    kw = dict(make_problem=Y._make_problem, progress=False)
    full = search(Y.YawOptConfig(n_gen=2, **small), base,
                  stamp=Y.fingerprint(Y.YawOptConfig(n_gen=2, **small)), **kw)
    ck = tmp_path / "ck.pkl"
    first = search(Y.YawOptConfig(n_gen=1, **small), base, checkpoint=ck,
                   stamp=Y.fingerprint(Y.YawOptConfig(n_gen=1, **small)), **kw)
    assert first["n_gen"] == 1
    resumed = search(Y.YawOptConfig(n_gen=2, **small), base, checkpoint=ck,
                     stamp=Y.fingerprint(Y.YawOptConfig(n_gen=2, **small)), **kw)
    assert resumed["n_gen"] == 2 and resumed["n_evals"] == full["n_evals"] == 8
    assert_allclose(resumed["F"], full["F"], rtol=0)


@pytest.mark.slow
def test_quick_yaw_optimization_end_to_end(tmp_path):
    """verified.json: each design with its critical speed per conicity (linear and time
    domain side by side, with the 2 % flag) and its lateral comfort per scenario."""
    import json

    from ngt_fullcar.cli import main
    assert main(["yaw-optimize", "--quick", "--jobs", "1", "--out", str(tmp_path / "o"),
                 "--cache", str(tmp_path / "cache")]) == 0
    v = json.loads((tmp_path / "o" / "verified.json").read_text())
    labels = [d["label"] for d in v["designs"]]
    assert labels[-2:] == ["yaw-matched (preset)", "conventional"]
    for d in v["designs"]:
        c = d["critical_speed_kmh"][0]
        assert set(c) == {"conicity", "linear", "time_domain", "flag"}
        assert d["comfort"]["400 km/h"]["wz_lateral_centre"]["n_seeds"] == 1
    conv = v["designs"][-1]["critical_speed_kmh"][0]
    assert conv["linear"] == 600.0 and conv["time_domain"] is None   # stable on the scan
    for f in ("optimization.md", "pareto.csv", "pareto.png"):
        assert (tmp_path / "o" / f).stat().st_size > 100

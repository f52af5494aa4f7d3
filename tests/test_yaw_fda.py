"""The yaw and lateral FDA of the car in 3-D (docs/model/yaw_fda.md).

Checked against independent references: the closed-form inertance of the FDA's fluid
lever, Exudyn's own linearization of the native element (another interpreter with its own
kinematics), the conventional yaw damper's critical speed, and the FMU against the native
element.
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ngt_fullcar.errors import ParameterError
from ngt_fullcar.fda import alpha_for_damping, yaw_presets
from ngt_fullcar.model.fullcar import build_full_car
from ngt_fullcar.parameters import YAW_FDA_PRESETS, ModelParams
from ngt_fullcar.simulate import run
from ngt_fullcar.spec import RunSpec
from ngt_fullcar.stability import eigen, linear_stability
from ngt_fullcar.studies.stability import StabilityConfig, stability_parameters, vehicle_params
from ngt_fullcar.vehicle import FdaElement, YawDamper, describe


def _p(**lateral) -> ModelParams:
    return ModelParams.from_dict({"lateral": {"model": "3d", **lateral},
                                  "run": {"speed": 300 / 3.6}, "track": {"layout": "straight"}})


def test_matched_alpha_gives_the_conventional_damping():
    """alpha of the matched preset: 8/(3 pi) C_q(alpha) omega X written out from the study's
    C_q = 1/2 rho alpha^2 (0.44 + (1 - 1/alpha)^2) pi R^2 equals the conventional 300 kN s/m
    (to 1e-9: a root of a quadratic)."""
    f = YAW_FDA_PRESETS["yaw-matched"]
    cq = 0.5 * 880.0 * f.alpha ** 2 * (0.44 + (1 - 1 / f.alpha) ** 2) * math.pi * 0.071 ** 2
    assert_allclose(8 / (3 * math.pi) * cq * (2 * math.pi * 5.0) * 1e-3, 300e3, rtol=1e-9)
    # case 5's geometry, the rubber joint as plunger spring, the damper's moving mass
    assert (f.R, f.stroke, f.beta, f.k_pi, f.m_pi) == (0.071, 0.73, 0.72, 10e6, 5.0)
    # a tenfold damping needs sqrt(10) times alpha (C_q ~ alpha^2 for alpha >> 1), to 0.1 %
    a10 = alpha_for_damping(f, 3.0e6, 2 * math.pi * 5.0, 1e-3)
    assert_allclose(a10 / f.alpha, math.sqrt(10.0), rtol=1e-3)
    with pytest.raises(ParameterError, match="c_target"):
        alpha_for_damping(f, 0.0, 1.0, 1e-3)


def test_stability_json_carries_the_linearization():
    """b_yd = rho A l (alpha - 1) (the fluid lever's inerter, m_F alpha (alpha - 1) with
    m_F = rho (A / alpha) l), c_yd the equivalent damping, k_yd the series stiffness, and the
    amplitude and frequency of the linearization."""
    cfg = StabilityConfig(overrides={"lateral": {"yaw_damper": "fda"}})
    par = stability_parameters(vehicle_params(cfg, 0.2))
    f = YAW_FDA_PRESETS["yaw-matched"]
    l_ = 0.73 / (1 + 2 * 0.72)
    assert_allclose(par["b_yd"], 880.0 * math.pi * 0.071 ** 2 * l_ * (f.alpha - 1), rtol=1e-12)
    assert_allclose(par["c_yd"], 300e3, rtol=1e-9)
    assert par["k_yd"] == 10e6
    assert par["yd_linearization"]["stroke_amplitude_m"] == 1e-3
    assert par["yd_linearization"]["frequency_hz"] == 5.0
    # in parallel with the conventional damper: the sum, and the FDA's share
    cfg2 = StabilityConfig(overrides={"lateral": {"yaw_damper": "fda+conventional"}})
    par2 = stability_parameters(vehicle_params(cfg2, 0.2))
    assert_allclose(par2["c_yd"], 600e3, rtol=1e-9)
    assert_allclose(par2["c_fda_yd"], 300e3, rtol=1e-9)


def test_description_places_the_yaw_fda():
    """fda: no conventional yaw damper, one FDA per side along x at the damper's points;
    fda+conventional: both; the lateral FDA along y with c_sy removed for 'fda'."""
    veh = describe(_p(yaw_damper="fda"))
    assert not veh.of_kind(YawDamper)
    yaw = [e for e in veh.of_kind(FdaElement) if e.group == "yaw"]
    assert len(yaw) == 4 and all(e.axis == (1.0, 0.0, 0.0) for e in yaw)
    assert_allclose([abs(veh.global_point(e.car)[1]) for e in yaw], 1.35, rtol=0)
    veh2 = describe(_p(yaw_damper="fda+conventional", lateral_damper="fda"))
    assert len(veh2.of_kind(YawDamper)) == 4
    lat = [e for e in veh2.of_kind(FdaElement) if e.group == "lateral"]
    assert len(lat) == 4 and all(e.axis == (0.0, 1.0, 0.0) for e in lat)
    sech = [e for e in veh2.elements if getattr(e, "name", "").startswith("sech_")]
    assert all(e.c[1] == 0.0 for e in sech)


def _zero_damping(veh):
    """The description with the FDAs' linear damping set to zero: what Exudyn's
    linearization of the quadratic loss gives at rest (d(v|v|)/dv = 0 at v = 0)."""
    return dataclasses.replace(veh, elements=tuple(
        dataclasses.replace(e, c_linear=0.0) if isinstance(e, FdaElement) else e
        for e in veh.elements))


@pytest.mark.parametrize("lateral", [{"yaw_damper": "fda"},
                                     {"yaw_damper": "fda+conventional", "lateral_damper": "fda"}])
def test_linear_model_equals_exudyns_linearization_of_the_fda(lateral):
    """The twelve least damped eigenvalues of the linear model (the FDA's M_f on the points'
    linearized rows) against Exudyn's numerical linearization of the native element (its
    own point kinematics), within 1e-4 of their modulus (measured: 2e-8)."""
    p = _p(**lateral)
    m = build_full_car(p, "native")
    try:
        ex = m.damped_eigenvalues()[:12]
    finally:
        m.release()
    li = eigen(_zero_damping(describe(p)), p.run.speed).lam[:12]
    assert_allclose(ex, li, rtol=1e-4, atol=1e-4 * np.abs(li).max())


def test_fda_without_inertance_gives_the_conventional_critical_speed():
    """An FDA whose fluid has no mass (rho -> 0: no inertance), its linear damping the
    conventional 50 kN s/m, series stiffness and moving mass the damper's, gives the
    conventional damper's critical speed within 1 % (305 km/h at conicity 0.2; the two
    elements enter the linear model by different code)."""
    p = ModelParams.from_dict({"lateral": {"model": "3d", "c_yd": 50e3},
                               "run": {"speed": 400 / 3.6}})
    conv = linear_stability(describe(p), 600 / 3.6, 50 / 3.6, n=40).critical_speed
    fda = yaw_presets(10e6, 5.0, 50e3, 2 * math.pi * 5, 1e-3)["yaw-case5"].replace(rho=1e-9)
    q = p.replace(lateral=p.lateral.replace(yaw_damper="fda"), yaw_fda=fda)
    veh = describe(q)
    veh = dataclasses.replace(veh, elements=tuple(
        dataclasses.replace(e, c_linear=50e3) if isinstance(e, FdaElement) else e
        for e in veh.elements))
    assert 290 < conv * 3.6 < 320
    assert_allclose(linear_stability(veh, 600 / 3.6, 50 / 3.6, n=40).critical_speed, conv,
                    rtol=0.01)


def test_inertance_alone_lowers_the_critical_speed():
    """The matched yaw FDA at vanishing amplitude (no damping, its inertance of 4.4 t with
    the 10 MN/m joint) hunts below the car without yaw dampers at conicity 0.2 (265 km/h,
    results/lateral/stability.md): the quadratic loss gives no damping at the onset of
    hunting, and the inerter in series with the joint adds a resonance near 7.6 Hz. A
    negative result the docs explain; the number is bounded, not matched."""
    p = _p(yaw_damper="fda").replace(run=ModelParams().run.replace(speed=400 / 3.6))
    none = ModelParams.from_dict({"lateral": {"model": "3d", "c_yd": 0.0},
                                  "run": {"speed": 400 / 3.6}})
    v_none = linear_stability(describe(none), 600 / 3.6, 50 / 3.6, n=40).critical_speed
    v_fda = linear_stability(_zero_damping(describe(p)), 600 / 3.6, 50 / 3.6,
                             n=40).critical_speed
    assert_allclose(v_none * 3.6, 264.6, atol=1.0)
    assert v_fda < 0.8 * v_none


def test_yaw_fda_fmu_equals_native():
    """TT3 at 400 km/h, 6 s: the yaw FDAs' stroke rms and the floor's lateral rms of our FMU
    within 0.5 % of the native element's (measured: 0.1 % and 0.02 %); fda_s_rel keeps
    the secondary FDAs' four columns, yaw_fda_s_rel has the yaw FDAs'."""
    out = {}
    for mode in ("native", "fmu"):
        p = ModelParams.from_dict({"lateral": {"model": "3d", "yaw_damper": "fda"},
                                   "run": {"speed": 400 / 3.6, "duration": 6.0}})
        out[mode] = run(RunSpec.for_case("case5", mode, p))
    a, b = (out[m].series["yaw_fda_s_rel"] for m in ("native", "fmu"))
    assert a.shape[1] == 4 and out["native"].series["fda_s_rel"].shape[1] == 4
    assert_allclose(np.sqrt(np.mean(b ** 2, 0)), np.sqrt(np.mean(a ** 2, 0)), rtol=5e-3)
    sa, sb = (out[m].summary for m in ("native", "fmu"))
    assert_allclose(sb["rms_acc_y_m_s2"]["centre"], sa["rms_acc_y_m_s2"]["centre"], rtol=5e-3)
    assert_allclose(sb["yaw_fda"]["rms_s_rel_m"], sa["yaw_fda"]["rms_s_rel_m"], rtol=5e-3)


@pytest.mark.parametrize("changes, msg", [
    ({"lateral": {"yaw_damper": "fda"}}, "lateral.yaw_damper = 'fda' is not allowed with "
                                         "lateral.model = 'vertical'"),
    ({"lateral": {"model": "3d", "yaw_damper": "fda"}, "yaw_fda": {"variant": "active", "alpha": 100.0}},
     "yaw_fda.variant"),
    ({"lateral": {"model": "3d", "yaw_damper": "damper"}}, "yaw_damper"),
])
def test_bad_yaw_damper_settings_are_refused(changes, msg):
    with pytest.raises(ParameterError, match=msg):
        ModelParams.from_dict(changes)


def _refusal(*args) -> str:
    """The one line of a refused command (exit 2, before any computing)."""
    r = subprocess.run([sys.executable, "-m", "ngt_fullcar", *args, "--out", "/nonexistent/never"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1
    return lines[0]


def test_cli_yaw_damper_needs_the_3d_car():
    line = _refusal("run", "--yaw-damper", "fda")
    assert "--yaw-damper" in line and "3d" in line


def test_yaw_study_refuses_bad_settings_in_one_line():
    line = _refusal("yaw-study", "--seeds", "0")
    assert "--seeds = 0" in line and "[1, 100]" in line


@pytest.mark.slow
def test_yaw_study_chain(tmp_path):
    """The quick study end to end: the conventional design's linear critical speed at
    conicity 0.4 is the stability study's (above 500 km/h), the matched FDA at vanishing
    amplitude hunts at low speed (its onset below 200 km/h), and the run-down runs."""
    from ngt_fullcar.render import yaw_fda as r_yaw
    from ngt_fullcar.runner import Runner
    from ngt_fullcar.studies import yaw_fda as Y
    cfg = Y.quick_config()
    res = Y.compute(cfg, Runner(str(tmp_path / "cache"), 2, None))
    files = r_yaw.write(res, tmp_path / "out")
    assert (tmp_path / "out" / "yaw_fda.md").exists() and len(files) == 3
    d = res["designs"]
    assert d["conventional"]["critical_speed"][1]["linear"]["critical_speed_kmh"] is None
    onset = d["fda-matched"]["critical_speed"][1]["linear_onset"]["critical_speed_kmh"]
    assert onset is not None and onset < 200
    assert "time_domain" in d["fda-matched"]["critical_speed"][1]
    assert d["fda-matched"]["runs"][0]["yaw_fda_max_stroke_mm"]["mean"] > 0

"""The flexible car body (CarbodyParams(model="flexible")) against independent references.

References: the analytic free-free Euler-Bernoulli beam (frequencies and mode-shape
nodes), the rigid car body (rigid-body modes, a very stiff car body), the linear full
car extended by the same modal coordinates (eigenfrequencies, the time response by FFT
convolution), and the static equilibrium.
"""

import numpy as np
import pytest
import scipy.optimize
from numpy.testing import assert_allclose

from helpers import nrms, run_case
from ngt_fullcar import linear
from ngt_fullcar.carbody import BETA_L, analytic_bending_hz, carbody_fe, floor_points
from ngt_fullcar.constants import G_ACC
from ngt_fullcar.errors import ParameterError
from ngt_fullcar.model.fullcar import build_full_car
from ngt_fullcar.parameters import CarbodyParams, ModelParams, VehicleParams
from ngt_fullcar.simulate import evaluation_mask
from ngt_fullcar.track import rail_inputs

ALL_MODES = {"model": "flexible", "second_bending": True, "torsion": True}


def params(carbody=None, **tables) -> ModelParams:
    return ModelParams.from_dict({"carbody": carbody or {}, **tables})


def analytic_nodes(beta_l: float) -> list[float]:
    """Zero crossings x/L of the free-free mode cosh + cos - s (sinh + sin), by root finding."""
    s = (np.cosh(beta_l) - np.cos(beta_l)) / (np.sinh(beta_l) - np.sin(beta_l))
    f = lambda u: np.cosh(beta_l * u) + np.cos(beta_l * u) - s * (np.sinh(beta_l * u) + np.sin(beta_l * u))  # noqa: E731
    u = np.linspace(0, 1, 2001)
    z = f(u)
    return [scipy.optimize.brentq(f, u[i], u[i + 1]) for i in np.where(np.sign(z[:-1]) != np.sign(z[1:]))[0]]


# ---------------------------------------------------------------- (1) the beam itself

def test_free_free_beam_modes_equal_the_analytic_beam():
    v = VehicleParams()
    cb = CarbodyParams(**ALL_MODES)
    fe = carbody_fe(cb, v)
    f1, f2 = analytic_bending_hz(cb, v)
    assert f1 == pytest.approx(cb.bending_hz, rel=1e-12)         # EI follows from bending_hz
    L, mu = v.carbody_length, v.m_carbody / v.carbody_length
    for bl, f in zip(BETA_L, (f1, f2)):   # (beta L)^2 sqrt(EI / (mu L^4)) / (2 pi)
        assert f == pytest.approx(bl ** 2 * np.sqrt(fe.ei / (mu * L ** 4)) / (2 * np.pi), rel=1e-12)
    by_name = dict(zip(fe.names, fe.freq_hz))
    # 0.5 % is the bound; the lumped-mass mesh (0.325 m) is at -0.04 % / -0.07 %
    assert by_name["bending1"] == pytest.approx(f1, rel=5e-3)
    assert by_name["bending2"] == pytest.approx(f2, rel=5e-3)
    assert by_name["bending1"] == pytest.approx(f1, rel=1e-3)
    assert by_name["bending2"] == pytest.approx(f2, rel=1e-3)
    assert by_name["torsion1"] == pytest.approx(cb.torsion_hz, rel=1e-3)
    # the mode-shape nodes where the analytic beam has them (x/L from the rear end)
    assert_allclose(analytic_nodes(BETA_L[0]), [0.2242, 0.7758], atol=1e-4)
    assert_allclose(analytic_nodes(BETA_L[1]), [0.1321, 0.5, 0.8679], atol=1e-4)
    assert fe.names == ["bending1", "torsion1", "bending2"]   # first bending, then by frequency
    bending = [md for md in fe.modes if md.kind == "bending"]
    for md, beta_l in zip(bending, BETA_L):
        assert_allclose(fe.nodes_of(md), analytic_nodes(beta_l), atol=1e-3, err_msg=md.name)


def test_the_mesh_has_the_rigid_bodys_mass_and_inertia_and_free_free_modes():
    v = VehicleParams()
    fe = carbody_fe(CarbodyParams(**ALL_MODES), v)
    assert fe.mass.sum() == pytest.approx(v.m_carbody, rel=1e-12)
    assert (fe.mass * fe.x).sum() == pytest.approx(0.0, abs=1e-8)
    assert (fe.mass * fe.x ** 2).sum() == pytest.approx(v.i_carbody_pitch, rel=1e-12)
    assert fe.mass.sum() * fe.r ** 2 == pytest.approx(v.i_carbody_roll, rel=1e-12)
    for md in fe.modes:   # mass-normalized, orthogonal to rigid translation and rotation
        weight = fe.mass if md.kind == "bending" else fe.mass * fe.r ** 2
        assert (weight * md.shape ** 2).sum() == pytest.approx(1.0, rel=1e-10)
        assert abs((weight * md.shape).sum()) < 1e-10
        if md.kind == "bending":
            assert abs((fe.mass * fe.x * md.shape).sum()) < 1e-9
    # every point that needs one has a station
    for x in (v.bogie_semi_distance, -v.bogie_semi_distance, 0.0, *floor_points(fe.params, v)):
        fe.station(x)


def test_mesh_refinement_converges_to_the_analytic_beam():
    v = VehicleParams()
    errs = []
    for h in (0.65, 0.325):
        cb = CarbodyParams(model="flexible", second_bending=True, element_length=h)
        fe = carbody_fe(cb, v)
        errs.append(abs(fe.freq_hz[1] / analytic_bending_hz(cb, v)[1] - 1))
    assert errs[1] < errs[0] / 3     # second order in the element length


# ---------------------------------------------------------------- (2), (3) eigen analysis

def _exudyn_modes(p):
    m = build_full_car(p)
    m.mbs.Assemble()
    f, shapes, _ = m.eigenfrequencies()
    return m, f, shapes


def test_coupled_modes_equal_the_extended_linear_model():
    """Exudyn's linearization of the FFRF car vs linear.full_car with the same modal DOFs."""
    for cb in ({"model": "flexible"}, ALL_MODES):
        p = params(cb)
        m, f, _ = _exudyn_modes(p)
        assert m.dof_index("carbody_bending1") == m.mbs.GetNodeODE2Index(m.flex.modal_node)
        assert m.dof_index("carbody_z") == m.mbs.GetNodeODE2Index(m.flex.rigid_node) + 2
        sysm = linear.full_car(p.vehicle, p.track_model, p.contact, carbody=p.carbody)
        fl = np.sort(linear.modal_analysis(sysm).freq_hz)
        assert f.size == fl.size == 33 + carbody_fe(p.carbody, p.vehicle).n_modes
        # 0.5 % is the bound; measured 2.6e-4 (car-body roll: the secondary points
        # of the sagged car body lie 1.4 mm above the frame, a geometric stiffness the
        # linear model leaves out), all others < 1e-6
        assert_allclose(f, fl, rtol=5e-3, err_msg=f"{cb}: eigenfrequencies differ")
        assert_allclose(f, fl, rtol=1e-3, err_msg=f"{cb}: eigenfrequencies differ")


def test_rigid_body_modes_move_less_than_two_percent():
    _, f_rigid, _ = _exudyn_modes(params())
    _, f_flex, _ = _exudyn_modes(params(ALL_MODES))
    # the three lowest modes are car-body roll, bounce, pitch in both models
    assert_allclose(f_flex[:3], f_rigid[:3], rtol=0.02)
    ml = linear.modal_analysis(linear.full_car(carbody=CarbodyParams(**ALL_MODES)))
    labels = [ml.labels[k] for k in np.argsort(ml.freq_hz)[:3]]
    assert sorted(labels) == ["carbody bounce", "carbody pitch", "carbody roll"]


# ---------------------------------------------------------------- (5) static equilibrium

@pytest.mark.parametrize("case, mode", [("baseline", "native"), ("case2", "native"),
                                        ("case2", "fmu")])
def test_static_equilibrium_is_exact(case, mode):
    """Without excitation the sagged car body rests: floor accelerations ~0 everywhere."""
    p = params(ALL_MODES, track={"layout": "straight", "irregularities": False,
                                 "geometry": False}, run={"duration": 6.0})
    r = run_case(case, mode, p)
    s = r.series
    # round-off: measured 6e-14 (the rigid car body 1e-14), 9e-11 with the native FDA's
    # joints on the mesh nodes
    assert np.abs(s["acc_z_along"]).max() < 1e-9
    for pos in ("front", "centre", "rear"):
        assert np.abs(s[f"acc_z_{pos}"]).max() < 1e-9
    assert np.abs(s["carbody_modal"]).max() < 1e-12     # stays at the static sag
    weight = p.vehicle.total_mass * G_ACC
    assert_allclose(s["wheel_force"], weight / 8, rtol=1e-8)
    if "fda_s_rel" in s:
        assert np.abs(s["fda_s_rel"]).max() < 1e-10
    sag = r.summary["carbody"]["static_sag_centre_m"]
    assert -5e-3 < sag < -1e-3     # the car body sags between the bogies (2.3 mm)


# ---------------------------------------------------------------- (4) stiff car body = rigid

def test_very_stiff_carbody_reproduces_the_rigid_floor_rms():
    stiff = {**ALL_MODES, "bending_hz": 200.0, "torsion_hz": 200.0}
    p = {"run": {"duration": 20.0}}
    rigid = run_case("baseline", params=params(None, **p), keep_series=False).summary
    flex = run_case("baseline", params=params(stiff, **p), keep_series=False).summary
    for pos in ("front", "centre", "rear"):
        assert_allclose(flex["rms_acc_z_m_s2"][pos], rigid["rms_acc_z_m_s2"][pos], rtol=5e-3,
                        err_msg=f"rms {pos}")
        assert abs(flex["wz"][pos] - rigid["wz"][pos]) < 0.01
    assert_allclose(flex["carbody"]["rms_acc_z_along_m_s2"],
                    rigid["carbody"]["rms_acc_z_along_m_s2"], rtol=5e-3)


# ---------------------------------------------------------------- time response

@pytest.mark.slow
def test_time_response_matches_the_linear_flexible_car():
    """Exudyn in time vs the linear flexible car's H(w) times the FFT of the rail inputs."""
    p = params(ALL_MODES, track={"layout": "straight"}, run={"duration": 30.0, "seed": 3})
    r = run_case("baseline", params=p)
    h = p.solver.step
    n = int(round(p.run.duration / h))
    t, heights, _, _ = rail_inputs(p.track, p.vehicle.wheelset_x, p.run.speed, p.run.duration,
                                   p.run.seed, n, h, 2.0, p.vehicle.contact_semi_width)
    sysm = linear.full_car(p.vehicle, p.track_model, p.contact, carbody=p.carbody)
    npad = 2 * len(t) + 40000
    U = np.fft.rfft(heights, n=npad, axis=0)
    w = 2 * np.pi * np.fft.rfftfreq(npad, h)
    mask = evaluation_mask(r.series["t"], p.run.duration, p.run.eval_fraction)
    outputs = [(f"floor_{pos}", r.series[f"acc_z_{pos}"]) for pos in ("front", "centre", "rear")]
    outputs += [(f"floor_along{k}", r.series["acc_z_along"][:, k]) for k in (0, 2, 5, 8, 10)]
    for name, ex in outputs:
        H = linear.output_response(sysm, w, name, "acceleration")
        y = np.fft.irfft(np.sum(H * U, axis=1), n=npad)[:len(t)]
        ref = np.interp(r.series["t"], t, y)
        # generalized-alpha at 1.25 ms vs the exact response of the sampled inputs
        assert nrms(ref[mask], ex[mask]) < 0.02, name
        assert_allclose(np.sqrt(np.mean(ex[mask] ** 2)), np.sqrt(np.mean(ref[mask] ** 2)),
                        rtol=0.01, err_msg=f"rms at {name}")


def test_floor_points_along_the_car_match_the_mesh_sensors():
    """The along-car accelerations (exact kinematics from the coordinates) vs Exudyn's
    mesh-node sensors at the front, centre and rear, on Test Track 3 (cant, gradients)."""
    p = params(ALL_MODES, run={"duration": 6.0})
    r = run_case("baseline", params=p)
    s = r.series
    assert s["acc_z_along"].shape == (len(s["t"]), 11)
    assert_allclose(s["floor_x_along"], np.linspace(-13, 13, 11))
    k_centre = int(np.argmin(np.abs(s["floor_x_along"])))
    assert nrms(s["acc_z_centre"], s["acc_z_along"][:, k_centre]) < 1e-9


def test_fmu_matches_native_with_the_flexible_carbody():
    """The FMU coupling sees the elastic attachment points as the native element does."""
    p = params(ALL_MODES, run={"duration": 8.0})
    nat = run_case("case5", "native", p)
    fmu = run_case("case5", "fmu", p)
    for pos in ("front", "centre", "rear"):
        assert_allclose(fmu.summary["rms_acc_z_m_s2"][pos], nat.summary["rms_acc_z_m_s2"][pos],
                        rtol=5e-3, err_msg=f"rms {pos}")
        assert nrms(nat.series[f"acc_z_{pos}"], fmu.series[f"acc_z_{pos}"]) < 0.02
    assert nrms(nat.series["fda_s_rel"], fmu.series["fda_s_rel"]) < 0.02


# ---------------------------------------------------------------- interface

def test_summary_has_the_carbody_entry():
    r = run_case("baseline", params=params({"model": "flexible"}, run={"duration": 6.0}),
                 keep_series=False)
    cb = r.summary["carbody"]
    assert cb["model"] == "flexible" and cb["mode_names"] == ["bending1"]
    assert cb["free_modes_hz"][0] == pytest.approx(10.0, rel=1e-3)
    assert cb["damping_ratio"] == 0.02
    assert len(cb["floor_x_m"]) == len(cb["rms_acc_z_along_m_s2"]) == len(cb["wz_along"]) == 11
    rigid = run_case("baseline", params=params(None, run={"duration": 6.0}), keep_series=False)
    assert rigid.summary["carbody"]["model"] == "rigid"
    assert rigid.summary["carbody"]["free_modes_hz"] == []


@pytest.mark.parametrize("bad", [{"model": "elastic"}, {"bending_hz": 0.0}, {"bending_hz": 1.2},
                                 {"damping_ratio": 1.0}, {"damping_ratio": -0.01},
                                 {"n_floor_points": 1}, {"torsion_hz": -3.0},
                                 {"element_length": 5.0}, {"second_bending": 1}])
def test_carbody_params_are_validated(bad):
    with pytest.raises(ParameterError):
        ModelParams.from_dict({"carbody": bad})


def test_carbody_params_round_trip():
    p = params(ALL_MODES)
    assert ModelParams.from_dict(p.to_dict()) == p
    assert p.carbody.flexible and not ModelParams().carbody.flexible


def test_kept_car_bodies_are_copies_and_follow_their_parameters():
    # carbody_fe keeps the last eigen analyses: a caller that changes its car body must
    # not change the next caller's, and other parameters must give another car body
    # (first bending 8 Hz against 10 Hz: the ratio of the analytic beam's, EI ~ f^2)
    v = VehicleParams()
    a = carbody_fe(CarbodyParams(model="flexible", bending_hz=10.0), v)
    f10 = a.modes[0].omega / (2 * np.pi)
    a.modes.clear()
    a.mass[:] = 0.0
    b = carbody_fe(CarbodyParams(model="flexible", bending_hz=10.0), v)
    assert b is not a and len(b.modes) == 1 and np.all(b.mass > 0)
    assert_allclose(b.modes[0].omega / (2 * np.pi), f10, rtol=1e-14, err_msg="kept car body")
    c = carbody_fe(CarbodyParams(model="flexible", bending_hz=8.0), v)
    assert_allclose(c.modes[0].omega / b.modes[0].omega, 0.8, rtol=2e-3,
                    err_msg="another first bending frequency, another car body")

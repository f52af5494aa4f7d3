"""Tests of the Exudyn quarter cars (ngt_fullcar.model.quarter_car) and their study.

Independent references: statics by hand, the matrices and transfer functions of
ngt_fullcar.linear, the track module's synthesis, and the CLI's error contract.
"""

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import independent as I
import reference_values as RV

from ngt_fullcar import linear
from ngt_fullcar.cli import main
from ngt_fullcar.constants import G_ACC
from ngt_fullcar.errors import ParameterError
from ngt_fullcar.parameters import TrackModelParams
from ngt_fullcar.model import quarter_car as qc
from ngt_fullcar.track import raised_cosine
from ngt_fullcar.render import quarter_car as render_quarter
from ngt_fullcar.studies import quarter_car as study
from ngt_fullcar.track.psd import SpectrumBand
from ngt_fullcar.track.irregularities import synthesize
from ngt_fullcar.track.psd import german_psd

ALL = [("road", None, "spring"), ("road", "default", "spring"),
       ("mb1", None, "rigid"), ("mb1", None, "spring"), ("mb1", "mb1-alpha100", "rigid"),
       ("ngt", None, "rigid"), ("ngt", "default", "rigid"), ("ngt", "default", "spring")]


def vehicle_weight(car):
    """Weight above the contact by hand (Tables 3.1, 4.3, 4.10) [N]."""
    return {"road": (290 + 40), "mb1": (8000 + 1307.5 + 1813), "ngt": (12000 + 2694 + 916)}[car] * G_ACC


# --------------------------------------------------------------------------
# statics
# --------------------------------------------------------------------------

@pytest.mark.parametrize("car,fda,contact", ALL)
def test_static_equilibrium(car, fda, contact):
    model = qc.build_quarter_car(car, fda, contact=contact)
    qc.simulate(model, np.zeros(1001), 1e-3)           # 1 s without excitation
    acc = model.builder.stored("carbody_acc")[:, 1]
    all_acc = np.asarray(model.mbs.systemData.GetODE2Coordinates_tt())
    all_q = np.asarray(model.mbs.systemData.GetODE2Coordinates())
    # preloads balance gravity exactly: round-off only (measured ~1e-14 m/s^2)
    assert_allclose(np.abs(acc).max(), 0.0, atol=1e-9, err_msg="car-body acceleration at rest")
    assert_allclose(np.abs(all_acc).max(), 0.0, atol=1e-9, err_msg="any acceleration at rest")
    assert_allclose(np.abs(all_q).max(), 0.0, atol=1e-12, err_msg="displacement at rest")
    F = qc.contact_force(model)
    # the wheel load is the weight above the contact (gravity on fluid/plunger neglected)
    assert_allclose(F, vehicle_weight(car), rtol=1e-9, err_msg="static wheel-rail force")


# --------------------------------------------------------------------------
# eigenfrequencies without FDA vs ngt_fullcar.linear
# --------------------------------------------------------------------------

@pytest.mark.parametrize("car,contact", [("road", "spring"), ("mb1", "rigid"), ("mb1", "spring"),
                                         ("ngt", "rigid"), ("ngt", "spring")])
def test_eigenfrequencies_without_fda(car, contact):
    model = qc.build_quarter_car(car, None, contact=contact)
    f_exu = qc.eigenfrequencies(model)
    f_exu = f_exu[f_exu > 1e-3]
    lin = qc.linear_reference(model)
    f_lin = np.sort(np.sqrt(np.abs(np.linalg.eigvals(np.linalg.solve(lin.M, lin.K)))) / (2 * np.pi))
    assert f_exu.size == f_lin.size
    # 0.1 % asked; measured <= 7.1e-7 (numerically differentiated stiffness)
    assert_allclose(f_exu, f_lin, rtol=1e-3, err_msg=f"{car}/{contact}")


def test_eigenfrequencies_custom_contact_stiffness():
    k = 5e8
    model = qc.build_quarter_car("mb1", None, contact="spring", k_contact=k)
    f_exu = qc.eigenfrequencies(model)
    lin = linear.rail_quarter_car_track(linear.manchester_benchmark_1_quarter(), k_contact=k)
    f_lin = np.sort(linear.modal_analysis(lin).freq_hz)
    assert_allclose(f_exu[f_exu > 1e-3], f_lin, rtol=1e-3, err_msg="k_contact 5e8")


# --------------------------------------------------------------------------
# dynamics without FDA: harmonic steady state vs the linear transfer function
# --------------------------------------------------------------------------

@pytest.mark.parametrize("car,f_hz", [("road", 1.3), ("road", 11.0), ("mb1", 1.1), ("ngt", 4.0)])
def test_harmonic_response_conventional(car, f_hz):
    h, T, U = 1e-3, 24.0, 1e-3
    w = 2 * np.pi * f_hz
    t = np.arange(int(round(T / h)) + 1) * h
    model = qc.build_quarter_car(car, None)
    qc.simulate(model, U * np.sin(w * t) * raised_cosine(t, 2.0), h, spectral_radius=0.9)
    ts, a = model.builder.stored("carbody_acc")[:, 0], model.builder.stored("carbody_acc")[:, 1]
    F = qc.contact_force(model)
    mask = ts >= T - int(8 * f_hz) / f_hz - 1e-9
    A = np.column_stack([np.cos(w * ts[mask]), np.sin(w * ts[mask]), np.ones(mask.sum())])
    amp = lambda y: float(np.hypot(*np.linalg.lstsq(A, y[mask], rcond=None)[0][:2]))  # noqa: E731
    lin = qc.linear_reference(model)
    H_acc = abs(linear.output_response(lin, [w], "z_c", "acceleration")[0, 0])
    H_f = abs(linear.output_response(lin, [w], "contact_force", "displacement")[0, 0])
    # generalized-alpha at h = 1 ms, rho 0.9: period error (w h)^2 / 12 and
    # damping well below 0.1 % up to 11 Hz
    assert_allclose(amp(a) / U, H_acc, rtol=2e-3, err_msg=f"{car} {f_hz} Hz car-body acceleration")
    assert_allclose(amp(F) / U, H_f, rtol=5e-3, err_msg=f"{car} {f_hz} Hz contact force")


# --------------------------------------------------------------------------
# short runs
# --------------------------------------------------------------------------

@pytest.mark.parametrize("car,fda", [("road", None), ("road", "road-car"), ("mb1", None),
                                     ("mb1", "mb1-alpha50"), ("ngt", None), ("ngt", "ngt-quarter")])
def test_short_run(car, fda):
    run = study.QuarterRun(car, fda, duration=12.0, seed=3, eval_start=4.0)
    r = study.run_quarter(run)
    assert math.isfinite(r["rms_force_N"])
    # the mean wheel force is the weight of the car (Table 3.1/4.3/4.10 masses, typed
    # in vehicle_weight): the dynamic part averages to ~std/sqrt(n_eff) over the 8 s
    # window, measured 1e-4..5e-4 of the weight: 1e-3. (The rms acceleration of one
    # 8 s realization scatters by up to 36 % over seeds, so it is checked against the
    # exact linear ODE in test_random_time_history_matches_linear_ode instead.)
    mean_force = math.sqrt(r["rms_force_N"] ** 2 - r["std_force_N"] ** 2)
    assert_allclose(mean_force, vehicle_weight(car), rtol=1e-3, err_msg=f"{car} mean force")
    assert r["contact_loss_fraction"] == 0.0
    if fda is not None:
        # the plunger stays inside its tube (stroke S / 2 each way)
        assert r["fda_stroke_margin_m"] > 0


@pytest.mark.parametrize("car,contact", [("road", "spring"), ("ngt", "spring")])
def test_random_time_history_matches_linear_ode(car, contact):
    """The whole random response against scipy's exact integration of the linear ODE."""
    import scipy.signal
    h = 1e-3
    exc = study.excitation(car)
    t, u, _ = study.input_history(exc, 8.0, h, seed=5, fade_in=2.0)
    model = qc.build_quarter_car(car, None, contact=contact)
    qc.simulate(model, u, h)
    a_exu = model.builder.stored("carbody_acc")[:, 1]
    lin = qc.linear_reference(model)
    assert not lin.B_v.any() and not lin.B_a.any()   # input through a spring only
    n = lin.n
    Minv = np.linalg.inv(lin.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ lin.K, -Minv @ lin.C]])
    B = np.vstack([np.zeros((n, 1)), Minv @ lin.B_u])
    ic = lin.dof("z_c")
    C = np.hstack([-Minv @ lin.K, -Minv @ lin.C])[ic:ic + 1]       # z_c'' = row of the ODE
    D = (Minv @ lin.B_u)[ic:ic + 1]
    _, a_lin, _ = scipy.signal.lsim(scipy.signal.StateSpace(A, B, C, D), u, t)
    err = np.sqrt(np.mean((a_exu - a_lin) ** 2)) / np.sqrt(np.mean(a_lin ** 2))
    # generalized-alpha (h = 1 ms, rho 0.8) vs exact: phase error ~(w h)^2 / 12, largest
    # for the road's content up to 30 Hz; measured 1.3e-3 (road), 3e-5 (NGT)
    assert_allclose(err, 0.0, atol=0.01, err_msg=f"{car}: relative rms difference {err:.2e}")


def test_rigid_and_spring_contact_agree():
    kw = dict(duration=12.0, seed=2, eval_start=4.0)
    a = study.run_quarter(study.QuarterRun("ngt", "ngt-quarter", contact="rigid", **kw))
    b = study.run_quarter(study.QuarterRun("ngt", "ngt-quarter", contact="spring", **kw))
    # the contact spring's mode is at ~440 Hz, far above the 0.2-11 Hz excitation
    assert_allclose(b["rms_acc_m_s2"], a["rms_acc_m_s2"], rtol=2e-3, err_msg="car-body rms acc")
    assert_allclose(b["std_force_N"], a["std_force_N"], rtol=0.02, err_msg="dynamic wheel force")


def test_python_callbacks_equal_symbolic():
    kw = dict(duration=3.0, seed=1, eval_start=1.0)
    a = study.run_quarter(study.QuarterRun("mb1", "mb1-alpha50", **kw))
    b = study.run_quarter(study.QuarterRun("mb1", "mb1-alpha50", symbolic=False, **kw))
    # identical laws in C++ and Python: round-off only
    assert_allclose(b["rms_acc_m_s2"], a["rms_acc_m_s2"], rtol=1e-9, err_msg="python vs symbolic")
    assert_allclose(b["rms_force_N"], a["rms_force_N"], rtol=1e-12, err_msg="python vs symbolic force")


# --------------------------------------------------------------------------
# excitation
# --------------------------------------------------------------------------

def test_synthesis_of_a_spectrum_function_equals_the_named_spectrum():
    n, dx = 6000, 1 / 30
    z1, dz1 = synthesize(n, dx, lambda om: german_psd("low", om), 3.0, 150.0,
                         np.random.default_rng(7))
    z2, dz2 = synthesize(n, dx, "vertical-low", 3.0, 150.0, np.random.default_rng(7))
    # German "low" is ERRI "vertical-low" written differently: equal to round-off
    assert_allclose(z1, z2, rtol=0, atol=1e-6 * np.abs(z2).max(), err_msg="profile")
    assert_allclose(dz1, dz2, rtol=0, atol=1e-6 * np.abs(dz2).max(), err_msg="slope")


def test_input_history_fades_in_and_has_the_band_variance():
    exc = study.excitation("ngt", "published-long")
    t, u, du = study.input_history(exc, 50.0, 1e-3, seed=1)
    assert u[0] == 0.0 and abs(du[0]) < 1e-5     # faded in: starts at rest
    var = np.var(u[t > 2.0])
    Om = np.geomspace(2 * np.pi / 150, 2 * np.pi / 3, 20000)
    ref = np.trapezoid(german_psd("low", Om), Om)
    # 1667 m of track with waves up to 150 m: one realization's variance scatters by
    # ~25 %, so this is the mean over 12 seeds (scatter ~7 %): 20 %. The exact check,
    # full-period variance = PSD integral, is tests/test_track.py
    var = np.mean([np.var(study.input_history(exc, 50.0, 1e-3, seed=k)[1][t > 2.0])
                   for k in range(1, 13)])
    assert_allclose(var, ref, rtol=0.2, err_msg="mean variance of the irregularity")


@pytest.mark.parametrize("car", ["mb1", "ngt"])
def test_level_matching_scale_from_independent_model(car):
    # the matched PSD scale is (study rms / rms of the unscaled German "low" spectrum)^2.
    # Reference rms: the hand-built quarter car of tests/independent.py on 3-150 m at
    # 120 km/h, German spectrum typed from docs/study.md section 5; 4e4-point trapezoid
    # vs the package's quadrature: 1e-5
    data = {"mb1": RV.MB1, "ngt": RV.NGT}[car]
    def psd(Om):
        return 4.032e-7 * 0.8246 ** 2 / ((Om ** 2 + 0.0206 ** 2) * (Om ** 2 + 0.8246 ** 2))
    r = I.psd_rms(lambda w: -w ** 2 * I.quarter_track_h(data, w)["z_c"], psd, 120 / 3.6,
                  3.0, 150.0, n=40000)
    target = RV.QUARTER_RESULTS[car]["baseline"][0]
    assert_allclose(study.excitation(car).scale, (target / r) ** 2, rtol=1e-5,
                    err_msg=f"{car}: level-matching scale")


# --------------------------------------------------------------------------
# the scenario (short) and the CLI
# --------------------------------------------------------------------------

def test_scenario_writes_tables(tmp_path):
    result = study.compute(seeds=(1, 2), k_pi_factors=(1.0, 2.0), duration=12.0,
                           configs=("matched",))
    render_quarter.write(result, tmp_path)
    doc = result.to_dict()
    md = (tmp_path / "quarter_car_tables.md").read_text()
    js = json.loads((tmp_path / "quarter_car_tables.json").read_text())
    assert "Table 4.12" in md or "Tables 4.12" in md
    assert js["settings"]["seeds"] == [1, 2]
    rows = {r["variant"]: r for r in doc["cars"]["ngt"]["rows"]}
    assert rows["baseline"]["study_rms_acc_m_s2"] == pytest.approx(0.0395)
    assert rows["ngt-quarter"]["study_change_acc_pct"] == pytest.approx(100 * (0.0380 / 0.0395 - 1))
    assert math.isfinite(rows["ngt-quarter"]["change_acc_pct"])
    assert len(js["k_pi_sensitivity_ngt"]) == 2
    assert len(js["runs"]) == 2 * (2 + 3 + 2) + 2


def test_cli_run_json(tmp_path, capsys):
    out = tmp_path / "q.json"
    rc = main(["quarter", "--car", "mb1", "--preset", "mb1-alpha100", "--duration-s", "3",
               "--eval-start-s", "1", "--compare", "--out", str(tmp_path)])
    out = tmp_path / "quarter.json"
    assert rc == 0
    data = json.loads(out.read_text())
    assert data["run"]["k_pi_N_m"] == 21500
    assert data["baseline"]["fda"] is None
    assert "rms car-body acceleration" in capsys.readouterr().out


@pytest.mark.parametrize("argv,needle", [
    (["quarter", "--car", "bus"], "car = 'bus'"),
    (["quarter", "--preset", "nope"], "fda preset = 'nope'"),
    (["quarter", "--excitation", "rough"], "excitation = 'rough'"),
    (["quarter", "--contact", "glue"], "contact = 'glue'"),
    (["quarter", "--duration-s", "-1"], "duration"),
    (["quarter", "--seed", "-3"], "seed"),
    (["quarter", "tables", "--seeds", "0"], "--seeds 0")])
def test_cli_bad_input(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ngt-fullcar: error:") and needle in err
    assert len(err.splitlines()) == 1


def test_api_bad_input():
    with pytest.raises(ParameterError, match="car"):
        qc.build_quarter_car("tram")
    with pytest.raises(ParameterError, match="fda preset"):
        qc.build_quarter_car("ngt", "alpha-200")
    with pytest.raises(ParameterError, match="contact"):
        qc.build_quarter_car("ngt", contact="magnetic")
    with pytest.raises(ParameterError, match="k_contact"):
        qc.build_quarter_car("ngt", contact="spring", k_contact=-1.0)
    with pytest.raises(ParameterError, match="lambda_min"):
        study.input_history(SpectrumBand("german-low", 0.05, 25.0, 120 / 3.6), 1.0, 1e-3, 1)
    with pytest.raises(ParameterError, match="psd"):
        SpectrumBand("cobblestones", 3.0, 25.0, 10.0)
    with pytest.raises(ParameterError, match="eval_start"):
        study.run_quarter(study.QuarterRun("ngt", duration=5.0, eval_start=6.0))
    assert TrackModelParams().m_sleeper == 690.0   # the data set the models use (Table 4.4)

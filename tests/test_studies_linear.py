"""Tests of the design-method and linear sensitivity scenarios (coarse grids, < 20 s)."""

import json
import math

import pytest
from numpy.testing import assert_allclose

from ngt_fullcar import linear as L
from ngt_fullcar.cli import main as cli_main
from ngt_fullcar.studies import design_method as DM
from ngt_fullcar.studies import sensitivity as S

SPEED = 440 / 3.6


@pytest.fixture(scope="module")
def reference_spectra():
    return S.floor_spectra(L.full_car(), SPEED, 3.0, 150.0, "high", n=3000)


# --------------------------------------------------------------------------
# sensitivity
# --------------------------------------------------------------------------

def test_floor_spectra_matches_fullcar_floor_rms(reference_spectra):
    # independent code path: linear.fullcar_floor_rms (rms_from_psd, its own grid)
    from ngt_fullcar.track.psd import erri_psd
    ref = L.fullcar_floor_rms(L.full_car(), lambda O: erri_psd("vertical-high", O),
                              lambda O: erri_psd("crosslevel-high", O), SPEED, 3.0, 150.0,
                              n=4000)
    for p in S.POSITIONS:
        # both are trapezoid rules on log grids of 3000 / 4000 points over a response
        # with a resonance of ~10 % damping: they agree to ~1e-4; 1e-3 is the margin
        assert_allclose(reference_spectra[p]["rms"], ref[f"floor_{p}"]["total"], rtol=1e-3,
                        err_msg=f"rms {p}: floor_spectra vs fullcar_floor_rms")
    # the Exudyn numbers 0.31/0.27/0.48 m/s^2 (two digits): the linear model
    # reproduces them to the rounding of the issue, +-0.005
    for p, v in S.EXUDYN_REFERENCE["rms_m_s2"].items():
        assert_allclose(reference_spectra[p]["rms"], v, atol=0.006, err_msg=f"Exudyn {p}")


def test_crosslevel_does_not_reach_the_centre_line(reference_spectra):
    # symmetric car: roll is decoupled from bounce/pitch, so the crosslevel gives
    # nothing on the centre line (round-off only, relative to the total)
    for p in S.POSITIONS:
        assert reference_spectra[p]["rms_crosslevel"] < 1e-9 * reference_spectra[p]["rms"]


def test_band_limit_gives_zero_and_wz_formula():
    # lambda_max -> lambda_min: the band is empty, rms and a_w -> 0 (independent limit).
    # The variance of a band of relative width eps is ~eps x the local spectral density:
    # 3-3.00003 m (eps = 1e-5) gives an rms ~5e-5 of the 3-150 m value; bound 1e-3
    narrow = S.floor_spectra(L.full_car(), SPEED, 3.0, 3.00003, "high", n=50)
    wide = S.floor_spectra(L.full_car(), SPEED, 3.0, 150.0, "high", n=400)
    for p in S.POSITIONS:
        assert narrow[p]["rms"] < 1e-3 * wide[p]["rms"], p
        assert narrow[p]["a_w"] < 1e-3 * wide[p]["a_w"], p
        # Wz = 4.42 a_w^0.3, REFERENCE.md section 6; exact up to float round-off
        assert_allclose(wide[p]["wz"], 4.42 * wide[p]["a_w"] ** 0.3, rtol=1e-12,
                        err_msg="Wz formula")
    # the study's Wz 1.72 -> a_w = 0.043 m/s^2 (REFERENCE.md section 7 says 0.043)
    assert_allclose(S.aw_from_wz(1.72), 0.043, rtol=1e-2, err_msg="a_w from Wz 1.72")
    assert_allclose(S.wz_from_aw(S.aw_from_wz(2.4)), 2.4, rtol=1e-12, err_msg="inverse")


def test_cumulative_band_equals_direct_band():
    # one 3-200 m spectrum cut at 70 m must equal a direct 3-70 m evaluation; both
    # are trapezoid rules on different log grids (plus the interpolated edge):
    # 2e-3 covers the quadrature difference at n = 1500
    car = L.full_car()
    spec = S.floor_spectra(car, SPEED, 3.0, 200.0, "high", n=1500)
    cut = S.cumulative_band(spec, [70.0, 200.0])
    direct = S.floor_spectra(car, SPEED, 3.0, 70.0, "high", n=1500)
    for p in S.POSITIONS:
        assert_allclose(cut[p]["rms"][0], direct[p]["rms"], rtol=2e-3, err_msg=f"rms {p}")
        assert_allclose(cut[p]["a_w"][0], direct[p]["a_w"], rtol=2e-3, err_msg=f"a_w {p}")
        assert_allclose(cut[p]["rms"][1], spec[p]["rms"], rtol=1e-12, err_msg="full band")


def test_sensitivity_scenario_coarse(tmp_path):
    cfg = S.SensitivityConfig(lambda_max_values=(25, 150), lambda_min_values=(3,),
                              factors=(0.7, 1.0), a_values=(9.5,), speeds_kmh=(440,),
                              fda_bands=(150,), fda_cases=("case2",), n=400, n_fda=300,
                              plots=True)
    res = S.run(tmp_path, cfg)
    data = json.loads((tmp_path / "sensitivity_linear.json").read_text())
    assert (tmp_path / "sensitivity_linear.md").read_text().startswith("# Sensitivity")
    for f in ("rms_wz_vs_lambda_max.png", "psd_centre_bands.png", "fda_reduction_vs_band.png"):
        assert (tmp_path / "sensitivity" / f).stat().st_size > 1000, f
    assert set(data["groups"]) == {"lambda_max", "lambda_min", "level", "pitch_inertia",
                                   "roll_inertia", "bogie_semi_distance",
                                   "secondary_damping", "speed"}
    g = res["groups"]
    # level: the ERRI vertical low/high rows share the denominator, so the rms ratio
    # is sqrt(b0_low / b0_high) exactly (the crosslevel adds nothing on the centre line)
    ratio = g["level"][0]["centre"]["rms"] / g["level"][1]["centre"]["rms"]
    assert_allclose(ratio, math.sqrt(2.741619e-7 / 7.343623e-7), rtol=1e-9, err_msg="level")
    # pitch inertia cannot change the centre (pitch has a node there): exact
    assert_allclose(g["pitch_inertia"][0]["centre"]["rms"], g["pitch_inertia"][1]["centre"]["rms"],
                    rtol=1e-9, err_msg="pitch inertia at the centre")
    # roll inertia changes nothing on the centre line at all
    for p in S.POSITIONS:
        assert_allclose(g["roll_inertia"][0][p]["rms"], g["roll_inertia"][1][p]["rms"],
                        rtol=1e-9, err_msg=f"roll inertia {p}")
    # the longer band holds the car-body modes: clearly more rms (computed ~4x)
    assert g["lambda_max"][1]["centre"]["rms"] > 2 * g["lambda_max"][0]["centre"]["rms"]
    # quasi-static bookkeeping: implied rms = (rms/a_w) a_w,study; remainder in quadrature
    qs = res["quasi_static"]
    for b in qs["bands"]:
        e = b["centre"]
        assert_allclose(e["rms_implied_m_s2"] ** 2 + e["missing_rms_m_s2"] ** 2,
                        S.STUDY_RMS ** 2, rtol=1e-9, err_msg="quadrature split")
    row = res["fda_vs_band"][0]
    assert row["case"] == "case2" and row["X_m"] > 0
    assert {"reduction_rms_pct", "reduction_a_w_pct"} <= set(row["centre"])


# --------------------------------------------------------------------------
# design method
# --------------------------------------------------------------------------

def test_design_scenario_quasi_linear_coarse(tmp_path):
    cfg = DM.DesignMethodConfig(alphas={"mb1": (50,), "ngt": (50,)}, excitations=("low_3_25m",),
                                iteration_alphas=(20, 50), n_k=3, k_range=(5e3, 5e4),
                                nonlinear=False, max_iter=3, plots=True)
    res = DM.run(tmp_path, cfg)
    data = json.loads((tmp_path / "design_method.json").read_text())
    assert data["nonlinear"]["used"] is False
    assert "no nonlinear run" in (tmp_path / "design_method.md").read_text()
    for f in ("transfer_mb1.png", "transfer_ngt.png", "kpi_sweep_mb1.png", "alpha_iteration.png"):
        assert (tmp_path / "design" / f).stat().st_size > 1000, f
    rows = {(r["car"], r["alpha"]): r for r in res["tuned_k_pi"]}
    # Table 4.6 alpha 50, X = 1.5 mm: ours 10316 N/m (test_design.py); the study's
    # 10300 within 1 % (it read k_pi from plots and rounded to 100 N/m)
    assert_allclose(rows[("mb1", 50.0)]["k_pi_X_study_N_m"], 10300.0, rtol=1e-2,
                    err_msg="MB1 alpha 50 vs Table 4.6")
    # NGT: 5922 N/m on |z_c/z_0| (test_design.py value, 0.5 % numerical band)
    assert_allclose(rows[("ngt", 50.0)]["k_pi_X_study_N_m"], 5922.0, rtol=5e-3,
                    err_msg="NGT alpha 50")
    # the quasi-linear fixed point is self-consistent: X_out = X_in at the last step
    ql = rows[("mb1", 50.0)]["by_excitation"]["low_3_25m"]["quasi_linear"]
    assert ql["converged"]
    assert_allclose(ql["iterations"][-1]["X_out_m"], ql["iterations"][-1]["X_in_m"],
                    rtol=cfg.x_rtol, err_msg="fixed point")
    sw = res["kpi_sweep"]["mb1"]["by_excitation"]["low_3_25m"]
    assert "nonlinear" not in sw
    assert len(sw["quasi_linear"]["rms_acc_m_s2"]) == len(res["kpi_sweep"]["mb1"]["k_pi_N_m"])
    assert set(res["alpha_iteration"]) == {"mb1", "ngt"}


def test_design_nonlinear_run_matches_linear_conventional():
    # the Exudyn quarter car without FDA is linear: its rms over one 50 s realization
    # must match the frequency-domain rms of the same spectrum. The random-phase
    # realization of 1667 m with 25 m waves scatters by a few %: 10 %
    ok, reason = DM.nonlinear_status()
    if not ok:
        pytest.skip(reason)
    cfg = DM.DesignMethodConfig(duration_s=30.0, settle_s=5.0, seeds=(1,))
    exc = DM.EXCITATIONS[0]
    nl = DM.nonlinear_mean("ngt", None, exc, cfg, DM._Inputs(cfg))
    ql = DM.quasi_linear_stats("ngt", None, exc, cfg.speed)
    assert_allclose(nl["rms_acc_m_s2"], ql["rms_acc_m_s2"], rtol=0.1,
                    err_msg="Exudyn vs linear rms acceleration")


def test_design_cli(capsys):
    assert cli_main(["design", "--car", "mb1", "--alpha", "50"]) == 0
    out = capsys.readouterr().out
    assert "k_pi = 10316 N/m" in out and "study 10300" in out
    assert cli_main(["design", "--alpha", "1"]) == 2
    assert "alpha = 1.0 is not allowed" in capsys.readouterr().err
    assert cli_main(["design", "--amplitude-mm", "0"]) == 2


def test_design_scenario_nonlinear_tiny(tmp_path):
    # the nonlinear path of the scenario end to end, on a tiny grid (6 s runs)
    ok, reason = DM.nonlinear_status()
    if not ok:
        pytest.skip(reason)
    cfg = DM.DesignMethodConfig(alphas={"mb1": (50,)}, excitations=("low_3_150m",),
                                iteration_alphas=(50,), n_k=2, k_range=(5e3, 5e4),
                                duration_s=6.0, settle_s=1.0, seeds=(1,), max_iter=2,
                                plots=False)
    res = DM.run(tmp_path, cfg)
    assert res["nonlinear"]["used"] is True
    row = res["tuned_k_pi"][0]["by_excitation"]["low_3_150m"]
    assert row["nonlinear"]["X_m"] > 0 and row["nonlinear"]["k_pi_N_m"] > 0
    sw = res["kpi_sweep"]["mb1"]["by_excitation"]["low_3_150m"]
    n_k = len(res["kpi_sweep"]["mb1"]["k_pi_N_m"])
    assert len(sw["nonlinear"]["rms_z_m"]) == n_k
    # nonlinear and quasi-linear X at the same k_pi: the same order (the quasi-linear
    # estimate is a harmonic-balance approximation, the run is 5 s of one realization;
    # the full scenario gives 5-10 % apart): rtol 1, i.e. 0 < X_nl < 2 X_ql
    assert_allclose(sw["nonlinear"]["X_m"], sw["quasi_linear"]["X_m"], rtol=1.0,
                    err_msg="X nonlinear vs quasi-linear")
    assert "nonlinear" in res["study_rms"][0]

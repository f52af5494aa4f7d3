"""One full-car run (:mod:`ngt_fullcar.simulate`): outputs, determinism, errors, FMU vs native."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import ngt_fullcar.simulate as sim
from helpers import nrms, run_case
from ngt_fullcar.errors import SimulationError
from ngt_fullcar.parameters import ModelParams
from ngt_fullcar.spec import RunSpec

SUMMARY_KEYS = {"case", "fda", "speed_kmh", "duration_s", "seed", "step_s", "rms_acc_z_m_s2",
                "wz", "max_wheel_force_N", "min_wheel_force_N", "wall_time_s", "software",
                "spec", "key", "schema", "solver", "timing_s"}


def test_summary_and_series_round_trip(tmp_path, short_params):
    r = run_case("case2", "native", short_params)
    assert SUMMARY_KEYS <= set(r.summary)
    for key in ("rms_acc_z_m_s2", "wz", "rms_acc_z_dyn_m_s2"):
        assert set(r.summary[key]) == {"front", "centre", "rear"}
    assert r.summary["speed_kmh"] == pytest.approx(440.0, rel=1e-12)
    assert r.series["wheel_force"].shape[1] == 8 and r.series["fda_s_rel"].shape[1] == 4
    r.save(tmp_path)
    back = sim.RunResult.load(tmp_path)
    assert back.summary == json.loads(json.dumps(r.summary))
    for k, v in r.series.items():
        assert_allclose(back.series[k], v, rtol=0, atol=0, err_msg=k)
    # the spec in the summary rebuilds the run
    # the summary says exactly what ran: its spec and parameters give its key back
    assert RunSpec.from_dict({**r.summary["spec"], "params": r.summary["params"]}).key() \
        == r.summary["key"]
    assert "params" not in r.summary["spec"], "the parameters are written once"


def test_rms_in_the_summary_is_the_rms_of_the_series(short_params):
    """The summary's numbers against the series they come from (independent arithmetic)."""
    r = run_case("case1", "native", short_params)
    t = r.series["t"]
    window = t >= 0.1 * 6.0 - 1e-12
    for p in ("front", "centre", "rear"):
        a = r.series[f"acc_z_{p}"][window]
        assert_allclose(r.summary["rms_acc_z_m_s2"][p], np.sqrt(np.sum(a * a) / a.size),
                        rtol=1e-12, err_msg=p)
    wf = r.series["wheel_force"][window]
    assert_allclose(r.summary["max_wheel_force_N"], wf.max(), rtol=0)
    assert_allclose(r.summary["fda_max_s_rel_m"], np.abs(r.series["fda_s_rel"][window]).max(), rtol=0)
    assert r.summary["evaluation_window_s"][0] == pytest.approx(0.6, abs=2e-3)


def test_nan_excitation_gives_clear_error(monkeypatch, short_params):
    real = sim.RailInputs.block

    def poisoned(self, k0, k1, rates=False):
        b = real(self, k0, k1, rates)
        if k0 <= 2400 < k1:
            b[2400 - k0, 3] = np.nan
        return b
    monkeypatch.setattr(sim.RailInputs, "block", poisoned)
    with pytest.raises(SimulationError, match=r"not finite at t = 3\.0000 s"):
        run_case("baseline", params=short_params)


def test_same_seed_gives_bit_identical_summary():
    p = ModelParams.from_dict({"run": {"duration": 6.0, "seed": 4}})
    a = run_case("case4", "native", p, keep_series=False).summary
    b = run_case("case4", "native", p, keep_series=False).summary
    for k in ("rms_acc_z_m_s2", "rms_acc_z_dyn_m_s2", "wz", "max_wheel_force_N", "fda_max_s_rel_m"):
        assert a[k] == b[k], k  # bit-identical: same track, same deterministic solver


def test_fmu_matches_native_short_full_car():
    """The short cross-check; the full one is scenarios/fmu_vs_native.py."""
    p = ModelParams.from_dict({"run": {"duration": 8.0}})
    nat = run_case("case5", "native", p)
    fmu = run_case("case5", "fmu", p)
    for pos in ("front", "centre", "rear"):
        # the bounds: rms within 0.5 %, Wz within 0.01, time histories within 2 %
        assert_allclose(fmu.summary["rms_acc_z_m_s2"][pos], nat.summary["rms_acc_z_m_s2"][pos],
                        rtol=5e-3, err_msg=f"rms {pos}")
        assert abs(fmu.summary["wz"][pos] - nat.summary["wz"][pos]) < 0.01
        assert nrms(nat.series[f"acc_z_{pos}"], fmu.series[f"acc_z_{pos}"]) < 0.02


def test_a_run_frees_its_exudyn_system(monkeypatch, short_params):
    """The pre-step function refers back to the system that holds it, a cycle through C++
    that Python's garbage collector cannot break: a worker running hundreds of runs grew
    by ~9 MB per 10 s simulated until the run released its system (found in the
    optimization's verification, 2.4 GB per worker after 5 minutes)."""
    built = []
    orig = sim.build_full_car

    def capture(*a, **kw):
        built.append(orig(*a, **kw))
        return built[-1]
    monkeypatch.setattr(sim, "build_full_car", capture)
    res = run_case("case5", params=short_params, keep_series=False)
    assert res.summary["rms_acc_z_m_s2"]["centre"] > 0
    assert built[0].sc.NumberOfSystems() == 0, "the run left its Exudyn system alive"

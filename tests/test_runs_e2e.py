"""End-to-end runs: the CLI, Table 5.2 smoke run, sweeps (resume, Dask), determinism."""

import json
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ngt_fullcar.cli import main
from ngt_fullcar.parameters import ModelParams, ParameterError, VehicleParams
from ngt_fullcar.simulate import SimulationError, run_case
from ngt_fullcar.sweep import Cache, Task, run_tasks

SHORT = ["--duration-s", "6"]
SUMMARY_KEYS = {"case", "fda", "speed_kmh", "duration_s", "seed", "step_s", "rms_acc_z_m_s2",
                "wz", "max_wheel_force_N", "min_wheel_force_N", "wall_time_s", "software"}


def test_run_cli_writes_outputs(tmp_path, capsys):
    out = tmp_path / "c2"
    assert main(["run", "--case", "2", "--fda", "native", *SHORT, "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(s)
    for key in ("rms_acc_z_m_s2", "wz", "rms_acc_z_dyn_m_s2"):
        assert set(s[key]) == {"front", "centre", "rear"}
    assert s["case"] == "case2" and s["fda"] == "native" and s["speed_kmh"] == pytest.approx(440)
    for f in ("timeseries.npz", "floor_acceleration.png", "floor_acceleration_psd.png"):
        assert (out / f).stat().st_size > 1000, f
    with np.load(out / "timeseries.npz") as z:
        assert z["acc_z_centre"].shape == z["t"].shape
        assert z["wheel_force"].shape[1] == 8 and z["fda_s_rel"].shape[1] == 4
    assert "Wz" in capsys.readouterr().out


@pytest.mark.parametrize("argv, needle", [
    (["run", "--case", "7"], "case"),
    (["run", "--duration-s", "0"], "duration"),
    (["run", "--speed-kmh", "-1"], "speed"),
    (["run", "--lambda-min-m", "200"], "lambda_min"),
    (["table52", "--seeds", "0"], "seeds"),
    (["sweep", "--set", "fda.k_pi"], "--set"),
    (["sweep", "--set", "fda.kpi=1,2"], "k_pi"),
])
def test_cli_bad_input_one_line_exit_2(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def test_cli_toml_unknown_key_and_nonphysical(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle]\nm_carbdy = 40000.0\n")
    assert main(["run", "--params", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "m_carbdy" in err and "m_carbody" in err  # names the key and suggests the right one
    bad.write_text("[vehicle]\nk_secondary = -1.0\n")
    assert main(["run", "--params", str(bad)]) == 2
    assert "k_secondary" in capsys.readouterr().err


def test_cli_subprocess_no_traceback():
    r = subprocess.run([sys.executable, "-m", "ngt_fullcar", "run", "--case", "nine"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("field, value", [("m_carbody", 0.0), ("k_primary", -5.0),
                                          ("c_secondary", float("nan"))])
def test_nonphysical_parameters_rejected(field, value):
    with pytest.raises(ParameterError, match=field):
        VehicleParams(**{field: value})


def test_nan_excitation_gives_clear_error_and_no_summary(tmp_path, monkeypatch):
    import ngt_fullcar.simulate as sim
    real = sim.rail_inputs

    def poisoned(*a, **k):
        t, h, r, exc = real(*a, **k)
        h[len(t) // 2, 3] = np.nan
        return t, h, r, exc
    monkeypatch.setattr(sim, "rail_inputs", poisoned)
    with pytest.raises(SimulationError, match="non-finite"):
        sim.run_case("baseline", params=ModelParams.from_dict({"run": {"duration": 6.0}}))


def test_same_seed_gives_bit_identical_summary():
    p = ModelParams.from_dict({"run": {"duration": 6.0, "seed": 4}})
    a = run_case("case4", "native", params=p, keep_series=False).summary
    b = run_case("case4", "native", params=p, keep_series=False).summary
    for k in ("rms_acc_z_m_s2", "rms_acc_z_dyn_m_s2", "wz", "max_wheel_force_N", "fda_max_s_rel_m"):
        assert a[k] == b[k], k  # bit-identical: same track, same deterministic solver


def test_fmu_matches_native_short_full_car():
    """The short CI cross-check; the full one is scenarios/fmu_vs_native.py."""
    p = ModelParams.from_dict({"run": {"duration": 8.0}})
    nat = run_case("case5", "native", params=p)
    fmu = run_case("case5", "fmu", params=p)
    for pos in ("front", "centre", "rear"):
        # issue 5: rms within 0.5 %, Wz within 0.01
        assert_allclose(fmu.summary["rms_acc_z_m_s2"][pos], nat.summary["rms_acc_z_m_s2"][pos],
                        rtol=5e-3, err_msg=f"rms {pos}")
        assert abs(fmu.summary["wz"][pos] - nat.summary["wz"][pos]) < 0.01
        x, y = nat.series[f"acc_z_{pos}"], fmu.series[f"acc_z_{pos}"]
        assert np.sqrt(np.mean((x - y) ** 2) / np.mean(x ** 2)) < 0.02


def _tasks(n):
    p = ModelParams.from_dict({"run": {"duration": 6.0}})
    return [Task("case1", "native", ModelParams.from_dict({"run": {"seed": s}}, p))
            for s in range(1, n + 1)]


def test_sweep_resumes_without_recomputing(tmp_path):
    cache = Cache(tmp_path / "cache")
    tasks = _tasks(3)
    res = run_tasks(tasks, cache, jobs=1, progress=False, max_new=1)  # "interrupted" after one
    assert sum(r is not None for r in res) == 1
    done = sorted(p.name for p in (tmp_path / "cache").iterdir())
    first = (tmp_path / "cache" / done[0] / "summary.json").stat().st_mtime_ns
    res = run_tasks(tasks, cache, jobs=2, progress=False)
    assert all(r is not None for r in res)
    assert len(list((tmp_path / "cache").iterdir())) == 3
    assert (tmp_path / "cache" / done[0] / "summary.json").stat().st_mtime_ns == first
    # all cached: nothing runs, results come back
    assert all(r is not None for r in run_tasks(tasks, cache, jobs=2, progress=False))
    # a changed parameter is a new run
    changed = Task("case1", "native", ModelParams.from_dict({"vehicle": {"c_secondary": 14000.0}},
                                                            tasks[0].params))
    assert changed.key != tasks[0].key and not cache.has(changed)


def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        res = run_tasks(_tasks(2), Cache(tmp_path / "c"), scheduler=client, progress=False)
    ref = run_case("case1", "native", params=_tasks(2)[1].params, keep_series=False).summary
    assert res[1].summary["rms_acc_z_m_s2"] == ref["rms_acc_z_m_s2"]


def test_table52_smoke_and_report_rebuild(tmp_path):
    from ngt_fullcar.studies.table52 import run_table52
    out, cache = tmp_path / "results", tmp_path / "cache"
    an = run_table52(out, seeds=2, duration_s=6.0, modes=("native", "fmu"), jobs=2,
                     cache_dir=cache, progress=False)
    assert len(an["rows"]) == 11 and an["seeds"] == [1, 2]
    data = json.loads((out / "table_5_2.json").read_text())
    assert {"meta", "rows", "stats", "seeds", "ranking"} <= set(data)
    row = data["rows"][1]
    for k in ("rms_acc_z_m_s2", "rms_acc_z_dyn_m_s2", "wz", "reduction_pct", "n_mv_vertical",
              "study_rms_acc_z_m_s2", "diff_rms_acc_z_m_s2", "rms_acc_z_front_m_s2"):
        assert k in row, k
    st = data["stats"]["case2/native"]
    assert st["n_seeds"] == 2 and np.isfinite(st["reduction_ci95_pct"])
    md = (out / "table_5_2.md").read_text()
    assert md.count("| case") >= 2 and "95 % CI" in md
    assert (out / "table_5_2.csv").read_text().count("\n") == 12
    html = (out / "report" / "index.html").read_text()
    assert "reductions.png" in html and "case5 (fmu)" in html
    assert (out / "report" / "case2_native_fda.png").exists()
    # rebuild from the stored runs
    assert main(["report", str(cache), "--out", str(tmp_path / "again")]) == 0
    assert (tmp_path / "again" / "report" / "index.html").exists()

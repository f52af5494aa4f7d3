"""The command line: every command's outputs, and one-line errors with exit 2."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ngt_fullcar import comfort
from ngt_fullcar.cli import main
from ngt_fullcar.parameters import TrackParams
from ngt_fullcar.track import band_variance, layout, rail_irregularities

ROOT = Path(__file__).resolve().parents[1]


def _read_csv(path):
    header = path.read_text().splitlines()[0].split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1)


def test_track_writes_profile_equal_to_the_runs(tmp_path):
    out = tmp_path / "profile.csv"
    rc = main(["track", "--psd", "vertical-high", "--length-m", "3000", "--dx-m", "0.1",
               "--lambda-min-m", "3", "--lambda-max-m", "150", "--seed", "1", "--out", str(out)])
    assert rc == 0
    header, data = _read_csv(out)
    assert header == ["x_m", "z_m"]
    assert data.shape == (30001, 2)
    irr = rail_irregularities(TrackParams(), 1)  # what a simulation with seed 1 uses
    # CSV holds 10 significant digits: relative 1e-9 of the values
    assert_allclose(data[:, 1], irr.vertical[:30001], rtol=1e-8, atol=1e-14,
                    err_msg="CSV profile vs the excitation's vertical irregularity")
    # 3 km holds ~20 waves of 150 m: the std scatters ~10 % around the band's target
    assert_allclose(np.std(data[:, 1]), np.sqrt(band_variance("vertical-high", 3, 150)),
                    rtol=0.15, err_msg="std of the written profile")


def test_track_rails_layout_and_plot(tmp_path):
    out, png = tmp_path / "rails.csv", tmp_path / "rails.png"
    rc = main(["track", "--rails", "--layout", "test-track-3", "--length-m", "2000",
               "--out", str(out), "--plot", str(png)])
    assert rc == 0
    header, data = _read_csv(out)
    assert header == ["x_m", "z_left_m", "z_right_m", "z_design_m", "cant_m", "curvature_1_m",
                      "vertical_curvature_1_m"]
    lay = layout("test-track-3")
    # written with 10 significant digits
    assert_allclose(data[:, 4], lay.cant(data[:, 0]), rtol=1e-8, atol=1e-15, err_msg="cant column")
    assert_allclose(data[:, 6].min(), -0.01 / 1200, rtol=1e-8, err_msg="crest vertical curvature")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert png.stat().st_size > 20000


def test_track_layout_table_printed(capsys):
    assert main(["track", "--layout", "test-track-3"]) == 0
    text = capsys.readouterr().out
    assert "curve left R 8500" in text and "vertical curve (sag)" in text
    starts = [float(line.split()[0]) for line in text.splitlines()[3:]]
    lengths = [float(line.split()[1]) for line in text.splitlines()[3:]]
    # the table's rows tile the layout: exact integers
    assert_allclose(np.sum(lengths), 13000.0, rtol=0, err_msg="section lengths add up")
    assert_allclose(starts[1:], np.cumsum(lengths)[:-1], rtol=0, err_msg="rows are contiguous")


@pytest.mark.parametrize("argv, flag", [
    (["--lambda-min-m", "150", "--lambda-max-m", "3"], "--lambda-min-m"),
    (["--psd", "vertical-hihg"], "--psd"),
    (["--length-m", "-5"], "--length-m"),
    (["--dx-m", "2"], "--dx-m"),
])
def test_track_bad_input_exit_2_one_line(tmp_path, capsys, argv, flag):
    rc = main(["track", *argv, "--out", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and flag in err, err
    assert not (tmp_path / "x.csv").exists()


def _write_accel_csv(path, fs=500.0, T=20.0, nan_at=None):
    t = np.arange(0, T, 1 / fs)
    az = 0.3 * np.sin(2 * np.pi * 4.0 * t)
    ay = 0.1 * np.sin(2 * np.pi * 1.5 * t)
    rows = ["t,az,ay"] + [f"{a:.6f},{b:.9e},{c:.9e}" for a, b, c in zip(t, az, ay)]
    if nan_at is not None:
        rows[nan_at] = rows[nan_at].rsplit(",", 1)[0] + ",nan"
    path.write_text("\n".join(rows) + "\n")
    return t, az, ay


def test_comfort_table_and_json(tmp_path, capsys):
    csv_path, js = tmp_path / "acc.csv", tmp_path / "c.json"
    t, az, _ = _write_accel_csv(csv_path)
    rc = main(["comfort", str(csv_path), "--time-column", "t", "--columns", "az",
               "--json", str(js)])
    assert rc == 0
    out = capsys.readouterr().out
    assert "az" in out and "Wz" in out
    res = json.loads(js.read_text())
    # same function, data written with 10 digits: 1e-6
    assert_allclose(res["az"]["wz"], comfort.wz(az, 500.0), rtol=1e-6, err_msg="Wz via CLI")
    # Wz of the 4 Hz sinusoid: the 0.5 % of the sinusoid test
    assert_allclose(res["az"]["wz"], 4.42 * (comfort.sperling_b(4.0) * 0.3 / np.sqrt(2)) ** 0.3,
                    rtol=0.005, err_msg="Wz of 0.3 m/s^2 at 4 Hz")
    for key in ("rms_m_s2", "a_w_rms_m_s2", "wz", "a_p95_m_s2", "n_mv_1axis", "cc_max_m_s2"):
        assert key in res["az"]


def test_comfort_lateral_all_columns(tmp_path, capsys):
    csv_path = tmp_path / "acc.csv"
    _, _, ay = _write_accel_csv(csv_path)
    js = tmp_path / "c.json"
    assert main(["comfort", str(csv_path), "--direction", "lateral", "--json", str(js)]) == 0
    res = json.loads(js.read_text())
    assert set(res) == {"az", "ay"}
    assert_allclose(res["ay"]["wz"], comfort.wz(ay, 500.0, "lateral"), rtol=1e-6,
                    err_msg="lateral Wz via CLI")


@pytest.mark.parametrize("case", ["nan", "missing"])
def test_comfort_bad_column_exit_2(tmp_path, capsys, case):
    csv_path = tmp_path / "acc.csv"
    _write_accel_csv(csv_path, nan_at=100 if case == "nan" else None)
    cols = "ay" if case == "nan" else "az,accel_x"
    rc = main(["comfort", str(csv_path), "--columns", cols])
    err = capsys.readouterr().err
    assert rc == 2
    assert len(err.strip().splitlines()) == 1
    assert ("'ay'" in err and "NaN" in err) if case == "nan" else "'accel_x'" in err, err


def test_comfort_too_coarse_sampling_exit_2(tmp_path, capsys):
    csv_path = tmp_path / "acc.csv"
    _write_accel_csv(csv_path, fs=100.0)
    assert main(["comfort", str(csv_path), "--columns", "az"]) == 2
    err = capsys.readouterr().err
    assert "fs" in err and "160" in err


@pytest.mark.slow
def test_subprocess_missing_column_no_traceback(tmp_path):
    csv_path = tmp_path / "acc.csv"
    _write_accel_csv(csv_path, T=6.0)
    p = subprocess.run([sys.executable, "-m", "ngt_fullcar", "comfort", str(csv_path),
                        "--columns", "nope"], cwd=ROOT, capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines() == [p.stderr.strip()] and "'nope'" in p.stderr


def test_help_texts_explain_units(capsys):
    for cmd in ("track", "comfort"):
        assert main([cmd, "--help"]) == 0  # argparse exits 0 after printing the help
    text = capsys.readouterr().out
    assert "[m]" in text and "m/s^2" in text and "default" in text


# --------------------------------------------------------------------------
# run, table52, sweep: outputs and one-line errors
# --------------------------------------------------------------------------

def test_run_cli_writes_outputs(tmp_path, capsys):
    out = tmp_path / "c2"
    assert main(["run", "--case", "2", "--fda", "native", "--duration-s", "6", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["case"] == "case2" and s["fda"] == "native"
    assert s["params"]["run"]["duration"] == 6.0
    for f in ("timeseries.npz", "floor_acceleration.png", "floor_acceleration_psd.png"):
        assert (out / f).stat().st_size > 1000, f
    with np.load(out / "timeseries.npz") as z:
        assert z["acc_z_centre"].shape == z["t"].shape
        # the sensors' real rate: 500 Hz asked, 1.25 ms steps: every 2 steps, 400 Hz
        assert_allclose(1 / np.median(np.diff(z["t"])), 400.0, rtol=1e-9)
    printed = capsys.readouterr().out
    assert "Wz" in printed
    assert s["output_rate_hz"] == 400.0
    assert ("note: the sensors write at 400 Hz, every 2 steps of 1.25 ms "
            "(run.output_rate = 500 Hz is not a whole number of steps)") in printed


@pytest.mark.parametrize("argv, needle", [
    (["run", "--case", "7"], "case"),
    (["run", "--duration-s", "0"], "--duration-s"),
    (["run", "--speed-kmh", "-1"], "--speed-kmh"),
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


@pytest.mark.slow
def test_cli_subprocess_no_traceback():
    r = subprocess.run([sys.executable, "-m", "ngt_fullcar", "run", "--case", "nine"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_table52_honours_run_settings_of_the_params_file(tmp_path):
    """The old bug: table52's flag defaults overrode [run] speed and duration of the file."""
    from ngt_fullcar.cli import build_parser
    from ngt_fullcar.commands.table52_cmd import config_from_args
    f = tmp_path / "p.toml"
    f.write_text("[run]\nspeed = 100.0\nduration = 30.0\n[fda]\nk_pi = 5e4\n")
    cfg = config_from_args(build_parser().parse_args(["table52", "--params", str(f)]))
    assert cfg.params.run.speed == 100.0 and cfg.params.run.duration == 30.0
    assert cfg.fda("case3").k_pi == 5e4 and cfg.fda("case3").stroke == 0.73
    cfg = config_from_args(build_parser().parse_args(
        ["table52", "--params", str(f), "--speed-kmh", "400"]))
    assert cfg.params.run.speed == pytest.approx(400 / 3.6, rel=1e-15)   # the flag wins
    assert cfg.params.run.duration == 30.0


@pytest.mark.parametrize("argv, needle", [
    (["run", "--case", "9"], "case"),
    (["table52", "--modes", "native,magic"], "magic"),
    (["sweep", "--set", "vehicle.nothing=1,2"], "nothing"),
    (["report", "/nonexistent/table_5_2.json"], "does not exist"),
    (["results", "--only", "everything"], "everything"),
    (["track", "--psd", "vertical-medium"], "vertical-medium"),
    (["comfort", "/nonexistent.csv"], "does not exist"),
    (["fmu", "build", "--out", "x.zip"], ".fmu"),
    (["fmu", "check", "/nonexistent.fmu"], "does not exist"),
    (["quarter", "--car", "bus"], "bus"),
    (["design", "--alpha", "0.5"], "alpha"),
    (["bench", "--setups", "warp"], "warp"),
])
def test_every_command_answers_bad_input_in_one_line(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ngt-fullcar") and needle in err[0], err


def test_quarter_speaks_the_common_flags_and_keeps_the_old_ones(capsys):
    """--jobs, --out and --preset; the earlier --workers, --out-dir, --fda PRESET and
    --json still set the same options for one release, each with a warning."""
    from ngt_fullcar.cli import build_parser
    p = build_parser("quarter")
    new = p.parse_args(["quarter", "tables", "--jobs", "3", "--out", "x", "--preset", "none"])
    assert (new.jobs, new.out, new.preset) == (3, "x", "none")
    assert capsys.readouterr().err == ""
    old = p.parse_args(["quarter", "tables", "--workers", "3", "--out-dir", "x", "--fda", "none",
                        "--json", "q.json"])
    assert (old.jobs, old.out, old.preset, old.json) == (3, "x", "none", "q.json")
    err = capsys.readouterr().err.splitlines()
    assert [ln.split("warning: ")[1] for ln in err] == [
        "--workers is deprecated, use --jobs", "--out-dir is deprecated, use --out",
        "--fda is deprecated, use --preset", "--json is deprecated, use --out DIR"]
    usage = p._subparsers._group_actions[0].choices["quarter"].format_usage()
    assert "--jobs" in usage and "--workers" not in usage and "--out-dir" not in usage

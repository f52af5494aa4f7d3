"""Parameter sets (:mod:`ngt_fullcar.parameters`, :mod:`ngt_fullcar.paramtools`): values,
ranges, strict types, TOML files."""

import math

import pytest
from numpy.testing import assert_allclose

from ngt_fullcar import reference
from ngt_fullcar.errors import ParameterError
from ngt_fullcar.fda import FDAParams
from ngt_fullcar.parameters import (ContactParams, ModelParams, RunSettings, SolverParams,
                                    TrackModelParams, TrackParams, VehicleParams, load_toml)
from ngt_fullcar.paramtools import read_toml


def test_vehicle_defaults_are_table_4_10_multiplied_out():
    v, q = VehicleParams(), reference.NGT_QUARTER
    # one quarter of the car (Table 4.10): 4 quarters of car body, 2 bogie halves per
    # bogie, one wheelset per quarter; per-wheel primary values are half a quarter's
    assert v.m_carbody == 4 * q["m_c"] == 48000.0
    assert v.m_bogie == 2 * q["m_b"] == 5388.0
    assert v.m_wheelset == q["m_w"] == 916.0
    assert v.k_primary == q["k_p"] / 2 == 2.0e6
    assert v.c_primary == q["c_p"] / 2 == 62000.0
    assert v.k_secondary == q["k_s"] == 3.54e5 and v.c_secondary == q["c_s"] == 13035.0
    assert v.total_mass == 48000 + 2 * 5388 + 4 * 916
    assert v.wheelset_x == (10.75, 8.25, -8.25, -10.75)


def test_track_model_b_defaults_are_table_4_4():
    t = TrackModelParams()
    assert (t.m_rail, t.m_sleeper, t.i_sleeper_roll, t.m_ballast) == (20.0, 690.0, 300.0, 15000.0)
    assert (t.k_sleeper_support, t.c_sleeper_support) == (115e6, 1.7e6)
    assert (t.k_ballast_support, t.c_ballast_support) == (5.6e9, 2.0e6)


@pytest.mark.parametrize("section, key, value, needle", [
    ("vehicle", "k_secondary", True, "must be a number"),          # a bool is not a number
    ("track", "geometry", "false", "must be true or false"),        # a string is not a bool
    ("track", "geometry", 0, "must be true or false"),              # nor is a number
    ("run", "seed", 2.5, "must be an integer"),
    ("run", "seed", True, "must be an integer"),
    ("track", "psd_vertical", 3, "must be a string"),
    ("vehicle", "m_carbody", float("inf"), "finite"),
    ("vehicle", "m_carbody", "48000", "must be a number"),
    ("solver", "modified_newton", 1, "must be true or false"),
])
def test_values_of_the_wrong_type_are_rejected(section, key, value, needle):
    with pytest.raises(ParameterError, match=needle) as err:
        ModelParams.from_dict({section: {key: value}})
    assert f"{section}.{key}" in str(err.value)


def test_integral_float_is_an_integer_and_int_a_float():
    p = ModelParams.from_dict({"run": {"seed": 3.0, "duration": 20}})
    assert p.run.seed == 3 and isinstance(p.run.seed, int)
    assert p.run.duration == 20.0 and isinstance(p.run.duration, float)


def test_unknown_key_suggests_the_known_one():
    with pytest.raises(ParameterError, match=r"did you mean vehicle\.'m_carbody'"):
        ModelParams.from_dict({"vehicle": {"m_carbdy": 1.0}})
    with pytest.raises(ParameterError, match="unknown parameter 'vehicel'"):
        ModelParams.from_dict({"vehicel": {}})


@pytest.mark.parametrize("cls, field, value", [
    (VehicleParams, "m_carbody", 0.0), (VehicleParams, "k_primary", -5.0),
    (VehicleParams, "c_secondary", float("nan")), (TrackModelParams, "m_ballast", -1.0),
    (ContactParams, "c_contact", -1.0), (SolverParams, "spectral_radius", 1.5),
    (RunSettings, "eval_fraction", 0.0), (TrackParams, "lambda_max", 2.0),
])
def test_nonphysical_values_rejected(cls, field, value):
    with pytest.raises(ParameterError, match=field):
        cls(**{field: value})


@pytest.mark.parametrize("changes, needle", [
    ({"solver": {"step": 0.008}}, "solver.step"),            # sensors below 160 Hz
    ({"run": {"duration": 3.0}}, "run.duration"),            # no 5 s comfort block
    ({"run": {"duration": 0.005}}, "run.duration"),          # fewer than 10 steps
    ({"solver": {"step": 0.007}, "run": {"output_rate": 200.0}}, "solver.step"),
])
def test_cross_checks_name_the_parameter_before_any_computing(changes, needle):
    with pytest.raises(ParameterError, match=needle):
        ModelParams.from_dict(changes)


def test_toml_every_section_reaches_the_parameters(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("[vehicle]\nc_secondary = 14000.0\n[track_model]\nm_ballast = 16000.0\n"
                 "[contact]\nk_contact = 1.4e9\n[track]\nlambda_max = 70.0\n"
                 "[solver]\nspectral_radius = 0.7\n[run]\nspeed = 100.0\n[fda]\nk_pi = 5e4\n")
    p = load_toml(f, ModelParams(fda=FDAParams()))
    assert (p.vehicle.c_secondary, p.track_model.m_ballast, p.contact.k_contact) == (14000.0, 16000.0, 1.4e9)
    assert (p.track.lambda_max, p.solver.spectral_radius, p.run.speed, p.fda.k_pi) == (70.0, 0.7, 100.0, 5e4)
    with pytest.raises(ParameterError, match="needs a case with an FDA"):
        load_toml(f)          # [fda] on the baseline


@pytest.mark.parametrize("content, needle", [
    (b"\x89PNG\r\n\x1a\n\x00\x00binary", "not UTF-8 text"),
    (b"[vehicle\nm = 1", "not valid TOML"),
])
def test_bad_toml_files_are_one_line_errors(tmp_path, content, needle):
    f = tmp_path / "bad.toml"
    f.write_bytes(content)
    with pytest.raises(ParameterError, match=needle):
        read_toml(f)
    with pytest.raises(ParameterError, match="does not exist"):
        read_toml(tmp_path / "none.toml")
    with pytest.raises(ParameterError, match="is a folder"):
        read_toml(tmp_path)


def test_speed_default_is_440_kmh():
    assert math.isclose(RunSettings().speed * 3.6, reference.SPEED_KMH, rel_tol=1e-15)


def test_bogie_inertias_are_the_box_formula_in_decimals():
    """The bogie frame's inertias, written as exact decimals, are m (a^2 + b^2) / 12 of a
    5388 kg frame of 3.4 x 2.2 x 0.6 m (the stated assumption), within 1e-15."""
    from ngt_fullcar.parameters import LateralParams, VehicleParams
    m = 2 * 2694.0
    v, lt = VehicleParams(), LateralParams()
    assert_allclose([v.i_bogie_roll, v.i_bogie_pitch, lt.i_bogie_yaw],
                    [m * (2.2 ** 2 + 0.6 ** 2) / 12, m * (3.4 ** 2 + 0.6 ** 2) / 12,
                     m * (3.4 ** 2 + 2.2 ** 2) / 12], rtol=1e-15)
    assert (repr(v.i_bogie_roll), repr(v.i_bogie_pitch), repr(lt.i_bogie_yaw)) == \
        ("2334.8", "5352.08", "7363.6"), "no float noise in summary.json"

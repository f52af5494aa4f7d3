"""The Table 5.1 FDAs in the car in 3-D (studies/combined_3d.py)."""

from __future__ import annotations

import pytest
from numpy.testing import assert_allclose

from ngt_fullcar.errors import ParameterError
from ngt_fullcar.studies import combined_3d as C


def test_change_is_per_seed_and_signed():
    """-10 % and -20 % on two seeds: mean -15 %, the t interval 12.706 x 7.07 / sqrt(2)."""
    d = C._change([1.0, 2.0], [0.9, 1.6])
    assert_allclose(d["mean_pct"], -15.0, rtol=1e-12)
    assert_allclose(d["ci95_pct"], 12.706204736 * 7.0710678 / 2 ** 0.5, rtol=1e-6)


def test_config_needs_the_baseline():
    with pytest.raises(ParameterError, match="baseline"):
        C.CombinedConfig(cases=("case5",))


@pytest.mark.slow
def test_case5_in_the_3d_car_keeps_its_vertical_benefit(tmp_path):
    """Case 5 on Test Track 3 at 440 km/h (20 s, seed 1) in the car in 3-D on S1002:
    the dynamic vertical rms falls by 8-17 %, around the vertical model's 12.5 % of
    Table 5.2 (100 s, seed 1), and the lateral rms moves by less than 5 % (the FDAs act
    vertically; the car's roll couples them only weakly to the lateral floor motion)."""
    from ngt_fullcar.runner import Runner
    cfg = C.CombinedConfig(cases=("baseline", "case5"), speeds_kmh=(440.0,), seeds=1,
                           duration_s=20.0)
    res = C.compute(cfg, Runner(str(tmp_path / "cache"), 2, None))
    row = next(r for r in res["rows"] if r["case"] == "case5")
    assert -17.0 < row["change_z"]["mean_pct"] < -8.0
    assert abs(row["change_y"]["mean_pct"]) < 5.0

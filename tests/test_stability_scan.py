"""The speed scan of :func:`ngt_fullcar.stability.linear_stability`, on eigenvalues with
known crossings.

The car's eigenvalues are replaced by analytic functions of the speed whose real parts
change sign at known speeds, so that the scan's bracketing, Brent's refinement, the
unstable ranges and the least damped eigenvalue per body kind have exact answers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ngt_fullcar import stability as S
from ngt_fullcar.constants import KMH


def _fake(real_of_v, freq_hz=5.0):
    """An ``eigen`` whose least damped mode (a bogie mode of ``freq_hz``) has the real
    part ``real_of_v(v)``; a well damped wheelset mode and a real (non-oscillating)
    car-body root beside it."""
    def eigen(veh, speed):
        lam = np.array([real_of_v(speed) + 2j * math.pi * freq_hz, -3.0 + 2j * math.pi * 8.0,
                        -5.0 + 0j])
        order = np.argsort(-lam.real)
        labels = np.array(["bogie", "wheelset", "carbody"])[order].tolist()
        return S.Eigen(speed, lam[order], np.eye(3)[:, order], labels,
                       ["wheelset", "bogie", "carbody"], np.eye(3)[order])
    return eigen


def test_crossings_are_refined_to_the_tolerance(monkeypatch):
    """Unstable between 100 and 200 km/h (a parabola in the speed): the range and the
    critical speed to 1e-6 relative on a coarse grid of 7 speeds, the frequency of the
    crossing mode, its kind, and the ranges in km/h in to_dict."""
    v1, v2 = 100 / KMH, 200 / KMH
    monkeypatch.setattr(S, "eigen", _fake(lambda v: (v - v1) * (v2 - v)))
    r = S.linear_stability(None, 300 / KMH, 20 / KMH, n=7, tol=1e-8)
    assert_allclose(r.critical_speed, v1, rtol=1e-6)
    assert len(r.unstable_ranges) == 1
    assert_allclose(r.unstable_ranges[0], [v1, v2], rtol=1e-6)
    assert r.frequency_hz == pytest.approx(5.0, rel=1e-12) and r.mode == "bogie"
    d = r.to_dict()
    assert_allclose(d["critical_speed_kmh"], 100.0, rtol=1e-6)
    assert_allclose(d["unstable_ranges_kmh"], [[100.0, 200.0]], rtol=1e-6)
    assert d["hunting_frequency_hz"] == pytest.approx(5.0) and d["mode"] == "bogie"


def test_default_tolerance_is_fine(monkeypatch):
    """With the default tolerance the crossing is found to 1e-4 relative."""
    v1 = 123.4 / KMH
    monkeypatch.setattr(S, "eigen", _fake(lambda v: v - v1))
    r = S.linear_stability(None, 300 / KMH, 20 / KMH, n=5)
    assert_allclose(r.critical_speed, v1, rtol=1e-4)
    assert r.unstable_ranges[0][1] is None          # still unstable at the top
    assert r.to_dict()["unstable_ranges_kmh"][0][1] is None


def test_a_crossing_in_the_last_interval(monkeypatch):
    """The crossing between the last two scan speeds is not missed."""
    v1 = 295 / KMH
    monkeypatch.setattr(S, "eigen", _fake(lambda v: v - v1))
    r = S.linear_stability(None, 300 / KMH, 20 / KMH, n=8)
    assert_allclose(r.critical_speed, v1, rtol=1e-4)


def test_unstable_from_the_bottom_of_the_scan(monkeypatch):
    """Unstable at the lowest speed and stable above 50 km/h: the range starts at v_min."""
    v_min, v1 = 20 / KMH, 50 / KMH
    monkeypatch.setattr(S, "eigen", _fake(lambda v: v1 - v))
    r = S.linear_stability(None, 300 / KMH, v_min, n=6)
    assert_allclose(r.critical_speed, v_min, rtol=1e-12)
    assert_allclose(r.unstable_ranges[0], [v_min, v1], rtol=1e-4)


def test_touching_zero_is_a_range_of_no_width(monkeypatch):
    """A real part of exactly zero at one scan speed and negative elsewhere: Re >= 0 is
    unstable, so the scan reports a range that opens and closes at that speed."""
    grid = np.linspace(20 / KMH, 300 / KMH, 5)
    monkeypatch.setattr(S, "eigen", _fake(lambda v: 0.0 if v == grid[2] else -1.0))
    r = S.linear_stability(None, 300 / KMH, 20 / KMH, n=5)
    assert_allclose(r.critical_speed, grid[2], rtol=1e-12)
    assert len(r.unstable_ranges) == 1
    assert_allclose(r.unstable_ranges[0], [grid[2], grid[2]], rtol=1e-12)
    monkeypatch.setattr(S, "eigen", _fake(lambda v: -1e-12))
    r = S.linear_stability(None, 300 / KMH, 20 / KMH, n=5)
    assert r.critical_speed is None and r.unstable_ranges == [] and r.mode is None


def test_least_damped_per_kind(monkeypatch):
    """The least damped oscillating eigenvalue of each kind at every scan speed; the real
    car-body root (no imaginary part) is not an oscillation, so the car body has none."""
    monkeypatch.setattr(S, "eigen", _fake(lambda v: -0.5))
    r = S.linear_stability(None, 300 / KMH, 20 / KMH, n=4)
    assert_allclose(r.least_damped["bogie"], [-0.5 + 2j * math.pi * 5.0] * 4)
    assert_allclose(r.least_damped["wheelset"], [-3.0 + 2j * math.pi * 8.0] * 4)
    assert all(np.isnan(z) for z in r.least_damped["carbody"])
    assert_allclose(r.max_real, [-0.5] * 4)


def test_small_instability_at_the_bottom_and_slow_modes(monkeypatch):
    """A real part of +0.5 1/s at the lowest speed (below 1: the test of Re >= 0 is not
    Re >= 1), and a slow oscillating car-body mode of 0.5 rad/s (an oscillation, however
    slow: its imaginary part is above 1e-6, not above 1)."""
    v_min, v1 = 20 / KMH, 30 / KMH

    def eigen(veh, speed):
        lam = np.array([0.5 * (v1 - speed) / (v1 - v_min) + 2j * math.pi * 5.0,
                        -0.2 + 0.5j, -3.0 + 2j * math.pi * 8.0])
        order = np.argsort(-lam.real)
        labels = np.array(["bogie", "carbody", "wheelset"])[order].tolist()
        return S.Eigen(speed, lam[order], np.eye(3)[:, order], labels,
                       ["wheelset", "bogie", "carbody"], np.eye(3)[order])
    monkeypatch.setattr(S, "eigen", eigen)
    r = S.linear_stability(None, 300 / KMH, v_min, n=6)
    assert_allclose(r.critical_speed, v_min, rtol=1e-12)
    assert_allclose(r.unstable_ranges[0], [v_min, v1], rtol=1e-4)
    assert_allclose(r.least_damped["carbody"], [-0.2 + 0.5j] * 6)
    stable = S.StabilityResult(np.zeros(2), np.zeros(2), None, None, None)
    assert stable.to_dict()["critical_speed_kmh"] is None


@pytest.mark.parametrize("real", [0.5, 0.0])
def test_unstable_over_the_whole_scan(monkeypatch, real):
    """A real part of +0.5 1/s (below 1) or exactly 0 (neutral counts as unstable, the
    test is Re >= 0) at every speed: one range from the lowest speed, open at the top,
    and the critical speed is the lowest one. No crossing is there to set the range's
    start: only the scan's first point does."""
    v_min = 20 / KMH
    monkeypatch.setattr(S, "eigen", _fake(lambda v: real))
    r = S.linear_stability(None, 300 / KMH, v_min, n=4)
    assert r.unstable_ranges == [(v_min, None)]
    assert r.critical_speed == v_min
    assert r.to_dict()["unstable_ranges_kmh"] == [[pytest.approx(20.0, rel=1e-12), None]]


def test_eigen_of_the_3d_car_labels_its_modes():
    """The 3-D car at 100 km/h: every eigenvalue has a mode shape and a label; the kinetic
    energy shares of a mode add up to 1 over the body kinds and the track; the slowest
    oscillating modes (car-body sway and yaw, below 2 Hz) are the car body's, and those of
    the track units (above 20 Hz, their own group) are not counted as any body's."""
    from ngt_fullcar.parameters import ModelParams
    from ngt_fullcar.vehicle import describe
    p = ModelParams.from_dict({"lateral": {"model": "3d"}, "run": {"speed": 100 / KMH}})
    e = S.eigen(describe(p), 100 / KMH)
    assert e.speed == 100 / KMH
    assert e.shapes.shape[1] == len(e.lam) == len(e.labels) == e.energy.shape[0]
    assert_allclose(e.energy.sum(axis=1), 1.0, rtol=1e-9)
    assert set(e.groups) >= {"carbody", "bogie", "wheelset", "track"}
    slow = [lb for z, lb in zip(e.lam, e.labels) if 0.1 < z.imag / (2 * math.pi) < 1.2]
    assert slow and all(lb == "carbody" for lb in slow)
    assert any(lb == "track" for lb in e.labels)

"""Track excitation: spectra, random-phase synthesis, Test Track 3 layout, per-wheel excitation."""

import re

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy import signal

from ngt_fullcar.errors import ParameterError
from ngt_fullcar.parameters import RunSettings, TrackParams, VehicleParams
from ngt_fullcar.track import (band_variance, build_excitation, erri_psd, german_psd,
                               layout, psd_unit, rail_irregularities, random_profile,
                               synthesize)
from ngt_fullcar.track import geometry as geo

DX = 0.1
N13 = 130000  # 13 km at 0.1 m


def _profile(seed, psd="vertical-high", lmin=3.0, lmax=150.0, n=N13):
    return synthesize(n, DX, psd, lmin, lmax, np.random.default_rng(seed))[0]


# --------------------------------------------------------------------------
# spectra
# --------------------------------------------------------------------------

@pytest.mark.parametrize("quality", ["low", "high"])
def test_erri_vertical_rows_equal_german_spectrum(quality):
    w = np.geomspace(2 * np.pi / 1000, 2 * np.pi / 0.5, 500)
    # the ERRI coefficients are the German constants multiplied out and rounded to
    # 7 significant digits: agreement to 1e-6 relative (measured 2e-7)
    assert_allclose(erri_psd(f"vertical-{quality}", w), german_psd(quality, w), rtol=1e-6,
                    err_msg=f"ERRI vertical-{quality} differs from the German spectrum")


def test_psd_values_and_units():
    # S(0) = b0/a0 for the vertical-high row: 7.343623e-7/0.00028855 (exact arithmetic)
    assert_allclose(erri_psd("vertical-high", 0.0), 7.343623e-7 / 0.00028855, rtol=1e-14,
                    err_msg="S(0) of vertical-high")
    # crosslevel is zero at Omega = 0 (b0 = 0) and positive elsewhere
    assert_allclose(erri_psd("crosslevel-high", [0.0, 1.0]),
                    [0.0, 1.305533e-6 / (5.535659e-5 + 0.1308172 + 0.8722335 + 1)], rtol=1e-14,
                    err_msg="crosslevel-high at 0 and 1 rad/m")


# --------------------------------------------------------------------------
# synthesis
# --------------------------------------------------------------------------

def test_same_seed_bit_identical_and_seeds_differ():
    a, b, c = _profile(7, n=20000), _profile(7, n=20000), _profile(8, n=20000)
    assert np.array_equal(a, b), "same seed must give a bit-identical profile"
    # independent seeds: correlation of two profiles of 2 km is small (|r| < 0.3 is ~4 sigma
    # for the ~100 effective degrees of freedom of a 3-150 m profile over 2 km)
    assert abs(np.corrcoef(a, c)[0, 1]) < 0.3, "different seeds must give different profiles"


def test_full_period_variance_is_integral_of_one_sided_psd():
    z = _profile(3)
    # Parseval on the full period (the profile is periodic in it): exact apart from the
    # Riemann sum of S over the bins (bin 4.8e-4 rad/m vs a band from 0.042 rad/m):
    # 1 % covers the half-bin edge effects (measured 0.2 %)
    assert_allclose(np.var(z), band_variance("vertical-high", 3.0, 150.0), rtol=0.01,
                    err_msg="variance of the whole profile vs integral of S over [3, 150] m")


def test_band_variance_welch_many_seeds():
    """Variance in octave bands = integral of S over the band (Welch estimate, 8 seeds)."""
    bands = [(4, 8), (8, 16), (16, 32), (32, 64), (64, 128)]
    nper = 10240  # 1024 m segments: the band edges 1024/k m fall on Welch bins
    est = np.zeros((8, len(bands)))
    for seed in range(8):
        f, s = signal.welch(_profile(seed), fs=1 / DX, nperseg=nper)
        for j, (l1, l2) in enumerate(bands):
            k1, k2 = round(1024 / l2), round(1024 / l1)
            w = np.ones(k2 - k1 + 1)
            w[[0, -1]] = 0.5  # trapezoid over the bins of the band
            est[seed, j] = np.sum(s[k1:k2 + 1] * w) * (f[1] - f[0])
    target = np.array([band_variance("vertical-high", *b) for b in bands])
    # one-seed scatter of the Welch band estimate is 1.2-3.4 % (measured); the mean of 8
    # seeds has a standard error below 1.2 %: 5 % is > 4 standard errors
    assert_allclose(est.mean(axis=0), target, rtol=0.05,
                    err_msg=f"band variances {bands} vs integral of S")


def test_psd_shape_within_band_and_falls_outside():
    z = _profile(11)
    nper = 20480  # 2048 m segments, 11 segments with 50 % overlap
    f, s = signal.welch(z, fs=1 / DX, nperseg=nper)
    om, s_om = 2 * np.pi * f, s / (2 * np.pi)  # to Omega [rad/m], m^2/(rad/m)
    target = erri_psd("vertical-high", om)
    db = []
    for l_hi in (150 * 0.95, 75, 37.5, 18.75, 9.4, 4.7):  # octaves, first one kept off the edge
        m = (om > 2 * np.pi / l_hi) & (om <= 2 * np.pi / max(l_hi / 2, 3.2))
        db.append(10 * np.log10(s_om[m].mean() / target[m].mean()))
    # Welch with 11 segments: +-0.5 dB scatter per octave band; the issue allows 1.5 dB
    assert_allclose(db, 0.0, atol=1.5, err_msg="Welch PSD / target per octave band [dB]")
    out_long = (om > 2 * np.pi / 600) & (om < 2 * np.pi / 300)
    out_short = (om > 2 * np.pi / 1.5) & (om < 2 * np.pi / 0.75)
    for name, m in (("300-600 m", out_long), ("0.75-1.5 m", out_short)):
        drop = 10 * np.log10(s_om[m].mean() / target[m].mean())
        # outside the band only window leakage remains (Hann: far below -20 dB)
        assert drop < -20.0, f"PSD outside the band ({name}) is only {drop:.1f} dB below target"


def test_random_profile_grid_and_rails():
    x = np.arange(0, 2000, 0.1)
    z = random_profile(x, "vertical-high", 3, 150, seed=5)
    assert_allclose(z, _profile(5, n=x.size), rtol=0, atol=0,
                    err_msg="random_profile equals synthesize on the same grid")
    irr = rail_irregularities(TrackParams(), seed=2, length=5000.0)
    # z_left - z_right = 2 b phi exactly (to rounding)
    assert_allclose(irr.left - irr.right, 2 * 0.75 * irr.crosslevel, rtol=0, atol=1e-15,
                    err_msg="left - right rail = 2 b phi")
    # vertical and crosslevel are independent: |correlation| small (4 sigma bound)
    assert abs(np.corrcoef(irr.vertical, irr.crosslevel)[0, 1]) < 0.2


def test_slope_is_derivative_of_profile():
    z, dz = synthesize(20000, DX, "vertical-high", 3, 150, np.random.default_rng(4))
    fd = np.gradient(z, DX)
    # central differences of a 3 m wave at 0.1 m are (sin(kh)/kh - 1) = -0.7 % wrong;
    # compare against the rms slope with 1 % of it as tolerance
    assert_allclose(fd[1:-1], dz[1:-1], rtol=0, atol=0.01 * np.std(dz) * 3,
                    err_msg="spectral slope vs finite differences")


# --------------------------------------------------------------------------
# layout
# --------------------------------------------------------------------------

def test_test_track_3_layout_values():
    lay = layout("test-track-3")
    run, veh = RunSettings(), VehicleParams()
    need = TrackParams().start_x + run.speed * run.duration + veh.carbody_length / 2
    assert lay.length >= max(12500.0, need), f"layout of {lay.length} m is too short"
    s_c1, s_c2 = 770 + 1500, 6140 + 1500   # middles of the two curves
    # exact layout values: tolerance only for rounding
    assert_allclose(lay.cant([s_c1, s_c2]), [-0.170, 0.170], rtol=1e-12,
                    err_msg="cant 170 mm in both curves (outer rail raised)")
    assert_allclose(lay.curvature([s_c1, s_c2]), [1 / 8500, -1 / 8500], rtol=1e-12,
                    err_msg="R 8500 m")
    assert_allclose(lay.cant(260 + 255), -0.085, rtol=1e-12, err_msg="linear cant ramp")
    vc = [900 + 600, 4395 + 600, 6300 + 600, 9795 + 600]
    assert_allclose(lay.vertical_curvature(vc), np.array([-1, 1, 1, -1]) * 0.01 / 1200,
                    rtol=1e-12, err_msg="vertical curvature 0.01/1200 in the transitions")
    assert_allclose(lay.gradient([2100 + 1000, 7500 + 1000]), [-0.01, 0.01], rtol=1e-12,
                    err_msg="1 % constant slopes")
    slope_len = [q.length for q in lay.vertical if q.kind.startswith("constant")]
    assert_allclose(slope_len, [2295.0, 2295.0], rtol=0, err_msg="2295 m constant slopes")
    assert_allclose(lay.height([0.0, lay.length]), [0.0, 0.0], atol=1e-9,
                    err_msg="height returns to 0 at the end")
    # height is the integral of the gradient (C1 profile)
    s = np.linspace(0, lay.length, 130001)
    zi = np.concatenate([[0], np.cumsum(0.5 * (lay.gradient(s)[1:] + lay.gradient(s)[:-1])
                                        * np.diff(s))])
    assert_allclose(lay.height(s), zi, rtol=0, atol=1e-9, err_msg="height = integral of gradient")


def test_straight_layout_is_zero_and_table():
    lay = layout("straight")
    s = np.linspace(-100, 20000, 50)
    for f in (lay.height, lay.cant, lay.curvature, lay.vertical_curvature, lay.gradient):
        assert_allclose(f(s), 0.0, atol=0, err_msg=f.__name__)
    rows = layout("test-track-3").table()
    assert_allclose(sum(r["length_m"] for r in rows), geo.TEST_TRACK_3_LENGTH, rtol=1e-12)
    assert "curve left R 8500" in layout("test-track-3").format_table()


# --------------------------------------------------------------------------
# excitation
# --------------------------------------------------------------------------

WX = VehicleParams().wheelset_x
V = 440 / 3.6


@pytest.fixture(scope="module")
def exc():
    return build_excitation(TrackParams(), WX, V, 20.0, seed=1)


def test_excitation_interface_shapes(exc):
    zl, zr = exc.heights(np.linspace(0, 20, 11))
    assert zl.shape == (11, 4) and zr.shape == (11, 4)
    zl1, _ = exc.heights(3.0)
    assert zl1.shape == (4,)
    assert_allclose(exc.x_grid[1] - exc.x_grid[0], 0.1, rtol=1e-9, err_msg="grid spacing dx")
    assert exc.x_grid[0] <= 100 + min(WX) and exc.x_grid[-1] >= 100 + V * 20 + max(WX)
    assert_allclose(exc.s(2.0, 1.5), 100 + V * 2 + 1.5, rtol=1e-15, err_msg="s(t, x)")
    # at a grid node the interpolated heights are the grid values (Hermite nodes; the
    # node time is rounded, so 1e-12 m)
    k = 3000
    tk = (exc.x_grid[k] - 100 - WX[0]) / V
    assert_allclose(exc.heights(tk)[1][0], exc.z_right_grid[k], rtol=0, atol=1e-12,
                    err_msg="heights at a grid node = z_right_grid")


def test_trailing_wheels_see_delayed_track(exc):
    t = np.linspace(1.0, 19.0, 777)
    zl, zr = exc.heights(t)
    for i in (1, 2, 3):
        delay = (WX[0] - WX[i]) / V
        zl0, zr0 = exc.heights(t - delay)
        # the same track point up to rounding of s (1e-12 m x slope): 1e-12 m absolute
        assert_allclose(zl[:, i], zl0[:, 0], rtol=0, atol=1e-12, err_msg=f"left rail wheel {i}")
        assert_allclose(zr[:, i], zr0[:, 0], rtol=0, atol=1e-12, err_msg=f"right rail wheel {i}")


def test_rates_are_time_derivative_of_heights(exc):
    t = np.random.default_rng(0).uniform(1, 19, 400)
    h = 1e-5  # central difference error h^2/6 z''' ~ 1e-10 m/s here
    rl, rr = exc.rates(t)
    zlp, zrp = exc.heights(t + h)
    zlm, zrm = exc.heights(t - h)
    fd_l, fd_r = (zlp - zlm) / (2 * h), (zrp - zrm) / (2 * h)
    ok = np.abs(exc.layout.cant_slope(exc.s(t[:, None] + h, WX))
                - exc.layout.cant_slope(exc.s(t[:, None] - h, WX))) == 0  # skip cant-ramp kinks
    # rounding of z (1e-17 m) / h and the h^2 term: 1e-6 m/s against rates of ~0.5 m/s
    assert_allclose(fd_l[ok], rl[ok], rtol=0, atol=1e-6, err_msg="left rate vs finite difference")
    assert_allclose(fd_r[ok], rr[ok], rtol=0, atol=1e-6, err_msg="right rate vs finite difference")
    # grid slopes: rates at the grid points equal speed * dz/ds_grid (Hermite nodes)
    k = 2000
    tk = (exc.x_grid[k] - 100 - WX[0]) / V
    assert_allclose(exc.rates(tk)[0][0], V * exc.dz_left_grid[k], rtol=1e-8,
                    err_msg="rate at a grid node = v dz/ds")


def test_geometry_and_irregularity_switches():
    t = np.linspace(0, 20, 501)
    both = build_excitation(TrackParams(), WX, V, 20.0, 1)
    geo_only = build_excitation(TrackParams(irregularities=False), WX, V, 20.0, 1)
    irr_only = build_excitation(TrackParams(geometry=False), WX, V, 20.0, 1)
    none = build_excitation(TrackParams(geometry=False, irregularities=False), WX, V, 20.0, 1)
    for k in (0, 1):
        # superposition of two exact parts: rounding only
        assert_allclose(both.heights(t)[k], geo_only.heights(t)[k] + irr_only.heights(t)[k],
                        rtol=0, atol=1e-12, err_msg="geometry + irregularities superpose")
        assert_allclose(none.heights(t)[k], 0.0, atol=0, err_msg="both switched off")
    # geometry only: rails at the design height -+ cant/2
    s = both.s(t[:, None], WX)
    zc, c = both.layout.height(s), both.layout.cant(s)
    assert_allclose(geo_only.heights(t)[0], zc + c / 2, rtol=0, atol=1e-12, err_msg="left design")
    assert_allclose(irr_only.design_vertical_acceleration(t, 0.0), 0.0, atol=0)


def test_design_vertical_acceleration_in_vertical_curve():
    exc = build_excitation(TrackParams(start_x=1000.0), WX, V, 5.0, 1)
    a = exc.design_vertical_acceleration(np.array([0.5, 1.0]), 0.0)  # s = 1061 m, 1122 m (crest)
    assert_allclose(a, -V ** 2 * 0.01 / 1200, rtol=1e-12, err_msg="v^2 kappa_v on the crest")


def test_same_track_for_every_case():
    a = build_excitation(TrackParams(), WX, V, 100.0, 3)
    b = build_excitation(TrackParams(), WX, 300 / 3.6, 30.0, 3)
    n = b.x_grid.size
    assert np.array_equal(a.x_grid[:n], b.x_grid)
    assert np.array_equal(a.z_left_grid[:n], b.z_left_grid), "speed/duration change the track"


def _exc_args(**kw):
    args = dict(track=TrackParams(), wheel_x=WX, speed=V, duration=10.0, seed=1)
    args.update(kw)
    return args


@pytest.mark.parametrize("kwargs, name", [
    (dict(speed=0.0), "speed"), (dict(speed=-1.0), "speed"), (dict(duration=0.0), "duration"),
    (dict(seed=-1), "seed"), (dict(wheel_x=[]), "wheel_x")])
def test_excitation_bad_input_names_parameter(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        build_excitation(**_exc_args(**kwargs))


def test_track_bad_input_names_parameter(exc):
    with pytest.raises(ParameterError, match="lambda_min"):
        TrackParams(lambda_min=150.0, lambda_max=3.0)
    with pytest.raises(ParameterError, match="lambda_min"):
        synthesize(100, 0.1, "vertical-high", 150.0, 3.0, np.random.default_rng(0))
    with pytest.raises(ParameterError, match="psd.*vertical-high"):
        erri_psd("vertical-hihg", 1.0)
    with pytest.raises(ParameterError, match="psd_vertical"):
        TrackParams(psd_vertical="nope")
    with pytest.raises(ParameterError, match="t = "):
        exc.heights(500.0)


# --------------------------------------------------------------------------
# interfaces that the mutation run found untested (results/mutation.md)
# --------------------------------------------------------------------------

def test_road_psd_is_table_c1():
    # Table C.1 "bad unfortified road", typed here: S = b0 / (a0 + a2 W^2 + a4 W^4)
    b0, a0, a2, a4 = 0.6648117, 7.950653, 1270.181, 1.0
    W = np.array([0.01, 0.1, 1.0, 3.0, 10.0])
    from ngt_fullcar.track import road_psd
    assert_allclose(road_psd(W), b0 / (a0 + a2 * W ** 2 + a4 * W ** 4), rtol=1e-13,
                    err_msg="Table C.1")
    # and through a SpectrumBand with a level factor: the factor multiplies the PSD
    from ngt_fullcar.track import SpectrumBand
    band = SpectrumBand("bad-unfortified-road", 0.5, 100.0, 15.0, scale=0.25)
    assert_allclose(band.psd_func()(W), 0.25 * road_psd(W), rtol=1e-13, err_msg="scaled road")
    assert "x 0.25 (level-matched)" in band.describe() and "54 km/h" in band.describe()
    assert "level-matched" not in SpectrumBand("bad-unfortified-road", 0.5, 100.0, 15.0).describe()


def test_band_variance_and_band_checks_name_the_parameter():
    from ngt_fullcar.track import SpectrumBand, band_variance, german_psd
    # the German "low" spectrum in closed form: S = A Oc^2 / ((W^2 + Or^2)(W^2 + Oc^2)) has
    # int S dW = A Oc^2 / (Oc^2 - Or^2) [atan(W/Or)/Or - atan(W/Oc)/Oc]
    A, Oc, Or = 4.032e-7, 0.8246, 0.0206
    F = lambda W: A * Oc ** 2 / (Oc ** 2 - Or ** 2) * (np.arctan(W / Or) / Or - np.arctan(W / Oc) / Oc)  # noqa: E731
    want = F(2 * np.pi / 3) - F(2 * np.pi / 150)
    # (the ERRI row and the German form agree to their printed 7 digits: 1e-6)
    assert_allclose(band_variance("vertical-low", 3.0, 150.0), want, rtol=1e-6,
                    err_msg="band variance vs closed form")
    assert_allclose(german_psd("low", 0.5), A * Oc ** 2 / ((0.25 + Or ** 2) * (0.25 + Oc ** 2)),
                    rtol=1e-6, err_msg="German low at 0.5 rad/m")
    for call, needle in [(lambda: band_variance("vertical-low", 0.0, 10.0), "lambda_min"),
                         (lambda: band_variance("vertical-low", 3.0, -1.0), "lambda_max"),
                         (lambda: band_variance("vertical-low", 5.0, 5.0), "lambda_min = 5.0 is not allowed: must be < lambda_max"),
                         (lambda: german_psd("medium", 0.5), "quality"),
                         (lambda: SpectrumBand("vertical-low", 0.0, 10.0, 1.0), "lambda_min"),
                         (lambda: SpectrumBand("vertical-low", 3.0, 0.0, 1.0), "lambda_max"),
                         (lambda: SpectrumBand("vertical-low", 7.0, 7.0, 1.0), "must be < lambda_max"),
                         (lambda: SpectrumBand("vertical-low", 3.0, 7.0, 1.0, scale=0.0), "scale"),
                         (lambda: SpectrumBand("pink", 3.0, 7.0, 1.0), "psd")]:
        with pytest.raises(ParameterError) as err:
            call()
        assert needle in str(err.value), (needle, str(err.value))


def test_random_profile_defaults_and_grid_checks():
    from ngt_fullcar.track import random_profile
    x = np.arange(0.0, 600.0, 0.25)
    # the defaults are the study's spectrum and band, seed 1
    assert_array_equal(random_profile(x), random_profile(x, "vertical-high", 3.0, 150.0, 1))
    # a uniform grid of two points is enough; one point, a 2-D or a non-uniform grid is not
    assert random_profile([0.0, 0.25]).shape == (2,)
    for bad, needle in [([0.0], "at least 2 positions"), (np.zeros((2, 2)), "1-D grid"),
                        ([0.0, 1.0, 3.0], "uniformly spaced"), ([1.0, 0.0], "increasing")]:
        with pytest.raises(ParameterError, match=needle):
            random_profile(bad)


def test_section_table_of_test_track_3():
    # the section table against Table B.1 and the module's stated layout: every break of
    # plan and profile, with its curvature, cant and gradient at both ends
    lay = layout("test-track-3")
    rows = lay.table()
    starts = [r["start_m"] for r in rows]
    plan_breaks = [0, 260, 770, 3770, 4280, 5630, 6140, 9140, 9650]
    prof_breaks = [0, 900, 2100, 4395, 5595, 6300, 7500, 9795, 10995]
    assert starts == sorted(set(plan_breaks + prof_breaks)), starts
    assert_allclose(sum(r["length_m"] for r in rows), 13000.0, rtol=0)
    k, c = 1 / 8500, 0.170
    by = {r["start_m"]: r for r in rows}
    # entry transition of the left curve (770..900 m in the table: 260 -> 770 -> 900)
    r = by[260]
    assert r["plan"].startswith("transition") and r["profile"] == "level"
    assert_allclose([r["curvature_start_1_m"], r["cant_start_m"]], [0.0, 0.0], atol=1e-15)
    assert_allclose([r["curvature_end_1_m"], r["cant_end_m"]], [k, -c], rtol=1e-9,
                    err_msg="the transition ends at the curve's curvature and cant")
    r = by[900]      # in the left curve, the crest vertical curve starts
    assert r["plan"] == "curve left R 8500" and r["profile"] == "vertical curve (crest)"
    assert_allclose([r["curvature_start_1_m"], r["curvature_end_1_m"]], [k, k], rtol=1e-12)
    assert_allclose([r["cant_start_m"], r["cant_end_m"]], [-c, -c], rtol=1e-12)
    assert_allclose([r["gradient_start"], r["gradient_end"]], [0.0, -0.01], atol=1e-9)
    assert_allclose(r["vertical_curvature_1_m"], -0.01 / 1200, rtol=1e-12)
    r = by[2100]     # constant down slope, at -0.01 * 600 m below the start so far
    assert_allclose([r["gradient_start"], r["gradient_end"]], [-0.01, -0.01], rtol=1e-12)
    assert_allclose(r["height_start_m"], -0.01 * 1200 / 2, rtol=1e-12, err_msg="crest height")
    r = by[6140]     # entry transition of the right curve: positive cant
    assert_allclose([r["curvature_end_1_m"], r["cant_end_m"]], [-k, c], rtol=1e-6)
    r = by[10995]
    assert r["plan"] == "final straight" and r["profile"] == "level"
    assert_allclose(r["height_start_m"], 0.0, atol=1e-9)
    # the text version carries the same numbers in its units (1/km, mm, %)
    text = lay.format_table()
    assert "13000 m" in text.splitlines()[0]
    assert "0.1176" in text and "-170" in text and "170" in text and "-1.00" in text
    assert sum(1 for line in text.splitlines()[3:] if line.strip()) == len(rows)
    line = next(s for s in text.splitlines() if s.split()[:1] == ["260"])
    assert "0.0000 -> 0.1176" in line and "0 -> -170" in line, line


@pytest.mark.parametrize("start_x", [None, 1000.0])
def test_rail_inputs_fade_in_blocks_and_rates(start_x):
    # the run's inputs: rail heights under every wheel at t_k = k h, the irregularities
    # faded in by the raised cosine 1/2 (1 - cos(pi t / T)) over T, the geometry not; in
    # blocks equal to all at once; rates the time derivatives (central differences).
    # T = 0.8 s, not 1 s, so that T and 1/T differ; start_x = 1000 m starts the run in
    # the left curve and the crest, where the geometry under the fade-in is not zero
    from ngt_fullcar.track import RailInputs, rail_inputs
    tp, veh = TrackParams(), VehicleParams()
    if start_x is not None:
        tp = tp.replace(start_x=start_x)
    wx = veh.wheelset_x
    h, n, T, sw = 1e-3, 3000, 0.8, veh.contact_semi_width
    t, z, dz, exc = rail_inputs(tp, wx, 100.0, 3.0, 4, n, h, T, sw)
    assert t.shape == (n + 1,) and z.shape == (n + 1, 8) and dz.shape == (n + 1, 8)
    assert_allclose(t[[0, -1]], [0.0, n * h], rtol=0, atol=1e-15)
    geo = build_excitation(tp.replace(irregularities=False), wx, 100.0, 3.0, 4, semi_width=sw)
    zl, zr = exc.heights(t)
    gl, gr = geo.heights(t)
    ramp = np.where(t < T, 0.5 * (1 - np.cos(np.pi * np.clip(t / T, 0, 1))), 1.0)[:, None]
    assert_allclose(z[:, 0::2], gl + ramp * (zl - gl), rtol=0, atol=1e-15, err_msg="left, faded")
    assert_allclose(z[:, 1::2], gr + ramp * (zr - gr), rtol=0, atol=1e-15, err_msg="right, faded")
    # starts on the geometry, exactly (columns wheelset-major: left, right, left, ...)
    assert np.abs(z[0, 0::2] - gl[0]).max() == 0.0 and np.abs(z[0, 1::2] - gr[0]).max() == 0.0
    src = RailInputs(tp, wx, 100.0, 3.0, 4, n, h, T, sw)
    parts = np.vstack([src.block(k, k + 700, rates=True) for k in range(0, n + 1, 700)])
    # (the interpolation of the track grid in blocks: round-off only)
    assert_allclose(parts, np.hstack([z, dz]), rtol=1e-12, atol=1e-18, err_msg="blocks = whole")
    assert src.block(0, 5).shape == (5, 8)                               # heights only
    assert src.block(n - 1, n + 50).shape[0] == 2                        # clipped at the end
    cd = (z[2:] - z[:-2]) / (2 * h)
    # central differences err by (w h)^2 / 6 = 0.7 % for the 3 m waves at 100 m/s: 1.5 %
    # of the differences' own largest value (not of the rates under test: an infinite
    # rate made that tolerance infinite, and the mutation run found it)
    assert np.all(np.isfinite(dz)), "rates not finite"
    assert_allclose(dz[1:-1], cd, rtol=0, atol=1.5e-2 * np.abs(cd).max(), err_msg="rates")


def test_psd_units():
    assert psd_unit("vertical-high") == "m^2/(rad/m)"
    assert psd_unit("horizontal-low") == "m^2/(rad/m)"
    assert psd_unit("crosslevel-low") == "rad^2/(rad/m)"
    with pytest.raises(ParameterError, match="psd"):
        psd_unit("pink")


@pytest.mark.parametrize("name", ["vertical-high", "crosslevel-low", "german-low", "german-high",
                                  "bad-unfortified-road"])
def test_spectrum_band_psd_functions(name):
    from ngt_fullcar.track import SpectrumBand, road_psd
    W = np.array([0.05, 0.5, 2.0])
    band = SpectrumBand(name, 1.0, 100.0, 30.0, scale=3.0)
    if name == "bad-unfortified-road":
        ref = road_psd(W)
    elif name.startswith("german"):
        ref = german_psd(name.split("-")[1], W)
    else:
        ref = erri_psd(name, W)
    assert_allclose(band.psd_func()(W), 3.0 * ref, rtol=1e-14, err_msg=name)
    assert band.label == f"ERRI {name}, 1-100 m"


def test_straight_layout_of_any_length():
    lay = geo.straight(500.0)
    assert lay.length == 500.0 and lay.name == "straight"
    s = np.array([0.0, 250.0, 499.0, 900.0])       # beyond the end: straight and level too
    for f in (lay.curvature, lay.cant, lay.height, lay.gradient, lay.vertical_curvature):
        assert_allclose(f(s), 0.0, atol=0, err_msg=f.__name__)
    rows = lay.table()
    assert len(rows) == 1 and rows[0]["length_m"] == 500.0
    assert rows[0]["plan"] == "straight" and rows[0]["profile"] == "level"
    assert geo.straight().length == geo.TEST_TRACK_3_LENGTH


# --------------------------------------------------------------------------
# the exact one-line messages of bad input, and the edges of the time range
# (the mutation run: a check that names the wrong parameter, or none, passed a test
# that only searched for the name anywhere in the message)
# --------------------------------------------------------------------------

POS = "is not allowed: must be a finite number > 0"


@pytest.mark.parametrize("call, message", [
    (lambda: build_excitation(**_exc_args(track="high")), r"track must be a TrackParams"),
    (lambda: build_excitation(**_exc_args(speed=0.0)), rf"speed = 0\.0 {POS}"),
    (lambda: build_excitation(**_exc_args(duration=-2.0)), rf"duration = -2\.0 {POS}"),
    (lambda: build_excitation(**_exc_args(), semi_width=0.0), rf"semi_width = 0\.0 {POS}"),
    (lambda: build_excitation(**_exc_args(wheel_x=[])),
     r"wheel_x = \[\] is not allowed: must be a non-empty list of finite positions \[m\]"),
    (lambda: rail_irregularities(TrackParams(), 1, 0.0), rf"length = 0\.0 {POS}"),
    (lambda: rail_irregularities(TrackParams(), 1, 100.0, -0.75), rf"semi_width = -0\.75 {POS}"),
    (lambda: layout("tt3"), r"layout = 'tt3' is not allowed: must be one of test-track-3, straight"),
    (lambda: german_psd("medium", 1.0), r"quality = 'medium' is not allowed: must be one of "),
    (lambda: random_profile([0.0]), r"x must be a 1-D grid of at least 2 positions \[m\]"),
    (lambda: random_profile([0.0, 1.0, 3.0]), r"x must be uniformly spaced and increasing"),
    (lambda: random_profile([0.0, 0.0]), r"x must be uniformly spaced and increasing"),
    (lambda: psd_unit("pink"), r"psd = 'pink' is not allowed: must be one of "),
    (lambda: erri_psd("pink", 1.0), r"psd = 'pink' is not allowed: must be one of "),
    (lambda: band_variance("vertical-low", 0.0, 10.0), rf"lambda_min = 0\.0 {POS}"),
    (lambda: band_variance("vertical-low", 3.0, 0.0), rf"lambda_max = 0\.0 {POS}"),
])
def test_bad_input_is_the_exact_one_line_message(call, message):
    with pytest.raises(ParameterError) as err:
        call()
    assert re.fullmatch(message + r".*", str(err.value)), str(err.value)
    assert str(err.value).startswith(message.split(" ")[0].replace("\\", "")), str(err.value)


def test_seed_zero_is_a_seed_and_a_bool_is_not():
    from ngt_fullcar.track.irregularities import check_seed
    assert check_seed(0) == 0 and check_seed(np.int64(3)) == 3
    for bad in (True, -1, 1.5, "1"):
        with pytest.raises(ParameterError, match=r"^seed = "):
            check_seed(bad)


def test_excitation_defaults_and_semi_width_reach_the_rails():
    # the contact-point half distance defaults to 0.75 m (standard gauge: 1500 mm between
    # the contact points); the crosslevel angle phi splits the rails by +-b phi, so the
    # left-right difference scales with b exactly
    a = build_excitation(TrackParams(), WX, V, 5.0, seed=2)
    assert a.semi_width == 0.75
    from ngt_fullcar.track import Excitation, RailInputs
    assert Excitation(TrackParams(), WX, V, 5.0, 2).semi_width == 0.75
    # RailInputs passes its semi_width on: after the fade-in its heights are the
    # excitation's with that b
    src = RailInputs(TrackParams(), WX, V, 5.0, 2, 4000, 1.25e-3, 0.5, 0.5)
    assert_allclose(src.block(1000, 1001)[0, 0::2],
                    build_excitation(TrackParams(), WX, V, 5.0, seed=2, semi_width=0.5)
                    .heights(1.25)[0], rtol=0, atol=1e-15, err_msg="semi_width reaches RailInputs")
    # single steps, an empty block, and a track without irregularities under a fade-in
    whole = src.block(0, 400, rates=True)
    assert_allclose(src.block(3, 4, rates=True), whole[3:4], rtol=0, atol=1e-18)
    assert src.block(5, 5).shape == (0, 8)
    plain = RailInputs(TrackParams(irregularities=False), WX, V, 5.0, 2, 4000, 1.25e-3, 0.5, 0.75)
    geo = build_excitation(TrackParams(irregularities=False), WX, V, 5.0, seed=2)
    assert_allclose(plain.block(0, 10)[:, 0::2], geo.heights(np.arange(10) * 1.25e-3)[0],
                    rtol=0, atol=0, err_msg="no irregularities: nothing to fade")
    b = build_excitation(TrackParams(), WX, V, 5.0, seed=2, semi_width=0.5)
    t = np.linspace(0.0, 5.0, 11)
    (al, ar), (bl, br) = a.heights(t), b.heights(t)
    ga, gb = (build_excitation(TrackParams(irregularities=False), WX, V, 5.0, seed=2, semi_width=w)
              for w in (0.75, 0.5))
    (gal, gar), (gbl, gbr) = ga.heights(t), gb.heights(t)
    assert_allclose((bl - gbl) - (br - gbr), (0.5 / 0.75) * ((al - gal) - (ar - gar)), rtol=1e-9,
                    err_msg="irregular left-right difference = 2 b phi")
    assert_allclose((bl - gbl) + (br - gbr), (al - gal) + (ar - gar), rtol=1e-9,
                    err_msg="the vertical irregularity does not depend on b")
    # the stored grids are the rails the wheels run on: at grid points inside the range,
    # heights and slopes interpolate exactly to them
    s = a.x_grid[5:-5:97]
    zl, zr = a._irr(s).T
    gl, gr = a.layout.rail_heights(s)
    sl, sr = a.layout.rail_slopes(s)
    i = np.searchsorted(a.x_grid, s)
    assert_allclose(a.z_left_grid[i], zl + gl, rtol=0, atol=1e-15, err_msg="z_left_grid")
    assert_allclose(a.z_right_grid[i], zr + gr, rtol=0, atol=1e-15, err_msg="z_right_grid")
    d = a._irr(s, 1).T
    assert_allclose(a.dz_left_grid[i], d[0] + sl, rtol=0, atol=1e-15, err_msg="dz_left_grid")
    assert_allclose(a.dz_right_grid[i], d[1] + sr, rtol=0, atol=1e-15, err_msg="dz_right_grid")
    assert_allclose(0.5 * (a.z_left_grid - a.z_right_grid) - 0.5 * a.cant_grid,
                    0.75 * a.crosslevel_grid, rtol=0, atol=1e-15, err_msg="crosslevel grid")
    assert_allclose(a.z_vertical_grid, 0.5 * (a.z_left_grid + a.z_right_grid) - a.z_design_grid,
                    rtol=0, atol=1e-15, err_msg="vertical grid")
    off = build_excitation(TrackParams(irregularities=False, geometry=False), WX, V, 5.0, seed=2)
    for g in (off.z_vertical_grid, off.crosslevel_grid, off.z_left_grid, off.dz_left_grid):
        assert_array_equal(g, np.zeros(off.x_grid.size))


def test_time_range_of_an_excitation_is_its_grid():
    # the grid covers every wheel from t = 0 to the duration plus GRID_MARGIN on both
    # sides: heights work at both ends of the stated range, and 1 cm beyond is refused
    from ngt_fullcar.track import GRID_MARGIN
    tp, dur = TrackParams(), 4.0
    e = build_excitation(tp, WX, V, dur, seed=1)
    lo, hi = e.x_grid[0], e.x_grid[-1]
    tmin = (lo - tp.start_x - min(WX)) / V
    tmax = (hi - tp.start_x - max(WX)) / V
    # the grid is the margin rounded out to whole steps dx
    assert -GRID_MARGIN / V - tp.dx / V <= tmin <= -GRID_MARGIN / V
    assert dur + GRID_MARGIN / V <= tmax <= dur + GRID_MARGIN / V + tp.dx / V
    for t in (tmin, tmax, 0.0, dur):
        zl, zr = e.heights(t)
        assert zl.shape == (len(WX),) and np.all(np.isfinite(zl)) and np.all(np.isfinite(zr))
    for t in (tmin - 0.01 / V, tmax + 0.01 / V):
        with pytest.raises(ParameterError) as err:
            e.heights(t)
        m = re.fullmatch(r"t = \[(\S+), (\S+)\] s is not allowed: must lie in \[(\S+), (\S+)\] s, "
                         r"the excitation's time range", str(err.value))
        assert m, str(err.value)
        assert_allclose([float(m.group(3)), float(m.group(4))], [tmin, tmax], rtol=1e-5,
                        err_msg="the stated range")


def test_design_vertical_acceleration_shape_and_car_position():
    # off the geometry it is zero in the shape of t; on it, the car centre (x_car = 0 by
    # default) and a point 5 m ahead see the same curve 5 m / v earlier
    e = build_excitation(TrackParams(geometry=False), WX, V, 5.0, seed=1)
    z = e.design_vertical_acceleration(np.zeros(7))
    assert z.shape == (7,) and not np.any(z)          # (assert_array_equal broadcasts a 0-d 0)
    g = build_excitation(TrackParams(irregularities=False), WX, 70.0, 60.0, seed=1)
    t = np.linspace(11.0, 12.0, 201)        # the crest starts at 900 m, 11.43 s at 70 m/s
    assert_allclose(g.design_vertical_acceleration(t),
                    g.design_vertical_acceleration(t, 0.0), rtol=0, atol=0)
    assert_allclose(g.design_vertical_acceleration(t - 5.0 / 70.0, 5.0),
                    g.design_vertical_acceleration(t), rtol=1e-9, atol=1e-12)


def test_test_track_3_sections_and_their_exits():
    # every plan and profile section of Test Track 3 by name, in order (the names appear
    # in the report's section table), and the exit transitions of both curves, which
    # return curvature and cant linearly to zero over 510 m (Table B.1)
    lay = layout("test-track-3")
    assert lay.name == "test-track-3"
    assert [q.kind for q in lay.plan] == [
        "straight", "transition (clothoid)", "curve left R 8500", "transition (clothoid)",
        "intermediate straight", "transition (clothoid)", "curve right R 8500",
        "transition (clothoid)", "final straight"]
    assert [q.kind for q in lay.vertical] == [
        "level", "vertical curve (crest)", "constant slope (down)", "vertical curve (sag)",
        "level", "vertical curve (sag)", "constant slope (up)", "vertical curve (crest)", "level"]
    k, c = 1 / 8500, 0.170
    for a, sign in ((3770.0, 1.0), (9140.0, -1.0)):      # exits of the left and right curve
        s = a + np.array([0.0, 127.5, 255.0, 509.999])
        share = 1 - (s - a) / 510.0
        assert_allclose(lay.curvature(s), sign * k * share, rtol=1e-9, atol=1e-15,
                        err_msg=f"curvature of the exit at {a} m")
        assert_allclose(lay.cant(s), -sign * c * share, rtol=1e-9, atol=1e-12,
                        err_msg=f"cant of the exit at {a} m")
        assert_allclose(lay.cant_slope(a + 100.0), sign * c / 510.0, rtol=1e-12,
                        err_msg="cant slope")
        assert_allclose(lay.cant([a + 510.0, a + 600.0]), 0.0, atol=1e-15)
    # the slope functions are zero outside the track and at its ends as defined
    assert_allclose(lay.cant_slope([-1.0, 0.0, 13000.0, 13001.0]), 0.0, atol=0)
    assert_allclose(lay.cant_slope(0.5), 0.0, atol=0, err_msg="straight at the start")
    assert_allclose(lay.vertical_curvature([-1.0, 0.0, 0.5, 13000.0, 13001.0]), 0.0, atol=0)
    assert_allclose(lay.cant_slope(260.5), -c / 510.0, rtol=1e-12, err_msg="entry ramp")


def test_section_table_text_rows():
    # the fixed-width rows in the table's units (1/km, mm, %), hand-converted from Table B.1:
    # one constant row and one ramp per column, and zeros printed as 0 (never -0)
    text = layout("test-track-3").format_table()
    lines = text.splitlines()
    assert lines[0] == ("layout 'test-track-3': 13000 m "
                        "(cant = z_left - z_right; curvature > 0 turns left)")
    head = lines[1]
    assert head.split() == ["start", "s", "[m]", "length", "[m]", "plan", "curvature", "[1/km]",
                            "cant", "[mm]", "gradient", "[%]", "profile", "z0", "[m]"]
    assert lines[2] == "-" * len(head)
    row = {ln.split()[0]: ln for ln in lines[3:] if ln.strip()}
    assert row["770"].split()[:2] == ["770", "130"]
    assert "0.1176 " in row["770"] and "0.1176 ->" not in row["770"] and " -170 " in row["770"]
    assert "0.1176 -> 0.0000" in row["3770"] and "-170 -> 0" in row["3770"]
    assert "0.00 -> -1.00" in row["900"] and "-1.00 " in row["2100"]
    assert "-0.0000" not in text and "-0 " not in text and "-0.00 " not in text


def test_a_run_longer_than_the_synthesis_length_gets_its_own_period():
    # up to SYNTHESIS_LENGTH (13 km) every run sees the same periodic profile; a longer
    # one (110 s at 440 km/h: 13.4 km) is synthesized over its whole grid, from s = 0 to
    # its last point, so nothing repeats within it
    from ngt_fullcar.track import SYNTHESIS_LENGTH
    tp = TrackParams()
    e = build_excitation(tp, WX, V, 110.0, seed=3)
    k = np.rint(e.x_grid / tp.dx).astype(int)
    period = (k[-1] + 1) * tp.dx
    assert period > SYNTHESIS_LENGTH
    irr = rail_irregularities(tp, 3, period)
    assert irr.n == k[-1] + 1
    assert_array_equal(e.z_vertical_grid, irr.vertical[np.mod(k, irr.n)])
    assert_array_equal(e.crosslevel_grid, irr.crosslevel[np.mod(k, irr.n)])
    short = build_excitation(tp, WX, V, 10.0, seed=3)
    ref = rail_irregularities(tp, 3, SYNTHESIS_LENGTH)
    ks = np.rint(short.x_grid / tp.dx).astype(int)
    assert_array_equal(short.z_vertical_grid, ref.vertical[np.mod(ks, ref.n)])


def test_rail_irregularities_grid_and_rails():
    # n = length / dx points when the length is a whole number of steps (the period), at
    # least 2; the rails are z_v +- b phi with the b passed in
    tp = TrackParams()
    irr = rail_irregularities(tp, 3, 100.0, 0.5)
    assert irr.n == 1000 and irr.dx == tp.dx and irr.semi_width == 0.5
    assert_allclose(irr.left, irr.vertical + 0.5 * irr.crosslevel, rtol=0, atol=0)
    assert_allclose(irr.right, irr.vertical - 0.5 * irr.crosslevel, rtol=0, atol=0)
    assert rail_irregularities(tp, 3, 100.05).n == 1001        # rounded up to whole steps
    assert rail_irregularities(tp, 3, 0.15).n == 2
    assert rail_irregularities(tp, 3, 100.0).semi_width == 0.75


def test_synthesis_equals_the_sum_of_cosines():
    # the random-phase method written out without an FFT: z(x) = sum_k A_k cos(w_k x + p_k)
    # over the bins k of the period N dx whose wavelength 2 pi / w_k lies in the band (both
    # edges included), A_k = sqrt(2 S(w_k) dw), one phase per bin 0 .. N/2 drawn uniformly
    # in [0, 2 pi) in bin order (the documented contract: band-independent phases).
    # N = ceil(4 lambda_max / dx) puts lambda_max = 150 m exactly on bin 4.
    dx, lmin, lmax, n = 0.25, 3.0, 150.0, 700
    N = int(np.ceil(4 * lmax / dx))
    k = np.arange(N // 2 + 1)
    w = 2 * np.pi * k / (N * dx)
    with np.errstate(divide="ignore"):
        lam = 2 * np.pi / w
    inband = (k > 0) & (lam >= lmin - 1e-9) & (lam <= lmax + 1e-9)
    assert inband[4] and not inband[3]
    phase = np.random.default_rng(11).uniform(0.0, 2 * np.pi, size=k.size)
    A = np.sqrt(2 * erri_psd("vertical-high", w[inband]) * (w[1] - w[0]))
    x = np.arange(n) * dx
    arg = np.outer(x, w[inband]) + phase[inband]
    want = np.cos(arg) @ A
    dwant = -(np.sin(arg) * w[inband]) @ A
    z, dz = synthesize(n, dx, "vertical-high", lmin, lmax, np.random.default_rng(11))
    scale = np.abs(want).max()
    assert_allclose(z, want, rtol=0, atol=1e-12 * scale, err_msg="profile = sum of cosines")
    assert_allclose(dz, dwant, rtol=0, atol=1e-12 * np.abs(dwant).max(), err_msg="slope")
    # one point is a profile; the period must hold the points
    assert synthesize(1, dx, "vertical-high", lmin, lmax, np.random.default_rng(1))[0].shape == (1,)
    with pytest.raises(ParameterError) as err:
        synthesize(0, dx, "vertical-high", lmin, lmax, np.random.default_rng(1))
    assert str(err.value) == "n = 0 is not allowed: must be >= 1 point"
    with pytest.raises(ParameterError) as err:
        synthesize(100, dx, "vertical-high", lmin, lmax, np.random.default_rng(1), n_period=99)
    assert str(err.value) == "n_period = 99 is not allowed: must be >= n = 100"


@pytest.mark.parametrize("args, message", [
    ((0.0, 150.0, 0.1), f"lambda_min = 0.0 {POS}"),
    ((3.0, -1.0, 0.1), f"lambda_max = -1.0 {POS}"),
    ((3.0, 150.0, 0.0), f"dx = 0.0 {POS}"),
    ((5.0, 5.0, 0.1), "lambda_min = 5.0 is not allowed: must be < lambda_max = 5.0"),
    ((3.0, 150.0, 0.76), "dx = 0.76 is not allowed: must be <= lambda_min/4 = 0.75 m "
                         "(at least 4 points per shortest wave)"),
])
def test_synthesis_band_checks_are_exact(args, message):
    lmin, lmax, dx = args
    with pytest.raises(ParameterError) as err:
        synthesize(10, dx, "vertical-high", lmin, lmax, np.random.default_rng(1))
    assert str(err.value).startswith(message), str(err.value)
    # four points per shortest wave is allowed, exactly
    assert synthesize(10, 0.75, "vertical-high", 3.0, 150.0, np.random.default_rng(1))[0].size == 10


def test_random_profile_depends_on_the_spacing_only_and_a_callable_psd_is_a_psd():
    from ngt_fullcar.track import random_profile
    x = np.arange(0.0, 600.0, 0.25)
    assert_array_equal(random_profile(x + 100.0), random_profile(x))     # only dx matters
    jitter = x.copy()
    jitter[10] += 0.25 * 3e-6                                            # 3e-6 of dx: not uniform
    with pytest.raises(ParameterError, match="uniformly spaced"):
        random_profile(jitter)
    z1, d1 = synthesize(500, 0.25, "vertical-high", 3.0, 150.0, np.random.default_rng(2))
    z2, d2 = synthesize(500, 0.25, lambda w: erri_psd("vertical-high", w), 3.0, 150.0,
                        np.random.default_rng(2))
    assert_array_equal(z1, z2)
    assert_array_equal(d1, d2)
    z3, _ = synthesize(500, 0.25, lambda w: 4 * erri_psd("vertical-high", w), 3.0, 150.0,
                       np.random.default_rng(2))
    assert_allclose(z3, 2 * z1, rtol=1e-12, err_msg="4 x the PSD = 2 x the amplitude")


def test_spectrum_band_messages_are_exact():
    from ngt_fullcar.track import SpectrumBand
    for kw, message in [(dict(psd="pink"), "psd = 'pink' is not allowed: must be one of "),
                        (dict(lambda_min=0.0), f"lambda_min = 0.0 {POS}"),
                        (dict(lambda_max=0.0), f"lambda_max = 0.0 {POS}"),
                        (dict(scale=0.0), f"scale = 0.0 {POS}")]:
        args = dict(psd="vertical-low", lambda_min=3.0, lambda_max=7.0, speed_m_s=1.0)
        args.update(kw)
        with pytest.raises(ParameterError) as err:
            SpectrumBand(args["psd"], args["lambda_min"], args["lambda_max"], args["speed_m_s"],
                         **({"scale": args["scale"]} if "scale" in args else {}))
        assert str(err.value).startswith(message), str(err.value)
    text = SpectrumBand("vertical-low", 3.0, 7.0, 1.0).describe()
    assert "XX" not in text and not text.endswith(" ") and "level-matched" not in text


def test_layout_ends_and_sections_of_a_custom_layout():
    # a layout of two plan and two profile sections with jumps between them, so that
    # every section index and every end rule shows: values interpolate linearly inside
    # a section and hold their end values beyond the track; cant slope and vertical
    # curvature are zero outside [0, L), the gradient outside [0, L]
    from ngt_fullcar.track import Layout
    from ngt_fullcar.track.geometry import PlanSection, VerticalSection
    lay = Layout("custom", [PlanSection(0.0, 50.0, "a", 0.001, 0.003, 0.02, 0.04),
                            PlanSection(50.0, 50.0, "b", 0.004, 0.010, 0.05, 0.70)],
                 [VerticalSection(0.0, 50.0, "p", 0.010, 0.012),
                  VerticalSection(50.0, 50.0, "q", 0.015, 0.020)])
    s = np.array([-5.0, 0.0, 25.0, 50.0, 75.0, 100.0, 105.0])
    assert_allclose(lay.curvature(s), [0.001, 0.001, 0.002, 0.004, 0.007, 0.010, 0.010],
                    rtol=1e-12, err_msg="curvature")
    assert_allclose(lay.cant(s), [0.02, 0.02, 0.03, 0.05, 0.375, 0.70, 0.70], rtol=1e-12,
                    err_msg="cant")
    assert_allclose(lay.cant_slope(s), [0, 0.02 / 50, 0.02 / 50, 0.65 / 50, 0.65 / 50, 0, 0],
                    rtol=1e-12, atol=0, err_msg="cant slope")
    assert_allclose(lay.gradient(s), [0, 0.010, 0.011, 0.015, 0.0175, 0.020, 0],
                    rtol=1e-12, atol=0, err_msg="gradient")
    assert_allclose(lay.vertical_curvature(s), [0, 0.002 / 50, 0.002 / 50, 0.005 / 50,
                                                0.005 / 50, 0, 0], rtol=1e-12, atol=0,
                    err_msg="vertical curvature")
    z50 = 0.5 * (0.010 + 0.012) * 50                      # 0.55 m at the profile break
    z100 = z50 + 0.5 * (0.015 + 0.020) * 50               # 1.425 m at the end
    assert_allclose(lay.height([-5.0, 0.0, 50.0, 100.0, 105.0]), [0, 0, z50, z100, z100],
                    rtol=1e-12, atol=1e-15, err_msg="height")
    rows = lay.table()
    assert [r["start_m"] for r in rows] == [0.0, 50.0]
    assert_allclose([rows[0]["curvature_end_1_m"], rows[0]["cant_end_m"], rows[0]["gradient_end"]],
                    [0.003, 0.04, 0.012], rtol=1e-6, err_msg="a row ends with its own section")
    row = lay.format_table().splitlines()[4]
    assert "50 -> 700" in row and "701" not in row, row
    # plan and profile must have one length (to 1e-9 m)
    with pytest.raises(AssertionError, match="^plan and profile must have one length$"):
        Layout("bad", [PlanSection(0.0, 100.0, "a")], [VerticalSection(0.0, 99.5, "p")])


def test_entry_transitions_of_test_track_3():
    # both entry transitions ramp curvature and cant from zero over 510 m (Table B.1)
    lay = layout("test-track-3")
    k, c = 1 / 8500, 0.170
    for a, sign in ((260.0, 1.0), (5630.0, -1.0)):
        s = a + np.array([0.0, 255.0, 509.999])
        share = (s - a) / 510.0
        assert_allclose(lay.curvature(s), sign * k * share, rtol=1e-9, atol=1e-15,
                        err_msg=f"curvature of the entry at {a} m")
        assert_allclose(lay.cant(s), -sign * c * share, rtol=1e-9, atol=1e-12,
                        err_msg=f"cant of the entry at {a} m")


def test_band_variance_is_the_integral_of_the_erri_psd():
    # against adaptive quadrature of the ERRI rational function itself (scipy.integrate.quad,
    # independent of the log-grid Simpson rule used): converged to 1e-9 at the default n
    from scipy.integrate import quad
    for name, lo, hi in [("vertical-high", 3.0, 150.0), ("crosslevel-high", 3.0, 25.0),
                         ("vertical-low", 0.5, 1000.0)]:
        want = quad(lambda w: erri_psd(name, w), 2 * np.pi / hi, 2 * np.pi / lo,
                    epsabs=0, epsrel=1e-12, limit=500)[0]
        assert_allclose(band_variance(name, lo, hi), want, rtol=1e-9, err_msg=f"{name} {lo}-{hi}")


def test_random_profile_grid_check_is_relative_on_a_fine_grid():
    # uniform means every step equals dx to 1e-6 of dx (plus 1e-9 dx): on a 1 mm grid a
    # point 5 nm off (5e-6 of dx) is refused, one 0.5 nm off (5e-7) is accepted
    from ngt_fullcar.track import random_profile
    x = np.arange(2000) * 1e-3
    for off, ok in ((5e-9, False), (5e-10, True)):
        y = x.copy()
        y[700] += off
        if ok:
            assert random_profile(y).shape == (2000,)
        else:
            with pytest.raises(ParameterError, match="uniformly spaced"):
                random_profile(y)


def test_raised_cosine_fade():
    # 1/2 (1 - cos(pi t / T)) on [0, T], 0 before, 1 after; no fade (T <= 0) is 1 everywhere
    from ngt_fullcar.track import raised_cosine
    t = np.array([-1.0, 0.0, 0.25, 0.5, 1.0, 2.0])
    assert_allclose(raised_cosine(t, 1.0), [0, 0, 0.5 - 0.5 * np.cos(np.pi / 4), 0.5, 1, 1],
                    rtol=0, atol=1e-15, err_msg="raised cosine")
    for T in (0.0, -1.0):
        r = raised_cosine(t, T)
        assert r.shape == t.shape and np.all(r == 1.0), (T, r)


def test_the_r600_curve_layout():
    """The R 600 m curve of Test Track 2: straight, a 100 m clothoid (curvature and cant
    linear), 1000 m at 1/600 m and 150 mm of cant (in a left curve the cant
    z_l - z_r < 0: the outer, right rail is high, as in Test Track 3), back to straight;
    level throughout."""
    from ngt_fullcar.track.geometry import layout
    lay = layout("curve-r600")
    s = np.array([100.0, 250.0, 300.0, 800.0, 1350.0, 1450.0, 2500.0])
    assert_allclose(lay.curvature(s), [0, 0.5 / 600, 1 / 600, 1 / 600, 0.5 / 600, 0, 0], atol=1e-12)
    assert_allclose(lay.cant(s), [0, -0.075, -0.150, -0.150, -0.075, 0, 0], atol=1e-12)
    assert_allclose(lay.height(s), 0.0, atol=1e-12)
    assert lay.length == 3000.0

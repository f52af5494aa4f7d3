"""Ride comfort: Sperling weighting filters, Wz, ISO 2631 / EN 12299 weightings and indices."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal
from scipy.integrate import quad

from ngt_fullcar import comfort as c
from ngt_fullcar.errors import ParameterError


def bv_study(f):
    """Sperling's vertical weighting B_v(f) as the study prints it (docs/study.md section 6),
    typed here a second time so that no expected value comes from comfort.sperling_b."""
    f = np.asarray(f, float)
    return 0.588 * np.sqrt((1.911 * f ** 2 + (0.25 * f ** 2) ** 2)
                           / ((1 - 0.277 * f ** 2) ** 2 + (1.563 * f - 0.0368 * f ** 3) ** 2))


def wz_of_sine(amp, f, factor=1.0):
    """Wz = 4.42 a_w^0.3 (docs/study.md section 6) of a sinusoid: a_w = B(f) amp / sqrt 2."""
    return 4.42 * (factor * bv_study(f) * amp / np.sqrt(2)) ** 0.3


# --------------------------------------------------------------------------
# Sperling filters
# --------------------------------------------------------------------------

@pytest.mark.parametrize("f, value", [(1.0, 0.489125), (2.0, 0.610080), (4.0, 0.772803),
                                      (5.0, 0.812836), (10.0, 0.492972), (20.0, 0.213959)])
def test_sperling_weighting_at_pinned_frequencies(f, value):
    # the study's formula evaluated once in 30-digit decimal arithmetic (2026-12-15) and
    # pinned to 6 digits: a change of any coefficient of comfort.sperling_b moves them
    assert_allclose(c.sperling_b(f), value, rtol=2e-5, err_msg=f"B_v({f} Hz)")
    assert_allclose(c.sperling_b(f, "lateral"), 1.25 * value, rtol=2e-5, err_msg=f"B_l({f} Hz)")

@pytest.mark.parametrize("direction, factor", [("vertical", 1.0), ("lateral", 1.25)])
def test_realized_sperling_filter_matches_formula(direction, factor):
    f = np.geomspace(0.1, 80.0, 400)
    b, a = c.sperling_filter(direction)
    _, h = signal.freqs(b, a, worN=2 * np.pi * f)
    bv = bv_study(f)
    # the factorization is exact: only floating-point rounding remains (measured 7e-16)
    assert_allclose(np.abs(h), factor * bv, rtol=1e-6,
                    err_msg=f"|H(j 2 pi f)| of the realized {direction} filter vs B(f)")


def test_sperling_filter_stable_minimum_phase():
    b, a = c.sperling_filter("vertical")
    poles, zeros = np.roots(a), np.roots(b)
    assert np.all(poles.real < 0), "poles must be in the left half plane"
    assert np.all(zeros.real <= 1e-12), "zeros must be in the closed left half plane"
    # zero at f = sqrt(1.911)/0.25 = 5.530 Hz (exact algebra, rounding only)
    assert_allclose(np.min(zeros.real) / (2 * np.pi), -np.sqrt(1.911) / 0.25, rtol=1e-12)


@pytest.mark.parametrize("fs", [200.0, 500.0, 1000.0, 2000.0, 10000.0])
@pytest.mark.parametrize("weighting", ["sperling-vertical", "wb", "wd"])
def test_effective_gain_on_sinusoids(fs, weighting):
    """The frequency-domain filter has the analog gain on sinusoids at every fs."""
    t = np.arange(0, 20.0, 1 / fs)
    mid = slice(int(5 * fs), int(15 * fs))  # away from the record ends
    freqs = np.geomspace(0.5, 30.0, 9)
    gains = []
    for f0 in freqs:
        x = np.sin(2 * np.pi * f0 * t + 0.3)
        gains.append(c.rms(c.weighted(x, fs, weighting)[mid]) / c.rms(x[mid]))
    # 1 % is the budget; measured error 3e-4 (end effects of the mirror extension)
    assert_allclose(gains, c.weighting_gain(weighting, freqs), rtol=0.01,
                    err_msg=f"{weighting} at fs = {fs} Hz")


@pytest.mark.parametrize("f0", [0.5, 1.0, 2.0, 4.0, 5.5, 8.0, 16.0, 30.0])
def test_wz_of_sinusoid(f0):
    fs, amp = 500.0, 0.3
    t = np.arange(0, 60.0, 1 / fs)
    x = amp * np.sin(2 * np.pi * f0 * t + 0.3)
    # record-end effects of 60 s records are < 0.15 % in Wz (measured): 0.2 %
    assert_allclose(c.wz(x, fs), wz_of_sine(amp, f0), rtol=0.002, err_msg=f"Wz of a {f0} Hz sinusoid")
    assert_allclose(c.wz(x, fs, "lateral"), wz_of_sine(amp, f0, 1.25), rtol=0.002,
                    err_msg=f"lateral Wz of a {f0} Hz sinusoid")


def test_wz_spectral_equals_rms_method_for_sinusoid_on_a_line():
    fs, T = 500.0, 40.0
    t = np.arange(0, T, 1 / fs)
    x = 0.2 * np.sin(2 * np.pi * 4.0 * t)  # 160 whole periods: one spectral line
    # a single line: both methods are the same formula; rounding plus the rms method's
    # end effects (< 0.1 % in Wz)
    assert_allclose(c.wz_spectral(x, fs), c.wz(x, fs), rtol=0.002,
                    err_msg="spectral vs rms method for one sinusoid")
    assert_allclose(c.wz_spectral(x, fs), (100 * bv_study(4.0) * 0.2) ** 0.3, rtol=1e-9,
                    err_msg="Wz_i = (100 B a)^0.3 with a the amplitude")


def test_weighted_rms_of_broadband_noise():
    fs, n, sigma = 500.0, 100000, 1.0
    s_one_sided = 2 * sigma**2 / fs  # white noise, one-sided PSD [(m/s^2)^2/Hz] up to fs/2
    ref = np.sqrt(quad(lambda f: bv_study(f) ** 2 * s_one_sided, 0, fs / 2, limit=400)[0])
    est = [c.rms(c.weighted(np.random.default_rng(k).normal(0, sigma, n), fs,
                            "sperling-vertical")) for k in range(10)]
    # one 200 s record scatters by 1.1 % (measured); the mean of 10 has a standard error
    # of 0.35 %: 1.5 % is > 4 standard errors
    assert_allclose(np.mean(est), ref, rtol=0.015, err_msg="a_w,rms vs sqrt(int B^2 S df)")


def test_running_wz_and_running_rms():
    fs = 200.0
    t = np.arange(0, 30.0, 1 / fs)
    x = np.where(t < 15, 0.1, 0.4) * np.sin(2 * np.pi * 4 * t)
    tw, w = c.running_wz(x, fs, 5.0)
    assert_allclose(tw[0], 5.0 - 1 / fs, rtol=1e-12, err_msg="first window ends at 5 s")
    ref_lo, ref_hi = wz_of_sine(0.1, 4.0), wz_of_sine(0.4, 4.0)
    # windows of 20 whole periods well inside each half: 0.5 % like the whole-record Wz
    assert_allclose(w[np.searchsorted(tw, 12.0)], ref_lo, rtol=0.005, err_msg="running Wz, low")
    assert_allclose(w[np.searchsorted(tw, 27.0)], ref_hi, rtol=0.005, err_msg="running Wz, high")


# --------------------------------------------------------------------------
# ISO weightings
# --------------------------------------------------------------------------

#: ISO 2631-1:1997, Table 3 (principal frequency weightings), factors x 1000 at the
#: nominal one-third-octave frequencies 0.1 - 400 Hz, as reproduced in public
#: sources (e.g. vibration-analysis code on GitHub); not re-read from the standard.
ISO_FREQS = [0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1, 1.25, 1.6, 2, 2.5,
             3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80, 100, 125, 160,
             200, 250, 315, 400]
TABLE3_WK = ["31.2", "48.6", "79.0", "121", "182", "263", "352", "418", "459", "477", "482",
             "484", "494", "531", "631", "804", "967", "1039", "1054", "1036", "988", "902",
             "768", "636", "513", "405", "314", "246", "186", "132", "88.7", "54.0", "28.5",
             "15.2", "7.90", "3.98", "1.95"]
TABLE3_WD = ["62.4", "97.3", "158", "243", "365", "530", "713", "853", "944", "992", "1011",
             "1008", "968", "890", "776", "642", "512", "409", "323", "253", "212", "161",
             "125", "100", "80.0", "63.2", "49.4", "38.8", "29.5", "21.1", "14.1", "8.63",
             "4.55", "2.43", "1.26", "0.64", "0.31"]


def _half_unit(text: str) -> float:
    """Half a unit of the last tabulated digit (the rounding of the table)."""
    dec = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0 ** -dec


@pytest.mark.parametrize("name, table", [("wk", TABLE3_WK), ("wd", TABLE3_WD)])
def test_iso_weightings_match_iso_2631_1_table_3(name, table):
    f = np.array(ISO_FREQS)
    vals = np.array([float(v) for v in table])
    tol = np.array([_half_unit(v) for v in table])
    got = 1000 * c.weighting_gain(name, f)
    keep = np.ones(f.size, bool)
    if name == "wd":
        # the reproduced table's Wd(10 Hz) = 212 is off the curve by 5 %: the ISO 8041
        # formula and the neighbours (253 at 8 Hz, 161 at 12.5 Hz, slope 1/f) give 202.
        # We keep the formula and check that entry against 202.
        keep[ISO_FREQS.index(10)] = False
        assert_allclose(got[~keep], 202.0, atol=0.5, err_msg="Wd at 10 Hz vs 202")
    # tolerance: one unit of the table's last digit, i.e. its rounding (half a unit) plus
    # as much again because the table was not computed with exactly these parameters:
    # Wd stays within half a unit everywhere, Wk reaches 0.70 units (768.7 vs 768 at
    # 16 Hz, 484.55 vs 484 at 1.25 Hz). Compared in units of the last digit.
    assert_allclose((got[keep] - vals[keep]) / (2 * tol[keep]), 0.0, rtol=0, atol=1.0,
                    err_msg=f"{name} vs ISO 2631-1 Table 3 (error in units of the last digit)")


#: ISO 8041-1:2017 Annex B, Tables B.1 (Wb), B.3 (Wd), B.8 (Wk): the weighting factors at the
#: exact one-third-octave frequencies f = 10^(n/10) Hz, n = -10 .. 26, 4 significant figures,
#: as transcribed from the standard in github.com/jmrplens/phonometry,
#: tests/reference_data/vibration.py (ISO8041_1_ANNEX_B_FACTORS). Added 2026-12-15.
ISO8041_WB = [.02494, .03941, .06198, .09645, .1464, .2113, .28, .3347, .3666, .3808, .3853,
              .3864, .3916, .4168, .496, .6653, .885, 1.026, 1.054, 1.026, .9745, .9042, .8144,
              .7088, .5973, .4906, .395, .3118, .2389, .1734, .1154, .06929, .03818, .01999,
              .0102, .005154, .002591]
ISO8041_WD = [.06242, .09867, .1553, .242, .3682, .533, .7097, .854, .9443, .9914, 1.011, 1.007,
              .9707, .8913, .7733, .6398, .5143, .4081, .3226, .255, .2017, .1597, .1266, .1004,
              .07958, .06299, .04965, .03872, .02946, .0213, .01414, .008478, .004668, .002442,
              .001246, .0006293, .0003164]
ISO8041_WK = [.03121, .04931, .07756, .1207, .1832, .2644, .3504, .4188, .4588, .4767, .4825,
              .4846, .4935, .5308, .6335, .8071, .9648, 1.039, 1.054, 1.037, .9884, .8989, .7743,
              .6373, .5103, .4031, .316, .2451, .1857, .1339, .08873, .05311, .02922, .01528,
              .007795, .003935, .001978]


@pytest.mark.parametrize("name, table", [("wb", ISO8041_WB), ("wd", ISO8041_WD), ("wk", ISO8041_WK)])
def test_iso_weightings_match_iso_8041_annex_b(name, table):
    f = 10.0 ** (np.arange(-10, 27) / 10)
    got = c.weighting_gain(name, f)
    # 4 significant figures: the table is exact to half a unit of its 4th digit (relative
    # 5e-4 at most; measured worst 4.7e-4, Wb at 6.31 Hz); a wrong parameter moves many
    # entries by percent
    assert_allclose(got, table, rtol=5.5e-4, err_msg=f"{name} vs ISO 8041-1 Annex B")


def test_iso_weightings_at_the_reference_frequency():
    # ISO 8041-1 Table 1: the factors at the reference frequency 100 rad/s (15.915 Hz)
    f_ref = 100 / (2 * np.pi)
    assert_allclose(c.weighting_gain("wb", f_ref), 0.8126, rtol=1e-3, err_msg="Wb(100 rad/s)")
    assert_allclose(c.weighting_gain("wd", f_ref), 0.1261, rtol=1e-3, err_msg="Wd(100 rad/s)")


def test_iso_8041_sawtooth_worked_example():
    """ISO 8041-1:2017 Table 8 (= ISO 8041-2:2021 Tables 7-9): a saw-tooth of 1 m/s^2 at
    100 rad/s; the published weighted rms of the continuous signal is Wb 0.387, Wd 0.059,
    Wk 0.362. We meet each to half a unit of its last printed digit."""
    fs, T = 10000.0, 60.0
    t = np.arange(0, T, 1 / fs)
    phase = np.mod(t * 100 / (2 * np.pi), 1.0)        # 0 .. 1 per period
    saw = np.where(phase < 0.5, 2 * phase, 2 * phase - 2)   # 0 -> 1, jump to -1, -> 0
    for name, value, half in (("wb", 0.387, 5e-4), ("wd", 0.059, 5e-4), ("wk", 0.362, 5e-4)):
        got = c.rms(c.weighted(saw, fs, name))
        assert abs(got - value) <= half, f"{name}: {got:.5f} vs published {value}"


def test_wb_parameters_and_bs6841_form():
    # No tabulated Wb was available offline: check Wb against its two published forms.
    # ISO 8041 / ISO 2631-4: K = 1.024, step (s^2 + w5 s/Q5 + w5^2)/(s^2 + w6 s/Q6 + w6^2);
    # BS 6841: K = 0.4 with the step normalized to 1 at DC. 1.024 (2.5/4)^2 = 0.4 exactly.
    f = np.geomspace(0.1, 400, 200)
    s = 2j * np.pi * f
    w = {k: 2 * np.pi * v for k, v in dict(f1=0.4, f2=100, f3=16, f4=16, f5=2.5, f6=4).items()}
    q1 = 1 / np.sqrt(2)
    hh = s**2 / (s**2 + w["f1"] * s / q1 + w["f1"] ** 2)
    hl = w["f2"] ** 2 / (s**2 + w["f2"] * s / q1 + w["f2"] ** 2)
    ht = (1 + s / w["f3"]) / (1 + s / (w["f4"] * 0.55) + (s / w["f4"]) ** 2)
    hs = (1 + s / (w["f5"] * 0.9) + (s / w["f5"]) ** 2) / (1 + s / (w["f6"] * 0.95) + (s / w["f6"]) ** 2)
    bs6841 = 0.4 * np.abs(hh * hl * ht * hs)
    # same curve, algebraically: rounding only
    assert_allclose(c.weighting_gain("wb", f), bs6841, rtol=1e-12, err_msg="Wb vs BS 6841 form")
    b, a = c.iso_filter("wb")
    _, h = signal.freqs(b, a, worN=2 * np.pi * f)
    # expanded polynomial vs section-wise evaluation: conditioning of degree-8 polynomials
    assert_allclose(np.abs(h), bs6841, rtol=1e-8, err_msg="realized Wb (b, a) vs sections")
    # Wb peaks near 6.3 Hz at 1.05 (ISO 2631-4 Figure: max gain about 1.05)
    assert_allclose(c.weighting_gain("wb", 6.3), 1.0546, rtol=1e-3, err_msg="Wb(6.3 Hz)")


# --------------------------------------------------------------------------
# EN 12299
# --------------------------------------------------------------------------

def test_en12299_nmv_and_cc_on_sinusoids():
    fs = 500.0
    t = np.arange(0, 60.0, 1 / fs)
    # amplitude steps up in the last 10 s: P95 of the 12 five-second blocks interpolates
    az = np.where(t < 50, 0.2, 0.4) * np.sin(2 * np.pi * 5.0 * t)
    ay = 0.3 * np.sin(2 * np.pi * 1.0 * t)
    gz, gy = c.weighting_gain("wb", 5.0), c.weighting_gain("wd", 1.0)
    blocks_z = np.array([0.2] * 10 + [0.4] * 2) * gz / np.sqrt(2)
    p95_z = np.percentile(blocks_z, 95)
    p95_y = 0.3 * gy / np.sqrt(2)
    # block rms of whole periods with the analog gain: end effects < 0.3 %, so 1 %
    assert_allclose(c.en12299_nmv_vertical(az, fs), 6 * p95_z, rtol=0.01, err_msg="N_MV vertical")
    assert_allclose(c.en12299_nmv(None, ay, az, fs), 6 * np.hypot(p95_y, p95_z), rtol=0.01,
                    err_msg="N_MV with lateral and vertical")
    tc, cc = c.continuous_comfort(az, fs, "z")
    assert_allclose(cc[np.searchsorted(tc, 30.0)], 0.2 * gz / np.sqrt(2), rtol=0.01,
                    err_msg="Cc_z in the steady part")
    assert_allclose(tc[-1], t[-1], rtol=1e-12)


def test_en12299_all_three_axes_with_tabulated_gains():
    """N_MV = 6 sqrt(P95x^2 + P95y^2 + P95z^2) with Wd on x and y, Wb on z; the expected
    gains are the ISO 8041 Annex B table values, not our formula (x: Wd at 1 Hz = 1.011,
    y: Wd at 3.981 Hz = 0.5143, z: Wb at 6.310 Hz = 1.054)."""
    fs = 500.0
    t = np.arange(0, 60.0, 1 / fs)
    fx, fy, fz = 1.0, 10 ** 0.6, 10 ** 0.8
    ax, ay, az = (0.2 * np.sin(2 * np.pi * fx * t), 0.3 * np.sin(2 * np.pi * fy * t),
                  0.4 * np.sin(2 * np.pi * fz * t))
    px, py, pz = 0.2 * 1.011 / np.sqrt(2), 0.3 * 0.5143 / np.sqrt(2), 0.4 * 1.054 / np.sqrt(2)
    # whole-period blocks and the table's 4 digits: 0.2 %
    assert_allclose(c.en12299_nmv(ax, ay, az, fs), 6 * np.sqrt(px ** 2 + py ** 2 + pz ** 2),
                    rtol=2e-3, err_msg="N_MV with x, y and z")
    assert_allclose(c.en12299_nmv(ax, None, az, fs), 6 * np.hypot(px, pz), rtol=2e-3,
                    err_msg="N_MV with x and z: the x term counts")
    for axis, sig, ref in (("x", ax, px), ("y", ay, py), ("z", az, pz)):
        tc, cc = c.continuous_comfort(sig, fs, axis)
        assert_allclose(np.median(cc), ref, rtol=2e-3, err_msg=f"Cc_{axis}")


def test_comfort_summary_keys_and_values():
    fs = 1000.0
    x = 0.1 * np.sin(2 * np.pi * 2.0 * np.arange(0, 30.0, 1 / fs)) + 0.05
    s = c.comfort_summary(x, fs, "vertical")
    for key in ("rms_m_s2", "a_w_rms_m_s2", "wz", "wz_spectral", "a_p95_m_s2", "n_mv_1axis",
                "cc_max_m_s2"):
        assert np.isfinite(s[key]), key
    # rms about zero includes the 0.05 offset: sqrt(0.05^2 + 0.1^2/2) (whole periods: exact)
    assert_allclose(s["rms_m_s2"], np.hypot(0.05, 0.1 / np.sqrt(2)), rtol=1e-9, err_msg="rms")
    # the weighting removes the offset (zero gain at DC): a_w = B(2 Hz) 0.1/sqrt 2 within
    # the end effect of the offset step at the record ends (< 1 %)
    assert_allclose(s["a_w_rms_m_s2"], bv_study(2.0) * 0.1 / np.sqrt(2), rtol=0.01,
                    err_msg="a_w of sinusoid plus offset")


# --------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------

def test_bad_input_names_parameter():
    x = np.zeros(10000)
    with pytest.raises(ParameterError, match="fs"):
        c.wz(x, 100.0)  # too coarse: below 160 Hz
    y = np.ones(5000)
    y[123] = np.nan
    with pytest.raises(ParameterError, match="NaN.*123"):
        c.wz(y, 500.0)
    with pytest.raises(ParameterError, match="samples"):
        c.wz(np.ones(1000), 500.0)  # 2 s < 5 s
    with pytest.raises(ParameterError, match="direction"):
        c.wz(np.ones(5000), 500.0, "sideways")
    with pytest.raises(ParameterError, match="weighting"):
        c.weighted(np.ones(5000), 500.0, "wz")
    # measured: fs = 160 Hz is the lowest accepted rate
    assert np.isfinite(c.wz(np.random.default_rng(0).normal(size=1600), 160.0))


# --------------------------------------------------------------------------
# interfaces the mutation run found untested (results/mutation.md): bad choices name
# the parameter, the defaults are the standard's, non-default windows are honoured
# --------------------------------------------------------------------------

def _noise(fs=200.0, T=40.0, seed=3):
    rng = np.random.default_rng(seed)
    return rng.normal(0.0, 0.3, int(fs * T)), fs


@pytest.mark.parametrize("call, needle", [
    (lambda: c.sperling_filter("sideways"), "direction"),
    (lambda: c.iso_filter("wx"), "weighting"),
    (lambda: c.continuous_comfort(np.zeros(4000), 200.0, axis="q"), "axis"),
    (lambda: c.en12299_nmv(None, None, None, 200.0), "az is required for N_MV"),
])
def test_bad_choices_name_the_parameter(call, needle):
    with pytest.raises(ParameterError) as err:
        call()
    assert needle in str(err.value), str(err.value)


def test_defaults_are_the_vertical_and_5_s_of_the_standards():
    a, fs = _noise()
    b_def, a_def = c.sperling_filter()
    b_v, a_v = c.sperling_filter("vertical")
    assert_allclose(b_def, b_v, rtol=0)
    assert_allclose(a_def, a_v, rtol=0)
    t0, c0 = c.continuous_comfort(a, fs)
    t1, c1 = c.continuous_comfort(a, fs, "z", 5.0)
    assert_allclose(c0, c1, rtol=0, err_msg="Cc default: z axis, 5 s")


def test_non_default_windows_are_used():
    # a 2.5 s block gives the 95th percentile of 2.5 s block rms values, computed by hand
    a, fs = _noise()
    aw = c.weighted(a, fs, "wb")
    n = int(2.5 * fs)
    blocks = aw[: len(aw) // n * n].reshape(-1, n)
    want = np.percentile(np.sqrt(np.mean(blocks ** 2, axis=1)), 95)
    assert_allclose(c.p95(a, fs, "wb", block_s=2.5), want, rtol=1e-12, err_msg="p95, 2.5 s blocks")
    assert_allclose(c.en12299_nmv(None, None, a, fs, block_s=2.5), 6 * want, rtol=1e-12,
                    err_msg="N_MV with 2.5 s blocks")
    assert_allclose(c.en12299_nmv_vertical(a, fs, block_s=2.5), 6 * want, rtol=1e-12,
                    err_msg="vertical N_MV with 2.5 s blocks")
    # the three-axis N_MV adds the Wd terms of x and y in quadrature
    wd = c.p95(a[::-1], fs, "wd", block_s=2.5)
    assert_allclose(c.en12299_nmv(a[::-1], a[::-1], a, fs, block_s=2.5),
                    6 * np.sqrt(2 * wd ** 2 + want ** 2), rtol=1e-12, err_msg="three axes")
    # running windows: a 2 s window is the rms of the last 2 s of the weighted signal
    t, cc = c.continuous_comfort(a, fs, "x", window_s=2.0)
    awd = c.weighted(a, fs, "wd")
    m = int(2.0 * fs)
    assert_allclose(cc[-1], np.sqrt(np.mean(awd[-m:] ** 2)), rtol=1e-9, err_msg="Cc over 2 s")
    tw, wzr = c.running_wz(a, fs, window_s=2.0)
    _, wz5 = c.running_wz(a, fs)
    assert len(wzr) > len(wz5)       # the first full window comes 3 s earlier
    aws = c.weighted(a, fs, "sperling-vertical")
    # Wz = 4.42 a_w^0.3 over the last 2 s (docs/study.md section 6)
    assert_allclose(wzr[-1], 4.42 * np.sqrt(np.mean(aws[-m:] ** 2)) ** 0.3, rtol=1e-9,
                    err_msg="running Wz over 2 s")


@pytest.mark.parametrize("direction, iso", [("vertical", "wb"), ("lateral", "wd")])
def test_comfort_summary_collects_the_indices(direction, iso):
    # every entry against the function that defines it (the CLI's `comfort` prints these)
    a, fs = _noise(T=30.0)
    a = a + 0.05                                       # a mean, reported separately
    s = c.comfort_summary(a, fs, direction)
    sw = c.weighted(a, fs, f"sperling-{direction}")
    iw = c.weighted(a, fs, iso)
    aw = np.sqrt(np.mean(sw ** 2))
    blocks = iw[: len(iw) // int(5 * fs) * int(5 * fs)].reshape(-1, int(5 * fs))
    a95 = np.percentile(np.sqrt(np.mean(blocks ** 2, axis=1)), 95)
    _, run = c.running_rms(sw, fs, 5.0)
    _, cc = c.running_rms(iw, fs, 5.0)
    want = {"direction": direction, "duration_s": 30.0, "fs_hz": 200.0,
            "mean_m_s2": a.mean(), "rms_m_s2": np.sqrt(np.mean(a ** 2)), "a_w_rms_m_s2": aw,
            "wz": 4.42 * aw ** 0.3, "wz_spectral": c.wz_spectral(a, fs, direction),
            "wz_running_max": 4.42 * run.max() ** 0.3, "en12299_weighting": iso,
            "a_iso_w_rms_m_s2": np.sqrt(np.mean(iw ** 2)), "a_p95_m_s2": a95,
            "n_mv_1axis": 6 * a95, "cc_max_m_s2": cc.max(), "cc_mean_m_s2": cc.mean()}
    assert set(s) == set(want)
    for k, v in want.items():
        if isinstance(v, str):
            assert s[k] == v, k
        else:
            assert_allclose(s[k], v, rtol=1e-12, err_msg=k)
    assert s == c.comfort_summary(a, fs, direction)
    if direction == "vertical":
        assert c.comfort_summary(a, fs) == s            # the default is vertical
    with pytest.raises(ParameterError, match="direction"):
        c.comfort_summary(a, fs, "up")


# --------------------------------------------------------------------------
# exact messages and edges found by the mutation run
# --------------------------------------------------------------------------

FS = 200.0


def _tone(f0, amp, T=20.0, fs=FS):
    t = np.arange(int(round(T * fs))) / fs
    return amp * np.sin(2 * np.pi * f0 * t)


def test_wz_spectral_of_tones_on_the_band_edges():
    # tones on spectral lines (T = 20 s: lines every 0.05 Hz): a line of amplitude A adds
    # (100 B(f) A)^3 to sum Wz_i^10. The band [0.5, 30] Hz holds both of its edges; a
    # tone just outside each edge adds nothing
    A1, A2, A3 = 0.05, 0.08, 0.02
    x = _tone(0.5, A1) + _tone(30.0, A2) + _tone(0.45, 1.0) + _tone(30.05, 1.0) + 0.3
    want = ((100 * bv_study(0.5) * A1) ** 3 + (100 * bv_study(30.0) * A2) ** 3) ** 0.1
    assert_allclose(c.wz_spectral(x, FS), want, rtol=1e-9, err_msg="edges in, neighbours out")
    # lateral: B_l = 1.25 B_v
    assert_allclose(c.wz_spectral(x, FS, "lateral"),
                    ((125 * bv_study(0.5) * A1) ** 3 + (125 * bv_study(30.0) * A2) ** 3) ** 0.1,
                    rtol=1e-9, err_msg="lateral")
    # a band reaching past Nyquist keeps the lines below fs/2 (40 and 60 Hz here) and
    # drops the Nyquist line itself, whose amplitude 2|X|/N is not a sine's (80 Hz: above fs/3)
    y = _tone(40.0, A3) + _tone(80.0, A3) + A3 * np.cos(np.pi * np.arange(x.size))
    want = ((100 * bv_study(40.0) * A3) ** 3 + (100 * bv_study(80.0) * A3) ** 3) ** 0.1
    assert_allclose(c.wz_spectral(y, FS, band_hz=(0.5, 200.0)), want, rtol=1e-9,
                    err_msg="up to, not including, Nyquist")
    assert_allclose(c.wz_spectral(_tone(0.75, A1), FS, band_hz=(0.7, 0.8)),
                    (100 * bv_study(0.75) * A1) ** 0.3, rtol=1e-9, err_msg="a band below 1 Hz")


def test_running_and_block_rms_edges():
    rng = np.random.default_rng(5)
    x = 0.1 * rng.standard_normal(1000)                 # values well below 1
    t, r = c.running_rms(x, FS, 1 / FS)                 # a window of one sample is |x|
    # (running sums of x^2, ~10 here, leave ~1e-14 in each mean square: 1e-9 in the rms)
    assert_allclose(r, np.abs(x), rtol=0, atol=1e-9, err_msg="one-sample window")
    assert_allclose(t, np.arange(1000) / FS, rtol=0, atol=1e-15)
    t, r = c.running_rms(x, FS, 1000 / FS)              # the whole record is one window
    assert r.size == 1 and t[0] == 999 / FS
    assert_allclose(r[0], np.sqrt(np.mean(x ** 2)), rtol=1e-12, err_msg="whole record")
    _, r = c.running_rms(x, FS, 0.05)                   # 10 samples, direct sums
    want = [np.sqrt(np.mean(x[i - 9:i + 1] ** 2)) for i in range(9, 1000)]
    assert_allclose(r, want, rtol=0, atol=1e-9, err_msg="10-sample windows")
    with pytest.raises(ParameterError) as err:
        c.running_rms(x, FS, 6.0)
    assert str(err.value) == ("window_s = 6.0 is not allowed: must be between 1/fs and the "
                              "record length 5 s")
    with pytest.raises(ParameterError, match=r"^window_s = 0\.0 is not allowed: must be a finite"):
        c.running_rms(x, FS, 0.0)
    assert c.block_rms(x, FS, 5.0).shape == (1,)        # exactly one block
    assert_allclose(c.block_rms(x, FS, 5.0)[0], np.sqrt(np.mean(x ** 2)), rtol=1e-12)
    with pytest.raises(ParameterError) as err:
        c.block_rms(x[:999], FS, 5.0)
    assert str(err.value) == "record of 4.995 s is not allowed: must hold at least one 5 s block"


@pytest.mark.parametrize("call, message", [
    (lambda: c.wz_spectral(np.zeros(4000), FS, "up"), "direction = 'up' is not allowed"),
    (lambda: c.sperling_filter("up"), "direction = 'up' is not allowed"),
    (lambda: c.sperling_b(1.0, "up"), "direction = 'up' is not allowed"),
    (lambda: c.wz(np.zeros(4000), FS, "up"), "direction = 'up' is not allowed"),
    (lambda: c.comfort_summary(np.zeros(4000), FS, "up"), "direction = 'up' is not allowed"),
    (lambda: c.iso_filter("wz"), "weighting = 'wz' is not allowed"),
    (lambda: c.en12299_nmv(None, None, None, FS), "az is required for N_MV"),
    (lambda: c.continuous_comfort(np.zeros(4000), FS, "w"), "axis = 'w' is not allowed"),
    (lambda: c.weighting_gain("wq", 1.0), "weighting = 'wq' is not allowed: must be one of "),
    (lambda: c.weighted(np.zeros(4000), FS, "wq"), "weighting = 'wq' is not allowed"),
    (lambda: c.wz(np.zeros(4000), 0.0), "fs = 0.0 is not allowed: must be a finite number > 0"),
    (lambda: c.wz(np.zeros(4000), 100.0), "fs = 100.0 Hz is not allowed: must be >= 160 Hz "
                                          "(Nyquist must reach 80 Hz, the top of the comfort band)"),
    (lambda: c.wz(np.zeros((2, 4000)), FS), "a must be a 1-D acceleration series [m/s^2]"),
    (lambda: c.wz(np.zeros(999), FS), "a = 999 samples (4.995 s) is too short: must be >= 5 s "
                                      "at fs = 200 Hz"),
])
def test_comfort_bad_input_is_the_exact_message(call, message):
    with pytest.raises(ParameterError) as err:
        call()
    assert str(err.value).startswith(message), str(err.value)


def test_a_record_of_exactly_the_shortest_length_is_accepted():
    # 5 s at 200 Hz = 1000 samples is the shortest record (one comfort block)
    assert c.wz(np.zeros(1000), FS) == 0.0

"""Tests of ngt_fullcar.linear against independent references.

Every reference is derived here by hand (closed forms, statics, energy sums),
never by calling the function under test a second time.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ngt_fullcar import linear as L
from ngt_fullcar.fda import FDAParams, preset
from ngt_fullcar.constants import G_ACC
from ngt_fullcar.parameters import ContactParams, TrackModelParams, VehicleParams


def erri_vertical_high(Om):
    """ERRI B176 'vertical high', one-sided [m^2/(rad/m)] (docs/study.md section 5)."""
    return 7.343623e-7 / (0.00028855 + 0.6803895 * Om ** 2 + Om ** 4)


def erri_crosslevel_high(Om):
    """ERRI B176 'crosslevel high', one-sided [rad^2/(rad/m)]."""
    return 1.305533e-6 * Om ** 2 / (5.535659e-5 + 0.1308172 * Om ** 2 + 0.8722335 * Om ** 4
                                    + Om ** 6)


def fda_by_hand(alpha, R, S, beta, rho=880.0):
    """Geometry by hand from docs/study.md section 1: (A, a, l, L, m_F)."""
    A = math.pi * R ** 2
    a = A / alpha
    l = S / (1 + 2 * beta)
    return A, a, l, beta * l, rho * a * l


# --------------------------------------------------------------------------
# quarter cars
# --------------------------------------------------------------------------

def test_road_car_two_dof_eigenfrequencies_match_characteristic_polynomial():
    # 2-DOF road car: det(K - w^2 M) = m_c m_w L^2 - (m_c (k_c + k_w) + m_w k_c) L
    # + k_c k_w = 0 with L = w^2 (derived by hand from the 2x2 matrices)
    mc, mw, kc, kw = 290.0, 40.0, 19.7e3, 200e3
    b = mc * (kc + kw) + mw * kc
    disc = math.sqrt(b * b - 4 * mc * mw * kc * kw)
    lam = np.array([(b - disc), (b + disc)]) / (2 * mc * mw)
    f_ref = np.sqrt(lam) / (2 * math.pi)
    modes = L.modal_analysis(L.road_quarter_car())
    # both are double-precision evaluations of the same roots: 1e-10
    assert_allclose(modes.freq_hz, f_ref, rtol=1e-10, err_msg="road car eigenfrequencies")


def test_rail_quarter_car_rigid_wheel_limit():
    # with k_g -> infinity the wheel is fixed: the car body and bogie form a 2-DOF
    # chain m_c -k_s- m_b -k_p- ground with m_c m_b L^2 - (m_c (k_s + k_p) + m_b k_s) L
    # + k_s k_p = 0
    car = L.ngt_quarter_car()
    mc, mb, ks, kp = car.m_c, car.m_b, car.k_s, car.k_p
    b = mc * (ks + kp) + mb * ks
    disc = math.sqrt(b * b - 4 * mc * mb * ks * kp)
    f_ref = np.sqrt(np.array([b - disc, b + disc]) / (2 * mc * mb)) / (2 * math.pi)
    modes = L.modal_analysis(L.rail_quarter_car(car, k_g=1e16))
    # the finite k_g = 1e16 perturbs the roots by O(k_p/k_g) = 4e-10
    assert_allclose(modes.freq_hz[:2], f_ref, rtol=1e-8, err_msg="rigid-wheel limit")


def test_rail_quarter_car_fda_matrices_corrected():
    fda = preset("ngt-quarter")
    car = L.ngt_quarter_car()
    s = L.rail_quarter_car(car, fda, k_g=3e9)
    assert s.dof_names == ["z_c", "z_pi", "z_b", "z_w"]
    _, _, _, _, mF = fda_by_hand(50, 0.071, 0.732, 0.72)
    al = 50.0
    # the corrected term: m_F (1 - alpha)^2, not the typo m_F (1 - alpha^2)
    # (exact arithmetic on the same inputs: 1e-12)
    assert_allclose(s.M[0, 0], car.m_c + mF * (1 - al) ** 2, rtol=1e-12,
                    err_msg="M[z_c, z_c] must carry m_F (1-alpha)^2")
    assert_allclose(s.M[0, 1], mF * (al - al ** 2), rtol=1e-12, err_msg="M coupling")
    assert_allclose(s.M[1, 1], 0.2 + mF * (al ** 2 + 2 * al * 0.72), rtol=1e-12,
                    err_msg="plunger effective mass")
    # the sign typo K[3][2] (1-based, z_b row, z_pi column) is corrected to -k_pi
    assert_allclose(s.K[2, 1], -fda.k_pi, rtol=1e-15, err_msg="K[z_b, z_pi] = -k_pi")
    assert_allclose(s.K[2, 2], car.k_s + fda.k_pi + car.k_p, rtol=1e-15, err_msg="K[z_b,z_b]")


@pytest.mark.parametrize("build", [
    lambda: L.road_quarter_car(),
    lambda: L.road_quarter_car(fda=preset("road-car")),
    lambda: L.rail_quarter_car(L.manchester_benchmark_1_quarter(), preset("mb1-alpha50")),
    lambda: L.rail_quarter_car_track(L.ngt_quarter_car(), preset("ngt-quarter")),
    lambda: L.rail_quarter_car_track(L.ngt_quarter_car(), preset("ngt-quarter"),
                                     k_contact=1.51e9),
])
def test_quarter_car_mass_and_stiffness_symmetric_positive_definite(build):
    s = build()
    for nm in ("M", "K", "C"):
        A = getattr(s, nm)
        # symmetry must hold to round-off of the assembly (1e-12 of the largest entry)
        assert_allclose(A, A.T, rtol=0, atol=1e-12 * np.abs(A).max(), err_msg=f"{nm} symmetric")
    # positive definite: the smallest eigenvalue relative to the largest is > 0
    for nm in ("M", "K"):
        ev = np.linalg.eigvalsh(getattr(s, nm))
        assert ev.min() / ev.max() > 1e-14, f"{nm} not positive definite: {ev.min()}"


def test_road_car_free_plunger_adds_the_reduced_fluid_mass():
    # with k_pi -> 0 the plunger is free: eliminating z_pi'' from its equation gives
    # the car body the extra mass m_F (1-a)^2 (m_pi + 2 m_F a b) / (m_pi + m_F (a^2 + 2 a b))
    # (docs/study.md section 2), so the two non-zero modes are those of the 2-DOF road
    # car with m_c + that mass
    fda = FDAParams(alpha=10, R=0.05, stroke=0.399, beta=0.127 / 0.145, k_pi=1e-9)
    _, _, _, _, mF = fda_by_hand(10, 0.05, 0.399, 0.127 / 0.145)
    al, be, mpi = 10.0, 0.127 / 0.145, 0.2
    m_add = mF * (1 - al) ** 2 * (mpi + 2 * mF * al * be) / (mpi + mF * (al ** 2 + 2 * al * be))
    mc, mw, kc, kw = 290.0 + m_add, 40.0, 19.7e3, 200e3
    b = mc * (kc + kw) + mw * kc
    disc = math.sqrt(b * b - 4 * mc * mw * kc * kw)
    f_ref = np.sqrt(np.array([b - disc, b + disc]) / (2 * mc * mw)) / (2 * math.pi)
    f = L.modal_analysis(L.road_quarter_car(fda=fda)).freq_hz
    # k_pi = 1e-9 N/m shifts the roots by ~1e-13 relative
    assert_allclose(f[1:], f_ref, rtol=1e-9, err_msg="free-plunger added mass")


def test_rail_quarter_car_fda_in_primary_free_plunger_limit():
    # Eq. 2.47 (FDA frame on the bogie, plunger spring to the wheelset): with k_pi -> 0
    # and a rigid wheel (k_g -> inf) the system is the 2-DOF car-body/bogie chain with
    # the bogie carrying the reduced fluid mass (same formula as for the road car)
    car = L.ngt_quarter_car()
    fda = FDAParams(alpha=50, R=0.071, stroke=0.732, beta=0.72, k_pi=1e-9)
    _, _, _, _, mF = fda_by_hand(50, 0.071, 0.732, 0.72)
    al, be, mpi = 50.0, 0.72, 0.2
    m_add = mF * (1 - al) ** 2 * (mpi + 2 * mF * al * be) / (mpi + mF * (al ** 2 + 2 * al * be))
    mc, mb, ks, kp = car.m_c, car.m_b + m_add, car.k_s, car.k_p
    b = mc * (ks + kp) + mb * ks
    disc = math.sqrt(b * b - 4 * mc * mb * ks * kp)
    f_ref = np.sqrt(np.array([b - disc, b + disc]) / (2 * mc * mb)) / (2 * math.pi)
    s = L.rail_quarter_car(car, fda, k_g=1e12, placement="primary")
    assert s.dof_names == ["z_c", "z_b", "z_pi", "z_w"]
    f = L.modal_analysis(s).freq_hz
    # f[0] is the free plunger (~0 Hz); k_g = 1e12 perturbs the rest by O(k_p/k_g) =
    # 4e-6 (a stiffer k_g trades this for round-off next to the zero mode): 1e-5
    assert_allclose(f[1:3], f_ref, rtol=1e-5, err_msg="primary-placement FDA limit")


def test_track_quarter_car_rigid_contact_equals_stiff_spring_limit():
    # the rigid contact (DOF elimination) must equal a very stiff contact spring
    car, fda = L.ngt_quarter_car(), preset("ngt-quarter")
    rigid = L.rail_quarter_car_track(car, fda, c_fda=500.0)
    stiff = L.rail_quarter_car_track(car, fda, k_contact=1e13, c_fda=500.0)
    f_r = L.modal_analysis(rigid).freq_hz
    f_s = L.modal_analysis(stiff).freq_hz[:-1]      # drop the contact mode (~2e4 Hz)
    # O(k_track / k_contact) ~ 2e-6 differences; a stiffer spring would trade this
    # for round-off (condition k_contact / k_pi)
    assert_allclose(f_r, f_s, rtol=1e-5, err_msg="rigid vs stiff contact modes")
    w = 2 * np.pi * np.array([0.5, 1.0, 6.0, 40.0])
    for out in ("z_c", "contact_force"):
        h_r = L.output_response(rigid, w, out)[:, 0]
        h_s = L.output_response(stiff, w, out)[:, 0]
        # same O(1e-6) perturbation (3.3e-6 at 40 Hz): 1e-5
        assert_allclose(h_r, h_s, rtol=1e-5, err_msg=f"rigid vs stiff FRF of {out}")


def test_track_quarter_car_static_loads():
    # statics by hand: the sleeper support carries car + bogie + wheel + sleeper,
    # the ballast support that plus the ballast
    car = L.ngt_quarter_car()
    tr = TrackModelParams()
    s = L.rail_quarter_car_track(car)       # rigid contact
    q = np.linalg.solve(s.K, s.gravity)
    m_s = tr.m_sleeper + 2 * tr.m_rail
    w_sleeper = (car.m_c + car.m_b + car.m_w + m_s) * G_ACC
    w_ballast = w_sleeper + 2 * tr.m_ballast * G_ACC
    z_bal = q[s.dof("z_bal")]
    # linear statics of the same equations in double precision: 1e-9
    assert_allclose(-z_bal, w_ballast / (2 * tr.k_ballast_support), rtol=1e-9,
                    err_msg="ballast support deflection")
    assert_allclose(-(q[s.dof("z_w")] - z_bal), w_sleeper / (2 * tr.k_sleeper_support),
                    rtol=1e-9, err_msg="sleeper support deflection")
    assert_allclose(-(q[s.dof("z_c")] - q[s.dof("z_b")]), car.m_c * G_ACC / car.k_s,
                    rtol=1e-9, err_msg="secondary deflection")
    # quasi-static dynamic contact force: the vehicle moves rigidly with the input,
    # so the rail pushes -(m_c + m_b + m_w) w^2 per m of input (the track stays put);
    # correction (w / w_1)^2 ~ (0.01 / 5)^2 = 4e-6: 1e-5
    w = 0.01
    f = L.output_response(s, [w], "contact_force")[0, 0]
    assert_allclose(f, -(car.m_c + car.m_b + car.m_w) * w ** 2, rtol=1e-5,
                    err_msg="quasi-static contact force")


# --------------------------------------------------------------------------
# FDA fluid energy
# --------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["case1", "case2", "ngt-quarter", "road-car"])
def test_fluid_kinetic_energy_from_continuity(name):
    # Derivation (docs/study.md section 2, Eq. 2.15/2.17): the fluid in the narrow
    # section (mass rho a l) moves with z_F1' = alpha z_pi' + (1 - alpha) z_c'; the
    # fluid in the two wide sections (mass rho A L each) moves with z_pi'. So
    # T_f = 1/2 rho a l z_F1'^2 + 1/2 (2 rho A L) z_pi'^2. With rho A L = alpha beta m_F
    # this expands to exactly 1/2 z'^T M_f z' of docs/study.md ("consistent with
    # Eq. 2.23, 2.27, 2.28": those are the Lagrange equations of this T_f).
    f = preset(name)
    A, a, l, Lw, _ = fda_by_hand(f.alpha, f.R, f.stroke, f.beta, f.rho)
    rng = np.random.default_rng(3)
    for zc_d, zpi_d in rng.normal(size=(5, 2)):
        t_cont = 0.5 * f.rho * a * l * (f.alpha * zpi_d + (1 - f.alpha) * zc_d) ** 2 \
            + 0.5 * 2 * f.rho * A * Lw * zpi_d ** 2
        zd = np.array([zc_d, zpi_d])
        t_mf = 0.5 * zd @ f.M_f @ zd
        # algebraic identity evaluated in floating point: 1e-12
        assert_allclose(t_mf, t_cont, rtol=1e-12, err_msg=f"T_f from continuity ({name})")
        # the equivalent split: point mass on the plunger, (negative) point mass on
        # the frame, inerter b = m_F alpha (alpha - 1) between them
        mF = f.rho * a * l
        b = mF * f.alpha * (f.alpha - 1)
        t_split = 0.5 * mF * f.alpha * (1 + 2 * f.beta) * zpi_d ** 2 \
            + 0.5 * mF * (1 - f.alpha) * zc_d ** 2 + 0.5 * b * (zpi_d - zc_d) ** 2
        assert_allclose(t_split, t_cont, rtol=1e-12, err_msg=f"inerter split ({name})")
    # uniform motion z_c' = z_pi' = 1 carries the whole fluid (rho (a l + 2 A L)):
    one = np.ones(2)
    assert_allclose(one @ f.M_f @ one, f.rho * (a * l + 2 * A * Lw), rtol=1e-12,
                    err_msg="rigid translation moves the total fluid mass")


def test_full_car_fda_mass_equals_inerter_split_assembled_by_hand():
    # M(with FDA) - M(without, plungers appended) must equal the split form at each
    # secondary point: m_F alpha (1 + 2 beta) + m_pi on the plunger, m_F (1 - alpha)
    # on the car-body point, inerter b between plunger and car-body point; the
    # car-body point row g = e_z - x e_pitch + y e_roll (docs/architecture.md conventions)
    v = VehicleParams()
    f = preset("case2")
    s0 = L.full_car(v)
    s1 = L.full_car(v, fda=f)
    n0, n1 = s0.n, s1.n
    dM = s1.M.copy()
    dM[:n0, :n0] -= s0.M
    mF = f.m_F
    b = mF * f.alpha * (f.alpha - 1)
    ref = np.zeros((n1, n1))
    a, ys = v.bogie_semi_distance, v.secondary_semi_width
    for k, (x, y) in enumerate([(a, ys), (a, -ys), (-a, ys), (-a, -ys)]):
        g = np.zeros(n1)
        g[0], g[1], g[2] = 1.0, -x, y
        e = np.zeros(n1)
        e[n0 + k] = 1.0
        ref += (mF * f.alpha * (1 + 2 * f.beta) + f.m_pi) * np.outer(e, e)
        ref += mF * (1 - f.alpha) * np.outer(g, g)
        ref += b * np.outer(e - g, e - g)
    # sums of ~1e4 kg m^2 terms: 1e-9 relative to the largest entry
    assert_allclose(dM, ref, rtol=0, atol=1e-9 * np.abs(ref).max(),
                    err_msg="full-car FDA mass vs inerter split")


def test_equivalent_damping_dissipates_the_same_energy_per_cycle():
    # Eq. 2.36-2.40: the work of F_d = C_q v|v| over one cycle of x = X sin(w t) equals
    # that of a viscous damper c_eq: pi c_eq w X^2. Integrate F_d v numerically.
    f = preset("case1")
    w, X = 2 * math.pi * 1.3, 0.004
    t = np.linspace(0.0, 2 * math.pi / w, 200001)
    v = X * w * np.cos(w * t)
    work = np.trapezoid(f.damping_force(v) * v, t)
    c_eq = L.equivalent_damping(f, w, X)
    # trapezoid with 2e5 points on a smooth periodic integrand: < 1e-8
    assert_allclose(work, math.pi * c_eq * w * X ** 2, rtol=1e-8,
                    err_msg="equivalent damping energy balance")


def test_quasi_linear_harmonic_matches_closed_form_quartic():
    # M x'' + c_eq x' + K x = F0 sin(w t), c_eq = 8/(3 pi) C_q w X: the amplitude
    # solves (64 C_q^2 w^4 / (9 pi^2)) X^4 + (K - M w^2)^2 X^2 - F0^2 = 0 (the study's
    # Eq. (25) of its ref. [29], with alpha_q = C_q). Build that SDOF: the "FDA"
    # relative motion is x itself (frame fixed).
    f = preset("case1")
    Mm, Kk, F0 = 500.0, 2.0e5, 300.0
    s = L.LinearSystem.from_matrices([[Mm]], [[0.0]], [[Kk]], [1.0], D_fda=[[1.0]])
    s.fda = f
    s.outputs["fda_rel"] = L.Output(np.array([1.0]), np.zeros(1))
    for w in (5.0, math.sqrt(Kk / Mm), 40.0):
        res = L.quasi_linear_harmonic(s, w, F0)
        a4 = 64 * f.C_q ** 2 * w ** 4 / (9 * math.pi ** 2)
        a2 = (Kk - Mm * w ** 2) ** 2
        X2 = (-a2 + math.sqrt(a2 ** 2 + 4 * a4 * F0 ** 2)) / (2 * a4)
        # Brent to rtol 1e-10 on X: 1e-8
        assert_allclose(res.amplitude_rel, math.sqrt(X2), rtol=1e-8,
                        err_msg=f"quasi-linear amplitude at w = {w}")


# --------------------------------------------------------------------------
# full car
# --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def car():
    return L.full_car()


def test_full_car_static_deflections(car):
    # statics by hand (symmetric car): per secondary point m_cb g / 4, per wheel
    # (m_cb + 2 m_bogie) g / 8 in the primary and total g / 8 in the contact
    v, tr, ct = VehicleParams(), TrackModelParams(), ContactParams()
    q = L.static_deflection(car)
    z = dict(zip(car.dof_names, q))
    secondary = z["carbody_z"] - z["bogie1_z"]
    primary = z["bogie1_z"] - z["ws1_z"]
    contact = z["ws1_z"] - z["sleeper1_z"]
    support = z["sleeper1_z"] - z["ballast1_L"]
    ballast = z["ballast1_L"]
    m_sl = tr.m_sleeper + 2 * tr.m_rail
    wheel = v.total_mass * G_ACC / 8
    # one linear solve in double precision (condition ~1e8): 1e-7
    rt = 1e-7
    assert_allclose(-secondary, v.m_carbody * G_ACC / (4 * v.k_secondary), rtol=rt,
                    err_msg="secondary deflection")
    assert_allclose(-primary, (v.m_carbody + 2 * v.m_bogie) * G_ACC / (8 * v.k_primary),
                    rtol=rt, err_msg="primary deflection")
    assert_allclose(-contact, wheel / ct.k_contact, rtol=rt, err_msg="contact deflection")
    assert_allclose(-support, (wheel + m_sl * G_ACC / 2) / tr.k_sleeper_support, rtol=rt,
                    err_msg="sleeper support deflection")
    assert_allclose(-ballast, (wheel + m_sl * G_ACC / 2 + tr.m_ballast * G_ACC)
                    / tr.k_ballast_support, rtol=rt, err_msg="ballast support deflection")
    # no pitch or roll in a symmetric car (relative to the bounce)
    for nm in ("carbody_pitch", "carbody_roll", "bogie1_pitch", "ws1_roll"):
        assert abs(z[nm]) < 1e-12 * abs(z["carbody_z"]), nm


@pytest.mark.parametrize("with_fda", [False, True])
def test_full_car_symmetric_and_grounded(with_fda):
    s = L.full_car(fda=preset("case1") if with_fda else None, c_fda=800.0)
    for nm in ("M", "C", "K", "D_fda"):
        A = getattr(s, nm)
        # assembly round-off: 1e-12 of the largest entry
        assert_allclose(A, A.T, rtol=0, atol=1e-12 * np.abs(A).max(), err_msg=f"{nm} symmetric")
    modes = L.modal_analysis(s)
    # grounded track: no rigid-body mode; the lowest is the car-body roll (~0.5 Hz)
    assert modes.freq_hz.min() > 0.3, f"lowest mode {modes.freq_hz.min()} Hz"
    assert s.n == (37 if with_fda else 33)


def test_full_car_mode_classification_and_bounce_estimate(car):
    v = VehicleParams()
    modes = L.modal_analysis(car)
    for lab in ("carbody bounce", "carbody pitch", "carbody roll"):
        assert len(modes.find(lab)) == 1, f"{lab}: {modes.find(lab)}"
    for lab in ("bogie bounce", "bogie pitch", "bogie roll"):
        assert len(modes.find(lab)) == 2, f"{lab}: {modes.find(lab)}"  # front/rear pair
    assert len(modes.find("wheelset bounce")) == 4
    # two-mass estimate: car body on 4 k_s, both bogies on 8 k_p to rigid ground:
    # m1 m2 L^2 - (m1 (k1 + k2) + m2 k1) L + k1 k2 = 0, lowest root
    m1, m2, k1, k2 = v.m_carbody, 2 * v.m_bogie, 4 * v.k_secondary, 8 * v.k_primary
    b = m1 * (k1 + k2) + m2 * k1
    lam = (b - math.sqrt(b * b - 4 * m1 * m2 * k1 * k2)) / (2 * m1 * m2)
    f_est = math.sqrt(lam) / (2 * math.pi)
    f_b = modes.freq_hz[modes.find("carbody bounce")[0]]
    # the contact and track compliance (~1e-3 of the suspension's) is the only
    # difference: 0.5 %
    assert_allclose(f_b, f_est, rtol=5e-3, err_msg="car-body bounce vs two-mass estimate")
    # pitch estimate: I_pitch on 4 k_s a^2, in series with the bogie bounce on 2 k_p
    # per bogie -> springs in series per bogie: k_eff = 1/(1/(2 k_s) + 1/(4 k_p)) for
    # the quasi-static bogie; roll estimate: I_roll on 4 k_s y_s^2 (+ series primary)
    a = v.bogie_semi_distance
    k_sb = 1 / (1 / (2 * v.k_secondary) + 1 / (4 * v.k_primary))
    f_pitch = math.sqrt(2 * k_sb * a ** 2 / v.i_carbody_pitch) / (2 * math.pi)
    f_p = modes.freq_hz[modes.find("carbody pitch")[0]]
    # neglecting the bogie mass (2 % of the car body's pitch-effective mass): 2 %
    assert_allclose(f_p, f_pitch, rtol=2e-2, err_msg="car-body pitch estimate")


def test_damped_modes_sdof_closed_form():
    m, c, k = 2.0, 3.0, 800.0
    s = L.LinearSystem.from_matrices([[m]], [[c]], [[k]], [1.0])
    dm = L.damped_modes(s)
    zeta = c / (2 * math.sqrt(k * m))
    # eigenvalues of a 2x2 matrix: 1e-12
    assert_allclose(dm.freq_hz[0], math.sqrt(k / m) / (2 * math.pi), rtol=1e-12,
                    err_msg="|lambda| = w_n")
    assert_allclose(dm.damping_ratio[0], zeta, rtol=1e-12, err_msg="damping ratio")


def test_full_car_quasi_static_response_and_sign_conventions():
    v = VehicleParams()
    s = L.full_car(v)
    speed = 10.0
    Om = 0.01                      # 628 m wave at 10 m/s: 0.016 Hz, far below all modes
    w = np.array([Om * speed])
    # a vertical profile lifts everything by the same amount
    hz = L.profile_transfer(s, w, speed, "floor_centre", kind="displacement")[0]
    # quasi-static error ~ (0.016 / 0.55 Hz)^2 ~ 1e-3, plus the wave's curvature over
    # the car (Omega a)^2 / 2 ~ 5e-3 (cos(Omega x) factors): 1e-2
    assert_allclose(abs(hz), 1.0, rtol=1e-2, err_msg="quasi-static bounce")
    # pitch: the bogie centres follow their wheelset average, e^{j Om a} cos(Om b);
    # theta = -(z_front - z_rear) / (2 a) (positive pitch lowers the nose)
    a, b = v.bogie_semi_distance, v.wheelbase_semi
    th_ref = -(np.exp(1j * Om * a) - np.exp(-1j * Om * a)) * math.cos(Om * b) / (2 * a)
    th = L.profile_transfer(s, w, speed, "carbody_pitch", kind="displacement")[0]
    # quasi-static to (0.016/1.05)^2 = 2e-4
    assert_allclose(th, th_ref, rtol=2e-3, err_msg="quasi-static pitch (sign and phase)")
    # crosslevel phi: left +0.75 phi, right -0.75 phi with contacts at +-0.75 m: the
    # whole car rolls by +phi (left up = positive roll about +x)
    r = L.profile_transfer(s, w, speed, "carbody_roll", kind="displacement",
                           excitation="crosslevel")[0]
    assert_allclose(r.real, math.cos(0.0), rtol=1e-2, err_msg="quasi-static roll")
    # a static lift of the front wheelsets only raises the front floor
    u = np.zeros(8)
    u[:4] = 1e-3
    q = np.linalg.solve(s.K, s.B_u @ u)
    z = dict(zip(s.dof_names, q))
    assert z["carbody_pitch"] < 0, "front up must be negative pitch"
    # rigid-body geometry of the lifted front: pitch = -1 mm / (2 a) to stiffness ratios
    assert_allclose(z["carbody_pitch"], -1e-3 / (2 * a), rtol=1e-3, err_msg="static pitch")


def test_wheelbase_filter_zeros_in_the_full_car():
    # the front bogie's bounce sees its two wheelsets at +-b from its pivot only through
    # (u1 + u2) (bogie symmetry), i.e. the filter cos(w b / v) = |1 + e^{j w 2b/v}| / 2:
    # zeros at w = (2n+1) pi v / L with L = 2 b
    v = VehicleParams()
    s = L.full_car(v)
    speed = 440 / 3.6
    Lwb = 2 * v.wheelbase_semi
    w0 = np.array([(2 * n + 1) * math.pi * speed / Lwb for n in (0, 1)])
    w_off = w0 * 0.8
    h0 = np.abs(L.profile_transfer(s, w0, speed, "bogie1_z", kind="displacement"))
    h1 = np.abs(L.profile_transfer(s, w_off, speed, "bogie1_z", kind="displacement"))
    # exact cancellation up to round-off (the symmetry is exact): < 1e-9 of nearby
    assert np.all(h0 < 1e-9 * h1), f"{h0} vs {h1}"


def test_wheelbase_filter_two_inputs():
    # y = u1 + u2 with inputs at x = +L/2 and -L/2: |H|^2 = |e^{j w L/2v} + e^{-j w L/2v}|^2
    # = 2 + 2 cos(w L / v) = |1 + e^{j w L / v}|^2
    s = L.LinearSystem.from_matrices([[1.0]], [[1.0]], [[1.0]], [[0.0, 0.0]])
    Lw, speed = 2.5, 100.0
    s.input_x = np.array([Lw / 2, -Lw / 2])
    s.input_side = np.array([1.0, 1.0])
    s.outputs["sum"] = L.Output(np.zeros(1), np.array([1.0, 1.0]))
    w = np.linspace(1.0, 800.0, 500)
    h = L.profile_transfer(s, w, speed, "sum", kind="displacement")
    # closed form in double precision: 1e-12
    assert_allclose(np.abs(h) ** 2, 2 + 2 * np.cos(w * Lw / speed), rtol=1e-9, atol=1e-12,
                    err_msg="wheelbase filter")
    wz = np.array([(2 * n + 1) * math.pi * speed / Lw for n in range(3)])
    assert_allclose(np.abs(L.profile_transfer(s, wz, speed, "sum", kind="displacement")),
                    0.0, atol=1e-12, err_msg="filter zeros")


# --------------------------------------------------------------------------
# frequency-domain rms
# --------------------------------------------------------------------------

def test_rms_white_noise_sdof():
    # m x'' + c x' + k x = f with f white, ONE-SIDED temporal PSD S0 [N^2/(rad/s)]
    # (sigma_f^2 = int_0^inf S0 dw): sigma_x^2 = int_0^inf S0 / ((k - m w^2)^2 + c^2 w^2) dw
    # = pi S0 / (2 k c); sigma_v^2 = pi S0 / (2 m c). (Two-sided over (-inf, inf): pi S0/(k c).)
    m, c, k, S0, speed = 2.0, 6.0, 800.0, 3.0, 50.0
    s = L.LinearSystem.from_matrices([[m]], [[c]], [[k]], [1.0])
    psd = lambda Om: S0 * speed * np.ones_like(Om)   # noqa: E731  S(Omega) = S_t v
    wn = math.sqrt(k / m)
    band = (2 * math.pi * speed / (1e-4 * wn), 2 * math.pi * speed / (1e4 * wn))  # lambda
    for kind, ref in (("displacement", math.pi * S0 / (2 * k * c)),
                      ("velocity", math.pi * S0 / (2 * m * c))):
        h = lambda w, kind=kind: L.output_response(s, w, "q0", kind)[:, 0]  # noqa: E731
        rms = L.rms_from_psd(h, psd, speed, band[1], band[0], n=40000)
        # band truncation (1e-4 w_n .. 1e4 w_n) < 1e-5 and the trapezoid rule on
        # 40000 log points < 1e-5: 1e-4
        assert_allclose(rms ** 2, ref, rtol=1e-4, err_msg=f"white-noise {kind} variance")


def test_rms_of_the_profile_itself_is_the_psd_integral():
    # H = 1 (the irregularity itself): sigma^2 = int S dOmega over the band; for ERRI
    # vertical, S = b0 / (a0 + a2 O^2 + O^4) has the antiderivative via partial fractions
    # b0/(r2 - r1) [atan(O/sqrt(r1))/sqrt(r1) - atan(O/sqrt(r2))/sqrt(r2)], r1,2 the roots
    # of x^2 + a2 x + a0
    b0, a0, a2 = 7.343623e-7, 0.00028855, 0.6803895
    r1, r2 = sorted(np.roots([1.0, a2, a0]).real * -1)
    F = lambda O: b0 / (r2 - r1) * (math.atan(O / math.sqrt(r1)) / math.sqrt(r1)  # noqa: E731
                                    - math.atan(O / math.sqrt(r2)) / math.sqrt(r2))
    lmin, lmax, speed = 3.0, 150.0, 100.0
    ref = F(2 * math.pi / lmin) - F(2 * math.pi / lmax)
    rms = L.rms_from_psd(lambda w: np.ones_like(w), erri_vertical_high, speed, lmin, lmax,
                         n=4000)
    # trapezoid on 4000 log points over a factor 50: 1e-6
    assert_allclose(rms ** 2, ref, rtol=1e-6, err_msg="PSD integral over the band")


def test_fullcar_floor_rms_centre_line_sees_no_crosslevel(car):
    # the car is left-right symmetric: crosslevel (antisymmetric) excites no vertical
    # motion of the centre line
    res = L.fullcar_floor_rms(car, erri_vertical_high, erri_crosslevel_high, 440 / 3.6,
                              3.0, 150.0, n=1500)
    for nm, r in res.items():
        assert r["crosslevel"] < 1e-9 * r["vertical"], f"{nm}: {r}"
        assert r["vertical"] > 0.0
    # front and rear differ (the excitation reaches the front first; |sum h_i e^{j th_i}|
    # != |sum h_i e^{-j th_i}| for complex h_i), but running backwards swaps them
    # exactly: |H_front(w; v)| = |H_rear(w; -v)| (fore-aft symmetric car)
    w = 2 * np.pi * np.geomspace(0.5, 40.0, 200)
    hf = L.profile_transfer(car, w, 440 / 3.6, "floor_front")
    hr = L.profile_transfer(car, w, -440 / 3.6, "floor_rear")
    # round-off of two solves: 1e-9
    assert_allclose(np.abs(hf), np.abs(hr), rtol=1e-9, err_msg="fore-aft mirror symmetry")


def test_energy_shares_two_mass_closed_form():
    # two masses m1 = 1, m2 = 4 on springs k1 = 10 (ground-1), k2 = 5 (1-2): for each
    # undamped mode phi the kinetic-energy share of mass i is m_i phi_i^2 / sum m phi^2,
    # with phi from the closed-form eigenvector of K - w^2 M (row 1: (k1 + k2 - w^2 m1)
    # phi_1 = k2 phi_2)
    m1, m2, k1, k2 = 1.0, 4.0, 10.0, 5.0
    s = L.LinearSystem.from_matrices([[m1, 0], [0, m2]], np.zeros((2, 2)),
                                     [[k1 + k2, -k2], [-k2, k2]], [1.0, 0.0])
    s.dof_groups = ["a", "b"]
    # w^2 from det(K - w^2 M) = 0: m1 m2 w^4 - (m1 k2 + m2 (k1 + k2)) w^2 + k1 k2 = 0
    b = m1 * k2 + m2 * (k1 + k2)
    w2 = np.array([(b - math.sqrt(b * b - 4 * m1 * m2 * k1 * k2)) / (2 * m1 * m2),
                   (b + math.sqrt(b * b - 4 * m1 * m2 * k1 * k2)) / (2 * m1 * m2)])
    phi = np.array([[k2 / (k1 + k2 - x * m1) for x in w2], [1.0, 1.0]])   # columns = modes
    groups, share = L.energy_shares(s, phi)
    want = np.array([[m1 * p[0] ** 2, m2 * p[1] ** 2] for p in phi.T])
    want /= want.sum(axis=1, keepdims=True)
    assert groups == ["a", "b"]
    assert_allclose(share, want, rtol=1e-12, err_msg="energy shares of the two modes")
    # a complex scaling of a mode does not change its shares
    _, share_c = L.energy_shares(s, phi * (0.3 - 2j))
    assert_allclose(share_c, want, rtol=1e-12, err_msg="shares of a complex-scaled mode")


def test_batched_outputs_and_band_variances_against_one_frequency_at_a_time(car):
    # reference: the dynamic stiffness solved at each frequency on its own,
    # (K + j w C - w^2 M) q = (B_u + j w B_v - w^2 B_a) u, and each output formed from
    # its rows; then the band variance by the trapezoidal rule of rms_from_psd's grid.
    # The batched path (one stacked solve, one product for all outputs) must give the
    # same numbers to round-off (1e-10: solves of a 10^9-conditioned dynamic stiffness)
    speed, lmin, lmax, n = 440 / 3.6, 3.0, 150.0, 60
    names = {"floor_centre": "acceleration", "floor_front": "acceleration",
             "contact_force_L1": "displacement", "secondary_FL": "velocity"}
    p_of = {"displacement": 0, "velocity": 1, "acceleration": 2}
    Om = np.geomspace(2 * np.pi / lmax, 2 * np.pi / lmin, n)
    w = speed * Om
    ref = np.zeros((n, len(names)), complex)
    u = np.exp(1j * w[:, None] * car.input_x[None] / speed)     # vertical profile
    for k, wk in enumerate(w):
        jw = 1j * wk
        Z = car.K + jw * car.damping(wk) - wk ** 2 * car.M
        q = np.linalg.solve(Z, (car.B_u + jw * car.B_v - wk ** 2 * car.B_a) @ u[k])
        for i, (nm, kind) in enumerate(names.items()):
            o = car.outputs[nm]
            qr, ur, qdr, udr, qddr, uddr = o.rows(car.n, len(car.input_names))
            y = (qr + jw * qdr - wk ** 2 * qddr) @ q + (ur + jw * udr - wk ** 2 * uddr) @ u[k]
            ref[k, i] = y * jw ** p_of[kind]
    got = np.sum(L.outputs_response(car, w, list(names)[:2], "acceleration")
                 * u[:, None, :], axis=2)
    assert_allclose(got, ref[:, :2], rtol=1e-10, err_msg="batched transfer, floor")
    var = L.band_variances(car, names, {"vertical": erri_vertical_high}, speed, lmin, lmax, n)
    S = erri_vertical_high(Om)
    want = [np.trapezoid(np.abs(ref[:, i]) ** 2 * S, Om) for i in range(len(names))]
    assert_allclose(var["vertical"], want, rtol=1e-10, err_msg="band variances by output kind")

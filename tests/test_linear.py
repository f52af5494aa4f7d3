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


# --------------------------------------------------------------------------
# the LTI machinery on systems small enough to solve by hand
# --------------------------------------------------------------------------

def test_from_matrices_fills_the_documented_defaults():
    # the documented defaults of LinearSystem.from_matrices: B_v zero, no FDA damping,
    # DOF names q0, q1, ... (also the groups and one output per DOF), inputs u0, u1, ...
    # at x = 0 on no rail side, no gravity, no FDA, an empty name
    M, K = np.diag([2.0, 3.0]), np.array([[500.0, -100.0], [-100.0, 300.0]])
    B = np.array([[1.0, 0.0], [0.0, 2.0]])
    s = L.LinearSystem.from_matrices(M, np.zeros((2, 2)), K, B, D_fda=np.eye(2))
    assert (s.dof_names, s.dof_groups, s.input_names) == (["q0", "q1"], ["q0", "q1"], ["u0", "u1"])
    assert s.name == "" and s.gravity is None and s.fda is None
    assert_allclose(np.r_[s.input_x, s.input_side], np.zeros(4), atol=0, err_msg="input x, side")
    assert_allclose(np.r_[s.B_v.ravel(), s.B_a.ravel()], np.zeros(8), atol=0, err_msg="B_v, B_a")
    # c_fda defaults to 0: the FDA pattern adds no damping at any frequency
    assert_allclose(s.damping(3.0), np.zeros((2, 2)), atol=0, err_msg="default c_fda = 0")
    # one output per DOF, the DOF itself: its response is the DOF's
    w = np.array([7.0])
    H = L.frequency_response(s, w)
    assert_allclose(L.output_response(s, w, "q1"), H[:, 1, :], rtol=1e-15, err_msg="output q1")
    named = L.LinearSystem.from_matrices(M, np.zeros((2, 2)), K, B, dof_names=("a", "b"), name="n")
    assert (named.dof_names, named.dof_groups, named.name) == (["a", "b"], ["a", "b"], "n")


def test_from_matrices_velocity_inputs_enter_as_j_omega_b_v():
    # one mass on a spring and a damper to two moving ends: m x'' = k (u0 - x) + c (u1' - x')
    # with B_u = [k, 0] and B_v = [0, c]: X/U0 = k / Z, X/U1 = j w c / Z with
    # Z = k + j w c - w^2 m (by hand)
    m, c, k = 4.0, 30.0, 900.0
    s = L.LinearSystem.from_matrices([[m]], [[c]], [[k]], [[k, 0.0]], B_v=[[0.0, c]])
    two = L.LinearSystem.from_matrices(np.eye(2), np.eye(2), np.eye(2), np.eye(2), B_v=np.eye(2))
    assert two.B_v.shape == (2, 2)
    w = np.array([5.0, 15.0, 40.0])
    Z = k + 1j * w * c - w ** 2 * m
    assert_allclose(L.frequency_response(s, w)[:, 0, :], np.c_[k / Z, 1j * w * c / Z],
                    rtol=1e-13, err_msg="transfer of a displacement and a velocity input")


def test_damping_adds_c_fda_of_omega_times_the_pattern():
    # C + c_fda(omega) D_fda, with c_fda(omega) = 100 + 10 omega (by hand: 230 at omega 13)
    s = L.LinearSystem.from_matrices([[1.0]], [[7.0]], [[50.0]], [1.0], D_fda=[[2.0]],
                                     c_fda=lambda w: 100.0 + 10.0 * np.asarray(w))
    assert_allclose(s.damping(13.0), [[7.0 + 2.0 * 230.0]], rtol=1e-15, err_msg="C + c(w) D")


def test_damped_modes_keep_one_mode_per_pair_and_every_real_root():
    # an underdamped 2-DOF chain has two conjugate pairs: two modes; an overdamped SDOF
    # (zeta = 2) has two real roots, -w_n (zeta -+ sqrt(zeta^2 - 1)), kept both
    under = L.LinearSystem.from_matrices(np.diag([1.0, 1.0]), 0.1 * np.eye(2),
                                         [[200.0, -100.0], [-100.0, 200.0]], [0.0, 1.0])
    dm = L.damped_modes(under)
    # undamped frequencies sqrt(100), sqrt(300) rad/s; zeta = 0.1 / (2 w): |lambda| = w
    assert_allclose(dm.freq_hz, np.sqrt([100.0, 300.0]) / (2 * np.pi), rtol=1e-12,
                    err_msg="|lambda| of the two pairs, sorted")
    assert_allclose(dm.damping_ratio, 0.1 / (2 * np.sqrt([100.0, 300.0])), rtol=1e-10,
                    err_msg="modal damping ratios")
    # the symmetric chain's modes share their energy 1:1, so the first group is taken
    assert dm.labels == ["q0", "q0"]
    assert dm.shapes.shape == (2, 2) and dm.energy.shape == (2, 2) and dm.groups == ["q0", "q1"]
    m, k = 1.0, 100.0
    zeta = 2.0
    over = L.LinearSystem.from_matrices([[m]], [[2 * zeta * math.sqrt(k * m)]], [[k]], [1.0])
    do = L.damped_modes(over)
    wn = math.sqrt(k / m)
    roots = wn * np.array([zeta - math.sqrt(zeta ** 2 - 1), zeta + math.sqrt(zeta ** 2 - 1)])
    assert_allclose(do.freq_hz, roots / (2 * np.pi), rtol=1e-12, err_msg="two real roots")
    assert_allclose(do.damping_ratio, [1.0, 1.0], rtol=1e-12, err_msg="a real root: ratio 1")


def test_damped_modes_of_a_frequency_dependent_damping():
    # c_fda(omega) = 2 omega: at omega_c = 10 the damping is 20 N s/m (zeta = 20 / (2 sqrt(k m)))
    s = L.LinearSystem.from_matrices([[1.0]], [[0.0]], [[400.0]], [1.0], D_fda=[[1.0]],
                                     c_fda=lambda w: 2.0 * np.asarray(w))
    with pytest.raises(ValueError, match=r"^c_fda depends on omega: give omega_c$"):
        L.damped_modes(s)
    assert_allclose(L.damped_modes(s, omega_c=10.0).damping_ratio, [20.0 / 40.0], rtol=1e-12,
                    err_msg="zeta at omega_c")
    # a constant c_fda with omega_c given: the constant
    const = s.with_c_fda(8.0)
    assert_allclose(L.damped_modes(const, omega_c=10.0).damping_ratio, [8.0 / 40.0], rtol=1e-12,
                    err_msg="zeta of a constant c_fda")
    assert_allclose(L.damped_modes(const).damping_ratio, [8.0 / 40.0], rtol=1e-12,
                    err_msg="zeta of a constant c_fda without omega_c")


def test_modes_find_returns_integer_indices():
    modes = L.modal_analysis(L.LinearSystem.from_matrices(np.eye(2), np.zeros((2, 2)),
                                                          np.diag([1.0, 4.0]), [1.0, 0.0]))
    # a label that no mode has: an empty index array that still indexes
    assert modes.find("absent").dtype.kind == "i"
    assert modes.freq_hz[modes.find("absent")].size == 0
    assert_allclose(modes.freq_hz[modes.find("q1")], [2.0 / (2 * np.pi)], rtol=1e-12,
                    err_msg="the mode of q1 (sqrt(4) rad/s)")
    # uncoupled DOFs: each mode's kinetic energy is all in its own DOF
    assert modes.groups == ["q0", "q1"]
    assert_allclose(modes.energy, np.eye(2), atol=1e-15, err_msg="energy shares")


def test_state_space_and_zoh_of_an_oscillator_by_hand():
    # m x'' + (c + c_fda d) x' + k x = b u: A = [[0, 1], [-k/m, -(c + c_fda d)/m]],
    # B = [[0], [b/m]]; for c = 0 the held-input step is exact in closed form:
    # Ad = [[cos wh, sin wh / w], [-w sin wh, cos wh]], Bd = b/k [1 - cos wh, w sin wh]
    m, k, b = 2.0, 800.0, 40.0
    s = L.LinearSystem.from_matrices([[m]], [[0.0]], [[k]], [[b, 2 * b]], D_fda=[[3.0]])
    A, B = L.state_space(s)
    assert_allclose(A, [[0, 1], [-k / m, 0]], atol=1e-15, err_msg="A")
    assert_allclose(B, [[0, 0], [b / m, 2 * b / m]], atol=1e-15, err_msg="B")
    A5, _ = L.state_space(s, c_fda=5.0)
    assert_allclose(A5[1, 1], -5.0 * 3.0 / m, rtol=1e-15, err_msg="c_fda times the pattern")
    s7 = s.with_c_fda(7.0)
    assert_allclose(L.state_space(s7)[0][1, 1], -7.0 * 3.0 / m, rtol=1e-15,
                    err_msg="the system's own c_fda")
    sw = s.with_c_fda(lambda w: 7.0 + np.asarray(w))       # taken at omega = 0
    assert_allclose(L.state_space(sw)[0][1, 1], -7.0 * 3.0 / m, rtol=1e-15,
                    err_msg="a frequency-dependent c_fda at omega = 0")
    w, h = math.sqrt(k / m), 0.013
    Ad, Bd = L.zoh(A, B, h)
    c_, s_ = math.cos(w * h), math.sin(w * h)
    assert_allclose(Ad, [[c_, s_ / w], [-w * s_, c_]], rtol=1e-12, atol=1e-14, err_msg="Ad")
    assert_allclose(Bd[:, 0], b / k * np.array([1 - c_, w * s_]), rtol=1e-12, err_msg="Bd")
    assert Bd.shape == (2, 2)


@pytest.mark.parametrize("field", ["B_v", "B_a"])
def test_state_space_refuses_input_rate_terms(field):
    from dataclasses import replace
    s = L.LinearSystem.from_matrices([[1.0]], [[0.0]], [[1.0]], [1.0])
    with pytest.raises(ValueError, match=r"^state_space needs B_v = B_a = 0 \(no contact damping\)$"):
        L.state_space(replace(s, **{field: np.ones((1, 1))}))


def _rel_sigmas_by_hand(s, speed, lmin, lmax, n, half_gauge=0.75):
    """rms (over the four points) of the FDA relative displacement and velocity of the
    system ``s`` (its c_fda taken as it is) under the ERRI 'high' spectra, from the
    matrices one frequency at a time (``_floor_by_hand``, below)."""
    rel = [f"fda_rel_{p}" for p in ("FL", "FR", "RL", "RR")]
    out = []
    for kind in ("displacement", "velocity"):
        var = _floor_by_hand(s, rel, kind, speed, lmin, lmax, n, half_gauge)
        out.append(math.sqrt(np.mean(var["vertical"] + var["crosslevel"])))
    return tuple(out)


def test_fullcar_quasi_linear_gaussian_fixed_point_by_hand():
    # the statistical linearization of C_q v|v|: c = sqrt(8/pi) C_q sigma_vrel, where
    # sigma_vrel is the rms over the four points of the relative velocity at that c
    # (reference: the integral written out above, on the default grid of 2000 points)
    speed, lmin, lmax = 440 / 3.6, 3.0, 150.0
    fda = preset("case5")
    res = L.fullcar_quasi_linear(None, fda, erri_vertical_high, erri_crosslevel_high, speed,
                                 lmin, lmax, law="gaussian")
    sd, sv = _rel_sigmas_by_hand(res["system"], speed, lmin, lmax, 2000)
    # the same sums on the same grid: 1e-9 (solves of a 1e9-conditioned dynamic stiffness)
    assert_allclose([res["sigma_rel"], res["sigma_vrel"]], [sd, sv], rtol=1e-9,
                    err_msg="sigma_rel, sigma_vrel at the fixed point")
    # the fixed point to Brent's rtol 1e-6
    assert_allclose(res["c_fda"], math.sqrt(8 / math.pi) * fda.C_q * sv, rtol=3e-6,
                    err_msg="c = sqrt(8/pi) C_q sigma_vrel")
    assert_allclose(res["amplitude"], math.sqrt(2) * sd, rtol=1e-12, err_msg="X = sqrt(2) sigma")
    Om = np.geomspace(2 * np.pi / lmax, 2 * np.pi / lmin, 2000)
    assert_allclose(res["frequency_response"], L.frequency_response(res["system"], speed * Om),
                    rtol=1e-12, atol=0, err_msg="its frequency response on the grid")
    # the floor it reports is that of the fixed point's car under both spectra
    floor = L.fullcar_floor_rms(res["system"], erri_vertical_high, erri_crosslevel_high, speed,
                                lmin, lmax, 2000)
    for pos in floor:
        assert_allclose(res["floor"][pos]["total"], floor[pos]["total"], rtol=1e-12,
                        err_msg=f"floor {pos}")
        assert res["floor"][pos]["crosslevel"] == floor[pos]["crosslevel"]
    with pytest.raises(ValueError, match=r"^solver='low-rank' needs a damping constant in w "
                                         r"\(law='gaussian'\)$"):
        L.fullcar_quasi_linear(None, fda, erri_vertical_high, erri_crosslevel_high, speed,
                               lmin, lmax, solver="low-rank")
    with pytest.raises(ValueError, match=r"^law must be 'harmonic' or 'gaussian', not 'cubic'$"):
        L.fullcar_quasi_linear(None, fda, erri_vertical_high, erri_crosslevel_high, speed,
                               lmin, lmax, law="cubic", n=20)


def test_fullcar_quasi_linear_harmonic_law_with_its_peak_factor_and_the_given_car():
    # the harmonic law (Eq. 2.43): c(w) = 8/(3 pi) C_q w X with X = peak_factor sigma_rel;
    # a heavier car body, a softer track, a stiffer contact and the flexible car body are
    # all passed on: the system is the full car of these parameters
    from ngt_fullcar.parameters import CarbodyParams
    speed, lmin, lmax, n = 300 / 3.6, 3.0, 80.0, 300
    v = VehicleParams(m_carbody=52000.0)
    tr = TrackModelParams(m_sleeper=250.0)
    co = ContactParams(k_contact=2.0e9)
    cb = CarbodyParams(model="flexible", bending_hz=9.0)
    fda = preset("case3")
    res = L.fullcar_quasi_linear(v, fda, erri_vertical_high, erri_crosslevel_high, speed, lmin,
                                 lmax, peak_factor=1.5, n=n, track=tr, contact=co, carbody=cb)
    want = L.full_car(v, tr, co, fda, carbody=cb)
    s = res["system"]
    assert s.dof_names == want.dof_names
    for m in ("M", "K", "C", "D_fda", "B_u"):
        assert_allclose(getattr(s, m), getattr(want, m), rtol=1e-15, atol=0, err_msg=m)
    sd, sv = _rel_sigmas_by_hand(s, speed, lmin, lmax, n)
    assert_allclose([res["sigma_rel"], res["sigma_vrel"]], [sd, sv], rtol=1e-9,
                    err_msg="sigmas at the fixed point")
    X = res["amplitude"]
    # the fixed point X = 1.5 sigma_rel(X) to Brent's rtol 1e-6
    assert_allclose(X, 1.5 * sd, rtol=3e-6, err_msg="X = peak_factor sigma_rel")
    assert_allclose(res["c_fda"], 8 / (3 * math.pi) * fda.C_q * 1.0 * X, rtol=1e-12,
                    err_msg="c_fda reported at 1 rad/s")
    assert_allclose(s.damping(20.0) - s.C, 8 / (3 * math.pi) * fda.C_q * 20.0 * X * s.D_fda,
                    rtol=1e-12, atol=0, err_msg="the law's damping at 20 rad/s")


def test_profile_transfer_uses_the_half_gauge_and_a_given_response(car):
    # crosslevel phi reaches input m as half_gauge side_m phi exp(j w x_m / v): the
    # response is linear in the half gauge (0.5 m against the default 0.75 m), and a
    # frequency response passed in is used as it is (here that of another damping)
    w, speed = np.array([8.0, 30.0]), 50.0
    a = L.profile_transfer(car, w, speed, "contact_force_L1", "displacement", "crosslevel")
    b = L.profile_transfer(car, w, speed, "contact_force_L1", "displacement", "crosslevel",
                           half_gauge=0.5)
    assert_allclose(b, a * 0.5 / 0.75, rtol=1e-12, err_msg="linear in the half gauge")
    with_fda = L.full_car(fda=preset("case5"))
    other = with_fda.with_c_fda(5.0e4)
    H = L.frequency_response(other, w)
    given = L.profile_transfer(with_fda, w, speed, "floor_front", "displacement", H=H)
    assert_allclose(given, L.profile_transfer(other, w, speed, "floor_front", "displacement"),
                    rtol=1e-12, err_msg="the given H")
    own = L.profile_transfer(with_fda, w, speed, "floor_front", "displacement")
    assert np.all(np.abs(given - own) > 1e-3 * np.abs(own)), "c_fda 0 against 5e4 N s/m"


# --------------------------------------------------------------------------
# the quarter cars, element by element
# --------------------------------------------------------------------------

def _by_elements(names, masses, links, fda=None):
    """M, C, K, D from elements: masses {dof: m}; links (a, b, k, c) between two DOFs
    (b None: to ground); fda (frame, plunger, spring_to): the FDA's 2x2 mass block
    ``M_total`` (docs/study.md section 2) on [frame, plunger], its plunger spring k_pi
    from the plunger to ``spring_to`` and its damping pattern on plunger - frame."""
    n = len(names)
    ix = {nm: i for i, nm in enumerate(names)}
    M, C, K, D = (np.zeros((n, n)) for _ in range(4))
    for nm, m in masses.items():
        M[ix[nm], ix[nm]] += m

    def link(A, a, b, v):
        g = np.zeros(n)
        g[ix[a]] = 1.0
        if b is not None:
            g[ix[b]] = -1.0
        A += v * np.outer(g, g)
    for a, b, k, c in links:
        link(K, a, b, k)
        link(C, a, b, c)
    if fda is not None:
        frame, plunger, to = fda
        j = [ix[frame], ix[plunger]]
        M[np.ix_(j, j)] += fda_obj.M_total
        link(K, plunger, to, fda_obj.k_pi)
        link(D, plunger, frame, 1.0)
    return M, C, K, D


fda_obj = preset("ngt-quarter")
GROUPS = {"z_c": "carbody bounce", "z_pi": "plunger", "z_b": "bogie bounce",
          "z_w": "wheelset bounce", "z_s": "track sleeper", "z_bal": "track ballast"}


def _check_system(s, names, M, C, K, D, B_u, B_v, masses, name, what):
    assert s.dof_names == names, what
    assert s.name == name, what
    for nm, want in (("M", M), ("C", C), ("K", K), ("D_fda", D)):
        assert_allclose(getattr(s, nm), want, rtol=1e-13, atol=0, err_msg=f"{what}: {nm}")
    assert_allclose(s.B_u[:, 0], B_u, rtol=1e-13, atol=0, err_msg=f"{what}: B_u")
    assert_allclose(s.B_v[:, 0], B_v, rtol=1e-13, atol=0, err_msg=f"{what}: B_v")
    assert s.B_u.shape == s.B_v.shape == s.B_a.shape == (len(names), 1)
    assert_allclose(np.r_[s.input_x, s.input_side], [0.0, 0.0], atol=0, err_msg=f"{what}: input")
    # gravity on the bodies only: the plunger and the fluid are neglected
    assert_allclose(s.gravity, [-G_ACC * masses.get(nm, 0.0) for nm in names], rtol=1e-15,
                    atol=0, err_msg=f"{what}: gravity")
    for i, nm in enumerate(names):        # one output per DOF: the DOF itself
        q, u, qd, ud, qdd, udd = s.outputs[nm].rows(s.n, 1)
        assert_allclose(np.r_[q, u, qd, ud, qdd, udd], np.r_[np.eye(len(names))[i],
                        np.zeros(2 * len(names) + 3)], atol=0, err_msg=f"{what}: {nm}")


def _evaluate(o, q, u, qd, ud, qdd=None, udd=None):
    n, n_in = len(q), len(u)
    qdd = np.zeros(n) if qdd is None else qdd
    udd = np.zeros(n_in) if udd is None else udd
    r = o.rows(n, n_in)
    return r[0] @ q + r[1] @ u + r[2] @ qd + r[3] @ ud + r[4] @ qdd + r[5] @ udd


def test_road_quarter_car_element_by_element():
    car = L.road_car()
    s = L.road_quarter_car()
    ms = {"z_c": car.m_c, "z_w": car.m_w}
    M, C, K, D = _by_elements(["z_c", "z_w"], ms, [("z_c", "z_w", car.k_c, car.c_c),
                                                  ("z_w", None, car.k_w, 0.0)])
    _check_system(s, ["z_c", "z_w"], M, C, K, D, [0, car.k_w], [0, 0], ms, car.name, "road")
    assert s.dof_groups == ["carbody bounce", "wheel bounce"] and s.input_names == ["z_0"]
    assert s.c_fda == car.c_fda_literature == 720.0 and "fda_rel" not in s.outputs
    assert L.road_quarter_car(c_fda=100.0).c_fda == 100.0
    # the tyre force on the wheel, k_w (z_0 - z_w), + up
    q, qd = np.array([0.01, 0.003]), np.array([0.2, -0.1])
    f = _evaluate(s.outputs["contact_force"], q, np.array([0.005]), qd, np.array([0.4]))
    assert_allclose(f, car.k_w * (0.005 - 0.003), rtol=1e-13, err_msg="tyre force")
    assert s.outputs["contact_force"].unit == "N"
    fda = preset("road-car")
    sf = L.road_quarter_car(fda=fda, c_fda=500.0)
    names = ["z_c", "z_pi", "z_w"]
    M, C, K, D = (np.zeros((3, 3)) for _ in range(4))
    j = [0, 1]
    M[np.ix_(j, j)] = fda.M_total
    M[0, 0] += car.m_c
    M[2, 2] = car.m_w
    g = np.array([1.0, 0, -1.0])
    K = car.k_c * np.outer(g, g) + fda.k_pi * np.outer([0, 1.0, -1.0], [0, 1.0, -1.0])
    K[2, 2] += car.k_w
    C = car.c_c * np.outer(g, g)
    D = np.outer([1.0, -1.0, 0], [1.0, -1.0, 0])
    _check_system(sf, names, M, C, K, D, [0, 0, car.k_w], [0, 0, 0], ms, car.name, "road+FDA")
    assert sf.dof_groups == ["carbody bounce", "plunger", "wheel bounce"] and sf.c_fda == 500.0
    assert sf.fda is fda
    qq = np.array([0.01, 0.05, 0.002])
    assert_allclose(_evaluate(sf.outputs["fda_rel"], qq, [0.0], qq, [0.0]), 0.04, rtol=1e-13,
                    err_msg="fda_rel = z_pi - z_c")


@pytest.mark.parametrize("placement", [None, "secondary", "primary"])
def test_rail_quarter_car_element_by_element(placement):
    car = L.manchester_benchmark_1_quarter()
    fda = None if placement is None else fda_obj
    kg, cg = 3.0e9, 2.0e5
    s = L.rail_quarter_car(car, fda, k_g=kg, c_g=cg, c_fda=800.0,
                           **({} if placement is None else {"placement": placement}))
    links = [("z_c", "z_b", car.k_s, car.c_s), ("z_b", "z_w", car.k_p, car.c_p),
             ("z_w", None, kg, cg)]
    ms = {"z_c": car.m_c, "z_b": car.m_b, "z_w": car.m_w}
    if placement is None:
        names, f = ["z_c", "z_b", "z_w"], None
    elif placement == "secondary":        # Eq. 2.48: frame on the car body, spring to the bogie
        names, f = ["z_c", "z_pi", "z_b", "z_w"], ("z_c", "z_pi", "z_b")
    else:                                 # Eq. 2.47: frame on the bogie, spring to the wheelset
        names, f = ["z_c", "z_b", "z_pi", "z_w"], ("z_b", "z_pi", "z_w")
    M, C, K, D = _by_elements(names, ms, links, f)
    iw = names.index("z_w")
    B_u, B_v = np.zeros(len(names)), np.zeros(len(names))
    B_u[iw], B_v[iw] = kg, cg
    _check_system(s, names, M, C, K, D, B_u, B_v, ms, car.name, f"placement {placement}")
    assert s.dof_groups == [GROUPS[nm] for nm in names] and s.input_names == ["z_0"]
    assert s.c_fda == 800.0 and s.fda is fda
    # the contact force on the wheel: k_g (z_0 - z_w) + c_g (z_0' - z_w')
    rng = np.random.default_rng(3)
    q, qd = rng.normal(size=len(names)), rng.normal(size=len(names))
    f_c = _evaluate(s.outputs["contact_force"], q, np.array([0.3]), qd, np.array([-0.2]))
    assert_allclose(f_c, kg * (0.3 - q[iw]) + cg * (-0.2 - qd[iw]), rtol=1e-12,
                    err_msg="contact force")
    if f is not None:
        want = q[names.index("z_pi")] - q[names.index(f[0])]
        assert_allclose(_evaluate(s.outputs["fda_rel"], q, [0.0], qd, [0.0]), want, rtol=1e-13,
                        err_msg="fda_rel = z_pi - frame")
    # the default contact: two wheels of ContactParams' stiffness, no damping
    d = L.rail_quarter_car(car)
    assert_allclose(d.B_u[-1, 0], 2 * ContactParams().k_contact, rtol=1e-15, err_msg="k_g default")
    assert d.c_fda == 0.0 and not np.any(d.B_v)
    with pytest.raises(ValueError, match=r"^placement must be 'secondary' or 'primary', not 'roof'$"):
        L.rail_quarter_car(car, fda_obj, placement="roof")


@pytest.mark.parametrize("placement", ["secondary", "primary"])
@pytest.mark.parametrize("k_contact", [None, 1.2e9])
def test_rail_quarter_car_on_track_b_element_by_element(placement, k_contact):
    # docs/study.md section 3: rail + sleeper m_s on 2 k23 / 2 c23, ballast 2 m_bal on
    # 2 k3 / 2 c3; a contact spring 2 k_contact / 2 c_contact from the wheel to the
    # rail, or (rigid contact) the rail following the wheel, z_s = z_w - u
    car = L.ngt_quarter_car()
    tr = TrackModelParams(m_sleeper=600.0, k_sleeper_support=1.0e8)
    c_contact = 1.0e4
    s = L.rail_quarter_car_track(car, fda_obj, track=tr, k_contact=k_contact,
                                 c_contact=c_contact, c_fda=900.0, placement=placement)
    m_s, m_bal = tr.m_sleeper + 2 * tr.m_rail, 2 * tr.m_ballast
    k23, c23 = 2 * tr.k_sleeper_support, 2 * tr.c_sleeper_support
    k3, c3 = 2 * tr.k_ballast_support, 2 * tr.c_ballast_support
    car_dofs = (["z_c", "z_pi", "z_b", "z_w"] if placement == "secondary"
                else ["z_c", "z_b", "z_pi", "z_w"])
    f = ("z_c", "z_pi", "z_b") if placement == "secondary" else ("z_b", "z_pi", "z_w")
    links = [("z_c", "z_b", car.k_s, car.c_s), ("z_b", "z_w", car.k_p, car.c_p),
             ("z_bal", None, k3, c3)]
    ms = {"z_c": car.m_c, "z_b": car.m_b, "z_w": car.m_w}
    rng = np.random.default_rng(5)
    if k_contact is not None:
        kq, cq = 2 * k_contact, 2 * c_contact
        names = car_dofs + ["z_s", "z_bal"]
        links += [("z_w", "z_s", kq, cq), ("z_s", "z_bal", k23, c23)]
        masses = dict(ms, z_s=m_s, z_bal=m_bal)
        M, C, K, D = _by_elements(names, masses, links, f)
        B_u, B_v = np.zeros(len(names)), np.zeros(len(names))
        B_u[names.index("z_w")], B_u[names.index("z_s")] = kq, -kq
        B_v[names.index("z_w")], B_v[names.index("z_s")] = cq, -cq
        _check_system(s, names, M, C, K, D, B_u, B_v, masses, car.name + " on track B", "spring")
        q, qd = rng.normal(size=len(names)), rng.normal(size=len(names))
        iw, i_s = names.index("z_w"), names.index("z_s")
        want = kq * (0.3 + q[i_s] - q[iw]) + cq * (-0.2 + qd[i_s] - qd[iw])
        got = _evaluate(s.outputs["contact_force"], q, np.array([0.3]), qd, np.array([-0.2]))
    else:
        names = car_dofs + ["z_bal"]
        # the rail mass moves with the wheelset; the sleeper support acts on z_w - u
        links += [("z_w", "z_bal", k23, c23)]
        masses = dict(ms, z_bal=m_bal)
        M, C, K, D = _by_elements(names, dict(ms, z_w=car.m_w + m_s, z_bal=m_bal), links, f)
        iw, ib = names.index("z_w"), names.index("z_bal")
        B_u, B_v = np.zeros(len(names)), np.zeros(len(names))
        B_u[iw], B_u[ib], B_v[iw], B_v[ib] = k23, -k23, c23, -c23
        grav = dict(masses, z_w=car.m_w + m_s)
        _check_system(s, names, M, C, K, D, B_u, B_v, grav,
                      car.name + " on track B (rigid contact)", "rigid")
        B_a = np.zeros(len(names)); B_a[iw] = m_s     # the rail's inertia - m_s (z_w - u)''
        assert_allclose(s.B_a[:, 0], B_a, rtol=1e-13, atol=0, err_msg="B_a")
        q, qd, qdd = (rng.normal(size=len(names)) for _ in range(3))
        u, ud, udd = 0.3, -0.2, 4.0
        zs, zsd, zsdd = q[iw] - u, qd[iw] - ud, qdd[iw] - udd
        # the rail's reaction on the wheel (+ up)
        want = -(m_s * zsdd + k23 * (zs - q[ib]) + c23 * (zsd - qd[ib]))
        got = _evaluate(s.outputs["contact_force"], q, np.array([u]), qd, np.array([ud]),
                        qdd, np.array([udd]))
        assert "z_s" not in s.outputs
    assert_allclose(got, want, rtol=1e-12, err_msg="contact force")
    assert s.dof_groups == [GROUPS[nm] for nm in names] and s.input_names == ["u"]
    assert s.c_fda == 900.0 and s.fda is fda_obj and s.outputs["contact_force"].unit == "N"
    want_rel = q[names.index("z_pi")] - q[names.index(f[0])]
    assert_allclose(_evaluate(s.outputs["fda_rel"], q, [0.0], qd, [0.0]), want_rel, rtol=1e-13,
                    err_msg="fda_rel")


def test_quarter_car_data_sets_by_name():
    # the three data sets of the study by their CLI names, with the table each comes from
    # in its name (reports print it); Table 4.3 and Table 4.10 values by hand
    mb1, ngt, road = (L.quarter_car_data(c) for c in ("mb1", "ngt", "road"))
    assert mb1.name == "Manchester benchmark 1 (Table 4.3)"
    assert ngt.name == "NGT quarter car (Table 4.10)"
    assert road.name == "road car (Table 3.1)"
    assert (mb1.m_c, mb1.k_s, ngt.m_c, ngt.c_s) == (8000.0, 4.3e5, 12000.0, 13035.0)
    from ngt_fullcar.paramtools import ParameterError
    with pytest.raises(ParameterError, match=r"^car = 'ngtt' is not allowed"):
        L.quarter_car_data("ngtt")


def test_quasi_linear_harmonic_against_the_hand_built_quarter_car_on_track():
    # tests/independent.py builds the NGT quarter car on track model B (rigid contact)
    # one equation per body; the fixed point X = |H_rel(w; c(w, X))| |U| with
    # c = 8/(3 pi) C_q w X must hold for its transfer functions, the outputs are its
    # responses times the (complex) input amplitude, and the rail's reaction on the
    # wheel follows from them by hand. U = 0.1 mm keeps X small, so that Brent's
    # tolerance (rtol 1e-10, not an absolute 2e-12 m) is what is tested
    import independent as I
    car, fda = L.ngt_quarter_car(), preset("ngt-quarter")
    s = L.rail_quarter_car_track(car, fda)
    omega, U = 2 * math.pi * 1.2, 1e-4 * np.exp(0.7j)
    res = L.quasi_linear_harmonic(s, omega, U)
    X = res.amplitude_rel
    geo = (fda.alpha, fda.R, fda.stroke, fda.beta, fda.k_pi, fda.m_pi)
    h = I.quarter_track_h((car.m_c, car.m_b, car.m_w, car.k_s, car.c_s, car.k_p, car.c_p),
                          omega, geo, X)
    # the fixed point to Brent's 1e-10 plus the round-off of two 5x5 / 6x6 solves
    assert_allclose(X, abs(h["rel"][0]) * abs(U), rtol=1e-9, err_msg="X = |H_rel| |U|")
    assert_allclose(res.outputs["z_c"], h["z_c"][0] * U, rtol=1e-8, err_msg="z_c amplitude")
    assert_allclose(res.outputs["fda_rel"], h["rel"][0] * U, rtol=1e-8, err_msg="rel amplitude")
    assert_allclose(res.c_fda, 8 / (3 * math.pi) * fda.C_q * omega * X, rtol=1e-13,
                    err_msg="c_fda = 8/(3 pi) C_q w X")
    assert res.omega == omega and res.q.shape == (s.n,)
    assert_allclose(res.q[s.dof("z_c")], h["z_c"][0] * U, rtol=1e-8, err_msg="q of z_c")
    # the rail's reaction on the wheel: -(m_s (z_w - u)'' + (k23 + j w c23)(z_w - u - z_bal))
    tr = TrackModelParams()
    m_s = tr.m_sleeper + 2 * tr.m_rail
    k23, c23 = 2 * tr.k_sleeper_support, 2 * tr.c_sleeper_support
    zw, zb = res.q[s.dof("z_w")], res.q[s.dof("z_bal")]
    jw = 1j * omega
    want = -(jw ** 2 * m_s * (zw - U) + (k23 + jw * c23) * (zw - U - zb))
    assert_allclose(res.outputs["contact_force"], want, rtol=1e-9, err_msg="contact force")
    with pytest.raises(ValueError, match=r"^the system has no FDA$"):
        L.quasi_linear_harmonic(L.rail_quarter_car_track(car), omega, U)


def test_quasi_linear_harmonic_spreads_a_scalar_input_over_every_input():
    # a scalar amplitude is the same amplitude at every input: for two inputs (an FDA
    # between two masses, each on its own base spring) the result equals that of [U, U]
    from dataclasses import replace
    fda = preset("road-car")
    s = L.LinearSystem.from_matrices(np.diag([300.0, 40.0]), np.diag([500.0, 0.0]),
                                     [[2.0e4, -1.0e4], [-1.0e4, 2.1e5]],
                                     [[1.0e4, 0.0], [0.0, 2.0e5]],
                                     D_fda=[[1.0, -1.0], [-1.0, 1.0]])
    rel = L.Output(np.array([-1.0, 1.0]), np.zeros(2))
    s = replace(s, fda=fda, outputs=dict(s.outputs, rel=rel))
    a = L.quasi_linear_harmonic(s, 9.0, 0.01, rel_output="rel")
    b = L.quasi_linear_harmonic(s, 9.0, [0.01, 0.01], rel_output="rel")
    assert_allclose(a.amplitude_rel, b.amplitude_rel, rtol=1e-12, err_msg="scalar = [U, U]")
    c = L.quasi_linear_harmonic(s, 9.0, [0.01, 0.0], rel_output="rel")
    assert abs(c.amplitude_rel - a.amplitude_rel) > 1e-3 * a.amplitude_rel


def test_contact_forces_of_the_3d_car_are_in_newtons():
    from ngt_fullcar.parameters import ModelParams
    from ngt_fullcar.vehicle import describe
    s = L.assemble(describe(ModelParams.from_dict({"lateral": {"model": "3d"}})))
    names = [k for k in s.outputs if k.startswith("contact_force_")]
    assert len(names) == 8 and all(s.outputs[k].unit == "N" for k in names)



def test_rail_quarter_car_on_track_b_defaults():
    # documented defaults: no FDA damping, and a contact spring without damping
    car = L.ngt_quarter_car()
    s = L.rail_quarter_car_track(car, fda_obj, k_contact=1.2e9)
    assert s.c_fda == 0.0 and not np.any(s.B_v)
    assert_allclose(s.B_u[s.dof("z_w"), 0], 2 * 1.2e9, rtol=1e-15, err_msg="2 k_contact")


def test_eliminate_dof_keeps_every_output_on_the_constrained_motion():
    # z2 = z1 + c u removed: each remaining output, evaluated on the reduced state, must
    # equal the original output on the full state that the constraint rebuilds (rows of
    # every order, the input part included); the masses add along the constraint
    M, K = np.diag([2.0, 3.0, 5.0]), np.array([[9.0, -4, 0], [-4, 11, -5], [0, -5, 7]])
    C = 0.1 * K
    s = L.LinearSystem.from_matrices(M, C, K, [[1.0], [0.0], [2.0]], name="chain")
    s.gravity = np.array([-20.0, -30.0, -50.0])
    rng = np.random.default_rng(2)
    rel = L.Output(rng.normal(size=3), rng.normal(size=1),
                   rng.normal(size=3), rng.normal(size=1), "N", rng.normal(size=3),
                   rng.normal(size=1))
    s.outputs["rel"] = rel
    for coeff in (None, -0.7):
        kw = {} if coeff is None else {"coeff": coeff}
        c = 1.0 if coeff is None else coeff             # the documented default: 1
        r = L.eliminate_dof(s, "q2", "q1", 0, **kw)
        assert r.dof_names == ["q0", "q1"] and r.name == "chain" and "q2" not in r.outputs
        assert_allclose(r.M, [[2.0, 0.0], [0.0, 8.0]], rtol=1e-15, err_msg="masses add")
        assert_allclose(r.gravity, [-20.0, -80.0], rtol=1e-15, err_msg="gravity adds")
        x, xd, xdd = (rng.normal(size=2) for _ in range(3))
        u, ud, udd = (rng.normal(size=1) for _ in range(3))
        full = lambda a, b: np.array([a[0], a[1], a[1] + c * b[0]])  # noqa: E731
        for nm in ("rel", "q0", "q1"):
            o, ro = s.outputs[nm], r.outputs[nm]
            q, uu, qd, uud, qdd, uudd = o.rows(3, 1)
            want = q @ full(x, u) + uu @ u + qd @ full(xd, ud) + uud @ ud + qdd @ full(xdd, udd) \
                + uudd @ udd
            rq, ru, rqd, rud, rqdd, rudd = ro.rows(2, 1)
            got = rq @ x + ru @ u + rqd @ xd + rud @ ud + rqdd @ xdd + rudd @ udd
            assert_allclose(got, want, rtol=1e-12, err_msg=f"{nm}, coeff {c}")
        assert r.outputs["rel"].unit == "N"
    no_g = L.eliminate_dof(L.LinearSystem.from_matrices(M, C, K, [1.0, 0.0, 2.0]), "q2", "q1", 0)
    assert no_g.gravity is None
    with_fda = L.LinearSystem.from_matrices(M, C, K, [1.0, 0.0, 2.0],
                                            D_fda=np.outer([0, -1, 1], [0, -1, 1]))
    with pytest.raises(ValueError, match=r"^the FDA must not act on the eliminated DOF$"):
        L.eliminate_dof(with_fda, "q2", "q1", 0)


def _floor_by_hand(s, names, kind, speed, lmin, lmax, n, half_gauge):
    """Vertical and crosslevel variances of outputs, from the matrices one frequency at a
    time: (K + j w C - w^2 M) q = (B_u + j w B_v - w^2 B_a) u with u_m = exp(j w x_m / v)
    (vertical) and half_gauge side_m exp(j w x_m / v) (crosslevel); each output from its
    rows, times (j w)^p for the kind; trapezoidal rule on n log-spaced wavenumbers."""
    p = {"displacement": 0, "velocity": 1, "acceleration": 2}[kind]
    Om = np.geomspace(2 * np.pi / lmax, 2 * np.pi / lmin, n)
    w = speed * Om
    h = {"vertical": np.zeros((n, len(names)), complex),
         "crosslevel": np.zeros((n, len(names)), complex)}
    for k, wk in enumerate(w):
        jw = 1j * wk
        Z = s.K + jw * s.damping(wk) - wk ** 2 * s.M
        ph = np.exp(jw * s.input_x / speed)
        for e, u in (("vertical", ph), ("crosslevel", half_gauge * s.input_side * ph)):
            q = np.linalg.solve(Z, (s.B_u + jw * s.B_v - wk ** 2 * s.B_a) @ u)
            for i, nm in enumerate(names):
                rq, ru, rqd, rud, rqdd, rudd = s.outputs[nm].rows(s.n, len(s.input_names))
                y = (rq + jw * rqd + jw ** 2 * rqdd) @ q + (ru + jw * rud + jw ** 2 * rudd) @ u
                h[e][k, i] = y * jw ** p
    S = {"vertical": erri_vertical_high(Om), "crosslevel": erri_crosslevel_high(Om)}
    return {e: np.trapezoid(np.abs(h[e]) ** 2 * S[e][:, None], Om, axis=0) for e in S}


def test_fullcar_floor_rms_off_the_centre_line_by_hand(car):
    # a secondary spring's deflection (off the centre line: the crosslevel reaches it)
    # on the default grid of 4000 wavenumbers and with a narrower gauge; without a
    # crosslevel spectrum that part is 0 and the total is the vertical part
    speed, lmin, lmax = 300 / 3.6, 3.0, 120.0
    names = ["secondary_FL", "floor_centre"]
    ref = _floor_by_hand(car, names, "displacement", speed, lmin, lmax, 4000, 0.6)
    got = L.fullcar_floor_rms(car, erri_vertical_high, erri_crosslevel_high, speed, lmin, lmax,
                              outputs=names, kind="displacement", half_gauge=0.6)
    for i, nm in enumerate(names):
        v, c = math.sqrt(ref["vertical"][i]), math.sqrt(ref["crosslevel"][i])
        # the same sums on the same grid: 1e-11 (a grid of 4001 points moves them 6e-11)
        assert_allclose(got[nm]["vertical"], v, rtol=1e-11, err_msg=f"{nm} vertical")
        assert_allclose(got[nm]["total"], math.hypot(v, c), rtol=1e-11, err_msg=f"{nm} total")
    c = math.sqrt(ref["crosslevel"][0])
    assert_allclose(got["secondary_FL"]["crosslevel"], c, rtol=1e-11, err_msg="crosslevel")
    assert c > 0.05 * math.sqrt(ref["vertical"][0])
    alone = L.fullcar_floor_rms(car, erri_vertical_high, None, speed, lmin, lmax,
                                outputs=names, kind="displacement", half_gauge=0.6)
    assert alone["secondary_FL"]["crosslevel"] == 0.0
    assert_allclose(alone["secondary_FL"]["total"], got["secondary_FL"]["vertical"], rtol=1e-14,
                    err_msg="the vertical part alone")
    default_gauge = L.fullcar_floor_rms(car, erri_vertical_high, erri_crosslevel_high, speed,
                                        lmin, lmax, outputs=names, kind="displacement")
    # the crosslevel amplitude is linear in the half gauge: 0.75 / 0.6
    assert_allclose(default_gauge["secondary_FL"]["crosslevel"], c * 0.75 / 0.6, rtol=1e-10,
                    err_msg="half gauge 0.75 m by default")


def test_profile_inputs_reach_only_the_rail_heights():
    # a vertical profile reaches every rail-height input with the delay of its position,
    # the crosslevel +-h on the left/right rail; the lateral track inputs of the car in 3-D
    # see neither; a quarter car (no side) sees no crosslevel
    from ngt_fullcar.parameters import ModelParams
    from ngt_fullcar.vehicle import describe
    s = L.assemble(describe(ModelParams.from_dict({"lateral": {"model": "3d"}})))
    w, v = np.array([3.0, 20.0]), 50.0
    z = np.array([k == "z" for k in s.input_kind])
    assert z.sum() == 8 and (~z).sum() == 4
    ph = np.exp(1j * w[:, None] * s.input_x[None] / v)
    assert_allclose(L.profile_inputs(s, w, v), np.where(z, ph, 0.0), rtol=1e-15, atol=0,
                    err_msg="vertical, the default")
    assert_allclose(L.profile_inputs(s, w, v, "crosslevel", 0.7),
                    np.where(z, 0.7 * s.input_side * ph, 0.0), rtol=1e-15, atol=0,
                    err_msg="crosslevel")
    q = L.rail_quarter_car(L.ngt_quarter_car())
    assert_allclose(L.profile_inputs(q, w, v, "crosslevel"), np.zeros((2, 1)), atol=0,
                    err_msg="a quarter car has no side")
    with pytest.raises(ValueError, match=r"^excitation must be 'vertical', 'crosslevel' or "
                                         r"'lateral', not 'twist'$"):
        L.profile_inputs(s, w, v, "twist")


def test_rms_from_psd_pairs_and_several_outputs():
    # sigma^2 = sum over the pairs of int |H|^2 S dOmega on the default 4000-point grid;
    # two outputs at once (columns) and two independent inputs, against the trapezoidal
    # sums written out (white noise S0 and an oscillator's |H|^2 by hand)
    speed, lmin, lmax = 20.0, 2.0, 50.0
    Om = np.geomspace(2 * np.pi / lmax, 2 * np.pi / lmin, 4000)
    H1 = lambda w: np.c_[1.0 / (100.0 - w ** 2 + 2j * w), 2.0 + 0 * w]  # noqa: E731
    H2 = lambda w: np.c_[0 * w + 0.5, 1.0 / (1.0 + 1j * w)]             # noqa: E731
    S1 = lambda O: 1e-6 + 0 * O                                          # noqa: E731
    S2 = lambda O: 1e-7 / (1.0 + O ** 2)                                 # noqa: E731
    got = L.rms_from_psd([H1, H2], [S1, S2], speed, lmin, lmax)
    w = speed * Om
    want = np.sqrt(np.trapezoid(np.abs(H1(w)) ** 2 * S1(Om)[:, None] + np.abs(H2(w)) ** 2
                                * S2(Om)[:, None], Om, axis=0))
    assert got.shape == (2,)
    assert_allclose(got, want, rtol=1e-13, err_msg="two outputs, two inputs")
    one = L.rms_from_psd(lambda w: 2.0 + 0 * w, S1, speed, lmin, lmax)
    assert_allclose(one, 2.0 * math.sqrt(1e-6 * (Om[-1] - Om[0])), rtol=1e-13, err_msg="flat")
    with pytest.raises(ValueError, match=r"^H_func and psd_func must pair up$"):
        L.rms_from_psd([H1, H2], [S1], speed, lmin, lmax)


def test_band_variances_defaults_a_missing_spectrum_and_a_given_response(car):
    # band_variances on its own: the default grid (4000) and half gauge (0.75 m) against
    # the sums written out; an excitation without a spectrum (None) is left out wherever it
    # stands; a frequency response passed in is used as it is (that of another damping)
    speed, lmin, lmax = 300 / 3.6, 3.0, 120.0
    names = {"secondary_FL": "displacement"}
    ref = _floor_by_hand(car, list(names), "displacement", speed, lmin, lmax, 4000, 0.75)
    got = L.band_variances(car, names, {"crosslevel": erri_crosslevel_high, "vertical": None},
                           speed, lmin, lmax)
    assert list(got) == ["crosslevel"]
    assert_allclose(got["crosslevel"], ref["crosslevel"], rtol=1e-11, err_msg="crosslevel")
    got = L.band_variances(car, names, {"crosslevel": None, "vertical": erri_vertical_high},
                           speed, lmin, lmax)
    assert list(got) == ["vertical"]
    assert_allclose(got["vertical"], ref["vertical"], rtol=1e-11, err_msg="vertical")
    with_fda = L.full_car(fda=preset("case5"))
    other = with_fda.with_c_fda(5.0e4)
    Om = np.geomspace(2 * np.pi / lmax, 2 * np.pi / lmin, 300)
    H = L.frequency_response(other, speed * Om)
    psds = {"vertical": erri_vertical_high, "crosslevel": erri_crosslevel_high}
    a = L.band_variances(with_fda, names, psds, speed, lmin, lmax, 300, H=H)
    b = L.band_variances(other, names, psds, speed, lmin, lmax, 300)
    c = L.band_variances(with_fda, names, psds, speed, lmin, lmax, 300)
    assert_allclose(a["vertical"], b["vertical"], rtol=1e-12, err_msg="the given H")
    assert abs(a["vertical"][0] - c["vertical"][0]) > 1e-3 * c["vertical"][0]
    fa = L.fullcar_floor_rms(with_fda, erri_vertical_high, erri_crosslevel_high, speed, lmin,
                             lmax, 300, H=H)
    fb = L.fullcar_floor_rms(other, erri_vertical_high, erri_crosslevel_high, speed, lmin,
                             lmax, 300)
    assert_allclose(fa["floor_front"]["total"], fb["floor_front"]["total"], rtol=1e-12,
                    err_msg="fullcar_floor_rms passes H on")


def test_full_car_names_its_dofs_and_groups_as_documented():
    # assemble's documented DOF names and the groups the mode labels use; the system's
    # FDA is the secondary one (the yaw FDAs are linearized into C), c_fda 0 by default
    from ngt_fullcar.parameters import ModelParams
    from ngt_fullcar.vehicle import describe
    s = L.full_car(fda=preset("case5"))
    assert s.c_fda == 0.0 and s.fda == preset("case5")
    group = dict(zip(s.dof_names, s.dof_groups))
    want = {"carbody_z": "carbody bounce", "carbody_pitch": "carbody pitch",
            "carbody_roll": "carbody roll", "bogie1_pitch": "bogie pitch", "ws3_roll":
            "wheelset roll", "sleeper2_z": "sleeper bounce", "sleeper2_roll": "sleeper roll",
            "ballast4_L": "ballast", "ballast4_R": "ballast", "plunger_FL": "plunger",
            "plunger_RR": "plunger"}
    assert {k: group.get(k) for k in want} == want
    assert sum(g == "plunger" for g in s.dof_groups) == 4
    assert sum(g == "ballast" for g in s.dof_groups) == 8
    p = ModelParams.from_dict({"lateral": {"model": "3d", "yaw_damper": "fda"}}).replace(
        fda=preset("case5"))
    s3 = L.assemble(describe(p))
    assert s3.fda == preset("case5") and s3.c_fda == 0.0
    assert sum(g == "plunger" for g in s3.dof_groups) == 8        # 4 secondary + 4 yaw


def test_yaw_dampers_and_the_flexible_car_body_in_the_dof_list():
    from ngt_fullcar.parameters import CarbodyParams, ModelParams
    from ngt_fullcar.vehicle import YawDamper, describe
    v = describe(ModelParams.from_dict({"lateral": {"model": "3d"}}))
    s = L.assemble(v)
    yaw = [nm for nm, g in zip(s.dof_names, s.dof_groups) if g == "yaw damper"]
    assert yaw == [f"{e.name}_x" for e in v.of_kind(YawDamper)] and len(yaw) == 4
    # the flexible car body: its bending mode at the parameter's frequency (the suspension
    # moves it by 0.1 %, measured), with the shell's 2 % modal damping plus what the
    # suspension adds (measured 2.55 %): passive elements can only add damping
    cb = CarbodyParams(model="flexible", bending_hz=9.0)
    f = L.full_car(carbody=cb)
    assert dict(zip(f.dof_names, f.dof_groups))["carbody_bending1"] == "carbody bending"
    d = L.damped_modes(f)
    i = d.find("carbody bending")
    assert len(i) == 1
    assert_allclose(d.freq_hz[i[0]], 9.0, rtol=5e-3, err_msg="bending frequency")
    assert cb.damping_ratio <= d.damping_ratio[i[0]] <= 0.035

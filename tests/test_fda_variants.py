"""The FDA variants of the study's section 6.3: the orifice FDA and the controlled
cross-section (docs/model/fda_variants.md).

References: hand arithmetic of the loss and inertia terms, the plain FDA as the
limit of both variants, the energy balance with the actuator work, the closed-form
response of the discrete actuator, and ``fda.reference_response`` (scipy DOP853) for
the FMU and the native element under prescribed motion.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ngt_fullcar import fda as F
from ngt_fullcar.errors import ParameterError
from ngt_fullcar.fda import ControllerState, FDAParams, preset

CASE5 = preset("case5")


def orifice(d_factor=0.5, **kw) -> FDAParams:
    """Case 5 with an orifice of d_factor times the channel diameter."""
    return CASE5.replace(variant="orifice", orifice_d=d_factor * CASE5.channel_diameter, **kw)


def active(controller="adaptive", **kw) -> FDAParams:
    return CASE5.replace(variant="active", controller=controller, **kw)


@dataclasses.dataclass(frozen=True)
class Undamped(FDAParams):
    """The FDA without its pressure loss (C_q -> 0), for the energy balances."""

    @property
    def C_q(self):
        return 0.0

    def C_q_of(self, alpha):
        return 0.0 * np.asarray(alpha, dtype=float)


def rest(t):
    return 0.0, 0.0, 0.0, 0.0, 0.0


# --------------------------------------------------------------------------
# the orifice
# --------------------------------------------------------------------------

def test_orifice_loss_and_inertia_by_hand():
    f = orifice(0.5)
    a = math.pi * 0.071 ** 2 / 100          # case 5: R 0.071 m, alpha 100
    l = 0.73 / (1 + 2 * 0.72)
    # d_o = d/2: a / a_o = 4; K_o = (4 / 0.61 - 1)^2; the 2 mm plate adds 2 mm x 3
    K_o = (4 / 0.61 - 1) ** 2
    assert_allclose(f.orifice_loss, K_o, rtol=1e-12, err_msg="K_o")
    assert_allclose(f.l_inertia, l + 0.002 * 3, rtol=1e-12, err_msg="inertia length")
    assert_allclose(f.m_F, 880 * a * (l + 0.006), rtol=1e-12, err_msg="m_F with orifice")
    cq = 0.5 * 880 * 100 ** 2 * (0.44 + 0.99 ** 2 + K_o) * math.pi * 0.071 ** 2
    assert_allclose(f.C_q, cq, rtol=1e-12, err_msg="C_q with orifice")
    # the orifice multiplies the loss (K_o = 31 against sum_zeta = 1.42), the inertia
    # grows by 2 %: "the damping grows while the fluid inertance stays"
    assert f.C_q / CASE5.C_q > 20 and f.m_F / CASE5.m_F < 1.03


def test_orifice_fully_open_is_the_plain_fda():
    # a_o -> a and C_d -> 1: K_o and the extra inertia vanish (to round-off of pi)
    f = orifice(1.0, c_d=1.0)
    assert f.orifice_loss < 1e-28
    for name in ("m_F", "C_q", "plunger_effective_mass", "car_added_mass"):
        assert_allclose(getattr(f, name), getattr(CASE5, name), rtol=1e-13, err_msg=name)
    motion = F.harmonic_motion(0.004, 0.008, 1.7, 0.4)
    t = np.linspace(0, 2, 401)
    ra, rb = F.reference_response(f, motion, t), F.reference_response(CASE5, motion, t)
    for k in ("z_pi", "force_car", "force_bogie"):
        assert_allclose(ra[k], rb[k], rtol=0, atol=1e-9 * np.abs(rb[k]).max(), err_msg=k)


def test_active_with_alpha_fixed_is_the_plain_fda():
    # the active variant with the passive controller: alpha stays at its design value
    motion = F.harmonic_motion(0.004, 0.008, 1.7, 0.4)
    t = np.linspace(0, 2, 2001)
    ra = F.reference_response(active("passive"), motion, t)
    rb = F.reference_response(CASE5, motion, t)
    assert np.all(ra["alpha"] == CASE5.alpha) and np.all(ra["alpha_dot"] == 0)
    for k in ("z_pi", "force_car", "force_bogie"):
        # two DOP853 integrations at 1e-11 (one over 2000 pieces): 1e-8 of the peak
        assert_allclose(ra[k], rb[k], rtol=0, atol=1e-8 * np.abs(rb[k]).max(), err_msg=k)


# --------------------------------------------------------------------------
# the controlled cross-section: energy, controller laws, actuator
# --------------------------------------------------------------------------

def _energy(f, r):
    m22 = f.rho_A_l * (r["alpha"] + 2 * f.beta) + f.m_pi
    return 0.5 * m22 * r["v_pi"] ** 2 + 0.5 * f.k_pi * r["z_pi"] ** 2


@pytest.mark.parametrize("moving", [False, True])
def test_energy_change_equals_actuator_work(moving):
    # undamped plunger on its spring, frame at rest: T = 1/2 M22(alpha) v^2. With alpha
    # fixed E is conserved; with alpha(t) moving between 20 and 180 the change of E is
    # the actuator's work -1/2 int alpha' dM22/dalpha v^2 dt (both to integration accuracy)
    f = Undamped(**active("external").to_dict())
    cmd = (lambda t: 100.0 + 80 * math.sin(2 * math.pi * 1.3 * t)) if moving else (lambda t: 100.0)
    t = np.arange(0.0, 2.0, 1e-3)
    r = F.reference_response(f, rest, t, z_pi0=0.003, alpha_ext=cmd)
    E = _energy(f, r)
    assert_allclose(E - E[0], r["work_act"], rtol=0, atol=1e-9 * E[0], err_msg="energy balance")
    if moving:
        assert r["alpha"].max() - r["alpha"].min() > 100        # alpha really moved
        assert abs(r["work_act"][-1]) > 0.05 * E[0]             # and did work
    else:
        assert_allclose(E, E[0], rtol=1e-9, err_msg="energy conserved at fixed alpha")



def test_sampled_actuator_power_sums_to_the_actuator_work():
    # the reference's P_act samples (alpha' of each interval) sum to the work that its
    # ODE integrates, to the O(h) of sampling at the interval's start (measured 3 % of
    # the largest work); the undamped plunger of the energy test, alpha moving 20-180
    f = Undamped(**active("external").to_dict())
    t = np.arange(0.0, 2.0, 1e-3)
    r = F.reference_response(f, rest, t, z_pi0=0.003,
                             alpha_ext=lambda t: 100.0 + 80 * math.sin(2 * math.pi * 1.3 * t))
    w = np.concatenate([[0.0], np.cumsum(r["p_act"][:-1]) * 1e-3])
    assert abs(r["work_act"][-1]) > 1e-3 and np.abs(r["p_act"]).max() > 0
    assert_allclose(w, r["work_act"], rtol=0, atol=0.06 * np.abs(r["work_act"]).max(),
                    err_msg="sampled actuator power against its work")

def test_controller_laws():
    f = active("skyhook")
    st = ControllerState.start(f, 4)
    # skyhook: the damper force C_q v_rel|v_rel| on the car body opposes the car's
    # velocity when v_c v_rel < 0 -> most damping (alpha_max), else least (alpha_min)
    cmd = F.alpha_command(f, st, np.array([1.0, 1.0, -1.0, -1.0]), np.array([-1.0, 1.0, 1.0, -1.0]))
    assert_allclose(cmd, [f.alpha_max, f.alpha_min, f.alpha_max, f.alpha_min], rtol=0)
    g = active("adaptive", adaptive_gain=0.5)
    st = ControllerState.start(g, 3)
    # the running amplitude X = sqrt(2 ms): at X = x0 alpha itself, at 2 x0 alpha (1 + g),
    # at 0 alpha (1 - g)
    st.mean_square[:] = 0.5 * (np.array([1.0, 2.0, 0.0]) * g.adaptive_x0) ** 2
    # (X is floored at 1e-12 m, 5e-10 of x0)
    assert_allclose(F.alpha_command(g, st, 0, 0), g.alpha * np.array([1.0, 1.5, 0.5]), rtol=1e-9)



def test_skyhook_at_zero_velocity_and_external_without_command():
    # v_c v_rel = 0: the damper force does not oppose the car's velocity (it is zero, or
    # the car is at rest), so the law's "else" holds: alpha_min (no division, no <=)
    f = active("skyhook")
    st = ControllerState.start(f, 3)
    cmd = F.alpha_command(f, st, np.array([-1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    assert_allclose(cmd, f.alpha_min, rtol=0, err_msg="skyhook at v_c v_rel = 0")
    # one FDA unless told: the state of ControllerState.start has one entry
    assert ControllerState.start(f).alpha.shape == (1,)
    assert ControllerState.start(f).mean_square.shape == (1,)
    # the external controller needs its command: this exact line
    with pytest.raises(ParameterError) as err:
        F.alpha_command(active("external"), st, 0.0, 0.0)
    assert str(err.value) == ("controller = 'external' needs alpha_cmd (the FMU input "
                              "alpha_cmd_in)")
    # an external command outside [alpha_min, alpha_max] is clipped at both ends
    fe = active("external")
    assert_allclose(F.alpha_command(fe, st, 0.0, 0.0, alpha_ext=np.array([1.0, 1e9, 50.0])),
                    [fe.alpha_min, fe.alpha_max, 50.0], rtol=0, err_msg="command clip")


def test_outputs_with_a_resting_cross_section_are_the_fixed_fdas():
    # alpha given without alpha' (the default: at rest) is the FDA with that alpha fixed:
    # the same plunger acceleration, car-body force and no actuator power; per element
    # of arrays (three states at once)
    f = CASE5
    z_pi, v_pi = np.array([0.01, -0.02, 0.0]), np.array([0.3, -0.1, 0.05])
    z_c, v_c, a_c, z_b = np.array([0.0, 0.01, -0.01]), np.array([0.1, 0.2, -0.3]), \
        np.array([1.0, -2.0, 0.5]), np.array([-0.005, 0.0, 0.002])
    fixed = F.outputs(f, z_pi, v_pi, z_c, v_c, a_c, z_b)
    resting = F.outputs(f, z_pi, v_pi, z_c, v_c, a_c, z_b, alpha=np.full(3, f.alpha))
    for key in ("a_pi", "force_car", "force_bogie", "dp"):
        assert_allclose(resting[key], fixed[key], rtol=1e-12, err_msg=key)
    assert_allclose(F.plunger_acceleration(f, z_pi, v_pi, z_c, v_c, a_c, z_b, alpha=f.alpha),
                    fixed["a_pi"], rtol=1e-12, err_msg="plunger acceleration, alpha at rest")
    for out in (fixed, resting):
        assert np.shape(out["p_act"]) == (3,) and np.all(out["p_act"] == 0.0), out["p_act"]

def test_actuator_first_order_lag_and_rate_limit():
    # a step of the command from 100 to 120: the discrete lag gives
    # alpha_n = 120 - 20 (1 - 2 pi f h)^n (explicit Euler of the first-order lag)
    f = active("external", actuator_hz=10.0, alpha_rate=1e6)
    st, h = ControllerState.start(f), 1e-3
    a = []
    for _ in range(200):
        F.controller_step(f, st, 0.0, 0.0, 0.0, h, alpha_ext=120.0)
        a.append(st.alpha[0])
    n = np.arange(1, 201)
    assert_allclose(a, 120 - 20 * (1 - 2 * math.pi * 10 * h) ** n, rtol=1e-12, err_msg="lag")
    # after 1/(2 pi f) = 15.9 ms the lag has covered 1 - 1/e within the O(f h) of Euler
    assert abs((a[15] - 100) / 20 - (1 - math.exp(-1))) < 0.02
    # with a rate limit of 500/s a command step of 150 runs as a ramp of 0.5 per step
    f2 = active("external", alpha_rate=500.0)
    st2 = ControllerState.start(f2)
    steps = [F.controller_step(f2, st2, 0.0, 0.0, 0.0, h, alpha_ext=200.0)[1][0] for _ in range(20)]
    assert_allclose(steps, 500.0, rtol=1e-12, err_msg="rate-limited ramp")
    # and alpha never leaves [alpha_min, alpha_max]
    for _ in range(2000):
        F.controller_step(f2, st2, 0.0, 0.0, 0.0, h, alpha_ext=1e9)   # clipped to alpha_max
    assert f2.alpha_max - 1e-9 < st2.alpha[0] <= f2.alpha_max



def test_a_fast_actuator_overshoots_and_alpha_is_held_at_its_limits():
    # 2 pi f_a h = 1.5: the explicit step a0 + h 2 pi f_a (cmd - a0) passes the command
    # by half the distance, so a command at a limit would carry alpha 50 % of the way
    # beyond it; the clip holds alpha exactly at alpha_max (alpha_min), and alpha' is the
    # rate of the clipped step
    h = 1e-3
    f = active("external", actuator_hz=1.5 / (2 * math.pi * h), alpha_rate=1e9)
    for cmd, limit in ((f.alpha_max, f.alpha_max), (f.alpha_min, f.alpha_min)):
        st = ControllerState.start(f)
        a0, rate, _ = F.controller_step(f, st, 0.0, 0.0, 0.0, h, alpha_ext=cmd)
        assert st.alpha[0] == limit, (cmd, st.alpha)
        assert_allclose(rate, (limit - a0) / h, rtol=1e-12, err_msg="rate of the clipped step")
        assert abs(a0[0] + 1.5 * (cmd - a0[0]) - limit) > 1.0   # the overshoot was real


def test_estimator_step_is_h_over_tau():
    # one step of the running mean square from 0 with s_rel = 2 mm: (h / tau) s^2
    # (tau = 0.25 s, so h tau and h / tau differ by 16x)
    f = active("adaptive", adaptive_tau=0.25)
    st = ControllerState.start(f, 2)
    st.mean_square[:] = [0.0, 1e-6]
    F.controller_step(f, st, 0.0, 0.0, np.array([0.002, 0.0]), 1e-3)
    assert_allclose(st.mean_square, [1e-3 / 0.25 * 0.002 ** 2, 1e-6 * (1 - 1e-3 / 0.25)],
                    rtol=1e-12, err_msg="estimator step")


@pytest.mark.filterwarnings("ignore:divide by zero:RuntimeWarning")  # scipy's step-size guess
def test_reference_response_failures_are_named():
    # a car-body acceleration that turns NaN makes the integration fail (no step size
    # meets the tolerance): the reference says so instead of returning NaN, in the fixed
    # and in the active branch; an unknown alpha hold is one line naming it
    bad = lambda t: (0.0, 0.0, np.nan if t > 0.1 else 0.0, 0.0, 0.0)  # noqa: E731
    t = np.linspace(0.0, 0.6, 7)
    for f in (CASE5, active("adaptive")):
        with pytest.raises(RuntimeError) as err:
            F.reference_response(f, bad, t)
        assert str(err.value).startswith("reference integration failed: Required step size"), \
            str(err.value)
    with pytest.raises(ParameterError) as err:
        F.reference_response(active("adaptive"), lambda t: (0.0,) * 5, t, alpha_hold="mid")
    assert str(err.value) == "alpha_hold = 'mid' is not allowed: must be one of linear, end"


def test_active_reference_is_time_invariant_and_keeps_its_tolerance_on_coarse_grids():
    # the plunger and its controller do not know the clock: started at t0 = 0.3 s on
    # the shifted motion, the adaptive FDA gives the same alpha and forces as from 0
    # (the controller's period is the grid spacing, not an absolute time)
    motion = F.harmonic_motion(0.004, 0.008, 1.7, 0.4)
    f = active("adaptive", adaptive_tau=0.05)
    t = np.linspace(0.0, 0.3, 301)
    r0 = F.reference_response(f, motion, t)
    r1 = F.reference_response(f, lambda tt: motion(tt - 0.3), t + 0.3)
    assert np.ptp(r0["alpha"]) > 1.0        # the controller moved alpha
    for k in ("alpha", "z_pi", "force_car"):
        assert_allclose(r1[k], r0[k], rtol=0, atol=1e-9 * np.abs(r0[k]).max(), err_msg=k)
    assert_allclose(r1["t"], t + 0.3, rtol=1e-15, err_msg="the output times")
    # the active branch integrates each interval at the given tolerance: on a coarse
    # grid (0.05 s) the passive-controller active FDA still equals the plain one to
    # 1e-8 of the peak (measured 1.6e-11; at solve_ivp's default rtol 1e-3, 1.8e-4)
    tc = np.linspace(0.0, 2.0, 41)
    ra = F.reference_response(active("passive"), motion, tc)
    rb = F.reference_response(CASE5, motion, tc)
    for k in ("z_pi", "force_car", "force_bogie"):
        assert_allclose(ra[k], rb[k], rtol=0, atol=1e-8 * np.abs(rb[k]).max(), err_msg=k)
    # the active reference needs a uniform grid: this exact line
    with pytest.raises(ValueError) as err:
        F.reference_response(f, motion, np.array([0.0, 0.001, 0.003]))
    assert str(err.value) == "the active variant's reference needs uniformly spaced t_eval"


def test_atan_sign_and_the_alpha_bound():
    # the atan smoothing (2/pi) atan(atf v) against values of atan: 1/2 at atf v = 1
    # (atan 1 = pi/4), odd, 1 - 2/(pi x) + O(x^-3) far out (x = atf v = 1e4)
    f = CASE5.replace(sign_mode="atan", atf=200.0)
    v = np.array([1 / 200.0, -1 / 200.0, 50.0, 0.0])
    assert_allclose(f.sign_factor(v), [0.5, -0.5, 1 - 2 / (np.pi * 1e4), 0.0], rtol=1e-12,
                    atol=1e-15, err_msg="atan sign")
    assert_allclose(f.damping_force(v[:1]), f.C_q * v[0] ** 2 * 0.5, rtol=1e-12)
    # alpha must exceed 1 (a wide section wider than the narrow one), any alpha above is
    # allowed: 1.5 builds, 1.0 is refused with this exact line
    assert CASE5.replace(alpha=1.5).alpha == 1.5
    with pytest.raises(ParameterError) as err:
        CASE5.replace(alpha=1.0)
    assert str(err.value) == ("alpha = 1.0 is not allowed: must be a number in (1, 100000] "
                              "(area ratio A/a of wide to narrow section)")


#: every check of FDAParams.validate: the change, and the one line it must give
VALIDATE_MESSAGES = [
    (dict(R=0.0), "R = 0.0 is not allowed: must be a finite number > 0"),
    (dict(stroke=-1.0), "stroke = -1.0 is not allowed: must be a finite number > 0"),
    (dict(beta=0.0), "beta = 0.0 is not allowed: must be a finite number > 0"),
    (dict(rho=0.0), "rho = 0.0 is not allowed: must be a finite number > 0"),
    (dict(k_pi=-5.0), "k_pi = -5.0 is not allowed: must be a finite number > 0"),
    (dict(atf=0.0), "atf = 0.0 is not allowed: must be a finite number > 0"),
    (dict(actuator_hz=0.0), "actuator_hz = 0.0 is not allowed: must be a finite number > 0"),
    (dict(alpha_rate=0.0), "alpha_rate = 0.0 is not allowed: must be a finite number > 0"),
    (dict(adaptive_tau=0.0), "adaptive_tau = 0.0 is not allowed: must be a finite number > 0"),
    (dict(adaptive_x0=0.0), "adaptive_x0 = 0.0 is not allowed: must be a finite number > 0"),
    (dict(m_pi=-0.1), "m_pi = -0.1 is not allowed: must be a finite number >= 0"),
    (dict(sign_mode="sgn"), "sign_mode = 'sgn' is not allowed: must be one of exact, atan"),
    (dict(variant="hydraulic"),
     "variant = 'hydraulic' is not allowed: must be one of passive, orifice, active"),
    (dict(variant="active", controller="pid"),
     "controller = 'pid' is not allowed: must be one of passive, skyhook, adaptive, external, "
     "scheduled"),
    (dict(adaptive_gain=5.0), "adaptive_gain = 5.0 is not allowed: must be in [-4, 4]"),
    (dict(adaptive_gain=-4.5), "adaptive_gain = -4.5 is not allowed: must be in [-4, 4]"),
    (dict(alpha_min=200.0, alpha_max=150.0),
     "alpha_min = 200.0, alpha_max = 150.0 are not allowed: must be 1 < alpha_min <= alpha_max "
     "<= 100000"),
    (dict(variant="active", alpha=5.0), "alpha = 5.0 is not allowed for the active variant: "
     "must be in [alpha_min, alpha_max] = [10.0, 200.0]"),
    (dict(controller="skyhook"), "controller = 'skyhook' is not allowed for variant 'passive': "
     "controllers need variant = 'active'"),
    (dict(c_d=0.0), "c_d = 0.0 is not allowed: must be in (0, 1]"),
    (dict(c_d=1.01), "c_d = 1.01 is not allowed: must be in (0, 1]"),
    (dict(orifice_t=-1.0), "orifice_t = -1.0 is not allowed: must be a finite number >= 0"),
    (dict(variant="orifice", orifice_d=1.0), "orifice_d = 1.0 is not allowed: must be in "
     "(0, 0.0142] m (the channel diameter, 2 sqrt(a/pi))"),
    (dict(variant="orifice", orifice_t=10.0, orifice_d=0.005),
     "orifice_t = 10.0 is not allowed: must be < the channel length l = 0.29918 m"),
]


@pytest.mark.parametrize("changes, message", VALIDATE_MESSAGES)
def test_every_fda_check_is_one_exact_line(changes, message):
    # the exact line, so a check that names the wrong parameter or range fails
    with pytest.raises(ParameterError) as err:
        CASE5.replace(**changes)
    assert str(err.value) == message


def test_an_orifice_as_long_as_the_channel_and_an_unknown_preset_are_refused():
    # the orifice plate must be shorter than the channel: orifice_t = l exactly is out
    ln = CASE5.l
    with pytest.raises(ParameterError) as err:
        CASE5.replace(variant="orifice", orifice_d=0.005, orifice_t=ln)
    assert str(err.value) == (f"orifice_t = {ln!r} is not allowed: must be < the channel "
                              f"length l = {ln:.6g} m")
    with pytest.raises(ParameterError) as err:
        preset("case9")
    assert str(err.value).startswith("fda preset = 'case9' is not allowed: must be one of "
                                     "case1, case2, case3, case4, case5"), str(err.value)


def test_fda_checks_accept_their_bounds():
    # the edges of each range are allowed: gain +-4, alpha_min = alpha_max, an alpha_min
    # just above 1, c_d = 1, an orifice as wide as the channel, m_pi = 0, orifice_t = 0
    d = CASE5.channel_diameter
    for changes in (dict(adaptive_gain=4.0), dict(adaptive_gain=-4.0), dict(c_d=1.0),
                    dict(alpha_min=100.0, alpha_max=100.0), dict(alpha_min=1.5, alpha_max=150.0),
                    dict(m_pi=0.0), dict(orifice_t=0.0),
                    dict(variant="active", alpha=10.0), dict(variant="active", alpha=200.0),
                    dict(variant="orifice", orifice_d=d)):
        f = CASE5.replace(**changes)
        assert all(getattr(f, k) == v for k, v in changes.items()), changes

def test_estimator_running_mean_square():
    # a sine stroke of amplitude 3 mm: the mean square converges to X^2 / 2 (tau = 1 s;
    # after 10 s the start value is forgotten to exp(-10); the ripple at 2 f is < 2 %)
    f = active("adaptive")
    st, h = ControllerState.start(f), 1e-3
    for k in range(10000):
        F.controller_step(f, st, 0.0, 0.0, 0.003 * math.sin(2 * math.pi * 1.5 * k * h), h)
    assert_allclose(math.sqrt(2 * st.mean_square[0]), 0.003, rtol=0.02, err_msg="amplitude")


# --------------------------------------------------------------------------
# bad input: one line naming the parameter
# --------------------------------------------------------------------------

@pytest.mark.parametrize("changes, needle", [
    ({"variant": "orifice", "orifice_d": 0.02}, "orifice_d = 0.02 is not allowed: must be in (0, 0.0142"),
    ({"variant": "orifice", "orifice_d": 0.0}, "orifice_d = 0.0 is not allowed"),
    ({"alpha_min": 150.0, "alpha_max": 120.0}, "1 < alpha_min <= alpha_max"),
    ({"alpha_min": 1.0}, "1 < alpha_min"),
    ({"alpha": 1.0}, "alpha = 1.0 is not allowed"),
    ({"actuator_hz": -10.0}, "actuator_hz"),
    ({"variant": "active", "controller": "fuzzy"}, "controller"),
    ({"controller": "skyhook"}, "controllers need variant = 'active'"),
    ({"variant": "active", "alpha": 250.0}, "[alpha_min, alpha_max]"),
    ({"c_d": 1.5}, "c_d = 1.5 is not allowed"),
])
def test_bad_variant_parameters(changes, needle):
    with pytest.raises(ParameterError) as err:
        CASE5.replace(**changes)
    assert needle in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("argv, needle", [
    (["--variant", "orifice", "--orifice-d-mm", "50"], "--orifice-d-mm = 50 is not allowed: must be in (0, 14.2] mm"),
    (["--variant", "active", "--controller", "fuzzy"], "invalid choice: 'fuzzy'"),
    (["--controller", "skyhook"], "controllers need variant = 'active'"),
])
def test_cli_rejects_bad_variants_in_one_line(capsys, argv, needle):
    from ngt_fullcar.cli import main
    assert main(["run", "--case", "5", "--duration-s", "6", *argv]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err and len(err.strip().splitlines()) == 1, err


def test_toml_rejects_bad_variants_in_one_line(tmp_path, capsys):
    from ngt_fullcar.cli import main
    f = tmp_path / "p.toml"
    f.write_text('[fda]\nvariant = "active"\ncontroller = "skyhook"\nalpha_min = 300.0\n')
    assert main(["run", "--case", "5", "--params", str(f)]) == 2
    err = capsys.readouterr().err
    assert "alpha_min = 300.0" in err and len(err.strip().splitlines()) == 1, err
    f.write_text('[fda]\nvariant = "active"\ncontroller = "external"\n')
    assert main(["run", "--case", "5", "--params", str(f)]) == 2
    assert "alpha_cmd_in" in capsys.readouterr().err


# --------------------------------------------------------------------------
# the FMU and the native element against the reference, prescribed motion
# --------------------------------------------------------------------------

VARIANT_CONFIGS = {
    "orifice": orifice(0.5),
    "adaptive": active("adaptive", adaptive_x0=0.001),
    "skyhook": active("skyhook"),
    # a 0.5 s window and threshold 0.3: the share of the 1.7 Hz stroke rate crosses 0.35
    # after about 1.9 s, so alpha goes 100 -> alpha_low -> alpha_high within the 2 s
    "scheduled": active("scheduled", sched_window=0.5, sched_threshold=0.3),
}


def _reference(f, motion, t, z0, v0):
    ref = F.reference_response(f, motion, t, z_pi0=z0, v_pi0=v0, alpha_hold="end")
    if "alpha" in ref:
        # the car force after a step carries the rate of the step just finished
        ad_prev = np.concatenate([[0.0], ref["alpha_dot"][:-1]])
        mot = np.array([motion(x) for x in t]).T
        ref["force_car"] = F.outputs(f, ref["z_pi"], ref["v_pi"], mot[0], mot[1], mot[2], mot[3],
                                     ref["alpha"], ad_prev)["force_car"]
    return ref


@pytest.mark.parametrize("name", list(VARIANT_CONFIGS))
def test_fmu_variants_match_reference(name):
    from ngt_fullcar.model.fda_fmu import OUTPUT_NAMES, FDAFmuBank, harmonic_with_rates
    f = VARIANT_CONFIGS[name]
    full = harmonic_with_rates(0.004, 0.008, 1.7, 0.4)
    dt = 1e-3                                   # the communication step = control period
    t = np.arange(0, 2.0 + dt / 2, dt)
    m = np.array([full(x) for x in t])
    with FDAFmuBank(None, [f], internal_step=5e-5) as bank:
        y = [bank.initialize(0.0, m[0:1, :5])[0]]
        al = [bank.get_variant_outputs()[0]]
        for k in range(len(t) - 1):
            y.append(bank.step(t[k], dt, m[k:k + 1, :5], m[k:k + 1, 5:])[0])
            al.append(bank.get_variant_outputs()[0])
    y, al = np.array(y), np.array(al)
    ref = _reference(f, lambda x: full(x)[:5], t, m[0, 3], m[0, 4])
    for j, key in enumerate(("force_car", "force_bogie", "z_pi", "s_rel", "dp")):
        peak = np.abs(ref[key]).max()
        # measured 1e-6..1.2e-5 of the peak at dt = 1 ms (the O(dt^2) extrapolation of the
        # inputs within a step, as for the plain FDA): 5e-5
        assert_allclose(y[:, j], ref[key], rtol=0, atol=5e-5 * peak, err_msg=f"{name} {OUTPUT_NAMES[j]}")
    if "alpha" in ref:
        assert_allclose(al[:, 0], ref["alpha"], rtol=0, atol=1e-5, err_msg=f"{name} alpha")
        assert np.ptp(ref["alpha"]) > 50            # the controller moved alpha
    else:
        assert_allclose(al[:, 0], f.alpha, rtol=0)  # the orifice FDA's alpha is fixed


def _native_prescribed(f, h=1e-3, T=2.0):
    from exudyn.itemInterface import MarkerNodeCoordinate, ObjectConnectorCoordinate
    from ngt_fullcar.model._exu import OVT, Builder, simulation_settings
    from ngt_fullcar.model.fda_native import NativeController, add_native_fda, is_controlled
    motion = F.harmonic_motion(0.004, 0.008, 1.7, 0.4)
    b = Builder()
    mbs = b.mbs
    car, nc = b.vertical_mass(50.0, [0, 0, 1.0], gravity=False)
    bog, nb = b.vertical_mass(10.0, [0, 0, 0.5], gravity=False)
    nf = add_native_fda(b, car, [0, 0, 0], [0, 0, 1.0], bog, [0, 0, 0], [0, 0, 0.5], f)
    for node, k in ((nc, 0), (nb, 3)):
        mk = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        mbs.AddObject(ObjectConnectorCoordinate(
            markerNumbers=[b._ground_coord_marker, mk],
            offsetUserFunction=lambda mbs_, t, i, lo, k=k: motion(t)[k]))
    z = motion(0.0)
    mbs.SetNodeParameter(nc, "initialCoordinates", [z[0]])
    mbs.SetNodeParameter(nc, "initialVelocities", [z[1]])
    mbs.SetNodeParameter(nb, "initialCoordinates", [z[3]])
    mbs.SetNodeParameter(nb, "initialVelocities", [z[4]])
    mbs.SetNodeParameter(nf.follower_node, "initialVelocities", [0, 0, z[1]])
    mbs.SetNodeParameter(nf.plunger_node, "initialCoordinates", [z[3]])
    mbs.SetNodeParameter(nf.plunger_node, "initialVelocities", [z[4]])
    b.sensor_node("zp", nf.plunger_node, OVT.Coordinates)
    ctrl = None
    if is_controlled(f):
        ctrl = NativeController(mbs, [nf], f, h, int(round(T / h)))
        mbs.SetPreStepUserFunction(lambda mbs_, t: (ctrl.step(t), True)[1])
    mbs.Assemble()
    if ctrl is not None:
        ctrl.initialize()
    ss = simulation_settings(h, T, 0.8, 1e-12, False, h)
    ss.timeIntegration.reuseConstantMassMatrix = ctrl is None
    mbs.SolveDynamic(ss)
    t = b.stored("zp")[:, 0]
    zp = b.stored("zp")[:, 1] + z[3] * 0      # Node1D displacement from the reference 1.0 m
    ref = F.reference_response(f, motion, t, z_pi0=z[3], v_pi0=z[4], alpha_hold="end")
    return t, zp, ref, ctrl


@pytest.mark.parametrize("name", ["orifice", "adaptive"])
def test_native_variants_match_reference(name):
    f = VARIANT_CONFIGS[name]
    t, zp, ref, ctrl = _native_prescribed(f)
    peak = np.abs(ref["z_pi"]).max()
    err = np.abs(zp - ref["z_pi"]).max() / peak
    if ctrl is None:
        # the orifice FDA is the plain element with other constants: generalized-alpha
        # at h = 1 ms against DOP853 as in test_model_fda_native (measured 1e-5): 1e-4
        assert err < 1e-4, f"{name}: plunger error {err:.2e} of the peak"
        return
    # M_f jumps from step to step, and generalized-alpha carries its algorithmic
    # acceleration across the jump: first order in h (measured 4.7e-4 at 1 ms, 2.3e-4 at
    # 0.5 ms, 1.2e-4 at 0.25 ms with alpha moving 100 -> 200): 1e-3, and halving h halves it
    assert err < 1e-3, f"{name}: plunger error {err:.2e} of the peak"
    t2, zp2, ref2, _ = _native_prescribed(f, h=5e-4)
    err2 = np.abs(zp2 - ref2["z_pi"]).max() / peak
    assert 1.6 < err / err2 < 2.5, f"first-order convergence: {err:.2e} -> {err2:.2e}"
    s = ctrl.series(t)
    assert_allclose(s["fda_alpha"][:, 0], ref["alpha"], rtol=0, atol=0.02,
                    err_msg=f"{name}: alpha native vs reference (measured 8e-3)")


def test_native_skyhook_statistics_match_reference():
    # on-off switching amplifies the first-order difference above into switching a step
    # earlier or later, so the trajectories part; their statistics do not: over 4 s the
    # rms stroke agrees within 0.06 % and the mean alpha within 1.4 % (measured)
    f = VARIANT_CONFIGS["skyhook"]
    t, zp, ref, ctrl = _native_prescribed(f, T=4.0)
    motion = F.harmonic_motion(0.004, 0.008, 1.7, 0.4)
    s_rel = zp - np.array([motion(x)[0] for x in t])
    rms = lambda x: float(np.sqrt(np.mean(x ** 2)))  # noqa: E731
    assert_allclose(rms(s_rel), rms(ref["s_rel"]), rtol=2e-3, err_msg="rms stroke")
    assert_allclose(ctrl.series(t)["fda_alpha"][:, 0].mean(), ref["alpha"].mean(), rtol=3e-2,
                    err_msg="mean alpha")


# --------------------------------------------------------------------------
# the FMU's checks
# --------------------------------------------------------------------------

def _fmu_instance(kind="cs"):
    import tempfile
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Model, FMU2Slave
    from ngt_fullcar import fmu_build
    path = fmu_build.fmu_path()
    md = read_model_description(str(path))
    unzip = extract(str(path), unzipdir=tempfile.mkdtemp(prefix="fda_var_"))
    cls = FMU2Slave if kind == "cs" else FMU2Model
    ident = (md.coSimulation if kind == "cs" else md.modelExchange).modelIdentifier
    s = cls(guid=md.guid, unzipDirectory=unzip, modelIdentifier=ident, instanceName="v")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    return s, {v.name: v.valueReference for v in md.modelVariables}


@pytest.mark.parametrize("reals, ints, needle", [
    ({"orifice_d": 0.03}, {}, "orifice_d"),                   # wider than the channel
    ({"alpha_min": 150.0, "alpha_max": 120.0}, {}, "alpha_min"),
    ({"actuator_hz": -10.0}, {}, "actuator_hz"),
    ({}, {"controller": 7}, "controller"),
    ({"alpha": 1.0}, {}, "alpha"),
])
def test_fmu_rejects_bad_variant_parameters(reals, ints, needle):
    from fmpy.fmi1 import FMICallException
    s, vr = _fmu_instance()
    try:
        with pytest.raises(FMICallException):
            if reals:
                s.setReal([vr[k] for k in reals], list(reals.values()))
            if ints:
                s.setInteger([vr[k] for k in ints], list(ints.values()))
            s.exitInitializationMode()
    finally:
        s.freeInstance()


def test_fmu_model_exchange_refuses_controllers():
    # the controllers are sampled once per doStep: model exchange has no doStep
    from fmpy.fmi1 import FMICallException
    s, vr = _fmu_instance("me")
    try:
        s.setInteger([vr["controller"]], [2])
        with pytest.raises(FMICallException):
            s.exitInitializationMode()
    finally:
        s.freeInstance()


def test_existing_variable_names_stay_valid():
    # the variables of the first FMU version keep their names and value references
    _, vr = _fmu_instance()
    old = {"alpha": 0, "R": 1, "stroke": 2, "beta": 3, "rho": 4, "m_pi": 5, "k_pi": 6, "atf": 7,
           "internal_step": 8, "sign_mode": 9, "car_pos_in": 10, "carvel_in": 11, "caracc_in": 12,
           "frame_pos_in": 13, "framevel_in": 14, "carforce_out": 20, "frameforce_out": 21,
           "plunger_pos_out": 22, "s_rel_out": 23, "dp_out": 24}
    assert {k: vr[k] for k in old} == old
    for k in ("orifice_d", "c_d", "alpha_min", "alpha_max", "actuator_hz", "controller",
              "alpha_cmd_in", "alpha_out"):
        assert k in vr, k


# --------------------------------------------------------------------------
# the full car: FMU against native, and what the summary records
# --------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("name, tol", [("orifice", 5e-3), ("adaptive", 5e-3), ("skyhook", 5e-3),
                                       ("scheduled", 5e-3)])
def test_full_car_fmu_matches_native(name, tol):
    from ngt_fullcar.parameters import ModelParams
    from ngt_fullcar.simulate import run
    from ngt_fullcar.spec import RunSpec
    # on the full car the strokes are ~10 mm: x0 = 8 mm keeps the adaptive alpha moving
    f = VARIANT_CONFIGS[name] if name != "adaptive" else active("adaptive", adaptive_x0=0.008)
    if name == "scheduled":
        # threshold 0.15, 2 s window: on Test Track 3 at 440 km/h (3-150 m) alpha switches
        # between 11.8 and 199 (measured mean 113); native and FMU 0.02 % apart
        f = active("scheduled", alpha=11.8, sched_threshold=0.15, sched_window=2.0)
    p = ModelParams.from_dict({"run": {"duration": 20.0}}).replace(fda=f)
    res = {m: run(RunSpec(p, "case5", m, None)) for m in ("native", "fmu")}
    a, b = res["native"].summary, res["fmu"].summary
    # the bound is 0.5 % on the rms (measured, 20 s: orifice 0.1 %, adaptive
    # 0.3 %, skyhook 0.1 %, scheduled 0.02 %). The skyhook was 1.1 % apart until native refreshed its
    # Jacobian when alpha, and with it M_f, moved (fda_native.JACOBIAN_ALPHA_CHANGE)
    for key in ("rms_acc_z_m_s2", "rms_acc_z_dyn_m_s2", "a_w_rms_m_s2"):
        for pos in ("front", "centre", "rear"):
            assert_allclose(b[key][pos], a[key][pos], rtol=tol,
                            err_msg=f"{name}: {key} {pos} FMU vs native")
    # the stroke is the FDA's own, more sensitive output: 3 x the bound
    assert_allclose(b["fda_rms_s_rel_m"], a["fda_rms_s_rel_m"], rtol=3 * tol, err_msg="stroke")
    assert a["fda_variant"] == b["fda_variant"] == f.variant
    if f.variant == "active":
        assert a["fda_controller"] == b["fda_controller"] == f.controller
        for k in ("mean", "min", "max"):
            assert_allclose(b["fda_alpha"][k], a["fda_alpha"][k], rtol=0.05, err_msg=f"alpha {k}")
        assert f.alpha_min <= a["fda_alpha"]["min"] <= a["fda_alpha"]["max"] <= f.alpha_max
        assert 0 <= a["fda_alpha"]["share_at_max"] <= 1
        assert a["fda_actuator_power_W"]["mean_abs_per_fda"] > 0


def test_reference_response_against_the_closed_form_undamped_plunger():
    # frame at rest, bogie point z_b = A sin(w t), no loss: M22 z'' = -k (z - z_b), from
    # rest: z(t) = A w0^2 / (w0^2 - w^2) (sin w t - (w / w0) sin w0 t), w0^2 = k / M22
    f = Undamped(**CASE5.to_dict())
    A, fb = 0.004, 1.3
    w = 2 * math.pi * fb
    m22 = f.M_total[1, 1]
    w0 = math.sqrt(f.k_pi / m22)

    def motion(t):
        return 0.0, 0.0, 0.0, A * math.sin(w * t), A * w * math.cos(w * t)
    t = np.linspace(0.0, 3.0, 601)
    r = F.reference_response(f, motion, t)
    z = A * w0 ** 2 / (w0 ** 2 - w ** 2) * (np.sin(w * t) - (w / w0) * np.sin(w0 * t))
    v = A * w0 ** 2 / (w0 ** 2 - w ** 2) * (w * np.cos(w * t) - w * np.cos(w0 * t))
    assert_allclose(r["t"], t, rtol=0)
    assert_allclose(r["z_pi"], z, rtol=0, atol=1e-9 * np.abs(z).max(), err_msg="z_pi closed form")
    assert_allclose(r["v_pi"], v, rtol=0, atol=1e-9 * np.abs(v).max(), err_msg="v_pi closed form")
    assert_allclose(r["force_bogie"], f.k_pi * (z - A * np.sin(w * t)), rtol=0,
                    atol=1e-8 * f.k_pi * A, err_msg="spring force")


def test_harmonic_motion_derivatives():
    # velocity and acceleration of the prescribed motion are its derivatives (central
    # differences, 1e-6 s: error ~ (w h)^2 / 6); the default phase is 0
    mo = F.harmonic_motion(0.003, 0.007, 2.1, 0.6)
    m0 = F.harmonic_motion(0.003, 0.007, 2.1)
    h = 1e-6
    for t in (0.0, 0.13, 0.71):
        p, m, c = np.array(mo(t + h)), np.array(mo(t - h)), np.array(mo(t))
        assert_allclose((p[0] - m[0]) / (2 * h), c[1], rtol=1e-7, err_msg="z_c'")
        assert_allclose((p[1] - m[1]) / (2 * h), c[2], rtol=1e-7, err_msg="z_c''")
        assert_allclose((p[3] - m[3]) / (2 * h), c[4], rtol=1e-7, err_msg="z_b'")
        w = 2 * math.pi * 2.1
        assert_allclose(m0(t)[3], 0.007 * math.sin(w * t), rtol=1e-14, atol=1e-18)
        assert_allclose(c[3], 0.007 * math.sin(w * t + 0.6), rtol=1e-14)


def test_derived_quantities_and_the_alpha_functions():
    f = CASE5
    d = f.derived()
    # the report's dict is the properties, and the equivalent damping 8/(3 pi) C_q w X
    for key, val in [("m_F_kg", f.m_F), ("C_q_Ns2_m2", f.C_q), ("A_m2", f.A), ("a_m2", f.a),
                     ("l_m", f.l), ("L_m", f.L), ("sum_zeta", f.sum_zeta),
                     ("plunger_effective_mass_kg", f.plunger_effective_mass),
                     ("inerter_constant_kg", f.inerter_constant),
                     ("car_added_mass_kg", f.car_added_mass), ("orifice_loss", 0.0),
                     ("l_inertia_m", f.l), ("tuning_frequency_Hz", f.tuning_frequency)]:
        assert_allclose(d[key], val, rtol=1e-15, err_msg=key)
    assert_allclose(f.equivalent_damping(7.0, 0.004), 8 / (3 * math.pi) * f.C_q * 7.0 * 0.004,
                    rtol=1e-15, err_msg="equivalent damping")
    # the alpha functions at the design alpha are the FDA's own values; dM/dalpha is the
    # derivative of M_f(alpha) (central difference, step 1e-4: error ~1e-8)
    assert_allclose(f.M_f_of(f.alpha), f.M_f, rtol=1e-13, err_msg="M_f(alpha)")
    assert_allclose(f.C_q_of(f.alpha), f.C_q, rtol=1e-13, err_msg="C_q(alpha)")
    for al in (20.0, 100.0, 180.0):
        fd = (f.M_f_of(al + 1e-4) - f.M_f_of(al - 1e-4)) / 2e-4
        assert_allclose(f.dM_f_dalpha(al), fd, rtol=1e-7, atol=1e-9, err_msg=f"dM/dalpha at {al}")
        # M_f(alpha) = rho A l [[(1-a)^2/a, 1-a], [1-a, a + 2 beta]] by hand
        r = 880 * math.pi * 0.071 ** 2 * 0.73 / 2.44
        assert_allclose(f.M_f_of(al), r * np.array([[(1 - al) ** 2 / al, 1 - al], [1 - al, al + 1.44]]),
                        rtol=1e-13, err_msg=f"M_f({al}) by hand")
    assert_allclose(f.rho_A_l, 880 * math.pi * 0.071 ** 2 * 0.73 / 2.44, rtol=1e-14)


def test_alpha_functions_are_vectorized():
    # the native controller evaluates four FDAs at once: arrays of alpha give arrays of
    # matrices, each equal to the scalar evaluation
    f = CASE5
    al = np.array([20.0, 80.0, 150.0, 199.0])
    M, dM, cq = f.M_f_of(al), f.dM_f_dalpha(al), f.C_q_of(al)
    assert M.shape == dM.shape == (4, 2, 2) and cq.shape == (4,)
    for i, a in enumerate(al):
        assert_allclose(M[i], f.M_f_of(float(a)), rtol=1e-15, err_msg=f"M_f({a})")
        assert_allclose(dM[i], f.dM_f_dalpha(float(a)), rtol=1e-15, err_msg=f"dM({a})")
        assert_allclose(cq[i], f.replace(alpha=float(a)).C_q, rtol=1e-13, err_msg=f"C_q({a})")


@pytest.mark.parametrize("alpha, alpha_dot, v_c, v_pi", [(40.0, 3.0, 0.12, -0.05),
                                                         (12.0, -50.0, -0.3, 0.2),
                                                         (150.0, 400.0, 0.02, 0.09)])
def test_actuator_power_is_the_rate_of_the_mass_matrix(alpha, alpha_dot, v_c, v_pi):
    # P = -1/2 alpha' z'^T (dM_f/dalpha) z' with dM_f/dalpha from central differences of
    # M_f(alpha) itself, not from the closed form under test (difference error ~1e-10)
    f = active("skyhook")
    M = lambda a: np.asarray(f.M_f_of(np.array([a])))[0]   # noqa: E731
    h = 1e-4 * alpha
    dM = (M(alpha + h) - M(alpha - h)) / (2 * h)
    v = np.array([v_c, v_pi])
    assert_allclose(F.actuator_power(f, alpha, alpha_dot, v_c, v_pi),
                    -0.5 * alpha_dot * v @ dM @ v, rtol=1e-7, err_msg="actuator power")


def test_derived_quantities_against_the_study_by_hand():
    """Every quantity the report shows, from the study's formulas written out for case 5
    (alpha 100, R 71 mm, S 0.73 m, beta 0.72, rho 880, m_pi 0.2 kg, k_pi 140 kN/m), not
    from the properties they are built of; m_F also against Table 5.1's 0.04 kg."""
    d = CASE5.derived()
    A = math.pi * 0.071 ** 2                       # wide section
    l_ = 0.73 / (1 + 2 * 0.72)                     # S = 2 L + l, L = beta l
    mF = 880 * (A / 100) * l_                      # rho a l
    zeta = 0.44 + (1 - 1 / 100) ** 2
    hand = {"A_m2": A, "a_m2": A / 100, "l_m": l_, "L_m": 0.72 * l_, "m_F_kg": mF,
            "sum_zeta": zeta, "C_q_Ns2_m2": 0.5 * 880 * 100 ** 2 * zeta * A,
            "plunger_effective_mass_kg": 0.2 + mF * (100 ** 2 + 2 * 100 * 0.72),
            "inerter_constant_kg": mF * 100 * 99,
            "car_added_mass_kg": mF * 99 ** 2 * (0.2 + 2 * mF * 100 * 0.72)
            / (0.2 + mF * (100 ** 2 + 144)),
            "tuning_frequency_Hz": math.sqrt(140e3 / (0.2 + mF * (100 ** 2 + 144))) / (2 * math.pi)}
    for key, val in hand.items():
        assert_allclose(d[key], val, rtol=1e-12, err_msg=key)
    assert_allclose(d["m_F_kg"], 0.04, atol=0.005)       # Table 5.1 gives two decimals

"""The wheel-rail element of real profiles, against independent references.

* the compiled law against its Python twin (the same law written twice);
* Nadal's limit: a wheel on its flange, sliding sideways with Polach's saturated creep,
  carries Y/Q = (tan g - mu) / (1 + mu tan g) (the force balance of the flange contact);
* the element on the tables of a cone with Kalker's linear creep against the textbook
  conical element: the eigenvalues of Exudyn's linearization of the car against the
  linear model's, and Wickens' critical speed of a single wheelset in the time domain;
* S1002 on 60E1 in Test Track 3's canted curve: the forces on the car balance its weight
  and its centripetal force (rail plane exact at 0.11 rad of cant);
* a lifted wheel carries nothing.
"""

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ngt_fullcar.constants import G_ACC
from ngt_fullcar.model.elements.profile_contact import ContactBank
from ngt_fullcar.parameters import ModelParams
from ngt_fullcar.profiles import ContactGeometry, rail_60e1, wheel_s1002
from ngt_fullcar.profiles.dynamic import cone_tables, profile_tables
from ngt_fullcar.profiles.law import CREEP, wheelset_forces
from ngt_fullcar.simulate import growth_rate, ideal_track_response, run
from ngt_fullcar.spec import RunSpec
from ngt_fullcar.stability import eigen
from ngt_fullcar.track.excitation import build_excitation
from ngt_fullcar.vehicle import ProfileContact, describe

from test_lateral import WS, crossing_frequency, wheelset_vehicle, wickens_critical_speed

E, NU = 2.1e11, 0.25
GS = E / (2 * (1 + NU))


@pytest.fixture(scope="module")
def s1002_tables():
    return profile_tables(ContactGeometry(wheel_s1002(0.01), rail_60e1(0.01)), E, NU, 76.5e3)


def _params(creep="polach", spin=1, speed=100.0):
    return {"r0": 0.46, "b0": 0.75, "k": 1.5e9, "c": 2e5, "load": 76.5e3, "mu": 0.4, "G": GS,
            "nu": NU, "speed": speed, "x": 1.25, "creep": CREEP[creep], "spin": spin,
            "free": (False, True, True, True, False, True)}


@pytest.mark.parametrize("creep, spin", [("polach", 1), ("linear", 0), ("linear", 1)])
def test_compiled_law_equals_its_python_twin(s1002_tables, creep, spin):
    """Random states of four wheelsets (tread and flange, lifted wheels among them): forces
    and diagnostics of the C law and of profiles/law.py equal to 1e-9 relative."""
    rng = np.random.default_rng(2)
    m = 4
    params = [_params(creep, spin) for _ in range(m)]
    c_bank = ContactBank(s1002_tables, params, use_c=True)
    assert c_bank.compiled                  # gcc is a requirement of the package
    py_bank = ContactBank(s1002_tables, params, use_c=False)
    for trial in range(20):
        q = rng.normal(scale=[0, 4e-3, 5e-5, 5e-4, 0, 4e-3, 5e-5, 5e-5] * m)
        q[1::8] += rng.choice([0.0, 0.0065, -0.008], m)          # some on the flange
        qd = rng.normal(scale=[0, 0.05, 0.01, 0.02, 0, 0.05, 0.01, 0.01] * m)
        u = rng.normal(scale=[5e-4, 5e-4, 0.01, 0.01, 1e-3, 0.01, 1e-4] * m)
        for b in (c_bank, py_bank):
            b.q[:], b.qd[:], b.u[:] = q, qd, u
            b.evaluate()
        scale = np.abs(py_bank.out).max()
        assert_allclose(c_bank.out, py_bank.out, rtol=1e-9, atol=1e-9 * scale)
        assert_allclose(c_bank.diag, py_bank.diag, rtol=1e-9, atol=1e-9 * np.abs(py_bank.diag).max())


def test_nadal_limit_on_the_flange(s1002_tables):
    """A wheelset pressed 7 mm to the left (its left flange on the rail, gamma ~ 60 deg)
    whose flange slides down the rail's gauge face (xi_y = -2, far beyond saturation, so
    that the longitudinal creepage of the flange's larger radius, 0.04, takes a share
    below 1e-3): the left wheel's Y / Q is Nadal's (tan g - mu) / (1 + mu tan g) within
    1 % (the force balance of a flange with its friction pointing up the flank)."""
    p = _params("polach", 0, speed=50.0)
    tab = s1002_tables
    i = int(round((0.007 - tab.y0) / tab.dy))
    q = np.zeros(8)
    q[1] = 0.007
    # the rigid contact's rise and roll there, so that the loads stay near the static ones
    q[2] = tab.wheelset["rise"][i]
    q[3] = tab.wheelset["roll"][i]
    qd = np.zeros(8)
    qd[1] = -2.0 * p["speed"] * tab.wheel["cos"][i, 0]
    _, d = wheelset_forces(tab, p, q, qd, np.zeros(7))
    Qw, Yw, tg = d[0, 0], d[0, 1], d[0, 7]
    mu = p["mu"]
    assert tg > 1.0 and Qw > 0                               # on the flange, loaded
    assert_allclose(-Yw / Qw, (tg - mu) / (1 + mu * tg), rtol=0.01)


def test_a_lifted_wheel_carries_nothing(s1002_tables):
    """The wheelset raised 1 mm above its rails: both wheels lifted, every force zero."""
    q = np.zeros(8)
    q[2] = 1e-3
    f, d = wheelset_forces(s1002_tables, _params(), q, np.zeros(8), np.zeros(7))
    assert np.all(d[:, 5] == 1.0)
    assert np.all(f == 0.0)


def _cone_car(speed, lam=0.05):
    """The NGT car on conical wheels through the profile element (Kalker's linear creep)."""
    return ModelParams.from_dict({"lateral": {"model": "3d"}, "run": {"speed": speed},
                                  "track": {"layout": "straight"},
                                  "wheelrail": {"profile": "conical", "creep": "linear",
                                                "conicity": lam}})


def test_cone_tables_reproduce_the_textbook_car():
    """The car with the profile element on the tables of a cone (lam 0.05, Kalker's linear
    creep) linearized by Exudyn, against the linear model of the textbook contact (which
    the profile element's linear interpreter also uses): the ten least damped eigenvalues
    within 2 % of the largest (the terms of the order lam that the element keeps and the
    textbook drops, as in the Wickens test below)."""
    from ngt_fullcar.vehicle.ngt import contact_tables
    v = 300 / 3.6
    p = _cone_car(v)
    veh = describe(p)
    # the profile element: force it with the cone's tables and linear creep
    load = veh.meta["static_loads"].contact
    tab = cone_tables(0.05, p.vehicle.wheel_radius, p.vehicle.contact_semi_width,
                      p.wheelrail.rail_crown_radius, E, NU, load)
    assert contact_tables(p, load)[0] is None                 # the textbook element
    els = []
    for e in veh.elements:
        if type(e).__name__ == "WheelsetContact":
            els.append(ProfileContact(e.name, e.wheelset, e.track, e.inputs, e.lateral, tab,
                                      e.r0, e.b0, e.k, e.c, e.load, 0.4, GS, NU, "linear",
                                      e.spin, e.lam, e.f11, e.f22, e.f23, e.f33))
        else:
            els.append(e)
    veh_p = dataclasses.replace(veh, elements=tuple(els))
    from ngt_fullcar.model.fullcar import build_vehicle
    m = build_vehicle(veh_p, p, "none")
    try:
        ex = m.damped_eigenvalues()[:10]
    finally:
        m.release()
    li = eigen(veh, v).lam[:10]
    assert_allclose(ex, li, rtol=2e-2, atol=2e-2 * np.abs(li).max())


def test_s1002_car_balances_in_the_canted_curve():
    """Test Track 3's R 8500 m curve, cant 170 mm (0.113 rad), 440 km/h, no irregularities,
    S1002 on 60E1 with Polach's creep: the forces of the rails on the wheels, resolved
    along global z and y, carry m (g + v^2 z'') and m v^2 / R within 0.5 % (as the
    conical car; the rail plane and the contact forces are turned by the exact cant)."""
    p = ModelParams.from_dict({"run": {"duration": 9.5}, "lateral": {"model": "3d"},
                               "track": {"irregularities": False},
                               "wheelrail": {"profile": "s1002-60e1", "creep": "polach"}})
    res = run(RunSpec.for_case("baseline", "native", p))
    s = res.series
    late = s["t"] > 7.5
    v = p.run.speed
    theta = math.asin(0.170 / (2 * p.vehicle.contact_semi_width))
    exc = build_excitation(p.track, p.vehicle.wheelset_x, v, p.run.duration, p.run.seed,
                           semi_width=p.vehicle.contact_semi_width, lateral=True)
    zpp = float(np.mean(exc.layout.vertical_curvature(exc.s(s["t"][late], 0.0))))
    th = -theta
    Q, Y = s["Q_N"][late].mean(0), s["Y_N"][late].mean(0)
    m = p.vehicle.total_mass
    assert_allclose(np.sum(Q * math.cos(th) + Y * math.sin(th)), m * (G_ACC + v ** 2 * zpp),
                    rtol=0.005)
    assert_allclose(np.sum(-Q * math.sin(th) + Y * math.cos(th)), m * v ** 2 / 8500.0, rtol=0.005)
    # in the tread, well away from the flange (quasi-static curving needs a few mm)
    assert np.abs(s["wheelset_y_m"][late]).max() < 3e-3


def _profile_wheelset(speed, tab, **ws):
    """Wickens' wheelset of tests/test_lateral.py with its contact on the profile element
    (the tables ``tab``, Kalker's linear creep)."""
    veh = wheelset_vehicle(speed, **ws)
    els = tuple(ProfileContact(e.name, e.wheelset, e.track, e.inputs, e.lateral, tab, e.r0, e.b0,
                               e.k, e.c, e.load, 0.4, GS, NU, "linear", False, e.lam, e.f11,
                               e.f22, 0.0, 0.0)
                if type(e).__name__ == "WheelsetContact" else e for e in veh.elements)
    return dataclasses.replace(veh, elements=els)


def _wheelset_on_cone(lam, speed, **over):
    ws = dict(WS, lam=lam, **over)
    r0, b0, W = ws["r0"], ws["b0"], ws["W"]
    tab = cone_tables(lam, r0, b0, 0.3, E, NU, W / 2)
    # the element's creep coefficients: the tables' ellipse at the normal force Q / cos g
    i = int(round(-tab.y0 / tab.dy))
    n = (W / 2 * math.sqrt(1 + lam * lam)) ** (1 / 3)
    a, b = tab.wheel["ah"][i, 0] * n, tab.wheel["bh"][i, 0] * n
    ws.update(f11=GS * a * b * tab.wheel["c11"][i, 0], f22=GS * a * b * tab.wheel["c22"][i, 0])
    return ws, tab


def test_wickens_critical_speed_with_the_profile_element():
    """Wickens' single wheelset on the tables of a cone (lam 0.05) through the profile
    element: the growth rate of a 2 mm disturbance changes sign within 2 % of the closed
    form (measured +1.0 %: the element keeps what the textbook drops, the normal force's
    changes in its lateral part and the creep force's part normal to the rail plane,
    terms of the order lam; at lam 0.2 they raise the critical speed by 5-8 %)."""
    ws, tab = _wheelset_on_cone(0.05, 0.0)
    vc = wickens_critical_speed(**ws)
    sig = []
    for f in (0.995, 1.025):
        veh = _profile_wheelset(vc * f, tab, **ws)
        t, y = ideal_track_response(veh, ModelParams.from_dict({"run": {"speed": vc * f}}), 6.0,
                                    step=1e-3)
        sig.append(growth_rate(t, y[:, 0]))
    assert sig[0] < 0 < sig[1]
    f0 = 0.995 + 0.03 * (-sig[0]) / (sig[1] - sig[0])
    assert_allclose(f0, 1.0, atol=0.02)


def test_klingel_frequency_with_the_profile_element():
    """A free wheelset on the tables of a cone (lam 0.2) through the profile element, 5 m/s:
    its kinematic oscillation has Klingel's frequency v / L, L = 2 pi sqrt(r0 b0 / lam),
    within 1 % (zero crossings)."""
    ws, tab = _wheelset_on_cone(0.2, 5.0, ky=0.0, kpsi=0.0)
    veh = _profile_wheelset(5.0, tab, **ws)
    t, y = ideal_track_response(veh, ModelParams.from_dict({"run": {"speed": 5.0}}), 8.0,
                                y0=1e-4, step=2e-3)
    L = 2 * math.pi * math.sqrt(ws["r0"] * ws["b0"] / 0.2)
    assert_allclose(crossing_frequency(t, y[:, 0]), 5.0 / L, rtol=0.01)


@pytest.mark.slow
def test_quasi_static_curving_in_the_r600_curve():
    """Test Track 2's R 600 m curve (150 mm cant), 100 km/h, no irregularities, S1002 on
    60E1 with Polach's creep: the lateral wheel forces in the track plane sum to the car's
    mass times the uncompensated acceleration v^2/R cos th - g sin th within 3 % (measured
    0.5 %); the leading wheelsets run out to the flange root (5-6.2 mm) with an angle of
    attack of a few mrad, as a bogie in a tight curve does."""
    p = ModelParams.from_dict({"run": {"duration": 40.0, "speed": 100 / 3.6},
                               "lateral": {"model": "3d"},
                               "track": {"irregularities": False, "layout": "curve-r600"},
                               "wheelrail": {"profile": "s1002-60e1", "creep": "polach"}})
    s = run(RunSpec.for_case("baseline", "native", p)).series
    late = (s["t"] > 22) & (s["t"] < 38)            # the whole car in the constant curve
    v, theta = p.run.speed, math.asin(0.150 / 1.5)
    a_unc = v ** 2 / 600 * math.cos(theta) - G_ACC * math.sin(theta)
    assert_allclose(s["Y_N"][late].mean(0).sum(), p.vehicle.total_mass * a_unc, rtol=0.03)
    y_lead = np.abs(s["wheelset_y_m"][late].mean(0)[[0, 2]])
    assert np.all((y_lead > 4e-3) & (y_lead < 6.5e-3))
    aoa = np.abs(s["angle_of_attack_rad"][late].mean(0)[[0, 2]])
    assert np.all((aoa > 1e-3) & (aoa < 10e-3))

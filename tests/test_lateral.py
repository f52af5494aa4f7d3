"""The car in 3-D against independent references.

* the Hertz ellipse and Kalker's linear coefficient against the CONTACT code's published
  examples (github eve70a/CONTACT, examples/tractcurv and examples/fastsim, ref_out);
* Klingel's kinematic wavelength of a free wheelset, L = 2 pi sqrt(r0 b0 / lambda), and
  the rigid bogie's, L sqrt(1 + (f22 / f11) (b / b0)^2) (the quasi-static creep balance
  of two wheelsets held in a frame);
* Wickens' critical speed of a single elastically restrained wheelset: the closed form
  from the Routh-Hurwitz criterion of its characteristic quartic (with the gravitational
  stiffness W lam / b0 and the gravitational angular stiffness -W lam b0 of conical wheels
  on knife-edge rails), written out below, for the linear model and for Exudyn in the time
  domain;
* the linear model against Exudyn's own linearization (eigenvalues at two speeds);
* the vertical model: the 3-D car on straight track without lateral input;
* the equilibrium in a constant curve: the lateral wheel forces carry m a_unc;
* the lateral comfort of a run against the linear model's frequency-domain rms.
"""

import itertools
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ngt_fullcar import linear as L
from ngt_fullcar.constants import G_ACC
from ngt_fullcar.fda import PRESETS
from ngt_fullcar.model._exu import OVT
from ngt_fullcar.model.fda_fmu_coupling import AttachmentPoint
from ngt_fullcar.model.fullcar import build_full_car
from ngt_fullcar.parameters import ModelParams, TrackModelParams, VEHICLES
from ngt_fullcar.simulate import growth_rate, ideal_track_response, run
from ngt_fullcar.spec import RunSpec
from ngt_fullcar.stability import eigen, linear_stability
from ngt_fullcar.studies.fmu_vs_native import LIMITS
from ngt_fullcar.track.excitation import build_excitation
from ngt_fullcar.track.psd import erri_psd
from ngt_fullcar.vehicle import (GROUND, Body, Point, SpringDamper, TrackInput, TrackModelB, Vehicle,
                                 WheelInput, WheelsetContact, describe)
from ngt_fullcar.errors import ParameterError
from ngt_fullcar.wheelrail import creep_coefficients, hertz_ellipse, kalker_coefficients

# --------------------------------------------------------------------------
# contact mechanics
# --------------------------------------------------------------------------


def test_hertz_ellipse_reproduces_contact_examples():
    """CONTACT (eve70a/CONTACT, snapshot d431cdbd) prints a, b and the approach to 4 digits."""
    G, nu = 82e9, 0.28
    E = 2 * G * (1 + nu)
    # examples/tractcurv: 106.7 kN, A = 0.0008 /mm, B = 0.2814e-3 /mm
    h = hertz_ellipse(106.7e3, 0.8, 0.2814, E, nu)
    assert_allclose([h.a, h.b, h.approach], [6.304e-3, 12.61e-3, 0.07651e-3], rtol=5e-4)
    # examples/fastsim: 82 kN, A = 0.8464e-3 /mm, B = 2.406e-3 /mm: c = sqrt(ab) = 5.657 mm
    h = hertz_ellipse(82e3, 0.8464, 2.406, E, nu)
    assert_allclose([math.sqrt(h.a * h.b), h.approach], [5.657e-3, 0.09266e-3], rtol=5e-4)
    # a sphere (A = B): the classical a = (3 N R / (4 E*))^(1/3), R = 1 / (2 A)
    h = hertz_ellipse(1e4, 2.0, 2.0, E, nu)
    e_star = E / (2 * (1 - nu ** 2))
    assert_allclose([h.a, h.b], [(3 * 1e4 * 0.25 / (4 * e_star)) ** (1 / 3)] * 2, rtol=1e-9)


def test_longitudinal_creep_coefficient_against_contact_exact_solution():
    """CONTACT's exact solution of tractcurv: F_x = -247 N at xi = 1e-5 (a slope of 2.47e7 N,
    its discretization 1.5 % above Kalker's table); G a b C11 must be within 2 %."""
    G, nu = 82e9, 0.28
    h = hertz_ellipse(106.7e3, 0.8, 0.2814, 2 * G * (1 + nu), nu)
    c = kalker_coefficients(h.a / h.b, nu)
    assert_allclose(G * h.a * h.b * c["C11"], 247 / 1e-5, rtol=0.02)


def test_kalker_table_nodes_and_symmetry():
    """At nu = 0.25 the table's nodes come back exactly; at nu = 0 C11 = C22 (Kalker)."""
    c = kalker_coefficients(0.5, 0.25)
    assert_allclose([c["C11"], c["C22"], c["C23"], c["C33"]], [3.62, 3.01, 0.929, 1.93], rtol=1e-12)
    c = kalker_coefficients(1 / 0.3, 0.25)
    assert_allclose([c["C11"], c["C22"], c["C23"], c["C33"]], [6.34, 6.40, 4.32, 0.674], rtol=1e-12)
    for r in (0.15, 0.6, 1.0, 2.5, 8.0):
        c = kalker_coefficients(r, 0.0)
        assert_allclose(c["C11"], c["C22"], rtol=1e-12)


def test_creep_coefficients_scale_with_the_contact_area():
    """f11 = G a b C11: with the ellipse ratio fixed, f11 ~ N^(2/3) (a, b ~ N^(1/3))."""
    c1 = creep_coefficients(40e3, 0.46, 0.3, 2.1e11, 0.25)
    c2 = creep_coefficients(320e3, 0.46, 0.3, 2.1e11, 0.25)
    assert_allclose(c2.f11 / c1.f11, 8 ** (2 / 3), rtol=1e-9)
    assert_allclose(c2.f33 / c1.f33, 8 ** (4 / 3), rtol=1e-9)


# --------------------------------------------------------------------------
# a single wheelset, and its analytic references
# --------------------------------------------------------------------------

WS = dict(m=1800.0, I=1000.0, W=160e3, ky=1.0e6, kpsi=4.0e6, f11=1.0e7, f22=0.9e7, lam=0.2,
          r0=0.46, b0=0.75)


def wheelset_vehicle(speed, m, I, W, ky, kpsi, f11, f22, lam, r0, b0, d=1.0):
    """One wheelset on track model B, a lateral spring ky and a yaw spring kpsi (two
    longitudinal springs at +-d) to the track frame, carrying the axle load W."""
    ws = Body("ws1", "wheelset", m, (1000.0, 1000.0, I), (0.0, 0.0, r0), ("y", "z", "roll", "yaw"))
    pts = [Point("c", "ws1", (0, 0, 0)), Point("g", GROUND, (0, 0, r0)),
           Point("fl", "ws1", (0, d, 0)), Point("gl", GROUND, (0, d, r0)),
           Point("fr", "ws1", (0, -d, 0)), Point("gr", GROUND, (0, -d, r0))]
    kx = kpsi / (2 * d * d)
    el = [SpringDamper("lat", "g", "c", (0, ky, 0), (0, 0, 0)),
          SpringDamper("yl", "gl", "fl", (kx, 0, 0), (0, 0, 0)),
          SpringDamper("yr", "gr", "fr", (kx, 0, 0), (0, 0, 0)),
          SpringDamper("load", "c", "g", (0, 0, 0), (0, 0, 0), W - m * G_ACC),
          TrackModelB("track0", "ws1", 0.0, TrackModelParams(), b0, W / 2),
          WheelsetContact("contact_0", "ws1", "track0", ("rail_0l", "rail_0r"), "lateral_0", lam,
                          r0, b0, 1.5e9, 0.0, W / 2, f11, f22, 0.0, 0.0)]
    inputs = (WheelInput("rail_0l", "ws1", 1.0, 0.0, b0), WheelInput("rail_0r", "ws1", -1.0, 0.0, -b0))
    return Vehicle("wheelset", "3d", (ws,), tuple(pts), tuple(el), inputs, (), (), 0.0, {},
                   (TrackInput("lateral_0", "ws1", 0.0),), speed)


def wickens_critical_speed(m, I, W, ky, kpsi, f11, f22, lam, r0, b0):
    """Wickens: m y'' + 2 f22 (y'/v - psi) + K_y y = 0, I psi'' + 2 f11 b0 (b0 psi'/v + lam y / r0)
    + K_psi psi = 0 with K_y = ky + W lam / b0, K_psi = kpsi - W lam b0. Its quartic
    a4 s^4 + ... + a0 (a4 = m I, a3 = (m C_psi + I C_y)/v, a2 = m K_psi + I K_y + C_y C_psi/v^2,
    a1 = (C_y K_psi + C_psi K_y)/v, a0 = K_y K_psi + 4 f11 f22 b0 lam / r0, C_y = 2 f22,
    C_psi = 2 f11 b0^2) is stable while a1 a2 a3 - a0 a3^2 - a4 a1^2 > 0; solved for v:
    v^2 = A1 A3 / ((lam / (b0 r0)) A3^2 - (m K_psi - I K_y)^2), A1 = C_y K_psi + C_psi K_y,
    A3 = m C_psi + I C_y."""
    Ky, Kp = ky + W * lam / b0, kpsi - W * lam * b0
    Cy, Cp = 2 * f22, 2 * f11 * b0 ** 2
    A1, A3 = Cy * Kp + Cp * Ky, m * Cp + I * Cy
    return math.sqrt(A1 * A3 / ((lam / (b0 * r0)) * A3 ** 2 - (m * Kp - I * Ky) ** 2))


def test_wickens_closed_form_is_the_routh_hurwitz_boundary():
    """The closed form against the quartic's eigenvalues themselves (the reference checked)."""
    p = WS
    vc = wickens_critical_speed(**p)
    for f, sign in ((0.99, -1), (1.01, 1)):
        v = vc * f
        Ky, Kp = p["ky"] + p["W"] * p["lam"] / p["b0"], p["kpsi"] - p["W"] * p["lam"] * p["b0"]
        Cy, Cp = 2 * p["f22"] / v, 2 * p["f11"] * p["b0"] ** 2 / v
        coeff = [p["m"] * p["I"], p["m"] * Cp + p["I"] * Cy, p["m"] * Kp + p["I"] * Ky + Cy * Cp,
                 Cy * Kp + Cp * Ky, Ky * Kp + 4 * p["f11"] * p["f22"] * p["b0"] * p["lam"] / p["r0"]]
        assert np.sign(np.roots(coeff).real.max()) == sign


def test_wickens_critical_speed_in_the_linear_model():
    """The eigenvalue crossing of the linear model within 0.5 % (measured: 2e-5; its wheelset
    also bounces and rolls on the stiff contact)."""
    vc = wickens_critical_speed(**WS)
    r = linear_stability(wheelset_vehicle(vc, **WS), 1.5 * vc, 0.5 * vc, n=11)
    assert r.mode == "wheelset"
    assert_allclose(r.critical_speed, vc, rtol=5e-3)


@pytest.mark.parametrize("lam", [0.05, 0.2, 0.4])
def test_klingel_wavelength_of_a_free_wheelset(lam):
    """At 5 m/s the creep forces dominate inertia (m v^2 / f22 ~ 1e-3): the kinematic
    oscillation's frequency is v / L within 1 % (measured: 2e-5)."""
    p = dict(WS, ky=0.0, kpsi=0.0, lam=lam)
    e = eigen(wheelset_vehicle(5.0, **p), 5.0)
    osc = [x for x in e.lam if x.imag > 1e-3]
    f = max(osc, key=lambda x: x.real).imag / (2 * math.pi)
    L_w = 2 * math.pi * math.sqrt(p["r0"] * p["b0"] / lam)
    assert_allclose(f, 5.0 / L_w, rtol=0.01)


def test_rigid_bogie_wavelength():
    """Two wheelsets in a rigid bogie (primary springs 1000x stiffer), frame free, 5 m/s:
    L_b = L_w sqrt(1 + (f22 / f11) (b / b0)^2), within 1 %."""
    p = ModelParams.from_dict({"lateral": {"model": "3d", "k_px": 1e10, "k_py": 1e10, "c_yd": 0.0,
                                           "k_sx": 1.0, "k_sy": 1.0, "k_arb": 0.0, "c_sy": 0.0},
                               "run": {"speed": 5.0}, "wheelrail": {"conicity": 0.1}})
    veh = describe(p)
    e = eigen(veh, 5.0)
    v, wr = p.vehicle, veh.meta["creep"]
    L_w = 2 * math.pi * math.sqrt(v.wheel_radius * v.contact_semi_width / 0.1)
    L_b = L_w * math.sqrt(1 + (wr.f22 / wr.f11) * (v.wheelbase_semi / v.contact_semi_width) ** 2)
    bogie = [x for x, lb in zip(e.lam, e.labels) if lb in ("bogie", "wheelset") and x.imag > 1e-3
             and abs(x.imag / (2 * math.pi) - 5.0 / L_b) < 0.2 * 5.0 / L_b]
    assert bogie, f"no mode near {5.0 / L_b:.4f} Hz among {e.lam[:8]}"
    f = max(bogie, key=lambda x: x.real).imag / (2 * math.pi)
    assert_allclose(f, 5.0 / L_b, rtol=0.01)


@pytest.mark.slow
def test_wickens_critical_speed_in_the_time_domain():
    """Exudyn on ideal track: the growth rate of a 2 mm disturbance changes sign at Wickens'
    speed, within 0.5 % (the root of the growth rate by the secant between 0.99 and 1.01)."""
    vc = wickens_critical_speed(**WS)
    sig = []
    for f in (0.99, 1.01):
        veh = wheelset_vehicle(vc * f, **WS)
        t, y = ideal_track_response(veh, ModelParams.from_dict({"run": {"speed": vc * f}}), 6.0,
                                    step=1e-3)
        sig.append(growth_rate(t, y[:, 0]))
    assert sig[0] < 0 < sig[1]
    f0 = 0.99 + 0.02 * (-sig[0]) / (sig[1] - sig[0])
    assert_allclose(f0, 1.0, atol=5e-3)


def test_klingel_frequency_in_the_time_domain():
    """Exudyn: a free wheelset at 5 m/s oscillates at v / L (zero crossings, within 1 %)."""
    p = dict(WS, ky=0.0, kpsi=0.0, lam=0.2)
    veh = wheelset_vehicle(5.0, **p)
    t, y = ideal_track_response(veh, ModelParams.from_dict({"run": {"speed": 5.0}}), 8.0,
                                y0=1e-4, step=2e-3)
    L_w = 2 * math.pi * math.sqrt(p["r0"] * p["b0"] / 0.2)
    assert_allclose(crossing_frequency(t, y[:, 0]), 5.0 / L_w, rtol=0.01)


def crossing_frequency(t, y) -> float:
    """The frequency of an oscillation from its upward zero crossings (interpolated)."""
    up = np.where((y[:-1] < 0) & (y[1:] >= 0))[0]
    tz = t[up] - y[up] * (t[up + 1] - t[up]) / (y[up + 1] - y[up])
    return (len(tz) - 1) / (tz[-1] - tz[0])


# --------------------------------------------------------------------------
# the full car: linear model against Exudyn
# --------------------------------------------------------------------------

@pytest.mark.parametrize("speed_kmh", [200.0, 400.0])
def test_linear_eigenvalues_equal_exudyns_linearization(speed_kmh):
    """The ten least damped eigenvalues (below 60 Hz) of the two interpreters' linearizations
    of the 3-D NGT car, within 1e-4 of their modulus (measured: 5e-8)."""
    _compare_eigenvalues(speed_kmh, {}, True)


@pytest.mark.parametrize("symbolic", [True, False])
def test_linear_eigenvalues_with_spin_and_contact_damping(symbolic):
    """As above at 300 km/h with the spin creep and a contact damping of 200 kN s/m, with
    the symbolic laws and with the Python callbacks (the same laws in Python)."""
    _compare_eigenvalues(300.0, {"wheelrail": {"spin": True}, "contact": {"c_contact": 2.0e5}},
                         symbolic)


def _compare_eigenvalues(speed_kmh, extra, symbolic):
    v = speed_kmh / 3.6
    p = ModelParams.from_dict({"lateral": {"model": "3d"}, "run": {"speed": v},
                               "track": {"layout": "straight"}, **extra})
    m = build_full_car(p, symbolic=symbolic)
    try:
        ex = m.damped_eigenvalues()[:10]
    finally:
        m.release()
    li = eigen(describe(p), v).lam[:10]
    assert_allclose(ex, li, rtol=1e-4, atol=1e-4 * np.abs(li).max())


def test_mb1_hunts_below_the_ngt_car():
    """The benchmark coach (no yaw dampers of its own, a longitudinal secondary damper)
    hunts at 250-290 km/h at conicity 0.2; its mode is the wheelsets' (kinetic energy)."""
    vp, lp = VEHICLES["mb1"]
    p = ModelParams(vehicle=vp, lateral=lp.replace(model="3d"))
    r = linear_stability(describe(p), 400 / 3.6, 100 / 3.6, n=13)
    assert 250 < r.critical_speed * 3.6 < 290
    assert r.mode == "wheelset"


def test_3d_car_reproduces_the_vertical_model():
    """Straight track, no alignment, 200 km/h, 20 s: the 3-D car's vertical floor rms and Wz
    within 1 % of the vertical model's at every position (measured: 0.22 % front), with
    the elements that act along x attached where the vertical model has them (the primary's
    at the bogie's centre of mass, no secondary longitudinal stiffness, no yaw dampers):
    at their real heights they stiffen the bogie's pitch (the car runs at constant speed:
    x is held), which the vertical model leaves out (docs/model/lateral.md)."""
    out = {}
    for model in ("vertical", "3d"):
        p = ModelParams.from_dict({"run": {"duration": 20.0, "speed": 200 / 3.6},
                                   "lateral": {"model": model, "k_sx": 1.0, "c_yd": 0.0,
                                               "z_primary_lateral": 0.6},
                                   "track": {"layout": "straight", "alignment": False}})
        out[model] = run(RunSpec.for_case("baseline", "native", p), keep_series=False).summary
    for key in ("rms_acc_z_m_s2", "wz"):
        for pos in ("front", "centre", "rear"):
            assert_allclose(out["3d"][key][pos], out["vertical"][key][pos], rtol=0.01,
                            err_msg=f"{key} {pos}")


def test_curving_equilibrium_in_a_constant_curve():
    """Test Track 3's R 8500 m curve, cant 170 mm, 440 km/h, no irregularities: the lateral
    wheel forces in the track plane, summed over the car, equal m (v^2/R cos theta - g sin
    theta) within 3 % (the car's mass times the uncompensated lateral acceleration)."""
    p = ModelParams.from_dict({"run": {"duration": 9.5}, "lateral": {"model": "3d"},
                               "track": {"irregularities": False}})
    res = run(RunSpec.for_case("baseline", "native", p))
    s = res.series
    late = s["t"] > 7.5       # the car-body centre at s > 1015 m: every wheel in the curve
    sum_y = s["Y_N"][late].sum(1).mean()
    v = p.run.speed
    theta = math.asin(0.170 / (2 * p.vehicle.contact_semi_width))
    a_unc = v ** 2 / 8500.0 * math.cos(theta) - G_ACC * math.sin(theta)
    assert_allclose(sum_y, p.vehicle.total_mass * a_unc, rtol=0.03)
    # the same forces resolved along global z and y (theta < 0 here: the left rail, on
    # the outside, is higher): the wheels carry the weight and the centripetal force of
    # the design's vertical curve (v^2 z'', Test Track 3 has one here), and the lateral
    # forces give m v^2 / R; 0.5 % (the car's own roll against the rails, a few mrad,
    # tilts its creep forces out of the track plane by that much)
    exc = build_excitation(p.track, p.vehicle.wheelset_x, v, p.run.duration, p.run.seed,
                           semi_width=p.vehicle.contact_semi_width, lateral=True)
    zpp = float(np.mean(exc.layout.vertical_curvature(exc.s(s["t"][late], 0.0))))
    th = -theta
    Q, Y = s["Q_N"][late].mean(0), s["Y_N"][late].mean(0)
    sum_z = float(np.sum(Q * math.cos(th) + Y * math.sin(th)))
    sum_yg = float(np.sum(-Q * math.sin(th) + Y * math.cos(th)))
    m = p.vehicle.total_mass
    assert_allclose(sum_z, m * (G_ACC + v ** 2 * zpp), rtol=0.005)
    assert_allclose(sum_yg, m * v ** 2 / 8500.0, rtol=0.005)
    assert abs(v ** 2 * zpp) > 0.05          # the vertical curve is there to be seen


@pytest.mark.slow
def test_lateral_comfort_against_the_frequency_domain():
    """Straight track, alignment and crosslevel irregularities, 300 km/h, 3 seeds of 40 s: the
    mean over seeds of the centre floor's lateral rms (car-body frame) is within 3 standard
    errors of the seeds (and 10 %) of the linear model's frequency-domain rms (the same
    band, spectra and output)."""
    v = 300 / 3.6
    rms = []
    for seed in (1, 2, 3):
        p = ModelParams.from_dict({"run": {"duration": 40.0, "speed": v, "seed": seed},
                                   "lateral": {"model": "3d"},
                                   "track": {"layout": "straight"}})
        rms.append(run(RunSpec.for_case("baseline", "native", p),
                       keep_series=False).summary["rms_acc_y_m_s2"]["centre"])
    sysm = L.assemble(describe(p), speed=v)
    tr = p.track
    var = L.band_variances(sysm, {"floor_centre_y_body": "displacement"},
                           {"vertical": lambda O: erri_psd(tr.psd_vertical, O),
                            "crosslevel": lambda O: erri_psd(tr.psd_crosslevel, O),
                            "lateral": lambda O: erri_psd(tr.psd_lateral, O)},
                           v, tr.lambda_min, tr.lambda_max, 4000)
    fd = math.sqrt(sum(x[0] for x in var.values()))
    mean, se = float(np.mean(rms)), float(np.std(rms, ddof=1) / math.sqrt(len(rms)))
    assert abs(mean - fd) < max(3 * se, 0.02 * fd), (rms, fd)
    assert abs(mean / fd - 1) < 0.10, (rms, fd)


# --------------------------------------------------------------------------
# the FDA in the car in 3-D: native and as FMU
# --------------------------------------------------------------------------

def test_fmu_points_of_the_3d_car_follow_exudyns_markers():
    """The exact 3-D point kinematics of the FMU coupling (roll, pitch and yaw together, large
    angles) against Exudyn's own markers: position and velocity to round-off, and the
    acceleration against a central difference of the velocity in time."""
    p = ModelParams.from_dict({"lateral": {"model": "3d"}}).replace(fda=PRESETS["case5"])
    m = build_full_car(p, "native")
    try:
        mbs = m.mbs
        mbs.Assemble()
        n = m.nodes["carbody"]
        i = mbs.GetNodeODE2Index(n)
        q = np.zeros(mbs.systemData.ODE2Size())
        qd, qdd = np.zeros_like(q), np.zeros_like(q)
        q[i:i + 6] = [0, 0.02, 0.03, 0.05, -0.04, 0.06]
        qd[i:i + 6] = [0, 0.1, 0.2, -0.3, 0.25, 0.4]
        qdd[i:i + 6] = [0, 1.0, -2.0, 3.0, 0.5, -1.5]
        mbs.systemData.SetODE2Coordinates(q.tolist())
        mbs.systemData.SetODE2Coordinates_t(qd.tolist())
        assert len(m.fda_points) == 4
        for pt in m.fda_points:
            ap = AttachmentPoint(n, pt["car_local"][0], pt["car_local"][1], pz=pt["car_local"][2],
                                 axis=2, full=True)
            ap.index = i
            z, v, a = ap.read(q, qd, qdd)
            pos = mbs.GetMarkerOutput(pt["car_marker"], OVT.Position)
            vel = mbs.GetMarkerOutput(pt["car_marker"], OVT.Velocity)
            assert_allclose(z, pos[2] - pt["car_global"][2], atol=1e-12)
            assert_allclose(v, vel[2], atol=1e-12)
            h = 1e-6
            vp = ap.read(q + h * qd + 0.5 * h * h * qdd, qd + h * qdd, qdd)[1]
            vm = ap.read(q - h * qd + 0.5 * h * h * qdd, qd - h * qdd, qdd)[1]
            assert_allclose(a, (vp - vm) / (2 * h), rtol=1e-5, atol=1e-8)
    finally:
        m.release()


@pytest.mark.slow
def test_fmu_matches_native_fda_in_the_3d_car():
    """Case 5 in the car in 3-D, 300 km/h, 12 s on Test Track 3: the FMU (its C bank with
    3-D points) against the native element, rms within 0.5 % (the limit of the vertical
    car's comparison, results/fmu_vs_native.md) and the FDA stroke within 2 % nrms."""
    p = ModelParams.from_dict({"run": {"duration": 12.0, "speed": 300 / 3.6},
                               "lateral": {"model": "3d"}, "wheelrail": {"conicity": 0.1}})
    res = {mode: run(RunSpec.for_case("case5", mode, p)) for mode in ("native", "fmu")}
    a, b = res["native"].summary, res["fmu"].summary
    assert b["fmu"]["compiled_bank"]
    for key in ("rms_acc_z_m_s2", "rms_acc_y_m_s2"):
        for pos in ("front", "centre", "rear"):
            assert_allclose(b[key][pos], a[key][pos], rtol=LIMITS["rms_rel"], err_msg=f"{key} {pos}")
    sa, sb = res["native"].series["fda_s_rel"], res["fmu"].series["fda_s_rel"]
    assert np.sqrt(np.mean((sa - sb) ** 2) / np.mean(sa ** 2)) < LIMITS["nrms"]


# --- EN 14363's instability criterion (band-pass f0 +- 2 Hz, rms over 100 m) ---------------

def test_band_rms_of_a_sinusoid_and_of_white_noise():
    """A sustained sinusoid passes the band unchanged: rms A/sqrt(2) (analytic); white
    noise of variance s^2 keeps the share 4 Hz / (fs/2) of it (Parseval), so a random
    response spread over 0-250 Hz is not mistaken for hunting."""
    from ngt_fullcar.simulate import band_rms, instability_frequency
    fs, n = 500.0, 50_000
    t = np.arange(n) / fs
    amp, f0 = 30e3, 5.3
    x = amp * np.sin(2 * np.pi * f0 * t)
    rng = np.random.default_rng(1)
    noise = rng.normal(0.0, 10e3, n)
    both = np.stack([x + noise, noise], 1)
    # the spectral peak finds the sinusoid (Welch resolution 1/8 s = 0.125 Hz)
    assert abs(instability_frequency(both, fs) - f0) < 0.125
    r = band_rms(np.stack([x, noise], 1), fs, f0, 4000)[5000:-5000]
    # the sinusoid: Butterworth gain at the band centre is 1 (the filter is applied twice)
    assert_allclose(r[:, 0], amp / np.sqrt(2), rtol=2e-3)
    # white noise: the filter, applied twice, passes |H|^4 of an order-4 Butterworth: its
    # noise bandwidth is 4 Hz (1 - 1/8) (pi/8) / sin(pi/8) = 3.59 Hz of fs/2; 80 s of a
    # 3.6 Hz band estimate the rms within 3 % (1 sigma), so 9 % is 3 sigma
    enbw = 4.0 * (1 - 1 / 8) * (np.pi / 8) / np.sin(np.pi / 8)
    assert_allclose(np.sqrt(np.mean(r[:, 1] ** 2)), 10e3 * np.sqrt(enbw / (fs / 2)), rtol=0.09)


def test_hunting_detects_a_limit_cycle_and_not_the_random_response():
    """Sum Y of a 6 Hz limit cycle of 60 kN amplitude (rms 42.4 kN, above half of
    Prud'homme's limit for a 170 kN axle: 33.3 kN) is hunting; broadband random forces
    of 40 kN rms (rms in the 4 Hz band about 5.7 kN) are not."""
    from ngt_fullcar.simulate import hunting, prudhomme_limit_kn
    fs, n, speed = 400.0, 16_000, 100.0
    t = np.arange(n) / fs
    rng = np.random.default_rng(3)
    limit = 0.5 * prudhomme_limit_kn(170e3)
    assert_allclose(limit, 33.33, rtol=1e-3)          # (10 + 170/3) / 2 kN
    # wheel forces of two axles: left = right = Sum Y / 2
    for cycle, expected in ((60e3 * np.sin(2 * np.pi * 6.0 * (t - 2.0)) * (t > 2.0), True),
                            (rng.normal(0.0, 40e3, n), False)):
        sy = np.stack([cycle, 0.3 * cycle], 1)
        Y = np.repeat(sy / 2, 2, axis=1)
        h = hunting({"t": t, "Y_N": Y}, speed, 170e3, 1.0)
        assert h["detected"] is expected
        if expected:
            assert abs(h["f0_hz"] - 6.0) < 0.125
            # 3 %: the cycle's abrupt start rings in the filter for a few periods
            assert_allclose(h["max_rms_sum_y_kN"], 60 / np.sqrt(2), rtol=0.03)
            # the centred 100 m window is 1 s at 100 m/s: it holds the share
            # (33.3 / 42.4)^2 = 0.62 of the cycle 0.12 s after its start
            assert_allclose(h["first_t_s"], 2.12, atol=0.05)
        else:
            assert h["max_rms_sum_y_kN"] < 0.4 * limit


def test_contact_split_is_the_law_to_first_order():
    """The builder's split of the wheel-rail law (the normal force on a connector, the rest
    as its complex-step linearization) against the law itself (wheel_forces) at random
    states: the difference falls with the square of the amplitude (first order exact),
    and at 1e-3 (rad, m, m/s) it is below 1e-3 of the forces' first-order change (the
    order of the amplitude: the terms left out are products of two small quantities)."""
    from ngt_fullcar.model.elements.wheelset_contact import (normal_force, rest_linearization,
                                                             wheel_forces)
    p = ModelParams.from_dict({"run": {"duration": 10.0}, "lateral": {"model": "3d"},
                               "wheelrail": {"spin": True}})
    veh = describe(p)
    e = next(x for x in veh.elements if type(x).__name__ == "WheelsetContact")
    x_ws, v = veh.body(e.wheelset).position[0], p.run.speed
    rng = np.random.default_rng(5)
    z = rng.normal(size=19)
    errs, change = [], 0.0
    for amp in (1e-3, 5e-4):
        err = 0.0
        for s in (1.0, -1.0):
            F0, Jq, Jv, Ju = rest_linearization(e, s, v, x_ws)
            zz = amp * z
            q, qd, u = zz[:7], zz[7:14], zz[14:]
            exact = np.array(wheel_forces(e, s, v, x_ws, q, qd, *u, m=np)[0], dtype=float)
            conn = np.array(normal_force(e, s, q, qd, *u[:4], m=np)[0], dtype=float)
            split = conn + F0 + Jq @ q + Jv @ qd + Ju @ u
            err = max(err, float(np.abs(split - exact)[:6].max()))
            if amp == 1e-3:
                change = max(change, float(np.abs(split - conn - F0)[:6].max()),
                             float(np.abs(conn - normal_force(e, s, np.zeros(7), np.zeros(7),
                                                              0, 0, 0, 0, m=np)[0])[:6].max()))
        errs.append(err)
    assert errs[0] < 1e-3 * change
    # second order: halving the amplitude quarters the difference (within 10 %)
    assert_allclose(errs[0] / errs[1], 4.0, rtol=0.1)


# --------------------------------------------------------------------------
# the pieces, against their definitions and published values
# --------------------------------------------------------------------------

def test_wickens_hunting_frequency_and_range():
    """At the Routh-Hurwitz boundary the quartic's root is i omega with omega^2 = A1 / A3
    (a3 omega^2 = a1): the linear scan's hunting frequency within 0.5 %, its unstable range
    from the critical speed to the top of the scan, the scan's own speeds and signs."""
    p = WS
    vc = wickens_critical_speed(**p)
    Ky, Kp = p["ky"] + p["W"] * p["lam"] / p["b0"], p["kpsi"] - p["W"] * p["lam"] * p["b0"]
    Cy, Cp = 2 * p["f22"], 2 * p["f11"] * p["b0"] ** 2
    omega = math.sqrt((Cy * Kp + Cp * Ky) / (p["m"] * Cp + p["I"] * Cy))
    r = linear_stability(wheelset_vehicle(vc, **p), 1.5 * vc, 0.5 * vc, n=11)
    assert_allclose(r.frequency_hz, omega / (2 * math.pi), rtol=5e-3)
    assert len(r.unstable_ranges) == 1 and r.unstable_ranges[0][1] is None
    assert_allclose(r.unstable_ranges[0][0], vc, rtol=5e-3)
    assert_allclose(r.speeds, np.linspace(0.5 * vc, 1.5 * vc, 11), rtol=1e-12)
    assert np.all(r.max_real[r.speeds < 0.99 * vc] < 0) and np.all(r.max_real[r.speeds > 1.01 * vc] > 0)
    w = r.least_damped["wheelset"]
    assert len(w) == 11 and all(abs(x.imag) > 0 for x in w)
    assert all(x.real == max_r for x, max_r in zip(w, r.max_real))
    d = r.to_dict()
    assert_allclose(d["critical_speed_kmh"], vc * 3.6, rtol=5e-3)
    assert d["unstable_ranges_kmh"][0][1] is None and d["mode"] == "wheelset"


def test_kalker_coefficients_at_the_other_poisson_ratios():
    """Kalker's table (1990, E.3) at a/b = 1: C11 = 3.40 for nu = 0 and 5.20 for nu = 0.5
    (the columns of its other two Poisson ratios, typed here again); the ends of the ratio
    range are accepted, beyond them and outside [0, 0.5] one line."""
    assert_allclose(kalker_coefficients(1.0, 0.0)["C11"], 3.40, rtol=1e-12)
    assert_allclose(kalker_coefficients(1.0, 0.5)["C11"], 5.20, rtol=1e-12)
    for r in (0.1, 10.0):
        assert math.isfinite(kalker_coefficients(r, 0.25)["C11"])
    for r, nu in ((0.0999, 0.25), (10.01, 0.25), (float("nan"), 0.25), (1.0, 0.51), (1.0, -0.01)):
        with pytest.raises(ParameterError, match="is not allowed"):
            kalker_coefficients(r, nu)


def test_hertz_ellipse_pressure_and_bad_input():
    """A sphere of radius R on a plane: p0 = (6 N E*^2 / (pi^3 R^2))^(1/3), E* = E / (2 (1 -
    nu^2)) (Johnson, Contact Mechanics, eq. 4.24); zero or negative inputs, one line."""
    N, R, E, nu = 1e4, 0.5, 2.1e11, 0.3
    h = hertz_ellipse(N, 0.5 / R, 0.5 / R, E, nu)
    e_star = E / (2 * (1 - nu ** 2))
    assert_allclose(h.p0, (6 * N * e_star ** 2 / (math.pi ** 3 * R ** 2)) ** (1 / 3), rtol=1e-9)
    # the ellipse's major axis lies along the smaller curvature
    h2 = hertz_ellipse(N, 1.0, 2.0, E, nu)
    h3 = hertz_ellipse(N, 2.0, 1.0, E, nu)
    assert h2.a > h2.b and h3.a < h3.b
    assert_allclose([h2.a, h2.b], [h3.b, h3.a], rtol=1e-12)
    for args in ((0.0, 1, 1, E, nu), (N, 0.0, 1, E, nu), (N, 1, 0.0, E, nu), (N, 1, 1, 0.0, nu),
                 (N, 1, 1, E, 0.5), (N, 1, 1, E, -0.1)):
        with pytest.raises(ParameterError, match="hertz_ellipse"):
            hertz_ellipse(*args)


def test_creep_coefficients_with_a_curved_tread():
    """A tread of transverse radius R adds 1/(2R) to the lateral curvature, as the rail's
    crown does: a tread and a crown of R each are one crown of R/2 (relative curvature);
    f23 scales with the load as (ab)^1.5, i.e. linearly."""
    a = creep_coefficients(70e3, 0.46, 0.3, 2.1e11, 0.25, wheel_transverse_radius=0.3)
    b = creep_coefficients(70e3, 0.46, 0.15, 2.1e11, 0.25)
    assert_allclose([a.f11, a.f22, a.f23, a.f33], [b.f11, b.f22, b.f23, b.f33], rtol=1e-12)
    c1 = creep_coefficients(10e3, 0.46, 0.3, 2.1e11, 0.25)
    c8 = creep_coefficients(80e3, 0.46, 0.3, 2.1e11, 0.25)
    assert_allclose(c8.f23 / c1.f23, 8.0, rtol=1e-9)
    assert c8.contact.p0 > c1.contact.p0
    d = c1.to_dict()
    assert_allclose([d["f11_N"], d["f22_N"], d["f23_Nm"], d["f33_Nm2"], d["a_m"], d["b_m"]],
                    [c1.f11, c1.f22, c1.f23, c1.f33, c1.contact.a, c1.contact.b], rtol=0)


def _contact_and_state(spin=True, c=2.0e5):
    p = ModelParams.from_dict({"run": {"duration": 10.0}, "lateral": {"model": "3d"},
                               "wheelrail": {"spin": spin}, "contact": {"c_contact": c}})
    veh = describe(p)
    e = next(x for x in veh.elements if type(x).__name__ == "WheelsetContact")
    rng = np.random.default_rng(11)
    q = rng.normal(scale=[1e-3, 2e-3, 1e-3, 3e-3, 0.0, 4e-3, 1e-3])   # theta held at 0
    qd = rng.normal(scale=[1e-2, 2e-2, 1e-2, 3e-2, 0.0, 4e-2, 1e-2])
    u = rng.normal(scale=[1e-3, 1e-2, 1e-3, 1e-2, 1e-4])
    return p, veh, e, q, qd, u


def _rot(phi, theta, psi):
    """Exudyn's Tait-Bryan rotation R_x R_y R_z as explicit matrices (complex-safe: the
    Jacobians below are complex-step derivatives, exact to round-off)."""
    c, s = np.cos, np.sin
    Rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    Ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    Rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    return Rx @ Ry @ Rz


def _point_jacobian(ang, local):
    """d(R(ang) local)/d ang (3 x 3) by complex steps."""
    return np.stack([np.imag(_rot(*(ang + 1j * 1e-30 * d)) @ local) / 1e-30 for d in np.eye(3)], 1)


def test_rotation_of_the_tests_is_scipys():
    """The explicit R_x R_y R_z of these tests against scipy's intrinsic XYZ Euler angles."""
    from scipy.spatial.transform import Rotation
    a = (0.3, -0.2, 0.5)
    assert_allclose(_rot(*a), Rotation.from_euler("XYZ", a).as_matrix(), atol=1e-15)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_wheel_law_generalized_forces_by_virtual_work(side):
    """The wheel law's moments on (phi, theta, psi) are the virtual work of its forces
    (fx, Y, N) at the rotated contact point (0, s b0, -r0) and its spin moment about z:
    the point's Jacobian by complex-step derivatives of an explicit R_x R_y R_z (checked
    against scipy), the moment's by G^T (the angular-velocity Jacobian); within 1e-9 of
    the largest force."""
    from ngt_fullcar.model.elements.wheelset_contact import wheel_forces
    p, veh, e, q, qd, u = _contact_and_state()
    x_ws, v = veh.body(e.wheelset).position[0], p.run.speed
    f, N, fy = wheel_forces(e, side, v, x_ws, q, qd, *u, m=np)
    F = np.array([f[0], f[1], f[2]])
    assert_allclose(f[6], -N, rtol=1e-15)

    ang = np.array([q[3], 0.0, q[5]])
    Q = F @ _point_jacobian(ang, np.array([0.0, side * e.b0, -e.r0]))
    phi = q[3]
    G = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(phi), -math.sin(phi)],
                  [0.0, math.sin(phi), math.cos(phi)]])
    # the law's spin moment, from its own two rows (theta, psi): M_z with G^T
    rows = np.array(f[3:6]) - Q
    mz = (rows[1] * math.sin(phi) + rows[2] * math.cos(phi))
    assert_allclose(rows, G.T @ np.array([0.0, 0.0, mz]), atol=1e-9 * np.abs(F).max())
    # and that moment is the spin law of docs/model/lateral.md: f23 xi_y - f33 phi_s with
    # xi_y = y'/v + kappa x - psi and phi_s = psi'/v + kappa - s lam / r0
    w, wd, yr, ydr, kc = u
    xi_y = qd[1] / v + kc * x_ws - q[5]
    phi_s = qd[5] / v + kc - side * e.lam / e.r0
    assert_allclose(mz, e.f23 * xi_y - e.f33 * phi_s, rtol=1e-9)
    # the lateral force: -N0 (s lam + phi) - f22 xi_y - f23 phi_s
    assert_allclose(fy, -e.load * (side * e.lam + phi) - e.f22 * xi_y - e.f23 * phi_s, rtol=1e-9)
    # the held coordinates get nothing when they are held
    f2, _, _ = wheel_forces(e, side, v, x_ws, q, qd, *u, m=np,
                            free=(False, True, True, True, False, True))
    assert f2[0] == 0.0 and f2[4] == 0.0 and f2[1] == f[1]


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_contact_damping_acts_on_the_rate_of_compression(side):
    """Both normal laws (the element's wheel_forces and the connector's normal_force): the
    damping part of N is c_c times the rate of the spring's compression, the latter by a
    central difference of the spring part along the motion (within 1e-6)."""
    from ngt_fullcar.model.elements.wheelset_contact import normal_force, wheel_forces
    p, veh, e, q, qd, u = _contact_and_state()
    x_ws, v = veh.body(e.wheelset).position[0], p.run.speed
    import dataclasses
    e0 = dataclasses.replace(e, c=0.0)
    w, wd, yr, ydr, kc = u
    h = 1e-6
    for law in ("element", "connector"):
        def spring(t):
            qq, ww, yy = q + qd * t, w + wd * t, yr + ydr * t
            if law == "element":
                return wheel_forces(e0, side, v, x_ws, qq, qd, ww, wd, yy, ydr, kc, m=np)[1]
            return normal_force(e0, side, qq, qd, ww, wd, yy, ydr, m=np)[1]
        rate = (spring(h) - spring(-h)) / (2 * h) / e.k
        if law == "element":
            n_c = wheel_forces(e, side, v, x_ws, q, qd, w, wd, yr, ydr, kc, m=np)[1]
        else:
            n_c = normal_force(e, side, q, qd, w, wd, yr, ydr, m=np)[1]
        assert_allclose(n_c - spring(0.0), e.c * rate, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_connector_law_moments_by_virtual_work(side):
    """normal_force's generalized forces: N along global z at the axle point (0, s b0, 0),
    by the complex-step Jacobian of the explicit rotation (within 1e-9 of N)."""
    from ngt_fullcar.model.elements.wheelset_contact import normal_force
    _, _, e, q, qd, u = _contact_and_state()
    f, N = normal_force(e, side, q, qd, *u[:4], m=np)
    ang = np.array([q[3], 0.0, q[5]])
    Q = np.array([0.0, 0.0, N]) @ _point_jacobian(ang, np.array([0.0, side * e.b0, 0.0]))
    assert_allclose(f[3:6], Q, atol=1e-9 * abs(N))
    assert_allclose([f[0], f[1], f[2], f[6]], [0.0, 0.0, N, -N], atol=1e-9)
    # the axle point's lift and lateral shift enter N: a rise of the wheelset unloads it by k
    f2, N2 = normal_force(e, side, q + np.array([0, 0, 1e-6, 0, 0, 0, 0]), qd, *u[:4], m=np)
    assert_allclose(N - N2, e.k * 1e-6, rtol=1e-6)
    f3, N3 = normal_force(e, side, q + np.array([0, 1e-6, 0, 0, 0, 0, 0]), qd, *u[:4], m=np)
    assert_allclose(N3 - N, side * e.lam * e.k * 1e-6, rtol=1e-5)


def test_hertz_ellipse_is_continuous_to_the_circle():
    """Nearly equal curvatures (ratios 0.9-1): the ellipse tends smoothly to the circle of
    the equal-curvature case (Johnson eq. 4.22: c = (3 N R / (4 E*))^(1/3), R = 1/(2A)),
    the semi-axes within 1e-6 of it at 1 - 1e-9 and monotone on the way."""
    N, E, nu, A = 76.5e3, 2.1e11, 0.25, 1.087
    e_star = E / (2 * (1 - nu ** 2))
    c = (3 * N * (1 / (2 * A)) / (4 * e_star)) ** (1 / 3)
    prev = None
    for q in (0.9, 0.97, 0.99, 0.999, 1 - 1e-5, 1 - 1e-7, 1 - 1e-9):
        h = hertz_ellipse(N, A, A * q, E, nu)
        assert h.b >= h.a                  # the major axis along the smaller curvature
        if prev is not None:
            assert h.a / h.b >= prev - 1e-12
        prev = h.a / h.b
    assert_allclose([h.a, h.b], [c, c], rtol=1e-6)


def test_lateral_frequency_response_of_exudyn_and_the_linear_model():
    """A sinusoidal alignment of 1 mm at 3 Hz, 300 km/h, straight track, faded in over
    2 s: the steady response of the car body, a bogie frame and a wheelset (lateral
    displacement, amplitude and phase from a least-squares fit over 6-10 s) against the
    linear model's frequency response with the wheelsets' delays, within 3 % of the
    amplitude (the car body's least damped mode decays to 3 % over those 6 s)."""
    from ngt_fullcar.model._exu import InputFeeder, simulation_settings
    v, f, A = 300 / 3.6, 3.0, 1e-3
    w = 2 * math.pi * f
    p = ModelParams.from_dict({"lateral": {"model": "3d"}, "run": {"speed": v},
                               "track": {"layout": "straight", "irregularities": False}})
    h, T = p.solver.step, 10.0
    n = int(round(T / h))
    m = build_full_car(p)
    try:
        names = m.input_names()
        col = {nm: k for k, nm in enumerate(names)}
        t = np.arange(n + 1) * h
        ramp = np.where(t < 2.0, 0.5 - 0.5 * np.cos(np.pi * t / 2.0), 1.0)
        dramp = np.where(t < 2.0, 0.5 * np.pi / 2.0 * np.sin(np.pi * t / 2.0), 0.0)
        table = np.zeros((n + 1, len(names)))
        for (yr, ydr), x in zip(m.lateral_vars, m.wheel_x):
            y = A * np.sin(w * t + w * x / v)
            yd = A * w * np.cos(w * t + w * x / v)
            table[:, col[yr]] = ramp * y
            table[:, col[ydr]] = ramp * yd + dramp * y
        feeder = InputFeeder(names, table, n, h, True)
        feeder.install(m.mbs)
        m.mbs.Assemble()
        ss = simulation_settings(h, T, p.solver.spectral_radius, 1e-8, True, output_period=h)
        m.mbs.SolveDynamic(ss)
        b = m.builder
        series = {"carbody": b.stored("carbody_coords")[:, 1:][:, 1],
                  "bogie1": b.stored("bogie1_coords")[:, 1:][:, 1],
                  "ws1": b.stored("ws1_coords")[:, 1:][:, 1]}
        ts = b.stored("carbody_coords")[:, 0]
    finally:
        m.release()
    veh = describe(p)
    sysm = L.assemble(veh, speed=v)
    H = L.frequency_response(sysm, [w])[0]                       # (n, n_in)
    u = L.profile_inputs(sysm, [w], v, "lateral")[0]
    q = H @ u
    late = ts >= 6.0
    X = np.column_stack([np.sin(w * ts[late]), np.cos(w * ts[late])])
    for name in ("carbody", "bogie1", "ws1"):
        i = sysm.dof_names.index(f"{name}_y")
        coef, *_ = np.linalg.lstsq(X, series[name][late], rcond=None)
        # a sin + b cos = Re[(b - j a) e^(j w t)]; the input A sin(...) is Re[-j A e^(...)]
        ex = coef[1] - 1j * coef[0]
        li = -1j * A * q[i]
        assert_allclose([ex.real, ex.imag], [li.real, li.imag], atol=0.03 * abs(li), err_msg=name)


def test_linear_stability_scan_edges():
    """The scan's edges: started above Wickens' critical speed the range begins at the
    scan's first speed; a crossing in the scan's last interval is found; with the default
    tolerance the crossing is within 2e-5 of the closed form (measured 2e-5: the wheelset
    also bounces and rolls on its contact)."""
    vc = wickens_critical_speed(**WS)
    veh = wheelset_vehicle(vc, **WS)
    r = linear_stability(veh, 1.3 * vc, 1.1 * vc, n=3)
    assert r.critical_speed == pytest.approx(1.1 * vc, rel=1e-12)
    assert r.unstable_ranges == [(pytest.approx(1.1 * vc, rel=1e-12), None)]
    assert r.to_dict()["unstable_ranges_kmh"] == [[pytest.approx(1.1 * vc * 3.6), None]]
    r2 = linear_stability(veh, 1.05 * vc, 0.5 * vc, n=3)        # the crossing: last interval
    assert_allclose(r2.critical_speed, vc, rtol=1e-4)
    r3 = linear_stability(veh, 1.5 * vc, 0.5 * vc)
    assert_allclose(r3.critical_speed, vc, rtol=1e-4)
    assert r3.least_damped["bogie"][0] != r3.least_damped["bogie"][0]      # nan: no bogie


_FRESH = itertools.count()


@pytest.mark.parametrize("symbolic", [True, False])
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_connector_law_is_the_normal_force_of_the_contact(symbolic, side):
    """The connector's spring law (symbolic, evaluated by Exudyn, or the Python callback)
    against normal_force, the law checked above by virtual work and by central differences:
    with the rail inputs (height w and its rate, lateral y_r and its rate) and the contact
    damping, the connector's force is (0, 0, -(N - N0)) for the displacement d = (0, d_y,
    d_z) and the rate d' of the wheel point relative to the rail point (axle level,
    phi = psi = 0, so that d_y = Y and d_z = Z - z_rail), within 1e-9 of N - N0."""
    import exudyn as exu
    from types import SimpleNamespace
    from ngt_fullcar.model.elements.wheelset_contact import _normal_law, normal_force
    p, veh, e, q, qd, u = _contact_and_state()
    w, wd, yr, ydr, _ = u
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ctx = SimpleNamespace(symbolic=symbolic, mbs=mbs, b=SimpleNamespace(keep_alive=[]))
    # symbolic variables are global to the process: fresh names for every call
    tag = next(_FRESH)
    names = [f"t_conn_{k}_{tag}" for k in ("w", "wd", "yr", "ydr")]
    for n, v in zip(names, (w, wd, yr, ydr)):
        exu.symbolic.variables.Add(n, v)
        exu.symbolic.variables.Set(n, v)
        mbs.variables[n] = v
    law = _normal_law(ctx, e, side, *names)
    dy, dz, vy, vz = 1.3e-3, -0.8e-3, 2.1e-2, -1.7e-2
    args = (mbs, 0.0, 0, [0.0, dy, dz], [0.0, vy, vz], [0.0, 0.0, e.k], [0.0, 0.0, e.c],
            [0.0, 0.0, 0.0])
    f = law.Evaluate(*args) if symbolic else law(*args)
    qq = np.zeros(7)
    qq[1], qq[2], qq[6] = dy, dz + 0.4e-3, 0.4e-3      # a rail height of 0.4 mm
    qqd = np.zeros(7)
    qqd[1], qqd[2], qqd[6] = vy, vz + 0.3e-2, 0.3e-2
    _, N = normal_force(e, side, qq, qqd, w, wd, yr, ydr, m=np)
    assert_allclose(np.asarray(f, float), [0.0, 0.0, -(N - e.load)],
                    atol=1e-9 * abs(N - e.load))
    assert abs(N - e.load) > 1e3 and e.c > 0 and abs(yr) > 0    # every term is there


def test_normal_force_at_large_angles():
    """normal_force's damping part at large roll and yaw (0.3 and 0.4 rad, where cos phi
    differs from 1 by 4.5 %): the rate of the axle point's height and lateral position by
    a central difference of the point itself, R_x(phi) R_z(psi) (0, s b0, 0), within 1e-6."""
    from ngt_fullcar.model.elements.wheelset_contact import normal_force
    import dataclasses
    p, veh, e, q, qd, u = _contact_and_state()
    q = q.copy()
    q[3], q[5] = 0.3, 0.4
    w, wd, yr, ydr, _ = u
    e0 = dataclasses.replace(e, c=0.0)
    h = 1e-7
    for side in (1.0, -1.0):
        def spring(t):
            return normal_force(e0, side, q + qd * t, qd, w + wd * t, wd, yr + ydr * t, ydr,
                                m=np)[1]
        rate = (spring(h) - spring(-h)) / (2 * h) / e.k
        n_c = normal_force(e, side, q, qd, w, wd, yr, ydr, m=np)[1]
        assert_allclose(n_c - spring(0.0), e.c * rate, rtol=1e-6)
        point = _rot(q[3], 0.0, q[5]) @ np.array([0.0, side * e.b0, 0.0])
        assert_allclose(point, [-side * e.b0 * math.sin(q[5]),
                                side * e.b0 * math.cos(q[5]) * math.cos(q[3]),
                                side * e.b0 * math.cos(q[5]) * math.sin(q[3])], rtol=1e-12)


def test_no_spin_moment_without_the_spin_creep():
    """With wheelrail.spin off the wheel law's moments are the virtual work of its forces
    alone: no moment about the contact normal (within 1e-9 of the largest force)."""
    from ngt_fullcar.model.elements.wheelset_contact import wheel_forces
    p, veh, e, q, qd, u = _contact_and_state(spin=False)
    x_ws, v = veh.body(e.wheelset).position[0], p.run.speed
    for side in (1.0, -1.0):
        f, N, fy = wheel_forces(e, side, v, x_ws, q, qd, *u, m=np)
        F = np.array(f[:3])
        Q = F @ _point_jacobian(np.array([q[3], 0.0, q[5]]), np.array([0.0, side * e.b0, -e.r0]))
        assert_allclose(np.array(f[3:6]), Q, atol=1e-9 * np.abs(F).max())


def test_centred_creep_from_tables_is_kalkers_at_the_static_load():
    """The coefficients the car takes from contact tables (``centred_creep``): tables of a
    cone whose ellipse was computed at 10 kN, read at the centred shift and scaled to
    76.5 kN by Hertz's N^(1/3), give Kalker's f11, f22, f23, f33 and the ellipse of
    ``wheelrail.creep_coefficients`` at 76.5 kN (an independent path: the ellipse solved
    at that load), within 1e-9. Off-centre rows are spoiled, so that only the row of
    y = 0 can give the answer."""
    from ngt_fullcar.profiles.dynamic import cone_tables
    from ngt_fullcar.vehicle.ngt import centred_creep
    from ngt_fullcar.wheelrail import creep_coefficients
    E, nu, r0, R, N = 2.1e11, 0.28, 0.46, 0.3, 76.5e3
    tab = cone_tables(0.15, r0, 0.75, R, E, nu, load=1.0e4)
    i0 = int(round(-tab.y0 / tab.dy))
    for key in ("ah", "bh"):
        spoiled = tab.wheel[key] * 1.7
        spoiled[i0] = tab.wheel[key][i0]
        tab.wheel[key] = spoiled
    got = centred_creep(tab, N, E, nu)
    ref = creep_coefficients(N, r0, R, E, nu)
    assert_allclose([got.f11, got.f22, got.f23, got.f33],
                    [ref.f11, ref.f22, ref.f23, ref.f33], rtol=1e-9)
    assert_allclose([got.contact.a, got.contact.b, got.contact.p0],
                    [ref.contact.a, ref.contact.b, ref.contact.p0], rtol=1e-9)


def test_the_linear_model_sees_the_equivalent_cone_of_a_profile_contact():
    """``ProfileContact.as_conical``: the conical contact of the same wheelset with the
    equivalent conicity as its cone, and every other quantity (geometry, stiffness,
    damping, load, Kalker's coefficients, spin) the profile contact's own."""
    from ngt_fullcar.vehicle.elements.profile_contact import ProfileContact
    pc = ProfileContact("contact_0", "ws1", "track0", ("rail_0l", "rail_0r"), "lateral_0",
                        None, r0=0.451, b0=0.749, k=1.3e9, c=2.0e5, load=7.7e4, lam_e=0.173,
                        f11=9.1e6, f22=8.2e6, f23=1.1e4, f33=2.2e3, spin=True)
    wc = pc.as_conical()
    assert (wc.name, wc.wheelset, wc.track, wc.inputs, wc.lateral) == \
        ("contact_0", "ws1", "track0", ("rail_0l", "rail_0r"), "lateral_0")
    assert (wc.lam, wc.r0, wc.b0, wc.k, wc.c, wc.load) == (0.173, 0.451, 0.749, 1.3e9, 2.0e5, 7.7e4)
    assert (wc.f11, wc.f22, wc.f23, wc.f33, wc.spin) == (9.1e6, 8.2e6, 1.1e4, 2.2e3, True)


@pytest.mark.parametrize("speed_kmh, c_yd", [(250.0, None), (400.0, 0.0)])
def test_max_real_part_is_exudyns_least_damped_eigenvalue(speed_kmh, c_yd):
    """``stability.max_real_part`` (the search's eigenvalues-only measure, from the linear
    interpreter) against the least damped eigenvalue of Exudyn's own linearization of the
    same car, within 1e-4 of the largest modulus (as the eigenvalue comparison above): the
    NGT car at 250 km/h (stable), and without its yaw dampers at 400 km/h, where it hunts."""
    from ngt_fullcar.stability import max_real_part
    v = speed_kmh / 3.6
    lat = {"model": "3d", **({} if c_yd is None else {"c_yd": c_yd})}
    p = ModelParams.from_dict({"lateral": lat, "run": {"speed": v},
                               "track": {"layout": "straight"}})
    m = build_full_car(p)
    try:
        ex = m.damped_eigenvalues()
    finally:
        m.release()
    got = max_real_part(describe(p), v)
    assert_allclose(got, ex[0].real, atol=1e-4 * np.abs(ex).max())
    assert (got > 0) == (c_yd == 0.0), got


def test_hertz_circle_and_the_near_circle_closed_form():
    """The circular contact (equal curvatures): Johnson's c = (3 N R / (4 E*))^(1/3) and
    approach delta = c^2 / R (eq. 4.23), R = 1 / (A + B). Just below the circle (curvature
    ratio 1 - 1e-8) the semi-axis ratio is the series b/a = (1 - m)^(-1/2) with
    m = (1 - ratio) / (3/4) (the first term of the ratio's expansion in m), to 1e-12:
    a root search would lose half the digits there. Valid inputs at the edges of the
    checks (N = 0.5 N, E = 0.5 Pa, nu = 0) give the same laws."""
    from ngt_fullcar.wheelrail import hertz_ellipse
    A = 1.087
    for N, E, nu in ((76.5e3, 2.1e11, 0.25), (0.5, 2.1e11, 0.25), (76.5e3, 0.5, 0.25),
                     (76.5e3, 2.1e11, 0.0)):
        e_star = E / (2 * (1 - nu ** 2))
        R = 1 / (2 * A)
        c = (3 * N * R / (4 * e_star)) ** (1 / 3)
        h = hertz_ellipse(N, A, A, E, nu)
        assert_allclose([h.a, h.b, h.approach, h.p0],
                        [c, c, c ** 2 / R, 3 * N / (2 * math.pi * c ** 2)], rtol=1e-12)
    q = 1 - 1e-8
    h = hertz_ellipse(76.5e3, A, A * q, 2.1e11, 0.25)
    m = (1 - q) / 0.75
    assert_allclose(h.b / h.a, (1 - m) ** -0.5, rtol=1e-12)


def test_kalker_coefficients_of_the_circle_and_the_checks_message():
    """Kalker's table at a/b = 1, nu = 0.25: C11 4.12, C22 3.67, C23 1.47, C33 1.19 (Kalker
    1990, Table E.3); both halves of the table (a <= b, a >= b) meet there; creep
    coefficients of a circular contact are G c^2 C11, G c^2 C22, G c^3 C23, G c^4 C33
    (Kalker's scaling with c = sqrt(a b)); a ratio outside the table is one line naming
    it."""
    from ngt_fullcar.errors import ParameterError
    from ngt_fullcar.wheelrail import creep_coefficients, kalker_coefficients
    ref = [4.12, 3.67, 1.47, 1.19]
    for r in (1.0, 1 - 1e-12, 1 + 1e-12):
        c = kalker_coefficients(r, 0.25)
        assert_allclose([c["C11"], c["C22"], c["C23"], c["C33"]], ref, rtol=1e-9)
    E, nu = 2.1e11, 0.25
    G = E / (2 * (1 + nu))
    # a circle: the wheel's rolling radius equals the rail's crown radius (0.3 m both)
    cc = creep_coefficients(76.5e3, 0.3, 0.3, E, nu)
    c2 = cc.contact.a * cc.contact.b
    assert_allclose(cc.contact.a, cc.contact.b, rtol=1e-12)
    assert_allclose([cc.f11, cc.f22, cc.f23, cc.f33],
                    [G * c2 * 4.12, G * c2 * 3.67, G * c2 ** 1.5 * 1.47, G * c2 ** 2 * 1.19],
                    rtol=1e-9)
    with pytest.raises(ParameterError) as err:
        kalker_coefficients(20.0, 0.25)
    assert str(err.value).endswith("[0.1, 10] (Kalker's table)")

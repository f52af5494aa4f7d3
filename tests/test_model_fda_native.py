"""Tests of the native Exudyn FDA element (ngt_fullcar.model.fda_native).

References are independent of the element: energy sums written out here, the
closed-form rotation of a rigid body, the plain-numpy equations of
ngt_fullcar.fda.reference_response (integrated by scipy), and the matrices and
quasi-linear harmonic balance of ngt_fullcar.linear (Eq. 2.44/2.48).
"""

import math

import numpy as np
import exudyn as exu
import pytest
from exudyn.itemInterface import MarkerNodeCoordinate, ObjectConnectorCoordinate
from numpy.testing import assert_allclose

from ngt_fullcar import fda as F
from ngt_fullcar import linear
from ngt_fullcar.model import quarter_car as qc
from ngt_fullcar.model._exu import OVT, Builder, simulation_settings
from ngt_fullcar.model.fda_native import add_native_fda
from ngt_fullcar.track import raised_cosine


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------

def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def d_rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[0, 0, 0], [0, -s, -c], [0, c, -s]])


def d_rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[-s, 0, c], [0, 0, 0], [-c, 0, -s]])


def harmonic_fit(t, y, w):
    """Amplitude of the fundamental of y at angular frequency w (least squares)."""
    A = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)])
    c, *_ = np.linalg.lstsq(A, y, rcond=None)
    return float(np.hypot(c[0], c[1]))


# --------------------------------------------------------------------------
# energy: undamped FDA on a bouncing, rolling and pitching rigid car body
# --------------------------------------------------------------------------

def _energy_run(h):
    """Rigid car body on four vertical springs, FDA off-centre, plunger spring to ground.

    Damper deactivated; no gravity (the potential is then the springs' only).
    Returns the relative drift max|E - E0| / E0 over 10 s and the fluid's share of E.
    """
    fda = F.preset("ngt-quarter")
    b = Builder()
    mbs = b.mbs
    m, jx, jy = 12000.0, 9000.0, 60000.0
    jz = jx + jy                        # Builder.rigid_body's default for the held yaw
    body, node = b.rigid_body(m, jx, jy, [0, 0, 2.0], free=("z", "roll", "pitch"), gravity=False)
    k = 1.0e5
    for i, (x, y) in enumerate(((4, 1), (4, -1), (-4, 1), (-4, -1))):
        sp = b.vertical_spring(b.ground_point([x, y, 0.7]), b.point(body, [x, y, 0]), k, 0.0, 0.0, 1.3)
        b.sensor_object(f"sp{i}", sp, OVT.Force)
    r = [3.0, 1.0, 0.0]                 # off-centre: bounce, roll and pitch all move it
    nf = add_native_fda(b, body, r, [3.0, 1.0, 2.0], b.ground, [3.0, 1.0, 0.7], [3.0, 1.0, 0.7], fda)
    mbs.SetObjectParameter(nf.damper, "activeConnector", False)
    vz, wx, wy = 0.05, 0.02, -0.015
    mbs.SetNodeParameter(node, "initialVelocities", [0, 0, vz, wx, wy, 0])
    # the follower must start with the attachment point's velocity (z: vz + wx y - wy x)
    mbs.SetNodeParameter(nf.follower_node, "initialVelocities", [0, 0, vz + wx * r[1] - wy * r[0]])
    mbs.SetNodeParameter(nf.plunger_node, "initialVelocities", [-0.03])
    b.sensor_node("v", node, OVT.Velocity)
    b.sensor_node("wl", node, OVT.AngularVelocityLocal)
    b.sensor_node("vf", nf.follower_node, OVT.Velocity)
    b.sensor_node("vp", nf.plunger_node, OVT.Coordinates_t)
    mbs.Assemble()
    # spectral radius 1: generalized-alpha without numerical damping (the trapezoidal
    # rule, which conserves the energy of a linear system exactly); the modes are near
    # 1 Hz, so h = 1 ms leaves the O((w h)^2) error of the weak rotational nonlinearity
    # (angles ~0.01 rad) far below the bound
    ss = simulation_settings(h, 10.0, 1.0, 1e-12, False, h)
    ss.timeIntegration.newton.absoluteTolerance = 1e-12
    mbs.SolveDynamic(ss)
    v, wl = b.stored("v")[:, 1:], b.stored("wl")[:, 1:]
    vc, vp = b.stored("vf")[:, 3], b.stored("vp")[:, 1]
    mt = fda.M_total                    # M_f plus the plunger mass
    T_body = 0.5 * m * np.sum(v ** 2, 1) + 0.5 * (jx * wl[:, 0] ** 2 + jy * wl[:, 1] ** 2 + jz * wl[:, 2] ** 2)
    T_fluid = 0.5 * (mt[0, 0] * vc ** 2 + 2 * mt[0, 1] * vc * vp + mt[1, 1] * vp ** 2)
    V = sum(b.stored(f"sp{i}")[:, 3] ** 2 / (2 * k) for i in range(4))
    V = V + b.stored("fda_spring_force")[:, 3] ** 2 / (2 * fda.k_pi)
    E = T_body + T_fluid + V
    return float(np.max(np.abs(E - E[0])) / E[0]), float(T_fluid.max() / E[0])


def test_energy_conserved_with_fluid_inertia():
    drift, fluid_share = _energy_run(1e-3)
    # the fluid carries a large part of the energy, so an error in M_f would show
    assert fluid_share > 0.3
    # 1e-4 asked; measured 3.9e-10 at h = 1 ms: only the weak rotational
    # nonlinearity breaks exact conservation of the trapezoidal rule
    assert_allclose(drift, 0.0, atol=1e-6, err_msg=f"energy drift {drift:.2e}")


# --------------------------------------------------------------------------
# kinematics: exact attachment point on a pitched and rolled body
# --------------------------------------------------------------------------

def test_attachment_kinematics_exact():
    fda = F.preset("case1")
    phi, theta = 0.04, 0.03             # initial roll and pitch [rad]
    dphi, dtheta, vz = 0.02, -0.01, 0.05
    p0 = np.array([0.0, 0.0, 2.0])
    r = np.array([8.0, 1.2, -0.3])      # attachment point in body coordinates
    pa = p0 + rot_x(phi) @ rot_y(theta) @ r      # Tait-Bryan xyz: A = Rx Ry Rz
    va = np.array([0, 0, vz]) + (d_rot_x(phi) @ rot_y(theta) * dphi
                                 + rot_x(phi) @ d_rot_y(theta) * dtheta) @ r
    b = Builder()
    mbs = b.mbs
    body, node = b.rigid_body(30000, 5e4, 1.5e6, list(p0), free=("z", "roll", "pitch"), gravity=False)
    mbs.SetNodeParameter(node, "initialCoordinates", [0, 0, 0, phi, theta, 0])
    mbs.SetNodeParameter(node, "initialVelocities", [0, 0, vz, dphi, dtheta, 0])
    for x, y in ((8, 1), (8, -1), (-8, 1), (-8, -1)):
        b.vertical_spring(b.ground_point([x, y, 0.7]), b.point(body, [x, y, 0]), 2e5, 1e3, 0.0, 1.3)
    nf = add_native_fda(b, body, list(r), list(pa), b.ground, [8, 1.2, 0.7], [8, 1.2, 0.7], fda)
    mbs.SetNodeParameter(nf.follower_node, "initialVelocities", list(va))
    marker = b.point(body, list(r))
    mbs.Assemble()
    ini = exu.ConfigurationType.Initial
    pm0 = np.array(mbs.GetMarkerOutput(marker, OVT.Position, configuration=ini))
    pf0 = np.array(mbs.GetNodeOutput(nf.follower_node, OVT.Position, configuration=ini))
    # closed-form rotation: exact to round-off
    assert_allclose(pm0, pa, rtol=0, atol=1e-12, err_msg="marker vs closed-form rotation")
    assert_allclose(pf0, pm0, rtol=0, atol=1e-12, err_msg="follower vs marker, initial")
    # the small-angle (Jacobian) prediction z + y phi - x theta is measurably wrong
    z_lin0 = p0[2] + r[2] + r[1] * phi - r[0] * theta
    assert abs(pa[2] - z_lin0) > 2e-4     # measured 5.9e-4 m

    mbs.SolveDynamic(simulation_settings(1e-3, 2.0, 0.8, 1e-10, False, 1e-3))
    q = np.array(mbs.GetNodeOutput(node, OVT.Coordinates))
    pm = np.array(mbs.GetMarkerOutput(marker, OVT.Position))
    pf = np.array(mbs.GetNodeOutput(nf.follower_node, OVT.Position))
    pe = p0 + q[:3] + rot_x(q[3]) @ rot_y(q[4]) @ r
    # position-level constraint solved by Newton: round-off level (measured 0.0)
    assert_allclose(pf, pm, rtol=0, atol=1e-12, err_msg="follower vs marker after 2 s")
    assert_allclose(pm, pe, rtol=0, atol=1e-12, err_msg="marker vs closed form after 2 s")
    z_lin = p0[2] + q[2] + r[2] + r[1] * q[3] - r[0] * q[4]
    assert abs(pf[2] - z_lin) > 1e-5     # measured 1.3e-4 m


# --------------------------------------------------------------------------
# reference: prescribed motion of both points vs fda.reference_response
# --------------------------------------------------------------------------

def _prescribed_run(h, symbolic=True, T=3.0):
    """Car-side and bogie-side 1-D masses driven exactly by coordinate constraints."""
    fda = F.preset("ngt-quarter")
    f_hz = 1.3
    motion = F.harmonic_motion(0.004, 0.006, f_hz, phase_b=0.7)
    b = Builder()
    mbs = b.mbs
    mc = 50.0
    car, nc = b.vertical_mass(mc, [0, 0, 1.0], gravity=False)
    bog, nb = b.vertical_mass(10.0, [0, 0, 0.5], gravity=False)
    nf = add_native_fda(b, car, [0, 0, 0], [0, 0, 1.0], bog, [0, 0, 0], [0, 0, 0.5], fda, symbolic=symbolic)
    cons = []
    for node, k in ((nc, 0), (nb, 3)):
        m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        cons.append(mbs.AddObject(ObjectConnectorCoordinate(
            markerNumbers=[b._ground_coord_marker, m],
            offsetUserFunction=lambda mbs_, t, i, lo, k=k: motion(t)[k])))
    z = motion(0.0)   # consistent initial state (generalized-alpha does not project)
    mbs.SetNodeParameter(nc, "initialCoordinates", [z[0]])
    mbs.SetNodeParameter(nc, "initialVelocities", [z[1]])
    mbs.SetNodeParameter(nb, "initialCoordinates", [z[3]])
    mbs.SetNodeParameter(nb, "initialVelocities", [z[4]])
    mbs.SetNodeParameter(nf.follower_node, "initialVelocities", [0, 0, z[1]])
    b.sensor_object("lam", cons[0], OVT.Force)
    b.sensor_node("zp", nf.plunger_node, OVT.Coordinates)
    mbs.Assemble()
    # rho_inf 0.8: with 1.0 the index-3 Lagrange multiplier (the car-side force)
    # carries an undamped period-2 oscillation
    mbs.SolveDynamic(simulation_settings(h, T, 0.8, 1e-12, False, h))
    t = b.stored("zp")[:, 0]
    ref = F.reference_response(fda, motion, t)
    a_c = np.array([motion(x)[2] for x in t])
    out = {"z_pi": b.stored("zp")[:, 1],
           # force of the FDA on the car body: m_c a_c = -lambda + F_fda
           "force_car": mc * a_c + b.stored("lam")[:, 1],
           "force_bogie": b.stored("fda_spring_force")[:, 3],
           "damper": b.stored("fda_damper_force")[:, 3]}
    ref["damper"] = fda.damping_force(ref["v_rel"])
    sl = slice(int(0.5 / h), -1)   # skip the start-up of lambda and the last output
    err = {k: float(np.max(np.abs(out[k][sl] - ref[k][sl])) / np.max(np.abs(ref[k])))
           for k in ("z_pi", "force_car", "force_bogie", "damper")}
    return err, out


def test_reference_response_prescribed_motion():
    e1, _ = _prescribed_run(1e-3)
    e2, _ = _prescribed_run(5e-4)
    for key in e1:
        # measured at h = 0.5 ms: z_pi 2.6e-6, force_car 3.4e-6, force_bogie 2.5e-6,
        # damper 4.5e-6 (relative to the peak); the bound 2e-5 is set by the step
        assert_allclose(e2[key], 0.0, atol=2e-5, err_msg=f"{key}: relative error {e2[key]:.2e}")
        # second-order convergence: halving h divides the error by ~4 (measured 3.3-3.8)
        assert e1[key] / e2[key] > 3.0, f"{key}: {e1[key]:.2e} -> {e2[key]:.2e}"


def test_python_callback_equals_symbolic():
    _, sym = _prescribed_run(1e-3, symbolic=True, T=1.0)
    _, py = _prescribed_run(1e-3, symbolic=False, T=1.0)
    # the same law evaluated in C++ and in Python: identical up to round-off
    assert_allclose(py["z_pi"], sym["z_pi"], rtol=0, atol=1e-12, err_msg="z_pi python vs symbolic")
    assert_allclose(py["damper"], sym["damper"], rtol=1e-9, atol=1e-9, err_msg="damper python vs symbolic")


# --------------------------------------------------------------------------
# eigenvalues of the quarter cars with FDA vs Eq. 2.44 / 2.48 (ngt_fullcar.linear)
# --------------------------------------------------------------------------

CASES_FDA = [("road", "spring"), ("mb1", "rigid"), ("mb1", "spring"), ("ngt", "rigid"), ("ngt", "spring")]


@pytest.mark.parametrize("car,contact", CASES_FDA)
def test_eigenfrequencies_with_fda(car, contact):
    model = qc.build_quarter_car(car, "default", contact=contact)
    lin = qc.linear_reference(model)
    f_lin = np.sort(linear.modal_analysis(lin).freq_hz)
    f_exu = qc.eigenfrequencies(model)
    f_exu = f_exu[f_exu > 1e-3]          # the nullspace variant returns only the constrained system
    assert f_exu.size == f_lin.size
    # 0.1 % asked; measured <= 7.8e-7 (Exudyn differentiates the stiffness numerically)
    assert_allclose(f_exu, f_lin, rtol=1e-3, err_msg=f"{car}/{contact}")


@pytest.mark.parametrize("car,contact,c_contact", [("road", "spring", 0.0), ("ngt", "rigid", 0.0),
                                                   ("mb1", "spring", 0.0), ("ngt", "spring", 2e4)])
def test_damped_eigenvalues_with_fda(car, contact, c_contact):
    """Complex eigenvalues with the suspension (and track) damping.

    The FDA damper has a zero linearization at rest (d(C_q v|v|)/dv = 0 at v = 0),
    so the reference is Eq. 2.44/2.48 with c_fda = 0, solved here as a first-order
    system from the matrices.
    """
    model = qc.build_quarter_car(car, "default", contact=contact, c_contact=c_contact)
    lam_exu = qc.eigenfrequencies(model, damped=True)
    lin = qc.linear_reference(model, c_fda=0.0)
    n = lin.n
    Minv = np.linalg.inv(lin.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ lin.K, -Minv @ lin.C]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 1e-9 * np.abs(lam)]          # one per oscillating pair
    lam = lam[np.argsort(np.abs(lam))]
    assert lam_exu.size == lam.size
    # 0.1 % of |lambda| (real and imaginary parts together); measured <= 3.7e-8
    assert_allclose(np.abs(lam_exu - lam) / np.abs(lam), 0.0, atol=1e-3,
                    err_msg=f"{car}/{contact}: |lambda_exu - lambda| / |lambda|")
    assert_allclose(lam_exu.imag, lam.imag, rtol=1e-3, err_msg=f"{car}/{contact}: damped frequencies")


# --------------------------------------------------------------------------
# harmonic response with the quadratic damper vs the quasi-linear prediction
# --------------------------------------------------------------------------

def _harmonic(car, f_hz, U, h=1e-3, T=36.0, fda="default"):
    w = 2 * np.pi * f_hz
    t = np.arange(int(round(T / h)) + 1) * h
    model = qc.build_quarter_car(car, fda)
    qc.simulate(model, U * np.sin(w * t) * raised_cosine(t, 3.0), h)
    b = model.builder
    ts, acc = b.stored("carbody_acc")[:, 0], b.stored("carbody_acc")[:, 1]
    s_rel = b.stored("fda_damper_disp")[:, 3]
    n_per = int(15 * f_hz)              # the last whole periods within 15 s
    mask = ts >= T - n_per / f_hz - 1e-9
    ql = linear.quasi_linear_harmonic(qc.linear_reference(model), w, U)
    return {"X": harmonic_fit(ts[mask], s_rel[mask], w), "X_ql": ql.amplitude_rel,
            "acc": harmonic_fit(ts[mask], acc[mask], w), "acc_ql": abs(w ** 2 * ql.outputs["z_c"])}


@pytest.mark.parametrize("f_hz", [0.6, 0.85, 1.5])
def test_harmonic_response_quasi_linear(f_hz):
    small, large = _harmonic("ngt", f_hz, 0.5e-3), _harmonic("ngt", f_hz, 8e-3)
    for U, r in ((0.5e-3, small), (8e-3, large)):
        # the quasi-linear model keeps only the fundamental of C_q v|v| (describing
        # function); measured errors: stroke X <= 1.7 %, car-body acceleration <= 0.1 %
        assert_allclose(r["X"], r["X_ql"], rtol=0.03, err_msg=f"stroke, {f_hz} Hz, U {U}")
        assert_allclose(r["acc"], r["acc_ql"], rtol=0.005, err_msg=f"acceleration, {f_hz} Hz, U {U}")
    # amplitude dependence (the study's Fig. 3.9): the transmissibility changes with U,
    # and the Exudyn element changes as the quasi-linear model does
    t_exu = (large["acc"] / 8e-3) / (small["acc"] / 0.5e-3)
    t_ql = (large["acc_ql"] / 8e-3) / (small["acc_ql"] / 0.5e-3)
    assert_allclose(t_exu, t_ql, rtol=0.005, err_msg=f"amplitude dependence at {f_hz} Hz")
    if f_hz == 0.85:                    # at the absorber: +14 % from 0.5 to 8 mm (measured)
        assert t_exu > 1.05


@pytest.mark.parametrize("f_hz", [0.85, 1.5])
def test_harmonic_response_of_the_orifice_fda_quasi_linear(f_hz):
    # the orifice FDA (d_o = 0.6 d: K_o = 18.6, 14 x the study's loss) on the NGT quarter
    # car against the quasi-linear harmonic balance with its C_q (8/(3 pi) C_q w X) and
    # M_f: the same describing-function bounds as for the plain FDA
    base = F.preset("ngt-quarter")
    f = base.replace(variant="orifice", orifice_d=0.6 * base.channel_diameter)
    assert f.C_q > 10 * base.C_q
    r = _harmonic("ngt", f_hz, 4e-3, fda=f)
    assert_allclose(r["X"], r["X_ql"], rtol=0.03, err_msg=f"orifice stroke, {f_hz} Hz")
    assert_allclose(r["acc"], r["acc_ql"], rtol=0.005, err_msg=f"orifice acceleration, {f_hz} Hz")
    # and the orifice does change the response (more damping: smaller stroke)
    plain = _harmonic("ngt", f_hz, 4e-3, fda=base)
    assert r["X"] < 0.9 * plain["X"]


# --------------------------------------------------------------------------
# the element's pieces on their own: the Python damper law, the controller's record
# --------------------------------------------------------------------------

@pytest.mark.parametrize("axis", [2, 0])
def test_python_damper_law_is_the_quadratic_loss(axis):
    # docs/study.md section 2: f = C_q v|v| on the relative velocity along the element's
    # axis (exact sign), or C_q v^2 (2/pi) atan(atf v) (smooth sign); the controlled
    # cross-section reads C_q from its variable and adds alpha' rho A l v
    from types import SimpleNamespace

    from ngt_fullcar.model.fda_native import damping_user_function
    fda = F.preset("case5")
    vel = [0.0, 0.0, 0.0]
    vel[axis] = -0.3
    other = [0.7, 0.2, 0.4]          # velocity along the other axes: not used
    v = [o if i != axis else vel[i] for i, o in enumerate(other)]
    mbs = SimpleNamespace(variables={"cq": 2.0 * fda.C_q, "rate": 55.0})
    for mode, f_want in (("exact", fda.C_q * -0.3 * 0.3),
                         ("atan", fda.C_q * 0.09 * (2 / math.pi) * math.atan(fda.atf * -0.3))):
        f = fda.replace(sign_mode=mode)
        uf = damping_user_function(f, False, None, "x", axis=axis)
        out = uf(mbs, 0.0, 0, [0, 0, 0], v, 0.0, 0.0, 0.0)
        want = [0.0, 0.0, 0.0]
        want[axis] = f_want
        assert_allclose(out, want, rtol=1e-14, atol=0, err_msg=f"{mode} sign")
    uf = damping_user_function(fda, False, None, "x", cq_var="cq", rate_var="rate", axis=axis)
    out = uf(mbs, 0.0, 0, [0, 0, 0], v, 0.0, 0.0, 0.0)
    assert_allclose(out[axis], 2.0 * fda.C_q * -0.3 * 0.3 + 55.0 * -0.3, rtol=1e-14,
                    err_msg="controlled: C_q(alpha) v|v| + alpha' rho A l v")
    assert sum(abs(x) for i, x in enumerate(out) if i != axis) == 0.0


def test_is_controlled_only_for_an_active_fda_with_a_moving_controller():
    from ngt_fullcar.model.fda_native import is_controlled
    case5 = F.preset("case5")
    assert not is_controlled(case5)
    assert not is_controlled(case5.replace(variant="active", controller="passive"))
    assert is_controlled(case5.replace(variant="active", controller="skyhook"))
    assert not is_controlled(F.preset("case5").replace(variant="orifice", orifice_d=0.01))


def test_controller_series_before_any_step_is_the_design_alpha():
    # a run stopped before its first step: alpha at its design value, no actuator power
    from ngt_fullcar.model.fda_native import NativeController
    c = NativeController.__new__(NativeController)
    c.fda = F.preset("case5").replace(variant="active", controller="skyhook")
    c.fdas = [None] * 4
    c._rec, c._rec_t, c._k = np.zeros((3, 4, 2)), np.zeros(3), 0
    out = c.series(np.array([0.0, 0.1, 0.2]))
    assert_allclose(out["fda_alpha"], np.full((3, 4), c.fda.alpha), rtol=0, atol=0, err_msg="alpha")
    assert_allclose(out["fda_actuator_power"], np.zeros((3, 4)), rtol=0, atol=0, err_msg="power")
    c._rec[:2, :, 0] = [[20.0] * 4, [30.0] * 4]
    c._rec[:2, :, 1] = [[-1.0] * 4, [2.0] * 4]
    c._rec_t[:2] = [0.0, 0.1]
    c._k = 2
    got = c.series(np.array([0.0, 0.05, 0.1, 0.3]))
    # the record at or after each time; beyond the last, the last
    assert_allclose(got["fda_alpha"], [[20.0] * 4] + [[30.0] * 4] * 3, rtol=0, atol=0,
                    err_msg="alpha at the step ending at or after each time")
    assert_allclose(got["fda_actuator_power"], [[-1.0] * 4] + [[2.0] * 4] * 3, rtol=0, atol=0,
                    err_msg="power at the step ending at or after each time")


def test_an_fda_off_the_vertical_needs_the_linear_network():
    # standalone (a follower node on the car point) the element is vertical only
    b = Builder(exu.SystemContainer())
    car, _ = b.vertical_mass(100.0, [0.0, 0.0, 1.0], gravity=False)
    bogie, _ = b.vertical_mass(50.0, [0.0, 0.0, 0.5], gravity=False)
    with pytest.raises(ValueError, match=r"^an FDA along x or y needs the linear network \(car_row\)$"):
        add_native_fda(b, car, [0, 0, 0], [0.0, 0.0, 1.0], bogie, [0, 0, 0], [0.0, 0.0, 0.5],
                       F.preset("case5"), axis=0)


def _skyhook_run(symbolic=True, **solver):
    from ngt_fullcar.parameters import ModelParams
    from ngt_fullcar.simulate import run
    from ngt_fullcar.spec import RunSpec
    f = F.preset("case5").replace(variant="active", controller="skyhook")
    p = ModelParams.from_dict({"run": {"duration": 6.0}, "solver": solver}).replace(fda=f)
    return run(RunSpec(p, "case5", "native", None), keep_series=True, symbolic=symbolic)


def test_controlled_fda_stays_on_the_converged_solution():
    """The controller rewrites M_f(alpha) every step; a modified-Newton Jacobian that kept
    the M_f of its last update would leave the plunger acceleration off (fda_native.
    JACOBIAN_ALPHA_CHANGE). Reference: the same run converged (Newton tolerance 1e-8).
    Measured (case 5, skyhook, 6 s): the stroke rms 0.016 % and the floor rms 0.08 % from
    it; without the Jacobian refresh 0.59 % and 0.26 %. Bounds: 0.2 % and 0.15 %."""
    a, ref = _skyhook_run().summary, _skyhook_run(newton_rel_tol=1e-8).summary
    assert_allclose(a["fda_rms_s_rel_m"], ref["fda_rms_s_rel_m"], rtol=2e-3, err_msg="stroke")
    for pos in ("front", "centre", "rear"):
        assert_allclose(a["rms_acc_z_m_s2"][pos], ref["rms_acc_z_m_s2"][pos], rtol=1.5e-3,
                        err_msg=f"floor {pos}")


def test_controlled_fda_python_callbacks_equal_the_symbolic_ones():
    # the Python dampers read C_q(alpha) and alpha' rho A l from mbs.variables, which the
    # controller writes for them; the same arithmetic as the symbolic (C++) functions
    # (measured: equal to the last bit; bound 1e-12 of the signal)
    a, b = _skyhook_run(), _skyhook_run(symbolic=False)
    for k in ("fda_s_rel", "fda_alpha", "acc_z_centre"):
        x, y = a.series[k], b.series[k]
        assert_allclose(y, x, rtol=0, atol=1e-12 * np.max(np.abs(x)), err_msg=k)


def test_controller_record_grows_past_the_steps_announced(monkeypatch):
    # a controller told of fewer steps than the run takes doubles its record: the same
    # alpha and power as with the right count
    from ngt_fullcar.model.fda_native import NativeController
    a = _skyhook_run()
    orig = NativeController.__init__

    def short(self, mbs, fdas, fda, step, n_steps, symbolic=True):
        orig(self, mbs, fdas, fda, step, 3, symbolic)
    monkeypatch.setattr(NativeController, "__init__", short)
    b = _skyhook_run()
    for k in ("fda_alpha", "fda_actuator_power"):
        assert np.array_equal(a.series[k], b.series[k]), k


@pytest.mark.parametrize("sign_mode", ["exact", "atan"])
@pytest.mark.parametrize("symbolic", [True, False])
def test_damper_force_in_the_run_is_the_quadratic_loss(sign_mode, symbolic):
    # the connector's force, at every output step of a run with a moving car-side mass,
    # is the loss law of docs/study.md section 2 at the connector's own relative velocity:
    # C_q v|v| (exact sign) or C_q v^2 (2/pi) atan(atf v) (smooth sign), in C++ and Python
    fda = F.preset("ngt-quarter").replace(sign_mode=sign_mode, atf=200.0)
    b = Builder()
    mbs = b.mbs
    car, nc = b.vertical_mass(50.0, [0, 0, 1.0], gravity=False)
    bog, nb = b.vertical_mass(10.0, [0, 0, 0.5], gravity=False)
    nf = add_native_fda(b, car, [0, 0, 0], [0, 0, 1.0], bog, [0, 0, 0], [0, 0, 0.5], fda,
                        symbolic=symbolic, name="fda")
    m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nc, coordinate=0))
    mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[b._ground_coord_marker, m],
                                            offsetUserFunction=lambda mbs_, t, i, lo:
                                            0.004 * math.sin(2 * math.pi * 2.0 * t)))
    mbs.SetNodeParameter(nc, "initialVelocities", [0.004 * 2 * math.pi * 2.0])
    mbs.SetNodeParameter(nf.follower_node, "initialVelocities", [0, 0, 0.004 * 2 * math.pi * 2.0])
    b.sensor_object("dv", nf.damper, OVT.Velocity)
    mbs.Assemble()
    mbs.SolveDynamic(simulation_settings(1e-3, 0.5, 0.8, 1e-12, False, 1e-3))
    v = b.stored("dv")[:, 3]
    f = b.stored("fda_damper_force")[:, 3]
    if sign_mode == "exact":
        want = fda.C_q * v * np.abs(v)
    else:
        want = fda.C_q * v * v * (2 / math.pi) * np.arctan(200.0 * v)
    assert np.max(np.abs(v)) > 0.01
    assert_allclose(f, want, rtol=1e-9, atol=1e-9 * np.max(np.abs(want)), err_msg=sign_mode)


def test_symbolic_damper_function_is_kept_alive_by_the_builder():
    # a symbolic user function must outlive the build (Exudyn holds only a pointer):
    # the builder keeps the one it returns
    from ngt_fullcar.model.fda_native import damping_user_function
    b = Builder()
    n0 = len(b.keep_alive)
    f = damping_user_function(F.preset("case5"), True, b, "ObjectConnectorCartesianSpringDamper")
    assert len(b.keep_alive) == n0 + 1 and b.keep_alive[-1] is f


def test_every_fda_of_the_3d_car_pulls_along_its_own_axis():
    # the car in 3-D with yaw FDAs (along x) beside the secondary ones (along z): at any
    # state each connector's force, evaluated by Exudyn from the symbolic law, is
    # C_q v|v| of its own relative velocity along its own axis, and nothing across it
    from ngt_fullcar.fda import PRESETS
    from ngt_fullcar.model.fullcar import build_full_car
    from ngt_fullcar.parameters import ModelParams
    p = ModelParams.from_dict({"lateral": {"model": "3d", "yaw_damper": "fda"}}).replace(
        fda=PRESETS["case5"])
    m = build_full_car(p, "native")
    try:
        mbs = m.mbs
        mbs.Assemble()
        qd = 0.01 * np.random.default_rng(1).normal(size=mbs.systemData.ODE2Size())
        mbs.systemData.SetODE2Coordinates_t(qd.tolist())
        axes = []
        for nf, pt in zip(m.fdas, m.fda_points):
            ax = pt["axis"]
            axes.append(ax)
            f = np.asarray(mbs.GetObjectOutput(nf.damper, OVT.Force))
            v = np.asarray(mbs.GetObjectOutput(nf.damper, OVT.Velocity))[ax]
            want = np.zeros(3)
            want[ax] = pt["fda"].C_q * v * abs(v)
            assert abs(v) > 1e-4
            assert_allclose(f, want, rtol=1e-12, atol=1e-12 * abs(want[ax]), err_msg=pt["name"])
        assert sorted(set(axes)) == [0, 2] and len(axes) == 8
    finally:
        m.release()

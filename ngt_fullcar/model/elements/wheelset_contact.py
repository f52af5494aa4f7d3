"""Exudyn builder of ``ngt_fullcar.vehicle.elements.WheelsetContact``.

The contact law is written once, exactly, in ``wheel_forces`` (conical wheels on
knife-edge rails, Kalker's linear creep; the forces at the rotated contact point). The
builder splits it in two parts, so that no residual evaluates a long expression:

* **the normal force** per wheel: a Cartesian connector (Exudyn's own point kinematics)
  between the rail point of the track unit and the wheel's point on the axle at
  +-b0, with a short symbolic law (``normal_force``): the Hertzian spring over the
  rail height and the conical rise s lambda (y - y_r);
* **everything else** (creep forces, the lateral part of the normal force, their
  moments): linear in the motion and the inputs in the linear theory, so it goes on the
  linear network as constant stiffness and damping blocks, taken from ``wheel_forces``
  less ``normal_force`` by complex-step differentiation about the reference
  (``rest_linearization``, exact to round-off); the input part (the track's lateral
  position, the curvature) is one small symbolic load per wheelset.

The two parts agree with ``wheel_forces`` to first order in the motion (the
difference is of the order r0 phi^2: the normal force acts at the axle height, not at
the contact point r0 below; tests/test_lateral.py). ``FullCarModel.series``
evaluates the same laws with numpy on the stored coordinates (the wheel forces Y and Q).

The run writes the rail inputs into symbolic variables once per step: the rail heights
(``model.var_names``), the lateral track position under each wheelset
(``model.lateral_vars``) and the curvature of the track at the car-body centre
(``model.kappa_c_var``), whose frame the car's coordinates are taken in.
"""

from __future__ import annotations

import math

import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import ObjectGenericODE2

from ...vehicle import WheelsetContact
from .._exu import ESYM, sparse_matrix, symbolic_generic_force
from .base import BuildContext

#: coordinates of one wheel's law: the wheelset node (6) and the rail node (1)
N_COORDS = 7
#: the order of the inputs of the linearization: rail height and rate, lateral track
#: position and rate, curvature at the car-body centre
INPUTS = ("w", "wd", "y_r", "yd_r", "kappa_c")
#: the wheelset's coordinates in Exudyn's Tait-Bryan node
COORDS = ("x", "y", "z", "roll", "pitch", "yaw")


def wheel_forces(e: WheelsetContact, s: float, speed: float, x_ws: float, q, qd, w, wd, y_r,
                 yd_r, kappa_c, m=math, free=(True,) * 6):
    """The generalized forces of one wheel on [X, Y, Z, phi, theta, psi, z_rail].

    Parameters
    ----------
    e : WheelsetContact
    s : float
        +1 the left wheel, -1 the right one.
    speed : float
        Running speed v [m/s].
    x_ws : float
        The wheelset's position along the car [m].
    q, qd : sequences of 7
        Coordinates and velocities (displacements from the reference).
    w, wd, y_r, yd_r, kappa_c
        The inputs: rail height [m] and rate, the track's lateral position [m] and rate,
        the curvature at the car-body centre [1/m].
    m : module
        The math of the expression: ``math``/``numpy`` or Exudyn's symbolic module.
    free : sequence of 6 bool
        Which wheelset coordinates are free; the force on a held one is 0 (its
        constraint takes it), which keeps the symbolic expression short.

    Returns
    -------
    (forces, N, Y): the 7 generalized forces, the normal load N [N] and the lateral force
    on the wheel Y [N] (creep and normal part, in the track plane).

    Notes
    -----
    The forces (fx, Y, N) act at the contact point p = R_x(phi) R_z(psi) (0, s b0, -r0)
    (theta is the rolling angle, 0 in the reference); their moment p x F about the
    centre maps to the Tait-Bryan coordinates by the rows (1, 0, 0), (0, cos phi,
    sin phi), (0, -sin phi, cos phi). Written out, the theta and psi rows simplify to
    -r0 fx + px (sin phi Y - cos phi N) + sin phi mz and
    -s b0 (cos psi fx + sin psi (sin phi N + cos phi Y)) + cos phi mz: every residual
    evaluates each row's expression tree in full, so short rows are fast rows.
    """
    lam, r0, b0, v = e.lam, e.r0, e.b0, speed
    Y, Z, ph, ps = q[1], q[2], q[3], q[5]
    Yd, Zd, phd, psd = qd[1], qd[2], qd[3], qd[5]
    sp, cp, ss, cs = m.sin(ph), m.cos(ph), m.sin(ps), m.cos(ps)
    # the contact point R_x(phi) R_z(psi) (0, s b0, -r0) relative to the wheelset's centre
    px = -s * b0 * ss
    py = s * b0 * cs * cp + r0 * sp
    pz = s * b0 * cs * sp - r0 * cp
    yrel = Y - y_r
    delta = q[6] + w - (Z + pz + r0) + s * lam * yrel
    N = e.load + e.k * delta
    if e.c:
        pzd = (s * b0 * cs * cp + r0 * sp) * phd - s * b0 * ss * sp * psd
        N = N + e.c * (qd[6] + wd - Zd - pzd + s * lam * (Yd - yd_r))
    fyn = -e.load * (s * lam + ph)
    xi_x = -s * b0 * psd / v - s * lam * yrel / r0 - kappa_c * s * b0
    xi_y = Yd / v + kappa_c * x_ws - ps
    fx = -e.f11 * xi_x
    fy = -e.f22 * xi_y
    mz = 0.0
    if e.spin:
        spin = psd / v + kappa_c - s * lam / r0
        fy = fy - e.f23 * spin
        mz = e.f23 * xi_y - e.f33 * spin
    fyt = fyn + fy
    q_phi = py * N - pz * fyt
    q_theta = -r0 * fx + px * (sp * fyt - cp * N) + sp * mz
    q_psi = -s * b0 * (cs * fx + ss * (sp * N + cp * fyt)) + cp * mz
    forces = [fx, fyt, N, q_phi, q_theta, q_psi, -N]
    forces = [f if free[i] else 0.0 for i, f in enumerate(forces[:6])] + [forces[6]]
    return forces, N, fyt


def normal_force(e: WheelsetContact, s: float, q, qd, w, wd, y_r, yd_r, m=math):
    """The normal force of one wheel as its connector applies it; generalized forces too.

    The connector joins the rail point (0, s b0) of the track unit to the wheel's point
    (0, s b0, 0) on the axle: its displacement d (wheel point less rail point, less the
    static offset) gives N = load - k (d_z - w) + k s lam (d_y - y_r) (+ damping on the
    rates), acting up on the wheel point and down on the rail.

    Parameters
    ----------
    e : WheelsetContact
        The contact element.
    s : float
        +1 the left wheel, -1 the right one.
    q, qd : sequences of 7
        Coordinates and velocities (displacements from the reference).
    w, wd, y_r, yd_r
        The inputs: rail height [m] and rate [m/s], the track's lateral position [m] and
        rate [m/s].
    m : module
        The math of the expression: ``math``/``numpy`` or Exudyn's symbolic module.

    Returns
    -------
    (forces, N): the 7 generalized forces on [X, Y, Z, phi, theta, psi, z_rail] and N [N].
    """
    lam, b0 = e.lam, e.b0
    Y, Z, ph, ps = q[1], q[2], q[3], q[5]
    sp, cp, ss, cs = m.sin(ph), m.cos(ph), m.sin(ps), m.cos(ps)
    # the axle point R_x(phi) R_z(psi) (0, s b0, 0) relative to the wheelset's centre
    ax, ay, az = -s * b0 * ss, s * b0 * cs * cp, s * b0 * cs * sp
    dz = Z + az - q[6]
    dy = Y + ay - s * b0
    N = e.load - e.k * (dz - w) + e.k * s * lam * (dy - y_r)
    if e.c:
        Yd, Zd, phd, psd = qd[1], qd[2], qd[3], qd[5]
        azd = s * b0 * (cs * cp * phd - ss * sp * psd)
        ayd = -s * b0 * (cs * sp * phd + ss * cp * psd)
        N = N - e.c * (Zd + azd - qd[6] - wd) + e.c * s * lam * (Yd + ayd - yd_r)
    # the moment (a_y N, -a_x N, 0) in the Tait-Bryan rows (see wheel_forces)
    return [0.0 * N, 0.0 * N, N, ay * N, -cp * ax * N, sp * ax * N, -N], N


def _complex_step(f, z0: np.ndarray, h: float = 1e-30) -> np.ndarray:
    """The Jacobian of ``f`` (a vector function of a real vector) at ``z0``, to round-off."""
    cols = []
    for i in range(len(z0)):
        z = z0.astype(complex)
        z[i] += 1j * h
        cols.append(np.imag(np.asarray(f(z), dtype=complex)) / h)
    return np.stack(cols, 1)


def rest_linearization(e: WheelsetContact, s: float, speed: float, x_ws: float):
    """The linearization of ``wheel_forces`` less ``normal_force`` about the reference.

    Parameters
    ----------
    e : WheelsetContact
        The contact element.
    s : float
        +1 the left wheel, -1 the right one.
    speed : float
        Running speed v [m/s].
    x_ws : float
        The wheelset's position along the car [m].

    Returns
    -------
    (F0, Jq, Jv, Ju): the forces at the reference (7), and their derivatives with
    respect to the coordinates (7 x 7), the velocities (7 x 7) and the inputs
    (7 x 5, ``INPUTS``).
    """
    def rest(z):
        q, qd, u = z[:N_COORDS], z[N_COORDS:2 * N_COORDS], z[2 * N_COORDS:]
        f, _, _ = wheel_forces(e, s, speed, x_ws, q, qd, u[0], u[1], u[2], u[3], u[4], m=np)
        g, _ = normal_force(e, s, q, qd, u[0], u[1], u[2], u[3], m=np)
        return [a - b for a, b in zip(f, g)]
    z0 = np.zeros(2 * N_COORDS + len(INPUTS))
    J = _complex_step(rest, z0)
    F0 = np.real(np.asarray(rest(z0.astype(complex)), dtype=complex))
    return F0, J[:, :N_COORDS], J[:, N_COORDS:2 * N_COORDS], J[:, 2 * N_COORDS:]


def _normal_law(ctx: BuildContext, e: WheelsetContact, s: float, var: str, rate_var, yr_var: str,
                ydr_var: str):
    """The connector's spring law (symbolic or Python): its force f (marker 0 -> 1) is -N."""
    sl = s * e.lam
    if ctx.symbolic:
        def uf(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
            V = ESYM.variables.Get
            fz = stiffness[2] * (displacement[2] - V(var) - sl * (displacement[1] - V(yr_var)))
            if rate_var is not None:
                fz = fz + damping[2] * (velocity[2] - V(rate_var)
                                        - sl * (velocity[1] - V(ydr_var)))
            return [0, 0, fz]
        func = CreateSymbolicUserFunction(ctx.mbs, uf, "springForceUserFunction",
                                          itemTypeName="ObjectConnectorCartesianSpringDamper")
        ctx.b.keep_alive.append(func)
        return func

    def uf_py(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        V = mbs.variables
        fz = stiffness[2] * (displacement[2] - V[var] - sl * (displacement[1] - V[yr_var]))
        if rate_var is not None:
            fz += damping[2] * (velocity[2] - V[rate_var] - sl * (velocity[1] - V[ydr_var]))
        return [0.0, 0.0, fz]
    return uf_py


def build(ctx: BuildContext, e: WheelsetContact) -> None:
    mbs = ctx.mbs
    speed = ctx.params.run.speed
    body = ctx.veh.body(e.wheelset)
    x_ws = body.position[0]
    if ctx.model.kappa_c_var is None:
        ctx.model.kappa_c_var = ctx.prefix + "kappa_c"
        ESYM.variables.Add(ctx.model.kappa_c_var, 0.0)
        mbs.variables[ctx.model.kappa_c_var] = 0.0
    kc_var = ctx.model.kappa_c_var
    free = np.array([c in body.free for c in COORDS])
    i = int(e.name.split("_")[1])
    yr_var, ydr_var = ctx.prefix + f"yr{i}", ctx.prefix + f"dyr{i}"
    for var in (yr_var, ydr_var):
        ESYM.variables.Add(var, 0.0)
        mbs.variables[var] = 0.0
    ctx.model.lateral_vars.append((yr_var, ydr_var))
    node = ctx.nodes[e.wheelset]
    K, D, F0, G = (np.zeros((6, 6)), np.zeros((6, 6)), np.zeros(6), np.zeros((6, len(INPUTS))))
    for s, inp in zip((1.0, -1.0), e.inputs):
        var, rate_var = ctx.rail_height_vars(f"{i}{'l' if s > 0 else 'r'}", e.c > 0)
        rail_node = ctx.rail_nodes[(e.track, s)]
        rail, z_rail = ctx.rails[(e.track, s)]
        wheel = ctx.b.point(ctx.objects[e.wheelset], [0.0, s * e.b0, 0.0])
        uf = _normal_law(ctx, e, s, var, rate_var, yr_var, ydr_var)
        ctx.b.vertical_spring(rail, wheel, e.k, e.c, e.load, body.position[2] - z_rail,
                              user_function=uf)
        f0, jq, jv, ju = rest_linearization(e, s, speed, x_ws)
        # the rest acts on the wheelset only: its rail row and column are the normal
        # force's, which the connector carries
        K -= jq[:6, :6]
        D -= jv[:6, :6]
        F0 += f0[:6]
        G += ju[:6]
        ctx.model.wheels.append((e, s, node, rail_node, var, rate_var, yr_var, ydr_var, x_ws))
    # forces on held coordinates are their constraints' business
    K[~free], D[~free], F0[~free], G[~free] = 0.0, 0.0, 0.0, 0.0
    pos = ctx.net.node(node, 6)
    ctx.net.blocks.append((list(range(pos, pos + 6)), np.zeros((6, 6)), K, D, F0))
    # the input part: G [w, w', y_r, y_r', kappa_c]; the rail heights act through the
    # connectors only (their columns of G are zero to round-off)
    names = (None, None, yr_var, ydr_var if e.c else None, kc_var)
    rows = [[(G[r, j], names[j]) for j in range(len(INPUTS))
             if names[j] is not None and G[r, j] != 0.0] for r in range(6)]
    if not any(rows):
        return
    if ctx.symbolic:
        def force(mbs, t, itemNumber, q, q_t):
            V = ESYM.variables.Get
            out = []
            for r in rows:
                f = 0.0
                for g, nm in r:
                    f = g * V(nm) if isinstance(f, float) else f + g * V(nm)
                out.append(f)
            return out
        func = symbolic_generic_force(ctx.b, force, 6)
    else:
        def func(mbs_, t, itemNumber, q, q_t):
            V = mbs_.variables
            return [float(sum(g * V[nm] for g, nm in r)) for r in rows]
    mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node], massMatrix=sparse_matrix(np.zeros((6, 6))),
                                    forceUserFunction=func))

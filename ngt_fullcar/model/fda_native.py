"""The FDA as a native Exudyn element.

Per FDA (docs/study.md section 2):

* the plunger is a 1-D mass (m_pi) moving along global z;
* the fluid mass matrix M_f on [z_c, z_pi] goes into the system mass matrix, so the
  large fluid inertance is implicit: on the full car's linear network as T^T M_f T on
  the car body's own coordinates (z_c = its linearized point height); standalone (the
  quarter car, the element tests) through a massless point node that follows the
  car-body point exactly (spherical joint on a body-fixed marker) and an
  ``ObjectGenericODE2`` on [follower z, z_pi];
* the plunger spring k_pi joins the plunger to the bogie-frame point;
* the pressure-loss damper C_q v|v| acts between the car-body point and the
  plunger, as a Cartesian spring-damper with a user force function (symbolic:
  evaluated in C++; or Python, for debugging).

The initial state is the static one: plunger at rest, spring relaxed (gravity on
fluid and plunger neglected, as in the study).

Variants (docs/model/fda_variants.md): the orifice FDA only changes C_q and M_f. The
controlled cross-section (variant "active" with a controller) runs its controller in
the pre-step (``NativeController``, the law of
``ngt_fullcar.fda.controller_step``, sampled once per step): it writes
M_f(alpha) into the ``ObjectGenericODE2`` (the solver then recomputes mass matrices
every step) and C_q(alpha) and alpha' rho A l into symbolic variables that the damper
reads: f = C_q(alpha) v|v| + alpha' rho A l v, the relative part of -(dM_f/dt) z'.
The absolute part alpha' rho A l v_c / alpha^2 on the car body is left out: it is
below m_F |alpha'/alpha| |v_c|, under 0.05 N for the cases here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import NodePoint, ObjectGenericODE2, ObjectJointSpherical

import exudyn as exu

from ..fda import ControllerState, FDAParams, actuator_power, controller_step
from ._exu import ESYM, OVT, Builder, sparse_matrix, unique_prefix

#: relative change of alpha since the last Jacobian update above which the controller
#: asks for a new one. The modified-Newton Jacobian holds M_f(alpha) of its update; with
#: one Newton iteration per step (tolerance 1e-2) a stale M_f leaves an error in the
#: plunger acceleration about proportional to the change. Measured (case 5, skyhook,
#: 20 s): no update drifts the rms floor acceleration by 0.6-1.1 % from the converged
#: solution (Newton tolerance 1e-8) and made native part from the FMU by 1.1 %; 0.1
#: leaves 0.05 %, 0.05 leaves 0.03 % at 1.36x the wall time of no update
JACOBIAN_ALPHA_CHANGE = 0.05


@dataclass
class NativeFDA:
    """Indices of one native FDA in the Exudyn system."""

    follower_node: int              # -1 on a linear network (no follower node)
    plunger_node: int
    plunger_marker: int
    damper: int
    spring: int
    inertia: int
    #: symbolic variables of the controlled cross-section (C_q, alpha' rho A l), or None
    cq_var: str | None = None
    rate_var: str | None = None
    #: the car point's height as (node, coordinate, coefficient) triples
    car_terms: tuple = ()
    #: a controlled FDA: T of its inertia object (its mass matrix is T^T M_f T)
    inertia_T: np.ndarray | None = None


def is_controlled(fda: FDAParams) -> bool:
    """True for the active variant with a controller that moves alpha."""
    return fda.variant == "active" and fda.controller != "passive"


def damping_user_function(fda: FDAParams, symbolic: bool, builder: Builder, item_type: str,
                          cq_var: str | None = None, rate_var: str | None = None, axis: int = 2):
    """User force of the quadratic damper, f_z = C_q v |v| (or its atan smoothing).

    With marker 0 on the car body and marker 1 on the plunger, ``velocity`` is
    v_plunger - v_car = v_rel, and +f acts on the car body, -f on the plunger.
    With ``cq_var``/``rate_var`` (the controlled cross-section) C_q is read from a
    variable and f gains the term alpha' rho A l v (variable ``rate_var``).

    Parameters
    ----------
    fda : FDAParams
        The FDA (``C_q``, ``atf`` and ``sign_mode`` are used).
    symbolic : bool
        Symbolic (C++) user function, else a Python callback reading ``mbs.variables``.
    builder : Builder
        The model being built (a symbolic function is kept alive in ``keep_alive``).
    item_type : str
        The Exudyn item type of the connector, e.g. "ObjectConnectorCartesianSpringDamper".
    cq_var : str, optional
        The variable holding C_q (None: the constant ``fda.C_q``).
    rate_var : str, optional
        The variable holding alpha' rho A l (used with ``cq_var``).
    axis : int
        The element's axis (0, 1, 2: global x, y, z).
    """
    c_q, atf, exact = fda.C_q, fda.atf, fda.sign_mode == "exact"
    controlled = cq_var is not None

    if symbolic:
        def uf(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
            v = velocity[axis]
            cq = ESYM.variables.Get(cq_var) if controlled else c_q
            if exact:
                fz = cq * v * ESYM.abs(v)
            else:
                fz = cq * v * v * (2.0 / np.pi) * ESYM.atan(atf * v)
            if controlled:
                fz = fz + ESYM.variables.Get(rate_var) * v
            out = [0, 0, 0]
            out[axis] = fz
            return out
        func = CreateSymbolicUserFunction(builder.mbs, uf, "springForceUserFunction",
                                          itemTypeName=item_type)
        builder.keep_alive.append(func)
        return func

    def uf_py(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        v = velocity[axis]
        cq = mbs.variables[cq_var] if controlled else c_q
        if exact:
            fz = cq * v * abs(v)
        else:
            fz = cq * v * v * (2.0 / np.pi) * np.arctan(atf * v)
        if controlled:
            fz += mbs.variables[rate_var] * v
        out = [0.0, 0.0, 0.0]
        out[axis] = fz
        return out
    return uf_py


def add_native_fda(b: Builder, car_body: int, car_local, car_global, bogie_body: int,
                   bogie_local, bogie_global, fda: FDAParams, symbolic: bool = True,
                   name: str = "fda", sensors=True, car_marker: int | None = None,
                   bogie_marker: int | None = None, network=None,
                   car_row: dict | None = None, axis: int = 2) -> NativeFDA:
    """Add one FDA between a car-body point and a bogie-frame (or wheel) point.

    Parameters
    ----------
    b : Builder
    car_body, bogie_body : int
        Exudyn body indices.
    car_local, bogie_local : sequence of 3 floats
        Attachment points in body coordinates [m].
    car_global, bogie_global : sequence of 3 floats
        The same points in the initial configuration, global [m]; the follower
        node must start exactly there (generalized-alpha does not project an
        initial constraint violation). For a body that starts rotated or moving,
        pass the exactly rotated point and set the follower's initial velocity.
    fda : FDAParams
    symbolic : bool
        Symbolic (C++) user function for the damper, else a Python callback.
    name : str
        Prefix of the sensors ``<name>_damper_disp`` (z_pi - z_c), ``<name>_damper_force``
        and ``<name>_spring_force``.
    sensors : bool or tuple of str
        True: all three; or the ones named ("damper_disp", "damper_force", "spring_force").
    car_marker, bogie_marker : int, optional
        Existing position markers at the two points (else new ones are made).
    network : ngt_fullcar.model.fullcar.LinearNetwork, optional
        With ``car_row`` (the car point's height row on it): the fluid inertia goes on the
        car body's own coordinates, M_f mapped by the linearized point kinematics
        (T^T M_f T, T = [car row; plunger]), instead of a follower node held on the car by
        a spherical joint (three coordinates and three constraints fewer per FDA). Passive
        FDAs put T^T M_f T into the network; a controlled one keeps it in its own
        ``ObjectGenericODE2``, whose mass matrix the controller rewrites. The plunger
        spring and the damper stay connectors with exact point kinematics.
    car_row : dict, optional
        The car point's height row on ``network`` (network position -> coefficient).
    axis : {0, 1, 2}
        The element's axis, global x, y or z (2: the secondary suspension's FDA; 0: a yaw
        FDA); ``car_row`` is then the car point's displacement row along it.
    """
    mbs = b.mbs
    car_m = car_marker if car_marker is not None else b.point(car_body, car_local)
    plunger_obj, plunger_node = b.vertical_mass(fda.m_pi, car_global, gravity=False, axis=axis)
    plunger_m = b.point(plunger_obj, [0, 0, 0])
    bogie_m = bogie_marker if bogie_marker is not None else b.point(bogie_body, bogie_local)
    mf = fda.M_f
    car_terms, inertia_T = (), None
    # the plunger spring keeps the exact kinematics of the bogie point, as the FMU path
    # does: on the linear network it would follow the linearized point, which in the
    # 0.12 rad cant of Test Track 3 is y (phi - sin phi) = 0.29 mm off, and the plunger
    # stroke would part from the FMU's by that offset (measured: 2 % nrms against 0.5 %)
    dz_spring = car_global[axis] - bogie_global[axis]
    spring = b.vertical_spring(bogie_m, plunger_m, fda.k_pi, 0.0, 0.0, dz_spring, axis=axis)
    if network is None:
        if axis != 2:
            raise ValueError("an FDA along x or y needs the linear network (car_row)")
        follower = mbs.AddNode(NodePoint(referenceCoordinates=list(car_global)))
        mbs.AddObject(ObjectJointSpherical(markerNumbers=[car_m, b.node_point(follower)]))
        mass = np.zeros((4, 4))
        mass[2, 2], mass[2, 3], mass[3, 2], mass[3, 3] = mf[0, 0], mf[0, 1], mf[1, 0], mf[1, 1]
        # sparse: a dense 4x4 mass matrix makes Exudyn allocate on every residual (see sparse_matrix)
        inertia = mbs.AddObject(ObjectGenericODE2(nodeNumbers=[follower, plunger_node],
                                                  massMatrix=sparse_matrix(mass)))
        car_terms = ((follower, 2, 1.0),)
        if is_controlled(fda):          # [z_c, z_pi] are the follower's z and the plunger
            inertia_T = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    else:
        follower = -1
        plunger_row = {network.node(plunger_node, 1): 1.0}
        car_terms = network.terms(car_row)
        if is_controlled(fda):
            inertia = network.mass_object(mbs, [car_row, plunger_row], mf)
            inertia_T = network.local_T[-1]
        else:
            network.mass_element([car_row, plunger_row], mf)
            inertia = -1

    cq_var = rate_var = None
    if is_controlled(fda):
        pre = unique_prefix(name)
        cq_var, rate_var = pre + "cq", pre + "rate"
        for var, val in ((cq_var, fda.C_q), (rate_var, 0.0)):
            ESYM.variables.Add(var, val)
            mbs.variables[var] = val
    uf = damping_user_function(fda, symbolic, b, "ObjectConnectorCartesianSpringDamper",
                               cq_var, rate_var, axis)
    damper = b.vertical_spring(car_m, plunger_m, 0.0, 0.0, 0.0, 0.0, user_function=uf, axis=axis)

    wanted = ("damper_disp", "damper_force", "spring_force") if sensors is True else (sensors or ())
    if "damper_disp" in wanted:
        b.sensor_object(f"{name}_damper_disp", damper, OVT.Displacement)
    if "damper_force" in wanted:
        b.sensor_object(f"{name}_damper_force", damper, OVT.Force)
    if "spring_force" in wanted:
        b.sensor_object(f"{name}_spring_force", spring, OVT.Force)
    return NativeFDA(follower, plunger_node, plunger_m, damper, spring, inertia, cq_var, rate_var,
                     car_terms, inertia_T)


class NativeController:
    """The controlled cross-section of native FDAs: controller and actuator in the pre-step.

    Once per step, from the state at its start: ``ngt_fullcar.fda.controller_step``
    gives alpha' over the step and alpha at its end; M_f(alpha(t + h)) goes into each
    FDA's ``ObjectGenericODE2`` and C_q(alpha(t + h)), alpha' rho A l into the damper's
    variables. Records alpha and the actuator power per step.

    Parameters
    ----------
    mbs : MainSystem
    fdas : list of NativeFDA (made by ``add_native_fda`` with a controlled ``fda``)
    fda : FDAParams
    step : float
        The Exudyn step = control period [s].
    n_steps : int
        Steps of the run (preallocates the record).
    symbolic : bool
        Whether the dampers are symbolic (else ``mbs.variables`` are written).
    """

    def __init__(self, mbs, fdas, fda: FDAParams, step: float, n_steps: int, symbolic: bool = True):
        self.mbs, self.fdas, self.fda, self.h = mbs, list(fdas), fda, float(step)
        self.symbolic = symbolic
        self.state = ControllerState.start(fda, len(self.fdas))
        self._rec = np.zeros((n_steps + 2, len(self.fdas), 2))
        self._rec_t = np.zeros(n_steps + 2)
        self._k = 0
        self._cq_set = [ESYM.variables.Get(f.cq_var).SetValue for f in self.fdas]
        self._rate_set = [ESYM.variables.Get(f.rate_var).SetValue for f in self.fdas]
        # T^T M_f(alpha) T keeps the sparsity of |T|^T 1 |T|: fixed triplets (building a
        # sparse matrix per step and FDA took ~0.1 ms, twice the step)
        self._net_trip = []
        for f in self.fdas:
            a = np.abs(f.inertia_T)
            rows, cols = np.nonzero(a.T @ np.ones((len(a), len(a))) @ a)
            t = np.zeros((len(rows), 3))
            t[:, 0], t[:, 1] = rows, cols
            self._net_trip.append((t, rows, cols, f.inertia_T.shape[1]))
        self._alpha_set = self.state.alpha.copy()   # alpha whose M_f the solver has
        self._alpha_jac = self.state.alpha.copy()   # alpha of the last Jacobian update

    def initialize(self) -> None:
        """After ``mbs.Assemble()``: the ODE2 indices of the car-side and plunger coordinates."""
        mbs = self.mbs
        self._ip = np.array([mbs.GetNodeODE2Index(f.plunger_node) for f in self.fdas])
        # the car point's height: the follower's z, or its row on the linear network
        self._car = np.zeros((len(self.fdas), mbs.systemData.ODE2Size()))
        for r, f in enumerate(self.fdas):
            for node, coord, a in f.car_terms:
                self._car[r, mbs.GetNodeODE2Index(node) + coord] += a

    def step(self, t_next: float) -> None:
        """Pre-step hook: the controller for the step ending at ``t_next``."""
        sd = self.mbs.systemData
        q, qd = np.asarray(sd.GetODE2Coordinates()), np.asarray(sd.GetODE2Coordinates_t())
        z_c, v_c, z_pi, v_pi = self._car @ q, self._car @ qd, q[self._ip], qd[self._ip]
        fda = self.fda
        a0, ad, _ = controller_step(fda, self.state, v_c, v_pi - v_c, z_pi - z_c, self.h)
        a1 = self.state.alpha
        M = fda.M_f_of(a1)
        cq = fda.C_q_of(a1)
        r = fda.rho_A_l
        if np.any(np.abs(a1 / self._alpha_jac - 1.0) > JACOBIAN_ALPHA_CHANGE):
            self.mbs.solverSignalJacobianUpdate = True
            self._alpha_jac = a1.copy()
        for i, f in enumerate(self.fdas):
            if a1[i] != self._alpha_set[i]:   # at a limit alpha rests: nothing to write
                t, rows, cols, n = self._net_trip[i]
                t[:, 2] = (f.inertia_T.T @ M[i] @ f.inertia_T)[rows, cols]
                mc = exu.MatrixContainer()
                mc.SetWithSparseMatrix(t, numberOfRows=n, numberOfColumns=n,
                                       useDenseMatrix=False)
                self.mbs.SetObjectParameter(f.inertia, "massMatrix", mc)
                self._alpha_set[i] = a1[i]
            self._cq_set[i](float(cq[i]))
            self._rate_set[i](float(ad[i] * r))
            if not self.symbolic:
                self.mbs.variables[f.cq_var] = float(cq[i])
                self.mbs.variables[f.rate_var] = float(ad[i] * r)
        k = self._k
        if k >= len(self._rec_t):
            self._rec = np.concatenate([self._rec, np.zeros_like(self._rec)])
            self._rec_t = np.concatenate([self._rec_t, np.zeros_like(self._rec_t)])
        self._rec[k, :, 0] = a0
        self._rec[k, :, 1] = actuator_power(fda, a0, ad, v_c, v_pi)
        self._rec_t[k] = t_next - self.h
        self._k = k + 1

    def series(self, t_out) -> dict:
        """``fda_alpha`` [-] and ``fda_actuator_power`` [W] (n, 4) at the output times."""
        t = self._rec_t[:self._k]
        y = self._rec[:self._k]
        if not len(t):
            n = len(np.asarray(t_out))
            return {"fda_alpha": np.full((n, len(self.fdas)), self.fda.alpha),
                    "fda_actuator_power": np.zeros((n, len(self.fdas)))}
        idx = np.clip(np.searchsorted(t, np.asarray(t_out) - 1e-12), 0, len(t) - 1)
        return {"fda_alpha": y[idx, :, 0], "fda_actuator_power": y[idx, :, 1]}

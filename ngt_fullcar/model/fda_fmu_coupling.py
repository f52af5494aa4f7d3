"""Coupling of four FDA FMU instances to the Exudyn full car (co-simulation).

Scheme (explicit, one communication step per Exudyn step h)
-----------------------------------------------------------
At the start of the step [t_n, t_n+1] the pre-step function reads the converged
state at t_n (coordinates, velocities, accelerations of the car body and the
bogie frames) and computes, with the exact rigid-body kinematics of the Tait-Bryan
nodes, the position, velocity and acceleration of each car-body attachment point
and the position and velocity of each bogie-frame point. These are the FMU inputs
at t_n; inside doStep the FMU integrates the plunger over [t_n, t_n+1] with the car
acceleration and the bogie velocity extrapolated linearly, with the input rates
we pass (the car-point jerk as a backward difference of its accelerations, the
bogie-point acceleration from the kinematics), and positions and velocities
integrated consistently (``fda_fmu/FDA/readme.md``). Without the rates the
plunger error at a 1 ms step is 0.2-0.8 %; with them about 1e-5. Its outputs at t_n+1, the forces on
the car body and on the bogie frame, are applied during the Exudyn step to t_n+1
as vertical point loads at the same physical points as the native element
(symbolic load functions reading Exudyn variables, in C++).

Coupling error: the FMU sees the car-body motion of t_n extrapolated over one step,
so the car-side force lags by O(h) in its dependence on the car's acceleration.
That dependence is small: eliminating the plunger, the car-side force depends on
a_c only through the effective added mass of a few kg (``FDAParams.car_added_mass``,
1.7-6 kg for the Table 5.1 cases) on 12 t per point, which also keeps the explicit
scheme stable. The plunger itself, with its large fluid inertance, is integrated
inside the FMU with RK4 substeps. The measured FMU-versus-native differences are in
``results/fmu_vs_native.md``.

Positions given to the FMU are displacements from the initial (static) state, so
the plunger starts at rest with its spring relaxed, as the native element does.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import LoadCoordinate, LoadForceVector, MarkerNodeCoordinate

from ..fda import FDAParams
from ._exu import ESYM, unique_prefix
from .fda_fmu import BankPoint, FDAFmuBank, _point_motion_3d


def body_kinematics(q, qd, qdd):
    """Terms of a Tait-Bryan body (yaw held) that map a local (px, py, 0) to its z motion.

    Returns (z, zd, zdd, f, fd, fdd, g, gd, gdd) with z_p = z - px f + py g, where
    f = cos(phi) sin(theta), g = sin(phi) and (z, phi, theta) = q[2:5].

    Parameters
    ----------
    q, qd, qdd : sequence of 6 float
        The node's displacement coordinates (x, y, z, roll, pitch, yaw) [m, rad], their
        velocities and accelerations.
    """
    z, ph, th = q[2], q[3], q[4]
    zd, phd, thd = qd[2], qd[3], qd[4]
    zdd, phdd, thdd = qdd[2], qdd[3], qdd[4]
    cp, sp, ct, st = math.cos(ph), math.sin(ph), math.cos(th), math.sin(th)
    f = cp * st
    fd = -sp * st * phd + cp * ct * thd
    fdd = (-cp * st * (phd * phd + thd * thd) - 2 * sp * ct * phd * thd
           - sp * st * phdd + cp * ct * thdd)
    return z, zd, zdd, f, fd, fdd, sp, cp * phd, -sp * phd * phd + cp * phdd


def point_kinematics(q, qd, qdd, px: float, py: float):
    """Vertical position, velocity, acceleration of a body point at local (px, py, 0).

    The body is a Tait-Bryan xyz node with yaw held at zero: z_p = z - px cos(phi)
    sin(theta) + py sin(phi), with (z, phi, theta) = q[2:5] (displacements).

    Parameters
    ----------
    q, qd, qdd : sequence of 6 float
        The node's displacement coordinates [m, rad], their velocities and accelerations.
    px, py : float
        The point's local x and y [m].
    """
    z, zd, zdd, f, fd, fdd, g, gd, gdd = body_kinematics(q, qd, qdd)
    return (z - px * f + py * g, zd - px * fd + py * gd, zdd - px * fdd + py * gdd)


def point_motion(coords: np.ndarray, px: float, py: float, pz=None) -> np.ndarray:
    """Vertical displacement of a body point at local (px, py, pz) over time.

    Exact, as ``point_kinematics``.

    Parameters
    ----------
    coords : (n, 6) array
        The displacement coordinates (x, y, z, roll, pitch, yaw) [m, rad] of a
        Tait-Bryan node with yaw held at zero.
    px, py : float
        The point's local x and y [m].
    pz : (n,) array, optional
        The point's local height over time [m] (the elastic deflection of a flexible
        car body, which moves with the reference frame).
    """
    ph, th = coords[:, 3], coords[:, 4]
    z = coords[:, 2] - px * np.cos(ph) * np.sin(th) + py * np.sin(ph)
    if pz is not None:
        z = z + pz * np.cos(ph) * np.cos(th)
    return z


def _load_function(var: str):
    def uf(mbs, t, loadVector):
        return [0, 0, ESYM.variables.Get(var)]
    return uf


def add_fmu_loads(builder, marker_pairs) -> list[tuple[str, str]]:
    """Vertical point loads at the car-body and bogie-side attachment points.

    ``marker_pairs`` lists (car marker, bogie marker) per FDA. Each load reads its
    value from an Exudyn symbolic variable, which the coupling sets once per step.
    Returns the variable names (car, bogie) per FDA.
    """
    prefix = unique_prefix("fmu")
    names = []
    for k, markers in enumerate(marker_pairs):
        pair = []
        for side, marker in zip(("car", "bogie"), markers):
            var = f"{prefix}{side}{k}"
            ESYM.variables.Add(var, 0.0)
            func = CreateSymbolicUserFunction(builder.mbs, _load_function(var),
                                              "loadVectorUserFunction", itemTypeName="LoadForceVector")
            builder.keep_alive.append(func)
            builder.mbs.AddLoad(LoadForceVector(markerNumber=marker, loadVector=[0, 0, 0],
                                                loadVectorUserFunction=func))
            pair.append(var)
        names.append(tuple(pair))
    return names


def _coordinate_load_function(terms):
    def uf(mbs, t, load):
        q = 0.0
        for var, a in terms:
            q = q + a * ESYM.variables.Get(var)
        return q
    return uf


def add_fmu_coordinate_loads(builder, rows) -> list[tuple[str, str]]:
    """The FDA forces as generalized forces on the coordinates they act on.

    ``rows`` lists per FDA the (car point, bogie point) height rows as (node, coordinate,
    coefficient) triples (the linearized point kinematics of the springs of the linear
    network): a vertical force f at a point with row t is the generalized force f t.
    One ``LoadCoordinate`` per coordinate reached (nine for the rigid car: z, roll and
    pitch of three bodies) sums, in its symbolic function, coefficient times force over
    the FDAs that reach it; the coupling writes the eight forces as for point loads
    (``add_fmu_loads``). Measured: a third of the cost of the eight vector point
    loads, whose symbolic functions build a 3-vector on every call.

    Returns the variable names (car, bogie) per FDA.
    """
    prefix = unique_prefix("fmuq")
    names = [(f"{prefix}car{k}", f"{prefix}bogie{k}") for k in range(len(rows))]
    terms: dict = {}
    for pair, vars_ in zip(rows, names):
        for row, var in zip(pair, vars_):
            for node, coord, a in row:
                terms.setdefault((node, coord), []).append((var, float(a)))
    for pair in names:
        for var in pair:
            ESYM.variables.Add(var, 0.0)
    mbs = builder.mbs
    for (node, coord), tm in terms.items():
        func = CreateSymbolicUserFunction(mbs, _coordinate_load_function(tm), "loadUserFunction",
                                          itemTypeName="LoadCoordinate")
        builder.keep_alive.append(func)
        m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=coord))
        mbs.AddLoad(LoadCoordinate(markerNumber=m, load=0.0, loadUserFunction=func))
    return names


def elastic_kinematics(q, qd, qdd, i: int, m: int, row, body):
    """(u h, (u h)', (u h)'') of an elastic deflection u = row . eta on a Tait-Bryan body.

    The deflection is along the body's local z, so its global vertical part is u cos(phi)
    cos(theta) = u h.

    Parameters
    ----------
    q, qd, qdd : sequence of float
        The ODE2 coordinates, velocities and accelerations of the system.
    i : int
        The first ODE2 index of the modal coordinates eta.
    m : int
        The number of modal coordinates.
    row : sequence of float
        The point's local deflection per modal coordinate [m].
    body : tuple
        The body's ((phi, theta), (phi', theta'), (phi'', theta'')) [rad, rad/s, rad/s^2].
    """
    (ph, th), (phd, thd), (phdd, thdd) = body
    u = sum(row[k] * q[i + k] for k in range(m))
    ud = sum(row[k] * qd[i + k] for k in range(m))
    udd = sum(row[k] * qdd[i + k] for k in range(m))
    cp, sp, ct, st = math.cos(ph), math.sin(ph), math.cos(th), math.sin(th)
    h = cp * ct
    hd = -sp * ct * phd - cp * st * thd
    hdd = (-h * (phd * phd + thd * thd) + 2 * sp * st * phd * thd - sp * ct * phdd
           - cp * st * thdd)
    return u * h, ud * h + u * hd, udd * h + 2 * ud * hd + u * hdd


class AttachmentPoint:
    """Where an FDA end sits: a rigid Tait-Bryan node and a local (x, y), or a 1-D node.

    ``modal`` and ``row`` (flexible car body): the node of the modal coordinates and the
    point's local vertical deflection per modal coordinate; the point then moves with
    the elastic shape too (exact FFRF kinematics of a local z deflection). ``z0`` is
    subtracted from its height: the static deflection, so that the FMU sees displacements
    from the static state, as for a rigid point.
    """

    __slots__ = ("node", "px", "py", "rigid", "index", "modal", "row", "modal_index", "z0",
                 "pz", "axis", "full")

    def __init__(self, node: int, px: float | None = None, py: float | None = None,
                 modal: int | None = None, row=None, z0: float = 0.0, pz: float = 0.0,
                 axis: int = 2, full: bool = False):
        self.node, self.px, self.py = node, px, py
        self.rigid = px is not None
        self.index = -1
        if modal is not None and (not self.rigid or row is None):
            raise ValueError("an elastic attachment point needs a rigid node, (px, py) and a row")
        self.modal = modal
        self.row = None if row is None else [float(r) for r in row]
        self.modal_index = -1
        self.z0 = float(z0)
        self.pz, self.axis, self.full = float(pz), int(axis), bool(full)
        if self.full and modal is not None:
            raise ValueError("a point of the car in 3-D has no elastic deflection")

    def read(self, q, qd, qdd, cache: dict | None = None):
        """(z, z', z'') of the point; ``cache`` shares the body terms between points.

        Parameters
        ----------
        q, qd, qdd : sequence of float
            The ODE2 coordinates, velocities and accelerations of the system.
        cache : dict, optional
            ODE2 index -> ``body_kinematics`` terms, filled and reused.
        """
        i = self.index
        if not self.rigid:
            return q[i], qd[i], qdd[i]
        if self.full:
            return _point_motion_3d(self, q, qd, qdd)
        k = cache.get(i) if cache is not None else None
        if k is None:
            k = body_kinematics(q[i:i + 6], qd[i:i + 6], qdd[i:i + 6])
            if cache is not None:
                cache[i] = k
        z, zd, zdd, f, fd, fdd, g, gd, gdd = k
        px, py = self.px, self.py
        out = (z - px * f + py * g, zd - px * fd + py * gd, zdd - px * fdd + py * gdd)
        if self.modal is None:
            return out
        body = ((q[i + 3], q[i + 4]), (qd[i + 3], qd[i + 4]), (qdd[i + 3], qdd[i + 4]))
        e = elastic_kinematics(q, qd, qdd, self.modal_index, len(self.row), self.row, body)
        return out[0] + e[0] - self.z0, out[1] + e[1], out[2] + e[2]


class FmuCoupling:
    """Drives one FMU instance per FDA from the Exudyn pre-step function.

    Per step one call into the compiled bank helper (``model/fmu_bank.c``) computes the
    attachment-point motion, sets the inputs and their rates, steps every instance and
    reads the outputs; Python only reads the state and writes the eight load variables.

    Parameters
    ----------
    mbs : Exudyn MainSystem
    points : list of (AttachmentPoint, AttachmentPoint)
        Car-side and bogie-side point of each FDA.
    var_names : list of (str, str)
        The load variables of ``add_fmu_loads``, in the same order.
    fda : FDAParams or list of FDAParams
        The FDA of every point (one for all, or one per point).
    fmu_path : path or None (ours)
    step : float
        Exudyn step = communication step [s].
    n_steps : int, optional
        Steps of the run (preallocates the output record).
    use_c : bool
        Use the compiled helper (False: the Python loop, the reference).
    """

    def __init__(self, mbs, points, var_names, fda: FDAParams | list, fmu_path: str | Path | None,
                 step: float, n_steps: int | None = None, use_c: bool = True):
        self.mbs = mbs
        self.points = list(points)
        self.h = step
        self.n = len(self.points)
        fdas = list(fda) if isinstance(fda, (list, tuple)) else [fda] * self.n
        fda = fdas[0]
        self.fda = fda
        self.bank = FDAFmuBank(fmu_path, fdas)
        self.fmu_path = self.bank.fmu_path
        self.var_names = var_names
        self.use_c = use_c
        self.compiled = False
        self._rec = np.zeros(((n_steps or 0) + 2, self.n, 5))
        self._rec_t = np.zeros((n_steps or 0) + 2)
        # the controlled cross-section: alpha and actuator power per step
        self.active = fda.variant == "active"
        self._rec_v = np.zeros(((n_steps or 0) + 2, self.n, 2)) if self.active else None
        self._k = 0
        self._setters = [ESYM.variables.Get(v).SetValue for pair in var_names for v in pair]
        self._step = self._pre_step_py

    @classmethod
    def for_full_car(cls, model, fda: FDAParams, fmu_path, step: float,
                     n_steps: int | None = None) -> "FmuCoupling":
        """The four FDAs of a full car built with ``fda_mode="fmu"``.

        Parameters
        ----------
        model : FullCarModel
            The built car (its ``fda_points``, ``nodes``, ``fmu_vars``, ``mbs``).
        fda : FDAParams
            The FDA of the points that do not name their own.
        fmu_path : path or None
            The FDA FMU (None: ours).
        step : float
            Exudyn step = communication step [s].
        n_steps : int, optional
            Steps of the run (preallocates the output record).
        """
        pts = []
        flex = getattr(model, "flex", None)
        for pt in model.fda_points:
            modal = None if flex is None else flex.modal_node
            ax, full = pt.get("axis", 2), pt.get("full", False)
            pts.append((AttachmentPoint(model.nodes["carbody"], pt["car_local"][0], pt["car_local"][1],
                                        modal, pt.get("car_modal_row"),
                                        pt.get("car_static_offset", 0.0), pt["car_local"][2],
                                        ax, full),
                        AttachmentPoint(model.nodes[pt["bogie_body"]], pt["bogie_local"][0],
                                        pt["bogie_local"][1], pz=pt["bogie_local"][2], axis=ax,
                                        full=full)))
        fdas = [pt.get("fda", fda) for pt in model.fda_points]
        return cls(model.mbs, pts, model.fmu_vars, fdas, fmu_path, step, n_steps)

    def _state(self):
        sd = self.mbs.systemData
        return sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t(), sd.GetODE2Coordinates_tt()

    def initialize(self) -> None:
        """Call after ``mbs.Assemble()``: instantiate with the initial state."""
        bp = []
        for pair in self.points:
            for p in pair:
                p.index = self.mbs.GetNodeODE2Index(p.node)
                if p.modal is not None:
                    p.modal_index = self.mbs.GetNodeODE2Index(p.modal)
                bp.append(BankPoint.of(p))
        self.compiled = self.bank.bind_points(bp[0::2], bp[1::2], self.use_c)
        q, qd, qdd = self._state()
        u, _ = self.bank.state_inputs(q, qd, qdd, self.h, True)
        self.bank._first = 1          # the first step has no previous acceleration
        y = self.bank.initialize(0.0, u)
        if self.compiled:
            self._bq, self._bqd, self._bqdd = self.bank.bind_state(len(q), self.h)
            self._step = self._pre_step_c
        self._apply(0.0, y)
        if self.compiled and not self.active:
            self._step = self._generate_step()

    def step_function(self):
        """The function ``f(t_next)`` that steps the FMUs: give it to the pre-step.

        Call after ``initialize``. For a passive FDA with the compiled helper it is a
        function generated for this coupling: the state getters, the bank's C step and
        the load setters bound once, the setters unrolled; it does what
        ``_pre_step_c`` does, bit for bit, in about 4 us less per step (measured;
        a quarter of the coupling's cost on top of the baseline car).
        """
        return self._step

    def _generate_step(self):
        sd = self.mbs.systemData
        bank = self.bank
        env = {"gq": sd.GetODE2Coordinates, "gqd": sd.GetODE2Coordinates_t,
               "gqdd": sd.GetODE2Coordinates_tt, "bq": self._bq, "bqd": self._bqd,
               "bqdd": self._bqdd, "ctx": bank._ctx, "addr": bank._ctx_addr,
               "stepc": bank._step_ctx, "h": self.h, "out": bank._buf_out, "yv": bank._y,
               "rec": self._rec, "rec_t": self._rec_t, "cap": len(self._rec_t), "me": self,
               "bank": bank, "slow": self._pre_step_c}
        env.update({f"s{i}": f for i, f in enumerate(self._setters)})
        body = ["def step(t_next):",
                "    k = me._k",
                "    if k >= cap:",           # the record must grow: the general step does it
                "        return slow(t_next)",
                "    bq[:] = gq()",
                "    bqd[:] = gqd()",
                "    bqdd[:] = gqdd()",
                "    ctx.t = t_next - h",
                "    rc = stepc(addr)",
                "    if rc:",
                "        bank._fail(f'fmi2 step (t={t_next - h!r}, dt={h!r})', rc - 1, ctx.status)",
                "    bank._t = t_next",
                "    y = out[:]"]
        # the variables in the order of var_names: (car, bogie) per FDA = outputs 0 and 1
        body += [f"    s{2 * j + side}(y[{5 * j + side}])" for j in range(self.n) for side in (0, 1)]
        body += ["    rec[k] = yv", "    rec_t[k] = t_next", "    me._k = k + 1"]
        exec("\n".join(body), env)  # noqa: S102 - generated from the fixed template above
        return env["step"]

    def _apply(self, t: float, y: np.ndarray) -> None:
        s = self._setters
        v = y.ravel().tolist()
        for k in range(self.n):
            s[2 * k](v[5 * k])
            s[2 * k + 1](v[5 * k + 1])
        k = self._k
        if k >= len(self._rec_t):   # more steps than announced: grow the record
            self._rec = np.concatenate([self._rec, np.zeros_like(self._rec)])
            self._rec_t = np.concatenate([self._rec_t, np.zeros_like(self._rec_t)])
            if self.active:
                self._rec_v = np.concatenate([self._rec_v, np.zeros_like(self._rec_v)])
        self._rec[k] = y
        self._rec_t[k] = t
        if self.active:
            self._rec_v[k] = self.bank.get_variant_outputs()
        self._k = k + 1

    def pre_step(self, t_next: float) -> None:
        """Step the FMUs from t_next - h to t_next with the state of t_next - h.

        The Exudyn pre-step function holds this bound method from before
        ``initialize``, which chooses the compiled or the Python step.
        """
        self._step(t_next)

    def _pre_step_py(self, t_next: float) -> None:
        q, qd, qdd = self._state()
        self._apply(t_next, self.bank.step_state(q, qd, qdd, t_next - self.h, self.h))

    def _pre_step_c(self, t_next: float) -> None:
        # the same with the compiled helper: the state into its buffers, one C call
        sd = self.mbs.systemData
        self._bq[:] = sd.GetODE2Coordinates()
        self._bqd[:] = sd.GetODE2Coordinates_t()
        self._bqdd[:] = sd.GetODE2Coordinates_tt()
        self.bank.step_bound(t_next - self.h)
        self._apply(t_next, self.bank._y)

    def series(self, t_out: np.ndarray) -> dict:
        """FDA outputs at the output times ``t_out`` (nearest communication point)."""
        t = self._rec_t[:self._k]
        y = self._rec[:self._k]
        idx = np.clip(np.searchsorted(t, np.asarray(t_out) - 1e-12), 0, len(t) - 1)
        y = y[idx]
        out = {"fda_s_rel": y[:, :, 3], "fda_plunger_force": y[:, :, 1],
               "fda_car_force": y[:, :, 0], "fda_dp": y[:, :, 4]}
        if self.active:
            v = self._rec_v[:self._k][idx]
            out["fda_alpha"], out["fda_actuator_power"] = v[:, :, 0], v[:, :, 1]
        return out

    def describe(self) -> dict:
        return {"path": str(self.fmu_path), "instances": self.n,
                "scheme": "explicit, one doStep per Exudyn step, linear input extrapolation",
                "communication_step_s": self.h, "compiled_bank": self.compiled}

    def close(self) -> None:
        self.bank.close()

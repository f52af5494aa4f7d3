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
from exudyn.itemInterface import LoadForceVector

from ..fda import FDAParams
from ._exu import ESYM, unique_prefix


def body_kinematics(q, qd, qdd):
    """Terms of a Tait-Bryan body (yaw held) that map a local (px, py, 0) to its z motion.

    Returns (z, zd, zdd, f, fd, fdd, g, gd, gdd) with z_p = z - px f + py g, where
    f = cos(phi) sin(theta), g = sin(phi) and (z, phi, theta) = q[2:5].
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
    """
    z, zd, zdd, f, fd, fdd, g, gd, gdd = body_kinematics(q, qd, qdd)
    return (z - px * f + py * g, zd - px * fd + py * gd, zdd - px * fdd + py * gdd)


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


class AttachmentPoint:
    """Where an FDA end sits: a rigid Tait-Bryan node and a local (x, y), or a 1-D node."""

    __slots__ = ("node", "px", "py", "rigid", "index")

    def __init__(self, node: int, px: float | None = None, py: float | None = None):
        self.node, self.px, self.py = node, px, py
        self.rigid = px is not None
        self.index = -1

    def read(self, q, qd, qdd, cache: dict | None = None):
        """(z, z', z'') of the point; ``cache`` shares the body terms between points."""
        i = self.index
        if not self.rigid:
            return q[i], qd[i], qdd[i]
        k = cache.get(i) if cache is not None else None
        if k is None:
            k = body_kinematics(q[i:i + 6], qd[i:i + 6], qdd[i:i + 6])
            if cache is not None:
                cache[i] = k
        z, zd, zdd, f, fd, fdd, g, gd, gdd = k
        px, py = self.px, self.py
        return z - px * f + py * g, zd - px * fd + py * gd, zdd - px * fdd + py * gdd


class FmuCoupling:
    """Drives one FMU instance per FDA from the Exudyn pre-step function.

    Parameters
    ----------
    mbs : Exudyn MainSystem
    points : list of (AttachmentPoint, AttachmentPoint)
        Car-side and bogie-side point of each FDA.
    var_names : list of (str, str)
        The load variables of :func:`add_fmu_loads`, in the same order.
    fda : FDAParams
    fmu_path : path or None (ours)
    step : float
        Exudyn step = communication step [s].
    """

    def __init__(self, mbs, points, var_names, fda: FDAParams, fmu_path: str | Path | None,
                 step: float):
        from .fda_fmu import FDAFmuBank
        self.mbs = mbs
        self.points = list(points)
        self.h = step
        self.fda = fda
        self.n = len(self.points)
        self.bank = FDAFmuBank(fmu_path, [fda] * self.n)
        self.fmu_path = self.bank.fmu_path
        self.inputs = np.zeros((self.n, 5))
        self.rates = np.zeros((self.n, 2))     # [d a_c/dt, d v_b/dt]
        self._a_prev = None
        self.var_names = var_names
        self._out_t, self._out = [], []

    @classmethod
    def for_full_car(cls, model, fda: FDAParams, fmu_path, step: float) -> "FmuCoupling":
        """The four FDAs of a full car built with ``fda_mode="fmu"``."""
        pts = []
        for pt in model.fda_points:
            pts.append((AttachmentPoint(model.nodes["carbody"], pt["car_local"][0], pt["car_local"][1]),
                        AttachmentPoint(model.nodes[f"bogie{pt['bogie']}"], pt["bogie_local"][0],
                                        pt["bogie_local"][1])))
        return cls(model.mbs, pts, model.fmu_vars, fda, fmu_path, step)

    def _read_inputs(self) -> np.ndarray:
        sd = self.mbs.systemData
        q, qd, qdd = sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t(), sd.GetODE2Coordinates_tt()
        u = self.inputs
        cache = {}  # the trigonometry once per body, not once per point
        for k, (car, bogie) in enumerate(self.points):
            zc, vc, ac = car.read(q, qd, qdd, cache)
            zb, vb, ab = bogie.read(q, qd, qdd, cache)
            u[k, 0], u[k, 1], u[k, 2], u[k, 3], u[k, 4] = zc, vc, ac, zb, vb
            self.rates[k, 1] = ab
        return u

    def initialize(self) -> None:
        """Call after ``mbs.Assemble()``: instantiate with the initial state."""
        for pair in self.points:
            for p in pair:
                p.index = self.mbs.GetNodeODE2Index(p.node)
        y = self.bank.initialize(0.0, self._read_inputs())
        self._apply(0.0, y)

    def _apply(self, t: float, y: np.ndarray) -> None:
        set_var = ESYM.variables.Set
        for k, (vc, vb) in enumerate(self.var_names):
            set_var(vc, float(y[k, 0]))
            set_var(vb, float(y[k, 1]))
        self._out_t.append(t)
        self._out.append(y.copy())

    def pre_step(self, t_next: float) -> None:
        """Step the FMUs from t_next - h to t_next with the state of t_next - h."""
        t0 = t_next - self.h
        u = self._read_inputs()
        if self._a_prev is not None:
            self.rates[:, 0] = (u[:, 2] - self._a_prev) / self.h
        self._a_prev = u[:, 2].copy()
        y = self.bank.step(t0, self.h, u, self.rates)
        self._apply(t_next, y)

    def series(self, t_out: np.ndarray) -> dict:
        """FDA outputs at the output times ``t_out`` (nearest communication point)."""
        t = np.asarray(self._out_t)
        y = np.asarray(self._out)
        idx = np.clip(np.searchsorted(t, np.asarray(t_out) - 1e-12), 0, len(t) - 1)
        y = y[idx]
        return {"fda_s_rel": y[:, :, 3], "fda_plunger_force": y[:, :, 1],
                "fda_car_force": y[:, :, 0], "fda_dp": y[:, :, 4]}

    def describe(self) -> dict:
        return {"path": str(self.fmu_path), "instances": self.n,
                "scheme": "explicit, one doStep per Exudyn step, linear input extrapolation",
                "communication_step_s": self.h}

    def close(self) -> None:
        self.bank.close()

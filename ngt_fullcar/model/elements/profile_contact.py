"""Exudyn builder of ``ngt_fullcar.vehicle.elements.ProfileContact``: real profiles.

All wheelsets' contacts form one ``ObjectGenericODE2`` over the wheelset nodes and their
rails' height nodes, with one Python force function that calls the compiled law
(``model/contact_bank.c``, ``ContactBank``) once per residual for every wheel: the
contact tables are looked up and the creep law evaluated in C, never a Python call per
wheel. Without a C compiler the Python twin (``ngt_fullcar.profiles.law``) runs
instead, much slower.

The rail inputs come from the run's input feeder: the element's step task copies, once per
step, each wheelset's rail heights (and rates), lateral track position (and rate) and
the curvature at the car-body centre into the bank's input buffer.
"""

from __future__ import annotations

import ctypes
from ctypes import POINTER, c_double, c_int

import numpy as np
from exudyn.itemInterface import ObjectGenericODE2

from ...fmu_build import CONTACT_SOURCE, helper_library
from ...profiles.dynamic import WHEEL_KEYS, WHEELSET_KEYS
from ...profiles.law import CREEP, DIAG, wheelset_forces
from ...vehicle import ProfileContact
from .._exu import ESYM, sparse_matrix
from .base import BuildContext, StepTask

#: coordinates and inputs per wheelset (contact_bank.c: NQ, NU, ND)
NQ, NU, ND = 8, 7, len(DIAG)
#: the wheelset's Tait-Bryan coordinates
COORDS = ("x", "y", "z", "roll", "pitch", "yaw")


class _Tables(ctypes.Structure):
    _fields_ = [("n", c_int), ("y0", c_double), ("dy", c_double),
                ("wheel", POINTER(c_double)), ("wheelset", POINTER(c_double))]


class _Wheelset(ctypes.Structure):
    _fields_ = [("r0", c_double), ("b0", c_double), ("k", c_double), ("c", c_double),
                ("load", c_double), ("mu", c_double), ("G", c_double), ("speed", c_double),
                ("x", c_double), ("creep", c_int), ("spin", c_int), ("free", c_int * 6)]


_LIB = {}


def _library():
    """The compiled law, or None without a C compiler."""
    if "lib" not in _LIB:
        path = helper_library(CONTACT_SOURCE, "libngtcontact")
        lib = None
        if path is not None:
            lib = ctypes.CDLL(str(path))
            dp = POINTER(c_double)
            lib.ngt_contact_forces.argtypes = [POINTER(_Tables), c_int, POINTER(_Wheelset), dp, dp,
                                               dp, dp, dp]
            lib.ngt_contact_series.argtypes = [POINTER(_Tables), POINTER(_Wheelset), c_int, dp, dp,
                                               dp, dp, dp]
        _LIB["lib"] = lib
    return _LIB["lib"]


def _params(e: ProfileContact, speed: float, x: float, free) -> dict:
    return {"r0": e.r0, "b0": e.b0, "k": e.k, "c": e.c, "load": e.load, "mu": e.mu, "G": e.G,
            "nu": e.nu, "speed": speed, "x": x, "creep": CREEP[e.creep], "spin": int(e.spin),
            "free": tuple(bool(f) for f in free)}


class ContactBank:
    """The law of m wheelsets on one set of tables, compiled (or its Python twin).

    Parameters
    ----------
    tables : DynamicTables
    params : list of dict
        Per wheelset (``ngt_fullcar.profiles.law.wheelset_forces``).
    use_c : bool
        Use the compiled law when a C compiler is there.
    """

    def __init__(self, tables, params: list, use_c: bool = True):
        self.tables, self.params, self.m = tables, params, len(params)
        self.lib = _library() if use_c else None
        m = self.m
        self.q = np.zeros(m * NQ)
        self.qd = np.zeros(m * NQ)
        self.u = np.zeros(m * NU)
        self.out = np.zeros(m * NQ)
        self.diag = np.zeros(m * 2 * ND)
        if self.lib is not None:
            W = np.ascontiguousarray(np.stack([tables.wheel[k] for k in WHEEL_KEYS], 2))
            S = np.ascontiguousarray(np.stack([tables.wheelset[k] for k in WHEELSET_KEYS], 1))
            self._keep = (W, S)
            self._t = _Tables(tables.n, tables.y0, tables.dy, W.ctypes.data_as(POINTER(c_double)),
                              S.ctypes.data_as(POINTER(c_double)))
            self._p = (_Wheelset * m)()
            for i, p in enumerate(params):
                w = self._p[i]
                for k in ("r0", "b0", "k", "c", "load", "mu", "G", "speed", "x"):
                    setattr(w, k, p[k])
                w.creep, w.spin = p["creep"], p["spin"]
                for j in range(6):
                    w.free[j] = int(p["free"][j])
            dp = POINTER(c_double)
            self._args = (ctypes.byref(self._t), m, self._p, self.q.ctypes.data_as(dp),
                          self.qd.ctypes.data_as(dp), self.u.ctypes.data_as(dp),
                          self.out.ctypes.data_as(dp), self.diag.ctypes.data_as(dp))

    @property
    def compiled(self) -> bool:
        return self.lib is not None

    def set_speed(self, speed: float) -> None:
        """The running speed every wheelset's creepages take [m/s] (a run-down varies it)."""
        for p in self.params:
            p["speed"] = speed
        if self.lib is not None:
            for i in range(self.m):
                self._p[i].speed = speed

    def evaluate(self) -> None:
        """``out`` and ``diag`` from ``q``, ``qd`` and ``u`` (the buffers)."""
        if self.lib is not None:
            self.lib.ngt_contact_forces(*self._args)
            return
        for i, p in enumerate(self.params):
            f, d = wheelset_forces(self.tables, p, self.q[i * NQ:(i + 1) * NQ],
                                   self.qd[i * NQ:(i + 1) * NQ], self.u[i * NU:(i + 1) * NU])
            self.out[i * NQ:(i + 1) * NQ] = f
            self.diag[i * 2 * ND:(i + 1) * 2 * ND] = d.ravel()

    def series(self, i: int, q: np.ndarray, qd: np.ndarray, u: np.ndarray):
        """The law of wheelset i over samples: q, qd (n, 8), u (n, 7) -> forces (n, 8),
        diag (n, 2, ND).

        Parameters
        ----------
        i : int
            The wheelset's index in the bank.
        q, qd : (n, 8) arrays
            Its coordinates and rail heights (displacements), and their rates, per sample.
        u : (n, 7) array
            Its inputs per sample (as in ``ngt_fullcar.profiles.law.wheelset_forces``).
        """
        n = len(q)
        q, qd, u = (np.ascontiguousarray(a, dtype=float) for a in (q, qd, u))
        out, diag = np.zeros((n, NQ)), np.zeros((n, 2, ND))
        if self.lib is not None:
            dp = POINTER(c_double)
            self.lib.ngt_contact_series(ctypes.byref(self._t), ctypes.byref(self._p[i]), n,
                                        q.ctypes.data_as(dp), qd.ctypes.data_as(dp),
                                        u.ctypes.data_as(dp), out.ctypes.data_as(dp),
                                        diag.ctypes.data_as(dp))
            return out, diag
        for k in range(n):
            out[k], diag[k] = wheelset_forces(self.tables, self.params[i], q[k], qd[k], u[k])
        return out, diag


class _InputTask(StepTask):
    """Copies the wheelsets' rail inputs of the current step into the bank's buffer."""

    has_step = True

    def __init__(self, model, bank: ContactBank, columns: list):
        self.model, self.bank = model, bank
        self.columns = np.asarray(columns, dtype=int)
        self.feeder = None

    def bind_inputs(self, feeder) -> None:
        self.feeder = feeder

    def step_function(self):
        cols, u = self.columns, self.bank.u
        cur = self.feeder.current

        def step(t_next):
            row = cur[0]
            u[:] = [row[c] if c >= 0 else 0.0 for c in cols]
        return step

    def summary(self) -> dict:
        return {"contact_law_compiled": self.bank.compiled}


def build(ctx: BuildContext, e: ProfileContact) -> None:
    """Register the wheelset's inputs; the one object of all wheelsets comes in ``finish``."""
    mbs = ctx.mbs
    i = int(e.name.split("_")[1])
    if ctx.model.kappa_c_var is None:
        ctx.model.kappa_c_var = ctx.prefix + "kappa_c"
        ESYM.variables.Add(ctx.model.kappa_c_var, 0.0)
        mbs.variables[ctx.model.kappa_c_var] = 0.0
    yr_var, ydr_var = ctx.prefix + f"yr{i}", ctx.prefix + f"dyr{i}"
    for var in (yr_var, ydr_var):
        ESYM.variables.Add(var, 0.0)
        mbs.variables[var] = 0.0
    ctx.model.lateral_vars.append((yr_var, ydr_var))
    heights = []
    for s, inp in zip((1.0, -1.0), e.inputs):
        var, rate_var = ctx.rail_height_vars(f"{i}{'l' if s > 0 else 'r'}", e.c > 0)
        heights.append((var, rate_var, ctx.rail_nodes[(e.track, s)]))
    ctx.model.profile_contacts.append((e, heights, yr_var, ydr_var))


def finish(ctx: BuildContext) -> None:
    """One ObjectGenericODE2 for every ProfileContact, and its input task."""
    items = ctx.model.profile_contacts
    if not items:
        return
    speed = ctx.params.run.speed
    params, nodes = [], []
    for e, heights, _, _ in items:
        body = ctx.veh.body(e.wheelset)
        free = [c in body.free for c in COORDS]
        params.append(_params(e, speed, body.position[0], free))
        nodes += [ctx.nodes[e.wheelset], heights[0][2], heights[1][2]]
    bank = ContactBank(items[0][0].tables, params, use_c=True)
    n = len(items) * NQ
    q_buf, qd_buf, out = bank.q, bank.qd, bank.out

    def force(mbs, t, itemNumber, q, q_t):
        q_buf[:] = q
        qd_buf[:] = q_t
        bank.evaluate()
        return out.tolist()
    ctx.mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes,
                                        massMatrix=sparse_matrix(np.zeros((n, n))),
                                        forceUserFunction=force))
    ctx.model.contact_bank = bank
    ctx.b.keep_alive.append(force)


def input_columns(model, names: list) -> list:
    """The feeder's columns of each wheelset's 7 inputs (-1: not fed, e.g. rates without
    contact damping)."""
    col = {nm: k for k, nm in enumerate(names)}
    cols = []
    for e, heights, yr, ydr in model.profile_contacts:
        (vl, rl, _), (vr, rr, _) = heights
        cols += [col[vl], col[vr], col.get(rl, -1) if rl else -1, col.get(rr, -1) if rr else -1,
                 col[yr], col[ydr], col[model.kappa_c_var]]
    return cols


def tasks(model, names: list) -> list[StepTask]:
    """The input task of the run (none without profile contacts)."""
    if not model.profile_contacts:
        return []
    return [_InputTask(model, model.contact_bank, input_columns(model, names))]

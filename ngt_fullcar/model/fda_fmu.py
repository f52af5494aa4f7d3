"""FMU bank: N co-simulation instances of the FDA FMU driven once per time step.

Exudyn-free and lean: a simulation's pre-step function calls ``FDAFmuBank.step``
~1e5 times per run, so every instance is instantiated once, the value-reference and
value arrays are preallocated ctypes buffers (with numpy views on them), and the FMI
functions are called directly through ctypes, without fmpy's per-call wrappers.

Row order of the (n, 5) arrays
------------------------------
inputs  ``[z_c, v_c, a_c, z_b, v_b]``  = car_pos_in, carvel_in, caracc_in, frame_pos_in,
framevel_in: absolute vertical position / velocity / acceleration of the car-body
point and position / velocity of the bogie-frame point (z up, SI).

outputs ``[F_car, F_bogie, z_pi, s_rel, dp]`` = carforce_out, frameforce_out,
plunger_pos_out, s_rel_out, dp_out: force ON the car body and ON the bogie frame
(positive up) [N], plunger position [m], z_pi - z_c [m], pressure loss [Pa].

Inputs within a step
--------------------
``step(t, dt, inputs)`` sets the inputs as their values at ``t`` and calls doStep
over [t, t + dt]. Inside, the FMU holds the car acceleration and the bogie velocity
and integrates them (v_c = v_c(t) + a_c (tau - t), z_b = z_b(t) + v_b (tau - t)),
unless ``input_rates = [da_c/dt, dv_b/dt]`` are given: then those two are
extrapolated linearly (fmi2SetRealInputDerivatives, valid for this step only). The
outputs returned are at t + dt, with the inputs extrapolated to t + dt the same way.
``evaluate`` re-evaluates the outputs for corrected inputs without stepping
(the car force depends directly on a_c).

Any FMU with the same variable names (and the FDA parameters alpha, R, stroke, beta,
rho, m_pi, k_pi, atf, sign_mode) can be driven by this bank.
"""

from __future__ import annotations

import ctypes
import math
import shutil
from ctypes import byref, c_double, c_int, c_uint, c_void_p
from pathlib import Path
from typing import Sequence

import numpy as np

from fmpy import fmi2 as _fmi2
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

from .. import fmu_build
from ..fmu_archive import FmuArchive, model_description
from ..errors import FMUError, UserError
from ..fda import FDAParams, harmonic_motion, outputs, reference_response

INPUT_NAMES = ("car_pos_in", "carvel_in", "caracc_in", "frame_pos_in", "framevel_in")
OUTPUT_NAMES = ("carforce_out", "frameforce_out", "plunger_pos_out", "s_rel_out", "dp_out")
#: inputs whose first derivatives ``input_rates`` gives
RATE_NAMES = ("caracc_in", "framevel_in")
STATE_NAMES = ("z_pi", "v_pi")
REAL_PARAMETERS = ("alpha", "R", "stroke", "beta", "rho", "m_pi", "k_pi", "atf")
SIGN_MODE_CODES = {"exact": 0, "atan": 1}
#: the variants' Real parameters (fda_fmu/FDA/readme.md, "Variants"); an FMU without
#: them can still run the passive FDA
VARIANT_PARAMETERS = ("orifice_d", "orifice_t", "c_d", "alpha_min", "alpha_max", "actuator_hz",
                      "alpha_rate", "adaptive_tau", "adaptive_x0", "adaptive_gain")
#: the FMU's Integer ``controller``
CONTROLLER_CODES = {"passive": 0, "skyhook": 1, "adaptive": 2, "external": 3, "scheduled": 4}
#: the scheduled controller's Real parameters, set only when it runs (an FMU without
#: them runs every other controller)
SCHEDULE_PARAMETERS = ("sched_window", "sched_split_hz", "sched_threshold", "sched_hysteresis",
                       "alpha_low", "alpha_high")
#: outputs of the controlled cross-section
VARIANT_OUTPUTS = ("alpha_out", "actuator_power_out")


def variant_values(fda: FDAParams) -> tuple[list[float], int]:
    """The FMU's values of ``VARIANT_PARAMETERS`` and ``controller`` for ``fda``.

    orifice_d is 0 (no orifice) unless the variant is "orifice"; the controller is
    0 unless the variant is "active" (the active variant with the passive controller
    is the plain FDA).
    """
    vals = [float(getattr(fda, n)) for n in VARIANT_PARAMETERS]
    if fda.variant != "orifice":
        vals[0] = 0.0
    code = CONTROLLER_CODES[fda.controller] if fda.variant == "active" else 0
    return vals, code

_OK_OR_WARNING = 1  # fmi2OK = 0, fmi2Warning = 1; anything larger is a failure


class BankState:
    """FMU-state snapshot of a bank: one fmi2FMUstate pointer per instance and the time."""

    __slots__ = ("ptrs", "t")

    def __init__(self, ptrs):
        self.ptrs = ptrs
        self.t = None


class _BankFunctions(ctypes.Structure):
    _fields_ = [("set_real", c_void_p), ("get_real", c_void_p), ("set_der", c_void_p),
                ("do_step", c_void_p), ("vr_in", c_uint * 5), ("vr_out", c_uint * 5),
                ("vr_rates", c_uint * 2)]


#: most modal coordinates an elastic attachment point may have (fmu_bank.c: BANK_MAX_MODES)
BANK_MAX_MODES = 8


class BankPoint(ctypes.Structure):
    """An attachment point for the C step: node's first ODE2 index, rigid or 1-D, local (px, py).

    An elastic point (flexible car body) adds its deflection ``row . eta`` along the body's
    local z: ``modal`` is the first ODE2 index of the modal coordinates, ``n_modal`` their
    number (0: none); ``z0`` (the static deflection) is subtracted from the height.
    ``full`` (the car in 3-D): a point at local (px, py, pz) of a node that also yaws, its
    motion along the global ``axis`` (0 x, 1 y, 2 z).
    """

    _fields_ = [("index", c_int), ("rigid", c_int), ("px", c_double), ("py", c_double),
                ("modal", c_int), ("n_modal", c_int), ("row", c_double * BANK_MAX_MODES),
                ("z0", c_double), ("pz", c_double), ("axis", c_int), ("full", c_int)]

    @classmethod
    def of(cls, p) -> "BankPoint":
        """The bank point of an ``ngt_fullcar.model.fda_fmu_coupling.AttachmentPoint``
        (with its ``index`` and ``modal_index`` resolved)."""
        row = list(p.row or [])
        if len(row) > BANK_MAX_MODES:
            raise ValueError(f"an attachment point may have at most {BANK_MAX_MODES} modes")
        bp = cls(p.index, 1 if p.rigid else 0, p.px or 0.0, p.py or 0.0,
                 p.modal_index if p.modal is not None else -1, len(row))
        bp.z0 = getattr(p, "z0", 0.0)
        bp.pz = getattr(p, "pz", 0.0) or 0.0
        bp.axis = getattr(p, "axis", 2)
        bp.full = 1 if getattr(p, "full", False) else 0
        for k, r in enumerate(row):
            bp.row[k] = r
        return bp


class _BankContext(ctypes.Structure):
    _fields_ = [("fn", c_void_p), ("n", c_int), ("comps", c_void_p), ("car", c_void_p),
                ("bogie", c_void_p), ("q", c_void_p), ("qd", c_void_p), ("qdd", c_void_p),
                ("t", c_double), ("h", c_double), ("a_prev", c_void_p), ("first", c_int),
                ("inputs", c_void_p), ("rates", c_void_p), ("outputs", c_void_p),
                ("status", c_int)]


def _load_bank_library():
    lib_path = fmu_build.bank_library()
    if lib_path is None:
        return None
    lib = ctypes.CDLL(str(lib_path))
    f = lib.ngt_bank_step
    dp = ctypes.POINTER(c_double)
    f.argtypes = [ctypes.POINTER(_BankFunctions), c_int, ctypes.POINTER(c_void_p),
                  ctypes.POINTER(BankPoint), ctypes.POINTER(BankPoint), c_void_p, c_void_p,
                  c_void_p, c_double, c_double, dp, c_int, dp, dp, dp, ctypes.POINTER(c_int)]
    f.restype = c_int
    g = lib.ngt_bank_step_ctx
    g.argtypes = [c_void_p]
    g.restype = c_int
    return lib


def check_fmu(fmu_path: str | Path, internal_step: bool = False):
    """Check an FDA FMU file before any computing; return its model description.

    A missing file, a folder, a FIFO or device, a file that is not a zip, a zip with an
    unsafe member name (absolute, backslash, ``..``), a zip without a readable
    ``modelDescription.xml`` (or one with a DTD), an FMU without co-simulation, without
    the FDA variable names or without a binary for this platform is a one-line
    ``FMUError`` (``ngt_fullcar.fmu_archive``).
    """
    arc = FmuArchive(fmu_path)
    md = model_description(arc)
    label = arc.label
    if md.coSimulation is None:
        raise FMUError(f"{label} has no co-simulation interface")
    vars_ = {v.name for v in md.modelVariables}
    need = [*INPUT_NAMES, *OUTPUT_NAMES, *REAL_PARAMETERS, "sign_mode"]
    if internal_step:
        need.append("internal_step")
    missing = [n for n in need if n not in vars_]
    if missing:
        raise FMUError(f"{label} lacks the variables {', '.join(missing)} (an FDA FMU "
                       "must use the names of fda_fmu/FDA/readme.md)")
    binary = arc.binary_name(md.coSimulation.modelIdentifier)
    if binary not in arc.names:
        raise FMUError(f"{label} has no binary for this platform ({binary})")
    return md


class FDAFmuBank:
    """N instances of an FDA co-simulation FMU, one per suspension point.

    Parameters
    ----------
    fmu_path : path or None
        The .fmu; None builds / reuses ours (``ngt_fullcar.fmu_build.fmu_path``).
    fdas : list of FDAParams
        One per instance (the full car has 4).
    internal_step : float, optional
        The FMU's largest RK4 substep [s] (parameter ``internal_step``); None keeps
        the FMU's default (1e-4 s).
    name : str
        Instance name prefix (instances are ``name0``, ``name1``, ...).
    """

    def __init__(self, fmu_path: str | Path | None, fdas: Sequence[FDAParams],
                 internal_step: float | None = None, name: str = "fda"):
        if fmu_path is None:
            fmu_path = fmu_build.fmu_path()
        fmu_path = Path(fmu_path)
        md = check_fmu(fmu_path, internal_step is not None)
        fdas = list(fdas)
        if not fdas:
            raise UserError("FDAFmuBank needs at least one FDAParams")
        for f in fdas:
            if not isinstance(f, FDAParams):
                raise UserError(f"FDAFmuBank: expected FDAParams, got {type(f).__name__}")
        vars_ = {v.name: v for v in md.modelVariables}
        need = [*VARIANT_PARAMETERS, "controller", *VARIANT_OUTPUTS]
        self.has_variants = all(n in vars_ for n in need)
        odd = [f for f in fdas if f.variant != "passive"]
        if odd and not self.has_variants:
            missing = [n for n in need if n not in vars_]
            raise FMUError(f"FMU {str(fmu_path)!r} cannot run the {odd[0].variant} variant: it "
                           f"lacks {', '.join(missing)} (fda_fmu/FDA/readme.md)")
        if any(f.controller == "scheduled" and f.variant == "active" for f in fdas):
            missing = [n for n in SCHEDULE_PARAMETERS if n not in vars_]
            if missing:
                raise FMUError(f"FMU {str(fmu_path)!r} cannot run the scheduled controller: it "
                               f"lacks {', '.join(missing)} (fda_fmu/FDA/readme.md)")
        self.n = len(fdas)
        self.fdas = fdas
        self.fmu_path = fmu_path
        self.model_description = md
        self._vars = vars_
        self._unzip = str(FmuArchive(fmu_path).extract(md.coSimulation.modelIdentifier))
        self._log: list[str] = []
        self._closed = False
        self._states: list[BankState] = []
        self._t = None

        def _logger(env, instance, status, category, message):
            text = message.decode("utf-8", "replace") if message else ""
            inst = instance.decode("utf-8", "replace") if instance else "?"
            self._log.append(f"[{inst}] {text}")
            if len(self._log) > 200:
                del self._log[:100]

        self._logger_cb = fmi2CallbackLoggerTYPE(_logger)
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = self._logger_cb
        self._callbacks.allocateMemory = _fmi2.defaultCallbacks.allocateMemory
        self._callbacks.freeMemory = _fmi2.defaultCallbacks.freeMemory

        self.slaves = []
        try:
            for i in range(self.n):
                s = FMU2Slave(guid=md.guid, unzipDirectory=self._unzip,
                              modelIdentifier=md.coSimulation.modelIdentifier,
                              instanceName=f"{name}{i}")
                s.instantiate(callbacks=self._callbacks, loggingOn=False)
                self.slaves.append(s)
        except Exception as exc:
            self._free_all()
            raise FMUError(f"instantiating {fmu_path.name} failed: {exc}; {self._last_log()}") from exc

        n = self.n
        f = self.slaves[0]._functions
        self._set_real = f["fmi2SetReal"]
        self._get_real = f["fmi2GetReal"]
        self._do_step = f["fmi2DoStep"]
        self._set_der = f["fmi2SetRealInputDerivatives"]
        self._get_dd = f["fmi2GetDirectionalDerivative"]
        self._get_state_f = f["fmi2GetFMUstate"]
        self._set_state_f = f["fmi2SetFMUstate"]
        self._free_state_f = f["fmi2FreeFMUstate"]
        self._comps = [s.component for s in self.slaves]

        vr = lambda names: (c_uint * len(names))(*(vars_[x].valueReference for x in names))  # noqa: E731
        self._vr_in = vr(INPUT_NAMES)
        self._vr_out = vr(OUTPUT_NAMES)
        self._vr_rates = vr(RATE_NAMES)
        self._order = (c_int * 2)(1, 1)
        # one contiguous buffer per kind; per-instance ctypes views and one numpy view
        self._buf_in = (c_double * (5 * n))()
        self._buf_out = (c_double * (5 * n))()
        self._buf_rates = (c_double * (2 * n))()
        self._u = np.ctypeslib.as_array(self._buf_in).reshape(n, 5)
        self._y = np.ctypeslib.as_array(self._buf_out).reshape(n, 5)
        self._r = np.ctypeslib.as_array(self._buf_rates).reshape(n, 2)
        sz = ctypes.sizeof(c_double)
        self._u_i = [(c_double * 5).from_buffer(self._buf_in, 5 * i * sz) for i in range(n)]
        self._y_i = [(c_double * 5).from_buffer(self._buf_out, 5 * i * sz) for i in range(n)]
        self._r_i = [(c_double * 2).from_buffer(self._buf_rates, 2 * i * sz) for i in range(n)]
        self._shape = (n, 5)
        self.internal_step = internal_step
        self.initialized = False

    # ------------------------------------------------------------------ helpers
    def _last_log(self) -> str:
        return self._log[-1] if self._log else "(no log message)"

    def _fail(self, what: str, i: int, status: int) -> None:
        raise FMUError(f"{what} failed for instance {i} with status {status}: {self._last_log()}")

    def _check_inputs(self, inputs) -> np.ndarray:
        u = np.asarray(inputs, dtype=float)
        if u.shape != (self.n, 5):
            raise ValueError(f"inputs must have shape ({self.n}, 5) [z_c, v_c, a_c, z_b, v_b], "
                             f"got {u.shape}")
        return u

    def _require_init(self) -> None:
        if self._closed:
            raise FMUError("the FMU bank is closed")
        if not self.initialized:
            raise FMUError("call initialize() first")

    # ------------------------------------------------------------------ API
    def initialize(self, t0: float, inputs, z_pi0=None, v_pi0=None) -> np.ndarray:
        """Set parameters, inputs and plunger states; leave initialization mode.

        Parameters
        ----------
        t0 : float
            Start time [s].
        inputs : array (n, 5)
            ``[z_c, v_c, a_c, z_b, v_b]`` at t0.
        z_pi0, v_pi0 : array (n,) or None
            Initial plunger position and velocity; default ``z_pi0 = z_b`` (plunger
            spring relaxed) and ``v_pi0 = v_b`` (moving with the bogie point).

        Returns
        -------
        outputs (n, 5) ``[F_car, F_bogie, z_pi, s_rel, dp]`` at t0.
        """
        if self._closed:
            raise FMUError("the FMU bank is closed")
        u = self._check_inputs(inputs)
        z0 = u[:, 3] if z_pi0 is None else np.broadcast_to(np.asarray(z_pi0, float), (self.n,))
        v0 = u[:, 4] if v_pi0 is None else np.broadcast_to(np.asarray(v_pi0, float), (self.n,))
        vs = self._vars
        for i, (s, fda) in enumerate(zip(self.slaves, self.fdas)):
            try:
                if self.initialized:
                    s.reset()
                s.setupExperiment(startTime=float(t0))
                s.enterInitializationMode()
                names = list(REAL_PARAMETERS)
                vals = [float(getattr(fda, p)) for p in REAL_PARAMETERS]
                if self.internal_step is not None:
                    names.append("internal_step")
                    vals.append(float(self.internal_step))
                s.setReal([vs[x].valueReference for x in names], vals)
                s.setInteger([vs["sign_mode"].valueReference], [SIGN_MODE_CODES[fda.sign_mode]])
                if self.has_variants:
                    vv, code = variant_values(fda)
                    s.setReal([vs[x].valueReference for x in VARIANT_PARAMETERS], vv)
                    s.setInteger([vs["controller"].valueReference], [code])
                    if code == CONTROLLER_CODES["scheduled"]:
                        s.setReal([vs[x].valueReference for x in SCHEDULE_PARAMETERS],
                                  [float(getattr(fda, x)) for x in SCHEDULE_PARAMETERS])
                s.setReal([vs[x].valueReference for x in INPUT_NAMES], [float(x) for x in u[i]])
                if "z_pi" in vs and "v_pi" in vs:
                    s.setReal([vs["z_pi"].valueReference, vs["v_pi"].valueReference],
                              [float(z0[i]), float(v0[i])])
                elif z_pi0 is not None or v_pi0 is not None:
                    raise UserError(f"{self.fmu_path.name} has no states z_pi, v_pi to set")
                s.exitInitializationMode()
            except UserError:
                raise
            except Exception as exc:
                raise FMUError(f"initializing instance {i} failed: {exc}; {self._last_log()}") from exc
        self.initialized = True
        self._t = float(t0)
        return self.get_outputs()

    def get_variant_outputs(self) -> np.ndarray:
        """(n, 2) ``[alpha, actuator power]`` now (the design alpha and 0 for an FMU
        without the variants)."""
        self._require_init()
        out = np.zeros((self.n, 2))
        if not self.has_variants:
            out[:, 0] = [f.alpha for f in self.fdas]
            return out
        vr = [self._vars[x].valueReference for x in VARIANT_OUTPUTS]
        for i, s in enumerate(self.slaves):
            out[i] = s.getReal(vr)
        return out

    def get_outputs(self) -> np.ndarray:
        """Current outputs (n, 5) ``[F_car, F_bogie, z_pi, s_rel, dp]`` (a copy)."""
        self._require_init()
        get, vr = self._get_real, self._vr_out
        for i, c in enumerate(self._comps):
            st = get(c, vr, 5, self._y_i[i])
            if st > _OK_OR_WARNING:
                self._fail("fmi2GetReal", i, st)
        return self._y.copy()

    def evaluate(self, inputs) -> np.ndarray:
        """Set ``inputs`` (n, 5) at the current time and return the outputs, no step."""
        self._require_init()
        self._u[:] = self._check_inputs(inputs)
        setr, getr, vin, vout = self._set_real, self._get_real, self._vr_in, self._vr_out
        for i, c in enumerate(self._comps):
            st = setr(c, vin, 5, self._u_i[i])
            if st > _OK_OR_WARNING:
                self._fail("fmi2SetReal", i, st)
            st = getr(c, vout, 5, self._y_i[i])
            if st > _OK_OR_WARNING:
                self._fail("fmi2GetReal", i, st)
        return self._y.copy()

    def step(self, t: float, dt: float, inputs, input_rates=None) -> np.ndarray:
        """Set the inputs at ``t``, doStep(t, dt), return the outputs (n, 5) at t + dt.

        The returned array is a copy.

        Parameters
        ----------
        t : float
            The communication point [s].
        dt : float
            The communication step [s].
        inputs : array (n, 5)
            ``[z_c, v_c, a_c, z_b, v_b]`` at ``t``.
        input_rates : array (n, 2), optional
            ``[da_c/dt, dv_b/dt]``: extrapolates the car acceleration and bogie velocity
            linearly over this step; without it they are held.
        """
        if not self.initialized or self._closed:
            self._require_init()
        if np.shape(inputs) != self._shape:
            self._check_inputs(inputs)
        self._u[:] = inputs
        setr, dostep, getr = self._set_real, self._do_step, self._get_real
        vin, vout = self._vr_in, self._vr_out
        if input_rates is not None:
            if np.shape(input_rates) != (self.n, 2):
                raise ValueError(f"input_rates must have shape ({self.n}, 2) [da_c/dt, dv_b/dt], "
                                 f"got {np.shape(input_rates)}")
            self._r[:] = input_rates
            setd, vrr, order = self._set_der, self._vr_rates, self._order
        u_i, y_i, r_i = self._u_i, self._y_i, self._r_i
        for i, c in enumerate(self._comps):
            st = setr(c, vin, 5, u_i[i])
            if input_rates is not None and st <= _OK_OR_WARNING:
                st = setd(c, vrr, 2, order, r_i[i])
            if st <= _OK_OR_WARNING:
                st = dostep(c, t, dt, 1)
                if st > _OK_OR_WARNING:
                    self._fail(f"fmi2DoStep(t={t!r}, dt={dt!r})", i, st)
                st = getr(c, vout, 5, y_i[i])
            if st > _OK_OR_WARNING:
                self._fail("setting inputs / getting outputs", i, st)
        self._t = t + dt
        return self._y.copy()

    @property
    def time(self) -> float | None:
        """Time of the last communication point [s] (None before initialize)."""
        return self._t

    def get_state(self, state: "BankState | None" = None) -> "BankState":
        """Snapshot of all instances (fmi2GetFMUstate) and the time, for retrying a step.

        Pass a previous snapshot as ``state`` to overwrite it without allocating.
        Snapshots are freed by ``free_state`` or ``close``.
        """
        self._require_init()
        if state is None:
            state = BankState([c_void_p() for _ in range(self.n)])
            self._states.append(state)
        for i, c in enumerate(self._comps):
            st = self._get_state_f(c, byref(state.ptrs[i]))
            if st > _OK_OR_WARNING:
                self._fail("fmi2GetFMUstate", i, st)
        state.t = self._t
        return state

    def set_state(self, state: "BankState") -> None:
        """Restore a snapshot of ``get_state`` (the time too)."""
        self._require_init()
        for i, c in enumerate(self._comps):
            st = self._set_state_f(c, state.ptrs[i])
            if st > _OK_OR_WARNING:
                self._fail("fmi2SetFMUstate", i, st)
        self._t = state.t

    def free_state(self, state: "BankState") -> None:
        """Free a snapshot's FMU states."""
        if self._closed:
            return
        for i, c in enumerate(self._comps):
            if state.ptrs[i]:
                self._free_state_f(c, byref(state.ptrs[i]))
        if state in self._states:
            self._states.remove(state)

    def jacobian(self) -> np.ndarray:
        """d(outputs)/d(inputs), shape (n, 5, 5), analytic (fmi2GetDirectionalDerivative).

        ``J[i, k, j]`` is d output k / d input j of instance i at the current point,
        e.g. ``J[:, 0, 2]`` = dF_car/da_c = -(car added mass).
        """
        self._require_init()
        J = np.empty((self.n, 5, 5))
        seed = (c_double * 1)(1.0)
        dv = (c_double * 5)()
        for i, c in enumerate(self._comps):
            for j in range(5):
                known = (c_uint * 1)(self._vr_in[j])
                st = self._get_dd(c, self._vr_out, 5, known, 1, seed, dv)
                if st > _OK_OR_WARNING:
                    self._fail("fmi2GetDirectionalDerivative", i, st)
                J[i, :, j] = dv[:]
        return J

    # ------------------------------------------------------------------ one call per step
    def bind_points(self, car: Sequence["BankPoint"], bogie: Sequence["BankPoint"],
                    use_c: bool = True) -> bool:
        """Attach the car-side and bogie-side points of each instance for ``step_state``.

        Returns True if the compiled helper (``model/fmu_bank.c``) is used, False for the
        Python loop (no C compiler, or ``use_c=False``).

        Parameters
        ----------
        car, bogie : sequence of BankPoint
            The car-side and bogie-side point of each instance.
        use_c : bool
            Use the compiled helper if it is available.
        """
        n = self.n
        self._car_pts = (BankPoint * n)(*car)
        self._bog_pts = (BankPoint * n)(*bogie)
        self._a_prev = (c_double * n)()
        self._rates_buf = (c_double * (2 * n))()
        self._status = c_int(0)
        self._first = 1
        self._clib = _load_bank_library() if use_c else None
        if self._clib is not None:
            fns = _BankFunctions()
            for name, key in (("set_real", "fmi2SetReal"), ("get_real", "fmi2GetReal"),
                              ("set_der", "fmi2SetRealInputDerivatives"), ("do_step", "fmi2DoStep")):
                setattr(fns, name, ctypes.cast(self.slaves[0]._functions[key], c_void_p).value)
            fns.vr_in[:] = list(self._vr_in)
            fns.vr_out[:] = list(self._vr_out)
            fns.vr_rates[:] = list(self._vr_rates)
            self._fns = fns
            self._comps_arr = (c_void_p * n)(*[ctypes.cast(c, c_void_p).value for c in self._comps])
            self._cstep = self._clib.ngt_bank_step
            self._pin = ctypes.cast(self._buf_in, ctypes.POINTER(c_double))
            self._prates = ctypes.cast(self._rates_buf, ctypes.POINTER(c_double))
            self._pout = ctypes.cast(self._buf_out, ctypes.POINTER(c_double))
            self._ctx = None
        return self._clib is not None

    def bind_state(self, n_ode2: int, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Buffers (q, q', q'') of length ``n_ode2`` that ``step_bound`` reads.

        The caller copies the state into them before each step; the step is then one
        C call with one argument.
        """
        if self._clib is None:
            raise FMUError("bind_state needs the compiled bank helper (bind_points with use_c)")
        self._sq = [(c_double * n_ode2)() for _ in range(3)]
        ctx = _BankContext()
        ctx.fn = ctypes.addressof(self._fns)
        ctx.n = self.n
        ctx.comps = ctypes.addressof(self._comps_arr)
        ctx.car, ctx.bogie = ctypes.addressof(self._car_pts), ctypes.addressof(self._bog_pts)
        ctx.q, ctx.qd, ctx.qdd = (ctypes.addressof(b) for b in self._sq)
        ctx.h = h
        ctx.a_prev = ctypes.addressof(self._a_prev)
        ctx.first = self._first
        ctx.inputs, ctx.rates = ctypes.addressof(self._buf_in), ctypes.addressof(self._rates_buf)
        ctx.outputs = ctypes.addressof(self._buf_out)
        self._ctx = ctx
        self._ctx_addr = ctypes.addressof(ctx)
        self._step_ctx = self._clib.ngt_bank_step_ctx
        return tuple(np.ctypeslib.as_array(b) for b in self._sq)

    def step_bound(self, t: float) -> None:
        """One step [t, t + h] from the state in the ``bind_state`` buffers.

        The outputs at t + h are in ``self._buf_out`` (and the view ``self._y``).
        """
        ctx = self._ctx
        ctx.t = t
        rc = self._step_ctx(self._ctx_addr)
        if rc:
            self._fail(f"fmi2 step (t={t!r}, dt={ctx.h!r})", rc - 1, ctx.status)
        self._t = t + ctx.h

    def state_inputs(self, q, qd, qdd, h: float, first: bool) -> tuple[np.ndarray, np.ndarray]:
        """Inputs (n, 5) and rates (n, 2) of the bound points at the state (q, q', q'').

        The Python reference of the C helper: exact Tait-Bryan point kinematics; the
        car-point jerk is the backward difference of its acceleration (zero at first).

        Parameters
        ----------
        q, qd, qdd : array
            The ODE2 coordinates, velocities and accelerations.
        h : float
            The time step of the backward difference [s].
        first : bool
            The first step: the car-point jerk is zero.
        """
        u = np.empty((self.n, 5))
        r = np.empty((self.n, 2))
        for k in range(self.n):
            c = _point_motion(self._car_pts[k], q, qd, qdd)
            b = _point_motion(self._bog_pts[k], q, qd, qdd)
            u[k] = (c[0], c[1], c[2], b[0], b[1])
            r[k, 0] = 0.0 if first else (c[2] - self._a_prev[k]) / h
            r[k, 1] = b[2]
            self._a_prev[k] = c[2]
        return u, r

    def step_state(self, q, qd, qdd, t: float, dt: float) -> np.ndarray:
        """One step [t, t + dt] of every instance, driven by the bound points at the state.

        Returns the outputs (n, 5) at t + dt (a view: copy to keep).

        Parameters
        ----------
        q, qd, qdd : array of float64
            The ODE2 coordinates, velocities and accelerations at t.
        t : float
            The communication point [s].
        dt : float
            The communication step [s].
        """
        if self._clib is not None:
            rc = self._cstep(ctypes.byref(self._fns), self.n, self._comps_arr, self._car_pts,
                             self._bog_pts, q.ctypes.data, qd.ctypes.data, qdd.ctypes.data,
                             t, dt, self._a_prev, self._first, self._pin, self._prates,
                             self._pout, ctypes.byref(self._status))
            self._first = 0
            if rc:
                self._fail(f"fmi2 step (t={t!r}, dt={dt!r})", rc - 1, self._status.value)
            self._t = t + dt
            return self._y
        u, r = self.state_inputs(q, qd, qdd, dt, bool(self._first))
        self._first = 0
        self.step(t, dt, u, r)
        return self._y

    def close(self) -> None:
        """Free all FMU states and instances and delete the extracted FMU."""
        if self._closed:
            return
        for state in list(self._states):
            self.free_state(state)
        self._free_all()
        self._closed = True

    def _free_all(self) -> None:
        for s in getattr(self, "slaves", []):
            try:
                s.freeInstance()
            except Exception:  # pragma: no cover - best effort cleanup
                pass
        self.slaves = []
        self._comps = []
        shutil.rmtree(self._unzip, ignore_errors=True)

    def __enter__(self) -> "FDAFmuBank":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):  # pragma: no cover - safety net
        try:
            self.close()
        except Exception:
            pass


def _point_motion_3d(p: "BankPoint", q, qd, qdd) -> tuple[float, float, float]:
    """Motion along ``p.axis`` of a point of a node free in all rotations (the Python twin
    of fmu_bank.c's point_motion_3d): r = R p, v = v0 + w x r, a = a0 + al x r + w x (w x r)."""
    i, ax = p.index, p.axis
    ph, th, ps = q[i + 3], q[i + 4], q[i + 5]
    rate = np.array([qd[i + 3], qd[i + 4], qd[i + 5]])
    acc = np.array([qdd[i + 3], qdd[i + 4], qdd[i + 5]])
    cx, sx, cy, sy, cz, sz = (math.cos(ph), math.sin(ph), math.cos(th), math.sin(th),
                              math.cos(ps), math.sin(ps))
    R = np.array([[cy * cz, -cy * sz, sy], [sx * sy * cz + cx * sz, -sx * sy * sz + cx * cz, -sx * cy],
                  [-cx * sy * cz + sx * sz, cx * sy * sz + sx * cz, cx * cy]])
    G = np.array([[1.0, 0.0, sy], [0.0, cx, -sx * cy], [0.0, sx, cx * cy]])
    phd, thd = rate[0], rate[1]
    Gd = np.array([[0.0, 0.0, cy * thd], [0.0, -sx * phd, -cx * cy * phd + sx * sy * thd],
                   [0.0, cx * phd, -sx * cy * phd - cx * sy * thd]])
    pl = np.array([p.px, p.py, p.pz])
    r = R @ pl
    w = G @ rate
    al = G @ acc + Gd @ rate
    return (q[i + ax] + r[ax] - pl[ax], qd[i + ax] + np.cross(w, r)[ax],
            qdd[i + ax] + (np.cross(al, r) + np.cross(w, np.cross(w, r)))[ax])


def _point_motion(p: "BankPoint", q, qd, qdd) -> tuple[float, float, float]:
    """z, z', z'' of a bound point (the Python twin of fmu_bank.c's point_motion)."""
    i = p.index
    if not p.rigid:
        return q[i], qd[i], qdd[i]
    if p.full:
        return _point_motion_3d(p, q, qd, qdd)
    z, ph, th = q[i + 2], q[i + 3], q[i + 4]
    zd, phd, thd = qd[i + 2], qd[i + 3], qd[i + 4]
    zdd, phdd, thdd = qdd[i + 2], qdd[i + 3], qdd[i + 4]
    cp, sp, ct, st = math.cos(ph), math.sin(ph), math.cos(th), math.sin(th)
    f = cp * st
    fd = -sp * st * phd + cp * ct * thd
    fdd = -cp * st * (phd * phd + thd * thd) - 2.0 * sp * ct * phd * thd - sp * st * phdd + cp * ct * thdd
    g, gd, gdd = sp, cp * phd, -sp * phd * phd + cp * phdd
    out = (z - p.px * f + p.py * g, zd - p.px * fd + p.py * gd, zdd - p.px * fdd + p.py * gdd)
    if p.n_modal <= 0:
        return out
    j, m = p.modal, p.n_modal
    u = sum(p.row[k] * q[j + k] for k in range(m))
    ud = sum(p.row[k] * qd[j + k] for k in range(m))
    udd = sum(p.row[k] * qdd[j + k] for k in range(m))
    h = cp * ct
    hd = -sp * ct * phd - cp * st * thd
    hdd = -h * (phd * phd + thd * thd) + 2.0 * sp * st * phd * thd - sp * ct * phdd - cp * st * thdd
    return (out[0] + u * h - p.z0, out[1] + ud * h + u * hd,
            out[2] + udd * h + 2.0 * ud * hd + u * hdd)


# ---------------------------------------------------------------------------
# check against the numpy reference (used by ``ngt-fullcar fmu check``)
# ---------------------------------------------------------------------------

def harmonic_with_rates(amp_c: float, amp_b: float, freq: float, phase_b: float = 0.0):
    """t -> (z_c, v_c, a_c, z_b, v_b, da_c/dt, dv_b/dt) of ``ngt_fullcar.fda.harmonic_motion``.

    Parameters
    ----------
    amp_c, amp_b : float
        Amplitudes of the car-side and bogie-side points [m].
    freq : float
        Frequency [Hz].
    phase_b : float
        Phase of the bogie-side motion [rad].
    """
    w = 2 * math.pi * freq

    def motion(t):
        s, c = math.sin(w * t), math.cos(w * t)
        sb, cb = math.sin(w * t + phase_b), math.cos(w * t + phase_b)
        return (amp_c * s, amp_c * w * c, -amp_c * w * w * s, amp_b * sb, amp_b * w * cb,
                -amp_c * w ** 3 * c, -amp_b * w * w * sb)
    return motion


#: the standard harmonic check: car point 5 mm, bogie point 10 mm at 2 Hz, 0.5 rad apart
STANDARD_HARMONIC = {"amp_c": 0.005, "amp_b": 0.010, "freq": 2.0, "phase_b": 0.5}


def reference_check(fmu_path, fdas: Sequence[FDAParams], duration: float = 1.0, dt: float = 1e-4,
                    internal_step: float | None = None, harmonic: dict | None = None) -> np.ndarray:
    """Max relative error of the FMU (co-simulation, one bank) against the reference.

    Runs ``STANDARD_HARMONIC`` (or ``harmonic``) for each FDA, with exact input
    rates, and compares with ``ngt_fullcar.fda.reference_response`` (plunger
    starting at z_b, v_b). Returns an array (len(fdas), 5): for each output
    ``[F_car, F_bogie, z_pi, s_rel, dp]``, max |FMU - reference| / max |reference|.

    Parameters
    ----------
    fmu_path : path or None
        The .fmu (None: ours).
    fdas : sequence of FDAParams
        One FDA per instance.
    duration : float
        Simulated time [s].
    dt : float
        Communication step [s].
    internal_step : float, optional
        The FMU's largest RK4 substep [s] (None: the FMU's default).
    harmonic : dict, optional
        Keyword arguments of ``harmonic_with_rates`` (None: ``STANDARD_HARMONIC``).
    """
    h = dict(STANDARD_HARMONIC if harmonic is None else harmonic)
    full = harmonic_with_rates(**h)
    n_steps = int(round(duration / dt))
    t = np.arange(n_steps + 1) * dt
    m = np.array([full(tk) for tk in t])
    u, rates = m[:, :5], m[:, 5:]
    n = len(fdas)
    ys = np.empty((len(t), n, 5))
    with FDAFmuBank(fmu_path, fdas, internal_step=internal_step, name="check") as bank:
        ys[0] = bank.initialize(0.0, np.tile(u[0], (n, 1)))
        for k in range(n_steps):
            ys[k + 1] = bank.step(t[k], dt, np.tile(u[k], (n, 1)), np.tile(rates[k], (n, 1)))
    keys = ("force_car", "force_bogie", "z_pi", "s_rel", "dp")
    err = np.empty((n, 5))
    motion = harmonic_motion(**h)
    for i, fda in enumerate(fdas):
        if fda.variant == "active":
            # the controller is sampled at dt, M_f held at each step's end value (as in
            # the FMU); the car force after a step carries the rate of that step
            ref = reference_response(fda, motion, t, z_pi0=u[0, 3], v_pi0=u[0, 4],
                                     alpha_hold="end")
            ad_prev = np.concatenate([[0.0], ref["alpha_dot"][:-1]])
            mt = np.array([motion(x) for x in t]).T
            ref["force_car"] = outputs(fda, ref["z_pi"], ref["v_pi"], mt[0], mt[1], mt[2], mt[3],
                                       ref["alpha"], ad_prev)["force_car"]
        else:
            ref = reference_response(fda, motion, t, z_pi0=u[0, 3], v_pi0=u[0, 4])
        for j, key in enumerate(keys):
            err[i, j] = np.max(np.abs(ys[:, i, j] - ref[key])) / np.max(np.abs(ref[key]))
    return err

"""Quarter cars in Exudyn, with and without a native FDA.

Two families (docs/study.md section 3):

* **road car** (Table 3.1, the study's section 3.4): car body ``m_c`` on the
  suspension ``k_c``/``c_c`` on the wheel ``m_w``, on the tyre spring ``k_w`` to
  the road profile. An FDA sits parallel to the suspension: frame on the car body,
  plunger spring ``k_pi`` to the wheel (Eq. 2.44, corrected).
* **rail quarter car** (Manchester benchmark 1, Table 4.3; NGT, Table 4.10): car
  body ``m_c`` on the secondary suspension ``k_s``/``c_s`` on the bogie (frame)
  ``m_b``, on the primary ``k_p``/``c_p`` on the wheelset ``m_w``, on the moving
  track model B as the study's Dymola quarter car used it: rail + sleeper
  (690 + 2 x 20 kg) on the sleeper support (2 x 1.15e8 N/m, 2 x 1.7e6 N s/m) on
  the ballast (2 x 15000 kg) on the ballast support (2 x 5.6e9 N/m, 2 x 2e6 N s/m)
  to ground. An FDA sits parallel to the secondary suspension: frame on the car
  body, plunger spring to the bogie (Eq. 2.48, corrected).

The rail irregularity ``u`` [m] (positive up) is a displacement between wheel
and rail:

* ``contact="rigid"`` (default; the study's Dymola model, Fig. 4.7b, and the
  default of ``ngt_fullcar.linear.rail_quarter_car_track``): a coordinate
  constraint z_w = z_rail + u. The wheel-rail force is its constraint force.
* ``contact="spring"``: a linear contact spring 2 k_contact per wheelset (k_contact
  per wheel from ``ngt_fullcar.parameters.ContactParams``, 1.51e9 N/m), force
  on the wheel 2 k_contact (z_rail + u - z_w) (+ damping), as in the full car and in
  ``rail_quarter_car_track(..., k_contact=...)``.

The road profile enters the tyre spring the same way (force k_w (u - z_w) on the
wheel, ground fixed), as in ``ngt_fullcar.linear.road_quarter_car``. The
study's road "spring-damper" under the tyre (Fig. 3.4, 2.5e6 N/m, 5e3 N s/m) is
not modelled: it would need a massless node; in series with the 200 kN/m tyre it
changes the tyre rate by 7 %.

Every body is a 1-D mass along global z (``Builder.vertical_mass``); every force
element is a vertical Cartesian spring-damper. Gravity acts on the bodies; every
spring carries its static load in the reference configuration (preloads), so a
model without excitation stays at rest. Gravity on the FDA fluid and plunger is
neglected, as in the study (the plunger spring is relaxed at rest).

A run feeds the sampled input into an Exudyn symbolic variable once per step from
a pre-step function (``simulate``); the symbolic contact law (constraint
offset or spring force) reads it in C++. ``symbolic=False`` uses Python callbacks
(slower; for debugging and comparison).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import MarkerNodeCoordinate, ObjectConnectorCoordinate

from .. import linear
from ..fda import FDAParams, preset
from ..constants import G_ACC
from ..errors import ParameterError
from ..parameters import ContactParams, TrackModelParams
from ..paramtools import check_choice
from ._exu import (ESYM, OVT, Builder, BuiltModel, InputFeeder, displacement_input_law,
                   simulation_settings, unique_prefix)
from .fda_fmu_coupling import AttachmentPoint, FmuCoupling, add_fmu_loads
from .fda_native import NativeFDA, add_native_fda

CARS = linear.QUARTER_CARS
CONTACTS = ("rigid", "spring")
#: the study's FDA for each quarter car (fda.PRESETS)
DEFAULT_FDA = {"road": "road-car", "mb1": "mb1-alpha50", "ngt": "ngt-quarter"}

# reference heights of the body centres [m]; only differences matter (all vertical)
Z_ROAD = {"carbody": 0.80, "wheel": 0.30, "ground": 0.0}
Z_RAIL = {"carbody": 2.00, "bogie": 0.70, "wheel": 0.46, "sleeper": -0.10,
          "ballast": -0.40, "ground": -0.70}


def resolve_fda(car: str, fda: str | FDAParams | None) -> FDAParams | None:
    """None/"none" -> no FDA; "default" -> the study's FDA of that car; a preset name; or FDAParams."""
    check_choice("car", car, CARS)
    if fda is None or isinstance(fda, FDAParams):
        return fda
    name = str(fda).strip().lower()
    if name == "none":
        return None
    if name == "default":
        name = DEFAULT_FDA[car]
    return preset(name)


@dataclass
class QuarterCarModel(BuiltModel):
    """A built quarter car: the Exudyn system and what a run needs to drive and read it."""

    builder: Builder
    car: str
    data: object                      # linear.RoadQuarterCar or linear.RailQuarterCar
    fda: FDAParams | None
    contact: str
    var_name: str                     # symbolic variable: the input u [m]
    rate_name: str | None             # its rate u' [m/s] (contact damping only)
    symbolic: bool
    nodes: dict = field(default_factory=dict)
    bodies: dict = field(default_factory=dict)
    contact_item: int = -1
    native: NativeFDA | None = None
    #: static wheel-rail (tyre) force [N]: the weight of the vehicle part above the contact
    static_contact_force: float = 0.0
    #: body name -> initial global position of its centre
    positions: dict = field(default_factory=dict)
    #: track model B data (rail cars)
    track: TrackModelParams | None = None
    #: contact stiffness [N/m] and damping [N s/m] per wheel (contact="spring")
    k_contact: float = 0.0
    c_contact: float = 0.0
    #: how the FDA enters: "none", "native", or "fmu" (the FMU coupling of a run)
    fda_mode: str = "none"
    fmu_vars: list = field(default_factory=list)
    coupling: FmuCoupling | None = None

    def series(self) -> dict:
        """Named series of a solved run over the output times (SI).

        ``t`` [s], ``carbody_acc`` [m/s^2], ``carbody_z`` [m], ``contact_force`` [N,
        compression positive: the wheel load]; with an FDA ``plunger_z`` and
        ``fda_s_rel`` = z_pi - z_c [m].
        """
        b = self.builder
        acc = b.stored("carbody_acc")
        t = acc[:, 0]
        out = {"t": t, "carbody_acc": acc[:, 1], "carbody_z": b.stored("carbody_z")[:, -1],
               "contact_force": contact_force(self)}
        if self.fda_mode == "native":
            out["plunger_z"] = b.stored("plunger_z")[:, -1]
            out["fda_s_rel"] = b.stored("fda_damper_disp")[:, 3]
        elif self.fda_mode == "fmu" and self.coupling is not None:
            out["fda_s_rel"] = self.coupling.series(t)["fda_s_rel"][:, 0]
        return out


def linear_reference(model: QuarterCarModel, c_fda: float = 0.0) -> linear.LinearSystem:
    """The independent linear model of the same quarter car (``ngt_fullcar.linear``)."""
    if model.car == "road":
        return linear.road_quarter_car(model.data, model.fda, c_fda=c_fda)
    if model.contact == "rigid":
        return linear.rail_quarter_car_track(model.data, model.fda, track=model.track, c_fda=c_fda)
    return linear.rail_quarter_car_track(model.data, model.fda, track=model.track,
                                         k_contact=model.k_contact, c_contact=model.c_contact,
                                         c_fda=c_fda)


def _input_law(b: Builder, var: str, rate_var: str | None, symbolic: bool, kind: str):
    """User function of the contact: constraint offset (rigid) or spring force (spring).

    Spring: marker 0 is the rail (or ground) point, marker 1 the wheel; Exudyn passes
    ``displacement`` = p1 - p0 - offset, so a rail raised by u compresses the spring
    by u: f = k (d - u) + c (d' - u'). Rigid: q_wheel - q_rail = u.
    """
    if kind == "rigid":
        if symbolic:
            def uf(mbs, t, itemNumber, lOffset):
                return ESYM.variables.Get(var)
            func = CreateSymbolicUserFunction(b.mbs, uf, "offsetUserFunction",
                                              itemTypeName="ObjectConnectorCoordinate")
            b.keep_alive.append(func)
            return func

        def uf_py(mbs, t, itemNumber, lOffset):
            return mbs.variables[var]
        return uf_py

    return displacement_input_law(b, var, rate_var, symbolic)


def build_quarter_car(car: str = "ngt", fda: str | FDAParams | None = None, *,
                      contact: str = "rigid", k_contact: float | None = None,
                      c_contact: float = 0.0, track: TrackModelParams | None = None,
                      symbolic: bool = True, gravity: bool = True,
                      fda_mode: str = "native") -> QuarterCarModel:
    """Build a quarter car.

    Parameters
    ----------
    car : {"road", "mb1", "ngt"}
        Table 3.1, Table 4.3 or Table 4.10.
    fda : None, "none", "default", a preset name (``ngt_fullcar.fda.PRESETS``) or FDAParams
        The FDA parallel to the (secondary) suspension; "default" is the study's
        FDA of that car (road-car, mb1-alpha50, ngt-quarter).
    contact : {"rigid", "spring"}
        Rail cars only: how the irregularity enters between wheel and rail (see the
        module docstring). The road car always uses the tyre spring.
    k_contact, c_contact : float
        Contact stiffness [N/m] and damping [N s/m] per wheel for ``contact="spring"``
        (default ContactParams().k_contact, 0); the wheelset has two wheels.
    track : TrackModelParams, optional
        Track model B data (default Table 4.4).
    symbolic : bool
        Symbolic (C++) user functions, else Python callbacks.
    gravity : bool
        Gravity on the bodies, with the static preloads (False: no loads, no preloads).
    fda_mode : {"native", "fmu"}
        The FDA as native element, or as our FMU coupled by ``simulate``.
    """
    check_choice("car", car, CARS)
    check_choice("contact", contact, CONTACTS)
    fda_p = resolve_fda(car, fda)
    data = linear.quarter_car_data(car)
    g = G_ACC if gravity else 0.0
    b = Builder()
    prefix = unique_prefix("qc")
    var = prefix + "u"
    rate_var = prefix + "du" if (car != "road" and contact == "spring" and c_contact > 0) else None
    for name in (var, rate_var):
        if name is not None:
            ESYM.variables.Add(name, 0.0)
            b.mbs.variables[name] = 0.0
    model = QuarterCarModel(b, car, data, fda_p, contact if car != "road" else "spring",
                            var, rate_var, symbolic)
    model.track = track or TrackModelParams()
    model.k_contact = ContactParams().k_contact if k_contact is None else float(k_contact)
    model.c_contact = float(c_contact)
    if model.k_contact <= 0:
        raise ParameterError(f"k_contact = {k_contact!r} is not allowed: must be > 0 N/m")
    if model.c_contact < 0:
        raise ParameterError(f"c_contact = {c_contact!r} is not allowed: must be >= 0 N s/m")

    def body(name, mass, z):
        obj, node = b.vertical_mass(mass, [0.0, 0.0, z], gravity=gravity)
        model.bodies[name], model.nodes[name] = obj, node
        model.positions[name] = [0.0, 0.0, z]
        b.sensor_node(f"{name}_z", node, OVT.Coordinates)
        return obj

    if car == "road":
        zz = Z_ROAD
        car_b = body("carbody", data.m_c, zz["carbody"])
        wheel = body("wheel", data.m_w, zz["wheel"])
        b.vertical_spring(b.point(wheel, [0, 0, 0]), b.point(car_b, [0, 0, 0]), data.k_c,
                          data.c_c, data.m_c * g, zz["carbody"] - zz["wheel"])
        uf = _input_law(b, var, None, symbolic, "spring")
        model.contact_item = b.vertical_spring(
            b.ground_point([0, 0, zz["ground"]]), b.point(wheel, [0, 0, 0]), data.k_w, 0.0,
            (data.m_c + data.m_w) * g, zz["wheel"] - zz["ground"], user_function=uf)
        model.static_contact_force = (data.m_c + data.m_w) * g
        lower, lower_name = wheel, "wheel"
    else:
        zz, tm = Z_RAIL, model.track
        car_b = body("carbody", data.m_c, zz["carbody"])
        bogie = body("bogie", data.m_b, zz["bogie"])
        wheel = body("wheel", data.m_w, zz["wheel"])
        m_s = tm.m_sleeper + 2 * tm.m_rail
        sleeper = body("sleeper", m_s, zz["sleeper"])
        ballast = body("ballast", 2 * tm.m_ballast, zz["ballast"])
        w_c = data.m_c * g
        w_b = w_c + data.m_b * g
        w_w = w_b + data.m_w * g
        b.vertical_spring(b.point(bogie, [0, 0, 0]), b.point(car_b, [0, 0, 0]), data.k_s,
                          data.c_s, w_c, zz["carbody"] - zz["bogie"])
        b.vertical_spring(b.point(wheel, [0, 0, 0]), b.point(bogie, [0, 0, 0]), data.k_p,
                          data.c_p, w_b, zz["bogie"] - zz["wheel"])
        b.vertical_spring(b.point(ballast, [0, 0, 0]), b.point(sleeper, [0, 0, 0]),
                          2 * tm.k_sleeper_support, 2 * tm.c_sleeper_support, w_w + m_s * g,
                          zz["sleeper"] - zz["ballast"])
        b.vertical_spring(b.ground_point([0, 0, zz["ground"]]), b.point(ballast, [0, 0, 0]),
                          2 * tm.k_ballast_support, 2 * tm.c_ballast_support,
                          w_w + (m_s + 2 * tm.m_ballast) * g, zz["ballast"] - zz["ground"])
        if contact == "rigid":
            uf = _input_law(b, var, None, symbolic, "rigid")
            m_r = b.mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=model.nodes["sleeper"], coordinate=0))
            m_w = b.mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=model.nodes["wheel"], coordinate=0))
            model.contact_item = b.mbs.AddObject(ObjectConnectorCoordinate(
                markerNumbers=[m_r, m_w], offsetUserFunction=uf))
        else:
            uf = _input_law(b, var, rate_var, symbolic, "spring")
            model.contact_item = b.vertical_spring(
                b.point(sleeper, [0, 0, 0]), b.point(wheel, [0, 0, 0]), 2 * model.k_contact,
                2 * c_contact, w_w, zz["wheel"] - zz["sleeper"], user_function=uf)
        model.static_contact_force = w_w
        lower, lower_name = bogie, "bogie"

    b.sensor_object("contact", model.contact_item, OVT.Force)
    b.sensor_node("carbody_acc", model.nodes["carbody"], OVT.Coordinates_tt)
    check_choice("fda_mode", fda_mode, ("native", "fmu"))
    if fda_p is not None and fda_mode == "native":
        model.fda_mode = "native"
        model.native = add_native_fda(b, car_b, [0, 0, 0], model.positions["carbody"], lower,
                                      [0, 0, 0], model.positions[lower_name], fda_p,
                                      symbolic=symbolic, name="fda")
        b.sensor_node("plunger_z", model.native.plunger_node, OVT.Coordinates)
    elif fda_p is not None:
        model.fda_mode = "fmu"
        model.fmu_vars = add_fmu_loads(b, [(b.point(car_b, [0, 0, 0]), b.point(lower, [0, 0, 0]))])
        model.nodes["fda_lower"] = model.nodes[lower_name]
    return model


def contact_force(model: QuarterCarModel) -> np.ndarray:
    """Stored wheel-rail (tyre) force history, compression positive [N] (the wheel load)."""
    f = model.builder.stored("contact")
    # spring: Force is f_z = k (d - u), negative in compression; rigid: the constraint
    # force on the wheel coordinate's marker 1 side, -(wheel load)
    return -f[:, -1]


def simulate(model: QuarterCarModel, u: np.ndarray, step: float, du: np.ndarray | None = None,
             spectral_radius: float = 0.8, output_period: float | None = None,
             newton_rel_tol: float = 1e-8, fmu_path=None) -> None:
    """Solve the model for the input u(t_k), t_k = k step, k = 0 .. len(u)-1.

    The pre-step function writes u at the END time of the step being solved (Exudyn
    passes that time), once per step; the input is constant within the Newton
    iterations of a step, which is exact for the position-level constraint and the
    spring law at the step's end.

    Parameters
    ----------
    model : QuarterCarModel
        From ``build_quarter_car`` (not yet assembled).
    u, du : (n+1,) arrays
        Input [m] and its rate [m/s] on the time grid (du only for contact damping).
    step : float
        Time step [s].
    spectral_radius : float
        Generalized-alpha rho_inf; 0.8 damps the stiff track modes (> 200 Hz)
        numerically, leaving the modes below 20 Hz practically untouched.
    output_period : float, optional
        Sensor output period [s] (default every step).
    newton_rel_tol : float
        The Newton relative tolerance.
    fmu_path : path, optional
        The FDA FMU of a model built with ``fda_mode="fmu"`` (None: ours).
    """
    u = np.asarray(u, float)
    n = u.size - 1
    if n < 1:
        raise ParameterError("the input needs at least 2 samples")
    if not np.all(np.isfinite(u)):
        raise ParameterError("the input contains non-finite values")
    names, cols = [model.var_name], [u]
    if model.rate_name is not None:
        names.append(model.rate_name)
        cols.append(np.zeros_like(u) if du is None else np.asarray(du, float))
    mbs = model.mbs
    if model.fda_mode == "fmu":
        model.coupling = FmuCoupling(mbs, [(AttachmentPoint(model.nodes["carbody"]),
                                            AttachmentPoint(model.nodes["fda_lower"]))],
                                     model.fmu_vars, model.fda, fmu_path, step)
    InputFeeder(names, np.stack(cols, 1), n, step, model.symbolic,
                hook=model.coupling.pre_step if model.coupling is not None else None).install(mbs)
    mbs.Assemble()
    if model.coupling is not None:
        model.coupling.initialize()
    ss = simulation_settings(step, n * step, spectral_radius, newton_rel_tol, False,
                             output_period or step)
    try:
        mbs.SolveDynamic(ss)
    finally:
        if model.coupling is not None:
            model.coupling.close()


def eigenfrequencies(model: QuarterCarModel, damped: bool = False):
    """Eigenvalues of the assembled model about its initial state.

    Uses Exudyn's constrained variant (projection into the nullspace of the
    constraint Jacobian), which handles the rigid contact and the FDA's spherical
    joint. Undamped: sorted eigenfrequencies [Hz]. Damped: complex eigenvalues
    [1/s] with Im > 0 (one per oscillating pair), sorted by |lambda|.
    """
    mbs = model.mbs
    if not mbs.systemIsConsistent:
        mbs.Assemble()
    ss = simulation_settings(1e-3, 1.0, 1.0, 1e-8, False, 1e-3)
    n_ae = mbs.systemData.AEsize() if hasattr(mbs.systemData, "AEsize") else 1
    w2, _ = mbs.ComputeODE2Eigenvalues(ss, computeComplexEigenvalues=damped,
                                       useAbsoluteValues=False,
                                       ignoreAlgebraicEquations=(n_ae == 0))
    w2 = np.asarray(w2)
    if not damped:
        return np.sort(np.sqrt(np.abs(w2.real)) / (2 * np.pi))
    lam = w2[w2.imag > 1e-9 * np.abs(w2)]
    return lam[np.argsort(np.abs(lam))]

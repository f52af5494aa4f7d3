"""The NGT car (and any car of the same layout) as a ``ngt_fullcar.vehicle.Vehicle``.

The topology is written once, here: a car body on two bogies, each with two wheelsets,
track model B under each wheelset, a secondary suspension point on each side of each
bogie (with an FDA where the case has one), a primary spring per axle box and a
wheel-rail contact per wheel. ``describe`` reads the numbers from
``ngt_fullcar.parameters.ModelParams``.

The vertical model
------------------
The study's car moves in bounce, pitch and roll (car body, bogie frames) and bounce and
roll (wheelsets). [A] Every point lies at the height of its body's centre of mass and
every element acts along z: then the static preloads create no geometric (pendulum)
stiffness in roll and pitch, which would need the lateral and longitudinal motion that
this model holds. The reference heights of the centres of mass below are assumptions
with no effect on the vertical dynamics (every element is vertical).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..carbody import carbody_fe, floor_points
from ..constants import G_ACC, POSITIONS, SECONDARY_POINTS
from ..parameters import ModelParams
from ..profiles import (ContactGeometry, equivalent_conicity, rail_60e1, read_rail_csv,
                        read_wheel_csv, wheel_s1002)
from ..profiles.dynamic import cone_tables, profile_tables
from ..profiles.geometry import ContactTable
from ..wheelrail import CreepCoefficients, HertzContact, creep_coefficients, kalker_coefficients
from .description import Body, Point, Sensor, TrackInput, Vehicle, WheelInput
from .elements import (AntiRollBar, BumpStop, CurveLoad, FdaElement, ProfileContact, SpringDamper,
                       TrackModelB, WheelRailContact, WheelsetContact, YawDamper)

#: reference height of the bogie frames' centre of mass [m]; [A] (no effect, see above)
Z_BOGIE = 0.70
#: reference height of the car body's centre of mass [m]; [A] (no effect, see above)
Z_CARBODY = 2.00
#: the two sides: name, sign of y
SIDES = (("left", +1.0), ("right", -1.0))


@dataclass(frozen=True)
class StaticLoads:
    """Static forces of the symmetric car [N]."""

    secondary: float
    primary: float
    contact: float

    @classmethod
    def of(cls, p: ModelParams) -> "StaticLoads":
        v = p.vehicle
        sec = v.m_carbody * G_ACC / 4
        prim = (v.m_carbody / 2 + v.m_bogie) * G_ACC / 4
        cont = v.total_mass * G_ACC / 8
        return cls(sec, prim, cont)


class _Parts:
    """What a description collects: points, elements, wheel and track inputs."""

    def __init__(self, params: ModelParams, loads: StaticLoads):
        self.params, self.loads = params, loads
        self.points: list[Point] = []
        self.elements: list = []
        self.inputs: list[WheelInput] = []
        self.track_inputs: list[TrackInput] = []

    def pt(self, name: str, body: str, local) -> str:
        self.points.append(Point(name, body, tuple(float(c) for c in local)))
        return name

    def secondary(self, tag: str, k: int, up: str, low: str) -> None:
        """The secondary vertical spring and damper between ``low`` and ``up`` (and the FDA)."""
        v = self.params.vehicle
        self.elements.append(SpringDamper(f"sec_{tag}", low, up, (0.0, 0.0, v.k_secondary),
                                          (0.0, 0.0, v.c_secondary), self.loads.secondary,
                                          "secondary"))
        if self.params.fda is not None:
            self.elements.append(FdaElement(f"fda{k}", SECONDARY_POINTS[k], up, low,
                                            self.params.fda))

    def floor(self, zf: float) -> tuple[list, tuple]:
        """The floor sensors (front, centre, rear) at height ``zf`` and the points along the car."""
        v, cbp = self.params.vehicle, self.params.carbody
        a = v.bogie_semi_distance
        axes = ("y", "z") if self.params.lateral.three_d else ("z",)
        sensors = [Sensor(f"acc_{pos}", "floor", self.pt(f"floor_{pos}", "carbody", (xf, 0.0, zf)),
                          pos, axes) for pos, xf in zip(POSITIONS, (a, 0.0, -a))]
        along = tuple(float(x) for x in floor_points(cbp, v))
        for kk, xf in enumerate(along):
            self.pt(f"floor_along{kk}", "carbody", (xf, 0.0, zf))
        return sensors, along


def describe(params: ModelParams, model: str | None = None) -> Vehicle:
    """The car of ``params`` as data.

    Parameters
    ----------
    params : ModelParams
        Vehicle, track model, contact, car body and the FDA (``params.fda``: at each of
        the four secondary points; None: the conventional car).
    model : {"vertical", "3d"}, optional
        The interpretation: the vertical model of the study, or the car in 3-D
        (``describe_3d``); default ``params.lateral.model``.

    Returns
    -------
    Vehicle
    """
    model = model or params.lateral.model
    if model == "3d":
        return describe_3d(params)
    if model != "vertical":
        raise ValueError(f"model {model!r} is not 'vertical' or '3d'")
    v, ct, cbp = params.vehicle, params.contact, params.carbody
    loads = StaticLoads.of(params)
    a = v.bogie_semi_distance
    bs, bp, bc, zf = (v.secondary_semi_width, v.primary_semi_width, v.contact_semi_width,
                      v.floor_height)
    bogie_x = (a, -a)
    wheel_x = v.wheelset_x

    fe = carbody_fe(cbp, v) if cbp.flexible else None
    bodies = [Body("carbody", "carbody", v.m_carbody,
                   (v.i_carbody_roll, v.i_carbody_pitch, v.i_carbody_roll + v.i_carbody_pitch),
                   (0.0, 0.0, Z_CARBODY), ("z", "pitch", "roll"), fe)]
    bodies += [Body(f"bogie{j + 1}", "bogie", v.m_bogie,
                    (v.i_bogie_roll, v.i_bogie_pitch, v.i_bogie_roll + v.i_bogie_pitch),
                    (xb, 0.0, Z_BOGIE), ("z", "pitch", "roll")) for j, xb in enumerate(bogie_x)]
    bodies += [Body(f"ws{i + 1}", "wheelset", v.m_wheelset,
                    (v.i_wheelset_roll, v.i_wheelset_roll, 2 * v.i_wheelset_roll),
                    (xw, 0.0, v.wheel_radius), ("z", "roll")) for i, xw in enumerate(wheel_x)]

    parts = _Parts(params, loads)
    pt, elements, inputs = parts.pt, parts.elements, parts.inputs
    # secondary suspension, and the FDAs parallel to it
    k = 0
    for j, xb in enumerate(bogie_x):
        for side, sy in SIDES:
            tag = f"{j}{side[0]}"
            up = pt(f"sec_{tag}_car", "carbody", (xb, sy * bs, 0.0))
            low = pt(f"sec_{tag}_bogie", f"bogie{j + 1}", (0.0, sy * bs, 0.0))
            parts.secondary(tag, k, up, low)
            k += 1
    # track model B under each wheelset
    for i, xw in enumerate(wheel_x):
        elements.append(TrackModelB(f"track{i}", f"ws{i + 1}", xw, params.track_model, bc,
                                    loads.contact))
    # primary suspension and wheel-rail contact
    for i, xw in enumerate(wheel_x):
        j = 0 if i < 2 else 1
        for side, sy in SIDES:
            tag = f"{i}{side[0]}"
            low = pt(f"prim_{tag}_ws", f"ws{i + 1}", (0.0, sy * bp, 0.0))
            up = pt(f"prim_{tag}_bogie", f"bogie{j + 1}", (xw - bogie_x[j], sy * bp, 0.0))
            elements.append(SpringDamper(f"prim_{tag}", low, up, (0.0, 0.0, v.k_primary),
                                         (0.0, 0.0, v.c_primary), loads.primary, "primary"))
            wheel = pt(f"wheel_{tag}", f"ws{i + 1}", (0.0, sy * bc, 0.0))
            inputs.append(WheelInput(f"rail_{tag}", f"ws{i + 1}", sy, xw, sy * bc))
            elements.append(WheelRailContact(f"contact_{tag}", f"ws{i + 1}", wheel, f"rail_{tag}",
                                             ct.k_contact, ct.c_contact, loads.contact,
                                             f"track{i}"))
    # floor sensors (front, centre, rear) and the floor points along the car
    sensors, along = parts.floor(zf)
    return Vehicle(v.name, model, tuple(bodies), tuple(parts.points), tuple(elements),
                   tuple(inputs), tuple(sensors), along, zf, {"static_loads": loads})


def describe_3d(params: ModelParams) -> Vehicle:
    """The car in 3-D: lateral, yaw and roll freedom, the lateral suspension, wheel-rail contact.

    * **Bodies**: the car body and the bogie frames free in y, z, roll, pitch and yaw; the
      wheelsets in y, z, roll and yaw (their spin is the nominal rolling v / r0, their
      vertical position and roll follow from the stiff normal contact). x is held: the
      car runs at constant speed and the track moves under it.
    * **Points at their heights** (``params.lateral``): every spring acts along its own
      axis between points that coincide for the horizontal directions (a bushing at its
      seat) or lie one above the other (a vertical spring between its seats), so that a
      rigid rotation of the whole car deflects none of them.
    * **Primary** per axle box: the vertical spring and damper (VehicleParams) between the
      axle box and its seat on the frame, the longitudinal and lateral stiffness at the
      axle box. **Secondary** per side: the vertical spring and damper between its seats,
      the lateral and longitudinal stiffness and the lateral damper at its shear centre;
      the anti-roll bar; the yaw dampers with their series stiffness; a lateral bump stop
      per bogie.
    * **Contact**: ``ngt_fullcar.vehicle.elements.WheelsetContact`` per wheelset,
      conical profile of ``params.wheelrail.conicity``, Kalker's linear creep at the
      static wheel load (Hertz ellipse of the wheel radius and the rail crown).
    * **Curves**: a ``ngt_fullcar.vehicle.elements.CurveLoad`` on every body.
    """
    v, ct, lt, wr = params.vehicle, params.contact, params.lateral, params.wheelrail
    if params.carbody.flexible:
        raise ValueError("the car in 3-D has a rigid car body")
    loads = StaticLoads.of(params)
    a, bs, bp, bc, r0 = (v.bogie_semi_distance, v.secondary_semi_width, v.primary_semi_width,
                         v.contact_semi_width, v.wheel_radius)
    zc, zb = lt.z_carbody, lt.z_bogie
    bogie_x = (a, -a)
    wheel_x = v.wheelset_x
    i_cz = lt.i_carbody_yaw if lt.i_carbody_yaw is not None else v.i_carbody_pitch
    free6 = ("y", "z", "roll", "pitch", "yaw")
    bodies = [Body("carbody", "carbody", v.m_carbody, (v.i_carbody_roll, v.i_carbody_pitch, i_cz),
                   (0.0, 0.0, zc), free6)]
    bodies += [Body(f"bogie{j + 1}", "bogie", v.m_bogie,
                    (v.i_bogie_roll, v.i_bogie_pitch, lt.i_bogie_yaw), (xb, 0.0, zb), free6)
               for j, xb in enumerate(bogie_x)]
    bodies += [Body(f"ws{i + 1}", "wheelset", v.m_wheelset,
                    (v.i_wheelset_roll, v.i_wheelset_roll, lt.i_wheelset_yaw), (xw, 0.0, r0),
                    ("y", "z", "roll", "yaw")) for i, xw in enumerate(wheel_x)]
    parts = _Parts(params, loads)
    pt, elements, inputs, track_inputs = (parts.pt, parts.elements, parts.inputs,
                                          parts.track_inputs)
    k = 0
    for j, xb in enumerate(bogie_x):
        bo = f"bogie{j + 1}"
        for side, sy in SIDES:
            tag = f"{j}{side[0]}"
            up = pt(f"sec_{tag}_car", "carbody", (xb, sy * bs, lt.z_secondary_top - zc))
            low = pt(f"sec_{tag}_bogie", bo, (0.0, sy * bs, lt.z_secondary_bottom - zb))
            parts.secondary(tag, k, up, low)
            k += 1
            hu = pt(f"sech_{tag}_car", "carbody", (xb, sy * bs, lt.z_secondary_lateral - zc))
            hl = pt(f"sech_{tag}_bogie", bo, (0.0, sy * bs, lt.z_secondary_lateral - zb))
            c_sy = 0.0 if lt.lateral_damper == "fda" else lt.c_sy
            elements.append(SpringDamper(f"sech_{tag}", hl, hu, (lt.k_sx, lt.k_sy, 0.0),
                                         (lt.c_sx, c_sy, 0.0), 0.0, "secondary lateral"))
            if lt.has_lateral_fda:
                elements.append(_path_fda("lateral", tag, hu, hl, params.lateral_fda, lt,
                                          (0.0, 1.0, 0.0)))
            if lt.has_conventional_yaw_damper or lt.has_yaw_fda:
                du = pt(f"yd_{tag}_car", "carbody",
                        (xb, sy * lt.yaw_damper_semi_width, lt.z_yaw_damper - zc))
                dl = pt(f"yd_{tag}_bogie", bo,
                        (0.0, sy * lt.yaw_damper_semi_width, lt.z_yaw_damper - zb))
            if lt.has_conventional_yaw_damper:
                elements.append(YawDamper(f"yd_{tag}", dl, du, lt.k_yd, lt.c_yd, lt.m_yd))
            if lt.has_yaw_fda:
                elements.append(_path_fda("yaw", tag, du, dl, params.yaw_fda, lt,
                                          (1.0, 0.0, 0.0)))
        if lt.k_arb > 0:
            elements.append(AntiRollBar(f"arb_{j}", bo, "carbody", lt.k_arb))
        if lt.k_bump_stop > 0:
            bu = pt(f"bump_{j}_car", "carbody", (xb, 0.0, lt.z_secondary_lateral - zc))
            bl = pt(f"bump_{j}_bogie", bo, (0.0, 0.0, lt.z_secondary_lateral - zb))
            elements.append(BumpStop(f"bump_{j}", bl, bu, lt.bump_stop_gap, lt.k_bump_stop))
    for i, xw in enumerate(wheel_x):
        elements.append(TrackModelB(f"track{i}", f"ws{i + 1}", xw, params.track_model, bc,
                                    loads.contact))
    cc = creep_coefficients(loads.contact, r0, wr.rail_crown_radius, wr.E, wr.nu)
    tables, lam_e = contact_tables(params, loads.contact)
    if tables is not None:
        cc = centred_creep(tables, loads.contact, wr.E, wr.nu)
    for i, xw in enumerate(wheel_x):
        j = 0 if i < 2 else 1
        ws, bo = f"ws{i + 1}", f"bogie{j + 1}"
        for side, sy in SIDES:
            tag = f"{i}{side[0]}"
            low = pt(f"prim_{tag}_ws", ws, (0.0, sy * bp, 0.0))
            up = pt(f"prim_{tag}_bogie", bo, (xw - bogie_x[j], sy * bp, lt.z_primary_top - zb))
            elements.append(SpringDamper(f"prim_{tag}", low, up, (0.0, 0.0, v.k_primary),
                                         (0.0, 0.0, v.c_primary), loads.primary, "primary"))
            zp = lt.z_primary_lateral if lt.z_primary_lateral is not None else r0
            hl = pt(f"primh_{tag}_ws", ws, (0.0, sy * bp, zp - r0))
            hu = pt(f"primh_{tag}_bogie", bo, (xw - bogie_x[j], sy * bp, zp - zb))
            elements.append(SpringDamper(f"primh_{tag}", hl, hu, (lt.k_px, lt.k_py, 0.0),
                                         (lt.c_px, lt.c_py, 0.0), 0.0, "primary lateral"))
            inputs.append(WheelInput(f"rail_{tag}", ws, sy, xw, sy * bc))
        track_inputs.append(TrackInput(f"lateral_{i}", ws, xw))
        if tables is None:
            elements.append(WheelsetContact(f"contact_{i}", ws, f"track{i}",
                                            (f"rail_{i}l", f"rail_{i}r"), f"lateral_{i}",
                                            wr.conicity, r0, bc, ct.k_contact, ct.c_contact,
                                            loads.contact, cc.f11, cc.f22, cc.f23, cc.f33,
                                            wr.spin))
        else:
            elements.append(ProfileContact(f"contact_{i}", ws, f"track{i}",
                                           (f"rail_{i}l", f"rail_{i}r"), f"lateral_{i}", tables,
                                           r0, tables.contact_semi_width, ct.k_contact,
                                           ct.c_contact, loads.contact, wr.friction,
                                           wr.E / (2 * (1 + wr.nu)), wr.nu, wr.creep, wr.spin,
                                           lam_e, cc.f11, cc.f22, cc.f23, cc.f33))
    for b in bodies:
        elements.append(CurveLoad(f"curve_{b.name}", b.name, b.mass, b.position[0]))
    zf = lt.z_floor - zc
    sensors, along = parts.floor(zf)
    meta = {"static_loads": loads, "creep": cc}
    if tables is not None:
        meta.update(contact_tables=tables, equivalent_conicity=lam_e)
    return Vehicle(v.name, "3d", tuple(bodies), tuple(parts.points), tuple(elements), tuple(inputs),
                   tuple(sensors), along, zf, meta, tuple(track_inputs), params.run.speed)


def _path_fda(group: str, tag: str, car: str, bogie: str, fda, lt, axis) -> FdaElement:
    """The yaw or lateral FDA of one side: its frame on the car body, its plunger spring
    (the damper's rubber joints) to the bogie frame, along ``axis``; the linear model takes
    its quadratic loss as 8/(3 pi) C_q omega X at lateral.fda_linear_amplitude and
    fda_linear_frequency."""
    c_lin = lt.fda_linear_damping(fda)
    prefix = "yfda" if group == "yaw" else "lfda"
    return FdaElement(f"{prefix}_{tag}", f"{group}_{tag}", car, bogie, fda, axis, group, c_lin)


def contact_tables(params: ModelParams, load: float):
    """The contact tables of the car's wheel-rail law and the equivalent conicity of its
    linear model: (None, conicity) for the textbook conical contact with Kalker's linear
    creep (``WheelsetContact``); otherwise (tables, equivalent conicity) for
    ``ProfileContact``: of the real profiles (at ``linear_amplitude``), or of the cone
    with Polach's creep."""
    wr, v = params.wheelrail, params.vehicle
    if wr.profile == "conical" and wr.creep == "linear":
        return None, wr.conicity
    if wr.profile == "conical":
        return cone_tables(wr.conicity, v.wheel_radius, v.contact_semi_width, wr.rail_crown_radius,
                           wr.E, wr.nu, load), wr.conicity
    wheel = read_wheel_csv(wr.wheel_csv) if wr.wheel_csv else wheel_s1002()
    rail = read_rail_csv(wr.rail_csv) if wr.rail_csv else rail_60e1()
    g = ContactGeometry(wheel, rail, v.wheel_radius, wr.rail_inclination, wr.gauge * 1e3,
                        wr.flange_back * 1e3)
    tab = profile_tables(g, wr.E, wr.nu, load)
    y = tab.y0 + tab.dy * np.arange(tab.n)
    ct = ContactTable(y, tab.wheel["r"], np.arctan(tab.wheel["tan"]), np.zeros((tab.n, 2)),
                      np.zeros((tab.n, 2)), tab.wheelset["roll"], tab.wheelset["rise"],
                      np.zeros((tab.n, 2), dtype=bool), tab.wheel_radius, tab.contact_semi_width)
    lam_e = float(equivalent_conicity(ct, [wr.linear_amplitude])[0])
    return tab, lam_e


def centred_creep(tab, load: float, E: float, nu: float):
    """Kalker's coefficients of the centred wheelset at the static load, from the tables.

    Parameters
    ----------
    tab : DynamicTables
        The wheel-rail tables (``ngt_fullcar.profiles.dynamic.profile_tables``).
    load : float
        The static normal load of one wheel [N].
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio of wheel and rail.
    """
    i = int(round(-tab.y0 / tab.dy))
    G = E / (2 * (1 + nu))
    scale = load ** (1.0 / 3.0)
    a, b = tab.wheel["ah"][i, 0] * scale, tab.wheel["bh"][i, 0] * scale
    c = kalker_coefficients(float(np.clip(a / b, 0.1, 10.0)), nu)
    hz = HertzContact(a, b, 0.0, 3.0 * load / (2.0 * np.pi * a * b))
    return CreepCoefficients(G * a * b * c["C11"], G * a * b * c["C22"],
                             G * (a * b) ** 1.5 * c["C23"], G * (a * b) ** 2 * c["C33"], hz)

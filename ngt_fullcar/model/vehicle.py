"""The NGT full car in Exudyn, on a moving track model B under each wheelset.

Bodies (rigid, Tait-Bryan nodes; held coordinates fixed by coordinate
constraints to ground):

* car body: free in bounce, roll, pitch; x, y, yaw held;
* two bogie frames: free in bounce, roll, pitch; x, y, yaw held;
* four wheelsets: free in bounce and roll; x, y, spin (pitch) and yaw held;
* under each wheelset, moving with it, track model B: the sleeper with both rails
  (one rigid body, bounce and roll), on a sleeper support under each rail to its
  ballast mass (bounce), on a ballast support to ground.

Force elements act vertically (Cartesian spring-dampers with z stiffness only):
primary suspension per wheel, secondary suspension at four points, a linearized
Hertzian contact spring per wheel. The rail height under each wheel (design
geometry plus irregularity, from :mod:`ngt_fullcar.track`) enters as a
displacement between rail and wheel in the contact spring; a pre-step function
writes the sampled heights into Exudyn symbolic variables once per step, and the
symbolic contact force reads them in C++.

The model starts in static equilibrium: every spring carries its static load in
the reference configuration (analytic, the car is symmetric), and the
irregularities fade in over the first ``fade_in`` seconds, so there is no initial
transient.
"""

from __future__ import annotations

from dataclasses import dataclass, field


from ..fda import FDAParams
from ..parameters import G_ACC, ModelParams
from ._exu import ESYM, OVT, Builder, BuiltModel, displacement_input_law, unique_prefix
from .fda_native import add_native_fda

# Reference heights of the body centres of mass [m]. [A] Every marker lies at the
# height of its body's centre of mass, and every force element acts along global z.
# Then the static preloads create no geometric (pendulum) stiffness in roll and pitch,
# which would need the lateral and longitudinal motion that this vertical model
# holds: the model is a pure vertical model in bounce, pitch and roll, as the study's.
Z_SLEEPER = -0.10       # sleeper with rails
Z_BALLAST = -0.40       # ballast masses
Z_GROUND = -0.70        # ground under the ballast supports
Z_BOGIE = 0.70          # bogie frames
Z_CARBODY = 2.00        # car body

FLOOR_POSITIONS = ("front", "centre", "rear")
SIDES = (("left", +1.0), ("right", -1.0))


@dataclass
class StaticLoads:
    """Static forces of the symmetric car [N]."""

    secondary: float
    primary: float
    contact: float
    sleeper_support: float
    ballast_support: float

    @classmethod
    def of(cls, p: ModelParams) -> "StaticLoads":
        v, t = p.vehicle, p.track_model
        sec = v.m_carbody * G_ACC / 4
        prim = (v.m_carbody / 2 + v.m_bogie) * G_ACC / 4
        cont = v.total_mass * G_ACC / 8
        sup = cont + (t.m_sleeper + 2 * t.m_rail) * G_ACC / 2
        return cls(sec, prim, cont, sup, sup + t.m_ballast * G_ACC)


@dataclass
class FullCarModel(BuiltModel):
    """A built full car: the Exudyn system and what a run needs to drive and read it."""

    builder: Builder
    params: ModelParams
    wheel_x: tuple
    floor_x: dict
    var_names: list                     # symbolic variable per contact (wheelset-major, left/right)
    rate_names: list                    # the same for the rail-height rates (contact damping)
    bodies: dict = field(default_factory=dict)
    nodes: dict = field(default_factory=dict)
    fda_points: list = field(default_factory=list)  # per FDA: (car body local, bogie body, local)
    fdas: list = field(default_factory=list)
    loads: StaticLoads | None = None
    fmu_vars: list = field(default_factory=list)    # per FDA: (car load, bogie load) variables


def build_full_car(params: ModelParams, fda: FDAParams | None = None, fda_mode: str = "none",
                   symbolic: bool = True) -> FullCarModel:
    """Build the full car.

    Parameters
    ----------
    params : ModelParams
    fda : FDAParams, optional
        The FDA at each of the four secondary points (needed unless ``fda_mode`` is "none").
    fda_mode : {"none", "native", "fmu"}
        "native" adds four native FDA elements; "fmu" adds nothing here (the run
        couples the FMU forces as loads, see :mod:`ngt_fullcar.model.fda_fmu_coupling`),
        but prepares the attachment markers.
    symbolic : bool
        Symbolic (C++) user functions, or Python callbacks (debugging, comparison).
    """
    v, tm, ct = params.vehicle, params.track_model, params.contact
    b = Builder()
    mbs = b.mbs
    loads = StaticLoads.of(params)
    prefix = unique_prefix("ngt")
    wheel_x = v.wheelset_x
    a = v.bogie_semi_distance
    bogie_x = (a, -a)
    model = FullCarModel(b, params, wheel_x, {"front": a, "centre": 0.0, "rear": -a}, [], [],
                         loads=loads)
    with_rate = ct.c_contact > 0

    # car body and bogie frames -------------------------------------------------
    car, car_n = b.rigid_body(v.m_carbody, v.i_carbody_roll, v.i_carbody_pitch,
                              [0, 0, Z_CARBODY], free=("z", "roll", "pitch"))
    model.bodies["carbody"], model.nodes["carbody"] = car, car_n
    bogies = []
    for j, xb in enumerate(bogie_x):
        bo, bo_n = b.rigid_body(v.m_bogie, v.i_bogie_roll, v.i_bogie_pitch, [xb, 0, Z_BOGIE],
                                free=("z", "roll", "pitch"))
        bogies.append(bo)
        model.bodies[f"bogie{j}"], model.nodes[f"bogie{j}"] = bo, bo_n

    # secondary suspension (and FDAs) -------------------------------------------
    bs = v.secondary_semi_width
    for j, xb in enumerate(bogie_x):
        for side, sy in SIDES:
            m_low = b.point(bogies[j], [0, sy * bs, 0])
            car_local = [xb, sy * bs, 0]
            m_up = b.point(car, car_local)
            sp = b.vertical_spring(m_low, m_up, v.k_secondary, v.c_secondary, loads.secondary,
                                   Z_CARBODY - Z_BOGIE)
            key = f"sec_{j}{side[0]}"
            b.sensor_object(key + "_disp", sp, OVT.Displacement)
            bogie_local = [0, sy * bs, 0]
            model.fda_points.append({"car_local": car_local,
                                     "car_global": [xb, sy * bs, Z_CARBODY],
                                     "bogie": j, "bogie_local": bogie_local,
                                     "bogie_global": [xb, sy * bs, Z_BOGIE],
                                     "car_marker": m_up, "bogie_marker": m_low, "name": key})
            if fda_mode == "native":
                if fda is None:
                    raise ValueError("fda_mode 'native' needs an FDA")
                k = len(model.fdas)
                model.fdas.append(add_native_fda(b, car, car_local, [xb, sy * bs, Z_CARBODY],
                                                 bogies[j], bogie_local, [xb, sy * bs, Z_BOGIE],
                                                 fda, symbolic, name=f"fda{k}"))

    # wheelsets, primary suspension, contact, track units -------------------------
    r = v.wheel_radius
    bp, bc, bt = v.primary_semi_width, v.contact_semi_width, tm.support_semi_width
    m_sl = tm.m_sleeper + 2 * tm.m_rail
    i_sl = tm.i_sleeper_roll + 2 * tm.m_rail * bc ** 2
    for i, xw in enumerate(wheel_x):
        j = 0 if i < 2 else 1
        ws, ws_n = b.rigid_body(v.m_wheelset, v.i_wheelset_roll, v.i_wheelset_roll,
                                [xw, 0, r], free=("z", "roll"))
        sl, sl_n = b.rigid_body(m_sl, i_sl, i_sl, [xw, 0, Z_SLEEPER], free=("z", "roll"))
        model.bodies[f"wheelset{i}"], model.nodes[f"wheelset{i}"] = ws, ws_n
        model.bodies[f"sleeper{i}"], model.nodes[f"sleeper{i}"] = sl, sl_n
        b.sensor_node(f"sleeper{i}_coords", sl_n, OVT.Coordinates)
        for side, sy in SIDES:
            tag = f"{i}{side[0]}"
            # primary spring between the axle box and the bogie frame
            m_ax = b.point(ws, [0, sy * bp, 0])
            m_bf = b.point(bogies[j], [xw - bogie_x[j], sy * bp, 0])
            pr = b.vertical_spring(m_ax, m_bf, v.k_primary, v.c_primary, loads.primary, Z_BOGIE - r)
            b.sensor_object(f"prim_{tag}_disp", pr, OVT.Displacement)
            # ballast mass and its supports
            bal, bal_n = b.vertical_mass(tm.m_ballast, [xw, sy * bt, Z_BALLAST])
            m_bal = b.point(bal, [0, 0, 0])
            b.vertical_spring(b.ground_point([xw, sy * bt, Z_GROUND]), m_bal,
                              tm.k_ballast_support, tm.c_ballast_support, loads.ballast_support,
                              Z_BALLAST - Z_GROUND)
            b.vertical_spring(m_bal, b.point(sl, [0, sy * bt, 0]),
                              tm.k_sleeper_support, tm.c_sleeper_support, loads.sleeper_support,
                              Z_SLEEPER - Z_BALLAST)
            b.sensor_node(f"ballast_{tag}", bal_n, OVT.Coordinates)
            # wheel-rail contact with the rail height as input
            var = prefix + f"w{tag}"
            rate_var = prefix + f"dw{tag}" if with_rate else None
            for name in (var, rate_var):
                if name is not None:
                    ESYM.variables.Add(name, 0.0)
                    mbs.variables[name] = 0.0
            model.var_names.append(var)
            model.rate_names.append(rate_var)
            uf = displacement_input_law(b, var, rate_var, symbolic)
            m_rail = b.point(sl, [0, sy * bc, 0])
            m_wheel = b.point(ws, [0, sy * bc, 0])
            co = b.vertical_spring(m_rail, m_wheel, ct.k_contact, ct.c_contact, loads.contact,
                                   r - Z_SLEEPER, user_function=uf)
            b.sensor_object(f"contact_{tag}", co, OVT.Force)

    if fda_mode == "fmu":
        from .fda_fmu_coupling import add_fmu_loads
        model.fmu_vars = add_fmu_loads(b, [(pt["car_marker"], pt["bogie_marker"])
                                           for pt in model.fda_points])

    # car-body sensors --------------------------------------------------------------
    zf = v.floor_height
    for pos, xf in model.floor_x.items():
        b.sensor_body(f"acc_{pos}", car, [xf, 0, zf], OVT.Acceleration)
    b.sensor_node("carbody_coords", car_n, OVT.Coordinates)
    for j in range(2):
        b.sensor_node(f"bogie{j}_coords", model.nodes[f"bogie{j}"], OVT.Coordinates)
    for i in range(4):
        b.sensor_node(f"wheelset{i}_coords", model.nodes[f"wheelset{i}"], OVT.Coordinates)
    return model
